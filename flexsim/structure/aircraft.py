"""The structure of a whole aircraft: components in one global elastic coordinate vector.

q = [q_c1, q_c2, ...] in file order. A component attached to a parent (``parent``, ``parent_s``)
rides on the parent's elastic motion at that station: a point at offset d (any direction) from the parent's
elastic-axis point there moves by the parent's S(parent_s, d) q_parent = (Phi_t + Phi_r x d) q_parent as well (linear kinematics,
consistent with the small-deformation shapes), and its sections rotate with the parent's
section rotation (e.g. the empennage on the aft fuselage, Meirovitch & Tuzcu 2004).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..spec.types import AircraftSpec
from .assembly import ComponentStructure, build_component


@dataclass(frozen=True)
class BodyPoints:
    """Points in body axes with shapes in global q: a (P, 3), B (P, 3, n_q), R (P, 3, n_q)."""

    a: np.ndarray
    B: np.ndarray
    R: np.ndarray


@dataclass
class AircraftStructure:
    spec: AircraftSpec
    components: list[ComponentStructure]
    offsets: dict[str, int]

    @property
    def n_q(self) -> int:
        return sum(c.n for c in self.components)

    def component(self, name: str) -> ComponentStructure:
        return self.components[list(self.offsets).index(name)]

    def part(self, name: str):
        """The structure part of component ``name`` (registry.py)."""
        return self.component(name).part

    @property
    def nonlinear(self) -> bool:
        """Some component's kinematics are nonlinear in q (its shapes change with the state: an exact beam)."""
        return any(not cs.part.linear_kinematics for cs in self.components)

    @property
    def curved(self) -> bool:
        """Some component's unloaded section axes are not its frame (a curved exact beam)."""
        return any(cs.part.curved(cs.component) for cs in self.components)

    def subtree(self, name: str) -> list[int]:
        """Indices of the component and of every component attached to it (directly or not)."""
        names = list(self.offsets)
        out = [names.index(name)]
        for i, cs in enumerate(self.components):
            p = cs.component.parent
            while p is not None:
                if p == name:
                    out.append(i)
                    break
                p = self.component(p).component.parent
        return sorted(out)

    def cols(self, name: str) -> slice:
        i = self.offsets[name]
        return slice(i, i + self.component(name).n)

    def points(self, name: str, s, delta) -> BodyPoints:
        """Body-axis positions and global shapes of points at span s (P,) and component-frame offsets
        delta (P, 3) from the elastic axis of component ``name``."""
        cs = self.component(name)
        c = cs.component
        s = np.atleast_1d(np.asarray(s, float))
        delta = np.broadcast_to(np.asarray(delta, float), (s.size, 3))
        C = cs.frame
        sh = cs.part.shapes(c, s, cs.numbers)
        local = cs.part.undeformed_points(c, s, delta, cs.numbers)  # s e_1 + delta, or on a curved exact beam
        a = cs.root + local @ C.T
        B = np.zeros((s.size, 3, self.n_q))
        R = np.zeros_like(B)
        B[:, :, self.cols(name)] = np.einsum("ij,pjn->pin", C, sh.point(delta))
        R[:, :, self.cols(name)] = np.einsum("ij,pjn->pin", C, sh.phi_r)
        if c.parent is not None:
            pcs = self.component(c.parent)
            anchor = pcs.root + pcs.frame[:, 0] * c.parent_s
            d_parent = (a - anchor) @ pcs.frame  # offsets in the parent's frame, along its span too (the child
            # swings with the parent's section rotation: a wing extension or a tail at the end of a boom)
            up = self.points(c.parent, np.full(s.size, c.parent_s), d_parent)
            B += up.B
            R += up.R
        return BodyPoints(a, B, R)


def build_aircraft_structure(spec: AircraftSpec, n_quad: int = 64) -> AircraftStructure:
    comps = [build_component(c, spec, n_quad) for c in spec.components]
    offsets, i = {}, 0
    for cs in comps:
        offsets[cs.component.name] = i
        i += cs.n
    return AircraftStructure(spec, comps, offsets)


@dataclass(frozen=True)
class MassSet:
    """All mass of the aircraft as points in body axes with global shapes."""

    m: np.ndarray  # (P,)
    a: np.ndarray  # (P, 3)
    B: np.ndarray  # (P, 3, n_q)
    R: np.ndarray  # (P, 3, n_q)
    J: np.ndarray  # (P, 3, 3) rotary inertia about the point, body axes
    owner: np.ndarray  # (P,) index of the component carrying the point, -1 for the rigid body
    lumped: np.ndarray  # (P,) the point's entry in spec.masses, -1 for distributed mass and the rigid body's own
    rigid: np.ndarray  # (P,) bool: the rigid body's own mass ([rigid])


def mass_set(st: AircraftStructure) -> MassSet:
    spec, n = st.spec, st.n_q
    m, a, B, R, J, owner, lumped, rigid = [], [], [], [], [], [], [], []
    body = [(spec.rigid.mass, spec.rigid.cg, spec.rigid.inertia, -1)] if spec.rigid is not None else []
    body += [(lm.mass, lm.offset, lm.inertia, k) for k, lm in enumerate(spec.masses) if lm.component is None]
    for mass, cg, inertia, k in body:
        m.append(np.array([mass]))
        a.append(np.asarray(cg, float)[None])
        B.append(np.zeros((1, 3, n)))
        R.append(np.zeros((1, 3, n)))
        J.append(np.asarray(inertia, float)[None])
        owner.append(np.array([-1]))
        lumped.append(np.array([k]))
        rigid.append(np.array([k < 0]))
    for ci, cs in enumerate(st.components):
        mp = cs.mass_points
        delta = mp.rho0.copy()
        delta[:, 0] = 0.0
        bp = st.points(cs.component.name, mp.rho0[:, 0], delta)
        m.append(mp.m)
        a.append(bp.a)
        B.append(bp.B)
        R.append(bp.R)
        frames = cs.part.section_frames(cs.component, mp.rho0[:, 0], cs.numbers)  # a curved exact beam's sections
        Jc = mp.J if frames is None else np.einsum("pij,pjk,plk->pil", frames, mp.J, frames)
        J.append(np.einsum("ij,pjk,lk->pil", cs.frame, Jc, cs.frame))
        owner.append(np.full(mp.m.size, ci))
        tags = np.full(mp.m.size, -1)
        if cs.lumped:
            tags[mp.m.size - len(cs.lumped):] = cs.lumped
        lumped.append(tags)
        rigid.append(np.zeros(mp.m.size, bool))
    return MassSet(*(np.concatenate(x) for x in (m, a, B, R, J, owner, lumped, rigid)))
