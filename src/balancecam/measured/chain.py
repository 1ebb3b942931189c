"""The whole chain: one record (:func:`process_record`), several runs (:func:`measure`)."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from ..errors import UserError, warn
from .crossings import schmitt_crossings
from .phase import CYCLE_DEG, CYCLE_PHASE_METHODS, cycle_shift, reference_pulses
from .profiles import average_runs, run_profile, speed_statistics
from .scope import ScopeRecord, check_record, read_scope_csv
from .teeth import edge_speeds, tooth_edges
from .torque import torque_from_speed


@dataclass
class MeasureResult:
    """Output of :func:`measure`.

    Attributes
    ----------
    theta_deg : ndarray
        Cycle grid [deg].
    omega_rad_s, omega_std_rad_s : ndarray
        Mean speed over runs and its run-to-run standard deviation [rad/s].
    torque_Nm : ndarray
        Net torque of the mean speed (smoothed as requested) [N m].
    torque_raw_Nm : ndarray
        Net torque without smoothing [N m].
    runs : list of RunProfile
        Per-record profiles.
    summary : dict
        Statistics (per run, mean, torque) and parameters, as written to summary.json.
    """

    theta_deg: np.ndarray
    omega_rad_s: np.ndarray
    omega_std_rad_s: np.ndarray
    torque_Nm: np.ndarray
    torque_raw_Nm: np.ndarray
    runs: list
    summary: dict


def process_record(record: ScopeRecord, teeth, *, missing_teeth=0, channel=None, reference_channel=None,
                   cycle="four-stroke", cycle_phase=None, offset_deg=0.0, edges="both",
                   hysteresis=0.3, remove_dc=True, grid_deg=None, signature_ratio=1.5):
    """One record through the chain: checks, crossings, tooth angles, phase, cycle grid.

    Parameters
    ----------
    record : ScopeRecord
        The record.
    teeth : int
        Tooth positions on the wheel [-].
    missing_teeth, channel, reference_channel, cycle, cycle_phase, offset_deg, edges, hysteresis, remove_dc, grid_deg, signature_ratio
        As in :func:`measure`.

    Returns
    -------
    profile : RunProfile
        The record's speed on the grid, with ``info`` (format, crossings used,
        gap ratio, phase method and shift, cycles covered).
    grid_deg : ndarray
        The cycle grid [deg].
    step_deg : float
        Its step [deg].

    Raises
    ------
    UserError
        Any failed check, naming the file and what was found.
    """
    if cycle not in CYCLE_DEG:
        raise UserError(f"cycle={cycle!r}: allowed {sorted(CYCLE_DEG)}")
    cyc = CYCLE_DEG[cycle]
    label = record.path
    check_record(record)
    ch_name, v = record.channel(channel)
    t = record.time_s
    if np.ptp(v) <= 0:
        raise UserError(f"{label}: channel {ch_name} is flat; no tooth signal")
    t_r, t_f = schmitt_crossings(t, v, hysteresis=hysteresis, remove_dc=remove_dc)
    method = cycle_phase or ("reference" if reference_channel else ("speed" if missing_teeth else "trigger"))
    if method not in CYCLE_PHASE_METHODS:
        raise UserError(f"cycle phase {method!r}: allowed {CYCLE_PHASE_METHODS}")
    pulses = None
    if reference_channel is not None:
        rname, rv = record.channel(reference_channel)
        if rname == ch_name:
            raise UserError(f"{label}: the reference channel {rname} is the tooth channel")
        pulses = reference_pulses(t, rv, hysteresis)
        if pulses.size == 0:
            raise UserError(f"{label}: no phase reference found: channel {rname} has no pulses")
    elif method == "reference":
        raise UserError("cycle phase 'reference' needs --reference-channel")
    if missing_teeth == 0 and method == "speed":
        raise UserError(f"{label}: no angular reference: a wheel without missing teeth needs "
                        "--reference-channel or --cycle-phase trigger")
    mark_after = None
    if missing_teeth == 0:
        mark_after = float(pulses[0]) if method == "reference" else float(t[0])
    te = tooth_edges(t_r, t_f, teeth, missing_teeth, edges, mark_after_s=mark_after, label=label)
    if missing_teeth == 0 and method == "reference" and cyc == 720.0:
        # without a gap every pulse must be 2N primary edges after the first one
        ang = np.interp(pulses, te.time_s[0], te.angle_deg[0])
        phase = np.mod(ang - ang[0] + 360.0, 720.0) - 360.0
        if np.any(np.abs(phase) > 0.5 * 360.0 / teeth + 1e-9):
            raise UserError(f"{label}: reference pulses are not 720° apart by tooth count "
                            f"(found offsets {np.round(phase, 1).tolist()}°): wrong --teeth?")
    check_sample_rate(te, float(np.median(np.diff(t))), teeth, label)
    a_rel, w = edge_speeds(te)
    pitch = 360.0 / teeth
    grid_step = (pitch / 2 if edges == "both" else pitch) if grid_deg is None else float(grid_deg)
    if not (0 < grid_step <= 30 and abs(cyc / grid_step - round(cyc / grid_step)) < 1e-9):
        raise UserError(f"grid step {grid_step:g}°: must divide {cyc:.0f}° and be at most 30°")
    shift = cycle_shift(a_rel, w, te, method, cyc, pulses, offset_deg, signature_ratio, label)
    grid = np.arange(round(cyc / grid_step)) * grid_step
    prof = run_profile(a_rel + shift, w, grid, cyc, label)
    prof.n_crossings = int(sum(x.size for x in te.time_s))
    prof.info = {"file": record.path, "format": record.fmt, "channel": ch_name,
                 "sample_interval_s": float(np.median(np.diff(t))), "samples": int(t.size),
                 "primary_edges": te.primary, "crossings_used": prof.n_crossings,
                 "secondary_dropped": te.dropped,
                 "gap_ratio": te.gap_ratio, "cycle_phase": method, "shift_deg": shift,
                 "complete_cycles": int(prof.passes.shape[0]),
                 "revolutions": float((a_rel[-1] - a_rel[0]) / 360.0)}
    return prof, grid, grid_step


MIN_SAMPLES_PER_TOOTH = 4.0
"""Fewest samples per tooth period (median over a record) accepted [-].

The crossing times are interpolated between samples, so their error grows with
the sample interval against the tooth period. Measured on the shipped example
(ten VR records of a 36-1 wheel at 1500 rpm, scripts/regenerate_measured_example.py
settings, resampled at 2.5 to 50 kSa/s; truth 7.14 N m): the torque std reads
8.63 N m (+21 %) at 2.8 samples per tooth, 7.98 (+12 %) at 3.3, 7.71 (+8 %) at
3.9, 7.54 (+6 %) at 4.4, 7.19 (+0.7 %) at 5.6 and within 1.6 % from 7.8 up.
Single-source (this model's synthetic records), not a published limit."""
WARN_SAMPLES_PER_TOOTH = 8.0
"""Below this many samples per tooth period a record is read with a warning (see above)."""


def check_sample_rate(edges, sample_interval_s, teeth, label=""):
    """Refuse (or warn on) a record sampled too slowly for its tooth spacing.

    Parameters
    ----------
    edges : ToothEdges
        The record's tooth crossings (:func:`balancecam.measured.teeth.tooth_edges`).
    sample_interval_s : float
        [s].
    teeth : int
        Tooth positions on the wheel [-].
    label : str
        The file, for the message.

    Returns
    -------
    float
        Samples per tooth period (the median over the record) [-].

    Notes
    -----
    The tooth period of each primary interval is its duration divided by the
    pitches it spans (the gap spans ``missing_teeth + 1``); their median over
    the sample interval is compared with :data:`MIN_SAMPLES_PER_TOOTH`
    (refused) and :data:`WARN_SAMPLES_PER_TOOTH` (a warning), the figures
    those limits were measured with.
    """
    t, a = np.asarray(edges.time_s[0], float), np.asarray(edges.angle_deg[0], float)
    if t.size < 2 or not sample_interval_s > 0:
        return math.inf
    pitches = np.diff(a) / (360.0 / teeth)
    ok = pitches > 0.5
    if not ok.any():
        return math.inf
    period = float(np.median(np.diff(t)[ok] / pitches[ok]))
    n = period / sample_interval_s
    rate = 1.0 / sample_interval_s
    if n < MIN_SAMPLES_PER_TOOTH:
        raise UserError(f"{label}: sampled at {rate:.4g} Sa/s, {n:.2g} samples per tooth period "
                        f"({period * 1e6:.0f} us); at least {MIN_SAMPLES_PER_TOOTH:g} are needed (the torque "
                        f"is then off by more than 8 %): record at {WARN_SAMPLES_PER_TOOTH / period:.3g} Sa/s or more")
    if n < WARN_SAMPLES_PER_TOOTH:
        warn(f"{label}: sampled at {rate:.4g} Sa/s, {n:.2g} samples per tooth period; below "
             f"{WARN_SAMPLES_PER_TOOTH:g} the torque std may be a few per cent high "
             f"(record at {WARN_SAMPLES_PER_TOOTH / period:.3g} Sa/s or more)")
    return n


def measure(paths, teeth, inertia_kg_m2, *, missing_teeth=0, channel=None, reference_channel=None,
            cycle="four-stroke", cycle_phase=None, offset_deg=0.0, edges="both", hysteresis=0.3,
            remove_dc=True, grid_deg=None, smooth_points=1, max_speed_spread=0.05,
            signature_ratio=1.5, progress=None):
    """Trigger-wheel records → mean speed, run-to-run scatter and net torque.

    Parameters
    ----------
    paths : sequence of path-like or ScopeRecord
        One record per run (each may hold several revolutions).
    teeth : int
        Tooth positions on the wheel including missing ones (thesis: 36).
    inertia_kg_m2 : float
        Inertia referred to the crank [kg m²].
    missing_teeth : int
        Teeth missing in the gap (0: none; then a reference channel or
        trigger gives the angle reference).
    channel : str, optional
        Tooth-signal channel (default: the first).
    reference_channel : str, optional
        Once-per-cycle reference channel (cam sensor).
    cycle : {"four-stroke", "two-stroke"}
        Cycle length 720° / 360°.
    cycle_phase : {"reference", "trigger", "speed"}, optional
        See :func:`cycle_shift`; default "reference" with a reference channel,
        else "speed" with a gap, else "trigger".
    offset_deg : float
        Crank angle of the reference mark in the reference revolution [deg].
    edges : {"both", "rising", "falling"}
        Crossings used (thesis: both).
    hysteresis : float
        Schmitt thresholds as a fraction of the half range [-].
    remove_dc : bool
        Remove the signal's mid-range before finding crossings.
    grid_deg : float, optional
        Output grid step [deg]; default half the pitch (both edges) or the pitch.
    smooth_points : int
        Moving-average window on the mean speed before differentiating
        [samples] (thesis §4.3.1 smoothed its torque over 12 values).
    max_speed_spread : float
        Largest allowed (max − min)/mean of the runs' mean speeds [-]: runs at
        different operating points must not be averaged.
    signature_ratio : float
        See :func:`cycle_shift`.
    progress : callable, optional
        ``progress(str)`` for status lines.

    Returns
    -------
    MeasureResult
    """
    _check_measure_inputs(teeth, missing_teeth, inertia_kg_m2, smooth_points, paths)
    _distinct(paths)
    runs, grid, step = [], None, None
    for p in paths:
        rec = p if isinstance(p, ScopeRecord) else read_scope_csv(p)
        if progress:
            progress(f"{rec.path}: {rec.fmt} format, {rec.time_s.size} samples")
        prof, g, step = process_record(rec, teeth, missing_teeth=missing_teeth, channel=channel,
                                       reference_channel=reference_channel, cycle=cycle,
                                       cycle_phase=cycle_phase, offset_deg=offset_deg, edges=edges,
                                       hysteresis=hysteresis, remove_dc=remove_dc, grid_deg=grid_deg,
                                       signature_ratio=signature_ratio)
        grid = g
        runs.append(prof)
    means = np.array([r.omega_rad_s.mean() for r in runs])
    spread = float(np.ptp(means) / means.mean())
    if spread > max_speed_spread:
        raise UserError(f"run mean speeds differ by {spread:.1%} ({means.min():.2f} to {means.max():.2f} rad/s), "
                        f"more than {max_speed_spread:.0%}: not the same operating point")
    mean, std = average_runs([r.omega_rad_s for r in runs])
    torque_raw = torque_from_speed(mean, inertia_kg_m2, step, 1)
    torque = torque_from_speed(mean, inertia_kg_m2, step, smooth_points)
    # random part of the torque's uncertainty, model-free: scatter of the runs' own
    # torques over √R (the fixed tooth-error part is common to all runs: not in it)
    run_torques = np.array([torque_from_speed(r.omega_rad_s, inertia_kg_m2, step, smooth_points) for r in runs])
    torque_se = (run_torques.std(axis=0, ddof=1) / np.sqrt(len(runs)) if len(runs) > 1
                 else np.full_like(torque, np.nan))
    parameters = {"teeth": teeth, "missing_teeth": missing_teeth, "inertia_kg_m2": inertia_kg_m2,
                  "cycle": cycle, "cycle_phase": runs[0].info["cycle_phase"], "offset_deg": offset_deg,
                  "edges": edges, "hysteresis": hysteresis, "remove_dc": remove_dc,
                  "grid_step_deg": step, "smooth_points": int(smooth_points),
                  "channel": channel, "reference_channel": reference_channel}
    summary = _measure_summary(parameters, runs, grid, mean, std, torque, torque_raw, torque_se, spread)
    return MeasureResult(grid, mean, std, torque, torque_raw, runs, summary)


def _check_measure_inputs(teeth, missing_teeth, inertia_kg_m2, smooth_points, paths) -> None:
    """Refuse :func:`measure`'s wheel, inertia, smoothing and file list where they cannot be used (one line
    naming the option)."""
    if teeth < 3:
        raise UserError(f"--teeth {teeth}: need at least 3")
    if not 0 <= missing_teeth <= teeth // 4:
        raise UserError(f"--missing-teeth {missing_teeth}: allowed 0 to {teeth // 4} for {teeth} teeth")
    if not inertia_kg_m2 > 0:
        raise UserError(f"--inertia-kg-m2 {inertia_kg_m2:g}: must be > 0")
    if int(smooth_points) < 1:
        raise UserError(f"--smooth-points {smooth_points}: must be >= 1")
    if not paths:
        raise UserError("no signal files given")


def _measure_summary(parameters: dict, runs: list, grid, mean, std, torque, torque_raw, torque_se,
                     spread: float) -> dict:
    """:class:`MeasureResult`'s summary: the parameters, each run's statistics, the mean speed's, the
    run-to-run repeatability and the torque's (smoothed and raw, with its standard error)."""
    per_run = []
    for i, r in enumerate(runs):
        s = speed_statistics(r.omega_rad_s)
        s.update(r.info)
        s["cycle_to_cycle_std_rad_s"] = (float(np.sqrt(np.mean(r.passes.var(axis=0, ddof=1))))
                                         if r.passes.shape[0] > 1 else None)
        s["run"] = i + 1
        per_run.append(s)
    summary = {
        "parameters": parameters,
        "runs": per_run,
        "mean": speed_statistics(mean),
        "repeatability": {
            "run_to_run_std_rms_rad_s": float(np.sqrt(np.mean(std**2))),
            "run_to_run_std_max_rad_s": float(std.max()),
            "run_std_rad_s": {"mean": float(np.mean([s["std_rad_s"] for s in per_run])),
                              "std": float(np.std([s["std_rad_s"] for s in per_run]))},
            "run_amplitude_rad_s": {"mean": float(np.mean([s["amplitude_rad_s"] for s in per_run])),
                                    "std": float(np.std([s["amplitude_rad_s"] for s in per_run]))},
            "run_mean_speed_spread": spread,
        },
        "torque": {"std_Nm": float(torque.std()), "amplitude_Nm": float(np.ptp(torque)),
                   "max_Nm": float(torque.max()), "max_at_deg": float(grid[np.argmax(torque)]),
                   "min_Nm": float(torque.min()),
                   "standard_error_rms_Nm": float(np.sqrt(np.mean(torque_se**2))),
                   "standard_error_max_Nm": float(np.max(torque_se)),
                   "raw_std_Nm": float(torque_raw.std()),
                   "raw_amplitude_Nm": float(np.ptp(torque_raw))},
    }
    return summary


def _distinct(paths) -> None:
    """Refuse a record given twice (by another path, a link or a hard link): it would count as two runs."""
    seen = {}
    for p in paths:
        if isinstance(p, ScopeRecord):
            continue
        try:
            st = os.stat(p)
        except OSError:
            continue  # the reader reports it
        key = (st.st_dev, st.st_ino)
        if key in seen:
            raise UserError(f"SIGNAL.csv: {p} is the same file as {seen[key]}; give each run once "
                            f"(it would count as two runs)")
        seen[key] = p
