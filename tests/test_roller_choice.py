"""The roller as a discrete design choice (design.discrete.rollers), like the spring and the process.

Independent values: the rule by hand on rows whose answer is known (a smoother roller that fails a check is not
taken), and, end to end, each roller's own solve: the choice must keep the roller whose separate design is the
smoothest, with that design's residual.
"""

import pytest
from _coarse import VERY_COARSE, coarse_problem

from balancecam.api import choose_option, solve, with_roller
from balancecam.elements.bearings import get_roller
from balancecam.errors import ProblemError

ROLLERS = ["6201-2RSH", "NBS LR 201 NPP"]


def _row(roller, residual, feasible, share=None):
    return {"roller": roller, "relative_cost": 1.0, "residual_velocity_std_rad_s": residual, "feasible": feasible,
            "all_checks_pass_probability": share, "status": "optimal"}


def test_a_smoother_roller_that_fails_a_check_is_not_taken():
    rows = [_row("6201-2RSH", 1.06, True, 0.991), _row("NBS LR 201 NPP", 0.95, False, 0.999),
            _row("NATR12-PP", 1.01, True, 0.97)]
    k, why = choose_option(rows, "smoothest", label="roller")
    assert rows[k]["roller"] == "NATR12-PP" and "relative cost" not in why
    k, why = choose_option(rows, "smoothest", reliability=0.99, label="roller")
    assert rows[k]["roller"] == "6201-2RSH" and "99 %" in why


def test_with_roller_follows_the_bearing_and_names_the_key():
    problem = coarse_problem(VERY_COARSE)
    p = with_roller(problem, "NBS LR 201 NPP")
    assert p.mechanism.cam.roller_radius_m == pytest.approx(get_roller("NBS LR 201 NPP").radius_m, rel=1e-12)
    assert p.mechanism.roller.bearing == "NBS LR 201 NPP"
    with pytest.raises(ProblemError, match=r"design\.discrete\.rollers\[1\]"):
        coarse_problem(VERY_COARSE, discrete__rollers=["6201-2RSH", "6201-2RSH"])


def test_the_choice_keeps_the_smoothest_roller_of_their_own_solves():
    problem = coarse_problem(VERY_COARSE, discrete__rollers=ROLLERS)
    chosen = solve(problem, discrete=False)
    rc = chosen.record["roller_choice"]
    assert rc["options"] == ROLLERS and len(rc["rows"]) == 2
    alone = {r: solve(with_roller(coarse_problem(VERY_COARSE), r), discrete=False) for r in ROLLERS}
    ok = {r: d.record["metrics"]["residual_velocity_std_rad_s"] for r, d in alone.items()
          if d.status == "optimal" and d.record["all_constraints_satisfied"]}
    assert ok, "neither roller gives a design on the very coarse problem"
    best = min(ok, key=ok.get)
    assert rc["chosen"] == best
    assert chosen.record["metrics"]["residual_velocity_std_rad_s"] == pytest.approx(ok[best], rel=1e-9)
    assert chosen.problem.mechanism.roller.bearing == best
