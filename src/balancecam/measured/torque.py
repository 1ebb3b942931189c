"""Stage 6: the net torque T = I dω/dt of a periodic speed profile, and its noise.

:func:`torque_from_speed` smooths the speed (:func:`periodic_moving_average`) and
differentiates its kinetic energy periodically; :func:`torque_noise_std` gives
the torque's standard deviation from random speed errors.
"""

from __future__ import annotations

import numpy as np

from ..cam import moving_average_matrix
from ..errors import UserError


def periodic_moving_average(x, points):
    """Centred moving average over ``points`` samples, wrapping around the cycle.

    Parameters
    ----------
    x : ndarray
        Periodic samples on a uniform grid.
    points : int
        Window length [samples]; 1 = no smoothing. An even length uses
        half-weights at both ends so the window stays centred.

    Returns
    -------
    ndarray

    Notes
    -----
    Transfer function for cycle order k on an M-point grid: for odd ``points``
    = p, :math:`H_k = \\sin(\\pi k p/M) / (p\\sin(\\pi k/M))`; it preserves the
    cycle mean and is applied as a circulant matrix (exact circular convolution).

    An odd window is :func:`balancecam.cam.moving_average` with periodic ends
    (its matrix, :func:`balancecam.cam.moving_average_matrix`). An even one
    differs from it on purpose: the cam's is MATLAB's ``movmean``
    (the thesis' construction), centred half a step early, which would shift the
    torque by half a grid step; here the mean of that window and the next one
    (p + 1 taps, half weights at the ends) puts it back on the sample.
    """
    x = np.asarray(x, dtype=float)
    if int(points) <= 1:
        return x.copy()
    return _window_matrix(x.size, points) @ x


def _window_matrix(n, points):
    """Circulant matrix S of :func:`periodic_moving_average` on ``n`` samples (``y = S @ x``)."""
    p = int(points)
    if p <= 1:
        return np.eye(n)
    if p >= n:
        raise UserError(f"smoothing window {p} samples is not shorter than the cycle ({n} samples)")
    s = moving_average_matrix(n, p, "periodic")
    if p % 2 == 0:   # movmean's even window ends half a step early: average it with the next sample's
        s = 0.5 * (s + np.roll(s, -1, axis=0))
    return s


def torque_from_speed(omega_rad_s, inertia_kg_m2, step_deg, smooth_points=1):
    """Net crank torque T = I dω/dt = I ω dω/dθ from a periodic speed profile.

    Parameters
    ----------
    omega_rad_s : ndarray, shape (M,)
        Speed on a uniform periodic grid over one cycle [rad/s].
    inertia_kg_m2 : float
        Rotating inertia referred to the crank (engine + flywheel; thesis
        §3.3.2: 14.74e-3 kg m² for the GX120) [kg m²].
    step_deg : float
        Grid step [deg].
    smooth_points : int
        Periodic moving-average window applied to ω before differentiating
        [samples]; 1 = none (:func:`periodic_moving_average`).

    Returns
    -------
    ndarray, shape (M,)
        Net torque (driving minus load) [N m]; zero mean by construction.

    Notes
    -----
    :math:`T_i = \\frac{I}{2}\\,\\frac{\\omega_{i+1}^2 - \\omega_{i-1}^2}{2h}`
    (periodic central difference of the kinetic energy ½Iω², the thesis'
    energy equation Eq. 24 in differential form). It equals
    I ω_i (ω_{i+1} − ω_{i−1})/2h up to O((Δω)²/ω), its truncation error is
    O(h²) and its sum over the cycle is exactly zero (steady state: the mean
    driving torque equals the load, which speed alone cannot reveal).

    Noise: see :func:`torque_noise_std` (for the default interleaved edges
    without smoothing σ_T = √3 I ω̄ σ_ω / Δθ, Δθ the tooth pitch in rad).
    """
    w = periodic_moving_average(omega_rad_s, smooth_points)
    h = np.radians(step_deg)
    return inertia_kg_m2 * (np.roll(w, -1) ** 2 - np.roll(w, 1) ** 2) / (4.0 * h)


def torque_noise_std(omega_rad_s, sigma_omega_rad_s, inertia_kg_m2, step_deg, smooth_points=1,
                     correlation=((2, -0.5),), covariance=None):
    """Standard deviation of the torque of :func:`torque_from_speed` from random speed errors.

    Parameters
    ----------
    omega_rad_s : ndarray, shape (M,)
        Speed on the grid [rad/s].
    sigma_omega_rad_s : float or ndarray
        Standard deviation of the speed error at each grid point [rad/s].
    inertia_kg_m2 : float
        Inertia [kg m²].
    step_deg : float
        Grid step [deg].
    smooth_points : int
        Moving-average window [samples], as in :func:`torque_from_speed`.
    correlation : sequence of (lag, rho)
        Correlation of the speed errors at a grid lag; the default (−½ at lag 2)
        describes interleaved rising/falling samples on a half-pitch grid:
        neighbours come from different edge sequences (independent), next
        neighbours from the same one and share a crossing.
    covariance : ndarray, shape (M, M), optional
        Full covariance of the speed errors [rad²/s²]; replaces
        ``sigma_omega_rad_s`` and ``correlation`` (e.g. for tooth spacing
        errors, whose pattern correlates neighbouring samples).

    Returns
    -------
    ndarray, shape (M,)
        σ_T [N m].

    Notes
    -----
    Linearised: δT = I ω ∘ (D S δω) with S the circulant moving average and D
    the periodic central difference 1/(2h); Var δT = diag(A C Aᵀ) with
    C = Σ R Σ, R circulant with the given correlations. Without smoothing and
    with the default correlation this is σ_T = √3 I ω σ_ω / (2h).
    """
    w = np.asarray(omega_rad_s, float)
    M = w.size
    eye = np.eye(M)
    S = _window_matrix(M, smooth_points)
    h = np.radians(step_deg)
    D = (np.roll(eye, 1, axis=1) - np.roll(eye, -1, axis=1)) / (2 * h)   # (Dx)_i = (x_{i+1}-x_{i-1})/2h
    A = inertia_kg_m2 * w[:, None] * (D @ S)
    if covariance is None:
        R = eye.copy()
        for lag, rho in correlation:
            R += rho * (np.roll(eye, lag, axis=1) + np.roll(eye, -lag, axis=1))
        sig = np.broadcast_to(np.asarray(sigma_omega_rad_s, float), (M,))
        C = sig[:, None] * R * sig[None, :]
    else:
        C = np.asarray(covariance, float)
    return np.sqrt(np.einsum("ij,jk,ik->i", A, C, A))
