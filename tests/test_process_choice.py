"""The cutting process as a discrete design choice (design.tolerances.process_options).

Independent values: the choice rule applied by hand to rows whose answer is known (the smoothest, the cheaper of
equal ones, the cheapest within 5 %, the reliability filter), and, end to end, the physical expectation that a
ground cam's ±5 µm profile passes more as-built draws than a laser-cut one's ±0.1 mm on the same nominal design.
"""

import csv

import pytest
from _coarse import VERY_COARSE, coarse_problem

from balancecam.api import choose_option, solve
from balancecam.errors import ProblemError


def _row(process, cost, residual, share, status="optimal"):
    return {"process": process, "relative_cost": cost, "residual_velocity_std_rad_s": residual,
            "all_checks_pass_probability": share, "status": status}


ROWS = [_row("laser", 1.0, 1.06, 0.991), _row("milled", 3.0, 0.95, 0.995), _row("ground", 6.0, 0.88, 0.9945),
        _row("wire-edm", 4.0, 0.90, 0.97)]


def test_choice_rules_by_hand():
    # smoothest of all: ground 0.88
    assert ROWS[choose_option(ROWS, "smoothest")[0]]["process"] == "ground"
    # held to 99 %: wire-edm (0.97) drops out, ground still the smoothest
    k, why = choose_option(ROWS, "smoothest", reliability=0.99)
    assert ROWS[k]["process"] == "ground" and "99 %" in why
    # cheapest within 5 % of 0.88 (<= 0.924): wire-edm (cost 4) at 0.90, unless held to 99 %: then ground (cost 6)
    assert ROWS[choose_option(ROWS, "cheapest", 0.05)[0]]["process"] == "wire-edm"
    assert ROWS[choose_option(ROWS, "cheapest", 0.05, reliability=0.99)[0]]["process"] == "ground"
    # within 20 % (<= 1.056) milled qualifies; within 21 % (<= 1.0648) laser does
    assert ROWS[choose_option(ROWS, "cheapest", 0.20)[0]]["process"] == "milled"
    assert ROWS[choose_option(ROWS, "cheapest", 0.21)[0]]["process"] == "laser"
    # equal residuals (a nominal design is the same for every process): the cheaper
    tie = [_row("ground", 6.0, 0.873, 0.88), _row("laser", 1.0, 0.873, 0.0005)]
    assert tie[choose_option(tie, "smoothest")[0]]["process"] == "laser"
    # none reaches 99 %: the one that passes most, and the reason says so
    k, why = choose_option(tie, "smoothest", reliability=0.99)
    assert tie[k]["process"] == "ground" and why.startswith("no process reaches 99 %")
    # no design at all
    assert choose_option([_row("laser", 1.0, None, None, "infeasible")])[0] is None


def test_process_options_end_to_end(tmp_path):
    problem = coarse_problem(VERY_COARSE, name="vc_process", tolerances__process_options=["laser", "ground"],
                             tolerances__draws=120)
    d = solve(problem, discrete=False)
    pc = d.record["process_choice"]
    laser, ground = pc["rows"]
    # reliability 0: one nominal design, checked as built by each process
    assert laser["residual_velocity_std_rad_s"] == pytest.approx(ground["residual_velocity_std_rad_s"], rel=1e-12)
    assert ground["all_checks_pass_probability"] > laser["all_checks_pass_probability"]
    # equal residuals: the cheaper (laser) is chosen, and the folder is its design
    assert pc["chosen"] == "laser" and laser["chosen"] and not ground["chosen"]
    assert d.problem.design.tolerances.process == "laser" and d.record["as_built"]["process"] == "laser"
    d.write(tmp_path / "out")
    with open(tmp_path / "out" / "processes.csv", newline="") as fh:
        table = list(csv.DictReader(fh))
    assert [r["process"] for r in table] == ["laser", "ground"] and table[0]["chosen"] == "True"
    assert (tmp_path / "out" / "processes.png").is_file()
    assert "Cutting process" in (tmp_path / "out" / "report.md").read_text()


def test_a_process_listed_twice_names_its_key():
    with pytest.raises(ProblemError, match=r"^design\.tolerances\.process_options\[1\]"):
        coarse_problem(VERY_COARSE, tolerances__process_options=["laser", "laser"])


def test_cli_process_errors_are_one_line(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    problem = Path(__file__).resolve().parents[1] / "problems" / "gx120_optimal.toml"
    for bad, word in ((["laser", "laser"], "twice"), (["lazer"], "invalid choice")):
        r = subprocess.run([sys.executable, "-m", "balancecam", "solve", str(problem), "--process", *bad,
                            "--out", str(tmp_path / "out")], capture_output=True, text=True)
        assert r.returncode == 2 and word in r.stderr and "Traceback" not in r.stderr
        assert r.stderr.strip().count("\n") == 0
        assert not (tmp_path / "out").exists()
