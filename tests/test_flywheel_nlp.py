"""The flywheel as a design variable and the design.targets objectives, end to end on the coarse problems."""

import dataclasses
import math

import pytest

from _coarse import VERY_COARSE, coarse_problem  # noqa: E402  (tests/_coarse.py)
from balancecam.optimize import nlp
from balancecam.optimize.solve import neighbour_start, nlp_inputs, solve_problem
from balancecam.pipeline import solve_and_record


def _with_flywheel(problem, value, fixed=True):
    v = problem.design.variables
    fly = dataclasses.replace(v.flywheel_inertia_kg_m2, value=value, fixed=fixed)
    return problem.replace(design=dataclasses.replace(problem.design, variables=dataclasses.replace(v, flywheel_inertia_kg_m2=fly)))


def _with_targets(problem, **targets):
    return problem.replace(design=dataclasses.replace(problem.design,
                                                      targets=dataclasses.replace(problem.design.targets, **targets)))


def test_a_fixed_flywheel_change_is_the_engines_own_flywheel():
    # Two ways to add 0.01 kg m² at the crank: the design variable fixed at it, or Table 3's flywheel made
    # 0.01 kg m² heavier. The NLP and the check must not tell them apart: same residual, stock and
    # friction to IPOPT's tolerance (1e-8 relative on the objective: 1e-6 on the figures).
    base = coarse_problem(VERY_COARSE)
    a = solve_problem(_with_flywheel(base, 0.01), progress=False)
    eng = base.engine
    heavier = dataclasses.replace(eng, inertia=dataclasses.replace(eng.inertia,
                                                                   flywheel_kg_m2=eng.inertia.flywheel_kg_m2 + 0.01))
    b = solve_problem(base.replace(engine=heavier), progress=False)
    assert a.status == b.status == "optimal"
    for key in ("residual_velocity_std_rad_s", "stock_velocity_std_rad_s", "friction_loss_J_per_cycle"):
        assert a.evaluation.metrics[key] == pytest.approx(b.evaluation.metrics[key], rel=1e-6)
    assert a.cycle.inertia_kg_m2 == pytest.approx(b.cycle.inertia_kg_m2, rel=1e-12)


def test_target_values_share_one_prepared_nlp():
    # a target's value is a row bound: two values, one structure; no target, another
    p = coarse_problem(VERY_COARSE)
    keys = []
    for targets in ({"objective": "added_mass", "max_velocity_std_rad_s": 1.0},
                    {"objective": "added_mass", "max_velocity_std_rad_s": 2.0}, {}):
        inp = nlp_inputs(_with_targets(p, **targets))
        keys.append(nlp.structure_key(inp.scenarios, inp.env_nlp, inp.variables, inp.settings,
                                      p.design.robust.objective))
    assert keys[0] == keys[1] != keys[2]


def test_added_mass_design_is_no_heavier_than_the_smoothest_mechanism_and_the_verdict_names_the_lighter(coarse_design):
    # Target: the smoothest coarse mechanism's own residual + 2 %. That mechanism (flywheel change 0) meets
    # it, so the added-mass optimum weighs at most as much (IPOPT's local optimum: 1e-3). The solve starts
    # there, so this half checks that the added-mass objective and the target row agree with the record's
    # mass and residual (a sign or unit slip would walk away from the start), not that IPOPT finds the
    # lighter design from afar (the speed-fluctuation target below is solved from the problem's start);
    # the flywheel alone
    # is costed at the same target by the record, and the record's verdict names the lighter. The coarse NLP (4° against the check's 1°) is 0.3 % off
    # the check, so the solver's back-off is 1 % here (the shipped 2° grid agrees to 0.1 %: 0.2 %).
    # (44 iterations from there against 294 from the problem's own start, the same optimum to 1e-6)
    smooth = coarse_design.record
    target = 1.02 * smooth["metrics"]["residual_velocity_std_rad_s"]
    p = coarse_design.problem
    p = p.replace(design=dataclasses.replace(p.design, solver=dataclasses.replace(p.design.solver,
                                                                                  constraint_backoff=0.01)))
    p = _with_targets(_with_flywheel(p, 0.0, fixed=False), objective="added_mass", max_velocity_std_rad_s=target)
    out, rec = solve_and_record(p, progress=False, init=neighbour_start(coarse_design.outcome, primal_dual=False))
    assert out.status == "optimal"
    assert rec["all_constraints_satisfied"]
    assert rec["metrics"]["residual_velocity_std_rad_s"] <= target
    fly = rec["flywheel"]
    assert fly["target"]["target_met"] and fly["target"]["objective"] == "added_mass"
    assert fly["total_added_mass_kg"] <= smooth["flywheel"]["total_added_mass_kg"] * (1 + 1e-3)
    # the NLP's own mass is the record's to the plate's outline (keyway) and the grids: 1 %
    assert out.nlp.out["goal_added_mass"] == pytest.approx(fly["total_added_mass_kg"], rel=0.01)
    # the verdict names the lighter way to the same target: the mechanism (with its flywheel change), or a
    # flywheel alone. Since issue 22's corrections the flywheel alone wins here (3.33 against 3.89 kg).
    flywheel_only = fly["target"]["flywheel_only_value"]
    expected = "flywheel" if flywheel_only < fly["total_added_mass_kg"] else "mechanism"
    assert fly["target"]["winner"] == expected and "wins by" in fly["target"]["verdict"]


def test_speed_fluctuation_target_holds_at_the_verification_step():
    # δ = (ω_max − ω_min)/ω̄ at most 0.05 (a class-like limit), minimising the added inertia. The very
    # coarse NLP grid (8° against the check's 1°) misses the speed's peaks by 3 % (measured), so the
    # solver's back-off is 5 % here.
    p = coarse_problem(VERY_COARSE, solver__constraint_backoff=0.05)
    p = _with_targets(_with_flywheel(p, 0.0, fixed=False), objective="added_inertia", max_speed_fluctuation=0.05)
    out, rec = solve_and_record(p, progress=False)
    assert out.status == "optimal"
    delta = out.evaluation.metrics["residual_speed_fluctuation_coefficient"]
    assert delta <= 0.05
    assert rec["flywheel"]["target"]["objective"] == "added_inertia"
    assert math.isfinite(rec["flywheel"]["total_added_inertia_kg_m2"])
