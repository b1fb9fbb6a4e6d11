"""Recordings and exported linear models of geometrically exact beams (beam = "exact") at a large deformation:
the recording draws an exact beam from its exact, nonlinear kinematics (element nodes = beam_nodes(x), the
leading and trailing edges from the exact section frames: flexsim/model/geometry.py,
ModelFunctions.section_points), modal components as a + B q as before; a linear model about the bent wing
exports and reads back."""

import numpy as np
import pytest

import flexsim
from flexsim.equilibrium import Condition
from flexsim.equilibrium.clamped import clamped_equilibrium
from flexsim.model.geometry import aircraft_geometry
from flexsim.output.rerun_log import write_recording
from flexsim.simulate.history import History
from flexsim.simulate.nonlinear import NonlinearSimulator

L = 16.0  # m, the HALE wing's span
P = 60.0  # N, the dead tip load: the tip 3.84 m up (24 % of the span), 0.56 m in


@pytest.fixture(scope="module")
def bent(root):
    """The HALE wing (aircraft/hale_wing.toml, 8 elements) clamped under a 60 N tip load (continuation)."""
    spec = flexsim.load_aircraft(root / "aircraft" / "hale_wing.toml", {"component.wing.n_elements": 8})
    model = flexsim.build_model(spec, "qs")
    eq = None
    for load in (20.0, 40.0, P):
        eq = clamped_equilibrium(model, Condition(0.0, 0.0, 1.0, 0.0, load_scale=load), start=eq)
        assert eq.converged
    return model, eq


@pytest.fixture(scope="module")
def bent_lin(bent):
    """The clamped linear model (view CW:wing) about the bent wing's 60 N equilibrium (two tests)."""
    model, eq = bent
    return flexsim.linearize(model, eq, "CW:wing")


def _entities(path):
    """Entity path -> the record batches of its chunks (rerun's own reader)."""
    from rerun.chunk import RrdReader

    tables = {}
    for ch in RrdReader(str(path)).stream().collect().stream().to_chunks():
        tables.setdefault(str(ch.entity_path), []).append(ch.to_record_batch())
    return tables


def _column(tables, entity, name):
    """The rows (one per frame, in time order) of component column ``name`` of ``entity``."""
    rb = next(b for b in tables[entity] if name in b.schema.names)
    order = np.argsort(np.asarray(rb.column("sim_time").cast("int64")))
    rows = rb.column(name).to_pylist()
    return [rows[i] for i in order]


def _scalars(tables, entity):
    """The sample times (s) and the rows (samples, series) of a scalar entity, as recorded."""
    rb = next(b for b in tables[entity] if "Scalars:scalars" in b.schema.names)
    return (rb.column("sim_time").to_numpy() / np.timedelta64(1, "s"),
            np.array(rb.column("Scalars:scalars").to_pylist(), dtype=float))


def test_recording_of_a_bent_exact_wing_draws_its_exact_deformation(bent, tmp_path):
    """A clamped run of the wing released from its 60 N equilibrium to 40 N (the tip swings down by 1 m in 0.6 s),
    recorded at every sample: the recorded nodes are beam_nodes(x) at every frame, the recorded elastic axis
    passes through them, and the tip is where the exact beam puts it, 0.56 m inboard of the span the
    linearized geometry (a + B q) keeps; the leading and trailing edges 0.5 m fore and aft of it (flap bending
    turns the sections about the chord). The march at rtol 1e-5, atol 1e-7 (CVODES; the test 15.6 -> 13.9 s of
    CPU against the default 1e-8, 1e-9): what is checked is the recording of the run's own states, and its nodes
    differ from a march at rtol 1e-9, atol 1e-11 by 1.6e-8 m (8.6e-8 m with CasADi's own Jacobian of the rates
    before; the checks' tolerances: 2e-6 m, float32 in the file; 1e-3 m)."""
    model, eq = bent
    lay = model.layout
    free = np.concatenate([lay.groups["q"], lay.groups["qd"]])
    p40 = np.asarray(eq.p, float).copy()
    p40[3] = 40.0  # the tip point load (aircraft/hale_wing.toml) released to 40 N
    h = NonlinearSimulator(model, p40, eq.u, free=free, compiled=False, rtol=1e-5, atol=1e-7).run(eq.x, 0.6, 0.02)
    assert h.complete and h.t.size == 31
    geo = aircraft_geometry(model)
    assert geo.lines[0].nonlinear and geo.lines[0].a.shape == (3, 9, 3)  # 8 elements: their 9 nodes are stations
    path = write_recording(tmp_path / "bent.rrd", h, geo, "bent wing", geometry_rate=50.0)
    tables = _entities(path)
    # every recorded series is the run's at every sample, bit for bit (float64 in the file)
    q_cols = [i for name in geo.dofs for i in lay.component_q[name]]
    for entity, values in (("/states", h.x[:, lay.rigid]), ("/elastic", h.x[:, q_cols]), ("/wind", h.wind)):
        t, recorded = _scalars(tables, entity)
        np.testing.assert_allclose(t, h.t, rtol=0, atol=1e-9)  # the time column in nanoseconds
        assert np.array_equal(recorded, values)
    nodes = np.array([np.reshape(r, (-1, 3)) for r in _column(tables, "/world/aircraft/nodes", "Points3D:positions")])
    beams = _column(tables, "/world/aircraft/beams", "LineStrips3D:strips")
    lines = np.array([[np.reshape(s, (-1, 3)) for s in frame] for frame in beams])  # (frames, 3 lines, K, 3)
    assert nodes.shape == (31, 9, 3) and lines.shape == (31, 3, 9, 3)
    bn = np.array([np.asarray(model.functions.beam_nodes()(x)).T for x in h.x])
    np.testing.assert_allclose(nodes, bn, atol=2e-6)  # float32 in the file
    np.testing.assert_allclose(lines[:, 1], bn, atol=2e-6)  # the elastic axis through the nodes
    tip0 = bn[0, -1]
    assert -tip0[2] == pytest.approx(3.836, abs=1e-3) and L - tip0[1] == pytest.approx(0.564, abs=1e-3)
    assert -bn[-1, -1, 2] < -tip0[2] - 0.8  # the run moves the tip a lot
    # the linearized geometry of the same states (today's a + B q): the tip at the full span
    ls = geo.lines[0]
    q = h.x[:, lay.groups["q"]]
    linear = ls.a[None] + np.einsum("lkan,fn->flka", ls.B, q)
    np.testing.assert_allclose(linear[:, 1, -1, 1], L, atol=1e-12)
    np.testing.assert_allclose(L - lines[:, 1, -1, 1], L - bn[:, -1, 1], atol=2e-6)  # the foreshortening
    assert np.all(L - lines[:, 1, -1, 1] > 0.15)
    chord = np.linalg.norm(lines[:, 0] - lines[:, 2], axis=-1)
    np.testing.assert_allclose(chord, 1.0, atol=2e-6)
    np.testing.assert_allclose(lines[:, 0] - lines[:, 1], np.broadcast_to([0.5, 0.0, 0.0], (31, 9, 3)), atol=2e-6)
    # the surface mesh holds the drawn LE and TE
    verts = np.reshape(_column(tables, "/world/aircraft/surfaces", "Mesh3D:vertex_positions")[0], (-1, 3))
    np.testing.assert_allclose(verts, np.concatenate([lines[0, 0], lines[0, 2]]), atol=1e-6)


def test_exact_section_points_are_the_chain_and_linearize_to_the_shapes(root):
    """A trainer with its right wing an exact beam (4 elements), the rest modal: the modal components are drawn
    as before (a + B q, bit for bit), the exact wing from section_points: its undeformed points at q = 0,
    its nodes beam_nodes(x), and within 1e-11 of a + B q at q ~ 1e-6 (the linearization at q = 0)."""
    spec = flexsim.load_aircraft(root / "tests" / "data" / "trainer.toml",
                                 {"component.wing_right.beam": "exact", "component.wing_right.n_elements": 4})
    model = flexsim.build_model(spec, "qs")
    geo = aircraft_geometry(model)
    assert [ls.nonlinear for ls in geo.lines] == [True, False, False, False, False]
    assert all(ls.a.shape == (3, 9, 3) for ls in geo.lines)
    rng = np.random.default_rng(5)
    lay = model.layout
    X = np.zeros((4, model.n_x))
    X[:, lay.groups["q"]] = 0.3 * rng.uniform(-1, 1, (4, lay.groups["q"].size))
    X[0] = 0.0
    X[1, lay.groups["q"]] *= 1e-5
    d = geo.deformed(X)
    q = X[:, lay.groups["q"]]
    for c, ls in enumerate(geo.lines):
        linear = ls.a[None] + np.einsum("lkan,fn->flka", ls.B, q)
        if ls.nonlinear:
            np.testing.assert_allclose(d.lines[0, 3 * c:3 * c + 3], ls.a, atol=1e-14)
            np.testing.assert_allclose(d.lines[1, 3 * c:3 * c + 3], linear[1], atol=1e-11)
            assert np.abs(d.lines[2:, 3 * c:3 * c + 3] - linear[2:]).max() > 0.05  # large q: not linear
            nodes = np.array([np.asarray(model.functions.beam_nodes()(x)).T for x in X])
            np.testing.assert_allclose(d.nodes, nodes, atol=1e-14)
            np.testing.assert_allclose(d.lines[:, 3 * c + 1, ::2], nodes, atol=1e-13)  # 4 elements, 9 stations
        else:
            np.testing.assert_array_equal(d.lines[:, 3 * c:3 * c + 3], linear)


def test_modal_aircraft_geometry_is_unchanged(root):
    """Without exact beams: 9 stations per component, a + B q at every frame, no nodes (the trainer)."""
    model = flexsim.build_model(flexsim.load_aircraft(root / "tests" / "data" / "trainer.toml"), "qs")
    geo = aircraft_geometry(model)
    assert geo.exact_points is None and all(ls.a.shape == (3, 9, 3) and not ls.nonlinear for ls in geo.lines)
    X = np.random.default_rng(2).standard_normal((3, model.n_x))
    d = geo.deformed(X)
    q = X[:, model.layout.groups["q"]]
    expected = np.concatenate([ls.a[None] + np.einsum("lkan,fn->flka", ls.B, q) for ls in geo.lines], axis=1)
    np.testing.assert_array_equal(d.lines, expected)
    assert d.nodes.shape == (3, 0, 3)


def test_linear_model_of_the_bent_wing_exports_and_reads_back(bent, bent_lin, tmp_path):
    """The clamped linear model of the wing about its 60 N equilibrium as .npz and .mat: A, B, C, D and the
    names read back equal, A = E^-1 J of that deformed state (its eigenvalues flexsim's modes, torsion well
    below the unloaded wing's 31 rad/s), and the operating point in the file is the bent state."""
    from scipy.io import loadmat

    from flexsim.linear.export import read_mat, read_npz, state_space_data, write_mat, write_npz

    model, eq = bent
    lin = bent_lin
    d = state_space_data(lin)
    np.testing.assert_allclose(d.A, np.linalg.solve(lin.E, lin.J), rtol=1e-10, atol=1e-10 * np.abs(d.A).max())
    for write, read, name in ((write_npz, read_npz, "bent.npz"), (write_mat, read_mat, "bent.mat")):
        back = read(write(lin, tmp_path / name))
        for key in ("A", "B", "C", "D"):
            np.testing.assert_array_equal(getattr(back, key), getattr(d, key), err_msg=key)
        assert back.state_names == d.state_names and back.output_names == d.output_names
        assert back.view == "CW:wing" and len(back.state_names) == 48
    x0 = np.load(tmp_path / "bent.npz")["x0"]
    np.testing.assert_array_equal(x0, eq.x)
    np.testing.assert_allclose(np.ravel(loadmat(tmp_path / "bent.mat")["x0"]), eq.x)
    assert -np.asarray(model.functions.beam_nodes()(x0))[2, -1] == pytest.approx(3.836, abs=1e-3)
    modes = {m.name: m.eigenvalue for m in flexsim.modes(lin, oscillating_only=True)}
    ev = np.linalg.eigvals(d.A)
    torsion = modes["wing torsion 1"]
    assert np.abs(ev - torsion).min() < 1e-8 * abs(torsion)
    assert 5.0 < torsion.imag < 25.0
    tip = lin.output_names.index("wing.tip_deflection")
    assert lin.point.y[tip] == pytest.approx(3.836, abs=1e-3)  # the exact tip deflection at the operating point


def test_scenario_time_run_of_the_clamped_bent_wing_records_its_exact_nodes(root, tmp_path, bent):
    """The time step end to end: the clamped wing (8 elements) at 25 m/s, 3 deg, 20 km bends up by 5.2 m
    (a third of its span, 1 m inboard); both the nonlinear and the linear run's recordings hold
    beam_nodes(x) of their histories' states at every frame (50 frames per second, every other sample)."""
    import json

    from flexsim.cli import main

    (tmp_path / "hale_wing.toml").write_text((root / "aircraft" / "hale_wing.toml").read_text())
    (tmp_path / "s.toml").write_text('''title = "bent wing"
aircraft = "hale_wing.toml"
[[step]]
kind = "time"
label = "bent"
case = "CW:wing"
aero = ["QS"]
models = ["nonlinear", "linear"]
at_speeds = [25.0]
density = 0.0889
alpha_deg = 3.0
t_end = 0.5
dt = 0.01
load_scale = 0.0
overrides = {"component.wing.n_elements" = 8}
''')
    assert main(["run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    runs = json.loads((tmp_path / "out" / "results.json").read_text())["time_runs"]
    assert [r["model"] for r in runs] == ["nonlinear", "linear"] and all(r["complete"] for r in runs)
    beam_nodes = bent[0].functions.beam_nodes()  # the same wing: hale_wing.toml with 8 elements
    for run in runs:
        x = np.load(tmp_path / "out" / run["npz"])["x"]
        tables = _entities(tmp_path / "out" / run["rrd"])
        nodes = np.array([np.reshape(r, (-1, 3))
                          for r in _column(tables, "/world/aircraft/nodes", "Points3D:positions")])
        expected = np.array([np.asarray(beam_nodes(xk)).T for xk in x[::2]])
        assert nodes.shape == expected.shape == (26, 9, 3)
        np.testing.assert_allclose(nodes, expected, atol=2e-6)
        assert -nodes[0, -1, 2] == pytest.approx(5.19, abs=0.01) and L - nodes[0, -1, 1] > 0.9


def test_section_points_of_a_beam_on_a_parent_ride_on_the_parent(root):
    """An exact beam riding on a deforming parent (exact_split_cantilever.toml: the outer 8 m on the inner
    one's tip, exact; then the inner one modal) under a tip force: its drawn section points at its node
    stations are its nodes (beam_nodes, which carry the root's pose), its root on the parent's tip, and a
    chord point 0.5 m from the axis stays 0.5 m from it (the exact section frame, turned by the parent's)."""
    path = root / "tests" / "data" / "exact_split_cantilever.toml"
    modal_inner = {"component.inner.beam": "modal", "component.inner.n_flap": 4, "component.inner.n_chord": 2,
                   "component.inner.n_torsion": 3}
    for over in ({}, modal_inner):
        model = flexsim.build_model(flexsim.load_aircraft(path, over), "qs")
        eq = clamped_equilibrium(model, Condition(0.0, 0.0, 1.0, 0.0), u=[100.0])
        assert eq.converged
        outer = model.structure.component("outer").component
        s = np.linspace(0.0, outer.length, outer.n_elements + 1)
        pts = tuple(("outer", float(si), (0.0, 0.0, 0.0)) for si in s) + (("outer", outer.length, (0.0, 0.5, 0.0)),)
        r = np.asarray(model.functions.section_points(pts)(eq.x)).T
        nodes = np.asarray(model.functions.beam_nodes()(eq.x)).T[-s.size:]
        assert r[-2, 2] < -5.0  # the tip 5.9 m up: a large deflection, mostly the parent's
        np.testing.assert_allclose(r[:-1], nodes, atol=1e-12 * L)
        assert np.linalg.norm(r[-1] - r[-2]) == pytest.approx(0.5, rel=1e-12)


def test_mode_shapes_about_the_bent_wing_are_its_exact_kinematics_linearized(bent, bent_lin):
    """The linear model about the bent wing carries the mode-shape basis of its deformed state (the reported
    and drawn flap, chordwise and twist deflections of a mode): flap along the deformed upper-surface normal,
    twist about the deformed span axis. Against a second method, central differences of the exact section
    points along each mode's eigenvector (step 1e-6): within 1e-6; at q = 0 the basis is the undeformed one
    (the shapes linearized at the straight beam, strain_beam.shapes);
    and the bent wing's first torsion mode, pure twist in the undeformed wing, now carries chordwise motion."""
    from flexsim.stability.shapes import mode_shape

    model, eq = bent
    lin = bent_lin
    from flexsim.model.description import deformed_component_shapes

    flat = flexsim.linearize(model, clamped_equilibrium(model, Condition(0.0, 0.0, 1.0, 0.0, load_scale=0.0)),
                             "CW:wing")
    for a, b in zip(deformed_component_shapes(model, np.zeros(model.n_x)), model.description.shapes):
        np.testing.assert_allclose(a.flap_per_q, b.flap_per_q, atol=1e-12)
        np.testing.assert_allclose(a.twist_per_q, b.twist_per_q, atol=1e-12)
    sh = lin.description.shapes[0]
    lay = model.layout
    pts = tuple(("wing", float(s), d) for s in sh.s for d in ((0.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)))
    f = model.functions.section_points(pts)
    r0 = np.asarray(f(eq.x)).T.reshape(-1, 3, 3)
    up, fwd = r0[:, 2] - r0[:, 0], r0[:, 1] - r0[:, 0]
    up_sign = model.structure.component("wing").up_sign
    e = flexsim.eigen(lin)
    for i in sorted(np.flatnonzero(e.values.imag > 1e-6), key=lambda i: e.values[i].imag)[:4]:
        v = np.real(lin.full_vectors(e.vectors[:, i])[lay.groups["q"]])
        h = 1e-6 / np.abs(v).max()
        x1, x2 = eq.x.copy(), eq.x.copy()
        x1[lay.groups["q"]] += h * v
        x2[lay.groups["q"]] -= h * v
        dr = (np.asarray(f(x1)).T - np.asarray(f(x2)).T).reshape(-1, 3, 3) / (2 * h)
        flap = up_sign * np.einsum("pa,pa->p", up, dr[:, 0])
        twist = up_sign * np.einsum("pa,pa->p", up, dr[:, 1] - dr[:, 0])
        np.testing.assert_allclose(sh.flap_per_q @ v, flap, atol=1e-6 * np.abs(flap).max() + 1e-9)
        np.testing.assert_allclose(sh.twist_per_q @ v, twist, atol=1e-6 * np.abs(twist).max() + 1e-9)
        np.testing.assert_allclose(sh.chord_per_q @ v, np.einsum("pa,pa->p", fwd, dr[:, 0]), atol=1e-6 * np.abs(dr).max())
    def torsion_shape(lm):
        ev = flexsim.eigen(lm)
        i = next(i for i, m in enumerate(flexsim.classify(ev)) if ev.values[i].imag > 0 and m.name == "wing torsion 1")
        return mode_shape(lm, ev.vectors[:, i]).components["wing"]

    bent_t, flat_t = torsion_shape(lin), torsion_shape(flat)
    assert np.abs(flat_t.chord).max() < 1e-9 * np.abs(flat_t.twist).max()
    assert np.abs(bent_t.chord).max() > 1e-3 * np.abs(bent_t.twist).max()
