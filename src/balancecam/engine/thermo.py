"""Single-zone thermodynamic cycle (thesis §3.2.3–3.2.6, Eq. 6, 60–101).

The cylinder gas is one ideal gas with constant ratio of specific heats γ.
With valves closed the first law over one crank step, trapezoidal in the
work term, is the thesis' Eq. 6:

.. math::

    p_i = \\frac{2(\\delta Q_f - \\delta Q - \\delta Q_{vap})
                 + p_{i-1}\\left(\\tfrac{\\gamma+1}{\\gamma-1}V_{i-1} - V_i\\right)}
                {\\tfrac{\\gamma+1}{\\gamma-1}V_i - V_{i-1}},

which is exactly :math:`\\Delta(pV)/(\\gamma-1) + \\tfrac12(p_i+p_{i-1})\\Delta V = \\delta Q_{net}`:
energy is conserved step by step with the trapezoidal work (tested).
With a valve open the gas exchange is lumped: after the piston's adiabatic
step the pressure relaxes towards the manifold pressure(s) with a time
constant expressed in crank degrees (a linearised orifice; see
:func:`gas_exchange_relaxation`). This is the "intake and exhaust at manifold
pressures between the valve events" with a finite flow rate, so the
pressure dips below the manifold during the fastest piston motion (Fig. 47).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import UserError
from .cycles import forward_distance_deg

#: Annand radiation constant as the thesis gives it (Eq. 96) [W/(m² K⁴)].
ANNAND_RADIATION_CONSTANT = 4.25e-9

MAX_GAS_TEMPERATURE_K = 5000.0
"""Hottest cylinder gas the model accepts in the cycle it returns [K]. The air-property fits of
Eq. 93 and 95 turn negative at 5730 K and 5990 K (the heat-transfer coefficient then has a negative
base to the power 0.7), and dissociation keeps a real SI engine's gas below about 3000 K; a state
outside (0, 5000] K comes from a non-physical input, named by :func:`_nonphysical`."""
# The first of the two passes of :func:`single_zone_cycle` starts from a guess (the exhaust pressure
# at θ = 0 with the charge temperature): a combustion straddling θ = 0 (a two-stroke firing at 360°)
# heats too small a charge there: a valid two-stroke (tests/test_init.py's) reached 5705 K in it (fits
# unclamped) and 2005 K in the cycle returned. That pass is held only to a positive temperature, its fits
# evaluated at no more than MAX_GAS_TEMPERATURE_K; the returned pass to the full range.

#: Trapped-charge density below which a non-physical state is put down to the intake pressure [kg/m³]
#: (a thousandth of atmospheric air's 1.2 kg/m³).
MIN_CHARGE_DENSITY_KG_M3 = 1.2e-3
#: Stroke-to-bore ratio below which a non-physical state is put down to the stroke rather than the bore [-].
MIN_STROKE_TO_BORE = 0.05


def first_law_step(p_prev, v_prev, v, heat_J, gamma):
    """Cylinder pressure after one crank step of a closed system (thesis Eq. 6) [Pa].

    Parameters
    ----------
    p_prev : float or ndarray
        Pressure at the previous step [Pa].
    v_prev, v : float or ndarray
        Volume at the previous and current step [m³].
    heat_J : float or ndarray
        Net heat added to the gas during the step, δQ_f − δQ − δQ_vap [J].
    gamma : float
        Ratio of specific heats [-].
    """
    g = (gamma + 1.0) / (gamma - 1.0)
    return (2.0 * heat_J + p_prev * (g * v_prev - v)) / (g * v - v_prev)


def relative_air_fuel_ratio(air_fuel_ratio, stoichiometric_air_fuel_ratio=14.7):
    """λ = AFR / AFR_stoich (thesis Eq. 64) [-]."""
    return air_fuel_ratio / stoichiometric_air_fuel_ratio


def combustion_efficiency(lam, max_efficiency=0.9):
    """Combustion efficiency of gasoline against λ (thesis Eq. 65) [-].

    :math:`\\eta_c = \\eta_{c,max}(-1.6082 + 4.6509\\lambda - 2.0764\\lambda^2)`,
    a fit to measured data valid for 0.75 ≤ λ ≤ 1.2 (Ferguson & Kirkpatrick,
    thesis ref. [62]); :math:`\\eta_{c,max}` ≈ 0.9 for SI engines on gasoline.
    """
    return max_efficiency * (-1.6082 + 4.6509 * lam - 2.0764 * lam * lam)


#: Range of λ over which Eq. 65 is a fit to data.
COMBUSTION_EFFICIENCY_LAMBDA_RANGE = (0.75, 1.2)


def trapped_air_mass(pressure_Pa, displaced_volume_m3, temperature_K, gas_constant_J_kgK=287.0):
    """Air inducted per cycle, m_air = p₁ V_d / (R T₁) (thesis Eq. 61) [kg]."""
    return pressure_Pa * displaced_volume_m3 / (gas_constant_J_kgK * temperature_K)


def wiebe_burned_fraction(theta_deg, start_deg, duration_deg, a=5.0, m=2.0):
    """Mass fraction burned (thesis Eq. 87) [-].

    :math:`x_b = 1 - \\exp(-a((\\theta-\\theta_{ic})/\\Delta\\theta)^{m+1})` for
    θ ≥ θ_ic, 0 before. Eq. 87 is used beyond θ_ic + Δθ as well (x_b → 1;
    at the nominal end 1 − e^{−a} has burned).

    Parameters
    ----------
    theta_deg : array_like
        Crank angle [deg], measured on the same axis as ``start_deg`` (not wrapped).
    start_deg, duration_deg : float
        Start θ_ic and duration Δθ of combustion [deg].
    a, m : float
        Wiebe efficiency and form factors [-] (thesis: 5 and 2).
    """
    u = np.maximum((np.asarray(theta_deg, dtype=float) - start_deg) / duration_deg, 0.0)
    return 1.0 - np.exp(-np.minimum(a * u ** (m + 1.0), 700.0))  # capped: no underflow, x_b = 1 to 1e-304


def double_wiebe_burned_fraction(theta_deg, start_deg, phases, a=6.9):
    """Mass fraction burned of a combustion in several Wiebe phases (double Wiebe for diesels) [-].

    .. math::

        x_b = \\sum_k \\beta_k\\left[1 - \\exp\\left(-a\\left(\\frac{\\theta-\\theta_{ic}}{\\Delta\\theta_k}\\right)^{m_k+1}\\right)\\right],
        \\qquad \\sum_k \\beta_k = 1,

    each phase the thesis' Eq. 87 with its own duration and form factor, all
    starting at the start of combustion θ_ic. With two phases this is the
    double Wiebe function of Miyamoto et al. (1985) for direct-injection
    diesels: a short premixed phase (the fuel injected during the ignition
    delay, m_p ≈ 2–3, Δθ_p ≈ 5–10°) and a long mixing-controlled diffusion
    phase (m_d ≈ 0.5–1.5, Δθ_d ≈ 40–80°).

    Parameters
    ----------
    theta_deg : array_like
        Crank angle [deg] on the same axis as ``start_deg``.
    start_deg : float
        Start of combustion θ_ic [deg].
    phases : sequence of (fraction, duration_deg, m)
        Fuel fraction β_k [-], duration Δθ_k [deg] and form factor m_k [-] of
        each phase; the fractions must add up to 1.
    a : float
        Wiebe efficiency factor [-] (6.9: 99.9 % burned at the end of each phase).

    References
    ----------
    Miyamoto, N., Chikahisa, T., Murayama, T. and Sawyer, R., "Description
    and analysis of diesel engine rate of combustion and performance using
    Wiebe's functions", SAE 850107, 1985. Ghojel, J. I., "Review of the
    development and applications of the Wiebe function", *Int. J. Engine
    Research* 11(4), 297–312, 2010 (§ on multi-Wiebe functions).
    """
    x = 0.0
    for fraction, duration, m in phases:
        x = x + fraction * wiebe_burned_fraction(theta_deg, start_deg, duration, a, m)
    return x


def gas_viscosity(temperature_K):
    """Cylinder-gas (air) dynamic viscosity (thesis Eq. 93) [Pa s]."""
    T = temperature_K
    return 7.457e-6 + 4.1547e-8 * T - 7.4793e-12 * T * T


def gas_conductivity(temperature_K):
    """Cylinder-gas (air) thermal conductivity (thesis Eq. 95) [W/(m K)]."""
    T = temperature_K
    return 6.1944e-3 + 7.3814e-5 * T - 1.2491e-8 * T * T


def mean_piston_speed(stroke_m, speed_rpm):
    """Mean piston speed 2·stroke·N/60 (thesis Eq. 92) [m/s]."""
    return 2.0 * stroke_m * speed_rpm / 60.0


def annand_convection_coefficient(density_kg_m3, temperature_K, bore_m, mean_piston_speed_m_s, a_nu=0.49):
    """Annand convective heat-transfer coefficient (thesis Eq. 89–95) [W/(m² K)].

    Parameters
    ----------
    density_kg_m3 : float or array_like
        Gas density ρ [kg/m³]: the trapped mass over the volume, or p/(RT).
    temperature_K : float or array_like
        Gas temperature at which μ (Eq. 93) and C_k (Eq. 95) are evaluated [K].
    bore_m, mean_piston_speed_m_s : float
        B [m] and the mean piston speed V̄_p (Eq. 92) [m/s].
    a_nu : float
        Annand's constant a [-].

    Notes
    -----
    :math:`Nu = a\\,Re^{0.7}`, :math:`Re = \\rho \\bar V_p B/\\mu`,
    :math:`C_h = C_k Nu / B`.
    """
    re = density_kg_m3 * mean_piston_speed_m_s * bore_m / gas_viscosity(temperature_K)
    return gas_conductivity(temperature_K) * a_nu * re ** 0.7 / bore_m


def annand_radiation_coefficient(temperature_K, wall_temperature_K):
    """Annand radiative coefficient (thesis Eq. 96) [W/(m² K)].

    :math:`C_r = c(T^4 - T_w^4)/(T - T_w)`, evaluated as
    :math:`c(T^2 + T_w^2)(T + T_w)` (the same, without the 0/0 at T = T_w).
    """
    T, Tw = temperature_K, wall_temperature_K
    return ANNAND_RADIATION_CONSTANT * (T * T + Tw * Tw) * (T + Tw)


def ideal_otto_efficiency(compression_ratio, gamma):
    """Air-standard Otto efficiency 1 − ε^(1−γ) (thesis §2.2.3.1, Eq. 67–80) [-]."""
    return 1.0 - compression_ratio ** (1.0 - gamma)


def gas_exchange_relaxation(step_deg, open_flags, manifold_pressures_Pa, flow_constants_deg):
    """Target pressure and decay factor of the lumped gas exchange over one step.

    Each open valve ``k`` drives the cylinder pressure towards its manifold
    pressure :math:`p_k` at a rate :math:`1/\\theta_k` per crank degree:
    :math:`dp/d\\theta = \\sum_k (p_k - p)/\\theta_k` (a linearised orifice).
    Over a step Δθ this integrates exactly to
    :math:`p = p_t + (p^* - p_t)e^{-\\Delta\\theta\\sum 1/\\theta_k}` with
    :math:`p_t = \\sum (p_k/\\theta_k) / \\sum (1/\\theta_k)`, where p* is the
    pressure after the piston's adiabatic step. A constant of 0 means the
    pressure equals the manifold's at once.

    Returns
    -------
    target_Pa : float
    decay : float
        Factor multiplying (p* − p_t), in [0, 1).
    """
    rates = []
    for is_open, theta_k in zip(open_flags, flow_constants_deg):
        if is_open:
            rates.append(math.inf if theta_k <= 0.0 else 1.0 / theta_k)
    if any(math.isinf(r) for r in rates):
        inst = [p for o, p, t in zip(open_flags, manifold_pressures_Pa, flow_constants_deg) if o and t <= 0]
        return sum(inst) / len(inst), 0.0
    total = sum(rates)
    target = sum(r * p for r, p in zip(rates, [p for o, p in zip(open_flags, manifold_pressures_Pa) if o])) / total
    return target, math.exp(-step_deg * total)


def single_zone_cycle(theta_deg, volume_m3, wall_area_m2, *, cycle_deg, step_deg, omega_rad_s,
                      gamma, gas_constant_J_kgK, charge_temperature_K, valve_windows, heat_release_J,
                      vaporisation_J, heat_transfer=None, initial_pressure_Pa):
    """Cylinder pressure over one cycle in periodic steady state.

    Parameters
    ----------
    theta_deg : ndarray, shape (N,)
        Uniform grid over the cycle [deg], θ[0] = 0, endpoint excluded.
    volume_m3, wall_area_m2 : ndarray, shape (N,)
        Cylinder volume and gas-side wall area (Eq. 99) at the grid angles.
    cycle_deg, step_deg : float [deg]
    omega_rad_s : float
        Crank speed for the heat-transfer time step (Eq. 97) [rad/s].
    gamma, gas_constant_J_kgK : float
    charge_temperature_K : float
        Temperature of the trapped charge at valve closure [K] (residual gas ignored).
    valve_windows : list of (open_mask, manifold_pressure_Pa, flow_constant_deg)
        One entry per valve/port; ``open_mask`` (shape (N,)) is True where the
        valve is open during the step ending at that grid angle.
    heat_release_J, vaporisation_J : ndarray, shape (N,)
        Fuel heat δQ_f (Eq. 88) and vaporisation heat δQ_vap (Eq. 101) of the
        step ending at each grid angle [J].
    heat_transfer : dict or None
        ``bore_m``, ``piston_speed_m_s``, ``a_nu``, ``wall_temperature_K``,
        ``radiation`` (bool) for the Annand wall heat loss (Eq. 89–98); None = adiabatic.
    initial_pressure_Pa : float
        Pressure at θ = 0 to start the first of the two passes [Pa].

    Returns
    -------
    dict of ndarray, shape (N,)
        ``pressure_Pa``, ``temperature_K`` (NaN while a valve is open),
        ``wall_heat_J`` (δQ of each step), ``trapped_mass_kg`` (per grid
        point; NaN while open).

    Notes
    -----
    The recurrence is run over two cycles from ``initial_pressure_Pa`` and the
    second is returned, so the state at every event carries over from the
    previous cycle (a combustion that straddles θ = 0, as in a two-stroke
    firing at 360° ≡ 0°, is handled). The open phases forget the start value
    within a few flow constants.
    """
    n = theta_deg.size
    v = np.asarray(volume_m3, dtype=float)
    any_open, target, decay = _exchange_steps(n, step_deg, valve_windows)
    dt = math.radians(step_deg) / omega_rad_s
    R = gas_constant_J_kgK
    ht = heat_transfer
    if ht is not None:
        a_nu, bore, vp, tw, radiating = _wall_heat_inputs(ht)
    p_out = np.empty(n)
    t_out = np.full(n, np.nan)
    q_out = np.zeros(n)
    m_out = np.full(n, np.nan)
    p = float(initial_pressure_Pa)
    mass = p * v[0] / (R * charge_temperature_K)
    was_open = bool(any_open[0])
    qf = np.asarray(heat_release_J, dtype=float) - np.asarray(vaporisation_J, dtype=float)
    vl, area = v.tolist(), np.asarray(wall_area_m2, dtype=float).tolist()
    qf_l = qf.tolist()
    open_l, tgt_l, dec_l = any_open.tolist(), target.tolist(), decay.tolist()
    for k in range(1, 2 * n + 1):
        i = k % n
        if open_l[i]:
            p_star = first_law_step(p, vl[i - 1], vl[i], 0.0, gamma)
            p = tgt_l[i] + (p_star - tgt_l[i]) * dec_l[i]
            was_open = True
            q = 0.0
        else:
            if was_open:  # valves just closed at the previous grid point: trap the charge (Eq. 60)
                mass = p * vl[i - 1] / (R * charge_temperature_K)
                was_open = False
            if not mass > 0.0:  # nothing trapped (a pressure that underflows): named, not divided by
                raise _nonphysical(math.nan, float(theta_deg[i]), qf, mass, vl[i - 1], v, gamma, R,
                                   charge_temperature_K, ht)
            q = 0.0
            if ht is not None:
                T = p * vl[i - 1] / (mass * R)
                tf = T if T <= MAX_GAS_TEMPERATURE_K else MAX_GAS_TEMPERATURE_K  # above it in the first pass only
                hc = annand_convection_coefficient(mass / vl[i - 1], tf, bore, vp, a_nu)
                hr = annand_radiation_coefficient(T, tw) if radiating else 0.0
                q = (hc + hr) * (T - tw) * area[i - 1] * dt
            p = first_law_step(p, vl[i - 1], vl[i], qf_l[i] - q, gamma)
            if not 0.0 < p * vl[i] / (mass * R) <= (MAX_GAS_TEMPERATURE_K if k > n else math.inf):
                raise _nonphysical(p * vl[i] / (mass * R), float(theta_deg[i]), qf, mass, vl[i - 1], v, gamma, R,
                                   charge_temperature_K, ht)  # not a gas any more
        if k > n:
            p_out[i] = p
            q_out[i] = q
            if not open_l[i]:
                m_out[i] = mass
                t_out[i] = p * vl[i] / (mass * R)
    return {"pressure_Pa": p_out, "temperature_K": t_out, "wall_heat_J": q_out, "trapped_mass_kg": m_out}


def _exchange_steps(n: int, step_deg, valve_windows):
    """Where a valve is open over the grid of ``n`` steps, and each open step's exchange target [Pa] and decay.

    The target and decay of :func:`gas_exchange_relaxation` for the valves open in each step (only a few
    distinct combinations, each evaluated once); 0 where every valve is shut.
    """
    masks = [np.asarray(w[0], dtype=bool) for w in valve_windows]
    any_open = np.zeros(n, dtype=bool)
    for mk in masks:
        any_open |= mk
    target = np.zeros(n)
    decay = np.zeros(n)
    cache = {}
    for i in np.nonzero(any_open)[0]:
        key = tuple(bool(mk[i]) for mk in masks)
        if key not in cache:
            cache[key] = gas_exchange_relaxation(step_deg, key, [w[1] for w in valve_windows],
                                                 [w[2] for w in valve_windows])
        target[i], decay[i] = cache[key]
    return any_open, target, decay


def _wall_heat_inputs(ht: dict):
    """(a, B [m], V̄_p [m/s], T_w [K], radiation on) of :func:`single_zone_cycle`'s ``heat_transfer``.

    Raises
    ------
    UserError
        A wall temperature that is not above 0 K and at most :data:`MAX_GAS_TEMPERATURE_K`.
    """
    tw = ht["wall_temperature_K"]
    if not 0.0 < tw <= MAX_GAS_TEMPERATURE_K:
        raise UserError(f"engine.heat_transfer.wall_temperature_K: {tw:g} K is not a cylinder wall temperature; "
                        f"allowed up to {MAX_GAS_TEMPERATURE_K:g} K (the thesis: 350 K)")
    return ht["a_nu"], ht["bore_m"], ht["piston_speed_m_s"], tw, bool(ht["radiation"])


def _nonphysical(T, theta, fuel_heat_J, mass, volume, volumes, gamma, R, charge_T, ht) -> UserError:
    """The one-line error for a gas state outside (0, :data:`MAX_GAS_TEMPERATURE_K`], naming the key that drove it.

    Notes
    -----
    Three causes, tested in turn:

    1. the charge is too thin, density below :data:`MIN_CHARGE_DENSITY_KG_M3`,
       so the wall heat of one step (Eq. 89–98, explicit in the step) exceeds
       its energy: ``engine.gas_exchange.intake_pressure_Pa`` (Eq. 61);
    2. the fuel heat of a cycle, :math:`\\Delta T = \\sum\\delta Q_f / (m c_v)` with
       :math:`c_v = R/(\\gamma-1)`, alone heats the trapped charge past the
       limit: ``engine.combustion.heating_value_J_kg`` (Eq. 66, 88);
    3. otherwise the cylinder is too small for its wall:
       ``engine.geometry.stroke_m`` when the stroke (swept volume over the
       piston area) is below :data:`MIN_STROKE_TO_BORE` bores, else
       ``engine.geometry.bore_m``.
    """
    state = (f"the cylinder gas reaches {T:.3g} K at {theta:.1f}° crank (allowed (0, {MAX_GAS_TEMPERATURE_K:g}] K)"
             if mass > 0.0 else f"no gas is trapped at {theta:.1f}° crank (a trapped mass of {mass:.3g} kg)")
    rho = mass / volume
    if not rho >= MIN_CHARGE_DENSITY_KG_M3:
        return UserError(f"engine.gas_exchange.intake_pressure_Pa: {state}: the trapped charge is {rho:.3g} kg/m³, "
                         f"too thin for its wall heat; the intake pressure is absolute, in Pa (idle: about 3e4)")
    cv = R / (gamma - 1.0)
    rise = float(np.sum(np.clip(fuel_heat_J, 0.0, None))) / (mass * cv)
    if charge_T + rise > MAX_GAS_TEMPERATURE_K:
        return UserError(f"engine.combustion.heating_value_J_kg: {state}: the fuel heat of one cycle raises the "
                         f"trapped charge by {rise:.3g} K; check the heating value (gasoline 44e6 J/kg), "
                         f"efficiency and air_fuel_ratio")
    if ht is not None:
        bore = ht["bore_m"]
        stroke = float(np.ptp(volumes)) / (math.pi / 4.0 * bore * bore)
        key = "stroke_m" if stroke < MIN_STROKE_TO_BORE * bore else "bore_m"
        return UserError(f"engine.geometry.{key}: {state}: a {stroke:.3g} m stroke on a {bore:.3g} m bore leaves "
                         f"{volume:.3g} m³ of gas against its wall, which the wall heat of one step overturns; "
                         f"the sizes are in metres")
    return UserError(f"engine: {state}; check the [engine] values")


def firing_heat_release(theta_deg, *, cycle_deg, firing_tdc_deg, fuel_fractions, advance_deg, duration_deg,
                        law, a, m, fuel_energy_J, phases=None):
    """Fuel heat released in each grid step (thesis Eq. 87–88) [J].

    Parameters
    ----------
    theta_deg : ndarray, shape (N,)
        Uniform cycle grid [deg].
    cycle_deg : float
    firing_tdc_deg : sequence of float
        Firing TDC angles within the cycle [deg].
    fuel_fractions : sequence of float
        Share of ``fuel_energy_J`` burned at each firing [-].
    advance_deg : float
        Start of combustion before firing TDC, θ_TDC − θ_ic [deg] (negative = after TDC).
    duration_deg : float
        Combustion duration Δθ [deg] (Wiebe law).
    law : {"wiebe", "double-wiebe", "instantaneous"}
        ``instantaneous`` releases all the heat in the step ending at the first
        grid angle at or after θ_ic (constant-volume heat addition for the
        ideal Otto cycle when θ_ic is TDC); ``double-wiebe`` burns in the
        ``phases`` of :func:`double_wiebe_burned_fraction`.
    a, m : float
        Wiebe constants.
    fuel_energy_J : float
        η_c · m_fuel · Q_HV of a full charge [J] (Eq. 66, 88).
    phases : sequence of (fraction, duration_deg, m), optional
        ``law = "double-wiebe"`` only: the combustion phases [-, deg, -].

    Returns
    -------
    dq : ndarray, shape (N,)
        Heat released in the step ending at each grid angle [J]; cyclic.
    """
    step = theta_deg[1] - theta_deg[0]
    dq = np.zeros(theta_deg.size)
    for tdc, frac in zip(firing_tdc_deg, fuel_fractions):
        start = tdc - advance_deg
        d = forward_distance_deg(theta_deg, start, cycle_deg)  # degrees since combustion start
        # the step (θ_i − h, θ_i] measured from the start: d_i − h may be negative (just started)
        if law == "instantaneous":
            hit = (d < step - 1e-9 * step)
            xb, xb_prev = hit.astype(float), np.zeros_like(d)
        elif law == "double-wiebe":
            xb = double_wiebe_burned_fraction(d, 0.0, phases, a)
            xb_prev = double_wiebe_burned_fraction(d - step, 0.0, phases, a)
        else:
            xb = wiebe_burned_fraction(d, 0.0, duration_deg, a, m)
            xb_prev = wiebe_burned_fraction(d - step, 0.0, duration_deg, a, m)
        dq += frac * fuel_energy_J * (xb - xb_prev)
    return dq


def vaporisation_heat(theta_deg, *, cycle_deg, windows, fuel_mass_kg, fuel_fractions, latent_heat_J_kg):
    """Heat taken by fuel vaporisation in each grid step (thesis Eq. 100–101) [J].

    The fuel vaporises at a constant rate per crank angle between the closing
    of the valves (``windows[k][0]``) and the start of combustion
    (``windows[k][1]``) of each firing: :math:`\\dot m_{vap} = m_{fuel}/\\theta_{vap}`.
    """
    step = theta_deg[1] - theta_deg[0]
    out = np.zeros(theta_deg.size)
    for (closed_deg, start_deg), frac in zip(windows, fuel_fractions):
        span = (start_deg - closed_deg) % cycle_deg
        if span <= 0.0:
            continue
        d = forward_distance_deg(theta_deg, closed_deg, cycle_deg)
        # overlap of the step (d − h, d] with (0, span]
        overlap = np.clip(np.minimum(d, span) - np.maximum(d - step, 0.0), 0.0, None)
        out += frac * fuel_mass_kg * latent_heat_J_kg * overlap / span
    return out
