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
front, which a weighted sum cannot. The levels are solved as chains of
neighbours, one per worker (one down from the anchor, one up from the
smallest budget, further ones spread between; a serial chain from the
anchor when K = 1); with ``start="nearest"`` each point starts from the
previous one of its chain (primal–dual), with ``start="bound"`` from the
solver's own start built from the convex relaxation (independent of the
other points).

This module runs the sweep (:func:`sweep`: the points, the worker processes or
a dask cluster, the warm-start chains, the progress line); the front maths is
:mod:`.front`, a point's design folder and the thesis comparison
:mod:`.pareto_report`. The functions take plain values;
:mod:`balancecam.commands.pareto` is the command around them.
"""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import math
import multiprocessing
import sys
import time

import numpy as np

from .. import flywheel as fw
from ..errors import UserError
from ..flywheel_study import flywheel_mass_factor
from ..interrupt import worker_init
from ..pipeline import solve_and_record
from ..optimize.front import (FAMILY_OBJECTIVES, OBJECTIVES, Objective, dominated_mask, epsilon_levels, family_levels,
                    family_winners, get_objective, knee_index, objective_floor, point_values, winning_ranges)
from ..optimize.goal import flywheel_bounds
from .pareto_report import design_files
from ..optimize.solve import neighbour_start, operating_points, prepare


# ---------------------------------------------------------------------------
# one point (runs in a worker process: takes and returns picklable values)
# ---------------------------------------------------------------------------


def solve_point(problem, objective_name: str, epsilon: float | None, init: dict | None = None,
                files: bool = True, html: bool = True, keep: bool = False) -> dict:
    """Solve one point of the front and return its row, warm start and design files.

    Parameters
    ----------
    problem : balancecam.problem.Problem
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
    obj = OBJECTIVES[objective_name]
    # the anchor with an infinite budget: the same NLP as the ε points (a parameter), row off in the check
    overrides = {obj.override: math.inf if epsilon is None else float(epsilon)}
    t0 = time.perf_counter()
    outcome, record = solve_and_record(problem, progress=False, init=init, overrides=overrides)
    retried = False
    if outcome.status != "optimal" and init:
        # a warm start from a neighbour can lead IPOPT astray (restoration failure): try the bound start
        outcome, record = solve_and_record(problem, progress=False, init=None, overrides=overrides)
        retried = True
    seconds = time.perf_counter() - t0
    record["pareto"] = {"objective": obj.name, "epsilon": epsilon, "override": obj.override,
                        "start": "bound" if not init or retried else "nearest", "retried_from_bound": retried}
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
    elif keep:
        result["design"] = design
    return result


def prepare_point(problem, objective_name: str) -> None:
    """Generate the sweep's NLP in this worker while the anchor is solved in another (no result)."""
    prepare(problem, {OBJECTIVES[objective_name].override: math.inf})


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


def _executor(workers: int, scheduler: str | None):
    """(executor or None for in-process, points at once, closer)."""
    if scheduler:
        try:
            from dask.distributed import Client  # lazy: dask is an optional heavy dependency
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
    pool = cf.ProcessPoolExecutor(max_workers=k, mp_context=multiprocessing.get_context("spawn"),
                                  initializer=worker_init)  # SIGINT: the parent stops the workers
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
    obj = _sweep_inputs(problem, objective, start, points, workers, designs, html)
    files, keep = designs == "all", designs == "knee"
    floor = objective_floor(problem, obj)
    progress = Progress(points, f"pareto {problem.name}", stream=stream)
    t0 = time.perf_counter()
    executor, k, close = _executor(workers, scheduler)
    want_html = html == "all"
    sent = problem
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
            _run_chains(executor, k, pending, task, finish, start, progress)
    finally:
        close()
    wall = time.perf_counter() - t0
    pts = [results[float(e)] for e in levels] + [anchor]
    knee = _mark_front(pts, obj.column, html)
    return ParetoResult(obj, pts, knee, floor, wall, k, start)


def _sweep_inputs(problem, objective: str, start: str, points: int, workers, designs: str, html: str):
    """:func:`sweep`'s objective (:func:`get_objective`), after refusing what it cannot sweep.

    Raises
    ------
    UserError
        A problem without ``[mechanism]`` or ``[design]``, or an option out of its allowed values.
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
    return obj


def _run_chains(executor, k: int, pending: list, task, finish, start: str, progress) -> None:
    """Solve the ε levels ``pending`` on ``executor``'s ``k`` workers in chains (see the comment).

    ``task(eps)`` gives a level's :func:`solve_point` arguments, ``finish(eps, result)`` records it; the
    levels are taken off ``pending`` as they are sent.
    """
    # chains of neighbouring levels, one per worker, each point started from the previous
    # point of its chain (a warm start is only as good as its neighbour is near). The top
    # chain starts below the anchor, the second at the smallest budget from the convex
    # bound's start (as solve's; measured on gx120_optimal: 53 IPOPT iterations there,
    # against 128 from a flat lift),
    # any further ones spread between; a chain that finishes takes the pending level
    # nearest its last, so the chains walk towards each other and meet where the work
    # balances. With --start bound every point starts from the convex bound instead.
    asc = sorted(pending)
    n = min(k, len(asc))
    firsts = [asc[-1]] + [asc[round((i - 1) * len(asc) / (n - 1))] for i in range(1, n)]
    from_bound = {}   # an empty start: solve_problem's convex-bound start, not the nearest point
    running = {}

    def submit(c, eps, init):
        pending.remove(eps)
        t = task(eps)
        init = init if start == "nearest" else None
        running[executor.submit(solve_point, *t[:3], init if init is not None else t[3], *t[4:])] = (c, eps)
        progress.update(started=1)

    for c, eps in enumerate(firsts):
        submit(c, eps, from_bound if c else None)
    while running:
        done = next(cf.as_completed(running))
        c, last = running.pop(done)
        r = done.result()
        finish(last, r)
        if pending:
            submit(c, min(pending, key=lambda e: abs(e - last)), r["init"] if r["status"] == "optimal" else None)


def _mark_front(pts: list, column: str, html: str):
    """Index, dominance, front membership and knee of each swept point (in place), and the knee's design
    folder (the knee, or the smoothest feasible point of a front too short to have one); returns the knee."""
    for i, p in enumerate(pts):
        p["index"] = i
    feas = np.array([p["feasible"] for p in pts])
    x = np.array([p["values"].get(column, np.nan) for p in pts])
    y = np.array([p["values"].get("residual_velocity_std_rad_s", np.nan) for p in pts])
    dom = dominated_mask(np.nan_to_num(x), np.nan_to_num(y), feas)
    front_idx = [i for i in range(len(pts)) if feas[i] and not dom[i]]
    front_idx.sort(key=lambda i: x[i])
    kf = knee_index(x[front_idx], y[front_idx]) if front_idx else None
    knee = front_idx[kf] if kf is not None else None
    shown = knee if knee is not None else min(front_idx, key=lambda i: y[i], default=None)
    for i, p in enumerate(pts):
        p["dominated"] = bool(dom[i])
        p["on_front"] = i in front_idx
        p["knee"] = i == knee
        kept = p.pop("design", None)
        if i == shown and kept is not None:
            p["files"] = design_files(kept, html != "none")
    return knee


# ---------------------------------------------------------------------------
# family fronts: flywheel only, mechanism only, both, against the residual
# ---------------------------------------------------------------------------


def family_problem(problem, family: str, objective: str | None, epsilon: float | None):
    """The problem of one family point.

    ``mechanism``: the flywheel change held at 0; ``both``: free within its
    ``[flywheel]`` bounds; each minimising ``objective`` (``design.targets``)
    with the residual speed std held to ``epsilon`` [rad/s]. ``epsilon=None``
    is the speed design (the smoothest mechanism: the anchor).
    """
    d = problem.design
    v = d.variables
    fly = dataclasses.replace(v.flywheel_inertia_kg_m2, fixed=family != "both", value=0.0)
    if epsilon is None:
        targets = dataclasses.replace(d.targets, objective="speed", max_velocity_std_rad_s=math.inf,
                                      max_speed_fluctuation=math.inf, speed_fluctuation_class="")
    else:
        targets = dataclasses.replace(d.targets, objective=objective, max_velocity_std_rad_s=float(epsilon),
                                      max_speed_fluctuation=math.inf, speed_fluctuation_class="")
    return problem.replace(design=dataclasses.replace(d, variables=dataclasses.replace(v, flywheel_inertia_kg_m2=fly),
                                                      targets=targets))


def _family_values(record: dict) -> dict:
    fly = record["flywheel"]
    return {"residual_velocity_std_rad_s": record["metrics"]["residual_velocity_std_rad_s"],
            "total_added_mass_kg": fly["total_added_mass_kg"], "total_added_inertia_kg_m2": fly["total_added_inertia_kg_m2"],
            "flywheel_inertia_kg_m2": fly["design_flywheel"]["added_inertia_kg_m2"],
            "flywheel_mass_kg": fly["design_flywheel"]["mass_kg"], "mechanism_mass_kg": fly["mechanism"]["mass_kg"],
            "mechanism_inertia_kg_m2": fly["mechanism"]["added_inertia_kg_m2"],
            "friction_power_W": fly["mechanism"]["friction_power_W"],
            "spring_mass_kg": fly["mechanism"]["parts_kg"]["spring_kg"]}


def solve_family_point(problem, family: str, objective_name: str, epsilon: float | None, init: dict | None = None,
                       keep: bool = False) -> dict:
    """One point of a family front (runs in a worker: picklable in and out).

    Returns
    -------
    dict
        ``family``, ``epsilon``, ``status``, ``feasible`` (optimal, every
        constraint met and the residual at most ε at the verification step),
        ``values`` (cost columns, residual, flywheel change, mechanism mass …),
        ``seconds``, ``iterations``, ``init`` (start values for the next level)
        and, with ``keep``, ``design`` (for the knee's folder).
    """
    p = family_problem(problem, family, objective_name, epsilon)
    t0 = time.perf_counter()
    outcome, record = solve_and_record(p, progress=False, init=init)
    retried = False
    if outcome.status != "optimal" and init:
        outcome, record = solve_and_record(p, progress=False, init=None)
        retried = True
    ok = outcome.status == "optimal"
    values = _family_values(record) if ok else {}
    met = ok and (epsilon is None or values["residual_velocity_std_rad_s"] <= epsilon * (1 + 1e-9))
    record["pareto"] = {"objective": objective_name, "family": family, "epsilon": epsilon,
                        "override": "design.targets.max_velocity_std_rad_s", "retried_from_bound": retried}
    return {"family": family, "epsilon": epsilon, "status": outcome.status, "solver_status": outcome.nlp.solver_status,
            "feasible": bool(met and record.get("all_constraints_satisfied")), "values": values,
            "seconds": time.perf_counter() - t0, "iterations": outcome.nlp.iterations, "retried": retried,
            "init": neighbour_start(outcome) if ok else None,
            "design": (p, outcome.mechanism, outcome.evaluation, record) if keep and ok else None}


def family_chain(problem, family: str, objective_name: str, levels, init: dict | None, keep: bool) -> list[dict]:
    """The levels of one family in ascending order, each started from the previous solution."""
    out = []
    for eps in sorted(levels):
        r = solve_family_point(problem, family, objective_name, float(eps), init, keep)
        init = r["init"] or init
        out.append(r)
    return out


@dataclasses.dataclass
class FamilyResult:
    """A three-family front (:func:`family_sweep`).

    Attributes
    ----------
    objective : FamilyObjective
    levels : ndarray
        Residual-std targets [rad/s], ascending.
    points : list of dict
        The NLP points of the ``mechanism`` and ``both`` families
        (:func:`solve_family_point`), with ``index``, ``on_front``, ``knee``.
    flywheel : dict
        The flywheel-only family: at each level ``added_inertia_kg_m2`` and
        ``cost`` (NaN beyond the flywheel's bounds), and a dense ``curve``.
    anchor : dict
        The smoothest mechanism (the speed design): its point.
    winners, ranges : list of dict
        :func:`~balancecam.optimize.front.family_winners` and
        :func:`~balancecam.optimize.front.winning_ranges`.
    knee : int or None
        Index into ``points`` of the knee of the ``both`` front.
    stock_velocity_std_rad_s : float
        The engine alone [rad/s].
    wall_seconds : float
    workers : int
    """

    objective: object
    levels: np.ndarray
    points: list
    flywheel: dict
    anchor: dict
    winners: list
    ranges: list
    knee: int | None
    stock_velocity_std_rad_s: float
    wall_seconds: float
    workers: int

    def family(self, name: str) -> list[dict]:
        """The feasible points of one NLP family, ascending level."""
        return sorted((p for p in self.points if p["family"] == name and p["feasible"]), key=lambda p: p["epsilon"])


def _flywheel_family(problem, cycle, levels, column) -> dict:
    """The flywheel alone at each level and along its bounds (no NLP: :func:`balancecam.flywheel.equivalent_inertia`)."""
    th, wbar, I0 = cycle.theta_rad, cycle.omega_nominal_rad_s, cycle.inertia_kg_m2
    engine = lambda t, w: cycle.torque(w)  # noqa: E731
    lo, hi = flywheel_bounds(problem)
    per_kg = flywheel_mass_factor(problem)
    cost = (lambda dI: per_kg * dI) if column == "total_added_mass_kg" else (lambda dI: dI)  # noqa: E731
    dI = np.array([fw.equivalent_inertia(th, engine, I0, wbar, float(lev)) for lev in levels])
    feasible = (dI >= lo - 1e-12) & (dI <= hi + 1e-12)
    grid = np.linspace(max(lo, 0.0), hi, 41)
    return {"added_inertia_kg_m2": dI, "cost": np.where(feasible, cost(dI), np.nan), "feasible": feasible,
            "bounds_kg_m2": (lo, hi), "mass_per_inertia_kg_per_kg_m2": per_kg,
            "curve": {"added_inertia_kg_m2": grid, "cost": cost(grid),
                      "residual_velocity_std_rad_s": np.array([fw.speed_std(th, engine, I0 + g, wbar) for g in grid])}}


def _family_inputs(problem, objective: str, designs: str, workers):
    """:func:`family_sweep`'s objective (of :data:`~balancecam.optimize.front.FAMILY_OBJECTIVES`), after
    refusing a problem without ``[mechanism]`` or ``[design]`` and options out of their values (UserError)."""
    if problem.mechanism is None or problem.design is None:
        raise UserError("pareto needs [mechanism] and [design] sections in the problem file")
    obj = FAMILY_OBJECTIVES.get(objective)
    if obj is None:
        raise UserError(f"--objective: {objective!r} is not one of {', '.join(FAMILY_OBJECTIVES)}")
    if designs not in ("knee", "none"):
        raise UserError(f"--designs: a family front writes the knee's folder or none, got {designs!r}")
    if workers is not None and workers < 1:
        raise UserError(f"--workers: must be ≥ 1, got {workers}")
    return obj


def _run_families(problem, objective: str, tasks: list, init, keep: bool, k: int, progress) -> dict:
    """Family → its chain's points (:func:`family_chain`) for each ``(family, levels)`` of ``tasks``, from the
    speed design's start ``init``: in this process when ``k`` is 1, else one process per family."""
    results = {}
    if k == 1:
        for fam, levs in tasks:
            progress.update(started=len(levs))
            results[fam] = family_chain(problem, fam, objective, levs, init, keep)
            progress.update(finished=len(levs), failed=sum(not r["feasible"] for r in results[fam]))
    else:
        with cf.ProcessPoolExecutor(max_workers=min(k, 2), mp_context=multiprocessing.get_context("spawn"),
                                    initializer=worker_init) as pool:  # SIGINT: the parent stops them
            futures = {pool.submit(family_chain, problem, fam, objective, levs, init, keep): fam
                       for fam, levs in tasks}
            progress.update(started=sum(len(levs) for _, levs in tasks))
            for fut in cf.as_completed(futures):
                fam = futures[fut]
                results[fam] = fut.result()
                progress.update(finished=len(results[fam]), failed=sum(not r["feasible"] for r in results[fam]))
    return results


def _family_knee(pts: list, column: str, html: str):
    """Index each point, mark the "both" front's feasible non-dominated points and its knee (in place), and
    move the kept design into files for the point whose folder ``--designs knee`` writes: the knee, or the
    smoothest feasible point of a front without one. Returns that point (None without a feasible point)."""
    # the knee of the "both" front: its feasible, non-dominated points
    for i, p in enumerate(pts):
        p["index"] = i
        p["on_front"] = p["knee"] = False
    both = [p for p in pts if p["family"] == "both" and p["feasible"]]
    if both:
        x = np.array([p["values"][column] for p in both])
        y = np.array([p["values"]["residual_velocity_std_rad_s"] for p in both])
        dom = dominated_mask(x, y, np.ones(x.size, bool))
        front = sorted((i for i in range(x.size) if not dom[i]), key=lambda i: x[i])
        for i in front:
            both[i]["on_front"] = True
        kf = knee_index(x[front], y[front])
        shown = both[front[kf]] if kf is not None else min(both, key=lambda p: p["values"]["residual_velocity_std_rad_s"])
        shown["knee"] = kf is not None
    else:
        shown = None   # the folder --designs knee writes: the knee, or the smoothest point of a front without one
    for p in pts:
        kept = p.pop("design", None)
        p["files"] = design_files(kept, html != "none") if (p is shown and kept is not None) else {}
    return shown


def family_sweep(problem, *, objective: str = "added_mass", points: int = 9, workers: int | None = None,
                 designs: str = "knee", html: str = "all", stream=None) -> FamilyResult:
    """Fronts of added mass (or inertia) against residual speed std for three families.

    Parameters
    ----------
    problem : balancecam.problem.Problem
        Needs ``[mechanism]`` and ``[design]``; ``[flywheel]`` sizes the flywheel.
    objective : str
        ``added_mass`` or ``added_inertia`` (:data:`~balancecam.optimize.front.FAMILY_OBJECTIVES`).
    points : int
        Residual-std levels (:func:`~balancecam.optimize.front.family_levels`).
    workers : int, optional
        Processes: the two NLP families run as one chain each (default 2; 1 = in this process).
    designs, html : str
        ``knee`` (default) or ``none``: the knee's design folder (with report.html unless ``html`` is ``none``).
    stream : file, optional
        Progress output (default stderr).

    Returns
    -------
    FamilyResult

    Notes
    -----
    * **flywheel only**: the added crank inertia that brings the engine alone
      to each level in the periodic model, costed as ``[flywheel] shape`` at
      the flywheel radius; beyond the variable's bounds the level is out of reach.
    * **mechanism only**: the NLP with the flywheel change held at 0, the
      objective minimised subject to σ ≤ level; levels below the smoothest
      mechanism (the speed design, solved first) cannot be met and are not solved.
    * **both**: the same NLP with the flywheel change free.

    Each NLP family is one chain in ascending level, every point started from
    the previous one (one NLP per family: the level is a row bound only).
    """
    obj = _family_inputs(problem, objective, designs, workers)
    t0 = time.perf_counter()
    cycle = operating_points(problem, problem.design.solver.verify_step_deg)[0][2]
    progress = Progress(1 + 2 * points, f"pareto {problem.name} ({obj.name})", stream=stream)
    progress.update(started=1)
    anchor = solve_family_point(problem, "mechanism", obj.name, None)
    progress.update(finished=1, failed=int(anchor["status"] != "optimal"))
    if anchor["status"] != "optimal":
        raise UserError(f"{problem.name}: the speed design is {anchor['status']} ({anchor['solver_status']}); "
                        f"solve it first (balancecam solve)")
    best = anchor["values"]["residual_velocity_std_rad_s"]
    stock = fw.speed_std(cycle.theta_rad, lambda t, w: cycle.torque(w), cycle.inertia_kg_m2, cycle.omega_nominal_rad_s)
    levels = family_levels(best, stock, points)
    mech_levels = [lev for lev in levels if lev >= best]
    keep = designs == "knee"
    k = 2 if workers is None else workers
    tasks = [("mechanism", mech_levels), ("both", list(levels))]
    progress.total = 1 + len(mech_levels) + len(levels)
    results = _run_families(problem, obj.name, tasks, anchor["init"], keep, k, progress)
    pts = results["mechanism"] + results["both"]
    fly = _flywheel_family(problem, cycle, levels, obj.column)
    costs = {"flywheel": fly["cost"]}
    for fam in ("mechanism", "both"):
        by = {round(r["epsilon"], 12): r for r in results[fam] if r["feasible"]}
        costs[fam] = np.array([by[round(float(lev), 12)]["values"][obj.column] if round(float(lev), 12) in by
                               else np.nan for lev in levels])
    winners = family_winners(levels, costs)
    shown = _family_knee(pts, obj.column, html)
    anchor.pop("design", None)
    knee = shown["index"] if shown is not None and shown["knee"] else None
    return FamilyResult(obj, levels, pts, fly, anchor, winners, winning_ranges(winners), knee, stock,
                        time.perf_counter() - t0, k)
