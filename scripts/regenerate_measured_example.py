"""Regenerate the example trigger-wheel data set (problems/measured/) from the GX120 engine model.

    python scripts/regenerate_measured_example.py

1. `balancecam simulate problems/gx120_idle.toml` gives the model's crank speed
   ω(θ) at 1500 rpm (engine.csv); it is kept as gx120_model_speed.csv, the
   truth the measurement should recover.
2. :func:`write_example_dataset` turns it into ten VR oscilloscope records
   (Keysight CSV, ch1 = VR sensor on a 36-1 wheel, ch2 = cam pulse), with the
   noise levels of :data:`EXAMPLE_SETTINGS` (the generator is
   :mod:`balancecam.signals`; the choice of this data set lives here, not in the
   library).
3. `balancecam measure` recovers speed and torque; its torque.csv, speed.csv
   and summary.json are kept as gx120_measured_torque.csv,
   gx120_measured_speed.csv and gx120_measured_summary.json.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from balancecam.output import read_csv, write_csv
from balancecam.signals import Acquisition, Wheel, synthetic_record, tabulated_speed, write_scope_csv

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "problems" / "measured"   # the shipped data set
MEASURE_ARGS = ["--teeth", "36", "--missing-teeth", "1", "--inertia-kg-m2", "0.014744",
                "--reference-channel", "ch2", "--phase-offset-deg", "60"]


#: Noise and variation of the shipped example data set (problems/measured/), with
#: the reason for each value (see docs/measurement.md).
EXAMPLE_SETTINGS = {
    "teeth": 36,                   # thesis §3.4.1
    "missing_teeth": 1,            # 36-1: the gap gives the revolution reference
    "mark_angle_deg": 60.0,        # first tooth after the gap passes the sensor 60° after TDC
    "reference_angle_deg": 690.0,  # cam pulse 30° before TDC (intake): first mark after it is at 60°
    "tooth_error_rms_deg": 0.012,  # gives the thesis' 0.22 rad/s validation std at 157 rad/s
    "noise_v": 0.02,               # sensor + pick-up noise; with 8-bit/2 V·div quantisation σ ≈ 27 mV
    "runout": 0.05,                # the "slight variations in amplitude" of thesis Fig. 64
    "speed_scale_sd": 0.003,       # idle governor: run means within ≈ ±0.5 rad/s
    "cycle_jitter": 0.03,          # cycle-to-cycle spread of the fluctuation (combustion COV at idle)
    "amplitude_v": 3.0,            # ±3 V at 1500 rpm (thesis Fig. 64)
}


def write_example_dataset(folder, theta_deg, omega_rad_s, runs=10, seed=20240607, cycle_deg=720.0,
                          acquisition: Acquisition | None = None, fmt="keysight", prefix="gx120_vr_run",
                          settings=None):
    """Write ten VR trigger-wheel records of a tabulated speed profile (the shipped example).

    Parameters
    ----------
    folder : path-like
        Output folder (must exist).
    theta_deg, omega_rad_s : ndarray
        Speed profile over one cycle on a uniform grid [deg], [rad/s]
        (e.g. ``engine.csv`` of ``balancecam simulate``).
    runs : int
        Number of records [-].
    seed : int
        Random seed (wheel errors, start angles, noise).
    cycle_deg : float
        Cycle length [deg].
    acquisition : balancecam.signals.Acquisition, optional
        Scope settings (default the thesis': 200 ms, 10 000 points, 8 bit at 2 V/div).
    fmt : str
        File layout, see :func:`balancecam.signals.write_scope_csv`.
    prefix : str
        File name prefix; files are ``<prefix>NN.csv``.
    settings : dict, optional
        Overrides of :data:`EXAMPLE_SETTINGS`.

    Returns
    -------
    list of pathlib.Path
        The files written, in run order.
    """
    st = dict(EXAMPLE_SETTINGS, **(settings or {}))
    rng = np.random.default_rng(seed)
    wheel = Wheel.random(st["teeth"], st["missing_teeth"], st["mark_angle_deg"], st["tooth_error_rms_deg"],
                         rng=rng)
    acq = acquisition or Acquisition(noise_v=st["noise_v"])
    speed = tabulated_speed(theta_deg, omega_rad_s, cycle_deg)
    paths = []
    for i in range(runs):
        r = synthetic_record(speed, wheel, acq, start_angle_deg=rng.uniform(0, cycle_deg),
                             speed_scale=1.0 + rng.normal(0.0, st["speed_scale_sd"]),
                             cycle_jitter=st["cycle_jitter"], cycle_deg=cycle_deg,
                             reference_angle_deg=st["reference_angle_deg"], rng=rng,
                             amplitude_v=st["amplitude_v"], runout=st["runout"])
        p = Path(folder) / f"{prefix}{i + 1:02d}.csv"
        write_scope_csv(p, r["time_s"], {"ch1": r["ch1"], "ch2": r["ch2"]}, fmt=fmt, digits=5)
        paths.append(p)
    return paths


def main():
    """Simulate the model speed, write the records from it, measure them; all into :data:`DATA`."""
    with tempfile.TemporaryDirectory() as tmp:
        sim = Path(tmp) / "sim"
        subprocess.run([sys.executable, "-m", "balancecam", "simulate", str(ROOT / "problems" / "gx120_idle.toml"),
                        "--out", str(sim)], check=True)
        eng = read_csv(sim / "engine.csv")
        theta, omega = eng["crank_angle_deg"], eng["omega_rad_s"]
        write_csv(DATA / "gx120_model_speed.csv", {"crank_angle_deg": theta, "omega_rad_s": omega}, fmt="%.8g")
        for old in DATA.glob("gx120_vr_run*.csv"):
            old.unlink()
        files = write_example_dataset(DATA, theta, omega)
        out = Path(tmp) / "measure"
        subprocess.run([sys.executable, "-m", "balancecam", "measure", *(f.name for f in files), *MEASURE_ARGS,
                        "--no-plots", "--out", str(out)], check=True, cwd=DATA)
        shutil.copy(out / "torque.csv", DATA / "gx120_measured_torque.csv")
        shutil.copy(out / "speed.csv", DATA / "gx120_measured_speed.csv")
        shutil.copy(out / "summary.json", DATA / "gx120_measured_summary.json")
    print(f"wrote {len(files)} records, truth and measured files to {DATA}")


if __name__ == "__main__":
    main()
