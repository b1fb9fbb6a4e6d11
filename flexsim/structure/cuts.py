"""Cut points of the exact beams' recursions: intermediate quantities held as symbols of their own, so that
every relation of the model is local (issue 23: jacobians whose size grows linearly with the elements).

An exact beam's node states (strain_beam.py eq. 2: frame, position, velocities and accelerations of node k+1 from
node k and element k's coordinates), its chain's node frames and positions (eq. 1) and the resultants (F, M) of
the tip-to-root recursion of its generalized forces (eq. 3) each depend on every element inboard (or every load
outboard) of them, and the body's equations sum every load on the beams: written out, a residual row depends on the whole beam and its jacobian has n^2 entries of
O(n) expressions each. Held here as symbols z with their local definitions z = d(x, z) (each definition reads
only the model's symbols and the cuts made before it), the residual is r = B(x, z) and both B and d have jacobians
with O(n) nonzeros; the model's own expressions are B(x, z(x)), z eliminated in order (``ca.substitute_inplace``:
the same operations as the recursion written out, so the same numbers), and the jacobian of r follows by the
implicit-function chain rule dr/dx = B_x + B_z (I - d_z)^-1 d_x (model/block_jacobian.py), d_z strictly lower
triangular in the order the cuts are made (chain and node states first, from the root; then the loads on the
beams' points, which read the node states; then the resultants, from the tip, which read the loads).
"""

from __future__ import annotations

import casadi as ca

GROUPS = ("chain", "state", "load", "force")  # the order of elimination (see the module docstring)


class Cuts:
    """The cut symbols and their definitions, by group, in the order they were made."""

    def __init__(self):
        self._sym: dict[str, list] = {g: [] for g in GROUPS}
        self._def: dict[str, list] = {g: [] for g in GROUPS}
        self._unit: dict[str, list] = {g: [] for g in GROUPS}
        self._unit_ids: dict = {}

    def __call__(self, expr, group: str, unit=None):
        """``expr`` with each of its non-constant entries replaced by a new cut symbol of ``group``; ``unit`` (any
        hashable key, e.g. a point's section) says which cuts are made by one piece of the model (a strip's
        loads), whose definitions block_jacobian.py differentiates as one (``units``)."""
        expr = ca.SX(expr)
        nz = expr.nonzeros()
        out = []
        for e in nz:
            if e.is_constant():
                out.append(e)
                continue
            s = ca.SX.sym(f"z_{group}{len(self._sym[group])}")
            self._sym[group].append(s)
            self._def[group].append(e)
            self._unit[group].append(self._unit_ids.setdefault(unit, len(self._unit_ids)) if unit is not None else -1)
            out.append(s)
        return ca.SX(expr.sparsity(), ca.vertcat(*out)) if out else expr

    @property
    def n(self) -> int:
        return sum(len(v) for v in self._sym.values())

    def ordered(self) -> tuple:
        """(z, d, sizes): every cut symbol and its definition (column vectors), in the order of elimination, and
        how many there are of each group (GROUPS' order)."""
        syms = [s for g in GROUPS for s in self._sym[g]]
        defs = [d for g in GROUPS for d in self._def[g]]
        sizes = tuple(len(self._sym[g]) for g in GROUPS)
        return (ca.vertcat(*syms), ca.vertcat(*defs), sizes) if syms else (ca.SX(0, 1), ca.SX(0, 1), sizes)

    def units(self) -> tuple[int, ...]:
        """Each cut's unit (in ``ordered``'s order): the index of its ``unit`` key in the order the keys first came,
        -1 for a cut made without one."""
        return tuple(u for g in GROUPS for u in self._unit[g])
