"""Dowels in the plate-to-hub joint (issue 22 item 8): the problem keys, the registry rows, the cut files.

Independent values: the hand sums n r F_s of the ASME B18.8.5M shear loads and T/(n r d t) on the plate
(tests/test_elements_hub.py checks the element functions themselves); the friction-grip row of the same
design, which divides the same largest torque (a second reading of it); the hole positions by plain
trigonometry in the DXF and the STEP solid's face count.
"""

import math
from pathlib import Path

import ezdxf
import numpy as np
import pytest

from balancecam.cli import main
from balancecam.design import evaluate
from balancecam.errors import ProblemError
from balancecam.studies.evaluate_designs import mechanism_from_design
from balancecam.optimize.solve import operating_points
from balancecam.problem import load_problem

from test_export import HOLES, write_design

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "problems" / "gx120_optimal.toml"


def _with_cam(tmp_path, extra: str) -> Path:
    """gx120_optimal.toml with ``extra`` lines added to its [mechanism.cam] section."""
    text = SHIPPED.read_text()
    head = "[mechanism.cam]\n"
    assert head in text
    path = tmp_path / "gx120_dowels.toml"
    path.write_text(text.replace(head, head + extra + "\n", 1))
    return path


def test_dowel_keys_refuse_bad_input(tmp_path):
    with pytest.raises(ProblemError, match=r"mechanism\.cam\.hub_dowel_diameter_m.*use one of 0\.003"):
        load_problem(_with_cam(tmp_path, "hub_dowels = 2\nhub_dowel_diameter_m = 0.0055"))
    # three dowels on the four screws' circle: the third (330 deg) meets the screw at 315 deg
    with pytest.raises(ProblemError, match=r"mechanism\.cam\.hub_dowel_circle_radius_m.*meets a dowel hole"):
        load_problem(_with_cam(tmp_path, "hub_dowels = 3"))
    text = SHIPPED.read_text().replace("hub_screws = 4 ", "hub_screws = 0 ", 1)
    assert "hub_screws = 0 " in text
    bad = tmp_path / "noscrews.toml"
    bad.write_text(text.replace("[mechanism.cam]\n", "[mechanism.cam]\nhub_dowels = 2\n", 1))
    with pytest.raises(ProblemError, match=r"mechanism\.cam\.hub_dowels.*need hub_screws"):
        load_problem(bad)


@pytest.fixture(scope="module")
def checked(tmp_path_factory):
    """The shipped gx120_optimal design checked with its screws' friction grip and with two 5 mm dowels."""
    out = {}
    for label, extra in (("screws", ""), ("dowels", "hub_dowels = 2\nhub_dowel_diameter_m = 0.005")):
        problem = load_problem(_with_cam(tmp_path_factory.mktemp(label), extra))
        point = [c for _, _, c in operating_points(problem, problem.design.solver.verify_step_deg)][0]
        mech, _ = mechanism_from_design(ROOT / "results" / "gx120_optimal", problem, point.gear_ratio)
        out[label] = (mech, evaluate(point, mech, problem.design.constraints).constraints)
    return out


def test_dowel_rows_against_the_friction_row(checked):
    mech_s, screws = checked["screws"]
    mech_d, dowels = checked["dowels"]
    assert "min_joint_slip_safety" in screws and "min_dowel_shear_safety" not in screws
    # with dowels the screws only clamp: the friction row gives way to the dowels' two rows
    assert "min_joint_slip_safety" not in dowels
    cap = 2 * 0.015 * 20.6e3                       # n r F_s, ASME B18.8.5M 5 mm: 618 N m
    assert mech_d.hardware.dowel_capacity_Nm == pytest.approx(cap, rel=1e-12)
    # both rows divide the same largest torque through the joint (the design is the same)
    t_max = mech_s.hardware.hub_joint_capacity_Nm / screws["min_joint_slip_safety"]["value"]
    np.testing.assert_allclose(dowels["min_dowel_shear_safety"]["value"], cap / t_max, rtol=1e-9)
    t = mech_d.hardware.plate_thickness_m
    np.testing.assert_allclose(dowels["max_dowel_bearing_pressure_Pa"]["value"], t_max / (2 * 0.015 * 0.005 * t),
                               rtol=1e-9)
    assert dowels["min_dowel_shear_safety"]["satisfied"] and dowels["max_dowel_bearing_pressure_Pa"]["satisfied"]
    # the dowels' holes are the hub web's too, and no further out than the M5 holes (15 + 2.5 < 15 + 2.75 mm)
    assert mech_d.hardware.hub_radius_m == pytest.approx(mech_s.hardware.hub_radius_m, abs=1e-12)
    assert len(mech_d.hardware.hub_hole_cuts_m()) == 6


def test_dowel_holes_in_the_cut_files(tmp_path):
    """Two 5 mm dowel holes at 90 and 270 deg on the 15 mm circle, beside the four M5 holes, in the DXF and
    the STEP solid (the export rebuilds them from design.json's cam keys)."""
    import build123d  # heavy (OCCT)

    keys = {**HOLES, "hub_dowels": 2, "hub_dowel_diameter_m": 0.005, "hub_dowel_circle_radius_m": 0.015}
    write_design(tmp_path / "design", holes=keys)
    assert main(["export", str(tmp_path / "design"), "--out", str(tmp_path / "out")]) == 0
    doc = ezdxf.readfile(tmp_path / "out" / "cam.dxf")
    circles = [e for e in doc.modelspace().query("CIRCLE") if e.dxf.layer == "CUT"]
    got = sorted((round(e.dxf.center.x, 9), round(e.dxf.center.y, 9), e.dxf.radius) for e in circles)
    want = [(15 * math.cos(math.radians(a)), 15 * math.sin(math.radians(a)), 2.75) for a in (45, 135, 225, 315)]
    want += [(0.0, 15.0, 2.5), (0.0, -15.0, 2.5)]
    np.testing.assert_allclose(got, sorted(want), atol=1e-9)
    solid = build123d.import_step(str(tmp_path / "out" / "cam.step")).solids()[0]
    bottom = [f for f in solid.faces() if abs(f.center().Z) < 1e-9][0]
    assert len(bottom.inner_wires()) == 7  # the bore with its keyway, four screw holes, two dowel holes
