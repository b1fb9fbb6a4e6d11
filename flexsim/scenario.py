"""Scenario files (TOML): schema and runner.

A scenario names an aircraft file (or a typical section) and a list of steps; ``run_scenario``
runs them and writes ``results.json`` (keys documented in README) and figures into a folder.
"""

from __future__ import annotations

import re
import time
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from . import __version__, atmosphere
from .compare import Reference, Trend, compare
from .errors import AnalysisError, SpecError
from .model.build import Model, build_model
from .output import plots
from .output.files import write_json
from .spec import AircraftSpec, load_aircraft, typical_section
from .spec.load import read_toml, validate
from .stability.eigen import eigen, name_modes
from .stability.flutter import MethodResult, aero_model_name, run_p, run_pk, run_vg
from .linear import linearize, parse_view, state_matrix, view_basis
from .stability.correction import correction_curve, intersect
from .study import StudyTable, grid, run_points
from .trim import Condition, FlightCondition, TrimSolver, clamped_equilibrium


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


class SpeedRange(_Strict):
    min: float = Field(gt=0)
    max: float = Field(gt=0)
    n: int = Field(ge=2, le=5000)

    @model_validator(mode="after")
    def _order(self):
        if self.max <= self.min:
            raise ValueError(f"max ({self.max}) must be > min ({self.min})")
        return self

    def grid(self) -> np.ndarray:
        return np.linspace(self.min, self.max, self.n)


class KRange(SpeedRange):
    n: int = Field(default=300, ge=10, le=20000)


class SectionTable(_Strict):
    """Typical section in Hodges & Pierce's nondimensional parameters (density in kg/m^3)."""

    a: float = Field(gt=-1, lt=1)
    e: float = Field(gt=-1, lt=1)
    mu: float = Field(gt=0)
    r2: float = Field(gt=0)
    sigma: float = Field(gt=0)
    b: float = Field(gt=0)
    omega_theta: float = Field(gt=0)
    density: float = Field(gt=0)
    cla: float = Field(default=2 * np.pi, gt=0)


class FcRange(SpeedRange):
    """Grid of compressibility factors for potential curves."""


class GustTable(_Strict):
    """Discrete 1-cos gusts, one run per gradient H (m); amplitude U_ds (m/s, true airspeed) given, or sized
    per CS 25.341 from the flight-profile alleviation factor fg (or z_mo, mlw_mtow, mzfw_mtow)."""

    direction: Literal["vertical", "lateral"] = "vertical"
    H: list[Annotated[float, Field(ge=9.0, le=107.0)]] = Field(min_length=1)
    amplitude: float | None = Field(default=None, gt=0)
    fg: float | None = Field(default=None, gt=0, le=1)
    z_mo: float | None = Field(default=None, gt=0)
    mlw_mtow: float | None = Field(default=None, gt=0, le=1)
    mzfw_mtow: float | None = Field(default=None, gt=0, le=1)
    start_distance: float = Field(default=20.0, ge=0)

    @model_validator(mode="after")
    def _sizing(self):
        if self.amplitude is None and self.fg is None and None in (self.z_mo, self.mlw_mtow, self.mzfw_mtow):
            raise ValueError("give the gust amplitude, or fg, or z_mo, mlw_mtow and mzfw_mtow for CS 25.341 sizing")
        return self


class TurbulenceTable(_Strict):
    intensity: Literal["light", "moderate", "severe"]
    seed: int = Field(ge=0)
    dx: float = Field(default=1.0, gt=0)


class InputTable(_Strict):
    """A control history added to the trim: amplitude in degrees (throttle: fraction)."""

    control: str
    shape: Literal["step", "doublet", "3211", "table"]
    amplitude: float = 0.0
    start: float = Field(default=0.0, ge=0)
    duration: float = Field(default=1.0, gt=0)
    times: list[float] = []
    values: list[float] = []

    @model_validator(mode="after")
    def _table(self):
        if self.shape == "table" and (len(self.times) < 2 or len(self.times) != len(self.values)):
            raise ValueError("a tabulated input needs times and values of the same length (at least 2)")
        if self.shape == "table" and any(b <= a for a, b in zip(self.times, self.times[1:])):
            raise ValueError("the times of a tabulated input must increase")
        return self


class LimitsTable(_Strict):
    load_factor: float = Field(default=20.0, gt=0)
    tip_fraction: float = Field(default=0.5, gt=0)


class Step(_Strict):
    kind: Literal["flutter", "stability", "correction", "trim", "time", "modes"]
    label: str = Field(min_length=1)
    case: str = "UA"
    aero: list[Literal["QS", "US"]] = Field(default=["US"], min_length=1)
    methods: list[Literal["p", "pk", "vg"]] = Field(default=["p"], min_length=1)
    unsteady: Literal["jones", "peters"] = "jones"
    n_peters: int = Field(default=6, ge=1, le=16)
    apparent_mass: bool = True  # the non-circulatory (apparent-mass) strip loads, in QS and US alike
    speeds: SpeedRange | None = None
    at_speeds: list[float] = []
    k_range: KRange = KRange(min=0.01, max=3.0, n=300)
    v_ref: float | None = Field(default=None, gt=0)
    altitude: float = Field(default=0.0, ge=0, le=20000)
    density: float | None = Field(default=None, gt=0)
    gravity: bool = False
    alpha_deg: float = Field(default=0.0, gt=-30, lt=30)
    structural_damping_g: float = Field(default=0.0, ge=0, lt=1)
    section: SectionTable | None = None
    fc_values: FcRange | None = None
    altitudes: list[float] = []
    at_machs: list[float] = []
    trim: Literal["flexible", "rigid", "clamped"] | None = None
    maneuver: Literal["level", "turn", "pullup"] = "level"
    load_factor: float = Field(default=1.0, gt=0, le=10)
    bank_deg: float = Field(default=0.0, gt=-80, lt=80)
    gamma_deg: float = Field(default=0.0, gt=-30, lt=30)
    thrust_limits: bool = True
    t_end: float = Field(default=10.0, gt=0)
    dt: float = Field(default=0.01, gt=0)
    models: list[Literal["nonlinear", "linear"]] = Field(default=["nonlinear"], min_length=1)
    gust: GustTable | None = None
    turbulence: TurbulenceTable | None = None
    inputs: list[InputTable] = []
    limits: LimitsTable = LimitsTable()
    geometry_rate: float = Field(default=50.0, gt=0)
    rtol: float = Field(default=1e-6, gt=0, lt=1e-2)
    integrator: Literal["etd2", "cvodes"] = "etd2"
    compiled: bool = False  # etd2: the model's right-hand side and outputs as machine code (compiled once, cached)
    step: float | None = Field(default=None, gt=0)
    overrides: dict[str, bool | int | float | list[float]] = {}
    aircraft: str | None = None  # this step's aircraft file (relative to the scenario), instead of the scenario's
    configuration: str = ""
    normalize_by: str | None = None
    n_modes: int = Field(default=20, ge=1, le=500)

    @model_validator(mode="after")
    def _needs(self):
        if self.kind == "time" and not (self.at_speeds or self.at_machs):
            raise ValueError("a time step needs its speed: at_speeds = [V] or at_machs = [M]")
        if any(not 0 < m < 1 for m in self.at_machs):
            raise ValueError("at_machs must be subsonic Mach numbers (0 < M < 1)")
        if self.kind == "trim" and not (self.at_speeds or self.at_machs):
            raise ValueError("a trim step needs at_speeds or at_machs")
        if self.kind in ("flutter", "correction") and self.speeds is None:
            raise ValueError(f"a {self.kind} step needs a speeds table {{min, max, n}}")
        if self.kind == "correction" and self.fc_values is None:
            raise ValueError("a correction step needs fc_values = {min, max, n}")
        if any(not 0 <= h <= 20000 for h in self.altitudes):
            raise ValueError("altitudes must be within 0 to 20000 m")
        if self.kind == "modes" and not (self.at_speeds or self.at_machs):
            raise ValueError("a modes step needs at_speeds or at_machs")
        if self.kind == "stability" and not (self.at_speeds or self.at_machs):
            raise ValueError("a stability step needs at_speeds = [...] or at_machs = [...]")
        if any(not v > 0 for v in self.at_speeds):
            raise ValueError("at_speeds must be > 0")
        return self


class ScenarioFile(_Strict):
    title: str = Field(min_length=1)
    description: str = ""
    aircraft: str | None = None
    section: SectionTable | None = None
    step: list[Step] = Field(min_length=1)
    study: list[StudyTable] = []
    reference: list[Reference] = []  # published values to set beside flexsim's (compare.py)
    trend: list[Trend] = []

    @model_validator(mode="after")
    def _studies(self):
        labels = [st.label for st in self.step]
        if len(set(labels)) != len(labels):
            dup = sorted({x for x in labels if labels.count(x) > 1})
            raise ValueError(f"step labels must be unique (repeated: {', '.join(dup)})")
        for sd in self.study:
            missing = [x for x in sd.steps if x not in labels]
            if missing:
                raise ValueError(f"study {sd.label!r}: no step labelled {', '.join(map(repr, missing))}")
        for st in self.step:
            if st.normalize_by is not None and st.normalize_by not in labels:
                raise ValueError(f"step {st.label!r}: normalize_by names no step ({st.normalize_by!r})")
        return self

    @model_validator(mode="after")
    def _one_source(self):
        if self.aircraft is not None and self.section is not None:
            raise ValueError("give exactly one of 'aircraft' (a file path) or a [section] table")
        if self.aircraft is None and self.section is None and not all(st.section for st in self.step):
            raise ValueError("give exactly one of 'aircraft' (a file path) or a [section] table")
        return self


def _section_spec(s: SectionTable) -> AircraftSpec:
    return typical_section(s.a, s.e, s.mu, s.r2, s.sigma, s.b, s.omega_theta, s.density, s.cla)


def load_scenario(path: str | Path, overrides: dict | None = None,
                  steps: list[str] | None = None) -> tuple[ScenarioFile, list[AircraftSpec | None]]:
    """Validate a scenario and the aircraft of each of its steps (checked before anything runs); ``overrides``
    (aircraft-file path -> value) apply under each step's own ``overrides``, to the steps labelled in ``steps``
    only when given (the others get no aircraft: None)."""
    path = Path(path)
    scen = validate(ScenarioFile, read_toml(path), path)
    cache: dict = {}

    def aircraft(step_overrides: dict, file: str | None):
        if scen.section is not None and file is None:
            if "section" not in cache:
                cache["section"] = _section_spec(scen.section)
            return cache["section"]
        file = file or scen.aircraft
        if file is None:
            return None
        merged = {**(overrides or {}), **step_overrides}
        key = (file,) + tuple(sorted((k, str(v)) for k, v in merged.items()))
        if key not in cache:
            cache[key] = load_aircraft(path.parent / file, merged)
        return cache[key]

    specs = []
    for st in scen.step:
        if steps is not None and st.label not in steps:
            specs.append(None)
            continue
        spec = _section_spec(st.section) if st.section is not None else aircraft(st.overrides, st.aircraft)
        where = f"{path}: step {st.label!r}"
        if st.case == "section" and spec.components[0].name != "section":
            raise SpecError(f"{where}: case 'section' needs a [section] table")
        view, sym = parse_view(_view(st))
        names = [c.name for c in spec.components]
        if view.startswith("CW:") and view[3:] not in names:
            raise SpecError(f"{where}: case {st.case!r} names no component (have {', '.join(names)})")
        if view not in ("UA", "QR", "RA") and not view.startswith("CW:"):
            raise SpecError(f"{where}: case {st.case!r} is not UA, QR, RA, CW:<component> or section "
                            "(optionally with :sym or :anti)")
        if view in ("UA", "QR") and spec.rigid is None:
            raise SpecError(f"{where}: case {st.case} needs an aircraft with a [rigid] table")
        if "vg" in st.methods and (view in ("UA", "QR") or sym):
            raise SpecError(f"{where}: the V-g method applies to elastic views, not {st.case}")
        if st.trim in ("flexible", "rigid") and spec.rigid is None:
            raise SpecError(f"{where}: trim = {st.trim!r} needs an aircraft with a [rigid] table")
        if st.kind == "correction" and spec.compressibility.model == "none":
            raise SpecError(f"{where}: a correction step needs a [compressibility] table in the aircraft file")
        specs.append(spec)
    return scen, specs


def _view(st: Step) -> str:
    return "CW:section" if st.case == "section" else st.case


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_").lower()


class Runner:
    """Runs the steps of one scenario; models are built once per aircraft and aerodynamic model."""

    def __init__(self, scen: ScenarioFile, specs: list[AircraftSpec], out: Path, progress=None, figures: bool = True,
                 configuration: str = ""):
        self.scen, self.specs, self.out = scen, specs, out
        self.figures, self.configuration = figures, configuration
        self.models: dict[tuple, Model] = {}
        self.progress = progress or (lambda msg: None)
        self.results: dict = {
            "flexsim_version": __version__,
            "title": scen.title,
            "aircraft": sorted({s.name for s in specs}),
            "flutter": [],
            "divergence": [],
            "stability": [],
            "trim": [],
            "correction": [],
            "sweeps": [],
            "figures": [],
            "time_runs": [],
            "modes": [],
            "failures": [],
        }
        self.failures = self.results["failures"]

    def model(self, spec: AircraftSpec, aero: str, step: Step) -> Model:
        key = ((id(spec), "qs") if aero == "QS" else (id(spec), step.unsteady, step.n_peters)) + (step.apparent_mass,)
        if key not in self.models:
            self.models[key] = build_model(spec, key[1], n_peters=step.n_peters, apparent_mass=step.apparent_mass)
        return self.models[key]

    def _label(self, step: Step) -> str:
        """The label of a step's entries, with the configuration of a study point or of the step."""
        conf = " ".join(c for c in (step.configuration, self.configuration) if c)
        return f"{step.label} ({conf})" if conf else step.label

    def _configuration(self, step: Step) -> str:
        return " ".join(c for c in (step.configuration, self.configuration) if c)

    def trim_kind(self, spec: AircraftSpec, step: Step) -> str:
        return step.trim or ("flexible" if spec.rigid is not None else "clamped")

    def conditions(self, spec: AircraftSpec, step: Step, altitude: float | None = None, fc: float | None = None):
        """(eq_of, rho): the equilibrium at each speed, a free-flight trim (flexible or rigid) or the
        clamped static equilibrium; fc from the aircraft's compressibility at the speed's Mach number
        unless ``fc`` is given (potential curves)."""
        h = step.altitude if altitude is None else altitude
        rho = step.density
        if rho is None:
            sec = step.section or self.scen.section
            rho = sec.density if sec is not None else float(atmosphere.density(h))
        a = float(atmosphere.speed_of_sound(h))
        g = 9.80665 if (step.gravity or self.trim_kind(spec, step) != "clamped") else 0.0
        comp = spec.compressibility
        kind = self.trim_kind(spec, step)

        def eq_of(model: Model, V: float):
            try:
                f = comp.factor(V / a) if fc is None else fc
            except ValueError as e:
                raise AnalysisError(f"{step.label}: compressibility at {V:.6g} m/s: {e}") from None
            if kind == "clamped":
                return clamped_equilibrium(model, Condition(V, rho, f, g, np.deg2rad(step.alpha_deg), 0.0, h))
            cond = FlightCondition(step.maneuver, V, rho, f, g, h, np.deg2rad(step.gamma_deg),
                                   bank=np.deg2rad(step.bank_deg) if step.maneuver == "turn" else None,
                                   load_factor=step.load_factor)
            return self.trim_solver(model, kind, step.thrust_limits).solve(cond)

        return eq_of, rho

    def trim_solver(self, model: Model, kind: str, limits: bool) -> TrimSolver:
        cache = model.__dict__.setdefault("_trim_solvers", {})
        key = (kind, limits)
        if key not in cache:
            cache[key] = TrimSolver(model, kind, thrust_limits=limits)
        return cache[key]

    def speeds_of(self, step: Step) -> list[float]:
        a = float(atmosphere.speed_of_sound(step.altitude))
        return list(step.at_speeds) + [m * a for m in step.at_machs]

    def run(self) -> dict:
        t0 = time.perf_counter()
        for step, spec in zip(self.scen.step, self.specs):
            getattr(self, f"_{step.kind}")(step, spec)
        normalize(self.results, self.scen)
        self.results["wall_time_s"] = time.perf_counter() - t0
        return self.results

    # ------------------------------------------------------------------ methods
    def _method(self, spec: AircraftSpec, step: Step, aero: str, method: str, eq_of) -> MethodResult:
        view, speeds = _view(step), step.speeds.grid()
        if method == "p":
            return run_p(self.model(spec, aero, step), view, speeds, eq_of, aero)
        qs = self.model(spec, "QS", step)
        if method == "pk":
            if aero == "US":
                return run_pk(qs, view, speeds, eq_of)
            return _as_method(run_p(qs, view, speeds, eq_of, "QS"), "pk")
        v_ref = step.v_ref or 0.5 * (step.speeds.min + step.speeds.max)
        k = np.geomspace(step.k_range.min, step.k_range.max, step.k_range.n)
        return run_vg(qs, view, eq_of, v_ref, k, unsteady=aero == "US", g_s=step.structural_damping_g)

    # ------------------------------------------------------------------ steps
    def _flutter(self, step: Step, spec: AircraftSpec) -> None:
        eq_of, rho = self.conditions(spec, step)
        for aero in step.aero:
            for method in step.methods:
                self.progress(f"{step.label}: {aero} {method}")
                try:
                    res = self._method(spec, step, aero, method, eq_of)
                except AnalysisError as e:  # e.g. no trim at the first speed: reported, the scenario goes on
                    self.failures.append(f"{step.label}: {aero} {method}: {e}")
                    continue
                self._record(step, res, rho)
        if step.at_speeds:
            self._stability(step, spec)

    def _equilibria(self, step: Step, model: Model, aero: str, eq_of, missing: str):
        """(V, equilibrium) at each of the step's speeds: free-flight trims recorded, failures (no equilibrium:
        ``missing`` says what is then not computed) listed and skipped."""
        for V in self.speeds_of(step):
            try:
                eq = eq_of(model, V)
            except AnalysisError as e:
                self.failures.append(f"{step.label}: {e}")
                continue
            if hasattr(eq, "unknowns"):
                self._record_trim(step, eq, aero, V)
            if not eq.converged:
                self.failures.append(f"{step.label}: no equilibrium at {V:.6g} m/s ({aero}), {missing}")
                continue
            yield V, eq

    def _stability(self, step: Step, spec: AircraftSpec) -> None:
        view = _view(step)
        eq_of, rho = self.conditions(spec, step)
        for aero in step.aero:
            model = self.model(spec, aero, step)
            first = len(self.results["stability"])
            for V, eq in self._equilibria(step, model, aero, eq_of, "no eigenvalues"):
                A, idx, basis = state_matrix(linearize(model, eq.x, eq.u, eq.w, eq.p), view)
                e = eigen(A, idx, model.mirror, basis)
                names = name_modes(model, e, eq.x, model.mirror)
                self.results["stability"].append({
                    "label": self._label(step), "step": step.label, "configuration": self._configuration(step), "case": step.case, "aero": aero, "aero_model": aero_model_name(model),
                    "speed_m_s": V, "mach": V / float(atmosphere.speed_of_sound(step.altitude)),
                    "altitude_m": step.altitude, "density_kg_m3": rho, "n_states": int(A.shape[0]),
                    "trim": self.trim_kind(spec, step),
                    "eigenvalues": [[z.real, z.imag] for z in e.values],
                    "modes": [_mode_entry(n, z) for n, z in zip(names, e.values)],
                })
            done = self.results["stability"][first:]
            if self.figures and len(done) > 1:
                name = f"{_slug(self._label(step))}_{aero}_eigenvalues.png"
                plots.eigenvalue_map(done, f"{self.scen.title}: {self._label(step)} ({step.case}, {aero}, "
                                     f"h = {step.altitude:g} m)", self.out / name)
                self.results["figures"].append(name)

    def _modes(self, step: Step, spec: AircraftSpec) -> None:
        """Nguyen & Tuzcu 2009 Table 1 form: for the first modes of the view at a trim, the structural
        frequency (the same state in vacuum), the aeroelastic frequency and damping ratio, the name and the
        symmetry; aeroelastic and structural modes are paired by eigenvector correlation."""
        from scipy.optimize import linear_sum_assignment

        view = _view(step)
        eq_of, rho = self.conditions(spec, step)
        for aero in step.aero:
            model = self.model(spec, aero, step)
            for V, eq in self._equilibria(step, model, aero, eq_of, "no modes"):
                p0 = eq.p.copy()
                p0[0] = 0.0
                systems = []
                for p in (eq.p, p0):
                    A, idx, basis = state_matrix(linearize(model, eq.x, eq.u, eq.w, p), view)
                    e = eigen(A, idx, model.mirror, basis)
                    keep = [i for i in range(e.values.size) if e.values[i].imag >= 0]
                    systems.append((e, keep))
                (ea, ka), (es, ks) = systems
                names = name_modes(model, ea, eq.x, model.mirror)
                va, vs = ea.full_vectors()[:, ka], es.full_vectors()[:, ks]
                mac = np.abs(va.conj().T @ vs) ** 2 / np.outer(np.sum(np.abs(va) ** 2, 0), np.sum(np.abs(vs) ** 2, 0))
                r, c = linear_sum_assignment(1.0 - mac)
                pair = dict(zip(r, c))
                order = sorted(range(len(ka)), key=lambda i: abs(ea.values[ka[i]]))
                rows = []
                for i in order:
                    lam = ea.values[ka[i]]
                    name = names[ka[i]]
                    if name == "aero lag":
                        continue
                    ls = es.values[ks[pair[i]]] if i in pair else None
                    sym = "sym" if " sym " in f" {name} " else ("anti" if " anti " in f" {name} " else "")
                    if not sym and name in ("phugoid", "short period", "altitude", "position x", "pitch attitude"):
                        sym = "sym"
                    elif not sym and name in ("Dutch roll", "roll subsidence", "spiral", "heading", "position y", "bank"):
                        sym = "anti"
                    rows.append({"name": name, "symmetry": sym, "structural_hz": abs(ls.imag) / (2 * np.pi) if ls is not None else None,
                                 "aeroelastic_hz": abs(lam.imag) / (2 * np.pi), "damping_ratio": -lam.real / abs(lam) if abs(lam) > 0 else None,
                                 "re": lam.real, "im": lam.imag, "mac": float(mac[i, pair[i]]) if i in pair else None})
                    if len(rows) >= step.n_modes:
                        break
                self.results["modes"].append({"label": self._label(step), "step": step.label,
                                              "configuration": self._configuration(step), "case": step.case,
                                              "aero": aero, "aero_model": aero_model_name(model), "speed_m_s": V,
                                              "mach": V / float(atmosphere.speed_of_sound(step.altitude)),
                                              "altitude_m": step.altitude, "density_kg_m3": rho, "modes": rows})

    def _trim(self, step: Step, spec: AircraftSpec) -> None:
        eq_of, _ = self.conditions(spec, step)
        for aero in step.aero:
            model = self.model(spec, aero, step)
            for V in self.speeds_of(step):
                self._record_trim(step, eq_of(model, V), aero, V)

    def _record_trim(self, step: Step, tr, aero: str, V: float) -> None:
        entry = {"label": self._label(step), "step": step.label, "configuration": self._configuration(step), "kind": tr.kind, "maneuver": tr.condition.maneuver, "aero": aero,
                 "speed_m_s": V, "mach": V / float(atmosphere.speed_of_sound(step.altitude)),
                 "altitude_m": step.altitude, "density_kg_m3": tr.condition.rho, "converged": tr.converged,
                 "residual": tr.residual, "status": tr.status, "iterations": tr.iterations,
                 "seconds": tr.seconds, **tr.unknowns, "deflections": tr.deflections}
        self.results["trim"].append(entry)
        if not tr.converged:
            self.failures.append(f"{step.label}: trim at {V:.6g} m/s ({aero}) failed: {tr.status}, "
                                 f"residual {tr.residual:.3e}")

    def _correction(self, step: Step, spec: AircraftSpec) -> None:
        """Potential flutter/divergence curves over fc and their intersections with the correction
        curves of each altitude (Tuzcu 2008 sec. 5)."""
        altitudes = step.altitudes or [step.altitude]
        fcs = step.fc_values.grid()
        speeds = step.speeds.grid()
        for aero in step.aero:
            for method in step.methods:
                self.progress(f"{step.label}: {aero} {method}, {fcs.size} values of fc")
                for h in altitudes:
                    cache: dict[float, MethodResult] = {}

                    def at(fc: float, h=h, cache=cache, aero=aero, method=method) -> MethodResult:
                        if fc not in cache:
                            cache[fc] = self._method(spec, step, aero, method, self.conditions(spec, step, h, fc)[0])
                        return cache[fc]

                    for f in fcs:
                        at(float(f))
                    fc_of_V = correction_curve(spec.compressibility, h)
                    rho = self.conditions(spec, step, h)[1]
                    entry = {"label": self._label(step), "step": step.label, "configuration": self._configuration(step), "case": step.case, "aero": aero, "method": method,
                             "altitude_m": h, "density_kg_m3": rho, "fc": fcs.tolist(),
                             "correction_speed_m_s": speeds.tolist(),
                             "correction_fc": [fc_of_V(V) for V in speeds]}
                    for kind in ("flutter", "divergence"):
                        pot = [(getattr(at(float(f)), kind) or {}).get("speed") for f in fcs]
                        exact = lambda fc, kind=kind: (getattr(at(float(fc)), kind) or {}).get("speed")  # noqa: E731
                        hit = intersect(fcs, [np.nan if v is None else v for v in pot], fc_of_V, exact)
                        entry[f"potential_{kind}_m_s"] = pot
                        res0 = at(float(fcs[0]))
                        base = {"label": self._label(step), "step": step.label, "configuration": self._configuration(step), "case": step.case, "aero": aero, "method": method,
                                "aero_model": res0.aero_model, "altitude_m": h, "density_kg_m3": rho,
                                "n_states": res0.n_states, "via": "correction curve", "fc": hit.fc,
                                "speed_m_s": hit.speed, "note": hit.note}
                        if kind == "flutter":
                            f = getattr(at(hit.fc), kind) if hit.fc is not None else None
                            base.update(frequency_rad_s=f["frequency"] if f else None,
                                        frequency_hz=f["frequency"] / (2 * np.pi) if f else None,
                                        reduced_frequency=f.get("reduced_frequency") if f else None,
                                        mode=f["mode"] if f else None,
                                        mode_at_flutter=f.get("mode_at_flutter") if f else None,
                                        body_freedom=bool(f.get("body_freedom")) if f else None,
                                        trim=f.get("trim") if f else None)  # Tuzcu 2008 Table 1
                        else:
                            d = getattr(at(hit.fc), kind) if hit.fc is not None else None
                            base["mode"] = d["mode"] if d else None
                            base["trim"] = d.get("trim") if d else None
                        entry[f"{kind}_intersection"] = {"speed_m_s": hit.speed, "fc": hit.fc}
                        self.results[kind].append(base)
                    if self.figures:
                        name = f"{_slug(self._label(step))}_{aero}_{method}_h{int(round(h))}_correction.png"
                        plots.correction_plot(entry, f"{self.scen.title}: {self._label(step)} ({step.case}, {aero} "
                                              f"{method}, h = {h:g} m)", self.out / name)
                        entry["figure"] = name
                        self.results["figures"].append(name)
                    self.results["correction"].append(entry)

    def _time(self, step: Step, spec: AircraftSpec) -> None:
        """Time runs from a trim (or a clamped equilibrium) through gusts, turbulence and control inputs."""
        from .aero.gusts import OneMinusCosine, design_gust_velocity, dryden_field, flight_profile_alleviation
        from .linear import linearize as lin_at
        from .simulate.inputs import ControlInput, InputSet
        from .simulate.march import Limits, LinearSimulator, NonlinearSimulator, strip_wind_along_trim
        from .output.rerun_log import write_arrays, write_recording

        eq_of, rho = self.conditions(spec, step)
        unknown = [c.control for c in step.inputs if c.control not in self.model(spec, step.aero[0], step).controls]
        if unknown:
            raise SpecError(f"step {step.label!r}: no control named {', '.join(unknown)}")
        inputs = InputSet(tuple(
            ControlInput(c.control, c.shape, c.amplitude if c.control == "throttle" else np.radians(c.amplitude),
                         c.start, c.duration, tuple(c.times),
                         tuple(c.values if c.control == "throttle" else np.radians(c.values))) for c in step.inputs))
        runs = [None] if step.gust is None else list(step.gust.H)
        view = _view(step) if self.trim_kind(spec, step) == "clamped" else None
        limits = Limits(step.limits.load_factor, step.limits.tip_fraction)
        for aero in step.aero:
            model = self.model(spec, aero, step)
            free = None if view is None else np.concatenate([view_basis(model, view)[0], model.layout.groups["R"]])
            for V in self.speeds_of(step):
                eq = eq_of(model, V)
                if not eq.converged:
                    self.failures.append(f"{step.label}: no equilibrium at {V:.6g} m/s, no time run")
                    continue
                x0 = eq.x.copy()
                R0 = x0[model.layout.groups["R"]]
                for H in runs:
                    dist, info = [], {}
                    if H is not None:
                        g = step.gust
                        if g.amplitude is not None:
                            U = g.amplitude
                        else:
                            fg = g.fg if g.fg is not None else flight_profile_alleviation(step.altitude, g.z_mo, g.mlw_mtow, g.mzfw_mtow)
                            U = design_gust_velocity(H, step.altitude, fg)
                        direction = (0.0, 0.0, -1.0) if g.direction == "vertical" else (0.0, 1.0, 0.0)
                        nose = max(float(np.max(model.strip_points[:, 0])), 0.0) if model.n_strips else 0.0
                        dist.append(OneMinusCosine(U, H, R0[0] + nose + g.start_distance, direction))
                        info.update(gust_H_m=H, gust_U_ds_m_s=U, gust_direction=g.direction)
                    if step.turbulence is not None:
                        tb = step.turbulence
                        dist.append(dryden_field(V * step.t_end * 1.2 + 200.0, tb.dx, step.altitude, tb.intensity,
                                                 tb.seed, R0[0] - 100.0))
                        info.update(turbulence=tb.intensity, seed=tb.seed)
                    for kind in step.models:
                        tag = _slug(f"{self._label(step)}_{aero}_{kind}_V{V:.0f}" + (f"_H{H:g}" if H is not None else ""))
                        self.progress(f"{step.label}: {kind} run {tag}")
                        if kind == "nonlinear":
                            sim = NonlinearSimulator(model, eq.p, eq.u, dist, inputs, rtol=step.rtol,
                                                     atol=step.rtol * 1e-2, free=free, compiled=step.compiled)
                            if step.integrator == "cvodes":
                                h = sim.run(x0, step.t_end, step.dt, limits)
                            else:
                                lin0 = lin_at(model, eq.x, eq.u, eq.w, eq.p)
                                A = LinearSimulator(lin0, step.dt, free=free, discretize=False).A
                                h = sim.run_etd(x0, A, step.t_end, step.dt, _etd_step(step, V), limits, lin0)
                        else:
                            lin = lin_at(model, eq.x, eq.u, eq.w, eq.p)
                            lsim = LinearSimulator(lin, step.dt, free=free)
                            h = lsim.run(step.t_end, lambda t: inputs.delta_array(model.controls, t),
                                         strip_wind_along_trim(model, lin, dist),
                                         _wind_at_origin(dist, R0, eq, model))
                        self._record_time(step, model, h, tag, V, aero, kind, info)

    def _record_time(self, step, model, h, tag, V, aero, kind, info) -> None:
        from .output.rerun_log import write_arrays, write_recording

        title = f"{self.scen.title}: {step.label} (V = {V:.4g} m/s, {aero}, {kind})"
        rrd = write_recording(self.out / f"{tag}.rrd", h, model, title, step.geometry_rate)
        npz = write_arrays(self.out / f"{tag}.npz", h)
        png = plots.time_history_plot(h, title, self.out / f"{tag}.png")
        n = h.output("load_factor")
        dn = n - n[0]
        k = int(np.argmax(np.abs(dn))) if dn.size else 0
        bending = {name.split(".")[0]: float(np.abs(h.output(name)).max())
                   for name in h.output_names if name.endswith(".root_bending") and "wing" in name}
        entry = {"label": self._label(step), "step": step.label, "configuration": self._configuration(step), "model": kind, "aero": aero, "aero_model": aero_model_name(model),
                 "speed_m_s": V, "altitude_m": step.altitude, "t_end_s": step.t_end, "dt_s": step.dt,
                 "complete": h.complete, "message": h.message, "rrd": rrd.name, "npz": npz.name, "figure": png.name,
                 "peak_load_factor": float(n[k]) if n.size else None,
                 "peak_incremental_load_factor": float(dn[k]) if dn.size else None,
                 "time_of_peak_s": float(h.t[k]) if n.size else None,
                 "peak_root_bending_Nm": max(bending.values()) if bending else None,
                 "peak_root_bending_by_component_Nm": bending, "wall_time_s": h.seconds,
                 "realtime_factor": (h.t[-1] / h.seconds) if h.t.size and h.seconds > 0 else None,
                 "scheme": h.extra.get("scheme", "cvodes" if kind == "nonlinear" else "first-order hold"),
                 "rhs": h.extra.get("rhs"), **info}
        self.results["time_runs"].append(entry)
        self.results["figures"].append(png.name)
        if not h.complete:
            self.failures.append(f"{step.label}: {kind} run {tag} incomplete: {h.message}")

    def _record(self, step: Step, res: MethodResult, rho: float) -> None:
        speeds = step.speeds.grid()
        base = {"label": self._label(step), "step": step.label, "configuration": self._configuration(step),
                "case": step.case, "aero": res.aero, "method": res.method,
                "aero_model": res.aero_model, "altitude_m": step.altitude, "density_kg_m3": rho,
                "n_states": res.n_states, "seconds": res.seconds}
        rng = f"between {speeds[0]:.6g} and {speeds[-1]:.6g} m/s"
        f = res.flutter
        self.results["flutter"].append({
            **base, "speed_m_s": f["speed"] if f else None, "frequency_rad_s": f["frequency"] if f else None,
            "frequency_hz": f["frequency"] / (2 * np.pi) if f else None,
            "reduced_frequency": f.get("reduced_frequency") if f else None, "mode": f["mode"] if f else None,
            "mode_at_flutter": f.get("mode_at_flutter") if f else None,
            "body_freedom": bool(f.get("body_freedom")) if f else None,
            "body_participation": f.get("body_participation") if f else None, "trim": f.get("trim") if f else None,
            "note": "; ".join(res.notes + ([] if f else [f"no flutter {rng}"])),
        })
        d = res.divergence
        self.results["divergence"].append({
            **base, "speed_m_s": d["speed"] if d else None, "mode": d["mode"] if d else None,
            "trim": d.get("trim") if d else None,
            "note": "; ".join(([] if d else [f"no divergence {rng}" if res.method != "vg" else "no divergence"])
                              + [n for n in res.notes if n.startswith("sweep stopped")]),
        })
        shapes = {kind: (getattr(res, kind) or {}).pop("shape", None) for kind in ("flutter", "divergence")}
        if not self.figures:  # study points keep their entries only
            return
        name = f"{_slug(self._label(step))}_{res.aero}_{res.method}.png"
        for kind, shape in shapes.items():
            if shape:
                fig = name.replace(".png", f"_{kind}_mode.png")
                e = self.results[kind][-1]
                plots.mode_shape_plot(shape, f"{self.scen.title}: {self._label(step)} ({step.case}, {res.aero}, "
                                      f"{res.method}): {kind} mode '{e['mode']}' at {e['speed_m_s']:.5g} m/s",
                                      self.out / fig)
                e["mode_shape_figure"] = fig
                self.results["figures"].append(fig)
        title = f"{self.scen.title}: {self._label(step)} ({step.case}, {res.aero} {res.aero_model}, {res.method})"
        (plots.vg_plot if res.method == "vg" else plots.damping_frequency_plot)(res, title, self.out / name)
        self.results["figures"].append(name)
        sweep = {"label": self._label(step), "step": step.label, "configuration": self._configuration(step),
                 "case": step.case, "aero": res.aero, "method": res.method, "aero_model": res.aero_model,
                 "figure": name, **res.curves}
        if res.method in ("p", "pk"):
            locus = name.replace(".png", "_locus.png")
            plots.root_locus_plot(sweep, f"{title}: root locus", self.out / locus)
            self.results["figures"].append(locus)
            sweep["root_locus"] = locus
        self.results["sweeps"].append(sweep)


def _etd_step(step: Step, V: float) -> float:
    """Internal step of the exponential integrator: given, or 20 ms, shortened to resolve the shortest input
    (a tenth of a gust's length 2H/V, a fifth of a control input's duration, the turbulence sampling)."""
    if step.step is not None:
        return max(step.step, step.dt)
    h = 0.02
    if step.gust is not None:
        h = min(h, 0.1 * 2 * min(step.gust.H) / V)
    for c in step.inputs:
        h = min(h, 0.2 * c.duration if c.shape != "table" else min(np.diff(c.times)))
    if step.turbulence is not None:
        h = min(h, max(step.turbulence.dx / V, step.dt))
    return max(step.dt, h)


def _wind_at_origin(dist, R0, eq, model):
    """Wind at the body origin along the trim trajectory, for the linear runs' histories."""
    from .aero.gusts import wind_at
    from .model.kinematics import c_bi

    lay = model.layout
    v_in = np.array(c_bi(eq.x[lay.groups["Theta"]])).T @ eq.x[lay.groups["V"]]

    def f(t):
        pos = R0[:, None] + v_in[:, None] * np.asarray(t)[None, :]
        return np.column_stack([np.broadcast_to(c, t.shape) for c in wind_at(dist, pos[0], pos[1], pos[2])]) \
            if dist else np.zeros((np.size(t), 3))

    return f


def _as_method(res: MethodResult, method: str) -> MethodResult:
    res.method = method
    res.notes.append("quasi-steady p-k = p method on the quasi-steady model (Steele 1982 eq. B-9)")
    return res


def _mode_entry(name: str, z: complex) -> dict:
    mag = abs(z)
    return {"name": name, "re": z.real, "im": z.imag, "frequency_hz": abs(z.imag) / (2 * np.pi),
            "damping_ratio": -z.real / mag if mag > 0 else None}


def normalize(results: dict, scen: ScenarioFile) -> None:
    """Flutter entries of steps with ``normalize_by`` get V_over_VDC: their speed over the divergence speed of
    the named step in the same configuration (Steele 1982's normalization by the clamped-wing divergence)."""
    steps = {st.label: st for st in scen.step}
    for e in results["flutter"]:
        st = steps.get(e.get("step"))
        if st is None or st.normalize_by is None:
            continue
        refs = [d["speed_m_s"] for d in results["divergence"] if d.get("step") == st.normalize_by
                and d.get("configuration") == e.get("configuration") and d["speed_m_s"] is not None]
        if not refs:
            refs = [d["speed_m_s"] for d in results["divergence"] if d.get("step") == st.normalize_by
                    and d["speed_m_s"] is not None]
        e["V_DC_m_s"] = refs[0] if refs else None
        e["V_over_VDC"] = e["speed_m_s"] / refs[0] if refs and e["speed_m_s"] is not None else None


def run_scenario(path: str | Path, out: str | Path, progress=None, workers: int | None = None,
                 scheduler: str | None = None, point_progress=None) -> dict:
    """Run a scenario file and write DIR/results.json, figures and the report; returns the results.

    Steps named by a ``[[study]]`` run at every point of its grid (in worker processes, or on the Dask
    cluster at ``scheduler``); the others run once."""
    scen = validate(ScenarioFile, read_toml(Path(path)), Path(path))
    in_study = {x for sd in scen.study for x in sd.steps}
    scen, specs = load_scenario(path, steps=[st.label for st in scen.step if st.label not in in_study])
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    keep = [i for i, st in enumerate(scen.step) if st.label not in in_study]
    studies = [(k, sd, grid(sd)) for k, sd in enumerate(scen.study)]
    for _, sd, points in studies:  # every point's aircraft is validated before anything runs
        for p in points:
            load_scenario(path, p["overrides"], sd.steps)
    base = scen.model_copy(update={"step": [scen.step[i] for i in keep]}) if keep else None
    runner = Runner(base or scen, [specs[i] for i in keep], out, progress)
    results = runner.run() if keep else runner.results
    t0 = time.perf_counter()
    results["study"] = []
    for k, sd, points in studies:
        if progress:
            progress(f"study {sd.label!r}: {len(points)} points")
        done = run_points(str(path), k, points, str(out), workers, scheduler, point_progress)
        entry = {"label": sd.label, "parameters": [{"name": p.label, "values": p.values} for p in sd.parameters],
                 "grid": [list(p["values"].values()) for p in points], "points": []}
        for p, r in zip(points, done):
            entry["points"].append({"index": p["index"], "label": p["label"], "values": p["values"],
                                    "overrides": p["overrides"], "ok": r["ok"], "failures": r["failures"],
                                    "flutter": r["flutter"], "divergence": r["divergence"]})
            for key in ("flutter", "divergence", "trim", "stability", "time_runs"):
                for e in r[key]:
                    results[key].append({**e, "study": sd.label, "point": p["index"]})
            results["failures"] += [f"study {sd.label!r}, point {p['label']}: {f}" for f in r["failures"]]
        if sd.plot == "auto":
            name = f"study_{_slug(sd.label)}.png"
            if plots.study_plot(entry, f"{scen.title}: {sd.label}", out / name):
                entry["figure"] = name
                results["figures"].append(name)
        results["study"].append(entry)
    normalize(results, scen)
    for sd in results["study"]:  # the normalized values inside the study entries too
        for p in sd["points"]:
            p["flutter"] = [e for e in results["flutter"] if e.get("study") == sd["label"] and e.get("point") == p["index"]]
    results["study_wall_time_s"] = time.perf_counter() - t0
    results["references"], results["trends"] = compare(results, scen.reference, scen.trend)
    results["scenario"] = str(path)
    write_json(out / "results.json", results)
    from .output.report import write_report

    write_report(out, results)
    return results
