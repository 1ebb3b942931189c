"""``balancecam init``: a commented problem file for an engine known from its spec sheet.

The values come from :func:`balancecam.engine.presets.engine_tables`: the
spec-sheet numbers given here, everything else a neutral default with its
source in the comment (``[spec]`` or ``[default: ...]``), never the GX120's
bench calibrations. Before anything is written the file is validated and
simulated: the load target (the rated power at the rated speed) must be met,
or the command fails naming ``--power-kw`` and the power the model reaches at
full load. See docs/your-engine.md.
"""

from __future__ import annotations

import math
import os
import sys
import tempfile
import tomllib
from pathlib import Path

from ..engine.config import IGNITIONS
from ..engine.cycles import CYCLES
from ..engine.model import run_engine
from ..engine.presets import engine_tables
from ..errors import ProblemError, UserError
from ..problem import problem_from_dict


def register(subparsers):
    p = subparsers.add_parser(
        "init", help="write a commented problem file for an engine from its spec sheet",
        description="Write PROBLEM.toml with an [engine] section for a bore, stroke, compression ratio, rated "
                    "speed and power: spec-sheet values as given, the rest neutral defaults, each commented "
                    "with its source; the brake power is a load target the model meets (checked before "
                    "writing). Add [mechanism] and [design] sections to design a cam (docs/your-engine.md).")
    p.add_argument("--bore-mm", type=float, required=True, metavar="MM", help="cylinder bore [mm]")
    p.add_argument("--stroke-mm", type=float, required=True, metavar="MM", help="piston stroke [mm]")
    p.add_argument("--compression-ratio", type=float, required=True, metavar="R", help="geometric compression ratio")
    p.add_argument("--speed-rpm", type=float, required=True, metavar="RPM", help="rated (governed) speed [rpm]")
    p.add_argument("--power-kw", type=float, required=True, metavar="KW",
                   help="brake power to meet at --speed-rpm [kW] (the spec sheet's, or the duty's)")
    p.add_argument("--cycle", default="four-stroke", choices=tuple(CYCLES), help="working cycle (default four-stroke)")
    p.add_argument("--ignition", default="spark", choices=IGNITIONS,
                   help="spark (petrol, throttled) or compression (diesel, load by fuelling); default spark")
    p.add_argument("--name", metavar="NAME", help="problem name (default: the file name without .toml)")
    p.add_argument("--out", required=True, metavar="FILE.toml", help="problem file to write")
    p.set_defaults(func=run)


def _check_options(args):
    for opt, v, lo, hi in (("--bore-mm", args.bore_mm, 5.0, 1000.0), ("--stroke-mm", args.stroke_mm, 5.0, 1000.0),
                           ("--compression-ratio", args.compression_ratio, 1.5, 50.0),
                           ("--speed-rpm", args.speed_rpm, 50.0, 30000.0), ("--power-kw", args.power_kw, 1e-3, 1e5)):
        if not lo <= v <= hi:
            raise UserError(f"{opt}: must be from {lo:g} to {hi:g}, got {v:g}")
    if not args.out.lower().endswith(".toml"):
        raise UserError(f"--out: a problem file ends in .toml, got {args.out!r}")


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        text = repr(v)
        return text if ("." in text or "e" in text or "inf" in text or "nan" in text) else text + ".0"
    raise TypeError(f"no TOML form for {v!r}")  # programming error


def render(tables, *, name: str, description: str, header: list[str]) -> str:
    """TOML text of :func:`~balancecam.engine.presets.engine_tables`, one comment per key."""
    lines = [f"# {h}" if h else "#" for h in header]
    lines += [f"name = {_toml_value(name)}", f"description = {_toml_value(description)}"]
    for table, keys in tables:
        lines += ["", f"[{table}]"]
        width = max(len(f"{k} = {_toml_value(v)}") for k, v, _ in keys)
        for k, v, comment in keys:
            entry = f"{k} = {_toml_value(v)}"
            lines.append(f"{entry.ljust(width)}  # {comment}")
    return "\n".join(lines) + "\n"


def _write_atomic(path: Path, text: str, force: bool) -> None:
    if path.is_dir():
        raise UserError(f"--out: {path} is a folder; give a .toml file name")
    if path.exists() and not force:
        raise UserError(f"--out: {path} exists; pass --force to replace it")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise UserError(f"--out: no such folder {folder}")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def run(args) -> int:
    _check_options(args)
    out = Path(args.out)
    name = args.name or out.stem
    tables = engine_tables(bore_m=args.bore_mm * 1e-3, stroke_m=args.stroke_mm * 1e-3,
                           compression_ratio=args.compression_ratio, speed_rpm=args.speed_rpm,
                           power_W=args.power_kw * 1e3, cycle=args.cycle, ignition=args.ignition)
    displacement_cc = math.pi / 4.0 * args.bore_mm ** 2 * args.stroke_mm * 1e-3
    kind = "diesel (compression ignition)" if args.ignition == "compression" else "petrol (spark ignition)"
    description = (f"{displacement_cc:.0f} cc {kind} single, {args.bore_mm:g} x {args.stroke_mm:g} mm, "
                   f"CR {args.compression_ratio:g}, {args.power_kw:g} kW at {args.speed_rpm:g} rpm")
    header = [f"{description}: written by balancecam init from spec-sheet data.",
              "Each key says where its value comes from: [spec] = the spec sheet (the init options),",
              "[default: source] = a neutral default, not a measurement of this engine. Replace the defaults",
              "you can measure (docs/your-engine.md: masses, inertia, valve events, a motoring test for the",
              "friction); engine.load sets the throttle or the fuelling that meets the rated power.",
              f"  balancecam simulate {out.name}"]
    text = render(tables, name=name, description=description, header=header)
    try:
        problem = problem_from_dict(tomllib.loads(text), name=name)
        cycle = run_engine(problem.engine)
    except ProblemError as exc:
        if exc.path.startswith("engine.load"):
            raise UserError(f"--power-kw: {exc}") from None
        raise UserError(f"the options give an engine the model refuses: {exc}") from None
    _write_atomic(out, text, getattr(args, "force", False))
    sol = cycle.load_solution
    var = sol.variable.rsplit(".", 1)[-1]
    shown = f"{sol.value / 1e5:.3f} bar" if var == "intake_pressure_Pa" else f"{sol.value:.3g}"
    print(f"wrote {out}: {description}; the model meets {sol.achieved / 1e3:.3f} kW with {sol.variable} = {shown} "
          f"(full load {sol.full_load / 1e3:.2f} kW), mechanical efficiency {cycle.mechanical_efficiency:.2f}",
          file=sys.stdout)
    return 0
