"""Regression values of flexsim on Steele 1982's aircraft (scenarios/steele_fsw.toml): flexsim's OWN numbers, as
computed when the canard was set from Helmbold's formula (3.2714 /rad) with its position calibrated to the
static findings (aircraft/fsw_fighter.toml). These are not reproductions of the paper (tests/test_steele.py holds
those); they catch unintended changes of flexsim's results. Tolerance 0.2 % (sweep refinement and trims)."""

import pytest

from scenario_once import scenario_results

pytestmark = pytest.mark.reference  # runs the whole scenario (shared with tests/test_steele.py)

REL = 0.002
FLEXSIM = {  # configuration -> aero -> (V_F/V_DC, frequency rad/s, mode)
    "clean x=0.35": {"QS": (0.94407, 22.506, "wing sym bending 1"), "US": (0.95188, 17.329, "short period")},
    "clean x=0.30": {"QS": (0.99885, 21.285, "wing sym bending 1"), "US": (1.03647, 16.497, "wing sym bending 1")},
    "x=0.30 LE store beta=0.30": {"QS": (0.98497, 20.639, "wing sym bending 1")},
    "x=0.30 LE store beta=0.60": {"QS": (0.97475, 20.057, "wing sym bending 1")},
}


@pytest.fixture(scope="module")
def res(root, tmp_path_factory):
    return scenario_results(root, tmp_path_factory, "steele_fsw")


def test_regression_clamped_wing_divergence_speed(res):
    e = next(d for d in res["divergence"] if d["step"] == "V_DC")
    assert e["speed_m_s"] == pytest.approx(624.166, rel=REL)


@pytest.mark.parametrize("conf,aero", [(c, a) for c, v in FLEXSIM.items() for a in v])
def test_regression_headline_flutter(res, conf, aero):
    e = next(e for e in res["flutter"] if e["configuration"] == conf and e["aero"] == aero and not e.get("study"))
    v, w, mode = FLEXSIM[conf][aero]
    assert e["V_over_VDC"] == pytest.approx(v, rel=REL)
    assert e["frequency_rad_s"] == pytest.approx(w, rel=5 * REL)
    assert e["mode"] == mode
