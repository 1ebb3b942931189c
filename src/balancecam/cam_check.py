"""The ``cam`` calculator's check of a lift table: the registry's cam rows plus undercut, for a cam given by its lift.

:func:`lift_table_check` evaluates, for a lift (a table's spline), prime circle, roller, offset and hub, the
registry rows a lift alone decides (:data:`balancecam.constraints.CAM_ROWS`: pressure angle, smallest convex
radius of curvature, hub web) with the limits given, and the undercut the cam geometry reports
(:func:`balancecam.cam.profile_check`). ``balancecam cam`` reads the table and the flags, calls it, and writes
the files.
"""

from __future__ import annotations

import dataclasses

from . import cam, constraints as cons
from .config.design import ConstraintsConfig
from .elements import hub as hub_el
from .errors import UserError


def hub_keyway(bore_m: float, keyway_width_m, keyway_depth_m, *, undercut: bool) -> tuple[float, float]:
    """Keyway (width, depth) [m] of the hub: as given, 0 for a plain bore, else DIN 6885-1 for the bore.

    An undercut cam gets no drawing, so a bore outside the DIN 6885-1 table does not stop its check
    (keyway 0 then).
    """
    kw, kd = keyway_width_m, keyway_depth_m
    if kw == 0 or kd == 0:   # a plain bore
        return 0.0, 0.0
    if kw is None or kd is None:
        try:
            dkw, dkd = hub_el.keyway_for_bore(bore_m)
        except UserError:
            if not undercut:
                raise
            dkw, dkd = 0.0, 0.0
        kw = dkw if kw is None else kw
        kd = dkd if kd is None else kd
    return kw, kd


def lift_table_check(lift, r0: float, rr: float, e: float, gear_ratio: float, *, bore_m: float,
                     keyway_width_m=None, keyway_depth_m=None, max_pressure_angle_deg: float,
                     min_curvature_radius_m: float, min_web_m: float) -> dict:
    """Check a cam given by its lift: pressure angle, curvature, undercut and hub web.

    Parameters
    ----------
    lift : balancecam.cam.lift law
        The lift over one cam turn [m] (:func:`balancecam.export.lift_from_table`).
    r0, rr, e : float
        Prime circle (pitch radius at zero lift), roller radius, offset [m].
    gear_ratio : float
        Crank turns per cam turn [-].
    bore_m : float
        Shaft bore [m].
    keyway_width_m, keyway_depth_m : float, optional
        Hub keyway [m]; ``None``: DIN 6885-1 for the bore; 0: a plain bore.
    max_pressure_angle_deg, min_curvature_radius_m, min_web_m : float
        The limits [deg], [m], [m].

    Returns
    -------
    dict
        ``geometry`` (:func:`balancecam.cam.profile_check`, ``undercut`` also set where the roller reaches past
        the cam centre), ``through_centre``, ``keyway_width_m``, ``keyway_depth_m``, ``hub_radius_m``,
        ``checks`` {name: value, limit, kind, unit, ok, text} (``pressure_angle``, ``curvature``,
        ``undercut``, ``hub``; the first, second and last are the registry's rows), ``failed`` and ``verdict``.

    Raises
    ------
    UserError
        The lift takes the roller centre through the cam centre, or the bore has no DIN 6885-1 keyway.
    """
    chk = cam.profile_check(lift, r0, rr, e, gear_ratio)
    through_centre = chk["min_pitch_radius_m"] <= rr
    if through_centre:  # the roller reaches past the cam centre: no cam surface there, whatever the curvature
        chk["undercut"] = True
    if chk["min_along_axis_m"] <= 0:
        raise UserError(f"lift table: lift {chk['lift_min_m'] * 1e3:.3f} mm takes the roller centre through the "
                        f"cam centre with prime circle {r0 * 1e3:g} mm")
    kw, kd = hub_keyway(bore_m, keyway_width_m, keyway_depth_m, undercut=chk["undercut"])
    hub_r = 0.5 * bore_m + (kd if kw > 0 and kd > 0 else 0.0)
    # the registry's cam rows with the given limits, on the check's grid
    q_geo = cons.lift_geometry_quantities(lift, base_radius_m=r0, roller_radius_m=rr, offset_m=e)
    lim = dataclasses.replace(ConstraintsConfig(), max_pressure_angle_deg=max_pressure_angle_deg,
                              min_surface_curvature_radius_m=min_curvature_radius_m, min_web_m=min_web_m)
    rec = cons.cam_records(q_geo, base_circle_radius_m=chk["base_circle_radius_m"], hub_radius_m=hub_r, lim=lim)
    pa, cu, hb = rec["max_pressure_angle_deg"], rec["min_surface_curvature_radius_m"], rec["min_hub_web_m"]
    psi, rho, web = pa["value"], cu["value"], hb["value"]
    undercut = chk["undercut"]
    checks = {
        "pressure_angle": {"value": psi, "limit": max_pressure_angle_deg, "kind": "max", "unit": "deg",
                           "ok": pa["satisfied"],
                           "text": f"max |pressure angle| {psi:.2f}° at cam {chk['max_abs_pressure_angle_at_cam_deg']:.1f}°"
                                   f" (limit ≤ {max_pressure_angle_deg:g}°)"},
        "curvature": {"value": rho, "limit": cu["limit"], "kind": "min", "unit": "m",
                      "ok": (not undercut) and cu["satisfied"],
                      "text": f"min convex surface radius of curvature {rho * 1e3:.2f} mm (limit ≥ "
                              f"{min_curvature_radius_m * 1e3:g} mm)"},
        "undercut": {"value": chk["min_undercut_margin"], "limit": 0.0, "kind": "min", "unit": "-",
                     "ok": not undercut,
                     "text": f"undercut margin 1 − r κ_p = {chk['min_undercut_margin']:.3f} (limit > 0)"
                             + (f"; the roller ({rr * 1e3:g} mm) is larger than the smallest pitch radius "
                                f"{chk['min_pitch_radius_m'] * 1e3:.3g} mm: the surface would pass through the "
                                f"cam centre" if through_centre else "")},
        "hub": {"value": web, "limit": hb["limit"], "kind": "min", "unit": "m", "ok": hb["satisfied"],
                "text": f"hub web {web * 1e3:.2f} mm = base circle {chk['base_circle_radius_m'] * 1e3:.2f} − "
                        f"(bore/2 + keyway) {hub_r * 1e3:.2f} (limit ≥ {min_web_m * 1e3:g} mm)"},
    }
    failed = [k for k, c in checks.items() if not c["ok"]]
    return {"geometry": chk, "through_centre": through_centre, "keyway_width_m": kw, "keyway_depth_m": kd,
            "hub_radius_m": hub_r, "checks": checks, "failed": failed, "verdict": "FAIL" if failed else "PASS"}
