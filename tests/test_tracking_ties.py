"""The tracker's assignment where two are optimal by symmetry (stability/tracking.py _canonical): conjugating
every root of both sets leaves the cost unchanged, so an assignment and its mirror image tie exactly wherever they
differ (two real roots coalescing into a complex pair; scenarios/flying_wing_engines.toml's case b at 61.25 m/s,
where the trim's rounding alone, 1e-11, flipped linear_sum_assignment's pick and with it a published track). The
tracker returns the same one of the two whichever the other assignment found first."""

import numpy as np

from flexsim.stability import tracking


def _coalescence():
    """Two real roots (real vectors) and a complex pair (conjugate vectors) they continue into."""
    rng = np.random.default_rng(1)
    a = rng.standard_normal((6, 2))
    v = a[:, 0] + a[:, 1] + 0.3j * (a[:, 0] - a[:, 1]) + 0.05 * rng.standard_normal(6)
    prev_values, prev_vectors = np.array([-1.0 + 0j, -1.2 + 0j]), a.astype(complex)
    values, vectors = np.array([-1.1 + 0.1j, -1.1 - 0.1j]), np.stack([v, v.conj()], axis=1)
    return prev_values, prev_vectors, values, vectors


def test_an_assignment_and_its_mirror_image_cost_the_same():
    prev_values, prev_vectors, values, vectors = _coalescence()
    c = tracking.cost(prev_values, prev_vectors, values, vectors)
    assert c[0, 0] + c[1, 1] == c[0, 1] + c[1, 0]  # exactly: the tie the rounding of the costs decides


def test_the_tracker_picks_one_of_the_two_whatever_the_solver_found():
    prev_values, _, values, _ = _coalescence()
    picks = {tuple(tracking._canonical(np.array(cols), prev_values, values)) for cols in ([0, 1], [1, 0])}
    assert picks == {(0, 1)}  # the first real root continues into the root of positive Im


def test_assign_agrees_and_keeps_a_pair_that_continues_a_pair():
    prev_values, prev_vectors, values, vectors = _coalescence()
    assert list(tracking.assign(prev_values, prev_vectors, values, vectors)) == [0, 1]
    pair = np.array([-1.0 + 2j, -1.0 - 2j])
    w = np.stack([vectors[:, 0], vectors[:, 1]], axis=1)
    assert list(tracking.assign(pair, w, pair * 1.01, w)) == [0, 1]  # symmetric already: left as it is


def test_conjugates_are_found_to_the_bit_and_real_roots_are_their_own():
    values = np.array([-3.0 + 0j, -1.0 + 2j, 0.5 + 0j, -1.0 - 2j, 2.0 + 1j])
    assert list(tracking.conjugates(values)) == [0, 3, 2, 1, 4]  # 2 + 1j has no partner (a complex family's root)


def test_two_pairs_splitting_at_one_step_are_two_ties_decided_apart():
    """Two conjugate pairs, each splitting onto two real roots at the same step (scenarios/flying_wing_exact.toml,
    case b with exact wings, 49 -> 62.5 m/s): swapping either pair's real roots gives an assignment of the same
    total cost, four optima in all; the mirror image of the whole assignment is only one of them. Each of the four
    gives the same pick: in each pair, the root of positive Im continues into the larger real root."""
    prev_values = np.array([-1.0 + 0.5j, -1.0 - 0.5j, -3.0 + 0.2j, -3.0 - 0.2j])
    values = np.array([-0.8 + 0j, -1.2 + 0j, -2.9 + 0j, -3.1 + 0j])
    rng = np.random.default_rng(2)
    a = rng.standard_normal((8, 4))
    prev_vectors = np.stack([a[:, 0] + 1j * a[:, 1], a[:, 0] - 1j * a[:, 1], a[:, 2] + 1j * a[:, 3],
                             a[:, 2] - 1j * a[:, 3]], axis=1)
    vectors = np.stack([a[:, 0] + 0.5 * a[:, 1], a[:, 0] - 0.5 * a[:, 1], a[:, 2] + 0.5 * a[:, 3],
                        a[:, 2] - 0.5 * a[:, 3]], axis=1).astype(complex)
    c = tracking.cost(prev_values, prev_vectors, values, vectors)
    optima = ([0, 1, 2, 3], [1, 0, 2, 3], [0, 1, 3, 2], [1, 0, 3, 2])
    totals = {float(c[range(4), cols].sum()) for cols in optima}
    assert len(totals) == 1  # exactly tied: the rounding of the costs would decide
    picks = {tuple(tracking._canonical(np.array(cols), prev_values, values)) for cols in optima}
    assert picks == {(0, 1, 2, 3)}
    assert list(tracking.assign(prev_values, prev_vectors, values, vectors)) == [0, 1, 2, 3]
