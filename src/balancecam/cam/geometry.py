"""Plate-cam geometry for a translating roller follower: pitch curve, pressure angle, curvature, cam surface.

Pure functions over NumPy arrays; every function the NLP uses (pitch curve,
pressure angle, curvature, cam surface) also accepts CasADi SX/MX through
:func:`balancecam._backend.ops`. :func:`profile_check` samples a lift law
finely and reports every geometric constraint value (numbers only).

Conventions (see ``docs/cam.md``)
---------------------------------
* Cam angle ``phi`` [rad] = crank angle ``theta`` / ``gear_ratio``; ``phi = 0``
  is the crank's 0 (TDC at the start of intake).
* Kinematic inversion (thesis Eq. 108-109): in the cam's own frame the follower
  axis for cam angle ``phi`` points along the polar angle ``phi``,
  ``u(phi) = (cos phi, sin phi)``; ``v(phi) = (-sin phi, cos phi)`` is ``u``
  turned +90 deg. The follower therefore meets increasing polar angles of the
  cam: seen from the face drawn in the cam frame, the cam turns clockwise.
* Lift ``s(phi)`` [m] is measured along the follower axis from the position at
  which the pitch radius equals the base pitch radius ``R0`` (lift may be
  negative: the thesis' cam dips below its initial radius). With offset ``e``
  (the follower axis passes at distance ``e`` from the cam centre, ``e > 0``
  towards ``+v``), the roller centre (pitch point) is
  ``P = d u + e v`` with ``d = sqrt(R0^2 - e^2) + s``.
* Derivatives ``s1, s2, s3`` are d/dphi, d2/dphi2, d3/dphi3 [m/rad^k].
* Curvatures are signed: positive where the curve is convex (bulges outward).
"""

from __future__ import annotations

import math

import numpy as np

from .._backend import ops

TWO_PI = 2.0 * math.pi


# ---------------------------------------------------------------------------
# angle conventions
# ---------------------------------------------------------------------------


def cam_angle(crank_angle, gear_ratio):
    """Cam angle from crank angle, ``phi = theta / gear_ratio``.

    Parameters
    ----------
    crank_angle : array_like
        Crank angle [rad], 0 = TDC at the start of intake.
    gear_ratio : float
        Crank turns per cam turn [-] (2 for a four-stroke).

    Returns
    -------
    array_like
        Cam angle [rad].
    """
    return crank_angle / gear_ratio


def crank_angle(cam_angle_, gear_ratio):
    """Crank angle from cam angle, ``theta = gear_ratio * phi`` [rad]."""
    return cam_angle_ * gear_ratio


def _along(base_radius, offset):
    """Distance ``sqrt(R0^2 - e^2)`` of the zero-lift pitch point along the axis [m]."""
    return ops(base_radius, offset).sqrt(base_radius * base_radius - offset * offset)


# ---------------------------------------------------------------------------
# pitch curve, pressure angle, curvature, cam surface
# ---------------------------------------------------------------------------


def pitch_point(phi, s, base_radius, offset=0.0):
    r"""Roller-centre (pitch-curve) point in the cam frame.

    Parameters
    ----------
    phi : array_like or casadi
        Cam angle [rad].
    s : array_like or casadi
        Lift [m].
    base_radius : float or casadi
        Base pitch radius ``R0``: pitch radius at zero lift [m].
    offset : float, default 0
        Follower offset ``e`` [m]; ``|e| < R0``.

    Returns
    -------
    x, y : array_like or casadi
        Pitch point [m].

    Notes
    -----
    :math:`P = d\,u(\varphi) + e\,v(\varphi)`, :math:`d = \sqrt{R_0^2-e^2} + s`.
    For ``e = 0`` this is thesis Eq. 108-109 with ``r_cam = R0 + s`` and
    :math:`\varphi = \theta_{crank}/2`.
    """
    o = ops(phi, s, base_radius, offset)
    d = _along(base_radius, offset) + s
    c, sn = o.cos(phi), o.sin(phi)
    return d * c - offset * sn, d * sn + offset * c


def pitch_radius(s, base_radius, offset=0.0):
    r"""Distance of the roller centre from the cam centre [m].

    Parameters
    ----------
    s : array_like or casadi
        Lift [m].
    base_radius : float
        Base pitch radius ``R0`` [m].
    offset : float, default 0
        Follower offset ``e`` [m].

    Returns
    -------
    array_like or casadi
        :math:`R = \sqrt{d^2 + e^2}` [m]; equals ``R0 + s`` for a radial follower
        (the thesis' ``r_cam``).
    """
    d = _along(base_radius, offset) + s
    return ops(d, offset).sqrt(d * d + offset * offset)


def pitch_tangent(s, s1, base_radius, offset=0.0):
    r"""Tangent ``dP/dphi`` of the pitch curve in the follower's frame [m/rad].

    Parameters
    ----------
    s : array_like or casadi
        Lift [m].
    s1 : array_like or casadi
        ds/dphi [m/rad].
    base_radius : float or casadi
        Base pitch radius ``R0`` [m].
    offset : float, default 0
        Follower offset ``e`` [m].

    Returns
    -------
    along, across : array_like or casadi
        Components of :math:`P' = (s' - e)\,u + d\,v` along the follower axis
        ``u`` (:math:`s' - e`) and across it (:math:`d = \sqrt{R_0^2 - e^2} + s`)
        [m/rad]. The pressure angle is the tangent's angle from ``v``,
        :math:`\tan\psi = (s' - e)/d` (:func:`pressure_angle`; the mechanism's
        forces use the tangent itself, :func:`balancecam.mechanism.tan_pressure_angle`).
    """
    return s1 - offset, _along(base_radius, offset) + s


def pressure_angle(s, s1, base_radius, offset=0.0):
    r"""Pressure angle of a translating roller follower [rad], signed.

    Parameters
    ----------
    s : array_like or casadi
        Lift [m].
    s1 : array_like or casadi
        ds/dphi [m/rad].
    base_radius : float
        Base pitch radius ``R0`` [m].
    offset : float, default 0
        Follower offset ``e`` [m], positive towards ``+v`` (the direction in
        which the contact travels over the cam), which lowers the pressure
        angle while rising.

    Returns
    -------
    array_like or casadi
        :math:`\psi`, positive while the follower rises (s1 > e) [rad].

    Notes
    -----
    Norton, *Design of Machinery*, ch. 8 (pressure angle of an offset
    translating roller follower):

    .. math:: \tan\psi = \frac{s' - e}{\sqrt{R_0^2 - e^2} + s}

    For ``e = 0`` this is :math:`\tan\psi = s'/r_{cam}`, the thesis' Eq. 104
    with :math:`T_{cam} = F_s\,s'` (virtual work).
    """
    along, across = pitch_tangent(s, s1, base_radius, offset)
    return ops(s, s1).arctan2(along, across)


def pitch_curvature(s, s1, s2, base_radius, offset=0.0):
    r"""Signed curvature of the pitch curve [1/m], positive where convex.

    Parameters
    ----------
    s, s1, s2 : array_like or casadi
        Lift [m] and its first two derivatives [m/rad, m/rad^2].
    base_radius : float
        Base pitch radius ``R0`` [m].
    offset : float, default 0
        Follower offset ``e`` [m].

    Returns
    -------
    array_like or casadi
        :math:`\kappa_p` [1/m]. Smooth everywhere (no division by zero at
        inflections), so it is the form to constrain in an NLP.

    Notes
    -----
    With :math:`P' = (s'-e)\,u + d\,v` and :math:`P'' = (s''-d)\,u + (2s'-e)\,v`,

    .. math:: \kappa_p = \frac{d^2 + (s'-e)(2s'-e) - d\,s''}{\left((s'-e)^2 + d^2\right)^{3/2}}

    For ``e = 0`` this is the polar-curve formula
    :math:`\kappa = (r^2 + 2r'^2 - r r'')/(r^2 + r'^2)^{3/2}`.
    """
    d = _along(base_radius, offset) + s
    a = s1 - offset
    num = d * d + a * (2.0 * s1 - offset) - d * s2
    den2 = a * a + d * d
    return num / (den2 * ops(den2).sqrt(den2))


def pitch_curvature_radius(s, s1, s2, base_radius, offset=0.0):
    """Signed radius of curvature of the pitch curve, ``1/kappa_p`` [m].

    Infinite at inflections; use :func:`pitch_curvature` or
    :func:`undercut_margin` inside an NLP. Parameters as :func:`pitch_curvature`.
    """
    return 1.0 / pitch_curvature(s, s1, s2, base_radius, offset)


def surface_curvature_radius(s, s1, s2, base_radius, roller_radius, offset=0.0):
    r"""Signed radius of curvature of the cam surface [m].

    Parameters
    ----------
    s, s1, s2 : array_like or casadi
        Lift [m] and derivatives [m/rad, m/rad^2].
    base_radius : float
        Base pitch radius ``R0`` [m].
    roller_radius : float
        Roller radius [m].
    offset : float, default 0
        Follower offset ``e`` [m].

    Returns
    -------
    array_like or casadi
        :math:`\rho_s = \rho_p - r_r` [m]. Positive: convex surface with that
        radius. Negative with :math:`\rho_p < 0`: concave, radius
        :math:`|\rho_s| = |\rho_p| + r_r` (the roller always fits). Negative with
        :math:`\rho_p > 0` (``0 < rho_p < r_r``): the offset curve has a cusp
        or loop, i.e. the cam is undercut (see :func:`undercut_margin`).
    """
    return pitch_curvature_radius(s, s1, s2, base_radius, offset) - roller_radius


def undercut_margin(s, s1, s2, base_radius, roller_radius, offset=0.0, min_radius=0.0):
    r"""Smooth undercut constraint value, ``>= 0`` means no undercut [-].

    Parameters
    ----------
    s, s1, s2 : array_like or casadi
        Lift [m] and derivatives.
    base_radius : float
        Base pitch radius ``R0`` [m].
    roller_radius : float
        Roller radius [m].
    offset : float, default 0
        Follower offset ``e`` [m].
    min_radius : float, default 0
        Smallest convex cam-surface radius of curvature wanted [m].

    Returns
    -------
    array_like or casadi
        :math:`g = 1 - (r_r + \rho_{min})\,\kappa_p`.

    Notes
    -----
    Where the pitch curve is convex, :math:`\rho_s = \rho_p - r_r \ge \rho_{min}`
    is :math:`\kappa_p (r_r + \rho_{min}) \le 1`; where it is concave
    (:math:`\kappa_p \le 0`) the condition holds automatically. The form has no
    division and stays smooth through inflections.
    """
    k = pitch_curvature(s, s1, s2, base_radius, offset)
    return 1.0 - (roller_radius + min_radius) * k


def cam_surface(phi, s, s1, base_radius, roller_radius, offset=0.0):
    r"""Cam-surface (contact) point in the cam frame [m].

    Parameters
    ----------
    phi : array_like or casadi
        Cam angle [rad].
    s, s1 : array_like or casadi
        Lift [m] and ds/dphi [m/rad].
    base_radius : float
        Base pitch radius ``R0`` [m].
    roller_radius : float
        Roller radius [m].
    offset : float, default 0
        Follower offset ``e`` [m].

    Returns
    -------
    x, y : array_like or casadi
        Contact point [m]: the pitch point moved by ``roller_radius`` along the
        inward unit normal of the pitch curve.

    Notes
    -----
    The outward normal is :math:`N = d\,u - (s'-e)\,v`, which makes the angle
    :math:`-\psi` with the follower axis, so

    .. math:: C = P - r_r\,(\cos(\varphi - \psi), \sin(\varphi - \psi))

    which for ``e = 0`` is thesis Eq. 110-111 (with :math:`\varphi = \theta/2`).
    """
    o = ops(phi, s, s1)
    psi = pressure_angle(s, s1, base_radius, offset)
    px, py = pitch_point(phi, s, base_radius, offset)
    return (px - roller_radius * o.cos(phi - psi),
            py - roller_radius * o.sin(phi - psi))


# ---------------------------------------------------------------------------
# profile check (numbers)
# ---------------------------------------------------------------------------


def profile_check(lift, base_radius, roller_radius, offset=0.0, gear_ratio=2.0, n_samples=3600):
    """Every geometric constraint value of a cam, from a lift law sampled finely.

    Parameters
    ----------
    lift : callable
        ``lift(phi) -> (s, s1, s2, ...)`` [m, m/rad, m/rad^2], e.g. :class:`balancecam.cam.PeriodicLift`.
    base_radius : float
        Base pitch radius ``R0`` [m].
    roller_radius : float
        Roller radius [m].
    offset : float, default 0
        Follower offset ``e`` [m].
    gear_ratio : float, default 2
        Crank turns per cam turn [-], only for reporting crank angles.
    n_samples : int, default 3600
        Samples per cam turn.

    Returns
    -------
    dict
        ``max_abs_pressure_angle_deg`` and its ``..._at_cam_deg``;
        ``min_pitch_radius_m`` (prime circle) and ``max_pitch_radius_m``;
        ``base_circle_radius_m`` (smallest cam-surface radius) with its cam and
        crank angle, ``outer_radius_m``; ``min_convex_surface_curvature_radius_m``
        (over convex parts; ``inf`` if none); ``min_concave_surface_curvature_radius_m``;
        ``min_undercut_margin`` (:func:`undercut_margin`, must be > 0);
        ``undercut`` (bool); ``lift_min_m``, ``lift_max_m``, ``min_along_axis_m``
        (``d``, must stay > 0).
    """
    phi = TWO_PI * np.arange(int(n_samples)) / int(n_samples)
    s, s1, s2 = (np.asarray(v, dtype=float) for v in lift(phi)[:3])
    psi = pressure_angle(s, s1, base_radius, offset)
    kp = pitch_curvature(s, s1, s2, base_radius, offset)
    margin = 1.0 - roller_radius * kp
    rp = pitch_radius(s, base_radius, offset)
    cx, cy = cam_surface(phi, s, s1, base_radius, roller_radius, offset)
    rc = np.hypot(cx, cy)
    convex = kp > 0
    with np.errstate(divide="ignore"):
        rho_s = 1.0 / kp - roller_radius
    i_psi = int(np.argmax(np.abs(psi)))
    i_min = int(np.argmin(rc))
    return {
        "max_abs_pressure_angle_deg": float(np.degrees(np.abs(psi[i_psi]))),
        "max_abs_pressure_angle_at_cam_deg": float(np.degrees(phi[i_psi])),
        "min_pitch_radius_m": float(rp.min()),
        "max_pitch_radius_m": float(rp.max()),
        "base_circle_radius_m": float(rc[i_min]),
        "base_circle_at_cam_deg": float(np.degrees(phi[i_min])),
        "base_circle_at_crank_deg": float(np.degrees(phi[i_min]) * gear_ratio),
        "outer_radius_m": float(rc.max()),
        "min_convex_surface_curvature_radius_m": float(rho_s[convex & (margin > 0)].min())
        if np.any(convex & (margin > 0)) else math.inf,
        "min_concave_surface_curvature_radius_m": float(np.abs(rho_s[~convex]).min())
        if np.any(~convex) else math.inf,
        "min_undercut_margin": float(margin.min()),
        "undercut": bool(margin.min() <= 0.0 or (_along(base_radius, offset) + s).min() <= 0.0),
        "lift_min_m": float(s.min()),
        "lift_max_m": float(s.max()),
        "min_along_axis_m": float((_along(base_radius, offset) + s).min()),
    }
