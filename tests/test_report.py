"""The design report: tables against design.json, embedded plots, spring working range."""

import base64
import json
import re
from pathlib import Path

import pytest

from balancecam import record
from balancecam import spring as sp
from balancecam.cli import main as balancecam
from balancecam.errors import UserError
from balancecam.problem import load_problem
from balancecam.report import allowable_force, constraint_margin, write_report

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


@pytest.fixture(scope="module")
def seed_folder(tmp_path_factory):
    """A design-seed folder of the thesis mechanism (~2 s)."""
    out = tmp_path_factory.mktemp("report") / "seed"
    assert balancecam(["design-seed", str(PROBLEMS / "gx120_seed_design.toml"), "--out", str(out)]) == 0
    return out


def test_margins_closed_form():
    # max: limit − value; min: value − limit; relative to |limit|
    assert constraint_margin({"value": 25.0, "limit": 30.0, "kind": "max"}) == pytest.approx((5.0, 5.0 / 30.0))
    a, r = constraint_margin({"value": 10.0, "limit": 20.0, "kind": "min"})
    assert a == pytest.approx(-10.0) and r == pytest.approx(-0.5)
    assert constraint_margin({"value": 3.0, "limit": 0.0, "kind": "min"}) == (3.0, None)
    assert constraint_margin({"value": None, "limit": None, "kind": "max"}) == (None, None)


def test_allowable_force_matches_the_stress_formula(seed_folder):
    # Independent check: the corrected stress of the design's spring at the
    # reported allowable force equals the allowable stress (Bergsträsser,
    # the problem's default correction), via balancecam.spring.shear_stress.
    rec = json.loads((seed_folder / "design.json").read_text())
    s = rec["spring"]
    F = allowable_force(s)
    tau = float(sp.shear_stress(F, s["wire_diameter_m"], s["mean_diameter_m"], "bergstrasser"))
    assert tau == pytest.approx(s["allowable_shear_stress_Pa"], rel=1e-9)


def test_report_lists_every_constraint_with_its_status(seed_folder):
    write_report(seed_folder)
    md = (seed_folder / "report.md").read_text()
    rec = json.loads((seed_folder / "design.json").read_text())
    for name, c in rec["constraints"].items():
        row = next((l for l in md.splitlines() if f"| {name} |" in l), None)
        assert row is not None, name
        assert row.rstrip().endswith("| OK |") == c["satisfied"], row
        if c["value"] is not None and abs(c["value"]) != float("inf"):
            shown = float(row.split("|")[3])
            # 4 significant digits in the table, in the engineering unit of the row (MPa, mm, N, h)
            assert shown == pytest.approx(c["value"] * c["show_factor"], rel=5e-4)
            assert f"| {c['show_unit'] or '-'} |" in row  # a dimensionless row shows '-'
        else:
            # no number to show: the row says why instead (the thesis spring, L0 = 80 mm, D = 27 mm, is
            # below Shigley's absolute-stability length 2.63 D/α, Eq. 10-13: its buckling safety has no value)
            assert c["value"] is None, (name, c["value"])
            want = {"spring_buckling_safety": "absolutely stable"}.get(name, "none (does not apply)")
            assert row.split("|")[3].strip() == want, row
    # the thesis design violates limits (pressure angle, spring stress, machine elements): the verdict names them
    failed = [k for k, c in rec["constraints"].items() if not c["satisfied"]]
    assert failed and f"**Verdict: FAIL: {len(failed)} constraint(s) violated** — {', '.join(failed)}" in md
    # design-seed has neither bound nor verification
    assert "| lower bound on residual speed std | n/a |" in md
    assert "n/a: this design was not optimised" in md
    # thesis figures next to the GX120 results
    assert "2.07 rad/s measured, 1.56 rad/s simulated" in md


def test_html_is_self_contained_and_embeds_the_folder_plots(seed_folder):
    write_report(seed_folder)
    html = (seed_folder / "report.html").read_text()
    srcs = re.findall(r"src='([^']*)'", html)
    assert srcs and all(s.startswith("data:image/png;base64,") for s in srcs)
    assert not re.search(r"(href|src)=['\"]https?:", html)
    embedded = {base64.b64decode(s.split(",", 1)[1]) for s in srcs}
    for name in ("speed.png", "torque.png", "cam.png", "spring_range.png"):
        assert (seed_folder / name).read_bytes() in embedded, name


def test_report_of_a_solve_record_shows_bound_and_verification(seed_folder, tmp_path):
    # A solve folder differs by its bound and verification sections: graft
    # known numbers onto the seed record and read them back from the table.
    rec = json.loads((seed_folder / "design.json").read_text())
    rec["metrics"]["lower_bound_velocity_std_rad_s"] = 0.0123
    rec["verification"] = {"nlp_velocity_std_rad_s": 1.98, "relative_difference": 0.0042,
                           "nlp_grid_step_deg": 2.0, "verification_step_deg": 0.5}
    d = tmp_path / "solve"
    d.mkdir()
    (d / "design.json").write_text(json.dumps(rec))
    files = write_report(d, html=False)
    md = (d / "report.md").read_text()
    assert "| lower bound on residual speed std | 0.0123 | rad/s |" in md
    residual = rec["metrics"]["residual_velocity_std_rad_s"]
    assert f"| gap: residual above the bound, of the residual | {100 * (residual - 0.0123) / residual:.3g} % |  |" in md
    assert "| NLP vs verification difference | 0.42 % |  |" in md
    assert "report.html" not in files and "spring_range.png" in files


def test_report_command(seed_folder, tmp_path, capsys):
    assert balancecam(["report", str(seed_folder), "--no-html"]) == 0
    assert "report.md" in capsys.readouterr().out
    assert balancecam(["report", str(tmp_path)]) == 2
    assert "neither a design folder" in capsys.readouterr().err


def test_failed_design_gets_a_report(tmp_path):
    # A non-optimal solve writes only design.json: the report says why.
    rec = {"problem": "x", "status": "infeasible", "message": "the constraints cannot all hold",
           "conflicts": {"pressure_angle": 0.31}, "solver": {"status": "Infeasible_Problem_Detected"}}
    (tmp_path / "design.json").write_text(json.dumps(rec))
    write_report(tmp_path)
    md = (tmp_path / "report.md").read_text()
    assert "No design: the constraints cannot all hold." in md and "| pressure_angle | n/a | n/a | slack 0.31 (row units) |" in md
    # a checked conflict is stated in its constraint's display unit
    rec["conflicts"] = {"max_outer_radius_m": {"slack": 4.1, "constraint": "max_outer_radius_m", "value": 0.0148,
                                               "limit": 0.0099, "nominal_limit": 0.010, "kind": "max", "unit": "m",
                                               "show_unit": "mm", "show_factor": 1e3, "at": "", "excess": 0.0048}}
    (tmp_path / "design.json").write_text(json.dumps(rec))
    write_report(tmp_path)
    md = (tmp_path / "report.md").read_text()
    assert "| max_outer_radius_m | 14.8 mm | ≤ 10 mm | 4.8 mm |" in md


def test_verdict_is_the_worst_of_checks_and_warnings():
    """An optimal design whose spring warns is not a plain PASS; a violated constraint is a FAIL."""
    from balancecam.report import design_verdict, render_html, report_blocks

    ok = {"satisfied": True, "value": 1.0, "limit": 2.0, "kind": "max"}
    rec = {"status": "optimal", "constraints": {"a": ok}, "spring": {"warnings": ["surge frequency 80 Hz below 15 x"]}}
    assert design_verdict(rec)[:2] == ("warn", "PASS WITH 1 WARNING(S)")
    rec["constraints"]["b"] = {**ok, "satisfied": False}
    assert design_verdict(rec)[0] == "fail"
    rec["spring"]["warnings"] = []
    rec["constraints"].pop("b")
    assert design_verdict(rec)[:2] == ("pass", "PASS")
    assert design_verdict({"status": "infeasible"})[0] == "fail"
    html = render_html(report_blocks({**rec, "constraints": {"a": {**ok, "unit": "m", "show_unit": "mm",
                                                                      "show_factor": 1e3}}}, Path(".")), Path("."))
    # numbers are right-aligned cells, the verdict a coloured box
    assert "<td class='num'>1000</td>" in html and "class='verdict pass'" in html


def test_problem_table_gives_the_follower_mass_the_design_used(tmp_path):
    # gx120_optimal takes its follower from its parts: the problem table must give the parts' 0.359 kg (rod 0.130,
    # seat 0.106, fork 0.060, pin 0.027, roller 0.037 by elements.follower) and not the unused mass_kg = 0.16
    shipped = Path(__file__).resolve().parents[1] / "results" / "gx120_optimal" / "design.json"
    rec = json.loads(shipped.read_text())
    parts = rec["cam"]["follower_parts"]
    assert rec["cam"]["follower_mass_kg"] == pytest.approx(sum(parts.values()), rel=1e-12)
    d = tmp_path / "design"
    d.mkdir()
    (d / "design.json").write_text(json.dumps(rec))
    write_report(d, html=False)
    md = (d / "report.md").read_text()
    row = next(line for line in md.splitlines() if line.startswith("| follower mass |"))
    assert "0.359 kg from its parts" in row and "0.16" not in row


def test_unmet_line_names_the_check_every_candidate_fails_and_whether_the_nlp_holds_it():
    # the 1200-1500 rpm variant of gx120_optimal (scripts/speed_tradeoff.py): all four buyable springs and the
    # continuous design fail the camshaft's fatigue, which docs/machine-elements.md lists as checked, not held
    # by the NLP; the line must say so and name the keys that move it, not blame the spring
    from balancecam.report import unmet_line

    record = {"constraints": {
        "min_shaft_fatigue_safety": {"satisfied": False, "limit_key": "mechanism.camshaft (material, keyseat)"},
        "spring_surge_ratio": {"satisfied": True, "limit_key": "design.constraints.min_surge_ratio"}}}
    rows = [{"status": "optimal", "wire_diameter_m": d, "active_coils": 15.0, "violated": ["min_shaft_fatigue_safety"]}
            for d in (0.009, 0.0095)]
    line = unmet_line(record, rows)
    assert line.startswith("every candidate fails min_shaft_fatigue_safety (the continuous design too)")
    assert "checked, not held by the NLP: move it with mechanism.camshaft" in line
    rows[1]["violated"] = ["spring_surge_ratio"]
    line = unmet_line(record, rows)
    assert line.startswith("each candidate fails a check, none the same one")
    assert "9.50 mm, 15 coils: spring_surge_ratio" in line
    rows[0]["violated"] = ["spring_surge_ratio"]
    assert unmet_line(record, rows) == ("every candidate fails spring_surge_ratio, held by the NLP: move it with "
                                        "design.constraints.min_surge_ratio")


def test_report_needs_only_the_folder(tmp_path):
    # issue 26: the record carries what the report says of the problem (record.problem_summary), so the report
    # rendered after the problem file is gone is the one written beside it, description and follower rows included
    prob = tmp_path / "seed.toml"
    prob.write_text((PROBLEMS / "gx120_seed_design.toml").read_text())
    out = tmp_path / "seed"
    assert balancecam(["design-seed", str(prob), "--out", str(out)]) == 0
    before = (out / "report.md").read_text()
    desc = load_problem(prob).description
    assert desc and f"| description | {desc} |" in before
    assert "| follower mass |" in before and "| guides |" in before
    prob.unlink()
    write_report(out, html=False)
    assert (out / "report.md").read_text() == before


def test_a_version_1_folder_reads_as_the_current_layout(tmp_path):
    # issue 26 item 5: design.json carries schema_version, and a record written before it (version 1) is
    # brought to the current layout as it is read (record.migrate), so the readers know one layout.
    # Second way: the version-1 folder's report is the current folder's, byte for byte
    prob = tmp_path / "seed.toml"
    prob.write_text((PROBLEMS / "gx120_seed_design.toml").read_text())
    out = tmp_path / "seed"
    assert balancecam(["design-seed", str(prob), "--out", str(out)]) == 0
    current = json.loads((out / "design.json").read_text())
    assert current["schema_version"] == record.SCHEMA_VERSION == 2
    assert record.read_design_json(out) == current               # the current layout is read as written
    before = (out / "report.md").read_text()
    old = {k: v for k, v in current.items() if k not in ("schema_version", "problem_summary")}
    (out / "design.json").write_text(json.dumps(old))
    assert record.read_design_json(out) == current               # the summary read back from the problem file
    write_report(out, html=False)
    assert (out / "report.md").read_text() == before
    # version 1's other layouts, by hand: a bare slack and a capping bound without its key
    v1 = {"conflicts": {"surge": 0.25, "pressure": {"slack": 0.5, "value": 31.0}},
          "variables_at_bounds": {"wire_diameter_m": {"at": "upper", "bound": 0.0095},
                                  "base_radius_m": {"at": "lower", "bound": 0.04, "key": "mechanism.cam.x"}}}
    got = record.migrate(v1, "design.json")
    assert got["conflicts"] == {"surge": {"slack": 0.25}, "pressure": {"slack": 0.5, "value": 31.0}}
    assert got["variables_at_bounds"] == {
        "wire_diameter_m": {"at": "upper", "bound": 0.0095, "key": "design.variables.wire_diameter_m.upper"},
        "base_radius_m": {"at": "lower", "bound": 0.04, "key": "mechanism.cam.x"}}
    assert got["schema_version"] == 2 and "problem_summary" not in got and "schema_version" not in v1
    # a version-2 record in a layout version 1 had (edited by hand) is refused in one line naming the key
    for bad, where in (({"conflicts": {"surge": 0.25}}, r"conflicts\.surge: must be an object"),
                       ({"variables_at_bounds": {"wire_diameter_m": {"at": "upper", "bound": 0.0095}}},
                        r"variables_at_bounds\.wire_diameter_m\.key: missing")):
        (out / "design.json").write_text(json.dumps({**current, **bad}))
        with pytest.raises(UserError, match=where):
            record.read_design_json(out)
    # a newer layout, or no version number, is refused in one line naming the key
    for bad, word in ((3, "newer than this balancecam"), ("2", "whole number"), (0, "whole number"),
                      (True, "whole number")):
        (out / "design.json").write_text(json.dumps({**current, "schema_version": bad}))
        with pytest.raises(UserError, match=rf"design\.json: schema_version.*{word}"):
            record.read_design_json(out)
