"""Stage 2: rising and falling zero crossings of the tooth signal (Schmitt trigger)."""

from __future__ import annotations

import numpy as np

from ..errors import UserError


def schmitt_crossings(time_s, volts, upper=None, lower=None, hysteresis=0.3, remove_dc=True):
    """Rising and falling zero crossings with hysteresis and sub-sample interpolation.

    Parameters
    ----------
    time_s : ndarray
        Uniform sample times [s].
    volts : ndarray
        Signal [V].
    upper, lower : float, optional
        Schmitt thresholds [V] (after DC removal). Default ±``hysteresis`` ×
        the half range of the signal.
    hysteresis : float
        Threshold as a fraction of the half range (0.5th–99.5th percentile) [-].
    remove_dc : bool
        Subtract the mid-range (mean of the 0.5th and 99.5th percentiles) first,
        so the zero line is the middle of the swing (robust for VR sines and
        LDR square waves alike; unlike the mean it ignores the duty cycle).

    Returns
    -------
    t_rise, t_fall : ndarray
        Crossing times [s].

    Notes
    -----
    A Schmitt trigger: the state goes high when v > upper and low when
    v < lower. At every low→high transition the crossing time is that of the
    last upward zero crossing before it, linearly interpolated between the two
    samples that straddle zero: t = t_j + Δt · (−v_j)/(v_{j+1} − v_j). Noise
    that wiggles around zero without reaching the opposite threshold (e.g. the
    long flat stretch of a VR signal at a missing tooth) makes no edge.
    Timing error of one crossing: σ_t = σ_v √((1−f)² + f²) / |dv/dt| with f
    the fractional position between the samples; on average over f the
    variance is 2/3 of σ_v²/(dv/dt)² (white noise σ_v, incl. quantisation LSB²/12).
    """
    t = np.asarray(time_s, dtype=float)
    v = np.asarray(volts, dtype=float)
    lo_p, hi_p = np.percentile(v, [0.5, 99.5])
    if remove_dc:
        v = v - 0.5 * (lo_p + hi_p)
    half = 0.5 * (hi_p - lo_p)
    upper = hysteresis * half if upper is None else float(upper)
    lower = -hysteresis * half if lower is None else float(lower)
    if not upper > lower:
        raise UserError(f"Schmitt thresholds: upper={upper:g} V must exceed lower={lower:g} V")
    level = np.where(v > upper, 1, np.where(v < lower, -1, 0))
    idx = np.flatnonzero(level)
    if idx.size < 2:
        return np.empty(0), np.empty(0)
    states = level[idx]
    change = np.flatnonzero(np.diff(states) != 0) + 1      # positions in idx where state flips
    k = idx[change]                                       # sample index of the flip
    rising = states[change] > 0
    up = np.flatnonzero((v[:-1] <= 0) & (v[1:] > 0))       # zero crossing between j and j+1
    dn = np.flatnonzero((v[:-1] >= 0) & (v[1:] < 0))

    def interp(cands, flips):
        j = cands[np.searchsorted(cands, flips, side="left") - 1]
        return t[j] + (t[j + 1] - t[j]) * (-v[j]) / (v[j + 1] - v[j])

    return interp(up, k[rising]), interp(dn, k[~rising])
