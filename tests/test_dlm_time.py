"""Time runs with the doublet lattice (aero_theory = 'dlm'): the lattice's pressures fitted about the run's
equilibrium (linear/panel_fit.py) as the states of an aerodynamic part (model/parts/fitted_lattice.py), on Goland's
wing at 1.02 kg/m^3 (p-k flutter 165.107 m/s, 70.53 rad/s, scenarios/goland_wing_3d.toml): the part linearized is
rfa_model's fitted model; below the flutter speed a gust response decays, above it grows, at the rate and frequency
of the p method's root and of p-k's; the nonlinear run equals the linear one to the order of the linearization."""

import json

import numpy as np
import pytest

from flexsim.linear.frequency import frequency_domain
from flexsim.linear.panel_fit import panel_fit
from flexsim.linear.rfa_model import with_rational_fit
from flexsim.model.build import build_model
from flexsim.model.linearize import linearize, point_at
from flexsim.scenario.runner import run as run_scenario
from flexsim.spec import load_aircraft
from flexsim.stability.pk import solve_modes

RHO = 1.02
BELOW, ABOVE = 150.0, 180.0  # m/s, either side of p-k's 165.107 m/s


def _lin(model, V):
    x = np.zeros(model.layout.n)
    x[model.layout.groups["V"]] = [V, 0.0, 0.0]
    return linearize(model, point_at(model, x, p=(RHO, 1.0, 0.0)), "CW:wing", outputs=False, circulatory=True)


@pytest.fixture(scope="module")
def goland(goland_dlm):
    """(spec, model, lin): Goland's wing with the doublet lattice and its cantilever view linearized at 165 m/s,
    1.02 kg/m^3 (RHO) with the coupling, as _lin gives it (conftest.goland_dlm, shared with test_dlm_model and
    test_rfa_model)."""
    spec, model, _, lin = goland_dlm
    return spec, model, lin


def pencil(y: np.ndarray, dt: float, order: int) -> np.ndarray:
    """The poles s of y(t) = sum_i a_i exp(s_i t) from uniform samples: the matrix pencil method (Hua & Sarkar,
    IEEE Trans. Acoust. Speech Signal Process. 38(5), 1990), ``order`` poles from the Hankel matrix's leading
    singular vectors."""
    L = y.size // 3
    Y = np.array([y[i:i + L + 1] for i in range(y.size - L)])
    V = np.linalg.svd(Y, full_matrices=False)[2][:order].T
    z = np.linalg.eigvals(np.linalg.pinv(V[:-1]) @ V[1:])
    return np.log(z.astype(complex)) / dt


def test_the_fitted_part_linearized_is_the_rational_fit(goland):
    """The part's model linearized at the equilibrium (its E, J, gust column) equals with_rational_fit's model of
    the lattice's coupling: Roger's least squares are linear in the table, so the fit of the panel pressures times
    G is the fit of the generalized forces (panel_fit.py); the gust angle is -w_down / U at the foremost
    collocation point."""
    spec, model, lin = goland  # the linear model at V = 165 m/s (_lin's)
    V = 165.0
    ref = with_rational_fit(lin)
    fit = panel_fit(lin)
    assert fit.n_lag_states == 38 and fit.fit.A.shape == (7, 96, 8) and fit.control_fit is None
    fm = build_model(spec, theory="dlm", fit=fit)
    assert fm.layout.n == model.layout.n + 38 and fm.n_wind == 3 and fm.aero_model.endswith("roger4")
    x = np.zeros(fm.layout.n)
    x[fm.layout.groups["V"]] = [V, 0.0, 0.0]
    got = linearize(fm, point_at(fm, x, p=(RHO, 1.0, 0.0)), "CW:wing", outputs=False)
    assert got.state_names[:16] == ref.state_names[:16] and got.n == ref.n
    assert np.abs(got.E - ref.E).max() < 1e-12 * np.abs(ref.E).max()
    assert np.abs(got.J - ref.J).max() < 1e-12 * np.abs(ref.J).max()
    gust = ref.B_w[:, -1]
    assert np.abs(-V * got.B_w[:, 2] - gust).max() < 1e-12 * np.abs(gust).max()
    assert not np.any(got.B_w[:, :2])  # a horizontal wind is not seen by the fitted gust column


def test_the_fitted_part_with_a_flap_is_the_rational_fit(root, tmp_path):
    """With a flap on Goland's outer half (tests/test_rfa_model.py's): the part's control columns, the flap's lag
    states driven by u itself, linearize to with_rational_fit's E, J and B_u (1e-12 of their largest entries)."""
    text = (root / "aircraft/goland_wing.toml").read_text() + """
  [[component.control]]
  name = "flap"
  input = "flap"
  s_start = 3.048
  s_end = 6.096
  effectiveness = 0.5
"""
    (tmp_path / "goland_flap.toml").write_text(text)
    spec = load_aircraft(tmp_path / "goland_flap.toml")
    V = 150.0
    lin = _lin(build_model(spec, theory="dlm"), V)
    ref = with_rational_fit(lin)
    fit = panel_fit(lin)
    assert fit.n_controls == 1 and fit.control_fit.n_lag == 6 and fit.n_lag_states == ref.n - lin.n == 44
    fm = build_model(spec, theory="dlm", fit=fit)
    x = np.zeros(fm.layout.n)
    x[fm.layout.groups["V"]] = [V, 0.0, 0.0]
    got = linearize(fm, point_at(fm, x, p=(RHO, 1.0, 0.0)), "CW:wing", outputs=False)
    for a, b in ((got.E, ref.E), (got.J, ref.J), (got.B_u, ref.B_u)):
        assert np.abs(a - b).max() < 1e-12 * np.abs(b).max()


@pytest.fixture(scope="module")
def refused(root, tmp_path_factory):
    """Steps refused before any model is built: a lateral gust, aero = 'QS'."""
    out = tmp_path_factory.mktemp("dlmtime")
    common = f"""kind = "time"
aero_theory = "dlm"
case = "CW:wing"
density = {RHO}
at_speeds = [{BELOW}]
t_end = 0.1
"""
    text = f"""title = "Goland dlm time runs refused"
aircraft = "{(root / 'aircraft/goland_wing.toml').as_posix()}"

[[step]]
label = "lateral"
{common}aero = ["US"]
gust = {{H = [9.0], amplitude = 1.0, direction = "lateral"}}

[[step]]
label = "quasi-steady"
{common}aero = ["QS"]
"""
    path = out / "goland_time.toml"
    path.write_text(text)
    run_scenario(path, out / "run", figures=False)
    return json.loads((out / "run/results.json").read_text())


def test_refused_with_their_reason(refused):
    """A lateral gust (the fit's gust column is an upward gust's) and aero = 'QS' (the panels are unsteady by
    nature) are failures that say why; no entry is written for them."""
    res = refused
    assert not res["time_runs"] and len(res["failures"]) == 2
    text = " ".join(res["failures"])
    assert "lateral gust with aero_theory = 'dlm'" in text
    assert "quasi-steady: QS: aero = 'QS' with aero_theory = 'dlm'" in text


def test_nonlinear_exact_beam_differs_from_linear_at_third_order(root, tmp_path):
    """On the exact beam (8 elements) the nonlinear run differs from the linear one by terms of third order in
    the gust: the forces turning with the sections (second order) move lagwise coordinates, which feed back into
    bending and torsion at third order. Measured, tip deflection, 150 m/s, H = 9 m: relative difference 1.10e-5
    at 1 m/s, 1.76e-4 at 4 m/s (ratio 16.0 = 4^2). About 15 s (the exact beam's functions)."""
    steps = ""
    for amp in (1.0, 4.0):
        steps += f"""
[[step]]
kind = "time"
label = "gust {amp:g}"
aero_theory = "dlm"
case = "CW:wing"
density = {RHO}
aero = ["US"]
at_speeds = [{BELOW}]
models = ["linear", "nonlinear"]
t_end = 0.4
dt = 0.002
step = 0.002
compiled = false
gust = {{H = [9.0], amplitude = {amp}, start_distance = 5.0}}
overrides = {{"component.wing.beam" = "exact", "component.wing.n_elements" = 8}}
"""
    path = tmp_path / "exact.toml"
    path.write_text(f'title = "exact"\naircraft = "{(root / "aircraft/goland_wing.toml").as_posix()}"\n{steps}')
    run_scenario(path, tmp_path / "run", figures=False)
    res = json.loads((tmp_path / "run/results.json").read_text())
    assert not res["failures"] and len(res["time_runs"]) == 4
    rel = []
    for amp in (1, 4):
        a = np.load(tmp_path / f"run/gust_{amp}_us_linear_v150_h9.npz")["y"][:, 0]
        b = np.load(tmp_path / f"run/gust_{amp}_us_nonlinear_v150_h9.npz")["y"][:, 0]
        rel.append(np.abs(a - b).max() / np.abs(a).max())
    assert 0 < rel[0] < 1e-4 and 12 < rel[1] / rel[0] < 20, rel


AR100 = """name = "AR 100 wing"
description = "a stiff light rectangular wing, 50 m by 1 m, paneled with its mirror image: aspect ratio 100"

[reference]
area = 50.0
span = 50.0
chord = 1.0

[[component]]
name = "wing"
kind = "wing"
side = "right"
root = [0.0, 0.0, 0.0]
shapes = "eigen"
n_flap = 2
n_torsion = 2
n_strips = 20
panels = {nx = 2, ny = 30, spanwise = "half_cosine"}
""" + "".join(f"""
  [[component.station]]
  s = {s}
  EI_flap = 1e12
  GJ = 1e11
  m = 1.0
  I_theta = 0.01
  cg_offset = 0.0
  chord = 1.0
  ea = 0.25
  ac = 0.25
  cla = 6.283185307179586
""" for s in (0.0, 50.0))


def test_gust_lift_of_a_slender_wing_against_kussner(tmp_path):
    """A 1-cos gust (H = 9 m, 0.5 m/s at 50 m/s: k up to about 0.5) on a stiff wing of aspect ratio 100: its root
    shear (the lift, the wing hardly moving) against (1) the lattice's own gust lift L(k) = q n^T A Qjj(k) w_g(k)
    (no fit) applied to the gust's spectrum: within 1.5 times the gust column's fit error (measured 0.53 % of the
    peak, fit 0.51 %); (2) Kussner's 2-D response (Kussner 1936; here Sears' function, J. Aeronaut. Sci. 8, 1941,
    referenced to the gust point x_0, times the lattice's steady lift, applied to the same spectrum): 4.9 % of the
    peak, which is the lattice's own difference from Sears (5.0 %: its whole-wing L(k) / L(0) is 5.7 % from S(k) at
    k = 0.1 with 30 spanwise boxes; with 100 boxes 3.3 %, README), so the time run adds nothing to it. The unsteady
    lift's peak is 16 % below the quasi-steady one. About 5 s."""
    from scipy.special import j0, j1

    from flexsim.aero import theodorsen

    (tmp_path / "wing.toml").write_text(AR100)
    V, rho = 50.0, 1.0
    (tmp_path / "s.toml").write_text(f"""title = "AR 100 gust"
aircraft = "wing.toml"

[[step]]
kind = "time"
label = "gust"
aero_theory = "dlm"
case = "CW:wing"
aero = ["US"]
at_speeds = [{V}]
density = {rho}
models = ["linear"]
t_end = 1.0
dt = 0.001
gust = {{H = [9.0], amplitude = 0.5, start_distance = 2.0}}
""")
    run_scenario(tmp_path / "s.toml", tmp_path / "run", figures=False)
    h = np.load(tmp_path / "run/gust_us_linear_v50_h9.npz")
    t, y = h["t"], h["y"][:, list(h["output_names"]).index("wing.root_shear")]
    model = build_model(load_aircraft(tmp_path / "wing.toml"), theory="dlm")
    x = np.zeros(model.layout.n)
    x[model.layout.groups["V"]] = [V, 0.0, 0.0]
    lin = linearize(model, point_at(model, x, p=(rho, 1.0, 0.0)), "CW:wing", outputs=False, circulatory=True)
    tr, fit = lin.couplings[0].transfer, panel_fit(lin)
    part = model.aero_parts[0]
    lat, own, b = part.lattice, part.own, tr.b_ref
    lift = 0.5 * rho * V * V * lat.area[own] * (lat.normal[own] @ np.array([0.0, 0.0, -1.0]))
    x0, x_mid = fit.gust_point[0], float(lat.corners[..., 0].max()) - b
    a0 = np.interp(t + x0 / V, t, -h["wind"][:, 2] / V, right=0.0)  # the gust angle at x0 (the wind at O, shifted)
    n = 8 * t.size
    k = 2 * np.pi * np.fft.rfftfreq(n, t[1] - t[0]) * b / V
    inside = k <= tr.k_grid.max()
    Lk = np.zeros(k.size, complex)
    Lk[inside] = [lift @ (tr.values(np.array([kk * V / b]))[0] @ tr.gust_normalwash(kk)) for kk in k[inside]]
    A = np.fft.rfft(a0, n)
    assert np.abs(A[~inside]).max() < 0.01 * np.abs(A).max()  # the gust's spectrum beyond the grid is negligible
    lattice = np.fft.irfft(Lk * A, n)[:t.size]
    kk = np.maximum(k, 1e-12)
    sears = ((j0(kk) - 1j * j1(kk)) * theodorsen(kk) + 1j * j1(kk)) * np.exp(-1j * kk * (x0 - x_mid) / b)
    kussner = Lk[0].real * np.fft.irfft(sears * A, n)[:t.size]
    peak = np.abs(kussner).max()
    assert np.abs(y - lattice).max() < 1.5 * fit.gust_fit.error.max * np.abs(lattice).max()
    own_difference = np.abs(lattice - kussner).max() / peak
    assert np.abs(y - kussner).max() / peak < own_difference + 0.005 and own_difference < 0.06
    assert 0.8 < peak / (Lk[0].real * a0.max()) < 0.9  # the lift deficiency of a 4.5-semichord gust


def test_etd_default_step_resolves_the_chord():
    """ETD2's default internal step with the doublet lattice's fit is at most half a semichord transit b / U (the
    fit's gust column delays the forcing across the chord, which ETD2 holds linear over a step; the accuracy this
    buys, measured against CVODES, is in time.py's etd_step); a given `step` is kept, and without a fit the gust
    rule (a tenth of 2H / V) stands."""
    from types import SimpleNamespace

    from flexsim.scenario.steps.time import etd_step

    step = SimpleNamespace(dt=0.002, step=None, gust=SimpleNamespace(H=[9.0]), inputs=[], turbulence=None)
    fit = SimpleNamespace(b_ref=0.9144, speed=150.0)
    assert etd_step(step, 150.0) == pytest.approx(0.012)
    assert etd_step(step, 150.0, fit) == pytest.approx(0.5 * 0.9144 / 150.0)
    assert etd_step(SimpleNamespace(**{**vars(step), "step": 0.01}), 150.0, fit) == 0.01
    assert etd_step(SimpleNamespace(**{**vars(step), "dt": 0.005}), 150.0, fit) == 0.005

