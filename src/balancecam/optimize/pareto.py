"""Pareto fronts: residual crank-speed std against a second objective (ε-constraint method).

The second objective is the friction loss per cycle (default), the spring's
mass or the cam's outer radius. The sweep is

1. the *anchor*: the design without the ε-constraint (the smoothest design the
   problem allows); its objective value ``f_max`` closes the front on the
   right;
2. ``N − 1`` ε levels ``ε_j = f_floor + j (f_max − f_floor) / N`` for
   ``j = 1 … N − 1`` (uniform, no tuning constant), where ``f_floor`` is the
   objective at which the cam can do nothing (friction 0; the lightest spring
   in the variable box; the zero-lift cam's radius ``R0,min − r_roller``);
   each is a full ``solve`` with the override ``{"max_friction_loss_J": ε}``
   (``max_spring_mass_kg``, ``max_outer_radius_m``), checked at the
   verification step with the same limit.

The ε-constraint method (Haimes, Lasdon & Wismer 1971; Miettinen, *Nonlinear
Multiobjective Optimization*, 1999, §3.2) also finds non-convex parts of a
front, which a weighted sum cannot. The levels are solved in rounds of K
(the number of workers) from the largest ε down; ``start="nearest"`` starts
each from the NLP solution of the nearest already-solved level (a serial
warm-start chain when K = 1), ``start="bound"`` from the solver's own start
built from the convex relaxation (independent of the other points).

The functions here take plain values; :mod:`balancecam.commands.pareto` is
the command around them.
"""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import math
import multiprocessing
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from ..errors import UserError
from ..problem import problem_from_payload, problem_payload


@dataclasses.dataclass(frozen=True)
class Objective:
    """A second objective of the front.

    Attributes
    ----------
    name : str
        Command-line name.
    column : str
        Column of ``pareto.csv`` (and key of :func:`point_values`).
    override : str
        Envelope / constraint field the ε level is written to.
    unit, label : str
        For tables and plots.
    """

    name: str
    column: str
    override: str
    unit: str
    label: str


OBJECTIVES = {
    "friction": Objective("friction", "friction_loss_J_per_cycle", "max_friction_loss_J", "J/cycle",
                          "guide friction loss per cycle"),
    "spring_mass": Objective("spring_mass", "spring_mass_kg", "max_spring_mass_kg", "kg",
                             "spring mass (active coils)"),
    "outer_radius": Objective("outer_radius", "outer_radius_m", "max_outer_radius_m", "m", "cam outer radius"),
}

DESIGN_COLUMNS = ("wire_diameter_m", "mean_diameter_m", "active_coils", "free_length_m", "preload_N",
                  "rate_N_per_m", "smoothing_window_deg", "base_radius_m", "max_lift_m")


def get_objective(name: str) -> Objective:
    """The :class:`Objective` called ``name`` (``friction``, ``spring_mass``, ``outer_radius``)."""
    try:
        return OBJECTIVES[name]
    except KeyError:
        raise UserError(f"--objective: {name!r} is not one of {', '.join(OBJECTIVES)}") from None


def point_values(mech, ev) -> dict:
    """Front coordinates and main design variables of one evaluated mechanism.

    Parameters
    ----------
    mech : balancecam.design.Mechanism
    ev : balancecam.design.Evaluation

    Returns
    -------
    dict
        ``residual_velocity_std_rad_s`` [rad/s], ``stock_velocity_std_rad_s``
        [rad/s], ``friction_loss_J_per_cycle`` [J], ``spring_mass_kg`` [kg]
        (active coils, as the constraint counts it), ``outer_radius_m`` [m] and
        :data:`DESIGN_COLUMNS`.
    """
    sp = mech.spring
    return {
        "residual_velocity_std_rad_s": ev.metrics["residual_velocity_std_rad_s"],
        "stock_velocity_std_rad_s": ev.metrics["stock_velocity_std_rad_s"],
        "friction_loss_J_per_cycle": ev.metrics["friction_loss_J_per_cycle"],
        "spring_mass_kg": mech.spring_mass_kg,
        "outer_radius_m": ev.cam["outer_radius_m"],
        "wire_diameter_m": sp.wire_diameter_m, "mean_diameter_m": sp.mean_diameter_m,
        "active_coils": sp.active_coils, "free_length_m": sp.free_length_m, "preload_N": mech.preload_N,
        "rate_N_per_m": mech.rate_N_per_m, "smoothing_window_deg": mech.smoothing_window_deg,
        "base_radius_m": mech.base_radius_m, "max_lift_m": ev.cam["max_lift_m"],
    }


def objective_floor(problem, objective: Objective) -> float:
    """The objective's value at which no balancing is possible (left end of the ε range).

    Friction: 0 J (a zero-lift cam). Spring mass: the lightest spring of the
    variable box, ρ π² d² D Na / 4 at the lower bounds. Outer radius: the
    zero-lift cam's surface radius R0,min − r_roller [m].
    """
    from .. import spring as sp

    v = problem.design.variables
    if objective.name == "friction":
        return 0.0
    if objective.name == "spring_mass":
        rho = sp.get_material(problem.mechanism.spring.material).density_kg_m3
        return float(sp.wire_mass(v.wire_diameter_m.lower, v.mean_diameter_m.lower, v.active_coils.lower, rho))
    lo = v.base_radius_m.value if v.base_radius_m.fixed else v.base_radius_m.lower
    return float(lo - problem.mechanism.cam.roller_radius_m)


def epsilon_levels(floor: float, anchor: float, points: int) -> np.ndarray:
    """The ``points − 1`` ε levels below the anchor, ascending.

    ``ε_j = floor + j (anchor − floor) / points`` for ``j = 1 … points − 1``:
    uniform between the floor (excluded: nothing to balance with) and the
    anchor's value (excluded: the anchor itself is the last point).
    """
    if points < 2:
        raise UserError(f"--points: need at least 2 (the unconstrained design and one ε level), got {points}")
    if not anchor > floor:
        raise UserError(f"the unconstrained design's objective ({anchor:.4g}) is not above its floor "
                        f"({floor:.4g}): there is no trade-off to sweep")
    j = np.arange(1, points)
    return floor + j * (anchor - floor) / points


# ---------------------------------------------------------------------------
# one point (runs in a worker process: takes and returns picklable values)
# ---------------------------------------------------------------------------


def solve_point(problem, objective_name: str, epsilon: float | None, init: dict | None = None,
                files: bool = True, html: bool = True, keep: bool = False) -> dict:
    """Solve one point of the front and return its row, warm start and design files.

    Parameters
    ----------
    problem : balancecam.problem.Problem or dict
        The problem, or its :func:`problem_payload`.
    objective_name : str
        Key of :data:`OBJECTIVES`.
    epsilon : float or None
        The ε level [objective unit]; ``None`` is the unconstrained anchor.
    init : dict, optional
        NLP start values (:func:`balancecam.optimize.solve.neighbour_start` of a neighbour).
    files : bool
        Write the design folder (solve format, plus report) and return its files.
    html : bool
        Include ``report.html`` (plots embedded) in the files.
    keep : bool
        Return the design itself (``design``: problem, mechanism, evaluation,
        record) so :func:`design_files` can write its folder later (the knee,
        known only after the sweep).

    Returns
    -------
    dict
        ``status`` (``optimal`` | ``infeasible`` | ``failed``), ``feasible``
        (optimal and every constraint met at the verification step),
        ``values`` (:func:`point_values`, empty unless optimal), ``seconds``,
        ``iterations``, ``retried`` (the warm start failed and the point was
        solved again from the convex-bound start), ``init`` (start values for neighbours, or None) and
        ``files`` {name: bytes}.
    """
    from ..pipeline import solve_and_record
    from .solve import neighbour_start

    if isinstance(problem, dict):
        problem = problem_from_payload(problem)
    obj = OBJECTIVES[objective_name]
    # the anchor with an infinite budget: the same NLP as the ε points (a parameter), row off in the check
    overrides = {obj.override: math.inf if epsilon is None else float(epsilon)}
    t0 = time.perf_counter()
    outcome, record = solve_and_record(problem, progress=False, init=init, overrides=overrides)
    retried = False
    if outcome.status != "optimal" and init is not None:
        # a warm start from a neighbour can lead IPOPT astray (restoration failure): try the bound start
        outcome, record = solve_and_record(problem, progress=False, init=None, overrides=overrides)
        retried = True
    seconds = time.perf_counter() - t0
    record["pareto"] = {"objective": obj.name, "epsilon": epsilon, "override": obj.override,
                        "start": "bound" if init is None or retried else "nearest", "retried_from_bound": retried}
    ok = outcome.status == "optimal"
    result = {"status": outcome.status, "solver_status": outcome.nlp.solver_status, "epsilon": epsilon,
              "seconds": seconds, "iterations": outcome.nlp.iterations, "retried": retried,
              "feasible": bool(ok and record.get("all_constraints_satisfied")),
              "values": point_values(outcome.mechanism, outcome.evaluation) if ok else {},
              "init": neighbour_start(outcome) if ok else None,
              "conflicts": outcome.nlp.conflicts, "files": {}, "design": None}
    design = (problem, outcome.mechanism if ok else None, outcome.evaluation if ok else None, record)
    if files:
        result["files"] = design_files(design, html)
    elif keep:  # the problem as its payload: a worker's result is pickled
        result["design"] = (problem_payload(problem),) + design[1:]
    return result


def prepare_point(problem, objective_name: str) -> None:
    """Generate the sweep's NLP in this worker while the anchor is solved in another (no result)."""
    from .solve import prepare

    if isinstance(problem, dict):
        problem = problem_from_payload(problem)
    prepare(problem, {OBJECTIVES[objective_name].override: math.inf})


def design_files(design, html: bool = True) -> dict:
    """A point's design folder (the solve format plus its report) as {file name: bytes}.

    Parameters
    ----------
    design : tuple
        (problem or its :func:`problem_payload`, mechanism or None, evaluation
        or None, record), as :func:`solve_point` keeps it.
    html : bool
        Include ``report.html``.
    """
    from ..output import write_json
    from ..record import write_design
    from ..report import write_report

    problem, mechanism, evaluation, record = design
    if isinstance(problem, dict):
        problem = problem_from_payload(problem)
    with tempfile.TemporaryDirectory(prefix="balancecam-point-") as tmp:
        tmp = Path(tmp)
        if mechanism is not None:
            write_design(tmp, problem, mechanism, evaluation, record)
        else:
            write_json(tmp / "design.json", record)
        write_report(tmp, html=html)
        return {p.name: p.read_bytes() for p in sorted(tmp.iterdir()) if p.is_file()}


# ---------------------------------------------------------------------------
# the sweep
# ---------------------------------------------------------------------------


class Progress:
    """A one-line progress display on stderr: points done, running, failed."""

    def __init__(self, total: int, label: str, stream=None, width: int = 24):
        self.total, self.label, self.width = total, label, width
        self.stream = stream if stream is not None else sys.stderr
        self.done = self.running = self.failed = 0
        self.t0 = time.perf_counter()
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())

    def update(self, *, started: int = 0, finished: int = 0, failed: int = 0) -> None:
        self.running += started - finished
        self.done += finished
        self.failed += failed
        filled = int(round(self.width * self.done / max(self.total, 1)))
        bar = "#" * filled + "." * (self.width - filled)
        line = (f"{self.label} [{bar}] {self.done}/{self.total} done, {self.running} running, "
                f"{self.failed} failed, {time.perf_counter() - self.t0:.0f} s")
        end = "" if self.tty and self.done < self.total else "\n"
        print(("\r" if self.tty else "") + line, end=end, file=self.stream, flush=True)


@dataclasses.dataclass
class ParetoResult:
    """A swept front.

    Attributes
    ----------
    objective : Objective
    points : list of dict
        One per point, ascending ε (the anchor last): :func:`solve_point`'s
        result plus ``index``, ``dominated``, ``on_front``, ``knee``.
    knee : int or None
        Index (into ``points``) of the knee of the front.
    floor : float
        Left end of the ε range [objective unit].
    wall_seconds : float
        Wall-clock time of the sweep [s].
    workers : int
        Points solved at once.
    start : str
        ``nearest`` or ``bound``.
    """

    objective: Objective
    points: list
    knee: int | None
    floor: float
    wall_seconds: float
    workers: int
    start: str

    def front(self) -> tuple[np.ndarray, np.ndarray]:
        """(objective values, residual std) of the front points, ascending objective."""
        pts = sorted((p for p in self.points if p["on_front"]), key=lambda p: p["values"][self.objective.column])
        return (np.array([p["values"][self.objective.column] for p in pts]),
                np.array([p["values"]["residual_velocity_std_rad_s"] for p in pts]))


def dominated_mask(x, y, feasible, rtol: float = 1e-9) -> np.ndarray:
    """Which feasible points are dominated (both objectives minimised).

    Point p is dominated when a feasible q has x_q ≤ x_p and y_q ≤ y_p with
    at least one strictly smaller (beyond ``rtol`` relative, so round-off ties
    are not counted). Infeasible points are never "dominated" (they are
    reported as failed instead).
    """
    x, y, feasible = np.asarray(x, float), np.asarray(y, float), np.asarray(feasible, bool)
    out = np.zeros(x.size, dtype=bool)
    tx, ty = rtol * np.max(np.abs(x[feasible]), initial=1.0), rtol * np.max(np.abs(y[feasible]), initial=1.0)
    for p in np.flatnonzero(feasible):
        q = feasible & (x <= x[p] + tx) & (y <= y[p] + ty) & ((x < x[p] - tx) | (y < y[p] - ty))
        out[p] = bool(q.any())
    return out


def knee_index(x, y) -> int | None:
    """Index of the knee: the point farthest from the chord between the front's ends.

    Both axes are normalised to [0, 1] over the front first (so the units do
    not decide the knee); the distance is the perpendicular distance to the
    straight line through the two end points (Das 1999, the "normal boundary"
    knee; Branke et al. 2004). Returns None for fewer than three points or a
    degenerate front.
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    if x.size < 3 or np.ptp(x) <= 0 or np.ptp(y) <= 0:
        return None
    u, v = (x - x.min()) / np.ptp(x), (y - y.min()) / np.ptp(y)
    i0, i1 = int(np.argmin(x)), int(np.argmax(x))
    dx, dy = u[i1] - u[i0], v[i1] - v[i0]
    d = np.abs(dx * (v - v[i0]) - dy * (u - u[i0])) / math.hypot(dx, dy)
    return int(np.argmax(d))


def front_std_at(front_x, front_y, x: float) -> float | None:
    """The front's residual std at objective value ``x`` by linear interpolation (None outside its range)."""
    fx, fy = np.asarray(front_x, float), np.asarray(front_y, float)
    if fx.size == 0 or x < fx.min() or x > fx.max():
        return None
    return float(np.interp(x, fx, fy))


def _executor(workers: int, scheduler: str | None):
    """(executor or None for in-process, points at once, closer)."""
    if scheduler:
        try:
            from dask.distributed import Client
        except ImportError:
            raise UserError("--scheduler needs dask.distributed: pip install 'balancecam[dask]' "
                            "(or pip install 'dask[distributed]')") from None
        try:
            client = Client(scheduler, timeout="20s")
        except (OSError, TimeoutError) as exc:
            raise UserError(f"--scheduler: cannot connect to {scheduler}: {exc}") from None
        k = workers or max(sum(client.nthreads().values()), 1)
        return client.get_executor(pure=False), k, client.close
    k = workers or 2
    if k == 1:
        return None, 1, lambda: None
    pool = cf.ProcessPoolExecutor(max_workers=k, mp_context=multiprocessing.get_context("spawn"))
    return pool, k, lambda: pool.shutdown(wait=True, cancel_futures=True)


def _run_round(executor, tasks, progress: Progress) -> list:
    """Solve a list of (problem, objective, ε, init, files, html, keep) tasks; results in task order."""
    if executor is None:
        out = []
        for t in tasks:
            progress.update(started=1)
            r = solve_point(*t)
            progress.update(finished=1, failed=int(not r["feasible"]))
            out.append(r)
        return out
    futures = {executor.submit(solve_point, *t): i for i, t in enumerate(tasks)}
    progress.update(started=len(tasks))
    out = [None] * len(tasks)
    for fut in cf.as_completed(futures):
        r = fut.result()
        out[futures[fut]] = r
        progress.update(finished=1, failed=int(not r["feasible"]))
    return out


def sweep(problem, *, objective: str = "friction", points: int = 15, workers: int | None = None,
          scheduler: str | None = None, start: str = "nearest", designs: str = "knee", html: str = "all",
          stream=None) -> ParetoResult:
    """Sweep the front of residual speed std against ``objective`` (ε-constraint).

    Parameters
    ----------
    problem : balancecam.problem.Problem
        Needs ``[mechanism]`` and ``[design]``.
    objective : str
        ``friction`` | ``spring_mass`` | ``outer_radius``.
    points : int
        Points in total: the unconstrained anchor and ``points − 1`` ε levels.
    workers : int, optional
        Points solved at once (default 2 locally; the cluster's threads with
        ``scheduler``). 1 solves in this process.
    scheduler : str, optional
        Address of a dask.distributed scheduler; the points run there.
    start : str
        ``nearest`` (warm start from the nearest solved point) or ``bound``
        (each point from the convex-relaxation start).
    designs : str
        ``knee`` (default) | ``all`` | ``none``: which points come with their
        design folder files (cut files, drawing, plots, report). ``knee``
        writes the knee's after the sweep, from the design its worker kept
        (the smoothest feasible point's when the front is too short for a knee).
    html : str
        ``all`` | ``knee`` | ``none``: which of those points get a ``report.html``.
    stream : file, optional
        Progress output (default stderr).

    Returns
    -------
    ParetoResult
    """
    if problem.mechanism is None or problem.design is None:
        raise UserError("pareto needs [mechanism] and [design] sections in the problem file")
    obj = get_objective(objective)
    if start not in ("nearest", "bound"):
        raise UserError(f"--start: {start!r} is not one of nearest, bound")
    if points < 2:
        raise UserError(f"--points: need at least 2, got {points}")
    if workers is not None and workers < 1:
        raise UserError(f"--workers: must be ≥ 1, got {workers}")
    if designs not in ("all", "knee", "none"):
        raise UserError(f"--designs: {designs!r} is not one of all, knee, none")
    if html not in ("all", "knee", "none"):
        raise UserError(f"--html: {html!r} is not one of all, knee, none")
    files, keep = designs == "all", designs == "knee"
    floor = objective_floor(problem, obj)
    progress = Progress(points, f"pareto {problem.name}", stream=stream)
    t0 = time.perf_counter()
    executor, k, close = _executor(workers, scheduler)
    want_html = html == "all"
    sent = problem if executor is None else problem_payload(problem)
    try:
        for _ in range(k - 1 if executor is not None and scheduler is None else 0):
            executor.submit(prepare_point, sent, obj.name)  # the other workers build the NLP meanwhile
        (anchor,) = _run_round(executor, [(sent, obj.name, None, None, files, want_html, keep)], progress)
        if anchor["status"] != "optimal":
            raise UserError(f"{problem.name}: the unconstrained design is {anchor['status']} "
                            f"({anchor['solver_status']}); solve it first (balancecam solve)")
        levels = epsilon_levels(floor, anchor["values"][obj.column], points)
        solved = [(anchor["values"][obj.column], anchor)]
        results = {None: anchor}

        def task(eps):
            init = None
            if start == "nearest":
                near = min((s for s in solved if s[1]["init"] is not None), key=lambda s: abs(s[0] - eps),
                           default=None)
                init = near[1]["init"] if near else None
            return (sent, obj.name, float(eps), init, files, want_html, keep)

        def finish(eps, r):
            results[float(eps)] = r
            progress.update(finished=1, failed=int(not r["feasible"]))
            if r["status"] == "optimal":
                solved.append((r["values"][obj.column], r))

        pending = list(levels[::-1])   # largest budget first
        if executor is None:
            # serial: one chain down from the anchor, each level from the one above
            for eps in pending:
                progress.update(started=1)
                finish(eps, solve_point(*task(eps)))
        else:
            # chains of neighbouring levels, one per worker, each point started from the previous
            # point of its chain (a warm start is only as good as its neighbour is near). The top
            # chain starts below the anchor, the second at the smallest budget from a flat lift,
            # any further ones spread between; a chain that finishes takes the pending level
            # nearest its last, so the chains walk towards each other and meet where the work
            # balances. With --start bound every point starts from the convex bound instead.
            asc = sorted(pending)
            n = min(k, len(asc))
            firsts = [asc[-1]] + [asc[round((i - 1) * len(asc) / (n - 1))] for i in range(1, n)]
            flat = {"lift_nodes": np.zeros(problem.design.lift.nodes)}
            running = {}

            def submit(c, eps, init):
                pending.remove(eps)
                t = task(eps)
                init = init if start == "nearest" else None
                running[executor.submit(solve_point, *t[:3], init if init is not None else t[3], *t[4:])] = (c, eps)
                progress.update(started=1)

            for c, eps in enumerate(firsts):
                submit(c, eps, flat if c else None)
            while running:
                done = next(cf.as_completed(running))
                c, last = running.pop(done)
                r = done.result()
                finish(last, r)
                if pending:
                    submit(c, min(pending, key=lambda e: abs(e - last)), r["init"] if r["status"] == "optimal" else None)
    finally:
        close()
    wall = time.perf_counter() - t0
    pts = [results[float(e)] for e in levels] + [anchor]
    for i, p in enumerate(pts):
        p["index"] = i
    feas = np.array([p["feasible"] for p in pts])
    x = np.array([p["values"].get(obj.column, np.nan) for p in pts])
    y = np.array([p["values"].get("residual_velocity_std_rad_s", np.nan) for p in pts])
    dom = dominated_mask(np.nan_to_num(x), np.nan_to_num(y), feas)
    front_idx = [i for i in range(len(pts)) if feas[i] and not dom[i]]
    front_idx.sort(key=lambda i: x[i])
    kf = knee_index(x[front_idx], y[front_idx]) if front_idx else None
    knee = front_idx[kf] if kf is not None else None
    # the folder --designs knee writes: the knee, or the smoothest feasible point of a front too
    # short to have one
    shown = knee if knee is not None else min(front_idx, key=lambda i: y[i], default=None)
    for i, p in enumerate(pts):
        p["dominated"] = bool(dom[i])
        p["on_front"] = i in front_idx
        p["knee"] = i == knee
        kept = p.pop("design", None)
        if i == shown and kept is not None:
            p["files"] = design_files(kept, html != "none")
    return ParetoResult(obj, pts, knee, floor, wall, k, start)


# ---------------------------------------------------------------------------
# the thesis' design for comparison
# ---------------------------------------------------------------------------


def find_compare_problem(problem_path: Path):
    """The thesis-design problem next to ``problem_path``: same engine, a [mechanism], nothing to optimise.

    "Nothing to optimise": no ``[design]``, or a ``[design]`` that only sets
    constraint limits (its ``[design.variables]`` are the defaults), as
    ``gx120_seed_design.toml``, which holds the thesis' design to the same
    checks as the optimum.

    Returns the loaded problem or None. Files are tried in name order; the
    first whose ``[engine]`` equals the given problem's is taken.
    """
    from ..errors import ProblemError
    from ..problem import has_design_variables, load_problem

    problem_path = Path(problem_path)
    base = load_problem(problem_path)
    for cand in sorted(problem_path.parent.glob("*.toml")):
        if cand.resolve() == problem_path.resolve():
            continue
        try:
            p = load_problem(cand)
        except (ProblemError, UserError):
            continue
        if p.mechanism is not None and p.engine == base.engine and not has_design_variables(p):
            return p
    return None


def thesis_point(problem, compare=None) -> dict:
    """The thesis' construction (:func:`balancecam.seed.seed_design`) on ``problem``'s engine and limits.

    Parameters
    ----------
    problem : balancecam.problem.Problem
        The swept problem (its engine at the verification step and its
        ``[design.constraints]`` are used).
    compare : balancecam.problem.Problem, optional
        Whose ``[mechanism]`` (spring, preload, roller, guides, construction
        settings) is the thesis design; default: ``problem``'s own mechanism
        with the ``[mechanism.seed]`` defaults (the thesis' Table 7 values).

    Returns
    -------
    dict
        :func:`point_values` plus ``feasible``, ``violated`` (constraint
        names) and ``problem`` (the mechanism's source).
    """
    from ..seed import seed_design

    src = compare if compare is not None else problem
    eng = dataclasses.replace(problem.engine, crank_step_deg=problem.design.solver.verify_step_deg)
    hybrid = src.replace(engine=eng, design=problem.design)
    hybrid = dataclasses.replace(hybrid, path=problem.path)
    sd = seed_design(hybrid)
    vals = point_values(sd.mechanism, sd.evaluation)
    bad = [k for k, c in sd.evaluation.constraints.items() if not c["satisfied"]]
    return {"values": vals, "feasible": not bad, "violated": bad, "problem": src.name}


def compare_with_front(front_x, front_y, thesis: dict, column: str) -> dict:
    """Where the thesis' design lies relative to the front.

    Returns ``{"position": "above" | "on" | "below" | "beyond-right" |
    "beyond-left", "front_std_rad_s": interpolated std or None,
    "thesis_std_rad_s", "thesis_objective"}``. "on" means within 0.5 % of the
    front's std (the NLP/verification agreement is ~0.3 %); beyond-right
    compares with the front's best (smoothest) point, beyond-left with its
    leftmost point.
    """
    tx, ty = thesis["values"][column], thesis["values"]["residual_velocity_std_rad_s"]
    fx, fy = np.asarray(front_x, float), np.asarray(front_y, float)
    ref = front_std_at(fx, fy, tx)
    if ref is None:
        pos = "beyond-right" if fx.size and tx > fx.max() else "beyond-left"
        ref_y = float(fy[np.argmax(fx)] if pos == "beyond-right" else fy[np.argmin(fx)]) if fx.size else None
        return {"position": pos, "front_std_rad_s": ref_y, "thesis_std_rad_s": ty, "thesis_objective": tx,
                "thesis_at_or_above": ref_y is not None and ty >= ref_y * (1 - 5e-3)}
    pos = "on" if abs(ty - ref) <= 5e-3 * ref else ("above" if ty > ref else "below")
    return {"position": pos, "front_std_rad_s": ref, "thesis_std_rad_s": ty, "thesis_objective": tx,
            "thesis_at_or_above": pos in ("on", "above")}


def front_checks(eps, std, feasible, thesis_position: dict | None = None, rtol: float = 1e-3) -> dict:
    """The acceptance checks of a swept front (used by the tests and benchmarks/pareto_front.py).

    Parameters
    ----------
    eps : array_like
        ε level of each point (inf for the unconstrained anchor).
    std : array_like
        Residual speed std of each point at the verification step [rad/s].
    feasible : array_like of bool
    thesis_position : dict, optional
        :func:`compare_with_front`'s result.
    rtol : float
        Relative slack for "non-increasing": a point may exceed its
        smaller-budget neighbour by this fraction (the NLP stops at IPOPT's
        tolerance and the verification differs from the NLP by ~0.3 %, far
        above the differences this allows between neighbours' round-off).

    Returns
    -------
    dict
        ``all_feasible``, ``monotone`` (std non-increasing as ε grows),
        ``increases`` (index pairs that break it), ``thesis_at_or_above``.
    """
    eps, std, feasible = np.asarray(eps, float), np.asarray(std, float), np.asarray(feasible, bool)
    order = np.argsort(eps, kind="stable")
    s = std[order]
    bad = [(int(order[i]), int(order[i + 1])) for i in range(s.size - 1)
           if not (s[i + 1] <= s[i] * (1 + rtol))]
    return {"all_feasible": bool(feasible.all()), "monotone": not bad, "increases": bad,
            "thesis_at_or_above": None if thesis_position is None else bool(thesis_position["thesis_at_or_above"])}
