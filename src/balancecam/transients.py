"""Inertia's price: how fast the crank speeds up, and how far it dips when the load steps.

A flywheel smooths the crank by storing energy; the same inertia slows every
change of the mean speed the governor asks for. This module marches the
crank's energy equation over many cycles with
:func:`balancecam.variability.multi_cycle_speed` (one call per cycle, each
started from the last one's end energy, so the load can follow a governor
between cycles) and reports

* :func:`acceleration` — the time from the operating point to the governed
  speed under a constant torque surplus (the throttle opened by a declared
  torque);
* :func:`load_step` — the speed after a load step at the operating point, the
  governor a proportional action through a first-order lag (a flyweight
  governor moving the throttle).

The torque is the engine's T0 + T1 ω + T2 ω² at each grid angle (any
mechanism folded in as its own such coefficients: :func:`speed_polynomial`).

References
----------
Cardoso, PhD thesis, Universidade da Beira Interior, 2026, Eq. 22–24 (the
crank's energy equation).
Ogata, K., *Modern Control Engineering*, 5th ed., Prentice Hall, 2010, §5-3
(the first-order lag, τ du/dt + u = K e).
"""

from __future__ import annotations

import math

import numpy as np

from .dynamics import cumulative_work
from .variability import multi_cycle_speed


def speed_polynomial(torque, theta_rad, speeds_rad_s) -> tuple:
    """Least-squares coefficients (c0, c1, c2) with torque(θ, ω) ≈ c0 + c1 ω + c2 ω² at each angle.

    Parameters
    ----------
    torque : callable
        ``torque(theta_rad, omega_rad_s) -> ndarray`` at constant speed [N m]
        (e.g. :meth:`balancecam.design.Mechanism.torque`).
    theta_rad : ndarray (N,)
        Crank angles [rad].
    speeds_rad_s : sequence of float
        At least three crank speeds spanning the range the fit serves [rad/s].

    Returns
    -------
    c0, c1, c2 : ndarray (N,)
        [N m], [N m s/rad], [N m s²/rad²].
    max_error_Nm : float
        Largest |fit − torque| at the sampled speeds [N m] (0 for a torque
        exactly quadratic in speed, as spring plus follower inertia plus guide
        friction proportional to the normal force are while the follower
        stays on the cam).
    """
    w = np.asarray(speeds_rad_s, dtype=float)
    if w.size < 3:
        raise ValueError("speed_polynomial needs at least three speeds")
    th = np.asarray(theta_rad, dtype=float)
    T = np.array([np.asarray(torque(th, np.full(th.size, wi)), dtype=float) for wi in w])   # (S, N)
    V = np.vander(w, 3, increasing=True)                                                   # (S, 3)
    coef, *_ = np.linalg.lstsq(V, T, rcond=None)
    err = float(np.max(np.abs(V @ coef - T)))
    return coef[0], coef[1], coef[2], err


def _cycle(theta, coeffs, inertia, omega_set, load, start):
    """One cycle from the speed profile ``start`` (its first point the cycle's start speed).

    Returns the speed at the grid angles (NaN on a stall), the speed at the
    cycle's closing point and the cycle's duration [s].
    """
    T0, T1, T2 = coeffs
    w = multi_cycle_speed(theta, (T0[None], T1[None], T2[None]), None, inertia, omega_set, load, 0.0,
                          omega_start=start)[0]
    if not np.all(np.isfinite(w)):
        return w, math.nan, math.nan
    h = theta[1] - theta[0]
    # the closing point's energy, with the same trapezoid multi_cycle_speed marched
    W = cumulative_work(T0 + T1 * w + T2 * w * w - load, h)
    e_end = 0.5 * inertia * start[0] ** 2 + W[-1]
    if e_end <= 0:
        return w, math.nan, math.nan
    w_end = math.sqrt(2.0 * e_end / inertia)
    closed = np.append(w, w_end)
    dt = float(np.sum(0.5 * h * (1.0 / closed[:-1] + 1.0 / closed[1:])))
    return w, w_end, dt


def _march(theta, coeffs, inertia, omega_start, omega_set, load_of, stop, max_cycles):
    """Cycles one after another; ``load_of(j, t, mean_prev)`` is cycle j's load, ``stop(t, mean)`` ends."""
    start = np.asarray(omega_start, dtype=float).copy()
    times, means, mins = [0.0], [float(np.mean(start))], [float(np.min(start))]
    t = 0.0
    for j in range(max_cycles):
        w, w_end, dt = _cycle(theta, coeffs, inertia, omega_set, load_of(j, t, means[-1]), start)
        if not math.isfinite(dt):
            return np.array(times), np.array(means), np.array(mins), True
        times.append(t + 0.5 * dt)   # a cycle's mean speed belongs to its middle
        t += dt
        means.append(float(np.mean(w)))
        mins.append(float(np.min(w)))
        start = np.concatenate([[w_end], w[1:]])
        if stop(t, means[-1]):
            break
    return np.array(times), np.array(means), np.array(mins), False


def acceleration(theta_rad, coeffs, inertia_kg_m2, omega_start, load_torque_Nm, surplus_Nm, omega_target_rad_s,
                 *, max_time_s: float = 30.0) -> dict:
    """Time from the operating point to ``omega_target_rad_s`` with the engine torque raised by ``surplus_Nm``.

    Parameters
    ----------
    theta_rad : ndarray (N,)
        Uniform crank grid over one cycle [rad].
    coeffs : tuple of ndarray (N,)
        (T0, T1, T2): net torque T0 + T1 ω + T2 ω² of engine and mechanism [N m, N m s, N m s²].
    inertia_kg_m2 : float
        Rotating inertia at the crank [kg m²].
    omega_start : ndarray (N,)
        Periodic speed at the operating point, the start [rad/s].
    load_torque_Nm : float
        The operating point's load (its periodic cycle-mean torque) [N m].
    surplus_Nm : float
        Constant extra engine torque from the start on [N m].
    omega_target_rad_s : float
        Governed speed to reach (cycle mean) [rad/s].
    max_time_s : float
        Give up after this long [s].

    Returns
    -------
    dict
        ``time_s`` (cycle-mean speed first at the target, linear between the
        cycles' middles; None if not reached), ``time_s_series`` (0, then
        each cycle's middle), ``mean_speed_rad_s`` (the start's mean, then each
        cycle's mean over crank angle), ``min_speed_rad_s``, ``stalled``.

    Notes
    -----
    With a torque independent of speed the mean speed rises at ΔT / I, so the
    time is I (ω_target − ω̄) / ΔT (the test's closed form); the engine's
    speed-dependent friction (T1) lengthens it.
    """
    th = np.asarray(theta_rad, dtype=float)
    load = float(load_torque_Nm) - float(surplus_Nm)
    omega_set = float(np.mean(omega_start))
    cap = int(max_time_s * omega_target_rad_s / (th[1] - th[0]) / th.size) + 2
    times, means, mins, stalled = _march(th, coeffs, inertia_kg_m2, omega_start, omega_set, lambda j, t, m: load,
                                         lambda t, m: m >= omega_target_rad_s or t >= max_time_s, cap)
    reached = np.nonzero(means >= omega_target_rad_s)[0]
    t_hit = None
    if reached.size:
        i = int(reached[0])
        t_hit = float(np.interp(omega_target_rad_s, means[i - 1:i + 1], times[i - 1:i + 1])) if i else 0.0
    return {"time_s": t_hit, "time_s_series": times, "mean_speed_rad_s": means, "min_speed_rad_s": mins,
            "stalled": stalled}


def load_step(theta_rad, coeffs, inertia_kg_m2, omega_start, load_torque_Nm, step_Nm, gain_Nm_s, lag_s,
              duration_s) -> dict:
    """Speed after a load step at the operating point, with a lagging proportional governor.

    Parameters
    ----------
    theta_rad, coeffs, inertia_kg_m2, omega_start, load_torque_Nm
        As for :func:`acceleration`.
    step_Nm : float
        Load added at t = 0 [N m].
    gain_Nm_s : float
        Governor gain K: engine torque added per rad/s below the set speed [N m s/rad].
    lag_s : float
        Governor time constant τ [s] (0: no lag).
    duration_s : float
        Time simulated [s].

    Returns
    -------
    dict
        ``dip_rad_s`` (set speed minus the lowest cycle-mean speed),
        ``min_speed_rad_s`` (lowest instantaneous speed), ``final_mean_rad_s``,
        ``droop_rad_s`` = step / K (the proportional governor's steady state),
        ``time_s_series``, ``mean_speed_rad_s``, ``min_speed_series_rad_s``,
        ``stalled``.

    Notes
    -----
    The governor's torque u follows τ du/dt + u = K (ω_set − ω̄) (Ogata §5-3),
    updated once per cycle from the last cycle's mean speed with the exact
    step of the lag, u ← u + (1 − e^{−Δt/τ}) (K e − u); the load of the next
    cycle is T_L + step − u. For the cycle-mean speed this is
    I dω̄/dt = u − step: a second-order response with natural frequency
    √(K/(I τ)) and damping ratio ½ √(I/(K τ)), so more inertia lowers and
    slows the dip; the steady state is ω_set − step/K.
    """
    th = np.asarray(theta_rad, dtype=float)
    omega_set = float(np.mean(omega_start))
    state = {"u": 0.0, "t": 0.0}

    def load_of(j, t, mean_prev):
        if j:
            dt = t - state["t"]
            a = 1.0 if lag_s <= 0 else 1.0 - math.exp(-dt / lag_s)
            state["u"] += a * (gain_Nm_s * (omega_set - mean_prev) - state["u"])
        state["t"] = t
        return float(load_torque_Nm) + float(step_Nm) - state["u"]

    cap = int(duration_s * omega_set / (th[1] - th[0]) / th.size * 2) + 4
    times, means, mins, stalled = _march(th, coeffs, inertia_kg_m2, omega_start, omega_set, load_of,
                                         lambda t, m: t >= duration_s, cap)
    return {"dip_rad_s": float(omega_set - means.min()), "min_speed_rad_s": float(mins.min()),
            "final_mean_rad_s": float(means[-1]), "droop_rad_s": float(step_Nm) / gain_Nm_s,
            "time_s_series": times, "mean_speed_rad_s": means, "min_speed_series_rad_s": mins, "stalled": stalled}
