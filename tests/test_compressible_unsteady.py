"""The doublet lattice in compressible unsteady flow against Possio's 2-D theory: the mid-span strip of a
rectangular wing of aspect ratio 100 (as tests/test_panels.py's Theodorsen check at M = 0), at M 0.5 and 0.8.

Reference: Possio's integral equation of the oscillating flat plate in linearized subsonic flow (Possio 1938;
the kernel in the form of Fromme & Golberg, AIAA J. 18, 1980), solved by A. N. Marques' collocation code DLM2D
(MIT License, 2019), run here outside flexsim with 200 collocation panels (80 panels change the values below by at
most 0.15 %). Lift coefficient per unit heave h / b (down +) and per radian of pitch about the quarter chord, the
normalization of Theodorsen's values in tests/test_panels.py (the same code gives them within 0.4 % at M = 0.01).

Why it matters: the business jet's wing flutters at M 0.75 by strips and not below M 0.85 by the doublet lattice
(README "Strips beside the vortex lattice"); at M 0.75 and k = 0.2 Possio's pitch lift is 5.53 - 0.73i per rad, the
lattice's strip 5.59 - 0.67i, the strips' Theodorsen function times the compressibility factor 7.21 + 0.22i: 30 %
larger and leading where the compressible lift lags.
"""

from __future__ import annotations

import numpy as np
import pytest

from flexsim.aero.panels.strip_lift import mid_span_lift

POSSIO = {  # (M, k): (per h / b, per rad about c/4)
    (0.5, 0.1): (0.12039 + 0.56476j, 5.79004 - 0.64133j),
    (0.5, 0.3): (0.16929 + 1.31217j, 4.72757 + 0.72308j),
    (0.8, 0.1): (0.24710 + 0.63827j, 6.67528 - 1.85227j),
    (0.8, 0.3): (0.45441 + 1.37133j, 5.30383 - 0.33250j),
}


@pytest.mark.parametrize("mach,k", sorted(POSSIO))
def test_doublet_lattice_tends_to_possio(mach, k):
    """Within 2 % at M 0.5 and at M 0.8, k 0.1, 4 % at M 0.8, k 0.3 (measured 1.2, 1.3, 1.8, 3.7 %, parabolic kernel,
    8 chordwise panels; the quartic kernel 0.5, 0.7, 0.8, 2.9 %; the rest is the kernel's approximation and the
    finite span: not reduced by 12 chordwise panels)."""
    ref = np.array(POSSIO[(mach, k)])
    err = np.abs(mid_span_lift(mach, k) - ref) / np.abs(ref)
    assert np.all(err < (0.04 if (mach, k) == (0.8, 0.3) else 0.02)), err
