"""A displacement-based geometrically exact (Simo-Reissner) beam: an independent second method for the
statics and small vibrations of flexsim's exact-beam component (flexsim/structure/strain_beam.py, a
strain-based formulation): tests/test_exact_beam.py checks it against the elastica, the circle of a tip moment
and the cantilever frequencies; the component's own tests check the component against the same references.
Test code, not part of the package.

Formulation: a displacement-based geometrically exact (Simo-Reissner) beam, discretized with two-node
elements and one-point (mid-element) quadrature, the form that suits CasADi: the unknowns are the node
positions r_i (3) and a quaternion h_i (4) per node, the section rotation C(h) in its homogeneous form

    C(h) = [(w^2 - v.v) I + 2 v v^T + 2 w [v x]] / (w^2 + v.v),      h = (w, v)                       (1)

which is smooth for every h != 0 (no parameter singularity at any rotation, so a beam can roll into a
circle); the scale of h is fixed by the gauge term kappa_g (|h|^2 - 1)^2 / 2, which leaves C unchanged.
The element strains (Simo & Vu-Quoc 1986; Geradin & Cardona, Flexible Multibody Dynamics, 2001, ch. 6) are

    gamma_e = C_m^T (r_{i+1} - r_i) / L_e - e_1,          kappa_e = theta(h_i* h_{i+1}) / L_e          (2)

with C_m the rotation half-way between the nodes (the quaternion h_i (h_rel + |h_rel|)) and theta(h) the
rotation vector of the relative quaternion, 2 atan(|v|/w) v/|v|, evaluated by its series in |v|^2/w^2
(exact to 1e-12 for element rotations up to 0.6 rad; ``MAX_ELEMENT_ROTATION``). The strain energy is
U = sum_e L_e / 2 (gamma_e^T S_f gamma_e + kappa_e^T S_m kappa_e) with S_f = diag(EA, GA_2, GA_3),
S_m = diag(GJ, EI_2, EI_3) in the section axes (e_1 along the beam). Under a pure moment every element
bends by the same exact angle, so the nodes lie on a circle and a moment 2 pi EI / L closes it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from flexsim.model.evaluate import BufferFunction, densified  # evaluation only (dense outputs, no copies)

MAX_ELEMENT_ROTATION = 0.6  # rad: the series of theta(h) is exact to 1e-12 below this
_SERIES = 12  # terms of atan(x)/x = sum (-x^2)^k / (2k + 1)


def rotation(h):
    """C(h) of eq. (1) for a CasADi or numpy 4-vector h = (w, vx, vy, vz) (any nonzero scale)."""
    w, v = h[0], h[1:4]
    vv = v[0] ** 2 + v[1] ** 2 + v[2] ** 2
    n = w**2 + vv
    V = ca.vertcat(ca.horzcat(0, -v[2], v[1]), ca.horzcat(v[2], 0, -v[0]), ca.horzcat(-v[1], v[0], 0))
    return ((w**2 - vv) * ca.DM.eye(3) + 2 * ca.mtimes(v, v.T) + 2 * w * V) / n


def quat_mul(a, b):
    """Hamilton product a b of quaternions (w, v)."""
    wa, va, wb, vb = a[0], a[1:4], b[0], b[1:4]
    return ca.vertcat(wa * wb - ca.dot(va, vb), wa * vb + wb * va + ca.cross(va, vb))


def conj(a):
    return ca.vertcat(a[0], -a[1:4])


def rotation_vector(h):
    """theta(h) = 2 atan(|v| / w) v / |v| by its series in y = |v|^2 / w^2 (w > 0: rotations below pi)."""
    w, v = h[0], h[1:4]
    y = ca.dot(v, v) / w**2
    g = sum((-y) ** k / (2 * k + 1) for k in range(_SERIES))
    return 2 * g * v / w


@dataclass
class ExactBeam:
    """A straight beam from ``root`` along the unit vector ``e1`` (section axes e1, e2, e3 = columns of
    ``frame``) with nodes at arc lengths ``s`` (n + 1) and per-element stiffness (n each): EA, GA2, GA3, GJ,
    EI2 (bending about e2: deflection along e3), EI3 (about e3: deflection along e2)."""

    s: np.ndarray
    EA: np.ndarray
    GA2: np.ndarray
    GA3: np.ndarray
    GJ: np.ndarray
    EI2: np.ndarray
    EI3: np.ndarray
    m: np.ndarray | None = None  # kg/m per element (None: massless)
    J: np.ndarray | None = None  # (n, 3) section inertia per length about e1 (polar, about the beam's axis), e2, e3
    cg_offset: np.ndarray | None = None  # m per element: section centre of mass behind the axis (along -e2)
    root: np.ndarray = field(default_factory=lambda: np.zeros(3))
    frame: np.ndarray = field(default_factory=lambda: np.eye(3))

    @classmethod
    def uniform(cls, length: float, n_elements: int, EA: float, GA: float, GJ: float, EI2: float, EI3: float,
                m: float = 0.0, J=(0.0, 0.0, 0.0), **kw) -> "ExactBeam":
        one = np.ones(n_elements)
        return cls(np.linspace(0.0, length, n_elements + 1), EA * one, GA * one, GA * one, GJ * one, EI2 * one,
                   EI3 * one, m * one, np.tile(np.asarray(J, float), (n_elements, 1)), **kw)

    @classmethod
    def from_component(cls, c, n_elements: int, stiff: float = 1e6) -> "ExactBeam":
        """The beam of an aircraft file's component (flexsim.spec.types.Component), in its own section axes
        (e1 span, e2 forward chord, e3 = e1 x e2), from the same station data as the modal beam, sampled at
        element midpoints: EI_flap about e2, EI_chord about e3 (``stiff`` x EI_flap where the file has none: a
        component without chordwise shapes is rigid in plane), GJ, m, I_theta about the elastic axis (polar),
        cg_offset. Axial and shear stiffness ``stiff`` x max EI / L^2 (inextensible, shear-rigid), as the modal
        beam; section rotary inertia in bending neglected, as there."""
        from flexsim.structure.sections import interpolate_stations

        length = c.stations[-1].s
        s = np.linspace(0.0, length, n_elements + 1)
        mid = interpolate_stations(c, 0.5 * (s[:-1] + s[1:]))
        EI2 = mid["EI_flap"]
        EI3 = np.where(mid["EI_chord"] > 0, mid["EI_chord"], stiff * EI2.max())
        axial = np.full(n_elements, stiff * max(EI2.max(), mid["GJ"].max()) / length**2)
        J = np.column_stack([mid["I_theta"], np.zeros(n_elements), np.zeros(n_elements)])
        return cls(s, axial, axial, axial, mid["GJ"], EI2, EI3, mid["m"], J, mid["cg_offset"])

    @property
    def n_elements(self) -> int:
        return self.s.size - 1

    def reference(self) -> np.ndarray:
        """The undeformed unknowns of the free nodes 1..n: [r_i (3), h_i (4)] per node."""
        h0 = _frame_quaternion(self.frame)
        return np.concatenate([np.concatenate([self.root + si * self.frame[:, 0], h0]) for si in self.s[1:]])


def _partial(C, xj):
    """dC/dx_j of a 3x3 symbolic matrix."""
    return ca.reshape(ca.jacobian(ca.reshape(C, 9, 1), xj), 3, 3)


def _frame_quaternion(R: np.ndarray) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(R).as_quat()
    return np.array([w, x, y, z])


@dataclass
class PointLoad:
    """A force (N) and moment (N m) at node ``node``: dead (fixed in the inertial axes) or follower (given in
    the section axes, turning with the section)."""

    node: int
    force: np.ndarray = field(default_factory=lambda: np.zeros(3))
    moment: np.ndarray = field(default_factory=lambda: np.zeros(3))
    follower: bool = False


@dataclass
class StaticSolution:
    positions: np.ndarray  # (n + 1, 3), root included
    rotations: np.ndarray  # (n + 1, 3, 3) section axes, columns e1, e2, e3
    max_element_rotation: float
    load_steps: int
    state: np.ndarray  # the unknowns (StaticProblem.x): a start for the next solve, the point of frequencies()


class StaticProblem:
    """Equilibria of a clamped exact beam under point loads: the residual dU/dx - Q(x) = 0 built once
    symbolically (CasADi), solved by Newton's method with continuation in the load factor."""

    def __init__(self, beam: ExactBeam, gauge: float | None = None):
        self.beam = beam
        n = beam.n_elements
        self.x = ca.SX.sym("x", 7 * n)
        self.lam = ca.SX.sym("lam")  # load factor
        h0 = ca.DM(_frame_quaternion(beam.frame))
        r = [ca.DM(beam.root)] + [self.x[7 * i:7 * i + 3] for i in range(n)]
        h = [h0] + [self.x[7 * i + 3:7 * i + 7] for i in range(n)]
        U = 0
        e1 = ca.DM([1.0, 0.0, 0.0])
        strains = []
        for e in range(n):
            L = float(beam.s[e + 1] - beam.s[e])
            rel = quat_mul(conj(h[e]), h[e + 1])
            half = quat_mul(h[e], rel + ca.vertcat(ca.norm_2(rel), 0, 0, 0))
            Cm = rotation(half)
            # relative rotation in the section axes of node e (material curvature)
            gamma = ca.mtimes(Cm.T, r[e + 1] - r[e]) / L - e1
            kappa = rotation_vector(rel) / L
            Sf = ca.diag(ca.DM([beam.EA[e], beam.GA2[e], beam.GA3[e]]))
            Sm = ca.diag(ca.DM([beam.GJ[e], beam.EI2[e], beam.EI3[e]]))
            U += 0.5 * L * (ca.bilin(Sf, gamma, gamma) + ca.bilin(Sm, kappa, kappa))
            strains.append(ca.vertcat(gamma, kappa))
        k_g = gauge if gauge is not None else float(np.max(beam.EI2) / np.min(np.diff(beam.s)))
        U += 0.5 * k_g * sum((ca.dot(hi, hi) - 1) ** 2 for hi in h[1:])
        self.U = U
        self.grad = ca.gradient(U, self.x)
        self._K: ca.SX | None = None  # dU^2/dx^2, built on first use (once per problem: every solve's jacobian)
        eps = ca.vertcat(*strains)  # (6 n): gamma_1..3, kappa_1..3 of each element
        self._strain_jacobian = ca.Function("exact_beam_strains", [self.x], [ca.jacobian(eps, self.x)])
        self._r, self._h = r, h
        self.energy = ca.Function("exact_beam_energy", [self.x], [U])
        # kinetic energy: consistent translational mass of the two-node element, rotary inertia with the
        # mean of the nodes' material angular velocities, Omega = 2 conj(h) hdot / |h|^2 (vector part)
        self.xdot = ca.SX.sym("xdot", 7 * n)
        rd = [ca.DM.zeros(3)] + [self.xdot[7 * i:7 * i + 3] for i in range(n)]
        hd = [ca.DM.zeros(4)] + [self.xdot[7 * i + 3:7 * i + 7] for i in range(n)]
        om = [2 * quat_mul(conj(hi), hdi)[1:4] / ca.dot(hi, hi) for hi, hdi in zip(h, hd)]
        T = 0
        m = np.zeros(n) if beam.m is None else np.asarray(beam.m, float)
        J = np.zeros((n, 3)) if beam.J is None else np.asarray(beam.J, float)
        d_cg = np.zeros(n) if beam.cg_offset is None else np.asarray(beam.cg_offset, float)
        for e in range(n):
            L = float(beam.s[e + 1] - beam.s[e])
            T += m[e] * L / 6 * (ca.dot(rd[e], rd[e]) + ca.dot(rd[e], rd[e + 1]) + ca.dot(rd[e + 1], rd[e + 1]))
            w = 0.5 * (om[e] + om[e + 1])
            T += 0.5 * L * ca.bilin(ca.diag(ca.DM(J[e])), w, w)
            if d_cg[e]:  # m |rdot + C (Omega x d)|^2 / 2: the cross term (the m d^2 part is in J about the axis)
                Cm = rotation(0.5 * (h[e] / ca.norm_2(h[e]) + h[e + 1] / ca.norm_2(h[e + 1])))
                d = ca.DM([0.0, -d_cg[e], 0.0])
                T += m[e] * L * ca.dot(0.5 * (rd[e] + rd[e + 1]), ca.mtimes(Cm, ca.cross(w, d)))
        self.T = T
        self._KM: ca.Function | None = None

    def _generalized(self, loads: list[PointLoad]):
        """Q(x): the generalized forces of the loads (virtual work of F on delta r and of M on the virtual
        rotation delta psi, with delta C = [delta psi x] C)."""
        Q = ca.SX.zeros(self.x.numel())
        for ld in loads:
            if not 1 <= ld.node <= self.beam.n_elements:
                raise ValueError(f"load at node {ld.node}: the free nodes are 1..{self.beam.n_elements}")
            r, h = self._r[ld.node], self._h[ld.node]
            C = rotation(h)
            F = ca.mtimes(C, ca.DM(ld.force)) if ld.follower else ca.DM(ld.force)
            M = ca.mtimes(C, ca.DM(ld.moment)) if ld.follower else ca.DM(ld.moment)
            Q += ca.mtimes(ca.jacobian(r, self.x).T, F)
            # spatial virtual rotation: [dpsi x] = dC C^T; C depends only on this node's quaternion
            W = ca.SX.zeros(3, self.x.numel())
            first = 7 * (ld.node - 1) + 3
            for j in range(first, first + 4):
                S = ca.mtimes(_partial(C, self.x[j]), C.T)
                W[:, j] = ca.vertcat(S[2, 1], S[0, 2], S[1, 0])
            Q += ca.mtimes(W.T, M)
        return Q

    def solve(self, loads: list[PointLoad], steps: int = 10, tol: float = 1e-11, max_iter: int = 30,
              x0: np.ndarray | None = None) -> StaticSolution:
        """Newton's method on dU/dx = lam Q(x) for lam = 1/steps .. 1; raises ArithmeticError if it fails."""
        Q = self._generalized(loads)
        res = self.grad - self.lam * Q
        F = BufferFunction(densified(ca.Function("exact_beam_static", [self.x, self.lam],
                                                 [res, self.stiffness() - self.lam * ca.jacobian(Q, self.x)])))
        x = self.beam.reference() if x0 is None else np.array(x0, float)
        energy = float(np.max(np.concatenate([self.beam.EI2, self.beam.EI3, self.beam.GJ])) / self.beam.s[-1])
        lam, dlam, taken = 0.0, 1.0 / steps, 0
        while lam < 1.0:
            target = min(1.0, lam + dlam)
            x_new = self._newton(F, x, target, tol, max_iter, energy)
            if x_new is None:  # halve the load increment (adaptive continuation)
                dlam *= 0.5
                if dlam < 1e-3 / steps:
                    raise ArithmeticError(f"exact beam: Newton did not converge beyond load factor {lam:.3g}")
                continue
            x, lam, taken = x_new, target, taken + 1
            dlam = min(1.0 / steps, 1.5 * dlam)
        steps = taken
        return self._solution(x, steps)

    def stiffness(self) -> ca.SX:
        """The Hessian of U (the tangent stiffness without the loads), built once per problem."""
        if self._K is None:
            self._K = ca.jacobian(self.grad, self.x)
        return self._K

    def modes(self, x: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Natural frequencies (rad/s, ascending) about the equilibrium x and each mode's share of strain
        energy (n_modes, 6) in extension, shear 2, shear 3, torsion, bending about e2 (flap), bending about e3
        (chord): what the mode is, whatever the deformation has mixed."""
        x = self.beam.reference() if x is None else x
        if self._KM is None:  # the Hessians, built once per problem
            self._KM = ca.Function("exact_beam_KM", [self.x], [self.stiffness(),
                                                              ca.hessian(self.T, self.xdot)[0]])
        K, M = (np.asarray(A) for A in self._KM(x))
        mu, V = np.linalg.eig(np.linalg.solve(K, M))  # mu = 1 / omega^2
        mu, V = mu.real, V.real
        keep = mu > 1e-12 * mu.max()
        mu, V = mu[keep], V[:, keep]
        order = np.argsort(-mu)
        mu, V = mu[order], V[:, order]
        D = np.asarray(self._strain_jacobian(x)) @ V  # strain increments (6 n, modes)
        b = self.beam
        L = np.diff(b.s)
        S = np.column_stack([b.EA, b.GA2, b.GA3, b.GJ, b.EI2, b.EI3]) * L[:, None]  # (n, 6)
        energy = (S[:, :, None] * D.reshape(b.n_elements, 6, -1) ** 2).sum(axis=0).T  # (modes, 6)
        return 1.0 / np.sqrt(mu), energy / energy.sum(axis=1, keepdims=True)

    def frequencies(self, x: np.ndarray | None = None) -> np.ndarray:
        """Natural frequencies (rad/s, ascending) of small vibration about the equilibrium x (default the
        undeformed beam): K v = omega^2 M v with K the Hessian of U and M that of T in the rates. The
        quaternions' scale (the gauge) has no mass and is dropped, as are directions without mass."""
        return self.modes(x)[0]

    @staticmethod
    def _newton(F, x, lam, tol, max_iter, energy):
        """Full Newton steps (a linear step stretches rotated elements, so the residual may first rise: a
        line search on it stalls); the solution, or None if it does not converge."""
        prev = np.inf
        for _ in range(max_iter):
            r, K = F(x, lam)  # dense arrays (views into F's buffers, read before its next call)
            r = r.ravel()
            try:
                dx = np.linalg.solve(K, -r)
            except np.linalg.LinAlgError:
                return None
            if not np.all(np.isfinite(dx)):
                return None
            x = x + dx
            dec = abs(float(r @ dx))  # Newton decrement: the energy the step still changes
            # converged, or stalled at round-off (stiff axial and shear terms) once already tiny
            if dec < tol**2 * energy or (dec < tol * energy and dec > 0.25 * prev):
                return x
            prev = dec
        return None

    def _solution(self, x: np.ndarray, steps: int) -> StaticSolution:
        n = self.beam.n_elements
        pos = np.vstack([self.beam.root] + [x[7 * i:7 * i + 3] for i in range(n)])
        quats = [_frame_quaternion(self.beam.frame)] + [x[7 * i + 3:7 * i + 7] for i in range(n)]
        rots = np.array([np.asarray(ca.DM(rotation(ca.DM(q)))) for q in quats])
        worst = 0.0
        for a, b in zip(rots[:-1], rots[1:]):
            c = np.clip((np.trace(a.T @ b) - 1) / 2, -1.0, 1.0)
            worst = max(worst, float(np.arccos(c)))
        if worst > MAX_ELEMENT_ROTATION:
            raise ArithmeticError(f"exact beam: an element rotates by {worst:.3g} rad (more than "
                                  f"{MAX_ELEMENT_ROTATION}): use more elements")
        return StaticSolution(pos, rots, worst, steps, x.copy())
