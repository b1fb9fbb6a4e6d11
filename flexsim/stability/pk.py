"""p-k method (Hassig; Steele 1982 App. B eqs. B-1 to B-8), on frequency-domain models (flexsim.linear.frequency:
the aerodynamic operator Z(omega) of the model's aerodynamic parts; strips: Theodorsen's function).

At each speed and for each tracked mode, the reduced frequency is iterated until the input k matches the k of
the computed root: with the operator at that frequency (strips: C(k_j) for every strip, k_j = omega b_j / U_j),
its real part stays in the stiffness and its imaginary part enters as damping Im Z / omega * p, which makes the
eigenproblem real (eq. B-3, B-4). At zero damping the result is exact (the k method's flutter point). Quasi-steady p-k
(eq. B-9) is C = 1 and needs no iteration: it is the p method on the quasi-steady model. Roots are followed
by the one tracker (tracking.py); a crossing counts as in the p method (sweep.py: beyond the neutral band,
confirmed by the refinement, else a note).

Cost: the modes of one speed iterate together, their eigenproblems stacked in one call (numpy's batched
eig), and each speed starts from the frequencies extrapolated from the two speeds before it. From CERTIFY_STATES
states on (an exact beam's 80), a mode's root is followed from the eigenvectors of its last full eigenproblem
by Rayleigh quotient iteration wherever Gershgorin discs certify that it is the root the tracker would have
picked among all of them (certified_roots.py), and the full eigenproblem is solved only where they do not. From
SPEED_BASIS_MIN modes on, each speed's first iteration solves the full eigenproblem of the highest-frequency mode
and the other modes follow first from its basis, each from the column of its tracker's pick among that problem's
roots (their pencils differ only by the transfers' change with frequency, small at high reduced frequency: on
Goland's exact wing the whole similarity of the first-order refinement is needed for 266 of its ~4350 pencils
instead of 1523 from the modes' own bases of earlier speeds), and from their own bases where it does not certify:
the same roots to LAPACK's own rounding of them (ill-conditioned roots of an exact beam move by 1e-10 when its
matrix is perturbed by one rounding; eig's own spread), so the iteration ends where it did unless a step lies
within that rounding of the tolerance K_TOL, and then within K_TOL of it.

With strips (low_rank.py; from CERTIFY_STATES states on) a mode's state matrix at omega is A0 + F N(omega), rank s
(the strips) over one matrix of the speed (Woodbury: one solve of E per speed instead of one per pencil), and the
modes follow from the speed basis through the rank-s term alone: discs in O(s n), the root by Rayleigh quotient
iteration in the basis, checked on A; where not certified there, from the same basis by certified_roots with B
formed from that term, then as above. A mode the speed basis did not certify goes to its own basis first at the
next OWN_SPEEDS speeds. On Goland's exact wing: 3939 of its 4306 pencils certified through the rank-s term, the
roots within 5.4e-8 of their modulus of those of E_k^-1 J_k solved (95.9 % within 1e-9; another BLAS kernel moves
main's by 1.3e-7), the flutter speed by 9e-12.

From the second speed on (rank-s form), the speed basis is the speed before's refreshed to this speed's top-mode
matrix by first-order steps (certified_roots.Bases.refresh: X <- X (I + Z), quadratic, three steps at most speeds)
instead of that mode's full eigenproblem, and every mode follows from it, the top one too; where the refresh does
not converge (roots too close for first order) the eigenproblem is solved as before. Any basis is one for the
discs: the certificate is unchanged, the refreshed basis only has to make them small (on Goland's exact wing the
off-diagonal row sums of its Y A X are 2e-13 of the diagonal entries (median), LAPACK's eigenbasis's 2e-12). There:
74 full eigenproblems instead of 171, the roots within 2e-8 of their modulus of those with the eigenproblem, the
flutter speed by 2e-11.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import scipy.linalg as sla

from ..errors import AnalysisError
from ..linear.frequency import FrequencyDomainModel
from ..numerics import bracketed_root, linear_algebra
from . import certified_roots, low_rank, tracking
from .modes import Mode
from .sweep import NEUTRAL_RTOL, ROUNDOFF

K_TOL = 1e-6
K_ZERO = 1e-7  # below this a root is treated as aperiodic (C(0) = 1)
RELAX_AT = (8, 40, 100)  # iterations after which the fixed-point step is halved
SECANT_MAX = 10.0  # a secant step may be at most this many fixed-point steps
CERTIFY_STATES = 32  # from this many states on, roots are followed from eigenbases where certified (solve_modes)
SHARE_MIN = 4  # from this many full eigenproblems at one iteration on, only representatives are solved (solve_modes)
SHARE_GROUP = 4  # one representative per this many of them
SPEED_BASIS_MIN = 4  # from this many modes on, each speed's first iteration solves one full eigenproblem whose
# basis the others follow from first (solve_modes)
OWN_SPEEDS = 4  # a mode the speed basis did not certify goes to its own basis first at this many next speeds


@dataclass
class PKMode:
    mode: Mode
    p: np.ndarray  # (n_speeds,) converged roots
    k: np.ndarray
    iterations: np.ndarray
    converged: np.ndarray
    sign: np.ndarray  # -1 stable, 0 neutral, +1 unstable (beyond the neutral band)

    @property
    def name(self) -> str:
        return self.mode.name


@dataclass
class PKResult:
    speeds: np.ndarray
    modes: list[PKMode]
    flutter: list[tuple[float, float, Mode, FrequencyDomainModel]] = field(default_factory=list)  # (V, omega, ...)
    notes: list[str] = field(default_factory=list)


@dataclass
class Roots:
    """The converged p-k roots of m modes at one speed."""

    p: np.ndarray  # (m,) complex
    v: np.ndarray  # (n, m) unit eigenvectors
    k: np.ndarray  # (m,) reduced frequency
    iterations: np.ndarray
    converged: np.ndarray
    sign: np.ndarray
    bases: certified_roots.Bases | None = None  # the modes' last full eigenbases (certified_roots.py)


def _state_matrices(E: np.ndarray, J: np.ndarray) -> np.ndarray | None:
    """E_i^-1 J_i for a stack of pencils, or None if an E_i is singular (or the solve overflows)."""
    try:
        with np.errstate(all="raise"):
            return np.linalg.solve(E, J)
    except (np.linalg.LinAlgError, FloatingPointError):
        return None


def _eig_each(E: np.ndarray | None, J: np.ndarray | None, A: np.ndarray | None = None, pencils=None
              ) -> tuple[np.ndarray, np.ndarray]:
    """Eigenpairs of A_i = E_i^-1 J_i (given, or solved here) for a stack of pencils (unit-norm vectors); QZ one
    by one if an E_i is singular (E, J None: ``pencils()`` gives them where needed)."""
    try:
        with np.errstate(all="raise"):
            w, v = np.linalg.eig(np.linalg.solve(E, J) if A is None else A)
    except (np.linalg.LinAlgError, FloatingPointError):
        if E is None:
            E, J = pencils()
        with linear_algebra("the p-k eigenproblem (QZ)"):
            pairs = [sla.eig(Ji, Ei) for Ei, Ji in zip(E, J)]
        w, v = np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])
    return w, v / np.linalg.norm(v, axis=1, keepdims=True)


def _spread(count: int, group: int) -> np.ndarray:
    """About count / group positions spread evenly over range(count), the ends included."""
    return np.unique(np.round(np.linspace(0, count - 1, -(-count // group))).astype(int))


def solve_modes(fd: FrequencyDomainModel, V: float, b_ref: float, p_start: np.ndarray, v_start: np.ndarray,
                omega_start: np.ndarray | None = None, max_iter: int = 200,
                bases: certified_roots.Bases | None = None) -> Roots:
    """Converge the p-k roots that continue (p_start (m,), v_start (n, m)) at speed V, from the frequencies
    omega_start (default |Im p_start|).

    Fixed-point iteration on omega (Steele's "lining up"), accelerated by secant steps on its residual for the
    first iterations, then plain and under-relaxed so that heavily damped modes, where the plain iteration
    oscillates, converge too. Each mode's root is the one the tracker picks among its pencil's roots; from
    CERTIFY_STATES states on it is followed from this speed's basis (slot m of ``bases``: module docstring) or
    the mode's last full eigenbasis (``bases``, kept in the result for the next speed) where that is certified to
    give the same root (certified_roots.py), else the full eigenproblem is solved."""
    W = fd.linear.mass_metric
    p, v = np.array(p_start, complex), np.array(v_start, complex)
    m = p.size
    if bases is None and v.shape[0] >= CERTIFY_STATES:
        bases = certified_roots.Bases.empty(m + 1, v.shape[0])  # slot m: this speed's basis (SPEED_BASIS_MIN)
    on_speed = np.zeros(m, bool)  # the modes followed from this speed's basis (slot m), each from its column
    col_speed = np.zeros(m, int)
    omega = np.abs(p.imag) if omega_start is None else np.array(omega_start, float)
    relax = np.ones(m)
    k, wmax = np.zeros(m), np.zeros(m)
    its, ok = np.full(m, max_iter), np.zeros(m, bool)
    om_prev, g_prev = np.zeros(m), np.zeros(m)
    active = np.arange(m)
    st = low_rank.Structure.of(fd) if bases is not None else None  # A(omega) = A0 + F N(omega) (low_rank.py)
    sb = None  # this speed's basis for the rank-s discs (low_rank.SpeedBasis)
    for it in range(1, max_iter + 1):
        om = omega[active]
        periodic = om * b_ref / V > K_ZERO
        om_eff = np.where(periodic, om, 0.0)  # the aperiodic ones at omega = 0 (C(0) = 1)
        wood = False
        if st is not None:
            Nm, good = st.N(om_eff)
            wood = bool(good.all())  # else this iteration solves E_k^-1 J_k as without the rank-s form
        if wood:
            E = J = None
            A = np.empty((active.size,) + fd.E.shape)
            formed = np.zeros(active.size, bool)
        else:
            E, J = fd.pair_each(om_eff)
        p_ref, v_ref = p[active], v[:, active]
        osc = p_ref.imag > 0

        def state(sel):  # the state matrices of the modes at positions sel (formed where not yet: rank-s form)
            if wood:
                need = sel[~formed[sel]]
                if need.size:
                    A[need] = st.A(Nm[need])
                    formed[need] = True
            return None if A is None else A[sel]

        def pairs_of(sel):
            return lambda: fd.pair_each(om_eff[sel])

        def solve_full(sel):  # the full eigenproblems of the modes at positions sel (the tracker's pick)
            w, vv = _eig_each(None if E is None else E[sel], None if J is None else J[sel], state(sel),
                              pairs_of(sel))
            cand = (w.imag >= -1e-12) | ~osc[sel][:, None]
            j = tracking.follow_each(p_ref[sel], v_ref[:, sel], w, vv, W, cand)
            rows = np.arange(sel.size)
            p[active[sel]], v[:, active[sel]] = w[rows, j], vv[rows, :, j].T
            wmax[active[sel]] = np.abs(w).max(axis=1, initial=0.0)
            if bases is not None:
                bases.set(active[sel], vv, j, state(sel))
            return w, vv

        if not wood:
            A = _state_matrices(E, J) if bases is not None else None
        full = np.ones(active.size, bool)

        def take(sel, f):  # the roots certified_roots.follow certified, of the modes at positions sel
            got = sel[f.certified]
            p[active[got]], v[:, active[got]] = f.p[f.certified], f.v[:, f.certified]
            wmax[active[got]] = f.wmax[f.certified]
            full[got] = False

        if A is not None and it == 1 and active.size >= SPEED_BASIS_MIN:
            # this speed's basis: of the highest-frequency mode's pencil (the nearest to the others' at this speed:
            # their pencils differ by the transfers' change with frequency, small at high reduced frequency), kept
            # in slot m: the speed before's refreshed to its matrix (rank-s form), else its full eigenproblem,
            # shared by the others from the column of the root the tracker picks among its roots (its own slot may
            # be refreshed later at this speed)
            top = int(np.argmax(om))
            on_speed[:] = False
            sb = None
            if wood and bases.refresh(m, state(np.array([top]))[0]):
                # the speed before's basis refreshed to the top mode's matrix (Bases.refresh): no eigenproblem;
                # every mode follows from it, the top one too, from the column the tracker picks among its centres
                sb = low_rank.SpeedBasis.of(st, bases, m, A[top], Nm[top])
            if sb is not None:
                cand = (sb.ct.imag >= -1e-12)[None, :] | ~osc[:, None]
                col_speed[active] = tracking.follow_shared(p_ref, v_ref, sb.ct, bases.X[m], W, cand)
                on_speed[active] = True
            else:
                w_top, vv_top = solve_full(np.array([top]))
                full[top] = False
                rest_ = np.flatnonzero(np.arange(active.size) != top)
            if sb is None and bases.known[active[top]]:
                bases.share(np.array([m]), active[[top]], np.zeros(1, int))  # (its j unused: col_speed)
                cand = (w_top.imag >= -1e-12) | ~osc[rest_][:, None]
                jo = tracking.follow_shared(p_ref[rest_], v_ref[:, rest_], w_top[0], vv_top[0], W, cand)
                col_speed[active[rest_]] = bases.pos[m, jo] if bases.pos is not None else jo
                on_speed[active[rest_]] = True
                if wood:
                    sb = low_rank.SpeedBasis.of(st, bases, m, A[top], Nm[top])
                    if sb is not None:  # the top mode too, at its later iterations (its own column)
                        col_speed[active[top]], on_speed[active[top]] = bases.j[active[top]], True
        sp = np.flatnonzero(full & on_speed[active])
        if wood and sb is not None and sp.size:  # first through the rank-s term alone (low_rank.py)
            if it == 1:  # a mode the speed basis did not certify: from its own basis first for OWN_SPEEDS speeds
                if bases.own_first is None:
                    bases.own_first = np.zeros(m, int)
                skip = (bases.own_first[active[sp]] > 0) & bases.known[active[sp]]
                bases.own_first[active[sp[skip]]] -= 1
                on_speed[active[sp[skip]]] = False
                sp = sp[~skip]
            f = low_rank.follow(st, sb, bases, Nm[sp], col_speed[active[sp]], p_ref[sp], v_ref[:, sp], W, osc[sp])
            take(sp, f)
            on_speed[active[sp[~f.certified]]] = False  # (its discs and refinements were this basis's already)
            if it == 1:
                bases.own_first[active[sp]] = np.where(f.certified, 0, OWN_SPEEDS)
            sp = sp[:0]
        if A is not None and sp.size:
            f = certified_roots.follow(state(sp), bases, np.full(sp.size, m), p_ref[sp], v_ref[:, sp], W, osc[sp],
                                       j=col_speed[active[sp]])
            take(sp, f)
            on_speed[active[sp[~f.certified]]] = False  # from their own bases from now on at this speed
        if A is not None and (full & bases.known[active]).any() and not (it == 1 and bases.stale):
            have = np.flatnonzero(full & bases.known[active])
            f = certified_roots.follow(state(have), bases, active[have], p_ref[have],
                                       v_ref[:, have], W, osc[have])
            if it == 1 and have.size >= SHARE_MIN and 2 * f.certified.sum() < have.size:
                bases.stale = True  # an earlier speed's bases: the model changes too much between speeds
            take(have, f)

        rest = np.flatnonzero(full)
        shared = bases is not None and A is not None and rest.size >= SHARE_MIN
        reps = rest[_spread(rest.size, SHARE_GROUP)] if shared else rest
        if reps.size:
            w, vv = solve_full(reps)
        others = np.setdiff1d(rest, reps)
        if others.size:  # from the nearest representative's fresh basis (same speed; module docstring)
            near = np.abs(active[others][:, None] - active[reps][None, :]).argmin(axis=1)
            usable = bases.known[active[reps[near]]]
            others, near = others[usable], near[usable]
            cand = (w[near].imag >= -1e-12) | ~osc[others][:, None]
            bases.share(active[others], active[reps[near]],
                        tracking.follow_each(p_ref[others], v_ref[:, others], w[near], vv[near], W, cand))
            f = certified_roots.follow(state(others), bases, active[others], p_ref[others], v_ref[:, others], W,
                                       osc[others])
            got = others[f.certified]
            p[active[got]], v[:, active[got]] = f.p[f.certified], f.v[:, f.certified]
            wmax[active[got]] = f.wmax[f.certified]
            full[got] = False
            still = np.setdiff1d(rest, np.concatenate([reps, got]))
            if still.size:
                solve_full(still)
        target = np.abs(p[active].imag)
        conv = np.abs(target - om) * b_ref / V < K_TOL
        done = active[conv]
        k[done], its[done], ok[done] = target[conv] * b_ref / V, it, True
        if it in RELAX_AT:
            relax[active] *= 0.5
        g = target - om  # the fixed-point residual
        step = relax[active] * g
        if it > 1 and it < RELAX_AT[0]:  # secant on the residual (Steffensen's acceleration), bounded
            dg = g - g_prev[active]
            with np.errstate(divide="ignore", invalid="ignore"):
                sec = -g * (om - om_prev[active]) / dg
            use = np.isfinite(sec) & (dg != 0) & (np.abs(sec) <= SECANT_MAX * np.abs(g)) & (om + sec >= 0)
            step = np.where(use, sec, step)
        # a real root at this k: the fixed point is k -> 0+ (C(0) = 1 may give a complex root, so there is no
        # fixed point at k = 0 itself): step straight to a k inside the tolerance instead of halving towards it
        real = target * b_ref / V <= K_ZERO
        step = np.where(real & (om * b_ref / V >= K_TOL), 0.5 * K_TOL * V / b_ref - om, step)
        om_prev[active], g_prev[active] = om, g
        omega[active] = om + step
        active = active[~conv]
        if not active.size:
            break
    k[active] = omega[active] * b_ref / V
    band = NEUTRAL_RTOL * np.abs(p) + ROUNDOFF * wmax
    sign = np.where(p.real < -band, -1, np.where(p.real > band, 1, 0))
    return Roots(p, v, k, its, ok, sign, bases)


def pk_method(fd_of: Callable[[float], FrequencyDomainModel], speeds, start_roots: list[tuple[complex, np.ndarray]],
              modes: list[Mode], b_ref: float, rtol: float = 1e-5,
              exact_of: Callable[[float], FrequencyDomainModel] | None = None) -> PKResult:
    """Track each start root (oscillatory modes) over ``speeds`` and refine flutter crossings. ``fd_of`` gives
    the frequency-domain model at a speed (e.g. from a checked speed polynomial); ``exact_of`` (default
    ``fd_of``) the one a reported crossing is evaluated on."""
    speeds = np.asarray(speeds, dtype=float)
    nm = len(start_roots)
    P = np.empty((nm, speeds.size), complex)
    K = np.empty((nm, speeds.size))
    its = np.empty((nm, speeds.size), int)
    ok = np.empty((nm, speeds.size), bool)
    S = np.empty((nm, speeds.size), int)
    vecs = []
    p_cur = np.array([p for p, _ in start_roots], complex)
    v_cur = np.column_stack([v for _, v in start_roots]) if nm else np.zeros((0, 0))
    bases = None
    for i, V in enumerate(speeds):
        if not nm:
            break
        omega0 = None
        if i >= 3:  # warm start: the frequencies extrapolated along the speed (quadratic through the last three)
            back = slice(i - 3, i)
            w = np.abs(P[:, back].imag)
            x = speeds[back]
            L = [np.prod([(V - x[b]) / (x[a] - x[b]) for b in range(3) if b != a]) for a in range(3)]
            guess = w @ np.array(L)
            omega0 = np.where(ok[:, back].all(axis=1), np.maximum(guess, 0.0), w[:, -1])
        r = solve_modes(fd_of(V), V, b_ref, p_cur, v_cur, omega0, bases=bases)  # one model per speed
        bases = r.bases
        P[:, i], K[:, i], its[:, i], ok[:, i], S[:, i] = r.p, r.k, r.iterations, r.converged, r.sign
        vecs.append(r.v)
        p_cur, v_cur = r.p, r.v
    res = PKResult(speeds, [PKMode(m, P[j], K[j], its[j], ok[j], S[j]) for j, m in enumerate(modes)])
    exact_of = exact_of or fd_of
    for j, m in enumerate(res.modes):
        last_stable = None
        for i in range(speeds.size):
            if m.sign[i] < 0:
                last_stable = i
            elif m.sign[i] > 0 and last_stable is not None:
                i0 = last_stable
                last_stable = None
                if not (m.p[i0].imag > 0 and m.p[i].imag > 0):
                    continue
                V1, V2 = speeds[i0], speeds[i]
                if not (m.converged[i0] and m.converged[i]):
                    res.notes.append(f"p-k: {m.name} did not converge near {V1:.6g}-{V2:.6g} m/s; its crossing "
                                     "there is not reported")
                    continue
                p1, v1 = m.p[i0 : i0 + 1], vecs[i0][:, j : j + 1]

                def re(V, p1=p1, v1=v1):
                    return solve_modes(fd_of(V), V, b_ref, p1, v1).p[0].real

                try:
                    Vc = bracketed_root(re, V1, V2, xtol=rtol * V1, rtol=1e-12)
                    fd = exact_of(Vc)
                    pc = solve_modes(fd, Vc, b_ref, p1, v1).p[0]
                except AnalysisError as e:
                    res.notes.append(f"p-k: the crossing of {m.name} between {V1:.6g} and {V2:.6g} m/s could not "
                                     f"be refined ({e}) and is not reported")
                    continue
                res.flutter.append((Vc, abs(pc.imag), m.mode, fd))
    res.flutter.sort(key=lambda f: f[0])
    return res
