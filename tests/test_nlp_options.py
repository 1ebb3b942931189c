"""NLP options no other test solves with: an offset follower, zero lift at crank 0°, the
constraint back-off, the friction weight.

Each is one or a few coarse solves of problems/gx120_optimal.toml (tests/_coarse.py), checked
against a value the NLP does not compute itself: the pitch curve's geometry by finite
differences, the limits tightened by hand from the problem's numbers, the exchange argument of a
weighted objective. The unweighted radial design at the default back-off is the session's
``coarse_design`` (tests/conftest.py).
"""

import math
import tomllib

import numpy as np
import pytest

from _coarse import COARSE, PROBLEMS, VERY_COARSE, coarse_optimal_text, coarse_problem

from balancecam.optimize.solve import neighbour_start, solve_problem
from balancecam.problem import problem_from_dict


def _geometric_pressure_angle(mech, phi, h=1e-6):
    """Pressure angle [rad] of ``mech``'s lift at cam angles ``phi``, from the pitch curve's geometry.

    The roller centre in the cam frame is P = d u + e v (balancecam.cam's convention, written out:
    u = (cos φ, sin φ), v = u turned +90°, d = √(R0² − e²) + s); the pitch curve's tangent is the
    central difference of P (step h: O(h²) ≈ 1e-12, round-off ≈ 1e-16 / h ≈ 1e-10 rad), its outward
    normal the tangent turned −90°, ψ the angle from the follower axis u to it (positive while the
    follower rises, which turns the normal towards −v). Nothing of cam.pressure_angle is used.
    """
    R0, e = mech.base_radius_m, mech.offset_m

    def P(p):
        d = math.sqrt(R0 * R0 - e * e) + np.asarray(mech.lift(np.mod(p, 2 * math.pi))[0], dtype=float)
        return np.array([d * np.cos(p) - e * np.sin(p), d * np.sin(p) + e * np.cos(p)])

    t = (P(phi + h) - P(phi - h)) / (2 * h)
    n = np.array([t[1], -t[0]])
    u = np.array([np.cos(phi), np.sin(phi)])
    v = np.array([-np.sin(phi), np.cos(phi)])
    return np.arctan2(-np.sum(n * v, axis=0), np.sum(n * u, axis=0))


# ---------------------------------------------------------------------------
# offset follower
# ---------------------------------------------------------------------------

OFFSET_M = -0.010   # towards −v: raises the pressure angle while rising, so the pressure-angle limit binds
# the limit the offset design is held to: since issue 22's corrections the contact stress keeps the coarse
# design's angle at 26.8° of the problem's 30°, so the test asks for 25° to put the geometry on its limit
PRESSURE_LIMIT_DEG = 25.0


@pytest.fixture(scope="module")
def offset_solved(coarse_design):
    # 4° grid: on the 8° one the offset follower's guide friction, which jumps where ṡ changes sign
    # (tan ψ = −e/d ≠ 0 there), costs the NLP's quadrature 0.2 % of roller life, the size of the back-off.
    # Started from the radial coarse design (its named values; 112 iterations against 408 from the
    # problem's own start): the claims are about the optimum's geometry, not the path to it
    text = coarse_optimal_text(COARSE)
    assert text.count("[mechanism.cam]\n") == 1
    text = text.replace("[mechanism.cam]\n", f"[mechanism.cam]\noffset_m = {OFFSET_M}\n")
    assert text.count("max_pressure_angle_deg = 30.0") == 1
    text = text.replace("max_pressure_angle_deg = 30.0", f"max_pressure_angle_deg = {PRESSURE_LIMIT_DEG}")
    problem = problem_from_dict(tomllib.loads(text), name="coarse_offset", path=PROBLEMS / "gx120_optimal.toml")
    out = solve_problem(problem, progress=False, init=neighbour_start(coarse_design.outcome, primal_dual=False))
    assert out.status == "optimal", out.nlp.solver_status
    return problem, out


def test_offset_follower_meets_its_pressure_angle_limit_by_the_pitch_curve_geometry(offset_solved):
    # Closed-form limits: 25° tightened by limit_margin (1 %) in the check, by margin + back-off
    # (1.2 %) in the NLP (constraints.tighten: a fraction of the limit itself).
    problem, out = offset_solved
    mech, c = out.mechanism, problem.design.constraints
    assert mech.offset_m == OFFSET_M
    check_limit = c.max_pressure_angle_deg * (1 - c.limit_margin)
    nlp_limit = c.max_pressure_angle_deg * (1 - c.limit_margin - problem.design.solver.constraint_backoff)
    # the designed cam, sampled every 0.1° of cam angle as the check samples it (profile_check)
    phi = 2 * math.pi * np.arange(3600) / 3600
    psi = np.degrees(_geometric_pressure_angle(mech, phi))
    assert np.abs(psi).max() <= check_limit
    # the check reports the same largest angle (its 0.1° samples are these; tolerance: the
    # finite differences, 1e-10 rad)
    np.testing.assert_allclose(out.evaluation.constraints["max_pressure_angle_deg"]["value"], np.abs(psi).max(),
                               rtol=0, atol=1e-7)
    # the limit binds while rising (the side the offset makes worse), with room on the return
    assert psi.max() > 0.99 * check_limit and psi.min() > -0.9 * check_limit
    # NLP and geometry agree at the NLP's grid points, where the NLP sits on its tightened limit
    # (IPOPT tol 1e-8 on rows of order 1: 1e-6 of the angle)
    th = out.engine_nlp.theta_rad
    psi_grid = np.degrees(_geometric_pressure_angle(mech, th / mech.gear_ratio + mech.phase_rad))
    s, s_phi = (np.ravel(out.nlp.out[k]) for k in ("lift_m", "lift_slope_m_per_rad"))
    d = math.sqrt(mech.base_radius_m**2 - OFFSET_M**2) + s
    np.testing.assert_allclose(np.degrees(np.arctan2(s_phi - OFFSET_M, d)), psi_grid, rtol=0, atol=1e-6)
    np.testing.assert_allclose(psi_grid.max(), nlp_limit, rtol=1e-6)


def test_offset_design_passes_every_check(offset_solved):
    _, out = offset_solved
    bad = {k: v for k, v in out.evaluation.constraints.items() if not v["satisfied"]}
    assert not bad
    assert out.verification["relative_difference"] < 0.02


# ---------------------------------------------------------------------------
# zero lift at crank 0°
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def zero_lift_solved():
    problem = coarse_problem(name="coarse_zero_lift", constraints__zero_lift_at_crank_zero=True)
    out = solve_problem(problem, progress=False)
    assert out.status == "optimal", out.nlp.solver_status
    return problem, out


def test_zero_lift_at_crank_zero_puts_the_pitch_point_on_the_base_radius(zero_lift_solved, coarse_design):
    # The promise (config/design.py): the pitch radius at crank 0° equals base_radius_m, the
    # thesis' initial radius. Independent value: the distance of the roller centre from the cam
    # centre at crank 0°, √(d² + e²) with d = √(R0² − e²) + s(φ(0)), from the cam law the design
    # carries (what is cut), not the NLP's grid lift. Tolerance: the registry's 1 µm.
    problem, out = zero_lift_solved
    mech = out.mechanism
    phi0 = np.array([mech.phase_rad])          # crank 0° on the cam
    d = math.sqrt(mech.base_radius_m**2 - mech.offset_m**2) + float(mech.lift(phi0)[0][0])
    np.testing.assert_allclose(math.hypot(d, mech.offset_m), mech.base_radius_m, rtol=0, atol=1e-6)
    # without the option the optimum puts it elsewhere (5.4 mm below), and pinning it costs smoothness
    free = coarse_design.outcome
    assert abs(float(free.mechanism.lift(phi0)[0][0])) > 1e-3
    assert (out.evaluation.metrics["residual_velocity_std_rad_s"]
            > free.evaluation.metrics["residual_velocity_std_rad_s"])


def test_zero_lift_design_passes_its_own_check(zero_lift_solved):
    # The check once tightened the equality's 1 µm tolerance by limit_margin of a 1 mm scale
    # (1e-6 − 0.01·1e-3 = −9 µm), which no design meets; the margin now takes its share of the
    # tolerance itself (constraints.tighten with scale 1 µm).
    problem, out = zero_lift_solved
    rec = out.evaluation.constraints["initial_radius_m"]
    assert rec["value"] <= 1e-6                # the lift at crank 0° is zero (the test above)
    assert rec["limit"] == pytest.approx(1e-6 * (1 - problem.design.constraints.limit_margin), rel=1e-12)
    assert rec["satisfied"], rec


# ---------------------------------------------------------------------------
# the constraint back-off
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def backed_off():
    problem = coarse_problem(VERY_COARSE, name="coarse_backoff", solver__constraint_backoff=0.02)
    out = solve_problem(problem, progress=False)
    assert out.status == "optimal", out.nlp.solver_status
    return problem, out


def test_backoff_moves_the_active_surge_limit_in_the_nlp_only(backed_off, coarse_design):
    # The promise (config/design.py, constraint_backoff): the NLP tightens every limit by the
    # back-off on top of limit_margin, the check by limit_margin alone, so the design keeps its
    # room between the NLP's grid points. The surge ratio f1 / (H f_cam,top) binds in both designs
    # (a stiffer, lighter coil would smooth more), and constraints.tighten moves a "min" limit up by
    # fraction × max(|limit|, scale) (1.2 > the 0.1 scale), so the ratio the NLP leaves is the closed
    # form min_surge_ratio (1 + margin + back-off). The check's ratio is computed again from the
    # rounded spring and the lift's band limit, so it equals the NLP's to IPOPT's tol 1e-8 on a row
    # of order 1: rtol 1e-7 (so 1e-6 absolute on the 0.0024 margin between them). (The hub web bound here before issue 22's corrections; it no longer does.)
    ratios = []
    for problem, out in (backed_off, (coarse_design.problem, coarse_design.outcome)):
        c = problem.design.constraints
        margin, backoff = c.limit_margin, problem.design.solver.constraint_backoff
        rec = out.evaluation.constraints["spring_surge_ratio"]
        np.testing.assert_allclose(rec["value"], c.min_surge_ratio * (1 + margin + backoff), rtol=1e-7)
        # the check holds it to the margin only, and the design keeps the back-off as room
        np.testing.assert_allclose(rec["limit"], c.min_surge_ratio * (1 + margin), rtol=1e-12)
        assert rec["satisfied"]
        np.testing.assert_allclose(rec["margin"], c.min_surge_ratio * backoff, rtol=0, atol=1e-6)
        ratios.append(rec["value"])
    # 2 % back-off against the default 0.2 %: the ratio stays 1.2 × 1.8 % = 0.0216 higher
    np.testing.assert_allclose(ratios[0] - ratios[1], 1.2 * (0.02 - 0.002), rtol=0, atol=1e-6)


# ---------------------------------------------------------------------------
# the friction weight
# ---------------------------------------------------------------------------

WEIGHTS = (0.0, 0.1, 0.3)   # rad/s per J: 0.1 × 2.8 J is 40 % of the 0.73 rad/s residual


@pytest.fixture(scope="module")
def weighted():
    # each weight from the problem's own start: a start at another weight's optimum would make one of the
    # exchange inequalities below close to automatic
    out = []
    for w in WEIGHTS:
        p = coarse_problem(VERY_COARSE, name=f"coarse_friction_{w:g}", solver__friction_weight_rad_s_per_J=w)
        r = solve_problem(p, progress=False)
        assert r.status == "optimal", (w, r.nlp.solver_status)
        out.append(r)
    return out


def test_friction_weight_trades_smoothness_for_friction_monotonically(weighted):
    # Objective J_w = σ + w F (σ the NLP's speed std, F its friction loss per cycle; w = 0 minimises σ²,
    # the same minimiser). Exchange argument: for minimisers x_a, x_b of J_a, J_b with a < b,
    # J_a(x_a) ≤ J_a(x_b) and J_b(x_b) ≤ J_b(x_a) add to (b − a)(F_b − F_a) ≤ 0: F never rises and
    # σ never falls as w grows. The two optimality inequalities themselves are checked too (they
    # fail if IPOPT stopped at a worse local optimum). Tolerance: IPOPT's tol 1e-8, 1e-6 relative.
    sigma = np.array([math.sqrt(float(r.nlp.out["variance_rad2_s2"])) for r in weighted])
    F = np.array([float(r.nlp.out["friction_loss_J_per_cycle"]) for r in weighted])
    for i in range(len(WEIGHTS) - 1):
        a, b = WEIGHTS[i], WEIGHTS[i + 1]
        assert F[i + 1] <= F[i] * (1 + 1e-6) and sigma[i + 1] >= sigma[i] * (1 - 1e-6), (F, sigma)
        assert sigma[i] + a * F[i] <= (sigma[i + 1] + a * F[i + 1]) * (1 + 1e-6)
        assert sigma[i + 1] + b * F[i + 1] <= (sigma[i] + b * F[i]) * (1 + 1e-6)
    # not a flat trade: the heaviest weight gives up at least a third of the friction
    assert F[-1] < 0.67 * F[0]
    # the checking simulation sees the same trade (its friction loss and residual, independent of the NLP)
    F_check = [r.evaluation.metrics["friction_loss_J_per_cycle"] for r in weighted]
    res_check = [r.evaluation.metrics["residual_velocity_std_rad_s"] for r in weighted]
    assert F_check == sorted(F_check, reverse=True) and res_check == sorted(res_check)
