"""Convex relaxation of the design problem: a lower bound on the residual speed
fluctuation and a warm start for the NLP (cvxpy + Clarabel). The spectral bound
(:mod:`.spectral_bound`) is computed beside it and reported when larger.

The relaxation keeps only what any mechanism inside the envelope can do with
energy (README, Conventions): over the crank angle θ the crank's kinetic energy is

.. math::

    E(θ) = E_0 + W(θ) - T_L θ - U(θ) - K(θ) - D(θ),

with W the engine's cumulative work at nominal speed, U the spring energy above
its minimum, K the follower's kinetic energy, D the energy friction has
removed so far and T_L = (W(Θ) − D(Θ))/Θ the load that closes the cycle. The
mechanism is free to choose U, K and D subject to

* 0 ≤ U ≤ ΔU_max, the largest energy swing any spring in the variable bounds
  can store within its static-stress and fatigue limits (:func:`spring_energy_capacity`),
* |dU/dθ| ≤ F_max tan ψ_max R_max / g: the spring force times the largest
  lift rate the pressure-angle limit allows,
* 0 ≤ K ≤ ½ m_max (ω_max s'_θ,max)²,
* D non-decreasing, D(0) = 0, D(Θ) ≤ ε (the friction budget, if any), and
  dD/dθ ≤ κ_max tan ψ_max |dU/dθ|_max: guide friction is κ |F_t| = κ F tan ψ
  (Eq. 112–115) acting over the follower's travel.

Minimising the crank-angle variance of E is a convex QP. Because
|ω_i − ω_j| ≥ |E_i − E_j| / (I ω_max) (the map E → ω = √(2E/I) has slope at
least 1/(I ω_max)), std(ω) ≥ std(E)/(I ω_max) for every design whose peak
speed stays below ω_max; the bound uses the stock engine's peak speed, which
any design that smooths the speed stays below. The engine torque is frozen at
nominal speed (its speed-dependent part changes by a few per cent of itself
over the swing), so the bound is certified up to that approximation.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from .. import spring as sp
from ..dynamics import cumulative_work


@dataclasses.dataclass
class BoundResult:
    """The convex relaxation's solution (the NLP's warm start) and, beside it, the spectral bound.

    ``lower_bound_velocity_std_rad_s`` is the convex relaxation's own figure;
    :attr:`certified_velocity_std_rad_s` is the larger of it and the spectral
    bound's (:mod:`.spectral_bound`), the figure the record reports.
    """

    lower_bound_velocity_std_rad_s: float
    status: str
    spring_energy_J: np.ndarray       # U*(θ) on the grid
    dissipation_J: np.ndarray         # D*(θ)
    kinetic_energy_J: np.ndarray      # E*(θ) − mean
    energy_capacity_J: float          # ΔU_max
    energy_rate_limit_J_per_rad: float
    omega_max_rad_s: float
    seconds: float
    spectral: object = None           # SpectralBound, or None when not computed

    @property
    def certified_velocity_std_rad_s(self) -> float:
        """The larger of the two lower bounds [rad/s] (both hold for every design of the family)."""
        spec = self.spectral.lower_bound_velocity_std_rad_s if self.spectral is not None else 0.0
        return max(self.lower_bound_velocity_std_rad_s, spec)

    @property
    def method(self) -> str:
        """Which bound :attr:`certified_velocity_std_rad_s` comes from: ``"spectral"`` or ``"convex"``."""
        spec = self.spectral.lower_bound_velocity_std_rad_s if self.spectral is not None else 0.0
        return "spectral" if spec > self.lower_bound_velocity_std_rad_s else "convex"


def spring_energy_capacity(material, d_bounds, D_bounds, Na_max, index_max, static_safety, fatigue_safety,
                           criterion="goodman", peened=False, stress_factor="bergstrasser", n=200):
    """Upper bound on the energy swing a spring in the bounds can store [J] and its largest force [N].

    Notes
    -----
    With F = τ π d³/(8 K D) and k = G d⁴/(8 D³ Nₐ), the swing between F_min and
    F_max is ΔU = (F_max² − F_min²)/(2k) = V τ_a τ_m / (K² G) with V = π² d² D Nₐ / 4
    the active wire volume. For each wire diameter on a grid the volume is
    largest and K smallest at the largest mean diameter allowed
    (D = min(D_max, C_max d)), Nₐ = Nₐ,max, and τ_a τ_m is maximised over the
    fatigue line (1/n_f = τ_a/S_se + τ_m/S_su, or the Gerber/Sines forms) and
    the static limit τ_a + τ_m ≤ S_sy/n_s. Dropping every other constraint
    (solid length, buckling, clash, cam geometry) can only raise the maximum,
    so the result bounds every feasible spring from above.
    """
    mat = sp.get_material(material)
    best_U, best_F = 0.0, 0.0
    for d in np.linspace(d_bounds[0], d_bounds[1], n):
        D = min(D_bounds[1], index_max * d)
        if D < D_bounds[0]:
            continue
        C = D / d
        K = float(sp.stress_correction_factor(C, stress_factor))
        st = sp.material_strengths(d, mat)
        S_su, S_sy = st["shear_ultimate_Pa"], st["torsional_yield_Pa"]
        tau_max_static = S_sy / static_safety
        # scan the mean stress; amplitude from the fatigue line and the static limit
        tm = np.linspace(0.0, tau_max_static, 400)
        ta = sp.fatigue_amplitude_limit(tm, S_su, fatigue_safety, criterion, peened)
        ta = np.clip(np.minimum(ta, tau_max_static - tm), 0.0, None)
        ta = np.minimum(ta, tm)  # F_min ≥ 0: the amplitude cannot exceed the mean
        V = math.pi**2 * d * d * D * Na_max / 4.0
        U = float(np.max(V * ta * tm / (K * K * mat.shear_modulus_Pa)))
        F = tau_max_static * math.pi * d**3 / (8.0 * K * D)
        best_U, best_F = max(best_U, U), max(best_F, F)
    return best_U, best_F


def convex_bound(theta_rad, engine_torque_Nm, inertia_kg_m2, omega_max_rad_s, *, energy_capacity_J,
                 energy_rate_J_per_rad, kinetic_capacity_J=0.0, dissipation_rate_J_per_rad=0.0,
                 friction_budget_J=math.inf):
    """Solve the QP relaxation (Clarabel through cvxpy).

    Parameters
    ----------
    theta_rad : ndarray (N,)
        Uniform crank grid over one cycle [rad].
    engine_torque_Nm : ndarray (N,)
        Engine torque at nominal speed [N m].
    inertia_kg_m2 : float
        Crank-side inertia including the mechanism's gears [kg m²].
    omega_max_rad_s : float
        Peak speed used to turn energy into speed [rad/s].
    energy_capacity_J : float
        ΔU_max [J].
    energy_rate_J_per_rad : float
        Largest |dU/dθ| [J/rad].
    kinetic_capacity_J : float
        Largest follower kinetic energy [J].
    dissipation_rate_J_per_rad : float
        Largest friction dissipation rate dD/dθ [J/rad].
    friction_budget_J : float
        Largest friction loss per cycle [J] (inf = free).
    """
    import cvxpy as cp  # lazy: about a second to import; only the bound needs it

    t0 = time.perf_counter()
    th = np.asarray(theta_rad, dtype=float)
    N = th.size
    h = th[1] - th[0]
    period = h * N
    W = cumulative_work(engine_torque_Nm, h)          # N + 1 points
    U = cp.Variable(N)
    K = cp.Variable(N)
    D = cp.Variable(N + 1)
    TL = (W[-1] - D[N]) / period
    E = W[:-1] - TL * th - U - K - D[:N]
    cons = [U >= 0, U <= energy_capacity_J, K >= 0, K <= kinetic_capacity_J, D[0] == 0, cp.diff(D) >= 0,
            cp.diff(D) <= dissipation_rate_J_per_rad * h]
    dU = cp.hstack([U[1:] - U[:-1], U[0:1] - U[N - 1:N]])
    cons += [cp.abs(dU) <= energy_rate_J_per_rad * h]
    if math.isfinite(friction_budget_J):
        cons.append(D[N] <= friction_budget_J)
    scale = 1.0 / max(1.0, float(np.ptp(W)))
    # the mean as a variable of its own: E − sum(E)/N written into every row is a dense
    # N × N block (≈ 395 k non-zeros on the 2° grid); one mean variable keeps it sparse
    Ebar = cp.Variable()
    cons.append(cp.sum(E) == N * Ebar)
    objective = cp.Minimize(cp.sum_squares(scale * (E - Ebar)) / N)
    prob = cp.Problem(objective, cons)
    prob.solve(solver=cp.CLARABEL)
    var_E = max(float(prob.value), 0.0) / scale**2 if prob.value is not None else math.nan
    lb = math.sqrt(var_E) / (inertia_kg_m2 * omega_max_rad_s)
    Ev = np.asarray(E.value).ravel() if E.value is not None else np.full(N, np.nan)
    return BoundResult(lb, str(prob.status), np.asarray(U.value).ravel(), np.asarray(D.value).ravel(),
                       Ev - Ev.mean(), energy_capacity_J, energy_rate_J_per_rad, omega_max_rad_s,
                       time.perf_counter() - t0)
