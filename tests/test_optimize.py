"""The design NLP, its convex bound and the solve pipeline."""

import dataclasses
import math
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from balancecam.cam import smoothing_factor
from balancecam.optimize.lift import LiftBasis, NodeLift, fit_nodes
from _coarse import VERY_COARSE, coarse_problem  # tests/_coarse.py

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


@pytest.fixture(scope="module")
def solved(coarse_design):
    """The coarse problem's continuous solve (the session's, tests/conftest.py)."""
    return coarse_design.outcome


def test_trigonometric_interpolation_reproduces_a_trig_polynomial():
    # Exact for harmonics below Nyquist; derivatives analytic.
    M = 36
    f = lambda p: 0.01 * np.sin(p) + 0.004 * np.cos(5 * p + 0.3)
    df = lambda p: 0.01 * np.cos(p) - 0.02 * np.sin(5 * p + 0.3)
    d2f = lambda p: -0.01 * np.sin(p) - 0.1 * np.cos(5 * p + 0.3)
    phi = np.linspace(0, 2 * np.pi, 333)
    s, s1, s2 = LiftBasis(M, phi).evaluate(f(2 * np.pi * np.arange(M) / M))
    np.testing.assert_allclose(s, f(phi), atol=1e-15)
    np.testing.assert_allclose(s1, df(phi), atol=1e-14)
    np.testing.assert_allclose(s2, d2f(phi), atol=1e-13)


def test_box_kernel_is_a_moving_average():
    # A box of width w applied to sin(nφ) multiplies it by sin(n w/2)/(n w/2):
    # check against a direct numerical average over the window (midpoint rule).
    M, n, w = 72, 3, math.radians(40)
    nodes = np.sin(n * 2 * np.pi * np.arange(M) / M)
    phi = np.array([0.2, 1.1, 4.0])
    s = LiftBasis(M, phi).evaluate(nodes, w)[0]
    u = np.linspace(-w / 2, w / 2, 20001)
    direct = np.array([np.trapezoid(np.sin(n * (p + u)), u) / w for p in phi])
    np.testing.assert_allclose(s, direct, atol=1e-9)
    np.testing.assert_allclose(smoothing_factor(np.array([0.0, 1e-9]), 1.0), [1.0, 1.0], rtol=1e-15)


def test_lift_numpy_and_casadi_agree():
    M = 24
    basis = LiftBasis(M, np.linspace(0, 6, 17))
    nodes = np.random.default_rng(1).normal(size=M) * 1e-3
    x, w = ca.SX.sym("x", M), ca.SX.sym("w")
    fun = ca.Function("f", [x, w], list(basis.evaluate(x, w)))
    got = fun(nodes, 0.3)
    for k, ref in enumerate(basis.evaluate(nodes, 0.3)):
        np.testing.assert_allclose(np.asarray(got[k]).ravel(), ref, rtol=1e-12, atol=1e-15)


def test_thesis_design_is_representable():
    # The thesis' construction (12 points at 10°, its spring and preload), fitted by
    # the NLP's 72-node parametrisation with no smoothing, is reproduced within
    # 1 % of its lift range: the thesis design is a point of the search space.
    from balancecam.problem import load_problem
    from balancecam.seed import seed_design

    sd = seed_design(load_problem(PROBLEMS / "gx120_seed_design.toml"))
    phi = np.linspace(0, 2 * np.pi, 720, endpoint=False)
    s = sd.mechanism.lift(phi)[0]
    nodes = fit_nodes(phi, s, 72)
    err = np.abs(NodeLift(nodes)(phi)[0] - s).max()
    assert err < 0.01 * np.ptp(s)


def test_solve_beats_stock_and_satisfies_every_constraint(solved):
    assert solved.status == "optimal"
    m = solved.evaluation.metrics
    # Every constraint of the registry met — the machine elements at every speed
    # from 1200 to 3600 rpm included — and still better than the thesis' own
    # mechanism: 1.56 rad/s simulated, 2.07 measured (Cardoso 2026, §4.6).
    # With 625-size parts and no speed range the old target was 0.10 × stock;
    # surviving 3600 rpm costs most of that (docs/machine-elements.md).
    assert m["residual_velocity_std_rad_s"] <= 1.56
    assert m["residual_velocity_std_rad_s"] <= 0.5 * m["stock_velocity_std_rad_s"]
    bad = {k: v for k, v in solved.evaluation.constraints.items() if not v["satisfied"]}
    assert not bad


def test_nlp_and_resimulation_agree_within_2_percent(solved):
    # The NLP's trapezoidal transcription at 4° vs the independent periodic
    # simulation at 1° with the exact lift law (acceptance: within 2 %).
    assert solved.verification["relative_difference"] < 0.02


def test_convex_bound_against_its_closed_forms(solved):
    # Two ends of the relaxation with closed forms (the GX120 torque on the NLP grid):
    # no spring, no follower, no friction: nothing can move energy, so the bound is the
    # stock kinetic-energy swing, std(W(θ) − W̄ θ) / (I ω_max), computed here with NumPy;
    # a spring that can hold the whole swing at any rate: the bound is 0.
    # Tolerance: Clarabel's default tolerances (1e-8) leave the square root of the objective within 1e-5
    from balancecam.dynamics import cumulative_work
    from balancecam.optimize.bound import convex_bound

    eng = solved.engine_nlp
    th, T = eng.theta_rad, eng.torque(eng.omega_mean_rad_s)
    I, w_max = eng.inertia_kg_m2, 1.05 * eng.omega_mean_rad_s
    h = th[1] - th[0]
    W = cumulative_work(T, h)
    swing = W[:-1] - W[-1] * th / (h * th.size)
    none = convex_bound(th, T, I, w_max, energy_capacity_J=0.0, energy_rate_J_per_rad=0.0)
    np.testing.assert_allclose(none.lower_bound_velocity_std_rad_s, swing.std() / (I * w_max), rtol=1e-5)
    full = convex_bound(th, T, I, w_max, energy_capacity_J=2.0 * np.ptp(swing), energy_rate_J_per_rad=1e6)
    assert full.lower_bound_velocity_std_rad_s < 1e-6 * none.lower_bound_velocity_std_rad_s


@pytest.mark.parametrize("fraction", [0.1, 0.6])
def test_convex_bound_with_a_capacity_limit_is_the_clipped_swing(solved, fraction):
    # Closed form between the two ends above: no follower, no friction, a spring that may hold at most
    # C = fraction × the swing's range, at any rate. Then E = S − U with 0 ≤ U ≤ C, and the least
    # variance has E_i = clip(c, S_i − C, S_i) with c = mean(E) (the KKT conditions of
    # min Σ (E_i − Ē)² over a box: each E_i as near the common mean as its box allows),
    # c found here by bisection (brentq) — no QP. Tolerance: Clarabel's default tolerances (1e-8)
    # as in the test above for the bound; its primal E to 1e-3 of C (its optimum is flat there).
    from scipy.optimize import brentq

    from balancecam.optimize.bound import convex_bound

    eng = solved.engine_nlp
    th, T = eng.theta_rad, eng.torque(eng.omega_mean_rad_s)
    I, w_max = eng.inertia_kg_m2, 1.05 * eng.omega_mean_rad_s
    h = th[1] - th[0]
    W = np.concatenate([[0.0], np.cumsum(0.5 * h * (T + np.roll(T, -1)))])   # trapezoidal work, periodic
    S = W[:-1] - W[-1] * th / (h * th.size)
    C = fraction * np.ptp(S)
    c = brentq(lambda c: np.mean(np.clip(c, S - C, S)) - c, S.min() - C, S.max(), xtol=1e-14)
    E = np.clip(c, S - C, S)
    got = convex_bound(th, T, I, w_max, energy_capacity_J=C, energy_rate_J_per_rad=1e6)
    np.testing.assert_allclose(got.lower_bound_velocity_std_rad_s, E.std() / (I * w_max), rtol=1e-5)
    np.testing.assert_allclose(got.kinetic_energy_J, E - E.mean(), rtol=0, atol=1e-3 * C)
    # and the limit binds: less than the spring-free bound, more than the free spring's 0
    assert 0.05 < E.std() / S.std() < 0.95


def test_the_solved_design_lies_inside_the_relaxation(solved):
    # The bound's claim (optimize/bound.py): every design inside the envelope is a feasible point of
    # the relaxation, so the relaxation limited to what *this* design does — its own spring energy
    # swing and rate, follower kinetic energy and friction (from the NLP's solution on its grid,
    # P s + ½ k s², (P + k s) s_θ, ½ m (ω s_θ)², T_mech − T_cons), its own inertia with the plate and
    # its own peak speed — must bound its checked residual from below.
    # That comparison is not vacuous: the limited bound keeps about 70 % of the residual (the shipped
    # bound, over the whole variable box, is ~1e-8 rad/s: a spring in the box can hold the whole swing).
    from balancecam.optimize.bound import convex_bound

    eng, o, x = solved.engine_nlp, solved.nlp.out, solved.nlp.x
    g, th = eng.gear_ratio, eng.theta_rad
    h = th[1] - th[0]
    s, s_phi = (np.asarray(o[k], dtype=float).ravel() for k in ("lift_m", "lift_slope_m_per_rad"))
    w = np.asarray(o["omega_rad_s"], dtype=float).ravel()
    k, P = float(o["rate_N_per_m"]), float(x["preload_N"][0])
    U = P * s + 0.5 * k * s * s
    dU = (P + k * s) * s_phi / g
    m = solved.mechanism.follower_mass_kg + float(o["spring_mass_kg"]) / 3.0
    K = 0.5 * m * (w * s_phi / g) ** 2
    friction = np.asarray(o["mechanism_torque_Nm"], dtype=float).ravel() - np.asarray(o["conservative_torque_Nm"],
                                                                                       dtype=float).ravel()
    metrics = solved.evaluation.metrics
    own = convex_bound(th, eng.torque(eng.omega_mean_rad_s), metrics["total_inertia_kg_m2"], w.max(),
                       energy_capacity_J=np.ptp(U), energy_rate_J_per_rad=np.abs(dU).max(), kinetic_capacity_J=K.max(),
                       dissipation_rate_J_per_rad=friction.max(), friction_budget_J=h * friction.sum())
    residual = metrics["residual_velocity_std_rad_s"]
    assert own.status == "optimal"
    assert 0.25 * residual < own.lower_bound_velocity_std_rad_s <= residual
    # and the shipped bound's limits over the variable box contain this design's
    b = solved.bound
    assert np.ptp(U) <= b.energy_capacity_J and np.abs(dU).max() <= b.energy_rate_limit_J_per_rad
    assert w.max() <= b.omega_max_rad_s


def test_same_input_same_design():
    # Issue 5: the same input gives the same design to 1e-6 relative.
    from balancecam.optimize.solve import solve_problem

    p = coarse_problem(solver__max_iter=3000)
    a = solve_problem(p, progress=False)
    b = solve_problem(p, progress=False)
    for key in ("wire_diameter_m", "mean_diameter_m", "active_coils", "preload_N", "lift_coefficients"):
        np.testing.assert_allclose(a.nlp.x[key], b.nlp.x[key], rtol=1e-6, atol=1e-12)


def test_robust_design_checks_every_operating_point_and_phase():
    # Two speeds × ±4° of cam phase, worst case. Every scenario's NLP figure must
    # match its own independent re-simulation (2 %: the 8° NLP grid against the 1° check, 1.1 %
    # measured), the main evaluation is the first speed at nominal phase, and the worst case covers all
    # scenarios.
    from balancecam.optimize.solve import solve_problem

    p = coarse_problem(VERY_COARSE, robust__objective="worst-case", robust__phase_tolerance_deg=4.0,
                       robust__phase_points=3)
    data = {"speed_rpm": 1300.0}, {"speed_rpm": 1700.0}
    from balancecam.config.design import ScenarioConfig
    p = p.replace(design=dataclasses.replace(p.design, scenarios=tuple(ScenarioConfig(**d) for d in data)))
    out = solve_problem(p, progress=False)
    assert out.status == "optimal"
    assert len(out.scenarios) == 6
    for row in out.scenarios:
        np.testing.assert_allclose(row["nlp_velocity_std_rad_s"], row["residual_velocity_std_rad_s"], rtol=0.02)
    nominal = [r for r in out.scenarios if r["speed_rpm"] == 1300.0 and r["phase_error_deg"] == 0.0][0]
    np.testing.assert_allclose(out.evaluation.metrics["residual_velocity_std_rad_s"],
                               nominal["residual_velocity_std_rad_s"], rtol=1e-12)
    assert out.verification["relative_difference"] < 0.02
