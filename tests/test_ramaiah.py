"""Ramaiah et al. V-g study of a composite and a metallic UAV wing (scenarios/ramaiah_vg.toml).

The flutter frequency of a typical section does not depend on the semichord, so the composite wing's 54.5 Hz is
predicted; the semichord (not published) is calibrated to the composite wing's 283.4 m/s, so that speed is an
input, not a check. The metallic wing's speed and frequency then follow from its Table 2 and are predicted:
flexsim does not reproduce them (strict expected failures below; README)."""

import pytest

from flexsim.scenario import run_scenario


@pytest.fixture(scope="module")
def results(root, tmp_path_factory):
    return run_scenario(root / "scenarios" / "ramaiah_vg.toml", tmp_path_factory.mktemp("ramaiah"))


def _entry(results, label, method):
    return next(e for e in results["flutter"] if e["label"].startswith(label) and e["method"] == method)


def test_composite_flutter_frequency_matches_paper(results):
    assert _entry(results, "composite", "vg")["frequency_hz"] == pytest.approx(54.5, rel=0.02)


@pytest.mark.parametrize("wing", ["composite", "metallic"])
def test_vg_and_pk_agree(results, wing):
    vg, pk = _entry(results, wing, "vg"), _entry(results, wing, "pk")
    assert vg["speed_m_s"] == pytest.approx(pk["speed_m_s"], rel=5e-3)
    assert vg["frequency_hz"] == pytest.approx(pk["frequency_hz"], rel=5e-3)


def test_composite_wing_flutters_faster(results):
    # the paper's qualitative finding; its ratio (1.071) cannot hold with one semichord (README)
    assert _entry(results, "composite", "vg")["speed_m_s"] > _entry(results, "metallic", "vg")["speed_m_s"]
    assert len([f for f in results["figures"] if "vg" in f]) == 2


@pytest.mark.xfail(strict=True, reason="flexsim gives 117.9 m/s (paper 264.56 m/s, -55 %): with one semichord "
                   "the speeds scale with b omega_theta, and Table 2's torsional frequency is 0.49 of Table 1's; "
                   "the paper's ratio 1.071 would need b = 0.294 m for the metallic wing")
def test_metallic_flutter_speed_matches_paper(results):
    assert _entry(results, "metallic", "vg")["speed_m_s"] == pytest.approx(264.56, rel=0.05)


@pytest.mark.xfail(strict=True, reason="flexsim gives 27.75 Hz (paper 33 Hz, -16 %) from Table 2's inputs, which "
                   "fix the flutter frequency whatever the semichord")
def test_metallic_flutter_frequency_matches_paper(results):
    assert _entry(results, "metallic", "vg")["frequency_hz"] == pytest.approx(33.0, rel=0.03)


def test_paper_values_sit_in_the_report_as_calibrated_or_predicted(results):
    roles = {(r["result"].split("step=")[1].split(",")[0], r["quantity"]): r["role"] for r in results["references"]}
    assert roles[("composite wing (Table 1)", "speed")] == "calibrated"
    assert {v for k, v in roles.items() if k != ("composite wing (Table 1)", "speed")} == {"predicted"}
