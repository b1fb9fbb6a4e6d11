"""The mass matrix M(q) = d2T/dnu2, nu = [V, omega, qd], of a model with exact beams, assembled from its mass
points' velocity maps instead of the symbolic Hessian of the whole kinetic energy (issue 23: that Hessian's build
grows with the cube of the elements: 2.9 s at 45 and 23 s at 100 elements per wing of the flying wing, profiled).

The exact beams' kinetic energy (structure/exact_beam.py) is a sum over their mass points,
T_p = 1/2 m |V + omega x r + v_el|^2 + 1/2 (omega + omega_el)^T J_b (omega + omega_el), J_b = Lambda J Lambda^T,
with the elastic velocities linear in the rates: v_el = B(q) qd, omega_el = R(q) qd. With v = A nu,
A = [I, -[r x], B], and Omega = G nu, G = [0, I, R], the point's part of M is exactly

    M_p = m A^T A + G^T J_b G                                                                                (1)

(the mass-point sum's M: Meirovitch & Tuzcu 2004), so M = the Hessian of the rest of T (the rigid body and the
parts with linear kinematics: closed-form integrals, build.py) plus sum_p M_p; its rigid 6 x 6 block (the mass
and its moments) is the Hessian of the whole T in [V, omega] (O(n) to build, the same numbers as the whole
Hessian's block: a trim's scale). B and R are the velocity maps of
strain_beam.py's eq. (2), which is linear in the rates: along the chain from the root, with the element's frame
Lambda_k, mean tangent a_k = Lambda_k g_k, G_k and Dg_k at theta_k (element_function) and the rates' maps
theta_k' = S_k qd, epsilon_k' = s_k qd,

    Om_{k+1} = Om_k + Lambda_k G_k S_k,    P_{k+1} = P_k + L_k ((1 + epsilon_k)(Om_k x a_k + Lambda_k Dg_k S_k)
                                                              + a_k s_k)                                    (2)

(Om_k, P_k: 3 x n_q, node k's angular and linear velocity per unit rate, component axes; a point inside an
element takes the part f = sigma / L_k of it, at f theta_k), and a point at offset d = Lambda delta moves with
P + Om x d. The q-dependent numbers (frames, G, Dg: O(n) expressions) are one SX function; (2) and the products (1)
are dense MX matrix products of O(n^2) numbers. A beam whose root rides on another component (its root's rates
are its parent's) takes its maps from the velocities themselves at the unit rates (they are linear in qd: one
SX function of its points' velocities, ``map``ped over the rates it reads). The same M as the Hessian up to
rounding (tests/test_mass_matrix.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class BeamChain:
    """What eq. (2) needs of one exact beam whose root is fixed on the body: its elements (strain_beam.StrainBeam),
    its columns of q, its component frame and its points' (span station, offset) in the component frame."""

    beam: object
    cols: np.ndarray
    frame: np.ndarray
    points: tuple[tuple[float, tuple[float, float, float]], ...]


@dataclass(frozen=True)
class MassKinematics:
    """The mass points of the parts whose kinetic energy is a sum over them (exact beams), by component: ``m``
    (P,), ``J`` (P, 3, 3) rotary inertias in the undeformed body axes, ``groups`` the points' slices of one
    component each, ``chains`` each group's BeamChain (None: its maps from the velocities, module docstring), and
    their expressions in x (body axes, one column per point): r (3, P), the section rotation (9, P, column major),
    v_el and omega_el (3, P each, linear in qd)."""

    m: np.ndarray
    J: np.ndarray
    groups: tuple[slice, ...]
    chains: tuple[BeamChain | None, ...]
    r: ca.SX
    rotation: ca.SX
    velocity: ca.SX
    angular_velocity: ca.SX


def beam_chain(st, name: str, points) -> BeamChain | None:
    """The BeamChain of component ``name`` of the AircraftStructure ``st`` for ``points`` ((s, delta) each), or None
    where eq. (2) does not apply as written: not an exact beam, or its root rides on another component."""
    from ..structure.strain_beam import StrainBeam

    cs = st.component(name)
    if cs.component.parent is not None or not isinstance(cs.numbers, StrainBeam):
        return None
    cols = st.cols(name)
    return BeamChain(cs.numbers, np.arange(cols.start, cols.stop), np.asarray(cs.frame, float),
                     tuple((float(s), tuple(float(d) for d in delta)) for s, delta in points))


def position_jacobian_function(x: ca.SX, r: ca.SX, q_index: np.ndarray, chains: list[BeamChain]) -> ca.Function:
    """x -> (r, dr/dq) of material points of exact beams fixed on the body, r (3, P) their positions (expressions)
    in the order of the chains' points: dr/dq is the points' velocity map B of eq. (2) (d r / dt = B qd), placed
    in the beams' columns of q."""
    X = ca.MX.sym("x", x.sparsity())
    n_q = int(q_index.size)
    rows = []
    for chain in chains:
        B, _ = _chain_maps(x, X, chain, q_index)
        S = ca.DM(ca.Sparsity.triplet(chain.cols.size, n_q, list(range(chain.cols.size)), chain.cols.tolist()), 1.0)
        rows.append(ca.densify(ca.mtimes(B, S)))
    r_val = ca.Function("section_points", [x], [r])(X)
    return ca.Function("section_point_jacobians", [X], [r_val, ca.vertcat(*rows)], ["x"], ["r", "dr_dq"])


def mass_kinematics_of(terms: list[list]) -> tuple[np.ndarray, np.ndarray, tuple[slice, ...], list]:
    """(m, J, groups, [r, rotation, velocity, angular velocity] as (3 or 9, P) expressions) from each component's
    StructurePart.mass_kinematics terms."""
    m, J, groups, cols, at = [], [], [], [[], [], [], []], 0
    for comp in terms:
        if not comp:
            continue
        groups.append(slice(at, at + len(comp)))
        at += len(comp)
        for mi, Ji, r, rot, v, om, _ in comp:
            m.append(float(mi))
            J.append(np.asarray(Ji, float))
            for k, e in enumerate((r, ca.reshape(ca.SX(rot), 9, 1), v, om)):
                cols[k].append(ca.SX(e))
    exprs = [ca.horzcat(*c) for c in cols] if at else [ca.SX(n, 0) for n in (3, 9, 3, 3)]
    return np.asarray(m, float), np.asarray(J, float).reshape(-1, 3, 3), tuple(groups), exprs


def _chain_maps(x: ca.SX, X: ca.MX, chain: BeamChain, q_index: np.ndarray):
    """(B, R) (3P x N each, MX) of eq. (2) for the beam ``chain`` at X, N = its columns of q (``q_index``: the
    entries of x that are q)."""
    from ..structure.strain_beam import element_function

    beam, n = chain.beam, chain.beam.n_elements
    L = np.diff(beam.s)
    qc = x[q_index[chain.cols].tolist()]
    local = element_function()
    th, st = beam.rotations(qc), beam.stretches(qc)
    z = ca.DM.zeros(3)
    where = [beam.element_of(s) for s, _ in chain.points]
    at_node = [bool(np.any(np.abs(beam.s - s) <= 1e-12 * beam.s[-1])) for s, _ in chain.points]
    # the numbers of eq. (2) (SX, O(n)): per element Lambda_k G_k, Lambda_k Dg_k, a_k, 1 + epsilon_k; per point
    # inside an element the same at f theta_k (f = sigma / L_k) and its frame Lambda_k E(f theta_k)
    Lam, LG, LD, A, ST = ca.SX.eye(3), [], [], [], []
    frames = []
    for k in range(n):
        E, g, G, Dg, *_ = local(th[k], z, z)
        frames.append(Lam)
        LG.append(ca.mtimes(Lam, G))
        LD.append(ca.mtimes(Lam, Dg))
        A.append(ca.mtimes(Lam, g))
        ST.append(ca.SX(st[k]))
        Lam = ca.mtimes(Lam, E)
    frames.append(Lam)
    pLG, pLD, pA, pF, seen = [], [], [], [], {}
    for (k, sigma), node in zip(where, at_node):
        if node:
            continue
        if (k, sigma) not in seen:
            E, g, G, Dg, *_ = local((sigma / float(L[k])) * th[k], z, z)
            seen[k, sigma] = (ca.mtimes(frames[k], G), ca.mtimes(frames[k], Dg), ca.mtimes(frames[k], g),
                              ca.mtimes(frames[k], E))
        for out, v in zip((pLG, pLD, pA, pF), seen[k, sigma]):
            out.append(v)
    # [a x] (3 x 3 each, for Om x a = -[a x] Om) and the frames' offsets d = Lambda delta of the points
    dvec = [ca.mtimes(frames[kn] if node else pF[j], ca.DM(delta))
            for (s, delta), kn, node, j in _point_places(beam, chain.points, where, at_node)]
    outs = [ca.horzcat(*LG), ca.horzcat(*LD), ca.horzcat(*[_cross_matrix(a) for a in A]), ca.horzcat(*A),
            ca.horzcat(*ST)]
    outs += [ca.horzcat(*v) if v else ca.SX(3, 0) for v in (pLG, pLD, [_cross_matrix(a) for a in pA], pA)]
    outs += [ca.horzcat(*[_cross_matrix(d) for d in dvec])]
    numbers = ca.Function("chain_rate_numbers", [x], outs)(X)
    LGm, LDm, AXm, Am, STm, pLGm, pLDm, pAXm, pAm, DXm = numbers
    # the rates' maps: theta_k' = S_k qd_c, epsilon_k' = s_k qd_c (constants)
    qs = ca.SX.sym("qd", beam.n)
    S = [ca.DM(ca.jacobian(t, qs)) for t in beam.rotations(qs, rates=True)]
    s_ax = [ca.DM(ca.jacobian(ca.SX(e), qs)) if not isinstance(e, float) else ca.DM(1, beam.n)
            for e in beam._stretch_rates(qs)]
    N = beam.n
    Om, P = ca.MX(3, N), ca.MX(3, N)
    nodes = [(Om, P)]
    for k in range(n):
        a = Am[:, k]
        Lw = ca.mtimes(LGm[:, 3 * k:3 * k + 3], S[k])
        Lgd = ca.mtimes(LDm[:, 3 * k:3 * k + 3], S[k])
        P = P + float(L[k]) * (STm[k] * (Lgd - ca.mtimes(AXm[:, 3 * k:3 * k + 3], Om)) + ca.mtimes(a, s_ax[k]))
        Om = Om + Lw
        nodes.append((Om, P))
    Bs, Rs, partial = [], [], {}
    for i, ((s, delta), kn, node, j) in enumerate(_point_places(beam, chain.points, where, at_node)):
        if node:
            Om, P = nodes[kn]
        else:  # a point inside element k: the part f of it (one state per station, whatever the offsets)
            k, sigma = where[i]
            if (k, sigma) not in partial:
                Om0, P0 = nodes[k]
                f = sigma / float(L[k])
                b3 = slice(3 * j, 3 * j + 3)
                partial[k, sigma] = (
                    Om0 + f * ca.mtimes(pLGm[:, b3], S[k]),
                    P0 + sigma * (STm[k] * (f * ca.mtimes(pLDm[:, b3], S[k]) - ca.mtimes(pAXm[:, b3], Om0))
                                  + ca.mtimes(pAm[:, j], s_ax[k])))
            Om, P = partial[k, sigma]
        if np.any(delta):  # P + Om x d
            P = P - ca.mtimes(DXm[:, 3 * i:3 * i + 3], Om)
        Bs.append(P)
        Rs.append(Om)
    C = ca.DM(np.kron(np.eye(len(Bs)), chain.frame))  # to body axes, every point at once
    return ca.mtimes(C, ca.vertcat(*Bs)), ca.mtimes(C, ca.vertcat(*Rs))


def _point_places(beam, points, where, at_node):
    """(point, its node (or None), at a node, its index among the points inside elements) of each point."""
    j, out = 0, []
    for (s, delta), (k, sigma), node in zip(points, where, at_node):
        if node:
            out.append(((s, delta), int(np.flatnonzero(np.abs(beam.s - s) <= 1e-12 * beam.s[-1])[0]), True, None))
        else:
            out.append(((s, delta), None, False, j))
            j += 1
    return out


def _mapped_maps(x: ca.SX, X: ca.MX, vel: ca.SX, qd_index: np.ndarray, cols: np.ndarray, P: int):
    """(B, R) (3P x N, MX) from the points' velocities vel (6, P: v_el over omega_el, linear in qd) at the unit
    rates of q's columns ``cols``."""
    N = int(cols.size)
    f_vel = ca.Function("mass_point_rates", [x], [vel])
    base = ca.MX(X)
    base[qd_index.tolist()] = 0
    unit = ca.DM(ca.Sparsity.triplet(x.numel(), N, qd_index[cols].tolist(), list(range(N))), 1.0)
    Y = f_vel.map(N)(ca.repmat(base, 1, N) + unit)  # (6, P N): call j gives (6, P) at qd = e_cols[j]
    return ca.reshape(Y[0:3, :], 3 * P, N), ca.reshape(Y[3:6, :], 3 * P, N)  # row 3p + a, column j


def mass_matrix_function(x: ca.SX, T: ca.SX, T_rest: ca.SX, nu: ca.SX, q_index: np.ndarray, qd_index: np.ndarray,
                         mk: MassKinematics) -> ca.Function:
    """x -> (T, M): T the whole kinetic energy, M = hessian(T_rest, nu) + sum_p M_p of eq. (1) (module docstring);
    ``q_index``, ``qd_index`` the entries of x that are q and qd (nu's last n_q)."""
    n_q = int(qd_index.size)
    n_nu = 6 + n_q
    X = ca.MX.sym("x", x.sparsity())
    T_val, M = ca.Function("kinetic_rest", [x], [T, ca.hessian(T_rest, nu)[0]])(X)
    M = ca.densify(M)
    rates = ca.vertcat(mk.velocity, mk.angular_velocity)  # (6, P): linear in qd
    qd_of_x = x[qd_index.tolist()]
    for g, chain in zip(mk.groups, mk.chains):
        P = g.stop - g.start
        if chain is not None:
            cols = np.asarray(chain.cols, int)
            Bv, Rw = _chain_maps(x, X, chain, q_index)
        else:
            vel = rates[:, g]
            sp = ca.jacobian_sparsity(ca.vec(vel), qd_of_x)
            cols = np.flatnonzero(np.diff(np.asarray(sp.colind())) > 0)
            if not cols.size:
                continue
            Bv, Rw = _mapped_maps(x, X, vel, qd_index, cols, P)
        m = mk.m[g]
        # the q-dependent numbers of (1) (SX): J_b = Lambda J Lambda^T and m [r x] of each point, side by side,
        # J_b block diagonal, and the (omega, omega) block sum m (|r|^2 I - r r^T) + J_b
        r, rot = mk.r[:, g], mk.rotation[:, g]
        Jb, Cx = [], []
        for k in range(P):
            Lk = ca.reshape(rot[:, k], 3, 3)
            Jb.append(ca.mtimes(ca.mtimes(Lk, ca.DM(mk.J[g][k])), Lk.T))
            Cx.append(m[k] * _cross_matrix(r[:, k]))
        rm = ca.mtimes(r, ca.DM(m))  # sum m r
        rr = ca.mtimes(ca.mtimes(r, ca.diag(ca.DM(m))), r.T)  # sum m r r^T
        Mww = ca.trace(rr) * ca.DM.eye(3) - rr + sum(Jb[1:], Jb[0])
        Jrow, Jblk, Crow, Mvw, Mww = ca.Function("mass_point_numbers", [x], [
            ca.horzcat(*Jb), ca.diagcat(*Jb), ca.horzcat(*Cx), -_cross_matrix(rm), Mww])(X)
        Sm = ca.DM(np.kron(m[None, :], np.eye(3)))  # (3, 3P): sum m B
        Mvq = ca.mtimes(Sm, Bv)
        Mwq = ca.mtimes(Crow, Bv) + ca.mtimes(Jrow, Rw)
        Bm = ca.mtimes(ca.diag(ca.DM(np.sqrt(np.repeat(m, 3)))), Bv)
        Mqq = ca.mtimes(Bm.T, Bm) + ca.mtimes(Rw.T, ca.mtimes(Jblk, Rw))
        blk = ca.blockcat([[float(m.sum()) * ca.DM.eye(3), Mvw, Mvq], [Mvw.T, Mww, Mwq], [Mvq.T, Mwq.T, Mqq]])
        at = np.concatenate([np.arange(6), 6 + cols])
        S = ca.DM(ca.Sparsity.triplet(at.size, n_nu, list(range(at.size)), at.tolist()), 1.0)
        M = M + ca.densify(ca.mtimes(ca.mtimes(S.T, blk), S))
    # exactly symmetric, as the Hessian is (the products above round their two triangles apart); the rigid block
    # (total mass, first and second moments: O(n) to build) as the Hessian of the whole T in [V, omega] gives it,
    # bit for bit the whole Hessian's (a trim scales its equations by M[0, 0])
    M = 0.5 * (M + M.T)
    M[0:6, 0:6] = ca.densify(ca.Function("kinetic_rigid", [x], [ca.hessian(T, nu[0:6])[0]])(X))
    return ca.Function("kinetic", [X], [T_val, M], ["x"], ["T", "M"])


def _cross_matrix(v):
    """[v x] of a 3-vector."""
    return ca.vertcat(ca.horzcat(0, -v[2], v[1]), ca.horzcat(v[2], 0, -v[0]), ca.horzcat(-v[1], v[0], 0))
