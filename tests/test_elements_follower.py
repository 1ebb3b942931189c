"""Tests of balancecam.elements.follower: the follower's mass and inertia from its parts.

Outside values: closed-form volumes and moments of inertia of cylinders, annuli, blocks and
thin rings (Shigley 10th ed. Table A-18), worked here by hand with the numbers written out;
the 6201's catalogue mass (0.037 kg: SKF table, URB General Technical Catalog No. 011) against
its solid-ring volume; the spring end coil against balancecam.spring.wire_mass per coil; and
issue 22's review estimate for the shipped design (rod 0.14, seat 0.14, end coil 0.10 kg, total
about 0.50 kg). Tolerances: 1e-12 for the same algebra done twice, the rounding of the
review's figures (two decimals) for its estimate.
"""

import math

import numpy as np
import pytest

from balancecam import spring as sp
from balancecam.elements import bearings as b
from balancecam.elements import follower as f
from balancecam.errors import UserError

#: The shipped gx120_optimal follower as the review describes it: 12 mm C45 rod, 6201 roller on a 12 mm pin,
#: a steel spring seat for the 66.2 mm spring, a 9.5 mm chrome-silicon spring of 56.673 mm mean diameter.
SHIPPED = dict(rod_diameter_m=0.012, rod_length_m=0.158, roller="6201-2RSH", seat_outer_diameter_m=0.068,
               seat_inner_diameter_m=0.012, seat_thickness_m=0.005, fork_mass_kg=0.06, pin_diameter_m=0.012,
               pin_length_m=0.024, spring_wire_diameter_m=0.0095, spring_mean_diameter_m=0.056673)


def test_part_masses_by_hand():
    # rod 12 x 158 mm steel: 7850 * pi/4 * 0.012^2 * 0.158 = 0.14027 kg
    np.testing.assert_allclose(f.cylinder_mass(0.012, 0.158, 7850.0), 7850 * 0.7853981634 * 1.44e-4 * 0.158,
                               rtol=1e-9)
    # seat 68/12 x 5 mm steel: 7850 * pi/4 * (4.624e-3 - 1.44e-4) * 5e-3 = 0.13810 kg
    np.testing.assert_allclose(f.annulus_mass(0.068, 0.012, 0.005, 7850.0), 0.1381044, rtol=1e-6)
    # block 20 x 30 x 40 mm aluminium: 2700 * 2.4e-5 = 0.0648 kg
    np.testing.assert_allclose(f.block_mass(0.02, 0.03, 0.04, 2700.0), 0.0648, rtol=1e-12)


def test_6201_catalogue_mass_against_its_solid_ring():
    # the 6201's published 0.037 kg is 68 % of a solid steel ring 32 x 12 x 10 mm (0.05426 kg): a ball bearing is
    # hollow between its rings, so the catalogue value must lie well below the solid ring and above half of it
    r = b.get_roller("6201-2RSH")
    solid = f.annulus_mass(r.outer_diameter_m, r.bore_m, r.width_m, 7850.0)
    np.testing.assert_allclose(solid, 7850 * 0.7853981634 * (0.032 ** 2 - 0.012 ** 2) * 0.010, rtol=1e-9)   # 0.054255
    assert r.mass_kg == 0.037 and 0.5 * solid < r.mass_kg < 0.8 * solid
    # without a catalogue mass the breakdown falls back on the ring times the fill factor, and says so
    nomass = "6000-2RSH"
    out = f.follower_mass_breakdown(**{**SHIPPED, "roller": nomass, "roller_fill_factor": 0.68})
    ring = b.get_roller(nomass)
    np.testing.assert_allclose(out["mass_kg"]["roller"],
                               0.68 * f.annulus_mass(ring.outer_diameter_m, ring.bore_m, ring.width_m, 7850.0),
                               rtol=1e-12)
    assert "fill factor" in out["basis"]["roller"] and any("no catalogue mass" in a for a in out["assumed"])


def test_shipped_follower_adds_up_to_the_reviews_half_kilogram():
    out = f.follower_mass_breakdown(**SHIPPED)
    m = out["mass_kg"]
    # issue 22: rod 0.14, spring seat 0.14, moving end coil 0.10 kg (two decimals), total about 0.50 kg
    np.testing.assert_allclose([m["rod"], m["seat"], m["end_coil"]], [0.14, 0.14, 0.10], atol=0.005)
    np.testing.assert_allclose(out["total_mass_kg"], 0.50, atol=0.01)
    np.testing.assert_allclose(out["total_mass_kg"], sum(m.values()), rtol=1e-12)
    assert m["roller"] == 0.037 and "catalogue" in out["basis"]["roller"]
    # the problem file's assumed 0.16 kg is a third of it
    assert out["total_mass_kg"] > 3 * 0.16
    # one end coil is the spring's active mass divided by its active coils (7 active coils in the shipped spring)
    active = sp.wire_mass(0.0095, 0.056673, 7.0, 7850.0)
    np.testing.assert_allclose(m["end_coil"], active / 7.0, rtol=1e-12)


def test_inertia_about_the_roller_axis_by_hand():
    # a declared-mass fork at the axis, a 6201 on a 12 x 24 mm pin, rod 12 x 158 from z = 0 (no fork block):
    out = f.follower_mass_breakdown(**SHIPPED)
    m, z = out["mass_kg"], out["centroid_m"]
    rod = m["rod"] * (3 * 0.006 ** 2 + 0.158 ** 2) / 12 + m["rod"] * 0.079 ** 2
    seat = m["seat"] * (3 * (0.034 ** 2 + 0.006 ** 2) + 0.005 ** 2) / 12 + m["seat"] * (0.158 - 0.0025) ** 2
    coil = 0.5 * m["end_coil"] * (0.056673 / 2) ** 2 + m["end_coil"] * (0.158 + 0.00475) ** 2
    pin = 0.5 * m["pin"] * 0.006 ** 2
    roller = 0.5 * 0.037 * (0.016 ** 2 + 0.006 ** 2)
    np.testing.assert_allclose(out["inertia_about_roller_axis_kg_m2"], rod + seat + coil + pin + roller, rtol=1e-12)
    np.testing.assert_allclose(out["roller_spin_inertia_kg_m2"], roller, rtol=1e-12)
    assert z["rod"] == 0.079 and z["roller"] == 0.0
    # a fork block shifts the rod by the block height h and adds the block: m (d^2 + h^2)/12 + m (h/2)^2
    blk = f.follower_mass_breakdown(**{**SHIPPED, "fork_mass_kg": None, "fork_block_m": (0.024, 0.02, 0.03)})
    np.testing.assert_allclose(blk["mass_kg"]["fork"], 7850 * 0.024 * 0.02 * 0.03, rtol=1e-12)
    np.testing.assert_allclose(blk["centroid_m"]["rod"], 0.03 + 0.079, rtol=1e-12)
    assert blk["inertia_about_roller_axis_kg_m2"] > out["inertia_about_roller_axis_kg_m2"]
    assert any("solid block" in a for a in blk["assumed"])


def test_stud_type_roller_has_no_pin_and_assumptions_are_reported():
    out = f.follower_mass_breakdown(**{**SHIPPED, "roller": "NBS KR 32 PP", "pin_diameter_m": None,
                                       "pin_length_m": None})
    assert out["mass_kg"]["pin"] == 0.0 and out["mass_kg"]["roller"] == 0.098
    assert any("stud" in a for a in out["assumed"])
    yoke = f.follower_mass_breakdown(**{**SHIPPED, "roller": "NATR12-PP", "pin_diameter_m": None,
                                        "pin_length_m": None})
    # the default pin: the roller's bore, three roller widths long
    np.testing.assert_allclose(yoke["mass_kg"]["pin"], f.cylinder_mass(0.012, 3 * 0.014, 7850.0), rtol=1e-12)
    assert any("pin diameter" in a for a in yoke["assumed"])
    nospring = f.follower_mass_breakdown(**{**SHIPPED, "spring_wire_diameter_m": None})
    assert nospring["mass_kg"]["end_coil"] == 0.0 and any("end coil left out" in a for a in nospring["assumed"])


def test_materials_and_bad_input():
    for key, mat in f.ROD_MATERIALS.items():
        assert mat.key == key and mat.source and 2000 < mat.density_kg_m3 < 8000
    assert f.get_rod_material("42CrMo4").density_kg_m3 == 7840.0
    alu = f.follower_mass_breakdown(**{**SHIPPED, "seat_material": "en-aw-6082"})
    np.testing.assert_allclose(alu["mass_kg"]["seat"], f.annulus_mass(0.068, 0.012, 0.005, 2700.0), rtol=1e-12)
    with pytest.raises(UserError, match="unknown follower material 'brass'"):
        f.follower_mass_breakdown(**{**SHIPPED, "rod_material": "brass"})
    with pytest.raises(UserError, match="exactly one of fork_mass_kg"):
        f.follower_mass_breakdown(**{**SHIPPED, "fork_block_m": (0.02, 0.02, 0.02)})
    with pytest.raises(UserError, match="rod_length_m must be a positive number"):
        f.follower_mass_breakdown(**{**SHIPPED, "rod_length_m": -0.1})
    with pytest.raises(UserError, match="seat_inner_diameter_m"):
        f.follower_mass_breakdown(**{**SHIPPED, "seat_inner_diameter_m": 0.07})
    assert math.isfinite(f.follower_mass_breakdown(**SHIPPED)["total_mass_kg"])
