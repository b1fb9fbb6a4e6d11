"""Geometrically exact beam statics of the displacement-based second method (tests/displacement_beam.py)
against independent references: the inextensible elastica of a cantilever under a dead tip force (solved here
by shooting with scipy), the circle a tip moment rolls a beam into, the linear cantilever, and frame
invariance."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from displacement_beam import ExactBeam, PointLoad, StaticProblem

L, EI, N = 1.0, 1.0, 24
STIFF = 1e6  # EA, GA (x EI / L^2): inextensible and shear-rigid to 1e-6


def elastica(p: float) -> tuple[float, float]:
    """Tip deflection (across) and shortening (along) over L of a cantilever under a dead tip force normal
    to its undeformed axis, p = P L^2 / EI: EI theta'' = -P cos(theta), theta(0) = 0, theta'(L) = 0."""
    def rhs(s, y):
        th, k, x, z = y
        return [k, -p * np.cos(th), np.cos(th), np.sin(th)]

    def end(k0):
        return solve_ivp(rhs, (0, 1), [0, k0, 0, 0], rtol=1e-12, atol=1e-13).y[:, -1]

    k0 = brentq(lambda k0: end(k0)[1], 0.0, p * 1.001 + 1e-9, xtol=1e-14)
    th, k, x, z = end(k0)
    return z, 1.0 - x


@pytest.fixture(scope="module")
def problem():
    return StaticProblem(ExactBeam.uniform(L, N, EA=STIFF, GA=STIFF, GJ=0.7, EI2=EI, EI3=3.0 * EI))


@pytest.mark.parametrize("p", [0.1, 1.0, 3.0, 10.0])
def test_dead_tip_force_gives_the_elastica(problem, p):
    sol = problem.solve([PointLoad(N, force=np.array([0.0, 0.0, p * EI / L**2]))], steps=max(2, int(2 * p)))
    across, along = elastica(p)
    tip = sol.positions[-1]
    assert tip[2] == pytest.approx(across * L, rel=5e-3)
    assert L - tip[0] == pytest.approx(along * L, rel=5e-3)
    assert abs(tip[1]) < 1e-12


@pytest.mark.parametrize("turns", [1.0, 0.5])
def test_tip_moment_rolls_the_beam_into_a_circle(problem, turns):
    """M = 2 pi EI / L closes the circle (tip back at the root); pi EI / L gives a half circle (tip at 2 L / pi
    above the root, over it)."""
    M = 2 * np.pi * turns * EI / L
    sol = problem.solve([PointLoad(N, moment=np.array([0.0, -M, 0.0]))], steps=int(8 * turns))
    R = L / (2 * np.pi * turns)
    expected = np.array([0.0, 0.0, 0.0]) if turns == 1.0 else np.array([0.0, 0.0, 2 * R])
    assert np.linalg.norm(sol.positions[-1] - expected) < 1e-3 * L
    # the nodes on one circle: each element bends by the exact angle M L_e / EI, its chord L_e
    theta = M * (L / N) / EI
    Rd = (L / N) / (2 * np.sin(theta / 2))
    assert np.allclose(np.linalg.norm(sol.positions - [0.0, 0.0, Rd], axis=1), Rd, atol=1e-6 * L)
    assert Rd == pytest.approx(R, rel=(theta / 2) ** 2 / 5)  # chord vs arc: 1 + (theta/2)^2 / 6 + ...


def test_a_follower_moment_in_its_plane_is_the_dead_one(problem):
    dead = problem.solve([PointLoad(N, moment=np.array([0.0, -2.0, 0.0]))], steps=3)
    follower = problem.solve([PointLoad(N, moment=np.array([0.0, -2.0, 0.0]), follower=True)], steps=3)
    assert np.allclose(dead.positions, follower.positions, atol=1e-9)


def test_small_loads_give_the_linear_cantilever_in_each_plane(problem):
    """P L^3 / 3 EI in each bending plane, to the two-node elements' discretization error (under 1 / N^2)."""
    P = 1e-5
    flap = problem.solve([PointLoad(N, force=np.array([0.0, 0.0, P]))], steps=1).positions[-1]
    chord = problem.solve([PointLoad(N, force=np.array([0.0, P, 0.0]))], steps=1).positions[-1]
    assert flap[2] == pytest.approx(P * L**3 / (3 * EI), rel=1 / N**2)  # EI2: deflection along e3
    assert chord[1] == pytest.approx(P * L**3 / (3 * 3.0 * EI), rel=1 / N**2)  # EI3: along e2
    assert abs(flap[1]) < 1e-15 and abs(chord[2]) < 1e-15


def test_the_answer_does_not_depend_on_the_beams_orientation():
    """The same beam along a tilted, rolled axis (the frame of a swept wing with dihedral) under the same
    load in its own axes deflects the same in its own axes."""
    from scipy.spatial.transform import Rotation

    frame = Rotation.from_euler("zyx", [35.0, -10.0, 20.0], degrees=True).as_matrix()
    root = np.array([1.0, -2.0, 0.5])
    tilted = StaticProblem(ExactBeam.uniform(L, 12, EA=STIFF, GA=STIFF, GJ=0.7, EI2=EI, EI3=3.0 * EI,
                                             root=root, frame=frame))
    plain = StaticProblem(ExactBeam.uniform(L, 12, EA=STIFF, GA=STIFF, GJ=0.7, EI2=EI, EI3=3.0 * EI))
    load = np.array([0.0, 1.0, 2.0])
    a = plain.solve([PointLoad(12, force=load)], steps=4)
    b = tilted.solve([PointLoad(12, force=frame @ load)], steps=4)
    assert np.allclose((b.positions - root) @ frame, a.positions, atol=1e-9)


def test_small_vibration_gives_the_uniform_cantilevers_frequencies():
    """Euler-Bernoulli bending (beta_n L = 1.87510, 4.69409) in both planes and St-Venant torsion
    ((2n - 1) pi / 2), within 0.1 % with 60 elements (no rotary inertia of bending, shear-rigid)."""
    EI2, EI3, GJ, m, Ip = 1.0, 9.0, 0.5, 1.0, 0.01
    w = StaticProblem(ExactBeam.uniform(L, 60, EA=STIFF, GA=STIFF, GJ=GJ, EI2=EI2, EI3=EI3, m=m,
                                        J=(Ip, 0.0, 0.0))).frequencies()
    bl = np.array([1.87510407, 4.69409113])
    expected = np.sort(np.concatenate([bl**2 * np.sqrt(EI2 / m), bl[:1] ** 2 * np.sqrt(EI3 / m),
                                       (2 * np.arange(1, 3) - 1) * np.pi / 2 * np.sqrt(GJ / Ip)]) / L**2)
    # the lowest five: flap 1, chord 1, torsion 1, flap 2, torsion 2
    assert w[:5] == pytest.approx(expected, rel=1e-3)


def test_a_hale_wing_bent_up_by_a_tip_load_couples_torsion_and_chordwise_bending():
    """The structural half of the trend of Patil, Hodges & Cesnik (J. Aircraft 38(1), 2001; their 16 m wing:
    EI_flap 2e4, EI_chord 4e6, GJ 1e4 N m^2, 0.75 kg/m, 0.1 kg m): as a tip load bends the wing up, torsion and
    chordwise bending couple; the torsion-led branch falls and the chord-led one rises. flexsim (32 elements):
    4.94 / 5.04 Hz undeformed, 3.19 / 6.64 Hz at 8.5 % of the span tip deflection, 1.64 / 7.28 Hz at 24 %; the
    flapwise frequencies move by under 5 %."""
    n = 32
    P = StaticProblem(ExactBeam.uniform(16.0, n, EA=1e9, GA=1e9, GJ=1e4, EI2=2e4, EI3=4e6, m=0.75,
                                        J=(0.1, 1e-4, 0.1)))
    x, low, high, flap1, tips = None, [], [], [], []
    for F in (0.0, 20.0, 60.0):
        if F > 0:
            sol = P.solve([PointLoad(n, force=np.array([0.0, 0.0, F]))], steps=3, x0=x)
            x, tip = sol.state, sol.positions[-1][2]
        else:
            tip = 0.0
        w, E = P.modes(x)
        pair = np.sort(np.argsort(-(E[:6, 3] + E[:6, 5]))[:2])  # most torsion + chordwise bending energy
        low.append(w[pair[0]])
        high.append(w[pair[1]])
        flap1.append(w[0])
        tips.append(tip / 16.0)
    assert tips[-1] == pytest.approx(0.241, abs=0.005)
    assert low[0] == pytest.approx(np.pi / 2 * np.sqrt(1e4 / 0.1) / 16.0, rel=2e-3)  # undeformed: pure torsion
    assert low[0] > low[1] > low[2] and low[2] < 0.4 * low[0]
    assert high[0] < high[1] < high[2] and high[2] > 1.4 * high[0]
    assert max(flap1) < 1.05 * min(flap1)


def follower_elastica(p: float) -> tuple[float, float, float]:
    """Tip deflection, shortening (over L) and tip slope of a cantilever whose tip force stays normal to the
    tip section, p = P L^2 / EI: EI theta'' = -P cos(theta - theta_L), theta(0) = 0, theta'(L) = 0 and
    theta(L) = theta_L (solved here by shooting on theta'(0) and theta_L)."""
    from scipy.optimize import fsolve

    def end(k0, thL):
        def rhs(s, y):
            th, k, x, z = y
            return [k, -p * np.cos(th - thL), np.cos(th), np.sin(th)]
        return solve_ivp(rhs, (0, 1), [0, k0, 0, 0], rtol=1e-12, atol=1e-13).y[:, -1]

    k0, thL = fsolve(lambda v: [end(*v)[1], end(*v)[0] - v[1]], [p, p / 2], xtol=1e-13)
    th, k, x, z = end(k0, thL)
    return z, 1.0 - x, thL


@pytest.mark.parametrize("p", [1.0, 3.0])
def test_follower_tip_force_gives_the_follower_elastica(problem, p):
    sol = problem.solve([PointLoad(N, force=np.array([0.0, 0.0, p * EI / L**2]), follower=True)], steps=2 * int(p))
    across, along, slope = follower_elastica(p)
    tip = sol.positions[-1]
    assert tip[2] == pytest.approx(across * L, rel=5e-3)
    assert L - tip[0] == pytest.approx(along * L, rel=5e-3)
    e1 = sol.rotations[-1][:, 0]  # the tip section's axis: its slope is the elastica's
    assert np.arctan2(e1[2], e1[0]) == pytest.approx(slope, rel=5e-3)
    assert across > elastica(p)[0]  # the follower force bends the beam further than the dead one


def test_the_goland_wing_from_its_aircraft_file_vibrates_as_the_modal_beam(root):
    """Same station data, two structure builders: the exact beam of aircraft/goland_wing.toml (40 elements,
    bending-torsion coupled by the 0.183 m c.g. offset) against the modal component (4 x 4 eigenfunctions):
    7.665 / 15.25 / 38.8 Hz, within 0.05 % for the first two modes and 0.3 % for the third."""
    from flexsim.spec import load_aircraft
    from flexsim.structure.assembly import build_component, clamped_frequencies

    spec = load_aircraft(root / "aircraft" / "goland_wing.toml")
    c = spec.components[0]
    modal = clamped_frequencies(build_component(c, spec))[:3]
    exact = StaticProblem(ExactBeam.from_component(c, 40)).frequencies()[:3]
    assert exact[:2] == pytest.approx(modal[:2], rel=5e-4)
    assert exact[2] == pytest.approx(modal[2], rel=3e-3)
    uncoupled = ExactBeam.from_component(c, 40)
    uncoupled.cg_offset = None  # without the offset the first torsion frequency changes: the coupling is real
    assert StaticProblem(uncoupled).frequencies()[1] != pytest.approx(exact[1], rel=1e-2)
