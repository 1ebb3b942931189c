"""Export a cam and its spring for manufacture: DXF and SVG for laser cutting, CSV point list, spring order text.

All drawing output is in millimetres, in the cam's own frame (see
:mod:`balancecam.cam`): polar angle 0 is where the follower axis sits when the
crank is at 0 (TDC at the start of intake), and seen from the drawn face the cam
turns clockwise.

Outline tolerance
-----------------
The cam outline is one closed polyline whose vertices lie on the true cam
surface (the roller-offset curve of the periodic C2 lift law). Vertices are
chosen greedily along a dense parametric sampling so that every chord stays
within ``tolerance / 2`` of all dense samples it spans (measured distance, not
an estimate); the dense spacing is chosen so that its own sagitta
``c^2 / (8 rho)`` is below ``tolerance / 1000``. The result is then verified on
a grid eight times finer: :attr:`CamDrawing.deviation_mm` is the measured
largest distance from the true surface to the polyline, and
:func:`cam_drawing` raises if it exceeds ``tolerance``.
"""

from __future__ import annotations

import dataclasses
import math
import re
import xml.etree.ElementTree as ET
import xml.sax.saxutils as saxutils
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from . import cam, spring as sp
from ._plotting import pyplot
from .drawing import write_workshop_drawing
from .errors import ExportCheckError, UserError
from .output import read_csv, write_csv

# DIN 6885-1 (parallel keys, normal form): shaft diameter range [mm] ->
# key width b [mm], hub keyway depth t2 [mm] (measured from the bore surface).
DIN6885_HUB_KEYWAY = (
    # (d_min exclusive, d_max inclusive, b, t2)
    (6.0, 8.0, 2.0, 1.0),
    (8.0, 10.0, 3.0, 1.4),
    (10.0, 12.0, 4.0, 1.8),
    (12.0, 17.0, 5.0, 2.3),
    (17.0, 22.0, 6.0, 2.8),
    (22.0, 30.0, 8.0, 3.3),
    (30.0, 38.0, 10.0, 3.3),
    (38.0, 44.0, 12.0, 3.3),
    (44.0, 50.0, 14.0, 3.8),
)

DEFAULT_BORE_DIAMETER_M = 0.012
LAYERS = {"CUT": 1, "MARK": 5, "TEXT": 7}  # name -> AutoCAD colour index (red, blue, white)
FORMATS = ("dxf", "svg", "pdf", "csv", "spring")  # "pdf": the workshop drawing cam.pdf + cam_drawing.svg


def din6885_keyway(bore_diameter):
    """Hub keyway for a bore, DIN 6885-1 normal form.

    Parameters
    ----------
    bore_diameter : float
        Shaft/bore diameter [m], 6 < d <= 50 mm.

    Returns
    -------
    width, depth : float
        Keyway width ``b`` and hub depth ``t2`` from the bore surface [m].
    """
    d = bore_diameter * 1e3
    for lo, hi, b, t2 in DIN6885_HUB_KEYWAY:
        if lo < d <= hi:
            return b * 1e-3, t2 * 1e-3
    raise UserError(f"bore_diameter_m: {bore_diameter} is outside the DIN 6885-1 table (6 < d <= 50 mm); "
                    "give keyway_width_m and keyway_depth_m")


# ---------------------------------------------------------------------------
# lift tables
# ---------------------------------------------------------------------------


MAX_LIFT_KNOTS = 1440
"""Knots of the lift spline at most (0.25 deg): a finer table is first interpolated by a periodic
cubic spline in O(n) and sampled on a uniform 0.25 deg grid (a dense fit through every row needs
O(n^2) memory: 23.5 GB for 36 000 rows)."""
MAX_LIFT_ROWS = 1_000_000
"""Rows of a lift table at most."""
MAX_LIFT_M = 0.5
"""A lift above this [m] is taken for a unit error (millimetres in a metre column)."""
MAX_CAM_RADIUS_M = 1.0
"""A cam larger than this (base radius + lift + roller) [m] is refused as a unit error."""
TOLERANCE_RANGE_MM = (1e-4, 1.0)
"""Allowed outline tolerance [mm]: finer than 0.1 um never ends usefully, coarser than 1 mm is not a cam."""


MIN_LIFT_RANGE_M = 1e-4
"""A lift range (largest − smallest lift) below this [m] is refused: 0.1 mm is the width of a laser
kerf, so such a cam is a circle to the cutter, and the usual cause is a unit slip (metres under a
``lift_mm`` header: 6 mm read as 6 µm; a profile scaled by 1e-3)."""
MIN_RADIUS_M = 1e-3
"""A prime circle or roller radius below this [m] is refused as a unit slip (metres given to a
``--...-mm`` option: 30 mm read as 30 µm); no plate cam or cam roller is that small."""


def check_cam_size(lift_m, base_radius, roller_radius, what="lift", names=("cam.base_radius_m", "cam.roller_radius_m")):
    """Refuse a lift or a cam size that can only be a unit error, in either direction.

    Too large: a lift above :data:`MAX_LIFT_M` or a cam above :data:`MAX_CAM_RADIUS_M`
    (millimetres read as metres). Too small: a lift range below
    :data:`MIN_LIFT_RANGE_M` or a radius below :data:`MIN_RADIUS_M` (metres
    read as millimetres, a profile scaled by 1e-3). Each message says which
    unit the values look like; ``names`` are the keys or options the two radii
    came from.
    """
    lift_m = np.asarray(lift_m, dtype=float)
    big = float(np.max(np.abs(lift_m))) if lift_m.size else 0.0
    if big > MAX_LIFT_M:
        raise UserError(f"{what}: a lift of {big:g} m is more than {MAX_LIFT_M:g} m; are the values in "
                        f"millimetres? (name the column lift_mm)")
    span = float(np.ptp(lift_m)) if lift_m.size else 0.0
    if span < MIN_LIFT_RANGE_M:
        raise UserError(f"{what}: the lift varies by only {span * 1e3:.3g} mm, less than "
                        f"{MIN_LIFT_RANGE_M * 1e3:g} mm (a laser kerf): are metres under a lift_mm header, or is "
                        f"the profile scaled by 1e-3? (lift_mm holds millimetres, lift_m metres)")
    for name, r in zip(names, (base_radius, roller_radius)):
        if r < MIN_RADIUS_M:
            unit = "metres where millimetres are asked" if name.endswith("-mm") else "the wrong unit (it is in metres)"
            raise UserError(f"{name}: {r * 1e3:.3g} mm is below {MIN_RADIUS_M * 1e3:g} mm, smaller than any plate cam "
                            f"or roller; given in {unit}?")
    size = base_radius + big + roller_radius
    if size > MAX_CAM_RADIUS_M:
        raise UserError(f"{what}: base radius {base_radius:g} m + lift {big:g} m + roller {roller_radius:g} m "
                        f"makes a cam {size:g} m in radius, more than {MAX_CAM_RADIUS_M:g} m; check the units")


def check_tolerance_mm(tol, name="--tolerance-mm"):
    """Refuse an outline tolerance outside :data:`TOLERANCE_RANGE_MM`."""
    lo, hi = TOLERANCE_RANGE_MM
    if not (math.isfinite(tol) and lo <= tol <= hi):
        raise UserError(f"{name}: {tol:g} mm is outside {lo:g} to {hi:g} mm")
    return tol


def lift_from_table(cam_angle_deg, lift_m, endpoint_tol_m=1e-6):
    """Periodic C2 lift law through a lift table.

    Parameters
    ----------
    cam_angle_deg : array_like
        Strictly increasing cam angles [deg] within one turn (``0..360``).
    lift_m : array_like
        Lift [m].
    endpoint_tol_m : float, default 1e-6
        If the table holds both endpoints of one turn (first and last angle
        360 deg apart) their lifts must agree within this [m].

    Returns
    -------
    lift : cam.PeriodicLift
        Interpolating periodic cubic spline (knots at the table's angles).
    info : dict
        ``closed_table`` (both endpoints given), ``closure_jump_m`` (last
        lift minus first for a closed table; else the lift jump across the
        wrap-around from the last sample to the first), ``n_points``.
    """
    a = np.asarray(cam_angle_deg, dtype=float)
    s = np.asarray(lift_m, dtype=float)
    if a.size > MAX_LIFT_ROWS:
        raise UserError(f"lift table: {a.size} rows, more than {MAX_LIFT_ROWS}; resample it")
    if a.ndim != 1 or a.size != s.size or a.size < 4:
        raise UserError(f"lift table: need at least 4 rows of (angle, lift), got {a.size}")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(s))):
        raise UserError("lift table: contains non-numeric or non-finite values")
    if np.any(np.diff(a) <= 0):
        raise UserError("lift table: cam angles must be strictly increasing")
    span = a[-1] - a[0]
    if span > 360.0 + 1e-9:
        raise UserError(f"lift table: cam angles span {span:g} deg, more than one turn (360)")
    closed = abs(span - 360.0) <= 1e-9
    if closed:
        jump = float(s[-1] - s[0])
        if abs(jump) > endpoint_tol_m:
            raise UserError(f"lift table: lift at {a[-1]:g} deg ({s[-1]:.6g} m) differs from lift at {a[0]:g} deg "
                            f"({s[0]:.6g} m) by {jump:.3g} m; a cam must close (tolerance {endpoint_tol_m:g} m)")
        a, s = a[:-1], s[:-1]
    else:
        gap = 360.0 - span
        if gap > 1.5 * np.diff(a).max() + 1e-9:
            raise UserError(f"lift table: covers only {a[0]:g}..{a[-1]:g} deg; it must cover one cam turn "
                            f"(the {gap:g} deg gap to the next turn is wider than its steps)")
        jump = float(s[0] - s[-1])
    n_points = int(a.size)
    if n_points > MAX_LIFT_KNOTS:
        # O(n): a periodic cubic spline through every row (banded solve), sampled on a uniform grid

        ring = CubicSpline(np.append(a, a[0] + 360.0), np.append(s, s[0]), bc_type="periodic")
        a = a[0] + np.arange(MAX_LIFT_KNOTS) * (360.0 / MAX_LIFT_KNOTS)
        s = ring(a)
    law = cam.PeriodicLift.from_samples(np.radians(a), s)
    return law, {"closed_table": bool(closed), "closure_jump_m": jump, "n_points": n_points,
                 "spline_knots": int(a.size)}


# ---------------------------------------------------------------------------
# the drawing
# ---------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class CamDrawing:
    """Geometry of a cam plate in millimetres, ready for DXF/SVG.

    Attributes
    ----------
    outline_mm : ndarray, shape (K, 2)
        Closed cam outline (last vertex not repeated) [mm].
    hub_mm : list of (x, y, bulge)
        Closed bore + keyway contour, DXF LWPOLYLINE convention (bulge of the
        segment that starts at the vertex); a single vertex list of a full
        circle is given as ``bore_radius_mm`` with ``hub_mm = []``.
    bore_radius_mm : float
    marks_mm : list of (x1, y1, x2, y2)
        Engraving lines [mm].
    labels : list of (text, x, y, height, rotation_deg)
    deviation_mm : float
        Measured largest distance from the true surface to the outline [mm].
    tolerance_mm : float
    info : dict
        Numbers worth reporting (vertex count, base circle angle, ...).
    """

    outline_mm: np.ndarray
    hub_mm: list
    bore_radius_mm: float
    marks_mm: list
    labels: list
    deviation_mm: float
    tolerance_mm: float
    info: dict


def _surface(lift, phi, base_radius, roller_radius, offset):
    s, s1 = lift(phi)[:2]
    x, y = cam.cam_surface(phi, s, s1, base_radius, roller_radius, offset)
    return np.column_stack([x, y])


def _chord_distances(p, a, b):
    """Distances of points ``p`` (n, 2) from the segment ``a``-``b``."""
    ab = b - a
    L2 = float(ab @ ab)
    t = np.zeros(len(p)) if L2 == 0 else np.clip((p - a) @ ab / L2, 0.0, 1.0)
    return np.hypot(*(p - a - t[:, None] * ab).T)


def adaptive_outline(lift, base_radius, roller_radius, offset=0.0, tolerance=1e-5, max_chord=5e-3):
    """Cam-surface polyline with every chord within ``tolerance / 2`` of the surface.

    Parameters
    ----------
    lift : callable
        ``lift(phi) -> (s, s1, s2, ...)``, e.g. :class:`balancecam.cam.PeriodicLift`.
    base_radius, roller_radius, offset : float
        Base pitch radius ``R0``, roller radius, follower offset [m].
    tolerance : float, default 1e-5
        Allowed deviation from the true surface [m] (0.01 mm).
    max_chord : float, default 5e-3
        Longest chord allowed [m] (keeps straight-ish parts well sampled).

    Returns
    -------
    phi_vertices : ndarray
        Cam angles of the vertices [rad], increasing, first is 0.
    xy : ndarray, shape (K, 2)
        Vertices on the surface [m].
    deviation : float
        Largest distance from the surface, sampled eight times finer than the
        construction grid, to its chord [m].
    """
    chk = cam.profile_check(lift, base_radius, roller_radius, offset, n_samples=3600)
    if chk["undercut"]:
        raise UserError(f"cam is undercut (min undercut margin {chk['min_undercut_margin']:.3g}); "
                        "its surface folds over itself and cannot be cut: use a smaller roller or a larger base radius")
    # dense spacing: the sagitta c^2/(8 rho) of one dense step stays below tolerance/1000
    # at the tightest convex radius, using the fastest surface speed |dC/dphi|
    rho = chk["min_convex_surface_curvature_radius_m"]
    rho = chk["outer_radius_m"] if not math.isfinite(rho) else max(rho, 1e-5)
    step_len = math.sqrt(8.0 * rho * tolerance / 1000.0)
    coarse = _surface(lift, 2.0 * math.pi * np.arange(3601) / 3600, base_radius, roller_radius, offset)
    speed = np.hypot(*np.diff(coarse, axis=0).T).max() / (2.0 * math.pi / 3600)
    n = int(min(max(4096, math.ceil(2.0 * math.pi * speed / step_len)), 2_000_000))
    phi = 2.0 * math.pi * np.arange(n + 1) / n
    pts = _surface(lift, phi, base_radius, roller_radius, offset)
    pts[-1] = pts[0]
    half = 0.5 * tolerance

    def chord_ok(i, j):
        return (np.hypot(*(pts[j] - pts[i])) <= max_chord
                and _chord_distances(pts[i:j + 1], pts[i], pts[j]).max() <= half)

    verts = [0]
    i, guess = 0, 8
    while i < n:
        # exponential search for a failing end, then bisection for the farthest good one
        lo, hi = i + 1, min(n, i + 2 * guess)
        while hi < n and chord_ok(i, hi):
            lo, hi = hi, min(n, i + 2 * (hi - i))
        if chord_ok(i, hi):
            lo = hi
        else:
            while hi - lo > 1:
                mid = (lo + hi) // 2
                if chord_ok(i, mid):
                    lo = mid
                else:
                    hi = mid
        guess = max(1, lo - i)
        i = lo
        verts.append(i)
    verts = np.asarray(verts[:-1])  # the last is index n == index 0
    phi_v = phi[verts]
    # verification on a grid 8x finer, each fine point against the chord that spans it
    fine_phi = np.linspace(0.0, 2.0 * math.pi, 8 * n + 1)
    fine = _surface(lift, fine_phi, base_radius, roller_radius, offset)
    edges = np.append(phi_v, 2.0 * math.pi)
    seg = np.clip(np.searchsorted(edges, fine_phi, side="right") - 1, 0, len(phi_v) - 1)
    vxy = pts[verts]
    a = vxy[seg]
    b = vxy[(seg + 1) % len(verts)]
    ab = b - a
    L2 = np.einsum("ij,ij->i", ab, ab)
    t = np.clip(np.einsum("ij,ij->i", fine - a, ab) / np.where(L2 > 0, L2, 1.0), 0.0, 1.0)
    dev = float(np.hypot(*(fine - a - t[:, None] * ab).T).max())
    return phi_v, vxy, dev


def _hub_contour(bore_radius, keyway_width, keyway_depth, angle):
    """Bore + keyway as LWPOLYLINE vertices (x, y, bulge) [same unit as inputs]."""
    hw = 0.5 * keyway_width
    x0 = math.sqrt(bore_radius**2 - hw**2)
    xt = bore_radius + keyway_depth
    alpha = math.asin(hw / bore_radius)
    sweep = 2.0 * math.pi - 2.0 * alpha  # counter-clockwise from (x0, hw) round to (x0, -hw)
    local = [(x0, -hw, 0.0), (xt, -hw, 0.0), (xt, hw, 0.0), (x0, hw, math.tan(sweep / 4.0))]
    c, s = math.cos(angle), math.sin(angle)
    return [(c * x - s * y, s * x + c * y, bulge) for x, y, bulge in local]


def cam_drawing(lift, base_radius, roller_radius, offset=0.0, gear_ratio=2.0,
                bore_diameter=DEFAULT_BORE_DIAMETER_M, keyway_width=None, keyway_depth=None,
                keyway_angle_deg=0.0, tolerance=1e-5, title="balancecam cam"):
    """Build the cam plate drawing: outline, bore with keyway, alignment marks, labels.

    Parameters
    ----------
    lift : callable
        ``lift(phi) -> (s, s1, s2, ...)`` [m, m/rad, m/rad^2].
    base_radius : float
        Base pitch radius ``R0`` [m].
    roller_radius : float
        [m].
    offset : float, default 0
        Follower offset ``e`` [m].
    gear_ratio : float, default 2
        Crank turns per cam turn [-].
    bore_diameter : float, default 0.012
        Shaft bore [m].
    keyway_width, keyway_depth : float, optional
        Hub keyway width and depth from the bore surface [m]; default from
        DIN 6885-1 for the bore; ``0`` for a plain bore.
    keyway_angle_deg : float, default 0
        Polar angle of the keyway centreline in the cam frame [deg]
        (0 = on the crank-0 alignment line).
    tolerance : float, default 1e-5
        Largest allowed outline deviation [m].
    title : str
        First line of the label.

    Returns
    -------
    CamDrawing
    """
    if not (0 < bore_diameter):
        raise UserError(f"bore_diameter_m: must be > 0, got {bore_diameter}")
    if keyway_width is None or keyway_depth is None:
        kw, kd = din6885_keyway(bore_diameter)
        keyway_width = kw if keyway_width is None else keyway_width
        keyway_depth = kd if keyway_depth is None else keyway_depth
    if keyway_width < 0 or keyway_depth < 0 or keyway_width >= bore_diameter:
        raise UserError(f"keyway: width {keyway_width} m and depth {keyway_depth} m must be >= 0 "
                        f"and the width below the bore diameter {bore_diameter} m")
    phi_v, xy, dev = adaptive_outline(lift, base_radius, roller_radius, offset, tolerance)
    if dev > tolerance:
        raise UserError(f"outline deviation {dev:.3g} m exceeds the tolerance {tolerance:g} m")
    chk = cam.profile_check(lift, base_radius, roller_radius, offset, gear_ratio)
    rb = 0.5 * bore_diameter
    plain = keyway_width == 0 or keyway_depth == 0
    hub_r = rb if plain else rb + keyway_depth
    r_out = chk["base_circle_radius_m"] - 1.5e-3
    r_in = max(hub_r + 1.5e-3, r_out - 10e-3)
    if r_out - r_in < 1e-3:
        raise UserError(f"bore {bore_diameter * 1e3:g} mm with keyway leaves less than 4 mm of material "
                        f"inside the cam's smallest radius {chk['base_circle_radius_m'] * 1e3:.2f} mm")
    mm = 1e3
    marks, labels = [], []
    h = 2.5
    for crank_deg, text in ((0.0, "CRANK 0 TDC"), (360.0, "CRANK 360")):
        a = math.radians(crank_deg / gear_ratio)
        if crank_deg > 0 and abs(math.remainder(crank_deg / gear_ratio, 360.0)) < 1e-9:
            continue
        c, s = math.cos(a), math.sin(a)
        marks.append((r_in * c * mm, r_in * s * mm, r_out * c * mm, r_out * s * mm))
        # label beside the mark, reading along it
        px, py = -s * 1.2 * h, c * 1.2 * h
        labels.append((text, r_in * c * mm + px, r_in * s * mm + py, h * 0.6, math.degrees(a)))
    rot = "CW"
    labels.append((f"{title}; R0 {base_radius * mm:.3f} mm, roller {roller_radius * mm:.3f} mm, "
                   f"offset {offset * mm:.3f} mm, gear {gear_ratio:g}:1",
                   -chk["outer_radius_m"] * mm, -chk["outer_radius_m"] * mm - 6.0, h, 0.0))
    labels.append((f"turns {rot} seen from this face; smallest radius {chk['base_circle_radius_m'] * mm:.3f} mm "
                   f"at crank {chk['base_circle_at_crank_deg']:.1f} deg; outline within {dev * mm:.4f} mm",
                   -chk["outer_radius_m"] * mm, -chk["outer_radius_m"] * mm - 6.0 - 1.6 * h, h, 0.0))
    hub = [] if plain else [(x * mm, y * mm, b) for x, y, b in
                            _hub_contour(rb, keyway_width, keyway_depth, math.radians(keyway_angle_deg))]
    info = {
        "outline_vertices": int(len(xy)),
        "outline_deviation_mm": dev * mm,
        "tolerance_mm": tolerance * mm,
        "bore_diameter_mm": bore_diameter * mm,
        "keyway_width_mm": keyway_width * mm,
        "keyway_depth_mm": keyway_depth * mm,
        "keyway_angle_deg": keyway_angle_deg,
        "base_circle_radius_mm": chk["base_circle_radius_m"] * mm,
        "base_circle_at_crank_deg": chk["base_circle_at_crank_deg"],
        "outer_radius_mm": chk["outer_radius_m"] * mm,
        "rotation_seen_from_drawn_face": rot,
    }
    return CamDrawing(outline_mm=xy * mm, hub_mm=hub, bore_radius_mm=rb * mm, marks_mm=marks,
                      labels=labels, deviation_mm=dev * mm, tolerance_mm=tolerance * mm, info=info)


def write_dxf(drawing, path):
    """Write ``drawing`` as a DXF (R2010, millimetres) and audit it.

    Layers: ``CUT`` (outline as one closed LWPOLYLINE, bore as a CIRCLE or one
    closed LWPOLYLINE with the keyway), ``MARK`` (engraving lines), ``TEXT``
    (labels, not to be cut). Raises ``RuntimeError`` if ezdxf's audit finds errors.
    """
    import ezdxf  # lazy: heavy, only the DXF export needs it
    from ezdxf import units  # lazy: as above

    doc = ezdxf.new("R2010", setup=False)
    doc.units = units.MM
    doc.header["$MEASUREMENT"] = 1
    for name, color in LAYERS.items():
        doc.layers.add(name, color=color)
    msp = doc.modelspace()
    msp.add_lwpolyline([tuple(p) for p in drawing.outline_mm], format="xy", close=True,
                       dxfattribs={"layer": "CUT"})
    if drawing.hub_mm:
        msp.add_lwpolyline(drawing.hub_mm, format="xyb", close=True, dxfattribs={"layer": "CUT"})
    else:
        msp.add_circle((0.0, 0.0), drawing.bore_radius_mm, dxfattribs={"layer": "CUT"})
    for x1, y1, x2, y2 in drawing.marks_mm:
        msp.add_line((x1, y1), (x2, y2), dxfattribs={"layer": "MARK"})
    for text, x, y, height, rot in drawing.labels:
        msp.add_text(text, height=height, rotation=rot, dxfattribs={"layer": "TEXT", "insert": (x, y)})
    auditor = doc.audit()
    if auditor.has_errors:
        raise RuntimeError(f"ezdxf audit found {len(auditor.errors)} errors in the cam drawing")
    doc.saveas(path)


def write_svg(drawing, path):
    """Write ``drawing`` as SVG in millimetres (``width="..mm"``, viewBox in mm, y up as in the DXF)."""
    pts = [drawing.outline_mm]
    pts += [np.array([[x1, y1], [x2, y2]]) for x1, y1, x2, y2 in drawing.marks_mm]
    allp = np.vstack(pts + [np.array([[lb[1], lb[2]] for lb in drawing.labels])])
    margin = 5.0
    xmin, ymin = allp.min(axis=0) - margin
    xmax, ymax = allp.max(axis=0) + margin
    xmax = max(xmax, xmin + 120.0)  # room for the label lines
    w, h = xmax - xmin, ymax - ymin

    def f(v):
        return f"{v:.5f}"

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w:.3f}mm" height="{h:.3f}mm" '
           f'viewBox="{f(xmin)} {f(-ymax)} {f(w)} {f(h)}">']
    d = "M " + " L ".join(f"{f(x)} {f(-y)}" for x, y in drawing.outline_mm) + " Z"
    out.append('<g id="CUT" fill="none" stroke="#ff0000" stroke-width="0.1">')
    out.append(f'<path d="{d}"/>')
    if drawing.hub_mm:
        v = drawing.hub_mm
        parts = [f"M {f(v[0][0])} {f(-v[0][1])}"]
        for k in range(len(v)):
            x1, y1 = v[(k + 1) % len(v)][:2]
            bulge = v[k][2]
            if bulge == 0:
                parts.append(f"L {f(x1)} {f(-y1)}")
            else:
                sweep = 4.0 * math.atan(abs(bulge))
                chord = math.hypot(x1 - v[k][0], y1 - v[k][1])
                r = chord / (2.0 * math.sin(sweep / 2.0))
                large = 1 if sweep > math.pi else 0
                # counter-clockwise in y-up coordinates is sweep-flag 0 once y is flipped
                flag = 0 if bulge > 0 else 1
                parts.append(f"A {f(r)} {f(r)} 0 {large} {flag} {f(x1)} {f(-y1)}")
        out.append(f'<path d="{" ".join(parts)} Z"/>')
    else:
        out.append(f'<circle cx="0" cy="0" r="{f(drawing.bore_radius_mm)}"/>')
    out.append("</g>")
    out.append('<g id="MARK" fill="none" stroke="#0000ff" stroke-width="0.1">')
    for x1, y1, x2, y2 in drawing.marks_mm:
        out.append(f'<line x1="{f(x1)}" y1="{f(-y1)}" x2="{f(x2)}" y2="{f(-y2)}"/>')
    out.append("</g>")
    out.append('<g id="TEXT" fill="#000000" font-family="sans-serif">')
    for text, x, y, height, rot in drawing.labels:
        out.append(f'<text x="{f(x)}" y="{f(-y)}" font-size="{height:.3f}" '
                   f'transform="rotate({-rot:.4f} {f(x)} {f(-y)})">{saxutils.escape(text)}</text>')
    out.append("</g>")
    out.append("</svg>")
    Path(path).write_text("\n".join(out) + "\n")


# ---------------------------------------------------------------------------
# CSV point list
# ---------------------------------------------------------------------------

PROFILE_COLUMNS = ("cam_angle_deg", "crank_angle_deg", "lift_m", "pitch_radius_m", "pressure_angle_deg",
                   "curvature_radius_m", "cam_x_m", "cam_y_m")


def profile_table(lift, base_radius, roller_radius, offset=0.0, gear_ratio=2.0, step_deg=1.0):
    """Point list of the cam at equal cam-angle steps.

    Parameters
    ----------
    lift : callable
        ``lift(phi) -> (s, s1, s2, ...)``.
    base_radius, roller_radius, offset : float
        [m].
    gear_ratio : float, default 2
    step_deg : float, default 1
        Cam-angle step [deg]; must divide 360.

    Returns
    -------
    dict of ndarray
        Columns :data:`PROFILE_COLUMNS`: angles [deg], lift and pitch radius
        [m], pressure angle [deg], signed cam-surface radius of curvature [m]
        (positive convex, see :func:`balancecam.cam.surface_curvature_radius`),
        cam-surface point in the cam frame [m].
    """
    n = int(round(360.0 / step_deg))
    if n < 4 or abs(n * step_deg - 360.0) > 1e-9:
        raise UserError(f"step_deg: {step_deg} must divide 360")
    deg = step_deg * np.arange(n)
    phi = np.radians(deg)
    s, s1, s2 = lift(phi)[:3]
    x, y = cam.cam_surface(phi, s, s1, base_radius, roller_radius, offset)
    with np.errstate(divide="ignore"):
        rho = cam.surface_curvature_radius(s, s1, s2, base_radius, roller_radius, offset)
    return {
        "cam_angle_deg": deg,
        "crank_angle_deg": deg * gear_ratio,
        "lift_m": s,
        "pitch_radius_m": cam.pitch_radius(s, base_radius, offset),
        "pressure_angle_deg": np.degrees(cam.pressure_angle(s, s1, base_radius, offset)),
        "curvature_radius_m": rho,
        "cam_x_m": x,
        "cam_y_m": y,
    }


# ---------------------------------------------------------------------------
# every written file passes its reader
# ---------------------------------------------------------------------------


def verify_dxf(path, drawing):
    """Re-read ``path`` with ezdxf, audit it and compare the cut outline with ``drawing``."""
    import ezdxf  # lazy: heavy, only the DXF export needs it

    try:
        doc = ezdxf.readfile(path)
    except (OSError, ezdxf.DXFError) as exc:
        raise ExportCheckError(f"{Path(path).name}: does not read back ({exc})") from None
    auditor = doc.audit()
    if auditor.has_errors:
        raise ExportCheckError(f"{Path(path).name}: ezdxf audit found {len(auditor.errors)} errors")
    polys = [e for e in doc.modelspace().query("LWPOLYLINE") if e.dxf.layer == "CUT" and e.closed]
    if not polys:
        raise ExportCheckError(f"{Path(path).name}: no closed cut outline")
    pts = np.array([p[:2] for p in polys[0].get_points("xy")], dtype=float)
    if pts.shape != np.shape(drawing.outline_mm) or not np.all(np.isfinite(pts)) or \
            not np.allclose(pts, drawing.outline_mm, rtol=0.0, atol=1e-6):
        raise ExportCheckError(f"{Path(path).name}: the cut outline read back differs from the one drawn")


def verify_svg(path):
    """Parse ``path`` as XML: an ``svg`` root with at least one path and finite numbers only."""
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        raise ExportCheckError(f"{Path(path).name}: not valid XML ({exc})") from None
    if not root.tag.endswith("svg"):
        raise ExportCheckError(f"{Path(path).name}: root element {root.tag!r} is not svg")
    paths = [e for e in root.iter() if e.tag.endswith("path")]
    if not paths:
        raise ExportCheckError(f"{Path(path).name}: no path element")
    for e in root.iter():
        for key, value in e.attrib.items():
            if re.search(r"(?i)\b(nan|inf)\b", value) and key != "id":
                raise ExportCheckError(f"{Path(path).name}: attribute {key} holds {value[:40]!r}")


def verify_csv(path, columns):
    """Re-read ``path`` with :func:`balancecam.output.read_csv` (finite numbers, the columns written)."""
    got = read_csv(path, required=tuple(columns))
    if len(got) != len(columns):
        raise ExportCheckError(f"{Path(path).name}: columns read back differ from those written")


# ---------------------------------------------------------------------------
# spring order text
# ---------------------------------------------------------------------------

SPRING_REQUIRED = ("wire_diameter_m", "mean_diameter_m", "active_coils", "free_length_m", "rate_N_per_m",
                   "preload_N")


_STANDARD_GRADE = __import__("re").compile(r"^(EN|DIN|ASTM|JIS|ISO|SAE|BS)\s?[A-Z]?\s?\d[\w .-]*$")


def check_spring(spring, d, dm, na, l0):
    """Refuse a spring the spring model does not accept (d >= D, unknown material or ends, L0 <= solid)."""
    if not d < dm:
        raise UserError(f"spring: wire_diameter_m {d:g} must be below mean_diameter_m {dm:g} (inner diameter "
                        f"D - d = {(dm - d) * 1e3:.3f} mm)")
    for key in ("material", "ends"):
        if key in spring and not isinstance(spring[key], str):
            raise UserError(f"spring.{key}: {spring[key]!r} is not a name")
    if "material" in spring and not _STANDARD_GRADE.match(spring["material"]):
        sp.get_material(spring["material"])  # a model key, or a standard designation like "EN 10270-1 SH"
    material = spring.get("material", "music_wire")
    ends = spring.get("ends", "squared-ground")  # free text on the order sheet ("closed and ground")
    sp.SpringGeometry(material if material in sp.MATERIALS else "music_wire",
                      ends if ends in sp.END_TYPES else "squared-ground", d, dm, na, l0)


def spring_order_text(spring):
    """The spring as an order specification (plain text).

    Parameters
    ----------
    spring : dict
        Keys (SI): ``wire_diameter_m``, ``mean_diameter_m``, ``active_coils``,
        ``free_length_m``, ``rate_N_per_m``, ``preload_N`` (required);
        ``material``, ``ends``, ``total_coils``, ``solid_length_m``,
        ``max_force_N`` (optional).

    Returns
    -------
    str
        Outer/inner diameter ``D +- d``; preload length ``L0 - P/k``;
        working length at the maximum force ``L0 - F_max/k``; tolerances "to be
        agreed" (balancecam does not compute EN 15800 limits).
    """
    missing = [k for k in SPRING_REQUIRED if k not in spring]
    if missing:
        raise UserError(f"spring: missing key(s) {', '.join(missing)}")
    try:
        v = {k: float(spring[k]) for k in SPRING_REQUIRED}
    except (TypeError, ValueError) as exc:
        raise UserError(f"spring: a required value is not a number ({exc})") from None
    d, dm, na, l0, k, p = (v[x] for x in SPRING_REQUIRED)
    if min(d, dm, na, l0, k) <= 0 or p < 0:
        raise UserError("spring: wire_diameter_m, mean_diameter_m, active_coils, free_length_m and "
                        "rate_N_per_m must be > 0 and preload_N >= 0")
    if not all(math.isfinite(x) for x in (d, dm, na, l0, k, p)):
        raise UserError("spring: wire_diameter_m, mean_diameter_m, active_coils, free_length_m, rate_N_per_m "
                        "and preload_N must be finite numbers")
    check_spring(spring, d, dm, na, l0)
    try:
        fmax = float(spring.get("max_force_N", p))
        fmin = float(spring.get("min_force_N", p))
    except (TypeError, ValueError):
        raise UserError(f"spring.min_force_N / max_force_N: {spring.get('min_force_N')!r}, "
                        f"{spring.get('max_force_N')!r} are not numbers") from None
    if not (math.isfinite(fmin) and math.isfinite(fmax) and 0.0 <= fmin <= fmax):
        raise UserError(f"spring.min_force_N, max_force_N: {fmin:g} N, {fmax:g} N must be finite with "
                        f"0 <= min_force_N <= max_force_N")
    if l0 - fmax / k <= 0:
        raise UserError(f"spring: the working length L0 - F_max/R = {(l0 - fmax / k) * 1e3:.2f} mm is not positive")
    lines = ["Helical compression spring - order specification", ""]

    def row(name, value):
        lines.append(f"{name:<34}{value}")

    row("Material", spring.get("material", "to be agreed"))
    row("Ends", spring.get("ends", "to be agreed"))
    row("Wire diameter d", f"{d * 1e3:.3f} mm")
    row("Mean coil diameter D", f"{dm * 1e3:.3f} mm")
    row("Outer diameter De = D + d", f"{(dm + d) * 1e3:.3f} mm")
    row("Inner diameter Di = D - d", f"{(dm - d) * 1e3:.3f} mm")
    row("Spring index D/d", f"{dm / d:.3f}")
    row("Active coils n", f"{na:g}")
    if "total_coils" in spring:
        row("Total coils nt", f"{float(spring['total_coils']):g}")
    row("Free length L0", f"{l0 * 1e3:.2f} mm")
    ls = spring.get("solid_length_m")
    if ls is not None:
        row("Solid length Lc (max)", f"{float(ls) * 1e3:.2f} mm")
    row("Spring rate R", f"{k:.1f} N/m ({k * 1e-3:.3f} N/mm)")
    row("Min working force F1", f"{fmin:.1f} N at L1 = L0 - F1/R = {(l0 - fmin / k) * 1e3:.2f} mm")
    row("Max working force F2", f"{fmax:.1f} N at L2 = L0 - F2/R = {(l0 - fmax / k) * 1e3:.2f} mm")
    row("Working stroke L1 - L2", f"{(fmax - fmin) / k * 1e3:.2f} mm")
    row("Installation reference", f"{p:.1f} N at L0 - P/R = {(l0 - p / k) * 1e3:.2f} mm (cam at its base pitch radius)")
    if ls is not None:
        row("Clearance L2 - Lc", f"{(l0 - fmax / k - float(ls)) * 1e3:.2f} mm")
        if l0 - fmax / k <= float(ls):
            lines.append("WARNING: the maximum working length is at or below the solid length.")
    row("Load cycles", "infinite life required (one cycle per cam turn)")
    row("Tolerances", "to be agreed with the supplier (EN 15800 grade 2 suggested; "
        "limits not computed by balancecam)")
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------
# PNG: cam coloured by pressure angle
# ---------------------------------------------------------------------------


def write_cam_png(path, lift, base_radius, roller_radius, offset=0.0, gear_ratio=2.0, drawing=None):
    """Cam drawing coloured by |pressure angle| (matplotlib, Agg) [PNG]."""
    plt = pyplot()
    from matplotlib.collections import LineCollection  # lazy: heavy, only plotting needs it

    phi = np.linspace(0.0, 2.0 * math.pi, 1441)
    s, s1 = lift(phi)[:2]
    x, y = cam.cam_surface(phi, s, s1, base_radius, roller_radius, offset)
    px, py = cam.pitch_point(phi, s, base_radius, offset)
    psi = np.degrees(np.abs(cam.pressure_angle(s, s1, base_radius, offset)))
    seg = np.stack([np.column_stack([x[:-1], y[:-1]]), np.column_stack([x[1:], y[1:]])], axis=1) * 1e3
    fig, ax = plt.subplots(figsize=(6.5, 6))
    lc = LineCollection(seg, array=0.5 * (psi[:-1] + psi[1:]), cmap="viridis", linewidths=2.5)
    ax.add_collection(lc)
    fig.colorbar(lc, ax=ax, label="|pressure angle| [deg]")
    ax.plot(px * 1e3, py * 1e3, "--", color="0.6", lw=0.8, label="pitch curve")
    t = np.linspace(0, 2 * math.pi, 200)
    p0 = cam.pitch_point(0.0, s[0], base_radius, offset)
    ax.plot(p0[0] * 1e3 + roller_radius * 1e3 * np.cos(t), p0[1] * 1e3 + roller_radius * 1e3 * np.sin(t),
            color="0.3", lw=0.8, label="roller at crank 0")
    if drawing is not None:
        if drawing.hub_mm:
            hx = [v[0] for v in drawing.hub_mm]
            hy = [v[1] for v in drawing.hub_mm]
            ax.plot(hx + [hx[0]], hy + [hy[0]], color="0.3", lw=0.6)
        ax.plot(drawing.bore_radius_mm * np.cos(t), drawing.bore_radius_mm * np.sin(t), color="0.3", lw=0.6)
        for k, (x1, y1, x2, y2) in enumerate(drawing.marks_mm):
            ax.plot([x1, x2], [y1, y2], color="tab:blue", lw=1.0, label="0° mark (crank 0)" if k == 0 else None)
    r_surf = np.hypot(x, y) * 1e3
    i_min = int(np.argmin(r_surf))
    ax.plot(r_surf[i_min] * np.cos(t), r_surf[i_min] * np.sin(t), ":", color="0.5", lw=0.8,
            label=f"base circle Rb {r_surf[i_min]:.2f} mm (smallest surface radius)")
    r_out = r_surf.max()
    a0, a1 = math.radians(115.0), math.radians(75.0)
    ax.annotate("", xy=(1.12 * r_out * math.cos(a1), 1.12 * r_out * math.sin(a1)),
                xytext=(1.12 * r_out * math.cos(a0), 1.12 * r_out * math.sin(a0)),
                arrowprops=dict(arrowstyle="-|>", connectionstyle="arc3,rad=-0.2", color="0.2", lw=1.2))
    ax.text(0.0, 1.2 * r_out, "rotation CW", ha="center", va="bottom", fontsize=8)
    ax.text(1.03 * r_out, 0.0, "0°", ha="left", va="center", fontsize=8, color="tab:blue")
    ax.set_aspect("equal")
    ax.autoscale()
    ax.set_xlabel("x [mm]  (polar angle 0 = crank 0, TDC intake)")
    ax.set_ylabel("y [mm]")
    ax.set_title(f"cam surface coloured by |pressure angle| (max {psi.max():.1f}°); prime circle R0 "
                 f"{base_radius * 1e3:.2f} mm", fontsize=9)
    ax.legend(loc="lower left", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


# ---------------------------------------------------------------------------
# one call for solve / pareto / the CLI
# ---------------------------------------------------------------------------


def export_cam(out_dir, lift, base_radius, roller_radius, offset=0.0, gear_ratio=2.0, spring=None,
               formats=FORMATS, bore_diameter=DEFAULT_BORE_DIAMETER_M, keyway_width=None, keyway_depth=None,
               tolerance=1e-5, csv_step_deg=1.0, title="balancecam cam", plate=None, source=None):
    """Write ``cam.dxf``, ``cam.svg``, ``cam.pdf``, ``profile.csv``, ``spring.txt`` into an existing folder.

    Parameters
    ----------
    out_dir : path
        Existing folder (wrap in :func:`balancecam.output.result_dir` for atomic writes).
    lift : callable
        Lift law ``lift(phi) -> (s, s1, s2, ...)`` [m].
    base_radius, roller_radius, offset : float
        [m].
    gear_ratio : float, default 2
    spring : dict, optional
        For ``spring.txt`` (see :func:`spring_order_text`); required if
        ``"spring"`` is in ``formats``.
    formats : iterable of {"dxf", "svg", "pdf", "csv", "spring"}
        ``pdf`` is the workshop drawing (``cam.pdf`` and its twin
        ``cam_drawing.svg``, :func:`balancecam.drawing.write_workshop_drawing`).
    bore_diameter, keyway_width, keyway_depth : float
        See :func:`cam_drawing`.
    tolerance : float, default 1e-5
        Outline tolerance [m].
    csv_step_deg : float, default 1
        Point-list step [deg cam].
    title : str
        Label of the cut files; the drawing's part name.
    plate : dict, optional
        ``plate_material`` (key of :data:`balancecam.elements.contact.CAM_MATERIALS`)
        and ``plate_thickness_m`` [m] for the drawing's title block.
    source : str, optional
        The problem file or lift table, for the title block.

    Returns
    -------
    dict
        ``files`` written, the drawing ``info`` (deviation etc.) and the
        ``cam_drawing`` (:class:`CamDrawing`, ``None`` without DXF/SVG).
    """
    out = Path(out_dir)
    formats = tuple(formats)
    bad = [f for f in formats if f not in FORMATS]
    if bad:
        raise UserError(f"format: {bad[0]!r} is not one of {FORMATS + ('all',)}")
    files, info, drw = [], {}, None
    if "dxf" in formats or "svg" in formats or "pdf" in formats:
        drw = cam_drawing(lift, base_radius, roller_radius, offset, gear_ratio, bore_diameter, keyway_width,
                          keyway_depth, tolerance=tolerance, title=title)
        info = dict(drw.info)
        if not (np.all(np.isfinite(drw.outline_mm)) and math.isfinite(drw.bore_radius_mm)
                and all(math.isfinite(v) for vertex in drw.hub_mm for v in vertex)):
            raise UserError("cam drawing: non-finite coordinates; check the lift, radii and keyway")
        if "dxf" in formats:
            write_dxf(drw, out / "cam.dxf")
            verify_dxf(out / "cam.dxf", drw)
            files.append("cam.dxf")
        if "svg" in formats:
            write_svg(drw, out / "cam.svg")
            verify_svg(out / "cam.svg")
            files.append("cam.svg")
        if "pdf" in formats:
            plate = plate or {}
            sheet = write_workshop_drawing(out, drw, lift, base_radius, roller_radius, offset, gear_ratio,
                                           part=title.replace("balancecam ", "balancing cam plate ", 1),
                                           plate_material=plate.get("plate_material"),
                                           plate_thickness_m=plate.get("plate_thickness_m"), source=source)
            verify_svg(out / "cam_drawing.svg")
            files += sheet["files"]
            info["workshop_drawing"] = {k: sheet[k] for k in ("sheet", "scale", "profile_tolerance_mm",
                                                              "general_tolerance")}
    if "csv" in formats:
        table = profile_table(lift, base_radius, roller_radius, offset, gear_ratio, csv_step_deg)
        write_csv(out / "profile.csv", table)
        verify_csv(out / "profile.csv", table)
        files.append("profile.csv")
    if "spring" in formats:
        if spring is None:
            raise UserError("spring: no spring section given, cannot write spring.txt")
        (out / "spring.txt").write_text(spring_order_text(spring))
        files.append("spring.txt")
    return {"files": files, "drawing": info, "cam_drawing": drw}
