"""The interfaces of the model's parts and what they build on.

build.py (``build_model``) makes one ``Assembly`` (the model's symbols, the structure's point map and the load
accumulators), asks the structure parts for the kinetic energy and inertia, then every aerodynamic part and every
force part to add what they contribute, and writes Lagrange's equations once from the sums: one CasADi residual.
A part never writes rows of the dynamics: its loads act at material points through the point map, and their
generalized forces are the virtual work of those loads, (dv/dnu)^T f (``GeneralizedLoads``), so that they always
match the kinetic energy.

- ``AeroPart``: an aerodynamic model. Its own states (lag states per component, rows of their own), its wind inputs
  (3 per sample point, north-east-down, in its order of points), its loads (into ``Assembly.loads['aerodynamic']``)
  and possibly an input left open (``symbols.OpenInput``: strips' alpha_eff) with a frequency ``transfer`` of it
  for the frequency-domain methods (the coupling G T(omega) H of flexsim.linear.frequency).
- ``ForcePart``: a force model that is not aerodynamic lift (gravity, propulsion, point loads, slender bodies, body
  drag): loads only, into the accumulator of its kind.
The registries (registry.py) name them.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ...structure.aircraft import AircraftStructure, MassSet
from ...structure.part import Point, times
from ...structure.points import PointMap
from ..kinematics import c_bi
from ..placement import Placed

# the kinds of loads, each summed apart (root loads, the loads function and the load factor name them)
AERODYNAMIC, PROPULSION, APPLIED, GRAVITY, INERTIA = "aerodynamic", "propulsion", "applied", "gravity", "inertia"
EXTERNAL = (PROPULSION, APPLIED)  # the external loads besides the aerodynamic ones, in this order


def dm(a) -> ca.DM:
    """Numbers as a CasADi constant with exact zeros removed (they are structural: block-sparse couplings between
    components), which keeps the symbolic expressions small."""
    return ca.sparsify(ca.DM(np.asarray(a, dtype=float)))


def rodrigues(v, axis: np.ndarray, angle):
    """v (3, numbers) turned about the unit ``axis`` by ``angle`` (a symbol): Rodrigues' formula
    (a control surface's panel normals, vlm.py and doublet_lattice.py)."""
    v = np.asarray(v, float)
    c, s = ca.cos(angle), ca.sin(angle)
    return dm(v) * c + dm(np.cross(axis, v)) * s + dm(axis * float(axis @ v)) * (1 - c)


def _held(load, at):
    """A load on an implicit point (an exact beam's) as cut symbols of its own where the point map cuts its
    recursions (structure/cuts.py): the body's equations and the beam's recursion then read it locally."""
    if isinstance(at, Point) and at.implicit and getattr(at.owner, "cuts", None) is not None:
        return at.owner.cuts(load, "load", at.key[0:2])  # one unit per section (a strip's loads, a mass point's)
    return load


class GeneralizedLoads:
    """Accumulates generalized forces [F; M_O; Q] from point forces and section moments, and keeps each load with
    the component it acts on (for the root loads)."""

    def __init__(self, n_q: int):
        self.F = ca.SX.zeros(3)
        self.M = ca.SX.zeros(3)
        self._Q = ca.SX.zeros(n_q)
        self.items: list[tuple[int, object, object]] = []  # (component, force or None, r or moment)
        self._implicit: list[tuple[object, object, object]] = []  # (point, force or None, moment or None)

    def force(self, f, r, B, owner: int = -1):
        """A force f at r; B = dr/dq, or the point (structure/points.py) whose B^T f it is."""
        f = _held(f, B)
        self.F += f
        self.M += ca.cross(r, f)
        if isinstance(B, Point) and B.implicit:
            self._implicit.append((B, f, None))
        elif self._Q.shape[0]:
            self._Q += B.Bt(f) if isinstance(B, Point) else times(B.T, f)
        self.items.append((owner, f, r))

    def moment(self, m, R, owner: int = -1):
        """A moment m on a section whose elastic angular velocity is R qd (or on the point's section)."""
        m = _held(m, R)
        self.M += m
        if isinstance(R, Point) and R.implicit:
            self._implicit.append((R, None, m))
        elif self._Q.shape[0]:
            self._Q += R.Rt(m) if isinstance(R, Point) else times(R.T, m)
        self.items.append((owner, None, m))

    def add_Q(self, Q) -> None:
        """Generalized forces given as such (on the elastic coordinates)."""
        self._Q += Q

    @property
    def Q(self):
        """The generalized forces; those of points whose shapes are implicit (exact beams) by their structure
        parts' recursions, all their loads at once (structure/points.py)."""
        if not self._implicit:
            return self._Q
        return self._Q + self._implicit[0][0].owner.generalized_forces(self._implicit)


@dataclass
class Assembly:
    """What every part builds on: the model's symbols (x, xdot, u, w, p and the named parts of x), the structure
    and its point map, the modal mass set, and the load accumulators by kind (``loads``). ``wind`` is the whole
    wind input; a part reads its own points' winds through ``wind_of``."""

    spec: object  # AircraftSpec
    structure: AircraftStructure
    layout: object  # StateLayout
    controls: list[str]
    x: ca.SX
    xdot: ca.SX
    u: ca.SX
    wind: ca.SX
    p: ca.SX
    points: PointMap
    mass: MassSet  # the mass points whose kinematics are linear (structure parts with linear kinematics, rigid body)
    first_moment: object  # sum m r of ``mass`` (an expression of q)
    n_wind_points: int
    loads: dict = field(default_factory=dict)
    wind_offsets: dict = field(default_factory=dict)  # part key -> index of its first wind point
    parameter_offsets: dict = field(default_factory=dict)  # part key -> index in p of its first own parameter
    # the mass points and engines whose place is a parameter (model/placement.py; ``mass`` holds the others)
    placed: Placed = field(default_factory=Placed)
    # the named pieces of x and p (made from them): attitude, body velocities, elastic coordinates and rates, C_bi,
    # gravity in body axes, density, compressibility factor, gravity, load scale
    Theta: object = field(init=False)
    V: object = field(init=False)
    omega: object = field(init=False)
    q: object = field(init=False)
    qd: object = field(init=False)
    Cbi: object = field(init=False)
    g_b: object = field(init=False)
    rho: object = field(init=False)
    fc: object = field(init=False)
    grav: object = field(init=False)
    load_scale: object = field(init=False)

    def __post_init__(self):
        g = self.layout.groups
        self.rho, self.fc, self.grav, self.load_scale = self.p[0], self.p[1], self.p[2], self.p[3]
        self.Theta, self.V, self.omega = self.x[g["Theta"]], self.x[g["V"]], self.x[g["omega"]]
        self.q, self.qd = self.x[g["q"]], self.x[g["qd"]]
        self.Cbi = c_bi(self.Theta)
        self.g_b = ca.mtimes(self.Cbi, ca.vertcat(0, 0, self.grav))
        for kind in (GRAVITY, AERODYNAMIC, PROPULSION, INERTIA):
            self.loads[kind] = GeneralizedLoads(self.structure.n_q)

    def loads_of(self, kind: str) -> GeneralizedLoads:
        """The accumulator of loads of ``kind`` (made on first use: APPLIED only exists with point loads)."""
        if kind not in self.loads:
            self.loads[kind] = GeneralizedLoads(self.structure.n_q)
        return self.loads[kind]

    def wind_of(self, part: str, j: int):
        """The inertial wind (3,) at wind point j of aerodynamic part ``part`` (its own order)."""
        k = self.wind_offsets.get(part, 0) + j
        return self.wind[3 * k : 3 * k + 3]

    def parameters_of(self, part: str, n: int):
        """The n parameters of aerodynamic part ``part`` in p (after rho, fc, g, load_scale; AeroPart.parameters
        gives their values at an operating point)."""
        k = self.parameter_offsets[part]
        return self.p[k : k + n]

    def mean_wind_body(self):
        """The mean of every wind point's inertial wind in body axes: the wind of parts without wind points of their
        own (body drag, slender bodies, the aircraft's airspeed output)."""
        n = self.n_wind_points
        mean = ca.sum2(ca.reshape(self.wind, 3, n)) / n if n else ca.DM.zeros(3)
        return ca.mtimes(self.Cbi, mean)

    def component_index(self, name: str) -> int:
        return [c.component.name for c in self.structure.components].index(name)

    def engine_point(self, index: int) -> Point:
        """The thrust point of engine ``index`` (spec.engines; on a component): the point map's, or the placement's
        when its place is a parameter."""
        pt = self.placed.engine_point(index)
        if pt is not None:
            return pt
        eng = self.spec.engines[index]
        return self.points.at(eng.component, eng.s, self.structure.component(eng.component).frame.T @ eng.offset)


@dataclass
class AeroBuilt:
    """What an aerodynamic part adds besides its loads: the rows of its own states (in the layout's order of its
    states), the body-axis positions of its wind points (expressions, (3,) each) and its open input (the symbol, its
    quasi-steady value and the transfer inputs; its closure is made by ``AeroPart.close`` after the structure's
    placeholders are filled)."""

    rows: list = field(default_factory=list)
    wind_points: list = field(default_factory=list)
    open_symbol: object = None
    quasi_steady: object = None
    transfer_inputs: object = None


class AeroPart(ABC):
    """An aerodynamic model of the lifting surfaces (module docstring)."""

    key: str = ""  # its name in the registry (registry.AERO_PARTS)
    # its loads are in the state-space residual (strips); False: only in its coupling's transfer (the doublet
    # lattice), the state space takes them from their rational-function fit (flexsim.linear.rfa_model)
    loads_in_residual: bool = True
    frequency_domain: bool = True  # it has a frequency-domain operator (p-k, V-g): an open input and its transfer
    # its loads at every point read the motion of every point (a panel lattice's influence matrix), so the
    # exact beams' cut form gains nothing from locality (model/jacobian_form.py)
    couples_every_point: bool = False

    @property
    @abstractmethod
    def lag_states(self) -> dict[str, int]:
        """Its states per component (the layout's lag group, component by component)."""

    @property
    @abstractmethod
    def n_wind_points(self) -> int:
        """The points where it samples the wind (3 wind inputs each)."""

    @property
    @abstractmethod
    def wind_points(self) -> np.ndarray:
        """(P, 3) undeformed body-axis positions of its wind points."""

    @abstractmethod
    def wind_names(self, structure: AircraftStructure) -> tuple[str, ...]:
        """The names of its wind inputs (3 per point: ..._north, _east, _down)."""

    @property
    @abstractmethod
    def aero_model(self) -> str:
        """What the linear models call it ('quasi-steady', 'jones', 'peters6', ...)."""

    @property
    def states_per_point(self) -> int:
        return 0

    @property
    def n_parameters(self) -> int:
        """Parameters of its own in the model's p (after rho, fc, g, load_scale): numbers of the operating point
        its expressions take as symbols (the vortex lattice: its influence matrix at the Mach number)."""
        return 0

    def parameters(self, mach: float) -> np.ndarray:
        """The values of its own parameters at Mach number ``mach`` (``n_parameters`` of them)."""
        return np.zeros(0)

    @abstractmethod
    def build(self, a: Assembly) -> AeroBuilt:
        """Add its loads to ``a.loads[AERODYNAMIC]`` and return its rows, wind points and open input."""

    def close(self, quasi_steady, x, layout):
        """The closure of its open input (the value the state-space model gives it) from its quasi-steady value."""
        return quasi_steady

    def transfer(self, values: np.ndarray, point):
        """Its open input per unit of its quasi-steady value in harmonic motion (flexsim.linear.frequency.Transfer)
        at the operating point ``point`` (flexsim.linear.model.OperatingPoint: speed, density, altitude) where its
        transfer inputs have ``values``; None without an open input."""
        return None

    def fixed_numbers(self) -> np.ndarray:
        """Numbers its functions depend on besides their expressions (part of the function store's key; strips:
        the semichords of their transfer)."""
        return np.zeros(0)

    def chord_weights(self) -> tuple[np.ndarray, np.ndarray]:
        """(weights, chords) whose weighted mean is the model's reference chord when the file gives none."""
        return np.zeros(0), np.zeros(0)

    def mirror_states(self, P: np.ndarray, layout, twin_of, structure) -> None:
        """Fill the mirror operator's rows of its states (symmetry.py): ``twin_of(component)`` is the mirror
        component's name."""


class ForcePart(ABC):
    """A force model that adds loads only (module docstring)."""

    @staticmethod
    @abstractmethod
    def applies(spec) -> bool:
        """Whether the aircraft has anything of this part (a part that does not apply adds nothing)."""

    @abstractmethod
    def build(self, a: Assembly) -> None:
        """Add its loads to the accumulator of its kind."""
