"""Rotating inertia of the crank train (thesis Eq. 53–59) and the torque of the
reciprocating masses (Eq. 8–12).

The connecting rod is split into two point masses (Eq. 10–11): ``m_a`` at the
crank pin (rotating, balanced by the counterweights) and ``m_b`` at the piston
pin (reciprocating, with the piston group). Only ``m_b`` produces a torque
(§2.3.1.2). At constant speed ω its torque on the crank, positive driving, is

.. math::

    T_i = -m_b\\,\\ddot x\\,\\frac{dx}{d\\theta} = -m_b\\,\\omega^2\\,x''(\\theta)\\,x'(\\theta),

which is minus the rate of change of the piston's kinetic energy per crank
angle, so :math:`\\oint T_i\\,d\\theta = 0`. With the series kinematics this is
Eq. 12 plus the term :math:`-\\tfrac{m_b}{4}r^2\\omega^2\\lambda^2\\sin4\\theta`
that Eq. 12 drops (:func:`reciprocating_torque_coefficient`, ``method="eq12"``
gives Eq. 12 as printed).
"""

from __future__ import annotations

import math

from .._backend import ops
from . import kinematics


def reciprocating_masses(piston_mass_kg, rod_mass_kg, rod_fraction_at_pin=1.0 / 3.0):
    """Rotating and reciprocating equivalent masses (thesis Eq. 10–11).

    Parameters
    ----------
    piston_mass_kg : float
        Piston group mass m_pg (piston, rings, pin) [kg].
    rod_mass_kg : float
        Connecting-rod mass m_cr [kg].
    rod_fraction_at_pin : float
        Share of the rod mass placed at the piston pin [-] (1/3 in the thesis).

    Returns
    -------
    m_a, m_b : float
        Mass at the crank pin and at the piston pin [kg].
    """
    m_a = (1.0 - rod_fraction_at_pin) * rod_mass_kg
    m_b = rod_fraction_at_pin * rod_mass_kg + piston_mass_kg
    return m_a, m_b


def reciprocating_force_coefficient(theta_rad, crank_radius_m, rod_length_m, reciprocating_mass_kg,
                                    method="exact"):
    """Inertia force of the reciprocating mass along the cylinder axis per ω² [N s²].

    The d'Alembert force on the piston pin, positive away from the crank, is
    :math:`F = -m_b \\ddot x = -m_b\\omega^2 x''` (at constant speed). With the
    series kinematics this is the ``m_b`` part of Eq. 8 with the opposite sign
    convention (Eq. 8 gives the force the masses exert towards the crank).
    """
    return -reciprocating_mass_kg * kinematics.piston_acceleration_factor(
        theta_rad, crank_radius_m, rod_length_m, method)


def reciprocating_torque_coefficient(theta_rad, crank_radius_m, rod_length_m, reciprocating_mass_kg,
                                     method="exact"):
    """Reciprocating inertia torque per ω², T_i/ω² [N m s²] (thesis Eq. 12).

    Parameters
    ----------
    theta_rad : array_like or casadi expression
        Crank angle [rad].
    crank_radius_m, rod_length_m : float [m]
    reciprocating_mass_kg : float
        m_b of Eq. 11 [kg].
    method : {"exact", "series", "eq12"}
        ``exact``/``series``: :math:`-m_b x'' x'` with that kinematics;
        ``eq12``: Eq. 12 as printed,
        :math:`\\tfrac{m_b}{2}r^2(\\tfrac{\\lambda}{2}\\sin\\theta - \\sin2\\theta - \\tfrac{3\\lambda}{2}\\sin3\\theta)`.

    Returns
    -------
    coefficient : same type as ``theta_rad`` [N m s²]; multiply by ω² [rad²/s²].
    """
    r, l, m = crank_radius_m, rod_length_m, reciprocating_mass_kg
    if method == "eq12":
        o = ops(theta_rad)
        lam = r / l
        return 0.5 * m * r * r * (0.5 * lam * o.sin(theta_rad) - o.sin(2 * theta_rad)
                                  - 1.5 * lam * o.sin(3 * theta_rad))
    return -m * kinematics.piston_acceleration_factor(theta_rad, r, l, method) \
        * kinematics.piston_velocity_factor(theta_rad, r, l, method)


def piston_equivalent_inertia(piston_mass_kg, crank_radius_m, rod_length_m):
    """Mean equivalent inertia of the piston at the crank (thesis Eq. 53) [kg m²].

    :math:`I = m r^2 (1 + \\tfrac12 (r/l)^2)`.
    """
    return piston_mass_kg * crank_radius_m ** 2 * (1.0 + 0.5 * (crank_radius_m / rod_length_m) ** 2)


def rod_inertia(rod_mass_kg, rod_length_m, crank_radius_m):
    """Connecting-rod inertia about the crank axis (thesis Eq. 54) [kg m²].

    :math:`I = m l^2/12 + m r^2` (slender rod plus parallel axis).
    """
    return rod_mass_kg * rod_length_m ** 2 / 12.0 + rod_mass_kg * crank_radius_m ** 2


def cylinder_inertia(radius_m, length_m, density_kg_m3):
    """Solid cylinder about its axis, ½ρπR⁴L (thesis Eq. 55: main shaft, crank pin) [kg m²].

    The thesis takes the crank pin about its own axis, as written; the crank
    pin's offset (parallel axis, m r²) belongs with the rod's rotating mass.
    """
    return 0.5 * density_kg_m3 * math.pi * radius_m ** 4 * length_m


def block_inertia(width_m, height_m, thickness_m, centre_radius_m, density_kg_m3):
    """Rectangular block about an axis at ``centre_radius_m`` from its centre (Eq. 56–57) [kg m²].

    :math:`I = \\tfrac{1}{12}\\rho w h t (w^2 + h^2) + \\rho w h t r^2`; used for
    the crank arms (r = crank radius, Eq. 56) and the counterweights (Eq. 57).
    """
    m = density_kg_m3 * width_m * height_m * thickness_m
    return m * (width_m ** 2 + height_m ** 2) / 12.0 + m * centre_radius_m ** 2


def stepped_disc_inertia(t1_m, r1_m, t2_m, r2_m, density_kg_m3):
    """Flywheel of a hub (R₁, t₁) and a rim ring (R₁..R₂, t₂) (thesis Eq. 58) [kg m²].

    :math:`I = \\tfrac12\\rho\\pi(t_1R_1^4 + t_2(R_2^4 - R_1^4))`.
    """
    return 0.5 * density_kg_m3 * math.pi * (t1_m * r1_m ** 4 + t2_m * (r2_m ** 4 - r1_m ** 4))


def total_inertia(piston, rod, counterweight, crank_arm, main_shaft, crank_pin, flywheel, cylinders=1):
    """Total rotating inertia (thesis Eq. 59) [kg m²].

    Parameters
    ----------
    piston, rod : float
        Equivalent inertia of one piston (Eq. 53) and one connecting rod (Eq. 54) [kg m²].
    counterweight, crank_arm : float
        One counterweight and one crank arm (Eq. 56–57); each throw has two of each [kg m²].
    main_shaft : float
        One main-shaft journal (Eq. 55); the crankshaft has two [kg m²].
    crank_pin : float
        One crank pin (Eq. 55) [kg m²].
    flywheel : float
        The flywheel (Eq. 58) [kg m²].
    cylinders : int
        Throws of the crankshaft, each with its piston, rod, pin, two arms and two counterweights [-].

    Notes
    -----
    Eq. 59 for one cylinder, :math:`I = I_p + I_r + 2(I_{cw} + I_{ca} + I_{ms}) + I_{cp} + I_f`,
    with the throw's parts counted once per cylinder:
    :math:`I = n(I_p + I_r + 2I_{ca} + 2I_{cw} + I_{cp}) + 2I_{ms} + I_f`.
    """
    return cylinders * (piston + rod + 2.0 * crank_arm + 2.0 * counterweight + crank_pin) + 2.0 * main_shaft + flywheel
