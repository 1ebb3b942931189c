"""Runtime of balancecam's main jobs on problems/gx120_optimal.toml, all measured in one run.

Each job runs in a fresh Python process (its own imports, its own solver
cache), one after another on the same machine:

* ``import``: ``import balancecam.cli, casadi, cvxpy, matplotlib.pyplot, ezdxf``
  — the fixed cost every command pays;
* ``solve``: ``balancecam solve problems/gx120_optimal.toml`` (continuous
  optimum, the buyable-spring search, the design folder with cut files,
  drawing, plots and report), with IPOPT's own seconds and the derivative
  generation (``casadi.nlpsol``) summed over every NLP solved;
* ``front_serial`` and ``front_2_workers``: ``balancecam pareto`` with 15
  points, ``--workers 1`` and ``--workers 2`` (knee folder only, the default);
* ``slsqp``: ``benchmarks/bench_solve.py`` — the hand-written scipy SLSQP on
  the same continuous problem (its default budget, 3000 iterations or 20
  minutes); its time to within 0.5 % of balancecam's objective and to
  convergence, against balancecam's cold continuous solve in the same process.

The ratios are against IPOPT's own time and the import cost measured in the
same run. Run: ``python benchmarks/bench_runtime.py [--points 15] [--no-slsqp]
[--out benchmarks/results/bench_runtime.json]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PROBLEM = ROOT / "problems" / "gx120_optimal.toml"
RESULT = ROOT / "benchmarks" / "results" / "bench_runtime.json"

#: Runs the CLI with every prepared NLP's IPOPT seconds and derivative generation summed (printed as JSON last).
_INSTRUMENTED = r"""
import json, sys, time
from balancecam.optimize import nlp
totals = {"ipopt_seconds": 0.0, "ipopt_calls": 0, "ipopt_iterations": 0, "nlpsol_seconds": 0.0, "nlpsol_calls": 0}
solve, init = nlp.PreparedNLP.solve, nlp.PreparedNLP.__init__
def timed_init(self, *a, **k):
    init(self, *a, **k)
    totals["nlpsol_seconds"] += self.setup_seconds
    totals["nlpsol_calls"] += 1
def timed_solve(self, *a, **k):
    res = solve(self, *a, **k)
    totals["ipopt_seconds"] += res.seconds
    totals["ipopt_calls"] += 1
    totals["ipopt_iterations"] += res.iterations
    return res
nlp.PreparedNLP.__init__, nlp.PreparedNLP.solve = timed_init, timed_solve
from balancecam.cli import main
rc = main(sys.argv[1:])
print("BENCH " + json.dumps(totals))
sys.exit(rc)
"""


def run(cmd, label):
    print(f"[{label}] {' '.join(str(c) for c in cmd[:6])} ...", flush=True)
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(f"{label} failed ({p.returncode}):\n{p.stderr[-2000:]}")
    totals = next((json.loads(line[6:]) for line in p.stdout.splitlines() if line.startswith("BENCH ")), {})
    print(f"[{label}] {wall:.1f} s wall" + (f", IPOPT {totals['ipopt_seconds']:.1f} s in {totals['ipopt_calls']} "
                                            f"solves, nlpsol {totals['nlpsol_seconds']:.1f} s (this process)"
                                            if totals.get("ipopt_calls") else ""), flush=True)
    return {"wall_seconds": wall, **totals}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=15, help="points of the fronts (default 15)")
    ap.add_argument("--no-slsqp", action="store_true", help="skip the SLSQP baseline (minutes)")
    ap.add_argument("--out", type=Path, default=RESULT)
    args = ap.parse_args(argv)
    py = sys.executable
    out = {"problem": str(PROBLEM.relative_to(ROOT)),
           "machine": {"python": platform.python_version(), "cpus": os.cpu_count(),
                       "load_average_before": list(os.getloadavg())}}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        out["import"] = run([py, "-c", "import balancecam.cli, casadi, cvxpy, matplotlib.pyplot, ezdxf"], "import")
        out["solve"] = run([py, "-c", _INSTRUMENTED, "solve", str(PROBLEM), "--out", str(tmp / "solve")], "solve")
        design = json.loads((tmp / "solve" / "design.json").read_text())
        out["solve"]["residual_velocity_std_rad_s"] = design["metrics"]["residual_velocity_std_rad_s"]
        for k in (1, 2):
            label = "front_serial" if k == 1 else f"front_{k}_workers"
            folder = tmp / label
            out[label] = run([py, "-c", _INSTRUMENTED, "pareto", str(PROBLEM), "--points", str(args.points),
                              "--workers", str(k), "--compare", "none", "--out", str(folder)], label)
            if k > 1:  # the points are solved in worker processes, which the wrapper does not see
                for key in ("ipopt_seconds", "ipopt_calls", "ipopt_iterations", "nlpsol_seconds", "nlpsol_calls"):
                    out[label].pop(key, None)
            summary = json.loads((folder / "pareto.json").read_text())
            out[label].update(points=summary["points"], feasible=summary["feasible"],
                              front=summary["front"], knee=summary["knee"])
        if not args.no_slsqp:
            sl = tmp / "slsqp.json"
            run([py, str(ROOT / "benchmarks" / "bench_solve.py"), "--repeats", "1", "--no-start-study",
                 "--out", str(sl)], "slsqp")
            r = json.loads(sl.read_text())
            near = r["slsqp"]["within_of_balancecam_objective"].get("0.5%")
            end = r["slsqp"]["at_end"]
            out["slsqp"] = {"seconds_to_within_0.5_percent": near["seconds"] if near else None,
                            "iterations_to_within_0.5_percent": near["iteration"] if near else None,
                            "seconds_to_converge": end["seconds"] if end["success"] else None,
                            "residual_at_end_over_balancecam": r["ratios"]["objective_slsqp_end_over_balancecam"],
                            "continuous_solve_seconds": r["balancecam"]["median_solve_seconds"],
                            "continuous_ipopt_seconds": r["balancecam"]["median_nlp_seconds"]}
    out["machine"]["load_average_after"] = list(os.getloadavg())
    imp, s = out["import"]["wall_seconds"], out["solve"]
    out["ratios"] = {
        "solve_minus_import_over_ipopt": (s["wall_seconds"] - imp) / s["ipopt_seconds"],
        "front_serial_over_2_workers": out["front_serial"]["wall_seconds"] / out["front_2_workers"]["wall_seconds"],
    }
    if out.get("slsqp", {}).get("seconds_to_within_0.5_percent"):
        out["ratios"]["slsqp_over_balancecam_continuous"] = (out["slsqp"]["seconds_to_within_0.5_percent"]
                                                              / out["slsqp"]["continuous_solve_seconds"])
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(out, indent=2) + "\n")
    print(f"import {imp:.1f} s | solve {s['wall_seconds']:.1f} s (IPOPT {s['ipopt_seconds']:.1f} s, "
          f"nlpsol {s['nlpsol_seconds']:.1f} s; (solve - import) / IPOPT = "
          f"{out['ratios']['solve_minus_import_over_ipopt']:.2f}) | front serial "
          f"{out['front_serial']['wall_seconds']:.1f} s, 2 workers {out['front_2_workers']['wall_seconds']:.1f} s"
          + (f" | SLSQP to within 0.5 % of the objective {out['slsqp']['seconds_to_within_0.5_percent']:.1f} s "
             f"({out['ratios']['slsqp_over_balancecam_continuous']:.2f} x balancecam's continuous solve)"
             if "slsqp_over_balancecam_continuous" in out["ratios"] else ""))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
