"""The translating roller follower as parts: mass and inertia from rod, spring seat, fork, pin, roller, end coil.

The follower that the cam lifts is a rod guided in two bushes, carrying a
spring seat at one end and a fork (clevis) with the roller pin at the other;
the spring's dead end coil at the moving end rides on the seat and moves
with it. Each part's mass comes from its geometry and material (closed-form
volumes), or from the maker's catalogue for the roller; the breakdown says
which, and what was assumed.

Conventions
-----------
* SI units: m, kg, kg m².
* Positions along the follower axis are measured from the roller axis
  towards the spring (the rod sits above the fork, the seat at the rod's far
  end).
* The inertia is about the roller axis (an axis through the roller centre,
  perpendicular to the follower axis and parallel to the pin): each part's
  own centroidal moment plus m z² (parallel axes). The follower translates,
  so its mass is what the dynamics need; the inertia is reported for
  completeness, and the roller's spin inertia (outer ring about its own axis)
  separately.
* Rod strength is not here: ``elements/rod.py`` holds the rod materials'
  strengths for the rod fatigue check; this table holds densities.
"""

from __future__ import annotations

import dataclasses
import math

from .. import spring as sp
from ..errors import UserError
from ._tables import lookup
from .bearings import get_roller

__all__ = [
    "RodMaterial", "ROD_MATERIALS", "get_rod_material", "cylinder_mass", "annulus_mass", "block_mass",
    "follower_mass_breakdown",
]

_SRC_STEEL = ("density 7850 kg/m^3: EN 1991-1-1:2002 Table A.4 (steel 77-78.5 kN/m^3), the value the project's "
              "other steel tables use (not re-checked by search)")


@dataclasses.dataclass(frozen=True)
class RodMaterial:
    """A material for the follower's rod, seat, fork or pin: its density.

    Attributes
    ----------
    key : str
        Look-up key, e.g. ``"c45"``.
    name : str
        Designation and condition.
    density_kg_m3 : float
        ρ [kg/m³].
    source : str
        Where the density comes from.
    """

    key: str
    name: str
    density_kg_m3: float
    source: str


#: Densities of follower materials. Strength is deliberately absent (see the
#: module docstring).
ROD_MATERIALS: dict[str, RodMaterial] = {
    m.key: m for m in (
        RodMaterial("c45", "C45 (1.0503), also hard-chromed C45 piston rod", 7850.0, _SRC_STEEL),
        RodMaterial("42crmo4", "42CrMo4 (1.7225) quenched and tempered", 7840.0,
                    "7.84 g/cm^3: kooz.si 42CrMo4 (1.7225) data sheet, physical properties at ambient temperature "
                    "(single source; steel tables round it to 7850)"),
        RodMaterial("x5crni18_10", "X5CrNi18-10 (1.4301) austenitic stainless", 7900.0,
                    "7.9 kg/dm^3: EN 10088-1 physical properties of 1.4301, as remembered (not retrieved); the "
                    "spring table's 302/304 wire uses the same 7900"),
        RodMaterial("en_aw_6082", "EN AW-6082 aluminium alloy (fork, seat)", 2700.0,
                    "2700 kg/m^3: EN 1999-1-1:2007 §3.2.5 material constants of aluminium, as remembered (not "
                    "retrieved)"),
    )
}


def get_rod_material(key: str | RodMaterial) -> RodMaterial:
    """Look up a follower material of :data:`ROD_MATERIALS` (case, spaces and hyphens ignored).

    Raises
    ------
    UserError
        Unknown key; the one-line message lists the known keys.
    """
    return lookup(ROD_MATERIALS, key, RodMaterial, "follower material",
                  lambda k: k.strip().lower().replace("-", "_").replace(" ", "_"))


def cylinder_mass(diameter_m, length_m, density_kg_m3):
    r"""Mass of a solid cylinder (rod, pin) [kg]: :math:`m = \rho \frac{\pi d^2}{4} L`.

    Parameters
    ----------
    diameter_m : d [m]
    length_m : L [m]
    density_kg_m3 : ρ [kg/m³]
    """
    return density_kg_m3 * math.pi * diameter_m * diameter_m / 4.0 * length_m


def annulus_mass(outer_diameter_m, inner_diameter_m, thickness_m, density_kg_m3):
    r"""Mass of a flat annulus (washer, disc seat, plain ring) [kg].

    Parameters
    ----------
    outer_diameter_m, inner_diameter_m : D_o, D_i [m] (D_i = 0: a solid disc)
    thickness_m : t [m]
    density_kg_m3 : ρ [kg/m³]

    Notes
    -----
    .. math:: m = \rho \frac{\pi}{4}(D_o^2 - D_i^2)\, t
    """
    return density_kg_m3 * math.pi / 4.0 * (outer_diameter_m ** 2 - inner_diameter_m ** 2) * thickness_m


def block_mass(width_m, depth_m, height_m, density_kg_m3):
    r"""Mass of a rectangular block [kg]: :math:`m = \rho\, w\, d\, h`."""
    return density_kg_m3 * width_m * depth_m * height_m


def _positive(name, value):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
        raise UserError(f"follower {name} must be a positive number, got {value!r}")
    return float(value)


def follower_mass_breakdown(*, rod_diameter_m, rod_length_m, roller, seat_outer_diameter_m, seat_inner_diameter_m,
                            seat_thickness_m, rod_material="c45", seat_material="c45", fork_mass_kg=None,
                            fork_block_m=None, fork_material="c45", pin_diameter_m=None, pin_length_m=None,
                            pin_material="c45", spring_wire_diameter_m=None, spring_mean_diameter_m=None,
                            spring_material="chrome_silicon", moving_end_coils=1.0, roller_fill_factor=1.0):
    r"""Mass and inertia of a translating roller follower from its parts.

    Parameters
    ----------
    rod_diameter_m, rod_length_m : float
        Guided rod, a solid cylinder [m].
    roller : str or Roller
        The roller (:func:`balancecam.elements.bearings.get_roller`); its
        catalogue mass is used where the row gives one, else a steel ring
        D × d × B times ``roller_fill_factor``.
    seat_outer_diameter_m, seat_inner_diameter_m, seat_thickness_m : float
        Spring seat, a flat annulus (disc or washer) [m]; inner diameter 0 for
        a solid disc.
    rod_material, seat_material, fork_material, pin_material : str
        Keys of :data:`ROD_MATERIALS`.
    fork_mass_kg : float or None
        A declared fork (clevis) mass [kg], e.g. weighed or from CAD.
    fork_block_m : (width, depth, height) or None
        Else the fork as a solid block [m] (width along the pin, height along
        the follower axis, from the roller axis up): an upper bound, a real
        clevis has a slot for the roller. Exactly one of the two is required.
    pin_diameter_m, pin_length_m : float or None
        Roller pin, a solid cylinder [m]; the diameter defaults to the
        roller's bore, the length to the fork block's width (or three roller
        widths with a declared fork mass). A stud-type roller has no pin: its
        stud is in the catalogue mass.
    spring_wire_diameter_m, spring_mean_diameter_m : float or None
        Spring wire d and mean coil diameter D [m]; None leaves the end coil
        out (and says so).
    spring_material : str
        Spring material key (:func:`balancecam.spring.get_material`) for the
        wire density.
    moving_end_coils : float
        Inactive coils that ride on the seat [-]: 1 for squared or
        squared-and-ground ends (Shigley Table 10-1: two end coils, one per
        end). The active coils' moving third is the dynamics' business
        (:func:`balancecam.mechanism.follower_effective_mass`), not a part.
    roller_fill_factor : float
        Fraction of the solid ring D × d × B that is steel, used only when the
        catalogue gives no mass (1 = upper bound; a 6201 weighs 0.68 of its
        solid ring).

    Returns
    -------
    dict
        ``mass_kg`` (part → kg: rod, seat, fork, pin, roller, end_coil),
        ``total_mass_kg``, ``centroid_m`` (part → position along the follower
        axis from the roller axis), ``inertia_about_roller_axis_kg_m2`` (the
        whole follower), ``roller_spin_inertia_kg_m2`` (the roller's whole
        mass as a ring of radii D/2, d/2 about its own axis: an upper bound,
        only the outer ring and the rolling elements turn), ``basis`` (part → how its mass was obtained) and
        ``assumed`` (list of the assumptions made).

    Raises
    ------
    UserError
        A dimension that is not positive, an inner diameter not below the
        outer, neither or both of the fork inputs, an unknown material or
        roller.

    Notes
    -----
    Masses: rod and pin :func:`cylinder_mass`, seat :func:`annulus_mass`,
    fork :func:`block_mass` (or declared), end coil
    :func:`balancecam.spring.wire_mass` with ``moving_end_coils`` turns.
    Layout along the follower axis (z from the roller axis): roller and pin at
    0, fork centroid at h/2 (h the block height, 0 for a declared mass whose
    shape is unknown), rod from h to h + L, seat at the rod's far end (centroid
    h + L − t/2), end coil on the seat (h + L + d/2). Centroidal moments about
    an axis parallel to the pin: rod :math:`m(3r^2 + L^2)/12`, seat
    :math:`m(3(R_o^2 + R_i^2) + t^2)/12`, block :math:`m(d^2 + h^2)/12`, pin
    and roller :math:`\tfrac12 m(R_o^2 + R_i^2)`, end coil (a thin ring of
    radius D/2 about a diameter) :math:`\tfrac12 m (D/2)^2`; then
    :math:`I = \sum (I_c + m z^2)`.

    References
    ----------
    Volumes and moments of inertia of simple solids: Budynas, R. G.,
    Nisbett, J. K., *Shigley's Mechanical Engineering Design*, 10th ed.,
    McGraw-Hill, 2015, Table A-18; spring end coils: ibid. Table 10-1 and
    Eq. 10-26 (wire mass).
    """
    r = get_roller(roller)
    d_rod, l_rod = _positive("rod_diameter_m", rod_diameter_m), _positive("rod_length_m", rod_length_m)
    seat_od = _positive("seat_outer_diameter_m", seat_outer_diameter_m)
    seat_t = _positive("seat_thickness_m", seat_thickness_m)
    seat_id = float(seat_inner_diameter_m)
    if not (math.isfinite(seat_id) and 0.0 <= seat_id < seat_od):
        raise UserError(f"follower seat_inner_diameter_m must be in [0, seat_outer_diameter_m), got {seat_id!r}")
    if (fork_mass_kg is None) == (fork_block_m is None):
        raise UserError("follower fork: give exactly one of fork_mass_kg (declared) and fork_block_m (width, depth, "
                        "height of a block)")
    rho = {part: get_rod_material(key).density_kg_m3
           for part, key in (("rod", rod_material), ("seat", seat_material), ("fork", fork_material),
                             ("pin", pin_material))}
    assumed: list[str] = []
    fork, w, h = _fork_part(fork_mass_kg, fork_block_m, fork_material, rho["fork"], assumed)
    roller_part = _roller_part(r, roller_fill_factor, assumed)
    pin = _pin_part(r, pin_diameter_m, pin_length_m, pin_material, rho["pin"], w, assumed)
    rod_m = cylinder_mass(d_rod, l_rod, rho["rod"])
    rod = _Part(rod_m, f"solid cylinder {d_rod * 1e3:g} x {l_rod * 1e3:g} mm of {rod_material}", h + 0.5 * l_rod,
                rod_m * (3.0 * (0.5 * d_rod) ** 2 + l_rod * l_rod) / 12.0)
    seat_m = annulus_mass(seat_od, seat_id, seat_t, rho["seat"])
    seat = _Part(seat_m, f"annulus {seat_od * 1e3:g} / {seat_id * 1e3:g} x {seat_t * 1e3:g} mm of {seat_material}",
                 h + l_rod - 0.5 * seat_t,
                 seat_m * (3.0 * ((0.5 * seat_od) ** 2 + (0.5 * seat_id) ** 2) + seat_t ** 2) / 12.0)
    assumed.append("seat at the rod's far end, rod starting at the fork's top")
    parts = {"rod": rod, "seat": seat, "fork": fork, "pin": pin, "roller": roller_part}
    parts["end_coil"] = _end_coil_part(spring_wire_diameter_m, spring_mean_diameter_m, spring_material,
                                       moving_end_coils, h + l_rod, seat.z, assumed)
    return {
        "mass_kg": {p: q.mass for p, q in parts.items()},
        "total_mass_kg": sum(q.mass for q in parts.values()),
        "centroid_m": {p: q.z for p, q in parts.items()},
        "inertia_about_roller_axis_kg_m2": sum(q.inertia_c + q.mass * q.z ** 2 for q in parts.values()),
        "roller_spin_inertia_kg_m2": parts["roller"].inertia_c,
        "basis": {p: q.basis for p, q in parts.items()},
        "assumed": assumed,
    }


@dataclasses.dataclass(frozen=True)
class _Part:
    """One part of the follower: mass [kg], how it was obtained, centroid z from the roller axis [m] and
    centroidal moment about an axis parallel to the pin [kg m²]."""

    mass: float
    basis: str
    z: float
    inertia_c: float


def _fork_part(fork_mass_kg, fork_block_m, fork_material, density, assumed):
    """The fork (clevis), declared or a solid block; also its block width (None if declared) and height [m]."""
    if fork_block_m is None:
        assumed.append("declared fork mass placed at the roller axis (its shape is unknown: no own moment)")
        return _Part(_positive("fork_mass_kg", fork_mass_kg), "declared mass", 0.0, 0.0), None, 0.0
    if len(fork_block_m) != 3:
        raise UserError(f"follower fork_block_m must be (width, depth, height) in m, got {fork_block_m!r}")
    w, dep, h = (_positive("fork_block_m", v) for v in fork_block_m)
    m = block_mass(w, dep, h, density)
    assumed.append("fork as a solid block (upper bound: a clevis has a slot for the roller)")
    return (_Part(m, f"solid block {w * 1e3:g} x {dep * 1e3:g} x {h * 1e3:g} mm of {fork_material}", 0.5 * h,
                  m * (dep * dep + h * h) / 12.0), w, h)


def _roller_part(r, roller_fill_factor, assumed):
    """The roller at the pin's axis: its catalogue mass, else a steel ring times the fill factor."""
    ro, ri = 0.5 * r.outer_diameter_m, 0.5 * r.bore_m
    if r.mass_kg is not None:
        m, basis = r.mass_kg, f"catalogue mass of {r.designation} ({r.maker or 'maker'} row)"
    else:
        m = roller_fill_factor * annulus_mass(r.outer_diameter_m, r.bore_m, r.width_m, 7850.0)
        basis = (f"steel ring {r.outer_diameter_m * 1e3:g} x {r.bore_m * 1e3:g} x {r.width_m * 1e3:g} mm "
                 f"x fill factor {roller_fill_factor:g} (no catalogue mass)")
        assumed.append(f"{r.designation}: no catalogue mass; steel ring x {roller_fill_factor:g}")
    return _Part(m, basis, 0.0, 0.5 * m * (ro * ro + ri * ri))


def _pin_part(r, pin_diameter_m, pin_length_m, pin_material, density, block_width_m, assumed):
    """The roller pin, a solid cylinder (none for a stud-type roller), its defaults said in ``assumed``."""
    if r.mount == "stud":
        assumed.append("stud-type roller: no separate pin")
        return _Part(0.0, "none: the stud of the stud-type roller is the pin (in the catalogue mass)", 0.0, 0.0)
    if pin_diameter_m is None:
        pin_diameter_m = r.bore_m
        assumed.append(f"pin diameter = roller bore {r.bore_m * 1e3:g} mm")
    if pin_length_m is None:
        pin_length_m = block_width_m if block_width_m is not None else 3.0 * r.width_m
        assumed.append(f"pin length {pin_length_m * 1e3:g} mm ("
                       + ("the fork block's width)" if block_width_m is not None else "three roller widths)"))
    d_pin, l_pin = _positive("pin_diameter_m", pin_diameter_m), _positive("pin_length_m", pin_length_m)
    m = cylinder_mass(d_pin, l_pin, density)
    return _Part(m, f"solid cylinder {d_pin * 1e3:g} x {l_pin * 1e3:g} mm of {pin_material}", 0.0,
                 0.5 * m * (0.5 * d_pin) ** 2)


def _end_coil_part(wire_d, mean_d, material, moving_end_coils, seat_face_z, seat_z, assumed):
    """The spring's inactive coils riding on the seat (face at ``seat_face_z``), or none without a spring."""
    if wire_d is None or mean_d is None:
        assumed.append("spring end coil left out")
        return _Part(0.0, "not included (no spring geometry given)", seat_z, 0.0)
    d_w = _positive("spring_wire_diameter_m", wire_d)
    d_m = _positive("spring_mean_diameter_m", mean_d)
    coils = float(moving_end_coils)
    if not (math.isfinite(coils) and coils >= 0.0):
        raise UserError(f"follower moving_end_coils must be >= 0, got {moving_end_coils!r}")
    m = float(sp.wire_mass(d_w, d_m, coils, sp.get_material(material).density_kg_m3))
    return _Part(m, f"{coils:g} inactive coil(s) of {d_w * 1e3:g} mm {material} wire on "
                    f"D {d_m * 1e3:g} mm (Shigley Eq. 10-26)", seat_face_z + 0.5 * d_w, 0.5 * m * (0.5 * d_m) ** 2)
