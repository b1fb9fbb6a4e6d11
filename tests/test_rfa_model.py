"""The doublet lattice's forces as the lag states of a linear model (linear/rfa_model.py): Roger's fit of
G T(ik) H on the model's coordinates, the p method, stability and linearize steps on it, against p-k on the same
lattice (scenarios/goland_wing_3d.toml: 165.107 m/s, 70.53 rad/s; divergence 326.3 m/s) and the steady limit."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from flexsim.aero.panels.gust import gust_forces
from flexsim.linear.export import read_mat, read_npz, to_control
from flexsim.linear.frequency import frequency_domain
from flexsim.linear.rfa_model import with_rational_fit
from flexsim.model.build import build_model
from flexsim.model.linearize import fitted_linearize, linearize, point_at
from flexsim.scenario.runner import run as run_scenario
from flexsim.spec import load_aircraft
from flexsim.structure.assembly import build_component

sys.path.insert(0, str(Path(__file__).parent))
from test_panels import _modal_panel_shapes  # noqa: E402 - the hand-made shapes of the numbers-only check

V, RHO = 165.0, 1.02
PK_FLUTTER, PK_OMEGA, PK_DIVERGENCE = 165.107, 70.53, 326.3  # goland_wing_3d.toml, doublet lattice, p-k


@pytest.fixture(scope="module")
def goland(goland_dlm):
    """Goland's wing with the doublet lattice (8 x 12 panels per half), the cantilever view at 165 m/s (V),
    1.02 kg/m^3 (RHO) with its coupling (conftest.goland_dlm, shared with test_dlm_model and test_dlm_time), and
    the same with the fit's lag states."""
    _, model, point, lin = goland_dlm
    return model, point, lin, with_rational_fit(lin)


def test_lag_states_are_typed_and_the_fit_reproduces_the_forces(goland):
    """4 lag roots (rfa.py's default rule over the part's k grid) x 8 coordinates (and 6 of the gust input)
    appended in the layout's lag group, each naming the coordinate it follows; the fit's error (max relative over
    the grid) is the first note and small; the fitted model's transfer q -> forces at i omega equals G T H
    (Z_q + i omega Z_qd) within that error."""
    model, point, lin, fl = goland
    fit = fl.aero_fit
    assert fl.n == lin.n + 38 and len(fit.states) == 38
    assert set(fl.states[lin.n:]) <= set(fl.layout.lag.tolist())
    coords = [s for s in fit.states if s.kind == "coordinate"]
    assert len(coords) == 32 and all(s.component == "wing" for s in coords)
    assert fit.states[0].follows == lin.state_names[0] and fit.states[0].name.endswith(".rfa_lag0")
    assert fl.state_groups().lag["wing"].size == 32  # the gust's lag states belong to no component
    assert 0 < fit.max_error < 0.05 and fl.notes[0].startswith("roger fit (4 lag roots")
    # harmonic response of the descriptor model: forces on the dynamic rows per unit q at s = i omega
    n, m = lin.n, lin.n // 2
    fd = frequency_domain(lin)
    b = fit.fit.b_ref
    for k in (0.1, 0.5, 1.0):
        om = k * V / b
        s = 1j * om
        Z = fd.Z(om)
        ref = Z[m:n, :m] + s * Z[m:n, m:n]
        # eliminate the lag states: x_l = (s I - J'_ll)^-1 J'_l,q' (s q); the fit's apparent mass -(E' - E)
        E, J = fl.E, fl.J
        lag, rates = n + np.arange(32), np.arange(m, n)
        xl = np.linalg.solve(s * np.eye(lag.size) - J[np.ix_(lag, lag)], J[np.ix_(lag, rates)] * s)
        dJ, apparent = J[:n, :n] - lin.J, -(E[:n, :n] - lin.E)
        got = dJ[m:, :m] + s * dJ[m:, m:] + s * s * apparent[m:, m:] + J[np.ix_(rates, lag)] @ xl
        assert np.abs(got - ref).max() <= 1.5 * fit.max_error * np.abs(ref).max(), k


def test_python_control_export_names_the_lag_states(goland):
    """The fitted model as a python-control system: its states include the lag states by name (with '/' for '.')
    and its poles are the state matrix's eigenvalues."""
    pytest.importorskip("control")
    _, _, lin, fl = goland
    sys_ = to_control(fl)
    names = [sys_.state_labels[i] for i in range(sys_.nstates)]
    assert sum("rfa_lag" in n for n in names) == 38 and sys_.ninputs == 1
    ev = np.sort_complex(np.linalg.eigvals(fl.state_matrix()))
    assert np.abs(np.sort_complex(sys_.poles()) - ev).max() <= 1e-9 * np.abs(ev).max()


def test_steady_limit_is_the_lattices_steady_stiffness(goland):
    """s -> 0: with the lag states at rest the fitted model's stiffness J' (rates' rows, coordinates' columns) is
    J0 + Z(0), the steady lattice's (the fit is exact at k = 0), to round-off."""
    _, _, lin, fl = goland
    m = lin.n // 2
    steady = lin.J + frequency_domain(lin).Z(0.0).real
    assert np.abs(fl.J[m:lin.n, :m] - steady[m:, :m]).max() <= 1e-12 * np.abs(steady[m:, :m]).max()


def test_gust_column_is_the_panels_delayed_downwash(root, goland):
    """The fitted model's gust input (w_g / U of an upward gust at the foremost collocation point): its forces
    through the point map and the symmetric reduction, G Qjj(k) w_g(k), equal half the whole wing's
    Phi^T diag(A) Qjj w_g from the component's eigenfunctions (gust.py, each panel's normalwash delayed by
    (x_0 - x_j) / U) at k = 0.2 and 1; and the fitted model's transfer from the gust input to the forces (its gust
    lag states eliminated) is that within 1.5 times the gust fit's error, which is reported."""
    model, point, lin, fl = goland
    spec = load_aircraft(root / "aircraft/goland_wing.toml")
    part = model.aero_parts[0]
    (c,) = lin.couplings
    lat, tables = part.lattice, part.tables
    comp = spec.component("wing")
    shapes = _modal_panel_shapes(comp, build_component(comp, spec).frame, lat)
    q = 0.5 * RHO * V * V
    n, m, b = lin.n, lin.n // 2, tables.b_ref
    gfit = fl.aero_fit.gust_fit
    assert fl.input_names[-1] == "gust_angle" and 0 < gfit.error.max < 0.1
    assert "gust column: max relative error" in fl.notes[0]
    lag = np.array([i for i, st in enumerate(fl.aero_fit.states) if st.kind == "gust"]) + n
    assert lag.size == 6
    for k in (0.2, 1.0):
        om = k * V / b
        ref = 0.5 * q * gust_forces(lat, shapes, tables.dl.qjj(0.0, k), k, b, tables.x_gust)[:, 0]
        got = c.G[m:] @ (tables.qjj(0.0, k) @ c.transfer.gust_normalwash(k))  # the reduced Qjj at k (no grid)
        assert np.abs(got - ref).max() < 1e-12 * np.abs(ref).max(), k
        s = 1j * om
        J = fl.J
        y = np.linalg.solve(s * np.eye(lag.size) - J[np.ix_(lag, lag)], fl.B_w[lag, -1])
        fitted = fl.B_w[m:n, -1] + J[np.ix_(range(m, n), lag)] @ y
        assert np.abs(fitted - got).max() <= 1.5 * gfit.error.max * np.abs(got).max(), k


@pytest.fixture(scope="module")
def goland_p(root, tmp_path_factory):
    """Goland's wing with the doublet lattice at 1.02 kg/m^3 in a scenario: the p method (state space of the fit)
    beside p-k over the flutter range, the p method over the divergence range, a stability and a linearize step
    (about 40 s on a loaded machine: three sweeps of linearizations, each with its fit)."""
    out = tmp_path_factory.mktemp("goland_p")
    text = f"""title = "Goland, doublet lattice, p method"
aircraft = "{(root / 'aircraft/goland_wing.toml').as_posix()}"
[[step]]
kind = "flutter"
label = "flutter"
aero_theory = "dlm"
case = "CW:wing"
aero = ["US"]
methods = ["p", "pk"]
speeds = {{min = 150.0, max = 180.0, n = 7}}
density = 1.02
[[step]]
kind = "flutter"
label = "divergence"
aero_theory = "dlm"
case = "CW:wing"
aero = ["US"]
methods = ["p"]
speeds = {{min = 310.0, max = 340.0, n = 4}}
density = 1.02
[[step]]
kind = "stability"
label = "eigenvalues"
aero_theory = "dlm"
case = "CW:wing"
at_speeds = [165.0]
density = 1.02
[[step]]
kind = "linearize"
label = "linear model"
aero_theory = "dlm"
cases = ["CW:wing"]
at_speeds = [165.0]
density = 1.02
"""
    path = out / "goland_p.toml"
    path.write_text(text)
    run_scenario(path, out / "run", figures=False)
    return out / "run", json.loads((out / "run/results.json").read_text())


def _one(res, category, step, method=None):
    (e,) = [e for e in res[category] if e["step"] == step and (method is None or e["method"] == method)]
    return e


def test_p_method_on_the_fit_is_p_k(goland_p):
    """The p method on the fitted state space flutters within 1 % of p-k on the same lattice (165.107 m/s,
    70.53 rad/s) and diverges where p-k's static problem does (326.3 m/s: the steady stiffness is exact), and its
    entries carry the fit's error."""
    _, res = goland_p
    assert not res["failures"], res["failures"]
    p, pk = _one(res, "flutter", "flutter", "p"), _one(res, "flutter", "flutter", "pk")
    assert pk["speed_m_s"] == pytest.approx(PK_FLUTTER, rel=1e-3)
    assert p["speed_m_s"] == pytest.approx(pk["speed_m_s"], rel=0.01)
    assert p["frequency_rad_s"] == pytest.approx(pk["frequency_rad_s"], rel=0.01)
    fit = p["aero_fit"]
    assert fit["fit"] == "roger" and len(fit["lag_roots"]) == 4 and 0 < fit["max_relative_error"] < 0.05
    assert p["note"].startswith("roger fit") and "aero_fit" not in pk
    d = _one(res, "divergence", "divergence", "p")
    assert d["speed_m_s"] == pytest.approx(PK_DIVERGENCE, rel=1e-3)
    # the same relative error at every speed of one Mach number (the forces scale with the dynamic pressure)
    assert d["aero_fit"]["max_relative_error"] == pytest.approx(fit["max_relative_error"], rel=1e-9)


def test_stability_and_export_of_the_fit(goland_p):
    """The stability step's eigenvalues (the fit's 38 lag states beside [q; q']: 32 of the coordinates, 6 of the
    gust input) with the fit in the entry; the linearize step's .npz holds the lag states by name, the gust input
    and the same eigenvalues."""
    out, res = goland_p
    st = _one(res, "stability", "eigenvalues")
    assert st["n_states"] == 54 and st["aero_fit"]["n_lag_states"] == 38
    lm = _one(res, "linear_models", "linear model")
    assert lm["n_states"] == 54 and lm["aero_fit"] == st["aero_fit"]
    assert st["aero_model"] == lm["aero_model"] == "doublet lattice (parabolic) + roger4"
    d = read_npz(out / lm["files"]["npz"])
    assert sum(".rfa_lag" in n for n in d.state_names) == 38 and d.A.shape == (54, 54)
    assert d.input_names == ("gust_angle",) and d.B.shape == (54, 1)
    m = read_mat(out / lm["files"]["mat"])
    assert m.state_names == d.state_names and np.array_equal(m.A, d.A)
    ev = np.sort_complex(np.linalg.eigvals(d.A))
    ref = np.sort_complex(np.array([complex(*z) for z in st["eigenvalues"]]))
    assert np.abs(ev - ref).max() <= 1e-8 * np.abs(ref).max()


def test_fitted_linearize_of_strips_is_linearize(root):
    """A model whose loads are all in its residual (strips) has no fit: fitted_linearize is linearize."""
    spec = load_aircraft(root / "aircraft/goland_wing.toml")
    model = build_model(spec, aero="qs")
    x = np.zeros(model.layout.n)
    x[model.layout.groups["V"]] = [V, 0.0, 0.0]
    point = point_at(model, x, p=(RHO, 1.0, 0.0))
    a, b = fitted_linearize(model, point, "CW:wing", outputs=False), linearize(model, point, "CW:wing", outputs=False)
    assert b.aero_fit is None and np.array_equal(a.J, b.J) and a.n == b.n


def test_fit_without_rate_terms_recovers_its_own_form():
    """rfa.fit_roger with order 0 (the input columns: no p, p^2 terms) recovers a Q(ik) of exactly the form
    A0 + sum A_l ik / (ik + beta_l) to round-off, and leaves A1 = A2 = 0; order 2 on the same data is as exact."""
    from flexsim.linear.rfa import fit_roger, roger_basis

    k = np.linspace(0.0, 2.0, 9)
    beta = np.array([0.1, 0.5, 2.0])
    rng = np.random.default_rng(0)
    A = rng.normal(size=(6, 2, 3))
    A[1:3] = 0.0
    q = np.tensordot(roger_basis(1j * k, beta), A, axes=(-1, 0))
    for order in (0, 2):
        fit = fit_roger(k, q, 1.0, beta, order=order)
        assert np.abs(fit.A - A).max() < 1e-9 and fit.error.max < 1e-9
    assert np.all(fit_roger(k, q + 0.1j * k[:, None, None], 1.0, beta, order=0).A[1:3] == 0.0)


def test_control_column_of_the_fit(root, tmp_path):
    """A flap on Goland's outer half (effectiveness 0.5): the fitted model's control input drives its own lag
    states (u itself: the model has no u'), and its transfer from the flap to the forces, lag states eliminated,
    equals G Qjj(k) H_u (the lattice's deflected normals, tests/test_dlm_model.py) within 1.5 times the control
    fit's error; at s = 0 it is the steady lattice's G Qjj(0) H_u exactly."""
    text = (root / "aircraft/goland_wing.toml").read_text() + """
  [[component.control]]
  name = "flap"
  input = "flap"
  s_start = 3.048
  s_end = 6.096
  effectiveness = 0.5
"""
    path = tmp_path / "goland_flap.toml"
    path.write_text(text)
    model = build_model(load_aircraft(path), theory="dlm")
    x = np.zeros(model.layout.n)
    x[model.layout.groups["V"]] = [V, 0.0, 0.0]
    lin = linearize(model, point_at(model, x, p=(RHO, 1.0, 0.0)), "CW:wing", outputs=False, circulatory=True)
    fl = with_rational_fit(lin)
    (c,) = lin.couplings
    cfit = fl.aero_fit.control_fit
    assert cfit is not None and 0 < cfit.error.max < 0.1 and "control columns" in fl.notes[0]
    lag = n_of = np.array([i for i, st in enumerate(fl.aero_fit.states) if st.kind == "control"]) + lin.n
    assert lag.size == 6 and all(fl.aero_fit.states[i - lin.n].follows == "flap" for i in n_of)
    tables, m, n = model.aero_parts[0].tables, lin.n // 2, lin.n
    J, Bu = fl.J, fl.B_u
    for k in (0.0, 0.3, 1.0):
        s = 1j * k * V / tables.b_ref
        ref = c.G[m:] @ (tables.qjj(0.0, k) @ c.H_u[:, 0])
        y = np.linalg.solve(s * np.eye(lag.size) - J[np.ix_(lag, lag)], Bu[lag, 0])
        got = Bu[m:n, 0] + J[np.ix_(range(m, n), lag)] @ y
        tol = 1e-12 if k == 0 else 1.5 * cfit.error.max
        assert np.abs(got - ref).max() <= tol * np.abs(ref).max(), k
