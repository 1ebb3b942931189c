"""Stage 3: the crank angle of each crossing and the speed samples between them.

:func:`tooth_edges` finds the missing-tooth gap and the primary/secondary edge
sequences and gives every crossing its tooth angle (:class:`ToothEdges`);
:func:`edge_speeds` turns consecutive crossings into speed samples (pitch over
interval) at the interval mid-angles; :func:`speed_noise_std` their standard
deviation from crossing jitter and tooth errors.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from ..errors import UserError


@dataclass
class ToothEdges:
    """Crossings with their tooth angle, from :func:`tooth_edges`.

    Attributes
    ----------
    time_s : list of ndarray
        Crossing times [s] of each edge sequence used (primary first).
    angle_deg : list of ndarray
        Their crank angle relative to the first reference mark [deg].
    mark_times_s : ndarray
        Times of the primary edges at angle ≡ 0 (mod 360) [s].
    primary : str
        "rising" or "falling".
    teeth, missing_teeth : int
        The wheel.
    gap_ratio : float
        Median interval ratio found at the gaps (≈ missing_teeth + 1), NaN without gap.
    dropped : int
        Secondary crossings dropped (in a gap interval or not one per tooth).
    speed_from : list of bool
        Which sequences give speed samples (the primary always gives the
        angles; with ``edges`` naming the non-primary direction only the
        secondary gives speeds).
    """

    time_s: list
    angle_deg: list
    mark_times_s: np.ndarray
    primary: str
    teeth: int
    missing_teeth: int
    gap_ratio: float = np.nan
    dropped: int = 0
    speed_from: list = None


def _local_ratio(dt, window=7):
    """Interval over the running median of its neighbours (window intervals, edges clamped)."""
    n = dt.size
    half = window // 2
    pad = np.concatenate((np.full(half, dt[:window].mean()), dt, np.full(half, dt[-window:].mean())))
    med = np.median(sliding_window_view(pad, window), axis=1)[:n]
    return dt / med


def _gap_pitches(t, teeth, missing):
    """Pitch count per interval of one edge sequence, or an error message.

    Returns (steps, gaps, ratio) or (None, message, nan).
    """
    dt = np.diff(t)
    if missing == 0:
        return np.ones(dt.size, dtype=int), np.empty(0, dtype=int), np.nan
    r = _local_ratio(dt)
    threshold = 1.0 + 0.5 * missing                      # halfway between 1 and K+1 pitches
    gaps = np.flatnonzero(r > threshold)
    if gaps.size == 0:
        return None, (f"no missing-tooth gap found (largest interval ratio {r.max():.2f}, "
                      f"expected ≈{missing + 1} for {missing} missing)"), np.nan
    ratio = float(np.median(r[gaps]))
    if abs(ratio - (missing + 1)) > 0.25:
        hint = (f" (looks like {round(ratio) - 1} missing teeth)"
                if abs(ratio - round(ratio)) < 0.15 and round(ratio) >= 2 else "")
        return None, (f"gap interval ratio {ratio:.2f}, expected ≈{missing + 1} "
                      f"for {missing} missing teeth{hint}"), ratio
    between = np.diff(gaps)
    expected = teeth - missing
    wrong = between[between != expected]
    if wrong.size:
        found = np.unique(wrong)
        listed = ", ".join(str(int(x)) for x in found[:6]) + (", …" if found.size > 6 else "")
        return None, (f"found {listed} teeth between "
                      f"missing-tooth gaps, expected {expected} for a {teeth}-{missing} wheel "
                      "(wrong --teeth/--missing-teeth, or lost/extra crossings)"), ratio
    steps = np.ones(dt.size, dtype=int)
    steps[gaps] = missing + 1
    return steps, gaps, ratio


def tooth_edges(t_rise, t_fall, teeth, missing_teeth=0, edges="both", mark_after_s=None, label=""):
    """Assign a crank angle to each crossing.

    Parameters
    ----------
    t_rise, t_fall : ndarray
        Crossing times [s] from :func:`schmitt_crossings`.
    teeth : int
        Tooth positions on the wheel, including missing ones [-].
    missing_teeth : int
        Missing teeth forming the gap [-] (0: none).
    edges : {"both", "rising", "falling"}
        Which crossings give speed samples.
    mark_after_s : float, optional
        Without a gap, the reference mark is the first primary edge after this
        time [s] (a reference pulse or the trigger); default the first edge.
    label : str
        For error messages (the file name).

    Returns
    -------
    ToothEdges

    Notes
    -----
    Each edge sequence is examined separately. The missing-tooth gap is an
    interval longer than 1 + K/2 times the running median of 7 intervals (K
    missing teeth; expected K + 1, and the median gap ratio must be within
    ±0.25 of it), and the gaps must be N − K edges apart.
    The primary sequence is the first (rising, then falling) that shows this
    pattern cleanly; a VR signal's other sequence has its gap crossing in the
    middle of the flat gap, where noise sets its timing, so it is not used
    for the gap. The secondary sequence gets the primary's angles plus a fixed
    offset δ = median fraction of the pitch at which it occurs (the tooth's
    duty cycle; half a pitch for a VR sine); its crossings inside a gap
    interval, or in an interval with not exactly one crossing, are dropped.
    Each sequence sees every tooth, so using both halves the angle step.
    With ``edges`` = one direction only, that direction gives the speeds; if it
    is not the primary, the other one still provides the angles.
    """
    if edges not in ("both", "rising", "falling"):
        raise UserError(f"edges={edges!r}: allowed both, rising, falling")
    where = f"{label}: " if label else ""
    seqs = {"rising": np.asarray(t_rise, float), "falling": np.asarray(t_fall, float)}
    n_min = teeth + 2
    for name, t in seqs.items():
        if t.size < n_min:
            raise UserError(f"{where}too few crossings: {t.size} {name} zero crossings found, "
                            f"need more than {n_min} (one revolution of a {teeth}-tooth wheel); "
                            "is it the right channel, or is the signal flat/too noisy?")
    order = ["rising", "falling"] if edges != "falling" else ["falling", "rising"]
    results = {name: _gap_pitches(seqs[name], teeth, missing_teeth) for name in order}
    primary = next((n for n in order if results[n][0] is not None), None)
    if primary is None:
        raise UserError(f"{where}{results[order[0]][1]}")
    steps, gaps, ratio = results[primary]
    tp = seqs[primary]
    pitch = 360.0 / teeth
    pos = np.concatenate(([0], np.cumsum(steps)))          # in pitches from the first edge
    if missing_teeth > 0:
        mark_idx = gaps[0] + 1
    else:
        after = tp[0] if mark_after_s is None else mark_after_s
        cand = np.flatnonzero(tp >= after)
        if cand.size == 0:
            raise UserError(f"{where}no tooth edge after the reference time {after:g} s")
        mark_idx = int(cand[0])
    ang_p = (pos - pos[mark_idx]) * pitch
    is_mark = np.mod(np.round(ang_p / pitch).astype(int), teeth) == 0
    out_t, out_a = [tp], [ang_p]
    use = [edges in ("both", primary)]
    dropped = 0
    if not (edges == primary):
        use.append(True)
        ts = seqs["falling" if primary == "rising" else "rising"]
        k = np.searchsorted(tp, ts) - 1                      # primary interval holding each crossing
        ok = (k >= 0) & (k < tp.size - 1)
        k_ok = k[ok]
        counts = np.bincount(k_ok, minlength=tp.size - 1)
        single = counts[k_ok] == 1
        normal = steps[k_ok] == 1
        keep = np.flatnonzero(ok)[single & normal]
        dropped = int(ts.size - keep.size)
        n_normal = int(np.sum(steps == 1))
        if keep.size < 0.9 * n_normal:
            raise UserError(f"{where}{primary} and other edges do not alternate: only {keep.size} of "
                            f"{n_normal} tooth intervals hold exactly one opposite crossing")
        kk = k[keep]
        frac = (ts[keep] - tp[kk]) / (tp[kk + 1] - tp[kk])
        delta = float(np.median(frac))
        out_t.append(ts[keep])
        out_a.append(ang_p[kk] + delta * pitch)
    return ToothEdges(out_t, out_a, tp[is_mark], primary, teeth, missing_teeth, ratio, dropped, use)


def edge_speeds(edges: ToothEdges):
    """Speed samples from consecutive crossings of each sequence.

    Parameters
    ----------
    edges : ToothEdges
        From :func:`tooth_edges`.

    Returns
    -------
    angle_deg : ndarray
        Mid-angle of each interval relative to the first mark [deg], sorted.
    omega_rad_s : ndarray
        Mean speed over the interval, Δθ/Δt [rad/s].

    Notes
    -----
    ω = Δθ/Δt is the mean over the interval; assigned to the mid-angle it
    differs from the point value by ≈ Δθ² ω''/24 (0.03 % for a 10° pitch on a
    GX120 idle profile). Only intervals of one pitch, or of K + 1 pitches across
    the gap in the primary sequence, are used (the secondary sequence's
    intervals across a gap are skipped, having a dropped end). Timing jitter
    σ_t per crossing gives σ_ω = ω²√2 σ_t / Δθ per sample.
    """
    pitch = 360.0 / edges.teeth
    angles, speeds = [], []
    flags = edges.speed_from or [True] * len(edges.time_s)
    for i, (t, a) in enumerate(zip(edges.time_s, edges.angle_deg)):
        if not flags[i]:
            continue
        da = np.diff(a)
        dt = np.diff(t)
        n_p = np.round(da / pitch)
        use = (n_p == 1) | ((i == 0) & (n_p == edges.missing_teeth + 1))
        angles.append(0.5 * (a[1:] + a[:-1])[use])
        speeds.append(np.radians(da[use]) / dt[use])
    a = np.concatenate(angles)
    w = np.concatenate(speeds)
    o = np.argsort(a)
    return a[o], w[o]


def speed_noise_std(omega_rad_s, pitch_deg, timing_std_s=0.0, tooth_error_std_deg=0.0, passes=1.0):
    """Standard deviation of one speed sample from crossing jitter and tooth errors.

    Parameters
    ----------
    omega_rad_s : array_like
        Speed [rad/s].
    pitch_deg : float
        Tooth pitch 360/N [deg].
    timing_std_s : float
        Random timing error of one crossing, σ_t ≈ σ_v / |dv/dt| [s].
    tooth_error_std_deg : float
        Rms displacement of a crossing from its nominal angle that repeats every
        revolution (tooth spacing error, and the crossing shift caused by
        tooth-height scatter) [deg].
    passes : float or array_like
        Independent passes averaged (runs × cycles); divides the jitter
        variance only — the tooth error is the same in every pass [-].

    Returns
    -------
    ndarray
        σ_ω [rad/s].

    Notes
    -----
    ω = Δθ/Δt with Δt the difference of two crossing times and Δθ the
    difference of two crossing angles: δω/ω = δΔθ/Δθ − δΔt/Δt, so
    :math:`\\sigma_\\omega^2 = 2\\omega^2\\sigma_\\varepsilon^2/\\Delta\\theta^2 +
    2\\omega^4\\sigma_t^2/(\\Delta\\theta^2 n)` (Δθ in rad). Adjacent samples of
    one edge sequence share a crossing: correlation −½ at one pitch.
    """
    w = np.asarray(omega_rad_s, float)
    dth = np.radians(pitch_deg)
    var = 2 * w**2 * (np.radians(tooth_error_std_deg) / dth) ** 2 \
        + 2 * w**4 * timing_std_s**2 / (dth**2 * np.asarray(passes, float))
    return np.sqrt(var)
