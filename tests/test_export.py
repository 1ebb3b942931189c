"""Tests of balancecam.export and the `export` / `cam` commands: the DXF read back and
checked with a rolling roller (geometric contact, independent of the profile code),
ezdxf's audit, SVG geometry and units, the CSV point list, the spring order text, and
one-line errors with exit status 2."""

import json
import math
import re
import xml.etree.ElementTree as ET

import ezdxf
import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from balancecam import cam, export
from balancecam.construction import thesis_cam
from balancecam.cli import main
from balancecam.errors import UserError

R0, RR, GEAR = 0.05, 0.008, 2.0
SPRING = {"material": "EN 10270-1 SH", "ends": "closed and ground", "wire_diameter_m": 0.004,
          "mean_diameter_m": 0.027, "active_coils": 5, "total_coils": 7, "free_length_m": 0.060,
          "solid_length_m": 0.028, "rate_N_per_m": 24.2e3, "preload_N": 242.0, "max_force_N": 500.0}


def design_lift_table():
    """A cam from the thesis' construction (Table 7 geometry) on a synthetic torque, as a
    2-degree lift table including both 0 and 360 deg (a closed table)."""
    deg = np.arange(0, 720, 5.0)
    th = np.radians(deg)
    tq = 1.5 * np.cos(th / 2 - 3.3) + 1.0 * np.cos(th - 0.6) + 0.6 * np.cos(1.5 * th + 0.2)
    res = thesis_cam(deg, tq, 24.2e3, 600.0, R0, RR, torque_convention="energy")
    a = np.arange(0, 361, 2.0)
    return a, res.lift_law(np.radians(a))[0]


def write_design(folder, offset=0.0, with_spring=True):
    folder.mkdir()
    a, s = design_lift_table()
    design = {"cam": {"gear_ratio": GEAR, "base_radius_m": R0, "roller_radius_m": RR, "offset_m": offset,
                      "bore_diameter_m": 0.017, "keyway_width_m": 0.005, "keyway_depth_m": 0.0023}}
    if with_spring:
        design["spring"] = SPRING
    (folder / "design.json").write_text(json.dumps(design))
    lines = ["cam_angle_deg,crank_angle_deg,lift_m"] + [f"{x:.6f},{2 * x:.6f},{y:.12e}" for x, y in zip(a, s)]
    (folder / "profile.csv").write_text("\n".join(lines) + "\n")
    # the designed lift, by a second implementation (scipy's periodic spline through the table)
    return CubicSpline(np.radians(a), s, bc_type="periodic")


def roller_on_polyline(vertices, phis, roller_radius, offset, base_radius, spacing=1e-5):
    """Lift at which a roller on the follower axis rests on a closed polyline.

    Geometric contact only: the polyline's segments are subdivided every ``spacing``
    metres; for each cam angle the cam is rotated by -phi (follower axis = x axis,
    shifted to y = offset) and the roller centre is put at the lowest height that
    keeps every point outside the roller, max(p_x + sqrt(r^2 - (p_y - e)^2)).
    Subdivision at 10 um misses the contact by < spacing^2 / (8 r) ~ 2e-9 m.
    """
    v = np.vstack([vertices, vertices[:1]])
    pts = [v[:1]]
    for a, b in zip(v[:-1], v[1:]):
        n = max(1, int(math.ceil(np.hypot(*(b - a)) / spacing)))
        t = np.arange(1, n + 1)[:, None] / n
        pts.append(a + t * (b - a))
    p = np.vstack(pts)
    out = np.empty(len(phis))
    for i, ph in enumerate(phis):
        c, s = math.cos(ph), math.sin(ph)
        qx = c * p[:, 0] + s * p[:, 1]
        qy = -s * p[:, 0] + c * p[:, 1] - offset
        m = np.abs(qy) <= roller_radius
        out[i] = np.max(qx[m] + np.sqrt(roller_radius**2 - qy[m] ** 2))
    return out - math.sqrt(base_radius**2 - offset**2)


@pytest.fixture(scope="module", params=[0.0, 0.006], ids=["radial", "offset"])
def exported(request, tmp_path_factory):
    base = tmp_path_factory.mktemp("design")
    d = base / "design"
    designed = write_design(d, offset=request.param)
    rc = main(["export", str(d), "--format", "all", "--out", str(base / "out")])
    assert rc == 0
    return {"dir": base / "out", "offset": request.param, "designed": designed}


def outline_entities(doc):
    cut = [e for e in doc.modelspace() if e.dxf.layer == "CUT"]
    polys = [e for e in cut if e.dxftype() == "LWPOLYLINE"]
    # the cam outline is the polyline with the largest extent; the other one is the bore
    polys.sort(key=lambda e: -max(math.hypot(x, y) for x, y in e.get_points("xy")))
    return polys[0], polys[1:], cut


def test_dxf_roller_recovers_designed_lift(exported):
    doc = ezdxf.readfile(exported["dir"] / "cam.dxf")
    auditor = doc.audit()
    assert not auditor.has_errors
    assert doc.header["$INSUNITS"] == 4  # millimetres
    outline, _, _ = outline_entities(doc)
    assert outline.closed and all(b == 0 for *_, b in outline.get_points("xyb"))
    verts = np.array(outline.get_points("xy")) * 1e-3
    deg = np.radians(np.arange(360.0))
    got = roller_on_polyline(verts, deg, RR, exported["offset"], R0)
    want = exported["designed"](deg)
    # the issue asks for 0.02 mm; the outline is built to 0.01 mm, so assert that
    np.testing.assert_allclose(got, want, atol=1e-5)
    print(f"worst lift error from the DXF: {np.abs(got - want).max() * 1e3:.5f} mm")


def test_dxf_entities_layers_bore_and_marks(exported):
    doc = ezdxf.readfile(exported["dir"] / "cam.dxf")
    for name in ("CUT", "MARK", "TEXT"):
        assert name in doc.layers
    outline, others, cut = outline_entities(doc)
    assert len(cut) == 2 and len(others) == 1  # one outline, one bore contour with keyway
    hub = others[0]
    assert hub.closed
    pts = np.array([(p.x, p.y) for p in ezdxf.path.make_path(hub).flattening(0.001)])
    r = np.hypot(pts[:, 0], pts[:, 1])
    # 17 mm bore, 5 x 2.3 mm keyway on the 0 deg line: corners at (8.5 + 2.3, +-2.5) mm
    np.testing.assert_allclose(r.min(), 8.5, atol=2e-3)
    np.testing.assert_allclose(r.max(), math.hypot(10.8, 2.5), atol=1e-9)
    far = pts[r > 8.6]
    assert np.all(far[:, 0] > 0) and np.all(np.abs(far[:, 1]) <= 2.5 + 1e-9)
    marks = [e for e in doc.modelspace() if e.dxf.layer == "MARK"]
    assert len(marks) == 2  # crank 0 (cam 0 deg) and crank 360 (cam 180 deg)
    ang = sorted(round(math.degrees(math.atan2(e.dxf.end.y, e.dxf.end.x))) % 360 for e in marks)
    assert ang == [0, 180]
    rmin = np.hypot(*np.array(outline.get_points("xy")).T).min()
    for e in marks:  # engraved inside the material: beyond the keyway, inside the cam
        for p in (e.dxf.start, e.dxf.end):
            assert 10.8 < math.hypot(p.x, p.y) < rmin
    assert any(e.dxftype() == "TEXT" for e in doc.modelspace() if e.dxf.layer == "TEXT")


def test_svg_same_geometry_in_mm(exported):
    root = ET.parse(exported["dir"] / "cam.svg").getroot()
    assert root.get("width").endswith("mm") and root.get("height").endswith("mm")
    vb = [float(x) for x in root.get("viewBox").split()]
    assert math.isclose(vb[2], float(root.get("width")[:-2]), rel_tol=1e-4)  # 1 user unit = 1 mm
    ns = "{http://www.w3.org/2000/svg}"
    cut = next(g for g in root.iter(ns + "g") if g.get("id") == "CUT")
    paths = [p.get("d") for p in cut.iter(ns + "path")]
    nums = [float(x) for x in re.findall(r"-?\d+\.?\d*(?:e-?\d+)?", paths[0])]
    svg_pts = np.array(nums).reshape(-1, 2) * [1, -1]  # SVG y points down
    doc = ezdxf.readfile(exported["dir"] / "cam.dxf")
    dxf_pts = np.array(outline_entities(doc)[0].get_points("xy"))
    np.testing.assert_allclose(svg_pts, dxf_pts, atol=1e-5)  # 5-decimal mm output
    # the bore arc: recover its centre from endpoints, radius and flags (SVG 1.1 F.6.5)
    arc = re.search(r"L (\S+) (\S+) A (\S+) \S+ 0 (\d) (\d) (\S+) (\S+)", paths[1])
    x1, y1, r, large, sweep, x2, y2 = (float(v) for v in arc.groups())
    mx, my = (x1 - x2) / 2, (y1 - y2) / 2
    f = math.sqrt(max(0.0, (r * r * r * r - r * r * (mx * mx + my * my)) / (r * r * (mx * mx + my * my))))
    f = -f if large == sweep else f
    cx = f * my + (x1 + x2) / 2
    cy = -f * mx + (y1 + y2) / 2
    np.testing.assert_allclose([cx, cy, r], [0.0, 0.0, 8.5], atol=1e-4)


def test_profile_csv_points_on_outline(exported):
    from balancecam.output import read_csv

    prof = read_csv(exported["dir"] / "profile.csv")
    assert list(prof) == list(export.PROFILE_COLUMNS)
    phi = np.radians(prof["cam_angle_deg"])
    np.testing.assert_allclose(prof["crank_angle_deg"], GEAR * prof["cam_angle_deg"], rtol=1e-12)
    np.testing.assert_allclose(prof["lift_m"], exported["designed"](phi), atol=1e-12)
    doc = ezdxf.readfile(exported["dir"] / "cam.dxf")
    v = np.array(outline_entities(doc)[0].get_points("xy")) * 1e-3
    a, b = v, np.roll(v, -1, axis=0)
    p = np.column_stack([prof["cam_x_m"], prof["cam_y_m"]])
    ab = b - a
    t = np.clip(np.einsum("pij,ij->pi", p[:, None, :] - a[None], ab) / np.einsum("ij,ij->i", ab, ab), 0, 1)
    dist = np.hypot(*(p[:, None, :] - a[None] - t[..., None] * ab[None]).transpose(2, 0, 1)).min(axis=1)
    assert dist.max() <= 1e-5  # the CSV surface points lie within the outline tolerance
    # the pressure angle column: tan psi = (s' - e) / (sqrt(R0^2 - e^2) + s), s' from scipy
    e = exported["offset"]
    s1 = exported["designed"](phi, 1)
    np.testing.assert_allclose(np.tan(np.radians(prof["pressure_angle_deg"])),
                               (s1 - e) / (math.sqrt(R0**2 - e**2) + prof["lift_m"]), rtol=1e-8, atol=1e-12)


def test_spring_order_text(exported):
    txt = (exported["dir"] / "spring.txt").read_text()
    # De = D + d = 31 mm; L1 = L0 - F1/R = 60 - 242/24.2 = 50 mm; L2 = 60 - 500/24.2 = 39.34 mm
    assert re.search(r"Outer diameter.*31\.000 mm", txt)
    # no min_force_N in the record: the working range starts at the preload (force at zero lift)
    assert re.search(r"Min working force F1\s+242\.0 N at L1 = .* = 50\.00 mm", txt)
    assert re.search(r"Installation reference\s+242\.0 N at L0 - P/R = 50\.00 mm", txt)
    assert re.search(r"Max working force F2\s+500\.0 N at L2 = .* = 39\.34 mm", txt)
    assert "Tolerances" in txt and "to be agreed" in txt
    with pytest.raises(UserError):
        export.spring_order_text({"wire_diameter_m": 0.004})


def test_outline_deviation_measured_and_bounded():
    a, s = design_lift_table()
    law, info = export.lift_from_table(a, s)
    assert info["closed_table"] and abs(info["closure_jump_m"]) < 1e-12
    for tol in (1e-5, 4e-6):
        phi_v, xy, dev = export.adaptive_outline(law, R0, RR, 0.0, tol)
        assert dev <= tol
        # independent check of the bound: distance of a fine surface sample to the polyline
        ph = np.linspace(0, 2 * np.pi, 20000, endpoint=False)
        ss, s1 = law(ph)[:2]
        p = np.column_stack(cam.cam_surface(ph, ss, s1, R0, RR))
        seg = np.searchsorted(phi_v, ph, side="right") - 1
        a0, b0 = xy[seg], xy[(seg + 1) % len(xy)]
        ab = b0 - a0
        t = np.clip(np.einsum("ij,ij->i", p - a0, ab) / np.einsum("ij,ij->i", ab, ab), 0, 1)
        assert np.hypot(*(p - a0 - t[:, None] * ab).T).max() <= tol


def test_export_command_errors(tmp_path, capsys):
    assert main(["export", str(tmp_path / "missing")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("balancecam export: error:") and "\n" not in err
    d = tmp_path / "d"
    write_design(d)
    assert main(["export", str(d), "--out", str(d)]) == 2  # would replace the design folder
    (d / "design.json").write_text("{not json")
    assert main(["export", str(d)]) == 2
    (d / "design.json").write_text(json.dumps({"cam": {"gear_ratio": 2, "base_radius_m": 0.05}}))
    assert main(["export", str(d)]) == 2
    assert "roller_radius_m" in capsys.readouterr().err
    assert not (d / "export").exists()


def test_cam_command(tmp_path, capsys):
    a = np.arange(0, 360, 3.0)
    ph = np.radians(a)
    lift_mm = 4.0 * np.sin(ph) + 2.0 * np.cos(2 * ph) - 2.0
    f = tmp_path / "lift.csv"
    f.write_text("# from an old drawing\nAngle [deg], Lift (mm)\n" +
                 "\n".join(f"{x},{y}" for x, y in zip(a, lift_mm)) + "\n")
    out = tmp_path / "out"
    assert main(["cam", str(f), "--prime-circle-mm", "40", "--roller-radius-mm", "6", "--out", str(out)]) == 0
    for name in ("cam.dxf", "cam.svg", "profile.csv", "cam.png", "check.json"):
        assert (out / name).is_file()
    chk = json.loads((out / "check.json").read_text())
    # open table (no 360 row): the wrap-around jump is lift(0) - lift(357)
    np.testing.assert_allclose(chk["table"]["closure_jump_m"], (lift_mm[0] - lift_mm[-1]) * 1e-3, rtol=1e-12)
    assert chk["constraints"]["undercut"]["ok"] and chk["drawing"]["outline_deviation_mm"] <= 0.01
    # a radial follower on a lift with a pure sine term: tan psi = s'/(R0 + s); check at 0 deg
    # (s = 0, s' = 4 mm/rad): psi = atan(4/40) = 5.71 deg, a lower bound of the max
    assert chk["geometry"]["max_abs_pressure_angle_deg"] >= math.degrees(math.atan(0.1)) - 1e-9
    doc = ezdxf.readfile(out / "cam.dxf")
    assert not doc.audit().has_errors
    # bad inputs: one line, exit 2
    bad = tmp_path / "bad.csv"
    bad.write_text("angle,lift\n0,1\n90,2\n180,1\n270,0\n")
    assert main(["cam", str(bad), "--prime-circle-mm", "40", "--roller-radius-mm", "6"]) == 2
    assert "lift_mm" in capsys.readouterr().err
    bad.write_text("cam_angle_deg,lift_mm\n0,1\n90,2\n180,1\n270,0\n360,0.5\n")  # does not close
    assert main(["cam", str(bad), "--prime-circle-mm", "40", "--roller-radius-mm", "6"]) == 2
    err = capsys.readouterr().err.strip()
    assert "differs" in err and "\n" not in err
    bad.write_text("cam_angle_deg,lift_mm\n0,1\n30,2\n60,1\n90,0\n")  # a quarter turn only
    assert main(["cam", str(bad), "--prime-circle-mm", "40", "--roller-radius-mm", "6"]) == 2
    assert "covers only" in capsys.readouterr().err
    # undercut: sharp lobes and a big roller -> exit 1, no cutting files
    a = np.arange(0, 360, 2.0)
    sharp = tmp_path / "sharp.csv"
    sharp.write_text("cam_angle_deg,lift_mm\n" + "\n".join(
        f"{x},{8 * math.cos(3 * math.radians(x))}" for x in a) + "\n")
    out2 = tmp_path / "out2"
    assert main(["cam", str(sharp), "--prime-circle-mm", "20", "--roller-radius-mm", "15",
                 "--bore-mm", "6", "--out", str(out2)]) == 1
    assert json.loads((out2 / "check.json").read_text())["constraints"]["undercut"]["ok"] is False
    assert not (out2 / "cam.dxf").exists()
