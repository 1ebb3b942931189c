"""A concrete balancing mechanism on an engine: build it, simulate it, check it, write it.

This is the checking step shared by ``design-seed``, ``solve``, ``pareto`` and
``evaluate`` (do-mpc style: model, optimiser and checking simulation are
separate steps over one shared model). :func:`evaluate` runs the periodic
steady state of engine + mechanism (:func:`balancecam.dynamics.periodic_speed`)
on the engine's own crank grid with the exact lift law, and evaluates every
constraint from NumPy formulas at that grid, independently of the NLP's
transcription.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Callable

import numpy as np

from . import cam as cam_geo
from . import spring as sp
from .dynamics import periodic_speed, speed_metrics, torque_metrics
from .mechanism import crank_derivatives, disc_inertia, follower_effective_mass, follower_forces

LiftLaw = Callable[[np.ndarray], tuple]


@dataclasses.dataclass(frozen=True)
class Mechanism:
    """Everything numeric that defines one built mechanism (SI units).

    Attributes
    ----------
    lift : callable
        ``lift(phi) -> (s, s', s'', ...)`` over one cam revolution [m, m/rad, m/rad²].
    base_radius_m, roller_radius_m, offset_m : float
        Pitch radius at zero lift, roller radius, follower offset [m].
    gear_ratio : float
        Crank turns per cam turn [-].
    phase_rad : float
        Cam angle at the crank's 0° [rad].
    spring : balancecam.spring.SpringGeometry
    rate_N_per_m : float
        Spring rate used (computed from the geometry, or measured) [N/m].
    preload_N : float
        Spring force at zero lift [N].
    follower_mass_kg : float
        Moving follower mass without the spring [kg].
    guide_spacing_m, guide_overhang_m, mu_bushing, mu_guide : float
        Follower guides (thesis Fig. 85, Eq. 112–115).
    added_inertia_kg_m2 : float
        Gears, shaft and cam referred to the crank [kg m²].
    smoothing_window_deg : float
        The lift's smoothing window (crank degrees), for the record.
    peened : bool
    """

    lift: LiftLaw
    base_radius_m: float
    roller_radius_m: float
    offset_m: float
    gear_ratio: float
    phase_rad: float
    spring: sp.SpringGeometry
    rate_N_per_m: float
    preload_N: float
    follower_mass_kg: float
    guide_spacing_m: float
    guide_overhang_m: float
    mu_bushing: float
    mu_guide: float
    added_inertia_kg_m2: float
    smoothing_window_deg: float = 0.0
    peened: bool = False

    @property
    def spring_mass_kg(self) -> float:
        m = self.spring.material_data
        return float(sp.wire_mass(self.spring.wire_diameter_m, self.spring.mean_diameter_m,
                                  self.spring.active_coils, m.density_kg_m3))

    @property
    def effective_mass_kg(self) -> float:
        """Follower plus a third of the active spring mass [kg]."""
        return follower_effective_mass(self.follower_mass_kg, self.spring_mass_kg)

    def lift_on_crank(self, theta_rad):
        """Lift and its crank-angle derivatives at crank angles θ: (s, s_θ, s_θθ)."""
        phi = np.mod(np.asarray(theta_rad) / self.gear_ratio + self.phase_rad, 2 * math.pi)
        s, s1, s2 = (np.asarray(v, dtype=float) for v in self.lift(phi)[:3])
        return (s, *crank_derivatives(s1, s2, self.gear_ratio))

    def forces(self, theta_rad, omega, friction=True):
        s, st, stt = self.lift_on_crank(theta_rad)
        kw = dict(rate_N_per_m=self.rate_N_per_m, preload_N=self.preload_N, mass_kg=self.effective_mass_kg,
                  base_radius_m=self.base_radius_m, gear_ratio=self.gear_ratio, offset_m=self.offset_m,
                  guide_spacing_m=self.guide_spacing_m, guide_overhang_m=self.guide_overhang_m,
                  mu_bushing=self.mu_bushing if friction else 0.0, mu_guide=self.mu_guide if friction else 0.0)
        f = follower_forces(s, st, stt, omega, **kw)
        return s, st, stt, f

    def torque(self, theta_rad, omega, friction=True):
        """Mechanism torque on the crank [N m] (positive loads), contact loss included.

        Where the cam would have to pull (axial force < 0) the follower leaves
        the cam and transmits nothing; the landing impact is not modelled (such
        a design already fails the contact-force constraint).
        """
        s, st, stt, f = self.forces(theta_rad, omega, friction)
        return np.maximum(f["axial_N"], 0.0) * st


def gear_inertia(mech_cfg, gear_ratio: float) -> float:
    """Added inertia referred to the crank from the ``[mechanism.inertia]`` and cam plate [kg m²].

    The cam plate is counted as a disc of the base pitch radius minus the
    roller radius (its mean size); the cam side is divided by g² (kinetic
    energy across the gears).
    """
    c = mech_cfg.cam
    plate = disc_inertia(2.0 * (c.base_radius_m - c.roller_radius_m), c.thickness_m, c.density_kg_m3)
    return mech_cfg.inertia.crank_side_kg_m2 + (mech_cfg.inertia.cam_side_kg_m2 + plate) / gear_ratio**2


def spring_geometry(spring_cfg, **override) -> sp.SpringGeometry:
    vals = dict(material=spring_cfg.material, ends=spring_cfg.ends, wire_diameter_m=spring_cfg.wire_diameter_m,
                mean_diameter_m=spring_cfg.mean_diameter_m, active_coils=spring_cfg.active_coils,
                free_length_m=spring_cfg.free_length_m, end_support=spring_cfg.end_condition)
    vals.update(override)
    return sp.SpringGeometry(**vals)


def mechanism_from_problem(problem, lift: LiftLaw, *, gear_ratio: float, smoothing_window_deg=0.0,
                           **override) -> Mechanism:
    """A :class:`Mechanism` from the problem's ``[mechanism]`` section, with overrides.

    ``override`` may set ``base_radius_m``, ``preload_N``, ``rate_N_per_m`` and
    spring geometry keys (``wire_diameter_m`` ...).
    """
    m = problem.mechanism
    geo_keys = ("wire_diameter_m", "mean_diameter_m", "active_coils", "free_length_m")
    geo = spring_geometry(m.spring, **{k: override[k] for k in geo_keys if k in override})
    rate = override.get("rate_N_per_m") or (m.spring.rate_N_per_m if m.spring.rate_N_per_m > 0
                                            else float(sp.rate(geo.wire_diameter_m, geo.mean_diameter_m,
                                                               geo.active_coils, geo.material_data.shear_modulus_Pa)))
    return Mechanism(lift=lift, base_radius_m=override.get("base_radius_m", m.cam.base_radius_m),
                     roller_radius_m=m.cam.roller_radius_m, offset_m=m.cam.offset_m, gear_ratio=gear_ratio,
                     phase_rad=math.radians(m.cam.phase_deg), spring=geo, rate_N_per_m=float(rate),
                     preload_N=float(override.get("preload_N", m.spring.preload_N)),
                     follower_mass_kg=m.follower.mass_kg, guide_spacing_m=m.follower.guide_spacing_m,
                     guide_overhang_m=m.follower.guide_overhang_m, mu_bushing=m.follower.friction_bushing,
                     mu_guide=m.follower.friction_guide, added_inertia_kg_m2=gear_inertia(m, gear_ratio),
                     smoothing_window_deg=float(smoothing_window_deg), peened=m.spring.peened)


@dataclasses.dataclass
class Evaluation:
    """The checking simulation of one mechanism on one engine operating point."""

    theta_rad: np.ndarray
    engine_torque_Nm: np.ndarray
    mechanism_torque_Nm: np.ndarray
    omega_stock_rad_s: np.ndarray
    omega_balanced_rad_s: np.ndarray
    metrics: dict
    constraints: dict
    spring: dict
    cam: dict
    stalled: bool


def _constraint(value, limit, kind, unit=""):
    """One constraint record: ``kind`` is "max" (value ≤ limit) or "min" (value ≥ limit)."""
    if value is None:
        ok = True
    else:
        ok = bool(value <= limit * (1 + 1e-6) + 1e-12) if kind == "max" else bool(value >= limit * (1 - 1e-6) - 1e-12)
    return {"value": value, "limit": limit, "kind": kind, "unit": unit, "satisfied": ok}


def evaluate(cycle, mech: Mechanism, limits, *, friction: bool = True) -> Evaluation:
    """Simulate engine + mechanism in periodic steady state and check every constraint.

    Parameters
    ----------
    cycle : balancecam.engine.model.EngineCycle
        The engine on its crank grid (the verification step is the engine's
        ``crank_step_deg``).
    mech : Mechanism
    limits : balancecam.optimize.config.ConstraintsConfig
        Constraint limits.
    friction : bool
        Guide friction on (Eq. 112–115) or off (the frictionless check).

    Returns
    -------
    Evaluation
        Metrics: ``stock_velocity_std_rad_s`` (engine with the mechanism's
        inertia but no cam action, the thesis' §4.5.1 baseline),
        ``bare_velocity_std_rad_s`` (engine alone), ``residual_velocity_std_rad_s``,
        amplitudes, torque std/amplitude of the engine and of engine minus
        mechanism, ``friction_loss_J_per_cycle``, ``mechanism_cycle_work_J``
        (∮ T_mech dθ, equal to the friction loss for a closed cycle),
        ``max_jump_fraction`` and constraint records.
    """
    th = cycle.theta_rad
    h = cycle.step_rad
    I_mech = cycle.inertia_kg_m2 + mech.added_inertia_kg_m2
    wbar = cycle.omega_nominal_rad_s
    bare = periodic_speed(th, lambda t, w: cycle.torque(w), cycle.inertia_kg_m2, wbar)
    stock = periodic_speed(th, lambda t, w: cycle.torque(w), I_mech, wbar)
    bal = periodic_speed(th, lambda t, w: cycle.torque(w) - mech.torque(t, w, friction), I_mech, wbar)
    omega = bal.omega_rad_s if not bal.stalled else np.full(th.size, wbar)
    Te = cycle.torque(omega)
    s, st, stt, f = mech.forces(th, omega, friction)
    Tm = np.maximum(f["axial_N"], 0.0) * st
    conservative = (f["spring_N"] + f["inertia_N"]) * st
    friction_loss = float(h * np.sum(np.where(f["axial_N"] > 0, Tm - conservative, 0.0)))

    metrics = {}
    for key, sol in (("bare", bare), ("stock", stock), ("residual", bal)):
        sm = speed_metrics(sol.omega_rad_s)
        metrics[f"{key}_velocity_std_rad_s"] = sm["omega_std_rad_s"]
        metrics[f"{key}_velocity_amplitude_rad_s"] = sm["omega_amplitude_rad_s"]
        metrics[f"{key}_speed_fluctuation_coefficient"] = sm["speed_fluctuation_coefficient"]
    stock_t = torque_metrics(cycle.torque(stock.omega_rad_s))
    res_t = torque_metrics(Te - Tm)
    metrics.update(stock_torque_std_Nm=stock_t["torque_std_Nm"], stock_torque_amplitude_Nm=stock_t["torque_amplitude_Nm"],
                   residual_torque_std_Nm=res_t["torque_std_Nm"], residual_torque_amplitude_Nm=res_t["torque_amplitude_Nm"],
                   friction_loss_J_per_cycle=friction_loss, mechanism_cycle_work_J=float(h * Tm.sum()),
                   mechanism_torque_peak_Nm=float(np.abs(Tm).max()), load_torque_Nm=bal.load_torque_Nm,
                   engine_inertia_kg_m2=cycle.inertia_kg_m2, total_inertia_kg_m2=I_mech,
                   stalled=bool(bal.stalled))
    if bal.stalled:
        metrics["stall_angle_deg"] = math.degrees(bal.stall_angle_rad) if bal.stall_angle_rad is not None else None

    # geometry on a fine cam grid (independent of the crank grid)
    g = mech.gear_ratio
    geo = cam_geo.profile_check(mech.lift, mech.base_radius_m, mech.roller_radius_m, mech.offset_m, g)
    spring_rec, spring_cons = _spring_checks(mech, s, f, limits, wbar / (2 * math.pi) / g)
    kappa_tpsi = 1.0 - f["kappa"] * np.abs(f["tan_psi"])
    cons = {
        "max_pressure_angle_deg": _constraint(geo["max_abs_pressure_angle_deg"], limits.max_pressure_angle_deg, "max", "deg"),
        "min_surface_curvature_radius_m": _constraint(geo["min_convex_surface_curvature_radius_m"]
                                                      if geo["min_undercut_margin"] > 0 else -1.0,
                                                      limits.min_surface_curvature_radius_m, "min", "m"),
        "max_outer_radius_m": _constraint(geo["outer_radius_m"], limits.max_outer_radius_m, "max", "m"),
        "min_contact_force_N": _constraint(float(f["axial_N"].min()), limits.min_contact_force_N, "min", "N"),
        "min_friction_margin": _constraint(float(kappa_tpsi.min()), limits.min_friction_margin, "min", "-"),
        "min_guide_overhang_m": _constraint(float(mech.guide_overhang_m - s.max()), 0.0, "min", "m"),
        **spring_cons,
    }
    if math.isfinite(limits.max_spring_mass_kg):
        cons["max_spring_mass_kg"] = _constraint(mech.spring_mass_kg, limits.max_spring_mass_kg, "max", "kg")
    if math.isfinite(limits.max_friction_loss_J):
        cons["max_friction_loss_J"] = _constraint(friction_loss, limits.max_friction_loss_J, "max", "J")
    cam_rec = {"gear_ratio": g, "base_radius_m": mech.base_radius_m, "roller_radius_m": mech.roller_radius_m,
               "offset_m": mech.offset_m, "phase_deg": math.degrees(mech.phase_rad),
               "max_lift_m": geo["lift_max_m"], "min_lift_m": geo["lift_min_m"], "outer_radius_m": geo["outer_radius_m"],
               "base_circle_radius_m": geo["base_circle_radius_m"],
               "base_circle_at_crank_deg": geo["base_circle_at_crank_deg"],
               "max_pressure_angle_deg": geo["max_abs_pressure_angle_deg"],
               "min_curvature_radius_m": geo["min_convex_surface_curvature_radius_m"],
               "undercut": geo["undercut"], "smoothing_window_deg": mech.smoothing_window_deg,
               "follower_mass_kg": mech.follower_mass_kg, "effective_follower_mass_kg": mech.effective_mass_kg,
               "added_inertia_kg_m2": mech.added_inertia_kg_m2}
    return Evaluation(th, Te, Tm, stock.omega_rad_s, bal.omega_rad_s, metrics, cons, spring_rec, cam_rec,
                      bool(bal.stalled))


def _spring_checks(mech: Mechanism, s, f, limits, cam_frequency_Hz):
    """Spring record for design.json and the spring constraint records."""
    geo = mech.spring
    k = mech.rate_N_per_m
    F = f["spring_N"]
    f_min, f_max = float(F.min()), float(F.max())
    rep = sp.spring_report(geo, min_force_N=max(f_min, 0.0), max_force_N=max(f_max, 1e-9),
                           stress_factor=limits.stress_correction, fatigue_criterion=limits.fatigue_criterion,
                           peened=mech.peened, forcing_frequency_Hz=cam_frequency_Hz,
                           index_range=(limits.min_spring_index, limits.max_spring_index),
                           overrun=limits.clash_allowance, solid_safety=limits.static_safety_factor)
    mat = geo.material_data
    strengths = sp.material_strengths(geo.wire_diameter_m, mat)
    allow = strengths["torsional_yield_Pa"] / limits.static_safety_factor
    y_max = mech.preload_N / k + float(s.max())
    # with a measured rate the force-deflection law differs from the geometry's; use the rate in force terms
    solid_force = k * (geo.free_length_m - geo.solid_length_m)
    tau_solid = float(sp.shear_stress(solid_force, geo.wire_diameter_m, geo.mean_diameter_m, limits.stress_correction))
    tau_max = float(sp.shear_stress(f_max, geo.wire_diameter_m, geo.mean_diameter_m, limits.stress_correction))
    tau_a, tau_m = sp.stress_amplitude_mean(max(f_min, 0.0), f_max, geo.wire_diameter_m, geo.mean_diameter_m,
                                            limits.stress_correction)
    n_f = float(sp.fatigue_safety_factor(tau_a, tau_m, strengths["shear_ultimate_Pa"], limits.fatigue_criterion,
                                         mech.peened))
    alpha = sp.end_condition_constant(geo.end_support)
    y_cr = float(sp.critical_deflection(geo.free_length_m, geo.mean_diameter_m, mat.youngs_modulus_Pa,
                                        mat.shear_modulus_Pa, alpha))
    y_cr_val = None if not math.isfinite(y_cr) else y_cr
    room = geo.free_length_m - geo.solid_length_m
    C = geo.spring_index
    rec = {"material": geo.material, "ends": geo.ends, "wire_diameter_m": geo.wire_diameter_m,
           "mean_diameter_m": geo.mean_diameter_m, "outer_diameter_m": geo.mean_diameter_m + geo.wire_diameter_m,
           "active_coils": geo.active_coils, "total_coils": float(sp.total_coils(geo.active_coils, geo.ends)),
           "free_length_m": geo.free_length_m, "solid_length_m": float(geo.solid_length_m),
           "rate_N_per_m": k, "rate_from_geometry_N_per_m": float(rep["rate_N_per_m"]),
           "preload_N": mech.preload_N, "min_force_N": f_min, "max_force_N": f_max,
           "preload_deflection_m": mech.preload_N / k, "max_deflection_m": y_max,
           "max_shear_stress_Pa": tau_max, "allowable_shear_stress_Pa": allow,
           "solid_shear_stress_Pa": tau_solid, "fatigue_safety_factor": n_f,
           "critical_deflection_m": y_cr_val, "mass_kg": mech.spring_mass_kg,
           "surge_frequency_Hz": rep.get("surge_frequency_Hz"),
           "stored_energy_swing_J": float(0.5 * (f_max**2 - max(f_min, 0.0) ** 2) / k),
           "tensile_strength_Pa": strengths["tensile_strength_Pa"], "warnings": rep.get("warnings", [])}
    cons = {
        "spring_max_shear_stress_Pa": _constraint(tau_max, allow, "max", "Pa"),
        "spring_solid_shear_stress_Pa": _constraint(tau_solid, allow, "max", "Pa"),
        "spring_fatigue_safety_factor": _constraint(n_f, limits.fatigue_safety_factor, "min", "-"),
        "spring_buckling_deflection_m": _constraint(None if y_cr_val is None else y_max * limits.buckling_safety_factor,
                                                    y_cr_val if y_cr_val is not None else math.inf, "max", "m"),
        "spring_clash_allowance": _constraint(room / y_max - 1.0 if y_max > 0 else math.inf, limits.clash_allowance, "min", "-"),
        "spring_index_min": _constraint(C, limits.min_spring_index, "min", "-"),
        "spring_index_max": _constraint(C, limits.max_spring_index, "max", "-"),
        "spring_min_force_N": _constraint(f_min, 0.0, "min", "N"),
    }
    if limits.min_surge_ratio > 0 and rep.get("surge_frequency_Hz"):
        cons["spring_surge_ratio"] = _constraint(rep["surge_frequency_Hz"] / cam_frequency_Hz, limits.min_surge_ratio, "min", "-")
    return rec, cons
