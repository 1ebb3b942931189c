"""Tests of the arc-spline fit (balancecam.cam.biarc) and of the roller rolled over exported outlines
(balancecam.cam.rolling), against exact curves and closed forms.

Closed form used throughout: a circular cam of radius R whose centre sits at eccentricity
epsilon from the shaft, under a radial translating roller follower of radius r. The roller
centre stays at R + r from the circle's centre, so the follower is a slider crank with crank
epsilon and connecting rod l = R + r. With the follower axis at cam angle phi and the centre at
polar angle 0:

    x(phi)   = epsilon cos phi + sqrt(l^2 - epsilon^2 sin^2 phi)
    x''(phi) = -epsilon cos phi - epsilon^2 cos 2phi / sqrt(l^2 - epsilon^2 sin^2 phi)
               - epsilon^4 sin^2 2phi / (4 (l^2 - epsilon^2 sin^2 phi)^(3/2))

(the exact slider-crank piston position, Heywood, *Internal Combustion Engine Fundamentals*,
McGraw-Hill, 1988, Eq. 2.5; the acceleration per rad^2 by differentiating it twice by hand).
The lift is s = x - (epsilon + l) for a base pitch radius R0 = epsilon + l (lift 0 at phi = 0).
"""

import math

import numpy as np
import pytest

from balancecam.cam.biarc import ArcSpline, arc_through, biarc, chain_arcs, fit_biarcs, joint_defects
from balancecam.cam.rolling import roll_arcs, roll_parametric, roll_polyline

EPS, R, RR = 0.006, 0.030, 0.010
L = R + RR


def slider_crank(phi, eps=EPS, rod=L):
    D = rod ** 2 - eps ** 2 * np.sin(phi) ** 2
    x = eps * np.cos(phi) + np.sqrt(D)
    a = -eps * np.cos(phi) - eps ** 2 * np.cos(2 * phi) / np.sqrt(D) - eps ** 4 * np.sin(2 * phi) ** 2 / (4 * D ** 1.5)
    return x - (eps + rod), a


def eccentric_circle(n=4001):
    t = np.linspace(0.0, 2.0 * np.pi, n)
    return np.column_stack([EPS + R * np.cos(t), R * np.sin(t)]), t + 0.5 * np.pi


def ellipse(n, a=0.04, b=0.025):
    t = 2.0 * np.pi * np.arange(n) / n
    pts = np.column_stack([a * np.cos(t), b * np.sin(t)])
    theta = np.arctan2(b * np.cos(t), -a * np.sin(t))
    return pts, theta


def distance_to_ellipse(q, a=0.04, b=0.025):
    """Exact distance of points q from the ellipse: Newton on the foot-point condition
    (q - E(t)) . E'(t) = 0, started from the nearest of 4096 samples."""
    t0 = 2.0 * np.pi * np.arange(4096) / 4096
    e0 = np.column_stack([a * np.cos(t0), b * np.sin(t0)])
    t = t0[np.argmin(((q[:, None, :] - e0[None]) ** 2).sum(-1), axis=1)]
    for _ in range(30):
        ex, ey = a * np.cos(t), b * np.sin(t)
        dx, dy = -a * np.sin(t), b * np.cos(t)
        f = (q[:, 0] - ex) * dx + (q[:, 1] - ey) * dy
        df = -(dx * dx + dy * dy) + (q[:, 0] - ex) * (-ex) + (q[:, 1] - ey) * (-ey)
        t = t - f / df
    return np.hypot(q[:, 0] - a * np.cos(t), q[:, 1] - b * np.sin(t))


def distance_to_arc(q, centre, radius, a0, a1):
    """Distance of points q from the counter-clockwise arc of (centre, radius) from angle a0 to a1
    (written for the test from the arc's definition, not the module's)."""
    d = q - centre
    ang = np.mod(np.arctan2(d[:, 1], d[:, 0]) - a0, 2 * np.pi)
    inside = ang <= np.mod(a1 - a0, 2 * np.pi)
    p0 = centre + radius * np.array([math.cos(a0), math.sin(a0)])
    p1 = centre + radius * np.array([math.cos(a1), math.sin(a1)])
    ends = np.minimum(np.hypot(*(q - p0).T), np.hypot(*(q - p1).T))
    return np.where(inside, np.abs(np.hypot(*d.T) - radius), ends)


def arc_angles(arcs):
    """(centre, radius, a0, a1) of each arc, counter-clockwise, from the chain's own start/end points."""
    out = []
    c, r, s, e = arcs.centre, arcs.radius, arcs.start, arcs.end
    for k in range(len(arcs)):
        a, b = np.arctan2(*(s[k] - c[k])[::-1]), np.arctan2(*(e[k] - c[k])[::-1])
        out.append((c[k], r[k], a, b) if arcs.curvature[k] > 0 else (c[k], r[k], b, a))
    return out


def test_biarc_fit_within_tolerance_of_the_exact_curve():
    # an ellipse (curvature radius 15.6 to 64 mm) fitted at a tenth of a 0.05 mm profile tolerance
    tol = 5e-6
    pts, theta = ellipse(8192)
    arcs, knots, dev, _ = fit_biarcs(pts, theta, tol)
    assert dev <= tol
    # arcs -> ellipse: exact foot points of 64 points per arc
    q = arcs.sample(64)
    d_out = distance_to_ellipse(q)
    # ellipse -> arcs: 20000 exact ellipse points against every arc (the test's own arc distance)
    t = np.linspace(0, 2 * np.pi, 20000, endpoint=False)
    e = np.column_stack([0.04 * np.cos(t), 0.025 * np.sin(t)])
    d_in = np.min(np.stack([distance_to_arc(e, *g) for g in arc_angles(arcs)]), axis=0)
    print(f"{len(arcs)} arcs, max distance {max(d_out.max(), d_in.max()) * 1e6:.3f} um")
    # the fit bounds the distance at its 8192 samples; between samples the error function of a
    # biarc varies on the arcs' length scale (mm), so the bound holds there within 1 %
    assert d_out.max() <= 1.01 * tol and d_in.max() <= 1.01 * tol
    # and it is a real fit, not a trivially fine one: a biarc's error grows as h^3, so the arcs are
    # long, tens of them, not thousands
    assert 10 <= len(arcs) <= 200


def test_arc_spline_is_tangent_continuous():
    pts, theta = ellipse(8192)
    arcs, *_ = fit_biarcs(pts, theta, 5e-6)
    gap, kink = joint_defects(arcs)
    assert gap.max() <= 1e-15 and np.abs(kink).max() <= 1e-9
    # and the curvature band keeps every arc's curvature near the curve's
    a, b = 0.04, 0.025
    t = 2.0 * np.pi * np.arange(8192) / 8192
    kappa = a * b / (a * a * np.sin(t) ** 2 + b * b * np.cos(t) ** 2) ** 1.5
    arcs2, _, _, kdev = fit_biarcs(pts, theta, 5e-6, curvature=kappa, curvature_tolerance=1.0)
    assert kdev <= 1.0 and len(arcs2) > len(arcs)
    gap, kink = joint_defects(arcs2)
    assert np.abs(kink).max() <= 1e-9


def test_a_circle_is_exported_as_a_few_exact_arcs():
    pts, theta = eccentric_circle()
    arcs, _, dev, _ = fit_biarcs(pts, theta, 1e-7)
    # the equal-tangent biarc of two points of a circle with the circle's tangents is the circle
    # itself: 4 biarcs of a quarter turn each (the largest turn allowed per biarc), 8 arcs
    assert len(arcs) == 8
    np.testing.assert_allclose(arcs.radius, R, rtol=1e-12)
    np.testing.assert_allclose(arcs.centre, np.tile([EPS, 0.0], (8, 1)), rtol=0, atol=1e-15)
    assert dev <= 1e-15
    np.testing.assert_allclose(arcs.signed_area(), math.pi * R * R, rtol=1e-12)


def test_biarc_joins_end_points_and_tangents():
    rng = np.random.default_rng(3)
    for _ in range(50):
        p0, p1 = rng.normal(size=2), rng.normal(size=2)
        chord = math.atan2(*(p1 - p0)[::-1])
        t0, t1 = chord + rng.uniform(-1, 1), chord + rng.uniform(-1, 1)
        b = biarc(p0, t0, p1, t1)
        np.testing.assert_allclose(b.end[-1], p1, rtol=0, atol=1e-12)
        assert abs(math.remainder(b.end_theta[-1] - t1, 2 * math.pi)) <= 1e-12
        assert abs(math.remainder(b.theta[1] - b.end_theta[0], 2 * math.pi)) <= 1e-12
        np.testing.assert_allclose(b.end[0], b.start[1], rtol=0, atol=1e-12)


def test_three_point_arc_and_chaining_read_back():
    pts, theta = ellipse(4096)
    arcs, *_ = fit_biarcs(pts, theta, 5e-6)
    th, k, ln = arc_through(arcs.start, arcs.midpoints(), arcs.end)
    np.testing.assert_allclose(k, arcs.curvature, rtol=1e-9)
    np.testing.assert_allclose(ln, arcs.length, rtol=1e-9)
    # shuffled and half of them reversed, as a file reader may find them
    rng = np.random.default_rng(0)
    order = rng.permutation(len(arcs))
    flip = rng.random(len(arcs)) < 0.5
    s, m, e = arcs.start[order], arcs.midpoints()[order], arcs.end[order]
    s2 = np.where(flip[:, None], e, s)
    e2 = np.where(flip[:, None], s, e)
    got = chain_arcs(s2, m, e2, 1e-12)
    ref = arcs.canonical()
    np.testing.assert_allclose(got.start, ref.start, rtol=0, atol=1e-15)
    np.testing.assert_allclose(got.curvature, ref.curvature, rtol=1e-9)
    with pytest.raises(ValueError):
        chain_arcs(s2[1:], m[1:], e2[1:], 1e-12)  # one arc missing: not closed


def test_roller_on_an_eccentric_circle_is_the_slider_crank():
    pts, theta = eccentric_circle()
    arcs, *_ = fit_biarcs(pts, theta, 1e-7)
    phi = np.linspace(0.0, 2.0 * np.pi, 20000, endpoint=False)
    r = roll_arcs(arcs, RR, 0.0, EPS + L, phi)
    s, a = slider_crank(phi)
    # exact pieces: both agree to rounding (the lift is ~0.01 m, s'' ~0.007 m/rad^2)
    np.testing.assert_allclose(r["lift_m"], s, rtol=0, atol=1e-15)
    np.testing.assert_allclose(r["accel_m_per_rad2"], a, rtol=0, atol=1e-15)
    assert r["max_slope_jump_m_per_rad"] <= 1e-12


def test_offset_roller_on_an_eccentric_circle():
    # offset follower: d(phi) = eps cos phi + sqrt(l^2 - (e + eps sin phi)^2) (the offset slider crank);
    # s'' against central differences of it, h = 1e-4 rad: truncation h^2 s''''/12 ~ 1e-11 m/rad^2
    e = 0.004
    pts, theta = eccentric_circle()
    arcs, *_ = fit_biarcs(pts, theta, 1e-7)
    phi = np.linspace(0.0, 2.0 * np.pi, 5000, endpoint=False)
    r0 = math.sqrt((EPS + L) ** 2 - e ** 2)
    r = roll_arcs(arcs, RR, e, EPS + L, phi)

    def lift(p):
        return EPS * np.cos(p) + np.sqrt(L ** 2 - (e + EPS * np.sin(p)) ** 2) - r0

    h = 1e-4
    np.testing.assert_allclose(r["lift_m"], lift(phi), rtol=0, atol=1e-15)
    np.testing.assert_allclose(r["accel_m_per_rad2"], (lift(phi + h) - 2 * lift(phi) + lift(phi - h)) / h ** 2,
                               rtol=0, atol=1e-8)


def test_parametric_roll_of_a_circle_is_the_slider_crank():
    t = np.linspace(0.0, 2.0 * np.pi, 3000, endpoint=False)
    c = np.column_stack([np.cos(t), np.sin(t)])
    s_ = np.column_stack([-np.sin(t), np.cos(t)])
    r = roll_parametric(np.array([EPS, 0.0]) + R * c, R * s_, -R * c, -R * s_, RR, 0.0, EPS + L)
    s, a = slider_crank(r["phi_rad"])
    assert r["monotonic"]
    np.testing.assert_allclose(r["lift_m"], s, rtol=0, atol=1e-15)
    np.testing.assert_allclose(r["lift2_m_per_rad2"], a, rtol=0, atol=1e-14)


def brute_force_roller(points, phis, roller_radius, base_radius):
    """The lift at which a radial roller rests on a dense point set: max(p_x + sqrt(r^2 - p_y^2))
    over the points in the cam rotated by -phi (geometric contact, no offsets or pieces)."""
    out = np.empty(len(phis))
    for i, ph in enumerate(phis):
        c, s = math.cos(ph), math.sin(ph)
        qx = c * points[:, 0] + s * points[:, 1]
        qy = -s * points[:, 0] + c * points[:, 1]
        m = np.abs(qy) <= roller_radius
        out[i] = np.max(qx[m] + np.sqrt(roller_radius ** 2 - qy[m] ** 2))
    return out - base_radius


def test_roller_on_chords_follows_the_vertices():
    # a 48-gon inscribed in the eccentric circle: the lift from the pieces (offset segments and the
    # roller's own radius round each vertex) against the brute-force geometric roller on the segments
    # subdivided every 2 um (the subdivision misses the contact by (2e-6)^2 / (8 r) = 5e-11 m)
    t = 2 * np.pi * np.arange(48) / 48
    v = np.column_stack([EPS + R * np.cos(t), R * np.sin(t)])
    phi = np.linspace(0.0, 2.0 * np.pi, 720, endpoint=False)
    r = roll_polyline(v, RR, 0.0, EPS + L, phi)
    dense = ArcSpline.from_polyline(v)
    n = int(np.ceil(dense.length.max() / 2e-6))
    pts = dense.sample(n)
    np.testing.assert_allclose(r["lift_m"], brute_force_roller(pts, phi, RR, EPS + L), rtol=0, atol=1e-10)
    # the roller rolls round each vertex on its own radius (10 mm) instead of the 40 mm pitch
    # circle, so the follower acceleration jumps far beyond the slider crank's
    _, a = slider_crank(phi)
    assert np.abs(r["accel_m_per_rad2"]).max() > 10 * np.abs(a).max()
