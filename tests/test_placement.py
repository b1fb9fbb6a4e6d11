"""Points whose place is a model parameter (flexsim/model/placement.py): the placed model of an aircraft, built once
for the aircraft less the places of its engines, masses and centre of mass, is the model built for that aircraft.

Checked against the independent route, build_model of each aircraft itself (the places as numbers in the closed-form
mass integrals and the point map): residual, the descriptor pair (E, f), the exact jacobians (E, J, Bu, Bw), the
aerodynamic coupling, loads, outputs and the kinetic energy with its mass matrix agree to 1e-12 of their largest
entry at random states, inputs and winds, and the numbers (structure, mirror operator, lowest clamped frequency)
are the aircraft's own. The aircraft is the flying wing of scenarios/flying_wing_engines.toml made small (4 shapes a
wing, quasi-steady strips: the check is of the placement, not of the wing), its engines moved along the wings and
off the elastic axis, the centre mass moved as the engine map moves it."""

import numpy as np
import pytest

from flexsim.context import RunContext
from flexsim.model.build import build_model, placed_model
from flexsim.model.options import AeroOptions
from flexsim.model.placement import Placement, placement_between, placement_families
from flexsim.spec.load import load_aircraft

L = 10.09536  # m, the wing beam (aircraft/flying_wing.toml)
SMALL = {f"component.{w}.{k}": v for w in ("wing_right", "wing_left")
         for k, v in (("n_strips", 4), ("n_flap", 2), ("n_chord", 1), ("n_torsion", 1))}
ENGINES = ("engine_inner_right", "engine_inner_left", "engine_outer_right", "engine_outer_left")


def aircraft(root, eta_in, eta_out, offset_z=0.0, **more):
    ov = {**SMALL, "rigid.cg.x": -0.149349 + 0.0314986 * ((eta_in + eta_out) * L - 5.04768), **more}
    for name in ENGINES:
        ov[f"engine.{name}.s"] = (eta_in if "inner" in name else eta_out) * L
        ov[f"engine.{name}.offset"] = [0.1, 0.0, offset_z]
    return load_aircraft(root / "aircraft" / "flying_wing.toml", ov)


@pytest.fixture(scope="module")
def specs(root):
    return [aircraft(root, 0.0, 0.5), aircraft(root, 0.6, 0.9, 0.05), aircraft(root, 0.3, 0.7, -0.04)]


@pytest.fixture(scope="module")
def family(specs):
    placement = placement_between(specs)
    return build_model(placement.neutral(specs[0]), "QS", placement=placement)


def _close(a, b, what):
    a, b = np.atleast_1d(np.array(a, float)), np.atleast_1d(np.array(b, float))
    assert a.shape == b.shape, what
    assert np.abs(a - b).max() <= 1e-12 * max(np.abs(a).max(), 1e-300), what


def test_placement_is_what_differs(specs, root):
    p = placement_between(specs)
    assert p == Placement(masses=(0, 1, 2, 3), engines=(0, 1, 2, 3), rigid=True)  # engines' masses, thrust points
    assert placement_between(specs[:1]) is None  # one aircraft: nothing to place
    assert placement_between([specs[0], specs[0]]) is None  # nothing moves
    stiffer = aircraft(root, 0.3, 0.7, -0.04, **{"component.wing_right.station.1.GJ": 2e5})
    assert placement_between([specs[0], stiffer]) is None  # differs beyond the places
    damped = [aircraft(root, e, 0.5, **{"component.wing_right.damping_ratio": 0.01}) for e in (0.0, 0.3)]
    assert placement_between(damped) is None  # the damping depends on the clamped frequencies, so on the masses


def test_families_of_a_study_that_also_moves_a_wing(specs, root):
    """A study that moves the wings' root as well as the engines (steele_fsw's store study: the wing position
    and the stores' places): the points at one wing position are a family of their own, sharing one placed model;
    a point alone at its wing position keeps its own model; one family is the whole study's placement."""
    assert placement_families(specs) == [placement_between(specs)] * 3
    aft = {f"component.{w}.root.x": -0.2 for w in ("wing_right", "wing_left")}
    moved = [aircraft(root, 0.3, 0.7, -0.04, **aft), aircraft(root, 0.0, 0.9, 0.02, **aft)]
    families = placement_families(specs + moved + [aircraft(root, 0.6, 0.5, **{"component.wing_right.root.x": -0.3})])
    assert families[:3] == [placement_between(specs)] * 3
    assert families[3] == families[4] == placement_between(moved) and placement_between(specs + moved) is None
    assert families[5] is None
    assert placement_families(specs[:1]) == [None] and placement_families([specs[0], None]) == [None, None]


@pytest.mark.parametrize("k, jacobians", [(1, False), (2, True)])
def test_placed_model_is_the_model_built_for_its_aircraft(family, specs, k, jacobians):
    """At two aircraft; the jacobians (seconds to build: lin, coupling) at the one with its engines off the axis."""
    spec = specs[k]
    placed, ref = placed_model(family, spec), build_model(spec, "QS")
    assert placed.symbols is family.symbols and placed.n_x == ref.n_x
    assert placed.n_p == ref.n_p + placed.placement_values.size
    rng = np.random.default_rng(k)
    x = 0.05 * rng.normal(size=ref.n_x)
    x[ref.layout.index("u")] += 40.0
    xd = 0.05 * rng.normal(size=ref.n_x)
    u = 0.1 * rng.normal(size=len(ref.controls))
    w = 0.5 * rng.normal(size=ref.n_wind)
    pr, pp = ref.parameters([1.1, 1.0, 9.80665]), placed.parameters([1.1, 1.0, 9.80665])
    for name in ("residual", "outputs", "loads") + (("coupling", "lin") if jacobians else ()):
        a, b = ref.functions.dense(name)(xd, x, u, w, pr), placed.functions.dense(name)(xd, x, u, w, pp)
        for i, (ai, bi) in enumerate(zip(a, b)):
            _close(ai, bi, f"{name}[{i}]")
    for i, (ai, bi) in enumerate(zip(ref.functions.dense("dae")(x, u, w, pr), placed.functions.dense("dae")(x, u, w, pp))):
        _close(ai, bi, f"dae[{i}]")
    for i, (ai, bi) in enumerate(zip(ref.functions.dense("kinetic")(x), placed.functions.dense("kinetic")(x))):
        _close(ai, bi, f"kinetic[{i}]")
    assert np.array_equal(ref.description.mirror, placed.description.mirror)
    assert ref.description.lowest_frequency == placed.description.lowest_frequency
    for a, b in zip(ref.structures, placed.structures):
        assert np.array_equal(a.M, b.M) and np.array_equal(a.K, b.K)


def test_run_context_builds_one_model_per_placement(specs):
    run = RunContext()
    placement = placement_between(specs)
    opts = AeroOptions("qs")
    models = [run.model(spec, opts, placement) for spec in specs]
    assert len(run._models) == 1  # the family: one build for the three aircraft
    assert len({id(m.symbols) for m in models}) == 1
    assert models[0].functions.residual() is models[2].functions.residual()  # one set of functions
    assert not np.array_equal(models[0].placement_values, models[1].placement_values)
    assert run.model(specs[1], opts, placement) is models[1]
    assert run.model(specs[1], opts).placement is None  # without a placement: the model of the aircraft itself
