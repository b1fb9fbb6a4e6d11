"""The public Python API: what ``import flexsim`` offers (flexsim/__init__.py loads it lazily).

Load an aircraft, build its model, find equilibria, linearize a view, list its modes, sweep a family of linear
models for flutter (p, p-k, V-g), fly through a gust, or run a whole scenario file:

    spec = flexsim.load_aircraft("aircraft/goland_wing.toml")
    model = flexsim.build_model(spec, aero="QS")             # or "US" with unsteady="jones" / "peters"
    tunnel = flexsim.wind_tunnel(model, rho=1.225)          # speed -> clamped equilibrium
    lin = flexsim.linearize(model, tunnel(100.0), "CW:wing")
    flexsim.modes(lin)                                       # typed modes with frequencies and damping
    family = flexsim.linear_family(model, tunnel, "CW:wing", circulatory=True)
    flexsim.pk_method(family, speeds).flutter.speed
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .context import AeroOptions, RunContext
from .equilibrium import Condition, FlightCondition, TrimContinuation, TrimSolver, clamped_equilibrium
from .linear.model import LinearModel
from .stability.eigen import eigen
from .stability.modes import Mode, classify


@dataclass(frozen=True)
class ModalRoot:
    """One root of a linear model with its typed identity."""

    mode: Mode
    eigenvalue: complex

    @property
    def name(self) -> str:
        return self.mode.name

    @property
    def frequency_hz(self) -> float:
        return abs(self.eigenvalue.imag) / (2 * np.pi)

    @property
    def damping_ratio(self) -> float | None:
        mag = abs(self.eigenvalue)
        return -self.eigenvalue.real / mag if mag > 0 else None


def modes(lin: LinearModel, oscillating_only: bool = False) -> list[ModalRoot]:
    """The roots of a linear model with their identities (one of each complex pair: Im >= 0), aerodynamic lag
    roots left out; ``oscillating_only``: complex roots only."""
    e = eigen(lin)
    out = [ModalRoot(m, complex(z)) for m, z in zip(classify(e), e.values) if z.imag >= 0 and m.kind != "lag"]
    return [r for r in out if r.eigenvalue.imag > 0] if oscillating_only else out


def trim(model, condition: FlightCondition, kind: str = "flexible", thrust_limits: bool = True,
         context: RunContext | None = None, start=None):
    """The free-flight trim of ``model`` at ``condition`` (kind 'flexible' or 'rigid'); a ``context`` keeps the
    trim solver for later calls."""
    solver = (context.trim_solver(model, kind, thrust_limits) if context is not None
              else TrimSolver(model, kind, thrust_limits))
    return solver.solve(condition, start)


def wind_tunnel(model, rho: float, alpha_deg: float = 0.0, gravity: bool = False, fc: float = 1.0,
                load_scale: float = 1.0) -> Callable:
    """speed -> the clamped static equilibrium of ``model`` at density ``rho`` and angle of attack ``alpha_deg``,
    its point loads ([[point_load]]) times ``load_scale``."""
    from .equilibrium.clamped import ClampedContinuation

    g = 9.80665 if gravity else 0.0
    return ClampedContinuation(model, lambda V: Condition(V, rho, fc, g, np.deg2rad(alpha_deg), 0.0, 0.0, load_scale))


def level_flight(model, rho: float, altitude: float = 0.0, kind: str = "flexible", fc: float | Callable = 1.0,
                 thrust_limits: bool = True, context: RunContext | None = None) -> Callable:
    """speed -> the level-flight trim of ``model`` (continued from the nearest trim already solved by this
    function); ``fc`` a compressibility factor or a function of the speed."""
    solver = (context.trim_solver(model, kind, thrust_limits) if context is not None
              else TrimSolver(model, kind, thrust_limits))
    continuation = TrimContinuation(solver)

    def at(V: float):
        f = fc(V) if callable(fc) else fc
        return continuation(FlightCondition("level", V, rho, f, 9.80665, altitude))

    return at


def time_run(model, equilibrium, t_end: float, dt: float = 0.01, disturbances=(), inputs=(), linear: bool = False,
             step: float = 0.02, context: RunContext | None = None):
    """A time run from a free-flight trim through ``disturbances`` (e.g. OneMinusCosine gusts) and control
    ``inputs`` (ControlInput): the nonlinear model by exponential time differencing, or its linear model."""
    from .model.linearize import full_linear_model
    from .simulate.inputs import InputSet
    from .spec.limits import check_followed

    check_followed(model.spec, "time", "time_run")  # exact beams above the frequencies flexsim follows
    from .simulate.linear_run import LinearSimulator, strip_wind_along_trim, wind_at_origin
    from .simulate.nonlinear import NonlinearSimulator

    ctx = context or RunContext()
    inp = InputSet(tuple(inputs))
    full = full_linear_model(model, equilibrium, outputs=True)
    if linear:
        return LinearSimulator(full, dt).run(t_end, lambda t: inp.delta_array(model.controls, t),
                                             strip_wind_along_trim(model, full.point, list(disturbances)),
                                             wind_at_origin(list(disturbances), full.point, model.layout), model)
    sim = NonlinearSimulator(model, equilibrium.p, equilibrium.u, disturbances, inp, functions=ctx.simulation(model))
    return sim.run_etd(equilibrium.x, full.state_matrix(), t_end, dt, max(step, dt), lin=full)


__all__ = ["AeroOptions", "ModalRoot", "RunContext", "level_flight", "modes", "time_run", "trim", "wind_tunnel"]
