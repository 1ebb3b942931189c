"""balancecam.api: the Design result (short repr, arrays, write) on the coarse GX120 problem.

The coarse problem of tests/_coarse.py, solved once per session without the
spring search (tests/conftest.py; the search is tests/test_discrete.py's job);
the folder written by Design.write is compared with the command's files.
"""

import json

import numpy as np
import pytest


@pytest.fixture(scope="module")
def design(coarse_design):
    """The session's continuous solve (tests/conftest.py, api.solve(..., discrete=False)), its record copied:
    Design.write adds the export's file list to the record it writes."""
    import copy
    import dataclasses

    return dataclasses.replace(coarse_design, record=copy.deepcopy(coarse_design.record))


def test_repr_is_short_and_says_the_verdict(design):
    text = repr(design)
    assert len(text) < 300 and design.record["problem"] in text and design.verdict.split(":")[0] in text
    assert len(repr(design.outcome)) < 300


def test_velocity_arrays(design):
    v = design.velocity
    assert set(v) == {"crank_angle_deg", "engine_torque_Nm", "mechanism_torque_Nm", "omega_stock_rad_s",
                      "omega_balanced_rad_s"}
    # the std of the balanced speed over the uniform crank grid is the reported residual (same definition)
    np.testing.assert_allclose(np.std(v["omega_balanced_rad_s"]), design.metrics["residual_velocity_std_rad_s"],
                               rtol=1e-9)


def test_write_gives_the_design_folder(design, tmp_path):
    out = design.write(tmp_path / "d")
    for name in ("design.json", "profile.csv", "velocity.csv", "cam.dxf", "cam.svg", "cam.pdf", "cam_drawing.svg",
                 "spring.txt", "report.md", "report.html", ".balancecam.json"):
        assert (out / name).is_file(), name
    assert json.loads((out / "design.json").read_text())["status"] == design.status
    assert (out.stat().st_mode & 0o777) == 0o755 or (out.stat().st_mode & 0o022) == 0


def test_the_record_times_each_step_of_the_solve_inside_the_whole(design):
    # issue 25 item 4: the record separates the steps' times. The phases ran one after the other inside
    # api.solve's wall time (perf_counter), and the design's own solve (bounds, NLP set-up, IPOPT, check)
    # inside its design phase, so neither sum can exceed what holds it
    rec = design.record
    sol, phases = rec["solver"], rec["phase_seconds"]
    steps = [sol[k] for k in ("bound_seconds", "setup_seconds", "seconds", "check_seconds")]
    assert all(s >= 0.0 for s in steps) and all(s >= 0.0 for s in phases.values())
    assert sum(steps) <= phases["design"] <= sum(phases.values()) <= rec["wall_seconds"]


def test_the_time_line_names_each_phase_once():
    # a hand-made record of a design with a reliability loop and an as-built check, its numbers chosen
    # so that each appears once in the line: the phases, then the design's own solve inside them
    from balancecam.report import _time_line

    rec = {"wall_seconds": 103.0, "kind": "nlp",
           "phase_seconds": {"design": 20.0, "reliability": 50.0, "as_built": 25.0},
           "solver": {"bound_seconds": 0.5, "setup_seconds": 3.0, "seconds": 4.0, "check_seconds": 1.5,
                      "iterations": 41}}
    assert _time_line(rec) == (
        "Wall time 103.0 s: the design (its continuous solve and spring search) 20.0 s, the reliability loop "
        "(its re-solves and draws) 50.0 s, the as-built check 25.0 s, the other options' designs and the rest "
        "8.0 s. This design's own solve: lower bounds 0.5 s, NLP set-up 3.0 s, IPOPT 4.0 s, checking "
        "simulation 1.5 s (41 IPOPT iterations).")
    # the geometric pre-check ran no IPOPT: its line gives the whole only
    assert _time_line({"wall_seconds": 0.2, "kind": "precheck", "phase_seconds": {"design": 0.2},
                       "solver": {"seconds": 0.01, "iterations": 0}}) == (
        "Wall time 0.2 s: the design (its continuous solve and spring search) 0.2 s.")
    assert _time_line({"solver": {"seconds": 1.0}}) is None   # a record written before the times were kept
