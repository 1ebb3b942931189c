"""The calibrated GX120 at 1500 rpm against the thesis' reported figures (§3.3, Figs. 47–58).

The thesis' numbers are read off its figures by the author's own text
(shared/reference/seed_figures.toml), so tolerances are those of a figure
reading (5–10 %) unless the thesis gives a range, which is then widened by the
stated margin. Differences the model does not reproduce are listed in
docs/engine.md, not hidden in wide tolerances.
"""

import numpy as np
import pytest

from balancecam.problem import load_problem
from balancecam.simulate import flywheel_study, simulate


@pytest.fixture(scope="module")
def gx120(request):
    return simulate(load_problem(request.config.rootpath / "problems/gx120_idle.toml"))


def test_pressure_trace(gx120):
    s, e = gx120.summary, gx120.engine
    th = e.theta_deg
    # Fig. 47: peak ≈ 20e5 Pa (figure reading: 5 %)
    np.testing.assert_allclose(s["peak_pressure_Pa"], 20e5, rtol=0.05)
    assert 360 < s["peak_pressure_deg"] < 380
    # Fig. 47: intake dips to ≈ 0.3e5 Pa (reading ± 0.05e5 Pa)
    np.testing.assert_allclose(e.pressure_Pa[th < 220].min(), 0.3e5, atol=0.05e5)
    # Fig. 47: 1.5e5 Pa when the exhaust valve opens at 470° (± 10 %)
    np.testing.assert_allclose(e.pressure_Pa[np.searchsorted(th, 470.0)], 1.5e5, rtol=0.1)
    # Fig. 48: volume from ~20e-6 to ~140e-6 m³ (Table 3 geometry gives 16.9e-6 and 140e-6)
    np.testing.assert_allclose(e.volume_m3.max(), 140e-6, rtol=0.01)
    np.testing.assert_allclose(e.volume_m3.min(), 20e-6, rtol=0.2)


def test_motored_compression_end_pressure(request):
    # §3.3: compression "rises to nearly 5e5 Pa" before TDC; without combustion our TDC pressure
    # is the compression end (figure reading, 20 %: wall heat loss and IVC at 220° set it)
    from balancecam.engine.model import run_engine
    import dataclasses
    eng = load_problem(request.config.rootpath / "problems/gx120_idle.toml").engine
    eng = dataclasses.replace(eng, combustion=dataclasses.replace(eng.combustion, enabled=False))
    c = run_engine(eng)
    np.testing.assert_allclose(c.pressure_Pa[np.searchsorted(c.theta_deg, 360.0)], 5e5, rtol=0.2)


def test_driving_and_total_torque(gx120):
    s = gx120.summary
    # Fig. 49/54: driving-torque peak 37–40 N m near 385°
    assert 37.0 <= s["driving_torque_peak_Nm"] <= 40.5
    assert abs(s["driving_torque_peak_deg"] - 385) <= 5
    # Fig. 55: total-torque peak ≈ 30 N m at ~385° (figure reading, 10 %)
    np.testing.assert_allclose(s["total_torque_peak_Nm"], 30.0, rtol=0.1)
    assert abs(s["total_torque_peak_deg"] - 385) <= 10
    # Fig. 49: −7 to 3 N m during intake and compression (before ignition at 335°)
    th, d = gx120.engine.theta_deg, gx120.engine.driving_Nm
    assert -7.5 <= d[th < 330].min() and d[th < 330].max() <= 3.5


def test_small_components(gx120):
    e = gx120.engine
    th = e.theta_deg
    # Fig. 52: dipper −0.28 N m at 180° and 540°, 0 at 0/360/720° (calibrated C_d; 2 %)
    np.testing.assert_allclose(e.dipper_Nm.min(), -0.28, rtol=0.02)
    np.testing.assert_allclose(e.dipper_Nm[[360, 1080]], -0.28, rtol=0.02)
    assert e.dipper_Nm[0] == 0.0 and abs(e.dipper_Nm[720]) < 1e-15
    # Fig. 53: friction down to ≈ −9 N m after 360° (one of the thesis' two readings), bearing part −0.2 N m
    np.testing.assert_allclose(e.friction_Nm.min(), -9.0, rtol=0.1)
    assert 360 < th[np.argmin(e.friction_Nm)] < 420
    # Fig. 50: inertia torque of order ±1 N m; Eq. 12 with Table 3's masses gives ±1.44 N m
    assert 1.0 < np.abs(e.inertia_Nm).max() < 1.6
    # Fig. 51: valve torque within ±1 N m; intake negative while opening, positive while closing
    assert np.abs(e.valve_Nm).max() < 1.0
    assert th[np.argmin(e.valve_intake_Nm)] < 110 < th[np.argmax(e.valve_intake_Nm)] < 220


def test_speed(gx120):
    s = gx120.summary
    assert not s["stalled"]
    # §3.3.2 with total inertia 14.74e-3 kg m²
    np.testing.assert_allclose(s["inertia_kg_m2"], 14.744e-3, rtol=1e-9)
    np.testing.assert_allclose(s["omega_mean_rad_s"], 1500 * np.pi / 30, rtol=1e-9)
    # experiment §3.4.2: std 3.67 (LDR) – 3.75 (VR) rad/s; the simulated target 3.6–3.7 (± 0.1)
    assert 3.5 <= s["omega_std_rad_s"] <= 3.8
    # experiment: amplitude 11.08 rad/s (10 %)
    np.testing.assert_allclose(s["omega_amplitude_rad_s"], 11.08, rtol=0.1)
    # Fig. 56: minimum "around 145 rad/s just before 360°" (we find 151: see docs/engine.md)
    w, th = gx120.omega_rad_s, gx120.crank_angle_deg
    assert 145 <= s["omega_min_rad_s"] <= 155
    assert 300 < th[np.argmin(w)] < 370


def test_speed_energy_balance(gx120):
    # Eq. 24/27: ½ I (ω_max² − ω_min²) is the swing of the cumulative surplus work ∫(T − T_L)dθ
    e, sp = gx120.engine, gx120.speed
    h = e.step_rad
    W = np.concatenate([[0], np.cumsum(0.5 * h * (sp.torque_Nm + np.roll(sp.torque_Nm, -1)))])[:-1] \
        - sp.load_torque_Nm * h * np.arange(e.theta_rad.size)
    ke = 0.5 * e.inertia_kg_m2 * sp.omega_rad_s ** 2
    np.testing.assert_allclose(ke - ke[0], W, atol=1e-8 * ke.max())


def test_flywheel_study(request):
    # Fig. 57–58: less flywheel, more fluctuation; to first order std ∝ 1/I (Eq. 27), within 15 %
    # down to −60 %; no flywheel cannot complete the cycle from the nominal speed (Fig. 58)
    res = flywheel_study(load_problem(request.config.rootpath / "problems/gx120_idle.toml"))
    stds = [r.summary["omega_std_rad_s"] for r in res[:-1]]
    assert all(a < b for a, b in zip(stds, stds[1:]))
    for r in res[:4]:
        np.testing.assert_allclose(r.summary["omega_std_rad_s"] * r.engine.inertia_kg_m2,
                                   res[0].summary["omega_std_rad_s"] * res[0].engine.inertia_kg_m2, rtol=0.15)
    # Fig. 57: −20 % flywheel → minimum ≈ 145 rad/s (we find 149.5; 5 %)
    np.testing.assert_allclose(res[1].summary["omega_min_rad_s"], 145, rtol=0.05)
    none = res[-1].summary
    assert none["stalled"] and none["stall_angle_deg"] is not None
    assert 90 < none["stall_angle_deg"] < 360
    assert np.isnan(none["omega_std_rad_s"])
    w = res[-1].omega_rad_s
    assert w[0] == pytest.approx(1500 * np.pi / 30) and np.all(w[res[-1].crank_angle_deg > none["stall_angle_deg"]] == 0)
