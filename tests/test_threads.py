"""flexsim/threads.py: calls side by side give what they give alone (bit for bit), in argument order; an
exception is raised after every thread has ended; no thread outlives the call; and the eigenproblem's blocks and
the block jacobian's halves, side by side, give the numbers of the calls one after the other."""

import threading

import numpy as np
import pytest
import scipy.linalg as sla

from flexsim import threads


def test_results_in_order_and_no_thread_left():
    before = threading.active_count()
    rng = np.random.default_rng(3)
    A, B = rng.standard_normal((200, 200)), rng.standard_normal((200, 200))
    got = threads.concurrently(lambda: np.linalg.eig(A), lambda: np.linalg.eig(B))
    alone = (np.linalg.eig(A), np.linalg.eig(B))
    for (w, v), (w0, v0) in zip(got, alone):
        assert np.array_equal(w, w0) and np.array_equal(v, v0)
    assert threading.active_count() == before


def test_exception_after_every_thread_ended():
    done = []

    def slow():
        np.linalg.eig(np.eye(300) + np.triu(np.ones((300, 300)), 1))
        done.append(True)
        return 1

    def fails():
        raise ValueError("second")

    with pytest.raises(ValueError, match="second"):
        threads.concurrently(slow, fails)
    assert done == [True]
    with pytest.raises(ZeroDivisionError):  # the first call's exception first
        threads.concurrently(lambda: 1 / 0, fails)


def test_sequential_where_disabled(monkeypatch):
    monkeypatch.setattr(threads, "ENABLED", False)
    names = []
    threads.concurrently(lambda: names.append(threading.current_thread().name),
                         lambda: names.append(threading.current_thread().name))
    assert names == [threading.current_thread().name] * 2


def test_numpy_eig_is_scipy_eig():
    """eigen.py's blocks take numpy's dgeev (it releases the GIL): the same numbers as scipy.linalg.eig's."""
    from flexsim.stability.eigen import _eig

    rng = np.random.default_rng(5)
    for n in (1, 7, 150):
        A = rng.standard_normal((n, n)) * np.logspace(0, 6, n)[None, :]
        w, v = _eig(A[:, :])
        w0, v0 = sla.eig(A)
        assert w.dtype == v.dtype == complex
        assert np.array_equal(w, w0) and np.array_equal(v, v0.astype(complex))
    D = np.diag([3.0, 1.0, 2.0])  # real eigenvalues: scipy's real vectors, complex here, the same numbers
    w, v = _eig(D)
    w0, v0 = sla.eig(D)
    assert np.array_equal(w, w0) and np.array_equal(v, v0)


def _both_ways(monkeypatch, f):
    """f() with every concurrently() side by side (MIN_FLOPS 0) and with none (ENABLED False)."""
    monkeypatch.setattr(threads, "ENABLED", True)
    monkeypatch.setattr(threads, "MIN_FLOPS", 0.0)
    side = f()
    monkeypatch.setattr(threads, "ENABLED", False)
    return side, f()


def test_block_jacobian_halves_bit_for_bit(monkeypatch, hale_wing_10):
    from flexsim.model.block_jacobian import BlockJacobian

    from test_block_jacobian import _state

    m = hale_wing_10
    args = _state(m, 4)
    side, alone = _both_ways(monkeypatch, lambda: BlockJacobian(m.functions.lin_blocks(),
                                                                m.functions.lin_from_blocks().sizes)(*args))
    assert all(np.array_equal(a, b) for a, b in zip(side, alone))


def test_eigen_side_by_side_bit_for_bit(monkeypatch, root):
    """The free HALE aircraft with 3-element exact wings (mirror blocks): values and vectors bit for bit."""
    import flexsim
    from flexsim.equilibrium import FlightCondition, TrimSolver
    from flexsim.model.linearize import linearize
    from flexsim.stability.eigen import eigen

    over = {f"component.{w}.{k}": v for w in ("wing_right", "wing_left")
            for k, v in (("beam", "exact"), ("n_elements", 3))}
    m = flexsim.build_model(flexsim.load_aircraft(root / "aircraft" / "hale_aircraft.toml", over), "qs")
    tr = TrimSolver(m, "flexible").solve(FlightCondition("level", 25.0, 0.0889, 1.0))
    assert tr.converged
    lin = linearize(m, tr, "UA", outputs=False)
    assert lin.mirror_blocks is not None
    side, alone = _both_ways(monkeypatch, lambda: eigen(lin))
    assert np.array_equal(side.values, alone.values) and np.array_equal(side.vectors, alone.vectors)


_ENABLED = "__import__('flexsim.threads', fromlist=['ENABLED']).ENABLED"  # read in a worker by eval (picklable)


def test_off_in_study_workers(monkeypatch):
    """A study's worker processes run one per core: flexsim's threads are off in the local pool's workers (from
    their initializer) and during a Dask task (one_at_a_time), and as they were in this process after it."""
    from flexsim import study

    assert study.run_points(eval, [(_ENABLED,), (_ENABLED,)], workers=2) == [False, False]
    monkeypatch.setattr(threads, "ENABLED", True)
    assert study.one_at_a_time(eval, _ENABLED) is False
    assert threads.ENABLED is True
    with pytest.raises(ZeroDivisionError), threads.off():
        1 / 0
    assert threads.ENABLED is True
