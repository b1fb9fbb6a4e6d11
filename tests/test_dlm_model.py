"""The doublet lattice as the frequency-domain aerodynamics of a linear model (model/parts/doublet_lattice.py,
aero/panels/transfer.py): its generalized forces on the model's coordinates from the point map against the
numbers-only path and the steady vortex lattice, its grids, Goland's wing against the published 3-D flutter
points, and the steps it refuses."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from flexsim.aero.panels.gaf import generalized_forces
from flexsim.aero.panels.lattice import PanelLayout, aircraft_lattice
from flexsim.aero.panels.transfer import MACH_STEP, PanelTables
from flexsim.aero.panels.vlm import VortexLattice
from flexsim.errors import AnalysisError, OutsideRange
from flexsim.linear.frequency import frequency_domain
from flexsim.linear.rfa_model import with_rational_fit
from flexsim.model.build import build_model
from flexsim.model.linearize import linearize, point_at
from flexsim.scenario.runner import run as run_scenario
from flexsim.spec import load_aircraft
from flexsim.stability.pk import solve_modes
from flexsim.structure.assembly import build_component

sys.path.insert(0, str(Path(__file__).parent))
from test_dlm_time import ABOVE, BELOW, pencil  # noqa: E402 - the matrix pencil of the time runs' roots
from test_panels import _modal_panel_shapes  # noqa: E402 - the hand-made shapes of the numbers-only check

V, RHO, B = 165.0, 1.02, 0.9144


@pytest.fixture(scope="module")
def goland(goland_dlm):
    """Goland's wing with the doublet lattice (8 x 12 panels per half, the file's default layout), linearized
    at 165 m/s (V), 1.02 kg/m^3 (RHO) in the cantilever view (conftest.goland_dlm, shared with test_dlm_time and
    test_rfa_model)."""
    spec, model, _, lin = goland_dlm
    return spec, model, lin


def _harmonic(fd, omega, n):
    """The generalized forces of harmonic motion q e^{i omega t}: Z_q + i omega Z_qd on the dynamic rows."""
    Z = fd.Z(omega)
    return Z[n:, :n] + 1j * omega * Z[n:, n:]


def test_generalized_forces_from_the_point_map_are_the_hand_made_ones(goland):
    """G Qjj H of the linearization (the point map's panel motion, one half, the image by symmetry) equals half
    the whole wing's Phi^T diag(A) Qjj (W0 + i k / b W1) from the component's eigenfunctions (gaf.py) at every
    node of the k grid, to round-off."""
    spec, model, lin = goland
    part = model.aero_parts[0]
    lat, fd = part.lattice, frequency_domain(lin)
    c = spec.component("wing")
    shapes = _modal_panel_shapes(c, build_component(c, spec).frame, lat)
    q = 0.5 * RHO * V * V
    for k in part.tables.k_grid:
        ref = 0.5 * q * generalized_forces(lat, shapes, part.tables.dl.qjj(0.0, k), k, B)
        got = _harmonic(fd, k * V / B, 8)
        assert np.abs(got - ref).max() < 1e-12 * np.abs(ref).max(), k


def test_low_frequency_limit_is_the_vortex_lattice(goland):
    """k -> 0: the doublet lattice's aerodynamic operator on the model's coordinates (displacements and rates)
    tends to the steady vortex lattice's (vlm.py, PanelAero's VLM), G Qjj_VLM H, within 1e-6 (on the grid's
    first interval, linear in k)."""
    _, model, lin = goland
    part = model.aero_parts[0]
    (c,) = lin.couplings
    fd = frequency_domain(lin)
    steady = c.G @ part.tables.reduce(VortexLattice(part.lattice).qjj(0.0)) @ c.H
    err = [np.abs(fd.Z(k * V / B) - steady).max() / np.abs(steady).max() for k in (1e-5, 1e-7)]
    assert err[1] < 1e-6 and err[1] < 0.02 * err[0]
    assert np.abs(fd.Z(0.0) - steady).max() <= 1e-12 * np.abs(steady).max()


def test_grids_interpolation_and_limits(root):
    """The Mach grid's cubic between nodes (M 0.33 between 0.30 and 0.35) at a node of the k grid and, with the k
    spline, between two, against lattices computed there (4 x 6 per half), each node once; beyond the k grid's
    limit a frequency is refused."""
    lat = aircraft_lattice(load_aircraft(root / "aircraft/goland_wing.toml"), {"wing": PanelLayout(4, 6)},
                           mirrored=["wing"])
    tab = PanelTables(lat, B)
    assert tab.k_max == pytest.approx(0.5 * B / (1.8288 / 4))
    node = tab.k_grid[2]
    exact = tab.qjj(0.33, node)
    assert np.abs(tab.at(0.33)(node) - exact).max() < 2e-5 * np.abs(exact).max()  # Mach cubic: 2.5e-6
    mid = 0.5 * (tab.k_grid[3] + tab.k_grid[4])
    exact = tab.qjj(0.33, mid)
    assert np.abs(tab.at(0.33)(mid) - exact).max() < 1e-3 * np.abs(exact).max()  # with the k spline: 1.1e-4
    assert len(tab._nodes) == 4 and set(tab._nodes) == {5, 6, 7, 8}  # M = 0.25 ... 0.40: each once
    assert tab.at(0.35) is tab._nodes[7] and MACH_STEP == 0.05
    from flexsim.aero.panels.transfer import DoubletLatticeTransfer

    tr = DoubletLatticeTransfer(tab, np.array([100.0]), np.array([0.35]))
    with pytest.raises(OutsideRange, match="beyond the doublet lattice's grid"):
        tr.values(np.array([1.01 * tr.omega_max]))


def test_mach_number_is_the_flight_mach_number(goland):
    """The panels' Mach number at a speed: the flight Mach number V / a(h) (standard atmosphere) with a
    compressibility model, 0 with 'none' (Goland's file, as the strips' factor is 1 there)."""
    from dataclasses import replace

    from flexsim.atmosphere import speed_of_sound
    from flexsim.model.parts.doublet_lattice import DoubletLatticePart
    from flexsim.spec.types import Compressibility

    spec, model, lin = goland
    assert model.aero_parts[0].mach(V, 0.0) == 0.0 and lin.couplings[0].transfer.mach[0] == 0.0
    pg = DoubletLatticePart(replace(spec, compressibility=Compressibility("prandtl_glauert")), None)
    assert pg.mach(V, 3000.0) == pytest.approx(V / float(speed_of_sound(3000.0)), rel=1e-14)


def test_a_loaded_equilibrium_is_refused(goland):
    """At incidence the panels carry steady pressures the model does not hold: refused, not ignored."""
    _, model, _ = goland
    x = np.zeros(model.layout.n)
    x[model.layout.groups["V"]] = [V * np.cos(0.02), 0.0, V * np.sin(0.02)]
    with pytest.raises(AnalysisError, match="steady normalwash reaches 0.02"):
        linearize(model, point_at(model, x, p=(RHO, 1.0, 0.0)), "CW:wing", outputs=False, circulatory=True)


@pytest.fixture(scope="module")
def goland_3d_run(root, tmp_path_factory):
    """scenarios/goland_wing_3d.toml run in-process (strips and doublet lattice, p-k and V-g, and the doublet
    lattice's gust time runs; about 13 s): its folder and results."""
    out = tmp_path_factory.mktemp("goland3d")
    run_scenario(root / "scenarios/goland_wing_3d.toml", out, figures=False)
    return out, json.loads((out / "results.json").read_text())


@pytest.fixture(scope="module")
def goland_3d(goland_3d_run):
    return goland_3d_run[1]


def _flutter(res, theory, method):
    (e,) = [e for e in res["flutter"] if e["aero_theory"] == theory and e["method"] == method]
    return e


def test_goland_wing_3d_doublet_lattice_against_the_published_3d_values(goland_3d):
    """Goland's wing at 1.02 kg/m^3, doublet lattice 8 x 12 per half, p-k: Murua, Palacios & Graham 2012 (UVLM)
    165.0 m/s, 10.98 Hz; SHARPy's UVLM 165.8 m/s, 69.25 rad/s; Wang 1999 163.8 m/s: 165 m/s within 3 %, 69 rad/s
    within 5 %. V-g agrees with p-k; the strips in the same scenario give 147.0 m/s."""
    pk, vg = _flutter(goland_3d, "dlm", "pk"), _flutter(goland_3d, "dlm", "vg")
    assert pk["speed_m_s"] == pytest.approx(165.0, rel=0.03) and pk["frequency_rad_s"] == pytest.approx(69.0, rel=0.05)
    assert pk["aero_model"] == "doublet lattice"
    assert vg["speed_m_s"] == pytest.approx(pk["speed_m_s"], rel=1e-5)
    assert vg["frequency_rad_s"] == pytest.approx(pk["frequency_rad_s"], rel=1e-5)
    strips = _flutter(goland_3d, "strip", "pk")
    assert strips["speed_m_s"] == pytest.approx(147.0, abs=0.05) and strips["aero_model"] == "theodorsen"
    assert _flutter(goland_3d, "strip", "vg")["speed_m_s"] == pytest.approx(strips["speed_m_s"], rel=1e-5)
    assert not goland_3d.get("failures")
    # the grid (k <= 2) follows the first bending and torsion from 120 m/s, the modes above 236 rad/s (more than 3
    # times the flutter frequency) from where it reaches them, and leaves none out below k = 1.5 at 250 m/s
    cov = pk["aero_coverage"]
    assert cov["k_max"] == pytest.approx(2.0, rel=1e-12) and not cov["suspect_modes"]
    assert min(m["frequency_rad_s"] for m in cov["late_modes"]) > 3 * pk["frequency_rad_s"]
    assert all(e["aero_theory"] in ("strip", "dlm") for kind in ("flutter", "divergence") for e in goland_3d[kind])


def test_steps_that_need_a_state_space_are_refused(root, tmp_path):
    """QS and a static step with the doublet lattice, a correction step on a free aircraft: failure entries naming
    what is missing (the p method and stability steps run on the fitted state space: tests/test_rfa_model.py)."""
    text = f"""title = "refusals"
aircraft = "{(root / 'aircraft/goland_wing.toml').as_posix()}"
[[step]]
kind = "flutter"
label = "p"
aero_theory = "dlm"
case = "CW:wing"
aero = ["QS"]
methods = ["p", "vg"]
speeds = {{min = 100.0, max = 110.0, n = 2}}
[[step]]
kind = "static"
label = "static"
aero_theory = "dlm"
case = "CW:wing"
at_speeds = [100.0]
"""
    path = tmp_path / "refusals.toml"
    path.write_text(text)
    run_scenario(path, tmp_path / "out", figures=False)
    res = json.loads((tmp_path / "out/results.json").read_text())
    messages = res["failures"]
    assert sum("aero = 'QS' with aero_theory = 'dlm'" in m for m in messages) == 2  # p and V-g
    assert any("a static step with aero_theory = 'dlm' is not available" in m for m in messages)
    assert len(messages) == 3 and not any("internal error" in m for m in messages)
    from types import SimpleNamespace

    from flexsim.errors import NotAvailable
    from flexsim.scenario.aero import check_theory

    # a correction step's curves at fixed Mach numbers: clamped (tests/test_dlm_correction.py), not free aircraft
    check_theory(SimpleNamespace(kind="correction", aero_theory="dlm"), SimpleNamespace(rigid=None))
    with pytest.raises(NotAvailable, match="a correction step with aero_theory = 'dlm' on a free aircraft"):
        check_theory(SimpleNamespace(kind="correction", aero_theory="dlm"), SimpleNamespace(rigid=object()))
    check_theory(SimpleNamespace(kind="correction", aero_theory="strip"))


def test_static_divergence_of_pk_is_that_of_vg(goland):
    """Divergence with the doublet lattice: p-k's (the first zero of det(K^-1 K_s(V)) on the speeds, refined by
    brentq, K_s from the linear models at every speed) equals V-g's static problem (K + V^2 Z0 singular at the
    reference speed, a generalized eigenproblem), to the root finder's tolerance."""
    import scipy.linalg as sla

    from flexsim.stability.flutter import _static_divergence_fd
    from flexsim.stability.vg import second_order

    _, model, lin = goland

    def fd_of(speed):
        x = np.zeros(model.layout.n)
        x[model.layout.groups["V"]] = [speed, 0.0, 0.0]
        return frequency_domain(linearize(model, point_at(model, x, p=(RHO, 1.0, 0.0)), "CW:wing", outputs=False,
                                          circulatory=True))

    vacuum = linearize(model, lin.point.in_vacuum(), "CW:wing", outputs=False, circulatory=True)
    so = second_order(lin, vacuum)
    mu = sla.eigvals(so.K, -so.static_aero())  # V^2 (vg.py's static problem)
    v_vg = float(np.sqrt(mu[np.isfinite(mu) & (np.abs(mu.imag) < 1e-9 * np.abs(mu)) & (mu.real > 0)].real.min()))
    v_pk = _static_divergence_fd(fd_of, np.linspace(300.0, 350.0, 6))
    assert v_pk == pytest.approx(v_vg, rel=1e-5) and 300 < v_vg < 350


def test_control_columns_are_the_lattices_deflected_normals(root, tmp_path):
    """A flap on Goland's wing (outer half, E from effectiveness 0.5): the control column of the model's
    generalized forces, G Qjj Hu (Hu from the expressions' normals turned about the hinge), equals the lattice's
    own deflection in numbers (Lattice.deflected_normals: the normalwash change of the free stream per radian)
    through the same G and Qjj, at k = 0 (the steady vortex lattice) and k = 0.5."""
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
    spec = load_aircraft(path)
    model = build_model(spec, theory="dlm")
    x = np.zeros(model.layout.n)
    x[model.layout.groups["V"]] = [V, 0.0, 0.0]
    lin = linearize(model, point_at(model, x, p=(RHO, 1.0, 0.0)), "CW:wing", outputs=False, circulatory=True)
    (c,) = lin.couplings
    part = model.aero_parts[0]
    lat = part.lattice
    eps = 1e-7
    dn = (lat.deflected_normals({"flap": eps}) - lat.normal) / eps
    dw = (dn @ np.array([-1.0, 0.0, 0.0]))[part.own]  # the free stream's normalwash per radian, own panels
    # the hinge at 1 - E = 0.837 on the chordwise line 7/8: the last box of the outer six strips
    assert np.abs(dw).max() > 0.9 and np.count_nonzero(np.abs(dw) > 1e-6) == 6
    np.testing.assert_allclose(c.H_u[:, 0], dw, atol=1e-6)
    for k in (0.0, 0.5):
        T = c.transfer.values(np.array([k * V / B]))[0]
        col = c.G @ T @ c.H_u[:, 0]
        ref = c.G @ T @ dw
        assert np.abs(col - ref).max() < 1e-6 * np.abs(ref).max() and np.abs(ref).max() > 0


def test_rigid_body_columns_are_the_vortex_lattices_lift_slope(root, tmp_path):
    """Goland's wing on a free body ([rigid] added; no image: the wing alone): at k = 0 the vertical force per
    unit vertical body velocity of the model's operator, d F_z / d w, is -q S C_L_alpha / U with the lift slope of
    the steady vortex lattice in numbers (VortexLattice.coefficients, the free stream turned by alpha) on the same
    lattice: the rigid-body rows and columns through the point map against the lattice's own normalwash."""
    text = (root / "aircraft/goland_wing.toml").read_text().replace("[reference]", """[rigid]
mass = 500.0
cg = [0.0, 1.0, 0.0]
inertia = {Ixx = 100.0, Iyy = 100.0, Izz = 100.0}

[reference]""")
    path = tmp_path / "goland_free.toml"
    path.write_text(text)
    spec = load_aircraft(path)
    model = build_model(spec, theory="dlm")
    x = np.zeros(model.layout.n)
    x[model.layout.groups["V"]] = [V, 0.0, 0.0]
    lin = linearize(model, point_at(model, x, p=(RHO, 1.0, 0.0)), "UA", outputs=False, circulatory=True)
    part = model.aero_parts[0]
    assert not part.lattice.mirrored.any()
    vz = lin.state_names.index("w")
    dFz_dw = frequency_domain(lin).Z(0.0)[vz, vz].real
    S = float(part.lattice.area.sum())
    vl = VortexLattice(part.lattice)
    cla = (vl.coefficients(1e-4, area=S, chord=1.0, span=1.0).CL - vl.coefficients(-1e-4, area=S, chord=1.0,
                                                                                      span=1.0).CL) / 2e-4
    assert dFz_dw == pytest.approx(-0.5 * RHO * V * S * cla, rel=1e-7) and 2.0 < cla < 4.0


def _cantilever(model, V):
    x = np.zeros(model.layout.n)
    x[model.layout.groups["V"]] = [V, 0.0, 0.0]
    return linearize(model, point_at(model, x, p=(RHO, 1.0, 0.0)), "CW:wing", outputs=False, circulatory=True)


def test_time_runs_decay_below_flutter_and_grow_above_at_the_p_method_root(goland, goland_3d_run):
    """The doublet lattice's time runs of goland_wing_3d.toml (its pressures fitted about the equilibrium as the
    states of model/parts/fitted_lattice.py; tests/test_dlm_time.py), a 1 m/s 1-cos gust at 150 and 180 m/s. The
    tip twist after the gust (0.3 s on) has the p method's root of the flutter mode (the fitted model's
    eigenvalue: Re, Im to 1e-3 of |p|) and p-k's on the lattice itself (|p - p_pk| < 1 % of |p|, the frequency
    within 0.5 %). Measured: 150 m/s -3.388 + 74.575i /s (p method -3.388 + 74.575i, p-k -3.046 + 74.883i); 180 m/s
    +3.900 + 67.795i (p method +3.900 + 67.795i, p-k +3.560 + 67.887i): p-k's damping away from its crossing is an
    approximation of its own (0.34 /s here, 0.5 % of |p|). Every entry carries the fit (aero_fit) and the
    nonlinear runs of the modal beam equal the linear ones (the forces turning with the sections are chordwise,
    which its coordinates do not hold)."""
    folder, res = goland_3d_run
    spec, model, _ = goland
    entries = [e for e in res["time_runs"] if e["aero_theory"] == "dlm"]
    assert len(entries) == 4 and all(e["complete"] for e in entries), res["failures"]
    for e in entries:
        assert e["aero_theory"] == "dlm" and e["aero_fit"]["n_lag_states"] == 38
        assert 0 < e["aero_fit"]["max_relative_error"] < 0.02 and e["aero_model"].endswith("roger4")
    for V, sign in ((BELOW, -1), (ABOVE, 1)):
        (lin_h,) = [np.load(f) for f in folder.glob(f"*_us_linear_v{V:g}_h9.npz")]
        (non_h,) = [np.load(f) for f in folder.glob(f"*_us_nonlinear_v{V:g}_h9.npz")]
        assert np.abs(non_h["y"] - lin_h["y"]).max(axis=0)[0] < 1e-9 * np.abs(lin_h["y"][:, 0]).max()
        t, y = lin_h["t"], lin_h["y"][:, list(lin_h["output_names"]).index("wing.tip_twist")]
        keep = t > 0.3
        s = pencil(y[keep][::2], 2 * (t[1] - t[0]), 8)
        s = s[np.argmin(np.abs(s - 70j))]
        lin = _cantilever(model, V)
        fl = with_rational_fit(lin)
        w, v = np.linalg.eig(fl.state_matrix())
        j = int(np.argmin(np.abs(w - 70j)))
        pk = solve_modes(frequency_domain(lin), V, fl.aero_fit.fit.b_ref, w[j:j + 1],
                         v[:lin.n, j:j + 1] / np.linalg.norm(v[:lin.n, j])).p[0]
        assert np.sign(s.real) == sign
        assert abs(s - w[j]) < 1e-3 * abs(w[j]), (V, s, w[j])
        assert abs(s - pk) < 0.01 * abs(pk) and abs(s.imag - pk.imag) < 0.005 * pk.imag, (V, s, pk)
