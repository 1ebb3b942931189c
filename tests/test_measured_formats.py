"""Oscilloscope CSV readers (balancecam.measured.read_scope_csv).

Each layout is checked twice: from a file written by signals.write_scope_csv
(round trip against the arrays that made it) and from a small hand-written
sample in the instrument's own layout (against the numbers typed into it).
"""

import numpy as np
import pytest

from balancecam import measured as ms
from balancecam import signals as sg
from balancecam.errors import UserError


@pytest.fixture()
def record_arrays():
    t = np.arange(2000) * 2e-5 - 0.02
    v1 = 3.0 * np.sin(2 * np.pi * 900 * t)
    v2 = np.where(np.mod(t, 0.08) < 0.005, 5.0, 0.0)
    return t, v1, v2


@pytest.mark.parametrize("fmt", ["keysight", "tektronix", "rigol", "plain"])
def test_round_trip_every_format(tmp_path, record_arrays, fmt):
    t, v1, v2 = record_arrays
    path = tmp_path / f"{fmt}.csv"
    sg.write_scope_csv(path, t, {"ch1": v1, "ch2": v2}, fmt=fmt, digits=6)
    rec = ms.read_scope_csv(path)
    assert rec.fmt == fmt
    assert sorted(rec.channels) == ["ch1", "ch2"]
    # times: printed with >= 7 significant digits (Rigol: start + i*increment, exact)
    np.testing.assert_allclose(rec.time_s, t, rtol=0, atol=1e-9)
    # volts: 6 significant digits of a 3 V signal -> 5e-6 V
    np.testing.assert_allclose(rec.channels["ch1"], v1, rtol=0, atol=5e-6)
    np.testing.assert_allclose(rec.channels["ch2"], v2, rtol=0, atol=5e-6)
    assert ms.check_record(rec) == pytest.approx(2e-5, rel=1e-6)


def test_keysight_sample(tmp_path):
    # layout of an InfiniiVision "CSV data" save: channel numbers, then units
    p = tmp_path / "scope_0.csv"
    p.write_text("x-axis,1,2\nsecond,Volt,Volt\n-1.0000000E-01,2.50E-01,0.00E+00\n"
                 "-9.9980000E-02,-1.25E-01,5.00E+00\n-9.9960000E-02,9.9E+37,5.00E+00\n")
    rec = ms.read_scope_csv(p)
    assert rec.fmt == "keysight"
    np.testing.assert_allclose(rec.time_s, [-0.1, -0.09998, -0.09996], rtol=0, atol=1e-12)
    np.testing.assert_allclose(rec.channels["ch1"][:2], [0.25, -0.125], rtol=0, atol=1e-12)
    np.testing.assert_allclose(rec.channels["ch2"], [0.0, 5.0, 5.0], rtol=0, atol=1e-12)


def test_tektronix_new_and_old_layouts(tmp_path):
    new = tmp_path / "tek_new.csv"
    new.write_text("Model,TBS1052C\nFirmware Version,1.00\n\nRecord Length,3\nSample Interval,1.0e-05\n"
                   "Trigger Point,0\n\nTIME,CH1\n-1.0e-05,0.10\n0.0e+00,0.20\n1.0e-05,0.30\n")
    rec = ms.read_scope_csv(new)
    assert rec.fmt == "tektronix"
    np.testing.assert_allclose(rec.time_s, [-1e-5, 0, 1e-5], rtol=0, atol=1e-15)
    np.testing.assert_allclose(rec.channels["ch1"], [0.1, 0.2, 0.3], rtol=0, atol=1e-15)
    # TDS2000-style: metadata in columns 1-3, time and value in columns 4-5 of every row
    old = tmp_path / "tek_old.csv"
    old.write_text("Record Length,2.500000e+03,,-0.000100000000,0.04,\n"
                   "Sample Interval,4.000000e-08,,-0.000099960000,0.08,\n"
                   "Trigger Point,2.500000e+03,,-0.000099920000,-0.04,\n"
                   ",,,-0.000099880000,0.00,\n")
    rec = ms.read_scope_csv(old)
    assert rec.fmt == "tektronix"
    np.testing.assert_allclose(rec.time_s, [-1e-4, -9.996e-5, -9.992e-5, -9.988e-5], rtol=0, atol=1e-15)
    np.testing.assert_allclose(rec.channels["ch1"], [0.04, 0.08, -0.04, 0.0], rtol=0, atol=1e-15)


def test_rigol_sample(tmp_path):
    p = tmp_path / "rigol.csv"
    p.write_text("X,CH1,Start,Increment,\nSequence,Volt,-5.000000e-03,2.000000e-06\n"
                 "0,1.20e-01,\n1,1.60e-01,\n2,2.00e-01,\n")
    rec = ms.read_scope_csv(p)
    assert rec.fmt == "rigol"
    np.testing.assert_allclose(rec.time_s, [-5e-3, -4.998e-3, -4.996e-3], rtol=0, atol=1e-15)
    np.testing.assert_allclose(rec.channels["ch1"], [0.12, 0.16, 0.20], rtol=0, atol=1e-15)


@pytest.mark.parametrize("header,scale", [("Time (ms)", 1e-3), ("t_us", 1e-6), ("second", 1.0), ("s", 1.0)])
def test_plain_header_names_and_time_units(tmp_path, header, scale):
    p = tmp_path / "plain.csv"
    p.write_text(f"{header};Channel 1 (V);volt\n0;1.5;2\n2;1.25;3\n4;1.0;4\n")   # semicolons
    rec = ms.read_scope_csv(p)
    np.testing.assert_allclose(rec.time_s, np.array([0, 2, 4]) * scale, rtol=1e-12, atol=0)
    assert set(rec.channels) == {"ch1", "volt"}
    np.testing.assert_allclose(rec.channel("CH1")[1], [1.5, 1.25, 1.0], rtol=0, atol=1e-15)


def test_plain_without_header(tmp_path):
    p = tmp_path / "bare.csv"
    p.write_text("0.0,1\n0.1,2\n0.2,3\n")
    rec = ms.read_scope_csv(p)
    assert list(rec.channels) == ["ch1"]
    np.testing.assert_allclose(rec.channels["ch1"], [1, 2, 3], rtol=0, atol=0)


def test_unreadable_layouts_name_the_problem(tmp_path):
    p = tmp_path / "notime.csv"
    p.write_text("volts,current\n1,2\n3,4\n5,6\n")
    with pytest.raises(UserError, match="no time column"):
        ms.read_scope_csv(p)
    q = tmp_path / "text.csv"
    q.write_text("time,ch1\n0,1\n1,abc\n2,3\n")
    with pytest.raises(UserError, match="row 3: non-numeric"):
        ms.read_scope_csv(q)
    with pytest.raises(UserError, match="no channel 'ch3'"):
        ms.read_scope_csv(_ok(tmp_path)).channel("ch3")


def _ok(tmp_path):
    p = tmp_path / "ok.csv"
    p.write_text("time,ch1\n0,1\n1,2\n2,3\n")
    return p


def test_channel_name_normalisation():
    assert ms.normalise_channel_name("1") == "ch1"
    assert ms.normalise_channel_name("CH2") == "ch2"
    assert ms.normalise_channel_name("Channel 1 (V)") == "ch1"
    assert ms.normalise_channel_name("Cam") == "cam"
