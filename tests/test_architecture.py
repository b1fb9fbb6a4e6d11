"""The architecture README states, checked on the source: the import graph of flexsim has no cycle (every import
statement anywhere in a module, function-local and type-only ones included, and the package __init__ modules an
import runs), the beam kind is asked in at most two modules outside flexsim/structure and flexsim/spec, the
registries name exactly what the files may say, and the analyses import only the numbers they are built on."""

from __future__ import annotations

import ast
import functools
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "flexsim"


def _modules() -> dict[str, Path]:
    out = {}
    for p in ROOT.rglob("*.py"):
        parts = list(p.relative_to(ROOT.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = p
    return out


MODULES = _modules()


def _known(name: str) -> str | None:
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


def _imports(module: str) -> set[str]:
    """Every flexsim module ``module`` imports, anywhere in it: the named module (a name imported from a package
    that is a submodule counts as that submodule) and the packages Python runs on the way (a.b.c runs a and a.b)."""
    path = MODULES[module]
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        targets = []
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(base + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base for a in node.names]
        for t in targets:
            t = _known(t)
            if t is None or not t.startswith("flexsim"):
                continue
            parts = t.split(".")
            for i in range(1, len(parts) + 1):  # the packages an import runs, then the module
                m = ".".join(parts[:i])
                if m in MODULES and m != module and not module.startswith(m + "."):
                    found.add(m)
    return found


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle of the directed graph, or None (depth-first search with the path kept)."""
    state: dict[str, int] = {}
    path: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        path.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                return path[path.index(m):] + [m]
            if m not in state:
                found = visit(m)
                if found:
                    return found
        path.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state:
            found = visit(n)
            if found:
                return found
    return None


def test_the_import_graph_of_flexsim_is_acyclic():
    graph = {m: _imports(m) for m in MODULES}
    assert sum(len(v) for v in graph.values()) > 300  # the graph is read (flexsim has hundreds of imports)
    assert "flexsim.structure.sections" in graph["flexsim.structure.strain_beam"]
    assert "flexsim.spec" in graph["flexsim.structure.assembly"]  # the package __init__ an import runs
    cycle = _cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_the_cycle_finder_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def _asks_beam_kind(tree: ast.AST) -> bool:
    """``x.exact``, ``has_exact_beams``, ``has_curved_beams``, a comparison with ``x.beam`` or with "exact"."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and node.attr in ("exact", "has_exact_beams", "has_curved_beams"):
            return True
        if isinstance(node, ast.Compare):
            for side in [node.left, *node.comparators]:
                if isinstance(side, ast.Attribute) and side.attr == "beam":
                    return True
                if isinstance(side, ast.Constant) and side.value in ("exact", "modal"):
                    return True
    return False


def test_the_beam_kind_is_asked_in_at_most_two_modules_outside_structure_and_spec():
    asking = sorted(m for m, p in MODULES.items() if not m.startswith(("flexsim.structure", "flexsim.spec"))
                    and _asks_beam_kind(ast.parse(p.read_text())))
    assert len(asking) <= 2, asking
    inside = [m for m in ("flexsim.structure.registry", "flexsim.spec.types")
              if _asks_beam_kind(ast.parse(MODULES[m].read_text()))]
    assert inside == ["flexsim.spec.types"]  # the finder sees the kind where it is asked (registry: by key)


def test_the_registries_name_what_the_files_may_say():
    from typing import get_args

    from flexsim.aero.unsteady import LAG_MODELS
    from flexsim.model.parts.registry import AERO_PARTS
    from flexsim.results.compare import Selector
    from flexsim.scenario.aero import STEP_AERO
    from flexsim.scenario.schema import FlutterStep
    from flexsim.spec.schema import ComponentFile
    from flexsim.structure.registry import STRUCTURE_PARTS

    assert set(get_args(ComponentFile.model_fields["beam"].annotation)) == set(STRUCTURE_PARTS)
    assert set(get_args(get_args(FlutterStep.model_fields["aero"].annotation)[0])) == set(STEP_AERO)
    assert set(get_args(FlutterStep.model_fields["unsteady"].annotation)) | {"qs"} == set(LAG_MODELS)
    selector = get_args(Selector.model_fields["aero"].annotation)  # Literal[...] | None
    assert set(get_args(selector[0])) == set(STEP_AERO) and selector[1] is type(None)
    # the theories a step may name (those not built yet fail as analyses: model/parts/registry.py)
    theories = set(get_args(FlutterStep.model_fields["aero_theory"].annotation))
    assert {"strip", "vlm", "dlm"} <= set(AERO_PARTS) <= theories
    assert set(get_args(get_args(Selector.model_fields["aero_theory"].annotation)[0])) == theories
    for key, part in STRUCTURE_PARTS.items():
        assert part.key == key


@pytest.mark.parametrize("package, allowed", [
    ("flexsim.stability", {"flexsim.linear.*", "flexsim.errors", "flexsim.numerics", "flexsim.threads",
                           "flexsim.atmosphere", "flexsim.spec", "flexsim.spec.types"}),
    ("flexsim.linear", {"flexsim.errors", "flexsim.numerics", "flexsim.atomic", "flexsim.aero",
                        "flexsim.aero.strip_transfer", "flexsim.aero.lift_deficiency"}),
])
def test_the_analyses_import_only_numbers(package, allowed):
    """stability/ and linear/ (README "Architecture"): no model, no CasADi, no scenario (``p.*``: p and its
    modules)."""
    def ok(t):
        return t in allowed or any(a.endswith(".*") and (t == a[:-2] or t.startswith(a[:-1])) for a in allowed)

    used = set()
    for m in MODULES:
        if m == package or m.startswith(package + "."):
            used |= {t for t in _imports(m) if not (t == package or t.startswith(package + "."))}
            assert "import casadi" not in MODULES[m].read_text(), m
    assert all(ok(t) for t in used), sorted(t for t in used if not ok(t))


def _loaded_with(module: str) -> tuple[set[str], set[str]]:
    """(flexsim modules, other top-level names) that loading ``module`` imports: its statements outside functions,
    classes and ``if TYPE_CHECKING:``, and those of the flexsim modules they load, transitively (a third-party
    package's own imports are not followed)."""
    seen, other, todo = set(), set(), [module]
    while todo:
        m = todo.pop()
        if m in seen:
            continue
        seen.add(m)
        parts = m.split(".")
        todo += [".".join(parts[:i]) for i in range(1, len(parts))]  # the packages an import runs
        flexsim_modules, names = _module_level_imports(m)
        todo += flexsim_modules
        other |= names
    return seen, other


@functools.cache
def _module_level_imports(m: str) -> tuple[list[str], frozenset[str]]:
    """The flexsim modules and the other names that module ``m``'s own statements (outside functions, classes and
    ``if TYPE_CHECKING:``) import; each file parsed once per session (the roots below share most modules)."""
    path = MODULES[m]
    package = m if path.name == "__init__.py" else m.rpartition(".")[0]
    body = list(ast.parse(path.read_text()).body)
    known_modules, other = [], set()
    while body:
        node = body.pop(0)
        if isinstance(node, ast.If) and "TYPE_CHECKING" not in ast.unparse(node.test):
            body += node.body + node.orelse
        elif isinstance(node, ast.Try):
            body += node.body + node.orelse + node.finalbody + [n for h in node.handlers for n in h.body]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + ([base] if base else []))
            names = [f"{base}.{a.name}" for a in node.names] if base else []
        if not isinstance(node, (ast.Import, ast.ImportFrom)):
            continue
        for name in names:
            if name.startswith("flexsim"):
                known = _known(name)
                if known:
                    known_modules.append(known)
            else:
                other.add(name)
    return known_modules, frozenset(other)


@pytest.mark.parametrize("roots, never", [
    # `flexsim check` refusing a file before it reads it (spec/toml_file.py): no schemas, no numbers
    (("flexsim.cli", "flexsim.spec.toml_file"), ("pydantic", "numpy", "scipy", "casadi")),
    # a run's start-up and its steps: what only some runs use is imported where it is used (README "Loads
    # envelopes and time to answer": scipy.optimize 0.2 s, scipy.signal 0.5-0.8 s, matplotlib, rerun, Dask)
    (("flexsim.scenario.runner", "flexsim.scenario.loading", "flexsim.scenario.context",
      *(f"flexsim.scenario.steps.{k}" for k in ("flutter", "linearize", "loads", "modes", "stability", "static", "time",
                                                 "trim"))),
     ("scipy.optimize", "scipy.signal", "scipy.interpolate", "matplotlib", "rerun", "pyarrow", "dask", "distributed",
      "rich")),
])
def test_what_only_some_runs_use_is_not_imported_at_start_up(roots, never):
    other = set().union(*(_loaded_with(r)[1] for r in roots))
    bad = sorted(n for n in other if any(n == x or n.startswith(x + ".") for x in never))
    assert not bad, bad
