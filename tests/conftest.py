import os
from pathlib import Path

import pytest

os.environ.setdefault("RERUN_ANALYTICS", "0")
os.environ.setdefault("FLEXSIM_COMPILE", "0")  # no background compiles from the tests (compiled=True still compiles)
os.environ.setdefault("FLEXSIM_FUNCTION_STORE", "0")  # a fresh CI machine only fills the store: its serializations
# (in the building thread: CasADi is not thread-safe) cost the suite 20 %; tests/test_function_store.py turns it on
for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")
ROOT = Path(__file__).resolve().parents[1]
# the modules that test the figure process itself (background against serial, its interrupt): their runs draw as
# a user's do; every other module's in-process CLI runs draw in the test's own process (below)
FIGURE_PROCESS_TESTS = {"test_figures", "test_interrupts"}


# The reference studies' groups (-m reference), the costliest first, by the CPU of each group in a process of its
# own (README, "Run the test suite"). pytest-xdist hands the groups to its workers one at a time as each frees up;
# taken longest first, the two workers finish together (its own order, most tests first, left the 57 s of the
# one-test test_flying_wing_centre to the end).
LONGEST_FIRST = ("test_tuzcu", "test_flying_wing", "test_flying_wing_exact", "test_flying_wing_centre", "test_steele",
                 "test_exact_business_jet", "test_nguyen", "test_hale_wing", "test_hale_aircraft")
# The first stage's (-m 'not reference') costliest groups, first in the same way, by the sum of their tests' wall
# times in a suite run (--durations=0 at 70c719f, load 4-12, so high by 2-3x: test_interrupts 146 s, test_export's
# group 130, test_study 129, test_dlm_free_state_space's 120, then 84-78, 49-30). The one-test Dask comparison of
# test_study and the two README examples of test_readme are few tests each, so pytest-xdist's order, most tests
# first, started them 58th and 66th of the 71 groups (test_interrupts, 9 tests, 24th), where a long one left last
# sets the stage's end. test_study comes before test_interrupts so that the same process takes them one
# after the other (a process is sent its next group when two of its tests are left): the Dask cluster's processes
# do not run beside the interrupts' timed whole processes. After these the rest, most tests first: many short
# groups to even the two processes out (in that run their sums of test times were 691 and 689 s).
FIRST_STAGE_LONGEST = ("test_study", "test_export", "test_interrupts", "test_dlm_free_state_space",
                       "test_block_jacobian", "test_robustness", "test_dlm_model", "test_exact_curved",
                       "test_exact_component", "test_loads_envelope", "test_runner", "test_readme", "test_correction",
                       "test_placement")


def pytest_configure(config):
    """Under ``--dist loadgroup`` the groups are sent in the order pytest_collection_modifyitems leaves them in
    (pytest-xdist's --no-loadscope-reorder), not re-sorted by their number of tests. And where the environment
    forbids writing bytecode (PYTHONDONTWRITEBYTECODE, as on some machines), every child process a test starts
    (``python -m flexsim.cli``, a study's workers, the figure process, Dask's processes) would compile flexsim's
    modules again, about 0.3-0.6 s of CPU each: the processes running tests drop the variable for their children,
    which then write flexsim's bytecode once, as Python does by default (__pycache__ beside the sources, ignored by
    git), and read the installed packages' own. (A session folder for all bytecode, PYTHONPYCACHEPREFIX, cost more:
    every child's first imports of numpy, scipy, CasADi, matplotlib and Dask compiled them again, since a prefix
    hides the installed bytecode: test_study, test_interrupts and test_cli 129 and 137 s of CPU against 111 and 121.)
    The pytest processes themselves are not changed (their flags are set at their start)."""
    if getattr(config.option, "dist", "no") == "loadgroup" and hasattr(config.option, "loadscopereorder"):
        config.option.loadscopereorder = False
    if "PYTEST_XDIST_WORKER" in os.environ or config.getoption("dist", "no") == "no":  # a process running tests
        os.environ.pop("PYTHONDONTWRITEBYTECODE", None)


@pytest.fixture(scope="module", autouse=True)
def _figures_in_this_process(request):
    """``flexsim.cli.main(["run", ...])`` called in a test draws its figures in the test's process, as
    runner.run always does (FigureWorker(background=False)), not in a background process of its own: the same
    figures (tests/test_figures.py checks background against serial), without a spawned interpreter importing
    flexsim and matplotlib once per run (about 1 s of CPU each). Only FigureWorker's default in this process
    changes: a subprocess (``python -m flexsim.cli run``) still starts its figure process. Module-scoped, so
    that it holds for the module's fixtures too."""
    with pytest.MonkeyPatch.context() as mp:
        if Path(str(request.fspath)).stem not in FIGURE_PROCESS_TESTS:
            from flexsim.output.figure_worker import FigureWorker

            mp.setattr(FigureWorker.__init__, "__defaults__", (False,))
        yield


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def fork_server(tmp_path_factory):
    """The fork server of this test process (tests/fork_server.py): ``fork_server.run(ARGS, stdout, stderr)``
    starts ``flexsim ARGS`` as a process forked from one that has imported what a run imports before it locks its
    output folder, about 1 s of CPU less per run than ``python -m flexsim.cli``; started when a test first asks
    for it, ended with the session."""
    from fork_server import ForkServer

    server = ForkServer(tmp_path_factory.mktemp("forks"))
    yield server
    server.close()


@pytest.fixture(scope="session")
def trainer_jones_trim(root):
    """(spec, model, trim): the trainer with Jones's unsteady strips trimmed level at 60 m/s (flexible), read (not
    changed) by test_simulate, test_export and test_export_controls, which share an xdist group (SHARED_GROUPS)
    so that it is built and trimmed once."""
    from flexsim.equilibrium import FlightCondition, trim
    from flexsim.model.build import build_model
    from flexsim.spec import load_aircraft

    spec = load_aircraft(root / "tests" / "data" / "trainer.toml")
    model = build_model(spec, "jones")
    tr = trim(model, FlightCondition("level", 60.0, 1.225), "flexible")
    assert tr.converged
    return spec, model, tr


@pytest.fixture(scope="session")
def trainer_jones_ua(trainer_jones_trim):
    """(model, linear model): trainer_jones_trim's model and its UA linear model at the trim."""
    from flexsim.model.linearize import linearize

    _, model, tr = trainer_jones_trim
    return model, linearize(model, tr, "UA")


@pytest.fixture(scope="session")
def business_jet_qs(root):
    """(spec, model): aircraft/business_jet.toml with quasi-steady strips, read (not changed) by test_business_jet
    and test_shapes (one xdist group, SHARED_GROUPS): one build and one set of its functions."""
    from flexsim.model.build import build_model
    from flexsim.spec import load_aircraft

    spec = load_aircraft(root / "aircraft" / "business_jet.toml")
    return spec, build_model(spec, "qs")


@pytest.fixture(scope="session")
def goland_dlm(root):
    """(spec, model, point, lin): aircraft/goland_wing.toml with the doublet lattice (8 x 12 panels per half, the
    file's layout), at rest at 165 m/s, 1.02 kg/m^3 (point_at), and its cantilever view linearized there with the
    lattice's coupling (outputs=False, circulatory=True); read (not changed) by test_dlm_model, test_dlm_time and
    test_rfa_model (one xdist group, SHARED_GROUPS): one build, one lattice transfer, one set of functions."""
    import numpy as np

    from flexsim.model.build import build_model
    from flexsim.model.linearize import linearize, point_at
    from flexsim.spec import load_aircraft

    spec = load_aircraft(root / "aircraft" / "goland_wing.toml")
    model = build_model(spec, theory="dlm")
    x = np.zeros(model.layout.n)
    x[model.layout.groups["V"]] = [165.0, 0.0, 0.0]
    point = point_at(model, x, p=(1.02, 1.0, 0.0))
    return spec, model, point, linearize(model, point, "CW:wing", outputs=False, circulatory=True)


@pytest.fixture(scope="session")
def hale_wing_10(root):
    """aircraft/hale_wing.toml (the clamped exact beam, 16 strips, a tip load) with 10 elements and quasi-steady
    strips: its model, read (not changed) by test_block_jacobian and test_exact_growth (one xdist group,
    SHARED_GROUPS): one build and one block function."""
    from flexsim.model.build import build_model
    from flexsim.spec import load_aircraft

    return build_model(load_aircraft(root / "aircraft" / "hale_wing.toml", {"component.wing.n_elements": 10}), "qs")


def _light_aircraft_trim(theory: str):
    from flexsim.equilibrium import FlightCondition, TrimSolver
    from flexsim.model.build import build_model
    from test_vlm import RHO, small_aircraft

    model = build_model(small_aircraft(), theory=theory)
    tr = TrimSolver(model, "flexible").solve(FlightCondition("level", 60.0, RHO, altitude=0.0))
    assert tr.converged, tr.status
    return model, tr


@pytest.fixture(scope="session")
def light_vlm_trim():
    """(model, trim): the light aircraft of tests/test_vlm.py (small_aircraft: wing, tailplane, fin, 60 panels) with
    the vortex lattice, trimmed flexible in level flight at 60 m/s at sea level; read (not changed) by
    test_dlm_free_state_space, test_dlm_loaded and test_vlm_time (one xdist group, SHARED_GROUPS)."""
    return _light_aircraft_trim("vlm")


@pytest.fixture(scope="session")
def light_dlm_trim():
    """(model, trim): light_vlm_trim's aircraft and trim with the doublet lattice (its loaded form: a free aircraft);
    read by test_dlm_free_state_space and test_dlm_loaded."""
    return _light_aircraft_trim("dlm")


# modules that read one session fixture above run in one xdist group (the first named), so that it is made once
SHARED_GROUPS = {"test_export_controls": "test_export", "test_simulate": "test_export",
                 "test_shapes": "test_business_jet", "test_dlm_time": "test_dlm_model",
                 "test_rfa_model": "test_dlm_model", "test_exact_growth": "test_block_jacobian",
                 "test_dlm_loaded": "test_dlm_free_state_space", "test_vlm_time": "test_dlm_free_state_space"}


def pytest_collection_modifyitems(config, items):
    """One xdist group per test module (``pytest -n 2 --dist loadgroup``, README), so that a module's fixtures
    are built once, in one worker; a regression module joins its paper's module (test_regression_X with test_X),
    which runs the same scenario once per session (scenario_once), and the modules of SHARED_GROUPS join the group
    they name (one model for them all: the session fixtures above). In an xdist worker the items go group by group:
    LONGEST_FIRST's and FIRST_STAGE_LONGEST's groups in their order, then the others with the most tests first (pytest-xdist's own order),
    each group's tests in their order."""
    groups: dict[str, list] = {}
    for item in items:
        name = Path(str(item.fspath)).stem.replace("test_regression_", "test_")
        name = SHARED_GROUPS.get(name, name)
        item.add_marker(pytest.mark.xdist_group(name))
        groups.setdefault(name, []).append(item)
    if hasattr(config, "workerinput"):
        first = LONGEST_FIRST + FIRST_STAGE_LONGEST

        def rank(name):
            return (first.index(name) if name in first else len(first), -len(groups[name]))
        items[:] = [item for name in sorted(groups, key=rank) for item in groups[name]]
