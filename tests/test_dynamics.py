"""Periodic steady state of the crank: closed forms and a second method (solve_ivp)."""

import math

import numpy as np

from balancecam.dynamics import cumulative_work, periodic_speed, speed_metrics, stall_angle, time_domain_speed


def _grid(n=720, period=4 * math.pi):
    return np.linspace(0.0, period, n, endpoint=False)


def test_sinusoidal_torque_matches_energy_closed_form():
    # T = A sin(θ/2): E(θ) = E0 + 2A(1 − cos(θ/2)); ω = sqrt(2E/I) exactly (Eq. 24),
    # so the trapezoidal solution must match the closed form to its O(h²) error.
    th = _grid(2880)
    A, I, wbar = 15.0, 0.0147, 157.0
    sol = periodic_speed(th, lambda t, w: A * np.sin(t / 2), I, wbar)
    E = 2 * A * (1 - np.cos(th / 2))
    # find E0 from the mean-speed condition independently, by bisection
    lo, hi = 1.0, 1e4
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if np.mean(np.sqrt(2 * (mid + E) / I)) < wbar else (lo, mid)
    expected = np.sqrt(2 * (lo + E) / I)
    np.testing.assert_allclose(sol.omega_rad_s, expected, rtol=1e-6)  # h = 0.25°: trapezoid error ~1e-8 J
    assert sol.converged and not sol.stalled
    np.testing.assert_allclose(sol.load_torque_Nm, 0.0, atol=1e-12)


def test_cs_equals_energy_swing_over_I_omega_squared():
    # Eq. 27: U2 − U1 = Cs I ω² holds to first order in Cs; at Cs ≈ 0.05 the
    # second-order term is ~Cs/2 relative, so 3 % tolerance.
    th = _grid(1440)
    A, I, wbar = 10.0, 0.0147, 157.0
    sol = periodic_speed(th, lambda t, w: A * np.sin(t / 2), I, wbar)
    cs = speed_metrics(sol.omega_rad_s)["speed_fluctuation_coefficient"]
    swing = 4 * A
    np.testing.assert_allclose(cs * I * wbar**2, swing, rtol=0.03)


def test_periodic_solution_matches_time_domain_from_rest():
    # Second method: integrate I dω/dt = T − T_L(ω) in time from rest with a load
    # law that motors the crank up from standstill and is almost constant near
    # the operating speed (cubic governor). After the transient the last cycle
    # must coincide with the periodic steady state of the same mean speed.
    th = _grid(720)
    I = 0.0147
    torque = lambda t, w: 2.0 + 12 * np.sin(t / 2) + 6 * np.sin(t) - 2e-5 * w * w * np.sin(2 * t)
    Tbar = 2.0
    wbar = 157.0
    load = lambda w: Tbar + 3e-4 * (w - wbar) ** 3
    w_td = time_domain_speed(th, torque, I, load, 0.0, cycles=12)
    sol = periodic_speed(th, torque, I, float(np.mean(w_td)))
    # within-cycle load variation: 3e-4·(±4 rad/s)³ ≈ ±0.02 N m of a 12 N m torque swing
    np.testing.assert_allclose(w_td, sol.omega_rad_s, rtol=2e-3)
    np.testing.assert_allclose(speed_metrics(w_td)["omega_std_rad_s"],
                               speed_metrics(sol.omega_rad_s)["omega_std_rad_s"], rtol=0.02)


def test_no_periodic_solution_is_a_stall_at_an_angle():
    # An energy deficit of 40 J before 180° with only ½Iω² = 15.4 J stored: stalls.
    th = _grid(1440)
    I, wbar = 1.254e-3, 157.0
    sol = periodic_speed(th, lambda t, w: -20 * np.sin(t / 2) + 5 * np.sin(t), I, wbar)
    assert sol.stalled
    assert sol.stall_angle_rad is not None and 0 < sol.stall_angle_rad < math.pi
    assert np.all(np.isfinite(sol.omega_rad_s))


def test_stall_angle_closed_form():
    # Constant deficit T − T_L = −1 N m from ½Iω0² = 10 J: stops after 10 rad.
    th = _grid(4000, period=20.0)
    angle = stall_angle(th, np.full(th.size, -1.0), 0.0, 2.0, math.sqrt(10.0))
    np.testing.assert_allclose(angle, 10.0, rtol=1e-9)


def test_cumulative_work_of_constant_torque():
    w = cumulative_work(np.full(8, 3.0), 0.5)
    np.testing.assert_allclose(w, 1.5 * np.arange(9), rtol=1e-12)
