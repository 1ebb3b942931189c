"""``balancecam init``: a commented problem file from spec-sheet data that simulate runs as is
and that meets its power (issue 24, item 3)."""

import re
import tomllib

import pytest

from _cli import error_lines, run

GX120_FITS = ("piston_dry_coefficient", "drag_coefficient = 19.1", "intake_pressure_Pa = 30000")


@pytest.mark.parametrize("ignition, power_kw", [("spark", 2.5), ("compression", 4.8)])
def test_init_writes_a_file_that_simulate_runs_and_meets_its_power(tmp_path, ignition, power_kw):
    out = tmp_path / "engine.toml"
    dims = ["--bore-mm", "68", "--stroke-mm", "54", "--compression-ratio", "8.5"] if ignition == "spark" else \
        ["--bore-mm", "86", "--stroke-mm", "75", "--compression-ratio", "21"]
    code, stdout, err = run(["init", *dims, "--speed-rpm", "3600", "--power-kw", str(power_kw),
                             "--ignition", ignition, "--out", out])
    assert code == 0, err
    assert f"the model meets {power_kw:.3f} kW" in stdout
    text = out.read_text(encoding="utf-8")
    data = tomllib.loads(text)
    assert data["engine"]["load"]["brake_power_W"] == pytest.approx(power_kw * 1e3, rel=1e-12)
    assert data["engine"]["combustion"]["ignition"] == ignition
    for fit in GX120_FITS:
        assert fit not in text
    # every key line carries its source
    for line in text.splitlines():
        if re.match(r"^[a-z_]\w* = ", line) and not line.startswith(("name =", "description =")):
            assert re.search(r"# \[(spec|default)", line), line
    code, stdout, err = run(["simulate", out, "--out", tmp_path / "sim"])
    assert code == 0, err
    achieved = float(re.search(r"load target brake_power_W = \S+ W: achieved (\S+) W", stdout).group(1))
    assert achieved == pytest.approx(power_kw * 1e3, rel=0.02)  # the 2 %
    assert "warning" not in err


def test_init_refuses_a_power_out_of_reach_and_writes_nothing(tmp_path):
    out = tmp_path / "x.toml"
    code, _, err = run(["init", "--bore-mm", "68", "--stroke-mm", "54", "--compression-ratio", "8.5",
                        "--speed-rpm", "3600", "--power-kw", "9", "--out", out])
    assert code == 2
    lines = error_lines(err)
    assert len(lines) == 1 and "--power-kw: engine.load.brake_power_W: 9000 W is above full load" in lines[0]
    assert not out.exists()


def test_init_does_not_replace_a_file_without_force(tmp_path):
    out = tmp_path / "mine.toml"
    out.write_text("keep me\n")
    args = ["init", "--bore-mm", "68", "--stroke-mm", "54", "--compression-ratio", "8.5", "--speed-rpm", "3600",
            "--power-kw", "2.5", "--out", out]
    code, _, err = run(args)
    assert code == 2 and "exists; pass --force" in err
    assert out.read_text() == "keep me\n"
    code, _, err = run([*args, "--force"])
    assert code == 0, err
    assert "keep me" not in out.read_text()


@pytest.mark.parametrize("opt, value", [("--bore-mm", "0"), ("--compression-ratio", "1"), ("--power-kw", "-1")])
def test_init_refuses_impossible_options(tmp_path, opt, value):
    args = {"--bore-mm": "68", "--stroke-mm": "54", "--compression-ratio": "8.5", "--speed-rpm": "3600",
            "--power-kw": "2.5"}
    args[opt] = value
    flat = [x for kv in args.items() for x in kv]
    code, _, err = run(["init", *flat, "--out", tmp_path / "a.toml"])
    assert code == 2 and error_lines(err) and opt in err
    assert not (tmp_path / "a.toml").exists()


def test_init_two_stroke_meets_its_power(tmp_path):
    out = tmp_path / "two.toml"
    code, stdout, err = run(["init", "--bore-mm", "60", "--stroke-mm", "45", "--compression-ratio", "8",
                             "--speed-rpm", "3000", "--power-kw", "2", "--cycle", "two-stroke", "--out", out])
    assert code == 0, err
    data = tomllib.loads(out.read_text(encoding="utf-8"))
    assert data["engine"]["cycle"] == "two-stroke" and data["engine"]["valves"]["enabled"] is False
    assert "the model meets 2.000 kW" in stdout
