"""Robustness: the corpus of hostile and careless inputs (tests/data/robustness, written by make_corpus.py, and
tests/data/bad_aircraft) each gives its documented exit status and message, never a traceback, within 10 s of CPU
and 60 s of wall time (guards against runaway work and hangs, not timing goals: CPU time, so that a loaded
machine does not fail it);
and the faults of a run (signals, unusable output folders, a busy folder, an unreachable scheduler) end as
README "Exit statuses" says."""

import contextlib
import io
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from flexsim.cli import main

ROOT = Path(__file__).resolve().parents[1]
CORPUS = ROOT / "tests" / "data" / "robustness"
CASES = sorted(CORPUS.glob("aircraft/*.toml")) + sorted(CORPUS.glob("scenarios/*.toml"))


def _expect(path: Path) -> tuple[int, str]:
    m = re.match(r"# expect: (\d+) (.*)", path.read_bytes().split(b"\n", 1)[0].decode())
    return int(m.group(1)), m.group(2)


RUNS = None  # the run context of this module's in-process runs (_one_run_context)


@pytest.fixture(scope="module", autouse=True)
def _one_run_context():
    """One run context (flexsim.context.RunContext) for every run of this module (``flexsim.cli.main``'s
    ``context``): the corpus's scenarios on one aircraft share its model, trim solver and evaluators instead of
    building them once per file; a run's results do not depend on what its context built before
    (tests/test_runner.py). Dropped after the module."""
    from flexsim.context import RunContext

    global RUNS
    RUNS = RunContext()
    yield
    RUNS = None


def _cli(*args) -> tuple[int, str]:
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        rc = main(list(args), context=RUNS)
    return rc, err.getvalue() + out.getvalue()


def test_the_corpus_is_large_enough():
    aircraft = len(list(CORPUS.glob("aircraft/*.toml"))) + len(list((ROOT / "tests/data/bad_aircraft").glob("*.toml")))
    assert aircraft >= 60 and len(list(CORPUS.glob("scenarios/*.toml"))) >= 25


@pytest.mark.parametrize("path", CASES, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_corpus_file(path, tmp_path):
    """check (and, for a valid scenario, run) gives the expected status and message, no traceback, in 10 s of CPU."""
    code, fragment = _expect(path)
    t, wall = time.process_time(), time.perf_counter()
    rc, text = _cli("check", str(path))
    if path.parent.name == "scenarios" and rc == 0:
        rc, text = _cli("run", str(path), "--out", str(tmp_path / "out"), "--quiet", "--workers", "1")
        assert (tmp_path / "out" / "results.json").exists()  # an analysis failure still writes its results
    assert time.process_time() - t < 10.0 and time.perf_counter() - wall < 60.0  # runaway work; a hang
    assert rc == code, text
    assert fragment in text and "Traceback" not in text, text
    if rc == 2:
        assert str(path) in text or path.name in text or "study" in text, text  # the message names the file


@pytest.mark.parametrize("special", ["fifo", "/dev/zero", "/dev/urandom", "folder"])
def test_special_files_are_refused_without_reading(tmp_path, special):
    if special == "fifo":
        target = tmp_path / "pipe.toml"
        os.mkfifo(target)
    elif special == "folder":
        target = tmp_path
    else:
        target = Path(special)
    t = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "flexsim.cli", "check", str(target)], capture_output=True, text=True,
                       timeout=20)
    assert p.returncode == 2 and "not a regular file" in p.stderr and time.perf_counter() - t < 10


STUDY = """title = "a study to stop"
aircraft = "goland.toml"
[[step]]
kind = "flutter"
label = "sweep"
case = "CW:wing"
aero = ["US"]
speeds = {{min = 60.0, max = 200.0, n = 150}}
[[study]]
label = "torsion"
steps = ["sweep"]
parameters = [{{name = "k", values = {values}, set = {{"component.wing.station.1.GJ" = "0.99e6*k", \
"component.wing.station.2.GJ" = "0.99e6*k"}}}}]
"""


def _study(tmp_path, n=16):
    (tmp_path / "goland.toml").write_text((ROOT / "aircraft" / "goland_wing.toml").read_text())
    values = [round(0.8 + 0.05 * i, 3) for i in range(n)]
    (tmp_path / "s.toml").write_text(STUDY.format(values=values))
    return tmp_path / "s.toml"


def _workers(parent: int) -> set[int]:
    """The pids of the worker processes (multiprocessing spawn) whose parent is ``parent`` (-ww: ps cuts its
    lines at $COLUMNS otherwise)."""
    out = subprocess.run(["ps", "-ww", "-eo", "pid=,ppid=,args="], capture_output=True, text=True).stdout
    rows = (line.split(None, 2) for line in out.splitlines())
    return {int(r[0]) for r in rows if len(r) == 3 and int(r[1]) == parent and "multiprocessing.spawn" in r[2]}


def _alive(pids: set[int]) -> set[int]:
    alive = set()
    for pid in pids:
        try:
            os.kill(pid, 0)
            alive.add(pid)
        except ProcessLookupError:
            pass
    return alive


@pytest.mark.parametrize("sig,code,fresh", [(signal.SIGINT, 130, True), (signal.SIGTERM, 143, False)])
def test_a_signal_stops_a_study_within_two_seconds(tmp_path, request, sig, code, fresh):
    """Ctrl-C or SIGTERM during a study in worker processes: exit 130 / 143 within 2 s, the queued points
    cancelled and the workers ended, the finished points' results written, the others marked, no temp file.
    Ctrl-C to a fresh ``python -m flexsim.cli`` process, SIGTERM to a run forked by the fork server
    (tests/fork_server.py: the same process once it has made its start-up's imports; its workers spawned afresh)."""
    n = 48  # points enough that the study is still running 2 s after its workers started (0.2-0.5 s each)
    scen, out = _study(tmp_path, n), tmp_path / "out"
    args = ["run", str(scen), "--out", str(out), "--quiet", "--workers", "2"]
    if fresh:
        # SIGINT at its default in the child: a background job of a non-interactive shell, or a pytest-xdist
        # worker, starts its children with SIGINT ignored, and Python (as any Unix tool) keeps ignoring it then
        p = subprocess.Popen([sys.executable, "-m", "flexsim.cli", *args], stderr=subprocess.PIPE, text=True,
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    else:
        p = request.getfixturevalue("fork_server").run(args, tmp_path / "stdout", tmp_path / "stderr")
    deadline, workers = time.time() + 60, set()
    while time.time() < deadline and len(workers) < 2 and p.poll() is None:  # the study has started its workers
        workers = _workers(p.pid)
        time.sleep(0.2)
    assert len(workers) >= 2 and p.poll() is None, f"the study's workers did not start: {workers}, {p.poll()}"
    time.sleep(2.0)
    assert p.poll() is None, "the study ended before the signal"
    t = time.perf_counter()
    p.send_signal(sig)
    err = p.communicate(timeout=30)[1]
    took = time.perf_counter() - t
    assert p.returncode == code, err
    assert took < 2.0, took
    assert "Traceback" not in err and "results of what finished" in err
    res = json.loads((out / "results.json").read_text())
    points = res["study"][0]["points"]
    assert len(points) == n and any(not pt["ok"] and "interrupted" in pt["failures"][0] for pt in points)
    assert any("interrupted" in f for f in res["failures"])
    assert not [f for f in os.listdir(out) if f.startswith(".")]  # no temp file, no lock left
    time.sleep(0.5)
    assert not _alive(workers)


def _mount_tmpfs(path: Path, options: str) -> bool:
    path.mkdir()
    if os.environ.get("FLEXSIM_TEST_NO_MOUNT"):  # to test the fallback where mounting is not allowed
        return False
    return subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(path)], capture_output=True).returncode == 0


SMALL = """title = "small"
aircraft = "{aircraft}"
[[step]]
kind = "flutter"
label = "sweep"
case = "CW:wing"
aero = ["QS"]
speeds = {{min = 50.0, max = 150.0, n = 5}}
"""


def _small(tmp_path) -> Path:
    scen = tmp_path / "small.toml"
    scen.write_text(SMALL.format(aircraft=ROOT / "aircraft" / "goland_wing.toml"))
    return scen


@pytest.mark.parametrize("kind", ["read-only", "full"])
def test_an_unusable_output_folder_is_exit_2_with_its_path(tmp_path, kind, monkeypatch):
    """A read-only or full file system (a small tmpfs where the machine allows mounting, else the writes made
    to fail): exit 2 naming the folder, and for a read-only folder before any analysis runs."""
    scen = _small(tmp_path)
    mnt = tmp_path / "mnt"
    mounted = _mount_tmpfs(mnt, "size=64k,ro" if kind == "read-only" else "size=16k")
    try:
        if not mounted:
            import errno

            from flexsim.output import files, folder

            code = errno.EROFS if kind == "read-only" else errno.ENOSPC

            def failing(*args, **kwargs):
                raise OSError(code, os.strerror(code))

            if kind == "read-only":  # the folder check's probe write fails
                monkeypatch.setattr(folder.os, "write", failing)
            else:  # the results fail to be written
                monkeypatch.setattr(files.Path, "write_text", failing)
        out = mnt / "out"
        t = time.perf_counter()
        rc, text = _cli("run", str(scen), "--out", str(out), "--quiet")
        assert rc == 2 and str(mnt) in text and "Traceback" not in text, text
        assert ("Read-only" in text or "read-only" in text) if kind == "read-only" else "space" in text.lower()
        if kind == "read-only":
            assert time.perf_counter() - t < 5  # refused before the analysis
    finally:
        if mounted:
            subprocess.run(["umount", str(mnt)], capture_output=True)


def test_output_paths_that_are_files_are_exit_2(tmp_path):
    scen = _small(tmp_path)
    for out in (scen, scen / "below"):
        rc, text = _cli("run", str(scen), "--out", str(out), "--quiet")
        assert rc == 2 and str(scen) in text and ("not a folder" in text or "is a file" in text), text


def test_a_folder_in_use_is_refused_and_a_stale_lock_is_taken_over(tmp_path):
    from flexsim.output.folder import LOCK

    scen, out = _small(tmp_path), tmp_path / "out"
    out.mkdir()
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        (out / LOCK).write_text(f"{holder.pid} {os.uname().nodename}\n")
        rc, text = _cli("run", str(scen), "--out", str(out), "--quiet")
        assert rc == 2 and f"in use by another run (pid {holder.pid})" in text
    finally:
        holder.kill()
        holder.wait()
    rc, text = _cli("run", str(scen), "--out", str(out), "--quiet")  # the holder is gone: a stale lock
    assert rc == 0 and not (out / LOCK).exists(), text


def test_an_unreachable_scheduler_fails_fast(tmp_path):
    scen = _study(tmp_path, n=2)
    t = time.perf_counter()
    rc, text = _cli("run", str(scen), "--out", str(tmp_path / "out"), "--quiet", "--scheduler", "tcp://127.0.0.1:9")
    assert rc == 2 and "Dask scheduler" in text and "tcp://127.0.0.1:9" in text
    assert time.perf_counter() - t < 15


def test_outputs_take_the_umask_and_steps_never_share_a_file(tmp_path, monkeypatch):
    """Files get the permissions of the umask (0o027 here: 0o640); steps labelled "a/b" and "a b" write
    distinct figures. The run is this process's, not a process of its own (the same files, without a second
    import of flexsim): its umask set for the run and put back after, and read again as flexsim reads it once
    at import (atomic._umask); the figure process the run spawns imports flexsim with it."""
    scen = tmp_path / "s.toml"
    text = SMALL.format(aircraft=ROOT / "aircraft" / "goland_wing.toml")
    scen.write_text(text.replace('label = "sweep"', 'label = "a/b"') + text.split("\n", 2)[2].replace(
        'label = "sweep"', 'label = "a b"'))
    from flexsim import atomic

    before = os.umask(0o027)
    try:
        monkeypatch.setattr(atomic, "UMASK", atomic._umask())
        rc, out = _cli("run", str(scen), "--out", str(tmp_path / "out"), "--quiet")
    finally:
        os.umask(before)
    assert rc == 0, out
    res = json.loads((tmp_path / "out" / "results.json").read_text())
    assert len(res["figures"]) == len(set(res["figures"])) == 6
    modes = {(tmp_path / "out" / f).stat().st_mode & 0o777 for f in res["figures"] + ["results.json", "report.html"]}
    assert modes == {0o640}


def test_the_report_embeds_only_this_runs_figures(tmp_path):
    """Labels and figure names that point elsewhere stay text: nothing outside the output folder, and nothing
    the run did not write, is embedded."""
    from flexsim.output.report import write_report

    secret = tmp_path / "secret.png"
    secret.write_bytes(b"\x89PNG secret")
    out = tmp_path / "out"
    out.mkdir()
    (out / "mine.png").write_bytes(b"\x89PNG mine")
    (out / "stray.png").write_bytes(b"\x89PNG stray")
    results = {"title": "t ![x](../secret.png) <script>", "aircraft": ["a](../secret.png)"],
               "failures": ["step ![y](/proc/self/environ): bad"], "figures": ["mine.png", "../secret.png"],
               "flutter": [{"label": "![z](stray.png)", "case": "UA", "aero": "US", "method": "p", "speed_m_s": 1.0,
                            "note": "| fake | table |"}]}
    write_report(out, results)
    html_text = (out / "report.html").read_text()
    import base64

    assert base64.b64encode(b"\x89PNG mine").decode() in html_text
    for other in (b"\x89PNG secret", b"\x89PNG stray"):
        assert base64.b64encode(other).decode() not in html_text
    assert "<script>" not in html_text and "&lt;script&gt;" in html_text
    assert html_text.count("<img") == 1


def test_a_vanishing_chord_gives_no_false_flutter(tmp_path):
    """Chord 1e-12 m: the aerodynamic loads vanish, the real parts sit at round-off about zero, and no method may
    report flutter there (the probe found 'flutter at 75 m/s' where Re went from -1.4e-16 to 0)."""
    path = CORPUS / "scenarios" / "chord_tiny_no_false_flutter.toml"
    rc, text = _cli("run", str(path), "--out", str(tmp_path / "out"), "--quiet")
    res = json.loads((tmp_path / "out" / "results.json").read_text())
    assert rc == 0 and res["flutter"] and all(e["speed_m_s"] is None for e in res["flutter"]), res["flutter"]


def test_a_study_label_that_looks_like_a_path_stays_in_the_folder(tmp_path):
    path = CORPUS / "scenarios" / "study_label_with_a_path.toml"
    out = tmp_path / "deep" / "out"
    rc, text = _cli("run", str(path), "--out", str(out), "--quiet", "--workers", "1")
    res = json.loads((out / "results.json").read_text())
    assert rc == 0 and all("/" not in f for f in res["figures"]) and res["study"][0]["figure"] in res["figures"]
    assert not (tmp_path / "secret.txt").exists() and sorted(p.parent for p in tmp_path.rglob("*.png")) == [out] * len(
        list(tmp_path.rglob("*.png")))
