"""The cam outline for the cut files: tangent-continuous arcs (biarcs) or a C2 cubic spline, or chords.

The outline is the cam surface (the roller-offset curve of the periodic C2
lift law) in the cam frame of :mod:`balancecam.cam`, in metres; the writers
scale it to millimetres.

* ``"arcs"`` (default): a G1 chain of circular arcs (:func:`balancecam.cam.biarc.fit_biarcs`).
  Every sample of the surface lies within the fit tolerance of it, and the
  curvature of the arc that carries each sample lies within a band that keeps
  the roller's acceleration on the arcs within half the export check's band
  (see :func:`curvature_band`): an arc spline's curvature is piecewise
  constant, and the roller feels the curvature, not the distance.
* ``"spline"``: one clamped cubic B-spline (C2, so the roller's acceleration
  is continuous) interpolating the surface at equally spaced cam angles, the
  count doubled until it holds the same two bounds.
* :func:`adaptive_outline`: the chord polyline of the earlier exports, kept
  to measure what chords do to the roller (:func:`balancecam.cam.rolling.roll_polyline`).

Each outline is measured after the fit on a grid eight times finer than the
one it was fitted on: ``deviation_m`` is the largest distance between the
surface and the outline either way (surface to outline, outline to surface).

References
----------
Meek, D. S., Walton, D. J., "Approximating smooth planar curves by arc
splines", *J. Comput. Appl. Math.* 59 (1995) 221-231. Piegl, L., Tiller, W.,
*The NURBS Book*, 2nd ed., Springer, 1997, sections 2.2-2.3 (B-spline basis,
clamped knot vectors) and 9.2.1 (global curve interpolation).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.interpolate import BSpline, make_interp_spline, make_lsq_spline
from scipy.spatial import cKDTree

from . import cam
from .cam.biarc import ArcSpline, farthest_spans, fit_biarcs
from .errors import UserError

OUTLINE_KINDS = ("arcs", "spline")
ACCEL_BAND = 0.10
"""The export check's band: the roller's acceleration on the exported outline stays within this
fraction of the design's acceleration peak, at every cam angle (issue 28)."""
FIT_BAND_SHARE = 0.5
"""Share of :data:`ACCEL_BAND` the fit may use through the curvature of its arcs; the rest is left to
the position and slope errors and to rounding in the files (on gx120_optimal the arcs use 0.052 of
the 0.10 band)."""
MAX_SPLINE_SPANS = 4096
"""Spline knot spans at most (the fit doubles from 16)."""


# ---------------------------------------------------------------------------
# the surface, sampled
# ---------------------------------------------------------------------------


def _surface(lift, phi, base_radius, roller_radius, offset):
    s, s1 = lift(phi)[:2]
    x, y = cam.cam_surface(phi, s, s1, base_radius, roller_radius, offset)
    return np.column_stack([x, y])


def surface_samples(lift, base_radius, roller_radius, offset, phi):
    r"""Cam-surface points, tangent directions and curvatures at cam angles ``phi``.

    Parameters
    ----------
    lift : callable
        ``lift(phi) -> (s, s1, s2, ...)`` [m, m/rad, m/rad²].
    base_radius, roller_radius, offset : float
        R0, r_r, e [m].
    phi : ndarray
        Cam angles [rad].

    Returns
    -------
    dict
        ``xy`` (n, 2) [m]; ``theta`` tangent direction [rad] (the surface is
        traversed counter-clockwise as phi grows); ``curvature`` signed
        surface curvature [1/m] (positive convex); ``accel_per_curvature``:
        :math:`|\partial s''/\partial\kappa_s|` [m/rad² per 1/m], the change of
        the lift's second derivative per unit change of surface curvature at
        that contact; ``lift2`` s'' [m/rad²].

    Notes
    -----
    The surface is the pitch curve moved inward by r_r, so it shares the
    pitch tangent :math:`P' = (s'-e)\,u + d\,v` (:func:`balancecam.cam.pitch_tangent`),
    and its curvature is :math:`\kappa_s = \kappa_p / (1 - r_r\kappa_p)`. From
    :func:`balancecam.cam.pitch_curvature`,
    :math:`\partial\kappa_p/\partial s'' = -d/((s'-e)^2 + d^2)^{3/2}` and
    :math:`\partial\kappa_s/\partial\kappa_p = 1/(1 - r_r\kappa_p)^2`.
    """
    s, s1, s2 = (np.asarray(v, dtype=float) for v in lift(phi)[:3])
    x, y = cam.cam_surface(phi, s, s1, base_radius, roller_radius, offset)
    along, across = cam.pitch_tangent(s, s1, base_radius, offset)
    theta = phi + np.arctan2(across, along)
    kp = cam.pitch_curvature(s, s1, s2, base_radius, offset)
    margin = 1.0 - roller_radius * kp
    dkp_ds2 = across / (along * along + across * across) ** 1.5
    return {"xy": np.column_stack([x, y]), "theta": theta, "curvature": kp / margin,
            "accel_per_curvature": margin * margin / dkp_ds2, "lift2": s2}


def curvature_band(samples, accel_band_m_per_rad2):
    """Largest surface-curvature error [1/m] at each sample that moves s'' by ``accel_band_m_per_rad2``."""
    return accel_band_m_per_rad2 / samples["accel_per_curvature"]


def _dense_samples(lift, base_radius, roller_radius, offset, tolerance, gear_ratio=2.0):
    """The profile check and the surface sampled for a fit: at least 8192 samples per turn, and a step
    whose sagitta on the tightest convex radius is below tolerance/100 (so the fit's error, measured at
    the samples, misses little between them)."""
    chk = cam.profile_check(lift, base_radius, roller_radius, offset, gear_ratio, n_samples=3600)
    if chk["undercut"]:
        raise UserError(f"cam is undercut (min undercut margin {chk['min_undercut_margin']:.3g}); "
                        "its surface folds over itself and cannot be cut: use a smaller roller or a larger base radius")
    rho = chk["min_convex_surface_curvature_radius_m"]
    rho = chk["outer_radius_m"] if not math.isfinite(rho) else max(rho, 1e-5)
    step_len = math.sqrt(8.0 * rho * tolerance / 100.0)
    n = 8192
    while True:
        phi = 2.0 * math.pi * np.arange(n) / n
        smp = surface_samples(lift, base_radius, roller_radius, offset, phi)
        step = float(np.hypot(*np.diff(np.vstack([smp["xy"], smp["xy"][:1]]), axis=0).T).max())
        if step <= step_len or n >= 2 ** 18:
            return chk, phi, smp
        n = int(min(2 ** 18, 2 ** math.ceil(math.log2(n * step / step_len))))


# ---------------------------------------------------------------------------
# outlines
# ---------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class Outline:
    """The cam outline as exported.

    Attributes
    ----------
    kind : {"arcs", "spline"}
    arcs : ArcSpline or None
        The arc spline [m] (``kind == "arcs"``), counter-clockwise, starting at polar angle 0.
    spline : scipy.interpolate.BSpline or None
        Clamped cubic B-spline of the outline [m] over one cam turn of its
        parameter (``kind == "spline"``), counter-clockwise; first and last
        control points coincide.
    deviation_m : float
        Largest distance between the surface and the outline, either way [m].
    tolerance_m : float
        The bound it was fitted to [m].
    info : dict
        ``arcs`` or ``spline_control_points``, ``curvature_deviation_per_m``, ...
    """

    kind: str
    arcs: ArcSpline | None
    spline: BSpline | None
    deviation_m: float
    tolerance_m: float
    info: dict

    def sample(self, n=4096):
        """About ``n`` points along the outline [m], shape (k, 2), closed (first point not repeated)."""
        if self.kind == "arcs":
            return self.arcs.sample(max(4, int(math.ceil(n / len(self.arcs)))))[:-1]
        t = np.linspace(self.spline.t[3], self.spline.t[-4], n, endpoint=False)
        return self.spline(t)


def _measure_arcs(arcs, lift, base_radius, roller_radius, offset, n_fine):
    """Largest distance between the surface (n_fine samples) and the arcs, either way [m]."""
    phi = 2.0 * math.pi * np.arange(n_fine) / n_fine
    fine = _surface(lift, phi, base_radius, roller_radius, offset)
    tree = cKDTree(fine)
    # surface -> arcs: each fine sample against the arcs that own its 6 nearest arc starts and midpoints, and
    # their neighbours along the chain (the distance to some of the chain's arcs bounds the distance to the chain
    # from above; without the neighbours, a sample near the end of a long arc followed by short ones found only
    # the short ones' points and was measured 0.59 mm off an arc it lies 0.15 µm from, gx120_construction)
    m = len(arcs)
    mids = np.vstack([arcs.start, arcs.midpoints()])
    owner = np.concatenate([np.arange(m), np.arange(m)])
    _, near = cKDTree(mids).query(fine, k=min(6, len(mids)))
    cand = np.concatenate([owner[near], (owner[near] - 1) % m, (owner[near] + 1) % m], axis=1)
    d = np.min(np.stack([arcs.distance(fine, cand[:, j]) for j in range(cand.shape[1])], axis=1), axis=1)
    to_arcs = float(d.max())
    # arcs -> surface: points along the arcs to the fine polyline (nearest two segments)
    pts = arcs.sample(64)[:-1]
    _, i = tree.query(pts)
    best = np.full(len(pts), np.inf)
    for j in (i - 1, i):
        a = fine[j % n_fine]
        b = fine[(j + 1) % n_fine]
        ab = b - a
        t = np.clip(np.einsum("ij,ij->i", pts - a, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
        best = np.minimum(best, np.hypot(*(pts - a - t[:, None] * ab).T))
    return max(to_arcs, float(best.max()))


def arc_outline(lift, base_radius, roller_radius, offset=0.0, tolerance=5e-6, accel_band=ACCEL_BAND, gear_ratio=2.0):
    """The cam surface as a G1 arc spline within ``tolerance`` and a curvature band.

    Parameters
    ----------
    lift : callable
        ``lift(phi) -> (s, s1, s2, ...)`` [m, m/rad, m/rad²].
    base_radius, roller_radius, offset : float
        R0, r_r, e [m].
    tolerance : float, default 5e-6
        Largest distance between the surface and the arcs [m].
    accel_band : float, default :data:`ACCEL_BAND`
        The export check's band, a fraction of the design's peak |s''|; the
        fit keeps the arcs' curvature within :data:`FIT_BAND_SHARE` of it.
    gear_ratio : float, default 2
        Only for the crank angles of the returned profile check.

    Returns
    -------
    outline : Outline
    check : dict
        :func:`balancecam.cam.profile_check` of the cam (3600 samples).
    """
    chk, phi, smp = _dense_samples(lift, base_radius, roller_radius, offset, tolerance, gear_ratio)
    n = len(phi)
    peak = float(np.abs(smp["lift2"]).max())
    band = curvature_band(smp, max(FIT_BAND_SHARE * accel_band * peak, 1e-12))
    arcs, _, _, kdev = fit_biarcs(smp["xy"], smp["theta"], tolerance, curvature=smp["curvature"],
                                  curvature_tolerance=band)
    dev = _measure_arcs(arcs, lift, base_radius, roller_radius, offset, 8 * n)
    if dev > tolerance * (1.0 + 1e-3) + 1e-12:
        raise UserError(f"arc outline: measured deviation {dev:.3g} m exceeds the tolerance {tolerance:g} m")
    info = {"outline": "arcs", "arcs": len(arcs), "straight_segments": int(arcs.straight.sum()),
            "fit_samples": n, "curvature_deviation_per_m": kdev,
            "min_arc_radius_mm": float(arcs.radius.min() * 1e3), "max_arc_length_mm": float(arcs.length.max() * 1e3)}
    return Outline("arcs", arcs, None, dev, tolerance, info), chk


def _clamped(periodic, a, b, n_fit):
    """The periodic cubic spline ``periodic`` on [a, b] as a clamped B-spline (exact: same knots inside)."""
    inner = periodic.t[(periodic.t > a) & (periodic.t < b)]
    t = np.concatenate([[a] * 4, inner, [b] * 4])
    x = np.linspace(a, b, n_fit)
    return make_lsq_spline(x, periodic(x), t, k=3)


def spline_outline(lift, base_radius, roller_radius, offset=0.0, tolerance=5e-6, accel_band=ACCEL_BAND,
                   gear_ratio=2.0):
    """The cam surface as one clamped cubic B-spline within ``tolerance`` and the curvature band.

    The spline interpolates the surface at ``m`` equally spaced cam angles
    (periodic end conditions, Piegl & Tiller 1997, section 9.2.1, with the
    cam angle as parameter), ``m`` doubled from 16 until every fine sample
    ``C(phi)`` lies within ``tolerance`` of ``S(phi)`` and the spline's
    curvature is within the band of :func:`arc_outline`. It is written as a
    clamped B-spline with the same interior knots (exact).

    Returns
    -------
    outline, check
        As :func:`arc_outline`.
    """
    chk, phi, smp = _dense_samples(lift, base_radius, roller_radius, offset, tolerance, gear_ratio)
    n = len(phi)
    peak = float(np.abs(smp["lift2"]).max())
    band = curvature_band(smp, max(FIT_BAND_SHARE * accel_band * peak, 1e-12))
    m = 16
    while True:
        knots = 2.0 * math.pi * np.arange(m + 1) / m
        pts = _surface(lift, knots, base_radius, roller_radius, offset)
        pts[-1] = pts[0]
        per = make_interp_spline(knots, pts, k=3, bc_type="periodic")
        c1, c2 = per(phi, 1), per(phi, 2)
        kap = (c1[:, 0] * c2[:, 1] - c1[:, 1] * c2[:, 0]) / np.hypot(c1[:, 0], c1[:, 1]) ** 3
        fine = 2.0 * math.pi * np.arange(8 * n) / (8 * n)
        dev = float(np.hypot(*(per(fine) - _surface(lift, fine, base_radius, roller_radius, offset)).T).max())
        kdev = np.abs(kap - smp["curvature"])
        if dev <= tolerance and np.all(kdev <= band):
            break
        if m >= MAX_SPLINE_SPANS:
            raise UserError(f"spline outline: {m} spans do not reach {tolerance:g} m and the curvature band")
        m *= 2
    spline = _clamped(per, 0.0, 2.0 * math.pi, 8 * (m + 3))
    info = {"outline": "spline", "spline_spans": m, "spline_control_points": int(len(spline.c)), "fit_samples": n,
            "curvature_deviation_per_m": float(kdev.max())}
    return Outline("spline", None, spline, dev, tolerance, info), chk


def cam_outline(lift, base_radius, roller_radius, offset=0.0, tolerance=5e-6, kind="arcs", accel_band=ACCEL_BAND,
                gear_ratio=2.0):
    """:func:`arc_outline` or :func:`spline_outline` by ``kind`` (see :data:`OUTLINE_KINDS`); returns (Outline, profile_check)."""
    if kind not in OUTLINE_KINDS:
        raise UserError(f"outline: {kind!r} is not one of {', '.join(OUTLINE_KINDS)}")
    fit = arc_outline if kind == "arcs" else spline_outline
    return fit(lift, base_radius, roller_radius, offset, tolerance, accel_band, gear_ratio)


# ---------------------------------------------------------------------------
# chords (the earlier export), for comparison
# ---------------------------------------------------------------------------


def _chord_distances(p, a, b):
    """Distances of points ``p`` (n, 2) from the segment ``a``-``b``."""
    ab = b - a
    L2 = float(ab @ ab)
    t = np.zeros(len(p)) if L2 == 0 else np.clip((p - a) @ ab / L2, 0.0, 1.0)
    return np.hypot(*(p - a - t[:, None] * ab).T)


def adaptive_outline(lift, base_radius, roller_radius, offset=0.0, tolerance=1e-5, max_chord=5e-3):
    """Cam-surface polyline with every chord within ``tolerance / 2`` of the surface.

    The outline of the cut files before issue 28; a roller rolled over it
    rolls round every vertex on its own radius (see
    :func:`balancecam.cam.rolling.roll_polyline`). Kept to measure that.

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

    Notes
    -----
    Vertices are chosen greedily along a dense parametric sampling so that
    every chord stays within ``tolerance / 2`` of all dense samples it spans;
    the dense spacing is chosen so that its own sagitta ``c^2 / (8 rho)`` is
    below ``tolerance / 1000``.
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

    verts = np.asarray(farthest_spans(n, chord_ok)[:-1])  # the last is index n == index 0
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
