"""balancecam's NLP against a hand-written scipy SLSQP baseline on problems/gx120_optimal.toml.

Two solvers on one problem, in one process:

(a) balancecam: :func:`balancecam.optimize.solve.solve_problem` — convex bound
    (cvxpy/Clarabel), CasADi NLP with the periodic dynamics as constraints and
    exact derivatives (IPOPT), checking simulation. Timed as the whole call and
    as its IPOPT part (``outcome.nlp.seconds``); solved three times for the
    median.
(b) the baseline a user would write without CasADi: ``scipy.optimize.minimize(
    method="SLSQP")`` over the same decision variables (the band-limited
    Fourier coefficients of the lift, smoothing window, spring wire and mean
    diameter, active coils, free length, preload, plate thickness; base radius
    fixed at 50 mm), single shooting (every candidate is simulated to its
    periodic steady state with :func:`balancecam.dynamics.periodic_speed` on the
    NLP's 2° crank grid, the plate's inertia from the lift), the same objective
    (crank-angle variance of the speed) and the same constraint set and limits:
    every row of :data:`balancecam.constraints.REGISTRY` the NLP holds, at the
    same states as the NLP (the operating point, both ends of the speed range,
    with the coil's surge bound, the ISO 281 damage sums and the bushes' p·v as
    ``optimize.nlp`` writes them), evaluated with NumPy through the registry's
    own functions, with the NLP's margin and back-off; scipy's default
    finite-difference gradients. At balancecam's optimum the formulation gives
    the NLP's variance and meets its rows (printed as a check).

Both start from the NLP's own start: the lift the convex relaxation suggests
(:func:`balancecam.optimize.solve.warm_start`, computed from the bound of run
(a)) with the problem's start values of the scalar variables.

Both results are re-checked by the same simulation,
:func:`balancecam.design.evaluate` at the 0.5° verification step, and the
ratios are taken from those numbers. The NLP is also started from a few other
points (flat lift; relaxation lift at other scales) to show how the optimum
depends on the start.

Run: ``python benchmarks/bench_solve.py`` (about 10–25 min on 2 cores; the
SLSQP run is capped at ``--max-iter`` iterations and ``--max-minutes`` of wall
clock). Writes ``benchmarks/results/bench_solve.json``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np
import scipy
from scipy.optimize import minimize

from balancecam import constraints as cons
from balancecam import spring as sp
from balancecam.design import evaluate, mechanism_from_problem
from balancecam.dynamics import periodic_speed
from balancecam.optimize.lift import LiftBasis, NodeLift
from balancecam.optimize.nlp import _band, full_coefficients, spring_quantities
from balancecam.optimize.solve import envelope, solve_problem, stock_thickness, warm_start
from balancecam.problem import load_problem

ROOT = Path(__file__).resolve().parents[1]
PROBLEM = ROOT / "problems" / "gx120_optimal.toml"
RESULT = ROOT / "benchmarks" / "results" / "bench_solve.json"

# SLSQP works on value / ref (the NLP's own scaling references)
SCALARS = ("smoothing_window_deg", "wire_diameter_m", "mean_diameter_m", "active_coils", "free_length_m", "preload_N",
           "plate_thickness_m")
LIFT_REF_M = 1e-3


class WallClockExceeded(Exception):
    """Raised from the SLSQP callback when the wall-clock budget is spent."""


@dataclasses.dataclass
class Design:
    """One candidate in physical units."""

    nodes_m: np.ndarray
    window_deg: float
    wire_diameter_m: float
    mean_diameter_m: float
    active_coils: float
    free_length_m: float
    preload_N: float
    plate_thickness_m: float
    base_radius_m: float


class SingleShooting:
    """The user's SLSQP formulation: simulate each candidate, then evaluate objective and constraints.

    Parameters
    ----------
    eng : balancecam.optimize.nlp.EngineTorque
        The engine torque polynomial on the 2° grid (the NLP's grid).
    env : balancecam.optimize.nlp.Envelope
        Fixed mechanism data and (backed-off) limits, the same the NLP uses.
    variables : dict
        Decision variables (bounds, refs, fixed base radius).
    nodes : int
        Lift nodes.
    lift_range_m : (float, float)
        Lowest and highest lift allowed [m].
    speed_tol : float
        Relative tolerance of the periodic-speed fixed point; tighter than the
        default 1e-10 so that finite differences (step 1.5e-8) see the design,
        not the solver's stopping noise.
    """

    def __init__(self, eng, env, variables, nodes, lift_range_m, speed_tol=1e-13):
        self.eng, self.env, self.variables = eng, env, variables
        self.nodes = nodes
        self.lift_lo, self.lift_hi = lift_range_m
        self.speed_tol = speed_tol
        self.g = eng.gear_ratio
        phi = eng.theta_rad / self.g + env.phase_rad
        basis = LiftBasis(nodes, phi)
        self.basis = basis
        self.band = _band(nodes, env.max_harmonic)
        self.A = basis.analysis
        self.E = [basis.synthesis(k)[:, self.band] for k in range(3)]
        self.mat = sp.get_material(env.material)
        self.refs = np.array([variables[k].ref for k in SCALARS])
        self.cache: dict[bytes, tuple[float, np.ndarray]] = {}
        self.simulations = 0
        self.base_radius_m = variables["base_radius_m"].value

    # ---- variables: the band-limited lift coefficients and the scalars ----
    def encode(self, nodes_m, scalars: dict) -> np.ndarray:
        coef = (self.A @ np.asarray(nodes_m, dtype=float))[self.band]
        return np.concatenate([coef / LIFT_REF_M, [scalars[k] for k in SCALARS] / self.refs])

    def decode(self, x) -> Design:
        nb = self.band.size
        coef = full_coefficients(np.asarray(x[:nb]) * LIFT_REF_M, self.nodes, self.env.max_harmonic)
        sc = np.asarray(x[nb:]) * self.refs
        return Design(np.linalg.solve(self.A, coef), *map(float, sc), base_radius_m=self.base_radius_m)

    def bounds(self):
        lo = [None] * self.band.size + [self.variables[k].lower / self.variables[k].ref for k in SCALARS]
        hi = [None] * self.band.size + [self.variables[k].upper / self.variables[k].ref for k in SCALARS]
        return list(zip(lo, hi))

    # ---- model -----------------------------------------------------------
    def lift(self, z: Design):
        w_cam = math.radians(z.window_deg) / self.g
        hc = (self.basis.kernel(w_cam) * (self.A @ z.nodes_m))[self.band]
        return tuple(E @ hc for E in self.E), hc  # (s, s_phi, s_phi2) on the grid, the coefficients

    def spring(self, z: Design):
        """(rate [N/m], spring mass [kg], follower mass with the spring's share [kg]): the NLP's own function."""
        q = spring_quantities({"wire_diameter_m": z.wire_diameter_m, "mean_diameter_m": z.mean_diameter_m,
                               "active_coils": z.active_coils, "free_length_m": z.free_length_m,
                               "preload_N": z.preload_N}, self.env, nominal_d=self.variables["wire_diameter_m"].value)
        return float(q["rate"]), float(q["spring_mass"]), float(q["mass"])

    def _plate(self, z: Design, s):
        """The NLP's plate (optimize.nlp._plate): J = ρ t ¼∮ r⁴ dψ on the grid less the bore, and m e = |ρ t ⅓∮ r³ e^{iψ} dψ|."""
        hw = self.env.hardware
        r = z.base_radius_m + s - self.env.roller_radius_m
        rho_t = hw.cam_material.density_kg_m3 * z.plate_thickness_m
        dphi = 2 * math.pi / s.size
        plate = rho_t * 0.25 * float(np.sum(r**4)) * dphi - 0.5 * rho_t * math.pi * (0.5 * hw.bore_diameter_m) ** 4
        unbalance = 0.0
        if cons.is_limited(self.env.limits.max_shaking_force_N):
            phi = self.eng.theta_rad / self.g + self.env.phase_rad
            mx = rho_t / 3.0 * dphi * float(np.sum(r**3 * np.cos(phi)))
            my = rho_t / 3.0 * dphi * float(np.sum(r**3 * np.sin(phi)))
            unbalance = math.sqrt(mx * mx + my * my + 1e-12)
        return plate, unbalance

    def state_kw(self, z: Design, k, m_spring, mass, unbalance):
        return dict(params=self.env, hw=self.env.hardware, rate_N_per_m=k, preload_N=z.preload_N,
                    mass_kg=mass, base_radius_m=z.base_radius_m, spring_mass_kg=m_spring,
                    plate_thickness_m=z.plate_thickness_m, unbalance_kg_m=unbalance)

    def inertia(self, plate_inertia_kg_m2: float) -> float:
        """Crank-side inertia [kg m²]: the engine's, the added parts', the plate's through the gears, the flywheel."""
        return (self.eng.inertia_kg_m2 + self.env.added_inertia_kg_m2 + plate_inertia_kg_m2 / self.g**2
                + self.variables["flywheel_inertia_kg_m2"].value)

    def amplitudes(self, hc):
        """√(a_n² + b_n² + 1e-12), n = 1..H, of the smoothed lift's coefficients (the NLP's surge amplitudes)."""
        K = self.nodes // 2
        H = K if self.env.max_harmonic <= 0 else min(self.env.max_harmonic, K)
        amps = []
        for n in range(1, H + 1):
            a = hc[int(np.nonzero(self.band == n)[0][0])]
            ib = np.nonzero(self.band == K + n)[0]
            b = hc[int(ib[0])] if ib.size else 0.0
            amps.append(math.sqrt(a * a + b * b + 1e-12))
        return amps, H

    def coil_bound(self, z: Design, hc, k, omega):
        """The NLP's bound on the coil's force beyond the lumped spring at crank speed ``omega`` [N]."""
        amps, _ = self.amplitudes(hc)
        f1 = float(sp.surge_frequency(z.wire_diameter_m, z.mean_diameter_m, z.active_coils, self.mat.shear_modulus_Pa,
                                      self.mat.density_kg_m3))
        f_cam = float(omega) / (2 * math.pi) / self.g
        return cons.coil_end_excess_bound(amps, k, f_cam, f1, math.pi / max(self.env.limits.min_surge_ratio, 1.05),
                                          self.env.hardware.spring_damping_ratio)

    def simulate(self, z: Design):
        """The candidate's periodic speed; returns (geo, hc, k, m_spring, kw, bound, sol), what its rows need too."""
        (s, s_phi, s_phi2), hc = self.lift(z)
        k, m_spring, mass = self.spring(z)
        geo = cons.geometry_quantities(s, s_phi, s_phi2, base_radius_m=z.base_radius_m,
                                       roller_radius_m=self.env.roller_radius_m, offset_m=self.env.offset_m)
        plate, unbalance = self._plate(z, s)
        kw = self.state_kw(z, k, m_spring, mass, unbalance)
        bound = self.coil_bound(z, hc, k, self.eng.omega_mean_rad_s)

        def net_torque(theta, omega):
            return self.eng.torque(omega) - cons.state_quantities(geo, omega, **kw, coil_end_bound_N=bound)["torque_Nm"]

        sol = periodic_speed(self.eng.theta_rad, net_torque, self.inertia(plate), self.eng.omega_mean_rad_s,
                             tol=self.speed_tol)
        return geo, hc, k, m_spring, kw, bound, sol

    def constraints(self, z: Design, geo, hc, k, m_spring, kw, bound, omega) -> np.ndarray:
        """Every registry row at the NLP's states, feasible where ≥ 0 (the NLP's own row forms, as optimize.nlp
        writes them: the operating point's rows at its speed over the cycle, every element's load at both ends
        of the speed range with the coil's bound, the design's scalars)."""
        e, hw, lim = self.env, self.env.hardware, self.env.limits
        frac = lim.limit_margin + e.backoff
        active = [c for c in cons.enabled(lim, {"hw": hw}) if c.in_nlp]   # the NLP's rows (the rest: check only)
        s = geo["s"]
        rows = [(s - self.lift_lo) * 1e3, (self.lift_hi - s) * 1e3]
        h = self.eng.theta_rad[1] - self.eng.theta_rad[0]
        N = s.size

        def add(c, q):
            L = cons.limit_of(c, q, lim, frac)
            if np.all(np.isfinite(np.asarray(L, dtype=float))):   # no limit (inf) or none published (nan): not held
                rows.append(np.atleast_1d(np.asarray(c.margin_rows(q, L), dtype=float)).ravel())

        q_op = {**cons.state_quantities(geo, omega, **kw, coil_end_bound_N=bound), "hw": hw}
        for c in active:
            if c.where == "operating":
                add(c, q_op)
        for w in e.range_omega_rad_s:
            q = {**cons.state_quantities(geo, float(w), **kw, coil_end_bound_N=self.coil_bound(z, hc, k, w)),
                 "hw": hw, "range_top_omega_rad_s": float(max(e.range_omega_rad_s))}
            C = hw.roller.dynamic_rating_N
            q["roller_life_inverse_1_per_h"] = (3600.0 * h * np.sum((q["contact_normal_high_N"] / C) ** 3
                                                                   * q["roller_speed_rad_s"])
                                                / (4.0 * math.pi**2 * self.g * 1e6))
            Cs = hw.shaft_bearing.dynamic_rating_N
            q["shaft_bearing_life_inverse_1_per_h"] = (3600.0 * (float(w) / self.g)
                                                       * np.sum((hw.shaft_reaction_factor * q["shaft_load_N"] / Cs) ** 3)
                                                       / (2.0 * math.pi * 1e6 * N))
            v = q["sliding_speed_m_s"]
            for side, length in (("a", hw.support_a_length_m), ("b", hw.support_b_length_m)):
                R = q[f"support_{side}_N"]
                q[f"pv_{side}_Pa_m_s"] = np.mean(np.sqrt(R * R * v * v + 1e-6)) / (hw.rod_diameter_m * length)
            for c in active:
                if c.where in ("state", "operating", "cycle"):
                    add(c, q)
        amps, H = self.amplitudes(hc)
        d, D, Na = z.wire_diameter_m, z.mean_diameter_m, z.active_coils
        f1 = float(sp.surge_frequency(d, D, Na, self.mat.shear_modulus_Pa, self.mat.density_kg_m3))
        f_top = max(e.range_omega_rad_s) / (2 * math.pi) / self.g
        extra = cons.surge_excess(amps, k, f_top, f1, math.pi / max(lim.min_surge_ratio, 1.05))
        P = z.preload_N
        lift_zero = float((LiftBasis(self.nodes, np.array([e.phase_rad])).synthesis(0)[:, self.band] @ hc)[0])
        qd = cons.design_quantities(
            d=d, D=D, Na=Na, L0=z.free_length_m, preload_N=P, rate_N_per_m=k, lift_min_m=float(s.min()),
            lift_max_m=float(s.max()), force_min_N=P + k * float(s.min()) - extra,
            force_max_N=P + k * float(s.max()) + extra, material=e.material, ends=e.ends, end_condition=e.end_support,
            peened=e.peened, lim=lim, nominal_wire_m=self.variables["wire_diameter_m"].value,
            top_harmonic_Hz=H * f_top, hw=hw, outer_radius_m=z.base_radius_m + float(s.max()) - e.roller_radius_m,
            base_circle_radius_m=z.base_radius_m + float(s.min()) - e.roller_radius_m,
            hub_radius_m=hw.hub_radius_m, guide_overhang_m=e.guide_overhang_m,
            friction_loss_J=h * float(np.sum(q_op["torque_Nm"] - q_op["conservative_torque_Nm"])),
            lift_at_crank_zero_m=lift_zero, spring_mass_kg=m_spring, plate_thickness_m=z.plate_thickness_m)
        for c in active:
            if c.where == "geometry":
                add(c, {**qd, **geo})
            elif c.where == "design" and not c.equality:
                add(c, qd)
        return np.concatenate(rows)

    def _point(self, x):
        key = np.asarray(x, dtype=float).tobytes()
        hit = self.cache.get(key)
        if hit is not None:
            return hit
        z = self.decode(x)
        geo, hc, k, m_spring, kw, bound, sol = self.simulate(z)
        self.simulations += 1
        omega = sol.omega_rad_s
        var = float(np.mean((omega - self.eng.omega_mean_rad_s) ** 2))
        if sol.stalled:
            omega = np.full_like(omega, self.eng.omega_mean_rad_s)
        rows = self.constraints(z, geo, hc, k, m_spring, kw, bound, omega)
        if len(self.cache) > 4096:
            self.cache.clear()
        self.cache[key] = (var, rows)
        return var, rows

    def objective(self, x) -> float:
        return self._point(x)[0]

    def constraint_vector(self, x) -> np.ndarray:
        return self._point(x)[1]


def run_slsqp(shoot: SingleShooting, x0, *, budget_iter: int, max_iter: int, max_seconds: float,
              target_var: float, feasibility_tol: float = 1e-6):
    """SLSQP from x0 with finite differences, one run observed at three moments.

    The iterates do not depend on ``maxiter``, so one run up to ``max_iter``
    also gives the state after ``budget_iter`` iterations (the benchmark's
    budget) and the first iterate whose objective is at most ``target_var``
    (balancecam's, on the same grid) with every constraint row ≥
    −``feasibility_tol``.

    Returns
    -------
    final_x, snapshots, info
        ``snapshots`` maps "budget" and "target" to ``{x, iteration, seconds,
        cpu_seconds}`` (absent if not reached).
    """
    t0, c0 = time.perf_counter(), time.process_time()
    trace, snaps = [], {}
    last = {"x": np.array(x0, dtype=float)}

    def callback(intermediate_result):
        xk = np.array(intermediate_result.x)
        last["x"] = xk
        viol = float(np.maximum(-shoot.constraint_vector(xk), 0.0).max())
        now = {"iteration": len(trace) + 1, "seconds": time.perf_counter() - t0,
               "cpu_seconds": time.process_time() - c0}
        trace.append({**now, "objective_var": float(intermediate_result.fun), "max_violation": viol})
        if now["iteration"] == budget_iter:
            snaps["budget"] = {**now, "x": xk}
        if "target" not in snaps and intermediate_result.fun <= target_var and viol <= feasibility_tol:
            snaps["target"] = {**now, "x": xk}
        if now["seconds"] > max_seconds:
            raise WallClockExceeded

    stopped_by_clock = False
    message, success, nit = "", False, 0
    try:
        res = minimize(shoot.objective, x0, method="SLSQP", bounds=shoot.bounds(),
                       constraints=[{"type": "ineq", "fun": shoot.constraint_vector}],
                       options={"maxiter": max_iter, "ftol": 1e-10}, callback=callback)
        x, message, success, nit = res.x, str(res.message), bool(res.success), int(res.nit)
    except WallClockExceeded:
        x, stopped_by_clock, message, nit = last["x"], True, "stopped by the wall-clock cap", len(trace)
    seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
    if "budget" not in snaps:  # converged or stopped before the budget: the end is the budget state
        snaps["budget"] = {"iteration": nit, "seconds": seconds, "cpu_seconds": cpu, "x": np.array(x)}
    return np.array(x), snaps, {"seconds": seconds, "cpu_seconds": cpu, "iterations": nit, "message": message,
                                "success": success, "stopped_by_wall_clock": stopped_by_clock,
                                "simulations": shoot.simulations, "trace": trace}


def check(problem, cycle, z: Design) -> dict:
    """The common yardstick: balancecam.design.evaluate at the verification step."""
    g = cycle.gear_ratio
    mech = mechanism_from_problem(problem, NodeLift(np.asarray(z.nodes_m), math.radians(z.window_deg) / g),
                                  gear_ratio=g, smoothing_window_deg=z.window_deg, base_radius_m=z.base_radius_m,
                                  preload_N=z.preload_N, wire_diameter_m=z.wire_diameter_m,
                                  mean_diameter_m=z.mean_diameter_m, active_coils=z.active_coils,
                                  free_length_m=z.free_length_m, plate_thickness_m=stock_thickness(problem, z.plate_thickness_m),
                                  max_harmonic=problem.design.lift.max_harmonic)
    ev = evaluate(cycle, mech, problem.design.constraints)
    violated = {k: {"value": c["value"], "limit": c["limit"]} for k, c in ev.constraints.items() if not c["satisfied"]}
    return {"residual_velocity_std_rad_s": ev.metrics["residual_velocity_std_rad_s"],
            "stock_velocity_std_rad_s": ev.metrics["stock_velocity_std_rad_s"],
            "friction_loss_J_per_cycle": ev.metrics["friction_loss_J_per_cycle"],
            "stalled": bool(ev.stalled), "feasible": (not violated) and not ev.stalled, "violated": violated,
            "design": {"window_deg": z.window_deg, "wire_diameter_m": z.wire_diameter_m,
                       "mean_diameter_m": z.mean_diameter_m, "active_coils": z.active_coils,
                       "free_length_m": z.free_length_m, "preload_N": z.preload_N,
                       "rate_N_per_m": mech.rate_N_per_m, "max_lift_m": float(ev.cam["max_lift_m"]),
                       "min_lift_m": float(ev.cam["min_lift_m"])}}


def design_from_outcome(outcome) -> Design:
    m = outcome.mechanism
    return Design(np.asarray(m.lift.node_values), m.smoothing_window_deg, m.spring.wire_diameter_m,
                  m.spring.mean_diameter_m, m.spring.active_coils, m.spring.free_length_m, m.preload_N,
                  m.hardware.plate_thickness_m, m.base_radius_m)


def timed_solve(problem, init=None):
    """One cold continuous solve: the process's prepared NLPs and bounds are dropped first."""
    from balancecam.optimize import nlp, solve as solve_module

    nlp.SOLVERS.clear()
    solve_module._BOUNDS.clear()
    t, c = time.perf_counter(), time.process_time()
    out = solve_problem(problem, progress=False, init=init)
    return out, time.perf_counter() - t, time.process_time() - c


def load_average():
    try:
        return [float(v) for v in Path("/proc/loadavg").read_text().split()[:3]]
    except OSError:
        return None


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-iter", type=int, default=200, help="SLSQP iteration budget of the comparison (default 200)")
    ap.add_argument("--extended-iter", type=int, default=3000,
                    help="let the same SLSQP run continue up to this many iterations (within the wall-clock cap) "
                         "to see whether and when it reaches balancecam's objective (default 3000; "
                         "set equal to --max-iter to skip)")
    ap.add_argument("--max-minutes", type=float, default=20.0, help="SLSQP wall-clock cap (default 20)")
    ap.add_argument("--repeats", type=int, default=3, help="balancecam solves for the median (default 3)")
    ap.add_argument("--no-start-study", action="store_true", help="skip the NLP start-point study")
    ap.add_argument("--out", type=Path, default=RESULT)
    ap.add_argument("--summarize", type=Path, metavar="JSON",
                    help="re-derive the ratios and print the table from a stored result (no solving)")
    args = ap.parse_args(argv)
    if args.summarize:
        result = summarize(json.loads(args.summarize.read_text()))
        write(thin_trace(result), args.summarize)
        return

    problem = load_problem(PROBLEM)
    log = lambda msg: print(msg, flush=True)
    load_before = load_average()

    # (a) balancecam, repeated for the median; the design is the same every run
    runs = []
    for i in range(args.repeats):
        out, sec, cpu = timed_solve(problem)
        runs.append((out, sec, cpu))
        log(f"balancecam solve {i + 1}/{args.repeats}: {out.status}, {sec:.2f} s total ({cpu:.2f} s CPU), "
            f"IPOPT {out.nlp.seconds:.2f} s, {out.nlp.iterations} iterations")
    outcome = runs[0][0]
    if outcome.status != "optimal":
        raise SystemExit(f"balancecam did not solve gx120_optimal: {outcome.status} ({outcome.nlp.solver_status})")
    total_s = [r[1] for r in runs]
    cpu_s = [r[2] for r in runs]
    nlp_s = [r[0].nlp.seconds for r in runs]
    repeat_spread = max(abs(r[0].nlp.objective - outcome.nlp.objective) for r in runs) / outcome.nlp.objective
    cycle, eng = outcome.cycle, outcome.engine_nlp
    bc_check = check(problem, cycle, design_from_outcome(outcome))
    bc_var = float(outcome.nlp.out["variance_rad2_s2"])

    # the common start: the NLP's warm start (relaxation lift) + the problem's start scalars
    env = envelope(problem, cycle.gear_ratio)
    start = warm_start(outcome.bound, eng, env, outcome.variables, outcome.settings)
    scalars0 = {k: outcome.variables[k].value for k in SCALARS}
    shoot = SingleShooting(eng, env, outcome.variables, outcome.settings.nodes,
                           (outcome.settings.lift_lower_m, outcome.settings.lift_upper_m))
    x0 = shoot.encode(start["lift_nodes"], scalars0)
    start_check = check(problem, cycle, shoot.decode(x0))
    # the NumPy formulation reproduces the NLP's objective at the NLP's optimum (same grid, same model)
    zb = design_from_outcome(outcome)
    xb = shoot.encode(zb.nodes_m, {"smoothing_window_deg": zb.window_deg, "wire_diameter_m": zb.wire_diameter_m,
                                   "mean_diameter_m": zb.mean_diameter_m, "active_coils": zb.active_coils,
                                   "free_length_m": zb.free_length_m, "preload_N": zb.preload_N,
                                   "plate_thickness_m": float(outcome.nlp.x["plate_thickness_m"][0])})
    var_at_bc = shoot.objective(xb)
    viol_at_bc = float(np.maximum(-shoot.constraint_vector(xb), 0.0).max())
    t = time.perf_counter()
    for _ in range(20):
        shoot.cache.clear()
        shoot.objective(x0)
    sim_ms = 1e3 * (time.perf_counter() - t) / 20
    n_rows = int(shoot.constraint_vector(x0).size)
    shoot.cache.clear()
    shoot.simulations = 0
    log(f"start point: residual std {start_check['residual_velocity_std_rad_s']:.4g} rad/s, "
        f"feasible {start_check['feasible']}; one single-shooting evaluation {sim_ms:.2f} ms, "
        f"{x0.size} variables, {n_rows} constraint rows")
    log(f"NumPy formulation at balancecam's optimum: variance {var_at_bc:.6g} (NLP {bc_var:.6g}), "
        f"largest row violation {viol_at_bc:.2g}")

    # (b) SLSQP: one run, observed at the budget, at balancecam's objective, and at its end
    max_iter = max(args.max_iter, args.extended_iter)
    log(f"SLSQP: budget {args.max_iter} iterations, continuing to {max_iter} or {args.max_minutes:g} min ...")
    x_end, snaps, info = run_slsqp(shoot, x0, budget_iter=args.max_iter, max_iter=max_iter,
                                   max_seconds=60.0 * args.max_minutes, target_var=bc_var)
    log(f"SLSQP: {info['message']} after {info['iterations']} iterations, {info['seconds']:.1f} s, "
        f"{info['simulations']} simulations")
    budget = snaps["budget"]
    sl_check = check(problem, cycle, shoot.decode(budget["x"]))
    end_check = check(problem, cycle, shoot.decode(x_end))
    target = snaps.get("target")
    target_check = check(problem, cycle, shoot.decode(target["x"])) if target else None
    strip = lambda snap: {k: v for k, v in snap.items() if k != "x"}

    # NLP start-point study: same problem, other starts
    study = []
    if not args.no_start_study:
        n = outcome.settings.nodes
        starts = {"flat lift (all nodes 0), problem start scalars": {"lift_nodes": np.zeros(n)}}
        for scale in (0.5, 1.0):
            ws = warm_start(outcome.bound, eng, env, outcome.variables, outcome.settings, scale=scale)
            starts[f"relaxation lift at scale {scale:g} (default 0.8)"] = ws
        for label, init in starts.items():
            o, sec, _ = timed_solve(problem, init=init)
            row = {"start": label, "status": o.status, "ipopt_status": o.nlp.solver_status,
                   "iterations": o.nlp.iterations, "seconds": sec, "nlp_seconds": o.nlp.seconds}
            if o.status == "optimal":
                c = check(problem, cycle, design_from_outcome(o))
                row.update(residual_velocity_std_rad_s=c["residual_velocity_std_rad_s"], feasible=c["feasible"],
                           design=c["design"])
            study.append(row)
            log(f"NLP from {label}: {o.status}, {row.get('residual_velocity_std_rad_s', float('nan')):.4g} rad/s, "
                f"{o.nlp.iterations} iterations, {sec:.1f} s")

    med_total, med_nlp, med_cpu = statistics.median(total_s), statistics.median(nlp_s), statistics.median(cpu_s)
    result = {
        "problem": str(PROBLEM.relative_to(ROOT)),
        "machine": {"python": platform.python_version(), "processor": platform.processor() or platform.machine(),
                    "cpus": os.cpu_count(), "load_average_before": load_before, "load_average_after": load_average(),
                    "scipy": scipy.__version__, "numpy": np.__version__},
        "start": {"lift": "warm_start(bound) (relaxation lift, scale 0.8), as solve_problem's NLP",
                  "scalars": scalars0, "check": start_check},
        "balancecam": {"solve_seconds": total_s, "solve_cpu_seconds": cpu_s, "nlp_seconds": nlp_s,
                       "median_solve_seconds": med_total, "median_solve_cpu_seconds": med_cpu,
                       "median_nlp_seconds": med_nlp, "iterations": outcome.nlp.iterations,
                       "iterations_per_repeat": [r[0].nlp.iterations for r in runs],
                       "nlp_objective_per_repeat": [r[0].nlp.objective for r in runs],
                       "ipopt_status": outcome.nlp.solver_status, "nlp_objective_var": bc_var,
                       "repeat_objective_relative_spread": repeat_spread,
                       "lower_bound_velocity_std_rad_s": outcome.bound.lower_bound_velocity_std_rad_s,
                       "check": bc_check},
        "numpy_formulation_at_balancecam_optimum": {"objective_var": var_at_bc, "max_row_violation": viol_at_bc},
        "slsqp": {"evaluation_ms": sim_ms, "variables": int(x0.size), "constraint_rows": n_rows,
                  "budget_iterations": args.max_iter, "max_iterations": max_iter, "max_minutes": args.max_minutes,
                  "at_budget": {**strip(budget), "check": sl_check},
                  "at_balancecam_objective": {**strip(target), "check": target_check} if target else None,
                  "at_end": {**{k: v for k, v in info.items() if k != "trace"}, "check": end_check},
                  "trace": info["trace"]},
        "nlp_start_study": study,
    }
    summarize(result)
    write(thin_trace(result), args.out)


def summarize(result: dict) -> dict:
    """Derive the ratios from a result dict (in place) and print the table.

    Everything here is computed from numbers already in ``result``, so a stored
    ``bench_solve.json`` can be re-summarized (``--summarize``) without re-running.
    The "within x %" milestones are the first SLSQP iterates whose objective on the
    2° grid (the quantity both solvers minimise) is within x % of balancecam's in
    residual std, with every constraint row ≥ −1e-6.
    """
    bc, sl = result["balancecam"], result["slsqp"]
    med_total, med_nlp, med_cpu = bc["median_solve_seconds"], bc["median_nlp_seconds"], bc["median_solve_cpu_seconds"]
    budget, end, target = sl["at_budget"], sl["at_end"], sl.get("at_balancecam_objective")
    bc_std = bc["check"]["residual_velocity_std_rad_s"]
    stock = bc["check"]["stock_velocity_std_rad_s"]
    bc_grid_std = math.sqrt(bc["nlp_objective_var"])
    milestones = sl.get("within_of_balancecam_objective", {})
    for pct in (10, 5, 1, 0.5) if sl.get("trace_every", 1) == 1 else ():
        hit = next((t for t in sl["trace"] if math.sqrt(t["objective_var"]) <= (1 + pct / 100) * bc_grid_std
                    and t["max_violation"] <= 1e-6), None)
        milestones[f"{pct:g}%"] = None if hit is None else {
            "iteration": hit["iteration"], "seconds": hit["seconds"],
            "time_over_balancecam_median_solve": hit["seconds"] / med_total,
            "time_over_balancecam_median_nlp": hit["seconds"] / med_nlp}
    sl["within_of_balancecam_objective"] = milestones
    ratios = {
        "time_slsqp_over_balancecam_median_solve": budget["seconds"] / med_total,
        "time_slsqp_over_balancecam_median_nlp": budget["seconds"] / med_nlp,
        "cpu_time_slsqp_over_balancecam_median_solve": budget["cpu_seconds"] / med_cpu,
        "objective_slsqp_over_balancecam": budget["check"]["residual_velocity_std_rad_s"] / bc_std,
        "objective_slsqp_end_over_balancecam": end["check"]["residual_velocity_std_rad_s"] / bc_std,
        "time_slsqp_end_over_balancecam_median_solve": end["seconds"] / med_total,
        "time_to_balancecam_objective_slsqp_over_balancecam": (target["seconds"] / med_total) if target else None,
    }
    result["ratios"] = ratios

    n_rep = len(bc["solve_seconds"])
    row = lambda c: c["residual_velocity_std_rad_s"]
    print()
    head = f"SLSQP @{budget['iteration']} it"
    print(f"{'':30s} {'balancecam':>12s} {head:>16s} {'SLSQP end':>12s}")
    print(f"{'wall seconds (median of %d)' % n_rep:30s} {med_total:>12.2f} {budget['seconds']:>16.1f} {end['seconds']:>12.1f}")
    print(f"{'  IPOPT part':30s} {med_nlp:>12.2f}")
    print(f"{'CPU seconds':30s} {med_cpu:>12.2f} {budget['cpu_seconds']:>16.1f} {end['cpu_seconds']:>12.1f}")
    print(f"{'iterations':30s} {bc['iterations']:>12d} {budget['iteration']:>16d} {end['iterations']:>12d}")
    print(f"{'residual std [rad/s]':30s} {bc_std:>12.4f} {row(budget['check']):>16.4f} {row(end['check']):>12.4f}")
    print(f"{'  / stock (%.3f rad/s)' % stock:30s} {bc_std / stock:>12.4f} {row(budget['check']) / stock:>16.4f} "
          f"{row(end['check']) / stock:>12.4f}")
    print(f"{'feasible (evaluate at 0.5°)':30s} {str(bc['check']['feasible']):>12s} "
          f"{str(budget['check']['feasible']):>16s} {str(end['check']['feasible']):>12s}")
    print(f"time ratio SLSQP({budget['iteration']} it) / balancecam: "
          f"{ratios['time_slsqp_over_balancecam_median_solve']:.1f}x (whole solve call), "
          f"{ratios['time_slsqp_over_balancecam_median_nlp']:.1f}x (IPOPT part), "
          f"{ratios['cpu_time_slsqp_over_balancecam_median_solve']:.1f}x (CPU)")
    print(f"objective ratio SLSQP({budget['iteration']} it) / balancecam (residual std): "
          f"{ratios['objective_slsqp_over_balancecam']:.3f}; at SLSQP's end: "
          f"{ratios['objective_slsqp_end_over_balancecam']:.3f}")
    for key, m in milestones.items():
        if m:
            print(f"SLSQP within {key} of balancecam's objective: iteration {m['iteration']}, {m['seconds']:.1f} s "
                  f"({m['time_over_balancecam_median_solve']:.1f}x the whole solve, "
                  f"{m['time_over_balancecam_median_nlp']:.1f}x IPOPT)")
        else:
            print(f"SLSQP never within {key} of balancecam's objective")
    if target:
        print(f"SLSQP reached balancecam's objective at iteration {target['iteration']}, {target['seconds']:.1f} s")
    else:
        print(f"SLSQP did not reach balancecam's objective within its run "
              f"(> {ratios['time_slsqp_end_over_balancecam_median_solve']:.1f}x balancecam's solve)")
    for r in result.get("nlp_start_study", []):
        print(f"NLP from {r['start']}: {r['status']}, "
              f"{r.get('residual_velocity_std_rad_s', float('nan')):.6g} rad/s, {r['iterations']} iterations")
    return result


def thin_trace(result: dict, every: int = 10) -> dict:
    """Keep every ``every``-th SLSQP trace row (and the last) once the milestones are derived."""
    sl = result["slsqp"]
    if sl.get("trace_every", 1) == 1 and len(sl["trace"]) > every:
        sl["trace"] = sl["trace"][every - 1::every] + ([sl["trace"][-1]] if len(sl["trace"]) % every else [])
        sl["trace_every"] = every
    return result


def write(result: dict, path: Path):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(result, indent=2, default=float) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
