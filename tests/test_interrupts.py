"""Interrupts at any moment of a real run (README "Exit statuses, signals and limits", flexsim.interrupts): 30
SIGINTs and SIGTERMs, with and without figures, at moments spread evenly from the CLI's start-up (its handlers
installed) through the imports, the model's construction, the sweep, the figures and the writing, to just after
the end, each timed from what the output folder shows of the run's progress, so that every phase is hit whatever
the machine's load (the start-up's signals to fresh ``python -m flexsim.cli`` processes, the others to runs
forked from a process that has made the start-up's imports: tests/fork_server.py). Every time: exit 130 / 143
within 3 s, results.json (valid, ``interrupted`` set) and the report written, no temporary file or lock left in
the output folder, no traceback. Moments reach 5 % beyond the uninterrupted run, so a signal may come once the run has written complete results: then they must equal an
uninterrupted run's, and the CLI says so (or, once the interpreter is exiting, the signal's default action ends
it, which a shell reports as 130 / 143 too); a run that had already ended is not signalled, and must have exited 0
with complete results. Then the mechanism in this process: a signal discarded by CasADi is raised again, holds,
clean-up, the figure process ended mid-figure."""

import json
import os
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from types import SimpleNamespace

import casadi as ca
import pytest

from flexsim import interrupts
from flexsim.errors import Terminated
from flexsim.output import figure_worker
from flexsim.output.folder import LOCK
from flexsim.study import without_times

ROOT = Path(__file__).resolve().parents[1]

SCENARIO = """title = "a run to interrupt"
aircraft = "{aircraft}"
[[step]]
kind = "flutter"
label = "quasi-steady"
case = "CW:wing"
aero = ["QS"]
methods = ["p"]
speeds = {{min = 10.0, max = 300.0, n = 12}}
density = 1.225
"""
N = 30  # interrupts: SIGINT and SIGTERM in turn
PARALLEL = 2


def _handlers_installed(pid: int) -> bool:
    """The CLI has set its SIGTERM handler (``SigCgt`` in /proc): before that (the first tens of ms of Python's
    start-up) a signal has its default action, as for any program."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("SigCgt:"):
                return bool(int(line.split()[1], 16) & (1 << (signal.SIGTERM - 1)))
    except OSError:
        pass
    return False


def _markers(out: Path) -> dict:
    """What the output folder shows of a run's progress: "lock" (it has read its scenario and locked the folder;
    model building and the sweep follow), "figure" (a figure is written: the analysis has finished and the
    figures are being drawn), "end" (the lock is gone: results written)."""
    names = os.listdir(out) if out.is_dir() else []
    return {"lock": LOCK in names, "figure": any(n.endswith(".png") for n in names)}


def _phase(out: Path) -> str:
    """The phase a run is in, from what its output folder shows now: "ready" (no lock yet: start-up, imports,
    the scenario read), "lock" (model building and the sweep), "figure" (the analysis finished, figures being
    drawn and the results written), "end" (the lock gone: the results written)."""
    shown = _markers(out)
    if not shown["lock"] and (out / "results.json").exists():  # written under the lock, which goes last
        return "end"
    return "figure" if shown["figure"] else "lock" if shown["lock"] else "ready"


def _fresh(args: list[str], out: Path):
    """``python -m flexsim.cli ARGS``, a fresh interpreter (SIGINT at its default action: a pytest-xdist worker
    starts its children with it ignored)."""
    return subprocess.Popen([sys.executable, "-m", "flexsim.cli", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def _run(scen: Path, out: Path, figures: bool, sig: int | None = None, moment: tuple[str, float] = ("", 0.0),
         start=_fresh) -> dict:
    """``flexsim run`` started by ``start`` (_fresh, or the fork server's: tests/fork_server.py), and ``sig`` sent
    at ``moment``: (marker, s after it), "ready" (the CLI installed its handlers) or one of _markers, so that each
    phase is hit however fast the machine is at the time; the times of the markers, and the phase the signal
    landed in (_phase, read right before it is sent: a run faster than the reference it was planned from may have
    passed the planned phase by then)."""
    args = ["run", str(scen), "--out", str(out), "--quiet"] + ([] if figures else ["--no-figures"])
    p = start(args, out)
    t0 = time.monotonic()
    while not _handlers_installed(p.pid) and p.poll() is None and time.monotonic() - t0 < 30:
        time.sleep(0.002)
    seen = {"ready": time.monotonic()}
    anchor, delay = moment
    while p.poll() is None and (sig is None or anchor not in seen):  # an uninterrupted run: every marker
        now, shown = time.monotonic(), _markers(out)
        for name in ("lock", "figure"):
            if shown[name]:
                seen.setdefault(name, now)
        if "lock" in seen and not shown["lock"]:
            seen.setdefault("end", now)
        time.sleep(0.002)
    sent, landed = False, None
    if sig is not None:
        time.sleep(max(0.0, seen.get(anchor, 0.0) + delay - time.monotonic()))
        landed = _phase(out)
        t = time.monotonic()
        # the GIL back at once after send_signal's system calls (its check that the run is alive, then the kill):
        # at the default 5 ms switch interval the other run's thread could hold it in between, and a run at its
        # very end exited meanwhile and was "signalled" as a zombie, exit 0 (kill(2) succeeds on a zombie; seen
        # once at the end of a forked run, "landed in end", empty stderr)
        interval = sys.getswitchinterval()
        sys.setswitchinterval(1e-6)
        try:
            p.send_signal(sig)  # not sent if the run had ended before the moment (it polls the process first)
        finally:
            sys.setswitchinterval(interval)
        # sent as send_signal found the process: with a poll of ours before it, a run could exit in between (the
        # other run's thread may hold the GIL meanwhile, 5 ms at a time) and count as signalled with exit status 0
        sent = p.returncode is None
    _, err = p.communicate(timeout=120)
    end = time.monotonic()
    return {"rc": p.returncode, "took": end - t if sent else 0.0, "err": err, "sent": sent, "landed": landed,
            "at": {k: v - seen["ready"] for k, v in {**seen, "exit": end}.items()}}


def _entries(res: dict) -> dict:
    """What a run produced, without its times."""
    return {k: len(v) for k, v in res.items() if isinstance(v, list) and k != "warnings"}


def _untimed(res: dict) -> dict:
    """A run's results without its wall times."""
    return {k: without_times(v) for k, v in res.items() if not k.endswith("_s")}


def test_every_interrupt_leaves_results_and_nothing_else(tmp_path, fork_server):
    """The module docstring's 30 signals. Over 60 s on a loaded machine (178 s in a suite run under load): 34
    whole ``flexsim run`` processes, two at a time; a signal ends its process, so no two cases can share one, and
    the scenario is already the cheapest that has every phase (a modal Goland wing, 12 quasi-steady speeds). The
    signals planned in the start-up (Python's start and flexsim's imports are phases interrupted) go to fresh
    ``python -m flexsim.cli`` processes; those planned from the lock on (the model, the sweep, the figures, the
    writing, the exit) to runs forked by the fork server (tests/fork_server.py: the same process from the lock on,
    without the start-up's 1 s of CPU), planned from a fresh run's phases and timed from the forked run's own
    markers; two uninterrupted forked runs give a fresh run's results."""
    scen = tmp_path / "s.toml"
    scen.write_text(SCENARIO.format(aircraft=ROOT / "aircraft" / "goland_wing.toml"))

    def forked(args, out):
        return fork_server.run(args, out.with_name(out.name + ".stdout"), out.with_name(out.name + ".stderr"))

    # uninterrupted runs, two at once as below: the complete results, and how long a run lasts
    with ThreadPoolExecutor(PARALLEL) as ex:
        refs = dict(zip((True, False), ex.map(lambda f: _run(scen, tmp_path / f"ref{f}", f), (True, False))))
        forked_refs = dict(zip((True, False), ex.map(lambda f: _run(scen, tmp_path / f"fork{f}", f, start=forked),
                                                     (True, False))))
    complete = {}
    for figures, r in refs.items():
        assert r["rc"] == 0 and {"lock", "end"} <= set(r["at"]) and ("figure" in r["at"]) == figures, r["err"]
        complete[figures] = json.loads((tmp_path / f"ref{figures}" / "results.json").read_text())
        assert not complete[figures]["failures"] and complete[figures]["flutter"]
        f = forked_refs[figures]
        assert f["rc"] == 0 and set(f["at"]) == set(r["at"]) and not f["err"], f["err"]
        same = json.loads((tmp_path / f"fork{figures}" / "results.json").read_text())
        assert json.dumps(_untimed(same)) == json.dumps(_untimed(complete[figures]))  # every entry, bit for bit
    assert complete[True]["figures"] and not complete[False]["figures"]

    # a third with figures (their process costs as much again); in each group moments spread evenly over the run
    # and 5 % beyond, each timed from the marker of its phase: start-up from the handlers, model building and the
    # sweep from the lock, the figures and the writing from the first figure
    groups = {True: range(0, N, 3), False: [k for k in range(N) if k % 3]}
    cases, moments = {}, {}
    for figures, ks in groups.items():
        at = refs[figures]["at"]
        marks = ["ready", "lock", "figure"] if figures else ["ready", "lock"]
        spans = [at[b] - at[a] for a, b in zip(marks, marks[1:] + ["exit"])]
        spans[-1] *= 1.05
        for i, k in enumerate(ks):
            cases[k] = (figures, signal.SIGINT if i % 2 == 0 else signal.SIGTERM)
            u, j = sum(spans) * (i + 0.5) / len(ks), 0
            while j < len(spans) - 1 and u >= spans[j]:
                u, j = u - spans[j], j + 1
            moments[k] = (marks[j], u)

    def one(k):
        figures, sig = cases[k]
        out = tmp_path / f"run{k}"
        return k, out, _run(scen, out, figures, sig, moments[k], _fresh if moments[k][0] == "ready" else forked)

    with ThreadPoolExecutor(PARALLEL) as ex:
        outcomes = list(ex.map(one, range(N)))
    stopped = []
    for k, out, r in outcomes:
        figures, sig = cases[k]
        code = 130 if sig == signal.SIGINT else 143
        how = "fresh" if moments[k][0] == "ready" else "forked"
        where = (f"run {k} ({how}, {signal.Signals(sig).name} {moments[k][1]:.2f} s after {moments[k][0]}, landed "
                 f"in {r['landed']}, figures {figures}, exit {r['rc']}): {r['err'][-2000:]}")
        assert r["rc"] in (code, -sig) if r["sent"] else r["rc"] == 0, where
        # about a second; a loaded machine takes longer (README: 0.65 s median, 2.5 s at most, of 273 signals
        # to goland_wing with the load at 4-7 on 2 cores; here 2.2 s once in the CLI's start-up, with the load at 5)
        assert r["took"] < 3.0, f"{r['took']:.2f} s, {where}"
        assert "Traceback" not in r["err"] and "InvalidStateError" not in r["err"], where
        left = [f for f in os.listdir(out) if f.startswith(".")]
        assert not left, f"{left} left, {where}"  # temporary files (figures' too), the lock
        res = json.loads((out / "results.json").read_text())
        assert (out / "report.md").is_file() and (out / "report.html").is_file(), where
        assert set(res["figures"]) <= set(os.listdir(out)), where  # figures listed are written
        if "interrupted" in res:
            what = "Ctrl-C" if sig == signal.SIGINT else "SIGTERM"
            assert r["rc"] == code and res["interrupted"] == what, where
            assert any(f.startswith(f"interrupted ({what})") for f in res["failures"]), where
            assert "results of what finished are in" in r["err"], where
            stopped.append((r["landed"], len(res["flutter"])))
        else:  # the signal came once the run had written its complete results, or after it ended
            assert _entries(res) == _entries(complete[figures]), where
            assert not r["sent"] or r["rc"] == -sig or "after the run had finished" in r["err"], where
    # every phase was interrupted (the phase the run showed when the signal was sent, not the one planned):
    # before the sweep's entry was made, and after it (figures and writing)
    assert {m for m, _ in stopped} == {"ready", "lock", "figure"}, stopped
    assert all(n == 0 for m, n in stopped if m == "ready") and all(n == 1 for m, n in stopped if m == "figure")


# The mechanism, in this process (SIGTERM: a pytest-xdist worker ignores SIGINT, and so then does install())


@pytest.fixture
def installed():
    interrupts.install()
    assert signal.getsignal(signal.SIGTERM) is interrupts._handler  # else a SIGTERM would end pytest
    try:
        yield
    finally:
        interrupts.uninstall()


def _signal_self():
    signal.pthread_kill(threading.main_thread().ident, signal.SIGTERM)


def _raised_within(seconds: float) -> float | None:
    """The time until Terminated is raised here, or None."""
    t = time.monotonic()
    try:
        while time.monotonic() - t < seconds:
            time.sleep(0.005)
    except Terminated:
        return time.monotonic() - t
    return None


def _casadi_calling_back(action):
    """ca.times(x, y) with ``action`` run in the Python ``shape`` property CasADi's SWIG wrapper reads."""
    shape = ca.SX.shape
    calls = []

    def patched(self):
        if not calls:
            calls.append(1)
            action()
            for _ in range(1000):  # bytecodes: the handler runs here
                pass
        return shape.fget(self)

    ca.SX.shape = property(patched)
    try:
        return ca.times(ca.SX.sym("x", 2), ca.SX.sym("y", 2))
    finally:
        ca.SX.shape = shape


def test_casadi_discards_an_interrupt_raised_in_python_code_it_calls():
    """The old failure: a signal handled in Python code that CasADi calls back (its overload resolution reads
    ``shape``) raised KeyboardInterrupt there, and CasADi cleared it and returned normally."""
    def interrupt():
        raise KeyboardInterrupt

    assert _casadi_calling_back(interrupt).shape == (2, 1)


def test_a_discarded_interrupt_is_raised_again_until_taken(installed):
    assert _casadi_calling_back(_signal_self).shape == (2, 1)  # discarded by CasADi, as above
    assert interrupts.received() == signal.SIGTERM
    took = _raised_within(3.0)
    assert took is not None and took < 3 * interrupts.RETRY, took  # the watchdog sent it again
    interrupts.taken()
    assert _raised_within(4 * interrupts.RETRY) is None  # handled: no more


def test_a_pending_interrupt_is_raised_by_check(installed):
    _casadi_calling_back(_signal_self)
    with pytest.raises(Terminated):
        interrupts.check()


def test_a_held_signal_is_raised_when_the_hold_ends(installed):
    with pytest.raises(Terminated):
        with interrupts.held():
            _signal_self()
            assert _raised_within(4 * interrupts.RETRY) is None  # held: neither raised nor repeated
    interrupts.taken()


def test_a_repeat_does_not_cut_the_clean_up_of_an_interrupt_short(installed):
    with pytest.raises(Terminated):
        try:
            _signal_self()  # raised here
        finally:  # clean-up longer than the repeat period, with the signal still not taken
            assert _raised_within(4 * interrupts.RETRY) is None
            interrupts.taken()


def test_an_interrupt_in_a_finalizer_is_not_reported_there(installed):
    seen = []
    interrupts._state.unraisable = seen.append  # the hook install() replaced
    for exc in (Terminated(), interrupts.CtrlC(), ValueError("a real one")):
        sys.unraisablehook(SimpleNamespace(exc_value=exc, exc_type=type(exc), exc_traceback=None, err_msg=None,
                                           object=None))
    assert [type(u.exc_value) for u in seen] == [ValueError]


def test_without_install_nothing_happens():
    interrupts.uninstall()
    interrupts.hold()
    interrupts.release()
    interrupts.check()
    interrupts.taken()
    assert interrupts.received() is None


def test_ending_the_figure_process_mid_figure_leaves_no_file_and_no_thread_error(tmp_path, monkeypatch):
    """cancel() while the process writes a figure: its temporary file is removed, the figures said written exist
    and the others do not, and the pool's thread does not fail (it did: ``InvalidStateError: CANCELLED``, on
    futures cancelled under it)."""
    errors = []
    monkeypatch.setattr(threading, "excepthook", lambda a: errors.append(repr(a.exc_value)))
    w = figure_worker.FigureWorker(background=True)
    data = {"speeds": [1.0, 2.0], "modes": [{"name": "m", "re": [-1.0, -0.5], "im": [3.0, 3.1]}]}
    paths = [tmp_path / f"f{i}.png" for i in range(40)]
    for p in paths:
        w.submit("damping_frequency_plot", p, data, {}, "t")
    t, temporary = time.monotonic(), []
    while not temporary and time.monotonic() - t < 60:  # a figure being written, after the first
        temporary = [f for f in os.listdir(tmp_path) if f.startswith(".")] if paths[0].exists() else []
    assert temporary
    drawn = w.cancel()
    time.sleep(0.3)  # the pool's thread has seen the process end
    assert not [f for f in os.listdir(tmp_path) if f.startswith(".")] and not errors, errors
    assert drawn.written and all(p.exists() == (p.name in drawn.written) for p in paths)
