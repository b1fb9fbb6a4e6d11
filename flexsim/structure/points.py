"""The point map: symbolic kinematics of the aircraft's material points, one interface for every structure part.

A point at span s of a component, offset delta (component frame, undeformed section axes) from its elastic
axis, is at r(q) in body axes, moves with r' = V + omega x r + B(q) qd and its section turns with the angular
velocity omega + R(q) qd; a vector fixed in the section turns into ``rotate(v)`` (part.py Point). Each component's
structure part (registry.py) gives its points: with linear kinematics (the modal beam) r = a + B q with constant
shapes B, R and rotate(v) = v + (R q) x v (small rotations; Meirovitch & Tuzcu 2004); an exact beam's are the exact
constant-strain chain (strain_beam.py), B = dr/dq and R = d omega_el / d qd its jacobians, rotate(v) = Lambda_b v.
The model builder (build.py) and its parts take every point of mass, aerodynamics, thrust and output from here.

Cost: every point of an exact beam depends on the whole chain of elements between it and the root. Its
position, section frame, velocity, angular velocity and accelerations are therefore first symbols
(placeholders, held here), so that time derivatives of the model's expressions (``dt``) stay local, and ``finish``
gives them all at once from one recursion along each chain (the part's ``section_state``: strain_beam.py eq. 2,
the node states shared by every point); the generalized forces of all loads on such points are one recursion from
the tip per beam (``generalized_forces``: the part's ``own_forces``, eq. 3), children before their parents. Generic
forward and reverse sweeps of automatic differentiation through the chain gave the same numbers with residual
graphs 20 times larger.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from .aircraft import AircraftStructure
from .part import dm, skew_sx
from .registry import part_of
from .strain_beam import SectionState


class PointMap:
    """Points of the aircraft's components as functions of the global elastic coordinates q (and rates qd)."""

    KINDS = ("r", "rot", "vel", "ang", "acc", "angacc")  # the placeholders of an implicit point
    _RATE = {"r": "vel", "vel": "acc", "ang": "angacc"}  # placeholder -> the placeholder of its time derivative

    def __init__(self, st: AircraftStructure, q, qd, cuts=None):
        self.st, self.q, self.qd = st, q, qd
        self.cuts = cuts  # structure/cuts.py Cuts: the exact beams' recursions held at their nodes (or None)
        self.cache: dict = {}  # the structure parts' own expressions, built once per map (an exact beam's chain)
        # placeholders: kind -> key -> symbol; a point's key (component, s, delta), a section's (component, s)
        self._held: dict[str, dict[tuple, object]] = {k: {} for k in self.KINDS}
        self._of_symbol: dict[str, tuple[str, tuple]] = {}  # a placeholder's element name -> (kind, key)

    def part(self, name: str):
        return part_of(self.st.component(name).component)

    def at(self, name: str, s: float, delta=(0.0, 0.0, 0.0)):
        """The material point (part.py Point) at span s, offset delta of component ``name``."""
        return self.part(name).point(self, name, s, np.asarray(delta, float))

    def section_point(self, name: str, s: float, delta=(0.0, 0.0, 0.0)):
        """The body-axis position of that point, without linearization (straight reference section axes)."""
        return self.part(name).section_point(self, name, s, delta)

    def body_nodes(self, name: str) -> list:
        """The nodes' positions in body axes of a component whose part has nodes (an exact beam's elements)."""
        return self.part(name).body_nodes(self, name)

    # ---------------------------------------------------------------- the root of a component
    def anchor(self, name: str):
        """(parent, parent_s, offset of the root from the parent's elastic axis in its section axes) or None."""
        cs = self.st.component(name)
        c = cs.component
        if c.parent is None:
            return None
        pcs = self.st.component(c.parent)
        d = (cs.root - (pcs.root + pcs.frame[:, 0] * c.parent_s)) @ pcs.frame
        return c.parent, float(c.parent_s), d

    def root_pose(self, name: str):
        """(Lambda_0, p_0): the root frame (component axes -> body axes) and position of a component: fixed on the
        body, or riding on its parent's section (the parent's part: carrier_pose)."""
        cs = self.st.component(name)
        anchor = self.anchor(name)
        if anchor is None:
            return dm(cs.frame), dm(cs.root)
        parent, s_p, d = anchor
        return self.part(parent).carrier_pose(self, parent, s_p, d, cs.frame)

    def root_state(self, name: str, qdd, states: dict):
        """The root's SectionState (body axes) with its rates (see root_pose)."""
        cs = self.st.component(name)
        anchor = self.anchor(name)
        z = ca.SX.zeros(3)
        if anchor is None:
            return SectionState(dm(cs.frame), dm(cs.root), z, z, z, z)
        parent, s_p, d = anchor
        return self.part(parent).carrier_state(self, parent, s_p, d, cs.frame, qdd, states)

    # ---------------------------------------------------------------- placeholders (see the docstring)
    def placeholder(self, kind: str, key: tuple):
        table = self._held[kind]
        if key not in table:
            sym = ca.SX.sym(f"ph_{kind}{len(table)}", 3, 3) if kind == "rot" else ca.SX.sym(f"ph_{kind}{len(table)}", 3)
            table[key] = sym
            for e in ca.symvar(sym):
                self._of_symbol[e.name()] = (kind, key)
        return table[key]

    def velocity_of(self, pt):
        return self.placeholder("vel", pt.key)

    def angular_velocity_of(self, pt):
        return self.placeholder("ang", pt.key[0:2])

    def acceleration_of(self, pt):
        """d/dt of the elastic velocity of an implicit point (body-axis components)."""
        return self.placeholder("acc", pt.key)

    def angular_acceleration_of(self, pt):
        return self.placeholder("angacc", pt.key[0:2])

    def dt(self, expr, x, xdot):
        """The time derivative of an expression of the state and of implicit points' placeholders: jtimes in x
        along xdot plus the placeholders' own rates (placeholders too; a frame's: [omega_el x] Lambda_b)."""
        out = ca.jtimes(expr, x, xdot)
        found = {self._of_symbol[e.name()] for e in ca.symvar(expr) if e.name() in self._of_symbol}
        held, rates = [], []
        for kind, key in sorted(found):
            sym = self._held[kind][key]
            if kind == "rot":
                held.append(ca.reshape(sym, 9, 1))
                rates.append(ca.reshape(ca.mtimes(skew_sx(self.placeholder("ang", key)), sym), 9, 1))
            elif kind in self._RATE:
                held.append(sym)
                rates.append(self.placeholder(self._RATE[kind], key))
            else:
                raise ValueError(f"no rate of the placeholder {kind} (second derivatives of accelerations)")
        if held:
            out += ca.jtimes(expr, ca.vertcat(*held), ca.vertcat(*rates))
        return out

    def generalized_forces(self, loads) -> object:
        """Q (n_q,) of forces and moments (body axes) on implicit points: ``loads`` of (point, f or None, m or
        None), by each part's own recursion (an exact beam: strain_beam.py eq. 3), children before their
        parents: a child's resultant at its root acts on its parent (the parent's part: take_resultant)."""
        Q = ca.SX.zeros(self.st.n_q)
        items: dict[str, list] = {}  # component -> (s, delta, f, m, r) in body axes
        for pt, f, m in loads:
            items.setdefault(pt.key[0], []).append((pt.key[1], np.array(pt.key[2:]), f, m, pt.r))

        def depth(name):
            a = self.anchor(name)
            return 0 if a is None else 1 + depth(a[0])

        while items:  # the deepest first (a parent gets its children's resultants before its own turn)
            name = max(items, key=depth)
            rows = items.pop(name)
            Q, p0 = self.part(name).own_forces(self, name, rows, Q)
            anchor = self.anchor(name)
            if anchor is None:
                continue
            F, M = ca.SX.zeros(3), ca.SX.zeros(3)  # the resultant about the root
            for _, _, f, m, r in rows:
                if f is not None:
                    F, M = F + f, M + ca.cross(r - p0, f)
                if m is not None:
                    M = M + m
            parent, s_p, d = anchor
            Q = self.part(parent).take_resultant(self, parent, s_p, d, F, M, p0, items, Q)
        return Q

    def finish(self, qdd):
        """(placeholders, expressions): every implicit point's position, section frame, elastic velocity,
        angular velocity and their rates (body axes), from one recursion along each chain (qdd: the rates of
        qd)."""
        keys = {(kind, key) for kind, table in self._held.items() for key in table}
        if not keys:
            return ca.SX(0, 1), ca.SX(0, 1)
        states: dict = {}
        syms, vals = [], []
        for kind, table in self._held.items():
            for key, sym in table.items():
                name, s = key[0], key[1]
                C = dm(self.st.component(name).frame)
                S = self.part(name).section_state(self, name, s, qdd, states)  # body axes
                if kind == "rot":
                    val = ca.reshape(ca.mtimes(S.Lam, C.T), 9, 1)
                    sym = ca.reshape(sym, 9, 1)
                elif kind in ("ang", "angacc"):
                    val = S.om if kind == "ang" else S.omd
                else:
                    delta = np.array(key[2:])
                    d = ca.mtimes(S.Lam, dm(delta)) if np.any(delta) else ca.SX.zeros(3)
                    if kind == "r":
                        val = S.p + d
                    elif kind == "vel":
                        val = S.pd + ca.cross(S.om, d)
                    else:
                        val = S.pdd + ca.cross(S.omd, d) + ca.cross(S.om, ca.cross(S.om, d))
                syms.append(sym)
                vals.append(val)
        return ca.vertcat(*syms), ca.densify(ca.vertcat(*vals))
