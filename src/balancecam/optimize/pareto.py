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

from ..errors import UserError
from ..interrupt import worker_init
from ..pipeline import solve_and_record
from ..problem import problem_from_payload, problem_payload
from .front import (OBJECTIVES, Objective, dominated_mask, epsilon_levels, get_objective, knee_index,
                    objective_floor, point_values)
from .pareto_report import design_files
from .solve import neighbour_start, prepare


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
    if isinstance(problem, dict):
        problem = problem_from_payload(problem)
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
    elif keep:  # the problem as its payload: a worker's result is pickled
        result["design"] = (problem_payload(problem),) + design[1:]
    return result


def prepare_point(problem, objective_name: str) -> None:
    """Generate the sweep's NLP in this worker while the anchor is solved in another (no result)."""
    if isinstance(problem, dict):
        problem = problem_from_payload(problem)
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
