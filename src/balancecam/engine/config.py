"""The ``[engine]`` section of a problem file: :class:`EngineConfig`.

Defaults are the thesis' Honda GX120 (Table 3, §3.3) where the thesis gives a
value; the rest (ignition, burn duration, manifold pressures, valve lift law,
friction coefficients, gas properties) are stated assumptions, calibrated in
``problems/gx120_idle.toml`` and explained in ``docs/engine.md``.
Every sub-model has ``enabled``; switching it off removes its torque (or, for
combustion, heat transfer and vaporisation, its heat) from the cycle.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Optional

import numpy as np

from ..errors import ProblemError
from ..output import read_csv
from ..schema import param, section
from . import losses, thermo
from .cycles import CYCLES, cycle_spec, forward_distance_deg

IGNITIONS = ("spark", "compression")


@dataclasses.dataclass(frozen=True)
class GeometryConfig:
    """Cylinder and crank train (thesis Table 3)."""

    bore_m: float = param(0.060, unit="m", gt=0, le=1.0, typical=(0.02, 0.5), doc="Cylinder bore B")
    stroke_m: float = param(0.0435, unit="m", gt=0, le=1.0, typical=(0.02, 0.5), doc="Piston stroke (twice the crank radius)")
    rod_length_m: float = param(0.073, unit="m", gt=0, le=3.0, doc="Connecting-rod length l, pin centre to pin centre")
    compression_ratio: float = param(8.3, unit="-", gt=0, le=50, typical=(4, 25), doc="Geometric compression ratio ε = (V_d + V_c)/V_c; must exceed 1")
    piston_mass_kg: float = param(0.144, unit="kg", ge=0, le=1000, doc="Piston group mass m_pg (piston, rings, pin)")
    rod_mass_kg: float = param(0.123, unit="kg", ge=0, le=1000, doc="Connecting-rod mass m_cr")
    rod_fraction_at_pin: float = param(1.0 / 3.0, unit="-", ge=0, le=1, doc="Share of the rod mass at the piston pin (Eq. 10–11: 1/3)")

    def check(self, path):
        if self.compression_ratio <= 1.0:
            raise ProblemError(f"{path}.compression_ratio", f"must be > 1, got {self.compression_ratio:g}")
        if self.rod_length_m <= 0.5 * self.stroke_m:
            raise ProblemError(f"{path}.rod_length_m", f"must be longer than the crank radius "
                               f"(stroke_m/2 = {0.5 * self.stroke_m:g} m), got {self.rod_length_m:g}")


@dataclasses.dataclass(frozen=True)
class InertiaComponentsConfig:
    """Crankshaft and flywheel dimensions for Eq. 55–58 (used when ``method = "components"``)."""

    density_kg_m3: float = param(7850.0, unit="kg/m3", gt=0, doc="Crankshaft steel density")
    main_shaft_radius_m: float = param(0.0125, unit="m", gt=0, doc="Main journal radius (Eq. 55)")
    main_shaft_length_m: float = param(0.04, unit="m", gt=0, doc="Main journal length, each side (Eq. 55)")
    crank_pin_radius_m: float = param(0.013, unit="m", gt=0, doc="Crank-pin radius (Eq. 55)")
    crank_pin_length_m: float = param(0.022, unit="m", gt=0, doc="Crank-pin length (Eq. 55)")
    crank_arm_width_m: float = param(0.03, unit="m", gt=0, doc="Crank-arm width w (Eq. 56)")
    crank_arm_height_m: float = param(0.05, unit="m", gt=0, doc="Crank-arm height h (Eq. 56)")
    crank_arm_thickness_m: float = param(0.01, unit="m", gt=0, doc="Crank-arm thickness t (Eq. 56)")
    counterweight_width_m: float = param(0.06, unit="m", gt=0, doc="Counterweight width (Eq. 57)")
    counterweight_height_m: float = param(0.025, unit="m", gt=0, doc="Counterweight height (Eq. 57)")
    counterweight_thickness_m: float = param(0.012, unit="m", gt=0, doc="Counterweight thickness (Eq. 57)")
    counterweight_radius_m: float = param(0.022, unit="m", ge=0, doc="Counterweight centre distance from the axis (Eq. 57)")
    flywheel_density_kg_m3: float = param(7200.0, unit="kg/m3", gt=0, doc="Flywheel density (cast iron)")
    flywheel_hub_thickness_m: float = param(0.015, unit="m", gt=0, doc="Flywheel hub thickness t1 (Eq. 58)")
    flywheel_hub_radius_m: float = param(0.03, unit="m", gt=0, doc="Flywheel hub radius R1 (Eq. 58)")
    flywheel_rim_thickness_m: float = param(0.012, unit="m", gt=0, doc="Flywheel disc thickness t2 (Eq. 58)")
    flywheel_rim_radius_m: float = param(0.09, unit="m", gt=0, doc="Flywheel outer radius R2 (Eq. 58)")

    def check(self, path):
        if self.flywheel_rim_radius_m < self.flywheel_hub_radius_m:
            raise ProblemError(f"{path}.flywheel_rim_radius_m", "must be ≥ flywheel_hub_radius_m")


@dataclasses.dataclass(frozen=True)
class InertiaConfig:
    """Rotating inertia (Eq. 53–59) and the reciprocating inertia torque (Eq. 8–12)."""

    method: str = param("given", choices=("given", "components"), doc="`given`: engine_kg_m2 + flywheel_kg_m2; `components`: Eq. 53–59 from the geometry and [engine.inertia.components]")
    engine_kg_m2: float = param(1.254e-3, unit="kg m2", ge=0, doc="Engine rotating inertia without flywheel (Table 3)")
    flywheel_kg_m2: float = param(1.349e-2, unit="kg m2", ge=0, doc="Flywheel inertia (Table 3); scaled by engine.flywheel_scale")
    reciprocating_torque: bool = param(True, doc="Include the reciprocating inertia torque (Eq. 8–12)")
    components: Optional[InertiaComponentsConfig] = section(InertiaComponentsConfig, optional=True,
                                                         doc="Crankshaft and flywheel dimensions (method = components)")


@dataclasses.dataclass(frozen=True)
class GasConfig:
    """Working-gas properties (single zone, constant γ)."""

    gamma: float = param(1.3, unit="-", gt=1, lt=1.7, doc="Ratio of specific heats γ, one value for the whole cycle (air–fuel–burned gas average)")
    gas_constant_J_kgK: float = param(287.0, unit="J/(kg K)", gt=0, doc="Specific gas constant R")


@dataclasses.dataclass(frozen=True)
class GasExchangeConfig:
    """Valve (or port) events and the manifolds they connect to."""

    intake_open_deg: float = param(0.0, unit="deg", ge=0, doc="Intake valve (transfer port) opens (Table 3: 0°)")
    intake_close_deg: float = param(220.0, unit="deg", ge=0, doc="Intake valve closes (Table 3: 220°)")
    exhaust_open_deg: float = param(470.0, unit="deg", ge=0, doc="Exhaust valve opens (Table 3: 470°)")
    exhaust_close_deg: float = param(720.0, unit="deg", ge=0, doc="Exhaust valve closes (Table 3: 720°)")
    intake_pressure_Pa: float = param(101325.0, unit="Pa", gt=0, doc="Intake manifold pressure (absolute); low at idle (throttled)")
    exhaust_pressure_Pa: float = param(101325.0, unit="Pa", gt=0, doc="Exhaust manifold pressure (absolute)")
    intake_flow_deg: float = param(5.0, unit="deg", ge=0, doc="Crank-angle time constant of the intake flow (0 = manifold pressure at once)")
    exhaust_flow_deg: float = param(10.0, unit="deg", ge=0, doc="Crank-angle time constant of the exhaust flow and blow-down (0 = at once)")


@dataclasses.dataclass(frozen=True)
class CombustionConfig:
    """Fuel, heat release and combustion efficiency (Eq. 61–66, 87–88)."""

    enabled: bool = param(True, doc="Burn fuel (false = motored engine)")
    ignition: str = param("spark", choices=IGNITIONS, doc="`spark`: combustion starts at ignition_advance_deg, a load target sets the intake pressure (throttle); `compression`: combustion starts ignition_delay_deg after the start of injection, a load target sets the fuelling (air_fuel_ratio) at the given intake pressure")
    law: str = param("wiebe", choices=("wiebe", "double-wiebe", "instantaneous"), doc="Heat-release law: Wiebe (Eq. 87), double Wiebe (premixed + diffusion phases, Miyamoto et al. 1985, for diesels) or all at the start angle (ideal Otto)")
    ignition_advance_deg: float = param(15.0, unit="deg", ge=-60, le=90, doc="ignition = spark: start of combustion before firing TDC (negative = after TDC)")
    injection_advance_deg: float = param(15.0, unit="deg", ge=-60, le=90, doc="ignition = compression: start of injection before firing TDC")
    ignition_delay_deg: float = param(8.0, unit="deg", ge=0, le=60, doc="ignition = compression: crank angle from the start of injection to the start of combustion")
    duration_deg: float = param(55.0, unit="deg", gt=0, le=180, doc="Combustion duration Δθ of the Wiebe law")
    wiebe_a: float = param(5.0, unit="-", gt=0, doc="Wiebe efficiency factor a (thesis: 5; 6.9 = 99.9 % burned at the end)")
    wiebe_m: float = param(2.0, unit="-", ge=0, doc="Wiebe form factor m (thesis: 2)")
    premixed_fraction: float = param(0.15, unit="-", ge=0, le=1, doc="law = double-wiebe: share of the fuel burned in the premixed phase")
    premixed_duration_deg: float = param(8.0, unit="deg", gt=0, le=180, doc="law = double-wiebe: duration of the premixed phase")
    premixed_wiebe_m: float = param(3.0, unit="-", ge=0, doc="law = double-wiebe: form factor of the premixed phase")
    diffusion_duration_deg: float = param(60.0, unit="deg", gt=0, le=180, doc="law = double-wiebe: duration of the diffusion (mixing-controlled) phase")
    diffusion_wiebe_m: float = param(1.0, unit="-", ge=0, doc="law = double-wiebe: form factor of the diffusion phase")
    air_fuel_ratio: float = param(15.03, unit="-", gt=0, doc="Air–fuel ratio by mass (Table 3: 15.03)")
    stoichiometric_air_fuel_ratio: float = param(14.7, unit="-", gt=0, doc="Stoichiometric AFR of the fuel (gasoline 14.7)")
    efficiency_model: str = param("lambda", choices=("lambda", "constant"), doc="`lambda`: Eq. 65 against λ; `constant`: the value of `efficiency`")
    max_efficiency: float = param(0.9, unit="-", gt=0, le=1, doc="η_c,max of Eq. 65 (0.9 for SI on gasoline)")
    efficiency: float = param(0.9, unit="-", gt=0, le=1, doc="Combustion efficiency when efficiency_model = constant")
    heating_value_J_kg: float = param(44.0e6, unit="J/kg", gt=0, doc="Lower heating value Q_HV of the fuel (gasoline ≈ 44 MJ/kg)")
    second_firing_fraction: float = param(0.5, unit="-", ge=0, le=1, doc="Eight-stroke only: fuel of the second expansion set relative to the first")

    @property
    def start_advance_deg(self) -> float:
        """Start of combustion before firing TDC [deg]: the spark advance, or the
        start of injection less the ignition delay for compression ignition."""
        if self.ignition == "compression":
            return self.injection_advance_deg - self.ignition_delay_deg
        return self.ignition_advance_deg

    @property
    def burn_duration_deg(self) -> float:
        """Crank angle from the start to the (nominal) end of combustion [deg]."""
        if self.law == "double-wiebe":
            return max(self.premixed_duration_deg, self.diffusion_duration_deg)
        return self.duration_deg

    @property
    def phases(self) -> tuple:
        """(fraction, duration_deg, m) of each Wiebe phase of ``law``."""
        if self.law == "double-wiebe":
            return ((self.premixed_fraction, self.premixed_duration_deg, self.premixed_wiebe_m),
                    (1.0 - self.premixed_fraction, self.diffusion_duration_deg, self.diffusion_wiebe_m))
        return ((1.0, self.duration_deg, self.wiebe_m),)

    def check(self, path):
        if self.enabled and self.ignition == "compression" and self.efficiency_model == "lambda":
            raise ProblemError(f"{path}.efficiency_model", "Eq. 65 (\"lambda\") is a fit for gasoline near "
                               "stoichiometric; a compression-ignition engine needs efficiency_model = \"constant\"")
        if self.ignition == "compression" and not -60.0 <= self.start_advance_deg <= 90.0:
            raise ProblemError(f"{path}.ignition_delay_deg", "injection_advance_deg − ignition_delay_deg (the start of "
                               f"combustion before TDC) must lie in [-60, 90]°, got {self.start_advance_deg:g}")
        if self.enabled and self.efficiency_model == "lambda":
            lam = thermo.relative_air_fuel_ratio(self.air_fuel_ratio, self.stoichiometric_air_fuel_ratio)
            lo, hi = thermo.COMBUSTION_EFFICIENCY_LAMBDA_RANGE
            if not lo <= lam <= hi:
                raise ProblemError(f"{path}.air_fuel_ratio", f"gives λ = {lam:.3g}, outside {lo:g}–{hi:g} where Eq. 65 "
                                   "holds; change it or use efficiency_model = \"constant\"")


@dataclasses.dataclass(frozen=True)
class HeatTransferConfig:
    """Annand wall heat transfer (Eq. 89–98)."""

    enabled: bool = param(True, doc="Wall heat loss during the closed part of the cycle")
    annand_a: float = param(0.49, unit="-", gt=0, doc="Nusselt coefficient a of Nu = a Re^0.7 (0.49 for four-strokes)")
    wall_temperature_K: float = param(350.0, unit="K", gt=0, doc="Mean cylinder wall temperature (thesis: 350 K)")
    radiation: bool = param(True, doc="Include Annand's radiation term (Eq. 96)")


@dataclasses.dataclass(frozen=True)
class VaporisationConfig:
    """Fuel vaporisation between valve closing and combustion (Eq. 100–101)."""

    enabled: bool = param(True, doc="Take the fuel's latent heat from the charge during compression")
    latent_heat_J_kg: float = param(350.0e3, unit="J/kg", gt=0, doc="Latent heat of vaporisation h_vap (gasoline ≈ 350 kJ/kg)")


@dataclasses.dataclass(frozen=True)
class ValvesConfig:
    """Valve-train spring torque (Eq. 13–15). Lift follows `lift_law` over each open window."""

    enabled: bool = param(True, doc="Include the valve-spring torque")
    lift_law: str = param("cycloidal", choices=("harmonic", "cycloidal", "polynomial-345"), doc="Valve lift law over the open window")
    intake_cam_lift_m: float = param(0.0055, unit="m", ge=0, doc="Peak lift at the cam (push rod side of the rocker)")
    exhaust_cam_lift_m: float = param(0.0055, unit="m", ge=0, doc="Peak lift at the cam (push rod side of the rocker)")
    intake_rocker_ratio: float = param(1.0, unit="-", gt=0, doc="Rocker ratio r_b/r_a (Eq. 14); Table 3 gives 22 mm arms: 1")
    exhaust_rocker_ratio: float = param(1.0, unit="-", gt=0, doc="Rocker ratio r_b/r_a (Eq. 14)")
    spring_rate_N_m: float = param(5880.0, unit="N/m", ge=0, doc="Valve spring rate k (Table 3 prints 5.88e-6 kN/m: read as 5.88 kN/m)")
    spring_preload_N: float = param(47.0, unit="N", ge=0, doc="Installed spring force P (Table 3 prints 4.7e-2 kN/m: read as 47 N)")


@dataclasses.dataclass(frozen=True)
class DipperConfig:
    """Splash-lubrication dipper drag (Eq. 16)."""

    enabled: bool = param(True, doc="Include the oil-dipper torque")
    thickness_m: float = param(0.003, unit="m", gt=0, doc="Dipper thickness t (Table 3)")
    length_m: float = param(0.043, unit="m", gt=0, doc="Dipper length l (Table 3)")
    oil_density_kg_m3: float = param(895.0, unit="kg/m3", gt=0, doc="Oil density ρ (Table 3)")
    drag_coefficient: float = param(1.2, unit="-", gt=0, doc="Drag coefficient C_d (a flat plate ≈ 1.2; effective values lump the real wetted area)")


@dataclasses.dataclass(frozen=True)
class FrictionConfig:
    """Piston and bearing friction (Eq. 17–21)."""

    enabled: bool = param(True, doc="Include friction")
    model: str = param("components", choices=("components", "fmep"), doc="`components`: piston, rod and main-bearing friction of Eq. 17–21 (the coefficients below); `fmep`: a friction mean effective pressure correlation fmep_constant_Pa + fmep_peak_pressure_factor p_max + fmep_per_krpm_Pa (N/1000) + fmep_per_krpm2_Pa (N/1000)², as a torque uniform over the cycle (defaults: Heywood's correlation for SI engines at wide-open throttle, 1988 §13.6)")
    fmep_constant_Pa: float = param(losses.HEYWOOD_SI_FMEP_PA[0], unit="Pa", ge=0, doc="model = fmep: constant term")
    fmep_per_krpm_Pa: float = param(losses.HEYWOOD_SI_FMEP_PA[1], unit="Pa", ge=0, doc="model = fmep: term per 1000 rpm")
    fmep_per_krpm2_Pa: float = param(losses.HEYWOOD_SI_FMEP_PA[2], unit="Pa", ge=0, doc="model = fmep: term per (1000 rpm)²")
    fmep_peak_pressure_factor: float = param(0.0, unit="-", ge=0, lt=0.1, doc="model = fmep: term per pascal of peak cylinder pressure (the Chen–Flynn form; 0 = none)")
    piston_viscous_N_s_m: float = param(5.0, unit="N s/m", ge=0, doc="Hydrodynamic piston friction C_pc of F = C_pc ẋ (Eq. 18)")
    piston_dry_coefficient: float = param(0.08, unit="-", ge=0, doc="Dry (boundary) friction coefficient μ of the piston side force (Eq. 19)")
    conrod_bearing_N_m_s: float = param(2.0e-4, unit="N m s/rad", ge=0, doc="Conrod bearing coefficient C_km (Eq. 20)")
    main_bearing_N_m_s: float = param(1.0e-3, unit="N m s/rad", ge=0, doc="Main bearing coefficient C_cb (Eq. 21)")


LOAD_TARGETS = ("brake_power_W", "brake_torque_Nm", "imep_Pa")
"""Keys of :class:`LoadConfig` that set the operating point's load (exactly one)."""


@dataclasses.dataclass(frozen=True)
class LoadConfig:
    """A load target at the engine's speed: the model finds the intake pressure
    (spark ignition) or the fuelling (compression ignition) that meets it."""

    brake_power_W: Optional[float] = param(None, unit="W", gt=0, doc="Brake power (all cylinders) at speed_rpm")
    brake_torque_Nm: Optional[float] = param(None, unit="N m", gt=0, doc="Brake torque, the cycle-mean crank torque the load takes")
    imep_Pa: Optional[float] = param(None, unit="Pa", gt=0, doc="Net indicated mean effective pressure (pumping loop included)")
    tolerance: float = param(1e-3, unit="-", gt=0, le=0.05, doc="Relative tolerance on the target")
    min_intake_pressure_Pa: float = param(10000.0, unit="Pa", gt=0, doc="ignition = spark: lowest intake pressure searched (closed throttle)")
    max_intake_pressure_Pa: Optional[float] = param(None, unit="Pa", gt=0, doc="ignition = spark: highest intake pressure searched (wide-open throttle; default atmospheric_pressure_Pa)")
    min_equivalence_ratio: float = param(0.05, unit="-", gt=0, le=1.5, doc="ignition = compression: leanest fuelling searched, φ = stoichiometric AFR / AFR")
    max_equivalence_ratio: float = param(0.8, unit="-", gt=0, le=1.5, doc="ignition = compression: richest fuelling searched (smoke limit: φ ≈ 0.7–0.8 at a naturally aspirated diesel's full load, Heywood 1988 §1.8)")

    @property
    def target(self):
        """(key, value) of the one target given."""
        given = [(k, getattr(self, k)) for k in LOAD_TARGETS if getattr(self, k) is not None]
        return given[0]

    def check(self, path):
        given = [k for k in LOAD_TARGETS if getattr(self, k) is not None]
        if len(given) != 1:
            raise ProblemError(f"{path}", f"give exactly one of {', '.join(LOAD_TARGETS)}"
                               + (f"; got {', '.join(given)}" if given else ""))
        if self.max_intake_pressure_Pa is not None and self.max_intake_pressure_Pa <= self.min_intake_pressure_Pa:
            raise ProblemError(f"{path}.max_intake_pressure_Pa", f"must exceed min_intake_pressure_Pa "
                               f"({self.min_intake_pressure_Pa:g} Pa), got {self.max_intake_pressure_Pa:g}")
        if self.max_equivalence_ratio <= self.min_equivalence_ratio:
            raise ProblemError(f"{path}.max_equivalence_ratio", f"must exceed min_equivalence_ratio "
                               f"({self.min_equivalence_ratio:g}), got {self.max_equivalence_ratio:g}")


@dataclasses.dataclass(frozen=True)
class CylindersConfig:
    """Identical cylinders on one crankshaft, firing at offsets (§2.3.3)."""

    count: int = param(1, unit="-", ge=1, le=16, doc="Number of cylinders")
    firing_offsets_deg: tuple[float, ...] = param((), unit="deg", ge=0, doc="Firing delay of each cylinder after cylinder 1, in [0, cycle); empty = evenly spaced")


@dataclasses.dataclass(frozen=True)
class EngineConfig:
    """The engine: a crank-angle model of its torque, or a measured torque file."""

    source: str = param("model", choices=("model", "csv"), doc="`model`: compute the torque; `csv`: read it from torque_csv")
    cycle: str = param("four-stroke", choices=tuple(CYCLES), doc="Working cycle")
    speed_rpm: float = param(1500.0, unit="rpm", ge=1, le=100_000, typical=(100, 20_000), doc="Mean crank speed")
    crank_step_deg: float = param(0.5, unit="deg", ge=0.01, le=10, doc="Crank-angle step of the model grid; must divide the cycle")
    flywheel_scale: float = param(1.0, unit="-", ge=0, le=1000, doc="Multiplier on the flywheel inertia (1 = as given; 0 = no flywheel, Fig. 57–58)")
    gear_ratio: Optional[float] = param(None, unit="-", gt=0, doc="Crank turns per cam turn (default 1, 2, 4 for two-, four-, eight-stroke)")
    torque_csv: str = param("", doc="source = csv: file with columns crank_angle_deg, torque_Nm over one cycle at speed_rpm (path relative to the problem file)")
    kinematics: str = param("exact", choices=("exact", "series"), doc="Slider-crank: exact, or the thesis' series form (Eq. 49–52)")
    atmospheric_pressure_Pa: float = param(101325.0, unit="Pa", gt=0, doc="Ambient pressure p_atm (gauge reference of Eq. 5)")
    atmospheric_temperature_K: float = param(293.15, unit="K", gt=0, doc="Ambient (charge) temperature T_1")
    geometry: GeometryConfig = section(GeometryConfig, doc="Cylinder and crank train (Table 3)")
    inertia: InertiaConfig = section(InertiaConfig, doc="Rotating inertia and reciprocating inertia torque")
    gas: GasConfig = section(GasConfig, doc="Working-gas properties")
    gas_exchange: GasExchangeConfig = section(GasExchangeConfig, doc="Valve/port events and manifold pressures")
    combustion: CombustionConfig = section(CombustionConfig, doc="Fuel and heat release")
    heat_transfer: HeatTransferConfig = section(HeatTransferConfig, doc="Annand wall heat transfer")
    vaporisation: VaporisationConfig = section(VaporisationConfig, doc="Fuel vaporisation")
    valves: ValvesConfig = section(ValvesConfig, doc="Valve-train spring torque")
    dipper: DipperConfig = section(DipperConfig, doc="Oil-dipper drag")
    friction: FrictionConfig = section(FrictionConfig, doc="Piston and bearing friction")
    cylinders: CylindersConfig = section(CylindersConfig, doc="Number of cylinders and firing offsets")
    load: Optional[LoadConfig] = section(LoadConfig, optional=True, doc="A load target at speed_rpm (brake power, brake torque or IMEP): sets gas_exchange.intake_pressure_Pa (spark ignition) or combustion.air_fuel_ratio (compression ignition); none = those values as given")

    @property
    def spec(self):
        """The :class:`~balancecam.engine.cycles.CycleSpec` of ``cycle``."""
        return cycle_spec(self.cycle)

    @property
    def effective_gear_ratio(self) -> float:
        return self.gear_ratio if self.gear_ratio is not None else self.spec.default_gear_ratio

    def check(self, path):
        spec = self.spec
        n = self.spec.cycle_deg / self.crank_step_deg
        if abs(n - round(n)) > 1e-9 * n:
            raise ProblemError(f"{path}.crank_step_deg", f"must divide the {spec.cycle_deg:g}° cycle into whole steps, "
                               f"got {self.crank_step_deg:g}°")
        if self.source == "csv":
            if not self.torque_csv:
                raise ProblemError(f"{path}.torque_csv", "required when source = \"csv\"")
            if self.inertia.method != "given":
                raise ProblemError(f"{path}.inertia.method", "must be \"given\" when source = \"csv\"")
        cyl = self.cylinders
        if cyl.firing_offsets_deg:
            if len(cyl.firing_offsets_deg) != cyl.count:
                raise ProblemError(f"{path}.cylinders.firing_offsets_deg",
                                   f"needs one offset per cylinder ({cyl.count}), got {len(cyl.firing_offsets_deg)}")
            for i, off in enumerate(cyl.firing_offsets_deg):
                if off >= spec.cycle_deg:
                    raise ProblemError(f"{path}.cylinders.firing_offsets_deg[{i}]",
                                       f"must be < the cycle length {spec.cycle_deg:g}°, got {off:g}")
        if self.source == "model":
            self._check_events(f"{path}.gas_exchange")
        if self.load is not None:
            if self.source != "model":
                raise ProblemError(f"{path}.load", "needs source = \"model\" (a measured torque has no throttle to set)")
            if not self.combustion.enabled:
                raise ProblemError(f"{path}.load", "needs combustion.enabled = true (a motored engine has no load to set)")

    def _check_events(self, path):
        """Valve events in order, measured forward from the firing TDC (cyclically)."""
        spec, g = self.spec, self.gas_exchange
        period = spec.pattern_deg
        for name in ("intake_open_deg", "intake_close_deg", "exhaust_open_deg", "exhaust_close_deg"):
            v = getattr(g, name)
            if v > period:
                raise ProblemError(f"{path}.{name}", f"must lie in [0, {period:g}]° for a {spec.name}, got {v:g}")
        for valve in ("intake", "exhaust"):
            o, c = getattr(g, f"{valve}_open_deg"), getattr(g, f"{valve}_close_deg")
            if not o < c:
                raise ProblemError(f"{path}.{valve}_close_deg",
                                   f"must come after {valve}_open_deg ({o:g}°), got {c:g}°")
            if c - o >= period:
                raise ProblemError(f"{path}.{valve}_close_deg", f"the {valve} cannot stay open a whole {period:g}° pattern")
        fire = spec.firing_tdc_deg[0]
        d = {k: float(forward_distance_deg(getattr(g, k), fire, period))
             for k in ("intake_open_deg", "intake_close_deg", "exhaust_open_deg", "exhaust_close_deg")}
        # a close that lands exactly on the firing TDC is the end of the pattern, not its start
        for k in ("intake_close_deg", "exhaust_close_deg"):
            if d[k] == 0.0:
                d[k] = period
        if not 0.0 < d["exhaust_open_deg"]:
            raise ProblemError(f"{path}.exhaust_open_deg", "must open after the firing TDC")
        if d["intake_open_deg"] < d["exhaust_open_deg"]:
            raise ProblemError(f"{path}.intake_open_deg", "events out of order: the intake must open after the "
                               "exhaust opens (counting from the firing TDC)")
        if self.combustion.enabled:
            c = self.combustion
            start = period - c.start_advance_deg  # forward distance from firing TDC to combustion start
            last_close = max(d["intake_close_deg"], d["exhaust_close_deg"])
            if not last_close < start:
                raise ProblemError(f"{path}.intake_close_deg", "events out of order: all valves must close before "
                                   f"combustion starts ({c.start_advance_deg:g}° before firing TDC)")
            if c.law != "instantaneous" and c.burn_duration_deg - c.start_advance_deg >= d["exhaust_open_deg"]:
                what = ("ignition_advance_deg + duration_deg" if c.ignition == "spark" and c.law == "wiebe"
                        else "its start plus the longest phase's duration")
                raise ProblemError(f"{path}.exhaust_open_deg", f"events out of order: the exhaust opens before "
                                   f"combustion ends ({what})")

    def check_in_problem(self, problem, key):
        """Cross-file rule: with source = csv the torque file must exist and read."""
        if self.source != "csv":
            return
        read_torque_csv(problem.resolve(self.torque_csv), self.spec.cycle_deg, f"{key}.torque_csv")


def read_torque_csv(path, cycle_deg: float, key: str = "engine.torque_csv"):
    """Read a measured torque file: columns ``crank_angle_deg, torque_Nm`` over one cycle.

    Raises
    ------
    ProblemError
        Missing or unreadable file, missing columns, angles not increasing or
        outside [0, cycle], fewer than 8 rows, non-finite values.
    """
    path = Path(path)
    if not path.is_file():
        raise ProblemError(key, f"no such file: {path}")
    try:
        data = read_csv(path, finite=("crank_angle_deg", "torque_Nm"))
    except (ValueError, IndexError, OSError) as exc:
        raise ProblemError(key, f"cannot read {path.name}: {exc}") from None
    for col in ("crank_angle_deg", "torque_Nm"):
        if col not in data:
            raise ProblemError(key, f"{path.name} has no column {col!r} (columns: {', '.join(data)})")
    ang, tq = data["crank_angle_deg"], data["torque_Nm"]
    if ang.size < 8:
        raise ProblemError(key, f"{path.name} needs at least 8 rows, has {ang.size}")
    if not (np.all(np.isfinite(ang)) and np.all(np.isfinite(tq))):
        raise ProblemError(key, f"{path.name} has non-finite values")
    if np.any(np.diff(ang) <= 0) or ang[0] < 0 or ang[-1] > cycle_deg:
        raise ProblemError(key, f"{path.name}: crank_angle_deg must increase within [0, {cycle_deg:g}]")
    return ang, tq
