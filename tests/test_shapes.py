"""Mode shapes of the flutter-mode figures (flexsim.stability.shapes) against the analytic modes of Goland's
uniform cantilever in vacuum with its section CG moved onto the elastic axis (bending and torsion decouple):
first bending phi(x) = cosh bx - cos bx - sigma (sinh bx - sin bx), b L = 1.87510, sigma = 0.734096
(Blevins, Formulas for Natural Frequency and Mode Shape, Table 8-1), and first torsion sin(pi x / 2L);
and the sign conventions (flap up +, twist nose up +) on both halves of a mirrored wing."""

import numpy as np
import pytest
import scipy.linalg as sla

from flexsim.model.build import build_model
from flexsim.model.linearize import full_linear_model, point_at
from flexsim.spec import load_aircraft
from flexsim.stability.shapes import mode_shape


def _shape(model, x, speed=0.0):
    """The mode shape of a full-state vector x, on the model's linear model at rest (at ``speed``)."""
    x0 = np.zeros(model.n_x)
    x0[model.layout.index("u")] = speed
    return mode_shape(full_linear_model(model, point_at(model, x0, p=[0.0, 1.0, 0.0]), outputs=False), x).to_json()


def _on_q(model, q):
    x = np.zeros(model.n_x)
    x[model.layout.groups["q"]] = q
    return x


def _vacuum_modes(model):
    """Clamped elastic modes of the whole structure, (omega, Q) with Q over the q group."""
    st = model.structure
    K = sla.block_diag(*[cs.K for cs in model.structures if cs.n])
    M = sla.block_diag(*[cs.M for cs in model.structures if cs.n])
    assert K.shape == (st.n_q, st.n_q)
    w2, Q = sla.eigh(K, M)
    return np.sqrt(w2), Q


@pytest.fixture(scope="module")
def goland(root):
    spec = load_aircraft(root / "aircraft" / "goland_wing.toml",
                         {"component.wing.station.1.cg_offset": 0.0, "component.wing.station.2.cg_offset": 0.0})
    return build_model(spec, "qs")


def test_first_bending_and_torsion_shapes_are_the_analytic_ones(goland):
    w, Q = _vacuum_modes(goland)
    L = goland.structures[0].component.length
    bending = _shape(goland, _on_q(goland, -Q[:, 0]))["wing"]  # sign flipped: the shape is normalized anyway
    x = np.asarray(bending["s"]) / L
    bL, sig = 1.8751040687, 0.7340955137
    phi = np.cosh(bL * x) - np.cos(bL * x) - sig * (np.sinh(bL * x) - np.sin(bL * x))
    np.testing.assert_allclose(bending["flap"], phi / phi[-1], atol=1e-6)
    assert np.max(np.abs(bending["twist"])) < 1e-9 and np.max(np.abs(bending["chord"])) < 1e-9
    torsion_col = int(np.argmax(np.abs(Q[goland.structures[0].component.n_flap, :])))  # first torsion shape
    torsion = _shape(goland, _on_q(goland, Q[:, torsion_col]))["wing"]
    assert np.max(np.abs(torsion["flap"])) < 1e-9  # no flap: normalized by the largest twist instead
    np.testing.assert_allclose(np.abs(torsion["twist"]), np.sin(0.5 * np.pi * x), atol=1e-6)


@pytest.fixture(scope="module")
def business_jet(business_jet_qs):
    """aircraft/business_jet.toml, quasi-steady strips (the two tests below and test_business_jet read it
    unchanged: one build, conftest.py)."""
    return business_jet_qs[1]


def test_mirrored_halves_of_a_symmetric_mode_have_equal_flap_and_twist(business_jet):
    """Business jet: the symmetric part (P x + x) / 2 of an arbitrary right-wing deflection, P the model's
    mirror operator, gives equal up + flap and nose-up twist on both halves."""
    model = business_jet
    lay = model.layout
    names = [cs.component.name for cs in model.structures]
    right = next(n for n in names if "wing" in n and "right" in n)
    left = right.replace("right", "left")
    x = np.zeros(lay.n)
    offset = 0
    for cs in model.structures:
        if cs.component.name == right:
            x[np.asarray(lay.groups["q"])[offset:offset + cs.n]] = np.linspace(1.0, 0.2, cs.n)
        offset += cs.n
    x = 0.5 * (x + model.description.mirror @ x)
    shape = _shape(model, x)
    assert set(shape) >= {right, left}
    np.testing.assert_allclose(shape[right]["flap"], shape[left]["flap"], atol=1e-12)
    np.testing.assert_allclose(shape[right]["twist"], shape[left]["twist"], atol=1e-12)
    assert max(np.max(np.abs(v["flap"])) for k, v in shape.items() if k != "_body") == pytest.approx(1.0)
    assert np.max(np.abs(shape[right]["flap"])) > 0.1


def test_body_participation_of_a_free_aircraft_mode(business_jet):
    """A state vector with pitch theta = 0.02 rad and plunge z_D = -0.3 m (up) a quarter period ahead of a
    unit wing-tip flap deflection: the body participation reports them per unit flap with their phases."""
    model = business_jet
    lay = model.layout
    x = np.zeros(lay.n, complex)
    offset = 0
    for cs in model.structures:
        if cs.component.name == "wing_right":
            x[np.asarray(lay.groups["q"])[offset]] = 1.0  # first flap shape; the mirror adds the left half
        offset += cs.n
    x = 0.5 * (x + model.description.mirror @ x)
    ref = _shape(model, x)
    assert max(np.max(np.abs(v["flap"])) for k, v in ref.items() if k != "_body") == pytest.approx(1.0)
    assert all(m == 0.0 for m, _ in ref["_body"].values())  # a purely elastic vector
    x[lay.names.index("theta")] = 0.02j
    x[lay.names.index("z_D")] = -0.3j
    body = _shape(model, x, speed=200.0)["_body"]
    m, ph = body["pitch (rad)"]
    assert abs(ph) == pytest.approx(90.0, abs=1e-9)  # a quarter period from the flap
    m2, ph2 = body["plunge, up + (m)"]
    assert m2 / m == pytest.approx(15.0, rel=1e-12) and ph2 == pytest.approx(ph, abs=1e-9)  # up, in phase
    assert body["angle of attack w/V (rad)"][0] == 0.0
