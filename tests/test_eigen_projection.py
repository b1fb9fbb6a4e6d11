"""The mirror blocks' projection T^T M T of stability/eigen.py (_projected): the same numbers, bit for bit, as the
products it replaced ((T^T (T^T M)^T)^T with T^T and the transposed array as scipy gives them), on a signed-permutation
mirror of pairs and self-images (linear/symmetry.py MirrorBlocks) and a matrix of entries spanning many decades, as
a fine exact beam's pencil (each entry of either form is one sum of the same products in the same order); and the
projection is the orthogonal change of basis (T^T T = I: M back from T Mt T^T to 1e-13)."""

import numpy as np

from flexsim.linear.symmetry import MirrorBlocks
from flexsim.stability.eigen import _projected


def test_the_projection_is_the_same_numbers_as_the_transposed_products():
    rng = np.random.default_rng(11)
    n = 61
    perm = np.arange(n)
    pairs = rng.permutation(n)[:50].reshape(-1, 2)
    perm[pairs[:, 0]], perm[pairs[:, 1]] = pairs[:, 1], pairs[:, 0]
    P = np.zeros((n, n))
    P[perm, np.arange(n)] = np.where(rng.random(n) < 0.3, -1.0, 1.0)
    P[np.arange(n), perm] = P[perm, np.arange(n)]  # an involution: P^2 = I
    blocks = MirrorBlocks.of(P)
    T = blocks.basis
    M = rng.standard_normal((n, n)) * 10.0 ** rng.uniform(-8, 8, (n, n))
    before = (T.T @ (T.T @ M).T).T
    got = _projected(T, M)
    assert np.array_equal(got, before)
    Td = T.toarray()
    assert np.abs(Td @ got @ Td.T - M).max() <= 1e-13 * np.abs(M).max()
