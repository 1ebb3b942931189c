"""Reliability in the optimisation: per-constraint back-offs in the NLP and the check, and the loop that sets them.

Independent values: the registry's own tightening rule applied by hand to the nominal limit (the record must show
it), the NLP's solution against the backed-off limit, and the property the back-off rule claims — shifting the
draws' margins by the new back-off brings each failing check to its share of the reliability.
"""

import dataclasses

import numpy as np
import pytest
from _coarse import VERY_COARSE, coarse_problem

from balancecam.api import solve
from balancecam.asbuilt import next_backoffs
from balancecam.config.design import BackoffConfig


def test_a_backoff_holds_the_nlp_and_the_check_further_inside():
    # the very coarse design sits 0.5 % inside its Hertz limit; a 5 % back-off on top of the 1 % limit_margin
    # moves the limit to nominal - 6 %, which must hold in the NLP and in the check, the record showing both
    base = coarse_problem(VERY_COARSE, name="vc_backoff")
    lim = dataclasses.replace(base.design.constraints, backoff=(BackoffConfig("max_contact_stress_Pa", 0.05),))
    problem = base.replace(design=dataclasses.replace(base.design, constraints=lim))
    free = solve(base, discrete=False).record["constraints"]["max_contact_stress_Pa"]
    d = solve(problem, discrete=False)
    assert d.status == "optimal"
    c = d.record["constraints"]["max_contact_stress_Pa"]
    assert c["nominal_limit"] == pytest.approx(free["nominal_limit"], rel=1e-12)
    assert free["limit"] == pytest.approx(free["nominal_limit"] * 0.99, rel=1e-12)
    assert c["limit"] == pytest.approx(c["nominal_limit"] * (1 - 0.06), rel=1e-12)
    assert c["value"] <= c["limit"] * (1 + 1e-3) and c["satisfied"]
    assert free["value"] > c["limit"]   # without it the design goes past: the back-off is what moved it


def test_backoff_rule_brings_each_failing_check_to_its_share():
    rng = np.random.default_rng(7)
    margins = {"max_contact_stress_Pa": 0.01 + 0.02 * rng.standard_normal(2000),   # passes ~69 %
               "spring_surge_ratio": 0.004 + 0.003 * rng.standard_normal(2000),     # passes ~91 %
               "min_shaft_fatigue_safety": -0.01 + 0.02 * rng.standard_normal(2000),  # check-only
               "max_pressure_angle_deg": 0.2 + 0.001 * rng.standard_normal(2000)}   # always passes
    movable = {"max_contact_stress_Pa", "spring_surge_ratio", "max_pressure_angle_deg"}
    new = next_backoffs({"spring_surge_ratio": 0.002}, margins, 0.99, movable)
    share = 1 - 0.01 / 6   # three checks fail in some draw: each is held to half of its union-bound share of the 1 %
    for name in ("max_contact_stress_Pa", "spring_surge_ratio"):
        added = new[name] - (0.002 if name == "spring_surge_ratio" else 0.0)
        assert added > 0
        assert np.mean(margins[name] + added >= 0) >= share
    assert "min_shaft_fatigue_safety" not in new   # the NLP does not hold it: nothing to back off
    assert "max_pressure_angle_deg" not in new


def test_reliability_loop_reaches_its_share_on_fresh_draws():
    # ground cam: only the spring's tolerances (its surge frequency) make the nominal design fail as built.
    # The engine and the check on a 2° step (the loop's 600 as-built draws are most of the test: 23 s at 1°,
    # 17 s at 2°); the surge ratio that fails does not depend on the step
    steps = tuple((k, "2.0" if k in ("crank_step_deg", "verify_step_deg") else v) for k, v in VERY_COARSE)
    problem = coarse_problem(steps, name="vc_reliable", tolerances__process="ground", tolerances__draws=200,
                             constraints__reliability=0.99, constraints__reliability_draws=200)
    d = solve(problem, discrete=False)
    rel, ab = d.record["reliability"], d.record["as_built"]
    assert rel["stopped"] == "reached"
    assert rel["iterations"][0]["all_checks_pass_probability"] < 0.99 <= rel["iterations"][-1]["all_checks_pass_probability"]
    assert rel["backoff"].get("spring_surge_ratio", 0.0) > 0
    assert ab["seed"] != rel["seed"] and ab["draws"] == 200   # the final check's draws are not the loop's
    assert rel["achieved_on_fresh_draws"] == (ab["all_checks_pass_probability"] >= 0.99)
    assert ab["all_checks_pass_probability"] >= 0.99
    c = d.record["constraints"]["spring_surge_ratio"]
    assert c["limit"] > c["nominal_limit"] * 1.01   # the limit it was solved to is tighter than the margin alone


def _scripted_loop(monkeypatch, shares, draws=1000, iterations=6, fail_as_drawn=()):
    """The reliability loop on stand-ins whose as-built draws pass in ``shares`` (one per iteration); the
    designs of the iterations in ``fail_as_drawn`` fail a check as drawn."""
    import types

    from balancecam import api

    designs = [types.SimpleNamespace(status="optimal", outcome=None, name=f"design {i}",
                                     record={"all_constraints_satisfied": i not in fail_as_drawn},
                                     metrics={"residual_velocity_std_rad_s": 1.0 + 0.01 * i}) for i in range(len(shares))]
    calls = {"checked": 0, "solved": 0}

    def as_built(design, n, seed=None, progress=True):
        share = shares[designs.index(design)]
        calls["checked"] += 1
        return types.SimpleNamespace(record={"all_checks_pass_probability": share, "least_passed": ["x"]},
                                     margins={"x": np.zeros(n)})

    def solve_once(problem, discrete, progress, workers, init=None):
        calls["solved"] += 1
        return designs[calls["solved"]]

    monkeypatch.setattr(api, "_as_built", as_built)
    monkeypatch.setattr(api, "_solve_once", solve_once)
    monkeypatch.setattr(api, "_with_backoffs", lambda problem, new: problem)
    monkeypatch.setattr(api, "neighbour_start", lambda outcome, primal_dual=True: None)
    monkeypatch.setattr(api, "next_backoffs", lambda old, margins, r, movable: {"x": 0.01 * (len(old) + calls["solved"] + 1)})
    lim = types.SimpleNamespace(reliability=0.99, reliability_iterations=iterations, reliability_draws=draws, backoff=())
    problem = types.SimpleNamespace(name="scripted", design=types.SimpleNamespace(
        constraints=lim, tolerances=types.SimpleNamespace(seed=7)))
    design, rec = api._reliability_loop(problem, designs[0], False, False, 1)
    return designs.index(design), rec, calls


def test_reliability_loop_stops_when_it_stalls_and_keeps_the_best(monkeypatch):
    # the heat-path case of gx120_optimal (docs/machine-elements.md): 97.9, 97.6, 97.4 % after 94.3 %. At the
    # 4th check the share has moved 97.9 -> 97.4 % over two re-solves, less than its standard error
    # sqrt(0.974 x 0.026 / 1000) = 0.50 %: the loop stops and keeps iteration 2, whose draws passed most
    index, rec, calls = _scripted_loop(monkeypatch, [0.292, 0.943, 0.979, 0.976, 0.974, 0.975, 0.975])
    assert rec["stopped"].startswith("stalled") and "kept iteration 2" in rec["stopped"]
    assert index == 2 and calls["checked"] == 5 and calls["solved"] == 4
    assert [h["iteration"] for h in rec["iterations"]] == [0, 1, 2, 3, 4]


def test_reliability_loop_runs_on_while_the_share_climbs(monkeypatch):
    # the shipped gx120_optimal's own history: each pair of re-solves gains more than the share's standard error
    # (97.7 -> 99.0 % against 0.31 %, 98.5 -> 99.3 % against 0.26 %), so the loop runs its 6 re-solves and keeps
    # the last design, the one whose draws passed most
    index, rec, calls = _scripted_loop(monkeypatch, [0.002, 0.376, 0.943, 0.977, 0.985, 0.99, 0.993])
    assert rec["stopped"] == "iterations exhausted" and index == 6 and calls["solved"] == 6
    # and one that reaches 1 - (1 - R)/2 = 99.5 % stops there
    index, rec, _ = _scripted_loop(monkeypatch, [0.5, 0.96, 0.996, 0.2])
    assert rec["stopped"] == "reached" and index == 2


def test_reliability_loop_does_not_stall_on_a_recovery(monkeypatch):
    # a dip and a recovery, 95.0 -> 93.0 -> 95.5 %: over two re-solves +0.5 % (below the standard error
    # sqrt(0.955 x 0.045 / 1000) = 0.66 %), but the last re-solve gained 2.5 %, so the loop goes on (a rule on
    # the two-step gain alone stopped here)
    index, rec, calls = _scripted_loop(monkeypatch, [0.5, 0.95, 0.93, 0.955, 0.985, 0.996])
    assert rec["stopped"] == "reached" and index == 5 and calls["solved"] == 5


def test_reliability_loop_keeps_only_a_design_that_passes_as_drawn(monkeypatch):
    # the share peaks at iteration 3 (97.9 %), but that design fails a check as drawn: of the rest, iterations
    # 2 and 4 passed most (97.0 %), and of equal shares the later, more backed-off design is kept
    index, rec, _ = _scripted_loop(monkeypatch, [0.3, 0.94, 0.970, 0.979, 0.970, 0.970], fail_as_drawn=(3,))
    assert rec["stopped"].startswith("stalled") and "kept iteration 4" in rec["stopped"]
    assert index == 4


def test_reliability_loop_replays_the_shipped_studies(monkeypatch):
    # the recorded histories of results/reliability_<problem>/laser_r0.99 (500 draws, 4 re-solves) give the
    # design each folder holds, its last: the generator's 98.8 % twice (the later kept, as shipped; the earlier
    # passed 98.9 % of 2000 fresh draws against the shipped 99.2 %), and the diesel's three 99.4 % run to the
    # end of the iterations rather than "stalled" at the last one
    for shares in ([0.0, 0.942, 0.976, 0.988, 0.988], [0.002, 0.848, 0.994, 0.994, 0.994]):
        index, rec, calls = _scripted_loop(monkeypatch, shares, draws=500, iterations=4)
        assert rec["stopped"] == "iterations exhausted" and index == 4 and calls["solved"] == 4
