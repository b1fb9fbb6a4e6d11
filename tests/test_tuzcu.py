"""Tuzcu 2008 (scenarios/tuzcu_business_jet.toml) on the business jet of aircraft/business_jet.toml.

Tuzcu's structural data are not published: the jet's structure is an estimate (see the aircraft file), so
his Table 1 numbers are set beside flexsim's in the report (README table) rather than matched; the tests
check what must hold whatever the structure: the correction-curve intersection against a second method,
the compressibility factor at the intersection, the trim of Table 1, and the findings that carry over."""

import numpy as np
import pytest

from flexsim.scenario import run_scenario

pytestmark = pytest.mark.reference  # a whole reference study: the second CI stage (README, "Run the test suite")

ALTITUDES = (0.0, 1524.0, 3048.0, 4572.0)


@pytest.fixture(scope="module")
def res(root, tmp_path_factory):
    return run_scenario(root / "scenarios" / "tuzcu_business_jet.toml", tmp_path_factory.mktemp("tuzcu"))


def _flutter(res, step, aero, h):
    (e,) = [e for e in res["flutter"] if e["step"] == step and e["aero"] == aero and e["altitude_m"] == h]
    return e


def test_quasi_rigid_eigenvalues_over_mach(res):
    qr = [s for s in res["stability"] if s["case"] == "QR"]
    assert [round(s["mach"], 2) for s in qr] == [0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85]
    sp, spiral = [], []
    for s in qr:
        z = np.array([complex(*v) for v in s["eigenvalues"]])
        assert s["n_states"] == 12 and np.sum(np.abs(z) < 1e-9) == 4  # Tuzcu: four zero eigenvalues
        by = {m["name"]: m for m in s["modes"] if m["im"] >= 0}
        assert {"phugoid", "short period", "Dutch roll", "roll subsidence", "spiral"} <= set(by)
        sp.append(by["short period"]["im"])
        spiral.append(by["spiral"]["re"])
    # the short-period frequency grows with the dynamic pressure; the spiral root approaches the origin as
    # M rises, as Tuzcu's (which is unstable, 0.00197 -> 0.00036 1/s; this jet's is stable, see README)
    assert all(b > a for a, b in zip(sp, sp[1:])) and 1.5 < sp[-1] / sp[0] < 2.5
    assert all(abs(b) < abs(a) for a, b in zip(spiral, spiral[1:]))


@pytest.mark.parametrize("aero", ["QS", "US"])
def test_intersection_equals_the_matched_sweep(res, aero):
    """Tuzcu's potential-curve intersection and the sweep with fc(M) at each speed are two routes to the
    same flutter point."""
    cross = _flutter(res, "UA", aero, 0.0)
    direct = _flutter(res, "UA, matched fc, sea level", aero, 0.0)
    assert cross["speed_m_s"] == pytest.approx(direct["speed_m_s"], rel=2e-5)
    assert cross["frequency_rad_s"] == pytest.approx(direct["frequency_rad_s"], rel=1e-4)
    mach = cross["speed_m_s"] / 340.294
    assert cross["fc"] == pytest.approx(1 / np.sqrt(1 - mach**2), rel=2e-3)  # the table holds Prandtl-Glauert


def test_table_1_trim_at_the_flutter_point(res):
    rows = [e for e in res["flutter"] if e.get("via") == "correction curve" and e["speed_m_s"] is not None]
    assert len(rows) >= 18
    for e in rows:
        t = e["trim"]
        assert t["converged"] and 0 < t["alpha_deg"] < 2 and t["thrust_N"] > 0 and "elevator_deg" in t
    # the thrust at the flutter point is the drag: it grows with the speed at a given altitude
    for h in ALTITUDES[:3]:
        qs, us = _flutter(res, "UA", "QS", h), _flutter(res, "UA", "US", h)
        assert (qs["trim"]["thrust_N"] < us["trim"]["thrust_N"]) == (qs["speed_m_s"] < us["speed_m_s"])
    refs = [r for r in res["references"] if r["quantity"] == "speed" and r["paper"] is not None]
    assert len(refs) == 23  # every Table 1 flutter speed has its row beside flexsim's


def test_findings_that_carry_over(res):
    for aero, hs in (("QS", ALTITUDES), ("US", ALTITUDES[:3])):
        ua = [_flutter(res, "UA", aero, h)["speed_m_s"] for h in hs]
        ra = [_flutter(res, "RA", aero, h)["speed_m_s"] for h in hs]
        cw = [_flutter(res, "CW wing", aero, h)["speed_m_s"] for h in hs]
        assert all(u > r for u, r in zip(ua, ra))  # the free aircraft flutters last (Tuzcu: UA largest)
        # with the body held the components do not couple (strip theory has no interference): the
        # restrained aircraft flutters as its most critical component, the wing (Tuzcu: RA above CW)
        assert ra == pytest.approx(cw, rel=1e-6)
        for v in (ua, ra):  # the flutter speed rises with altitude (Tuzcu Table 1)
            assert all(b > a for a, b in zip(v, v[1:]))
    # within Tuzcu's band of flutter speeds (174-252 m/s) give or take the structure's uncertainty
    speeds = [e["speed_m_s"] for e in res["flutter"] if e["speed_m_s"] is not None]
    assert 174 * 0.9 < min(speeds) and max(speeds) < 252 * 1.1
    # no divergence below the correction table's end at 0 and 1524 m, as Tuzcu's Figs. 4-5
    none = [r for r in res["references"] if r["result"].startswith("divergence")]
    assert none and all(r["agrees"] for r in none)
