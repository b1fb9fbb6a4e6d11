"""Linear models out of flexsim: python-control and scipy state spaces with their names, .npz and .mat files,
and the scenario step that writes them. Checked against flexsim's own eigenvalues and linear time runs."""

import json

import numpy as np
import pytest

from flexsim.cli import main
from flexsim.linear.export import (control_name, read_mat, read_npz, state_space_data, to_control, to_scipy,
                                   write_mat, write_npz)
from flexsim.simulate.linear_run import LinearSimulator
from flexsim.stability.eigen import eigen


@pytest.fixture(scope="module")
def trainer_ua(trainer_jones_ua):
    return trainer_jones_ua  # (model, UA linear model) of the trainer at 60 m/s (conftest.py)


def test_damp_of_the_exported_model_gives_flexsims_eigenvalues(trainer_ua):
    control = pytest.importorskip("control")
    _, lin = trainer_ua
    sys = to_control(lin)
    assert list(sys.state_labels) == [control_name(n) for n in lin.state_names]
    assert list(sys.input_labels) == [control_name(n) for n in state_space_data(lin).input_names]
    assert list(sys.output_labels) == [control_name(n) for n in lin.output_names]
    assert "wing_right/flap1" in sys.state_labels and "elevator" in sys.input_labels
    wn, zeta, poles = control.damp(sys, doprint=False)
    ours = eigen(lin).values
    assert poles.size == ours.size == lin.n
    floor = 1e-9 * np.abs(ours).max()  # the four zero eigenvalues (position, heading) are round-off about 0
    for lam in ours:
        assert np.min(np.abs(poles - lam)) <= max(1e-9 * abs(lam), floor), lam


def test_step_response_of_the_exported_model_is_flexsims_linear_run(trainer_ua):
    """A unit elevator step: python-control's step response of the exported model against flexsim's own linear
    time run of the same trim (exact first-order-hold discretization), every output at every sample."""
    control = pytest.importorskip("control")
    model, lin = trainer_ua
    j = list(lin.input_names).index("elevator")
    t = np.linspace(0.0, 3.0, 301)
    resp = control.step_response(to_control(lin), T=t, input=list(state_space_data(lin).input_names).index("elevator"))
    y_ctrl = np.asarray(resp.outputs)[:, 0, :] if np.ndim(resp.outputs) == 3 else np.asarray(resp.outputs)
    nu = len(lin.control_names)

    def du(tt):
        out = np.zeros((nu, np.size(tt)))
        out[j] = 1.0
        return out

    h = LinearSimulator(lin, 0.01).run(3.0, du, lambda tt: np.zeros((np.size(tt), len(lin.description.wind_names))))
    y_ours = (h.y - lin.point.y).T
    assert y_ours.shape == y_ctrl.shape
    checked = 0
    for k, name in enumerate(lin.output_names):
        peak = np.abs(y_ours[k]).max()
        if peak < 1e-10:  # lateral outputs of a symmetric input: zero up to round-off in both
            assert np.abs(y_ctrl[k]).max() < 1e-10, name
            continue
        assert np.abs(y_ctrl[k] - y_ours[k]).max() <= 1e-6 * peak, name
        checked += 1
    assert checked >= 10


def test_mat_and_npz_files_keep_names_and_matrices(trainer_ua, tmp_path):
    _, lin = trainer_ua
    d = state_space_data(lin)
    for write, read, name in ((write_mat, read_mat, "m.mat"), (write_npz, read_npz, "m.npz")):
        back = read(write(lin, tmp_path / name))
        for key in ("A", "B", "C", "D"):
            np.testing.assert_array_equal(getattr(back, key), getattr(d, key), err_msg=key)
        assert back.state_names == d.state_names and back.input_names == d.input_names
        assert back.output_names == d.output_names and back.view == "UA"
        assert back.speed_m_s == pytest.approx(60.0)


def test_scipy_state_space(trainer_ua):
    _, lin = trainer_ua
    ss = to_scipy(lin)
    A, B, C, D = lin.state_space()
    np.testing.assert_array_equal(ss.A, A)
    d = state_space_data(lin)  # the controls in the export's order, then the strip winds as the model's
    nu = len(lin.control_names)
    np.testing.assert_array_equal(ss.D, d.D)
    np.testing.assert_array_equal(ss.D[:, nu:], D[:, nu:])


def test_without_python_control_the_message_says_what_to_install(trainer_ua, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "control", None)
    with pytest.raises(ImportError, match=r"flexsim\[control\]"):
        to_control(trainer_ua[1])


def test_linearize_step_writes_the_models_it_names(tmp_path, root):
    (tmp_path / "trainer.toml").write_text((root / "tests" / "data" / "trainer.toml").read_text())
    (tmp_path / "s.toml").write_text('''title = "linear models"
aircraft = "trainer.toml"
[[step]]
kind = "linearize"
label = "lin"
aero = ["QS", "US"]
cases = ["UA", "QR", "CW:wing_right", "UA:sym"]
at_speeds = [55.0, 65.0]
altitudes = [0.0, 1000.0]
''')
    assert main(["run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    res = json.loads((tmp_path / "out" / "results.json").read_text())
    entries = res["linear_models"]
    assert len(entries) == 2 * 4 * 2 * 2
    keys = {"label", "case", "aero", "speed_m_s", "altitude_m", "n_states", "files"}
    assert all(keys <= set(e) for e in entries)
    for e in entries:
        npz = read_npz(tmp_path / "out" / e["files"]["npz"])
        mat = read_mat(tmp_path / "out" / e["files"]["mat"])
        assert npz.A.shape == (e["n_states"],) * 2 and mat.A.shape == npz.A.shape
        np.testing.assert_array_equal(mat.B, npz.B)
        assert npz.view == e["case"] and len(npz.state_names) == e["n_states"]
    qr = [e for e in entries if e["case"] == "QR"]
    assert all(e["n_states"] == 12 for e in qr)
    ua = {(e["aero"], e["speed_m_s"], e["altitude_m"]): e["n_states"] for e in entries if e["case"] == "UA"}
    sym = {(e["aero"], e["speed_m_s"], e["altitude_m"]): e["n_states"] for e in entries if e["case"] == "UA:sym"}
    assert all(sym[k] < ua[k] for k in ua)
