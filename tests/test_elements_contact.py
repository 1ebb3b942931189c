"""Tests of balancecam.elements.contact: Hertz line contact and the cam material table.

Outside sources: Johnson, *Contact Mechanics* (1985) §4.2 for the contact
formulas; Shigley's *Mechanical Engineering Design* 10th ed. Eqs. 3-73/3-74 (two
cylinders written with diameters) as an independent second form; Shigley Fig. 14-5
and Mott Fig. 9-19 (AGMA) for the allowable contact stresses. Closed forms are
compared at rtol 1e-12 (pure algebra, only round-off); book numbers at the
rounding the book prints.
"""

import math

import casadi as ca
import numpy as np
import pytest

from balancecam.elements import contact as c
from balancecam.errors import UserError

KSI = 6.894757293168e6


def _casadi_eval(fn, *args):
    """Evaluate fn with CasADi SX symbols substituted by args (second path through the code)."""
    syms = [ca.SX.sym(f"x{i}") for i in range(len(args))]
    f = ca.Function("f", syms, [fn(*syms)])
    return float(f(*args))


def test_effective_modulus_two_steels():
    # Johnson Eq. 4.3 by hand: 1/E* = 2 (1 - 0.09) / 206 GPa -> 113.19 GPa (the brief's "about 113 GPa")
    e = c.effective_modulus(206e9, 0.3, 206e9, 0.3)
    np.testing.assert_allclose(e, 206e9 / (2 * 0.91), rtol=1e-12)
    np.testing.assert_allclose(e / 1e9, 113.2, rtol=1e-3)  # three printed figures


def test_relative_radius_pitch_form_equals_surface_form():
    # 1/R' = 1/rho_s + 1/R_r with rho_s = 1/kappa_p - R_r (Johnson Eq. 4.2 on the surface radius)
    rr = 0.011
    for kappa in (1 / 0.05, 1 / 0.3, -1 / 0.08, -1 / 0.5):
        rho_s = 1.0 / kappa - rr
        direct = 1.0 / (1.0 / rho_s + 1.0 / rr)
        np.testing.assert_allclose(c.relative_radius(kappa, rr), direct, rtol=1e-12)
    assert c.relative_radius(0.0, rr) == rr                    # flat: R' = R_r, rho_s infinite
    assert c.relative_radius(1 / 0.05, rr) < rr < c.relative_radius(-1 / 0.08, rr)


def test_hertz_against_shigley_two_cylinder_form():
    # Shigley 10th ed. Eq. 3-73: b = sqrt(2F/(pi l) * [(1-v1^2)/E1 + (1-v2^2)/E2] / (1/d1 + 1/d2)),
    # Eq. 3-74: p_max = 2F/(pi b l); here d1 = 2 rho_s (cam surface), d2 = 2 R_r.
    n, rr, length, kappa = 850.0, 0.011, 0.012, 1 / 0.045
    e1, v1, e2, v2 = 210e9, 0.3, 206e9, 0.29
    e_star = c.effective_modulus(e1, v1, e2, v2)
    rho_s = 1 / kappa - rr
    b = math.sqrt(2 * n / (math.pi * length) * ((1 - v1**2) / e1 + (1 - v2**2) / e2)
                  / (1 / (2 * rho_s) + 1 / (2 * rr)))
    p = 2 * n / (math.pi * b * length)
    np.testing.assert_allclose(c.hertz_half_width(n, kappa, rr, length, e_star), b, rtol=1e-12)
    np.testing.assert_allclose(c.hertz_line_pressure(n, kappa, rr, length, e_star), p, rtol=1e-12)


def test_hertz_arrays_and_scaling():
    # Johnson Eq. 4.45: p0 grows with sqrt(N), shrinks with sqrt(L)
    n = np.array([100.0, 400.0])
    p = c.hertz_line_pressure(n, 0.0, 0.01, 0.01, 113e9)
    np.testing.assert_allclose(p[1] / p[0], 2.0, rtol=1e-12)


def test_numpy_and_casadi_agree():
    # the optimiser builds these with SX symbols: both paths must give the same number (round-off only)
    args = (206e9, 0.3, 190e9, 0.27)
    np.testing.assert_allclose(_casadi_eval(c.effective_modulus, *args), c.effective_modulus(*args), rtol=1e-12)
    np.testing.assert_allclose(_casadi_eval(c.relative_radius, -12.5, 0.011),
                               c.relative_radius(-12.5, 0.011), rtol=1e-12)
    hargs = (700.0, 18.0, 0.011, 0.01, 113e9)
    np.testing.assert_allclose(_casadi_eval(c.hertz_line_pressure, *hargs), c.hertz_line_pressure(*hargs),
                               rtol=1e-12)
    np.testing.assert_allclose(_casadi_eval(c.hertz_half_width, *hargs), c.hertz_half_width(*hargs), rtol=1e-12)


def test_agma_allowable_in_both_unit_systems():
    # Shigley Fig. 14-5 SI form 2.22 HB + 200 MPa vs Mott Fig. 9-19 0.322 HB + 29.10 ksi: the two printed
    # fits of the same AGMA line agree to their rounding (0.3 %)
    for hb in (150, 250, 350):
        np.testing.assert_allclose(c.agma_through_hardened_contact_Pa(hb), (0.322 * hb + 29.10) * KSI, rtol=3e-3)


def test_material_table_rows():
    need = {"s235", "s355", "c45n", "42crmo4_qt", "c45_induction", "16mncr5_case"}
    assert need <= set(c.CAM_MATERIALS)
    for key, m in c.CAM_MATERIALS.items():
        assert m.key == key and m.source and m.contact_cycles == 1e7
        assert m.allowable_contact_Pa > 3e8 and m.youngs_modulus_Pa == 210e9 and m.density_kg_m3 == 7850.0
        assert m.tensile_strength_Pa > 0
        if not math.isnan(m.yield_strength_Pa):
            assert m.yield_strength_Pa < m.tensile_strength_Pa
            assert m.allowable_key_pressure_Pa == m.yield_strength_Pa
        else:  # no published yield: no key allowable either (never a made-up number)
            assert math.isnan(m.allowable_key_pressure_Pa)
    # only the case-hardened grade lacks a published core yield (its source says so)
    assert [k for k, m in c.CAM_MATERIALS.items() if math.isnan(m.yield_strength_Pa)] == ["16mncr5_case"]
    # C45+N: R_m 620 MPa -> 182 HB (Shigley Eq. 2-17) -> 2.22*182 + 200 = 604 MPa
    np.testing.assert_allclose(c.get_cam_material("c45n").allowable_contact_Pa, 604.04e6, rtol=1e-9)
    # carburised grade 1: 180 kpsi (Shigley Table 14-6, Mott Table 9-9) = 1241 MPa
    np.testing.assert_allclose(c.get_cam_material("16MnCr5-case").allowable_contact_Pa / 1e6, 1241.0, rtol=1e-3)
    hard = [c.CAM_MATERIALS[k].allowable_contact_Pa for k in ("s235", "s355", "c45n", "42crmo4_qt",
                                                              "c45_induction", "16mncr5_case")]
    assert hard == sorted(hard)


def test_lookup_errors_list_the_keys():
    with pytest.raises(UserError, match="known: s235, s355") as err:
        c.get_cam_material("unobtainium")
    assert isinstance(err.value, ValueError) and "\n" not in str(err.value)
    m = c.get_cam_material("C45N")
    assert c.get_cam_material(m) is m
