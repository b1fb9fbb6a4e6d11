"""Numerical outcomes of numpy and scipy as typed analysis failures (flexsim/errors.py), where they happen: a
singular system or an eigenproblem that did not converge (LinAlgError) is a SingularMatrix, a bracket without a
sign change a NoRoot and Brent's method out of iterations a NotConverged. Everything else an analysis raises that is
not an AnalysisError is a bug (scenario/runner.py reports it as internal)."""

from __future__ import annotations

import importlib
import importlib.machinery
import importlib.util
import os
import sys
from contextlib import contextmanager

import numpy as np

from .errors import NoRoot, NotConverged, SingularMatrix


@contextmanager
def linear_algebra(what: str):
    """numpy's and scipy's LinAlgError inside as SingularMatrix(``what``: the problem, and numpy's message)."""
    try:
        yield
    except np.linalg.LinAlgError as e:
        raise SingularMatrix(f"{what}: {e} (LinAlgError)") from e


def bracketed_root(f, a: float, b: float, xtol: float = 2e-12, rtol: float = 4 * np.finfo(float).eps,
                   maxiter: int = 100) -> float:
    """The root of f in [a, b] by Brent's method (scipy.optimize.brentq, its defaults): NoRoot if f(a) and f(b)
    have the same sign, NotConverged if the iterations run out. Failures of f itself pass through (an
    AnalysisError of the analysis it evaluates). Brent's method is brentq's own compiled code (scipy/optimize/Zeros/
    brentq.c, through ``_optimize_part``), called as brentq calls it, so the root is brentq's bit for bit
    (tests/test_failures.py)."""
    if xtol <= 0 or rtol < 4 * np.finfo(float).eps or maxiter < 1:
        raise ValueError(f"Brent's method: xtol {xtol:g} must be > 0, rtol {rtol:g} >= 4 eps, maxiter {maxiter} >= 1")
    fa = f(a)
    fb = f(b)
    if fa * fb > 0:  # brentq's own test (its message)
        raise NoRoot("f(a) and f(b) must have different signs")
    g = _cached(f, {a: fa, b: fb})
    try:
        brent = _private("_zeros", "_brentq")
        if brent is None:  # a scipy whose private parts differ: its public function (the package imported)
            from scipy.optimize import brentq

            return brentq(g, a, b, xtol=xtol, rtol=rtol, maxiter=maxiter)
        return brent(_not_nan(g), a, b, xtol, rtol, int(maxiter), (), False, True)
    except RuntimeError as e:
        raise NotConverged(f"Brent's method: {e}") from e


def optimal_assignment(cost: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(rows, cols) of the assignment of least total ``cost``: scipy.optimize.linear_sum_assignment itself (its
    compiled module, through ``_optimize_part``)."""
    assign = _private("_lsap", "linear_sum_assignment")
    if assign is None:
        from scipy.optimize import linear_sum_assignment as assign
    return assign(cost)


def _private(module: str, name: str):
    """``name`` of scipy.optimize's compiled ``module`` (``_optimize_part``), or None where this scipy has no such
    module or name (its public functions serve then, at the package's import cost)."""
    try:
        return getattr(_optimize_part(module), name, None)
    except ImportError:
        return None


def _optimize_part(name: str):
    """scipy.optimize's compiled module ``name`` (_zeros: Brent's method; _lsap: linear_sum_assignment) without
    the rest of scipy.optimize: importing the package runs its __init__, which loads linprog, shgo, scipy.spatial,
    scipy.fft and scipy.special (0.13-0.17 s of CPU in a flutter run, which needs these two functions only). Once
    the package is imported, its own module; before, the module alone, loaded from the package's folder by
    Python's own extension loader and kept under its own name in sys.modules, where the package finds it when it
    is imported later (the same module object, one copy). Where the module is not a compiled file of that folder
    (another scipy), imported with its package."""
    full = f"scipy.optimize.{name}"
    if full in sys.modules:
        return sys.modules[full]
    if "scipy.optimize" not in sys.modules:
        import scipy

        spec = importlib.machinery.PathFinder.find_spec(full, [os.path.join(os.path.dirname(scipy.__file__),
                                                                            "optimize")])
        if spec is not None and isinstance(spec.loader, importlib.machinery.ExtensionFileLoader):
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
            return sys.modules.setdefault(full, module)
    return importlib.import_module(full)


def _not_nan(f):
    """f, raising brentq's ValueError where it is NaN (scipy.optimize.brentq wraps f so: Brent's method cannot go
    on from a NaN)."""
    def g(x):
        fx = f(x)
        if np.isnan(fx):
            raise ValueError(f"The function value at x={x} is NaN; solver cannot continue.")
        return fx
    return g


def _cached(f, known: dict):
    """f with the values at the bracket's ends already known (brentq evaluates the ends first)."""
    def g(x):
        return known[x] if x in known else f(x)
    return g
