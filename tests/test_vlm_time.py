"""Time runs with the vortex lattice (aero_theory = "vlm", quasi-steady: the panels' pressures follow their
normalwash at once, flexsim/model/parts/vlm.py) on the light aircraft of tests/test_vlm.py at 60 m/s, sea level,
against independent references: the quasi-steady plunge through a 1-cos gust with the lattice's own lift slope
(Pratt's equation of motion with C(k) = 1), the stability step's short-period and phugoid roots read from the
responses by the matrix pencil, and the nonlinear run equal to the linear one to second order in the gust. A
scenario step with aero = ["US", "QS"] runs QS and says what to use for US. The module takes about a minute."""

import json

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from flexsim import api
from flexsim.aero.gusts import OneMinusCosine
from flexsim.equilibrium.conditions import FlightCondition
from flexsim.equilibrium.free_flight import TrimSolver
from flexsim.model.build import build_model
from flexsim.model.linearize import linearize, point_at
from flexsim.simulate.etd import internal_step
from flexsim.simulate.inputs import ControlInput
from flexsim.spec import aircraft_from_dict

from test_dlm_loaded import _toml
from test_dlm_time import pencil
from test_vlm import small_aircraft_data

RHO, V, G = 1.225, 60.0, 9.80665
S_REF = 8.5  # m^2, the light aircraft's reference area


def _trimmed(data):
    model = build_model(aircraft_from_dict(data, "small.toml"), theory="vlm")
    tr = TrimSolver(model, "flexible").solve(FlightCondition("level", V, RHO, altitude=0.0))
    assert tr.converged, tr.status
    return model, tr


@pytest.fixture(scope="module")
def small(light_vlm_trim):
    """The light aircraft (tests/test_vlm.py small_aircraft) trimmed at 60 m/s (conftest.light_vlm_trim: _trimmed
    of its data, shared with test_dlm_loaded and test_dlm_free_state_space), with one run context."""
    model, tr = light_vlm_trim
    return model, tr, api.RunContext()


def _gust(tr, model, U, H):
    R0 = tr.x[model.layout.groups["R"]]
    return OneMinusCosine(U, H, R0[0] + 5.0, (0.0, 0.0, -1.0))  # upward, its front 5 m ahead of O


# --------------------------------------------------------------------------- Pratt's plunge, quasi-steady

def lift_slope(model, tr) -> float:
    """The trimmed aircraft's lift slope a = dL/dalpha / (q S) from the lattice's loads at the trim state with
    the airspeed turned by +-1e-4 rad (everything else held: the elevator, the elastic coordinates)."""
    g = model.layout.groups
    xd = point_at(model, tr.x, tr.u, tr.w, tr.p).xdot
    loads = model.functions.dense("loads")

    def lift(alpha):
        x = tr.x.copy()
        x[g["V"]] = V * np.array([np.cos(alpha), 0.0, np.sin(alpha)])
        F = np.asarray(loads(xd, x, tr.u, tr.w, tr.p)[0]).ravel()[0:3]
        return float(F @ np.array([np.sin(alpha), 0.0, -np.cos(alpha)]))

    a0, h = np.radians(tr.unknowns["alpha_deg"]), 1e-4
    return (lift(a0 + h) - lift(a0 - h)) / (2 * h) / (0.5 * RHO * V * V * S_REF)


def plunge_peak(a, mass, U, H) -> float:
    """Peak load-factor increment of a point aircraft plunging through the 1-cos gust with quasi-steady lift
    (Pratt & Walker, NACA Report 1206, 1954, their equation of motion with the lift growth functions = 1):
    m dw/dt = q S a (U_g(t) - w) / V, dn = m (dw/dt) / W; the unalleviated (sharp-edged, frozen aircraft)
    value rho V a U / (2 W / S) times the quasi-steady alleviation factor."""
    tau = 2 * mass / (RHO * S_REF * a * V)
    T = 2 * H / V

    def Ug(t):
        return 0.5 * U * (1 - np.cos(np.pi * V * t / H)) if 0.0 <= t <= T else 0.0

    sol = solve_ivp(lambda t, w: [(Ug(t) - w[0]) / tau], (0.0, T), [0.0], rtol=1e-11, atol=1e-13,
                    dense_output=True, max_step=T / 200)
    t = np.linspace(0.0, T, 40001)
    return float(np.max([(Ug(s) - w) / tau for s, w in zip(t, sol.sol(t)[0])]) / G)


@pytest.fixture(scope="module")
def pitch_held():
    """The light aircraft with its pitch and yaw inertia 1e4 times larger (Pratt's plunge: the pitch does not
    follow the gust) and its surfaces 1000 times stiffer (the rigid lift slope), trimmed at 60 m/s."""
    data = small_aircraft_data()
    data["rigid"]["inertia"].update(Iyy=1.2e7, Izz=1.2e7)
    for c in data["component"]:
        for st in c["station"]:
            st["EI_flap"] = st["GJ"] = 2e9
    return _trimmed(data)


def test_gust_load_factor_is_the_quasi_steady_plunge(pitch_held):
    """Peak load-factor increment through a 1 m/s upward 1-cos gust against the plunge of a point aircraft with
    the lattice's own lift slope (plunge_peak; a = 6.008 per rad on S = 8.5 m^2, mass 614.6 kg: the
    unalleviated rho V a U / (2 W / S) = 0.3114). The lattice's aircraft meets the gust at its wing first and its
    tail 4.75 m later (gust penetration, which the point aircraft has not): measured -1.39 % at H = 30 m,
    -0.14 % at H = 120 m (the linear run); the nonlinear run within 1e-3 of the linear one."""
    model, tr = pitch_held
    a = lift_slope(model, tr)
    assert a == pytest.approx(6.008, abs=2e-3)
    W = float(np.linalg.norm(np.asarray(model.functions.dense("loads")(
        point_at(model, tr.x, tr.u, tr.w, tr.p).xdot, tr.x, tr.u, tr.w, tr.p)[0]).ravel()[12:15]))
    mass = W / G
    assert RHO * V * a * 1.0 / (2 * W / S_REF) == pytest.approx(0.3114, abs=1e-4)
    err = {}
    for H in (30.0, 120.0):
        h = api.time_run(model, tr, 2 * H / V + 0.5, 0.005, [_gust(tr, model, 1.0, H)], linear=True)
        assert h.complete
        n = h.output("load_factor")
        err[H] = float(np.max(n - n[0])) / plunge_peak(a, mass, 1.0, H) - 1
    assert err[30.0] == pytest.approx(-0.0139, abs=1e-3)
    assert abs(err[120.0]) < 2e-3 and abs(err[120.0]) < 0.2 * abs(err[30.0])  # penetration fades as H grows
    hn = api.time_run(model, tr, 1.0 + 0.5, 0.005, [_gust(tr, model, 1.0, 30.0)])
    nn = hn.output("load_factor")
    assert hn.complete and float(np.max(nn - nn[0])) / plunge_peak(a, mass, 1.0, 30.0) - 1 == pytest.approx(
        err[30.0], abs=1e-3)


# --------------------------------------------------------------------------- the stability step's roots

def _root(modes, name) -> complex:
    (z,) = [m.eigenvalue for m in modes if m.name == name]
    return z


def test_elevator_doublet_responses_have_the_stability_roots(small):
    """A 0.5 deg elevator doublet (0.3 s each way from 0.1 s): the matrix pencil (Hua & Sarkar 1990) on the pitch
    rate from 0.8 s to 3 s (4 poles) gives the short period, on the forward speed from 5 s to 80 s (4 poles) the
    phugoid, of the nonlinear run (exponential integrator) and of the linear one (exact discretization), against
    the eigenvalues of the linear model of the trim (flexsim.modes: short period -4.0990 +- 4.9807i, phugoid
    -2.93e-4 +- 0.18699i). Measured: linear 1e-5 (short period), 1e-8 (phugoid); nonlinear 5e-4, 1e-6."""
    model, tr, ctx = small
    roots = api.modes(linearize(model, tr, "UA", outputs=False))
    sp, ph = _root(roots, "short period"), _root(roots, "phugoid")
    assert sp == pytest.approx(-4.099 + 4.981j, abs=2e-3) and ph == pytest.approx(-2.93e-4 + 0.18699j, abs=1e-5)
    inp = [ControlInput("elevator", "doublet", np.radians(0.5), 0.1, 0.3)]
    g = model.layout.groups
    q_rate, u_speed = g["omega"][1], g["V"][0]
    for linear, tol_sp, tol_ph in ((True, 1e-4, 1e-7), (False, 2e-3, 5e-6)):
        short = api.time_run(model, tr, 3.0, 0.01, inputs=inp, linear=linear, context=ctx)
        long = api.time_run(model, tr, 80.0, 0.1, inputs=inp, linear=linear, step=0.1, context=ctx)
        assert short.complete and long.complete
        m = short.t >= 0.8
        z = pencil(short.x[m, q_rate], 0.01, 4)
        assert np.min(np.abs(z - sp)) < tol_sp * abs(sp), (linear, z, sp)
        m = long.t >= 5.0
        z = pencil(long.x[m, u_speed], 0.1, 4)
        assert np.min(np.abs(z - ph)) < tol_ph, (linear, z, ph)  # rad/s
        assert abs(z[np.argmin(np.abs(z - ph))].real - ph.real) < 0.02 * abs(ph.real)  # its damping, 2 %


# --------------------------------------------------------------------------- nonlinear = linear + O(U^2)

def test_nonlinear_run_is_the_linear_one_to_second_order(small):
    """Load factor through 1-cos gusts (H = 15 m) of +-1 and +-2 m/s: the nonlinear runs' even part
    (n(U) + n(-U)) / 2 - n_trim is of second order in U (the +-2 m/s one 4 times the +-1 m/s one: measured
    3.9985, its shape to 5e-4), their odd part (n(U) - n(-U)) / 2 is the linear run's to third order plus the
    schemes' discretization (ETD2 at 0.02 s, the linear run's first-order hold at 5 ms: measured 0.16 % of its
    peak at 1 m/s)."""
    model, tr, ctx = small

    def n(U, linear=False):
        return api.time_run(model, tr, 1.5, 0.005, [_gust(tr, model, U, 15.0)], linear=linear,
                            context=ctx).output("load_factor")

    lin = n(1.0, True)
    n0 = lin[0]
    lin = lin - n0
    even = {}
    for U in (1.0, 2.0):
        up, down = n(U), n(-U)
        even[U] = 0.5 * (up + down) - n0
        odd = 0.5 * (up - down)
        assert np.abs(odd - U * lin).max() < 3e-3 * U * np.abs(lin).max()
    assert np.abs(even[2.0]).max() / np.abs(even[1.0]).max() == pytest.approx(4.0, rel=2e-3)
    assert np.abs(even[2.0] - 4 * even[1.0]).max() < 2e-3 * np.abs(even[2.0]).max()
    assert 1e-4 < np.abs(even[1.0]).max() < 1e-2 * np.abs(lin).max()  # a small but present second-order part


# --------------------------------------------------------------------------- a scenario step

def test_time_steps_with_the_lattice(small, tmp_path):
    """A scenario (the light aircraft's file): a gust step with aero = ["US", "QS"] and an elevator doublet step,
    each linear and nonlinear. US is a failure entry naming aero = 'QS' and aero_theory = 'dlm', and QS runs
    anyway; the entries carry aero_theory = 'vlm' and aero_model 'vortex-lattice', the recordings name the
    aerodynamics; the step's nonlinear gust run is the API's (integrator and step alike, its own trim) to 1e-6."""
    from test_exact_recording import _entities

    from flexsim.scenario.runner import run as run_scenario

    (tmp_path / "small.toml").write_text(_toml(small_aircraft_data()))
    common = 'kind = "time"\naero_theory = "vlm"\nat_speeds = [60.0]\nmodels = ["linear", "nonlinear"]\n' \
             'compiled = false\n'
    (tmp_path / "s.toml").write_text(f"""title = "small aircraft, vlm time runs"
aircraft = "small.toml"

[[step]]
label = "gust"
{common}aero = ["US", "QS"]
t_end = 1.0
dt = 0.005
gust = {{H = [9.0], amplitude = 0.5, start_distance = 5.0}}

[[step]]
label = "elevator"
{common}aero = ["QS"]
t_end = 1.5
dt = 0.01
inputs = [{{control = "elevator", shape = "doublet", amplitude = 0.5, start = 0.1, duration = 0.3}}]
""")
    run_scenario(tmp_path / "s.toml", tmp_path / "run", figures=False)
    res = json.loads((tmp_path / "run/results.json").read_text())
    (failure,) = res["failures"]
    assert failure.startswith("gust: US:") and "aero = 'QS'" in failure and "aero_theory = 'dlm'" in failure
    runs = {(e["label"], e["model"]): e for e in res["time_runs"]}
    assert sorted(runs) == [("elevator", "linear"), ("elevator", "nonlinear"), ("gust", "linear"),
                            ("gust", "nonlinear")]
    for e in runs.values():
        assert e["complete"] and e["aero"] == "QS" and e["aero_theory"] == "vlm"
        assert e["aero_model"] == "vortex-lattice"
        (text,) = _entities(tmp_path / "run" / e["rrd"])["/run"][0].column("TextDocument:text").to_pylist()[0]
        assert "aerodynamics: vortex-lattice (aero_theory = 'vlm')" in text
    g = runs["gust", "nonlinear"]
    assert g["peak_incremental_load_factor"] > 0.05 and g["disturbance"]["gust_H_m"] == 9.0
    e = runs["elevator", "linear"]
    assert e["peak_incremental_load_factor"] < 0  # elevator trailing edge down first: the nose pitches down
    model, tr, ctx = small
    R0 = tr.x[model.layout.groups["R"]]
    nose = max(float(np.max(model.wind_points[:, 0])), 0.0)
    gust = OneMinusCosine(0.5, 9.0, R0[0] + nose + 5.0, (0.0, 0.0, -1.0))
    step = internal_step(V, 0.005, None, (9.0,), (), None)  # the step's ETD2 step (scenario/steps/time.py)
    h = api.time_run(model, tr, 1.0, 0.005, [gust], step=step, context=ctx)
    n = h.output("load_factor")
    dn = n - n[0]
    # the step's trim is its own solve (measured 1.4e-8 apart: the trims' tolerance)
    assert float(dn[np.argmax(np.abs(dn))]) == pytest.approx(g["peak_incremental_load_factor"], rel=1e-6)
