"""``balancecam simulate``: the engine's torque and crank speed over one cycle."""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import UserError, warn
from ..output import check_out
from ..problem import load_problem
from ..simulate import flywheel_study, simulate, write_simulation


def register(subparsers):
    p = subparsers.add_parser(
        "simulate", help="engine torque components and crank speed over one cycle",
        description="Run the engine model of PROBLEM.toml ([engine] section) and the periodic crank speed; "
                    "write engine.csv, summary.json and plots (pressure, p–V, torque, speed).")
    p.add_argument("problem", metavar="PROBLEM.toml", help="problem file")
    p.add_argument("--out", metavar="DIR", help="result folder (default: results/<problem name>/)")
    p.add_argument("--flywheel-scale", type=float, metavar="X",
                   help="multiply the flywheel inertia by X (1 = as given, 0 = none); overrides engine.flywheel_scale")
    p.add_argument("--flywheel-study", action="store_true",
                   help="also simulate flywheel scales 1.0, 0.8, 0.6, 0.4, 0.2 and 0 (thesis Fig. 57–58)")
    p.set_defaults(func=run)


def performance_lines(s: dict) -> list[str]:
    """Brake, indicated and friction figures of a simulation summary, and the load target's result."""
    brake = (f"brake power {s['brake_power_W']:.0f} W (torque {s['brake_torque_Nm']:.3g} N m, "
             f"BMEP {s['bmep_Pa'] / 1e5:.2f} bar)")
    if s["source"] != "model":
        return [f"  a measured torque (engine.source = \"{s['source']}\"): no brake, indicated or friction figures; "
                f"its cycle mean {s['brake_torque_Nm']:.3g} N m is the load it balances"]
    lines = [f"  {brake}, IMEP {s['imep_Pa'] / 1e5:.2f} bar, friction power {s['friction_power_W']:.0f} W "
             f"(FMEP {s['fmep_Pa'] / 1e5:.2f} bar), mechanical efficiency {s['mechanical_efficiency']:.3f} "
             f"({100 * (1 - s['mechanical_efficiency']):.0f} % of the indicated work lost to friction)"]
    t = s.get("load_target")
    if t:
        unit, scale = {"brake_power_W": ("W", 1.0), "brake_torque_Nm": ("N m", 1.0), "imep_Pa": ("bar", 1e-5)}[t["key"]]
        var = t["variable"].rsplit(".", 1)[-1]
        shown = f"{t['value']:.0f} Pa" if var == "intake_pressure_Pa" else f"{t['value']:.4g}"
        lines.append(f"  load target {t['key']} = {t['target'] * scale:g} {unit}: achieved {t['achieved'] * scale:.5g} "
                     f"{unit} ({100 * t['relative_error']:+.3f} %) with {t['variable']} = {shown}; full load "
                     f"{t['full_load'] * scale:.4g} {unit}")
    return lines


def friction_warning(engine, s: dict) -> str | None:
    """A one-line warning when the friction is implausible for the engine (None when it is plausible)."""
    c = s.get("friction_check")
    if not c or c["plausible"]:
        return None
    lo, hi = c["mechanical_efficiency_band"]
    f = engine.friction
    hint = ("a friction fmep correlation (engine.friction.model = \"fmep\")" if f.model == "components" else
            "the fmep coefficients")
    if f.model == "components" and f.piston_dry_coefficient > 0.5:
        hint += (f"; piston_dry_coefficient = {f.piston_dry_coefficient:g} is far above a lubricated "
                 "piston's (the GX120's 1.5 is an effective bench calibration, not a friction coefficient)")
    four_stroke = "" if s["cycle_deg"] == 720.0 else " (per 720°, as the correlation)"
    return (f"engine.friction: mechanical efficiency {c['mechanical_efficiency']:.2f} is implausible at "
            f"{s['speed_rpm']:g} rpm and IMEP {s['imep_Pa'] / 1e5:.2f} bar: FMEP "
            f"{c['ratio'] * c['reference_fmep_Pa'] / 1e5:.2f} bar{four_stroke} is {c['ratio']:.2g} x Heywood's correlation ({c['reference_fmep_Pa'] / 1e5:.2f} bar; 0.5-2 x it gives "
            f"{max(lo, 0.0):.2f}-{hi:.2f} here); check {hint}")


def run(args) -> int:
    if args.flywheel_scale is not None and not 0.0 <= args.flywheel_scale <= 1000.0:
        raise UserError(f"--flywheel-scale: must be from 0 to 1000, got {args.flywheel_scale:g}")
    problem = load_problem(args.problem)
    out = Path(args.out) if args.out else Path("results") / problem.name
    check_out(out)
    print(f"simulating {problem.name} ...", file=sys.stderr)
    try:
        result = simulate(problem, flywheel_scale=args.flywheel_scale)
    except (RuntimeError, FloatingPointError, ZeroDivisionError) as exc:  # numerics, not a user error type
        raise UserError(f"{args.problem}: the engine model does not solve for these [engine] values "
                        f"({' '.join(str(exc).split())[:100]}); check them") from None
    except ValueError as exc:
        if isinstance(exc, UserError):
            raise
        raise UserError(f"{args.problem}: the engine model does not solve for these [engine] values "
                        f"({' '.join(str(exc).split())[:100]}); check them") from None
    study = None
    if args.flywheel_study:
        print("flywheel study: scales 1.0 0.8 0.6 0.4 0.2 0.0 ...", file=sys.stderr)
        study = flywheel_study(problem)
    write_simulation(result, out, study=study)
    s = result.summary
    if s["stalled"]:
        print(f"{problem.name}: stalls at {s['stall_angle_deg']:.1f}° crank (inertia {s['inertia_kg_m2']:.4g} kg m²)")
    else:
        pressure = "" if s["source"] != "model" else \
            f"peak pressure {s['peak_pressure_Pa'] / 1e5:.1f} bar at {s['peak_pressure_deg']:.0f}°, "
        print(f"{problem.name}: {pressure}total torque peak {s['total_torque_peak_Nm']:.1f} N m, speed "
              f"{s['omega_min_rad_s']:.1f}–{s['omega_max_rad_s']:.1f} rad/s (std {s['omega_std_rad_s']:.2f}, "
              f"Cs {s['speed_fluctuation_coefficient']:.4f})")
    for line in performance_lines(s):
        print(line)
    warning = friction_warning(problem.engine, s)
    if warning:
        warn(warning)
    if study:
        for r in study:
            t = r.summary
            state = f"stalls at {t['stall_angle_deg']:.0f}°" if t["stalled"] else \
                f"min {t['omega_min_rad_s']:.1f} rad/s, std {t['omega_std_rad_s']:.2f}"
            print(f"  flywheel ×{t['flywheel_scale']:g}: {state}")
    print(f"wrote {out}/")
    return 0
