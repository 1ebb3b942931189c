"""``balancecam report DESIGN_DIR``: (re)write report.md and report.html for a design folder."""

from __future__ import annotations

from pathlib import Path

from ..errors import UserError
from ..report import update_report


def register(subparsers):
    p = subparsers.add_parser(
        "report", help="write report.md and a self-contained report.html for a design folder",
        description="Reads DESIGN_DIR/design.json and the plots next to it (as written by solve, design-seed "
                    "or a pareto point) and writes report.md and report.html (plots embedded as base64 PNG): "
                    "the problem, the spring and cam, every constraint with value, limit, margin and status, "
                    "stock vs balanced speed and torque, the cam coloured by pressure angle, the spring's "
                    "working range (spring_range.png), the lower bound and the verification figures. "
                    "With a pareto folder (pareto.csv), every points/NN/ folder is reported. The folder is "
                    "rewritten as one unit (a copy with the new reports replaces it), so a failure leaves it as "
                    "it was; design.json is validated first and links are never followed.")
    p.add_argument("design_dir", metavar="DESIGN_DIR", help="design folder (design.json) or pareto folder")
    p.add_argument("--no-html", action="store_true", help="only report.md")
    p.set_defaults(func=run)


def run(args) -> int:
    try:
        done = update_report(Path(args.design_dir), html=not args.no_html)
    except (KeyError, TypeError, AttributeError, IndexError) as exc:
        raise UserError(f"{args.design_dir}: holds a design record balancecam cannot report "
                        f"({type(exc).__name__}: {exc})") from None
    for d, files in done:
        print(f"wrote {', '.join(str(d / f) for f in files)}")
    return 0
