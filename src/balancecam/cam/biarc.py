r"""Arc splines: tangent-continuous chains of circular arcs fitted to a smooth plane curve by biarcs.

A cut file that carries a cam as chords hands the roller a curve whose tangent
turns only at the vertices; the roller then rolls round each vertex on its own
radius and the follower feels an acceleration spike at every one. An *arc
spline* (a G1 chain of circular arcs) keeps the tangent continuous, and every
CAD/CAM system and laser or wire-EDM controller cuts arcs natively (DXF ARC,
SVG ``A``, G-code G2/G3, STEP circles).

Representation
--------------
An :class:`ArcSpline` holds, for arc ``k``: its start point ``start[k]`` [m],
the tangent direction there ``theta[k]`` [rad] (angle from +x), the signed
curvature ``curvature[k]`` [1/m] (positive turning left, i.e. convex for a
counter-clockwise outline; 0 for a straight segment) and its length
``length[k]`` [m]. The arc sweeps the tangent through ``curvature * length``;
its centre is ``start + n / curvature`` with ``n`` the left normal. This form
stays exact for straight segments and for arcs of huge radius (near an
inflection), where a centre-and-radius form loses its digits.

Fit
---
:func:`fit_biarcs` walks along a sampled curve and, from each point, joins the
farthest later sample that a biarc (two arcs meeting with a common tangent,
interpolating the end points and end tangents of the curve) reaches within
the tolerance, measured as the largest distance from every curve sample it
spans to the biarc. Consecutive biarcs share the curve's own point and
tangent, so the chain is G1 by construction; the biarc is the equal-tangent-
length one (both arcs' tangent legs of length ``d``).

References
----------
Bolton, K. M., "Biarc curves", *Computer-Aided Design* 7(2) (1975) 89-92 (the
biarc and its one-parameter family). Meek, D. S., Walton, D. J., "Approximating
smooth planar curves by arc splines", *J. Comput. Appl. Math.* 59 (1995)
221-231 (fitting a smooth curve by biarcs within a tolerance; the error of a
biarc over a span ``h`` is O(h^3)). The equal-tangent-length biarc
(``d1 = d2``) is the symmetric member of Bolton's one-parameter family.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

TWO_PI = 2.0 * math.pi
STRAIGHT_SWEEP_RAD = 1e-9
"""An arc that turns its tangent by less than this is drawn as a straight segment: its sagitta is
``length * sweep / 8``, below 1e-10 m for a 0.1 m arc."""


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _sinc(x):
    """sin(x)/x, exact at 0 (NumPy's sinc is sin(pi x)/(pi x))."""
    return np.sinc(np.asarray(x, dtype=float) / math.pi)


def wrap_angle(a):
    """Angle(s) wrapped into [-pi, pi) [rad]."""
    return np.mod(np.asarray(a, dtype=float) + math.pi, TWO_PI) - math.pi


@dataclasses.dataclass(frozen=True)
class ArcSpline:
    """A chain of circular arcs and straight segments (see the module docstring).

    Attributes
    ----------
    start : ndarray, shape (n, 2)
        Start point of each arc [m] (any length unit; the chain is scale free).
    theta : ndarray, shape (n,)
        Tangent direction at the start [rad].
    curvature : ndarray, shape (n,)
        Signed curvature [1/m], positive turning left; 0 for a segment.
    length : ndarray, shape (n,)
        Arc length [m], > 0.
    """

    start: np.ndarray
    theta: np.ndarray
    curvature: np.ndarray
    length: np.ndarray

    def __post_init__(self):
        for name in ("start", "theta", "curvature", "length"):
            object.__setattr__(self, name, np.asarray(getattr(self, name), dtype=float))

    def __len__(self):
        return int(self.theta.size)

    @property
    def sweep(self):
        """Signed turning of the tangent over each arc, ``curvature * length`` [rad]."""
        return self.curvature * self.length

    @property
    def end(self):
        """End point of each arc [m]."""
        return self.point(np.arange(len(self)), self.length)

    @property
    def end_theta(self):
        """Tangent direction at the end of each arc [rad] (not wrapped)."""
        return self.theta + self.sweep

    @property
    def straight(self):
        """True where the arc is a straight segment (|sweep| below :data:`STRAIGHT_SWEEP_RAD`)."""
        return np.abs(self.sweep) < STRAIGHT_SWEEP_RAD

    @property
    def centre(self):
        """Centre of each arc [m]; ``nan`` for straight segments."""
        k = np.where(self.straight, np.nan, self.curvature)
        n = np.column_stack([-np.sin(self.theta), np.cos(self.theta)])
        return self.start + n / k[:, None]

    @property
    def radius(self):
        """Radius ``1/|curvature|`` [m]; ``inf`` for straight segments."""
        with np.errstate(divide="ignore"):
            return np.where(self.straight, np.inf, 1.0 / np.abs(self.curvature))

    def point(self, k, sigma):
        r"""Point at arc length ``sigma`` along arc(s) ``k``.

        Notes
        -----
        :math:`p(\sigma) = p_0 + \sigma\,\mathrm{sinc}(\kappa\sigma/2)\,
        (\cos(\theta_0 + \kappa\sigma/2), \sin(\theta_0 + \kappa\sigma/2))`,
        exact for any curvature, 0 included (the chord of an arc is
        :math:`2\sin(\Delta\theta/2)/\kappa` along the mean tangent).
        """
        k = np.asarray(k)
        sigma = np.asarray(sigma, dtype=float)
        half = 0.5 * self.curvature[k] * sigma
        mean = self.theta[k] + half
        chord = sigma * _sinc(half)
        return self.start[k] + np.stack([chord * np.cos(mean), chord * np.sin(mean)], axis=-1)

    def tangent_angle(self, k, sigma):
        """Tangent direction at arc length ``sigma`` along arc(s) ``k`` [rad]."""
        k = np.asarray(k)
        return self.theta[k] + self.curvature[k] * np.asarray(sigma, dtype=float)

    def sample(self, per_arc=16):
        """Points along the whole chain, ``per_arc`` per arc plus the end point [m], shape (n*per_arc + 1, 2)."""
        t = np.arange(per_arc) / per_arc
        k = np.repeat(np.arange(len(self)), per_arc)
        pts = self.point(k, np.tile(t, len(self)) * self.length[k])
        return np.vstack([pts, self.end[-1:]])

    def midpoints(self):
        """Point halfway along each arc [m]."""
        return self.point(np.arange(len(self)), 0.5 * self.length)

    def reversed(self):
        """The same chain traversed the other way."""
        return ArcSpline(self.end[::-1].copy(), (self.end_theta + math.pi)[::-1].copy(),
                         -self.curvature[::-1].copy(), self.length[::-1].copy())

    def roll(self, shift):
        """The same closed chain starting at arc ``shift``."""
        return ArcSpline(np.roll(self.start, -shift, axis=0), np.roll(self.theta, -shift),
                         np.roll(self.curvature, -shift), np.roll(self.length, -shift))

    def canonical(self):
        """The same closed chain starting at the arc whose start has the smallest polar angle in [0, 2 pi).

        A start within 1e-9 rad below the +x axis counts as on it, so a chain written from a start on
        the axis and read back with its last digit on the other side keeps its first arc.
        """
        ang = np.mod(np.arctan2(self.start[:, 1], self.start[:, 0]) + 1e-9, TWO_PI)
        return self.roll(int(np.argmin(ang)))

    def signed_area(self):
        r"""Area enclosed by a closed chain, positive counter-clockwise [m²].

        Notes
        -----
        Green's theorem: the polygon of the arc end points (shoelace) plus
        each arc's circular segment, :math:`(\Delta\theta - \sin\Delta\theta)/(2\kappa^2)`
        with the sign of the sweep (Gere & Goodno, *Mechanics of Materials*, 8th ed.,
        Appendix E, circular segment).
        """
        a, b = self.start, self.end
        poly = 0.5 * np.sum(_cross(a, b))
        sw = self.sweep
        with np.errstate(divide="ignore", invalid="ignore"):
            seg = np.where(self.straight, 0.0, (sw - np.sin(sw)) / (2.0 * self.curvature ** 2))
        return float(poly + np.sum(seg))

    def distance(self, q, k):
        """Distance of points ``q`` (m, 2) from arc(s) ``k`` (broadcast against ``q``) [m].

        The distance to the arc itself: to its circle where the point's
        direction from the centre falls inside the arc's sweep, else to the
        nearer end point; to the segment for a straight one.
        """
        q = np.asarray(q, dtype=float)
        k = np.asarray(k)
        p0 = self.start[k]
        p1 = self.end[k]
        theta0 = self.theta[k]
        kap = self.curvature[k]
        sw = self.sweep[k]
        straight = np.abs(sw) < STRAIGHT_SWEEP_RAD
        # straight: distance to the segment
        ab = p1 - p0
        L2 = np.einsum("...i,...i->...", ab, ab)
        t = np.clip(np.einsum("...i,...i->...", q - p0, ab) / np.where(L2 > 0, L2, 1.0), 0.0, 1.0)
        d_seg = np.linalg.norm(q - p0 - t[..., None] * ab, axis=-1)
        # arc: radial distance inside the sweep, else the nearer end point
        kk = np.where(straight, 1.0, kap)
        n = np.stack([-np.sin(theta0), np.cos(theta0)], axis=-1)
        c = p0 + n / kk[..., None]
        r0 = p0 - c
        rq = q - c
        ang = np.arctan2(_cross(r0, rq), np.einsum("...i,...i->...", r0, rq)) * np.sign(kk)
        inside = np.mod(ang, TWO_PI) <= np.abs(sw)
        d_circ = np.abs(np.linalg.norm(rq, axis=-1) - 1.0 / np.abs(kk))
        d_end = np.minimum(np.linalg.norm(q - p0, axis=-1), np.linalg.norm(q - p1, axis=-1))
        d_arc = np.where(inside, d_circ, d_end)
        return np.where(straight, d_seg, d_arc)

    @classmethod
    def from_polyline(cls, vertices, closed=True):
        """Straight segments through ``vertices`` (m, 2) (closing back to the first if ``closed``)."""
        v = np.asarray(vertices, dtype=float)
        b = np.roll(v, -1, axis=0) if closed else v[1:]
        a = v if closed else v[:-1]
        d = b - a
        return cls(a.copy(), np.arctan2(d[:, 1], d[:, 0]), np.zeros(len(a)), np.hypot(d[:, 0], d[:, 1]))

    @classmethod
    def concat(cls, parts):
        """One chain of several, in order."""
        return cls(np.vstack([p.start for p in parts]), np.concatenate([p.theta for p in parts]),
                   np.concatenate([p.curvature for p in parts]), np.concatenate([p.length for p in parts]))


def arc_from_tangent(p, theta, q):
    r"""The arc that leaves ``p`` along direction ``theta`` and ends at ``q``.

    Parameters
    ----------
    p, q : array_like, shape (..., 2)
        Start and end point [m].
    theta : array_like
        Tangent direction at ``p`` [rad].

    Returns
    -------
    curvature, length : ndarray
        Signed curvature [1/m] and arc length [m].

    Notes
    -----
    The tangent turns by twice the angle ``a`` between the start tangent and
    the chord ``w = q - p`` (tangent-chord angle), so

    .. math:: \Delta\theta = 2a,\quad L = \frac{|w|}{\mathrm{sinc}(a)},\quad \kappa = \Delta\theta / L,

    with :math:`a = \operatorname{atan2}(t \times w,\ t \cdot w)`; for
    ``a = 0`` this is the straight segment.
    """
    p = np.asarray(p, dtype=float)
    q = np.asarray(q, dtype=float)
    t = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
    w = q - p
    a = np.arctan2(_cross(t, w), np.einsum("...i,...i->...", t, w))
    length = np.linalg.norm(w, axis=-1) / _sinc(a)
    with np.errstate(invalid="ignore", divide="ignore"):
        kappa = np.where(length > 0, 2.0 * a / np.where(length > 0, length, 1.0), 0.0)
    return kappa, length


def arc_through(p, m, q):
    """The arc from ``p`` through ``m`` to ``q`` (three points, shape (..., 2)) as (theta, curvature, length).

    Parameters
    ----------
    p, m, q : array_like, shape (..., 2)
        Start, any interior point, end [m].

    Returns
    -------
    theta, curvature, length : ndarray
        Tangent direction at ``p`` [rad], signed curvature [1/m] (positive
        when p -> m -> q turns left), length [m].

    Notes
    -----
    The circle through three points has curvature :math:`\\kappa = 2 (m-p)\\times(q-m) /
    (|m-p|\\,|q-m|\\,|q-p|)` (the circumradius :math:`abc/4K`). The tangent at
    ``p`` makes with the chord ``p -> q`` the inscribed angle on the other
    arc (tangent-chord angle), i.e. pi minus the angle of triangle ``p m q``
    at ``m``; the arc sweeps twice that.
    """
    p, m, q = (np.asarray(x, dtype=float) for x in (p, m, q))
    a, b, c = m - p, q - m, q - p
    la, lb, lc = (np.linalg.norm(x, axis=-1) for x in (a, b, c))
    cr = _cross(a, b)
    kappa = 2.0 * cr / (la * lb * lc)
    # tangent at p: the chord direction turned back by half the sweep, and the sweep is twice
    # the tangent-chord angle = 2 * (pi - angle at m), signed
    angle_m = np.arctan2(np.abs(cr), -np.einsum("...i,...i->...", a, b))  # interior angle at m
    half = np.sign(cr) * (math.pi - angle_m)
    theta = np.arctan2(c[..., 1], c[..., 0]) - half
    length = lc / _sinc(half)
    return theta, kappa, length


def biarc(p0, theta0, p1, theta1):
    r"""The equal-tangent-length biarc from ``(p0, theta0)`` to ``(p1, theta1)``.

    Parameters
    ----------
    p0, p1 : array_like, shape (2,)
        End points [m].
    theta0, theta1 : float
        Tangent directions at the end points [rad].

    Returns
    -------
    ArcSpline
        Two arcs; the first starts at ``p0`` along ``theta0``, the second ends
        at ``p1`` along ``theta1``, and they meet with a common tangent.

    Notes
    -----
    With unit tangents :math:`t_0, t_1`, :math:`v = p_1 - p_0` and
    :math:`t = t_0 + t_1`, the tangent legs of equal length ``d`` end at
    :math:`q_0 = p_0 + d t_0` and :math:`q_1 = p_1 - d t_1`, and
    :math:`|q_1 - q_0| = 2d` gives

    .. math:: 2(1 - t_0\cdot t_1)\,d^2 + 2 (v\cdot t)\,d - v\cdot v = 0,\quad
              d = \frac{v\cdot v}{v\cdot t + \sqrt{(v\cdot t)^2 + 2(1 - t_0\cdot t_1)\,v\cdot v}}

    (the rationalised root, exact also for parallel tangents). The arcs meet
    at :math:`(q_0 + q_1)/2` with the tangent along :math:`q_1 - q_0` (Bolton 1975).
    """
    p0 = np.asarray(p0, dtype=float)
    p1 = np.asarray(p1, dtype=float)
    t0 = np.array([math.cos(theta0), math.sin(theta0)])
    t1 = np.array([math.cos(theta1), math.sin(theta1)])
    v = p1 - p0
    t = t0 + t1
    vt = float(v @ t)
    vv = float(v @ v)
    disc = vt * vt + 2.0 * (1.0 - float(t0 @ t1)) * vv
    den = vt + math.sqrt(max(disc, 0.0))
    if not den > 0.0:
        raise ValueError("biarc: the end tangents point away from each other (span too long for one biarc)")
    d = vv / den
    q0 = p0 + d * t0
    q1 = p1 - d * t1
    pm = 0.5 * (q0 + q1)
    tm = q1 - q0
    thm = math.atan2(tm[1], tm[0]) if float(tm @ tm) > 0.0 else float(theta0)
    # keep the joint tangent within half a turn of the start tangent (the arcs turn little)
    thm = float(theta0) + float(wrap_angle(thm - float(theta0)))
    k0, l0 = arc_from_tangent(p0, float(theta0), pm)
    k1, l1 = arc_from_tangent(pm, thm, p1)
    return ArcSpline(np.vstack([p0, pm]), np.array([float(theta0), thm]), np.array([float(k0), float(k1)]),
                     np.array([float(l0), float(l1)]))


def fit_biarcs(points, theta, tolerance, max_sweep=0.5 * math.pi, closed=True, curvature=None,
               curvature_tolerance=None):
    """Fit a G1 arc spline to a densely sampled smooth curve within ``tolerance`` (and a curvature band).

    Parameters
    ----------
    points : ndarray, shape (n, 2)
        Dense samples of the curve, in order [m]. For a closed curve the last
        sample may repeat the first (it is then dropped).
    theta : ndarray, shape (n,)
        Tangent direction of the curve at each sample [rad].
    tolerance : float
        Largest distance from any sample to the arc spline [m].
    max_sweep : float, default pi/2
        Largest tangent turn of one biarc [rad] (a full circle still needs
        a few; keeps every arc well inside its validity).
    closed : bool, default True
        Join the last sample back to the first.
    curvature : ndarray, shape (n,), optional
        Signed curvature of the curve at each sample [1/m].
    curvature_tolerance : float or ndarray, shape (n,), optional
        Largest difference allowed between the curvature of the arc that
        carries a sample (the nearer of the biarc's two) and ``curvature``
        there [1/m]. An arc spline's curvature is piecewise constant; a
        roller on it sees the curvature, so a bound on the distance alone
        leaves the follower's acceleration unbounded in between.

    Returns
    -------
    arcs : ArcSpline
        Two arcs per biarc, in order.
    knots : ndarray of int
        Indices of the samples where consecutive biarcs meet (the first is 0;
        for a closed curve the chain ends back at sample 0).
    deviation : float
        Largest distance from a sample to the biarc that spans it [m].
    curvature_deviation : float
        Largest curvature difference at a sample [1/m] (``nan`` without
        ``curvature``).

    Notes
    -----
    Greedy: from each knot, an exponential then a bisection search over the
    later samples finds the farthest one that a biarc reaches within the
    tolerance (Meek & Walton 1995 fit by subdivision; the greedy search gives
    fewer arcs for the same bound). The samples must be dense enough that the
    curve between two of them deviates from its chord by much less than the
    tolerance; :func:`balancecam.export_outline.arc_outline` verifies the
    result on a finer grid.
    """
    pts = np.asarray(points, dtype=float)
    th = np.unwrap(np.asarray(theta, dtype=float))
    n = len(pts)
    kap = None if curvature is None else np.asarray(curvature, dtype=float) * np.ones(n)
    ktol = None if kap is None else np.asarray(curvature_tolerance, dtype=float) * np.ones(n)
    if closed and np.allclose(pts[0], pts[-1], rtol=0.0, atol=1e-15 + 1e-12 * np.abs(pts).max()):
        pts, th = pts[:-1], th[:-1]
        kap, ktol = (None, None) if kap is None else (kap[:-1], ktol[:-1])
    n = len(pts)
    if n < 4:
        raise ValueError("fit_biarcs: need at least 4 samples")
    if closed:
        # one more sample, the first again, so a span may cross the seam; its tangent is the first's
        # plus the whole turns the tangent makes round the loop
        lap = TWO_PI * round((th[-1] + float(wrap_angle(th[0] - th[-1])) - th[0]) / TWO_PI)
        pts = np.vstack([pts, pts[:1]])
        th = np.append(th, th[0] + lap)
        if kap is not None:
            kap, ktol = np.append(kap, kap[0]), np.append(ktol, ktol[0])
    last = len(pts) - 1

    def make(i, j):
        return biarc(pts[i], th[i], pts[j], th[j])

    def error(i, j):
        """(distance, curvature difference, within both bounds) of the biarc over samples i..j."""
        if abs(th[j] - th[i]) > max_sweep:
            return math.inf, math.inf, False
        try:
            b = make(i, j)
        except ValueError:
            return math.inf, math.inf, False
        q = pts[i:j + 1]
        d0 = b.distance(q, np.zeros(len(q), dtype=int))
        d1 = b.distance(q, np.ones(len(q), dtype=int))
        dist = float(np.minimum(d0, d1).max())
        if kap is None:
            return dist, math.nan, dist <= tolerance
        dk = np.abs(np.where(d0 <= d1, b.curvature[0], b.curvature[1]) - kap[i:j + 1])
        return dist, float(dk.max()), dist <= tolerance and bool(np.all(dk <= ktol[i:j + 1]))

    def ok(i, j):
        return error(i, j)[2]

    knots = [0]
    i, guess = 0, 8
    while i < last:
        lo, hi = i + 1, min(last, i + 2 * guess)
        while hi < last and ok(i, hi):
            lo, hi = hi, min(last, i + 2 * (hi - i))
        if ok(i, hi):
            lo = hi
        else:
            while hi - lo > 1:
                mid = (lo + hi) // 2
                if ok(i, mid):
                    lo = mid
                else:
                    hi = mid
        guess = max(1, lo - i)
        i = lo
        knots.append(i)
    spans = list(zip(knots[:-1], knots[1:]))
    parts = [make(a, b) for a, b in spans]
    errs = [error(a, b) for a, b in spans]
    dev = max(e[0] for e in errs)
    kdev = math.nan if kap is None else max(e[1] for e in errs)
    kn = np.asarray(knots[:-1] if closed else knots)
    return ArcSpline.concat(parts), kn, dev, kdev


def joint_defects(arcs, closed=True):
    """Gaps and tangent jumps between consecutive arcs.

    Parameters
    ----------
    arcs : ArcSpline
    closed : bool, default True
        Include the joint from the last arc back to the first.

    Returns
    -------
    gap, kink : ndarray
        Distance from each arc's end to the next arc's start [m] and the
        tangent jump there, wrapped into [-pi, pi) [rad].
    """
    end, end_th = arcs.end, arcs.end_theta
    nxt = np.roll(np.arange(len(arcs)), -1) if closed else np.arange(1, len(arcs))
    cur = np.arange(len(arcs)) if closed else np.arange(len(arcs) - 1)
    gap = np.linalg.norm(arcs.start[nxt] - end[cur], axis=1)
    kink = wrap_angle(arcs.theta[nxt] - end_th[cur])
    return gap, kink


def chain_arcs(starts, mids, ends, tol):
    """Order loose arcs (each given by start, interior and end point) into one closed counter-clockwise chain.

    Parameters
    ----------
    starts, mids, ends : ndarray, shape (n, 2)
        Three points of each arc (or segment: any interior point on it) [m],
        in any order and either direction, as a reader finds them.
    tol : float
        Largest gap between an arc's end and the next arc's start [m].

    Returns
    -------
    ArcSpline
        The closed chain, counter-clockwise, starting with the arc whose
        start lies nearest to the +x axis (polar angle 0).

    Raises
    ------
    ValueError
        When the arcs do not form one closed loop within ``tol``.
    """
    s = np.asarray(starts, dtype=float)
    m = np.asarray(mids, dtype=float)
    e = np.asarray(ends, dtype=float)
    n = len(s)
    if n == 0:
        raise ValueError("chain_arcs: no arcs")
    used = np.zeros(n, dtype=bool)
    order, flip = [0], [False]
    used[0] = True
    cur = e[0]
    for _ in range(n - 1):
        ds = np.where(used, np.inf, np.linalg.norm(s - cur, axis=1))
        de = np.where(used, np.inf, np.linalg.norm(e - cur, axis=1))
        i_s, i_e = int(np.argmin(ds)), int(np.argmin(de))
        if ds[i_s] <= de[i_e]:
            k, f, gap = i_s, False, ds[i_s]
        else:
            k, f, gap = i_e, True, de[i_e]
        if gap > tol:
            raise ValueError(f"chain_arcs: a gap of {gap:.3g} between arcs (tolerance {tol:g}): the outline is not closed")
        used[k] = True
        order.append(k)
        flip.append(f)
        cur = s[k] if f else e[k]
    if np.linalg.norm(cur - s[0]) > tol:
        raise ValueError(f"chain_arcs: the outline does not close (gap {np.linalg.norm(cur - s[0]):.3g})")
    o = np.asarray(order)
    f = np.asarray(flip)
    a = np.where(f[:, None], e[o], s[o])
    b = np.where(f[:, None], s[o], e[o])
    th, kap, length = arc_through(a, m[o], b)
    straight = ~np.isfinite(kap) | (np.abs(kap * length) < STRAIGHT_SWEEP_RAD)
    d = b - a
    th = np.where(straight, np.arctan2(d[:, 1], d[:, 0]), th)
    kap = np.where(straight, 0.0, kap)
    length = np.where(straight, np.hypot(d[:, 0], d[:, 1]), length)
    arcs = ArcSpline(a, th, kap, length)
    if arcs.signed_area() < 0.0:
        arcs = arcs.reversed()
    return arcs.canonical()
