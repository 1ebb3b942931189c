"""Run the balancecam CLI in-process and check the contract of a failed or successful run."""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import math
import os
import re
from pathlib import Path

from balancecam.cli import main
from balancecam.output import MANIFEST, read_csv

DESIGN = Path(__file__).resolve().parents[1] / "results" / "gx120_optimal"


def design_copy(folder: Path, every: int = 10) -> Path:
    """DESIGN's design.json and every ``every``-th row of its profile.csv (1° rows) in ``folder``.

    Every 10th row (36 rows, 10° apart) reads as the same cam in 0.05 s instead of the full table's 1 s
    (the lift fit's least squares); for tests about where files go, not about the cam.
    """
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "design.json").write_bytes((DESIGN / "design.json").read_bytes())
    lines = (DESIGN / "profile.csv").read_text().splitlines()
    (folder / "profile.csv").write_text("\n".join([lines[0], *lines[1::every]]) + "\n")
    return folder


def run(argv):
    """(exit status, stdout, stderr) of ``balancecam argv``; exceptions propagate (a traceback is a failure)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main([str(a) for a in argv])
        except SystemExit as exc:  # argparse
            rc = exc.code
    return rc, out.getvalue(), err.getvalue()


def error_lines(err: str) -> list[str]:
    return [ln for ln in err.splitlines() if ": error:" in ln]


def leftovers(parent: Path, name: str) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if p.name.startswith(f".{name}."))


def check_outcome(rc, err, out_dir: Path, cmd: str):
    """exit 0/1 with a complete, finite result, or exit 2 with one error line and nothing written."""
    assert "Traceback" not in err
    assert leftovers(out_dir.parent, out_dir.name) == []
    if rc == 2:
        lines = error_lines(err)
        assert len(lines) == 1 and lines[0].startswith(f"balancecam {cmd}: error: ")
        assert err.strip().splitlines()[-1] == lines[0]
        assert not out_dir.exists()
        return False
    assert rc in (0, 1), (rc, err)
    assert (out_dir / MANIFEST).is_file()
    for f in out_dir.rglob("*.csv"):
        if f.name not in ("discrete.csv",):
            read_csv(f)  # raises on a non-finite value
    for f in out_dir.rglob("*.json"):
        json.loads(f.read_text(), parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))
    for f in out_dir.rglob("*.svg"):
        assert not re.search(r"(?i)\b(nan|inf)\b", f.read_text())
    return True


def finite(x) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)


def tree(p) -> dict:
    """{relative path: sha256, 'link -> target' or 'dir'} of everything below ``p``, links not followed."""
    p = Path(p)
    if not os.path.lexists(p):
        return {}
    if p.is_symlink():
        return {".": f"link -> {os.readlink(p)}"}
    if p.is_file():
        return {".": hashlib.sha256(p.read_bytes()).hexdigest()}
    out = {}
    for dirpath, dirnames, filenames in os.walk(p):
        for n in dirnames + filenames:
            q = Path(dirpath) / n
            rel = str(q.relative_to(p))
            if q.is_symlink():
                out[rel] = f"link -> {os.readlink(q)}"
                if n in dirnames:
                    dirnames.remove(n)
            elif q.is_dir():
                out[rel] = "dir"
            else:
                out[rel] = hashlib.sha256(q.read_bytes()).hexdigest()
    return out


def resolved_out(out) -> Path:
    """``--out`` as the output contract sees it: absolute, the folders above it resolved, its own name kept."""
    a = Path(os.path.abspath(out))
    return Path(os.path.realpath(a.parent)) / a.name
