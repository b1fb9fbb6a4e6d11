"""Parameter studies: a grid over aircraft-file parameters, each point running some of a scenario's steps.

Parameters are addressed by their path in the aircraft file (``component.wing_right.root.x``,
``mass.tip_store.offset.x``, ``engine.engine_outer_right.s``; see :func:`flexsim.spec.load_aircraft`), either
directly (``path`` with ``values``) or as a named parameter whose values set several paths through arithmetic
expressions (``name``, ``values``, ``set = {path = "expression"}``), for linked changes such as moving a wing
and the rigid-body CG together. The grid is the Cartesian product of the parameters, first parameter slowest.
Points run in worker processes (``ProcessPoolExecutor``) or on a Dask cluster, through a worker function the
scenario runner passes in; results come back in grid order, so they do not depend on which point finishes
first.
"""

from __future__ import annotations

import ast
import itertools
import math
import operator
import os
import re
import string
import threading
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from typing import Annotated, Callable, Literal, TypeVar

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, model_validator

from . import interrupts
from .errors import SpecError
from .processes import stop_pool

T = TypeVar("T")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


MAX_POINTS = 10_000  # points of one study grid
MAX_EXPRESSION = 500  # characters of one expression
MAX_LABEL = 200  # characters of a point label (format string and result)
MAX_MAGNITUDE = 1e100  # of any intermediate value of an expression
MAX_EXPONENT = 100.0  # of a power
MAX_DEPTH = 50  # nesting of an expression


def _printable(v: str) -> str:
    if any(ord(c) < 32 or 0x7F <= ord(c) < 0xA0 or 0x202A <= ord(c) <= 0x202E or 0x2066 <= ord(c) <= 0x2069
           for c in v):
        raise ValueError("must not contain control characters")
    return v


Label = Annotated[str, Field(min_length=1, max_length=100), AfterValidator(_printable)]


class ParameterTable(_Strict):
    values: list[float] = Field(min_length=1, max_length=MAX_POINTS)
    path: Annotated[str, Field(max_length=500)] | None = None
    name: Annotated[str, Field(max_length=50)] | None = None
    set: Annotated[dict[Annotated[str, Field(max_length=500)], Annotated[str, Field(max_length=MAX_EXPRESSION)]],
                   Field(max_length=100)] | None = None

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
    label: Label
    parameters: list[ParameterTable] = Field(min_length=1, max_length=10)
    steps: list[str] = Field(min_length=1, max_length=100)  # labels of the scenario steps run at every point
    point_label: Annotated[str, Field(max_length=MAX_LABEL), AfterValidator(_printable)] = ""
    plot: Literal["auto", "none"] = "auto"

    @model_validator(mode="after")
    def _size(self):
        n = math.prod(len(p.values) for p in self.parameters)
        if n > MAX_POINTS:
            raise ValueError(f"the grid has {n} points, more than the {MAX_POINTS} allowed")
        for p in self.parameters:
            if len(set(p.values)) < len(p.values):
                twice = next(v for i, v in enumerate(p.values) if v in p.values[:i])
                raise ValueError(f"parameter {p.label!r} repeats the value {twice:g} (each point of the grid once)")
        label_parts(self.point_label, self.label_names())
        return self

    def label_names(self) -> list[str]:
        """The names a point label can show: the parameters' names (and paths that are identifiers)."""
        return [p.label for p in self.parameters if p.label.isidentifier()]


def label_parts(fmt: str, names: list[str]) -> list[tuple[str, str | None, str, str | None]]:
    """A point label's parts (literal text, parameter name, format spec, conversion) as string.Formatter parses
    them, each field checked: a parameter's name (no attribute access, indexing or position), a literal format
    spec (no nested fields) that a number accepts, widths and precisions at most MAX_LABEL; else ValueError."""
    where = f"point_label {_short(fmt)}"
    try:
        parts = list(string.Formatter().parse(fmt))
    except ValueError as e:
        raise ValueError(f"{where} is not a format string ({e})") from None
    for _, name, spec, conversion in parts:
        if name is None:
            continue
        if not name or name.isdigit():
            raise ValueError(f"{where}: a field must name a parameter ({', '.join(names) or 'none has a name'}), "
                             "not a position")
        if not name.isidentifier():
            raise ValueError(f"{where}: field {_short(name)} is not a parameter name (attribute access and indexing "
                             "are not allowed)")
        if name not in names:
            raise ValueError(f"{where}: no parameter named {name!r} (have {', '.join(names) or 'none with a name'})")
        if conversion not in _CONVERSIONS:
            raise ValueError(f"{where}: field {name!r} has the conversion !{conversion} (allowed: !r, !s, !a)")
        if "{" in spec or "}" in spec:
            raise ValueError(f"{where}: field {name!r} has a nested field in its format spec {_short(spec)} (not "
                             "allowed: write the width and precision as numbers)")
        if any(int(w) > MAX_LABEL for w in re.findall(r"\d+", spec)):
            raise ValueError(f"{where}: a width or precision above {MAX_LABEL}")
        try:
            format(_CONVERSIONS[conversion](1.0), spec)
        except ValueError as e:
            raise ValueError(f"{where}: field {name!r}: {e}") from None
    return parts


_CONVERSIONS = {None: lambda v: v, "r": repr, "s": str, "a": ascii}


def format_label(parts, values: dict[str, float]) -> str:
    """The label of the point with parameter ``values`` from label_parts: each field's value formatted by its
    own spec, nothing else looked up."""
    return "".join(text + ("" if name is None else format(_CONVERSIONS[conversion](values[name]), spec))
                   for text, name, spec, conversion in parts)


_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
        ast.Pow: operator.pow, ast.USub: operator.neg, ast.UAdd: operator.pos}
_FUNCS = {"sqrt": (math.sqrt, 1), "sin": (math.sin, 1), "cos": (math.cos, 1), "tan": (math.tan, 1),
          "radians": (math.radians, 1), "degrees": (math.degrees, 1), "abs": (abs, 1), "min": (min, None),
          "max": (max, None)}


def evaluate(expr: str, names: dict[str, float]) -> float:
    """Real arithmetic on numbers and parameter names (+ - * / **, sqrt, sin, cos, tan, radians, degrees, abs,
    min, max, pi); anything else is refused, and so is any value beyond 1e100 in magnitude, a power above 100,
    a complex or non-finite result, or an expression longer than 500 characters or nested deeper than 50."""
    if len(expr) > MAX_EXPRESSION:
        raise ValueError(f"the expression has {len(expr)} characters, more than {MAX_EXPRESSION}")

    def real(v) -> float:
        if isinstance(v, complex) or not isinstance(v, (int, float)):
            raise ValueError("the result is not a real number")
        v = float(v)
        if not math.isfinite(v) or abs(v) > MAX_MAGNITUDE:
            raise ValueError(f"a value ({v:g}) is beyond {MAX_MAGNITUDE:g} in magnitude")
        return v

    def ev(node, depth=0):
        if depth > MAX_DEPTH:
            raise ValueError(f"the expression is nested deeper than {MAX_DEPTH}")
        if isinstance(node, ast.Expression):
            return ev(node.body, depth + 1)
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            return real(node.value)
        if isinstance(node, ast.Name):
            if node.id == "pi":
                return math.pi
            if node.id in names:
                return real(names[node.id])
            raise ValueError(f"unknown name {node.id!r}")
        if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
            a, b = ev(node.left, depth + 1), ev(node.right, depth + 1)
            if isinstance(node.op, ast.Pow):
                if abs(b) > MAX_EXPONENT:
                    raise ValueError(f"the exponent {b:g} is beyond {MAX_EXPONENT:g}")
                if a < 0 and b != int(b):
                    raise ValueError(f"({a:g}) ** {b:g} is not a real number")
                if a == 0 and b < 0:
                    raise ValueError("0 to a negative power")
            return real(_OPS[type(node.op)](a, b))
        if isinstance(node, ast.UnaryOp) and type(node.op) in _OPS:
            return real(_OPS[type(node.op)](ev(node.operand, depth + 1)))
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in _FUNCS \
                and not node.keywords:
            fn, n_args = _FUNCS[node.func.id]
            if (n_args is not None and len(node.args) != n_args) or not node.args:
                raise ValueError(f"{node.func.id}() takes {n_args or 'one or more'} argument(s)")
            return real(fn(*(ev(a, depth + 1) for a in node.args)))
        raise ValueError("only arithmetic on numbers and parameter names is allowed")

    try:
        tree = ast.parse(expr, mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError) as e:
        raise ValueError(f"not an expression ({type(e).__name__})") from None
    return ev(tree)


def grid(study: StudyTable) -> list[dict]:
    """Every point: {'index', 'values': {label: value}, 'overrides': {path: value}, 'label'}; a bad expression
    or point label, or a point label that two points share, is a SpecError naming the study, the points and the
    expression. Without point_label a point is labelled "name=value, ..." (values to 6 digits, or in full where
    that would label two points alike)."""
    parts = label_parts(study.point_label, study.label_names()) if study.point_label else None
    points = []
    for i, combo in enumerate(itertools.product(*(p.values for p in study.parameters))):
        values = {p.label: v for p, v in zip(study.parameters, combo)}
        names = {p.name: v for p, v in zip(study.parameters, combo) if p.name}
        where = f"study {study.label!r}, point {i + 1} ({', '.join(f'{k}={v:g}' for k, v in values.items())})"
        overrides = {}
        for p, v in zip(study.parameters, combo):
            if p.path is not None:
                overrides[p.path] = v
            else:
                for path, expr in p.set.items():
                    try:
                        overrides[path] = evaluate(expr, names)
                    except (ValueError, ArithmeticError, TypeError, RecursionError, MemoryError) as e:
                        raise SpecError(f"{where}: {path} = {_short(expr)}: {e}") from None
        label = ""
        if parts is not None:
            try:
                label = format_label(parts, values)
            except (ValueError, OverflowError) as e:
                raise SpecError(f"{where}: point_label {_short(study.point_label)}: {e}") from None
            if len(label) > MAX_LABEL:
                raise SpecError(f"{where}: point_label gives {len(label)} characters, more than {MAX_LABEL}")
        points.append({"index": i, "values": values, "overrides": overrides,
                       "label": label or ", ".join(f"{k}={v:g}" for k, v in values.items())})
    if len({p["label"] for p in points}) < len(points) and not study.point_label:
        for p in points:
            p["label"] = ", ".join(f"{k}={v!r}" for k, v in p["values"].items())
    first: dict[str, dict] = {}
    for p in points:
        other = first.setdefault(p["label"], p)
        if other is not p:
            raise SpecError(f"study {study.label!r}: point_label {_short(study.point_label)} gives {_point(other)} and "
                            f"{_point(p)} the same label {p['label']!r} (labels name the points in the results: show "
                            "more digits or another parameter)")
    return points


def _point(p: dict) -> str:
    return f"point {p['index'] + 1} ({', '.join(f'{k}={v!r}' for k, v in p['values'].items())})"


def _short(text: str, n: int = 80) -> str:
    text = repr(text)
    return text if len(text) <= n else text[: n - 3] + "..."


TIMED = ("seconds", "cases_per_s")  # the entries' wall times and the rates made of them


def without_times(x):
    """A copy of results less their wall times ('seconds', and a loads envelope's 'cases_per_s'), the one part
    that differs from run to run (used to check that serial, worker-process and Dask runs agree)."""
    if isinstance(x, dict):
        return {k: without_times(v) for k, v in x.items() if k not in TIMED}
    if isinstance(x, list):
        return [without_times(v) for v in x]
    return x


SCHEDULER_TIMEOUT = 5.0  # s, to connect to a Dask scheduler


class Interrupted(BaseException):
    """A study interrupted (Ctrl-C, SIGTERM): the results of the points that finished (by index) and the cause."""

    def __init__(self, done: dict, cause: BaseException):
        super().__init__(str(cause) or type(cause).__name__)
        self.done, self.cause = done, cause


def _worker_start() -> None:
    """A local worker process's initializer: Ctrl-C is left to the parent, which cancels the queued points and ends
    the workers; flexsim's threads are off (flexsim/threads.py: one worker process per core, no core free for
    them)."""
    import signal

    from . import threads

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threads.disable()


def dask_client(scheduler: str):
    """A client of the Dask scheduler at ``scheduler``, or SchedulerError within SCHEDULER_TIMEOUT seconds."""
    from .errors import SchedulerError

    try:
        from dask.distributed import Client

        return Client(scheduler, timeout=SCHEDULER_TIMEOUT)
    except (OSError, TimeoutError, ValueError, TypeError) as e:
        raise SchedulerError(f"cannot use the Dask scheduler at {scheduler!r} ({type(e).__name__}: {e}; tried for "
                             f"{SCHEDULER_TIMEOUT:g} s)") from None


_task_lock = threading.Lock()


def one_at_a_time(worker: Callable[..., T], *args) -> T:
    """``worker(*args)`` while no other task of this process runs: a Dask worker runs tasks in threads (as many
    as its cores by default), and CasADi is not thread-safe; one task at a time per process is what the local
    worker processes do, and the process's run context (flexsim.context.worker_context) serves each in turn. As in
    the local workers, flexsim's threads are off during the task (flexsim/threads.py)."""
    from . import threads

    with _task_lock, threads.off():
        return worker(*args)


def _scattered(client, args: list[tuple]) -> list[tuple]:
    """``args`` with every argument that all tuples share (the same object: a study's steps, its aircraft files)
    sent to the cluster once (``Client.scatter``, to every worker) and passed by reference, not with each task."""
    if len(args) < 2:
        return args
    shared = [k for k in range(len(args[0])) if not isinstance(args[0][k], (str, int, float, type(None)))
              and all(len(a) == len(args[0]) and a[k] is args[0][k] for a in args)]
    if not shared:
        return args
    sent = {k: client.scatter(args[0][k], broadcast=True, hash=False) for k in shared}
    return [tuple(sent.get(k, v) for k, v in enumerate(a)) for a in args]


def run_points(worker: Callable[..., T], args: list[tuple], workers: int | None = None, scheduler: str | None = None,
               progress: Callable[[int, T], None] | None = None) -> list[T]:
    """``worker(*a)`` for every tuple of ``args``, results in the order of ``args``: locally in worker processes
    (``workers``, default all cores; 1 = in this process) or on the Dask scheduler at ``scheduler``
    (tcp://host:port). ``progress(i, result)`` after each. The worker must be a module-level function (it is
    pickled by name for the worker processes). An interrupt (KeyboardInterrupt, or the CLI's Terminated)
    cancels the queued points, ends the workers and raises Interrupted with the finished points' results."""
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")  # inherited by spawned workers: small matrices, one BLAS thread
    done: dict[int, T] = {}

    def finished(i, r):
        done[i] = r
        if progress:
            progress(i, r)

    if scheduler:
        from .errors import SchedulerError

        client = dask_client(scheduler)
        try:
            args = _scattered(client, args)
            futures = [client.submit(one_at_a_time, worker, *a, pure=False) for a in args]
            try:
                for i, f in enumerate(futures):
                    finished(i, f.result())
            except (OSError, TimeoutError) as e:
                client.cancel(futures)
                raise SchedulerError(f"the Dask scheduler at {scheduler!r} failed ({type(e).__name__}: {e})") from None
            except Exception:
                client.cancel(futures)
                raise
            except BaseException as e:  # an interrupt: cancel what is queued, keep what is done
                interrupts.taken()
                client.cancel(futures)
                raise Interrupted(done, e) from None
        finally:
            client.close()
        return [done[i] for i in range(len(args))]
    workers = workers or min(os.cpu_count() or 1, len(args))
    if workers <= 1 or len(args) <= 1:
        try:
            for i, a in enumerate(args):
                finished(i, worker(*a))
        except Exception:
            raise
        except BaseException as e:
            interrupts.taken()
            raise Interrupted(done, e) from None
        return [done[i] for i in range(len(args))]
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn"), initializer=_worker_start)
    futures = [pool.submit(worker, *a) for a in args]
    try:
        for i, f in enumerate(futures):
            finished(i, f.result())
    except BaseException as e:
        if not isinstance(e, Exception):
            interrupts.taken()
        stop_pool(pool)
        if isinstance(e, Exception):
            raise
        raise Interrupted(done, e) from None
    pool.shutdown(wait=True)
    return [done[i] for i in range(len(args))]
