"""The Python entry point that does exactly what ``balancecam solve`` does.

>>> from balancecam.api import solve
>>> design = solve("problems/gx120_optimal.toml")        # doctest: +SKIP
>>> design                                                # doctest: +SKIP
Design('gx120_optimal', optimal, PASS: speed std 3.486 -> 1.011 rad/s (0.29 x stock), ...)
>>> design.write("results/gx120_optimal")                 # doctest: +SKIP

:func:`solve` runs the convex bound, the NLP, the re-simulation and (when the
problem enables it) the search for a buyable spring around the continuous
optimum; :class:`Design` holds the outcome and the ``design.json`` record and
writes the same folder as the command (``design.json``, cut files, the
workshop drawing, plots, ``report.html``) through the same output contract
(:mod:`balancecam.output`). :func:`balancecam.optimize.solve.solve_problem`
stays the lower-level call without the spring search.

References
----------
Cardoso, PhD thesis, Universidade da Beira Interior, 2026.
Cardoso et al., *Energies* 18(13) 3256, 2025.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import sys
import time
from pathlib import Path

import numpy as np

from .asbuilt import next_backoffs
from .constraints import REGISTRY
from .elements.tolerances import get_process
from .errors import ProblemError, UserError
from .config.design import BackoffConfig
from .optimize.nextsize import next_sizes
from .optimize.solve import neighbour_start
from .output import result_dir
from .pipeline import as_built_check, discrete_design, solve_and_record, write_discrete_csv
from .problem import load_problem
from .phasing import phase_record
from .record import velocity_table, write_design, write_record
from .report import design_verdict, write_report


@dataclasses.dataclass(repr=False)
class Design:
    """A solved design: the outcome, its ``design.json`` record and the spring search.

    Attributes
    ----------
    problem : balancecam.problem.Problem
        The problem solved (for a buyable spring, the problem with that spring fixed).
    outcome : balancecam.optimize.solve.SolveOutcome
        Bound, NLP, mechanism and checking simulation.
    record : dict
        The ``design.json`` content (SI units, keys with unit suffixes).
    search : balancecam.optimize.discrete.DiscreteSearch or None
        The buyable-spring candidates (``None`` when not searched).
    as_built_rows : list of dict or None
        The as-built draws (``as_built.csv``); their summary is ``record["as_built"]``.
    """

    problem: object
    outcome: object
    record: dict
    search: object = None
    as_built_rows: list | None = None

    @property
    def status(self) -> str:
        """``optimal``, ``infeasible`` or ``failed``."""
        return self.outcome.status

    @property
    def metrics(self) -> dict:
        """Speed and torque figures of the checking simulation (``design.json["metrics"]``)."""
        return self.record.get("metrics", {})

    @property
    def verdict(self) -> str:
        """PASS / PASS WITH WARNINGS / FAIL, as the report states it."""
        return design_verdict(self.record)[1]

    @property
    def velocity(self) -> dict:
        """Crank angle [deg], torques [N m] and stock/balanced speed [rad/s] over one cycle, as NumPy arrays."""
        if self.outcome.evaluation is None:
            return {}
        return {k: np.asarray(v) for k, v in velocity_table(self.outcome.evaluation).items()}

    def to_frame(self):
        """:attr:`velocity` as a pandas DataFrame (needs pandas, which balancecam does not require)."""
        try:
            import pandas as pd  # lazy: optional, not a dependency
        except ImportError:
            raise ImportError("Design.to_frame needs pandas (pip install pandas); Design.velocity gives the "
                              "same columns as NumPy arrays") from None
        return pd.DataFrame(self.velocity)

    def __repr__(self) -> str:
        name = self.record.get("problem", "?")
        if self.status != "optimal":
            return f"Design({name!r}, {self.status})"
        m, sp = self.metrics, self.record.get("spring", {})
        cam = self.record.get("cam", {})
        return (f"Design({name!r}, {self.status}, {self.verdict}: speed std {m['stock_velocity_std_rad_s']:.3f} -> "
                f"{m['residual_velocity_std_rad_s']:.3f} rad/s ({m['residual_to_stock_ratio']:.2f} x stock), "
                f"spring {sp.get('material', '?')} d {1e3 * sp.get('wire_diameter_m', float('nan')):.2f} mm x "
                f"{sp.get('active_coils', float('nan')):g} coils, cam R0 {1e3 * cam.get('base_radius_m', float('nan')):.1f}"
                f" mm)")

    def write(self, folder, *, force: bool | None = None, slim: bool = False) -> Path:
        """Write the design folder ``balancecam solve`` writes (atomically, see :mod:`balancecam.output`).

        Parameters
        ----------
        folder : str or pathlib.Path
            New, empty, or a balancecam result folder (``force=True`` replaces
            any other folder).
        force : bool, optional
            Replace a folder that is not a balancecam result (default: the
            command's ``--force``, False from Python).

        Returns
        -------
        pathlib.Path
            The folder written.
        """
        out = Path(folder)
        with result_dir(out, force=force) as tmp:
            if self.status == "optimal":
                write_design(tmp, self.problem, self.outcome.mechanism, self.outcome.evaluation, self.record,
                             plots=not slim, cut_files=not slim,
                             as_built_rows=None if slim else self.as_built_rows)
            else:
                write_record(tmp, self.record)
            if self.search is not None:
                write_discrete_csv(tmp / "discrete.csv", self.search.candidates)
            write_report(tmp, html=not slim)
        return out


def solve(problem, *, discrete: bool | None = None, progress: bool = False, workers: int = 1,
          as_built: int | None = None, next_size: bool = False) -> Design:
    """Solve a problem exactly as ``balancecam solve`` does.

    Parameters
    ----------
    problem : str, pathlib.Path or balancecam.problem.Problem
        A problem file or a loaded problem.
    discrete : bool, optional
        Search buyable springs around the continuous optimum (default: the
        problem's ``[design.discrete] enabled``; ``False`` is ``solve --continuous``).
    progress : bool
        Print solver and search progress to stderr.
    workers : int
        Processes for the spring search (1: in this process, reusing the continuous solve's NLP; see
        :func:`balancecam.optimize.discrete.discrete_search`).
    as_built : int, optional
        As-built draws checked after the design (default: the problem's ``design.tolerances.draws``; 0 = none;
        ``solve --as-built N``). They run on 2 processes (:func:`balancecam.pipeline.as_built_check`).
    next_size : bool
        When the design sits on a catalogue's limit, solve once more with the next size up and record what
        it gives (:func:`next_size_study`, ``design.json["next_size"]``). ``balancecam solve`` does
        (``--no-next-size`` skips it); off here, where sweeps and studies call :func:`solve` many times.

    Returns
    -------
    Design
    """
    if isinstance(problem, (str, Path)):
        problem = load_problem(problem)
    t0 = time.perf_counter()
    if problem.design.discrete.rollers:
        design = _choose_roller(problem, discrete, progress, workers, as_built)
    else:
        design = _solve_with_process(problem, discrete, progress, workers, as_built)
    if next_size and design.status == "optimal":
        rows = next_size_study(design, progress=progress)
        if rows:
            design.record["next_size"] = rows
            design.record.setdefault("phase_seconds", {})["next_size"] = sum(r.get("seconds", 0.0) for r in rows)
    design.record["wall_seconds"] = time.perf_counter() - t0
    return design


def next_size_study(design: Design, *, progress: bool = False) -> list[dict]:
    """What the next catalogue size would give a design that sits on a catalogue's limit.

    For every variable at its upper bound with a catalogue (the plate on its thickest stock size, the wire
    on its largest allowed size; :func:`balancecam.optimize.nextsize.next_sizes`), the design's own problem
    (its buyable spring and reliability back-offs kept) is solved once more, warm-started from the design,
    with that limit moved to the next size up and nothing else changed. The widened problem is a
    relaxation of the design's, so its optimum can only be as smooth or smoother.

    Parameters
    ----------
    design : Design
        An optimal design.
    progress : bool
        One line per re-solve on stderr.

    Returns
    -------
    list of dict
        ``design.json["next_size"]``: per variable ``variable``, ``key``, ``from_m``, ``to_m`` (None: no next
        size, ``reason`` says why), ``catalogue``, and after the re-solve ``status``, ``iterations``,
        ``seconds``, ``residual_velocity_std_rad_s``, ``residual_to_stock_ratio``,
        ``all_constraints_satisfied`` (nominal, as drawn) and ``still_at_bound``. Empty when no
        catalogue's limit caps the design.
    """
    rows = []
    for ns in next_sizes(design.problem, design.record.get("variables_at_bounds") or {}):
        row = ns.as_record()
        if ns.next_m is not None:
            if progress:
                print(f"[{design.problem.name}] next size: {ns.variable} {1e3 * ns.current_m:g} -> "
                      f"{1e3 * ns.next_m:g} mm ({ns.key}), one re-solve ...", file=sys.stderr, flush=True)
            t0 = time.perf_counter()
            out, rec = solve_and_record(ns.apply(design.problem), progress=False, init=neighbour_start(design.outcome))
            row.update({"status": out.status, "iterations": rec["solver"]["iterations"],
                        "seconds": time.perf_counter() - t0})
            if out.status == "optimal":
                m = rec["metrics"]
                row.update({"objective": rec["solver"]["objective"],
                            "base_objective": design.record["solver"]["objective"],
                            "residual_velocity_std_rad_s": m["residual_velocity_std_rad_s"],
                            "residual_to_stock_ratio": m["residual_to_stock_ratio"],
                            "all_constraints_satisfied": bool(rec["all_constraints_satisfied"]),
                            "still_at_bound": ns.variable in (rec.get("variables_at_bounds") or {}),
                            "value_m": float(rec["variables"][ns.variable])})
            if progress:
                print(f"[{design.problem.name}] next size: {out.status}"
                      + (f", {design.metrics['residual_velocity_std_rad_s']:.4f} -> "
                         f"{row['residual_velocity_std_rad_s']:.4f} rad/s" if out.status == "optimal" else "")
                      + f" ({row['seconds']:.1f} s)", file=sys.stderr, flush=True)
        rows.append(row)
    return rows


def _solve_with_process(problem, discrete, progress, workers, as_built) -> Design:
    """One roller's design: its process chosen among ``design.tolerances.process_options``, or its one process."""
    if problem.design.tolerances.process_options:
        return _choose_process(problem, discrete, progress, workers, as_built)
    return _solve_for_process(problem, discrete, progress, workers, as_built)


def _solve_for_process(problem, discrete, progress, workers, as_built, nominal: Design | None = None) -> Design:
    """:func:`solve` for the one process of ``problem``: the design (``nominal`` when given: the process does
    not change a nominal design), the reliability loop and the as-built check."""
    t0 = time.perf_counter()
    design = nominal if nominal is not None else _solve_once(problem, discrete, progress, workers)
    phases = {"design": time.perf_counter() - t0}
    lim = problem.design.constraints
    draws = problem.design.tolerances.draws if as_built is None else int(as_built)
    reliability = None
    if design.status == "optimal" and lim.reliability > 0:
        design, reliability = _reliability_loop(problem, design, discrete, progress, workers)
        phases["reliability"] = reliability["seconds"]
        draws = draws or lim.reliability_draws
    if design.status == "optimal" and draws > 0:
        t1 = time.perf_counter()
        ab = _as_built(design, draws, progress=progress)
        design.record["as_built"], design.as_built_rows = ab.record, ab.rows
        phases["as_built"] = time.perf_counter() - t1
    design.record["phase_seconds"] = phases
    if reliability is not None:
        reliability["achieved_on_fresh_draws"] = bool(
            design.record.get("as_built", {}).get("all_checks_pass_probability", 0.0) >= lim.reliability)
        design.record["reliability"] = reliability
    return design


def with_processes(problem, processes):
    """``problem`` cut by ``processes`` (``solve --process``): one sets ``design.tolerances.process`` (and
    clears ``process_options``), several become the ``process_options`` chosen among; none leaves it as it is.

    Raises
    ------
    UserError
        A process listed twice.
    """
    if not processes:
        return problem
    if len(set(processes)) != len(processes):
        raise UserError(f"--process: {' '.join(processes)} lists a process twice")
    tol = problem.design.tolerances
    tol = (dataclasses.replace(tol, process=processes[0], process_options=()) if len(processes) == 1
           else dataclasses.replace(tol, process_options=tuple(processes)))
    return problem.replace(design=dataclasses.replace(problem.design, tolerances=tol))


def _option_row(label: str, option: str, design: Design, seconds: float, relative_cost: float) -> dict:
    """One row of a discrete choice (:data:`balancecam.record.PROCESS_COLUMNS` with ``label`` for "process"):
    the option's design, its as-built pass share (fresh draws, or the reliability loop's last draws when no
    fresh ones were checked), whether it passes every check as drawn, and its cost."""
    r = design.record
    ab, rel, m = r.get("as_built") or {}, r.get("reliability") or {}, r.get("metrics") or {}
    share, lo, hi, on = ab.get("all_checks_pass_probability"), *(ab.get("all_checks_ci95") or (None, None)), ""
    if share is not None:
        on = f"{ab['draws']} fresh draws"
    elif rel.get("iterations"):
        last = [h for h in rel["iterations"] if "all_checks_pass_probability" in h][-1]
        share, on = last["all_checks_pass_probability"], f"{rel['draws_per_iteration']} reliability-loop draws"
    spring = r.get("spring") or {}
    return {label: option, "relative_cost": relative_cost, "status": design.status,
            "feasible": bool(r.get("all_constraints_satisfied", design.status == "optimal")),
            "residual_velocity_std_rad_s": m.get("residual_velocity_std_rad_s"),
            "residual_to_stock_ratio": m.get("residual_to_stock_ratio"), "all_checks_pass_probability": share,
            "ci95_low": lo, "ci95_high": hi, "pass_measured_on": on,
            "least_passed": " ".join((ab.get("least_passed") or [])[:3]), "reliability_stopped": rel.get("stopped", ""),
            "backoff": " ".join(f"{k}={v:.4g}" for k, v in sorted((rel.get("backoff") or {}).items())),
            "wire_diameter_m": spring.get("wire_diameter_m"), "active_coils": spring.get("active_coils"),
            "chosen": False, "seconds": seconds}


def choose_option(rows: list, rule: str = "smoothest", within: float = 0.05, reliability: float = 0.0,
                  label: str = "process"):
    """Which option of a discrete choice's rows (:func:`_option_row`) ``rule`` picks: the cutting process
    (``design.tolerances.process_choice``) or the roller (``design.discrete.rollers``, by ``label = "roller"``).

    Eligible are the options with a design that passes every check as drawn and whose as-built pass share
    reaches ``reliability`` (all such when it is 0). ``"smoothest"`` takes the lowest residual speed std, the cheaper of equal ones;
    ``"cheapest"`` the cheapest whose residual is at most ``(1 + within)`` times the smoothest eligible one's.
    When no process reaches ``reliability``, the one that passes most is taken, and the reason says so.

    Returns
    -------
    (int or None, str)
        The row chosen (None when no process has a design) and why, in one sentence.
    """
    ok = [i for i, r in enumerate(rows) if r["status"] == "optimal" and r.get("feasible", True)]
    if not ok:
        return None, f"no {label} gives a design that passes every check"
    share = {i: rows[i]["all_checks_pass_probability"] for i in ok}
    elig = [i for i in ok if reliability <= 0 or (share[i] is not None and share[i] >= reliability)]
    if not elig:
        best = max(ok, key=lambda i: (share[i] or 0.0, -rows[i]["relative_cost"]))
        return best, (f"no {label} reaches {100 * reliability:g} % as built; {rows[best][label]} passes the most "
                      f"({100 * (share[best] or 0.0):.2f} %)")
    res = {i: rows[i]["residual_velocity_std_rad_s"] for i in elig}
    smooth = min(res.values())
    slack = 1e-9 if rule == "smoothest" else float(within)
    near = [i for i in elig if res[i] <= smooth * (1.0 + slack)]
    k = min(near, key=lambda i: (rows[i]["relative_cost"], res[i]))
    held = f" of those that pass {100 * reliability:g} % as built" if reliability > 0 else ""
    if rule == "smoothest":
        tied = (f", the cheapest of {len(near)} equally smooth ({', '.join(rows[i][label] for i in near)})"
                if len(near) > 1 else "")
        cost = f", relative cost {rows[k]['relative_cost']:g}" if label == "process" else ""
        return k, f"{rows[k][label]}: the smoothest{held} ({res[k]:.4g} rad/s{cost}{tied})"
    return k, (f"{rows[k][label]}: the cheapest{held} within {100 * within:g} % of the smoothest "
               f"({res[k]:.4g} against {smooth:.4g} rad/s, relative cost {rows[k]['relative_cost']:g})")


def _choose_process(problem, discrete, progress, workers, as_built) -> Design:
    """Solve ``problem`` for each process of ``design.tolerances.process_options`` and return the one
    :func:`choose_option` picks, its record holding every process's row (``design.json["process_choice"]``).

    A nominal design (reliability 0) does not depend on the process: it is solved once, and each process only
    checks it as built. With a reliability, each process has its own loop and design.
    """
    tol, lim = problem.design.tolerances, problem.design.constraints
    designs, rows, nominal = [], [], None
    for n, process in enumerate(tol.process_options):
        if progress:
            print(f"[{problem.name}] process {process} ({n + 1}/{len(tol.process_options)})", file=sys.stderr,
                  flush=True)
        t0 = time.perf_counter()
        reuse = None
        if lim.reliability <= 0 and nominal is not None:
            reuse = Design(with_processes(nominal.problem, (process,)), nominal.outcome, copy.deepcopy(nominal.record),
                           nominal.search)
            reuse.record.pop("as_built", None)
        d = _solve_for_process(with_processes(problem, (process,)), discrete, progress, workers, as_built, nominal=reuse)
        if lim.reliability <= 0 and nominal is None and d.status == "optimal":
            nominal = d
        designs.append(d)
        rows.append(_option_row("process", process, d, time.perf_counter() - t0, get_process(process).relative_cost))
    k, why = choose_option(rows, tol.process_choice, tol.process_within, lim.reliability)
    chosen = designs[0 if k is None else k]
    for i, r in enumerate(rows):
        r["chosen"] = i == k
    chosen.record["process_choice"] = {"options": list(tol.process_options), "rule": tol.process_choice,
                                       "within": tol.process_within, "reliability": lim.reliability,
                                       "chosen": None if k is None else rows[k]["process"], "reason": why,
                                       "rows": rows}
    if progress:
        print(f"[{problem.name}] process: {why}", file=sys.stderr, flush=True)
    return chosen


def with_roller(problem, bearing: str):
    """``problem`` with ``[mechanism.roller] bearing`` set to ``bearing`` and the cam's roller radius following it.

    Raises
    ------
    balancecam.errors.ProblemError
        The roller does not fit the cam (its radius reaches the prime circle).
    """
    m = problem.mechanism
    mech = dataclasses.replace(m, roller=dataclasses.replace(m.roller, bearing=bearing),
                               cam=dataclasses.replace(m.cam, roller_radius_m=0.0))
    mech.check("mechanism")  # resolves the roller radius from the bearing, refuses one that does not fit
    return problem.replace(mechanism=mech)


def _choose_roller(problem, discrete, progress, workers, as_built) -> Design:
    """Design ``problem`` with each roller of ``design.discrete.rollers`` and return the one :func:`choose_option`
    picks (the smoothest that passes every check and the reliability), its record holding every roller's row
    (``design.json["roller_choice"]``).

    Each roller is a full design (spring search, reliability loop, process choice): the roller changes the
    cam's pitch curve, the contact and the roller's life and load, so nothing of one carries to the next.
    """
    rollers, lim = problem.design.discrete.rollers, problem.design.constraints
    designs, rows = [], []
    for n, bearing in enumerate(rollers):
        if progress:
            print(f"[{problem.name}] roller {bearing} ({n + 1}/{len(rollers)})", file=sys.stderr, flush=True)
        t0 = time.perf_counter()
        try:
            p = with_roller(problem, bearing)
        except ProblemError as exc:
            designs.append(None)
            rows.append({"roller": bearing, "relative_cost": 1.0, "status": f"refused: {exc}", "feasible": False,
                         "residual_velocity_std_rad_s": None, "all_checks_pass_probability": None, "chosen": False,
                         "seconds": time.perf_counter() - t0})
            continue
        d = _solve_with_process(p, discrete, progress, workers, as_built)
        designs.append(d)
        rows.append(_option_row("roller", bearing, d, time.perf_counter() - t0, 1.0))
    k, why = choose_option(rows, "smoothest", reliability=lim.reliability, label="roller")
    present = [d for d in designs if d is not None]
    if not present:
        raise ProblemError("design.discrete.rollers", "no listed roller fits the cam: " + "; ".join(
            f"{r['roller']}: {r['status']}" for r in rows))
    chosen = designs[k] if k is not None else present[0]
    for i, r in enumerate(rows):
        r["chosen"] = i == k
    chosen.record["roller_choice"] = {"options": list(rollers), "reliability": lim.reliability,
                                      "chosen": None if k is None else rows[k]["roller"], "reason": why,
                                      "rows": rows}
    if progress:
        print(f"[{problem.name}] roller: {why}", file=sys.stderr, flush=True)
    return chosen


def _solve_once(problem, discrete, progress, workers, init=None) -> Design:
    """The continuous solve (from ``init``, :func:`balancecam.optimize.solve.neighbour_start`, when given), the
    buyable-spring search and the phase record: one design of ``problem``."""
    outcome, record = solve_and_record(problem, progress=progress, init=init)
    search = None
    use = problem.design.discrete.enabled if discrete is None else bool(discrete)
    if outcome.status == "optimal" and use:
        outcome, record, search = discrete_design(problem, outcome, record, progress=progress, workers=workers)
    if outcome.status == "optimal":
        record["phase_sensitivity"] = phase_record(outcome.cycle, outcome.mechanism)
    solved = search.problem if search is not None and search.best is not None and search.problem else problem
    return Design(solved, outcome, record, search)


def _as_built(design: Design, draws: int, *, seed=None, progress=True):
    return as_built_check(design.problem, design.outcome.mechanism, draws, seed=seed, progress=progress,
                          flywheel_kg_m2=float(design.record["variables"]["flywheel_inertia_kg_m2"]))


def _reliability_loop(problem, design: Design, discrete, progress, workers):
    """Back the failing checks' limits off until ``design.constraints.reliability`` of the draws pass every check.

    Each iteration checks ``reliability_draws`` as-built mechanisms (seed ``design.tolerances.seed + 1``, so
    the final check's draws are fresh), backs off each failing check the NLP holds by its shortfall
    (:func:`balancecam.asbuilt.next_backoffs`) and solves again. It stops when its draws fail at most half
    of what R allows, 1 − (1 − R)/2, when
    no check the NLP holds is short (the rest are check-only rows), when a re-solve finds no design, when
    the last re-solve and the last two together each raised the pass share by less than its binomial
    standard error √(p(1 − p)/n) (stalled: the failing draws sit in a tail the back-offs do not reach), or
    after ``reliability_iterations``. Short of the target it returns, of the designs that pass every check
    as drawn, the one whose draws passed most, not the last, most backed-off one; of equal shares the later,
    more backed-off design, whose margins fresh draws are likelier to keep (generator_196cc's laser loop:
    98.8 % of its draws at iterations 3 and 4, 98.9 % and 99.2 % of 2000 fresh ones).

    Returns
    -------
    (Design, dict)
        The design kept and ``design.json["reliability"]``: the target, each iteration's back-offs,
        pass share and residual, and why it stopped.
    """
    lim = problem.design.constraints
    movable = {c.name for c in REGISTRY if c.in_nlp}
    backoffs = {b.constraint: b.fraction for b in lim.backoff}
    seed = problem.design.tolerances.seed + 1
    t0 = time.perf_counter()
    history, stop = [], "iterations exhausted"
    best = None   # (share, design, backoffs, iteration) of the design passing as drawn whose draws passed most
    for it in range(lim.reliability_iterations + 1):
        ab = _as_built(design, lim.reliability_draws, seed=seed, progress=progress)
        share = ab.record["all_checks_pass_probability"]
        history.append({"iteration": it, "backoff": dict(backoffs), "all_checks_pass_probability": share,
                        "least_passed": ab.record["least_passed"],
                        "residual_velocity_std_rad_s": design.metrics["residual_velocity_std_rad_s"]})
        if design.record.get("all_constraints_satisfied", True) and (best is None or share >= best[0]):
            best = (share, design, dict(backoffs), it)
        if progress:
            print(f"[{problem.name}] reliability {it}: {100 * share:.1f} % of {lim.reliability_draws} draws pass "
                  f"every check (target {100 * lim.reliability:g} %), residual "
                  f"{design.metrics['residual_velocity_std_rad_s']:.4f} rad/s", file=sys.stderr, flush=True)
        if share >= 1.0 - 0.5 * (1.0 - lim.reliability):
            stop = "reached"
            break
        if it == lim.reliability_iterations:
            break
        se = _binomial_se(share, lim.reliability_draws)
        if (it >= 2 and share - history[-3]["all_checks_pass_probability"] < se
                and share - history[-2]["all_checks_pass_probability"] < se):
            # neither the last re-solve nor the last two raised the share by its own sampling error: the
            # failing draws sit in a tail the back-offs do not reach (more iterations only cost smoothing)
            kept = (f"kept iteration {best[3]}, whose draws passed most ({100 * best[0]:.1f} %)" if best is not None
                    else "no iteration passes every check as drawn")
            stop = (f"stalled: the last two re-solves moved the pass share {100 * history[-3]['all_checks_pass_probability']:.1f}"
                    f" -> {100 * history[-2]['all_checks_pass_probability']:.1f} -> {100 * share:.1f} %, within its "
                    f"sampling error; {kept}")
            break
        new = next_backoffs(backoffs, ab.margins, lim.reliability, movable)
        if new == backoffs:
            fixed = [n for n in ab.record["least_passed"] if n not in movable]
            stop = (f"every failing check the NLP holds passes its share 1 - (1 - R)/2K; {100 * share:.1f} % pass "
                    f"every check" + (f" (check-only rows short: {', '.join(fixed)})" if fixed else ""))
            break
        # from the last design's named values, not its primal-dual point: the back-offs are parameters of
        # one NLP (nlp.backoff_parameters), so the point would now fit, but the designs were found from
        # the named start, and a warm start moves them by IPOPT's tolerance
        trial = _solve_once(_with_backoffs(problem, new), discrete, progress, workers,
                            init=neighbour_start(design.outcome, primal_dual=False))
        if trial.status != "optimal":
            stop = (f"no design holds the back-offs {', '.join(f'{k} {v:.3g}' for k, v in new.items())}: "
                    f"{trial.status} ({', '.join((trial.record.get('conflicts') or {}).keys()) or 'see conflicts'})")
            history.append({"iteration": it + 1, "backoff": dict(new), "status": trial.status,
                            "conflicts": trial.record.get("conflicts")})
            break
        design, backoffs = trial, new
    if stop != "reached" and best is not None and best[1] is not design:
        # short of the target: the design whose draws passed most, not the last and most backed-off one
        _, design, backoffs, _ = best
    return design, {"target": lim.reliability, "draws_per_iteration": lim.reliability_draws, "seed": seed,
                    "backoff": backoffs, "iterations": history, "stopped": stop,
                    "seconds": time.perf_counter() - t0}


def _binomial_se(share: float, draws: int) -> float:
    """Standard error of a pass share estimated from ``draws`` draws, √(p (1 − p)/n) (at least 1/n)."""
    return max(math.sqrt(max(share * (1.0 - share), 0.0) / draws), 1.0 / draws)


def _with_backoffs(problem, backoffs: dict):
    """``problem`` with ``design.constraints.backoff`` set to ``backoffs`` (name → fraction)."""
    lim = dataclasses.replace(problem.design.constraints,
                              backoff=tuple(BackoffConfig(k, float(v)) for k, v in sorted(backoffs.items())))
    return problem.replace(design=dataclasses.replace(problem.design, constraints=lim))


def buyable_spring(problem, design: Design, *, progress: bool = False, workers: int = 1) -> Design:
    """The best buyable spring around a continuous design (the search ``solve`` runs).

    Parameters
    ----------
    problem : balancecam.problem.Problem
    design : Design
        A continuous optimum (``solve(problem, discrete=False)``).

    Returns
    -------
    Design
        The chosen candidate, or the continuous design with the candidate
        table when none meets every constraint (``design.search.best is None``).
    """
    outcome, record, search = discrete_design(problem, design.outcome, dict(design.record), progress=progress,
                                              workers=workers)
    solved = search.problem if search.best is not None and search.problem else problem
    return Design(solved, outcome, record, search)
