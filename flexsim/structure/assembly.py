"""Component structure: each component built by its structure part (registry.py: the modal beam, modal_beam.py;
the exact beam, exact_beam.py), with its frame, coordinates, mass points, stiffness and damping.

Mass is represented by *mass points* (Gauss points of the distributed mass at the section CG, or an exact beam's
element nodes, plus lumped masses), each with mass, undeformed position, displacement shape S, rotation shape
Phi_r (linearized at q = 0) and rotary inertia: the kinetic-energy integrals of FORMULATION.md are sums over
them. Damping D = (2 zeta / omega_1) K (Tuzcu 2008 sec. 4).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from ..spec.types import AircraftSpec, Component
from .part import ComponentShapes, MassPoints
from .registry import part_of
from .sections import component_frame, interpolate_stations  # noqa: F401 - aero/panels/lattice.py imports both here


def undeformed_points(c: Component, s, delta) -> np.ndarray:
    """Positions (P, 3, component frame, from the root) of the points at span s (P,) and offsets delta (P, 3)
    from the elastic axis at q = 0: s e_1 + delta, or on a curved exact beam p_0(s) + Lambda_0(s) delta
    (its structure part's)."""
    s = np.atleast_1d(np.asarray(s, float))
    delta = np.broadcast_to(np.asarray(delta, float), (s.size, 3))
    return part_of(c).undeformed_points(c, s, delta)


def section_frames(c: Component, s) -> np.ndarray | None:
    """The unloaded section frames (P, 3, 3) at span s where they are not the component frame (a curved exact
    beam), None for a straight one."""
    return part_of(c).section_frames(c, s)


def dof_names(c: Component) -> list[str]:
    return [d.name for d in part_of(c).dofs(c)]


def component_shapes(c: Component, s: np.ndarray) -> ComponentShapes:
    """Phi_t and Phi_r of component c at span points s (its structure part's, linearized at q = 0)."""
    s = np.atleast_1d(np.asarray(s, dtype=float))
    return part_of(c).shapes(c, s)


@dataclass(frozen=True)
class ComponentStructure:
    component: Component
    frame: np.ndarray  # (3, 3) columns e1, e2, e3 in body axes
    up_sign: float  # upper-surface normal = up_sign * e3
    root: np.ndarray  # (3,) body axes
    dofs: list[str]
    mass_points: MassPoints
    K: np.ndarray
    D: np.ndarray
    M: np.ndarray  # clamped elastic mass matrix
    omega1: float  # lowest clamped natural frequency, rad/s (inf without mass coupling)
    motions: tuple[str, ...] = ()  # what each coordinate moves (structure/part.py MOTIONS)
    lumped: tuple[int, ...] = ()  # the spec.masses entries on it: its last mass points, in this order
    numbers: object = field(default=None, compare=False, repr=False)  # what its structure part computes of it once
    # per build (StructurePart.numbers: an exact beam's elements)

    @property
    def n(self) -> int:
        return len(self.dofs)

    @property
    def part(self):
        """Its structure part (structure/registry.py)."""
        return part_of(self.component)


def lumped_on(c: Component, spec: AircraftSpec) -> tuple[int, ...]:
    """The indices in spec.masses of the lumped masses on component c."""
    return tuple(k for k, lm in enumerate(spec.masses) if lm.component == c.name)


def _lumped_masses(c: Component, frame: np.ndarray, spec: AircraftSpec) -> MassPoints | None:
    items = [spec.masses[k] for k in lumped_on(c, spec)]
    if not items:
        return None
    s = np.array([lm.s for lm in items])
    delta = np.array([frame.T @ lm.offset for lm in items])
    sh = component_shapes(c, s)
    rho0 = delta.copy()
    rho0[:, 0] += s
    J = np.array([frame.T @ lm.inertia @ frame for lm in items])
    return MassPoints(np.array([lm.mass for lm in items]), rho0, sh.point(delta), sh.phi_r, J)


def concat_mass_points(parts: list[MassPoints]) -> MassPoints:
    return MassPoints(*(np.concatenate([getattr(p, f) for p in parts]) for f in MassPoints.__dataclass_fields__))


def mass_matrix(mp: MassPoints) -> np.ndarray:
    """Clamped elastic mass matrix sum m S^T S + R^T J R."""
    M = np.einsum("p,pin,pim->nm", mp.m, mp.S, mp.S) + np.einsum("pin,pij,pjm->nm", mp.R, mp.J, mp.R)
    return 0.5 * (M + M.T)


def damping_matrix(c: Component, K: np.ndarray, M: np.ndarray, omega1: float) -> np.ndarray:
    """Structural damping of component c. ``damping = "stiffness"``: D = (2 zeta / omega_1) K (Tuzcu 2008 sec. 4),
    which gives a clamped mode of frequency omega the damping ratio zeta omega / omega_1 (an exact beam's element
    modes, far above omega_1, become overdamped). ``damping = "modal"``: D = M Phi diag(2 zeta omega_i) Phi^T M
    with the clamped modes Phi (Phi^T M Phi = I, K Phi = M Phi diag(omega_i^2)), every clamped mode damped by
    zeta (Craig & Kurdila, *Fundamentals of Structural Dynamics*, 2006, sec. 10.3)."""
    zeta = c.damping_ratio
    if zeta <= 0 or not K.size:
        return np.zeros_like(K)
    if c.damping == "modal":
        w2, phi = sla.eigh(K, M)
        omega = np.sqrt(np.maximum(w2, 0.0))
        MP = M @ phi
        D = MP @ np.diag(2.0 * zeta * omega) @ MP.T
        return 0.5 * (D + D.T)
    return (2.0 * zeta / omega1) * K if omega1 > 0 else np.zeros_like(K)


def build_component(c: Component, spec: AircraftSpec, n_quad: int = 64) -> ComponentStructure:
    """The structure of component c by its structure part: coordinates, mass points (distributed and lumped),
    stiffness, damping (damping_matrix) and the clamped frequencies."""
    part = part_of(c)
    frame, up_sign = component_frame(c)
    parts = [part.distributed_mass(c, n_quad)]
    lumped = _lumped_masses(c, frame, spec)
    if lumped is not None:
        parts.append(lumped)
    mp = concat_mass_points(parts)
    K = part.stiffness(c, n_quad)
    M = mass_matrix(mp)
    w2 = sla.eigh(K, M, eigvals_only=True) if K.size else np.array([np.inf])  # a rigid lifting surface: no DOF
    omega1 = float(np.sqrt(max(w2[0], 0.0)))
    D = damping_matrix(c, K, M, omega1)
    dofs = part.dofs(c)
    return ComponentStructure(c, frame, up_sign, np.asarray(c.root, float), [d.name for d in dofs], mp, K, D, M,
                              omega1, tuple(d.motion for d in dofs), lumped_on(c, spec), part.numbers(c))


def clamped_frequencies(cs: ComponentStructure) -> np.ndarray:
    """Natural frequencies (rad/s) of the component clamped at its root, in vacuum."""
    return np.sqrt(np.maximum(sla.eigh(cs.K, cs.M, eigvals_only=True), 0.0))
