"""Tests of balancecam.cam: geometry against closed forms and geometric contact,
lift laws against scipy, smoothing against the discrete moving average, NumPy
against CasADi; and of the thesis' construction (balancecam.construction)
against energy conservation."""

import math

import casadi as ca
import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from balancecam import cam
from balancecam.construction import thesis_cam
from balancecam.errors import UserError
from balancecam.mechanism import tan_pressure_angle

# --------------------------------------------------------------------------
# eccentric circle cam: closed forms
# A disc of radius Rc whose centre sits at (eps, 0) in the cam frame, roller rr,
# follower axis at distance e from the cam centre. In the (u, v) frame of cam
# angle phi the disc centre is (eps cos phi, -eps sin phi); the roller centre
# P = d u + e v lies on the circle of radius rho = Rc + rr about it:
#   d = eps cos phi + sqrt(rho^2 - q^2),  q = e + eps sin phi.
# Pressure angle: angle between the axis and the contact normal (centre -> P),
#   psi = -asin(q / rho) in balancecam's sign convention (positive while rising).
# The pitch curve is the circle of radius rho, the surface the disc of radius Rc.
# --------------------------------------------------------------------------

RC, EPS, RR = 0.040, 0.008, 0.009


def eccentric(phi, e, r0):
    rho = RC + RR
    q, q1, q2 = e + EPS * np.sin(phi), EPS * np.cos(phi), -EPS * np.sin(phi)
    w = np.sqrt(rho**2 - q**2)
    w1 = -q * q1 / w
    w2 = -(q1**2 + q * q2) / w - q**2 * q1**2 / w**3
    d = EPS * np.cos(phi) + w
    s = d - math.sqrt(r0**2 - e**2)
    return s, -EPS * np.sin(phi) + w1, -EPS * np.cos(phi) + w2, -np.arcsin(q / rho)


@pytest.mark.parametrize("e", [0.0, 0.006, -0.004])
def test_eccentric_cam_closed_forms(e):
    r0 = 0.045  # any base pitch radius: it only shifts the lift origin
    phi = np.linspace(0, 2 * np.pi, 721)
    s, s1, s2, psi = eccentric(phi, e, r0)
    # exact closed forms, so only rounding error is allowed
    np.testing.assert_allclose(cam.pressure_angle(s, s1, r0, e), psi, atol=1e-12)
    np.testing.assert_allclose(cam.pitch_curvature_radius(s, s1, s2, r0, e), RC + RR, rtol=1e-10)
    np.testing.assert_allclose(cam.surface_curvature_radius(s, s1, s2, r0, RR, e), RC, rtol=1e-9)
    x, y = cam.cam_surface(phi, s, s1, r0, RR, e)
    np.testing.assert_allclose(np.hypot(x - EPS, y), RC, rtol=1e-12)
    px, py = cam.pitch_point(phi, s, r0, e)
    np.testing.assert_allclose(np.hypot(px - EPS, py), RC + RR, rtol=1e-12)
    np.testing.assert_allclose(cam.pitch_radius(s, r0, e), np.hypot(px, py), rtol=1e-12)


@pytest.mark.parametrize("e", [0.0, 0.006, -0.004])
def test_mechanism_pressure_angle_tangent_is_the_cams(e):
    # the mechanism's tan(psi) (crank-angle derivative, gear ratio) against the same closed form
    r0, g = 0.045, 2.0
    phi = np.linspace(0, 2 * np.pi, 721)
    s, s1, _, psi = eccentric(phi, e, r0)
    np.testing.assert_allclose(tan_pressure_angle(s, s1 / g, r0, g, e), np.tan(psi), rtol=1e-10, atol=1e-14)


def test_eccentric_cam_max_pressure_angle_from_fitted_law():
    # radial follower: max |psi| = asin(eps / (Rc + rr)) (closed form above at phi = 90 deg).
    # Fourier fit with 40 harmonics of the smooth lift: spectral accuracy, 1e-9 rad.
    phi = 2 * np.pi * np.arange(256) / 256
    s = eccentric(phi, 0.0, 0.045)[0]
    law = cam.PeriodicLift.from_samples(phi, s, cam.FourierSeries(40))
    chk = cam.profile_check(law, 0.045, RR, 0.0, n_samples=3600)
    np.testing.assert_allclose(chk["max_abs_pressure_angle_deg"], np.degrees(np.arcsin(EPS / (RC + RR))),
                               atol=1e-6)
    np.testing.assert_allclose(chk["min_convex_surface_curvature_radius_m"], RC, rtol=1e-6)
    # surface radius extremes of the disc: Rc - eps and Rc + eps
    np.testing.assert_allclose(chk["base_circle_radius_m"], RC - EPS, rtol=1e-6)
    np.testing.assert_allclose(chk["outer_radius_m"], RC + EPS, rtol=1e-6)
    assert not chk["undercut"]


# --------------------------------------------------------------------------
# geometric contact: a roller rolled around the finely sampled surface
# --------------------------------------------------------------------------


def roller_lift(points, phis, roller_radius, offset, base_radius):
    """Lift at which a roller on the follower axis rests on a point cloud.

    Independent of balancecam's formulas: rotate the cam by -phi so that the
    follower axis is the x axis shifted to y = offset, and take the lowest
    roller-centre height x_c that keeps every point outside the roller,
    x_c = max(p_x + sqrt(r^2 - (p_y - e)^2)) over points with |p_y - e| <= r.
    """
    out = np.empty(len(phis))
    for i, ph in enumerate(phis):
        c, s = math.cos(ph), math.sin(ph)
        qx = c * points[:, 0] + s * points[:, 1]
        qy = -s * points[:, 0] + c * points[:, 1] - offset
        m = np.abs(qy) <= roller_radius
        out[i] = np.max(qx[m] + np.sqrt(roller_radius**2 - qy[m] ** 2))
    return out - math.sqrt(base_radius**2 - offset**2)


@pytest.mark.parametrize("offset", [0.0, 0.007])
def test_surface_keeps_roller_tangent_at_designed_lift(offset):
    r0, rr = 0.05, 0.008
    nodes = 2 * np.pi * np.arange(36) / 36
    s_nodes = 0.006 * np.sin(nodes) + 0.003 * np.cos(2 * nodes) - 0.002 * np.sin(3 * nodes + 0.4)
    law = cam.PeriodicLift(cam.PeriodicSpline.uniform(36), s_nodes)
    phi = np.linspace(0, 2 * np.pi, 40000, endpoint=False)
    s, s1 = law(phi)[:2]
    pts = np.column_stack(cam.cam_surface(phi, s, s1, r0, rr, offset))
    deg = np.radians(np.arange(360.0))
    got = roller_lift(pts, deg, rr, offset, r0)
    # sampling at ~8 um: the gap between roller and surface next to the contact is
    # ~ds^2/2 (1/rho_s + 1/r) < 1e-8 m, so 1e-7 m is a safe bound
    np.testing.assert_allclose(got, law(deg)[0], atol=1e-7)


def test_undercut_detected_where_surface_reverses():
    # a sharp lobe with a large roller: the offset curve folds back (its
    # tangent reverses against the pitch curve's) exactly where 1 - rr*kappa_p < 0
    r0, rr = 0.02, 0.015
    phi = np.linspace(0, 2 * np.pi, 20000, endpoint=False)
    law = cam.FourierSeries(3)
    coef = np.array([0.0, 0.0, 0.0, 0.008, 0.0, 0.0, 0.0])  # s = 8 mm cos(3 phi)
    s, s1, s2, _ = law.evaluate(coef, phi)
    margin = cam.undercut_margin(s, s1, s2, r0, rr)
    x, y = cam.cam_surface(phi, s, s1, r0, rr)
    px, py = cam.pitch_point(phi, s, r0)
    dc = np.column_stack([np.gradient(x), np.gradient(y)])
    dp = np.column_stack([np.gradient(px), np.gradient(py)])
    reversed_ = np.einsum("ij,ij->i", dc, dp) < 0
    assert margin.min() < 0 and reversed_.any()
    inside = np.abs(margin) > 0.05  # away from the fold edges where the finite differences blur
    np.testing.assert_array_equal(reversed_[inside], (margin < 0)[inside])
    chk = cam.profile_check(lambda p: law.evaluate(coef, p), r0, rr)
    assert chk["undercut"]
    chk_ok = cam.profile_check(lambda p: law.evaluate(coef, p), r0, 0.002)
    assert not chk_ok["undercut"]


# --------------------------------------------------------------------------
# lift laws
# --------------------------------------------------------------------------


@pytest.mark.parametrize("uniform", [True, False])
def test_periodic_spline_matches_scipy(uniform):
    rng = np.random.default_rng(3)
    knots = 2 * np.pi * np.arange(24) / 24 if uniform else np.sort(rng.uniform(0, 2 * np.pi, 17))
    y = rng.normal(size=knots.size)
    sp = cam.PeriodicSpline(tuple(knots))
    ref = CubicSpline(np.append(knots, knots[0] + 2 * np.pi), np.append(y, y[0]), bc_type="periodic")
    phi = np.linspace(-3, 9, 500)
    pw = np.mod(phi - knots[0], 2 * np.pi) + knots[0]
    for k, (val, mat) in enumerate(zip(sp.evaluate(y, phi), sp.matrices(phi))):
        # same spline by a second implementation; rounding only (values O(1), derivatives O(100))
        np.testing.assert_allclose(val, ref(pw, k), atol=1e-10)
        np.testing.assert_allclose(mat @ y, ref(pw, k), atol=1e-10)  # the NLP's operator form
    np.testing.assert_allclose(sp.fit(knots, y), y, atol=1e-12)


def test_fourier_series_derivatives_and_fit():
    phi = np.linspace(0, 2 * np.pi, 100, endpoint=False)
    f = cam.FourierSeries(4)
    c = np.array([0.1, 0.2, 0.0, -0.05, 0.01, 0.0, 0.3, 0.0, -0.02])  # a0, a1..a4, b1..b4
    s, s1, s2, s3 = f.evaluate(c, phi)
    ref = (0.1 + 0.2 * np.cos(phi) - 0.05 * np.cos(3 * phi) + 0.01 * np.cos(4 * phi)
           + 0.3 * np.sin(2 * phi) - 0.02 * np.sin(4 * phi))
    ref1 = -0.2 * np.sin(phi) + 0.15 * np.sin(3 * phi) - 0.04 * np.sin(4 * phi) + 0.6 * np.cos(2 * phi) \
        - 0.08 * np.cos(4 * phi)
    ref3 = 0.2 * np.sin(phi) - 27 * 0.05 * np.sin(3 * phi) + 64 * 0.01 * np.sin(4 * phi) \
        - 8 * 0.3 * np.cos(2 * phi) + 64 * 0.02 * np.cos(4 * phi)
    np.testing.assert_allclose(s, ref, atol=1e-14)
    np.testing.assert_allclose(s1, ref1, atol=1e-13)
    np.testing.assert_allclose(s3, ref3, atol=1e-12)
    np.testing.assert_allclose(f.fit(phi, ref), c, atol=1e-13)


def test_bad_knots_raise():
    with pytest.raises(UserError):
        cam.PeriodicSpline((0.0, 1.0, 1.0, 2.0))
    with pytest.raises(UserError):
        cam.FourierSeries(0)


# --------------------------------------------------------------------------
# numpy vs casadi
# --------------------------------------------------------------------------


def test_numpy_and_casadi_agree():
    n = 24
    sp = cam.PeriodicSpline.uniform(n)
    phi = np.linspace(0, 2 * np.pi, 50, endpoint=False)
    rng = np.random.default_rng(7)
    y = 0.004 * rng.normal(size=n)
    Y = ca.SX.sym("y", n)
    r0, rr, e = 0.05, 0.008, 0.003
    s, s1, s2, s3 = sp.evaluate(Y, phi)
    ph = ca.DM(phi)
    exprs = [s, s1, s2, s3, cam.pressure_angle(s, s1, r0, e), cam.pitch_curvature(s, s1, s2, r0, e),
             cam.undercut_margin(s, s1, s2, r0, rr, e, 0.01), cam.pitch_radius(s, r0, e),
             *cam.cam_surface(ph, s, s1, r0, rr, e), *cam.pitch_point(ph, s, r0, e)]
    fn = ca.Function("f", [Y], exprs)
    got = [np.array(v).ravel() for v in fn(y)]
    sn, s1n, s2n, s3n = sp.evaluate(y, phi)
    want = [sn, s1n, s2n, s3n, cam.pressure_angle(sn, s1n, r0, e), cam.pitch_curvature(sn, s1n, s2n, r0, e),
            cam.undercut_margin(sn, s1n, s2n, r0, rr, e, 0.01), cam.pitch_radius(sn, r0, e),
            *cam.cam_surface(phi, sn, s1n, r0, rr, e), *cam.pitch_point(phi, sn, r0, e)]
    for g, w in zip(got, want):
        np.testing.assert_allclose(g, w, rtol=1e-12, atol=1e-15)  # same arithmetic, rounding only
    # Fourier basis, smoothing with symbolic samples and symbolic width, moving average
    f = cam.FourierSeries(5)
    C = ca.SX.sym("c", f.n_params)
    c = rng.normal(size=f.n_params)
    np.testing.assert_allclose(np.array(ca.Function("g", [C], [f.evaluate(C, phi)[2]])(c)).ravel(),
                               f.evaluate(c, phi)[2], rtol=1e-12, atol=1e-14)
    X, W = ca.SX.sym("x", 72), ca.SX.sym("w")
    x = rng.normal(size=72)
    sm = ca.Function("h", [X, W], [cam.smooth_periodic(X, W, "box", 720.0, -5.0),
                                   cam.smooth_periodic(X, W, "gaussian", 720.0),
                                   cam.moving_average(X, 12)])
    a, b, m = (np.array(v).ravel() for v in sm(x, 120.0))
    np.testing.assert_allclose(a, cam.smooth_periodic(x, 120.0, "box", 720.0, -5.0), atol=1e-12)
    np.testing.assert_allclose(b, cam.smooth_periodic(x, 120.0, "gaussian", 720.0), atol=1e-12)
    np.testing.assert_allclose(m, cam.moving_average(x, 12), atol=1e-12)


# --------------------------------------------------------------------------
# smoothing
# --------------------------------------------------------------------------


def test_moving_average_matches_matlab_documentation():
    # MATLAB movmean documentation, "Centered Moving Average of Vector": movmean(A, 3)
    a = np.array([4, 8, 6, -1, -2, -3, -1, 3, 4, 5], dtype=float)
    want = [6.0, 6.0, 13 / 3, 1.0, -2.0, -2.0, -1 / 3, 2.0, 4.0, 4.5]
    np.testing.assert_allclose(cam.moving_average(a, 3, "shrink"), want, rtol=1e-12)
    # even window: k/2 before, k/2 - 1 after (MATLAB: "centered about the current and previous elements")
    np.testing.assert_allclose(cam.moving_average(a, 4, "shrink")[4], np.mean(a[2:6]), rtol=1e-12)
    np.testing.assert_allclose(cam.moving_average(a, 4, "periodic")[0], np.mean(a[[8, 9, 0, 1]]), rtol=1e-12)


def test_box_kernel_vs_discrete_moving_average():
    # 72 samples at 10 deg crank over 720 deg, harmonic n (cycles per 720 deg), step D = 2 pi / 72.
    # Discrete 12-point movmean of cos(n t): Dirichlet factor sin(6 n D) / (12 sin(n D / 2)),
    # window centred at t - D/2 (geometric series). Continuous 120-deg box centred at t - D/2:
    # sin(6 n D) / (6 n D). Both are checked against these closed forms (rounding tolerance).
    t = 2 * np.pi * np.arange(72) / 72  # cycle phase: 720 deg crank -> 2 pi
    step = 2 * np.pi / 72
    for n in range(1, 36):
        x = np.cos(n * t + 0.3)
        dirichlet = math.sin(6 * n * step) / (12 * math.sin(n * step / 2))
        sinc = math.sin(6 * n * step) / (6 * n * step)
        shifted = np.cos(n * (t - step / 2) + 0.3)
        np.testing.assert_allclose(cam.moving_average(x, 12), dirichlet * shifted, atol=1e-12)
        np.testing.assert_allclose(cam.smooth_periodic(x, 120.0, "box", 720.0, -5.0), sinc * shifted, atol=1e-12)
    # how far apart: the two factors differ by (nD/2)/sin(nD/2) - 1, 0.13 % at n = 1 and
    # 1.2 % at n = 3; both vanish at n = 6, 12, ...; on a signal with 1/n harmonics the
    # results agree to 0.12 % of the signal range (measured; bound 0.5 %). Without the
    # half-step shift they differ by 4 % (the 5 deg lag of MATLAB's even window).
    rng = np.random.default_rng(0)
    sig = sum(rng.normal() / n * np.cos(n * t + rng.uniform(0, 6)) for n in range(1, 13))
    d = cam.moving_average(sig, 12) - cam.smooth_periodic(sig, 120.0, "box", 720.0, -5.0)
    assert np.abs(d).max() < 0.005 * np.ptp(sig)
    assert cam.equivalent_points(120.0, 10.0) == 12.0


def test_gaussian_and_box_factors():
    # box: sinc(n w / 2) (w in rad per 2 pi); gaussian of equal variance: exp(-(n w)^2 / 24)
    n = np.arange(1, 10)
    np.testing.assert_allclose(cam.smoothing_factor(n, 0.5, "box"), np.sin(n * 0.25) / (n * 0.25), rtol=1e-14)
    np.testing.assert_allclose(cam.smoothing_factor(n, 0.5, "gaussian"), np.exp(-(n * 0.5) ** 2 / 24), rtol=1e-14)
    x = np.random.default_rng(2).normal(size=60)
    # a smoothing kernel of unit area keeps the mean (DC factor 1)
    np.testing.assert_allclose(cam.smooth_periodic(x, 1.0, "gaussian").mean(), x.mean(), atol=1e-14)


# --------------------------------------------------------------------------
# the thesis' construction
# --------------------------------------------------------------------------

# thesis Table 7 spring rate, base and roller radius; a preload of 600 N instead of 242 N:
# with 242 N the spring can give back only P^2/(2k) = 1.2 J below its starting point,
# less than the synthetic torque below asks for (the spring force would go negative)
K, P, R0, RROLL = 24.2e3, 600.0, 0.05, 0.008


def torque_profile(theta):
    """A zero-mean, GX120-like crank torque [N m] over 720 deg (peak after firing TDC)."""
    return 0.25 * (6.0 * np.cos(theta / 2 - 3.3) + 4.0 * np.cos(theta - 0.6) + 2.5 * np.cos(1.5 * theta + 0.2)
            + 1.5 * np.sin(2 * theta))


def torque_work(theta):
    """Exact integral of :func:`torque_profile` from 0 [J]."""
    f = lambda t: 0.25 * (12.0 * np.sin(t / 2 - 3.3) + 4.0 * np.sin(t - 0.6) + 2.5 / 1.5 * np.sin(1.5 * t + 0.2)
                   - 0.75 * np.cos(2 * t))
    return f(theta) - f(0.0)


@pytest.mark.parametrize("convention, factor", [("energy", 1.0), ("thesis", 0.5)])
def test_thesis_construction_conserves_energy(convention, factor):
    deg = np.arange(0, 720, 1.0)
    res = thesis_cam(deg, torque_profile(np.radians(deg)), K, P, R0, RROLL, step_deg=1.0,
                     gear_ratio=2.0, torque_convention=convention, smoothing="none")
    lift = res.lift_m
    # discrete identity of Eq. 107: F_s(r_{i-1}) (r_i - r_{i-1}) = T_cam,i dphi (rounding only)
    fs = K * lift[:-1] + P
    np.testing.assert_allclose(fs * np.diff(res.radius_m), res.torque_cam_Nm[1:] * np.radians(0.5),
                               rtol=1e-10, atol=1e-14)
    # stored energy vs the exact crank work (energy convention) or half of it (thesis
    # convention, g = 2). Euler error: k/2 sum(dr^2) plus the right-endpoint Riemann
    # error of the work sum, together well below 0.5 % of the energy range at 1 deg.
    w = factor * torque_work(res.crank_angle_rad)
    np.testing.assert_allclose(res.stored_energy_J, w, atol=5e-3 * np.ptp(w))
    # ... and first order: at a 10 deg step the error is ~10x larger, not smaller
    coarse = thesis_cam(deg, torque_profile(np.radians(deg)), K, P, R0, RROLL, step_deg=10.0,
                        torque_convention=convention, smoothing="none")
    e1 = np.abs(res.stored_energy_J - w).max()
    e10 = np.abs(coarse.stored_energy_J - factor * torque_work(coarse.crank_angle_rad)).max()
    assert 4 * e1 < e10 < 20 * e1


def test_thesis_construction_closure_and_reporting():
    deg = np.arange(0, 720, 5.0)
    tq = torque_profile(np.radians(deg)) + 1.0  # a mean load of 1 N m
    res = thesis_cam(deg, tq, K, P, R0, RROLL)  # Table 7: 10 deg step, 12-point movmean
    assert res.radius_m.size == 73 and res.lift_law.basis.n_params == 72
    np.testing.assert_allclose(res.mean_torque_removed_Nm, 1.0, rtol=1e-9)  # zero-mean profile + 3
    # closure: with the mean removed the cam nearly closes; the residual is the Euler
    # error k/2 sum dr^2 / F_s ~ micrometres, far below 1 mm, and it is reported
    assert abs(res.closure_error_m) < 1e-3
    np.testing.assert_allclose(res.detrend_m, res.closure_error_m, rtol=0)
    # without subtracting the mean, 1 N m x 4 pi rad = 12.6 J goes into the spring: it cannot close
    open_ = thesis_cam(deg, tq, K, P, R0, RROLL, subtract_mean=False, torque_convention="energy")
    u_end = P * open_.closure_error_m + 0.5 * K * open_.closure_error_m**2
    np.testing.assert_allclose(u_end, 1.0 * 4 * np.pi, rtol=0.05)  # Euler at 10 deg, a few %
    # the fitted law passes through the detrended nodes
    n = np.arange(72)
    np.testing.assert_allclose(res.lift_law(res.cam_angle_rad[:-1])[0],
                               res.lift_m[:-1] - res.closure_error_m * n / 72, atol=1e-12)
    # Eq. 110-111: each surface point is one roller radius from its pitch point
    np.testing.assert_allclose(np.hypot(*(res.surface_xy_m - res.pitch_xy_m).T), RROLL, rtol=1e-12)
    for key in ("max_abs_pressure_angle_deg", "min_convex_surface_curvature_radius_m", "undercut"):
        assert key in res.check
    np.testing.assert_allclose(res.check["min_spring_force_N"], K * res.lift_m.min() + P, rtol=1e-12)
    assert res.check["spring_force_positive"]
    # the thesis' own preload of 242 N cannot give back 4 x more energy than P^2/(2k):
    # the spring force goes through zero and that is reported
    weak = thesis_cam(deg, 4 * tq, K, 242.0, R0, RROLL)
    assert not weak.check["spring_force_positive"]
    with pytest.raises(UserError):
        thesis_cam(deg, tq, K, P, R0, RROLL, step_deg=7.0)
    with pytest.raises(UserError):
        thesis_cam(deg, tq, K, P, R0, RROLL, torque_convention="bogus")


def test_thesis_smoothing_options_agree():
    # the continuous box of 120 deg (centred like movmean) reproduces the 12-point
    # movmean construction: the lifts differ by 0.05 % of their range (measured; bound 0.5 %)
    deg = np.arange(0, 720, 10.0)
    rng = np.random.default_rng(5)
    tq = torque_profile(np.radians(deg)) + 0.2 * rng.normal(size=deg.size)
    a = thesis_cam(deg, tq, K, P, R0, RROLL, smoothing="movmean")
    b = thesis_cam(deg, tq, K, P, R0, RROLL, smoothing="box")
    assert np.abs(a.lift_m - b.lift_m).max() < 0.005 * np.ptp(a.lift_m)
