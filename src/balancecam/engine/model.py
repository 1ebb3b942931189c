"""One call from a validated :class:`~balancecam.engine.config.EngineConfig` to the
engine's torque over one cycle: :func:`run_engine` → :class:`EngineCycle`.

The total engine torque (thesis Eq. 4) is the sum of

- driving torque :math:`(p - p_{atm})\\,dV/d\\theta` (Eq. 5, 7; exact or series kinematics),
- reciprocating inertia torque :math:`\\propto\\omega^2` (Eq. 8–12),
- valve-spring torque (Eq. 13–15), speed independent,
- oil-dipper torque :math:`\\propto\\omega^2` (Eq. 16),
- friction (Eq. 17–21): hydrodynamic parts :math:`\\propto\\omega`, the dry
  piston friction frozen at the nominal speed,

so that ``torque(ω) = T0 + T1·ω + T2·ω²`` exactly, with arrays T0, T1, T2 on
the crank grid (:meth:`EngineCycle.torque_coefficients`). Two parts depend on
speed in a way this polynomial does not carry and are frozen at the nominal
speed: the pressure trace (the Annand heat loss per degree scales with the
time per degree) and the dry piston friction, whose side force mixes the
speed-independent gas force with the ω²-dependent inertia force inside an
absolute value. Both change little over a ±5 % speed swing.
Several cylinders add their torques shifted by their firing offsets (§2.3.3).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from ..cam import resample_periodic
from . import inertia as inertia_mod
from . import kinematics as kin
from . import losses, thermo
from .config import EngineConfig, InertiaComponentsConfig, read_torque_csv
from .cycles import crank_grid, even_firing_offsets, forward_distance_deg, periodic_shift, window_mask

COMPONENTS = ("driving", "inertia", "valve", "dipper", "friction")


@dataclasses.dataclass(frozen=True)
class EngineCycle:
    """The engine over one cycle on a uniform crank-angle grid.

    Attributes
    ----------
    theta_rad : ndarray, shape (N,)
        Crank angle [rad], θ[0] = 0, endpoint excluded.
    cycle_deg : float
        Cycle length [deg].
    gear_ratio : float
        Crank turns per cam turn [-].
    speed_rpm, omega_nominal_rad_s : float
        Nominal mean speed [rpm], [rad/s].
    inertia_kg_m2 : float
        Total rotating inertia, flywheel scale applied [kg m²].
    flywheel_scale : float
    volume_m3, pressure_Pa, temperature_K : ndarray
        Cylinder 1's volume, absolute pressure and gas temperature (NaN while a
        valve is open); NaN everywhere for ``source = "csv"``.
    driving_Nm, inertia_Nm, valve_Nm, dipper_Nm, friction_Nm, total_Nm : ndarray
        Torque components at the nominal speed, all cylinders [N m]
        (NaN components for ``source = "csv"``, whose torque is the total).
    valve_intake_Nm, valve_exhaust_Nm : ndarray
        The two parts of ``valve_Nm`` [N m].
    heat_release_J, wall_heat_J : ndarray
        Cylinder 1's fuel heat and wall heat loss per grid step [J].
    n_cylinders : int
    firing_offsets_deg : tuple
    displacement_m3 : float
        Swept volume of all cylinders [m³].
    source : str
    """

    theta_rad: np.ndarray
    cycle_deg: float
    gear_ratio: float
    speed_rpm: float
    omega_nominal_rad_s: float
    inertia_kg_m2: float
    flywheel_scale: float
    volume_m3: np.ndarray
    pressure_Pa: np.ndarray
    temperature_K: np.ndarray
    driving_Nm: np.ndarray
    inertia_Nm: np.ndarray
    valve_Nm: np.ndarray
    valve_intake_Nm: np.ndarray
    valve_exhaust_Nm: np.ndarray
    dipper_Nm: np.ndarray
    friction_Nm: np.ndarray
    total_Nm: np.ndarray
    heat_release_J: np.ndarray
    wall_heat_J: np.ndarray
    n_cylinders: int
    firing_offsets_deg: tuple
    displacement_m3: float
    source: str
    _coefficients: tuple = dataclasses.field(repr=False, default=())

    @property
    def theta_deg(self) -> np.ndarray:
        return np.degrees(self.theta_rad)

    @property
    def step_rad(self) -> float:
        return float(self.theta_rad[1] - self.theta_rad[0])

    def torque_coefficients(self):
        """Arrays (T0, T1, T2) with ``torque(ω) = T0 + T1·ω + T2·ω²`` at every grid angle.

        Returns
        -------
        T0 : ndarray [N m]
        T1 : ndarray [N m s/rad]
        T2 : ndarray [N m s²/rad²]
        """
        return tuple(c.copy() for c in self._coefficients)

    def torque(self, omega_rad_s):
        """Total engine torque at each grid angle for the speed at that angle [N m].

        Parameters
        ----------
        omega_rad_s : float or ndarray, shape (N,) [rad/s]
        """
        t0, t1, t2 = self._coefficients
        w = np.asarray(omega_rad_s, dtype=float)
        return t0 + t1 * w + t2 * w * w

    @property
    def indicated_work_J(self) -> float:
        """Net indicated work per cycle of all cylinders, ∮ p dV = ∮ T_d dθ [J]."""
        if self.source != "model":
            return float("nan")
        v, p = self.volume_m3, self.pressure_Pa
        dv = np.roll(v, -1) - v
        return float(self.n_cylinders * np.sum(0.5 * (p + np.roll(p, -1)) * dv))

    @property
    def imep_Pa(self) -> float:
        """Indicated mean effective pressure, work per cycle / displacement [Pa]."""
        return self.indicated_work_J / self.displacement_m3


def rotating_inertia(engine: EngineConfig):
    """Engine and flywheel inertia [kg m²] as given or from components (Eq. 53–59).

    Returns
    -------
    engine_part, flywheel_part : float
        Without and of the flywheel (before ``flywheel_scale``), for all cylinders.
    """
    cfg = engine.inertia
    if cfg.method == "given":
        return cfg.engine_kg_m2, cfg.flywheel_kg_m2
    g = engine.geometry
    c = cfg.components or InertiaComponentsConfig()
    r = 0.5 * g.stroke_m
    per_cylinder = (inertia_mod.piston_equivalent_inertia(g.piston_mass_kg, r, g.rod_length_m)
                    + inertia_mod.rod_inertia(g.rod_mass_kg, g.rod_length_m, r)
                    + 2.0 * inertia_mod.block_inertia(c.crank_arm_width_m, c.crank_arm_height_m,
                                                      c.crank_arm_thickness_m, r, c.density_kg_m3)
                    + 2.0 * inertia_mod.block_inertia(c.counterweight_width_m, c.counterweight_height_m,
                                                      c.counterweight_thickness_m, c.counterweight_radius_m,
                                                      c.density_kg_m3)
                    + inertia_mod.cylinder_inertia(c.crank_pin_radius_m, c.crank_pin_length_m, c.density_kg_m3))
    shaft = 2.0 * inertia_mod.cylinder_inertia(c.main_shaft_radius_m, c.main_shaft_length_m, c.density_kg_m3)
    flywheel = inertia_mod.stepped_disc_inertia(c.flywheel_hub_thickness_m, c.flywheel_hub_radius_m,
                                                c.flywheel_rim_thickness_m, c.flywheel_rim_radius_m,
                                                c.flywheel_density_kg_m3)
    return engine.cylinders.count * per_cylinder + shaft, flywheel


def cylinder_cycle(engine: EngineConfig, theta_deg):
    """Thermodynamic cycle and torque coefficients of one cylinder (firing at the nominal angles).

    Returns
    -------
    dict
        ``volume_m3``, ``pressure_Pa``, ``temperature_K``, ``heat_release_J``,
        ``wall_heat_J`` and, per component name, ``(T0, T1, T2)`` arrays.
    """
    spec = engine.spec
    g, gx = engine.geometry, engine.gas_exchange
    r, l, method = 0.5 * g.stroke_m, g.rod_length_m, engine.kinematics
    th = np.radians(theta_deg)
    step = float(theta_deg[1] - theta_deg[0])
    omega = engine.speed_rpm * 2.0 * math.pi / 60.0
    vol = kin.cylinder_volume(th, g.bore_m, g.stroke_m, l, g.compression_ratio, method)
    area = kin.liner_area(th, g.bore_m, g.stroke_m, l, method) + 2.0 * kin.piston_area(g.bore_m)  # Eq. 99, flat crown and head
    vd = kin.displaced_volume(g.bore_m, g.stroke_m)
    cyc = spec.cycle_deg
    # valve windows: the open mask of the step ending at θ_i is taken at the step's midpoint
    mid = theta_deg - 0.5 * step
    intake_open = window_mask(mid, gx.intake_open_deg, gx.intake_close_deg, spec.pattern_deg)
    exhaust_open = window_mask(mid, gx.exhaust_open_deg, gx.exhaust_close_deg, spec.pattern_deg)
    windows = [(intake_open, gx.intake_pressure_Pa, gx.intake_flow_deg),
               (exhaust_open, gx.exhaust_pressure_Pa, gx.exhaust_flow_deg)]
    c = engine.combustion
    firings = [f + k * spec.pattern_deg for k in range(int(round(cyc / spec.pattern_deg)))
               for f in spec.firing_tdc_deg[:1]]
    fractions = [1.0] + [c.second_firing_fraction] * (len(firings) - 1)
    m_air = thermo.trapped_air_mass(gx.intake_pressure_Pa, vd, engine.atmospheric_temperature_K, engine.gas.gas_constant_J_kgK)
    m_fuel = m_air / c.air_fuel_ratio  # Eq. 62
    if c.efficiency_model == "lambda":
        eta = thermo.combustion_efficiency(thermo.relative_air_fuel_ratio(c.air_fuel_ratio, c.stoichiometric_air_fuel_ratio),
                                           c.max_efficiency)
    else:
        eta = c.efficiency
    if c.enabled:
        dq = thermo.firing_heat_release(theta_deg, cycle_deg=cyc, firing_tdc_deg=firings, fuel_fractions=fractions,
                                        advance_deg=c.ignition_advance_deg, duration_deg=c.duration_deg, law=c.law,
                                        a=c.wiebe_a, m=c.wiebe_m, fuel_energy_J=eta * m_fuel * c.heating_value_J_kg)
    else:
        dq = np.zeros(theta_deg.size)
    if c.enabled and engine.vaporisation.enabled:
        closes = [gx.intake_close_deg, gx.exhaust_close_deg]
        vap_windows = []
        for f in firings:
            start = f - c.ignition_advance_deg
            span = min(float(forward_distance_deg(start, x, spec.pattern_deg)) for x in closes)
            vap_windows.append((start - span, start))
        vap = thermo.vaporisation_heat(theta_deg, cycle_deg=cyc, windows=vap_windows, fuel_mass_kg=m_fuel,
                                       fuel_fractions=fractions, latent_heat_J_kg=engine.vaporisation.latent_heat_J_kg)
    else:
        vap = np.zeros(theta_deg.size)
    ht = None
    if engine.heat_transfer.enabled:
        h = engine.heat_transfer
        ht = dict(a_nu=h.annand_a, bore_m=g.bore_m, piston_speed_m_s=thermo.mean_piston_speed(g.stroke_m, engine.speed_rpm),
                  wall_temperature_K=h.wall_temperature_K, radiation=h.radiation)
    gas = thermo.single_zone_cycle(theta_deg, vol, area, cycle_deg=cyc, step_deg=step, omega_rad_s=omega,
                                   gamma=engine.gas.gamma, gas_constant_J_kgK=engine.gas.gas_constant_J_kgK,
                                   charge_temperature_K=engine.atmospheric_temperature_K, valve_windows=windows,
                                   heat_release_J=dq, vaporisation_J=vap, heat_transfer=ht,
                                   initial_pressure_Pa=gx.exhaust_pressure_Pa)
    p = gas["pressure_Pa"]
    zero = np.zeros(theta_deg.size)
    dvdth = kin.volume_rate(th, g.bore_m, g.stroke_m, l, method)
    gauge = p - engine.atmospheric_pressure_Pa
    comps = {"driving": (gauge * dvdth, zero, zero)}  # Eq. 5, 7
    m_a, m_b = inertia_mod.reciprocating_masses(g.piston_mass_kg, g.rod_mass_kg, g.rod_fraction_at_pin)
    if engine.inertia.reciprocating_torque:
        comps["inertia"] = (zero, zero, inertia_mod.reciprocating_torque_coefficient(th, r, l, m_b, method))
    else:
        comps["inertia"] = (zero, zero, zero)
    v = engine.valves
    vi = ve = zero
    if v.enabled:
        li, dli = losses.valve_lift(theta_deg, gx.intake_open_deg, gx.intake_close_deg,
                                    v.intake_cam_lift_m * v.intake_rocker_ratio, v.lift_law, spec.pattern_deg)
        le, dle = losses.valve_lift(theta_deg, gx.exhaust_open_deg, gx.exhaust_close_deg,
                                    v.exhaust_cam_lift_m * v.exhaust_rocker_ratio, v.lift_law, spec.pattern_deg)
        vi = losses.valve_spring_torque(li, dli, v.spring_rate_N_m, v.spring_preload_N)
        ve = losses.valve_spring_torque(le, dle, v.spring_rate_N_m, v.spring_preload_N)
    comps["valve_intake"] = (vi, zero, zero)
    comps["valve_exhaust"] = (ve, zero, zero)
    d = engine.dipper
    comps["dipper"] = (zero, zero, losses.dipper_torque_coefficient(th, r, d.length_m, d.thickness_m,
                                                                    d.oil_density_kg_m3, d.drag_coefficient)
                       if d.enabled else zero)
    f = engine.friction
    if f.enabled:
        # pin force along +x (away from the crank): gas pushes towards the crank, d'Alembert force −m_b ẍ
        axial = -gauge * kin.piston_area(g.bore_m) + omega ** 2 * inertia_mod.reciprocating_force_coefficient(th, r, l, m_b, method)
        side = losses.piston_side_force(axial, th, r, l, method)
        dry = losses.piston_dry_friction_torque(side, th, r, l, f.piston_dry_coefficient, method)
        visc = (losses.piston_viscous_friction_coefficient(th, r, l, f.piston_viscous_N_s_m, method)
                + losses.conrod_bearing_friction_coefficient(th, r, l, f.conrod_bearing_N_m_s, method)
                + losses.main_bearing_friction_coefficient(f.main_bearing_N_m_s))
        comps["friction"] = (dry, visc * np.ones(theta_deg.size), zero)
    else:
        comps["friction"] = (zero, zero, zero)
    return dict(volume_m3=vol, pressure_Pa=p, temperature_K=gas["temperature_K"], heat_release_J=dq,
                wall_heat_J=gas["wall_heat_J"], components=comps)


def _firing_offsets(engine: EngineConfig):
    cyl = engine.cylinders
    if cyl.firing_offsets_deg:
        return tuple(cyl.firing_offsets_deg)
    return even_firing_offsets(cyl.count, engine.spec.cycle_deg)


def run_engine(engine: EngineConfig, *, base_dir=None) -> EngineCycle:
    """Engine torque over one cycle on the crank grid.

    Parameters
    ----------
    engine : EngineConfig
        The validated ``[engine]`` section.
    base_dir : path-like, optional
        Folder against which ``torque_csv`` is resolved (the problem file's folder).

    Returns
    -------
    EngineCycle
    """
    spec = engine.spec
    theta_deg = crank_grid(spec.cycle_deg, engine.crank_step_deg)
    n = theta_deg.size
    omega = engine.speed_rpm * 2.0 * math.pi / 60.0
    eng_I, fly_I = rotating_inertia(engine)
    inertia_total = eng_I + engine.flywheel_scale * fly_I
    g = engine.geometry
    disp = engine.cylinders.count * kin.displaced_volume(g.bore_m, g.stroke_m)
    common = dict(theta_rad=np.radians(theta_deg), cycle_deg=spec.cycle_deg, gear_ratio=engine.effective_gear_ratio,
                  speed_rpm=engine.speed_rpm, omega_nominal_rad_s=omega, inertia_kg_m2=inertia_total,
                  flywheel_scale=engine.flywheel_scale, displacement_m3=disp, source=engine.source)
    if engine.source == "csv":
        path = Path(engine.torque_csv)
        if not path.is_absolute():
            path = Path(base_dir or ".") / path
        ang, tq = read_torque_csv(path, spec.cycle_deg)
        t0 = resample_periodic(ang, tq, theta_deg, spec.cycle_deg)
        nan = np.full(n, np.nan)
        zero = np.zeros(n)
        return EngineCycle(volume_m3=nan, pressure_Pa=nan, temperature_K=nan, driving_Nm=nan, inertia_Nm=nan,
                           valve_Nm=nan, valve_intake_Nm=nan, valve_exhaust_Nm=nan, dipper_Nm=nan, friction_Nm=nan,
                           total_Nm=t0.copy(), heat_release_J=nan, wall_heat_J=nan, n_cylinders=engine.cylinders.count,
                           firing_offsets_deg=_firing_offsets(engine), _coefficients=(t0, zero, zero.copy()), **common)
    one = cylinder_cycle(engine, theta_deg)
    offsets = _firing_offsets(engine)
    step = engine.crank_step_deg
    comps = {}
    for name, (c0, c1, c2) in one["components"].items():
        comps[name] = tuple(sum(periodic_shift(c, off, step) for off in offsets) for c in (c0, c1, c2))
    at_speed = {k: c[0] + c[1] * omega + c[2] * omega ** 2 for k, c in comps.items()}
    coeffs = tuple(sum(comps[k][j] for k in comps) for j in range(3))
    valve = at_speed["valve_intake"] + at_speed["valve_exhaust"]
    return EngineCycle(volume_m3=one["volume_m3"], pressure_Pa=one["pressure_Pa"], temperature_K=one["temperature_K"],
                       driving_Nm=at_speed["driving"], inertia_Nm=at_speed["inertia"], valve_Nm=valve,
                       valve_intake_Nm=at_speed["valve_intake"], valve_exhaust_Nm=at_speed["valve_exhaust"],
                       dipper_Nm=at_speed["dipper"], friction_Nm=at_speed["friction"],
                       total_Nm=coeffs[0] + coeffs[1] * omega + coeffs[2] * omega ** 2,
                       heat_release_J=one["heat_release_J"], wall_heat_J=one["wall_heat_J"],
                       n_cylinders=engine.cylinders.count, firing_offsets_deg=offsets, _coefficients=coeffs, **common)
