"""``balancecam spring``: a helical compression spring calculator, as spring makers' calculators work.

All the physics is in :mod:`balancecam.spring`; this module converts the
options (millimetres, N, N/mm at the edge) to SI, calls
:func:`~balancecam.spring_sheet.spring_report`, judges each check PASS / FAIL /
WARN and prints either one JSON object (``--json``) or a readable sheet.
Exit status 1 when any check fails (a deflection past solid, yield at the
largest working force, fatigue, buckling, the EN 13906-1 coil gap, surge).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math

from .. import constraints as cons
from .. import spring
from ..config.design import ConstraintsConfig
from ..spring_sheet import spring_report
from ..errors import UserError

MM = 1e-3
GPA = 1e9
MIN_ACTIVE_COILS = 1.0
"""Fewest active coils accepted: below one turn there is no helix to compute."""
MAX_FORCE_N = 1e9
"""Largest working force accepted [N] (100 000 t): beyond it a number is a typo, and the stresses overflow."""
MODULUS_RANGE_GPA = (1.0, 1000.0)
"""Shear and Young's moduli accepted [GPa] (rubber to diamond)."""
DENSITY_RANGE_KG_M3 = (100.0, 30_000.0)
"""Wire densities accepted [kg/m³]."""


def register(subparsers):
    p = subparsers.add_parser(
        "spring",
        help="spring calculator: rate, stresses, solid, fatigue, buckling, surge, EN 13906-1 coil gaps",
        description=(
            "Helical compression spring calculator (thesis Eq. 32-48, Shigley ch. 10, EN 13906-1): "
            "rate in N/mm, stress factors, static and fatigue safety (Zimmerli data), solid length, "
            "EN 13906-1 minimum sum of coil gaps, buckling, surge frequency, mass and stored energy. "
            "The working range is given as forces, as deflections from the free length, as working "
            "lengths L1 > L2, or as one load (one force, deflection or length). Every check prints "
            "PASS, FAIL or WARN; exit status 1 if any FAILs."))
    p.add_argument("--material", default="music_wire", metavar="KEY",
                   help=f"wire material: {', '.join(spring.MATERIALS)} (default music_wire)")
    p.add_argument("--wire-diameter-mm", type=float, metavar="MM", help="wire diameter d [mm] (required)")
    dia = p.add_mutually_exclusive_group()
    dia.add_argument("--mean-diameter-mm", type=float, metavar="MM", help="mean coil diameter D [mm]")
    dia.add_argument("--outer-diameter-mm", type=float, metavar="MM", help="outer coil diameter D + d [mm]")
    p.add_argument("--active-coils", type=float, metavar="N", help="active coils N_a [-] (required)")
    p.add_argument("--ends", default="squared-ground", metavar="TYPE",
                   help=f"end type: {' | '.join(spring.END_TYPES)} (default squared-ground)")
    p.add_argument("--end-support", default="flat-parallel", metavar="TYPE",
                   help=f"buckling end condition: {' | '.join(spring.END_SUPPORTS)} "
                        "(default flat-parallel, alpha = 0.5)")
    p.add_argument("--free-length-mm", type=float, metavar="MM", help="free length L0 [mm] (required)")
    w = p.add_argument_group("working range (one way)")
    w.add_argument("--min-force-n", "--min-force-N", dest="min_force_n", type=float, metavar="N",
                   help="smallest working force F1 [N]")
    w.add_argument("--max-force-n", "--max-force-N", dest="max_force_n", type=float, metavar="N",
                   help="largest working force F2 [N]")
    w.add_argument("--min-deflection-mm", type=float, metavar="MM",
                   help="smallest working deflection from the free length [mm]")
    w.add_argument("--max-deflection-mm", type=float, metavar="MM",
                   help="largest working deflection from the free length [mm]")
    w.add_argument("--length-1-mm", type=float, metavar="MM", help="working length L1 (longer, less loaded) [mm]")
    w.add_argument("--length-2-mm", type=float, metavar="MM", help="working length L2 (shorter, most loaded) [mm]")
    w.add_argument("--force-n", type=float, metavar="N", help="one static load: force [N]")
    w.add_argument("--deflection-mm", type=float, metavar="MM", help="one static load: deflection [mm]")
    w.add_argument("--length-mm", type=float, metavar="MM", help="one static load: loaded length [mm]")
    m = p.add_argument_group("material data (override the table)")
    m.add_argument("--shear-modulus-gpa", type=float, metavar="GPA", help="G [GPa] (default: the material's)")
    m.add_argument("--youngs-modulus-gpa", type=float, metavar="GPA", help="E [GPa] (default: the material's)")
    m.add_argument("--density-kg-m3", type=float, metavar="KG_M3", help="density [kg/m³] (default: the material's)")
    p.add_argument("--stress-factor", default="bergstrasser", choices=("bergstrasser", "wahl"),
                   help="curvature correction of the shear stress (default bergstrasser, Eq. 40)")
    p.add_argument("--fatigue", default="goodman", choices=spring.FATIGUE_CRITERIA,
                   help="fatigue criterion with Zimmerli data (default goodman)")
    p.add_argument("--peened", action="store_true", help="shot-peened wire (Zimmerli peened data)")
    p.add_argument("--loading", choices=("static", "dynamic"),
                   help="for the EN 13906-1 coil gap: dynamic = 1.5 x the static gap (default: dynamic for a "
                        "working range, static for one load)")
    p.add_argument("--forcing-frequency-hz", "--forcing-frequency-Hz", dest="forcing_frequency_hz", type=float,
                   metavar="HZ", help="highest forcing frequency, to check the surge frequency against [Hz]")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)
    # the old mixed-case spellings stay accepted but are not advertised
    _hide_aliases(p, ("--min-force-N", "--max-force-N", "--forcing-frequency-Hz"))


def _hide_aliases(parser, aliases):
    """Drop old spellings from ``--help`` while keeping them accepted."""
    class _Fmt(argparse.HelpFormatter):
        def _format_action_invocation(self, action):
            shown = [o for o in action.option_strings if o not in aliases]
            if not action.option_strings or shown == action.option_strings:
                return super()._format_action_invocation(action)
            copy = argparse.Action(shown, action.dest, nargs=action.nargs, metavar=action.metavar)
            return super()._format_action_invocation(copy)
    parser.formatter_class = _Fmt


def _required(name: str, value):
    if value is None:
        raise UserError(f"missing --{name}")
    return value


def _positive(name: str, value):
    if value is None:
        return None
    if not math.isfinite(value) or value <= 0:
        raise UserError(f"--{name} must be a positive number, got {value:g}")
    return value


def _size_mm(name: str, value):
    """A length option [mm] within the spring model's size range (spring.GEOMETRY_SIZE_RANGE_M)."""
    if value is None:
        return None
    lo, hi = (x / MM for x in spring.GEOMETRY_SIZE_RANGE_M)
    if math.isfinite(value) and value != 0 and not lo <= abs(value) <= hi:
        raise UserError(f"--{name} {value:g} mm: allowed {lo:g} to {hi:g} mm (the option is in millimetres)")
    return value


def _nonnegative(name: str, value):
    if value is None:
        return None
    if not math.isfinite(value) or value < 0:
        raise UserError(f"--{name} must be zero or positive, got {value:g}")
    return value


def _material(args) -> spring.SpringMaterial:
    mat = spring.get_material(args.material)
    changes, notes = {}, []
    for opt, field, scale, unit in (("shear_modulus_gpa", "shear_modulus_Pa", GPA, "GPa"),
                                    ("youngs_modulus_gpa", "youngs_modulus_Pa", GPA, "GPa"),
                                    ("density_kg_m3", "density_kg_m3", 1.0, "kg/m^3")):
        v = getattr(args, opt)
        if v is not None:
            _positive(opt.replace("_", "-"), v)
            lo, hi = DENSITY_RANGE_KG_M3 if opt == "density_kg_m3" else MODULUS_RANGE_GPA
            if not lo <= v <= hi:
                raise UserError(f"--{opt.replace('_', '-')} {v:g}: allowed {lo:g} to {hi:g} {unit}")
            changes[field] = v * scale
            notes.append(f"{field.split('_Pa')[0].split('_kg')[0]} {v:g} {unit} given by --{opt.replace('_', '-')}")
    if not changes:
        return mat
    return dataclasses.replace(mat, **changes, source="; ".join(notes) + "; otherwise " + mat.source)


def _geometry(args) -> spring.SpringGeometry:
    mat = _material(args)
    if args.ends not in spring.END_TYPES:
        raise UserError(f"--ends: unknown end type {args.ends!r}; known: "
                        f"{', '.join(spring.END_TYPES)}")
    if args.end_support not in spring.END_SUPPORTS:
        raise UserError(f"--end-support: unknown end support {args.end_support!r}; known: "
                        f"{', '.join(spring.END_SUPPORTS)}")
    for name in ("wire_diameter_mm", "mean_diameter_mm", "outer_diameter_mm", "free_length_mm"):
        _size_mm(name.replace("_", "-"), getattr(args, name))
    d = _positive("wire-diameter-mm", _required("wire-diameter-mm", args.wire_diameter_mm)) * MM
    if args.mean_diameter_mm is None and args.outer_diameter_mm is None:
        raise UserError("missing coil diameter: give --mean-diameter-mm or --outer-diameter-mm")
    if args.mean_diameter_mm is not None:
        D = _positive("mean-diameter-mm", args.mean_diameter_mm) * MM
    else:
        D = _positive("outer-diameter-mm", args.outer_diameter_mm) * MM - d
    if D / d <= 1.0:
        raise UserError(f"spring index C = D/d = {D / d:.3g} must be above 1 "
                        f"(mean diameter {D / MM:g} mm, wire {d / MM:g} mm)")
    na = _positive("active-coils", _required("active-coils", args.active_coils))
    if na < MIN_ACTIVE_COILS:
        raise UserError(f"--active-coils {na:g}: a helical spring has at least {MIN_ACTIVE_COILS:g} active coil "
                        f"(Shigley recommends 3 to 15)")
    L0 = _positive("free-length-mm", _required("free-length-mm", args.free_length_mm)) * MM
    return spring.SpringGeometry(mat, args.ends, d, D, na, L0, args.end_support)


_WAYS = {
    "forces": ("min_force_n", "max_force_n"),
    "deflections": ("min_deflection_mm", "max_deflection_mm"),
    "lengths": ("length_1_mm", "length_2_mm"),
    "force": ("force_n",),
    "deflection": ("deflection_mm",),
    "length": ("length_mm",),
}


def _flag(dest):
    return "--" + dest.replace("_", "-")


def _range(args, geometry) -> tuple[dict, str]:
    """The working range as spring_report's deflections [m] (and how it was given)."""
    for keys in _WAYS.values():
        for key in keys:
            if key.endswith("_mm"):
                _size_mm(key.replace("_", "-"), getattr(args, key))
    given = {way: [getattr(args, k) for k in keys] for way, keys in _WAYS.items()}
    used = [way for way, vals in given.items() if any(v is not None for v in vals)]
    if not used:
        raise UserError("missing working range: give --min-force-n/--max-force-n, "
                        "--min-deflection-mm/--max-deflection-mm, --length-1-mm/--length-2-mm, "
                        "or one load (--force-n, --deflection-mm or --length-mm)")
    if len(used) > 1:
        raise UserError(f"give the working range one way, not {' and '.join(used)} "
                        f"({', '.join(_flag(k) for w in used for k, v in zip(_WAYS[w], given[w]) if v is not None)})")
    way = used[0]
    vals = given[way]
    if any(v is None for v in vals):
        raise UserError(f"{' and '.join(_flag(k) for k in _WAYS[way])} must be given together")
    for key in ("min_force_n", "max_force_n", "force_n"):
        v = getattr(args, key)
        if v is not None and abs(v) > MAX_FORCE_N:
            raise UserError(f"{_flag(key)} {v:g} N: more than {MAX_FORCE_N:g} N")
    k = geometry.rate_N_per_m
    L0 = geometry.free_length_m
    if way == "forces":
        f1, f2 = _nonnegative("min-force-n", vals[0]), _positive("max-force-n", vals[1])
        if f1 > f2:
            raise UserError(f"--min-force-n {f1:g} N must not exceed --max-force-n {f2:g} N")
        y1, y2 = f1 / k, f2 / k
    elif way == "deflections":
        y1 = _nonnegative("min-deflection-mm", vals[0]) * MM
        y2 = _positive("max-deflection-mm", vals[1]) * MM
        if y1 > y2:
            raise UserError(f"--min-deflection-mm {vals[0]:g} must not exceed --max-deflection-mm {vals[1]:g}")
    elif way == "lengths":
        l1, l2 = _positive("length-1-mm", vals[0]) * MM, _positive("length-2-mm", vals[1]) * MM
        if l1 > L0 * (1 + 1e-12):
            raise UserError(f"--length-1-mm {vals[0]:g} is longer than the free length {L0 / MM:g} mm")
        if l2 > l1:
            raise UserError(f"--length-2-mm {vals[1]:g} must not exceed --length-1-mm {vals[0]:g} (L2 is the "
                            "shorter, more loaded length; did you swap them?)")
        y1, y2 = max(L0 - l1, 0.0), L0 - l2
    elif way == "force":
        y1 = y2 = _positive("force-n", vals[0]) / k
    elif way == "deflection":
        y1 = y2 = _positive("deflection-mm", vals[0]) * MM
    else:
        l = _positive("length-mm", vals[0]) * MM
        if l >= L0:
            raise UserError(f"--length-mm {vals[0]:g} must be shorter than the free length {L0 / MM:g} mm")
        y1 = y2 = L0 - l
    if y2 <= 0:
        raise UserError("the largest working deflection must be above zero")
    return {"min_deflection_m": y1, "max_deflection_m": y2}, way


def _limits(stress_factor: str, fatigue: str, *, warn: bool, forcing_hz) -> ConstraintsConfig:
    """The calculator's limits for the registry's spring rows: what FAILs (``warn=False``) or WARNs.

    FAIL: yield at the largest force, fatigue and buckling at a safety of 1, no deflection past solid
    (clash allowance 0), the EN 13906-1 coil gaps, surge at :data:`balancecam.spring.SURGE_RATIO` × the
    forcing frequency. WARN: Shigley's recommended ranges (sec. 10-7): clash allowance
    :data:`~balancecam.spring.CLASH_ALLOWANCE`, safety :data:`~balancecam.spring.SOLID_SAFETY` when closed
    solid, index :data:`~balancecam.spring.INDEX_RANGE`.
    """
    lo, hi = spring.INDEX_RANGE if warn else (1.0, math.inf)
    return dataclasses.replace(
        ConstraintsConfig(), stress_correction=stress_factor, fatigue_criterion=fatigue,
        static_safety_factor=spring.SOLID_SAFETY if warn else 1.0, fatigue_safety_factor=1.0,
        buckling_safety_factor=1.0, clash_allowance=spring.CLASH_ALLOWANCE if warn else 0.0,
        en13906_coil_gaps=True, min_spring_index=lo, max_spring_index=hi,
        min_surge_ratio=spring.SURGE_RATIO if forcing_hz is not None else 0.0)


def spring_quantities(report: dict, geometry: spring.SpringGeometry, lim: ConstraintsConfig, *, peened: bool,
                      loading: str, forcing_hz=None) -> dict:
    """The registry's spring quantities (:func:`balancecam.constraints.design_quantities`) of a working range.

    The working range F1 -> F2 is the mechanism's preload (F1) and lift (the deflection s2 − s1); the
    highest forcing frequency takes the place of the lift's top harmonic at top speed. Of ``lim`` the
    quantities read only the stress correction and the fatigue criterion, which the FAIL and the WARN
    limits of :func:`_limits` share.
    """
    y1, y2 = report["min_deflection_m"], report["max_deflection_m"]
    return cons.design_quantities(
        d=geometry.wire_diameter_m, D=geometry.mean_diameter_m, Na=geometry.active_coils,
        L0=geometry.free_length_m, preload_N=report["min_force_N"], rate_N_per_m=report["rate_N_per_m"],
        lift_min_m=0.0, lift_max_m=y2 - y1, force_min_N=report["min_force_N"], force_max_N=report["max_force_N"],
        material=geometry.material, ends=geometry.ends, end_condition=geometry.end_support, peened=peened, lim=lim,
        nominal_wire_m=geometry.wire_diameter_m, top_harmonic_Hz=math.nan if forcing_hz is None else forcing_hz,
        hw=None, dynamic_coil_gaps=loading == "dynamic")


#: The calculator's checks: (name, registry row, WARN only, what it says). ``solid`` and
#: ``clash_allowance`` are one row at two limits, as are ``yield`` and ``set_at_solid``'s stress rows.
CHECKS = (
    ("solid", "spring_clash_allowance", False, "no deflection past solid: (L0 − Ls)/s2 − 1"),
    ("coil_gap", "spring_coil_gap_m", False, "sum of coil gaps at L2 ≥ EN 13906-1 S_a"),
    ("yield", "spring_max_shear_stress_Pa", False, "shear stress at F2 ≤ S_sy"),
    ("fatigue", "spring_fatigue_safety_factor", False, "fatigue safety (Zimmerli data)"),
    ("buckling", "spring_buckling_safety", False, "buckling deflection over s2 (Eq. 32)"),
    ("surge", "spring_surge_ratio", False, "surge frequency over the forcing frequency"),
    ("min_force", "spring_min_force_N", False, "the spring stays compressed: F1 ≥ 0"),
    ("index", ("spring_index_min", "spring_index_max"), True, "spring index D/d, recommended range"),
    ("clash_allowance", "spring_clash_allowance", True, "clash allowance (F_solid/F2 − 1), recommended"),
    ("set_at_solid", "spring_solid_shear_stress_Pa", True, "shear stress at solid ≤ S_sy / 1.2: no set when closed"),
)


def checks(report: dict, geometry: spring.SpringGeometry, *, loading: str, forcing_hz=None,
           stress_factor: str = "bergstrasser", fatigue: str = "goodman", peened: bool = False) -> list[dict]:
    """PASS / FAIL / WARN lines of a spring report: the registry's spring rows with the calculator's limits.

    Parameters
    ----------
    report : dict
        :func:`balancecam.spring_sheet.spring_report`.
    geometry : balancecam.spring.SpringGeometry
    loading : {"static", "dynamic"}
        For the EN 13906-1 minimum sum of coil gaps (dynamic: 1.5 x).
    forcing_hz : float, optional
        Highest forcing frequency [Hz] (no surge check without it).
    stress_factor, fatigue, peened
        The stress correction, fatigue criterion and wire finish of the report.

    Returns
    -------
    list of dict
        ``name, status ("PASS"|"FAIL"|"WARN"), value, limit, unit, row, text``: each a row of
        :data:`balancecam.constraints.REGISTRY` (``row``) evaluated by
        :func:`balancecam.constraints.spring_records` with the limits of :func:`_limits`, value and limit in
        the row's unit; ``coils`` (Shigley's 3-15 active coils) is the one recommendation no row states
        (the NLP bounds the coils as a design variable).
        FAIL: the spring cannot do the job; WARN: outside Shigley's recommended ranges.
    """
    lims = {warn: _limits(stress_factor, fatigue, warn=warn, forcing_hz=forcing_hz) for warn in (False, True)}
    q = spring_quantities(report, geometry, lims[False], peened=peened, loading=loading, forcing_hz=forcing_hz)
    recs = {warn: cons.spring_records(q, lim) for warn, lim in lims.items()}
    out = []
    for name, rows, warn, text in CHECKS:
        rows = (rows,) if isinstance(rows, str) else rows
        if name == "fatigue" and report["fatigue_safety_factor"] is None:
            continue   # one static load: no stress amplitude, no fatigue
        got = [recs[warn][r] for r in rows if r in recs[warn]]
        if not got:
            continue   # disabled (no forcing frequency: no surge check)
        ok = all(r["satisfied"] for r in got)
        value = _finite_or_none(got[0]["value"])
        limit = got[0]["limit"] if len(got) == 1 else [r["limit"] for r in got]
        f, unit = got[0]["show_factor"], got[0]["show_unit"]
        shown = " / ".join(("≤ " if r["kind"] == "max" else "≥ ") + f"{r['limit'] * f:.4g}" for r in got)
        value_text = "inf" if value is None else f"{value * f:.4g}"
        more = _DETAILS.get(name, lambda r, lo: "")(report, loading)
        out.append({"name": name, "status": "PASS" if ok else ("WARN" if warn else "FAIL"), "value": value,
                    "limit": limit, "unit": got[0]["unit"], "row": rows[0] if len(rows) == 1 else list(rows),
                    "text": f"{text}: {value_text} {unit} {shown} {unit}".replace("  ", " ").rstrip()
                            + (f" ({more})" if more else "")})
    lo, hi = spring.ACTIVE_COILS_RANGE
    out.append({"name": "coils", "status": "PASS" if lo <= report["active_coils"] <= hi else "WARN",
                "value": report["active_coils"], "limit": [lo, hi], "unit": "-", "row": None,
                "text": f"active coils {report['active_coils']:g} (recommended {lo:g}-{hi:g})"})
    return out


#: What each check's line adds from the report (lengths in mm, the safeties the sheet shows).
_DETAILS = {
    "solid": lambda r, loading: (f"s2 {r['max_deflection_m'] / MM:.3f} mm, L2 = "
                                 f"{(r['free_length_m'] - r['max_deflection_m']) / MM:.3f} mm; "
                                 f"{(r['free_length_m'] - r['solid_length_m']) / MM:.3f} mm to solid, "
                                 f"Ls = {r['solid_length_m'] / MM:.3f} mm"),
    "coil_gap": lambda r, loading: loading,
    "yield": lambda r, loading: f"static safety {r['static_safety_factor']:.3g}",
    "fatigue": lambda r, loading: f"{r['fatigue_criterion']}, {'peened' if r['peened'] else 'unpeened'}",
    "buckling": lambda r, loading: (f"buckling deflection {r['critical_deflection_m'] / MM:.3f} mm, {r['end_support']}"
                                    if r["critical_deflection_m"] is not None else
                                    f"absolutely stable: {r['end_support']}, L0 below "
                                    f"{r['stable_free_length_m'] / MM:.1f} mm"),
    "surge": lambda r, loading: f"surge frequency {r['surge_frequency_Hz']:.1f} Hz",
    "set_at_solid": lambda r, loading: f"safety at solid {r['solid_safety_factor']:.3g}",
}


def _finite_or_none(x):
    """``x`` as a float, ``None`` for an infinite value (an absolutely stable spring: JSON has no inf)."""
    x = float(x)
    return x if math.isfinite(x) else None


#: (label, key, scale, unit, format) rows of the readable sheet.
_TABLE = (
    ("material", "material", None, "", "s"),
    ("ends / support", None, None, "", "s"),
    ("wire diameter d", "wire_diameter_m", 1e3, "mm", ".4g"),
    ("mean / outer / inner diameter", ("mean_diameter_m", "outer_diameter_m", "inner_diameter_m"),
     1e3, "mm", ".4g"),
    ("active / total coils", ("active_coils", "total_coils"), 1.0, "", ".4g"),
    ("free / solid length L0 / Ls", ("free_length_m", "solid_length_m"), 1e3, "mm", ".4g"),
    ("pitch", "pitch_m", 1e3, "mm", ".4g"),
    ("rate R (Eq. 47)", "rate_N_per_m", 1e-3, "N/mm", ".4g"),
    ("rate with direct shear (Eq. 46)", "rate_with_direct_shear_N_per_m", 1e-3, "N/mm", ".4g"),
    ("spring index C", "spring_index", 1.0, "", ".4g"),
    ("Wahl / Bergstraesser factor", ("wahl_factor", "bergstrasser_factor"), 1.0, "", ".4f"),
    ("force F1 / F2", ("min_force_N", "max_force_N"), 1.0, "N", ".4g"),
    ("deflection s1 / s2", ("min_deflection_m", "max_deflection_m"), 1e3, "mm", ".4g"),
    ("length L1 / L2", ("length_1_m", "length_2_m"), 1e3, "mm", ".4g"),
    ("shear stress at F1 / F2", ("min_shear_stress_Pa", "max_shear_stress_Pa"), 1e-6, "MPa", ".4g"),
    ("static safety at F2", "static_safety_factor", 1.0, "", ".3g"),
    ("force at solid", "solid_force_N", 1.0, "N", ".4g"),
    ("shear stress at solid", "solid_shear_stress_Pa", 1e-6, "MPa", ".4g"),
    ("static safety at solid", "solid_safety_factor", 1.0, "", ".3g"),
    ("clash allowance xi", "clash_allowance", 1.0, "", ".3g"),
    ("fatigue safety (selected)", "fatigue_safety_factor", 1.0, "", ".3g"),
    ("critical (buckling) deflection", "critical_deflection_m", 1e3, "mm", ".4g"),
    ("stable free length", "stable_free_length_m", 1e3, "mm", ".4g"),
    ("surge frequency", "surge_frequency_Hz", 1.0, "Hz", ".4g"),
    ("mass (total coils)", "mass_kg", 1e3, "g", ".4g"),
    ("stored energy F1 -> F2", "stored_energy_J", 1.0, "J", ".4g"),
)


def material_lines(report: dict, material: spring.SpringMaterial) -> list[str]:
    """The material data used, with its band and source."""
    band = material.band(report["wire_diameter_m"])
    return [
        f"material data used: {material.name}",
        f"  G {report['shear_modulus_Pa'] / GPA:.4g} GPa, E {report['youngs_modulus_Pa'] / GPA:.4g} GPa, "
        f"density {report['density_kg_m3']:.0f} kg/m³",
        f"  S_ut = A / d^m, A {band.A_MPa_mm:g} MPa·mm^m, m {band.m:g}, for d {band.d_min_m / MM:g}-"
        f"{band.d_max_m / MM:g} mm: S_ut {report['tensile_strength_Pa'] / 1e6:.0f} MPa at d "
        f"{report['wire_diameter_m'] / MM:g} mm; S_sy = {material.torsional_yield_fraction:g} S_ut "
        f"= {report['torsional_yield_Pa'] / 1e6:.0f} MPa",
        f"  source: {material.source}",
    ]


def format_table(report: dict) -> str:
    """Readable two-column table of a :func:`~balancecam.spring_sheet.spring_report`."""
    lines = []
    for label, key, scale, unit, fmt in _TABLE:
        if key is None:
            text = f"{report['ends']} / {report['end_support']}"
        elif isinstance(key, tuple):
            if any(report.get(k) is None for k in key):
                continue
            text = " / ".join(format(report[k] * scale, fmt) for k in key)
        elif report.get(key) is None:
            text, unit = ({"critical_deflection_m": "none (absolutely stable)",
                           "fatigue_safety_factor": "n/a (one static load)"}.get(key, "-")), ""
        elif scale is None:
            text = str(report[key])
        else:
            text = format(report[key] * scale, fmt)
        if key == "fatigue_safety_factor" and report[key] is not None:
            label = (f"fatigue safety ({report['fatigue_criterion']}, "
                     f"{'peened' if report['peened'] else 'unpeened'})")
            others = ", ".join(f"{c} {v:.3g}" for c, v in report["fatigue_safety_factors"].items())
            text = f"{text}   [{others}]"
        lines.append(f"{label:<34} {text} {unit}".rstrip())
    if report["warnings"]:
        lines.append("warnings:")
        lines.extend(f"  - {w}" for w in report["warnings"])
    else:
        lines.append("warnings: none")
    return "\n".join(lines)


def run(args) -> int:
    geometry = _geometry(args)
    working, way = _range(args, geometry)
    if args.forcing_frequency_hz is not None:
        _positive("forcing-frequency-hz", args.forcing_frequency_hz)
    report = spring_report(
        geometry, stress_factor=args.stress_factor, fatigue_criterion=args.fatigue,
        peened=args.peened, forcing_frequency_Hz=args.forcing_frequency_hz, **working)
    L0 = report["free_length_m"]
    report["length_1_m"] = L0 - report["min_deflection_m"]
    report["length_2_m"] = L0 - report["max_deflection_m"]
    report["rate_N_per_mm"] = report["rate_N_per_m"] * 1e-3
    report["working_range_given_as"] = way
    loading = args.loading or ("static" if way in ("force", "deflection", "length") else "dynamic")
    report["material_source"] = geometry.material_data.source
    report["material_name"] = geometry.material_data.name
    report["checks"] = checks(report, geometry, loading=loading, forcing_hz=args.forcing_frequency_hz,
                              stress_factor=args.stress_factor, fatigue=args.fatigue, peened=args.peened)
    failed = [c["name"] for c in report["checks"] if c["status"] == "FAIL"]
    report["verdict"] = "FAIL" if failed else "PASS"
    if args.json:
        print(json.dumps(report, indent=2, allow_nan=False))
    else:
        print(format_table(report))
        print("\n".join(material_lines(report, geometry.material_data)))
        print("checks:")
        for c in report["checks"]:
            print(f"  {c['status']:<4}  {c['name']:<15s} {c['text']}")
        print(f"{report['verdict']}: " + ("every check passes" if not failed else "fails " + ", ".join(failed)))
    return 1 if failed else 0
