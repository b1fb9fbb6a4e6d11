"""Tuzcu 2008 ("On the stability of flexible aircraft"), scenarios/tuzcu_business_jet.toml: Table 1, Fig. 3 and
the findings of sec. 5, asserted as the paper gives them.

The scenario models the paper as it did (its sec. 2-5): zero-order rigid trim, circulatory-only strip loads,
0.5 % structural damping per component proportional to its stiffness at its lowest frequency, two shapes per
displacement component, the correction-curve procedure. Tuzcu's structure is not published: the aircraft
(aircraft/tuzcu_business_jet.toml) is a Citation II-based estimate with ONE calibrated input, the lifting
surfaces' torsional stiffness, set so that the cantilever wing's QS flutter frequency at sea level is Table 1's
242.88 rad/s. Every other number here is a prediction.

Tolerances. Flutter speeds and frequencies: 5 %, a third of the 15 % flutter margin of CS 25.629 and the size
of the differences Tuzcu's own findings rest on (UA above RA by 2.3-3.0 %, one altitude step 3-4 %): a
looser tolerance would count values as reproduced whose ordering fails. Trim (alpha, thrust, elevator): 10 %,
the rigid aircraft's mass, lift, drag and tail setting being public data and estimates. Trims are compared at
Tuzcu's own flutter speed and altitude: his Table 1 trim is the zero-order (rigid) trim there, whatever the
flutter analysis gives. Each published value not reproduced is a strict xfail whose reason gives flexsim's
figure and why. The last tests are second-method checks (the intersection against a matched sweep), not
reproductions.
"""

import numpy as np
import pytest

from flexsim import atmosphere
from flexsim.equilibrium import Condition, FlightCondition, TrimSolver, clamped_equilibrium
from flexsim.model.build import build_model
from flexsim.model.linearize import linear_family, linearize
from flexsim.scenario import run_scenario
from flexsim.spec import load_aircraft
from flexsim.stability.flutter import p_method

pytestmark = pytest.mark.reference  # a whole reference study: the second CI stage (README, "Run the test suite")

ALTITUDES = (0.0, 1524.0, 3048.0, 4572.0)
MODELS = ("UA", "RA", "CW wing")  # the scenario's step labels: unrestrained, restrained, cantilever wing
SPEED_TOL = FREQ_TOL = 0.05
TRIM_TOL = 0.10

# Tuzcu 2008 Table 1: (model, aero, h) -> (V_F m/s, omega_F rad/s, alpha deg, thrust N, elevator deg);
# None: "the potential flutter curve ... does not intersect the correction curve" (UA, QS, 4572 m)
TABLE_1 = {
    ("UA", "QS", 0.0): (235.68, 231.50, 0.4680, 11714, 4.2731),
    ("RA", "QS", 0.0): (228.98, 234.28, 0.5154, 11064, 4.5690),
    ("CW wing", "QS", 0.0): (174.38, 242.88, 0.9440, 6481.7, 6.5545),
    ("UA", "US", 0.0): (216.81, 250.48, 0.5944, 9931.5, 4.9928),
    ("RA", "US", 0.0): (210.0, 250.59, 0.6396, 9325.5, 5.2122),
    ("CW wing", "US", 0.0): (174.30, 248.25, 0.9473, 6475.6, 6.5747),
    ("UA", "QS", 1524.0): (244.68, 231.16, 0.4614, 10887, 4.0629),
    ("RA", "QS", 1524.0): (237.90, 234.04, 0.5097, 10299, 4.3641),
    ("CW wing", "QS", 1524.0): (190.53, 242.39, 0.9067, 6662.3, 6.3688),
    ("UA", "US", 1524.0): (225.42, 250.84, 0.6114, 9260.1, 4.9699),
    ("RA", "US", 1524.0): (219.29, 250.97, 0.6622, 8771.3, 5.2465),
    ("CW wing", "US", 1524.0): (185.03, 248.32, 0.9633, 6294.1, 6.6120),
    ("UA", "QS", 3048.0): (251.15, 230.91, 0.4558, 9843.1, 3.8248),
    ("RA", "QS", 3048.0): (246.21, 233.81, 0.5042, 9465.3, 4.1499),
    ("CW wing", "QS", 3048.0): (207.21, 241.90, 0.8726, 6751.4, 6.1657),
    ("UA", "US", 3048.0): (232.12, 251.11, 0.6237, 8428.7, 4.8596),
    ("RA", "US", 3048.0): (226.47, 251.25, 0.6787, 8030.7, 5.1721),
    ("CW wing", "US", 3048.0): (196.77, 248.39, 0.9815, 6107.4, 6.6588),
    ("UA", "QS", 4572.0): None,
    ("RA", "QS", 4572.0): (251.99, 233.66, 0.4995, 8465.0, 3.9107),
    ("CW wing", "QS", 4572.0): (220.21, 241.54, 0.8476, 6504.8, 5.9071),
    ("UA", "US", 4572.0): (238.82, 251.36, 0.6359, 7619.1, 4.7442),
    ("RA", "US", 4572.0): (233.40, 251.50, 0.6944, 7284.6, 5.0794),
    ("CW wing", "US", 4572.0): (208.11, 248.46, 0.9990, 5832.1, 6.6620),
}
CALIBRATED = {("CW wing", "QS", 0.0, "frequency")}  # the one number an input (lifting-surface GJ) was set to meet

# flexsim's figures on this scenario, quoted in the xfail reasons (never asserted: see the tests for that)
GOT = {("UA", "QS", 0.0): (253.71, 242.87), ("RA", "QS", 0.0): (253.55, 242.88),
       ("CW wing", "QS", 0.0): (253.55, 242.88), ("UA", "QS", 1524.0): (265.84, 242.16),
       ("RA", "QS", 1524.0): (265.70, 242.16), ("CW wing", "QS", 1524.0): (265.70, 242.16),
       ("UA", "QS", 3048.0): (275.54, 241.59), ("RA", "QS", 3048.0): (275.43, 241.59),
       ("CW wing", "QS", 3048.0): (275.43, 241.59)}
WHY_QS = ("the flutter is the single-mode first wing torsion (circulatory-only QS strips give negative pitch "
          "damping about an elastic axis aft of the quarter chord; it overcomes the structural damping, 0.5 % x "
          "omega_torsion / omega_bending = 4.6 % in this mode, at a speed that grows roughly as 1/(rho fc)), the "
          "same wing mode in UA, RA and CW; its speed is proportional to that damping (test below), so the CW "
          "speed is set by the wing's omega_t / omega_1, which Tuzcu does not publish (about 4.4 gives his "
          "174.4 m/s along his correction curve, and then his speeds at 1524-4572 m within 3 %: "
          "test_cantilever_wing_flutter_speed_against_mach), and no damping or frequency parts his RA from his CW; "
          "not the compressibility: fc on cm0 and cm_delta too moves CW and RA by -0.003 %, Possio's lift has "
          "the same k -> 0 limit (examples/tuzcu_compressibility_causes.py)")
WHY_US = ("flexsim finds no US flutter at any fc of 1.3-1.9 up to 310 m/s: Jones' lag of the circulatory lift "
          "(|C(k)| ~ 0.55 at k ~ 1) halves the negative QS pitch damping and its phase lag adds positive damping")
WHY_4572 = ("flexsim finds no QS flutter at 4572 m: the potential flutter point at fc = 1.9 is 308 m/s, beyond the "
            "correction table's end (M 0.85 = 272 m/s)")


def _table_params():
    out = []
    for (model, aero, h), row in TABLE_1.items():
        if row is None:
            continue
        for q, paper in (("speed", row[0]), ("frequency", row[1])):
            if (model, aero, h, q) in CALIBRATED:
                continue
            key, pid = (model, aero, h), f"{model}-{aero}-{h:g}m-{q}"
            got = GOT.get(key)
            if got is None:
                why = WHY_US if aero == "US" else WHY_4572
                out.append(pytest.param(model, aero, h, q, paper, id=pid,
                                        marks=pytest.mark.xfail(strict=True, reason=why)))
                continue
            value = got[0] if q == "speed" else got[1]
            tol = SPEED_TOL if q == "speed" else FREQ_TOL
            if abs(value / paper - 1) > tol:
                why = f"flexsim {value:g} ({100 * (value / paper - 1):+.1f} %): {WHY_QS}"
                out.append(pytest.param(model, aero, h, q, paper, id=pid,
                                        marks=pytest.mark.xfail(strict=True, reason=why)))
            else:
                out.append(pytest.param(model, aero, h, q, paper, id=pid))
    return out


@pytest.fixture(scope="module")
def res(root, tmp_path_factory):
    """The paper's whole scenario (over a minute of CPU: the correction-curve procedure trims and solves the jet's
    three views with two strip models at four altitudes, four fc values and 25 speeds each)."""
    return run_scenario(root / "scenarios" / "tuzcu_business_jet.toml", tmp_path_factory.mktemp("tuzcu"))


def _flutter(res, step, aero, h):
    (e,) = [e for e in res["flutter"] if e["step"] == step and e["aero"] == aero and e["altitude_m"] == h]
    return e


def _speed(res, step, aero, h):
    return _flutter(res, step, aero, h)["speed_m_s"]


# ------------------------------------------------------------------ sec. 5: model sizes, Fig. 3 (QR)

def test_state_matrix_sizes(res, rigid_trim):
    """Sec. 5: A_QR 12 x 12, A_RA 64 x 64, A (UA) 76 x 76, A_w 8 x 8 (QS: no lag states), A_f 12 x 12."""
    assert {s["n_states"] for s in res["stability"] if s["case"] == "QR"} == {12}
    for step, n in (("UA", 76), ("RA", 64), ("CW wing", 8)):
        assert _flutter(res, step, "QS", 0.0)["n_states"] == n
    model, tr = rigid_trim(235.68, 0.0)
    assert linearize(model, tr, "CW:fuselage_fore").n == 12


def test_quasi_rigid_four_zero_eigenvalues_over_mach(res):
    """Fig. 3: A_QR has four zero eigenvalues (position x, y, altitude, heading) from M 0.5 to 0.85; the
    positive real eigenvalue Tuzcu has drops towards the origin as M increases (flexsim: the spiral root)."""
    qr = [s for s in res["stability"] if s["case"] == "QR"]
    assert [round(s["mach"], 2) for s in qr] == [0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85]
    spiral = []
    for s in qr:
        z = np.array([complex(*v) for v in s["eigenvalues"]])
        assert np.sum(np.abs(z) < 1e-9) == 4
        by = {m["name"]: m for m in s["modes"] if m["im"] >= 0}
        assert {"phugoid", "short period", "Dutch roll", "roll subsidence", "spiral"} <= set(by)
        spiral.append(by["spiral"]["re"])
    assert all(abs(b) < abs(a) for a, b in zip(spiral, spiral[1:]))


@pytest.mark.xfail(strict=True, reason="flexsim's spiral root is stable, -0.00527 1/s at M 0.5 to -0.00397 1/s at "
                   "M 0.85 (the estimated fin and dihedral give spiral stability; Tuzcu's jet is slightly unstable)")
def test_quasi_rigid_positive_real_eigenvalue(res):
    """Fig. 3: one positive real eigenvalue, 0.00197 1/s at M 0.5 dropping to 0.00036 1/s at M 0.85."""
    qr = [s for s in res["stability"] if s["case"] == "QR"]
    pos = [max(complex(*v).real for v in s["eigenvalues"]) for s in qr]
    assert pos[0] == pytest.approx(0.00197, rel=0.10) and pos[-1] == pytest.approx(0.00036, rel=0.10)


# ------------------------------------------------------------------ Table 1: flutter speed and frequency

def test_calibration_holds(res):
    """The one calibrated number (role = "calibrated" in the scenario): CW, QS, sea level, 242.88 rad/s."""
    assert _flutter(res, "CW wing", "QS", 0.0)["frequency_rad_s"] == pytest.approx(242.88, rel=1e-3)
    ref = [r for r in res["references"] if r["role"] == "calibrated"]
    assert [(r["result"], r["quantity"]) for r in ref] == [("flutter, step=CW wing, aero=QS, altitude=0",
                                                             "frequency")]


@pytest.mark.parametrize("model, aero, h, quantity, paper", _table_params())
def test_table_1_flutter(res, model, aero, h, quantity, paper):
    e = _flutter(res, model, aero, h)
    value = e["speed_m_s"] if quantity == "speed" else e["frequency_rad_s"]
    assert value is not None, e["note"]
    assert value == pytest.approx(paper, rel=SPEED_TOL if quantity == "speed" else FREQ_TOL)


def test_table_1_no_flutter_ua_qs_4572(res):
    """Table 1: the UA QS potential flutter curve does not meet the correction curve at 4572 m (flexsim: nor
    do RA's and CW's, see WHY_4572)."""
    assert _speed(res, "UA", "QS", 4572.0) is None


def test_the_scenario_holds_table_1(res):
    """The scenario's [[reference]] rows are Table 1's numbers (so the report shows the paper's values)."""
    rows = {(r["result"], r["quantity"]): r["paper"] for r in res["references"] if r["paper"] is not None}
    for (model, aero, h), row in TABLE_1.items():
        if row is None:
            continue
        sel = f"flutter, step={model}, aero={aero}, altitude={h:g}"
        for q, v in zip(("speed", "frequency", "alpha_deg", "thrust_N", "elevator_deg"), row):
            assert rows[(sel, q)] == v


# ------------------------------------------------------------------ Table 1: the zero-order trim

@pytest.fixture(scope="module")
def jet_qs(root):
    """The shipped jet (0.5 % structural damping) with the scenario's strips: circulatory only, no apparent mass."""
    spec = load_aircraft(root / "aircraft" / "tuzcu_business_jet.toml")
    return spec, build_model(spec, "qs", apparent_mass=False)


@pytest.fixture(scope="module")
def rigid_trim(jet_qs):
    spec, model = jet_qs
    solver = TrimSolver(model, "rigid", thrust_limits=False)

    def at(V, h):
        a, rho = float(atmosphere.speed_of_sound(h)), float(atmosphere.density(h))
        tr = solver.solve(FlightCondition("level", V, rho, spec.compressibility.factor(V / a)))
        assert tr.converged
        return model, tr
    return at


# flexsim's rigid trim at Tuzcu's (V_F, h), quoted in the reasons: thrust +19 to +22 % everywhere (the estimate's
# drag D/q = 0.41 m^2, CD0 0.014; Table 1 implies 0.345 m^2); elevator 0.60-1.27 deg against 3.8-6.7 deg (tail
# incidence -1 deg and the CG at 41 % MAC are estimates; Tuzcu's elevator sign convention is not stated).
# The level of alpha is not independent: the shipped jet's twist was chosen so that alpha near 220 m/s at sea
# level is below 1 deg, Table 1's range (aircraft/business_jet.toml); its variation with V and h is predicted.
WHY_THRUST = "flexsim's rigid trim needs 19-22 % more thrust (estimated drag D/q 0.41 m^2 against 0.345 m^2)"
WHY_ELEVATOR = ("flexsim trims with 0.60-1.27 deg of elevator (estimated tail incidence -1 deg, CG at 41 % MAC; "
                "Tuzcu's sign convention not stated)")
ALPHA_OFF = {("UA", "QS", 3048.0): 0.5038, ("RA", "QS", 4572.0): 0.5577}


def _trim_params():
    out = []
    for (model, aero, h), row in TABLE_1.items():
        if row is None:
            continue
        for i, q in ((2, "alpha_deg"), (3, "thrust_N"), (4, "elevator_deg")):
            pid = f"{model}-{aero}-{h:g}m-{q}"
            marks = ()
            if q == "thrust_N":
                marks = pytest.mark.xfail(strict=True, reason=WHY_THRUST)
            elif q == "elevator_deg":
                marks = pytest.mark.xfail(strict=True, reason=WHY_ELEVATOR)
            elif (model, aero, h) in ALPHA_OFF:
                got = ALPHA_OFF[(model, aero, h)]
                marks = pytest.mark.xfail(strict=True, reason=f"flexsim alpha {got} deg "
                                          f"({100 * (got / row[2] - 1):+.0f} %)")
            out.append(pytest.param(row[0], h, q, row[i], id=pid, marks=marks))
    return out


@pytest.mark.parametrize("V, h, quantity, paper", _trim_params())
def test_table_1_trim_at_tuzcu_flutter_point(rigid_trim, V, h, quantity, paper):
    _, tr = rigid_trim(V, h)
    assert tr.unknowns[quantity] == pytest.approx(paper, rel=TRIM_TOL)


def test_trim_at_the_flutter_point_is_the_rigid_trim(res, rigid_trim):
    """The trim a flutter entry carries is the zero-order trim at its speed (Tuzcu eq. 20)."""
    e = _flutter(res, "UA", "QS", 0.0)
    _, tr = rigid_trim(e["speed_m_s"], 0.0)
    for q in ("alpha_deg", "thrust_N", "elevator_deg"):
        assert e["trim"][q] == pytest.approx(tr.unknowns[q], rel=1e-4, abs=1e-6)


# ------------------------------------------------------------------ sec. 5: the findings

_ORDER_XFAIL = pytest.mark.xfail(strict=True, reason="QS: flexsim UA 253.71 > RA 253.55 (+0.07 %) = CW 253.55 at "
                                 "0 m, likewise at 1524 and 3048 m: the flutter is the single-mode wing torsion, "
                                 "which the body freedom and the fuselage barely touch; with the wing roots at the "
                                 "clamp O_f, RA = CW to 1e-6 (roots on the aft fuselage 1.5 m behind it: +0.05 %). "
                                 "US: " + WHY_US)


@pytest.mark.parametrize("aero", ["QS", "US"])
@pytest.mark.parametrize("h", ALTITUDES[:3])
@_ORDER_XFAIL
def test_ua_above_ra_above_cw(res, aero, h):
    """Table 1, sec. 5: the flutter speed of UA is the largest of the three, RA's above CW's (Tuzcu's smallest
    margin: 2.3 %; 1 % asked here)."""
    ua, ra, cw = (_speed(res, m, aero, h) for m in MODELS)
    assert None not in (ua, ra, cw)
    assert ua > 1.01 * ra and ra > 1.01 * cw


@pytest.mark.xfail(strict=True, reason="flexsim's RA equals CW to 1e-6 (QS, 253.55 m/s): the wing halves are "
                   "rooted at the clamp O_f, and strip theory has no interference; the paper does not place O_f "
                   "relative to the wing root, and with the roots 1.5 m behind it on the flexible aft fuselage RA "
                   "moves by 0.05 % only, for this torsional flutter the fuselage is too stiff to matter; his RA is "
                   "another mode: his RA QS rows' rho V fc falls 18 % from 0 to 4572 m against his CW's 6 % (a "
                   "wing torsion holds it), and flexsim's RA with its sea-level speed set to his rises +6.3 % above "
                   "his at 4572 m (examples/tuzcu_compressibility_causes.py)")
def test_restrained_aircraft_well_above_cantilever_wing(res):
    """Table 1 at sea level: RA flutters 31 % (QS) and 20 % (US) above CW."""
    for aero, ratio in (("QS", 228.98 / 174.38), ("US", 210.0 / 174.30)):
        ra, cw = _speed(res, "RA", aero, 0.0), _speed(res, "CW wing", aero, 0.0)
        assert None not in (ra, cw) and ra / cw == pytest.approx(ratio, rel=SPEED_TOL)


def test_fuselage_flexibility_between_wing_root_and_clamp(root, tmp_path):
    """What the xfail above rests on (a flexsim check, not a reproduction): in Tuzcu's formulation RA and CW can
    differ only if the wing roots move with the fuselage's elasticity, i.e. sit away from the clamp O_f, which
    the paper does not locate. Rooted 1.5 m behind the clamp on the flexible aft fuselage (``parent``), the
    wing's torsional flutter in RA moves away from CW's, but by less than 0.5 % (Tuzcu: 31 %)."""
    text = (root / "aircraft" / "tuzcu_business_jet.toml").read_text()
    for side in ("right", "left"):
        old = f'side = "{side}"\nroot = [0.0, 0.0, 0.45]\n'
        assert old in text
        text = text.replace(old, f'side = "{side}"\nroot = [-1.5, 0.0, 0.45]\nparent = "fuselage_aft"\n'
                            'parent_s = 1.5\n')
    (tmp_path / "jet.toml").write_text(text)
    steps = "".join(f"""
[[step]]
kind = "flutter"
label = "{case}"
case = "{case}"
aero = ["QS"]
methods = ["p"]
altitude = 0.0
speeds = {{min = 230.0, max = 280.0, n = 11}}
thrust_limits = false
trim = "rigid"
apparent_mass = false
""" for case in ("RA", "CW:wing_right"))
    (tmp_path / "s.toml").write_text(f'title = "wing roots off the clamp"\naircraft = "jet.toml"\n{steps}')
    out = run_scenario(tmp_path / "s.toml", tmp_path / "out", figures=False)
    ra, cw = (next(e["speed_m_s"] for e in out["flutter"] if e["case"] == c) for c in ("RA", "CW:wing_right"))
    assert 1e-5 < abs(ra / cw - 1) < 5e-3


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.xfail(strict=True, reason=WHY_US)
def test_quasi_steady_flutter_speed_above_unsteady(res, model):
    """Sec. 5: the QS models give larger flutter speeds than the US ones (0-3048 m; for CW at 0 m the two are
    'close to one another', 174.38 and 174.30 m/s, and not compared)."""
    for h in ALTITUDES[:3]:
        if model == "CW wing" and h == 0.0:
            continue
        qs, us = _speed(res, model, "QS", h), _speed(res, model, "US", h)
        assert None not in (qs, us) and qs > us


@pytest.mark.xfail(strict=True, reason=WHY_US)
def test_flutter_frequency_higher_unsteady_than_quasi_steady(res):
    """Sec. 5: the flutter frequencies are higher with US than with QS aerodynamics."""
    for model in MODELS:
        for h in ALTITUDES[:3]:
            qs, us = (_flutter(res, model, a, h)["frequency_rad_s"] for a in ("QS", "US"))
            assert None not in (qs, us) and us > qs


def test_flutter_frequencies_close_for_the_three_models(res):
    """Sec. 5: the flutter frequencies are close to one another for all three models (Tuzcu: within 5 %)."""
    for h in ALTITUDES[:3]:
        w = [_flutter(res, m, "QS", h)["frequency_rad_s"] for m in MODELS]
        assert None not in w and max(w) / min(w) - 1 < FREQ_TOL


@pytest.mark.parametrize("aero", [pytest.param("QS"), pytest.param("US", marks=pytest.mark.xfail(
    strict=True, reason=WHY_US))])
@pytest.mark.parametrize("model", MODELS)
def test_flutter_speed_rises_with_altitude(res, model, aero):
    """Table 1: the flutter speed rises with altitude, 0 to 3048 m."""
    v = [_speed(res, model, aero, h) for h in ALTITUDES[:3]]
    assert None not in v and all(b > a for a, b in zip(v, v[1:]))


@pytest.mark.parametrize("aero", [pytest.param("QS"), pytest.param("US", marks=pytest.mark.xfail(
    strict=True, reason=WHY_US))])
def test_all_potential_flutter_curves_meet_the_correction_curve(res, aero):
    """Sec. 5: all six potential flutter curves intersect the correction curve at the first three altitudes."""
    for model in MODELS:
        for h in ALTITUDES[:3]:
            assert _speed(res, model, aero, h) is not None


def test_no_divergence_at_0_and_1524_m(res):
    """Figs. 4-5: no potential divergence curve meets the correction curve at 0 and 1524 m."""
    for model in MODELS:
        for h in ALTITUDES[:2]:
            for e in res["divergence"]:
                if e["step"] == model and e["altitude_m"] == h and e.get("via") == "correction curve":
                    assert e["speed_m_s"] is None
    none = [r for r in res["references"] if r["result"].startswith("divergence")]
    assert len(none) == 6 and all(r["agrees"] for r in none)


@pytest.mark.xfail(strict=True, reason="flexsim has no potential divergence point at all (fc 1.3-1.9, up to "
                   "310 m/s, UA, RA and CW): nothing to order")
def test_potential_divergence_of_ua_well_below_ra_and_cw(res):
    """Sec. 5 (Figs. 4-5): the potential divergence speed of UA is significantly lower than RA's and CW's."""
    curves = {(c["step"], c["aero"], c["altitude_m"]): c["potential_divergence_m_s"] for c in res["correction"]}
    ua, ra, cw = (curves[(m, "QS", 0.0)] for m in MODELS)
    assert all(u is not None and r is not None and u < 0.9 * r and u < 0.9 * c for u, r, c in zip(ua, ra, cw))


# ------------------------------------------------------------------ second method, not a reproduction

@pytest.mark.parametrize("aero", ["QS", "US"])
def test_intersection_equals_the_matched_sweep(res, aero):
    """Tuzcu's potential-curve intersection and the sweep with fc(M) at each speed are two routes to the
    same flutter point (or to none)."""
    cross = _flutter(res, "UA", aero, 0.0)
    direct = _flutter(res, "UA, matched fc, sea level", aero, 0.0)
    if direct["speed_m_s"] is None:
        assert cross["speed_m_s"] is None
        return
    assert cross["speed_m_s"] == pytest.approx(direct["speed_m_s"], rel=2e-5)
    assert cross["frequency_rad_s"] == pytest.approx(direct["frequency_rad_s"], rel=1e-4)
    mach = cross["speed_m_s"] / 340.294
    assert cross["fc"] == pytest.approx(1 / np.sqrt(1 - mach**2), rel=2e-3)  # the table holds Prandtl-Glauert


# ------------------------------------------------------------------ what tells the causes apart (flexsim check)

def test_cantilever_wing_flutter_speed_is_set_by_its_torsion_damping(root, jet_qs):
    """Why flexsim's CW speed is 45 % above Tuzcu's and what would tell the causes apart (README, "Reference
    studies"): without apparent mass the QS strips give the wing's torsion a negative aerodynamic damping
    growing as rho U (elastic axis aft of the quarter chord), so the single-mode torsion flutter sets in where it
    meets the structural damping, zeta omega_t / omega_1 = 4.6 % here (Tuzcu's damping proportional to stiffness
    at the component's lowest frequency): the speed is proportional to the torsion mode's structural damping
    (onset U ~ zeta_t omega_F). Halving the wing's damping ratio halves V_F / omega_F within 10 % and the mode
    stays the first torsion. So Tuzcu's CW 174.4 m/s needs only a torsion mode damped 0.48 x as much along his
    correction curve (fc falls with the speed; at a fixed fc 0.69 x would do): a ratio omega_t / omega_1 near 4.4
    in his unpublished wing against this one's 9.2 (the damping ratio 0.00241 of the tests below), while no damping
    can part RA from CW: flexsim's RA wing is the same uncoupled mode (RA = CW to 1e-6)."""
    out = {}
    assert jet_qs[0].component("wing_right").damping_ratio == 0.005  # the shipped jet's
    for zeta in (0.005, 0.0025):
        m = jet_qs[1] if zeta == 0.005 else build_model(load_aircraft(
            root / "aircraft" / "tuzcu_business_jet.toml", {"component.wing_right.damping_ratio": zeta}),
            "qs", apparent_mass=False)
        fam = linear_family(m, lambda V, m=m: clamped_equilibrium(m, Condition(V, 1.225, 1.5, g=0.0)),
                            "CW:wing_right")
        out[zeta] = p_method(fam, np.linspace(100.0, 300.0, 11)).flutter
    assert all(f is not None and f.mode.name == "wing_right torsion 1" for f in out.values()), out
    ratio = (out[0.0025].speed / out[0.0025].frequency) / (out[0.005].speed / out[0.005].frequency)
    assert ratio == pytest.approx(0.5, rel=0.10)


# ------------------------------------------------------------------ his flutter speed against Mach (compressibility)

ZETA_CW_SET = 0.00241  # CALIBRATED (here only): the wing's damping ratio giving his sea-level CW QS speed 174.38 m/s
CW_QS = {h: TABLE_1[("CW wing", "QS", h)] for h in ALTITUDES}


@pytest.fixture(scope="module")
def cw_level_set(root):
    """flexsim's cantilever wing (QS, circulatory only) with its torsion damping set so that its sea-level flutter
    speed is Tuzcu's (the wing's damping ratio 0.00241 for the paper's 0.005: the one number set, by
    examples/tuzcu_compressibility_causes.py's secant); the wing clamped at its static equilibrium at zero angle
    of attack without gravity, not on the scenario's rigid trim (cheaper; the static load barely enters this
    mode: the two give the potential flutter speed at fc 1.5 within 0.01 %). flutter(h, fc): the first flutter at
    altitude h with fc = fc(V / a(h)) of the aircraft file (None) or a fixed fc."""
    spec = load_aircraft(root / "aircraft" / "tuzcu_business_jet.toml",
                         {"component.wing_right.damping_ratio": ZETA_CW_SET})
    model = build_model(spec, "qs", apparent_mass=False)

    def flutter(h, fc=None):
        a, rho = float(atmosphere.speed_of_sound(h)), float(atmosphere.density(h))
        fam = linear_family(model, lambda V: clamped_equilibrium(model, Condition(
            V, rho, spec.compressibility.factor(V / a) if fc is None else fc, g=0.0)), "CW:wing_right")
        guess = CW_QS[h][0] if fc is None else 201.4 * 1.225 / rho  # rho V const without compressibility
        return p_method(fam, guess * np.array([0.92, 1.0, 1.08])).flutter
    return flutter


def test_cantilever_wing_flutter_speed_against_mach(cw_level_set):
    """Tuzcu's flutter speed against Mach number (README, the Tuzcu effect table): his four CW QS speeds, M 0.51
    at sea level to 0.68 at 4572 m, each where his potential flutter curve meets his correction curve. What
    changes between them is only the density and fc(M): the compressibility candidates act here, the torsion's
    damping level does not (it is set once, at sea level). With fc on the lift only (Prandtl-Glauert at his Mach
    numbers, as the aircraft file) flexsim's wing torsion meets his speeds at 1524, 3048 and 4572 m (measured
    +0.5, +0.7, +2.7 %; the shipped jet has no QS flutter at 4572 m) and his frequencies within 5 % (+4.0 to
    +4.1 %, the GJ calibrated at the shipped 253.5 m/s). fc on cm0 and cm_delta too (candidate 1) moves nothing
    here, and Possio's lift (candidate 2) equals 2 pi fc at k -> 0: neither can part this from his numbers."""
    got = {h: cw_level_set(h) for h in ALTITUDES}
    assert all(f is not None and f.mode.name == "wing_right torsion 1" for f in got.values()), got
    assert got[0.0].speed == pytest.approx(CW_QS[0.0][0], rel=2e-3)  # the level set (calibrated)
    for h in ALTITUDES[1:]:
        assert got[h].speed == pytest.approx(CW_QS[h][0], rel=SPEED_TOL), h
    for h in ALTITUDES:
        assert got[h].frequency == pytest.approx(CW_QS[h][1], rel=FREQ_TOL), h


def test_his_flutter_speed_against_mach_needs_the_compressibility(cw_level_set):
    """The control that gives the test above its power: without compressibility (fc = 1 at every speed) the same
    wing's speeds rise with altitude as 1 / rho, and their ratios to the sea-level speed miss Tuzcu's by more
    than the tolerance at 3048 and 4572 m (measured +11.5 %, +21.4 %; +5.2 % at 1524 m)."""
    got = [cw_level_set(h, fc=1.0) for h in ALTITUDES]
    assert None not in got
    for i in (2, 3):
        ratio, paper = got[i].speed / got[0].speed, CW_QS[ALTITUDES[i]][0] / CW_QS[0.0][0]
        assert ratio / paper - 1 > SPEED_TOL, (ALTITUDES[i], ratio, paper)
