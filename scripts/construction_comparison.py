"""The thesis' design as built, the thesis family optimised, the free-form optimum.

    python scripts/construction_comparison.py [--points 10]

Writes results/gx120_construction_comparison/README.md (the three-way table and every
constraint), comparison.json, window_sweep.csv and window_sweep.png (the
residual against the construction's moving-average window, each point the
construction family's optimum with the window held there). Same envelope
(problems/gx120_construction.toml's limits, 1200–3600 rpm) and the same
checking simulation (balancecam.design.evaluate, 0.5° grid) for all three.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from balancecam.design import evaluate  # noqa: E402
from balancecam.engine.model import run_engine  # noqa: E402
from balancecam.optimize.solve import solve_problem  # noqa: E402
from balancecam.problem import load_problem  # noqa: E402
from balancecam.seed import seed_design  # noqa: E402

OUT = ROOT / "results" / "gx120_construction_comparison"
CONSTRUCTION = ROOT / "problems" / "gx120_construction.toml"


def with_window(problem, window_deg, fixed=True):
    d = problem.design
    w = dataclasses.replace(d.variables.smoothing_window_deg, value=window_deg, fixed=fixed)
    return problem.replace(design=dataclasses.replace(d, variables=dataclasses.replace(d.variables, smoothing_window_deg=w)))


def with_convention(problem, convention):
    d = problem.design
    return problem.replace(design=dataclasses.replace(d, lift=dataclasses.replace(d.lift, torque_convention=convention)))


def init_from(out):
    """Warm start from a solved outcome: its scalars and speed deviation."""
    x = out.nlp.x
    init = {k: float(v[0]) for k, v in x.items() if np.asarray(v).size == 1}
    init["omega_dev_rad_s"] = np.asarray(x["omega_dev_rad_s"], dtype=float)
    return init


def row(label, ev, mech, nlp_std=None, seconds=None, window=None, extra=""):
    m, sp_, c = ev.metrics, mech.spring, ev.cam
    return {"design": label, "residual_velocity_std_rad_s": m["residual_velocity_std_rad_s"],
            "stock_velocity_std_rad_s": m["stock_velocity_std_rad_s"], "nlp_velocity_std_rad_s": nlp_std,
            "friction_loss_J_per_cycle": m["friction_loss_J_per_cycle"],
            "wire_diameter_m": sp_.wire_diameter_m, "mean_diameter_m": sp_.mean_diameter_m,
            "active_coils": sp_.active_coils, "free_length_m": sp_.free_length_m, "material": sp_.material,
            "rate_N_per_m": mech.rate_N_per_m, "preload_at_zero_lift_N": mech.preload_N,
            "spring_mass_kg": ev.spring.get("mass_kg"), "window_deg": window,
            "outer_radius_m": c.get("outer_radius_m"), "base_circle_radius_m": c.get("base_circle_radius_m"),
            "lift_min_m": c.get("min_lift_m"), "lift_max_m": c.get("max_lift_m"),
            "max_abs_pressure_angle_deg": c.get("max_pressure_angle_deg"),
            "roller": mech.hardware.roller.name if hasattr(mech.hardware.roller, "name") else "",
            "all_constraints_satisfied": all(v["satisfied"] for v in ev.constraints.values()),
            "violated": [n for n, v in ev.constraints.items() if not v["satisfied"]],
            "constraints": {n: {"value": v["value"], "limit": v["limit"], "satisfied": v["satisfied"]}
                            for n, v in ev.constraints.items()},
            "seconds": seconds, "note": extra}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--windows", default="20,40,60,90,120,180,270,360",
                    help="windows of the sweep [crank deg]")
    ap.add_argument("--keep-sweep", action="store_true", help="reuse the window sweep of comparison.json")
    args = ap.parse_args(argv)
    OUT.mkdir(parents=True, exist_ok=True)
    problem = load_problem(CONSTRUCTION)
    limits = problem.design.constraints
    rows, log = [], lambda s: print(s, file=sys.stderr, flush=True)

    # 1. the thesis' design as built (design-seed: Tables 6-7, 12-value average, its own parts)
    seed_problem = load_problem(ROOT / "problems" / "gx120_seed_design.toml")
    cycle = run_engine(seed_problem.engine, base_dir=seed_problem.base_dir)
    sd = seed_design(seed_problem, cycle)
    ev = evaluate(cycle, sd.mechanism, limits)
    rows.append(row("thesis design as built (design-seed, its spring and parts)", ev, sd.mechanism, window=120.0,
                    extra="Table 6 spring, 242 N at the base circle, 625 roller, module-2 gears, nylon bush"))

    # 2. the thesis family optimised (the shipped problem: energy convention, window free), and the
    #    thesis' printed convention for comparison
    t0 = time.perf_counter()
    best = solve_problem(problem, progress=False)
    sec = time.perf_counter() - t0
    assert best.status == "optimal", best.nlp.conflicts
    w_opt = float(best.nlp.x["smoothing_window_deg"][0])
    rows.append(row("thesis family optimised (construction, window free)", best.evaluation, best.mechanism,
                    math.sqrt(best.nlp.out["variance_rad2_s2"]), sec, w_opt,
                    f"torque convention {problem.design.lift.torque_convention}, {best.nlp.iterations} IPOPT iterations"))
    at12 = solve_problem(with_window(problem, 120.0), progress=False, init=init_from(best))
    rows.append(row("thesis family, window held at the thesis' 12 values (120°)", at12.evaluation, at12.mechanism,
                    math.sqrt(at12.nlp.out["variance_rad2_s2"]), at12.nlp.seconds, 120.0,
                    f"torque convention {problem.design.lift.torque_convention}") if at12.status == "optimal"
                else {"design": "thesis family at 120°", "note": at12.status})
    # 3. the free-form optimum (problems/gx120_optimal.toml, continuous NLP)
    free_problem = load_problem(ROOT / "problems" / "gx120_optimal.toml")
    t0 = time.perf_counter()
    free = solve_problem(free_problem, progress=False)
    fl = free_problem.design.lift
    rows.append(row(f"free-form optimum (gx120_optimal, {fl.nodes} nodes, band limit {fl.max_harmonic})",
                    free.evaluation, free.mechanism,
                    math.sqrt(free.nlp.out["variance_rad2_s2"]), time.perf_counter() - t0, 0.0))

    # the residual against the window
    if args.keep_sweep:
        sweep = json.loads((OUT / "comparison.json").read_text())["window_sweep"]
        write(rows, sweep, w_opt, problem)
        return
    sweep = []
    init = init_from(best)
    for w in sorted({float(v) for v in args.windows.split(",")} | {round(w_opt, 3)}):
        o = solve_problem(with_window(problem, w), progress=False, init=init)
        ok = o.status == "optimal"
        sweep.append({"window_deg": w, "points": w / problem.design.lift.construction_step_deg, "status": o.status,
                      "residual_velocity_std_rad_s": o.evaluation.metrics["residual_velocity_std_rad_s"] if ok else None,
                      "nlp_velocity_std_rad_s": math.sqrt(o.nlp.out["variance_rad2_s2"]) if ok else None,
                      "friction_loss_J_per_cycle": o.evaluation.metrics["friction_loss_J_per_cycle"] if ok else None,
                      "preload_N": float(o.nlp.x["preload_N"][0]), "rate_N_per_m": float(o.nlp.out["rate_N_per_m"]),
                      "all_constraints_satisfied": all(c["satisfied"] for c in o.evaluation.constraints.values()) if ok else False})
        log(f"window {w:g}°: {sweep[-1]['status']} {sweep[-1]['residual_velocity_std_rad_s']}")
    write(rows, sweep, w_opt, problem)


def write(rows, sweep, w_opt, problem):
    (OUT / "comparison.json").write_text(json.dumps({"rows": rows, "window_sweep": sweep, "optimal_window_deg": w_opt},
                                                    indent=1, default=float))
    with open(OUT / "window_sweep.csv", "w") as f:
        keys = list(sweep[0])
        f.write(",".join(keys) + "\n")
        for s in sweep:
            f.write(",".join("" if s[k] is None else str(s[k]) for k in keys) + "\n")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    ok = [s for s in sweep if s["residual_velocity_std_rad_s"] is not None]
    ax.plot([s["window_deg"] for s in ok], [s["residual_velocity_std_rad_s"] for s in ok], "o-",
            label="construction family, window held (checking simulation)")
    ax.axvline(120.0, color="tab:red", ls="--", label="thesis: 12 values x 10° = 120°")
    ax.axvline(w_opt, color="tab:green", ls=":", label=f"optimum, window free: {w_opt:.1f}°")
    free = rows[-1]["residual_velocity_std_rad_s"]
    ax.axhline(free, color="k", lw=0.8, label=f"free-form optimum {free:.3f} rad/s")
    ax.set_xlabel("moving-average window [crank deg] (points x 10°)")
    ax.set_ylabel("residual speed std [rad/s]")
    ax.set_title("GX120 1500 rpm, gx120_construction envelope")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(OUT / "window_sweep.png", dpi=120)

    def f(v, fmt="{:.3g}"):
        return "—" if v is None else fmt.format(v)
    lines = ["# gx120_construction: the thesis' method as an optimisable design family", "",
             "Regenerate with `python scripts/construction_comparison.py` (problem: "
             "[problems/gx120_construction.toml](../../problems/gx120_construction.toml); method: docs/design.md, "
             "\"The thesis' construction as a lift family\"). Every design is checked by the same simulation "
             "(`balancecam.design.evaluate`, 0.5° grid, 1500 rpm, every load across 1200–3600 rpm) against the same "
             "limits (gx120_construction's `[design.constraints]`, which are gx120_optimal's).", "",
             "| design | residual speed std [rad/s] | NLP std [rad/s] | friction [J/cycle] | window [deg] | spring | "
             "force at zero lift [N] | cam: outer / base circle [mm], lift [mm], max ψ | constraints |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "constraints" not in r:
            lines.append(f"| {r['design']} | {r.get('note')} |||||||")
            continue
        spring = (f"{r['material']} d {r['wire_diameter_m'] * 1e3:.2f} mm, D {r['mean_diameter_m'] * 1e3:.1f} mm, "
                  f"{r['active_coils']:.2f} coils, {r['rate_N_per_m'] / 1e3:.1f} kN/m, "
                  f"{f(r['spring_mass_kg'] and r['spring_mass_kg'] * 1e3, '{:.0f}')} g")
        camtxt = (f"{r['outer_radius_m'] * 1e3:.1f} / {r['base_circle_radius_m'] * 1e3:.1f}, "
                  f"{r['lift_min_m'] * 1e3:.1f}…{r['lift_max_m'] * 1e3:.1f}, {r['max_abs_pressure_angle_deg']:.1f}°")
        cons = "all satisfied" if r["all_constraints_satisfied"] else "violates " + ", ".join(r["violated"])
        lines.append(f"| {r['design']} | {r['residual_velocity_std_rad_s']:.3f} | {f(r['nlp_velocity_std_rad_s'], '{:.3f}')} | "
                     f"{r['friction_loss_J_per_cycle']:.3f} | {f(r['window_deg'], '{:.1f}')} | {spring} | "
                     f"{r['preload_at_zero_lift_N']:.0f} | {camtxt} | {cons} |")
    stock = rows[0]["stock_velocity_std_rad_s"]
    lines += ["", f"Stock engine with the thesis' mechanism inertia: {stock:.3f} rad/s (each design's own stock "
              "value includes its own gears and plate).", ""]
    opt = rows[1]["residual_velocity_std_rad_s"]
    at12 = rows[2].get("residual_velocity_std_rad_s")
    if at12:
        lines += [f"**Optimal window: {w_opt:.1f}° of crank ({w_opt / 10:.2f} values of 10°)**; the thesis' 12-value "
                  f"average (120°) with the rest re-optimised gives {at12:.3f} rad/s, the free window {opt:.3f} rad/s: "
                  f"{(at12 - opt):.3f} rad/s ({100 * (at12 - opt) / at12:.1f} %) better.", ""]
    ok = [x for x in sweep if x["residual_velocity_std_rad_s"] is not None]
    bad = [x["window_deg"] for x in sweep if x["residual_velocity_std_rad_s"] is None]
    res = [x["residual_velocity_std_rad_s"] for x in ok]
    interior = len(res) > 2 and 0 < int(np.argmin(res)) < len(res) - 1 and not any(b > ok[int(np.argmin(res))]["window_deg"] for b in bad)
    lines += [("The residual against the window has an interior minimum." if interior else
               "The residual against the window has **no interior stationary minimum**: it rises monotonically with "
               f"the window over {ok[0]['window_deg']:g}–{ok[-1]['window_deg']:g}°"
               + (f", and the NLP is infeasible at {', '.join(f'{b:g}' for b in bad)}°" if bad else "")
               + ": the optimum sits where a narrower window stops being buildable on this envelope."), ""]
    H = problem.design.lift.max_harmonic
    failing = [r["design"] for r in rows[1:3] if "constraints" in r and not r["all_constraints_satisfied"]]
    lines += [(f"Construction optima that fail the checking simulation: {', '.join(failing)}. " if failing else
               "Both construction optima pass every check of the checking simulation. ")
              + (f"The construction is band-limited to its first {H} harmonics (`design.lift.max_harmonic`), so the "
                 "NLP's surge rows hold every harmonic the cam has and the check (damped wave solution, all "
                 "harmonics, every speed) agrees with them. " if H else
                 "The construction is not band-limited (`max_harmonic = 0`): its harmonics above the surge ratio's "
                 "reach the coil in the check. ")
              + "The free-form row is the continuous NLP optimum of problems/gx120_optimal.toml (no discrete "
                "spring search).", ""]
    lines += ["## Residual against the window", "",
              "Each point: the construction family's optimum (spring, preload, plate) with the window held there, "
              "warm-started from the free-window optimum. ![window sweep](window_sweep.png)", "",
              "| window [deg] | points | residual std [rad/s] | NLP std [rad/s] | friction [J/cycle] | "
              "force at zero lift [N] | rate [kN/m] | status |", "|---|---|---|---|---|---|---|---|"]
    for s in sweep:
        lines.append(f"| {s['window_deg']:g} | {s['points']:.2f} | {f(s['residual_velocity_std_rad_s'], '{:.4f}')} | "
                     f"{f(s['nlp_velocity_std_rad_s'], '{:.4f}')} | {f(s['friction_loss_J_per_cycle'], '{:.3f}')} | "
                     f"{s['preload_N']:.0f} | {s['rate_N_per_m'] / 1e3:.2f} | {s['status']}"
                     f"{'' if s['all_constraints_satisfied'] else ' (check: violations)'} |")
    names = list(rows[0]["constraints"])
    for r in rows[1:]:
        names += [n for n in r.get("constraints", {}) if n not in names]
    lines += ["", "## Every constraint (checking simulation: value / limit, ✗ = violated)", "",
              "| constraint | " + " | ".join(r["design"] for r in rows if "constraints" in r) + " |",
              "|---|" + "---|" * sum("constraints" in r for r in rows)]
    for n in names:
        cells = []
        for r in rows:
            if "constraints" not in r:
                continue
            c = r["constraints"].get(n)
            cells.append("—" if c is None else f"{f(c['value'], '{:.4g}')} / {f(c['limit'], '{:.4g}')}"
                         + ("" if c["satisfied"] else " ✗"))
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    (OUT / "README.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
