"""The mass matrix of a model with exact beams assembled from its mass points' velocity maps (model/mass_matrix.py)
is the Hessian of its kinetic energy, and the deformed points' jacobians from the same maps are those of their
positions: each checked against the second method (CasADi's symbolic Hessian of the whole T, its jacobian of the
positions) at a bent, moving state, and T = 1/2 nu^T M nu (T is quadratic in the velocities nu). Models: the
curved, extensible cantilever (tests/data/curved_cantilever.toml: initial curvature, elongations, points inside
elements), the split cantilever (an exact beam riding on another: its maps from its velocities at unit rates) and
the flying wing with 4 elements per wing (a rigid body and two exact wings). kinetic() of a model with exact
beams is the assembled M."""

import casadi as ca
import numpy as np
import pytest

import flexsim

CASES = {
    "curved": ("tests/data/curved_cantilever.toml", {}),
    "split": ("tests/data/exact_split_cantilever.toml", {}),
    "flying_wing": ("aircraft/flying_wing.toml", {f"component.{w}.{k}": v for w in ("wing_right", "wing_left")
                                                  for k, v in (("beam", "exact"), ("n_elements", 4))}),
}


@pytest.fixture(scope="module", params=sorted(CASES))
def bent(request, root):
    path, over = CASES[request.param]
    model = flexsim.build_model(flexsim.load_aircraft(root / path, over), "QS")
    rng = np.random.default_rng(7)
    x = 0.05 * rng.standard_normal(model.n_x)  # bent and moving: every coordinate, rate and body velocity
    return request.param, model, x


def test_mass_matrix_is_the_hessian_of_the_kinetic_energy(bent):
    name, model, x = bent
    s = model.functions.symbols()
    assert s.mass_points is not None
    if name == "split":
        assert any(c is None for c in s.mass_points.chains) and any(c is not None for c in s.mass_points.chains)
    T, M = (np.array(a) for a in model.functions.kinetic_assembled()(x))
    T_ref, M_ref = (np.array(a) for a in ca.Function("k", [s.x], [s.kinetic_energy, ca.hessian(
        s.kinetic_energy, s.velocities)[0]])(x))
    assert T.item() == T_ref.item()
    assert np.array_equal(M, M.T)
    assert np.abs(M - M_ref).max() <= 2e-15 * np.abs(M_ref).max()
    M0, M0_ref = (np.array(f(np.zeros_like(x))[1]) for f in (model.functions.kinetic_assembled(), ca.Function(
        "k", [s.x], [s.kinetic_energy, ca.hessian(s.kinetic_energy, s.velocities)[0]])))
    assert np.array_equal(M0[:6, :6], M0_ref[:6, :6])  # the mass and its moments (a trim's scale): bit for bit
    nu = x[model.layout.velocities]
    assert 0.5 * nu @ M @ nu == pytest.approx(T.item(), rel=1e-13)
    assert np.abs(M_ref[np.abs(M) == 0.0]).max(initial=0.0) == 0.0  # no entry of the Hessian left out


def test_deformed_point_jacobians_are_those_of_the_positions(bent):
    name, model, x = bent
    fn = model.functions
    exact = [cs for cs in model.structures if cs.n and not cs.part.linear_kinematics]
    points = tuple((cs.component.name, float(s), d) for cs in exact for s in np.linspace(0.0, cs.component.length, 7)
                   for d in ((0.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)))
    f = fn.section_point_jacobians(points)
    assert f.is_a("MXFunction") == (name != "split")  # the split cantilever's child rides on its parent
    r, J = (np.array(a) for a in f(x))
    r_expr = fn._section_points(points)
    q = model.layout.groups["q"]
    r_ref, J_ref = (np.array(a) for a in ca.Function("p", [fn.symbols().x], [r_expr, ca.jacobian(
        ca.vec(r_expr), fn.symbols().x)[:, q.tolist()]])(x))
    assert np.array_equal(r, r_ref)
    assert np.abs(J - J_ref).max() <= 2e-15 * np.abs(J_ref).max()


def test_kinetic_of_a_model_with_exact_beams_is_the_assembled_matrix(bent):
    _, model, _ = bent
    assert model.functions.kinetic() is model.functions.kinetic_assembled()
