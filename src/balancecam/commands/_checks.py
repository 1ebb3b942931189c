"""Checks the design commands run on a problem before any work (no command of their own)."""

from __future__ import annotations

from ..errors import UserError


def check_lift_band(problem) -> int:
    """Refuse a lift band the NLP grid cannot resolve; returns the highest harmonic H [-].

    H is ``design.lift.max_harmonic``, or with 0 every harmonic the nodes carry
    (``nodes / 2``). One cam turn is ``gear_ratio`` crank turns, sampled by the
    NLP at ``360 gear_ratio / design.solver.grid_step_deg`` points, which
    resolve harmonics up to half that (Nyquist); a higher band only aliases, and builds an NLP of
    thousands of coefficients for minutes without a progress line (2048
    nodes with ``max_harmonic = 0``: over 1 GB before the first iteration).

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
    limit = int(turn / grid + 1e-9) // 2
    if h > limit:
        key = "design.lift.max_harmonic" if lift.max_harmonic else "design.lift.nodes"
        raise UserError(f"{key}: the lift would carry {h} harmonics (max_harmonic {lift.max_harmonic}, nodes "
                        f"{lift.nodes}); the NLP grid ({grid:g}° of crank, {turn:g}° per cam turn) "
                        f"resolves {limit}: set max_harmonic to at most {limit} or use fewer nodes")
    return h
