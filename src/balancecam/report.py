"""The design report: ``report.md`` and a self-contained ``report.html`` for one design folder.

Works from the folder alone (``design.json`` and the PNGs that
:func:`balancecam.record.write_design` wrote), so it serves ``solve``,
``design-seed`` and every ``pareto`` point, and can be re-run on an old
folder with ``balancecam report DESIGN_DIR``. The report holds the problem,
the design (spring and cam tables), every constraint with value, limit,
margin and OK/violated, stock vs balanced speed and torque, the cam coloured
by pressure angle, the spring's working range (force–deflection), and the
lower bound and verification figures (``n/a`` where the folder has none,
e.g. ``design-seed``).
"""

from __future__ import annotations

import base64
import html as _html
import math
import os
import re
import shutil
import tempfile
from pathlib import Path

import numpy as np

from ._plotting import pyplot
from .constraints import BY_NAME
from .errors import UserError
from .output import result_dir
from .record import check_reportable, read_design_json

# (key, label, scale, unit) for the spring table; scale turns SI into the shown unit
SPRING_ROWS = (
    ("material", "material", None, ""), ("ends", "ends", None, ""),
    ("wire_diameter_m", "wire diameter d", 1e3, "mm"), ("mean_diameter_m", "mean diameter D", 1e3, "mm"),
    ("outer_diameter_m", "outer diameter D + d", 1e3, "mm"), ("active_coils", "active coils", 1.0, "-"),
    ("total_coils", "total coils", 1.0, "-"), ("free_length_m", "free length L0", 1e3, "mm"),
    ("solid_length_m", "solid length Ls", 1e3, "mm"), ("rate_N_per_m", "rate k", 1e-3, "N/mm"),
    ("preload_N", "preload (force at zero lift)", 1.0, "N"), ("min_force_N", "min working force", 1.0, "N"),
    ("max_force_N", "max working force", 1.0, "N"), ("max_deflection_m", "max deflection", 1e3, "mm"),
    ("max_shear_stress_Pa", "max shear stress", 1e-6, "MPa"),
    ("allowable_shear_stress_Pa", "allowable shear stress", 1e-6, "MPa"),
    ("solid_shear_stress_Pa", "shear stress at solid", 1e-6, "MPa"),
    ("fatigue_safety_factor", "fatigue safety factor", 1.0, "-"), ("mass_kg", "mass (active coils)", 1e3, "g"),
    ("surge_frequency_Hz", "surge frequency", 1.0, "Hz"),
    ("top_harmonic_at_max_speed_Hz", "highest lift harmonic at top speed", 1.0, "Hz"),
    ("dynamic_min_force_N", "min coil force with surge", 1.0, "N"),
    ("dynamic_max_force_N", "max coil force with surge", 1.0, "N"),
    ("coil_gap_sum_m", "sum of coil gaps at max deflection", 1e3, "mm"),
    ("min_coil_gap_sum_m", "EN 13906-1 minimum sum of gaps", 1e3, "mm"),
    ("stored_energy_swing_J", "stored-energy swing", 1.0, "J"),
)
CAM_ROWS = (
    ("gear_ratio", "gear ratio (crank turns per cam turn)", 1.0, "-"),
    ("base_radius_m", "prime circle R0 (roller-centre radius at zero lift)", 1e3, "mm"),
    ("roller_radius_m", "roller radius", 1e3, "mm"), ("offset_m", "follower offset", 1e3, "mm"),
    ("min_lift_m", "min lift (from R0)", 1e3, "mm"), ("max_lift_m", "max lift (from R0)", 1e3, "mm"),
    ("outer_radius_m", "outer (surface) radius", 1e3, "mm"),
    ("base_circle_radius_m", "base circle (smallest surface radius)", 1e3, "mm"),
    ("min_pitch_radius_m", "smallest pitch (roller-centre) radius", 1e3, "mm"),
    ("base_circle_at_crank_deg", "base circle touched at crank", 1.0, "deg"),
    ("max_pressure_angle_deg", "max |pressure angle|", 1.0, "deg"),
    ("min_curvature_radius_m", "min convex surface curvature radius", 1e3, "mm"),
    ("min_concave_curvature_radius_m", "min concave surface curvature radius", 1e3, "mm"),
    ("max_harmonic", "highest lift harmonic", 1.0, "-"),
    ("plate_material", "plate material", None, ""), ("plate_thickness_m", "plate thickness", 1e3, "mm"),
    ("plate_mass_kg", "plate mass", 1e3, "g"), ("plate_inertia_kg_m2", "plate inertia about the bore", 1.0, "kg m²"),
    ("plate_unbalance_kg_m", "plate unbalance m e", 1e6, "g mm"),
    ("undercut", "undercut", None, ""), ("smoothing_window_deg", "smoothing window", 1.0, "deg crank"),
    ("bore_diameter_m", "bore", 1e3, "mm"), ("keyway_width_m", "keyway width", 1e3, "mm"),
    ("keyway_depth_m", "keyway depth", 1e3, "mm"),
    ("follower_mass_kg", "follower mass (its moving parts)", 1e3, "g"),
    ("follower_mass_basis", "follower mass from", None, ""),
    ("follower_end_coil_mass_kg", "spring end coils on the moving seat", 1e3, "g"),
    ("effective_follower_mass_kg", "follower + end coils + spring/3 mass", 1e3, "g"),
    ("added_inertia_kg_m2", "added inertia (at the crank)", 1.0, "kg m²"),
)
METRIC_ROWS = (
    ("velocity_std_rad_s", "crank-speed std", "rad/s"),
    ("velocity_amplitude_rad_s", "crank-speed amplitude (max − min)", "rad/s"),
    ("torque_std_Nm", "torque std", "N m"),
    ("torque_amplitude_Nm", "torque amplitude (max − min)", "N m"),
)
# thesis figures shown next to the GX120 idle results (Cardoso, PhD thesis,
# Universidade da Beira Interior, 2026, §4.5–4.6)
THESIS_GX120 = {"stock_velocity_std_rad_s": 3.58, "experimental_velocity_std_rad_s": 2.07,
                "simulated_velocity_std_rad_s": 1.56}


def conflict_rows(conflicts: dict) -> list[tuple[str, str, str, str]]:
    """(group, value on the closest design, limit, excess) of a record's ``conflicts``, in display units.

    Each entry is :func:`balancecam.optimize.solve.conflict_report`'s; where
    the check could not report the constraint, the row gives the relaxed
    NLP's slack (dimensionless row units, 1 = the size of the limit).
    """
    rows = []
    for group, item in conflicts.items():
        if item.get("value") is None:
            rows.append((group, "n/a", "n/a", f"slack {_fmt(item.get('slack'))} (row units)"))
            continue
        unit, f = item["show_unit"], item["show_factor"]
        at = f" at {item['at']}" if item.get("at") else ""
        # a group the relaxed NLP needed slack on can still hold its nominal limit on the closest design (the
        # slack went into the manufacturing margin, or the check's finer grid): no negative "excess" then
        excess = (f"{_fmt(item['excess'], f)} {unit}".strip() if item["excess"] > 0 else
                  f"none at nominal (inside by {_fmt(-item['excess'], f)} {unit}: the margin or the grid)".replace(" )", ")"))
        rows.append((group, f"{_fmt(item['value'], f)} {unit}{at}".strip(),
                     f"{'≤' if item['kind'] == 'max' else '≥'} {_fmt(item['nominal_limit'], f)} {unit}".strip(),
                     excess))
    return rows


def _fmt(v, scale=1.0, digits=4) -> str:
    if v is None:
        return "n/a"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, str):
        return v
    if isinstance(v, (list, tuple)):
        return ", ".join(_fmt(x, scale, digits) for x in v)
    try:
        x = float(v) * (scale if scale is not None else 1.0)
    except (TypeError, ValueError):
        return str(v)
    if not math.isfinite(x):
        return "n/a"
    return f"{x:.{digits}g}"


def constraint_margin(c: dict) -> tuple[float | None, float | None]:
    """(absolute, relative) margin of a constraint record; positive = satisfied with room.

    ``kind = max``: limit − value; ``kind = min``: value − limit. The relative
    margin divides by |limit| (None when the limit is 0 or missing).
    """
    v, lim = c.get("value"), c.get("limit")
    if v is None or lim is None:
        return None, None
    a = (lim - v) if c.get("kind") == "max" else (v - lim)
    return a, (a / abs(lim) if lim else None)


def allowable_force(spring: dict) -> float | None:
    """Spring force at the allowable shear stress [N], from a design record's spring section.

    Parameters
    ----------
    spring : dict
        ``dynamic_max_force_N`` (or ``max_force_N``) [N], ``max_shear_stress_Pa``
        [Pa] (the corrected stress at that force) and
        ``allowable_shear_stress_Pa`` [Pa].

    Notes
    -----
    The corrected shear stress τ = K_B 8 F D / (π d³) (Shigley Eq. 10-7 with
    the Bergsträsser factor, or Wahl's) is proportional to F for a given
    spring, so F_allow = F_max τ_allow / τ_max whatever the correction factor.
    """
    tau, allow = spring.get("max_shear_stress_Pa"), spring.get("allowable_shear_stress_Pa")
    fmax = spring.get("dynamic_max_force_N", spring.get("max_force_N"))  # the stress is at the coil force with surge
    if not tau or not allow or fmax is None:
        return None
    return float(fmax) * float(allow) / float(tau)


def spring_range_plot(spring: dict, path: Path) -> bool:
    """Force–deflection plot of the spring's working range [PNG]; False when data are missing.

    Notes
    -----
    The force law is F = k y with the design's rate k (measured or Eq. 47);
    the allowable-stress force is :func:`allowable_force`; the solid force is
    k (L0 − Ls).
    """
    need = ("rate_N_per_m", "preload_N", "min_force_N", "max_force_N", "free_length_m", "solid_length_m")
    if any(spring.get(k) is None for k in need):
        return False
    plt = pyplot()

    k = float(spring["rate_N_per_m"])
    solid = k * (float(spring["free_length_m"]) - float(spring["solid_length_m"]))
    f_allow = allowable_force(spring)
    fmin, fmax, P = float(spring["min_force_N"]), float(spring["max_force_N"]), float(spring["preload_N"])
    top = max(solid, fmax, f_allow or 0.0) * 1.08
    y = np.linspace(0.0, top / k, 50)
    fig, ax = plt.subplots(figsize=(6.5, 4))
    ax.plot(y * 1e3, k * y, color="0.3", lw=1.2, label=f"F = k y, k = {k * 1e-3:.2f} N/mm")
    ax.axhspan(fmin, fmax, color="C0", alpha=0.2, label=f"working range {fmin:.0f}–{fmax:.0f} N")
    for f, lab, st in ((P, "preload (zero lift)", "o"), (fmin, "min working force", "v"),
                       (fmax, "max working force", "^"), (solid, "solid", "s")):
        ax.plot(f / k * 1e3, f, st, ms=7, label=f"{lab}: {f:.0f} N at {f / k * 1e3:.1f} mm")
    if f_allow is not None:
        ax.axhline(f_allow, color="C3", ls="--", lw=1.0, label=f"allowable-stress force {f_allow:.0f} N")
    ax.set_xlabel("deflection from free length [mm]")
    ax.set_ylabel("spring force [N]")
    ax.set_xlim(0, top / k * 1e3)
    ax.set_ylim(0, top)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title("spring working range")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return True


# ---------------------------------------------------------------------------
# the document as blocks, rendered to Markdown and HTML
# ---------------------------------------------------------------------------


#: What a constraint without a value means (instead of an empty "n/a" row).
NO_VALUE = {"spring_buckling_safety": "absolutely stable", "min_concave_curvature_radius_m": "convex everywhere"}


def _percent(rel):
    if rel is None:
        return ""
    if abs(rel) >= 10.0:
        return "> 1000 %" if rel > 0 else "< −1000 %"
    return f"{100 * rel:.3g} %"


def _si(name, v):
    """A design variable's value in the unit its name ends with, lengths in mm."""
    if v is None:
        return "n/a"
    if name.endswith("_m"):
        return f"{_fmt(v, 1e3)} mm"
    for suffix, unit in (("_N", "N"), ("_deg", "°")):
        if name.endswith(suffix):
            return f"{_fmt(v)} {unit}"
    return _fmt(v)


#: Share of the as-built draws that must pass every check, or the verdict warns.
AS_BUILT_TARGET = 0.99


def capping_line(record: dict) -> str | None:
    """Which bounds cap the design: its variables on their bounds, each with the key that moves it, and what
    the next catalogue size gave in one re-solve where ``solve`` tried it (``design.json["next_size"]``), or
    None."""
    at = [(k, "lower" if v.get("at") == "lower" else "upper", v)
          for k, v in (record.get("variables_at_bounds") or {}).items()]
    if not at:
        return None
    line = ("Capped by: " + "; ".join(f"{k} at its {side} bound {_si(k, v.get('bound'))} ({v['key']})"
                                      for k, side, v in at)
            + ". The optimum presses on these: a wider bound would give more.")
    tried = record.get("next_size")
    if tried:
        line += " " + next_size_line(record)
    return line


def next_size_line(record: dict) -> str:
    """What one re-solve with the next catalogue size gave (``design.json["next_size"]``)."""
    base = record["metrics"]["residual_velocity_std_rad_s"]
    parts = []
    for r in record.get("next_size") or []:
        what = f"{r['variable']} {_si(r['variable'], r['from_m'])}"
        if r.get("to_m") is None:
            parts.append(f"{what}: no next size ({r['reason']})")
        elif r.get("status") != "optimal":
            parts.append(f"{what} -> {_si(r['variable'], r['to_m'])} ({r['catalogue']}): the re-solve found no "
                         f"design ({r.get('status')})")
        else:
            res = r["residual_velocity_std_rad_s"]
            change = res / base - 1
            parts.append(f"{what} -> {_si(r['variable'], r['to_m'])} ({r['catalogue']}): {_fmt(base, digits=5)} -> "
                         f"{_fmt(res, digits=5)} rad/s ({100 * change:+.2g} %"
                         + ("; this cap costs under 1 %" if abs(change) < 0.01 else "")
                         + f", {_fmt(r['residual_to_stock_ratio'])} x stock), "
                         + ("passes every check as drawn" if r["all_constraints_satisfied"] else "fails a check as drawn")
                         + (f", still on {_si(r['variable'], r['to_m'])} (a size more would give more again)"
                            if r.get("still_at_bound") else ""))
    return ("Next size (one nominal re-solve each, the spring and back-offs kept, not checked as built): "
            + "; ".join(parts) + ".")


def unmet_line(record: dict, candidates: list) -> str:
    """Why no buyable spring passed: the checks every candidate fails, whether the continuous design fails them
    too, and for each whether the NLP holds it and which keys move it (``design.json`` and the discrete
    search's candidate rows)."""
    sets = [set(c.get("violated") or ()) for c in candidates if c.get("status") == "optimal"]
    if not sets:
        return "no candidate was solved"
    common = sorted(set.intersection(*sets))
    cons = record.get("constraints") or {}
    if not common:
        return ("each candidate fails a check, none the same one: "
                + "; ".join(f"d {1e3 * c['wire_diameter_m']:.2f} mm, {c['active_coils']:g} coils: "
                            f"{', '.join(c['violated'])}" for c in candidates if c.get("violated")))
    parts = []
    for n in common:
        also = " (the continuous design too)" if not cons.get(n, {}).get("satisfied", True) else ""
        how = "held by the NLP" if n not in BY_NAME or BY_NAME[n].in_nlp else "checked, not held by the NLP"
        key = cons.get(n, {}).get("limit_key")
        parts.append(f"{n}{also}, {how}" + (f": move it with {key}" if key else ""))
    return "every candidate fails " + "; ".join(parts)


def as_built_line(ab: dict) -> str:
    """One line of ``design.json["as_built"]``: pass rate with its interval, the least-passed checks, quantiles."""
    lo, hi = ab["all_checks_ci95"]
    q = ab["residual_velocity_std_quantiles_rad_s"]
    least = ", ".join(f"{n} {100 * ab['checks'][n]['pass_probability']:.1f} %" for n in ab["least_passed"][:3])
    return (f"as built ({ab['draws']} draws, {ab['process']} cam): {100 * ab['all_checks_pass_probability']:.1f} % "
            f"pass every check (95 % interval {100 * lo:.1f}-{100 * hi:.1f} %)" + (f"; least: {least}" if least else "")
            + f"; residual std 5/50/95 % {q['5']:.3f}/{q['50']:.3f}/{q['95']:.3f} rad/s; {ab['seconds']:.0f} s")


def as_built_blocks(blocks: list, ab: dict | None, folder: Path) -> None:
    """The as-built section of a report (``design.json["as_built"]``, :mod:`balancecam.asbuilt`)."""
    if not ab:
        return
    blocks.append(("h2", "As built: seeded mechanisms off their drawing"))
    blocks.append(("p", f"{ab['draws']} mechanisms drawn within the tolerances below (seed {ab['seed']}), each through "
                        f"the full checking simulation and every constraint at every operating point and speed of "
                        f"the range, judged against {ab['judged_against']}. **{as_built_line(ab)}.**"))
    rows = []
    for name, c in sorted(ab["checks"].items(), key=lambda kv: kv[1]["pass_probability"]):
        rows.append((name, f"{100 * c['pass_probability']:.1f}", f"{100 * c['ci95'][0]:.1f}-{100 * c['ci95'][1]:.1f}",
                     _percent(c["nominal_relative_margin"]), _percent(c["worst_relative_margin"]),
                     str(c["worst_draw"])))
    blocks.append(_table(("check", "pass [%]", "95 % interval [%]", "margin as drawn", "worst draw's margin",
                          "worst draw"), rows))
    if (folder / "as_built.png").is_file():
        blocks.append(("img", "as_built.png", "residual speed std of the draws (passing and failing), and each "
                                              "check's pass rate with its 95 % interval"))
    blocks.append(_table(("tolerance", "±", "unit", "distribution", "source"),
                         [(t["name"], _fmt(t["band"]), t["unit"], t["distribution"], t["source"])
                          for t in ab["tolerances"]]))
    blocks.append(("p", "Each draw's deviations, residual and failed checks: `as_built.csv`."))


def reliability_blocks(blocks: list, rel: dict | None) -> None:
    """The reliability loop of a record (``design.json["reliability"]``): back-offs and iterations."""
    if not rel:
        return
    blocks.append(("h2", f"Reliability {100 * rel['target']:g} %: limits backed off until the draws pass"))
    blocks.append(("p", f"Each iteration checks {rel['draws_per_iteration']} as-built mechanisms (seed {rel['seed']}), "
                        f"backs off each failing check the NLP holds by its shortfall and solves again; the as-built "
                        f"section above is checked on fresh draws. Stopped: {rel['stopped']}; on fresh draws the "
                        f"target is {'met' if rel.get('achieved_on_fresh_draws') else '**not met**'}."))
    blocks.append(_table(("iteration", "pass every check [%]", "residual speed std [rad/s]", "least passed"),
                         [(str(h["iteration"]), _fmt(100 * h["all_checks_pass_probability"], digits=3)
                           if "all_checks_pass_probability" in h else h.get("status", ""),
                           _fmt(h.get("residual_velocity_std_rad_s")), ", ".join(h.get("least_passed", [])[:3]))
                          for h in rel["iterations"]]))
    if rel["backoff"]:
        blocks.append(_table(("constraint", "back-off (fraction of its limit, on top of limit_margin)"),
                             [(k, _percent(v)) for k, v in sorted(rel["backoff"].items())]))


def process_blocks(blocks: list, choice: dict | None, folder: Path) -> None:
    """The cutting process chosen among ``design.tolerances.process_options`` (``design.json["process_choice"]``)."""
    if not choice:
        return
    blocks.append(("h2", "Cutting process: a discrete design choice"))
    held = (f"each designed to pass every check in {100 * choice['reliability']:g} % of its as-built mechanisms"
            if choice["reliability"] else "one nominal design (the process does not change it), each checked as built")
    blocks.append(("p", f"Processes {', '.join(choice['options'])}, {held}; rule '{choice['rule']}'. "
                        f"**{choice['reason']}.** This folder is that design; `processes.csv` lists them all."))
    blocks.append(_table(("process", "relative cost", "residual speed std [rad/s]", "× stock", "pass every check [%]",
                          "measured on", "back-offs", ""),
                         [(row["process"], _fmt(row["relative_cost"]), _fmt(row["residual_velocity_std_rad_s"]),
                           _fmt(row["residual_to_stock_ratio"], digits=3),
                           "" if row["all_checks_pass_probability"] is None
                           else _fmt(100 * row["all_checks_pass_probability"], digits=4),
                           row["pass_measured_on"], row["backoff"] or "none",
                           "chosen" if row["chosen"] else row["status"] if row["status"] != "optimal" else "")
                          for row in choice["rows"]]))
    if (folder / "processes.png").is_file():
        blocks.append(("img", "processes.png", "each process's residual speed std against its relative cost"))


def roller_blocks(blocks: list, choice: dict | None) -> None:
    """The roller chosen among ``design.discrete.rollers`` (``design.json["roller_choice"]``)."""
    if not choice:
        return
    blocks.append(("h2", "Roller: a discrete design choice"))
    blocks.append(("p", f"Rollers {', '.join(choice['options'])}, each designed in full"
                        + (f" and held to {100 * choice['reliability']:g} % of its as-built mechanisms"
                           if choice["reliability"] else "") + f". **{choice['reason']}.** This folder is that design."))
    blocks.append(_table(("roller", "residual speed std [rad/s]", "× stock", "passes as drawn", "pass every check as "
                          "built [%]", ""),
                         [(row["roller"], _fmt(row["residual_velocity_std_rad_s"]),
                           _fmt(row.get("residual_to_stock_ratio"), digits=3), _fmt(row.get("feasible")),
                           "" if row["all_checks_pass_probability"] is None
                           else _fmt(100 * row["all_checks_pass_probability"], digits=4),
                           "chosen" if row["chosen"] else row["status"] if row["status"] != "optimal" else "")
                          for row in choice["rows"]]))


def design_verdict(record: dict) -> tuple[str, str, str]:
    """The worst verdict of every check and warning of a design record.

    Returns
    -------
    (level, verdict, detail)
        ``level`` is ``"fail"``, ``"warn"`` or ``"pass"``; ``verdict`` a short
        sentence; ``detail`` what failed or warned.
    """
    status = record.get("status", "?")
    if status not in ("optimal", "evaluated"):
        return "fail", f"FAIL: no design ({status})", record.get("message", "")
    cons = record.get("constraints") or {}
    failed = [k for k, c in cons.items() if not c.get("satisfied")]
    warnings = list((record.get("spring") or {}).get("warnings") or [])
    warnings += [f"{k} not checked: its limit ({c.get('limit_key')}) has no published value"
                 for k, c in cons.items() if c.get("unchecked")]
    if record.get("export", {}).get("skipped"):
        warnings.append(f"cut files not written: {record['export'].get('reason')}")
    ab = record.get("as_built")
    if ab and ab["all_checks_pass_probability"] < AS_BUILT_TARGET:
        warnings.append(f"as built, {100 * ab['all_checks_pass_probability']:.1f} % of {ab['draws']} seeded mechanisms "
                        f"pass every check (least: {', '.join(ab['least_passed'][:3])}), under "
                        f"{100 * AS_BUILT_TARGET:g} %")
    if failed:
        return "fail", f"FAIL: {len(failed)} constraint(s) violated", ", ".join(failed) + (
            "; warnings: " + "; ".join(warnings) if warnings else "")
    if warnings:
        return "warn", f"PASS WITH {len(warnings)} WARNING(S)", "; ".join(warnings)
    return "pass", "PASS", ("every constraint of the design model is met on the cam, at the operating point and at "
                            "every speed of the range, at the verification step")


def _table(header, rows):
    return ("table", list(header), [list(r) for r in rows])


def report_blocks(record: dict, folder: Path) -> list:
    """The report's content as a list of blocks (``h1``/``h2``/``p``/``table``/``img``)."""
    r = record
    status = r.get("status", "?")
    blocks = [("h1", f"balancecam design report: {r.get('problem', '?')}")]
    prob = _problem_info(r)
    level, verdict, detail = design_verdict(r)
    blocks.append(("verdict", level, verdict, detail))
    blocks.append(("p", f"Solver status: {status} (produced by `{r.get('kind', r.get('solver', {}) and 'nlp')}`, "
                        f"balancecam {r.get('balancecam_version', '?')})."))
    blocks.append(("h2", "Problem"))
    eng = r.get("engine", {})
    rows = [("problem", r.get("problem", "?")), ("description", prob.get("description") or "n/a"),
            ("problem file", r.get("problem_file") or "n/a"), ("engine speed", f"{_fmt(eng.get('speed_rpm'))} rpm"),
            ("cycle", _fmt(eng.get("cycle"))), ("torque source", _fmt(eng.get("torque_source"))),
            ("engine inertia", f"{_fmt(eng.get('inertia_kg_m2'))} kg m²")]
    rows += prob.get("rows", [])
    if r.get("pareto"):
        pr = r["pareto"]
        rows.append(("Pareto point", f"objective {pr.get('objective')}, ε = {_fmt(pr.get('epsilon'))} "
                                     f"({pr.get('override')}; n/a = unconstrained anchor)"))
    blocks.append(_table(("item", "value"), rows))
    if status not in ("optimal", "evaluated"):
        blocks.append(("p", f"No design: {r.get('message', 'the solver did not return one')}."))
        conf = r.get("conflicts") or {}
        if conf:
            blocks.append(_table(("conflicting constraint group", "value on the closest design", "limit",
                                  "excess"), conflict_rows(conf)))
        _solver_blocks(blocks, r)
        return blocks

    _speed_blocks(blocks, r, folder)
    _constraint_blocks(blocks, r)
    as_built_blocks(blocks, r.get("as_built"), folder)
    reliability_blocks(blocks, r.get("reliability"))
    process_blocks(blocks, r.get("process_choice"), folder)
    roller_blocks(blocks, r.get("roller_choice"))
    _element_blocks(blocks, r)
    _cam_blocks(blocks, r, folder)
    _spring_blocks(blocks, r, folder)
    _bound_blocks(blocks, r)
    _solver_blocks(blocks, r)
    if r.get("construction"):
        blocks.append(("h2", "Thesis construction"))
        blocks.append(_table(("item", "value"), [(k, _fmt(v)) for k, v in r["construction"].items()]))
    if r.get("preload_study"):
        blocks.append(("h2", "Preload study (same cam, other preloads; thesis §4.5.2)"))
        blocks.append(_table(("preload [N]", "speed std [rad/s]", "amplitude [rad/s]", "friction [J/cycle]",
                              "min contact force [N]", "all constraints met"),
                             [(_fmt(s.get("preload_N")), _fmt(s.get("residual_velocity_std_rad_s")),
                               _fmt(s.get("residual_velocity_amplitude_rad_s")),
                               _fmt(s.get("friction_loss_J_per_cycle")), _fmt(s.get("min_contact_force_N")),
                               _fmt(s.get("all_constraints_satisfied"))) for s in r["preload_study"]]))
    return blocks


def _speed_blocks(blocks: list, r: dict, folder: Path) -> None:
    """Speed and torque, stock against balanced, with the thesis figures and the flywheel comparison."""
    m = r.get("metrics", {})
    blocks.append(("h2", "Speed and torque: stock vs balanced"))
    rows = []
    for key, label, unit in METRIC_ROWS:
        s, b = m.get(f"stock_{key}"), m.get(f"residual_{key}")
        ratio = _fmt(b / s, digits=3) if s and b is not None else "n/a"
        rows.append((label, unit, _fmt(s), _fmt(b), ratio))
    rows.append(("guide friction loss per cycle", "J", "", _fmt(m.get("friction_loss_J_per_cycle")), ""))
    rows.append(("engine alone (no mechanism inertia) speed std", "rad/s", _fmt(m.get("bare_engine_velocity_std_rad_s")),
                 "", ""))
    blocks.append(_table(("quantity", "unit", "stock (mechanism inertia, no cam)", "balanced", "balanced / stock"), rows))
    if str(r.get("problem", "")).startswith("gx120"):
        t = THESIS_GX120
        blocks.append(("p", f"Thesis (GX120 at 1500 rpm, §4.5–4.6): stock {t['stock_velocity_std_rad_s']} rad/s with "
                            f"the mechanism's inertia; with the mechanism {t['experimental_velocity_std_rad_s']} rad/s "
                            f"measured, {t['simulated_velocity_std_rad_s']} rad/s simulated."))
    for name, cap in (("speed.png", "crank speed over one cycle"), ("torque.png", "torques")):
        if (folder / name).is_file():
            blocks.append(("img", name, cap))
    flywheel_blocks(blocks, r.get("flywheel"), folder)


def _constraint_blocks(blocks: list, r: dict) -> None:
    """Every registry constraint with its margin, the active ones, what caps the design, the assembly phase."""
    cons = r.get("constraints") or {}
    blocks.append(("h2", "Constraints"))
    rows, active = [], []
    for name, c in cons.items():
        a, rel = constraint_margin(c)
        f, unit = c.get("show_factor", 1.0), c.get("show_unit", c.get("unit", ""))
        show = lambda x: "n/a" if x is None else _fmt(x, f if math.isfinite(x) else 1.0)  # noqa: E731
        bound = "≤" if c.get("kind") == "max" else "≥"
        lim = c.get("limit")
        limited = lim is not None and math.isfinite(lim)
        value = show(c.get("value")) if c.get("value") is not None else NO_VALUE.get(name, "none (does not apply)")
        rows.append((c.get("group", ""), name, value,
                     f"{bound} {show(lim)}" if limited else ("no published value" if c.get("unchecked")
                                                             else "not limited"),
                     unit or "-", show(a) if limited and a is not None else "",
                     _percent(rel), c.get("at", "") or "",
                     "not checked" if c.get("unchecked") else "OK" if c.get("satisfied") else "**violated**"))
        if rel is not None and rel < 0.01 and c.get("satisfied"):
            active.append(name)
    blocks.append(_table(("element", "constraint", "value", "limit", "unit", "margin", "margin / limit", "worst at",
                          "status"), rows))
    lm = (r.get("limits") or {}).get("limit_margin")
    if lm:
        blocks.append(("p", f"Limits include the problem's manufacturing margin: each is {100 * lm:g} % inside its nominal value."))
    if active:
        blocks.append(("p", "Active constraints (margin below 1 % of the limit): " + ", ".join(active) + "."))
    capped = capping_line(r)
    if capped:
        blocks.append(("p", capped))
    ps = r.get("phase_sensitivity")
    if ps:
        res = ps["residual_std_rad_s"]
        lo, nom, hi = res["minus"], res["nominal"], res["plus"]
        blocks.append(("p", f"Assembly phase: at ±{ps['error_crank_deg']:g}° of crank (half a tooth of the gear pair) "
                            f"the residual speed std is {_fmt(lo)} / {_fmt(nom)} / {_fmt(hi)} rad/s "
                            f"(−, nominal, +), {_fmt(ps['ratio_worst_to_nominal'], digits=3)} × nominal at worst. "
                            f"{ps['alignment']}"))


def _element_blocks(blocks: list, r: dict) -> None:
    """The machine elements at each speed of the range."""
    el = r.get("elements") or {}
    if el.get("speeds"):
        blocks.append(("h2", "Machine elements across the speed range"))
        blocks.append(("p", f"Roller {el.get('roller')}; gears {el.get('gears')}; constant engine speed at each row "
                            "(the coil force with surge from the wave equation)."))
        cons_names = set(r.get("constraints") or {})
        if "max_guide_temperature_C" not in cons_names:
            blocks.append(("p", "Guide heat: not checked — the problem declares no heat path for the guide block "
                                "(mechanism.follower.guide_heat_conductance_W_K); the friction power by speed is in "
                                "the flywheel comparison."))
        if "min_anti_backlash_ratio" in cons_names:
            blocks.append(("p", "Gears: a split anti-backlash cam gear; its spring must out-pull the reversing cam torque "
                                "(min_anti_backlash_ratio), so the teeth never cross their backlash."))
        elif "max_gear_impact_stress_Pa" in cons_names:
            blocks.append(("p", "Gears: plain gears cross their backlash at each torque reversal; the impact's Lewis "
                                "stress and key pressure are checked (not held by the optimiser)."))
        srows = []
        for s in el["speeds"]:
            srows.append((_fmt(s["speed_rpm"]), _fmt(s["min_contact_force_N"]), _fmt(s["max_roller_load_N"]),
                          _fmt(s["max_contact_stress_Pa"], 1e-6), _fmt(s["roller_life_h"]),
                          f"{_fmt(s['min_cam_torque_Nm'])} … {_fmt(s['max_cam_torque_Nm'])}",
                          _fmt(s["max_gear_bending_stress_Pa"], 1e-6), _fmt(s["max_key_pressure_Pa"], 1e-6),
                          _fmt(s["peak_gear_power_W"]), _fmt(s["peak_shaking_force_N"]),
                          f"{_fmt(s['coil_force_min_N'])} … {_fmt(s['coil_force_max_N'])}",
                          _fmt(s.get("rod_fatigue_safety")), _fmt(s.get("shaft_bearing_life_h")),
                          _fmt(s.get("shaft_fatigue_safety"))))
        blocks.append(_table(("speed [rpm]", "min contact force [N]", "max roller load [N]", "max Hertz stress [MPa]",
                              "roller L10h [h]", "cam torque [N m]", "gear bending [MPa]", "key pressure [MPa]",
                              "peak gear power [W]", "shaking force [N]", "coil force with surge [N]",
                              "rod fatigue safety", "camshaft bearing L10h [h]", "camshaft fatigue safety"), srows))


def _cam_blocks(blocks: list, r: dict, folder: Path) -> None:
    """The cam: its sizes, the follower's mass, the drawing and the cut files."""
    blocks.append(("h2", "Cam"))
    cam = r.get("cam", {})
    blocks.append(_table(("item", "value", "unit"),
                         [(lab, _fmt(cam.get(k), sc), u) for k, lab, sc, u in CAM_ROWS if k in cam]))
    if cam.get("follower_parts"):
        parts = ", ".join(f"{k} {_fmt(v, 1e3, 3)} g" for k, v in cam["follower_parts"].items())
        blocks.append(("p", f"The follower's mass is the sum of its parts ({parts}), plus "
                            f"{_fmt(cam.get('follower_end_coils'))} end coil(s) of the designed spring "
                            f"({_fmt(cam.get('follower_end_coil_mass_kg'), 1e3, 3)} g) riding on the seat. "
                            + " ".join(f"Assumed: {a}." for a in cam.get("follower_parts_assumed", []))))
    elif cam.get("follower_mass_basis", "").startswith("assumed"):
        blocks.append(("p", f"The follower's mass, {_fmt(cam.get('follower_mass_kg'), 1e3, 3)} g, is the problem's "
                            "assumed `mechanism.follower.mass_kg`, not a sum of parts; weigh the follower, or declare "
                            "`[mechanism.follower.parts]` with `mass_from = \"parts\"` (docs/machine-elements.md)."))
    if (folder / "cam.png").is_file():
        blocks.append(("img", "cam.png", "the cam surface coloured by |pressure angle|, with the pitch curve, the base "
                                         "circle, the bore and keyway and the 0° mark"))
    if (folder / "cam.pdf").is_file():
        blocks.append(("p", "Workshop drawing: `cam.pdf` (twin `cam_drawing.svg`): the plate at 1:1 with bore, keyway, "
                            "radii, tolerances, the 0° mark, the direction of rotation and the title block."))
    exp = r.get("export") or {}
    if exp:
        files = ", ".join(exp.get("files", []))
        extra = f" Skipped: {exp['skipped']} ({exp.get('reason')})." if exp.get("skipped") else ""
        blocks.append(("p", f"Cut and order files: {files or 'none'}.{extra}"))


def _spring_blocks(blocks: list, r: dict, folder: Path) -> None:
    """The spring and its warnings."""
    blocks.append(("h2", "Spring"))
    sp = r.get("spring", {})
    blocks.append(_table(("item", "value", "unit"),
                         [(lab, _fmt(sp.get(k), sc), u) for k, lab, sc, u in SPRING_ROWS if k in sp]))
    for w in sp.get("warnings") or []:
        blocks.append(("p", f"Warning: {w}"))
    if (folder / "spring_range.png").is_file():
        blocks.append(("img", "spring_range.png", "spring working range (force–deflection)"))


def _bound_blocks(blocks: list, r: dict) -> None:
    """The lower bound, the gap to it and the NLP against the verification simulation."""
    m = r.get("metrics", {})
    blocks.append(("h2", "Lower bound and verification"))
    ver = r.get("verification") or {}
    lb = m.get("lower_bound_velocity_std_rad_s")
    bnd = r.get("bound") or {}
    res = m.get("residual_velocity_std_rad_s")
    gap = (f"{100.0 * (res - lb) / res:.3g} %" if isinstance(lb, (int, float)) and isinstance(res, (int, float))
           and res > 0 else "n/a")
    rows = [(f"lower bound on residual speed std ({bnd['method']})" if bnd.get("method")
             else "lower bound on residual speed std", _fmt(lb), "rad/s"),
            ("gap: residual above the bound, of the residual", gap, ""),
            ("residual speed std (verification simulation)", _fmt(res), "rad/s"),
            ("NLP's own residual speed std", _fmt(ver.get("nlp_velocity_std_rad_s")), "rad/s"),
            ("NLP grid step", _fmt(ver.get("nlp_grid_step_deg")), "deg"),
            ("verification step", _fmt(ver.get("verification_step_deg")), "deg"),
            ("NLP vs verification difference",
             "n/a" if ver.get("relative_difference") is None else f"{100 * ver['relative_difference']:.3g} %", ""),
            ("NLP friction loss", _fmt(ver.get("nlp_friction_loss_J_per_cycle")), "J"),
            ("verification friction loss", _fmt(ver.get("verification_friction_loss_J_per_cycle")), "J")]
    blocks.append(_table(("item", "value", "unit"), rows))
    if bnd.get("assumes"):
        note = f"The bound holds for {bnd['assumes']}."
        if bnd.get("spectral_limited_by"):
            note += (f" Spectral bound ({_fmt(bnd.get('spectral_lower_bound_velocity_std_rad_s'))} rad/s): limited by "
                     f"{bnd['spectral_limited_by']}; with frictionless guides the same argument gives "
                     f"{_fmt(bnd.get('spectral_frictionless_velocity_std_rad_s'))} rad/s.")
        blocks.append(("p", note))
    if not ver and lb is None:
        blocks.append(("p", "n/a: this design was not optimised (no bound, no NLP to verify)."))

def flywheel_blocks(blocks: list, fly: dict | None, folder: Path) -> None:
    """The flywheel comparison of a record (``design.json["flywheel"]``, :mod:`balancecam.flywheel_study`)."""
    if not fly:
        return
    eq, me = fly["equivalent"], fly["mechanism"]
    rpm = 30.0 / math.pi
    blocks.append(("h2", "Worth building? The flywheel it replaces"))
    blocks.append(("p", f"**{fly['verdict']}**"))
    if fly.get("target"):
        blocks.append(("p", f"**{fly['target']['verdict']}**"))
    if eq is None:
        return
    top = max(me["by_speed"], key=lambda row: row["speed_rpm"])
    blocks.append(_table(("", "mechanism" + (" + its flywheel change" if fly["design_flywheel"]["added_inertia_kg_m2"]
                                             else ""), "equivalent flywheel (rim / disc)"), [
        ("added mass [kg]", _fmt(fly["total_added_mass_kg"]), f"{_fmt(eq['rim_mass_kg'])} / {_fmt(eq['disc_mass_kg'])}"),
        ("added inertia at the crank [kg m²]", _fmt(fly["total_added_inertia_kg_m2"]), _fmt(eq["added_inertia_kg_m2"])),
        ("friction power at the operating point [W]", _fmt(me["friction_power_W"]), "0"),
        (f"friction power at {_fmt(top['speed_rpm'])} rpm [W]", _fmt(top["friction_power_W"]), "0")]))
    blocks.append(("p", f"Equivalent flywheel: the added crank inertia that gives the design's residual "
                        f"{_fmt(fly['residual_velocity_std_rad_s'])} rad/s on the engine alone (stock "
                        f"{_fmt(fly['stock_velocity_std_rad_s'])} rad/s, {_fmt(fly['engine_inertia_kg_m2'])} kg m²) in "
                        f"the same periodic model: {_fmt(eq['added_inertia_kg_m2'])} kg m² (1/I closed form "
                        f"{_fmt(eq['closed_form_added_inertia_kg_m2'])}; × {_fmt(eq['flywheel_scale'], digits=3)} on "
                        f"the engine's flywheel), {eq['material']} at {_fmt(eq['radius_m'], 1e3)} mm: rim hoop stress "
                        f"{_fmt(eq['hoop_stress_Pa'], 1e-6, 3)} MPa at {_fmt(eq['top_speed_rpm'])} rpm × "
                        f"{_fmt(eq['overspeed_factor'])} against {_fmt(eq['allowable_stress_Pa'], 1e-6, 3)} MPa "
                        f"({'OK' if eq['hoop_stress_ok'] else '**too high**'}; burst radius "
                        f"{_fmt(eq['burst_radius_m'], 1e3, 3)} mm)"
                        + ("" if eq["fits_envelope"] else "; it does not fit in the declared radius and width") + "."))
    blocks.append(_table(("mechanism part", "mass [kg]"),
                         [(k.removesuffix("_kg").replace("_", " "), _fmt(v)) for k, v in me["parts_kg"].items()]))
    blocks.append(_table(("speed [rpm]", "friction loss [J/cycle]", "friction power [W]"),
                         [(_fmt(row["speed_rpm"]), _fmt(row["friction_loss_J_per_cycle"]), _fmt(row["friction_power_W"]))
                          for row in me["by_speed"]]))
    trs = fly.get("transients")
    if trs:
        blocks.append(("p", f"Transients (multi-cycle simulation, {_fmt(trs['grid_step_deg'])}° step): from "
                            f"{_fmt(trs['operating_speed_rpm'])} rpm to {_fmt(trs['governed_speed_rpm'])} rpm with "
                            f"+{_fmt(trs['torque_surplus_Nm'])} N m; a +{_fmt(trs['load_step_Nm'])} N m load step "
                            f"with a governor of {_fmt(trs['governor_gain_Nm_s'])} N m s/rad through a "
                            f"{_fmt(trs['governor_lag_s'])} s lag (droop {_fmt(trs['governor_droop_rad_s'] * rpm)} rpm)."))
        blocks.append(_table(("case", "inertia [kg m²]", "time to governed speed [s]", "dip after load step [rpm]",
                              "lowest speed [rpm]"),
                             [(run["label"], _fmt(run["inertia_kg_m2"]), _fmt(run["acceleration_time_s"]),
                               _fmt(run["load_step_dip_rad_s"] * rpm), _fmt(run["load_step_min_speed_rad_s"] * rpm))
                              for run in trs["runs"].values()]))
        if (folder / "flywheel_transients.png").is_file():
            blocks.append(("img", "flywheel_transients.png", "acceleration to the governed speed and the load-step "
                                                             "response: stock, mechanism, equivalent flywheel"))


def _solve_rows(r) -> list:
    """One row per NLP solve of a design with a buyable-spring search: the continuous solve, then each candidate."""
    ds = r.get("discrete_search") or {}
    # with a buyable spring chosen the record is the candidate's and keeps the main solve under "continuous";
    # with none feasible the record is the continuous optimum's own
    main = (r.get("continuous") or {}).get("solver") or r.get("solver")
    if not ds or not main:
        return []

    def count(v):
        return "n/a" if v is None else str(int(v))

    cont = ds.get("continuous") or {}
    rows = [("continuous optimum (main solve)", main.get("status"), count(main.get("iterations")),
             _fmt(main.get("seconds")), _fmt(cont.get("merit_rad_s")))]
    for c in ds.get("candidates") or []:
        label = (f"candidate d {_fmt(1e3 * c['wire_diameter_m'])} mm, {_fmt(c['active_coils'])} active coils"
                 + (" (chosen)" if c.get("chosen") else "")
                 + (" (retried from the bound's start: both solves counted)" if c.get("retried") else ""))
        rows.append((label, c.get("solver_status"), count(c.get("iterations")), _fmt(c.get("seconds")),
                     _fmt(c.get("merit_rad_s"))))
    return rows


def _solver_blocks(blocks, r):
    sol = r.get("solver")
    if sol:
        blocks.append(("h2", "Solver"))
        solves = _solve_rows(r)
        if solves:
            blocks.append(("p", "Each NLP solve of this design: the continuous optimum, then each buyable spring "
                                "tried from it (a candidate's seconds include its checking simulation)."))
            blocks.append(_table(("solve", "status", "IPOPT iterations", "seconds",
                                  "merit: residual std [rad/s] (the robust objective's)"), solves))
            blocks.append(("p", "The chosen design's own solve:"))
        blocks.append(_table(("item", "value"), [(k, _fmt(v)) for k, v in sol.items()]))
        line = _time_line(r)
        if line:
            blocks.append(("p", line))
    b = r.get("bound")
    if b:
        blocks.append(_table(("lower bound", "value"), [(k, _fmt(v)) for k, v in b.items() if k != "assumes"]))


#: The phases of :func:`balancecam.api.solve` in ``design.json["phase_seconds"]``, one after the other.
_PHASES = (("design", "the design (its continuous solve and spring search)"),
           ("reliability", "the reliability loop (its re-solves and draws)"), ("as_built", "the as-built check"),
           ("next_size", "the next-size re-solves"))


def _time_line(r: dict) -> str | None:
    """Where the wall time of the whole design went, or None (a record without ``wall_seconds``).

    The phases of ``phase_seconds`` ran one after the other inside the whole (``wall_seconds``,
    :func:`balancecam.api.solve`); what is left is the other options' designs (cutting processes,
    rollers). The design's own solve (its ``solver`` section) is one step inside a phase.
    """
    total = r.get("wall_seconds")
    if total is None:
        return None
    phases = r.get("phase_seconds") or {}
    parts = [f"{what} {phases[key]:.1f} s" for key, what in _PHASES if phases.get(key) is not None]
    rest = total - sum(phases.get(key) or 0.0 for key, _ in _PHASES)
    if phases and rest > max(0.05 * total, 0.5):
        parts.append(f"the other options' designs and the rest {rest:.1f} s")
    line = f"Wall time {total:.1f} s" + (": " + ", ".join(parts) if parts else "") + "."
    sol = r.get("solver") or {}
    if r.get("kind") != "precheck" and sol.get("seconds") is not None:
        own = [f"{what} {sol[key]:.1f} s" for key, what in (("bound_seconds", "lower bounds"),
                                                             ("setup_seconds", "NLP set-up"), ("seconds", "IPOPT"),
                                                             ("check_seconds", "checking simulation"))
               if sol.get(key) is not None]
        line += f" This design's own solve: {', '.join(own)} ({sol.get('iterations')} IPOPT iterations)."
    return line


def _problem_info(record: dict) -> dict:
    """Description and envelope rows from the record's ``problem_summary``
    (:func:`balancecam.record.problem_summary`; :func:`balancecam.record.migrate` reads it from the problem
    file of a record written before records carried it, where that file can still be read)."""
    summary = record.get("problem_summary")
    if summary is None:
        return {}
    rows = []
    f = summary.get("follower")
    if f is not None:
        # the mass the design used: its parts' (with the end coils) or the assumed mass_kg, as the record says
        cam = record.get("cam") or {}
        if f["mass_from"] == "parts" and "follower_mass_kg" in cam:
            mass = (f"{cam['follower_mass_kg']:.3g} kg from its parts, "
                    f"{cam.get('effective_follower_mass_kg', math.nan):.3g} kg moving with the end coils and a "
                    f"third of the active coils")
        else:
            mass = f"{f['mass_kg']:g} kg (assumed: mechanism.follower.mass_kg)"
        rows += [("follower mass", mass),
                 ("guides", f"spacing {f['guide_spacing_m'] * 1e3:g} mm, overhang {f['guide_overhang_m'] * 1e3:g} mm, "
                            f"μ bushing {f['friction_bushing']:g}, μ guide {f['friction_guide']:g}")]
    if "free_variables" in summary:
        rows.append(("free design variables",
                     ", ".join(summary["free_variables"]) + f", {summary['lift_nodes']} lift nodes"))
    return {"description": summary.get("description"), "rows": rows}


def _md_cell(s) -> str:
    return str(s).replace("|", "\\|").replace("\n", " ")


def render_markdown(blocks) -> str:
    out = []
    for b in blocks:
        if b[0] == "h1":
            out.append(f"# {b[1]}\n")
        elif b[0] == "h2":
            out.append(f"\n## {b[1]}\n")
        elif b[0] == "p":
            out.append(b[1] + "\n")
        elif b[0] == "table":
            out.append("| " + " | ".join(_md_cell(h) for h in b[1]) + " |")
            out.append("|" + "---|" * len(b[1]))
            out += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in b[2]]
            out.append("")
        elif b[0] == "img":
            out.append(f"![{b[2]}]({b[1]})\n")
        elif b[0] == "verdict":
            out.append(f"**Verdict: {b[2]}**" + (f" — {b[3]}" if b[3] else "") + "\n")
    return "\n".join(out) + "\n"


def _inline(s: str) -> str:
    """Escape, then the two Markdown inline forms used here: **bold** and `code`."""
    t = _html.escape(str(s))
    t = re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", t)
    return re.sub(r"`(.+?)`", r"<code>\1</code>", t)


_CSS = ("body{font-family:sans-serif;max-width:66em;margin:2em auto;padding:0 1em;color:#222}"
        "table{border-collapse:collapse;margin:0.5em 0 1em}td,th{border:1px solid #bbb;padding:2px 8px;"
        "text-align:left;font-size:0.9em;vertical-align:top}th{background:#eee}"
        "td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}"
        "img{max-width:100%}td strong{color:#b00}"
        ".verdict{padding:0.6em 1em;margin:1em 0;border-left:6px solid}.verdict span{font-size:0.9em}"
        ".verdict.pass{background:#e8f5e9;border-color:#2e7d32}.verdict.warn{background:#fff8e1;"
        "border-color:#f9a825}.verdict.fail{background:#fdecea;border-color:#c62828}"
        "figure{margin:1em 0}figcaption{font-size:0.85em;color:#555}")
#: A table cell that is a number (with an optional unit-free sign, range or comparison): right-aligned.
_NUMERIC = __import__("re").compile(r"^[≤≥<>]?\s*[-−+]?\d[\d.,e+−-]*( … [-−+]?\d[\d.,e+−-]*)?( %)?$")


def render_html(blocks, folder: Path) -> str:
    """Self-contained HTML: images embedded as base64 PNG data URIs."""
    title = next((b[1] for b in blocks if b[0] == "h1"), "balancecam report")
    out = ["<!DOCTYPE html>", "<html><head><meta charset='utf-8'>", f"<title>{_html.escape(title)}</title>",
           f"<style>{_CSS}</style></head><body>"]
    for b in blocks:
        if b[0] in ("h1", "h2"):
            out.append(f"<{b[0]}>{_inline(b[1])}</{b[0]}>")
        elif b[0] == "p":
            out.append(f"<p>{_inline(b[1])}</p>")
        elif b[0] == "table":
            out.append("<table><tr>" + "".join(f"<th>{_inline(h)}</th>" for h in b[1]) + "</tr>")
            out += ["<tr>" + "".join(f"<td class='num'>{_inline(c)}</td>" if _NUMERIC.match(str(c))
                                     else f"<td>{_inline(c)}</td>" for c in row) + "</tr>" for row in b[2]]
            out.append("</table>")
        elif b[0] == "verdict":
            out.append(f"<div class='verdict {b[1]}'><b>Verdict: {_html.escape(b[2])}</b>"
                       + (f"<br><span>{_html.escape(b[3])}</span>" if b[3] else "") + "</div>")
        elif b[0] == "img":
            data = base64.b64encode((folder / b[1]).read_bytes()).decode("ascii")
            out.append(f"<figure><img alt='{_html.escape(b[2])}' src='data:image/png;base64,{data}'>"
                       f"<figcaption>{_html.escape(b[2])}</figcaption></figure>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"


REPORT_FILES = ("report.md", "report.html", "spring_range.png")
"""What :func:`write_report` writes into a design folder."""


def _inside(folder: Path, name: str) -> Path | None:
    """``folder/name`` if it is a regular file that is in the folder (a link resolving outside is not)."""
    p = folder / name
    try:
        if not p.is_file():
            return None
        real, base = Path(os.path.realpath(p)), Path(os.path.realpath(folder))
    except OSError:
        return None
    return p if base in real.parents else None


def _replace(path: Path, write) -> None:
    """Remove what is at ``path`` (a link is removed, never written through), then ``write(path)``."""
    if path.is_symlink() or path.exists():
        path.unlink()
    write(path)


def report_targets(folder) -> list[Path]:
    """The design folders a report covers: ``folder`` itself, or every ``points/NN/`` of a Pareto folder.

    Links are not followed: a ``points`` entry that is a link is not a target.

    Raises
    ------
    UserError
        ``folder`` is no folder, or neither a design folder (``design.json``)
        nor a Pareto folder (``pareto.csv``).
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise UserError(f"{folder}: no such folder")
    if os.path.lexists(folder / "design.json"):
        return [folder]
    if (folder / "pareto.csv").is_file():
        points = folder / "points"
        if points.is_symlink() or not points.is_dir():
            return []
        return sorted(d for d in points.iterdir()
                      if not d.is_symlink() and d.is_dir() and os.path.lexists(d / "design.json"))
    raise UserError(f"{folder}: neither a design folder (design.json) nor a pareto folder (pareto.csv)")


def read_report_record(folder) -> dict:
    """``design.json`` of ``folder`` as the report reads it: inside the folder, validated, reportable.

    Raises
    ------
    UserError
        No ``design.json``, one that is a link out of the folder, one
        :func:`balancecam.record.read_design_json` refuses, or one with
        nothing to report (:func:`balancecam.record.check_reportable`).
    """
    folder = Path(folder)
    path = folder / "design.json"
    if not os.path.lexists(path):
        raise UserError(f"{folder}: no design.json (not a design folder)")
    if _inside(folder, "design.json") is None:
        raise UserError(f"{path}: a link out of the folder or not a regular file; not followed")
    record = read_design_json(folder)
    check_reportable(record, path)
    return record


def write_report(folder, *, html: bool = True) -> list[str]:
    """Write ``report.md`` (and ``report.html``) into a design folder being written.

    Call it on the folder a run is writing (inside
    :func:`balancecam.output.result_dir`); :func:`update_report` rewrites the
    report of a finished folder atomically. ``design.json`` is validated
    first (:func:`read_report_record`); what is at a report file's name is
    removed, not written through (a link stays where it points, untouched);
    only plots that are regular files inside the folder are embedded.

    Parameters
    ----------
    folder : str or pathlib.Path
        A design folder with ``design.json`` (as written by ``solve``,
        ``design-seed`` or a ``pareto`` point).
    html : bool
        Also write the self-contained ``report.html``.

    Returns
    -------
    list of str
        The files written (``spring_range.png`` when the spring data allow it).
    """
    folder = Path(folder)
    record = read_report_record(folder)
    files = []
    if record.get("spring"):
        plot = folder / "spring_range.png"
        drawn = []
        _replace(plot, lambda q: drawn.append(spring_range_plot(record["spring"], q)))
        if drawn[0]:
            files.append("spring_range.png")
    with tempfile.TemporaryDirectory(prefix="balancecam-report-") as view:
        # the plots the report may embed, as regular files of the folder (never through a link)
        for e in os.scandir(folder):
            if e.name.endswith((".png", ".pdf")) and _inside(folder, e.name) is not None:
                shutil.copyfile(e.path, os.path.join(view, e.name))
        blocks = report_blocks(record, Path(view))
        _replace(folder / "report.md", lambda q: q.write_text(render_markdown(blocks)))
        files.append("report.md")
        if html:
            _replace(folder / "report.html", lambda q: q.write_text(render_html(blocks, Path(view))))
            files.append("report.html")
    return files


def update_report(folder, *, html: bool = True) -> list[tuple[Path, list[str]]]:
    """Rewrite the report of a finished design folder, or of every point of a Pareto folder, as one unit.

    Every ``design.json`` is checked before anything is written; the folder
    is then rewritten through :func:`balancecam.output.result_dir` with
    ``rewrite=True`` (a copy gets the reports, and replaces the folder in one
    rename): a full disk, a bad point or Ctrl-C leaves every file as it was,
    and files the report does not write are kept byte for byte.

    Returns
    -------
    list of (pathlib.Path, list of str)
        Each design folder and the files written into it.
    """
    folder = Path(folder)
    targets = report_targets(folder)
    for d in targets:
        read_report_record(d)
    done = []
    with result_dir(folder, rewrite=True, label="DESIGN_DIR") as tmp:
        for d in targets:
            rel = d.relative_to(folder)
            done.append((d, write_report(tmp / rel, html=html)))
    return done
