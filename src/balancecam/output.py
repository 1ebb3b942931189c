"""The output contract: how balancecam writes a result folder (``--out``).

Every command that writes files goes through :func:`result_dir`. The rules
(documented in the README, "Output folders"):

1. **Nothing of the user's is replaced.** A folder at ``--out`` is replaced
   only if it is a balancecam result: it holds the manifest
   :data:`MANIFEST` (command, version, arguments, input hashes, files), is
   empty, or (results written before the manifest existed) holds only names
   that balancecam writes. Anything else -- a folder with other files, a
   file, a symlink -- is refused with exit status 2 unless ``--force``.
   Never replaced, even with ``--force``: the current folder or one that
   holds it, a mount point (``/proc``, ``/``), or a folder holding an input.
2. **Atomic.** Files are written into a unique temporary folder
   ``.<name>.tmp-*`` next to ``--out`` and renamed into place only when the
   run succeeded (exported files re-read, see :mod:`balancecam.export`). A
   failed or interrupted run leaves ``--out`` as it was.
3. **Safe under concurrency.** The swap (old folder aside, new folder in,
   old folder removed) runs under an exclusive ``flock`` on the parent
   folder, so concurrent runs into one ``--out`` end with one complete result
   (the last one) and no leftovers.
4. **Stale temporaries are cleaned.** A running writer holds an ``flock`` on
   its temporary folder; a run that was killed (SIGTERM, SIGKILL, timeout)
   released it with its death. The next run into the same ``--out`` removes
   ``.<name>.tmp-*`` folders whose lock it can take, and ``.<name>.old-*``
   folders (only ever alive under the parent lock).
5. **Modes follow the umask** (folders 755 and files 644 under umask 022).
6. **Disk errors** (full disk, read-only, permission) end in a one-line
   error naming ``--out``; the temporary folder is removed.
"""

from __future__ import annotations

import contextlib
import csv
import datetime
import fcntl
import hashlib
import json
import math
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from . import __version__
from .errors import UserError

MANIFEST = ".balancecam.json"
"""Name of the marker file in every result folder."""

#: Names balancecam writes at the top of a result folder; a folder holding only
#: these (and at least one of :data:`_LEGACY_KEYS`) is a result written before
#: the manifest existed and may be replaced.
_LEGACY_NAMES = {
    "design.json", "profile.csv", "velocity.csv", "cam.dxf", "cam.svg", "cam.png", "spring.txt", "report.md",
    "report.html", "discrete.csv", "preload_study.csv", "engine.csv", "summary.json", "check.json",
    "evaluate.csv", "evaluate.json", "pareto.csv", "pareto.json", "points", "speed.csv", "torque.csv",
    "runs.csv", "export", "measure",
}
_LEGACY_KEYS = {"design.json", "summary.json", "check.json", "evaluate.json", "pareto.json", "speed.csv"}

_CONTEXT = {"command": "python", "force": False, "inputs": (), "argv": None}


class OutputError(UserError):
    """An ``--out`` that cannot or may not be written (exit status 2)."""


def configure(*, command: str = "python", force: bool = False, inputs=(), argv=None) -> None:
    """Set what the next :func:`result_dir` records and allows (called by the CLI once per run).

    Parameters
    ----------
    command : str
        Sub-command name, recorded in the manifest.
    force : bool
        ``--force``: replace a non-result folder or a file at ``--out``.
    inputs : iterable of path
        Input files/folders: hashed into the manifest; ``--out`` may not hold them.
    argv : list of str, optional
        The command line, recorded in the manifest.
    """
    _CONTEXT.update(command=command, force=bool(force), inputs=tuple(Path(p) for p in inputs),
                    argv=None if argv is None else list(argv))


def _sha256(path: Path) -> str | None:
    h = hashlib.sha256()
    try:
        with open(path, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
    except OSError:
        return None
    return h.hexdigest()


def input_hashes(inputs) -> dict:
    """``{path: sha256}`` of input files; for a folder, of its design.json and profile.csv."""
    out = {}
    for p in inputs:
        p = Path(p)
        files = [p] if p.is_file() else [p / n for n in ("design.json", "profile.csv") if (p / n).is_file()]
        for f in files:
            digest = _sha256(f)
            if digest is not None:
                out[str(f)] = digest
    return out


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _is_under(child: Path, parent: Path) -> bool:
    return child == parent or parent in child.parents


def is_result_folder(path: str | Path) -> bool:
    """True for a folder that balancecam may replace: with a manifest, empty, or a pre-manifest result."""
    p = Path(path)
    if not p.is_dir() or p.is_symlink():
        return False
    if (p / MANIFEST).is_file():
        return True
    try:
        names = {e.name for e in os.scandir(p)}
    except OSError:
        return False
    if not names:
        return True
    plain = {n for n in names if not n.endswith(".png")}
    return plain <= _LEGACY_NAMES and bool(plain & _LEGACY_KEYS)


def check_out(out: str | Path, force: bool | None = None) -> Path:
    """Validate ``--out`` before any work is done; returns it as an absolute path.

    Raises
    ------
    OutputError
        The current folder or one holding it, a mount point, a folder holding
        an input, a path below a file, or (without ``force``) an existing
        file or a folder that is not a balancecam result.
    """
    force = _CONTEXT["force"] if force is None else force
    if str(out).strip() == "":
        raise OutputError("--out: empty path; name a folder")
    p = Path(os.path.abspath(out))
    cwd = Path(os.getcwd())
    if _is_under(cwd, p):
        raise OutputError(f"--out: {out} is the current folder or holds it; name a new folder")
    if os.path.ismount(p):
        raise OutputError(f"--out: {out} is a mount point; name a new folder")
    for inp in _CONTEXT["inputs"]:
        ip = Path(os.path.abspath(inp))
        if _is_under(ip, p):
            raise OutputError(f"--out: {out} holds the input {inp}; name another folder")
    for anc in p.parents:
        if anc.exists() and not anc.is_dir():
            raise OutputError(f"--out: {out} is below {anc}, which is a file, not a folder")
        if anc.is_dir():
            break
    if not force and _refusal(p, out):
        # a concurrent run may be swapping ``out`` right now: decide again under the parent lock
        try:
            fd = os.open(p.parent, os.O_RDONLY | os.O_DIRECTORY)
        except OSError:
            fd = None
        if fd is None:
            reason = _refusal(p, out)
        else:
            try:
                with _locked(fd):
                    reason = _refusal(p, out)
            finally:
                os.close(fd)
        if reason:
            raise OutputError(reason)
    return p


def _refusal(p: Path, out) -> str | None:
    """Why an existing ``p`` may not be replaced without ``--force`` (None: it may)."""
    if not os.path.lexists(p):
        return None
    if p.is_symlink() or not p.is_dir():
        return f"--out: {out} exists and is not a folder; name a new folder or pass --force to replace it"
    if not is_result_folder(p):
        return (f"--out: {out} exists and is not a balancecam result folder (no {MANIFEST}); "
                f"name a new folder or pass --force to replace it")
    return None


@contextlib.contextmanager
def _locked(fd: int):
    fcntl.flock(fd, fcntl.LOCK_EX)
    try:
        yield
    finally:
        fcntl.flock(fd, fcntl.LOCK_UN)


def _clean_stale(parent: Path, name: str) -> list[str]:
    """Remove ``.<name>.tmp-*`` left by dead writers and ``.<name>.old-*`` (call under the parent lock)."""
    removed = []
    try:
        entries = list(os.scandir(parent))
    except OSError:
        return removed
    for e in entries:
        if e.name.startswith(f".{name}.old-") and e.is_dir(follow_symlinks=False):
            shutil.rmtree(e.path, ignore_errors=True)
            removed.append(e.name)
        elif e.name.startswith(f".{name}.tmp-") and e.is_dir(follow_symlinks=False):
            try:
                fd = os.open(e.path, os.O_RDONLY | os.O_DIRECTORY)
            except OSError:
                continue
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:  # a live writer holds it
                os.close(fd)
                continue
            shutil.rmtree(e.path, ignore_errors=True)
            os.close(fd)
            removed.append(e.name)
    return removed


def _os_error(exc: OSError, out) -> OutputError:
    where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
    reason = exc.strerror or exc.__class__.__name__
    return OutputError(f"--out: {out}: cannot write{where}: {reason}")


def _write_manifest(tmp: Path, out: Path) -> None:
    files = sorted(str(p.relative_to(tmp)) for p in tmp.rglob("*") if p.is_file())
    manifest = {"balancecam": __version__, "command": _CONTEXT["command"], "argv": _CONTEXT["argv"],
                "created_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                "out": str(out), "inputs": input_hashes(_CONTEXT["inputs"]), "files": files}
    (tmp / MANIFEST).write_text(json.dumps(manifest, indent=2) + "\n")


def _swap(tmp: Path, out: Path, force: bool) -> None:
    """Put ``tmp`` at ``out`` (call under the parent lock)."""
    if not os.path.lexists(out):
        os.rename(tmp, out)
        return
    if not force and (out.is_symlink() or not is_result_folder(out)):
        raise OutputError(f"--out: {out} appeared during the run and is not a balancecam result folder; "
                          f"left as it was (pass --force to replace it)")
    old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
    os.rename(out, old / "x")  # ``old`` is ours; works for files, links and folders alike
    os.rename(tmp, out)
    shutil.rmtree(old, ignore_errors=True)


@contextlib.contextmanager
def result_dir(out: str | Path, *, force: bool | None = None):
    """Yield a fresh temporary folder next to ``out``; put it at ``out`` when the block succeeds.

    See the module docstring for the rules. On any exception the temporary
    folder is removed and ``out`` is left as it was; an ``OSError`` (full
    disk, permissions) becomes a one-line :class:`OutputError`.
    """
    force = _CONTEXT["force"] if force is None else force
    given = out
    out = check_out(out, force)
    parent = out.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        mode = 0o777 & ~_umask()
        pfd = os.open(parent, os.O_RDONLY | os.O_DIRECTORY)
    except OSError as exc:
        raise _os_error(exc, given) from None
    tfd = None
    try:
        with _locked(pfd):
            _clean_stale(parent, out.name)
            tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=parent))
            tfd = os.open(tmp, os.O_RDONLY | os.O_DIRECTORY)
            fcntl.flock(tfd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        os.chmod(tmp, mode)
    except OSError as exc:
        os.close(pfd)
        if tfd is not None:
            os.close(tfd)
        raise _os_error(exc, given) from None
    try:
        try:
            yield tmp
            _write_manifest(tmp, out)
            with _locked(pfd):
                _swap(tmp, out, force)
        except BaseException as exc:
            shutil.rmtree(tmp, ignore_errors=True)
            if isinstance(exc, OSError):
                raise _os_error(exc, given) from None
            raise
    finally:
        os.close(tfd)
        os.close(pfd)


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


MAX_CSV_ROWS = 1_000_000
"""Largest table any reader accepts (a 1° table has 360 rows; 0.001° has 360 000)."""


def read_csv(path: str | Path, *, required=(), finite=None, max_rows: int = MAX_CSV_ROWS) -> dict[str, np.ndarray]:
    """Read a CSV with a header row into finite float columns (inverse of :func:`write_csv`).

    A UTF-8 byte-order mark is accepted, blank lines are skipped. Every value
    must be a finite number, or only those of the columns named in ``finite``.

    Raises
    ------
    UserError
        Not UTF-8 text, no header or no rows, duplicate or empty column names,
        a row of another length, a value that is not a finite number, more
        than ``max_rows`` rows, or a ``required`` column missing; the message
        names the file, row and column.
    """
    path = Path(path)
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            reader = csv.reader(fh)
            header = next(reader, None)
            rows = []
            for r in reader:
                if r and any(c.strip() for c in r):
                    rows.append(r)
                    if len(rows) > max_rows:
                        raise UserError(f"{path}: more than {max_rows} rows; resample the table")
    except UnicodeDecodeError:
        raise UserError(f"{path}: not a UTF-8 text CSV file") from None
    except csv.Error as exc:
        raise UserError(f"{path}: not a CSV file ({exc})") from None
    if not header or not any(h.strip() for h in header):
        raise UserError(f"{path}: empty; needs a header row and data rows")
    header = [h.strip() for h in header]
    if any(not h for h in header) or len(set(header)) != len(header):
        raise UserError(f"{path}: header {header} has an empty or repeated column name")
    missing = [c for c in required if c not in header]
    if missing:
        raise UserError(f"{path}: needs column(s) {', '.join(missing)}; has {', '.join(header)}")
    if not rows:
        raise UserError(f"{path}: no data rows below the header")
    data = np.empty((len(rows), len(header)))
    for n, r in enumerate(rows):
        if len(r) != len(header):
            raise UserError(f"{path}: row {n + 2} has {len(r)} values, the header {len(header)}")
        for j, x in enumerate(r):
            try:
                v = float(x)
            except ValueError:
                raise UserError(f"{path}: row {n + 2}, column {header[j]}: {x.strip()!r} is not a number") from None
            if not math.isfinite(v) and (finite is None or header[j] in finite):
                raise UserError(f"{path}: row {n + 2}, column {header[j]}: {x.strip()!r} is not finite")
            data[n, j] = v
    return {h: data[:, i] for i, h in enumerate(header)}
