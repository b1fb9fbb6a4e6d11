"""IPOPT's least-squares form of the trim (equilibrium/free_flight.py): the form a symmetric aircraft without
lateral controls takes (its lateral equations hold by symmetry, so the equations outnumber the unknowns; the flying
wing, the HALE aircraft, Steele's canard fighter), solved with the Gauss-Newton Hessian of the Lagrangian. The
trainer (tests/data/trainer.toml) with its ailerons and rudder taken off is such an aircraft: its trim converges in
IPOPT itself, in a few iterations (the limited-memory Hessian this replaced ran out of its 200 iterations on every
flying-wing model's first trim), and is the trim of the whole trainer, whose square equations form (IPOPT's other
form) trims it with the ailerons and rudder at zero: a second method."""

from dataclasses import replace

import numpy as np
import pytest

from flexsim.equilibrium import FlightCondition
from flexsim.equilibrium.free_flight import TrimSolver
from flexsim.model.build import build_model
from flexsim.spec import load_aircraft

LATERAL = ("aileron", "rudder")
SPEEDS = (30.0, 45.0)


@pytest.fixture(scope="module")
def trims(root):
    spec = load_aircraft(root / "tests" / "data" / "trainer.toml")
    bare = replace(spec, components=tuple(replace(c, controls=tuple(cs for cs in c.controls if cs.input not in LATERAL))
                                          for c in spec.components))
    out = {}
    for name, s in (("whole", spec), ("no lateral controls", bare)):
        solver = TrimSolver(build_model(s, "qs"), "flexible")
        out[name] = (solver, [solver.solve(FlightCondition("level", V, 1.225)) for V in SPEEDS])
    return out


def test_the_aircraft_without_lateral_controls_takes_the_least_squares_form(trims):
    solver, _ = trims["no lateral controls"]
    assert list(solver._solvers) == [True]  # the least-squares form, and only it
    whole, _ = trims["whole"]
    assert list(whole._solvers) == [False]


def test_ipopt_converges_by_itself_in_a_few_iterations(trims):
    _, trs = trims["no lateral controls"]
    for tr in trs:
        assert tr.converged and tr.status == "Solve_Succeeded" and tr.iterations <= 20, tr
        assert tr.residual <= 1e-8


def test_it_is_the_trim_of_the_whole_aircraft_with_its_lateral_controls_at_zero(trims):
    _, bare = trims["no lateral controls"]
    _, whole = trims["whole"]
    names = whole[0].unknowns.keys()
    for a, b in zip(bare, whole):
        assert b.converged
        for lateral in LATERAL:
            assert abs(b.unknowns[f"{lateral}_deg"]) < 1e-6
        for key in ("alpha_deg", "theta_deg", "elevator_deg", "throttle"):
            assert key in names
            assert a.unknowns[key] == pytest.approx(b.unknowns[key], rel=1e-7, abs=1e-9)
        np.testing.assert_allclose(a.x, b.x, rtol=0, atol=1e-7 * np.abs(b.x).max())
