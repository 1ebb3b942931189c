"""`balancecam spring` as a spring maker's calculator, on a published worked example.

Budynas & Nisbett, *Shigley's Mechanical Engineering Design*, 10th ed., McGraw-Hill,
2015, Example 10-1: no. 16 music wire (d = 0.037 in), outside diameter 7/16 in, squared
ends (not ground), 12.5 total turns. Published: S_ut = 324.1 kpsi (A = 201 kpsi·in^m,
m = 0.145), S_sy = 0.45 S_ut = 145.8 kpsi, D = 0.4005 in, C = 10.82, K_B = 1.124,
force at yield 6.46 lbf, rate k = 4.12 lbf/in (G = 11.85 Mpsi, N_a = 10.5), solid length
L_s = (N_t + 1) d = 0.500 in, free length L_0 = 2.06 in (compressed solid without a set),
pitch p = (L_0 − 3d)/N_a = 0.186 in. Here the spring is given by its free length and two
working lengths, L1 = 1.5 in and L2 = 1.0 in, and G = 11.85 Mpsi = 81.7 GPa.
"""

import json

import numpy as np
import pytest

from balancecam.cli import main

IN = 25.4  # mm
LBF = 4.4482216  # N
KPSI = 6.894757  # MPa
BASE = ["spring", "--material", "music_wire", "--wire-diameter-mm", f"{0.037 * IN}",
        "--outer-diameter-mm", f"{7 / 16 * IN}", "--active-coils", "10.5", "--ends", "squared",
        "--free-length-mm", f"{2.06 * IN}", "--shear-modulus-gpa", "81.7"]


def run_json(capsys, *extra):
    rc = main([*BASE, *extra, "--json"])
    return rc, json.loads(capsys.readouterr().out)


def test_shigley_example_10_1_by_working_lengths(capsys):
    rc, r = run_json(capsys, "--length-1-mm", f"{1.5 * IN}", "--length-2-mm", f"{1.0 * IN}")
    assert rc == 0 and r["verdict"] == "PASS"
    # published to three figures: 0.5 % covers the last digit and the example's rounded D = 0.4005 in
    np.testing.assert_allclose(r["rate_N_per_mm"] * IN / LBF, 4.12, rtol=5e-3)
    np.testing.assert_allclose(r["spring_index"], 10.82, rtol=1e-3)
    np.testing.assert_allclose(r["bergstrasser_factor"], 1.124, rtol=1e-3)
    np.testing.assert_allclose(r["solid_length_m"] * 1e3 / IN, 0.500, rtol=2e-3)
    np.testing.assert_allclose(r["pitch_m"] * 1e3 / IN, 0.186, rtol=3e-3)
    # strength: the SI row of Table 10-4 (A = 2211 MPa·mm^m) against the example's inch row: 0.2 %
    np.testing.assert_allclose(r["tensile_strength_Pa"] * 1e-6 / KPSI, 324.1, rtol=2e-3)
    np.testing.assert_allclose(r["torsional_yield_Pa"] * 1e-6 / KPSI, 145.8, rtol=2e-3)
    # L0 = 2.06 in was chosen so that the spring reaches S_sy at solid, with F = 6.46 lbf:
    # 1 % covers L0 rounded to 2.06 in and the strength rows' 0.2 %
    np.testing.assert_allclose(r["solid_force_N"] / LBF, 6.46, rtol=1e-2)
    np.testing.assert_allclose(r["solid_shear_stress_Pa"] * 1e-6 / KPSI, 145.8, rtol=1e-2)
    # the working points are the lengths given: F = k (L0 − L)
    k = r["rate_N_per_mm"]
    np.testing.assert_allclose([r["min_force_N"], r["max_force_N"]], [k * 0.56 * IN, k * 1.06 * IN], rtol=1e-9)
    np.testing.assert_allclose([r["length_1_m"] * 1e3, r["length_2_m"] * 1e3], [1.5 * IN, 1.0 * IN], rtol=1e-12)
    # the material data used are shown
    assert r["shear_modulus_Pa"] == pytest.approx(81.7e9, rel=1e-12) and "--shear-modulus-gpa" in r["material_source"]
    assert {c["name"] for c in r["checks"]} >= {"solid", "coil_gap", "yield", "fatigue", "buckling"}


def test_past_solid_is_a_fail(capsys):
    rc = main([*BASE, "--length-1-mm", f"{1.5 * IN}", "--length-2-mm", "10"])
    out = capsys.readouterr().out
    assert rc == 1
    assert "FAIL  solid" in out and out.strip().splitlines()[-1].startswith("FAIL")
    assert "N/mm" in out and "kN/m" not in out and "G 81.7 GPa" in out


def test_one_load_and_en13906_gap(capsys):
    """One static load just above solid: the EN 13906-1 minimum sum of gaps
    S_a = (0.0015 D²/d + 0.1 d) n fails although the spring is not solid."""
    d, D, n = 0.037 * IN, 7 / 16 * IN - 0.037 * IN, 10.5
    sa = (0.0015 * D ** 2 / d + 0.1 * d) * n
    ls = 13.5 * d
    rc, r = run_json(capsys, "--length-mm", f"{ls + 0.5 * sa}")
    assert rc == 1
    gap = next(c for c in r["checks"] if c["name"] == "coil_gap")
    assert gap["status"] == "FAIL"
    np.testing.assert_allclose(gap["limit"] * 1e3, sa, rtol=1e-9)
    assert r["fatigue_safety_factor"] is None  # one static load has no stress amplitude
    assert next(c for c in r["checks"] if c["name"] == "solid")["status"] == "PASS"


@pytest.mark.parametrize("extra, word", [
    (["--length-1-mm", "25", "--length-2-mm", "38"], "swap"),
    (["--force-n", "5", "--length-mm", "30"], "one way"),
    (["--length-1-mm", "30"], "together"),
])
def test_range_errors(capsys, extra, word):
    assert main([*BASE, *extra]) == 2
    err = capsys.readouterr().err
    assert word in err and len(err.strip().splitlines()) == 1


def test_old_flag_spellings_still_work_but_are_not_advertised(capsys):
    assert main([*BASE, "--min-force-N", "3", "--max-force-N", "6"]) == 0
    capsys.readouterr()
    with pytest.raises(SystemExit):
        main(["spring", "--help"])
    text = capsys.readouterr().out
    assert "--min-force-n N" in text and "--min-force-N" not in text and "--forcing-frequency-Hz" not in text


def test_checks_are_the_registry_spring_rows_at_the_calculator_limits(capsys):
    # issue 26 item 2: the calculator states no limit of its own; each check is a row of the registry's
    # spring group (the rows the NLP and the design's check hold), evaluated with the calculator's limits.
    from balancecam.constraints import SPRING_ROWS
    rc, r = run_json(capsys, "--length-1-mm", f"{1.5 * IN}", "--length-2-mm", f"{1.0 * IN}",
                     "--forcing-frequency-hz", "10")
    assert rc == 0
    by = {c["name"]: c for c in r["checks"]}
    rows = {x for c in r["checks"] if c["row"] for x in ([c["row"]] if isinstance(c["row"], str) else c["row"])}
    assert rows == set(SPRING_ROWS)
    # Example 10-1's numbers, outside values for the rows: F2 = k (L0 - L2) = 4.12 lbf/in x 1.06 in and
    # tau = K_B 8 F D / (pi d^3) with K_B = 1.124, D = 0.4005 in (1 %: k and K_B to three figures)
    f2 = 4.12 * 1.06
    tau = 1.124 * 8 * f2 * 0.4005 / (np.pi * 0.037 ** 3) * 1e-3   # kpsi
    np.testing.assert_allclose(by["yield"]["value"] * 1e-6 / KPSI, tau, rtol=1e-2)
    np.testing.assert_allclose(by["yield"]["limit"] * 1e-6 / KPSI, 145.8, rtol=2e-3)   # S_sy, Table 10-4's 0.2 %
    # L0 = 2.06 in was chosen to reach S_sy at solid: below Shigley's 1.2 at solid, a WARN, not a FAIL
    assert by["set_at_solid"]["status"] == "WARN" and by["yield"]["status"] == "PASS"
    np.testing.assert_allclose(by["set_at_solid"]["value"] * 1e-6 / KPSI, 145.8, rtol=1e-2)
    np.testing.assert_allclose(by["set_at_solid"]["limit"] * 1e-6 / KPSI, 145.8 / 1.2, rtol=2e-3)
    # solid and clash allowance are one row, (L0 - Ls)/s2 - 1 = (2.06 - 0.500)/1.06 - 1, at limits 0 and 0.15
    # (0.2 %: Ls = 13.5 d = 0.4995 in against the example's rounded 0.500 in)
    for name, limit in (("solid", 0.0), ("clash_allowance", 0.15)):
        np.testing.assert_allclose(by[name]["value"], (2.06 - 0.500) / 1.06 - 1, rtol=2e-3)
        assert by[name]["limit"] == limit and by[name]["status"] == "PASS"
    # the surge row is the surge frequency over the forcing frequency against Shigley's 15 x
    np.testing.assert_allclose(by["surge"]["value"], r["surge_frequency_Hz"] / 10.0, rtol=1e-12)
    assert by["surge"]["limit"] == 15.0
