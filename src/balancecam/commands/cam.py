"""``balancecam cam LIFT.csv``: check any lift table and export it for laser cutting."""

from __future__ import annotations

import csv
import math
import re
import sys
from pathlib import Path

import numpy as np

from .. import cam, export, export_writers
from ..cam_check import lift_table_check
from ..elements.contact import CAM_MATERIALS
from ..errors import UserError
from ..output import check_out, result_dir, write_csv, write_json

HELP = "check a lift table (pressure angle, curvature, undercut, hub) and export the cam"
DESCRIPTION = """\
LIFT.csv has a header row and two columns: an angle and a lift. Accepted
headers (case-insensitive; "x [u]" and "x (u)" mean "x_u"): angle
cam_angle_deg | angle_deg | cam_angle | angle (cam degrees) or crank_angle_deg
(divided by --gear-ratio); lift lift_mm (millimetres) or lift_m (metres).
Lines starting with # are ignored. The table covers one cam turn; if it gives
both 0 and 360 deg the two lifts must agree, otherwise it is treated as
periodic and the jump from the last to the first row is reported. The lift is
interpolated by a periodic C2 cubic spline.

The cam's size is given by exactly one of --base-circle-mm (the textbooks'
base circle R_b: the smallest circle tangent to the cam surface, Norton) and
--prime-circle-mm (the pitch radius R0 of the roller centre at zero lift; for
a table whose smallest lift is 0 this is Norton's prime circle R_b + roller
radius). --base-radius-mm is the old name of --prime-circle-mm.

Every limit checked prints PASS or FAIL: pressure angle, smallest convex
radius of curvature, undercut, hub web (material between keyway and base
circle). Writes profile.csv, cam.png (coloured by pressure angle), check.json
and, unless the cam is undercut, cam.dxf, cam.svg and the workshop drawing
cam.pdf (+ cam_drawing.svg). Exit status 1 if any check fails; the files are
still written and marked (check.json "verdict", the drawings' title)."""

ANGLE_HEADERS = {"cam_angle_deg": 1.0, "angle_deg": 1.0, "cam_angle": 1.0, "angle": 1.0}
LIFT_HEADERS = {"lift_mm": 1e-3, "lift_m": 1.0}


def register(subparsers):
    p = subparsers.add_parser("cam", help=HELP, description=DESCRIPTION,
                              formatter_class=__import__("argparse").RawDescriptionHelpFormatter)
    p.add_argument("lift_csv", metavar="LIFT.csv", help="lift table (see description)")
    size = p.add_mutually_exclusive_group(required=True)
    size.add_argument("--base-circle-mm", type=float, metavar="MM",
                      help="base circle R_b: smallest cam-surface radius [mm]")
    size.add_argument("--prime-circle-mm", type=float, metavar="MM",
                      help="pitch radius R0 of the roller centre at zero lift [mm]")
    size.add_argument("--base-radius-mm", type=float, dest="prime_circle_mm", metavar="MM",
                      help="old name of --prime-circle-mm (the pitch radius at zero lift, not the base circle)")
    p.add_argument("--roller-radius-mm", type=float, required=True, metavar="MM", help="roller radius [mm]")
    p.add_argument("--offset-mm", type=float, default=0.0, metavar="MM", help="follower offset e [mm] (default 0)")
    p.add_argument("--gear-ratio", type=float, default=2.0, metavar="G", help="crank turns per cam turn (default 2)")
    p.add_argument("--bore-mm", type=float, default=export_writers.DEFAULT_BORE_DIAMETER_M * 1e3, metavar="MM",
                   help="shaft bore diameter [mm] (default 12)")
    p.add_argument("--keyway-width-mm", type=float, metavar="MM",
                   help="hub keyway width [mm] (default DIN 6885-1; 0: none)")
    p.add_argument("--keyway-depth-mm", type=float, metavar="MM",
                   help="hub keyway depth from the bore [mm] (default DIN 6885-1)")
    p.add_argument("--max-pressure-angle-deg", type=float, default=30.0, metavar="DEG",
                   help="pressure angle limit (default 30)")
    p.add_argument("--min-curvature-radius-mm", type=float, default=2.0, metavar="MM",
                   help="smallest convex cam-surface radius of curvature allowed [mm] (default 2)")
    p.add_argument("--min-web-mm", type=float, default=4.0, metavar="MM",
                   help="smallest material between keyway and base circle [mm] (default 4)")
    p.add_argument("--plate-thickness-mm", type=float, metavar="MM", help="plate thickness for the drawing [mm]")
    p.add_argument("--plate-material", choices=sorted(CAM_MATERIALS), metavar="KEY",
                   help=f"plate material for the drawing: {', '.join(sorted(CAM_MATERIALS))}")
    p.add_argument("--tolerance-mm", type=float, default=0.01, metavar="MM", help="outline tolerance [mm] (default 0.01)")
    p.add_argument("--out", metavar="DIR", help="output folder (default: <LIFT>_cam next to the table)")
    p.set_defaults(func=run)


def prime_from_base_circle(base_circle, roller_radius, offset, lift_min):
    """Pitch radius at zero lift R0 [m] of the cam whose base circle is ``base_circle``.

    Parameters
    ----------
    base_circle : float
        R_b, smallest cam-surface radius [m].
    roller_radius, offset : float
        [m].
    lift_min : float
        Smallest lift of the table [m].

    Notes
    -----
    The surface lies one roller radius inside the pitch curve along its normal,
    so every surface point is at least R_p − r from the centre, with equality
    where the pitch radius is smallest (there the normal is radial): R_b =
    R_p,min − r (Norton, *Cam Design and Manufacturing Handbook*, §7: prime
    circle = base circle + roller radius). The pitch radius is
    √((√(R0² − e²) + s)² + e²), smallest at the smallest lift, which gives R0.
    """
    rp_min = base_circle + roller_radius
    if rp_min <= abs(offset):
        raise UserError(f"--base-circle-mm: base circle + roller {rp_min * 1e3:g} mm must exceed the offset "
                        f"{abs(offset) * 1e3:g} mm")
    d = math.sqrt(rp_min ** 2 - offset ** 2) - lift_min
    if d <= 0:
        raise UserError(f"--base-circle-mm: {base_circle * 1e3:g} mm is too small for a lift range starting at "
                        f"{lift_min * 1e3:g} mm")
    return math.sqrt(d * d + offset * offset)


def _norm(h):
    h = h.strip().lower()
    h = re.sub(r"\s*[\[(]\s*([a-z]+)\s*[\])]\s*$", r"_\1", h)
    return re.sub(r"[\s-]+", "_", h)


def read_lift_table(path, gear_ratio):
    """Read a lift table; returns cam angle [deg] and lift [m]. See the command description."""
    p = Path(path)
    if not p.is_file():
        raise UserError(f"LIFT.csv: {path} not found")
    rows = []
    try:
        with open(p, newline="", encoding="utf-8-sig") as fh:
            for r in csv.reader(fh):
                if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#"):
                    rows.append(r)
                    if len(rows) > export.MAX_LIFT_ROWS + 1:
                        raise UserError(f"LIFT.csv: {path} has more than {export.MAX_LIFT_ROWS} rows; resample it")
    except UnicodeDecodeError:
        raise UserError(f"LIFT.csv: {path} is not a UTF-8 text file") from None
    except csv.Error as exc:
        raise UserError(f"LIFT.csv: {path} is not a CSV file ({exc})") from None
    if not rows:
        raise UserError(f"LIFT.csv: {path} is empty")
    header = [_norm(h) for h in rows[0]]
    ia = next((i for i, h in enumerate(header) if h in ANGLE_HEADERS), None)
    angle_scale = 1.0
    if ia is None and "crank_angle_deg" in header:
        ia, angle_scale = header.index("crank_angle_deg"), 1.0 / gear_ratio
    il = next((i for i, h in enumerate(header) if h in LIFT_HEADERS), None)
    if ia is None or il is None:
        raise UserError(f"LIFT.csv: header {rows[0]} needs an angle column ({', '.join(ANGLE_HEADERS)}, "
                        f"crank_angle_deg) and a lift column with its unit ({', '.join(LIFT_HEADERS)})")
    extra = [h for i, h in enumerate(rows[0]) if i not in (ia, il)]
    if extra:
        print(f"balancecam cam: warning: LIFT.csv: ignoring column(s) {', '.join(map(repr, extra))}; "
              f"only {rows[0][ia].strip()!r} and {rows[0][il].strip()!r} are read", file=sys.stderr)
    vals = []
    for n, r in enumerate(rows[1:], start=2):
        if len(r) != len(rows[0]):
            raise UserError(f"LIFT.csv: row {n} has {len(r)} values, the header {len(rows[0])}")
        try:
            vals.append((float(r[ia]), float(r[il])))
        except ValueError:
            raise UserError(f"LIFT.csv: row {n} {r} is not two numbers") from None
    a = np.array([v[0] for v in vals]) * angle_scale
    s = np.array([v[1] for v in vals]) * LIFT_HEADERS[header[il]]
    return a, s


def _positive(name, v):
    if not (math.isfinite(v) and v > 0):
        raise UserError(f"--{name.replace('_', '-')}: must be > 0, got {v:g}")


def _check_args(args) -> None:
    """Refuse the ``cam`` command's sizes, angles, ratio and tolerance where out of range, and a problem file
    given as the lift table (one line naming the option)."""
    for name in ("roller_radius_mm", "gear_ratio", "bore_mm", "tolerance_mm"):
        _positive(name, getattr(args, name))
    for name in ("base_circle_mm", "prime_circle_mm", "plate_thickness_mm"):
        if getattr(args, name) is not None:
            _positive(name, getattr(args, name))
    for name in ("keyway_width_mm", "keyway_depth_mm", "min_curvature_radius_mm", "min_web_mm"):
        v = getattr(args, name)
        if v is not None and not (math.isfinite(v) and v >= 0):
            raise UserError(f"--{name.replace('_', '-')}: must be >= 0, got {v:g}")
    for name in ("roller_radius_mm", "base_circle_mm", "prime_circle_mm"):
        v = getattr(args, name)
        if v is not None and v < export.MIN_RADIUS_M * 1e3:
            raise UserError(f"--{name.replace('_', '-')}: {v:g} mm is below {export.MIN_RADIUS_M * 1e3:g} mm, "
                            f"smaller than any plate cam or roller; given in metres? (the option is in millimetres)")
    if not (math.isfinite(args.max_pressure_angle_deg) and 0 < args.max_pressure_angle_deg < 90):
        raise UserError(f"--max-pressure-angle-deg: must be between 0 and 90, got {args.max_pressure_angle_deg}")
    if not 0.1 <= args.gear_ratio <= 100:
        raise UserError(f"--gear-ratio: must be between 0.1 and 100, got {args.gear_ratio}")
    export.check_tolerance_mm(args.tolerance_mm)
    if str(args.lift_csv).lower().endswith(".toml"):
        raise UserError(f"LIFT.csv: {args.lift_csv} is a problem file; `balancecam solve {args.lift_csv}` designs "
                        f"a cam, `balancecam cam` checks a lift table")


def _check_record(args, res: dict, r0: float, size_flag: str, table_info: dict) -> dict:
    """``check.json``: the verdict, the inputs in SI, the table's reading, the geometry, every check of
    :func:`balancecam.cam_check.lift_table_check` (``res``) and the pressure-angle, undercut and closure
    figures."""
    chk, checks, failed, verdict = res["geometry"], res["checks"], res["failed"], res["verdict"]
    rr, e, g = args.roller_radius_mm * 1e-3, args.offset_mm * 1e-3, args.gear_ratio
    kw, kd, bore = res["keyway_width_m"], res["keyway_depth_m"], args.bore_mm * 1e-3
    psi, limit = checks["pressure_angle"]["value"], args.max_pressure_angle_deg
    return {
        "verdict": verdict, "failed": failed,
        "inputs": {"lift_table": str(args.lift_csv), "base_circle_m": chk["base_circle_radius_m"],
                   "prime_circle_m": r0, "base_radius_m": r0, "given": size_flag.lstrip("-"),
                   "roller_radius_m": rr, "offset_m": e, "gear_ratio": g, "bore_diameter_m": bore,
                   "keyway_width_m": kw, "keyway_depth_m": kd},
        "table": table_info,
        "geometry": chk,
        "checks": {k: {kk: vv for kk, vv in c.items()} for k, c in checks.items()},
        "constraints": {
            "pressure_angle": {"value_deg": psi, "limit_deg": limit, "margin_deg": limit - psi, "ok": psi <= limit},
            "undercut": {"min_margin": chk["min_undercut_margin"], "limit": 0.0, "ok": not chk["undercut"]},
            "closure": {"jump_m": table_info["closure_jump_m"], "closed_table": table_info["closed_table"]},
        },
    }


def run(args):
    _check_args(args)
    rr, e = args.roller_radius_mm * 1e-3, args.offset_mm * 1e-3
    size_mm = args.base_circle_mm if args.base_circle_mm is not None else args.prime_circle_mm
    size_flag = "--base-circle-mm" if args.base_circle_mm is not None else "--prime-circle-mm"
    if size_mm + args.roller_radius_mm > export.MAX_CAM_RADIUS_M * 1e3:
        raise UserError(f"{size_flag}: {size_mm} + roller {args.roller_radius_mm} mm is a cam more than "
                        f"{export.MAX_CAM_RADIUS_M * 1e3:g} mm in radius; check the units")
    g = args.gear_ratio
    angle, s = read_lift_table(args.lift_csv, g)
    out = Path(args.out) if args.out else Path(args.lift_csv).with_name(Path(args.lift_csv).stem + "_cam")
    check_out(out)
    lift, table_info = export.lift_from_table(angle, s)
    if args.base_circle_mm is not None:
        lift_min = float(cam.profile_check(lift, 1.0, 0.0, 0.0, g)["lift_min_m"])
        r0 = prime_from_base_circle(args.base_circle_mm * 1e-3, rr, e, lift_min)
    else:
        r0 = args.prime_circle_mm * 1e-3
    if not abs(e) < r0:
        raise UserError(f"--offset-mm: |{args.offset_mm}| must be below the prime circle {r0 * 1e3:g} mm")
    export.check_cam_size(s, r0, rr, "LIFT.csv", names=(size_flag, "--roller-radius-mm"))
    res = lift_table_check(lift, r0, rr, e, g, bore_m=args.bore_mm * 1e-3,
                           keyway_width_m=None if args.keyway_width_mm is None else args.keyway_width_mm * 1e-3,
                           keyway_depth_m=None if args.keyway_depth_mm is None else args.keyway_depth_mm * 1e-3,
                           max_pressure_angle_deg=args.max_pressure_angle_deg,
                           min_curvature_radius_m=args.min_curvature_radius_mm * 1e-3,
                           min_web_m=args.min_web_mm * 1e-3)
    chk, checks, failed, verdict = res["geometry"], res["checks"], res["failed"], res["verdict"]
    kw, kd, bore = res["keyway_width_m"], res["keyway_depth_m"], args.bore_mm * 1e-3
    check = _check_record(args, res, r0, size_flag, table_info)
    title = f"balancecam cam {Path(args.lift_csv).name}" + (f" - FAILS {', '.join(failed)}" if failed else "")
    note = None
    with result_dir(out) as tmp:
        write_csv(tmp / "profile.csv", export_writers.profile_table(lift, r0, rr, e, g))
        drawing = None
        if not chk["undercut"]:
            try:
                res = export.export_cam(tmp, lift, r0, rr, e, g, formats=("dxf", "svg", "pdf"), bore_diameter=bore,
                                        keyway_width=kw, keyway_depth=kd, tolerance=args.tolerance_mm * 1e-3,
                                        title=title, source=str(args.lift_csv),
                                        plate={"plate_material": args.plate_material,
                                               "plate_thickness_m": None if args.plate_thickness_mm is None
                                               else args.plate_thickness_mm * 1e-3})
                check["drawing"] = res["drawing"]
                drawing = res["cam_drawing"]
            except UserError as exc:
                if not failed:
                    raise
                note = f"cam.dxf, cam.svg and cam.pdf not written: {exc}"
        else:
            note = "the cam is undercut; cam.dxf, cam.svg and cam.pdf not written"
        if note:
            check["not_written"] = note
        export_writers.write_cam_png(tmp / "cam.png", lift, r0, rr, e, g, drawing)
        write_json(tmp / "check.json", check)
    print(f"prime circle R0 {r0 * 1e3:.3f} mm (pitch radius at zero lift), base circle Rb "
          f"{chk['base_circle_radius_m'] * 1e3:.3f} mm (smallest surface radius), roller {rr * 1e3:g} mm, "
          f"closure jump {table_info['closure_jump_m'] * 1e3:.4f} mm")
    for name, c in checks.items():
        print(f"  {'PASS' if c['ok'] else 'FAIL'}  {name:<15s} {c['text']}")
    if note:
        print(f"balancecam cam: {note}", file=sys.stderr)
    print(f"{verdict}: {'every check passes' if not failed else 'fails ' + ', '.join(failed)}; wrote {out}/")
    return 1 if failed else 0
