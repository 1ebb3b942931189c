"""The whole ``solve`` pipeline: engine → convex bound → NLP → checking simulation.

:func:`solve_problem` is the Python API behind ``balancecam solve``; it
returns a :class:`SolveOutcome` holding the bound, the NLP result, the built
:class:`~balancecam.design.Mechanism` and its independent
:class:`~balancecam.design.Evaluation`.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import pickle
import sys
import time

import numpy as np

from .. import spring as sp
from ..constraints import BY_NAME
from ..design import Mechanism, evaluate, follower_train_of, mechanism_from_problem, speed_range_ends
from ..dynamics import periodic_speed
from ..engine.model import run_engine
from ..errors import UserError
from ..flywheel import with_added_inertia
from ..mechanism import guide_friction_factor, spring_follower_mass
from .bound import BoundResult, convex_bound, spring_energy_capacity
from .spectral_bound import family_caps, spectral_bound
from ..config.design import VARIABLES, DesignConfig
from .goal import flywheel_variable, nlp_goal
from .precheck import envelope_conflicts
from .lift import ConstructionLift, LiftBasis, NodeLift, fit_nodes
from .nlp import (SCALAR_VARIABLES, SOLVERS, EngineTorque, Envelope, NLPResult, NLPSettings, Scenario, Variable, _band,
                  full_coefficients, solve as nlp_solve)


@dataclasses.dataclass(repr=False)
class SolveOutcome:
    status: str
    nlp: NLPResult
    bound: BoundResult | None     # None: the geometric pre-check refused the problem before the bounds ran
    mechanism: Mechanism | None
    evaluation: object | None
    cycle: object
    engine_nlp: EngineTorque
    variables: dict
    settings: NLPSettings
    scenarios: list = dataclasses.field(default_factory=list)   # per operating point × phase: dicts
    evaluation_index: int = 0    # which NLP scenario ``evaluation`` checks (first point, nominal phase)
    conflicts: dict | None = None  # infeasible: each conflicting group in its constraint's units (conflict_report)
    #: wall time of each step [s]: ``bound`` (the lower bounds), ``setup`` (the NLP solve's time outside IPOPT:
    #: the NLP's build and derivative generation, a fraction of a second when a prepared NLP of the same
    #: structure is reused; for an unsolvable problem the slack-relaxed diagnosis's build too), ``check`` (the
    #: checking simulation of every operating point and phase); IPOPT's own time is ``nlp.seconds``
    seconds: dict = dataclasses.field(default_factory=dict)

    def __repr__(self) -> str:
        std = (self.evaluation.metrics["residual_velocity_std_rad_s"] if self.evaluation is not None else None)
        return (f"SolveOutcome(status={self.status!r}, ipopt={self.nlp.solver_status!r}, "
                f"iterations={self.nlp.iterations}" + (f", residual_std={std:.4g} rad/s" if std is not None else "")
                + ")")

    @property
    def verification(self) -> dict | None:
        if self.evaluation is None:
            return None
        nlp_std = math.sqrt(max(self.nlp.out[f"variance_{self.evaluation_index}"], 0.0))
        ver = self.evaluation.metrics["residual_velocity_std_rad_s"]
        return {"nlp_velocity_std_rad_s": nlp_std, "verification_velocity_std_rad_s": ver,
                "nlp_grid_step_deg": 360.0 * self.cycle.gear_ratio / self.engine_nlp.theta_rad.size,
                "verification_step_deg": math.degrees(self.cycle.step_rad),
                "relative_difference": abs(ver - nlp_std) / max(ver, 1e-12),
                "agree_within_2_percent": abs(ver - nlp_std) <= 0.02 * max(ver, 1e-12),
                "nlp_friction_loss_J_per_cycle": self.nlp.out["friction_loss_J_per_cycle"],
                "verification_friction_loss_J_per_cycle": self.evaluation.metrics["friction_loss_J_per_cycle"]}


def nlp_engine(cycle, grid_step_deg: float) -> EngineTorque:
    """The engine polynomial T0 + T1 ω + T2 ω² sampled on the NLP's coarser grid."""
    stride = grid_step_deg / math.degrees(cycle.step_rad)
    if abs(stride - round(stride)) > 1e-9 or round(stride) < 1:
        raise UserError(f"design.solver.grid_step_deg: {grid_step_deg:g} must be a multiple of "
                        f"design.solver.verify_step_deg ({math.degrees(cycle.step_rad):g})")
    n = int(round(stride))
    T0, T1, T2 = cycle.torque_coefficients()
    return EngineTorque(cycle.theta_rad[::n], T0[::n], T1[::n], T2[::n], cycle.inertia_kg_m2,
                        cycle.omega_nominal_rad_s, cycle.gear_ratio)


def design_variables(problem) -> dict[str, Variable]:
    """Decision variables from ``[design.variables]``, wire bounds clipped to the material's data."""
    design: DesignConfig = problem.design
    out = {}
    for name in VARIABLES:
        v = getattr(design.variables, name)
        out[name] = Variable(name, v.lower, v.upper, v.value, v.ref, v.fixed)
    c = problem.mechanism.cam
    opts = sorted(c.thickness_options_m)
    if opts:
        out["plate_thickness_m"] = Variable("plate_thickness_m", opts[0], opts[-1],
                                            min(max(c.thickness_m, opts[0]), opts[-1]), 1e-3, len(opts) == 1)
    else:
        out["plate_thickness_m"] = Variable("plate_thickness_m", c.thickness_m, c.thickness_m, c.thickness_m, 1e-3, True)
    d_lo, d_hi = sp.wire_diameter_bounds(problem.mechanism.spring.material)
    w = out["wire_diameter_m"]
    lo, hi = max(w.lower, d_lo), min(w.upper, d_hi)
    if lo > hi:
        raise UserError(f"design.variables.wire_diameter_m: bounds [{w.lower:g}, {w.upper:g}] m miss the "
                        f"{problem.mechanism.spring.material} data range [{d_lo:g}, {d_hi:g}] m")
    out["wire_diameter_m"] = dataclasses.replace(w, lower=lo, upper=hi, value=min(max(w.value, lo), hi))
    out["flywheel_inertia_kg_m2"] = flywheel_variable(problem, out["flywheel_inertia_kg_m2"])  # [flywheel] bounds
    return out


def range_omegas(problem, operating_rpm) -> tuple:
    """Crank speeds at both ends of the speed range (the NLP holds every load there) [rad/s]."""
    ends = sorted(set(speed_range_ends(problem.design.constraints, operating_rpm)))
    return tuple(r * math.pi / 30.0 for r in ends)


def envelope(problem, gear_ratio: float, operating_rpm=None) -> Envelope:
    """The NLP's fixed parameters and limits from the problem's ``[mechanism]`` and ``[design]``."""
    m = problem.mechanism
    if operating_rpm is None:
        operating_rpm = [sc.speed_rpm for sc in problem.design.scenarios] or [problem.engine.speed_rpm]
    return Envelope(
        **follower_train_of(problem, gear_ratio, max_harmonic=problem.design.lift.max_harmonic),
        material=m.spring.material, ends=m.spring.ends, end_support=m.spring.end_condition,
        rate_override_N_per_m=m.spring.rate_N_per_m,  # a measured rate overrides Eq. 47
        limits=problem.design.constraints, range_omega_rad_s=range_omegas(problem, operating_rpm),
        backoff=problem.design.solver.constraint_backoff)


#: Limit keys a sweep varies (the Pareto objectives' budgets): NLP parameters, not rebuilt per
#: value. An override of ``inf`` (the sweep's unconstrained anchor) switches the check's row off
#: and gives the NLP the value here, far beyond any design, so the anchor shares the ε points'
#: structure and they start from its primal–dual solution.
PARAMETER_KEYS = {"max_friction_loss_J": 1e3, "max_spring_mass_kg": 1e3, "max_outer_radius_m": 10.0}


def with_overrides(env: Envelope, overrides: dict | None) -> Envelope:
    """The envelope with ``design.constraints`` overrides (a Pareto sweep's ε levels) applied to its limits."""
    if not overrides:
        return env
    unknown = sorted(set(overrides) - {f.name for f in dataclasses.fields(env.limits)})
    if unknown:
        raise ValueError(f"limit overrides {unknown} are not keys of design.constraints")
    return dataclasses.replace(env, limits=dataclasses.replace(env.limits, **overrides))


_BOUNDS: dict = {}


def bound_for(engine: EngineTorque, env: Envelope, variables: dict, settings: NLPSettings, omega_max: float,
              check_engine: EngineTorque | None = None) -> BoundResult:
    """The convex relaxation over the variable box (see :mod:`.bound`), with the spectral bound beside it.

    The spectral bound (:mod:`.spectral_bound`) is computed on ``check_engine``'s
    grid — the checking simulation's, whose residual the record reports —
    or on the NLP's when it is None. Kept per process by its inputs: the
    discrete candidates hold ``d`` and ``Na`` inside the same box, so their
    bound is the continuous problem's.
    """
    box = {name: (v.lower, v.upper, v.value if v.fixed else None) for name, v in sorted(variables.items())}
    key = hashlib.sha1(pickle.dumps((engine, env, box, settings.lift_lower_m, settings.lift_upper_m, settings.nodes,
                                     settings.family, omega_max, check_engine), protocol=4)).hexdigest()
    if key not in _BOUNDS:
        if len(_BOUNDS) > 16:
            _BOUNDS.clear()
        res = _bound(engine, env, variables, settings, omega_max)
        grid = check_engine if check_engine is not None else engine
        res.spectral = spectral_bound(grid.theta_rad, grid.T0, grid.T1, grid.T2, grid.omega_mean_rad_s,
                                      family_caps(grid, env, variables, settings))
        _BOUNDS[key] = res
    return _BOUNDS[key]


def _bound(engine: EngineTorque, env: Envelope, variables: dict, settings: NLPSettings, omega_max: float) -> BoundResult:
    v, lim = variables, env.limits
    cap, f_max = spring_energy_capacity(env.material, (v["wire_diameter_m"].lower, v["wire_diameter_m"].upper),
                                        (v["mean_diameter_m"].lower, v["mean_diameter_m"].upper),
                                        v["active_coils"].upper, lim.max_spring_index, lim.static_safety_factor,
                                        lim.fatigue_safety_factor, lim.fatigue_criterion, env.peened,
                                        lim.stress_correction)
    tmax = math.tan(math.radians(lim.max_pressure_angle_deg))
    r_max = v["base_radius_m"].upper + settings.lift_upper_m
    g = engine.gear_ratio
    rate = f_max * tmax * r_max / g
    # the largest guide friction factor: the longest overhang, at the lowest lift
    kappa_max = float(guide_friction_factor(settings.lift_lower_m, env.guide_spacing_m, env.guide_overhang_m,
                                            env.mu_bushing, env.mu_guide))
    d, D, Na = v["wire_diameter_m"].upper, v["mean_diameter_m"].upper, v["active_coils"].upper
    m_max = float(spring_follower_mass(env.follower_mass_kg, d, D, Na, env.follower_end_coils,
                                       sp.get_material(env.material).density_kg_m3))
    k_cap = 0.5 * m_max * (omega_max * tmax * r_max / g) ** 2
    I = engine.inertia_kg_m2 + env.added_inertia_kg_m2
    return convex_bound(engine.theta_rad, engine.torque(engine.omega_mean_rad_s), I, omega_max,
                        energy_capacity_J=cap, energy_rate_J_per_rad=rate, kinetic_capacity_J=k_cap,
                        dissipation_rate_J_per_rad=kappa_max * tmax * rate,
                        friction_budget_J=lim.max_friction_loss_J)


def warm_start(bound: BoundResult, engine: EngineTorque, env: Envelope, variables: dict, settings: NLPSettings,
               scale: float = 0.8) -> dict:
    """NLP start from the relaxation: a lift whose spring energy follows U*(θ) with the start spring.

    Notes
    -----
    The start spring (rate k, preload P) stores U(s) = P s + k s²/2 at lift s
    and is started from s_min = max(s_lower, −P/(2k)). Its lift follows
    ``scale`` × the relaxation's energy U*(θ) − min U*, unless that swing is
    more than the start spring can store inside the lift range,
    U(s_upper) − U(s_min); then the energy is scaled down to ``scale`` × that
    capacity, so the start lift stays inside the lift bounds. Without this cap
    the start of a larger engine than the GX120 lies far outside them (an
    engine made by ``balancecam init`` with 68 × 45 mm, 3.6 kW at 3600 rpm and
    gx120_optimal's mechanism: U* swings 75.6 J against the 28.2 J the start
    spring stores from s_min to the upper bound, a start lift of 72 mm peak to
    peak against a −25…35 mm range), the warm IPOPT attempt fails and the cold
    one takes about 500 iterations. The GX120 nodes-family problems' swings
    (22–23 J against 28 J) are under their caps and start as before. An upper
    bound at or below s_min leaves no capacity: the start lift is then flat at
    s_min. The construction family ignores ``lift_nodes`` (it starts from the
    construction of its own start values), so the cap does not touch it.

    The speed deviation is the relaxation's own in either case. Measured
    (continuous solve, IPOPT iterations before → after the cap, same optimum
    to 1e-12): diesel_435cc 279 → 168, generator_196cc 397 → 421. Starting
    the capped case from the speed the flywheel would then keep
    (E* + U* − U) instead gave 159 on the generator but 690 on the diesel: a
    cold IPOPT from a start off the dynamics is that sensitive, so it is not
    used.
    """
    v = {k: var.value for k, var in variables.items()}
    k = float(sp.rate(v["wire_diameter_m"], v["mean_diameter_m"], v["active_coils"],
                      sp.get_material(env.material).shear_modulus_Pa))
    P = v["preload_N"]

    def stored(s):  # the start spring's energy at lift s, from the preloaded length [J]
        return P * s + 0.5 * k * s * s

    s_min = max(settings.lift_lower_m, -0.5 * P / k)
    c = stored(s_min)
    swing = float(np.ptp(bound.spring_energy_J))
    capacity = stored(settings.lift_upper_m) - c
    if capacity <= 0.0:     # an upper lift bound at or below s_min: the start spring can store nothing
        scale = 0.0
    elif swing > capacity:
        scale *= capacity / swing
    U = scale * (bound.spring_energy_J - bound.spring_energy_J.min())
    s = (-P + np.sqrt(np.maximum(P * P + 2 * k * (U + c), 0.0))) / k
    phi = engine.theta_rad / engine.gear_ratio + env.phase_rad
    nodes = fit_nodes(np.mod(phi, 2 * math.pi), s, settings.nodes)
    I = engine.inertia_kg_m2 + env.added_inertia_kg_m2
    dw = bound.kinetic_energy_J / (I * engine.omega_mean_rad_s)
    return {"lift_nodes": nodes, "omega_dev_rad_s": dw - dw.mean()}


def neighbour_start(outcome, primal_dual: bool = True) -> dict:
    """``init`` for :func:`solve_problem` from a solved neighbour (discrete candidates, sweep points).

    Named values (every scalar variable, the lift nodes, each scenario's speed
    deviation) for any NLP, and under ``nlp_start`` the neighbour's primal–dual
    solution, which an NLP of the same structure starts from instead
    (left out when ``primal_dual`` is false: the named values alone).
    """
    x = outcome.nlp.x
    init = {name: float(x[name][0]) for name in SCALAR_VARIABLES}
    init["lift_nodes"] = np.asarray(outcome.mechanism.lift.node_values, dtype=float)
    devs = [np.asarray(x[k], dtype=float) for k in sorted((k for k in x if k.startswith("omega_dev_rad_s")),
                                                           key=lambda k: int(k.rsplit("_", 1)[-1]) if k[-1].isdigit() else 0)]
    init["omega_dev_rad_s"] = devs if len(devs) > 1 else devs[0]
    if primal_dual:
        init["nlp_start"] = outcome.nlp.start
    return init


def operating_engines(problem, step_deg: float) -> list[tuple[str, float, object, str]]:
    """The engine configuration of each ``[[design.scenarios]]`` point (or the engine section's own point).

    Returns
    -------
    list of (name, weight, EngineConfig, load_key)
        Engines on the grid ``step_deg``; ``load_key`` names the load section a
        point's load target comes from (for error messages).
    """
    eng = dataclasses.replace(problem.engine, crank_step_deg=step_deg)
    scenarios = problem.design.scenarios if problem.design is not None else ()
    if not scenarios:
        return [(f"{eng.speed_rpm:g} rpm", 1.0, eng, "engine.load")]
    out = []
    for i, sc in enumerate(scenarios):
        if eng.source == "csv" and abs(sc.speed_rpm - eng.speed_rpm) > 1e-9:
            raise UserError(f"design.scenarios[{i}].speed_rpm: a measured torque (engine.source = \"csv\") is only "
                            f"known at engine.speed_rpm = {eng.speed_rpm:g} rpm, got {sc.speed_rpm:g}")
        cfg = dataclasses.replace(eng, speed_rpm=sc.speed_rpm)
        if sc.intake_pressure_Pa is not None or sc.load is not None:  # the scenario's own load replaces the engine's
            cfg = dataclasses.replace(cfg, load=sc.load)
        if sc.intake_pressure_Pa is not None:
            cfg = dataclasses.replace(cfg, gas_exchange=dataclasses.replace(cfg.gas_exchange,
                                                                            intake_pressure_Pa=sc.intake_pressure_Pa))
        if sc.ignition_advance_deg is not None:
            cfg = dataclasses.replace(cfg, combustion=dataclasses.replace(cfg.combustion,
                                                                          ignition_advance_deg=sc.ignition_advance_deg))
        key = f"design.scenarios[{i}].load" if sc.load is not None else "engine.load"
        out.append((sc.name or f"{sc.speed_rpm:g} rpm", sc.weight, cfg, key))
    return out


def operating_points(problem, step_deg: float) -> list[tuple[str, float, object]]:
    """The engine at each ``[[design.scenarios]]`` point (or the engine section's own point).

    Returns
    -------
    list of (name, weight, EngineCycle)
        Engine cycles on the verification grid ``step_deg`` (:func:`operating_engines`, run).
    """
    return [(name, w, run_engine(cfg, base_dir=problem.base_dir, load_key=key))
            for name, w, cfg, key in operating_engines(problem, step_deg)]


def phase_errors(problem, gear_ratio: float) -> np.ndarray:
    """Cam phase errors sampled across the assembly tolerance [rad].

    Each is a whole number of the NLP's cam-angle grid steps (grid_step_deg /
    gear_ratio), so the NLP sees the phase-shifted cam exactly.
    """
    rb = problem.design.robust
    if rb.phase_tolerance_deg <= 0 or rb.phase_points == 1:
        return np.zeros(1)
    deg = np.linspace(-rb.phase_tolerance_deg, rb.phase_tolerance_deg, rb.phase_points)
    step = problem.design.solver.grid_step_deg / gear_ratio
    bad = [d for d in deg if abs(d / step - round(d / step)) > 1e-9]
    if bad:
        raise UserError(f"design.robust.phase_tolerance_deg: phase errors {', '.join(f'{d:g}' for d in bad)}° "
                        f"are not multiples of the NLP's cam step {step:g}° (design.solver.grid_step_deg / gear ratio); "
                        f"choose phase_points or grid_step_deg so they are")
    return np.radians(deg)


def construction_points(lift_cfg, gear_ratio: float) -> int:
    """Points of the thesis' construction over one cycle, ``360 g / construction_step_deg`` [-]."""
    return int(round(360.0 * gear_ratio / lift_cfg.construction_step_deg))


def nlp_settings(design: DesignConfig, gear_ratio: float, progress: bool = True) -> NLPSettings:
    """The NLP's settings from ``[design]`` (for ``family = "construction"`` the lift's nodes are the construction's points)."""
    lift = design.lift
    nodes = construction_points(lift, gear_ratio) if lift.family == "construction" else lift.nodes
    return NLPSettings(nodes=nodes, lift_lower_m=lift.lower_m, lift_upper_m=lift.upper_m,
                       max_iter=design.solver.max_iter, tol=design.solver.tol,
                       friction_weight_rad_s_per_J=design.solver.friction_weight_rad_s_per_J,
                       print_level=design.solver.print_level, progress=progress, family=lift.family,
                       construction_step_deg=lift.construction_step_deg, torque_convention=lift.torque_convention)


@dataclasses.dataclass
class NLPInputs:
    """What :func:`solve_problem` hands the NLP, from a problem and its overrides.

    ``points`` (name, weight, engine cycle at the verification step), ``cycle``
    (the first), ``phases`` [rad], ``engine`` / ``engines`` (the NLP's view of
    the first / every point), ``env`` (overrides applied: the bound and the
    check), ``env_nlp`` and ``parameters`` (the budgets as NLP parameters),
    ``variables``, ``settings``, ``scenarios`` (point × phase error).
    """

    points: list
    cycle: object
    phases: np.ndarray
    engine: EngineTorque
    engines: list
    env: Envelope
    env_nlp: Envelope
    parameters: dict
    variables: dict
    settings: NLPSettings
    scenarios: list


def nlp_inputs(problem, overrides: dict | None = None, progress: bool = False) -> NLPInputs:
    """The engine runs, envelope, variables, settings and scenarios of ``problem`` (see :class:`NLPInputs`)."""
    if problem.mechanism is None or problem.design is None:
        raise UserError("solve needs [mechanism] and [design] sections in the problem file")
    design = problem.design
    # one engine run per operating point at the verification step; the NLP samples it on its coarser grid
    points = operating_points(problem, design.solver.verify_step_deg)
    cycle = points[0][2]
    phases = phase_errors(problem, cycle.gear_ratio)
    base = envelope(problem, cycle.gear_ratio, [c.speed_rpm for _, _, c in points])
    # budgets (the Pareto ε levels) enter the NLP as parameters: one solver serves every level
    params = {k: float(v) if math.isfinite(v) else PARAMETER_KEYS[k] for k, v in (overrides or {}).items()
              if k in PARAMETER_KEYS}
    engines = [nlp_engine(cyc, design.solver.grid_step_deg) for _, _, cyc in points]
    scen = [Scenario(e, weight / len(phases), float(ph), f"{name}, phase {math.degrees(ph):+g}°")
            for (name, weight, _), e in zip(points, engines) for ph in phases]
    return NLPInputs(points, cycle, phases, engines[0], engines, with_overrides(base, overrides),
                     with_overrides(base, {k: v for k, v in (overrides or {}).items() if k not in params}), params,
                     design_variables(problem),
                     dataclasses.replace(nlp_settings(design, cycle.gear_ratio, progress), goal=nlp_goal(problem)), scen)


def prepare(problem, overrides: dict | None = None) -> None:
    """Generate the problem's NLP derivatives into this process's solver cache ahead of its first solve.

    A sweep's idle worker does this while the anchor is solved elsewhere, so
    its first ε level is an IPOPT call.
    """
    inp = nlp_inputs(problem, overrides)
    SOLVERS.get(inp.scenarios, inp.env_nlp, inp.variables, inp.settings, None, problem.design.robust.objective,
                tuple(sorted(inp.parameters)))


def solve_problem(problem, *, progress: bool = True, init: dict | None = None,
                  overrides: dict | None = None) -> SolveOutcome:
    """Design the optimal mechanism for ``problem`` (needs ``[mechanism]`` and ``[design]``).

    Parameters
    ----------
    problem : balancecam.problem.Problem
    progress : bool
        Print solver iterations to stderr.
    init : dict, optional
        Start values (``lift_nodes``, scalar variables by name, ``omega_dev_rad_s``, and a
        primal–dual ``nlp_start``: :func:`neighbour_start`), e.g. along a sweep.
    overrides : dict, optional
        ``{"max_friction_loss_J": ε}`` and similar envelope overrides (Pareto sweeps); the
        budgets of :data:`PARAMETER_KEYS` are NLP parameters (``inf``: no budget).

    Notes
    -----
    With ``[[design.scenarios]]`` and/or ``design.robust.phase_tolerance_deg``
    one cam and spring are designed for every operating point × phase error;
    ``evaluation`` is the first point at nominal phase and ``scenarios`` lists
    the checking simulation of each.
    """
    log = (lambda msg: print(msg, file=sys.stderr, flush=True)) if progress else (lambda msg: None)
    design = problem.design
    inp = nlp_inputs(problem, overrides, progress)
    points, cycle, phases, eng, env, env_nlp, params, variables, settings, scen = (
        inp.points, inp.cycle, inp.phases, inp.engine, inp.env, inp.env_nlp, inp.parameters, inp.variables,
        inp.settings, inp.scenarios)
    t0 = time.perf_counter()
    early = envelope_conflicts(env, variables, settings)
    if early:
        # the bounds alone rule every design out: say so now, before the bounds and the NLP run
        log(f"[{problem.name}] infeasible before any solve: {', '.join(early)} (the envelope's bounds alone)")
        res = NLPResult("infeasible", "geometric pre-check: " + "; ".join(r["note"] for r in early.values()),
                        0, time.perf_counter() - t0, math.nan, {}, {}, {}, conflicts={k: None for k in early})
        return SolveOutcome(res.status, res, None, None, None, cycle, eng, variables, settings, [], 0, early)
    bounds = []
    t_bound = time.perf_counter()
    log(f"[{problem.name}] lower bounds (convex relaxation, cvxpy/Clarabel; spectral) for {len(points)} "
        f"operating point(s) ...")
    for (_, _, cyc), e in zip(points, inp.engines):
        I = e.inertia_kg_m2 + env.added_inertia_kg_m2
        stock = periodic_speed(e.theta_rad, lambda t, w, e=e: e.torque(w), I, e.omega_mean_rad_s)
        bounds.append(bound_for(e, env, variables, settings, float(stock.omega_rad_s.max()),
                                check_engine=nlp_engine(cyc, math.degrees(cyc.step_rad))))
    bnd = bounds[0]
    spec = bnd.spectral
    log(f"[{problem.name}] lower bound on residual speed std: {bnd.certified_velocity_std_rad_s:.4g} rad/s "
        f"(spectral {spec.lower_bound_velocity_std_rad_s:.4g} rad/s, {spec.status}; convex relaxation "
        f"{bnd.lower_bound_velocity_std_rad_s:.4g} rad/s, {bnd.status}, spring capacity {bnd.energy_capacity_J:.1f} J)")
    start = init or warm_start(bnd, eng, env, variables, settings)
    seconds = {"bound": time.perf_counter() - t_bound}
    log(f"[{problem.name}] NLP: {len(scen)} scenario(s) x {eng.theta_rad.size} crank points, "
        f"{settings.nodes} lift nodes (IPOPT) ...")
    t_nlp = time.perf_counter()
    res = nlp_solve(scen, env_nlp, variables, settings, init=start, label=problem.name,
                    objective=design.robust.objective, parameters=params, start=(init or {}).get("nlp_start"))
    seconds["setup"] = max(0.0, time.perf_counter() - t_nlp - res.seconds)
    log(f"[{problem.name}] IPOPT: {res.solver_status} after {res.iterations} iterations, {res.seconds:.1f} s"
        f" (set-up {seconds['setup']:.1f} s)")
    t_check = time.perf_counter()
    mech = ev = None
    ev_index = 0
    records = []
    if res.status == "optimal":
        mech = mechanism_from_result(problem, res, cycle.gear_ratio)
        # the design's flywheel change is the engine's: checked with it, stock and bare included
        fly = float(res.x["flywheel_inertia_kg_m2"][0])
        points = [(name, weight, with_added_inertia(cyc, fly)) for name, weight, cyc in points]
        cycle = points[0][2]
        limits = dataclasses.replace(problem.design.constraints, **(overrides or {}))
        log(f"[{problem.name}] verifying at {math.degrees(cycle.step_rad):g}° ...")
        k = 0
        for (name, weight, cyc), b in zip(points, bounds):
            for ph in phases:
                evj = evaluate(cyc, dataclasses.replace(mech, phase_rad=mech.phase_rad + float(ph)), limits)
                if ev is None and abs(ph) < 1e-12:  # the first operating point at nominal phase
                    ev, ev_index = evj, k
                m = evj.metrics
                records.append({"name": name, "speed_rpm": cyc.speed_rpm, "phase_error_deg": math.degrees(ph),
                                "weight": weight / len(phases),
                                "stock_velocity_std_rad_s": m["stock_velocity_std_rad_s"],
                                "residual_velocity_std_rad_s": m["residual_velocity_std_rad_s"],
                                "residual_to_stock_ratio": m["residual_velocity_std_rad_s"] / m["stock_velocity_std_rad_s"],
                                "nlp_velocity_std_rad_s": math.sqrt(max(res.out[f"variance_{k}"], 0.0)),
                                "friction_loss_J_per_cycle": m["friction_loss_J_per_cycle"],
                                "lower_bound_velocity_std_rad_s": b.certified_velocity_std_rad_s,
                                "min_contact_force_N": evj.constraints["min_contact_force_N"]["value"],
                                "all_constraints_satisfied": all(c["satisfied"] for c in evj.constraints.values()),
                                "violated": [n for n, c in evj.constraints.items() if not c["satisfied"]]})
                k += 1
    seconds["check"] = time.perf_counter() - t_check
    conflicts = None
    if res.status == "infeasible":
        log(f"[{problem.name}] infeasible: checking the closest design (the slack-relaxed solution) ...")
        conflicts = conflict_report(problem, res, cycle, dataclasses.replace(problem.design.constraints,
                                                                           **(overrides or {})))
    return SolveOutcome(res.status, res, bnd, mech, ev, cycle, eng, variables, settings, records, ev_index,
                        conflicts, seconds)


def _registry_name(group: str) -> str:
    """The registry constraint of an NLP row group (``name``, ``name@3600rpm``, ``name_1`` for scenario 1)."""
    base = group.split("@", 1)[0]
    if base in BY_NAME:
        return base
    stem, _, tail = base.rpartition("_")
    return stem if tail.isdigit() and stem in BY_NAME else base


def conflict_report(problem, res: NLPResult, cycle, limits) -> dict:
    """Each conflicting constraint group in its own units, from the closest design.

    The slack-relaxed NLP's solution (``res.compromise``) is the design that
    violates the constraints least (in the rows' dimensionless units); it is
    built and checked like a design, and each conflicting group is reported
    with that check's value and limit of its constraint.

    Returns
    -------
    dict
        group → ``slack`` (the row units' slack the relaxed NLP needed) and,
        where the check reports the constraint, ``constraint``, ``value``,
        ``limit``, ``nominal_limit``, ``excess`` (how far the value is past
        the nominal limit, > 0 violated) in ``unit``, ``show_unit`` /
        ``show_factor`` for display, and ``at`` (the state it was worst in).
    """
    out = {group: {"slack": slack, "constraint": _registry_name(group)} for group, slack in res.conflicts.items()}
    try:
        mech = mechanism_from_result(problem, res.compromise, cycle.gear_ratio)
        checked = evaluate(cycle, mech, limits).constraints
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:  # the closest design may not simulate
        for item in out.values():
            item["note"] = f"the closest design could not be checked: {exc}"
        return out
    for item in out.values():
        rec = checked.get(item["constraint"])
        if rec is None or rec["value"] is None:
            continue
        excess = (rec["value"] - rec["nominal_limit"]) if rec["kind"] == "max" else (rec["nominal_limit"] - rec["value"])
        item.update({k: rec[k] for k in ("value", "limit", "nominal_limit", "kind", "unit", "show_unit",
                                         "show_factor", "at")})
        item["excess"] = float(excess)
    return out


def mechanism_from_result(problem, res: NLPResult, gear_ratio: float) -> Mechanism:
    """The built mechanism of an NLP solution; the plate thickness rounded up to the next stock size."""
    x = res.x
    window = float(x["smoothing_window_deg"][0])
    lift_cfg = problem.design.lift
    if lift_cfg.family == "construction":
        nc = construction_points(lift_cfg, gear_ratio)
        if 0 < lift_cfg.max_harmonic < nc // 2:
            # band-limited: the points' first max_harmonic harmonics, as in the NLP (the
            # window is inside the construction, so the lift itself is not smoothed again)
            top = lift_cfg.max_harmonic
            coef = np.asarray(res.out["construction_harmonics_m"], dtype=float).ravel()
            band = _band(nc, top)
            nodes = np.linalg.solve(_analysis(nc), full_coefficients(coef[band], nc, top))
            lift = NodeLift(nodes, 0.0)
        else:
            # the construction's detrended points joined as in the NLP and design-seed (periodic cubic spline)
            top = nc // 2 - 1
            lift = ConstructionLift(np.asarray(res.out["construction_knots_m"], dtype=float).ravel())
    else:
        coef = full_coefficients(x["lift_coefficients"], lift_cfg.nodes, lift_cfg.max_harmonic)
        nodes = np.linalg.solve(_analysis(lift_cfg.nodes), coef)
        lift = NodeLift(nodes, math.radians(window) / gear_ratio)
        top = lift_cfg.max_harmonic
    return mechanism_from_problem(
        problem, lift, gear_ratio=gear_ratio, smoothing_window_deg=window,
        plate_thickness_m=stock_thickness(problem, float(x["plate_thickness_m"][0])),
        max_harmonic=top,
        base_radius_m=float(x["base_radius_m"][0]), preload_N=float(x["preload_N"][0]),
        rate_N_per_m=float(res.out["rate_N_per_m"]), wire_diameter_m=float(x["wire_diameter_m"][0]),
        mean_diameter_m=float(x["mean_diameter_m"][0]), active_coils=float(x["active_coils"][0]),
        free_length_m=float(x["free_length_m"][0]))


def stock_thickness(problem, thickness_m: float) -> float:
    """The thinnest stock plate at least ``thickness_m`` thick (the NLP's value when no stock list is given).

    Rounding up keeps every constraint: a thicker plate lengthens the contact
    and the key and only adds inertia.
    """
    opts = sorted(problem.mechanism.cam.thickness_options_m)
    if not opts:
        return thickness_m
    return next((t for t in opts if t >= thickness_m - 1e-9), opts[-1])


def _analysis(nodes: int) -> np.ndarray:
    return LiftBasis(nodes, np.zeros(1)).analysis
