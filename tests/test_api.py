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
    # issue 25 item 4: the record separates the steps' times. They are disjoint intervals of api.solve's own
    # wall time (perf_counter), so their sum cannot exceed it; the report says where the time went
    rec = design.record
    sol = rec["solver"]
    steps = [sol[k] for k in ("bound_seconds", "setup_seconds", "seconds", "check_seconds")]
    assert all(s >= 0.0 for s in steps)
    assert sum(steps) <= rec["wall_seconds"]
    from balancecam.report import _time_line
    line = _time_line(rec)
    assert line.startswith(f"Wall time {rec['wall_seconds']:.1f} s.") and f"({sol['iterations']} IPOPT iterations)" in line
