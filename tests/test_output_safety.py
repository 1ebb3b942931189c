"""Issue 27, "never lose a user's file, round two": every probe that failed is a test here, by topic.

Each test is a reproduction from the issue (inputs through links, files a problem
refers to, user files inside result folders, stale-folder names, --force,
Ctrl-C, report rewrites, unit slips, tracebacks, smaller defects) and checks
that nothing of the user's is lost and the run ends in one line or a correct
result. The property-based version over paths, links, references and
interrupts is ``test_fuzz_paths_links_references_signals`` at the end
(``BALANCECAM_SAFETY_EXAMPLES=2000`` for the long run).
"""

from __future__ import annotations

import contextlib
import csv
import errno
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from balancecam import output
from balancecam.output import MANIFEST, result_dir

from _cli import DESIGN, design_copy, error_lines, leftovers, run, tree
from _coarse import VERY_COARSE, coarse_optimal_text

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "problems"
TWO_STROKE = PROBLEMS / "two_stroke.toml"
RECORD = PROBLEMS / "measured" / "gx120_vr_run01.csv"
MEASURE = ["--teeth", 36, "--missing-teeth", 1, "--inertia-kg-m2", 0.01474, "--no-plots"]


# --- helpers ---------------------------------------------------------------------------------------------------

@pytest.fixture
def design(tmp_path):
    return design_copy(tmp_path / "design")


def refused(argv, key, cmd=None):
    """Run and expect exit 2 with one error line containing ``key``."""
    rc, _, err = run(argv)
    lines = error_lines(err)
    assert rc == 2 and len(lines) == 1 and "Traceback" not in err, (rc, err)
    assert key in lines[0], lines[0]
    assert lines[0].startswith(f"balancecam {cmd or argv[0]}: error: "), lines[0]
    return lines[0]


def a_result(folder: Path, name="a.txt", text="old\n") -> Path:
    """A balancecam result folder (with its manifest) holding one file."""
    with result_dir(folder) as tmp:
        (tmp / name).write_text(text)
    return folder


def lift_table(path: Path, header="lift_mm", scale=1.0, n=72):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["cam_angle_deg", header])
        for i in range(n):
            w.writerow([360.0 * i / n, scale * 3.0 * (1 - math.cos(math.radians(360.0 * i / n)))])
    return path


def measured_problem(folder: Path, torque_csv: str) -> Path:
    """gx120_measured.toml in ``folder`` reading the torque from ``torque_csv`` (relative to it)."""
    text = (PROBLEMS / "gx120_measured.toml").read_text()
    text = text.replace('torque_csv = "measured/gx120_measured_torque.csv"', f'torque_csv = "{torque_csv}"')
    p = folder / "pm.toml"
    p.write_text(text)
    return p


# --- 1. inputs by identity ------------------------------------------------------------------------------------

def _design_result(folder: Path) -> Path:
    """A design folder as solve writes it: design.json, profile.csv and cam.dxf, listed in its manifest."""
    with result_dir(folder) as tmp:
        design_copy(tmp)
        shutil.copy(DESIGN / "cam.dxf", tmp / "cam.dxf")
    return folder


def test_evaluate_through_a_symlinked_design_keeps_the_design(tmp_path):
    # ln -s d dlink; balancecam evaluate dlink P.toml --out d  (deleted d/design.json, profile.csv, cam.dxf)
    d = _design_result(tmp_path / "d")
    (tmp_path / "dlink").symlink_to(d)
    before = tree(d)
    refused(["evaluate", tmp_path / "dlink", PROBLEMS / "gx120_optimal.toml", "--speeds", "1500", "--out", d],
            "is the input")
    assert tree(d) == before


def test_cam_of_a_symlinked_table_keeps_its_folder(tmp_path):
    # cam dlink/profile.csv ... --out d  (d held the table)
    d = _design_result(tmp_path / "d")
    (tmp_path / "dlink").symlink_to(d)
    before = tree(d)
    for force in ([], ["--force"]):
        refused(["cam", tmp_path / "dlink" / "profile.csv", "--prime-circle-mm", 45, "--roller-radius-mm", 8,
                 "--out", d, *force], "holds the input")
    assert tree(d) == before


def test_a_folder_inside_an_input_folder(tmp_path):
    # "nothing held by an input": a folder of the user's inside an input folder, even with --force;
    # a result of ours there (export's default DESIGN_DIR/export) is replaced as any result
    d = _design_result(tmp_path / "d")
    (d / "mine").mkdir()
    (d / "mine" / "x.csv").write_text("x\n")
    before = tree(d)
    refused(["export", d, "--out", d / "mine", "--force"], "inside the input folder")
    assert tree(d) == before
    for _ in range(2):
        rc, _, err = run(["export", d, "--format", "dxf"])
        assert rc == 0 and (d / "export" / "cam.dxf").is_file(), err


def test_a_file_the_problem_reads_is_never_replaced(tmp_path):
    # torque_csv = "m1/torque.csv"; simulate pm.toml --out m1 (deleted the measured torque)
    m1 = tmp_path / "m1"
    rc, _, err = run(["measure", RECORD, *MEASURE, "--out", m1])
    assert rc == 0, err
    p = measured_problem(tmp_path, "m1/torque.csv")
    before = tree(m1)
    for force in ([], ["--force"]):
        refused(["simulate", p, "--out", m1, *force], "holds the input")
    assert tree(m1) == before


def test_force_never_replaces_an_input_through_a_link(tmp_path):
    # simulate pinlink/p.toml --out pin --force (deleted p.toml)
    pin = tmp_path / "pin"
    pin.mkdir()
    shutil.copy(TWO_STROKE, pin / "p.toml")
    (tmp_path / "pinlink").symlink_to(pin)
    before = tree(pin)
    refused(["simulate", tmp_path / "pinlink" / "p.toml", "--out", pin, "--force"], "holds the input")
    assert tree(pin) == before


def test_force_never_replaces_the_measured_data_a_problem_reads(tmp_path):
    # simulate mp/gx120_measured.toml --out mp/measured --force (deleted the measured data)
    mp = tmp_path / "mp"
    shutil.copytree(PROBLEMS / "measured", mp / "measured")
    shutil.copy(PROBLEMS / "gx120_measured.toml", mp / "gx120_measured.toml")
    before = tree(mp)
    refused(["simulate", mp / "gx120_measured.toml", "--out", mp / "measured", "--force"], "holds the input")
    assert tree(mp) == before


def test_inputs_compared_by_inode_too(tmp_path, monkeypatch):
    # a bind mount or any alias the paths do not show: the (device, inode) of the folder above an input
    d = a_result(tmp_path / "d")
    (d / "in.csv").write_text("x\n")
    other = tmp_path / "alias"
    other.mkdir()
    real_stat, real_lstat = os.stat, os.lstat

    def aliased(real):   # "alias" is the same folder as "d", as a bind mount makes it
        return lambda p, *a, **k: real(d if Path(p) == other else p, *a, **k)

    monkeypatch.setattr(output.os, "stat", aliased(real_stat))
    monkeypatch.setattr(output.os, "lstat", aliased(real_lstat))
    output.configure(inputs=[d / "in.csv"])
    try:
        with pytest.raises(output.OutputError, match="input"):
            output.check_out(other, force=True)
    finally:
        output.configure()


def test_home_folder_is_never_replaced(tmp_path, monkeypatch, design):
    # --out ~ --force wiped a home folder
    home = tmp_path / "users" / "me"
    home.mkdir(parents=True)
    (home / "thesis.tex").write_text("years of work\n")
    monkeypatch.setenv("HOME", str(home))
    before = tree(home)
    refused(["export", design, "--out", home, "--force"], "home folder")           # what the shell makes of ~
    refused(["export", design, "--out", home.parent, "--force"], "home folder")    # one that holds it
    assert tree(home) == before


def test_top_level_folder_is_never_replaced_by_force():
    top = next((p for p in ("/usr", "/opt", "/etc", "/var") if os.path.isdir(p) and not output.is_result_folder(p)),
               None)
    if top is None:
        pytest.skip("needs a top-level folder that is not a result")
    with pytest.raises(output.OutputError, match="top-level"):
        output.check_out(top, force=True)    # checked only: nothing is written


# --- 2. ours means listed -------------------------------------------------------------------------------------

def test_user_notes_in_a_result_folder_are_kept(design, tmp_path):
    # add NOTES.txt to a folder with a manifest and re-run into it: the notes were gone
    out = tmp_path / "out"
    rc, _, err = run(["export", design, "--format", "csv", "--out", out])
    assert rc == 0, err
    (out / "NOTES.txt").write_text("measured on the bench\n")
    before = tree(out)
    line = refused(["export", design, "--format", "csv", "--out", out], "NOTES.txt")
    assert "not a balancecam result folder" in line
    assert tree(out) == before
    rc, _, err = run(["export", design, "--format", "csv", "--out", out, "--force"])   # --force takes the loss
    assert rc == 0 and not (out / "NOTES.txt").exists(), err


def test_a_listed_file_replaced_by_a_link_is_not_ours(tmp_path):
    out = a_result(tmp_path / "out")
    (out / "a.txt").unlink()
    (out / "a.txt").symlink_to(tmp_path)
    assert not output.is_result_folder(out)


def test_a_folder_of_photos_is_not_an_old_result(design, tmp_path):
    # speed.csv + photo_of_engine.png passed as a pre-manifest result ("every *.png counts as ours")
    d = tmp_path / "photos"
    d.mkdir()
    (d / "speed.csv").write_text("crank_angle_deg,omega_rad_s\n0,1\n")
    (d / "photo_of_engine.png").write_bytes(b"\x89PNG user photo")
    before = tree(d)
    refused(["export", design, "--out", d], "photo_of_engine.png")
    assert tree(d) == before


def test_legacy_folders_need_exact_names_and_a_full_set(tmp_path):
    old = tmp_path / "old"
    old.mkdir()
    for n in ("design.json", "profile.csv", "velocity.csv", "speed.png", "report.md"):
        (old / n).write_text("x")
    assert output.is_result_folder(old)                 # a solve folder from before the manifest
    (old / "speed_2.png").write_text("x")
    assert not output.is_result_folder(old)             # a name balancecam never writes
    lone = tmp_path / "lone"
    lone.mkdir()
    (lone / "speed.csv").write_text("x")
    assert not output.is_result_folder(lone)            # one file of a measure folder is not a measure folder


def test_stale_looking_user_folders_are_not_cleaned(tmp_path):
    # .sim1.old-backup or .sim1.tmp-mine were removed by any run with --out sim1
    for name in (".sim1.old-backup", ".sim1.tmp-mine"):
        (tmp_path / name).mkdir()
        (tmp_path / name / "keep.txt").write_text("mine\n")
    before = {n: tree(tmp_path / n) for n in (".sim1.old-backup", ".sim1.tmp-mine")}
    # even a copy of a real temporary folder, lock file and all, is not ours (its inode differs)
    with result_dir(tmp_path / "sim1") as t:
        shutil.copytree(t, tmp_path / ".sim1.tmp-copy")
        (t / "x").write_text("1")
    before[".sim1.tmp-copy"] = tree(tmp_path / ".sim1.tmp-copy")
    a_result(tmp_path / "sim1")
    assert {n: tree(tmp_path / n) for n in before} == before
    assert all(before.values())


def test_a_moved_away_result_with_a_temporary_name_is_not_cleaned(tmp_path):
    # mv sim1 .sim1.tmp-old: same inode, but the lock (if any) names another folder
    a_result(tmp_path / "sim1")
    os.rename(tmp_path / "sim1", tmp_path / ".sim1.tmp-old")
    before = tree(tmp_path / ".sim1.tmp-old")
    a_result(tmp_path / "sim1")
    assert tree(tmp_path / ".sim1.tmp-old") == before


# --- 3. Ctrl-C means stop -------------------------------------------------------------------------------------

def _popen(argv, **kw):
    return subprocess.Popen([sys.executable, "-m", "balancecam", *map(str, argv)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)


def _wait_for(proc, needle, timeout=300):
    """Read stderr until a line holds ``needle``; returns the lines read."""
    lines, t0 = [], time.time()
    while time.time() - t0 < timeout:
        line = proc.stderr.readline()
        if not line:
            break
        lines.append(line)
        if needle in line:
            return lines
    raise AssertionError(f"{needle!r} never printed: {''.join(lines)[-2000:]}")


@pytest.fixture(scope="module")
def very_coarse(tmp_path_factory):
    p = tmp_path_factory.mktemp("vc") / "vc.toml"
    p.write_text(coarse_optimal_text(VERY_COARSE))
    return p


@pytest.mark.parametrize("stage", ["iteration", "discrete"])
def test_sigint_during_solve_exits_130_and_leaves_out(very_coarse, tmp_path, stage):
    # CasADi turned SIGINT into a KeyboardInterruptException warning; the solve went on and replaced --out
    out = a_result(tmp_path / "out")
    before = tree(out)
    p = _popen(["solve", very_coarse, "--out", out])
    try:
        _wait_for(p, stage)      # inside IPOPT's iterations / the spring search's first candidate
        time.sleep(0.3)
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 130, err[-2000:]
    assert "Traceback" not in err and err.strip().splitlines()[-1] == "balancecam solve: interrupted"
    assert tree(out) == before and leftovers(tmp_path, "out") == []


def test_sigint_stops_pareto_workers_without_tracebacks(very_coarse, tmp_path):
    # SIGINT waited for the workers, which then printed tracebacks
    out = tmp_path / "front"
    p = _popen(["pareto", very_coarse, "--points", 3, "--workers", 2, "--compare", "none", "--designs", "none",
                "--out", out], start_new_session=True)
    try:
        _wait_for(p, "running")
        time.sleep(1.0)
        t0 = time.time()
        os.killpg(p.pid, signal.SIGINT)   # as a terminal's Ctrl-C: the whole process group
        _, err = p.communicate(timeout=60)
        waited = time.time() - t0
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    assert p.returncode == 130 and "Traceback" not in err, err[-2000:]
    assert waited < 30
    for _ in range(60):                        # no worker left behind (a killed one is a zombie until reaped)
        try:
            os.killpg(p.pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.5)
    else:
        pytest.fail("a worker outlived the interrupted run")
    assert not out.exists() and leftovers(tmp_path, "front") == []


def test_the_handler_is_in_place_before_numpy_loads():
    # a Ctrl-C in the first 0.6 s of a run (numpy loading with the command line) printed a traceback:
    # the entry point (the console script's and python -m's) installs the handler before it imports the CLI
    import tomllib

    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert scripts["balancecam"] == "balancecam.__main__:main"
    code = ("import signal, sys\nseen = []\nclass Probe:\n    def find_spec(self, name, path=None, target=None):\n"
            "        if name == 'numpy' and not seen:\n            seen.append(signal.getsignal(signal.SIGINT))\n"
            "sys.meta_path.insert(0, Probe())\nimport balancecam.__main__\nfrom balancecam import interrupt\n"
            "sys.exit(0 if seen == [interrupt._handler] else 1)\n")
    assert subprocess.run([sys.executable, "-c", code], timeout=60).returncode == 0


def test_an_interrupt_in_string_code_is_raised_after_it(tmp_path):
    # a Ctrl-C inside exec("...") (scipy and numpy.f2py run such code while they load): CPython marked the
    # KeyboardInterrupt leaving it as unhandled, and `python -m balancecam`, having returned 130, died by
    # SIGINT (-2) at exit
    script = tmp_path / "s.py"
    script.write_text("import os, signal\nfrom balancecam import interrupt\ninterrupt.install()\ng = {}\n"
                      "try:\n    exec('import os, signal\\nos.kill(os.getpid(), signal.SIGINT)\\nran = 1', g)\n"
                      "    len('the first call after it')\n"
                      "except KeyboardInterrupt:\n    print('caught', g.get('ran'))\n")   # and ends: exit 0
    p = subprocess.run([sys.executable, script], capture_output=True, text=True, timeout=60)
    assert (p.returncode, p.stdout) == (0, "caught 1\n"), (p.returncode, p.stdout, p.stderr[-1000:])


def test_an_interrupt_in_a_finalizer_is_raised_after_it():
    # a Ctrl-C in a __del__ or a weakref callback (importlib's module locks: any import): Python printed
    # "Exception ignored in" and the run went on
    from balancecam import interrupt

    class Finalized:
        def __del__(self):
            os.kill(os.getpid(), signal.SIGINT)

    interrupt.install()
    try:
        with pytest.raises(KeyboardInterrupt):
            Finalized()                      # finalized at once: the handler raises inside __del__
            len("the first call after it")
    finally:
        interrupt.uninstall()


def test_an_interrupt_a_library_turned_into_its_own_error(tmp_path, monkeypatch):
    # a Ctrl-C while scipy loads a pybind11 module: "ImportError: initialization failed", a traceback, exit 1
    from balancecam import interrupt
    from balancecam.commands import simulate

    def interrupted_import(args):
        interrupt._STATE["requested"] = True   # what the handler records before the library's error replaces it
        raise ImportError("initialization failed")

    monkeypatch.setattr(simulate, "run", interrupted_import)
    rc, _, err = run(["simulate", TWO_STROKE, "--out", tmp_path / "o"])
    assert rc == 130 and "Traceback" not in err and err.strip().splitlines()[-1] == "balancecam simulate: interrupted"
    assert not (tmp_path / "o").exists()


def test_an_interrupt_a_library_swallowed_stops_the_swap(tmp_path):
    from balancecam import interrupt

    out = a_result(tmp_path / "out")
    before = tree(out)
    interrupt.install()
    try:
        interrupt._STATE["requested"] = True   # what the handler records before CasADi swallows the exception
        with pytest.raises(KeyboardInterrupt):
            with result_dir(out) as t:
                (t / "b.txt").write_text("new")
    finally:
        interrupt.uninstall()
    assert tree(out) == before and leftovers(tmp_path, "out") == []


# --- 4. report is atomic --------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def seed_folder(tmp_path_factory):
    # the shipped result of `design-seed problems/gx120_seed_design.toml` (its 376 KB report.html is the
    # issue's), copied: running design-seed here costs seconds of cut files and plots
    out = tmp_path_factory.mktemp("seed") / "seed"
    shutil.copytree(ROOT / "results" / "gx120_seed_design", out, symlinks=True)
    assert output.is_result_folder(out)
    return out


@pytest.fixture
def seed(seed_folder, tmp_path):
    d = tmp_path / "seed"
    shutil.copytree(seed_folder, d, symlinks=True)
    return d


def test_report_on_a_full_disk_leaves_the_old_report(seed, monkeypatch):
    # report.html was left cut off at 57 KB
    before = tree(seed)
    real = Path.write_text

    def full(self, data, *a, **k):
        if self.name == "report.html":
            with open(self, "w") as fh:
                fh.write(data[:57_000])
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(self))
        return real(self, data, *a, **k)

    monkeypatch.setattr(Path, "write_text", full)
    line = refused(["report", seed], "No space left on device")
    assert "DESIGN_DIR" in line
    assert tree(seed) == before and leftovers(seed.parent, "seed") == []


def test_report_does_not_follow_a_link_out_of_the_folder(seed, tmp_path):
    outside = tmp_path / "elsewhere.md"
    outside.write_text("the user's own notes\n")
    (seed / "report.md").unlink()
    (seed / "report.md").symlink_to(outside)
    photo = tmp_path / "private.png"
    photo.write_bytes((seed / "speed.png").read_bytes())
    (seed / "speed.png").unlink()
    (seed / "speed.png").symlink_to(photo)
    rc, _, err = run(["report", seed])
    assert rc == 0, err
    assert outside.read_text() == "the user's own notes\n"
    assert (seed / "report.md").is_file() and not (seed / "report.md").is_symlink()
    assert (seed / "speed.png").is_symlink()                            # the user's link kept as it was
    assert "speed.png" not in (seed / "report.html").read_text()        # and not read through


def test_report_refuses_a_design_json_link_out_of_the_folder(seed, tmp_path):
    shutil.move(seed / "design.json", tmp_path / "real.json")
    (seed / "design.json").symlink_to(tmp_path / "real.json")
    before = tree(seed)
    refused(["report", seed], "link out of the folder")
    assert tree(seed) == before


def test_report_rewrites_a_pareto_folder_as_one_unit(seed, tmp_path):
    # points 01 and 04 were rewritten before the report failed at 09
    front = tmp_path / "front"
    front.mkdir()
    (front / "pareto.csv").write_text("index\n1\n")
    for i in (1, 4, 9):
        shutil.copytree(seed, front / "points" / f"{i:02d}")
    for i in (1, 4):   # records edited since their reports: a rewrite would change the reports
        rec = json.loads((front / "points" / f"{i:02d}" / "design.json").read_text())
        rec["problem"] = f"point {i}"
        (front / "points" / f"{i:02d}" / "design.json").write_text(json.dumps(rec))
    rec = json.loads((front / "points" / "09" / "design.json").read_text())
    rec["constraints"] = {"pressure_angle": 5}          # valid JSON, a record no report can be made of
    (front / "points" / "09" / "design.json").write_text(json.dumps(rec))
    before = tree(front)
    refused(["report", front], "design record")
    assert tree(front) == before and leftovers(tmp_path, "front") == []


def test_report_refuses_an_empty_design_json(seed):
    # design.json = {} replaced a 376 KB report with a blank FAIL page, exit 0
    (seed / "design.json").write_text("{}")
    before = tree(seed)
    refused(["report", seed], "status")
    assert tree(seed) == before


def test_report_refuses_a_wire_thicker_than_the_coil(seed):
    # d > D gave a report whose spring-index checks said OK
    rec = json.loads((seed / "design.json").read_text())
    rec["spring"]["wire_diameter_m"] = rec["spring"]["mean_diameter_m"] * 1.5
    (seed / "design.json").write_text(json.dumps(rec))
    before = tree(seed)
    refused(["report", seed], "wire_diameter_m")
    assert tree(seed) == before


def test_report_keeps_user_files_and_does_not_adopt_them(seed):
    (seed / "NOTES.txt").write_text("bench notes\n")
    rc, _, err = run(["report", seed])
    assert rc == 0, err
    assert (seed / "NOTES.txt").read_text() == "bench notes\n"
    assert "NOTES.txt" not in json.loads((seed / MANIFEST).read_text())["files"]
    assert not output.is_result_folder(seed)            # so the next solve into it refuses


# --- 5. plausibility both ways --------------------------------------------------------------------------------

def test_metres_under_a_lift_mm_header(tmp_path):
    # a 10 um cam marked PASS with a DXF
    t = lift_table(tmp_path / "lift.csv", "lift_mm", scale=1e-3)
    refused(["cam", t, "--prime-circle-mm", 30, "--roller-radius-mm", 8, "--out", tmp_path / "o"], "lift_m")
    assert not (tmp_path / "o").exists()


def test_a_micrometre_scaled_profile_is_not_exported(design, tmp_path):
    lines = (design / "profile.csv").read_text().splitlines()
    head = lines[0].split(",")
    j = head.index("lift_m")
    rows = []
    for ln in lines[1:]:
        c = ln.split(",")
        c[j] = repr(float(c[j]) * 1e-3)
        rows.append(",".join(c))
    (design / "profile.csv").write_text("\n".join([lines[0], *rows]) + "\n")
    rec = json.loads((design / "design.json").read_text())
    rec.pop("variables", None)
    (design / "design.json").write_text(json.dumps(rec))
    refused(["export", design, "--out", tmp_path / "o"], "lift")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("opt,value", [("--prime-circle-mm", 0.03), ("--roller-radius-mm", 0.008),
                                       ("--base-circle-mm", 0.022)])
def test_radii_given_in_metres(tmp_path, opt, value):
    t = lift_table(tmp_path / "lift.csv")
    size = [] if opt in ("--prime-circle-mm", "--base-circle-mm") else ["--prime-circle-mm", 30]
    roller = [] if opt == "--roller-radius-mm" else ["--roller-radius-mm", 8]
    refused(["cam", t, *size, *roller, opt, value, "--out", tmp_path / "o"], opt)


def test_design_json_radius_in_the_wrong_unit(design, tmp_path):
    rec = json.loads((design / "design.json").read_text())
    rec["cam"]["roller_radius_m"] = 8e-6           # 8 mm written in mm/1000 twice
    (design / "design.json").write_text(json.dumps(rec))
    refused(["export", design, "--out", tmp_path / "o"], "cam.roller_radius_m")


def _records(folder: Path, rate_hz: float, runs=2):
    """Synthetic VR records of the GX120 model speed at ``rate_hz`` (the shipped example's settings)."""
    from balancecam.output import read_csv
    from balancecam.signals import Acquisition, Wheel, synthetic_record, tabulated_speed, write_scope_csv

    m = read_csv(PROBLEMS / "measured" / "gx120_model_speed.csv")
    rng = np.random.default_rng(1)
    wheel = Wheel.random(36, 1, 60.0, 0.012, rng=rng)
    speed = tabulated_speed(m["crank_angle_deg"], m["omega_rad_s"], 720.0)
    files = []
    for i in range(runs):
        r = synthetic_record(speed, wheel, Acquisition(sample_rate_hz=rate_hz), start_angle_deg=100.0 * i,
                             reference_angle_deg=690.0, rng=rng)
        f = folder / f"run{i}.csv"
        write_scope_csv(f, r["time_s"], {"ch1": r["ch1"], "ch2": r["ch2"]}, fmt="keysight", digits=5)
        files.append(f)
    return files


def test_measure_refuses_a_sample_rate_below_the_tooth_spacing(tmp_path):
    # 2.5 kSa/s gave a torque std of 17.9 N m against a true 7.3, no warning
    files = _records(tmp_path, 2500.0)
    refused(["measure", *files, *MEASURE, "--reference-channel", "ch2", "--out", tmp_path / "o"],
            "samples per tooth")
    assert not (tmp_path / "o").exists()


def test_measure_warns_on_a_low_sample_rate(tmp_path):
    files = _records(tmp_path, 5000.0)
    rc, _, err = run(["measure", *files, *MEASURE, "--reference-channel", "ch2", "--out", tmp_path / "o"])
    assert rc == 0 and "warning" in err and "samples per tooth" in err, err


@pytest.mark.parametrize("name", ["../../escape", "ABSOLUTE", "..", "a/b"])
def test_a_problem_name_stays_inside_results(tmp_path, monkeypatch, name):
    # name = "../../escape" or an absolute path wrote outside results/
    work = tmp_path / "a" / "b"
    work.mkdir(parents=True)
    monkeypatch.chdir(work)
    name = str(tmp_path / "abs-escape") if name == "ABSOLUTE" else name
    p = work / "p.toml"
    p.write_text(f'name = "{name}"\n' + TWO_STROKE.read_text().split("\n", 1)[1].replace('name = "two_stroke"', ""))
    refused(["simulate", p], "name")
    assert sorted(os.listdir(tmp_path)) == ["a"] and sorted(os.listdir(work)) == ["p.toml"]


# --- 6. tracebacks become one line ----------------------------------------------------------------------------

@pytest.mark.parametrize("old,new,key", [
    ("stroke_m = 0.0435", "stroke_m = 1e-9", "stroke_m"),
    ("heating_value_J_kg = 44.0e6", "heating_value_J_kg = 44e8", "heating_value_J_kg"),
    ("intake_pressure_Pa = 30000.0", "intake_pressure_Pa = 1e-6", "intake_pressure_Pa"),
    ("wall_temperature_K = 350.0", "wall_temperature_K = 1e6", "wall_temperature_K")])
def test_non_physical_gas_states_name_their_key(tmp_path, old, new, key):
    # a complex-number TypeError in thermo.single_zone_cycle
    text = (PROBLEMS / "gx120_idle.toml").read_text()
    assert old in text
    p = tmp_path / "p.toml"
    p.write_text(text.replace(old, new))
    refused(["simulate", p, "--out", tmp_path / "o"], f"{key}:")


def test_no_trapped_gas_is_named_not_divided_by(tmp_path):
    # manifold pressures of 5e-324 Pa trap a mass that underflows to 0 kg: a ZeroDivisionError in the
    # wall-heat step before the state check, which simulate turned into a line naming no key
    text = (PROBLEMS / "gx120_idle.toml").read_text()
    for old in ("intake_pressure_Pa = 30000.0", "exhaust_pressure_Pa = 101325.0"):
        assert old in text
        text = text.replace(old, old.split("=")[0] + "= 5e-324")
    p = tmp_path / "p.toml"
    p.write_text(text)
    line = refused(["simulate", p, "--out", tmp_path / "o"], "intake_pressure_Pa:")
    assert "no gas is trapped" in line and "division" not in line


def test_deeply_nested_arrays(tmp_path, design):
    # a RecursionError from 5000 nested arrays
    p = tmp_path / "p.toml"
    p.write_text("a = " + "[" * 5000 + "]" * 5000 + "\n")
    refused(["simulate", p, "--out", tmp_path / "o"], "nested")
    (design / "design.json").write_text("[" * 100_000 + "]" * 100_000)
    refused(["export", design, "--out", tmp_path / "o"], "design.json")


def test_measure_one_column_file(tmp_path):
    # StopIteration on a one-column file
    f = tmp_path / "one.csv"
    f.write_text("x-axis\nsecond\n" + "".join(f"{i * 2e-5}\n" for i in range(500)))
    refused(["measure", f, *MEASURE, "--out", tmp_path / "o"], "one column")


@pytest.mark.parametrize("d,D", [("1e300", "1e301"), ("1e-300", "1e-299")])
def test_spring_overflow_and_zero_division(d, D):
    # OverflowError and ZeroDivisionError at 1e300 / 1e-300
    refused(["spring", "--wire-diameter-mm", d, "--mean-diameter-mm", D, "--active-coils", 5,
             "--free-length-mm", 50, "--min-force-n", 1, "--max-force-n", 10], "--wire-diameter-mm")


# --- 7. smaller defects ---------------------------------------------------------------------------------------

def test_the_swap_is_one_exchange_here(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    (a / "x").write_text("a")
    (b / "x").write_text("b")
    fd = os.open(tmp_path, os.O_RDONLY | os.O_DIRECTORY)
    try:
        if not output.rename2(fd, "a", "b", output.RENAME_EXCHANGE):
            pytest.skip("no renameat2(RENAME_EXCHANGE) on this system")
    finally:
        os.close(fd)
    assert (a / "x").read_text() == "b" and (b / "x").read_text() == "a"


_KILL_BETWEEN_RENAMES = r"""
import os, signal, sys
from balancecam import output
output._renameat2 = None             # a system without renameat2: the two-rename fallback
real = os.rename
def rename(src, dst, *a, **k):
    real(src, dst, *a, **k)
    if str(dst).endswith("/x"):      # the old folder parked: die before the new one is in
        os.kill(os.getpid(), signal.SIGKILL)
output.os.rename = rename
with output.result_dir(sys.argv[1]) as t:
    (t / "a.txt").write_text("new\n")
"""


def test_a_kill_between_the_two_renames_is_undone(tmp_path):
    # a kill between the two renames of the swap lost the old result
    out = a_result(tmp_path / "out")
    before = tree(out)
    p = subprocess.run([sys.executable, "-c", _KILL_BETWEEN_RENAMES, str(out)], capture_output=True)
    assert p.returncode == -signal.SIGKILL
    assert not out.exists()                       # the window the fallback has
    with pytest.raises(RuntimeError):
        with result_dir(out):                     # the next run puts it back first, whatever it does then
            raise RuntimeError("the next run fails")
    assert tree(out) == before and leftovers(tmp_path, "out") == []


def test_fallback_swap_without_renameat2(tmp_path, monkeypatch):
    monkeypatch.setattr(output, "_renameat2", None)
    out = a_result(tmp_path / "out")
    with result_dir(out) as t:
        (t / "b.txt").write_text("b")
    assert sorted(os.listdir(out)) == [MANIFEST, "b.txt"] and leftovers(tmp_path, "out") == []


def test_a_kill_after_the_exchange_is_cleaned(tmp_path):
    # killed after the exchange, before the old folder is removed: the old one is proven ours and removed
    out = a_result(tmp_path / "out")
    code = ("import os, signal, sys\nfrom balancecam import output\nreal = output._remove\n"
            "output._remove = lambda p: os.kill(os.getpid(), signal.SIGKILL)\n"
            "with output.result_dir(sys.argv[1]) as t:\n    (t / 'b.txt').write_text('new')\n")
    p = subprocess.run([sys.executable, "-c", code, str(out)], capture_output=True)
    if p.returncode != -signal.SIGKILL:
        pytest.skip("no renameat2(RENAME_EXCHANGE) on this system")
    assert (out / "b.txt").read_text() == "new" and len(leftovers(tmp_path, "out")) == 1
    a_result(out)
    assert leftovers(tmp_path, "out") == []


def test_empty_out_is_refused(design, tmp_path, monkeypatch):
    # --out '' silently wrote to the default
    monkeypatch.chdir(tmp_path)
    refused(["export", design, "--out", ""], "--out")
    refused(["simulate", TWO_STROKE, "--out", " "], "--out")
    assert sorted(os.listdir(tmp_path)) == ["design"]


def test_a_255_byte_name_works(tmp_path):
    # a valid 250-character name was refused: the temporary name grew past 255 characters
    out = tmp_path / ("n" * 250)
    with result_dir(out) as t:
        (t / "a").write_text("1")
    with result_dir(out) as t:
        (t / "b").write_text("2")
    assert sorted(os.listdir(out)) == [MANIFEST, "b"]
    assert sorted(os.listdir(tmp_path)) == ["n" * 250]
    with pytest.raises(output.OutputError, match="255"):
        output.check_out(tmp_path / ("n" * 256))


def test_pareto_points_and_workers_are_bounded(tmp_path):
    # pareto --points 100000 was accepted
    for opt, v in (("--points", 100000), ("--points", 1), ("--workers", 100000), ("--workers", 0)):
        line = refused(["pareto", PROBLEMS / "gx120_optimal.toml", opt, v, "--out", tmp_path / "o"], opt)
        assert line.startswith(f"balancecam pareto: error: {opt}"), line
    assert not (tmp_path / "o").exists()


def test_a_lift_band_too_wide_to_build(tmp_path):
    # max_harmonic = 0 with 2048 nodes: no progress for minutes at 1.1 GB
    text = (PROBLEMS / "gx120_optimal.toml").read_text()
    text = text.replace("\nnodes = 96 ", "\nnodes = 2048 ").replace("\nmax_harmonic = 4 ", "\nmax_harmonic = 0 ")
    p = tmp_path / "p.toml"
    p.write_text(text)
    t0 = time.time()
    proc = subprocess.run([sys.executable, "-m", "balancecam", "solve", str(p), "--out", str(tmp_path / "o")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "design.lift.nodes" in proc.stderr and time.time() - t0 < 120, proc.stderr


def test_spring_needs_a_whole_coil():
    # spring --active-coils 1e-9 passed
    refused(["spring", "--wire-diameter-mm", 2, "--mean-diameter-mm", 20, "--active-coils", "1e-9",
             "--free-length-mm", 50, "--min-force-n", 1, "--max-force-n", 10], "--active-coils")


def test_cam_roller_larger_than_the_prime_circle(tmp_path):
    # cam --prime-circle-mm 5 --roller-radius-mm 8 reported "undercut: False" (a 30 mm lift: the pitch curve's
    # curvature stays below 1/8 mm, but at the lowest lift the roller covers the cam centre)
    t = lift_table(tmp_path / "lift.csv", scale=5.0)
    out = tmp_path / "o"
    rc, stdout, err = run(["cam", t, "--prime-circle-mm", 5, "--roller-radius-mm", 8, "--out", out])
    assert rc == 1 and "Traceback" not in err, err
    chk = json.loads((out / "check.json").read_text())
    assert chk["verdict"] == "FAIL" and chk["constraints"]["undercut"]["ok"] is False
    assert "FAIL  undercut" in stdout and not (out / "cam.dxf").exists()


def test_spring_txt_with_a_stale_rate(design, tmp_path):
    # spring.txt kept a stale rate after the wire was edited
    rec = json.loads((design / "design.json").read_text())
    rec["spring"]["wire_diameter_m"] = 0.0080
    (design / "design.json").write_text(json.dumps(rec))
    refused(["export", design, "--format", "spring", "--out", tmp_path / "o"], "Eq. 47")
    assert not (tmp_path / "o").exists()


def test_measure_the_same_file_twice(tmp_path):
    # the same file given twice counted as two runs
    (tmp_path / "again.csv").symlink_to(RECORD)
    refused(["measure", RECORD, tmp_path / "again.csv", *MEASURE, "--out", tmp_path / "o"], "same file")
    refused(["measure", RECORD, RECORD, *MEASURE, "--out", tmp_path / "o"], "same file")


def test_problem_size_checked_before_reading(tmp_path, monkeypatch):
    # a problem file was read whole before its size was checked
    big = tmp_path / "big.toml"
    with open(big, "wb") as fh:
        fh.truncate(4 << 30)          # 4 GiB, sparse
    read = []
    real_open = open

    def counting_open(file, mode="r", *a, **k):
        fh = real_open(file, mode, *a, **k)
        if Path(str(file)) == big:
            read.append(fh)
        return fh

    monkeypatch.setattr(Path, "read_bytes", lambda self: pytest.fail("read whole"))
    monkeypatch.setattr("builtins.open", counting_open)
    refused(["simulate", big, "--out", tmp_path / "o"], "bytes")
    assert all(fh.closed for fh in read)


# --- 8. the property: paths, links, references and interrupts lose nothing -------------------------------------

N_SAFETY = int(os.environ.get("BALANCECAM_SAFETY_EXAMPLES", "60"))
"""Cases of the property test: 60 in CI (a few seconds); the issue's run is BALANCECAM_SAFETY_EXAMPLES=2000."""

OUTS = ("res", "res_notes", "empty", "photos", "user", "rlink", "ulink", "ref", "plink", "inp", "inp/sub",
        "p.toml", "f.txt", "f.txt/x", "new", "new/deeper", ".", "..", "cwd", "home", "work", "res/..",
        ".res.tmp-mine", "link_to_home", "dangling", "legacy")
INPUTS = ("p.toml", "plink/data.csv", "flink", "inp", "rlink/a.txt", "res/a.txt", "cwd/cwd_file.txt")
FAULTS = (None, None, "block", "swap", "fallback", "fallback-fault", "requested")


def _workspace(root: Path) -> dict:
    """The user's files a case starts from; returns the names balancecam may treat as its own results."""
    work = root / "work"
    (work / "cwd").mkdir(parents=True)
    (work / "cwd" / "cwd_file.txt").write_text("cwd\n")
    home = root / "home"
    home.mkdir()
    (home / "thesis.tex").write_text("years\n")
    a_result(work / "res")
    a_result(work / "res_notes")
    (work / "res_notes" / "NOTES.txt").write_text("notes\n")
    (work / "empty").mkdir()
    (work / "photos").mkdir()
    (work / "photos" / "speed.csv").write_text("1\n")
    (work / "photos" / "photo_of_engine.png").write_bytes(b"png")
    (work / "user").mkdir()
    (work / "user" / "thesis.tex").write_text("mine\n")
    (work / "ref").mkdir()
    (work / "ref" / "data.csv").write_text("a,b\n1,2\n")
    (work / "inp" / "sub").mkdir(parents=True)
    (work / "inp" / "design.json").write_text("{}\n")
    (work / "inp" / "sub" / "x.csv").write_text("x\n")
    (work / "legacy").mkdir()
    for n in ("engine.csv", "summary.json", "speed.png"):
        (work / "legacy" / n).write_text("old\n")
    (work / "p.toml").write_text('name = "ref"\n[engine]\ntorque_csv = "ref/data.csv"\n')
    (work / "f.txt").write_text("file\n")
    (work / ".res.tmp-mine").mkdir()
    (work / ".res.tmp-mine" / "keep.txt").write_text("mine\n")
    (work / ".res.old-backup").mkdir()
    (work / ".res.old-backup" / "keep.txt").write_text("mine\n")
    for link, target in (("rlink", "res"), ("ulink", "user"), ("plink", "ref"), ("flink", "ref/data.csv"),
                         ("link_to_home", str(home)), ("dangling", "nowhere")):
        (work / link).symlink_to(target)
    return {"ours": {"res", "empty", "legacy"}, "home": home, "work": work}


@st.composite
def cases(draw):
    return {"out": draw(st.sampled_from(OUTS)), "inputs": draw(st.lists(st.sampled_from(INPUTS), max_size=3)),
            "force": draw(st.booleans()), "rewrite": draw(st.integers(0, 5)) == 0,
            "fault": draw(st.sampled_from(FAULTS)), "files": draw(st.integers(1, 3)),
            "absolute": draw(st.booleans())}


class _Fault(Exception):
    pass


@settings(max_examples=N_SAFETY, deadline=None, derandomize=not os.environ.get("BALANCECAM_SAFETY_EXAMPLES"),
          suppress_health_check=list(HealthCheck), database=None)
@given(cases())
def test_fuzz_paths_links_references_signals(case):
    """Whatever --out, inputs, links, --force, rewrite mode and interrupt: no file of the user's is lost.

    Oracle: everything outside the resolved --out is unchanged; --out is
    unchanged unless the run succeeded, which it may only for a path that is
    not, and holds no, input (the problem's reference included), home or
    working folder, and (without --force) is new or ours.
    """
    import tempfile

    root = Path(tempfile.mkdtemp(prefix="bcsafe-"))
    intr = None
    old_cwd, old_home = os.getcwd(), os.environ.get("HOME")
    saved = dict(rename=getattr(output, "_renameat2", None))
    try:
        ws = _workspace(root)
        work = ws["work"]
        os.environ["HOME"] = str(ws["home"])
        os.chdir(work / "cwd")
        out_rel = {"cwd": "cwd", "home": str(ws["home"]), "work": "."}.get(case["out"], case["out"])
        out = Path(out_rel) if Path(out_rel).is_absolute() else work / out_rel
        given_out = out if case["absolute"] else Path(os.path.relpath(out, work / "cwd"))
        inputs = [work / i for i in case["inputs"]]
        real_inputs = [Path(os.path.realpath(i)) for i in inputs]
        before = tree(root)
        resolved = Path(os.path.realpath(Path(os.path.abspath(out)).parent)) / Path(os.path.abspath(out)).name
        output.configure(force=case["force"], inputs=inputs)
        fault = case["fault"]
        if fault in ("fallback", "fallback-fault"):
            output._renameat2 = None
        calls = {"n": 0}
        real_rename, real_swap = os.rename, output._swap

        def faulty(src, dst, *a, **k):
            calls["n"] += 1
            if calls["n"] == 2:    # the second rename of the fallback swap
                raise _Fault("disk gone")
            return real_rename(src, dst, *a, **k)

        if fault == "fallback-fault":
            output.os.rename = faulty
        ok = False
        try:
            if fault == "requested":   # SIGINT recorded, its exception swallowed by a library
                from balancecam import interrupt as intr
                intr.install()
                intr._STATE["requested"] = True
            with result_dir(given_out, **({"rewrite": True} if case["rewrite"] else {})) as tmp:
                for i in range(case["files"]):
                    (tmp / f"written{i}.txt").write_text(f"{i}\n")
                if fault == "block":
                    raise KeyboardInterrupt
                if fault == "swap":
                    def interrupted(*a, **k):
                        raise KeyboardInterrupt
                    output._swap = interrupted
            ok = True
        except (output.OutputError, KeyboardInterrupt, _Fault):
            pass
        finally:
            output._swap = real_swap
            output.os.rename = real_rename
            if intr is not None:
                intr.uninstall()
            output.configure()
        after = tree(root)

        def under(rel):
            q = root / rel
            return q == resolved or resolved in q.parents

        changed = {k for k in set(before) | set(after) if before.get(k) != after.get(k)}
        outside = {k for k in changed if not under(k)
                   and not (k not in before and after[k] == "dir" and root / k in resolved.parents)}  # its parents
        # balancecam's own traces outside --out: none but its lock-proven leftovers (none after a clean run)
        assert not {k for k in outside if not Path(k).name.startswith(f".{resolved.name}.")}, outside
        assert not {k for k in outside if k in before}, outside       # nothing that was there changed
        if not ok:
            assert not {k for k in changed if k in before}, changed    # a failed run changed nothing of before
            return
        # success: the result is in place ...
        assert (resolved / MANIFEST).is_file()
        assert all((resolved / f"written{i}.txt").is_file() for i in range(case["files"]))
        # ... and only where it was allowed
        protected = [root / "home", work / "cwd"]
        if not case["rewrite"]:   # a rewrite keeps the files it holds, inputs included (checked below)
            protected += real_inputs + inputs
            if any(i.name == "p.toml" for i in inputs):
                protected.append(work / "ref" / "data.csv")
        for q in protected:
            assert not (q == resolved or resolved in q.parents), (q, resolved)
        lost = {k for k in before if under(k) and before[k] != after.get(k) and Path(k).name != MANIFEST}
        name = str(resolved.relative_to(work)) if work in resolved.parents else None
        if case["rewrite"]:
            assert not lost, lost                                    # a rewrite keeps every file
        elif lost and (not case["force"] or any(i in resolved.parents
                                                 for i in real_inputs if i.is_dir())):
            assert name in ws["ours"], (name, lost)                  # only ours, or a --force that may
    finally:
        output._renameat2 = saved["rename"]
        os.chdir(old_cwd)
        if old_home is None:
            os.environ.pop("HOME", None)
        else:
            os.environ["HOME"] = old_home
        with contextlib.suppress(OSError):
            shutil.rmtree(root)
