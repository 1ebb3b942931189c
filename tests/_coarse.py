"""The coarse copy of problems/gx120_optimal.toml shared by the slower end-to-end tests.

4° NLP grid, 1° engine and verification step, 36 lift nodes, the nominal design (reliability 0) and no
as-built draws (the tests of the as-built check and the reliability loop ask for theirs): the same physics about 4× faster than the
shipped problem. Its continuous solve is done once per
session (``coarse_design`` in tests/conftest.py).
"""

import re
import tomllib
from pathlib import Path

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
COARSE = (("crank_step_deg", "1.0"), ("grid_step_deg", "4.0"), ("verify_step_deg", "1.0"), ("nodes", "36"),
          ("draws", "0"), ("reliability", "0.0"))
#: Coarser still (24 nodes, 8° NLP grid): a few seconds per solve, for multi-start and infeasibility tests.
VERY_COARSE = (("crank_step_deg", "1.0"), ("grid_step_deg", "8.0"), ("verify_step_deg", "1.0"), ("nodes", "24"),
               ("draws", "0"), ("reliability", "0.0"))


def coarse_optimal_text(settings=COARSE) -> str:
    """gx120_optimal.toml's text with the coarse settings substituted (each key exactly once)."""
    text = (PROBLEMS / "gx120_optimal.toml").read_text()
    for key, value in settings:
        text, n = re.subn(rf"^{key} = [0-9.]+", f"{key} = {value}", text, flags=re.M)
        if n != 1:
            raise AssertionError(f"{key} not found once in gx120_optimal.toml")
    return text


def coarse_problem(settings=COARSE, name="coarse_optimal", **design):
    """The coarse problem; ``section__name=value`` keyword arguments edit ``[design.<section>]``.

    ``coarse_problem(solver__max_iter=300)`` sets ``design.solver.max_iter``.
    """
    from balancecam.problem import problem_from_dict

    data = tomllib.loads(coarse_optimal_text(settings))
    for key, value in design.items():
        section, field = key.split("__")
        data["design"].setdefault(section, {})[field] = value
    return problem_from_dict(data, name=name, path=PROBLEMS / "gx120_optimal.toml")
