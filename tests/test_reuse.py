"""Build once, solve many: the prepared NLP gives the designs a fresh build gives.

The reference in each test is the same NLP built and solved from scratch
(``SolverCache(0)`` keeps nothing; a number instead of a parameter), so the
tolerance is IPOPT's own convergence (tol 1e-8 on the scaled problem): two
solves of one NLP from different starts agree to about 1e-6 relative in the
objective, and a design variable to 1e-4 relative where the optimum is flat.
"""

import dataclasses
import math

import casadi as ca
import numpy as np
import pytest

from balancecam.optimize import nlp
from balancecam.optimize import solve as solve_mod
from balancecam.optimize.discrete import fixed_problem
from balancecam.optimize.solve import design_variables, envelope, neighbour_start, nlp_engine, nlp_settings, \
    operating_points, solve_problem
from _coarse import coarse_problem  # tests/_coarse.py


def _inputs(problem):
    cyc = operating_points(problem, problem.design.solver.verify_step_deg)[0][2]
    eng = nlp_engine(cyc, problem.design.solver.grid_step_deg)
    return eng, envelope(problem, cyc.gear_ratio), design_variables(problem), nlp_settings(problem.design, 2.0, False)


def test_structure_key_ignores_bounds_starts_and_parameter_values_only():
    p = coarse_problem()
    eng, env, var, st = _inputs(p)
    key = nlp.structure_key(eng, env, var, st)
    held = dict(var, wire_diameter_m=dataclasses.replace(var["wire_diameter_m"], fixed=True, value=0.009))
    assert nlp.structure_key(eng, env, held, st) == key                 # d held by its bounds: same NLP
    tighter = dataclasses.replace(env, limits=dataclasses.replace(env.limits, max_pressure_angle_deg=25.0))
    assert nlp.structure_key(eng, tighter, var, st) != key              # a limit is a number in the rows
    assert nlp.structure_key(eng, env, var, dataclasses.replace(st, nodes=24)) != key
    rescaled = dict(var, preload_N=dataclasses.replace(var["preload_N"], ref=10.0))
    assert nlp.structure_key(eng, env, rescaled, st) != key             # the scale multiplies the symbol
    budget = lambda e: dataclasses.replace(env, limits=dataclasses.replace(env.limits, max_friction_loss_J=e))
    pk = nlp.structure_key(eng, budget(1.0), var, st, parameters=("max_friction_loss_J",))
    assert nlp.structure_key(eng, budget(2.0), var, st, parameters=("max_friction_loss_J",)) == pk
    assert nlp.structure_key(eng, budget(1.0), var, st) != nlp.structure_key(eng, budget(2.0), var, st)


def test_the_plate_stock_list_bounds_a_variable_and_builds_the_same_nlp():
    # The next-size study widens mechanism.cam.thickness_options_m (12 -> 15 mm): that moves the plate
    # thickness variable's upper bound and nothing the rows read, so the key is the same and the study
    # re-solves on the design's prepared NLP. Second way, not through structure_key: the two builds'
    # objective and rows, evaluated at one point inside both boxes, are the same numbers bit for bit,
    # and only the plate's upper bound differs.
    from balancecam.optimize.nextsize import NextSize
    p = coarse_problem()
    wide = NextSize("plate_thickness_m", "mechanism.cam.thickness_options_m", 0.012, 0.015, "stock").apply(p)
    assert max(wide.mechanism.cam.thickness_options_m) > max(p.mechanism.cam.thickness_options_m)
    built = []
    for q in (p, wide):
        eng, env, var, st = _inputs(q)
        built.append((nlp.structure_key(eng, env, var, st), nlp.build(eng, env, var, st), var))
    assert built[0][0] == built[1][0]
    (_, a, var_a), (_, b, var_b) = built
    assert var_b["plate_thickness_m"].upper == pytest.approx(0.015, rel=1e-12)
    assert {k: v for k, v in var_a.items() if k != "plate_thickness_m"} == \
        {k: v for k, v in var_b.items() if k != "plate_thickness_m"}
    xa, ga, lbx, ubx, x0, *_ = a.builder.vectors()
    xb, gb, lbx_b, ubx_b, x0_b, *_ = b.builder.vectors()
    assert np.array_equal(x0, x0_b) and np.array_equal(lbx, lbx_b) and np.sum(ubx != ubx_b) == 1
    point = np.clip(x0 * (1 + 1e-3 * np.sin(np.arange(x0.size))), lbx, ubx)
    fa = ca.Function("a", [xa, a.p], [a.objective, ga])(point, [])
    fb = ca.Function("b", [xb, b.p], [b.objective, gb])(point, [])
    assert all(np.array_equal(np.asarray(u), np.asarray(v)) for u, v in zip(fa, fb))


@pytest.fixture(scope="module")
def continuous(coarse_design):
    """The coarse problem's continuous solve (the session's, tests/conftest.py)."""
    return coarse_design.outcome


def test_warm_prepared_candidate_equals_a_fresh_cold_solve(continuous, monkeypatch):
    # a buyable-spring candidate (d, Na held) re-solved on the continuous solve's prepared NLP from its
    # primal-dual solution, against the same candidate built and solved from the named start alone
    q = fixed_problem(coarse_problem(), 0.009, 7.0)
    # the continuous problem's prepared NLP in the cache (the session's solve may be many solves ago,
    # evicted from the 4-entry cache): a hit if it is still there, else built as the solve built it
    solve_mod.prepare(coarse_problem())
    hits = nlp.SOLVERS.hits
    warm = solve_problem(q, progress=False, init=neighbour_start(continuous))
    assert nlp.SOLVERS.hits == hits + 1 and warm.nlp.start is not None
    fresh_cache = nlp.SolverCache(0)
    real = nlp.solve
    monkeypatch.setattr(solve_mod, "nlp_solve", lambda *a, **k: real(*a, **{**k, "cache": fresh_cache, "start": None}))
    cold = solve_problem(q, progress=False, init=neighbour_start(continuous, primal_dual=False))
    assert fresh_cache.misses == 1 and not fresh_cache.items
    assert warm.status == cold.status == "optimal"
    assert warm.nlp.iterations < cold.nlp.iterations
    np.testing.assert_allclose(warm.nlp.objective, cold.nlp.objective, rtol=1e-6)
    for key in ("mean_diameter_m", "preload_N"):  # (the free length moves 0.1 %: the objective is flat in it)
        np.testing.assert_allclose(warm.nlp.x[key], cold.nlp.x[key], rtol=1e-4)
    np.testing.assert_allclose(warm.evaluation.metrics["residual_velocity_std_rad_s"],
                               cold.evaluation.metrics["residual_velocity_std_rad_s"], rtol=1e-5)


def _nlp_functions(built, pv, rng):
    """Rows, their Jacobian and the Lagrangian's Hessian along a direction, at a point near the start (random ``rng``)."""
    x, g, lbx, ubx, x0, *_ = built.builder.vectors()
    lam, v = rng.standard_normal(g.shape[0]), rng.standard_normal(x.shape[0])
    lag = built.objective + ca.dot(ca.DM(lam), g)
    f = ca.Function("f", [x, built.p], [built.objective, g, ca.jacobian(g, x),
                                        ca.jtimes(ca.gradient(lag, x), x, ca.DM(v))])
    x_at = np.clip(x0 + 0.01 * np.abs(x0) * rng.standard_normal(x0.shape), lbx, ubx)
    return f(x_at, pv)


def _same_functions(a_built, a_p, b_built, b_p, seed=7):
    """Assert two builds are one NLP: the same functions at the same random point, to a few ulp.

    The tolerance: CasADi folds a constant times (a constant times x) into (their product) times x, a
    reassociation a symbol's product does not get (the spring-index row L·d, 1 ulp on the coarse problem);
    anything wrong in a tightening would differ by the tightening itself, 1e-2 of the limit.
    """
    rng = np.random.default_rng(seed)
    state = rng.bit_generator.state
    a = _nlp_functions(a_built, a_p, rng)
    rng.bit_generator.state = state
    b = _nlp_functions(b_built, b_p, rng)
    for u, w in zip(a, b):
        # compared as nonzeros of one sparsity (the Jacobian is 8483 x 2541; dense, it took 25 s)
        assert u.sparsity() == w.sparsity()
        u, w = np.array(u.nonzeros()), np.array(w.nonzeros())
        np.testing.assert_allclose(w, u, rtol=1e-14, atol=1e-14 * np.max(np.abs(u)))
    return a, b


def test_budget_as_parameter_equals_budget_as_number(continuous, monkeypatch):
    # The Pareto ε budget as an NLP parameter, given the value PreparedNLP.solve hands it, is the NLP with
    # the number written into its row: the same objective, rows, Jacobian and Hessian at one point, so
    # IPOPT takes the same path through both. The value is the numeric rule's closed form, not read from
    # the code: the budget row is a "max" row of 1 J scale, tightened by fraction × max(ε, 1 J),
    # fraction = limit_margin + back-off (constraints.tighten).
    eps = 0.5 * continuous.evaluation.metrics["friction_loss_J_per_cycle"]
    p = coarse_problem()
    fraction = p.design.constraints.limit_margin + p.design.solver.constraint_backoff
    tightened = eps - fraction * max(eps, 1.0)
    assert nlp._tightened("max_friction_loss_J", eps, fraction) == pytest.approx(tightened, rel=1e-15)
    par = solve_mod.nlp_inputs(p, {"max_friction_loss_J": eps})
    assert par.parameters == {"max_friction_loss_J": eps} and math.isinf(par.env_nlp.limits.max_friction_loss_J)
    monkeypatch.setattr(solve_mod, "PARAMETER_KEYS", {})
    num = solve_mod.nlp_inputs(p, {"max_friction_loss_J": eps})
    assert not num.parameters and num.env_nlp.limits.max_friction_loss_J == eps
    objective = p.design.robust.objective
    as_parameter = nlp.build(par.scenarios, par.env_nlp, par.variables, par.settings, objective=objective,
                             parameters=("max_friction_loss_J",))
    as_number = nlp.build(num.scenarios, num.env_nlp, num.variables, num.settings, objective=objective)
    assert as_parameter.parameters == ("max_friction_loss_J",)
    _same_functions(as_number, np.zeros(0), as_parameter, np.array([tightened]))
    # and the parameter does move the rows: at the untightened ε some row differs
    rng = np.random.default_rng(7)
    off = _nlp_functions(as_parameter, np.array([eps]), rng)
    rng = np.random.default_rng(7)
    on = _nlp_functions(as_parameter, np.array([tightened]), rng)
    assert not np.array_equal(np.array(off[1]), np.array(on[1]))


def test_unconstrained_anchor_is_the_unbudgeted_design(continuous):
    # an infinite budget (the sweep's anchor) is a parameter far beyond any design: the continuous optimum.
    # Started from the optimum's named values (a start the budgeted NLP cannot take primal-dual: another
    # structure): were the parameter a binding budget, IPOPT would move off it
    anchor = solve_problem(coarse_problem(), progress=False, overrides={"max_friction_loss_J": math.inf},
                           init=neighbour_start(continuous, primal_dual=False))
    assert anchor.status == "optimal"
    np.testing.assert_allclose(anchor.nlp.objective, continuous.nlp.objective, rtol=1e-6)
    assert "max_friction_loss_J" not in anchor.evaluation.constraints  # the check holds no budget row


def test_progress_line_gives_the_iterates_residual_in_rad_s(continuous, capsys):
    # issue 24 item 5: the progress lines give the residual in rad/s, not only IPOPT's objective. The
    # monitor evaluated at the converged iterate against the checking simulation of the design
    # (solve_problem's evaluation: the verification grid, not the NLP's): they differ by the grid's
    # discretisation (0.26 % in the residual, 1e-6 in the friction on the coarse problem; 1 % allowed)
    q = fixed_problem(coarse_problem(), 0.009, 7.0)
    solve_mod.prepare(coarse_problem())
    res = solve_problem(q, progress=True, init=neighbour_start(continuous))
    lines = [line for line in capsys.readouterr().err.splitlines() if "] iteration " in line]
    assert lines and all(" rad/s, friction " in line and "row violation" in line for line in lines)
    prepared = next(p for p in nlp.SOLVERS.items.values() if p.key == res.nlp.start.key)
    cb = prepared.callbacks[res.nlp.attempts]
    var, loss, g = cb.monitor(res.nlp.start.x, cb.p)
    # the rows it evaluates hold at the converged iterate (IPOPT's own feasibility test, 1e-6 on scaled rows)
    g = np.asarray(g).ravel()
    assert max(0.0, float(np.max(cb.lbg - g)), float(np.max(g - cb.ubg))) <= 1e-6
    metrics = res.evaluation.metrics
    assert math.sqrt(float(var)) == pytest.approx(metrics["residual_velocity_std_rad_s"], rel=0.01)
    assert float(loss) == pytest.approx(metrics["friction_loss_J_per_cycle"], rel=0.01)


def test_a_backoff_as_parameter_is_the_backoff_as_number():
    # The reliability loop's re-solves change only back-offs; as NLP parameters (nlp.backoff_parameters)
    # they share one prepared NLP. The claim that makes this safe: the parameterised NLP, given the
    # back-offs' values, is the numeric NLP's function (rows, their Jacobian and the Lagrangian's Hessian
    # along a direction), because the tightening does the same floating-point operations on a symbol as
    # on a number. The reference is the NLP with the numbers written in. The tolerance is a few units in
    # the last place: CasADi folds a constant times (a constant times x) into (their product) times x,
    # a reassociation a symbol's product does not get (the spring-index row L·d, 1 ulp on the coarse
    # problem); anything wrong in the tightening would differ by the back-off itself, 1e-2.
    from balancecam.config.design import BackoffConfig
    p = coarse_problem()
    eng, env, var, st = _inputs(p)
    names = nlp.backoff_parameters()
    assert "max_contact_stress_Pa" in names and "max_friction_loss_J" not in nlp.backoff_parameters(("max_friction_loss_J",))
    backed = tuple(BackoffConfig(n, 0.01 + 0.002 * i) for i, n in enumerate(names))
    env_b = dataclasses.replace(env, limits=dataclasses.replace(env.limits, backoff=backed))
    # the key ignores the back-offs' values only when they are parameters
    assert nlp.structure_key(eng, env_b, var, st, backoffs=names) == nlp.structure_key(eng, env, var, st, backoffs=names)
    assert nlp.structure_key(eng, env_b, var, st) != nlp.structure_key(eng, env, var, st)
    as_number, as_parameter = nlp.build(eng, env_b, var, st), nlp.build(eng, env, var, st, backoffs=names)
    assert as_parameter.backoffs == names
    pval = np.array([b.fraction for b in backed])   # one back-off per name, in the order of names
    _, par = _same_functions(as_number, np.zeros(0), as_parameter, pval)
    # and the parameters do move the rows: with zero back-offs some rows differ
    unbacked = _nlp_functions(as_parameter, np.zeros(len(names)), np.random.default_rng(7))
    assert not np.array_equal(np.array(unbacked[1]), np.array(par[1]))


def test_reliability_resolve_reuses_the_prepared_nlp(continuous):
    # a re-solve that only adds a back-off finds its NLP in the cache (no set-up), and its row binds at
    # the backed-off limit: the surge ratio ≥ its limit tightened by the margin and the back-off
    from balancecam.config.design import BackoffConfig
    p = coarse_problem()
    solve_mod.prepare(p)
    hits = nlp.SOLVERS.hits
    lim = dataclasses.replace(p.design.constraints, backoff=(BackoffConfig("spring_surge_ratio", 0.2),))
    q = p.replace(design=dataclasses.replace(p.design, constraints=lim))
    out = solve_problem(q, progress=False, init=neighbour_start(continuous, primal_dual=False))
    assert nlp.SOLVERS.hits == hits + 1 and out.status == "optimal"
    # (the check's grid is finer than the NLP's: the solver's own back-off covers that, so not counted here)
    backed = p.design.constraints.min_surge_ratio * (1.0 + p.design.constraints.limit_margin + 0.2)
    assert continuous.evaluation.constraints["spring_surge_ratio"]["value"] < backed   # the back-off must move it
    assert out.evaluation.constraints["spring_surge_ratio"]["value"] >= backed * (1.0 - 1e-6)
