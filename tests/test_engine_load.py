"""Load targets (engine.load, design.scenarios[].load), brake figures, the FMEP friction option and
the friction plausibility warning (issue 24, items 1 and 3)."""

import dataclasses
import math
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

from balancecam.engine import losses
from balancecam.engine.model import run_engine, solve_load
from balancecam.errors import ProblemError
from balancecam.problem import load_problem, problem_from_dict

from _cli import run

ROOT = Path(__file__).resolve().parents[1]
GENERATOR = ROOT / "problems" / "generator_196cc.toml"


@pytest.fixture(scope="module")
def generator():
    return load_problem(GENERATOR)


@pytest.fixture(scope="module")
def generator_cycle(generator):
    return run_engine(generator.engine)


def test_generator_meets_its_brake_power(generator_cycle):
    # done-when of issue 24: within 2 %; the solve's own tolerance is 0.1 %
    sol = generator_cycle.load_solution
    assert sol.key == "brake_power_W" and sol.target == 2500.0
    assert generator_cycle.brake_power_W == pytest.approx(2500.0, rel=1e-3)
    assert abs(sol.relative_error) < 1e-3
    # throttled: the intake pressure found lies strictly inside the search (closed throttle .. ambient)
    assert sol.variable == "gas_exchange.intake_pressure_Pa"
    assert 10e3 < sol.value < 101325.0
    assert sol.full_load > 2500.0


def test_brake_figures_by_their_definitions(generator_cycle):
    c = generator_cycle
    vd = math.pi / 4 * 0.068 ** 2 * 0.054
    n_rev_s = 3600.0 / 60.0
    # Heywood (1988) Eq. 2.19: P = bmep V_d N / n_R with n_R = 2 revolutions per cycle (a second formula
    # for the same power, from the cycle-mean torque the load takes)
    assert c.bmep_Pa * vd * n_rev_s / 2.0 == pytest.approx(c.brake_power_W, rel=1e-12)
    # indicated = brake + friction, and eta_m = bmep/imep
    assert c.indicated_power_W == pytest.approx(c.brake_power_W + c.friction_power_W, rel=1e-12)
    assert c.mechanical_efficiency == pytest.approx(c.bmep_Pa / c.imep_Pa, rel=1e-12)
    # the imep is the p dV loop: recompute it from the arrays with a second quadrature (Simpson on
    # the cyclic grid is exact to O(h^4); the stored one is trapezoidal: agree to 0.5 %)
    v, p = c.volume_m3, c.pressure_Pa
    dv = np.gradient(np.concatenate([v[-1:], v, v[:1]]))[1:-1]
    work = float(np.sum(p * dv))
    assert work / vd == pytest.approx(c.imep_Pa, rel=5e-3)


def test_fmep_friction_is_the_correlation(generator_cycle):
    # the generator has the dipper off and zero-mean valve springs: its whole fmep is the correlation's,
    # 0.97 + 0.15 N + 0.05 N^2 bar at N = 3.6 krpm = 2.158 bar (hand value)
    assert losses.fmep_correlation(3600.0) == pytest.approx(2.158e5, rel=1e-12)
    assert generator_cycle.fmep_Pa == pytest.approx(2.158e5, rel=2e-3)  # valve springs' quadrature residue


def test_fmep_torque_polynomial_in_speed():
    vd, cyc = 196e-6, 4 * math.pi
    t0, t1, t2 = losses.fmep_torque_coefficients(vd, cyc)
    for rpm in (1200.0, 3600.0, 5000.0):
        w = rpm * 2 * math.pi / 60
        torque = t0 + t1 * w + t2 * w * w
        assert -torque * cyc / vd == pytest.approx(losses.fmep_correlation(rpm), rel=1e-12)


def test_imep_and_torque_targets(generator):
    for table, key in (({"imep_Pa": 6.0e5}, "imep_Pa"), ({"brake_torque_Nm": 7.5}, "brake_torque_Nm")):
        eng = dataclasses.replace(generator.engine, load=dataclasses.replace(generator.engine.load, brake_power_W=None,
                                                                               **table))
        cyc = run_engine(eng)
        got = {"imep_Pa": cyc.imep_Pa, "brake_torque_Nm": cyc.brake_torque_Nm}[key]
        assert got == pytest.approx(table[key], rel=1e-3)


def test_target_above_full_load_names_the_key(generator):
    eng = dataclasses.replace(generator.engine, load=dataclasses.replace(generator.engine.load, brake_power_W=9000.0))
    with pytest.raises(ProblemError, match=r"^engine\.load\.brake_power_W: 9000 W is above full load: full throttle") as e:
        solve_load(eng)
    assert "\n" not in str(e.value)


def test_target_below_closed_throttle(generator):
    # at 10 kPa the throttled engine gives no brake power at all (1 W is reachable); from 50 kPa up it is not
    load = dataclasses.replace(generator.engine.load, brake_power_W=1.0, min_intake_pressure_Pa=50e3)
    eng = dataclasses.replace(generator.engine, load=load)
    with pytest.raises(ProblemError, match=r"engine\.load\.brake_power_W: 1 W is below what the closed throttle"):
        solve_load(eng)


@pytest.mark.parametrize("table, words", [
    ({}, "give exactly one of brake_power_W, brake_torque_Nm, imep_Pa"),
    ({"brake_power_W": 100.0, "imep_Pa": 3e5}, "got brake_power_W, imep_Pa"),
])
def test_exactly_one_target(table, words):
    with pytest.raises(ProblemError, match=re.escape(words)):
        problem_from_dict({"engine": {"load": table}})


def test_load_needs_the_model_and_combustion():
    with pytest.raises(ProblemError, match="engine.load: needs combustion.enabled"):
        problem_from_dict({"engine": {"combustion": {"enabled": False}, "load": {"brake_power_W": 100.0}}})


def test_scenario_load_meets_its_own_target(generator):
    from balancecam.optimize.solve import operating_points
    data = tomllib.loads(GENERATOR.read_text())
    data["design"]["scenarios"] = [{"speed_rpm": 3600.0, "load": {"brake_power_W": 1500.0}},
                                   {"speed_rpm": 3000.0, "intake_pressure_Pa": 50000.0}]
    problem = problem_from_dict(data, name="g", path=GENERATOR)
    (_, _, a), (_, _, b) = operating_points(problem, 1.0)
    assert a.brake_power_W == pytest.approx(1500.0, rel=1e-3)
    assert a.load_solution is not None and b.load_solution is None  # an intake pressure replaces the engine's target


def test_scenario_refuses_load_and_intake_pressure():
    data = tomllib.loads(GENERATOR.read_text())
    data["design"]["scenarios"] = [{"speed_rpm": 3600.0, "load": {"brake_power_W": 1500.0}, "intake_pressure_Pa": 5e4}]
    with pytest.raises(ProblemError, match=r"design\.scenarios\[0\]\.intake_pressure_Pa: give a load target"):
        problem_from_dict(data)


def test_friction_check_bands():
    # plausible at the correlation itself; the band at imep 6.4 bar, 3600 rpm: 1 - (2, 0.5) x 2.158/6.4
    ok = losses.friction_plausibility(2.158e5, 6.4e5, 3600.0)
    assert ok["plausible"] and ok["ratio"] == pytest.approx(1.0, rel=1e-12)
    np.testing.assert_allclose(ok["mechanical_efficiency_band"], (1 - 2 * 2.158 / 6.4, 1 - 0.5 * 2.158 / 6.4),
                               rtol=1e-12)
    assert not losses.friction_plausibility(7.2e5, 11.5e5, 3600.0)["plausible"]


def test_simulate_prints_brake_figures_and_no_warning(tmp_path):
    code, out, err = run(["simulate", GENERATOR, "--out", tmp_path / "g"])
    assert code == 0, err
    assert re.search(r"brake power 2500 W .*IMEP \d+\.\d+ bar, friction power \d+ W \(FMEP 2\.16 bar\), "
                     r"mechanical efficiency 0\.\d{3}", out)
    assert "load target brake_power_W = 2500 W: achieved 2500 W" in out
    assert "warning" not in err


def test_simulate_warns_on_the_gx120_friction_calibration(tmp_path):
    # the issue's case: the 196 cc engine with the GX120's effective dry piston friction (mu = 1.5)
    text = GENERATOR.read_text()
    text = text.replace('model = "fmep"', 'model = "components"\npiston_dry_coefficient = 1.5\n'
                        'main_bearing_N_m_s = 1.27e-3', 1)
    # 2.5 kW is out of reach with that friction (the 2.1 kW at full throttle): set an imep instead
    text = re.sub(r"^brake_power_W = 2500\.0.*$", "imep_Pa = 9.0e5  # [default]", text, count=1, flags=re.M)
    path = tmp_path / "mu15.toml"
    path.write_text(text)
    code, out, err = run(["simulate", path, "--out", tmp_path / "o"])
    assert code == 0, err
    assert re.search(r"warning: engine\.friction: mechanical efficiency 0\.\d\d is implausible at 3600 rpm", err)
    assert "piston_dry_coefficient = 1.5" in err


def test_shipped_engine_keys_say_where_they_come_from():
    tag = re.compile(r"#\s*\[(spec|calibrated|default)[\]:]")
    for path in sorted((ROOT / "problems").glob("*.toml")):
        table = None
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            m = re.match(r"^\[([^\]]+)\]", line)
            if m:
                table = m.group(1)
                continue
            if table and (table == "engine" or table.startswith("engine.")) and re.match(r"^[A-Za-z_]\w*\s*=", line):
                assert tag.search(line), f"{path.name}:{n}: [{table}] key without [spec/calibrated/default]: {line}"


def test_fmep_friction_torque_is_per_revolution_whatever_the_cycle(generator):
    # a rubbing torque does not know the cycle: the eight-stroke's mean friction torque equals the
    # four-stroke's at the same speed and peak pressure (its own fmep, per 1440°, is twice as large)
    four = run_engine(dataclasses.replace(generator.engine, load=None))
    eight = run_engine(dataclasses.replace(generator.engine, load=None, cycle="eight-stroke"))
    assert np.mean(eight.friction_Nm) == pytest.approx(np.mean(four.friction_Nm), rel=1e-12)
    assert np.mean(four.friction_Nm) == pytest.approx(-losses.fmep_correlation(3600.0) * four.displacement_m3
                                                      / (4 * math.pi), rel=1e-12)
