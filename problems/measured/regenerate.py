"""Regenerate the example trigger-wheel data set from the GX120 engine model.

    python problems/measured/regenerate.py

1. `balancecam simulate problems/gx120_idle.toml` gives the model's crank speed
   ω(θ) at 1500 rpm (engine.csv); it is kept here as gx120_model_speed.csv, the
   truth the measurement should recover.
2. balancecam.signals.write_example_dataset turns it into ten VR oscilloscope
   records (Keysight CSV, ch1 = VR sensor on a 36-1 wheel, ch2 = cam pulse),
   with the noise levels of balancecam.signals.EXAMPLE_SETTINGS.
3. `balancecam measure` recovers speed and torque; its torque.csv and
   speed.csv are kept as gx120_measured_torque.csv / gx120_measured_speed.csv.
"""

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from balancecam import signals
from balancecam.output import read_csv, write_csv

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
MEASURE_ARGS = ["--teeth", "36", "--missing-teeth", "1", "--inertia-kg-m2", "0.014744",
                "--reference-channel", "ch2", "--phase-offset-deg", "60"]


def main():
    with tempfile.TemporaryDirectory() as tmp:
        sim = Path(tmp) / "sim"
        subprocess.run([sys.executable, "-m", "balancecam", "simulate", str(ROOT / "problems" / "gx120_idle.toml"),
                        "--out", str(sim)], check=True)
        eng = read_csv(sim / "engine.csv")
        theta, omega = eng["crank_angle_deg"], eng["omega_rad_s"]
        write_csv(HERE / "gx120_model_speed.csv", {"crank_angle_deg": theta, "omega_rad_s": omega}, fmt="%.8g")
        for old in HERE.glob("gx120_vr_run*.csv"):
            old.unlink()
        files = signals.write_example_dataset(HERE, theta, omega)
        out = Path(tmp) / "measure"
        subprocess.run([sys.executable, "-m", "balancecam", "measure", *(f.name for f in files), *MEASURE_ARGS,
                        "--no-plots", "--out", str(out)], check=True, cwd=HERE)
        shutil.copy(out / "torque.csv", HERE / "gx120_measured_torque.csv")
        shutil.copy(out / "speed.csv", HERE / "gx120_measured_speed.csv")
        shutil.copy(out / "summary.json", HERE / "gx120_measured_summary.json")
    print(f"wrote {len(files)} records, truth and measured files to {HERE}")


if __name__ == "__main__":
    main()
