"""Checks the design commands run on a problem before any work (no command of their own)."""

from __future__ import annotations

import argparse

from ..errors import UserError

MAX_LIFT_HARMONICS = 64
"""Most lift harmonics a solve builds [-]. The NLP build, which prints nothing, grows with the band:
measured on gx120_optimal.toml with max_harmonic = 0 on this project's 2-core machine under load,
48 harmonics (96 nodes) reach IPOPT's first iteration after 43 s, 64 (128 nodes) after 59 s, 180
(360 nodes) not within 150 s at 1.1 GB. The shipped problems use 4 to 6."""


def check_lift_band(problem) -> int:
    """Refuse a lift band the NLP grid cannot resolve; returns the highest harmonic H [-].

    H is ``design.lift.max_harmonic``, or with 0 every harmonic the nodes carry
    (``nodes / 2``). One cam turn is ``gear_ratio`` crank turns, sampled by the
    NLP at ``360 gear_ratio / design.solver.grid_step_deg`` points, which
    resolve harmonics up to half that (Nyquist); a higher band only aliases, and builds an NLP of
    thousands of coefficients for minutes without a progress line (2048
    nodes with ``max_harmonic = 0``: over 1 GB before the first iteration).

    The band is also held to :data:`MAX_LIFT_HARMONICS`, so the build stays
    within about a minute.

    Raises
    ------
    UserError
        Naming ``design.lift.max_harmonic`` (or ``nodes``) and the limit.
    """
    design = getattr(problem, "design", None)
    if design is None or design.lift.family != "nodes":
        return 0
    lift, grid = design.lift, design.solver.grid_step_deg
    h = lift.max_harmonic or lift.nodes // 2
    turn = 360.0 * problem.engine.effective_gear_ratio   # crank degrees per cam turn
    nyquist = int(turn / grid + 1e-9) // 2
    limit = min(nyquist, int(MAX_LIFT_HARMONICS))
    if h > limit:
        key = "design.lift.max_harmonic" if lift.max_harmonic else "design.lift.nodes"
        why = (f"the NLP grid ({grid:g}° of crank, {turn:g}° per cam turn) resolves {nyquist}" if nyquist < h and
               nyquist <= MAX_LIFT_HARMONICS else
               f"beyond {MAX_LIFT_HARMONICS} the NLP takes minutes to build before its first iteration")
        raise UserError(f"{key}: the lift would carry {h} harmonics (max_harmonic {lift.max_harmonic}, nodes "
                        f"{lift.nodes}); {why}: set max_harmonic to at most {limit} (the shipped problems use 4 to 6)")
    return h


def draws_arg(text: str) -> int:
    """``--as-built N``: a whole number of draws ≥ 0 (argparse type)."""
    try:
        n = int(text)
    except ValueError:
        n = -1
    if n < 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number of draws >= 0")
    return n
