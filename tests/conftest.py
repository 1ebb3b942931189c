import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(scope="session")
def coarse_design():
    """The coarse gx120_optimal (tests/_coarse.py) solved once for the whole session.

    The continuous optimum (no spring search), as :func:`balancecam.api.solve` returns it:
    ``problem``, ``outcome`` (SolveOutcome), ``record`` (design.json). Shared by test_api,
    test_constraints, test_evaluate, test_optimize and test_reuse; treat it as read-only (copy
    ``record`` before writing a folder: ``record.write_design`` adds keys to it).
    """
    from _coarse import coarse_problem

    from balancecam.api import solve

    design = solve(coarse_problem(), discrete=False)
    assert design.status == "optimal", design.outcome.nlp.solver_status
    return design
