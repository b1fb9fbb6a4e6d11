"""The geometrically exact beam component (beam = "exact", flexsim/structure/strain_beam.py and
flexsim/model/points.py) against independent references: the inextensible elastica of a cantilever under a
dead and a follower tip force (shooting with scipy), the circle a tip moment rolls it into, the analytic
frequencies of a uniform cantilever, and Goland's wing (flutter, divergence) against the exact solution and the
modal beam."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, newton

import flexsim
from invariants import tumble_conserving
from flexsim.equilibrium import Condition
from flexsim.equilibrium.clamped import clamped_equilibrium

L, EI = 16.0, 2.0e4


def elastica(p: float, follower: bool = False, stretch: float = 0.0) -> tuple[float, float]:
    """(tip deflection across, shortening along) / L of a cantilever under a tip force P, p = P L^2 / EI,
    dead (normal to the undeformed axis: EI theta'' = -P cos theta) or follower (normal to the tip section:
    EI theta'' = -P cos(theta_L - theta)); theta(0) = 0, theta'(L) = 0. ``stretch`` = P / EA (dead force only):
    an extensible beam, axial strain eps = (P / EA) sin theta, every length (and the moment arm) times 1 + eps
    (s the undeformed arc length)."""
    def shoot(k0, thL):
        def rhs(s, y):
            th, k, x, z = y
            e = 1.0 + stretch * np.sin(th)
            return [k, -p * e * (np.cos(thL - th) if follower else np.cos(th)), e * np.cos(th), e * np.sin(th)]
        return solve_ivp(rhs, (0, 1), [0, k0, 0, 0], rtol=1e-12, atol=1e-13).y[:, -1]

    if not follower:
        k0 = brentq(lambda k: shoot(k, 0.0)[1], 0.0, p * 1.001 + 1e-9, xtol=1e-14)
        th, _, x, z = shoot(k0, 0.0)
        return z, 1 - x
    def root_curvature(thL):
        return brentq(lambda k: shoot(k, thL)[1], 0.0, 2 * p + 1e-9, xtol=1e-14)

    def slope_gap(thL):  # the tip slope the shooting gives less the one the follower force was turned by
        return shoot(root_curvature(thL), thL)[0] - thL

    # the tip slope by the secant method from the dead force's, to 1e-14 (a fixed-point iteration on it takes 38
    # solves for the root curvature at p = 3, the secant 11, the answers the same to 2e-14); newton raises if
    # it does not converge
    thL = newton(slope_gap, slope_gap(0.0), tol=1e-14, maxiter=50)
    th, _, x, z = shoot(root_curvature(thL), thL)
    return z, 1 - x


def _model(root, n_elements=24, **over):
    over = {"component.wing.n_elements": n_elements, **over}
    return flexsim.build_model(flexsim.load_aircraft(root / "tests" / "data" / "exact_cantilever.toml", over), "qs")


@pytest.fixture(scope="module")
def beam(root):
    return _model(root)


@pytest.fixture(scope="module")
def free_beams(root):
    """tests/data/exact_free.toml: a body with three exact beams, no aerodynamics (two tests)."""
    return flexsim.build_model(flexsim.load_aircraft(root / "tests" / "data" / "exact_free.toml"), "qs")


@pytest.fixture(scope="module")
def follower(root):
    return _model(root, **{"engine.lift.follows_structure": True})


@pytest.fixture(scope="module")
def couple(root):
    return _model(root, **{"engine.lift.max_thrust": 1e-9, "engine.couple_upper.max_thrust": 1.0,
                           "engine.couple_lower.max_thrust": 1.0})


def _loaded(model, force: float, steps: int):
    """The static equilibrium under the tip engine's thrust ``force`` (N), by continuation in the load."""
    eq = None
    for lam in np.linspace(force / steps, force, steps):
        eq = clamped_equilibrium(model, Condition(0.0, 0.0, 1.0, 0.0), u=[lam], start=eq)
        assert eq.converged
    return eq


def _tip(model, eq):
    nodes = np.asarray(model.functions.beam_nodes()(eq.x))
    return nodes[:, -1]  # body axes: right wing, y span, z down


@pytest.mark.parametrize("p", [0.1, 1.0, 3.0, 10.0])
def test_dead_tip_force_gives_the_elastica(beam, p):
    eq = _loaded(beam, p * EI / L**2, max(1, int(2 * p)))
    tip = _tip(beam, eq)
    across, along = elastica(p)
    assert -tip[2] == pytest.approx(across * L, rel=5e-3)
    assert L - tip[1] == pytest.approx(along * L, rel=5e-3)
    assert abs(tip[0]) < 1e-9 * L


def _extensible(root, n_elements: int, EA: float, **over):
    return _model(root, n_elements, **{"component.wing.station.1.EA": EA, "component.wing.station.2.EA": EA}, **over)


def test_extensible_beam_stretches_and_bends_as_the_extensible_elastica(root):
    """EA given: the elements stretch. A dead force along the span lengthens the beam by exactly P L / EA
    (the strain energy is quadratic in the elongations); a dead tip force across it, P L^2 / EI = 3 with
    P / EA = 0.1, gives the extensible elastica (axial strain (P / EA) sin theta) within 0.5 %, whose tip
    deflection is 6 % beyond the inextensible one's."""
    P = 3.0 * EI / L**2
    EA = P / 0.1
    m = _extensible(root, 24, EA)
    assert "wing.axial1" in m.layout.names
    tip = _tip(m, _loaded(m, P, 6))
    across, along = elastica(3.0, stretch=0.1)
    assert -tip[2] == pytest.approx(across * L, rel=5e-3)
    assert L - tip[1] == pytest.approx(along * L, rel=5e-3)
    assert across > 1.05 * elastica(3.0)[0]
    axial = _extensible(root, 4, EA, **{"engine.lift.thrust_axis": [0.0, 1.0, 0.0]})
    tip = _tip(axial, _loaded(axial, P, 1))
    assert tip[1] == pytest.approx(L * (1 + P / EA), rel=1e-9)


def test_axial_frequencies_of_the_extensible_cantilever(root):
    """The clamped-free rod: omega_n = (2n - 1) pi / 2 sqrt(EA / m) / L, n = 1, 2, within 0.1 % (40 elements,
    node-lumped mass), the bending frequencies unchanged."""
    EA = 1.0e5
    lin = flexsim.linearize((m := _extensible(root, 40, EA)), clamped_equilibrium(m, Condition(0.0, 0.0, 1.0, 0.0)),
                            "CW:wing", outputs=False, winds=False)
    f = np.sort([r.eigenvalue.imag for r in flexsim.modes(lin) if r.eigenvalue.imag > 0])
    for n in (1, 2):
        e = (2 * n - 1) * np.pi / 2 * np.sqrt(EA / 0.75) / L
        assert np.min(np.abs(f - e)) < 1e-3 * e
    e = 1.87510407**2 * np.sqrt(EI / 0.75) / L**2
    assert np.min(np.abs(f - e)) < 1e-3 * e


@pytest.mark.parametrize("p", [1.0, 3.0])
def test_follower_tip_force_gives_the_follower_elastica(follower, p):
    tip = _tip(follower, _loaded(follower, p * EI / L**2, 2 * int(p)))
    across, along = elastica(p, follower=True)
    assert -tip[2] == pytest.approx(across * L, rel=5e-3)
    assert L - tip[1] == pytest.approx(along * L, rel=5e-3)


@pytest.mark.parametrize("turns", [1.0, 0.5])
def test_tip_couple_rolls_the_beam_into_a_circle(couple, turns):
    """A follower couple M = 2 pi EI / L at the tip (two tip forces 1 m apart along the section normal)
    closes the circle; pi EI / L makes a half circle, the tip 2 L / pi above the root."""
    M = 2 * np.pi * turns * EI / L
    tip = _tip(couple, _loaded(couple, M, int(8 * turns)))  # couple = force x 1 m
    R = L / (2 * np.pi * turns)
    expected = np.zeros(3) if turns == 1.0 else np.array([0.0, 0.0, -2 * R])
    assert np.linalg.norm(tip - expected) < 1e-3 * L


def test_small_deformation_frequencies_of_the_uniform_cantilever(root):
    """In vacuum, 40 elements: flap bending beta_n L = 1.87510, 4.69409, 7.85476 and torsion (2n - 1) pi / 2
    sqrt(GJ / I_theta) / L, n = 1, 2, within 0.1 % (the third torsion is 0.16 % high: the node-lumped rotary
    inertia); chordwise bending (which has the section's rotary inertia about its normal, as the modal beam)
    within 0.1 % of the modal beam's."""
    def freqs(model):
        lin = flexsim.linearize(model, clamped_equilibrium(model, Condition(0.0, 0.0, 1.0, 0.0)), "CW:wing",
                                outputs=False, winds=False)
        return np.sort([r.eigenvalue.imag for r in flexsim.modes(lin) if r.eigenvalue.imag > 0])

    f = freqs(_model(root, 40))
    bl = np.array([1.87510407, 4.69409113, 7.85475744])
    for e in np.concatenate([bl**2 * np.sqrt(EI / 0.75) / L**2, (2 * np.arange(1, 3) - 1) * np.pi / 2 * np.sqrt(1e5) / L]):
        assert np.min(np.abs(f - e)) < 1e-3 * e
    modal = flexsim.build_model(flexsim.load_aircraft(root / "tests" / "data" / "exact_cantilever.toml", {
        "component.wing.beam": "modal", "component.wing.n_flap": 3, "component.wing.n_chord": 2,
        "component.wing.n_torsion": 3}), "qs")
    fm = freqs(modal)
    chord = [fm[i] for i in range(fm.size) if np.min(np.abs(fm[i] - bl[:2] ** 2 * np.sqrt(4e6 / 0.75) / L**2)) < 0.01 * fm[i]]
    assert len(chord) == 2
    for e in chord:
        assert np.min(np.abs(f - e)) < 1e-3 * e


@pytest.fixture(scope="module")
def goland(root):
    """Goland's wing, p-k (Theodorsen) from 10 to 300 m/s (15 speeds), as the modal beam and as a 20-element exact
    beam. The p-k refines each crossing between grid speeds, so the grid only has to bracket them: 30 speeds
    gave the same flutter speed and frequency to 2.1e-6 and 9e-7 relative and the same divergence speed (the
    refinement's tolerance; the checks: 3e-3 and 5e-3), at half the linear models."""
    from flexsim.stability.flutter import pk_method

    out = {}
    for beam in ("modal", "exact"):
        spec = flexsim.load_aircraft(root / "aircraft" / "goland_wing.toml",
                                     {"component.wing.beam": beam, "component.wing.n_elements": 20})
        model = flexsim.build_model(spec, "qs")
        fam = flexsim.linear_family(model, flexsim.wind_tunnel(model, rho=1.225), "CW:wing", circulatory=True)
        out[beam] = pk_method(fam, np.linspace(10.0, 300.0, 15))
    return out


def test_goland_flutter_and_divergence_of_the_exact_beam(goland):
    """Small deformation: the exact continuous-beam values (Goland 1945: 136.98 m/s, 70.03 rad/s; divergence
    252.6 m/s) within 0.5 %, and the modal beam's p-k answer within 0.3 %."""
    ex, mo = goland["exact"], goland["modal"]
    assert ex.flutter.speed == pytest.approx(136.98, rel=5e-3)
    assert ex.flutter.frequency == pytest.approx(70.03, rel=5e-3)
    assert ex.divergence.speed == pytest.approx(252.6, rel=5e-3)
    assert ex.flutter.speed == pytest.approx(mo.flutter.speed, rel=3e-3)
    assert ex.flutter.frequency == pytest.approx(mo.flutter.frequency, rel=3e-3)
    assert ex.divergence.speed == pytest.approx(mo.divergence.speed, rel=3e-3)


def test_free_exact_beams_conserve_energy_and_momentum(free_beams):
    """A body with three exact-beam components thrown, spinning and vibrating at large amplitude (element
    rotations near 0.3 rad: the tips move by about a third of the span), no aerodynamics, gravity or damping:
    T + U, the inertial linear momentum and the angular momentum about the inertial origin constant to 1e-6
    over 10 s (DOP853, rtol 1e-10), while the aircraft tumbles."""

    model = free_beams
    lay = model.layout
    X = tumble_conserving(model, seed=3, q_amplitude=0.3, t_end=10.0)
    assert np.ptp(X[:, lay.index("phi")]) > 1.0
    assert np.abs(X[:, lay.groups["q"]]).max() > 0.2  # large elastic motion


def test_an_element_rotating_too_far_is_an_analysis_failure(root):
    """Beyond 0.75 rad per element the rotation series lose accuracy: the linearization refuses the point and
    says to use more elements (an AnalysisError, which scenarios report as a failure entry)."""
    from flexsim.errors import AnalysisError

    model = _model(root, n_elements=4)
    eq = _loaded(model, 3.0 * EI / L**2, 3)  # P L^2 / EI = 3 on four elements: below the limit
    flexsim.linearize(model, eq, "CW:wing")
    eq.x[model.layout.groups["q"]] *= 3.0  # three times the rotations: beyond it
    with pytest.raises(AnalysisError, match="use more elements"):
        flexsim.linearize(model, eq, "CW:wing")


def _frequencies(model, eq=None):
    eq = eq or clamped_equilibrium(model, Condition(0.0, 0.0, 1.0, 0.0))
    lin = flexsim.linearize(model, eq, "RA", outputs=False, winds=False)  # the roots only
    return np.sort([r.eigenvalue.imag for r in flexsim.modes(lin) if r.eigenvalue.imag > 0])


def test_an_exact_beam_riding_on_an_exact_parent_is_one_beam(root, beam):
    """The 16 m cantilever as an inner 8 m exact beam and an outer one on its tip (12 + 12 elements) against the
    single 24-element beam (the same elements): the tip under a dead force P L^2 / EI = 3 and the frequencies
    (in vacuum, undeformed and at that load) agree to 1e-7 relative: the child's root rides on the parent's
    exact section and its loads reach the parent's coordinates through its root resultant."""
    one = beam  # the 24-element cantilever
    two = flexsim.build_model(flexsim.load_aircraft(root / "tests" / "data" / "exact_split_cantilever.toml"), "qs")
    P = 3.0 * EI / L**2
    eq1, eq2 = _loaded(one, P, 6), _loaded(two, P, 6)
    t1, t2 = _tip(one, eq1), _tip(two, eq2)
    assert np.abs(t1 - t2).max() < 1e-7 * L
    assert -t1[2] == pytest.approx(elastica(3.0)[0] * L, rel=5e-3)
    for a, b in ((_frequencies(one), _frequencies(two)), (_frequencies(one, eq1), _frequencies(two, eq2))):
        assert a.size == b.size
        assert np.abs(a[:12] - b[:12]).max() < 1e-7 * a[11]


def test_an_exact_beam_on_a_modal_parent_moves_with_its_shapes(root):
    """The inner half as a modal beam (4 flap, 2 chord, 3 torsion shapes) carrying the outer half as an exact
    beam, against the same modal inner half carrying a modal outer half (4, 2, 3 shapes): in the
    small-deformation limit the first six frequencies agree within 0.5 % (found: 0.3 %) and a small tip force
    moves the tip alike within 0.5 %. Both share the modal half's Ritz error (its free-end shapes carry the
    outer half's root moment poorly: 1.3 % on the first frequency against the single exact beam)."""
    inner = {"component.inner.beam": "modal", "component.inner.n_flap": 4, "component.inner.n_chord": 2,
             "component.inner.n_torsion": 3}
    path = root / "tests" / "data" / "exact_split_cantilever.toml"
    mixed = flexsim.build_model(flexsim.load_aircraft(path, inner), "qs")
    modal = flexsim.build_model(flexsim.load_aircraft(path, {**inner, "component.outer.beam": "modal",
                                "component.outer.n_flap": 4, "component.outer.n_chord": 2,
                                "component.outer.n_torsion": 3}), "qs")
    f_mixed, f_modal = _frequencies(mixed), _frequencies(modal)
    for e in f_modal[:6]:
        assert np.min(np.abs(f_mixed - e)) < 5e-3 * e
    P = 0.01 * EI / L**2
    tip = _tip(mixed, _loaded(mixed, P, 1))
    eq = _loaded(modal, P, 1)
    bp = modal.structure.points("outer", [8.0], np.zeros((1, 3)))
    tip_modal = bp.a[0] + bp.B[0] @ np.asarray(eq.x)[modal.layout.groups["q"]]
    assert tip[2] == pytest.approx(tip_modal[2], rel=5e-3)


def test_a_modal_component_on_an_exact_beam_is_refused(root):
    """A modal component's shapes are linear in its parent's: on an exact beam that is refused, naming the field."""
    from flexsim.errors import SpecError

    with pytest.raises(SpecError, match=r"component.*parent.*only exact beams can ride"):
        flexsim.load_aircraft(root / "tests" / "data" / "exact_split_cantilever.toml", {"component.outer.beam": "modal"})


def test_the_march_of_an_exact_model_solves_its_mass_matrix_exactly(free_beams):
    """The ETD march's right-hand side of a model with exact beams (ResidualRhs: the mass-matrix iteration about
    the start's E) equals the direct solve of E(x) x' = f(x) (the parametric right-hand side) to 1e-7 (the
    iteration stops at 1e-8 relative) at states far from the start (element rotations 0.3 rad, spinning), in
    any order of calls."""
    from flexsim.simulate.nonlinear import NonlinearSimulator, ParametricRhs, ResidualRhs

    model = free_beams
    lay = model.layout
    sim = NonlinearSimulator(model, np.array([0.0, 1.0, 0.0]), np.zeros(len(model.controls)), compiled=False)
    x0 = np.zeros(model.n_x)
    x0[lay.groups["V"]] = [30.0, 0.0, 0.0]
    rhs, direct = ResidualRhs(sim, x0, tol=1e-8), ParametricRhs(sim)
    rng = np.random.default_rng(5)
    for amplitude in (0.3, 0.05, 0.3):
        x = x0.copy()
        x[lay.groups["omega"]] = rng.uniform(-1, 1, 3)
        x[lay.groups["q"]] = amplitude * rng.uniform(-1, 1, lay.groups["q"].size)
        x[lay.groups["qd"]] = rng.standard_normal(lay.groups["qd"].size)
        a, b = rhs(0.0, x), direct(0.0, x)
        assert np.abs(a - b).max() <= 1e-7 * np.abs(b).max()


def test_the_element_functions_closed_forms_are_the_derivatives_of_the_rodrigues_formulas():
    """strain_beam.element_function's closed forms (series in |t|^2 and their derivatives) against automatic
    derivatives of the Rodrigues formulas written with sin and cos (an independent expression): E, g = G e_1,
    G, Dg = dg/dt, w = G t', and the time derivatives w', g', g'' for element rotations from 0.05 rad (below,
    the sin and cos forms lose digits to cancellation) to 0.75 rad (MAX_ELEMENT_ROTATION) and random rates; and
    at t = 0 the second-order Taylor expansion g(t(tau)) = e_1 + t x e_1 / 2 + t x (t x e_1) / 6 along
    t = tau t' + tau^2 t'' / 2: g' = t' x e_1 / 2, g'' = t'' x e_1 / 2 + t' x (t' x e_1) / 3, w' = t''."""
    import casadi as ca

    from flexsim.structure.strain_beam import MAX_ELEMENT_ROTATION, element_function

    t, td, tdd = (ca.SX.sym(n, 3) for n in ("t", "td", "tdd"))
    th = ca.sqrt(ca.dot(t, t))
    S = ca.skew(t)
    S2 = ca.mtimes(S, S)
    E = ca.DM.eye(3) + ca.sin(th) / th * S + (1 - ca.cos(th)) / th ** 2 * S2
    G = ca.DM.eye(3) + (1 - ca.cos(th)) / th ** 2 * S + (th - ca.sin(th)) / th ** 3 * S2
    g = G[:, 0]
    w = ca.mtimes(G, td)
    gd = ca.jtimes(g, t, td)
    z, zd = ca.vertcat(t, td), ca.vertcat(td, tdd)
    ref = ca.Function("ref", [t, td, tdd], [E, g, G, ca.jacobian(g, t), w, ca.jtimes(w, z, zd), gd,
                                             ca.jtimes(gd, z, zd)])
    f = element_function()
    rng = np.random.default_rng(11)
    for magnitude in (0.05, 0.1, 0.4, MAX_ELEMENT_ROTATION):
        for _ in range(10):
            v = rng.standard_normal(3)
            args = (magnitude * v / np.linalg.norm(v), rng.standard_normal(3), rng.standard_normal(3))
            for name, a, b in zip(f.name_out(), f(*args), ref(*args)):
                a, b = np.array(a), np.array(b)
                assert np.abs(a - b).max() <= 1e-10 * max(1.0, np.abs(b).max()), (name, magnitude)
    b, c = rng.standard_normal(3), rng.standard_normal(3)
    e1 = np.array([1.0, 0.0, 0.0])
    out = dict(zip(f.name_out(), (np.array(v) for v in f(np.zeros(3), b, c))))
    assert np.allclose(out["gd"].ravel(), 0.5 * np.cross(b, e1), rtol=0, atol=1e-15)
    assert np.allclose(out["gdd"].ravel(), 0.5 * np.cross(c, e1) + np.cross(b, np.cross(b, e1)) / 3, rtol=0, atol=1e-14)
    assert np.allclose(out["wd"].ravel(), c, rtol=0, atol=1e-15)


def test_the_march_of_an_exact_model_iterates_well_inside_its_discretization_error(root, monkeypatch):
    """A march's mass-matrix iteration stops at ResidualRhs.tolerance(h) (1e-4 relative at 20 ms steps, as h^2
    below): on a trainer with exact wings (4 elements each, Jones lag states) through a 1-cos gust, the history
    it gives differs from the fully converged one (1e-9) by less than 2 % of the step's own discretization
    error (the 20 ms march against a 5 ms one, both converged), in the body and the elastic states. The march
    runs 1.2 s: the gust (2 H = 50 m from 15 m at 60 m/s) is over by 1.08 s and every group's largest
    discretization error falls inside it (V 2.3e-3, omega 2.5e-4, q 4.4e-6, qd 2.4e-4 at 1.2 s, the same
    figures as a 2 s march's), the iteration's part 1.3e-5 to 6.6e-5 of them in either march."""
    from flexsim.aero.gusts import OneMinusCosine
    from flexsim.equilibrium import FlightCondition
    from flexsim.model.linearize import linearize
    from flexsim.simulate import nonlinear
    from flexsim.simulate.nonlinear import NonlinearSimulator

    over = {f"component.{w}.{k}": v for w in ("wing_right", "wing_left") for k, v in (("beam", "exact"),
                                                                                    ("n_elements", 4))}
    model = flexsim.build_model(flexsim.load_aircraft(root / "tests" / "data" / "trainer.toml", over), "jones")
    tr = flexsim.trim(model, FlightCondition("level", 60.0, 1.225), "flexible")
    assert tr.converged
    lin = linearize(model, tr, "UA")
    A = lin.state_matrix()
    sim = NonlinearSimulator(model, tr.p, tr.u, [OneMinusCosine(3.0, 25.0, 15.0)], compiled=False)
    assert nonlinear.ResidualRhs.tolerance(0.02) == 1e-4
    default = sim.run_etd(tr.x, A, 1.2, 0.01, step=0.02, lin=lin)
    monkeypatch.setattr(nonlinear.ResidualRhs, "TOL_20MS", 1e-9)
    converged = sim.run_etd(tr.x, A, 1.2, 0.01, step=0.02, lin=lin)
    fine = sim.run_etd(tr.x, A, 1.2, 0.005, step=0.005, lin=lin)
    assert default.complete and converged.complete and fine.complete
    lay = model.layout
    for group in ("V", "omega", "q", "qd"):
        cols = lay.groups[group]
        iteration = np.abs(default.x[:, cols] - converged.x[:, cols]).max()
        discretization = np.abs(converged.x[:, cols] - fine.x[::2, cols]).max()
        assert discretization > 0 and iteration <= 0.02 * discretization, group
