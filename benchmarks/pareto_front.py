"""The 15-point friction front of problems/gx120_optimal.toml: checks and wall-clock time.

Runs ``balancecam pareto`` once per worker count (default: 1 = serial in one
process, then 2 = the local process pool) into temporary folders and prints the
wall-clock time of each and their ratio (measured in this process, same
machine, same problem). Then asserts, on each run's pareto.csv/pareto.json:

* every point is feasible at the verification step,
* the residual speed std is non-increasing as the friction budget grows,
* the thesis' design (problems/gx120_seed_design.toml's mechanism on the same
  engine and limits) lies on or above the front, or beyond its friction range
  (and then at or above the front's nearest end); which case it is, is printed.

This is the slow acceptance check of issue 6 (15 NLPs), kept out of the test
suite. Run: ``python benchmarks/pareto_front.py [--points 15] [--workers 1,2]
[--keep DIR]``; ``--keep`` copies the last run's output folder to DIR.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from balancecam.cli import main as balancecam
from balancecam.optimize.front import front_checks

ROOT = Path(__file__).resolve().parents[1]


def read_front(folder: Path):
    import csv

    with open(folder / "pareto.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    eps = np.array([float(r["epsilon"]) for r in rows])
    std = np.array([float(r["residual_velocity_std_rad_s"]) for r in rows])
    feas = np.array([r["feasible"] == "1" for r in rows])
    return rows, eps, std, feas, json.loads((folder / "pareto.json").read_text())


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", default=str(ROOT / "problems" / "gx120_optimal.toml"))
    ap.add_argument("--points", type=int, default=15)
    ap.add_argument("--workers", default="1,2", help="comma-separated worker counts to time")
    ap.add_argument("--keep", help="copy the last run's output folder here")
    args = ap.parse_args()
    times = {}
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        for k in (int(w) for w in args.workers.split(",")):
            out = Path(tmp) / f"w{k}"
            t0 = time.perf_counter()
            rc = balancecam(["pareto", args.problem, "--points", str(args.points), "--workers", str(k),
                             "--html", "knee", "--out", str(out)])
            times[k] = time.perf_counter() - t0
            if rc != 0:
                print(f"workers={k}: balancecam pareto exited {rc}")
                return 1
            rows, eps, std, feas, summ = read_front(out)
            pos = summ["thesis"]
            chk = front_checks(eps, std, feas, pos)
            knee = summ["knee"]
            print(f"workers={k}: {times[k]:.1f} s wall for {len(rows)} points "
                  f"(solver seconds per point {np.round(summ['solver_seconds'], 1).tolist()})")
            print(f"  friction [J/cycle]: {np.round([float(r['friction_loss_J_per_cycle']) for r in rows], 4).tolist()}")
            print(f"  std [rad/s]:        {np.round(std, 4).tolist()}")
            print(f"  all feasible: {chk['all_feasible']}, monotone: {chk['monotone']} {chk['increases'] or ''}")
            if knee:
                print(f"  knee: points/{knee['index']:02d}, friction {knee['friction_loss_J_per_cycle']:.4g} J/cycle, "
                      f"std {knee['residual_velocity_std_rad_s']:.4g} rad/s")
            print(f"  thesis design: friction {pos['thesis_objective']:.4g} J/cycle, std {pos['thesis_std_rad_s']:.4g} "
                  f"rad/s, {pos['position']} the front (front std there {pos['front_std_rad_s']})")
            ok &= chk["all_feasible"] and chk["monotone"] and bool(chk["thesis_at_or_above"])
            if args.keep:
                shutil.rmtree(args.keep, ignore_errors=True)
                shutil.copytree(out, args.keep)
    if len(times) > 1:
        base = min(times)
        for k, t in times.items():
            print(f"wall time workers={k}: {t:.1f} s ({t / times[base]:.2f} x workers={base})")
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
