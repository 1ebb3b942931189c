"""The SLSQP baseline's NumPy model (benchmarks/bench_solve.py) against the NLP it is compared with.

A second method for the NLP's transcription: the baseline simulates the candidate's periodic speed with
balancecam.dynamics.periodic_speed (a fixed point, not the NLP's collocation rows) and evaluates every row
the NLP holds through the registry's NumPy functions. At the NLP's optimum both must give the same
objective and the same feasibility. Tolerances: the objective to 1e-7 relative (the NLP's dynamics rows hold
to IPOPT's 1e-8 constraint tolerance on rows scaled by 1 N m; 1e-11 measured on gx120_optimal), the rows to
-1e-5 (IPOPT's tolerance on the scaled rows with its bound relaxation; -4.7e-7 measured). The benchmark
comparisons are only fair while this holds: the model fell behind once (issue 25's scaling study found it).
"""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

from bench_solve import SingleShooting, design_from_outcome  # noqa: E402  (benchmarks/bench_solve.py)

from balancecam.optimize.solve import envelope  # noqa: E402


def test_baseline_reproduces_the_nlp_at_its_optimum(coarse_design):
    out = coarse_design.outcome
    env = envelope(coarse_design.problem, out.cycle.gear_ratio)
    shoot = SingleShooting(out.engine_nlp, env, out.variables, out.settings.nodes,
                           (out.settings.lift_lower_m, out.settings.lift_upper_m))
    z = design_from_outcome(out)
    x = shoot.encode(z.nodes_m, {"smoothing_window_deg": z.window_deg, "wire_diameter_m": z.wire_diameter_m,
                                 "mean_diameter_m": z.mean_diameter_m, "active_coils": z.active_coils,
                                 "free_length_m": z.free_length_m, "preload_N": z.preload_N,
                                 "plate_thickness_m": float(out.nlp.x["plate_thickness_m"][0])})
    np.testing.assert_allclose(shoot.objective(x), float(out.nlp.out["variance_rad2_s2"]), rtol=1e-7)
    rows = shoot.constraint_vector(x)
    assert rows.size > 1000 and rows.min() >= -1e-5, rows.min()
    # and it is not trivially met: some rows are active at the optimum (an optimum sits on its limits)
    assert np.sum(np.abs(rows) < 1e-4) >= 3
