"""The thesis' cam construction (§4.3, Eq. 102-111): the cam built from the crank torque by forward Euler.

:func:`thesis_cam` builds the cam exactly as the thesis does (torque resampled
to the construction step, moving average, mean removed, Eq. 105-107 stepped,
Eq. 108-111 for the points) and checks the result with
:func:`balancecam.cam.profile_check`; :mod:`balancecam.seed` chooses its inputs
for a problem. :func:`construction_lift` is the same recursion as one
expression for numbers and CasADi symbols (the NLP's ``construction`` lift
family) and :func:`construction_residuals` its Euler steps as equality rows.

The geometry, the lift laws and the smoothing operators are
:mod:`balancecam.cam`'s; the conventions (cam angle, lift, signs) are those of
``docs/cam.md``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ._backend import is_symbolic
from .cam import (SMOOTHING_KINDS, PeriodicLift, PeriodicSpline, moving_average, profile_check,
                  resample_periodic, smooth_moving_average, smooth_periodic)
from .errors import UserError
from .mechanism import spring_energy, spring_force

TORQUE_CONVENTIONS = ("thesis", "energy")
THESIS_SMOOTHING = ("movmean", "box", "gaussian", "none")


@dataclasses.dataclass(frozen=True)
class ThesisCam:
    """Result of :func:`thesis_cam` (arrays have ``N + 1`` entries, ``i = 0..N``, one cam turn).

    Attributes
    ----------
    crank_angle_rad, cam_angle_rad : ndarray
        ``theta_i = i * step``, ``phi_i = theta_i / gear_ratio`` [rad].
    torque_crank_Nm : ndarray
        Crank-side torque tracked (resampled, smoothed, mean removed) [N m].
    torque_cam_Nm : ndarray
        ``T_cam`` used in Eq. 106 [N m] (``= torque_crank`` in the thesis
        convention, ``gear_ratio * torque_crank`` in the energy convention).
    mean_torque_removed_Nm : float
        Mean subtracted before the construction (0 if not subtracted) [N m].
    radius_m, lift_m, spring_force_N : ndarray
        ``r_i`` (Eq. 107), ``r_i - r_initial``, ``F_s`` (Eq. 105) [m, m, N].
    pressure_angle_rad : ndarray
        ``arctan`` of Eq. 106 [rad].
    pitch_xy_m, surface_xy_m : ndarray, shape (N + 1, 2)
        Eq. 108-109 and Eq. 110-111 [m].
    closure_error_m : float
        ``r_N - r_0`` over one revolution [m]; reported, never hidden.
    stored_energy_J, cam_work_J : ndarray
        Spring energy ``U(r_i) - U(r_0)`` and ``sum_j<=i T_cam,j dphi`` [J].
    lift_law : PeriodicLift
        Periodic C2 spline through the linearly detrended lift
        ``s_i - closure_error * i / N`` (``i = 0..N-1``).
    detrend_m : float
        The closure error removed by that detrend [m].
    check : dict
        :func:`balancecam.cam.profile_check` of ``lift_law`` plus ``closure_error_m``,
        ``eq106_max_abs_pressure_angle_deg`` (the construction's own angle),
        ``min_spring_force_N``, ``max_spring_force_N`` and
        ``spring_force_positive``: if the spring force reaches zero (the cam
        dips more than ``P/k`` below ``r_initial``, i.e. the torque asks the
        spring for more than ``P^2/(2k)`` below its start) Eq. 106 divides by
        a non-positive force and the profile is meaningless; it is reported,
        not fixed.
    """

    crank_angle_rad: np.ndarray
    cam_angle_rad: np.ndarray
    torque_crank_Nm: np.ndarray
    torque_cam_Nm: np.ndarray
    mean_torque_removed_Nm: float
    radius_m: np.ndarray
    lift_m: np.ndarray
    spring_force_N: np.ndarray
    pressure_angle_rad: np.ndarray
    pitch_xy_m: np.ndarray
    surface_xy_m: np.ndarray
    closure_error_m: float
    stored_energy_J: np.ndarray
    cam_work_J: np.ndarray
    lift_law: PeriodicLift
    detrend_m: float
    check: dict


def thesis_cam(crank_angle_deg, torque_Nm, spring_rate, preload, initial_radius, roller_radius,
               step_deg=10.0, window_points=12, gear_ratio=2.0, torque_convention="thesis",
               subtract_mean=True, smoothing="movmean", movmean_endpoints="periodic"):
    r"""Build the cam exactly as the thesis does (Eq. 102-111), gear ratio explicit.

    Parameters
    ----------
    crank_angle_deg : array_like
        Crank angles of the torque samples over one cycle (``360 * gear_ratio``
        degrees) [deg], any step; a duplicated endpoint is ignored.
    torque_Nm : array_like
        Crank torque the mechanism should absorb (positive: the spring is
        compressed) [N m]; typically the engine torque, whose mean is the load.
    spring_rate : float
        ``k`` [N/m] (Table 7: 24.2e3).
    preload : float
        ``P`` [N] (Table 7: 242).
    initial_radius : float
        ``r_initial = r_base`` [m] (Table 7: 0.05), the pitch radius at which
        the spring force equals ``P``.
    roller_radius : float
        [m] (Table 7: 0.008).
    step_deg : float, default 10
        Construction crank step ``Delta theta`` [deg]; must divide the cycle.
    window_points : int, default 12
        Moving-average window [points at ``step_deg``].
    gear_ratio : float, default 2
        Crank turns per cam turn [-].
    torque_convention : {"thesis", "energy"}
        ``"thesis"``: ``T_cam = T_crank`` (Eq. 106 as printed) with
        ``Delta phi = Delta theta / gear_ratio``; the spring then stores
        ``1/gear_ratio`` of the crank work. ``"energy"``: ``T_cam = gear_ratio *
        T_crank`` so ``T_cam dphi = T_crank dtheta``.
    subtract_mean : bool, default True
        Remove the mean torque first (needed for closure).
    smoothing : {"movmean", "box", "gaussian", "none"}
        ``"movmean"``: the discrete moving average (MATLAB convention);
        ``"box"``/``"gaussian"``: :func:`balancecam.cam.smooth_periodic` of width
        ``window_points * step_deg``, centred where ``movmean`` centres its
        window (half a step early for an even window).
    movmean_endpoints : {"periodic", "shrink"}
        Endpoint handling of ``"movmean"`` (MATLAB's default is ``"shrink"``).

    Returns
    -------
    ThesisCam

    Notes
    -----
    Forward Euler as printed, starting from :math:`r_0 = r_{initial}`:

    .. math::
        \tan\psi_i = \frac{T_{cam,i}}{r_{i-1}\,(k(r_{i-1} - r_{base}) + P)}, \qquad
        r_i = r_{i-1} + \Delta\varphi\, r_{i-1}\tan\psi_i

    (Eq. 105-107), with :math:`T_{cam,i}` taken at :math:`\theta_i`, then
    Eq. 108-111 for the points. Hence
    :math:`F_s(r_{i-1})(r_i - r_{i-1}) = T_{cam,i}\Delta\varphi` exactly, and
    the stored energy :math:`U(r_i) - U(r_0)` exceeds the work sum by
    :math:`\tfrac k2\sum (r_j - r_{j-1})^2` (first-order Euler error).
    """
    if torque_convention not in TORQUE_CONVENTIONS:
        raise UserError(f"torque_convention: {torque_convention!r} is not one of {TORQUE_CONVENTIONS}")
    n, t, mean = _construction_torque(crank_angle_deg, torque_Nm, step_deg, window_points, gear_ratio,
                                      subtract_mean, smoothing, movmean_endpoints)
    t_cam = t * (gear_ratio if torque_convention == "energy" else 1.0)
    dphi = math.radians(step_deg) / gear_ratio

    r, tan_psi = _euler_radius(t_cam, dphi, spring_rate, preload, initial_radius)
    psi = np.arctan(tan_psi)
    theta = np.radians(step_deg) * np.arange(n + 1)
    phi = theta / gear_ratio
    pitch = np.column_stack([r * np.cos(phi), r * np.sin(phi)])
    surface = pitch - roller_radius * np.column_stack([np.cos(phi - psi), np.sin(phi - psi)])
    lift = r - initial_radius
    force = spring_force(lift, spring_rate, preload)
    energy = spring_energy(lift, spring_rate, preload)
    work = np.concatenate([[0.0], np.cumsum(t_cam[1:] * dphi)])
    closure = float(r[-1] - r[0])
    detrended = lift[:-1] - closure * np.arange(n) / n
    law = PeriodicLift(PeriodicSpline.uniform(n), detrended.copy())
    check = profile_check(law, initial_radius, roller_radius, 0.0, gear_ratio)
    check.update({
        "closure_error_m": closure,
        "eq106_max_abs_pressure_angle_deg": float(np.degrees(np.abs(psi).max())),
        "min_spring_force_N": float(force.min()),
        "max_spring_force_N": float(force.max()),
        "spring_force_positive": bool(force.min() > 0.0),
    })
    return ThesisCam(
        crank_angle_rad=theta, cam_angle_rad=phi, torque_crank_Nm=t, torque_cam_Nm=t_cam,
        mean_torque_removed_Nm=mean, radius_m=r, lift_m=lift, spring_force_N=force,
        pressure_angle_rad=psi, pitch_xy_m=pitch, surface_xy_m=surface,
        closure_error_m=closure, stored_energy_J=energy, cam_work_J=work,
        lift_law=law, detrend_m=closure, check=check)


def _construction_torque(crank_angle_deg, torque_Nm, step_deg, window_points, gear_ratio, subtract_mean,
                         smoothing, movmean_endpoints):
    """:func:`thesis_cam`'s torque on its construction grid: ``(N, T_0..T_N [N m], the mean removed [N m])``.

    Resampled to ``step_deg``, smoothed, its mean removed (when ``subtract_mean``), the first value
    repeated at the end (T_N = T_0).

    Raises
    ------
    UserError
        An unknown smoothing, or a step that does not divide the cycle.
    """
    if smoothing not in THESIS_SMOOTHING:
        raise UserError(f"smoothing: {smoothing!r} is not one of {THESIS_SMOOTHING}")
    cycle = 360.0 * gear_ratio
    n_float = cycle / step_deg
    n = int(round(n_float))
    if n < 3 or abs(n - n_float) > 1e-9:
        raise UserError(f"step_deg: {step_deg} must divide the cycle of {cycle} deg")
    theta_deg = step_deg * np.arange(n)
    t = resample_periodic(crank_angle_deg, torque_Nm, theta_deg, cycle)
    if smoothing == "movmean":
        t = moving_average(t, window_points, movmean_endpoints)
    elif smoothing in SMOOTHING_KINDS:
        # centred like MATLAB's movmean: half a step early for an even window
        shift = -0.5 * step_deg if int(window_points) % 2 == 0 else 0.0
        t = smooth_periodic(t, window_points * step_deg, smoothing, cycle, shift)
    mean = float(np.mean(t)) if subtract_mean else 0.0
    t = np.append(t - mean, t[0] - mean)  # i = 0..N, T_N = T_0
    return n, t, mean


def _euler_radius(t_cam, dphi, spring_rate, preload, initial_radius):
    """Pitch radius r_0..r_N [m] and tan ψ of the thesis' forward-Euler construction (Eq. 105–107).

    ``t_cam`` is the cam torque at each construction point [N m], ``dphi`` the cam step [rad].
    """
    n = t_cam.size - 1
    r = np.empty(n + 1)
    tan_psi = np.empty(n + 1)
    r[0] = initial_radius
    tan_psi[0] = t_cam[0] / (initial_radius * preload)
    for i in range(1, n + 1):
        fs = spring_force(r[i - 1] - initial_radius, spring_rate, preload)
        tan_psi[i] = t_cam[i] / (r[i - 1] * fs)
        r[i] = r[i - 1] + dphi * r[i - 1] * tan_psi[i]
    return r, tan_psi


# ---------------------------------------------------------------------------
# the construction as a smooth function (the NLP's `construction` lift family)
# ---------------------------------------------------------------------------


def construction_lift(torque_Nm, n_points, rate_N_per_m, preload_N, gear_ratio=2.0, step_deg=10.0,
                      torque_convention="thesis"):
    r"""The thesis' construction (Eq. 102–107 after the moving average of §4.3.1) as an explicit function.

    One function for numbers and CasADi symbols (any of ``n_points``,
    ``rate_N_per_m``, ``preload_N`` may be symbolic): the NLP's
    ``construction`` lift family is this expression.

    Parameters
    ----------
    torque_Nm : array_like
        Crank torque at the construction's crank angles ``theta_i = i * step_deg``,
        ``i = 0..N-1`` over one cycle (numbers) [N m].
    n_points : float or casadi
        Moving-average window [samples at ``step_deg``] (12 in the thesis), continuous
        (:func:`balancecam.cam.smooth_moving_average`).
    rate_N_per_m : float or casadi
        Spring rate ``k`` [N/m].
    preload_N : float or casadi
        Spring force at zero lift (pitch radius ``r_initial``) [N]. (``design-seed``
        with ``preload_reference = "base-circle"`` puts ``P`` at the smallest pitch
        radius ``r_b``; the force at zero lift is then ``P + k (r_initial - r_b)``.)
    gear_ratio : float, default 2
        Crank turns per cam turn [-].
    step_deg : float, default 10
        Construction crank step ``Delta theta`` [deg] (Table 7).
    torque_convention : {"thesis", "energy"}
        ``"thesis"``: ``T_cam = T_crank`` as Eq. 106 is printed; ``"energy"``:
        ``T_cam = gear_ratio * T_crank`` (``T_cam dphi = T_crank dtheta``).

    Returns
    -------
    dict
        ``torque_smoothed_Nm`` (N,) the smoothed, mean-free crank torque;
        ``lift_m`` list of ``N + 1`` lifts ``s_i = r_i - r_initial`` (``s_0 = 0``);
        ``closure_error_m`` ``s_N - s_0``; ``knots_m`` list of ``N`` detrended lifts
        ``s_i - closure * i / N`` (the stated correction that closes the profile,
        as :func:`thesis_cam`), to be joined by ``PeriodicSpline.uniform(N)``;
        ``cam_step_rad`` ``Delta phi``.

    Notes
    -----
    Eq. 105–107 with forward Euler from :math:`r_0 = r_{initial}`:
    :math:`\tan\psi_i = T_{cam,i}/(r_{i-1} F_s(r_{i-1}))`,
    :math:`r_i = r_{i-1} + \Delta\varphi\, r_{i-1}\tan\psi_i`, so
    :math:`s_i = s_{i-1} + \Delta\varphi\,T_{cam,i}/(k s_{i-1} + P)` (the radius
    cancels), with :math:`T_{cam,N} = T_{cam,0}`. Summing
    :math:`F_s(s_{i-1})(s_i - s_{i-1}) = T_{cam,i}\Delta\varphi` over a cycle of a
    mean-free torque gives :math:`P c + \tfrac k2 c^2 = \tfrac k2\sum(s_i - s_{i-1})^2`
    for the closure :math:`c`: the Euler profile never closes by itself
    (:math:`c > 0`), so a closure constraint would be infeasible and the
    linear detrend is the correction.
    """
    if torque_convention not in TORQUE_CONVENTIONS:
        raise UserError(f"torque_convention: {torque_convention!r} is not one of {TORQUE_CONVENTIONS}")
    t = np.asarray(torque_Nm, dtype=float).ravel()
    n = t.size
    smooth = smooth_moving_average(t, n_points)
    smooth = smooth - float(np.mean(t))      # the mean (the load) is removed, as thesis_cam's subtract_mean
    gain = gear_ratio if torque_convention == "energy" else 1.0
    dphi = math.radians(step_deg) / gear_ratio
    sym = is_symbolic(smooth)
    tc = [gain * (smooth[i] if sym else float(smooth[i])) for i in range(n)] + [None]
    tc[n] = tc[0]
    s = [0.0 * preload_N]
    for i in range(1, n + 1):
        s.append(s[-1] + dphi * tc[i] / (rate_N_per_m * s[-1] + preload_N))
    closure = s[n] - s[0]
    knots = [s[i] - closure * (i / n) for i in range(n)]
    return {"torque_smoothed_Nm": smooth, "torque_cam_Nm": tc, "lift_m": s, "closure_error_m": closure,
            "knots_m": knots, "cam_step_rad": dphi}


def construction_residuals(lift_m, torque_cam_Nm, rate_N_per_m, preload_N, cam_step_rad):
    r"""Residuals of the construction's Euler steps (Eq. 105–107), zero on :func:`construction_lift`'s lift [J].

    Parameters
    ----------
    lift_m : sequence of (float or casadi), length N + 1
        ``s_0..s_N`` [m].
    torque_cam_Nm : sequence of (float or casadi), length N + 1
        ``T_cam,0..T_cam,N`` (``construction_lift(...)["torque_cam_Nm"]``) [N m].
    rate_N_per_m, preload_N : float or casadi
        ``k`` [N/m] and the force at zero lift ``P`` [N].
    cam_step_rad : float
        ``Delta phi`` [rad].

    Returns
    -------
    list
        :math:`(s_i - s_{i-1})(k s_{i-1} + P) - \Delta\varphi\,T_{cam,i}`, ``i = 1..N``:
        the spring's work over a step equals the cam torque's (the NLP's
        transcription of the recursion, free of its division).
    """
    return [(lift_m[i] - lift_m[i - 1]) * (rate_N_per_m * lift_m[i - 1] + preload_N) - cam_step_rad * torque_cam_Nm[i]
            for i in range(1, len(lift_m))]
