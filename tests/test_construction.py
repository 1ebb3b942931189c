"""The thesis' construction as an NLP lift family.

Sources of the independent values: the moving average of 12 values is MATLAB's
``movmean`` as :func:`balancecam.cam.moving_average_matrix` writes it (an
explicit averaging matrix, no Fourier factor); the construction is
:func:`balancecam.construction.thesis_cam` / ``design-seed`` (Eq. 102–111 as a loop);
the problem is problems/gx120_seed_design.toml (thesis Tables 6–7, §4.3.1).
"""

import math
import tomllib
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from balancecam import cam
from balancecam.construction import construction_lift, construction_residuals
from balancecam.engine.model import run_engine
from balancecam.errors import UserError
from balancecam.optimize.solve import solve_problem
from balancecam.problem import load_problem, problem_from_dict
from balancecam.seed import seed_design

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
SEED = PROBLEMS / "gx120_seed_design.toml"


@pytest.fixture(scope="module")
def seed():
    problem = load_problem(SEED)
    cycle = run_engine(problem.engine, base_dir=problem.base_dir)
    return problem, cycle, seed_design(problem, cycle)


@pytest.mark.parametrize("points", [2, 4, 6, 12, 18, 24])
def test_continuous_window_is_the_movmean_at_even_integers(points):
    x = np.random.default_rng(16).normal(size=72)
    np.testing.assert_allclose(cam.smooth_moving_average(x, float(points)),
                               cam.moving_average(x, points, "periodic"), rtol=0, atol=1e-12)


def test_continuous_window_numpy_equals_casadi_and_is_smooth():
    x = np.sin(np.arange(72) / 5.0) + 0.3 * np.cos(np.arange(72) * 1.7)
    p = ca.SX.sym("p")
    f = ca.Function("f", [p], [cam.smooth_moving_average(x, p)])
    for w in (1.0, 7.3, 12.0, 20.5):
        np.testing.assert_allclose(np.asarray(f(w)).ravel(), cam.smooth_moving_average(x, w), rtol=0, atol=1e-13)
    # one point is no smoothing (up to the dropped Nyquist term, absent from this x's half-step shift)
    np.testing.assert_allclose(cam.moving_average_factor(5, 1.0, 72), 1.0, rtol=1e-15)
    # the factor is the box of p steps over the one-step box (cam.smoothing_factor)
    step = 2 * math.pi / 72
    np.testing.assert_allclose(cam.moving_average_factor(5, 8.5, 72),
                               cam.smoothing_factor(5, 8.5 * step) / cam.smoothing_factor(5, step), rtol=1e-12)


def test_construction_function_is_thesis_cam(seed):
    problem, cycle, sd = seed
    m = sd.mechanism
    t = cycle.total_Nm[::20]  # the 0.5° engine at the construction's 10° points
    out = construction_lift(t, 12, m.rate_N_per_m, m.preload_N, cycle.gear_ratio, 10.0, "thesis")
    np.testing.assert_allclose(out["lift_m"], sd.construction.lift_m, rtol=0, atol=1e-12)
    np.testing.assert_allclose(out["closure_error_m"], sd.construction.closure_error_m, rtol=1e-9)
    np.testing.assert_allclose(out["knots_m"], sd.construction.lift_law.params, rtol=0, atol=1e-12)
    np.testing.assert_allclose(construction_residuals(out["lift_m"], out["torque_cam_Nm"], m.rate_N_per_m,
                                                      m.preload_N, out["cam_step_rad"]), 0.0, atol=1e-12)
    energy = construction_lift(t, 12, m.rate_N_per_m, m.preload_N, cycle.gear_ratio, 10.0, "energy")
    np.testing.assert_allclose(energy["torque_cam_Nm"][:-1], 2.0 * np.asarray(out["torque_cam_Nm"][:-1]), rtol=1e-12)


def test_construction_numpy_equals_casadi(seed):
    _, cycle, sd = seed
    t = cycle.total_Nm[::20]
    p, k, P = ca.SX.sym("p"), ca.SX.sym("k"), ca.SX.sym("P")
    sym = construction_lift(t, p, k, P, 2.0, 10.0, "energy")
    f = ca.Function("f", [p, k, P], [ca.vertcat(*sym["knots_m"]), sym["closure_error_m"]])
    for args in ((12.0, 24.2e3, 647.3), (9.4, 15e3, 900.0)):
        knots, closure = f(*args)
        num = construction_lift(t, *args, 2.0, 10.0, "energy")
        np.testing.assert_allclose(np.asarray(knots).ravel(), num["knots_m"], rtol=0, atol=1e-14)
        np.testing.assert_allclose(float(closure), num["closure_error_m"], rtol=1e-12)


def test_construction_never_closes_by_itself(seed):
    # P c + k c²/2 = k/2 Σ Δs² (docs/design.md): the closure of the forward Euler is positive
    _, cycle, sd = seed
    m = sd.mechanism
    out = construction_lift(cycle.total_Nm[::20], 12, m.rate_N_per_m, m.preload_N, 2.0, 10.0, "thesis")
    s, c = np.asarray(out["lift_m"]), out["closure_error_m"]
    np.testing.assert_allclose(m.preload_N * c + 0.5 * m.rate_N_per_m * c * c,
                               0.5 * m.rate_N_per_m * np.sum(np.diff(s) ** 2), rtol=1e-9)
    assert c > 0


def _thesis_as_nlp(preload_at_zero_lift_N):
    """problems/gx120_construction.toml held at the thesis' construction: its spring rate, preload, window, convention.

    The thesis' 8 mm roller (625-2RSH: the 6201's 16 mm would undercut this
    cam) and the measured 24.2 kN/m (``rate_N_per_m`` overrides Eq. 47, so the
    coil geometry only carries the stresses). The limits the thesis' design
    fails (30.8° pressure angle; the 625's static rating and life) are
    loosened and only the operating speed is checked, so the NLP has a
    feasible point: with the construction's variables fixed its optimum is the
    construction itself.
    """
    path = PROBLEMS / "gx120_construction.toml"
    data = tomllib.loads(path.read_text())
    fixed = lambda v: {"lower": v, "upper": v, "value": v, "fixed": True}
    data["mechanism"]["roller"]["bearing"] = "625-2RSH"
    data["mechanism"]["spring"]["rate_N_per_m"] = 24200.0
    d = data["design"]
    d["lift"].update(torque_convention="thesis", max_harmonic=0)
    d["variables"]["smoothing_window_deg"] = fixed(120.0)
    d["variables"]["preload_N"] = fixed(preload_at_zero_lift_N)
    d["constraints"].update(min_speed_rpm=0.0, max_speed_rpm=0.0, max_pressure_angle_deg=35.0, min_surge_ratio=0.0,
                            min_roller_life_h=0.0, roller_static_safety_factor=0.3, contact_safety_factor=0.5,
                            limit_margin=0.0)
    d["discrete"] = {"enabled": False}
    # the NLP's grid on the construction's own 10° points (the construction does not depend on it, and
    # the check's 0.5° engine is design-seed's): 6.7 s against 25 s on the shipped 2° grid, the same lift
    d["solver"]["grid_step_deg"] = 10.0
    return problem_from_dict(data, name="thesis_as_nlp", path=path)


def test_construction_family_at_thesis_spring_and_window_reproduces_design_seed(seed):
    # the NLP's construction family with the thesis' spring (24.2 kN/m measured,
    # 242 N at the base circle = 647 N at zero lift), window (12 x 10°) and convention gives
    # design-seed's lift within 0.05 mm: same construction, two codes
    _, _, sd = seed
    out = solve_problem(_thesis_as_nlp(sd.mechanism.preload_N), progress=False)
    assert out.status == "optimal", out.nlp.conflicts
    np.testing.assert_allclose(out.nlp.out["rate_N_per_m"], 24.2e3, rtol=1e-12)
    phi = 2 * math.pi * np.arange(3600) / 3600
    mine, theirs = out.mechanism.lift(phi)[0], sd.mechanism.lift(phi)[0]
    np.testing.assert_allclose(mine, theirs, rtol=0, atol=0.05e-3)
    # in fact to the NLP's tolerance
    np.testing.assert_allclose(mine, theirs, rtol=0, atol=1e-7)
    np.testing.assert_allclose(out.nlp.out["construction_closure_error_m"], sd.construction.closure_error_m,
                               rtol=1e-5)


def test_construction_window_below_one_point_is_refused():
    data = tomllib.loads((PROBLEMS / "gx120_construction.toml").read_text())
    data["design"]["variables"]["smoothing_window_deg"]["lower"] = 0.0
    bad = problem_from_dict(data, name="bad", path=PROBLEMS / "gx120_construction.toml")
    assert bad.design.lift.family == "construction"
    with pytest.raises(UserError, match="at least 1"):
        solve_problem(bad, progress=False)


def test_freeing_the_window_moves_it():
    # on the shipped gx120_construction envelope the optimiser moves the window away from
    # the thesis' 12 values x 10° = 120° (results/gx120_construction_comparison/README.md: 72.9° on the
    # shipped 2° grid). Here on a 5° NLP grid and a 1° check (96.5°, 1.81 rad/s; a third of the time):
    # the claims are the window's move, the band limit and the check, not the number
    data = tomllib.loads((PROBLEMS / "gx120_construction.toml").read_text())
    data["design"]["solver"].update(grid_step_deg=5.0, verify_step_deg=1.0)
    problem = problem_from_dict(data, name="gx120_construction_5deg", path=PROBLEMS / "gx120_construction.toml")
    assert not problem.design.variables.smoothing_window_deg.fixed
    out = solve_problem(problem, progress=False)
    assert out.status == "optimal", out.nlp.conflicts
    w = float(out.nlp.x["smoothing_window_deg"][0])
    assert abs(w - 120.0) > 10.0
    assert out.evaluation.metrics["residual_velocity_std_rad_s"] < 1.994  # the thesis' design as built
    # band-limited (max_harmonic = 6): the exported lift has no harmonic above the 6th, so the
    # NLP's surge rows hold its whole spectrum, and the checking simulation (damped wave
    # solution, every harmonic, every speed of 1200-3600 rpm) passes every constraint the NLP held
    H = problem.design.lift.max_harmonic
    phi = 2 * math.pi * np.arange(720) / 720
    spectrum = np.abs(np.fft.rfft(out.mechanism.lift(phi)[0])) / 360
    assert spectrum[H] > 1e-4  # the band is used (0.1 mm and more) ...
    np.testing.assert_allclose(spectrum[H + 1:], 0.0, rtol=0, atol=1e-12)  # ... and nothing above it (round-off)
    failed = [n for n, c in out.evaluation.constraints.items() if not c["satisfied"]]
    assert failed == []
