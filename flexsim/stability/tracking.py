"""One mode tracker for every method: the modal assurance criterion in the mass metric plus an optimal
assignment.

MAC_ij = |a_i^H W b_j|^2 / ((a_i^H W a_i)(b_j^H W b_j)) with W the linear model's mass metric (Allemang's
criterion with a mass weighting); the cost of continuing root i by root j is (1 - MAC_ij) + w d_ij with the
relative eigenvalue distance d_ij = |l_i - l_j| / (|l_i| + |l_j|), and the assignment that minimizes the total
cost is found by scipy.optimize.linear_sum_assignment (never by sorting by frequency). The same cost picks
the one root that continues a reference root (refinement, p-k's k iteration) and, without the distance term,
pairs aeroelastic with structural modes.
"""

from __future__ import annotations

import numpy as np
from scipy import sparse

# linear_sum_assignment is scipy.optimize's compiled module alone (numerics.optimal_assignment), taken where an
# assignment is made: the package's import costs about 0.2 s of CPU (it loads linprog, scipy.fft and scipy.special),
# which no step needs for an assignment.

DISTANCE_WEIGHT = 2.0


def mac(a: np.ndarray, b: np.ndarray, W: np.ndarray | None = None, Wa: np.ndarray | None = None,
        Wb: np.ndarray | None = None) -> np.ndarray:
    """MAC matrix (columns of a against columns of b) in the metric W (identity if None); Wa, Wb: W @ a and W @ b
    where they are known already."""
    a = a[:, None] if a.ndim == 1 else a
    b = b[:, None] if b.ndim == 1 else b
    if Wb is None:
        Wb = b if W is None else W @ b
    if Wa is None:
        Wa = a if W is None else W @ a
    num = np.abs(a.conj().T @ Wb) ** 2
    na = np.real(np.einsum("ij,ij->j", a.conj(), Wa))
    nb = np.real(np.einsum("ij,ij->j", b.conj(), Wb))
    den = np.outer(na, nb)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
    return np.clip(out, 0.0, 1.0)


def distance(la: np.ndarray, lb: np.ndarray) -> np.ndarray:
    la, lb = np.atleast_1d(la)[:, None], np.atleast_1d(lb)[None, :]
    return np.abs(la - lb) / (np.abs(la) + np.abs(lb) + 1e-9)


def cost(prev_values, prev_vectors, values, vectors, W=None, distance_weight: float = DISTANCE_WEIGHT,
         W_prev=None, W_cur=None) -> np.ndarray:
    c = 1.0 - mac(prev_vectors, vectors, W, W_prev, W_cur)
    if distance_weight:
        c = c + distance_weight * distance(prev_values, values)
    return c


def assign(prev_values, prev_vectors, values, vectors, W=None, distance_weight: float = DISTANCE_WEIGHT,
           W_prev=None, W_cur=None) -> np.ndarray:
    """perm such that root perm[i] of (values, vectors) continues root i of the previous set (W_prev, W_cur: the
    weighted vectors W @ vectors where they are known)."""
    from ..numerics import optimal_assignment as linear_sum_assignment

    c = cost(prev_values, prev_vectors, values, vectors, W, distance_weight, W_prev, W_cur)
    _, cols = linear_sum_assignment(c)
    return _canonical(cols, np.asarray(prev_values), np.asarray(values))


def conjugates(values: np.ndarray) -> np.ndarray:
    """The index of each value's complex conjugate among ``values`` (equal to the bit, as a real eigenproblem
    gives its pairs), the value's own index where it is real or has none."""
    where = {complex(v): i for i, v in enumerate(values)}
    return np.array([where.get(complex(v).conjugate(), i) if v.imag != 0 else i for i, v in enumerate(values)])


def _canonical(cols: np.ndarray, prev_values: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Of the optimal assignments that mirror images give (conjugating the roots of a group of rows and of their
    targets, both closed under conjugation: the cost is unchanged, MAC and distance being the same for conjugated
    roots and vectors), the one that sends each group's first row where they differ to the root of larger Im (then
    Re). Where they differ (real roots coalescing into a pair, a pair splitting onto two), which one
    linear_sum_assignment returns depends on the rounding of the costs alone (exactly tied totals); this choice
    does not, and is made for each group apart (rows linked by conjugation, of their roots or of their targets):
    two pairs splitting at one step are two independent ties, not one."""
    cp, cv = conjugates(prev_values), conjugates(values)
    mirrored = cv[cols[cp]]
    if np.array_equal(mirrored, cols):
        return cols
    parent = list(range(cols.size))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    row_of = {int(t): i for i, t in enumerate(cols)}
    for i in range(cols.size):
        for k in (int(cp[i]), row_of.get(int(cv[cols[i]]))):
            if k is not None and root(k) != root(i):
                parent[root(k)] = root(i)
    groups = np.array([root(i) for i in range(cols.size)])
    out = cols.copy()
    for g in np.unique(groups):
        rows = np.flatnonzero(groups == g)
        differ = rows[mirrored[rows] != cols[rows]]
        if differ.size:
            a, b = values[cols[differ[0]]], values[mirrored[differ[0]]]
            if (b.imag, b.real) > (a.imag, a.real):
                out[rows] = mirrored[rows]
    return out


def follow(ref_value: complex, ref_vector: np.ndarray, values, vectors, W=None, candidates=None,
           distance_weight: float = DISTANCE_WEIGHT) -> int:
    """Index of the root that continues (ref_value, ref_vector), among ``candidates`` (indices) if given."""
    idx = np.arange(np.size(values)) if candidates is None else np.asarray(candidates, int)
    c = cost(np.array([ref_value]), ref_vector[:, None], np.asarray(values)[idx], vectors[:, idx], W, distance_weight)
    return int(idx[int(np.argmin(c[0]))])


def _weighted(W, V: np.ndarray) -> np.ndarray:
    """W @ V; for a real sparse W and a complex V (n, k) through V's real view: the same numbers (the sparse
    product sums each row's terms in the same order for either), one real product instead of a complex one."""
    if not (sparse.issparse(W) and not np.iscomplexobj(W.data) and V.dtype == np.complex128 and V.ndim == 2):
        return W @ V
    V = np.ascontiguousarray(V)
    return (W @ V.view(float)).view(complex)


def costs_each(ref_values: np.ndarray, ref_vectors: np.ndarray, values: np.ndarray, vectors: np.ndarray, W=None,
               distance_weight: float = DISTANCE_WEIGHT) -> np.ndarray:
    """The cost of continuing reference root i by each root of its own problem i, for m problems at once:
    ref_values (m,), ref_vectors (n, m); values (m, r), vectors (m, n, r); (m, r)."""
    m, n, r = vectors.shape
    Wref = ref_vectors if W is None else _weighted(W, ref_vectors)  # (n, m); W symmetric: a^H W b = (W a)^H b
    Wv = vectors if W is None else _weighted(W, vectors.transpose(1, 0, 2).reshape(n, m * r)).reshape(
        n, m, r).transpose(1, 0, 2)
    num = np.abs(np.einsum("im,mik->mk", Wref.conj(), vectors)) ** 2
    na = np.real(np.einsum("im,im->m", ref_vectors.conj(), Wref))
    nb = np.real(np.einsum("mik,mik->mk", vectors.conj(), Wv))
    return _mac_distance_cost(num, na[:, None] * nb, ref_values, values, distance_weight)


def _mac_distance_cost(num, den, ref_values, values, distance_weight: float) -> np.ndarray:
    """``cost``'s terms from the MAC's numerator and denominator: 1 - MAC (0 where den = 0) plus the weighted
    relative distance of ref_values (m,) to values ((m, r) or (1, r)); (m, r)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        mac_ = np.clip(np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0), 0.0, 1.0)
    c = 1.0 - mac_
    if distance_weight:
        c = c + distance_weight * np.abs(ref_values[:, None] - values) / (
            np.abs(ref_values[:, None]) + np.abs(values) + 1e-9)
    return c


def cost_floor(ref_values: np.ndarray, centers: np.ndarray, radii: np.ndarray,
               distance_weight: float = DISTANCE_WEIGHT) -> np.ndarray:
    """The lowest cost (``cost``) that any root l in the disc |l - centers| <= radii can have as the continuation
    of ref_values: the MAC term is at least 0 and the distance at least (|l_ref - c| - r) / (|l_ref| + |c| + r).
    ref_values (m,), centers and radii (m, k); (m, k)."""
    ref = np.asarray(ref_values)[:, None]
    return distance_weight * np.maximum(np.abs(ref - centers) - radii, 0.0) / (
        np.abs(ref) + np.abs(centers) + radii + 1e-9)


def follow_each(ref_values: np.ndarray, ref_vectors: np.ndarray, values: np.ndarray, vectors: np.ndarray, W=None,
                candidates: np.ndarray | None = None, distance_weight: float = DISTANCE_WEIGHT) -> np.ndarray:
    """``follow`` for m independent problems at once (p-k's modes, each with its own eigenproblem): the index
    in each problem's roots of the one that continues its reference root, by the same cost.

    ref_values (m,), ref_vectors (n, m); values (m, n_roots), vectors (m, n, n_roots); candidates (m, n_roots)
    booleans (None: all)."""
    m, n, r = vectors.shape
    candidates = None if candidates is None else np.asarray(candidates, bool)
    if candidates is None or m == 0 or r == 0 or 4 * candidates.sum(axis=1).max() > 3 * r:
        c = costs_each(ref_values, ref_vectors, values, vectors, W, distance_weight)
        return np.argmin(c if candidates is None else np.where(candidates, c, np.inf), axis=1)
    # the costs of the candidates only (each cost is its own pair's: the same numbers), each problem's candidates
    # first in their order, so that the first of equal lowest costs is the same root
    order = np.argsort(~candidates, axis=1, kind="stable")[:, :max(int(candidates.sum(axis=1).max()), 1)]
    c = costs_each(ref_values, ref_vectors, np.take_along_axis(values, order, 1),
                   np.take_along_axis(vectors, order[:, None, :], 2), W, distance_weight)
    c = np.where(np.take_along_axis(candidates, order, 1), c, np.inf)
    return order[np.arange(m), np.argmin(c, axis=1)]


def follow_shared(ref_values: np.ndarray, ref_vectors: np.ndarray, values: np.ndarray, vectors: np.ndarray, W=None,
                  candidates: np.ndarray | None = None, distance_weight: float = DISTANCE_WEIGHT) -> np.ndarray:
    """``follow_each`` for m reference roots among the roots of ONE problem (values (r,), vectors (n, r)), by the
    same cost (MAC and distance), with W applied to the shared vectors once: ref_values (m,), ref_vectors (n, m),
    candidates (m, r) booleans (None: all); the index of each reference's continuation (m,). (Its sums are
    ordered as matrix products, not as ``costs_each``'s: equal costs to rounding.)"""
    Wv = vectors if W is None else _weighted(W, vectors)  # (n, r); W symmetric: a^H W b = (W a)^H b
    num = np.abs(ref_vectors.conj().T @ Wv) ** 2  # (m, r)
    na = np.real(np.einsum("im,im->m", ref_vectors.conj(), ref_vectors if W is None else _weighted(W, ref_vectors)))
    nb = np.real(np.einsum("ik,ik->k", vectors.conj(), Wv))
    c = _mac_distance_cost(num, na[:, None] * nb[None, :], ref_values, values[None, :], distance_weight)
    return np.argmin(c if candidates is None else np.where(candidates, c, np.inf), axis=1)


def pair(a_vectors, b_vectors, W=None) -> tuple[dict[int, int], np.ndarray]:
    """Optimal one-to-one pairing of the columns of a with those of b by MAC alone: ({i: j}, MAC matrix)."""
    from ..numerics import optimal_assignment as linear_sum_assignment

    m = mac(a_vectors, b_vectors, W)
    rows, cols = linear_sum_assignment(1.0 - m)
    return dict(zip(rows.tolist(), cols.tolist())), m
