"""Geometrically exact beam component (``beam = "exact"``): a strain-based formulation with constant-strain
elements, as UM/NAST (Su & Cesnik 2011, "Strain-based geometrically nonlinear beam formulation for modeling
very flexible aircraft", Int. J. Solids Struct. 48, 2349-2360; Cesnik & Brown 2002).

The elastic coordinates of element k (span s_k .. s_k+1, length L_k) are the rotation it makes across its
length, theta_k = L_k kappa_k, with kappa_k = (twist, bending about -e2 ("flap", tip towards +e3), bending
about e3 ("chord", tip towards +e2)) its constant material curvature: exactly the modal beam's sign
conventions. With EA given at the stations (EA > 0) the elements also stretch: coordinate e_k = L_k epsilon_k
(the element's elongation, m; "axial" motion), the tangent scaled by 1 + epsilon_k; without it the beam is
inextensible. It is shear-rigid (as the modal beam). With E(t) = exp([t x]) (Rodrigues)
the section frame and the elastic-axis point at sigma = s - s_k inside element k are, exactly for constant
strain (the integral of the tangent Lambda e_1 along the element),

    Lambda(s) = Lambda_k E(sigma kappa_k),     p(s) = p_k + sigma (1 + epsilon_k) Lambda_k G(sigma kappa_k) e_1,  (1)
    G(t) = I + (1 - cos|t|)/|t|^2 [t x] + (|t| - sin|t|)/|t|^3 [t x]^2

(Su & Cesnik eqs. 9-14 in rotation-matrix form), from Lambda_0 = I, p_0 = 0 at the root (component frame:
e1 span, e2 forward chord, e3 = e1 x e2). The coefficient functions are evaluated by their Taylor series in
|t|^2 (smooth at zero, exact to 1e-15 for element rotations below MAX_ELEMENT_ROTATION). The strain energy
is quadratic in the coordinates, U = 1/2 sum_k (theta_k^T diag(GJ, EI_flap, EI_chord) theta_k + EA e_k^2) / L_k, so the
stiffness matrix K is constant and all the geometric nonlinearity (foreshortening, the coupling of bending
and torsion at large deflection, the rotation of the loads and of the strips) is in the kinematics (1), which
the point map (flexsim/structure/points.py, exact_beam.py) uses for every material point: mass, strips, engines, outputs.

Initial curvature (stations' ``curvature_flap``, 1/m, towards the upper surface (up_sign e3: a left wing's e3
points down), and ``curvature_chord``, towards the leading edge (e2)): the stress-free
element rotations theta0_k = L_k kappa0 (kappa0 at the element midpoint) are added to the coordinates' in (1),
theta_k = theta0_k + theta(q)_k, so q = 0 is the curved, unloaded beam and U stays quadratic in q (the strain is
kappa - kappa0). Every offset, section vector and point station of the component is then read on the straight
reference beam and carried to the curved one by theta0, as the elastic rotations carry it further.

Linearized at theta = 0 the section rotation is phi(s) = sum_k clip((s - s_k)/L_k, 0, 1) theta_k and the
displacement u(s) = int_0^s phi x e_1: ``shapes`` (the modal beam's Phi_t, Phi_r of the same point), used by
the parts that need the undeformed structure (mirror operator, mode-shape plots, clamped frequencies).

Rates and virtual work by recursion along the chain (O(n) expressions; the generic forward/reverse sweeps of
automatic differentiation through the chain made the residual 20x larger). G(t) is also the left jacobian of
the exponential map, d/dt E(t) = [(G(t) t') x] E(t) (the tangent operator of the rotation vector), so with Lambda' = [omega x] Lambda (omega in component axes) and a = Lambda_k g:

    omega(s) = omega_k + Lambda_k G(f theta_k) f theta_k',   p(s)' = p_k' + sigma (omega_k x a + Lambda_k g'),   (2)

f = sigma / L_k, and the virtual rotation and displacement follow the same pattern, d psi(s) = d psi_k +
Lambda_k G(f theta_k) f d theta_k, d p(s) = d p_k + d psi_k x sigma a + sigma Lambda_k Dg f d theta_k
(Dg = d g / d t). The generalized force of element k is then, with F and M the resultant force and moment
(about node k + 1) of every load outboard of node k + 1 and f_p, m_p those of the loads inside the element,

    Q_k = G^T Lambda_k^T M + L_k Dg^T Lambda_k^T F + sum_p f [G_f^T Lambda_k^T (m_p + d_p x f_p)
          + sigma Dg_f^T Lambda_k^T f_p]                                                                   (3)

(d_p the load point's offset from the elastic axis; the subscript f: evaluated at f theta_k), the Dg terms
scaled by 1 + epsilon_k, and the element's elongation takes Q_e,k = (Lambda_k g)^T F + sum_p f (Lambda_k g_f)^T f_p.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..spec.schema import MAX_ELEMENT_ROTATION  # 0.75 rad: the series below are exact to 1e-12 up to this
from .sections import component_frame, interpolate_stations, skews

_TERMS = 7
MOTIONS = ("flap", "chord", "torsion", "axial")  # coordinate groups, in the modal beam's order; axial: EA given
_AXIS = {"torsion": (0, 1.0), "flap": (1, -1.0), "chord": (2, 1.0)}  # material axis and sign of each motion


@functools.cache
def _series_coefficients(first: int) -> tuple[float, ...]:
    """1 / (2k + first)!, k < _TERMS (the coefficients of _series, computed once)."""
    coef, term = [], 1.0 / float(np.prod(np.arange(1, first + 1)))
    for k in range(_TERMS):
        coef.append(term)
        term = term / ((2 * k + first + 1) * (2 * k + first + 2))
    return tuple(coef)


def _series(t2, first: int):
    """sum_k (-t2)^k / (2k + first)! by Horner's rule: first = 1 -> sin t / t, 2 -> (1 - cos t)/t^2,
    3 -> (t - sin t)/t^3."""
    coef = _series_coefficients(first)
    out = coef[-1]
    for c in reversed(coef[:-1]):
        out = c - t2 * out
    return out


def _skew(v):
    return ca.vertcat(ca.horzcat(0, -v[2], v[1]), ca.horzcat(v[2], 0, -v[0]), ca.horzcat(-v[1], v[0], 0))


def exp_rotation(t):
    """E(t) = exp([t x]) = I + sin|t|/|t| [t x] + (1 - cos|t|)/|t|^2 [t x]^2."""
    t2 = ca.dot(t, t)
    S = _skew(t)
    return ca.DM.eye(3) + _series(t2, 1) * S + _series(t2, 2) * ca.mtimes(S, S)


def tangent_integral(t):
    """G(t) of eq. (1): int_0^1 E(tau t) d tau."""
    t2 = ca.dot(t, t)
    S = _skew(t)
    return ca.DM.eye(3) + _series(t2, 2) * S + _series(t2, 3) * ca.mtimes(S, S)


def _element(t):
    """(E(t), G(t) e_1) of eq. (1) with their series and [t x]^2 shared: the frame and the tangent's mean."""
    t2 = ca.dot(t, t)
    S = _skew(t)
    S2 = ca.mtimes(S, S)
    E = ca.DM.eye(3) + _series(t2, 1) * S + _series(t2, 2) * S2
    g = ca.DM([1.0, 0.0, 0.0]) + _series(t2, 2) * S[:, 0] + _series(t2, 3) * S2[:, 0]
    return E, g


@functools.cache
def _derivative_coefficients(first: int, order: int) -> tuple[float, ...]:
    """The coefficients of _series_derivative, computed once."""
    coef = []
    for j in range(_TERMS):
        k = j + order  # the term (-x)^k / (2k + first)! differentiated order times
        fall = float(np.prod(np.arange(k - order + 1, k + 1)))
        coef.append((-1.0) ** order * fall / float(np.prod(np.arange(1, 2 * k + first + 1))))
    return tuple(coef)


def _series_derivative(x, first: int, order: int):
    """The order-th derivative (1 or 2) in x = |t|^2 of _series(x, first): -sum_j (j+1) (-x)^j / (2j+first+2)!
    and sum_j (j+1)(j+2) (-x)^j / (2j+first+4)!, by Horner's rule."""
    coef = _derivative_coefficients(first, order)
    out = coef[-1]
    for c in reversed(coef[:-1]):
        out = c - x * out
    return out


def element_function() -> ca.Function:
    """(t, t', t'') -> E, g, G, Dg, w, w', g', g'' of one element (or of the part f of it, with f t): eq. (1)'s
    frame and mean tangent g = G e_1, the left jacobian G, Dg = dg/dt, the relative angular velocity w = G t'
    and g' = Dg t' of eq. (2), and their time derivatives. In closed form from the coefficient series
    c1 = sin|t|/|t|, c2 = (1 - cos|t|)/|t|^2, c3 = (|t| - sin|t|)/|t|^3 and their derivatives in x = |t|^2:

        g = c1 e_1 + c2 (t x e_1) + c3 t_1 t,        w = t' + c2 (t x t') + c3 (t (t.t') - x t'),

    differentiated term by term (automatic derivatives of the same expressions take 1.6 times the instructions;
    tests/test_exact_component.py checks the closed forms against them, with sin and cos)."""
    t, td, tdd = (ca.SX.sym(n, 3) for n in ("t", "td", "tdd"))
    x = ca.dot(t, t)
    xd, xdd = 2 * ca.dot(t, td), 2 * (ca.dot(td, td) + ca.dot(t, tdd))
    S = _skew(t)
    S2 = ca.mtimes(S, S)
    c = [_series(x, k) for k in (1, 2, 3)]
    c_1 = [_series_derivative(x, k, 1) for k in (1, 2, 3)]
    c_2 = [_series_derivative(x, k, 2) for k in (1, 2, 3)]
    cd = [ci * xd for ci in c_1]  # time derivatives of the coefficients
    cdd = [c2i * xd ** 2 + c1i * xdd for c1i, c2i in zip(c_1, c_2)]
    e1 = ca.DM([1.0, 0.0, 0.0])
    cross_e1 = lambda v: ca.vertcat(0, v[2], -v[1])  # noqa: E731  (v x e_1)
    E = ca.DM.eye(3) + c[0] * S + c[1] * S2
    G = ca.DM.eye(3) + c[1] * S + c[2] * S2
    g = c[0] * e1 + c[1] * cross_e1(t) + c[2] * t[0] * t
    X1 = ca.DM([[0, 0, 0], [0, 0, 1], [0, -1, 0]])  # d(t x e_1)/dt
    Dg = (2 * ca.mtimes(c_1[0] * e1 + c_1[1] * cross_e1(t) + c_1[2] * t[0] * t, t.T) + c[1] * X1
          + c[2] * (ca.mtimes(t, e1.T) + t[0] * ca.DM.eye(3)))
    tt = ca.dot(t, td)
    u = t * tt - x * td  # t x (t x t')
    w = td + c[1] * ca.cross(t, td) + c[2] * u
    ud = td * tt + t * (ca.dot(td, td) + ca.dot(t, tdd)) - xd * td - x * tdd
    wd = tdd + cd[1] * ca.cross(t, td) + c[1] * ca.cross(t, tdd) + cd[2] * u + c[2] * ud
    gd = cd[0] * e1 + cd[1] * cross_e1(t) + c[1] * cross_e1(td) + cd[2] * t[0] * t + c[2] * (td[0] * t + t[0] * td)
    gdd = (cdd[0] * e1 + cdd[1] * cross_e1(t) + 2 * cd[1] * cross_e1(td) + c[1] * cross_e1(tdd)
           + cdd[2] * t[0] * t + 2 * cd[2] * (td[0] * t + t[0] * td)
           + c[2] * (tdd[0] * t + 2 * td[0] * td + t[0] * tdd))
    return ca.Function("strain_element", [t, td, tdd], [E, g, G, Dg, w, wd, gd, gdd],
                       ["t", "td", "tdd"], ["E", "g", "G", "Dg", "w", "wd", "gd", "gdd"])


@dataclass
class SectionState:
    """A section of the chain in component axes: frame Lambda, elastic-axis point p, angular velocity omega
    (Lambda' = [omega x] Lambda) and acceleration, velocity and acceleration of p."""

    Lam: object
    p: object
    om: object
    omd: object
    pd: object
    pdd: object

    @classmethod
    def root(cls) -> "SectionState":
        z = ca.SX.zeros(3)
        return cls(ca.SX.eye(3), z, z, z, z, z)

    def compose(self, local: "SectionState") -> "SectionState":
        """The section ``local`` (given in this section's frame, which moves with it) in this one's axes: the
        state of a beam whose root rides on this section (a component on a parent, or the body)."""
        L0 = self.Lam
        pl, pdl, oml = ca.mtimes(L0, local.p), ca.mtimes(L0, local.pd), ca.mtimes(L0, local.om)
        return SectionState(
            ca.mtimes(L0, local.Lam), self.p + pl, self.om + oml,
            self.omd + ca.cross(self.om, oml) + ca.mtimes(L0, local.omd),
            self.pd + ca.cross(self.om, pl) + pdl,
            self.pdd + ca.cross(self.omd, pl) + ca.cross(self.om, ca.cross(self.om, pl)) + 2 * ca.cross(self.om, pdl)
            + ca.mtimes(L0, local.pdd))

    def advance(self, local, sigma: float, stretch=(1.0, 0.0, 0.0)) -> "SectionState":
        """The section at distance sigma further along an element whose ``element_function`` outputs (at the
        rotation made over sigma) are ``local``, with the element's stretch 1 + epsilon and its two rates:
        eqs. (1)-(2) and their time derivatives."""
        E, g, _, _, w, wd, gd, gdd = local
        st, std, stdd = stretch
        a, Lgd, Lw = ca.mtimes(self.Lam, g), ca.mtimes(self.Lam, gd), ca.mtimes(self.Lam, w)
        ad = ca.cross(self.om, a) + Lgd
        add = ca.cross(self.omd, a) + ca.cross(self.om, ad) + ca.cross(self.om, Lgd) + ca.mtimes(self.Lam, gdd)
        return SectionState(
            ca.mtimes(self.Lam, E), self.p + sigma * st * a, self.om + Lw,
            self.omd + ca.cross(self.om, Lw) + ca.mtimes(self.Lam, wd), self.pd + sigma * (st * ad + std * a),
            self.pdd + sigma * (st * add + 2 * std * ad + stdd * a))


@dataclass(frozen=True)
class StrainBeam:
    """The elements of an exact-beam component: node stations ``s`` (n + 1, m), the motions it has (a subset
    of MOTIONS) and the element stiffness (n, 4): GJ, EI_flap, EI_chord (N m^2), EA (N) at the element
    midpoints."""

    s: np.ndarray
    motions: tuple[str, ...]
    stiffness: np.ndarray
    theta0: np.ndarray | None = None  # (n, 3) stress-free element rotations (initial curvature); None: straight

    @classmethod
    def of(cls, c) -> "StrainBeam":
        """The beam of an aircraft-file component (flexsim.spec.types.Component): ``n_elements`` equal
        elements, the motions the modal counts switch on (n_flap, n_chord, n_torsion > 0), the initial
        curvature of its stations (theta0). A model build makes it once per component and shares it (its
        structure holds it: assembly.ComponentStructure.numbers), so its arrays are read-only."""
        s = np.linspace(0.0, c.length, c.n_elements + 1)
        mid = interpolate_stations(c, 0.5 * (s[:-1] + s[1:]))
        axial = c.extensible  # EA > 0 at every station (the interpolated midpoints are then too)
        motions = tuple(m for m, n in zip(MOTIONS, (c.n_flap, c.n_chord, c.n_torsion, int(axial))) if n > 0)
        L = np.diff(s)
        up = component_frame(c)[1] if np.any(mid["curvature_flap"]) else 1.0  # flap curvature: towards the upper
        theta0 = np.column_stack([0.0 * L, -up * L * mid["curvature_flap"], L * mid["curvature_chord"]])  # surface
        beam = cls(s, motions, np.column_stack([mid["GJ"], mid["EI_flap"], mid["EI_chord"], mid["EA"]]),
                   theta0 if np.any(theta0) else None)
        for a in (beam.s, beam.stiffness, beam.theta0):
            if a is not None:
                a.flags.writeable = False  # shared by every caller of this component's beam
        return beam

    @property
    def curved(self) -> bool:
        return self.theta0 is not None

    @property
    def n_elements(self) -> int:
        return self.s.size - 1

    @property
    def n(self) -> int:
        return self.n_elements * len(self.motions)

    def dof_names(self) -> list[str]:
        return [f"{m}{k + 1}" for m in self.motions for k in range(self.n_elements)]

    def _index(self, motion: str, k: int) -> int:
        return self.motions.index(motion) * self.n_elements + k

    def K(self) -> np.ndarray:
        """(theta_k^T diag(GJ, EI_flap, EI_chord) theta_k + EA e_k^2) / L_k: diagonal."""
        L = np.diff(self.s)
        col = {"torsion": 0, "flap": 1, "chord": 2, "axial": 3}
        return np.diag(np.concatenate([self.stiffness[:, col[m]] / L for m in self.motions]))

    def rotations(self, q, rates: bool = False) -> list:
        """The material rotation vector theta_k (3, CasADi) of every element from the coordinates q, the
        initial curvature's theta0_k included (``rates``: q are rates, theta0 is not added)."""
        out = []
        for k in range(self.n_elements):
            parts = [0.0, 0.0, 0.0] if rates or not self.curved else [float(v) for v in self.theta0[k]]
            for m in self.motions:
                if m in _AXIS:
                    axis, sign = _AXIS[m]
                    v = sign * q[self._index(m, k)]
                    parts[axis] = v if isinstance(parts[axis], float) and parts[axis] == 0.0 else parts[axis] + v
            out.append(ca.vertcat(*parts))
        return out

    def stretches(self, q) -> list:
        """1 + epsilon_k of every element (1 for an inextensible beam)."""
        if "axial" not in self.motions:
            return [1.0] * self.n_elements
        L = np.diff(self.s)
        return [1.0 + q[self._index("axial", k)] / float(L[k]) for k in range(self.n_elements)]

    def chain(self, q, cut=None):
        """Node frames and positions (component frame) of eq. (1): lists of n + 1 (Lambda_k, p_k); ``cut``
        (structure/cuts.py Cuts, or None) holds each node's as symbols of its own."""
        th, st = self.rotations(q), self.stretches(q)
        Lam, p = [ca.SX.eye(3)], [ca.SX.zeros(3)]
        for k, L in enumerate(np.diff(self.s)):
            E, g = _element(th[k])
            p.append(p[k] + L * st[k] * ca.mtimes(Lam[k], g))
            Lam.append(ca.mtimes(Lam[k], E))
            if cut is not None:
                unit = ("chain", id(self), k)  # one node's cuts: one piece (model/template_jacobian.py)
                p[k + 1], Lam[k + 1] = cut(p[k + 1], "chain", unit), cut(Lam[k + 1], "chain", unit)
        return Lam, p, th, st

    def states(self, local: ca.Function, q, qd, qdd, cut=None) -> tuple[list[SectionState], list, list, list]:
        """The node states (root to tip) of eq. (2) with the element rotations and their rates; ``cut`` (see
        chain) holds each node state as symbols of its own."""
        th, thd, thdd = self.rotations(q), self.rotations(qd, rates=True), self.rotations(qdd, rates=True)
        st = list(zip(self.stretches(q), *(self._stretch_rates(v) for v in (qd, qdd))))
        out = [SectionState.root()]
        for k, L in enumerate(np.diff(self.s)):
            S = out[k].advance(local(th[k], thd[k], thdd[k]), float(L), st[k])
            if cut is not None:
                unit = ("state", id(self), k)
                S = SectionState(*(cut(v, "state", unit) for v in (S.Lam, S.p, S.om, S.omd, S.pd, S.pdd)))
            out.append(S)
        return out, th, thd, thdd, st

    def _stretch_rates(self, v) -> list:
        """epsilon_k' (or '') from the coordinates' rates v."""
        if "axial" not in self.motions:
            return [0.0] * self.n_elements
        L = np.diff(self.s)
        return [v[self._index("axial", k)] / float(L[k]) for k in range(self.n_elements)]

    def state_at(self, local: ca.Function, states, s: float) -> SectionState:
        """The section state at span station s from ``states`` (the result of ``states``)."""
        nodes, th, thd, thdd, st = states
        at_node = np.flatnonzero(np.abs(self.s - s) <= 1e-12 * self.s[-1])
        if at_node.size:
            return nodes[at_node[0]]
        k, sigma = self.element_of(s)
        f = sigma / float(self.s[k + 1] - self.s[k])
        return nodes[k].advance(local(f * th[k], f * thd[k], f * thdd[k]), sigma, st[k])

    def generalized_forces(self, local: ca.Function, chain, loads, cut=None) -> object:
        """Q (n,) of eq. (3) for ``loads``: (s, delta, f, m) with delta the offset from the elastic axis
        (undeformed section axes), f and m (or None) the force and moment in component axes; ``cut`` (see
        chain) holds the resultants (F, M) at each node as symbols of their own."""
        Lam, p, th, st = chain
        n, L = self.n_elements, np.diff(self.s)
        by_element: list[list] = [[] for _ in range(n)]
        for s, delta, f, m in loads:
            k, sigma = self.element_of(s)
            by_element[k].append((sigma, delta, f, m))
        zero3 = ca.SX.zeros(3)
        F, M = zero3, zero3  # outboard of node k + 1; M about it
        Qth, Qe = [None] * n, [None] * n
        z = ca.DM.zeros(3)
        for k in reversed(range(n)):
            _, gk, G, Dg, *_ = local(th[k], z, z)
            LkT = Lam[k].T
            Qk = ca.mtimes(G.T, ca.mtimes(LkT, M)) + float(L[k]) * st[k] * ca.mtimes(Dg.T, ca.mtimes(LkT, F))
            Qek = ca.dot(ca.mtimes(Lam[k], gk), F)
            M = M + ca.cross(p[k + 1] - p[k], F)
            for sigma, delta, f, m in by_element[k]:
                fr = sigma / float(L[k])
                f = zero3 if f is None else f
                m = zero3 if m is None else m
                if fr == 0.0:
                    E, g, Gf, Dgf = ca.DM.eye(3), ca.DM([1.0, 0.0, 0.0]), ca.DM.eye(3), ca.DM.zeros(3, 3)
                else:
                    E, g, Gf, Dgf, *_ = local(fr * th[k], z, z)
                d = ca.mtimes(Lam[k], ca.mtimes(E, ca.DM(delta))) if np.any(delta) else zero3
                a = ca.mtimes(Lam[k], g)
                if fr > 0.0:
                    Qk = Qk + fr * (ca.mtimes(Gf.T, ca.mtimes(LkT, m + ca.cross(d, f)))
                                    + sigma * st[k] * ca.mtimes(Dgf.T, ca.mtimes(LkT, f)))
                    Qek = Qek + fr * ca.dot(a, f)
                M = M + m + ca.cross(sigma * st[k] * a + d, f)
                F = F + f
            if cut is not None and k > 0:
                unit = ("force", id(self), k)
                F, M = cut(F, "force", unit), cut(M, "force", unit)
            Qth[k], Qe[k] = Qk, Qek
        Q = [None] * self.n
        for mo in self.motions:
            for k in range(n):
                if mo == "axial":
                    Q[self._index(mo, k)] = Qe[k]
                else:
                    axis, sign = _AXIS[mo]
                    Q[self._index(mo, k)] = sign * Qth[k][axis]
        return ca.vertcat(*Q)

    def element_of(self, s: float) -> tuple[int, float]:
        """(element, sigma) of span station s (the last element holds the tip)."""
        k = int(np.clip(np.searchsorted(self.s, s, side="right") - 1, 0, self.n_elements - 1))
        return k, float(s - self.s[k])

    def section(self, chain, s: float):
        """(Lambda(s), p(s)) of eq. (1) at span station s, from ``chain`` (the result of ``chain(q)``)."""
        Lam, p, th, st = chain
        at_node = np.flatnonzero(np.abs(self.s - s) <= 1e-12 * self.s[-1])
        if at_node.size:  # a node: the chain's own frame and position
            return Lam[at_node[0]], p[at_node[0]]
        k, sigma = self.element_of(s)
        E, g = _element(th[k] * (sigma / float(self.s[k + 1] - self.s[k])))
        return ca.mtimes(Lam[k], E), p[k] + sigma * st[k] * ca.mtimes(Lam[k], g)

    def element_rotations(self, q: np.ndarray) -> np.ndarray:
        """The element rotation vectors theta_k (..., n, 3) of coordinates q (..., self.n) in numbers, the
        initial curvature's theta0 included (rotations() in numbers, over any leading axes of samples)."""
        q = np.asarray(q, float)
        th = np.zeros(q.shape[:-1] + (self.n_elements, 3))
        if self.curved:
            th += self.theta0
        for m in self.motions:
            if m in _AXIS:
                axis, sign = _AXIS[m]
                th[..., axis] += sign * q[..., self._index(m, 0):self._index(m, 0) + self.n_elements]
        return th

    def element_stretches(self, q: np.ndarray) -> np.ndarray:
        """1 + epsilon_k (..., n) of coordinates q (..., self.n) in numbers (ones for an inextensible beam)."""
        q = np.asarray(q, float)
        if "axial" not in self.motions:
            return np.ones(q.shape[:-1] + (self.n_elements,))
        i = self._index("axial", 0)
        return 1.0 + q[..., i:i + self.n_elements] / np.diff(self.s)

    def largest_rotation(self, q: np.ndarray) -> float:
        """The largest element rotation |theta_k| (rad) of the coordinates q (numbers)."""
        return float(np.linalg.norm(self.element_rotations(q), axis=-1).max()) if self.n_elements else 0.0

    def node_positions(self, q: np.ndarray) -> np.ndarray:
        """The node positions (n + 1, 3) of eq. (1) in numbers (component frame), by the series of the model's
        kinematics (_element_numbers): what the model's chain computes, for checks against element_chords."""
        th, st, L = self.element_rotations(q), self.element_stretches(q), np.diff(self.s)
        E, g = _element_numbers(th)  # every element at once
        Lam, p = np.eye(3), [np.zeros(3)]
        for k in range(self.n_elements):
            p.append(p[k] + L[k] * st[k] * Lam @ g[k])
            Lam = Lam @ E[k]
        return np.array(p)

    def element_chords(self, q: np.ndarray) -> np.ndarray:
        """|p_k+1 - p_k| (n,) of coordinates q from the closed form of eq. (1) (sin and cos, not the series):
        a constant-strain element is an arc (a helix with twist) whose chord is L_k (1 + epsilon_k) |G(theta_k) e_1|,
        not L_k, once it bends."""
        th, st = self.element_rotations(q), self.element_stretches(q)
        return np.diff(self.s) * np.abs(st) * np.linalg.norm(_mean_tangent_closed(th), axis=-1)

    def undeformed(self, s) -> tuple[np.ndarray, np.ndarray]:
        """(Lambda (P, 3, 3), p (P, 3)) of eq. (1) at q = 0, numbers, component frame: the straight beam, or the
        curved one (theta0)."""
        s = np.atleast_1d(np.asarray(s, float))
        if not self.curved:
            return np.broadcast_to(np.eye(3), (s.size, 3, 3)).copy(), np.column_stack([s, np.zeros((s.size, 2))])
        Lam, p = self._undeformed_nodes
        L = np.diff(self.s)
        out_L, out_p = np.zeros((s.size, 3, 3)), np.zeros((s.size, 3))
        for i, si in enumerate(s):
            k, sigma = self.element_of(si)
            E, g = _element_numbers(self.theta0[k] * (sigma / L[k]))
            out_L[i], out_p[i] = Lam[k] @ E, p[k] + sigma * Lam[k] @ g
        return out_L, out_p

    @functools.cached_property
    def _undeformed_nodes(self) -> tuple[list, list]:
        """The node frames and positions of the curved beam at q = 0 (lists of n + 1 arrays), for undeformed."""
        Lam, p = [np.eye(3)], [np.zeros(3)]
        L = np.diff(self.s)
        for k in range(self.n_elements):
            E, g = _element_numbers(self.theta0[k])
            p.append(p[k] + L[k] * Lam[k] @ g)
            Lam.append(Lam[k] @ E)
        return Lam, p

    def shapes(self, s: np.ndarray, delta: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Linearized at q = 0: displacement (P, 3, n) of the points at offsets ``delta`` (P, 3; straight
        reference section axes) from the elastic axis at stations s, and section rotation (P, 3, n), component
        frame (a curved beam: the jacobians of eq. (1) at theta0, by CasADi)."""
        s = np.atleast_1d(np.asarray(s, float))
        if self.curved:
            return self._curved_shapes(s, delta)
        L = np.diff(self.s)
        frac = np.clip((s[:, None] - self.s[None, :-1]) / L[None], 0.0, 1.0)  # (P, n): rotation share
        rel = s[:, None] - self.s[None, :-1]
        w = np.where(rel <= 0, 0.0, np.where(rel < L, rel**2 / (2 * L), rel - L / 2))  # int_0^s frac
        n = self.n
        R = np.zeros((s.size, 3, n))
        S = np.zeros((s.size, 3, n))
        e1 = np.array([1.0, 0.0, 0.0])
        for m in self.motions:
            cols = slice(self.motions.index(m) * self.n_elements, (self.motions.index(m) + 1) * self.n_elements)
            if m == "axial":  # the elongations carry the points along the span
                S[:, 0, cols] = frac
                continue
            axis, sign = _AXIS[m]
            a = np.zeros(3)
            a[axis] = sign
            R[:, :, cols] = a[None, :, None] * frac[:, None, :]
            S[:, :, cols] = np.cross(a, e1)[None, :, None] * w[:, None, :]
        if delta is not None:
            d = np.broadcast_to(np.asarray(delta, float), (s.size, 3))
            S = S + np.cross(R, d[:, :, None], axis=1)  # phi x delta
        return S, R

    def _curved_shapes(self, s: np.ndarray, delta) -> tuple[np.ndarray, np.ndarray]:
        """shapes() of a curved beam: d(p + Lambda delta)/dq and the rotation vectors phi of [phi x] = dLambda/dq
        Lambda^T at q = 0, in numbers, one element's coordinates at a time (O(P n)): with G the left jacobian of
        the exponential map (module docstring, eq. (2)'s virtual rotation and displacement), a rotation
        coordinate of element e (material axis a) turns every section outboard of node e + 1 by phi = Lambda_e
        G(theta0_e) a and moves its point by L_e Lambda_e Dg(theta0_e) a + phi x (p - p_e+1); inside element e,
        at sigma = f L_e, phi = f Lambda_e G(f theta0_e) a and dp = f sigma Lambda_e Dg(f theta0_e) a. An
        elongation e_e carries the outboard points by Lambda_e g(theta0_e) and those inside by f Lambda_e
        g(f theta0_e). Equal (to rounding, 1e-15) to CasADi's jacobian of eq. (1)'s chain."""
        d = np.zeros((s.size, 3)) if delta is None else np.broadcast_to(np.asarray(delta, float), (s.size, 3))
        ne, L = self.n_elements, np.diff(self.s)
        E, g, G, Dg = _element_jacobians(self.theta0)
        Lam, p = [np.eye(3)], [np.zeros(3)]
        for k in range(ne):
            p.append(p[k] + L[k] * Lam[k] @ g[k])
            Lam.append(Lam[k] @ E[k])
        # each point: the element it is in (k, fraction f; f = 0 at a node, which the chain gives exactly)
        k_pt, f_pt = np.zeros(s.size, int), np.zeros(s.size)
        for i, si in enumerate(s):
            at_node = np.flatnonzero(np.abs(self.s - si) <= 1e-12 * self.s[-1])
            if at_node.size:
                k_pt[i] = at_node[0]
            else:
                k, sigma = self.element_of(float(si))
                k_pt[i], f_pt[i] = k, sigma / float(L[k])
        inner = f_pt > 0.0
        ki = np.minimum(k_pt, ne - 1)
        Ef, gf, Gf, Dgf = _element_jacobians(self.theta0[ki] * f_pt[:, None])
        Lam_k, p_k = np.array(Lam)[k_pt], np.array(p)[k_pt]
        Lam_s = np.where(inner[:, None, None], Lam_k @ Ef, Lam_k)
        p_s = np.where(inner[:, None], p_k + (f_pt * L[ki])[:, None] * np.einsum("pij,pj->pi", Lam_k, gf), p_k)
        arm = np.einsum("pij,pj->pi", Lam_s, d)  # Lambda delta
        S, R = np.zeros((s.size, 3, self.n)), np.zeros((s.size, 3, self.n))
        for m in self.motions:
            for e in range(ne):
                j = self._index(m, e)
                out = k_pt > e  # outboard of node e + 1 (or at it)
                here = inner & (k_pt == e)
                sig = f_pt[here] * L[e]
                if m == "axial":
                    S[out, :, j] = Lam[e] @ g[e]
                    S[here, :, j] = f_pt[here, None] * np.einsum("ij,pj->pi", Lam[e], gf[here])
                    continue
                axis, sign = _AXIS[m]
                phi = sign * Lam[e] @ G[e][:, axis]
                R[out, :, j] = phi
                S[out, :, j] = sign * L[e] * Lam[e] @ Dg[e][:, axis] + np.cross(phi, p_s[out] - p[e + 1])
                R[here, :, j] = sign * f_pt[here, None] * np.einsum("ij,pj->pi", Lam[e], Gf[here][:, :, axis])
                S[here, :, j] = sign * (f_pt[here] * sig)[:, None] * np.einsum("ij,pj->pi", Lam[e], Dgf[here][:, :, axis])
        S += np.cross(R, arm[:, :, None], axis=1)  # dLambda delta = phi x Lambda delta
        return S, R

def _element_numbers(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """_element's (E(t), G(t) e_1) in numbers (numpy), by the same series, for one rotation vector t (3,) or
    many (..., 3): (..., 3, 3) and (..., 3)."""
    t = np.asarray(t, float)
    t2 = np.einsum("...i,...i->...", t, t)
    S = skews(t)
    S2 = S @ S
    c1, c2, c3 = (np.asarray(_series(t2, k))[..., None] for k in (1, 2, 3))
    E = np.eye(3) + c1[..., None] * S + c2[..., None] * S2
    e1 = np.zeros(t.shape)
    e1[..., 0] = 1.0
    g = e1 + c2 * S[..., :, 0] + c3 * S2[..., :, 0]
    return E, g


def _element_jacobians(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """element_function's (E, g, G, Dg) in numbers (numpy, the same series) for rotation vectors t (..., 3):
    (..., 3, 3), (..., 3), (..., 3, 3), (..., 3, 3)."""
    t = np.asarray(t, float)
    x = np.einsum("...i,...i->...", t, t)
    z = np.zeros_like(x)
    S = skews(t)
    S2 = S @ S
    c = [np.asarray(_series(x, k))[..., None] for k in (1, 2, 3)]
    c_1 = [np.asarray(_series_derivative(x, k, 1))[..., None] for k in (1, 2, 3)]
    eye = np.eye(3)
    e1 = np.zeros(t.shape)
    e1[..., 0] = 1.0
    cross_e1 = np.stack([z, t[..., 2], -t[..., 1]], -1)  # t x e_1
    E = eye + c[0][..., None] * S + c[1][..., None] * S2
    G = eye + c[1][..., None] * S + c[2][..., None] * S2
    g = c[0] * e1 + c[1] * cross_e1 + c[2] * t[..., :1] * t
    X1 = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
    Dg = (2 * (c_1[0] * e1 + c_1[1] * cross_e1 + c_1[2] * t[..., :1] * t)[..., :, None] * t[..., None, :]
          + c[1][..., None] * X1 + c[2][..., None] * (t[..., :, None] * e1[..., None, :] + t[..., :1, None] * eye))
    return E, g, G, Dg


def _mean_tangent_closed(t: np.ndarray) -> np.ndarray:
    """G(t) e_1 = c1 e_1 + c2 (t x e_1) + c3 t_1 t for rotation vectors t (..., 3), with c1 = sin|t|/|t|,
    c2 = (1 - cos|t|)/|t|^2, c3 = (|t| - sin|t|)/|t|^3 in closed form (valid at any angle), their series below
    0.5 rad (where the closed forms lose digits to cancellation and the series are exact to 1e-17)."""
    t = np.asarray(t, float)
    t2 = np.einsum("...i,...i->...", t, t)
    a = np.sqrt(t2)
    small = a < 0.5
    with np.errstate(divide="ignore", invalid="ignore"):
        c1 = np.where(small, _series(t2, 1), np.sin(a) / a)
        c2 = np.where(small, _series(t2, 2), (1.0 - np.cos(a)) / t2)
        c3 = np.where(small, _series(t2, 3), (a - np.sin(a)) / (a * t2))
    cross_e1 = np.stack([np.zeros_like(a), t[..., 2], -t[..., 1]], axis=-1)  # t x e_1
    e1 = np.zeros_like(t)
    e1[..., 0] = 1.0
    return c1[..., None] * e1 + c2[..., None] * cross_e1 + (c3 * t[..., 0])[..., None] * t
