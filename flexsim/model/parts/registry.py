"""The parts by name: the aerodynamic parts keyed by the theory a step names (AeroOptions.theory), the force parts
in the order they are applied. A new part is its module and a line here (README, "How to add a part"). The panel
parts (vortex and doublet lattices) are imported by their builders on first use: a strip model's process does not
load the panel codes and what they import (scipy.interpolate, scipy.spatial)."""

from __future__ import annotations

from ...aero.unsteady import lag_model
from ...errors import NotAvailable
from .base import AeroPart
from .body_drag import BodyDrag
from .gravity import Gravity
from .point_loads import PointLoads
from .propulsion import Propulsion
from .slender_bodies import SlenderBodies
from .strips import StripAero


def _strips(spec, structure, options) -> StripAero:
    return StripAero(spec, structure, lag_model(options.aero, options.n_peters), options.apparent_mass)


def steady_loads(theory: str, spec) -> bool:
    """Whether ``theory``'s part on ``spec`` holds steady panel loads in its residual: the doublet lattice on a
    free aircraft (which flies loaded, at its trim) is the vortex lattice's steady loads with the doublet
    lattice's unsteady increment (lattice_increment.py); on a clamped one its pressures are open about an
    unloaded equilibrium (doublet_lattice.py)."""
    return theory == "vlm" or (theory == "dlm" and spec.rigid is not None)


def _doublet_lattice(spec, structure, options) -> AeroPart:
    """The doublet lattice's part by ``steady_loads``; with a fit about an equilibrium (``options.fit``, a time
    run's), its pressures as the fit's lag states (fitted_lattice.py)."""
    from .doublet_lattice import DoubletLatticePart
    from .fitted_lattice import FittedDoubletLattice, FittedLatticeIncrement
    from .lattice_increment import LoadedDoubletLattice

    if options.fit is not None:
        if options.fit.increment:
            return FittedLatticeIncrement(spec, structure, options.fit)
        return FittedDoubletLattice(spec, structure, options.fit)
    if steady_loads("dlm", spec):
        return LoadedDoubletLattice(spec, structure)
    return DoubletLatticePart(spec, structure)


def _vortex_lattice(spec, structure, options) -> AeroPart:
    from .vlm import VortexLatticeAero

    if lag_model(options.aero, options.n_peters).n:
        raise NotAvailable(f"aero_theory = 'vlm' is the steady vortex lattice: quasi-steady only (aero = 'QS'); "
                           f"the unsteady panel theory is aero_theory = 'dlm' (the doublet lattice; asked: "
                           f"unsteady {options.aero!r})")
    return VortexLatticeAero(spec, structure)


AERO_PARTS = {  # theory -> (spec, structure, AeroOptions) -> the part(s)
    "strip": _strips,
    "vlm": _vortex_lattice,
    "dlm": _doublet_lattice,
}
FORCE_PARTS = (Gravity, Propulsion, PointLoads, SlenderBodies, BodyDrag)  # applied in this order


def aero_parts(spec, structure, options) -> list[AeroPart]:
    """The aerodynamic parts of a model with ``options`` (model/options.py)."""
    if options.theory not in AERO_PARTS:
        raise NotAvailable(f"aero_theory = {options.theory!r} is not built in this version of flexsim (built: "
                           f"{', '.join(map(repr, AERO_PARTS))})")
    made = AERO_PARTS[options.theory](spec, structure, options)
    return list(made) if isinstance(made, (list, tuple)) else [made]


def force_parts(spec) -> list:
    """The force parts that apply to ``spec``, in their order."""
    return [part() for part in FORCE_PARTS if part.applies(spec)]
