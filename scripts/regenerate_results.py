"""Regenerate results/: every shipped problem's outputs and results/README.md.

    python scripts/regenerate_results.py            # everything (~15-30 min on 2 cores)
    python scripts/regenerate_results.py --only gx120_idle gx120_seed_design
    python scripts/regenerate_results.py --no-pareto     # everything but the Pareto sweeps
    python scripts/regenerate_results.py --readme-only   # rebuild README.md from existing outputs

Discovers problems/*.toml and picks the command from the sections present:

* ``[design.variables]``         → ``balancecam solve`` (+ ``balancecam pareto --points 15`` for the
                                  problems in PARETO_PROBLEMS, into results/<name>_pareto/,
                                  ``balancecam pareto --objective added_mass`` for FAMILY_PROBLEMS into
                                  results/<name>_added_mass/ (flywheel only, mechanism only, both), and
                                  ``scripts/speed_tradeoff.py`` for TRADEOFF_PROBLEMS into
                                  results/<name>_tradeoff/, and ``balancecam solve --process`` over
                                  PROCESS_PROBLEMS' processes into results/<name>_process/)
* ``[mechanism]``, nothing to optimise → ``balancecam design-seed``
* a bench study (``problem = ...``) → ``balancecam bench``
* otherwise                      → ``balancecam simulate``

each into results/<problem name>/, then writes report.md/report.html into
every design folder (``balancecam report``) and results/README.md with each
problem's headline figures next to the thesis' where it has one. A problem
that fails is reported in the README (and the exit status is 1); the others
are still regenerated.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))  # speed_tradeoff.py beside this script
PARETO_PROBLEMS = ("gx120_optimal",)
PARETO_POINTS = 15
TRADEOFF_PROBLEMS = ("gx120_optimal",)
#: Problems whose three-family front of added mass against residual is regenerated (generator_196cc is
#: the engines issue's generator problem: a name without a problem file here is skipped).
FAMILY_PROBLEMS = ("gx120_optimal", "generator_196cc")
#: Solved again with the cutting process as a design choice (``solve --process``) into results/<name>_process/.
PROCESS_PROBLEMS = {"gx120_optimal": ("laser", "ground")}
FAMILY_POINTS = 9
BENCH_STUDIES = ("gx120_bench.toml",)

# Thesis figures for the GX120 at 1500 rpm (thesis §3.3, §4.5-4.6; also in
# shared/reference/seed_figures.toml), shown next to our results.
THESIS = {
    "stock_velocity_std_rad_s": 3.58,                  # experimental, stock engine with the mechanism's inertia
    "stock_no_mechanism_velocity_std_rad_s": 3.74,     # experimental, stock engine alone
    "experimental_with_mechanism_velocity_std_rad_s": 2.07,
    "simulated_with_mechanism_velocity_std_rad_s": 1.56,
    "simulated_omega_range_rad_s": (145.0, 155.0),     # Fig. 56
    "spring": "d 4 mm, D 27 mm (OD 31), 5 active coils, 24.2 kN/m measured, preload 242 N",
    "cam": "initial radius 50 mm, roller 8 mm",
}


def choose_command(problem) -> str:
    from balancecam.problem import has_design_variables

    if has_design_variables(problem):
        return "solve"
    if problem.mechanism is not None:
        return "design-seed"
    return "simulate"


def run_problem(path: Path, results: Path, workers: int, log, pareto: bool = True) -> dict:
    from balancecam.cli import main as balancecam
    from balancecam.problem import load_problem
    from balancecam.report import write_report

    if path.name in BENCH_STUDIES:
        return run_bench(path, results, log)
    problem = load_problem(path)
    cmd = choose_command(problem)
    out = results / problem.name
    entry = {"problem": problem.name, "file": f"problems/{path.name}", "command": cmd, "folder": problem.name}
    t0 = time.perf_counter()
    argv = [cmd, str(path), "--out", str(out)] + (["--quiet"] if cmd == "solve" else [])
    log(f"== balancecam {' '.join(argv)}")
    rc = balancecam(argv)
    entry["seconds"] = time.perf_counter() - t0
    entry["rc"] = rc
    if cmd != "simulate" and (out / "design.json").is_file():
        write_report(out, html=True)
    if cmd == "solve" and problem.name in TRADEOFF_PROBLEMS and pareto:
        from speed_tradeoff import main as tradeoff
        log(f"== scripts/speed_tradeoff.py --problem {path} --out {results / (problem.name + '_tradeoff')}")
        t0 = time.perf_counter()
        tradeoff(["--problem", str(path), "--out", str(results / f"{problem.name}_tradeoff")])
        entry["tradeoff_seconds"] = time.perf_counter() - t0
    if cmd == "solve" and problem.name in FAMILY_PROBLEMS:
        fout = results / f"{problem.name}_added_mass"
        entry["family_folder"] = fout.name
        if pareto:
            argv = ["pareto", str(path), "--objective", "added_mass", "--points", str(FAMILY_POINTS), "--workers",
                    str(workers), "--out", str(fout)]
            log(f"== balancecam {' '.join(argv)}")
            t0 = time.perf_counter()
            entry["family_rc"] = balancecam(argv)
            entry["family_seconds"] = time.perf_counter() - t0
    if cmd == "solve" and problem.name in PROCESS_PROBLEMS:
        qout = results / f"{problem.name}_process"
        entry["process_folder"] = qout.name
        if pareto:
            argv = ["solve", str(path), "--process", *PROCESS_PROBLEMS[problem.name], "--quiet", "--out", str(qout)]
            log(f"== balancecam {' '.join(argv)}")
            t0 = time.perf_counter()
            entry["process_rc"] = balancecam(argv)
            if (qout / "design.json").is_file():
                write_report(qout, html=True)
            entry["process_seconds"] = time.perf_counter() - t0
    if cmd == "solve" and problem.name in PARETO_PROBLEMS:
        pout = results / f"{problem.name}_pareto"
        entry["pareto_folder"] = pout.name
        if not pareto:
            return entry
        argv = ["pareto", str(path), "--points", str(PARETO_POINTS), "--workers", str(workers), "--html", "knee",
                "--out", str(pout)]
        log(f"== balancecam {' '.join(argv)}")
        t0 = time.perf_counter()
        entry["pareto_rc"] = balancecam(argv)
        entry["pareto_seconds"] = time.perf_counter() - t0
    return entry


def run_bench(path: Path, results: Path, log) -> dict:
    """``balancecam bench`` on a bench study file into results/<study name>/."""
    import tomllib

    from balancecam.cli import main as balancecam

    name = tomllib.loads(path.read_text()).get("name", path.stem)
    out = results / name
    entry = {"problem": name, "file": f"problems/{path.name}", "command": "bench", "folder": name}
    argv = ["bench", str(path), "--out", str(out), "--force"]
    log(f"== balancecam {' '.join(argv)}")
    t0 = time.perf_counter()
    entry["rc"] = balancecam(argv)
    entry["seconds"] = time.perf_counter() - t0
    return entry


# ---------------------------------------------------------------------------
# README
# ---------------------------------------------------------------------------


def _f(v, digits=3):
    return "n/a" if v is None else f"{v:.{digits}g}"


def headline(results: Path, name: str) -> dict:
    """Headline figures of one problem's result folder."""
    folder = results / name
    if (folder / "bench.json").is_file():
        b = json.loads((folder / "bench.json").read_text())
        best = min(b["hypotheses"], key=lambda h: h["rms_residual"])
        return {"status": "bench", "note": (f"best fit {best['name']}: rms {100 * best['rms_residual']:.1f} %, worst "
                                            f"{100 * best['max_abs_residual']:.0f} % of the 8 bench numbers; "
                                            f"done-when {'met' if b['done_when_met'] else 'not met'} "
                                            f"([bench.md]({name}/bench.md), docs/validation.md)")}
    if (folder / "design.json").is_file():
        r = json.loads((folder / "design.json").read_text())
        if r.get("status") not in ("optimal", "evaluated"):
            return {"status": r.get("status"), "note": r.get("message")}
        m, s, c = r["metrics"], r["spring"], r["cam"]
        bad = [k for k, v in r.get("constraints", {}).items() if not v["satisfied"]]
        fly = r.get("flywheel") or {}
        by_speed = (fly.get("mechanism") or {}).get("by_speed") or []
        top = max(by_speed, key=lambda row: row["speed_rpm"]) if by_speed else None
        return {"status": r["status"], "stock": m["stock_velocity_std_rad_s"],
                "flywheel_kg": (fly.get("equivalent") or {}).get("rim_mass_kg"),
                "mechanism_kg": fly.get("total_added_mass_kg"),
                "friction_W": None if not fly else (f"{fly['mechanism']['friction_power_W']:.0f}"
                                                    + (f" / {top['friction_power_W']:.0f} at {top['speed_rpm']:g} rpm"
                                                       if top else "")),
                "residual": m["residual_velocity_std_rad_s"], "friction": m["friction_loss_J_per_cycle"],
                "spring": (f"d {s['wire_diameter_m'] * 1e3:.2f} mm, D {s['mean_diameter_m'] * 1e3:.1f} mm, "
                           f"{s['active_coils']:.2f} active coils, {s['rate_N_per_m'] * 1e-3:.1f} kN/m, "
                           f"force at zero lift {s['preload_N']:.0f} N, {s['mass_kg'] * 1e3:.0f} g"),
                "cam": (f"R0 {c['base_radius_m'] * 1e3:.1f} mm, outer {c['outer_radius_m'] * 1e3:.1f} mm, "
                        f"lift {c['min_lift_m'] * 1e3:.1f}…{c['max_lift_m'] * 1e3:.1f} mm, "
                        f"max |ψ| {c['max_pressure_angle_deg']:.1f}°"),
                "violated": bad}
    if (folder / "summary.json").is_file():
        s = json.loads((folder / "summary.json").read_text())
        return {"status": "simulated", "stock": s.get("omega_std_rad_s"),
                "note": (f"speed {s.get('omega_min_rad_s', 0):.1f}–{s.get('omega_max_rad_s', 0):.1f} rad/s, "
                         f"total torque peak {s.get('total_torque_peak_Nm', 0):.1f} N m"
                         + (", stalls" if s.get("stalled") else ""))}
    return {"status": "missing"}


def thesis_column(name: str, command: str) -> str:
    """The thesis' figures for a GX120 row (speed std, rad/s), short; details in the README's thesis section."""
    if not name.startswith("gx120"):
        return "—"
    t = THESIS
    if command == "simulate":
        return f"stock {t['stock_no_mechanism_velocity_std_rad_s']} (exp.)"
    return (f"stock {t['stock_velocity_std_rad_s']} → {t['experimental_with_mechanism_velocity_std_rad_s']} (exp.) / "
            f"{t['simulated_with_mechanism_velocity_std_rad_s']} (sim.)")


def family_section(results: Path, folder: str) -> list[str]:
    """README lines of a three-family front (``balancecam pareto --objective added_mass``)."""
    pj = results / folder / "pareto.json"
    if not pj.is_file():
        return ["", f"## {folder}", "", "missing (the family front did not finish)"]
    s = json.loads(pj.read_text())
    labels = {"flywheel": "flywheel only", "mechanism": "mechanism only", "both": "mechanism + flywheel", None: "none"}
    unit = s["objective_unit"]
    lines = ["", f"## Worth building? Flywheel, mechanism or both: [{folder}]({folder}/)", "",
             f"`balancecam pareto problems/{s['problem']}.toml --objective {s['objective']} --points "
             f"{len(s['levels_rad_s'])}`: each family minimises the {s['objective'].replace('_', ' ')} held to a "
             f"residual speed std; {s['wall_seconds']:.0f} s wall with {s['workers']} worker(s) "
             f"(docs/flywheel.md). ![three families]({folder}/pareto.png)", ""]
    lines += ["Cheapest family: " + "; ".join(f"{labels[r['family']]} from {r['from_rad_s']:.3g} to "
                                                f"{r['to_rad_s']:.3g} rad/s" for r in s["winning_ranges"]) + ".", ""]
    for c in s.get("crossovers") or []:
        if c.get("level_rad_s") is not None:
            lines += [f"{labels[c['below']].capitalize()} below, {labels[c['above']]} above about "
                      f"{c['level_rad_s']:.3g} rad/s (interpolated in 1/σ between levels).", ""]
    k = s.get("knee")
    if k:
        lines += [f"Knee of the mechanism + flywheel front: [{k['design_dir']}]({folder}/{k['design_dir']}/report.html), "
                  f"{k[s['objective_column']]:.3g} {unit} at {k['residual_velocity_std_rad_s']:.3g} rad/s "
                  f"(flywheel change {k['flywheel_inertia_kg_m2']:+.3g} kg m²).", ""]
    lines += [f"| residual std ≤ [rad/s] | flywheel only [{unit}] | mechanism only [{unit}] | "
              f"mechanism + flywheel [{unit}] | cheapest |", "|---|---|---|---|---|"]
    for r in s["winners"]:
        cells = [_f(r[f], 4) if r[f] is not None and r[f] == r[f] else "—" for f in ("flywheel", "mechanism", "both")]
        lines.append(f"| {r['level_rad_s']:.3g} | " + " | ".join(cells) + f" | {labels[r['winner']]} |")
    return lines


def process_section(results: Path, folder: str) -> list[str]:
    """README lines of a design solved with the cutting process as a choice (``solve --process``)."""
    dj = results / folder / "design.json"
    if not dj.is_file():
        return ["", f"## {folder}", "", "missing (the process choice did not finish)"]
    r = json.loads(dj.read_text())
    pc = r.get("process_choice") or {}
    lines = ["", f"## Which cutting process: [{folder}]({folder}/)", "",
             f"`balancecam solve problems/{r['problem']}.toml --process {' '.join(pc.get('options', []))}`: each "
             f"process designed and checked as built, rule '{pc.get('rule')}' (docs/as-built.md). "
             f"**{pc.get('reason')}.** ![processes]({folder}/processes.png)", "",
             "| process | relative cost | residual std [rad/s] | pass every check as built | back-offs |", "|---|---|---|---|---|"]
    for q in pc.get("rows", []):
        share = q["all_checks_pass_probability"]
        passed = "—" if share is None else f"{100 * share:.2f} % of {q['pass_measured_on']}"
        lines.append(f"| {q['process']}{' (chosen)' if q['chosen'] else ''} | {q['relative_cost']:g} | "
                     f"{_f(q['residual_velocity_std_rad_s'], 4)} | {passed} | {q['backoff'] or 'none'} |")
    return lines


def write_readme(results: Path, entries: list[dict]) -> None:
    lines = ["# results/", "",
             "Outputs of every shipped problem (problems/*.toml), regenerated by one command:", "",
             "    python scripts/regenerate_results.py", "",
             "It picks the command by the sections present: `[design.variables]` → `balancecam solve` (and "
             f"`balancecam pareto --points {PARETO_POINTS}` and `scripts/speed_tradeoff.py` for "
             f"{', '.join(PARETO_PROBLEMS)}, `balancecam pareto --objective added_mass --points {FAMILY_POINTS}` "
             f"for {', '.join(FAMILY_PROBLEMS)}), a `[mechanism]` with nothing to optimise → `balancecam design-seed`, "
             "a bench study (gx120_bench.toml) → `balancecam bench`, otherwise `balancecam simulate`; each into "
             "`results/<problem name>/`. Design folders hold design.json, profile.csv, velocity.csv, cam.dxf, "
             "cam.svg, spring.txt, plots and report.md / report.html (`balancecam report DIR` rewrites them). "
             "Regenerate whenever the outputs change; new problem files are picked up by the same rules. "
             "The slow acceptance check of the 15-point front (monotone, all feasible, thesis design on or above it) "
             "with serial and parallel wall-clock times is `python benchmarks/pareto_front.py`; see docs/pareto.md.",
             "",
             "Speed std is the crank-speed standard deviation over one cycle in periodic steady state at the "
             "verification step; \"stock\" includes the mechanism's added inertia without cam action (the "
             "thesis' §4.5.1 baseline) for design problems, the bare engine for `simulate`.", "",
             "Thesis (GX120 at 1500 rpm, its §4.5–4.6): stock engine "
             f"{THESIS['stock_no_mechanism_velocity_std_rad_s']} rad/s measured, "
             f"{THESIS['stock_velocity_std_rad_s']} rad/s with the mechanism's inertia; with its mechanism "
             f"{THESIS['experimental_with_mechanism_velocity_std_rad_s']} rad/s measured and "
             f"{THESIS['simulated_with_mechanism_velocity_std_rad_s']} rad/s simulated; its simulated idle speed "
             f"{THESIS['simulated_omega_range_rad_s'][0]:.0f}–{THESIS['simulated_omega_range_rad_s'][1]:.0f} rad/s. "
             f"Its mechanism: spring {THESIS['spring']}; cam {THESIS['cam']} (gx120_seed_design rebuilds it).", "",
             "Design folders also compare the design with the flywheel it replaces (design.json `flywheel`, the "
             "report's \"Worth building?\" section; docs/flywheel.md): the equivalent flywheel's mass as a steel "
             "rim at `[flywheel] max_radius_m`, the mechanism's own mass (its parts, plus any flywheel change of "
             "the design) and its guide friction power at the operating point and at top speed.", "",
             "| problem | command | stock speed std [rad/s] | residual speed std [rad/s] | friction [J/cycle] | "
             "equivalent flywheel [kg] | mechanism [kg] | friction power [W] | "
             "spring | cam | thesis speed std [rad/s] | time [s] |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for e in entries:
        h = headline(results, e["folder"])
        status = h.get("status")
        extra = ""
        if h.get("violated"):
            extra = f" (violates: {', '.join(h['violated'])})"
        if status not in ("optimal", "evaluated", "simulated", "bench"):
            extra = f" **{status}**: {h.get('note') or ''}"
        lines.append(f"| [{e['problem']}]({e['folder']}/) | {e['command']} | {_f(h.get('stock'))} | "
                     f"{_f(h.get('residual'))}{extra} | {_f(h.get('friction'))} | {_f(h.get('flywheel_kg'))} | "
                     f"{_f(h.get('mechanism_kg'))} | {h.get('friction_W') or 'n/a'} | {h.get('spring', h.get('note', ''))} | "
                     f"{h.get('cam', '')} | {thesis_column(e['problem'], e['command'])} | "
                     f"{'n/a' if e.get('seconds') is None else format(e['seconds'], '.0f')} |")
    for e in entries:
        if not e.get("pareto_folder"):
            continue
        pj = results / e["pareto_folder"] / "pareto.json"
        if not pj.is_file():
            lines += ["", f"## {e['pareto_folder']}", "", "missing (pareto did not finish)"]
            continue
        s = json.loads(pj.read_text())
        col = s["objective_column"]
        lines += ["", f"## Pareto front: [{e['pareto_folder']}]({e['pareto_folder']}/)", "",
                  f"{s['points']} points (ε-constraint on {col}), {s['feasible']} feasible, dominated "
                  f"{s['dominated'] or 'none'}, failed {s['failed'] or 'none'}; {s['wall_seconds']:.0f} s wall "
                  f"with {s['workers']} worker(s). ![front]({e['pareto_folder']}/pareto.png)", ""]
        k = s.get("knee")
        if k:
            lines.append(f"Knee: [{k['design_dir']}]({e['pareto_folder']}/{k['design_dir']}/report.html), "
                         f"{col} {k[col]:.3g}, residual std {k['residual_velocity_std_rad_s']:.3g} rad/s, spring "
                         f"d {k['wire_diameter_m'] * 1e3:.2f} mm × D {k['mean_diameter_m'] * 1e3:.1f} mm × "
                         f"{k['active_coils']:.1f} coils, preload {k['preload_N']:.0f} N.")
        t = s.get("thesis")
        if t:
            tv = t["values"]
            lines.append("")
            lines.append(f"Thesis design ({t['problem']}'s mechanism built by the thesis' construction on the same "
                         f"engine and limits): {col} {tv[col]:.3g}, residual std "
                         f"{tv['residual_velocity_std_rad_s']:.3g} rad/s — **{t['position']}** the front (front std "
                         f"there {_f(t.get('front_std_rad_s'))} rad/s)"
                         + ("" if t["feasible"] else f"; it violates {', '.join(t['violated'])}") + ".")
        lines += ["", f"| {col} | residual std [rad/s] |", "|---|---|"]
        lines += [f"| {x:.4g} | {y:.4g} |" for x, y in zip(s["front"][col], s["front"]["residual_velocity_std_rad_s"])]
    for e in entries:
        if e.get("family_folder"):
            lines += family_section(results, e["family_folder"])
    for e in entries:
        if e.get("process_folder"):
            lines += process_section(results, e["process_folder"])
    for e in entries:
        tj = results / f"{e['folder']}_tradeoff" / "tradeoff.json"
        if e.get("command") != "solve" or not tj.is_file():
            continue
        rows = json.loads(tj.read_text())
        lines += ["", f"## What surviving the speed range costs: [{e['folder']}_tradeoff]({e['folder']}_tradeoff/)", "",
                  "Residual speed std at the operating point for designs held to every check up to a top speed, and at "
                  "the shipped top speed for lift band limits (docs/machine-elements.md). "
                  f"![trade-off]({e['folder']}_tradeoff/tradeoff.png)", "",
                  "| study | designed to [rpm] | harmonics | residual std [rad/s] | survives to [rpm] | active constraints |",
                  "|---|---|---|---|---|---|"]
        for r in rows:
            lines.append(f"| {r['study']} | {r['design_max_speed_rpm']:g} | {r['max_harmonic']} | "
                         f"{_f(r.get('residual_velocity_std_rad_s'))} | {_f(r.get('highest_speed_survived_rpm'), 4)} | "
                         f"{r.get('active', '')} |")
    cmp_readme = results / "gx120_construction_comparison" / "README.md"
    if cmp_readme.is_file():
        lines += ["", "## The thesis' construction as a design family: "
                  "[gx120_construction_comparison](gx120_construction_comparison/README.md)", "",
                  "The thesis' design as built, the construction family optimised (window free) and the free-form "
                  "optimum on one envelope and one check; `python scripts/construction_comparison.py` regenerates it.",
                  "", "| design | residual std [rad/s] | friction [J/cycle] | window [deg] | spring | constraints |",
                  "|---|---|---|---|---|---|"]
        cmp = json.loads((cmp_readme.parent / "comparison.json").read_text())
        for r in cmp["rows"]:
            if r.get("residual_velocity_std_rad_s") is None:
                continue
            spring = (f"{r['material']} d {1e3 * r['wire_diameter_m']:.2f} mm, {r['active_coils']:.2f} coils, "
                      f"{r['rate_N_per_m'] / 1e3:.1f} kN/m")
            window = "—" if r.get("window_deg") is None else f"{r['window_deg']:.1f}"
            verdict = "all satisfied" if r["all_constraints_satisfied"] else f"violates {len(r['violated'])}"
            lines.append(f"| {r['design']} | {r['residual_velocity_std_rad_s']:.3f} | "
                         f"{r['friction_loss_J_per_cycle']:.3f} | {window} | {spring} | {verdict} |")
    ms = results / "gx120_optimal_multistart" / "multistart.json"
    if ms.is_file():
        m = json.loads(ms.read_text())
        lines += ["", "## Global-optimality evidence: [gx120_optimal_multistart](gx120_optimal_multistart/multistart.md)", "",
                  f"`python benchmarks/multistart.py`: {m['count']} starts spread over the variable box, {m['feasible']} "
                  f"reached a design that meets every check, best {_f(m['best_residual_velocity_std_rad_s'], 4)} rad/s, "
                  f"spread {_f(m['spread_rad_s'])} rad/s, {m['within_1_percent']} within 1 % of the best."]
    (results / "README.md").write_text("\n".join(lines) + "\n")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Regenerate results/ for every problems/*.toml")
    ap.add_argument("--only", nargs="+", metavar="NAME", help="only these problems (file stems or names)")
    ap.add_argument("--results", default=str(ROOT / "results"), help="results folder (default results/)")
    ap.add_argument("--workers", type=int, default=2, help="pareto workers (default 2)")
    ap.add_argument("--no-pareto", action="store_true", help="do not re-run the Pareto sweeps (keep their folders)")
    ap.add_argument("--readme-only", action="store_true", help="only rebuild README.md from existing outputs")
    args = ap.parse_args(argv)
    from balancecam.problem import load_problem

    results = Path(args.results)
    results.mkdir(parents=True, exist_ok=True)
    index = results / "index.json"
    old = {e["problem"]: e for e in json.loads(index.read_text())} if index.is_file() else {}
    log = lambda msg: print(msg, file=sys.stderr, flush=True)
    entries, rc = [], 0
    paths = sorted((ROOT / "problems").glob("*.toml"))
    # bench studies last: they evaluate the freshly regenerated optimum
    for path in [p for p in paths if p.name not in BENCH_STUDIES] + [p for p in paths if p.name in BENCH_STUDIES]:
        if path.name in BENCH_STUDIES:
            if args.readme_only or (args.only and path.stem not in args.only):
                entries.append(old.get(path.stem) or {"problem": path.stem, "file": f"problems/{path.name}",
                                                      "command": "bench", "folder": path.stem})
            else:
                e = run_bench(path, results, log)
                rc |= int(bool(e.get("rc")))
                entries.append(e)
            continue
        problem = load_problem(path)
        skip = args.readme_only or (args.only and path.stem not in args.only and problem.name not in args.only)
        if skip:
            prev = old.get(problem.name) or {"problem": problem.name, "file": f"problems/{path.name}",
                                             "command": choose_command(problem), "folder": problem.name}
            if problem.name in PARETO_PROBLEMS:
                prev.setdefault("pareto_folder", f"{problem.name}_pareto")
            if problem.name in FAMILY_PROBLEMS:
                prev.setdefault("family_folder", f"{problem.name}_added_mass")
            if problem.name in PROCESS_PROBLEMS:
                prev.setdefault("process_folder", f"{problem.name}_process")
            entries.append(prev)
            continue
        try:
            e = run_problem(path, results, args.workers, log, pareto=not args.no_pareto)
            if args.no_pareto and problem.name in old and "pareto_seconds" in old[problem.name]:
                e["pareto_seconds"] = old[problem.name]["pareto_seconds"]
        except Exception as exc:  # keep going: one broken problem must not stop the others
            log(f"!! {path.name}: {type(exc).__name__}: {exc}")
            e = {"problem": problem.name, "file": f"problems/{path.name}", "command": choose_command(problem),
                 "folder": problem.name, "rc": 1, "error": str(exc)}
        rc |= (int(bool(e.get("rc"))) | int(bool(e.get("pareto_rc"))) | int(bool(e.get("family_rc")))
               | int(bool(e.get("process_rc"))))
        entries.append(e)
    index.write_text(json.dumps(entries, indent=2) + "\n")
    write_readme(results, entries)
    log(f"wrote {results}/README.md")
    return rc


if __name__ == "__main__":
    sys.exit(main())
