"""Simulate an engine: torque over one cycle and the crank speed it produces.

The Python API behind ``balancecam simulate``::

    from balancecam.problem import load_problem
    from balancecam.simulate import simulate, write_simulation

    result = simulate(load_problem("problems/gx120_idle.toml"))
    result.summary["omega_std_rad_s"]        # speed standard deviation over crank angle
    result.engine.total_Nm                   # torque components: result.engine.*_Nm
    write_simulation(result, "results/gx120_idle")

The speed is the periodic steady state in which a constant load balances the
cycle-mean engine torque (thesis Eq. 22–27; :func:`balancecam.dynamics.periodic_speed`).
An engine whose inertia cannot carry it through the cycle is reported as a
stall at a crank angle (Fig. 58).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from ._plotting import pyplot
from .dynamics import SpeedSolution, cumulative_work, periodic_speed, speed_metrics, stall_angle, torque_metrics
from .engine.model import EngineCycle, run_engine
from .output import result_dir, write_csv, write_json

#: Flywheel scales of the thesis' study (Fig. 57–58): stock, −20 %, −40 %, −60 %, −80 %, none.
FLYWHEEL_STUDY_SCALES = (1.0, 0.8, 0.6, 0.4, 0.2, 0.0)


@dataclasses.dataclass(frozen=True)
class SimulationResult:
    """Engine cycle, speed solution and summary of one simulation.

    Attributes
    ----------
    name : str
        Problem name.
    engine : EngineCycle
    speed : SpeedSolution
    summary : dict
        Scalars (see :func:`summarise`).
    """

    name: str
    engine: EngineCycle
    speed: SpeedSolution
    summary: dict

    @property
    def crank_angle_deg(self) -> np.ndarray:
        return self.engine.theta_deg

    @property
    def omega_rad_s(self) -> np.ndarray:
        return self.speed.omega_rad_s


def summarise(engine: EngineCycle, speed: SpeedSolution) -> dict:
    """Scalar figures of a simulation.

    Returns
    -------
    dict
        ``peak_pressure_Pa``, ``peak_pressure_deg``, ``driving_torque_peak_Nm``,
        ``driving_torque_peak_deg``, ``total_torque_peak_Nm``, ``total_torque_peak_deg``,
        ``total_torque_std_Nm``, ``total_torque_amplitude_Nm``, ``total_torque_mean_Nm``,
        ``load_torque_Nm``, ``omega_mean_rad_s``, ``omega_std_rad_s``,
        ``omega_amplitude_rad_s``, ``omega_min_rad_s``, ``omega_max_rad_s``,
        ``speed_fluctuation_coefficient``, ``indicated_work_J``, ``imep_Pa``,
        ``inertia_kg_m2``, ``flywheel_scale``, ``stalled``, ``stall_angle_deg``,
        the brake and friction figures of :meth:`EngineCycle.performance` (brake
        power and torque, bmep, fmep, mechanical efficiency, the load target's
        result and the friction plausibility check) and the run settings. Speed figures are NaN (null in JSON) for a stall.
    """
    th = engine.theta_deg
    out = {"source": engine.source, "speed_rpm": engine.speed_rpm, "cycle_deg": engine.cycle_deg,
           "crank_step_deg": float(th[1] - th[0]), "n_cylinders": engine.n_cylinders,
           "gear_ratio": engine.gear_ratio, "inertia_kg_m2": engine.inertia_kg_m2,
           "flywheel_scale": engine.flywheel_scale}
    p = engine.pressure_Pa
    if np.all(np.isfinite(p)):
        i = int(np.argmax(p))
        j = int(np.argmax(engine.driving_Nm))
        out.update(peak_pressure_Pa=float(p[i]), peak_pressure_deg=float(th[i]),
                   min_pressure_Pa=float(p.min()),
                   driving_torque_peak_Nm=float(engine.driving_Nm[j]), driving_torque_peak_deg=float(th[j]))
    else:
        out.update(peak_pressure_Pa=float("nan"), peak_pressure_deg=float("nan"), min_pressure_Pa=float("nan"),
                   driving_torque_peak_Nm=float("nan"), driving_torque_peak_deg=float("nan"))
    tq = speed.torque_Nm
    k = int(np.argmax(tq))
    tm = torque_metrics(tq)
    out.update(total_torque_peak_Nm=float(tq[k]), total_torque_peak_deg=float(th[k]),
               total_torque_std_Nm=tm["torque_std_Nm"], total_torque_amplitude_Nm=tm["torque_amplitude_Nm"],
               total_torque_mean_Nm=float(tq.mean()), load_torque_Nm=float(speed.load_torque_Nm))
    sm = speed_metrics(speed.omega_rad_s)
    if speed.stalled:
        sm = {key: float("nan") for key in sm}
    out.update(sm)
    out.update(engine.performance())
    out.update(indicated_work_J=engine.indicated_work_J, imep_Pa=engine.imep_Pa, stalled=bool(speed.stalled),
               stall_angle_deg=None if speed.stall_angle_rad is None else float(np.degrees(speed.stall_angle_rad)),
               speed_converged=bool(speed.converged), speed_iterations=int(speed.iterations))
    return out


def simulate(problem, *, flywheel_scale: float | None = None) -> SimulationResult:
    """Run the engine model and the periodic speed for a problem.

    Parameters
    ----------
    problem : balancecam.problem.Problem
    flywheel_scale : float, optional
        Override of ``engine.flywheel_scale`` [-] (1 = as given, 0 = no flywheel).

    Returns
    -------
    SimulationResult
    """
    engine_cfg = problem.engine
    if flywheel_scale is not None:
        engine_cfg = dataclasses.replace(engine_cfg, flywheel_scale=float(flywheel_scale))
    eng = run_engine(engine_cfg, base_dir=problem.base_dir)
    speed = periodic_speed(eng.theta_rad, lambda theta, omega: eng.torque(omega), eng.inertia_kg_m2,
                           eng.omega_nominal_rad_s)
    periodic = not speed.stalled
    if periodic:
        speed = _startup_stall(eng) or speed
    summary = summarise(eng, speed)
    summary["periodic_solution_exists"] = periodic
    summary["stall_criterion"] = None if not speed.stalled else (
        "no periodic solution with this mean speed" if not periodic else
        "from the nominal speed at 0 deg the crank stops within the cycle (thesis Fig. 58)")
    return SimulationResult(problem.name, eng, speed, summary)


def _startup_stall(eng: EngineCycle) -> SpeedSolution | None:
    """The thesis' Fig. 58 experiment: start at the nominal speed at θ = 0 with
    the load of the cycle and see whether the crank stops within one cycle.

    A periodic orbit may exist (its speed at θ = 0 is above nominal, carried
    over from the power stroke) while the engine cannot get through its first
    cycle from the nominal speed; the thesis reports that case as a stall.
    Returns the stalled solution (speed up to the stall, zeros after) or None.
    """
    w0 = eng.omega_nominal_rad_s
    T0 = eng.torque(w0)
    TL = float(T0.mean())
    angle = stall_angle(eng.theta_rad, T0, TL, eng.inertia_kg_m2, w0)
    if angle is None:
        return None
    h = eng.step_rad
    W = cumulative_work(T0, h)[:-1] - TL * h * np.arange(eng.theta_rad.size)
    w = np.sqrt(np.clip(w0 ** 2 + 2.0 * W / eng.inertia_kg_m2, 0.0, None))
    w[eng.theta_rad >= angle] = 0.0
    return SpeedSolution(eng.theta_rad, w, T0, TL, True, angle, False, 0)


def flywheel_study(problem, scales=FLYWHEEL_STUDY_SCALES) -> list[SimulationResult]:
    """Simulate the problem at several flywheel scales (thesis Fig. 57–58)."""
    return [simulate(problem, flywheel_scale=s) for s in scales]


def engine_columns(result: SimulationResult) -> dict:
    """The columns of ``engine.csv``, in order."""
    e = result.engine
    return {"crank_angle_deg": e.theta_deg, "volume_m3": e.volume_m3, "pressure_Pa": e.pressure_Pa,
            "driving_torque_Nm": e.driving_Nm, "inertia_torque_Nm": e.inertia_Nm, "valve_torque_Nm": e.valve_Nm,
            "dipper_torque_Nm": e.dipper_Nm, "friction_torque_Nm": e.friction_Nm, "total_torque_Nm": e.total_Nm,
            "omega_rad_s": result.omega_rad_s}


def _plots(result: SimulationResult, folder: Path) -> list[str]:
    plt = pyplot()

    e, th, written = result.engine, result.engine.theta_deg, []
    if np.all(np.isfinite(e.pressure_Pa)):
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.plot(th, e.pressure_Pa / 1e5)
        ax.set(xlabel="crank angle [deg]", ylabel="cylinder pressure [bar]", title=f"{result.name}: pressure (cf. Fig. 47)")
        ax.grid(True, alpha=0.3)
        fig.tight_layout(); fig.savefig(folder / "pressure.png", dpi=120); plt.close(fig)
        fig, ax = plt.subplots(figsize=(6, 4.5))
        ax.plot(e.volume_m3 * 1e6, e.pressure_Pa / 1e5)
        ax.set(xlabel="volume [cm³]", ylabel="pressure [bar]", title=f"{result.name}: p–V (cf. Fig. 48)")
        ax.grid(True, alpha=0.3)
        fig.tight_layout(); fig.savefig(folder / "pv.png", dpi=120); plt.close(fig)
        written += ["pressure.png", "pv.png"]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    if e.source == "model":
        for arr, label in ((e.driving_Nm, "driving"), (e.inertia_Nm, "inertia"), (e.valve_intake_Nm, "intake valve"),
                           (e.valve_exhaust_Nm, "exhaust valve"), (e.dipper_Nm, "dipper"), (e.friction_Nm, "friction")):
            ax.plot(th, arr, lw=1, label=label)
    ax.plot(th, e.total_Nm, "k", lw=1.5, label="total")
    ax.set(xlabel="crank angle [deg]", ylabel="torque [N m]", title=f"{result.name}: torque components (cf. Fig. 54–55)")
    ax.grid(True, alpha=0.3); ax.legend(fontsize=8)
    fig.tight_layout(); fig.savefig(folder / "torque.png", dpi=120); plt.close(fig)
    fig, ax = plt.subplots(figsize=(7, 4))
    _speed_line(ax, result, "k")
    ax.set(xlabel="crank angle [deg]", ylabel="crank speed [rad/s]", title=f"{result.name}: speed (cf. Fig. 56)")
    ax.grid(True, alpha=0.3)
    fig.tight_layout(); fig.savefig(folder / "speed.png", dpi=120); plt.close(fig)
    return written + ["torque.png", "speed.png"]


def _speed_line(ax, result, color=None, label=None):
    th, w = result.crank_angle_deg, result.omega_rad_s
    if result.speed.stalled and result.speed.stall_angle_rad is not None:
        keep = th <= np.degrees(result.speed.stall_angle_rad)
        th, w = th[keep], w[keep]
        label = f"{label} (stalls at {np.degrees(result.speed.stall_angle_rad):.0f}°)" if label else None
    ax.plot(th, w, color=color, lw=1.2, label=label)


def _study_outputs(results, folder: Path):
    plt = pyplot()

    cols = {"crank_angle_deg": results[0].crank_angle_deg}
    for r in results:
        cols[f"omega_scale_{r.engine.flywheel_scale:g}_rad_s"] = r.omega_rad_s
    write_csv(folder / "flywheel_study.csv", cols)
    keys = ("flywheel_scale", "inertia_kg_m2", "omega_mean_rad_s", "omega_std_rad_s", "omega_amplitude_rad_s",
            "omega_min_rad_s", "omega_max_rad_s", "speed_fluctuation_coefficient", "stalled", "stall_angle_deg")
    write_json(folder / "flywheel_study.json", {"cases": [{k: r.summary[k] for k in keys} for r in results]})
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for r in results:
        s = r.engine.flywheel_scale
        label = "stock flywheel" if s == 1 else ("no flywheel" if s == 0 else f"flywheel −{100 * (1 - s):.0f} %")
        _speed_line(ax, r, label=label)
    ax.set(xlabel="crank angle [deg]", ylabel="crank speed [rad/s]",
           title=f"{results[0].name}: flywheel study (cf. Fig. 57–58)")
    ax.grid(True, alpha=0.3); ax.legend(fontsize=8)
    fig.tight_layout(); fig.savefig(folder / "flywheel_study.png", dpi=120); plt.close(fig)


def write_simulation(result: SimulationResult, out_dir, *, study: list[SimulationResult] | None = None) -> Path:
    """Write ``engine.csv``, ``summary.json`` and PNG plots into ``out_dir``, atomically.

    Parameters
    ----------
    result : SimulationResult
    out_dir : path-like
        Result folder; replaced only once everything is written.
    study : list of SimulationResult, optional
        A :func:`flywheel_study`; adds ``flywheel_study.csv/.json/.png``.

    Returns
    -------
    pathlib.Path
        ``out_dir``.
    """
    out_dir = Path(out_dir)
    with result_dir(out_dir) as tmp:
        write_csv(tmp / "engine.csv", engine_columns(result))
        files = _plots(result, tmp)
        if study:
            _study_outputs(study, tmp)
            files += ["flywheel_study.csv", "flywheel_study.json", "flywheel_study.png"]
        write_json(tmp / "summary.json", dict(result.summary, name=result.name,
                                              files=["engine.csv", "summary.json"] + files))
    return out_dir
