"""Exact beams with initial curvature (stations' ``curvature_flap``, ``curvature_chord``; strain_beam.py: the
stress-free element rotations theta0) against independent references: the unloaded arc, a tip couple that
straightens it, the 45-degree bend of Bathe & Bolourchi 1979 (their published tip displacements, and the
Kirchhoff rod equations shot with scipy), and the small-vibration frequencies of a quarter-circle cantilever
against a 3-D frame finite-element model made of straight elements (tests/fe_frame.py)."""

import numpy as np
import pytest
import scipy.linalg as sla
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

import flexsim
from fe_frame import element
from invariants import tumble_conserving
from flexsim.equilibrium import Condition
from flexsim.equilibrium.clamped import clamped_equilibrium
from flexsim.errors import SpecError

L, EI, EI_CHORD, GJ, M_LENGTH, I_THETA = 16.0, 2.0e4, 4.0e6, 1.0e4, 0.75, 0.1  # tests/data/exact_cantilever.toml
VACUUM = Condition(0.0, 0.0, 1.0, 0.0)  # no air, no gravity


def _cantilever(root, kappa_flap: float, n_elements: int = 24, **over):
    curved = {f"component.wing.station.{j}.curvature_flap": kappa_flap for j in (1, 2)}
    spec = flexsim.load_aircraft(root / "tests" / "data" / "exact_cantilever.toml",
                                 {"component.wing.n_elements": n_elements, **curved, **over})
    return flexsim.build_model(spec, "qs")


def _loaded(model, force: float, steps: int):
    eq = None
    for lam in np.linspace(force / steps, force, steps):
        eq = clamped_equilibrium(model, VACUUM, u=[lam], start=eq)
        assert eq.converged
    return eq


def _nodes(model, eq) -> np.ndarray:
    """The element nodes (n + 1, 3) in the component frame (span, forward, up) of the right wing (body axes:
    y span, x forward, z down)."""
    b = np.asarray(model.functions.beam_nodes()(eq.x))
    return np.column_stack([b[1], b[0], -b[2]])


def test_unloaded_beam_is_the_arc_of_its_curvature(root):
    """Constant-curvature elements are exact arcs: with curvature_flap = pi / (2 L) the unloaded beam is a
    quarter circle of radius 2 L / pi curving up (every node on it, the tip at (R, 0, R)), its static
    equilibrium the unloaded state (no load, no stress)."""
    R = 2 * L / np.pi
    m = _cantilever(root, 1 / R, 16, **{"engine.lift.max_thrust": 1e-9})
    eq = clamped_equilibrium(m, VACUUM, u=[0.0])
    assert eq.converged
    assert np.max(np.abs(eq.x)) < 1e-12
    p = _nodes(m, eq)
    assert np.max(np.abs(np.hypot(p[:, 0], p[:, 2] - R) - R)) < 1e-12 * L
    assert np.max(np.abs(p[:, 1])) < 1e-12 * L
    assert p[-1] == pytest.approx([R, 0.0, R], abs=1e-12 * L)


def test_curved_shapes_are_the_jacobians_of_the_chain(root):
    """shapes() of a curved, extensible beam (flap and chord curvature; strain_beam.py: the chain linearized
    element by element in numbers) against CasADi's jacobian of eq. (1)'s symbolic chain at q = 0, at nodes and
    inside elements, with offsets from the elastic axis: equal to 1e-12."""
    import casadi as ca

    from flexsim.structure.strain_beam import StrainBeam

    over = {"component.wing.n_elements": 8, "component.wing.station.1.curvature_flap": 0.05,
            "component.wing.station.2.curvature_flap": 0.02, "component.wing.station.2.curvature_chord": 0.03,
            "component.wing.station.1.EA": 1e5, "component.wing.station.2.EA": 1e5}
    c = flexsim.load_aircraft(root / "tests" / "data" / "exact_cantilever.toml", over).components[0]
    b = StrainBeam.of(c)
    assert b.curved and "axial" in b.motions
    s = np.concatenate([np.linspace(0.0, L, 11), b.s])
    delta = np.random.default_rng(1).uniform(-0.3, 0.3, (s.size, 3))
    S, R = b.shapes(s, delta)
    q = ca.SX.sym("q", b.n)
    chain = b.chain(q)
    for i, (si, di) in enumerate(zip(s, delta)):
        Lam, p = b.section(chain, float(si))
        J = ca.Function("j", [q], [ca.jacobian(ca.vertcat(p + ca.mtimes(Lam, ca.DM(di)), ca.vec(Lam)), q),
                                   ca.vec(Lam)])
        Jv, Lam0 = (np.asarray(a) for a in J(np.zeros(b.n)))
        W = np.einsum("ijn,kj->ikn", Jv[3:].reshape(3, 3, b.n, order="F"), Lam0.reshape(3, 3, order="F"))
        assert np.abs(S[i] - Jv[:3]).max() < 1e-12 * L
        assert np.abs(R[i] - np.stack([W[2, 1], W[0, 2], W[1, 0]])).max() < 1e-12


def test_tip_couple_straightens_the_curved_beam(root):
    """A half circle (curvature pi / L) under the follower tip couple M = -EI pi / L: the strain kappa - kappa0
    cancels everywhere and the beam is straight, its tip at (L, 0, 0) (the curvature is stress-free: the
    strain energy is in the change of curvature only)."""
    k0 = np.pi / L
    m = _cantilever(root, k0, 24, **{"engine.lift.max_thrust": 1e-9, "engine.couple_upper.max_thrust": 1.0,
                                     "engine.couple_lower.max_thrust": 1.0})
    unloaded = _nodes(m, clamped_equilibrium(m, VACUUM, u=[0.0]))
    assert unloaded[-1] == pytest.approx([0.0, 0.0, 2 * L / np.pi], abs=1e-9 * L)
    p = _nodes(m, _loaded(m, -EI * k0, 8))  # couple = force x 1 m
    assert np.max(np.abs(p[:, 1:])) < 1e-6 * L
    assert p[:, 0] == pytest.approx(np.linspace(0.0, L, 25), abs=1e-6 * L)


def kirchhoff_tip(length: float, C: np.ndarray, EA: float, kappa0: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Tip position of a cantilever (root at 0, tangent e1, section axes e1, e2, e3) with uniform initial
    curvature kappa0 (material axes) under a dead tip force F, from the Kirchhoff rod equations p' = (1 + N /
    EA) Lambda e1, Lambda' = Lambda [kappa x], kappa = kappa0 + C^-1 Lambda^T ((p_L - p) x F), shot over the tip
    position p_L (scipy; independent of flexsim's elements)."""
    def shoot(p_tip):
        def rhs(s, y):
            p, Lam = y[:3], y[3:].reshape(3, 3)
            k = kappa0 + Lam.T @ np.cross(p_tip - p, F) / C
            K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
            return np.concatenate([Lam[:, 0] * (1.0 + Lam[:, 0] @ F / EA), (Lam @ K).ravel()])

        y0 = np.concatenate([np.zeros(3), np.eye(3).ravel()])
        return solve_ivp(rhs, (0.0, length), y0, rtol=1e-11, atol=1e-11).y[:3, -1]

    R = 1 / np.linalg.norm(kappa0)
    guess = np.array([R * np.sin(length / R), R * (1 - np.cos(length / R)), 0.0])
    return fsolve(lambda p: shoot(p) - p, guess, xtol=1e-13)


@pytest.fixture(scope="module")
def bend(root):
    """Bathe & Bolourchi's 45-degree bend (tests/data/curved_cantilever.toml) under its tip load of 600 out of
    its plane, with 8 and 16 elements: tip positions (component frame)."""
    out = {}
    for n in (8, 16):
        spec = flexsim.load_aircraft(root / "tests" / "data" / "curved_cantilever.toml", {"component.bend.n_elements": n})
        m = flexsim.build_model(spec, "qs")
        out[n] = _nodes(m, _loaded(m, 600.0, 8))[-1]
    return out


def test_45_degree_bend_matches_the_kirchhoff_rod_and_bathe_bolourchi(bend):
    """R = 100, 45 deg, tip load 600 out of plane: the tip displacements of Bathe & Bolourchi 1979 (13.4 across
    the root tangent, away from the bend's centre, 23.5 back along the root tangent, 53.4 along the load; as quoted in the Kynema
    documentation's curved-beam benchmark) within 3 % (their 8-element 1979 solution: converged solutions,
    as the rod equations below and Kynema's, give 13.7, 23.6-23.8, 53.6), the Kirchhoff rod equations within
    0.1 % with 16 elements, and the error falling as h^2 (8 to 16 elements: 4 times smaller)."""
    R, length = 100.0, 25.0 * np.pi
    C = np.array([703000.0, 1e7 / 12, 1e7 / 12])  # GJ, EI_flap, EI_chord (the file's)
    ref = kirchhoff_tip(length, C, 1e7, np.array([0.0, 0.0, 1.0 / R]), np.array([0.0, 0.0, 600.0]))
    start = np.array([R * np.sin(length / R), R * (1 - np.cos(length / R)), 0.0])
    tip = bend[16]
    assert np.linalg.norm(tip - ref) < 1e-3 * np.linalg.norm(ref - start)
    e8, e16 = np.linalg.norm(bend[8] - ref), np.linalg.norm(tip - ref)
    assert 3.5 < e8 / e16 < 4.5
    d = tip - start
    for ours, published in zip((-d[1], -d[0], d[2]), (13.4, 23.5, 53.4)):
        assert ours == pytest.approx(published, rel=0.03)


def _frame_fe_quarter_circle(R: float, n_el: int = 48, n_freq: int = 6):
    """Clamped-free quarter circle (curving up from the root, tangent e1) of the cantilever's sections as
    n_el straight 3-D frame elements (Hermite bending, linear torsion, stiff axial, consistent mass):
    frequencies (n_freq,) and, per mode, (flap along the arc's normal, chordwise along e2, twist about the arc's
    tangent) at the nodes, (n_freq, n_el + 1, 3)."""
    s = np.linspace(0.0, L, n_el + 1)
    P = np.column_stack([R * np.sin(s / R), 0.0 * s, R * (1 - np.cos(s / R))])
    N = 6 * (n_el + 1)
    K, M = np.zeros((N, N)), np.zeros((N, N))
    for i in range(n_el):
        d = P[i + 1] - P[i]
        h = np.linalg.norm(d)
        t, e2 = d / h, np.array([0.0, 1.0, 0.0])
        T = np.kron(np.eye(4), np.column_stack([t, e2, np.cross(t, e2)]).T)  # global -> element axes
        Ke, Me = element(EI, EI_CHORD, GJ, M_LENGTH, I_THETA, h)
        idx = np.arange(6 * i, 6 * i + 12)
        K[np.ix_(idx, idx)] += T.T @ Ke @ T
        M[np.ix_(idx, idx)] += T.T @ Me @ T
    w2, V = sla.eigh(K[6:, 6:], M[6:, 6:], subset_by_index=[0, n_freq - 1])
    U = np.concatenate([np.zeros((6, n_freq)), V]).T.reshape(n_freq, n_el + 1, 6)
    tangent = np.column_stack([np.cos(s / R), 0.0 * s, np.sin(s / R)])
    normal = np.column_stack([-np.sin(s / R), 0.0 * s, np.cos(s / R)])
    shapes = np.stack([np.einsum("fpa,pa->fp", U[..., :3], normal), U[..., 1],
                       np.einsum("fpa,pa->fp", U[..., 3:], tangent)], axis=-1)
    return np.sqrt(w2), shapes


def _normalized(shape: np.ndarray) -> np.ndarray:
    """(P, 3) flap, chord (m), twist (rad; times a 1 m chord) scaled so that the largest entry is +1."""
    k = np.unravel_index(np.argmax(np.abs(shape)), shape.shape)
    return shape / shape[k]


def test_quarter_circle_frequencies_match_a_frame_finite_element_model(root):
    """Small vibration of the unloaded quarter circle (curvature_flap = pi / (2 L), 40 elements) in vacuum: its
    first six frequencies within 0.3 % of 48 straight frame elements on the arc, and its two lowest mode
    shapes (flap along the arc's normal, chordwise, twist about its tangent: the linear model's basis at the
    curved beam) within 0.001 of theirs at five stations (largest entry 1; found 1.4e-4: the first is in the
    arc's plane, flap only, the second out of it, chordwise with twist); the clamped structure's mass matrix,
    from the shapes linearized at the arc (jacobians of the kinematics at theta0), gives the linear model's
    frequencies to 1e-6 (two paths: the shapes and the model's own recursion)."""
    R = 2 * L / np.pi
    m = _cantilever(root, 1 / R, 40)
    lin = flexsim.linearize(m, clamped_equilibrium(m, VACUUM), "CW:wing", outputs=False, winds=False)
    f = np.sort([r.eigenvalue.imag for r in flexsim.modes(lin) if r.eigenvalue.imag > 0])[:6]
    fe, fe_shapes = _frame_fe_quarter_circle(R)
    assert f == pytest.approx(fe, rel=3e-3)
    cs = m.structure.component("wing")
    fs = np.sqrt(np.sort(sla.eigh(cs.K, cs.M, eigvals_only=True)))[:6]
    assert fs == pytest.approx(f, rel=1e-6)
    # the two lowest mode shapes in the arc's own section axes (the linear model's basis at the curved beam)
    from flexsim.stability.shapes import mode_shape

    ev = flexsim.eigen(lin)
    order = sorted(np.flatnonzero(ev.values.imag > 1e-6), key=lambda i: ev.values[i].imag)
    for j, i in enumerate(order[:2]):
        c = mode_shape(lin, ev.vectors[:, i]).components["wing"]
        ours = _normalized(np.column_stack([c.flap, c.chord, c.twist])[::5])  # s = 0, 4, 8, 12, 16 m
        theirs = _normalized(fe_shapes[j][::12])
        np.testing.assert_allclose(ours, theirs, atol=1e-3)


def test_curvature_needs_an_exact_beam_and_enough_elements(root):
    """Clear errors naming the file and field: a modal beam is straight; an element may not turn by more than
    half the element-rotation limit unloaded (the loads need the rest); no component may ride on a curved beam
    (its root would be read on the straight parent)."""
    path = root / "tests" / "data" / "exact_cantilever.toml"
    with pytest.raises(SpecError, match=r"exact_cantilever.toml.*curvature_flap.*needs beam = 'exact'"):
        flexsim.load_aircraft(path, {"component.wing.beam": "modal", "component.wing.station.2.curvature_flap": 0.1})
    with pytest.raises(SpecError, match=r"exact_cantilever.toml.*n_elements.*must be >= 13"):
        flexsim.load_aircraft(path, {"component.wing.n_elements": 4, "component.wing.station.1.curvature_chord": 0.3,
                                     "component.wing.station.2.curvature_chord": 0.3})
    split = root / "tests" / "data" / "exact_split_cantilever.toml"  # an outer exact beam on an inner one's tip
    with pytest.raises(SpecError, match=r"exact_split_cantilever.toml.*parent.*'inner' is initially curved"):
        flexsim.load_aircraft(split, {"component.inner.station.1.curvature_flap": 0.01})
    assert flexsim.load_aircraft(split, {"component.outer.station.1.curvature_flap": 0.01})  # the child may be


def test_free_curved_beams_conserve_energy_and_momentum(root):
    """tests/data/exact_free.toml's body with its three exact beams, now curved (the right wing prebent up and
    swept forward in its plane, the left wing bent down, the fin curved forward: element turns up to 0.2 rad
    unloaded), thrown, spinning and vibrating with no air, gravity or damping: T + U, the linear momentum and
    the angular momentum about the inertial origin constant to 1e-6 over 5 s (scipy's DOP853, rtol 1e-10)."""
    curved = {"wing_right": (0.02, 0.01), "wing_left": (-0.03, 0.0), "fin": (0.0, 0.1)}
    over = {f"component.{c}.station.{j}.curvature_{k}": v for c, (kf, kc) in curved.items() for j in (1, 2)
            for k, v in (("flap", kf), ("chord", kc))}
    model = flexsim.build_model(flexsim.load_aircraft(root / "tests" / "data" / "exact_free.toml", over), "qs")
    X = tumble_conserving(model, seed=5, q_amplitude=0.2, t_end=5.0)
    assert np.abs(X[:, model.layout.groups["q"]]).max() > 0.15  # large elastic motion about the curved shape


def test_hale_aircraft_with_prebent_wings(root):
    """aircraft/hale_aircraft.toml with both wings prebent by curvature_flap = +-0.03 1/m (the same value on both
    wings bends both towards their upper surface, or both down: a symmetric aircraft, its mirror operator found).
    Rigid (undeformed, curved) trim at 33 m/s: the strip-theory force balance of the file's closed form
    (tests/test_hale_aircraft.py) with the wing area S_w = 2 int_0^16 cos^2(kappa s) ds = 29.65 m^2 (each strip
    rolled by its local dihedral kappa s sees alpha cos(kappa s) and lifts cos(kappa s) of it upward) within 1e-3
    (found 2.7e-4: the second-order term alpha^2 sin^2(kappa s) / 3). Flexible trims at 26 m/s, level, wings
    level: prebent up, the wing bends further and trims at a higher alpha than the straight wing (found 12.24
    against 8.08 deg); prebent down it bends less and its L sin(alpha) twists the inner wing nose up: lower
    (4.74 deg)."""
    import tomllib

    from flexsim.equilibrium import FlightCondition, TrimSolver

    rho = 0.0889
    data = tomllib.loads((root / "aircraft" / "hale_aircraft.toml").read_text())
    ht = next(c for c in data["component"] if c["name"] == "htail_right")
    i_t, tau = np.radians(ht["incidence_deg"]), ht["control"][0]["effectiveness"]
    mass = 50.0 + 2 * 16 * 0.75 + 10 * 0.2 + 5 * 0.3 + 2.5 * 0.3  # the file's header
    alpha_flexible = {}
    for kappa in (0.0, 0.03, -0.03):
        over = {f"component.{w}.station.{j}.curvature_flap": kappa for w in ("wing_right", "wing_left") for j in (1, 2)}
        model = flexsim.build_model(flexsim.load_aircraft(root / "aircraft" / "hale_aircraft.toml", over), "qs")
        flexible = TrimSolver(model, "flexible").solve(FlightCondition("level", 26.0, rho, 1.0, altitude=20000.0))
        assert flexible.converged
        assert abs(flexible.unknowns["beta_deg"]) < 1e-6 and abs(flexible.unknowns["phi_deg"]) < 1e-6
        alpha_flexible[kappa] = flexible.unknowns["alpha_deg"]
        if kappa == 0.0:
            continue
        assert model.description.mirror is not None  # its mirror operator (symmetry.mirror_operator) found
        V = 33.0
        rigid = TrimSolver(model, "rigid").solve(FlightCondition("level", V, rho, 1.0, altitude=20000.0))
        assert rigid.converged
        S_w, S_t = 2 * (8.0 + np.sin(32.0 * kappa) / (4 * kappa)), 2 * 2.5 * 0.5
        q = 0.5 * rho * V**2
        u = rigid.unknowns
        alpha, delta = np.radians(u["alpha_deg"]), np.radians(u["elevator_deg"])
        closed = ((mass * 9.80665 - u["thrust_N"] * np.sin(alpha)) / (q * 2 * np.pi) - S_t * (i_t + tau * delta)) / (S_w + S_t)
        assert alpha == pytest.approx(closed, rel=1e-3)
    assert alpha_flexible[-0.03] + 2.0 < alpha_flexible[0.0] < alpha_flexible[0.03] - 2.0
