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
