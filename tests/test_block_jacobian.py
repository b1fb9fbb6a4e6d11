"""The residual's jacobians from the local blocks of its cut form (model/block_jacobian.py, structure/cuts.py;
issue 23 item 1): the same E, J, Bu, Bw as ModelFunctions.lin (ca.jacobian of the whole residual written out) to
1e-9 relative, at a bent, moving state (random coordinates and rates, 25 m/s with a vertical component, body
rates, gusts, controls), for the clamped HALE wing (10 elements, 16 strips, tip load), the free HALE aircraft with
3-element exact wings (body coupling; modal boom and tails on the body), an exact beam riding on an exact parent
(tests/data/exact_split_cantilever.toml: the child's root on the parent's exact section, its root resultant a load
of the parent's recursion) and on a modal parent. (The block function's linear growth with the elements:
tests/test_exact_growth.py.) Without the winds' columns (lin_states) the other three are the same numbers, bit for
bit; an evaluator keeps its last evaluation (a linearization at a trim's point), and a call at other inputs gives
what a new evaluator gives there."""

import numpy as np
import pytest

import flexsim
from flexsim.model.block_jacobian import BlockJacobian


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
    # without the winds' columns (a new evaluator: the one above keeps its last evaluation), the same numbers; then
    # at the same inputs the kept evaluation gives the winds' columns alone, the same numbers again
    fresh = BlockJacobian(m.functions.lin_blocks(), m.functions.lin_from_blocks().sizes)
    states = fresh(*args, winds=False)
    assert len(states) == 3 and all(np.array_equal(a, b) for a, b in zip(states, got[:3]))
    again = fresh(*args)
    assert all(np.array_equal(a, b) for a, b in zip(again, got))


@pytest.fixture(scope="module")
def wing10(hale_wing_10):
    """The 10-element clamped HALE wing (conftest.hale_wing_10, shared with test_exact_growth)."""
    return hale_wing_10


def test_clamped_wing(wing10):
    _assert_equal(wing10, _state(wing10))


def test_a_kept_evaluation_serves_only_the_same_inputs(wing10):
    """The evaluator's kept evaluation (BlockJacobian.__call__): at other inputs (one elastic coordinate moved by
    1e-6) the numbers a new evaluator gives there, bit for bit; back at the first inputs the first numbers."""
    f = wing10.functions.lin_from_blocks()
    a = _state(wing10, seed=3)
    first = [b.copy() for b in f(*a)]
    moved = list(a)
    moved[1] = a[1].copy()
    moved[1][wing10.layout.groups["q"][0]] += 1e-6
    there = f(*moved)
    fresh = BlockJacobian(wing10.functions.lin_blocks(), f.sizes)(*moved)
    assert all(np.array_equal(x, y) for x, y in zip(there, fresh))
    assert not all(np.array_equal(x, y) for x, y in zip(there, first))
    assert all(np.array_equal(x, y) for x, y in zip(f(*a), first))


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


def test_the_form_is_the_whole_residuals_where_a_lattice_couples_every_point_of_a_small_model():
    """model/jacobian_form.py: a 4-element exact wing under the vortex lattice (every load reads every point)
    takes ca.jacobian of its whole residual (dense('lin_states') is lin_states itself, evaluated), under strips
    its cut form's blocks; above max_whole_elements the lattice's model too takes the blocks; a modal model has
    no cut form (whole)."""
    from dataclasses import replace

    from flexsim.model.build import build_model
    from flexsim.model.evaluate import DenseFunction
    from flexsim.model.jacobian_form import JacobianForm, JacobianRule
    from test_vlm import _station, wing_spec

    stations = [_station(0.0, 1.0), _station(3.0, 1.0)]
    spec = wing_spec(stations, {"nx": 2, "ny": 4}, beam="exact", n_elements=4)
    lattice, strips = build_model(spec, "qs", theory="vlm"), build_model(spec, "qs")
    modal = build_model(wing_spec(stations, {"nx": 2, "ny": 4}), "qs", theory="vlm")
    rule = JacobianRule()
    assert rule.form(lattice) is JacobianForm.WHOLE and rule.form(strips) is JacobianForm.BLOCKS
    assert rule.form(modal) is JacobianForm.WHOLE
    assert JacobianRule(max_whole_elements=3).form(lattice) is JacobianForm.BLOCKS
    long = replace(spec, components=tuple(replace(c, n_elements=rule.max_whole_elements + 1) for c in spec.components))
    assert rule.form(replace(lattice, spec=long)) is JacobianForm.BLOCKS
    n, rng = lattice.n_x, np.random.default_rng(4)
    args = (0.1 * rng.standard_normal(n), 0.03 * rng.standard_normal(n), np.zeros(len(lattice.controls)),
            np.zeros(lattice.n_wind), lattice.parameters([1.225, 1.0, 9.81, 1.0], 25.0, 0.0))
    got = lattice.functions.dense("lin_states")(*args)
    want = DenseFunction(lattice.functions.lin_states())(*args)
    for a, b in zip(got, want):
        assert np.array_equal(a, b)
