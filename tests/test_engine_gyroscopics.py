"""The gyroscopic moment of an engine's rotor (``rotor_angular_momentum`` h on an ``[[engine]]``): a rotor spinning
at constant speed has the angular momentum h_b = h * (thrust direction), fixed in its mount's section, and exerts
M = -Omega x h_b on it (Euler's equation, dH/dt = Omega x H for H fixed in the section; Omega the section's
inertial angular velocity). Checked against closed forms independent of flexsim: the moment itself on the body,
on a modal and on an exact section (with the section's elastic angular velocity, the exact one by finite
differences of the section frame); the torque-free gyrostat's nutation at h / I exactly; free motion of a flexible
aircraft with a rotor on an exact wing conserving the energy (the moment does no work) and the angular momentum of
structure plus rotor; h = 0 gives the model without the key."""

import tomllib
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from flexsim.errors import SpecError
from flexsim.model.build import build_model
from flexsim.model.kinematics import c_bi
from flexsim.structure.points import PointMap
from flexsim.spec import aircraft_from_dict, load_aircraft
from flexsim.spec.types import Engine
from flexsim.structure.aircraft import build_aircraft_structure
from invariants import direct_rates, energy_and_momenta

P_VACUUM = np.array([0.0, 1.0, 0.0, 0.0])  # (rho, _, g)-style parameters of the conservation tests: no air, no gravity


def _engine(h, component=None, s=0.0, axis=(1.0, 0.0, 0.0), follows=True):
    a = np.asarray(axis, float)
    return Engine("rotor", 1000.0, component, s, np.zeros(3), a / np.linalg.norm(a), follows, h)


def _loads(model, x, throttle=0.0):
    """[F_aero, M_aero, F_thrust, M_thrust, F_gravity, M_gravity] at x (xdot = 0)."""
    u = np.zeros(len(model.controls))
    if "throttle" in model.controls:
        u[model.controls.index("throttle")] = throttle
    return np.array(model.functions.loads()(np.zeros(model.n_x), x, u, np.zeros(model.n_wind), P_VACUUM)).ravel()


def _rigid_spec(root, engines, I=(200.0, 800.0, 800.0)):
    """The stick aircraft's rigid body alone (its fuselage kept as a component without shapes, mass or strips):
    the body's inertia is the [rigid] table's, axisymmetric about x by default."""
    spec = load_aircraft(root / "tests" / "data" / "stick_aircraft.toml")
    c = spec.components[0]
    c = replace(c, n_flap=0, n_chord=0, n_torsion=0, n_strips=0,
                stations=tuple(replace(st, m=0.0, I_theta=0.0) for st in c.stations))
    rigid = replace(spec.rigid, inertia=np.diag(I), cg=np.zeros(3))
    return replace(spec, components=(c,), rigid=rigid, masses=(), engines=tuple(engines))


def test_moment_on_the_body_is_minus_omega_cross_h(root):
    """Engine on the rigid body, h along +x: a yaw rate r gives M = -(0, 0, r) x (h, 0, 0) = (0, -r h, 0), a
    pitching moment; a general rate -omega x h; thrust adds no moment on the axis; nothing else changes."""
    h = 5.829
    model = build_model(_rigid_spec(root, [_engine(h)]), "qs")
    lay = model.layout
    x = np.zeros(model.n_x)
    x[lay.groups["omega"]] = [0.0, 0.0, 0.3]
    L = _loads(model, x, throttle=0.5)
    assert L[9:12] == pytest.approx([0.0, -0.3 * h, 0.0], abs=1e-14)
    assert L[6:9] == pytest.approx([500.0, 0.0, 0.0], abs=1e-12)  # the thrust, on the axis through O
    w = np.array([0.7, -0.4, 0.25])
    x[lay.groups["omega"]] = w
    axis = np.array([1.0, 0.5, -0.2]) / np.linalg.norm([1.0, 0.5, -0.2])
    model2 = build_model(_rigid_spec(root, [_engine(-2.0, axis=axis)]), "qs")
    assert _loads(model2, x)[9:12] == pytest.approx(-np.cross(w, -2.0 * axis), abs=1e-14)


def test_torque_free_gyrostat_nutates_at_h_over_I(root):
    """A body axisymmetric about x (I_yy = I_zz = I) carrying a rotor h along x, not spinning itself (p = 0),
    torque-free: Euler's equations I q' = -h r, I r' = h q, p' = 0 (exact, any amplitude), so (q, r) turns at
    h / I: q = q0 cos(ht/I) - r0 sin(ht/I), r = r0 cos(ht/I) + q0 sin(ht/I). Integrated by scipy's DOP853 on the
    model's equations."""
    h, I = 400.0, 800.0
    model = build_model(_rigid_spec(root, [_engine(h)]), "qs")
    lay = model.layout
    rates = direct_rates(model, P_VACUUM)

    x0 = np.zeros(model.n_x)
    q0, r0 = 0.3, -0.2
    x0[lay.groups["omega"]] = [0.0, q0, r0]
    t = np.linspace(0.0, 4 * 2 * np.pi * I / h, 81)  # four nutation periods (50 s)
    sol = solve_ivp(rates, (0, t[-1]), x0, method="DOP853", rtol=1e-11, atol=1e-12, t_eval=t)
    assert sol.success
    w = sol.y[lay.groups["omega"]]
    c, s = np.cos(h * t / I), np.sin(h * t / I)
    assert np.abs(w[0]).max() < 1e-10
    assert np.abs(w[1] - (q0 * c - r0 * s)).max() < 1e-8
    assert np.abs(w[2] - (r0 * c + q0 * s)).max() < 1e-8
    # without the rotor the rates stay put (the check is not trivially met)
    assert np.ptp(w[1]) > 0.5


def test_moment_on_a_modal_section_includes_its_elastic_rotation(root):
    """Engine on the stick aircraft's (modal) right wing: M_thrust = -(omega + R qd) x (h + (R q) x h) with the
    section's shape maps R of the structure (small rotations: the axis turned by R q, Meirovitch & Tuzcu 2004),
    plus r x F of the thrust; with follows_structure = false the axis stays put and Omega = omega."""
    spec = load_aircraft(root / "tests" / "data" / "stick_aircraft.toml")
    h, s = 30.0, 3.0
    st = build_aircraft_structure(spec)
    pts = st.points("wing_right", [s], np.zeros((1, 3)))
    Bq, Rq, a = pts.B[0], pts.R[0], pts.a[0]
    rng = np.random.default_rng(5)
    for follows in (True, False):
        model = build_model(replace(spec, engines=(_engine(h, "wing_right", s, follows=follows),)), "qs")
        lay = model.layout
        x = np.zeros(model.n_x)
        w = np.array([0.3, -0.2, 0.5])
        x[lay.groups["omega"]] = w
        q, qd = 0.05 * rng.standard_normal(st.n_q), rng.standard_normal(st.n_q)
        x[lay.groups["q"]], x[lay.groups["qd"]] = q, qd
        e = np.array([1.0, 0.0, 0.0])
        if follows:
            hb, Om = h * (e + np.cross(Rq @ q, e)), w + Rq @ qd
        else:
            hb, Om = h * e, w
        T = 0.4 * 1000.0 * (e + np.cross(Rq @ q, e) if follows else e)
        L = _loads(model, x, throttle=0.4)
        assert L[6:9] == pytest.approx(T, abs=1e-10)
        assert L[9:12] == pytest.approx(-np.cross(Om, hb) + np.cross(a + Bq @ q, T), rel=1e-12, abs=1e-10)


def _exact_free(root, h, s=10.0):
    spec = load_aircraft(root / "tests" / "data" / "exact_free.toml")
    return replace(spec, engines=(_engine(h, "wing_right", s, axis=(1.0, 0.2, -0.1)),))


def _section_frame(spec, name, s):
    """q -> the exact section's rotation Lambda_b (body axes), from the beam's kinematics (structure/exact_beam.py)."""
    st = build_aircraft_structure(spec)
    q = ca.SX.sym("q", st.n_q)
    pm = PointMap(st, q, ca.SX.sym("qd", st.n_q))
    Lam, _ = st.part(name).section(pm, name, s)  # component frame (at() gives placeholders)
    C = ca.DM(st.component(name).frame)
    return ca.Function("L", [q], [ca.mtimes(ca.mtimes(C, Lam), C.T)]), st


@pytest.fixture(scope="module")
def rotor_on_exact_wing(root):
    """(h, model, section frame function, structure): tests/data/exact_free.toml with a rotor of h = 50 kg m^2/s
    at s = 10 m on the exact right wing (two tests; read, not changed)."""
    h, s = 50.0, 10.0
    spec = _exact_free(root, h, s)
    return (h, build_model(spec, "qs"), *_section_frame(spec, "wing_right", s))


def test_moment_on_an_exact_section_includes_its_elastic_angular_velocity(rotor_on_exact_wing):
    """Engine on an exact wing (3 elements): M_thrust = -(omega + omega_el) x Lambda_b h, with omega_el from
    central differences of the section frame, [omega_el x] = Lambda_b' Lambda_b^T."""
    h, model, Lf, st = rotor_on_exact_wing
    lay = model.layout
    rng = np.random.default_rng(7)
    x = np.zeros(model.n_x)
    w = np.array([0.3, -0.2, 0.5])
    q, qd = 0.3 * rng.uniform(-1, 1, st.n_q), rng.standard_normal(st.n_q)
    x[lay.groups["omega"]], x[lay.groups["q"]], x[lay.groups["qd"]] = w, q, qd
    Lam = np.array(Lf(q))
    dt = 1e-5
    S = (np.array(Lf(q + dt * qd)) - np.array(Lf(q - dt * qd))) / (2 * dt) @ Lam.T
    om_el = np.array([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]]) / 2
    assert np.linalg.norm(om_el) > 0.1  # the section really turns
    e = np.array([1.0, 0.2, -0.1]) / np.linalg.norm([1.0, 0.2, -0.1])
    assert _loads(model, x)[9:12] == pytest.approx(-np.cross(w + om_el, h * Lam @ e), rel=1e-8, abs=1e-8)


def test_free_motion_with_a_rotor_on_an_exact_wing_conserves_energy_and_angular_momentum(rotor_on_exact_wing):
    """No air, gravity or damping, a rotor of h = 50 kg m^2/s on the exact right wing: T + U and the inertial
    linear momentum are constant (the gyroscopic moment does no work and is internal), and so is the angular
    momentum of the structure plus the rotor's C_ib Lambda_b h, over 5 s of tumbling (DOP853, rtol 1e-10). The
    rotor's part changes by far more than the tolerance (it is needed to conserve the sum)."""
    h, model, Lf, _ = rotor_on_exact_wing
    lay = model.layout
    rng = np.random.default_rng(3)
    x0 = np.zeros(model.n_x)
    x0[lay.groups["V"]] = [30.0, -2.0, 4.0]
    x0[lay.groups["omega"]] = [0.8, -0.5, 0.6]
    x0[lay.groups["q"]] = 0.3 * rng.uniform(-1, 1, lay.groups["q"].size)
    x0[lay.groups["qd"]] = 0.5 * rng.standard_normal(lay.groups["qd"].size)
    rates = direct_rates(model, P_VACUUM)

    sol = solve_ivp(rates, (0.0, 5.0), x0, method="DOP853", rtol=1e-10, atol=1e-10, t_eval=np.arange(0, 5.01, 0.05))
    assert sol.success
    X = sol.y.T
    E, P, H = energy_and_momenta(model, X)
    e = np.array([1.0, 0.2, -0.1]) / np.linalg.norm([1.0, 0.2, -0.1])
    Hr = np.array([np.array(c_bi(x[lay.groups["Theta"]])).T @ np.array(Lf(x[lay.groups["q"]])) @ (h * e) for x in X])
    Ht = H + Hr
    assert np.abs(E - E[0]).max() < 1e-6 * E[0]
    assert np.abs(P - P[0]).max() < 1e-6 * np.linalg.norm(P[0])
    assert np.abs(Ht - Ht[0]).max() < 1e-6 * np.linalg.norm(Ht[0])
    assert np.abs(Hr - Hr[0]).max() > 0.5 * h  # the rotor's momentum turns: the structure's alone is not constant
    assert np.ptp(X[:, lay.index("phi")]) > 1.0


def test_zero_angular_momentum_is_the_model_without_the_key(root):
    """h = 0 (the default) builds the same residual as an engine without the key: equal at a random point."""
    spec = load_aircraft(root / "tests" / "data" / "stick_aircraft.toml")
    base = Engine("rotor", 1000.0, "wing_right", 3.0)
    assert base.rotor_angular_momentum == 0.0
    m0 = build_model(replace(spec, engines=(base,)), "qs")
    m1 = build_model(replace(spec, engines=(_engine(0.0, "wing_right", 3.0),)), "qs")
    rng = np.random.default_rng(1)
    x = rng.standard_normal(m0.n_x)
    args = [x, np.array([0.6]), np.zeros(m0.n_wind), np.array([1.0, 1.0, 9.81, 1.0])]
    (E0, f0), (E1, f1) = ([np.array(a) for a in m.functions.dae()(*args)] for m in (m0, m1))
    assert np.array_equal(E0, E1) and np.array_equal(f0, f1)
    assert np.array_equal(_loads(m0, x, 0.6), _loads(m1, x, 0.6))


def test_the_key_is_read_and_validated(root):
    """``rotor_angular_momentum`` on an [[engine]] (kg m^2/s, default 0): read into Engine, and a value that is
    not a finite number is a spec error."""
    data = tomllib.loads((root / "tests" / "data" / "trainer.toml").read_text())
    assert aircraft_from_dict(data, "x").engines[0].rotor_angular_momentum == 0.0
    data["engine"][0]["rotor_angular_momentum"] = -5.829
    assert aircraft_from_dict(data, "x").engines[0].rotor_angular_momentum == -5.829
    for bad in (float("inf"), float("nan"), "5.8", 1e7):
        data["engine"][0]["rotor_angular_momentum"] = bad
        with pytest.raises(SpecError, match="rotor_angular_momentum"):
            aircraft_from_dict(data, "x")


def test_counter_rotating_twins_keep_the_mirror_symmetry_co_rotating_ones_break_it(root):
    """h is a pseudo-vector: the mirror image of a rotor h along x on the right wing spins the other way on the
    left wing. Such a pair keeps the mirror operator (symmetric views stay valid); a co-rotating pair couples
    pitch and yaw (-q e_y x h e_x = q h e_z), so the aircraft is not mirror-symmetric (no operator)."""
    spec = load_aircraft(root / "tests" / "data" / "stick_aircraft.toml")

    def mirror(h_right, h_left):  # the model's mirror operator (its description's: symmetry.mirror_operator)
        engines = (replace(_engine(h_right, "wing_right", 3.0), name="right"),
                   replace(_engine(h_left, "wing_left", 3.0), name="left"))
        return build_model(replace(spec, engines=engines), "qs").description.mirror

    assert mirror(0.0, 0.0) is not None
    assert mirror(5.0, -5.0) is not None
    assert mirror(5.0, 5.0) is None
    assert mirror(5.0, 0.0) is None
