"""Figures drawn beside the analysis (flexsim.output.figure_worker): the background process writes the same
figures as drawing in the run's own process; --no-figures writes none; a figure that fails is a failure entry
and no record names it; an interrupted run lists only figures that exist."""

import contextlib
import io
import json
from pathlib import Path

import pytest

from flexsim.cli import main
from flexsim.output import figure_worker, plots

ROOT = Path(__file__).resolve().parents[1]
SCEN = """title = "figures"
aircraft = "{aircraft}"
[[step]]
kind = "flutter"
label = "sweep"
case = "CW:wing"
aero = ["US"]
methods = ["pk", "vg"]
speeds = {{min = 60.0, max = 200.0, n = 30}}
k_range = {{min = 0.05, max = 2.0, n = 40}}
"""


def _run(tmp_path, *extra, name="out"):
    scen = tmp_path / "s.toml"
    scen.write_text(SCEN.format(aircraft=ROOT / "aircraft" / "goland_wing.toml"))
    out = tmp_path / name
    with contextlib.redirect_stderr(io.StringIO()), contextlib.redirect_stdout(io.StringIO()):
        rc = main(["run", str(scen), "--out", str(out), "--quiet", *extra])
    return rc, out, json.loads((out / "results.json").read_text())


def _named_figures(res) -> set:
    names = set()
    for key in ("flutter", "divergence", "sweeps"):
        for e in res[key]:
            names |= {e.get(k) for k in ("figure", "root_locus", "mode_shape_figure")} - {None}
    return names


@pytest.fixture(scope="module")
def background(tmp_path_factory):
    """The scenario run with its figures in the background process (a user's run): read by two tests."""
    return _run(tmp_path_factory.mktemp("figures"), name="background")


def test_background_and_serial_figures_are_the_same(tmp_path, monkeypatch, background):
    rc, out, res = background
    monkeypatch.setenv(figure_worker.BACKGROUND_ENV, "0")
    rc2, out2, res2 = _run(tmp_path, name="serial")
    assert rc == rc2 == 0
    assert res["figures"] == res2["figures"] and len(res["figures"]) == 3
    assert _named_figures(res) <= set(res["figures"])
    assert sorted(p.name for p in out.glob("*.png")) == sorted(res["figures"])
    assert not list(out.glob(".*tmp*"))  # no temporary file left


def test_no_figures_writes_results_and_report_only(tmp_path, background):
    rc, out, res = _run(tmp_path, "--no-figures")
    assert rc == 0 and res["figures"] == [] and not list(out.glob("*.png")) and not _named_figures(res)
    assert (out / "report.html").exists() and res["flutter"][0]["speed_m_s"] is not None
    # the same results as with figures, less the figures' names (the sweeps are results, not figures)
    _, _, full = background
    assert [s["method"] for s in res["sweeps"]] == [s["method"] for s in full["sweeps"]] == ["pk", "vg"]
    assert [m["re"] for m in res["sweeps"][0]["modes"]] == [m["re"] for m in full["sweeps"][0]["modes"]]


def test_a_figure_that_fails_is_a_failure_and_named_nowhere(tmp_path, monkeypatch):
    monkeypatch.setenv(figure_worker.BACKGROUND_ENV, "0")

    def broken(*args, **kwargs):
        raise RuntimeError("no ink")

    monkeypatch.setattr(plots, "root_locus_plot", broken)
    rc, out, res = _run(tmp_path)
    assert rc == 3
    assert [f for f in res["failures"] if "could not be drawn" in f and "no ink" in f]
    assert not [f for f in res["figures"] if f.endswith("_locus.png")]
    assert all(e.get("root_locus") is None for e in res["sweeps"])
    assert _named_figures(res) <= set(res["figures"]) and len(res["figures"]) == 2


def test_cancel_lists_only_written_figures(tmp_path):
    """An interrupt drops the queued figures: what cancel() reports as written exists, the rest does not."""
    w = figure_worker.FigureWorker(background=True)
    data = {"speeds": [1.0, 2.0], "modes": [{"name": "m", "re": [-1.0, -0.5], "im": [3.0, 3.1]}]}
    paths = [tmp_path / f"f{i}.png" for i in range(6)]
    for p in paths:
        w.submit("damping_frequency_plot", p, data, {}, "t")
    drawn = w.cancel()
    assert sorted(drawn.written + [n for n, _ in drawn.failed]) == sorted(p.name for p in paths)
    for p in paths:
        assert p.exists() == (p.name in drawn.written)


@pytest.mark.parametrize("background", [True, False])
def test_an_empty_study_plot_is_dropped(tmp_path, background):
    """study_plot has nothing to draw for a study of three parameters: the name is not kept."""
    w = figure_worker.FigureWorker(background=background)
    study = {"parameters": [{"name": n, "values": [1]} for n in "abc"], "points": [], "grid": []}
    w.submit("study_plot", tmp_path / "s.png", study, "t")
    drawn = w.finish()
    assert drawn.empty == ["s.png"] and not drawn.written and not (tmp_path / "s.png").exists()
