"""Steele 1982 (scenarios/steele_fsw.toml): the forward-swept-wing aircraft, clean and with tip stores.

Inputs the paper leaves out are assumed in the aircraft files (canard size and position, fuselage inertia,
elastic-axis position); the tolerances below are what this model meets against the paper's numbers (README)."""

import pytest

from flexsim.scenario import run_scenario

pytestmark = pytest.mark.reference  # a whole reference study: the second CI stage (README, "Run the test suite")

PAPER = {  # configuration label -> (aero, V_F/V_DC)
    "clean x=0.35": {"QS": 0.949, "US": 0.96},
    "clean x=0.30": {"QS": 1.003, "US": 1.033},
    "x=0.30 LE store beta=0.30": {"QS": 0.98872},
    "x=0.30 LE store beta=0.60": {"QS": 0.978},
}


@pytest.fixture(scope="module")
def res(root, tmp_path_factory):
    return run_scenario(root / "scenarios" / "steele_fsw.toml", tmp_path_factory.mktemp("steele"), workers=2)


def _entry(res, configuration, aero):
    return next(e for e in res["flutter"] if e["configuration"] == configuration and e["aero"] == aero
                and not e.get("study"))


@pytest.mark.parametrize("conf,aero", [(c, a) for c, v in PAPER.items() for a in v])
def test_headline_flutter_speeds(res, conf, aero):
    e = _entry(res, conf, aero)
    assert e["V_over_VDC"] == pytest.approx(PAPER[conf][aero], rel=0.01), (conf, aero, e["V_over_VDC"])
    assert e["label"].endswith(f"({conf})")


def test_flutter_modes_and_static_instability(res):
    assert _entry(res, "clean x=0.35", "QS")["mode"] == "wing sym bending 1"  # bending-mode flutter
    us = _entry(res, "clean x=0.35", "US")
    assert us["mode"] == "short period"  # pitch-mode flutter
    assert us["frequency_rad_s"] == pytest.approx(18.21, rel=0.10) and us["reduced_frequency"] == pytest.approx(0.0203, rel=0.10)
    # x = 0.30: static (aperiodic) pitch instability at low speed with QS, none with US
    assert "unstable already" in _entry(res, "clean x=0.30", "QS")["note"]
    assert "unstable" not in _entry(res, "clean x=0.30", "US")["note"]
    # a leading-edge tip store moves the CG forward and removes the static instability (Steele Figs. 17-18);
    # what remains unstable is the phugoid, which Steele's model (no surge) does not have
    for beta in ("0.30", "0.60"):
        note = _entry(res, f"x=0.30 LE store beta={beta}", "QS")["note"]
        assert "aperiodic" not in note, (beta, note)
    assert "aperiodic" in _entry(res, "clean x=0.30", "QS")["note"]


def test_quasi_steady_and_unsteady_curves_cross_near_x_037(res):
    study = next(s for s in res["study"] if s["label"].startswith("wing position"))
    v = {p["values"]["x_bar"]: {e["aero"]: e["V_over_VDC"] for e in p["flutter"]} for p in study["points"]}
    assert v[0.35]["QS"] < v[0.35]["US"] and v[0.375]["QS"] > v[0.375]["US"]
    assert all(p["ok"] for p in study["points"])


def test_store_trends(res):
    study = next(s for s in res["study"] if s["label"].startswith("store position"))
    by = {}
    for p in study["points"]:
        for e in p["flutter"]:
            by.setdefault((p["values"]["x_bar"], e["aero"]), []).append((p["values"]["f"], e["V_over_VDC"]))
    for x in (0.30, 0.40, 0.50):  # QS: the flutter speed falls as the store moves from the LE to the TE
        qs = [v for _, v in sorted(by[(x, "QS")])]
        assert all(b < a for a, b in zip(qs, qs[1:]))
    us30 = [v for _, v in sorted(by[(0.30, "US")])]  # US at x = 0.30 (Steele's Fig. 12-13 trend): rises
    assert us30[-1] > us30[0]
    clean = {p["values"]["x_bar"]: {e["aero"]: e["V_over_VDC"] for e in p["flutter"]}
             for p in next(s for s in res["study"] if s["label"].startswith("wing position"))["points"]}
    for x in (0.40, 0.50):  # a store lowers the flutter speed of the clean wing
        assert dict(sorted(by[(x, "QS")]))[0.5] < clean[x]["QS"]
