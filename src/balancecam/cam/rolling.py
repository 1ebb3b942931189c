r"""The lift a translating roller follower takes from an exported cam outline (arcs, segments or a spline).

A cut file is checked by what the roller does on it, not by how far its curve
lies from the design: the roller centre stays at distance ``r_r`` from the
surface, so it follows the *offset* of the exported curve (the pitch curve),
and the follower lift is where the follower axis meets that offset. Its second
derivative times the cam speed squared is the follower acceleration the
spring and the contact see.

Pieces (closed forms)
---------------------
For an outline of circular arcs and straight segments the offset is again
made of arcs and segments, and the lift over each piece has a closed form
(frame and signs of :mod:`balancecam.cam.geometry`: follower axis along
``u(phi) = (cos phi, sin phi)``, offset ``e`` along ``v``, pitch point
``P = d u + e v``, lift ``s = d - sqrt(R0^2 - e^2)``):

* an arc of signed curvature ``kappa`` about centre ``c`` offsets to the arc
  of signed radius :math:`R_p = 1/\kappa + r_r` about the same centre; with
  :math:`c_u = c\cdot u`, :math:`c_v = c\cdot v` and :math:`g = e - c_v`,

  .. math:: d(\varphi) = c_u + \operatorname{sign}(R_p)\sqrt{R_p^2 - g^2}

  (the eccentric circle: the roller centre stays at ``R + r_r`` from the
  circle's centre, so for ``e = 0`` and ``c = (epsilon, 0)`` this is the
  slider-crank displacement with crank ``epsilon`` and rod ``R + r_r``,
  Heywood, *Internal Combustion Engine Fundamentals*, McGraw-Hill, 1988,
  Eq. 2.5);
* a segment with direction ``T`` offsets to a parallel segment; with
  :math:`p_u, p_v` the offset start in the follower frame and
  :math:`T_u = \cos(\theta - \varphi)`, :math:`T_v = \sin(\theta - \varphi)`,
  :math:`d = p_u + (e - p_v) T_u / T_v`;
* where the tangent jumps (a polyline's vertex, convex), the roller rolls
  round the vertex: an arc of radius ``r_r`` about the vertex.

The roller rests on whichever piece holds it highest: the lift is the largest
``d`` over all pieces whose contact falls inside the piece, which is the
envelope of the roller over the whole outline (at a concave polyline vertex
the two neighbouring segments both touch the roller and the lift has a kink).
The derivatives ``d'`` and ``d''`` of each piece are differentiated in closed
form (``c_u' = c_v``, ``c_v' = -c_u``).

Spline outlines
---------------
A spline's offset has no closed form; :func:`roll_parametric` takes the curve
and its first three parameter derivatives and differentiates the offset
point :math:`P = C + r_r N` by the chain rule (local offset: valid where the
outline has no undercut, which the design checks).

References
----------
Norton, R. L., *Cam Design and Manufacturing Handbook*, 2nd ed., Industrial
Press, 2009 (the pitch curve of a roller follower as the offset of the cam
contour by the roller radius; chapter not checked here). Farouki, R. T.,
Neff, C. A., "Analytic properties of plane offset curves", *Comput. Aided
Geom. Des.* 7 (1990) 83-99 (the offset of a circle is a concentric circle of
curvature :math:`\kappa/(1 + r\kappa)`; offsets of a G1 curve are G1).
"""

from __future__ import annotations

import math

import numpy as np

from .biarc import TWO_PI, ArcSpline, wrap_angle

CORNER_RAD = 1e-9
"""A tangent jump larger than this [rad] at a joint is a corner the roller rolls round (a G1 joint
read back from a file carries rounding of about 1e-12 rad)."""
SLOPE_JUMP_M_PER_RAD = 1e-7
"""A change of s' at a change of carrying piece beyond what s'' accounts for, larger than this
[m/rad], is a kink of the lift: its acceleration is the slope change over the step (an impulse,
smeared). 1e-7 m/rad is a velocity jump of 19 um/s at a cam speed of 188 rad/s (3600 rpm crank,
gear 2); a G1 outline read back from a file leaves about 1e-12 m/rad, and the curvature of the
pieces over one step of 0.01 deg adds about 1e-9."""
SPAN_EPS_RAD = 2e-9
"""Tolerance on a piece's angular span [rad], so that both pieces hold the contact at their joint: more
than :data:`CORNER_RAD`, so a joint whose tangent jump is too small to count as a corner leaves no gap
(a 2e-9 rad overlap moves the lift by about r (2e-9)^2, nothing)."""
SPAN_EPS_M = 1e-9
"""The same for the ends of a straight segment [m]."""


def _pieces(arcs, roller_radius):
    """Offset pieces of a closed counter-clockwise chain: (circles, lines).

    circles: centre (m, 2), signed pitch radius R_p, normal-angle span start a0 and signed sweep.
    lines: offset start (m, 2), direction theta, length.
    """
    rr = float(roller_radius)
    arc = ~arcs.straight
    c = arcs.centre[arc]
    rp = 1.0 / arcs.curvature[arc] + rr
    a0 = arcs.theta[arc] - 0.5 * math.pi  # outward normal at the start
    sw = arcs.sweep[arc]
    # corners: convex tangent jumps at the joints, rolled round on the roller's own radius
    ends = arcs.end
    jump = wrap_angle(np.roll(arcs.theta, -1) - arcs.end_theta)
    corner = jump > CORNER_RAD
    c = np.vstack([c, ends[corner]])
    rp = np.concatenate([rp, np.full(int(corner.sum()), rr)])
    a0 = np.concatenate([a0, arcs.end_theta[corner] - 0.5 * math.pi])
    sw = np.concatenate([sw, jump[corner]])
    lin = arcs.straight
    th = arcs.theta[lin]
    nout = np.column_stack([np.sin(th), -np.cos(th)])
    p = arcs.start[lin] + rr * nout
    return (c, rp, a0, sw), (p, th, arcs.length[lin])


def _circle_lift(c, rp, a0, sw, phi, offset):
    """(valid, d, d', d'') of circle pieces (m,) at cam angles phi (n,), shape (m, n)."""
    cp, sp = np.cos(phi)[None, :], np.sin(phi)[None, :]
    cx, cy = c[:, :1], c[:, 1:]
    cu = cx * cp + cy * sp
    cv = -cx * sp + cy * cp
    R = rp[:, None]
    g = offset - cv
    sb = g / R
    ok = np.abs(sb) <= 1.0
    w = np.sign(R) * np.sqrt(np.clip(R * R - g * g, 0.0, None))  # R cos(beta), cos(beta) >= 0
    beta = np.arcsin(np.clip(sb, -1.0, 1.0))
    # the contact's outward normal angle is phi + beta; inside the piece's span?
    rel = np.mod((phi[None, :] + beta - a0[:, None]) * np.sign(sw)[:, None] + SPAN_EPS_RAD, TWO_PI)
    ok &= rel <= np.abs(sw)[:, None] + 2.0 * SPAN_EPS_RAD
    ok &= np.abs(w) > 0.0
    ws = np.where(ok, w, 1.0)
    g1 = cu            # g' = -cv' = cu
    g2 = cv            # g'' = cu' = cv
    w1 = -g * g1 / ws
    w2 = -(g1 * g1 + g * g2 + w1 * w1) / ws
    d = cu + w
    d1 = cv + w1
    d2 = -cu + w2
    return ok, d, d1, d2


def _line_lift(p, th, length, phi, offset):
    """(valid, d, d', d'') of offset segments (m,) at cam angles phi (n,), shape (m, n)."""
    cp, sp = np.cos(phi)[None, :], np.sin(phi)[None, :]
    px, py = p[:, :1], p[:, 1:]
    pu = px * cp + py * sp
    pv = -px * sp + py * cp
    rel = th[:, None] - phi[None, :]
    tu, tv = np.cos(rel), np.sin(rel)
    ok = tv > 1e-12  # outward normal (sin th, -cos th) has u-component tv: it must face the follower
    tvs = np.where(ok, tv, 1.0)
    f = offset - pv
    sigma = f / tvs
    ok &= (sigma >= -SPAN_EPS_M) & (sigma <= length[:, None] + SPAN_EPS_M)
    q = tu / tvs
    d = pu + f * q
    d1 = pv + pu * q + f / tvs ** 2
    d2 = -pu + pv * q + 2.0 * pu / tvs ** 2 + 2.0 * f * tu / tvs ** 3
    return ok, d, d1, d2


def _axis_angle(P, offset):
    """Cam angle at which a pitch point P (..., 2) lies on the follower axis [rad] (not wrapped)."""
    d = np.sqrt(np.maximum(np.einsum("...i,...i->...", P, P) - offset * offset, 0.0))
    return np.arctan2(P[..., 1], P[..., 0]) - np.arctan2(offset, d)


def _windows(circles, lines, offset, margin):
    """Cam-angle window [lo, hi] of each piece (circles first): where its contact can carry the roller."""
    c, rp, a0, sw = circles
    p, th, ln = lines
    a = a0[:, None] + sw[:, None] * np.linspace(0.0, 1.0, 5)[None, :]
    pc = c[:, None, :] + rp[:, None, None] * np.stack([np.cos(a), np.sin(a)], axis=-1)
    t = np.stack([np.cos(th), np.sin(th)], axis=-1)
    pl = p[:, None, :] + ln[:, None, None] * np.linspace(0.0, 1.0, 3)[None, :, None] * t[:, None, :]
    out = []
    for pts in (pc, pl):
        if len(pts) == 0:
            out.append(np.zeros((0, 2)))
            continue
        ang = np.unwrap(_axis_angle(pts, offset), axis=1)
        out.append(np.column_stack([ang.min(axis=1) - margin, ang.max(axis=1) + margin]))
    return np.vstack(out)


def roll_arcs(arcs, roller_radius, offset, base_radius, phi, window_margin=0.05):
    r"""Follower lift on a closed outline of arcs and segments, and its derivatives.

    Parameters
    ----------
    arcs : ArcSpline
        Closed outline, counter-clockwise (material on the left), in the cam
        frame [m].
    roller_radius : float
        r_r [m].
    offset : float
        Follower offset e [m].
    base_radius : float
        Base pitch radius R0 [m] (lift 0 at pitch radius R0).
    phi : ndarray
        Cam angles [rad], increasing.
    window_margin : float, default 0.05
        Each piece is evaluated at the cam angles between those at which its
        end points' offsets meet the follower axis, widened by this [rad].
        (A piece can carry the roller only there; the margin covers the
        contact running a little past a piece's ends before the next takes
        over, at a kink.)

    Returns
    -------
    dict
        ``lift_m`` s, ``lift1_m_per_rad`` s' and ``lift2_m_per_rad2`` s'' of the
        piece that carries the roller, ``piece`` (its index), and
        ``accel_m_per_rad2``: s'', except at a kink of the lift (a change of
        carrying piece where s' jumps by more than :data:`SLOPE_JUMP_M_PER_RAD`
        beyond what s'' accounts for: a concave polyline vertex, a tangent
        jump in the file), where it is the slope change over the step,
        :math:`(s'_{i+1} - s'_i)/\Delta\varphi`, a spike that grows as the step
        shrinks (the impulse it is); ``max_slope_jump_m_per_rad``: the largest
        such excess (about 0 for a G1 outline).

    Notes
    -----
    See the module docstring for the pieces' closed forms. The lift is the
    largest ``d`` over all pieces whose contact point lies inside the piece.
    """
    phi = np.asarray(phi, dtype=float)
    circles, lines = _pieces(arcs, roller_radius)
    c, rp, a0, sw = circles
    p, th, ln = lines
    if np.any(np.abs(rp) < 1e-15):
        raise ValueError("roll_arcs: a concave arc as tight as the roller (undercut)")
    win = _windows(circles, lines, offset, window_margin)
    n = len(phi)
    d = np.full(n, -np.inf)
    d1 = np.zeros(n)
    d2 = np.zeros(n)
    piece = np.full(n, -1)
    nc = len(rp)
    for k, (lo, hi) in enumerate(win):
        idx = np.flatnonzero(np.mod(phi - lo, TWO_PI) <= hi - lo) if hi - lo < TWO_PI else np.arange(n)
        if idx.size == 0:
            continue
        ph = phi[idx]
        if k < nc:
            ok, dk, dk1, dk2 = _circle_lift(c[k:k + 1], rp[k:k + 1], a0[k:k + 1], sw[k:k + 1], ph, offset)
        else:
            j = k - nc
            ok, dk, dk1, dk2 = _line_lift(p[j:j + 1], th[j:j + 1], ln[j:j + 1], ph, offset)
        better = ok[0] & (dk[0] > d[idx])
        sel = idx[better]
        d[sel] = dk[0][better]
        d1[sel] = dk1[0][better]
        d2[sel] = dk2[0][better]
        piece[sel] = k
    if not np.all(np.isfinite(d)):
        raise ValueError("roll_arcs: the follower axis misses the outline at some cam angle (not closed round "
                         "the cam centre?)")
    s = d - math.sqrt(base_radius ** 2 - offset ** 2)
    acc = d2.copy()
    jump = 0.0
    step = np.diff(phi)
    change = np.flatnonzero(piece[1:] != piece[:-1])
    if change.size:
        # where the carrying piece changes, s' changes over the step by at most the larger s'' times the
        # step if the lift is C1 there (a G1 joint); more is a tangent jump of the lift (a kink)
        ds1 = d1[change + 1] - d1[change]
        excess = np.abs(ds1) - np.maximum(np.abs(d2[change]), np.abs(d2[change + 1])) * step[change]
        jump = float(max(0.0, excess.max()))
        kink = excess > SLOPE_JUMP_M_PER_RAD
        acc[change[kink]] = ds1[kink] / step[change[kink]]
    return {"lift_m": s, "lift1_m_per_rad": d1, "lift2_m_per_rad2": d2, "piece": piece,
            "accel_m_per_rad2": acc, "max_slope_jump_m_per_rad": jump}


def roll_polyline(vertices, roller_radius, offset, base_radius, phi):
    """:func:`roll_arcs` on a closed polyline (chords), vertices (m, 2) counter-clockwise [m]."""
    return roll_arcs(ArcSpline.from_polyline(vertices), roller_radius, offset, base_radius, phi)


def roll_parametric(c0, c1, c2, c3, roller_radius, offset, base_radius):
    r"""Follower lift along a smooth outline given by samples of a parametric curve and its derivatives.

    Parameters
    ----------
    c0, c1, c2, c3 : ndarray, shape (n, 2)
        The outline C(t) and dC/dt, d²C/dt², d³C/dt³ at increasing
        parameters t, counter-clockwise [m, m per unit t^k].
    roller_radius, offset, base_radius : float
        r_r, e, R0 [m].

    Returns
    -------
    dict
        ``phi_rad`` (cam angle at which each sample carries the roller),
        ``lift_m``, ``lift1_m_per_rad``, ``lift2_m_per_rad2``, and
        ``monotonic`` (the cam angle increases along the curve: no loop in
        the offset).

    Notes
    -----
    With unit tangent :math:`T = C'/|C'|`, signed curvature
    :math:`\kappa = C'\times C''/|C'|^3` and outward normal ``N`` (``T``
    turned -90 deg), the pitch point and its derivatives are

    .. math:: P = C + r_r N,\quad P' = (1 + r_r\kappa)\,C',\quad
              P'' = (1 + r_r\kappa)\,C'' + r_r\kappa'\,C',

    :math:`\kappa' = C'\times C'''/|C'|^3 - 3\,(C'\times C'')(C'\cdot C'')/|C'|^5`.
    The pitch point reaches the follower axis at
    :math:`\varphi = \operatorname{atan2}(P_y, P_x) - \operatorname{atan2}(e, d)`
    with :math:`d = \sqrt{|P|^2 - e^2}`, and the lift's derivatives follow by
    the chain rule, :math:`s' = d'/\varphi'`,
    :math:`s'' = (d''\varphi' - d'\varphi'')/\varphi'^3`.
    """
    c0, c1, c2, c3 = (np.asarray(x, dtype=float) for x in (c0, c1, c2, c3))
    rr, e = float(roller_radius), float(offset)
    sp2 = np.einsum("ij,ij->i", c1, c1)
    sp = np.sqrt(sp2)
    x12 = c1[:, 0] * c2[:, 1] - c1[:, 1] * c2[:, 0]
    x13 = c1[:, 0] * c3[:, 1] - c1[:, 1] * c3[:, 0]
    d12 = np.einsum("ij,ij->i", c1, c2)
    kap = x12 / (sp2 * sp)
    kap1 = x13 / (sp2 * sp) - 3.0 * x12 * d12 / (sp2 * sp2 * sp)
    t = c1 / sp[:, None]
    nout = np.column_stack([t[:, 1], -t[:, 0]])
    P = c0 + rr * nout
    f = 1.0 + rr * kap
    P1 = f[:, None] * c1
    P2 = f[:, None] * c2 + (rr * kap1)[:, None] * c1
    rho2 = np.einsum("ij,ij->i", P, P)
    pp1 = np.einsum("ij,ij->i", P, P1)
    d = np.sqrt(rho2 - e * e)
    dd1 = pp1 / d
    dd2 = (np.einsum("ij,ij->i", P1, P1) + np.einsum("ij,ij->i", P, P2) - dd1 * dd1) / d
    xp1 = P[:, 0] * P1[:, 1] - P[:, 1] * P1[:, 0]
    xp2 = P[:, 0] * P2[:, 1] - P[:, 1] * P2[:, 0]
    g1 = xp1 / rho2
    g2 = xp2 / rho2 - 2.0 * xp1 * pp1 / rho2 ** 2
    de1 = -e * dd1 / rho2
    de2 = -e * (dd2 * rho2 - 2.0 * dd1 * pp1) / rho2 ** 2
    phi = np.unwrap(np.arctan2(P[:, 1], P[:, 0]) - np.arctan2(e, d))
    f1 = g1 - de1
    f2 = g2 - de2
    s1 = dd1 / f1
    s2 = (dd2 * f1 - dd1 * f2) / f1 ** 3
    return {"phi_rad": phi, "lift_m": d - math.sqrt(base_radius ** 2 - e * e), "lift1_m_per_rad": s1,
            "lift2_m_per_rad2": s2, "monotonic": bool(np.all(f1 > 0.0))}
