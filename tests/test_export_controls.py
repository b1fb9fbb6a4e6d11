"""Exports for controls work (flexsim/linear/export.py, delays.py): one frozen gust input per direction with
each strip's transport delay as a Pade approximant, checked against the per-strip winds with the exact delays
(a second method: their frequency responses at low frequency); the position and heading states dropped
(finite DC gain); units for every signal; the controls in one documented order whatever the file's."""

import json

import numpy as np
import pytest

from flexsim.cli import main
from flexsim.linear.delays import pade_coefficients, wind_point_delays
from flexsim.linear.export import CONTROL_ORDER, read_npz, state_space_data, to_control
from flexsim.stability.eigen import eigen


@pytest.fixture(scope="module")
def trainer_ua(trainer_jones_ua):
    return trainer_jones_ua[1]  # the UA linear model of the trainer at 60 m/s (conftest.py)


def _response(A, B, C, D, w):
    return C @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, B) + D


def test_pade_approximant_matches_the_delay_to_its_order():
    """exp(-j w tau) - P_n(j w tau) = O((w tau)^(2n+1)): the error falls by 2^(2n+1) when w tau halves."""
    for n in (1, 2, 4):
        num, den = pade_coefficients(1.0, n)
        err = [abs(np.polyval(num, 1j * x) / np.polyval(den, 1j * x) - np.exp(-1j * x)) for x in (0.4, 0.2)]
        assert err[0] / err[1] == pytest.approx(2.0 ** (2 * n + 1), rel=0.05)
        assert abs(np.polyval(num, 1j * 3.0) / np.polyval(den, 1j * 3.0)) == pytest.approx(1.0)  # all-pass


def test_one_gust_input_per_direction_is_the_strip_winds_with_their_delays(trainer_ua):
    """Frequency response from gust_<d> of the Pade-delayed export against the per-strip export driven by
    exp(-j w tau_j) on every strip's <d> wind (exact delays), every output, at w tau_max <= 0.5 (order 2 error
    (w tau)^5 / 720 there: < 5e-5), and to round-off at w tau = 1e-3."""
    lin = trainer_ua
    strips = state_space_data(lin)
    gust = state_space_data(lin, gust="directions", pade_order=2)
    nu = len(lin.control_names)
    tau = wind_point_delays(lin)
    assert tau.min() == 0.0 and tau.max() > 0.05  # the tail meets the gust later than the wing
    assert gust.input_names[nu:] == ("gust_north", "gust_east", "gust_down")
    assert gust.A.shape[0] == lin.n + 3 * 2 * np.unique(np.round(tau[tau > 0], 12)).size
    Bw = strips.B[:, nu:]
    Dw = strips.D[:, nu:]
    for w in (1e-3 / tau.max(), 0.5 / tau.max(), 0.25 / tau.max()):
        H = _response(gust.A, gust.B[:, nu:], gust.C, gust.D[:, nu:], w)
        for g, direction in enumerate(("north", "east", "down")):
            e = np.zeros(Bw.shape[1], complex)
            e[g::3] = np.exp(-1j * w * tau)
            G = _response(strips.A, Bw @ e[:, None], strips.C, Dw @ e[:, None], w)[:, 0]
            scale = np.abs(G).max()
            assert scale > 0
            assert np.abs(H[:, g] - G).max() <= (1e-8 if w * tau.max() < 0.01 else 1e-3) * scale, (direction, w)


def test_dropping_positions_and_heading_gives_a_finite_dc_gain(trainer_ua):
    control = pytest.importorskip("control")
    lin = trainer_ua
    full = state_space_data(lin)
    d = state_space_data(lin, gust="directions", positions=False)
    assert not {"x_N", "y_E", "z_D", "psi"} & set(d.state_names)
    assert "altitude" in full.output_names and "altitude" not in d.output_names
    poles = np.linalg.eigvals(state_space_data(lin, positions=False).A)
    zero = 1e-9 * np.abs(eigen(lin).values).max()
    assert np.sum(np.abs(eigen(lin).values) < zero) == 4 and np.abs(poles).min() > zero
    gain = control.dcgain(to_control(lin, gust="directions", positions=False))
    assert np.all(np.isfinite(gain))
    np.testing.assert_allclose(gain, -d.C @ np.linalg.solve(d.A, d.B) + d.D, rtol=1e-9,
                               atol=1e-12 * np.abs(gain).max())
    # Galilean invariance: a steady uniform wind carries the free aircraft along in the same trim, so the steady
    # load factor, angle of attack and airspeed per m/s of gust are 0 (those per radian of elevator are not)
    nu = len(lin.control_names)
    for name in ("load_factor", "alpha", "airspeed"):
        row = gain[d.output_names.index(name)]
        assert abs(row[d.input_names.index("elevator")]) > 1e-3
        assert np.abs(row[nu:]).max() <= 1e-9 * np.abs(row[:nu]).max(), name


def test_controls_in_the_documented_order_with_units(trainer_ua):
    lin = trainer_ua
    d = state_space_data(lin)
    nu = len(lin.control_names)
    controls = d.input_names[:nu]
    assert sorted(controls) == sorted(lin.control_names)
    known = [c for c in CONTROL_ORDER if c in controls]
    assert list(controls[:len(known)]) == known and controls[-1] == "throttle"
    B = lin.state_space()[1]
    for k, name in enumerate(controls):  # each column is its control's
        np.testing.assert_array_equal(d.B[:, k], B[:, list(lin.control_names).index(name)])
    assert len(d.state_units) == len(d.state_names) and len(d.output_units) == len(d.output_names)
    units = dict(zip(d.input_names, d.input_units))
    assert units["elevator"] == "rad" and units["throttle"] == "1"
    assert all(units[n] == "m/s" for n in d.input_names[nu:])
    su = dict(zip(d.state_names, d.state_units))
    assert (su["u"], su["q"], su["theta"], su["z_D"]) == ("m/s", "rad/s", "rad", "m")
    assert dict(zip(d.output_names, d.output_units))["load_factor"] == "1"


def test_linearize_step_writes_gust_inputs(tmp_path, root):
    (tmp_path / "trainer.toml").write_text((root / "tests" / "data" / "trainer.toml").read_text())
    (tmp_path / "s.toml").write_text('''title = "gust inputs"
aircraft = "trainer.toml"
[[step]]
kind = "linearize"
label = "lin"
aero = ["QS"]
cases = ["UA"]
at_speeds = [60.0]
gust_inputs = "directions"
gust_directions = ["down"]
pade_order = 3
positions = false
''')
    assert main(["run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    e = json.loads((tmp_path / "out" / "results.json").read_text())["linear_models"][0]
    d = read_npz(tmp_path / "out" / e["files"]["npz"])
    assert d.input_names[-1] == "gust_down" and e["n_inputs"] == len(d.input_names) == 5
    assert "psi" not in d.state_names and e["n_states"] == len(d.state_names) == d.A.shape[0]
    assert d.input_units[-1] == "m/s" and len(d.output_units) == len(d.output_names)
