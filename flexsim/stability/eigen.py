"""Eigenvalues and eigenvectors of a linear model (the p method's state-space eigenproblem).

With a mirror operator on the model's coordinates (a symmetric aircraft) the symmetric and antisymmetric blocks
are solved apart, so that degenerate pairs (the two wings of a clamped aircraft) come out as clean symmetric and
antisymmetric modes. Where the pencil's projections decouple (E_sa, E_as, J_sa, J_as below DECOUPLED of their
matrices' largest entries: a symmetric aircraft in symmetric flight), the blocks are A_s = E_ss^-1 J_ss and
A_a = E_aa^-1 J_aa, the diagonal blocks of A = E^-1 J in the mirror basis without the rounding of a solve across
the blocks (fine exact beams' E spans many decades: at 45 elements per wing the whole solve couples A's blocks
by 1.5-1.9e-9 of its largest entry where E and J decouple to 1e-17 of theirs). Otherwise the whole state matrix:
its blocks apart where it decouples, one eigenproblem where it does not.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from .. import threads
from ..errors import AnalysisError
from ..numerics import linear_algebra
from ..linear.model import LinearModel


@dataclass
class Eigen:
    values: np.ndarray  # (n,) complex, sorted by |Im| then Re (a tie of the two blocks: symmetric first, sorted_order)
    vectors: np.ndarray  # (n, n) complex, on the linear model's coordinates, unit 2-norm columns
    linear: LinearModel  # what they are eigenpairs of
    _weighted: np.ndarray | None = field(default=None, repr=False, compare=False)

    def full_vectors(self, j=slice(None)) -> np.ndarray:
        """Eigenvectors as full-state vectors of the model (views embed their coordinates)."""
        return self.linear.full_vectors(self.vectors[:, j])

    @property
    def metric(self) -> np.ndarray:
        return self.linear.mass_metric

    def weighted(self) -> np.ndarray:
        """W @ vectors in the mass metric W (computed once: a sweep uses it twice, as the new and the old set)."""
        if self._weighted is None:
            self._weighted = self.metric @ self.vectors
        return self._weighted

    def permuted(self, perm: np.ndarray) -> "Eigen":
        w = self._weighted[:, perm] if self._weighted is not None else None
        return Eigen(self.values[perm], self.vectors[:, perm], self.linear, w)


DECOUPLED = 1e-9  # the sym-anti blocks of a matrix below this fraction of its largest entry: decoupled


def eigen(lin: LinearModel, A: np.ndarray | None = None) -> Eigen:
    """Eigenpairs of the linear model's state matrix (or of ``A`` on its coordinates).

    Independent steps run side by side (flexsim/threads.py, the same numbers bit for bit): the projections of E
    and J, then each block's solve, eigenproblem (LAPACK's dgeev through numpy, which releases the GIL: the same
    routine and workspace as scipy.linalg.eig, so the same numbers) and embedding."""
    blocks = lin.mirror_blocks
    what = f"the eigenvalues of {lin.view} at V = {lin.speed:.6g} m/s"
    if blocks is None:
        A = lin.state_matrix() if A is None else A
        _check_finite(lin, A)
        with linear_algebra(what):
            w, v = sla.eig(A)
        return _sorted(w, v, lin)
    ns = blocks.sym.shape[1]
    T = blocks.basis
    n = T.shape[1]
    parallel = threads.worth(n**3)
    if A is None:
        Et, Jt = threads.concurrently(lambda: _projected(T, lin.E), lambda: _projected(T, lin.J), parallel=parallel)
        if _decoupled(Et, ns) and _decoupled(Jt, ns):
            with linear_algebra(f"the state matrix of {lin.view} at V = {lin.speed:.6g} m/s (E singular)"):
                parts = threads.concurrently(*(lambda a=a, b=b: _pencil_block(lin, Et, Jt, T, a, b)
                                               for a, b in ((0, ns), (ns, n))), parallel=parallel)
            return _joined(parts, lin)
        A = lin.state_matrix()
    _check_finite(lin, A)
    At = _projected(T, A)
    if _decoupled(At, ns):
        with linear_algebra(what):
            parts = threads.concurrently(lambda: _embedded(At[:ns, :ns], T, 0, n),
                                         lambda: _embedded(At[ns:, ns:], T, ns, n), parallel=parallel)
        return _joined(parts, lin)
    with linear_algebra(what):
        w, v = sla.eig(A)
    return _sorted(w, v, lin)


def _joined(parts, lin: LinearModel) -> Eigen:
    """The two blocks' eigenpairs ((values, vectors) symmetric, antisymmetric) as one Eigen in sorted_order."""
    (ws, vs), (wa, va) = parts
    block = np.concatenate([np.zeros(ws.size, int), np.ones(wa.size, int)])
    w = np.concatenate([ws, wa])
    order = sorted_order(w, block)
    return Eigen(w[order], np.concatenate([vs, va], axis=1)[:, order], lin)


def _check_finite(lin: LinearModel, A: np.ndarray) -> None:
    if not np.all(np.isfinite(A)):
        raise AnalysisError(f"state matrix of {lin.view} at V = {lin.speed:.6g} m/s is not finite")


def _pencil_block(lin: LinearModel, Et: np.ndarray, Jt: np.ndarray, T, a: int, b: int):
    """The eigenpairs of the pencil's block a:b (mirror basis; Et, Jt the projections of E and J), from its state
    matrix E_bb^-1 J_bb (numpy's LinAlgError where E_bb is singular), as _embedded gives them."""
    Ab = np.linalg.solve(Et[a:b, a:b], Jt[a:b, a:b]) if b > a else np.zeros((0, 0))
    _check_finite(lin, Ab)
    with linear_algebra(f"the eigenvalues of {lin.view} at V = {lin.speed:.6g} m/s"):
        return _embedded(Ab, T, a, Et.shape[0])


def _eig(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """scipy.linalg.eig(A)'s (values, right vectors) as complex arrays, from numpy.linalg.eig (the same LAPACK
    dgeev, which numpy calls without the GIL)."""
    if not A.shape[0]:
        return np.zeros(0, complex), np.zeros((0, 0), complex)
    if not np.all(np.isfinite(A)):
        raise np.linalg.LinAlgError("the block's state matrix is not finite")
    w, v = np.linalg.eig(A)
    return w.astype(complex, copy=False), v.astype(complex, copy=False)


def _embedded(Ab: np.ndarray, T, a: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The eigenpairs of a block Ab of the state matrix in the mirror basis (its coordinates a:a+m of n), the vectors
    on the linear model's coordinates with unit 2-norm: the columns of (T V / |T V|) with V the block's vectors
    on its rows (zero elsewhere), computed alone (each column of the sparse product and each column's norm is
    its own sum: the same numbers)."""
    w, vb = _eig(Ab)
    v = np.zeros((n, vb.shape[1]), complex)
    v[a:a + vb.shape[0]] = vb
    v = np.asarray(T @ v)
    return w, v / np.linalg.norm(v, axis=0, keepdims=True)


def _projected(T, M: np.ndarray) -> np.ndarray:
    """T^T M T (T sparse): T^T in CSR both times, so that no product reads a transposed (strided) array; each entry
    is the same sum in the same order as (T^T (T^T M)^T)^T's, so the same numbers in half the time (728 states:
    3.7 against 8.4 ms)."""
    Tt = T.T.tocsr()
    return (Tt @ np.ascontiguousarray((Tt @ M).T)).T


def _decoupled(M: np.ndarray, ns: int) -> bool:
    """Whether M's sym-anti blocks (the first ns coordinates against the rest) are below DECOUPLED of its scale."""
    scale = DECOUPLED * np.abs(M).max(initial=0.0)
    return np.abs(M[ns:, :ns]).max(initial=0) <= scale and np.abs(M[:ns, ns:]).max(initial=0) <= scale


TIE = 1e-12  # two eigenvalues of different blocks closer than this fraction of their size: equal by rounding


def _sorted(w, v, lin, block: np.ndarray | None = None) -> Eigen:
    v = v / np.linalg.norm(v, axis=0, keepdims=True)
    order = sorted_order(w, block)
    return Eigen(w[order], v[:, order], lin)


def sorted_order(w: np.ndarray, block: np.ndarray | None = None) -> np.ndarray:
    """The order of ``w``: by |Im| then Re; with ``block`` (per value, 0 symmetric, 1 antisymmetric: the block whose
    eigenproblem gave it) values of different blocks equal to within TIE of their size are ordered by block,
    symmetric first, so that the order does not depend on rounding (e.g. the flying wing's two real aero-lag roots,
    one per block, equal to 14 digits, whose order by value flipped with the trim's rounding; values that differ by
    1e-10 of their size and more, as the flying wing's nearly equal lag roots, keep their order by value). A tie is
    a run of neighbours in the |Im|-then-Re order, each within TIE of the one before in both |Im| and Re; within a
    run, the values of one block keep that order. Without ``block`` (one eigenproblem): the plain order."""
    order = np.lexsort((w.real, np.abs(w.imag)))
    if block is None or w.size < 2:
        return order
    ws = w[order]
    tol = TIE * np.maximum(np.abs(ws[1:]), np.abs(ws[:-1]))
    tie = (np.abs(np.abs(ws[1:].imag) - np.abs(ws[:-1].imag)) <= tol) & (np.abs(ws[1:].real - ws[:-1].real) <= tol)
    run = np.concatenate([[0], np.cumsum(~tie)])  # the run (of ties) of each sorted value
    return order[np.lexsort((np.arange(w.size), np.asarray(block)[order], run))]
