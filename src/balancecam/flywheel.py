"""The flywheel a balancing mechanism replaces: its inertia, mass, rim stress, and the parts' masses.

A heavier flywheel is the obvious alternative to a balancing cam: for small
fluctuations the crank-speed standard deviation scales as 1/I (thesis
Eq. 24: the kinetic-energy swing over one cycle is fixed by the torque, and
ΔE ≈ I ω̄ Δω). This module holds the pure functions of that comparison:

* :func:`speed_std` and :func:`equivalent_inertia` — the added crank inertia
  that gives a target residual in the same periodic model
  (:func:`balancecam.dynamics.periodic_speed`), and :func:`small_fluctuation_inertia`,
  its closed form;
* :func:`rim_mass`, :func:`disc_mass`, :func:`envelope_inertia` — the
  flywheel's mass as a thin rim (I = m r²) or a solid disc (I = ½ m r²) and
  the most inertia a disc of the declared radius and width holds;
* :func:`rim_hoop_stress`, :func:`burst_radius` — the thin-ring hoop stress
  ρ r² ω² and the largest radius that keeps it inside an allowable at a speed;
* :func:`gear_blank`, :func:`shaft_mass` — the mechanism's gears (discs of the
  pitch diameter less a bore) and its camshaft, for its own mass;
* :func:`cycles_per_second`, :func:`friction_power` — a loss per cycle as a
  power [W];
* :func:`with_added_inertia` — an engine cycle with a flywheel change.

Published data: :data:`FLYWHEEL_MATERIALS` (density and strength of flywheel
steels and irons), :data:`OVERSPEED_FACTOR` (the speed a rotor is proven at,
above its top speed) and :data:`SPEED_FLUCTUATION_CLASSES` (typical limits of
the coefficient of speed fluctuation by driven machine).

Formulas are plain operators, so the mass and stress functions accept NumPy
arrays and CasADi symbols alike (the NLP's mass objective uses :func:`rim_mass`).

References
----------
Budynas, R. G., Nisbett, J. K., *Shigley's Mechanical Engineering Design*,
10th ed., McGraw-Hill, 2015, §16-12 (flywheels: I = ΔE / (C_s ω̄²)), §3-15
(stresses in rotating rings: thin ring σ_t = ρ ω² r²).
Cardoso, PhD thesis, Universidade da Beira Interior, 2026, Eq. 22–26.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.optimize import brentq

from .dynamics import periodic_speed
from .errors import UserError

#: Density of structural and gear steels [kg/m³] (EN 1993-1-1:2005 §3.2.6: ρ = 7850 kg/m³).
STEEL_DENSITY_KG_M3 = 7850.0


@dataclasses.dataclass(frozen=True)
class FlywheelMaterial:
    """One row of :data:`FLYWHEEL_MATERIALS`.

    Attributes
    ----------
    key : str
    density_kg_m3 : float
        ρ [kg/m³].
    strength_Pa : float
        The strength the rim's hoop stress is held against [Pa]: the yield
        strength of a ductile steel or iron, the tensile strength of grey iron
        (brittle: no yield).
    strength_kind : str
        ``yield`` or ``tensile``.
    source : str
    """

    key: str
    density_kg_m3: float
    strength_Pa: float
    strength_kind: str
    source: str


#: Flywheel materials: density and the strength the rim stress is held against. Values
#: recalled from the standards named and cross-read on one public page each; not re-checked
#: against the standards' own text here.
FLYWHEEL_MATERIALS = {
    "steel_s355": FlywheelMaterial(
        "steel_s355", STEEL_DENSITY_KG_M3, 355e6, "yield",
        "EN 10025-2:2019 Table 7, S355, R_eH 355 MPa for t <= 16 mm; density EN 1993-1-1 §3.2.6"),
    "ductile_iron_gjs400": FlywheelMaterial(
        "ductile_iron_gjs400", 7100.0, 240e6, "yield",
        "EN 1563:2011 Table 1, EN-GJS-400-15: R_p0.2 >= 240 MPa (t <= 30 mm), R_m >= 400 MPa; density "
        "7.1 g/cm3 (EN 1563 Annex, typical); the same figures in modelleriazuin.it's EN 1561/1563 table"),
    "grey_iron_gjl250": FlywheelMaterial(
        "grey_iron_gjl250", 7200.0, 195e6, "tensile",
        "EN 1561:2011 Table 1, EN-GJL-250: R_m 250 MPa on a separately cast bar, 195 MPa anticipated in a "
        "20-40 mm wall (table reproduced by iron-foundry.com); density 7.2 g/cm3 (EN 1561 Annex, typical)"),
}

#: Speed a rotor is proven at, as a multiple of its highest rated speed [-]: 1.2. Sources:
#: IEC 60034-1 (rotating electrical machines, "overspeed": 1.2 x the maximum rated speed for
#: 2 min, recalled, edition not re-checked here) and the 20 % proof overspeed test of large
#: turbine-generator rotors (mda139.net, "Steam turbine", §7.3.2). A governed engine's rotor
#: (its flywheel) is held to the same margin over the governed top speed.
OVERSPEED_FACTOR = 1.2
OVERSPEED_SOURCE = ("IEC 60034-1 overspeed test, 1.2 x maximum rated speed (recalled); 20 % proof overspeed of "
                    "turbine-generator rotors (mda139.net, Steam turbine §7.3.2)")


@dataclasses.dataclass(frozen=True)
class SpeedFluctuationClass:
    """A typical upper limit of the coefficient of speed fluctuation C_s for a driven machine.

    Attributes
    ----------
    key : str
    driven : str
        The driven machine and its drive.
    coefficient : float
        C_s = (ω_max − ω_min)/ω_mean at most [-] (the table's smaller value where it gives a range).
    source : str
    """

    key: str
    driven: str
    coefficient: float
    source: str


_SRC_CS = ("Engineers Edge, 'Flywheel Effect or Polar Moment of Inertia', table 'Coefficient of Fluctuation of "
           "Rotation, Cf' (single source here; Shigley ch. 16 gives the method, I = ΔE/(C_s ω²), not this table)")

#: Typical limits of C_s by driven machine (the stricter value of a range).
SPEED_FLUCTUATION_CLASSES = {k: SpeedFluctuationClass(k, d, c, _SRC_CS) for k, d, c in (
    ("ac_generator_direct", "AC generator, single or parallel, direct-coupled", 0.01),
    ("ac_generator_belt", "AC generator, single or parallel, belt drive", 0.0167),
    ("dc_generator_direct", "DC generator, direct-coupled", 0.0143),
    ("dc_generator_belt", "DC generator, belt drive", 0.029),
    ("compressor_pump_gears", "compressors and pumps, gear drive", 0.02),
    ("metalworking_belt", "woodworking and metalworking machinery, belt drive", 0.0333),
    ("shears_pumps_coupling", "shears and pumps, flexible coupling", 0.04),
    ("mixers_excavators_belt", "concrete mixers, excavators and compressors, belt drive", 0.1),
    ("crushers_presses_belt", "crushers, hammers and punch presses, belt drive", 0.2),
)}


def get_material(key) -> FlywheelMaterial:
    """The :data:`FLYWHEEL_MATERIALS` row ``key`` (UserError naming the known keys otherwise)."""
    if isinstance(key, FlywheelMaterial):
        return key
    if key not in FLYWHEEL_MATERIALS:
        raise UserError(f"unknown flywheel material {key!r}; known: {', '.join(FLYWHEEL_MATERIALS)}")
    return FLYWHEEL_MATERIALS[key]


# ---------------------------------------------------------------------------
# the equivalent flywheel
# ---------------------------------------------------------------------------


#: The speed statistics :func:`speed_std` and :func:`equivalent_inertia` can match.
STATISTICS = ("std", "fluctuation")


def speed_std(theta_rad, torque, inertia_kg_m2, omega_mean_rad_s, statistic: str = "std") -> float:
    """Crank-speed standard deviation (or cyclic irregularity) over crank angle in periodic steady state.

    Parameters
    ----------
    theta_rad : ndarray
        Uniform crank grid over one cycle, endpoint excluded [rad].
    torque : callable
        ``torque(theta_rad, omega_rad_s)`` net driving torque [N m]
        (:func:`balancecam.dynamics.periodic_speed`'s convention).
    inertia_kg_m2 : float
        Rotating inertia at the crank [kg m²].
    omega_mean_rad_s : float
        Mean crank speed [rad/s].
    statistic : {"std", "fluctuation"}
        σ_ω, or the coefficient of speed fluctuation δ = (ω_max − ω_min)/ω̄
        (thesis Eq. 26).

    Returns
    -------
    float
        σ_ω [rad/s] or δ [-]; ``inf`` when the crank cannot pass the cycle (stall).
    """
    if statistic not in STATISTICS:
        raise ValueError(f"statistic must be one of {STATISTICS}, got {statistic!r}")
    sol = periodic_speed(theta_rad, torque, inertia_kg_m2, omega_mean_rad_s)
    if sol.stalled:
        return math.inf
    w = sol.omega_rad_s
    return float(np.std(w)) if statistic == "std" else float((w.max() - w.min()) / w.mean())


def small_fluctuation_inertia(std_rad_s, inertia_kg_m2, target_std_rad_s) -> float:
    """Added inertia that brings a speed std to a target, to first order in the fluctuation [kg m²].

    Parameters
    ----------
    std_rad_s : float
        Speed std with inertia ``inertia_kg_m2`` [rad/s].
    inertia_kg_m2 : float
        Present rotating inertia [kg m²].
    target_std_rad_s : float
        Wanted speed std [rad/s].

    Returns
    -------
    float
        ΔI = I (σ / σ_target − 1) [kg m²] (negative: inertia may be removed).

    Notes
    -----
    With ½ I ω² = E₀ + W(θ), ω = ω̄ + δω and δω ≪ ω̄: δω ≈ (W − W̄)/(I ω̄), so
    σ_ω = σ_W / (I ω̄) ∝ 1/I (Shigley 10th ed. §16-12: I = ΔE/(C_s ω̄²), the
    same statement for the peak-to-peak swing).
    """
    return float(inertia_kg_m2) * (float(std_rad_s) / float(target_std_rad_s) - 1.0)


def equivalent_inertia(theta_rad, torque, inertia_kg_m2, omega_mean_rad_s, target_std_rad_s, *,
                       statistic: str = "std", xtol_kg_m2: float = 1e-9) -> float:
    """Added crank inertia ΔI at which the periodic speed std equals ``target_std_rad_s`` [kg m²].

    Parameters
    ----------
    theta_rad, torque, omega_mean_rad_s
        As for :func:`speed_std` (the torque of the case the flywheel serves:
        the engine alone for the flywheel that replaces a mechanism).
    inertia_kg_m2 : float
        Rotating inertia before the change [kg m²].
    target_std_rad_s : float
        Speed std to reach [rad/s] (δ [-] with ``statistic="fluctuation"``).
    statistic : {"std", "fluctuation"}
        Which statistic of :func:`speed_std` is matched.
    xtol_kg_m2 : float
        Absolute tolerance of the root [kg m²].

    Returns
    -------
    float
        ΔI [kg m²]; negative when the target is above the present std (inertia
        may be removed), but never below −I/2.

    Notes
    -----
    σ_ω(I) from :func:`balancecam.dynamics.periodic_speed` falls monotonically
    with I; Brent's method on σ_ω(I + ΔI) − σ_target, bracketed by 0 and 1.5 ×
    the closed form (:func:`small_fluctuation_inertia`), widened by doubling
    until the sign changes.

    Raises
    ------
    ValueError
        The target is not reachable between −I/2 and 1000 × I of added inertia.
    """
    I0 = float(inertia_kg_m2)
    s0 = speed_std(theta_rad, torque, I0, omega_mean_rad_s, statistic)
    f = lambda dI: speed_std(theta_rad, torque, I0 + dI, omega_mean_rad_s, statistic) - target_std_rad_s  # noqa: E731
    if s0 == target_std_rad_s:
        return 0.0
    if s0 > target_std_rad_s:   # add inertia: f(0) > 0, widen the upper end until f < 0
        lo, hi = 0.0, 1.5 * small_fluctuation_inertia(s0, I0, target_std_rad_s) if math.isfinite(s0) else I0
        while f(hi) > 0:
            lo, hi = hi, 2.0 * hi
            if hi > 1e3 * I0:
                raise ValueError(f"speed std {target_std_rad_s:g} rad/s needs more than {1e3 * I0:g} kg m² of "
                                 f"added inertia (present std {s0:g} rad/s)")
    else:                       # remove inertia: f(0) < 0, down to at most half of it
        lo, hi = max(1.5 * small_fluctuation_inertia(s0, I0, target_std_rad_s), -0.5 * I0), 0.0
        if f(lo) < 0:
            raise ValueError(f"speed std {target_std_rad_s:g} rad/s is not reached by removing up to half of the "
                             f"{I0:g} kg m² (present std {s0:g} rad/s)")
    return float(brentq(f, lo, hi, xtol=xtol_kg_m2))


# ---------------------------------------------------------------------------
# a flywheel's mass, size and rim stress
# ---------------------------------------------------------------------------


def rim_mass(inertia_kg_m2, radius_m):
    """Mass of a thin rim of inertia I at radius r, m = I / r² [kg] (Shigley 10th ed. §16-12).

    Parameters
    ----------
    inertia_kg_m2 : float, array or casadi expression
        Polar inertia of the rim [kg m²].
    radius_m : float
        Mean rim radius [m].

    Notes
    -----
    I = m r² for all the mass at r: the lightest way to hold an inertia
    inside radius r (a real rim also needs a web and hub, not counted).
    """
    return inertia_kg_m2 / (radius_m * radius_m)


def disc_mass(inertia_kg_m2, radius_m):
    """Mass of a solid disc of inertia I and radius r, m = 2 I / r² [kg] (I = ½ m r²)."""
    return 2.0 * inertia_kg_m2 / (radius_m * radius_m)


def envelope_inertia(density_kg_m3, radius_m, width_m) -> float:
    """The largest inertia that fits in a cylinder of radius r and axial width w: a solid disc [kg m²].

    Notes
    -----
    I = ½ m r² with m = ρ π r² w, so I = ½ ρ π r⁴ w: no body inside the
    cylinder has more polar inertia than the full one.
    """
    return 0.5 * density_kg_m3 * math.pi * radius_m**4 * width_m


def rim_hoop_stress(density_kg_m3, radius_m, omega_rad_s):
    """Hoop stress of a thin rotating ring, σ_t = ρ r² ω² [Pa].

    Parameters
    ----------
    density_kg_m3 : float
        ρ [kg/m³].
    radius_m : float
        Ring radius r [m].
    omega_rad_s : float
        Angular speed ω [rad/s].

    Notes
    -----
    Shigley 10th ed. §3-15 (rotating rings): for a thin ring the radial
    stress vanishes and σ_t = ρ ω² r²; a solid disc's largest stress,
    (3 + ν)/8 ρ ω² r², is below it (0.41 ρ ω² r² for ν = 0.3).
    """
    return density_kg_m3 * radius_m * radius_m * omega_rad_s * omega_rad_s


def burst_radius(allowable_Pa, density_kg_m3, omega_rad_s) -> float:
    """The largest thin-rim radius whose hoop stress stays at the allowable at ω [m]: r = √(σ/ρ)/ω."""
    return math.sqrt(allowable_Pa / density_kg_m3) / omega_rad_s


# ---------------------------------------------------------------------------
# the mechanism's own parts
# ---------------------------------------------------------------------------


def gear_blank(module_m, teeth, face_width_m, bore_diameter_m, density_kg_m3=STEEL_DENSITY_KG_M3) -> dict:
    """Mass and polar inertia of a spur gear taken as a disc of its pitch diameter less a bore.

    Parameters
    ----------
    module_m : float
        Module m [m].
    teeth : int
        Tooth count z [-].
    face_width_m : float
        Face width F [m].
    bore_diameter_m : float
        Bore d_b [m] (0: none).
    density_kg_m3 : float
        ρ [kg/m³] (steel by default).

    Returns
    -------
    dict
        ``mass_kg``, ``inertia_kg_m2`` (about the axis), ``pitch_diameter_m`` = m z.

    Notes
    -----
    The teeth run from the root circle, 1.25 m inside the pitch circle, to the
    tip, 1 m outside it (full-depth teeth); about half of that 2.25 m annulus
    is tooth metal, 1.125 m of solid, against the 1.25 m of solid between
    root and pitch circle that the pitch disc counts. The difference is a few
    per cent of a 20-tooth gear's mass and less for more teeth.
    m = ρ F π (d² − d_b²)/4, I = m (d² + d_b²)/8.
    """
    d = module_m * teeth
    mass = density_kg_m3 * face_width_m * math.pi * (d * d - bore_diameter_m**2) / 4.0
    return {"mass_kg": mass, "inertia_kg_m2": mass * (d * d + bore_diameter_m**2) / 8.0, "pitch_diameter_m": d}


def shaft_mass(diameter_m, length_m, density_kg_m3=STEEL_DENSITY_KG_M3) -> float:
    """Mass of a solid round shaft, ρ π d² L / 4 [kg]."""
    return density_kg_m3 * math.pi * diameter_m**2 * length_m / 4.0


def cycles_per_second(omega_rad_s, gear_ratio):
    """Engine cycles per second at crank speed ω, ω / (2π g) [1/s] (g crank turns per cycle: 2 for a four-stroke)."""
    return omega_rad_s / (2.0 * math.pi * gear_ratio)


def friction_power(loss_J_per_cycle, omega_rad_s, gear_ratio):
    """Mean power of a loss per cycle at crank speed ω: loss × cycles per second [W]."""
    return loss_J_per_cycle * cycles_per_second(omega_rad_s, gear_ratio)


def with_added_inertia(cycle, added_kg_m2: float):
    """The engine cycle with ``added_kg_m2`` more (or less) rotating inertia at the crank (a flywheel change)."""
    if added_kg_m2 == 0.0:
        return cycle
    if cycle.inertia_kg_m2 + added_kg_m2 <= 0.0:
        raise ValueError(f"flywheel change {added_kg_m2:g} kg m² leaves no inertia ({cycle.inertia_kg_m2:g} kg m²)")
    return dataclasses.replace(cycle, inertia_kg_m2=cycle.inertia_kg_m2 + added_kg_m2)
