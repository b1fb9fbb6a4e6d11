"""The ``flexsim`` command: a thin layer over the Python API.

Exit status: 0 success, 2 invalid input or an unusable environment (output folder, scheduler), 3 analysis
failure (no equilibrium, no valid result; results written), 1 unexpected internal error (a bug), 130
interrupted (Ctrl-C), 143 terminated (SIGTERM); after an interrupt the results of what finished are written.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
import time
from pathlib import Path

from . import __version__
from .errors import FlexsimError, Terminated
from .wording import count


def _check(path: str) -> str:
    from .spec.toml_file import read_toml

    p = Path(path)
    if "step" in read_toml(p):
        from .scenario.loading import load_scenario, prepare

        prep = prepare(p)
        scen = prep.scenario
        specs = load_scenario(p, scen=scen)[1]
        names = ", ".join(sorted({s.name for s in specs if s is not None}))
        points = sum(len(pts) for _, _, pts in prep.studies)
        n = len(prep.studies)
        study = f", {count(n, 'study', 'studies')} of {count(points, 'point')}" if n else ""
        lines = [f"{path}: scenario {scen.title!r} is valid ({count(len(scen.step), 'step')} in the file, "
                 f"{prep.total_work.steps:,} to run{study}; {names})",
                 f"  work: {prep.total_work.summary()}"]
        return "\n".join(lines + [f"  warning: {w}" for w in prep.warnings])
    from .spec import load_aircraft
    from .structure.assembly import build_component, clamped_frequencies

    spec = load_aircraft(p)
    lines = [f"{path}: aircraft {spec.name!r} is valid"] + [f"  warning: {w}" for w in spec.warnings]
    for c in spec.components:
        f = clamped_frequencies(build_component(c, spec))[:3] / (2 * 3.141592653589793)
        on = "" if c.parent is None else f", on {c.parent} at s = {c.parent_s:g} m"
        root = ", ".join(f"{x:.4g}" for x in c.root)
        lines.append(f"  {c.name}: {c.kind} ({c.side}), root [{root}] m{on}, length {c.length:g} m, {c.n_dof} DOF, "
                     f"clamped frequencies {', '.join(f'{x:.3g}' for x in f)} Hz")
    return "\n".join(lines)


def safe(text, limit: int = 4000) -> str:
    """Text as printed to a terminal: control and bidirectional-override characters escaped (\\n, \\x00,
    \\u202e), and shortened beyond ``limit`` characters."""
    t = "".join(c if c.isprintable() else ascii(c)[1:-1] for c in str(text))
    return t if len(t) <= limit else f"{t[:limit]}... ({len(t) - limit} more characters)"


def _say(text: str) -> None:
    print(f"flexsim: {safe(text)}", file=sys.stderr)


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="flexsim", description="Unified flexible-aircraft flight dynamics and aeroelasticity")
    ap.add_argument("--version", action="version", version=f"flexsim {__version__}")
    ap.add_argument("--debug", action="store_true", help="show tracebacks of internal errors")
    sub = ap.add_subparsers(dest="command", required=True)
    pc = sub.add_parser("check", help="validate an aircraft or scenario file",
                        description="Validate an aircraft or scenario file exactly as `run` would before it runs: "
                                    "exit 2 and one line naming the file, item and field if it is bad; warnings for "
                                    "values outside the range of real aircraft; for a scenario, the steps and work.")
    pc.add_argument("file", metavar="FILE", help="an aircraft file (TOML with [[component]]) or a scenario file "
                                                 "(TOML with [[step]])")
    pr = sub.add_parser("run", help="run a scenario and write results.json and figures",
                        description="Run a scenario's steps and write results.json, report.md, report.html, figures, "
                                    "recordings (.rrd) and linear models into the output folder. Exit 0 success, 2 "
                                    "invalid input, 3 an analysis failure (results written), 1 internal error, "
                                    "130 Ctrl-C, "
                                    "143 SIGTERM.")
    pr.add_argument("scenario", metavar="SCENARIO", help="the scenario file (TOML with [[step]] tables)")
    pr.add_argument("--out", required=True, metavar="DIR",
                    help="output folder (created; a folder in use by another run is refused)")
    pr.add_argument("--quiet", action="store_true", help="no progress output")
    pr.add_argument("--workers", type=int, default=None, metavar="N",
                    help="worker processes for parameter studies (default: cores)")
    pr.add_argument("--scheduler", default=None, metavar="ADDRESS",
                    help="run parameter studies on a Dask cluster (tcp://host:port)")
    pr.add_argument("--no-figures", action="store_true", help="write results.json and the report without figures")
    return ap


def main(argv: list[str] | None = None, context=None) -> int:
    """The command line (argv None: sys.argv); its exit status. ``context``: the run context (flexsim.context.
    RunContext) of a ``run`` command called from Python (scenario.runner.run: several runs in one process
    sharing their models), by default a new one per run."""
    # one BLAS thread (small dense matrices: threads only contend); set before numpy is first imported
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    from . import allocator, interrupts

    allocator.keep_freed_memory()  # freed pages kept for reuse, not returned and faulted in again (allocator.py)

    started = time.time()
    main_thread = threading.current_thread() is threading.main_thread()
    if main_thread:
        # Ctrl-C and SIGTERM raise CtrlC / Terminated, so that every clean-up runs, and are never dropped; a run
        # holds them until the runner can write the results of what finished (flexsim.interrupts)
        interrupts.install(hold=True)
    code = None
    try:
        args = _parser().parse_args(argv)
        args.started, args.finished = started, False  # finished: the run's results are written and complete
        args.context = context
        try:
            if args.command != "run":
                interrupts.release()
            code = _command(args)
        except interrupts.INTERRUPTS as e:  # one that came while the outcome was being reported
            interrupts.taken()
            code = _interrupted(e, args)
    finally:
        # a process that exits (argv None: the command line) lets a later signal end it at once
        late = interrupts.uninstall(default=argv is None) if main_thread else None
    if late is not None and code not in (130, 143):  # received and not yet acted on
        code = _interrupted(interrupts.CtrlC() if late == signal.SIGINT else Terminated(), args)
    if argv is None:  # the command line: the process ends with this status
        _left_to_exit()
    return code


def _left_to_exit() -> None:
    """The process's objects left to the operating system when it exits: ``gc.freeze()`` moves every object the
    cycle collector tracks into its permanent generation, which the interpreter's collections at exit skip, so
    they are not taken apart one by one (a run's models and functions are in reference cycles, held by the run
    context that holds them: the 20-element exact Goland wing's p-k process spent 0.2-0.3 s of CPU freeing them
    at exit; benchmarks/goland_exact.py). The exit itself is the interpreter's as before: threads joined, atexit
    handlers run, standard output and errors flushed; only the freeing of memory the process gives back anyway
    is skipped (and the finalizers of objects still in cycles at exit, which Python does not promise to run).
    Only where ``main`` is the command line (argv None: ``sys.exit(main())``, the console script and ``python -m
    flexsim.cli``); a caller in Python passes its argv (the tests, flexsim.api) and keeps its collector as it was."""
    import gc

    gc.freeze()


def _command(args) -> int:
    from . import interrupts

    try:
        _check_paths(args)
        if args.command == "check":
            print("\n".join(safe(line, 2000) for line in _check(args.file).splitlines()))
            return 0
        if args.workers is not None and not 1 <= args.workers <= 256:
            _say(f"--workers must be between 1 and 256 (got {args.workers})")
            return 2
        return _run(args)
    except FlexsimError as e:
        _say(str(e))
        return e.exit_code
    except interrupts.INTERRUPTS as e:
        interrupts.taken()
        return _interrupted(e, args)
    except BrokenPipeError:  # the reader of the output went away (`flexsim check FILE | head`): not an error of
        return _pipe_closed()  # flexsim's; 141 as a process ended by SIGPIPE, no message
    except Exception as e:  # internal error: say so, keep the traceback behind --debug
        interrupts.check()  # unless a signal caused it (flexsim.interrupts): then it is that interrupt
        if args.debug:
            raise
        _say(f"internal error: {type(e).__name__}: {e} (run with --debug for the traceback)")
        return 1


def _pipe_closed() -> int:
    """Standard output's reader closed it: point standard output at the null device (so that the interpreter's
    final flush does not fail again) and exit as a process ended by SIGPIPE would (128 + 13; Python's documentation,
    "Note on SIGPIPE")."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):  # not a file descriptor (a test's stand-in)
        pass
    return 141


def _check_paths(args) -> None:
    """The command's own paths (FILE, SCENARIO, --out) can be paths (flexsim/paths.py), else SpecError naming them."""
    from .errors import SpecError
    from .paths import path_problem, shown

    for name, value in (("FILE", getattr(args, "file", None)), ("SCENARIO", getattr(args, "scenario", None)),
                        ("--out", getattr(args, "out", None))):
        problem = None if value is None else path_problem(value)
        if problem is not None:
            raise SpecError(f"{name} {problem}: {shown(value)}")


def _interrupted(e: BaseException, args) -> int:
    """Say what an interrupt left: the exit status (130 Ctrl-C, 143 SIGTERM)."""
    what = "interrupted (Ctrl-C)" if isinstance(e, KeyboardInterrupt) else "terminated (SIGTERM)"
    results = Path(args.out) / "results.json" if getattr(args, "out", None) else None
    try:  # written by this run (not left by an earlier one)?
        written = results is not None and results.stat().st_mtime >= args.started - 0.05
    except OSError:
        written = False
    if written and args.finished:
        _say(f"{what} after the run had finished: its results are complete in {safe(results)}")
    elif written:
        _say(f"{what}; the results of what finished are in {safe(results)}")
    else:
        _say(what)
    return 130 if isinstance(e, KeyboardInterrupt) else 143


def _run(args) -> int:
    drawer = None
    if not args.no_figures:  # started first: its process imports matplotlib while this one imports the analyses
        from .output.figure_worker import FigureWorker

        drawer = FigureWorker()
    try:
        return _run_with(args, drawer)
    finally:
        if drawer is not None:
            drawer.cancel()  # nothing left to do after a finished run; ends the process after a refused one


def _run_with(args, drawer) -> int:
    from .scenario.progress import PointFinished, StudyStarted
    from .scenario.runner import run

    show = not args.quiet and sys.stderr.isatty()
    progress = None
    bar = None
    if show:
        from rich.console import Console
        from rich.markup import escape
        from rich.progress import Progress

        console = Console(stderr=True)
        bar = Progress(console=console, transient=True)
        bar.start()
        tasks = {}

        def progress(event):  # noqa: F811
            if isinstance(event, StudyStarted):
                tasks[event.study] = bar.add_task(escape(safe(f"study {event.study}", 200)), total=event.n_points)
            elif isinstance(event, PointFinished):
                if event.study in tasks:
                    bar.advance(tasks[event.study])
            else:
                console.log(escape(safe(event.text(), 400)))
    try:
        res = run(args.scenario, args.out, progress, args.workers, args.scheduler, figures=not args.no_figures,
                  drawer=drawer, context=args.context)
        args.finished = True
    finally:
        if bar is not None:
            bar.stop()
    data = res.to_json()
    for w in data.get("warnings", []):
        _say(f"warning: {w}")
    if not args.quiet:
        entries = count(len(data["flutter"]), "flutter entry", "flutter entries")
        print(f"wrote {safe(Path(args.out) / 'results.json')} ({entries}, {count(len(data['time_runs']), 'time run')}, "
              f"{count(len(data['figures']), 'figure')}) in {data['wall_time_s']:.1f} s")
    if res.failures:  # written out, but the run as a whole did not succeed
        for f in res.failures:
            _say(f"failure: {f.to_json()}")
        return 1 if res.internal_errors else 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
