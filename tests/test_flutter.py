"""Flutter and divergence of the typical section and the Goland wing against published values
(../shared/references/BENCHMARKS.md), by the p (Jones, Peters), p-k and V-g methods."""

import numpy as np
import pytest

from flexsim.equilibrium import Condition, clamped_equilibrium
from flexsim.model.build import build_model
from flexsim.model.linearize import linear_family, linearize
from flexsim.spec import load_aircraft, typical_section
from flexsim.stability.flutter import p_method, pk_method, vg_method

SECTION = (-0.2, -0.1, 20.0, 0.24, 0.4, 1.0, 100.0, 1.225)
RHO = 1.225


def eq_of(model, V):
    return clamped_equilibrium(model, Condition(V, RHO, g=0.0))


def family(model, view, circulatory=False):
    return linear_family(model, lambda V: eq_of(model, V), view, circulatory=circulatory)


def run_p(model, view, speeds, aero="US"):
    return p_method(family(model, view), speeds, aero)


def run_pk(model, view, speeds):
    return pk_method(family(model, view, circulatory=True), speeds)


def run_vg(model, view, V_ref, k):
    lin = family(model, view, circulatory=True)(V_ref)
    return vg_method(lin, linearize(model, lin.point.in_vacuum(), view, circulatory=True), k)


@pytest.fixture(scope="module")
def section():
    spec = typical_section(*SECTION)
    speeds = np.linspace(5.0, 320.0, 64)
    qs = build_model(spec, "qs")
    out = {
        "pk": run_pk(qs, "CW:section", speeds),
        "vg": run_vg(qs, "CW:section", 100.0, np.geomspace(0.02, 3.0, 200)),
        "jones": run_p(build_model(spec, "jones"), "CW:section", speeds),
        "peters": run_p(build_model(spec, "peters", n_peters=6), "CW:section", speeds),
        "qs": run_p(qs, "CW:section", speeds, "QS"),
    }
    return out


@pytest.mark.parametrize("method", ["pk", "vg"])
def test_section_theodorsen_flutter(section, method):
    f = section[method].flutter
    assert f.speed == pytest.approx(218.39, rel=3e-3)
    assert f.frequency == pytest.approx(64.90, rel=3e-3)
    assert f.mode.name == "section pitch 1"


def test_section_peters_flutter(section):
    f = section["peters"].flutter
    assert f.speed == pytest.approx(216.54, rel=3e-3)
    assert f.frequency == pytest.approx(65.45, rel=3e-3)


def test_section_jones_flutter_close_to_pk(section):
    assert section["jones"].flutter.speed == pytest.approx(section["pk"].flutter.speed, rel=1.5e-2)


@pytest.mark.parametrize("method", ["pk", "vg", "jones", "peters", "qs"])
def test_section_divergence_every_method(section, method):
    # V_D = b omega_theta sqrt(r^2 mu / (1 + 2a)) (BENCHMARKS.md)
    assert section[method].divergence.speed == pytest.approx(100.0 * np.sqrt(0.24 * 20 / 0.6), rel=1e-3)


def test_pk_frequency_equals_vg_frequency_at_zero_damping(section):
    assert section["pk"].flutter.frequency == pytest.approx(section["vg"].flutter.frequency, rel=5e-3)


@pytest.fixture(scope="module")
def goland(root):
    spec = load_aircraft(root / "aircraft" / "goland_wing.toml")
    speeds = np.linspace(10.0, 300.0, 60)
    qs, jones = build_model(spec, "qs"), build_model(spec, "jones")
    return {
        "spec": spec,
        "models": {"qs": qs, "jones": jones},
        "pk": run_pk(qs, "CW:wing", speeds),
        "vg": run_vg(qs, "CW:wing", 100.0, np.geomspace(0.02, 3.0, 200)),
        "jones": run_p(jones, "CW:wing", speeds),
        "peters": run_p(build_model(spec, "peters"), "CW:wing", speeds),
    }


def test_goland_pk_flutter(goland):
    f = goland["pk"].flutter
    assert f.speed == pytest.approx(136.98, rel=5e-3)
    assert f.frequency == pytest.approx(70.03, rel=5e-3)
    assert f.mode.name == "wing torsion 1"


def test_goland_peters_and_jones_flutter(goland):
    assert goland["peters"].flutter.speed == pytest.approx(136.98, rel=1e-2)
    assert goland["peters"].flutter.frequency == pytest.approx(70.03, rel=1e-2)
    assert goland["jones"].flutter.speed == pytest.approx(136.98, rel=2e-2)
    assert goland["jones"].flutter.frequency == pytest.approx(70.03, rel=2e-2)


def test_goland_vg_agrees_with_pk(goland):
    assert goland["vg"].flutter.speed == pytest.approx(goland["pk"].flutter.speed, rel=5e-3)
    assert goland["vg"].flutter.frequency == pytest.approx(goland["pk"].flutter.frequency, rel=5e-3)


def test_goland_divergence_consistent_across_methods(goland):
    speeds = [goland[m].divergence.speed for m in ("pk", "vg", "jones", "peters")]
    assert np.ptp(speeds) < 1e-3 * np.mean(speeds)
    # torsional divergence of a uniform cantilever strip wing: V_D^2 = (pi/2L)^2 GJ / (q-per-V^2 e c cla)
    e = (0.33 - 0.25) * 1.8288
    vd = np.sqrt((np.pi / (2 * 6.096)) ** 2 * 0.99e6 / (0.5 * RHO * 1.8288 * 2 * np.pi * e))
    assert np.mean(speeds) == pytest.approx(vd, rel=2e-3)


def test_no_crossing_is_reported_as_none(goland):
    res = run_p(goland["models"]["jones"], "CW:wing", np.linspace(10.0, 100.0, 10))
    assert res.flutter is None and res.divergence is None


def test_goland_flutter_converges_with_shape_functions(root, goland):
    """p-k flutter speed vs number of bending x torsion eigenfunctions (table in README; 4 x 4 is the file's)."""
    speeds = np.linspace(100.0, 160.0, 13)
    out = {}
    for n in (1, 2, 3, 4, 6):
        spec = load_aircraft(root / "aircraft" / "goland_wing.toml",
                             {"component.wing.n_flap": n, "component.wing.n_torsion": n})
        model = goland["models"]["qs"] if n == 4 else build_model(spec, "qs")
        out[n] = run_pk(model, "CW:wing", speeds).flutter.speed
    diffs = [abs(out[n] - out[6]) for n in (2, 3, 4)]
    assert diffs[0] < 2e-3 * out[6] and diffs[1] < 1e-4 * out[6] and diffs[2] < 2e-5 * out[6]
    assert out[6] == pytest.approx(136.98, rel=5e-3)


def test_the_p_method_for_divergence_reads_the_pk_linearizations(goland):
    """Few speeds (no speed polynomial): the p-k linearizes every speed and the p method finds the divergence on
    the same family, refining only the crossings that can be one; no speed is linearized twice, and the divergence
    is that of the p method on its own (every crossing refined)."""
    calls = {}
    fam = family(goland["models"]["qs"], "CW:wing", circulatory=True)

    def counted(V):
        calls[float(V)] = calls.get(float(V), 0) + 1
        return fam(V)

    speeds = np.linspace(150.0, 300.0, 6)
    res = pk_method(counted, speeds)
    assert max(calls.values()) == 1 and set(float(V) for V in speeds) <= set(calls)
    alone = p_method(family(goland["models"]["qs"], "CW:wing", circulatory=True), speeds, "US")
    assert res.divergence.speed == alone.divergence.speed


def test_a_step_equal_to_an_earlier_one_is_not_analysed_again(root, tmp_path, monkeypatch):
    """Two flutter steps that differ only in their labels get one analysis (RunContext.analysis) and the same
    entries; a step at another density is analysed on its own."""
    import flexsim.scenario.steps.flutter as steps
    from flexsim.scenario import run_scenario

    done = []
    real = steps.method_result

    def counted(ctx, spec, step, aero, method, cond):
        done.append(step.label)
        return real(ctx, spec, step, aero, method, cond)

    monkeypatch.setattr(steps, "method_result", counted)
    step = ('[[step]]\nkind = "flutter"\nlabel = "{}"\ncase = "CW:wing"\naero = ["US"]\nmethods = ["pk"]\n'
            'speeds = {{min = 100.0, max = 160.0, n = 13}}\ndensity = {}\n')
    path = tmp_path / "twice.toml"
    path.write_text(f'title = "twice"\naircraft = "{(root / "aircraft" / "goland_wing.toml").as_posix()}"\n'
                    + step.format("a", 1.225) + step.format("b", 1.225) + step.format("c", 1.0))
    res = run_scenario(path, tmp_path / "out", workers=1)
    assert done == ["a", "c"]
    by = {e["label"]: e for e in res["flutter"]}
    sw = {e["label"]: e for e in res["sweeps"]}
    assert by["a"]["speed_m_s"] == by["b"]["speed_m_s"] != by["c"]["speed_m_s"]
    assert sw["a"]["modes"] == sw["b"]["modes"]


def test_the_run_context_keeps_only_its_last_analyses():
    """RunContext.analysis keeps the last MAX_ANALYSES results (a study worker's context lives through all its
    points): a result asked again within them is not computed again, an older one is."""
    from flexsim.context import MAX_ANALYSES, RunContext

    ctx, calls = RunContext(), []
    for i in range(MAX_ANALYSES + 2):
        assert ctx.analysis(("inputs", i), lambda i=i: calls.append(i) or 10 * i) == 10 * i
    assert ctx.analysis(("inputs", MAX_ANALYSES + 1), lambda: calls.append("again")) == 10 * (MAX_ANALYSES + 1)
    assert ctx.analysis(("inputs", 0), lambda: calls.append("again") or 0) == 0
    assert calls == list(range(MAX_ANALYSES + 2)) + ["again"]
