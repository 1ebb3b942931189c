"""Cycle-to-cycle combustion variability: many cycles, each with its own draw.

A passive cam is a fixed function of crank angle: it can cancel the part of
the engine torque that repeats every cycle, never the part that changes from
one cycle to the next. This module draws the combustion of every cycle
(Wiebe start, duration and form factor, and the trapped mass), integrates the
crank's energy equation forward over all of them (transients included), and
reports what the speed does that no cam can remove, next to the periodic
figure, through the same statistic the bench reports.

* :func:`draw_cycles` — the per-cycle parameters, scaled to a target COV of IMEP.
* :func:`cycle_torques` — one engine run per draw: torque coefficient arrays.
* :func:`multi_cycle_speed` — forward integration over the cycles with a
  speed-proportional (governor-like) load.
* :func:`variability_statistics` — periodic vs multi-cycle std, single cycle
  and the mean of N cycles, the irremovable spread.
* :func:`engine_draws` / :class:`EngineDraws` — one drawn cycle per as-built
  mechanism (``design.tolerances.engine_cov_imep``), at the operating point's
  throttle held fixed (:func:`fixed_throttle`).

References
----------
Heywood, J. B., *Internal Combustion Engine Fundamentals*, McGraw-Hill (1988),
§9.4 "Cyclic variations in combustion, partial burning, and misfire": COV of
IMEP as the measure, and about 10 % as the level at which vehicle
driveability problems begin; idle, with its high residual-gas fraction, is
among the least stable conditions.
Cardoso, PhD thesis, Universidade da Beira Interior (2026): Eq. 22–27 (energy
equation of the crank), Eq. 87 (Wiebe law), §4.5 (ten-run averages).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .dynamics import cumulative_work
from .engine.model import run_engine, solve_load
from .errors import UserError
from .flywheel import with_added_inertia
from .instrument import measurement_chain


@dataclasses.dataclass(frozen=True)
class VariabilitySpec:
    """Distributions of the per-cycle combustion parameters (normal, independent).

    Attributes
    ----------
    target_cov_imep : float
        Coefficient of variation of IMEP the draws are scaled to [-] (0 = none).
    sigma_advance_deg : float
        Std of the start of combustion [crank deg] before scaling.
    sigma_duration_rel : float
        Relative std of the Wiebe duration [-] before scaling.
    sigma_wiebe_m_rel : float
        Relative std of the Wiebe form factor m [-] before scaling.
    sigma_mass_rel : float
        Relative std of the trapped mass (through the intake pressure) [-] before scaling.
    cycles : int
        Cycles simulated (after ``warmup``).
    warmup : int
        Cycles discarded at the start (transient from the periodic start).
    average_cycles : int
        Cycles averaged by the measurement (ten runs, §4.5).
    governor_time_s : float
        Time constant I/c of the speed-proportional load [s] (assumed 0.5 s:
        the GX120's flyweight governor acting on the throttle; it sets how far
        the mean speed wanders, not the within-cycle shape).
    seed : int
    """

    target_cov_imep: float = 0.04
    sigma_advance_deg: float = 3.0
    sigma_duration_rel: float = 0.10
    sigma_wiebe_m_rel: float = 0.10
    sigma_mass_rel: float = 0.02
    cycles: int = 200
    warmup: int = 20
    average_cycles: int = 10
    governor_time_s: float = 0.5
    seed: int = 17

    def scaled_sigmas(self, scale: float) -> dict:
        """The sigmas times ``scale`` (the multiplier that reaches :attr:`target_cov_imep`), keyed as the record's."""
        return {"sigma_advance_deg": scale * self.sigma_advance_deg, "sigma_duration_rel": scale * self.sigma_duration_rel,
                "sigma_wiebe_m_rel": scale * self.sigma_wiebe_m_rel, "sigma_mass_rel": scale * self.sigma_mass_rel}

    def check(self):
        if self.target_cov_imep < 0 or self.cycles < 2 or self.warmup < 0 or self.average_cycles < 1:
            raise UserError("variability: target_cov_imep >= 0, cycles >= 2, warmup >= 0, average_cycles >= 1 needed")
        if self.average_cycles > self.cycles:
            raise UserError(f"variability: average_cycles {self.average_cycles} exceeds cycles {self.cycles}")
        if self.governor_time_s <= 0:
            raise UserError(f"variability: governor_time_s must be > 0, got {self.governor_time_s}")


def _engine_with(engine, z, spec: VariabilitySpec, scale: float):
    """The engine of one drawn cycle: its start of combustion, duration(s), form factor(s) and trapped mass.

    Spark ignition (``law = "wiebe"``) moves the ignition advance, the Wiebe
    duration and m; compression ignition moves the ignition delay, and a
    double-Wiebe law both phases' durations and form factors. The trapped mass
    goes through the intake pressure either way.
    """
    c, gx = engine.combustion, engine.gas_exchange
    start = scale * spec.sigma_advance_deg * z[0]
    dur = lambda v: max(v * (1 + scale * spec.sigma_duration_rel * z[1]), 5.0)
    form = lambda v: max(v * (1 + scale * spec.sigma_wiebe_m_rel * z[2]), 0.0)
    if c.ignition == "compression":
        moved = {"ignition_delay_deg": max(c.ignition_delay_deg - start, 0.0)}
    else:
        moved = {"ignition_advance_deg": c.ignition_advance_deg + start}
    if c.law == "double-wiebe":
        moved.update(premixed_duration_deg=dur(c.premixed_duration_deg), diffusion_duration_deg=dur(c.diffusion_duration_deg),
                     premixed_wiebe_m=form(c.premixed_wiebe_m), diffusion_wiebe_m=form(c.diffusion_wiebe_m))
    else:
        moved.update(duration_deg=dur(c.duration_deg), wiebe_m=form(c.wiebe_m))
    comb = dataclasses.replace(c, **moved)
    gas = dataclasses.replace(gx, intake_pressure_Pa=gx.intake_pressure_Pa * max(1 + scale * spec.sigma_mass_rel * z[3], 0.5))
    return dataclasses.replace(engine, combustion=comb, gas_exchange=gas)


def fixed_throttle(engine, *, key: str = "engine.load"):
    """The engine with its load target (``engine.load``) turned into the throttle or fuelling that meets it.

    Cycle-to-cycle scatter happens at a fixed throttle: the governor acts over
    many cycles (:attr:`VariabilitySpec.governor_time_s`), so a drawn cycle
    must not have its own load solved again (that would undo its trapped-mass draw).
    """
    if engine.load is None:
        return engine
    return solve_load(engine, key=key)[0]


def _scale_for(engine, spec: VariabilitySpec, z, base_dir=None) -> float:
    """The multiplier on every sigma that gives ``spec.target_cov_imep`` (one probe on up to 40 draws).

    The COV of IMEP is close to proportional to the sigmas for small spreads, so
    one probe at scale 1 and a rescale give the target; callers report the COV
    their draws achieved, not this one.
    """
    if spec.target_cov_imep == 0:
        return 0.0
    *_, im = cycle_torques(engine, z[: min(len(z), 40)], spec, 1.0, base_dir)
    cov1 = float(np.std(im) / np.mean(im))
    return spec.target_cov_imep / cov1 if cov1 > 0 else 0.0


def cycle_torques(engine, z, spec: VariabilitySpec, scale: float, base_dir=None):
    """Torque coefficients and IMEP of each drawn cycle.

    Parameters
    ----------
    engine : EngineConfig
    z : ndarray, shape (n, 4)
        Standard normal draws (advance, duration, m, mass).
    spec : VariabilitySpec
    scale : float
        Multiplier on every sigma (set by :func:`draw_cycles` for the target COV).

    Returns
    -------
    T0, T1, T2 : ndarray, shape (n, N)
        ``torque(ω) = T0 + T1 ω + T2 ω²`` per cycle [N m, N m s, N m s²].
    imep : ndarray, shape (n,) [Pa]
    """
    rows, imep = [], []
    for zi in z:
        cyc = run_engine(_engine_with(engine, zi, spec, scale), base_dir=base_dir)
        rows.append(cyc.torque_coefficients())
        imep.append(cyc.imep_Pa)
    T = np.array(rows)
    return T[:, 0], T[:, 1], T[:, 2], np.array(imep)


def draw_cycles(engine, spec: VariabilitySpec, n: int, base_dir=None):
    """Draw ``n`` cycles with the sigmas scaled so that the COV of IMEP is the target.

    Returns
    -------
    dict
        ``T0, T1, T2`` (n, N), ``imep_Pa`` (n,), ``cov_imep`` (achieved),
        ``scale`` and the scaled sigmas.

    Notes
    -----
    The COV of IMEP is close to proportional to the sigmas for small spreads,
    so one probe run at scale 1 on 40 draws and a rescale give the target;
    the achieved COV on the actual draws is reported, not assumed.
    """
    spec.check()
    engine = fixed_throttle(engine)
    z = np.random.default_rng(spec.seed).standard_normal((n, 4))
    scale = _scale_for(engine, spec, z, base_dir)
    T0, T1, T2, imep = cycle_torques(engine, z, spec, scale, base_dir)
    cov = float(np.std(imep) / np.mean(imep)) if scale > 0 else 0.0
    return {"T0": T0, "T1": T1, "T2": T2, "imep_Pa": imep, "cov_imep": cov, "scale": scale,
            **spec.scaled_sigmas(scale)}


@dataclasses.dataclass(frozen=True)
class EngineDraws:
    """Seeded cycle-to-cycle engine scatter for the as-built check: draw ``i`` runs its own engine cycle.

    Each draw gets one combustion draw (:func:`_engine_with`, sigmas scaled to
    the target COV of IMEP at each operating point) and runs it as a periodic
    cycle: the mechanism is checked against the torque of that cycle repeated.
    The multi-cycle speed, where one cycle's scatter carries into the next, is
    :func:`multi_cycle_speed`'s, not this.

    Attributes
    ----------
    engines : tuple of EngineConfig
        The operating points at a fixed throttle (:func:`fixed_throttle`), on the checking grid.
    scales : tuple of float
        The sigma multiplier of each point (:func:`_scale_for`).
    z : ndarray, shape (n, 4)
        Standard normal draws (advance, duration, form factor, trapped mass), shared by the points.
    spec : VariabilitySpec
    added_inertia_kg_m2 : float
        The design's flywheel change at the crank [kg m²].
    base_dir : path-like or None
    """

    engines: tuple
    scales: tuple
    z: np.ndarray
    spec: VariabilitySpec
    added_inertia_kg_m2: float = 0.0
    base_dir: object = None

    def cycles(self, i: int) -> list:
        """The engine cycles of draw ``i``, one per operating point."""
        return [with_added_inertia(run_engine(_engine_with(e, self.z[i], self.spec, s), base_dir=self.base_dir),
                                   self.added_inertia_kg_m2) for e, s in zip(self.engines, self.scales)]

    def record(self) -> dict:
        per_point = [self.spec.scaled_sigmas(s) for s in self.scales]
        return {"target_cov_imep": self.spec.target_cov_imep, "draws": int(self.z.shape[0]),
                "sigma_scale": [float(s) for s in self.scales],
                **{k: [p[k] for p in per_point] for k in per_point[0]},
                "model": "each draw's engine runs one drawn combustion cycle as its periodic cycle "
                         "(balancecam.variability.EngineDraws); Heywood (1988) §9.4 for the COV of IMEP"}


def engine_draws(engines, target_cov_imep: float, n: int, seed, *, added_inertia_kg_m2: float = 0.0,
                 base_dir=None, load_keys=None) -> EngineDraws:
    """:class:`EngineDraws` for ``n`` draws at ``target_cov_imep``.

    Parameters
    ----------
    engines : sequence of EngineConfig
        The operating points (their load targets are turned into a fixed throttle first).
    target_cov_imep : float
        COV of IMEP [-] each point's sigmas are scaled to (> 0).
    n : int
    seed : int or sequence of int
        Seed of the standard normal draws (:func:`numpy.random.default_rng`).
    added_inertia_kg_m2 : float
    base_dir : path-like, optional
    load_keys : sequence of str, optional
        Each point's load key, for error messages.
    """
    spec = VariabilitySpec(target_cov_imep=float(target_cov_imep))
    spec.check()
    keys = load_keys or ["engine.load"] * len(engines)
    fixed = tuple(fixed_throttle(e, key=k) for e, k in zip(engines, keys))
    z = np.random.default_rng(seed).standard_normal((int(n), 4))
    scales = tuple(_scale_for(e, spec, z, base_dir) for e in fixed)
    return EngineDraws(fixed, scales, z, spec, float(added_inertia_kg_m2), base_dir)


def multi_cycle_speed(theta_rad, coeffs, mech_torque, inertia_kg_m2, omega_mean_rad_s, load_torque_Nm,
                      governor_Nm_s: float, omega_start=None, iterations: int = 8):
    """Crank speed over many cycles, each with its own engine torque.

    Parameters
    ----------
    theta_rad : ndarray, shape (N,)
        Uniform crank grid over one cycle [rad], endpoint excluded.
    coeffs : tuple of ndarray, each (n, N)
        Per-cycle engine torque coefficients (T0, T1, T2).
    mech_torque : callable or None
        ``mech_torque(theta, omega) -> ndarray`` [N m], positive loading.
    inertia_kg_m2 : float
    omega_mean_rad_s : float
        Speed the governor holds [rad/s].
    load_torque_Nm : float
        Load at that speed (the periodic solution's cycle-mean torque) [N m].
    governor_Nm_s : float
        Slope c of the load of cycle j, T_L,j = load + c (ω̄_{j−1} − ω̄), set by
        the previous cycle's mean speed (a governor acting with one cycle of
        lag) [N m s/rad].
    omega_start : ndarray, optional
        Speed on the grid to start the first cycle's iteration from (default ω̄).
    iterations : int
        Fixed-point passes per cycle on the speed-dependent torque.

    Returns
    -------
    omega : ndarray, shape (n, N)
        Speed at each grid angle of each cycle [rad/s] (NaN after a stall).

    Notes
    -----
    Per cycle j, the trapezoidal energy equation of :func:`balancecam.dynamics.periodic_speed`,
    marched forward instead of closed periodically:
    E_{i+1} = E_i + h (T_i + T_{i+1})/2, T = T_e,j(θ, ω) − T_mech(θ, ω) − T_L(ω),
    E = ½ I ω², T_L constant within a cycle, starting from the previous cycle's end energy. The ω inside T
    is the previous pass's (fixed point, contraction ≈ h·∂T/∂ω·N/(I ω̄) per pass).
    With identical cycles and the periodic solution as start this reproduces
    the periodic solution (tested); from another start it converges to it
    with the governor's time constant I/c.
    """
    th = np.asarray(theta_rad, dtype=float)
    h = th[1] - th[0]
    T0, T1, T2 = coeffs
    n, N = T0.shape
    I = float(inertia_kg_m2)
    out = np.full((n, N), np.nan)
    w_prev = np.full(N, omega_mean_rad_s) if omega_start is None else np.asarray(omega_start, float).copy()
    E_start = 0.5 * I * w_prev[0] ** 2
    mean_prev = float(np.mean(w_prev))
    for j in range(n):
        w = w_prev.copy()
        stalled = False
        TL = load_torque_Nm + governor_Nm_s * (mean_prev - omega_mean_rad_s)
        for _ in range(iterations):
            T = T0[j] + T1[j] * w + T2[j] * w * w - TL
            if mech_torque is not None:
                T = T - mech_torque(th, w)
            # close on the next cycle's first point with this cycle's last torque (periodic-grid trapezoid)
            W = cumulative_work(T, h)
            E = E_start + W
            if np.any(E[:-1] <= 0):
                stalled = True
                break
            w_new = np.sqrt(2.0 * E[:-1] / I)
            done = np.max(np.abs(w_new - w)) < 1e-10 * omega_mean_rad_s
            w = w_new
            if done:
                break
        if stalled:
            break
        out[j] = w
        E_start = E_start + W[-1]
        w_prev = w
        mean_prev = float(np.mean(w))
    return out


def variability_statistics(omega_cycles, omega_periodic, spec: VariabilitySpec, chain=None, inertia_kg_m2=None,
                           theta_rad=None):
    """What the spread does to the reported speed std, next to the periodic figure.

    Parameters
    ----------
    omega_cycles : ndarray, shape (n, N)
        Multi-cycle speed after the warm-up [rad/s].
    omega_periodic : ndarray, shape (N,)
        Periodic solution of the same engine + mechanism with no variability.
    spec : VariabilitySpec
    chain, inertia_kg_m2, theta_rad : optional
        A :class:`balancecam.instrument.Chain` to apply (tooth mean, sampling) to
        every profile; the floor is not added here.

    Returns
    -------
    dict
        ``periodic_std`` (of the periodic profile), ``single_cycle_std`` (mean
        over cycles of each cycle's std), ``averaged_std`` (mean over
        non-overlapping groups of ``average_cycles`` cycles of the std of the
        group's mean profile, the bench's statistic), ``irremovable_std`` (rms
        over angle of the cycle-to-cycle std at fixed angle: what no cam
        removes), ``averaged_extra_std`` = √(averaged² − periodic²) and
        ``single_extra_std`` likewise [rad/s]; ``mean_speed_std`` (std of the
        cycle means).
    """
    W = np.asarray(omega_cycles, float)
    P = np.asarray(omega_periodic, float)
    if chain is not None:
        prof = lambda w: measurement_chain(theta_rad, w, dataclasses.replace(chain, floor_std_rad_s=0.0),
                                           inertia_kg_m2)["omega_samples"]
        W = np.array([prof(w) for w in W])
        P = prof(P)
    per = float(P.std())
    single = float(np.mean(W.std(axis=1)))
    k = spec.average_cycles
    groups = W[: (W.shape[0] // k) * k].reshape(-1, k, W.shape[1]).mean(axis=1)
    avg = float(np.mean(groups.std(axis=1)))
    irr = float(np.sqrt(np.mean(W.var(axis=0))))
    extra = lambda a: math.sqrt(max(a * a - per * per, 0.0))
    return {"periodic_std": per, "single_cycle_std": single, "averaged_std": avg, "irremovable_std": irr,
            "averaged_extra_std": extra(avg), "single_extra_std": extra(single),
            "mean_speed_std": float(np.std(W.mean(axis=1))), "cycles": int(W.shape[0]), "average_cycles": k}
