"""Where a model's built CasADi functions are kept: by the run that uses the model, not by the model.

Building a jacobian of a large model takes seconds, so each of a model's functions (functions.ModelFunctions:
residual, jacobians, coupling, outputs, time-marching right-hand sides, with their numpy evaluators) is built once,
when first asked for, and kept. ``FunctionCache`` keeps them by model; the run context (flexsim/context.py
RunContext) is one, so a run's models, trim solvers, evaluators and functions are all held in one place and go
with it. A model knows the cache of the context that built it (``Model.functions`` asks it); a model built without
one (``build_model`` called directly) gets a cache of its own. The functions never depend on what was asked
before, so where they are kept changes only the time to answer."""

from __future__ import annotations

import casadi as ca

from .functions import ModelFunctions, PlacedFunctions
from .jacobian_form import JacobianRule


class FunctionCache:
    """The built functions of models, by model (the module docstring); the models of one placement (placement.py:
    equal symbols) share theirs."""

    def __init__(self):
        self._functions: dict = {}
        self._placed: dict = {}
        # the models of a doublet lattice's fit whose fit is in p, one per fitted model and fit structure (fitted.py)
        self.fitted: dict = {}

    def functions(self, model) -> ModelFunctions:
        """The functions of ``model`` (kept alive with them, so that its id is not reused), made on first use: by its
        symbols, so that the models of one placement share them (a placed model's kinetic energy at its own
        placement: functions.PlacedFunctions)."""
        key = id(model.symbols)
        if key not in self._functions:
            self._functions[key] = (model.symbols, ModelFunctions(model.symbols, model.layout, function_store(model),
                                                                  structure=model.structure,
                                                                  form=JacobianRule().form(model)))
        shared = self._functions[key][1]
        if model.placement is None:
            return shared
        if id(model) not in self._placed:
            import numpy as np

            p = np.concatenate([np.zeros(model.n_p - model.placement_values.size), model.placement_values])
            self._placed[id(model)] = (model, PlacedFunctions(shared, p))
        return self._placed[id(model)][1]


def function_store(model):
    """The on-disk store of a model's functions, keyed by its symbolic content and its aerodynamic parts' fixed
    numbers (function_store.py). Off for a model with exact beams (a cut form, symbols.ChainBlocks), as it always
    was: its content reads the cut symbols, which are not the functions' inputs, so the key's serialization failed
    (after 0.02 s for the 20-element Goland wing, 0.3 s for the flying wing at 45 elements per wing) and turned the
    store off; most of their functions would not be kept anyway (their builds take less than STORE_GAIN times
    their loads: the Goland wing's block function, 0.40 M instructions, builds in 0.5-0.7 s CPU; the flying
    wing's, 3.6 M, in 5.4 s)."""
    import numpy as np

    from . import functions
    from .function_store import FunctionStore

    sym = model.symbols
    if sym.blocks is not None:
        return FunctionStore("", enabled=False)
    fixed = np.concatenate([part.fixed_numbers() for part in model.aero_parts] or [np.zeros(0)])
    return FunctionStore.for_expressions(sym.inputs + [sym.open_symbols], sym.content() + [ca.DM(fixed)], functions)
