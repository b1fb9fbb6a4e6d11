"""model/evaluate.py Remembered: a function's last call given again where the arguments are the same bit for bit
(copies: a caller's change to them does not reach the next caller), evaluated again at any other arguments."""

import casadi as ca
import numpy as np

from flexsim.model.evaluate import DenseFunction, Remembered


def test_remembered_last_call():
    x = ca.SX.sym("x", 3)
    calls = []
    f = DenseFunction(ca.Function("f", [x], [ca.sin(x), ca.dot(x, x)]))

    def counted(*a):
        calls.append(1)
        return f(*a)

    g = Remembered(counted)
    a = np.array([0.1, 0.2, 0.3])
    first = g(a)
    first[0][:] = 7.0  # the caller's copy
    again = g(a.copy())
    assert len(calls) == 1
    assert np.array_equal(again[0], np.sin(a)[:, None]) and np.array_equal(again[1], f(a)[1])
    b = a.copy()
    b[1] = np.nextafter(b[1], 1.0)
    g(b)
    assert len(calls) == 2
    g(np.array([np.nan, 0.0, 0.0]))
    g(np.array([np.nan, 0.0, 0.0]))  # NaN never equals: evaluated again
    assert len(calls) == 4
