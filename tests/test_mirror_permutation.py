"""The mirror operator's signed-permutation path (flexsim/model/symmetry.py `_signed_permutation`): twins modelled
alike are matched column by column instead of by a least-squares solve; the result must be the least-squares
solution itself (where A has full column rank), and anything else must fall back to the solve."""

import numpy as np
import pytest

from flexsim.model import symmetry


def _problem(rng, m=60, n=12):
    A = rng.standard_normal((m, n))
    perm, signs = rng.permutation(n), rng.choice([-1.0, 1.0], n)
    X = np.zeros((n, n))
    X[perm, np.arange(n)] = signs
    return A, X


def test_a_signed_permutation_is_found_exactly_and_is_the_least_squares_solution():
    A, X = _problem(np.random.default_rng(0))
    b = A @ X
    found = symmetry._signed_permutation(A, b)
    assert found is not None and np.array_equal(found, X)
    lsq, *_ = np.linalg.lstsq(A, b, rcond=None)
    assert np.abs(lsq - X).max() < 1e-12  # what the rounding of lstsq's solution would have snapped to X


def test_anything_else_falls_back_to_the_solve():
    rng = np.random.default_rng(1)
    A, X = _problem(rng)
    b = A @ X
    mixed = b.copy()
    mixed[:, 3] = 0.5 * (A[:, 0] + A[:, 1])  # a column that is a combination, not one column of A
    assert symmetry._signed_permutation(A, mixed) is None
    twins = A.copy()
    twins[:, 5] = twins[:, 4]  # two equal columns: the match is not unique (nor the least-squares solution)
    assert symmetry._signed_permutation(twins, twins @ X) is None
    assert symmetry._signed_permutation(A, b * (1 + 1e-9)) is None  # beyond rounding: the solve decides


@pytest.mark.parametrize("n", [8])
def test_the_exact_flying_wing_operator_is_the_solves_bit_for_bit(root, n, monkeypatch):
    """On the flying wing with exact wings the matched operator equals the least-squares one (rounded as
    mirror_operator rounds it) bit for bit (also at 45 elements per wing, not run here: 12 s of build; at 200 the
    solve's rounding left 8 entries of 2e-12 that the match gives as 0)."""
    import flexsim

    over = {f"component.{w}.{k}": v for w in ("wing_right", "wing_left") for k, v in (("beam", "exact"),
                                                                                      ("n_elements", n))}
    model = flexsim.build_model(flexsim.load_aircraft(root / "aircraft" / "flying_wing.toml", over), "qs")
    matched = symmetry.mirror_operator(model)
    monkeypatch.setattr(symmetry, "_signed_permutation", lambda A, b, **k: None)
    solved = symmetry.mirror_operator(model)
    assert matched is not None and np.array_equal(matched, solved)
