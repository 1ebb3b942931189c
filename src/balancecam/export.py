"""Export a cam and its spring for manufacture: DXF and SVG for cutting, a STEP solid, CSV point list, spring order text.

All drawing output is in millimetres, in the cam's own frame (see
:mod:`balancecam.cam`): polar angle 0 is where the follower axis sits when the
crank is at 0 (TDC at the start of intake), and seen from the drawn face the cam
turns clockwise.

Outline
-------
The cam outline is a tangent-continuous chain of circular arcs (biarcs,
:func:`balancecam.export_outline.arc_outline`; DXF ``ARC`` entities, SVG ``A``
commands, STEP circles), or, where the shop asks for one (``outline="spline"``),
one C2 cubic B-spline (DXF ``SPLINE``, SVG cubic Béziers, STEP B-spline), never
chords: a roller rolls round every vertex of a polyline on its own radius,
which on gx120_optimal gave acceleration spikes of 3.5 km/s² against the
design's 0.92 km/s² at 3600 rpm. The outline lies within ``min(tolerance,
profile tolerance / 10)`` of the true surface (the roller-offset curve of the
periodic C2 lift law), measured both ways on a fine grid
(:attr:`CamDrawing.deviation_mm`).

Checks
------
Every file written is read back by an independent reader and its outline
rolled by the roller (:mod:`balancecam.export_check`): the follower
acceleration it gives at every cam angle must stay within 10 % of the design's
peak, and the STEP solid's volume must equal the plate's to 0.5 %
(:mod:`balancecam.export_step`). A failed check raises
:class:`balancecam.errors.ExportCheckError`; :func:`export_cam` writes its cut
files into a staging folder and moves them in only when all pass.
"""

from __future__ import annotations

import math
import os
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from . import cam
from .cam.biarc import ArcSpline
from .drawing import write_workshop_drawing
from .errors import UserError
from .export_check import CHECK_SPEED_RPM, verify_csv, verify_dxf, verify_svg
from .export_outline import ACCEL_BAND, OUTLINE_KINDS, Outline, adaptive_outline, cam_outline
from .export_step import verify_step, write_step
from .export_writers import DEFAULT_BORE_DIAMETER_M, cam_drawing, profile_table, spring_order_text, write_dxf, write_svg
from .output import write_csv

__all__ = ["ArcSpline", "Outline", "adaptive_outline", "cam_outline", "verify_csv", "verify_dxf", "verify_svg",
           "verify_step", "write_step", "OUTLINE_KINDS", "ACCEL_BAND", "CHECK_SPEED_RPM"]

FORMATS = ("dxf", "svg", "step", "pdf", "csv", "spring")  # "pdf": the workshop drawing cam.pdf + cam_drawing.svg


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
# one call for solve / pareto / the CLI
# ---------------------------------------------------------------------------


MANUFACTURE_KEYS = ("process", "profile_tolerance_m", "finish_ra_m", "note")
"""Keys of :func:`export_cam`'s ``manufacture``: the process name, the cam track's profile tolerance [m]
and finish Ra [m] it holds, and a free note, for the workshop drawing (the lead fills them from the
manufacturing-process table)."""


def check_manufacture(manufacture):
    """Validate ``manufacture`` (see :data:`MANUFACTURE_KEYS`); returns a dict with all four keys (None if not given)."""
    m = dict(manufacture or {})
    bad = sorted(set(m) - set(MANUFACTURE_KEYS))
    if bad:
        raise UserError(f"manufacture.{bad[0]}: unknown key; allowed: {', '.join(MANUFACTURE_KEYS)}")
    for key in ("process", "note"):
        if m.get(key) is not None and not isinstance(m[key], str):
            raise UserError(f"manufacture.{key}: {m[key]!r} is not text")
    for key in ("profile_tolerance_m", "finish_ra_m"):
        v = m.get(key)
        if v is not None:
            try:
                v = float(v)
            except (TypeError, ValueError):
                raise UserError(f"manufacture.{key}: {m[key]!r} is not a number") from None
            if not (math.isfinite(v) and v > 0):
                raise UserError(f"manufacture.{key}: {v:g} must be a number > 0 [m]")
            m[key] = v
    return {k: m.get(k) for k in MANUFACTURE_KEYS}


def export_cam(out_dir, lift, base_radius, roller_radius, offset=0.0, gear_ratio=2.0, spring=None,
               formats=FORMATS, bore_diameter=DEFAULT_BORE_DIAMETER_M, keyway_width=None, keyway_depth=None,
               tolerance=1e-5, csv_step_deg=1.0, title="balancecam cam", plate=None, source=None, *,
               outline="arcs", manufacture=None, speed_rpm=CHECK_SPEED_RPM, holes=None):
    """Write ``cam.dxf``, ``cam.svg``, ``cam.step``, ``cam.pdf``, ``profile.csv``, ``spring.txt`` into an existing folder.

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
    formats : iterable of {"dxf", "svg", "step", "pdf", "csv", "spring"}
        ``step`` is the plate solid ``cam.step`` (needs
        ``plate["plate_thickness_m"]``); ``pdf`` is the workshop drawing
        (``cam.pdf`` and its twin ``cam_drawing.svg``,
        :func:`balancecam.drawing.write_workshop_drawing`).
    bore_diameter, keyway_width, keyway_depth : float
        See :func:`cam_drawing`.
    tolerance : float, default 1e-5
        Outline tolerance [m]; the outline is fitted within
        ``min(tolerance, profile tolerance / 10)``.
    csv_step_deg : float, default 1
        Point-list step [deg cam].
    title : str
        Label of the cut files; the drawing's part name.
    plate : dict, optional
        ``plate_material`` (key of :data:`balancecam.elements.contact.CAM_MATERIALS`)
        and ``plate_thickness_m`` [m] for the drawing's title block and the STEP solid,
        ``plate_chamfer_m`` [m] for its edge note.
    source : str, optional
        The problem file or lift table, for the title block.
    outline : {"arcs", "spline"}, default "arcs"
        The cam outline in the cut files: tangent-continuous arcs, or one
        C2 cubic spline where the shop asks for one.
    manufacture : dict, optional
        ``process``, ``profile_tolerance_m``, ``finish_ra_m``, ``note`` (see
        :data:`MANUFACTURE_KEYS`), printed on the drawing; the profile
        tolerance also sets the outline's fit (a tenth of it).
    speed_rpm : float, default 3600
        Crank speed at which the read-back check reports accelerations [rpm].
    holes : balancecam.elements.hub.HoleCircle or sequence of them, optional
        The plate-to-hub screws' clearance holes and the dowels' holes (see :func:`cam_drawing`).

    Returns
    -------
    dict
        ``files`` written, ``drawing`` (also as ``info``: deviation, arcs,
        per cut file the read-back ``checks`` and their numbers flattened,
        ``cut_files_time_s``) and the ``cam_drawing`` (:class:`CamDrawing`,
        ``None`` without DXF/SVG/STEP/PDF).

    Raises
    ------
    ExportCheckError
        A cut file does not read back as written, its outline moves the
        roller off the design (see :mod:`balancecam.export_check`), or the
        STEP solid's volume is not the plate's. No cut file is then left in
        ``out_dir``: they are written into a staging folder inside it and
        moved in only when every check has passed.
    """
    out = Path(out_dir)
    formats, man, plate = _export_inputs(formats, manufacture, plate)
    files, info, drw = [], {}, None
    start = time.perf_counter()
    if any(f in formats for f in ("dxf", "svg", "step", "pdf")):
        drw = cam_drawing(lift, base_radius, roller_radius, offset, gear_ratio, bore_diameter, keyway_width,
                          keyway_depth, tolerance=tolerance, title=title, outline=outline,
                          profile_tolerance=man["profile_tolerance_m"], speed_rpm=speed_rpm, holes=holes)
        info = dict(drw.info)
        if not (np.all(np.isfinite(drw.outline_mm)) and math.isfinite(drw.bore_radius_mm)
                and all(math.isfinite(v) for vertex in drw.hub_mm for v in vertex)):
            raise UserError("cam drawing: non-finite coordinates; check the lift, radii and keyway")
        checks, staged, sheet = _write_cut_files(out, formats, drw, lift, base_radius, roller_radius, offset,
                                                 gear_ratio, title, plate, source, man)
        if sheet is not None:
            info["workshop_drawing"] = {k: sheet[k] for k in ("sheet", "scale", "profile_tolerance_mm",
                                                              "general_tolerance", "process", "finish_ra_um")}
        files += staged
        info["checks"] = checks
        info.update(_check_figures(checks, speed_rpm))
        info["cut_files_time_s"] = time.perf_counter() - start
    if "csv" in formats:
        files.append(_write_profile_csv(out, lift, base_radius, roller_radius, offset, gear_ratio, csv_step_deg))
    if "spring" in formats:
        if spring is None:
            raise UserError("spring: no spring section given, cannot write spring.txt")
        (out / "spring.txt").write_text(spring_order_text(spring))
        files.append("spring.txt")
    return {"files": files, "drawing": info, "info": info, "cam_drawing": drw}


def _export_inputs(formats, manufacture, plate) -> tuple:
    """:func:`export_cam`'s formats (a tuple), manufacture (:func:`check_manufacture`) and plate (a dict).

    Raises
    ------
    UserError
        An unknown format, a bad manufacture entry, or ``step`` without the plate thickness.
    """
    formats = tuple(formats)
    bad = [f for f in formats if f not in FORMATS]
    if bad:
        raise UserError(f"format: {bad[0]!r} is not one of {FORMATS + ('all',)}")
    man = check_manufacture(manufacture)
    plate = plate or {}
    if "step" in formats and plate.get("plate_thickness_m") is None:
        raise UserError("plate_thickness_m: missing; cam.step needs the plate thickness")
    return formats, man, plate


def _write_profile_csv(out: Path, lift, base_radius, roller_radius, offset, gear_ratio, csv_step_deg) -> str:
    """Write and read back ``profile.csv``, the point list every ``csv_step_deg`` of cam; its name."""
    table = profile_table(lift, base_radius, roller_radius, offset, gear_ratio, csv_step_deg)
    write_csv(out / "profile.csv", table)
    verify_csv(out / "profile.csv", table)
    return "profile.csv"


def _write_cut_files(out: Path, formats, drw, lift, base_radius, roller_radius, offset, gear_ratio, title, plate,
                     source, man) -> tuple[dict, list, dict | None]:
    """Write and read back the cut files and the drawing in a staging folder, then move them into ``out``.

    Returns each cut file's read-back check, the names moved in and the workshop drawing's sheet (None
    without ``pdf``); a check that fails raises before anything is moved.
    """
    checks, staged, sheet = {}, [], None
    thickness = plate.get("plate_thickness_m")
    with tempfile.TemporaryDirectory(prefix=".cut-", dir=out) as stage:
        st = Path(stage)
        if "dxf" in formats:
            write_dxf(drw, st / "cam.dxf")
            checks["cam.dxf"] = verify_dxf(st / "cam.dxf", drw)
            staged.append("cam.dxf")
        if "svg" in formats:
            write_svg(drw, st / "cam.svg")
            checks["cam.svg"] = verify_svg(st / "cam.svg", drw)
            staged.append("cam.svg")
        if "step" in formats:
            write_step(drw, st / "cam.step", thickness, part=title)
            checks["cam.step"] = verify_step(st / "cam.step", drw, thickness)
            staged.append("cam.step")
        if "pdf" in formats:
            sheet = write_workshop_drawing(st, drw, lift, base_radius, roller_radius, offset, gear_ratio,
                                           part=title.replace("balancecam ", "balancing cam plate ", 1),
                                           plate_material=plate.get("plate_material"),
                                           plate_thickness_m=thickness, source=source,
                                           profile_tolerance_mm=drw.info["profile_tolerance_mm"],
                                           process=man["process"], process_note=man["note"],
                                           finish_ra_m=man["finish_ra_m"],
                                           track_chamfer_m=plate.get("plate_chamfer_m"))
            verify_svg(st / "cam_drawing.svg")
            staged += sheet["files"]
        for name in staged:
            os.replace(st / name, out / name)
    return checks, staged, sheet


def _check_figures(checks: dict, speed_rpm: float) -> dict:
    """The read-back checks' numbers flattened for the record (``cam_dxf_accel_error_fraction`` ...)."""
    info = {}
    for name, c in checks.items():
        key = name.replace(".", "_")
        info[f"{key}_rolled_peak_accel_m_s2"] = c["rolled_peak_accel_m_s2"]
        info[f"{key}_accel_error_fraction"] = c["accel_error_fraction"]
        if "volume_rel_error" in c:
            info[f"{key}_volume_rel_error"] = float(c["volume_rel_error"])
    if checks:
        info["design_peak_accel_m_s2"] = next(iter(checks.values()))["design_peak_accel_m_s2"]
        info["check_speed_rpm"] = float(speed_rpm)
    return info
