"""Reading a scenario: the schema (with step-kind-aware error messages) and the aircraft of each step, all
validated before anything runs."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from pydantic import ValidationError

from ..errors import SpecError
from ..linear.views import View
from ..spec import AircraftSpec, load_aircraft, typical_section
from ..spec.limits import check_followed, check_states
from ..spec.load import describe_error
from ..spec.toml_file import read_toml
from .aero import step_aero
from .schema import TYPE_TAGS, ScenarioFile, SectionTable, step_kind_names
from .work import Work, check_work, scenario_work


MAX_RUN_BYTES = 4 * 2**30  # memory one time run may need
MAX_TURBULENCE_SAMPLES = 2e7  # samples of a frozen turbulence field


def section_spec(s: SectionTable) -> AircraftSpec:
    return typical_section(s.a, s.e, s.mu, s.r2, s.sigma, s.b, s.omega_theta, s.density, s.cla)


def case_view(case: str) -> View:
    """The view a step's ``case`` names (``"section"`` is the typical section's cantilever view)."""
    return View("CW", "section") if case == "section" else View.parse(case)


def step_view(step) -> View:
    return case_view(step.case)


def validate_scenario(data: dict, source: str | Path) -> ScenarioFile:
    """The scenario schema, with pydantic's errors turned into one SpecError line naming the step and key."""
    try:
        return ScenarioFile.model_validate(data)
    except ValidationError as e:
        kinds = set(step_kind_names())
        errors = e.errors()
        err = dict(errors[0])
        loc = list(err["loc"])
        kind = None
        if len(loc) >= 3 and loc[0] == "step" and isinstance(loc[1], int) and loc[2] in kinds:
            kind = loc.pop(2)  # the discriminated union's tag
        err["loc"] = tuple(k for k in loc if k not in TYPE_TAGS)  # and the tags of unions by type (schema.by_type)
        more = len(errors) - 1
        suffix = f" (and {more} more problem{'s' if more > 1 else ''})" if more else ""
        text = describe_error(err, data, ScenarioFile, kind=kind)
        raise SpecError(f"{source}: {text}{suffix}") from None


def read_scenario(path: str | Path) -> ScenarioFile:
    path = Path(path)
    return validate_scenario(read_toml(path), path)


class AircraftFiles:
    """The aircraft files of a scenario, each read once (a study validates one aircraft per point); sent with
    the study points and loads tasks to worker processes and Dask workers, which read no file (a worker in
    another folder, or on another host, has neither the scenario's relative paths nor its files)."""

    def __init__(self):
        self._data: dict[Path, dict] = {}

    def load(self, path: Path, overrides: dict | None = None) -> AircraftSpec:
        if path not in self._data:
            self._data[path] = read_toml(path)
        return load_aircraft(path, overrides, data=self._data[path])


def load_scenario(path: str | Path, overrides: dict | None = None, steps: list[str] | None = None,
                  scen: ScenarioFile | None = None,
                  files: AircraftFiles | None = None) -> tuple[ScenarioFile, list[AircraftSpec | None]]:
    """Validate a scenario and the aircraft of each of its steps (checked before anything runs); ``overrides``
    (aircraft-file path -> value) apply under each step's own ``overrides``, to the steps labelled in ``steps``
    only when given (the others get no aircraft: None). ``scen``: the scenario as read_scenario(path) read it
    before; ``files``: the aircraft files read before."""
    path = Path(path)
    scen = read_scenario(path) if scen is None else scen
    files = files or AircraftFiles()
    cache: dict = {}

    def aircraft(step_overrides: dict, file: str | None, where: str = ""):
        if scen.section is not None and file is None:
            if "section" not in cache:
                cache["section"] = section_spec(scen.section)
            return cache["section"]
        file = file or scen.aircraft
        merged = {**(overrides or {}), **step_overrides}
        key = (file,) + tuple(sorted((k, str(v)) for k, v in merged.items()))
        if key not in cache:
            try:
                cache[key] = files.load(path.parent / file, merged)
            except SpecError as e:  # name the scenario too (and the overrides that made the aircraft)
                keys = ", ".join(sorted(merged))
                shown = keys if len(keys) <= 200 else keys[:197] + "..."
                raise SpecError(f"{path}: {where}" + (f"with the overrides of {shown}: " if merged else "")
                                + str(e)) from None
        return cache[key]

    specs = []
    for st in scen.step:
        if steps is not None and st.label not in steps:
            specs.append(None)
            continue
        spec = section_spec(st.section) if st.section is not None else aircraft(st.overrides, st.aircraft)
        check_step(st, spec, f"{path}: step {st.label!r}")
        for mc in getattr(st, "mass_cases", ()):  # every mass case's aircraft, before anything runs
            if spec.source is None:
                raise SpecError(f"{path}: step {st.label!r}: mass cases need an aircraft file, not a typical section")
            where = f"step {st.label!r}, mass case {mc.name!r}"
            check_step(st, aircraft({**st.overrides, **mc.overrides}, st.aircraft, f"{where}: "), f"{path}: {where}")
        specs.append(spec)
    return scen, specs


def check_step(st, spec: AircraftSpec, where: str) -> None:
    """What a step asks of its aircraft (views, trims, tables, controls)."""
    names = [c.name for c in spec.components]
    cases = list(getattr(st, "cases", [])) + ([st.case] if hasattr(st, "case") else [])
    for case in cases:
        if case == "section" and names[0] != "section":
            raise SpecError(f"{where}: case 'section' needs a [section] table")
        view = case_view(case)
        if view.kind == "CW" and view.component not in names:
            raise SpecError(f"{where}: case {case!r} names no component (have {', '.join(names)})")
        if view.free_body and spec.rigid is None:
            raise SpecError(f"{where}: case {case} needs an aircraft with a [rigid] table")
        if "vg" in getattr(st, "methods", []) and (view.free_body or view.symmetry):
            raise SpecError(f"{where}: the V-g method applies to elastic views, not {case}")
    if st.trim in ("flexible", "rigid") and spec.rigid is None:
        raise SpecError(f"{where}: trim = {st.trim!r} needs an aircraft with a [rigid] table")
    if st.kind == "trim" and (spec.rigid is None or st.trim == "clamped"):
        raise SpecError(f"{where}: a trim step needs a free-flying aircraft (a [rigid] table) and a free-flight trim")
    if st.kind == "correction" and spec.compressibility.model == "none":
        if st.aero_theory == "dlm":
            raise SpecError(f"{where}: a correction step with aero_theory = 'dlm' needs a [compressibility] model in "
                            "the aircraft file (with 'none' the lattice is incompressible, M = 0, at every speed)")
        raise SpecError(f"{where}: a correction step needs a [compressibility] table in the aircraft file")
    check_followed(spec, st.kind, where)  # exact beams above the frequencies flexsim follows (spec/limits.py)
    n_q = sum(c.n_dof for c in spec.components)
    n_strips = sum(c.n_strips for c in spec.components)
    lag = max((step_aero(a).lag_states_per_strip(st) for a in getattr(st, "aero", [])), default=0)
    n_states = check_states(n_q, n_strips, lag, where)
    if st.kind == "loads":
        samples = st.t_end / st.dt + 1
        columns = 3 * n_states + 5 * len(spec.components) + 5 + 3 * n_strips + len(spec.control_inputs()) + 3
        need = samples * columns * 8 * 2  # one nonlinear run, as a time run (the linear ones go in bounded batches)
        if need > MAX_RUN_BYTES:
            raise SpecError(f"{where}: a run of {samples:.4g} samples of {n_states} states needs about "
                            f"{need / 2**30:.3g} GiB, more than the {MAX_RUN_BYTES / 2**30:g} GiB allowed: shorten "
                            "t_end or lengthen dt")
    if st.kind == "time":
        controls = spec.control_inputs()
        unknown = [c.control for c in st.inputs if c.control not in controls]
        if unknown:
            raise SpecError(f"{where}: no control named {', '.join(map(repr, unknown))} "
                            f"(the aircraft has {', '.join(controls) or 'none'})")
        samples = st.t_end / st.dt + 1
        columns = 3 * n_states + 5 * len(spec.components) + 5 + 3 * n_strips + len(controls) + 3
        need = samples * columns * 8 * 2  # states, rates, outputs, strip winds, and their temporaries
        if need > MAX_RUN_BYTES:
            raise SpecError(f"{where}: a run of {samples:.4g} samples of {n_states} states needs about "
                            f"{need / 2**30:.3g} GiB, more than the {MAX_RUN_BYTES / 2**30:g} GiB allowed: shorten "
                            "t_end or lengthen dt")
        if st.turbulence is not None:
            for V in list(st.at_speeds) + [m * 340.3 for m in st.at_machs]:
                n = (V * st.t_end * 1.2 + 200.0) / st.turbulence.dx
                if n > MAX_TURBULENCE_SAMPLES:
                    raise SpecError(f"{where}: a turbulence field of {n:.4g} samples (V t_end / dx at {V:.4g} m/s) "
                                    f"exceeds {MAX_TURBULENCE_SAMPLES:g}: lengthen dx or shorten t_end")


@dataclass
class Prepared:
    """A scenario validated as a run would take it: the steps outside studies with their aircraft, every
    study's points (each point's aircraft validated too), the warnings of all its aircraft, and its work (of the
    steps run once and of the study points) within the limits of one run."""

    path: Path
    scenario: ScenarioFile
    steps: list  # the steps run once (not in a study), with specs[i] their aircraft
    specs: list[AircraftSpec]
    studies: list[tuple[int, object, list[dict]]]  # (index, study table, points)
    warnings: list[str] = field(default_factory=list)
    work: tuple[Work, Work] = field(default_factory=lambda: (Work(), Work()))  # outside studies, in study points
    files: AircraftFiles = field(default_factory=AircraftFiles)  # every aircraft file the scenario read
    # study index -> for each of its points, step label -> the placement (model/placement.py) under which that
    # step's aircraft shares one model with the other points of its family (steps without one are not named)
    placements: dict = field(default_factory=dict)

    @property
    def total_work(self) -> Work:
        return self.work[0] + self.work[1]


def prepare(path: str | Path) -> Prepared:
    """Everything ``flexsim run`` checks before it runs, for ``flexsim check`` and for the run itself: the
    scenario, the aircraft of its steps, its study grids, its work (work.py, before the points' aircraft) and
    every study point's aircraft. The file is read once, and each aircraft file once."""
    from ..study import grid

    path = Path(path)
    scen = read_scenario(path)
    files = AircraftFiles()
    in_study = {x for sd in scen.study for x in sd.steps}
    scen, specs = load_scenario(path, steps=[st.label for st in scen.step if st.label not in in_study], scen=scen,
                                files=files)
    keep = [i for i, st in enumerate(scen.step) if st.label not in in_study]
    warnings: dict[str, None] = {}  # in order, each once

    def note(spec_list):
        for spec in spec_list:
            if spec is not None:
                warnings.update(dict.fromkeys(spec.warnings))

    note(specs)
    studies = []
    for k, sd in enumerate(scen.study):
        try:
            studies.append((k, sd, grid(sd)))
        except SpecError as e:
            raise SpecError(f"{path}: {e}") from None
    work = scenario_work(scen, studies)
    check_work(*work, path)
    placements = {}
    for k, sd, points in studies:  # every point's aircraft is validated before anything runs
        point_specs = [load_scenario(path, p["overrides"], sd.steps, scen=scen, files=files)[1] for p in points]
        for spec_list in point_specs:
            note(spec_list)
        placements[k] = study_placements(scen, point_specs)
    return Prepared(path, scen, [scen.step[i] for i in keep], [specs[i] for i in keep], studies, list(warnings),
                    work, files, placements)


def study_placements(scen: ScenarioFile, point_specs: list[list]) -> list[dict]:
    """For each of a study's points, step label -> the placement under which the step's aircraft shares one
    model with the other points of its family: the points whose aircraft differ only in the places of masses,
    engines and the centre of mass (``point_specs``: each point's aircraft per step, None for steps outside the
    study; model/placement.py placement_families)."""
    from ..model.placement import placement_families

    out: list[dict] = [{} for _ in point_specs]
    for j, st in enumerate(scen.step):
        for point, placement in zip(out, placement_families([specs[j] for specs in point_specs])):
            if placement is not None:
                point[st.label] = placement
    return out
