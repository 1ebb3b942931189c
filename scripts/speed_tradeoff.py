"""What surviving the speed range costs: residual speed std at idle against the highest speed survived.

Solves ``problems/gx120_optimal.toml`` with its top design speed set to each of
``--speeds`` (and the lift band limit of the shipped problem), and at the
shipped 3600 rpm with each band limit of ``--harmonics``; checks every design
with the independent simulation across 1200–4200 rpm to find the highest speed
it survives (every constraint of the registry met at every speed up to it).
Writes ``tradeoff.csv``, ``tradeoff.json`` and ``tradeoff.png`` to ``--out``.

    python scripts/speed_tradeoff.py --out results/gx120_optimal_tradeoff
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

from balancecam.design import evaluate
from balancecam.problem import load_problem
from balancecam.optimize.solve import solve_problem


def variant(problem, *, max_speed_rpm=None, max_harmonic=None):
    d = problem.design
    cons = d.constraints if max_speed_rpm is None else dataclasses.replace(d.constraints, max_speed_rpm=max_speed_rpm)
    lift = d.lift if max_harmonic is None else dataclasses.replace(d.lift, max_harmonic=max_harmonic)
    return problem.replace(design=dataclasses.replace(d, constraints=cons, lift=lift))


def highest_speed_survived(out, problem, speeds):
    """The highest of ``speeds`` up to which the design meets every constraint [rpm] (0 = none)."""
    best = 0.0
    for rpm in speeds:
        lim = dataclasses.replace(problem.design.constraints, max_speed_rpm=float(rpm), speed_points=2)
        ev = evaluate(out.cycle, out.mechanism, lim)
        if not all(c["satisfied"] for c in ev.constraints.values()):
            break
        best = float(rpm)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", default=str(Path(__file__).resolve().parents[1] / "problems" / "gx120_optimal.toml"))
    ap.add_argument("--speeds", default="1500,2400,3000,3600", help="top design speeds [rpm]")
    ap.add_argument("--harmonics", default="2,3,4,5,6,8", help="band limits tried at the shipped top speed")
    ap.add_argument("--out", default="results/gx120_optimal_tradeoff")
    args = ap.parse_args(argv)
    base = load_problem(args.problem)
    top = base.design.constraints.max_speed_rpm
    runs = [("speed", float(s), base.design.lift.max_harmonic) for s in args.speeds.split(",")]
    runs += [("harmonic", top, int(h)) for h in args.harmonics.split(",") if int(h) != base.design.lift.max_harmonic]
    check_speeds = np.arange(1500.0, 4201.0, 300.0)
    rows = []
    for i, (study, rpm, H) in enumerate(runs, 1):
        print(f"[{i}/{len(runs)}] top speed {rpm:g} rpm, {H} harmonics ...", file=sys.stderr, flush=True)
        out = solve_problem(variant(base, max_speed_rpm=rpm, max_harmonic=H), progress=False)
        row = {"study": study, "design_max_speed_rpm": rpm, "max_harmonic": H, "status": out.status}
        if out.evaluation is not None:
            m = out.evaluation.metrics
            active = sorted(k for k, c in out.evaluation.constraints.items()
                            if c["relative_margin"] is not None and c["relative_margin"] < 0.01)
            row.update(residual_velocity_std_rad_s=m["residual_velocity_std_rad_s"],
                       stock_velocity_std_rad_s=m["stock_velocity_std_rad_s"],
                       friction_loss_J_per_cycle=m["friction_loss_J_per_cycle"],
                       highest_speed_survived_rpm=highest_speed_survived(out, base, check_speeds),
                       active=" ".join(active), ipopt_iterations=out.nlp.iterations)
        rows.append(row)
        print(f"    {row.get('residual_velocity_std_rad_s', float('nan')):.3f} rad/s, survives "
              f"{row.get('highest_speed_survived_rpm', 0):g} rpm", file=sys.stderr, flush=True)
    outdir = Path(args.out)
    outdir.mkdir(parents=True, exist_ok=True)
    keys = sorted({k for r in rows for k in r}, key=lambda k: list(rows[0]).index(k) if k in rows[0] else 99)
    with open(outdir / "tradeoff.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    (outdir / "tradeoff.json").write_text(json.dumps(rows, indent=2))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    sp_rows = [r for r in rows if r["study"] == "speed" and "residual_velocity_std_rad_s" in r]
    a1.plot([r["highest_speed_survived_rpm"] for r in sp_rows], [r["residual_velocity_std_rad_s"] for r in sp_rows], "o-")
    for r in sp_rows:
        a1.annotate(f"designed to {r['design_max_speed_rpm']:g}", (r["highest_speed_survived_rpm"], r["residual_velocity_std_rad_s"]),
                    fontsize=8, xytext=(4, 4), textcoords="offset points")
    if sp_rows:
        a1.axhline(sp_rows[0]["stock_velocity_std_rad_s"], color="grey", ls="--", label="stock engine")
    a1.set_xlabel("highest engine speed survived [rpm]")
    a1.set_ylabel("residual speed std at 1500 rpm [rad/s]")
    a1.set_title(f"{base.name}: smoothing vs speed range ({base.design.lift.max_harmonic} harmonics)")
    a1.legend()
    h_rows = sorted([r for r in rows if r["design_max_speed_rpm"] == top and r["max_harmonic"] and
                     "residual_velocity_std_rad_s" in r], key=lambda r: r["max_harmonic"])
    a2.plot([r["max_harmonic"] for r in h_rows], [r["residual_velocity_std_rad_s"] for r in h_rows], "s-")
    a2.set_xlabel("lift band limit [cam harmonics]")
    a2.set_ylabel("residual speed std at 1500 rpm [rad/s]")
    a2.set_title(f"designed to {top:g} rpm")
    fig.tight_layout()
    fig.savefig(outdir / "tradeoff.png", dpi=120)
    print(f"wrote {outdir}", file=sys.stderr)


if __name__ == "__main__":
    main()
