"""Each derivative of a modal model is built once and only when asked for (issue 23): the trim's Gauss-Newton
jacobian is IPOPT's own constraint jacobian (nlpsol's nlp_jac_g) at unit scales, which equals the symbolic
jacobian of the trim's equations [dyn; kin] in the unknowns z bit for bit in both of IPOPT's forms (equations,
least squares) and agrees with central differences of the equations (a second method); a linear model without the
strip winds' columns has the E, J, B_u of the full one bit for bit and builds no wind jacobian; and a trim with
a flutter family's linearization builds neither a separate trim jacobian nor the wind columns. The trainer
(tests/data/trainer.toml: 46 states, modal wings, quasi-steady strips)."""

import casadi as ca
import numpy as np
import pytest

from flexsim.equilibrium import FlightCondition
from flexsim.equilibrium.free_flight import TrimSolver
from flexsim.model.build import build_model
from flexsim.model.evaluate import DenseFunction
from flexsim.model.linearize import linear_family, linearize
from flexsim.spec import load_aircraft

RHO = 1.225


@pytest.fixture(scope="module")
def trainer(root):
    return build_model(load_aircraft(root / "tests" / "data" / "trainer.toml"), "qs")


@pytest.fixture(scope="module")
def trimmed(root):
    """A model of its own (nothing built before), a flutter family's linear model at a level trim."""
    model = build_model(load_aircraft(root / "tests" / "data" / "trainer.toml"), "qs")
    solver = TrimSolver(model, "flexible")
    family = linear_family(model, lambda V: solver.solve(FlightCondition("level", V, RHO)), "UA")
    return model, solver, family(40.0)


def _points(model, solver, k=3, seed=0):
    rng = np.random.default_rng(seed)
    for i in range(k):
        z = 0.05 * rng.normal(size=solver.n_z)
        z[model.layout.index("u")] = 35.0 + 5 * i
        par = np.concatenate([model.parameters((RHO, 1.0, 9.80665), 35.0 + 5 * i, 0.0), [35.0 + 5 * i, 0.02, 0.0]])
        yield z, par


@pytest.mark.parametrize("least_squares", [False, True])
def test_the_trim_jacobian_is_the_symbolic_one_bit_for_bit(trainer, least_squares):
    solver = TrimSolver(trainer, "flexible")
    solver._form = least_squares
    newton = solver._jacobian()
    assert list(solver._solvers) == [least_squares]  # IPOPT's problem of that form, and nothing else
    z, par, dyn, kin = solver._nlp_args
    symbolic = DenseFunction(ca.Function("reference", [z, par], [dyn, kin, ca.jacobian(ca.vertcat(dyn, kin), z)]))
    for zz, pp in _points(trainer, solver):
        for a, b in zip(newton(zz, pp), symbolic(zz, pp)):
            assert np.array_equal(np.ravel(a), np.ravel(b))


def test_the_trim_jacobian_agrees_with_central_differences(trainer):
    solver = TrimSolver(trainer, "flexible")
    zz, pp = next(_points(trainer, solver))
    J = solver._jacobian()(zz, pp)[2]
    h = 1e-6 * np.maximum(1.0, np.abs(zz))
    fd = np.empty_like(J)
    for j in range(zz.size):
        dz = np.zeros_like(zz)
        dz[j] = h[j]
        plus, minus = (np.concatenate([np.ravel(a) for a in solver._resid(zz + s * dz, pp)]) for s in (1, -1))
        fd[:, j] = (plus - minus) / (2 * h[j])
    assert np.abs(fd - J).max() <= 1e-6 * np.abs(J).max()


def test_a_linear_model_without_winds_has_the_same_matrices_and_builds_no_wind_columns(trainer):
    model = trainer  # the tests above build no wind columns
    solver = TrimSolver(model, "flexible")
    tr = solver.solve(FlightCondition("level", 40.0, RHO))
    assert tr.converged
    bare = linearize(model, tr, "UA", outputs=False, winds=False)
    assert "lin_winds" not in model.functions._built
    assert not bare.has_winds and bare.B_w.shape == (bare.n, 0) and bare.input_names == tuple(model.controls)
    full = linearize(model, tr, "UA", outputs=False)
    assert full.has_winds and full.B_w.shape == (full.n, model.n_wind)
    for a, b in ((bare.E, full.E), (bare.J, full.J), (bare.B_u, full.B_u)):
        assert np.array_equal(a, b)
    args = (tr.x * 0 + 0.01, tr.x, tr.u, np.full(model.n_wind, 0.1), tr.p)
    reference = [np.array(a) for a in model.functions.lin()(*args)]  # one function of all four, as before
    for a, b in zip(model.functions.dense("lin")(*args), reference):
        assert np.array_equal(a, b)


def test_a_trim_and_a_flutter_linearization_build_each_derivative_once(trimmed):
    model, solver, lin = trimmed
    assert lin.point.trim["converged"] and not lin.has_winds
    built = {k if isinstance(k, str) else k[0] for k in model.functions._built}
    assert {"dae", "lin_states"} <= built and any(k.startswith("trim_flexible_") for k in built)  # IPOPT's
    assert not built & {"lin", "lin_winds"} and not any(k.startswith("trim_jacobian") for k in built)
    assert set(model.functions._jacobians) == {"E", "J", "Bu"}  # dae's E is lin's
