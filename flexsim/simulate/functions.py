"""The numerical evaluators time marching needs for one model, kept by the run context: the parametric
right-hand side (per set of free states) and the outputs, in CasADi's virtual machine or compiled to machine
code (flexsim.model.compiled: now, never, or "auto": the cached library, else a background compile while the
virtual machine runs), the strip positions, and the exponential integrator's coefficients of the last trim
marched (a gust family marches one trim many times)."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from ..model.build import Model
from ..model.evaluate import BufferFunction, densified
from .etd import etd_coefficients


class _Evaluator:
    """One function in the virtual machine, or compiled: the evaluator, how it runs, and the library a
    background compile is writing (looked for again by ``refresh``)."""

    def __init__(self, f, mode):
        self.f = densified(f)
        self.pending: Path | None = None
        self.fn, self.kind = self.f, "virtual machine"
        if mode is True:
            from ..model.compiled import CompileError, compiled

            try:
                self.fn, self.kind = compiled(self.f), "compiled"
            except CompileError as e:  # keep the virtual machine, and say so in the history
                self.kind = f"virtual machine (compiling failed: {e})"
        elif mode == "auto":
            from ..model.compiled import compiled_or_pending

            fn, self.kind, lib = compiled_or_pending(self.f)
            if fn is not None:
                self.fn = fn
            else:
                self.pending = lib
        self.buffer = BufferFunction(self.fn)
        self._maps: dict = {}

    @property
    def compiled(self) -> bool:
        """Whether the evaluator runs machine code (a compiled library)."""
        return self.kind == "compiled"

    def refresh(self) -> None:
        """Switch to the library once a background compile has written it."""
        if self.pending is None:
            return
        import casadi as ca

        from ..model.compiled import failed_reason

        if self.pending.exists():
            self.fn, self.kind, self.pending = ca.external(self.f.name(), str(self.pending)), "compiled", None
            self.buffer = BufferFunction(self.fn)
            self._maps.clear()
        elif (why := failed_reason(self.pending)) is not None:
            self.kind, self.pending = f"virtual machine (compiling failed: {why})", None

    def mapped(self, n: int):
        """The function over n columns (two threads), kept per n (a gust family repeats its sizes)."""
        if n not in self._maps:
            if len(self._maps) > 8:
                self._maps.clear()
            self._maps[n] = self.fn.map(n, "thread", 2)
        return self._maps[n]


def _mode(compile) -> bool | str:
    if compile in (True, False, "auto"):
        return compile
    raise ValueError(f"compile must be True, False or 'auto' (got {compile!r})")


class SimulationFunctions:
    def __init__(self, model: Model):
        self.model = model
        self._evaluators: dict = {}
        self._etd: dict = {}
        self._kept: dict = {}

    def rhs(self, free: np.ndarray | None, compile=False) -> tuple["_Evaluator", np.ndarray]:
        """(evaluator of (x, u, w, p) -> (explicit rows, E_dd, rhs_d), dynamic rows)."""
        mode = _mode(compile)
        key = (None if free is None else tuple(int(i) for i in np.sort(free)), mode)
        if key not in self._evaluators:
            f, dyn = self.model.functions.parametric_rhs(free)
            self._evaluators[key] = (_Evaluator(f, mode), dyn)
        ev, dyn = self._evaluators[key]
        ev.refresh()
        return ev, dyn

    def residual(self, compile=False) -> _Evaluator:
        """(xdot, x, u, w, p) -> r, the model's residual (the mass-matrix iteration of exact-beam marches),
        compiled as ``compile`` says."""
        return self._evaluator("residual", self.model.functions.residual, compile)

    def outputs(self, compile=False) -> _Evaluator:
        """(x, xdot, u, w, p) -> outputs, compiled where the right-hand side is (``mapped(n)`` over samples)."""
        return self._evaluator("outputs", self.model.functions.parametric_outputs, compile)

    def wind_positions(self, compile=False) -> BufferFunction:
        """x -> the strips' inertial positions (3, n_strips), as a view valid until the next call; compiled as
        ``compile`` says (the march's right-hand side asks for them at every call: 30k instructions for the
        45-element flying wing's 88 strips, 0.044 ms in the virtual machine, about 0.01 ms compiled; the same
        numbers to rounding: CasADi's generated C evaluates the same operations, bit for bit on this machine)."""
        return self._evaluator("wind positions", self.model.functions.wind_positions, compile).buffer

    def _evaluator(self, name: str, make, compile) -> "_Evaluator":
        """The evaluator of the model's function ``make()`` (one per name and compile mode, kept), refreshed (a
        library compiled in the background since is taken up)."""
        mode = _mode(compile)
        key = (name, mode)
        if key not in self._evaluators:
            self._evaluators[key] = _Evaluator(make(), mode)
        ev = self._evaluators[key]
        ev.refresh()
        return ev

    def etd_coefficients(self, A: np.ndarray, dt: float, K: int):
        """The ETD2 coefficients of A at the sample interval dt and K samples per step (one A at a time: the
        matrices are large)."""
        key = (fingerprint(A), dt, K)
        if key not in self._etd:
            self._etd.clear()
            self._etd[key] = etd_coefficients(A, dt, K)
        return self._etd[key]

    def kept(self, name: str, key: tuple, make):
        """``make()``, kept for the last ``key`` asked under ``name`` (compared by ==; a gust family marches one trim
        many times, so a march's setup from the trim's linear model is made once per trim, not once per run)."""
        held = self._kept.get(name)
        if held is None or held[0] != key:
            held = self._kept[name] = (key, make())
        return held[1]


def fingerprint(a: np.ndarray) -> str:
    """The SHA-1 of an array's values (float64, C order), hashed from its buffer (no copy where it is one)."""
    return hashlib.sha1(np.ascontiguousarray(a, float)).hexdigest()
