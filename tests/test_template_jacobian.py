"""model/template_jacobian.py: the forward jacobian of rows made of repeated pieces by one template per kind,
each kind's template one mapped call over its pieces (a ``Pool``'s nonzeros in an MX function), is CasADi's
forward-mode jacobian: the same sparsity, and the same numbers to rounding. Not bit for bit: CasADi folds
constants as it builds SX operations (SXElem::binary, casadi/core/sx_elem.cpp: c1 * (c2 * x) -> (c1 c2) * x and
the like) while it differentiates a piece with its constants as numbers, and the mapped template, its constants
inputs, makes those operations one after the other (template_jacobian's docstring); so the bound asserted is
1e-14 of the largest entry (measured on the block function at 45 elements per wing: 1.3e-16). Rows of no unit are
CasADi's own derivatives, the same expressions in the pool's SX function: bit for bit."""

import casadi as ca
import numpy as np

from flexsim.model import template_jacobian
from flexsim.model.template_jacobian import Pool, forward_jacobian


def _pieces(n: int = 12):
    """Rows of n pieces of two kinds, each with its own constants (products, sums, divisors, a constant under a
    function), reading a shared symbol and a parameter that is not differentiated, with rows of no unit between."""
    x, p = ca.SX.sym("x", 3 * n + 1), ca.SX.sym("p")
    rows, units = [], []
    for k in range(n):
        a, b, c = x[3 * k], x[3 * k + 1], x[3 * k + 2]
        c1, c2, c3 = 0.3 + 0.1 * k, 1.7 - 0.05 * k, 2.0 + (k % 3)  # c3 repeats: divisors shared by some pieces
        if k % 2:
            piece = [ca.sin(c1 * a) * b / c3 + x[-1] * p, ca.sqrt(a * a + c2) - c1 * ca.atan(b / (c + c2)),
                     (a - c2) * (c * c1 + b) / c3]
        else:
            piece = [ca.exp(c1 * a - b) * p + c2 * c, ca.cos(c * c2) * a]
        rows += piece
        units += [k] * len(piece)
        rows.append(a * b + k)
        units.append(-1)
    return ca.vertcat(*rows), x, p, units


def _both(e, x, p, units):
    """(the Deferred jacobian's sparsity, f(x, p) -> (it, CasADi's forward-mode jacobian))."""
    pool = Pool(ca.vertcat(x, p))
    J = forward_jacobian(e, x, units, pool)
    X, P = ca.MX.sym("x", x.numel()), ca.MX.sym("p")
    nz, where = pool.nonzeros(ca.vertcat(X, P))
    ref = ca.Function("ref", [x, p], [ca.jacobian(e, x, {"allow_reverse": False})])
    return J.sparsity(), ref.sparsity_out(0), ca.Function("f", [X, P], [J.mx(nz, where), ref(X, P)])


def test_forward_jacobian_is_casadis_to_rounding(monkeypatch):
    e, x, p, units = _pieces()
    made = []
    build = template_jacobian._template_jacobian
    monkeypatch.setattr(template_jacobian, "_template_jacobian", lambda *a: made.append(a[2]) or build(*a))
    sparsity, ref_sparsity, f = _both(e, x, p, units)
    assert len(made) >= 3 and any(made)  # templates made, some with divisors kept as numbers
    assert sparsity == ref_sparsity
    rng = np.random.default_rng(3)
    for _ in range(3):
        a, b = (np.asarray(m.nonzeros()) for m in f(rng.normal(size=x.numel()), rng.normal()))
        assert np.abs(a - b).max() <= 1e-14 * np.abs(b).max(), np.abs(a - b).max() / np.abs(b).max()


def test_forward_jacobian_without_units_is_casadis():
    e, x, p, units = _pieces(4)
    sparsity, ref_sparsity, f = _both(e, x, p, [-1] * e.numel())
    a, b = f(np.linspace(-1, 1, x.numel()), 0.7)
    assert sparsity == ref_sparsity and np.array_equal(np.asarray(a.nonzeros()), np.asarray(b.nonzeros()))
