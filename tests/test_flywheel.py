"""The flywheel the mechanism replaces: closed forms, a quadrature, the problem's own gear figures, and the
equivalent inertia of a written design folder recomputed from its velocity.csv alone."""

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from balancecam import flywheel as fw
from balancecam.errors import ProblemError, UserError
from balancecam.problem import load_problem, problem_from_dict

ROOT = Path(__file__).resolve().parents[1]
GRID = np.arange(1440) * 4 * math.pi / 1440   # a four-stroke cycle, 0.5°
WBAR = 1500 * math.pi / 30


def sine_torque(t, w):
    return 20.0 * np.sin(2.0 * t)   # [N m], speed-independent, zero mean


# ---------------------------------------------------------------------------
# the equivalent flywheel
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("inertia", [0.02, 0.05, 0.2, 1.0])
def test_small_fluctuations_scale_as_one_over_inertia(inertia):
    # T = A sin 2θ: W(θ) = (A/2)(1 − cos 2θ), so δω ≈ (W − W̄)/(I ω̄) and σ = (A/2)/(√2 I ω̄) (closed
    # form, Shigley 10th ed. §16-12's I = ΔE/(C_s ω²) for the std). The neglected terms are second order,
    # (δω/ω̄)² ≤ (A/2/(I ω̄²))² = 4e-4 at I = 0.02, and the 0.5° trapezoid adds ~3e-5: 5e-4.
    closed = 10.0 / (math.sqrt(2) * inertia * WBAR)
    assert fw.speed_std(GRID, sine_torque, inertia, WBAR) == pytest.approx(closed, rel=5e-4)


def test_equivalent_inertia_meets_its_target_and_the_closed_form():
    I0 = 0.05
    s0 = fw.speed_std(GRID, sine_torque, I0, WBAR)
    for target in (0.5 * s0, 0.2 * s0, 1.5 * s0):   # add, add more, remove
        dI = fw.equivalent_inertia(GRID, sine_torque, I0, WBAR, target)
        # the root itself: Brent's xtol of 1e-9 kg m² on a slope of ~σ/I ≈ 20 rad/s per kg m²
        assert fw.speed_std(GRID, sine_torque, I0 + dI, WBAR) == pytest.approx(target, rel=1e-6)
        # against the 1/I closed form: the 5e-4 of the test above, on both ends
        assert dI == pytest.approx(fw.small_fluctuation_inertia(s0, I0, target), rel=2e-3, abs=1e-6)
    assert fw.equivalent_inertia(GRID, sine_torque, I0, WBAR, 1.5 * s0) < 0   # a larger std: inertia removed


def test_equivalent_inertia_for_the_cyclic_irregularity():
    # δ = (ω_max − ω_min)/ω̄ ≈ (W_max − W_min)/(I ω̄²) = A/(I ω̄²) for the sine: the inertia that halves δ
    # doubles I (closed form, to the same second order as above)
    I0 = 0.05
    d0 = fw.speed_std(GRID, sine_torque, I0, WBAR, statistic="fluctuation")
    assert d0 == pytest.approx(20.0 / (I0 * WBAR**2), rel=5e-3)
    dI = fw.equivalent_inertia(GRID, sine_torque, I0, WBAR, 0.5 * d0, statistic="fluctuation")
    assert dI == pytest.approx(I0, rel=5e-3)


def test_unreachable_target_is_an_error():
    with pytest.raises(ValueError, match="not reached"):
        fw.equivalent_inertia(GRID, sine_torque, 0.05, WBAR, 1e3)   # needs removing more than half


# ---------------------------------------------------------------------------
# mass, size, stress
# ---------------------------------------------------------------------------

def test_thin_ring_hoop_stress_from_the_half_ring_force_balance():
    # Independent: the centrifugal force on half a ring, ∫₀^π ρ A r ω² r sin φ dφ, is held by the two cut
    # sections, 2 σ A; the quadrature (4001 points) is exact to 1e-7.
    rho, r, w, A = 7850.0, 0.12, 452.0, 1e-4
    phi = np.linspace(0.0, math.pi, 4001)
    force = np.trapezoid(rho * A * r * w**2 * r * np.sin(phi), phi)
    assert fw.rim_hoop_stress(rho, r, w) == pytest.approx(force / (2 * A), rel=1e-7)
    # the burst radius is where that stress reaches the allowable
    assert fw.rim_hoop_stress(rho, fw.burst_radius(88.75e6, rho, w), w) == pytest.approx(88.75e6, rel=1e-12)


def test_envelope_inertia_is_the_solid_disc_by_quadrature():
    # ∫₀^R ρ w 2π ρ' ρ'² dρ' (rings of radius ρ'), Simpson-exact for the quartic
    rho, R, width = 7200.0, 0.15, 0.03
    r = np.linspace(0.0, R, 2001)
    ring = rho * width * 2 * math.pi * r**3
    assert fw.envelope_inertia(rho, R, width) == pytest.approx(np.trapezoid(ring, r), rel=1e-6)
    # a thin rim holds a given inertia with half the disc's mass
    assert fw.rim_mass(0.06, R) == pytest.approx(0.5 * fw.disc_mass(0.06, R), rel=1e-12)


def test_gear_blanks_match_the_problem_files_own_gear_inertias():
    # problems/gx120_optimal.toml [mechanism.inertia]: "Module-3 gears: a 20-tooth (60 mm) gear on the crank
    # and a 40-tooth (120 mm) gear carrying the cam, 15 mm steel discs" = 1.5e-4 and 2.4e-3 kg m², worked by
    # hand by the file's author to two significant figures (so 1 %).
    p = load_problem(ROOT / "problems" / "gx120_optimal.toml")
    g = p.mechanism.gears
    crank = fw.gear_blank(g.module_m, g.crank_teeth, g.face_width_m, 0.0)
    cam = fw.gear_blank(g.module_m, g.cam_teeth, g.face_width_m, 0.0)
    assert crank["pitch_diameter_m"] == pytest.approx(0.060, rel=1e-12)
    assert crank["inertia_kg_m2"] == pytest.approx(p.mechanism.inertia.crank_side_kg_m2, rel=0.01)
    assert cam["inertia_kg_m2"] == pytest.approx(p.mechanism.inertia.cam_side_kg_m2, rel=0.01)
    # a bore takes ρ F π d_b²/4 away
    bored = fw.gear_blank(g.module_m, g.cam_teeth, g.face_width_m, 0.017)
    assert cam["mass_kg"] - bored["mass_kg"] == pytest.approx(7850 * 0.015 * math.pi * 0.017**2 / 4, rel=1e-12)


def test_friction_power_of_a_four_stroke_at_1500_rpm():
    # 1500 rpm, two crank turns per cycle: 12.5 cycles per second (arithmetic)
    assert fw.cycles_per_second(WBAR, 2.0) == pytest.approx(12.5, rel=1e-12)
    assert fw.friction_power(2.8, WBAR, 2.0) == pytest.approx(35.0, rel=1e-12)


def test_tables_have_sources():
    for table in (fw.FLYWHEEL_MATERIALS, fw.SPEED_FLUCTUATION_CLASSES):
        for row in table.values():
            assert row.source
    with pytest.raises(UserError, match="known"):
        fw.get_material("unobtainium")


# ---------------------------------------------------------------------------
# the config: targets and the flywheel variable's derived bounds
# ---------------------------------------------------------------------------

def _optimal_with(**tables):
    import tomllib

    data = tomllib.loads((ROOT / "problems" / "gx120_optimal.toml").read_text())
    for path, value in tables.items():
        d = data
        *head, last = path.split("__")
        for k in head:
            d = d.setdefault(k, {})
        d[last] = value
    return problem_from_dict(data, name="t", path=ROOT / "problems" / "gx120_optimal.toml")


def test_a_target_objective_needs_a_target():
    with pytest.raises(ProblemError, match="needs a target"):
        _optimal_with(design__targets__objective="added_mass")
    with pytest.raises(ProblemError, match="not both"):
        _optimal_with(design__targets__speed_fluctuation_class="ac_generator_direct",
                      design__targets__max_speed_fluctuation=0.02)
    p = _optimal_with(design__targets__speed_fluctuation_class="ac_generator_direct",
                      design__targets__objective="added_mass")
    assert p.design.targets.speed_fluctuation_limit == fw.SPEED_FLUCTUATION_CLASSES["ac_generator_direct"].coefficient


def test_flywheel_variable_bounds_are_derived_from_the_flywheel_section():
    from balancecam.optimize.solve import design_variables

    v = design_variables(load_problem(ROOT / "problems" / "gx120_optimal.toml"))["flywheel_inertia_kg_m2"]
    assert v.fixed and v.value == 0.0
    # lower: half of Table 3's 0.01349 kg m² flywheel; upper: a steel disc of 120 mm x 30 mm (burst radius
    # 235 mm at 3600 rpm x 1.2 with S355 / 4 is not binding)
    assert v.lower == pytest.approx(-0.5 * 0.01349, rel=1e-12)
    assert v.upper == pytest.approx(0.5 * 7850 * math.pi * 0.12**4 * 0.03, rel=1e-12)
    # a slow-to-burst material at a large radius: the burst radius binds
    p = _optimal_with(flywheel__material="grey_iron_gjl250", flywheel__max_radius_m=0.5, flywheel__safety_factor=10.0)
    r_burst = math.sqrt(19.5e6 / 7200.0) / (3600 * math.pi / 30 * 1.2)
    assert design_variables(p)["flywheel_inertia_kg_m2"].upper == pytest.approx(
        fw.envelope_inertia(7200.0, r_burst, 0.03), rel=1e-12)
    with pytest.raises(UserError, match="flywheel_inertia_kg_m2"):
        design_variables(_optimal_with(design__variables__flywheel_inertia_kg_m2={"value": 1.0, "upper": 2.0}))


# ---------------------------------------------------------------------------
# a design folder: the equivalent flywheel recomputed from velocity.csv alone
# ---------------------------------------------------------------------------

def _csv_equivalent_inertia(folder: Path) -> float:
    """ΔI from the folder's velocity.csv torque and design.json's engine inertia, speed and residual.

    Written here independently of balancecam.dynamics: the torque is held at its tabulated values (the
    engine torque at the design's speed profile), E(θ) is its trapezoid work about the mean, ω = √(2(E₀ + E)/I)
    with E₀ set so the crank-angle mean of ω is the nominal speed, and I is found where σ_ω equals the
    record's residual.
    """
    with open(folder / "velocity.csv") as fh:
        rows = list(csv.DictReader(fh))
    theta = np.radians([float(r["crank_angle_deg"]) for r in rows])
    T = np.array([float(r["engine_torque_Nm"]) for r in rows])
    rec = json.loads((folder / "design.json").read_text())
    wbar = rec["engine"]["speed_rpm"] * math.pi / 30
    h = theta[1] - theta[0]
    Tc = T - T.mean()
    E = np.concatenate([[0.0], np.cumsum(0.5 * h * (Tc[:-1] + Tc[1:]))])

    def std(I):
        mean = lambda E0: np.mean(np.sqrt(2 * (E0 + E) / I)) - wbar  # noqa: E731
        lo = -E.min() + 1e-12
        E0 = brentq(mean, lo, lo + 2 * I * wbar**2)
        return np.std(np.sqrt(2 * (E0 + E) / I))

    target = rec["flywheel"]["residual_velocity_std_rad_s"]
    I_engine = rec["flywheel"]["engine_inertia_kg_m2"]
    I_total = brentq(lambda I: std(I) - target, I_engine, 100 * I_engine, xtol=1e-12)
    return I_total - I_engine


def test_equivalent_inertia_of_a_design_folder_from_its_velocity_csv(coarse_design, tmp_path):
    # The record's ΔI comes from balancecam.dynamics.periodic_speed with the speed-dependent engine torque;
    # the CSV's torque is the engine's at the balanced speed profile, frozen. The two differ by the
    # reciprocating-inertia torque's change with the speed swing (δω/ω̄ ≈ 1 %): 3 % (the done-when's).
    import copy

    from balancecam.record import write_design

    d = coarse_design
    write_design(tmp_path, d.problem, d.outcome.mechanism, d.outcome.evaluation, copy.deepcopy(d.record), plots=False,
                 cut_files=False)
    rec = d.record["flywheel"]
    assert _csv_equivalent_inertia(tmp_path) == pytest.approx(rec["equivalent"]["added_inertia_kg_m2"], rel=0.03)
    # the record's figures: its residual, the mechanism's parts adding up, friction power = loss x 12.5 Hz
    assert rec["residual_velocity_std_rad_s"] == d.record["metrics"]["residual_velocity_std_rad_s"]
    parts = rec["mechanism"]["parts_kg"]
    assert parts["total_kg"] == pytest.approx(sum(v for k, v in parts.items() if k != "total_kg"), rel=1e-12)
    for row in rec["mechanism"]["by_speed"]:
        assert row["friction_power_W"] == pytest.approx(
            row["friction_loss_J_per_cycle"] * row["speed_rpm"] / 60 / 2, rel=1e-12)
    # at the operating speed the constant-speed loss is the periodic one within the speed swing's effect (1 %)
    op = next(r for r in rec["mechanism"]["by_speed"] if r["speed_rpm"] == d.record["engine"]["speed_rpm"])
    assert op["friction_loss_J_per_cycle"] == pytest.approx(rec["mechanism"]["friction_loss_J_per_cycle"], rel=0.01)
    assert rec["lighter"] in ("mechanism", "flywheel") and "lighter by" in rec["verdict"]


def test_the_shipped_gx120_optimal_record_against_its_velocity_csv():
    # The done-when on results/gx120_optimal (regenerated by scripts/regenerate_results.py): the same
    # independent computation, 3 %.
    folder = ROOT / "results" / "gx120_optimal"
    rec = json.loads((folder / "design.json").read_text())
    assert "flywheel" in rec, "results/gx120_optimal predates the flywheel comparison: regenerate it"
    eq = rec["flywheel"]["equivalent"]
    assert _csv_equivalent_inertia(folder) == pytest.approx(eq["added_inertia_kg_m2"], rel=0.03)
    speeds = {row["speed_rpm"]: row["friction_power_W"] for row in rec["flywheel"]["mechanism"]["by_speed"]}
    assert {1500.0, 3600.0} <= set(speeds)
    assert eq["rim_mass_kg"] > 0 and rec["flywheel"]["mechanism"]["mass_kg"] > 0


def test_a_design_no_smoother_than_the_engine_gets_no_equivalent_flywheel(coarse_design):
    # a residual far above the engine alone (50 rad/s against ~3.7) is not reached even by removing half the
    # inertia: the record says so instead of failing the solve, and the report shows the verdict alone
    import dataclasses

    from balancecam.flywheel_study import flywheel_record
    from balancecam.report import flywheel_blocks

    out = coarse_design.outcome
    ev = dataclasses.replace(out.evaluation, metrics={**out.evaluation.metrics, "residual_velocity_std_rad_s": 50.0})
    rec = flywheel_record(coarse_design.problem, out.mechanism, ev, out.cycle, transients=False)
    assert rec["equivalent"] is None and rec["lighter"] is None
    assert rec["verdict"].startswith("No flywheel compares")
    assert rec["mechanism"]["mass_kg"] > 0
    blocks = []
    flywheel_blocks(blocks, rec, Path("."))
    assert [b[0] for b in blocks] == ["h2", "p"]
