"""Mardanpour et al. 2013 with geometrically exact beams (scenarios/flying_wing_exact.toml): the flying wing of
aircraft/flying_wing.toml with both wings as exact beams, engine gyroscopics (rotor angular momentum 5.829
kg m^2/s, aircraft file) and the stated c.g. (0, -1, -0.1) m read at O, against the paper's body-freedom flutter
for the engines at eta = (0, 0.5) (40.8 m/s, 9.56 rad/s) and the second case (0.6, 0.9) (88 m/s, 47.12 rad/s).
Goal: speeds within 5 %, frequencies within 10 %; a number outside is a strict xfail that says what flexsim gives
with exact wings and what the linear modal model gave (tests/test_regression_flying_wing.py, MODAL below).

The test runs the scenario's own steps (cases a and b with exact wings, the two trim steps) with EXACT_N elements
per wing (as the scenario; its header gives the element study, 8 against 16 and 45) over 6 flutter speeds and 2
trim speeds instead of 9, to stay near a minute (measured: 85 s with nothing stored, 50-80 s with the function
store filled, load 3-4).
"""

import tomllib

import pytest

from test_flying_wing import entry, onset, sweep
from test_regression_flying_wing import CASES as MODAL  # the modal model's own numbers (step -> v, w, mode, ...)

pytestmark = pytest.mark.reference  # a whole reference study: the second CI stage (README, "Run the test suite")

EXACT_N = 8  # elements per wing
SPEED_TOL, FREQ_TOL = 0.05, 0.10  # the goal
PAPER = {"case a": (40.8, 9.560), "case b": (88.0, 47.12)}
STEPS = ["trims, exact wings", "trims, modal wings", "case a, exact wings", "case b, exact wings"]
TRIM_SPEEDS = [20.0, 40.0]  # the wing bent most (tip up 0.64 m) and nearly undeformed (tip up 0.04 m)


def _toml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return "{" + ", ".join(f"{_toml(k)} = {_toml(v)}" for k, v in value.items()) + "}"


@pytest.fixture(scope="module")
def res(root, tmp_path_factory):
    """The scenario's steps STEPS, exact wings of EXACT_N elements, 6 flutter speeds, trims at TRIM_SPEEDS."""
    scen = tomllib.loads((root / "scenarios" / "flying_wing_exact.toml").read_text())
    text = f'title = "flying wing, exact wings of {EXACT_N} elements"\n'
    text += f'aircraft = {_toml((root / "aircraft" / "flying_wing.toml").as_posix())}\n'
    for step in (s for s in scen["step"] if s["label"] in STEPS):
        step = dict(step, overrides={k: (EXACT_N if k.endswith(".n_elements") else v)
                                     for k, v in step.get("overrides", {}).items()})
        if step["kind"] == "flutter":
            step["speeds"] = dict(step["speeds"], n=6)
        else:
            step["at_speeds"] = TRIM_SPEEDS
        text += "\n[[step]]\n" + "".join(f"{k} = {_toml(v)}\n" for k, v in step.items())
    out = tmp_path_factory.mktemp("flying_wing_exact")
    (out / "s.toml").write_text(text)
    from flexsim.scenario import run_scenario

    return run_scenario(out / "s.toml", out / "out", workers=1, figures=False)


def trims(res, step):
    return {t["speed_m_s"]: t for t in res["trim"] if t["step"] == step}


# ------------------------------------------------------------------ Table 4 and sec. 6: the two cases

@pytest.mark.xfail(strict=True, reason="with exact wings, as with modal ones, flexsim's flexible aircraft at the "
                   "paper's c.g. (read at O) is unstable from the lowest speed, 20 m/s: the short period with the "
                   "first symmetric bending at 6.06 rad/s, Re +0.95 /s (modal wings: 6.19 rad/s, +1.02 /s), "
                   "aperiodic above 35 m/s; a body-freedom flutter by flexsim's rule (without the structure's "
                   "inertia the root is stable at 20 m/s, -0.50 + 4.66j /s; modal -0.48 + 4.81j), so not a static "
                   "margin lost; of the candidates only the c.g. reading (reference point at the apex) moves the "
                   "first instability above 35 m/s (examples/flying_wing_instability_causes.py)")
def test_case_a_body_freedom_flutter_speed(res):
    assert onset(res, "case a, exact wings") == pytest.approx(PAPER["case a"][0], rel=SPEED_TOL)


@pytest.mark.xfail(strict=True, reason="no body-freedom flutter crossing near 40.8 m/s (unstable from 20 m/s); the "
                   "first flutter crossing with exact wings is the first symmetric chordwise bending at 70.85 m/s, "
                   "48.56 rad/s (+74 %, +408 %), its frequency falling from 55 rad/s with speed (coupled with flap "
                   "bending and twist on the wing bent 0.78 m down); modal wings: the third symmetric bending at 95.66 m/s, "
                   "80.63 rad/s (+134 %, +743 %)")
def test_case_a_body_freedom_flutter_frequency(res):
    e = entry(res, "case a, exact wings")
    assert "unstable already" not in (e["note"] or "")
    assert e["frequency_rad_s"] == pytest.approx(PAPER["case a"][1], rel=FREQ_TOL)


@pytest.mark.xfail(strict=True, reason="flexsim's first case b instability with exact wings is a body-freedom "
                   "flutter of the short period at 25.68 m/s (-71 %; modal wings 25.30 m/s): judged 1 % beyond its "
                   "crossing, the aircraft without the structure's inertia is stable there (stability/sweep.py "
                   "body_freedom), so it needs the wings' dynamics; the elastic crossing near the paper's 88 m/s "
                   "comes later (85.87 m/s)")
def test_case_b_flutter_speed(res):
    """Sec. 6, eta = (0.6, 0.9): 88 m/s."""
    assert entry(res, "case b, exact wings")["speed_m_s"] == pytest.approx(PAPER["case b"][0], rel=SPEED_TOL)


@pytest.mark.xfail(strict=True, reason="flexsim's first case b flutter with exact wings is the short period's "
                   "body-freedom flutter at 25.68 m/s, 7.77 rad/s (-84 %; modal wings the same, 25.30 m/s, "
                   "7.77 rad/s); the elastic crossing after it, the first symmetric chordwise bending at 85.87 m/s "
                   "(38.6 rad/s at 22 m/s, falling with speed, coupled with flap bending, torsion and body pitch), "
                   "has 34.32 rad/s (-27 %); modal wings' elastic crossing: the first symmetric torsion at "
                   "102.8 m/s, 57.13 rad/s (+21 %)")
def test_case_b_flutter_frequency(res):
    assert entry(res, "case b, exact wings")["frequency_rad_s"] == pytest.approx(PAPER["case b"][1], rel=FREQ_TOL)


@pytest.mark.xfail(strict=True, reason="flexsim's first case b flutter with exact wings is the short period's "
                   "body-freedom flutter at 25.68 m/s, not the paper's mixed chordwise/flap bending mode (in "
                   "flexsim the first symmetric chordwise bending's crossing, at 85.87 m/s, has flap and chordwise "
                   "bending, twist and body pitch, as the paper says, but it is not the first)")
def test_case_b_mode_mixes_in_and_out_of_plane_bending_with_the_body(res):
    """Sec. 6: 'a mixed motion of in- and out-of-plane bending coupled with torsion and the aircraft short-period
    mode' at the first flutter: the first symmetric chordwise bending with body pitch."""
    e = entry(res, "case b, exact wings")
    assert e["mode"] == "wing sym chord bending 1", e["mode"]
    assert e["mode_at_flutter"] == "short period", e["mode_at_flutter"]  # named by its content (modes.py)
    assert e["body_participation"]["pitch (rad)"][0] > 0.05, e["body_participation"]


@pytest.mark.xfail(strict=True, reason="flexsim's first instabilities with exact wings are at <= 20 m/s (case a) and "
                   "25.68 m/s (case b, the short period's body-freedom flutter at 7.77 rad/s; modal wings 25.30 m/s): the "
                   "outboard engines delay it by a quarter, not by the paper's factor 2.2")
def test_outboard_engines_delay_the_instability(res):
    """Sec. 6: 88 m/s with the engines at (0.6, 0.9) against 40.8 m/s at (0, 0.5)."""
    assert onset(res, "case b, exact wings") > 1.5 * onset(res, "case a, exact wings")


# ------------------------------------------------------------------ what the physics must give

def test_trims_agree_where_the_wing_is_nearly_undeformed(res):
    """At 40 m/s the trimmed wing is nearly straight (tip up 0.037 m exact, 0.044 m modal: its washout and the
    aerodynamic moment balance the weight's bending), so exact and modal wings are one model there: alpha
    (-0.697 deg), elevator, thrust within 1 % (measured: 0.08 %, 0.05 %, 0.01 %)."""
    e, m = trims(res, "trims, exact wings")[40.0], trims(res, "trims, modal wings")[40.0]
    assert e["converged"] and m["converged"]
    assert abs(e["deflections"]["wing_right"]["tip_deflection_m"]) < 0.1
    for key in ("alpha_deg", "elevator_deg", "thrust_N"):
        assert e[key] == pytest.approx(m[key], rel=0.01), key


def test_trims_with_the_wing_bent(res):
    """At 20 m/s (alpha 6.3 deg) the wing's tip is up 0.64 m (6 % of its length, bending slope at the tip about
    0.1 rad): still a small deflection, and the trims stay close: alpha 6.322 deg exact against 6.365 modal
    (-0.7 %), thrust equal (24.89 N, weight times the drag-lift ratio), tip deflection 0.638 against 0.640 m. The
    exact-beam alpha is NOT higher here (the lift lost to the bent wing's rolled strips, 1 - cos 0.1 ~ 0.5 %, is
    below the difference of the two discretizations: 8 constant-strain elements against 4 Ritz shapes); the
    elevator differs most, 1.894 against 1.774 deg (+7 %), the exact wing's tip twist 0.148 against 0.157 deg."""
    e, m = trims(res, "trims, exact wings")[20.0], trims(res, "trims, modal wings")[20.0]
    assert e["converged"] and m["converged"]
    te, tm = (t["deflections"]["wing_right"]["tip_deflection_m"] for t in (e, m))
    assert 0.5 < te < 0.8 and te == pytest.approx(tm, rel=0.02)
    assert e["alpha_deg"] == pytest.approx(m["alpha_deg"], rel=0.01)
    assert e["thrust_N"] == pytest.approx(m["thrust_N"], rel=1e-3)


def test_the_longitudinal_instability_is_the_modal_models(res):
    """The instability at 20 m/s is the flight-dynamic one of the modal model (tests/test_flying_wing.py), not an
    artefact of the exact beams: the same mode, frequency within 5 % and growth rate within 10 % (exact 6.06
    rad/s, +0.95 /s; modal 6.2 rad/s, +1.02 /s)."""
    sw = sweep(res, "case a, exact wings")
    lo = next(m for m in sw["modes"] if m["name"] == "short period")
    assert sw["speeds"][0] == 20.0
    assert lo["im"][0] == pytest.approx(6.2, rel=0.05)
    assert lo["re"][0] == pytest.approx(1.02, rel=0.10)
    assert MODAL["case a"][3] == "short period"  # the modal model's mode unstable at 20 m/s
