"""How a model's aerodynamics are built (the run context's key of a model)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class AeroOptions:
    """``theory``: the aerodynamic part (a key of model/parts/registry.py AERO_PARTS: 'strip'); ``aero``: the
    strips' lag model (a key of aero/unsteady.py LAG_MODELS: 'qs' quasi-steady, 'jones', 'peters' finite-state lag
    states), the Peters state count, and whether the apparent-mass (non-circulatory) loads are kept."""

    aero: str = "qs"
    n_peters: int = 6
    apparent_mass: bool = True
    theory: str = "strip"
    # the doublet lattice of a time run: its pressures' fit about the run's equilibrium (linear/panel_fit.py
    # PanelFit; the part model/parts/fitted_lattice.py), None otherwise
    fit: object = None

    @property
    def shares_placement(self) -> bool:
        """Its models can be placed models (model/placement.py): strips without a fit. The panel methods' models
        are built per aircraft (their parts' own parameters in p, and the fitted models linearize.fitted_part_model
        makes from a model's aircraft, are not written for a placement's parameters after them)."""
        return self.theory == "strip" and self.fit is None

    def key(self) -> tuple:
        from ..aero.unsteady import lag_model

        base = (self.theory, lag_model(self.aero, self.n_peters).name, self.apparent_mass)
        return base if self.fit is None else base + (self.fit.digest(),)


UNSTEADY = ("jones", "peters")  # the finite-state lag models of "US" (a scenario step's `unsteady`)


def lag_name(aero: str, unsteady: str = "jones") -> str:
    """The strips' lag model (AeroOptions.aero) of an aerodynamic model named as scenarios name it: "QS" -> 'qs',
    "US" -> ``unsteady`` ('jones' or 'peters'); a lag model's own name ('qs', 'jones', 'peters') as it is."""
    if aero == "QS":
        return "qs"
    if aero == "US":
        if unsteady not in UNSTEADY:
            raise ValueError(f"unsteady must be 'jones' or 'peters' (got {unsteady!r})")
        return unsteady
    if aero in ("qs",) + UNSTEADY:
        return aero
    raise ValueError(f"aero must be 'QS' or 'US' (with unsteady = 'jones' or 'peters'; got {aero!r})")
