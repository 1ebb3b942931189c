"""Single-zone cycle against closed forms: Otto efficiency, isentropic compression, first law."""

import dataclasses

import numpy as np

from balancecam.engine import thermo
from balancecam.engine.model import run_engine
from balancecam.problem import problem_from_dict


def ideal_engine(**combustion):
    """GX120 geometry, air-standard cycle: instantaneous heat at TDC, no losses, valves at the dead centres."""
    table = {"engine": {
        "gas_exchange": {"intake_open_deg": 0.0, "intake_close_deg": 180.0, "exhaust_open_deg": 540.0,
                         "exhaust_close_deg": 720.0, "intake_pressure_Pa": 101325.0, "exhaust_pressure_Pa": 101325.0,
                         "intake_flow_deg": 0.0, "exhaust_flow_deg": 0.0},
        "combustion": dict({"law": "instantaneous", "ignition_advance_deg": 0.0}, **combustion),
        "heat_transfer": {"enabled": False}, "vaporisation": {"enabled": False}}}
    return problem_from_dict(table).engine


def test_ideal_otto_efficiency():
    # Air-standard Otto cycle (thesis §2.2.3.1, Eq. 67–80): η = 1 − ε^(1−γ). The discrete cycle
    # differs by O(h²) at the isochoric steps (V changes by ~1e-5 relative in a 0.5° step at the dead
    # centres), so 1e-3 relative is a safe bound.
    eng = ideal_engine()
    cyc = run_engine(eng)
    q_in = cyc.heat_release_J.sum()
    assert q_in > 0
    np.testing.assert_allclose(cyc.indicated_work_J / q_in, thermo.ideal_otto_efficiency(8.3, 1.3), rtol=1e-3)
    # also at another γ and ε (the model is not tuned to one point)
    eng2 = dataclasses.replace(eng, gas=dataclasses.replace(eng.gas, gamma=1.4),
                               geometry=dataclasses.replace(eng.geometry, compression_ratio=10.0))
    cyc2 = run_engine(eng2)
    np.testing.assert_allclose(cyc2.indicated_work_J / cyc2.heat_release_J.sum(),
                               thermo.ideal_otto_efficiency(10.0, 1.4), rtol=1e-3)


def test_ideal_otto_peak_pressure():
    # Eq. 67 and 72–73: p2 = p1 ε^γ, T3 = T2 + Q/(m cv), p3 = p2 T3/T2 (constant-volume heat at TDC).
    eng = ideal_engine()
    cyc = run_engine(eng)
    p1, eps, g, R = 101325.0, 8.3, 1.3, 287.0
    vd = cyc.displacement_m3
    v1 = vd * eps / (eps - 1)
    m = p1 * v1 / (R * eng.atmospheric_temperature_K)
    T2 = eng.atmospheric_temperature_K * eps ** (g - 1)
    p2 = p1 * eps ** g
    T3 = T2 + cyc.heat_release_J.sum() / (m * R / (g - 1))
    # the step that adds the heat ends 0.5° after TDC (V up by ~1e-5 relative): 1e-3 tolerance
    np.testing.assert_allclose(cyc.pressure_Pa.max(), p2 * T3 / T2, rtol=1e-3)


def test_isentropic_compression():
    # With combustion and heat transfer off, the closed part is isentropic: p V^γ constant.
    # Eq. 6 is second-order accurate; over 360 steps the drift is < 1e-4 relative.
    eng = ideal_engine(enabled=False)
    cyc = run_engine(eng)
    th = cyc.theta_deg
    closed = (th > 181) & (th < 539)
    pvg = cyc.pressure_Pa[closed] * cyc.volume_m3[closed] ** 1.3
    np.testing.assert_allclose(pvg, pvg[0], rtol=1e-4)
    # and the motored cycle does no net work (isentropic there and back, isobaric exchange): |W| tiny
    assert abs(cyc.indicated_work_J) < 1e-3


def test_first_law_step_conserves_energy():
    # Eq. 6 is the trapezoidal first law: Δ(pV)/(γ−1) + (p_i + p_{i−1})/2 ΔV = δQ, to round-off.
    rng = np.random.default_rng(1)
    p0, v0, v1, q = rng.uniform(1e5, 2e6, 50), rng.uniform(2e-5, 1.4e-4, 50), rng.uniform(2e-5, 1.4e-4, 50), \
        rng.uniform(-5, 5, 50)
    g = 1.33
    p1 = thermo.first_law_step(p0, v0, v1, q, g)
    np.testing.assert_allclose((p1 * v1 - p0 * v0) / (g - 1) + 0.5 * (p0 + p1) * (v1 - v0), q, atol=1e-9)


def test_wiebe_end_fraction():
    # Eq. 87 at θ = θ_ic + Δθ is 1 − e^{−a}; with a = 5: 0.99326 (exact closed form)
    np.testing.assert_allclose(thermo.wiebe_burned_fraction(40.0, 0.0, 40.0, 5.0, 2.0), 1 - np.exp(-5), rtol=1e-12)
    assert thermo.wiebe_burned_fraction(-1.0, 0.0, 40.0) == 0.0


def test_combustion_efficiency_values():
    # Eq. 65 at λ = 1: 0.9 (−1.6082 + 4.6509 − 2.0764) = 0.86967 (hand calculation)
    np.testing.assert_allclose(thermo.combustion_efficiency(1.0), 0.9 * 0.9663, rtol=1e-12)
    np.testing.assert_allclose(thermo.relative_air_fuel_ratio(15.03), 15.03 / 14.7, rtol=1e-12)


def test_annand_radiation_identity():
    # Eq. 96 written as c (T² + Tw²)(T + Tw) equals c (T⁴ − Tw⁴)/(T − Tw) (algebra), away from T = Tw
    T = np.array([400.0, 1200.0, 2600.0])
    np.testing.assert_allclose(thermo.annand_radiation_coefficient(T, 350.0),
                               4.25e-9 * (T ** 4 - 350.0 ** 4) / (T - 350.0), rtol=1e-12)


def test_annand_coefficient_magnitude():
    # Hand evaluation of Eq. 89–95 at p = 20 bar, T = 2500 K, B = 60 mm, Vp = 2.175 m/s:
    # ρ = 2.787 kg/m³, μ = 6.465e-5 Pa s, Re = 5626, Nu = 0.49 Re^0.7 = 206.5, Ck = 0.1127 W/(m K),
    # Ch = 388 W/(m² K). 1 % covers the rounding of the hand values.
    h = thermo.annand_convection_coefficient(20e5 / (287.0 * 2500.0), 2500.0, 0.06, 2.175)
    np.testing.assert_allclose(h, 388.0, rtol=0.01)


def test_heat_transfer_and_vaporisation_reduce_work():
    # each loss switched on must lower the indicated work of the calibrated cycle (second law sense)
    base = {"engine": {"gas_exchange": {"intake_pressure_Pa": 30000.0}}}
    w = {}
    for name, on in (("none", False), ("ht", True)):
        t = {"engine": dict(base["engine"], heat_transfer={"enabled": on}, vaporisation={"enabled": False})}
        w[name] = run_engine(problem_from_dict(t).engine).indicated_work_J
    t = {"engine": dict(base["engine"], heat_transfer={"enabled": False}, vaporisation={"enabled": True})}
    w["vap"] = run_engine(problem_from_dict(t).engine).indicated_work_J
    assert w["ht"] < w["none"]
    assert w["vap"] < w["none"]


def test_gas_exchange_relaxation():
    # exact solution of dp/dθ = Σ (p_k − p)/θ_k over a step: one valve, θ_k = 10°, step 0.5°
    target, decay = thermo.gas_exchange_relaxation(0.5, (True, False), (1e5, 2e5), (10.0, 5.0))
    assert target == 1e5
    np.testing.assert_allclose(decay, np.exp(-0.05), rtol=1e-12)
    target, decay = thermo.gas_exchange_relaxation(0.5, (True, True), (1e5, 2e5), (10.0, 10.0))
    np.testing.assert_allclose(target, 1.5e5, rtol=1e-12)
    assert thermo.gas_exchange_relaxation(0.5, (True, False), (1e5, 2e5), (0.0, 5.0)) == (1e5, 0.0)
