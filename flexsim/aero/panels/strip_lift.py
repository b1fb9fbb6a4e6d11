"""The oscillatory lift of a high-aspect-ratio rectangular wing's mid-span strip by the doublet lattice: the
lattice's two-dimensional limit, compared with Possio's compressible section lift (tests/test_compressible_
unsteady.py) and with the strips' Prandtl-Glauert x Theodorsen lift (examples/tuzcu_compressibility_causes.py)."""

from __future__ import annotations

import numpy as np

from ...spec.types import Component, PanelLayout, Station
from .dlm import DoubletLattice
from .lattice import combine, component_lattice, mirror


def mid_span_lift(mach: float, k: float, aspect: float = 100.0, nx: int = 8) -> np.ndarray:
    """Lift coefficients of the mid-span strip (chord 1, b = 0.5, k on the semichord) per unit heave h / b and per
    radian of pitch about the quarter chord, [L_h, L_alpha]: a rectangular wing of aspect ratio ``aspect`` with its
    mirror image, strips from the plane of symmetry growing by 1.2 from a quarter chord, ``nx`` chordwise boxes.
    Pitch about a pivot at chord fraction x_p is L_alpha - 2 (x_p - 1/4) L_h."""
    L, w0, r = 0.5 * aspect, 0.25, 1.2
    n = int(np.ceil(np.log(1 + L * (r - 1) / w0) / np.log(r)))
    s = w0 * (r ** np.arange(n + 1) - 1) / (r - 1) * L / (w0 * (r ** n - 1) / (r - 1))
    c = Component("w", "wing", "right", np.zeros(3), stations=tuple(Station(float(si), chord=1.0, m=1.0) for si in s))
    half = component_lattice(c, PanelLayout(nx, n))
    lat = combine([half, mirror(half)])
    Q = DoubletLattice(lat, 0.5).qjj(mach, k)
    xi = -lat.collocation[:, 0]  # aft of the quarter chord
    area = lat.area[:nx]
    return np.array([(Q @ w)[:nx] @ area / area.sum() for w in (1j * k * np.ones(lat.n), 1.0 + 2j * k * xi)])
