"""Mirror symmetry about the body x-z plane: the operator P with P x = the mirror image of state x.

Rigid states: y, phi, psi, v, p, r change sign. Elastic coordinates: P_q maps the displacement field of
the aircraft to its mirror image, found by least squares over sample points of every component and of
its mirror component (a right wing and its left twin, or the fuselage and the fin onto themselves):
B(p') P_q = M B(p) for the displacements and R(p') P_q = -M R(p) for the rotations (pseudo-vectors),
M = diag(1, -1, 1). The aerodynamic parts' states follow theirs (strips: a lag state follows its strip's mirror
strip, with the sign of the angle of attack).
A geometrically asymmetric aircraft has no operator (None), and so has one whose engine rotors' angular
momenta are not mirror images (a pseudo-vector h mirrors to -M h: a rotor's twin spins the other way; two
co-rotating rotors couple the symmetric and antisymmetric motions gyroscopically).
"""

from __future__ import annotations

import numpy as np

from ..linear.symmetry import MIRROR

RIGID_SIGNS = np.array([1, -1, 1, -1, 1, -1, 1, -1, 1, -1, 1, -1], float)


def _mirror_component(model, name: str) -> str | None:
    st = model.structure
    cs = st.component(name)
    target_root = MIRROR @ cs.root
    target_e1 = MIRROR @ cs.frame[:, 0]
    for other in st.components:
        if np.allclose(other.root, target_root, atol=1e-9) and np.allclose(other.frame[:, 0], target_e1, atol=1e-9):
            a, b = cs.component, other.component
            same = [(x.s, x.EI_flap, x.GJ, x.m, x.chord) for x in a.stations] == \
                   [(x.s, x.EI_flap, x.GJ, x.m, x.chord) for x in b.stations]
            if same and a.n_dof == b.n_dof and (a.parent is None) == (b.parent is None):
                return other.component.name
    return None


def _rotors_mirror(model) -> bool:
    """Every engine with a rotor angular momentum h a has a twin at the mirror place with h' a' = -M h a."""
    engines = model.spec.engines
    for e in engines:
        if e.rotor_angular_momentum == 0.0:
            continue
        twin_comp = e.component if e.component is None else _mirror_component(model, e.component)
        if e.component is not None and twin_comp is None:
            return False
        if not any(t.component == twin_comp and np.isclose(t.s, e.s, atol=1e-9)
                   and np.allclose(t.offset, MIRROR @ e.offset, atol=1e-9)
                   and np.allclose(t.rotor_angular_momentum * t.thrust_axis,
                                   -MIRROR @ (e.rotor_angular_momentum * e.thrust_axis), atol=1e-9)
                   for t in engines):
            return False
    return True


def mirror_operator(model, tol: float = 1e-8) -> np.ndarray | None:
    lay, st = model.layout, model.structure
    if not _rotors_mirror(model):
        return None
    P = np.zeros((lay.n, lay.n))
    P[lay.rigid, lay.rigid] = RIGID_SIGNS
    if st.n_q:
        rows_src, rows_dst = [], []
        for cs in st.components:
            twin = _mirror_component(model, cs.component.name)
            if twin is None:
                return None
            c = cs.component
            s = np.linspace(0.05, 1.0, 2 * c.n_dof + 3) * c.length
            extra = cs.part.mirror_stations(c)  # an exact beam: every element's midpoint (short root elements)
            if extra.size:
                s = np.concatenate([s, extra])
            for d2, d3 in ((0.0, 0.0), (0.3, 0.0), (0.0, 0.3)):
                delta = np.tile([0.0, d2, d3], (s.size, 1))
                src = st.points(c.name, s, delta)
                tcs = st.component(twin)
                body = MIRROR @ (cs.root[:, None] + cs.frame @ (np.column_stack([s, delta[:, 1:]]).T))
                d_twin = tcs.frame.T @ (body - tcs.root[:, None])
                dst = st.points(twin, d_twin[0], np.column_stack([np.zeros(s.size), d_twin[1], d_twin[2]]))
                rows_src += [np.einsum("ij,pjn->pin", MIRROR, src.B), -np.einsum("ij,pjn->pin", MIRROR, src.R)]
                rows_dst += [dst.B, dst.R]
        A = np.concatenate(rows_dst).reshape(-1, st.n_q)
        b = np.concatenate(rows_src).reshape(-1, st.n_q)
        Pq = _signed_permutation(A, b)
        if Pq is None:
            Pq = _block_lstsq(A, b)
        if np.linalg.norm(A @ Pq - b) > tol * max(1.0, np.linalg.norm(b)):
            return None
        Pq[np.abs(Pq) < 1e-12] = 0.0
        near = np.abs(np.abs(Pq) - 1.0) < 1e-9
        Pq[near] = np.sign(Pq[near])  # twins with equal shapes: a signed permutation, exactly
        q, qd = lay.groups["q"], lay.groups["qd"]
        P[np.ix_(q, q)] = Pq
        P[np.ix_(qd, qd)] = Pq
    for part in model.aero_parts:  # their states (strips: lag states follow their strip's mirror strip)
        part.mirror_states(P, lay, lambda name: _mirror_component(model, name), st)
    return P


def _signed_permutation(A: np.ndarray, b: np.ndarray, rtol: float = 1e-13) -> np.ndarray | None:
    """The signed permutation X (X[k, j] = +-1, one per column) with A X = b to rounding (every column of b is one
    column of A or its negative, within ``rtol`` of its norm), or None: the mirror operator of twins modelled alike
    (an exact beam and its mirror, equal modal shapes), found by matching columns instead of a least-squares solve
    (at 200 elements per wing of the flying wing 10 s of the setup's 40). Where A has full column rank the
    least-squares solution is then X itself, which the rounding the caller applies to lstsq's solution would give.
    Columns are matched by a fixed random projection of their rows (deterministic) and each match checked on the
    whole column; any column without exactly one match gives None."""
    m, n = A.shape
    if b.shape != (m, n) or n == 0:
        return None
    w = np.random.default_rng(12345).standard_normal(m)
    ka, kb = w @ A, w @ b
    scale = np.abs(A).sum(axis=0)
    order = np.argsort(np.abs(ka), kind="stable")
    sa = np.abs(ka)[order]
    X = np.zeros((n, n))
    used = np.zeros(n, bool)
    for j in range(n):
        col = b[:, j]
        norm = np.linalg.norm(col)
        if norm == 0.0:
            continue  # a column of b that is zero: X's column stays zero (A X = 0 there)
        target = abs(kb[j])
        lo = np.searchsorted(sa, target - 1e-9 * (1.0 + target), "left")
        hi = np.searchsorted(sa, target + 1e-9 * (1.0 + target), "right")
        hits = []
        for k in order[lo:hi]:
            for sign in (1.0, -1.0):
                if np.linalg.norm(sign * A[:, k] - col) <= rtol * norm:
                    hits.append((k, sign))
        if len(hits) != 1 or used[hits[0][0]] or scale[hits[0][0]] == 0.0:
            return None
        k, sign = hits[0]
        used[k] = True
        X[k, j] = sign
    return X


def _block_lstsq(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """np.linalg.lstsq(A, b)'s solution, one independent block at a time: the columns of A fall into groups that
    no row of A couples (the coordinates of components that move apart: two wings on the body), and the least
    squares problem, its minimum-norm solution included, is the sum of theirs (a dense solve of the whole would
    cost the cube of the elements: 2.7 s at 100 elements per wing of the flying wing)."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    nz = A != 0.0
    rows, cols = np.nonzero(nz)
    m, n = A.shape
    # rows and columns as one graph: row i is node n + i, joined to the columns it reads
    graph = csr_matrix((np.ones(rows.size), (cols, n + rows)), shape=(n + m, n + m))
    n_blocks, label = connected_components(graph, directed=False)
    X = np.zeros((n, b.shape[1]))
    col_label, row_label = label[:n], label[n:]
    for k in np.unique(col_label):
        c = np.flatnonzero(col_label == k)
        r = np.flatnonzero(row_label == k)
        if r.size:
            X[c], *_ = np.linalg.lstsq(A[np.ix_(r, c)], b[r], rcond=None)
    return X
