"""The spectral lower bound (optimize/spectral_bound.py): each inequality of its argument against an
independent computation, its tightness where the mechanism can do nothing, and its validity against
every design found on a small family (random designs through the checking simulation, and the NLP's
own optima, the most adversarial designs there are)."""

import dataclasses
import math

import numpy as np
import pytest

from balancecam.dynamics import cumulative_work, periodic_speed
from balancecam.mechanism import mechanism_torque
from balancecam.optimize.spectral_bound import (FamilyCaps, excursion_bound, friction_tail_reach, frozen_speed_swing,
                                                order_power, spectral_bound, trapezoid_gain)
from _coarse import VERY_COARSE, coarse_problem

G = 2.0                       # four-stroke: the cam turns once per 720° cycle
W_BAR = 1500 * math.pi / 30


def _grid(N):
    return np.arange(N) * 2 * math.pi * G / N


def _tail(x, K):
    return math.sqrt(order_power(x)[K + 1:].sum())


def _lift(phi, coef):
    """s and its φ-derivatives for s = Σ_n a_n cos nφ + b_n sin nφ (coef = [(n, a_n, b_n), ...])."""
    s = np.zeros_like(phi)
    d1, d2 = np.zeros_like(phi), np.zeros_like(phi)
    for n, a, b in coef:
        c, sn = np.cos(n * phi), np.sin(n * phi)
        s += a * c + b * sn
        d1 += n * (b * c - a * sn)
        d2 += -n * n * (a * c + b * sn)
    return s, d1, d2


def test_trapezoid_gain_is_the_grid_integral_of_a_sinusoid():
    # Integrate cos(order n) with the periodic trapezoid (dynamics.cumulative_work, the model's own
    # rule) and fit the amplitude: it must be (h/2) cot(πn/N), and at most the continuous 1/ω_n.
    # Tolerance: both are the same sum evaluated two ways, 1e-10.
    N = 360
    th = _grid(N)
    h = th[1] - th[0]
    g = trapezoid_gain(N, h)
    for n in (1, 5, 9, 40, 179):
        f = np.cos(2 * np.pi * n * np.arange(N) / N)
        E = cumulative_work(f, h)[:-1]
        E -= E.mean()
        amp = math.sqrt(2.0 * np.mean(E * E))
        assert amp == pytest.approx(g[n], rel=1e-10)
        assert g[n] <= N * h / (2 * math.pi * n) * (1 + 1e-12)
    assert np.all(np.diff(g[1:]) < 0) and g[N // 2] == 0.0


def test_frozen_speed_swing_is_the_large_inertia_limit_of_the_periodic_speed():
    # W is the kinetic-energy deviation the engine would have at frozen speed: the periodic solution
    # with a huge inertia (speed swing 1e-4 of the mean) must reproduce it. Tolerance: the speed's own
    # relative swing, 1e-3 (the torque is speed-independent here).
    N = 720
    th = _grid(N)
    T = 20 * np.sin(th / G) + 8 * np.cos(3 * th / G + 0.4) - 3 * np.sin(11 * th / G)
    I = 200.0
    sol = periodic_speed(th, lambda t, w: T, I, W_BAR)
    E = 0.5 * I * sol.omega_rad_s ** 2
    np.testing.assert_allclose(E - E.mean(), frozen_speed_swing(T, th[1] - th[0]), rtol=0, atol=1e-3 * np.ptp(E))


@pytest.mark.parametrize("H", [1, 2, 4])
def test_spring_and_follower_energy_stop_at_cycle_order_2H(H):
    # The band-limit step, through the model's own mechanism torque: a random degree-H lift with a
    # random spring and follower at constant speed, no friction: its conservative torque, integrated
    # by the trapezoid, has no content above cycle order 2H (up to round-off, 1e-12 of the total).
    # With guide friction the same cam does reach above 2H: the friction remainder is real.
    rng = np.random.default_rng(H)
    N = 1440
    th = _grid(N)
    h = th[1] - th[0]
    coef = [(n, *rng.normal(0, 0.006 / n, 2)) for n in range(1, H + 1)]
    s, s1, s2 = _lift(th / G, coef)
    kw = dict(rate_N_per_m=6e4, preload_N=1500.0, mass_kg=0.4, base_radius_m=0.06, gear_ratio=G,
              guide_spacing_m=0.08, guide_overhang_m=0.04)
    T, _ = mechanism_torque(s, s1 / G, s2 / G ** 2, W_BAR, **kw)
    M = frozen_speed_swing(T, h)
    assert _tail(M, 2 * H) < 1e-12 * M.std()
    Tf, _ = mechanism_torque(s, s1 / G, s2 / G ** 2, W_BAR, mu_bushing=0.12, mu_guide=0.12, **kw)
    assert _tail(frozen_speed_swing(Tf, h), 2 * H) > 1e-6 * M.std()


def test_friction_reach_is_never_exceeded():
    # Brute force over nonnegative torques with 0 ≤ T_f ≤ T_max and mean ≤ μ: single pulses, pulse
    # trains tuned to the first untouchable order (the knapsack's own worst case), steps of duty
    # cycle μ/T_max and smooth random ones. None may reach further above order K than the bound,
    # and the tuned trains come within a factor 2 of it (it is not loose by orders of magnitude).
    rng = np.random.default_rng(3)
    N, K = 1440, 8
    th = _grid(N)
    h = th[1] - th[0]
    g = trapezoid_gain(N, h)
    T_max, mu = 11.0, 0.7
    reach = friction_tail_reach(g, K, mu, T_max)
    worst = 0.0
    for trial in range(400):
        kind = trial % 4
        if kind == 0:      # one pulse of width μ/T_max of the cycle
            f = np.zeros(N)
            w = int(round(N * mu / T_max))
            f[(rng.integers(N) + np.arange(w)) % N] = T_max
        elif kind == 1:    # a pulse train at order n ≥ K+1 with the mean spent in its pulses
            n = int(rng.integers(K + 1, 3 * K))
            f = np.where(np.cos(2 * np.pi * n * np.arange(N) / N - rng.uniform(0, 6.3))
                         > np.cos(np.pi * mu / T_max), T_max, 0.0)
        elif kind == 2:    # random bang-bang
            f = np.where(rng.random(N) < mu / T_max, T_max, 0.0)
        else:              # smooth random, scaled to the caps
            x = np.maximum(np.fft.irfft(rng.normal(size=N // 2 + 1) / (1 + np.arange(N // 2 + 1)) ** 0.5, N), 0)
            f = x * min(T_max / x.max(), mu / x.mean())
        f = np.clip(f, 0.0, T_max)
        if f.mean() > mu:
            f *= mu / f.mean()
        E = frozen_speed_swing(f, h)
        worst = max(worst, _tail(E, K))
    assert worst <= reach
    assert worst > 0.5 * reach


def test_energy_to_speed_step():
    # Step 6: ‖e‖ ≤ I (ω̄ + Δ/2) σ for any speed sequence with mean ω̄ and |δ| ≤ Δ, checked on random
    # sequences (smooth and spiky) against the direct computation of e = I ω²/2 − mean.
    rng = np.random.default_rng(4)
    I = 0.016
    for trial in range(200):
        d = rng.normal(size=360) * rng.uniform(0.1, 20)
        if trial % 2:
            d = np.convolve(np.tile(d, 3), np.ones(15) / 15, "same")[360:720]
        d -= d.mean()
        w = W_BAR + d
        E = 0.5 * I * w * w
        assert np.std(E) <= I * (W_BAR + 0.5 * np.abs(d).max()) * np.std(d) * (1 + 1e-12)


def _synthetic_caps(**kw):
    base = dict(max_harmonic=4, gear_ratio=G, inertia_min_kg_m2=0.015, inertia_max_kg_m2=0.015,
                range_omega_rad_s=(0.8 * W_BAR, 2.4 * W_BAR), roller_load_max_N=3000.0,
                lift_slope_max_m_per_rad=0.02, friction_factor_max=0.0, tan_pressure_max=0.577,
                follower_mass_max_kg=0.05, guide_friction_power_max_W=0.0, friction_budget_J=math.inf)
    base.update(kw)
    return FamilyCaps(**base)


def test_bound_is_tight_when_the_engine_torque_lies_above_2H():
    # An engine whose torque has content only at cycle orders 11 and 14 (H = 4, so 2H = 8): no cam
    # can touch it, and with frictionless guides, a light follower and no plate the bound must be
    # the stock speed std within the ω̄ + Δ/2 factor and the speed coupling (measured: 0.974, Δ = 8 rad/s);
    # and random cams with springs (frictionless, inside the caps) never beat it.
    N = 1440
    th = _grid(N)
    T0 = 6.0 * np.sin(11 * th / G) + 4.0 * np.cos(14 * th / G + 1.0)
    zero = np.zeros(N)
    caps = _synthetic_caps()
    b = spectral_bound(th, T0, zero, zero, W_BAR, caps)
    stock = periodic_speed(th, lambda t, w: T0, caps.inertia_min_kg_m2, W_BAR).omega_rad_s.std()
    assert b.status == "certified"
    assert 0.97 * stock <= b.lower_bound_velocity_std_rad_s <= stock
    rng = np.random.default_rng(5)
    tried = 0
    for trial in range(60):
        coef = [(n, *rng.normal(0, 0.004 / n, 2)) for n in range(1, 5)]
        s, s1, s2 = _lift(th / G, coef)
        if np.abs(s1 / G).max() > caps.lift_slope_max_m_per_rad:
            continue
        kw = dict(rate_N_per_m=float(rng.uniform(2e4, 2e5)), preload_N=float(rng.uniform(300, 1500)),
                  mass_kg=caps.follower_mass_max_kg, base_radius_m=0.06, gear_ratio=G)
        ends = [mechanism_torque(s, s1 / G, s2 / G ** 2, w, **kw)[1]["axial_N"] for w in caps.range_omega_rad_s]
        if min(e.min() for e in ends) < 0 or max(e.max() for e in ends) > caps.roller_load_max_N:
            continue
        sol = periodic_speed(th, lambda t, w: T0 - mechanism_torque(s, s1 / G, s2 / G ** 2, w, **kw)[0],
                             caps.inertia_min_kg_m2, W_BAR)
        assert not sol.stalled
        assert sol.omega_rad_s.std() >= b.lower_bound_velocity_std_rad_s
        tried += 1
    assert tried >= 20


def test_an_excursion_forces_its_own_std():
    # Case 8 of the argument on sequences the model produces: periodic speeds of the synthetic engine
    # with a strong low-order torque (so the speed leaves every small band). Wherever the speed's
    # largest deviation exceeds Δ, its std must be at least the excursion bound for Δ; the bound is
    # positive once Δ/2 exceeds the one step that can leave the band (not at Δ = 1 rad/s here:
    # a 60 N m mechanism torque may move ω by about 0.5 rad/s in one 0.5° step).
    N = 1440
    th = _grid(N)
    zero = np.zeros(N)
    caps = _synthetic_caps()
    for amp in (5.0, 20.0, 60.0):
        T0 = amp * np.sin(th / G) + 0.3 * amp * np.cos(2 * th / G)
        w = periodic_speed(th, lambda t, w: T0, caps.inertia_min_kg_m2, W_BAR).omega_rad_s
        d = w - w.mean()
        for delta in (1.0, 5.0, 20.0):
            if np.abs(d).max() > delta:
                lb = excursion_bound(delta, theta_step_rad=th[1] - th[0], N=N, omega_mean=W_BAR, T0=T0, T1=zero,
                                     T2=zero, caps=caps, sigma_assumed=d.std())
                assert lb <= d.std()
                assert (lb > 0.0) == (delta >= 5.0)


def _optimum(H, frictionless=False):
    from balancecam.optimize.solve import solve_problem

    p = coarse_problem(VERY_COARSE, name=f"bound_h{H}", lift__max_harmonic=H)
    if frictionless:
        f = dataclasses.replace(p.mechanism.follower, friction_bushing=0.0, friction_guide=0.0)
        p = p.replace(mechanism=dataclasses.replace(p.mechanism, follower=f))
    out = solve_problem(p, progress=False)
    assert out.status == "optimal"
    return p, out


USED = ("max_pressure_angle_deg", "min_contact_force_N", "max_roller_load_N", "max_sliding_speed_m_s",
        "max_bush_pv_a_Pa_m_s", "max_bush_pv_b_Pa_m_s", "min_guide_overhang_m")


@pytest.mark.parametrize("frictionless", [False, True])
def test_bound_lies_below_every_design_of_a_small_family(frictionless):
    # H = 1 (so every order above 2 is out of the conservative mechanism's reach): the NLP's own
    # optimum (the best design of the family it finds) and random designs — a random first
    # harmonic with a random spring from the box — through the checking simulation. Every one that
    # meets the limits the argument uses (USED, and the lift range) must lie on or above the bound.
    # The bound is not vacuous: it keeps more than a third of the optimum (measured: 0.46 with
    # friction, 0.76 without).
    from balancecam.design import evaluate, mechanism_from_problem
    from balancecam.optimize.lift import NodeLift

    p, out = _optimum(1, frictionless)
    bound = out.bound.certified_velocity_std_rad_s
    best = out.evaluation.metrics["residual_velocity_std_rad_s"]
    assert out.bound.method == "spectral"
    assert bound <= best
    assert bound > (0.6 if frictionless else 0.35) * best
    rng = np.random.default_rng(6)
    M = out.settings.nodes
    phi = 2 * np.pi * np.arange(M) / M
    lo, hi = out.settings.lift_lower_m, out.settings.lift_upper_m
    cyc = out.cycle
    met = 0
    for trial in range(16):
        A, a0 = rng.uniform(0.004, 0.02), rng.uniform(-0.01, 0.004)
        nodes = a0 + A * np.cos(phi - rng.uniform(0, 2 * np.pi))
        d, C = rng.uniform(0.004, 0.0095), rng.uniform(4.5, 11.0)
        mech = mechanism_from_problem(p, NodeLift(nodes, 0.0), gear_ratio=cyc.gear_ratio, plate_thickness_m=0.012,
                                      max_harmonic=1, base_radius_m=0.05, preload_N=rng.uniform(300, 2000),
                                      wire_diameter_m=d, mean_diameter_m=C * d, active_coils=rng.uniform(3, 12),
                                      free_length_m=0.2)
        ev = evaluate(cyc, mech, p.design.constraints)
        if nodes.min() < lo or nodes.max() > hi or not all(ev.constraints[c]["satisfied"] for c in USED):
            continue
        met += 1
        assert ev.metrics["residual_velocity_std_rad_s"] >= bound
    assert met >= 3


def test_solve_records_both_bounds(coarse_design):
    # The record: the certified figure is the larger of the two, both are kept, with what the bound
    # assumes; and it lies below the design's own residual.
    rec = coarse_design.record
    b, m = rec["bound"], rec["metrics"]
    assert b["lower_bound_velocity_std_rad_s"] == max(b["convex_lower_bound_velocity_std_rad_s"],
                                                      b["spectral_lower_bound_velocity_std_rad_s"])
    assert m["lower_bound_velocity_std_rad_s"] == b["lower_bound_velocity_std_rad_s"]
    assert b["method"] == "spectral" and "max_harmonic" in b["assumes"]
    assert 0.0 < b["lower_bound_velocity_std_rad_s"] < m["residual_velocity_std_rad_s"]
    assert b["spectral_band_limit_order"] == 8 and b["spectral_friction_reach_J"] > 0.0
