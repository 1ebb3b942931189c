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
from . import constraints as cons_
from . import spring as sp
from .constraints import FollowerTrain, hardware_from_config
from .spring_sheet import spring_report
from .dynamics import periodic_speed, speed_metrics, torque_metrics
from .elements import bearings, follower as follower_parts, guides, hub, plate as plate_el, rattle, shaft, surge
from .mechanism import crank_derivatives, mechanism_torque, spring_follower_mass

LiftLaw = Callable[[np.ndarray], tuple]


@dataclasses.dataclass(frozen=True, kw_only=True)
class Mechanism(FollowerTrain):
    """Everything numeric that defines one built mechanism (SI units): the follower train
    (:class:`~balancecam.constraints.FollowerTrain`, shared with the NLP's envelope) and what the design chose.

    Attributes
    ----------
    lift : callable
        ``lift(phi) -> (s, s', s'', ...)`` over one cam revolution [m, m/rad, m/rad²].
    base_radius_m : float
        Pitch radius at zero lift [m].
    spring : balancecam.spring.SpringGeometry
    rate_N_per_m : float
        Spring rate used (computed from the geometry, or measured) [N/m].
    preload_N : float
        Spring force at zero lift [N].
    smoothing_window_deg : float
        The lift's smoothing window (crank degrees), for the record.

    The follower train's fields (roller radius, offset, phase, gear ratio, follower mass and end coils, guides,
    added inertia, hardware, peening, band limit) are :class:`~balancecam.constraints.FollowerTrain`'s; a
    ``max_harmonic`` of 0 lets the surge check read the highest harmonic above 1 % of the largest from the
    lift's spectrum.
    """

    lift: LiftLaw
    base_radius_m: float
    spring: sp.SpringGeometry
    rate_N_per_m: float
    preload_N: float
    smoothing_window_deg: float = 0.0

    @property
    def spring_mass_kg(self) -> float:
        m = self.spring.material_data
        return float(sp.wire_mass(self.spring.wire_diameter_m, self.spring.mean_diameter_m,
                                  self.spring.active_coils, m.density_kg_m3))

    @property
    def end_coil_mass_kg(self) -> float:
        """The spring's end coils that ride on the moving seat [kg]."""
        m = self.spring.material_data
        return float(sp.wire_mass(self.spring.wire_diameter_m, self.spring.mean_diameter_m,
                                  self.follower_end_coils, m.density_kg_m3))

    @property
    def effective_mass_kg(self) -> float:
        """Follower, the moving end coils and a third of the active spring mass [kg]."""
        g = self.spring
        return float(spring_follower_mass(self.follower_mass_kg, g.wire_diameter_m, g.mean_diameter_m, g.active_coils,
                                          self.follower_end_coils, g.material_data.density_kg_m3))

    def lift_on_crank(self, theta_rad):
        """Lift and its crank-angle derivatives at crank angles θ: (s, s_θ, s_θθ)."""
        phi = np.mod(np.asarray(theta_rad) / self.gear_ratio + self.phase_rad, 2 * math.pi)
        s, s1, s2 = (np.asarray(v, dtype=float) for v in self.lift(phi)[:3])
        return (s, *crank_derivatives(s1, s2, self.gear_ratio))

    def _force_parameters(self, friction: bool) -> dict:
        return dict(rate_N_per_m=self.rate_N_per_m, preload_N=self.preload_N, mass_kg=self.effective_mass_kg,
                    base_radius_m=self.base_radius_m, gear_ratio=self.gear_ratio, offset_m=self.offset_m,
                    guide_spacing_m=self.guide_spacing_m, guide_overhang_m=self.guide_overhang_m,
                    mu_bushing=self.mu_bushing if friction else 0.0, mu_guide=self.mu_guide if friction else 0.0)

    def torque(self, theta_rad, omega, friction=True):
        """Mechanism torque on the crank [N m] (positive loads), contact loss included.

        :func:`~balancecam.mechanism.mechanism_torque`, except where the cam
        would have to pull (axial force < 0): there the follower leaves the
        cam and transmits nothing; the landing impact is not modelled (such a
        design already fails the contact-force constraint).
        """
        return self.loads(theta_rad, omega, friction)[3]

    def loads(self, theta_rad, omega, friction=True):
        """Lift, its crank derivatives, the torque of :meth:`torque` and the forces of
        :func:`~balancecam.mechanism.mechanism_torque` at the crank angles."""
        s, st, stt = self.lift_on_crank(theta_rad)
        torque, f = mechanism_torque(s, st, stt, omega, **self._force_parameters(friction))
        return s, st, stt, np.where(f["axial_N"] > 0.0, torque, 0.0), f


def gear_inertia(mech_cfg, gear_ratio: float) -> float:
    """Added inertia referred to the crank from ``[mechanism.inertia]`` [kg m²], without the cam plate.

    The cam side is divided by g² (kinetic energy across the gears). The cam
    plate's own inertia depends on its outline and is added by :func:`evaluate`
    (from the cut outline) and by the NLP (from the lift).
    """
    return mech_cfg.inertia.crank_side_kg_m2 + mech_cfg.inertia.cam_side_kg_m2 / gear_ratio**2


@dataclasses.dataclass(frozen=True)
class FollowerMass:
    """The follower's moving mass as the model takes it (:func:`follower_mass_of`).

    Attributes
    ----------
    mass_kg : float
        The follower's own moving parts [kg] (without the spring).
    end_coils : float
        Spring coils riding on the moving seat, counted apart because they follow the designed spring [-].
    basis : str
        ``"assumed"`` (``mechanism.follower.mass_kg``) or ``"parts"`` (``[mechanism.follower.parts]``).
    parts_kg : dict or None
        Part → mass [kg] (rod, seat, fork, pin, roller) for ``"parts"``.
    assumed : tuple of str
        What the parts' sum assumed (:func:`balancecam.elements.follower.follower_mass_breakdown`).
    """

    mass_kg: float
    end_coils: float
    basis: str
    parts_kg: dict | None = None
    assumed: tuple = ()


def follower_mass_of(mech_cfg) -> FollowerMass:
    """The follower's moving mass from ``[mechanism.follower]``: the assumed ``mass_kg`` or the sum of its parts.

    With ``mass_from = "parts"`` the rod (``rod_diameter_m`` × ``parts.rod_length_m``), seat, fork, pin and the
    roller's catalogue mass (``[mechanism.roller] bearing``) are summed by
    :func:`balancecam.elements.follower.follower_mass_breakdown`; the spring's ``parts.moving_end_coils`` are
    not in ``mass_kg``, because they follow the wire and coil diameter the NLP designs
    (:attr:`Mechanism.end_coil_mass_kg`, the NLP's spring mass).
    """
    f = mech_cfg.follower
    if f.mass_from != "parts":
        return FollowerMass(float(f.mass_kg), 0.0, "assumed")
    p = f.parts
    b = follower_parts.follower_mass_breakdown(
        rod_diameter_m=f.rod_diameter_m, rod_length_m=p.rod_length_m, roller=mech_cfg.roller.bearing,
        seat_outer_diameter_m=p.seat_outer_diameter_m, seat_inner_diameter_m=p.seat_inner_diameter_m,
        seat_thickness_m=p.seat_thickness_m, rod_material=p.material, seat_material=p.material,
        fork_mass_kg=p.fork_mass_kg or None, fork_block_m=tuple(p.fork_block_m) or None, fork_material=p.material,
        pin_diameter_m=p.pin_diameter_m or None, pin_length_m=p.pin_length_m or None, pin_material=p.material,
        roller_fill_factor=p.roller_fill_factor)
    parts = {k: float(v) for k, v in b["mass_kg"].items() if k != "end_coil"}
    return FollowerMass(float(sum(parts.values())), float(p.moving_end_coils), "parts", parts,
                        tuple(a for a in b["assumed"] if "end coil" not in a))


def spring_geometry(spring_cfg, **override) -> sp.SpringGeometry:
    vals = dict(material=spring_cfg.material, ends=spring_cfg.ends, wire_diameter_m=spring_cfg.wire_diameter_m,
                mean_diameter_m=spring_cfg.mean_diameter_m, active_coils=spring_cfg.active_coils,
                free_length_m=spring_cfg.free_length_m, end_support=spring_cfg.end_condition)
    vals.update(override)
    return sp.SpringGeometry(**vals)


def follower_train_of(problem, gear_ratio: float, *, plate_thickness_m: float | None = None,
                      max_harmonic: int = 0) -> dict:
    """The fields of :class:`balancecam.constraints.FollowerTrain` from the problem's ``[mechanism]`` [SI].

    The one mapping of the problem to the follower train the NLP holds fixed
    (:func:`balancecam.optimize.solve.envelope`) and each built mechanism carries
    (:func:`mechanism_from_problem`): roller, offset and phase, the follower's mass
    (:func:`follower_mass_of`), guides and their friction, the gears' inertia at
    the crank (:func:`gear_inertia`), the hardware (with ``plate_thickness_m``
    once the plate is chosen), the spring's peening and the lift's band limit.
    """
    m = problem.mechanism
    fm = follower_mass_of(m)
    return dict(roller_radius_m=m.cam.roller_radius_m, offset_m=m.cam.offset_m, phase_rad=math.radians(m.cam.phase_deg),
                gear_ratio=gear_ratio, follower_mass_kg=fm.mass_kg, follower_end_coils=fm.end_coils,
                guide_spacing_m=m.follower.guide_spacing_m, guide_overhang_m=m.follower.guide_overhang_m,
                mu_bushing=m.follower.friction_bushing, mu_guide=m.follower.friction_guide,
                added_inertia_kg_m2=gear_inertia(m, gear_ratio),
                hardware=hardware_from_config(m, gear_ratio, plate_thickness_m=plate_thickness_m,
                                              material_reliability=_material_reliability(problem)),
                peened=m.spring.peened, max_harmonic=int(max_harmonic))


def mechanism_from_problem(problem, lift: LiftLaw, *, gear_ratio: float, smoothing_window_deg=0.0,
                           plate_thickness_m: float | None = None, max_harmonic: int = 0, **override) -> Mechanism:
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
    return Mechanism(lift=lift, base_radius_m=override.get("base_radius_m", m.cam.base_radius_m), spring=geo,
                     rate_N_per_m=float(rate), preload_N=float(override.get("preload_N", m.spring.preload_N)),
                     smoothing_window_deg=float(smoothing_window_deg),
                     **follower_train_of(problem, gear_ratio, plate_thickness_m=plate_thickness_m,
                                         max_harmonic=max_harmonic))


def _material_reliability(problem) -> float:
    """``design.constraints.material_reliability`` (0.5, the mean S-N curve, without a ``[design]``)."""
    return problem.design.constraints.material_reliability if problem.design is not None else 0.5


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


def speed_range_ends(limits, operating_rpm) -> tuple[float, float]:
    """The speed range [rpm]: ``design.constraints.min_speed_rpm`` and ``max_speed_rpm``, each 0 = the lowest
    and highest operating point, in ascending order (the NLP holds every load at both, the check samples
    between them, :func:`speed_range_rpm`)."""
    ops_rpm = np.atleast_1d(np.asarray(operating_rpm, dtype=float))
    lo = limits.min_speed_rpm or float(ops_rpm.min())
    hi = limits.max_speed_rpm or float(ops_rpm.max())
    return min(lo, hi), max(lo, hi)


def speed_range_rpm(limits, operating_rpm) -> np.ndarray:
    """Engine speeds at which the check evaluates every load [rpm].

    ``design.constraints.speed_points`` speeds evenly across
    [min_speed_rpm, max_speed_rpm] (each 0 = the lowest/highest operating
    point), plus the operating points themselves.
    """
    ops_rpm = np.atleast_1d(np.asarray(operating_rpm, dtype=float))
    lo, hi = speed_range_ends(limits, ops_rpm)
    pts = np.linspace(lo, hi, limits.speed_points) if hi > lo else np.array([lo])
    return np.unique(np.concatenate([pts, ops_rpm]))


def lift_harmonics(lift: LiftLaw, count: int = 64, samples: int = 1024) -> np.ndarray:
    """One-sided Fourier coefficients c_n, n = 0..count, of a lift law, s = Re Σ c_n e^{inφ} [m]."""
    phi = 2 * math.pi * np.arange(samples) / samples
    X = np.fft.rfft(np.asarray(lift(phi)[0], dtype=float)) / samples
    c = 2.0 * X[:count + 1]
    c[0] = X[0].real
    return c


def top_harmonic(mech: Mechanism, harmonics: np.ndarray) -> int:
    """The lift's highest harmonic that matters: the band limit, or the last above 1 % of the largest."""
    if mech.max_harmonic > 0:
        return int(mech.max_harmonic)
    amp = np.abs(harmonics[1:])
    big = np.nonzero(amp >= 0.01 * amp.max())[0] if amp.size and amp.max() > 0 else np.zeros(1, int)
    return int(big[-1] + 1)


def plate_of(mech: Mechanism, n_samples: int = 2048) -> dict:
    """Mass, inertia about the bore, unbalance of the cut plate, from its outline (bore, keyway and the hub
    screws' holes removed)."""
    hw = mech.hardware
    phi = 2 * math.pi * np.arange(n_samples) / n_samples
    s, s1 = (np.asarray(v, dtype=float) for v in mech.lift(phi)[:2])
    x, y = cam_geo.cam_surface(phi, s, s1, mech.base_radius_m, mech.roller_radius_m, mech.offset_m)
    return plate_el.plate_properties(x, y, hw.plate_thickness_m, hw.cam_material.density_kg_m3,
                                     hw.bore_diameter_m, hw.keyway_width_m, hw.keyway_depth_m,
                                     holes_m=hw.hub_hole_cuts_m())


def crank_added_inertia(mech: Mechanism, plate: dict | None = None) -> float:
    """Gears, shaft and the cut cam plate referred to the crank [kg m²] (the plate divided by g²)."""
    plate = plate_of(mech) if plate is None else plate
    return mech.added_inertia_kg_m2 + plate["inertia_kg_m2"] / mech.gear_ratio**2


def _cam_derivatives(mech: Mechanism, theta_rad):
    phi = np.mod(np.asarray(theta_rad) / mech.gear_ratio + mech.phase_rad, 2 * math.pi)
    return tuple(np.asarray(v, dtype=float) for v in mech.lift(phi)[:3])


def _state(mech: Mechanism, geo, omega, plate, friction, coil):
    """One state's quantities; ``coil`` = (lift harmonics, f₁, crank angles) for the coil's wave equation."""
    harmonics, f1, theta = coil
    phi = np.mod(np.asarray(theta) / mech.gear_ratio + mech.phase_rad, 2 * math.pi)
    f_cam = float(np.mean(omega)) / (2 * math.pi) / mech.gear_ratio
    excess = surge.driven_end_excess(harmonics, f_cam, mech.rate_N_per_m, f1, mech.hardware.spring_damping_ratio, phi)
    return cons_.state_quantities(geo, omega, params=mech, hw=mech.hardware, rate_N_per_m=mech.rate_N_per_m,
                                  preload_N=mech.preload_N, mass_kg=mech.effective_mass_kg,
                                  base_radius_m=mech.base_radius_m, spring_mass_kg=mech.spring_mass_kg,
                                  plate_thickness_m=mech.hardware.plate_thickness_m,
                                  unbalance_kg_m=plate["unbalance_kg_m"], friction=friction, coil_end_excess_N=excess)


def _cycle_values(q, h, gear_ratio, hw):
    """Roller life and bush PV of one constant-speed state (crank grid step h)."""
    omega = float(np.mean(q["omega_rad_s"]))
    load = np.asarray(q["contact_normal_high_N"])
    n = np.asarray(q["roller_speed_rad_s"]) * np.ones_like(load)
    dt = np.full(np.shape(load), h / omega)
    q["roller_life_h"] = float(bearings.rating_life_hours(hw.roller.dynamic_rating_N, np.maximum(load, 0.0),
                                                          np.abs(n), dt))
    # the camshaft's more loaded bearing, its inner ring turning at the cam speed
    q["shaft_bearing_life_h"] = float(shaft.bearing_life_hours(
        hw.shaft_bearing, hw.shaft_reaction_factor * np.asarray(q["shaft_load_N"]), omega / gear_ratio, dt))
    for side, length in (("a", hw.support_a_length_m), ("b", hw.support_b_length_m)):
        pv = guides.pv_value(q[f"support_{side}_N"], q["sliding_speed_m_s"], hw.rod_diameter_m, length,
                             eps=0.0, eps_speed=0.0)
        q[f"pv_{side}_Pa_m_s"] = float(np.mean(pv))
    return q


def _rattle_values(q, theta, omega, hw, crank_inertia_kg_m2, cam_inertia_kg_m2, gear_ratio):
    """The tooth impacts of plain gears crossing their backlash at one constant-speed state.

    None with a split anti-backlash gear (its ratio row keeps the flanks closed). The required mesh force of
    the two-inertia mesh (the crank side's own torque left out at constant
    speed: the cam side's reversal alone), its zero crossings with the ramp closing law, the peak tooth
    force's Lewis stress, and the key's pressure under the impact torque F r₂ (the whole cam side beyond
    the key: :func:`balancecam.elements.rattle.key_torque_at_impact` with J_k = J₂).
    """
    r1 = hw.crank_pitch_radius_m
    t2 = np.asarray(q["cam_torque_Nm"], dtype=float)
    impacts = []
    # a split gear whose spring out-pulls the reversal (min_anti_backlash_ratio) keeps its flanks closed: no impacts
    if hw.anti_backlash_torque_Nm == 0:
        m = rattle.equivalent_mass(crank_inertia_kg_m2, cam_inertia_kg_m2, r1, gear_ratio)
        force = rattle.required_mesh_force(0.0, t2, crank_inertia_kg_m2, cam_inertia_kg_m2, r1, gear_ratio)
        impacts = rattle.reversal_impacts(np.asarray(theta) / omega, force, m, hw.mesh_stiffness_N_m, hw.backlash_m)
    peak = max((i.peak_force_N for i in impacts), default=0.0)
    q["gear_impact_force_N"] = float(peak)
    q["gear_impact_stress_Pa"] = float(rattle.impact_lewis_stress(peak, hw.gear_module_m, hw.face_width_m,
                                                                  hw.form_factor))
    t_key = max((float(rattle.key_torque_at_impact(i.peak_force_N, r1 * gear_ratio, t2[i.index], cam_inertia_kg_m2,
                                                   cam_inertia_kg_m2)) for i in impacts), default=0.0)
    q["key_impact_torque_Nm"] = float(t_key)
    key_length = float(hw.key_bearing_length(hw.plate_thickness_m))
    # a key with nothing to bear on (min_key_bearing_length_m fails) has no flank pressure to report
    q["key_impact_pressure_Pa"] = (float(hub.key_pressure(abs(t_key), hw.bore_diameter_m, hw.key_bearing_height_m,
                                                          key_length)) if key_length > 0.0 else math.nan)
    return q


def evaluate(cycle, mech: Mechanism, limits, *, friction: bool = True, reference: Evaluation | None = None) -> Evaluation:
    """Simulate engine + mechanism in periodic steady state and check every constraint.

    Parameters
    ----------
    cycle : balancecam.engine.model.EngineCycle
        The engine on its crank grid (the verification step is the engine's
        ``crank_step_deg``).
    mech : Mechanism
    limits : balancecam.config.design.ConstraintsConfig
        Constraint limits, the speed range and the manufacturing margin.
    friction : bool
        Guide friction on (Eq. 112–115) or off (the frictionless check).
    reference : Evaluation, optional
        An evaluation of a mechanism of the same inertia on the same engine cycle whose bare and stock
        figures (the engine without the cam's action) are taken as they are, not simulated again: the
        as-built draws of one design (:mod:`balancecam.asbuilt`), whose plate inertia differs by its
        profile error alone. The balanced speed and every constraint are always computed.

    Returns
    -------
    Evaluation
        Metrics: ``stock_velocity_std_rad_s`` (engine with the mechanism's
        inertia but no cam action, the thesis' §4.5.1 baseline),
        ``bare_velocity_std_rad_s`` (engine alone), ``residual_velocity_std_rad_s``,
        amplitudes, torque std/amplitude of the engine and of engine minus
        mechanism, ``friction_loss_J_per_cycle``, ``mechanism_cycle_work_J``
        (∮ T_mech dθ, equal to the friction loss for a closed cycle) and the
        constraint records of :mod:`balancecam.constraints` — every one of
        :data:`~balancecam.constraints.REGISTRY` that the limits enable,
        worst over the cam, the operating point and every speed of the range
        (:func:`speed_range_rpm`), with value, limit and margin.

    Notes
    -----
    The cam plate's inertia, mass and unbalance come from its cut outline
    (:func:`plate_of`); the coil forces from the wave equation driven by the
    lift's harmonics at every speed of the range
    (:func:`balancecam.elements.surge.dynamic_coil_force`).
    """
    th = cycle.theta_rad
    g = mech.gear_ratio
    hw = mech.hardware
    plate = plate_of(mech)
    I_mech, bal, omega, omega_stock, Te, Tm, f, friction_loss, metrics = _dynamics(cycle, mech, plate, friction,
                                                                                   reference)

    # geometry on a fine cam grid (independent of the crank grid)
    geo = cam_geo.profile_check(mech.lift, mech.base_radius_m, mech.roller_radius_m, mech.offset_m, g)
    q_geo = cons_.lift_geometry_quantities(mech.lift, base_radius_m=mech.base_radius_m,
                                           roller_radius_m=mech.roller_radius_m, offset_m=mech.offset_m)

    # states: the operating point with its speed over the cycle, and every speed of the range at constant speed
    harmonics = lift_harmonics(mech.lift)
    H = top_harmonic(mech, harmonics)
    mat = mech.spring.material_data
    f1 = float(sp.surge_frequency(mech.spring.wire_diameter_m, mech.spring.mean_diameter_m, mech.spring.active_coils,
                                  mat.shear_modulus_Pa, mat.density_kg_m3))
    speeds = speed_range_rpm(limits, cycle.speed_rpm)
    states, speed_table, f_lo, f_hi = _states(cycle, mech, omega, plate, friction, (harmonics, f1, th), speeds)
    f_cam_top = float(speeds.max()) / 60.0 / g
    q_design = cons_.design_quantities(
        d=mech.spring.wire_diameter_m, D=mech.spring.mean_diameter_m, Na=mech.spring.active_coils,
        L0=mech.spring.free_length_m, preload_N=mech.preload_N, rate_N_per_m=mech.rate_N_per_m,
        lift_min_m=geo["lift_min_m"], lift_max_m=geo["lift_max_m"], force_min_N=f_lo, force_max_N=f_hi,
        material=mech.spring.material, ends=mech.spring.ends, end_condition=mech.spring.end_support,
        peened=mech.peened, lim=limits, nominal_wire_m=mech.spring.wire_diameter_m,
        top_harmonic_Hz=H * f_cam_top, hw=hw, outer_radius_m=geo["outer_radius_m"],
        base_circle_radius_m=geo["base_circle_radius_m"], hub_radius_m=hw.hub_radius_m,
        guide_overhang_m=mech.guide_overhang_m, friction_loss_J=friction_loss,
        lift_at_crank_zero_m=float(mech.lift_on_crank(np.zeros(1))[0][0]), spring_mass_kg=mech.spring_mass_kg,
        range_top_omega_rad_s=float(speeds.max()) * math.pi / 30.0, plate_thickness_m=hw.plate_thickness_m)
    cons = cons_.check_records(limits, q_design, q_geo, states, limits.limit_margin)

    spring_rec = _spring_record(mech, f, q_design, f1, H, f_cam_top, limits)
    cam_rec = {"gear_ratio": g, "base_radius_m": mech.base_radius_m, "roller_radius_m": mech.roller_radius_m,
               "offset_m": mech.offset_m, "phase_deg": math.degrees(mech.phase_rad),
               "max_lift_m": geo["lift_max_m"], "min_lift_m": geo["lift_min_m"], "outer_radius_m": geo["outer_radius_m"],
               "base_circle_radius_m": geo["base_circle_radius_m"],
               "base_circle_at_crank_deg": geo["base_circle_at_crank_deg"],
               "min_pitch_radius_m": geo["min_pitch_radius_m"],
               "max_pressure_angle_deg": geo["max_abs_pressure_angle_deg"],
               "min_curvature_radius_m": geo["min_convex_surface_curvature_radius_m"],
               "min_concave_curvature_radius_m": geo["min_concave_surface_curvature_radius_m"],
               "undercut": geo["undercut"], "smoothing_window_deg": mech.smoothing_window_deg,
               "max_harmonic": H, "follower_mass_kg": mech.follower_mass_kg,
               **({"follower_end_coil_mass_kg": mech.end_coil_mass_kg} if mech.follower_end_coils else {}),
               "effective_follower_mass_kg": mech.effective_mass_kg,
               "added_inertia_kg_m2": crank_added_inertia(mech, plate),
               "plate_thickness_m": hw.plate_thickness_m, "plate_material": hw.cam_material.key,
               "plate_mass_kg": plate["mass_kg"], "plate_inertia_kg_m2": plate["inertia_kg_m2"],
               "plate_unbalance_kg_m": plate["unbalance_kg_m"], "plate_centroid_offset_m": plate["centroid_offset_m"]}
    metrics["elements"] = {"roller": hw.roller.designation, "gears": f"m{hw.gear_module_m * 1e3:g} "
                           f"{hw.crank_teeth}/{hw.cam_teeth}, {hw.face_width_m * 1e3:g} mm, {hw.gear_material.key}",
                           "speed_range_rpm": [float(speeds.min()), float(speeds.max())], "speeds": speed_table}
    return Evaluation(th, Te, Tm, omega_stock, bal.omega_rad_s, metrics, cons, spring_rec, cam_rec,
                      bool(bal.stalled))


def _dynamics(cycle, mech: Mechanism, plate: dict, friction: bool, reference):
    """Step 1 of :func:`evaluate`: the periodic speed of the bare engine, the stock engine with the added
    inertia, and the balanced engine; the torques at the balanced speed, the guide friction loss and the speed
    and torque metrics (the stock and bare figures lent by ``reference`` when given)."""
    th, h = cycle.theta_rad, cycle.step_rad
    I_mech = cycle.inertia_kg_m2 + crank_added_inertia(mech, plate)
    wbar = cycle.omega_nominal_rad_s
    if reference is None:
        bare = periodic_speed(th, lambda t, w: cycle.torque(w), cycle.inertia_kg_m2, wbar)
        stock = periodic_speed(th, lambda t, w: cycle.torque(w), I_mech, wbar)
    bal = periodic_speed(th, lambda t, w: cycle.torque(w) - mech.torque(t, w, friction), I_mech, wbar)
    omega = bal.omega_rad_s if not bal.stalled else np.full(th.size, wbar)
    Te = cycle.torque(omega)
    Tm, f = mech.loads(th, omega, friction)[3:]
    friction_loss = float(h * np.sum(np.where(f["axial_N"] > 0, f["friction_torque_Nm"], 0.0)))

    metrics = {}
    solutions = (("residual", bal),) if reference is not None else (("bare", bare), ("stock", stock), ("residual", bal))
    for key, sol in solutions:
        sm = speed_metrics(sol.omega_rad_s)
        metrics[f"{key}_velocity_std_rad_s"] = sm["omega_std_rad_s"]
        metrics[f"{key}_velocity_amplitude_rad_s"] = sm["omega_amplitude_rad_s"]
        metrics[f"{key}_speed_fluctuation_coefficient"] = sm["speed_fluctuation_coefficient"]
    if reference is None:
        omega_stock = stock.omega_rad_s
        stock_t = torque_metrics(cycle.torque(omega_stock))
        stock_t = {"stock_torque_std_Nm": stock_t["torque_std_Nm"],
                   "stock_torque_amplitude_Nm": stock_t["torque_amplitude_Nm"]}
    else:
        omega_stock = reference.omega_stock_rad_s
        stock_t = {k: reference.metrics[k] for k in ("stock_torque_std_Nm", "stock_torque_amplitude_Nm")}
        metrics.update({f"{key}_{m}": reference.metrics[f"{key}_{m}"] for key in ("bare", "stock")
                        for m in ("velocity_std_rad_s", "velocity_amplitude_rad_s", "speed_fluctuation_coefficient")})
    res_t = torque_metrics(Te - Tm)
    metrics.update(**stock_t,
                   residual_torque_std_Nm=res_t["torque_std_Nm"], residual_torque_amplitude_Nm=res_t["torque_amplitude_Nm"],
                   friction_loss_J_per_cycle=friction_loss, mechanism_cycle_work_J=float(h * Tm.sum()),
                   mechanism_torque_peak_Nm=float(np.abs(Tm).max()), load_torque_Nm=bal.load_torque_Nm,
                   engine_inertia_kg_m2=cycle.inertia_kg_m2, total_inertia_kg_m2=I_mech,
                   stalled=bool(bal.stalled))
    if bal.stalled:
        metrics["stall_angle_deg"] = math.degrees(bal.stall_angle_rad) if bal.stall_angle_rad is not None else None

    return I_mech, bal, omega, omega_stock, Te, Tm, f, friction_loss, metrics


def _states(cycle, mech: Mechanism, omega, plate: dict, friction: bool, coil, speeds):
    """Step 2 of :func:`evaluate`: the operating point's state (its speed over the cycle) and one constant-speed
    state at each speed of the range, with their cycle values (roller and bearing lives, p·v) and tooth impacts;
    the per-speed table of the record and the coil force's extremes over the range (wave equation).
    ``coil`` = (lift harmonics, f₁, crank angles)."""
    th, h, g, hw = cycle.theta_rad, cycle.step_rad, mech.gear_ratio, mech.hardware
    harmonics, f1, _ = coil
    geo_crank = cons_.geometry_quantities(*_cam_derivatives(mech, th), base_radius_m=mech.base_radius_m,
                                          roller_radius_m=mech.roller_radius_m, offset_m=mech.offset_m)
    states = [(f"{cycle.speed_rpm:g} rpm operating",
               dict(_state(mech, geo_crank, omega, plate, friction, coil), operating=True))]
    f_lo, f_hi = math.inf, -math.inf
    speed_table = []
    for rpm in speeds:
        w = rpm * math.pi / 30.0
        q = _cycle_values(_state(mech, geo_crank, w, plate, friction, coil), h, g, hw)
        q = _rattle_values(q, th, w, hw, cycle.inertia_kg_m2 + hw.crank_side_inertia_kg_m2,
                           hw.cam_side_inertia_kg_m2 + plate["inertia_kg_m2"], g)
        states.append((f"{rpm:g} rpm", q))
        dyn = surge.dynamic_coil_force(harmonics, w / (2 * math.pi) / g, mech.rate_N_per_m, mech.preload_N, f1,
                                       hw.spring_damping_ratio)
        f_lo, f_hi = min(f_lo, dyn["min_N"]), max(f_hi, dyn["max_N"])
        speed_table.append({"speed_rpm": float(rpm), "min_contact_force_N": float(np.min(q["contact_axial_low_N"])),
                            "lumped_min_contact_force_N": float(np.min(q["axial_N"])),
                            "max_roller_load_N": float(np.max(q["contact_normal_high_N"])),
                            "max_contact_stress_Pa": float(np.max(cons_.contact_pressure(q))),
                            "roller_life_h": q["roller_life_h"],
                            "max_gear_bending_stress_Pa": float(np.max(np.abs(q["gear_bending_Pa"]))),
                            "max_key_pressure_Pa": float(np.max(np.abs(q["key_pressure_Pa"]))),
                            "max_cam_torque_Nm": float(np.max(q["cam_torque_Nm"])),
                            "min_cam_torque_Nm": float(np.min(q["cam_torque_Nm"])),
                            "peak_gear_power_W": float(np.max(np.abs(q["gear_power_W"]))),
                            "peak_shaking_force_N": float(np.max(np.abs(q["shaking_force_N"])) + q["unbalance_force_N"]),
                            "coil_force_min_N": dyn["min_N"], "coil_force_max_N": dyn["max_N"],
                            "quasi_static_coil_force_min_N": dyn["static_min_N"],
                            "quasi_static_coil_force_max_N": dyn["static_max_N"],
                            "bush_pv_a_Pa_m_s": q["pv_a_Pa_m_s"], "bush_pv_b_Pa_m_s": q["pv_b_Pa_m_s"],
                            "rod_fatigue_safety": cons_.rod_fatigue_safety({**q, "hw": hw}),
                            "max_rod_moment_Nm": float(np.max(np.abs(q["rod_moment_Nm"]))),
                            "shaft_bearing_life_h": q["shaft_bearing_life_h"],
                            "shaft_fatigue_safety": cons_.shaft_fatigue_safety({**q, "hw": hw}),
                            "gear_impact_force_N": q["gear_impact_force_N"],
                            "gear_impact_stress_Pa": q["gear_impact_stress_Pa"],
                            "key_impact_pressure_Pa": q["key_impact_pressure_Pa"],
                            "pitch_line_speed_m_s": float(np.max(q["pitch_line_speed_m_s"]))})
    return states, speed_table, f_lo, f_hi


def _spring_record(mech: Mechanism, f, q, f1, H, f_cam_top, limits):
    """Spring record for design.json (the constraints are in the registry's records)."""
    geo = mech.spring
    k = mech.rate_N_per_m
    F = f["spring_N"]
    f_min, f_max = float(F.min()), float(F.max())
    rep = spring_report(geo, min_force_N=max(f_min, 0.0), max_force_N=max(f_max, 1e-9),
                           stress_factor=limits.stress_correction, fatigue_criterion=limits.fatigue_criterion,
                           peened=mech.peened, index_range=(limits.min_spring_index, limits.max_spring_index),
                           overrun=limits.clash_allowance, solid_safety=limits.static_safety_factor)
    allow = float(q["torsional_yield_Pa"]) / limits.static_safety_factor
    tau = lambda force: float(sp.shear_stress(force, geo.wire_diameter_m, geo.mean_diameter_m, limits.stress_correction))
    return {"material": geo.material, "ends": geo.ends, "wire_diameter_m": geo.wire_diameter_m,
            "mean_diameter_m": geo.mean_diameter_m, "outer_diameter_m": geo.mean_diameter_m + geo.wire_diameter_m,
            "active_coils": geo.active_coils, "total_coils": float(sp.total_coils(geo.active_coils, geo.ends)),
            "free_length_m": geo.free_length_m, "solid_length_m": float(geo.solid_length_m),
            "rate_N_per_m": k, "rate_from_geometry_N_per_m": float(rep["rate_N_per_m"]),
            "preload_N": mech.preload_N, "min_force_N": f_min, "max_force_N": f_max,
            "dynamic_min_force_N": float(q["spring_min_force_N"]), "dynamic_max_force_N": float(q["spring_max_force_N"]),
            "preload_deflection_m": mech.preload_N / k, "max_deflection_m": float(q["max_deflection_m"]),
            "max_shear_stress_Pa": tau(q["spring_max_force_N"]), "allowable_shear_stress_Pa": allow,
            "solid_shear_stress_Pa": tau(q["solid_force_N"]), "fatigue_safety_factor": float(q["fatigue_safety_factor"]),
            "critical_deflection_m": q["critical_deflection_m"] if math.isfinite(q["critical_deflection_m"]) else None,
            "mass_kg": mech.spring_mass_kg, "surge_frequency_Hz": f1, "lift_top_harmonic": H,
            "top_harmonic_at_max_speed_Hz": H * f_cam_top,
            "coil_gap_sum_m": float(q["coil_gap_sum_m"]), "min_coil_gap_sum_m": float(q["min_coil_gap_sum_m"]),
            "stored_energy_swing_J": float(0.5 * (f_max**2 - max(f_min, 0.0) ** 2) / k),
            "tensile_strength_Pa": float(sp.material_strengths(geo.wire_diameter_m, geo.material_data)["tensile_strength_Pa"]),
            "warnings": [w for w in rep.get("warnings", []) if "surge" not in w.lower()]}
