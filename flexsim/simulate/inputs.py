"""Control input histories: step, doublet, 3-2-1-1 and tabulated, as functions of time for numbers and
CasADi symbols (so that the integrator sees them inside the ODE, without restarts)."""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

SHAPES = ("step", "doublet", "3211", "table")


@dataclass(frozen=True)
class ControlInput:
    """A history added to the trim value of one control. Angles in radians (throttle: fraction).

    step: amplitude from ``start`` on; doublet: +amplitude for ``duration``, then -amplitude for ``duration``;
    3211: +A for 3 d, -A for 2 d, +A for d, -A for d (d = ``duration``); table: linear in (times, values)."""

    control: str
    shape: str
    amplitude: float = 0.0
    start: float = 0.0
    duration: float = 1.0
    times: tuple[float, ...] = ()
    values: tuple[float, ...] = ()

    def _pieces(self):
        d, A, t0 = self.duration, self.amplitude, self.start
        if self.shape == "step":
            return [(t0, np.inf, A)]
        if self.shape == "doublet":
            return [(t0, t0 + d, A), (t0 + d, t0 + 2 * d, -A)]
        if self.shape == "3211":
            edges = t0 + d * np.cumsum([0, 3, 2, 1, 1])
            return [(edges[i], edges[i + 1], s * A) for i, s in enumerate((1, -1, 1, -1))]
        raise ValueError(self.shape)

    def __call__(self, t):
        sym = isinstance(t, (ca.SX, ca.MX))
        if self.shape == "table":
            if sym:
                return ca.interpolant(f"u_{self.control}", "linear", [np.asarray(self.times, float)],
                                      np.asarray(self.values, float))(t)
            return np.interp(t, self.times, self.values)
        out = 0.0
        for a, b, v in self._pieces():
            if sym:
                out = out + ca.if_else(ca.logic_and(t >= a, t < b), v, 0.0)
            else:
                out = out + np.where((np.asarray(t) >= a) & (np.asarray(t) < b), v, 0.0)
        return out


@dataclass(frozen=True)
class InputSet:
    inputs: tuple[ControlInput, ...] = field(default_factory=tuple)

    def delta(self, controls: list[str], t):
        """Increments of every control at time t (list, in the model's control order)."""
        out = []
        for name in controls:
            total = 0.0
            for c in self.inputs:
                if c.control == name:
                    total = total + c(t)
            out.append(total)
        return out

    def breakpoints(self) -> list[float]:
        """Times at which an input jumps (edges of steps, doublets, 3-2-1-1 pulses); tables are continuous."""
        return sorted({e for c in self.inputs if c.shape != "table" for a, b, _ in c._pieces() for e in (a, b)
                       if np.isfinite(e)})

    def delta_array(self, controls: list[str], t: np.ndarray) -> np.ndarray:
        """Increments of every control at the times t: (n_controls, n_t)."""
        t = np.asarray(t, float)
        return np.array([np.broadcast_to(np.asarray(v, float), t.shape) for v in self.delta(controls, t)]).reshape(
            len(controls), t.size)
