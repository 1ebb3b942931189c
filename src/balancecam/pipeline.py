"""The pipeline behind ``solve`` and ``pareto``: solve, check, record.

:func:`solve_and_record` runs :func:`balancecam.optimize.solve.solve_problem`
(NLP and checking simulation) and builds the design record (``design.json``);
:func:`discrete_design` searches the buyable springs around a continuous
optimum and records the chosen one. The commands print; this module does not.
"""

from __future__ import annotations

import csv
import math

from .asbuilt import ENGINE_STREAM, as_built
from .cam import equivalent_points
from .flywheel import with_added_inertia
from .flywheel_study import flywheel_record
from .optimize.discrete import discrete_search
from .optimize.lift import ConstructionLift
from .optimize.nextsize import bound_key
from .optimize.solve import operating_engines, operating_points, solve_problem
from .record import design_record, record_header
from .variability import engine_draws


def solve_and_record(problem, *, progress=True, init=None, overrides=None):
    """Run the pipeline and build the design record (shared with ``pareto``)."""
    out = solve_problem(problem, progress=progress, init=init, overrides=overrides)
    return out, record_of(problem, out)


def record_of(problem, out):
    """The design.json dict of a solved :class:`~balancecam.optimize.solve.SolveOutcome`."""
    res = out.nlp
    solver = {"name": "ipopt (casadi)", "status": res.solver_status, "iterations": res.iterations,
              "seconds": res.seconds, **{f"{step}_seconds": s for step, s in out.seconds.items()},
              "objective": res.objective,
              "nlp_grid_points": int(out.engine_nlp.theta_rad.size), "lift_nodes": out.settings.nodes}
    bound = bound_record(out.bound) if out.bound is not None else None
    if out.status != "optimal":
        precheck = out.bound is None
        if precheck:
            solver["name"] = "geometric pre-check (the envelope's bounds, before any solve)"
            message = ("no design can meet the envelope: 'conflicts' lists each conflict the problem's bounds alone "
                       "imply, with the best value any design could reach, its limit and the excess, in the "
                       "constraint's unit (found before the bounds and the NLP ran)")
        elif out.status == "infeasible":
            message = ("the constraints cannot all hold: 'conflicts' lists each conflicting group with the value its "
                       "constraint takes on the closest design (the slack-relaxed NLP's solution, checked), its "
                       "limit and the excess, in the constraint's unit")
        else:
            message = f"IPOPT did not converge: {res.solver_status}"
        return {**record_header(problem, status=out.status, kind="precheck" if precheck else "nlp"),
                "solver": solver, "bound": bound, "conflicts": out.conflicts, "message": message}
    x = res.x
    window = float(x["smoothing_window_deg"][0])
    variables = {name: float(x[name][0]) for name in ("smoothing_window_deg", "wire_diameter_m", "mean_diameter_m",
                                                      "active_coils", "free_length_m", "preload_N", "base_radius_m",
                                                      "plate_thickness_m", "flywheel_inertia_kg_m2")}
    at_bounds = {}
    for name, v in out.variables.items():
        if v.fixed or name not in variables:
            continue
        tol = 1e-4 * max(v.upper - v.lower, abs(v.ref))
        for side, b in (("lower", v.lower), ("upper", v.upper)):
            if abs(variables[name] - b) <= tol:
                at_bounds[name] = {"at": side, "bound": b, "key": bound_key(problem, name, side)}
    variables["rate_N_per_m"] = float(res.out["rate_N_per_m"])
    variables["lift_nodes_m"] = [float(v) for v in out.mechanism.lift.node_values]
    # how the nodes make the lift (balancecam.studies.evaluate_designs.design_lift rebuilds it from these)
    lift = out.mechanism.lift
    variables["lift_law"] = "periodic_spline" if isinstance(lift, ConstructionLift) else "trigonometric"
    variables["lift_window_deg"] = math.degrees(getattr(lift, "window_cam_rad", 0.0)) * out.cycle.gear_ratio
    variables["moving_average_equivalent_points_at_10deg"] = equivalent_points(window, 10.0)
    # the nominal cam phase (the evaluation shown may be at a phase error of the robust set)
    variables["cam_phase_deg"] = math.degrees(out.mechanism.phase_rad)
    record = design_record(problem, out.mechanism, out.evaluation, status="optimal", kind="nlp", solver=solver,
                           lower_bound=out.bound.certified_velocity_std_rad_s, verification=out.verification,
                           extra={"bound": bound, "variables": variables, "variables_at_bounds": at_bounds,
                                  "limits": {"limit_margin": problem.design.constraints.limit_margin,
                                             "solver_backoff": problem.design.solver.constraint_backoff,
                                             "speed_range_rpm": out.evaluation.metrics["elements"]["speed_range_rpm"]},
                                  "scenarios": out.scenarios,
                                  "robust": {"objective": problem.design.robust.objective,
                                             "phase_tolerance_deg": problem.design.robust.phase_tolerance_deg,
                                             "worst_residual_velocity_std_rad_s":
                                                 max(r["residual_velocity_std_rad_s"] for r in out.scenarios),
                                             "worst_residual_to_stock_ratio":
                                                 max(r["residual_to_stock_ratio"] for r in out.scenarios)}})
    record["flywheel"] = flywheel_record(problem, out.mechanism, out.evaluation, out.cycle,
                                         design_flywheel_kg_m2=variables["flywheel_inertia_kg_m2"])
    return record


def bound_record(b) -> dict:
    """The record's ``bound``: the certified figure, what it assumes, the spectral bound's terms and the
    convex relaxation's own figures under ``convex_*`` (:class:`~balancecam.optimize.bound.BoundResult`)."""
    rec = {"lower_bound_velocity_std_rad_s": b.certified_velocity_std_rad_s, "method": b.method,
           "assumes": BOUND_ASSUMES,
           "convex_lower_bound_velocity_std_rad_s": b.lower_bound_velocity_std_rad_s, "convex_status": b.status,
           "spring_energy_capacity_J": b.energy_capacity_J,
           "spring_energy_rate_limit_J_per_rad": b.energy_rate_limit_J_per_rad,
           "omega_max_rad_s": b.omega_max_rad_s, "convex_seconds": b.seconds}
    if b.spectral is not None:
        rec.update({f"spectral_{k}" if not k.startswith("spectral") else k: v
                    for k, v in b.spectral.as_record().items()})
    return rec


#: What the certified bound holds for (docs/design.md, "The spectral bound").
BOUND_ASSUMES = ("every design whose lift has at most design.lift.max_harmonic cam harmonics and that meets the "
                 "problem's limits (nominal, without the manufacturing margin) at both ends of the speed range, "
                 "in the model's own dynamics (engine torque T0 + T1 w + T2 w^2, follower inertia without the "
                 "angular-acceleration term, guide friction of Eq. 112-115) on the checking grid; the convex "
                 "figure also takes the stock engine's peak speed as every design's")


def discrete_design(problem, outcome, record, *, progress=True, workers=1):
    """The best buyable spring around a continuous optimum, as (outcome, record, search).

    The chosen candidate's record carries the continuous optimum's figures
    under ``continuous`` and the candidate table under ``discrete_search``;
    when no candidate is feasible the continuous outcome and record are kept
    (with the table) and ``search.best`` is None.
    """
    search = discrete_search(problem, outcome, workers=workers, progress=progress)
    cfg = problem.design.discrete
    summary = {**search.summary(), "coil_step": cfg.coil_step, "neighbours": cfg.neighbours,
               "wire_sizes": "problem" if cfg.wire_sizes_m else "shipped (balancecam.optimize.discrete.WIRE_SIZES_M)"}
    continuous = {k: record[k] for k in ("metrics", "spring", "variables", "robust", "scenarios", "solver",
                                         "all_constraints_satisfied") if k in record}
    if search.best is None:
        record["discrete_search"] = summary
        return outcome, record, search
    best = search.best_outcome
    rec = record_of(search.problem, best)
    rec["kind"] = "nlp-discrete"
    rec["continuous"] = continuous
    rec["discrete_search"] = summary
    return best, rec, search


DISCRETE_COLUMNS = ("wire_diameter_m", "active_coils", "status", "feasible", "chosen", "merit_rad_s", "merit_loss",
                    "objective", "objective_loss", "worst_residual_to_stock_ratio", "mean_diameter_m",
                    "free_length_m", "preload_N", "rate_N_per_m", "spring_mass_kg", "seconds", "iterations", "violated")


def write_discrete_csv(path, rows):
    """The candidate table (one row per buyable spring tried)."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(DISCRETE_COLUMNS)
        for r in rows:
            w.writerow([" ".join(r[c]) if c == "violated" else ("" if r.get(c) is None else
                        (f"{r[c]:.10g}" if isinstance(r[c], float) else r[c])) for c in DISCRETE_COLUMNS])


def as_built_check(problem, mech, draws: int, *, flywheel_kg_m2: float = 0.0, seed=None, workers: int = 2,
                   progress: bool = True):
    """The as-built Monte Carlo of a design on its problem (:func:`balancecam.asbuilt.as_built`).

    Parameters
    ----------
    problem : balancecam.problem.Problem
        Its ``[design.tolerances]``, ``[design.constraints]`` and operating points.
    mech : balancecam.design.Mechanism
        The nominal design.
    draws : int
    flywheel_kg_m2 : float
        The design's flywheel change at the crank [kg m²] (checked with it, as the nominal check is).
    seed : int, optional
        Default ``design.tolerances.seed``.
    workers : int
    progress : bool

    Returns
    -------
    balancecam.asbuilt.AsBuiltResult
    """
    tol = problem.design.tolerances
    step = problem.design.solver.verify_step_deg
    points = [with_added_inertia(cyc, flywheel_kg_m2) for _, _, cyc in operating_points(problem, step)]
    engine = None
    if tol.engine_cov_imep > 0:
        engines = operating_engines(problem, step)
        engine = engine_draws([e for _, _, e, _ in engines], tol.engine_cov_imep, int(draws),
                              [tol.seed if seed is None else int(seed), ENGINE_STREAM],
                              added_inertia_kg_m2=flywheel_kg_m2, base_dir=problem.base_dir,
                              load_keys=[k for *_, k in engines])
    return as_built(mech, points, problem.design.constraints, tol, cam_teeth=problem.mechanism.gears.cam_teeth,
                    draws=int(draws), seed=seed, workers=workers, progress=progress, label=problem.name,
                    engine=engine)
