"""Point masses and engines whose place is a model parameter: one model for a study over their stations.

A study that moves engines, lumped masses or the rigid body's centre of mass (Mardanpour et al. 2013 Fig. 17: the
engine stations, with the centre mass moved to keep the c.g.) changes only where those points are. On components
with linear kinematics (modal beams: r = a + B q with the shapes B, R numbers at the point's station) and on the
rigid body such a point enters the model only through its undeformed position a and its shapes B, R there:

- its kinetic energy, 1/2 m |V + omega x (a + B q) + B qd|^2 + 1/2 (omega + R qd)^T J (omega + R qd) (the terms
  that the closed-form integrals of build.kinetic_energy hold for the fixed points, written for one point);
- its weight's moment and generalized forces (first moment m (a + B q), m B^T g_b);
- an engine's thrust point: the thrust along the axis turned by the section (v + (R q) x v) at a + B q, its
  generalized forces B^T f and R^T m (parts/propulsion.py).

Nothing else depends on the place: the Galerkin shapes (structure/shapes.py) and the stiffness do not depend on
the masses, so the modal basis is the same at every place. The structural damping does (through the clamped
frequencies, structure/assembly.py damping_matrix): a component with damping refuses a placement, as does one
whose kinematics are not linear (an exact beam: its points are its own recursion's).

``Placement`` names the items (typed, hashable: a key of the run context's models); their a, B, R are entries of the
model's parameter vector p after the aerodynamic parts' own (``values`` gives them for an aircraft,
build.Model.parameters appends them, ``expand`` gives the expressions the model is built with).
``placement_between`` finds, for the aircraft of a study's points, the placement in which alone they differ;
``placement_families`` the families of points that differ among themselves only so (a study that also moves a wing
root: each wing position's points share one model).
"""

from __future__ import annotations

import hashlib
import pickle
from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from ..spec.types import AircraftSpec
from ..structure.aircraft import AircraftStructure, MassSet, mass_set
from ..structure.part import Point
from ..structure.registry import part_of


@dataclass(frozen=True)
class PlacedMass:
    """A mass point whose place is a parameter: mass, rotary inertia (body axes, about the point), the component
    carrying it (-1: the rigid body) and its undeformed position a (3,) and shapes B, R (3, n_q) as expressions of
    the model's parameters."""

    m: float
    J: np.ndarray
    owner: int
    a: ca.SX
    B: ca.SX
    R: ca.SX


@dataclass(frozen=True)
class Placed:
    """The expressions of a placement in one model: its mass points and its engines' thrust points (by index in
    spec.engines)."""

    masses: tuple[PlacedMass, ...] = ()
    engine_points: tuple[tuple[int, Point], ...] = ()

    def engine_point(self, index: int) -> Point | None:
        return dict(self.engine_points).get(index)


@dataclass(frozen=True)
class Placement:
    """Which points of an aircraft have their place as model parameters (module docstring): lumped masses (indices
    in spec.masses; an engine's mass is one), engines' thrust points (indices in spec.engines) and the rigid body's
    centre of mass."""

    masses: tuple[int, ...] = ()
    engines: tuple[int, ...] = ()
    rigid: bool = False

    def __bool__(self) -> bool:
        return bool(self.masses or self.engines or self.rigid)

    # ---------------------------------------------------------------- numbers
    def placeable(self, spec: AircraftSpec) -> bool:
        """Its items exist in ``spec`` and can be placed by parameters (module docstring)."""
        if (self.rigid and spec.rigid is None) or any(k >= len(spec.masses) for k in self.masses) \
                or any(k >= len(spec.engines) for k in self.engines):
            return False
        carriers = [spec.masses[k].component for k in self.masses] + [spec.engines[k].component for k in self.engines]
        if any(spec.engines[k].component is None for k in self.engines):
            return False  # an engine on the body: its thrust point is a number of the propulsion part's
        for name in carriers:
            if name is None:
                continue
            c = spec.component(name)
            if c.damping_ratio > 0:
                return False
            while c is not None:
                if not part_of(c).linear_kinematics:
                    return False
                c = spec.component(c.parent) if c.parent is not None else None
        return True

    def neutral(self, spec: AircraftSpec) -> AircraftSpec:
        """``spec`` with its placed items at s = 0 and zero offset (the rigid body's centre of mass at the origin):
        the aircraft a placed model is built from, the same for every point of a study (``key``)."""
        masses = tuple(replace(lm, s=0.0, offset=np.zeros(3)) if k in self.masses else lm
                       for k, lm in enumerate(spec.masses))
        engines = tuple(replace(e, s=0.0, offset=np.zeros(3)) if k in self.engines else e
                        for k, e in enumerate(spec.engines))
        rigid = replace(spec.rigid, cg=np.zeros(3)) if self.rigid else spec.rigid
        return replace(spec, masses=masses, engines=engines, rigid=rigid, overrides=())

    def key(self, spec: AircraftSpec) -> str:
        """A digest of ``spec`` less its placed items' places: equal for aircraft that differ only there."""
        return hashlib.sha256(pickle.dumps(self.neutral(spec), protocol=4)).hexdigest()

    def _items(self, st: AircraftStructure) -> list[tuple[str, int, np.ndarray]]:
        """(kind, index, columns of q its shapes can reach) in parameter order: the rigid body, masses, engines."""
        out = [("rigid", -1, np.zeros(0, int))] if self.rigid else []
        for kind, indices, items in (("mass", self.masses, st.spec.masses), ("engine", self.engines, st.spec.engines)):
            for k in indices:
                out.append((kind, k, _columns(st, items[k].component)))
        return out

    def size(self, st: AircraftStructure) -> int:
        """The number of its parameters: a (3) and B, R (3 x the columns its shapes can reach) per item."""
        return sum(3 + 6 * cols.size for _, _, cols in self._items(st))

    def values(self, st: AircraftStructure) -> np.ndarray:
        """Its parameters for the aircraft of ``st``: each item's a, B, R as the model built for that aircraft has
        them as numbers (the mass set's rows, the point map's engine points)."""
        ms = mass_set(st)
        out = []
        for kind, k, cols in self._items(st):
            if kind == "engine":
                e = st.spec.engines[k]
                bp = st.points(e.component, [e.s], (st.component(e.component).frame.T @ e.offset)[None])
                a, B, R = bp.a[0], bp.B[0], bp.R[0]
            else:
                i = _row(ms, kind, k)
                a, B, R = ms.a[i], ms.B[i], ms.R[i]
            out += [a, B[:, cols].ravel(), R[:, cols].ravel()]
        return np.concatenate(out) if out else np.zeros(0)

    def fixed(self, ms: MassSet) -> MassSet:
        """The mass set without its placed points."""
        keep = np.ones(ms.m.size, bool)
        keep[np.isin(ms.lumped, self.masses) & (ms.lumped >= 0)] = False
        if self.rigid:
            keep[ms.rigid] = False
        return MassSet(*(getattr(ms, f)[keep] for f in MassSet.__dataclass_fields__))

    # ---------------------------------------------------------------- symbols
    def expand(self, st: AircraftStructure, theta, q) -> Placed:
        """The expressions of its items in a model of ``st``'s aircraft: ``theta`` the symbols of its parameters
        (in p), ``q`` the elastic coordinates (engines' thrust points r = a + B q, rotation R q)."""
        ms, n, at = mass_set(st), st.n_q, 0
        masses, engines = [], []
        for kind, k, cols in self._items(st):
            a = theta[at:at + 3]
            B, R = ca.SX(3, n), ca.SX(3, n)
            if cols.size:
                B[:, cols.tolist()] = ca.reshape(theta[at + 3:at + 3 + 3 * cols.size], cols.size, 3).T
                R[:, cols.tolist()] = ca.reshape(theta[at + 3 + 3 * cols.size:at + 3 + 6 * cols.size], cols.size, 3).T
            at += 3 + 6 * cols.size
            if kind == "engine":
                r = a + ca.mtimes(B, q) if n else a
                engines.append((k, Point(r, a, ca.mtimes(R, q) if n else ca.SX.zeros(3), B, R)))
            else:
                i = _row(ms, kind, k)
                masses.append(PlacedMass(float(ms.m[i]), ms.J[i], int(ms.owner[i]), a, B, R))
        return Placed(tuple(masses), tuple(engines))


def _columns(st: AircraftStructure, component: str | None) -> np.ndarray:
    """The columns of q a point on ``component`` moves with: its own and its ancestors' (none on the body)."""
    cols = []
    while component is not None:
        s = st.cols(component)
        cols += list(range(s.start, s.stop))
        component = st.component(component).component.parent
    return np.array(sorted(cols), int)


def _row(ms: MassSet, kind: str, k: int) -> int:
    rows = np.flatnonzero(ms.rigid) if kind == "rigid" else np.flatnonzero(ms.lumped == k)
    return int(rows[0])


def _moved(x, y) -> bool:
    return x.s != y.s or not np.array_equal(x.offset, y.offset)


def placement_between(specs) -> Placement | None:
    """The placement in which alone the aircraft ``specs`` (two or more) differ: the lumped masses, engines and
    rigid-body centre of mass whose places differ between them; None if they differ elsewhere too, or not at all,
    or if a moved item cannot be placed by parameters (Placement.placeable)."""
    specs = list(specs)
    if len(specs) < 2 or any(s is None for s in specs):
        return None
    first = specs[0]
    shape = (len(first.masses), len(first.engines), first.rigid is None)
    if any((len(s.masses), len(s.engines), s.rigid is None) != shape for s in specs):
        return None
    masses = tuple(k for k in range(shape[0]) if any(_moved(s.masses[k], first.masses[k]) for s in specs))
    engines = tuple(k for k in range(shape[1]) if any(_moved(s.engines[k], first.engines[k]) for s in specs))
    rigid = first.rigid is not None and any(not np.array_equal(s.rigid.cg, first.rigid.cg) for s in specs)
    placement = Placement(masses, engines, rigid)
    if not placement or not placement.placeable(first):
        return None
    key = placement.key(first)
    return placement if all(placement.key(s) == key for s in specs[1:]) else None


def _every_place(spec: AircraftSpec) -> Placement:
    """Every lumped mass, engine and the rigid body's centre of mass of ``spec`` (a key that ignores all places)."""
    return Placement(tuple(range(len(spec.masses))), tuple(range(len(spec.engines))), spec.rigid is not None)


def placement_families(specs) -> list[Placement | None]:
    """For each of the aircraft ``specs`` (a study's points), the placement under which its model is that of a
    family of two or more of them that differ only there (placement_between of the family), or None where its
    model is its own (it differs from every other point elsewhere too, or its family cannot be placed). A study
    whose points all differ only in places is one family (placement_between of them all)."""
    specs = list(specs)
    out: list[Placement | None] = [None] * len(specs)
    if len(specs) < 2 or any(s is None for s in specs):
        return out
    families: dict[str, list[int]] = {}
    for i, s in enumerate(specs):
        families.setdefault(_every_place(s).key(s), []).append(i)
    for members in families.values():
        if len(members) >= 2:
            placement = placement_between([specs[i] for i in members])
            for i in members:
                out[i] = placement
    return out
