"""Stage 1: read an oscilloscope CSV export and check it is usable.

:func:`read_scope_csv` detects the layout (plain, Keysight/Agilent
InfiniiVision, Tektronix, Rigol) and returns a :class:`ScopeRecord` (time and
one or more voltage channels); :func:`check_record` checks it has enough
samples, no NaN or clipped values and uniform sampling.
"""

from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import UserError

#: Oscilloscope CSV layouts understood by :func:`read_scope_csv`.
SCOPE_FORMATS = ("plain", "keysight", "tektronix", "rigol")

#: Voltages at or above this magnitude mark missing/clipped samples (Keysight
#: and Agilent write 9.9E+37 for "no data").
_NO_DATA_V = 9.0e37

_TIME_NAMES = re.compile(r"^(time|t|s|sec|secs|second|seconds|x-axis|x|zeit|tiempo)(?![a-z])")
_UNIT_SCALE = {"s": 1.0, "sec": 1.0, "second": 1.0, "seconds": 1.0, "ms": 1e-3, "us": 1e-6,
               "µs": 1e-6, "μs": 1e-6, "ns": 1e-9}


@dataclass
class ScopeRecord:
    """One oscilloscope record.

    Attributes
    ----------
    path : str
        Source file.
    fmt : str
        Detected layout, one of :data:`SCOPE_FORMATS`.
    time_s : ndarray
        Sample times [s].
    channels : dict
        ``{name: volts}`` with normalised names (``ch1``, ``ch2`` for numbered
        channels, otherwise the lower-case header).
    """

    path: str
    fmt: str
    time_s: np.ndarray
    channels: dict

    def __post_init__(self):
        if not self.channels:
            raise UserError(f"{self.path}: one column only (the time); a record needs a voltage column too")

    def channel(self, name: str | None = None) -> tuple[str, np.ndarray]:
        """The named channel (``None``: the first), with a helpful error."""
        if name is None:
            key = next(iter(self.channels))
            return key, self.channels[key]
        key = normalise_channel_name(name)
        if key not in self.channels:
            raise UserError(f"{self.path}: no channel {name!r}; the file has {sorted(self.channels)}")
        return key, self.channels[key]


def normalise_channel_name(name: str) -> str:
    """``"1"``, ``"CH1"``, ``"Channel 1"``, ``"CH1(V)"`` → ``"ch1"``; others lower-case, trimmed."""
    s = re.sub(r"\(.*?\)|\[.*?\]", "", str(name)).strip().lower().replace(" ", "")
    m = re.fullmatch(r"(?:ch|channel|c)?(\d+)(?:_?v|_?volts?)?", s)
    return f"ch{m.group(1)}" if m else s


def _floats(cells, path, row_no):
    try:
        return [float(c) if c.strip() not in ("", "nan", "NaN") else np.nan for c in cells]
    except ValueError:
        raise UserError(f"{path}: row {row_no}: non-numeric value in {cells!r}") from None


def _table(rows, first, ncols, path):
    """Numeric rows ``rows[first:]`` (ignoring blank ones) as an (n, ncols) array."""
    data = []
    for i in range(first, len(rows)):
        r = rows[i]
        if not r or all(not c.strip() for c in r):
            continue
        cells = r[:ncols]
        if len(cells) < ncols:
            raise UserError(f"{path}: row {i + 1}: {len(cells)} columns, expected {ncols}")
        data.append(_floats(cells, path, i + 1))
    if not data:
        raise UserError(f"{path}: no data rows")
    return np.asarray(data, dtype=float)


_KEYSIGHT_TIME_UNITS = {"second": 1.0, "seconds": 1.0, "s": 1.0, "sec": 1.0, "millisecond": 1e-3,
                        "milliseconds": 1e-3, "ms": 1e-3, "microsecond": 1e-6, "microseconds": 1e-6, "us": 1e-6,
                        "µs": 1e-6, "μs": 1e-6, "nanosecond": 1e-9, "nanoseconds": 1e-9, "ns": 1e-9}
"""Time units a units row (Keysight ``second``, or ``ms`` ...) may give, as factors to seconds."""


def _time_scale(header: str) -> float:
    h = header.strip().lower()
    m = re.search(r"[\(\[]\s*([µμa-z]+)\s*[\)\]]|_(ms|us|ns|s)$", h)
    unit = (m.group(1) or m.group(2)) if m else None
    return _UNIT_SCALE.get(unit, 1.0) if unit else 1.0


def read_scope_csv(path) -> ScopeRecord:
    """Read an oscilloscope CSV export: time and one or more voltage channels.

    Parameters
    ----------
    path : path-like
        CSV file (comma, semicolon or tab separated).

    Returns
    -------
    ScopeRecord

    Notes
    -----
    Supported layouts, detected from the first lines:

    ``keysight``
        Keysight/Agilent InfiniiVision (EDUX1052A, DSOX…): ``x-axis,1[,2]`` then
        ``second,Volt[,Volt]`` then time, voltage rows.
    ``tektronix``
        TBS/MDO/MSO style: ``key,value`` metadata rows (``Record Length``,
        ``Sample Interval``, …) then a ``TIME,CH1[,CH2]`` header and rows; and the
        older TDS layout with metadata in columns 1–3 and time, voltage in
        columns 4–5 of every row.
    ``rigol``
        ``X,CH1[,CH2],Start,Increment`` then a row with the start time and the
        increment under those headings, then ``index,volts`` rows;
        t = start + index · increment.
    ``plain``
        A header row with a time column (``time``, ``t``, ``s``, ``second``,
        ``x-axis``…, optionally with a unit ``(ms)``, ``_us``) and voltage
        columns (any other names; ``ch1``, ``volt``…), or no header at all (first
        column time in seconds, then channels ``ch1``, ``ch2``…).
    """
    path = str(path)
    rows = _read_rows(path)
    head = [c.lower() for c in rows[0]]
    if head[0] == "x-axis" and rows[1] and rows[1][0] and not _is_number(rows[1][0]):
        return _keysight(rows, path)
    if head[0] == "x" and "start" in head and "increment" in head:
        return _rigol(rows, path)
    if head[0] in _TEKTRONIX_META_KEYS:
        return _tektronix(rows, path)
    return _plain(rows, path)


#: The first cell of a Tektronix export's metadata rows.
_TEKTRONIX_META_KEYS = ("record length", "sample interval", "model", "firmware version", "trigger point")


def _read_rows(path: str) -> list:
    """The stripped cells of a CSV file's rows (the delimiter the first 40 lines use most), blank rows at
    either end dropped.

    Raises
    ------
    UserError
        An unreadable file, or fewer than 3 rows.
    """
    try:
        text = Path(path).read_text(encoding="utf-8-sig", errors="replace")
    except OSError as exc:
        raise UserError(f"{path}: cannot read ({exc.strerror})") from None
    sample = "\n".join(text.splitlines()[:40])
    delim = max((",", ";", "\t"), key=sample.count)
    rows = list(csv.reader(io.StringIO(text), delimiter=delim))
    rows = [[c.strip() for c in r] for r in rows]
    while rows and not any(rows[-1]):
        rows.pop()
    while rows and not any(rows[0]):  # blank lines before the header
        rows.pop(0)
    if len(rows) < 3:
        raise UserError(f"{path}: only {len(rows)} lines; not an oscilloscope record")
    return rows


def _keysight(rows: list, path: str) -> ScopeRecord:
    """A Keysight/Agilent export: ``x-axis,1[,2]``, a units row, then time, voltage rows."""
    unit = rows[1][0].strip().lower()
    scale = _KEYSIGHT_TIME_UNITS.get(unit)
    if scale is None:
        raise UserError(f"{path}: Keysight units row gives the time in {rows[1][0]!r}; allowed: "
                        f"{', '.join(sorted(_KEYSIGHT_TIME_UNITS))}")
    names = [c for c in rows[0][1:] if c]
    data = _table(rows, 2, 1 + len(names), path)
    return ScopeRecord(path, "keysight", data[:, 0] * scale,
                       {normalise_channel_name(n): data[:, i + 1] for i, n in enumerate(names)})


def _rigol(rows: list, path: str) -> ScopeRecord:
    """A Rigol export: ``X,CH1[,CH2],Start,Increment``, their values, then index, volts rows."""
    head = [c.lower() for c in rows[0]]
    i_start, i_inc = head.index("start"), head.index("increment")
    names = [c for c in rows[0][1:i_start] if c]
    if len(rows[1]) <= max(i_start, i_inc):
        raise UserError(f"{path}: Rigol header names Start and Increment but the second row does not give them")
    start, inc = _floats([rows[1][i_start], rows[1][i_inc]], path, 2)
    if not (np.isfinite(inc) and inc > 0):
        raise UserError(f"{path}: Rigol header Increment={rows[1][i_inc]!r}; need a positive sample interval")
    data = _table(rows, 2, 1 + len(names), path)
    return ScopeRecord(path, "rigol", start + data[:, 0] * inc,
                       {normalise_channel_name(n): data[:, i + 1] for i, n in enumerate(names)})


def _tektronix(rows: list, path: str) -> ScopeRecord:
    """A Tektronix export: ``key,value`` metadata rows, then ``TIME,CH1[,CH2]`` (or the TDS layout)."""
    if len(rows[0]) >= 5 and _is_number(rows[0][3]) and _is_number(rows[0][4]):
        data = _table([r[3:5] for r in rows], 0, 2, path)          # old TDS layout
        return ScopeRecord(path, "tektronix", data[:, 0], {"ch1": data[:, 1]})
    for i, r in enumerate(rows):
        if r and r[0].lower() == "time":
            names = [c for c in r[1:] if c]
            data = _table(rows, i + 1, 1 + len(names), path)
            return ScopeRecord(path, "tektronix", data[:, 0],
                               {normalise_channel_name(n): data[:, j + 1] for j, n in enumerate(names)})
    raise UserError(f"{path}: Tektronix-style metadata but no 'TIME,CH…' header row")


def _plain(rows: list, path: str) -> ScopeRecord:
    """A plain table: a header with a time column and voltage columns, or numbers only."""
    if all(_is_number(c) for c in rows[0] if c):
        ncol = len([c for c in rows[0] if c])
        if ncol < 2:
            raise UserError(f"{path}: one column only; need time and voltage")
        data = _table(rows, 0, ncol, path)
        return ScopeRecord(path, "plain", data[:, 0], {f"ch{i}": data[:, i] for i in range(1, ncol)})

    names = [c for c in rows[0] if c]
    t_idx = next((i for i, n in enumerate(names) if _TIME_NAMES.match(n.lower())), None)
    if t_idx is None:
        raise UserError(f"{path}: no time column among {names}; expected a header like "
                        "'time', 's', 'second' or 'x-axis', or a Keysight/Tektronix/Rigol export")
    first, scale = 1, _time_scale(names[t_idx])
    if len(rows) > 1 and rows[1] and not _is_number(rows[1][t_idx] if t_idx < len(rows[1]) else ""):
        first = 2                                     # a units row: honour its time unit
        unit = rows[1][t_idx].strip().lower() if t_idx < len(rows[1]) else ""
        if unit:
            if unit not in _KEYSIGHT_TIME_UNITS:
                raise UserError(f"{path}: units row gives the time in {rows[1][t_idx]!r}; allowed: "
                                f"{', '.join(sorted(_KEYSIGHT_TIME_UNITS))}")
            scale = _KEYSIGHT_TIME_UNITS[unit]
    data = _table(rows, first, len(names), path)
    chans = {normalise_channel_name(n): data[:, i] for i, n in enumerate(names) if i != t_idx}
    if not chans:
        raise UserError(f"{path}: a time column but no voltage column")
    return ScopeRecord(path, "plain", data[:, t_idx] * scale, chans)


def _is_number(s) -> bool:
    try:
        float(s)
    except (TypeError, ValueError):
        return False
    return True


def check_record(record: ScopeRecord, rtol=0.01) -> float:
    """Check a record is usable: enough samples, no NaN/clipped values, uniform sampling.

    Parameters
    ----------
    record : ScopeRecord
        The record.
    rtol : float
        Allowed relative deviation of any sample interval from the median [-]
        (covers the rounding of printed times).

    Returns
    -------
    float
        Sample interval [s].

    Raises
    ------
    UserError
        With the file, the channel and what was found.
    """
    t = record.time_s
    p = record.path
    if t.size < 100:
        raise UserError(f"{p}: only {t.size} samples; a trigger-wheel record needs thousands")
    bad_t = ~np.isfinite(t)
    if bad_t.any():
        raise UserError(f"{p}: {int(bad_t.sum())} missing/NaN time values (first at data row {int(np.argmax(bad_t)) + 1})")
    for name, v in record.channels.items():
        bad = ~np.isfinite(v) | (np.abs(v) >= _NO_DATA_V)
        if bad.any():
            raise UserError(f"{p}: channel {name}: {int(bad.sum())} NaN or no-data samples "
                            f"(first at data row {int(np.argmax(bad)) + 1})")
    dt = np.diff(t)
    med = float(np.median(dt))
    if not med > 0:
        raise UserError(f"{p}: time does not increase (median step {med:g} s)")
    dev = np.abs(dt - med) / med
    k = int(np.argmax(dev))
    if dev[k] > rtol:
        raise UserError(f"{p}: inconsistent sampling: step {dt[k]:.6g} s at data row {k + 2} "
                        f"vs median {med:.6g} s (allowed ±{rtol:.0%}); records must be uniformly sampled")
    return med
