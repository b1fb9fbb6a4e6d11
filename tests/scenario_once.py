"""One run of a reference scenario per test session, shared by the modules that read it (a paper's reproduction
module and its regression module): the scenario runs the first time a module asks for it."""

from __future__ import annotations

from pathlib import Path

_RESULTS: dict[str, dict] = {}


def scenario_results(root: Path, tmp_path_factory, name: str, workers: int = 2) -> dict:
    """results.json of ``scenarios/<name>.toml`` (as a dict), run once per session into a temporary folder."""
    if name not in _RESULTS:
        from flexsim.scenario import run_scenario

        _RESULTS[name] = run_scenario(root / "scenarios" / f"{name}.toml", tmp_path_factory.mktemp(name),
                                      workers=workers)
    return _RESULTS[name]
