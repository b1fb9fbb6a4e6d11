"""IPOPT's least-squares form of the trim (equilibrium/free_flight.py): the form a symmetric aircraft without
lateral controls takes (its lateral equations hold by symmetry, so the equations outnumber the unknowns; the flying
wing, the HALE aircraft, Steele's canard fighter), solved with the Gauss-Newton Hessian of the Lagrangian. The
trainer (tests/data/trainer.toml) with its ailerons and rudder taken off is such an aircraft: its trim converges in
IPOPT itself, in a few iterations (the limited-memory Hessian this replaced ran out of its 200 iterations on every
flying-wing model's first trim), and is the trim of the whole trainer, whose square equations form (IPOPT's other
form) trims it with the ailerons and rudder at zero: a second method.

Where the Gauss-Newton Hessian fails (Peters inflow with N >= 4 states: its steps run off along the jacobian's weak
directions), TrimSolver falls back to the limited-memory Hessian, then to a Newton continuation in speed from a
trim at a higher speed: the trim it finds is the same trim (Peters' steady inflow gives the quasi-steady lift), and
a condition with no trim (the elevator at its limit) is still reported as a failure, saying what was tried."""

from dataclasses import replace

import numpy as np
import pytest

from flexsim.equilibrium import FlightCondition
from flexsim.equilibrium.free_flight import TrimSolver
from flexsim.model.build import build_model
from flexsim.spec import load_aircraft

LATERAL = ("aileron", "rudder")
LEVEL = 1.225  # sea-level density
SPEEDS = (30.0, 45.0)


def without_lateral_controls(spec):
    return replace(spec, components=tuple(replace(c, controls=tuple(cs for cs in c.controls if cs.input not in LATERAL))
                                          for c in spec.components))


@pytest.fixture(scope="module")
def trims(root):
    spec = load_aircraft(root / "tests" / "data" / "trainer.toml")
    bare = without_lateral_controls(spec)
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


def test_where_the_gauss_newton_hessian_fails_the_fallback_finds_the_same_trim(trims, root):
    """The trainer without lateral controls with Peters inflow (N = 4; 158 states): IPOPT with the Gauss-Newton
    Hessian ends out of iterations far off (residual ~4), the limited-memory Hessian trims it (about 4 s of CPU,
    most of it the failing first attempt's 600 iterations); the trim is the whole quasi-steady trainer's (its
    square equations form: a second method) to the same tolerances as above (measured 1.4e-8)."""
    spec = without_lateral_controls(load_aircraft(root / "tests" / "data" / "trainer.toml"))
    solver = TrimSolver(build_model(spec, "peters", n_peters=4), "flexible")
    tr = solver.solve(FlightCondition("level", SPEEDS[0], LEVEL))
    assert tr.converged and tr.residual <= 1e-8, tr
    assert "limited-memory Hessian" in tr.status and "with the Gauss-Newton Hessian returned" in tr.status, tr.status
    _, whole = trims["whole"]
    for key in ("alpha_deg", "theta_deg", "elevator_deg", "throttle"):
        assert tr.unknowns[key] == pytest.approx(whole[0].unknowns[key], rel=1e-7, abs=1e-9)


def test_the_continuation_in_speed_reaches_the_trim_ipopt_finds(trims):
    """The fallback's last step, Newton along the speeds (45 -> 30 m/s), lands on IPOPT's own 30 m/s trim."""
    solver, (at30, at45) = trims["no lateral controls"]
    z, J = solver._continued_in_speed(at45, at30.condition, 1e-8, False)
    assert solver.reached_speed == SPEEDS[0]
    lb, ub, par = solver.bounds(at30.condition)
    assert solver._residual(z, par, solver.scales(at30.condition), solver.kinematic_scales(at30.condition)) <= 1e-8
    np.testing.assert_allclose(z, at30.z, rtol=0, atol=1e-8 * np.abs(at30.z).max())
    assert J.shape == (solver.n_dyn + solver.kin_n, solver.n_z)


def test_a_condition_without_a_trim_is_still_a_failure_that_says_what_was_tried(trims, monkeypatch):
    """22 m/s needs the elevator at -35 deg (its limit 25): IPOPT solves the least-squares problem to a minimum with
    the equations unbalanced, the elevator at its limit (a local minimum of |e|: no fallback), and the failure names
    the limit; made to run the fallbacks anyway, they find no trim either (by either Hessian, nor from 33 or 44
    m/s), the failure says so and the diagnosis is the same."""
    solver, _ = trims["no lateral controls"]
    cond = FlightCondition("level", 22.0, LEVEL)
    plain = solver.solve(cond)
    monkeypatch.setattr(solver, "_may_fall_back", lambda *args: True)
    tried = solver.solve(cond)
    for tr in (plain, tried):
        assert not tr.converged and tr.residual > 1e-8 and tr.z is None
        assert tr.cause is not None and tr.cause.kind == "limit", tr.cause
        (need,) = tr.cause.limits
        assert need.name == "elevator" and need.limit == pytest.approx(25.0) and abs(need.needed) > need.limit
    assert "returned Solve_Succeeded with the equations unbalanced" in plain.status, plain.status
    assert "limited-memory" not in plain.status
    for attempt in ("with the Gauss-Newton Hessian", "with the limited-memory Hessian",
                    "continuation in speed from the trim at 33 m/s", "from the trim at 44 m/s"):
        assert attempt in tried.status, tried.status


def test_the_chord_steps_factored_once_are_the_least_squares_steps():
    """free_flight._LeastSquares (the exact-beam trims' chord steps, one factorization for every step): on a random
    overdetermined system of full rank, a square one and a rank-deficient one, the x scipy's lstsq (gelsy) gives,
    to 1e-12 of its size (the same problem: only the rounding differs)."""
    from scipy.linalg import lstsq

    from flexsim.equilibrium.free_flight import _LeastSquares

    rng = np.random.default_rng(7)
    tall, square = rng.standard_normal((40, 37)), rng.standard_normal((30, 30))
    deficient = tall.copy()
    deficient[:, 5] = deficient[:, 3] + deficient[:, 4]  # rank 36
    for A in (tall, square, deficient):
        step = _LeastSquares(A)
        for _ in range(2):
            b = rng.standard_normal(A.shape[0])
            ref = lstsq(A, b, lapack_driver="gelsy")[0]
            assert np.abs(step(b) - ref).max() <= 1e-12 * np.abs(ref).max()
