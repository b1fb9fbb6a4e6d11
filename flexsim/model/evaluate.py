"""Fast numerical evaluation of CasADi functions into dense numpy arrays.

Converting CasADi matrices to numpy costs more than evaluating them for models of a hundred states
(TOOLING.md); the buffer API writes the results straight into preallocated numpy arrays.
"""

from __future__ import annotations

import casadi as ca
import numpy as np


class DenseFunction:
    """Evaluate ``f`` with dense numpy outputs: ``DenseFunction(f)(*args) -> tuple of arrays`` (copies)."""

    def __init__(self, f: ca.Function):
        mx = f.mx_in()
        self.f = ca.Function(f"{f.name()}_dense", mx, [ca.densify(o) for o in f.call(mx)])
        self.shapes = [self.f.size_out(i) for i in range(self.f.n_out())]
        self.n_in = [self.f.nnz_in(i) for i in range(self.f.n_in())]
        self._buf, self._trig = self.f.buffer()
        self._out = [np.zeros(r * c) for r, c in self.shapes]
        for i, o in enumerate(self._out):
            self._buf.set_res(i, memoryview(o))
        self._in = [np.zeros(n) for n in self.n_in]
        for i, a in enumerate(self._in):
            self._buf.set_arg(i, memoryview(a))

    def __call__(self, *args):
        for dst, a in zip(self._in, args):
            dst[:] = np.asarray(a, dtype=float).ravel()
        self._trig()
        return tuple(o.reshape(shape, order="F").copy() for o, shape in zip(self._out, self.shapes))


class Remembered:
    """``Remembered(f)(*args)``: ``f(*args)`` (a DenseFunction: a tuple of arrays), its last call's results given
    again (copies) where the arguments are the same bit for bit, so that a caller that evaluates the same point
    twice (a trim's last iterate: its jacobian, its residual test, its unknowns) evaluates it once. ``f`` must be
    a function of its arguments alone (CasADi's are)."""

    def __init__(self, f):
        self.f = f
        self._args: list[np.ndarray] | None = None
        self._out: tuple | None = None

    def __call__(self, *args):
        new = [np.array(a, dtype=float).ravel() for a in args]
        if self._args is None or len(new) != len(self._args) or not all(
                a.shape == b.shape and np.array_equal(a, b) for a, b in zip(new, self._args)):
            self._out, self._args = None, None
            out = self.f(*args)
            self._out, self._args = tuple(o.copy() for o in out), new
            return out
        return tuple(o.copy() for o in self._out)


def densified(f: ca.Function) -> ca.Function:
    """The SX function ``f`` with dense outputs (same name, same instructions): what BufferFunction and the
    compiled libraries evaluate, so that no sparse-to-dense step runs per call."""
    sx = f.sx_in()
    return ca.Function(f.name(), sx, [ca.densify(o) for o in f.call(sx)],
                       [f.name_in(i) for i in range(f.n_in())], [f.name_out(i) for i in range(f.n_out())])


class BufferFunction:
    """Evaluate a function with dense outputs (``densified``, or a library compiled from one) straight through
    CasADi's buffer API: ``BufferFunction(f)(*args)`` returns views of preallocated output arrays (column-major
    shapes), valid until the next call; no wrapper function, no copies."""

    def __init__(self, f: ca.Function):
        self.f = f
        self.shapes = [f.size_out(i) for i in range(f.n_out())]
        if any(f.nnz_out(i) != r * c for i, (r, c) in enumerate(self.shapes)):
            raise ValueError(f"{f.name()}: BufferFunction needs dense outputs (use densified)")
        self._buf, self._trig = f.buffer()
        self._in = [np.zeros(f.nnz_in(i)) for i in range(f.n_in())]
        flat = [np.zeros(r * c) for r, c in self.shapes]
        for i, a in enumerate(self._in):
            self._buf.set_arg(i, memoryview(a))
        for i, o in enumerate(flat):
            self._buf.set_res(i, memoryview(o))
        self._out = tuple(o.reshape(shape, order="F") for o, shape in zip(flat, self.shapes))

    def __call__(self, *args):
        for dst, a in zip(self._in, args):
            dst[:] = a if np.ndim(a) <= 1 else np.ravel(a, order="F")
        self._trig()
        return self._out
