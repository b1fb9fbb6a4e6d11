"""The run context: what a run builds once and reuses, held in one explicit place.

Models (by aircraft and aerodynamic options) with their CasADi functions (by model: model/cache.py), trim solvers
(by model, trim kind and thrust limits), the time-marching evaluators with their compiled libraries and the geometry recordings draw (by model) and the
discretization of the last linear model marched (a gust family runs one linear model many times). Nothing is cached on the objects
themselves; a new context starts from nothing, and two analyses that share a context share only what is
built here (never a trim: continuation is explicit, flexsim.equilibrium.TrimContinuation).
"""

from __future__ import annotations

import hashlib
import pickle
import threading

from .model.cache import FunctionCache
from .model.options import AeroOptions

MAX_WORKER_MODELS = 4  # models a worker process keeps between tasks (then it starts a new context)
MAX_ANALYSES = 8  # analyses' results a run context keeps (RunContext.analysis)


class RunContext(FunctionCache):
    """What a run builds once (the module docstring); as a FunctionCache it keeps its models' CasADi functions."""

    def __init__(self):
        super().__init__()
        self._models: dict = {}
        self._solvers: dict = {}
        self._simulation: dict = {}
        self._discretization: dict = {}
        self._geometry: dict = {}
        self._spec_keys: dict = {}  # id(spec) -> (spec, spec_key(spec)): the digest once per object
        self._placed: dict = {}  # the models of a placement's aircraft (model/placement.py), by spec and placement
        self._placement_keys: dict = {}  # (id(spec), placement) -> (spec, Placement.key(spec))
        self._analyses: dict = {}  # typed inputs of an analysis (hashable) -> its result, the last MAX_ANALYSES

    def spec_key(self, spec) -> str:
        """The digest of ``spec``'s content (``spec_key``), computed once per object the context keeps."""
        if id(spec) not in self._spec_keys:
            self._spec_keys[id(spec)] = (spec, spec_key(spec))
        return self._spec_keys[id(spec)][1]

    def analysis(self, inputs, compute):
        """The result of the analysis whose typed inputs are ``inputs`` (a frozen dataclass holding everything the
        result depends on), ``compute()`` the first time: a deterministic analysis asked again gives the same
        result, so a second step with equal inputs reads it here (the caller must not change it). The context keeps
        the last MAX_ANALYSES results (a worker's context lives through a study's points: their results differ
        and would otherwise all stay in memory)."""
        if inputs in self._analyses:
            return self._analyses[inputs]
        result = compute()
        self._analyses[inputs] = result
        while len(self._analyses) > MAX_ANALYSES:
            del self._analyses[next(iter(self._analyses))]
        return result

    def model(self, spec, options: AeroOptions = AeroOptions(), placement=None):
        """The model of ``spec`` (an AircraftSpec, kept alive by the context) with ``options``, built once per
        content of the spec: a spec that came as a copy (a task sent to a worker process) finds the model built
        for an equal one. With a ``placement`` (model/placement.py Placement) that can place ``spec``'s points, the
        model is that of one model built per aircraft less those places (build.placed_model): the aircraft of a
        study that moves only engines, masses or the centre of mass share one model's symbols and functions (strip
        aerodynamics: AeroOptions.shares_placement)."""
        from .model.build import build_model, placed_model

        key = (self.spec_key(spec),) + options.key()
        if placement is not None and options.shares_placement and placement.placeable(spec):
            if (id(spec), placement) not in self._placement_keys:
                self._placement_keys[(id(spec), placement)] = (spec, placement.key(spec))
            family_key = (self._placement_keys[(id(spec), placement)][1], placement) + options.key()
            if family_key not in self._models:
                neutral = placement.neutral(spec)
                self._models[family_key] = (neutral, build_model(
                    neutral, options.aero, n_peters=options.n_peters, apparent_mass=options.apparent_mass,
                    theory=options.theory, cache=self, fit=options.fit, placement=placement))
            if key + (placement,) not in self._placed:
                self._placed[key + (placement,)] = (spec, placed_model(self._models[family_key][1], spec))
            return self._placed[key + (placement,)][1]
        if key not in self._models:
            self._models[key] = (spec, build_model(spec, options.aero, n_peters=options.n_peters,
                                                   apparent_mass=options.apparent_mass, theory=options.theory,
                                                   cache=self, fit=options.fit))
        return self._models[key][1]

    def trim_solver(self, model, kind: str = "flexible", thrust_limits: bool = True):
        """One IPOPT problem per model, trim kind and thrust limits (building it costs far more than a trim)."""
        from .equilibrium.free_flight import TrimSolver

        key = (id(model), kind, thrust_limits)
        if key not in self._solvers:
            self._solvers[key] = (model, TrimSolver(model, kind, thrust_limits))
        return self._solvers[key][1]

    def simulation(self, model):
        """The time-marching evaluators of ``model`` (right-hand sides, outputs, compiled libraries)."""
        from .simulate.functions import SimulationFunctions

        key = id(model)
        if key not in self._simulation:
            self._simulation[key] = SimulationFunctions(model)
        return self._simulation[key]

    def linear_discretization(self, lin, dt: float):
        """The first-order-hold discretization of the linear model ``lin`` at ``dt`` (the last one asked for is
        kept: its matrices are large)."""
        from .simulate.linear_run import FohDiscretization

        key = (id(lin), float(dt))
        if key not in self._discretization:
            self._discretization.clear()
            self._discretization[key] = (lin, FohDiscretization(lin, dt))
        return self._discretization[key][1]

    def geometry(self, model):
        """The lines and shapes a recording draws of ``model`` (flexsim.model.geometry), made once per model."""
        from .model.geometry import aircraft_geometry

        key = id(model)
        if key not in self._geometry:
            self._geometry[key] = (model, aircraft_geometry(model))
        return self._geometry[key][1]


def spec_key(spec) -> str:
    """A digest of an aircraft spec's content (its pickle: the same data give the same bytes), so that equal
    specs that are different objects (sent to a worker process one task at a time) share one model. The file
    values that made it (``overrides``, which equality ignores too) and the path it was read from (``source``: no
    model reads it) are left out: a study point or mass case whose overrides give the aircraft of the file (or of
    another point) shares that aircraft's model, and so do the same aircraft read from two copies of its file
    (runs sharing a run context)."""
    from dataclasses import replace

    return hashlib.sha256(pickle.dumps(replace(spec, overrides=(), source=None) if spec.overrides or spec.source
                                       else spec, protocol=4)).hexdigest()


_worker_run: RunContext | None = None
_worker_lock = threading.Lock()


def worker_context() -> RunContext:
    """The run context of this worker process, kept between the study points and loads tasks it runs (a
    process-pool worker or a Dask worker: the models, trim solvers and evaluators built for one task serve the
    next one with an equal aircraft); a new one once it holds more than MAX_WORKER_MODELS models."""
    global _worker_run
    with _worker_lock:
        if _worker_run is None or len(_worker_run._models) > MAX_WORKER_MODELS:
            _worker_run = RunContext()
        return _worker_run


def adopt_worker_context(run: RunContext) -> None:
    """Make ``run`` (a run's own context) this process's worker context: the study points a run with one worker
    runs in its own process then find the models its steps built (a point whose aircraft is the file's, or a
    loads step's mass case); worker processes and Dask workers keep their own. Dropped as worker_context drops
    any (more than MAX_WORKER_MODELS models: a new one), and by release_worker_context."""
    global _worker_run
    with _worker_lock:
        _worker_run = run


def release_worker_context() -> None:
    """Drop this process's worker context (a run that ran its study points in its own process keeps nothing)."""
    global _worker_run
    with _worker_lock:
        _worker_run = None
