"""Parameter studies: a grid over aircraft-file parameters, each point running some of a scenario's steps.

Parameters are addressed by their path in the aircraft file (``component.wing_right.root.0``,
``mass.tip_store.offset.0``, ``engine.engine_outer_right.s``; see :func:`flexsim.spec.load_aircraft`), either
directly (``path`` with ``values``) or as a named parameter whose values set several paths through arithmetic
expressions (``name``, ``values``, ``set = {path = "expression"}``), for linked changes such as moving a wing
and the rigid-body CG together. The grid is the Cartesian product of the parameters, first parameter slowest.
Points run in worker processes (``ProcessPoolExecutor``) or on a Dask cluster; results are put back in grid
order, so they do not depend on which point finishes first. A point that fails is recorded with its reason.
"""

from __future__ import annotations

import ast
import itertools
import math
import operator
import os
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from .errors import FlexsimError, SpecError


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


class ParameterTable(_Strict):
    values: list[float] = Field(min_length=1)
    path: str | None = None
    name: str | None = None
    set: dict[str, str] | None = None

    @model_validator(mode="after")
    def _form(self):
        if (self.path is None) == (self.set is None):
            raise ValueError("give either path (one aircraft-file path) or name and set (paths = expressions)")
        if self.set is not None and not self.name:
            raise ValueError("a parameter with set = {...} needs a name (used in the expressions)")
        if self.set is not None and not self.name.isidentifier():
            raise ValueError(f"parameter name {self.name!r} must be an identifier")
        return self

    @property
    def label(self) -> str:
        return self.name or self.path


class StudyTable(_Strict):
    label: str = Field(min_length=1)
    parameters: list[ParameterTable] = Field(min_length=1)
    steps: list[str] = Field(min_length=1)  # labels of the scenario steps run at every point
    point_label: str = ""  # a format string of the parameter names, e.g. "x={x_bar:.2f}"
    plot: Literal["auto", "none"] = "auto"


_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
        ast.Pow: operator.pow, ast.USub: operator.neg, ast.UAdd: operator.pos}
_FUNCS = {"sqrt": math.sqrt, "sin": math.sin, "cos": math.cos, "tan": math.tan, "radians": math.radians,
          "degrees": math.degrees, "abs": abs, "min": min, "max": max}


def evaluate(expr: str, names: dict[str, float]) -> float:
    """Arithmetic on numbers and parameter names (+ - * / **, sqrt, sin, cos, tan, radians, degrees, abs,
    min, max, pi); anything else is refused."""

    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
            return float(node.value)
        if isinstance(node, ast.Name):
            if node.id == "pi":
                return math.pi
            if node.id in names:
                return float(names[node.id])
            raise ValueError(f"unknown name {node.id!r}")
        if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
            return _OPS[type(node.op)](ev(node.left), ev(node.right))
        if isinstance(node, ast.UnaryOp) and type(node.op) in _OPS:
            return _OPS[type(node.op)](ev(node.operand))
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in _FUNCS:
            return float(_FUNCS[node.func.id](*(ev(a) for a in node.args)))
        raise ValueError("only arithmetic on numbers and parameter names is allowed")

    return ev(ast.parse(expr, mode="eval"))


def grid(study: StudyTable) -> list[dict]:
    """Every point: {'index', 'values': {label: value}, 'overrides': {path: value}, 'label'}."""
    points = []
    for i, combo in enumerate(itertools.product(*(p.values for p in study.parameters))):
        values = {p.label: v for p, v in zip(study.parameters, combo)}
        names = {p.name: v for p, v in zip(study.parameters, combo) if p.name}
        overrides = {}
        for p, v in zip(study.parameters, combo):
            if p.path is not None:
                overrides[p.path] = v
            else:
                for path, expr in p.set.items():
                    try:
                        overrides[path] = evaluate(expr, names)
                    except (ValueError, SyntaxError, ZeroDivisionError, TypeError) as e:
                        raise SpecError(f"study {study.label!r}: {path} = {expr!r}: {e}") from None
        try:
            label = study.point_label.format(**{**{k: v for k, v in values.items() if k.isidentifier()}, **names})
        except (KeyError, ValueError, IndexError) as e:
            raise SpecError(f"study {study.label!r}: point_label {study.point_label!r}: {e}") from None
        points.append({"index": i, "values": values, "overrides": overrides,
                       "label": label or ", ".join(f"{k}={v:g}" for k, v in values.items())})
    return points


def without_times(x):
    """A copy of results less their wall times ('seconds'), the one part that differs from run to run (used to
    check that serial, worker-process and Dask runs agree)."""
    if isinstance(x, dict):
        return {k: without_times(v) for k, v in x.items() if k != "seconds"}
    if isinstance(x, list):
        return [without_times(v) for v in x]
    return x


def run_point(scenario: str, study_index: int, point: dict, out: str) -> dict:
    """Run the study's steps at one point (in a worker): the flutter, divergence, trim, stability and time-run
    entries of that point, or the failure that stopped it."""
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    from pathlib import Path

    from .scenario import Runner, load_scenario

    try:
        from .scenario import ScenarioFile, read_toml, validate

        study = validate(ScenarioFile, read_toml(Path(scenario)), scenario).study[study_index]
        scen, specs = load_scenario(scenario, point["overrides"], study.steps)
        keep = [i for i, st in enumerate(scen.step) if st.label in study.steps]
        sub = scen.model_copy(update={"step": [scen.step[i] for i in keep]})
        runner = Runner(sub, [specs[i] for i in keep], Path(out), figures=False, configuration=point["label"])
        res = runner.run()
        return {"index": point["index"], "ok": not res["failures"], "failures": res["failures"],
                **{k: res[k] for k in ("flutter", "divergence", "trim", "stability", "time_runs")}}
    except FlexsimError as e:
        return {"index": point["index"], "ok": False, "failures": [str(e)], "flutter": [], "divergence": [],
                "trim": [], "stability": [], "time_runs": []}


def run_points(scenario: str, study_index: int, points: list[dict], out: str, workers: int | None = None,
               scheduler: str | None = None, progress=None) -> list[dict]:
    """All points, in grid order: locally in worker processes (``workers``, default all cores; 1 = in this
    process) or on the Dask scheduler at ``scheduler`` (tcp://host:port)."""
    args = [(scenario, study_index, p, out) for p in points]
    if scheduler:
        from dask.distributed import Client

        with Client(scheduler) as client:
            futures = [client.submit(run_point, *a, pure=False) for a in args]
            results = []
            for f in futures:
                results.append(f.result())
                if progress:
                    progress()
    else:
        workers = workers or min(os.cpu_count() or 1, len(points))
        if workers <= 1 or len(points) == 1:
            results = []
            for a in args:
                results.append(run_point(*a))
                if progress:
                    progress()
        else:
            with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
                futures = [pool.submit(run_point, *a) for a in args]
                results = []
                for f in futures:
                    results.append(f.result())
                    if progress:
                        progress()
    return sorted(results, key=lambda r: r["index"])
