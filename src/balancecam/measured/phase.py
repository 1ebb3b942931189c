"""Stage 4: the four-stroke cycle phase of a record (which revolution holds compression).

From a once-per-cycle reference channel (:func:`reference_pulses`), the scope
trigger, or the speed signature of the firing stroke (:func:`cycle_shift`).
"""

from __future__ import annotations

import numpy as np

from ..errors import UserError
from .crossings import schmitt_crossings
from .teeth import ToothEdges

#: Cycle names and their length in crank degrees (README, Conventions: 0° = TDC, start of intake).
CYCLE_DEG = {"four-stroke": 720.0, "two-stroke": 360.0}

#: Ways to find which revolution of a four-stroke cycle holds compression.
CYCLE_PHASE_METHODS = ("reference", "trigger", "speed")


def reference_pulses(time_s, volts, hysteresis=0.3):
    """Rising-edge times of a once-per-cycle reference channel (cam sensor).

    Parameters
    ----------
    time_s : ndarray
        Sample times [s].
    volts : ndarray
        Reference channel [V].
    hysteresis : float
        Thresholds at mid ± ``hysteresis`` × half of (max − min) [-]. Min and
        max rather than percentiles, because a short pulse can occupy less than
        0.5 % of the record.

    Returns
    -------
    ndarray
        Pulse rising-edge times [s] (empty for a flat channel).
    """
    v = np.asarray(volts, float)
    lo, hi = float(v.min()), float(v.max())
    if not hi > lo:
        return np.empty(0)
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    t_r, _ = schmitt_crossings(time_s, v - mid, upper=hysteresis * half, lower=-hysteresis * half,
                               remove_dc=False)
    return t_r


def cycle_shift(angle_deg, omega_rad_s, edges: ToothEdges, method, cycle_deg=720.0,
                pulses_s=None, offset_deg=0.0, signature_ratio=1.5, label=""):
    """Crank-angle shift that puts the record in its four-stroke cycle phase.

    The unwrapped crank angle of a sample is φ = angle_deg + shift, with the
    reference mark (first edge after the gap) at ``offset_deg`` in the cycle's
    reference revolution and at ``offset_deg`` + 360 in the other one.

    Parameters
    ----------
    angle_deg, omega_rad_s : ndarray
        Speed samples from :func:`edge_speeds`.
    edges : ToothEdges
        Their edges (mark times).
    method : {"reference", "trigger", "speed"}
        "reference": the reference revolution is the one whose mark first follows
        a pulse of the reference channel (``pulses_s``); every pulse must agree.
        "trigger": the record's first mark is in the reference revolution (the
        scope was triggered by a once-per-cycle event). "speed": the speed
        signature rule below.
    cycle_deg : float
        720 (four-stroke) or 360 (two-stroke: the shift is just the offset).
    pulses_s : ndarray, optional
        Reference pulse times [s] for ``method="reference"``.
    offset_deg : float
        Crank angle of the reference mark [deg] (0 = TDC at start of intake).
    signature_ratio : float
        "speed": the steepest speed rise must be this many times steeper in one
        revolution than in the other, else the phase is called ambiguous [-].
    label : str
        For error messages.

    Returns
    -------
    float
        Shift [deg] to add to ``angle_deg``.

    Notes
    -----
    Speed-signature rule: a firing single-cylinder engine accelerates hardest
    just after firing TDC (360°); the other revolution holds the gas-exchange
    TDC where nothing burns. The cycle-averaged speed is binned per 20° and
    differenced over ±20°, and the phase is chosen that puts its steepest rise within ±180°
    of 360°. Limits: needs a firing engine with one dominant combustion per
    cycle — a motored engine, heavy misfire, or an even-firing twin (two
    equal rises per cycle) has no signature; then the rule refuses
    (ratio below ``signature_ratio``) and a reference channel or trigger is
    needed. It also assumes ``offset_deg`` is right to better than ±180°.
    """
    where = f"{label}: " if label else ""
    if cycle_deg == 360.0:
        return float(offset_deg)
    if method == "trigger":
        if edges.mark_times_s.size == 0:
            raise UserError(f"{where}no reference mark in the record")
        first_rev = int(np.round(_mark_angles(edges)[0] / 360.0))
        return float(offset_deg) - 360.0 * (first_rev % 2)
    if method == "reference":
        return _reference_shift(edges, pulses_s, offset_deg, where)
    if method == "speed":
        return _speed_signature_shift(angle_deg, omega_rad_s, cycle_deg, offset_deg, signature_ratio, where)
    raise UserError(f"cycle phase method {method!r}: allowed {CYCLE_PHASE_METHODS}")


def _reference_shift(edges: ToothEdges, pulses_s, offset_deg, where: str) -> float:
    """:func:`cycle_shift`'s ``"reference"`` method: the revolution whose mark first follows each pulse.

    Raises
    ------
    UserError
        No pulse, no mark after any pulse, or pulses in both revolutions.
    """
    if pulses_s is None or len(pulses_s) == 0:
        raise UserError(f"{where}no phase reference found: no pulse on the reference channel")
    marks = edges.mark_times_s
    mark_rev = np.round(_mark_angles(edges) / 360.0).astype(int)
    parities = set()
    for p in pulses_s:
        i = np.searchsorted(marks, p)
        if i < marks.size:
            parities.add(int(mark_rev[i]) % 2)
    if not parities:
        raise UserError(f"{where}no phase reference found: no reference mark after any of "
                        f"{len(pulses_s)} reference pulses")
    if len(parities) > 1:
        raise UserError(f"{where}reference pulses fall in both revolutions: the reference channel is "
                        "not once per four-stroke cycle (or the tooth count is wrong)")
    return float(offset_deg) - 360.0 * parities.pop()


def _speed_signature_shift(angle_deg, omega_rad_s, cycle_deg, offset_deg, signature_ratio, where: str) -> float:
    """:func:`cycle_shift`'s ``"speed"`` method: the revolution with the steepest speed rise (its Notes).

    Raises
    ------
    UserError
        A record shorter than one cycle, or a signature below ``signature_ratio``.
    """
    rise = []
    for s in (0.0, 360.0):
        psi = np.mod(angle_deg + offset_deg + s, cycle_deg)
        # 20° bins: wider than the hole the gap leaves in the samples
        bins = np.floor(psi / 20.0).astype(int)
        nb = int(round(cycle_deg / 20.0))
        cnt = np.bincount(bins, minlength=nb)
        ang = (np.arange(nb) + 0.5) * 20.0
        filled = cnt > 0
        if np.ptp(angle_deg) < cycle_deg or filled.sum() < 0.8 * nb:
            raise UserError(f"{where}record shorter than one cycle: cannot read the speed signature")
        prof = np.bincount(bins, weights=omega_rad_s, minlength=nb) / np.maximum(cnt, 1)
        # bins in the hole the gap leaves (single-edge mode): periodic interpolation
        prof = np.interp(ang, ang[filled], prof[filled], period=cycle_deg)
        slope = np.roll(prof, -1) - np.roll(prof, 1)
        firing = np.abs(ang - 360.0) < 180.0
        rise.append((slope[firing].max(), slope[~firing].max()))
    a_fire, a_other = rise[0]
    if a_fire >= a_other:
        strong, weak, shift = a_fire, a_other, 0.0
    else:
        strong, weak, shift = a_other, a_fire, 360.0
    if not (strong > 0 and strong >= signature_ratio * max(weak, 0.0)):
        raise UserError(f"{where}no phase reference found: the speed signature is ambiguous (steepest rise "
                        f"{strong:.3g} vs {weak:.3g} rad/s per 40° in the two revolutions); "
                        "give --reference-channel or --cycle-phase trigger")
    return float(offset_deg) + shift


def _mark_angles(edges: ToothEdges):
    t0, a0 = edges.time_s[0], edges.angle_deg[0]
    return np.interp(edges.mark_times_s, t0, a0)
