"""The wing's wake at the tails and the fuselage's slender-body loads (flexsim/aero/downwash.py, slender_body.py)
against their independent limits, and the switched-off options against the model without them."""

import numpy as np
import pytest

from flexsim.aero.downwash import datcom_gradient, horseshoes
from flexsim.aero.slender_body import volume
from flexsim.errors import SpecError
from flexsim.model.build import build_model
from flexsim.spec import load_aircraft

OFF = {"downwash.enabled": False, "component.fuselage_fore.slender_body.enabled": False,
       "component.fuselage_aft.slender_body.enabled": False}


@pytest.fixture(scope="module")
def transport(root):
    """aircraft/generic_transport.toml as the file has it (downwash with its delay, slender bodies), strips
    quasi-steady: one build for the tests below that read it unchanged."""
    return build_model(load_aircraft(root / "aircraft" / "generic_transport.toml"), "qs")


def test_far_wake_of_an_elliptic_wing():
    """Far behind an elliptically loaded wing the downwash at the centreline is twice the induced velocity at the
    wing: eps = 2 C_L / (pi AR) (Prandtl's lifting line)."""
    b, n = 30.0, 1000
    ye = np.linspace(-b / 2, b / 2, n + 1)
    gam = np.sqrt(1 - (2 * 0.5 * (ye[1:] + ye[:-1]) / b) ** 2)  # circulation per unit speed, V = 1
    z = np.zeros(n)
    G = horseshoes(np.array([[-1e3 * b, 0.0, 0.0]]), np.column_stack([z, ye[:-1], z]), np.column_stack([z, ye[1:], z]))
    eps = (G[0] @ gam)[2]  # + z: the air moves down
    S = 1.0  # any reference area: C_L / AR = (2 sum Gamma dy / S) / (b^2 / S)
    cl_over_ar = 2 * np.sum(gam * np.diff(ye)) / S / (b * b / S)
    assert eps == pytest.approx(2 * cl_over_ar / np.pi, rel=1e-3)


def test_datcom_gradient_of_the_transport():
    """DATCOM 4.4.1-a for the transport's wing and tail (the inputs of aircraft/generic_transport.toml's comment);
    the K factors by hand: K_A = 0.0986, K_lambda = 1.326, K_H = 0.915."""
    assert datcom_gradient(7.8, 0.24, np.radians(32.0), 21.8, 1.6, 38.05) == pytest.approx(0.322, abs=1e-3)


def _loads(spec, x, p, m=None):
    m = build_model(spec, "qs", apparent_mass=False) if m is None else m
    u = np.zeros(len(m.controls))
    return np.array(m.functions.loads()(np.zeros(m.layout.n), x, u, np.zeros(m.n_wind), p)).ravel(), m


def test_munk_moment_of_the_closed_fuselage(root):
    """A closed slender body at angle of attack alpha: no lift, a nose-up couple 2 q Vol alpha (Munk)."""
    path = root / "aircraft" / "generic_transport.toml"
    closed = {"downwash.enabled": False, "component.fuselage_aft.slender_body.radius": [1.88, 1.88, 1.35, 0.7, 0.0]}
    with_body = load_aircraft(path, closed)
    without = load_aircraft(path, OFF)
    alpha, U, rho = np.radians(0.5), 240.0, 0.46
    m = build_model(with_body, "qs", apparent_mass=False)
    x = np.zeros(m.layout.n)
    x[m.layout.groups["V"]] = [U * np.cos(alpha), 0.0, U * np.sin(alpha)]
    p = [rho, 1.0, 9.81, 1.0]
    a, _ = _loads(with_body, x, p, m)
    b, _ = _loads(without, x, p)
    d = a - b
    vol = sum(volume(c.slender_body) for c in with_body.components if c.slender_body is not None)
    assert vol == pytest.approx(418.0, rel=0.02)  # the 757-class fuselage's volume
    q = 0.5 * rho * U * U
    assert np.abs(d[0:3]).max() < 1e-9 * q * vol  # no force from a closed body
    assert d[4] == pytest.approx(2 * q * vol * np.sin(alpha) * np.cos(alpha), rel=1e-9)  # M_y nose up
    assert abs(d[3]) < 1e-9 * q * vol and abs(d[5]) < 1e-9 * q * vol


def test_switched_off_parts_are_the_model_without_them(root, transport):
    """enabled = false on every part gives the residual of the aircraft file without the tables."""
    path = root / "aircraft" / "generic_transport.toml"
    spec = load_aircraft(path, OFF)
    assert spec.downwash.model == "none" and all(c.slender_body is None for c in spec.components)
    rng = np.random.default_rng(1)
    m = build_model(spec, "qs")
    x = 1e-2 * rng.standard_normal(m.layout.n)
    x[m.layout.groups["V"]] = [240.0, 1.0, 5.0]
    u = 1e-2 * rng.standard_normal(len(m.controls))
    w = rng.standard_normal(m.n_wind)
    on = transport
    # f of E xdot = f (functions.dae: -r at xdot = 0), without E's jacobian (not compared)
    f0, f1 = (-np.array(mm.functions.residual()(np.zeros(mm.layout.n), x, u, w, [0.46, 1.6, 9.81, 1.0]))
              for mm in (m, on))
    assert not np.allclose(f0, f1)  # the parts act when on


def test_gradient_downwash_at_the_tail(transport):
    """model = 'gradient': the tailplane strips' angle of attack falls by d eps/d alpha = (d eps/d C_L) C_L,alpha,w
    of the angle of attack; the wing's own strips see none of it."""
    import casadi as ca

    m = transport
    s = m.functions.symbols()
    f = ca.Function("a", [s.x, s.u, s.w, s.p], [s.quasi_steady])
    x = np.zeros(m.layout.n)

    def alphas(alpha):
        x[m.layout.groups["V"]] = [242.5 * np.cos(alpha), 0.0, 242.5 * np.sin(alpha)]
        return np.array(f(x, np.zeros(len(m.controls)), np.zeros(m.n_wind), [0.458, 1.6667, 9.81, 1.0])).ravel()

    da = (alphas(1e-4) - alphas(-1e-4)) / 2e-4
    names = [c.component.name for c in m.structure.components]
    tail = np.array([names[o] == "htail_right" for o in m.strip_owner])
    wing = np.array([names[o] == "wing_right" for o in m.strip_owner])
    clean = da[wing][0]  # d alpha_n / d alpha of a strip without wake (1 / cos sweep, dihedral aside)
    deps = 1 - da[tail] / clean
    assert np.ptp(deps) < 1e-9
    assert deps[0] == pytest.approx(0.45, abs=0.01)  # 0.0756 x the strips' wing slope 5.97/rad at M 0.8


@pytest.mark.parametrize("table, message", [
    ('[downwash]\nmodel = "gradient"\n', "deps_dcl must be > 0"),
    ('[downwash]\nmodel = "horseshoe"\ntails = ["wing_right"]\n', "is a wing, not a htail or vtail"),
    ('[downwash]\nmodel = "horseshoe"\nwings = ["nothing"]\n', "'nothing' is not a component"),
])
def test_downwash_table_errors_name_file_and_field(root, tmp_path, table, message):
    text = (root / "aircraft" / "generic_transport.toml").read_text()
    i = text.index("\n[downwash]\n") + 1
    j = text.index("\n[", i + 1)
    bad = tmp_path / "bad.toml"
    bad.write_text(text[:i] + table + text[j:])
    with pytest.raises(SpecError) as e:
        load_aircraft(bad)
    assert str(bad) in str(e.value) and "downwash" in str(e.value) and message in str(e.value)


def test_slender_body_only_on_a_fuselage(root, tmp_path):
    text = (root / "aircraft" / "generic_transport.toml").read_text()
    text = text.replace('name = "fin"\nkind = "vtail"', 'name = "fin"\nkind = "vtail"\nslender_body = {s = [0.0, 1.0], '
                        'radius = [1.0, 0.0]}')
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    with pytest.raises(SpecError, match="slender_body.* is only for a fuselage"):
        load_aircraft(bad)


def test_the_wake_delay_acts_through_the_rigid_body_rates_only(root, transport):
    """The delay (eq. 3 of aero/downwash.py) is the only xdot in the wake: switching it off changes E(x) only in
    the columns of the body velocities and rates, and there it adds pitch damping-like terms at the tailplane."""
    path = root / "aircraft" / "generic_transport.toml"
    assert transport.spec.downwash.lag  # the file's default: the delay on
    models = [transport, build_model(load_aircraft(path, {"downwash.lag": False}), "qs")]
    lay = models[0].layout
    x = np.zeros(lay.n)
    x[lay.groups["V"]] = [240.0, 0.0, 4.0]
    args = (x, np.zeros(len(models[0].controls)), np.zeros(models[0].n_wind), [0.46, 1.6667, 9.81, 1.0])
    dE = np.array(models[0].functions.dae()(*args)[0]) - np.array(models[1].functions.dae()(*args)[0])
    rigid = np.concatenate([np.atleast_1d(lay.groups[k]).ravel() for k in ("V", "omega")])
    others = np.setdiff1d(np.arange(lay.n), rigid)
    assert np.abs(dE[:, others]).max() == 0.0
    w_dot = np.atleast_1d(lay.groups["V"]).ravel()[2]
    pitch = np.atleast_1d(lay.groups["omega"]).ravel()[1]
    # E xdot = f: a downward acceleration of the body (w' > 0) raises alpha; the tail, still in the older and
    # weaker downwash, lifts more: a nose-down moment, i.e. dM/dw' < 0 in f, +dE in the pitch row
    assert dE[pitch, w_dot] > 0
