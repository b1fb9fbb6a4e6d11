"""The unified free-flying aircraft: trim, exact jacobians, symmetry, the quasi-rigid limit."""

from dataclasses import replace

import numpy as np
import pytest
import scipy.linalg as sla

from flexsim.equilibrium import FlightCondition, trim
from flexsim.linear.symmetry import symmetric_blocks
from flexsim.model.build import build_model
from flexsim.model.linearize import equilibrium_rates, linearize
from flexsim.spec import load_aircraft
from flexsim.stability.eigen import eigen
from flexsim.stability.modes import classify


@pytest.fixture(scope="module")
def trainer(root):
    return load_aircraft(root / "tests" / "data" / "trainer.toml")


@pytest.fixture(scope="module")
def jones(trainer):
    return build_model(trainer, "jones")


@pytest.fixture(scope="module")
def qs(trainer):
    return build_model(trainer, "qs")


LEVEL = FlightCondition("level", 60.0, 1.225)


@pytest.mark.parametrize("kind", ["rigid", "flexible"])
def test_level_trim_balances_forces(qs, kind):
    tr = trim(qs, LEVEL, kind)
    assert tr.converged and tr.residual < 1e-8, tr.status
    xd = equilibrium_rates(qs, tr.x)
    L = np.array(qs.functions.loads()(xd, tr.x, tr.u, tr.w, tr.p)).ravel()
    f_aero, f_thrust, f_grav = L[0:3], L[6:9], L[12:15]
    W = np.linalg.norm(f_grav)
    V = tr.x[qs.layout.groups["V"]]
    xw = V / np.linalg.norm(V)  # drag axis
    zw = np.cross(xw, [0.0, 1.0, 0.0])  # wind z axis (down, normal to V in the plane of symmetry)
    lift, drag = -f_aero @ zw, -f_aero @ xw
    thrust_along, thrust_up = f_thrust @ xw, -f_thrust @ zw
    assert lift + thrust_up == pytest.approx(W, rel=1e-8)  # lift (plus the lifting part of thrust) = weight
    assert thrust_along == pytest.approx(drag, rel=1e-8, abs=1e-8 * W)  # thrust balances drag
    assert drag > 0 and lift > 0.95 * W


def test_turn_and_pullup_trims(qs):
    turn = trim(qs, FlightCondition("turn", 60.0, 1.225, bank=np.radians(30.0)), "flexible")
    assert turn.converged and turn.residual < 1e-8
    # level coordinated turn: Omega = g tan(phi) / V
    assert turn.unknowns["turn_rate_rad_s"] == pytest.approx(9.80665 * np.tan(np.radians(30)) / 60.0, rel=1e-3)
    pull = trim(qs, FlightCondition("pullup", 60.0, 1.225, load_factor=2.0), "flexible")
    assert pull.converged and pull.unknowns["q_rad_s"] == pytest.approx(9.80665 / 60.0, rel=1e-9)
    assert pull.deflections["wing_right"]["tip_deflection_m"] > 1.8 * trim(qs, LEVEL).deflections["wing_right"]["tip_deflection_m"]


def test_unflyable_condition_is_a_failure(qs):
    slow = trim(qs, FlightCondition("level", 20.0, 1.225), "flexible")
    assert not slow.converged and slow.residual > 1e-3 and "limit" in slow.status


def test_jacobians_match_central_differences(jones):
    tr = trim(jones, FlightCondition("turn", 60.0, 1.225, bank=np.radians(20.0)), "flexible")
    x0, u0, w0, p = tr.x, tr.u, tr.w, tr.p
    xd = equilibrium_rates(jones, x0)
    lin = linearize(jones, tr, "UA", outputs=False)

    def resid(x, u):
        E, f = jones.functions.dae()(x, u, w0, p)
        return np.array(E) @ xd - np.array(f).ravel()

    J = np.zeros_like(lin.J)
    for i in range(x0.size):
        h = 1e-6 * max(1.0, abs(x0[i]))
        e = np.zeros_like(x0)
        e[i] = h
        J[:, i] = -(resid(x0 + e, u0) - resid(x0 - e, u0)) / (2 * h)
    B = np.zeros_like(lin.B_u)
    for j in range(u0.size):
        e = np.zeros_like(u0)
        e[j] = 1e-7
        B[:, j] = -(resid(x0, u0 + e) - resid(x0, u0 - e)) / 2e-7
    assert np.linalg.norm(J - lin.J) <= 1e-6 * np.linalg.norm(lin.J)
    assert np.linalg.norm(B - lin.B_u) <= 1e-6 * np.linalg.norm(lin.B_u)


def test_symmetric_aircraft_decouples(jones):
    P = jones.description.mirror
    assert P is not None and np.allclose(P @ P, np.eye(jones.n_x))
    tr = trim(jones, LEVEL, "flexible")
    A = linearize(jones, tr, "UA").state_matrix()
    Vs, Va = symmetric_blocks(P)
    scale = np.abs(A).max()
    assert np.abs(Va.T @ A @ Vs).max() < 1e-9 * scale and np.abs(Vs.T @ A @ Va).max() < 1e-9 * scale


def _stiffened(spec, factor):
    comps = tuple(replace(c, stations=tuple(replace(st, EI_flap=st.EI_flap * factor, EI_chord=st.EI_chord * factor,
                                                        GJ=st.GJ * factor) for st in c.stations))
                  for c in spec.components)
    return replace(spec, components=comps)


def test_infinitely_stiff_aircraft_is_the_quasi_rigid_one(trainer):
    model = build_model(_stiffened(trainer, 1e4), "qs")
    tr = trim(model, LEVEL, "flexible")
    ua = eigen(linearize(model, tr, "UA"))
    qr = eigen(linearize(model, tr, "QR"))
    names_ua = [m.name for m in classify(ua)]
    names_qr = [m.name for m in classify(qr)]
    rigid = ["phugoid", "short period", "Dutch roll", "roll subsidence", "spiral"]
    assert sorted(n for n in names_qr if n in rigid) == sorted(["phugoid"] * 2 + ["short period"] * 2 +
                                                               ["Dutch roll"] * 2 + ["roll subsidence", "spiral"])
    for name in rigid:
        a = sorted(ua.values[[i for i, n in enumerate(names_ua) if n == name]], key=lambda z: z.imag)
        b = sorted(qr.values[[i for i, n in enumerate(names_qr) if n == name]], key=lambda z: z.imag)
        np.testing.assert_allclose(a, b, rtol=5e-3)
    zeros = np.abs(qr.values) < 1e-9
    assert zeros.sum() == 4 and (np.abs(ua.values) < 1e-9).sum() == 4


def test_view_state_counts(jones):
    tr = trim(jones, LEVEL, "flexible")
    n_el = jones.structure.n_q
    n_lag = jones.layout.lag.size

    def shape(view):
        return linearize(jones, tr, view).state_matrix().shape

    assert shape("QR") == (12, 12)
    assert shape("RA") == (2 * n_el + n_lag,) * 2
    assert shape("UA") == (12 + 2 * n_el + n_lag,) * 2
    n_w = jones.component_structure("wing_right").n
    n_s = next(s.n for s in jones.strips if s.component == "wing_right")
    assert shape("CW:wing_right") == (2 * n_w + 2 * n_s,) * 2


def test_steady_rates_are_the_kinematics(qs):
    """The numpy steady rates of linearization (Rdot = C_bi^T V, Thetadot = E(Theta) omega) equal the CasADi
    kinematics of the model at a random state."""
    from flexsim.model.kinematics import c_bi, euler_rates

    lay = qs.layout
    x = np.random.default_rng(1).standard_normal(qs.n_x)
    xd = equilibrium_rates(qs, x)
    np.testing.assert_allclose(xd[lay.groups["R"]], np.array(c_bi(x[lay.groups["Theta"]])).T @ x[lay.groups["V"]],
                               rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(xd[lay.groups["Theta"]],
                               np.array(euler_rates(x[lay.groups["Theta"]], x[lay.groups["omega"]])).ravel(),
                               rtol=1e-14, atol=1e-14)
    assert not np.any(np.delete(xd, np.concatenate([lay.groups["R"], lay.groups["Theta"]])))


def test_quasi_rigid_view_condenses_the_lag_states_to_the_quasi_steady_aircraft(trainer, qs, jones):
    """QR holds the lag states at their quasi-steady value (0 = J_zi x + J_zz z + B_z u): Jones' lag has
    C(0) = 1, so the QR model of the Jones aircraft, inputs and outputs included, is the quasi-steady one's."""
    a = linearize(qs, trim(qs, LEVEL, "flexible"), "QR").state_space()
    b = linearize(jones, trim(jones, LEVEL, "flexible"), "QR").state_space()
    for x, y, name in zip(a, b, "ABCD"):
        assert x.shape == y.shape, name
        np.testing.assert_allclose(y, x, rtol=1e-9, atol=1e-12 * np.abs(x).max(), err_msg=name)


@pytest.mark.parametrize("view", ["UA", "QR", "RA", "CW:wing_right", "UA:sym"])
def test_state_groups_partition_every_view(jones, view):
    """Every coordinate of a view is in exactly one group: rigid-body, elastic or lag of one component."""
    lin = linearize(jones, trim(jones, LEVEL, "flexible"), view, outputs=False)
    g = lin.state_groups()
    members = np.concatenate([g.rigid, *g.elastic.values(), *g.lag.values()])
    assert np.array_equal(np.sort(members), np.arange(lin.n))
    assert g.rigid.size == {"UA": 12, "QR": 12, "RA": 0, "CW:wing_right": 0, "UA:sym": 6}[view]
    if view == "CW:wing_right":
        assert g.elastic["wing_right"].size == 2 * jones.component_structure("wing_right").n
        assert all(v.size == 0 for c, v in g.elastic.items() if c != "wing_right")


def test_where_the_pencil_decouples_its_blocks_give_the_state_matrixs_eigenvalues_without_forming_it(jones,
                                                                                                       monkeypatch):
    """eigen.py's rule: E and J decoupled in the mirror basis (symmetric flight), the blocks E_ss^-1 J_ss and
    E_aa^-1 J_aa are solved and A = E^-1 J is never formed; their eigenvalues are A's (one eigenproblem of the whole
    matrix, an independent route) to 1e-12 of the largest, and every mode is symmetric or antisymmetric."""
    from flexsim.linear.model import LinearModel

    lin = linearize(jones, trim(jones, LEVEL, "flexible"), "UA")
    whole = np.sort_complex(sla.eigvals(lin.state_matrix()))

    def unused(self):
        raise AssertionError("the state matrix was formed")
    monkeypatch.setattr(LinearModel, "state_matrix", unused)
    e = eigen(lin)
    assert np.abs(np.sort_complex(e.values) - whole).max() <= 1e-12 * np.abs(whole).max()
    Vs, Va = symmetric_blocks(jones.description.mirror)
    full = e.full_vectors()
    s, a = np.linalg.norm(Vs.T @ full, axis=0), np.linalg.norm(Va.T @ full, axis=0)
    assert np.all(np.minimum(s, a) <= 1e-12 * np.maximum(s, a))


def test_where_the_pencil_does_not_decouple_the_whole_state_matrix_is_solved(jones, monkeypatch):
    """J given a sym-anti coupling (1e-3 of its largest entry both ways, as a sideslipping trim's): the pencil's
    blocks do not serve and A = E^-1 J does not decouple, so eigen.py forms A and solves one eigenproblem of it:
    scipy's eigenvalues of A, bit for bit."""
    from flexsim.linear.model import LinearModel

    lin = linearize(jones, trim(jones, LEVEL, "flexible"), "UA")
    T, ns = lin.mirror_blocks.basis, lin.mirror_blocks.sym.shape[1]
    D = np.zeros_like(lin.J)
    rng = np.random.default_rng(1)
    D[ns:, :ns] = rng.standard_normal((lin.n - ns, ns))
    D[:ns, ns:] = rng.standard_normal((ns, lin.n - ns))
    coupled = replace(lin, J=lin.J + 1e-3 * np.abs(lin.J).max() * np.asarray(T @ (T @ D.T).T))
    w = sla.eig(coupled.state_matrix())[0]
    formed = []
    state_matrix = LinearModel.state_matrix
    monkeypatch.setattr(LinearModel, "state_matrix", lambda self: formed.append(1) or state_matrix(self))
    e = eigen(coupled)
    assert formed == [1]
    assert np.array_equal(np.sort_complex(e.values), np.sort_complex(w))


def test_a_state_matrix_coupled_by_its_solve_alone_is_solved_by_the_pencils_blocks(jones, monkeypatch):
    """eigen.py's pencil path (fine exact beams, whose A = E^-1 J fails the 1e-9 decoupling test by the solve's
    rounding alone while E and J decouple): A given a sym-anti coupling of 3e-9 of its largest entry, E and J left
    decoupled, gives the blocks of E and J, so the decoupled model's eigenvalues (to 1e-12 of the largest) and
    modes that are each symmetric or antisymmetric, where the coupled A would mix them."""
    from flexsim.linear.model import LinearModel
    from flexsim.stability import eigen as eigen_module

    lin = linearize(jones, trim(jones, LEVEL, "flexible"), "UA")
    clean = eigen(lin)
    T, ns = lin.mirror_blocks.basis, lin.mirror_blocks.sym.shape[1]
    A = lin.state_matrix()
    D = np.zeros_like(A)
    rng = np.random.default_rng(0)
    D[ns:, :ns] = rng.standard_normal((A.shape[0] - ns, ns))
    D[:ns, ns:] = rng.standard_normal((ns, A.shape[0] - ns))
    coupled = A + 3e-9 * np.abs(A).max() * np.asarray(T @ (T @ D.T).T)  # T D T^T
    assert not eigen_module._decoupled(eigen_module._projected(T, coupled), ns)
    monkeypatch.setattr(LinearModel, "state_matrix", lambda self: coupled)
    e = eigen(lin)
    scale = np.abs(clean.values).max()
    assert np.abs(np.sort_complex(e.values) - np.sort_complex(clean.values)).max() <= 1e-12 * scale
    Vs, Va = symmetric_blocks(jones.description.mirror)
    full = e.full_vectors()
    s, a = np.linalg.norm(Vs.T @ full, axis=0), np.linalg.norm(Va.T @ full, axis=0)
    assert np.all(np.minimum(s, a) <= 1e-12 * np.maximum(s, a))
