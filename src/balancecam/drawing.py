"""The workshop drawing of a cam plate: ``cam.pdf`` and its twin ``cam_drawing.svg``.

The cut files (``cam.dxf``, ``cam.svg``) carry the outline a laser follows;
this module draws what a workshop and an inspector need next to them, on one
standard sheet:

* the plate at 1:1 (a smaller scale only when the plate does not fit A0) on
  the smallest ISO 216 A sheet, landscape, that holds it (A4 for a plate up
  to about 37 mm in radius, A3 up to about 80 mm, ...), frame to ISO 5457
  (20 mm filing margin left, 10 mm elsewhere);
* a side view with the plate thickness;
* the bore (diameter with its fit), the DIN 6885-1 keyway (width with its
  tolerance class, depth as d + t2), the largest and smallest surface radii
  and where they are, the smallest convex and concave radii of curvature of
  the cam surface (the roller follows them; a concave radius must exceed the
  roller radius);
* the 0° mark (crank 0 = TDC at the start of intake) and the direction of
  rotation seen from the drawn face;
* general tolerances (ISO 2768-mK) and the profile tolerance of the cam
  track to datum A (the bore);
* the manufacturing process the design needs, its profile tolerance and the
  track's finish (Ra), and a process note, in the title block and the notes
  (the caller fills them from the manufacturing-process table; without them
  the drawing says "to be specified" and the default profile tolerance and
  Ra 1.6 µm);
* a title block after ISO 7200: part, material and hardness, thickness,
  scale, sheet, date, balancecam version, source problem, and empty fields for
  the signatures.

Why matplotlib: it is already a dependency (every plot of balancecam uses
it), its PDF and SVG backends write vector output with exact physical sizes
(a figure of W × H inches with data limits in millimetres gives 1 data unit =
1 mm on paper), and it embeds the fonts. The CAD libraries considered do
less for this job: ezdxf writes the DXF (and does so here) but renders to PDF
only through matplotlib itself; no maintained Python library produces
ISO-style dimensioned drawings directly.

References
----------
ISO 216:2007 (sheet sizes); ISO 5457:1999 (frames); ISO 7200:2004 (title
blocks); ISO 2768-1/-2:1989 (general tolerances); ISO 1101:2017 (profile
tolerance); DIN 6885-1:1968 (parallel keys and keyways); ISO 286-2:2010 (H7).
"""

from __future__ import annotations

import datetime as _dt
import math
import textwrap
from pathlib import Path

import numpy as np

from . import __version__, cam
from .elements.contact import CAM_MATERIALS
from .errors import ExportCheckError, UserError

#: ISO 216 A sheets, landscape (width, height) [mm].
SHEETS = (("A4", 297.0, 210.0), ("A3", 420.0, 297.0), ("A2", 594.0, 420.0), ("A1", 841.0, 594.0),
          ("A0", 1189.0, 841.0))
#: Preferred reduction scales when a plate does not fit A0 at 1:1 (ISO 5455).
SCALES = (1.0, 2.0, 5.0, 10.0)
#: Default profile tolerance of the cam track [mm] (ISO 1101 surface profile, to datum A = bore).
#: A lift error δ changes the spring force by k δ and the pressure angle by about δ'/R; 0.05 mm is
#: what laser cutting followed by grinding or wire EDM holds, and 5 × the outline's own 0.01 mm.
PROFILE_TOLERANCE_MM = 0.05
GENERAL_TOLERANCE = "ISO 2768-mK"
#: Default finish of the cam track, Ra [m] (fine grinding or wire EDM finish cuts reach it; a
#: laser-cut edge alone does not), when no process gives one.
DEFAULT_FINISH_RA_M = 1.6e-6
TITLE_BLOCK_MM = (180.0, 48.0)
_MARGIN_LEFT, _MARGIN = 20.0, 10.0
_ROOM = 24.0  # room above and below the plate for the dimensions [mm]
_LEFT, _RIGHT = 44.0, 36.0  # room left and right of the plate for the leader texts [mm]
_TABLE_W = 82.0  # width of the cam data table [mm]
_PT = 72.0 / 25.4  # points per millimetre


def choose_sheet(outer_radius_mm: float, thickness_mm: float = 10.0):
    """The smallest A sheet (landscape) and scale that hold the plate, its side view and dimensions.

    Parameters
    ----------
    outer_radius_mm : float
        Largest cam-surface radius [mm].
    thickness_mm : float
        Plate thickness [mm] (the side view's width).

    Returns
    -------
    (name, width_mm, height_mm, scale_denominator)
    """
    for scale in SCALES:
        r = outer_radius_mm / scale
        need_w = _LEFT + 2.0 * r + _RIGHT + thickness_mm / scale + 12.0 + _TABLE_W
        need_h = 2.0 * (r + _ROOM)
        for name, w, h in SHEETS:
            avail_w = w - _MARGIN_LEFT - _MARGIN
            avail_h = h - 2.0 * _MARGIN - TITLE_BLOCK_MM[1] - 3.0
            if need_w <= avail_w and need_h <= avail_h:
                return name, w, h, scale
    raise UserError(f"cam plate of radius {outer_radius_mm:.0f} mm does not fit an A0 sheet at 1:{SCALES[-1]:g}")


def _hub_points(bore_radius, keyway_width, keyway_depth, angle_rad, n=240):
    """Bore + keyway as one closed polyline [mm]."""
    if keyway_width <= 0 or keyway_depth <= 0:
        t = np.linspace(0.0, 2.0 * math.pi, n)
        return np.column_stack([bore_radius * np.cos(t), bore_radius * np.sin(t)])
    hw = 0.5 * keyway_width
    alpha = math.asin(hw / bore_radius)
    t = np.linspace(alpha, 2.0 * math.pi - alpha, n)
    arc = np.column_stack([bore_radius * np.cos(t), bore_radius * np.sin(t)])
    x0 = math.sqrt(bore_radius ** 2 - hw ** 2)
    xt = bore_radius + keyway_depth
    key = np.array([[x0, -hw], [xt, -hw], [xt, hw], [x0, hw]])
    pts = np.vstack([arc, key])
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return pts @ np.array([[c, s], [-s, c]])


def cam_features(lift, base_radius, roller_radius, offset=0.0, n=7200):
    """Where the drawing's dimensions go: extreme radii and curvature radii of the cam surface.

    Parameters
    ----------
    lift : callable
        ``lift(phi) -> (s, s1, s2, ...)`` [m, m/rad, m/rad²].
    base_radius : float
        Pitch radius at zero lift R0 [m].
    roller_radius, offset : float
        [m].
    n : int
        Samples per cam turn.

    Returns
    -------
    dict
        ``max``/``min`` surface radius and ``convex``/``concave`` (``None``
        when the cam has no concave part) smallest curvature radius, each as
        ``(value_mm, x_mm, y_mm)`` in the cam frame of ``cam.dxf``.
    """
    phi = 2.0 * math.pi * np.arange(n) / n
    s, s1, s2 = (np.asarray(v, dtype=float) for v in lift(phi)[:3])
    x, y = cam.cam_surface(phi, s, s1, base_radius, roller_radius, offset)
    r = np.hypot(x, y)
    with np.errstate(divide="ignore", invalid="ignore"):
        rho = cam.surface_curvature_radius(s, s1, s2, base_radius, roller_radius, offset)
    out = {}
    for key, i in (("max", int(np.argmax(r))), ("min", int(np.argmin(r)))):
        out[key] = (float(r[i] * 1e3), float(x[i] * 1e3), float(y[i] * 1e3))
    convex = np.isfinite(rho) & (rho > 0)
    concave = np.isfinite(rho) & (rho < 0)
    out["convex"] = None
    out["concave"] = None
    if convex.any():
        i = int(np.flatnonzero(convex)[np.argmin(rho[convex])])
        out["convex"] = (float(rho[i] * 1e3), float(x[i] * 1e3), float(y[i] * 1e3))
    if concave.any():
        i = int(np.flatnonzero(concave)[np.argmin(-rho[concave])])
        out["concave"] = (float(-rho[i] * 1e3), float(x[i] * 1e3), float(y[i] * 1e3))
    return out


def _outline_text(drawing):
    """What the cut outline is made of, e.g. "88 arcs, G1" or "cubic spline, 35 poles"."""
    info = drawing.info
    if info.get("outline") == "spline":
        return f"cubic spline, {info.get('spline_control_points')} poles"
    if info.get("outline") == "arcs":
        return f"{info.get('arcs')} arcs, G1"
    return "as cut"


def plate_description(material_key):
    """``(name, hardness)`` of a plate material key of :data:`balancecam.elements.contact.CAM_MATERIALS`."""
    m = CAM_MATERIALS.get(str(material_key)) if material_key else None
    if m is None:
        return (str(material_key) if material_key else "to be specified"), "to be specified"
    return m.name, m.hardness


def write_workshop_drawing(out_dir, drawing, lift, base_radius, roller_radius, offset=0.0, gear_ratio=2.0, *,
                           part="balancecam cam plate", plate_material=None, plate_thickness_m=None,
                           source=None, profile_tolerance_mm=PROFILE_TOLERANCE_MM, date=None,
                           stem="cam", svg_name="cam_drawing.svg", process: str | None = None,
                           process_note: str | None = None, finish_ra_m: float | None = None,
                           track_chamfer_m: float | None = None):
    """Write the workshop drawing ``cam.pdf`` and ``cam_drawing.svg`` of one cam plate.

    Parameters
    ----------
    out_dir : path
        Existing folder.
    drawing : balancecam.export_writers.CamDrawing
        Outline, hub and marks as cut (:func:`balancecam.export_writers.cam_drawing`).
    lift : callable
        Lift law ``lift(phi) -> (s, s1, s2, ...)`` [m, m/rad, m/rad²].
    base_radius : float
        Pitch radius at zero lift R0 (prime circle) [m].
    roller_radius, offset : float
        [m].
    gear_ratio : float
        Crank turns per cam turn [-].
    part : str
        Part name for the title block.
    plate_material : str, optional
        Key of :data:`balancecam.elements.contact.CAM_MATERIALS` (name and
        hardness go to the title block).
    plate_thickness_m : float, optional
        Plate thickness [m]; "to be specified" when missing.
    track_chamfer_m : float, optional
        The chamfer on each edge of the cam track that the contact line
        assumes (``mechanism.cam.plate_chamfer_m``; 0 = sharp, deburred only)
        [m]; when missing, every edge is broken by the general 0.2 mm.
    source : str, optional
        The problem file (or lift table) the cam comes from.
    profile_tolerance_mm : float
        Surface profile tolerance of the cam track to datum A [mm].
    date : datetime.date, optional
        Drawing date (default today).
    process : str, optional
        The manufacturing process the design needs (e.g. "wire EDM"), for
        the title block and note 5; "to be specified" when missing.
    process_note : str, optional
        Free text after the process in note 5 (e.g. the finishing pass).
    finish_ra_m : float, optional
        Arithmetic mean roughness Ra of the cam track [m] (note 3 and the
        title block); default :data:`DEFAULT_FINISH_RA_M`.

    Returns
    -------
    dict
        ``files`` written, ``sheet``, ``scale`` (denominator), the
        dimensioned values [mm], ``profile_tolerance_mm``, ``process`` and
        ``finish_ra_um`` as printed.
    """
    out = Path(out_dir)
    process_text, ra_um = _process_and_finish(process, process_note, finish_ra_m)
    feat = cam_features(lift, base_radius, roller_radius, offset)
    t_mm = None if plate_thickness_m is None else float(plate_thickness_m) * 1e3
    r_out = feat["max"][0]
    sheet, W, H, scale = choose_sheet(r_out, t_mm or 10.0)
    k = 1.0 / scale  # paper mm per part mm
    date = date or _dt.date.today()
    mat_name, hardness = plate_description(plate_material)
    bore_d = 2.0 * drawing.bore_radius_mm
    kw, kd = drawing.info.get("keyway_width_mm", 0.0), drawing.info.get("keyway_depth_mm", 0.0)
    key_angle = math.radians(drawing.info.get("keyway_angle_deg", 0.0))

    fig, ax, (fx0, fy0, fx1, fy1), (tx0, ty0, tw, th), sh = _sheet_layout(W, H, k, r_out, t_mm)

    _plate_view(sh, drawing, kw, kd, key_angle)
    _plate_leaders(sh, feat, drawing, bore_d, kw, kd, key_angle)
    _hole_circles(sh, drawing, key_angle)
    _rotation_marks(sh)
    _side_view(sh, drawing, t_mm)
    _cam_data_table(ax, (fx1, fy1), feat, drawing, base_radius, roller_radius, offset, gear_ratio)
    thick_text = f"{t_mm:g} mm" if t_mm is not None else "to be specified"
    lines = _notes(ax, (fx0, fy0, tx0, th), drawing, profile_tolerance_mm, ra_um, track_chamfer_m, process_text,
                   process_note)
    _title_block(ax, (tx0, ty0, tw, th), _title_rows(part, mat_name, thick_text, hardness, profile_tolerance_mm,
                                                     process_text, ra_um, scale, sheet, date, source))

    meta = {"Title": part, "Creator": f"balancecam {__version__}", "Subject": f"cam plate, sheet {sheet}, 1:{scale:g}"}
    files = _save(fig, out / f"{stem}.pdf", out / svg_name, meta)
    return {"files": files, "sheet": sheet, "scale": scale,
            "dimensions_mm": _dimensions(feat, drawing, bore_d, kw, kd, t_mm),
            "profile_tolerance_mm": profile_tolerance_mm, "general_tolerance": GENERAL_TOLERANCE,
            "process": process_text, "process_note": process_note, "finish_ra_um": ra_um, "notes": lines}


def _sheet_layout(W, H, k, r_out, t_mm):
    """The sheet's figure and axes (paper mm) with its frame drawn (ISO 5457), and where things go.

    Returns ``fig, ax``, the frame's corners ``(x0, y0, x1, y1)``, the title block's ``(x0, y0, width,
    height)`` (ISO 7200, bottom right) and the :class:`_Sheet` of the plate's view, centred in the area
    above the title block and left of the cam data table, for a plate of outer radius ``r_out`` [mm]
    drawn at ``k`` paper mm per mm, its side view ``t_mm`` thick.
    """
    import matplotlib  # lazy: heavy, only plotting needs it

    matplotlib.use("Agg")
    from matplotlib.figure import Figure  # lazy: heavy, only plotting needs it
    from matplotlib.patches import Rectangle  # lazy: heavy, only plotting needs it

    fig = Figure(figsize=(W / 25.4, H / 25.4))
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.set_xlim(0.0, W)
    ax.set_ylim(0.0, H)
    ax.set_axis_off()
    # frame (ISO 5457) and title block (ISO 7200)
    fx0, fy0, fx1, fy1 = _MARGIN_LEFT, _MARGIN, W - _MARGIN, H - _MARGIN
    ax.add_patch(Rectangle((fx0, fy0), fx1 - fx0, fy1 - fy0, fill=False, lw=0.7 * _PT))
    tw, th = TITLE_BLOCK_MM
    tx0, ty0 = fx1 - tw, fy0
    # the plate's centre: the area above the title block, left of the cam data table
    side_w = (t_mm or 10.0) * k
    area_x0, area_x1 = fx0, fx1 - _TABLE_W
    area_y0, area_y1 = fy0 + th + 3.0, fy1
    view_w = _LEFT + 2.0 * r_out * k + _RIGHT + side_w
    cx = area_x0 + 0.5 * (area_x1 - area_x0 - view_w) + _LEFT + r_out * k
    cy = 0.5 * (area_y0 + area_y1)
    sh = _Sheet(ax, k, cx, cy, r_out)
    return fig, ax, (fx0, fy0, fx1, fy1), (tx0, ty0, tw, th), sh


def _process_and_finish(process, process_note, finish_ra_m) -> tuple[str, float]:
    """The process as printed ("to be specified" when missing) and the track's Ra [µm]; bad values raise."""
    if process is not None and not isinstance(process, str):
        raise UserError(f"process: {process!r} is not text")
    if process_note is not None and not isinstance(process_note, str):
        raise UserError(f"process_note: {process_note!r} is not text")
    ra_m = DEFAULT_FINISH_RA_M if finish_ra_m is None else float(finish_ra_m)
    if not (math.isfinite(ra_m) and 0 < ra_m < 1e-4):
        raise UserError(f"finish_ra_m: {finish_ra_m!r} must be a roughness Ra in metres, 0 < Ra < 1e-4")
    return (process.strip() if process and process.strip() else "to be specified"), ra_m * 1e6


def _title_rows(part, mat_name, thick_text, hardness, profile_tolerance_mm, process_text, ra_um, scale, sheet, date,
                source) -> list:
    """The title block's rows (ISO 7200 fields): (label, text, width [mm]) each."""
    return [
        [("title", part, 180.0)],
        [("material", mat_name, 135.0), ("thickness", thick_text, 45.0)],
        [("hardness", hardness, 60.0), ("general tolerances", GENERAL_TOLERANCE, 60.0),
         ("profile tolerance", f"{profile_tolerance_mm:g} mm to A", 60.0)],
        [("process", process_text if len(process_text) <= 48 else process_text[:47] + "…", 120.0),
         ("track finish", f"Ra {ra_um:g} µm", 60.0)],
        [("scale", f"1:{scale:g}", 25.0), ("sheet", f"{sheet} landscape", 30.0), ("date", date.isoformat(), 30.0),
         ("drawn", f"balancecam {__version__}", 40.0), ("checked", "", 27.5), ("approved", "", 27.5)],
        [("source problem", _source_name(source), 180.0)],
    ]


def _save(fig, pdf, svg, meta) -> list[str]:
    """Write the sheet as PDF (TrueType text) and SVG (text as paths) and read the PDF back; the names written."""
    import matplotlib  # lazy: heavy, only plotting needs it
    from matplotlib.backends.backend_pdf import PdfPages  # lazy: heavy, only plotting needs it

    with matplotlib.rc_context({"pdf.fonttype": 42, "svg.fonttype": "path"}):
        with PdfPages(pdf, metadata=meta) as pp:
            pp.savefig(fig)
        fig.savefig(svg, format="svg")
    verify_pdf(pdf)
    return [pdf.name, svg.name]


def _dimensions(feat, drawing, bore_d, kw, kd, t_mm) -> dict:
    """The dimensioned values as drawn [mm] (None where the plate has no such feature)."""
    return {"max_radius": feat["max"][0], "min_radius": feat["min"][0], "bore": bore_d,
            "keyway_width": kw, "keyway_depth": kd, "thickness": t_mm,
            "hub_holes": int(drawing.info.get("hub_holes", len(drawing.holes_mm))),
            "hub_dowels": int(drawing.info.get("hub_dowels", 0)),
            "hub_hole_diameter": drawing.holes_mm[0][2] if drawing.holes_mm else None,
            "hub_hole_circle_diameter": (2.0 * drawing.info["hub_hole_circle_radius_mm"]
                                         if drawing.holes_mm else None),
            "min_convex_curvature_radius": None if feat["convex"] is None else feat["convex"][0],
            "min_concave_curvature_radius": None if feat["concave"] is None else feat["concave"][0]}


_THICK, _THIN = 0.5 * _PT, 0.25 * _PT   # line widths of the drawing [pt]: visible outlines, thin lines
_CHAIN = (0, (12, 3, 2, 3))              # the thin chain line of centre lines and pitch circles
_ARROW = dict(lw=_THIN, color="k", shrinkA=0, shrinkB=0, mutation_scale=7)


def _fs(h_mm):
    """Font size [pt] of an em of ``h_mm`` (cap height about 0.7 h)."""
    return h_mm * _PT


class _Sheet:
    """The drawing's axes (sheet millimetres) and the plate's view on it: scale ``k`` (paper mm per part mm),
    centre (cx, cy), largest radius ``r_out`` [part mm], and the leader angles used so far."""

    def __init__(self, ax, k, cx, cy, r_out):
        self.ax, self.k, self.cx, self.cy, self.r_out = ax, k, cx, cy, r_out
        self.used = []

    def P(self, x, y):
        """Part mm (cam frame) -> sheet mm."""
        return (self.cx + self.k * x, self.cy + self.k * y)

    def leader(self, xy_part, text, angle_deg, radial_from_centre=False):
        """A leader from a point of the part to a short text outside the plate."""
        ax, cx, cy = self.ax, self.cx, self.cy
        a = math.radians(angle_deg)
        px, py = self.P(*xy_part)
        if radial_from_centre:
            ax.annotate("", xy=(px, py), xytext=(cx, cy), arrowprops=dict(arrowstyle="-|>", **_ARROW))
        rad = self.r_out * self.k + 8.0
        ex, ey = cx + rad * math.cos(a), cy + rad * math.sin(a)
        right = math.cos(a) >= 0
        shelf = 3.0 if right else -3.0
        ax.annotate("", xy=(px, py), xytext=(ex, ey), arrowprops=dict(arrowstyle="-|>", **_ARROW))
        ax.plot([ex, ex + shelf], [ey, ey], color="k", lw=_THIN)
        ax.text(ex + shelf + (0.8 if right else -0.8), ey, text, fontsize=_fs(3.5), ha="left" if right else "right",
                va="center")

    def free_angle(self, a):
        """A leader angle at least 28° from those used (and from the 0° mark and the rotation arrow)."""
        for step in (0, 28, -28, 56, -56, 84, -84, 112, -112, 140, -140, 168):
            b = a + step
            if all(abs(math.remainder(b - u, 360.0)) >= 28.0 for u in self.used + [0.0, 90.0]):
                self.used.append(b)
                return b
        self.used.append(a)
        return a


def _polar_deg(x, y):
    return math.degrees(math.atan2(y, x))


def _plate_view(sh, drawing, kw, kd, key_angle):
    """Centre lines (thin chain), the outline (thick), bore and keyway (thick) and the 0° mark."""
    ax, k, cx, cy = sh.ax, sh.k, sh.cx, sh.cy
    ext = sh.r_out * k + 5.0
    for dx, dy in ((1, 0), (0, 1)):
        ax.plot([cx - dx * ext, cx + dx * ext], [cy - dy * ext, cy + dy * ext], color="k", lw=_THIN, ls=_CHAIN)
    o = np.vstack([drawing.outline_mm, drawing.outline_mm[:1]])
    ax.plot(cx + k * o[:, 0], cy + k * o[:, 1], color="k", lw=_THICK)
    hub = _hub_points(drawing.bore_radius_mm, kw, kd, key_angle)
    hub = np.vstack([hub, hub[:1]])
    ax.plot(cx + k * hub[:, 0], cy + k * hub[:, 1], color="k", lw=_THICK)
    for x1, y1, x2, y2 in drawing.marks_mm:
        ax.plot([cx + k * x1, cx + k * x2], [cy + k * y1, cy + k * y2], color="k", lw=0.35 * _PT)


def _plate_leaders(sh, feat, drawing, bore_d, kw, kd, key_angle):
    """The largest and smallest radius, the least curvature radii, the bore (datum A) and the keyway."""
    ax = sh.ax
    rmax, rmin = feat["max"], feat["min"]
    sh.leader(rmax[1:], f"R{rmax[0]:.2f} max", sh.free_angle(_polar_deg(*rmax[1:])), radial_from_centre=True)
    sh.leader(rmin[1:], f"R{rmin[0]:.2f} min", sh.free_angle(_polar_deg(*rmin[1:])), radial_from_centre=True)
    if feat["convex"] is not None:
        v, x, y = feat["convex"]
        sh.leader((x, y), f"ρ {v:.2f} min convex", sh.free_angle(_polar_deg(x, y)))
    if feat["concave"] is not None:
        v, x, y = feat["concave"]
        sh.leader((x, y), f"ρ {v:.2f} min concave", sh.free_angle(_polar_deg(x, y)))
    # bore (diameter through the centre) and keyway
    b_ang = sh.free_angle(225.0)
    bx, by = drawing.bore_radius_mm * math.cos(math.radians(b_ang)), drawing.bore_radius_mm * math.sin(math.radians(b_ang))
    ax.annotate("", xy=sh.P(bx, by), xytext=sh.P(-bx, -by), arrowprops=dict(arrowstyle="<|-|>", **_ARROW))
    sh.leader((bx, by), f"Ø{bore_d:.2f} H7", b_ang)
    ax.text(*sh.P(-bx * 0.5 - 1.0, -by * 0.5 + 1.0), "A", fontsize=_fs(3.5), ha="center", va="center",
            bbox=dict(boxstyle="square,pad=0.15", fc="white", ec="k", lw=_THIN))
    if kw > 0 and kd > 0:
        kx = (drawing.bore_radius_mm + kd) * math.cos(key_angle + 0.25 * kw / drawing.bore_radius_mm)
        ky = (drawing.bore_radius_mm + kd) * math.sin(key_angle + 0.25 * kw / drawing.bore_radius_mm)
        sh.leader((kx, ky), f"keyway {kw:g} JS9\n× {bore_d + kd:.2f} +0.1", sh.free_angle(math.degrees(key_angle) - 40.0))


def _hole_circles(sh, drawing, key_angle):
    """The hub screws' clearance holes: circles with centre marks on a chain-line bolt circle, one callout;
    and the dowels' reamed holes after them, with their own callout."""
    ax, k, cx, cy = sh.ax, sh.k, sh.cx, sh.cy
    n_screw = int(drawing.info.get("hub_holes", len(drawing.holes_mm)))
    groups = [(drawing.holes_mm[:n_screw], drawing.info.get("hub_hole_circle_radius_mm", 0.0),
               "THRU ({})".format(drawing.info.get("hub_screw_thread") or "screw")),
              (drawing.holes_mm[n_screw:], drawing.info.get("hub_dowel_circle_radius_mm", 0.0),
               "H7 THRU (hardened dowel, m6)")]
    t = np.linspace(0.0, 2.0 * math.pi, 181)
    for holes, rc, what in groups:
        if not holes:
            continue
        ax.plot(cx + k * rc * np.cos(t), cy + k * rc * np.sin(t), color="k", lw=_THIN, ls=_CHAIN)
        for x, y, d in holes:
            ax.plot(cx + k * (x + 0.5 * d * np.cos(t)), cy + k * (y + 0.5 * d * np.sin(t)), color="k", lw=_THICK)
            for ux, uy in ((1.0, 0.0), (0.0, 1.0)):
                ax.plot([cx + k * (x - 0.7 * d * ux), cx + k * (x + 0.7 * d * ux)],
                        [cy + k * (y - 0.7 * d * uy), cy + k * (y + 0.7 * d * uy)], color="k", lw=_THIN)
        x, y, d = holes[0]
        a = math.atan2(y, x)
        sh.leader((x + 0.5 * d * math.cos(a), y + 0.5 * d * math.sin(a)),
                  f"{len(holes)}× Ø{d:g} {what}\nEQ SP, PCD Ø{2.0 * rc:g}\n"
                  f"{math.degrees(a - key_angle):g}° from keyway", sh.free_angle(math.degrees(a)))


def _rotation_marks(sh):
    """The 0° mark's label and the rotation arrow."""
    from matplotlib.patches import FancyArrowPatch  # lazy: heavy, only plotting needs it

    ax, k, cx, cy, r_out = sh.ax, sh.k, sh.cx, sh.cy, sh.r_out
    mx, my = sh.P(r_out + 1.0 / k, 0.0)
    ax.text(mx + 0.5, my + 0.8, "0°", fontsize=_fs(3.5), ha="left", va="bottom", fontweight="bold")
    rr = r_out * k + 5.0
    a0, a1 = math.radians(120.0), math.radians(100.0)
    ax.add_patch(FancyArrowPatch((cx + rr * math.cos(a0), cy + rr * math.sin(a0)),
                                 (cx + rr * math.cos(a1), cy + rr * math.sin(a1)),
                                 connectionstyle="arc3,rad=-0.1", arrowstyle="-|>", mutation_scale=10, lw=_THICK,
                                 color="k"))
    ax.text(cx + rr * math.cos(a0) - 1.0, cy + rr * math.sin(a0) + 1.0, "CW", fontsize=_fs(3.5), ha="right",
            va="bottom", fontweight="bold")


def _side_view(sh, drawing, t_mm):
    """The side view with the plate's thickness (none when the thickness is not given)."""
    from matplotlib.patches import Rectangle  # lazy: heavy, only plotting needs it

    if t_mm is None:
        return
    ax, k, cy = sh.ax, sh.k, sh.cy
    ys = k * drawing.outline_mm[:, 1]
    sx0 = sh.cx + sh.r_out * k + _RIGHT
    ax.add_patch(Rectangle((sx0, cy + ys.min()), t_mm * k, ys.max() - ys.min(), fill=False, lw=_THICK))
    hidden = [-drawing.bore_radius_mm, drawing.bore_radius_mm]
    hidden += [y + sgn * 0.5 * d for _, y, d in drawing.holes_mm for sgn in (-1.0, 1.0)]
    for yy in sorted(set(round(v, 6) for v in hidden)):
        ax.plot([sx0, sx0 + t_mm * k], [cy + k * yy] * 2, color="k", lw=_THIN, ls=(0, (3, 1.5)))
    ax.plot([sx0 - 4.0, sx0 + t_mm * k + 4.0], [cy, cy], color="k", lw=_THIN, ls=_CHAIN)
    dy = cy + ys.max() + 6.0
    ax.annotate("", xy=(sx0, dy), xytext=(sx0 + t_mm * k, dy), arrowprops=dict(arrowstyle="<|-|>", **_ARROW))
    for xx in (sx0, sx0 + t_mm * k):
        ax.plot([xx, xx], [cy + ys.max() + 1.0, dy + 2.0], color="k", lw=_THIN)
    ax.text(sx0 + 0.5 * t_mm * k, dy + 1.2, f"{t_mm:g}", fontsize=_fs(3.5), ha="center", va="bottom")


def _cam_data_table(ax, corner, feat, drawing, base_radius, roller_radius, offset, gear_ratio):
    """The cam data table, in the right column above the title block (``corner``: the frame's top right)."""
    from matplotlib.patches import Rectangle  # lazy: heavy, only plotting needs it

    rmax, rmin = feat["max"], feat["min"]
    crank_of = lambda x, y: (_polar_deg(x, y) % 360.0) * gear_ratio  # noqa: E731
    conv = "none" if feat["convex"] is None else f"{feat['convex'][0]:.2f}"
    conc = "none (no concave part)" if feat["concave"] is None else f"{feat['concave'][0]:.2f}"
    data = [
        ("CAM DATA", ""),
        ("0° mark", "crank 0 = TDC, start of intake"),
        ("rotation (this face)", "clockwise"),
        ("gear ratio", f"{gear_ratio:g}:1 (crank : cam)"),
        ("follower", "translating roller" + (f", offset {offset * 1e3:.2f}" if offset else ", radial")),
        ("roller radius", f"{roller_radius * 1e3:.2f}"),
        ("prime circle R0", f"{base_radius * 1e3:.2f} (pitch radius, lift 0)"),
        ("base circle Rb", f"{rmin[0]:.2f} at crank {crank_of(*rmin[1:]):.1f}°"),
        ("largest radius", f"{rmax[0]:.2f} at crank {crank_of(*rmax[1:]):.1f}°"),
        ("min convex ρ", conv),
        ("min concave ρ", conc),
        ("outline (cam.dxf)", _outline_text(drawing)),
        ("lift table", "profile.csv (1° steps)"),
    ]
    dx0, dy1 = corner[0] - _TABLE_W, corner[1]
    rh_d = 5.0
    for i, (a_, b_) in enumerate(data):
        y = dy1 - (i + 1) * rh_d
        ax.add_patch(Rectangle((dx0, y), _TABLE_W, rh_d, fill=False, lw=_THIN))
        if i == 0:
            ax.text(dx0 + 1.5, y + 0.5 * rh_d, a_, fontsize=_fs(3.5), ha="left", va="center", fontweight="bold")
            continue
        ax.plot([dx0 + 30.0] * 2, [y, y + rh_d], color="k", lw=_THIN)
        ax.text(dx0 + 1.5, y + 0.5 * rh_d, a_, fontsize=_fs(2.8), ha="left", va="center")
        ax.text(dx0 + 31.5, y + 0.5 * rh_d, b_, fontsize=_fs(2.8), ha="left", va="center")


def _notes(ax, box, drawing, profile_tolerance_mm, ra_um, track_chamfer_m, process_text, process_note) -> list:
    """The notes, left of the title block (``box``: frame left, frame bottom, title block left and height),
    wrapped to its width and spaced to its height; returns the lines as printed."""
    fx0, fy0, tx0, th = box
    note5 = f"Process: {process_text}." + (f" {process_note.strip()}" if process_note and process_note.strip() else "")
    notes = [
        f"Dimensions in mm. General tolerances {GENERAL_TOLERANCE}.",
        f"Cam track: profile {profile_tolerance_mm:g} to A (ISO 1101); contour = cam.dxf layer CUT "
        f"({_outline_text(drawing)}, within {drawing.deviation_mm:.3f}).",
        f"Track square to the face within 0.02; track Ra {ra_um:g} µm.",
        _edge_note(track_chamfer_m) + " Engrave 0° mark (cam.dxf layer MARK), 0.2 deep.",
        note5,
    ]
    nx, ny = fx0 + 3.0, fy0 + th - 3.0
    width_chars = max(30, int((tx0 - nx - 2.0) / 1.75))
    lines = ["NOTES"]
    for i, note in enumerate(notes):
        wrapped = textwrap.wrap(f"{i + 1}. {note}", width=width_chars, subsequent_indent="   ")
        lines += wrapped
    spacing = min(4.9, (th - 8.5) / max(1, len(lines) - 1))
    size = min(3.0, 0.62 * spacing)
    for i, line in enumerate(lines):
        ax.text(nx, ny - i * spacing, line, fontsize=_fs(size), ha="left", va="top",
                fontweight="bold" if i == 0 else "normal")
    return lines


def _source_name(source) -> str:
    """The problem file as the user names it: its name (a drawing travels; the absolute path is the writer's
    machine), at most 70 characters."""
    src = Path(str(source)).name if source else "n/a"
    return "…" + src[-69:] if len(src) > 70 else src


def _title_block(ax, box, rows):
    """The title block grid at ``box`` (left, bottom, width, height): ``rows`` of (label, value, width [mm])."""
    from matplotlib.patches import Rectangle  # lazy: heavy, only plotting needs it

    tx0, ty0, tw, th = box
    ax.add_patch(Rectangle((tx0, ty0), tw, th, fill=False, lw=0.7 * _PT))
    rh = th / len(rows)
    for j, row in enumerate(rows):
        y1 = ty0 + th - j * rh
        x = tx0
        for label, value, width in row:
            ax.add_patch(Rectangle((x, y1 - rh), width, rh, fill=False, lw=_THIN))
            ax.text(x + 1.2, y1 - 0.8, label, fontsize=_fs(2.0), ha="left", va="top", color="0.3")
            ax.text(x + 1.2, y1 - rh + 1.3, value, fontsize=_fs(4.2 if j == 0 else 3.2), ha="left", va="bottom",
                    fontweight="bold" if j == 0 else "normal")
            x += width


EDGE_BREAK_MM = 0.2
"""The general edge break of the drawing [mm] (the edges off the cam track)."""


def _edge_note(track_chamfer_m):
    """The edge-break note: the track's edges as the contact line assumes them (a chamfer there shortens the
    line the Hertz check counts), the others broken by :data:`EDGE_BREAK_MM`."""
    if track_chamfer_m is None:
        return f"Break edges {EDGE_BREAK_MM:g} × 45°."
    c = float(track_chamfer_m) * 1e3
    if c <= 0.0:
        return (f"Cam track edges sharp, deburred only (the contact line counts the full thickness); "
                f"other edges break {EDGE_BREAK_MM:g} × 45°.")
    return (f"Chamfer the cam track's edges {c:g} × 45° (as the contact line counts them); "
            f"other edges break {EDGE_BREAK_MM:g} × 45°.")


def verify_pdf(path):
    """A written PDF reads back as one: ``%PDF-`` header, ``%%EOF`` trailer, one page."""

    data = Path(path).read_bytes()
    if not data.startswith(b"%PDF-") or b"%%EOF" not in data[-1024:]:
        raise ExportCheckError(f"{Path(path).name}: not a complete PDF file")
    if data.count(b"/Type /Page\n") + data.count(b"/Type /Page ") + data.count(b"/Type /Page>") < 1:
        raise ExportCheckError(f"{Path(path).name}: no page")
