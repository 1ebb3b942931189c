"""The cost of reliability: a shipped problem (gx120_optimal) solved at several reliabilities and cutting processes.

For each (process, reliability) the shipped problem is solved with ``design.tolerances.process`` and
``design.constraints.reliability`` replaced (reliability 0 = the nominal design), and its as-built check run
on ``--draws`` fresh seeded mechanisms. Each design folder goes to ``results/reliability/<process>_r<R>/``;
the table ``results/reliability/reliability.csv`` and the plot ``reliability_cost.png`` compare them, with
the process's relative cost (``balancecam.elements.tolerances.PROCESSES``).

Each folder is written slim (record, profile, spring sheet and report; no cut files or plots).

Run: ``python scripts/reliability_study.py [--draws 2000] [--out results/reliability]`` (about 80 min on 2 cores;
``--cases laser:0.999 --draws 10000`` for one case; ``--problem generator_196cc --cases laser:0 laser:0.99``
for another problem, into results/reliability_<problem>/).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASES = tuple((p, r) for p in ("laser", "wire-edm", "milled", "ground") for r in (0.0, 0.5, 0.9, 0.99, 0.999)
              if p in ("laser", "ground") or r in (0.0, 0.99))
#: Draws per reliability-loop iteration: the problem's, or enough that the loop's target share 1 - (1 - R)/2 is
#: resolved by about ten failures (5000 at R 0.999).
def loop_draws(base: int, reliability: float) -> int:
    return max(base, round(5.0 / (1.0 - reliability))) if reliability else base
COLUMNS = ("process", "reliability", "relative_cost", "residual_velocity_std_rad_s", "residual_to_stock_ratio",
           "draws", "all_checks_pass_probability", "ci95_low", "ci95_high", "least_passed", "reliability_stopped",
           "re_solves", "backoff", "wire_diameter_m", "active_coils", "plate_thickness_m", "seconds")
NUMERIC = ("reliability", "relative_cost", "residual_velocity_std_rad_s", "residual_to_stock_ratio", "draws",
           "all_checks_pass_probability", "ci95_low", "ci95_high", "re_solves", "wire_diameter_m", "active_coils",
           "plate_thickness_m", "seconds")
COUNTS = ("draws", "re_solves")  # written back as integers


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draws", type=int, default=2000)
    ap.add_argument("--problem", default="gx120_optimal",
                    help="a shipped design problem (problems/<name>.toml; default gx120_optimal)")
    ap.add_argument("--out", help="output folder (default results/reliability, or results/reliability_<problem>)")
    ap.add_argument("--cases", nargs="+", metavar="PROCESS:R",
                    help="only these cases (e.g. laser:0.99); their rows replace the table's, the rest are kept")
    args = ap.parse_args(argv)
    cases = CASES if not args.cases else tuple((c.split(":")[0], float(c.split(":")[1])) for c in args.cases)

    from balancecam._plotting import pyplot
    from balancecam.api import solve
    from balancecam.elements.tolerances import get_process
    from balancecam.problem import load_problem

    base = load_problem(ROOT / "problems" / f"{args.problem}.toml")
    out = Path(args.out or ROOT / "results" / ("reliability" if args.problem == "gx120_optimal"
                                                else f"reliability_{args.problem}"))
    out.mkdir(parents=True, exist_ok=True)
    table = out / "reliability.csv"
    kept = []
    if args.cases and table.is_file():
        with open(table, newline="") as fh:
            kept = [{k: (int(float(v)) if k in COUNTS else float(v) if k in NUMERIC else v) for k, v in r.items()}
                    for r in csv.DictReader(fh)]
    rows = []
    for process, rel in cases:
        t0 = time.perf_counter()
        d0 = base.design
        design = dataclasses.replace(
            d0, constraints=dataclasses.replace(d0.constraints, reliability=rel,
                                                reliability_draws=loop_draws(d0.constraints.reliability_draws, rel)),
            tolerances=dataclasses.replace(d0.tolerances, process=process, draws=args.draws))
        print(f"=== {process}, reliability {rel:g}", file=sys.stderr, flush=True)
        d = solve(base.replace(design=design), progress=True)
        name = f"{process}_r{rel:g}"
        d.write(out / name, force=True, slim=True)
        r, ab = d.record, d.record["as_built"]
        m = r["metrics"]
        relrec = r.get("reliability") or {}
        rows.append({"process": process, "reliability": rel, "relative_cost": get_process(process).relative_cost,
                     "residual_velocity_std_rad_s": m["residual_velocity_std_rad_s"],
                     "residual_to_stock_ratio": m["residual_to_stock_ratio"],
                     "draws": ab["draws"], "all_checks_pass_probability": ab["all_checks_pass_probability"],
                     "ci95_low": ab["all_checks_ci95"][0], "ci95_high": ab["all_checks_ci95"][1],
                     "least_passed": " ".join(ab["least_passed"][:3]), "reliability_stopped": relrec.get("stopped", ""),
                     "re_solves": max(len(relrec.get("iterations", [])) - 1, 0),
                     "backoff": " ".join(f"{k}={v:.4g}" for k, v in sorted(relrec.get("backoff", {}).items())),
                     "wire_diameter_m": r["spring"]["wire_diameter_m"], "active_coils": r["spring"]["active_coils"],
                     "plate_thickness_m": r["cam"]["plate_thickness_m"], "seconds": time.perf_counter() - t0})
        print(f"=== {name}: {rows[-1]['residual_velocity_std_rad_s']:.4f} rad/s, "
              f"{100 * rows[-1]['all_checks_pass_probability']:.2f} % of {ab['draws']} pass", file=sys.stderr, flush=True)
        done = {(r["process"], r["reliability"]) for r in rows}
        order = {c: i for i, c in enumerate(CASES)}
        merged = sorted(rows + [r for r in kept if (r["process"], r["reliability"]) not in done],
                        key=lambda r: order.get((r["process"], r["reliability"]), len(order)))
        with open(table, "w", newline="") as fh:
            w = csv.DictWriter(fh, COLUMNS)
            w.writeheader()
            w.writerows(merged)
    rows = merged

    plt = pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
    nines = lambda r: -math.log10(1.0 - r)  # noqa: E731  (0, 0.5, 0.9, 0.99, 0.999 -> 0, 0.3, 1, 2, 3)
    for process, mk in (("laser", "o"), ("wire-edm", "^"), ("milled", "v"), ("ground", "s")):
        sel = [r for r in rows if r["process"] == process]
        if not sel:
            continue
        x = [nines(r["reliability"]) for r in sel]
        a1.plot(x, [r["residual_velocity_std_rad_s"] for r in sel], mk + "-",
                label=f"{process} (cost x{get_process(process).relative_cost:g})")
        # failing share, with its Wilson interval; no failure in n draws is drawn at 0.5/n
        fail = [max(1.0 - r["all_checks_pass_probability"], 0.5 / r["draws"]) for r in sel]
        err = [[f - max(1.0 - r["ci95_high"], 0.5 / r["draws"]) for f, r in zip(fail, sel)],
               [1.0 - r["ci95_low"] - f for f, r in zip(fail, sel)]]
        a2.errorbar(x, fail, yerr=err, fmt=mk + "-", capsize=3, label=process)
    ticks = [0.0, 0.5, 0.9, 0.99, 0.999]
    for ax in (a1, a2):
        ax.set_xticks([nines(t) for t in ticks], [f"{t:g}" for t in ticks])
        ax.set_xlabel("design.constraints.reliability R")
    a1.set_ylabel("residual crank-speed std [rad/s]")
    a1.set_title("what holding the built part costs")
    a1.legend()
    a2.plot([0, 3], [1, 1e-3], "k:", lw=0.8, label="asked: 1 - R")
    a2.set_yscale("log")
    a2.set_ylabel("as built: share failing a check (fresh draws)")
    a2.set_title("what the built parts achieve")
    a2.legend()
    fig.tight_layout()
    fig.savefig(out / "reliability_cost.png", dpi=110)
    print(f"wrote {out}/", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
