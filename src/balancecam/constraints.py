"""The design model: one set of quantities and one constraint registry for the NLP and the check.

Every limit a design must meet is one :class:`Constraint` of :data:`REGISTRY`:
a name, a unit, the problem key of its limit, a direction, and a value
function written with plain operators, so the same function evaluates the
NLP's CasADi symbols and the checking simulation's NumPy arrays. The NLP
(:mod:`balancecam.optimize.nlp`) builds its rows from the registry (with the
solver's back-off), the check (:func:`balancecam.design.evaluate`) reports
from it (value, limit, margin in engineering units), and the infeasibility
diagnosis names the same groups.

The quantities come from three functions shared by both sides:

* :func:`geometry_quantities` — the cam itself (lift on a grid): pressure
  angle, curvature, radii;
* :func:`state_quantities` — one operating state (a crank speed, constant or
  varying over the cycle): follower forces (thesis Eq. 102–105, 112–115),
  Hertz contact, roller load and spin, gear and key loads, guide reactions,
  shaking force, power through the gears;
* :func:`design_quantities` — the design's scalars: spring forces including
  surge, spring strengths, cam-plate mass properties.

Where a constraint
* ``"geometry"`` — pointwise on the cam's grid,
* ``"state"`` — pointwise at every constant-speed state of the speed range
  (the NLP holds them at both ends of the range: every load there is linear in
  speed², so it peaks at an end; the check samples the whole range),
* ``"operating"`` — pointwise at the operating points with their actual speed
  over the cycle (contact force and self-locking) *and* at the range states,
* ``"cycle"`` — one number per range state from an integral over the cycle
  (bearing life, guide PV),
* ``"design"`` — one number per design (spring, sizes, mass, friction budget).

References
----------
Cardoso, PhD thesis, Universidade da Beira Interior, 2026 (Eq. 102–115);
Cardoso et al., *Energies* 18(13) 3256 (2025). Norton, R. L., *Cam Design and
Manufacturing Handbook*, 2nd ed., Industrial Press, 2009, ch. 7–8. Budynas &
Nisbett, *Shigley's Mechanical Engineering Design*, 10th ed., McGraw-Hill,
2015, ch. 10 and 14. ISO 281:2007; ISO 76:2006; EN 13906-1:2013.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Callable

import casadi as ca
import numpy as np

from . import spring as sp
from ._backend import is_symbolic, ops, smooth_abs
from .cam import pitch_curvature, pitch_tangent
from .elements import bearings, contact, fatigue, gears, guides, hub, plate, rattle, rod, shaft, surge
from .elements.bearings import Roller
from .elements.contact import CamMaterial
from .elements.gears import GearMaterial
from .elements.guides import BushingMaterial
from .errors import UserError
from .mechanism import contact_forces, mechanism_torque

# Rolling-bearing steel of the roller's outer ring (100Cr6): SKF General Catalogue
# 10000 EN (2018), "Materials for rolling bearings": E = 208 GPa, ν = 0.3.
ROLLER_YOUNGS_MODULUS_PA = 208e9
ROLLER_POISSON = 0.3


@dataclasses.dataclass(frozen=True)
class Hardware:
    """The bought and cut parts around the cam, as numbers (from ``[mechanism]``).

    Attributes
    ----------
    cam_material : CamMaterial
        Plate material (allowable contact stress and key pressure, density, E, ν).
    plate_thickness_m : float
        Plate thickness t [m] (a design variable when stock options are given).
    thickness_options_m : tuple of float
        Stock thicknesses [m]; empty = fixed.
    hub_length_m : float
        Key length in the hub [m] (0 = the plate thickness).
    bore_diameter_m, keyway_width_m, keyway_depth_m : float
        Shaft bore and hub keyway (DIN 6885 t₂) [m].
    roller : Roller
        The follower roller's bearing (catalogue row).
    gear_module_m, crank_teeth, cam_teeth, face_width_m, gear_pressure_angle_rad :
        The gear pair [m, -, -, m, rad].
    gear_material : GearMaterial
    gear_manufacture : str
        Velocity-factor method (Shigley Eq. 14-4).
    rod_diameter_m, support_a_length_m, support_b_length_m : float
        Follower rod and bush lengths [m].
    support_a_material, support_b_material : BushingMaterial
    spring_damping_ratio : float
        Coil damping ratio for the surge check [-].
    plate_chamfer_m : float
        Edge break on each edge of the running surface [m].
    key_form : str
        DIN 6885 end form of the key (``"A"``, ``"B"``, ``"C"``).
    key_bearing_height_m : float
        Load-bearing flank height of the key in the hub, h − t₁ − s [m]
        (:func:`balancecam.elements.hub.key_bearing_height` of the DIN 6885-1
        key for the bore).
    contact_life_curve : str
        Key of :data:`balancecam.elements.contact.CONTACT_LIFE_CURVES`.
    rod_material : str
        Key of :data:`balancecam.elements.rod.ROD_MATERIALS`.
    rod_notch_factor : float
        K_f of the rod at bush A [-].
    shaft_span_m, shaft_cam_position_m : float
        Camshaft bearing span l and the cam's station a (a > l: overhung) [m].
    shaft_bearing : balancecam.elements.bearings.ShaftBearing or None
        The camshaft's bearings (None: no camshaft checks).
    shaft_diameter_m : float
        Shaft diameter at the cam [m].
    shaft_material : str
        Key of :data:`balancecam.elements.rod.ROD_MATERIALS`.
    shaft_keyseat : balancecam.elements.shaft.NotchFactor or None
        K_t and K_ts of the keyseat under the cam.
    backlash_m : float
        Circumferential backlash of the gear pair [m].
    anti_backlash_torque_Nm : float
        Spring torque of a split cam gear [N m] (0: plain gears).
    lubrication : str
        Key of :data:`balancecam.elements.rattle.GEAR_LUBRICATION`.
    crank_side_inertia_kg_m2, cam_side_inertia_kg_m2 : float
        Gears and shafts turning with the crank and with the cam, about their own axes [kg m²].
    hub_joint_capacity_Nm : float
        Friction torque of the screwed plate-to-hub joint at the smallest preload [N m] (0: no such joint).
    hub_holes, hub_dowels : balancecam.elements.hub.HoleCircle or None
        The hub screws' clearance holes and the dowels' reamed holes in the plate.
    dowel_capacity_Nm : float
        Torque the dowels carry to their minimum shear load, n r F_s [N m] (0: no dowels).
    guide_heat_conductance_W_K : float
        h A of the guide block to the ambient [W/K] (0: not declared).
    ambient_temperature_C : float
        Ambient temperature of the guide block [°C].
    """

    cam_material: CamMaterial
    plate_thickness_m: float
    thickness_options_m: tuple
    hub_length_m: float
    bore_diameter_m: float
    keyway_width_m: float
    keyway_depth_m: float
    roller: Roller
    gear_module_m: float
    crank_teeth: int
    cam_teeth: int
    face_width_m: float
    gear_pressure_angle_rad: float
    gear_material: GearMaterial
    gear_manufacture: str
    rod_diameter_m: float
    support_a_length_m: float
    support_b_length_m: float
    support_a_material: BushingMaterial
    support_b_material: BushingMaterial
    spring_damping_ratio: float
    plate_chamfer_m: float = 0.0
    key_form: str = "A"
    key_bearing_height_m: float = math.nan
    contact_life_curve: str = "agma_2001_lower"
    rod_material: str = "c45_chromed"
    rod_notch_factor: float = 1.0
    shaft_span_m: float = 0.045
    shaft_cam_position_m: float = 0.0225
    shaft_bearing: object = None
    shaft_diameter_m: float = 0.017
    shaft_material: str = "c45n_ground"
    shaft_keyseat: object = None
    backlash_m: float = 0.0001
    anti_backlash_torque_Nm: float = 0.0
    lubrication: str = "oil_bath"
    crank_side_inertia_kg_m2: float = 0.0
    cam_side_inertia_kg_m2: float = 0.0
    guide_heat_conductance_W_K: float = 0.0
    ambient_temperature_C: float = 40.0
    hub_joint_capacity_Nm: float = 0.0
    hub_holes: object = None
    hub_dowels: object = None
    dowel_capacity_Nm: float = 0.0
    material_reliability: float = 0.5

    @property
    def hole_circles(self) -> list:
        """The plate's hole circles around the bore: the screws', then the dowels' (those declared)."""
        return [c for c in (self.hub_holes, self.hub_dowels) if c is not None]

    @property
    def hub_hole_radius_m(self) -> float:
        """How far out the hub screws' and dowels' holes cut, r_c + d_h/2 (0 without either) [m]."""
        return max((c.outer_radius_m for c in self.hole_circles), default=0.0)

    def hub_hole_cuts_m(self, keyway_angle_rad: float = 0.0) -> list:
        """The screw and dowel holes as (x, y, d_h) in the cam frame [m]
        (:meth:`balancecam.elements.hub.HoleCircle.cuts_m`; none without them)."""
        return [cut for c in self.hole_circles for cut in c.cuts_m(keyway_angle_rad)]

    @property
    def hub_radius_m(self) -> float:
        """Outermost radius the plate's hub cuts away: the keyway's bottom, or the hub screws' clearance holes
        (circle radius + d_h/2, ISO 273 medium), whichever is further out [m]; min_hub_web_m holds the cam
        surface min_web_m beyond it."""
        return max(0.5 * self.bore_diameter_m + self.keyway_depth_m, self.hub_hole_radius_m)

    @property
    def guide_temperature_limit_C(self) -> float:
        """The lower continuous temperature limit of the two bush materials [°C]."""
        return min(self.support_a_material.max_temperature_C, self.support_b_material.max_temperature_C)

    @property
    def mesh_stiffness_N_m(self) -> float:
        """Mean mesh stiffness of the pair, ISO 6336-1 method B c_γα × face width [N/m]."""
        cr = rattle.transverse_contact_ratio(self.crank_teeth, self.cam_teeth, self.gear_module_m,
                                             self.gear_pressure_angle_rad)
        c1 = rattle.single_pair_stiffness(self.crank_teeth, self.cam_teeth, pressure_angle_rad=self.gear_pressure_angle_rad,
                                          youngs_modulus_Pa=self.gear_material.youngs_modulus_Pa)
        return float(rattle.mesh_stiffness(c1, self.face_width_m, cr))

    @property
    def shaft_reaction_factor(self) -> float:
        """The larger camshaft bearing reaction per newton on the cam [-] (Shigley Table A-9-6, A-9-10)."""
        r0, rl = shaft.support_reactions(1.0, self.shaft_span_m, self.shaft_cam_position_m)
        return max(abs(r0), abs(rl))

    @property
    def shaft_moment_factor(self) -> float:
        """The camshaft's largest bending moment per newton on the cam [m] (a b / l straddle, c overhung)."""
        return float(shaft.max_bending_moment(1.0, self.shaft_span_m, self.shaft_cam_position_m)[0])

    @property
    def crank_pitch_radius_m(self) -> float:
        return 0.5 * self.gear_module_m * self.crank_teeth

    @property
    def contact_modulus_Pa(self) -> float:
        m = self.cam_material
        return float(contact.effective_modulus(m.youngs_modulus_Pa, m.poisson, ROLLER_YOUNGS_MODULUS_PA, ROLLER_POISSON))

    @property
    def form_factor(self) -> float:
        """Lewis Y of the weaker gear (fewer teeth) [-]."""
        return float(gears.lewis_form_factor(min(self.crank_teeth, self.cam_teeth)))

    @property
    def gear_elastic_coefficient(self) -> float:
        m = self.gear_material
        return float(gears.elastic_coefficient(m.youngs_modulus_Pa, m.poisson, m.youngs_modulus_Pa, m.poisson))

    @property
    def gear_geometry_factor(self) -> float:
        return float(gears.contact_geometry_factor(self.gear_pressure_angle_rad, self.cam_teeth / self.crank_teeth))

    def key_length(self, plate_thickness_m):
        return self.hub_length_m if self.hub_length_m > 0 else plate_thickness_m

    def key_bearing_length(self, plate_thickness_m):
        """Load-bearing key length l_t [m]: the key as long as its hub, less its round ends (DIN 6892)."""
        return hub.key_bearing_length(self.key_length(plate_thickness_m), self.keyway_width_m, self.key_form)

    def contact_length(self, plate_thickness_m):
        """Straight contact line roller/cam, min(B − 2 r_s, t − 2 c) [m] (smooth where t is a variable)."""
        eps = 1e-4 if is_symbolic(plate_thickness_m) else None
        return bearings.effective_track_width(self.roller, plate_thickness_m, self.plate_chamfer_m, smoothing_m=eps)

    @property
    def rod_endurance_limit_Pa(self) -> float:
        """Endurance limit S_e of the rod in non-rotating bending at :attr:`material_reliability` [Pa]
        (Shigley Eq. 6-18, Marin factors)."""
        return rod.rod_endurance_limit(self.rod_material, self.rod_diameter_m, reliability=self.material_reliability)

    def contact_allowable_Pa(self, omega_rad_s, design_life_h):
        """Contact allowable S_c Z_N(N)/Z_N(N_ref) at the cycles of ``design_life_h`` at crank speed ω [Pa].

        N = (ω_cam / 2π) 3600 L_h (:func:`balancecam.elements.contact.contact_cycles`); the records pass
        the top speed of the range (the whole life spent there, the most cycles: the conservative
        reading, and one allowable for every state, so the NLP's two range ends still bound the check's
        states). The factor is 1 at or below the allowable's own basis (``design_life_h`` 0: none).
        """
        m = self.cam_material
        if design_life_h <= 0:
            return m.allowable_contact_Pa
        w_cam = float(np.max(np.abs(omega_rad_s))) * self.crank_teeth / self.cam_teeth
        cycles = max(contact.contact_cycles(w_cam, design_life_h), 1.0)
        return m.allowable_contact_Pa * contact.contact_life_factor(cycles, self.contact_life_curve, m.contact_cycles)


@dataclasses.dataclass(frozen=True, kw_only=True)
class FollowerTrain:
    """The follower train around the cam, as both the NLP's envelope and the check's mechanism carry it (SI).

    :class:`balancecam.optimize.nlp.Envelope` (what the NLP holds fixed) and
    :class:`balancecam.design.Mechanism` (one built mechanism) extend it;
    :func:`state_quantities` reads its fields.

    Attributes
    ----------
    roller_radius_m, offset_m : float
        Roller radius R_r and follower offset e [m] (``mechanism.cam``).
    phase_rad : float
        Cam angle at the crank's 0° [rad] (``mechanism.cam.phase_deg``).
    gear_ratio : float
        Crank turns per cam turn [-].
    follower_mass_kg : float
        Moving follower mass without the spring [kg] (``mechanism.follower.mass_kg``, or its parts:
        :func:`balancecam.design.follower_mass_of`).
    guide_spacing_m, guide_overhang_m : float
        Support spacing b and roller overhang a0 at zero lift [m] (thesis Fig. 85).
    mu_bushing, mu_guide : float
        Friction coefficients μ_A, μ_B of the supports [-] (Eq. 112–115).
    added_inertia_kg_m2 : float
        Gears and shafts referred to the crank [kg m²] (the plate's own inertia follows the lift).
    hardware : Hardware
        Roller bearing, plate, hub, gears, guide bushes, camshaft.
    peened : bool
        Shot-peened spring (fatigue data).
    max_harmonic : int
        The lift's band limit H (0 = not band-limited) [-].
    follower_end_coils : float
        Spring coils riding on the moving seat beyond the active ones, whose mass follows d and D
        (``mechanism.follower.parts.moving_end_coils`` with ``mass_from = "parts"``, else 0) [-].
    """

    roller_radius_m: float
    offset_m: float
    phase_rad: float
    gear_ratio: float
    follower_mass_kg: float
    guide_spacing_m: float
    guide_overhang_m: float
    mu_bushing: float
    mu_guide: float
    added_inertia_kg_m2: float
    hardware: Hardware | None = None
    peened: bool = False
    max_harmonic: int = 0
    follower_end_coils: float = 0.0


def hardware_from_config(mech_cfg, gear_ratio: float, *, plate_thickness_m: float | None = None,
                         material_reliability: float = 0.5) -> Hardware:
    """:class:`Hardware` from a ``[mechanism]`` section; the gear teeth must give ``gear_ratio``;
    ``material_reliability`` is ``design.constraints.material_reliability``."""
    c, f, gcfg = mech_cfg.cam, mech_cfg.follower, mech_cfg.gears
    if abs(gcfg.cam_teeth / gcfg.crank_teeth - gear_ratio) > 1e-9:
        raise UserError(f"mechanism.gears.cam_teeth: {gcfg.cam_teeth} / crank_teeth {gcfg.crank_teeth} = "
                        f"{gcfg.cam_teeth / gcfg.crank_teeth:g} must equal the engine cycle's gear ratio {gear_ratio:g}")
    return Hardware(
        cam_material=contact.get_cam_material(c.material),
        plate_thickness_m=float(plate_thickness_m if plate_thickness_m is not None else c.thickness_m),
        thickness_options_m=tuple(sorted(c.thickness_options_m)), hub_length_m=c.hub_length_m,
        bore_diameter_m=c.bore_diameter_m, keyway_width_m=c.keyway_width_m, keyway_depth_m=c.keyway_depth_m,
        roller=bearings.get_roller(mech_cfg.roller.bearing), gear_module_m=gcfg.module_m,
        crank_teeth=gcfg.crank_teeth, cam_teeth=gcfg.cam_teeth, face_width_m=gcfg.face_width_m,
        gear_pressure_angle_rad=math.radians(gcfg.pressure_angle_deg),
        gear_material=gears.get_gear_material(gcfg.material), gear_manufacture=gcfg.manufacture,
        rod_diameter_m=f.rod_diameter_m, support_a_length_m=f.support_a_length_m,
        support_b_length_m=f.support_b_length_m,
        support_a_material=guides.get_bushing_material(f.support_a_material),
        support_b_material=guides.get_bushing_material(f.support_b_material),
        spring_damping_ratio=mech_cfg.spring.damping_ratio, plate_chamfer_m=c.plate_chamfer_m, key_form=c.key_form,
        key_bearing_height_m=_key_bearing_height(c.bore_diameter_m),
        contact_life_curve=c.contact_life_curve, rod_material=f.rod_material, rod_notch_factor=f.rod_notch_factor,
        backlash_m=gcfg.backlash_m, anti_backlash_torque_Nm=gcfg.anti_backlash_torque_Nm, lubrication=gcfg.lubrication,
        crank_side_inertia_kg_m2=mech_cfg.inertia.crank_side_kg_m2, cam_side_inertia_kg_m2=mech_cfg.inertia.cam_side_kg_m2,
        guide_heat_conductance_W_K=f.guide_heat_conductance_W_K, ambient_temperature_C=f.ambient_temperature_C,
        hub_joint_capacity_Nm=_hub_joint_capacity(c),
        hub_holes=(hub.hole_circle(c.hub_screw_thread, c.hub_screws, c.hub_screw_circle_radius_m)
                   if c.hub_screws else None),
        hub_dowels=c.dowel_holes(), dowel_capacity_Nm=_dowel_capacity(c.dowel_holes()),
        material_reliability=float(material_reliability),
        **_camshaft(mech_cfg.camshaft, c.bore_diameter_m))


def _camshaft(cfg, bore_diameter_m) -> dict:
    """The camshaft fields of :class:`Hardware` from ``[mechanism.camshaft]``."""
    l = cfg.span_m
    if cfg.layout == "overhung":
        a = shaft.overhung_position(l, cfg.cam_position_m)
    else:
        a = cfg.cam_position_m or 0.5 * l
    return dict(shaft_span_m=l, shaft_cam_position_m=a, shaft_bearing=bearings.get_shaft_bearing(cfg.bearing),
                shaft_diameter_m=cfg.diameter_m or bore_diameter_m, shaft_material=cfg.material,
                shaft_keyseat=shaft.get_notch_factor(cfg.keyseat))


def _dowel_capacity(dowels) -> float:
    """Torque the declared dowels carry to their minimum shear load [N m] (0 without dowels)."""
    if dowels is None:
        return 0.0
    return float(hub.dowel_torque_capacity(dowels.count, dowels.circle_radius_m,
                                           hub.get_dowel(dowels.diameter_m).single_shear_N))


def _hub_joint_capacity(cam_cfg) -> float:
    """Friction torque of the declared plate-to-hub screws at the smallest preload [N m] (VDI 2230)."""
    if cam_cfg.hub_screws == 0:
        return 0.0
    f_min = hub.minimum_preload(hub.assembly_preload(cam_cfg.hub_screw_thread, cam_cfg.hub_screw_class),
                                cam_cfg.hub_tightening)
    return float(hub.friction_torque_capacity(f_min, cam_cfg.hub_screws, cam_cfg.hub_screw_circle_radius_m,
                                              cam_cfg.hub_joint_friction))


def _key_bearing_height(bore_diameter_m):
    try:
        return hub.key_bearing_height(hub.key_for_shaft(bore_diameter_m))
    except UserError as exc:
        raise UserError(f"mechanism.cam.bore_diameter_m: {exc}") from None


# ---------------------------------------------------------------------------
# quantities (NumPy or CasADi)
# ---------------------------------------------------------------------------


def geometry_quantities(s, s_phi, s_phi2, *, base_radius_m, roller_radius_m, offset_m):
    """The cam's own geometry at the lift samples (pitch curve, pressure angle, curvature).

    Parameters
    ----------
    s, s_phi, s_phi2 : array_like or casadi
        Lift [m] and its cam-angle derivatives [m/rad, m/rad²].
    base_radius_m, roller_radius_m, offset_m : float or casadi
        R0, roller radius, follower offset [m].

    Returns
    -------
    dict
        ``lever_m`` (√(R0² − e²) + s), ``tan_psi``, ``pitch_curvature_1_per_m``
        κ_p (Norton Eq. 7.9 in polar form, :func:`balancecam.cam.pitch_curvature`),
        ``pitch_radius_m`` r and ``pitch_radius_slope_m_per_rad`` r′ of a radial
        follower's pitch curve (offset followers: distance along the axis).
    """
    along, lever = pitch_tangent(s, s_phi, base_radius_m, offset_m)
    kp = pitch_curvature(s, s_phi, s_phi2, base_radius_m, offset_m)
    return {"s": s, "s_phi": s_phi, "s_phi2": s_phi2, "lever_m": lever, "tan_psi": along / lever,
            "pitch_curvature_1_per_m": kp, "pitch_radius_m": lever, "pitch_radius_slope_m_per_rad": s_phi,
            "roller_radius_m": roller_radius_m, "offset_m": offset_m}


#: Cam-angle samples of the check's geometry rows: every 0.1° of the cam (as cam.profile_check samples it).
CAM_SAMPLES = 3600


def lift_geometry_quantities(lift, *, base_radius_m, roller_radius_m, offset_m, samples: int = CAM_SAMPLES) -> dict:
    """:func:`geometry_quantities` of a lift law on ``samples`` even cam angles over one turn (NumPy): the fine
    grid the check's (and the cam calculator's) geometry rows are evaluated on.

    Parameters
    ----------
    lift : callable
        ``lift(phi) -> (s, s', s'', ...)`` [m, m/rad, m/rad²].
    base_radius_m, roller_radius_m, offset_m : float
        R0, roller radius, follower offset [m].
    samples : int
        Cam angles φ_i = 2π i / samples.
    """
    phi = 2 * math.pi * np.arange(samples) / samples
    return geometry_quantities(*(np.asarray(v, dtype=float) for v in lift(phi)[:3]), base_radius_m=base_radius_m,
                               roller_radius_m=roller_radius_m, offset_m=offset_m)


def contact_pressure(q: dict):
    """Peak Hertz pressure roller/cam [Pa] from :func:`state_quantities`' ``contact_pressure_pow`` (NumPy)."""
    return np.maximum(q["contact_pressure_pow"], 0.0) ** (1.0 / q["contact_pressure_exponent"])


def contact_ellipse_ratio(q: dict):
    """A crowned roller's contact-ellipse length over the running surface, 2a/L [-] (NumPy)."""
    d3 = np.maximum(np.asarray(q["contact_ellipse_length_cubed_m3"], dtype=float), 0.0)
    return np.cbrt(d3) / q["contact_length_m"]


def state_quantities(geo: dict, omega, *, params, hw: Hardware, rate_N_per_m, preload_N, mass_kg,
                     base_radius_m, spring_mass_kg, plate_thickness_m, unbalance_kg_m=0.0, friction=True,
                     coil_end_excess_N=0.0, coil_end_bound_N=0.0):
    """Every load of the follower train at one operating state, pointwise over the cycle.

    Parameters
    ----------
    geo : dict
        :func:`geometry_quantities` at the state's cam angles.
    omega : float, array_like or casadi
        Crank speed at each sample [rad/s] (a number for the constant-speed
        states of the speed range).
    params : FollowerTrain
        Gear ratio, offset, guide geometry and friction (an Envelope or a Mechanism).
    hw : Hardware
    rate_N_per_m, preload_N, mass_kg, base_radius_m : float or casadi
        Spring rate, preload, effective follower mass (follower + spring/3), R0.
    spring_mass_kg : float or casadi
        Active spring mass [kg] (half of it moves with the follower's momentum).
    plate_thickness_m : float or casadi
        Plate thickness t [m].
    unbalance_kg_m : float or casadi
        Plate unbalance m·e [kg m].
    friction : bool
        Guide friction on (Eq. 112–115) or off.
    coil_end_excess_N : float, array_like
        The coil's force on the follower from its wave equation less the
        lumped P + k s + (m_s/3) s̈, at each sample [N]
        (:func:`balancecam.elements.surge.driven_end_excess`; the check).
    coil_end_bound_N : float or casadi
        A bound on |that excess| over the cycle [N] (:func:`coil_end_excess_bound`;
        the NLP, which holds the contact rows at both signs of it).

    Returns
    -------
    dict
        The forces of :func:`balancecam.mechanism.follower_forces`, and
        ``torque_Nm`` (mechanism torque on the crank, Eq. 102–104 by virtual
        work), ``cam_torque_Nm`` (g·T, energy across the gears),
        ``contact_pressure_pow`` (Hertz p_max to ``contact_pressure_exponent``: 2 for the line contact of
        Johnson Eq. 4.45, 3 for a crowned roller's ellipse, :func:`contact_pressure`; the line contact with
        1/R′ = 1/ρ_s + 1/R_r, :func:`balancecam.elements.contact.relative_radius`),
        ``contact_length_m`` (the straight line min(B − 2 r_s, t − 2 c),
        :meth:`Hardware.contact_length`), ``contact_axial_low_N`` and
        ``contact_normal_high_N`` (the cam–follower contact force along the
        follower and normal to the cam with the coil's wave equation, less and
        plus ``coil_end_bound_N``: the check's exact force where the bound is 0),
        ``roller_speed_rad_s`` (spin relative to the axle),
        ``gear_force_N`` (tangential W_t = T / r_crank), ``gear_velocity_factor``,
        ``gear_bending_Pa`` (signed Lewis stress, Shigley Eq. 14-8),
        ``gear_contact_sq_Pa2`` (signed σ_c², Shigley Eq. 14-14),
        ``key_pressure_Pa`` (signed 2T_cam/(d h_t l_t) on the key's
        load-bearing height and length, DIN 6892), ``support_a_N``,
        ``support_b_N`` (Eq. 112–113), ``sliding_speed_m_s`` ṡ,
        ``shaking_force_N`` (axial follower-train inertia, signed) and
        ``gear_power_W`` (T ω, signed).
    """
    g = params.gear_ratio
    s, s_phi, s_phi2 = geo["s"], geo["s_phi"], geo["s_phi2"]
    s_t, s_tt = s_phi / g, s_phi2 / (g * g)
    mu_a, mu_b = (params.mu_bushing, params.mu_guide) if friction else (0.0, 0.0)
    torque, f = mechanism_torque(s, s_t, s_tt, omega, rate_N_per_m=rate_N_per_m, preload_N=preload_N,
                                 mass_kg=mass_kg, base_radius_m=base_radius_m, gear_ratio=g, offset_m=params.offset_m,
                                 guide_spacing_m=params.guide_spacing_m, guide_overhang_m=params.guide_overhang_m,
                                 mu_bushing=mu_a, mu_guide=mu_b)
    q = dict(geo)
    q.update(f)   # the forces, conservative_torque_Nm and friction_torque_Nm
    q["torque_Nm"] = torque
    q["cam_torque_Nm"] = g * torque
    q["omega_rad_s"] = omega
    omega_cam = omega / g
    _contact_loads(q, f, geo, omega_cam, hw, plate_thickness_m, coil_end_excess_N, coil_end_bound_N)
    Wt = _mesh_loads(q, torque, omega, g, hw, plate_thickness_m, mu_a, mu_b)
    ra, rb = guides.support_reactions(f["side_N"], params.guide_overhang_m - s, params.guide_spacing_m)
    q["support_a_N"], q["support_b_N"] = ra, rb
    # the roller's side force bends the rod over its overhang beyond bush A (a = a0 − s)
    q["rod_moment_Nm"] = rod.rod_bending_moment(f["side_N"], params.guide_overhang_m - s)
    # the camshaft carries the roller's load and the mesh force W_t / cos α at the cam, their magnitudes added
    # (their directions depend on where the follower and the crank sit around the cam: the worst case)
    q["shaft_load_N"] = q["contact_normal_high_N"] + smooth_abs(Wt, 1e-3) / math.cos(hw.gear_pressure_angle_rad)
    q["shaft_moment_Nm"] = q["shaft_load_N"] * hw.shaft_moment_factor
    q["sliding_speed_m_s"] = omega * s_t
    # the frame feels the follower and end coils whole and the active coils' centre of mass at half the lift:
    # (m_eff − m_s/3 + m_s/2), m_eff = follower + end coils + m_s/3 (mechanism.follower_effective_mass)
    q["shaking_force_N"] = (mass_kg + spring_mass_kg / 6.0) * omega * omega * s_tt
    q["unbalance_force_N"] = plate.unbalance_force(unbalance_kg_m, omega_cam)
    q["gear_power_W"] = torque * omega
    return q


def _contact_loads(q: dict, f: dict, geo: dict, omega_cam, hw: Hardware, plate_thickness_m, coil_end_excess_N,
                   coil_end_bound_N) -> None:
    """Add the cam–roller contact's rows to the state quantities ``q`` (see :func:`state_quantities`).

    The contact length, the contact force along the follower and normal to the cam with the coil's wave
    equation (less and plus ``coil_end_bound_N``), the Hertz pressure to its exponent (a line contact, or a
    crowned roller's ellipse) and the roller's spin at the cam speed ``omega_cam`` [rad/s].
    """
    kp = geo["pitch_curvature_1_per_m"]
    R_r = geo["roller_radius_m"]
    L = hw.contact_length(plate_thickness_m)
    q["contact_length_m"] = L
    # the contact force with the coil's own dynamics: F_ax = (F_s + m s̈ + ΔF) / (1 − κ tan ψ), N = F_ax sec ψ
    pushed = f["spring_N"] + f["inertia_N"] + coil_end_excess_N
    den = f["friction_denominator"]
    q["contact_pushed_low_N"] = pushed - coil_end_bound_N
    q["contact_axial_low_N"] = contact_forces(q["contact_pushed_low_N"], den, f["tan_psi"])[0]
    q["contact_normal_high_N"] = contact_forces(pushed + coil_end_bound_N, den, f["tan_psi"])[1]
    if hw.roller.crowned:
        # a crowned track roller touches in an ellipse: p_max³ ∝ N (contact.hertz_point_pressure_cubed)
        q["contact_pressure_exponent"] = 3
        q["contact_pressure_pow"] = contact.hertz_point_pressure_cubed(
            q["contact_normal_high_N"], kp, R_r, hw.roller.crown_radius_m, hw.contact_modulus_Pa)
        q["contact_ellipse_length_cubed_m3"] = contact.contact_ellipse_length_cubed(
            q["contact_normal_high_N"], kp, R_r, hw.roller.crown_radius_m, hw.contact_modulus_Pa)
    else:
        # a cylindrical ring on the flat track: p_max² = N E* / (π L R′) (Johnson Eq. 4.45), signed with N
        q["contact_pressure_exponent"] = 2
        q["contact_pressure_pow"] = contact.hertz_line_pressure_squared(q["contact_normal_high_N"], kp, R_r, L,
                                                                        hw.contact_modulus_Pa)
    q["roller_speed_rad_s"] = bearings.roller_spin_speed(omega_cam, geo["pitch_radius_m"],
                                                         geo["pitch_radius_slope_m_per_rad"], R_r)


def _mesh_loads(q: dict, torque, omega, g, hw: Hardware, plate_thickness_m, mu_a, mu_b):
    """Add the gear mesh's and the hub's rows to ``q`` (see :func:`state_quantities`); the mesh force W_t [N].

    From the mechanism's torque on the crank ``torque`` [N m] at crank speed ``omega`` [rad/s] and gear
    ratio ``g``: the pitch-line speed, W_t (with a split gear's spring torque), the velocity factor, the
    Lewis and contact stresses, the key's pressure and the dowels' bearing pressure. ``mu_a``, ``mu_b``
    (the guides' friction coefficients in force) are recorded here, in the rows' order.
    """
    r_gear = hw.crank_pitch_radius_m
    Wt = torque / r_gear
    if hw.anti_backlash_torque_Nm > 0:
        # a split gear: its spring holds the loose half on the opposite flank, the keyed half's driving flank
        # carries the drive and the spring's torque, T_cam + T_s on the cam's pitch radius (as magnitudes)
        Wt = smooth_abs(Wt, 1e-3) + hw.anti_backlash_torque_Nm / (r_gear * g)
    q["pitch_line_speed_m_s"] = gears.pitch_line_velocity(2.0 * r_gear, omega)
    q["mu_bushing"], q["mu_guide"] = mu_a, mu_b
    Kv = gears.velocity_factor(q["pitch_line_speed_m_s"], hw.gear_manufacture)
    q["gear_force_N"] = Wt
    q["gear_velocity_factor"] = Kv
    q["gear_bending_Pa"] = gears.lewis_bending_stress(Wt, hw.gear_module_m, hw.face_width_m, hw.form_factor, Kv)
    # σ_c² signed with W_t (the teeth's loaded flank changes with the sign)
    q["gear_contact_sq_Pa2"] = gears.contact_stress_squared(Wt, 2.0 * r_gear, hw.face_width_m, hw.gear_geometry_factor,
                                                            hw.gear_elastic_coefficient, Kv)
    q["key_pressure_Pa"] = hub.key_pressure(g * torque, hw.bore_diameter_m, hw.key_bearing_height_m,
                                            hw.key_bearing_length(plate_thickness_m))
    if hw.hub_dowels is not None:
        q["dowel_bearing_Pa"] = hub.dowel_bearing_pressure(g * torque, hw.hub_dowels.count,
                                                           hw.hub_dowels.circle_radius_m, hw.hub_dowels.diameter_m,
                                                           plate_thickness_m)
    return Wt


def _smooth_min(a, b, eps):
    """min(a, b) from below (never above either), smooth; exact for numbers."""
    if not is_symbolic(a, b):
        return min(float(a), float(b))
    d = a - b
    return 0.5 * (a + b - ops(d).sqrt(d * d + eps * eps))


def design_quantities(*, d, D, Na, L0, preload_N, rate_N_per_m, lift_min_m, lift_max_m, force_min_N, force_max_N,
                      material, ends, end_condition, peened, lim, nominal_wire_m, top_harmonic_Hz, hw: Hardware,
                      dynamic_coil_gaps: bool = True, **extra):
    """The design's scalar quantities: spring forces, stresses, sizes (NumPy or CasADi).

    Parameters
    ----------
    d, D, Na, L0 : float or casadi
        Wire and mean diameter [m], active coils [-], free length [m].
    preload_N, rate_N_per_m : float or casadi
        Force at zero lift [N], rate [N/m].
    lift_min_m, lift_max_m : float or casadi
        Lift range [m].
    force_min_N, force_max_N : float or casadi
        Extremes of the coil force over the cycle and the speed range,
        surge included [N] (the NLP passes P + k s ∓ its surge bound, the check
        the wave-equation solution).
    material, ends, end_condition, peened : str or SpringMaterial, str, str, bool
        Spring material (key or data), end type, end condition for buckling, shot-peened.
    lim : ConstraintsConfig
    nominal_wire_m : float
        Wire diameter that picks the strength band of multi-band materials [m].
    top_harmonic_Hz : float
        Frequency of the lift's highest harmonic at the top speed [Hz].
    hw : Hardware
        The mechanism's hardware (``None`` for a spring alone: the spring rows do not read it).
    dynamic_coil_gaps : bool
        The EN 13906-1 minimum sum of coil gaps for dynamic loading (1.5 × the
        static one); the mechanism's spring is always dynamically loaded, the
        ``spring`` calculator may be given one static load.
    **extra
        Sizes passed through to the records (``outer_radius_m``,
        ``base_circle_radius_m``, ``hub_radius_m``, ``guide_overhang_m``,
        ``friction_loss_J``, ``lift_at_crank_zero_m``, ``spring_mass_kg`` ...).
    """
    mat = sp.get_material(material)
    strengths = sp.material_strengths(d, mat, nominal_diameter_m=nominal_wire_m)
    y_max = preload_N / rate_N_per_m + lift_max_m
    Ls = sp.solid_length(d, Na, ends)
    alpha = sp.end_condition_constant(end_condition)
    q = dict(extra)
    q.update(hw=hw, d=d, D=D, Na=Na, L0=L0, ends=ends, stress_correction=lim.stress_correction,
             spring_max_force_N=force_max_N, spring_min_force_N=force_min_N,
             solid_force_N=rate_N_per_m * (L0 - Ls), max_deflection_m=y_max, lift_max_m=lift_max_m,
             lift_min_m=lift_min_m, torsional_yield_Pa=strengths["torsional_yield_Pa"],
             shear_ultimate_Pa=strengths["shear_ultimate_Pa"], top_harmonic_Hz=top_harmonic_Hz,
             surge_frequency_Hz=sp.surge_frequency(d, D, Na, mat.shear_modulus_Pa, mat.density_kg_m3),
             coil_gap_sum_m=L0 - y_max - Ls,
             min_coil_gap_sum_m=surge.en13906_min_coil_gap_sum(D, d, Na, dynamic=dynamic_coil_gaps),
             buckling_margin_args=(y_max, L0, D, mat.youngs_modulus_Pa, mat.shear_modulus_Pa, alpha),
             fatigue_margin_args=(
                 force_min_N, force_max_N, d, D, strengths["shear_ultimate_Pa"], lim.fatigue_criterion,
                 peened, lim.stress_correction))
    tau_a, tau_m = sp.stress_amplitude_mean(force_min_N, force_max_N, d, D, lim.stress_correction)
    q["fatigue_safety_factor"] = sp.fatigue_safety_factor(tau_a, tau_m, strengths["shear_ultimate_Pa"],
                                                          lim.fatigue_criterion, peened)
    q["clash_allowance"] = (L0 - Ls) / y_max - 1.0
    if not is_symbolic(d, D, L0, y_max):
        y_cr = float(sp.critical_deflection(L0, D, mat.youngs_modulus_Pa, mat.shear_modulus_Pa, alpha))
        q["critical_deflection_m"] = y_cr
        q["buckling_safety"] = y_cr / y_max if (math.isfinite(y_cr) and y_max > 0) else math.inf
    return q


def _buckling_rows(q, L):
    g_reach, g_buckle = sp.buckling_margins(*q["buckling_margin_args"], L)
    return _cat(10.0 * g_reach, 10.0 * g_buckle)


def _fatigue_rows(q, L):
    fmin, fmax, d, D, ssu, crit, peened, corr = q["fatigue_margin_args"]
    return 10.0 * sp.fatigue_margin(fmin, fmax, d, D, ssu, L, crit, peened, corr)


def _surge_z(n: int, cam_frequency_Hz, surge_frequency_Hz, z_cap):
    """Frequency ratio z_n = π n f_cam / f₁ of the lift's n-th harmonic, smoothly capped at ``z_cap`` (< π)."""
    return _smooth_min(math.pi * n * cam_frequency_Hz / surge_frequency_Hz, z_cap, 1e-3)


def surge_excess(harmonic_amplitudes_m, rate_N_per_m, cam_frequency_Hz, surge_frequency_Hz, z_cap):
    r"""Largest dynamic coil-force excess over k·s from the lift harmonics at one speed [N] (NLP form).

    Parameters
    ----------
    harmonic_amplitudes_m : sequence of (float or casadi)
        |X_n|, n = 1..H, amplitudes of the lift's harmonics [m].
    rate_N_per_m : float or casadi
        k [N/m].
    cam_frequency_Hz : float
        Cam turns per second at this speed [Hz].
    surge_frequency_Hz : float or casadi
        First fixed–fixed surge frequency f₁ [Hz].
    z_cap : float
        Largest z = π n f_cam / f₁ the formula is evaluated at (< π): the
        surge-ratio constraint keeps every retained harmonic below it, and
        the cap keeps iterates that violate it finite.

    Notes
    -----
    A spring driven at one end by X_n cos nΩt has its largest coil force
    amplitude, over the coil, k X_n A(z_n) with A(z) = z / sin z (undamped;
    Wahl, *Mechanical Springs*, 1963, ch. 25; the first term of the damped
    wave solution of :func:`balancecam.elements.surge.dynamic_coil_force`).
    The excess over the quasi-static k X_n, added over the harmonics in the
    worst phase, bounds the surge part of the coil force:

    .. math:: ΔF = k \sum_{n=1}^{H} |X_n| \left(A(z_n) - 1\right),
              \qquad z_n = \min(π n f_{cam} / f_1,\ z_{cap}).

    Damping only lowers the amplitudes below resonance, so the undamped form
    is the conservative one.
    """
    total = 0.0
    for n, amp in enumerate(harmonic_amplitudes_m, start=1):
        z = _surge_z(n, cam_frequency_Hz, surge_frequency_Hz, z_cap)
        total = total + amp * (surge.amplification(z) - 1.0)
    return rate_N_per_m * total


def coil_end_excess_bound(harmonic_amplitudes_m, rate_N_per_m, cam_frequency_Hz, surge_frequency_Hz, z_cap,
                          damping_ratio):
    r"""Bound on the coil's force on the follower beyond the lumped spring, at one speed [N] (NLP form).

    Parameters
    ----------
    harmonic_amplitudes_m : sequence of (float or casadi)
        |X_n|, n = 1..H, amplitudes of the lift's harmonics [m].
    rate_N_per_m : float or casadi
        k [N/m].
    cam_frequency_Hz : float
        Cam turns per second at this speed [Hz].
    surge_frequency_Hz : float or casadi
        First fixed–fixed surge frequency f₁ [Hz].
    z_cap : float
        Largest z = π n f_cam / f₁ evaluated (< π), as in :func:`surge_excess`.
    damping_ratio : float
        ζ of the coil's complex modulus [-].

    Notes
    -----
    The lumped model puts P + k s + (m_s/3) s̈ on the follower; per harmonic
    that is k X_n (1 − z_n²/3). The wave equation of the coil gives, at the
    driven end, k X_n (1 + 2iζ) z* cot z* with z* = z/√(1 + 2iζ)
    (:func:`balancecam.elements.surge.coil_force_amplitude` at x = 0). Their
    difference per unit k X_n is, undamped, w(z) = z cot z − 1 + z²/3
    (= −z⁴/45 − … < 0 on 0 < z < π), and with damping at most

    .. math:: b(z) = (1 + 2ζ)\,|w(z)| + 2ζ\,(1 + z^2/3),

    checked against the complex form for ζ ≤ 0.1 and 0 < z ≤ π/1.05 by
    ``tests/test_follower_train_checks.py``. In the worst phase of every harmonic
    the excess is then at most

    .. math:: ΔF = k \sum_{n=1}^{H} |X_n|\, b(\min(z_n, z_{cap})).

    The NLP holds the smallest contact force at F − ΔF and the largest at
    F + ΔF; the check uses the exact damped force
    (:func:`balancecam.elements.surge.driven_end_excess`).
    """
    total = 0.0
    for n, amp in enumerate(harmonic_amplitudes_m, start=1):
        z = _surge_z(n, cam_frequency_Hz, surge_frequency_Hz, z_cap)
        z2 = z * z
        if is_symbolic(z) or float(z) >= 0.05:
            w = 1.0 - z2 / 3.0 - z * ops(z).cos(z) / ops(z).sin(z)
        else:   # the series' first term: the closed form cancels to round-off here
            w = z2 * z2 / 45.0
        total = total + amp * ((1.0 + 2.0 * damping_ratio) * w + 2.0 * damping_ratio * (1.0 + z2 / 3.0))
    return rate_N_per_m * total


# ---------------------------------------------------------------------------
# the registry
# ---------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class Constraint:
    """One limit of the design, shared by the NLP and the check.

    Attributes
    ----------
    name : str
        Record key in ``design.json`` and the NLP's constraint group.
    group : str
        Machine element: ``cam``, ``follower``, ``roller``, ``gears``, ``hub``,
        ``guides``, ``spring``, ``frame``, ``budget``.
    where : str
        ``geometry``, ``state``, ``operating``, ``cycle`` or ``design`` (module docstring).
    kind : str
        ``"max"`` (value ≤ limit) or ``"min"`` (value ≥ limit).
    unit : str
        SI unit of value and limit.
    show : tuple (str, float)
        Engineering unit and factor from SI for reports (``("MPa", 1e-6)``).
    limit_key : str
        The problem key (or table) the limit comes from.
    value : callable
        ``value(q) ->`` the quantity in ``unit`` (array over the grid or scalar);
        NumPy for the check. May use non-smooth operations.
    limit : callable
        ``limit(q, lim) ->`` the limit in ``unit`` (a number, or an expression
        where it depends on the design, e.g. a stress allowable on d).
    smooth : callable
        ``smooth(q, limit) ->`` expression(s), ≥ 0 exactly where the constraint
        holds, dimensionless and O(1): the NLP's rows.
    scale : float
        Engineering magnitude in ``unit``: tightening of zero limits and the
        default smooth form's divisor.
    enabled : callable
        ``enabled(lim, q) -> bool``; a disabled constraint is neither imposed
        nor reported.
    doc : str
    equality : bool
        An equality row (the NLP holds it at its limit).
    in_nlp : bool
        False: the check reports it, the NLP has no rows for it (a check
        with no pointwise smooth form that is sound, named in its doc).
    """

    name: str
    group: str
    where: str
    kind: str
    unit: str
    show: tuple
    limit_key: str
    value: Callable
    limit: Callable
    smooth: Callable | None = None
    scale: float = 1.0
    enabled: Callable = lambda lim, q: True
    doc: str = ""
    equality: bool = False
    in_nlp: bool = True

    def margin_rows(self, q, limit):
        """NLP rows ≥ 0 (dimensionless)."""
        if self.smooth is not None:
            return self.smooth(q, limit)
        v = self.value(q)
        return (limit - v) / self.scale if self.kind == "max" else (v - limit) / self.scale


def tighten(limit, kind: str, fraction, scale: float):
    """The limit moved ``fraction`` inwards (of itself, or of ``scale`` where it is 0).

    ``fraction`` may be a CasADi symbol (an NLP parameter: a back-off the
    reliability loop changes between solves); the arithmetic is the same as
    for a number, so a symbol given the number's value yields the same limit.
    """
    if not is_symbolic(fraction) and fraction == 0.0:
        return limit
    if is_symbolic(limit):
        # f·√(L² + scale²): the numeric rule's f·max(|L|, scale), smooth and right for either sign of L
        step = fraction * ops(limit).sqrt(limit * limit + scale * scale)
        return limit - step if kind == "max" else limit + step
    lim = float(limit)
    if not math.isfinite(lim):
        return lim
    step = fraction * max(abs(lim), scale)
    return lim - step if kind == "max" else lim + step


def is_limited(limit) -> bool:
    """A limit that holds: a finite number, or a symbol (an NLP parameter, always on)."""
    return is_symbolic(limit) or math.isfinite(limit)


def _finite(key):
    return lambda lim, q: is_limited(getattr(lim, key))


def _sq(x):
    return x * x


def _abs_le_one(x):
    """One smooth row for |x| ≤ 1 without abs: 1 − x² ≥ 0 (half the rows of the pair 1 ∓ x)."""
    return 1.0 - x * x


def _cat(*rows):
    if any(is_symbolic(r) for r in rows):
        return ca.vertcat(*rows)
    return np.concatenate([np.atleast_1d(r) for r in rows])


def _tan_limit(q, limit_deg):
    return math.tan(math.radians(limit_deg)) if not is_symbolic(limit_deg) else ops(limit_deg).tan(limit_deg * math.pi / 180)


def _spring_stress(name: str, force_key: str, doc: str) -> Constraint:
    """Corrected shear stress at the coil force ``q[force_key]`` against S_sy / n_s (row 1 − τ/τ_allow)."""
    tau = lambda q: sp.shear_stress(q[force_key], q["d"], q["D"], q["stress_correction"])
    return Constraint(name, "spring", "design", "max", "Pa", ("MPa", 1e-6),
                      "material S_sy / design.constraints.static_safety_factor", value=tau,
                      limit=lambda q, lim: q["torsional_yield_Pa"] / lim.static_safety_factor,
                      smooth=lambda q, L: 1.0 - tau(q) / L, scale=1e7, doc=doc)


REGISTRY: tuple[Constraint, ...] = (
    # --- the cam itself
    Constraint("max_pressure_angle_deg", "cam", "geometry", "max", "deg", ("°", 1.0),
               "design.constraints.max_pressure_angle_deg",
               value=lambda q: np.degrees(np.abs(np.arctan(q["tan_psi"]))),
               limit=lambda q, lim: lim.max_pressure_angle_deg,
               smooth=lambda q, L: _cat(*(1e3 * r for r in (
                   _tan_limit(q, L) * q["lever_m"] - (q["s_phi"] - q["offset_m"]),
                   _tan_limit(q, L) * q["lever_m"] + (q["s_phi"] - q["offset_m"])))),
               scale=1.0, doc="Largest |pressure angle| ψ of the roller on the cam (Norton Eq. 7.1)"),
    Constraint("min_surface_curvature_radius_m", "cam", "geometry", "min", "m", ("mm", 1e3),
               "design.constraints.min_surface_curvature_radius_m",
               value=lambda q: _convex_surface_radius(q),
               limit=lambda q, lim: lim.min_surface_curvature_radius_m,
               smooth=lambda q, L: 10.0 * (1.0 - (q["roller_radius_m"] + L) * q["pitch_curvature_1_per_m"]),
               scale=1e-3, doc="Smallest convex cam-surface radius of curvature ρ_s = ρ_p − R_r (no undercut, cuttable)"),
    Constraint("max_outer_radius_m", "cam", "design", "max", "m", ("mm", 1e3), "design.constraints.max_outer_radius_m",
               value=lambda q: q["outer_radius_m"], limit=lambda q, lim: lim.max_outer_radius_m, scale=1e-3,
               doc="Largest cam-surface radius (envelope)"),
    Constraint("min_hub_web_m", "hub", "design", "min", "m", ("mm", 1e3), "design.constraints.min_web_m",
               value=lambda q: q["base_circle_radius_m"] - q["hub_radius_m"], limit=lambda q, lim: lim.min_web_m,
               scale=1e-3, doc="Material between the hub's cut (the keyway, or the hub screws' clearance holes) and the smallest cam-surface radius"),
    Constraint("initial_radius_m", "cam", "design", "max", "m", ("mm", 1e3),
               "design.constraints.zero_lift_at_crank_zero",
               value=lambda q: np.abs(q["lift_at_crank_zero_m"]), limit=lambda q, lim: 1e-6,
               smooth=lambda q, L: q["lift_at_crank_zero_m"] * 1e3, equality=True,
               # the scale is the 1 µm tolerance itself: the margin then moves it by 1 % of
               # itself (a 1 mm scale moved it to −9 µm, which no design meets)
               scale=1e-6, enabled=lambda lim, q: lim.zero_lift_at_crank_zero,
               doc="Pitch radius at crank 0° equals R0 (the thesis' initial radius)"),
    Constraint("min_guide_overhang_m", "guides", "design", "min", "m", ("mm", 1e3),
               "mechanism.follower.guide_overhang_m",
               value=lambda q: q["guide_overhang_m"] - q["lift_max_m"], limit=lambda q, lim: 0.0, scale=1e-3,
               doc="The roller never enters support A: a0 − s_max ≥ 0"),
    # --- follower contact, at every speed
    Constraint("min_contact_force_N", "follower", "operating", "min", "N", ("N", 1.0),
               "design.constraints.min_contact_force_N",
               value=lambda q: q["contact_axial_low_N"], limit=lambda q, lim: lim.min_contact_force_N,
               # F_ax ≥ F_min ⇔ F_s + m s̈ + ΔF ≥ F_min (1 − κ tan ψ): no division
               smooth=lambda q, L: (q["contact_pushed_low_N"] - L * q["friction_denominator"]) / 100.0,
               scale=10.0, doc="Cam–follower axial contact force (no jump), Eq. 105 with inertia and the coil's "
                               "wave equation"),
    Constraint("min_friction_margin", "follower", "operating", "min", "-", ("", 1.0),
               "design.constraints.min_friction_margin",
               value=lambda q: q["friction_denominator"], limit=lambda q, lim: lim.min_friction_margin,
               scale=0.1, doc="1 − κ tan ψ sgn(ṡ) of Eq. 112–115 (0 = the follower self-locks)"),
    # --- roller and contact
    Constraint("max_contact_stress_Pa", "roller", "state", "max", "Pa", ("MPa", 1e-6),
               "mechanism.cam.material (allowable) × Z_N(design.constraints.design_life_h) / "
               "design.constraints.contact_safety_factor",
               value=contact_pressure,
               limit=lambda q, lim: q["hw"].contact_allowable_Pa(q["range_top_omega_rad_s"], lim.design_life_h)
               / lim.contact_safety_factor,
               smooth=lambda q, L: 1.0 - q["contact_pressure_pow"] / L ** q["contact_pressure_exponent"],
               scale=1e7, doc="Hertz pressure roller/cam: line contact on the straight contact line of a "
                              "cylindrical ring (Johnson Eq. 4.45), the ellipse of a crowned track roller "
                              "(Hamrock-Brewe), against the allowable at the design life's cycles"),
    Constraint("max_contact_ellipse_ratio", "roller", "state", "max", "-", ("", 1.0),
               "mechanism.roller.bearing (crown), mechanism.cam.thickness_m, plate_chamfer_m",
               value=lambda q: contact_ellipse_ratio(q), limit=lambda q, lim: 1.0,
               # (2a)³ is linear in the contact force: 1 − (2a)³/(L r)³ ≥ 0 at every angle
               smooth=lambda q, L: 1.0 - q["contact_ellipse_length_cubed_m3"] / (q["contact_length_m"] * L) ** 3,
               scale=0.1, enabled=lambda lim, q: q is not None and q["hw"].roller.crowned,
               doc="A crowned roller's contact-ellipse length 2a across the track over the running surface "
                   "min(B − 2 r_s, t − 2 c): a longer ellipse is cut off by the edges and loads them past "
                   "the ellipse's p_max (Hamrock-Brewe ellipse, the Hertz row's)"),
    Constraint("max_roller_load_N", "roller", "state", "max", "N", ("N", 1.0),
               "mechanism.roller.bearing (C0) / design.constraints.roller_static_safety_factor",
               value=lambda q: q["contact_normal_high_N"],
               limit=lambda q, lim: q["hw"].roller.static_rating_N / lim.roller_static_safety_factor,
               smooth=lambda q, L: 1.0 - q["contact_normal_high_N"] / L, scale=10.0,
               doc="Largest roller load against the static rating (ISO 76)"),
    Constraint("min_roller_life_h", "roller", "cycle", "min", "h", ("h", 1.0), "design.constraints.min_roller_life_h",
               value=lambda q: q["roller_life_h"], limit=lambda q, lim: lim.min_roller_life_h,
               smooth=lambda q, L: 1.0 - q["roller_life_inverse_1_per_h"] * L,
               scale=10.0, enabled=lambda lim, q: lim.min_roller_life_h > 0,
               doc="Rating life L10h of the roller bearing (ISO 281, variable load)"),
    # --- gears
    Constraint("max_gear_bending_stress_Pa", "gears", "state", "max", "Pa", ("MPa", 1e-6),
               "mechanism.gears.material (S_t × 0.7 reversed) / design.constraints.gear_safety_factor",
               value=lambda q: np.abs(q["gear_bending_Pa"]),
               limit=lambda q, lim: q["hw"].gear_material.bending_allowable_Pa * gears.REVERSED_BENDING_FACTOR
               / lim.gear_safety_factor,
               smooth=lambda q, L: _abs_le_one(q["gear_bending_Pa"] / L), scale=1e6,
               doc="Lewis bending stress of the weaker gear's teeth, load reversing twice a turn (Shigley Eq. 14-8)"),
    Constraint("max_gear_contact_stress_Pa", "gears", "state", "max", "Pa", ("MPa", 1e-6),
               "mechanism.gears.material (S_c) / design.constraints.gear_safety_factor",
               value=lambda q: np.sqrt(np.abs(q["gear_contact_sq_Pa2"])),
               limit=lambda q, lim: q["hw"].gear_material.contact_allowable_Pa / lim.gear_safety_factor,
               smooth=lambda q, L: _abs_le_one(q["gear_contact_sq_Pa2"] / (L * L)), scale=1e6,
               doc="Tooth contact stress (Shigley Eq. 14-14), both flanks"),
    Constraint("max_gear_power_W", "gears", "state", "max", "W", ("W", 1.0), "design.constraints.max_gear_power_W",
               value=lambda q: np.abs(q["gear_power_W"]), limit=lambda q, lim: lim.max_gear_power_W,
               smooth=lambda q, L: _abs_le_one(q["gear_power_W"] / L), scale=10.0,
               enabled=lambda lim, q: True, doc="Peak power through the gear pair, back and forth"),
    # --- hub
    Constraint("max_key_pressure_Pa", "hub", "state", "max", "Pa", ("MPa", 1e-6),
               "mechanism.cam.material (key pressure) / design.constraints.key_safety_factor",
               value=lambda q: np.abs(q["key_pressure_Pa"]),
               limit=lambda q, lim: q["hw"].cam_material.allowable_key_pressure_Pa / lim.key_safety_factor,
               smooth=lambda q, L: _abs_le_one(q["key_pressure_Pa"] / L), scale=1e6,
               doc="Key flank pressure in the cam hub 2T/(d h_t l_t) on the key's bearing height and length "
                   "(DIN 6892)"),
    # --- guides
    Constraint("max_bush_pressure_a_Pa", "guides", "state", "max", "Pa", ("MPa", 1e-6),
               "mechanism.follower.support_a_material",
               value=lambda q: guides.bush_pressure(q["support_a_N"], q["hw"].rod_diameter_m,
                                                   q["hw"].support_a_length_m, eps=0.0),
               limit=lambda q, lim: q["hw"].support_a_material.max_pressure_Pa,
               smooth=lambda q, L: 1.0 - _sq(q["support_a_N"] / (L * q["hw"].rod_diameter_m * q["hw"].support_a_length_m)),
               scale=1e5, doc="Projected bush pressure at support A (Eq. 112)"),
    Constraint("max_bush_pressure_b_Pa", "guides", "state", "max", "Pa", ("MPa", 1e-6),
               "mechanism.follower.support_b_material",
               value=lambda q: guides.bush_pressure(q["support_b_N"], q["hw"].rod_diameter_m,
                                                   q["hw"].support_b_length_m, eps=0.0),
               limit=lambda q, lim: q["hw"].support_b_material.max_pressure_Pa,
               smooth=lambda q, L: 1.0 - _sq(q["support_b_N"] / (L * q["hw"].rod_diameter_m * q["hw"].support_b_length_m)),
               scale=1e5, doc="Projected bush pressure at support B (Eq. 113)"),
    Constraint("max_sliding_speed_m_s", "guides", "state", "max", "m/s", ("m/s", 1.0),
               "mechanism.follower.support_a_material / support_b_material (max speed)",
               value=lambda q: np.abs(q["sliding_speed_m_s"]),
               limit=lambda q, lim: min(q["hw"].support_a_material.max_speed_m_s, q["hw"].support_b_material.max_speed_m_s),
               smooth=lambda q, L: _abs_le_one(q["sliding_speed_m_s"] / L), scale=0.1,
               doc="Follower sliding speed in the bushes"),
    Constraint("max_bush_pv_a_Pa_m_s", "guides", "cycle", "max", "Pa m/s", ("MPa m/s", 1e-6),
               "mechanism.follower.support_a_material",
               value=lambda q: q["pv_a_Pa_m_s"], limit=lambda q, lim: q["hw"].support_a_material.max_pv_Pa_m_s,
               smooth=lambda q, L: 1.0 - q["pv_a_Pa_m_s"] / L, scale=1e4,
               doc="Cycle-mean p·v at support A"),
    Constraint("max_bush_pv_b_Pa_m_s", "guides", "cycle", "max", "Pa m/s", ("MPa m/s", 1e-6),
               "mechanism.follower.support_b_material",
               value=lambda q: q["pv_b_Pa_m_s"], limit=lambda q, lim: q["hw"].support_b_material.max_pv_Pa_m_s,
               smooth=lambda q, L: 1.0 - q["pv_b_Pa_m_s"] / L, scale=1e4,
               doc="Cycle-mean p·v at support B"),
    Constraint("max_gear_impact_stress_Pa", "gears", "state", "max", "Pa", ("MPa", 1e-6),
               "mechanism.gears (backlash_m, material) / design.constraints.gear_safety_factor",
               value=lambda q: q["gear_impact_stress_Pa"],
               limit=lambda q, lim: q["hw"].gear_material.bending_allowable_Pa * gears.REVERSED_BENDING_FACTOR
               / lim.gear_safety_factor,
               scale=1e6, enabled=lambda lim, q: q is None or q["hw"].anti_backlash_torque_Nm == 0, in_nlp=False,
               doc="Lewis stress of the tooth impact when plain gears cross their backlash at a torque reversal "
                   "(two-inertia mesh, ramp closing); checked, not held by the NLP (the crossings move with the "
                   "design): declare an anti-backlash gear to hold it"),
    Constraint("max_key_impact_pressure_Pa", "hub", "state", "max", "Pa", ("MPa", 1e-6),
               "mechanism.gears.backlash_m / design.constraints.key_safety_factor",
               value=lambda q: q["key_impact_pressure_Pa"],
               limit=lambda q, lim: q["hw"].cam_material.allowable_key_pressure_Pa / lim.key_safety_factor,
               scale=1e6, enabled=lambda lim, q: q is None or q["hw"].anti_backlash_torque_Nm == 0, in_nlp=False,
               doc="Key flank pressure under the impact torque F_peak r₂ (the whole cam side beyond the key); "
                   "checked, not held by the NLP"),
    Constraint("min_key_bearing_length_m", "hub", "design", "min", "m", ("mm", 1e3),
               "mechanism.cam.hub_length_m (0: the key is as long as the plate is thick) / mechanism.cam.thickness_m",
               value=lambda q: q["hw"].key_bearing_length(q["plate_thickness_m"]), limit=lambda q, lim: 0.0,
               scale=1e-3, enabled=lambda lim, q: q is None or q["hw"].hub_length_m <= 0,
               doc="Load-bearing length l_t of the key (DIN 6892: l − b for round ends) where it sits in the plate "
                   "itself: a plate thinner than a round-ended key is wide leaves it nothing to bear on (the key "
                   "pressure 2T/(d h l_t) would flip sign and read small); held by the NLP (linear in the plate "
                   "thickness) and checked; a cam with a hub (mechanism.cam.hub_length_m) does not need it"),
    Constraint("min_joint_slip_safety", "hub", "state", "min", "-", ("", 1.0),
               "mechanism.cam.hub_screws (thread, class, circle, friction, tightening) / "
               "design.constraints.joint_slip_safety_factor",
               value=lambda q: _joint_slip_safety(q), limit=lambda q, lim: lim.joint_slip_safety_factor,
               # |T_cam(φ)| L ≤ capacity at every angle (the impact torque of plain gears is the check's alone)
               smooth=lambda q, L: _abs_le_one(q["cam_torque_Nm"] * L / q["hw"].hub_joint_capacity_Nm),
               scale=0.1, enabled=lambda lim, q: (q is not None and q["hw"].hub_joint_capacity_Nm > 0
                                                  and q["hw"].hub_dowels is None),
               doc="Friction torque of the screwed plate-to-hub joint at the smallest preload over the largest "
                   "torque through it (VDI 2230 Eq. R2, friction grip; with dowels declared they carry the torque "
                   "instead)"),
    Constraint("min_dowel_shear_safety", "hub", "state", "min", "-", ("", 1.0),
               "mechanism.cam.hub_dowels, hub_dowel_diameter_m, hub_dowel_circle_radius_m / "
               "design.constraints.dowel_safety_factor",
               value=lambda q: _dowel_shear_safety(q), limit=lambda q, lim: lim.dowel_safety_factor,
               smooth=lambda q, L: _abs_le_one(q["cam_torque_Nm"] * L / q["hw"].dowel_capacity_Nm),
               scale=0.1, enabled=lambda lim, q: q is not None and q["hw"].dowel_capacity_Nm > 0,
               doc="The dowels' torque at their minimum shear load, n r F_s (ASME B18.8.5M), over the largest "
                   "torque through the plate-to-hub joint (the impact torque too, with plain gears)"),
    Constraint("max_dowel_bearing_pressure_Pa", "hub", "state", "max", "Pa", ("MPa", 1e-6),
               "mechanism.cam.hub_dowels, thickness_m, material / design.constraints.key_safety_factor",
               value=lambda q: _dowel_bearing_peak(q),
               limit=lambda q, lim: q["hw"].cam_material.allowable_key_pressure_Pa / lim.key_safety_factor,
               smooth=lambda q, L: _abs_le_one(q["dowel_bearing_Pa"] / L), scale=1e6,
               enabled=lambda lim, q: q is not None and q["hw"].dowel_capacity_Nm > 0,
               doc="Dowels bearing on their holes in the plate, T/(n r d t), against the plate material's key "
                   "allowable (the impact torque too, with plain gears)"),
    Constraint("min_anti_backlash_ratio", "gears", "state", "min", "-", ("", 1.0),
               "mechanism.gears.anti_backlash_torque_Nm / design.constraints.anti_backlash_safety_factor",
               value=lambda q: _anti_backlash_ratio(q), limit=lambda q, lim: lim.anti_backlash_safety_factor,
               # T_s + s T_cam(φ) ≥ 0 at every angle: the reversed cam torque (T_cam < 0) never out-pulls T_s / s
               smooth=lambda q, L: (q["hw"].anti_backlash_torque_Nm + L * q["cam_torque_Nm"]) / 10.0,
               scale=0.1, enabled=lambda lim, q: q is not None and q["hw"].anti_backlash_torque_Nm > 0,
               doc="A split anti-backlash gear's spring torque over the largest reversing cam torque (the "
                   "preloaded flank never opens)"),
    Constraint("max_pitch_line_speed_m_s", "gears", "state", "max", "m/s", ("m/s", 1.0),
               "mechanism.gears.lubrication",
               value=lambda q: float(np.max(q["pitch_line_speed_m_s"])),
               limit=lambda q, lim: rattle.GEAR_LUBRICATION[q["hw"].lubrication].max_speed_m_s,
               scale=1.0, in_nlp=False,
               doc="Pitch-line speed of the gears against the range of their lubrication (a maker's table)"),
    Constraint("min_shaft_bearing_life_h", "camshaft", "cycle", "min", "h", ("h", 1.0),
               "mechanism.camshaft (layout, bearing) / design.constraints.design_life_h",
               value=lambda q: q["shaft_bearing_life_h"], limit=lambda q, lim: lim.design_life_h,
               smooth=lambda q, L: 1.0 - q["shaft_bearing_life_inverse_1_per_h"] * L,
               scale=10.0, enabled=lambda lim, q: lim.design_life_h > 0,
               doc="Rating life L10h of the more loaded camshaft bearing (ISO 281), roller load and mesh force"),
    Constraint("max_shaft_bearing_slope_rad", "camshaft", "state", "max", "rad", ("mrad", 1e3),
               "design.constraints.max_shaft_slope_rad",
               value=lambda q: _shaft_stiffness(q)["bearing_slope_rad"], limit=lambda q, lim: lim.max_shaft_slope_rad,
               scale=1e-3, enabled=lambda lim, q: lim.max_shaft_slope_rad > 0, in_nlp=False,
               doc="Slope of the camshaft at its ball bearings under the largest shaft load (Shigley Table A-9-6, "
                   "A-9-10; limit Table 7-2); checked, not held by the NLP"),
    Constraint("max_shaft_deflection_m", "camshaft", "state", "max", "m", ("µm", 1e6),
               "design.constraints.max_shaft_deflection_m (0: Shigley Table 7-2 for mechanism.gears.module_m)",
               value=lambda q: _shaft_stiffness(q)["cam_deflection_m"],
               limit=lambda q, lim: lim.max_shaft_deflection_m or shaft.gear_deflection_limit(q["hw"].gear_module_m),
               scale=1e-5, in_nlp=False,
               doc="Deflection of the camshaft at the cam under the largest shaft load, against the spur-gear "
                   "guideline (the model puts the mesh force at the cam's station); checked, not held by the NLP"),
    Constraint("min_shaft_fatigue_safety", "camshaft", "state", "min", "-", ("", 1.0),
               "mechanism.camshaft (material, keyseat) / design.constraints.shaft_fatigue_safety_factor",
               value=lambda q: shaft_fatigue_safety(q), limit=lambda q, lim: lim.shaft_fatigue_safety_factor,
               scale=0.1, enabled=lambda lim, q: lim.shaft_fatigue_safety_factor > 0, in_nlp=False,
               doc="Camshaft at the keyseat under the cam, rotating bending and the cam torque, DE-Goodman "
                   "(Shigley Eq. 7-7); checked, not held by the NLP"),
    Constraint("min_rod_fatigue_safety", "follower", "state", "min", "-", ("", 1.0),
               "mechanism.follower.rod_material, rod_notch_factor / design.constraints.rod_fatigue_safety_factor",
               value=lambda q: rod_fatigue_safety(q), limit=lambda q, lim: lim.rod_fatigue_safety_factor,
               # pointwise K_f |σ(φ)| n ≤ S_e: conservative against Goodman on the cycle's amplitude and mean
               # (σ_a/S_e + |σ_m|/S_ut ≤ (σ_a + |σ_m|)/S_e = max|σ|/S_e, since S_e < S_ut)
               smooth=lambda q, L: _abs_le_one(q["hw"].rod_notch_factor * L * fatigue.round_bar_bending_stress(
                   q["rod_moment_Nm"], q["hw"].rod_diameter_m) / q["hw"].rod_endurance_limit_Pa),
               scale=0.1, enabled=lambda lim, q: lim.rod_fatigue_safety_factor > 0,
               doc="Follower rod bending fatigue at bush A, M = F_t (a0 − s), modified Goodman (Shigley Eq. 6-41)"),
    Constraint("max_guide_temperature_C", "guides", "cycle", "max", "degC", ("°C", 1.0),
               "mechanism.follower.guide_heat_conductance_W_K, support_a_material, support_b_material",
               value=lambda q: _guide_temperature(q, q["pv_a_Pa_m_s"], q["pv_b_Pa_m_s"]),
               limit=lambda q, lim: q["hw"].guide_temperature_limit_C,
               smooth=lambda q, L: (L - _guide_temperature(q, q["pv_a_Pa_m_s"], q["pv_b_Pa_m_s"])) / 10.0,
               scale=1.0, enabled=lambda lim, q: q is not None and q["hw"].guide_heat_conductance_W_K > 0,
               doc="Steady temperature of the guide block: ambient + (μ_A p̄v̄_A d l_A + μ_B p̄v̄_B d l_B) / (h A), "
                   "against the lower bush material's continuous limit (Shigley §12-9, Eq. 12-19 form)"),
    # --- frame
    Constraint("max_shaking_force_N", "frame", "state", "max", "N", ("N", 1.0), "design.constraints.max_shaking_force_N",
               value=lambda q: np.abs(q["shaking_force_N"]) + q["unbalance_force_N"],
               limit=lambda q, lim: lim.max_shaking_force_N,
               smooth=lambda q, L: _cat(1.0 - (q["shaking_force_N"] + q["unbalance_force_N"]) / L,
                                        1.0 + (q["shaking_force_N"] - q["unbalance_force_N"]) / L),
               scale=10.0, doc="Follower-train inertia force plus plate unbalance m e ω² on the frame"),
    # --- spring
    _spring_stress("spring_max_shear_stress_Pa", "spring_max_force_N",
                   "Corrected shear stress at the largest coil force, surge included (Eq. 36–37)"),
    _spring_stress("spring_solid_shear_stress_Pa", "solid_force_N",
                   "Shear stress when closed solid (the spring survives assembly)"),
    Constraint("spring_fatigue_safety_factor", "spring", "design", "min", "-", ("", 1.0),
               "design.constraints.fatigue_safety_factor",
               value=lambda q: q["fatigue_safety_factor"], limit=lambda q, lim: lim.fatigue_safety_factor,
               smooth=_fatigue_rows, scale=0.1,
               doc="Infinite-life fatigue safety (Goodman/Gerber/Sines with Zimmerli data), surge included"),
    Constraint("spring_buckling_safety", "spring", "design", "min", "-", ("", 1.0),
               "design.constraints.buckling_safety_factor",
               value=lambda q: q["buckling_safety"], limit=lambda q, lim: lim.buckling_safety_factor,
               smooth=_buckling_rows, scale=0.1,
               doc="Critical buckling deflection over the largest deflection, Eq. 32 (inf = absolutely stable)"),
    Constraint("spring_clash_allowance", "spring", "design", "min", "-", ("", 1.0), "design.constraints.clash_allowance",
               value=lambda q: q["clash_allowance"], limit=lambda q, lim: lim.clash_allowance,
               smooth=lambda q, L: sp.clash_margin(q["max_deflection_m"], q["d"], q["Na"], q["L0"], q["ends"], L),
               scale=0.1, doc="Room to solid beyond the largest deflection: (L0 − Ls)/y_max − 1"),
    Constraint("spring_coil_gap_m", "spring", "design", "min", "m", ("mm", 1e3), "design.constraints.en13906_coil_gaps",
               value=lambda q: q["coil_gap_sum_m"], limit=lambda q, lim: q["min_coil_gap_sum_m"],
               smooth=lambda q, L: (q["coil_gap_sum_m"] - L) * 1e3, scale=1e-3,
               enabled=lambda lim, q: lim.en13906_coil_gaps,
               doc="Sum of coil gaps at the largest working deflection ≥ S_a (EN 13906-1)"),
    Constraint("spring_index_min", "spring", "design", "min", "-", ("", 1.0), "design.constraints.min_spring_index",
               value=lambda q: q["D"] / q["d"], limit=lambda q, lim: lim.min_spring_index,
               smooth=lambda q, L: (q["D"] - L * q["d"]) / q["d"], scale=1.0, doc="Spring index D/d"),
    Constraint("spring_index_max", "spring", "design", "max", "-", ("", 1.0), "design.constraints.max_spring_index",
               value=lambda q: q["D"] / q["d"], limit=lambda q, lim: lim.max_spring_index,
               smooth=lambda q, L: (L * q["d"] - q["D"]) / q["d"], scale=1.0, doc="Spring index D/d"),
    Constraint("spring_min_force_N", "spring", "design", "min", "N", ("N", 1.0), "mechanism.spring.preload_N",
               value=lambda q: q["spring_min_force_N"], limit=lambda q, lim: 0.0, scale=10.0,
               doc="The spring stays compressed (coil force ≥ 0), surge included"),
    Constraint("spring_surge_ratio", "spring", "design", "min", "-", ("", 1.0), "design.constraints.min_surge_ratio",
               value=lambda q: q["surge_frequency_Hz"] / q["top_harmonic_Hz"],
               limit=lambda q, lim: lim.min_surge_ratio,
               smooth=lambda q, L: (q["surge_frequency_Hz"] - L * q["top_harmonic_Hz"]) / q["top_harmonic_Hz"],
               scale=0.1, enabled=lambda lim, q: lim.min_surge_ratio > 0,
               doc="Surge frequency over the highest lift harmonic's frequency at top speed"),
    Constraint("max_spring_mass_kg", "budget", "design", "max", "kg", ("g", 1e3), "design.constraints.max_spring_mass_kg",
               value=lambda q: q["spring_mass_kg"], limit=lambda q, lim: lim.max_spring_mass_kg, scale=0.01,
               enabled=_finite("max_spring_mass_kg"), doc="Spring (active coils) mass"),
    Constraint("max_friction_loss_J", "budget", "design", "max", "J", ("J", 1.0), "design.constraints.max_friction_loss_J",
               value=lambda q: q["friction_loss_J"], limit=lambda q, lim: lim.max_friction_loss_J, scale=1.0,
               enabled=_finite("max_friction_loss_J"), doc="Guide friction loss per cycle (ε-constraint of the Pareto front)"),
)

BY_NAME = {c.name: c for c in REGISTRY}


def rod_fatigue_safety(q):
    """Modified-Goodman safety of the rod over one cycle's moment (NumPy)."""
    m = np.asarray(q["rod_moment_Nm"], dtype=float)
    hw = q["hw"]
    return float(rod.rod_fatigue_safety(*fatigue.amplitude_and_mean(m), hw.rod_diameter_m, hw.rod_material,
                                        fatigue_notch_factor=hw.rod_notch_factor,
                                        reliability=hw.material_reliability))


def _guide_temperature(q, pv_a, pv_b):
    """Guide-block temperature from the bushes' cycle-mean p·v [°C] (NumPy or CasADi).

    The friction power of a bush is μ p̄v̄ d l (:func:`balancecam.elements.guides.bush_friction_power`);
    both bushes heat the one block.
    """
    hw = q["hw"]
    power = (guides.bush_friction_power(pv_a, q["mu_bushing"], hw.rod_diameter_m, hw.support_a_length_m)
             + guides.bush_friction_power(pv_b, q["mu_guide"], hw.rod_diameter_m, hw.support_b_length_m))
    return hw.ambient_temperature_C + guides.temperature_rise(power, hw.guide_heat_conductance_W_K)


def _joint_slip_safety(q):
    """Friction capacity of the plate-to-hub joint over the largest torque through it (NumPy)."""
    t = _hub_torque_peak(q)
    return q["hw"].hub_joint_capacity_Nm / t if t > 0 else math.inf


def _hub_torque_peak(q) -> float:
    """The largest torque through the plate-to-hub joint: the cam torque's, or plain gears' impact [N m]."""
    return max(float(np.max(np.abs(q["cam_torque_Nm"]))), abs(q.get("key_impact_torque_Nm", 0.0)))


def _dowel_shear_safety(q):
    """The dowels' shear capacity over the largest torque through them (NumPy)."""
    t = _hub_torque_peak(q)
    return q["hw"].dowel_capacity_Nm / t if t > 0 else math.inf


def _dowel_bearing_peak(q):
    """The dowels' largest bearing pressure on the plate [Pa], the impact torque's when larger (NumPy)."""
    p = np.abs(np.asarray(q["dowel_bearing_Pa"], dtype=float))
    t = _hub_torque_peak(q)
    t_cam = float(np.max(np.abs(q["cam_torque_Nm"])))
    return float(p.max() * (t / t_cam)) if t_cam > 0 else float(p.max())


def _anti_backlash_ratio(q):
    """Spring torque of the split gear over the largest reversing cam torque (inf: no reversal) (NumPy)."""
    t_rev = rattle.reversing_torque(q["cam_torque_Nm"])
    return q["hw"].anti_backlash_torque_Nm / t_rev if t_rev > 0 else math.inf


def _shaft_stiffness(q) -> dict:
    """The camshaft's bearing slope and cam deflection at one state (NumPy,
    :func:`balancecam.elements.shaft.stiffness_checks`)."""
    hw = q["hw"]
    return shaft.stiffness_checks(q["shaft_load_N"], hw.shaft_span_m, hw.shaft_cam_position_m, hw.shaft_diameter_m)


def shaft_fatigue_safety(q):
    """DE-Goodman safety of the camshaft at the keyseat over one cycle (NumPy)."""
    hw = q["hw"]
    m = float(np.max(np.abs(q["shaft_moment_Nm"])))
    t = np.asarray(q["cam_torque_Nm"], dtype=float)
    k = hw.shaft_keyseat
    return float(shaft.shaft_fatigue_safety(m, *fatigue.amplitude_and_mean(t), hw.shaft_diameter_m, hw.shaft_material,
                                            fatigue_notch_factor_bending=k.bending,
                                            fatigue_notch_factor_torsion=k.torsion or k.bending, finish="machined",
                                            reliability=hw.material_reliability))


def _convex_surface_radius(q):
    """Smallest convex surface radius of curvature, −1 m where undercut (NumPy)."""
    kp = np.asarray(q["pitch_curvature_1_per_m"], dtype=float)
    Rr = q["roller_radius_m"]
    margin = 1.0 - Rr * kp
    if np.any(margin <= 0):
        return -1.0
    convex = kp > 0
    if not np.any(convex):
        return math.inf
    return float((1.0 / kp[convex] - Rr).min())


def enabled(lim, q=None) -> list[Constraint]:
    """The constraints that ``lim`` switches on, in registry order."""
    return [c for c in REGISTRY if c.enabled(lim, q)]


def backoff_of(lim, name: str) -> float:
    """The extra inward fraction ``design.constraints.backoff`` gives the constraint ``name`` [-] (0 if none)."""
    return float(sum(b.fraction for b in getattr(lim, "backoff", ()) if b.constraint == name))


def limit_of(c: Constraint, q, lim, fraction: float, backoff=None):
    """The limit of ``c`` tightened by ``fraction`` (margin + back-off) and the constraint's own back-off.

    ``backoff`` replaces :func:`backoff_of`'s number for ``c`` (the NLP passes
    its parameter symbol); ``None`` reads it from ``lim``.
    """
    own = backoff_of(lim, c.name) if backoff is None else backoff
    return tighten(c.limit(q, lim), c.kind, fraction + own, c.scale)


# ---------------------------------------------------------------------------
# the check side (NumPy)
# ---------------------------------------------------------------------------


SATISFIED_RTOL = 1e-6
"""A check is satisfied up to this fraction of its limit (rounding of the checking simulation): the record's
``satisfied`` and the as-built draws' pass (:func:`balancecam.asbuilt.as_built`) both use it."""


def record(c: Constraint, value, limit, nominal_limit, where: str = "") -> dict:
    """One constraint record for ``design.json`` and the report.

    ``margin`` is limit − value for a maximum and value − limit for a minimum,
    in ``unit`` (positive = satisfied with room); ``relative_margin`` is the
    margin over |limit|.
    """
    value = None if value is None else float(value)
    limit = float(limit)
    unchecked = math.isnan(limit)   # no published allowable (a material table's nan): the verdict says so
    if unchecked:
        margin, ok = None, True
    elif value is None or not math.isfinite(limit):
        margin = math.inf if value is not None or not math.isfinite(limit) else None
        ok = True
    else:
        margin = _signed_margin(c, value, limit)
        ok = bool(margin >= -SATISFIED_RTOL * max(abs(limit), c.scale * 1e-3))
    rel = (margin / abs(limit)) if (margin is not None and math.isfinite(margin) and limit not in (0.0,)
                                    and math.isfinite(limit)) else None
    rec = {"value": value, "limit": limit, "nominal_limit": float(nominal_limit), "kind": c.kind, "unit": c.unit,
           "margin": margin, "relative_margin": rel, "satisfied": ok, "group": c.group, "limit_key": c.limit_key,
           "at": where, "show_unit": c.show[0], "show_factor": c.show[1], "doc": c.doc}
    if unchecked:
        rec["unchecked"] = True
    return rec


def relative_margin(c: Constraint, value, limit) -> float:
    """Margin of ``value`` to ``limit`` over the limit's size (or the constraint's scale), + = inside."""
    limit = float(limit)
    if not math.isfinite(limit):
        return math.inf
    return _signed_margin(c, value, limit) / max(abs(limit), c.scale)


def _signed_margin(c: Constraint, value, limit) -> float:
    """limit − value for a maximum, value − limit for a minimum (+ = satisfied)."""
    return limit - value if c.kind == "max" else value - limit


def worst(c: Constraint, values) -> float:
    """The least favourable of ``values`` for ``c`` (largest for a maximum), NaN when none is a number."""
    v = np.asarray(values, dtype=float)
    if v.size == 0 or np.all(np.isnan(v)):   # (nanmax of all NaN warns "All-NaN slice" and returns NaN)
        return math.nan
    return float(np.nanmax(v)) if c.kind == "max" else float(np.nanmin(v))


#: The registry's rows that a lift alone decides: the ``cam`` calculator checks a lift table with these
#: (:func:`cam_records`), the design's check with every other row as well.
CAM_ROWS = ("max_pressure_angle_deg", "min_surface_curvature_radius_m", "min_hub_web_m")


def cam_records(q_geometry: dict, *, base_circle_radius_m: float, hub_radius_m: float, lim) -> dict:
    """The :data:`CAM_ROWS` of the registry for a cam given by its lift alone (NumPy).

    Parameters
    ----------
    q_geometry : dict
        :func:`lift_geometry_quantities` of the lift (the check's grid).
    base_circle_radius_m, hub_radius_m : float
        The smallest cam-surface radius and the radius the hub cuts out (bore and keyway) [m].
    lim : ConstraintsConfig
        The limits (``max_pressure_angle_deg``, ``min_surface_curvature_radius_m``, ``min_web_m``).

    Returns
    -------
    dict
        name → :func:`record`, with no margin taken off the limits (a calculator states the limit it was given).
    """
    q = {**q_geometry, "base_circle_radius_m": base_circle_radius_m, "hub_radius_m": hub_radius_m}
    out = {}
    for name in CAM_ROWS:
        c = BY_NAME[name]
        limit = c.limit(q, lim)
        out[name] = record(c, worst(c, c.value(q)), limit, limit)
    return out


#: The registry's spring rows: the ``spring`` calculator checks one spring and working range with these
#: (:func:`spring_records`), the design's check with every other row as well.
SPRING_ROWS = tuple(c.name for c in REGISTRY if c.group == "spring")


def spring_records(q_design: dict, lim) -> dict:
    """The enabled :data:`SPRING_ROWS` of the registry for one spring and its working range (NumPy).

    Parameters
    ----------
    q_design : dict
        :func:`design_quantities` of the spring (its forces, the working
        range's deflections, the highest forcing frequency as
        ``top_harmonic_Hz``).
    lim : ConstraintsConfig
        The limits (``static_safety_factor``, ``fatigue_safety_factor``,
        ``buckling_safety_factor``, ``clash_allowance``, ``en13906_coil_gaps``,
        ``min_spring_index``, ``max_spring_index``, ``min_surge_ratio``).

    Returns
    -------
    dict
        name → :func:`record`, with no margin taken off the limits (a calculator states the limit it was given).
    """
    out = {}
    for name in SPRING_ROWS:
        c = BY_NAME[name]
        if c.enabled(lim, q_design):
            limit = c.limit(q_design, lim)
            out[name] = record(c, c.value(q_design), limit, limit)
    return out


def check_records(lim, q_design: dict, q_geometry: dict, states: list[tuple[str, dict]], fraction: float) -> dict:
    """Evaluate every enabled constraint with NumPy quantities.

    Parameters
    ----------
    lim : ConstraintsConfig
    q_design : dict
        :func:`design_quantities` output with ``hw`` and the geometry scalars.
    q_geometry : dict
        :func:`geometry_quantities` on the fine cam grid.
    states : list of (name, dict)
        Per-state quantities: :func:`state_quantities` plus the cycle values
        (``roller_life_h``, ``pv_a_Pa_m_s``, ``pv_b_Pa_m_s``) and an
        ``operating`` flag (True for the operating points).
    fraction : float
        design.constraints.limit_margin.

    Returns
    -------
    dict name → record (:func:`record`), worst over states and angles.
    """
    out = {}
    for c in enabled(lim, q_design):
        if c.where == "geometry":
            q = {**q_design, **q_geometry}
            cand = [("", worst(c, c.value(q)), q)]
        elif c.where == "design":
            q = q_design
            cand = [("", worst(c, c.value(q)), q)]
        else:
            cand = []
            for name, qs in states:
                if c.where == "state" and qs.get("operating"):
                    continue
                if c.where == "cycle" and qs.get("operating"):
                    continue
                q = {**q_design, **qs}
                cand.append((name, worst(c, c.value(q)), q))
        if not cand:
            continue
        finite = [x for x in cand if x[1] is not None and math.isfinite(x[1])]
        if finite:
            # the state with the least margin to its own limit (a limit may change with the state's speed,
            # as the contact allowable with its cycles does); equal limits: the worst value
            best = min(finite, key=lambda x: relative_margin(c, x[1], c.limit(x[2], lim)))
        else:
            best = cand[0]
        name, v, q = best
        nominal = c.limit(q, lim)
        out[c.name] = record(c, v, tighten(nominal, c.kind, fraction + backoff_of(lim, c.name), c.scale), nominal, name)
    return out
