"""The cheaper builds of exact-beam models give the same numbers (issue 23 items 1-2): the clamped equilibrium's
residual taken directly is E xd - f on the rows it solves, bit for bit (its equilibrium rates are zero in every
entry those rows read); the aerodynamic coupling and the residual without the whole graph's merge are the merged
graph's, bit for bit; the constants of the mass integrals made from their nonzeros are ca.sparsify's; the
integrals over the columns that move the points equal the ones over every column; a component's StrainBeam is
made once and shared read-only."""

import dataclasses

import casadi as ca
import numpy as np
import pytest

import flexsim
from flexsim.model import build as build_module
from flexsim.model.linearize import equilibrium_rates
from flexsim.structure.aircraft import build_aircraft_structure, mass_set
from flexsim.structure.strain_beam import StrainBeam


def test_the_clamped_residual_is_e_xd_minus_f_on_the_solved_rows(root):
    """HALE wing, 6 elements, Jones lag states, a bent state with lag states at incidence (clamped: omega = 0)."""
    spec = flexsim.load_aircraft(root / "aircraft" / "hale_wing.toml", {"component.wing.n_elements": 6})
    m = flexsim.build_model(spec, "US", unsteady="jones")
    lay = m.layout
    rng = np.random.default_rng(3)
    x = np.zeros(lay.n)
    x[lay.groups["q"]] = 0.05 * rng.standard_normal(lay.groups["q"].size)
    x[lay.lag] = 0.01 * rng.standard_normal(lay.lag.size)
    x[lay.groups["V"]] = [24.9, 0.0, 2.2]
    x[lay.index("theta")] = 0.088
    u, w, p = np.zeros(len(m.controls)), np.zeros(m.n_wind), m.parameters([0.0889, 1.0, 9.81, 1.0])
    xd = equilibrium_rates(m, x)
    rows = np.concatenate([lay.groups["qd"], lay.lag]).astype(int)
    E, f = m.functions.dense("dae")(x, u, w, p)
    direct = m.functions.dense("residual")(xd, x, u, w, p)[0].ravel()
    assert np.abs(direct[rows]).max() > 1.0  # not an equilibrium: every row has its loads
    assert np.array_equal(direct[rows], (E @ xd - f.ravel())[rows])


def _bent_state(m, seed: int):
    """A bent, moving state of a clamped model at incidence, with its rates, winds and parameters."""
    lay = m.layout
    rng = np.random.default_rng(seed)
    x = np.zeros(lay.n)
    x[lay.groups["q"]] = 0.05 * rng.standard_normal(lay.groups["q"].size)
    x[lay.groups["qd"]] = 0.3 * rng.standard_normal(lay.groups["qd"].size)
    x[lay.groups["V"]] = [24.9, 0.0, 2.2]
    x[lay.index("theta")] = 0.088
    xd = 0.1 * rng.standard_normal(lay.n)
    w = 0.5 * rng.standard_normal(m.n_wind)
    return xd, x, np.zeros(len(m.controls)), w, m.parameters([0.0889, 1.0, 9.81, 1.0])


def test_the_coupling_without_the_merged_graph_is_the_merged_ones_bit_for_bit(root):
    """HALE wing, 6 elements, quasi-steady, bent and moving states with winds: functions.coupling (for exact beams:
    G by forward mode on the residual as built, H and Hu on the quasi-steady values merged alone, the whole graph
    never merged) gives the arrays of the coupling on the merged graph (symbols.Merged) bit for bit; so does the
    residual as built (the clamped equilibrium's) the merged residual."""
    spec = flexsim.load_aircraft(root / "aircraft" / "hale_wing.toml", {"component.wing.n_elements": 6})
    m = flexsim.build_model(spec, "qs")
    s = m.functions.symbols()
    assert s.graph.merges
    states = [_bent_state(m, seed) for seed in range(3)]
    coupling = m.functions.dense("coupling")
    as_built = m.functions.dense("residual_as_built")
    new = [coupling(*args) for args in states]
    raw = [as_built(*args)[0] for args in states]
    assert not s.graph.made  # neither made the whole graph's merge
    a, qs = s.open_symbols, s.quasi_steady
    merged = ca.Function("coupling_merged", s.inputs, [-ca.substitute(ca.jacobian(s.residual_open, a), a, qs),
                                                       ca.jacobian(qs, s.x), s.transfer_inputs, ca.jacobian(qs, s.u)])
    residual = ca.Function("residual_merged", s.inputs, [s.residual])
    for args, got, r in zip(states, new, raw):
        ref = [np.array(o) for o in merged(*args)]
        assert all(np.array_equal(g, e) for g, e in zip(got, ref))
        assert np.abs(ref[0]).max() > 1.0 and np.abs(ref[1]).max() > 0.1  # loads and kinematics in every array
        assert np.array_equal(r, np.array(residual(*args)))
    # a model whose merge is made already (a run that also marches) takes the merged graph: the same numbers
    m2 = flexsim.build_model(spec, "qs")
    m2.functions.dense("residual")
    assert m2.functions.symbols().graph.made
    for args, got in zip(states, new):
        assert all(np.array_equal(g, e) for g, e in zip(got, m2.functions.dense("coupling")(*args)))


def test_mass_constants_from_their_nonzeros_are_sparsified_dense_ones():
    rng = np.random.default_rng(0)
    for shape in ((7, 9), (1, 5), (5, 1), (0, 3), (3, 3)):
        a = rng.standard_normal(shape)
        a[a < 0.4] = 0.0
        if a.size:
            a.flat[0] = -0.0
        got, ref = build_module._dm(a), ca.sparsify(ca.DM(a))
        assert got.sparsity() == ref.sparsity() and got.serialize() == ref.serialize()


def test_mass_integrals_over_the_moving_columns_are_the_full_ones(root):
    """The HALE aircraft's body, boom and tails (its exact wings' mass is theirs: zero columns here): T and the
    first moment of the integrals equal those of the same mass set without the zero columns, bit for bit."""
    st = build_aircraft_structure(flexsim.load_aircraft(root / "aircraft" / "hale_aircraft.toml"))
    own = [ci for ci, cs in enumerate(st.components) if not cs.part.linear_kinematics]
    ms = build_module._linear_part(mass_set(st), own)
    act = np.flatnonzero(np.any(ms.B != 0, axis=(0, 1)) | np.any(ms.R != 0, axis=(0, 1)))
    n = ms.B.shape[2]
    assert 0 < act.size < n
    small = dataclasses.replace(ms, B=np.ascontiguousarray(ms.B[:, :, act]), R=np.ascontiguousarray(ms.R[:, :, act]))
    V, w, q, qd = ca.SX.sym("V", 3), ca.SX.sym("w", 3), ca.SX.sym("q", n), ca.SX.sym("qd", n)
    full = ca.Function("f", [V, w, q, qd], list(build_module._fixed_energy(ms, V, w, q, qd)))
    part = ca.Function("g", [V, w, q, qd], list(build_module._fixed_energy(small, V, w, q[act.tolist()],
                                                                          qd[act.tolist()])))
    rng = np.random.default_rng(1)
    args = [rng.standard_normal(3), rng.standard_normal(3), rng.standard_normal(n), rng.standard_normal(n)]
    for a, b in zip(full(*args), part(*args)):
        assert np.array_equal(np.asarray(a), np.asarray(b))


def test_a_components_beam_is_made_once_per_build_and_read_only(root):
    """The build's structure holds each exact beam's elements (ComponentStructure.numbers, what the point map and
    the structure's points use); no cache outside it: StrainBeam.of makes the same beam again."""
    spec = flexsim.load_aircraft(root / "aircraft" / "hale_wing.toml", {"component.wing.beam": "exact"})
    cs = build_aircraft_structure(spec).components[0]
    beam = cs.numbers
    assert isinstance(beam, StrainBeam)
    with pytest.raises(ValueError):
        beam.s[0] = 1.0
    fresh = StrainBeam.of(cs.component)
    assert fresh is not beam and np.array_equal(fresh.s, beam.s) and np.array_equal(fresh.stiffness, beam.stiffness)
