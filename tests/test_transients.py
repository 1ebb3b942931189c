"""Transients: the multi-cycle march against closed forms and an independent ODE integration."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from balancecam import transients as tr
from balancecam.dynamics import periodic_speed

N = 360
GRID = np.arange(N) * 4 * math.pi / N          # a four-stroke cycle at 2°
ZERO = np.zeros(N)


def sine(amplitude=20.0):
    return (amplitude * np.sin(2.0 * GRID), ZERO, ZERO)


def start(coeffs, inertia, wbar):
    T0, T1, T2 = coeffs
    return periodic_speed(GRID, lambda t, w: T0 + T1 * w + T2 * w * w, inertia, wbar)


def test_identical_cycles_without_surplus_stay_periodic():
    # no surplus, no step: the march from the periodic solution repeats it (energy closes every cycle)
    co, I, wbar = sine(), 0.05, 157.08
    per = start(co, I, wbar)
    out = tr.load_step(GRID, co, I, per.omega_rad_s, per.load_torque_Nm, 1e-12, 1.0, 0.0, 1.0)
    np.testing.assert_allclose(out["mean_speed_rad_s"], wbar, rtol=1e-9)


@pytest.mark.parametrize("inertia", [0.015, 0.075])
def test_acceleration_time_is_inertia_times_speed_gain_over_surplus(inertia):
    # A speed-independent torque: the cycle-mean speed rises at ΔT/I, so t = I Δω/ΔT (closed form). The
    # crossing is interpolated between cycle middles on a line; the cycle ripple (±A/2/(I ω̄) on ~170 rad/s)
    # moves each cycle's mean by less than 0.1 %: 0.5 %.
    co, wbar, target, surplus = sine(), 157.08, 376.99, 5.0
    per = start(co, inertia, wbar)
    acc = tr.acceleration(GRID, co, inertia, per.omega_rad_s, per.load_torque_Nm, surplus, target)
    assert acc["time_s"] == pytest.approx(inertia * (target - wbar) / surplus, rel=5e-3)
    assert not acc["stalled"]


def test_load_step_dip_against_an_independent_ode():
    # The cycle-mean speed with the lagging governor is I dx/dt = u − ΔT, τ du/dt = −K x − u (x = ω̄ − ω_set).
    # solve_ivp integrates that pair; the march updates u once per cycle from the last cycle's mean, a delay
    # of about one cycle (0.013 s at 2000 rad/s) against τ = 0.1 s and a 0.6 s period: 3 % on the dip.
    co, I, wbar, step, K, tau = sine(5.0), 0.05, 2000.0, 2.0, 0.5, 0.1
    per = start(co, I, wbar)
    out = tr.load_step(GRID, co, I, per.omega_rad_s, per.load_torque_Nm, step, K, tau, 1.5)

    def rhs(t, y):
        x, u = y
        return [(u - step) / I, (-K * x - u) / tau]

    sol = solve_ivp(rhs, (0.0, 1.5), [0.0, 0.0], max_step=1e-3, rtol=1e-9, atol=1e-12)
    dip = -sol.y[0].min()
    assert out["dip_rad_s"] == pytest.approx(dip, rel=0.03)
    # ζ = ½ √(I/(K τ)) = 0.5 < 1: the dip overshoots the droop ΔT/K, and the speed settles at the droop
    assert out["dip_rad_s"] > out["droop_rad_s"] == pytest.approx(step / K, rel=1e-12)
    assert wbar - out["final_mean_rad_s"] == pytest.approx(step / K, rel=0.02)


def test_more_inertia_lowers_the_dip_and_slows_the_acceleration():
    co, wbar = sine(), 157.08
    dips, times = [], []
    for inertia in (0.015, 0.03, 0.075):
        per = start(co, inertia, wbar)
        dips.append(tr.load_step(GRID, co, inertia, per.omega_rad_s, per.load_torque_Nm, 2.0, 0.2, 0.05, 2.0)["dip_rad_s"])
        times.append(tr.acceleration(GRID, co, inertia, per.omega_rad_s, per.load_torque_Nm, 5.0, 376.99)["time_s"])
    assert dips[0] > dips[1] > dips[2]
    assert times[0] < times[1] < times[2]


def test_speed_polynomial_is_exact_for_a_quadratic_torque():
    a, b, c = np.sin(GRID), 0.01 * np.cos(GRID), 1e-5 * np.sin(3 * GRID)
    c0, c1, c2, err = tr.speed_polynomial(lambda t, w: a + b * w + c * w * w, GRID, [100.0, 200.0, 300.0, 400.0])
    np.testing.assert_allclose(np.stack([c0, c1, c2]), np.stack([a, b, c]), rtol=0, atol=1e-10)
    assert err < 1e-10
