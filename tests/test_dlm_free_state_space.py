"""The state space of the doublet lattice on a free aircraft (aero = 'US' with aero_theory = 'dlm': the p method,
stability and linearize steps): the model whose part holds the increment's fit about each trim as lag states
(model/parts/fitted_lattice.py FittedLatticeIncrement, linearized there: model/linearize.py increment_linearize).
Checks: the steps' roots are the linearized fitted part's (consistency); its phugoid and Dutch roll are p-k's on the
same loaded lattice (a second method); aero = 'QS' stays the vortex lattice's model; the exported model names its
lag states as a clamped wing's."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from flexsim.equilibrium.conditions import FlightCondition
from flexsim.equilibrium.free_flight import TrimSolver
from flexsim.linear.frequency import frequency_domain
from flexsim.model.build import build_model
from flexsim.model.linearize import full_linear_model, increment_linearize, linearize

sys.path.insert(0, str(Path(__file__).parent))
from test_dlm_loaded import _toml  # noqa: E402
from test_vlm import RHO, small_aircraft_data  # noqa: E402 - the light free aircraft

SPEED = 60.0


@pytest.fixture(scope="module")
def served(tmp_path_factory, light_dlm_trim):
    """The light aircraft (60 panels) at 60 m/s, sea level: a stability step (US, QS), a flutter step by the p
    method at 58 and 60 m/s and a linearize step (US), all with aero_theory = 'dlm'; and its trim and fitted linear
    model made here directly. The fits about each speed share one fitted model per run (model/fitted.py): the
    module's tests take 18 s of CPU (17.6-19.2 s in three runs; 38-45 s with one fitted model built per speed)."""
    from flexsim.scenario.runner import run as run_scenario

    tmp = tmp_path_factory.mktemp("dlmfree")
    (tmp / "small.toml").write_text(_toml(small_aircraft_data()))
    (tmp / "s.toml").write_text(f"""title = "small aircraft, dlm state space"
aircraft = "small.toml"

[[step]]
kind = "stability"
label = "stab"
aero_theory = "dlm"
aero = ["US", "QS"]
at_speeds = [{SPEED}]

[[step]]
kind = "flutter"
label = "p"
aero_theory = "dlm"
aero = ["US"]
methods = ["p"]
speeds = {{min = 58.0, max = {SPEED}, n = 2}}

[[step]]
kind = "linearize"
label = "lin"
aero_theory = "dlm"
aero = ["US"]
at_speeds = [{SPEED}]
""")
    run_scenario(tmp / "s.toml", tmp / "run", figures=False)
    res = json.loads((tmp / "run/results.json").read_text())
    model, tr = light_dlm_trim  # the same aircraft trimmed at SPEED (conftest; shared with test_dlm_loaded)
    return res, tmp / "run", model, tr, increment_linearize(model, tr, "UA", outputs=False, winds=False)


def _closest(w, targets):
    return np.array([w[int(np.argmin(np.abs(w - t)))] for t in targets])


def test_steps_are_served_and_report_the_fit(served):
    res, _, _, _, lin = served
    assert not res["failures"], res["failures"]
    us = [e for e in res["stability"] if e["aero"] == "US"]
    assert len(us) == 1 and us[0]["aero_fit"]["n_lag_states"] == lin.n - 32  # 32: UA without the fit
    assert us[0]["aero_fit"]["max_relative_error"] == pytest.approx(lin.aero_fit.max_error, rel=1e-9)
    assert "roger4" in us[0]["aero_model"]
    (fl,) = [e for e in res["flutter"] if e["method"] == "p"]
    assert fl["aero_fit"]["n_lag_states"] == lin.n - 32 and fl["aero_theory"] == "dlm"


def test_roots_are_the_linearized_fitted_parts(served):
    """Consistency: the stability entry's eigenvalues and the p method's roots at 60 m/s are those of the fitted
    part's model linearized at the trim (increment_linearize, made here), to 1e-7 of the largest root's size."""
    res, _, _, _, lin = served
    w = np.linalg.eigvals(lin.state_matrix())
    scale = np.abs(w).max()
    (us,) = [e for e in res["stability"] if e["aero"] == "US"]
    got = np.array([a + 1j * b for a, b in us["eigenvalues"]])
    assert got.size == w.size
    assert np.abs(_closest(w, got) - got).max() <= 1e-7 * scale
    (sw,) = [e for e in res["sweeps"] if e["method"] == "p"]
    at = [np.asarray(m["re"])[-1] + 1j * np.asarray(m["im"])[-1] for m in sw["modes"]]
    assert sw["speeds"][-1] == pytest.approx(SPEED)
    assert len(at) > 0 and np.abs(_closest(w, at) - np.asarray(at)).max() <= 1e-7 * scale


def test_flight_modes_against_pk_on_the_loaded_lattice(served):
    """Second method: p-k on the same loaded lattice (stability/pk.py solve_modes, started from the fitted
    roots). The phugoid and the Dutch roll agree within 1 % of |p|, well inside the fit's error (13 % at its
    worst, rms 6 %): measured phugoid -0.00049 + 0.18696i against p-k's -0.00069 + 0.18700i (0.11 % of |p|),
    Dutch roll -0.8696 + 4.1864i against -0.8682 + 4.1858i (0.04 %). The short period does not and is not asserted:
    the coarse lattice's fit is 13 % off at its worst and its grid ends at k = 0.30 (-4.41 + 5.39i against p-k's
    -4.84 + 4.38i, README)."""
    from flexsim.stability.pk import solve_modes

    _, _, model, tr, lin = served
    ld = linearize(model, tr, "UA", outputs=False, circulatory=True)
    fd = frequency_domain(ld)
    w, v = np.linalg.eig(lin.state_matrix())
    n = ld.n
    b = lin.aero_fit.fit.b_ref
    for target in (0.187j, -0.87 + 4.19j):
        j = int(np.argmin(np.abs(w - target)))
        pk = solve_modes(fd, SPEED, b, w[j:j + 1], v[:n, j:j + 1] / np.linalg.norm(v[:n, j])).p[0]
        assert abs(pk - w[j]) < 1e-2 * abs(pk), (w[j], pk)


def test_the_fits_about_the_trims_share_one_model(served):
    """The models of the increment's fits about the trims of one aircraft are one model's expressions with the fit's
    numbers in p (model/fitted.py): the model of the fit at 58 m/s, taken from the one built for the fit at 60 m/s
    (the fixture's), shares its functions and is the model built for that fit alone: residual and linear model
    equal to 1e-12 of their size."""
    from flexsim.model.linearize import fitted_part_model

    _, _, model, tr, _ = served
    shared = fitted_part_model(model, tr)[0]
    tr58 = TrimSolver(model, "flexible").solve(FlightCondition("level", 58.0, RHO, altitude=0.0))
    fm, feq, fit = fitted_part_model(model, tr58)
    assert fm.functions is shared.functions and not np.array_equal(fit.x_trim, shared.aero_parts[0].fit.x_trim)
    alone = build_model(model.spec, theory="dlm", fit=fit)
    assert alone.functions is not fm.functions
    rng = np.random.default_rng(0)
    args = (rng.normal(size=feq.x.size), feq.x + 1e-2 * rng.normal(size=feq.x.size), feq.u, feq.w + 0.1, feq.p)
    r, r0 = (np.asarray(m.functions.residual()(*args)) for m in (fm, alone))
    assert np.abs(r - r0).max() <= 1e-12 * np.abs(r0).max()
    a, b = (full_linear_model(m, feq, outputs=False, winds=False) for m in (fm, alone))
    for name in ("E", "J", "B_u"):
        x, x0 = getattr(a, name), getattr(b, name)
        assert np.abs(x - x0).max() <= 1e-12 * np.abs(x0).max(), name


def test_quasi_steady_stays_the_vortex_lattices(served, light_vlm_trim):
    """aero = 'QS' on the loaded form: no fit, the vortex lattice's quasi-steady model (its eigenvalues, 1e-9)."""
    res, _, model, tr, _ = served
    (qs,) = [e for e in res["stability"] if e["aero"] == "QS"]
    assert qs.get("aero_fit") is None
    vlm, tv = light_vlm_trim  # small_aircraft with the vortex lattice trimmed at SPEED (conftest)
    w = np.linalg.eigvals(linearize(vlm, tv, "UA", outputs=False).state_matrix())
    got = np.array([a + 1j * b for a, b in qs["eigenvalues"]])
    assert got.size == w.size and np.abs(_closest(w, got) - got).max() <= 1e-9 * np.abs(w).max()


def test_exported_model_names_its_lag_states(served):
    """The linearize step's export: the fitted part's lag states named as a clamped wing's (<coordinate>.rfa_lag<l>,
    the controls', the body velocities', gust_angle.rfa_lag<l>), the fit in the entry, the matrices the model's."""
    res, out, _, _, lin = served
    (e,) = res["linear_models"]
    assert e["aero_fit"]["n_lag_states"] == lin.n - 32 and e["n_states"] == lin.n
    f = np.load(out / e["files"]["npz"], allow_pickle=False)
    names = [str(s) for s in f["state_names"]]
    assert names[:32] == list(lin.state_names[:32])
    lags = names[32:]
    assert all(".rfa_lag" in s for s in lags) and any(s.startswith("gust_angle.") for s in lags)
    assert any(s.startswith("wing_right.") for s in lags) and any(s.startswith("aileron.") for s in lags)
    w = np.linalg.eigvals(f["A"])
    w0 = np.linalg.eigvals(lin.state_matrix())
    assert np.abs(_closest(w0, w) - w).max() <= 1e-7 * np.abs(w0).max()


def soft_wing_data() -> dict:
    """The light aircraft with heavy, soft wings (40 kg/m, I_theta 4 kg m, EI 4e5 N m^2, GJ 1e4 N m^2, the centre
    of mass 0.3 chord aft of the elastic axis): a wing torsion flutters at about 44 m/s inside the lattice's
    reduced-frequency grid (k_max 0.30)."""
    d = small_aircraft_data()
    for c in d["component"]:
        if c["kind"] == "wing":
            for st in c["station"]:
                st.update(m=40.0, I_theta=4.0, EI_flap=4e5, GJ=1e4, cg_offset=0.3)
    return d


def test_elastic_crossing_against_pk(tmp_path):
    """An elastic crossing, the p method on the fitted increment against p-k on the same loaded lattice (flutter
    step, speeds 44 and 44.4 m/s, the crossing interpolated between them): within 1 % in speed and 2 % in frequency,
    inside the fit's error (13 % at its worst). Measured: p 44.1700 m/s, 22.914 rad/s; p-k 44.1666 m/s, 22.923
    rad/s (+0.008 %, -0.04 %; over 43-47 m/s in 5 speeds the same to 1e-4). The soft wings' trims at the speeds
    the p method brackets the crossing with, their fits (one fitted model and its jacobians for all of them) and
    p-k; the crossing needs a wing softer than the shared fixture's, whose elastic modes lie above the grid."""
    from flexsim.scenario.runner import run as run_scenario

    (tmp_path / "soft.toml").write_text(_toml(soft_wing_data()))
    (tmp_path / "s.toml").write_text("""title = "soft-winged light aircraft, dlm flutter"
aircraft = "soft.toml"

[[step]]
kind = "flutter"
label = "fl"
aero_theory = "dlm"
aero = ["US"]
methods = ["p", "pk"]
speeds = {min = 44.0, max = 44.4, n = 2}
""")
    run_scenario(tmp_path / "s.toml", tmp_path / "run", figures=False)
    res = json.loads((tmp_path / "run/results.json").read_text())
    assert not res["failures"], res["failures"]
    fl = {e["method"]: e for e in res["flutter"]}
    p, pk = fl["p"], fl["pk"]
    assert "torsion" in p["mode"] and "torsion" in pk["mode"]
    assert p["aero_fit"]["n_lag_states"] > 0 and pk.get("aero_fit") is None
    assert p["speed_m_s"] == pytest.approx(pk["speed_m_s"], rel=1e-2)
    assert p["frequency_rad_s"] == pytest.approx(pk["frequency_rad_s"], rel=2e-2)


def test_symmetric_views_are_refused():
    """The fitted increment's lag states have no mirror image: a ':sym' / ':anti' view is refused (NotAvailable, a
    failure entry), not projected on a basis that leaves them out."""
    from flexsim.errors import NotAvailable
    from flexsim.linear.view import View
    from flexsim.model.linearize import check_fit_view

    assert check_fit_view(View.parse("RA")) == View.parse("RA")
    for text in ("UA:sym", "RA:anti"):
        with pytest.raises(NotAvailable, match="mirror"):
            check_fit_view(View.parse(text))
