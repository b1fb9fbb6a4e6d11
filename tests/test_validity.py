"""Answers that cannot be true are failures, never converged (flexsim/model/validity.py): an exact beam's
elements beyond the 0.75 rad its kinematics hold (their node spacing then breaks too), a modal beam deflected
beyond half its length, a singular matrix in a static sweep. On the 16 m cantilever of
tests/data/point_load_cantilever.toml (EI_flap 2e4 N m^2, a 1 N tip load up); the scenario cases of the same
kind (the follower couple of 12.7 x 2 pi EI / L, alternating tip loads, a modal follower force, a soft modal
wing trimmed, a gust run) are tests/data/robustness/scenarios/{exact,modal}_*.toml."""

import json
import re

import numpy as np
import pytest

import flexsim
from flexsim.equilibrium import Condition
from flexsim.equilibrium.clamped import clamped_equilibrium
from flexsim.equilibrium.static import deformed_shape, load_sweep
from flexsim.model.validity import StateScreen, state_problems
from flexsim.spec.schema import MAX_ELEMENT_ROTATION
from flexsim.structure.strain_beam import StrainBeam

L, EI = 16.0, 2.0e4
TURNS = 1.27  # the couple of 12.7 turns, divided by 10 so that its remedy stays cheap to build
COUPLE = {"point_load.tip.follower": True, "point_load.tip.force": [0.0, 0.0, 0.0],
          "point_load.tip.moment": [-TURNS * 2 * np.pi * EI / L, 0.0, 0.0]}  # about the span: bends tip up
MODAL = {"component.wing.beam": "modal", "component.wing.n_flap": 4, "component.wing.n_chord": 0,
         "component.wing.n_torsion": 1}


def _model(root, **over):
    return flexsim.build_model(flexsim.load_aircraft(root / "tests" / "data" / "point_load_cantilever.toml", over), "qs")


def _sweep(model, scales):
    solve = lambda s, start: clamped_equilibrium(model, Condition(0.0, 0.0, 1.0, 0.0, load_scale=s), start=start)
    return list(load_sweep(solve, scales))


def _rotation(model, x) -> float:
    cs = model.structures[0]
    return StrainBeam.of(cs.component).largest_rotation(np.asarray(x)[model.layout.component_q[cs.component.name]])


@pytest.fixture(scope="module")
def eight(root):
    return _model(root, **{"component.wing.n_elements": 8}, **COUPLE)


def test_node_spacing_is_the_chord_of_each_arc_while_the_series_hold(root):
    """An element bent by theta is an arc whose chord is 2 sin(theta / 2) / theta of its length; the model's
    chain (the series) gives it to round-off up to 0.75 rad in any direction, and 2 % off at 5 rad."""
    beam = StrainBeam.of(flexsim.load_aircraft(root / "tests" / "data" / "point_load_cantilever.toml",
                                               {"component.wing.n_elements": 8}).components[0])
    Le = L / 8
    rng = np.random.default_rng(1)
    for size in (1e-6, 0.3, MAX_ELEMENT_ROTATION):
        q = rng.normal(size=beam.n)
        q *= size / np.linalg.norm(beam.element_rotations(q), axis=-1).max()
        spacing = np.linalg.norm(np.diff(beam.node_positions(q), axis=0), axis=1)
        assert np.abs(spacing - beam.element_chords(q)).max() < 1e-13 * Le
    flap = np.zeros(beam.n)
    flap[beam.dof_names().index("flap1"):beam.dof_names().index("flap1") + 8] = theta = 5.0
    assert beam.element_chords(flap) == pytest.approx(2 * np.sin(theta / 2) / theta * Le, rel=1e-14)
    spacing = np.linalg.norm(np.diff(beam.node_positions(flap), axis=0), axis=1)  # the series' error compounds
    assert 0.003 < abs(spacing[0] / beam.element_chords(flap)[0] - 1) < 0.01  # along the chain: 0.5 % at the
    assert 0.1 < abs(spacing[-1] / beam.element_chords(flap)[-1] - 1) < 0.2  # root, 14 % at the tip


def test_the_follower_couple_beyond_the_rotation_bound_is_a_failure_that_says_how_many_elements(eight):
    """1.27 turns on 8 elements (1.0 rad each): the residual converges (a planar follower couple gives the
    same generalized force at any deflection, so Newton's first step is exact), the state does not: not
    converged, the element, its rotation and 11 elements named. Five times that (the issue's 12.7 turns at load
    scale 0.5: 4.99 rad per element) also breaks the node spacing: 0.486 m at the root to 0.418 m at the tip,
    where every element's arc has the chord 2 sin(theta / 2) / theta L_e = 0.484 m."""
    (_, eq), = _sweep(eight, [1.0])
    assert not eq.converged and eq.residual < 1e-6
    assert "element 1 of 8 rotates by 0.997 rad, beyond the 0.75 rad" in eq.invalid
    assert "use more elements (n_elements = 11 or more)" in eq.invalid
    (_, far), = _sweep(eight, [5.0])
    problems = state_problems(eight, far.x)
    assert "rotates by 4.99 rad" in problems[0] and "(n_elements = 54 or more)" in problems[0]
    theta = 5 * TURNS * 2 * np.pi / 8
    assert f"makes a chord of {2 * np.sin(theta / 2) / theta * L / 8:.4g} m" in problems[1]
    assert "nodes 8 and 9 are 0.4175 m apart where element 8 (2 m)" in problems[1]
    assert "kinematics broke down" in problems[1]


def test_the_follower_couple_with_the_elements_the_message_asks_for_is_the_circle(root, eight):
    """With the count the failure names (11), the same couple converges and every node lies on the circle of
    radius L / (2 pi 1.27) the couple rolls the beam into (constant-strain elements are exact arcs), the tip at
    angle 2 pi 1.27 around it."""
    (_, eq), = _sweep(eight, [1.0])
    n = int(re.search(r"n_elements = (\d+) or more", eq.invalid).group(1))
    model = _model(root, **{"component.wing.n_elements": n}, **COUPLE)
    (_, eq), = _sweep(model, [1.0])
    assert eq.converged and not eq.invalid and _rotation(model, eq.x) <= MAX_ELEMENT_ROTATION
    R, phi = L / (2 * np.pi * TURNS), 2 * np.pi * TURNS
    nodes = np.asarray(deformed_shape(model, eq.x)["wing"]["position_m"])  # body axes: y span, z down
    centre = np.array([0.0, 0.0, -R])  # the tip bends up (z negative)
    assert np.abs(np.linalg.norm(nodes - centre, axis=1) - R).max() < 1e-9 * L
    assert nodes[-1] == pytest.approx([0.0, R * np.sin(phi), -R * (1 - np.cos(phi))], abs=1e-9 * L)


def test_alternating_tip_loads_on_four_elements_converge_only_within_the_bound(root):
    """Tip loads alternating up to +-9990 N on 4 elements (P L^2 / EI up to 128): the sweep goes through every
    scale; those that converge have every element within 0.75 rad, the others (the root element beyond it)
    are failures naming it; a time history's rows beyond the bound are found with the same message."""
    model = _model(root, **{"component.wing.n_elements": 4})
    scales = [10.0, -20.0, 30.0, -500.0, 1000.0, -5000.0, 9990.0, -9990.0]
    out = _sweep(model, scales)
    assert [s for s, _ in out] == scales
    for s, eq in out:
        if eq.converged:
            assert _rotation(model, eq.x) <= MAX_ELEMENT_ROTATION and not eq.invalid
        else:
            assert "of 4 rotates by" in eq.invalid and "use more elements" in eq.invalid
            assert _rotation(model, eq.x) > MAX_ELEMENT_ROTATION
    assert [s for s, eq in out if eq.converged] == [10.0, -20.0, 30.0, -500.0]
    X = np.array([eq.x for _, eq in out])
    row, message = StateScreen.of(model).first(X)
    assert row == 4 and "rotates by" in message and message.endswith("use more elements (n_elements)")
    assert StateScreen.of(model).ok(X[3]) and not StateScreen.of(model).ok(X[4])


def test_a_modal_beam_beyond_half_its_length_is_out_of_the_linear_range(root):
    """A dead tip force on the modal beam: its linear tip deflection P L^3 / (3 EI) at 0.45 L converges, at
    0.55 L it is a failure saying the linear model is out of its range; the issue's 1e5 N follower force
    (a 6822 m tip) too."""
    model = _model(root, **MODAL)
    P = lambda frac: frac * L * 3 * EI / L**3  # noqa: E731
    (_, ok), (_, over) = _sweep(model, [P(0.45), P(0.55)])
    assert ok.converged and -deformed_shape(model, ok.x)["wing"]["tip_displacement_m"][2] == pytest.approx(
        0.45 * L, rel=5e-3)
    assert not over.converged and over.residual < 1e-6
    assert re.search(r"wing: the modal \(linear\) beam deflects by 8\.79\d m at s = 16 m, beyond 0\.5 of its 16 m "
                     r"length: outside the linear model's range", over.invalid)
    follower = _model(root, **MODAL, **{"point_load.tip.follower": True, "point_load.tip.force": [0.0, 0.0, -1e5]})
    (_, eq), = _sweep(follower, [1.0])
    assert not eq.converged and "deflects by 6822 m" in eq.invalid


def test_a_singular_jacobian_is_a_failed_equilibrium_not_an_exception(root, monkeypatch):
    """Newton meeting a singular jacobian gives a non-converged equilibrium that says so (a continuation then
    tries smaller steps, a sweep goes on)."""
    model = _model(root, **MODAL)
    dense = model.functions.dense

    def singular(name):
        f = dense(name)
        if name not in ("lin", "lin_states"):  # Newton's J: lin's or its state part
            return f
        return lambda *a: (lambda out: (out[0], 0.0 * out[1], *out[2:]))(f(*a))

    monkeypatch.setattr(model.functions, "dense", singular)
    eq = clamped_equilibrium(model, Condition(0.0, 0.0, 1.0, 0.0, load_scale=1.0))
    assert not eq.converged and "the jacobian is singular (LinAlgError: Singular matrix)" in eq.status


def test_a_static_sweep_goes_on_after_a_singular_matrix_and_names_its_scale(root, tmp_path, monkeypatch):
    """A singular matrix at load scale 2 of 1, 2, 3 (raised in the solve, typed where numpy raised it: flexsim's
    SingularMatrix): a failure entry naming scale 2, the other scales solved, exit 3, results written."""
    import flexsim.scenario.steps.static as static_step
    from flexsim.cli import main
    from flexsim.errors import SingularMatrix

    real = static_step.clamped_equilibrium

    def solve(model, cond, **kw):
        if cond.load_scale == 2.0:
            raise SingularMatrix("the jacobian is singular (LinAlgError: Singular matrix)")
        return real(model, cond, **kw)

    monkeypatch.setattr(static_step, "clamped_equilibrium", solve)
    modal = ", ".join(f'"{k}" = {v!r}'.replace("'", '"') for k, v in MODAL.items())
    (tmp_path / "s.toml").write_text(f'''title = "singular"
aircraft = "{root / "tests" / "data" / "point_load_cantilever.toml"}"
[[step]]
kind = "static"
label = "s"
case = "CW:wing"
load_scale = [1.0, 2.0, 3.0]
overrides = {{{modal}}}
''')
    assert main(["run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"), "--quiet"]) == 3
    res = json.loads((tmp_path / "out" / "results.json").read_text())
    assert [(e["load_scale"], e["converged"]) for e in res["static"]] == [(1.0, True), (2.0, False), (3.0, True)]
    (failure,) = res["failures"]
    assert failure.startswith("s: no static equilibrium at load scale 2, 0 m/s: the jacobian is singular "
                              "(LinAlgError: Singular matrix)")


def test_a_rotation_screen_tests_one_state_as_it_tests_many():
    """RotationScreen.ok (one state, the per-step screen of a march, its gather made once) gives the answer of
    angles() (element_rotations over samples) for straight and curved beams, partial motions and state columns in
    any order, on states inside, beyond and at the bound, and non-finite ones."""
    from flexsim.structure.exact_beam import RotationScreen

    rng = np.random.default_rng(7)
    n = 6
    s = np.linspace(0.0, 3.0, n + 1)
    theta0 = rng.normal(0.0, 0.2, (n, 3))
    for motions, curved in ((("flap", "chord", "torsion"), False), (("flap", "torsion", "axial"), True),
                            (("chord",), True), (("flap", "chord", "torsion", "axial"), False)):
        beam = StrainBeam(s, motions, np.ones((n, 4)), theta0 if curved else None)
        cols = rng.permutation(40)[: beam.n]
        screen = RotationScreen("wing", beam, cols)
        X = rng.normal(0.0, 0.5, (200, 40))
        X[0] = 0.0
        X[1, cols[0]] = np.nan
        X[2, cols[0]] = np.inf
        X[3] = 0.0
        X[3, cols[0]] = MAX_ELEMENT_ROTATION  # the first motion's first element exactly at the bound
        expected = ~(screen.angles(X).max(axis=1, initial=0.0) > MAX_ELEMENT_ROTATION)
        assert [screen.ok(x) for x in X] == list(expected)
        assert expected.any() and not expected.all()
