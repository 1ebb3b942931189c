"""The shipped example data set (problems/measured/) through `balancecam measure`.

Ten VR records (Keysight CSV) generated from the GX120 engine model's crank
speed at 1500 rpm (gx120_model_speed.csv, from `balancecam simulate
problems/gx120_idle.toml`), with the noise of EXAMPLE_SETTINGS in
scripts/regenerate_measured_example.py.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from balancecam import cli
from balancecam import measured as ms
from balancecam import signals as sg
from balancecam.output import read_csv

HERE = Path(__file__).resolve().parent.parent / "problems" / "measured"
FILES = sorted(HERE.glob("gx120_vr_run*.csv"))
I = 0.014744                                  # kg m², thesis §3.3.2 / problems/gx120_idle.toml
ARGS = ["--teeth", "36", "--missing-teeth", "1", "--inertia-kg-m2", str(I),
        "--reference-channel", "ch2", "--phase-offset-deg", "60"]


@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    out = tmp_path_factory.mktemp("example") / "measure"
    assert cli.main(["measure", *map(str, FILES), *ARGS, "--out", str(out)]) == 0
    return out


def rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


def test_shipped_data_is_small_and_complete():
    assert len(FILES) == 10                                    # thesis: 10 runs
    total = sum(p.stat().st_size for p in HERE.iterdir() if p.is_file())
    assert total < 4e6                                          # "a few MB at most"
    assert ms.read_scope_csv(FILES[0]).fmt == "keysight"


def test_outputs_and_columns(measured):
    speed, torque = read_csv(measured / "speed.csv"), read_csv(measured / "torque.csv")
    assert list(speed) == ["crank_angle_deg", "omega_rad_s", "omega_std_rad_s"]
    assert list(torque) == ["crank_angle_deg", "torque_Nm"]
    np.testing.assert_allclose(torque["crank_angle_deg"], np.arange(0, 720, 5.0), rtol=0, atol=1e-12)
    for png in ("speed_runs.png", "speed_mean.png", "torque.png", "speed_torque.png"):
        assert (measured / png).stat().st_size > 10_000
    # the shipped torque file is this command's output (scripts/regenerate_measured_example.py)
    shipped = read_csv(HERE / "gx120_measured_torque.csv")
    np.testing.assert_allclose(shipped["torque_Nm"], torque["torque_Nm"], rtol=1e-8, atol=1e-8)


def test_recovers_the_model_speed(measured):
    truth = read_csv(HERE / "gx120_model_speed.csv")
    f = sg.tabulated_speed(truth["crank_angle_deg"], truth["omega_rad_s"])
    speed = read_csv(measured / "speed.csv")
    w = f(speed["crank_angle_deg"])
    assert rms(speed["omega_rad_s"] - w) / w.mean() < 0.005    # acceptance: 0.5 % RMS
    s = json.loads((measured / "summary.json").read_text())
    # std over angle as the thesis reports it: model 3.67 rad/s (thesis measured 3.75)
    assert s["mean"]["std_rad_s"] == pytest.approx(np.std(w), rel=0.03)
    assert len(s["runs"]) == 10 and all(r["cycle_phase"] == "reference" for r in s["runs"])


def test_recovers_the_model_torque_within_the_noise_budget(measured):
    truth = read_csv(HERE / "gx120_model_speed.csv")
    f = sg.tabulated_speed(truth["crank_angle_deg"], truth["omega_rad_s"])
    torque = read_csv(measured / "torque.csv")
    th = torque["crank_angle_deg"]
    w = f(th)
    ref = ms.torque_from_speed(w, I, 5.0, 5)                    # truth through the default 25° smoothing
    # noise budget of the example (EXAMPLE_SETTINGS of the script): jitter ≈ 0.3 rad/s per
    # sample / √(10 runs × ~2.4 passes) = 0.06 rad/s, white; plus the tooth errors
    # (0.012° rms) through their exact covariance pattern
    C = tooth_error_covariance(th, w, 36, 60.0, 0.012) + np.diag(np.full(th.size, 0.06**2))
    sig_T = rms(ms.torque_noise_std(w, None, I, 5.0, 5, covariance=C))
    err = rms(torque["torque_Nm"] - ref)
    # the data hold one wheel realisation (35 teeth) and its fixed errors, so the
    # realised rms scatters by about ±30 % about the expectation; cycle jitter
    # (3 %) and run speed scatter (0.3 %) add ≈0.2 N m
    assert 0.6 * sig_T < err < 1.5 * sig_T
    # the peak of the smoothed measured torque lands where the model's does
    assert th[np.argmax(torque["torque_Nm"])] == pytest.approx(th[np.argmax(ref)], abs=5.0)


def tooth_error_covariance(theta_deg, omega, teeth, mark_deg, sigma_deg):
    """Covariance of speed-sample errors from independent tooth spacing errors (VR, gap ignored).

    Rising intervals j→j+1 (mid-angle j+½ pitch) see ε_{j+1} − ε_j; falling
    ones, whose crossings sit midway between teeth and move by (ε_j + ε_{j+1})/2,
    see (ε_{j+2} − ε_j)/2 at mid-angle j+1. Samples are on the half-pitch grid.
    """
    pitch = 360.0 / teeth
    B = np.zeros((theta_deg.size, teeth))
    for g, a in enumerate(theta_deg - mark_deg):
        k = int(round(a / (pitch / 2)))
        if k % 2:
            j = (k - 1) // 2
            B[g, (j + 1) % teeth] += 1.0
            B[g, j % teeth] -= 1.0
        else:
            j = k // 2 - 1
            B[g, (j + 2) % teeth] += 0.5
            B[g, j % teeth] -= 0.5
    B *= (omega * sigma_deg / pitch)[:, None]
    return B @ B.T


def test_speed_signature_finds_the_same_phase():
    res = ms.measure(FILES[:4], 36, I, missing_teeth=1, cycle_phase="speed", offset_deg=60.0)
    ref = ms.measure(FILES[:4], 36, I, missing_teeth=1, reference_channel="ch2", offset_deg=60.0)
    np.testing.assert_allclose(res.omega_rad_s, ref.omega_rad_s, rtol=1e-12, atol=0)


def test_torque_file_is_accepted_by_the_engine_csv_source():
    from balancecam.engine.config import read_torque_csv

    ang, tq = read_torque_csv(HERE / "gx120_measured_torque.csv", 720.0)
    assert ang.size == 144 and abs(tq.mean()) < 1e-6 * np.abs(tq).max()   # net torque: zero mean


def test_round_trip_through_the_engine_csv_source(tmp_path):
    # measured torque → [engine] source = "csv" → periodic crank speed (the engine
    # agent's path) must give back the model speed the records were made from:
    # integrating the torque undoes the differentiation, and the smoothing only
    # rounds the speed curve (0.08 % rms here)
    text = (HERE.parent / "gx120_idle.toml").read_text()
    # the edit must apply (a skip here would let the round trip go untested unnoticed)
    assert text.count('source = "model"') == 1, "gx120_idle.toml's engine source line changed: update this test"
    torque = tmp_path / "torque.csv"
    torque.write_bytes((HERE / "gx120_measured_torque.csv").read_bytes())
    problem = tmp_path / "measured.toml"
    problem.write_text(text.replace('source = "model"', 'source = "csv"\ntorque_csv = "torque.csv"', 1))
    assert cli.main(["simulate", str(problem), "--out", str(tmp_path / "sim")]) == 0
    sim = read_csv(tmp_path / "sim" / "engine.csv", finite=("crank_angle_deg", "omega_rad_s"))
    truth = read_csv(HERE / "gx120_model_speed.csv")
    w = sg.tabulated_speed(truth["crank_angle_deg"], truth["omega_rad_s"])(sim["crank_angle_deg"])
    assert rms(sim["omega_rad_s"] - w) / w.mean() < 0.005
