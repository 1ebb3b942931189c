"""Slider-crank kinematics: exact vs the thesis' series form (Eq. 49–52), derivatives, CasADi."""

import casadi as ca
import numpy as np
import pytest

from balancecam.engine import kinematics as kin

R, L = 0.02175, 0.073  # GX120, thesis Table 3


def test_series_error_is_third_order_in_r_over_l():
    # Closed form: x_exact − x_series = −r λ³ sin⁴θ / 8 + O(r λ⁵) (binomial series of the root).
    # At λ = 0.02 the O(λ⁵) remainder is 1e-3 of the leading term, so 1 % is generous.
    for lam in (0.02, 0.05):
        e = kin.series_error(lam * 0.05, 0.05)
        np.testing.assert_allclose(e["max_position_error_m"], e["leading_term_m"], rtol=1e-2)
    # halving λ at fixed r divides the error by ~8 (third order); 5 % allows the λ⁵ term at λ = 0.3
    e1, e2 = kin.series_error(R, L), kin.series_error(R, 2 * L)
    np.testing.assert_allclose(e1["max_position_error_m"] / e2["max_position_error_m"], 8.0, rtol=0.05)


def test_gx120_series_error_size():
    # r λ³/8 = 0.072 mm for Table 3's crank; the O(λ⁵) terms add ~5 % at λ = 0.298
    e = kin.series_error(R, L)
    np.testing.assert_allclose(e["max_position_error_m"], e["leading_term_m"], rtol=0.06)
    assert e["relative_position_error"] < 0.005


@pytest.mark.parametrize("method", ["exact", "series"])
def test_derivatives_match_finite_differences(method):
    # central differences on a fine periodic grid: O(h²) ≈ 1e-9 relative, tolerance 1e-6
    th = np.linspace(0, 2 * np.pi, 20000, endpoint=False)
    h = th[1] - th[0]
    x = kin.piston_position(th, R, L, method)
    v = kin.piston_velocity_factor(th, R, L, method)
    a = kin.piston_acceleration_factor(th, R, L, method)
    np.testing.assert_allclose((np.roll(x, -1) - np.roll(x, 1)) / (2 * h), v, atol=1e-6 * R)
    np.testing.assert_allclose((np.roll(v, -1) - np.roll(v, 1)) / (2 * h), a, atol=1e-6 * R)


def test_series_velocity_is_eq7_factor():
    # Eq. 50 (series) and Eq. 7 are the same: r(sinθ + λ/2 sin2θ) = r sinθ(1 + λ cosθ); exact identity
    th = np.linspace(0, 4 * np.pi, 721)
    np.testing.assert_allclose(-kin.piston_velocity_factor(th, R, L, "series"),
                               R * np.sin(th) * (1 + R / L * np.cos(th)), rtol=0, atol=1e-15)


def test_volume_end_points():
    # V(TDC) = V_c and V(BDC) = V_c + V_d by definition of ε; Fig. 48 reads ~20e-6 and ~140e-6 m³
    vc = kin.clearance_volume(0.06, 0.0435, 8.3)
    v = kin.cylinder_volume(np.array([0.0, np.pi]), 0.06, 0.0435, L, 8.3)
    np.testing.assert_allclose(v, [vc, vc + kin.displaced_volume(0.06, 0.0435)], rtol=1e-12)
    np.testing.assert_allclose(v[1], 140e-6, rtol=0.01)
    np.testing.assert_allclose(v[1] / v[0], 8.3, rtol=1e-12)


@pytest.mark.parametrize("fn", [kin.piston_position, kin.piston_velocity_factor, kin.piston_acceleration_factor,
                                kin.rod_angle_tangent, kin.rod_angular_rate_factor])
def test_casadi_and_numpy_agree(fn):
    # the same function builds a CasADi expression; evaluated it must equal the NumPy number
    t = ca.SX.sym("t")
    for method in ("exact", "series"):
        f = ca.Function("f", [t], [fn(t, R, L, method)])
        for th in (0.3, 2.0, 4.5):
            np.testing.assert_allclose(float(f(th)), fn(np.array(th), R, L, method), rtol=1e-12)


def test_unknown_method_rejected():
    with pytest.raises(ValueError, match="exact"):
        kin.piston_position(0.0, R, L, "taylor")


def test_eq52_equals_eq7_torque():
    # x tan β = −dx/dθ exactly (sine rule / virtual work): Eq. 52's form and Eq. 7's form of the
    # crank torque per unit pin force agree to round-off with the exact kinematics, and the two
    # printed series forms (Eq. 52, Eq. 7) agree to O(r λ²) (the truncations differ)
    th = np.linspace(0, 2 * np.pi, 1441)
    np.testing.assert_allclose(kin.mechanism_torque_factor(th, R, L, "exact"),
                               -kin.piston_velocity_factor(th, R, L, "exact"), atol=1e-15)
    lam = R / L
    d = kin.mechanism_torque_factor(th, R, L, "series") + kin.piston_velocity_factor(th, R, L, "series")
    assert np.abs(d).max() < R * lam ** 2
