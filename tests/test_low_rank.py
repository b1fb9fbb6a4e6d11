"""The p-k's rank-s form (flexsim/stability/low_rank.py) on a small strip model: its state matrices are the solved
E_k^-1 J_k to rounding, its discs hold every root, its certified roots are the tracker's pick among all roots of
the same matrix to rounding, and the p-k at one speed gives the roots it gives without the form."""

from types import SimpleNamespace

import numpy as np

from flexsim.aero.strip_transfer import StripTransfer
from flexsim.linear.frequency import FrequencyDomainModel
from flexsim.linear.model import AeroCoupling
from flexsim.stability import certified_roots, low_rank, pk, tracking

N_STATES, N_STRIPS = 40, 8


def _model(seed=3):
    """n = 40 states, 8 strips: E = I + small, J0 = E A with 20 lightly damped pairs (2 to 400 rad/s), the
    strips' loads G and their angle of attack per state H of the size of A's terms."""
    rng = np.random.default_rng(seed)
    n, s = N_STATES, N_STRIPS
    freqs = np.geomspace(2.0, 400.0, n // 2)
    blocks = np.zeros((n, n))
    for i, w in enumerate(freqs):
        blocks[2 * i:2 * i + 2, 2 * i:2 * i + 2] = [[-0.02 * w, w], [-w, -0.02 * w]]
    V = np.eye(n) + 0.2 * rng.standard_normal((n, n)) / np.sqrt(n)
    A = V @ blocks @ np.linalg.inv(V)
    E = np.eye(n) + 0.05 * rng.standard_normal((n, n)) / np.sqrt(n)
    G = 0.03 * rng.standard_normal((n, s)) * freqs.mean() / np.sqrt(s)
    H = rng.standard_normal((s, n)) / np.sqrt(n)
    transfer = StripTransfer(np.full(s, 60.0), np.linspace(0.3, 0.6, s))
    return FrequencyDomainModel(E, E @ A, (AeroCoupling(G, H, transfer),), SimpleNamespace(mass_metric=None))


def test_state_matrices_of_the_rank_s_form_are_the_solved_ones_to_rounding():
    fd = _model()
    st = low_rank.Structure.of(fd)
    assert st is not None
    omega = np.array([0.0, 3.0, 40.0, 350.0])
    N, good = st.N(omega)
    assert good.all()
    E, J = fd.pair_each(omega)
    direct = np.linalg.solve(E, J)
    A = st.A(N)
    assert np.abs(A - direct).max() <= 1e-12 * np.abs(direct).max()


def _speed_basis(fd, st, omega_top):
    """The speed basis of the top mode (slot 1 of two), as pk.solve_modes sets it."""
    N_t, _ = st.N(np.array([omega_top]))
    A_t = st.A(N_t)
    w, vv = np.linalg.eig(A_t)
    vv = vv / np.linalg.norm(vv, axis=1, keepdims=True)
    bases = certified_roots.Bases.empty(2, A_t.shape[1])
    bases.set(np.array([1]), vv, np.array([int(np.argmax(w.imag))]), A_t)
    return bases, low_rank.SpeedBasis.of(st, bases, 1, A_t[0], N_t[0]), w[0], vv[0]


def test_rank_s_discs_hold_every_root_and_an_isolated_one_exactly_one():
    """For every mode's matrix at its own frequency: each eigenvalue of A0 + F N lies in a disc, and each isolated
    disc of a followed root holds exactly one eigenvalue."""
    fd = _model()
    st = low_rank.Structure.of(fd)
    w_t = np.linalg.eigvals(st.A(st.N(np.array([0.0]))[0])[0])
    bases, sb, w, vv = _speed_basis(fd, st, np.abs(w_t.imag).max())
    up = np.flatnonzero(w.imag > 0)
    N, _ = st.N(np.abs(w.imag[up]))
    j = bases.pos[1, up]
    c, R, *_ = low_rank.discs(sb, bases, N, j)
    A = st.A(N)
    isolated = certified_roots._isolated(c, R, j)
    assert isolated.sum() >= up.size // 3
    for i in range(up.size):
        lam = np.linalg.eigvals(A[i])
        inside = np.abs(lam[:, None] - c[i][None, :]) <= R[i][None, :]
        assert inside.any(axis=1).all()
        if isolated[i]:
            assert inside[:, j[i]].sum() == 1


def test_rank_s_roots_are_the_trackers_pick_to_rounding():
    """Every mode followed from the speed basis at a frequency 5 % off its root's (the k iteration's first step):
    a third or more certified, each certified root the tracker's pick among all roots of A0 + F N (numpy's eig) to 1e-10."""
    fd = _model()
    st = low_rank.Structure.of(fd)
    w_t = np.linalg.eigvals(st.A(st.N(np.array([0.0]))[0])[0])
    bases, sb, w, vv = _speed_basis(fd, st, np.abs(w_t.imag).max())
    up = np.flatnonzero(w.imag > 0)
    N, _ = st.N(1.05 * np.abs(w.imag[up]))
    p_ref, v_ref = w[up], vv[:, up]
    f = low_rank.follow(st, sb, bases, N, bases.pos[1, up], p_ref, v_ref, None, np.ones(up.size, bool))
    assert f.certified.sum() >= up.size // 3
    A = st.A(N)
    lam, X = np.linalg.eig(A)
    X = X / np.linalg.norm(X, axis=1, keepdims=True)
    pick = tracking.follow_each(p_ref, v_ref, lam, X, None, lam.imag >= -1e-12)
    truth = lam[np.arange(up.size), pick]
    ok = f.certified
    assert np.all(np.abs(f.p[ok] - truth[ok]) <= 1e-10 * np.abs(truth[ok]))
    mac = np.abs(np.einsum("nm,mn->m", f.v[:, ok].conj(), X[ok, :, pick[ok]]))
    assert np.all(mac > 1 - 1e-8)


def test_pk_roots_with_and_without_the_rank_s_form(monkeypatch):
    """pk.solve_modes at one speed from the quasi-steady roots: the same roots to 1e-9 (relative) and the same
    iterations with the rank-s form (most pencils certified through it) and without it (E_k^-1 J_k solved)."""
    fd = _model()
    assert fd.E.shape[0] >= pk.CERTIFY_STATES
    A_qs = np.linalg.solve(fd.E, fd.J0 + fd.Z_each(np.zeros(1), quasi_steady=True)[0].real)
    w, vv = np.linalg.eig(A_qs)
    up = np.flatnonzero(w.imag > 0)
    p0, v0 = w[up], vv[:, up] / np.linalg.norm(vv[:, up], axis=0)
    calls = []
    original = low_rank.follow

    def counting(*a, **k):
        f = original(*a, **k)
        calls.append(f.certified.sum())
        return f

    monkeypatch.setattr(low_rank, "follow", counting)
    with_form = pk.solve_modes(fd, 60.0, 0.45, p0, v0)
    assert sum(calls) >= up.size // 2
    monkeypatch.setattr(low_rank.Structure, "of", classmethod(lambda cls, fd: None))
    without = pk.solve_modes(fd, 60.0, 0.45, p0, v0)
    assert with_form.converged.all() and without.converged.all()
    assert np.all(np.abs(with_form.p - without.p) <= 1e-9 * np.abs(without.p))
    assert np.array_equal(with_form.iterations, without.iterations)


def test_an_ill_conditioned_K_takes_the_solved_state_matrices_as_without_the_form(monkeypatch):
    """Where a mode's K = I - H F Di is worse conditioned than K_COND, that iteration solves E_k^-1 J_k as the p-k
    without the rank-s form does: with K_COND = 0 (every K refused) the roots are those of the form's absence bit for
    bit."""
    fd = _model()
    A_qs = np.linalg.solve(fd.E, fd.J0 + fd.Z_each(np.zeros(1), quasi_steady=True)[0].real)
    w, vv = np.linalg.eig(A_qs)
    up = np.flatnonzero(w.imag > 0)
    p0, v0 = w[up], vv[:, up] / np.linalg.norm(vv[:, up], axis=0)
    monkeypatch.setattr(low_rank, "K_COND", 0.0)
    refused = pk.solve_modes(fd, 60.0, 0.45, p0, v0)
    monkeypatch.setattr(low_rank.Structure, "of", classmethod(lambda cls, fd: None))
    without = pk.solve_modes(fd, 60.0, 0.45, p0, v0)
    assert np.array_equal(refused.p, without.p) and np.array_equal(refused.v, without.v)
    assert np.array_equal(refused.iterations, without.iterations)


def test_a_refreshed_speed_basis_diagonalizes_the_next_matrix_and_a_far_one_is_refused():
    """Bases.refresh: the eigenbasis of the top mode's matrix at one frequency, refreshed to the matrix at a nearby
    one without an eigenproblem, is that matrix's eigenbasis to rounding (Y A X diagonal to 1e-11 of its entries,
    its diagonal the eigenvalues to 1e-11, X = Xr U exactly, ||Y X - I|| small); a matrix too far (first-order
    couplings beyond Z_ENTRY) is refused and the basis left as it was."""
    fd = _model()
    st = low_rank.Structure.of(fd)
    bases, _, _, _ = _speed_basis(fd, st, 300.0)
    N2, _ = st.N(np.array([330.0]))
    A2 = st.A(N2)[0]
    before = {f: getattr(bases, f)[1].copy() for f in ("X", "Y", "Xr", "Yr", "D", "g")}
    assert bases.refresh(1, A2)
    X, Y, p = bases.X[1], bases.Y[1], int(bases.npair[1])
    assert not np.array_equal(X, before["X"])
    B = Y @ A2 @ X
    d = np.diagonal(B)
    off = np.abs(B - np.diag(d)).max()
    assert off <= 1e-11 * np.abs(d).max()
    w = np.linalg.eigvals(A2)
    assert all(np.abs(w - di).min() <= 1e-11 * np.abs(w).max() for di in d)
    Xr = bases.Xr[1]
    assert np.array_equal(X[:, :p], Xr[:, :p] + 1j * Xr[:, p:2 * p]) and np.array_equal(X[:, p:2 * p], X[:, :p].conj())
    assert np.array_equal(X[:, 2 * p:], Xr[:, 2 * p:].astype(complex))
    assert bases.g[1] < 1e-8 and np.abs(Y @ X - np.eye(X.shape[0])).max() < 1e-10
    assert np.allclose(np.linalg.norm(X, axis=0), 1.0, rtol=1e-12, atol=0)
    far = fd.E.shape[0]
    rng = np.random.default_rng(7)
    A_far = A2 + 0.5 * np.abs(w).max() * rng.standard_normal((far, far)) / np.sqrt(far)
    kept = bases.X[1].copy()
    assert not bases.refresh(1, A_far)
    assert np.array_equal(bases.X[1], kept)


def test_pk_roots_with_and_without_the_refreshed_speed_basis(monkeypatch):
    """pk.solve_modes at two speeds (the bases carried): at the second the speed basis is the first's refreshed
    (Bases.refresh) instead of the top mode's eigenproblem; the roots are those with the eigenproblem to 1e-9
    (relative) and the iterations the same."""
    fd1, fd2 = _model(), _model()
    A_qs = np.linalg.solve(fd1.E, fd1.J0 + fd1.Z_each(np.zeros(1), quasi_steady=True)[0].real)
    w, vv = np.linalg.eig(A_qs)
    up = np.flatnonzero(w.imag > 0)
    p0, v0 = w[up], vv[:, up] / np.linalg.norm(vv[:, up], axis=0)
    used = []
    original = certified_roots.Bases.refresh

    def counting(self, slot, A):
        r = original(self, slot, A)
        used.append(r)
        return r

    def run():
        r1 = pk.solve_modes(fd1, 60.0, 0.45, p0, v0)
        return pk.solve_modes(fd2, 66.0, 0.45, r1.p, r1.v, bases=r1.bases)

    monkeypatch.setattr(certified_roots.Bases, "refresh", counting)
    refreshed = run()
    assert any(used)
    monkeypatch.setattr(certified_roots.Bases, "refresh", lambda self, slot, A: False)
    eig = run()
    assert refreshed.converged.all() and eig.converged.all()
    assert np.all(np.abs(refreshed.p - eig.p) <= 1e-9 * np.abs(eig.p))
    assert np.array_equal(refreshed.iterations, eig.iterations)
