"""Resistive torques: valve train (thesis Eq. 13–15), oil dipper (Eq. 16) and
friction (Eq. 17–21). Positive torque drives the crank; these are mostly negative.

All torques are referred to the crankshaft. Energy, not torque, is invariant
across the 2:1 camshaft drive: a camshaft torque is ``gear_ratio`` times the
crank torque for the same work per cycle.
"""

from __future__ import annotations

import math

import numpy as np

from .._backend import ops
from . import kinematics
from .cycles import forward_distance_deg


def _harmonic(u):
    return 0.5 * (1.0 - np.cos(2 * np.pi * u)), np.pi * np.sin(2 * np.pi * u)


def _cycloidal(u):
    v = np.where(u <= 0.5, 2 * u, 2 * (1 - u))
    sign = np.where(u <= 0.5, 1.0, -1.0)
    return v - np.sin(2 * np.pi * v) / (2 * np.pi), sign * 2 * (1 - np.cos(2 * np.pi * v))


def _polynomial345(u):
    v = np.where(u <= 0.5, 2 * u, 2 * (1 - u))
    sign = np.where(u <= 0.5, 1.0, -1.0)
    return 10 * v ** 3 - 15 * v ** 4 + 6 * v ** 5, sign * 2 * (30 * v ** 2 - 60 * v ** 3 + 30 * v ** 4)


#: Normalised lift laws f(u), df/du on u ∈ [0, 1] (rise to 1 at u = ½, back to 0 at u = 1).
#: harmonic: ½(1 − cos 2πu); cycloidal and 3-4-5 polynomial: rise on [0, ½], mirrored return
#: (Norton, *Cam Design and Manufacturing Handbook*, ch. 3). Cycloidal and 3-4-5
#: have zero velocity and acceleration at the ends.
LIFT_LAWS = {"harmonic": _harmonic, "cycloidal": _cycloidal, "polynomial-345": _polynomial345}


def valve_lift(theta_deg, open_deg, close_deg, max_lift_m, law="cycloidal", period_deg=720.0):
    """Valve lift and its crank-angle derivative over the open window.

    Parameters
    ----------
    theta_deg : array_like
        Crank angle [deg].
    open_deg, close_deg : float
        Start and end of lift [deg]; ``close_deg - open_deg`` is the duration.
    max_lift_m : float
        Peak valve lift [m] (cam lift × rocker ratio).
    law : str
        A key of :data:`LIFT_LAWS`.
    period_deg : float
        Period of the valve pattern [deg].

    Returns
    -------
    lift : ndarray [m]
    dlift_dtheta : ndarray [m/rad]
    """
    try:
        fn = LIFT_LAWS[law]
    except KeyError:
        raise ValueError(f"unknown lift law {law!r}; known: {', '.join(LIFT_LAWS)}") from None
    duration = close_deg - open_deg
    u = forward_distance_deg(theta_deg, open_deg, period_deg) / duration
    inside = u < 1.0
    uc = np.where(inside, u, 0.0)
    f, df = fn(uc)
    lift = np.where(inside, max_lift_m * f, 0.0)
    dlift = np.where(inside, max_lift_m * df / math.radians(duration), 0.0)
    return lift, dlift


def valve_spring_torque(lift_m, dlift_dtheta_m_rad, stiffness_N_m, preload_N):
    """Crank torque of one valve spring (thesis Eq. 13–15), positive driving [N m].

    Parameters
    ----------
    lift_m : array_like
        Valve lift δ [m].
    dlift_dtheta_m_rad : array_like
        dδ/dθ per crank radian [m/rad].
    stiffness_N_m : float
        Spring rate k [N/m].
    preload_N : float
        Installed spring force P [N].

    Notes
    -----
    Eq. 13 :math:`F = k\\delta + P`; the rocker balance Eq. 14 and the cam
    torque Eq. 15 together state, by virtual work for a frictionless quasi-static
    train, :math:`T_{crank}\\,d\\theta = -F\\,d\\delta`, so
    :math:`T = -(k\\delta + P)\\,d\\delta/d\\theta` whatever the rocker ratio
    (the ratio enters through the lift: valve lift = cam lift × r_b/r_a).
    The spring returns on closing what it took on opening: :math:`\\oint T d\\theta = 0`.
    """
    return -(stiffness_N_m * lift_m + preload_N) * dlift_dtheta_m_rad


def dipper_torque_coefficient(theta_rad, crank_radius_m, length_m, thickness_m, oil_density_kg_m3,
                              drag_coefficient):
    """Oil-dipper drag torque per ω² (thesis Eq. 16) [N m s²].

    :math:`T = -\\tfrac12\\rho(\\omega r|\\sin(\\theta/2)|)^2 C_d\\,l\\,t\\,r`; written
    with :math:`\\sin^2(\\theta/2) = (1-\\cos\\theta)/2` so it is smooth and
    polynomial in ω. Zero at TDC, largest at BDC (dipper in the oil).

    Parameters
    ----------
    theta_rad : array_like or casadi expression [rad]
    crank_radius_m, length_m, thickness_m : float [m]
    oil_density_kg_m3 : float [kg/m³]
    drag_coefficient : float [-]
    """
    o = ops(theta_rad)
    r = crank_radius_m
    return -0.5 * oil_density_kg_m3 * r * r * 0.5 * (1 - o.cos(theta_rad)) * drag_coefficient \
        * length_m * thickness_m * r


def piston_side_force(axial_force_N, theta_rad, crank_radius_m, rod_length_m, method="exact"):
    """Side force of the piston on the liner, N = F tan β (thesis Eq. 17) [N].

    Parameters
    ----------
    axial_force_N : array_like
        Force on the piston pin along the cylinder axis (gas plus reciprocating inertia) [N].
    theta_rad : array_like [rad]
    crank_radius_m, rod_length_m : float [m]
    method : {"exact", "series"}; the series is Eq. 17 as printed.
    """
    return axial_force_N * kinematics.rod_angle_tangent(theta_rad, crank_radius_m, rod_length_m, method)


def piston_viscous_friction_coefficient(theta_rad, crank_radius_m, rod_length_m, coefficient_N_s_m,
                                        method="exact"):
    """Hydrodynamic piston friction torque per ω (thesis Eq. 18) [N m s].

    :math:`F_\\mu = C_{pc}\\dot x` opposes the piston; its power
    :math:`F_\\mu\\dot x` is taken from the crank, so
    :math:`T = -C_{pc}\\,\\omega\\,(dx/d\\theta)^2`.
    """
    v = kinematics.piston_velocity_factor(theta_rad, crank_radius_m, rod_length_m, method)
    return -coefficient_N_s_m * v * v


def piston_dry_friction_torque(side_force_N, theta_rad, crank_radius_m, rod_length_m, coefficient,
                               method="exact"):
    """Dry (Coulomb) piston friction torque (thesis Eq. 19) [N m].

    :math:`F_u = \\mu|N|\\,\\mathrm{sign}(\\dot x)`, so
    :math:`T = -\\mu|N|\\,|dx/d\\theta|` (independent of ω for a given side force).
    Eq. 19 as printed omits the coefficient μ; it is restored here.
    NumPy only (uses ``abs``): it is frozen at the nominal speed in the model.
    """
    v = kinematics.piston_velocity_factor(theta_rad, crank_radius_m, rod_length_m, method)
    return -coefficient * np.abs(side_force_N) * np.abs(v)


def conrod_bearing_friction_coefficient(theta_rad, crank_radius_m, rod_length_m, coefficient_N_m_s,
                                        method="exact"):
    """Conrod (big-end) bearing friction torque per ω (thesis Eq. 20) [N m s].

    The bearing turns at the relative speed :math:`\\dot\\phi = \\omega(1 - d\\beta/d\\theta)`
    between crank and rod; the moment :math:`M_y = C_{km}\\dot\\phi` dissipates
    :math:`M_y\\dot\\phi`, so :math:`T = -C_{km}\\,\\omega\\,(1 - d\\beta/d\\theta)^2`.
    """
    rel = 1 - kinematics.rod_angular_rate_factor(theta_rad, crank_radius_m, rod_length_m, method)
    return -coefficient_N_m_s * rel * rel


def main_bearing_friction_coefficient(coefficient_N_m_s):
    """Main-bearing friction torque per ω, :math:`T = -C_{cb}\\omega` (thesis Eq. 21) [N m s]."""
    return -coefficient_N_m_s


#: Total friction mean effective pressure of SI engines at wide-open throttle against speed,
#: tfmep = 0.97 + 0.15 (N/1000) + 0.05 (N/1000)² bar (constant [Pa], per 1000 rpm [Pa], per (1000 rpm)² [Pa]).
#: Source: Heywood, *Internal Combustion Engine Fundamentals*, McGraw-Hill 1988, ch. 13 (§13.6, the SI
#: engine friction correlation; equation number and page not re-checked here), fitted to 845–2000 cm³ four-cylinder engines (Bishop 1964; Barnes-Moss 1975). Single source; a
#: correlation of car engines, used here as the neutral default and as the yardstick of the
#: plausibility check, not as data of any one small engine.
HEYWOOD_SI_FMEP_PA = (97.0e3, 15.0e3, 5.0e3)

#: Band of plausible friction around :data:`HEYWOOD_SI_FMEP_PA`, as factors on it: an engine
#: whose friction is outside half to twice the correlation is flagged. balancecam's choice (a stated
#: assumption, not a published band); at wide-open throttle it spans the mechanical efficiencies
#: Heywood (1988, §2.5, p. 49) gives for engines in good order: about 0.9 at low speed, falling to
#: 0.75 at rated speed, and lower as the engine is throttled (0 at idle).
PLAUSIBLE_FMEP_FACTORS = (0.5, 2.0)


def fmep_correlation(speed_rpm, peak_pressure_Pa=0.0, constant_Pa=HEYWOOD_SI_FMEP_PA[0],
                     per_krpm_Pa=HEYWOOD_SI_FMEP_PA[1], per_krpm2_Pa=HEYWOOD_SI_FMEP_PA[2],
                     peak_pressure_factor=0.0):
    """Friction mean effective pressure from a speed (and peak-pressure) correlation [Pa].

    Parameters
    ----------
    speed_rpm : float or array_like
        Engine speed N [rpm].
    peak_pressure_Pa : float
        Peak cylinder pressure p_max [Pa] (only with ``peak_pressure_factor``).
    constant_Pa, per_krpm_Pa, per_krpm2_Pa : float
        A, C, D of the correlation [Pa]; default Heywood's SI correlation.
    peak_pressure_factor : float
        B [-], the Chen–Flynn term in the peak pressure.

    Returns
    -------
    fmep : float or ndarray [Pa]

    Notes
    -----
    :math:`fmep = A + B\\,p_{max} + C\\,(N/1000) + D\\,(N/1000)^2`: the form of
    Chen and Flynn (1965) with the speed written in rpm as in Heywood's SI correlation.

    References
    ----------
    Heywood, J. B., *Internal Combustion Engine Fundamentals*, McGraw-Hill, 1988, ch. 13, §13.6.
    Chen, S. K. and Flynn, P. F., "Development of a single cylinder compression ignition research
    engine", SAE 650733, 1965.
    """
    k = speed_rpm / 1000.0
    return constant_Pa + peak_pressure_factor * peak_pressure_Pa + per_krpm_Pa * k + per_krpm2_Pa * k * k


#: Crank angle of the cycle the friction correlations are written for [rad]: they are four-stroke
#: mean effective pressures (work per 2 revolutions over V_d).
FOUR_STROKE_CYCLE_RAD = 4.0 * math.pi


def fmep_torque_coefficients(displacement_m3, cycle_rad=FOUR_STROKE_CYCLE_RAD, peak_pressure_Pa=0.0,
                             constant_Pa=HEYWOOD_SI_FMEP_PA[0],
                             per_krpm_Pa=HEYWOOD_SI_FMEP_PA[1], per_krpm2_Pa=HEYWOOD_SI_FMEP_PA[2],
                             peak_pressure_factor=0.0):
    """The friction torque of :func:`fmep_correlation` as ``T0 + T1 ω + T2 ω²`` (uniform over the cycle).

    Parameters
    ----------
    displacement_m3 : float
        Swept volume of the cylinder V_d [m³].
    cycle_rad : float
        Crank angle over which the fmep's work is spread [rad]: 4π, the
        four-stroke cycle the correlations are written for, for every cycle
        (a friction torque is a rubbing torque per revolution, whatever the
        cycle; an eight-stroke's own fmep, per its 1440° cycle, is twice it).
    peak_pressure_Pa, constant_Pa, per_krpm_Pa, per_krpm2_Pa, peak_pressure_factor :
        As :func:`fmep_correlation`.

    Returns
    -------
    T0 [N m], T1 [N m s/rad], T2 [N m s²/rad²] : float
        Negative (friction takes work from the crank).

    Notes
    -----
    Friction work per cycle :math:`fmep\\,V_d` spread over the cycle angle:
    :math:`T = -fmep\\,V_d/\\Theta`, with :math:`N/1000 = \\omega\\,60/(2\\pi\\,1000)`.
    """
    scale = -displacement_m3 / cycle_rad
    per_rad_s = 60.0 / (2.0 * math.pi * 1000.0)  # (N/1000) per rad/s
    return (scale * (constant_Pa + peak_pressure_factor * peak_pressure_Pa),
            scale * per_krpm_Pa * per_rad_s, scale * per_krpm2_Pa * per_rad_s ** 2)


def friction_plausibility(fmep_Pa, imep_Pa, speed_rpm, factors=PLAUSIBLE_FMEP_FACTORS):
    """Whether an engine's friction is plausible against Heywood's SI correlation at its speed.

    Parameters
    ----------
    fmep_Pa : float
        The engine's friction mean effective pressure, imep − bmep [Pa], in
        four-stroke terms (work per 4π of crank angle over V_d; for another
        cycle scale its own by 4π/Θ_cycle).
    imep_Pa : float
        Its net indicated mean effective pressure [Pa], in the same terms.
    speed_rpm : float
        Its speed [rpm].
    factors : (float, float)
        Plausible friction as factors on the correlation [-] (:data:`PLAUSIBLE_FMEP_FACTORS`).

    Returns
    -------
    dict
        ``reference_fmep_Pa`` (the correlation at this speed), ``ratio``
        (fmep / reference), ``mechanical_efficiency`` (1 − fmep/imep),
        ``mechanical_efficiency_band`` (the mechanical efficiencies the band
        of friction gives at this imep, low to high) and ``plausible`` (the
        ratio inside ``factors``).

    Notes
    -----
    :math:`\\eta_m = 1 - fmep/imep`; the band is
    :math:`1 - k\\,fmep_{ref}/imep` for k at the two factors, so it follows
    the load: high at full load, falling towards zero as the engine is
    throttled to idle (Heywood 1988, §2.5).
    """
    ref = float(fmep_correlation(speed_rpm))
    lo, hi = factors
    band = (1.0 - hi * ref / imep_Pa, 1.0 - lo * ref / imep_Pa) if imep_Pa > 0 else (float("nan"), float("nan"))
    ratio = fmep_Pa / ref
    return {"reference_fmep_Pa": ref, "ratio": float(ratio), "mechanical_efficiency": float(1.0 - fmep_Pa / imep_Pa),
            "mechanical_efficiency_band": tuple(float(b) for b in band), "plausible": bool(lo <= ratio <= hi)}
