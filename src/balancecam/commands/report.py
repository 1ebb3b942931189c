"""``balancecam report DESIGN_DIR``: (re)write report.md and report.html for a design folder."""

from __future__ import annotations

from pathlib import Path

from ..errors import UserError
from ..record import read_design_json
from ..report import write_report


def register(subparsers):
    p = subparsers.add_parser(
        "report", help="write report.md and a self-contained report.html for a design folder",
        description="Reads DESIGN_DIR/design.json and the plots next to it (as written by solve, design-seed "
                    "or a pareto point) and writes report.md and report.html (plots embedded as base64 PNG): "
                    "the problem, the spring and cam, every constraint with value, limit, margin and status, "
                    "stock vs balanced speed and torque, the cam coloured by pressure angle, the spring's "
                    "working range (spring_range.png), the lower bound and the verification figures. "
                    "With a pareto folder (pareto.csv), every points/NN/ folder is reported.")
    p.add_argument("design_dir", metavar="DESIGN_DIR", help="design folder (design.json) or pareto folder")
    p.add_argument("--no-html", action="store_true", help="only report.md")
    p.set_defaults(func=run)


def run(args) -> int:
    folder = Path(args.design_dir)
    if not folder.is_dir():
        raise UserError(f"{folder}: no such folder")
    if (folder / "design.json").is_file():
        targets = [folder]
    elif (folder / "pareto.csv").is_file():
        targets = sorted(d for d in (folder / "points").glob("*") if (d / "design.json").is_file())
    else:
        raise UserError(f"{folder}: neither a design folder (design.json) nor a pareto folder (pareto.csv)")
    for d in targets:  # every record checked before any report is written
        record = read_design_json(d)
        for key in ("metrics", "constraints", "cam", "spring", "variables", "solver"):
            if record.get(key) is not None and not isinstance(record[key], dict):
                raise UserError(f"{d / 'design.json'}: {key}: must be an object")
    for d in targets:
        try:
            files = write_report(d, html=not args.no_html)
        except (KeyError, TypeError, AttributeError, IndexError) as exc:
            raise UserError(f"{d / 'design.json'}: not a design record balancecam can report "
                            f"({type(exc).__name__}: {exc})") from None
        print(f"wrote {', '.join(str(d / f) for f in files)}")
    return 0
