"""The models of a doublet lattice's fit about each equilibrium (linear/panel_fit.py PanelFit), built once per fit's
structure: where the fitted part takes its fit's numbers as parameters (the loaded form,
parts/fitted_lattice.py FittedLatticeIncrement), the fits about the trims of one aircraft differ only in p, so their
models are one model's expressions with another part's values: its symbols, functions (its jacobians built once)
and description, kept by the run context of the model fitted (cache.py FunctionCache.fitted). A part that takes
its fit's numbers as constants (the clamped form, FittedDoubletLattice) has a model built per fit, as before."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .build import Model, build_model
from .options import AeroOptions


def fitted_model(model: Model, options: AeroOptions) -> Model:
    """The model of ``model``'s aircraft with ``options`` (``options.fit``: a fit about one of its equilibria), its
    symbols and functions those of the first model built for a fit of the same structure (parts/fitted_lattice.py
    fit_pattern) where the fitted part takes its numbers as parameters; otherwise built here with a cache of its
    own (freed with it: every equilibrium has its own fit)."""
    from .parts.fitted_lattice import FittedLatticeIncrement, FittedStates, fit_pattern

    fit = options.fit
    key = (id(model.symbols), fit_pattern(fit), options.key()[:-1])
    kept = model.cache.fitted.get(key)
    if kept is None:
        fm = build_model(model.spec, options.aero, n_peters=options.n_peters, apparent_mass=options.apparent_mass,
                         theory=options.theory, fit=fit)
        if all(isinstance(pt, FittedLatticeIncrement) for pt in fm.aero_parts if isinstance(pt, FittedStates)):
            model.cache.fitted[key] = (model, fm)  # with the model, so that the id of its symbols is not reused
        return fm
    family = kept[1]
    parts = tuple(p.refitted(fit) if isinstance(p, FittedStates) else p for p in family.aero_parts)
    return replace(family, options=options, aero_parts=parts)


def fitted_parameters(model: Model, fm: Model, p, speed: float, altitude: float) -> np.ndarray:
    """The parameter vector of the fitted model ``fm`` (``fitted_model``) at a point of ``model`` whose parameters
    are ``p`` (``model.parameters``): each aerodynamic part's own, with a fitted part's fit values after them."""
    from .parts.fitted_lattice import FittedLatticeIncrement

    base = model.parameters(p, speed, altitude)
    if len(model.aero_parts) != len(fm.aero_parts) or model.placement is not None:
        raise ValueError("the fitted model's parts are not the model's")
    out = [base[:base.size - sum(pt.n_parameters for pt in model.aero_parts)]]  # rho, fc, g, load_scale
    k = out[0].size
    for bp, fp in zip(model.aero_parts, fm.aero_parts):
        extra = fp.fit_values if isinstance(fp, FittedLatticeIncrement) else np.zeros(0)
        if fp.n_parameters != bp.n_parameters + extra.size:
            raise ValueError(f"the fitted part {fp.key!r} has {fp.n_parameters} parameters, not the model's "
                             f"{bp.n_parameters} and its fit's {extra.size}")
        out += [base[k:k + bp.n_parameters], extra]
        k += bp.n_parameters
    out = np.concatenate(out)
    assert out.size == fm.n_p
    return out
