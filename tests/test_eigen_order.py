"""The order of eigenvalues (stability/eigen.py sorted_order): by |Im| then Re, and a tie between the symmetric and
antisymmetric blocks (values equal to within rounding) broken by the block, so that the order does not flip with
rounding (scenarios/flying_wing_exact.toml's modes 84/85 at 20 m/s: two real aero-lag roots, one per block, equal to
14 digits)."""

import numpy as np

from flexsim.stability.eigen import TIE, sorted_order

SYM, ANTI = 0, 1
ROOT_SYM, ROOT_ANTI = -7.585814536349741, -7.58581453634975  # the published pair (main, stop 30)


def _labels(w, block):
    order = sorted_order(np.asarray(w, complex), np.asarray(block))
    return [block[i] for i in order], np.asarray(w, complex)[order]


def test_a_tie_of_the_two_blocks_is_symmetric_first_whichever_way_rounding_falls():
    for ws, wa in ((ROOT_SYM, ROOT_ANTI), (ROOT_ANTI, ROOT_SYM)):  # the same pair, its rounding either way
        for w, block in (([ws, wa], [SYM, ANTI]), ([wa, ws], [ANTI, SYM])):  # either block's problem first
            labels, _ = _labels(w, block)
            assert labels == [SYM, ANTI]


def test_values_apart_by_more_than_rounding_keep_their_order_by_value():
    """The flying wing's nearly equal lag roots differ by 1.5e-10 of their size: ordered by value, not by block."""
    a, b = -44.5012492940483, -44.501249287185914
    assert abs(a - b) > 100 * TIE * abs(a)
    for block in ([SYM, ANTI], [ANTI, SYM]):
        _, values = _labels([b, a], block)
        assert list(values.real) == [a, b]


def test_tied_complex_pairs_keep_each_pair_together_in_the_eigensolvers_order():
    """Two flutter-like pairs of the two blocks, the antisymmetric |Im| below the symmetric by rounding: the
    symmetric pair first, each pair as its eigenproblem gave it (+Im then -Im)."""
    s, a = -2.822976114670892 + 90.49040418203138j, -2.8229761146709205 + 90.49040418203127j
    w = [a, np.conj(a), s, np.conj(s)]
    labels, values = _labels(w, [ANTI, ANTI, SYM, SYM])
    assert labels == [SYM, SYM, ANTI, ANTI]
    np.testing.assert_array_equal(values, [s, np.conj(s), a, np.conj(a)])


def test_exact_zeros_of_both_blocks_tie():
    labels, _ = _labels([0.0, 0.0, -1.0, 0.0], [ANTI, ANTI, SYM, SYM])
    assert labels == [SYM, SYM, ANTI, ANTI]  # -1 (sym) ties with nothing: |Im| 0, Re -1 first; then the zeros


def test_one_eigenproblem_keeps_the_plain_order():
    w = np.array([ROOT_ANTI, 2j, -2j, ROOT_SYM, -1.0 + 2j])
    np.testing.assert_array_equal(sorted_order(w), np.lexsort((w.real, np.abs(w.imag))))
