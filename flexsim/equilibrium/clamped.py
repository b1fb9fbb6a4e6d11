"""Static equilibrium of a clamped aircraft or component: the body held at a given airspeed, angle of attack
and sideslip (a restrained aircraft or a cantilever component in a wind tunnel); the static aeroelastic
deflection of the elastic coordinates (and the steady lag states) is solved by Newton's method with the exact
jacobian of the model. Converged means the residual is within the tolerance and the state a valid answer
(model/validity.py: finite, exact beams' elements within their rotation bound, modal beams within their
deflection bound); a non-finite residual, a singular jacobian or an invalid state is a non-converged
equilibrium with its ``status`` saying why."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import EquilibriumCause
from ..model.build import Model
from ..model.linearize import equilibrium_rates
from ..model.validity import state_problem
from .conditions import Condition
from .diagnosis import row_meaning, unbalanced


@dataclass
class Equilibrium:
    x: np.ndarray
    u: np.ndarray
    w: np.ndarray
    p: np.ndarray
    residual: float
    iterations: int
    converged: bool
    speed: float = float("nan")  # m/s
    altitude: float = 0.0  # m
    status: str = ""  # why it did not converge ("" if it did)
    invalid: str = ""  # the residual converged to a state outside the model's range (model/validity.py): why
    cause: EquilibriumCause | None = None  # why it did not converge, in physical terms (where known)
    # the Mach number of the panel methods linearized about it when fixed (a non-matched analysis; None: the flight
    # Mach number of its speed and altitude, flexsim.linear.model.OperatingPoint.fixed_mach)
    fixed_mach: float | None = None
    unknowns = None  # a clamped equilibrium has no trim unknowns

    def __repr__(self) -> str:
        """One line (the state vectors are attributes, not shown), as a Trim's."""
        outcome = "converged" if self.converged else f"not converged ({self.status or self.invalid})"
        return (f"Equilibrium(clamped at {self.speed:.5g} m/s, h {self.altitude:.5g} m, {outcome}, residual "
                f"{self.residual:.2g}, {self.iterations} iterations, {self.x.size} states)")


def body_velocity(speed: float, alpha: float, beta: float) -> np.ndarray:
    return speed * np.array([np.cos(alpha) * np.cos(beta), np.sin(beta), np.sin(alpha) * np.cos(beta)])


def clamped_equilibrium(model: Model, cond: Condition, u=None, tol: float = 1e-10, max_iter: int = 30,
                        solve_elastic: bool = True, start: Equilibrium | None = None,
                        components: list[str] | None = None) -> Equilibrium:
    """Body clamped at (speed, alpha, beta) with pitch attitude alpha (level wind); elastic and lag
    states solved for a static equilibrium (Newton from the undeformed state, or from ``start``'s elastic
    and lag states: continuation in load or speed for large deflections). ``components``: only their elastic
    and lag states are solved, the others' held undeformed (a CW view); default all."""
    lay = model.layout
    x = np.zeros(lay.n)
    if components is None:
        keep = np.concatenate([lay.groups["q"], lay.lag])
        rows_all = np.concatenate([lay.groups["qd"], lay.lag])
    else:
        keep = np.concatenate([lay.component_q[c] for c in components] + [lay.component_lag[c] for c in components])
        rows_all = np.concatenate([lay.component_qd[c] for c in components]
                                  + [lay.component_lag[c] for c in components])
    keep, rows_all = keep.astype(int), rows_all.astype(int)
    if start is not None:
        x[keep] = np.asarray(start.x, float)[keep]
    x[lay.groups["V"]] = body_velocity(cond.speed, cond.alpha, cond.beta)
    x[lay.index("theta")] = cond.alpha
    u = np.zeros(len(model.controls)) if u is None else np.asarray(u, float)
    w = np.zeros(model.n_wind)
    p = model.parameters(cond.p, cond.speed, cond.altitude)
    free = keep if solve_elastic else np.zeros(0, int)
    rows = rows_all if solve_elastic else np.zeros(0, int)
    res, it = 0.0, 0
    # exact beams: the residual itself at xdot = xd (it is linear in xdot; as the free-flight trim takes it), not
    # E xd - f: E's symbolic jacobian through the beams' chains is the larger part of their dae function, and the
    # Newton step's jacobian comes from lin_states' blocks anyway. The rows solved (qd, lag) read none of xd's
    # nonzero entries (R, Theta), so both give the same numbers. It is the residual as built that is evaluated
    # (functions.residual_as_built: the same numbers without the merge of the whole graph, which a flutter sweep of
    # a clamped wing needs for nothing else)
    direct = model.structure.nonlinear
    for it in range(max_iter + 1):
        xd = equilibrium_rates(model, x)
        with np.errstate(all="ignore"):  # overflow in a diverging iteration: the residual test says so
            if direct:
                r = model.functions.dense("residual_as_built")(xd, x, u, w, p)[0].ravel()[rows]
            else:
                E, f = model.functions.dense("dae")(x, u, w, p)
                r = (E @ xd - f.ravel())[rows]
        res = float(np.linalg.norm(r, np.inf)) if r.size else 0.0
        if not np.isfinite(res):
            return Equilibrium(x, u, w, p, res, it, False, cond.speed, cond.altitude,
                               "Newton left the finite numbers (the residual is not finite)")
        if res <= tol * (1.0 + cond.rho * cond.speed**2) or free.size == 0:
            invalid = state_problem(model, x)
            return Equilibrium(x, u, w, p, res, it, not invalid, cond.speed, cond.altitude,
                               f"the equilibrium is outside the model's range: {invalid}" if invalid else "", invalid)
        J = model.functions.dense("lin_states")(xd, x, u, w, p)[1]
        try:
            with np.errstate(all="ignore"):
                x[free] += np.linalg.solve(J[np.ix_(rows, free)], r)
        except np.linalg.LinAlgError as e:
            return Equilibrium(x, u, w, p, res, it, False, cond.speed, cond.altitude,
                               f"the jacobian is singular (LinAlgError: {e})")
    scale = 1.0 + cond.rho * cond.speed**2  # the residual's scale in the convergence test
    return Equilibrium(x, u, w, p, res, it, False, cond.speed, cond.altitude,
                       f"no convergence in {max_iter} Newton iterations", "",
                       unbalanced([row_meaning(lay, int(i)) for i in rows], r / scale))


def stepped(solve, v0: float, v: float, start, max_halvings: int):
    """The equilibrium at v reached through intermediate values from v0 (where ``start`` holds), 2, 4, ...
    steps (doubled up to ``max_halvings`` times), each solved from the one before: ``solve(value, start,
    fraction of the path)`` gives an equilibrium with ``.converged`` (and ``.invalid``: why a converged residual
    is not a valid state); None if no step count gets through. A path that leaves the model's range
    (``invalid``) no later than the coarser path before it did is the equilibrium branch leaving it, not a
    Newton step too long: that invalid equilibrium is returned, no more steps are tried."""
    steps, left = 2, None
    for _ in range(max_halvings):
        prev = start
        for k, vi in enumerate(np.linspace(v0, v, steps + 1)[1:], 1):
            prev = solve(float(vi), prev, k / steps)
            if not prev.converged:
                break
        else:
            return prev
        if getattr(prev, "invalid", ""):
            if left is not None and k / steps <= left:
                return prev
            left = k / steps
        steps *= 2
    return None


def preferred(direct, via):
    """What a continuation reports for a value: the stepped path's equilibrium ``via`` (stepped's answer) if
    it converged; else the direct solve's if that converged outside the model's range (its state is at the
    value asked, an invalid one of stepped's on the way to it); else stepped's invalid one, else the direct."""
    if via is not None and via.converged:
        return via
    if getattr(direct, "invalid", "") or via is None:
        return direct
    return via


class ClampedContinuation:
    """speed -> clamped equilibrium, continued from the nearest speed already solved: Newton from that
    equilibrium's deflection, and if it fails, through intermediate speeds (the dynamic pressure, hence the
    load, grows with V^2; from rest, the point loads grow along with the speed), which a very flexible wing at
    incidence needs (a geometrically exact beam deflecting
    by a quarter of its span does not converge from the undeformed state in one Newton solve)."""

    def __init__(self, model: Model, condition_at, u=None, max_halvings: int = 6):
        self.model, self.condition_at, self.u, self.max_halvings = model, condition_at, u, max_halvings
        self.solved: dict[float, Equilibrium] = {}

    def _solve(self, V: float, start: Equilibrium | None, load: float = 1.0) -> Equilibrium:
        cond = self.condition_at(V)
        if load != 1.0:  # the path from rest: the point loads grow with it (they do not with V)
            cond = replace(cond, load_scale=cond.load_scale * load)
        return clamped_equilibrium(self.model, cond, self.u, start=start)

    def __call__(self, V: float) -> Equilibrium:
        V = float(V)
        if V in self.solved:
            return self.solved[V]
        near = min(self.solved, key=lambda v: abs(v - V)) if self.solved else None
        # (a modal model converges from the undeformed state: it starts there, so its answers do not depend on
        # the order of the speeds asked)
        start = self.solved.get(near) if self.model.structure.nonlinear else None
        eq = self._solve(V, start)
        if not eq.converged:
            eq = preferred(eq, stepped(lambda Vi, prev, frac: self._solve(Vi, prev, frac if near is None else 1.0),
                                       0.0 if near is None else near, V, start, self.max_halvings))
        if eq.converged:
            self.solved[V] = eq
        return eq
