"""Worth building? One design against the flywheel it replaces: the ``flywheel`` section of design.json.

:func:`flywheel_record` compares a checked design (its
:class:`~balancecam.design.Mechanism` and :class:`~balancecam.design.Evaluation`)
with the flywheel that gives the same residual speed std in the same periodic
model (:func:`balancecam.flywheel.equivalent_inertia`, the engine torque alone):

* the equivalent added inertia, its mass as a thin rim and as a solid disc at
  the declared radius, and the rim's hoop stress at top speed × overspeed;
* the mechanism's own mass summed from its parts (:func:`mechanism_mass`), its
  inertia at the crank and its friction power at every speed of the range;
* one line saying which is lighter, by how much, and what each costs in
  inertia and power;
* when the design was made for a target (``design.targets``), the flywheel
  alone held to the same target and which of the two won;
* the transients (:mod:`balancecam.transients`) of the stock engine, the
  design and the equivalent flywheel: time to the governed speed under a
  torque surplus and the dip after a load step.

:func:`plot_transients` draws the transients from the record (the report
needs only the folder).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from . import flywheel as fw
from . import spring as sp
from . import transients as tr
from ._plotting import pyplot
from .design import crank_added_inertia, follower_mass_of, plate_of
from .dynamics import periodic_speed
from .engine.model import rotating_inertia

RPM = 30.0 / math.pi   # rad/s → rpm


def flywheel_radius(problem) -> dict:
    """The radius a flywheel change is costed and checked at, and why [m].

    Returns
    -------
    dict
        ``radius_m`` = min(``[flywheel] max_radius_m``, burst radius),
        ``burst_radius_m`` (thin-rim hoop stress at top speed × overspeed equal
        to the material's strength / ``safety_factor``,
        :func:`balancecam.flywheel.burst_radius`), ``allowable_Pa``,
        ``top_speed_rpm`` (``design.constraints.max_speed_rpm``, else the
        highest operating point), ``check_speed_rad_s`` (top speed ×
        ``overspeed_factor``), ``density_kg_m3``, ``material``.
    """
    f = problem.flywheel
    mat = fw.get_material(f.material)
    design = problem.design
    ops = [sc.speed_rpm for sc in (design.scenarios if design is not None else ())] or [problem.engine.speed_rpm]
    top = (design.constraints.max_speed_rpm if design is not None else 0.0) or max(ops)
    w = top / RPM * f.overspeed_factor
    allow = mat.strength_Pa / f.safety_factor
    r_burst = fw.burst_radius(allow, mat.density_kg_m3, w)
    return {"radius_m": min(f.max_radius_m, r_burst), "burst_radius_m": r_burst, "allowable_Pa": allow,
            "top_speed_rpm": top, "check_speed_rad_s": w, "density_kg_m3": mat.density_kg_m3, "material": mat.key}


def flywheel_mass_factor(problem) -> float:
    """Mass per inertia of a flywheel change at :func:`flywheel_radius`, by ``[flywheel] shape`` [kg/(kg m²)]."""
    r = flywheel_radius(problem)["radius_m"]
    return float(fw.rim_mass(1.0, r) if problem.flywheel.shape == "rim" else fw.disc_mass(1.0, r))


def own_flywheel_inertia(problem) -> float:
    """The engine's own flywheel inertia, ``flywheel_scale`` applied [kg m²] (``engine.inertia``)."""
    _, fly = rotating_inertia(problem.engine)
    return float(problem.engine.flywheel_scale * fly)


def fixed_parts_mass(problem) -> dict:
    """The mechanism's parts fixed by the problem, not by the design: follower, gears, camshaft, housing [kg].

    Parameters
    ----------
    problem : balancecam.problem.Problem
        Its ``[mechanism]`` (follower mass, assumed or by its parts, gears, cam bore, ``[mechanism.housing]``).

    Returns
    -------
    dict
        ``follower_kg``, ``crank_gear_kg``, ``cam_gear_kg`` (discs of the pitch
        diameter less the bore, :func:`balancecam.flywheel.gear_blank`, steel),
        ``camshaft_kg`` (solid, the cam bore's diameter), ``housing_kg`` and
        ``total_kg``.
    """
    m = problem.mechanism
    g, h = m.gears, m.housing
    cam_bore = h.cam_gear_bore_m or m.cam.bore_diameter_m
    parts = {"follower_kg": follower_mass_of(m).mass_kg,
             "crank_gear_kg": fw.gear_blank(g.module_m, g.crank_teeth, g.face_width_m, h.crank_gear_bore_m)["mass_kg"],
             "cam_gear_kg": fw.gear_blank(g.module_m, g.cam_teeth, g.face_width_m, cam_bore)["mass_kg"],
             "camshaft_kg": fw.shaft_mass(m.cam.bore_diameter_m, h.camshaft_length_m),
             "housing_kg": h.mass_kg}
    parts["total_kg"] = float(sum(parts.values()))
    return parts


def mechanism_mass(problem, mech, plate: dict | None = None) -> dict:
    """The mechanism's mass summed from its parts [kg].

    Parameters
    ----------
    problem : balancecam.problem.Problem
    mech : balancecam.design.Mechanism
    plate : dict, optional
        :func:`balancecam.design.plate_of` of ``mech`` (computed when not given).

    Returns
    -------
    dict
        ``spring_kg`` (the whole spring, end coils included: ρ π² d² D N_t / 4,
        Shigley Eq. 10-26), ``plate_kg`` (the cut plate from its outline, bore
        and keyway removed), the parts of :func:`fixed_parts_mass` and ``total_kg``.
    """
    s = mech.spring
    spring = float(sp.wire_mass(s.wire_diameter_m, s.mean_diameter_m, s.total_coils, s.material_data.density_kg_m3))
    plate = plate_of(mech) if plate is None else plate
    parts = {"spring_kg": spring, "plate_kg": float(plate["mass_kg"])}
    fixed = fixed_parts_mass(problem)
    parts.update({k: v for k, v in fixed.items() if k != "total_kg"})
    parts["total_kg"] = float(sum(parts.values()))
    return parts


def friction_by_speed(mech, theta_rad, speeds_rpm, gear_ratio) -> list[dict]:
    """The guide friction loss per cycle and its power at constant crank speeds.

    Parameters
    ----------
    mech : balancecam.design.Mechanism
    theta_rad : ndarray
        Uniform crank grid over one cycle [rad].
    speeds_rpm : sequence of float
        Crank speeds [rpm].
    gear_ratio : float
        Crank turns per cycle [-].

    Returns
    -------
    list of dict
        ``speed_rpm``, ``friction_loss_J_per_cycle`` = ∮ T_mech dθ at that
        constant speed (the spring and the follower's inertia return what they
        take over a cycle, so the cycle work is the friction loss), and
        ``friction_power_W`` (:func:`balancecam.flywheel.friction_power`).
    """
    th = np.asarray(theta_rad, dtype=float)
    h = float(th[1] - th[0])
    rows = []
    for rpm in speeds_rpm:
        w = float(rpm) / RPM
        loss = float(h * np.sum(mech.torque(th, np.full(th.size, w))))
        rows.append({"speed_rpm": float(rpm), "friction_loss_J_per_cycle": loss,
                     "friction_power_W": float(fw.friction_power(loss, w, gear_ratio))})
    return rows


def _goal_targets(problem):
    """(objective, σ target [rad/s], δ target [-]) of ``design.targets`` (None, inf, inf without a design)."""
    t = problem.design.targets if problem.design is not None else None
    if t is None:
        return None, math.inf, math.inf
    return t.objective, t.max_velocity_std_rad_s, t.speed_fluctuation_limit


def _transients(problem, cycle, mech, engine_I, design_dI, equivalent_dI) -> dict:
    """Acceleration and load-step runs of the stock engine, the design and the equivalent flywheel."""
    cfg = problem.flywheel.transients
    stride = cfg.grid_step_deg / math.degrees(cycle.step_rad)
    stride = max(int(round(stride)), 1) if abs(stride - round(stride)) < 1e-9 else 1
    th = cycle.theta_rad[::stride]
    T0, T1, T2 = (c[::stride] for c in cycle.torque_coefficients())
    wbar = cycle.omega_nominal_rad_s
    top = problem.design.constraints.max_speed_rpm if problem.design is not None else 0.0
    w_gov = (cfg.governed_speed_rpm or top or 2.0 * cycle.speed_rpm) / RPM
    c0, c1, c2, fit_err = tr.speed_polynomial(mech.torque, th, np.linspace(0.5 * wbar, 1.2 * max(w_gov, wbar), 6))
    cases = (("stock", "engine alone (no mechanism)", engine_I, (T0, T1, T2)),
             ("mechanism", "with the mechanism" + (" and its flywheel change" if design_dI else ""),
              engine_I + design_dI + crank_added_inertia(mech), (T0 - c0, T1 - c1, T2 - c2)),
             ("equivalent_flywheel", "engine with the equivalent flywheel", engine_I + equivalent_dI, (T0, T1, T2)))
    runs = {}
    for key, label, inertia, co in cases:
        per = periodic_speed(th, lambda t, w, co=co: co[0] + co[1] * w + co[2] * w * w, inertia, wbar)
        acc = tr.acceleration(th, co, inertia, per.omega_rad_s, per.load_torque_Nm, cfg.torque_surplus_Nm, w_gov,
                              max_time_s=cfg.max_time_s)
        step = tr.load_step(th, co, inertia, per.omega_rad_s, per.load_torque_Nm, cfg.load_step_Nm,
                            cfg.governor_gain_Nm_s, cfg.governor_lag_s, cfg.duration_s)
        runs[key] = {"label": label, "inertia_kg_m2": float(inertia), "acceleration_time_s": acc["time_s"],
                     "acceleration_stalled": acc["stalled"], "load_step_dip_rad_s": step["dip_rad_s"],
                     "load_step_min_speed_rad_s": step["min_speed_rad_s"],
                     "load_step_final_speed_rad_s": step["final_mean_rad_s"], "load_step_stalled": step["stalled"],
                     "series": {"acceleration_time_s": acc["time_s_series"].tolist(),
                                "acceleration_mean_speed_rad_s": acc["mean_speed_rad_s"].tolist(),
                                "load_step_time_s": step["time_s_series"].tolist(),
                                "load_step_mean_speed_rad_s": step["mean_speed_rad_s"].tolist(),
                                "load_step_min_speed_rad_s": step["min_speed_series_rad_s"].tolist()}}
    return {"operating_speed_rpm": cycle.speed_rpm, "governed_speed_rpm": w_gov * RPM,
            "torque_surplus_Nm": cfg.torque_surplus_Nm, "load_step_Nm": cfg.load_step_Nm,
            "governor_gain_Nm_s": cfg.governor_gain_Nm_s, "governor_lag_s": cfg.governor_lag_s,
            "governor_droop_rad_s": cfg.load_step_Nm / cfg.governor_gain_Nm_s, "grid_step_deg": math.degrees(th[1]),
            "mechanism_torque_fit_error_Nm": fit_err, "runs": runs}


#: Below this share of the engine's energy swing the spring's swing makes the mechanism "small for this engine":
#: a cam that stores a share Z of the surplus can take out roughly that share of the speed swing at best (the
#: shipped designs: generator 0.16 of the swing -> 0.82 x stock, diesel 0.06 -> 0.94 x, gx120_optimal 0.73 -> 0.31 x;
#: a rough guide, not a bound: gx120_construction stores 0.43 and reaches 0.52 x).
SMALL_MECHANISM_ENERGY_RATIO = 0.5


def energy_swings(th, engine, engine_I: float, omega_mean: float, spring_swing_J: float) -> dict:
    """The spring's stored-energy swing against the engine's, the measure of whether a mechanism is big enough.

    Parameters
    ----------
    th : ndarray
        Crank grid over one cycle [rad].
    engine : callable
        ``engine(theta, omega) -> torque`` [N m] of the engine alone.
    engine_I : float
        The engine's rotating inertia [kg m²].
    omega_mean : float
        Governed mean speed [rad/s].
    spring_swing_J : float
        The spring's stored-energy swing over the cycle [J] (``design.json["spring"]["stored_energy_swing_J"]``).

    Returns
    -------
    dict
        ``engine_energy_swing_J`` (½ I (ω_max² − ω_min²) of the engine alone in periodic steady state, the
        surplus work it stores in and draws from its flywheel each cycle), ``spring_energy_swing_J``,
        ``ratio`` and ``small_for_engine`` (ratio below :data:`SMALL_MECHANISM_ENERGY_RATIO`).
    """
    w = periodic_speed(th, engine, engine_I, omega_mean).omega_rad_s
    e = 0.5 * engine_I * float(np.max(w) ** 2 - np.min(w) ** 2)
    ratio = float(spring_swing_J) / e if e > 0 else math.inf
    return {"engine_energy_swing_J": e, "spring_energy_swing_J": float(spring_swing_J), "ratio": ratio,
            "small_for_engine": bool(ratio < SMALL_MECHANISM_ENERGY_RATIO)}


def _energy_sentence(en: dict) -> str:
    text = (f" The spring's stored energy swings {en['spring_energy_swing_J']:.1f} J a cycle against the engine's "
            f"{en['engine_energy_swing_J']:.1f} J ({100 * en['ratio']:.0f} %)")
    if en["small_for_engine"]:
        return text + (": the mechanism is small for this engine, and can take out roughly that share of the "
                       "speed swing at best.")
    return text + "."


def flywheel_record(problem, mech, ev, cycle, *, design_flywheel_kg_m2: float = 0.0, transients: bool = True) -> dict:
    """The ``flywheel`` section of a design record: the design against the flywheel it replaces.

    Parameters
    ----------
    problem : balancecam.problem.Problem
        Its ``[flywheel]``, ``[mechanism]`` and ``[design.targets]``.
    mech : balancecam.design.Mechanism
    ev : balancecam.design.Evaluation
        The design's checking simulation (its residual is the level matched).
    cycle : balancecam.engine.model.EngineCycle
        The engine the design was checked on, any flywheel change of the design
        (``design.variables.flywheel_inertia_kg_m2``) included.
    design_flywheel_kg_m2 : float
        That flywheel change [kg m²] (0: the engine's own flywheel).
    transients : bool
        Run the transients (about 0.5 s).

    Returns
    -------
    dict
        See :mod:`balancecam.flywheel_study`; every number carries its unit in its key.
    """
    f = problem.flywheel
    geo = flywheel_radius(problem)
    r = geo["radius_m"]
    th, wbar, g = cycle.theta_rad, cycle.omega_nominal_rad_s, cycle.gear_ratio
    design_dI = float(design_flywheel_kg_m2)
    engine_I = cycle.inertia_kg_m2 - design_dI
    engine = lambda t, w: cycle.torque(w)  # noqa: E731 - the stock case: the engine torque alone
    residual = float(ev.metrics["residual_velocity_std_rad_s"])
    stock_std = fw.speed_std(th, engine, engine_I, wbar)
    plate = plate_of(mech)
    mass = mechanism_mass(problem, mech, plate)
    mech_I = float(crank_added_inertia(mech, plate))
    speeds = [s["speed_rpm"] for s in (ev.metrics.get("elements") or {}).get("speeds", [])] or [cycle.speed_rpm]
    friction = friction_by_speed(mech, th, speeds, g)
    op_loss = float(ev.metrics["friction_loss_J_per_cycle"])
    design_dm = float(flywheel_mass_factor(problem) * design_dI)
    total_mass = mass["total_kg"] + design_dm
    total_I = mech_I + design_dI
    top_p = max(friction, key=lambda row: row["speed_rpm"])
    op_p = float(fw.friction_power(op_loss, wbar, g))
    out = {"engine_inertia_kg_m2": engine_I, "engine_flywheel_kg_m2": own_flywheel_inertia(problem),
           "stock_velocity_std_rad_s": stock_std, "residual_velocity_std_rad_s": residual, "equivalent": None,
           "mechanism": {"parts_kg": mass, "mass_kg": mass["total_kg"], "added_inertia_kg_m2": mech_I,
                         "friction_loss_J_per_cycle": op_loss, "friction_power_W": op_p, "by_speed": friction},
           "design_flywheel": {"added_inertia_kg_m2": design_dI, "mass_kg": design_dm, "shape": f.shape},
           "total_added_mass_kg": total_mass, "total_added_inertia_kg_m2": total_I,
           "lighter": None, "mass_difference_kg": None,
           "energy": energy_swings(th, engine, engine_I, wbar, ev.spring["stored_energy_swing_J"])}
    try:
        dI = fw.equivalent_inertia(th, engine, engine_I, wbar, residual)
    except ValueError as exc:   # a design no smoother than what removing half the inertia gives
        out["verdict"] = (f"No flywheel compares: {exc}. The design ({residual:.3g} rad/s) does not smooth the "
                          f"engine alone ({stock_std:.3g} rad/s)." + _energy_sentence(out["energy"]))
        out["target"] = _target_comparison(problem, cycle, ev, engine_I, engine, out)
        return out
    own = out["engine_flywheel_kg_m2"]
    hoop = float(fw.rim_hoop_stress(geo["density_kg_m3"], r, geo["check_speed_rad_s"]))
    equivalent = {
        "added_inertia_kg_m2": dI,
        "closed_form_added_inertia_kg_m2": fw.small_fluctuation_inertia(stock_std, engine_I, residual),
        "flywheel_scale": (own + dI) / own if own > 0 else None,
        "radius_m": r, "rim_mass_kg": float(fw.rim_mass(dI, r)), "disc_mass_kg": float(fw.disc_mass(dI, r)),
        "material": geo["material"], "density_kg_m3": geo["density_kg_m3"],
        "hoop_stress_Pa": hoop, "allowable_stress_Pa": geo["allowable_Pa"], "hoop_stress_ok": hoop <= geo["allowable_Pa"],
        "burst_radius_m": geo["burst_radius_m"], "top_speed_rpm": geo["top_speed_rpm"],
        "overspeed_factor": f.overspeed_factor, "overspeed_source": fw.OVERSPEED_SOURCE,
        "fits_envelope": dI <= fw.envelope_inertia(geo["density_kg_m3"], r, f.max_width_m),
        "max_width_m": f.max_width_m}
    rim = equivalent["rim_mass_kg"]
    lighter = "mechanism" if total_mass < rim else "flywheel"
    what = "the mechanism" + (f" with its flywheel change ({design_dI:+.4g} kg m², {design_dm:+.3g} kg)" if design_dI else "")
    verdict = (f"{'The mechanism' if lighter == 'mechanism' else 'The equivalent flywheel'} is lighter by "
               f"{abs(rim - total_mass):.2f} kg: {what} weighs {total_mass:.2f} kg and adds {total_I:.3g} kg m² at the "
               f"crank, with {op_p:.0f} W of friction at {cycle.speed_rpm:g} rpm and {top_p['friction_power_W']:.0f} W "
               f"at {top_p['speed_rpm']:g} rpm; the equivalent flywheel, a {geo['material']} rim at "
               f"{1e3 * r:.0f} mm, weighs {rim:.2f} kg ({equivalent['disc_mass_kg']:.2f} kg as a disc) and adds "
               f"{dI:.3g} kg m² ({dI / total_I:.0f} x the mechanism's) with no friction."
               + _energy_sentence(out["energy"]))
    out.update(equivalent=equivalent, lighter=lighter, mass_difference_kg=rim - total_mass, verdict=verdict)
    out["target"] = _target_comparison(problem, cycle, ev, engine_I, engine, out)
    if transients:
        out["transients"] = _transients(problem, cycle, mech, engine_I, design_dI, dI)
    return out


def _target_comparison(problem, cycle, ev, engine_I, engine, rec) -> dict | None:
    """The flywheel alone held to the design's target, against the design (``design.targets``)."""
    objective, std_t, delta_t = _goal_targets(problem)
    if objective is None or (not math.isfinite(std_t) and not math.isfinite(delta_t)):
        return None
    th, wbar = cycle.theta_rad, cycle.omega_nominal_rad_s
    need = []
    try:
        if math.isfinite(std_t):
            need.append(fw.equivalent_inertia(th, engine, engine_I, wbar, std_t))
        if math.isfinite(delta_t):
            need.append(fw.equivalent_inertia(th, engine, engine_I, wbar, delta_t, statistic="fluctuation"))
    except ValueError as exc:
        return {"objective": objective, "winner": None, "verdict": f"The flywheel alone cannot be held to the target: {exc}."}
    dI = max(need)
    fly = {"added_mass": float(flywheel_mass_factor(problem) * dI), "added_inertia": dI, "friction_power": 0.0,
           "speed": float(flywheel_mass_factor(problem) * dI)}
    unit = {"added_mass": "kg", "added_inertia": "kg m²", "friction_power": "W", "speed": "kg"}[objective]
    key = objective if objective != "speed" else "added_mass"
    mine = {"added_mass": rec["total_added_mass_kg"], "added_inertia": rec["total_added_inertia_kg_m2"],
            "friction_power": rec["mechanism"]["friction_power_W"]}[key]
    res = float(ev.metrics["residual_velocity_std_rad_s"])
    dl = float(ev.metrics.get("residual_speed_fluctuation_coefficient", math.nan))
    met = (res <= std_t * (1 + 1e-9)) and (not math.isfinite(delta_t) or dl <= delta_t * (1 + 1e-9))
    winner = "mechanism" if mine <= fly[key] else "flywheel"
    what = "mechanism" + (" + flywheel" if rec["design_flywheel"]["added_inertia_kg_m2"] else "")
    text = (f"Held to {'σ ≤ ' + format(std_t, '.4g') + ' rad/s' if math.isfinite(std_t) else ''}"
            f"{' and ' if math.isfinite(std_t) and math.isfinite(delta_t) else ''}"
            f"{'δ ≤ ' + format(delta_t, '.4g') if math.isfinite(delta_t) else ''}: "
            f"the {what} design costs {mine:.4g} {unit}, the flywheel alone ({dI:.4g} kg m²) {fly[key]:.4g} {unit}; ")
    text += (f"the {what} design wins by {fly[key] - mine:.4g} {unit}." if winner == "mechanism" else
             f"the flywheel alone wins by {mine - fly[key]:.4g} {unit}: the mechanism is not worth building for this "
             f"target.")
    if not met:
        text += " The design misses the target at the verification step."
    return {"objective": key, "unit": unit, "max_velocity_std_rad_s": std_t if math.isfinite(std_t) else None,
            "max_speed_fluctuation": delta_t if math.isfinite(delta_t) else None,
            "design_value": mine, "flywheel_only_added_inertia_kg_m2": dI, "flywheel_only_value": fly[key],
            "winner": winner, "margin": abs(fly[key] - mine), "target_met": met,
            "residual_speed_fluctuation": dl, "verdict": text}


def plot_transients(out: Path, record: dict) -> list[str]:
    """``flywheel_transients.png``: acceleration to the governed speed and the load-step response.

    Drawn from ``record["flywheel"]["transients"]`` alone (nothing is simulated here).
    """
    tr_rec = (record.get("flywheel") or {}).get("transients")
    if not tr_rec:
        return []
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    colors = {"stock": "0.4", "mechanism": "C3", "equivalent_flywheel": "C0"}
    for key, run in tr_rec["runs"].items():
        s = run["series"]
        t_acc = run["acceleration_time_s"]
        a1.plot(s["acceleration_time_s"], np.asarray(s["acceleration_mean_speed_rad_s"]) * RPM, color=colors.get(key),
                label=f"{run['label']}: {'n/a' if t_acc is None else format(t_acc, '.2f') + ' s'}")
        a2.plot(s["load_step_time_s"], np.asarray(s["load_step_mean_speed_rad_s"]) * RPM, color=colors.get(key),
                label=f"{run['label']}: dip {run['load_step_dip_rad_s'] * RPM:.0f} rpm")
        a2.plot(s["load_step_time_s"], np.asarray(s["load_step_min_speed_rad_s"]) * RPM, color=colors.get(key),
                ls=":", lw=0.8)
    a1.axhline(tr_rec["governed_speed_rpm"], color="k", ls="--", lw=0.8)
    a1.set_title(f"time to {tr_rec['governed_speed_rpm']:.0f} rpm, +{tr_rec['torque_surplus_Nm']:g} N m")
    a2.set_title(f"load step +{tr_rec['load_step_Nm']:g} N m, governor K {tr_rec['governor_gain_Nm_s']:g} N m s, "
                 f"τ {tr_rec['governor_lag_s']:g} s")
    for ax in (a1, a2):
        ax.set_xlabel("time [s]")
        ax.set_ylabel("cycle-mean crank speed [rpm]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    a2.text(0.99, 0.02, "dotted: lowest speed within each cycle", transform=a2.transAxes, ha="right", fontsize=7)
    fig.tight_layout()
    fig.savefig(Path(out) / "flywheel_transients.png", dpi=100)
    plt.close(fig)
    return ["flywheel_transients.png"]
