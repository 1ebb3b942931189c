"""Balancing mechanism forces and torques: spring, follower inertia, guide friction.

The mechanism (thesis §4.1–4.3, Fig. 80 and 85): a plate cam geared to the
crank (cam angle φ = θ / g) lifts a translating roller follower against a
preloaded compression spring; the follower slides in two supports A and B
spaced ``b`` apart, the roller overhanging support A by ``a``.

All functions take the follower lift and its derivatives with respect to the
**crank** angle (``s``, ``s_theta``, ``s_theta2``), so the gear ratio enters
once, where the lift law is converted (:func:`crank_derivatives`). They are
written with plain operators so they evaluate NumPy arrays and CasADi symbols
alike (the NLP uses them directly).

Signs: mechanism torque positive **loads** the crank (absorbs energy). The
energy invariant across the gears is T_crank dθ = T_cam dφ (README, Conventions).
"""

from __future__ import annotations

from ._backend import ops, smooth_abs, smooth_sign
from .cam import pitch_tangent
from .spring import wire_mass


def crank_derivatives(s_phi, s_phi2, gear_ratio):
    """Lift derivatives with respect to crank angle from those w.r.t. cam angle.

    Parameters
    ----------
    s_phi : array_like
        ds/dφ [m/rad], φ the cam angle.
    s_phi2 : array_like
        d²s/dφ² [m/rad²].
    gear_ratio : float
        Crank turns per cam turn, g (2 for a four-stroke) [-].

    Returns
    -------
    s_theta, s_theta2 : array_like
        ds/dθ = s_φ / g [m/rad] and d²s/dθ² = s_φφ / g² [m/rad²].
    """
    return s_phi / gear_ratio, s_phi2 / gear_ratio**2


def spring_force(s, rate_N_per_m, preload_N):
    """Spring force on the follower, thesis Eq. 105: F_s = k s + P.

    Parameters
    ----------
    s : array_like
        Follower lift from the preload position [m] (negative below it).
    rate_N_per_m : float
        Spring rate k [N/m].
    preload_N : float
        Spring force at zero lift, P [N].

    Returns
    -------
    F_s : array_like
        Spring force [N], positive pushing the follower onto the cam.
    """
    return rate_N_per_m * s + preload_N


def follower_effective_mass(follower_mass_kg, spring_mass_kg, end_coil_mass_kg=0.0):
    """Follower mass, the spring's moving end coils and one third of its active mass [kg].

    Parameters
    ----------
    follower_mass_kg : float
        The follower's own moving parts [kg].
    spring_mass_kg : float or casadi.SX
        The spring's active coils [kg].
    end_coil_mass_kg : float or casadi.SX
        Inactive coils that ride on the moving seat [kg] (0 when the follower
        mass is an assumed figure that includes them).

    Notes
    -----
    The classic Rayleigh correction: a uniformly stretched spring whose one end
    moves with the follower has kinetic energy ½ (m_spring / 3) v²; an end coil
    on the moving seat moves with the follower, whole.
    """
    return follower_mass_kg + end_coil_mass_kg + spring_mass_kg / 3.0


def spring_follower_mass(follower_mass_kg, wire_diameter_m, mean_diameter_m, active_coils, end_coils,
                         density_kg_m3):
    """:func:`follower_effective_mass` of a spring given by its geometry [kg].

    Parameters
    ----------
    follower_mass_kg : float
        The follower's own moving parts [kg].
    wire_diameter_m, mean_diameter_m : float or casadi.SX
        Wire d and mean coil diameter D [m].
    active_coils : float or casadi.SX
        Active coils nₐ [-] (a third of their mass moves with the follower).
    end_coils : float
        Inactive coils riding on the moving seat [-] (whole).
    density_kg_m3 : float
        Wire density ρ [kg/m³].

    Notes
    -----
    The wire masses are :func:`balancecam.spring.wire_mass`, ρ π² d² D N / 4
    (Shigley Eq. 10-26), for N = nₐ and N = ``end_coils``.
    """
    return follower_effective_mass(follower_mass_kg,
                                   wire_mass(wire_diameter_m, mean_diameter_m, active_coils, density_kg_m3),
                                   wire_mass(wire_diameter_m, mean_diameter_m, end_coils, density_kg_m3))


def tan_pressure_angle(s, s_theta, base_radius_m, gear_ratio, offset_m=0.0):
    """Tangent of the pressure angle of a translating roller follower.

    Parameters
    ----------
    s : array_like
        Lift from the base pitch radius [m].
    s_theta : array_like
        ds/dθ, crank angle [m/rad].
    base_radius_m : float
        Pitch radius at zero lift, R0 (thesis' "initial radius") [m].
    gear_ratio : float
        g [-].
    offset_m : float
        Follower axis offset e [m].

    Returns
    -------
    tan_psi : array_like
        tan ψ [-], positive while the follower rises (cam turning forward).

    Notes
    -----
    tan ψ = (s_φ − e) / (√(R0² − e²) + s) with s_φ = g s_θ (Norton, *Cam Design
    and Manufacturing Handbook*, Eq. 7.1); for e = 0 this is the thesis'
    tan φ = T_cam / (r F_s) of Eq. 103–106 with r = R0 + s. The geometry is the
    cam's: the two sides are those of the pitch curve's tangent
    (:func:`balancecam.cam.pitch_tangent`), as in :func:`balancecam.cam.pressure_angle`.
    """
    along, across = pitch_tangent(s, gear_ratio * s_theta, base_radius_m, offset_m)
    return along / across


def guide_friction_factor(s, guide_spacing_m, guide_overhang_m, mu_bushing, mu_guide):
    """Friction force per unit side force at the follower supports, thesis Eq. 112–115.

    Parameters
    ----------
    s : array_like
        Lift [m]; the overhang shrinks as the follower rises: a = a0 − s.
    guide_spacing_m : float
        Distance b between supports A and B [m] (0.08 m in the thesis).
    guide_overhang_m : float
        Distance a0 from support A to the roller centre at zero lift [m].
    mu_bushing : float
        μ_A, follower on the support A bushing (nylon, 0.03) [-].
    mu_guide : float
        μ_B, follower on support B (steel, 0.20) [-].

    Returns
    -------
    kappa : array_like
        (μ_A |A_y| + μ_B |B_y|) / |F_t| = (μ_A (a + b) + μ_B a) / b [-].

    Notes
    -----
    Eq. 112: A_y = F_t (a + b)/b; Eq. 113: B_y = −F_t a / b; Eq. 114–115:
    F_A = μ_A A_y, F_B = μ_B B_y. Both reactions scale with the side force
    F_t, so their friction adds up to κ |F_t| (a ≥ 0 is checked separately).
    """
    a = guide_overhang_m - s
    return (mu_bushing * (a + guide_spacing_m) + mu_guide * a) / guide_spacing_m


def follower_forces(s, s_theta, s_theta2, omega, *, rate_N_per_m, preload_N, mass_kg,
                    base_radius_m, gear_ratio, offset_m=0.0, guide_spacing_m=0.08,
                    guide_overhang_m=0.03, mu_bushing=0.0, mu_guide=0.0, sign_eps=None):
    """Forces in the follower train at one operating state.

    Parameters
    ----------
    s, s_theta, s_theta2 : array_like
        Lift [m] and its first and second derivatives w.r.t. crank angle
        [m/rad, m/rad²].
    omega : array_like
        Crank speed [rad/s].
    rate_N_per_m, preload_N : float
        Spring rate [N/m] and preload [N] (Eq. 105).
    mass_kg : float
        Effective follower mass (:func:`follower_effective_mass`) [kg].
    base_radius_m, gear_ratio, offset_m : float
        Cam geometry, see :func:`tan_pressure_angle`.
    guide_spacing_m, guide_overhang_m, mu_bushing, mu_guide : float
        Guide geometry and friction, see :func:`guide_friction_factor`.
    sign_eps : float, optional
        Smoothing width [m/rad] of the sign of the follower velocity, needed
        only for an offset follower inside an NLP; ``None`` uses the exact sign
        identity of the radial follower (below).

    Returns
    -------
    dict
        ``spring_N`` F_s, ``inertia_N`` m s̈, ``axial_N`` F_ax (cam on follower
        along its axis), ``normal_N`` contact force N, ``side_N`` F_t (Eq. 103),
        ``friction_N`` guide friction magnitude, ``tan_psi``, ``kappa`` and
        ``friction_denominator`` 1 − κ |tan ψ| sgn(ṡ) (self-locking at 0).

    Notes
    -----
    Follower acceleration at constant crank speed: s̈ = ω² s_θθ (the angular
    acceleration term α s_θ is neglected, as in the thesis; it is a few per
    cent of s̈ at idle). Axial balance with guide friction opposing the
    follower velocity:

    F_ax = F_s + m s̈ + κ |F_ax tan ψ| sgn(ṡ)  ⇒  F_ax = (F_s + m s̈) / (1 − κ |tan ψ| sgn(ṡ)).

    For a radial follower sgn(tan ψ) = sgn(s_θ) = sgn(ṡ), so |tan ψ| sgn(ṡ) =
    tan ψ exactly and the expression is smooth. The cam pushes (no jump) while
    F_ax > 0; it self-locks if κ |tan ψ| ≥ 1.
    """
    Fs = spring_force(s, rate_N_per_m, preload_N)
    Fi = mass_kg * omega * omega * s_theta2
    tpsi = tan_pressure_angle(s, s_theta, base_radius_m, gear_ratio, offset_m)
    kappa = guide_friction_factor(s, guide_spacing_m, guide_overhang_m, mu_bushing, mu_guide)
    if offset_m == 0.0:
        signed = tpsi
    else:
        eps = 1e-6 if sign_eps is None else sign_eps
        signed = smooth_abs(tpsi, 1e-9) * smooth_sign(s_theta, eps)
    denominator = 1.0 - kappa * signed
    Fax, normal = contact_forces(Fs + Fi, denominator, tpsi)
    side = Fax * tpsi
    friction = kappa * Fax * smooth_abs(tpsi, 1e-12)
    return {"spring_N": Fs, "inertia_N": Fi, "axial_N": Fax, "normal_N": normal,
            "side_N": side, "friction_N": friction, "tan_psi": tpsi, "kappa": kappa,
            "friction_denominator": denominator}


def contact_forces(pushed_N, friction_denominator, tan_psi):
    r"""Cam–follower contact force along the follower and normal to the cam [N].

    Parameters
    ----------
    pushed_N : array_like or casadi expression
        What the cam must push along the follower axis: F_s + m s̈ (plus any
        force the lumped spring leaves out) [N].
    friction_denominator : array_like or casadi expression
        1 − κ |tan ψ| sgn(ṡ) of :func:`follower_forces` [-].
    tan_psi : array_like or casadi expression
        tan ψ, the pressure angle's tangent [-].

    Returns
    -------
    F_ax, N : same type [N]

    Notes
    -----
    .. math:: F_{ax} = \frac{F_s + m\ddot s}{1 - κ |\tan ψ| \operatorname{sgn}\dot s},
              \qquad N = F_{ax} \sec ψ = F_{ax}\sqrt{1 + \tan^2 ψ}

    (thesis Eq. 112–115 with the axial balance of :func:`follower_forces`).
    """
    axial = pushed_N / friction_denominator
    return axial, axial * ops(tan_psi).sqrt(1.0 + tan_psi * tan_psi)


def mechanism_torque(s, s_theta, s_theta2, omega, **kw):
    """Torque the mechanism takes from the crank, by virtual work [N m].

    Parameters
    ----------
    s, s_theta, s_theta2, omega : array_like
        As in :func:`follower_forces`.
    **kw
        Mechanism parameters of :func:`follower_forces`.

    Returns
    -------
    torque_Nm : array_like
        T_mech = F_ax ds/dθ, positive when it loads the crank.
    forces : dict
        The output of :func:`follower_forces`, plus ``friction_torque_Nm``
        (the part of T_mech that friction adds: κ F_ax |tan ψ| |s_θ|, ≥ 0) and
        ``conservative_torque_Nm`` ((F_s + m s̈) s_θ).

    Notes
    -----
    Power balance of the follower: the cam delivers F_ax ṡ, the lateral force
    does no work on a follower that only translates. T_mech ω = F_ax ṡ gives
    T_mech = F_ax s_θ (thesis Eq. 102–104 written with the energy across the
    gears: T_crank dθ = T_cam dφ). Over a cycle the conservative part integrates
    to zero (a frictionless cam-spring returns what it takes) and
    ∮ T_mech dθ equals the energy dissipated in the guides.
    """
    f = follower_forces(s, s_theta, s_theta2, omega, **kw)
    torque = f["axial_N"] * s_theta
    conservative = (f["spring_N"] + f["inertia_N"]) * s_theta
    f = dict(f, friction_torque_Nm=torque - conservative, conservative_torque_Nm=conservative)
    return torque, f


def spring_energy(s, rate_N_per_m, preload_N):
    """Energy stored in the spring above the preload position [J]: U = P s + ½ k s²."""
    return preload_N * s + 0.5 * rate_N_per_m * s * s
