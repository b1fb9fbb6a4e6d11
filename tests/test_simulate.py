"""Time-domain runs: gust sizing and turbulence, nonlinear against linear, conservation laws, growth rates
against eigenvalues, recordings read back, failures reported."""

import json
from dataclasses import replace

import numpy as np
import pytest
from scipy import signal

from flexsim.aero import gusts
from flexsim.cli import main
from flexsim.equilibrium import Condition, clamped_equilibrium
from flexsim.model.build import build_model
from flexsim.model.linearize import full_linear_model, linearize
from flexsim.simulate.linear_run import LinearSimulator, held_state_matrix, strip_wind_along_trim
from flexsim.simulate.nonlinear import NonlinearSimulator
from flexsim.spec import load_aircraft
from invariants import energy_and_momenta


def test_discrete_gust_sizing_by_hand():
    # sea level, F_g = 1: U_ds = 17.07 (H / 106.7)^(1/6) m/s EAS = TAS
    assert gusts.design_gust_velocity(106.7, 0.0, 1.0) == pytest.approx(17.07, rel=1e-12)
    assert gusts.design_gust_velocity(9.14, 0.0, 1.0) == pytest.approx(17.07 * (9.14 / 106.7) ** (1 / 6), rel=1e-12)
    # 4572 m (15,000 ft): U_ref = 13.41 m/s EAS; TAS = EAS sqrt(rho0 / rho)
    fg = gusts.flight_profile_alleviation(4572.0, 12500.0, 0.9, 0.8)
    fgz, fgm = 1 - 12500.0 / 76200.0, np.sqrt(0.8 * np.tan(np.pi * 0.9 / 4))
    fg0 = 0.5 * (fgz + fgm)
    assert fg == pytest.approx(fg0 + (1 - fg0) * 4572.0 / 12500.0, rel=1e-12)
    u = gusts.design_gust_velocity(30.0, 4572.0, fg)
    assert u == pytest.approx(13.41 * fg * (30 / 106.7) ** (1 / 6) * np.sqrt(1.225 / 0.770816), rel=1e-4)
    # half way between 4572 and 15240 m the reference velocity is half way between 13.41 and 7.92 m/s
    assert gusts.u_ref_eas(0.5 * (4572 + 15240)) == pytest.approx(0.5 * (13.41 + 7.92))
    with pytest.raises(ValueError):
        gusts.design_gust_velocity(5.0, 0.0, 1.0)


def test_one_minus_cosine_shape():
    g = gusts.OneMinusCosine(10.0, 30.0, 100.0)
    assert g.speed(np.array([99.0, 100.0, 130.0, 160.0, 161.0])) == pytest.approx([0.0, 0.0, 10.0, 0.0, 0.0])


def test_dryden_psd_matches_the_spectrum_and_seeds_repeat():
    f = gusts.dryden_field(2.0e6, 2.0, 300.0, "moderate", seed=11)
    sig, L = gusts.dryden_parameters(300.0, "moderate")
    nper = 4096
    for k, comp in enumerate("uvw"):
        y = getattr(f, comp)
        fr, P = signal.welch(y, fs=1 / 2.0, nperseg=nper)
        om, phi = 2 * np.pi * fr[1:], P[1:] / (2 * np.pi)  # one-sided, per rad/m
        # the band the record resolves: from a few bins above zero to a fifth of the Nyquist frequency
        edges = np.geomspace(om[4], 0.2 * np.pi / 2.0, 9)
        for a, b in zip(edges[:-1], edges[1:]):
            band = (om >= a) & (om < b)
            ratio = np.trapezoid(phi[band], om[band]) / np.trapezoid(gusts.dryden_psd(om[band], sig[k], L[k], comp), om[band])
            assert abs(ratio - 1) < 0.10, (comp, a, b, ratio)
        assert np.std(y) == pytest.approx(sig[k], rel=0.1)
    again = gusts.dryden_field(2.0e6, 2.0, 300.0, "moderate", seed=11)
    other = gusts.dryden_field(2.0e6, 2.0, 300.0, "moderate", seed=12)
    assert np.array_equal(again.w, f.w) and not np.array_equal(other.w, f.w)


def test_dryden_intensities_by_altitude():
    s_low, L_low = gusts.dryden_parameters(100 * 0.3048, "light")
    h = 100.0
    assert L_low[2] == pytest.approx(h * 0.3048) and L_low[0] == pytest.approx(h / (0.177 + 0.000823 * h) ** 1.2 * 0.3048)
    assert s_low[2] == pytest.approx(0.1 * 15 * 0.514444)
    s_hi, L_hi = gusts.dryden_parameters(15000 * 0.3048, "severe")
    assert s_hi[0] == pytest.approx(22.1 * 0.3048) and L_hi[1] == pytest.approx(1750 * 0.3048)


@pytest.fixture(scope="module")
def trainer(trainer_jones_trim):
    return trainer_jones_trim  # (spec, model, trim): the trainer, Jones's strips, level at 60 m/s (conftest.py)


@pytest.fixture(scope="module")
def trainer_lin(trainer_jones_ua):
    return trainer_jones_ua[1]  # its UA linear model at the trim (conftest.py: made once, read by several modules)


def test_small_gust_nonlinear_equals_linear(trainer, trainer_lin):
    """A gust of 1 % of the trim angle of attack: the nonlinear model's peak increments equal the linear model's
    within 2 %, at the same times. CVODES at rtol 1e-7, atol 1e-9 (3.8 s of CPU against 10.2 s at 1e-8, 1e-10):
    the peaks' ratios to the linear ones then differ from 1 by 5e-5 to 1.1e-4 (2.8e-5 to 4.7e-5 at the tighter
    tolerances), the histories from the tighter march's by at most 3e-4 of their excursion: both far inside
    the 2 % checked."""
    _, model, tr = trainer
    alpha = np.radians(tr.unknowns["alpha_deg"])
    g = [gusts.OneMinusCosine(0.01 * alpha * 60.0, 30.0, 15.0)]  # 1 % of the trim angle of attack
    h = NonlinearSimulator(model, tr.p, tr.u, g, rtol=1e-7, atol=1e-9).run(tr.x, 2.0, 0.002)
    lin = trainer_lin
    hl = LinearSimulator(lin, 0.002).run(2.0, lambda t: np.zeros((len(model.controls), t.size)),
                                         strip_wind_along_trim(model, lin.point, g))
    assert h.complete and hl.complete and h.t.size == hl.t.size
    for name in ("load_factor", "wing_right.root_bending", "wing_right.tip_deflection", "alpha", "htail_right.root_shear"):
        a, b = h.output(name) - h.output(name)[0], hl.output(name) - hl.output(name)[0]
        assert np.abs(a).max() == pytest.approx(np.abs(b).max(), rel=0.02), name
        assert h.t[np.argmax(np.abs(a))] == pytest.approx(hl.t[np.argmax(np.abs(b))], abs=0.01)


def test_free_motion_conserves_energy_and_momentum(root):
    """No aerodynamics, gravity or damping: T + U, the inertial linear momentum and the angular momentum about
    the inertial origin are constant over 10 s of tumbling and vibrating. The fin bends in its first shape only:
    its second (1230 rad/s, the wings' highest 200) would set the march's steps at this tolerance (22 s of CPU
    against 9 s); the laws hold for any set of shapes (measured drifts at rtol = atol = 1e-10: energy 1.3e-8,
    momenta 4e-11 and 1.4e-8; with the fin's second shape 6.6e-7, 3e-12, 1.3e-9). CVODES at rtol = atol = 1e-9
    (its 10 s march 40 % cheaper than at 1e-10): drifts 7.2e-8, 2.4e-10 and 8.4e-8, the march's own error still
    a twelfth of the 1e-6 checked."""
    spec = load_aircraft(root / "tests" / "data" / "stick_aircraft.toml")
    # the body with two wings and a fin: asymmetric enough to tumble, small enough to integrate tightly
    comps = tuple(replace(c, n_flap=1 if c.name == "fin" else 2, n_chord=0, n_torsion=1, parent=None, parent_s=0.0,
                          root=np.array([-3.0, 0.0, 0.0]) if c.name == "fin" else c.root)
                  for c in spec.components if c.name in ("wing_right", "wing_left", "fin"))
    spec = replace(spec, components=comps)
    model = build_model(spec, "qs")
    lay = model.layout
    rng = np.random.default_rng(3)
    x0 = np.zeros(model.n_x)
    x0[lay.groups["V"]] = [30.0, -2.0, 4.0]
    x0[lay.groups["omega"]] = [0.8, -0.5, 0.6]
    x0[lay.groups["q"]] = 0.02 * rng.standard_normal(lay.groups["q"].size)
    x0[lay.groups["qd"]] = 0.5 * rng.standard_normal(lay.groups["qd"].size)
    sim = NonlinearSimulator(model, [0.0, 1.0, 0.0], np.zeros(len(model.controls)), rtol=1e-9, atol=1e-9)
    h = sim.run(x0, 10.0, 0.05)
    assert h.complete
    E, P, H = energy_and_momenta(model, h.x)
    assert np.abs(E - E[0]).max() < 1e-6 * E[0]
    assert np.abs(P - P[0]).max() < 1e-6 * np.linalg.norm(P[0])
    assert np.abs(H - H[0]).max() < 1e-6 * np.linalg.norm(H[0])
    assert np.ptp(h.state("phi")) > 1.0  # it really tumbles


@pytest.fixture(scope="module")
def goland(root):
    return build_model(load_aircraft(root / "aircraft" / "goland_wing.toml"), "jones")


@pytest.mark.parametrize("V,scheme", [(120.0, "cvodes"), (142.0, "cvodes"), (142.0, "etd2")])
def test_growth_rate_matches_the_eigenvalue(goland, V, scheme):
    """Clamped Goland wing (CW:wing) with Jones lag states: below the flutter speed (137.6 m/s) a disturbance
    decays, above it the envelope grows at the real part of the unstable eigenvalue (CVODES, and the ETD march
    with the clamped states held)."""
    eq = clamped_equilibrium(goland, Condition(V, 1.225, g=0.0))
    cw = linearize(goland, eq, "CW:wing")
    free = np.concatenate([cw.states, goland.layout.groups["R"]])
    lam = np.linalg.eigvals(cw.state_matrix())
    lead = lam[np.argmax(lam.real)]
    x0 = eq.x.copy()
    x0[goland.layout.component_qd["wing"][0]] = 1e-3  # tap the first bending coordinate (stays linear)
    sim = NonlinearSimulator(goland, eq.p, eq.u, rtol=1e-9, atol=1e-11, free=free)
    if scheme == "cvodes":
        h = sim.run(x0, 4.0, 0.001)
    else:
        lin = full_linear_model(goland, eq)
        h = sim.run_etd(x0, held_state_matrix(lin, free), 4.0, 0.001, step=0.005, lin=lin)
        held = np.setdiff1d(np.arange(goland.n_x), free)
        assert np.all(h.x[:, held] == h.x[0, held])  # the clamped states do not move
    assert h.complete
    tw = h.output("wing.tip_twist")
    if V < 137.0:
        assert lead.real < 0 and np.abs(tw[-500:]).max() < 0.5 * np.abs(tw[:1000]).max()
        return
    # fit log of the peak amplitudes over the last 2.5 s, where the flutter mode dominates
    seg = h.t > 1.5
    peaks, _ = signal.find_peaks(np.abs(tw[seg]))
    tp, ap = h.t[seg][peaks], np.abs(tw[seg])[peaks]
    rate = np.polyfit(tp, np.log(ap), 1)[0]
    assert lead.real > 0 and rate == pytest.approx(lead.real, rel=0.02)


def _scenario(tmp_path, root, body):
    (tmp_path / "trainer.toml").write_text((root / "tests" / "data" / "trainer.toml").read_text())
    (tmp_path / "s.toml").write_text('title = "t"\naircraft = "trainer.toml"\n' + body)
    return tmp_path / "s.toml"


def test_recording_reads_back(tmp_path, root):
    from rerun.chunk import RrdReader

    scen = _scenario(tmp_path, root, '''[[step]]
kind = "time"
label = "gust"
aero = ["QS"]
models = ["nonlinear", "linear"]
at_speeds = [60.0]
t_end = 1.0
dt = 0.01
gust = {H = [20.0], amplitude = 2.0}
inputs = [{control = "elevator", shape = "3211", amplitude = 0.5, start = 0.1, duration = 0.1}]
''')
    assert main(["run", str(scen), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    res = json.loads((tmp_path / "out" / "results.json").read_text())
    runs = res["time_runs"]
    assert [r["model"] for r in runs] == ["nonlinear", "linear"] and all(r["complete"] for r in runs)
    run = runs[0]
    for key in ("label", "rrd", "peak_load_factor", "peak_root_bending_Nm", "time_of_peak_s"):
        assert run[key] is not None
    data = np.load(tmp_path / "out" / run["npz"])
    store = RrdReader(str(tmp_path / "out" / run["rrd"])).stream().collect()
    tables = {}
    for ch in store.stream().to_chunks():
        tables.setdefault(str(ch.entity_path), []).append(ch.to_record_batch())
    names, states = list(data["output_names"]), list(data["state_names"])
    # wide entities: one per group, its series named in SeriesLines (README "results.json", recordings)
    for path, series_name, series in (("/loads", "load_factor", data["y"][:, names.index("load_factor")]),
                                      ("/states", "theta", data["x"][:, states.index("theta")]),
                                      ("/elastic", "wing_right/flap1", data["x"][:, states.index("wing_right.flap1")]),
                                      ("/inputs", "elevator", data["u"][:, 1])):
        batches = tables[path]
        labels = next(b.column(c).to_pylist()[0] for b in batches for c in b.schema.names if c.endswith(":names"))
        rb = next(b for b in batches if "Scalars:scalars" in b.schema.names)
        values = np.array([v[labels.index(series_name)] for v in rb.column("Scalars:scalars").to_pylist()])
        assert rb.num_rows == data["t"].size == 101
        np.testing.assert_allclose(values, series, rtol=1e-12)
    assert "/world/aircraft" in tables and "/world/aircraft/surfaces" in tables
    beams = next(b for b in tables["/world/aircraft/beams"] if "LineStrips3D:strips" in b.schema.names)
    assert all(len(r) == 3 * 5 for r in beams.column("LineStrips3D:strips").to_pylist())  # 3 lines x 5 components
    assert (tmp_path / "out" / run["figure"]).stat().st_size > 1000


def test_divergent_run_is_reported_incomplete(tmp_path, root):
    scen = _scenario(tmp_path, root, '''[[step]]
kind = "time"
label = "too hard"
aero = ["QS"]
at_speeds = [60.0]
t_end = 2.0
dt = 0.01
gust = {H = [20.0], amplitude = 15.0}
limits = {tip_fraction = 0.01}
''')
    assert main(["run", str(scen), "--out", str(tmp_path / "out"), "--quiet"]) == 3
    res = json.loads((tmp_path / "out" / "results.json").read_text())
    run = res["time_runs"][0]
    assert run["complete"] is False and "beyond" in run["message"] and res["failures"]
    data = np.load(tmp_path / "out" / run["npz"])
    assert not bool(data["complete"]) and 1 < data["t"].size < 201


def test_exponential_integrator_matches_cvodes(trainer, trainer_lin):
    """The default scheme (ETD2 with 10 ms steps, exact linear part) against adaptive BDF at tight tolerance."""
    _, model, tr = trainer
    g = [gusts.OneMinusCosine(3.0, 25.0, 15.0)]
    sim = NonlinearSimulator(model, tr.p, tr.u, g, rtol=1e-9, atol=1e-11)
    ref = sim.run(tr.x, 1.5, 0.002, chunk=750)
    lin = trainer_lin
    A = lin.state_matrix()
    etd = sim.run_etd(tr.x, A, 1.5, 0.002, step=0.01, lin=lin)
    assert etd.complete and etd.t.size == ref.t.size and etd.extra["outputs"].startswith("linear")
    for name in ("load_factor", "wing_right.root_bending", "wing_right.root_torsion", "htail_left.tip_deflection"):
        a, b = ref.output(name) - ref.output(name)[0], etd.output(name) - etd.output(name)[0]
        assert np.abs(b).max() == pytest.approx(np.abs(a).max(), rel=5e-3), name  # peaks
        assert np.sqrt(np.mean((a - b) ** 2)) < 5e-3 * np.abs(a).max(), name  # the whole history


def test_interpolated_output_remainder_matches_the_exact_outputs(trainer, trainer_lin):
    """ETD outputs (exact linear part + nonlinear remainder interpolated between step ends) against the full
    nonlinear output function at every sample of the same march: a short, strong gust (H = 10 m, 5 m/s: a
    0.33 s encounter at 60 m/s, against 10 ms steps) and an elevator doublet whose jumps fall between step
    ends. Within 0.1 % of each output's excursion (measured: 5e-5 to 1.4e-4; tip deflection and twist are
    linear in the states, so exact)."""
    _, model, tr = trainer
    from flexsim.simulate.inputs import ControlInput, InputSet

    g = [gusts.OneMinusCosine(5.0, 10.0, 15.0)]
    inputs = InputSet((ControlInput("elevator", "doublet", np.radians(2.0), 0.3037, 0.2513),))
    sim = NonlinearSimulator(model, tr.p, tr.u, g, inputs)
    lin = trainer_lin
    A = lin.state_matrix()
    fast = sim.run_etd(tr.x, A, 1.5, 0.002, step=0.01, lin=lin)
    exact = sim.run_etd(tr.x, A, 1.5, 0.002, step=0.01, lin=lin, exact_outputs=True)
    assert fast.complete and exact.extra["outputs"] == "exact"
    np.testing.assert_array_equal(fast.x, exact.x)
    names = ("load_factor", "alpha", "wing_right.root_bending", "wing_right.root_shear", "wing_right.root_torsion",
             "wing_right.tip_deflection", "wing_right.tip_twist", "htail_left.root_bending")
    for name in names:
        a, b = exact.output(name), fast.output(name)
        excursion = np.abs(a - a[0]).max()
        assert excursion > 0, name
        assert np.abs(a - b).max() < 1e-3 * excursion, (name, np.abs(a - b).max() / excursion)
    ends = np.arange(0, fast.t.size, 5)  # exact at the step ends
    np.testing.assert_allclose(fast.y[ends], exact.y[ends], rtol=1e-9, atol=1e-9)


def test_recording_quaternions_are_the_body_to_inertial_rotations():
    """The recording's vectorized quaternions rotate body vectors as C_bi^T of the 3-2-1 Euler angles."""
    from scipy.spatial.transform import Rotation

    from flexsim.model.kinematics import c_bi
    from flexsim.output.rerun_log import quaternions_xyzw

    theta = np.random.default_rng(3).uniform(-1.2, 1.2, (20, 3))
    q = quaternions_xyzw(theta)
    for th, qk in zip(theta, q):
        np.testing.assert_allclose(Rotation.from_quat(qk).as_matrix(), np.array(c_bi(th)).T, atol=1e-14)


def test_compiled_right_hand_side_equals_the_virtual_machine(trainer, trainer_lin, tmp_path, monkeypatch):
    """The ETD march with the parametric right-hand side (and the strip positions) compiled to machine code
    (cached libraries) gives the virtual machine's right-hand side to rounding and the same history; without a C
    compiler it falls back and says so."""
    from flexsim.model import compiled
    from flexsim.simulate.inputs import ControlInput, InputSet
    from flexsim.simulate.nonlinear import ParametricRhs

    monkeypatch.setenv("FLEXSIM_CACHE", str(tmp_path / "cache"))
    _, model, tr = trainer
    g = [gusts.OneMinusCosine(5.0, 10.0, 15.0)]
    inputs = InputSet((ControlInput("elevator", "doublet", np.radians(2.0), 0.3, 0.25),))
    lin = trainer_lin
    A = lin.state_matrix()
    vm = NonlinearSimulator(model, tr.p, tr.u, g, inputs)
    fast = NonlinearSimulator(model, tr.p, tr.u, g, inputs, compiled=True)
    if compiled.compiler() is None:
        h = fast.run_etd(tr.x, A, 0.2, 0.002, step=0.01, lin=lin)
        assert h.complete and "compiling failed" in h.extra["rhs"]
        return
    f_vm, f_c = ParametricRhs(vm), ParametricRhs(fast, compile=True)
    assert list((tmp_path / "cache").glob("flexsim_rhs_*.so"))
    rng = np.random.default_rng(5)
    for t in (0.0, 0.35, 0.6):
        x = tr.x + 1e-2 * rng.standard_normal(tr.x.size)
        x[model.layout.groups["R"]] += [15.0 + 60.0 * t, 0.0, 0.0]  # inside the gust
        a, b = f_vm(t, x), f_c(t, x)
        np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12 * np.abs(a).max())
        # the strip positions, compiled as the march is (same operations: bit for bit on this machine)
        p_vm, p_c = vm.functions.wind_positions(False)(x)[0].copy(), fast.functions.wind_positions(True)(x)[0]
        np.testing.assert_allclose(p_c, p_vm, rtol=1e-14, atol=1e-14 * np.abs(p_vm).max())
    assert list((tmp_path / "cache").glob("strip_positions_*.so"))
    h_vm = vm.run_etd(tr.x, A, 1.0, 0.002, step=0.01, lin=lin)
    h_c = fast.run_etd(tr.x, A, 1.0, 0.002, step=0.01, lin=lin)
    assert h_c.extra["rhs"] == "compiled" and h_vm.extra["rhs"] == "virtual machine"
    np.testing.assert_allclose(h_c.x, h_vm.x, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(h_c.y, h_vm.y, rtol=1e-9, atol=1e-6)


def _tiny_function():
    import casadi as ca

    x = ca.SX.sym("x", 3)
    return ca.Function("flexsim_tiny", [x], [ca.vertcat(ca.sin(x[0]) * x[1], x[2] ** 2 + x[0])])


def test_background_compile_runs_once_and_is_picked_up(tmp_path, monkeypatch):
    """"auto": no library yet -> a detached compile starts (one per library: a second request while it runs
    starts none) and the virtual machine answers; the library, written atomically, is then used and gives
    the virtual machine's values; a compile that fails is reported, not retried."""
    import time

    import casadi as ca

    from flexsim.model import compiled

    if compiled.compiler() is None:
        pytest.skip("no C compiler")
    monkeypatch.setenv("FLEXSIM_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("FLEXSIM_COMPILE", "1")
    f = _tiny_function()
    fn, kind, lib = compiled.compiled_or_pending(f)
    assert fn is None and kind == "virtual machine (compiling in the background)"
    lock = lib.with_suffix(".lock")
    pid = lock.read_text() if lock.exists() else None
    assert compiled.compiled_or_pending(f)[1] == kind or lib.exists()
    if pid is not None and lock.exists():
        assert lock.read_text() == pid  # the same compile, not a second one
    deadline = time.time() + 120
    while not lib.exists() and time.time() < deadline:
        time.sleep(0.1)
    while lock.exists() and time.time() < deadline:
        time.sleep(0.1)
    fn, kind, _ = compiled.compiled_or_pending(f)
    assert kind == "compiled" and not lock.exists() and not lib.with_suffix(".casadi").exists()
    x = [0.3, -1.2, 2.0]
    np.testing.assert_allclose(np.array(fn(x)).ravel(), np.array(f(x)).ravel(), rtol=1e-14)
    assert not list(lib.parent.glob("*.part"))
    # the time-marching evaluator in "auto": pending until the library is there, then compiled (same values)
    from flexsim.simulate.functions import _Evaluator

    y = ca.SX.sym("y", 2)
    g0 = ca.Function("flexsim_tiny_eval", [y], [ca.vertcat(y[0] * y[1], ca.exp(y[1]))])
    ev = _Evaluator(g0, "auto")
    vm = np.array(ev.buffer([0.5, 0.25])[0]).copy()
    assert ev.kind == "virtual machine (compiling in the background)" and ev.pending is not None
    deadline = time.time() + 120
    while ev.kind != "compiled" and time.time() < deadline:
        time.sleep(0.1)
        ev.refresh()
    assert ev.kind == "compiled"
    np.testing.assert_allclose(ev.buffer([0.5, 0.25])[0], vm, rtol=1e-14)
    assert _Evaluator(g0, "auto").kind == "compiled"  # a new run takes the cached library at once
    while compiled.library(ev.f).with_suffix(".lock").exists() and time.time() < deadline:
        time.sleep(0.1)  # the job ends (it removes its lock after the library is in place)
    # a compiler that fails: the reason comes back, and no second attempt is made
    monkeypatch.setenv("CC", "false")
    x2 = ca.SX.sym("x", 2)
    g = ca.Function("flexsim_tiny2", [x2], [x2[0] * x2[1]])
    assert compiled.compiled_or_pending(g)[1] == "virtual machine (compiling in the background)"
    lib2 = compiled.library(g)
    deadline = time.time() + 60
    while compiled.failed_reason(lib2) is None and time.time() < deadline:
        time.sleep(0.1)
    while lib2.with_suffix(".lock").exists() and time.time() < deadline:
        time.sleep(0.1)
    fn2, kind2, _ = compiled.compiled_or_pending(g)
    assert fn2 is None and kind2.startswith("virtual machine (compiling failed") and not lib2.exists()
    monkeypatch.setenv("FLEXSIM_COMPILE", "0")
    assert compiled.compiled_or_pending(_tiny_function())[1] == "virtual machine"


def test_cvodes_jacobian_from_the_pieces_equals_differences_of_the_rates(goland):
    """CVODES' Newton matrix uses the rates' Jacobian assembled from E_dd nu' = b (simulate/nonlinear.py,
    _ode_with_jacobian: de/dx + S E_dd^-1 (db/dx - d(E_dd nu')/dx)), not CasADi's own: it equals central
    differences of the rates (the clamped Goland wing with Jones lags at 142 m/s, off the equilibrium), and the
    held states' rows are zero."""
    import casadi as ca

    eq = clamped_equilibrium(goland, Condition(142.0, 1.225, g=0.0))
    free = np.concatenate([linearize(goland, eq, "CW:wing").states, goland.layout.groups["R"]])
    sim = NonlinearSimulator(goland, eq.p, eq.u, free=free)
    ode = sim.symbolic_ode
    f = ca.Function("f", [ode.t, ode.x], [ode.xdot])
    rng = np.random.default_rng(1)
    x = eq.x.copy()
    x[free] += 1e-2 * rng.standard_normal(free.size)
    J = np.array(ca.Function("J", [ode.t, ode.x], [ca.jacobian(ode.xdot, ode.x)])(0.1, x))
    h = 1e-6
    fd = np.column_stack([(np.array(f(0.1, x + h * e)) - np.array(f(0.1, x - h * e))).ravel() / (2 * h)
                          for e in np.eye(goland.n_x)])
    assert np.abs(J - fd).max() < 1e-6 * np.abs(fd).max()
    held = np.setdiff1d(np.arange(goland.n_x), free)
    assert held.size and np.all(J[held] == 0.0)
