"""Crankshaft speed over one cycle: periodic steady state, stall, time-domain check.

The crankshaft with total rotating inertia :math:`I` obeys the energy form of
the flywheel equation (thesis Eq. 22–24) over crank angle :math:`\\theta`:

.. math::

    \\frac{d}{d\\theta}\\left(\\tfrac12 I \\omega^2\\right)
        = T(\\theta, \\omega) - T_L ,

where :math:`T` is the net driving torque (engine minus mechanism; positive
drives the crank) and :math:`T_L` the constant load torque. In periodic steady
state the load balances the cycle mean of :math:`T`, and the speed's mean over
crank angle equals the nominal speed. Statistics are taken over crank angle,
uniformly sampled, as the thesis does (§3.3.2, §4.5): standard deviation,
amplitude (max − min) and the coefficient of speed fluctuation
:math:`C_s = (\\omega_{max} - \\omega_{min}) / \\bar\\omega` (Eq. 25–26).
"""

from __future__ import annotations

import dataclasses
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

TorqueFn = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclasses.dataclass(frozen=True)
class SpeedSolution:
    """Result of :func:`periodic_speed`.

    Attributes
    ----------
    theta_rad : ndarray
        Crank angle grid [rad] (uniform, endpoint excluded).
    omega_rad_s : ndarray
        Crank speed at each grid angle [rad/s]. After a stall the entries past
        the stall angle are 0.
    torque_Nm : ndarray
        Net driving torque evaluated on the solution [N m].
    load_torque_Nm : float
        Constant load torque that balances the cycle [N m].
    stalled : bool
        True if no periodic solution with the requested mean speed exists: the
        stored kinetic energy cannot carry the crank through the cycle.
    stall_angle_rad : float or None
        Crank angle where the speed reaches zero, integrating from θ = 0 at the
        nominal speed with the load of the constant-speed cycle (thesis Fig. 58).
    converged : bool
    iterations : int
    """

    theta_rad: np.ndarray
    omega_rad_s: np.ndarray
    torque_Nm: np.ndarray
    load_torque_Nm: float
    stalled: bool
    stall_angle_rad: float | None
    converged: bool
    iterations: int


def cumulative_work(torque, step_rad):
    """Cumulative trapezoidal work of a periodic torque on a uniform grid.

    Parameters
    ----------
    torque : ndarray, shape (N,)
        Torque at the grid angles [N m]; the grid is periodic (point N is point 0).
    step_rad : float
        Grid step [rad].

    Returns
    -------
    work : ndarray, shape (N + 1,)
        Work done from angle 0 to each grid angle, including the closing point [J].
    """
    torque = np.asarray(torque, dtype=float)
    seg = 0.5 * step_rad * (torque + np.roll(torque, -1))
    return np.concatenate([[0.0], np.cumsum(seg)])


def _energy_offset(W, inertia, omega_mean):
    """Kinetic energy at θ = 0 so that the crank-angle mean of ω equals ``omega_mean``.

    Returns None if even the smallest admissible offset (speed reaching 0 at
    the energy minimum) gives a mean above ``omega_mean``: no periodic solution.
    """
    lo = -W.min()

    def mean_speed(E0):
        return np.mean(np.sqrt(np.maximum(2.0 * (E0 + W) / inertia, 0.0)))

    if mean_speed(lo) >= omega_mean:
        return None
    hi = lo + 0.5 * inertia * omega_mean**2 * 4 + 1.0
    while mean_speed(hi) < omega_mean:
        hi *= 2.0
    return brentq(lambda E0: mean_speed(E0) - omega_mean, lo, hi, xtol=1e-14, rtol=1e-15)


def stall_angle(theta_rad, torque_Nm, load_torque_Nm, inertia_kg_m2, omega0_rad_s):
    """Crank angle at which the speed reaches zero, or None if it never does.

    Integrates the energy equation forward from θ = ``theta_rad[0]`` at speed
    ``omega0_rad_s`` over one cycle with the torque frozen at its constant-speed
    values (the thesis' Fig. 58 experiment: remove the flywheel and watch the
    crank stop).

    Parameters
    ----------
    theta_rad : ndarray
        Uniform crank angle grid [rad], endpoint excluded.
    torque_Nm : ndarray
        Net driving torque at the grid angles [N m].
    load_torque_Nm : float
        Load torque [N m].
    inertia_kg_m2 : float
        Rotating inertia [kg m²].
    omega0_rad_s : float
        Speed at the start [rad/s].
    """
    h = theta_rad[1] - theta_rad[0]
    W = cumulative_work(torque_Nm, h) - load_torque_Nm * h * np.arange(theta_rad.size + 1)
    E = 0.5 * inertia_kg_m2 * omega0_rad_s**2 + W
    below = np.nonzero(E <= 0.0)[0]
    if below.size == 0:
        return None
    i = below[0]
    if i == 0:
        return float(theta_rad[0])
    frac = E[i - 1] / (E[i - 1] - E[i])
    return float(theta_rad[0] + (i - 1 + frac) * h)


def periodic_speed(theta_rad, torque: TorqueFn, inertia_kg_m2: float, omega_mean_rad_s: float,
                   *, tol: float = 1e-10, max_iter: int = 200) -> SpeedSolution:
    """Periodic steady-state crank speed for a speed-dependent torque.

    Parameters
    ----------
    theta_rad : ndarray, shape (N,)
        Uniform crank angle grid over one cycle [rad], endpoint excluded.
    torque : callable
        ``torque(theta_rad, omega_rad_s) -> ndarray`` net driving torque [N m]
        (engine minus mechanism, load excluded) at each grid angle for the
        speed at that angle.
    inertia_kg_m2 : float
        Total rotating inertia referred to the crank [kg m²].
    omega_mean_rad_s : float
        Mean crank speed over crank angle [rad/s] (the operating point).
    tol : float
        Convergence tolerance on the speed, relative to ``omega_mean_rad_s``.
    max_iter : int
        Fixed-point iterations on the speed-dependent torque.

    Returns
    -------
    SpeedSolution

    Notes
    -----
    Trapezoidal integration of the energy equation on the periodic grid:
    :math:`E_{i+1} - E_i = h (T_i + T_{i+1})/2 - h T_L`, with
    :math:`E = \\tfrac12 I \\omega^2` (thesis Eq. 24). Periodicity fixes
    :math:`T_L = \\overline{T}`; the free constant :math:`E_0` is set so that the
    crank-angle mean of ω is the nominal speed. The speed-dependent torque
    (reciprocating inertia, dipper, hydrodynamic friction, follower inertia) is
    handled by fixed-point iteration, which converges quickly because those
    terms change by a few per cent across the speed swing.

    When no periodic solution with that mean exists (the energy swing exceeds
    what the inertia can store: thesis Fig. 58, no flywheel), the result is
    ``stalled=True`` with the stall angle from :func:`stall_angle`, and the
    speed is integrated from θ = 0 until the stall (zeros after it). If that
    forward run does not reach zero within the first cycle, the stall angle is
    where the cycle's cumulative energy is lowest: the point where the slowest
    orbit that could have this mean speed would stop.
    """
    theta = np.asarray(theta_rad, dtype=float)
    n = theta.size
    if n < 4:
        raise ValueError("theta_rad needs at least 4 points")
    h = theta[1] - theta[0]
    if not np.allclose(np.diff(theta), h, rtol=1e-9, atol=1e-12):
        raise ValueError("theta_rad must be uniformly spaced")
    I = float(inertia_kg_m2)
    wbar = float(omega_mean_rad_s)
    omega = np.full(n, wbar)
    converged = False
    it = 0
    for it in range(1, max_iter + 1):
        T = np.asarray(torque(theta, omega), dtype=float)
        TL = float(T.mean())
        W = cumulative_work(T, h)[:-1] - TL * h * np.arange(n)
        E0 = _energy_offset(W, I, wbar)
        if E0 is None:
            T0 = np.asarray(torque(theta, np.full(n, wbar)), dtype=float)
            TL0 = float(T0.mean())
            angle = stall_angle(theta, T0, TL0, I, wbar)
            W0 = cumulative_work(T0, h)[:-1] - TL0 * h * np.arange(n)
            if angle is None:  # would reach zero speed at the energy minimum of the cycle
                angle = float(theta[np.argmin(W0)])
            E = 0.5 * I * wbar**2 + W0
            w = np.sqrt(np.clip(2.0 * E / I, 0.0, None))
            if angle is not None:
                w[theta >= angle] = 0.0
            return SpeedSolution(theta, w, T0, TL0, True, angle, False, it)
        new = np.sqrt(2.0 * (E0 + W) / I)
        change = np.max(np.abs(new - omega))
        omega = new
        if change <= tol * wbar:
            converged = True
            break
    T = np.asarray(torque(theta, omega), dtype=float)
    return SpeedSolution(theta, omega, T, float(T.mean()), False, None, converged, it)


def speed_metrics(omega_rad_s) -> dict:
    """Speed statistics over crank angle (thesis §3.3.2, §4.5; Eq. 25–26).

    Parameters
    ----------
    omega_rad_s : ndarray
        Speed at uniformly spaced crank angles over one cycle [rad/s].

    Returns
    -------
    dict
        ``omega_mean_rad_s``, ``omega_std_rad_s`` (population standard
        deviation over crank angle), ``omega_amplitude_rad_s`` (max − min),
        ``omega_min_rad_s``, ``omega_max_rad_s`` and
        ``speed_fluctuation_coefficient`` :math:`C_s = (\\omega_{max}-\\omega_{min})/\\bar\\omega`.
    """
    w = np.asarray(omega_rad_s, dtype=float)
    mean = float(w.mean())
    amp = float(w.max() - w.min())
    return {
        "omega_mean_rad_s": mean,
        "omega_std_rad_s": float(w.std()),
        "omega_amplitude_rad_s": amp,
        "omega_min_rad_s": float(w.min()),
        "omega_max_rad_s": float(w.max()),
        "speed_fluctuation_coefficient": amp / mean if mean > 0 else float("nan"),
    }


def torque_metrics(torque_Nm) -> dict:
    """Standard deviation and amplitude of a torque over crank angle (thesis §4.3.1, §4.6)."""
    t = np.asarray(torque_Nm, dtype=float)
    return {"torque_std_Nm": float(t.std()), "torque_amplitude_Nm": float(t.max() - t.min())}


def time_domain_speed(theta_rad, torque: TorqueFn, inertia_kg_m2: float, load: Callable[[float], float],
                      omega0_rad_s: float, cycles: int, *, theta0_rad: float = 0.0, rtol: float = 1e-9,
                      atol: float = 1e-9):
    """Integrate the crank's equation of motion in time (scipy ``solve_ivp``).

    An independent check of :func:`periodic_speed`: :math:`I\\dot\\omega = T(\\theta,\\omega) - T_L(\\omega)`
    (thesis Eq. 23), :math:`\\dot\\theta = \\omega`, from ``omega0_rad_s`` at θ = 0,
    for ``cycles`` engine cycles. The torque, known on the periodic grid, is
    interpolated linearly in angle.

    Parameters
    ----------
    theta_rad : ndarray
        Uniform grid over one cycle [rad], endpoint excluded.
    torque : callable
        ``torque(theta_grid, omega_array)`` as for :func:`periodic_speed`; it is
        evaluated at the single current speed on the whole grid and interpolated.
    inertia_kg_m2 : float
    load : callable
        ``load(omega) -> T_L`` [N m]; a speed-dependent load gives the unique
        operating point the time integration settles to.
    omega0_rad_s : float
        Initial speed [rad/s] (0 = from rest).
    cycles : int
        Number of engine cycles to integrate.
    theta0_rad : float
        Crank angle at the start [rad].

    Returns
    -------
    omega_last : ndarray
        Speed on ``theta_rad`` during the last cycle [rad/s].
    """
    theta = np.asarray(theta_rad, dtype=float)
    period = (theta[1] - theta[0]) * theta.size
    grid = np.append(theta, period)

    def rhs(t, y):
        th, w = y
        phase = th % period
        Tg = np.asarray(torque(theta, np.full(theta.size, w)), dtype=float)
        Tg = np.append(Tg, Tg[0])
        return [w, (np.interp(phase, grid, Tg) - load(w)) / inertia_kg_m2]

    def cycle_end(t, y):
        return y[0] - theta0_rad - cycles * period
    cycle_end.terminal = True

    start = np.ceil(theta0_rad / period + 1e-12) * period  # first cycle boundary after the start
    targets = start + (cycles - 2) * period + theta
    sol = solve_ivp(rhs, (0.0, 1e4), [theta0_rad, omega0_rad_s], method="DOP853", rtol=rtol, atol=atol,
                    events=cycle_end, max_step=1e-3)
    th, w = sol.y
    if th[-1] < targets[-1]:
        raise RuntimeError("time-domain integration ended before the last cycle (stalled?)")
    return np.interp(targets, th, w)
