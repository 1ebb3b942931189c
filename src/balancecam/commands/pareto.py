"""``balancecam pareto``: the front of residual speed std against friction (or spring mass, cam size)."""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

import numpy as np

from .._plotting import pyplot
from ..errors import UserError
from ..optimize.front import OBJECTIVES
from ..optimize.pareto import sweep
from ..optimize.pareto_report import compare_with_front, find_compare_problem, thesis_point
from ..output import check_out, result_dir, write_json
from ..problem import load_problem
from ..report import write_report
from ._checks import check_lift_band

MAX_POINTS = 500
"""Most points a sweep takes (each an NLP solve of seconds: 500 is hours on two workers)."""
MAX_WORKERS = 256
"""Most worker processes (each holds a prepared NLP)."""

DESCRIPTION = """\
ε-constraint sweep: solve the unconstrained design (the smoothest the problem
allows, objective value f_max), then N-1 designs with the second objective
limited to eps_j = f_floor + j (f_max - f_floor) / N, j = 1..N-1, as chains of
neighbouring levels (one down from the unconstrained design, one up from the
smallest budget, ...), each point warm-started from the previous one of its
chain; the budget is an NLP parameter, so each worker builds the NLP once.
Points run on a local process pool (--workers) or a dask.distributed cluster
(--scheduler).
Writes pareto.csv, pareto.json, pareto.png (front, knee, dominated and failed
points, the thesis' design) and points/NN/ design folders in the solve format,
each with report.md (and report.html): the knee's only by default (--designs)."""


def register(subparsers):
    p = subparsers.add_parser("pareto", help="Pareto front: residual speed std vs friction loss (ε-constraint)",
                              description=DESCRIPTION)
    p.add_argument("problem", metavar="PROBLEM.toml", help="problem file with [engine], [mechanism] and [design]")
    p.add_argument("--points", type=int, default=15, metavar="N", help="points on the sweep, the unconstrained "
                   "design included (default 15)")
    p.add_argument("--objective", default="friction", choices=tuple(OBJECTIVES),
                   help="second objective (default friction)")
    p.add_argument("--workers", type=int, metavar="K", help="points solved at once (default 2 locally, the "
                   "cluster's threads with --scheduler; 1 = serial in this process)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="dask.distributed scheduler address (tcp://host:8786); "
                   "needs the dask extra")
    p.add_argument("--start", default="nearest", choices=("nearest", "bound"),
                   help="NLP start: the nearest solved point (default) or the convex-bound start of solve")
    p.add_argument("--compare", metavar="PROBLEM", help="problem whose [mechanism] is the thesis design to plot "
                   "(default: a problem next to PROBLEM.toml with the same engine, a [mechanism] and no [design]; "
                   "else PROBLEM.toml's own mechanism with the [mechanism.seed] defaults); 'none' to skip")
    p.add_argument("--designs", default="knee", choices=("knee", "all", "none"),
                   help="which points get a design folder points/NN/ (cut files, drawing, plots, report): the "
                        "knee (default), all, or none; every point is in pareto.csv either way")
    p.add_argument("--html", default="all", choices=("all", "knee", "none"),
                   help="which of those folders get a self-contained report.html (report.md always; default all)")
    p.add_argument("--out", metavar="DIR", help="output folder (default results/<problem name>_pareto/)")
    p.set_defaults(func=run)


CSV_COLUMNS = ("index", "epsilon", "friction_loss_J_per_cycle", "spring_mass_kg", "outer_radius_m",
               "residual_velocity_std_rad_s", "stock_velocity_std_rad_s", "wire_diameter_m", "mean_diameter_m",
               "active_coils", "free_length_m", "preload_N", "rate_N_per_m", "smoothing_window_deg",
               "base_radius_m", "max_lift_m", "status", "feasible", "dominated", "on_front", "knee",
               "iterations", "seconds", "design_dir")


def pareto_rows(result) -> list[dict]:
    """One row per point for ``pareto.csv`` (ascending ε, the unconstrained anchor last)."""
    rows = []
    for p in result.points:
        v = p["values"]
        status = p["status"] if p["status"] != "optimal" or p["feasible"] else "violated-at-verification"
        row = {"index": p["index"], "epsilon": math.inf if p["epsilon"] is None else p["epsilon"]}
        for c in CSV_COLUMNS[2:16]:
            row[c] = v.get(c, math.nan)
        row.update(status=status, feasible=int(p["feasible"]), dominated=int(p["dominated"]),
                   on_front=int(p["on_front"]), knee=int(p["knee"]), iterations=p["iterations"],
                   seconds=p["seconds"], design_dir=f"points/{p['index']:02d}" if p["files"] else "")
        rows.append(row)
    return rows


def write_pareto_csv(path: Path, rows: list[dict], objective_column: str) -> None:
    """pareto.csv: the objective's column first after index/ε, then the rest of :data:`CSV_COLUMNS`."""
    cols = list(CSV_COLUMNS)
    cols.remove(objective_column)
    cols.insert(2, objective_column)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for r in rows:
            w.writerow([f"{r[c]:.10g}" if isinstance(r[c], float) else r[c] for c in cols])


def plot_front(path: Path, result, thesis: dict | None, title: str) -> None:
    """pareto.png: front (line), knee (star), dominated (open), failed (x), thesis design (diamond)."""
    plt = pyplot()

    obj = result.objective
    col = obj.column
    scale, unit = (1e3, "mm") if obj.unit == "m" else (1.0, obj.unit)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    fx, fy = result.front()
    ax.plot(fx * scale, fy, "o-", color="C0", ms=5, label=f"front ({fx.size} points)")
    dom = [p for p in result.points if p["dominated"]]
    if dom:
        ax.plot([p["values"][col] * scale for p in dom], [p["values"]["residual_velocity_std_rad_s"] for p in dom],
                "o", mfc="none", mec="0.5", ms=7, label=f"dominated ({len(dom)})")
    viol = [p for p in result.points if p["status"] == "optimal" and not p["feasible"]]
    if viol:
        ax.plot([p["values"][col] * scale for p in viol], [p["values"]["residual_velocity_std_rad_s"] for p in viol],
                "^", color="C1", ms=7, label=f"violates a limit at verification ({len(viol)})")
    failed = [p for p in result.points if p["status"] != "optimal"]
    if result.knee is not None:
        k = result.points[result.knee]["values"]
        ax.plot(k[col] * scale, k["residual_velocity_std_rad_s"], "*", color="C3", ms=16, zorder=5,
                label=f"knee ({k[col] * scale:.3g} {unit}, {k['residual_velocity_std_rad_s']:.3g} rad/s)")
    stock = next((p["values"]["stock_velocity_std_rad_s"] for p in result.points if p["values"]), None)
    if stock is not None:
        ax.axhline(stock, color="0.4", ls=":", lw=1, label=f"stock (no cam) {stock:.2f} rad/s")
    if thesis is not None:
        t = thesis["values"]
        ax.plot(t[col] * scale, t["residual_velocity_std_rad_s"], "D", color="k", ms=7, zorder=5,
                label=f"thesis design ({t[col] * scale:.3g} {unit}, {t['residual_velocity_std_rad_s']:.3g} rad/s"
                      + ("" if thesis["feasible"] else "; violates limits") + ")")
    ax.set_ylim(bottom=0)
    if failed:
        y0 = ax.get_ylim()[1] * 0.02
        ax.plot([p["epsilon"] * scale if p["epsilon"] is not None else np.nan for p in failed], [y0] * len(failed),
                "x", color="C3", ms=8, label=f"failed / infeasible at ε ({len(failed)})")
    ax.set_xlim(left=0 if obj.name == "friction" else None)
    ax.set_xlabel(f"{obj.label} [{unit}]")
    ax.set_ylabel("residual crank-speed std [rad/s]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def resolve_compare(problem, problem_path: Path, compare: str | None):
    """The problem holding the thesis design (see ``--compare``), or None for 'none'."""
    if compare is not None:
        return None if compare.lower() == "none" else load_problem(compare)
    return find_compare_problem(problem_path) or problem


def summary(result, thesis: dict | None, position: dict | None, problem, compare_name) -> dict:
    obj = result.objective
    fx, fy = result.front()
    knee = result.points[result.knee] if result.knee is not None else None
    return {"problem": problem.name, "objective": obj.name, "objective_column": obj.column,
            "objective_unit": obj.unit, "points": len(result.points), "workers": result.workers,
            "start": result.start, "wall_seconds": result.wall_seconds,
            "solver_seconds": [p["seconds"] for p in result.points],
            "floor": result.floor, "epsilon": [p["epsilon"] for p in result.points],
            "front": {obj.column: fx, "residual_velocity_std_rad_s": fy},
            "feasible": sum(p["feasible"] for p in result.points),
            "dominated": [p["index"] for p in result.points if p["dominated"]],
            "failed": [p["index"] for p in result.points if not p["feasible"]],
            "knee": None if knee is None else {"index": knee["index"], "design_dir": f"points/{knee['index']:02d}",
                                               **knee["values"]},
            "thesis": None if thesis is None else {"problem": compare_name, **thesis, **(position or {})}}


def run(args) -> int:
    problem = load_problem(args.problem)
    if problem.mechanism is None or problem.design is None:
        raise UserError("pareto needs [mechanism] and [design] sections in the problem file")
    if not 2 <= args.points <= MAX_POINTS:
        raise UserError(f"--points: {args.points} must be from 2 to {MAX_POINTS}")
    if args.workers is not None and not 1 <= args.workers <= MAX_WORKERS:
        raise UserError(f"--workers: {args.workers} must be from 1 to {MAX_WORKERS}")
    check_lift_band(problem)
    compare = resolve_compare(problem, Path(args.problem), args.compare)
    out = Path(args.out) if args.out else Path("results") / f"{problem.name}_pareto"
    check_out(out)
    result = sweep(problem, objective=args.objective, points=args.points, workers=args.workers,
                   scheduler=args.scheduler, start=args.start, designs=args.designs, html=args.html)
    thesis = position = None
    if compare is not None:
        print(f"pareto {problem.name}: thesis design from {compare.name} ...", file=sys.stderr)
        thesis = thesis_point(problem, compare)
        fx, fy = result.front()
        position = compare_with_front(fx, fy, thesis, result.objective.column)
    rows = pareto_rows(result)
    with result_dir(out) as tmp:
        for p in result.points:
            if not p["files"]:
                continue
            d = tmp / "points" / f"{p['index']:02d}"
            d.mkdir(parents=True)
            for name, data in p["files"].items():
                (d / name).write_bytes(data)
            # --designs all --html knee: the workers wrote the folders without report.html
            # (--designs knee writes the knee's folder with it already)
            if p["knee"] and args.designs == "all" and args.html == "knee" and (d / "design.json").is_file():
                write_report(d, html=True)
        write_pareto_csv(tmp / "pareto.csv", rows, result.objective.column)
        write_json(tmp / "pareto.json", summary(result, thesis, position, problem,
                                                compare.name if compare is not None else None))
        plot_front(tmp / "pareto.png", result, thesis,
                   f"{problem.name}: residual speed std vs {result.objective.label}")
    col, unit = result.objective.column, result.objective.unit
    nf = sum(p["on_front"] for p in result.points)
    print(f"{problem.name}: {nf}/{len(result.points)} points on the front, "
          f"{sum(p['dominated'] for p in result.points)} dominated, "
          f"{sum(not p['feasible'] for p in result.points)} failed; {result.wall_seconds:.0f} s wall "
          f"with {result.workers} worker(s)")
    if result.knee is not None:
        k = result.points[result.knee]["values"]
        print(f"  knee: {col} {k[col]:.4g} {unit}, residual std {k['residual_velocity_std_rad_s']:.4g} rad/s "
              f"(points/{result.knee:02d})")
    if thesis is not None:
        t = thesis["values"]
        ref = position["front_std_rad_s"]
        print(f"  thesis design ({compare.name}): {col} {t[col]:.4g} {unit}, std "
              f"{t['residual_velocity_std_rad_s']:.4g} rad/s; {position['position']} the front"
              + (f" (front {ref:.4g} rad/s there)" if ref is not None else ""))
    print(f"wrote {out}/")
    return 0
