"""Steele 1982 (scenarios/steele_fsw.toml): the paper's numbers and findings for the forward-swept-wing aircraft,
clean and with tip stores, checked against flexsim.

Steele's idealization (plunge, pitch and one wing bending shape; Theodorsen strips with apparent mass; p-k for
unsteady, the same eigenproblem with C = 1 for quasi-steady) is followed in the scenario; the inputs the paper
leaves out are estimates in the aircraft files (canard size, fuselage inertia), and one is calibrated: the
canard's position, to the two static findings at x = 0.30 (the clean aircraft statically unstable with QS, the
leading-edge store removing it). Every number below is a prediction. Tolerances: 1 % on V_F/V_DC (the wing,
its one bending shape and its aerodynamics are the paper's own; what is assumed moves them by less than 0.1 %
across the calibration window), 10 % on the pitch-mode flutter frequency and reduced frequency (set by the
fuselage pitch inertia, an estimate scaled from another fighter: +-20 % in inertia is +-10 % in frequency).
flexsim's own values are regression checks in tests/test_regression_steele.py.
"""

import numpy as np
import pytest

from scenario_once import scenario_results

pytestmark = pytest.mark.reference  # a whole reference study: the second CI stage (README, "Run the test suite")

PAPER = {  # configuration label -> aero -> V_F/V_DC (Figs. 3, 4, 5, 7, 17, 18)
    "clean x=0.35": {"QS": 0.949, "US": 0.96},
    "clean x=0.30": {"QS": 1.003, "US": 1.033},
    "x=0.30 LE store beta=0.30": {"QS": 0.98872},
    "x=0.30 LE store beta=0.60": {"QS": 0.978},
}
TOL_SPEED, TOL_FREQ = 0.01, 0.10  # module docstring


@pytest.fixture(scope="module")
def res(root, tmp_path_factory):
    return scenario_results(root, tmp_path_factory, "steele_fsw")


def _entry(res, configuration, aero):
    return next(e for e in res["flutter"] if e["configuration"] == configuration and e["aero"] == aero
                and not e.get("study"))


def _study(res, prefix):
    return next(s for s in res["study"] if s["label"].startswith(prefix))


def _clean(res):  # Fig. 8: x_bar -> aero -> (V_F/V_DC, mode)
    return {p["values"]["x_bar"]: {e["aero"]: (e["V_over_VDC"], e["mode"]) for e in p["flutter"]}
            for p in _study(res, "wing position")["points"]}


def _stores(res):  # Figs. 11-13: (x_bar, aero) -> [(f, V_F/V_DC, mode)] sorted by f (0 = LE, 1 = TE)
    by = {}
    for p in _study(res, "store position")["points"]:
        for e in p["flutter"]:
            by.setdefault((p["values"]["x_bar"], e["aero"]), []).append((p["values"]["f"], e["V_over_VDC"], e["mode"]))
    return {k: sorted(v) for k, v in by.items()}


# ------------------------------------------------------------------ the published speeds and frequencies

@pytest.mark.parametrize("conf,aero", [(c, a) for c, v in PAPER.items() for a in v])
def test_flutter_speed_over_clamped_divergence_speed(res, conf, aero):
    e = _entry(res, conf, aero)
    assert e["label"].endswith(f"({conf})")
    assert e["V_over_VDC"] == pytest.approx(PAPER[conf][aero], rel=TOL_SPEED), (conf, aero, e["V_over_VDC"])


def test_unsteady_pitch_mode_flutter_frequency_and_reduced_frequency(res):
    """Fig. 4: the pitch mode goes unstable at 18.21 rad/s, k = 0.0203 (x = 0.35, US)."""
    us = _entry(res, "clean x=0.35", "US")
    assert us["frequency_rad_s"] == pytest.approx(18.21, rel=TOL_FREQ)
    assert us["reduced_frequency"] == pytest.approx(0.0203, rel=TOL_FREQ)


# ------------------------------------------------------------------ which mode flutters

def test_clean_x035_flutter_modes(res):
    """Figs. 3-4: bending-mode flutter with QS, pitch-mode (short period) flutter with US."""
    assert _entry(res, "clean x=0.35", "QS")["mode"] == "wing sym bending 1"
    assert _entry(res, "clean x=0.35", "US")["mode"] == "short period"


def test_clean_x030_flutters_in_bending_both_ways(res):
    """Figs. 5 and 7: at x = 0.30 the wing bending root goes unstable with QS and with US."""
    for aero in ("QS", "US"):
        assert _entry(res, "clean x=0.30", aero)["mode"] == "wing sym bending 1", aero


def test_x040_store_changes_the_flutter_mode(res):
    """Figs. 9, 10 and 16 (x = 0.40, beta = 0.30, mid-chord store): QS flutter in the bending mode, US flutter in
    the pitch mode; without the store QS flutter is in the pitch mode."""
    st = {f: mode for f, _, mode in _stores(res)[(0.40, "QS")]}
    assert st[0.5] == "wing sym bending 1"
    assert {f: mode for f, _, mode in _stores(res)[(0.40, "US")]}[0.5] == "short period"
    assert _clean(res)[0.40]["QS"][1] == "short period"


# ------------------------------------------------------------------ the static (aperiodic) pitch instability

def test_x030_quasi_steady_static_instability_and_none_unsteady(res):
    """Figs. 5-7: at x = 0.30 the QS pitch roots are non-oscillatory and one is unstable from low speed; with
    US aerodynamics the pitch mode is oscillatory and the static instability disappears."""
    qs = _entry(res, "clean x=0.30", "QS")["note"]
    assert "unstable already" in qs and "aperiodic" in qs, qs
    assert "unstable" not in (_entry(res, "clean x=0.30", "US")["note"] or "")


@pytest.mark.xfail(strict=True, reason="flexsim's unstable aperiodic pitch root (QS, x = 0.30) peaks at +0.35 /s near "
                   "400 m/s and decays to +0.07 /s at 600 m/s and +0.03 /s at 750 m/s: it approaches the axis near "
                   "the flutter speed (623 m/s) but does not cross it in the sweep; flexsim's aircraft also has surge "
                   "and gravity (a phugoid), which Steele's 3-DOF model has not")
def test_x030_unstable_pitch_root_restabilizes_near_flutter(res):
    """Fig. 6: the unstable pitch root re-stabilizes in the vicinity of the bending flutter speed."""
    e = _entry(res, "clean x=0.30", "QS")
    sw = next(s for s in res["sweeps"] if s["step"] == "QS x=0.30" and not s.get("study"))
    v = np.array(sw["speeds"])
    ap = [m for m in sw["modes"] if "aperiodic" in m["name"] and np.array(m["re"])[0] > 0]
    assert ap, [m["name"] for m in sw["modes"]]
    re = np.array(ap[0]["re"])
    v_stable = v[np.flatnonzero(re < 0)[0]]
    assert v_stable == pytest.approx(e["speed_m_s"], rel=0.10), (v_stable, e["speed_m_s"])


@pytest.mark.parametrize("beta", ["0.30", "0.60"])
def test_leading_edge_store_removes_the_static_instability(res, beta):
    """Figs. 17-18: a leading-edge tip store moves the c.g. forward and removes the static instability at
    x = 0.30 (what may remain unstable is the phugoid, which Steele's model, without surge, does not have)."""
    note = _entry(res, f"x=0.30 LE store beta={beta}", "QS")["note"] or ""
    assert "aperiodic" not in note, (beta, note)


def test_heavier_store_raises_the_pitch_frequency_and_lowers_the_flutter_speed(res):
    """Figs. 17-18: doubling beta raises the pitch-mode frequency and lowers V_F/V_DC (0.989 -> 0.978)."""
    a, b = (_entry(res, f"x=0.30 LE store beta={beta}", "QS") for beta in ("0.30", "0.60"))
    assert b["V_over_VDC"] < a["V_over_VDC"] < _entry(res, "clean x=0.30", "QS")["V_over_VDC"]

    def pitch_frequency(step):
        sw = next(s for s in res["sweeps"] if s["step"] == step and not s.get("study"))
        sp = next(m for m in sw["modes"] if m["name"] == "short period")
        return max(sp["im"])

    assert pitch_frequency("QS x=0.30 LE store beta=0.60") > pitch_frequency("QS x=0.30 LE store beta=0.30")


# ------------------------------------------------------------------ Fig. 8: QS against US over the wing position

def test_quasi_steady_and_unsteady_curves_cross_near_x_037(res):
    """Fig. 8: the QS and US flutter speeds intersect near x = 0.37 (QS below US forward of it)."""
    c = _clean(res)
    assert all(p["ok"] for p in _study(res, "wing position")["points"])
    xs = sorted(c)
    d = np.array([c[x]["QS"][0] - c[x]["US"][0] for x in xs])
    k = np.flatnonzero(np.diff(np.sign(d)))
    assert k.size == 1, dict(zip(xs, d))
    x0 = xs[k[0]] - d[k[0]] * (xs[k[0] + 1] - xs[k[0]]) / (d[k[0] + 1] - d[k[0]])
    assert x0 == pytest.approx(0.37, abs=0.02), x0
    assert d[0] < 0  # forward of the crossing QS gives the lower flutter speed


# ------------------------------------------------------------------ Figs. 11-15: tip stores

@pytest.mark.parametrize("x", [0.30, 0.40, 0.50])
def test_quasi_steady_flutter_speed_falls_as_the_store_moves_aft(res, x):
    """Figs. 11-13: with QS the flutter speed decreases as the store moves from the leading to the trailing edge."""
    qs = [v for _, v, _ in _stores(res)[(x, "QS")]]
    assert all(b < a for a, b in zip(qs, qs[1:])), qs


def test_unsteady_flutter_speed_rises_as_the_store_moves_aft_at_x050(res):
    """Fig. 11 (x = 0.50; Table 3's order of Figs. 11-13): with US the flutter speed increases from LE to TE."""
    us = [v for _, v, _ in _stores(res)[(0.50, "US")]]
    assert us[-1] > us[0], us


@pytest.mark.xfail(strict=True, reason="flexsim's US flutter speed at x = 0.40 falls by 0.05 % from the leading to "
                   "the trailing edge (V_F/V_DC 0.8859 -> 0.8854, pitch-mode flutter): the store's chordwise position "
                   "hardly moves the pitch mode, and the small trend has the other sign")
def test_unsteady_flutter_speed_rises_as_the_store_moves_aft_at_x040(res):
    """Fig. 12 (x = 0.40): with US the flutter speed increases from LE to TE."""
    us = [v for _, v, _ in _stores(res)[(0.40, "US")]]
    assert us[-1] > us[0], us


def test_quasi_steady_above_unsteady_only_at_x050_with_stores(res):
    """Figs. 11-13: with stores QS gives the higher flutter speed at x = 0.50 (Fig. 11), the lower at 0.40 and
    0.30 (Figs. 12-13)."""
    s = _stores(res)
    for x, qs_higher in ((0.50, True), (0.40, False), (0.30, False)):
        for (f, vq, _), (_, vu, _) in zip(s[(x, "QS")], s[(x, "US")]):
            assert (vq > vu) == qs_higher, (x, f, vq, vu)


def _store_loss(res, aero):
    """V_F/V_DC of the clean wing minus that with mid-chord stores (beta = 0.30) at x = 0.30, 0.40, 0.50."""
    c, s = _clean(res), _stores(res)
    return [c[x][aero][0] - dict((f, v) for f, v, _ in s[(x, aero)])[0.5] for x in (0.30, 0.40, 0.50)]


def test_stores_lower_the_quasi_steady_flutter_speed_more_as_the_wing_moves_aft(res):
    """Fig. 14 (QS, mid-chord store, beta = 0.30): the flutter speed is lower with stores at every wing position,
    and the loss grows as the wing moves aft of the c.g."""
    loss = _store_loss(res, "QS")
    assert all(d > 0 for d in loss), loss
    assert loss[0] < loss[1] < loss[2], loss


@pytest.mark.xfail(strict=True, reason="at x = 0.30 flexsim's US flutter (bending mode) is the same with and without "
                   "the mid-chord store (V_F/V_DC 1.03647 clean, 1.03650 with stores): the store does not lower it "
                   "there; at x = 0.40 and 0.50 it lowers it by 0.006 and 0.008")
def test_stores_lower_the_unsteady_flutter_speed_by_about_the_same_everywhere(res):
    """Fig. 15 (US, mid-chord store): the flutter speed is lower with stores at every wing position, by an amount
    that stays about the same (it varies less than the QS loss of Fig. 14)."""
    loss = _store_loss(res, "US")
    assert all(d > 0 for d in loss), loss
    assert np.ptp(loss) < np.ptp(_store_loss(res, "QS")), loss
