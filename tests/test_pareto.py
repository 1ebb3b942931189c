"""Pareto sweep: front bookkeeping (closed forms), and a coarse 4-point front end to end.

The full 15-point front of problems/gx120_optimal.toml is checked by
benchmarks/pareto_front.py (15 NLPs: too slow for the suite).
"""

import csv
import glob
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from balancecam import constraints as cons
from balancecam import spring as sp
from balancecam.cli import main as balancecam
from balancecam.errors import UserError
from balancecam.optimize import front
from balancecam.studies import pareto_report
from balancecam.problem import load_problem
from _coarse import VERY_COARSE, coarse_optimal_text  # noqa: E402  (tests/_coarse.py)

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


# ---------------------------------------------------------------------------
# pure functions
# ---------------------------------------------------------------------------


def test_knee_of_a_quarter_circle_is_at_45_degrees():
    # Front on the arc (x−1)² + (y−1)² = 1, x, y ∈ [0, 1] (both axes already
    # span [0, 1]). The chord joins (0, 1) and (1, 0); the farthest arc point
    # from it is x = y = 1 − 1/√2 (closed form). With 201 points the nearest
    # sample is within half a step (0.0025 in x) of it.
    t = np.linspace(0, 0.5 * np.pi, 201)
    x, y = 1 - np.sin(t), 1 - np.cos(t)
    i = front.knee_index(x, y)
    assert abs(x[i] - (1 - 1 / math.sqrt(2))) <= 0.0025


def test_knee_does_not_depend_on_units():
    # Scaling one axis (J → mJ) must not move the knee: axes are normalised.
    x = np.array([0.1, 0.3, 0.5, 0.9, 1.2])
    y = np.array([3.0, 1.0, 0.6, 0.3, 0.2])
    assert front.knee_index(x, y) == front.knee_index(1e3 * x, y) == 1
    assert front.knee_index(x[:2], y[:2]) is None  # no interior point


def test_dominated_mask_against_brute_force():
    # Random point clouds: compare with the textbook definition written out
    # independently (weak dominance in both, strict in one), feasible only.
    rng = np.random.default_rng(3)
    for _ in range(20):
        x, y = rng.random(12), rng.random(12)
        x[3], y[3] = x[4], y[4]  # a duplicate: neither dominates the other
        feas = rng.random(12) > 0.2
        want = np.array([feas[p] and any(feas[q] and x[q] <= x[p] and y[q] <= y[p] and (x[q] < x[p] or y[q] < y[p])
                                         for q in range(12)) for p in range(12)])
        np.testing.assert_array_equal(front.dominated_mask(x, y, feas), want)


def test_epsilon_levels_uniform_between_floor_and_anchor():
    eps = front.epsilon_levels(0.0, 1.5, 15)
    np.testing.assert_allclose(eps, 0.1 * np.arange(1, 15), rtol=1e-12)
    with pytest.raises(UserError, match="no trade-off"):
        front.epsilon_levels(1.0, 1.0, 4)
    with pytest.raises(UserError, match="at least 2"):
        front.epsilon_levels(0.0, 1.0, 1)


def test_spring_mass_floor_is_the_lightest_spring_of_the_box():
    # ρ π² d² D Na / 4 (wire length π D Na, section π d²/4) at the lower bounds
    # of gx120_optimal: d = 2 mm, D = 15 mm, Na = 3, chrome-silicon wire.
    p = load_problem(PROBLEMS / "gx120_optimal.toml")
    rho = sp.get_material("chrome_silicon").density_kg_m3
    want = rho * math.pi**2 * 0.002**2 * 0.015 * 3.0 / 4.0
    assert front.objective_floor(p, front.get_objective("spring_mass")) == pytest.approx(want, rel=1e-12)
    # outer radius: the zero-lift cam surface, R0 (fixed 50 mm) − the 6201 roller's radius (32 mm / 2)
    assert front.objective_floor(p, front.get_objective("outer_radius")) == pytest.approx(0.034, rel=1e-12)


def test_compare_with_front_positions():
    fx, fy = np.array([0.2, 0.6, 1.0]), np.array([2.0, 0.8, 0.4])
    th = lambda x, y: {"values": {"friction_loss_J_per_cycle": x, "residual_velocity_std_rad_s": y}}
    col = "friction_loss_J_per_cycle"
    # at x = 0.4 the front interpolates linearly to (2.0 + 0.8) / 2 = 1.4
    r = pareto_report.compare_with_front(fx, fy, th(0.4, 2.0), col)
    assert r["position"] == "above" and r["front_std_rad_s"] == pytest.approx(1.4, rel=1e-12)
    assert pareto_report.compare_with_front(fx, fy, th(0.4, 1.0), col)["position"] == "below"
    assert pareto_report.compare_with_front(fx, fy, th(0.4, 1.401), col)["position"] == "on"
    r = pareto_report.compare_with_front(fx, fy, th(1.3, 0.5), col)
    assert r["position"] == "beyond-right" and r["thesis_at_or_above"]
    assert not pareto_report.compare_with_front(fx, fy, th(1.3, 0.3), col)["thesis_at_or_above"]


def test_front_checks_flag_an_increase():
    eps = np.array([0.1, 0.2, np.inf, 0.3])
    ok = front.front_checks(eps, [3.0, 2.0, 0.5, 1.0], [True] * 4)
    assert ok["monotone"] and ok["all_feasible"]
    bad = front.front_checks(eps, [3.0, 2.0, 0.5, 2.5], [True, True, True, False])
    assert not bad["monotone"] and bad["increases"] == [(1, 3)] and not bad["all_feasible"]


def test_every_shipped_problem_survives_the_trip_to_a_worker():
    # The problem goes to worker processes pickled as itself (the design variables' classes, made by
    # make_dataclass, are bound in config.design so pickle finds them); it must come back equal (frozen
    # dataclasses compare by value), and a spawned process (no state of this one) must read it the same
    import pickle
    import subprocess
    import sys
    blobs = []
    for f in sorted(glob.glob(str(PROBLEMS / "*.toml"))):
        if f.endswith("gx120_bench.toml"):  # a bench study, not a problem
            continue
        p = load_problem(f)
        assert pickle.loads(pickle.dumps(p)) == p, f
        blobs.append(pickle.dumps(p))
    code = ("import pickle, sys; ps = pickle.load(sys.stdin.buffer); "
            "print(len(ps), sum(p.design is not None for p in ps))")
    run = subprocess.run([sys.executable, "-c", code], input=pickle.dumps([pickle.loads(b) for b in blobs]),
                         capture_output=True, check=True)
    assert run.stdout.split() == [str(len(blobs)).encode(), str(sum(pickle.loads(b).design is not None
                                                                    for b in blobs)).encode()]


def test_thesis_problem_is_found_next_to_the_optimal_one():
    # gx120_seed_design.toml has the same [engine], a [mechanism] and only constraint limits in [design]
    cmp = pareto_report.find_compare_problem(PROBLEMS / "gx120_optimal.toml")
    assert cmp is not None and cmp.name == "gx120_seed_design"


def test_pareto_cli_errors_are_one_line(capsys):
    assert balancecam(["pareto", str(PROBLEMS / "gx120_idle.toml")]) == 2
    assert "needs [mechanism] and [design]" in capsys.readouterr().err


# ---------------------------------------------------------------------------
# a coarse front end to end
# ---------------------------------------------------------------------------


def coarse_problem(tmp_path: Path, name="coarse") -> Path:
    """gx120_optimal.toml with a very coarse NLP (8° grid, 24 nodes) and a 1° verification.

    The larger constraint back-off (1 % instead of 0.2 %) keeps the 8°-grid
    designs feasible at the 1° check (the pressure angle peaks between grid
    points); the physics is unchanged.
    """
    text = coarse_optimal_text(VERY_COARSE)
    subs = [(r'name = "gx120_optimal"', f'name = "{name}"'),
            (r"verify_step_deg = 1\.0", "verify_step_deg = 1.0\nconstraint_backoff = 0.01")]
    for pat, rep in subs:
        text, n = re.subn(pat, rep, text, count=1)
        assert n == 1, pat
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def coarse_front(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("pareto")
    prob = coarse_problem(tmp)
    out = tmp / "front"
    rc = balancecam(["pareto", str(prob), "--points", "4", "--workers", "2", "--designs", "all", "--html", "knee",
                     "--compare", str(PROBLEMS / "gx120_seed_design.toml"), "--out", str(out)])
    assert rc == 0
    with open(out / "pareto.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    return prob, out, rows, json.loads((out / "pareto.json").read_text())


def test_coarse_front_is_monotone_feasible_and_above_the_thesis(coarse_front):
    prob, out, rows, summ = coarse_front
    eps = np.array([float(r["epsilon"]) for r in rows])
    std = np.array([float(r["residual_velocity_std_rad_s"]) for r in rows])
    fric = np.array([float(r["friction_loss_J_per_cycle"]) for r in rows])
    feas = np.array([r["feasible"] == "1" for r in rows])
    chk = front.front_checks(eps, std, feas, summ["thesis"])
    assert chk["all_feasible"] and chk["monotone"], (chk, std)
    # each ε point uses its friction budget (the ε-constraint is active: more friction would buy
    # smoothness) up to the NLP's tightening: constraints.tighten takes fraction × max(ε, scale) off a
    # "max" limit, fraction = limit_margin + back-off and the row's 1 J scale, so below 1 J the budget
    # shrinks by a fixed fraction J (3.5 % of the 0.57 J point). The check's friction is the NLP's to
    # the grids (1e-5 measured): rtol 1e-4.
    p = load_problem(prob)
    fraction = p.design.constraints.limit_margin + p.design.solver.constraint_backoff
    scale = cons.BY_NAME["max_friction_loss_J"].scale
    np.testing.assert_array_less(fric[:-1], eps[:-1] * (1 + 1e-6))
    np.testing.assert_allclose(fric[:-1], [cons.tighten(e, "max", fraction, scale) for e in eps[:-1]], rtol=1e-4)
    # the ε levels are j f_max / 4 of the anchor's friction
    np.testing.assert_allclose(eps[:-1], fric[-1] * np.arange(1, 4) / 4, rtol=1e-9)
    # the thesis design (its own construction, same engine and limits) is no better than the front
    assert summ["thesis"]["thesis_at_or_above"]
    # four feasible points with rising friction and falling std are all on the front: a knee exists
    # (pareto.knee_index returns None only for fewer than three front points or a flat axis)
    assert summ["knee"] is not None
    assert [r["knee"] for r in rows].count("1") == 1 and rows[summ["knee"]["index"]]["knee"] == "1"


def test_coarse_front_writes_a_solve_format_folder_per_point(coarse_front):
    prob, out, rows, summ = coarse_front
    assert (out / "pareto.png").stat().st_size > 10_000
    for r in rows:
        d = out / r["design_dir"]
        rec = json.loads((d / "design.json").read_text())
        assert rec["status"] == "optimal"
        for f in ("profile.csv", "velocity.csv", "cam.dxf", "spring.txt", "speed.png", "report.md"):
            assert (d / f).is_file(), f
        # the row's numbers are the design's
        assert float(r["residual_velocity_std_rad_s"]) == pytest.approx(
            rec["metrics"]["residual_velocity_std_rad_s"], rel=1e-9)
        assert float(r["wire_diameter_m"]) == pytest.approx(rec["spring"]["wire_diameter_m"], rel=1e-9)
    knee = summ["knee"]
    assert knee is not None  # see the test above
    assert (out / knee["design_dir"] / "report.html").is_file()
    # --html knee: the knee's folder only
    assert [p.parent for p in out.rglob("report.html")] == [out / knee["design_dir"]]


@pytest.fixture(scope="module")
def two_point_front(coarse_front, tmp_path_factory):
    """The coarse problem's 2-point front, serial in this process, default --designs (knee), --start bound.

    Each point from the convex bound's start, not the anchor's solution: on this coarse problem the
    anchor (budget inactive, its multiplier zero) is a start IPOPT cannot use for the f_max/2 level, which
    took 558 iterations (22 s) from it against 54 (2.3 s) from the bound's start.
    """
    prob = coarse_front[0]
    out = tmp_path_factory.mktemp("pareto2") / "knee"
    rc = balancecam(["pareto", str(prob), "--points", "2", "--workers", "1", "--start", "bound", "--compare", "none",
                     "--out", str(out)])
    assert rc == 0
    with open(out / "pareto.csv", newline="") as fh:
        return out, list(csv.DictReader(fh))


def test_default_sweep_writes_the_knee_folder_only_and_the_same_numbers(coarse_front, two_point_front):
    # --designs knee (the default): every point in pareto.csv, one design folder (written after
    # the sweep from the design its worker kept); serial in this process, the 2-point sweep's
    # ε level is the 4-point sweep's f_max/2, started from the bound's start here and from the
    # 3/4 f_max point there: the same optimum to IPOPT's tolerance
    prob, out, rows, summ = coarse_front
    knee_out, krows = two_point_front
    assert len(krows) == 2
    # two points have no knee: the folder is the smoothest point's (the unconstrained anchor, last row)
    assert json.loads((knee_out / "pareto.json").read_text())["knee"] is None
    folders = sorted(p.name for p in (knee_out / "points").iterdir())
    assert [r["design_dir"] for r in krows] == ["", "points/01"] and folders == ["01"]
    d = knee_out / "points" / "01"
    for f in ("design.json", "profile.csv", "cam.dxf", "cam.pdf", "report.md", "report.html"):
        assert (d / f).is_file(), f
    mid = next(r for r in rows if abs(float(r["epsilon"]) - float(krows[0]["epsilon"])) < 1e-12)
    # same NLP, other start, other process: IPOPT's tolerance apart
    assert float(krows[0]["residual_velocity_std_rad_s"]) == pytest.approx(
        float(mid["residual_velocity_std_rad_s"]), rel=1e-6)


def test_dask_cluster_gives_the_in_process_numbers(coarse_front, two_point_front, tmp_path):
    # Same tasks, same starts → the same IPOPT runs: both points of the 2-point sweep start
    # from the convex bound's start (--start bound) on the cluster and in this process, so the
    # numbers must agree to round-off.
    distributed = pytest.importorskip("dask.distributed")
    prob = coarse_front[0]
    rows = two_point_front[1]
    # one worker process: another process than this one is the claim, and each worker pays its imports
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, dashboard_address=None,
                                  processes=True) as cluster:
        rc = balancecam(["pareto", str(prob), "--points", "2", "--scheduler", cluster.scheduler_address,
                         "--start", "bound", "--compare", "none", "--html", "none", "--out", str(tmp_path / "dask")])
    assert rc == 0
    with open(tmp_path / "dask" / "pareto.csv", newline="") as fh:
        drows = list(csv.DictReader(fh))
    want = {float(r["epsilon"]): float(r["residual_velocity_std_rad_s"]) for r in rows}
    for r in drows:
        assert float(r["residual_velocity_std_rad_s"]) == pytest.approx(want[float(r["epsilon"])], rel=1e-9)


def test_every_objective_overrides_a_limit_the_nlp_and_the_check_both_know():
    # The ε level is a design.constraints key, which the NLP (through the
    # registry row whose limit it is) and the check both read; a rename on
    # either side would silently drop it.
    import dataclasses

    from balancecam.constraints import REGISTRY
    from balancecam.config.design import ConstraintsConfig
    from balancecam.optimize.nlp import _limit_field

    lim_fields = {f.name for f in dataclasses.fields(ConstraintsConfig)}
    row_limits = {_limit_field(c) for c in REGISTRY}
    for obj in front.OBJECTIVES.values():
        assert obj.override in lim_fields and obj.override in row_limits, obj


def test_a_failing_comparison_still_writes_the_front(coarse_front, tmp_path, capsys):
    # issue 24: pareto computed all its points, then raised at the optional comparison and wrote nothing.
    # gx120_idle has no [mechanism], so there is no thesis design to compare: a warning, and the front is written
    prob = coarse_front[0]
    out = tmp_path / "front"
    rc = balancecam(["pareto", str(prob), "--points", "2", "--workers", "1", "--start", "bound", "--designs", "none",
                     "--compare", str(PROBLEMS / "gx120_idle.toml"), "--out", str(out)])
    assert rc == 0
    summ = json.loads((out / "pareto.json").read_text())
    assert summ["thesis"] is None and "gx120_idle" in summ["comparison_warning"]
    assert "warning" in capsys.readouterr().err
    with open(out / "pareto.csv", newline="") as fh:
        assert len(list(csv.DictReader(fh))) == 2
