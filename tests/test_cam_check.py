"""balancecam.cam_check.lift_table_check against closed forms: a circle and an eccentric circle.

A zero lift is a circle of the prime radius R0: the surface is the circle R0 − r (Norton, Cam Design and
Manufacturing Handbook, §7: base circle = prime circle − roller radius), the pressure angle of a radial
follower is 0 and the hub web is R_b − (bore/2 + keyway depth). A pitch curve that is a circle of radius
a = R0 + e about a point e off the cam centre (the lift s = √(a² − e² sin² θ) − e cos θ − R0 of a radial
follower, polar equation of the circle) has a surface of constant radius of curvature a − r.
"""

import numpy as np

from balancecam.cam_check import lift_table_check
from balancecam.export import lift_from_table

R0, RR, BORE = 0.040, 0.010, 0.012


def _check(s, **kw):
    angle = np.linspace(0.0, 360.0, 361)[:-1]
    lift, _ = lift_from_table(angle, s)
    args = dict(bore_m=BORE, max_pressure_angle_deg=30.0, min_curvature_radius_m=2e-3, min_web_m=4e-3)
    args.update(kw)
    return lift_table_check(lift, R0, RR, 0.0, 2.0, **args)


def test_circle_is_its_base_circle_with_zero_pressure_angle():
    res = _check(np.zeros(360), keyway_width_m=0.004, keyway_depth_m=0.0018)
    c = res["checks"]
    assert res["verdict"] == "PASS" and res["failed"] == []
    np.testing.assert_allclose(c["pressure_angle"]["value"], 0.0, atol=1e-9)           # degrees
    np.testing.assert_allclose(res["geometry"]["base_circle_radius_m"], R0 - RR, rtol=1e-12)
    np.testing.assert_allclose(c["curvature"]["value"], R0 - RR, rtol=1e-9)
    np.testing.assert_allclose(c["hub"]["value"], (R0 - RR) - (BORE / 2 + 0.0018), rtol=1e-12)


def test_a_plain_bore_and_a_web_limit_that_fails():
    # keyway 0: a plain bore, the web is R_b − bore/2; a 25 mm web limit fails it (R_b − 6 mm = 24 mm)
    res = _check(np.zeros(360), keyway_width_m=0.0, min_web_m=0.025)
    assert (res["keyway_width_m"], res["keyway_depth_m"]) == (0.0, 0.0)
    np.testing.assert_allclose(res["checks"]["hub"]["value"], (R0 - RR) - BORE / 2, rtol=1e-12)
    assert res["failed"] == ["hub"] and res["verdict"] == "FAIL"


def test_eccentric_circle_has_constant_curvature():
    # the pitch curve a circle of radius a = R0 + e centred e from the cam centre: the surface is the
    # circle a − r (a harmonic lift e (1 − cos θ) is this circle only to O(e²/R0), 0.5 % here)
    e = 0.004
    a = R0 + e
    theta = np.radians(np.arange(360.0))
    s = np.sqrt(a ** 2 - (e * np.sin(theta)) ** 2) - e * np.cos(theta) - R0
    res = _check(s, keyway_width_m=0.0)
    # to the periodic spline's interpolation of the 1° table (3.4e-6 measured; its curvature error is O(h²))
    np.testing.assert_allclose(res["checks"]["curvature"]["value"], a - RR, rtol=1e-4)
