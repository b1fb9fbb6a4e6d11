"""The scenario runner: one error policy (a failure entry, the scenario goes on, results written, exit 3),
typed records merged from study points whatever their kind, structured progress events, trims that do not
depend on what was solved before them, and the public API's face."""

import json
import os
import subprocess
import sys

import numpy as np

from flexsim.cli import main
from flexsim.results import REGISTRY, Results
from flexsim.scenario.progress import PointFinished, StepStarted, StudyStarted
from flexsim.scenario.runner import run

JET_TRIMS = """title = "beyond the table"
aircraft = "jet.toml"

[[step]]
kind = "trim"
label = "trims"
aero = ["QS"]
at_machs = [0.5, 0.95, 0.6]

[[step]]
kind = "stability"
label = "after"
case = "QR"
aero = ["QS"]
at_machs = [0.5]
"""


def test_a_trim_beyond_the_compressibility_table_is_a_failure_and_the_run_goes_on(tmp_path, root):
    """The business jet's Mach table ends at 0.85: the trim at M 0.95 is a failure entry; the trims at M 0.5 and
    0.6 and the next step run, everything is written, and the exit status is 3."""
    (tmp_path / "jet.toml").write_text((root / "aircraft" / "business_jet.toml").read_text())
    (tmp_path / "s.toml").write_text(JET_TRIMS)
    assert main(["run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"), "--quiet"]) == 3
    res = json.loads((tmp_path / "out" / "results.json").read_text())
    assert [round(t["mach"], 3) for t in res["trim"] if t["step"] == "trims"] == [0.5, 0.6]
    assert len(res["failures"]) == 1 and "outside the correction table" in res["failures"][0]
    assert res["stability"] and res["stability"][0]["n_states"] == 12
    assert (tmp_path / "out" / "report.html").exists()


STUDY = """title = "every kind in a study"
aircraft = "goland.toml"

[[step]]
kind = "flutter"
label = "sweep"
case = "CW:wing"
aero = ["US"]
methods = ["p"]
speeds = {{min = 100.0, max = 160.0, n = 7}}

[[step]]
kind = "modes"
label = "table"
case = "CW:wing"
aero = ["QS"]
at_speeds = [50.0]
n_modes = 4

[[step]]
kind = "stability"
label = "study flutter"
case = "CW:wing"
aero = ["QS"]
at_speeds = [50.0]

[[study]]
label = "torsion stiffness"
steps = ["sweep", "table"]
parameters = [{{name = "k", values = [0.9, 1.1], set = {{{gj}}}}}]
"""


GJ = ", ".join(f'"component.wing.station.{i}.GJ" = "0.99e6*k"' for i in (1, 2))


def test_study_points_keep_records_of_every_kind(tmp_path, root):
    """A modes step inside a study gives its tables (tagged with the study and point), beside the flutter
    entries; progress arrives as typed events."""
    (tmp_path / "goland.toml").write_text((root / "aircraft" / "goland_wing.toml").read_text())
    (tmp_path / "s.toml").write_text(STUDY.format(gj=GJ))
    events = []
    res = run(tmp_path / "s.toml", tmp_path / "out", events.append, workers=1).to_json()
    tables = [m for m in res["modes"] if m.get("study") == "torsion stiffness"]
    assert sorted(m["point"] for m in tables) == [0, 1] and all(len(m["modes"]) == 4 for m in tables)
    assert {m["kind"] for t in tables for m in t["modes"]} == {"elastic"}
    assert len([f for f in res["flutter"] if f.get("study")]) == 2
    assert any(isinstance(e, StudyStarted) and e.n_points == 2 for e in events)
    assert sum(isinstance(e, PointFinished) for e in events) == 2
    assert any(isinstance(e, StepStarted) and e.step == "study flutter" for e in events)


def test_the_progress_display_takes_any_label(tmp_path, root, monkeypatch, capsys):
    """A step labelled "study ..." on a terminal (the old string-parsing display crashed on it)."""
    (tmp_path / "goland.toml").write_text((root / "aircraft" / "goland_wing.toml").read_text())
    text = STUDY.format(gj=GJ).split("[[study]]")[0].replace('label = "sweep"', 'label = "study [red]x"')
    (tmp_path / "s.toml").write_text(text)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert main(["run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out")]) == 0


def test_every_record_kind_is_serialized_and_merged():
    """Results serializes every registered record class under its category, and a study merge keeps each."""
    from dataclasses import fields

    sample = Results()
    for cls in REGISTRY.values():
        kw = {f.name: _dummy(f) for f in fields(cls) if _required(f)}
        sample.add(cls(**kw))
    merged = Results()
    merged.merge(sample, "s", 3, "point")
    data = merged.to_json()
    for category in REGISTRY:
        assert len(data[category]) == 1, category


def _required(f):
    from dataclasses import MISSING

    return f.default is MISSING and f.default_factory is MISSING


def _dummy(f):
    t = str(f.type)
    if "dict" in t:
        return {}
    if "list" in t:
        return []
    if "bool" in t:
        return True
    if "int" in t or "float" in t:
        return 1.0
    return "x"


def test_a_trim_does_not_depend_on_the_trims_solved_before_it(root):
    """Without an explicit start, a trim is the same bit for bit whatever the solver solved before."""
    from flexsim.equilibrium import FlightCondition, TrimSolver
    from flexsim.model.build import build_model
    from flexsim.spec import load_aircraft

    model = build_model(load_aircraft(root / "tests" / "data" / "trainer.toml"), "qs")
    a = TrimSolver(model, "flexible").solve(FlightCondition("level", 60.0, 1.225))
    solver = TrimSolver(model, "flexible")
    for V in (40.0, 80.0, 55.0):
        solver.solve(FlightCondition("level", V, 1.225))
    b = solver.solve(FlightCondition("level", 60.0, 1.225))
    assert a.converged and np.array_equal(a.x, b.x) and np.array_equal(a.u, b.u)


def test_the_public_api_and_the_matplotlib_backend(root):
    """``import flexsim`` offers the API; importing it and drawing a figure leave matplotlib's backend alone;
    flexsim.aero.theodorsen(k) is C(k): 1 at k = 0, and Theodorsen's table at k = 0.5 (F 0.5979, G -0.1507)."""
    import flexsim

    c = flexsim.aero.theodorsen(np.array([0.0, 0.5]))
    assert c[0] == 1.0 and abs(c[1] - (0.5979 - 0.1507j)) < 2e-4
    for name in ("load_aircraft", "build_model", "trim", "linearize", "modes", "pk_method", "time_run",
                 "run_scenario", "to_control", "View"):
        assert callable(getattr(flexsim, name)), name
    code = ("import matplotlib; matplotlib.use('svg'); import flexsim, flexsim.output.plots as p; "
            "from pathlib import Path; import tempfile; "
            "p.study_plot({'parameters': [{'name': 'x', 'values': [1, 2]}], 'grid': [[1], [2]], 'points': "
            "[{'index': 0, 'flutter': [{'step': 's', 'aero': 'US', 'method': 'p', 'speed_m_s': 1.0}]}, "
            "{'index': 1, 'flutter': [{'step': 's', 'aero': 'US', 'method': 'p', 'speed_m_s': 2.0}]}]}, 't', "
            "Path(tempfile.mkdtemp()) / 'a.png'); print(matplotlib.get_backend())")
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=root)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "svg"


def test_results_json_has_every_category(tmp_path, root):
    (tmp_path / "goland.toml").write_text((root / "aircraft" / "goland_wing.toml").read_text())
    (tmp_path / "s.toml").write_text(STUDY.format(gj=GJ).split("[[step]]\nkind = \"modes\"")[0])
    res = run(tmp_path / "s.toml", tmp_path / "out", workers=1).to_json()
    assert set(REGISTRY) <= set(res)


TRIMS = """title = "trims"
aircraft = "trainer.toml"

[[step]]
kind = "trim"
label = "trims"
aero = ["QS"]
at_speeds = {speeds}
"""


def test_runs_sharing_a_run_context_build_once_and_give_the_same_results(tmp_path, root, monkeypatch):
    """Two runs given one run context (runner.run's ``context``, the CLI's in Python) in one process: the second
    builds no model and no trim solver (the first's serve it), and its results equal, bit for bit, those of the
    same scenario run with a context of its own (a context keeps what is built, never a trim: the trims at
    other speeds solved before change nothing). The second run reads a copy of the aircraft file: a model is
    the aircraft's content's, not its path's (context.spec_key)."""
    from flexsim.context import RunContext
    from flexsim.model import build
    from flexsim.study import without_times

    for folder in (tmp_path, tmp_path / "copy"):  # the second run reads a copy of the aircraft file
        folder.mkdir(exist_ok=True)
        (folder / "trainer.toml").write_text((root / "tests" / "data" / "trainer.toml").read_text())
    (tmp_path / "a.toml").write_text(TRIMS.format(speeds="[40.0, 80.0]"))
    (tmp_path / "b.toml").write_text(TRIMS.format(speeds="[60.0, 55.0]"))
    (tmp_path / "copy" / "b.toml").write_text(TRIMS.format(speeds="[60.0, 55.0]"))
    built = []
    real = build.build_model
    monkeypatch.setattr(build, "build_model", lambda *a, **k: built.append(a[0].name) or real(*a, **k))
    ctx = RunContext()
    assert main(["run", str(tmp_path / "a.toml"), "--out", str(tmp_path / "a"), "--quiet", "--no-figures"],
                context=ctx) == 0
    models, solvers = dict(ctx._models), dict(ctx._solvers)
    assert len(built) == len(models) == len(solvers) == 1
    shared = run(tmp_path / "copy" / "b.toml", tmp_path / "b", figures=False, context=ctx).to_json()
    assert len(built) == 1 and ctx._models == models and ctx._solvers == solvers  # nothing built again
    alone = run(tmp_path / "b.toml", tmp_path / "c", figures=False).to_json()
    assert len(built) == 2  # a context of its own builds its own model
    assert [t["speed_m_s"] for t in shared["trim"]] == [60.0, 55.0] and all(t["converged"] for t in shared["trim"])
    for kind in REGISTRY:  # every record (the run's meta data aside: its times and folder)
        assert json.dumps(without_times(shared[kind])) == json.dumps(without_times(alone[kind])), kind
