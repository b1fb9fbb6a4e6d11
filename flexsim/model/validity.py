"""Whether a state of a model is inside the range its structural models hold, checked wherever a result is
produced (static equilibria, trims, linearizations, every sample of a nonlinear time run): a state outside it
is a failure, never a converged answer.

- every state finite;
Each structure part says what its range is (``problems``, structure/part.py):
- an exact beam (structure/exact_beam.py): every element rotation |theta_k| at most MAX_ELEMENT_ROTATION
  (0.75 rad: the series of its kinematics are exact to 1e-13 there and wrong beyond, by 2 % of an element's
  chord at 5 rad and a factor of 1000 at 10 rad), the node spacing the chord of each element's arc from the
  closed form of the same kinematics (to 1e-9 of the element length: what the series give is the geometry
  reported) and no element stretched to a non-positive length;
- a modal beam (structure/modal_beam.py, linear shapes): its own elastic displacement (elastic axis, 21 stations)
  at most MODAL_DEFLECTION_FRACTION of its length, the bound at which time runs stop (simulate/history.py Limits).
"""

from __future__ import annotations

import numpy as np

from ..errors import AnalysisError

MODAL_DEFLECTION_FRACTION = 0.5  # of a modal component's length; Limits.tip_fraction's default for time runs


def state_problems(model, x, deflection_fraction: float = MODAL_DEFLECTION_FRACTION) -> list[str]:
    """Every reason why state ``x`` of ``model`` is not a valid answer (empty: valid): every state finite, every
    component's coordinates inside its structure part's range (its ``problems``). The model keeps the last
    state's answer (``Model.last_state_check``): a trim's solution is checked again by its linearization, at the
    same state bit for bit (an exact beam's check: about 2 ms per beam at 45 elements)."""
    x = np.asarray(x, float)
    if not np.all(np.isfinite(x)):
        bad = [model.layout.names[i] for i in np.flatnonzero(~np.isfinite(x))[:3]]
        return [f"a state is not finite (NaN or infinity: {', '.join(bad)})"]
    key = (x.tobytes(), float(deflection_fraction))
    held = getattr(model, "last_state_check", None)
    if held is not None and held[0] == key:
        return list(held[1])
    out = []
    q = x[model.layout.groups["q"]]
    for cols, check in model.range_checks():
        out += check.problems(q[cols], deflection_fraction)
    if hasattr(model, "last_state_check"):
        model.last_state_check = (key, tuple(out))
    return out


def state_problem(model, x, deflection_fraction: float = MODAL_DEFLECTION_FRACTION) -> str:
    """The first reason why ``x`` is not a valid answer, or "" (valid)."""
    found = state_problems(model, x, deflection_fraction)
    return found[0] if found else ""


def check_state(model, x, where: str = "") -> None:
    """An AnalysisError if ``x`` is not a valid answer (``where``: what the state is, to lead the message)."""
    problem = state_problem(model, x)
    if problem:
        raise AnalysisError(f"{where}: {problem}" if where else problem)


class StateScreen:
    """What a time run checks at every sample besides the finite states and the load limits: the screens of the
    model's structure parts (an exact beam: its element rotations within their bound, exact_beam.RotationScreen),
    vectorized over many samples: ``first(X)`` the first row beyond one and the message, ``ok(x)`` one state's
    quick test. ``of(model)``: None if no part screens anything."""

    def __init__(self, screens: list):
        self.screens = screens

    @classmethod
    def of(cls, model) -> "StateScreen | None":
        q = model.layout.groups["q"]
        screens = [cs.part.screen(cs.component, q[model.structure.cols(cs.component.name)])
                   for cs in model.structures]
        screens = [s for s in screens if s is not None]
        return cls(screens) if screens else None

    def ok(self, x: np.ndarray) -> bool:
        return all(s.ok(x) for s in self.screens)

    def first(self, X: np.ndarray):
        """(row, message) of the first sample of X (P, n_x) beyond a screen's bound, or None."""
        found = [f for f in (s.first(X) for s in self.screens) if f is not None]
        return min(found, key=lambda r: r[0]) if found else None
