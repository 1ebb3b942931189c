"""Compression ignition: the double-Wiebe law, the small-DI-diesel preset and the diesel problem
(issue 24, item 2).

The published comparison: no digitisable pressure trace of a small DI diesel could be retrieved
with the tools this project had (the stored pages give text, not figures). The test uses instead
the best-documented published peak-pressure figure found in retrievable form: "four stroke diesel
engine: 5 - 7 MPa" peak cylinder pressure at wide-open throttle (D. J. Grieve, "Typical values of
maximum cylinder pressures in IC engines", University of Plymouth design notes, 2008, citing Newton,
Steeds & Garrett, *The Motor Vehicle*, 9th ed., 1972, and Lumley, *Engines, an Introduction*, CUP
1999). Its peak is checked within 10 % of the middle of that band; its angle against no published
figure (a physical bound only: after TDC, within the premixed burn's reach).
"""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from balancecam.engine import presets, thermo
from balancecam.engine.model import run_engine
from balancecam.errors import ProblemError
from balancecam.problem import load_problem, problem_from_dict

ROOT = Path(__file__).resolve().parents[1]
DIESEL = ROOT / "problems" / "diesel_435cc.toml"


def test_double_wiebe_closed_forms():
    a, beta, dp, mp, dd, md = 6.9, 0.2, 8.0, 3.0, 60.0, 1.0
    phases = ((beta, dp, mp), (1 - beta, dd, md))
    # at the end of the premixed phase: its share burned to 1 - e^-a, the diffusion phase's by Eq. 87
    x = thermo.double_wiebe_burned_fraction(dp, 0.0, phases, a)
    expect = beta * (1 - math.exp(-a)) + (1 - beta) * (1 - math.exp(-a * (dp / dd) ** (md + 1)))
    assert x == pytest.approx(expect, rel=1e-12)
    # one phase is the single Wiebe law; nothing before the start; all of it long after
    th = np.linspace(-10, 200, 50)
    np.testing.assert_allclose(thermo.double_wiebe_burned_fraction(th, 0.0, ((1.0, 40.0, 2.0),), 5.0),
                               thermo.wiebe_burned_fraction(th, 0.0, 40.0, 5.0, 2.0), rtol=0, atol=1e-15)
    assert thermo.double_wiebe_burned_fraction(-1.0, 0.0, phases, a) == 0.0
    assert thermo.double_wiebe_burned_fraction(400.0, 0.0, phases, a) == pytest.approx(1.0, rel=1e-12)


def test_double_wiebe_heat_release_sums_to_the_fuel_energy():
    th = np.arange(0.0, 720.0, 0.5)
    phases = ((0.15, 8.0, 3.0), (0.85, 60.0, 1.0))
    dq = thermo.firing_heat_release(th, cycle_deg=720.0, firing_tdc_deg=[360.0], fuel_fractions=[1.0],
                                    advance_deg=4.0, duration_deg=60.0, law="double-wiebe", a=6.9, m=1.0,
                                    fuel_energy_J=800.0, phases=phases)
    # x_b at the end of the cycle window (716° after the start): 1 to 1e-300 for both phases
    assert dq.sum() == pytest.approx(800.0, rel=1e-12)
    assert np.all(dq >= 0.0)
    # the premixed spike: the largest release within the premixed phase, 4° bTDC to 4° aTDC
    assert 356.0 <= th[int(np.argmax(dq))] <= 364.0


@pytest.fixture(scope="module")
def diesel():
    return load_problem(DIESEL)


@pytest.fixture(scope="module")
def diesel_cycle(diesel):
    return run_engine(diesel.engine)


def test_diesel_preset_is_unthrottled_and_loads_by_fuelling(diesel, diesel_cycle):
    e = diesel.engine
    assert e.combustion.ignition == "compression" and e.combustion.law == "double-wiebe"
    assert e.gas_exchange.intake_pressure_Pa == e.atmospheric_pressure_Pa
    sol = diesel_cycle.load_solution
    assert sol.variable == "combustion.air_fuel_ratio"
    assert diesel_cycle.brake_power_W == pytest.approx(4800.0, rel=1e-3)
    phi = e.combustion.stoichiometric_air_fuel_ratio / sol.value
    assert 0.2 < phi < 0.8  # lean, below the smoke limit
    # the start of combustion: start of injection less the ignition delay (0.5 ms at 3600 rpm = 10.8°)
    assert e.combustion.ignition_delay_deg == pytest.approx(0.5e-3 * 6 * 3600, rel=1e-3)
    assert e.combustion.start_advance_deg == pytest.approx(15.0 - 10.8, rel=1e-3)


def test_diesel_peak_pressure_against_the_published_band(diesel, diesel_cycle):
    p = diesel_cycle.pressure_Pa
    i = int(np.argmax(p))
    peak, angle = p[i], diesel_cycle.theta_deg[i] - 360.0
    # published: 5-7 MPa peak for four-stroke diesels at wide-open throttle (module docstring); the
    # problem runs at 4.8 kW, near the continuous rating of this size: within 10 % of 6 MPa
    assert peak == pytest.approx(6.0e6, rel=0.10)
    # angle: no published figure here; physics: after TDC, within 15° (the premixed burn starts 4° bTDC)
    assert 0.0 < angle < 15.0
    # and the compression alone (motored) is well below: about p1 eps^n with n ~ 1.3 (gamma), minus heat loss
    motored = run_engine(dataclasses.replace(diesel.engine, load=None, combustion=dataclasses.replace(
        diesel.engine.combustion, enabled=False)))
    p_tdc = motored.pressure_Pa[int(np.argmin(np.abs(motored.theta_deg - 360.0)))]
    assert 0.8 * 101325.0 * 21.0 ** 1.3 < p_tdc < 101325.0 * 21.0 ** 1.3
    assert peak > 1.1 * p_tdc


def test_compression_ignition_needs_constant_efficiency():
    with pytest.raises(ProblemError, match=r"engine\.combustion\.efficiency_model: Eq\. 65"):
        problem_from_dict({"engine": {"combustion": {"ignition": "compression"}}})


def test_preset_tables_carry_a_source_on_every_key():
    for ignition in ("spark", "compression"):
        tables = presets.engine_tables(bore_m=0.086, stroke_m=0.075, compression_ratio=21.0, speed_rpm=3600.0,
                                       power_W=4800.0, ignition=ignition)
        for table, keys in tables:
            for key, value, comment in keys:
                assert comment.startswith(("[spec", "[default")), (table, key, comment)
        flat = {(t, k): v for t, keys in tables for k, v, _ in keys}
        # none of the GX120's bench calibrations
        assert flat[("engine.friction", "model")] == "fmep"
        assert ("engine.friction", "piston_dry_coefficient") not in flat
        assert flat[("engine.dipper", "enabled")] is False
        assert flat[("engine.gas_exchange", "intake_pressure_Pa")] == 101325.0
