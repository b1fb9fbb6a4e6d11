"""The geometrically exact beam (``beam = "exact"``) as a structure part: the constant-strain elements of
strain_beam.py (their coordinates the rotations they make, and their elongations where EA is given), whose section
frames and positions are the exact chain of eq. (1) there, nonlinear in q.

Its points are implicit (structure/part.py): position, section frame, velocity, angular velocity and accelerations
are placeholders of the point map (points.py), filled once from one recursion along the chain (strain_beam.py
eq. 2: the node states shared by every point), so that time derivatives of the model's expressions stay local; the
generalized forces of all loads on it are one recursion from the tip (eq. 3), and its root resultant reaches its
parent. Its root rides on the body, on a modal parent's section (its shapes) or on an exact parent's exact section.
Its kinetic energy is the sum over its mass points (lumped at the element nodes), its inertia in the equations of
motion their d'Alembert loads (Kane's form). A state is in its range while every element rotates by at most
MAX_ELEMENT_ROTATION (the series of eq. 1), the node spacing is each element's arc chord and no element is
compressed to a non-positive length."""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..spec.schema import MAX_ELEMENT_ROTATION
from .part import ComponentShapes, Dof, MassPoints, Point, RangeCheck, StructurePart, dm
from .sections import gauss_points, interpolate_stations
from .strain_beam import _AXIS, SectionState, StrainBeam, element_function

SPACING_TOLERANCE = 1e-9  # node spacing against the element's exact chord, relative to the element length


def rotation_message(name: str, element: int, angle: float, n_elements: int, estimate: bool = True) -> str:
    """What to say of element ``element`` (1-based) of exact beam ``name`` rotating by ``angle`` rad;
    ``estimate``: with the element count that would bring it within the bound (an equilibrium's: the rotation
    of an element is its length times its curvature, so n angle / bound at least)."""
    need = f" = {int(np.ceil(n_elements * angle / MAX_ELEMENT_ROTATION))} or more" if estimate else ""
    return (f"{name}: element {element} of {n_elements} rotates by {angle:.3g} rad, beyond the "
            f"{MAX_ELEMENT_ROTATION} rad the exact beam's kinematics hold: use more elements (n_elements{need})")


class RotationScreen:
    """The element-rotation bound of one exact beam over many samples of a time history (vectorized): ``first(X)``
    the first row beyond it and the message, ``ok(x)`` one state's quick test."""

    def __init__(self, name: str, beam: StrainBeam, cols: np.ndarray):
        self.name, self.beam, self.cols = name, beam, cols
        # ok()'s gather, made once: theta_k = theta0_k (or 0) + sign q of each motion's state columns, the numbers
        # element_rotations gives (the same sums), without its per-call index lookups
        n = beam.n_elements
        self._base = np.zeros((1, n, 3))
        if beam.curved:
            self._base += beam.theta0
        parts = [(axis, sign, np.asarray(cols)[beam._index(m, 0):beam._index(m, 0) + n])
                 for m in beam.motions if m in _AXIS for axis, sign in [_AXIS[m]]]
        # one scatter: the flat positions k 3 + axis of th, the state columns and signs feeding them
        self._pos = np.concatenate([3 * np.arange(n) + axis for axis, _, _ in parts]) if parts else np.zeros(0, int)
        self._idx = np.concatenate([idx for _, _, idx in parts]) if parts else np.zeros(0, int)
        self._sign = np.concatenate([np.full(n, sign) for _, sign, _ in parts]) if parts else np.zeros(0)

    def angles(self, X: np.ndarray) -> np.ndarray:
        """|theta_k| (P, n) of the samples X (P, n_x)."""
        with np.errstate(invalid="ignore"):
            return np.linalg.norm(self.beam.element_rotations(X[:, self.cols]), axis=-1)

    def ok(self, x: np.ndarray) -> bool:
        """Whether every element of state x is within the bound: angles(x[None, :]) in the same operations."""
        th = self._base.copy()
        th.reshape(-1)[self._pos] += self._sign * x[self._idx]
        with np.errstate(invalid="ignore"):
            return not (np.linalg.norm(th, axis=-1).max(initial=0.0) > MAX_ELEMENT_ROTATION)

    def first(self, X: np.ndarray):
        """(row, message) of the first sample of X (P, n_x) with an element beyond the bound, or None."""
        a = self.angles(X)
        rows = np.flatnonzero(a.max(axis=1, initial=0.0) > MAX_ELEMENT_ROTATION)
        if not rows.size:
            return None
        i = int(rows[0])
        k = int(np.nanargmax(a[i]))
        return i, rotation_message(self.name, k + 1, float(a[i, k]), self.beam.n_elements, False)


class ExactBeam(StructurePart):
    key = "exact"
    linear_kinematics = False

    # ---------------------------------------------------------------- numbers
    def dofs(self, c) -> list[Dof]:
        beam = StrainBeam.of(c)
        return [Dof(f"{m}{k + 1}", m) for m in beam.motions for k in range(beam.n_elements)]

    def dof_elements(self, c) -> np.ndarray:
        beam = StrainBeam.of(c)
        return np.tile(np.arange(beam.n_elements), len(beam.motions))  # dofs: motion by motion, element by element

    def numbers(self, c) -> StrainBeam:
        """Its elements (strain_beam.StrainBeam), made once per model build."""
        return StrainBeam.of(c)

    def shapes(self, c, s: np.ndarray, numbers: StrainBeam | None = None) -> ComponentShapes:
        """Linearized at the unloaded beam (strain_beam.py)."""
        beam = numbers if numbers is not None else StrainBeam.of(c)
        return ComponentShapes(*beam.shapes(s), beam.undeformed(s)[0] if beam.curved else None)

    def undeformed_points(self, c, s: np.ndarray, delta: np.ndarray, numbers: StrainBeam | None = None) -> np.ndarray:
        """s e_1 + delta, or on a curved beam p_0(s) + Lambda_0(s) delta (the offsets are read on the straight
        reference beam)."""
        beam = numbers if numbers is not None else StrainBeam.of(c)
        if beam.curved:
            Lam, p = beam.undeformed(s)
            return p + np.einsum("pij,pj->pi", Lam, delta)
        return np.column_stack([s, np.zeros((s.size, 2))]) + delta

    def section_frames(self, c, s, numbers: StrainBeam | None = None) -> np.ndarray | None:
        beam = numbers if numbers is not None else StrainBeam.of(c)
        return beam.undeformed(s)[0] if beam.curved else None

    def curved(self, c) -> bool:
        return any(s.curvature_flap or s.curvature_chord for s in c.stations)

    def stiffness(self, c, n_quad: int) -> np.ndarray:
        return StrainBeam.of(c).K()

    def distributed_mass(self, c, n_quad: int) -> MassPoints:
        """The distributed mass lumped at the element nodes: node k carries the mass of the half elements on either
        side, at their mass-weighted c.g. offset, with their rotary inertia about it (parallel axes); the nodes'
        frames are the chain's own, so the mass needs no further kinematics."""
        beam = StrainBeam.of(c)
        nodes = beam.s
        edges = np.concatenate([[0.0], 0.5 * (nodes[:-1] + nodes[1:]), [c.length]])
        xs = np.union1d(np.array([st.s for st in c.stations]), edges)
        sg, wg = gauss_points(xs, 3 * (xs.size - 1), n_min=3)
        p = interpolate_stations(c, sg)
        k = np.clip(np.searchsorted(edges, sg, side="right") - 1, 0, nodes.size - 1)
        m = np.bincount(k, p["m"] * wg, nodes.size)
        md = np.bincount(k, p["m"] * p["cg_offset"] * wg, nodes.size)
        It = np.bincount(k, p["I_theta"] * wg, nodes.size)
        d = np.divide(md, m, out=np.zeros_like(m), where=m > 0)
        i_cg = np.maximum(It - m * d**2, 0.0)
        delta = np.zeros((nodes.size, 3))
        delta[:, 1] = -d
        J = np.zeros((nodes.size, 3, 3))
        J[:, 0, 0] = i_cg
        J[:, 2, 2] = i_cg
        rho0 = delta.copy()
        rho0[:, 0] += nodes
        sh = self.shapes(c, np.atleast_1d(np.asarray(nodes, dtype=float)), beam)
        return MassPoints(m, rho0, sh.point(delta), sh.phi_r, J)

    def problems(self, c, q: np.ndarray, deflection_fraction: float) -> list[str]:
        return self.range_check(c).problems(q, deflection_fraction)

    def range_check(self, c) -> RangeCheck:
        beam = StrainBeam.of(c)
        return RangeCheck(lambda q, fraction: _beam_problems(c, beam, q))

    def screen(self, c, cols: np.ndarray):
        return RotationScreen(c.name, StrainBeam.of(c), cols) if c.n_dof else None

    def mirror_stations(self, c) -> np.ndarray:
        """Every element's midpoint: each element's own rotation must be seen (short root elements)."""
        edges = np.linspace(0.0, c.length, c.n_elements + 1)
        return 0.5 * (edges[:-1] + edges[1:])

    def node_stations(self, c) -> np.ndarray:
        return np.linspace(0.0, c.length, c.n_elements + 1)

    # ---------------------------------------------------------------- symbols: the chain of the point map
    @staticmethod
    def beam(pm, name: str) -> StrainBeam:
        """The elements of component ``name``, the model build's (ComponentStructure.numbers)."""
        return pm.st.component(name).numbers

    @staticmethod
    def local(pm) -> ca.Function:
        """strain_beam.element_function(), built once per map."""
        if ("element",) not in pm.cache:
            pm.cache[("element",)] = element_function()
        return pm.cache[("element",)]

    def chain(self, pm, name: str):
        key = ("chain", name)
        if key not in pm.cache:
            pm.cache[key] = self.beam(pm, name).chain(pm.q[pm.st.cols(name)], pm.cuts)
        return pm.cache[key]

    def section(self, pm, name: str, s: float):
        """(Lambda(s), p(s)) in its component frame (strain_beam.py eq. 1), as expressions (once per station and
        map: the points of one section at several offsets share it)."""
        key = ("section", name, float(s))
        if key not in pm.cache:
            pm.cache[key] = self.beam(pm, name).section(self.chain(pm, name), s)
        return pm.cache[key]

    def point(self, pm, name: str, s: float, delta: np.ndarray) -> Point:
        cs = pm.st.component(name)
        key = (name, float(s), *map(float, delta))
        a = cs.root + cs.frame @ self.undeformed_points(cs.component, np.atleast_1d(np.asarray([s], float)),
                                                         np.broadcast_to(delta[None], (1, 3)), cs.numbers)[0]
        return Point(pm.placeholder("r", key), a, pm.placeholder("rot", key[0:2]), owner=pm, key=key)

    def section_point(self, pm, name: str, s: float, delta: np.ndarray):
        """Its root's pose (on the body, or riding on its parent) times p(s) + Lambda(s) delta."""
        Lam0, p0 = pm.root_pose(name)
        Lam, p = self.section(pm, name, s)
        delta = np.asarray(delta, float)
        return p0 + ca.mtimes(Lam0, p + ca.mtimes(Lam, dm(delta)) if np.any(delta) else p)

    def body_nodes(self, pm, name: str) -> list:
        """The element nodes' positions in body axes (with the motion of the parent it rides on)."""
        Lam0, p0 = pm.root_pose(name)
        return [p0 + ca.mtimes(Lam0, p_k) for p_k in self.chain(pm, name)[1]]

    def carrier_pose(self, pm, name: str, s: float, d: np.ndarray, frame: np.ndarray):
        """Its exact section frame at s (material -> body) carrying the child."""
        pcs = pm.st.component(name)
        L0p, p0p = pm.root_pose(name)
        Lam, p = self.section(pm, name, s)
        Lb = ca.mtimes(L0p, Lam)  # the section, material -> body
        return ca.mtimes(Lb, dm(pcs.frame.T @ frame)), p0p + ca.mtimes(L0p, p) + ca.mtimes(Lb, dm(d))

    def carrier_state(self, pm, name: str, s: float, d: np.ndarray, frame: np.ndarray, qdd, states: dict):
        pcs = pm.st.component(name)
        S = self.section_state(pm, name, s, qdd, states)
        dd = ca.mtimes(S.Lam, dm(d))
        return SectionState(ca.mtimes(S.Lam, dm(pcs.frame.T @ frame)), S.p + dd, S.om, S.omd,
                            S.pd + ca.cross(S.om, dd),
                            S.pdd + ca.cross(S.omd, dd) + ca.cross(S.om, ca.cross(S.om, dd)))

    def section_state(self, pm, name: str, s: float, qdd, states: dict):
        """The section state at station s in body axes (cached in ``states``)."""
        key = (name, float(s))
        if key not in states:
            if name not in states:
                cols = pm.st.cols(name)
                states[name] = (self.beam(pm, name).states(self.local(pm), pm.q[cols], pm.qd[cols], qdd[cols], pm.cuts),
                                pm.root_state(name, qdd, states))
            local, root = states[name]
            states[key] = root.compose(self.beam(pm, name).state_at(self.local(pm), local, s))
        return states[key]

    def own_forces(self, pm, name: str, rows: list, Q):
        """The tip-to-root recursion of strain_beam.py eq. (3) for every load on it (in its root axes)."""
        Lam0, p0 = pm.root_pose(name)
        L0T = Lam0.T
        local = [(s, d, None if f is None else ca.mtimes(L0T, f), None if m is None else ca.mtimes(L0T, m))
                 for s, d, f, m, _ in rows]
        cols = pm.st.cols(name)
        Q[cols] = Q[cols] + self.beam(pm, name).generalized_forces(self.local(pm), self.chain(pm, name), local,
                                                                    pm.cuts)
        return Q, p0

    def take_resultant(self, pm, name: str, s: float, d: np.ndarray, F, M, p0, pending: dict, Q):
        """One more load of its own recursion (still to come: the deepest beams go first)."""
        pending.setdefault(name, []).append((s, d, F, M, p0))
        return Q

    def _mass_points(self, pm, name: str):
        cs = pm.st.component(name)
        mp = cs.mass_points
        for m, rho0, J in zip(mp.m, mp.rho0, mp.J):
            s = float(rho0[0])
            yield m, pm.at(name, s, rho0 - np.array([s, 0.0, 0.0])), cs.frame @ J @ cs.frame.T

    def kinetic_energy(self, pm, name: str, V, w):
        """T of its mass points, 1/2 sum m |V + omega x r + B qd|^2 + 1/2 (omega + R qd)^T J_b (omega + R qd) with
        J_b = Lambda_b J Lambda_b^T (for the mass matrix d2T/dnu2; the residual takes its inertia from
        ``inertia``)."""
        T = 0
        for m, pt, J in self._mass_points(pm, name):
            v = pt.velocity(V, w, pm.qd)
            om = w + pt.angular_velocity(pm.qd)
            Jb = ca.mtimes(ca.mtimes(pt.rotation, dm(J)), pt.rotation.T)
            T += 0.5 * m * ca.dot(v, v) + 0.5 * ca.bilin(Jb, om, om)
        return T

    def mass_kinematics(self, pm, name: str) -> list:
        """The terms of ``kinetic_energy``'s sum, point by point (StructurePart.mass_kinematics)."""
        return [(m, J, pt.r, pt.rotation, pt.elastic_velocity(pm.qd), pt.angular_velocity(pm.qd), pt.key)
                for m, pt, J in self._mass_points(pm, name)]

    def inertia(self, pm, name: str, owner: int, V, w, Vdot, wdot, g_b, loads) -> None:
        """Gravity and the d'Alembert loads of its mass points (Kane's form of the equations of motion, equivalent to
        Lagrange's on the same T): at each point the force m (g - a) with a the inertial acceleration in body
        axes, a = V' + omega' x r + omega x r_el' + r_el'' + omega x v (v = V + omega x r + r_el'), and the moment
        -(h' + omega x h) of its rotary inertia, h = J_b Omega, Omega = omega + omega_el,
        h' = [omega_el x] h - J_b [omega_el x] Omega + J_b (omega' + omega_el')."""
        for m, pt, J in self._mass_points(pm, name):
            v_el = pt.elastic_velocity(pm.qd)
            v = V + ca.cross(w, pt.r) + v_el
            a = Vdot + ca.cross(wdot, pt.r) + ca.cross(w, v_el) + pm.acceleration_of(pt) + ca.cross(w, v)
            loads.force(m * (g_b - a), pt.r, pt, owner)
            if np.any(J):
                om_el = pt.angular_velocity(pm.qd)
                Om = w + om_el
                Jb = ca.mtimes(ca.mtimes(pt.rotation, dm(J)), pt.rotation.T)
                h = ca.mtimes(Jb, Om)
                hd = (ca.cross(om_el, h) - ca.mtimes(Jb, ca.cross(om_el, Om))
                      + ca.mtimes(Jb, wdot + pm.angular_acceleration_of(pt)))
                loads.moment(-(hd + ca.cross(w, h)), pt, owner)

    def tip_motion(self, pm, cs, qc):
        """The tip's displacement along the unloaded up direction; twist: the sine of the nose-up rotation of the
        chord about the span axis."""
        c = cs.component
        up = cs.up_sign * np.array([0.0, 0.0, 1.0])
        Lam, p = self.section(pm, c.name, c.length)
        L1 = np.atleast_1d(np.asarray([c.length], float))
        Lam0 = self.section_frames(c, L1, cs.numbers)  # a curved beam's unloaded tip section (None: straight)
        up0 = up if Lam0 is None else Lam0[0] @ up
        tip0 = self.undeformed_points(c, L1, np.zeros((1, 3)), cs.numbers)[0]
        return ca.dot(dm(up0), p - dm(tip0)), ca.dot(dm(up0), Lam[:, 1])


def _beam_problems(c, beam: StrainBeam, q: np.ndarray) -> list[str]:
    """Its element rotations within MAX_ELEMENT_ROTATION, no element compressed to a non-positive length, the
    node spacing the chord of each element's arc (SPACING_TOLERANCE)."""
    out = []
    angles = np.linalg.norm(beam.element_rotations(q), axis=-1)
    k = int(np.argmax(angles))
    if angles[k] > MAX_ELEMENT_ROTATION:
        out.append(rotation_message(c.name, k + 1, float(angles[k]), beam.n_elements))
    stretch = beam.element_stretches(q)
    if np.any(stretch <= 0.0):
        k = int(np.argmin(stretch))
        out.append(f"{c.name}: element {k + 1} is compressed to a length of {stretch[k]:.3g} times its own "
                   "(EA too small for the load)")
    L = np.diff(beam.s)
    spacing = np.linalg.norm(np.diff(beam.node_positions(q), axis=0), axis=1)
    off = np.abs(spacing - beam.element_chords(q)) / L
    k = int(np.argmax(off))
    if not off[k] <= SPACING_TOLERANCE:
        out.append(f"{c.name}: nodes {k + 1} and {k + 2} are {spacing[k]:.4g} m apart where element {k + 1} "
                   f"({L[k]:.4g} m) makes a chord of {beam.element_chords(q)[k]:.4g} m: the exact beam's "
                   "kinematics broke down (use more elements, n_elements)")
    return out
