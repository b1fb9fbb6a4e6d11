"""One run of a reference scenario per test session, shared by the modules that read it (a paper's reproduction
module and its regression module): the scenario runs the first time a module asks for it.

Its study points run in the test's own process (workers=1), one after another: the suite's two xdist workers keep
both cores busy already, and a pool of its own would start two more interpreters and build each study's model in
both (the flying-wing engine map: one placed model per pool worker). The answers are those of a pool run (the
points are independent; flying_wing_engines with --workers 1 equals the pooled reference run entry for entry)."""

from __future__ import annotations

from pathlib import Path

_RESULTS: dict[str, dict] = {}


def scenario_results(root: Path, tmp_path_factory, name: str, workers: int = 1) -> dict:
    """results.json of ``scenarios/<name>.toml`` (as a dict), run once per session into a temporary folder."""
    if name not in _RESULTS:
        from flexsim.scenario import run_scenario

        _RESULTS[name] = run_scenario(root / "scenarios" / f"{name}.toml", tmp_path_factory.mktemp(name),
                                      workers=workers)
    return _RESULTS[name]
