"""balancecam pareto --objective added_mass: the three-family front end to end on the very coarse problem."""

import csv
import json
import math
import dataclasses
import re

import numpy as np
import pytest

from _coarse import VERY_COARSE, coarse_optimal_text  # noqa: E402  (tests/_coarse.py)
from balancecam import flywheel as fw
from balancecam.cli import main as balancecam
from balancecam.engine.model import run_engine
from balancecam.flywheel_study import flywheel_mass_factor
from balancecam.optimize import front
from balancecam.problem import load_problem


def test_family_winners_and_ranges():
    # by hand: the cheapest finite cost at each level, runs of equal winners
    levels = [0.5, 1.0, 1.5, 2.0]
    costs = {"flywheel": np.array([np.nan, 4.0, 2.0, 1.0]), "mechanism": np.array([np.nan, 3.5, 3.2, 3.0]),
             "both": np.array([5.0, 3.4, 3.1, 2.9])}
    w = front.family_winners(levels, costs)
    assert [r["winner"] for r in w] == ["both", "both", "flywheel", "flywheel"]
    assert front.winning_ranges(w) == [{"family": "both", "from_rad_s": 0.5, "to_rad_s": 1.0},
                                       {"family": "flywheel", "from_rad_s": 1.5, "to_rad_s": 2.0}]
    assert front.family_winners([1.0], {"flywheel": np.array([np.nan])})[0]["winner"] is None
    # a cost linear in 1/σ against a constant: the crossing is exact, 2/σ − 1 = 1.5 at σ = 0.8
    w = front.family_winners([0.5, 1.0], {"flywheel": np.array([3.0, 1.0]), "both": np.array([1.5, 1.5])})
    (c,) = front.crossovers(w)
    assert (c["below"], c["above"]) == ("both", "flywheel") and c["level_rad_s"] == pytest.approx(0.8, rel=1e-12)
    np.testing.assert_allclose(front.family_levels(0.8, 4.0, 3), [0.4, 1.8, 3.2], rtol=1e-12)


def test_added_mass_front_of_three_families(tmp_path):
    text = coarse_optimal_text(VERY_COARSE).replace('name = "gx120_optimal"', 'name = "vc"')
    # the very coarse NLP (8° against 1°) is 0.3 % off the check: a 1 % back-off keeps the targets met
    text, n = re.subn(r"^grid_step_deg = 8\.0$", "grid_step_deg = 8.0\nconstraint_backoff = 0.01", text, flags=re.M)
    assert n == 1
    path = tmp_path / "vc.toml"
    path.write_text(text)
    out = tmp_path / "front"
    assert balancecam(["pareto", str(path), "--objective", "added_mass", "--points", "2", "--workers", "1",
                       "--html", "none", "--out", str(out)]) == 0
    summary = json.loads((out / "pareto.json").read_text())
    rows = list(csv.DictReader(open(out / "pareto.csv")))
    assert {r["family"] for r in rows} == {"flywheel", "mechanism", "both"}
    assert (out / "pareto.png").is_file()
    levels = summary["levels_rad_s"]
    assert len(levels) == 2 and levels[0] == pytest.approx(0.5 * summary["smoothest_mechanism"]
                                                           ["residual_velocity_std_rad_s"], rel=1e-12)
    # the flywheel family, recomputed: the engine alone with its ΔI has the level's std, costed as a rim
    problem = load_problem(path)
    cycle = run_engine(dataclasses.replace(problem.engine, crank_step_deg=problem.design.solver.verify_step_deg))
    per_kg = flywheel_mass_factor(problem)
    for r in (r for r in rows if r["family"] == "flywheel" and r["feasible"] == "1"):
        dI = float(r["flywheel_inertia_kg_m2"])
        std = fw.speed_std(cycle.theta_rad, lambda t, w: cycle.torque(w), cycle.inertia_kg_m2 + dI,
                           cycle.omega_nominal_rad_s)
        assert std == pytest.approx(float(r["epsilon"]), rel=1e-6)
        assert float(r["cost"]) == pytest.approx(per_kg * dI, rel=1e-9)
    # every feasible NLP point meets its level at the verification step; the mechanism family's flywheel is 0
    for r in (r for r in rows if r["family"] != "flywheel" and r["feasible"] == "1"):
        assert float(r["residual_velocity_std_rad_s"]) <= float(r["epsilon"])
        if r["family"] == "mechanism":
            assert float(r["flywheel_inertia_kg_m2"]) == 0.0
    # the winner of each level is its cheapest family
    for row in summary["winners"]:
        finite = {f: row[f] for f in front.FAMILIES if row[f] is not None and math.isfinite(row[f])}
        if finite:
            assert row["winner"] == min(finite, key=finite.get)
    # the shown design folder (the knee, or the smoothest point of a two-point front) with the comparison
    shown = [r for r in rows if r["design_dir"]]
    assert len(shown) == 1 and shown[0]["family"] == "both"
    rec = json.loads((out / shown[0]["design_dir"] / "design.json").read_text())
    assert rec["flywheel"]["target"]["max_velocity_std_rad_s"] == pytest.approx(float(shown[0]["epsilon"]), rel=1e-9)
    assert (out / shown[0]["design_dir"] / "flywheel_transients.png").is_file()
