"""Mardanpour et al. 2013 (scenarios/flying_wing_engines.toml): the paper's numbers and findings for the
backswept flying wing with four engines on the elastic axis (aircraft/flying_wing.toml), checked against flexsim.

Paper (NATASHA: geometrically exact beams, Peters inflow, p method about the nonlinear trim) vs flexsim (linear
Rayleigh-Ritz beams, Jones lag states, p method about flexible trims, UA:sym, sea level assumed), with the
aircraft c.g. where the paper states it, (0, -1, -0.1) m from the reference point read as O (the reference
line's origin in the plane of symmetry). Inputs the paper leaves out are estimates in the aircraft file
(planform, centre section, total mass 355 kg, centre-mass inertia); nothing is calibrated, every number here is
a prediction. Tolerance: 10 % on the flutter speeds and frequencies, for the estimated inputs (the planform and
mass distribution are not the paper's own) and linear against geometrically exact beams; a number outside it is
a strict xfail that says what flexsim gives and why.

The engine map (Fig. 17) runs with the reference point read as the apex ("apex reading", the scenario's header):
at the paper's c.g. read at O flexsim's aircraft is unstable from the lowest speed and the map has no flutter
boundary. flexsim's own values are regression checks in tests/test_regression_flying_wing.py.
"""

import numpy as np
import pytest
import scipy.linalg as sla

from scenario_once import scenario_results

pytestmark = pytest.mark.reference  # a whole reference study: the second CI stage (README, "Run the test suite")

L_WING = 10.09536  # m, wing beam length: s = eta * L
TOL = 0.10  # speeds and frequencies (module docstring)
CG_O = -0.855479  # rigid.cg.x with the engines at eta = (0, 0.5): aircraft c.g. 1 m aft of O (paper sec. 4)
CG_APEX = -0.149349  # the same with the reference point read as the apex


@pytest.fixture(scope="module")
def res(root, tmp_path_factory):
    """The paper's whole scenario, once for this module and the regression module (about 90 s of CPU: the two cases'
    models and the engine map's placed model, each built with its derivatives, and 11 sweeps of trims, the first
    of each by IPOPT)."""
    return scenario_results(root, tmp_path_factory, "flying_wing_engines")


def entry(res, step):
    return next(e for e in res["flutter"] if e["step"] == step and not e.get("study"))


def sweep(res, step):
    return next(s for s in res["sweeps"] if s["step"] == step and not s.get("study"))


def onset(res, step):
    """The lowest speed at which a longitudinal or wing mode is unstable, linear between the swept speeds.
    Left out: the phugoid and the chordwise bending modes, whose damping without structural damping stays within
    1e-3 of zero (aircraft file: no structural damping)."""
    sw = sweep(res, step)
    v = np.array(sw["speeds"])
    first = np.inf
    for m in sw["modes"]:
        if m["name"] == "phugoid" or "chord" in m["name"] or not m["name"].startswith(("longitudinal", "short", "wing")):
            continue
        re = np.array(m["re"])
        up = np.flatnonzero(re > 0)
        if up.size:
            k = up[0]
            first = min(first, v[0] if k == 0 else v[k - 1] - re[k - 1] * (v[k] - v[k - 1]) / (re[k] - re[k - 1]))
    return first


def map_speeds(res):
    study = next(s for s in res["study"] if s["label"].startswith("engine stations"))
    return {(p["values"]["eta_in"], p["values"]["eta_out"]): p["flutter"][0]["speed_m_s"] for p in study["points"]
            if p["flutter"] and p["flutter"][0]["speed_m_s"] is not None}


# ------------------------------------------------------------------ Table 4 and sec. 6: the two cases

@pytest.mark.xfail(strict=True, reason="flexsim's flexible aircraft at the paper's c.g. (read at O) is unstable "
                   "from the lowest speed of the sweep, 20 m/s: the short period with the first symmetric bending "
                   "(6.19 rad/s, Re +1.02 /s at 20 m/s) that turns aperiodic above 35 m/s, a body-freedom flutter by "
                   "flexsim's rule (without the structure's inertia the root is stable at 20 m/s, -0.48 + 4.81j /s; "
                   "the residualized aircraft, stability/quasi_static.py, is stable at 20 and 30 m/s), not a lost "
                   "static margin. The cause is the reading of the paper's c.g. statement "
                   "(examples/flying_wing_instability_causes.py): with the reference point at the apex the first "
                   "instability is the short period's body-freedom flutter at 42.27 m/s (17.18 rad/s); b3 down, "
                   "Peters inflow and exact wings leave it at or below 20 m/s (the same body-freedom flutter, "
                   "5.6-6.2 rad/s), the mass estimates (centre mass 100 or 300 kg with the c.g. held, its Iyy x 2) "
                   "at or below 21 m/s, the wings' sweep +5 deg (c.g. held) at 27.8 m/s (-5 deg: statically unstable), "
                   "and b2 read aft trims at no speed")
def test_case_a_body_freedom_flutter_speed(res):
    assert onset(res, "case a") == pytest.approx(40.8, rel=TOL)


@pytest.mark.xfail(strict=True, reason="no body-freedom flutter crossing near 40.8 m/s (unstable from 20 m/s, "
                   "aperiodic above 35 m/s); the first flutter crossing flexsim finds is the third symmetric "
                   "bending at 95.7 m/s, 80.7 rad/s")
def test_case_a_body_freedom_flutter_frequency(res):
    e = entry(res, "case a")
    assert "unstable already" not in (e["note"] or "")
    assert e["frequency_rad_s"] == pytest.approx(9.560, rel=TOL)


@pytest.mark.xfail(strict=True, reason="the body-freedom mode is unstable from the lowest speed and turns "
                   "aperiodic (Re +42 /s at 130 m/s): no hump that returns to the stable side")
def test_case_a_is_a_hump_mode_that_restabilizes(res):
    """Sec. 6 (Figs. 12-13): the short period coupled with the first symmetric bending goes unstable; at higher
    speeds its damping peaks and it returns to the stable side (hump mode) while another mode goes unstable."""
    sw = sweep(res, "case a")
    bff = [m for m in sw["modes"] if m["name"].startswith(("longitudinal", "short")) and max(m["re"]) > 0]
    assert bff, [m["name"] for m in sw["modes"]]
    re = np.array(bff[0]["re"])
    assert re[0] < 0 and re[-1] < 0  # stable at first, unstable on a hump, stable again inside the sweep
    assert any(m is not bff[0] and m["re"][-1] > 0 for m in sw["modes"])  # another mode goes unstable


BFF_B = ("flexsim's first flutter of case b is a body-freedom flutter at 25.30 m/s, 7.77 rad/s: the short period "
         "(above the wing's lowest clamped frequency, 3.71 rad/s) with the first symmetric bending, unstable only "
         "with the structure's dynamics (without its inertia the root is stable, -1.94 + 5.86j /s; "
         "stability/sweep.py body_freedom), the same kind of low-speed instability as case a's; the elastic "
         "crossing after it, wing sym torsion 1 at 102.8 m/s and 57.1 rad/s (+16.8 %, +21.2 %), is no longer the "
         "first; of the candidates (examples/flying_wing_instability_causes.py) the apex reading of the c.g. "
         "moves the first instability to 93.43 m/s (elastic flutter of the first symmetric bendings, 35.00 rad/s; "
         "exact wings 83.60 m/s, 31.32 rad/s), a 100 kg centre mass (c.g. held) to 58.36 m/s (elastic, "
         "19.49 rad/s), the wings' sweep +5 deg (c.g. "
         "held) moves the first instability to 45.4 m/s (the first symmetric bending with the short period, "
         "19.95 rad/s), sweep -5 deg makes the aircraft statically unstable at 20 m/s")


@pytest.mark.xfail(strict=True, reason=BFF_B)
def test_case_b_flutter_speed(res):
    assert entry(res, "case b")["speed_m_s"] == pytest.approx(88.0, rel=TOL)


@pytest.mark.xfail(strict=True, reason=BFF_B)
def test_case_b_flutter_frequency(res):
    assert entry(res, "case b")["frequency_rad_s"] == pytest.approx(47.12, rel=TOL)


@pytest.mark.xfail(strict=True, reason=BFF_B + "; its mode is the short period (body_freedom true)")
def test_case_b_mode_mixes_bending_torsion_and_the_short_period(res):
    """Sec. 6: 'a mixed motion of in- and out-of-plane bending coupled with torsion and the aircraft
    short-period mode'; the body takes part."""
    e = entry(res, "case b")
    assert e["mode"].startswith("wing sym"), e["mode"]
    body = e["body_participation"]
    assert body["pitch (rad)"][0] > 0.05, body


@pytest.mark.xfail(strict=True, reason="at the paper's c.g. flexsim's case b has the same kind of longitudinal "
                   "instability as case a, from 25.3 m/s (7.8 rad/s, aperiodic above 70 m/s): a body-freedom "
                   "flutter, its first flutter")
def test_case_b_low_frequency_mode_of_case_a_stays_stable(res):
    """Sec. 6 (Fig. 14): with the engines outboard the low-frequency oscillatory mode of case a stays stable;
    the first instability is the flutter at 88 m/s, not a body-freedom flutter."""
    e = entry(res, "case b")
    assert not e["body_freedom"]
    assert onset(res, "case b") == pytest.approx(e["speed_m_s"], rel=1e-3)


@pytest.mark.xfail(strict=True, reason="flexsim's first instabilities are at <= 20 m/s (case a) and 25.3 m/s "
                   "(case b): the outboard engines delay it by a quarter, not by the paper's factor 2.2")
def test_outboard_engines_delay_the_instability(res):
    """Sec. 6: 88 m/s with the engines at (0.6, 0.9) against 40.8 m/s at (0, 0.5)."""
    assert onset(res, "case b") > 1.5 * onset(res, "case a")


# ------------------------------------------------------------------ Fig. 17: the engine map (apex reading)

def test_map_highest_flutter_speed_with_the_inner_engine_at_50_to_70_percent_span(res):
    """Sec. 7 / Fig. 17 (r1 = r2 = 0): the highest flutter speeds with the second (outer) engine in the outer
    part of the wing and the first (inner) engine between 50 and 70 % span (the map's 0.6 row)."""
    v = map_speeds(res)
    best = max(v, key=v.get)
    assert best[0] == 0.6 and best[1] >= 0.7, (best, v)
    for eta_out in (0.7, 0.9):  # with the outer engine outboard, the inner one at 0.6 beats it at the root
        assert v[(0.6, eta_out)] > v[(0.0, eta_out)], (eta_out, v)


def test_every_map_point_succeeds_or_is_a_recorded_failure(res):
    study = next(s for s in res["study"] if s["label"].startswith("engine stations"))
    assert len(study["points"]) == 9
    for p in study["points"]:
        if p["ok"]:
            assert p["flutter"] and p["flutter"][0]["speed_m_s"] is not None, p["label"]
        else:
            assert p["failures"] and any(p["label"] in f for f in res["failures"])


# ------------------------------------------------------------------ the model: the paper's data as stated

def _mass_and_cg(spec):
    from flexsim.model.build import build_model

    model = build_model(spec, "qs")
    M = np.array(model.functions.kinetic()(np.zeros(model.n_x))[1])[:6, :6]
    S = M[3:6, 0:3]
    return M[0, 0], np.array([S[2, 1], S[0, 2], S[1, 0]]) / M[0, 0]


@pytest.mark.parametrize("step", ["case a", "case b"])
def test_cases_keep_the_paper_cg(root, step):
    """Sec. 4: the c.g. at (0, -1, -0.1) m from the reference point (b2 forward, b3 up), read as O: (-1, 0, 0.1) m
    in body axes (z down), with 355 kg in all (estimate)."""
    from flexsim.scenario import load_scenario

    scen, specs = load_scenario(root / "scenarios" / "flying_wing_engines.toml", steps=[step])
    spec = specs[[s.label for s in scen.step].index(step)]
    mass, cg = _mass_and_cg(spec)
    assert mass == pytest.approx(355.0, abs=1e-3)
    np.testing.assert_allclose(cg, [-1.0, 0.0, 0.1], atol=2e-4)


@pytest.mark.parametrize("eta_in,eta_out", [(0.0, 0.5), (0.6, 0.9), (0.3, 0.7)])
def test_map_keeps_the_cg_of_its_reading(root, eta_in, eta_out):
    """The lumped centre mass moves with the engines (paper sec. 4): apex reading, c.g. at (-0.6045, 0, 0.1) m."""
    from flexsim.scenario import load_scenario
    from flexsim.study import grid

    scen, _ = load_scenario(root / "scenarios" / "flying_wing_engines.toml")
    point = next(p for p in grid(scen.study[0]) if p["values"] == {"eta_in": eta_in, "eta_out": eta_out})
    _, specs = load_scenario(root / "scenarios" / "flying_wing_engines.toml", point["overrides"], ["engine map"])
    mass, cg = _mass_and_cg(specs[[s.label for s in scen.step].index("engine map")])
    assert mass == pytest.approx(355.0, abs=1e-3)
    np.testing.assert_allclose(cg, [-0.6045, 0.0, 0.1], atol=2e-4)


def test_engines_are_table_1_as_stated(root):
    """Table 1: four engines of 10 kg and 0.3 kg m^2 about each axis, on the elastic axis (r = 0). Their rotor
    angular momentum (5.829 kg m^2/s) is not modelled (aircraft file)."""
    from flexsim.spec import load_aircraft

    spec = load_aircraft(root / "aircraft" / "flying_wing.toml")
    engines = [m for m in spec.masses if m.kind == "engine"]
    assert len(engines) == 4
    for m in engines:
        assert m.mass == 10.0
        np.testing.assert_allclose(np.diag(m.inertia), [0.3, 0.3, 0.3])
        np.testing.assert_allclose(m.offset, 0.0)
    assert len(spec.engines) == 4 and all(np.allclose(e.offset, 0.0) and e.follows_structure for e in spec.engines)


def test_clamped_wing_bending_frequencies_match_a_beam_finite_element_model(root):
    """Independent check of the tapered wing: its flap bending in vacuum (section CG put on the elastic axis so
    that bending decouples from torsion, the outer engine's mass and rotary inertia at s = 0.5 L) against a
    200-element Hermite-cubic cantilever of the same EI(s), m(s). The Ritz basis (4 uniform-cantilever
    eigenfunctions on a beam whose EI falls to 0.5 % of the root value) converges from above: 0.06 % and
    0.8 % on the first two frequencies (5.51 and 17.97 rad/s)."""
    from flexsim.spec import load_aircraft
    from flexsim.structure.assembly import build_component

    ov = {f"component.wing_right.station.{j}.cg_offset": 0.0 for j in range(1, 22)}
    spec = load_aircraft(root / "aircraft" / "flying_wing.toml", ov)
    c = next(c for c in spec.components if c.name == "wing_right")
    cs = build_component(c, spec)
    nf = c.n_flap
    ours = np.sqrt(sla.eigh(cs.K[:nf, :nf], cs.M[:nf, :nf], eigvals_only=True))

    xs = np.array([st.s for st in c.stations])
    EI, m = np.array([st.EI_flap for st in c.stations]), np.array([st.m for st in c.stations])
    n = 200
    h = c.length / n
    K, Mm = np.zeros((2 * n + 2, 2 * n + 2)), np.zeros((2 * n + 2, 2 * n + 2))
    xg, wg = np.polynomial.legendre.leggauss(4)
    for e in range(n):
        d = slice(2 * e, 2 * e + 4)
        for gx, gw in zip(xg, wg):
            x = 0.5 * (gx + 1)
            N = np.array([1 - 3 * x**2 + 2 * x**3, h * (x - 2 * x**2 + x**3), 3 * x**2 - 2 * x**3, h * (x**3 - x**2)])
            B = np.array([12 * x - 6, h * (6 * x - 4), 6 - 12 * x, h * (6 * x - 2)]) / h**2
            s = (e + x) * h
            K[d, d] += np.interp(s, xs, EI) * np.outer(B, B) * 0.5 * h * gw
            Mm[d, d] += np.interp(s, xs, m) * np.outer(N, N) * 0.5 * h * gw
    for lm in spec.masses:
        if lm.component == "wing_right" and lm.s > 0:
            k = int(round(lm.s / h))
            assert abs(k * h - lm.s) < 2e-3 * h  # the engine sits on a node (to 0.2 % of an element)
            Mm[2 * k, 2 * k] += lm.mass
            Mm[2 * k + 1, 2 * k + 1] += lm.inertia[1, 1]
    fe = np.sqrt(sla.eigh(K[2:, 2:], Mm[2:, 2:], eigvals_only=True))[:2]
    assert ours[0] == pytest.approx(fe[0], rel=0.002)
    assert ours[1] == pytest.approx(fe[1], rel=0.012)
    assert np.all(ours[:2] >= fe * (1 - 1e-6))  # Rayleigh-Ritz: upper bounds
