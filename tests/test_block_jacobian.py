"""The residual's jacobians from the local blocks of its cut form (model/block_jacobian.py, structure/cuts.py;
issue 23 item 1): the same E, J, Bu, Bw as ModelFunctions.lin (ca.jacobian of the whole residual written out) to
1e-9 relative, at a bent, moving state (random coordinates and rates, 25 m/s with a vertical component, body
rates, gusts, controls), for the clamped HALE wing (10 elements, 16 strips, tip load), the free HALE aircraft with
3-element exact wings (body coupling; modal boom and tails on the body), an exact beam riding on an exact parent
(tests/data/exact_split_cantilever.toml: the child's root on the parent's exact section, its root resultant a load
of the parent's recursion) and on a modal parent. (The block function's linear growth with the elements:
tests/test_exact_growth.py.) Without the winds' columns (lin_states) the other three are the same numbers, bit for
bit."""

import numpy as np
import pytest

import flexsim


def _state(m, seed=0):
    """(xdot, x, u, w, p): random small coordinates and rates, 25 m/s with a vertical component, 20 km air."""
    rng = np.random.default_rng(seed)
    s, g = m.symbols, m.layout.groups
    x = np.zeros(s.x.numel())
    x[g["q"]] = 0.03 * rng.standard_normal(g["q"].size)
    x[g["qd"]] = 0.1 * rng.standard_normal(g["qd"].size)
    x[g["V"]] = [25.0, 0.0, 1.0]
    x[g["omega"]] = 0.02 * rng.standard_normal(3)
    if m.layout.lag.size:
        x[m.layout.lag] = 0.01 * rng.standard_normal(m.layout.lag.size)
    return (0.1 * rng.standard_normal(s.xdot.numel()), x, 0.01 * rng.standard_normal(s.u.numel()),
            0.1 * rng.standard_normal(s.w.numel()), m.parameters([0.0889, 0.0, 9.81, 1.0]))


def _assert_equal(m, args):
    ref = m.functions.lin()(*args)
    got = m.functions.lin_from_blocks()(*args)
    for name, a, b in zip(("E", "J", "Bu", "Bw"), ref, got):
        a, b = np.asarray(a), np.asarray(b)
        assert a.shape == b.shape, name
        if a.size:
            scale = np.abs(a).max()
            assert scale > 0, name
            assert np.abs(a - b).max() <= 1e-9 * scale, (name, np.abs(a - b).max() / scale)
    states = m.functions.lin_from_blocks()(*args, winds=False)  # without the winds' columns: the same numbers
    assert len(states) == 3 and all(np.array_equal(a, b) for a, b in zip(states, got[:3]))


def _wing(root, n):
    spec = flexsim.load_aircraft(root / "aircraft" / "hale_wing.toml", {"component.wing.n_elements": n})
    return flexsim.build_model(spec, "qs")


@pytest.fixture(scope="module")
def wing10(root):
    return _wing(root, 10)


def test_clamped_wing(wing10):
    _assert_equal(wing10, _state(wing10))


def test_free_aircraft(root):
    """Both wings 3-element exact beams, free: the body rows read every load on the beams."""
    over = {f"component.{w}.{k}": v for w in ("wing_right", "wing_left")
            for k, v in (("beam", "exact"), ("n_elements", 3))}
    m = flexsim.build_model(flexsim.load_aircraft(root / "aircraft" / "hale_aircraft.toml", over), "qs")
    _assert_equal(m, _state(m, 1))


@pytest.mark.parametrize("inner", ["exact", "modal"])
def test_beam_on_a_parent(root, inner):
    over = {"component.inner.n_elements": 3, "component.outer.n_elements": 3}
    if inner == "modal":
        over.update({"component.inner.beam": "modal", "component.inner.n_flap": 2, "component.inner.n_chord": 1,
                     "component.inner.n_torsion": 1})
    m = flexsim.build_model(flexsim.load_aircraft(root / "tests" / "data" / "exact_split_cantilever.toml", over),
                            "qs")
    args = list(_state(m, 2))
    args[2] = 0.5 + 0.1 * np.arange(args[2].size)  # engine throttles: loads on the outer beam's tip
    _assert_equal(m, tuple(args))
