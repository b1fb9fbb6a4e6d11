"""The scenario file schema (TOML): a discriminated union of step kinds, each accepting only its own keys.

Every field carries its description; README's table of step keys is generated from them
(``step_keys_markdown``; tests/test_readme.py checks that README matches).
"""

from __future__ import annotations

from typing import Annotated, Literal, Union

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict, Discriminator, Field, Tag, model_validator

from ..linear.views import View
from ..paths import valid_path
from ..results.compare import Reference, Trend
from ..study import StudyTable


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


MAX_SPEED = 2000.0  # m/s
MAX_SAMPLES = 2_000_000  # output samples of one time run
MAX_LIST = 1000  # entries of a list of speeds, altitudes, cases, inputs, table points
FilePath = Annotated[str, Field(max_length=1000), AfterValidator(valid_path)]  # relative to the scenario


def _printable(v: str) -> str:
    from ..study import _printable as check

    return check(v)


_TYPE_TAGS = {"boolean": (bool, "<true or false>"), "integer": (int, "<integer>"), "number": ((int, float), "<number>"),
              "string": (str, "<string>"), "list": (list, "<list>")}
TYPE_TAGS = tuple(tag for _, tag in _TYPE_TAGS.values())  # in pydantic's error locations; dropped from messages


def by_type(**members):
    """A union validated as the one member of the value's TOML type (boolean, integer, number, string, list; the
    first member for any other), so that an error is that member's ("load_scale[2] must be <= 1e+06"), not a
    list of every member's."""
    order = [k for k in _TYPE_TAGS if k in members]

    def tag(value) -> str:
        for k in order:
            types = _TYPE_TAGS[k][0]
            if isinstance(value, types) and not (k != "boolean" and isinstance(value, bool)):
                return _TYPE_TAGS[k][1]
        return _TYPE_TAGS[next(iter(members))][1]

    return Annotated[Union[tuple(Annotated[members[k], Tag(_TYPE_TAGS[k][1])] for k in members)],  # noqa: UP007
                     Discriminator(tag)]


Text = Annotated[str, AfterValidator(_printable)]
Label = Annotated[str, Field(min_length=1, max_length=100), AfterValidator(_printable)]
Speed = Annotated[float, Field(gt=0, le=MAX_SPEED)]


class _Range(_Strict):
    @model_validator(mode="after")
    def _order(self):
        if self.max <= self.min:
            raise ValueError(f"max ({self.max}) must be > min ({self.min})")
        return self

    def grid(self) -> np.ndarray:
        return np.linspace(self.min, self.max, self.n)


class SpeedRange(_Range):
    min: float = Field(gt=0, le=MAX_SPEED)
    max: float = Field(gt=0, le=MAX_SPEED)
    n: int = Field(ge=2, le=5000)


class KRange(_Range):
    min: float = Field(gt=0, le=100)
    max: float = Field(gt=0, le=100)
    n: int = Field(default=300, ge=10, le=20000)


class FcRange(_Range):
    """Grid of compressibility factors for potential curves."""

    min: float = Field(gt=0, le=100)
    max: float = Field(gt=0, le=100)
    n: int = Field(ge=2, le=500)


class MachRange(_Range):
    """Grid of fixed Mach numbers for the doublet lattice's potential curves (subsonic)."""

    min: float = Field(ge=0, lt=1)
    max: float = Field(gt=0, lt=1)
    n: int = Field(ge=2, le=100)


class SectionTable(_Strict):
    """Typical section in Hodges & Pierce's nondimensional parameters (density in kg/m^3)."""

    a: float = Field(gt=-1, lt=1)
    e: float = Field(gt=-1, lt=1)
    mu: float = Field(gt=0)
    r2: float = Field(gt=0)
    sigma: float = Field(gt=0)
    b: float = Field(gt=0, le=100)
    omega_theta: float = Field(gt=0, le=1e4)
    density: float = Field(gt=0, le=100)
    cla: float = Field(default=2 * np.pi, gt=0, le=20)


class GustSizing(_Strict):
    """The amplitude U_ds (m/s TAS) of 1-cos gusts, given or sized per CS 25.341 from the flight-profile
    alleviation factor fg (or z_mo, mlw_mtow, mzfw_mtow), and where the gusts start (m ahead of the nose)."""

    amplitude: float | None = Field(default=None, gt=0, le=100)
    fg: float | None = Field(default=None, gt=0, le=1)
    z_mo: float | None = Field(default=None, gt=0)
    mlw_mtow: float | None = Field(default=None, gt=0, le=1)
    mzfw_mtow: float | None = Field(default=None, gt=0, le=1)
    start_distance: float = Field(default=20.0, ge=0, le=1e5)

    @model_validator(mode="after")
    def _sizing(self):
        if self.amplitude is None and self.fg is None and None in (self.z_mo, self.mlw_mtow, self.mzfw_mtow):
            raise ValueError("give the gust amplitude, or fg, or z_mo, mlw_mtow and mzfw_mtow for CS 25.341 sizing")
        return self


class GustTable(GustSizing):
    """Discrete 1-cos gusts, one run per gradient H (m); amplitude U_ds (m/s, true airspeed) given, or sized
    per CS 25.341 from the flight-profile alleviation factor fg (or z_mo, mlw_mtow, mzfw_mtow)."""

    direction: Literal["vertical", "lateral"] = "vertical"
    H: list[Annotated[float, Field(ge=9.0, le=107.0)]] = Field(min_length=1, max_length=100)


class TurbulenceTable(_Strict):
    intensity: Literal["light", "moderate", "severe"]
    seed: int = Field(ge=0, lt=2**63)
    dx: float = Field(default=1.0, ge=0.05, le=100)


class InputTable(_Strict):
    """A control history added to the trim: amplitude in degrees (throttle: fraction)."""

    control: Annotated[str, Field(max_length=100)]
    shape: Literal["step", "doublet", "3211", "table"]
    amplitude: float = Field(default=0.0, ge=-90, le=90)
    start: float = Field(default=0.0, ge=0, le=1e5)
    duration: float = Field(default=1.0, gt=1e-4, le=1e5)
    times: list[Annotated[float, Field(ge=0, le=1e5)]] = Field(default=[], max_length=10000)
    values: list[Annotated[float, Field(ge=-90, le=90)]] = Field(default=[], max_length=10000)

    @model_validator(mode="after")
    def _table(self):
        if self.shape == "table" and (len(self.times) < 2 or len(self.times) != len(self.values)):
            raise ValueError("a tabulated input needs times and values of the same length (at least 2)")
        if self.shape == "table" and any(b - a < 1e-4 for a, b in zip(self.times, self.times[1:])):
            raise ValueError("the times of a tabulated input must increase by at least 1e-4 s")
        return self


class LimitsTable(_Strict):
    load_factor: float = Field(default=20.0, gt=0, le=1000)
    tip_fraction: float = Field(default=0.5, gt=0, le=10)


def _valid_view(text: str) -> str:
    if text != "section":
        View.parse(text)  # ValueError with the reason
    return text


# ------------------------------------------------------------------ step kinds, by the groups of keys they share

OverrideValue = by_type(number=float, boolean=bool, integer=int, string=Annotated[str, Field(max_length=100)],
                        list=Annotated[list[float], Field(max_length=MAX_LIST)])


class StepBase(_Strict):
    kind: str
    label: Label = Field(description="names every result entry of the step (up to 100 printable characters)")
    altitude: float = Field(default=0.0, ge=0, le=20000, description="m, ISA")
    density: float | None = Field(default=None, gt=0, le=100, description="kg/m^3, overrides the ISA density")
    section: SectionTable | None = Field(default=None, description="a step's own typical section (inline table as "
                                         "`[section]`), e.g. two wings in one scenario")
    aircraft: FilePath | None = Field(
        default=None, description="this step's own aircraft file (relative to the scenario)")
    overrides: Annotated[dict[Annotated[str, Field(max_length=500)], OverrideValue], Field(max_length=200)] = Field(
        default={}, description="aircraft-file values for this step, by path (see \"Paths\" under the aircraft file "
        "format): `{\"component.wing_right.root.x\" = -1.9, \"component.wing_right.station.2.GJ\" = 1e6}`; an unknown "
        "path is an error before anything runs, with the nearest key or name")
    configuration: Annotated[Text, Field(max_length=100)] = Field(
        default="", description="a name for the overridden aircraft; entries are labelled `<label> (<configuration>)`")


AERO_THEORIES = ("strip", "vlm", "dlm")  # model/parts/registry.py AERO_PARTS holds those built


class TheoryKeys(_Strict):
    aero_theory: Literal[AERO_THEORIES] = Field(
        default="strip", description="the aerodynamic theory: `strip` (strip theory), `vlm` (steady vortex "
        "lattice on the components' `panels`: trim, static aeroelasticity, `QS` stability, quasi-steady `time` "
        "runs), `dlm` (doublet "
        "lattice, the unsteady panel theory: p-k and V-g, and the p method, `stability` and `linearize` steps on the "
        "state space of its rational-function fit, `time` runs on that fit as the lattice's states, about clamped "
        "equilibria; a free aircraft: the vortex lattice's steady loads with the doublet lattice's increment, "
        "trims, p-k, V-g, time runs and, with `aero = \"US\"`, the p method, `stability` and `linearize` on the "
        "increment's fit about each trim); every entry carries it")


class AeroKeys(TheoryKeys):
    aero: list[Literal["QS", "US"]] = Field(default=["US"], min_length=1,
                                            description="`QS` (quasi-steady, C = 1) and/or `US` (unsteady)")
    unsteady: Literal["jones", "peters"] = Field(default="jones", description="finite-state model of US state "
                                                 "spaces: `jones` (2 states per strip) or `peters`")
    n_peters: int = Field(default=6, ge=1, le=16, description="Peters inflow states per strip")
    apparent_mass: bool = Field(default=True, description="false drops the non-circulatory strip loads "
                                "(QS and US alike)")


LoadScale = Annotated[float, Field(ge=-1e6, le=1e6)]


class TrimKeys(_Strict):
    trim: Literal["flexible", "rigid", "clamped"] | None = Field(
        default=None, description="equilibrium at each speed: `flexible` (rigid-body trim with the static elastic "
        "deflection), `rigid` (zero-order trim, elastic coordinates at zero, Tuzcu 2008), `clamped` (body held at "
        "`alpha_deg`); default flexible if the aircraft has `[rigid]` (for the RA and CW views too: they stand on the free "
        "aircraft's trim, Tuzcu's convention), else clamped")
    maneuver: Literal["level", "turn", "pullup", "glide"] = Field(
        default="level", description="`level` (with `gamma_deg`), `turn` (coordinated, `bank_deg`), `pullup` "
        "(`load_factor`), `glide` (straight, wings level, throttle at zero or no engine: the flight-path angle is a "
        "trim unknown; what an aircraft without thrust needs)")
    load_factor: float = Field(default=1.0, gt=0, le=10, description="pull-up load factor")
    bank_deg: float = Field(default=0.0, gt=-80, lt=80, description="bank angle of a turn (deg)")
    gamma_deg: float = Field(default=0.0, gt=-30, lt=30, description="flight-path angle of level flight (deg, "
                             "climb +; a glide solves for it)")
    thrust_limits: bool = Field(default=True, description="false lets the trim use more than the engines' maximum "
                                "thrust (stability beyond the flight envelope)")
    gravity: bool = Field(default=False, description="gravity in a clamped equilibrium (always on in free flight)")
    alpha_deg: float = Field(default=0.0, gt=-30, lt=30, description="angle of attack of the clamped body (deg)")
    load_scale: by_type(number=LoadScale,
                        list=Annotated[list[LoadScale], Field(min_length=1, max_length=MAX_LIST)]) = Field(
        default=1.0, description="factor on the aircraft's `[[point_load]]` loads (1: as declared, 0: off); a list "
        "runs the step once per value, its entries labelled `<label>, load scale <value>` (a `static` step: the "
        "load sweep, by continuation in the listed order)")

    @model_validator(mode="after")
    def _glide_path(self):
        if self.maneuver == "glide" and self.gamma_deg != 0.0:
            raise ValueError("a glide solves for its flight-path angle: gamma_deg is not used (leave it out)")
        return self

    @model_validator(mode="after")
    def _scales_once(self):
        scales = self.load_scale if isinstance(self.load_scale, list) else []
        if self.kind != "static" and len(set(scales)) < len(scales):
            twice = next(s for i, s in enumerate(scales) if s in scales[:i])
            raise ValueError(f"load_scale repeats {twice:g} (a list runs the step once per value: give each value "
                             "once; a static step's sweep may return to a value)")
        return self

    def load_scales(self) -> list[float]:
        return list(self.load_scale) if isinstance(self.load_scale, list) else [self.load_scale]


class ViewKeys(_Strict):
    case: Annotated[str, Field(max_length=200)] = Field(default="UA", description="the view: `UA`, `QR`, `RA`, `CW:<component>`, or `section`; "
                      "`:sym` / `:anti` keeps only the symmetric / antisymmetric motions (e.g. `UA:sym`)")

    @model_validator(mode="after")
    def _case(self):
        _valid_view(self.case)
        return self


class AtSpeedKeys(_Strict):
    at_speeds: Annotated[list[Speed], Field(max_length=MAX_LIST)] = Field(
        default=[], description="speeds (m/s) of the step's conditions (a flutter step writes eigenvalues to "
        "`stability` at them)")
    at_machs: Annotated[list[float], Field(max_length=MAX_LIST)] = Field(
        default=[], description="the same as Mach numbers at the step's altitude")

    @model_validator(mode="after")
    def _speeds(self):
        if any(not v > 0 for v in self.at_speeds):
            raise ValueError("at_speeds must be > 0")
        if any(not 0 < m < 1 for m in self.at_machs):
            raise ValueError("at_machs must be subsonic Mach numbers (0 < M < 1)")
        return self


class NeedsSpeeds(AtSpeedKeys):
    @model_validator(mode="after")
    def _needs(self):
        if not (self.at_speeds or self.at_machs):
            raise ValueError(f"a {self.kind} step needs at_speeds = [...] or at_machs = [...]")
        return self


class SweepKeys(_Strict):
    speeds: SpeedRange = Field(description="`{min, max, n}` m/s, the sweep grid")
    methods: list[Literal["p", "pk", "vg"]] = Field(
        default=["p"], min_length=1, description="`p` (state space: QS or the finite-state model), `pk` "
        "(Theodorsen p-k for US), `vg` (k method)")
    k_range: KRange = Field(default=KRange(min=0.01, max=3.0, n=300), description="reduced-frequency grid "
                            "`{min, max, n}` of the V-g method")
    v_ref: float | None = Field(default=None, gt=0, le=MAX_SPEED, description="speed (m/s) of the V-g "
                                "linearization (default: mid-sweep)")
    structural_damping_g: float = Field(default=0.0, ge=0, lt=1, description="V-g flutter where g crosses this value")


class FlutterStep(StepBase, AeroKeys, TrimKeys, ViewKeys, SweepKeys, AtSpeedKeys):
    """Speed sweep: flutter and divergence by each method and aerodynamic model (eigenvalues at `at_speeds`)."""

    kind: Literal["flutter"]
    normalize_by: Annotated[str, Field(max_length=100)] | None = Field(default=None, description="label of a step in the same configuration whose "
                                     "divergence speed divides the flutter speeds (`V_over_VDC`, Steele 1982)")


class CorrectionStep(StepBase, AeroKeys, TrimKeys, ViewKeys, SweepKeys):
    """Compressibility correction curves (Tuzcu 2008 sec. 5)."""

    kind: Literal["correction"]
    fc_values: FcRange | None = Field(default=None, description="`{min, max, n}`: the fixed compressibility factors "
                                      "of the potential curves (strips; required with them)")
    machs: MachRange | None = Field(default=None, description="`{min, max, n}`, 0 <= M < 1: the fixed Mach numbers of "
                                    "the doublet lattice's potential curves (`aero_theory = \"dlm\"`, required with "
                                    "it, instead of `fc_values`)")
    altitudes: Annotated[list[Annotated[float, Field(ge=0, le=20000)]], Field(max_length=100)] = Field(
        default=[], description="altitudes (m): one correction curve, one set of linear models or one set of "
        "envelope conditions per altitude; default the step's altitude")

    @model_validator(mode="after")
    def _curve_parameter(self):
        """The doublet lattice's curves hold the Mach number fixed (``machs``), the strips' the factor fc."""
        if self.aero_theory == "dlm":
            if self.fc_values is not None:
                raise ValueError("fc_values: the doublet lattice's potential curves hold the Mach number fixed: give "
                                 "machs = {min, max, n} instead")
            if self.machs is None:
                raise ValueError("machs: required with aero_theory = 'dlm' (the fixed Mach numbers of the "
                                 "potential curves)")
        else:
            if self.machs is not None:
                raise ValueError(f"machs: fixed Mach numbers are the doublet lattice's (aero_theory = 'dlm'); with "
                                 f"aero_theory = {self.aero_theory!r} give fc_values = {{min, max, n}}")
            if self.fc_values is None:
                raise ValueError("fc_values: required (the fixed compressibility factors of the potential curves)")
        return self

    def curve_values(self) -> np.ndarray:
        """The fixed values of the potential curves: Mach numbers (``machs``) or compressibility factors."""
        return (self.machs or self.fc_values).grid()


class StabilityStep(StepBase, AeroKeys, TrimKeys, ViewKeys, NeedsSpeeds):
    """Eigenvalues and named modes at given speeds."""

    kind: Literal["stability"]


class ModesStep(StepBase, AeroKeys, TrimKeys, ViewKeys, NeedsSpeeds):
    """Nguyen & Tuzcu 2009 Table 1: the first modes with structural and aeroelastic frequency, damping, name and
    symmetry."""

    kind: Literal["modes"]
    n_modes: int = Field(default=20, ge=1, le=500, description="rows of the table")


class TrimStep(StepBase, AeroKeys, TrimKeys, NeedsSpeeds):
    """Trims only."""

    kind: Literal["trim"]
    static_margin: bool = Field(default=False, description="with each converged free-flight trim, the stick-fixed "
                                "neutral point and static margin (% of the reference chord) of the quasi-rigid "
                                "aircraft and, elastic deflection settling, of the static aeroelastic one")


class MarchKeys(_Strict):
    """Keys of the steps that march the model in time (`time`, `loads`); the steps set `t_end` and `dt`."""

    limits: LimitsTable = Field(default=LimitsTable(), description="`{load_factor, tip_fraction}`: a run (nonlinear or "
                                "linear) stops, marked incomplete, at a modal deflection beyond `tip_fraction` of a "
                                "component's length, at a non-finite state or (nonlinear) at an exact beam's element "
                                "rotation beyond 0.75 rad")
    compiled: bool | Literal["auto"] = Field(
        default="auto", description="etd2: the model's right-hand side, outputs and strip positions as machine "
        "code, compiled with the system C compiler once per model and cached in `$FLEXSIM_CACHE` or `~/.cache/flexsim` (15-20 s and "
        "0.8 GB of compiler memory for the business jet); `\"auto\"`: the cached library if there is one, else "
        "compiled in a background process while the run goes on in CasADi's virtual machine (later runs use it; "
        "the process says so on stderr when the compile starts and, at its exit, if it still runs: it outlives the "
        "run on purpose; `FLEXSIM_COMPILE=0` switches this off), `true`: compile now and wait, `false`: the virtual machine. The "
        "run's `rhs` says which ran")
    step: float | None = Field(default=None, gt=0, le=10, description="etd2: internal step (s), at least dt; "
                               "default 20 ms, shortened to resolve the inputs")

    @model_validator(mode="after")
    def _time_grid(self):
        n = self.t_end / self.dt
        if n > MAX_SAMPLES:
            raise ValueError(f"t_end / dt = {n:.4g} output samples, more than the {MAX_SAMPLES} allowed")
        if self.dt > self.t_end:
            raise ValueError(f"dt ({self.dt:g} s) must not exceed t_end ({self.t_end:g} s)")
        if self.step is not None and self.step < self.dt:
            raise ValueError(f"step ({self.step:g} s) must be at least dt ({self.dt:g} s)")
        return self


class TimeStep(StepBase, AeroKeys, TrimKeys, ViewKeys, NeedsSpeeds, MarchKeys):
    """Time runs from a trim (or a clamped equilibrium) through gusts, turbulence and control inputs."""

    kind: Literal["time"]
    t_end: float = Field(default=10.0, gt=0, le=3600, description="time runs: duration (s)")
    dt: float = Field(default=0.01, ge=1e-5, le=10, description="time runs: output interval (s)")
    models: list[Literal["nonlinear", "linear"]] = Field(
        default=["nonlinear"], min_length=1, description="`nonlinear` and/or `linear` (the perturbation model of the "
        "same trim)")
    gust: GustTable | None = Field(default=None, description="`{H = [m, ...], direction = \"vertical\" or "
                                   "\"lateral\", amplitude = m/s TAS}` or sized per CS 25.341 with `fg` or `z_mo`, "
                                   "`mlw_mtow`, `mzfw_mtow`; `start_distance` (m ahead of the nose, 20); one run per H")
    turbulence: TurbulenceTable | None = Field(default=None, description="`{intensity = \"light\"/\"moderate\"/"
                                               "\"severe\", seed = int, dx = 1.0}` Dryden (MIL-F-8785C) frozen field")
    inputs: Annotated[list[InputTable], Field(max_length=100)] = Field(
        default=[], description="`[{control, shape = \"step\"/\"doublet\"/\"3211\"/\"table\", amplitude (deg; "
        "throttle: fraction), start, duration, times, values}]` added to the trim")
    geometry_rate: float = Field(default=50.0, gt=0, le=1000, description="frames per second of the 3-D geometry "
                                 "in the recording (scalars at every sample)")
    rtol: float = Field(default=1e-6, gt=0, lt=1e-2, description="cvodes: relative tolerance")
    integrator: Literal["etd2", "cvodes"] = Field(default="etd2", description="nonlinear scheme: `etd2` "
                                                  "(exponential, exact linear part) or `cvodes` (adaptive BDF, `rtol`)")


class LinearizeStep(StepBase, AeroKeys, TrimKeys, NeedsSpeeds):
    """Linear models written as .npz and .mat (A, B, C, D and the names) for the views, speeds and altitudes."""

    kind: Literal["linearize"]
    cases: Annotated[list[Annotated[str, Field(max_length=200)]], Field(max_length=20)] = Field(
        default=["UA"], min_length=1, description="the views to write (each as `case`)")
    altitudes: Annotated[list[Annotated[float, Field(ge=0, le=20000)]], Field(max_length=100)] = Field(
        default=[], description="altitudes (m): one correction curve, one set of linear models or one set of "
        "envelope conditions per altitude; default the step's altitude")
    gust_inputs: Literal["strips", "directions"] = Field(
        default="strips", description="wind inputs: every strip's (`strips`) or one frozen gust per direction at "
        "the nose (`directions`: gust_north, gust_east, gust_down), each strip's delay a Pade approximant")
    gust_directions: Annotated[list[Literal["north", "east", "down"]], Field(min_length=1, max_length=3)] = Field(
        default=["north", "east", "down"], description="the gust inputs of `gust_inputs = \"directions\"`")
    pade_order: int = Field(default=2, ge=0, le=8, description="order of each strip's delay approximant "
                            "(`gust_inputs = \"directions\"`; 0: no delay)")
    positions: bool = Field(default=True, description="keep the position and heading states (x_N, y_E, z_D, "
                            "psi) and the altitude output; false drops them (finite DC gain)")

    @model_validator(mode="after")
    def _cases(self):
        for c in self.cases:
            _valid_view(c)
        if len(set(self.gust_directions)) != len(self.gust_directions):
            raise ValueError("gust_directions: a direction given twice")
        return self


MAX_LOADS_CASES = 100_000  # gust cases of one loads step
LOAD_QUANTITIES = ("load_factor", "root_shear", "root_bending", "root_torsion", "tip_deflection", "tip_twist", "alpha",
                   "beta")
H_MIN, H_MAX = 9.14, 106.7  # m, CS 25.341(a)(2): gust gradients from 30 to 350 ft


class LoadsGustTable(GustSizing):
    """The 1-cos gust family of a loads envelope (CS 25.341(a)): gradients H (m) given, or n_H evenly spaced from
    9.14 to 106.7 m; positive and/or negative gusts; amplitude U_ds (m/s TAS) given, or sized per CS 25.341 at
    each altitude from fg (or z_mo, mlw_mtow, mzfw_mtow)."""

    direction: Literal["vertical", "lateral"] = "vertical"
    H: list[Annotated[float, Field(ge=9.0, le=107.0)]] | None = Field(default=None, min_length=1, max_length=1000)
    n_H: int = Field(default=10, ge=1, le=1000)
    senses: list[Literal["positive", "negative"]] = Field(default=["positive", "negative"], min_length=1,
                                                          max_length=2)

    @model_validator(mode="after")
    def _senses(self):
        if len(set(self.senses)) != len(self.senses):
            raise ValueError("senses must not repeat")
        return self

    def gradients(self) -> list[float]:
        return list(self.H) if self.H is not None else list(np.linspace(H_MIN, H_MAX, self.n_H)) \
            if self.n_H > 1 else [H_MAX]


class MassCaseTable(_Strict):
    """One mass case: a name and aircraft-file values (as a step's overrides, applied over them)."""

    name: Label
    overrides: Annotated[dict[Annotated[str, Field(max_length=500)], OverrideValue], Field(max_length=200)] = {}


class LoadsStep(StepBase, AeroKeys, TrimKeys, ViewKeys, NeedsSpeeds, MarchKeys):
    """Loads envelope: a 1-cos gust family (CS 25.341) over speeds x altitudes x mass cases x gradients, the max
    and min of every load and the case that sets each."""

    kind: Literal["loads"]
    altitudes: Annotated[list[Annotated[float, Field(ge=0, le=20000)]], Field(max_length=100)] = Field(
        default=[], description="altitudes (m): one correction curve, one set of linear models or one set of "
        "envelope conditions per altitude; default the step's altitude")
    gust: LoadsGustTable = Field(description="`{direction, H = [m, ...] or n_H = 10 (9.14-106.7 m), senses = "
                                 "[\"positive\", \"negative\"], amplitude = m/s TAS}` or sized per CS 25.341 at "
                                 "each altitude with `fg` or `z_mo`, `mlw_mtow`, `mzfw_mtow`; `start_distance` (m)")
    mass_cases: Annotated[list[MassCaseTable], Field(max_length=100)] = Field(
        default=[], description="`[{name, overrides = {path = value}}]`, each an aircraft of the envelope "
        "(validated before anything runs); default the aircraft as given")
    quantities: list[Literal[LOAD_QUANTITIES]] = Field(
        default=["load_factor", "root_shear", "root_bending", "root_torsion", "tip_deflection", "tip_twist"],
        min_length=1, description="the outputs enveloped, by quantity (every component's)")
    models: list[Literal["nonlinear", "linear"]] = Field(
        default=["linear"], min_length=1, description="`nonlinear` and/or `linear` (the perturbation model of the "
        "same trim)")
    t_end: float = Field(default=3.0, gt=0, le=3600, description="time runs: duration (s)")
    dt: float = Field(default=0.005, ge=1e-5, le=10, description="time runs: output interval (s)")

    @model_validator(mode="after")
    def _loads(self):
        names = [m.name for m in self.mass_cases]
        if len(set(names)) != len(names):
            raise ValueError("mass case names must be unique")
        cases = (max(len(self.mass_cases), 1) * max(len(self.altitudes), 1) * (len(self.at_speeds) + len(self.at_machs))
                 * len(self.gust.gradients()) * len(self.gust.senses))
        if cases > MAX_LOADS_CASES:
            raise ValueError(f"the envelope has {cases} gust cases, more than the {MAX_LOADS_CASES} allowed")
        return self


class StaticStep(StepBase, TheoryKeys, TrimKeys, ViewKeys, AtSpeedKeys):
    """Static equilibria under the aircraft's point loads times each `load_scale` (a clamped component or body, or
    the trimmed free aircraft), with the deformed shape of every component."""

    kind: Literal["static"]
    aerodynamics: bool = Field(default=True, description="static: false sets the density to 0 (no air loads at any "
                               "speed); without `at_speeds` a clamped step is in still air (speed 0)")

    @model_validator(mode="after")
    def _static_case(self):
        view = View.parse(self.case)
        if view.kind not in ("UA", "RA", "CW") or view.symmetry:
            raise ValueError(f"a static step's case is UA (the free aircraft, trimmed), RA (the clamped body) or "
                             f"CW:<component> (that component alone deforms) (got {self.case!r})")
        if view.kind == "UA":
            if self.trim == "clamped":
                raise ValueError("case UA is the free aircraft: use case = \"RA\" or \"CW:<component>\" for a "
                                 "clamped equilibrium")
            if not (self.at_speeds or self.at_machs):
                raise ValueError("a static step of the free aircraft (case UA) needs at_speeds = [...] or at_machs")
            if not self.aerodynamics:
                raise ValueError("a static step of the free aircraft (case UA) needs aerodynamics (it is trimmed)")
        elif self.trim in ("flexible", "rigid"):
            raise ValueError(f"case {self.case} is a clamped equilibrium: trim must be \"clamped\" or absent "
                             f"(got {self.trim!r})")
        return self


STEP_KINDS = (FlutterStep, CorrectionStep, StabilityStep, ModesStep, TrimStep, TimeStep, LinearizeStep, LoadsStep,
              StaticStep)
Step = Annotated[Union[STEP_KINDS], Field(discriminator="kind")]  # noqa: UP007


class ScenarioFile(_Strict):
    title: Annotated[Text, Field(min_length=1, max_length=200)]
    description: Annotated[str, Field(max_length=10000)] = ""
    aircraft: FilePath | None = None
    section: SectionTable | None = None
    step: list[Step] = Field(min_length=1, max_length=200)
    study: list[StudyTable] = Field(default=[], max_length=20)
    reference: list[Reference] = Field(default=[], max_length=1000)  # published values beside flexsim's
    trend: list[Trend] = Field(default=[], max_length=1000)

    @model_validator(mode="after")
    def _studies(self):
        labels = [st.label for st in self.step]
        if len(set(labels)) != len(labels):
            dup = sorted({x for x in labels if labels.count(x) > 1})
            raise ValueError(f"step labels must be unique (repeated: {', '.join(dup)})")
        studies = [sd.label for sd in self.study]
        if len(set(studies)) != len(studies):  # results name a study point by its study's label and index
            dup = sorted({x for x in studies if studies.count(x) > 1})
            raise ValueError(f"study labels must be unique (repeated: {', '.join(dup)})")
        for sd in self.study:
            missing = [x for x in sd.steps if x not in labels]
            if missing:
                raise ValueError(f"study {sd.label!r}: no step labelled {', '.join(map(repr, missing))}")
        for st in self.step:
            if getattr(st, "normalize_by", None) is not None and st.normalize_by not in labels:
                raise ValueError(f"step {st.label!r}: normalize_by names no step ({st.normalize_by!r})")
        return self

    @model_validator(mode="after")
    def _one_source(self):
        if self.aircraft is not None and self.section is not None:
            raise ValueError("give exactly one of 'aircraft' (a file path) or a [section] table")
        if self.aircraft is None and self.section is None and not all(st.section for st in self.step):
            raise ValueError("give exactly one of 'aircraft' (a file path) or a [section] table")
        return self


def step_kind_names() -> list[str]:
    return [cls.model_fields["kind"].annotation.__args__[0] for cls in STEP_KINDS]


def step_keys_markdown() -> str:
    """README's table of step keys: key, default, the step kinds that take it, meaning (from the schema)."""
    kinds = step_kind_names()
    order = [n for grp in (StepBase, ViewKeys, AeroKeys, SweepKeys, AtSpeedKeys, TrimKeys) for n in grp.model_fields]
    rows: dict[str, list] = {}
    for cls, kind in zip(STEP_KINDS, kinds):
        for name, f in cls.model_fields.items():
            if name == "kind":
                continue
            default = "required" if f.is_required() else _show_default(f.default)
            if name not in rows:
                rows[name] = [default, [], f.description or ""]
            else:  # a key of several kinds: say where its default or meaning differs
                if default != rows[name][0].split(" (")[0]:
                    rows[name][0] += f" ({kind}: {default})"
                if f.description and f.description != rows[name][2] and not rows[name][2].endswith(f.description):
                    rows[name][2] += f"; {kind}: {f.description}"
            rows[name][1].append(kind)
    names = sorted(rows, key=lambda n: order.index(n) if n in order else len(order))
    doc = {k: " ".join((c.__doc__ or "").split()) for k, c in zip(kinds, STEP_KINDS)}
    lines = ["| key | default | steps | meaning |", "|---|---|---|---|",
             "| `kind` | required | | " + "; ".join(f"`{k}`: {doc[k].rstrip('.')}" for k in kinds) + " |"]
    for name in names:
        default, ks, desc = rows[name]
        where = "all" if len(ks) == len(kinds) else ", ".join(ks)
        lines.append(f"| `{name}` | {default} | {where} | {desc} |")
    return "\n".join(lines) + "\n"


def _show_default(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, BaseModel):
        return "{" + ", ".join(f"{k} = {_show_default(x)}" for k, x in v.model_dump().items()) + "}"
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, str):
        return f'"{v}"' if v else '""'
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, list):
        return "[" + ", ".join(_show_default(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{}" if not v else str(v)
    return str(v)
