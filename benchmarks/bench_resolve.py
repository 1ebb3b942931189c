"""The reliability loop's re-solves: one prepared NLP with the back-offs as parameters, against a build per re-solve.

The reliability loop (``balancecam.api._reliability_loop``) re-solves the
design with the failing checks' limits backed off. The back-offs are NLP
parameters (``balancecam.optimize.nlp.backoff_parameters``), so every re-solve
is the same prepared NLP with other parameter values. This script re-solves the
continuous NLP of ``problems/gx120_optimal.toml`` with the back-offs its shipped
loop recorded (``results/gx120_optimal/design.json["reliability"]``), in one
process, twice:

* **reused**: the process's solver cache, as ``solve`` runs;
* **rebuilt**: the cache switched off (``SOLVERS.size = 0``), so each re-solve
  builds and differentiates its NLP again, as every re-solve did while the
  back-offs were numbers in the rows.

Each re-solve starts from the previous one's named values, as the loop does.
Both runs give the same designs to the last bit (the same function from the
same start); the script checks that and prints the ratio of their wall times.

Run: ``python benchmarks/bench_resolve.py [--out benchmarks/results/bench_resolve.json]``
(about 3 min on 2 cores).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "bench_resolve.json"))
    args = ap.parse_args(argv)

    from balancecam.config.design import BackoffConfig
    from balancecam.optimize import nlp
    from balancecam.optimize.solve import neighbour_start, solve_problem
    from balancecam.problem import load_problem

    problem = load_problem(ROOT / "problems" / "gx120_optimal.toml")
    record = json.loads((ROOT / "results" / "gx120_optimal" / "design.json").read_text())
    backoffs = [h["backoff"] for h in record["reliability"]["iterations"] if h.get("backoff")]

    def with_backoffs(b):
        lim = dataclasses.replace(problem.design.constraints,
                                  backoff=tuple(BackoffConfig(k, float(v)) for k, v in sorted(b.items())))
        return problem.replace(design=dataclasses.replace(problem.design, constraints=lim))

    first = solve_problem(problem, progress=False)
    runs = {}
    for mode in ("reused", "rebuilt"):   # reused: the first solve's prepared NLP, as in the loop
        if mode == "rebuilt":
            nlp.SOLVERS.clear()
            nlp.SOLVERS.size = 0
        out, rows, previous = [], [], first
        for b in backoffs:
            t0 = time.perf_counter()
            res = solve_problem(with_backoffs(b), progress=False, init=neighbour_start(previous, primal_dual=False))
            wall = time.perf_counter() - t0
            rows.append({"wall_seconds": wall, "setup_seconds": res.seconds["setup"], "ipopt_seconds": res.nlp.seconds,
                         "iterations": res.nlp.iterations, "status": res.status,
                         "residual_velocity_std_rad_s": res.evaluation.metrics["residual_velocity_std_rad_s"]})
            out.append(np.concatenate([np.ravel(v) for _, v in sorted(res.nlp.x.items())]))
            previous = res
            print(f"{mode}: {len(rows)}/{len(backoffs)} {wall:.1f} s (set-up {rows[-1]['setup_seconds']:.2f} s, "
                  f"IPOPT {res.nlp.seconds:.1f} s, {res.nlp.iterations} it)", flush=True)
        runs[mode] = {"resolves": rows, "x": out}
    same = all(np.array_equal(a, b) for a, b in zip(runs["reused"]["x"], runs["rebuilt"]["x"]))
    total = {m: sum(r["wall_seconds"] for r in runs[m]["resolves"]) for m in runs}
    result = {"machine": {"cpus": os.cpu_count(), "python": platform.python_version(), "platform": platform.platform()},
              "problem": "problems/gx120_optimal.toml", "resolves": len(backoffs),
              "same_designs_bit_for_bit": bool(same),
              "reused": runs["reused"]["resolves"], "rebuilt": runs["rebuilt"]["resolves"],
              "total_wall_seconds": total, "ratio_reused_over_rebuilt": total["reused"] / total["rebuilt"]}
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=2) + "\n")
    print(f"{len(backoffs)} re-solves: reused {total['reused']:.1f} s, rebuilt {total['rebuilt']:.1f} s, "
          f"ratio {result['ratio_reused_over_rebuilt']:.3f}; same designs bit for bit: {same}; wrote {args.out}")
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
