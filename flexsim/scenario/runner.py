"""Running a scenario: every step under one error policy, parameter studies over worker processes or a Dask
cluster, normalization, the paper-vs-flexsim tables, and the outputs (results.json, report, figures).

The policy: an analysis failure (an AnalysisError, flexsim/errors.py: no trim, no crossing, an integrator failure, a
singular matrix, a value outside a table, ...; numpy's and scipy's numerical outcomes are turned into them where they
happen, flexsim/numerics.py) becomes a failure entry and the scenario goes on; any other exception (a ValueError or a
TypeError from flexsim's own code: a bug) becomes a failure entry marked internal, and the scenario goes on too. Results are always written; the CLI exits with
status 3 if anything failed (1 if something failed internally).
"""

from __future__ import annotations

import time
import traceback
from pathlib import Path
from typing import TYPE_CHECKING, Callable

from .. import __version__, interrupts
from ..errors import FlexsimError, OutputError
from ..output.figure_worker import FigureWorker
from ..output.files import write_json
from ..output.folder import OutputFolder
from ..output.report import write_report
from ..results import DivergenceRecord, FlutterRecord, Results, StudyRecord
from ..results.compare import compare
from .progress import PointFinished, StudyStarted

if TYPE_CHECKING:
    from ..context import RunContext
    from .context import StepContext

# Imports: what writes the results after an interrupt is imported with this module (the CLI imports it while it
# holds signals), so that path imports nothing: an import cut short by an interrupt can leave a package half made
# (asyncio's, under pydantic: "NameError: name 'coroutines' is not defined" when imported again). The analyses
# (scenario loading, the steps, studies) are imported where they are used.


def load_scale_steps(step) -> list:
    """A step with a list of load scales (other than a static step, which sweeps them itself) as one step per
    scale, labelled "<label>, load scale <value>" (the value to 6 digits, or in full where that would label two
    alike; the schema refuses a value twice)."""
    scales = getattr(step, "load_scale", 1.0)
    if step.kind == "static" or not isinstance(scales, list):
        return [step]
    texts = [f"{s:g}" for s in scales]
    if len(set(texts)) < len(texts):
        texts = [repr(float(s)) for s in scales]
    return [step.model_copy(update={"load_scale": float(s), "label": f"{step.label}, load scale {t}"})
            for s, t in zip(scales, texts)]


def run_steps(scen, specs, ctx: StepContext) -> None:
    """Run the steps of ``scen`` (with their aircraft ``specs``) into ``ctx.results``."""
    from .aero import check_theory
    from .steps import step_runner

    for step, spec in ((st, sp) for step, sp in zip(scen.step, specs) for st in load_scale_steps(step)):
        interrupts.check()
        ctx.progress(step)
        try:
            check_theory(step, spec)
            step_runner(step.kind)(step, spec, ctx)
        except OSError:
            raise  # the output folder or the file system: not an analysis outcome (OutputError in run)
        except Exception as e:  # noqa: BLE001 - an interrupt that native code turned into this error is raised
            interrupts.check()  # (CasADi makes a RuntimeError of one): it is not the step's failure
            _failed(step, e, ctx)


def _failed(step, e: Exception, ctx: StepContext) -> None:
    """A step's failure entry: an analysis failure, or an internal error (a bug) with where it happened."""
    if isinstance(e, FlexsimError):
        ctx.fail(step, str(e))
    else:
        where = traceback.extract_tb(e.__traceback__)[-1]
        ctx.results.fail(step.label, f"internal error: {type(e).__name__}: {e} (at {Path(where.filename).name}:"
                         f"{where.lineno})", internal=True, configuration=ctx.configuration_of(step))


def normalize(results: Results, scen) -> None:
    """Flutter entries of steps with ``normalize_by`` get V_over_VDC: their speed over the divergence speed of
    the named step in the same configuration (Steele 1982's normalization by the clamped-wing divergence)."""
    steps = {st.label: st for st in scen.step}
    divergence = results.of(DivergenceRecord)
    for e in results.of(FlutterRecord):
        st = steps.get(e.step)
        by = getattr(st, "normalize_by", None)
        if by is None:
            continue
        refs = [d.speed_m_s for d in divergence if d.step == by and d.configuration == e.configuration
                and d.speed_m_s is not None]
        if not refs:
            refs = [d.speed_m_s for d in divergence if d.step == by and d.speed_m_s is not None]
        e.V_DC_m_s = refs[0] if refs else None
        e.V_over_VDC = e.speed_m_s / refs[0] if refs and e.speed_m_s is not None else None


def study_steps(scen, study_index: int):
    """The scenario as a point of its study ``study_index`` runs it: that study's steps only, no studies, no
    published values (small: sent with every point, so that no point reads the scenario again)."""
    steps = scen.study[study_index].steps
    return scen.model_copy(update={"step": [st for st in scen.step if st.label in steps], "study": [],
                                   "reference": [], "trend": []})


def run_point(scenario: str, study_index: int, point: dict, out: str, sub=None, files=None,
              placements: dict | None = None) -> Results:
    """Run one study point's steps (the worker function of studies): its records, or the failure that stopped
    it. ``sub``: study_steps(the scenario, study_index), else read from the file; ``files``: the aircraft files
    as the scenario read them (loading.AircraftFiles), else read from the files. With both, the point reads no
    file (``scenario`` names it in messages only): a worker in another folder or on another host runs it. The
    models are built in the worker process's run context, kept between its points (context.worker_context);
    ``placements`` (step label -> model/placement.py Placement, loading.Prepared.placements): the steps whose
    aircraft differ between the study's points only in those places share one model per worker."""
    from ..context import worker_context
    from .context import StepContext
    from .loading import AircraftFiles, load_scenario, read_scenario
    from .names import OutputNames

    results = Results()
    try:
        sub = study_steps(read_scenario(scenario), study_index) if sub is None else sub
        files = AircraftFiles() if files is None else files
        sub, specs = load_scenario(scenario, point["overrides"], scen=sub, files=files)
        names = OutputNames(f"-s{study_index + 1}p{point['index'] + 1}")  # files apart from every other process's
        ctx = StepContext(sub, Path(out), results, run=worker_context(), figures=False,
                          configuration=point["label"], names=names, files=files, placements=placements)
        run_steps(sub, specs, ctx)
        normalize(results, sub)
    except FlexsimError as e:
        results.fail("", str(e), configuration=point["label"])
    return results


def run_scenario(path: str | Path, out: str | Path, progress: Callable | None = None, workers: int | None = None,
                 scheduler: str | None = None, figures: bool = True, context: RunContext | None = None) -> dict:
    """Run a scenario file and write DIR/results.json, figures and the report; returns the results as
    results.json holds them (``run`` returns the typed Results).

    Steps named by a ``[[study]]`` run at every point of its grid (in worker processes, or on the Dask
    cluster at ``scheduler``); the others run once. ``context``: as for ``run``."""
    return run(path, out, progress, workers, scheduler, figures, context=context).to_json()


def run(path: str | Path, out: str | Path, progress: Callable | None = None, workers: int | None = None,
        scheduler: str | None = None, figures: bool = True, drawer=None, context: RunContext | None = None) -> Results:
    """As run_scenario, returning the typed Results. Before anything runs: the scenario, every aircraft and
    every study point are validated (as `flexsim check`), a scheduler is reached, and the output folder is
    checked and locked. On an interrupt (Ctrl-C, SIGTERM) at any moment the results of the finished steps and
    study points are written, the others marked as not run, and the interrupt goes on. Figures (unless
    ``figures`` is False) are drawn in a background process while the steps run (flexsim.output.figure_worker;
    ``drawer``: one already started, as the CLI does before it imports the analyses).

    ``context``: the run context (flexsim.context.RunContext) whose models, trim solvers, evaluators and analyses
    this run builds and reuses; by default a new one, so that a run keeps nothing after it ends. Runs given one
    context in one process (several scenarios on the same aircraft) build each model, solver and evaluator
    once: their results are those of runs with contexts of their own (the context keeps what is built, never a
    trim or a state; tests/test_runner.py), and the context keeps every model until it is dropped."""
    t_start = time.perf_counter()
    path, out = Path(path), Path(out)
    folder = OutputFolder(out)
    results = Results()
    results.meta.update(flexsim_version=__version__, title=path.stem, scenario=str(path), aircraft=[], warnings=[])
    prep = stopped = None
    try:
        try:
            interrupts.release()  # the CLI held signals until here: from now on they leave results
            prep = _prepare(path, scheduler, results)
            folder.lock()
            # a background process only where the caller started one (the CLI): a spawned process re-imports the
            # caller's main script, which an unguarded script must not have run twice
            drawer = (drawer or FigureWorker(background=False)) if figures else None
            stopped = _analyses(prep, out, results, progress, workers, scheduler, t_start, drawer, figures, context)
            interrupts.check()  # a signal not acted on yet: the run did not finish
            _finish(prep, out, results, t_start)
        except Exception:
            # an error that came of a signal (native code made an error of the interrupt, or it cut an import
            # short and the module failed later) is the interrupt
            interrupts.check()
            raise
    except interrupts.INTERRUPTS as e:
        interrupts.taken()
        what = "Ctrl-C" if isinstance(e, KeyboardInterrupt) else "SIGTERM"
        results.fail("", f"interrupted ({what}): the steps and study points that did not finish are not in "
                         "these results")
        results.meta["interrupted"] = what
        _figures_done(results, drawer.cancel() if drawer else None)
        if not folder.locked:  # interrupted while the scenario was read: results saying so (not an older run's)
            try:
                folder.lock()
            except OutputError:
                raise e from None  # the folder is not usable (or another run's): nothing to write
        _finish(prep, out, results, t_start)
        raise
    except BaseException:
        if drawer:
            drawer.cancel()
        raise
    finally:
        folder.unlock()
    if stopped is not None:
        raise stopped
    return results


def _prepare(path: Path, scheduler: str | None, results: Results):
    """The scenario, its aircraft and study points validated, and the scheduler reached (flexsim check)."""
    from ..study import dask_client
    from .loading import prepare

    prep = prepare(path)
    results.meta.update(title=prep.scenario.title, aircraft=sorted({s.name for s in prep.specs if s is not None}),
                        warnings=list(prep.warnings))
    if scheduler and prep.studies:
        dask_client(scheduler).close()  # unreachable: SchedulerError now, not after the steps
    return prep


def _analyses(prep, out: Path, results: Results, progress, workers, scheduler, t_start: float, drawer,
              figures: bool, context: RunContext | None = None) -> FlexsimError | None:
    """The steps and studies, then the wait for their figures; the error that stopped them (kept: what finished
    is written first), if any."""
    stopped = None
    try:
        _run(prep, out, results, progress, workers, scheduler, t_start, drawer, figures, context)
    except OSError as e:
        raise OutputError(f"{e.filename or out}: cannot write ({e.strerror or e})") from None
    except FlexsimError as e:  # e.g. the scheduler failed during a study: keep what finished
        results.fail("", str(e))
        stopped = e
    t0 = time.perf_counter()
    _figures_done(results, drawer.finish() if drawer else None)
    results.meta["figures_wait_s"] = time.perf_counter() - t0
    return stopped


def _figures_done(results: Results, drawn) -> None:
    """Keep in the results only the figures that were written; a figure that failed is a failure entry, and
    the records that named it lose the name."""
    if drawn is None:
        return
    dropped = {name for name, _ in drawn.failed} | set(drawn.empty)
    for name, why in drawn.failed:
        if why != "not drawn (interrupted)":
            results.fail("", f"figure {name} could not be drawn: {why}")
    if not dropped:
        return
    results.figures[:] = [f for f in results.figures if f not in dropped]
    for rec in results.records:
        for key, value in vars(rec).items():
            if isinstance(value, str) and value in dropped:
                setattr(rec, key, None)


def _run(prep, out: Path, results: Results, progress, workers, scheduler, t_start: float, drawer=None,
         figures: bool = True, context: RunContext | None = None) -> None:
    from ..context import adopt_worker_context, release_worker_context
    from ..study import Interrupted, run_points
    from .context import StepContext

    scen = prep.scenario
    base = scen.model_copy(update={"step": prep.steps})
    ctx = StepContext(base, out, results, run=context, progress=progress, figures=figures, drawer=drawer,
                      workers=workers, scheduler=scheduler, files=prep.files)
    run_steps(base, prep.specs, ctx)
    results.meta["wall_time_s"] = time.perf_counter() - t_start
    t0 = time.perf_counter()
    if prep.studies:
        adopt_worker_context(ctx.run)  # points run here share this run's models (worker processes: their own)
    try:
        for k, sd, points in prep.studies:
            if progress:
                progress(StudyStarted(sd.label, len(points)))

            def done(i, r, sd=sd):
                if progress:
                    progress(PointFinished(sd.label, i, not r.failures))

            sub = study_steps(scen, k)  # a point is sent what it needs, not paths to read (a worker may be elsewhere)
            # each point's own dict of placements (small; a dict shared by every task would be scattered item by item)
            placed = prep.placements.get(k) or [{} for _ in points]
            args = [(str(prep.path), k, p, str(out.resolve()), sub, prep.files, dict(placed[i]))
                    for i, p in enumerate(points)]
            try:
                point_results = run_points(run_point, args, workers, scheduler, done)
            except Interrupted as stop:
                point_results = [stop.done.get(i) for i in range(len(points))]
                ctx.figures = False  # stop soon: no study figure
                _merge_study(results, scen, sd, points, point_results, ctx)
                raise stop.cause from None
            _merge_study(results, scen, sd, points, point_results, ctx)
    finally:
        release_worker_context()  # the points run here (one worker) leave no models behind
    results.meta["study_wall_time_s"] = time.perf_counter() - t0


def _merge_study(results: Results, scen, sd, points, point_results, ctx) -> None:
    """A study's points into the results; a point that did not run (interrupted) is recorded as such."""
    ran = []
    for p, r in zip(points, point_results):
        if r is None:
            r = Results()
            r.fail("", "did not finish (interrupted)", configuration=p["label"])
        ran.append(r)
        results.merge(r, sd.label, p["index"], p["label"])
    study_record(results, scen, sd, points, ran, ctx)


def _finish(prep, out: Path, results: Results, t_start: float) -> None:
    """Normalization, the paper-vs-flexsim tables and the outputs (only the outputs without ``prep``)."""
    if prep is None:  # interrupted before the scenario was read
        results.meta.setdefault("wall_time_s", time.perf_counter() - t_start)
        return _write(out, results)
    scen = prep.scenario
    normalize(results, scen)
    for rec in results.records:  # the normalized values inside the study entries too
        if isinstance(rec, StudyRecord):
            for p in rec.points:
                p["flutter"] = [e.to_json() for e in results.of(FlutterRecord)
                                if e.study == rec.label and e.point == p["index"]]
    results.meta.setdefault("wall_time_s", time.perf_counter() - t_start)
    data = results.to_json()
    results.meta["references"], results.meta["trends"] = compare(data, scen.reference, scen.trend)
    _write(out, results)


def _write(out: Path, results: Results) -> None:
    try:
        write_outputs(out, results)
    except OSError as e:
        raise OutputError(f"{e.filename or out}: cannot write the results ({e.strerror or e})") from None


def study_record(results: Results, scen, sd, points, point_results, ctx: StepContext) -> None:
    entry = StudyRecord(label=sd.label, step="",
                        parameters=[{"name": p.label, "values": p.values} for p in sd.parameters],
                        grid=[list(p["values"].values()) for p in points], points=[])
    for p, r in zip(points, point_results):
        entry.points.append({"index": p["index"], "label": p["label"], "values": p["values"],
                             "overrides": p["overrides"], "ok": not r.failures,
                             "failures": [f.to_json() for f in r.failures],
                             "flutter": [e.to_json() for e in r.of(FlutterRecord)],
                             "divergence": [e.to_json() for e in r.of(DivergenceRecord)]})
    results.add(entry)
    if sd.plot == "auto" and ctx.figures:
        normalize(results, scen)
        for p in entry.points:
            p["flutter"] = [e.to_json() for e in results.of(FlutterRecord)
                            if e.study == sd.label and e.point == p["index"]]
        # the name is dropped again if the study has nothing to draw (more than two parameters, no flutter)
        entry.figure = ctx.draw("study_plot", f"{ctx.stem(label='study ' + sd.label)}.png", entry.to_json(),
                                f"{scen.title}: {sd.label}")


def write_outputs(out: Path, results: Results) -> None:
    data = results.to_json()
    write_json(out / "results.json", data)
    write_report(out, data)
