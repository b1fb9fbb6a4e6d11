"""Mardanpour et al. 2013 (scenarios/flying_wing_engines.toml): body-freedom flutter of a backswept flying wing
with four engines on the elastic axis (aircraft/flying_wing.toml).

Paper (NATASHA: geometrically exact beams, Peters inflow, p method) vs flexsim (linear Rayleigh-Ritz beams,
Jones lag states, p method, UA:sym, sea level assumed; inputs the paper leaves out are assumed in the aircraft
file: planform from BENCHMARKS.md, centre-section width, total mass 355 kg, centre-mass inertia, reference
point at the apex):

| engines (eta_in, eta_out) | paper                | flexsim                              |
|---------------------------|----------------------|--------------------------------------|
| (0, 0.5)                  | 40.8 m/s, 9.560 rad/s | 42.3 m/s (+3.6 %), 17.2 rad/s (+80 %), short period |
| (0.6, 0.9)                | 88 m/s, 47.12 rad/s   | 93.4 m/s (+6.1 %), 34.9 rad/s (-26 %), wing sym bending 2 |

The speeds are met within 8 %; the frequencies are not reproduced (the paper's body-freedom flutter at
9.56 rad/s is below flexsim's short period/first-bending coalescence, 17 rad/s; with the assumed mass and
pitch inertia flexsim's short period is stiffer), so they are only checked for their order and trend.
"""

import numpy as np
import pytest
import scipy.linalg as sla

from flexsim.scenario import run_scenario

pytestmark = pytest.mark.reference  # a whole reference study: the second CI stage (README, "Run the test suite")

PAPER = {"eta=0,0.5": (40.8, 9.560), "eta=0.6,0.9": (88.0, 47.12)}
L_WING = 10.09536  # m, wing beam length: s = eta * L


@pytest.fixture(scope="module")
def res(root, tmp_path_factory):
    return run_scenario(root / "scenarios" / "flying_wing_engines.toml", tmp_path_factory.mktemp("flying_wing"),
                        workers=2)


def _entry(res, conf):
    return next(e for e in res["flutter"] if e["configuration"] == conf and not e.get("study"))


@pytest.mark.parametrize("conf", list(PAPER))
def test_flutter_speeds_near_the_paper(res, conf):
    e = _entry(res, conf)
    assert conf in e["label"]
    assert e["speed_m_s"] == pytest.approx(PAPER[conf][0], rel=0.08), (conf, e["speed_m_s"])


def test_flutter_frequencies_order_and_trend(res):
    """Not the paper's values (see the module docstring): low-frequency (below 50 rad/s), and higher with the
    engines outboard, as in the paper (9.56 -> 47.12 rad/s)."""
    a, b = _entry(res, "eta=0,0.5"), _entry(res, "eta=0.6,0.9")
    assert a["frequency_rad_s"] == pytest.approx(17.2, rel=0.05)
    assert b["frequency_rad_s"] == pytest.approx(34.9, rel=0.05)
    assert a["frequency_rad_s"] < b["frequency_rad_s"] < 50.0


def test_body_freedom_flutter_mode(res):
    """Engines inboard: the unstable mode is the short period (coupled with the first symmetric bending, the
    paper's body-freedom flutter); engines outboard: a symmetric bending mode coupled with the short period."""
    assert _entry(res, "eta=0,0.5")["mode"] == "short period"
    assert _entry(res, "eta=0.6,0.9")["mode"].startswith("wing sym bending")
    # the body pitches with the wing: 0.27 and 0.18 rad per metre of tip flap (measured), plunge of the same order
    for conf in PAPER:
        body = _entry(res, conf)["body_participation"]
        assert body["pitch (rad)"][0] > 0.1 and body["plunge, up + (m)"][0] > 0.05, (conf, body)


@pytest.mark.parametrize("label,conf", [("case a", "eta=0,0.5"), ("case b", "eta=0.6,0.9")])
def test_flutter_mode_involves_rigid_pitch(root, res, label, conf):
    """At the flutter speed, the pitch rate carries a fifth of the kinetic energy of the unstable mode
    (I_yy q^2 about O over the whole modal kinetic energy): the body takes part (body-freedom flutter)."""
    from flexsim.model.linearize import linearize
    from flexsim.results import Results
    from flexsim.scenario.context import StepContext
    from flexsim.scenario.loading import load_scenario, step_view
    from flexsim.stability.eigen import eigen

    e = _entry(res, conf)
    scen, specs = load_scenario(root / "scenarios" / "flying_wing_engines.toml", steps=[label])
    i = [s.label for s in scen.step].index(label)
    step, spec = scen.step[i], specs[i]
    ctx = StepContext(scen.model_copy(update={"step": [step]}), root, Results(), figures=False)
    model = ctx.model(spec, "US", step)
    eq = ctx.conditions(spec, step).equilibrium_of(model)(e["speed_m_s"])
    eig = eigen(linearize(model, eq, step_view(step), outputs=False))
    k = int(np.argmin(np.abs(eig.values - 1j * e["frequency_rad_s"])))
    assert abs(eig.values[k].real) < 1e-3 * e["frequency_rad_s"]
    lay = model.layout
    v = eig.full_vectors(k)
    nu_all = lay.velocities
    M = eig.linear.point.mass_matrix
    in_view = np.isin(nu_all, eig.linear.states)
    M = M[np.ix_(in_view, in_view)]
    sel = [int(s) for s in nu_all[in_view]]
    nu = v[sel]
    jq = sel.index(lay.index("q"))
    share = M[jq, jq] * abs(nu[jq]) ** 2 / np.real(nu.conj() @ M @ nu)
    assert share > 0.1, share


def test_outboard_engines_raise_the_flutter_speed(res):
    a, b = _entry(res, "eta=0,0.5"), _entry(res, "eta=0.6,0.9")
    assert b["speed_m_s"] > 1.5 * a["speed_m_s"]
    study = next(s for s in res["study"] if s["label"].startswith("engine stations"))
    v = {(p["values"]["eta_in"], p["values"]["eta_out"]): p["flutter"][0]["speed_m_s"] for p in study["points"]
         if p["flutter"] and p["flutter"][0]["speed_m_s"] is not None}
    for eta_out in (0.5, 0.7, 0.9):  # moving the inner engine outboard raises the flutter speed
        col = [v[(ei, eta_out)] for ei in (0.0, 0.3, 0.6) if (ei, eta_out) in v]
        assert col[-1] > col[0], (eta_out, col)
    # the study's points at the two headline configurations agree with the headline steps
    assert v[(0.0, 0.5)] == pytest.approx(a["speed_m_s"], rel=0.01)
    assert v[(0.6, 0.9)] == pytest.approx(b["speed_m_s"], rel=0.01)


def test_every_study_point_succeeds_or_is_a_recorded_failure(res):
    study = next(s for s in res["study"] if s["label"].startswith("engine stations"))
    assert len(study["points"]) == 9
    for p in study["points"]:
        if p["ok"]:
            assert p["flutter"] and p["flutter"][0]["speed_m_s"] is not None, p["label"]
        else:
            assert p["failures"] and any(p["label"] in f for f in res["failures"])


@pytest.mark.parametrize("eta_in,eta_out", [(0.0, 0.5), (0.6, 0.9), (0.3, 0.7)])
def test_study_keeps_the_aircraft_cg(root, eta_in, eta_out):
    """The lumped centre mass moves with the engines (paper sec. 4): mass 355 kg, CG at (-0.6045, 0, 0.1) m."""
    from flexsim.model.build import build_model
    from flexsim.scenario import load_scenario
    from flexsim.study import grid

    scen, _ = load_scenario(root / "scenarios" / "flying_wing_engines.toml")
    point = next(p for p in grid(scen.study[0]) if p["values"] == {"eta_in": eta_in, "eta_out": eta_out})
    _, specs = load_scenario(root / "scenarios" / "flying_wing_engines.toml", point["overrides"], ["engine map"])
    spec = specs[[s.label for s in scen.step].index("engine map")]
    model = build_model(spec, "qs")
    M = np.array(model.functions.kinetic()(np.zeros(model.n_x))[1])[:6, :6]
    S = M[3:6, 0:3]
    cg = np.array([S[2, 1], S[0, 2], S[1, 0]]) / M[0, 0]
    assert M[0, 0] == pytest.approx(355.0, abs=1e-3)
    np.testing.assert_allclose(cg, [-0.6045, 0.0, 0.1], atol=2e-4)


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


def test_rigid_centre_section_is_the_limit_of_a_stiff_one(root, tmp_path):
    """Infinite stiffness gives the rigid aircraft: the centre section as rigid lifting surfaces (no elastic
    coordinates, the shipped file) and as short beams of EI = GJ = 1e6 N m^2 (clamped frequencies 614 and
    2690 Hz) flutter at the same speed and frequency (US, case a: 42.2714 and 42.2717 m/s). With quasi-steady
    strips the stiff beams get a spurious root at about 14,000 rad/s (k ~ 270), unstable from the lowest
    speed; the rigid surfaces have none, and QS flutter (wing bending, 51.1 m/s) is the same for both."""
    text = (root / "scenarios" / "flying_wing_engines.toml").read_text()
    text = text[:text.index('[[step]]\nkind = "flutter"\nlabel = "case b"')]  # case a only
    text = text.replace('aircraft = "../aircraft/flying_wing.toml"',
                        f'aircraft = "{(root / "aircraft" / "flying_wing.toml").as_posix()}"')
    stiff = {f"component.centre_{s}.{k}": 1 for s in ("right", "left") for k in ("n_flap", "n_torsion")}
    text += ('\n[[step]]\nkind = "flutter"\nlabel = "stiff centre"\ncase = "UA:sym"\naero = ["US", "QS"]\n'
             'methods = ["p"]\ndensity = 1.225\nthrust_limits = false\nspeeds = {min = 25.0, max = 130.0, n = 15}\n'
             'overrides = {' + ", ".join(f'"{k}" = {v}' for k, v in stiff.items()) + '}\n')
    text = text.replace('label = "case a"\nconfiguration = "eta=0,0.5"\ncase = "UA:sym"\naero = ["US"]',
                        'label = "case a"\nconfiguration = "eta=0,0.5"\ncase = "UA:sym"\naero = ["US", "QS"]')
    (tmp_path / "s.toml").write_text(text)
    res = run_scenario(tmp_path / "s.toml", tmp_path / "out", workers=1)
    e = {(f["step"], f["aero"]): f for f in res["flutter"]}
    rigid, beams = e[("case a", "US")], e[("stiff centre", "US")]
    assert rigid["speed_m_s"] == pytest.approx(beams["speed_m_s"], rel=1e-4)
    assert rigid["frequency_rad_s"] == pytest.approx(beams["frequency_rad_s"], rel=1e-4)
    assert "unstable already" in e[("stiff centre", "QS")]["note"]  # the spurious stiff-beam root
    qs = e[("case a", "QS")]
    assert "unstable already" not in qs["note"] and qs["mode"] == "wing sym bending 1", qs
    assert qs["speed_m_s"] == pytest.approx(e[("stiff centre", "QS")]["speed_m_s"], rel=1e-4)
