"""How the continuous solve's time grows with the model: lift harmonics, operating points, the speed range.

Issue 25 asks for the solve to stay fast as the model grows. This script solves the continuous NLP of
``problems/gx120_optimal.toml`` (``balancecam.optimize.solve.solve_problem``: the bounds, the NLP's build
and derivative generation, IPOPT, the 0.5° check; no spring search, no as-built draws) for variants, one
fresh solver cache each, in one process:

* **harmonics**: ``design.lift.max_harmonic`` H = 2, 4, 8, 12, 16 (the shipped problem has 4; its 96 lift
  nodes carry up to 47);
* **operating points**: 1, 2 and 3 ``[[design.scenarios]]`` (1500; 1300 and 1700; 1300, 1500 and 1700 rpm)
  at H = 4, each a copy of the engine cycle and its speed states in the NLP;
* **speed range**: the shipped 1200-3600 rpm (every load held at both ends) against none (both ends at the
  operating point).

For each it records the NLP's size (variables, rows), the set-up (build and CasADi's derivative
generation), IPOPT's seconds and iterations, the whole call's wall time and the residual. Times are of
one machine in one run: compare the rows with each other, not with another day's.

For the harmonics, the same problem is also solved by ``bench_solve.py``'s scipy SLSQP baseline (single
shooting over the band-limited lift's Fourier coefficients and the scalars, every row of the registry
through its own NumPy functions with the NLP's margin and back-off, finite-difference gradients), from the
NLP's own start, capped at ``--slsqp-minutes``; the figure is the time to its first feasible iterate
within 0.5 % of balancecam's residual on the 2° grid (both minimise the same variance there), against
balancecam's whole continuous call. The baseline models one operating point, so the other studies have no
SLSQP column.

Run: ``python benchmarks/bench_scaling.py [--out benchmarks/results/bench_scaling.json]
[--plot docs/bench_scaling.png]`` (about 5 min on 2 cores).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

HARMONICS = (2, 4, 8, 12, 16)
SCENARIOS = ((1500.0,), (1300.0, 1700.0), (1300.0, 1500.0, 1700.0))


def _variants(problem):
    """(study, label, problem) of every variant."""
    from balancecam.config.design import ScenarioConfig

    def design(**sections):
        return problem.replace(design=dataclasses.replace(problem.design, **sections))

    for h in HARMONICS:
        yield "harmonics", h, design(lift=dataclasses.replace(problem.design.lift, max_harmonic=h))
    for speeds in SCENARIOS:
        yield "operating points", len(speeds), design(scenarios=tuple(ScenarioConfig(speed_rpm=s) for s in speeds))
    rpm = problem.engine.speed_rpm
    yield "speed range", "none", design(constraints=dataclasses.replace(
        problem.design.constraints, min_speed_rpm=rpm, max_speed_rpm=rpm))
    yield "speed range", "1200-3600 rpm", problem


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "bench_scaling.json"))
    ap.add_argument("--plot", default=str(ROOT / "docs" / "bench_scaling.png"))
    ap.add_argument("--slsqp-minutes", type=float, default=4.0, help="SLSQP wall-clock cap per H (default 4)")
    ap.add_argument("--no-slsqp", action="store_true", help="skip the SLSQP baseline")
    args = ap.parse_args(argv)

    from balancecam.optimize import nlp
    from balancecam.optimize.solve import solve_problem
    from balancecam.problem import load_problem

    problem = load_problem(ROOT / "problems" / "gx120_optimal.toml")
    rows = []
    for study, label, p in _variants(problem):
        nlp.SOLVERS.items.clear()   # every variant builds its own NLP (the same-structure ones would reuse it)
        t0 = time.perf_counter()
        out = solve_problem(p, progress=False)
        wall = time.perf_counter() - t0
        prepared = next(iter(nlp.SOLVERS.items.values()))
        row = {"study": study, "variant": label, "status": out.status,
               "variables": int(prepared.nx), "rows": int(prepared.built.builder.vectors()[1].shape[0]),
               "setup_s": out.seconds["setup"], "ipopt_s": out.nlp.seconds, "iterations": out.nlp.iterations,
               "wall_s": wall, "steps_s": {k: float(v) for k, v in out.seconds.items()},
               "residual_rad_s": out.evaluation.metrics["residual_velocity_std_rad_s"]
               if out.status == "optimal" else None}
        if study == "harmonics" and not args.no_slsqp and out.status == "optimal":
            row["slsqp"] = _slsqp(p, out, 60.0 * args.slsqp_minutes)
        rows.append(row)
        print(f"{study:>16s} {str(label):>14s}: {row['variables']:6d} variables {row['rows']:6d} rows, set-up "
              f"{row['setup_s']:5.1f} s, IPOPT {row['ipopt_s']:5.1f} s ({row['iterations']:3d} it), wall "
              f"{wall:5.1f} s, {out.status}" + (f", {row['residual_rad_s']:.4f} rad/s" if row["residual_rad_s"]
                                                 else ""), flush=True)
        if "slsqp" in row:
            sl = row["slsqp"]
            print(f"{'':>31s}SLSQP ({sl['variables']} variables, {sl['rows']} rows): "
                  + (f"within 0.5 % in {sl['seconds_to_within']:.1f} s ({sl['iterations_to_within']} it), "
                     f"{sl['seconds_to_within'] / wall:.2f} x balancecam" if sl["seconds_to_within"] is not None
                     else f"not within 0.5 % in {sl['seconds']:.0f} s ({sl['message']})"), flush=True)
    result = {"problem": "problems/gx120_optimal.toml", "what": "solve_problem (continuous, no spring search, "
              "no as-built draws), fresh solver cache per variant", "rows": rows,
              "machine": {"python": sys.version.split()[0], "platform": platform.platform(),
                          "cpus": os.cpu_count()}}
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {args.out}")
    if args.plot:
        _plot(rows, Path(args.plot))
        print(f"wrote {args.plot}")
    return 0


def _slsqp(problem, outcome, max_seconds: float) -> dict:
    """bench_solve.py's SLSQP on ``problem`` from the NLP's start, observed until within 0.5 % of ``outcome``."""
    import math

    import numpy as np

    from bench_solve import SCALARS, SingleShooting, run_slsqp   # benchmarks/bench_solve.py
    from balancecam.optimize.solve import envelope, warm_start

    env = envelope(problem, outcome.cycle.gear_ratio)
    eng = outcome.engine_nlp
    start = warm_start(outcome.bound, eng, env, outcome.variables, outcome.settings)
    shoot = SingleShooting(eng, env, outcome.variables, outcome.settings.nodes,
                           (outcome.settings.lift_lower_m, outcome.settings.lift_upper_m))
    x0 = shoot.encode(start["lift_nodes"], {k: outcome.variables[k].value for k in SCALARS})
    rows = int(shoot.constraint_vector(x0).size)
    shoot.cache.clear()
    bc_var = float(outcome.nlp.out["variance_rad2_s2"])
    x, snaps, info = run_slsqp(shoot, x0, budget_iter=10 ** 6, max_iter=3000, max_seconds=max_seconds,
                               target_var=bc_var)
    hit = next((t for t in info["trace"] if math.sqrt(t["objective_var"]) <= 1.005 * math.sqrt(bc_var)
                and t["max_violation"] <= 1e-6), None)
    end = info["trace"][-1] if info["trace"] else None
    return {"variables": int(x0.size), "rows": rows, "seconds": info["seconds"], "iterations": info["iterations"],
            "message": info["message"], "stopped_by_wall_clock": info["stopped_by_wall_clock"],
            "seconds_to_within": None if hit is None else hit["seconds"],
            "iterations_to_within": None if hit is None else hit["iteration"],
            "end_std_over_balancecam": None if end is None else float(np.sqrt(end["objective_var"] / bc_var)),
            "end_max_violation": None if end is None else end["max_violation"]}


def _plot(rows, path: Path) -> None:
    from balancecam._plotting import pyplot

    plt = pyplot()
    fig, axes = plt.subplots(1, 4, figsize=(16, 3.8), constrained_layout=True)
    for ax, study, xlabel in zip(axes, ("harmonics", "operating points", "speed range"),
                                 ("lift harmonics H", "operating points", "speed range")):
        sel = [r for r in rows if r["study"] == study]
        x = list(range(len(sel)))
        setup = [r["setup_s"] for r in sel]
        ipopt = [r["ipopt_s"] for r in sel]
        bound = [r["steps_s"]["bound"] for r in sel]
        check = [r["steps_s"]["check"] for r in sel]
        base = [0.0] * len(sel)
        for part, label, colour in ((bound, "bounds (Clarabel, spectral)", "C2"), (setup, "set-up (build, derivatives)",
                                     "C0"), (ipopt, "IPOPT", "C1"), (check, "check at 0.5°", "C3")):
            ax.bar(x, part, bottom=base, label=label, color=colour)
            base = [b + v for b, v in zip(base, part)]
        for xi, r in zip(x, sel):
            ax.text(xi, r["wall_s"], f"{r['iterations']} it\n{r['variables']} var", ha="center", va="bottom",
                    fontsize=7)
        ax.set_xticks(x, [str(r["variant"]) for r in sel])
        ax.set_xlabel(xlabel)
        ax.set_ylabel("wall time [s]")
        ax.set_ylim(0, 1.25 * max(r["wall_s"] for r in sel))
    axes[2].legend(fontsize=7, loc="upper left")
    ax = axes[3]
    sel = [r for r in rows if r["study"] == "harmonics"]
    h = [r["variant"] for r in sel]
    ax.semilogy(h, [r["wall_s"] for r in sel], "o-", label="balancecam (whole continuous call)")
    with_sl = [r for r in sel if "slsqp" in r]
    if with_sl:
        reached = [r for r in with_sl if r["slsqp"]["seconds_to_within"] is not None]
        capped = [r for r in with_sl if r["slsqp"]["seconds_to_within"] is None]
        ax.semilogy([r["variant"] for r in reached], [r["slsqp"]["seconds_to_within"] for r in reached], "s-",
                    color="C3", label="SLSQP to within 0.5 %")
        if capped:
            ax.semilogy([r["variant"] for r in capped], [r["slsqp"]["seconds"] for r in capped], "v", color="C3",
                        mfc="none", label="SLSQP stopped short of 0.5 % (at its end)")
    ax.set_xlabel("lift harmonics H")
    ax.set_ylabel("wall time [s]")
    ax.set_xticks(h)
    ax.legend(fontsize=7)
    fig.suptitle("gx120_optimal, continuous solve: time against the model's size (one machine, one run)")
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    raise SystemExit(main())
