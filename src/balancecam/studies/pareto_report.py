"""Pareto sweeps: a point's design folder and report, and the thesis' design against the front.

:func:`design_files` writes one point's design folder (the solve format plus
its report) into memory; :func:`find_compare_problem` and :func:`thesis_point`
give the thesis' construction on the swept problem's engine and limits, and
:func:`compare_with_front` where it lies relative to the front.
"""

from __future__ import annotations

import dataclasses
import tempfile
from pathlib import Path

import numpy as np

from ..errors import ProblemError, UserError
from ..problem import has_design_variables, load_problem
from ..record import write_design, write_record
from ..report import write_report
from ..seed import seed_design
from ..optimize.front import front_std_at, point_values


def design_files(design, html: bool = True) -> dict:
    """A point's design folder (the solve format plus its report) as {file name: bytes}.

    Parameters
    ----------
    design : tuple
        (problem, mechanism or None, evaluation or None, record), as
        :func:`solve_point` keeps it.
    html : bool
        Include ``report.html``.
    """
    problem, mechanism, evaluation, record = design
    with tempfile.TemporaryDirectory(prefix="balancecam-point-") as tmp:
        tmp = Path(tmp)
        if mechanism is not None:
            write_design(tmp, problem, mechanism, evaluation, record)
        else:
            write_record(tmp, record)
        write_report(tmp, html=html)
        return {p.name: p.read_bytes() for p in sorted(tmp.iterdir()) if p.is_file()}


# ---------------------------------------------------------------------------
# the thesis' design for comparison
# ---------------------------------------------------------------------------


def find_compare_problem(problem_path: Path):
    """The thesis-design problem next to ``problem_path``: same engine, a [mechanism], nothing to optimise.

    "Nothing to optimise": no ``[design]``, or a ``[design]`` that only sets
    constraint limits (its ``[design.variables]`` are the defaults), as
    ``gx120_seed_design.toml``, which holds the thesis' design to the same
    checks as the optimum.

    Returns the loaded problem or None. Files are tried in name order; the
    first whose ``[engine]`` equals the given problem's is taken.
    """
    problem_path = Path(problem_path)
    base = load_problem(problem_path)
    for cand in sorted(problem_path.parent.glob("*.toml")):
        if cand.resolve() == problem_path.resolve():
            continue
        try:
            p = load_problem(cand)
        except (ProblemError, UserError):
            continue
        if p.mechanism is not None and p.engine == base.engine and not has_design_variables(p):
            return p
    return None


def thesis_point(problem, compare=None) -> dict:
    """The thesis' construction (:func:`balancecam.seed.seed_design`) on ``problem``'s engine and limits.

    Parameters
    ----------
    problem : balancecam.problem.Problem
        The swept problem (its engine at the verification step and its
        ``[design.constraints]`` are used).
    compare : balancecam.problem.Problem, optional
        Whose ``[mechanism]`` (spring, preload, roller, guides, construction
        settings) is the thesis design; default: ``problem``'s own mechanism
        with the ``[mechanism.seed]`` defaults (the thesis' Table 7 values).

    Returns
    -------
    dict
        :func:`point_values` plus ``feasible``, ``violated`` (constraint
        names) and ``problem`` (the mechanism's source).
    """
    src = compare if compare is not None else problem
    eng = dataclasses.replace(problem.engine, crank_step_deg=problem.design.solver.verify_step_deg)
    hybrid = src.replace(engine=eng, design=problem.design)
    hybrid = dataclasses.replace(hybrid, path=problem.path)
    sd = seed_design(hybrid)
    vals = point_values(sd.mechanism, sd.evaluation)
    bad = [k for k, c in sd.evaluation.constraints.items() if not c["satisfied"]]
    return {"values": vals, "feasible": not bad, "violated": bad, "problem": src.name}


def compare_with_front(front_x, front_y, thesis: dict, column: str) -> dict:
    """Where the thesis' design lies relative to the front.

    Returns ``{"position": "above" | "on" | "below" | "beyond-right" |
    "beyond-left", "front_std_rad_s": interpolated std or None,
    "thesis_std_rad_s", "thesis_objective"}``. "on" means within 0.5 % of the
    front's std (the NLP/verification agreement is ~0.3 %); beyond-right
    compares with the front's best (smoothest) point, beyond-left with its
    leftmost point.
    """
    tx, ty = thesis["values"][column], thesis["values"]["residual_velocity_std_rad_s"]
    fx, fy = np.asarray(front_x, float), np.asarray(front_y, float)
    ref = front_std_at(fx, fy, tx)
    if ref is None:
        pos = "beyond-right" if fx.size and tx > fx.max() else "beyond-left"
        ref_y = float(fy[np.argmax(fx)] if pos == "beyond-right" else fy[np.argmin(fx)]) if fx.size else None
        return {"position": pos, "front_std_rad_s": ref_y, "thesis_std_rad_s": ty, "thesis_objective": tx,
                "thesis_at_or_above": ref_y is not None and ty >= ref_y * (1 - 5e-3)}
    pos = "on" if abs(ty - ref) <= 5e-3 * ref else ("above" if ty > ref else "below")
    return {"position": pos, "front_std_rad_s": ref, "thesis_std_rad_s": ty, "thesis_objective": tx,
            "thesis_at_or_above": pos in ("on", "above")}
