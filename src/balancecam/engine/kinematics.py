"""Slider-crank kinematics, exact and in the thesis' series form (Eq. 49–52, 7, 17).

``x`` is the distance from the crank axis to the piston pin along the cylinder
axis (Fig. 43), θ the crank angle from TDC, r the crank radius, l the rod
length and λ = r/l. The exact relations follow from the triangle
crank–rod–cylinder axis:

.. math::

    x = r\\cos\\theta + \\sqrt{l^2 - r^2\\sin^2\\theta}, \\qquad
    \\sin\\beta = \\lambda \\sin\\theta ,

with β the rod angle. The thesis uses the two-term series (Eq. 49–51)

.. math::

    x \\approx l - \\frac{r^2}{4l} + r\\left(\\cos\\theta + \\frac{\\lambda}{4}\\cos 2\\theta\\right),

whose error is :math:`-r\\lambda^3\\sin^4\\theta/8 + O(r\\lambda^5)`
(:func:`series_error`). Every function takes ``method="exact"`` or
``"series"``; derivatives are with respect to crank angle (multiply by ω, ω²
for velocity and, at constant speed, acceleration).

All functions accept NumPy arrays or CasADi symbols for θ.
"""

from __future__ import annotations

import math

import numpy as np

from .._backend import ops

METHODS = ("exact", "series")


def _check(method):
    if method not in METHODS:
        raise ValueError(f"unknown kinematics method {method!r}; use one of {METHODS}")


def piston_position(theta_rad, crank_radius_m, rod_length_m, method="exact"):
    """Piston-pin distance from the crank axis, x (thesis Eq. 49).

    Parameters
    ----------
    theta_rad : array_like or casadi expression
        Crank angle from TDC [rad].
    crank_radius_m : float
        Crank radius r [m].
    rod_length_m : float
        Connecting-rod length l [m].
    method : {"exact", "series"}

    Returns
    -------
    x : same type as ``theta_rad`` [m]

    Notes
    -----
    exact: :math:`x = r\\cos\\theta + \\sqrt{l^2 - r^2\\sin^2\\theta}`;
    series (Eq. 49): :math:`x = l - r^2/(4l) + r(\\cos\\theta + \\tfrac{r}{4l}\\cos2\\theta)`.
    """
    _check(method)
    o = ops(theta_rad)
    r, l = crank_radius_m, rod_length_m
    if method == "exact":
        s = o.sin(theta_rad)
        return r * o.cos(theta_rad) + o.sqrt(l * l - r * r * s * s)
    return l - r * r / (4 * l) + r * (o.cos(theta_rad) + r / (4 * l) * o.cos(2 * theta_rad))


def piston_displacement(theta_rad, crank_radius_m, rod_length_m, method="exact"):
    """Piston travel from TDC, s = r + l − x [m] (0 at TDC, 2r at BDC)."""
    return crank_radius_m + rod_length_m - piston_position(theta_rad, crank_radius_m, rod_length_m, method)


def piston_velocity_factor(theta_rad, crank_radius_m, rod_length_m, method="exact"):
    """dx/dθ [m/rad]; the piston velocity is ẋ = ω dx/dθ (thesis Eq. 50).

    Notes
    -----
    exact: :math:`-r\\sin\\theta\\,(1 + r\\cos\\theta/\\sqrt{l^2 - r^2\\sin^2\\theta})`;
    series (Eq. 50, Eq. 7): :math:`-r(\\sin\\theta + \\tfrac{r}{2l}\\sin2\\theta)
    = -r\\sin\\theta(1 + \\tfrac{r}{l}\\cos\\theta)`.
    """
    _check(method)
    o = ops(theta_rad)
    r, l = crank_radius_m, rod_length_m
    s, c = o.sin(theta_rad), o.cos(theta_rad)
    if method == "exact":
        return -r * s * (1 + r * c / o.sqrt(l * l - r * r * s * s))
    return -r * (s + r / (2 * l) * o.sin(2 * theta_rad))


def piston_acceleration_factor(theta_rad, crank_radius_m, rod_length_m, method="exact"):
    """d²x/dθ² [m/rad²]; at constant speed the acceleration is ẍ = ω² d²x/dθ² (Eq. 51 with α = 0).

    Notes
    -----
    exact: :math:`-r\\cos\\theta - \\dfrac{r^2(l^2\\cos2\\theta + r^2\\sin^4\\theta)}{(l^2 - r^2\\sin^2\\theta)^{3/2}}`;
    series (Eq. 51): :math:`-r(\\cos\\theta + \\tfrac{r}{l}\\cos2\\theta)`.
    """
    _check(method)
    o = ops(theta_rad)
    r, l = crank_radius_m, rod_length_m
    if method == "exact":
        s = o.sin(theta_rad)
        q = l * l - r * r * s * s
        return -r * o.cos(theta_rad) - r * r * (l * l * o.cos(2 * theta_rad) + r * r * s ** 4) / (q * o.sqrt(q))
    return -r * (o.cos(theta_rad) + r / l * o.cos(2 * theta_rad))


def rod_angle_tangent(theta_rad, crank_radius_m, rod_length_m, method="exact"):
    """tan β of the rod angle: the side-force factor of Eq. 17 (N = F tan β).

    Notes
    -----
    exact: :math:`\\lambda\\sin\\theta/\\sqrt{1-\\lambda^2\\sin^2\\theta}`;
    series (Eq. 17): :math:`\\lambda\\sin\\theta\\,(1 + \\tfrac{\\lambda^2}{2}\\sin^2\\theta)`.
    """
    _check(method)
    o = ops(theta_rad)
    lam = crank_radius_m / rod_length_m
    s = o.sin(theta_rad)
    if method == "exact":
        return lam * s / o.sqrt(1 - lam * lam * s * s)
    return lam * s * (1 + 0.5 * lam * lam * s * s)


def rod_angular_rate_factor(theta_rad, crank_radius_m, rod_length_m, method="exact"):
    """dβ/dθ of the rod angle [rad/rad]; the rod turns at β̇ = ω dβ/dθ.

    Notes
    -----
    exact: :math:`\\lambda\\cos\\theta/\\sqrt{1-\\lambda^2\\sin^2\\theta}`; series: :math:`\\lambda\\cos\\theta`.
    """
    _check(method)
    o = ops(theta_rad)
    lam = crank_radius_m / rod_length_m
    c = o.cos(theta_rad)
    if method == "exact":
        s = o.sin(theta_rad)
        return lam * c / o.sqrt(1 - lam * lam * s * s)
    return lam * c


def mechanism_torque_factor(theta_rad, crank_radius_m, rod_length_m, method="exact"):
    """Crank torque per unit piston-pin force, T/F = x tan β [m] (thesis Eq. 52).

    The side force F tan β acts at distance x from the crank axis; by the sine
    rule this equals :math:`r\\sin(\\theta+\\beta)/\\cos\\beta = -dx/d\\theta`
    (virtual work), so Eq. 52 and Eq. 7 are the same torque in two forms.

    Notes
    -----
    exact: :math:`x\\tan\\beta`; series (Eq. 52 as printed):
    :math:`\\lambda\\sin\\theta(1 + \\tfrac{\\lambda^2}{2}\\sin^2\\theta)
    [l - r^2/(4l) + r(\\cos\\theta + \\tfrac{r}{4l}\\cos2\\theta)]`.
    """
    return rod_angle_tangent(theta_rad, crank_radius_m, rod_length_m, method) \
        * piston_position(theta_rad, crank_radius_m, rod_length_m, method)


def piston_area(bore_m):
    """Piston crown area πB²/4 [m²] (Eq. 5)."""
    return math.pi * bore_m * bore_m / 4.0


def displaced_volume(bore_m, stroke_m):
    """Swept volume of one cylinder, πB²/4 · stroke [m³]."""
    return piston_area(bore_m) * stroke_m


def clearance_volume(bore_m, stroke_m, compression_ratio):
    """Combustion-chamber volume V_c = V_d / (ε − 1) [m³] (§3.2.4)."""
    return displaced_volume(bore_m, stroke_m) / (compression_ratio - 1.0)


def cylinder_volume(theta_rad, bore_m, stroke_m, rod_length_m, compression_ratio, method="exact"):
    """Cylinder volume V(θ) = V_c + πB²/4 · s(θ) [m³].

    Parameters
    ----------
    theta_rad : array_like [rad]
    bore_m, stroke_m, rod_length_m : float [m]
    compression_ratio : float [-]
    method : {"exact", "series"}
    """
    s = piston_displacement(theta_rad, 0.5 * stroke_m, rod_length_m, method)
    return clearance_volume(bore_m, stroke_m, compression_ratio) + piston_area(bore_m) * s


def volume_rate(theta_rad, bore_m, stroke_m, rod_length_m, method="exact"):
    """dV/dθ = −πB²/4 · dx/dθ [m³/rad]; the gas torque is (p − p_atm) dV/dθ (Eq. 5, 7)."""
    return -piston_area(bore_m) * piston_velocity_factor(theta_rad, 0.5 * stroke_m, rod_length_m, method)


def liner_area(theta_rad, bore_m, stroke_m, rod_length_m, method="exact"):
    """Exposed cylinder-liner area π B s(θ) [m²] (part of Eq. 99)."""
    return math.pi * bore_m * piston_displacement(theta_rad, 0.5 * stroke_m, rod_length_m, method)


def series_error(crank_radius_m, rod_length_m, n: int = 7200) -> dict:
    """How far the series form (Eq. 49–51) is from the exact slider-crank.

    Parameters
    ----------
    crank_radius_m, rod_length_m : float [m]
    n : int
        Grid points over one revolution.

    Returns
    -------
    dict
        ``max_position_error_m`` (max |x_exact − x_series|), ``leading_term_m``
        (:math:`r\\lambda^3/8`, the first term of the series remainder),
        ``max_velocity_factor_error_m``, ``max_acceleration_factor_error_m``
        (same for dx/dθ, d²x/dθ²), and ``relative_*`` versions divided by r.

    Notes
    -----
    With :math:`\\sqrt{1-u} = 1 - u/2 - u^2/8 - \\dots` and :math:`u = \\lambda^2\\sin^2\\theta`,
    the exact position is :math:`x = r\\cos\\theta + l - \\tfrac{r\\lambda}{2}\\sin^2\\theta
    - \\tfrac{r\\lambda^3}{8}\\sin^4\\theta - O(r\\lambda^5)`, and the first three
    terms are Eq. 49 (using :math:`\\sin^2\\theta = (1-\\cos2\\theta)/2`).
    """
    r, l = crank_radius_m, rod_length_m
    th = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    out = {}
    for name, fn in (("position", piston_position), ("velocity_factor", piston_velocity_factor),
                     ("acceleration_factor", piston_acceleration_factor)):
        d = np.max(np.abs(fn(th, r, l, "exact") - fn(th, r, l, "series")))
        out[f"max_{name}_error_m"] = float(d)
        out[f"relative_{name}_error"] = float(d / r)
    lam = r / l
    out["leading_term_m"] = r * lam ** 3 / 8.0
    out["lambda"] = lam
    return out
