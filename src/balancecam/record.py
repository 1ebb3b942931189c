"""Writing a design folder: design.json, profile.csv, velocity.csv, cut files, plots.

The same format is written by ``design-seed``, ``solve`` and each ``pareto``
point, and read back by ``export``, ``evaluate`` and ``report``. ``design.json``
is written by :func:`write_record` only and read by :func:`read_design_json`
only; it carries :data:`SCHEMA_VERSION`, and a record of an earlier layout is
brought to the current one by :func:`migrate` as it is read, so the readers
know one layout.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from . import __version__
from . import spring as sp
from ._plotting import pyplot
from .asbuilt import CSV_COLUMNS, ENGINE_COLUMN
from .design import follower_mass_of
from .elements.tolerances import get_process
from .errors import UserError
from .export import export_cam
from .export_writers import write_cam_png
from .flywheel_study import plot_transients
from .output import write_csv, write_json, write_rows_csv
from .problem import load_problem

VELOCITY_COLUMNS = ("crank_angle_deg", "engine_torque_Nm", "mechanism_torque_Nm", "omega_stock_rad_s",
                    "omega_balanced_rad_s")


#: design.json's layout. 1: the records written before the layout was versioned (no ``schema_version``
#: key; a conflict could be a bare slack, a capping bound could name no key, the problem's summary was
#: only in its file); 2: ``schema_version``, ``problem_summary``, conflicts as objects, every capping
#: bound with its key.
SCHEMA_VERSION = 2


def record_header(problem, *, status: str, kind: str) -> dict:
    """The keys every design record starts with: the problem, its summary, status, kind and the versions."""
    return {"problem": problem.name, "problem_file": str(problem.path) if problem.path else None,
            "problem_summary": problem_summary(problem), "status": status, "kind": kind,
            "balancecam_version": __version__, "schema_version": SCHEMA_VERSION}


def write_record(folder: Path, record: dict) -> None:
    """``folder/design.json`` (the one writer of the file; its layout is :data:`SCHEMA_VERSION`'s).

    Raises
    ------
    ValueError
        A record not started by :func:`record_header` (no or another ``schema_version``): a reader
        would take it for an older layout.
    """
    if record.get("schema_version") != SCHEMA_VERSION:
        raise ValueError(f"design record without schema_version {SCHEMA_VERSION} (build it on record_header)")
    write_json(Path(folder) / "design.json", record)


def design_record(problem, mech, ev, *, status, kind, solver=None, lower_bound=None, verification=None,
                  extra=None) -> dict:
    """The ``design.json`` content for one evaluated mechanism.

    Parameters
    ----------
    problem : balancecam.problem.Problem
    mech : balancecam.design.Mechanism
    ev : balancecam.design.Evaluation
        The checking simulation (its metrics are the reported ones).
    status : str
        ``optimal`` | ``infeasible`` | ``failed`` | ``evaluated``.
    kind : str
        What produced the design (``thesis-construction``, ``nlp`` ...).
    solver : dict, optional
        ``name, status, iterations, seconds`` and anything else of the solver.
    lower_bound : float, optional
        Convex lower bound on the residual speed std [rad/s].
    verification : dict, optional
        The NLP's own figures next to the re-simulation's.
    """
    m = ev.metrics
    metrics = {
        "stock_velocity_std_rad_s": m["stock_velocity_std_rad_s"],
        "residual_velocity_std_rad_s": m["residual_velocity_std_rad_s"],
        "stock_velocity_amplitude_rad_s": m["stock_velocity_amplitude_rad_s"],
        "residual_velocity_amplitude_rad_s": m["residual_velocity_amplitude_rad_s"],
        "stock_torque_std_Nm": m["stock_torque_std_Nm"],
        "residual_torque_std_Nm": m["residual_torque_std_Nm"],
        "stock_torque_amplitude_Nm": m["stock_torque_amplitude_Nm"],
        "residual_torque_amplitude_Nm": m["residual_torque_amplitude_Nm"],
        "friction_loss_J_per_cycle": m["friction_loss_J_per_cycle"],
        "lower_bound_velocity_std_rad_s": lower_bound,
        "verification_velocity_std_rad_s": m["residual_velocity_std_rad_s"],
        "bare_engine_velocity_std_rad_s": m["bare_velocity_std_rad_s"],
        "residual_to_stock_ratio": m["residual_velocity_std_rad_s"] / m["stock_velocity_std_rad_s"],
        "mechanism_cycle_work_J": m["mechanism_cycle_work_J"],
        "stalled": m["stalled"],
    }
    eng = problem.engine
    record = {
        **record_header(problem, status=status, kind=kind),
        "metrics": metrics,
        "spring": ev.spring,
        "cam": {**ev.cam, "bore_diameter_m": problem.mechanism.cam.bore_diameter_m,
                "keyway_width_m": problem.mechanism.cam.keyway_width_m,
                "keyway_depth_m": problem.mechanism.cam.keyway_depth_m,
                "plate_chamfer_m": problem.mechanism.cam.plate_chamfer_m, **hub_holes_record(mech.hardware.hub_holes),
                **hub_dowels_record(mech.hardware.hub_dowels),
                **follower_record(problem.mechanism)},
        "engine": {"speed_rpm": eng.speed_rpm, "inertia_kg_m2": ev.metrics.get("engine_inertia_kg_m2"),
                   "torque_source": eng.source, "cycle": eng.cycle,
                   "torque_csv": getattr(eng, "torque_csv", None) if eng.source == "csv" else None},
        "constraints": ev.constraints,
        "elements": ev.metrics.get("elements"),
        "all_constraints_satisfied": all(c["satisfied"] for c in ev.constraints.values()),
        "solver": solver,
        "verification": verification,
    }
    if extra:
        record.update(extra)
    return record


#: The design variables the report lists as free (when the problem leaves them free).
SUMMARY_VARIABLES = ("smoothing_window_deg", "wire_diameter_m", "mean_diameter_m", "active_coils", "free_length_m",
                     "preload_N", "base_radius_m")


def problem_summary(problem) -> dict:
    """What the report says of the problem, in the record, so that a design folder stands without its problem file.

    ``description``; with ``[mechanism]`` the ``follower`` (``mass_from``, ``mass_kg``, guide spacing and
    overhang [m], the two friction coefficients); with ``[design]`` the ``free_variables`` of
    :data:`SUMMARY_VARIABLES` and the ``lift_nodes``.
    """
    out = {"description": problem.description}
    if problem.mechanism is not None:
        f = problem.mechanism.follower
        out["follower"] = {"mass_from": f.mass_from, "mass_kg": f.mass_kg, "guide_spacing_m": f.guide_spacing_m,
                           "guide_overhang_m": f.guide_overhang_m, "friction_bushing": f.friction_bushing,
                           "friction_guide": f.friction_guide}
    if problem.design is not None:
        out["free_variables"] = [k for k in SUMMARY_VARIABLES if not getattr(problem.design.variables, k).fixed]
        out["lift_nodes"] = problem.design.lift.nodes
    return out


def follower_record(mech_cfg) -> dict:
    """Where the follower's mass came from, for ``design.json["cam"]`` (:func:`balancecam.design.follower_mass_of`)."""
    fm = follower_mass_of(mech_cfg)
    if fm.basis != "parts":
        return {"follower_mass_basis": "assumed (mechanism.follower.mass_kg)"}
    return {"follower_mass_basis": "its parts ([mechanism.follower.parts])", "follower_parts": fm.parts_kg,
            "follower_end_coils": fm.end_coils, "follower_parts_assumed": list(fm.assumed)}


def hub_holes_record(holes) -> dict:
    """The hub screws' clearance holes for ``design.json["cam"]`` (empty without screws); ``balancecam export``
    draws them again from these keys."""
    if holes is None:
        return {}
    return {"hub_screws": holes.count, "hub_screw_thread": holes.thread,
            "hub_screw_circle_radius_m": holes.circle_radius_m, "hub_hole_diameter_m": holes.diameter_m}


def hub_dowels_record(dowels) -> dict:
    """The hub dowels' holes for ``design.json["cam"]`` (empty without dowels); ``balancecam export`` draws them
    again from these keys."""
    if dowels is None:
        return {}
    return {"hub_dowels": dowels.count, "hub_dowel_diameter_m": dowels.diameter_m,
            "hub_dowel_circle_radius_m": dowels.circle_radius_m}


def velocity_table(ev) -> dict:
    return {"crank_angle_deg": np.degrees(ev.theta_rad), "engine_torque_Nm": ev.engine_torque_Nm,
            "mechanism_torque_Nm": ev.mechanism_torque_Nm, "omega_stock_rad_s": ev.omega_stock_rad_s,
            "omega_balanced_rad_s": ev.omega_balanced_rad_s}


def write_design(out: Path, problem, mech, ev, record: dict, *, plots: bool = True, cut_files: bool = True,
                 as_built_rows=None) -> list[str]:
    """Write one design folder's files into ``out`` (an existing folder).

    ``as_built_rows`` (the draws of :func:`balancecam.asbuilt.as_built`) adds ``as_built.csv`` and, with
    ``plots``, ``as_built.png``.

    Cut files (DXF, SVG) need a cam without undercut; when the geometry cannot
    be cut, they are skipped and ``record["export"]`` says why.
    """
    out = Path(out)
    files = []
    formats = ("csv", "spring") + (("dxf", "svg", "step", "pdf") if cut_files else ())
    spring = dict(record["spring"])
    cfg = problem.mechanism.cam
    try:
        res = export_cam(out, mech.lift, mech.base_radius_m, mech.roller_radius_m, mech.offset_m, mech.gear_ratio,
                         spring=spring, formats=formats, bore_diameter=cfg.bore_diameter_m,
                         keyway_width=cfg.keyway_width_m or None, keyway_depth=cfg.keyway_depth_m or None,
                         title=f"balancecam {problem.name}", plate=record.get("cam"),
                         source=str(problem.path) if problem.path else problem.name,
                         manufacture=cam_manufacture(problem), holes=mech.hardware.hole_circles)
        files += res["files"]
        record["export"] = {"files": res["files"], **{k: v for k, v in res.get("info", {}).items()
                                                       if isinstance(v, (int, float, str, bool))}}
    except UserError as exc:
        res = export_cam(out, mech.lift, mech.base_radius_m, mech.roller_radius_m, mech.offset_m, mech.gear_ratio,
                         spring=spring, formats=("csv", "spring"))
        files += res["files"]
        record["export"] = {"files": res["files"], "skipped": "dxf, svg, step, pdf", "reason": str(exc)}
    write_csv(out / "velocity.csv", velocity_table(ev))
    files.append("velocity.csv")
    if plots:
        files += plot_design(out, problem, mech, ev, drawing=res.get("cam_drawing"))
        files += plot_transients(out, record)
    if as_built_rows:
        files += write_as_built(out, record["as_built"], as_built_rows, plots=plots)
    if record.get("process_choice"):
        files += write_processes(out, record["process_choice"], plots=plots)
    record["files"] = sorted(set(files + ["design.json"]))
    write_record(out, record)
    return record["files"]


#: ``design.json["process_choice"]["rows"]`` and ``processes.csv``: one row per process of
#: ``design.tolerances.process_options`` (balancecam.api.choose_option).
PROCESS_COLUMNS = ("process", "relative_cost", "status", "residual_velocity_std_rad_s", "residual_to_stock_ratio",
                   "all_checks_pass_probability", "ci95_low", "ci95_high", "pass_measured_on", "least_passed",
                   "reliability_stopped", "backoff", "wire_diameter_m", "active_coils", "chosen", "seconds")


def write_processes(out: Path, choice: dict, *, plots: bool = True) -> list[str]:
    """``processes.csv`` (one row per cutting process the solve chose among) and ``processes.png``: each
    process's residual against its relative cost, with its as-built pass share."""
    out = Path(out)
    rows = [{c: ("" if r.get(c) is None else r.get(c)) for c in PROCESS_COLUMNS} for r in choice["rows"]]
    write_rows_csv(out / "processes.csv", rows, PROCESS_COLUMNS)
    files = ["processes.csv"]
    if not plots:
        return files
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.6))
    for r in choice["rows"]:
        if r["residual_velocity_std_rad_s"] is None:
            continue
        share = r["all_checks_pass_probability"]
        held = share is not None and share >= choice["reliability"]
        ax.plot(r["relative_cost"], r["residual_velocity_std_rad_s"], "o" if held else "x", ms=9 if r["chosen"] else 6,
                color="tab:green" if r["chosen"] else "tab:blue" if held else "tab:red")
        label = r["process"] + ("" if share is None else f"\n{100 * share:.1f} % pass as built")
        ax.annotate(label + (" (chosen)" if r["chosen"] else ""), (r["relative_cost"], r["residual_velocity_std_rad_s"]),
                    textcoords="offset points", xytext=(7, 4), fontsize=8)
    ax.set_xlabel("relative cost of cutting the cam (elements.tolerances.PROCESSES, assumed)")
    ax.set_ylabel("residual crank-speed std [rad/s]")
    rel = choice["reliability"]
    ax.set_title(f"cutting process, rule '{choice['rule']}'" + (f", each held to {100 * rel:g} % as built" if rel else ""))
    ax.margins(x=0.25, y=0.2)
    fig.tight_layout()
    fig.savefig(out / "processes.png", dpi=110)
    plt.close(fig)
    return files + ["processes.png"]


def cam_manufacture(problem) -> dict | None:
    """The drawing's process, profile tolerance and finish: the ``[design.tolerances]`` process the as-built
    check assumed (:data:`balancecam.elements.tolerances.PROCESSES`), or None without a ``[design]``."""
    if problem.design is None:
        return None
    tol = problem.design.tolerances
    proc = get_process(tol.process)
    return {"process": proc.key, "profile_tolerance_m": tol.profile_band_m or proc.profile_band_m,
            "finish_ra_m": proc.finish_ra_m,
            "note": "as the as-built check assumed (design.tolerances)"}


def write_as_built(out: Path, summary: dict, rows: list, *, plots: bool = True) -> list[str]:
    """``as_built.csv`` (one row per draw: its deviations, residual and failed checks) and ``as_built.png``.

    Parameters
    ----------
    out : pathlib.Path
    summary : dict
        ``design.json["as_built"]`` (:func:`balancecam.asbuilt.as_built`).
    rows : list of dict
        The draws (:data:`balancecam.asbuilt.CSV_COLUMNS`, and :data:`~balancecam.asbuilt.ENGINE_COLUMN` when the
        engine varied).
    plots : bool
    """
    out = Path(out)
    cols = CSV_COLUMNS + (ENGINE_COLUMN,) if rows and ENGINE_COLUMN in rows[0] else CSV_COLUMNS
    write_rows_csv(out / "as_built.csv", rows, cols)
    files = ["as_built.csv"]
    if plots:
        files.append(plot_as_built(out / "as_built.png", summary, rows))
    return files


def plot_as_built(path: Path, summary: dict, rows: list) -> str:
    """Histogram of the draws' residual speed std, and each check's pass probability with its 95 % interval."""
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.8), gridspec_kw={"width_ratios": [1, 1.3]})
    res = np.array([r["residual_velocity_std_rad_s"] for r in rows])
    ok = np.array([r["all_checks_pass"] for r in rows], bool)
    bins = np.linspace(res.min(), res.max(), 31) if res.max() > res.min() else 10
    a1.hist([res[ok], res[~ok]], bins=bins, stacked=True, color=["tab:green", "tab:red"],
            label=[f"pass every check ({ok.sum()})", f"fail one or more ({(~ok).sum()})"])
    a1.axvline(summary["nominal_residual_velocity_std_rad_s"], color="k", ls="--", label="as drawn")
    a1.set_xlabel("residual crank-speed std [rad/s]")
    a1.set_ylabel("draws")
    a1.set_title(f"{summary['draws']} as-built draws, {summary['process']} cam")
    a1.legend(fontsize=8)
    checks = sorted(summary["checks"].items(), key=lambda kv: kv[1]["pass_probability"])[:14]
    names = [n for n, _ in checks][::-1]
    p = np.array([c["pass_probability"] for _, c in checks][::-1])
    lo = np.array([c["ci95"][0] for _, c in checks][::-1])
    hi = np.array([c["ci95"][1] for _, c in checks][::-1])
    y = np.arange(len(names))
    a2.barh(y, 100 * p, color=["tab:green" if v >= 0.99 else "tab:orange" if v >= 0.9 else "tab:red" for v in p])
    a2.errorbar(100 * p, y, xerr=[100 * np.maximum(p - lo, 0.0), 100 * np.maximum(hi - p, 0.0)], fmt="none", ecolor="k",
                capsize=2, lw=0.8)
    a2.axvline(99.0, color="k", ls=":", lw=0.8)
    a2.set_yticks(y, names, fontsize=8)
    a2.set_xlim(0, 100)
    a2.set_xlabel("draws that pass [%] (95 % interval)")
    a2.set_title(f"every check: {100 * summary['all_checks_pass_probability']:.1f} % pass")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path).name


def plot_design(out: Path, problem, mech, ev, drawing=None) -> list[str]:
    """PNG plots: cam coloured by pressure angle (with bore, keyway and marks of ``drawing``), speed, torques."""
    plt = pyplot()

    files = []
    try:
        write_cam_png(out / "cam.png", mech.lift, mech.base_radius_m, mech.roller_radius_m, mech.offset_m,
                      mech.gear_ratio, drawing)
        files.append("cam.png")
    except (UserError, ValueError):
        pass
    deg = np.degrees(ev.theta_rad)
    m = ev.metrics
    speed = [(ev.omega_stock_rad_s, "0.4", f"stock (std {m['stock_velocity_std_rad_s']:.2f} rad/s)"),
             (ev.omega_balanced_rad_s, "C3", f"with mechanism (std {m['residual_velocity_std_rad_s']:.2f} rad/s)")]
    torque = [(ev.engine_torque_Nm, "0.4", "engine"),
              (ev.mechanism_torque_Nm, "C0", "mechanism (loads the crank)"),
              (ev.engine_torque_Nm - ev.mechanism_torque_Nm, "C3", "engine − mechanism")]
    for name, curves, ylabel, title in (("speed.png", speed, "crank speed [rad/s]", "crank speed over one cycle"),
                                        ("torque.png", torque, "torque [N m]", "torques")):
        fig, ax = plt.subplots(figsize=(8, 4))
        for y, color, label in curves:
            ax.plot(deg, y, color=color, label=label)
        ax.set_xlabel("crank angle [deg]")
        ax.set_ylabel(ylabel)
        ax.set_xlim(0, deg[-1] + deg[1])
        ax.grid(alpha=0.3)
        ax.legend()
        ax.set_title(f"{problem.name}: {title}")
        fig.tight_layout()
        fig.savefig(out / name, dpi=120)
        plt.close(fig)
        files.append(name)
    return files


# ---------------------------------------------------------------------------
# reading a design folder back (export, evaluate, report)
# ---------------------------------------------------------------------------

MAX_DESIGN_JSON_BYTES = 50 << 20
_NUMERIC_SUFFIXES = ("_m", "_N", "_deg", "_N_per_m", "_Pa", "_kg", "_Hz", "_J", "_kg_m2", "_coils", "gear_ratio")
_POSITIVE = {"cam": ("gear_ratio", "base_radius_m", "roller_radius_m"),
             "spring": ("wire_diameter_m", "mean_diameter_m", "active_coils", "free_length_m", "rate_N_per_m")}
MAX_LENGTH_M = 1.0
"""A cam or spring length above this [m] in design.json is taken for a unit error."""


def _reject_constant(name):
    raise ValueError(f"{name} is not a number JSON allows")


def read_design_json(folder) -> dict:
    """``design.json`` of a design folder, checked before anything is computed from it.

    Checks: a UTF-8 JSON object (no NaN/Infinity literals) of at most
    :data:`MAX_DESIGN_JSON_BYTES` (read no further), ``cam`` and ``spring``
    (when present) objects whose size keys (``*_m``, ``*_N``, ``*_deg``, ...)
    are finite numbers or null, the radii, gear ratio and spring sizes
    positive and no length above :data:`MAX_LENGTH_M`; a spring whose wire is
    thinner than its mean diameter, and whose recorded Eq. 47 rate still is
    that of its wire, coils and material (:func:`_check_spring`: an edited wire
    leaves every spring figure stale).

    Raises
    ------
    UserError
        One line naming the file and the key.
    """
    path = Path(folder) / "design.json"
    if not path.is_file():
        raise UserError(f"{folder}: no design.json (a folder written by balancecam solve, design-seed or pareto)")
    with open(path, "rb") as fh:
        raw = fh.read(MAX_DESIGN_JSON_BYTES + 1)
    if len(raw) > MAX_DESIGN_JSON_BYTES:
        raise UserError(f"{path}: more than {MAX_DESIGN_JSON_BYTES} bytes, more than a design.json can be")
    try:
        record = json.loads(raw.decode("utf-8-sig"), parse_constant=_reject_constant)
    except UnicodeDecodeError:
        raise UserError(f"{path}: not UTF-8 text (a binary file?)") from None
    except (json.JSONDecodeError, ValueError, RecursionError) as exc:
        raise UserError(f"{path}: not valid JSON ({' '.join(str(exc).split())[:120]})") from None
    if not isinstance(record, dict):
        raise UserError(f"{path}: must hold a JSON object with \"cam\" and \"spring\" sections, "
                        f"not a {type(record).__name__}")
    record = migrate(record, path)
    for name in ("conflicts", "variables_at_bounds"):
        sec = record.get(name)
        if sec is None:
            continue
        if not isinstance(sec, dict):
            raise UserError(f"{path}: {name}: must be an object, not a {type(sec).__name__}")
        for key, item in sec.items():
            if not isinstance(item, dict):
                raise UserError(f"{path}: {name}.{key}: must be an object, not a {type(item).__name__}")
            if name == "variables_at_bounds" and not isinstance(item.get("key"), str):
                raise UserError(f"{path}: variables_at_bounds.{key}.key: missing (the problem key of the bound)")
    for name in ("cam", "spring"):
        if name not in record or record[name] is None:
            continue
        sec = record[name]
        if not isinstance(sec, dict):
            raise UserError(f"{path}: {name}: must be an object, not a {type(sec).__name__}")
        for key, v in sec.items():
            if key.endswith(_NUMERIC_SUFFIXES) and v is not None and \
                    (isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v)):
                raise UserError(f"{path}: {name}.{key}: {v!r} is not a finite number")
        for key in _POSITIVE[name]:
            v = sec.get(key)
            if v is not None and not v > 0:
                raise UserError(f"{path}: {name}.{key}: must be > 0, got {v!r}")
        for key, v in sec.items():
            if key.endswith("_m") and not key.endswith("_per_m") and isinstance(v, (int, float)) \
                    and abs(v) > MAX_LENGTH_M:
                raise UserError(f"{path}: {name}.{key}: {v:g} m is more than {MAX_LENGTH_M:g} m; "
                                f"values in design.json are in metres")
    for name in ("variables", "metrics", "constraints"):
        if record.get(name) is not None and not isinstance(record[name], dict):
            raise UserError(f"{path}: {name}: must be an object, not a {type(record[name]).__name__}")
    _check_spring(record.get("spring"), path)
    nodes = (record.get("variables") or {}).get("lift_nodes_m")
    if nodes is not None:
        if not isinstance(nodes, list) or not 4 <= len(nodes) <= 100_000 or \
                any(isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) for v in nodes):
            raise UserError(f"{path}: variables.lift_nodes_m: must be a list of 4 to 100000 finite numbers")
        if max(abs(v) for v in nodes) > 0.5:
            raise UserError(f"{path}: variables.lift_nodes_m: a lift above 0.5 m; values are in metres")
    return record


def migrate(record: dict, path) -> dict:
    """``record`` in the layout of :data:`SCHEMA_VERSION`, from the layout its ``schema_version`` names.

    Version 1 (no ``schema_version``) to 2: a conflict that is a bare number is the relaxed NLP's slack
    (``{"slack": value}``); a capping bound without its key is held by the variable's own bound
    (``design.variables.<name>.<lower|upper>``); the ``problem_summary`` is read from the problem file
    where that can still be read (else the record has none, and the report leaves those rows out).

    Raises
    ------
    UserError
        A ``schema_version`` that is not a whole number from 1, or one newer than this balancecam reads.
    """
    version = record.get("schema_version", 1)
    if isinstance(version, bool) or not isinstance(version, int) or version < 1:
        raise UserError(f"{path}: schema_version: {repr(version)[:40]} must be a whole number from 1 to "
                        f"{SCHEMA_VERSION}")
    if version > SCHEMA_VERSION:
        raise UserError(f"{path}: schema_version {version} is newer than this balancecam ({__version__}) reads "
                        f"(up to {SCHEMA_VERSION}); write the folder again with this version, or update balancecam")
    if version == SCHEMA_VERSION:
        return record
    record = dict(record)
    conflicts = record.get("conflicts")
    if isinstance(conflicts, dict):
        record["conflicts"] = {g: item if isinstance(item, dict) else {"slack": item} for g, item in conflicts.items()}
    capped = record.get("variables_at_bounds")
    if isinstance(capped, dict):
        record["variables_at_bounds"] = {
            k: {**v, "key": v.get("key") or f"design.variables.{k}.{'lower' if v.get('at') == 'lower' else 'upper'}"}
            if isinstance(v, dict) else v for k, v in capped.items()}
    if record.get("problem_summary") is None:
        summary = _summary_from_file(record.get("problem_file"))
        if summary is not None:
            record["problem_summary"] = summary
    record["schema_version"] = SCHEMA_VERSION
    return record


def _summary_from_file(path) -> dict | None:
    """The problem summary of a version-1 record, from its problem file (None: gone or unreadable)."""
    if not isinstance(path, str) or not path or not Path(path).is_file():
        return None
    try:
        return problem_summary(load_problem(path))
    except (UserError, OSError):   # gone, unreadable or no longer valid: the report leaves the rows out
        return None


RATE_RTOL = 1e-6
"""Relative difference above which a recorded Eq. 47 rate is not that of the recorded spring sizes."""


def _check_spring(spring: dict | None, path) -> None:
    """Refuse a spring section that cannot be a spring or whose figures no longer belong to its sizes.

    d must be below D (spring index C = D/d > 1; the record's index checks
    were computed for other sizes otherwise). ``rate_from_geometry_N_per_m``
    is Eq. 47, k = G d⁴ / (8 D³ N_a) with the material's G, at the time the
    record was written; a wire diameter, mean diameter or coil count edited
    since gives another k, and every rate, stress and check of the record
    (and ``spring.txt``) would describe the old spring.
    """
    if not isinstance(spring, dict):
        return
    d, D, na = (spring.get(k) for k in ("wire_diameter_m", "mean_diameter_m", "active_coils"))
    if isinstance(d, (int, float)) and isinstance(D, (int, float)) and not D > d:
        raise UserError(f"{path}: spring.wire_diameter_m {d:g} must be below mean_diameter_m {D:g} "
                        f"(spring index D/d above 1); the spring section was edited or is not a spring")
    k = spring.get("rate_from_geometry_N_per_m")
    mat = sp.MATERIALS.get(spring.get("material")) if isinstance(spring.get("material"), str) else None
    if mat is None or not all(isinstance(v, (int, float)) and v > 0 for v in (d, D, na, k)):
        return
    k47 = float(sp.rate(d, D, na, mat.shear_modulus_Pa))
    if not math.isclose(k, k47, rel_tol=RATE_RTOL):
        raise UserError(f"{path}: spring.rate_from_geometry_N_per_m {k:.6g} N/m is not Eq. 47's {k47:.6g} N/m for "
                        f"its wire_diameter_m, mean_diameter_m, active_coils and {mat.key}: the sizes were edited "
                        f"after the design was computed, so its rates, stresses and checks are stale; run solve or "
                        f"design-seed again")


#: Record statuses of a design folder (``design.json["status"]``).
STATUSES = ("optimal", "evaluated", "infeasible", "failed")


def check_reportable(record: dict, path) -> None:
    """Refuse a design record a report would turn into an empty page.

    Every record names its ``problem`` and a ``status`` of :data:`STATUSES`;
    one with a design (``optimal``, ``evaluated``) has non-empty ``metrics``,
    ``constraints``, ``cam`` and ``spring`` objects.

    Raises
    ------
    UserError
        Naming the file and the missing key.
    """
    status = record.get("status")
    if status not in STATUSES:
        raise UserError(f"{path}: status: {status!r} is not one of {', '.join(STATUSES)}; not a design record")
    for key in ("metrics", "constraints", "cam", "spring", "variables", "solver"):
        if record.get(key) is not None and not isinstance(record[key], dict):
            raise UserError(f"{path}: {key}: must be an object")
    if not isinstance(record.get("problem"), str) or not record["problem"]:
        raise UserError(f"{path}: problem: missing; not a design record written by balancecam")
    if status in ("optimal", "evaluated"):
        for key in ("metrics", "constraints", "cam", "spring"):
            if not isinstance(record.get(key), dict) or not record[key]:
                raise UserError(f"{path}: {key}: missing or empty in a record with status {status!r}; "
                                f"not a design record balancecam can report")

