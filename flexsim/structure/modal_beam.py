"""The modal beam (``beam = "modal"``, the default): a component's elastic state q = [flap (n_flap), chord (n_chord),
torsion (n_torsion)] on Galerkin shapes (shapes.py). In the component frame (e1 span, e2 forward chord, e3 = e1 x
e2) the elastic-axis point at span s moves by u(s) = Phi_t(s) q and the section rotates by phi(s) = Phi_r(s) q
(small rotations), with

    Phi_t = e2 Phi_v + e3 Phi_w,     Phi_r = e1 Psi - e2 Phi_w' + e3 Phi_v'

so a material point at offset delta from the elastic axis moves by S(s, delta) q = (Phi_t - [delta x] Phi_r) q:
linear kinematics, r = a + B q, a vector fixed in the section turns into v + (R q) x v (Meirovitch & Tuzcu 2004).
Stiffness K = int EI_flap Phi_w''^2 + EI_chord Phi_v''^2 + GJ Psi'^2 + k_flap Phi_w^2 + k_torsion Psi^2 ds; the
distributed mass at Gauss points of the section CG."""

from __future__ import annotations

import casadi as ca
import numpy as np

from .part import ComponentShapes, Dof, MassPoints, Point, RangeCheck, StructurePart, dm, skew_sx
from .sections import gauss_points, interpolate_stations
from .shapes import bending_shapes, torsion_shapes
from .strain_beam import SectionState

_STATIONS = 21  # span stations of its deflection (as the static shapes report it)


class ModalBeam(StructurePart):
    key = "modal"
    linear_kinematics = True

    # ---------------------------------------------------------------- numbers
    def dofs(self, c) -> list[Dof]:
        return ([Dof(f"flap{j + 1}", "flap") for j in range(c.n_flap)]
                + [Dof(f"chord{j + 1}", "chord") for j in range(c.n_chord)]
                + [Dof(f"torsion{j + 1}", "torsion") for j in range(c.n_torsion)])

    def shapes(self, c, s: np.ndarray, numbers=None) -> ComponentShapes:
        L, n = c.length, c.n_dof
        phi_t = np.zeros((s.size, 3, n))
        phi_r = np.zeros((s.size, 3, n))
        fam = c.shapes
        w, dw, _ = bending_shapes(fam, c.n_flap, s, L, c.flap_polynomials)
        v, dv, _ = bending_shapes(fam, c.n_chord, s, L, c.chord_polynomials)
        t, _, _ = torsion_shapes(fam, c.n_torsion, s, L, c.torsion_polynomials)
        i0, i1 = c.n_flap, c.n_flap + c.n_chord
        phi_t[:, 2, :i0] = w
        phi_r[:, 1, :i0] = -dw
        phi_t[:, 1, i0:i1] = v
        phi_r[:, 2, i0:i1] = dv
        phi_r[:, 0, i1:] = t
        return ComponentShapes(phi_t, phi_r)

    def stiffness(self, c, n_quad: int) -> np.ndarray:
        xs = np.array([st.s for st in c.stations])
        s, wq = gauss_points(xs, n_quad)
        p = interpolate_stations(c, s)
        L, fam = c.length, c.shapes
        w, _, ddw = bending_shapes(fam, c.n_flap, s, L, c.flap_polynomials)
        _, _, ddv = bending_shapes(fam, c.n_chord, s, L, c.chord_polynomials)
        t, dt, _ = torsion_shapes(fam, c.n_torsion, s, L, c.torsion_polynomials)
        K = np.zeros((c.n_dof, c.n_dof))
        i0, i1 = c.n_flap, c.n_flap + c.n_chord

        def gram(A, weight):
            return A.T @ (A * (weight * wq)[:, None])

        K[:i0, :i0] = gram(ddw, p["EI_flap"]) + gram(w, p["k_flap"])
        K[i0:i1, i0:i1] = gram(ddv, p["EI_chord"])
        K[i1:, i1:] = gram(dt, p["GJ"]) + gram(t, p["k_torsion"])
        return 0.5 * (K + K.T)

    def distributed_mass(self, c, n_quad: int) -> MassPoints:
        xs = np.array([st.s for st in c.stations])
        s, wq = gauss_points(xs, n_quad)
        p = interpolate_stations(c, s)
        sh = self.shapes(c, s)
        delta = np.zeros((s.size, 3))
        delta[:, 1] = -p["cg_offset"]  # aft = -e2
        m = p["m"] * wq
        i_cg = np.maximum(p["I_theta"] - p["m"] * p["cg_offset"] ** 2, 0.0) * wq
        J = np.zeros((s.size, 3, 3))
        J[:, 0, 0] = i_cg  # about the span axis (torsion)
        J[:, 2, 2] = i_cg  # about the section normal (chordwise line of mass)
        rho0 = delta.copy()
        rho0[:, 0] += s
        return MassPoints(m, rho0, sh.point(delta), sh.phi_r, J)

    def problems(self, c, q: np.ndarray, deflection_fraction: float) -> list[str]:
        """Its own elastic displacement (elastic axis, 21 stations) at most ``deflection_fraction`` of its length
        (model/validity.py: the bound at which time runs stop too)."""
        return self.range_check(c).problems(q, deflection_fraction)

    def range_check(self, c) -> RangeCheck:
        s = np.linspace(0.0, c.length, _STATIONS)
        U = self.shapes(c, s).point(np.zeros(3))  # (stations, 3, n): the elastic axis' displacement per q
        name, length = c.name, c.length

        def problems(q: np.ndarray, deflection_fraction: float) -> list[str]:
            d = np.linalg.norm(np.einsum("pan,n->pa", U, q), axis=1)
            k = int(np.argmax(d))
            if d[k] > deflection_fraction * length:
                return [f"{name}: the modal (linear) beam deflects by {d[k]:.4g} m at s = {s[k]:.4g} m, beyond "
                        f"{deflection_fraction:g} of its {length:.4g} m length: outside the linear model's range "
                        "(a large deflection needs beam = \"exact\")"]
            return []

        return RangeCheck(problems)

    # ---------------------------------------------------------------- symbols
    def point(self, pm, name: str, s: float, delta: np.ndarray) -> Point:
        bp = pm.st.points(name, [s], delta[None])
        n = pm.st.n_q
        r = dm(bp.a[0]) + (ca.mtimes(dm(bp.B[0]), pm.q) if n else 0)
        phi = ca.mtimes(dm(bp.R[0]), pm.q) if n else ca.DM.zeros(3)
        return Point(r, bp.a[0], phi, bp.B[0], bp.R[0])

    def section_point(self, pm, name: str, s: float, delta: np.ndarray):
        return self.point(pm, name, s, np.asarray(delta, float)).r

    def carrier_pose(self, pm, name: str, s: float, d: np.ndarray, frame: np.ndarray):
        """Its small rotation and displacement at the point (linear kinematics)."""
        bp = pm.st.points(name, [s], d[None])
        phi = ca.mtimes(dm(bp.R[0]), pm.q)
        return ca.mtimes(ca.DM.eye(3) + skew_sx(phi), dm(frame)), dm(bp.a[0]) + ca.mtimes(dm(bp.B[0]), pm.q)

    def carrier_state(self, pm, name: str, s: float, d: np.ndarray, frame: np.ndarray, qdd, states: dict):
        bp = pm.st.points(name, [s], d[None])
        B, R = dm(bp.B[0]), dm(bp.R[0])
        Lam0 = ca.mtimes(ca.DM.eye(3) + skew_sx(ca.mtimes(R, pm.q)), dm(frame))
        return SectionState(Lam0, dm(bp.a[0]) + ca.mtimes(B, pm.q), ca.mtimes(R, pm.qd), ca.mtimes(R, qdd),
                            ca.mtimes(B, pm.qd), ca.mtimes(B, qdd))

    def take_resultant(self, pm, name: str, s: float, d: np.ndarray, F, M, p0, pending: dict, Q):
        """Through its shapes at the anchor: B^T F + R^T M."""
        bp = pm.st.points(name, [s], d[None])
        return Q + ca.mtimes(dm(bp.B[0]).T, F) + ca.mtimes(dm(bp.R[0]).T, M)

    def tip_motion(self, pm, cs, qc):
        c = cs.component
        up = cs.up_sign * np.array([0.0, 0.0, 1.0])
        nose_axis = np.cross(np.array([0.0, 1.0, 0.0]), up)  # e2 x up in the component frame
        sh = self.shapes(c, np.atleast_1d(np.asarray([c.length], dtype=float)))
        return ca.dot(dm(up @ sh.phi_t[0]), qc), ca.dot(dm(nose_axis @ sh.phi_r[0]), qc)
