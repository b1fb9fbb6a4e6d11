"""The p-k's state matrices at one speed as one matrix plus a rank-s term per frequency, and the roots of the modes
followed from one speed basis through that term alone (pk.py): O(s n) per mode and iteration instead of a solve,
two n x n products and an LU of order n.

State matrices (Woodbury). With strips (diagonal transfers, s inputs in all) the p-k pair at omega is E_k = E - G
Di H, J_k = J0 + G Dr H, Dr = diag Re T(omega), Di = diag Im T(omega) / omega (frequency.py). With A0 = E^-1 J0,
F = E^-1 G from one factorization of E per speed, (I - F Di H)^-1 = I + F Di K^-1 H, K = I_s - H F Di (the
push-through identity; Golub & Van Loan, Matrix Computations, 4th ed., sec. 2.1.4), so

    A(omega) = E_k^-1 J_k = A0 + F N(omega),        N = Dr H + Di K^-1 (H A0 + (H F) Dr H)        (s x n).

The matrix of a mode at omega is DEFINED as A0 + F N with the computed A0, F, N (exact sum and product of those
arrays): it differs from fl(E_k^-1 J_k) by the rounding of the problem (E's condition times u), not by more; every
root of a speed, certified here or by a full eigenproblem, is of that matrix.

Roots from one basis. X, Y = X^-1 (computed) are the eigenvectors of the speed's top mode's matrix A_t = A0 + F
N_t (pk.py), kept in its real form (certified_roots.Bases: X = Xr U, Y = U^-1 Yr). For another mode's A = A_t + F
(N - N_t),

    Y A X = Y A_t X + P Q,       P = Y F (n x s, per speed),   Q = (N - N_t) X (s x n, per mode),

and B_t = Y A_t X with its rounding allowance is certified_roots._discs's, once per speed. Gershgorin discs of
Y A X: centres diag(B_t) + diag(P Q), radii the off-diagonal row sums of |B_t| plus those of |P Q|, bounded by
|P| (|Q| 1) (the triangle inequality over the s terms, O(n s)); the followed root's row, and the rows whose
bounded discs meet its disc, are summed exactly (row k of B_t + P Q: O(s n) each). The allowances add the
rounding of P, of N - N_t, of Q and of P Q (entrywise: gamma |Y| |F| |N - N_t| |X| 1 and gamma_s |P| |Q| 1), of
forming A_t for its eigenproblem and B_t (gamma_(s+1) |Y| (|A0| + |F| |N_t|) |X| 1), and the bound of the
inverse (g ||Y A X||_inf / (1 - g), certified_roots' g) with ||Y A X||_inf bounded by the row bounds.

The root in the isolated disc is found by Rayleigh quotient iteration on diag(B_t) + P Q in the basis (its
inverse by the Woodbury identity with the followed coordinate taken into the low-rank part, rank s + 1: O(s n +
s^3) per step, every mode of a speed at once), to its residual bound and one step more, then mapped to x = X y
and checked on A itself as certified_roots._rayleigh's stop: ||D^-1 A D x' - l x'|| <= n u ||D^-1 A D||_F (x' =
D^-1 x / ||D^-1 x||, D the basis's balancing); ||D^-1 A D||_F from A0, F and N in O(s^2 n). The certificate is
then certified_roots._certify's, on these discs: the disc isolated, the root in it, no other disc holding a root
of lower tracking cost, real where its disc meets no mirror image. A mode that fails any of it is left to the
caller (certified_roots.follow from the same basis, then the full eigenproblem: pk.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from . import certified_roots
from .certified_roots import U

RANK_FRACTION = 0.25  # the rank-s form is used where s <= this fraction of the states
K_COND = 1e4  # a mode whose K (s x s) has a larger condition number (inf-norm) takes E_k^-1 J_k instead
STEPS = 10  # Rayleigh quotient steps at most (each O(s n + s^3))


@dataclass
class Structure:
    """One speed's A0 = E^-1 J0 (n, n), F = E^-1 G (n, s), H (s, n), H F (s, s), H A0 (s, n) and the transfers
    (one per coupling, their inputs in the order of G's columns)."""

    A0: np.ndarray
    F: np.ndarray
    H: np.ndarray
    HF: np.ndarray
    HA0: np.ndarray
    transfers: tuple
    sizes: tuple

    @classmethod
    def of(cls, fd) -> "Structure | None":
        """Of a frequency-domain model whose couplings are all diagonal (strips) with s <= RANK_FRACTION n inputs
        in all, and whose E is regular; else None."""
        n = fd.E.shape[0]
        cs = fd.couplings
        if not cs or not all(c.transfer.diagonal for c in cs):
            return None
        G = np.concatenate([c.G for c in cs], axis=1)
        H = np.concatenate([c.H for c in cs], axis=0)
        if G.shape[1] > RANK_FRACTION * n:
            return None
        try:
            with np.errstate(all="raise"):
                AF = np.linalg.solve(fd.E, np.concatenate([fd.J0, G], axis=1))
        except (np.linalg.LinAlgError, FloatingPointError):
            return None
        if not np.isfinite(AF).all():
            return None
        A0, F = AF[:, :n], np.ascontiguousarray(AF[:, n:])
        A0 = np.ascontiguousarray(A0)
        return cls(A0, F, H, H @ F, H @ A0, tuple(c.transfer for c in cs), tuple(c.G.shape[1] for c in cs))

    def N(self, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """N(omega_i) (m, s, n) for every omega_i (omega = 0: the aperiodic limit, Di = 0), and whether each K is
        well conditioned (m,) (module docstring)."""
        omega = np.asarray(omega, float)
        m, s = omega.size, self.H.shape[0]
        t = np.concatenate([tr.values(omega) for tr in self.transfers], axis=1)  # (m, s)
        scale = np.where(omega > 0, 1.0 / np.where(omega > 0, omega, 1.0), 0.0)
        Dr, Di = t.real, t.imag * scale[:, None]
        K = np.eye(s)[None] - self.HF[None] * Di[:, None, :]
        DrH = Dr[:, :, None] * self.H[None]
        n = self.H.shape[1]
        rhs = np.empty((m, s, n + s))
        np.add(self.HA0[None], self.HF @ DrH, out=rhs[:, :, :n])
        rhs[:, :, n:] = np.eye(s)
        good = np.ones(m, bool)
        try:
            sol = np.linalg.solve(K, rhs)
        except np.linalg.LinAlgError:
            sol = np.zeros_like(rhs)
            good[:] = False
            for i in range(m):
                try:
                    sol[i] = np.linalg.solve(K[i], rhs[i])
                    good[i] = True
                except np.linalg.LinAlgError:
                    pass
        Kinv = sol[:, :, n:]
        cond = np.abs(K).sum(axis=2).max(axis=1) * np.abs(Kinv).sum(axis=2).max(axis=1)
        good &= np.isfinite(cond) & (cond <= K_COND)
        return DrH + Di[:, :, None] * sol[:, :, :n], good

    def A(self, N: np.ndarray) -> np.ndarray:
        """A0 + F N for a stack N (m, s, n): (m, n, n)."""
        return self.A0[None] + self.F @ N


@dataclass
class SpeedBasis:
    """What every mode of one speed follows from (module docstring): the basis slot ``slot`` of ``bases`` (real
    form), B_t (n, n) complex with its centres and off-diagonal row sums, the allowance of B_t per row (``_discs``'s
    slack plus the rounding of forming A_t), N_t, P (n, s), |P|, the bound of P's rounding per entry (n, s), Xr's
    real basis, U^-1's pair count p, D (n,) the balancing, and ||D^-1 A0 D||_F^2, F'^T A0', F'^T F' (F' = D^-1 F,
    A0' = D^-1 A0 D) for the Frobenius norms."""

    slot: int
    Bt: np.ndarray
    ct: np.ndarray
    off_t: np.ndarray
    slack_t: np.ndarray
    norm_t: float
    g: float
    Nt: np.ndarray
    P: np.ndarray
    aP: np.ndarray
    eP: np.ndarray
    aXw: np.ndarray
    X: np.ndarray
    D: np.ndarray
    a0: float
    C: np.ndarray
    S: np.ndarray
    Brt: np.ndarray
    Pr: np.ndarray
    aPr: np.ndarray
    w: np.ndarray

    @classmethod
    def of(cls, st: Structure, bases: certified_roots.Bases, slot: int, A_t: np.ndarray, N_t: np.ndarray
           ) -> "SpeedBasis | None":
        """From the basis in ``slot`` (set from the eigenproblem of A_t = fl(A0 + F N_t)); None if it has no real
        form or is not usable."""
        if bases.real is None or not bases.real[slot] or not bases.known[slot]:
            return None
        n = A_t.shape[0]
        s = st.F.shape[1]
        B, c, R, slack, norm, Brs = certified_roots._discs(A_t[None], bases, np.array([slot]))
        p = int(bases.npair[slot])
        aYr, aXw = bases.aYr[slot], bases.aXw[slot]
        # forming A_t = A0 + F N_t: |fl(A_t) - A_t| <= gamma_(s+1) (|A0| + |F| |N_t|), carried by |Y| .. |X| 1
        form = _pair_rows(aYr @ (np.abs(st.A0) @ aXw + np.abs(st.F) @ (np.abs(N_t) @ aXw)), p)
        form *= 4 * (s + 3) * U
        Pr = bases.Yr[slot] @ st.F
        P = certified_roots._rows(Pr, p)
        eP = _pair_entries(aYr @ np.abs(st.F), p) * (4 * (n + 2) * U)
        D = bases.D[slot]
        w = np.ones(n)
        w[:2 * p] = 2.0  # |U| 1 per column of the real form
        A0b = st.A0 / D[:, None] * D[None, :]
        Fb = st.F / D[:, None]
        aB = np.abs(B[0])
        aB[np.arange(n), np.arange(n)] = 0.0
        off = aB.sum(axis=1)  # B_t's off-diagonal row sums
        return cls(slot, B[0], c[0], off, slack[0] + form, float(norm[0]), float(bases.g[slot]), N_t,
                   P, np.abs(P), eP, aXw, bases.X[slot], D, float((A0b * A0b).sum()), Fb.T @ A0b, Fb.T @ Fb,
                   Brs[0], Pr, _pair_entries(np.abs(Pr), p), w)


def _pair_rows(v: np.ndarray, p: int) -> np.ndarray:
    """|U^-1| v for row bounds v (n,) of the real form: the two rows of a pair both take their mean."""
    out = v.copy()
    out[:p] = out[p:2 * p] = 0.5 * (v[:p] + v[p:2 * p])
    return out


def _pair_entries(M: np.ndarray, p: int) -> np.ndarray:
    """|U^-1| M for entrywise bounds M (n, k) of the real form (rows of a pair: their mean)."""
    out = M.copy()
    out[:p] = out[p:2 * p] = 0.5 * (M[:p] + M[p:2 * p])
    return out


def _q_complex(Qr: np.ndarray, p: int) -> np.ndarray:
    """Qr U (Qr real (..., n)): columns [Qr_f + i Qr_s, Qr_f - i Qr_s, Qr_r] (exact)."""
    out = np.empty(Qr.shape, complex)
    f, s_, r = slice(0, p), slice(p, 2 * p), slice(2 * p, None)
    out.real[..., f] = out.real[..., s_] = Qr[..., f]
    out.imag[..., f] = Qr[..., s_]
    out.imag[..., s_] = -Qr[..., s_]
    out.real[..., r], out.imag[..., r] = Qr[..., r], 0.0
    return out


def follow(st: Structure, sb: SpeedBasis, bases: certified_roots.Bases, N: np.ndarray, j: np.ndarray,
           p_ref: np.ndarray, v_ref: np.ndarray, W=None, osc: np.ndarray | None = None
           ) -> certified_roots.Followed:
    """The root of each A = A0 + F N_i (N (m, s, n)) that continues (p_ref (m,), v_ref (n, m)), from column j (m,)
    of the speed basis, where certified (module docstring); the rest is left to the caller (certified False)."""
    m, s, n = N.shape
    osc = np.zeros(m, bool) if osc is None else np.asarray(osc, bool)
    p = int(bases.npair[sb.slot])
    c, R, Q, Qr, dN, gq = discs(sb, bases, N, j)
    iso = certified_roots._isolated(c, R, j)
    ok = np.zeros(m, bool)
    lam, x = np.zeros(m, complex), np.zeros((m, n), complex)
    wmax = np.abs(c).max(axis=1)
    again = np.flatnonzero(~iso)
    if again.size:  # the whole B = U^-1 (Br_t + Pr Qr) U formed (O(s n^2)), and certified_roots' refinements
        f = certified_roots.follow(st.A(N[again]), bases, np.full(again.size, sb.slot), p_ref[again],
                                   v_ref[:, again], W, osc[again], j[again],
                                   discs=_formed(sb, p, Qr[again], dN[again], err_scale=gq))
        ok[again], lam[again], x[again], wmax[again] = f.certified, f.p, f.v.T, f.wmax
    go = np.flatnonzero(iso)
    if go.size:
        lg, yg = _rqi(sb, Q[go], c[go, j[go]], j[go])
        xg = yg @ sb.X.T
        with np.errstate(invalid="ignore", divide="ignore"):  # (a vector not converged is zero: not certified)
            xg = xg / np.linalg.norm(xg, axis=1, keepdims=True)
        conv = np.isfinite(lg) & _backward_stable(st, sb, N[go], lg, xg)
        fix = np.flatnonzero(np.isfinite(lg) & ~conv)
        if fix.size:  # not yet backward stable on A itself: certified_roots' iteration on A from there
            lf, xf, cf = certified_roots._rayleigh(st.A(N[go[fix]]), xg[fix], lg[fix], np.tile(sb.D, (fix.size, 1)))
            lg[fix], xg[fix], conv[fix] = lf, xf, cf
        unit = np.zeros(n)
        unit[0] = 1.0
        lg, xg = np.where(conv, lg, 0.0), np.where(conv[:, None], xg, unit)  # (not converged: not certified)
        okg, lam[go], x[go] = certified_roots._certify(c[go], R[go], j[go], lg, xg, p_ref[go], v_ref[:, go], W,
                                                         osc[go])
        ok[go] = okg & conv
    return certified_roots.Followed(ok, lam, x.T, wmax)


def discs(sb: SpeedBasis, bases: certified_roots.Bases, N: np.ndarray, j: np.ndarray) -> tuple:
    """Gershgorin discs of Y A X for each A = A0 + F N_i (N (m, s, n)) in the speed basis (module docstring),
    the rows j (m,) and those whose bounded discs meet row j's summed exactly: (centres (m, n), radii (m, n), Q
    (m, s, n), its real form Qr, N - N_t, the rounding factor of Q)."""
    m, s, n = N.shape
    rows = np.arange(m)
    p = int(bases.npair[sb.slot])
    dN = N - sb.Nt[None]
    Xr = bases.Xr[sb.slot]
    Qr = (dN.reshape(m * s, n) @ Xr).reshape(m, s, n)  # (one product: the same numbers as per mode)
    Q = _q_complex(Qr, p)  # (m, s, n)
    aQ1 = np.abs(Q).sum(axis=2)  # |Q| 1 (m, s)
    na = np.abs(dN) @ sb.aXw  # |N - N_t| |Xr| |U| 1 (m, s)
    PQ_diag = np.einsum("kt,mtk->mk", sb.P, Q)
    c = sb.ct[None] + PQ_diag
    ob = aQ1 @ sb.aP.T  # |P| (|Q| 1): the bound of each row sum of |P Q| (m, n)
    gq = 4 * (n + 2) * U + 2 * U
    err = aQ1 @ sb.eP.T + gq * (na @ sb.aP.T) + 4 * (s + 2) * U * ob  # rounding of P, N - N_t, Q, P Q
    big = 1 + 8 * (n + s + 4) * U  # the rounding of these bounds' own sums
    normB = (sb.off_t + np.abs(sb.ct))[None] + ob + err
    gfac = sb.g / (1 - sb.g)
    base = (err + sb.slack_t[None] + (gfac * normB.max(axis=1))[:, None] + U * np.abs(c)) * big
    R = (sb.off_t[None] + ob) * big + base

    def exact(ii, kk):  # the off-diagonal row sums of |B_t + P Q| of rows kk of modes ii, exactly summed
        row = sb.Bt[kk] + np.einsum("lt,ltn->ln", sb.P[kk], Q[ii])
        a = np.abs(row)
        a[np.arange(kk.size), kk] = 0.0
        return a.sum(axis=1) * big * (1 + 2 * U)

    R[rows, j] = exact(rows, j) + base[rows, j]
    # rows whose bounded discs meet the followed one: summed exactly
    cj, Rj = c[rows, j], R[rows, j]
    meet = np.abs(cj[:, None] - c) <= Rj[:, None] + R
    meet[rows, j] = False
    ii, kk = np.nonzero(meet)
    if ii.size:
        R[ii, kk] = exact(ii, kk) + base[ii, kk]
    return c, R, Q, Qr, dN, gq


def _formed(sb: "SpeedBasis", p: int, Qr: np.ndarray, dN: np.ndarray, err_scale: float) -> tuple:
    """certified_roots._discs's outcome for B = U^-1 Br U, Br = Br_t + Pr Qr (Qr = fl((N - N_t) Xr), (k, s, n)):
    (B, centres, radii, allowance, ||B||_inf bound, Br). The allowance: B_t's (and forming A_t's), the rounding of
    Pr, of N - N_t and Qr, of the product and the sum (gamma_s |Pr| |Qr| and u |Br|, carried by |U^-1| .. |U|), of
    U^-1 .. U (u per part: 4 u of a pair's rows of |Br|), and the inverse's g ||B|| / (1 - g)."""
    k, s, n = Qr.shape
    Br = sb.Brt[None] + sb.Pr[None] @ Qr
    B = np.empty(Br.shape, complex)
    certified_roots._similar(Br, p, B)
    w = sb.w
    aQw = np.abs(Qr) @ w  # |Qr| |U| 1 (k, s)
    na = np.abs(dN) @ sb.aXw
    err = aQw @ sb.eP.T + err_scale * (na @ sb.aPr.T) + 4 * (s + 2) * U * (aQw @ sb.aPr.T)
    rB = np.abs(Br) @ w
    rB[:, :p] = rB[:, p:2 * p] = 0.5 * (rB[:, :p] + rB[:, p:2 * p])
    aB = np.abs(B)
    c = np.diagonal(B, axis1=1, axis2=2).copy()
    rows = aB.sum(axis=2)
    big = 1 + 8 * (n + s + 4) * U
    norm = rows.max(axis=1) * big
    slack = (err + 8 * U * rB + sb.slack_t[None] + (sb.g / (1 - sb.g) * norm)[:, None]) * big
    return B, c, rows - np.abs(c) + slack + 2 * (n + 2) * U * rows, slack, norm, Br  # (the difference's rounding)


def _rqi(sb: SpeedBasis, Q: np.ndarray, sigma: np.ndarray, j: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rayleigh quotient iteration on M_i = diag(d) + P Q_i (d the centres of B_t) in the basis for m modes at once,
    from e_j and the shift sigma (the disc's centre), to the residual n u ||M_i||_F and one step more: (root (m,),
    vector (m, n); NaN where it did not converge). (M - sigma)^-1 by Woodbury with the coordinate j in the
    low-rank part: M - sigma = diag(e) + [P, e_j] [Q; (delta_j - rho) e_j^T], e = delta = d - sigma except e_j =
    rho = max |delta| (so that diag(e) is as well conditioned as the other gaps)."""
    m, s, n = Q.shape
    rows = np.arange(m)
    d, P = sb.ct, sb.P
    y = np.zeros((m, n), complex)
    y[rows, j] = 1.0
    shift = np.array(sigma, complex)
    lam = np.full(m, np.nan, complex)
    out = np.zeros((m, n), complex)
    tol = n * U * (np.linalg.norm(d) + np.linalg.norm(P) * np.linalg.norm(Q, axis=(1, 2)))
    act = np.arange(m)
    met = np.zeros(m, bool)
    eye = np.eye(s + 1)
    qzero = ~Q.any(axis=(1, 2))  # Q_i = 0: M_i = diag(d)
    with np.errstate(all="ignore"):
        for _ in range(STEPS):
            if not act.size:
                break
            k = act.size
            every = k == m  # (act is then 0 .. m - 1: no copies)
            Qa, ja, ya, ra = (Q, j, y.copy(), rows) if every else (Q[act], j[act], y[act], np.arange(k))
            e = d[None] - shift[act][:, None]
            delta_j = e[ra, ja].copy()
            rho = np.abs(e).max(axis=1)
            e[ra, ja] = rho
            kap = delta_j - rho
            einv = 1.0 / e
            Qe = Qa * einv[:, None, :]
            K = np.empty((k, s + 1, s + 1), complex)
            K[:, :s, :s] = (Qe.reshape(k * s, n) @ P).reshape(k, s, s)
            K[:, :s, :s] += eye[:s, :s]
            K[:, :s, s] = Qe[ra, :, ja]
            K[:, s, :s] = (kap / rho)[:, None] * P[ja]
            K[:, s, s] = 1 + kap / rho
            w = ya * einv
            rhs = np.empty((k, s + 1, 1), complex)
            rhs[:, :s] = Qa @ w[:, :, None]
            rhs[:, s, 0] = kap * w[ra, ja]
            sing = None
            exact = (delta_j == 0) & qzero[act]  # M = diag(d) and the shift on its root: K singular,
            if exact.any():  # the vector e_j is M's (the speed basis's own mode at its own matrix): kept below
                K[exact] = eye
            try:
                z = np.linalg.solve(K, rhs)[:, :, 0]
            except np.linalg.LinAlgError:  # a shift on a root of M exactly (e.g. M diagonal: the speed basis's
                # own matrix): that mode keeps its vector (its quotient and residual below), the others go on
                z, sing = np.zeros((k, s + 1), complex), np.zeros(k, bool)
                for i in range(k):
                    try:
                        z[i] = np.linalg.solve(K[i], rhs[i])[:, 0]
                    except np.linalg.LinAlgError:
                        sing[i] = True
            yn = w - (z[:, :s] @ P.T) * einv
            yn[ra, ja] -= z[:, s] * einv[ra, ja]
            if sing is not None:
                yn[sing] = ya[sing]
            yn[exact] = ya[exact]
            yn *= (1.0 / np.sqrt((yn.real ** 2 + yn.imag ** 2).sum(axis=1)))[:, None]
            My = d[None] * yn + (Qa @ yn[:, :, None])[:, :, 0] @ P.T
            q = (yn.conj() * My).sum(axis=1)
            r = My - q[:, None] * yn
            res = np.sqrt((r.real ** 2 + r.imag ** 2).sum(axis=1))
            fin = np.isfinite(q) & np.isfinite(res)
            y[act[fin]] = yn[fin]
            lam[act[fin]] = q[fin]
            finish = fin & met[act]
            out[act[finish]] = yn[finish]
            met[act] = fin & (res <= tol[act])
            shift[act] = np.where(fin, q, shift[act])
            keep = fin & ~finish
            lam[act[~fin]] = np.nan
            act = act[keep]
    lam[act] = np.nan  # not converged within STEPS
    return lam, out


def _backward_stable(st: Structure, sb: SpeedBasis, N: np.ndarray, lam: np.ndarray, x: np.ndarray) -> np.ndarray:
    """certified_roots._rayleigh's stop on A = A0 + F N_i: ||D^-1 (A x - l x)|| <= n u ||D^-1 A D||_F ||D^-1 x||
    for each (l, x) (m,), (m, n); ||D^-1 A D||_F^2 = ||A0'||^2 + 2 <F'^T A0', N'> + <F'^T F', N' N'^T> (N' = N D)."""
    m, s, n = N.shape
    xv = x.T
    Ax = st.A0 @ xv.real + 1j * (st.A0 @ xv.imag)  # (n, m)
    Nx = np.einsum("msn,mn->ms", N, x)
    Ax = Ax.T + Nx @ st.F.T
    r = (Ax - lam[:, None] * x) / sb.D[None]
    xb = x / sb.D[None]
    Nb = N * sb.D[None, None, :]
    fro2 = sb.a0 + 2 * np.einsum("sn,msn->m", sb.C, Nb) + np.einsum("st,mst->m", sb.S, Nb @ Nb.transpose(0, 2, 1))
    fro = np.sqrt(np.maximum(fro2, 0.0))
    return np.linalg.norm(r, axis=1) <= n * U * fro * np.linalg.norm(xb, axis=1)
