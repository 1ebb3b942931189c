"""Stage 5: one record on the uniform cycle grid, the average over runs, the speed figures.

:func:`run_profile` resamples a record's speed samples on the cycle grid and
averages its passes; :func:`average_runs` gives the mean and the run-to-run
scatter; :func:`speed_statistics` the thesis' speed figures over crank angle.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline

from ..dynamics import speed_metrics
from ..errors import UserError


@dataclass
class RunProfile:
    """Speed of one record on the uniform cycle grid.

    Attributes
    ----------
    omega_rad_s : ndarray
        Cycle profile: mean over the record's passes at each grid angle [rad/s].
    passes : ndarray
        Per complete cycle profiles, shape (n_cycles, M) [rad/s] (may be empty).
    coverage : ndarray
        Passes covering each grid angle [-].
    n_crossings : int
        Crossings used.
    """

    omega_rad_s: np.ndarray
    passes: np.ndarray
    coverage: np.ndarray
    n_crossings: int = 0
    info: dict = field(default_factory=dict)


def run_profile(phi_deg, omega_rad_s, grid_deg, cycle_deg=720.0, label=""):
    """Resample unwrapped speed samples on the cycle grid and average the passes.

    Parameters
    ----------
    phi_deg : ndarray
        Unwrapped crank angle of the speed samples, increasing [deg].
    omega_rad_s : ndarray
        Speed samples [rad/s].
    grid_deg : ndarray
        Uniform grid over one cycle [deg], endpoint excluded.
    cycle_deg : float
        Cycle length [deg].
    label : str
        For error messages.

    Returns
    -------
    RunProfile

    Notes
    -----
    A not-a-knot cubic spline through the (unevenly spaced, half-pitch) speed
    samples is evaluated at φ = c·cycle + θ_g for every cycle c whose point
    lies inside the record; partial cycles at the ends count where they
    cover. Every grid angle must be covered at least once.
    """
    where = f"{label}: " if label else ""
    phi = np.asarray(phi_deg, float)
    keep = np.concatenate(([True], np.diff(phi) > 1e-9))
    phi, w = phi[keep], np.asarray(omega_rad_s, float)[keep]
    spl = CubicSpline(phi, w)
    c_lo = int(np.floor(phi[0] / cycle_deg))
    c_hi = int(np.floor(phi[-1] / cycle_deg))
    rows = []
    for c in range(c_lo, c_hi + 1):
        x = c * cycle_deg + grid_deg
        row = np.where((x >= phi[0]) & (x <= phi[-1]), spl(np.clip(x, phi[0], phi[-1])), np.nan)
        rows.append(row)
    rows = np.asarray(rows)
    cov = np.sum(np.isfinite(rows), axis=0)
    if np.any(cov == 0):
        span = phi[-1] - phi[0]
        raise UserError(f"{where}record covers {span:.0f}° of crank angle; need at least one "
                        f"full {cycle_deg:.0f}° cycle (longer time window or more revolutions)")
    prof = np.nanmean(rows, axis=0)
    full = rows[np.all(np.isfinite(rows), axis=1)]
    return RunProfile(prof, full, cov)


#: The keys of :func:`balancecam.dynamics.speed_metrics` and the names ``summary.json`` gives them.
_SUMMARY_KEYS = {"omega_mean_rad_s": "mean_rad_s", "omega_std_rad_s": "std_rad_s",
                 "omega_amplitude_rad_s": "amplitude_rad_s", "omega_min_rad_s": "min_rad_s",
                 "omega_max_rad_s": "max_rad_s", "speed_fluctuation_coefficient": "cs"}


def speed_statistics(omega_rad_s) -> dict:
    """Thesis-style speed figures over crank angle (§3.4.1, §4.5).

    Parameters
    ----------
    omega_rad_s : ndarray
        Speed on a uniform crank angle grid over one cycle [rad/s].

    Returns
    -------
    dict
        ``mean_rad_s``, ``std_rad_s`` (population std over angle),
        ``amplitude_rad_s`` (max − min), ``min_rad_s``, ``max_rad_s``,
        ``cs`` (amplitude / mean, Eq. 26).

    Notes
    -----
    The figures are those of the simulation, :func:`balancecam.dynamics.speed_metrics`,
    under the shorter names of ``balancecam measure``'s ``summary.json``.
    """
    figures = speed_metrics(omega_rad_s)
    return {short: figures[key] for key, short in _SUMMARY_KEYS.items()}


def average_runs(profiles):
    """Mean and run-to-run standard deviation at each grid angle.

    Parameters
    ----------
    profiles : sequence of ndarray
        Run profiles on the same grid [rad/s].

    Returns
    -------
    mean, std : ndarray
        Mean [rad/s] and sample standard deviation across runs (ddof = 1; zeros
        for a single run) [rad/s].
    """
    P = np.asarray(profiles, float)
    mean = P.mean(axis=0)
    std = P.std(axis=0, ddof=1) if P.shape[0] > 1 else np.zeros_like(mean)
    return mean, std
