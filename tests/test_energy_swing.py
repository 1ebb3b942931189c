"""Is the mechanism big enough for the engine? The spring's energy swing against the engine's.

Independent values: the energy swing of a sinusoidal torque, ∫ over its positive lobe = 2 T0 (closed form), which
a periodic crank must store and return whatever its inertia (½ I (ω_max² − ω_min²) = W_max − W_min exactly); and
a design folder's own velocity.csv, whose stock speed gives the same swing with the mechanism's inertia
added (the swing is the surplus work, so it moves by the fluctuation's second order only).
"""

import csv

import numpy as np
import pytest

from balancecam.flywheel_study import SMALL_MECHANISM_ENERGY_RATIO, _energy_sentence, energy_swings

def test_a_sinusoidal_torque_swings_twice_its_amplitude():
    th = np.radians(np.arange(0.0, 360.0, 0.5))
    for inertia in (0.5, 10.0):
        en = energy_swings(th, lambda t, w: 10.0 * np.sin(t), inertia, 150.0, spring_swing_J=5.0)
        # trapezoid on a 0.5° grid: the lobe's integral to 1e-5
        assert en["engine_energy_swing_J"] == pytest.approx(20.0, rel=1e-4)
        assert en["ratio"] == pytest.approx(0.25, rel=1e-4) and en["small_for_engine"]

def test_the_sentence_says_small_only_below_the_threshold():
    small = {"engine_energy_swing_J": 126.3, "spring_energy_swing_J": 20.4, "ratio": 20.4 / 126.3,
             "small_for_engine": 20.4 / 126.3 < SMALL_MECHANISM_ENERGY_RATIO}
    big = {"engine_energy_swing_J": 25.1, "spring_energy_swing_J": 18.3, "ratio": 18.3 / 25.1,
           "small_for_engine": 18.3 / 25.1 < SMALL_MECHANISM_ENERGY_RATIO}
    assert "small for this engine" in _energy_sentence(small) and "(16 %)" in _energy_sentence(small)
    assert "small" not in _energy_sentence(big) and "(73 %)" in _energy_sentence(big)

def test_the_coarse_record_against_its_own_stock_speed(coarse_design, tmp_path):
    import copy

    from balancecam.record import write_design

    d = coarse_design
    write_design(tmp_path, d.problem, d.outcome.mechanism, d.outcome.evaluation, copy.deepcopy(d.record), plots=False,
                 cut_files=False)
    en = d.record["flywheel"]["energy"]
    rows = list(csv.DictReader(open(tmp_path / "velocity.csv")))
    w = np.array([float(r["omega_stock_rad_s"]) for r in rows])
    fly = d.record["flywheel"]
    I_total = fly["engine_inertia_kg_m2"] + fly["mechanism"]["added_inertia_kg_m2"]
    by_csv = 0.5 * I_total * (w.max() ** 2 - w.min() ** 2)
    # the CSV's stock carries the mechanism's inertia too (6 % more): the swing moves by the speed ripple's square
    assert en["engine_energy_swing_J"] == pytest.approx(by_csv, rel=0.01)
    assert en["spring_energy_swing_J"] == d.record["spring"]["stored_energy_swing_J"]
    assert en["ratio"] == pytest.approx(en["spring_energy_swing_J"] / en["engine_energy_swing_J"], rel=1e-12)
    assert "stored energy swings" in d.record["flywheel"]["verdict"]

