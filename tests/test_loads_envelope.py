"""Loads envelopes: the batched linear march equals single linear runs, the envelope is the max and min over the
runs and names the case that sets each, runs stopped at a limit are failures and not envelope values, small
gusts give the same envelope through the nonlinear and the linear model, and the worst gust gradient is where
the physics puts it (at the longest gradient for a quasi-static structure, interior near resonance for a
dynamic one)."""

import json

import numpy as np
import pytest

from flexsim.aero.gusts import OneMinusCosine
from flexsim.cli import main
from flexsim.equilibrium import FlightCondition, trim
from flexsim.loads.linear_batch import linear_peaks
from flexsim.model.build import build_model
from flexsim.model.linearize import linearize
from flexsim.simulate.linear_run import LinearSimulator, strip_wind_along_trim
from flexsim.simulate.recurrence import ChunkedRecurrence, plain_recurrence
from flexsim.spec import load_aircraft


def test_chunked_recurrence_equals_the_plain_recurrence():
    """x_{k+1} = Phi x_k + g_k: chunked products (forcing on a few chunks, several cases, an output map, a start
    state) against the definition, sample by sample."""
    rng = np.random.default_rng(7)
    n, N = 23, 517  # not a multiple of the chunk length
    Phi = rng.standard_normal((n, n))
    Phi *= 0.99 / np.abs(np.linalg.eigvals(Phi)).max()
    rows = np.concatenate([np.arange(40, 95), np.arange(300, 303)])
    g = rng.standard_normal((3, rows.size, n))
    x0 = rng.standard_normal((3, n))
    C = rng.standard_normal((4, n))
    rec = ChunkedRecurrence(Phi, L=16)
    X = rec.march(N, rows, g, x0)
    Y = rec.march(N, rows, g, x0, C=C)
    for c in range(3):
        G = np.zeros((N, n))
        G[rows] = g[c]
        ref = plain_recurrence(Phi, G, x0[c])
        scale = np.abs(ref).max()
        assert np.abs(X[c] - ref).max() < 1e-12 * scale
        assert np.abs(Y[c] - ref @ C.T).max() < 1e-12 * np.abs(ref @ C.T).max()


@pytest.fixture(scope="module")
def runs():
    """The run context (flexsim.context.RunContext) of this module's scenario runs (``flexsim.cli.main``'s
    ``context``): the runs on the trainer share its models (the file's and the heavy mass case's), trim solvers
    and evaluators; a run's results do not depend on what its context built before (tests/test_runner.py). The
    checks' own models (the ``trainer`` fixture, each case's re-run) are built apart from it."""
    from flexsim.context import RunContext

    return RunContext()


@pytest.fixture(scope="module")
def trainer(root):
    spec = load_aircraft(root / "tests" / "data" / "trainer.toml")
    model = build_model(spec, "qs")
    tr = trim(model, FlightCondition("level", 60.0, 1.225), "flexible")
    return spec, model, tr


def test_batched_linear_march_equals_single_runs(trainer):
    """One discretization, the cases marched together as one matrix recursion: every case's peaks (max, min,
    their times, the trim value) of every output equal those of the LinearSimulator run of the same gust."""
    _, model, tr = trainer
    lin = linearize(model, tr, "UA")
    x_start = float(tr.x[model.layout.groups["R"]][0]) + 25.0
    gusts = [OneMinusCosine(6.0, 9.14, x_start), OneMinusCosine(6.0, 50.0, x_start, (0.0, 0.0, 1.0)),
             OneMinusCosine(9.0, 106.7, x_start)]
    rows = np.arange(len(model.output_names))
    t_end, dt = 2.5, 0.004
    peaks = linear_peaks(model, lin, gusts, np.arange(3), rows, t_end, dt)
    assert peaks.complete.all()
    for k, g in enumerate(gusts):
        h = LinearSimulator(lin, dt).run(t_end, lambda t: np.zeros((len(model.controls), t.size)),
                                         strip_wind_along_trim(model, lin.point, [g]))
        span = np.abs(h.y - h.y[0]).max(axis=0)
        units = np.array([o.unit for o in model.outputs])
        scale = np.array([np.abs(h.y[:, units == u]).max() for u in units])
        ok = span > 1e-9 * scale  # outputs that move (the others, symmetric in a symmetric gust, are round-off)
        assert ok.sum() >= 15
        tol = 1e-9 * (span + np.abs(h.y[0]))[ok]
        assert np.all(np.abs(peaks.max[k] - h.y.max(axis=0))[ok] <= tol)
        assert np.all(np.abs(peaks.min[k] - h.y.min(axis=0))[ok] <= tol)
        assert np.all(np.abs(peaks.trim[k] - h.y[0])[ok] <= tol)
        np.testing.assert_array_equal(peaks.t_max[k][ok], h.t[np.argmax(h.y, axis=0)][ok])
        np.testing.assert_array_equal(peaks.t_min[k][ok], h.t[np.argmin(h.y, axis=0)][ok])


def _scenario(tmp_path, root, body: str, aircraft: str = "trainer.toml"):
    (tmp_path / "trainer.toml").write_text((root / "tests" / "data" / "trainer.toml").read_text())
    head = f'title = "loads"\naircraft = "{aircraft}"\n' if aircraft else 'title = "loads"\n'
    (tmp_path / "s.toml").write_text(head + body)
    return tmp_path / "s.toml"


LOADS = '''[[step]]
kind = "loads"
label = "gusts"
aero = ["QS"]
at_speeds = [55.0, 65.0]
models = ["linear"]
t_end = 2.0
dt = 0.005
gust = {H = [9.14, 40.0, 106.7], fg = 0.8}
mass_cases = [{name = "file"}, {name = "heavy", overrides = {"rigid.mass" = 950.0}}]
'''


def test_envelope_is_the_max_over_the_runs_and_names_the_case(tmp_path, root, trainer, runs):
    """Every case run again on its own (its aircraft, trim, linear model and gust): the envelope's max and min of
    each output are the max and min over those runs, set by the case the entry names, and the .npz holds every
    case's peaks. The file's mass case on the module's trainer (the same file, built apart from the run's)."""
    scen = _scenario(tmp_path, root, LOADS)
    assert main(["run", str(scen), "--out", str(tmp_path / "out"), "--quiet"], context=runs) == 0
    res = json.loads((tmp_path / "out" / "results.json").read_text())
    (e,) = res["loads_envelope"]
    assert e["n_cases"] == e["n_complete"] == 2 * 2 * 3 * 2 and not res["failures"]
    assert e["figure"] and (tmp_path / "out" / e["figure"]).stat().st_size > 1000
    data = np.load(tmp_path / "out" / e["cases_file"])
    names = list(data["output_names"])
    from flexsim.loads.cases import GustCase, gust_of

    peaks, models, lins = {}, {}, {}
    for i in range(e["n_cases"]):
        case = GustCase(i, str(data["mass_case"][i]), float(data["altitude_m"][i]), float(data["speed_m_s"][i]),
                        float(data["mach"][i]), float(data["H_m"][i]), float(data["U_ds_m_s"][i]),
                        str(data["sense"][i]))
        if case.mass_case not in models:
            models[case.mass_case] = trainer[1] if case.mass_case == "file" else build_model(
                load_aircraft(tmp_path / "trainer.toml", {"rigid.mass": 950.0}), "qs")
        model = models[case.mass_case]
        key = (case.mass_case, case.speed_m_s)
        if key not in lins:  # one trim, linear model and its discretization (LinearSimulator) per aircraft and speed
            tr = trim(model, FlightCondition("level", case.speed_m_s, 1.225), "flexible")
            lin = linearize(model, tr, "UA")
            lins[key] = (tr, lin, LinearSimulator(lin, 0.005))
        tr, lin, sim = lins[key]
        g = gust_of(case, _gust_table(), model, tr.x[model.layout.groups["R"]])
        h = sim.run(2.0, lambda t: np.zeros((len(model.controls), t.size)),
                    strip_wind_along_trim(model, lin.point, [g]))
        peaks[i] = {n: (h.output(n).max(), h.output(n).min()) for n in names}
    checked = 0
    for o in e["envelope"]:  # the symmetric loads (the fin's are zero to round-off in a vertical gust)
        if o["quantity"] not in ("load_factor", "root_bending", "root_shear") or \
                o["component"] not in (None, "wing_right", "wing_left", "htail_right", "htail_left"):
            continue
        checked += 1
        j = names.index(o["name"])
        mx = np.array([peaks[i][o["name"]][0] for i in range(e["n_cases"])])
        mn = np.array([peaks[i][o["name"]][1] for i in range(e["n_cases"])])
        scale = mx.max() - mn.min()
        assert o["max"] == pytest.approx(mx.max(), abs=1e-6 * scale)
        assert o["min"] == pytest.approx(mn.min(), abs=1e-6 * scale)
        assert o["max_case"]["index"] == int(np.argmax(mx)) and o["min_case"]["index"] == int(np.argmin(mn))
        k = o["max_case"]["index"]
        assert (o["max_case"]["H_m"], o["max_case"]["sense"], o["max_case"]["mass_case"]) == \
            (data["H_m"][k], data["sense"][k], data["mass_case"][k])
        np.testing.assert_allclose(data["max"][:, j], mx, atol=1e-6 * scale)
    assert checked >= 5


def _gust_table():
    from flexsim.scenario.schema import LoadsGustTable

    return LoadsGustTable(H=[9.14, 40.0, 106.7], fg=0.8)


def test_runs_stopped_at_a_limit_are_failures_not_envelope_values(tmp_path, root, runs):
    """A load-factor limit inside the envelope: the cases that reach it stop, are failure entries (exit status 3)
    and are left out of the envelope, whose max stays below the limit."""
    scen = _scenario(tmp_path, root, LOADS.replace('models = ["linear"]', 'models = ["linear"]\nlimits = '
                                                   '{load_factor = 2.2}'))
    assert main(["run", str(scen), "--out", str(tmp_path / "out"), "--quiet"], context=runs) == 3
    res = json.loads((tmp_path / "out" / "results.json").read_text())
    (e,) = res["loads_envelope"]
    stopped = e["n_cases"] - e["n_complete"]
    assert 0 < stopped < e["n_cases"]
    lines = [f for f in res["failures"] if "beyond 2.2" in f]
    assert len(lines) == stopped
    n = next(o for o in e["envelope"] if o["name"] == "load_factor")
    assert n["max"] <= 2.2
    data = np.load(tmp_path / "out" / e["cases_file"])
    assert (~data["complete"]).sum() == stopped


def test_small_gusts_give_the_same_envelope_nonlinear_and_linear(tmp_path, root, runs):
    """At gust amplitudes of 1 % of the trim angle of attack (0.01 alpha V ~ 0.06 m/s), the nonlinear model's
    envelope increments equal the linear model's (0.2 %), set by the same cases where there is no near tie. The
    nonlinear terms are of second order in the amplitude (below 1e-4 of the increments at this amplitude,
    tests/test_simulate.py); the rest is the ETD2 truncation of the nonlinear runs: with the default 20 ms steps
    the largest difference is 2.0 %, with 10 ms 0.41 %, with 5 ms (used here) 0.025 %, so 0.2 % holds that with
    a margin and fails for a truncation or a nonlinearity eight times larger. The nonlinear runs in the test's own
    process (--workers 1: the model, trim and right-hand side built once, not in two spawned workers; the same
    runs, run_task either way); the tasks on other processes are test_study's (its Dask cluster)."""
    body = LOADS.replace('models = ["linear"]', 'models = ["linear", "nonlinear"]\nstep = 0.005').replace(
        "fg = 0.8", "amplitude = 0.06").replace('mass_cases = [{name = "file"}, {name = "heavy", overrides = '
                                               '{"rigid.mass" = 950.0}}]', "")
    scen = _scenario(tmp_path, root, body)
    assert main(["run", str(scen), "--out", str(tmp_path / "out"), "--quiet", "--workers", "1"], context=runs) == 0
    res = json.loads((tmp_path / "out" / "results.json").read_text())
    lin, nl = (next(e for e in res["loads_envelope"] if e["model"] == m) for m in ("linear", "nonlinear"))
    assert lin["n_complete"] == nl["n_complete"] == lin["n_cases"] == 2 * 3 * 2
    per_case = np.load(tmp_path / "out" / lin["cases_file"])
    names = list(per_case["output_names"])
    checked = same = 0
    for a, b in zip(lin["envelope"], nl["envelope"]):
        if a["quantity"] not in ("load_factor", "root_bending", "root_shear", "tip_deflection"):
            continue
        if a["component"] not in (None, "wing_right", "wing_left", "htail_right", "htail_left"):
            continue
        j = names.index(a["name"])
        for key, sign in (("max", 1.0), ("min", -1.0)):
            ia, ib = a[f"{key}_case"]["increment"], b[f"{key}_case"]["increment"]
            assert ib == pytest.approx(ia, rel=2e-3), (a["name"], key)
            checked += 1
            # the same case sets it unless the runner-up is within the models' difference (a near tie)
            ranked = np.sort(sign * (per_case[key][:, j] - per_case["trim"][:, j]))[::-1]
            if ranked[0] - ranked[1] > 0.05 * abs(ia):
                assert a[f"{key}_case"]["index"] == b[f"{key}_case"]["index"], (a["name"], key)
                same += 1
    assert checked >= 10 and same >= 5


SECTION = '''[section]
a = -0.2
e = -0.1
mu = {mu}
r2 = 0.25
sigma = {sigma}
b = 0.3
omega_theta = {omega}
density = 1.225

[[step]]
kind = "loads"
label = "section"
aero = ["QS"]
case = "section"
at_speeds = [50.0]
t_end = 8.0
dt = 0.002
gust = {{n_H = 12, fg = {fg}, senses = ["positive"]}}
'''


def _section_envelope(tmp_path, mu, sigma, omega, fg):
    (tmp_path / "s.toml").write_text('title = "section"\n' + SECTION.format(mu=mu, sigma=sigma, omega=omega, fg=fg))
    assert main(["run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    res = json.loads((tmp_path / "out" / "results.json").read_text())
    (e,) = res["loads_envelope"]
    data = np.load(tmp_path / "out" / e["cases_file"])
    j = list(data["output_names"]).index("section.root_shear")
    return e, data["H_m"], data["max"][:, j] - data["trim"][:, j]


def test_worst_gradient_of_a_quasi_static_section_is_the_longest(tmp_path):
    """A stiff section (plunge 1000 rad/s, pitch 2000 rad/s; the gusts' frequencies pi V / H are 1.5-17 rad/s):
    its loads follow the gust quasi-statically, so the peak root shear is proportional to U_ds, which CS 25.341
    makes grow as H^(1/6): the worst gradient is the longest, and the peaks keep the H^(1/6) ratios to within
    the quasi-static error (pi V / (H omega_h))^2 < 3e-4."""
    e, H, peak = _section_envelope(tmp_path, 20.0, 0.5, 2000.0, 1.0)
    shear = next(o for o in e["envelope"] if o["name"] == "section.root_shear")
    assert shear["max_case"]["H_m"] == pytest.approx(106.7) and np.argmax(peak) == H.size - 1
    np.testing.assert_allclose(peak / peak[-1], (H / H[-1]) ** (1 / 6), rtol=1e-3)


def test_worst_gradient_of_a_dynamic_section_is_interior_near_resonance(tmp_path):
    """A section soft in plunge (5 rad/s, lightly damped: mass ratio 500) and stiff in pitch: a 1-cos pulse
    excites it most when its duration 2H/V is near the natural period (the shock spectrum of a versine pulse
    peaks for durations of about one period), so the worst gradient is interior, with 2H/V between 0.5 and 2
    periods of the plunge root of the section's own linear model; the longest gradients give less (dynamic
    amplification falling towards 1) despite U_ds growing as H^(1/6)."""
    from flexsim.api import wind_tunnel
    from flexsim.spec import typical_section

    e, H, peak = _section_envelope(tmp_path, 500.0, 0.01, 500.0, 0.1)
    k = int(np.argmax(peak))
    assert 0 < k < H.size - 1 and peak[k] > 1.05 * max(peak[0], peak[-1])
    spec = typical_section(-0.2, -0.1, 500.0, 0.25, 0.01, 0.3, 500.0, 1.225)
    model = build_model(spec, "qs")
    lam = np.linalg.eigvals(linearize(model, wind_tunnel(model, rho=1.225)(50.0), "CW:section").state_matrix())
    upper = lam[lam.imag > 0]
    plunge = upper[np.argmin(upper.imag)]  # 5 rad/s; pitch is at 500
    period = 2 * np.pi / plunge.imag
    assert 0.5 * period <= 2 * H[k] / 50.0 <= 2.0 * period
