"""The cam's cut and shop files: the drawing (outline, hub, marks), DXF, SVG, the CSV point list, the spring's
order text and the PNG coloured by pressure angle.

In millimetres in the cam's own frame (:mod:`balancecam.export`); the outline comes from
:mod:`balancecam.export_outline`, and every file is read back by :mod:`balancecam.export_check` before
:func:`balancecam.export.export_cam` moves it in.
"""

from __future__ import annotations

import dataclasses
import math
import xml.sax.saxutils as saxutils
from pathlib import Path

import numpy as np

from . import cam, spring as sp
from ._plotting import pyplot
from .drawing import PROFILE_TOLERANCE_MM
from .elements import hub as hub_el
from .errors import UserError
from .export_check import CHECK_SPEED_RPM, SVG_DECIMALS, arcs_to_mm, spline_to_bezier
from .export_outline import ACCEL_BAND, Outline, cam_outline

DEFAULT_BORE_DIAMETER_M = 0.012
LAYERS = {"CUT": 1, "MARK": 5, "TEXT": 7}  # name -> AutoCAD colour index (red, blue, white)


# ---------------------------------------------------------------------------
# the drawing
# ---------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class CamDrawing:
    """Geometry of a cam plate in millimetres, ready for DXF/SVG.

    Attributes
    ----------
    outline_mm : ndarray, shape (K, 2)
        Points along the exported cam outline (closed, last not repeated),
        for plots [mm]; the cut files carry :attr:`profile`.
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
        Numbers worth reporting (arc count, base circle angle, ...).
    profile : Outline
        The cam outline as cut: arcs or a spline [m]
        (:class:`balancecam.export_outline.Outline`).
    holes_mm : list of (x, y, diameter)
        The hub screws' clearance holes, then the dowels' reamed holes, through [mm] (empty without them;
        ``info["hub_holes"]`` and ``info["hub_dowels"]`` count each).
    check : dict
        What the read-back check rolls against: the design's ``lift``,
        ``base_radius``, ``roller_radius``, ``offset`` [m], ``gear_ratio``,
        the acceleration ``band`` and ``speed_rpm``.
    """

    outline_mm: np.ndarray
    hub_mm: list
    bore_radius_mm: float
    marks_mm: list
    labels: list
    deviation_mm: float
    tolerance_mm: float
    info: dict
    profile: Outline
    check: dict
    holes_mm: list = dataclasses.field(default_factory=list)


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
                keyway_angle_deg=0.0, tolerance=1e-5, title="balancecam cam", *, outline="arcs",
                profile_tolerance=None, speed_rpm=CHECK_SPEED_RPM, accel_band=ACCEL_BAND, holes=None):
    """Build the cam plate drawing: outline (arcs or a spline), bore with keyway, screw holes, alignment marks,
    labels.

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
        DIN 6885-1 for the bore (:func:`balancecam.elements.hub.keyway_for_bore`);
        ``0`` for a plain bore.
    keyway_angle_deg : float, default 0
        Polar angle of the keyway centreline in the cam frame [deg]
        (0 = on the crank-0 alignment line).
    tolerance : float, default 1e-5
        Largest allowed outline deviation [m]; the outline is fitted within
        ``min(tolerance, profile_tolerance / 10)``.
    title : str
        First line of the label.
    outline : {"arcs", "spline"}, default "arcs"
        Tangent-continuous arcs (biarcs) or one C2 cubic B-spline (where the
        shop asks for one); see :mod:`balancecam.export_outline`.
    profile_tolerance : float, optional
        The drawing's profile tolerance of the cam track [m] (from the
        manufacturing process); default
        :data:`balancecam.drawing.PROFILE_TOLERANCE_MM`.
    speed_rpm : float, default 3600
        Crank speed at which the read-back check reports accelerations [rpm].
    accel_band : float, default 0.10
        The read-back check's band on the follower acceleration, a fraction
        of the design's peak.
    holes : balancecam.elements.hub.HoleCircle or sequence of them, optional
        The plate-to-hub screws' clearance holes, equally spaced, the first
        half a pitch from the keyway, and the dowels' reamed holes
        (:func:`balancecam.elements.hub.dowel_circle`), none by default.

    Returns
    -------
    CamDrawing
    """
    profile_tolerance = _checked_profile_tolerance(profile_tolerance)
    if not (0 < bore_diameter):
        raise UserError(f"bore_diameter_m: must be > 0, got {bore_diameter}")
    keyway_width, keyway_depth, circles = _hub_cuts(bore_diameter, keyway_width, keyway_depth, holes,
                                                    keyway_angle_deg)
    screws = next((c for c in circles if c.kind == "screw"), None)
    dowels = next((c for c in circles if c.kind == "dowel"), None)
    fit_tol = min(tolerance, 0.1 * profile_tolerance)
    prof, chk = cam_outline(lift, base_radius, roller_radius, offset, fit_tol, outline, accel_band, gear_ratio)
    dev = prof.deviation_m
    if dev > tolerance:
        raise UserError(f"outline deviation {dev:.3g} m exceeds the tolerance {tolerance:g} m")
    xy = prof.sample(4096)
    rb = 0.5 * bore_diameter
    plain = keyway_width == 0 or keyway_depth == 0
    r_in, r_out = _mark_ring(bore_diameter, 0.0 if plain else keyway_depth, circles, chk["base_circle_radius_m"])
    mm = 1e3
    rot = "CW"
    marks, labels = _marks_and_labels(r_in, r_out, gear_ratio, title, base_radius, roller_radius, offset, chk, rot,
                                      outline, dev)
    hub = [] if plain else [(x * mm, y * mm, b) for x, y, b in
                            _hub_contour(rb, keyway_width, keyway_depth, math.radians(keyway_angle_deg))]
    info = {
        **prof.info,
        "outline_deviation_mm": dev * mm,
        "tolerance_mm": fit_tol * mm,
        "profile_tolerance_mm": profile_tolerance * mm,
        "bore_diameter_mm": bore_diameter * mm,
        "keyway_width_mm": keyway_width * mm,
        "keyway_depth_mm": keyway_depth * mm,
        "keyway_angle_deg": keyway_angle_deg,
        **_hole_info(screws, dowels),
        "base_circle_radius_mm": chk["base_circle_radius_m"] * mm,
        "base_circle_at_crank_deg": chk["base_circle_at_crank_deg"],
        "outer_radius_mm": chk["outer_radius_m"] * mm,
        "rotation_seen_from_drawn_face": rot,
    }
    check = {"lift": lift, "base_radius": base_radius, "roller_radius": roller_radius, "offset": offset,
             "gear_ratio": gear_ratio, "band": accel_band, "speed_rpm": speed_rpm}
    holes_mm = [(x * mm, y * mm, d * mm) for c in (screws, dowels) if c is not None
                for x, y, d in c.cuts_m(math.radians(keyway_angle_deg))]
    return CamDrawing(outline_mm=xy * mm, hub_mm=hub, bore_radius_mm=rb * mm, marks_mm=marks,
                      labels=labels, deviation_mm=dev * mm, tolerance_mm=fit_tol * mm, info=info, profile=prof,
                      check=check, holes_mm=holes_mm)


def _checked_profile_tolerance(profile_tolerance) -> float:
    """The track's profile tolerance [m] (default :data:`PROFILE_TOLERANCE_MM`), refused where not a number
    above 0 (:class:`~balancecam.errors.UserError` naming the key)."""
    if profile_tolerance is None:
        profile_tolerance = PROFILE_TOLERANCE_MM * 1e-3
    if not (math.isfinite(profile_tolerance) and profile_tolerance > 0):
        raise UserError(f"profile_tolerance_m: {profile_tolerance!r} must be a number > 0")
    return profile_tolerance


def _mark_ring(bore_diameter, keyway_depth, circles, base_circle_radius) -> tuple:
    """(inner, outer) radius [m] of the ring the engraved marks use: 1.5 mm clear of the hub's cuts (bore,
    keyway of depth ``keyway_depth``, hole circles) and inside the cam's smallest radius, at most 10 mm wide.

    Raises
    ------
    UserError
        Less than 1 mm of ring left (the hub's cuts reach within 4 mm of the cam's smallest radius).
    """
    hub_r = max([0.5 * bore_diameter + keyway_depth] + [c.outer_radius_m for c in circles])
    r_out = base_circle_radius - 1.5e-3
    r_in = max(hub_r + 1.5e-3, r_out - 10e-3)
    if r_out - r_in < 1e-3:
        raise UserError(f"bore {bore_diameter * 1e3:g} mm with keyway and holes leaves less than 4 mm of material "
                        f"inside the cam's smallest radius {base_circle_radius * 1e3:.2f} mm")
    return r_in, r_out


def _hub_cuts(bore_diameter, keyway_width, keyway_depth, holes, keyway_angle_deg):
    """The keyway (DIN 6885-1 for the bore where not given) and the hole circles, checked against each other [m]."""
    if keyway_width is None or keyway_depth is None:
        kw, kd = hub_el.keyway_for_bore(bore_diameter)
        keyway_width = kw if keyway_width is None else keyway_width
        keyway_depth = kd if keyway_depth is None else keyway_depth
    if keyway_width < 0 or keyway_depth < 0 or keyway_width >= bore_diameter:
        raise UserError(f"keyway: width {keyway_width} m and depth {keyway_depth} m must be >= 0 "
                        f"and the width below the bore diameter {bore_diameter} m")
    circles = [] if holes is None else [c for c in (holes if isinstance(holes, (list, tuple)) else [holes])
                                        if c is not None]
    if circles:
        why = hub_el.holes_conflict(circles, bore_diameter, keyway_width, keyway_depth, math.radians(keyway_angle_deg))
        if why:
            raise UserError(f"hub_screw_circle_radius_m: {why}")
    return keyway_width, keyway_depth, circles


def _marks_and_labels(r_in, r_out, gear_ratio, title, base_radius, roller_radius, offset, chk, rot, outline, dev):
    """The engraved crank marks (radial lines between ``r_in`` and ``r_out`` [m]) and the text lines [mm]."""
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
    labels.append((f"{title}; R0 {base_radius * mm:.3f} mm, roller {roller_radius * mm:.3f} mm, "
                   f"offset {offset * mm:.3f} mm, gear {gear_ratio:g}:1",
                   -chk["outer_radius_m"] * mm, -chk["outer_radius_m"] * mm - 6.0, h, 0.0))
    labels.append((f"turns {rot} seen from this face; smallest radius {chk['base_circle_radius_m'] * mm:.3f} mm "
                   f"at crank {chk['base_circle_at_crank_deg']:.1f} deg; outline ({outline}) within {dev * mm:.4f} mm",
                   -chk["outer_radius_m"] * mm, -chk["outer_radius_m"] * mm - 6.0 - 1.6 * h, h, 0.0))
    return marks, labels


def _hole_info(screws, dowels) -> dict:
    """The hub screws' and dowels' counts, diameters and circle radii for the drawing's info [mm] (0: none)."""
    mm = 1e3
    return {
        "hub_holes": screws.count if screws is not None else 0,
        "hub_hole_diameter_mm": screws.diameter_m * mm if screws is not None else 0.0,
        "hub_hole_circle_radius_mm": screws.circle_radius_m * mm if screws is not None else 0.0,
        "hub_screw_thread": screws.thread if screws is not None else "",
        "hub_dowels": dowels.count if dowels is not None else 0,
        "hub_dowel_diameter_mm": dowels.diameter_m * mm if dowels is not None else 0.0,
        "hub_dowel_circle_radius_mm": dowels.circle_radius_m * mm if dowels is not None else 0.0,
    }


def _dxf_arcs(arcs_mm):
    """DXF ARC / LINE parameters of an arc spline [mm]: ("LINE", start, end) or ("ARC", centre, r, a0, a1) [deg].

    A DXF ARC runs counter-clockwise from its start to its end angle; a
    concave arc (clockwise along the outline) is written from its end. The
    angles come from the tangent directions themselves (the radius to a
    point is the tangent turned by -90 deg on a convex arc, +90 deg on a
    concave one), so consecutive arcs share the angle of their joint exactly
    and the file keeps the outline tangent-continuous.
    """
    out = []
    centre, radius, end = arcs_mm.centre, arcs_mm.radius, arcs_mm.end
    for k in range(len(arcs_mm)):
        if arcs_mm.straight[k]:
            out.append(("LINE", tuple(arcs_mm.start[k]), tuple(end[k])))
            continue
        t0, t1 = arcs_mm.theta[k], arcs_mm.end_theta[k]
        if arcs_mm.curvature[k] > 0:
            a0, a1 = t0 - 0.5 * math.pi, t1 - 0.5 * math.pi
        else:
            a0, a1 = t1 + 0.5 * math.pi, t0 + 0.5 * math.pi
        out.append(("ARC", tuple(centre[k]), float(radius[k]), math.degrees(a0) % 360.0, math.degrees(a1) % 360.0))
    return out


def write_dxf(drawing, path):
    """Write ``drawing`` as a DXF (R2010, millimetres) and audit it.

    Layers: ``CUT`` (the cam outline as ARC entities, or one SPLINE for a
    spline outline; the bore as a CIRCLE or one closed LWPOLYLINE with the
    keyway; each screw hole a CIRCLE), ``MARK`` (engraving lines), ``TEXT`` (labels, not to be cut).
    Raises ``RuntimeError`` if ezdxf's audit finds errors.
    """
    import ezdxf  # lazy: heavy, only the DXF export needs it
    from ezdxf import units  # lazy: as above

    doc = ezdxf.new("R2010", setup=False)
    doc.units = units.MM
    doc.header["$MEASUREMENT"] = 1
    for name, color in LAYERS.items():
        doc.layers.add(name, color=color)
    msp = doc.modelspace()
    cut = {"layer": "CUT"}
    prof = drawing.profile
    if prof.kind == "arcs":
        for ent in _dxf_arcs(arcs_to_mm(prof.arcs)):
            if ent[0] == "LINE":
                msp.add_line(ent[1], ent[2], dxfattribs=cut)
            else:
                msp.add_arc(ent[1], ent[2], ent[3], ent[4], dxfattribs=cut)
    else:
        sp = prof.spline
        msp.add_open_spline([tuple(p) for p in sp.c * 1e3], degree=sp.k, knots=[float(t) for t in sp.t],
                            dxfattribs=cut)
    if drawing.hub_mm:
        msp.add_lwpolyline(drawing.hub_mm, format="xyb", close=True, dxfattribs=cut)
    else:
        msp.add_circle((0.0, 0.0), drawing.bore_radius_mm, dxfattribs=cut)
    for x, y, d in drawing.holes_mm:
        msp.add_circle((x, y), 0.5 * d, dxfattribs=cut)
    for x1, y1, x2, y2 in drawing.marks_mm:
        msp.add_line((x1, y1), (x2, y2), dxfattribs={"layer": "MARK"})
    for text, x, y, height, rot in drawing.labels:
        msp.add_text(text, height=height, rotation=rot, dxfattribs={"layer": "TEXT", "insert": (x, y)})
    auditor = doc.audit()
    if auditor.has_errors:
        raise RuntimeError(f"ezdxf audit found {len(auditor.errors)} errors in the cam drawing")
    doc.saveas(path)


def _svg_profile(drawing, f):
    """The SVG path data of the cam outline (y flipped): ``A`` arcs or ``C`` cubic Béziers, absolute."""
    prof = drawing.profile
    if prof.kind == "arcs":
        arcs = arcs_to_mm(prof.arcs)
        start = arcs.start
        nxt = np.roll(start, -1, axis=0)  # each arc ends exactly where the next begins
        parts = [f"M {f(start[0, 0])} {f(-start[0, 1])}"]
        for k in range(len(arcs)):
            x1, y1 = nxt[k]
            if arcs.straight[k]:
                parts.append(f"L {f(x1)} {f(-y1)}")
                continue
            sweep = abs(arcs.sweep[k])
            r = float(arcs.radius[k])
            # counter-clockwise in y-up coordinates is sweep-flag 0 once y is flipped
            parts.append(f"A {f(r)} {f(r)} 0 {1 if sweep > math.pi else 0} {0 if arcs.curvature[k] > 0 else 1} "
                         f"{f(x1)} {f(-y1)}")
        return " ".join(parts) + " Z"
    bez = spline_to_bezier(prof.spline) * 1e3
    parts = [f"M {f(bez[0, 0, 0])} {f(-bez[0, 0, 1])}"]
    for b in bez:
        parts.append("C " + " ".join(f"{f(x)} {f(-y)}" for x, y in b[1:]))
    return " ".join(parts) + " Z"


def write_svg(drawing, path):
    """Write ``drawing`` as SVG in millimetres (``width="..mm"``, viewBox in mm, y up as in the DXF).

    The cam outline is the path ``id="profile"`` (arcs, or cubic Béziers for a
    spline outline) with coordinates to :data:`balancecam.export_check.SVG_DECIMALS`
    decimals of a millimetre; the bore is ``id="bore"``, the screw holes ``id="hole1"``, ....
    """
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

    def fine(v):
        return f"{v:.{SVG_DECIMALS}f}"

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w:.3f}mm" height="{h:.3f}mm" '
           f'viewBox="{f(xmin)} {f(-ymax)} {f(w)} {f(h)}">']
    out.append('<g id="CUT" fill="none" stroke="#ff0000" stroke-width="0.1">')
    out.append(f'<path id="profile" d="{_svg_profile(drawing, fine)}"/>')
    if drawing.hub_mm:
        v = drawing.hub_mm
        parts = [f"M {fine(v[0][0])} {fine(-v[0][1])}"]
        for k in range(len(v)):
            x1, y1 = v[(k + 1) % len(v)][:2]
            bulge = v[k][2]
            if bulge == 0:
                parts.append(f"L {fine(x1)} {fine(-y1)}")
            else:
                sweep = 4.0 * math.atan(abs(bulge))
                chord = math.hypot(x1 - v[k][0], y1 - v[k][1])
                r = chord / (2.0 * math.sin(sweep / 2.0))
                large = 1 if sweep > math.pi else 0
                # counter-clockwise in y-up coordinates is sweep-flag 0 once y is flipped
                flag = 0 if bulge > 0 else 1
                parts.append(f"A {fine(r)} {fine(r)} 0 {large} {flag} {fine(x1)} {fine(-y1)}")
        out.append(f'<path id="bore" d="{" ".join(parts)} Z"/>')
    else:
        out.append(f'<circle id="bore" cx="0" cy="0" r="{fine(drawing.bore_radius_mm)}"/>')
    for i, (x, y, d) in enumerate(drawing.holes_mm):
        out.append(f'<circle id="hole{i + 1}" cx="{fine(x)}" cy="{fine(-y)}" r="{fine(0.5 * d)}"/>')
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
