"""Parameter studies: expressions, validation before running, identical results in-process, in worker
processes and on a Dask cluster, failed points recorded, reports written."""

import json

import pytest

from flexsim.errors import SpecError
from flexsim.scenario import run_scenario
from flexsim.study import evaluate, without_times

from dask_cluster import dask_cluster

SCEN = """title = "Goland study"
aircraft = "goland.toml"

[[step]]
kind = "flutter"
label = "sweep"
case = "CW:wing"
aero = ["US"]
methods = ["p"]
density = 1.225
speeds = {{min = 60.0, max = 200.0, n = 15}}

[[study]]
label = "torsion stiffness"
steps = ["sweep"]
point_label = "GJ x {{k:.2f}}"
parameters = [{{name = "k", values = {values}, set = {{"component.wing.station.1.GJ" = "0.99e6*k", "component.wing.station.2.GJ" = "0.99e6*k"}}}}]
"""


LOADS_STUDY = """title = "loads on a cluster"
aircraft = "trainer.toml"

[[step]]
kind = "loads"
label = "nonlinear gusts"
aero = ["QS"]
at_speeds = [60.0]
models = ["nonlinear"]
t_end = 0.5
dt = 0.005
gust = {H = [40.0], fg = 0.8}
mass_cases = [{name = "file"}, {name = "heavy", overrides = {"rigid.mass" = 950.0}}]

[[step]]
kind = "loads"
label = "linear gusts"
aero = ["QS"]
at_speeds = [60.0]
models = ["linear"]
t_end = 0.5
dt = 0.005
gust = {H = [40.0], fg = 0.8}
mass_cases = [{name = "file"}, {name = "heavy", overrides = {"rigid.mass" = 950.0}}]

[[study]]
label = "elevator"
steps = ["linear gusts"]
parameters = [{name = "tau", values = [0.5, 0.45], set = {"component.htail_right.control.elevator_right.effectiveness" = "tau", "component.htail_left.control.elevator_left.effectiveness" = "tau"}}]
"""


def _write(tmp_path, root, values="[0.8, 1.0, 1.25]"):
    (tmp_path / "goland.toml").write_text((root / "aircraft" / "goland_wing.toml").read_text())
    (tmp_path / "s.toml").write_text(SCEN.format(values=values))
    return tmp_path / "s.toml"


def test_expressions():
    assert evaluate("-(x*4.572 + 0.28774)", {"x": 0.3}) == pytest.approx(-1.65934)
    assert evaluate("sqrt(a) + radians(180)/pi", {"a": 4.0}) == pytest.approx(3.0)
    for bad in ("__import__('os')", "a.b", "[1]"):
        with pytest.raises(ValueError):
            evaluate(bad, {"a": 1.0})


def _speeds(res):
    return [[e["speed_m_s"] for e in p["flutter"]] for p in res["study"][0]["points"]]


def test_local_processes_and_dask_agree(tmp_path, root, monkeypatch):
    """A study in this process, in local worker processes and on a Dask cluster started as a user starts one
    (a scheduler and two workers, processes of their own in another folder): the scenario's path is relative,
    and the workers read no file (they are sent the steps and the aircraft data); the same results, bit for
    bit; then a loads scenario on the same cluster (a step's nonlinear tasks, a study point's mass cases made on
    a worker), the same as in this process. The wall times are compared by benchmarks/study_map.py, not here.
    Over 60 s on a loaded machine (262 s at load 20 on 2 cores): a cluster of three processes (scheduler and two
    workers, each importing dask, the workers then flexsim) is started, and each scenario is run
    here for the reference; the study is three points of the modal Goland wing and the loads the trainer's
    four cases of 0.5 s, the smallest that still send every kind of task. The loads scenario's two runs share
    one run context in this process (its models and trim solvers built once); the cluster's tasks are made on
    its workers, in their own contexts."""
    scen = _write(tmp_path, root)
    monkeypatch.chdir(tmp_path)
    rel = scen.name  # relative to this process's folder, which the workers do not share
    (tmp_path / "trainer.toml").write_text((root / "tests" / "data" / "trainer.toml").read_text())
    (tmp_path / "loads.toml").write_text(LOADS_STUDY)
    # the loads scenario's two runs share this process's run context (models, trim solvers): what they compare
    # is made apart, in this process (d) and on the cluster's workers (e: their own contexts)
    from flexsim.context import RunContext

    here = RunContext()
    serial = run_scenario(rel, tmp_path / "a", workers=1)
    pool = run_scenario(rel, tmp_path / "b", workers=2)
    loads_here = run_scenario("loads.toml", tmp_path / "d", workers=1, context=here)
    with dask_cluster(tmp_path / "cluster") as address:
        dask = run_scenario(rel, "c", scheduler=address)
        loads_dask = run_scenario("loads.toml", "e", scheduler=address, context=here)
    assert not dask["failures"], dask["failures"]
    # loads: the nonlinear tasks of a step on the cluster, and a study point's mass cases made on a worker
    assert not loads_here["failures"] and not loads_dask["failures"], loads_dask["failures"]
    envelopes = [without_times(r["loads_envelope"]) for r in (loads_here, loads_dask)]
    assert len(envelopes[0]) == 3 and all(e["n_complete"] == e["n_cases"] == 4 for e in envelopes[0])
    assert json.dumps(envelopes[0]) == json.dumps(envelopes[1])
    assert json.dumps(without_times(loads_here["study"])) == json.dumps(without_times(loads_dask["study"]))
    assert _speeds(serial) == _speeds(pool) == _speeds(dask)  # bit for bit, in grid order
    same = [json.dumps(without_times(r["study"])) for r in (serial, pool, dask)]
    assert same[0] == same[1] == same[2]  # every entry of every point, wall times aside
    v = [s[0] for s in _speeds(serial)]
    assert v[0] < v[1] < v[2]  # a stiffer wing in torsion flutters later
    study = json.loads((tmp_path / "a" / "results.json").read_text())["study"][0]
    assert study["grid"] == [[0.8], [1.0], [1.25]] and [p["label"] for p in study["points"]][1] == "GJ x 1.00"
    assert (tmp_path / "a" / study["figure"]).exists()
    for name in ("report.md", "report.html"):
        text = (tmp_path / "a" / name).read_text()
        assert "torsion stiffness" in text and ("data:image/png;base64" in text or name == "report.md")


def test_unknown_path_fails_before_running(tmp_path, root):
    scen = _write(tmp_path, root)
    scen.write_text(scen.read_text().replace("station.1.GJ", "station.9.GJ"))
    with pytest.raises(SpecError, match="station 9"):
        run_scenario(scen, tmp_path / "o", workers=1)
    assert not (tmp_path / "o" / "results.json").exists()


def test_failed_point_is_recorded_and_the_study_goes_on(tmp_path, root):
    """An elevator too weak to trim the trainer: that point fails (no trim, no eigenvalues), the other runs."""
    (tmp_path / "trainer.toml").write_text((root / "tests" / "data" / "trainer.toml").read_text())
    (tmp_path / "s.toml").write_text("""title = "trim study"
aircraft = "trainer.toml"

[[step]]
kind = "stability"
label = "UA"
case = "UA"
aero = ["QS"]
at_speeds = [60.0]

[[study]]
label = "elevator"
steps = ["UA"]
parameters = [{name = "tau", values = [0.5, 0.002], set = {"component.htail_right.control.elevator_right.effectiveness" = "tau", "component.htail_left.control.elevator_left.effectiveness" = "tau"}}]
""")
    res = run_scenario(tmp_path / "s.toml", tmp_path / "o", workers=1)
    ok, bad = res["study"][0]["points"]
    assert ok["ok"] and not bad["ok"] and "limit" in " ".join(bad["failures"])
    assert len([s for s in res["stability"] if s.get("study")]) == 1  # no eigenvalues on the failed trim
    assert any("point" in f for f in res["failures"])
