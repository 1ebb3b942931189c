"""balancecam simulate: API result, files written, CLI."""

import json

import numpy as np
import pytest

from balancecam.cli import main
from balancecam.output import read_csv
from balancecam.problem import load_problem
from balancecam.simulate import simulate, write_simulation

COLUMNS = ["crank_angle_deg", "volume_m3", "pressure_Pa", "driving_torque_Nm", "inertia_torque_Nm",
           "valve_torque_Nm", "dipper_torque_Nm", "friction_torque_Nm", "total_torque_Nm", "omega_rad_s"]
KEYS = ["peak_pressure_Pa", "peak_pressure_deg", "total_torque_peak_Nm", "total_torque_std_Nm", "omega_mean_rad_s",
        "omega_std_rad_s", "omega_amplitude_rad_s", "speed_fluctuation_coefficient", "indicated_work_J", "imep_Pa",
        "stalled", "stall_angle_deg"]


def test_write_simulation(request, tmp_path):
    r = simulate(load_problem(request.config.rootpath / "problems/gx120_idle.toml"))
    out = write_simulation(r, tmp_path / "res")
    data = read_csv(out / "engine.csv")
    assert list(data) == COLUMNS
    np.testing.assert_allclose(data["total_torque_Nm"], r.engine.total_Nm, rtol=1e-9, atol=1e-9)
    summary = json.loads((out / "summary.json").read_text())
    for k in KEYS:
        assert k in summary
    # IMEP = W / V_d (definition), C_s = amplitude / mean (Eq. 25)
    np.testing.assert_allclose(summary["imep_Pa"], summary["indicated_work_J"] / r.engine.displacement_m3, rtol=1e-12)
    np.testing.assert_allclose(summary["speed_fluctuation_coefficient"],
                               summary["omega_amplitude_rad_s"] / summary["omega_mean_rad_s"], rtol=1e-12)
    for png in ("pressure.png", "pv.png", "torque.png", "speed.png"):
        assert (out / png).stat().st_size > 1000


def test_cli_default_folder_and_study(request, tmp_path, monkeypatch, capsys):
    src = request.config.rootpath / "problems/gx120_idle.toml"
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", str(src), "--flywheel-study", "--flywheel-scale", "1.0"]) == 0
    out = tmp_path / "results" / "gx120_idle"
    study = json.loads((out / "flywheel_study.json").read_text())["cases"]
    assert [c["flywheel_scale"] for c in study] == [1.0, 0.8, 0.6, 0.4, 0.2, 0.0]
    assert study[-1]["stalled"] and not study[0]["stalled"]
    assert "stalls at" in capsys.readouterr().out
    assert (out / "flywheel_study.png").exists()


def test_cli_flywheel_scale_none_stalls(request, tmp_path, capsys):
    src = request.config.rootpath / "problems/gx120_idle.toml"
    assert main(["simulate", str(src), "--out", str(tmp_path / "o"), "--flywheel-scale", "0"]) == 0
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["stalled"] is True and 0 < s["stall_angle_deg"] < 720 and s["omega_std_rad_s"] is None


@pytest.mark.parametrize("name", ["two_stroke", "eight_stroke", "two_cylinder", "four_cylinder"])
def test_shipped_problems_run(request, name):
    r = simulate(load_problem(request.config.rootpath / f"problems/{name}.toml"))
    s = r.summary
    assert not s["stalled"] and s["indicated_work_J"] > 0
    assert np.isfinite(r.omega_rad_s).all()


def test_more_cylinders_smoother(request):
    # §2.3.3: the speed fluctuation falls from one to two to four cylinders (same flywheel)
    root = request.config.rootpath
    std = [simulate(load_problem(root / f"problems/{n}.toml")).summary["omega_std_rad_s"]
           for n in ("gx120_idle", "two_cylinder", "four_cylinder")]
    assert std[0] > std[1] > std[2]
