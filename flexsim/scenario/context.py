"""What the steps of one scenario run share: the run context (models, trim solvers, time-marching evaluators),
the output folder, the results, the figures switch, the configuration of a study point and the progress sink;
and the flight conditions of a step (equilibria at each speed)."""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

import numpy as np

from .. import atmosphere
from ..context import RunContext
from ..equilibrium import Condition, FlightCondition, TrimContinuation
from ..equilibrium.clamped import ClampedContinuation
from ..errors import AnalysisError, NotAvailable, OutsideRange
from ..results import Results
from .aero import step_aero
from .names import OutputNames, slug  # noqa: F401 - slug: the steps' file-name parts
from .progress import StepStarted


@dataclass
class Conditions:
    """The equilibria of one step at one altitude: free-flight trims (flexible or rigid, continued along each
    sweep) or the clamped static equilibrium; fc from the aircraft's compressibility at the speed's Mach
    number unless ``fc`` is given (potential curves); the panel methods' Mach number the flight's unless
    ``fixed_mach`` is given (their potential curves: clamped equilibria only, scenario/aero.py check_theory)."""

    step: object
    spec: object
    kind: str  # flexible | rigid | clamped
    altitude: float
    rho: float
    g: float
    fc: float | None
    run: RunContext
    load_scale: float = 1.0  # the factor on the aircraft's point loads (p[3])
    fixed_mach: float | None = None  # the panel methods' Mach number held fixed (a correction step's curves); None: V / a

    @property
    def speed_of_sound(self) -> float:
        return float(atmosphere.speed_of_sound(self.altitude))

    def mach(self, V: float) -> float:
        return V / self.speed_of_sound

    def _fc(self, V: float) -> float:
        if self.fc is not None:
            return self.fc
        try:
            return self.spec.compressibility.factor(V / self.speed_of_sound)
        except OutsideRange as e:
            raise OutsideRange(f"compressibility at {V:.6g} m/s: {e}") from None

    def equilibrium_of(self, model) -> Callable[[float], object]:
        """speed -> equilibrium of ``model``; each call of this method starts a new continuation."""
        st = self.step
        if self.kind == "clamped":
            continuation = None
            clamped = ClampedContinuation(model, lambda V: Condition(
                V, self.rho, self._fc(V), self.g, np.deg2rad(st.alpha_deg), 0.0, self.altitude, self.load_scale))
        else:
            continuation = TrimContinuation(self.run.trim_solver(model, self.kind, st.thrust_limits))

        def eq_of(V: float):
            if continuation is None:
                return clamped(V) if self.fixed_mach is None else replace(clamped(V), fixed_mach=self.fixed_mach)
            if self.fixed_mach is not None:  # refused before (check_theory): the trims' lattice is at V / a
                raise NotAvailable("a fixed Mach number of the panel methods with free-flight trims is not built")
            f = self._fc(V)
            cond = FlightCondition(st.maneuver, V, self.rho, f, self.g, self.altitude, np.deg2rad(st.gamma_deg),
                                   bank=np.deg2rad(st.bank_deg) if st.maneuver == "turn" else None,
                                   load_factor=st.load_factor, load_scale=self.load_scale)
            return continuation(cond)

        return eq_of


class StepContext:
    def __init__(self, scen, out: Path, results: Results, run: RunContext | None = None, figures: bool = True,
                 configuration: str = "", progress: Callable[[object], None] | None = None, drawer=None,
                 workers: int | None = 1, scheduler: str | None = None, names: OutputNames | None = None,
                 files=None, placements: dict | None = None):
        self.scen, self.out, self.results = scen, Path(out), results
        # step label -> the placement (model/placement.py) in which alone its aircraft differ between the points of
        # the study this context runs a point of: their models share one model's symbols and functions
        self.placements = placements or {}
        if files is None:
            from .loading import AircraftFiles

            files = AircraftFiles()
        self.files = files  # the aircraft files read (loading.AircraftFiles): a mass case's aircraft from its data
        self.workers, self.scheduler = workers, scheduler  # where a step's own parallel work goes (loads)
        self.run = run or RunContext()
        self.figures, self.configuration = figures, configuration
        self.drawer = drawer  # a FigureWorker (flexsim.output.figure_worker); made on first use if None
        self._progress = progress
        self.names = names or OutputNames()  # stems and file names, distinct in this run (names.py)

    # ------------------------------------------------------------------ labels
    def configuration_of(self, step) -> str:
        return " ".join(c for c in (step.configuration, self.configuration) if c)

    def label(self, step) -> str:
        """The label of a step's entries, with the configuration of a study point or of the step."""
        conf = self.configuration_of(step)
        return f"{step.label} ({conf})" if conf else step.label

    def stem(self, step=None, label: str | None = None) -> str:
        """The file-name stem of a step's (or a label's) outputs: its label made a file name, distinct from every
        other label's in this run ("a/b" and "a b" get a_b and a_b_2; names.py)."""
        return self.names.stem(self.label(step) if label is None else label)

    def claim(self, base: str, *extensions: str) -> str:
        """The name (``base`` or base_2, ...) under which to write ``base + extension`` for each extension, no
        file of this run having it yet (compared without case): e.g. two speeds that print alike."""
        return self.names.claim(base, *extensions)

    def tags(self, step) -> dict:
        return {"label": self.label(step), "step": step.label, "configuration": self.configuration_of(step),
                "aero_theory": step.aero_theory}

    # ------------------------------------------------------------------ models and conditions
    def model(self, spec, aero: str, step):
        """The model of ``spec`` with the step's aerodynamic model ``aero`` (a key of aero.py STEP_AERO)."""
        return self.run.model(spec, step_aero(aero).options(step), self.placements.get(step.label))

    def trim_kind(self, spec, step) -> str:
        return step.trim or ("flexible" if spec.rigid is not None else "clamped")

    def conditions(self, spec, step, altitude: float | None = None, fc: float | None = None,
                   fixed_mach: float | None = None) -> Conditions:
        h = step.altitude if altitude is None else altitude
        rho = step.density
        if rho is None:
            sec = step.section or self.scen.section
            rho = sec.density if sec is not None else float(atmosphere.density(h))
        kind = self.trim_kind(spec, step)
        g = 9.80665 if (step.gravity or kind != "clamped") else 0.0
        scale = getattr(step, "load_scale", 1.0)
        return Conditions(step, spec, kind, h, rho, g, fc, self.run, scale if not isinstance(scale, list) else 1.0,
                          fixed_mach)

    def speeds_of(self, step, altitude: float | None = None) -> list[float]:
        a = float(atmosphere.speed_of_sound(step.altitude if altitude is None else altitude))
        return list(step.at_speeds) + [m * a for m in step.at_machs]

    # ------------------------------------------------------------------ results, figures, progress
    def add(self, record):
        return self.results.add(record)

    def fail(self, step, message: str):
        return self.results.fail(step.label, message, configuration=self.configuration_of(step))

    @contextmanager
    def attempt(self, step, what: str = ""):
        """Run a part of a step under the error policy: an analysis failure (an AnalysisError: no trim, no crossing,
        a singular matrix, a value outside a table, ...) becomes a failure entry and the step goes on; anything else
        is a bug and goes to the runner (an internal failure)."""
        prefix = f"{what}: " if what else ""
        try:
            yield
        except AnalysisError as e:
            self.fail(step, f"{prefix}{e}")

    def figure(self, name: str, claimed: bool = False) -> Path | None:
        """The path of a figure to draw (``name``, or name_2, ... if a file of this run has that name; as given if
        ``claimed`` by ctx.claim with the files it goes with), recorded in the results; None when figures are off."""
        if not self.figures:
            return None
        if not claimed:
            stem, dot, ext = name.rpartition(".")
            name = self.claim(stem, dot + ext) + dot + ext
        self.results.figures.append(name)
        return self.out / name

    def draw(self, plot: str, name: str, *args, claimed: bool = False, **kwargs) -> str | None:
        """Queue the figure ``name``: flexsim.output.plots.<plot>(*args, path, **kwargs) on plain data, drawn
        beside the analysis; the name it is written under (recorded in the results: ``name``, or name_2, ... if a
        file of this run has that name), or None when figures are off."""
        path = self.figure(name, claimed)
        if path is None:
            return None
        if self.drawer is None:
            from ..output.figure_worker import FigureWorker

            self.drawer = FigureWorker(background=False)
        self.drawer.submit(plot, path, *args, **kwargs)
        return path.name

    def progress(self, step, detail: str = "") -> None:
        if self._progress is not None:
            self._progress(StepStarted(step.label, step.kind, detail))
