"""Writing result folders: atomically, so a failed run leaves nothing half-written."""

from __future__ import annotations

import contextlib
import csv
import json
import math
import shutil
import tempfile
from pathlib import Path

import numpy as np


@contextlib.contextmanager
def result_dir(out: str | Path):
    """Yield a temporary folder next to ``out``; move it to ``out`` on success.

    On any exception the temporary folder is removed and ``out`` is left as it
    was. An existing ``out`` is replaced only after the new one is complete.
    """
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=out.parent))
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if out.exists():
        old = out.with_name(f".{out.name}.old-{tmp.name.rsplit('-', 1)[-1]}")
        out.rename(old)
        tmp.rename(out)
        shutil.rmtree(old, ignore_errors=True)
    else:
        tmp.rename(out)


def _jsonable(v):
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, np.ndarray):
        return [_jsonable(x) for x in v.tolist()]
    if isinstance(v, (np.floating, float)):
        f = float(v)
        return f if math.isfinite(f) else None
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.bool_):
        return bool(v)
    if isinstance(v, Path):
        return str(v)
    return v


def write_json(path: str | Path, data: dict) -> None:
    """Write ``data`` as indented JSON; NaN/inf become ``null``."""
    Path(path).write_text(json.dumps(_jsonable(data), indent=2, sort_keys=False) + "\n")


def write_csv(path: str | Path, columns: dict[str, np.ndarray], fmt: str = "%.10g") -> None:
    """Write equal-length columns with a header row, in the order given."""
    names = list(columns)
    arrays = [np.asarray(columns[n], dtype=float).ravel() for n in names]
    n = {a.size for a in arrays}
    if len(n) != 1:
        raise ValueError(f"columns of unequal length: { {k: a.size for k, a in zip(names, arrays)} }")
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for row in zip(*arrays):
            w.writerow([fmt % x for x in row])


def read_csv(path: str | Path) -> dict[str, np.ndarray]:
    """Read a CSV with a header row into float columns (inverse of :func:`write_csv`)."""
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], rows[1:]
    data = np.array([[float(x) for x in r] for r in body if r], dtype=float)
    return {h: data[:, i] for i, h in enumerate(header)}
