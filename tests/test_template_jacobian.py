"""model/template_jacobian.py: the forward jacobian of rows made of repeated pieces by one template per kind is
CasADi's forward-mode jacobian, the same sparsity and the same numbers bit for bit."""

import casadi as ca
import numpy as np

from flexsim.model import template_jacobian
from flexsim.model.template_jacobian import forward_jacobian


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


def test_forward_jacobian_is_casadis_bit_for_bit(monkeypatch):
    e, x, p, units = _pieces()
    made = []
    build = template_jacobian._template_jacobian
    monkeypatch.setattr(template_jacobian, "_template_jacobian", lambda *a: made.append(a[2]) or build(*a))
    J = forward_jacobian(e, x, units)
    assert len(made) >= 3 and any(made)  # templates made, some with divisors kept as numbers
    ref = ca.jacobian(e, x, {"allow_reverse": False})
    assert J.sparsity() == ref.sparsity()
    f = ca.Function("f", [x, p], [J, ref])
    rng = np.random.default_rng(3)
    for _ in range(3):
        a, b = f(rng.normal(size=x.numel()), rng.normal())
        assert np.array_equal(np.asarray(a.nonzeros()), np.asarray(b.nonzeros()))


def test_forward_jacobian_without_units_is_casadis():
    e, x, p, units = _pieces(4)
    J = forward_jacobian(e, x, [-1] * e.numel())
    ref = ca.jacobian(e, x, {"allow_reverse": False})
    f = ca.Function("f", [x, p], [J, ref])
    a, b = f(np.linspace(-1, 1, x.numel()), 0.7)
    assert J.sparsity() == ref.sparsity() and np.array_equal(np.asarray(a.nonzeros()), np.asarray(b.nonzeros()))
