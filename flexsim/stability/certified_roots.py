"""One root of each of a stack of real matrices, followed from an eigenbasis of a nearby matrix, with a
certificate that it is the root the tracker (tracking.py) would pick among all of the matrix's roots: the p-k's
k iteration (pk.py) without a full eigenproblem per mode and iteration when the certificate holds.

With X the eigenvectors of a nearby matrix (the mode's last full eigenproblem) and Y the computed inverse of X,
B = Y A X is A in that basis, nearly diagonal. By Gershgorin's theorem every eigenvalue of A lies in a disc
D(B_kk, R_k), R_k the off-diagonal row sum of |B|, and a union of discs disjoint from the others holds as many
eigenvalues as it has discs (Gershgorin 1931; Golub & Van Loan, Matrix Computations, 4th ed., sec. 7.2.1). R_k is
widened by the bounds of the rounding errors: of the products, |fl(Y A X) - Y A X| <= 2 gamma_n |Y| |A| |X|
(Higham, Accuracy and Stability of Numerical Algorithms, 2nd ed., sec. 3.5, gamma_n = n u / (1 - n u), taken
4 (n + 2) u for complex arithmetic), and of the inverse: Y X = I + G, so Y A X = (I + G) X^-1 A X and the discs of
X^-1 A X, the matrix similar to A, are those of B widened by ||G B'||_inf <= g ||B||_inf / (1 - g), g = ||G||_inf.
A basis closed under conjugation (a real matrix's eigenvectors as LAPACK returns them) is kept in its real form
Xr = [Re F, Im F, R] (F its pairs' first vectors, R the real ones), X = Xr U and Y = U^-1 Yr exactly (U per pair
[[1, 1], [i, -i]]), so that B = U^-1 (Yr A Xr) U takes two real n x n products (4 n^3 flops) instead of a real
and a complex one (12 n^3), and the first-order refinement below a real solve; U^-1 .. U costs O(n^2) in real
arithmetic and its rounding is in the radii.

The followed root is found by inverse iteration with Rayleigh quotients from its disc's column of X, shifted by
the disc's centre and on one LU factorization while the residual falls fast (the centre is as near the root as the
disc is small), else Rayleigh quotient iteration (Parlett 1974, Math. Comp. 28, 679-693: the one-sided quotient
converges quadratically for non-normal matrices), on D^-1 A D, D the
balancing of the basis's own matrix (LAPACK's gebal: the states' scales, rates against coordinates, differ by up
to 1e5 on an exact beam, and the small roots are only accurate to rounding in the balanced form, as LAPACK's eig
computes them), to a residual ||D^-1 A D x - l x|| <= n u ||D^-1 A D||_F (a backward-stable pair), and one iteration more
(the bound alone leaves ill-conditioned roots 1e-9 from LAPACK's; one more brings them to its rounding). It is accepted when its disc is isolated (the
disc's only eigenvalue is then the root found; where it meets another disc, the followed root's own row and
column are refined at first order first, ``_refined_one``, O(n^2), and where that does not isolate it the whole
first-order similarity of ``_refined``, which leaves out the pairs
of roots too close for it, whose discs then stay as they are), when the root is in that disc, and when no other disc can hold a
root of lower tracking cost: a root in D(c, R) costs at least w (|l_ref - c| - R) / (|l_ref| + |c| + R)
(tracking.cost_floor; the MAC term is >= 0). A root whose disc meets no other disc's mirror image in the real
axis is real (A is real, so the mirror image of an eigenvalue is one, and it can only be in the same disc) and is
returned real, as LAPACK returns it. Otherwise the caller solves the full eigenproblem (and updates the basis).
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from scipy.linalg import lapack

from . import tracking

U = np.finfo(float).eps / 2  # the unit roundoff
_getrf, _getrs, _gebal = lapack.zgetrf, lapack.zgetrs, lapack.dgebal
RQI_ITERATIONS = 8  # LU factorizations at most (_rayleigh)
RQI_STEPS = 16  # inverse-iteration steps at most
STEP_RATIO = 0.1  # a step that lowers the residual by less than this factor: the next factors at the quotient
COST_MARGIN = 1e-9  # a competing disc's lowest cost must exceed the found root's by this much
SMALL_IMAG = 1e-9  # |Im l| / |l| below which a root not proved real is left to the full eigenproblem
Z_ENTRY = 0.25  # _refined: the largest first-order coupling |B_kl / (B_ll - B_kk)| it separates
REFRESH_STEPS = 4  # Bases.refresh: first-order steps at most
REFRESH_Z = 1e-5  # Bases.refresh: the largest first-order coupling after which one step more is the last
MAX_BYTES = 256e6  # the bases of all modes (two complex n x n matrices each) at most this much memory (their real
# forms, three real n x n matrices more, come on top: Bases.empty takes the same problems as before them)


@dataclass
class Bases:
    """Per problem (mode) an eigenbasis of its last full eigenproblem: X (m, n, n) its eigenvectors (columns),
    Y (m, n, n) the computed inverse, g (m,) the bound ||Y X - I||_inf, j (m,) the column of the followed root,
    D (m, n) the balancing scales of that problem's matrix (the iteration runs on D^-1 A D), known (m,) whether
    the problem has one yet; aY (m, n, n) |Y| and aX (m, n) the row sums of |X| (the rounding bounds' factors);
    pos (m, n) the column of X that holds each column of the eigenvectors given to ``set``.

    A basis closed under conjugation (a real matrix's, as LAPACK returns it: ``_pairs``) is kept ordered as
    [F, conj F, R] (its pairs' first vectors, their conjugates, the real vectors) and also in its real form
    (real (m,), npair (m,) the columns of F): Xr = [Re F, Im F, R], so X = Xr U exactly (U = [[I, I, 0], [i I,
    -i I, 0], [0, 0, I]]); Yr its computed inverse and Y = U^-1 Yr (exactly: halves and i); aYr = |Yr|, aXw (m, n)
    the row sums of |Xr| |U|."""

    X: np.ndarray
    Y: np.ndarray
    g: np.ndarray
    j: np.ndarray
    D: np.ndarray
    known: np.ndarray
    aY: np.ndarray
    aX: np.ndarray
    stale: bool = False  # the bases of an earlier speed certified fewer than half its roots (pk.solve_modes)
    pos: np.ndarray | None = None
    real: np.ndarray | None = None
    npair: np.ndarray | None = None
    Xr: np.ndarray | None = None
    Yr: np.ndarray | None = None
    aYr: np.ndarray | None = None
    aXw: np.ndarray | None = None
    own_first: np.ndarray | None = None  # (m,) int: the speeds at which the problem goes to its own basis first
    # (the speed basis did not certify it: pk.solve_modes)

    @classmethod
    def empty(cls, m: int, n: int) -> "Bases | None":
        """Room for m problems of size n, or None if it would take more than MAX_BYTES."""
        if 40.0 * m * n * n > MAX_BYTES:
            return None
        return cls(np.zeros((m, n, n), complex), np.zeros((m, n, n), complex), np.ones(m), np.zeros(m, int),
                   np.ones((m, n)), np.zeros(m, bool), np.zeros((m, n, n)), np.zeros((m, n)), False,
                   np.tile(np.arange(n), (m, 1)), np.zeros(m, bool), np.zeros(m, int), np.zeros((m, n, n)),
                   np.zeros((m, n, n)), np.zeros((m, n, n)), np.zeros((m, n)))

    def set(self, idx: np.ndarray, vectors: np.ndarray, j: np.ndarray, A: np.ndarray | None = None) -> None:
        """The eigenvectors (len(idx), n, n) of problems idx, the followed root's column j of each, and their
        matrices A (for the balancing; None: none)."""
        k, n = len(idx), vectors.shape[1]
        if A is not None:  # LAPACK's balancing (gebal, scaling only: powers of 2, exact), as eig's own
            self.D[idx] = _balancing(A)
        else:
            self.D[idx] = 1.0
        form = _pairs(vectors) if self.real is not None else None
        pos = np.tile(np.arange(n), (k, 1))
        try:
            if form is not None:
                order, npair = form
                vectors = np.take_along_axis(vectors, order[:, None, :], 2)
                np.put_along_axis(pos, order, np.arange(n)[None, :], 1)
                Xr = vectors.real.copy()
                Yr = np.empty((k, n, n))
                Y = np.empty((k, n, n), complex)
                for i, p in enumerate(npair):
                    Xr[i, :, p:2 * p] = vectors[i, :, :p].imag
                    Yr[i] = np.linalg.inv(Xr[i])
                    Y[i] = _rows(Yr[i], p)
            else:
                Y = np.linalg.inv(vectors)
        except np.linalg.LinAlgError:  # a defective basis: these problems keep no basis (full eigenproblems)
            self.known[idx] = False
            return
        aY, aX = np.abs(Y), np.abs(vectors)
        G = np.abs(Y @ vectors - np.eye(n)).sum(axis=2).max(axis=1)
        G = G + 4 * (n + 2) * U * (aY @ aX).sum(axis=2).max(axis=1)
        good = np.isfinite(G) & (G < 0.5)
        j = pos[np.arange(k), j]
        self.X[idx], self.Y[idx], self.g[idx], self.j[idx], self.known[idx] = vectors, Y, G, j, good
        self.aY[idx], self.aX[idx] = aY, aX.sum(axis=2)
        if self.real is not None:
            self.pos[idx], self.real[idx] = pos, form is not None
            if form is not None:
                w = np.ones((k, n))
                for i, p in enumerate(npair):
                    w[i, :2 * p] = 2.0
                self.npair[idx], self.Xr[idx], self.Yr[idx], self.aYr[idx] = npair, Xr, Yr, np.abs(Yr)
                self.aXw[idx] = np.einsum("mik,mk->mi", np.abs(Xr), w)

    def refresh(self, slot: int, A: np.ndarray) -> bool:
        """Problem ``slot``'s real-form basis (kept) made a basis of eigenvectors of A (n, n) (real) without an
        eigenproblem: the first-order similarity of ``_refined`` applied to the basis itself, X <- X (I + Z), Z_kl =
        B_kl / (B_ll - B_kk) (k != l) for B = Y A X (the Jacobi-like step of eigenvector refinement, quadratic
        where the roots are simple: the off-diagonal of the next B is of second order in Z; Wilkinson 1965, ch. 2
        sec. 2.6 ff.), in the real form (Z' = U Z U^-1 real, as ``_refined_real``; the pairs stay pairs), its
        columns normalized, repeated until the largest |Z_kl| is below REFRESH_Z (then one step more) and at most
        REFRESH_STEPS times. False (the basis left as it was) where an entry |Z_kl| > Z_ENTRY (roots too close for
        first order), a step is not finite or singular, or it did not converge: the caller then solves the
        eigenproblem. Any basis is one for the discs (module docstring): the refresh only makes them small; the
        balancing D is A's (``set``), the followed column j is left."""
        if self.real is None or not self.real[slot] or not self.known[slot]:
            return False
        n, p = A.shape[0], int(self.npair[slot])
        f, s_, r = slice(0, p), slice(p, 2 * p), slice(2 * p, None)
        Xr, Yr = self.Xr[slot].copy(), self.Yr[slot].copy()
        B = np.empty((n, n), complex)
        done = False
        with np.errstate(all="ignore"):
            for step in range(REFRESH_STEPS):
                _similar(Yr @ (A @ Xr), p, B)
                d = np.diagonal(B)
                Z = B / (d[None, :] - d[:, None])
                np.fill_diagonal(Z, 0.0)
                za = np.abs(Z)
                if not np.isfinite(za).all() or za.max() > Z_ENTRY:
                    return False
                last = za.max() < REFRESH_Z
                M = np.empty_like(Z)  # U Z U^-1 (``_refined_real``): rows (f, s) -> (f + s, i (f - s)), then columns
                M[f], M[s_], M[r] = Z[f] + Z[s_], 1j * (Z[f] - Z[s_]), Z[r]
                Zr = np.empty((n, n))
                Zr[:, f] = (0.5 * (M[:, f] + M[:, s_])).real
                Zr[:, s_] = (0.5j * (M[:, s_] - M[:, f])).real
                Zr[:, r] = M[:, r].real
                Xr = Xr + Xr @ Zr
                norm = np.sqrt((Xr * Xr).sum(axis=0))
                norm[f] = norm[s_] = np.sqrt(norm[f] ** 2 + norm[s_] ** 2)  # a pair's complex column: one norm
                Xr = Xr / norm[None, :]
                try:
                    Yr = np.linalg.inv(Xr)
                except np.linalg.LinAlgError:
                    return False
                if not (np.isfinite(Xr).all() and np.isfinite(Yr).all()):
                    return False
                if last:
                    done = True
                    break
        if not done:
            return False
        X = np.empty((n, n), complex)
        X.real[:, f] = X.real[:, s_] = Xr[:, f]
        X.imag[:, f], X.imag[:, s_] = Xr[:, s_], -Xr[:, s_]
        X.real[:, r], X.imag[:, r] = Xr[:, r], 0.0
        Y = _rows(Yr, p)
        aY, aX = np.abs(Y), np.abs(X)
        G = np.abs(Y @ X - np.eye(n)).sum(axis=1).max()
        G = G + 4 * (n + 2) * U * (aY @ aX).sum(axis=1).max()
        if not (np.isfinite(G) and G < 0.5):
            return False
        w = np.ones(n)
        w[:2 * p] = 2.0
        self.D[slot] = _balancing(A[None])[0]
        self.X[slot], self.Y[slot], self.g[slot], self.aY[slot], self.aX[slot] = X, Y, G, aY, aX.sum(axis=1)
        self.pos[slot] = np.arange(n)
        self.Xr[slot], self.Yr[slot], self.aYr[slot] = Xr, Yr, np.abs(Yr)
        self.aXw[slot] = np.abs(Xr) @ w
        return True

    def share(self, idx: np.ndarray, source: np.ndarray, j: np.ndarray) -> None:
        """Problems idx take the bases of problems ``source`` (their eigenvectors, inverse, bound and scales, as
        they are: any basis is one for the discs), each followed from its column j (of the eigenvectors given to
        ``set``)."""
        self.X[idx], self.Y[idx], self.g[idx] = self.X[source], self.Y[source], self.g[source]
        self.D[idx], self.known[idx] = self.D[source], self.known[source]
        self.j[idx] = j if self.pos is None else self.pos[source, j]
        self.aY[idx], self.aX[idx] = self.aY[source], self.aX[source]
        if self.real is not None:
            for f in ("pos", "real", "npair", "Xr", "Yr", "aYr", "aXw"):
                getattr(self, f)[idx] = getattr(self, f)[source]


def _pairs(V: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """The conjugate pairs of the columns of each V (m, n, n), as LAPACK's real eigensolver returns them (a real
    column, or a column followed by its exact conjugate): (order (m, n): the columns as [firsts, their conjugates,
    reals], npair (m,)), or None if a V is not of that form."""
    m, n, _ = V.shape
    isreal = ~(V.imag != 0).any(axis=1)  # (m, n)
    nxt = np.zeros((m, n), bool)
    nxt[:, :-1] = (V[:, :, 1:] == V[:, :, :-1].conj()).all(axis=1)
    order, npair = np.empty((m, n), int), np.empty(m, int)
    for i in range(m):  # the complex columns taken two by two in order: each a column and its conjugate next
        c = np.flatnonzero(~isreal[i])
        f = c[0::2]
        if c.size % 2 or not (np.array_equal(c[1::2], f + 1) and nxt[i, f].all()):
            return None
        order[i] = np.concatenate([f, f + 1, np.flatnonzero(isreal[i])])
        npair[i] = f.size
    return order, npair


def _balancing(A: np.ndarray) -> np.ndarray:
    """The scales (k, n) of LAPACK's balancing of each A (k, n, n) by scaling only (gebal, job 'S': powers of 2,
    as eig's own): scipy.linalg.matrix_balance(a, permute=False, separate=True)'s, from the same LAPACK call
    without its checks and permutation bookkeeping (a matrix not finite goes through it: its error)."""
    out = np.ones(A.shape[:2])
    for i, a in enumerate(A):
        if a.dtype != np.float64 or not np.isfinite(a).all():
            out[i] = sla.matrix_balance(a, permute=False, separate=True)[1][0]
            continue
        _, lo, hi, ps, info = _gebal(a, scale=1, permute=0)
        if info < 0:
            out[i] = sla.matrix_balance(a, permute=False, separate=True)[1][0]
            continue
        out[i, lo:hi + 1] = ps[lo:hi + 1]
    return out


def _rows(M: np.ndarray, p: int) -> np.ndarray:
    """U^-1 M (M real (n, k), p pairs; ``Bases``): rows [(M_f - i M_s) / 2, (M_f + i M_s) / 2, M_r] (exact)."""
    out = np.empty(M.shape, complex)
    out.real[:p] = out.real[p:2 * p] = 0.5 * M[:p]
    out.imag[:p] = -0.5 * M[p:2 * p]
    out.imag[p:2 * p] = 0.5 * M[p:2 * p]
    out.real[2 * p:], out.imag[2 * p:] = M[2 * p:], 0.0
    return out


def _similar(Br: np.ndarray, p: int, out: np.ndarray) -> None:
    """U^-1 Br U (Br real (..., n, n): one matrix or a stack, p pairs; ``Bases``) into out (..., n, n) complex, in
    real arithmetic on Br's blocks: rows f of 2 U^-1 Br U are [(P_f + Q_s) + i (P_s - Q_f), (P_f - Q_s) - i (P_s +
    Q_f), P_r - i Q_r] (P, Q, S Br's rows f, s, r; column blocks f, s, r), rows s their conjugates with the blocks f
    and s exchanged, rows r [S_f + i S_s, S_f - i S_s, S_r]: one rounding per part of each sum (halving is exact)."""
    f, s_, r = slice(0, p), slice(p, 2 * p), slice(2 * p, None)
    P, Q, S = Br[..., f, :], Br[..., s_, :], Br[..., r, :]
    h = 0.5
    re, im = out.real, out.imag
    re[..., f, f] = h * (P[..., f] + Q[..., s_])
    im[..., f, f] = h * (P[..., s_] - Q[..., f])
    re[..., f, s_] = h * (P[..., f] - Q[..., s_])
    im[..., f, s_] = -h * (P[..., s_] + Q[..., f])
    re[..., f, r], im[..., f, r] = h * P[..., r], -h * Q[..., r]
    re[..., s_, s_], im[..., s_, s_] = re[..., f, f], -im[..., f, f]
    re[..., s_, f], im[..., s_, f] = re[..., f, s_], -im[..., f, s_]
    re[..., s_, r], im[..., s_, r] = re[..., f, r], -im[..., f, r]
    re[..., r, f], im[..., r, f] = S[..., f], S[..., s_]
    re[..., r, s_], im[..., r, s_] = S[..., f], -S[..., s_]
    re[..., r, r], im[..., r, r] = S[..., r], 0.0


@dataclass
class Followed:
    """The outcome for m problems: certified (m,) bool; for those, the root p (m,), its unit vector v (n, m) and
    an estimate of the largest |root| (wmax: the largest |B_kk|, within the discs' radii of it)."""

    certified: np.ndarray
    p: np.ndarray
    v: np.ndarray
    wmax: np.ndarray


def _discs(A: np.ndarray, bases: Bases, idx: np.ndarray) -> tuple:
    """B = Y A X (m, n, n) for each A (m, n, n) and the basis of its problem idx (m,), the centres (m, n) and radii
    (m, n) of Gershgorin discs that hold the eigenvalues of each A, the part of the radii that bounds the rounding
    errors (m, n) (module docstring), ||B||_inf (m,) and the real forms Br (m, n, n) where the basis has one
    (None if none has; ``Bases``). The problems that share a basis as one stack, on the basis where it is
    (a stack of bases taken out first would be a copy of each; the products are numpy's per-matrix gemm either way)."""
    m, n, _ = A.shape
    B = np.empty((m, n, n), complex)
    chain = np.empty((m, n))
    real = np.zeros(m, bool) if bases.real is None else bases.real[idx]
    Brs = np.empty((m, n, n)) if real.any() else None
    ri = np.flatnonzero(real)
    for b in np.unique(idx[ri]):  # the real form: Br = Yr A Xr (two real products), B = U^-1 Br U (``Bases``), the
        # problems that share basis b as one stack (pk.py: a speed's basis shared by its modes)
        sel = ri[idx[ri] == b]
        p = bases.npair[b]
        every = sel.size == m
        Br = np.matmul(bases.Yr[b], (A if every else A[sel]) @ bases.Xr[b])
        Brs[sel] = Br
        if every:
            _similar(Br, p, B)
        else:
            Bs = np.empty(Br.shape, complex)
            _similar(Br, p, Bs)
            B[sel] = Bs
        # the rounding of Br carried by U^-1 .. U (the row sums of |U^-1| |Yr| |A| |Xr| |U|: |U| 1 in aXw, |U^-1|
        # halves the two rows of a pair), and _similar's one rounding per part (u per part of each term's
        # |P| + |Q|: at most 4 u of the two rows' sums of |Br|), as part of the chain (slack below)
        ch = np.einsum("ik,mk->mi", bases.aYr[b], np.einsum("mik,k->mi", np.abs(A if every else A[sel]),
                                                              bases.aXw[b]))
        ch = ch + np.abs(Br).sum(axis=2) / (2 * (n + 2))  # (slack's 2 * 4 (n + 2) u: 4 u of the sums)
        chain[sel, 2 * p:] = ch[:, 2 * p:]
        chain[sel, :p] = chain[sel, p:2 * p] = 0.5 * (ch[:, :p] + ch[:, p:2 * p])
    for i in np.flatnonzero(~real):  # A X as one real product on X's real view (= A X.real + i A X.imag)
        b = idx[i]
        np.matmul(bases.Y[b], (A[i] @ bases.X[b].view(float)).view(complex), out=B[i])
        chain[i] = np.einsum("ik,k->i", bases.aY[b], np.einsum("ik,k->i", np.abs(A[i]), bases.aX[b]))
    absB = np.abs(B)
    c = np.diagonal(B, axis1=1, axis2=2).copy()
    rows = absB.sum(axis=2)
    norm = rows.max(axis=1)
    g = bases.g[idx]
    slack = 2 * 4 * (n + 2) * U * chain + (g / (1 - g) * norm)[:, None]
    return B, c, rows - np.abs(c) + slack, slack, norm, Brs


def _refined(B: np.ndarray, slack: np.ndarray, normB: np.ndarray, Br: np.ndarray | None = None,
             real: np.ndarray | None = None, npair: np.ndarray | None = None
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gershgorin discs of T^-1 B T, T = I + Z with Z_kl = B_kl / (B_ll - B_kk) (k != l; 0 where |Z_kl| > Z_ENTRY and in a row whose
    sum still reaches 1/2: pairs too close to separate at first order): B's eigenvectors to first
    order (Wilkinson, The Algebraic Eigenvalue Problem, 1965, ch. 2 sec. 2.6 ff.), so that the off-diagonal part
    is of second order; where ||Z||_inf < 1/2 (then ||T||_inf ||T^-1||_inf <= 3, which bounds how B's rounding
    allowance and the solve's own rounding, 16 n u ||T||_inf ||T^-1||_inf ||B||_inf, carry over): (centres,
    radii, usable) for each B; normB (m,) = ||B||_inf (``_discs``); Br, real, npair: the real forms of the B where
    real (m,) (``_discs``, ``Bases``), refined in that form (``_refined_real``)."""
    m, n, _ = B.shape
    c = np.diagonal(B, axis1=1, axis2=2)
    diag = np.arange(n)
    with np.errstate(all="ignore"):
        gap = c[:, None, :] - c[:, :, None]
        gap[:, diag, diag] = 1.0
        Z = B / gap
        Z[:, diag, diag] = 0.0
        aZ = np.abs(Z)
        # pairs too close for first order (|Z_kl| > Z_ENTRY, or not finite) are not separated, and a row whose
        # entries still sum to 1/2 or more keeps its first-order disc (any T = I + Z is a similarity)
        drop = ~(aZ <= Z_ENTRY)  # NaN and inf too
        np.copyto(Z, 0.0, where=drop)
        np.copyto(aZ, 0.0, where=drop)
        sums = aZ.sum(axis=2)
        rows = sums < 0.5
        np.copyto(Z, 0.0, where=~rows[:, :, None])
        zn = np.where(rows, sums, 0.0).max(axis=1)  # the row sums once the rows kept first order are zeroed
    usable = np.isfinite(zn) & (zn < 0.5) & rows.any(axis=1)
    c2, R2 = np.zeros((m, n), complex), np.full((m, n), np.inf)
    if real is not None and (usable & real).any():  # in the real form where the basis has one
        for p in np.unique(npair[usable & real]):
            sel = np.flatnonzero(usable & real & (npair == p))
            c2[sel], R2[sel], ok = _refined_real(Z[sel], Br[sel], p, slack[sel])
            usable[sel] = ok
        usable_c = usable & ~real
    else:
        usable_c = usable
    usable, done = usable_c, usable
    if usable.any():
        every = usable.all()
        T = Z if every else Z[usable]
        np.add(T, np.eye(n), out=T)  # T = I + Z (the same sum, in Z's own array)
        try:
            B2 = np.linalg.solve(T, (B if every else B[usable]) @ T)
        except np.linalg.LinAlgError:
            return c2, R2, done & ~usable
        d2 = np.diagonal(B2, axis1=1, axis2=2)
        c2[usable] = d2
        R2[usable] = (np.abs(B2).sum(axis=2) - np.abs(d2) + 3 * slack[usable].max(axis=1, keepdims=True)
                      + (48 * n * U * normB[usable])[:, None])
    return c2, R2, done


def _refined_real(Z: np.ndarray, Br: np.ndarray, p: int, slack: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``_refined``'s similarity in the bases' real form (p pairs; ``Bases``): Zr = Re(U Z U^-1) (real where Z is
    closed under conjugation, as B is), Tr = I + Zr, B2 = U^-1 Tr^-1 Br Tr U, three real n x n operations instead
    of complex ones. It is the similarity T' = U^-1 Tr U = I + Z' of B = U^-1 Br U for the Zr as computed, Z' =
    U^-1 Zr U (``_similar``), so ||Z'||_inf (with 4 u of its row sums for its rounding) must be < 1/2 (then
    ||T'||_inf ||T'^-1||_inf <= 3 carries B's allowance, slack); the real solve's own rounding is taken as
    ``_refined``'s, 16 n u ||Tr||_inf ||Tr^-1||_inf ||Br||_inf, ||Tr^-1|| <= 1 / (1 - ||Zr||), carried by U^-1 .. U
    (||U^-1||_inf ||U||_inf = 2), and _similar's rounding of B2 (u per part: 4 u of the rows of |B2r| of a pair).
    Z (k, n, n) complex (masked), Br (k, n, n); (centres, radii, usable) (k, n), (k, n), (k,)."""
    k, n, _ = Z.shape
    f, s_, r = slice(0, p), slice(p, 2 * p), slice(2 * p, None)
    M = np.empty_like(Z)
    M[:, f], M[:, s_], M[:, r] = Z[:, f] + Z[:, s_], 1j * (Z[:, f] - Z[:, s_]), Z[:, r]
    N = np.empty_like(Z)
    N[:, :, f] = 0.5 * (M[:, :, f] + M[:, :, s_])
    N[:, :, s_] = 0.5j * (M[:, :, s_] - M[:, :, f])
    N[:, :, r] = M[:, :, r]
    Zr = N.real.copy()
    Zc = np.empty_like(Z)
    _similar(Zr, p, Zc)
    zc = np.abs(Zc).sum(axis=2).max(axis=1) * (1 + 8 * U)
    zr = np.abs(Zr).sum(axis=2).max(axis=1)
    ok = np.isfinite(zc) & (zc < 0.5) & (zr < 1)
    c2, R2 = np.zeros((k, n), complex), np.full((k, n), np.inf)
    if not ok.any():
        return c2, R2, ok
    T = Zr[ok]
    T[:, np.arange(n), np.arange(n)] += 1.0
    try:
        B2r = np.linalg.solve(T, Br[ok] @ T)
    except np.linalg.LinAlgError:
        return c2, R2, np.zeros(k, bool)
    B2 = np.empty(B2r.shape, complex)
    _similar(B2r, p, B2)
    d2 = np.diagonal(B2, axis1=1, axis2=2)
    rowsr = np.abs(B2r).sum(axis=2)
    pair_rows = np.concatenate([rowsr[:, f] + rowsr[:, s_]] * 2 + [rowsr[:, r]], axis=1)
    normBr = np.abs(Br[ok]).sum(axis=2).max(axis=1)
    solve = 2 * 16 * n * U * (1 + zr[ok]) / (1 - zr[ok]) * normBr
    c2[ok] = d2
    R2[ok] = ((np.abs(B2).sum(axis=2) - np.abs(d2)) * (1 + 4 * n * U) + 3 * slack[ok].max(axis=1, keepdims=True)
              + solve[:, None] + 4 * U * pair_rows)
    return c2, R2, ok


def _refined_one(B: np.ndarray, j: np.ndarray, slack: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Gershgorin discs of S B S^-1 for each B (m, n, n), S = (I + e_j v^T)(I - u e_j^T): the first-order similarity
    of ``_refined`` for the followed root's column j and row j only (Wilkinson 1965, ch. 2 sec. 2.6 ff.): u_k =
    B_kj / (B_jj - B_kk) (k != j) makes column j of C = T^-1 B T, T = I + u e_j^T, of second order, and v_l = C_jl /
    (C_jj - C_ll) then row j of S B S^-1; T^-1 = I - u e_j^T exactly (u_j = 0), so S is a similarity for the
    floating-point u and v as they are, and every entry of S B S^-1 is B's plus rank-one terms: two matrix-vector
    products (B u, v^T B) instead of ``_refined``'s n x n products and solve. Entries |u_k|, |v_l| > Z_ENTRY (pairs
    too close for first order) are 0 (no cancellation there). Rows k != j: centre C_kk - C_kj v_k, radius bounded by
    B's row sum less |B_kj| plus |u_k| (row j's sum) plus |C_kj| (1 + ||v||_1) (their entries B_kl - u_k B_jl -
    C_kj v_l); row j: its computed entries. Every computed entry's rounding is added to the radii (gamma_p = 4 (p +
    2) u per p-term complex sum, as ``_discs``), and B's own allowance (slack, the rounding of Y A X and of the
    inverse) carried by ||S||_inf ||S^-1||_inf <= (1 + ||v||_1)^2 (1 + ||u||_inf)^2. Returns (centres, radii) (m, n)."""
    m, n, _ = B.shape
    rows = np.arange(m)
    d = np.diagonal(B, axis1=1, axis2=2)
    bjj = d[rows, j]
    col, row = B[rows, :, j], B[rows, j, :]  # column j and row j of each B (copies)
    aB = np.abs(B)
    g = 4 * (2 * n + 10) * U  # one generous gamma for every computed entry below (sums of at most 2 n + 8 terms)
    with np.errstate(all="ignore"):
        u = col / (bjj[:, None] - d)
        u[rows, j] = 0.0
        np.copyto(u, 0.0, where=~(np.abs(u) <= Z_ENTRY))  # NaN and inf too
        au = np.abs(u)
        Bu = np.einsum("mkl,ml->mk", B, u)
        aBu = np.einsum("mkl,ml->mk", aB, au)
        beta = Bu[rows, j]
        Cjj = bjj + beta
        e_C = g * (np.abs(bjj) + aBu[rows, j])
        Ccol = col + Bu - u * Cjj[:, None]  # C_kj (k != j); at k = j it is Cjj
        Ccol[rows, j] = Cjj
        e_col = g * (np.abs(col) + aBu + 2 * au * (np.abs(bjj) + aBu[rows, j])[:, None])
        Cd = d - u * row  # C_ll (l != j)
        v = row / (Cjj[:, None] - Cd)
        v[rows, j] = 0.0
        np.copyto(v, 0.0, where=~(np.abs(v) <= Z_ENTRY))
        av = np.abs(v)
        vB = np.einsum("mk,mkl->ml", v, B)
        avB = np.einsum("mk,mkl->ml", av, aB)
        vu = np.einsum("mk,mk->m", v, u)
        avu = np.einsum("mk,mk->m", av, au)
        Ccol_off = Ccol.copy()
        Ccol_off[rows, j] = 0.0
        gam = np.einsum("mk,mk->m", v, Ccol_off)  # sum over k != j of v_k C_kj (v_j = 0)
        e_gam = (av * e_col).sum(axis=1) + g * (av * np.abs(Ccol_off)).sum(axis=1)
        cj2 = Cjj + gam
        Rowj = row + vB - vu[:, None] * row - v * cj2[:, None]  # row j of S B S^-1 (l != j)
        Rowj[rows, j] = 0.0
        e_row = (g * (np.abs(row) * (1 + avu[:, None]) + avB + av * (np.abs(Cjj) + np.abs(gam))[:, None])
                 + np.abs(row) * (g * avu)[:, None] + av * (e_C + e_gam)[:, None])
        e_row[rows, j] = 0.0
        off = aB.sum(axis=2) - np.abs(d)  # B's off-diagonal row sums (computed; widened by g below)
        v1 = av.sum(axis=1)
        centres = d - u * row - Ccol * v
        acol = np.abs(Ccol)
        radii = ((off - np.abs(col)) + au * off[rows, j][:, None] + acol * (1 + v1[:, None])
                 + g * (aB.sum(axis=2) + au * aB[rows, j].sum(axis=1)[:, None] + acol * (1 + v1[:, None]))
                 + e_col * (1 + v1[:, None]) + g * (np.abs(d) + au * np.abs(row) + acol * av) + av * e_col)
        centres[rows, j] = cj2
        radii[rows, j] = (np.abs(Rowj).sum(axis=1) * (1 + g) + e_row.sum(axis=1) + e_C + e_gam
                          + g * np.abs(cj2))
        kappa = (1 + v1) ** 2 * (1 + au.max(axis=1)) ** 2 * (1 + g)
        radii = radii + (kappa * slack.max(axis=1))[:, None]
    radii = np.where(np.isfinite(radii), radii, np.inf)
    return centres, radii


def _certify(c: np.ndarray, R: np.ndarray, j: np.ndarray, lam: np.ndarray, x: np.ndarray, p_ref: np.ndarray,
             v_ref: np.ndarray, W, osc: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For discs (c, R) (m, n) and the roots found from column j (lam (m,), unit x (m, n)): (certified, root,
    vector), real roots made real (module docstring)."""
    m, n = c.shape
    rows = np.arange(m)
    cj, Rj = c[rows, j], R[rows, j]
    other = np.ones((m, n), bool)
    other[rows, j] = False
    isolated = np.where(other, np.abs(cj[:, None] - c) > Rj[:, None] + R, True).all(axis=1)
    real = np.where(other, np.abs(cj.conj()[:, None] - c) > Rj[:, None] + R, True).all(axis=1)
    ok = isolated & (np.abs(lam - cj) <= Rj)
    # real roots as real (LAPACK's): the vector's phase taken out, the real part normalized
    big = np.argmax(np.abs(x), axis=1)
    ph = x[rows, big] / np.abs(x[rows, big])
    xr = (x * ph.conj()[:, None]).real
    xr = xr / np.linalg.norm(xr, axis=1, keepdims=True)
    x = np.where(real[:, None], xr, x)
    lam = np.where(real, lam.real, lam)
    ok &= real | (np.abs(lam.imag) > SMALL_IMAG * np.abs(lam))
    ok &= ~osc | (lam.imag >= -1e-12)  # a candidate itself
    cost = tracking.costs_each(p_ref, v_ref, lam[:, None], x[:, :, None], W)[:, 0]
    rivals = other & (~osc[:, None] | (c.imag + R >= -1e-12))
    floor = np.where(rivals, tracking.cost_floor(p_ref, c, R), np.inf).min(axis=1)
    return ok & (floor > cost + COST_MARGIN), lam, x


def _rayleigh(A: np.ndarray, x: np.ndarray, sigma: np.ndarray, D: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                                                          np.ndarray]:
    """Inverse iteration with Rayleigh quotients on each D^-1 A D (A (m, n, n), D (m, n) scales) from x (m, n),
    shift sigma (m,): (root, unit vector of A, converged). One LU factorization of D^-1 A D - sigma I serves the
    steps while the residual falls by STEP_RATIO or more per step (the shift is the disc's centre, as near the root
    as the disc is small: the steps converge at |l - sigma| / |l' - sigma|, l' the next root); else the matrix is
    factored again at the current quotient (Rayleigh quotient iteration), at most RQI_ITERATIONS times."""
    m, n, _ = A.shape
    Ab = A / D[:, :, None] * D[:, None, :]
    tol = n * U * np.sqrt((Ab * Ab).sum(axis=(1, 2)))
    x = x / D
    x = x / np.linalg.norm(x, axis=1, keepdims=True)
    lam = np.array(sigma, complex)
    done = np.zeros(m, bool)
    diag = np.arange(n)
    work = np.empty((n, n), complex, order="F")  # one matrix for every factorization (LAPACK's order: no copies)
    vdot, sqrt, finite, cfinite, inf = np.vdot, math.sqrt, math.isfinite, cmath.isfinite, math.inf
    with np.errstate(all="ignore"):  # (a loop of Python scalars: its per-step overhead is most of its cost)
        for i in range(m):
            a, xi, shift, bound = Ab[i], x[i], lam[i], tol[i]
            met, factored, res_prev, lu = False, 0, inf, None
            for _ in range(RQI_STEPS):
                if lu is None:
                    if factored >= RQI_ITERATIONS:
                        break
                    work[...] = a
                    work[diag, diag] -= shift
                    lu, piv, info = _getrf(work, overwrite_a=True)
                    factored += 1
                    if info != 0:  # a shift on a root to working precision: left to the full eigenproblem
                        break
                y = _getrs(lu, piv, xi)[0]
                norm = sqrt(vdot(y, y).real)  # (math's sqrt and division: the same correctly rounded values)
                y = y * (1.0 / norm if norm else inf)
                Ay = a @ y.real + 1j * (a @ y.imag)
                q = vdot(y, Ay)
                r = Ay - q * y
                res = sqrt(vdot(r, r).real)
                if not (cfinite(q) and finite(res)):
                    break
                xi, lam[i] = y, q
                if met:  # one more step after the residual's bound is met
                    done[i] = True
                    break
                met = res <= bound
                if not met and res > STEP_RATIO * res_prev:
                    lu, shift = None, q
                res_prev = res
            x[i] = xi
    x = x * D
    return lam, x / np.linalg.norm(x, axis=1, keepdims=True), done


def _isolated(c: np.ndarray, R: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Whether disc j of each problem meets no other disc (m,)."""
    m, n = c.shape
    rows = np.arange(m)
    other = np.ones((m, n), bool)
    other[rows, j] = False
    return np.where(other, np.abs(c[rows, j][:, None] - c) > R[rows, j][:, None] + R, True).all(axis=1)


def follow(A: np.ndarray, bases: Bases, idx: np.ndarray, p_ref: np.ndarray, v_ref: np.ndarray, W=None,
           oscillatory: np.ndarray | None = None, j: np.ndarray | None = None, discs: tuple | None = None) -> Followed:
    """The root of each A (m, n, n) (real) that continues (p_ref (m,), v_ref (n, m)) by the tracker's cost, from
    the bases of problems idx (m,), where it can be certified (module docstring); where B's disc of the root
    meets another, the discs of B refined by one first-order similarity (``_refined``) may isolate it. The
    iteration runs only where a disc is isolated. ``oscillatory`` (m,): the reference is an oscillatory root, so
    only roots with Im >= -1e-12 are candidates (pk.py's rule). ``j`` (m,): the column of each basis to follow
    from (default each problem's own, ``Bases.j``; several problems may follow from one basis, each its column).
    ``discs``: ``_discs``'s (B, centres, radii, allowance, ||B||_inf, Br) for these A and bases where the caller
    has them (low_rank.py: B from the speed basis's B plus a rank-s term, with its own rounding bounds)."""
    m, n, _ = A.shape
    osc = np.zeros(m, bool) if oscillatory is None else np.asarray(oscillatory, bool)
    j = bases.j[idx] if j is None else np.asarray(j, int)
    B, c, R, slack, normB, Br = _discs(A, bases, idx) if discs is None else discs
    iso = _isolated(c, R, j)
    again = np.flatnonzero(~iso)
    if again.size:  # the followed root's row and column refined first (O(n^2)), the whole similarity where not enough
        c1, R1 = _refined_one(B[again], j[again], slack[again])
        iso1 = _isolated(c1, R1, j[again])
        sel = again[iso1]
        c[sel], R[sel], iso[sel] = c1[iso1], R1[iso1], True
        again = again[~iso1]
    if again.size:
        real = None if Br is None else bases.real[idx[again]]
        c2, R2, usable = _refined(B if again.size == m else B[again], slack[again], normB[again],
                                  None if Br is None else Br[again], real,
                                  None if Br is None else bases.npair[idx[again]])
        sel = again[usable]
        c[sel], R[sel] = c2[usable], R2[usable]
        iso[sel] = _isolated(c[sel], R[sel], j[sel])
    ok = np.zeros(m, bool)
    lam, x = np.zeros(m, complex), np.zeros((m, n), complex)
    go = np.flatnonzero(iso)
    if go.size:
        lg, xg, conv = _rayleigh(A[go], bases.X[idx[go], :, j[go]], c[go, j[go]], bases.D[idx[go]])
        okg, lam[go], x[go] = _certify(c[go], R[go], j[go], lg, xg, p_ref[go], v_ref[:, go], W, osc[go])
        ok[go] = okg & conv
    return Followed(ok, lam, x.T, np.abs(np.diagonal(B, axis1=1, axis2=2)).max(axis=1))
