"""Typed analysis failures (flexsim/errors.py, flexsim/numerics.py): numpy's and scipy's numerical outcomes become
AnalysisError subclasses where they happen (a failure entry, exit status 3), and any other exception out of a step
(a ValueError of flexsim's own code: a bug) is an internal failure (exit status 1), never an analysis failure."""

import json
from dataclasses import replace

import numpy as np
import pytest

import flexsim.scenario.steps as steps
from flexsim.cli import main
from flexsim.errors import AnalysisError, NoRoot, NotConverged, SingularMatrix
from flexsim.linear.second_order import second_order_model
from flexsim.numerics import bracketed_root, linear_algebra
from flexsim.stability.eigen import eigen

SCENARIO = """title = "failures"

[section]
a = -0.2
e = -0.1
mu = 20.0
r2 = 0.24
sigma = 0.4
b = 1.0
omega_theta = 100.0
density = 1.225

[[step]]
kind = "modes"
label = "{first}"
case = "section"
aero = ["QS"]
at_speeds = [50.0]

[[step]]
kind = "modes"
label = "after"
case = "section"
aero = ["QS"]
at_speeds = [50.0]
"""


def _run_with(tmp_path, monkeypatch, error: Exception, first: str):
    """The scenario with its first step raising ``error``; the second runs as usual."""
    real = steps.step_runner

    def step_runner(kind):
        def run(step, spec, ctx):
            if step.label == first:
                raise error
            return real(kind)(step, spec, ctx)
        return run

    monkeypatch.setattr(steps, "step_runner", step_runner)  # the runner imports it from there when it runs
    (tmp_path / "s.toml").write_text(SCENARIO.format(first=first))
    status = main(["run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"), "--quiet", "--no-figures"])
    return status, json.loads((tmp_path / "out" / "results.json").read_text())


def test_a_value_error_of_flexsims_code_is_an_internal_failure(tmp_path, monkeypatch):
    status, res = _run_with(tmp_path, monkeypatch, ValueError("a bug"), "buggy")
    assert status == 1
    (fail,) = res["failures"]  # "<label>: <message>"
    assert fail.startswith("buggy: internal error: ValueError: a bug")
    assert [m["step"] for m in res["modes"]] and {m["step"] for m in res["modes"]} == {"after"}  # the run went on


@pytest.mark.parametrize("error", [SingularMatrix("E singular"), NotConverged("no trim"), NoRoot("no sign change")])
def test_a_numerical_outcome_is_an_analysis_failure(tmp_path, monkeypatch, error):
    status, res = _run_with(tmp_path, monkeypatch, error, "numerical")
    assert status == 3
    (fail,) = res["failures"]
    assert fail == f"numerical: {error}"
    assert {m["step"] for m in res["modes"]} == {"after"}


def test_numpys_linear_algebra_errors_become_singular_matrix():
    with pytest.raises(SingularMatrix, match=r"the system: Singular matrix \(LinAlgError\)"):
        with linear_algebra("the system"):
            np.linalg.solve(np.zeros((2, 2)), np.ones(2))
    with pytest.raises(ValueError, match="a bug"):  # not a linear-algebra outcome: untouched
        with linear_algebra("the system"):
            raise ValueError("a bug")


def test_a_singular_descriptor_matrix_is_a_singular_matrix_failure():
    """A linear model whose E is singular (a massless coordinate): the p method's eigenproblem is an analysis
    failure, typed, not a ValueError."""
    lin = second_order_model(np.ones((1, 1)), np.zeros((1, 1)), np.ones((1, 1)))
    E = lin.E.copy()
    E[1, 1] = 0.0  # the coordinate's mass
    with pytest.raises(SingularMatrix, match="state matrix"):
        eigen(replace(lin, E=E))
    assert issubclass(SingularMatrix, AnalysisError)


def test_brent_without_a_sign_change_is_no_root_and_its_roots_are_brents():
    with pytest.raises(NoRoot, match="different signs"):
        bracketed_root(lambda x: x * x + 1.0, 0.0, 1.0, xtol=1e-12)
    assert bracketed_root(lambda x: x * x - 2.0, 0.0, 2.0, xtol=1e-14, rtol=1e-14) == pytest.approx(np.sqrt(2.0),
                                                                                                  rel=1e-13)
    calls = []

    def f(x):
        calls.append(x)
        return np.cos(x) - x

    bracketed_root(f, 0.0, 1.0, xtol=1e-12)
    assert calls.count(0.0) == 1 and calls.count(1.0) == 1  # the ends once: as brentq alone evaluates them
    with pytest.raises(ValueError, match="a bug"):  # a failure of the function itself passes through
        bracketed_root(lambda x: (_ for _ in ()).throw(ValueError("a bug")), 0.0, 1.0)


_WITHOUT_THE_PACKAGE = """
import sys
import numpy as np
from flexsim.numerics import bracketed_root, optimal_assignment
from flexsim.errors import NotConverged


def cases(root, not_converged, message):
    # by root (bracketed_root or brentq): roots as the analyses refine them (their tolerances) and a tight one,
    # then a no-convergence (message(e)) and a NaN (ValueError)
    out = []
    for c in (0.1, 0.7, 2.0, 5.0):
        out.append(root(lambda x, c=c: np.cos(c * x) - x ** 3 + 0.1 * np.exp(-x), 0.0, 2.0, xtol=1e-9, rtol=1e-12))
        out.append(root(lambda x, c=c: np.tanh(c * (x - 0.3)) + 1e-3 * x, -1.0, 1.0, xtol=2e-12 * c))
    try:
        root(lambda x: np.cos(x) - x, 0.0, 1.0, xtol=1e-15, rtol=1e-15, maxiter=3)
    except not_converged as e:
        out.append(message(e))
    try:
        root(lambda x: np.nan if 0.2 < x < 0.8 else x - 0.5, 0.0, 1.0)
    except ValueError as e:
        out.append(str(e))
    return out


rng = np.random.default_rng(7)
found = cases(bracketed_root, NotConverged, str)
costs = [rng.random((n, n)) for n in (3, 12, 40)] + [rng.random((5, 8)), np.ones((4, 4)), np.eye(6)]
assignments = [tuple(a.tolist() for a in optimal_assignment(c)) for c in costs]
alone = "scipy.optimize" not in sys.modules  # Brent's method and the assignment without the package
from scipy.optimize import brentq, linear_sum_assignment
import flexsim.numerics as numerics
assert numerics._optimize_part("_lsap").linear_sum_assignment is linear_sum_assignment  # one module, the package's
expected = cases(brentq, RuntimeError, lambda e: f"Brent's method: {e}")
same = found == expected and all(type(a) is type(b) for a, b in zip(found, expected))
same_assignments = assignments == [tuple(a.tolist() for a in linear_sum_assignment(c)) for c in costs]
print(alone, same, same_assignments, len(found))
"""


def test_brent_and_the_assignment_are_scipys_own_bit_for_bit_without_scipy_optimize():
    """numerics.bracketed_root and optimal_assignment in a process that has not imported scipy.optimize (a
    flutter run's: its package's __init__ costs 0.13-0.17 s of CPU) load only scipy.optimize's compiled modules,
    and give scipy.optimize.brentq's roots (==, floats), its errors (no convergence, NaN) and
    linear_sum_assignment's assignments exactly; the package imported later uses the same module."""
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _WITHOUT_THE_PACKAGE], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "True", "True", "10"], out.stdout + out.stderr


def test_a_scipy_without_those_compiled_parts_takes_its_public_functions(monkeypatch):
    """Where this scipy has no such private module or name (numerics._private None), bracketed_root and
    optimal_assignment are scipy.optimize.brentq and linear_sum_assignment themselves: the same roots and
    assignments, a no-convergence still NotConverged."""
    from scipy.optimize import brentq, linear_sum_assignment

    import flexsim.numerics as numerics

    def missing(name):
        raise ImportError(f"no {name}")
    monkeypatch.setattr(numerics, "_optimize_part", missing)
    f = lambda x: np.cos(2.0 * x) - x ** 3  # noqa: E731
    assert numerics.bracketed_root(f, 0.0, 2.0, xtol=1e-9) == brentq(f, 0.0, 2.0, xtol=1e-9)
    with pytest.raises(NotConverged):
        numerics.bracketed_root(lambda x: np.cos(x) - x, 0.0, 1.0, xtol=1e-15, rtol=1e-15, maxiter=3)
    c = np.random.default_rng(3).random((7, 7))
    assert [a.tolist() for a in numerics.optimal_assignment(c)] == [a.tolist() for a in linear_sum_assignment(c)]
