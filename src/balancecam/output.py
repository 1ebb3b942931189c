"""The output contract: how balancecam writes a result folder (``--out``).

Every command that writes files goes through :func:`result_dir`. The rules
(documented in the README, "Output folders"):

1. **Inputs by identity.** Every input (each file or folder named on the
   command line, every file or folder a problem or study file refers to,
   recursively) and ``--out`` are resolved with ``realpath`` and compared by
   path and by (device, inode) of every folder above them, so a symlink, a
   ``..`` or a bind mount does not hide an input. Nothing that is an input or
   holds one is ever replaced, with or without ``--force``, nor a folder
   inside an input folder that holds anything balancecam did not write;
   neither is the current folder or one that holds it, a mount point (``/proc``, ``/``), the
   home folder or one that holds it, or (with ``--force``) a top-level folder
   of the file system that is not a balancecam result.
2. **Ours means listed.** A folder at ``--out`` is replaced only if it is a
   balancecam result: it holds the manifest :data:`MANIFEST` (command,
   version, arguments, SHA-256 of the inputs and of the files a problem
   refers to, the files written) and nothing that the
   manifest does not list; or it is empty; or (results written before the
   manifest existed) it holds only regular files with the exact names a
   command writes, including the full set of one command
   (:data:`_LEGACY_SIGNATURES`). Anything else -- a folder with other files (a
   ``NOTES.txt`` added to a result, photos), a file, a symlink -- is refused
   with exit status 2 naming what is not ours, unless ``--force``.
3. **Atomic.** Files are written into a unique temporary folder
   ``.<name>.tmp-*`` next to ``--out`` and put in place only when the run
   succeeded (exported files re-read, see :mod:`balancecam.export`), by one
   ``renameat2(RENAME_EXCHANGE)`` where the system has it (the old folder
   comes back under the temporary name and is removed); elsewhere by two
   renames, the old folder first moved into a ``.<name>.old-*`` folder whose
   lock file records where it came from, so a run killed between the two
   renames is undone by the next one. A failed or interrupted run (bad input,
   full disk, Ctrl-C: see :mod:`balancecam.interrupt`) leaves ``--out`` as it
   was; SIGINT is held back during the renames themselves.
4. **Rewrites in place** (``balancecam report``): :func:`result_dir` with
   ``rewrite=True`` copies the folder (links copied as links, never
   followed) into the temporary folder, the command writes there, and the
   copy replaces the folder as one unit; files it does not write are kept
   byte for byte, and the new manifest lists only what was ours before and
   what the run wrote.
5. **Safe under concurrency.** The swap runs under an exclusive ``flock`` on
   the parent folder, so concurrent runs into one ``--out`` end with one
   complete result (the last one) and no leftovers.
6. **Stale temporaries are cleaned, and only ours.** A writer's temporary
   folder holds the lock file :data:`LOCK` (its own name, device and inode)
   and the writer holds an ``flock`` on it; a run that was killed released
   it with its death. The next run into the same ``--out`` removes
   ``.<name>.tmp-*`` and ``.<name>.old-*`` folders only when their lock file
   proves they are ours (name, device and inode match: a copy or a folder of
   the user's with such a name is never touched) and no live process holds
   it; an ``.old-*`` folder whose ``--out`` is missing is put back first.
7. **Names of any legal length.** Temporary names are built from at most 150
   bytes of the name and a hash of the rest, so a 255-byte ``--out`` works.
8. **Modes follow the umask** (folders 755 and files 644 under umask 022).
9. **Disk errors** (full disk, read-only, permission) end in a one-line
   error naming ``--out``; the temporary folder is removed.
"""

from __future__ import annotations

import contextlib
import csv
import ctypes
import datetime
import errno
import fcntl
import hashlib
import json
import math
import os
import pwd
import shutil
import stat
import tempfile
import tomllib
from pathlib import Path

import numpy as np

from . import __version__, interrupt
from .errors import UserError

MANIFEST = ".balancecam.json"
"""Name of the marker file in every result folder."""

LOCK = ".balancecam.lock"
"""Lock file of a temporary folder: its name, device and inode, and the writer's ``flock``."""

#: Exact names balancecam writes in a result folder (top level and in ``points/NN``, ``export``,
#: ``measure``); a folder written before the manifest existed may hold only these.
_LEGACY_NAMES = frozenset({
    "design.json", "profile.csv", "velocity.csv", "cam.dxf", "cam.svg", "cam.pdf", "cam_drawing.svg", "cam.png",
    "spring.txt", "report.md", "report.html", "discrete.csv", "preload_study.csv", "engine.csv", "summary.json",
    "check.json", "evaluate.csv", "evaluate.json", "pareto.csv", "pareto.json", "speed.csv", "torque.csv",
    "runs.csv", "fits.csv", "bench.json", "bench.md", "flywheel_study.csv", "flywheel_study.json",
    "speed.png", "torque.png", "spring_range.png", "pressure.png", "pv.png", "flywheel_study.png",
    "residual_vs_speed.png", "pareto.png", "speed_runs.png", "speed_mean.png", "speed_torque.png",
    "bench_fit.png", "bench_profiles.png",
})
#: Sub-folders a pre-manifest result may hold (their files checked against the same names).
_LEGACY_FOLDERS = frozenset({"points", "export", "measure"})
#: The full set of files one command writes: a pre-manifest folder must hold one of them whole.
_LEGACY_SIGNATURES = (
    frozenset({"design.json", "profile.csv", "velocity.csv"}),            # solve, design-seed, a pareto point
    frozenset({"design.json", "report.md"}),                              # an infeasible solve
    frozenset({"engine.csv", "summary.json"}),                            # simulate
    frozenset({"speed.csv", "torque.csv", "runs.csv", "summary.json"}),   # measure
    frozenset({"evaluate.csv", "evaluate.json"}),                         # evaluate
    frozenset({"pareto.csv", "pareto.json"}),                             # pareto
    frozenset({"check.json", "profile.csv"}),                             # cam
    frozenset({"profile.csv", "cam.dxf", "cam.svg"}),                     # export
    frozenset({"fits.csv", "bench.json", "bench.md"}),                    # bench
)
_MAX_ENTRIES = 100_000
"""A folder with more entries than this is never taken for a result (and not walked further)."""
_MAX_MANIFEST_BYTES = 16 << 20
_MAX_REFERENCE_BYTES = 1 << 20
"""Largest problem/study file read for the paths it refers to (the problem reader's own limit)."""
_STEM_BYTES = 150
"""Longest part of ``--out``'s name used in temporary names (NAME_MAX is 255 bytes)."""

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
        Input files/folders: hashed into the manifest; ``--out`` may not be or
        hold them, nor anything they refer to (see :func:`input_closure`).
    argv : list of str, optional
        The command line, recorded in the manifest.
    """
    _CONTEXT.update(command=command, force=bool(force), inputs=tuple(Path(p) for p in inputs),
                    argv=None if argv is None else list(argv))


# ---------------------------------------------------------------------------
# inputs by identity
# ---------------------------------------------------------------------------

#: Keys whose strings are text, never paths (``name`` is the default ``--out``, not a file read).
_TEXT_KEYS = frozenset({"name", "description"})


def _toml_strings(value, key=None):
    if isinstance(value, str):
        if key not in _TEXT_KEYS:
            yield value
    elif isinstance(value, dict):
        for k, v in value.items():
            yield from _toml_strings(v, k)
    elif isinstance(value, list):
        for v in value:
            yield from _toml_strings(v, key)


def references(path: str | Path) -> list[Path]:
    """Existing files and folders a TOML problem or study file names, resolved against its folder.

    Every string value of the document that names an existing path (relative
    to the file's folder, or absolute) counts, whatever its key (but
    ``name`` and ``description``): what a problem reads (``torque_csv``), a
    study's problem and design folder. The file's own folder and those above
    it are not references (a string ``/`` or ``..``). An unreadable or
    invalid file names nothing (its reader reports it).
    """
    p = Path(path)
    try:
        with open(p, "rb") as fh:
            raw = fh.read(_MAX_REFERENCE_BYTES + 1)
        if len(raw) > _MAX_REFERENCE_BYTES:
            return []
        doc = tomllib.loads(raw.decode("utf-8-sig"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError, RecursionError, ValueError):
        return []
    base = Path(os.path.realpath(p)).parent
    out = []
    for s in _toml_strings(doc):
        if not s or len(s) > 4096 or "\x00" in s or "\n" in s or s.strip() in (".", ".."):
            continue
        q = Path(os.path.expanduser(s))
        q = q if q.is_absolute() else base / q
        with contextlib.suppress(OSError, ValueError):
            r = Path(os.path.realpath(q))
            if os.path.lexists(q) and not (r == base or r in base.parents):  # "/" or ".." names no input
                out.append(r)
    return out


def input_closure(inputs) -> list[Path]:
    """The inputs, resolved (``realpath``), with every path their TOML files refer to, recursively.

    Parameters
    ----------
    inputs : iterable of path
        Files and folders as given.

    Returns
    -------
    list of pathlib.Path
        Resolved paths, first occurrence order, no repeats (at most 1000).
    """
    seen, out, todo = set(), [], [Path(p) for p in inputs]
    while todo and len(out) < 1000:
        p = todo.pop(0)
        with contextlib.suppress(OSError, ValueError):
            r = Path(os.path.realpath(p))
            if r in seen:
                continue
            seen.add(r)
            out.append(r)
            if r.suffix.lower() == ".toml" and r.is_file():
                todo.extend(references(r))
    return out


def _resolved(out) -> Path:
    """``out`` absolute, with the folders above it resolved and its own name kept (a link is the link)."""
    a = Path(os.path.abspath(out))
    if a.parent == a:
        return a
    return Path(os.path.realpath(a.parent)) / a.name


def _identities(path: Path) -> set:
    """(device, inode) of ``path`` and of every folder above it (links followed)."""
    ids = set()
    p = Path(os.path.realpath(path))
    for q in (p, *p.parents):
        with contextlib.suppress(OSError):
            st = os.stat(q)
            ids.add((st.st_dev, st.st_ino))
    return ids


def _holds(out: Path, path: Path) -> bool:
    """True if the folder or file ``out`` (a resolved path; a link counts as itself) is or holds ``path``."""
    try:
        st = os.lstat(out)
    except OSError:
        return False
    given = Path(os.path.abspath(path))
    real = Path(os.path.realpath(path))
    for q in (given, real):
        if q == out or out in q.parents:
            return True
    if stat.S_ISLNK(st.st_mode):
        return False
    return (st.st_dev, st.st_ino) in _identities(path)


def _homes() -> list[Path]:
    homes = [os.path.expanduser("~")]
    with contextlib.suppress(KeyError, OSError):
        homes.append(pwd.getpwuid(os.getuid()).pw_dir)
    return [Path(h) for h in homes if h and os.path.isdir(h)]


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


def _sha256(path: Path) -> str | None:
    h = hashlib.sha256()
    try:
        with open(path, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
    except OSError:
        return None
    return h.hexdigest()


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


# ---------------------------------------------------------------------------
# ours means listed
# ---------------------------------------------------------------------------

def _walk(root: Path):
    """(relative path, lstat) of every entry below ``root``, links not followed; at most :data:`_MAX_ENTRIES`."""
    stack, n = [Path()], 0
    while stack:
        rel = stack.pop()
        with os.scandir(root / rel) as it:
            for e in it:
                n += 1
                if n > _MAX_ENTRIES:
                    raise OverflowError
                st = e.stat(follow_symlinks=False)
                yield rel / e.name, st
                if stat.S_ISDIR(st.st_mode):
                    stack.append(rel / e.name)


def read_manifest(folder: str | Path) -> dict | None:
    """The manifest of a result folder (a JSON object with a ``files`` list), or None."""
    m = Path(folder) / MANIFEST
    try:
        st = os.lstat(m)
        if not stat.S_ISREG(st.st_mode) or st.st_size > _MAX_MANIFEST_BYTES:
            return None
        doc = json.loads(m.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError, RecursionError):
        return None
    if not isinstance(doc, dict) or "balancecam" not in doc or not isinstance(doc.get("files"), list) \
            or not all(isinstance(f, str) for f in doc["files"]):
        return None
    return doc


def _listed(manifest: dict) -> set[str]:
    out = set()
    for f in manifest["files"]:
        q = Path(f)
        if not q.is_absolute() and ".." not in q.parts and q.parts:
            out.add(q.as_posix())
    return out


def foreign_entries(folder: str | Path, limit: int = 3) -> list[str] | None:
    """What in ``folder`` balancecam did not write: ``[]`` for a result folder, None if ``folder`` is no folder.

    A result folder holds the manifest and only the regular files it lists
    (and the folders above them); or nothing; or, written before the
    manifest existed, only regular files with the exact names of
    :data:`_LEGACY_NAMES` (in the sub-folders of :data:`_LEGACY_FOLDERS`),
    among them every file of one of :data:`_LEGACY_SIGNATURES`.

    Returns
    -------
    list of str or None
        Up to ``limit`` relative paths that are not ours (a reason in words
        when the manifest is unreadable or the folder too large).
    """
    p = Path(folder)
    try:
        st = os.lstat(p)
    except OSError:
        return None
    if not stat.S_ISDIR(st.st_mode):
        return None
    manifest = None
    if os.path.lexists(p / MANIFEST):
        manifest = read_manifest(p)
        if manifest is None:
            return [f"{MANIFEST} (not a balancecam manifest)"]
        listed = _listed(manifest) | {MANIFEST, LOCK}
        parents = {q.as_posix() for f in listed for q in Path(f).parents if q.parts}
    bad, top = [], set()
    try:
        for rel, s in _walk(p):   # stops at the limit-th entry that is not ours
            n, parts = rel.as_posix(), rel.parts
            if len(parts) == 1:
                top.add(n)
            if manifest is not None:
                ok = (n in listed and (stat.S_ISREG(s.st_mode) or n == MANIFEST)) or \
                     (n in parents and stat.S_ISDIR(s.st_mode))
            elif stat.S_ISDIR(s.st_mode):
                ok = (parts[0] in _LEGACY_FOLDERS and len(parts) == 1) or \
                     (parts[0] == "points" and len(parts) == 2 and parts[1].isdigit())
            else:
                ok = stat.S_ISREG(s.st_mode) and (parts[-1] in _LEGACY_NAMES or parts[-1] == LOCK) and \
                    (len(parts) == 1 or parts[0] in _LEGACY_FOLDERS)
            if not ok:
                bad.append(n)
                if len(bad) >= limit:
                    break
    except OverflowError:
        return [f"more than {_MAX_ENTRIES} entries"]
    except OSError as exc:
        return [f"unreadable ({exc.strerror})"]
    if bad:
        return sorted(bad)
    if manifest is None and top and not any(sig <= top for sig in _LEGACY_SIGNATURES):
        return sorted(top)[:limit]    # every name is one balancecam writes, but no command writes just these
    return []


def is_result_folder(path: str | Path) -> bool:
    """True for a folder that balancecam may replace (see :func:`foreign_entries`)."""
    return foreign_entries(path) == []


def _stem(name: str) -> str:
    """``name``, or for a long one its first :data:`_STEM_BYTES` bytes and a hash, for temporary names."""
    raw = name.encode("utf-8", "surrogateescape")
    if len(raw) <= _STEM_BYTES:
        return name
    head = raw[:_STEM_BYTES - 17].decode("utf-8", "ignore")
    return f"{head}~{hashlib.sha256(raw).hexdigest()[:16]}"


# ---------------------------------------------------------------------------
# checking --out
# ---------------------------------------------------------------------------

def check_out(out: str | Path, force: bool | None = None, *, rewrite: bool = False, label: str = "--out") -> Path:
    """Validate ``--out`` before any work is done; returns it as an absolute path (folders above resolved).

    Parameters
    ----------
    out : path
    force : bool, optional
        ``--force`` (default: the command's).
    rewrite : bool
        ``out`` is the existing folder the run rewrites (``report``): its own
        files may be inputs, and what is not ours is kept, not refused.
    label : str
        How the messages name ``out`` (the option or argument it came from).

    Raises
    ------
    OutputError
        The current folder or one holding it, a mount point, the home folder
        or one holding it, an input or a folder holding one (or a file one
        refers to), a path below a file, a top-level folder that is not a
        result (with ``force``), or (without ``force``) an existing file, link
        or folder that is not a balancecam result, naming what is not ours.
    """
    force = _CONTEXT["force"] if force is None else force
    if str(out).strip() == "" or "\x00" in str(out):
        raise OutputError(f"{label}: empty path; name a folder")
    p = _resolved(out)
    if len(p.name.encode("utf-8", "surrogateescape")) > 255:
        raise OutputError(f"{label}: the name {p.name[:40]}... is longer than 255 bytes")
    exists = os.path.lexists(p)
    is_link = exists and os.path.islink(p)
    if exists and not is_link:
        if _holds(p, Path(os.getcwd())):
            raise OutputError(f"{label}: {out} is the current folder or holds it; "
                              + ("run from the folder above it" if rewrite else "name a new folder"))
        if os.path.ismount(p):
            raise OutputError(f"{label}: {out} is a mount point; name a new folder")
        for home in _homes():
            if _holds(p, home):
                raise OutputError(f"{label}: {out} is the home folder or holds it; name a new folder "
                                  f"(not replaced, even with --force)")
    given = [Path(os.path.abspath(i)) for i in _CONTEXT["inputs"]]
    for inp in dict.fromkeys(given + input_closure(_CONTEXT["inputs"])):   # as given (a link is one) and resolved
        if rewrite and _holds(p, inp):
            continue  # the folder rewritten keeps its files
        if _holds(p, inp):
            what = "is" if Path(os.path.realpath(inp)) == Path(os.path.realpath(p)) else "holds"
            raise OutputError(f"{label}: {out} {what} the input {inp}; name another folder "
                              f"(inputs are never replaced, even with --force)")
        if exists and os.path.isdir(inp) and _holds(Path(os.path.realpath(inp)), p) and foreign_entries(p) != []:
            raise OutputError(f"{label}: {out} is inside the input folder {inp} and holds files balancecam did not "
                              f"write; name another folder (never replaced, even with --force)")
    for anc in p.parents:
        if anc.exists() and not anc.is_dir():
            raise OutputError(f"{label}: {out} is below {anc}, which is a file, not a folder")
        if anc.is_dir():
            break
    if rewrite:
        if is_link or not os.path.isdir(p):
            raise OutputError(f"{label}: {out} is not a folder")
        return p
    if exists and force and not is_link and p.parent == Path(p.anchor) and foreign_entries(p) != []:
        raise OutputError(f"{label}: {out} is a top-level folder of the file system; name a new folder "
                          f"(not replaced, even with --force)")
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
    if os.path.islink(p) or not os.path.isdir(p):
        return f"--out: {out} exists and is not a folder; name a new folder or pass --force to replace it"
    bad = foreign_entries(p)
    if bad:
        them = "it" if len(bad) == 1 else "them"
        return (f"--out: {out} is not a balancecam result folder: it holds {', '.join(bad)}, which balancecam "
                f"did not write (not listed in a {MANIFEST}); move {them} out, name a new folder, or pass --force "
                f"to replace the folder and lose {them}")
    return None


@contextlib.contextmanager
def _locked(fd: int):
    fcntl.flock(fd, fcntl.LOCK_EX)
    try:
        yield
    finally:
        fcntl.flock(fd, fcntl.LOCK_UN)


# ---------------------------------------------------------------------------
# lock files, renames and the swap
# ---------------------------------------------------------------------------

def _write_lock(folder: Path, name: str, **extra) -> int:
    """Write ``folder/LOCK`` (it may hold ``name``: its device, inode and ``name``); returns its open fd."""
    st = os.lstat(folder)
    fd = os.open(folder / LOCK, os.O_RDWR | os.O_CREAT | os.O_TRUNC | os.O_NOFOLLOW, 0o644)
    try:
        os.write(fd, json.dumps({"balancecam_lock": 1, "name": name, "dev": st.st_dev, "ino": st.st_ino,
                                 "pid": os.getpid(), **extra}).encode())
    except OSError:
        os.close(fd)
        raise
    return fd


def _proven_ours(entry: Path) -> dict | None:
    """The lock of ``entry`` if it proves ``entry`` is a temporary folder of a dead balancecam run."""
    try:
        st = os.lstat(entry)
        if not stat.S_ISDIR(st.st_mode):
            return None
        fd = os.open(entry / LOCK, os.O_RDONLY | os.O_NOFOLLOW)
    except OSError:
        return None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            return None
        lock = json.loads(os.read(fd, 1 << 16).decode())
        if not (isinstance(lock, dict) and lock.get("balancecam_lock") == 1 and lock.get("name") == entry.name
                and lock.get("dev") == st.st_dev and lock.get("ino") == st.st_ino):
            return None
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)  # fails while a live writer holds it
        return lock
    except (OSError, ValueError, UnicodeDecodeError):
        return None
    finally:
        os.close(fd)


def _clean_stale(parent: Path, name: str) -> list[str]:
    """Remove ``.<stem>.tmp-*`` / ``.<stem>.old-*`` folders of dead writers, putting a moved-away result back.

    Call under the parent lock. Only folders whose :data:`LOCK` proves they
    are ours (see :func:`_proven_ours`) are touched.
    """
    removed = []
    stem = _stem(name)
    try:
        entries = list(os.scandir(parent))
    except OSError:
        return removed
    for e in entries:
        if not (e.name.startswith(f".{stem}.tmp-") or e.name.startswith(f".{stem}.old-")):
            continue
        lock = _proven_ours(Path(e.path))
        if lock is None:
            continue
        restore = lock.get("restore")
        if isinstance(restore, str) and "/" not in restore and restore not in ("", ".", "..") \
                and os.path.lexists(os.path.join(e.path, "x")) and not os.path.lexists(parent / restore):
            with contextlib.suppress(OSError):
                os.rename(os.path.join(e.path, "x"), parent / restore)
        shutil.rmtree(e.path, ignore_errors=True)
        removed.append(e.name)
    return removed


RENAME_NOREPLACE = 1
RENAME_EXCHANGE = 2


def _load_renameat2():
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        f = libc.renameat2
    except (OSError, AttributeError):
        return None
    f.argtypes = (ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint)
    f.restype = ctypes.c_int
    return f


_renameat2 = _load_renameat2()
"""libc's ``renameat2`` (Linux ≥ 3.15, glibc ≥ 2.28), or None."""
_UNSUPPORTED = {errno.ENOSYS, errno.EINVAL, errno.ENOTSUP, errno.EOPNOTSUPP}


def rename2(dirfd: int, src: str, dst: str, flags: int) -> bool:
    """``renameat2(dirfd, src, dirfd, dst, flags)``; False where the system or file system lacks it.

    Raises
    ------
    OSError
        Any other failure (``EEXIST`` for ``RENAME_NOREPLACE`` onto an existing name).
    """
    if _renameat2 is None:
        return False
    if _renameat2(dirfd, os.fsencode(src), dirfd, os.fsencode(dst), flags) == 0:
        return True
    err = ctypes.get_errno()
    if err in _UNSUPPORTED:
        return False
    raise OSError(err, os.strerror(err), src, None, dst)


def _remove(path: Path) -> None:
    if os.path.isdir(path) and not os.path.islink(path):
        shutil.rmtree(path, ignore_errors=True)
    else:
        with contextlib.suppress(OSError):
            os.unlink(path)


def _swap(pfd: int, tmp: Path, out: Path, force: bool, rewrite) -> None:
    """Put ``tmp`` at ``out`` (call under the parent lock, SIGINT held back).

    ``rewrite`` is the signature (:func:`_signature`) of the folder copied into
    ``tmp``, or None: a folder rewritten in place must not have changed since.
    """
    parent = out.parent
    if rewrite is not None:
        if _signature(out) != rewrite:
            raise OutputError(f"{out} changed while it was rewritten; left as it was (run again)")
    elif not os.path.lexists(out):
        try:
            done = rename2(pfd, tmp.name, out.name, RENAME_NOREPLACE)
        except FileExistsError:
            done = None  # appeared just now: treated below
        if done is False:
            os.rename(tmp, out)
        if done is not None:
            return
    if rewrite is None and not force and _refusal(out, out):
        raise OutputError(f"--out: {out} appeared or changed during the run and is not a balancecam result "
                          f"folder; left as it was (pass --force to replace it)")
    retire_fd = None
    if os.path.isdir(out) and not os.path.islink(out):
        # the old folder comes back under tmp's name: its lock proves it ours to a later cleanup
        with contextlib.suppress(OSError):
            retire_fd = _write_lock(out, tmp.name)
    try:
        exchanged = rename2(pfd, tmp.name, out.name, RENAME_EXCHANGE)
        if not exchanged and retire_fd is not None:
            os.unlink(out / LOCK)
    except BaseException:
        if retire_fd is not None:
            with contextlib.suppress(OSError):
                os.unlink(out / LOCK)
        raise
    finally:
        if retire_fd is not None:
            os.close(retire_fd)
    if exchanged:
        _remove(tmp)  # the old result, now under tmp's name
        return
    # no RENAME_EXCHANGE here: two renames, the old folder parked where its lock records whence it came
    old = Path(tempfile.mkdtemp(prefix=f".{_stem(out.name)}.old-", dir=parent))
    os.close(_write_lock(old, old.name, restore=out.name))
    os.rename(out, old / "x")  # ``old`` is ours; works for files, links and folders alike
    try:
        os.rename(tmp, out)
    except BaseException:
        with contextlib.suppress(OSError):
            os.rename(old / "x", out)
            shutil.rmtree(old, ignore_errors=True)
        raise
    shutil.rmtree(old, ignore_errors=True)


def _signature(folder: Path):
    """What a folder holds, to tell whether it changed: (path, type, inode, size, mtime) of every entry."""
    try:
        return sorted((rel.as_posix(), stat.S_IFMT(st.st_mode), st.st_ino, st.st_size, st.st_mtime_ns)
                      for rel, st in _walk(folder))
    except (OSError, OverflowError):
        return None


def _copy_into(src: Path, dst: Path) -> set[str]:
    """Copy the folder ``src`` into the existing folder ``dst``: files by content, links as links.

    The manifest and lock files are left out. Returns the relative paths copied.
    """
    copied = set()
    for rel, st in sorted(_walk(src), key=lambda x: len(x[0].parts)):
        if rel.as_posix() in (MANIFEST, LOCK):
            continue
        s, d = src / rel, dst / rel
        if stat.S_ISDIR(st.st_mode):
            os.mkdir(d)
            os.chmod(d, stat.S_IMODE(st.st_mode) | 0o700)
        elif stat.S_ISLNK(st.st_mode):
            os.symlink(os.readlink(s), d)
        elif stat.S_ISREG(st.st_mode):
            shutil.copy2(s, d, follow_symlinks=False)
        else:
            raise OutputError(f"{src} holds {rel}, which is not a file, folder or link; not rewritten")
        copied.add(rel.as_posix())
    return copied


def _snapshot(folder: Path) -> dict:
    """(inode, size, mtime) of every regular file below ``folder`` by relative path."""
    return {rel.as_posix(): (st.st_ino, st.st_size, st.st_mtime_ns) for rel, st in _walk(folder)
            if stat.S_ISREG(st.st_mode)}


def _write_manifest(tmp: Path, out: Path, listed=None) -> None:
    if listed is None:
        listed = [rel.as_posix() for rel, st in _walk(tmp) if stat.S_ISREG(st.st_mode)]
    files = sorted(f for f in set(listed) if f not in (MANIFEST, LOCK))
    manifest = {"balancecam": __version__, "command": _CONTEXT["command"], "argv": _CONTEXT["argv"],
                "created_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                "out": str(out), "inputs": input_hashes(_CONTEXT["inputs"]),
                "references": input_hashes(r for t in _CONTEXT["inputs"] if Path(t).suffix.lower() == ".toml"
                                           for r in references(t) if r.is_file()),
                "files": files}
    (tmp / MANIFEST).write_text(json.dumps(manifest, indent=2) + "\n")


def _os_error(exc: OSError, out, label="--out") -> OutputError:
    where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
    reason = exc.strerror or exc.__class__.__name__
    return OutputError(f"{label}: {out}: cannot write{where}: {reason}")


@contextlib.contextmanager
def result_dir(out: str | Path, *, force: bool | None = None, rewrite: bool = False, label: str = "--out"):
    """Yield a fresh temporary folder next to ``out``; put it at ``out`` when the block succeeds.

    See the module docstring for the rules. On any exception the temporary
    folder is removed and ``out`` is left as it was; an ``OSError`` (full
    disk, permissions) becomes a one-line :class:`OutputError`.

    Parameters
    ----------
    out : path
    force : bool, optional
        Replace a folder that is not a balancecam result (default: the command's ``--force``).
    rewrite : bool
        Rewrite the existing folder ``out``: the temporary folder starts as a
        copy of it (links copied as links), and the new manifest lists what was
        ours before and what the block wrote.
    label : str
        How messages name ``out`` (default ``--out``; ``report`` says ``DESIGN_DIR``).
    """
    force = _CONTEXT["force"] if force is None else force
    given = out
    interrupt.uncommitted()
    out = check_out(out, force, rewrite=rewrite, label=label)
    parent = out.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        mode = 0o777 & ~_umask()
        pfd = os.open(parent, os.O_RDONLY | os.O_DIRECTORY)
    except OSError as exc:
        raise _os_error(exc, given, label) from None
    lfd = None
    tmp = None
    before = None
    try:
        with _locked(pfd):
            _clean_stale(parent, out.name)
            tmp = Path(tempfile.mkdtemp(prefix=f".{_stem(out.name)}.tmp-", dir=parent))
            lfd = _write_lock(tmp, tmp.name)
            fcntl.flock(lfd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            if rewrite:
                previous = read_manifest(out)
                if foreign_entries(out) != []:
                    ours = set()
                elif previous is not None:
                    ours = _listed(previous)
                else:
                    ours = set(_snapshot(out))
                signature = _signature(out)
                _copy_into(out, tmp)
                before = (_snapshot(tmp), ours, signature)
        os.chmod(tmp, mode)
    except BaseException as exc:
        os.close(pfd)
        if lfd is not None:
            os.close(lfd)
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        if isinstance(exc, OSError):
            raise _os_error(exc, given, label) from None
        raise
    try:
        try:
            yield tmp
            listed = None
            if before is not None:
                snap, ours, _ = before
                now = _snapshot(tmp)
                listed = {f for f in now if f in ours or snap.get(f) != now[f]}
            _write_manifest(tmp, out, listed)
            with _locked(pfd), interrupt.deferred():
                interrupt.raise_if_requested()  # a Ctrl-C a library swallowed: nothing is put in place
                _swap(pfd, tmp, out, force, None if before is None else before[2])
                interrupt.committed()
                with contextlib.suppress(OSError):
                    os.unlink(out / LOCK)  # tmp's lock came along
        except BaseException as exc:
            shutil.rmtree(tmp, ignore_errors=True)
            if isinstance(exc, OSError):
                raise _os_error(exc, given, label) from None
            raise
    finally:
        os.close(lfd)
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


def write_rows_csv(path: str | Path, rows: list, columns) -> None:
    """Write one row per dict of ``rows``, the ``columns`` in order: lists space-joined, floats as %.10g."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(columns)
        for r in rows:
            w.writerow([" ".join(r[c]) if isinstance(r[c], list) else
                        (f"{r[c]:.10g}" if isinstance(r[c], float) else r[c]) for c in columns])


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
