import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(scope="session", autouse=True)
def _session_solver_cache():
    """Keep the prepared NLPs of the whole session (the process cache keeps 4; a coarse one holds about 200 MB).

    Test modules solve the same coarse problems (tests/_coarse.py) again; a prepared NLP
    solves as a fresh one does (tests/test_reuse.py), so its derivative generation, most of a
    coarse solve's set-up, is done once per structure instead of once per module.
    """
    from balancecam.optimize import nlp

    size = nlp.SOLVERS.size
    nlp.SOLVERS.size = 16
    yield
    nlp.SOLVERS.size = size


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
