"""Gravity on the mass points whose kinematics are linear (the rigid body and the modal components): the weight
m g_b at the centre of mass, its moment about O from the first moment sum m r, and its generalized forces
(sum m B)^T g_b, in closed form of the mass-point integrals (g_b = C_bi [0, 0, g]), and the same terms of each
mass point whose place is a parameter (model/placement.py). The weight of the mass points of
structure parts with their own kinematics is in their inertia loads (structure/exact_beam.py ExactBeam.inertia)."""

from __future__ import annotations

import casadi as ca
import numpy as np

from .base import GRAVITY, Assembly, ForcePart, dm


class Gravity(ForcePart):
    @staticmethod
    def applies(spec) -> bool:
        return True

    def build(self, a: Assembly) -> None:
        gravity, ms, placed = a.loads[GRAVITY], a.mass, a.placed.masses
        gravity.F += (ms.m.sum() + sum(pt.m for pt in placed)) * a.g_b if placed else ms.m.sum() * a.g_b
        gravity.M += ca.cross(a.first_moment, a.g_b)
        if a.structure.n_q:
            gravity.add_Q(ca.mtimes(dm(np.einsum("p,pan->an", ms.m, ms.B)).T, a.g_b))
            for pt in placed:  # the mass points placed by parameters (model/placement.py)
                gravity.add_Q(pt.m * ca.mtimes(pt.B.T, a.g_b))
