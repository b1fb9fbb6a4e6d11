"""The certified root following of the p-k (flexsim/stability/certified_roots.py) against the full eigenproblem
and the tracker's choice among all roots (numpy's eig + tracking.follow_each): where it certifies, the same root
to rounding; where the tracker would pick another root, it does not certify its own."""

import numpy as np

from flexsim.stability import certified_roots, tracking


def _matrix(values, rng, scale):
    """A real matrix with the given eigenvalues (closed under conjugation), its states scaled by ``scale`` (as an
    exact beam's rates against its coordinates)."""
    n = len(values)
    blocks, i = np.zeros((n, n)), 0
    while i < n:
        lam = values[i]
        if abs(lam.imag) > 0:
            blocks[i:i + 2, i:i + 2] = [[lam.real, lam.imag], [-lam.imag, lam.real]]
            i += 2
        else:
            blocks[i, i] = lam.real
            i += 1
    V = np.eye(n) + 0.3 * rng.standard_normal((n, n))
    S = np.diag(scale)
    return S @ V @ blocks @ np.linalg.inv(V) @ np.linalg.inv(S)


def _tracker(A, p_ref, v_ref):
    w, vv = np.linalg.eig(A)
    vv = vv / np.linalg.norm(vv, axis=1, keepdims=True)
    cand = (w.imag >= -1e-12) | ~(p_ref.imag > 0)[:, None]
    j = tracking.follow_each(p_ref, v_ref, w, vv, None, cand)
    return w[np.arange(len(j)), j]


def test_followed_roots_are_the_trackers_to_rounding():
    """Eigenvalues 2 +- 40j, 5 +- 300j, -1 +- 3000j and a real -7, the states scaled 1 to 1e-4: every root followed
    from the basis of a matrix 1e-6 away (relative, entry by entry) is certified and equals the tracker's pick to 1e-12, the real
    one exactly real."""
    rng = np.random.default_rng(1)
    values = np.array([2 + 40j, 2 - 40j, 5 + 300j, 5 - 300j, -1 + 3000j, -1 - 3000j, -7.0])
    A0 = _matrix(values, rng, np.logspace(0, -4, 7))
    A = A0 * (1 + 1e-6 * rng.standard_normal(A0.shape))
    w0, X0 = np.linalg.eig(A0)
    X0 = X0 / np.linalg.norm(X0, axis=0)
    keep = [k for k in range(7) if w0[k].imag >= 0]
    m = len(keep)
    bases = certified_roots.Bases.empty(m, 7)
    bases.set(np.arange(m), np.repeat(X0[None], m, axis=0), np.array(keep), np.repeat(A0[None], m, axis=0))
    p_ref, v_ref = w0[keep], X0[:, keep]
    f = certified_roots.follow(np.repeat(A[None], m, axis=0), bases, np.arange(m), p_ref, v_ref, None,
                               p_ref.imag > 0)
    truth = _tracker(np.repeat(A[None], m, axis=0), p_ref, v_ref)
    assert f.certified.all()
    assert np.allclose(f.p, truth, rtol=1e-12, atol=0)
    real = np.flatnonzero(truth.imag == 0)
    assert real.size == 1 and f.p[real[0]].imag == 0 and np.isrealobj(f.v[:, real[0]].real)
    assert np.all(f.v[:, real[0]].imag == 0)


def test_not_certified_where_the_tracker_picks_another_root():
    """Two close pairs, 10 +- 1j and 10.4 +- 1.1j: followed from the basis column of 10 + 1j with the reference at
    the other root (its value and vector), the tracker picks 10.4 + 1.1j; the follower must not certify 10 + 1j."""
    rng = np.random.default_rng(2)
    values = np.array([10 + 1j, 10 - 1j, 10.4 + 1.1j, 10.4 - 1.1j, -50.0])
    A = _matrix(values, rng, np.ones(5))
    w, X = np.linalg.eig(A)
    X = X / np.linalg.norm(X, axis=0)
    j = int(np.argmin(np.abs(w - (10 + 1j))))
    o = int(np.argmin(np.abs(w - (10.4 + 1.1j))))
    bases = certified_roots.Bases.empty(1, 5)
    bases.set(np.arange(1), X[None], np.array([j]), A[None])
    p_ref, v_ref = w[[o]], X[:, [o]]
    f = certified_roots.follow(A[None], bases, np.arange(1), p_ref, v_ref, None, p_ref.imag > 0)
    truth = _tracker(A[None], p_ref, v_ref)
    assert abs(truth[0] - w[o]) < 1e-12 * abs(w[o])
    assert not f.certified[0] or abs(f.p[0] - truth[0]) < 1e-12 * abs(truth[0])


def test_a_close_pair_elsewhere_does_not_block_the_certificate():
    """Roots 2 +- 40j, 3 +- 44j, -7 and two pairs -1 +- 3000j, -1 +- 3000.01j (0.01 rad/s apart), the matrix 1e-4 away
    (relative, entry by entry) from the basis's: the first-order similarity cannot separate the close pair (their
    coupling over their gap is far above 1), so it is left out of it (certified_roots.Z_ENTRY) instead of making the
    similarity unusable for every root; 2 + 40j is certified and equals the tracker's pick to 1e-12. (With the pair
    1000 rad/s apart it was certified before as well: the close pair alone blocked it.)"""
    rng = np.random.default_rng(3)
    values = np.array([2 + 40j, 2 - 40j, 3 + 44j, 3 - 44j, -1 + 3000j, -1 - 3000j, -1 + 3000.01j, -1 - 3000.01j, -7.0])
    n = len(values)
    A0 = _matrix(values, rng, np.logspace(0, -4, n))
    A = A0 * (1 + 1e-4 * rng.standard_normal(A0.shape))
    w0, X0 = np.linalg.eig(A0)
    X0 = X0 / np.linalg.norm(X0, axis=0)
    j = int(np.argmin(np.abs(w0 - (2 + 40j))))
    bases = certified_roots.Bases.empty(1, n)
    bases.set(np.arange(1), X0[None], np.array([j]), A0[None])
    p_ref, v_ref = w0[[j]], X0[:, [j]]
    f = certified_roots.follow(A[None], bases, np.arange(1), p_ref, v_ref, None, np.array([True]))
    truth = _tracker(A[None], p_ref, v_ref)
    assert f.certified[0]
    assert abs(f.p[0] - truth[0]) < 1e-12 * abs(truth[0])


def _two_problems():
    """The shared-basis tests' setup: roots 2 +- 40j, 5 +- 300j, -7 (states scaled 1 to 1e-3); the second
    problem's matrix the first's plus a rank-2 change (another mode's aerodynamics at the same speed: the roots
    move by up to 0.5, a real one, the discs' radii 1-5). Returns n, A0, A1 and A0's roots and unit vectors."""
    rng = np.random.default_rng(4)
    values = np.array([2 + 40j, 2 - 40j, 5 + 300j, 5 - 300j, -7.0])
    n = len(values)
    scale = np.logspace(0, -3, n)
    A0 = _matrix(values, rng, scale)
    G, H = np.diag(scale) @ rng.standard_normal((n, 2)), rng.standard_normal((2, n)) @ np.diag(1 / scale)
    A1 = A0 + 1e-3 * 300 * G @ H
    w0, X0 = np.linalg.eig(A0)
    return n, A0, A1, w0, X0 / np.linalg.norm(X0, axis=0)


def test_a_root_followed_from_a_basis_shared_by_another_problem():
    """pk.solve_modes at a new speed solves the full eigenproblem of a few modes only and follows the others from
    the nearest one's basis (Bases.share): any basis gives valid discs. Two problems with roots 2 +- 40j, 5 +- 300j,
    -7 (states scaled 1 to 1e-3), the second's matrix the first's plus a rank-2 change (another mode's
    aerodynamics at the same speed): its roots followed from the first's basis are certified, equal the tracker's picks on the
    second's own full eigenproblem to 1e-12, and the shared basis is the first's."""
    n, A0, A1, w0, X0 = _two_problems()
    keep = [k for k in range(n) if w0[k].imag > 0]
    m = len(keep)
    bases = certified_roots.Bases.empty(1 + m, n)
    bases.set(np.arange(1), X0[None], np.array([keep[0]]), A0[None])
    bases.share(np.arange(1, 1 + m), np.zeros(m, int), np.array(keep))
    assert np.array_equal(bases.X[1], bases.X[0]) and np.array_equal(bases.Y[m], bases.Y[0]) and bases.known.all()
    w1, X1 = np.linalg.eig(A1)
    X1 = X1 / np.linalg.norm(X1, axis=0)
    ref = [int(np.argmin(np.abs(w1 - w0[k]))) for k in keep]  # the second problem's references: its own roots
    p_ref, v_ref = w1[ref] * (1 + 1e-7), X1[:, ref]
    f = certified_roots.follow(np.repeat(A1[None], m, axis=0), bases, np.arange(1, 1 + m), p_ref, v_ref, None,
                               p_ref.imag > 0)
    truth = _tracker(np.repeat(A1[None], m, axis=0), p_ref, v_ref)
    assert f.certified.all()
    assert np.allclose(f.p, truth, rtol=1e-12, atol=0)
    assert np.allclose(truth, w1[ref], rtol=1e-12, atol=0)


def test_real_view_products_are_the_complex_ones_bit_for_bit():
    """The p-k's products of a real matrix with complex vectors through the vectors' real view (certified_roots.
    _discs: A X; tracking.costs_each: a sparse mass metric W times the eigenvectors) give exactly the numbers of
    the complex products (each real and imaginary part is its own real product, summed in the same order)."""
    import scipy.sparse as sp

    rng = np.random.default_rng(3)
    n, m = 37, 5
    A = rng.standard_normal((m, n, n)) * np.exp(3 * rng.standard_normal((m, n, n)))
    X = rng.standard_normal((m, n, n)) + 1j * rng.standard_normal((m, n, n))
    Y = np.linalg.inv(X)
    aX = np.abs(X).sum(axis=2)
    bases = certified_roots.Bases(X, Y, np.zeros(m), np.zeros(m, int), np.ones((m, n)), np.ones(m, bool), np.abs(Y),
                                  aX)
    B = certified_roots._discs(A, bases, np.arange(m))[0]
    assert np.array_equal(B, Y @ (A @ X.real + 1j * (A @ X.imag)))
    order = np.array([3, 0, 4])  # problems taken from their bases in place, in any order: the stacked products
    assert np.array_equal(certified_roots._discs(A[order], bases, order)[0], B[order])
    W = sp.random(n, n, density=0.2, random_state=4, format="csr")
    W = (W + W.T + sp.identity(n)).tocsr()
    V = rng.standard_normal((n, 3 * n)) + 1j * rng.standard_normal((n, 3 * n))
    assert np.array_equal(tracking._weighted(W, V), W @ V)
    assert np.array_equal(tracking._weighted(W, V[:, ::2]), W @ V[:, ::2])  # a strided view: copied first


def test_the_trackers_pick_among_candidates_costs_only_the_candidates():
    """tracking.follow_each with candidates computes the costs of the candidate roots only (each pair's cost is its
    own: the same numbers) and picks the same root as the lowest of all costs with the others set to inf, the first
    of equal costs included (two problems' roots duplicated)."""
    import scipy.sparse as sp

    rng = np.random.default_rng(5)
    n, m = 24, 6
    A = rng.standard_normal((m, n, n))
    w, v = np.linalg.eig(A)
    v = v / np.linalg.norm(v, axis=1, keepdims=True)
    w[:2, 5], v[:2, :, 5] = w[:2, 3], v[:2, :, 3]  # a tie: the first (column 3) is the pick
    W = sp.random(n, n, density=0.2, random_state=6, format="csr")
    W = (W + W.T + 3 * sp.identity(n)).tocsr()
    p_ref, v_ref = w[:, 3] * (1 + 1e-4), v[:, :, 3].T.copy()
    cand = w.imag >= -1e-12
    assert 4 * cand.sum(axis=1).max() <= 3 * n  # the candidates-only path
    full = np.where(cand, tracking.costs_each(p_ref, v_ref, w, v, W), np.inf)
    j = tracking.follow_each(p_ref, v_ref, w, v, W, cand)
    assert np.array_equal(j, np.argmin(full, axis=1))
    assert (j[:2] == 3).all()
    none = np.zeros_like(cand)
    assert np.array_equal(tracking.follow_each(p_ref, v_ref, w, v, W, none), np.zeros(m, int))  # as argmin of inf
    assert tracking.follow_each(p_ref[:0], v_ref[:, :0], w[:0], v[:0], W, cand[:0]).shape == (0,)  # no problems


def test_pk_pairs_of_several_couplings_summed_in_place():
    """frequency.pair_each: E_k = E - sum Im(G T H) / omega, J_k = J0 + sum Re(G T H) for two strip couplings,
    the second summed in place into the first's stacks, against the operator Z_each (1e-14) and, for one
    coupling, against its two products taken apart (bit for bit); the model's own E and J0 unchanged."""
    from flexsim.aero.strip_transfer import StripTransfer
    from flexsim.linear.frequency import FrequencyDomainModel
    from flexsim.linear.model import AeroCoupling

    rng = np.random.default_rng(7)
    n, s = 10, 4
    E, J0 = np.eye(n) + 0.1 * rng.standard_normal((n, n)), rng.standard_normal((n, n))
    E0, J00 = E.copy(), J0.copy()
    cs = tuple(AeroCoupling(rng.standard_normal((n, s)), rng.standard_normal((s, n)),
                            StripTransfer(np.full(s, 30.0), np.full(s, 0.5 + 0.1 * i))) for i in range(2))
    omega = np.array([0.0, 3.0, 40.0])
    two = FrequencyDomainModel(E, J0, cs, None)
    Ek, Jk = two.pair_each(omega)
    Z = two.Z_each(omega)
    scale = np.array([0.0, 1 / 3.0, 1 / 40.0])[:, None, None]
    assert np.allclose(Ek, E - Z.imag * scale, rtol=0, atol=1e-14 * np.abs(Ek).max())
    assert np.allclose(Jk, J0 + Z.real, rtol=0, atol=1e-14 * np.abs(Jk).max())
    assert np.array_equal(E, E0) and np.array_equal(J0, J00)
    c = cs[0]
    t = c.transfer.values(omega)
    one = FrequencyDomainModel(E, J0, cs[:1], None).pair_each(omega)
    assert np.array_equal(one[0], E - np.matmul(c.G[None] * (t.imag * scale[:, :, 0])[:, None, :], c.H))
    assert np.array_equal(one[1], J0 + np.matmul(c.G[None] * t.real[:, None, :], c.H))
    single = FrequencyDomainModel(E, J0, cs[:1], None).pair(3.0)  # one frequency: the model's arrays untouched
    assert np.array_equal(single[0], one[0][1]) and np.array_equal(E, E0)


def test_real_form_discs_and_refinements_hold_the_roots():
    """A basis closed under conjugation (LAPACK's eigenvectors of a real matrix) is kept in its real form: B = Y A X
    from two real products and U^-1 Br U (certified_roots._discs) equals the complex product within the discs'
    rounding allowance, and the Gershgorin discs of B, of the followed root's row-and-column refinement
    (_refined_one) and of the whole first-order similarity in the real form (_refined with Br) each hold every
    eigenvalue of A, an isolated disc exactly one (pairs, a real root, states scaled 1 to 1e-4, A 1e-3 away from
    the basis's matrix)."""
    rng = np.random.default_rng(5)
    values = np.array([2 + 40j, 2 - 40j, 3 + 47j, 3 - 47j, -7.0, 5 + 300j, 5 - 300j, -20.0, -1 + 900j, -1 - 900j])
    n = len(values)
    A0 = _matrix(values, rng, np.logspace(0, -4, n))
    A = A0 * (1 + 1e-3 * rng.standard_normal(A0.shape))
    w0, X0 = np.linalg.eig(A0)
    X0 = X0 / np.linalg.norm(X0, axis=0)
    keep = [k for k in range(n) if w0[k].imag >= 0]
    m = len(keep)
    bases = certified_roots.Bases.empty(m, n)
    bases.set(np.arange(m), np.repeat(X0[None], m, axis=0), np.array(keep), np.repeat(A0[None], m, axis=0))
    assert bases.real.all() and bases.npair[0] == 4
    assert np.array_equal(bases.X[0][:, bases.j[0]], X0[:, keep[0]])  # set's column, where the basis keeps it
    idx = np.arange(m)
    As = np.repeat(A[None], m, axis=0)
    B, c, R, slack, normB, Br = certified_roots._discs(As, bases, idx)
    direct = bases.Y[0] @ (A @ bases.X[0])
    assert np.all(np.abs(B[0] - direct).sum(axis=1) <= slack[0] + 1e-14 * np.abs(direct).sum(axis=1))
    roots = np.linalg.eigvals(A)
    j = bases.j[idx]
    c1, R1 = certified_roots._refined_one(B, j, slack)
    c2, R2, usable = certified_roots._refined(B.copy(), slack, normB, Br, bases.real[idx], bases.npair[idx])
    assert usable.all()
    assert np.all(R1[np.arange(m), j] < R[np.arange(m), j])
    assert certified_roots._isolated(c2, R2, j).all() and not certified_roots._isolated(c, R, j).all()
    for cc, RR in ((c, R), (c1, R1), (c2, R2)):
        for i in range(m):
            inside = np.abs(roots[:, None] - cc[i][None, :]) <= RR[i][None, :]
            assert inside.any(axis=1).all()  # every root in some disc
            for k in np.flatnonzero(certified_roots._isolated(cc[i][None], RR[i][None], np.array([j[i]]))):
                assert inside[:, j[i]].sum() == 1


def test_one_basis_followed_by_several_problems_from_their_columns():
    """pk.solve_modes at each speed's first iteration solves one mode's full eigenproblem and the others follow
    from that one basis, each from its own column (certified_roots.follow's ``j``, the basis kept once: no copies
    by Bases.share). The setup of the shared-basis test above: the roots followed from one slot with the columns
    given equal those followed from copies of it (Bases.share) bit for bit, are certified and are the tracker's
    picks to 1e-12; the columns come from tracking.follow_shared, which picks as follow_each does."""
    n, A0, A1, w0, X0 = _two_problems()
    w1, X1 = np.linalg.eig(A1)
    X1 = X1 / np.linalg.norm(X1, axis=0)
    keep = [k for k in range(n) if w0[k].imag > 0]
    m = len(keep)
    ref = [int(np.argmin(np.abs(w1 - w0[k]))) for k in keep]
    p_ref, v_ref = w1[ref] * (1 + 1e-7), X1[:, ref]
    cand = (w0.imag >= -1e-12)[None, :] | ~(p_ref.imag > 0)[:, None]
    cols = tracking.follow_shared(p_ref, v_ref, w0, X0, None, cand)
    each = tracking.follow_each(p_ref, v_ref, np.repeat(w0[None], m, axis=0), np.repeat(X0[None], m, axis=0), None,
                                np.repeat(cand, 1, axis=0))
    assert np.array_equal(cols, each) and np.array_equal(cols, keep)
    bases = certified_roots.Bases.empty(1 + m, n)
    bases.set(np.arange(1), X0[None], np.array([keep[0]]), A0[None])
    bases.share(np.arange(1, 1 + m), np.zeros(m, int), cols)
    stack = np.repeat(A1[None], m, axis=0)
    copies = certified_roots.follow(stack, bases, np.arange(1, 1 + m), p_ref, v_ref, None, p_ref.imag > 0)
    one = certified_roots.follow(stack, bases, np.zeros(m, int), p_ref, v_ref, None, p_ref.imag > 0,
                                 j=bases.pos[0, cols])
    assert one.certified.all() and np.array_equal(one.certified, copies.certified)
    assert np.array_equal(one.p, copies.p) and np.array_equal(one.v, copies.v)
    assert np.allclose(one.p, _tracker(stack, p_ref, v_ref), rtol=1e-12, atol=0)
