"""Tests of balancecam.elements.fatigue against Shigley's worked examples.

Outside values (Budynas & Nisbett, Shigley's Mechanical Engineering Design):
* 9th ed. (2011) Example 6-3, p. 288: machined steel, S_ut = 520 MPa -> k_a = 0.860;
* 9th ed. Example 6-4: a 32 mm shaft in bending: k_b = 0.858 rotating, 0.954 non-rotating (d_e = 0.370 d);
* 9th ed. Example 6-8, p. 298: 1015 HR machined to 1 in, reversed axial, 99 % reliability, S_ut at
  temperature 49 kpsi -> k_a = 0.963, k_c = 0.85, k_e = 0.814, S_e = 16.3 kpsi;
* 10th ed. Example 6-6: S_ut 690 MPa, 3 mm fillet (K_t 1.65) -> q = 0.847 (Neuber), K_f = 1.55;
* 8th ed. instructor's solution manual, Problem 7-1(d): K_f 2.2, K_fs 1.8, M_a 600, T_a 400, M_m 500,
  T_m 300 lbf in, S_e 30 kpsi, S_ut 100 kpsi, n = 2 -> d = 1.073 in (DE-Goodman).
The books print three significant figures, hence rtol 3e-3 unless stated.
"""

import casadi as ca
import numpy as np
import pytest

from balancecam.elements import fatigue as f
from balancecam.errors import UserError

KPSI = 6.894757293168e6
IN = 0.0254
LBF_IN = 0.1129848290276167


def test_surface_factor_example_6_3():
    np.testing.assert_allclose(f.surface_factor(520e6, "machined"), 0.860, rtol=3e-3)
    np.testing.assert_allclose(f.surface_factor(520e6, "as-forged"), 0.540, rtol=3e-3)   # the text's forged remark
    with pytest.raises(UserError, match="surface finish"):
        f.surface_factor(520e6, "polished")


def test_size_factor_example_6_4_and_closed_forms():
    np.testing.assert_allclose(f.size_factor(0.032), 0.858, rtol=3e-3)
    np.testing.assert_allclose(f.size_factor(f.equivalent_diameter_nonrotating(0.032)), 0.954, rtol=3e-3)
    assert f.size_factor(0.00762) == pytest.approx(1.0, abs=1e-12)        # (d/7.62)^-0.107 at 7.62 mm
    assert f.size_factor(0.02, "axial") == 1.0
    with pytest.raises(UserError, match="2.79-254 mm"):
        f.size_factor(0.3)


def test_endurance_limit_example_6_8():
    se = f.endurance_limit(49.0 * KPSI, "machined", 1.0 * IN, loading="axial", reliability=0.99)
    np.testing.assert_allclose(f.surface_factor(49.0 * KPSI, "machined"), 0.963, rtol=3e-3)
    np.testing.assert_allclose(se / KPSI, 16.3, rtol=3e-3)
    assert f.rotating_beam_endurance_limit(1600e6) == pytest.approx(700e6)       # Eq. 6-8 cap


def test_temperature_factor_is_one_at_room_temperature():
    # the fourth-order fit of Table 6-4 passes through S_T/S_RT = 1.000 at 70 °F: an independent check of its
    # five coefficients (a wrong digit moves it by more than 1e-3)
    np.testing.assert_allclose(f.temperature_factor((70.0 - 32.0) * 5 / 9 + 1e-9), 1.0, atol=1e-3)
    # Table 6-4 at 500 and 600 °F, 0.995 and 0.963 (quoted in the 9th ed. Example 6-8); the fit is within 0.005
    np.testing.assert_allclose(f.temperature_factor((500.0 - 32.0) * 5 / 9), 0.995, atol=5e-3)
    np.testing.assert_allclose(f.temperature_factor((600.0 - 32.0) * 5 / 9), 0.963, atol=5e-3)


def test_notch_example_6_6():
    q = f.notch_sensitivity(690e6, 0.003)
    np.testing.assert_allclose(q, 0.8468, rtol=1e-3)          # the 10th-ed. worksheet value, Eq. 6-34/6-35a
    np.testing.assert_allclose(f.fatigue_notch_factor(1.65, q), 1.55, rtol=3e-3)
    with pytest.raises(UserError, match="notch radius"):
        f.notch_sensitivity(690e6, 0.0)


def test_de_goodman_problem_7_1d():
    d = 1.073 * IN
    n = f.de_goodman_safety_factor(d, 600 * LBF_IN, 500 * LBF_IN, 400 * LBF_IN, 300 * LBF_IN, 2.2, 1.8,
                                   30.0 * KPSI, 100.0 * KPSI)
    np.testing.assert_allclose(n, 2.0, rtol=3e-3)              # d printed to 4 figures: n ∝ d³, 0.14 %


def test_goodman_reversed_and_casadi():
    assert f.goodman_safety_factor(100e6, 0.0, 250e6, 600e6) == pytest.approx(2.5, rel=1e-12)
    sa, sm = ca.SX.sym("sa"), ca.SX.sym("sm")
    fn = ca.Function("n", [sa, sm], [f.goodman_safety_factor(sa, sm, 250e6, 600e6)])
    np.testing.assert_allclose(float(fn(100e6, 60e6)), 1.0 / (0.4 + 0.1), rtol=1e-12)
    assert f.amplitude_and_mean([-11.9, 23.0, 5.0]) == pytest.approx((17.45, 5.55), rel=1e-12)
