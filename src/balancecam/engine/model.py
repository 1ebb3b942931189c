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
from typing import Optional

import numpy as np
from scipy import optimize

from ..cam import resample_periodic
from ..errors import ProblemError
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
    load_solution: Optional["LoadSolution"] = None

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
        """Indicated mean effective pressure, work per cycle / displacement [Pa].

        Net: the integral over the whole cycle, pumping loop included."""
        return self.indicated_work_J / self.displacement_m3

    @property
    def brake_torque_Nm(self) -> float:
        """Cycle-mean crank torque at the nominal speed, the torque the load takes [N m]."""
        return float(np.mean(self.total_Nm))

    @property
    def brake_power_W(self) -> float:
        """Brake power at the nominal speed, T_b ω [W]."""
        return self.brake_torque_Nm * self.omega_nominal_rad_s

    @property
    def bmep_Pa(self) -> float:
        """Brake mean effective pressure, T_b Θ_cycle / V_d [Pa] (Heywood 1988, Eq. 2.19)."""
        return self.brake_torque_Nm * math.radians(self.cycle_deg) / self.displacement_m3

    @property
    def fmep_Pa(self) -> float:
        """Friction mean effective pressure, imep − bmep [Pa] (Heywood 1988, §2.7).

        Everything between the net indicated and the brake work: piston,
        bearing and valve-train friction and the oil dipper (the pumping loop
        is in the net imep); NaN for a measured torque."""
        return self.imep_Pa - self.bmep_Pa

    @property
    def friction_power_W(self) -> float:
        """Power lost between the piston and the crank, fmep V_d ω / Θ_cycle [W]."""
        return self.fmep_Pa * self.displacement_m3 * self.omega_nominal_rad_s / math.radians(self.cycle_deg)

    @property
    def indicated_power_W(self) -> float:
        """Net indicated power, imep V_d ω / Θ_cycle [W]."""
        return self.imep_Pa * self.displacement_m3 * self.omega_nominal_rad_s / math.radians(self.cycle_deg)

    @property
    def mechanical_efficiency(self) -> float:
        """bmep / imep, the share of the net indicated work that reaches the crank [-]
        (Heywood 1988, Eq. 2.18, with the pumping loop in the net imep)."""
        return self.bmep_Pa / self.imep_Pa

    def performance(self) -> dict:
        """Brake, indicated and friction figures at the nominal speed, and the load target's result.

        Returns
        -------
        dict
            ``brake_torque_Nm``, ``brake_power_W``, ``bmep_Pa``, ``fmep_Pa``,
            ``friction_power_W``, ``indicated_power_W``, ``mechanical_efficiency``
            and, with a load target, ``load_target`` (:meth:`LoadSolution.as_dict`);
            ``friction_check`` (:func:`~balancecam.engine.losses.friction_plausibility`,
            None for a measured torque or a cycle without positive imep).
        """
        out = {k: float(getattr(self, k)) for k in ("brake_torque_Nm", "brake_power_W", "bmep_Pa", "fmep_Pa",
                                                    "friction_power_W", "indicated_power_W", "mechanical_efficiency")}
        out["load_target"] = None if self.load_solution is None else self.load_solution.as_dict()
        if self.source == "model" and self.imep_Pa > 0:
            per_four_stroke = losses.FOUR_STROKE_CYCLE_RAD / math.radians(self.cycle_deg)
            check = losses.friction_plausibility(self.fmep_Pa * per_four_stroke, self.imep_Pa * per_four_stroke,
                                                 self.speed_rpm)
            out["friction_check"] = dict(check, mechanical_efficiency_band=list(check["mechanical_efficiency_band"]))
        else:
            out["friction_check"] = None
        return out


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
    engine_part = inertia_mod.total_inertia(
        piston=inertia_mod.piston_equivalent_inertia(g.piston_mass_kg, r, g.rod_length_m),
        rod=inertia_mod.rod_inertia(g.rod_mass_kg, g.rod_length_m, r),
        counterweight=inertia_mod.block_inertia(c.counterweight_width_m, c.counterweight_height_m,
                                                c.counterweight_thickness_m, c.counterweight_radius_m,
                                                c.density_kg_m3),
        crank_arm=inertia_mod.block_inertia(c.crank_arm_width_m, c.crank_arm_height_m, c.crank_arm_thickness_m, r,
                                            c.density_kg_m3),
        main_shaft=inertia_mod.cylinder_inertia(c.main_shaft_radius_m, c.main_shaft_length_m, c.density_kg_m3),
        crank_pin=inertia_mod.cylinder_inertia(c.crank_pin_radius_m, c.crank_pin_length_m, c.density_kg_m3),
        flywheel=0.0, cylinders=engine.cylinders.count)
    flywheel = inertia_mod.stepped_disc_inertia(c.flywheel_hub_thickness_m, c.flywheel_hub_radius_m,
                                                c.flywheel_rim_thickness_m, c.flywheel_rim_radius_m,
                                                c.flywheel_density_kg_m3)
    return engine_part, flywheel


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
    dq, vap = _fuel_heat(engine, theta_deg, vd)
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
    comps.update(_loss_torques(engine, theta_deg, p, gauge, m_b))
    return dict(volume_m3=vol, pressure_Pa=p, temperature_K=gas["temperature_K"], heat_release_J=dq,
                wall_heat_J=gas["wall_heat_J"], components=comps)


def _fuel_heat(engine: EngineConfig, theta_deg, vd):
    """Fuel heat release δQ_f (Eq. 62–65, 88) and vaporisation heat δQ_vap (Eq. 101) of each step [J].

    The charge is the intake's at the atmospheric temperature in the displaced volume ``vd`` [m³]; every
    firing of the cycle burns its fraction of it. Zeros where combustion (or vaporisation) is off.
    """
    spec, gx = engine.spec, engine.gas_exchange
    cyc = spec.cycle_deg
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
                                        advance_deg=c.start_advance_deg, duration_deg=c.duration_deg, law=c.law,
                                        a=c.wiebe_a, m=c.wiebe_m, fuel_energy_J=eta * m_fuel * c.heating_value_J_kg,
                                        phases=c.phases)
    else:
        dq = np.zeros(theta_deg.size)
    if c.enabled and engine.vaporisation.enabled:
        closes = [gx.intake_close_deg, gx.exhaust_close_deg]
        vap_windows = []
        for f in firings:
            start = f - c.start_advance_deg
            span = min(float(forward_distance_deg(start, x, spec.pattern_deg)) for x in closes)
            vap_windows.append((start - span, start))
        vap = thermo.vaporisation_heat(theta_deg, cycle_deg=cyc, windows=vap_windows, fuel_mass_kg=m_fuel,
                                       fuel_fractions=fractions, latent_heat_J_kg=engine.vaporisation.latent_heat_J_kg)
    else:
        vap = np.zeros(theta_deg.size)
    return dq, vap


def _loss_torques(engine: EngineConfig, theta_deg, p, gauge, m_b) -> dict:
    """The valve springs', the dipper's and friction's torque coefficients ``(T0, T1, T2)`` of one cylinder.

    ``p`` and ``gauge`` are the cylinder's absolute and gauge pressure [Pa] at ``theta_deg``, ``m_b`` its
    reciprocating mass [kg] (the piston friction's pin force).
    """
    spec, g, gx = engine.spec, engine.geometry, engine.gas_exchange
    r, l, method = 0.5 * g.stroke_m, g.rod_length_m, engine.kinematics
    th = np.radians(theta_deg)
    omega = engine.speed_rpm * 2.0 * math.pi / 60.0
    vd = kin.displaced_volume(g.bore_m, g.stroke_m)
    zero = np.zeros(theta_deg.size)
    comps = {}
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
    if f.enabled and f.model == "fmep":
        t0, t1, t2 = losses.fmep_torque_coefficients(
            vd, losses.FOUR_STROKE_CYCLE_RAD, peak_pressure_Pa=float(np.max(p)), constant_Pa=f.fmep_constant_Pa,
            per_krpm_Pa=f.fmep_per_krpm_Pa, per_krpm2_Pa=f.fmep_per_krpm2_Pa,
            peak_pressure_factor=f.fmep_peak_pressure_factor)
        ones = np.ones(theta_deg.size)
        comps["friction"] = (t0 * ones, t1 * ones, t2 * ones)
    elif f.enabled:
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
    return comps


def _firing_offsets(engine: EngineConfig):
    cyl = engine.cylinders
    if cyl.firing_offsets_deg:
        return tuple(cyl.firing_offsets_deg)
    return even_firing_offsets(cyl.count, engine.spec.cycle_deg)


def run_engine(engine: EngineConfig, *, base_dir=None, load_key: str = "engine.load") -> EngineCycle:
    """Engine torque over one cycle on the crank grid.

    Parameters
    ----------
    engine : EngineConfig
        The validated ``[engine]`` section. With ``engine.load`` set, the
        intake pressure (spark ignition) or the fuelling (compression
        ignition) is first found that meets the load target
        (:func:`solve_load`).
    base_dir : path-like, optional
        Folder against which ``torque_csv`` is resolved (the problem file's folder).
    load_key : str
        Key path of ``engine.load`` for error messages (a scenario's own load).

    Returns
    -------
    EngineCycle
        With ``load_solution`` set when ``engine.load`` is.

    Raises
    ------
    balancecam.errors.ProblemError
        The load target is out of reach (above full load, below closed throttle).
    """
    if engine.load is not None:
        resolved, solution = solve_load(engine, key=load_key)
        return dataclasses.replace(_run_engine(resolved, base_dir), load_solution=solution)
    return _run_engine(engine, base_dir)


@dataclasses.dataclass(frozen=True)
class LoadSolution:
    """How an engine's load target was met.

    Attributes
    ----------
    key : str
        The target's key (``brake_power_W``, ``brake_torque_Nm`` or ``imep_Pa``).
    target, achieved : float
        The target and the value the engine reaches, in the key's unit.
    variable : str
        The key the solve set (``gas_exchange.intake_pressure_Pa`` or ``combustion.air_fuel_ratio``).
    value : float
        Its value, in its unit [Pa] or [-].
    bracket : (float, float)
        The variable's search interval; its ends are closed throttle and full load.
    full_load : float
        The target key's value at the full-load end of the bracket.
    evaluations : int
        Engine cycles run.
    """

    key: str
    target: float
    achieved: float
    variable: str
    value: float
    bracket: tuple
    full_load: float
    evaluations: int

    @property
    def relative_error(self) -> float:
        return (self.achieved - self.target) / self.target

    def as_dict(self) -> dict:
        return {"key": self.key, "target": self.target, "achieved": self.achieved,
                "relative_error": self.relative_error, "variable": self.variable, "value": self.value,
                "bracket": list(self.bracket), "full_load": self.full_load, "evaluations": self.evaluations}


_LOAD_UNITS = {"brake_power_W": ("W", 1.0), "brake_torque_Nm": ("N m", 1.0), "imep_Pa": ("bar", 1e-5)}


def _with_load_variable(engine: EngineConfig, x: float) -> EngineConfig:
    """The engine with the load variable at ``x``: intake pressure [Pa] (spark) or equivalence ratio [-] (compression)."""
    if engine.combustion.ignition == "compression":
        afr = engine.combustion.stoichiometric_air_fuel_ratio / x
        return dataclasses.replace(engine, load=None, combustion=dataclasses.replace(engine.combustion, air_fuel_ratio=afr))
    return dataclasses.replace(engine, load=None,
                               gas_exchange=dataclasses.replace(engine.gas_exchange, intake_pressure_Pa=x))


def solve_load(engine: EngineConfig, *, key: str = "engine.load"):
    """The engine whose intake pressure or fuelling meets ``engine.load``.

    Parameters
    ----------
    engine : EngineConfig
        With ``load`` set (``source = "model"``, combustion on).
    key : str
        Key path of the load section, for error messages.

    Returns
    -------
    resolved : EngineConfig
        ``engine`` with ``load = None`` and the intake pressure (spark
        ignition) or the air–fuel ratio (compression ignition) that meets the target.
    solution : LoadSolution

    Raises
    ------
    balancecam.errors.ProblemError
        The target lies above the full-load end of the search (wide-open
        throttle, or the richest fuelling) or below its other end.

    Notes
    -----
    A bracketed root find (Brent's method, :func:`scipy.optimize.brentq`) of
    ``f(x) − target`` on the engine model itself, the variable ``x`` being the
    intake pressure in [min_intake_pressure_Pa, max_intake_pressure_Pa]
    (spark ignition: the throttle) or the fuel–air equivalence ratio
    φ = AFR_st/AFR in [min_equivalence_ratio, max_equivalence_ratio]
    (compression ignition: the fuel pump rack, air unthrottled). Brake torque
    and imep rise monotonically with either; the ends are evaluated first so
    a target out of reach is named with the value at full load.
    """
    load = engine.load
    name, target = load.target
    unit, show = _LOAD_UNITS[name]
    compression = engine.combustion.ignition == "compression"
    if compression:
        lo, hi = load.min_equivalence_ratio, load.max_equivalence_ratio
        variable = "combustion.air_fuel_ratio"
    else:
        lo = load.min_intake_pressure_Pa
        hi = load.max_intake_pressure_Pa if load.max_intake_pressure_Pa is not None else engine.atmospheric_pressure_Pa
        variable = "gas_exchange.intake_pressure_Pa"
        if hi <= lo:
            raise ProblemError(f"{key}.min_intake_pressure_Pa", f"must be below the full-load intake pressure "
                               f"({hi:g} Pa), got {lo:g}")
    count = [0]

    def value(x):
        count[0] += 1
        with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
            cyc = _run_engine(_with_load_variable(engine, x), None)
        out = {"brake_power_W": cyc.brake_power_W, "brake_torque_Nm": cyc.brake_torque_Nm, "imep_Pa": cyc.imep_Pa}[name]
        if not math.isfinite(out):
            what = "equivalence ratio" if compression else "intake pressure"
            limit = "max_equivalence_ratio" if compression else "max_intake_pressure_Pa"
            raise ProblemError(f"{key}.{name}", f"the engine model does not solve at {what} {x:g} (the cycle's "
                               f"temperature leaves the gas-property fits); lower {key}.{limit} or check the "
                               "combustion and gas-exchange keys")
        return out

    f_lo, f_hi = value(lo), value(hi)
    at_speed = f"at {engine.speed_rpm:g} rpm"
    if target > f_hi:
        end = (f"the richest fuelling (φ = {hi:g}, load.max_equivalence_ratio)" if compression else
               f"full throttle (intake {hi:g} Pa)")
        raise ProblemError(f"{key}.{name}", f"{target * show:g} {unit} is above full load: {end} gives "
                           f"{f_hi * show:.4g} {unit} {at_speed}; lower the target or check the friction "
                           "and combustion keys")
    if target < f_lo:
        end = (f"the leanest fuelling (φ = {lo:g}, load.min_equivalence_ratio)" if compression else
               f"the closed throttle (intake {lo:g} Pa, load.min_intake_pressure_Pa)")
        raise ProblemError(f"{key}.{name}", f"{target * show:g} {unit} is below what {end} gives "
                           f"({f_lo * show:.4g} {unit} {at_speed}); raise the target or lower that limit")
    x = optimize.brentq(lambda v: value(v) - target, lo, hi, rtol=1e-12,
                        xtol=1e-9 * max(abs(lo), abs(hi)), maxiter=100) if target != f_hi else hi
    resolved = _with_load_variable(engine, x)
    achieved = value(x)
    if abs(achieved - target) > load.tolerance * abs(target):
        raise ProblemError(f"{key}.{name}", f"the engine model reaches {achieved * show:.4g} {unit} for a target "
                           f"of {target * show:g} {unit} (tolerance {load.tolerance:g}); the load is not monotone "
                           "in the variable here")
    out_value = resolved.combustion.air_fuel_ratio if compression else x
    bracket = ((engine.combustion.stoichiometric_air_fuel_ratio / hi, engine.combustion.stoichiometric_air_fuel_ratio / lo)
               if compression else (lo, hi))
    return resolved, LoadSolution(key=name, target=float(target), achieved=float(achieved), variable=variable,
                                  value=float(out_value), bracket=tuple(float(b) for b in bracket),
                                  full_load=float(f_hi), evaluations=count[0])


def _run_engine(engine: EngineConfig, base_dir) -> EngineCycle:
    """:func:`run_engine` without the load target."""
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
