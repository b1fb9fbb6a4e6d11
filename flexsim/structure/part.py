"""The interface of a structure part: what one kind of component structure (``beam`` in the aircraft file; the
registry, registry.py) gives the rest of flexsim, and the types it gives it in.

Numbers (the undeformed structure): its degrees of freedom with their names and typed meaning (``Dof``), its
stiffness and damping, its mass points, its shapes linearized at q = 0 (``shapes``: what the mirror operator,
mode-shape reports and clamped frequencies take), the undeformed points and section frames, whether a state is
within its model's range (``problems``) and what a time run screens at every sample (``screen``).

Symbols (the point map, points.py): the material ``Point`` at an address (span s, offset delta) with its position,
section rotation, and their rates; the pose and state of a section carrying another component's root; a child's
root resultant on it; the kinetic energy and inertia loads of parts whose kinematics are not linear in q; the tip
motion for the outputs. A part whose kinematics are linear (``linear_kinematics``: r = a + B q exactly, constant
shapes B, R) has explicit shapes: its mass enters the closed-form kinetic-energy integrals and its points' generalized
forces are B^T f, R^T m. A part whose kinematics are nonlinear (an exact beam) keeps its shapes implicit
(``Point.implicit``): its points are placeholders filled by its own recursion (points.py)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .sections import skews

MOTIONS = ("flap", "chord", "torsion", "axial")  # what a degree of freedom moves (component frame)


def dm(a) -> ca.DM:
    """Numbers as a CasADi constant with exact zeros removed (structural zeros keep expressions small)."""
    return ca.sparsify(ca.DM(np.asarray(a, dtype=float)))


def times(A, v):
    """A v for a numeric (numpy) or symbolic (CasADi) matrix A."""
    return ca.mtimes(A, v) if isinstance(A, ca.SX | ca.MX) else ca.mtimes(dm(A), v)


def skew_sx(v):
    """The cross-product matrix of a symbolic 3-vector."""
    return ca.vertcat(ca.horzcat(0, -v[2], v[1]), ca.horzcat(v[2], 0, -v[0]), ca.horzcat(-v[1], v[0], 0))


@dataclass(frozen=True)
class RangeCheck:
    """Why a component's coordinates q are outside its structure part's range: ``problems(q, fraction)``."""

    problems: object  # (q, deflection_fraction) -> list[str]


@dataclass(frozen=True)
class Dof:
    """One elastic degree of freedom of a component: its name (unique in the component) and what it moves."""

    name: str
    motion: str  # one of MOTIONS


@dataclass(frozen=True)
class ComponentShapes:
    """Shape functions of one component evaluated at span points: component-frame arrays
    Phi_t (P, 3, n) and Phi_r (P, 3, n)."""

    phi_t: np.ndarray
    phi_r: np.ndarray
    frames: np.ndarray | None = None  # (P, 3, 3) a curved exact beam's unloaded section frames (None: straight)

    def point(self, delta: np.ndarray) -> np.ndarray:
        """S = Phi_t - [delta x] Phi_r for offsets delta (P, 3) or (3,) (a curved beam: the offset turned by its
        section frame, Lambda_0 delta): (P, 3, n)."""
        delta = np.broadcast_to(delta, (self.phi_t.shape[0], 3))
        if self.frames is not None:
            delta = np.einsum("pij,pj->pi", self.frames, delta)
        return self.phi_t - np.einsum("pij,pjn->pin", skews(delta), self.phi_r)


@dataclass(frozen=True)
class MassPoints:
    """Mass points of a component (component frame) or of the rigid body (body frame)."""

    m: np.ndarray  # (P,) kg
    rho0: np.ndarray  # (P, 3) m, undeformed position relative to the root
    S: np.ndarray  # (P, 3, n) displacement shapes
    R: np.ndarray  # (P, 3, n) rotation shapes
    J: np.ndarray  # (P, 3, 3) kg m^2 rotary inertia about the point


@dataclass
class Point:
    """A material point: position r (body axes), its undeformed position a, the section's rotation, and the
    maps of its shapes B = dr/dq and R = d omega_el / d qd (numpy arrays on parts with linear kinematics; on the
    others they stay implicit: their map gives the rates and the generalized forces)."""

    r: object
    a: np.ndarray
    rotation: object  # linear: the small rotation vector R q; implicit: the 3 x 3 section rotation in body axes
    B: np.ndarray | None = None
    R: np.ndarray | None = None
    owner: object = None  # implicit points: the PointMap that gives the rates (placeholders)
    key: tuple | None = None

    @property
    def implicit(self) -> bool:
        """Its shapes are implicit (an exact beam's): its rates and generalized forces come from its map."""
        return self.B is None

    def rotate(self, v):
        """A vector fixed in the section (body axes, undeformed) as the section has turned it."""
        v = dm(v) if isinstance(v, np.ndarray) else v
        return ca.mtimes(self.rotation, v) if self.implicit else v + ca.cross(self.rotation, v)

    def elastic_velocity(self, qd):
        return self.owner.velocity_of(self) if self.implicit else times(self.B, qd)

    def velocity(self, V, w, qd):
        return V + ca.cross(w, self.r) + self.elastic_velocity(qd)

    def angular_velocity(self, qd):
        """The section's elastic angular velocity R qd (body axes)."""
        return self.owner.angular_velocity_of(self) if self.implicit else times(self.R, qd)

    def Bt(self, f):
        """B^T f: the generalized force of a force f at a point with explicit shapes."""
        return times(self.B.T, f)

    def Rt(self, m):
        """R^T m: the generalized force of a moment m on the section of a point with explicit shapes."""
        return times(self.R.T, m)


class StructurePart(ABC):
    """One kind of component structure (module docstring). Every method takes the component (spec.types.Component)
    it is asked about; the symbolic ones take the point map ``pm`` (points.PointMap) too."""

    key: str = ""  # the aircraft file's ``beam`` value
    linear_kinematics: bool = True  # r = a + B q exactly (constant shapes)

    # ---------------------------------------------------------------- numbers
    @abstractmethod
    def dofs(self, c) -> list[Dof]:
        """Its degrees of freedom in the order of its coordinates."""

    def numbers(self, c):
        """What the part computes of component ``c`` once per model build (assembly.build_component keeps it:
        ComponentStructure.numbers; an exact beam's elements, strain_beam.StrainBeam), or None. The methods that
        take ``numbers`` use the build's where given and compute them from ``c`` where not (the same values)."""
        return None

    @abstractmethod
    def shapes(self, c, s: np.ndarray, numbers=None) -> ComponentShapes:
        """Phi_t and Phi_r at span points s, linearized at q = 0."""

    def undeformed_points(self, c, s: np.ndarray, delta: np.ndarray, numbers=None) -> np.ndarray:
        """Positions (P, 3, component frame, from the root) of the points at span s (P,) and offsets delta (P, 3)
        from the elastic axis at q = 0."""
        return np.column_stack([s, np.zeros((s.size, 2))]) + delta

    def section_frames(self, c, s, numbers=None) -> np.ndarray | None:
        """The unloaded section frames (P, 3, 3) at span s where they are not the component frame, else None."""
        return None

    def curved(self, c) -> bool:
        """Its unloaded section axes differ from the component frame somewhere."""
        return False

    @abstractmethod
    def stiffness(self, c, n_quad: int) -> np.ndarray:
        """K (n, n) of its coordinates."""

    @abstractmethod
    def distributed_mass(self, c, n_quad: int) -> MassPoints:
        """The mass points of its distributed mass (component frame)."""

    @abstractmethod
    def problems(self, c, q: np.ndarray, deflection_fraction: float) -> list[str]:
        """Why its coordinates q are outside its model's range (empty: inside)."""

    def range_check(self, c) -> "RangeCheck":
        """``problems`` of component ``c`` with what does not depend on q computed once (a model checks every
        trim and linearization: model/validity.py)."""
        return RangeCheck(lambda q, fraction: self.problems(c, q, fraction))

    def screen(self, c, cols: np.ndarray):
        """What a time run checks at every sample (an object with ``ok(x)``, ``first(X)``: validity.StateScreen),
        or None."""
        return None

    def mirror_stations(self, c) -> np.ndarray:
        """Span stations the mirror operator must sample besides its even ones (its coordinates' own support)."""
        return np.zeros(0)

    def node_stations(self, c) -> np.ndarray | None:
        """The span stations of its nodes (reported positions, drawn stations), or None."""
        return None

    def dof_elements(self, c) -> np.ndarray | None:
        """The element (0, 1, ...) of each of its dofs (``dofs``' order) where its coordinates are an element's
        own (an exact beam's strains), or None: which generalized-force rows are one piece of the model
        (model/template_jacobian.py)."""
        return None

    # ---------------------------------------------------------------- symbols (points.py)
    @abstractmethod
    def point(self, pm, name: str, s: float, delta: np.ndarray) -> Point:
        """The material point at span s, offset delta (component frame, straight reference section axes)."""

    @abstractmethod
    def section_point(self, pm, name: str, s: float, delta: np.ndarray):
        """The body-axis position expression of that point without linearization (what a recording draws)."""

    @abstractmethod
    def carrier_pose(self, pm, name: str, s: float, d: np.ndarray, frame: np.ndarray):
        """(Lambda_0, p_0): the frame (a child's component axes ``frame`` -> body axes) and position of a point at
        offset d (this component's frame) from its elastic axis at station s: the root of a child component whose
        kinematics are implicit."""

    @abstractmethod
    def carrier_state(self, pm, name: str, s: float, d: np.ndarray, frame: np.ndarray, qdd, states: dict):
        """carrier_pose with its rates (strain_beam.SectionState, body axes)."""

    @abstractmethod
    def take_resultant(self, pm, name: str, s: float, d: np.ndarray, F, M, p0, pending: dict, Q):
        """A child's root resultant (F, M about its root p0) acting at station s, offset d of this component: added
        to Q (returned) or to ``pending`` (this part's own recursion still to come)."""

    def section_state(self, pm, name: str, s: float, qdd, states: dict):
        """The section state at station s in body axes (implicit parts: what fills their placeholders)."""
        raise NotImplementedError(f"{self.key}: no implicit points")

    def own_forces(self, pm, name: str, rows: list, Q):
        """The generalized forces of the loads ``rows`` (s, delta, f, m, r; body axes) on its implicit points, added
        to Q (returned) with its root position."""
        raise NotImplementedError(f"{self.key}: no implicit points")

    def body_nodes(self, pm, name: str) -> list:
        """The body-axis positions of its nodes (expressions), root to tip."""
        return []

    def kinetic_energy(self, pm, name: str, V, w):
        """The kinetic energy of its mass points (parts whose kinematics are not linear; the others' mass is in
        the model's closed-form integrals)."""
        return 0

    def mass_kinematics(self, pm, name: str) -> list:
        """(m, J, r, rotation, elastic velocity, elastic angular velocity, key) of each mass point that
        ``kinetic_energy`` sums (J the rotary inertia in the section's undeformed body axes; the rest body-axis
        expressions, the velocities linear in qd; key the point's (component, s, *delta)): what the mass matrix
        is assembled from (model/mass_matrix.py); none for the parts whose mass is in the model's closed-form
        integrals."""
        return []

    def inertia(self, pm, name: str, owner: int, V, w, Vdot, wdot, g_b, loads) -> None:
        """Gravity and the d'Alembert loads of its mass points into ``loads`` (the same parts)."""

    @abstractmethod
    def tip_motion(self, pm, cs, qc):
        """(tip deflection along the unloaded up direction, tip twist nose up) as expressions: the outputs."""
