"""Parameter studies: expressions, validation before running, identical results in-process, in worker
processes and on a Dask cluster, failed points recorded, reports written."""

import json

import pytest

from flexsim.errors import SpecError
from flexsim.scenario import run_scenario
from flexsim.study import evaluate, without_times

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


def test_local_processes_and_dask_agree(tmp_path, root):
    scen = _write(tmp_path, root)
    serial = run_scenario(scen, tmp_path / "a", workers=1)
    pool = run_scenario(scen, tmp_path / "b", workers=2)
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        dask = run_scenario(scen, tmp_path / "c", scheduler=cluster.scheduler_address)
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
