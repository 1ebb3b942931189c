"""The thesis' design (§4.3–4.6) rebuilt and simulated: compare with the thesis' figures."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from balancecam.problem import load_problem
from balancecam.seed import construction_record, seed_design

PROBLEM = Path(__file__).resolve().parents[1] / "problems" / "gx120_seed_design.toml"


@pytest.fixture(scope="module")
def seed():
    return seed_design(load_problem(PROBLEM))


def test_stock_speed_std_near_the_thesis(seed):
    # §4.5.1: 3.74 rad/s measured stock, 3.58 with the mechanism's inertia; the
    # engine model is calibrated to 3.67 (docs/engine.md). 5 % of the band covers
    # the model/measurement gap the thesis itself shows (3.58–3.74).
    m = seed.evaluation.metrics
    assert 3.58 * 0.95 <= m["stock_velocity_std_rad_s"] <= 3.74 * 1.05


def test_thesis_mechanism_reduces_speed_std_like_the_thesis(seed):
    # §4.6: 1.56 rad/s simulated and 2.07 rad/s measured with the mechanism.
    # Our simulation of the same construction must land in that span (±10 %:
    # the engine torque differs from the measured one the thesis designed on).
    m = seed.evaluation.metrics
    assert 1.56 * 0.9 <= m["residual_velocity_std_rad_s"] <= 2.07 * 1.1
    # amplitude: 11.08 → 6.30 measured (§4.5.2), 5.54 simulated
    assert 5.54 * 0.9 <= m["residual_velocity_amplitude_rad_s"] <= 6.30 * 1.2


def test_construction_is_consistent_with_base_circle_preload(seed):
    # With the preload at the smallest pitch radius the spring never drops below it
    # (up to the Euler step), and the closure error is reported, not hidden.
    rec = construction_record(seed)
    np.testing.assert_allclose(rec["min_spring_force_N"], 242.0, rtol=1e-6)
    assert math.isfinite(rec["closure_error_m"])


def test_thesis_spring_fails_fatigue_and_stress(seed):
    # A finding, not a target: the Table 6 spring (4 mm music wire, 27 mm mean
    # diameter) is far above its allowable stress at the forces this cam needs.
    c = seed.evaluation.constraints
    assert not c["spring_fatigue_safety_factor"]["satisfied"]
    assert c["spring_max_shear_stress_Pa"]["value"] > c["spring_max_shear_stress_Pa"]["limit"]


def test_preload_study_runs_each_preload(seed):
    got = [row["preload_N"] for row in seed.preload_study]
    assert got == [121.0, 242.0, 363.0]
    stds = [row["residual_velocity_std_rad_s"] for row in seed.preload_study]
    assert all(s < seed.evaluation.metrics["stock_velocity_std_rad_s"] for s in stds)


def test_design_seed_cli_writes_the_design_folder(tmp_path):
    from balancecam.cli import main

    out = tmp_path / "seed"
    assert main(["design-seed", str(PROBLEM), "--out", str(out)]) == 0
    rec = json.loads((out / "design.json").read_text())
    for key in ("stock_velocity_std_rad_s", "residual_velocity_std_rad_s", "friction_loss_J_per_cycle"):
        assert key in rec["metrics"]
    header = (out / "profile.csv").read_text().splitlines()[0].split(",")
    assert header == ["cam_angle_deg", "crank_angle_deg", "lift_m", "pitch_radius_m", "pressure_angle_deg",
                      "curvature_radius_m", "cam_x_m", "cam_y_m"]
    vel = (out / "velocity.csv").read_text().splitlines()[0].split(",")
    assert vel == ["crank_angle_deg", "engine_torque_Nm", "mechanism_torque_Nm", "omega_stock_rad_s",
                   "omega_balanced_rad_s"]
    assert (out / "preload_study.csv").exists() and (out / "cam.dxf").exists()
