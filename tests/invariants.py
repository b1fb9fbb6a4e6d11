"""The invariants of free motion without aerodynamics, gravity or damping, for the conservation tests of
tests/test_simulate.py (modal beams), tests/test_exact_component.py and tests/test_exact_curved.py (exact beams)
and tests/test_engine_gyroscopics.py."""

import numpy as np
from scipy.integrate import solve_ivp

from flexsim.model.kinematics import c_bi
from flexsim.simulate.functions import SimulationFunctions


def energy_and_momenta(model, states) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(T + U, inertial linear momentum, angular momentum about the inertial origin) at each state (rows):
    T and the mass matrix M from the model's kinetic-energy function, U = 1/2 q^T K q (exact for both beam
    kinds: an exact beam's strain energy is quadratic in its element rotations), momenta p = M nu."""
    lay = model.layout
    K = np.zeros((lay.groups["q"].size,) * 2)
    i = 0
    for cs in model.structures:
        K[i:i + cs.n, i:i + cs.n] = cs.K
        i += cs.n
    E, P, H = [], [], []
    for x in states:
        T, M = (np.array(a) for a in model.functions.kinetic()(x))
        nu = np.concatenate([x[lay.groups["V"]], x[lay.groups["omega"]], x[lay.groups["qd"]]])
        q = x[lay.groups["q"]]
        E.append(float(T.squeeze()) + 0.5 * q @ K @ q)
        p = M @ nu
        C = np.array(c_bi(x[lay.groups["Theta"]])).T  # body -> inertial
        R = x[lay.groups["R"]]
        P.append(C @ p[0:3])
        H.append(C @ p[3:6] + np.cross(R, C @ p[0:3]))
    return np.array(E), np.array(P), np.array(H)


def direct_rates(model, p):
    """(t, x) -> xdot of the model at rest in still air (no controls, no wind) at parameters p: its explicit
    rows and its dynamic rows E_dd nu' = rhs_d solved directly at each call, for an integrator independent of
    flexsim's marches (scipy's DOP853). The model's parametric right-hand side is evaluated compiled to machine
    code (the same expressions; the virtual machine without a C compiler) through CasADi's buffer API: a tight
    DOP853 march calls it about 10^5 times, which in the virtual machine with numpy conversions cost 50 s."""
    ev, dyn = SimulationFunctions(model).rhs(None, compile=True)
    f = ev.buffer
    u, w = np.zeros(len(model.controls)), np.zeros(model.n_wind)

    def rates(t, x):
        expl, Edd, rhs = f(x, u, w, p)
        out = expl[:, 0].copy()
        out[dyn] = np.linalg.solve(Edd, rhs[:, 0])
        return out

    return rates


def tumble_conserving(model, seed: int, q_amplitude: float, t_end: float, tol: float = 1e-6):
    """Throw the free model (V = (30, -2, 4) m/s, omega = (0.8, -0.5, 0.6) rad/s, elastic coordinates uniform in
    +-q_amplitude, rates normal with sd 0.5, seeded), integrate it with scipy's DOP853 (rtol 1e-10) for t_end
    seconds and assert that T + U and the linear and angular momenta stay constant to ``tol`` (relative); the
    solution (states as rows) is returned for further checks."""
    lay = model.layout
    rng = np.random.default_rng(seed)
    x0 = np.zeros(model.n_x)
    x0[lay.groups["V"]] = [30.0, -2.0, 4.0]
    x0[lay.groups["omega"]] = [0.8, -0.5, 0.6]
    x0[lay.groups["q"]] = q_amplitude * rng.uniform(-1, 1, lay.groups["q"].size)
    x0[lay.groups["qd"]] = 0.5 * rng.standard_normal(lay.groups["qd"].size)
    rates = direct_rates(model, np.array([0.0, 1.0, 0.0, 0.0]))
    sol = solve_ivp(rates, (0.0, t_end), x0, method="DOP853", rtol=1e-10, atol=1e-10,
                    t_eval=np.arange(0, t_end + 0.01, 0.05))
    assert sol.success
    X = sol.y.T
    E, P, H = energy_and_momenta(model, X)
    assert np.abs(E - E[0]).max() < tol * E[0]
    assert np.abs(P - P[0]).max() < tol * np.linalg.norm(P[0])
    assert np.abs(H - H[0]).max() < tol * np.linalg.norm(H[0])
    return X
