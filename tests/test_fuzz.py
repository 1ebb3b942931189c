"""Fuzz the readers through the CLI: a one-line error with nothing written, or a valid, finite result.

CI runs a few dozen cases per target (well under a minute, no solves); a longer local run:
``BALANCECAM_FUZZ_EXAMPLES=500 python -m pytest tests/test_fuzz.py``. The last three targets
(issue 27) are about the output contract through the CLI: ``--out`` among links, results, user
folders, inputs, home and the working folder; files a problem refers to; ``report`` rewriting a
folder that holds user files and links.
"""

from __future__ import annotations

import atexit
import csv
import io
import json
import os
import shutil
import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from balancecam.output import MANIFEST

from _cli import DESIGN, check_outcome, design_copy, resolved_out, run, tree

ROOT = Path(__file__).resolve().parents[1]
N = int(os.environ.get("BALANCECAM_FUZZ_EXAMPLES", "25"))
FUZZ = settings(max_examples=N, deadline=None, derandomize=not os.environ.get("BALANCECAM_FUZZ_EXAMPLES"),
                suppress_health_check=list(HealthCheck), database=None)

numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**12, 10**12),
                    st.sampled_from([0, -1, 1e-9, 1e9, 0.5, 1000.0]))
json_values = st.one_of(numbers, st.text(max_size=8), st.none(), st.booleans(),
                        st.lists(st.integers(), max_size=3), st.dictionaries(st.text(max_size=3), st.integers(),
                                                                              max_size=2))
cells = st.one_of(numbers.map(repr), st.sampled_from(["", "nan", "inf", "-inf", "x", "1e400", " 1 ", "1,5"]),
                  st.text(max_size=6))


def _case_dir():
    return Path(tempfile.mkdtemp(prefix="bcfuzz-"))


# --- problem files -------------------------------------------------------------------------------------------------

PROBLEM_TEXT = (ROOT / "problems" / "two_stroke.toml").read_text()
PROBLEM_LINES = [ln for ln in PROBLEM_TEXT.splitlines()]
KEY_LINES = [i for i, ln in enumerate(PROBLEM_LINES) if "=" in ln and not ln.lstrip().startswith("#")]


@st.composite
def problem_files(draw):
    kind = draw(st.sampled_from(["bytes", "value", "value", "value", "truncate", "key"]))
    if kind == "bytes":
        return draw(st.binary(max_size=200))
    lines = list(PROBLEM_LINES)
    if kind == "truncate":
        return "\n".join(lines[:draw(st.integers(0, len(lines)))]).encode()
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.sampled_from(KEY_LINES))
        key = lines[i].split("=")[0].strip()
        if kind == "key":
            key = draw(st.sampled_from([key + "x", "", "1", key.upper()]))
        val = draw(st.one_of(numbers.map(lambda v: repr(v).replace("nan", "nan").replace("inf", "inf")),
                             st.sampled_from(['"x"', "[1, 2]", "true", "{a = 1}", "nan", "-inf", "1e308"])))
        lines[i] = f"{key} = {val}"
    return "\n".join(lines).encode("utf-8", "replace")


@FUZZ
@given(problem_files())
def test_fuzz_problem_files(content):
    d = _case_dir()
    try:
        p = d / "p.toml"
        p.write_bytes(content)
        out = d / "out"
        rc, _, err = run(["simulate", p, "--out", out])
        check_outcome(rc, err, out, "simulate")
    finally:
        shutil.rmtree(d, ignore_errors=True)


# --- design folders ------------------------------------------------------------------------------------------------

DESIGN_JSON = json.loads((DESIGN / "design.json").read_text())
PROFILE = (DESIGN / "profile.csv").read_text().splitlines()


@st.composite
def design_folders(draw):
    rec = json.loads(json.dumps(DESIGN_JSON))
    text = None
    kind = draw(st.sampled_from(["json", "json", "profile", "raw"]))
    if kind == "json":
        for _ in range(draw(st.integers(1, 3))):
            sec = draw(st.sampled_from(["cam", "spring", None]))
            target = rec if sec is None else rec[sec]
            key = draw(st.sampled_from(sorted(target)))
            if draw(st.booleans()):
                target[key] = draw(json_values)
            else:
                target.pop(key)
        text = json.dumps(rec)
    elif kind == "raw":
        text = draw(st.one_of(st.text(max_size=40), st.sampled_from(["[1,2]", "null", "{}", '{"cam": 1}'])))
    prof = list(PROFILE)
    if kind == "profile":
        for _ in range(draw(st.integers(1, 3))):
            i = draw(st.integers(0, len(prof) - 1))
            row = prof[i].split(",")
            j = draw(st.integers(0, len(row) - 1))
            row[j] = draw(cells)
            prof[i] = ",".join(row)
        rec.pop("variables", None)
        text = json.dumps(rec)
    return text, "\n".join(prof) + "\n"


@FUZZ
@given(design_folders(), st.sampled_from(["svg", "dxf", "csv", "spring"]))
def test_fuzz_design_folders(folder, fmt):
    text, prof = folder
    d = _case_dir()
    try:
        dd = d / "design"
        dd.mkdir()
        (dd / "design.json").write_text(text)
        (dd / "profile.csv").write_text(prof)
        out = d / "out"
        rc, _, err = run(["export", dd, "--format", fmt, "--tolerance-mm", "0.05", "--out", out])
        check_outcome(rc, err, out, "export")
    finally:
        shutil.rmtree(d, ignore_errors=True)


# --- lift tables ---------------------------------------------------------------------------------------------------

@st.composite
def lift_tables(draw):
    n = draw(st.integers(0, 40))
    header = draw(st.one_of(st.just(["cam_angle_deg", "lift_mm"]),
                            st.lists(st.sampled_from(["cam_angle_deg", "angle", "crank_angle_deg", "lift_mm",
                                                      "lift_m", "x", "\ufeffangle", ""]), min_size=0, max_size=3)))
    rows = []
    for i in range(n):
        a = 360.0 * i / max(n, 1)
        rows.append([repr(a), repr(4.0 * (i % 7) / 7)])
    for _ in range(draw(st.integers(0, 3))):
        if rows:
            i = draw(st.integers(0, len(rows) - 1))
            rows[i][draw(st.integers(0, 1))] = draw(cells)
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(header)
    w.writerows(rows)
    text = buf.getvalue()
    if draw(st.integers(0, 9)) == 0:
        return draw(st.binary(max_size=100))
    return text.encode()


@FUZZ
@given(lift_tables(), st.sampled_from([["--offset-mm", "5"], [], ["--keyway-width-mm", "0"],
                                        ["--gear-ratio", "1e-300"], ["--bore-mm", "100"]]))
def test_fuzz_lift_tables(content, extra):
    d = _case_dir()
    try:
        f = d / "lift.csv"
        f.write_bytes(content)
        out = d / "out"
        rc, _, err = run(["cam", f, "--prime-circle-mm", "30", "--roller-radius-mm", "8", "--tolerance-mm", "0.05",
                          *extra, "--out", out])
        check_outcome(rc, err, out, "cam")
    finally:
        shutil.rmtree(d, ignore_errors=True)


# --- oscilloscope records ------------------------------------------------------------------------------------------

RECORD_LINES = (ROOT / "problems" / "measured" / "gx120_vr_run01.csv").read_text().splitlines()


@st.composite
def records(draw):
    lines = list(RECORD_LINES)
    kind = draw(st.sampled_from(["head", "units", "cells", "truncate", "bytes"]))
    if kind == "bytes":
        return draw(st.binary(max_size=200))
    if kind == "head":
        lines[0] = draw(st.sampled_from(["x-axis,1", "time,ch1,ch2", "X,CH1,Start,Increment", "", "a;b;c",
                                         "Record Length,100", "t (ms),v"]))
    elif kind == "units":
        lines[1] = draw(st.sampled_from(["ms,Volt,Volt", "second,mV,Volt", "fortnight,Volt,Volt", ",,", "1,2,3",
                                         "millisecond,Volt,Volt"]))
    elif kind == "cells":
        for _ in range(draw(st.integers(1, 5))):
            i = draw(st.integers(2, len(lines) - 1))
            row = lines[i].split(",")
            row[draw(st.integers(0, len(row) - 1))] = draw(cells)
            lines[i] = ",".join(row)
    else:
        lines = lines[:draw(st.integers(0, len(lines)))]
    return ("\n".join(lines) + "\n").encode()


@settings(parent=FUZZ, max_examples=max(5, N // 3))
@given(records(), st.sampled_from([[], ["--smooth-deg", "0"], ["--grid-deg", "2"], ["--edges", "rising"]]))
def test_fuzz_records(content, extra):
    d = _case_dir()
    try:
        f = d / "rec.csv"
        f.write_bytes(content)
        out = d / "out"
        rc, _, err = run(["measure", f, "--teeth", "36", "--missing-teeth", "1", "--inertia-kg-m2", "0.01474",
                          "--no-plots", *extra, "--out", out])
        check_outcome(rc, err, out, "measure")
    finally:
        shutil.rmtree(d, ignore_errors=True)


# --- paths, links, references and rewrites through the CLI (issue 27) ----------------------------------------------
# The property over many more cases, at the level of balancecam.output, is in tests/test_output_safety.py.

def _changes(before: dict, after: dict) -> set:
    return {k for k in set(before) | set(after) if before.get(k) != after.get(k)}


def _check_no_loss(root: Path, before: dict, after: dict, out: Path, rc: int, ours: set, force: bool, protected):
    """Nothing outside ``out`` changed (but new parent folders); ``out`` only on success, and only if allowed."""
    res = resolved_out(out)

    def under(k):
        q = root / k
        return q == res or res in q.parents

    changed = _changes(before, after)
    outside = {k for k in changed if not under(k) and not (k not in before and root / k in res.parents)}
    assert not outside, outside
    if rc != 0:
        assert not {k for k in changed if k in before}, changed
        return
    assert (res / MANIFEST).is_file()
    for q in protected:
        assert not (q == res or res in q.parents), (q, res)
    lost = {k for k in before if under(k) and before[k] != after.get(k) and Path(k).name != MANIFEST}
    if lost and not force:
        assert str(res.relative_to(root)) in ours, lost


OUT_CHOICES = ("d", "dlink", "r", "r_notes", "u", "ulink", "f.txt", "d/export", "dlink/export", "new", "work",
               "home", "d/design.json", "rlink", "work/..")


@st.composite
def out_cases(draw):
    return {"design": draw(st.sampled_from(["d", "dlink"])), "out": draw(st.sampled_from(OUT_CHOICES)),
            "force": draw(st.booleans())}


_LINK_TEMPLATE = {}


def _template_dir() -> Path:
    """A folder for files made once per session (removed when the session ends)."""
    d = _case_dir()
    atexit.register(shutil.rmtree, d, True)
    return d


def _link_template() -> Path:
    """The files every --out case starts from, made once (two exports) and copied for each case."""
    if "root" not in _LINK_TEMPLATE:
        root = _template_dir()
        (root / "work").mkdir()
        (root / "home").mkdir()
        (root / "home" / "thesis.tex").write_text("years\n")
        d = design_copy(root / "d")
        for name in ("r", "r_notes"):
            rc, _, err = run(["export", d, "--format", "csv", "--out", root / name])
            assert rc == 0, err
        (root / "r_notes" / "NOTES.txt").write_text("mine\n")
        (root / "u").mkdir()
        (root / "u" / "thesis.tex").write_text("mine\n")
        (root / "f.txt").write_text("file\n")
        for link, target in (("dlink", "d"), ("ulink", "u"), ("rlink", "r")):   # relative: they copy as they are
            (root / link).symlink_to(target)
        _LINK_TEMPLATE["root"] = root
    return _LINK_TEMPLATE["root"]


@FUZZ
@given(out_cases())
def test_fuzz_out_through_links(case):
    """export DESIGN --out X [--force] for X among links, results, user folders, inputs, home and cwd."""
    root = _case_dir()
    cwd, home_env = os.getcwd(), os.environ.get("HOME")
    try:
        shutil.copytree(_link_template(), root, symlinks=True, dirs_exist_ok=True)
        d = root / "d"
        os.environ["HOME"] = str(root / "home")
        os.chdir(root / "work")
        out = root / {"home": "home"}.get(case["out"], case["out"])
        before = tree(root)
        rc, _, err = run(["export", root / case["design"], "--format", "csv", "--out", out,
                          *(["--force"] if case["force"] else [])])
        assert "Traceback" not in err and rc in (0, 2), err
        _check_no_loss(root, before, tree(root), out, rc, {"r", "d/export"}, case["force"],
                       [root / "home", root / "work", d / "design.json", d / "profile.csv"])
    finally:
        os.chdir(cwd)
        if home_env is None:
            os.environ.pop("HOME", None)
        else:
            os.environ["HOME"] = home_env
        shutil.rmtree(root, ignore_errors=True)


MEASURED = (ROOT / "problems" / "gx120_measured.toml").read_text()


@st.composite
def reference_cases(draw):
    return {"torque": draw(st.sampled_from(["m1/torque.csv", "data/t.csv", "t.csv", "sub/deep/t.csv"])),
            "problem_dir": draw(st.sampled_from([".", "p", "sub"])),
            "out": draw(st.sampled_from(["m1", "data", "sub", "sub/deep", "p", "new", "m1/x"])),
            "force": draw(st.booleans())}


@settings(parent=FUZZ, max_examples=max(5, N // 3))
@given(reference_cases())
def test_fuzz_problem_references(case):
    """simulate P.toml --out X: X never is nor holds the torque table P refers to (nor P), --force or not."""
    root = _case_dir()
    try:
        if "m1" not in _LINK_TEMPLATE:   # a measure result, made once and copied for each case
            m1 = _template_dir() / "m1"
            rc, _, err = run(["measure", ROOT / "problems" / "measured" / "gx120_vr_run01.csv", "--teeth", 36,
                              "--missing-teeth", 1, "--inertia-kg-m2", 0.01474, "--no-plots", "--out", m1])
            assert rc == 0, err
            _LINK_TEMPLATE["m1"] = m1
        shutil.copytree(_LINK_TEMPLATE["m1"], root / "m1")
        pdir = root / case["problem_dir"]
        pdir.mkdir(parents=True, exist_ok=True)
        torque = root / case["torque"]
        if not torque.exists():
            torque.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(ROOT / "problems" / "measured" / "gx120_measured_torque.csv", torque)
        rel = os.path.relpath(torque, pdir)
        problem = pdir / "pm.toml"
        problem.write_text(MEASURED.replace('torque_csv = "measured/gx120_measured_torque.csv"',
                                            f'torque_csv = "{rel}"'))
        out = root / case["out"]
        before = tree(root)
        rc, _, err = run(["simulate", problem, "--out", out, *(["--force"] if case["force"] else [])])
        assert "Traceback" not in err and rc in (0, 2), err
        _check_no_loss(root, before, tree(root), out, rc, {"m1"}, case["force"], [torque, problem])
    finally:
        shutil.rmtree(root, ignore_errors=True)


@st.composite
def report_folders(draw):
    extras = draw(st.lists(st.sampled_from(["notes", "md_link", "png_link", "dangling", "subdir", "html_file",
                                            "bad_json", "d_gt_D"]), max_size=4, unique=True))
    return extras, draw(st.booleans())


@settings(parent=FUZZ, max_examples=max(5, N // 3))
@given(report_folders())
def test_fuzz_report_in_place(case):
    """report DIR on a folder with user files, links in and out, a bad record: nothing but the report changes."""
    extras, html = case
    root = _case_dir()
    try:
        d = root / "d"
        d.mkdir()
        for f in ("design.json", "speed.png", "torque.png"):
            shutil.copy(DESIGN / f, d / f)
        (root / "outside.md").write_text("the user's\n")
        (root / "outside.png").write_bytes((DESIGN / "cam.png").read_bytes())
        if "notes" in extras:
            (d / "NOTES.txt").write_text("notes\n")
        if "md_link" in extras:
            (d / "report.md").symlink_to(root / "outside.md")
        if "png_link" in extras:
            (d / "cam.png").symlink_to(root / "outside.png")
        if "dangling" in extras:
            (d / "gone.csv").symlink_to(root / "nowhere")
        if "subdir" in extras:
            (d / "mine").mkdir()
            (d / "mine" / "x.txt").write_text("x\n")
        if "html_file" in extras:
            (d / "report.html").write_text("<p>an old report</p>\n")
        rec = json.loads((d / "design.json").read_text())
        if "bad_json" in extras:
            rec = {}
        elif "d_gt_D" in extras:
            rec["spring"]["wire_diameter_m"] = 2 * rec["spring"]["mean_diameter_m"]
        (d / "design.json").write_text(json.dumps(rec))
        before = tree(root)
        rc, _, err = run(["report", d, *([] if html else ["--no-html"])])
        assert "Traceback" not in err and rc in (0, 2), err
        after = tree(root)
        changed = _changes(before, after)
        if rc == 2:
            assert changed == set(), changed
            return
        written = {"d/report.md", "d/report.html", "d/spring_range.png", f"d/{MANIFEST}"}
        assert changed <= written, changed - written
    finally:
        shutil.rmtree(root, ignore_errors=True)
