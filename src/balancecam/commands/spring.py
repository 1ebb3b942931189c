"""``balancecam spring``: a helical compression spring calculator.

All the physics is in :mod:`balancecam.spring`; this module converts the
options (millimetres at the edge) to SI, calls :func:`~balancecam.spring.spring_report`
and prints either one JSON object (``--json``) or a readable table.
"""

from __future__ import annotations

import json
import math

from .. import spring
from ..errors import UserError

MM = 1e-3


def register(subparsers):
    p = subparsers.add_parser(
        "spring",
        help="rate, stresses, safety factors, buckling and surge of a compression spring",
        description=(
            "Helical compression spring calculator (thesis Eq. 32-48, Shigley ch. 10): "
            "rate, stress factors, static and fatigue safety (Zimmerli data), solid length, "
            "buckling, surge frequency, mass and stored energy over a working range given "
            "as forces or as deflections from the free length."))
    p.add_argument("--material", default="music_wire",
                   help=f"wire material: {', '.join(spring.MATERIALS)} (default music_wire)")
    p.add_argument("--wire-diameter-mm", type=float, help="wire diameter d [mm] (required)")
    dia = p.add_mutually_exclusive_group()
    dia.add_argument("--mean-diameter-mm", type=float, help="mean coil diameter D [mm]")
    dia.add_argument("--outer-diameter-mm", type=float, help="outer coil diameter D + d [mm]")
    p.add_argument("--active-coils", type=float, help="active coils N_a [-] (required)")
    p.add_argument("--ends", default="squared-ground",
                   help=f"end type: {' | '.join(spring.END_TYPES)} (default squared-ground)")
    p.add_argument("--end-support", default="flat-parallel",
                   help=f"buckling end condition: {' | '.join(spring.END_SUPPORTS)} "
                        "(default flat-parallel, alpha = 0.5)")
    p.add_argument("--free-length-mm", type=float, help="free length L_0 [mm] (required)")
    p.add_argument("--min-force-N", type=float, help="smallest working force [N]")
    p.add_argument("--max-force-N", type=float, help="largest working force [N]")
    p.add_argument("--min-deflection-mm", type=float,
                   help="smallest working deflection from the free length [mm]")
    p.add_argument("--max-deflection-mm", type=float,
                   help="largest working deflection from the free length [mm]")
    p.add_argument("--stress-factor", default="bergstrasser", choices=("bergstrasser", "wahl"),
                   help="curvature correction of the shear stress (default bergstrasser, Eq. 40)")
    p.add_argument("--fatigue", default="goodman", choices=spring.FATIGUE_CRITERIA,
                   help="fatigue criterion with Zimmerli data (default goodman)")
    p.add_argument("--peened", action="store_true", help="shot-peened wire (Zimmerli peened data)")
    p.add_argument("--forcing-frequency-Hz", type=float,
                   help="highest forcing frequency, to check the surge frequency against")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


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


def _nonnegative(name: str, value):
    if value is None:
        return None
    if not math.isfinite(value) or value < 0:
        raise UserError(f"--{name} must be zero or positive, got {value:g}")
    return value


def _geometry(args) -> spring.SpringGeometry:
    spring.get_material(args.material)
    if args.ends not in spring.END_TYPES:
        raise UserError(f"--ends: unknown end type {args.ends!r}; known: "
                        f"{', '.join(spring.END_TYPES)}")
    if args.end_support not in spring.END_SUPPORTS:
        raise UserError(f"--end-support: unknown end support {args.end_support!r}; known: "
                        f"{', '.join(spring.END_SUPPORTS)}")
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
    L0 = _positive("free-length-mm", _required("free-length-mm", args.free_length_mm)) * MM
    return spring.SpringGeometry(args.material, args.ends, d, D, na, L0, args.end_support)


def _range(args) -> dict:
    f_min = _nonnegative("min-force-N", args.min_force_N)
    f_max = _positive("max-force-N", args.max_force_N)
    y_min = _nonnegative("min-deflection-mm", args.min_deflection_mm)
    y_max = _positive("max-deflection-mm", args.max_deflection_mm)
    forces = f_min is not None or f_max is not None
    defls = y_min is not None or y_max is not None
    if forces and defls:
        raise UserError("give the working range as --min-force-N/--max-force-N or as "
                        "--min-deflection-mm/--max-deflection-mm, not both")
    if forces and (f_min is None or f_max is None):
        raise UserError("--min-force-N and --max-force-N must be given together")
    if defls and (y_min is None or y_max is None):
        raise UserError("--min-deflection-mm and --max-deflection-mm must be given together")
    if not (forces or defls):
        raise UserError("missing working range: give --min-force-N/--max-force-N or "
                        "--min-deflection-mm/--max-deflection-mm")
    if forces:
        return {"min_force_N": f_min, "max_force_N": f_max}
    return {"min_deflection_m": y_min * MM, "max_deflection_m": y_max * MM}


#: (label, key, scale, unit, format) rows of the readable table.
_TABLE = (
    ("material", "material", None, "", "s"),
    ("ends / support", None, None, "", "s"),
    ("wire diameter d", "wire_diameter_m", 1e3, "mm", ".4g"),
    ("mean / outer / inner diameter", ("mean_diameter_m", "outer_diameter_m", "inner_diameter_m"),
     1e3, "mm", ".4g"),
    ("active / total coils", ("active_coils", "total_coils"), 1.0, "", ".4g"),
    ("free / solid length", ("free_length_m", "solid_length_m"), 1e3, "mm", ".4g"),
    ("pitch", "pitch_m", 1e3, "mm", ".4g"),
    ("rate k (Eq. 47)", "rate_N_per_m", 1e-3, "kN/m", ".4g"),
    ("rate with direct shear (Eq. 46)", "rate_with_direct_shear_N_per_m", 1e-3, "kN/m", ".4g"),
    ("spring index C", "spring_index", 1.0, "", ".4g"),
    ("Wahl / Bergstraesser factor", ("wahl_factor", "bergstrasser_factor"), 1.0, "", ".4f"),
    ("tensile strength S_ut", "tensile_strength_Pa", 1e-6, "MPa", ".4g"),
    ("torsional yield S_sy", "torsional_yield_Pa", 1e-6, "MPa", ".4g"),
    ("force min / max", ("min_force_N", "max_force_N"), 1.0, "N", ".4g"),
    ("deflection min / max", ("min_deflection_m", "max_deflection_m"), 1e3, "mm", ".4g"),
    ("shear stress min / max", ("min_shear_stress_Pa", "max_shear_stress_Pa"), 1e-6, "MPa", ".4g"),
    ("static safety at max force", "static_safety_factor", 1.0, "", ".3g"),
    ("force at solid", "solid_force_N", 1.0, "N", ".4g"),
    ("shear stress at solid", "solid_shear_stress_Pa", 1e-6, "MPa", ".4g"),
    ("static safety at solid", "solid_safety_factor", 1.0, "", ".3g"),
    ("clash allowance xi", "clash_allowance", 1.0, "", ".3g"),
    ("fatigue safety (selected)", "fatigue_safety_factor", 1.0, "", ".3g"),
    ("critical deflection", "critical_deflection_m", 1e3, "mm", ".4g"),
    ("stable free length", "stable_free_length_m", 1e3, "mm", ".4g"),
    ("surge frequency", "surge_frequency_Hz", 1.0, "Hz", ".4g"),
    ("mass (total coils)", "mass_kg", 1e3, "g", ".4g"),
    ("stored energy min->max", "stored_energy_J", 1.0, "J", ".4g"),
)


def format_table(report: dict) -> str:
    """Readable two-column table of a :func:`~balancecam.spring.spring_report`."""
    lines = []
    for label, key, scale, unit, fmt in _TABLE:
        if key is None:
            text = f"{report['ends']} / {report['end_support']}"
        elif isinstance(key, tuple):
            text = " / ".join(format(report[k] * scale, fmt) for k in key)
        elif report[key] is None:
            text, unit = ("none (absolutely stable)" if key == "critical_deflection_m" else "-"), ""
        elif scale is None:
            text = str(report[key])
        else:
            text = format(report[key] * scale, fmt)
        if key == "fatigue_safety_factor":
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
    working = _range(args)
    if args.forcing_frequency_Hz is not None:
        _positive("forcing-frequency-Hz", args.forcing_frequency_Hz)
    report = spring.spring_report(
        geometry, stress_factor=args.stress_factor, fatigue_criterion=args.fatigue,
        peened=args.peened, forcing_frequency_Hz=args.forcing_frequency_Hz, **working)
    if args.json:
        print(json.dumps(report, indent=2, allow_nan=False))
    else:
        print(format_table(report))
    return 0
