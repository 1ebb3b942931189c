"""Validation of the [engine] section: one-line errors naming the key path; the CLI exits 2 and writes nothing."""

import pytest

from balancecam.cli import main
from balancecam.errors import ProblemError
from balancecam.problem import problem_from_dict

BAD = [
    ({"geometry": {"bore_m": -0.06}}, "engine.geometry.bore_m", "> 0"),
    ({"geometry": {"compression_ratio": 1.0}}, "engine.geometry.compression_ratio", "> 1"),
    ({"geometry": {"compression_ratio": 0.5}}, "engine.geometry.compression_ratio", ""),
    ({"geometry": {"rod_length_m": 0.02}}, "engine.geometry.rod_length_m", "crank radius"),
    ({"geometry": {"bores_m": 0.06}}, "engine.geometry.bores_m", "unknown key"),
    ({"gas_exchange": {"intake_open_deg": 230.0}}, "engine.gas_exchange.intake_close_deg", "after intake_open_deg"),
    ({"gas_exchange": {"intake_close_deg": 350.0}}, "engine.gas_exchange.intake_close_deg", "before combustion"),
    ({"gas_exchange": {"exhaust_open_deg": 370.0}}, "engine.gas_exchange.exhaust_open_deg", "combustion ends"),
    ({"gas_exchange": {"exhaust_close_deg": 800.0}}, "engine.gas_exchange.exhaust_close_deg", "[0, 720]"),
    ({"cycle": "six-stroke"}, "engine.cycle", "four-stroke"),
    ({"crank_step_deg": 0.7}, "engine.crank_step_deg", "divide"),
    ({"speed_rpm": "fast"}, "engine.speed_rpm", "number"),
    ({"combustion": {"air_fuel_ratio": 25.0}}, "engine.combustion.air_fuel_ratio", "Eq. 65"),
    ({"cylinders": {"count": 2, "firing_offsets_deg": [0.0]}}, "engine.cylinders.firing_offsets_deg", "one offset"),
    ({"source": "csv"}, "engine.torque_csv", "required"),
]


@pytest.mark.parametrize("engine,path,words", BAD)
def test_problem_from_dict_rejects(engine, path, words):
    with pytest.raises(ProblemError) as exc:
        problem_from_dict({"engine": engine})
    msg = str(exc.value)
    assert msg.startswith(path), msg
    assert words in msg
    assert "\n" not in msg


def test_defaults_are_valid_gx120():
    e = problem_from_dict({"engine": {}}).engine
    assert e.geometry.bore_m == 0.060 and e.effective_gear_ratio == 2.0
    assert problem_from_dict({"engine": {"cycle": "eight-stroke"}}).engine.effective_gear_ratio == 4.0
    assert problem_from_dict({"engine": {"gear_ratio": 3.0}}).engine.effective_gear_ratio == 3.0


def _toml(engine_lines):
    return "[engine]\n" + engine_lines + "\n"


@pytest.mark.parametrize("text,key", [
    (_toml("[engine.geometry]\nbore_m = -0.06"), "engine.geometry.bore_m"),
    (_toml("[engine.geometry]\ncompression_ratio = 1.0"), "engine.geometry.compression_ratio"),
    (_toml("[engine.gas_exchange]\nintake_open_deg = 230.0"), "engine.gas_exchange.intake_close_deg"),
    (_toml("[engine.geometry]\nrod_length_m = 0.01"), "engine.geometry.rod_length_m"),
    (_toml("colour = \"red\""), "engine.colour"),
])
def test_cli_exit_2_one_line_no_folder(tmp_path, capsys, text, key):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    out = tmp_path / "out"
    assert main(["simulate", str(f), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("balancecam simulate: error:") and key in err
    assert len(err.splitlines()) == 1
    assert not out.exists()
    assert not any(p.name.startswith(".out") for p in tmp_path.iterdir())


def test_cli_rejects_negative_flywheel_scale(tmp_path, capsys):
    f = tmp_path / "ok.toml"
    f.write_text("[engine]\n")
    assert main(["simulate", str(f), "--out", str(tmp_path / "o"), "--flywheel-scale", "-1"]) == 2
    assert "--flywheel-scale" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
