"""The doublet lattice about a loaded equilibrium (model/parts/lattice_increment.py): the vortex lattice's steady
loads in the residual, the doublet lattice's unsteady increment Qjj(k, M) - Qjj(0, M) in the frequency domain.
Checks: the free aircraft's model and trim are the vortex lattice's entry by entry; k -> 0 is the vortex lattice's
quasi-steady linear model (exactly, and its flight modes); the operator against the pressure-open doublet
lattice of an unloaded clamped wing (the two lattices' difference at k = 0, 1e-6); the steps it refuses."""

import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from flexsim.aero.panels.vlm import VortexLattice
from flexsim.errors import NotAvailable
from flexsim.linear.frequency import frequency_domain
from flexsim.model.build import build_model
from flexsim.model.linearize import linearize, point_at
from flexsim.model.parts import registry
from flexsim.model.parts.doublet_lattice import DoubletLatticePart
from flexsim.model.parts.lattice_increment import LoadedDoubletLattice
from flexsim.spec import load_aircraft

sys.path.insert(0, str(Path(__file__).parent))  # test_vlm: the light free aircraft (conftest's light_*_trim)

SPEED = 60.0


@pytest.fixture(scope="module")
def free(light_vlm_trim, light_dlm_trim):
    """The light aircraft (wing, tailplane, fin: 60 panels) trimmed in level flight at 60 m/s (SPEED) with the
    vortex lattice and with the doublet lattice (conftest, shared with test_dlm_free_state_space and
    test_vlm_time), each linearized in the unrestrained view."""
    out = {}
    for theory, (model, tr) in (("vlm", light_vlm_trim), ("dlm", light_dlm_trim)):
        lin = linearize(model, tr, "UA", outputs=False, circulatory=theory == "dlm", winds=False)
        out[theory] = (model, tr, lin)
    return out


def test_free_aircraft_takes_the_loaded_form_and_trims_as_the_vortex_lattice(free):
    """dlm on a free aircraft: the vortex lattice's residual (its trim, entry by entry) and linear model."""
    (mv, tv, lv), (md, td, ld) = free["vlm"], free["dlm"]
    assert isinstance(md.aero_parts[0], LoadedDoubletLattice)
    assert np.abs(td.x - tv.x).max() <= 1e-12 * np.abs(tv.x).max()
    assert np.abs(td.u - tv.u).max() <= 1e-12 * max(np.abs(tv.u).max(), 1.0)
    assert np.abs(ld.J - lv.J).max() <= 1e-12 * np.abs(lv.J).max()
    assert np.array_equal(ld.E, lv.E)


def test_zero_frequency_is_the_vortex_lattice_linear_model(free):
    """k -> 0: J0 + Z(0) is the vortex lattice's quasi-steady J (to 1e-12: T(0) = I by construction), Z(omega)
    tends to Z(0) linearly in omega (the increment's first order), and the flight modes of E^-1 (J0 + Z(0)) are
    the vortex lattice's quasi-steady ones (1e-9)."""
    lv, ld = free["vlm"][2], free["dlm"][2]
    fd = frequency_domain(ld)
    scale = np.abs(lv.J).max()
    assert np.abs(fd.J0 + fd.Z(0.0).real - lv.J).max() <= 1e-12 * scale
    assert np.abs(fd.Z(0.0).imag).max() == 0.0
    d = [np.abs(fd.Z(om) - fd.Z(0.0)).max() / scale for om in (1e-4, 1e-6)]
    assert d[1] < 1e-6 and d[1] == pytest.approx(1e-2 * d[0], rel=1e-2)
    ev_v = np.sort_complex(np.linalg.eigvals(np.linalg.solve(lv.E, lv.J)))
    ev_d = np.sort_complex(np.linalg.eigvals(fd.state_matrix_qs()))
    assert np.abs(ev_d - ev_v).max() <= 1e-9 * np.abs(ev_v).max()
    assert np.abs(np.linalg.solve(lv.E, lv.J) - fd.state_matrix_qs()).max() <= 1e-12 * np.abs(ev_v).max()


def test_increment_is_the_doublet_lattice_over_its_own_steady_limit(free):
    """Z(omega) = G [Q_VLM + Qjj(k) - Qjj(0)] H_w with H = Q_VLM H_w (the coupling's H is d cp_qs / dx): against
    the part's tables directly at a k inside the grid, and Qjj(0, M) equal to the vortex lattice's Q_VLM within
    1e-6 of its largest entry (the two lattices' steady limit, PanelAero)."""
    md, _, ld = free["dlm"]
    part = md.aero_parts[0]
    (c,) = ld.couplings
    mach = part.mach(SPEED, 0.0)
    q_vlm = part.qjj(mach)
    table = part.tables.at(mach)
    assert np.abs(table.q[0] - q_vlm).max() < 1e-6 * np.abs(q_vlm).max()
    Hw = np.linalg.solve(q_vlm, c.H)
    k = 0.5 * part.tables.k_max
    ref = c.G @ (q_vlm + table(k) - table.q[0]) @ Hw
    got = frequency_domain(ld).Z(k * SPEED / part.b_ref)
    assert np.abs(got - ref).max() <= 1e-9 * np.abs(ref).max()


@pytest.fixture(scope="module")
def goland_both(root, tmp_path_factory):
    """Goland's wing (4 x 6 panels per half, images at the wall), unloaded at 165 m/s, 1.02 kg/m^3, with the
    pressure-open doublet lattice and with the loaded form (forced on the clamped wing), cantilever view."""
    text = (root / "aircraft/goland_wing.toml").read_text().replace('kind = "wing"', 'kind = "wing"\n'
                                                                     'panels = {nx = 4, ny = 6}', 1)
    path = tmp_path_factory.mktemp("goland") / "goland46.toml"
    path.write_text(text)
    spec = load_aircraft(path)
    lins = {}
    for name, make in (("open", lambda s, st, o: DoubletLatticePart(s, st)),
                       ("loaded", lambda s, st, o: LoadedDoubletLattice(s, st))):
        saved = registry.AERO_PARTS["dlm"]
        registry.AERO_PARTS["dlm"] = make
        try:
            model = build_model(spec, theory="dlm")
        finally:
            registry.AERO_PARTS["dlm"] = saved
        x = np.zeros(model.layout.n)
        x[model.layout.groups["V"]] = [165.0, 0.0, 0.0]
        p = model.parameters((1.02, 1.0, 0.0), 165.0, 0.0)
        lins[name] = (model, linearize(model, point_at(model, x, p=p), "CW:wing", outputs=False, circulatory=True))
    return lins


def test_loaded_form_about_an_unloaded_wing_is_the_pressure_open_doublet_lattice(goland_both):
    """About an unloaded equilibrium the two forms differ only by G (Q_VLM - Qjj(0)) H: the p-k operators
    J0 + Z(omega) and E agree to 1e-6 of J at k 0 ... k_max (the second method: the split adds the steady
    lattice's loads and removes the doublet lattice's own steady limit)."""
    (mo, lo), (ml, ll) = goland_both["open"], goland_both["loaded"]
    assert np.array_equal(mo.aero_parts[0].tables.own, ml.aero_parts[0].tables.own)
    fo, fl = frequency_domain(lo), frequency_domain(ll)
    scale = np.abs(fl.J0 + fl.Z(0.0).real).max()
    part = ml.aero_parts[0]
    for k in (0.0, 0.1, 0.5, part.tables.k_max):
        om = k * 165.0 / part.b_ref
        Eo, Jo = fo.pair(om)
        El, Jl = fl.pair(om)
        assert np.abs(Jo - Jl).max() < 1e-6 * scale, k
        assert np.abs(Eo - El).max() < 1e-6 * np.abs(El).max(), k


def test_what_the_loaded_form_refuses():
    """On a free aircraft: trims, state spaces (quasi-steady, and with the increment's fit) and time runs are served,
    a static step is not, nor quasi-steady p-k; on a clamped one the former refusals stand."""
    from flexsim.scenario.aero import check_method, check_theory
    free_spec, clamped = SimpleNamespace(rigid=object()), SimpleNamespace(rigid=None)
    step = SimpleNamespace(kind="trim", aero_theory="dlm")
    check_theory(step, free_spec)
    with pytest.raises(NotAvailable):
        check_theory(step, clamped)
    with pytest.raises(NotAvailable):
        check_theory(SimpleNamespace(kind="static", aero_theory="dlm"), free_spec)
    check_theory(SimpleNamespace(kind="time", aero_theory="dlm"), free_spec)
    check_method(step, "US", "pk", "flexible", free_spec)
    check_method(step, "QS", "p", "flexible", free_spec)
    check_method(step, "US", "p", "flexible", free_spec)  # the fitted increment's state space (model/linearize.py)
    with pytest.raises(NotAvailable):
        check_method(step, "QS", "pk", "flexible", free_spec)
    with pytest.raises(NotAvailable):
        check_method(step, "US", "pk", "flexible", clamped)


def test_the_fitted_increment_realizes_its_fit(free):
    """Time runs on a free aircraft (fitted_lattice.py FittedLatticeIncrement): the vortex lattice's pressures with
    the doublet lattice's increment T(k) - I fitted about the trim (Roger on the elastic coordinates with their
    rates, A0 = 0: the increment vanishes at k = 0; the body's velocities as input columns of their own). Its model
    linearized at the trim, lag states eliminated at s = i omega, gives the fitted forces G C_fit(ik) to 1e-10 on
    every coordinate with its rate and every body velocity, and at s = 0 the vortex lattice's quasi-steady J on the
    positions' and the body velocities' columns (the elastic rates' keep the increment's first order in k: its
    aerodynamic damping of the displacement's normalwash); the fit's error against G (T - I) H is reported (13 % on this coarse lattice, whose grid ends at
    k = 0.30). Its phugoid and Dutch roll are p-k's on the lattice itself within 1 % of |p| (measured -0.0005 +
    0.1870i against -0.0007 + 0.1870i, -0.8696 + 4.1864i against -0.8682 + 4.1858i); the short period is not
    (-4.41 + 5.39i against p-k's -4.84 + 4.38i: the fit's error at the grid's low end, README)."""
    from dataclasses import replace

    from flexsim.linear.panel_fit import panel_fit
    from flexsim.model.fitted import fitted_parameters
    from flexsim.model.parts.fitted_lattice import FittedLatticeIncrement
    from flexsim.stability.pk import solve_modes

    md, td, ld = free["dlm"]
    fit = panel_fit(ld, gust_point=md.aero_parts[0].gust_reference())
    assert fit.increment and np.abs(fit.fit.A0).max() == 0.0 and fit.control_fit is not None
    assert fit.state_columns.size == 6 and np.abs(fit.state_fit.A0).max() == 0.0  # u, v, w, p, q, r
    fm = build_model(md.spec, theory="dlm", fit=fit)
    assert isinstance(fm.aero_parts[0], FittedLatticeIncrement) and fm.n_wind == md.n_wind
    x = np.zeros(fm.layout.n)
    x[[fm.layout.names.index(nm) for nm in md.layout.names]] = td.x
    lb = linearize(fm, replace(td, x=x, p=fitted_parameters(md, fm, td.p, td.speed, td.altitude)), "UA", outputs=False)
    n = ld.n
    assert lb.n == n + fit.n_lag_states and lb.state_names[:n] == ld.state_names
    (c,) = ld.couplings
    own = {int(st): i for i, st in enumerate(ld.states)}
    P, R, S = ([own[int(st)] for st in idx] for idx in (fit.positions, fit.rates, fit.state_columns))
    lag, main = np.arange(n, lb.n), np.arange(n)
    rows = np.flatnonzero(np.abs(c.G).sum(axis=1) > 0)
    scale = np.abs(ld.J).max()
    for k in (0.0, 0.05, 0.2):
        s = 1j * k * fit.speed / fit.b_ref
        xl = np.linalg.solve(s * lb.E[np.ix_(lag, lag)] - lb.J[np.ix_(lag, lag)], lb.J[np.ix_(lag, main)])
        Z = lb.J[:n, :n] + lb.J[np.ix_(main, lag)] @ xl - s * (lb.E[:n, :n] - ld.E) - ld.J
        if k == 0.0:  # the steady stiffness (every position) and the body velocities' columns: the lattice's
            assert np.abs(Z[:, P + S]).max() <= 1e-12 * scale
        for got, want in ((Z[:, P] + s * Z[:, R], c.G @ fit.fit(1j * k)), (Z[:, S], c.G @ fit.state_fit(1j * k))):
            assert np.abs(got - want)[rows].max() <= 1e-10 * max(np.abs(want).max(), 1e-6 * scale), k
    assert fit.model_fit.max_error == pytest.approx(0.13, abs=0.02)
    w, v = np.linalg.eig(lb.state_matrix())
    fd = frequency_domain(ld)
    for target in (0.187j, -0.87 + 4.19j):  # the phugoid, the Dutch roll
        j = int(np.argmin(np.abs(w - target)))
        pk = solve_modes(fd, SPEED, fit.b_ref, w[j:j + 1], v[:n, j:j + 1] / np.linalg.norm(v[:n, j])).p[0]
        assert abs(pk - w[j]) < 0.01 * abs(pk), (w[j], pk)


def _toml(d: dict) -> str:
    """Aircraft-file data as TOML (scalars, arrays, inline tables; tables and arrays of tables one level down)."""
    import json

    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, dict):
            return "{" + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + "}"
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(v)

    def tables(v):
        return isinstance(v, list) and v and isinstance(v[0], dict)

    def body(t, prefix, out):
        for k, v in t.items():
            if not tables(v):
                out.append(f"{k} = {value(v)}")
        for k, v in t.items():
            if tables(v):
                for item in v:
                    out.append(f"[[{prefix}{k}]]")
                    body(item, f"{prefix}{k}.", out)

    out = [f"{k} = {value(v)}" for k, v in d.items() if not isinstance(v, dict) and not tables(v)]
    for k, v in d.items():
        if isinstance(v, dict):
            out.append(f"[{k}]")
            body(v, f"{k}.", out)
    body({k: v for k, v in d.items() if tables(v)}, "", out)
    return "\n".join(out) + "\n"


def test_gust_time_runs_of_a_free_aircraft(tmp_path):
    """The light aircraft in level flight at 60 m/s through a 0.5 m/s, H = 9 m vertical gust with aero_theory =
    'dlm': 'US' runs on the fitted increment (aero_fit in their entries), 'QS' on the vortex lattice's pressures
    alone; the nonlinear runs equal the linear ones within 0.5 % (measured 0.08 %); the increment's lift
    deficiency lowers the peak incremental load factor (measured 0.1190 against 0.1327 quasi-steady, -10 %).
    About 15 s."""
    from test_vlm import small_aircraft_data

    from flexsim.scenario.runner import run as run_scenario

    (tmp_path / "small.toml").write_text(_toml(small_aircraft_data()))
    (tmp_path / "s.toml").write_text("""title = "small aircraft, dlm gust"
aircraft = "small.toml"

[[step]]
kind = "time"
label = "gust"
aero_theory = "dlm"
aero = ["US", "QS"]
at_speeds = [60.0]
models = ["linear", "nonlinear"]
t_end = 1.5
dt = 0.005
compiled = false
gust = {H = [9.0], amplitude = 0.5, start_distance = 5.0}
""")
    run_scenario(tmp_path / "s.toml", tmp_path / "run", figures=False)
    import json

    res = json.loads((tmp_path / "run/results.json").read_text())
    assert not res["failures"] and len(res["time_runs"]) == 4
    peak = {}
    for e in res["time_runs"]:
        assert e["complete"] and e["aero_theory"] == "dlm"
        assert ("aero_fit" in e) == (e["aero"] == "US")
        peak[e["aero"], e["model"]] = e["peak_incremental_load_factor"]
    for aero in ("US", "QS"):
        assert peak[aero, "nonlinear"] == pytest.approx(peak[aero, "linear"], rel=5e-3)
    assert 0.8 < peak["US", "linear"] / peak["QS", "linear"] < 0.95
