"""The exact beam's symbolic residual and its jacobians' block function grow linearly with its elements (issue 23):
the clamped HALE wing (aircraft/hale_wing.toml: one exact beam with 16 strips and a tip load) built with 10, 20 and
100 elements.

The residual's instruction count I(n) (CasADi's virtual-machine instructions of r(xdot, x, u, w, p)) is a
constant part (strips, tip load, body rows) plus a part per element; a graph that grew with the square of the
elements (every element's expressions rebuilt along the chain) would make the cost of the 80 elements from 20 to
100 about 6 times the cost of the 10 from 10 to 20. Measured: I(10) = 27.8k, I(20) = 39.3k, I(100) = 128.6k
instructions, 1144 and 1116 per added element. The same for the function of the residual's local blocks
(functions.lin_blocks, model/block_jacobian.py: the jacobians of the cut form, from which the model's E, J, Bu,
Bw follow numerically; its templates are mapped calls, counted once per unit they map, the instructions it
evaluates): 321k, 420k, 1.16M at 10, 20 and 100 elements, 9870 and 9254 per added element (lin, ca.jacobian of
the whole residual: 0.92M, 2.34M, and 36.4M at 100)."""

import casadi as ca
import pytest

import flexsim
from flexsim.model.block_jacobian import called_instructions


@pytest.fixture(scope="module")
def counts(root, hale_wing_10):
    """n -> (residual instructions, block function instructions); the 10-element wing is conftest.hale_wing_10
    (shared with test_block_jacobian)."""
    out = {}
    for n in (10, 20, 100):
        m = hale_wing_10 if n == 10 else flexsim.build_model(
            flexsim.load_aircraft(root / "aircraft" / "hale_wing.toml", {"component.wing.n_elements": n}), "qs")
        s = m.symbols
        out[n] = (ca.Function("residual", s.inputs, [s.residual]).n_instructions(),
                  called_instructions(m.functions.lin_blocks()))
    return out


@pytest.mark.parametrize("which", [0, 1], ids=["residual", "block_function"])
def test_grows_linearly_with_the_elements(counts, which):
    c = {n: v[which] for n, v in counts.items()}
    per_10_20 = (c[20] - c[10]) / 10
    per_20_100 = (c[100] - c[20]) / 80
    assert per_10_20 > 0
    assert 0.8 < per_20_100 / per_10_20 < 1.25, (c, per_10_20, per_20_100)
    assert c[100] / 100 <= c[10] / 10  # per element within the 10-element one's (its constant part)
