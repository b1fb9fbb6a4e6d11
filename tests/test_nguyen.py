"""Nguyen & Tuzcu 2009 (scenarios/nguyen_transport.toml): the generic transport's first 20 modes at M 0.8 and
30,000 ft in the form of their Table 1, and the wing engines' thrust following the elastic rotation."""

import numpy as np
import pytest

from flexsim.model.build import build_model
from flexsim.scenario import run_scenario
from flexsim.spec import load_aircraft

pytestmark = pytest.mark.reference  # a whole reference study: the second CI stage (README, "Run the test suite")


@pytest.fixture(scope="module")
def res(root, tmp_path_factory):
    return run_scenario(root / "scenarios" / "nguyen_transport.toml", tmp_path_factory.mktemp("nguyen"))


def _table(res, label, aero):
    return next(m for m in res["modes"] if m["step"] == label and m["aero"] == aero)


@pytest.mark.parametrize("aero", ["US", "QS"])
def test_table_1_form(res, aero):
    rows = _table(res, "modes", aero)["modes"]
    assert len(rows) == 20
    names = [r["name"] for r in rows]
    # the flight-dynamic modes are found and named, each with its symmetry
    for name, sym in [("phugoid", "sym"), ("short period", "sym"), ("Dutch roll", "anti"),
                      ("roll subsidence", "anti"), ("spiral", "anti")]:
        assert names.count(name) == 1 and rows[names.index(name)]["symmetry"] == sym, (name, names)
    elastic = [r for r in rows if r["structural_hz"] > 0.5]
    assert len(elastic) >= 8
    for r in elastic:
        assert r["symmetry"] in ("sym", "anti") and r["name"].split()[1] == r["symmetry"]
        # an aeroelastic mode pairs with one in-vacuum mode of the same trimmed aircraft; at M 0.8 the
        # aerodynamic loads shift the frequencies a little and damp every mode
        assert r["mac"] > 0.9 and abs(r["aeroelastic_hz"] / r["structural_hz"] - 1) < 0.05
        assert 0 < r["damping_ratio"] < 0.2
    assert [r["structural_hz"] for r in elastic] == sorted(r["structural_hz"] for r in elastic)
    assert {"wing sym bending 1", "wing anti bending 1"} <= set(names)


def test_no_flutter_in_the_cruise_range(res):
    for e in res["flutter"]:
        assert e["speed_m_s"] is None and "no flutter" in e["note"]


def test_thrust_follows_the_local_rotation(root):
    """The thrust direction of a wing engine is the undeformed axis turned by the wing's elastic rotation at
    the engine: checked against the displacement field of two points on the thrust line."""
    spec = load_aircraft(root / "aircraft" / "generic_transport.toml")
    fixed = load_aircraft(root / "aircraft" / "generic_transport.toml",
                          {"engine.engine_right.follows_structure": False, "engine.engine_left.follows_structure": False})
    models = [build_model(s, "qs") for s in (spec, fixed)]
    st = models[0].structure
    lay = models[0].layout
    rng = np.random.default_rng(3)
    x = np.zeros(lay.n)
    x[lay.groups["V"]] = [200.0, 0.0, 0.0]
    x[lay.groups["q"]] = 3e-2 * rng.standard_normal(st.n_q)
    u = np.zeros(len(models[0].controls))
    u[models[0].controls.index("throttle")] = 0.5
    p = [0.46, 1.0, 0.0]
    F = [np.array(m.functions.loads()(np.zeros(lay.n), x, u, np.zeros(m.n_wind), p)).ravel()[6:9] for m in models]
    T = 0.5 * sum(e.max_thrust for e in spec.engines)
    assert F[1] == pytest.approx([T, 0, 0], rel=1e-12, abs=1e-6)  # fixed in the body
    q = x[lay.groups["q"]]
    expected = np.zeros(3)
    for e in spec.engines:
        delta = st.component(e.component).frame.T @ e.offset
        eps = 1e-3
        ends = st.points(e.component, [e.s, e.s], np.array([delta, delta + eps * st.component(e.component).frame.T @ e.thrust_axis]))
        r0, r1 = (ends.a[i] + ends.B[i] @ q for i in range(2))
        expected += 0.5 * e.max_thrust * (r1 - r0) / eps
    assert np.linalg.norm(F[0] - F[1]) > 1e-4 * T  # the rotation turns the thrust
    assert F[0] == pytest.approx(expected, rel=1e-9, abs=1e-9 * T)
