"""Free-flight trim as an NLP solved by IPOPT through CasADi, with Gauss-Newton continuation.

One IPOPT problem per model and trim kind (rigid: the zero-order equations, elastic coordinates at zero, Tuzcu
2008; flexible: with the static elastic deflection); flight conditions change only bounds and parameters.
Continuation is explicit: ``TrimSolver.solve(cond, start=...)`` starts from a given trim, and a
``TrimContinuation`` keeps the trims of one sweep and starts each from the nearest in speed, so that a trim
never depends on what another analysis solved before it.
"""

from __future__ import annotations

import sys
import time
import warnings
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.linalg as sla

from ..errors import EquilibriumCause
from ..model.build import Model
from ..model.linearize import equilibrium_rates
from ..model.validity import state_problem
from .conditions import MANEUVERS, TRIM_KINDS, FlightCondition
from .diagnosis import KINEMATIC_ROWS, limit_needs, limit_way_out, row_meaning, unbalanced



@dataclass
class Trim:
    kind: str  # rigid | flexible
    condition: FlightCondition
    converged: bool
    residual: float  # scaled infinity norm of the equilibrium equations
    status: str
    x: np.ndarray
    u: np.ndarray
    w: np.ndarray
    p: np.ndarray
    unknowns: dict
    deflections: dict  # component -> {tip_deflection_m, tip_twist_deg}
    iterations: int = 0
    seconds: float = 0.0
    z: np.ndarray | None = None  # the solver's unknowns [x, u, Omega] (a start for continuation)
    jacobian: np.ndarray | None = field(default=None, repr=False)  # d[dyn; kin]/dz near z (continuation's chord)
    invalid: str = ""  # the residual converged to a state outside the model's range (model/validity.py): why
    cause: EquilibriumCause | None = None  # why it did not converge, in physical terms (where known)
    continuation_stopped: bool = False  # x, u are where a continuation in load stopped, not a solver's iterate

    @property
    def speed(self) -> float:
        return self.condition.speed

    @property
    def altitude(self) -> float:
        return self.condition.altitude

    def __repr__(self) -> str:
        """One line: the condition, the outcome and the trim unknowns that are not zero (the state vectors and
        the jacobian are attributes, not shown: printed whole they ran to 6,000 characters)."""
        c = self.condition
        shown = ", ".join(f"{k}={v:.4g}" for k, v in (self.unknowns or {}).items()
                          if isinstance(v, float) and abs(v) > 1e-9)
        outcome = "converged" if self.converged else f"not converged ({self.status})"
        return (f"Trim({self.kind}, {c.maneuver} at {c.speed:.5g} m/s, h {c.altitude:.5g} m, {outcome}, "
                f"residual {self.residual:.2g}{', ' + shown if shown else ''})")


class TrimSolver:
    """One IPOPT problem per model and trim kind; flight conditions change only bounds and parameters.

    Decision variables: the whole state x, the controls u and the turn rate Omega. Fixed variables have
    equal bounds (position, heading, elastic velocities; the elastic coordinates for a rigid trim).
    Constraints: the dynamic equations (body velocity and rate rows, elastic rows for a flexible trim,
    lag-state rows) with xdot from the kinematics, |V| = speed, the flight-path angle, and
    omega = Omega C_bi e_z + [0, Q, 0] (Q the pull-up pitch rate); a glide drops the flight-path condition
    (the flight-path angle becomes a trim unknown) and holds the throttle at zero. The objective is a small
    regularization; when the constraints outnumber the free variables (an aircraft without lateral
    controls, whose lateral equations hold by symmetry) the dynamic residuals become variables e with
    r(z) = e and the objective 1/2 |e|^2, solved with its Gauss-Newton Hessian (the regularized equations with
    IPOPT's limited-memory one; where the Gauss-Newton form fails, _fallback). Either way the result is checked on
    the full scaled residual."""

    def __init__(self, model: Model, kind: str, thrust_limits: bool = True):
        import casadi as ca

        from ..model.kinematics import c_bi, euler_rates

        if kind not in TRIM_KINDS:
            raise ValueError(f"trim kind must be one of {TRIM_KINDS}")
        self.model, self.kind, self.thrust_limits = model, kind, thrust_limits
        lay = model.layout
        g = lay.groups
        nx, nu = lay.n, len(model.controls)
        x = ca.SX.sym("x", nx)
        u = ca.SX.sym("u", nu)
        Om = ca.SX.sym("Omega")
        NP = self.n_p = model.n_p  # the model's parameters (with its parts' own) lead the trim's
        par = ca.SX.sym("par", NP + 3)  # rho, fc, g, load_scale, [the parts' parameters], speed, gamma, Q
        V, th, om = x[g["V"]], x[g["Theta"]], x[g["omega"]]
        C = c_bi(th)
        xd = ca.SX.zeros(nx)
        xd[g["R"]] = ca.mtimes(C.T, V)
        xd[g["Theta"]] = euler_rates(th, om)
        # exact beams: the residual itself at xdot = xd (it is linear in xdot), and the trim's jacobian from the
        # model's own jacobians by the chain rule (_chain_jacobian): symbolic derivatives of E(x) xd - f through
        # the beams' chains would be a second graph of tens of millions of instructions
        self._chain_rule = model.structure.nonlinear
        if self._chain_rule:
            r = model.functions.residual_as_built()(xd, x, u, ca.DM.zeros(model.n_wind), par[0:NP])
            self._xd = ca.Function("trim_xd", [x], [xd, ca.jacobian(xd, x)])
        else:
            E, f = model.functions.dae()(x, u, ca.DM.zeros(model.n_wind), par[0:NP])
            r = ca.mtimes(E, xd) - f
        rows = np.concatenate([g["V"], g["omega"], (g["qd"] if kind == "flexible" else np.zeros(0, int)), lay.lag])
        self.rows = rows.astype(int)
        dyn = r[self.rows]
        speed, gamma, Q = par[NP], par[NP + 1], par[NP + 2]
        vdot_inertial = ca.mtimes(C.T, V)
        kin = ca.vertcat(ca.dot(V, V) - speed**2, vdot_inertial[2] + speed * ca.sin(gamma),
                         om - Om * C[:, 2] - ca.vertcat(0, Q, 0))
        z = ca.vertcat(x, u, Om)
        self.n_z = z.shape[0]
        self.n_dyn = int(dyn.shape[0])
        self.kin_n = int(kin.shape[0])
        self._nlp_args = (z, par, dyn, kin)
        self._solvers: dict[bool, object] = {}
        self._fallback_solvers: dict[bool, object] = {}  # the least-squares form with the limited-memory Hessian
        from ..model.evaluate import DenseFunction, Remembered

        # numpy in, numpy out; its last point remembered (a trim evaluates its solution's residual up to 4 times)
        self._resid = Remembered(DenseFunction(ca.Function("resid", [z, par], [dyn, kin])))
        if self._chain_rule:  # numpy in and out (a CasADi matrix's conversion cost more than its evaluation)
            self._xd = DenseFunction(self._xd)
            self._moving = np.concatenate([g["R"], g["Theta"]]).astype(int)  # xd's only rows that are not zero
            self._kin = DenseFunction(ca.Function("trim_kin", [z, par], [ca.jacobian(kin, z)]))
        self._mass = float(np.array(model.functions.kinetic()(np.zeros(model.n_x))[1])[0, 0])
        self._jac = None
        self._form = False  # the form of IPOPT's problem the conditions solved so far took (least squares?)

    def _solver(self, least_squares: bool, limited_memory: bool = False):
        """IPOPT's problem in the equations form or the least-squares form (its Gauss-Newton Hessian; with
        ``limited_memory`` IPOPT's limited-memory one instead: the fallback where the Gauss-Newton form fails)."""
        import casadi as ca

        store = self._fallback_solvers if limited_memory else self._solvers
        if least_squares not in store:
            z, par, dyn, kin = self._nlp_args
            scale = ca.SX.sym("scale", self.n_dyn)
            ps = ca.vertcat(par, scale)
            scaled = dyn / scale
            opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": 1e-12,
                    "ipopt.constr_viol_tol": 1e-12, "ipopt.max_iter": 200}
            if least_squares:  # residuals as extra variables e: min 1/2 |e|^2 s.t. r(z) = e
                e = ca.SX.sym("e", self.n_dyn)
                w = ca.vertcat(z, e)
                nlp = {"x": w, "p": ps, "f": 0.5 * ca.sumsqr(e), "g": ca.vertcat(scaled - e, kin)}
                if limited_memory:
                    opts["ipopt.hessian_approximation"] = "limited-memory"
                else:
                    opts["hess_lag"] = self._gauss_newton_hessian(w, ps)
            else:
                nlp = {"x": z, "p": ps, "f": 1e-8 * ca.sumsqr(z[-1 - len(self.model.controls):]), "g": ca.vertcat(scaled, kin)}
                opts["ipopt.hessian_approximation"] = "limited-memory"
            name = f"trim_{self.kind}_{'least_squares' if least_squares else 'equations'}"
            if least_squares and limited_memory:
                name += "_limited_memory"
            store[least_squares] = self.model.functions.stored(
                name, lambda: ca.nlpsol("trim", "ipopt", nlp, opts), sys.modules[__name__])
        return store[least_squares]

    def _gauss_newton_hessian(self, w, ps):
        """The least-squares form's Hessian of the Lagrangian, sigma diag(0 on z, 1 on e), the Gauss-Newton one
        (Nocedal & Wright 2006, sec. 10.3 and 18.1): the Lagrangian sigma/2 |e|^2 + lambda^T [r(z)/s - e; kin(z)]
        has the exact Hessian sigma on e plus the constraints' curvatures in z weighted by lambda; at a trim the
        equations hold (e = 0 to rounding), stationarity in e gives lambda_dyn = sigma e = 0 and then in z
        lambda_kin = 0 (the kinematic rows independent), so the curvature terms vanish: this Hessian is the exact
        one at the solution (Newton's convergence near it) and needs no second derivatives of the model. The
        limited-memory Hessian used before ran out of IPOPT's 200 iterations on every flying-wing model's first
        trim (a symmetric aircraft without lateral controls: its lateral rows hold by symmetry and outnumber
        the unknowns, so this form), its objective jumping by orders of magnitude, until Gauss-Newton polished it;
        with this Hessian 12-20 iterations (20-130 m/s)."""
        import casadi as ca

        sigma, lam = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", self.n_dyn + self.kin_n)
        diagonal = ca.vertcat(ca.SX(self.n_z, 1), sigma * ca.SX.ones(self.n_dyn))  # structural zeros on z
        return ca.Function("nlp_hess_l", [w, ps, sigma, lam], [ca.diag(diagonal)])

    def _jacobian(self):
        """(z, par) -> (dyn, kin, d[dyn; kin]/dz) (dense numpy), Gauss-Newton's jacobian: for models with exact
        beams from the model's own jacobians by the chain rule (_chain_jacobian); for the others IPOPT's own
        constraint jacobian (nlpsol's nlp_jac_g: the symbolic jacobian of [dyn / scale (- e); kin], built once
        for both) at unit scales and e = 0, which is d[dyn; kin]/dz to the bit (dyn / 1 = dyn), so that the
        derivative of the trim's equations is built once, not a second time for Newton."""
        if self._jac is None and self._chain_rule:
            self._jac = self._chain_jacobian
        elif self._jac is None:
            from ..model.evaluate import DenseFunction

            lsq = self._form if self._form in self._solvers or not self._solvers else next(iter(self._solvers))
            jac_g = DenseFunction(self._solver(lsq).get_function("nlp_jac_g"))
            n_dyn, n_z = self.n_dyn, self.n_z
            e, ones = np.zeros(n_dyn if lsq else 0), np.ones(n_dyn)

            def jacobian(z, par):
                g, J = jac_g(np.concatenate([z, e]), np.concatenate([par, ones]))
                return g[:n_dyn], g[n_dyn:], J[:, :n_z]
            self._jac = jacobian
        return self._jac

    def bounds(self, cond: FlightCondition, relaxed: bool = False):
        """(lb, ub, par) of the unknowns at ``cond``; ``relaxed``: without the control and thrust limits (what a
        failed trim's diagnosis solves to find the values it needed)."""
        model, lay = self.model, self.model.layout
        g = lay.groups
        idx = {n: i for i, n in enumerate(lay.names)}
        nx = lay.n
        lb, ub = np.full(self.n_z, -np.inf), np.full(self.n_z, np.inf)

        def fix(i, v):
            lb[i] = ub[i] = v

        for n, v in (("x_N", 0.0), ("y_E", 0.0), ("z_D", -cond.altitude), ("psi", 0.0)):
            fix(idx[n], v)
        for i in g["qd"]:
            fix(i, 0.0)
        if self.kind == "rigid":
            for i in g["q"]:
                fix(i, 0.0)
        lb[idx["theta"]], ub[idx["theta"]] = -np.pi / 2 + 0.05, np.pi / 2 - 0.05
        lb[idx["phi"]], ub[idx["phi"]] = -np.pi / 2 + 0.05, np.pi / 2 - 0.05
        lb[idx["u"]] = 0.0
        Q, om = 0.0, nx + len(model.controls)
        if cond.maneuver == "level":
            fix(idx["phi"], 0.0)
            fix(om, 0.0)
        elif cond.maneuver == "turn":
            fix(idx["v"], 0.0)  # coordinated: no sideslip
            if cond.bank is not None:
                fix(idx["phi"], cond.bank)
            elif cond.turn_rate is not None:
                fix(om, cond.turn_rate)
            else:
                raise ValueError("a turn needs a bank angle or a turn rate")
        elif cond.maneuver == "pullup":
            fix(idx["phi"], 0.0)
            fix(om, 0.0)
            Q = (cond.load_factor - 1.0) * cond.g / cond.speed
        elif cond.maneuver == "glide":  # straight and wings level, unpowered; the flight path is free (kin_scale)
            fix(idx["phi"], 0.0)
            fix(om, 0.0)
        else:
            raise ValueError(f"unknown maneuver {cond.maneuver!r} ({', '.join(MANEUVERS)})")
        for j, name in enumerate(model.controls):
            if name == "throttle" and cond.maneuver == "glide":
                fix(nx + j, 0.0)
            elif name == "throttle":
                lb[nx + j], ub[nx + j] = 0.0, (1.0 if self.thrust_limits and not relaxed else np.inf)
            else:
                lim = np.inf if relaxed else control_limit(model, name)
                lb[nx + j], ub[nx + j] = -lim, lim
        par = np.concatenate([model.parameters(cond.p, cond.speed, cond.altitude), [cond.speed, cond.gamma, Q]])
        return lb, ub, par

    def scales(self, cond: FlightCondition) -> np.ndarray:
        """Residual scales: forces by the weight, moments by weight x reference length, elastic rows by
        the weight, lag rows by 1 (they are angles per unit reduced time)."""
        m = self._mass
        W = max(m * max(cond.g, 1.0), 1e-9)
        L = max(self.model.spec.reference.chord, 1.0)
        lay = self.model.layout
        g = lay.groups
        sc = np.full(self.n_dyn, cond.speed)  # lag rows
        sc[np.isin(self.rows, np.concatenate([g["V"], g["qd"]]))] = W
        sc[np.isin(self.rows, g["omega"])] = W * L
        return sc

    @staticmethod
    def kinematic_scales(cond: FlightCondition) -> np.ndarray:
        """Scales of the kinematic conditions [|V|^2 - V^2, flight path, omega (3)]; infinite (the condition
        dropped) for the flight path of a glide, whose angle is a trim unknown."""
        return np.array([cond.speed**2, np.inf if cond.maneuver == "glide" else cond.speed, 1.0, 1.0, 1.0])

    def _residual(self, z, par, sc, kin_scale) -> float:
        dyn, kin = (a.ravel() for a in self._resid(z, par))
        r = np.concatenate([dyn / sc, kin / kin_scale])
        return float(np.abs(r).max()) if np.all(np.isfinite(r)) else float("nan")  # NaN never passes a test

    def _newton(self, z0, lb, ub, par, sc, kin_scale, tol, max_iter: int = 12, J0: np.ndarray | None = None):
        """Gauss-Newton on the scaled equations over the free variables (least-squares steps, so that
        equations that hold by symmetry do not need unknowns): (z, the last jacobian), or None if it leaves the
        bounds or stalls. With J0 (the jacobian of a neighbouring trim) the chord iterations start on it and
        evaluate a new one every four steps (if that fails, Newton from z0 with its own)."""
        if J0 is not None and J0.shape == (self.n_dyn + self.kin_n, self.n_z):
            out = self._chord(z0, lb, ub, par, sc, kin_scale, tol, max_iter, J0)
            if out is not None:
                return out
        return self._chord(z0, lb, ub, par, sc, kin_scale, tol, max_iter, None)

    def _chord(self, z0, lb, ub, par, sc, kin_scale, tol, max_iter, J0, rows=None, project=False):
        """The chord iterations of _newton; ``rows`` (a mask of the equations, dynamic then kinematic) keeps a
        subset (the rigid start: no elastic rows), ``project`` clips the iterate into the bounds instead of
        giving up there. Models with exact beams (_chain_rule) take ``_exact_chord``'s rule for the jacobian."""
        if self._chain_rule:
            return self._exact_chord(z0, lb, ub, par, sc, kin_scale, tol, max_iter, J0, rows, project)
        jacobian = self._jacobian()
        free = lb < ub
        z = z0.copy()
        w = np.concatenate([1.0 / sc, 1.0 / kin_scale])
        keep = (w > 0) if rows is None else (rows & (w > 0))  # a dropped condition (weight 0) is no equation
        Jf, J = None, J0
        for it in range(max_iter):
            if (J is None) or (it > 0 and it % 4 == 0):  # chord method: one jacobian serves four steps
                dyn, kin, J = jacobian(z, par)
                Jf = (J * w[:, None])[np.ix_(keep, free)]
            else:
                if Jf is None:
                    Jf = (J * w[:, None])[np.ix_(keep, free)]
                dyn, kin = (a.ravel() for a in self._resid(z, par))
            g = (np.concatenate([np.ravel(dyn), np.ravel(kin)]) * w)[keep]
            if np.abs(g).max() <= tol:
                return z, J
            if Jf.shape[0] == Jf.shape[1]:
                try:
                    dz = np.linalg.solve(Jf, -g)
                except np.linalg.LinAlgError:
                    dz = sla.lstsq(Jf, -g, lapack_driver="gelsy")[0]
            else:
                dz = sla.lstsq(Jf, -g, lapack_driver="gelsy")[0]
            z[free] += dz
            if project:
                z = np.clip(z, lb, ub)
            if np.any(z < lb - 1e-12) or np.any(z > ub + 1e-12) or not np.all(np.isfinite(z)):
                return None
        if rows is not None:
            dyn, kin = (a.ravel() for a in self._resid(z, par))
            return (z, J) if np.abs((np.concatenate([dyn, kin]) * w)[keep]).max() <= tol else None
        return (z, J) if self._residual(z, par, sc, kin_scale) <= tol else None

    CONTRACTION = 0.5  # a chord step that leaves more than this fraction of the residual: a new jacobian
    POLISH, POLISH_STEPS = 1e-3, 8  # below the tolerance, chord steps on to POLISH x tol (at most POLISH_STEPS)

    def _exact_chord(self, z0, lb, ub, par, sc, kin_scale, tol, max_iter, J0, rows, project):
        """_chord for models with exact beams, whose jacobian (the cut form's blocks, _chain_jacobian) costs as
        much as twenty chord steps: the chord matrix (J0, or the jacobian at the start) is factored once and kept
        while each step cuts the scaled residual by CONTRACTION at least (the chord method converges linearly, at
        a rate set by the chord matrix's distance from the jacobian: Kelley 1995, Iterative Methods for Linear and
        Nonlinear Equations, ch. 5), a new jacobian where a step does not. Past the tolerance the steps go on to
        POLISH x tol while they still contract (the rounding floor stops them; the trims of the Newton steps
        this replaces ended 1e-12 - 1e-11, so their linear models are kept to that). The jacobian returned is
        the one at the solution (evaluated there if the last was not): the linearization's at that point
        (model.functions' blocks keep their last evaluation: linearize reads it) and the next trim's chord
        matrix."""
        jacobian = self._jacobian()
        free = lb < ub
        z = z0.copy()
        w = np.concatenate([1.0 / sc, 1.0 / kin_scale])
        keep = (w > 0) if rows is None else (rows & (w > 0))  # a dropped condition (weight 0) is no equation
        J, step, at_z, last, best = J0, None, False, np.inf, None
        for it in range(max_iter + self.POLISH_STEPS + 1):
            if J is None:
                dyn, kin, J = jacobian(z, par)
                step, at_z = None, True
            else:
                dyn, kin = (a.ravel() for a in self._resid(z, par))
            g = (np.concatenate([np.ravel(dyn), np.ravel(kin)]) * w)[keep]
            size = np.abs(g).max()
            if size <= tol and (best is None or size < best[1]):
                best = (z.copy(), size, at_z)
            if best is not None and (size <= self.POLISH * tol or not size <= self.CONTRACTION * last
                                     or it == max_iter + self.POLISH_STEPS):
                z, size, at_z = best
                if not at_z:  # the jacobian at the solution (a trim's, not a load step's: its linearization's point)
                    J = (jacobian(z, par, solution=True) if rows is None and not project else jacobian(z, par))[2]
                return z, J
            if it >= max_iter or not np.isfinite(size):
                break
            if size > self.CONTRACTION * last and not at_z:  # the chord matrix no longer serves: a new one here
                dyn, kin, J = jacobian(z, par)
                step, at_z = None, True
            if step is None:
                step = _LeastSquares((J * w[:, None])[np.ix_(keep, free)])
            last = size
            z[free] += step(-g)
            at_z = False
            if project:
                z = np.clip(z, lb, ub)
            if np.any(z < lb - 1e-12) or np.any(z > ub + 1e-12) or not np.all(np.isfinite(z)):
                return None
        return None

    def _chain_jacobian(self, z, par, solution: bool = False):
        """(dyn, kin, d[dyn; kin]/dz) from the model's jacobians (E, J, Bu at xdot = xd(x)): d dyn/dx =
        (E dxd/dx - J)[rows], d dyn/du = -Bu[rows] (models with exact beams). At a trim's ``solution`` the
        mass matrix M(q) its linearization takes (linearize.operating_point) is evaluated beside the jacobian's
        solve (model/functions.py keeps its last evaluation; the same numbers, 10 ms of CasADi's virtual machine
        at 45 elements per wing beside 20 ms of numpy)."""
        lay, nu = self.model.layout, len(self.model.controls)
        x, u = z[: lay.n], z[lay.n : lay.n + nu]
        dxd = self._xd(x)[1]
        fn = self.model.functions
        args = (equilibrium_rates(self.model, x), x, u, np.zeros(self.model.n_wind), par[0:self.n_p])
        # at xdot = equilibrium_rates(x) (= xd(x)), the linearization's point: its blocks' last evaluation serves it
        if solution and fn.from_blocks:
            E, J, Bu = fn.dense("lin_states")(*args, beside=lambda: fn.dense("kinetic")(x))
        else:
            E, J, Bu = fn.dense("lin_states")(*args)
        dyn, kin = (a.ravel() for a in self._resid(z, par))
        jac = np.zeros((self.n_dyn + self.kin_n, self.n_z))
        moving = self._moving  # the rows of dxd/dx that are not zero (R, Theta: only they move in a steady state)
        jac[: self.n_dyn, : lay.n] = (E[:, moving] @ dxd[moving] - J)[self.rows]
        jac[: self.n_dyn, lay.n : lay.n + nu] = -Bu[self.rows]
        jac[self.n_dyn :] = self._kin(z, par)[0]
        return dyn, kin, jac

    def _rigid_start(self, z0, lb, ub, par, sc, kin_scale):
        """The start of the load continuation: the undeformed aircraft trimmed (elastic coordinates held at zero,
        elastic equations left out, projected Gauss-Newton), so that the continuation only has to bend it (the
        trim's angles do not scale with the load); z0 itself if that does not converge."""
        if self.kind != "flexible":
            return z0
        q = self.model.layout.groups["q"]
        lbr, ubr = lb.copy(), ub.copy()
        lbr[q] = ubr[q] = 0.0
        rows = np.concatenate([~np.isin(self.rows, self.model.layout.groups["qd"]), np.ones(self.kin_n, bool)])
        found = self._chord(np.clip(z0, lbr, ubr), lbr, ubr, par, sc, kin_scale, 1e-9, 30, None, rows, True)
        return z0 if found is None else found[0]

    def _continued_in_load(self, cond, z0, lb, ub, par, sc, kin_scale, tol):
        """Gauss-Newton along a path in load from the undeformed start (models with exact beams): the density,
        gravity, point loads and pull-up rate scaled by lambda = 1/4 ... 1 (every force of steady flight scales with
        lambda, so the deflection grows from near zero), the step halved where Newton fails: (z, jacobian) or None."""
        z0 = self._rigid_start(z0, lb, ub, par, sc, kin_scale)

        def at(lam, z, J):
            p = par.copy()
            p[[0, 2, 3, self.n_p + 2]] *= lam
            found = self._chord(np.clip(z, lb, ub), lb, ub, p, sc, kin_scale, tol, 20, J, project=True)
            if found is None and J is not None:
                found = self._chord(np.clip(z, lb, ub), lb, ub, p, sc, kin_scale, tol, 20, None, project=True)
            return found

        found, self.reached = _continued(at, z0, None)  # reached: the load fraction (what a failure reports)
        return found

    def solve(self, cond: FlightCondition, start: "Trim | None" = None, tol: float = 1e-8) -> Trim:
        """Trim at ``cond``: Gauss-Newton from ``start`` (a converged trim, its velocity scaled to the speed),
        falling back to IPOPT from there; without a start, IPOPT from level flight at the speed. Converged
        means the residual holds and the state is a valid answer (model/validity.py); a trim outside the
        model's range is not converged, ``invalid`` and ``status`` say why. A trim that does not converge
        carries its physical ``cause`` where one is found (``diagnose``)."""
        tr = _validated(self.model, self._solve(cond, start, tol))
        if not tr.converged and not tr.invalid:
            tr = replace(tr, cause=self.diagnose(cond, start, tol, tr))
        return tr

    def diagnose(self, cond: FlightCondition, start: "Trim | None", tol: float,
                 failed: Trim) -> EquilibriumCause | None:
        """Why the trim ``failed`` at ``cond``, in physical terms: a missing trim freedom (no thrust and a fixed
        flight path: the glide at that speed is solved to say what it needs); controls or engines at their
        limits (the trim solved again with the limits relaxed: if that converges, what each needed); else the
        equation that stays unbalanced (the largest scaled residual row at the solver's last iterate). None if
        nothing physical is found (the solver's words are then all there is)."""
        model = self.model
        thrust = "throttle" in model.controls and sum(e.max_thrust for e in model.spec.engines) > 0
        if cond.maneuver != "glide" and not thrust:
            freedom = (f"no thrust and a fixed flight-path angle (gamma_deg = {np.degrees(cond.gamma):.4g}): nothing "
                       "balances the drag along the flight path")
            extra = ()
            if cond.maneuver == "level":
                glide = self.solve(replace(cond, maneuver="glide"), None, tol)
                if glide.converged:
                    extra = (f"the glide at {cond.speed:.6g} m/s has gamma_deg = {glide.unknowns['gamma_deg']:.4g} "
                             f"(L/D {glide.unknowns['lift_to_drag']:.4g})",)
                elif glide.cause is not None:
                    extra = (f"the glide fails too: {glide.cause.text()}",)
                way = 'set `maneuver = "glide"` (the flight-path angle a trim unknown)'
            else:
                way = ('`maneuver = "glide"` trims the straight glide (a turn or a pull-up at a fixed flight path '
                       "needs thrust)")
            return EquilibriumCause("missing_freedom", freedom=freedom, way_out=way, extra=extra)
        lb, ub, _ = self.bounds(cond)
        nu, nx = len(model.controls), model.layout.n
        if np.any(np.isfinite(ub[nx:nx + nu]) & (lb[nx:nx + nu] < ub[nx:nx + nu])):
            relaxed = _validated(model, self._solve(cond, start, tol, relaxed=True))
            if relaxed.converged:
                limits = {name: control_limit(model, name) for name in model.controls if name != "throttle"}
                needs = limit_needs(model, relaxed.u, limits, self.thrust_limits and cond.maneuver != "glide")
                if needs:
                    return EquilibriumCause("limit", limits=needs, way_out=limit_way_out(model, needs))
        if failed.continuation_stopped:
            return None  # its state is where the continuation stopped, not a converged-to iterate
        _, _, par = self.bounds(cond)
        z = np.concatenate([failed.x, failed.u, [failed.unknowns["turn_rate_rad_s"]]])
        dyn, kin = (a.ravel() for a in self._resid(z, par))
        scaled = np.concatenate([dyn / self.scales(cond), kin / self.kinematic_scales(cond)])
        meanings = [row_meaning(model.layout, int(i)) for i in self.rows] + list(KINEMATIC_ROWS)
        return unbalanced(meanings, scaled)

    def _unknowns(self, z: np.ndarray, par: np.ndarray) -> dict:
        """The trim unknowns of ``z`` and its flight path: ``gamma_deg`` (climb +), ``sink_rate_m_s`` (the
        inertial downward speed) and ``lift_to_drag`` (the aerodynamic force in wind axes, L / D: the residual's
        force rows with and without air, rho = 0, differ by the aerodynamic force alone)."""
        model, lay = self.model, self.model.layout
        nu = len(model.controls)
        x, u = z[: lay.n], z[lay.n : lay.n + nu]
        out = _unknowns(model, x, u, z[lay.n + nu])
        if not np.all(np.isfinite(z)):
            return {**out, "gamma_deg": float("nan"), "sink_rate_m_s": float("nan"), "lift_to_drag": float("nan")}
        V = x[lay.groups["V"]]
        speed = float(np.linalg.norm(V))
        sink = float(equilibrium_rates(model, x)[lay.groups["R"]][2])
        still = par.copy()
        still[0] = 0.0
        f_aero = -(self._resid(z, par)[0].ravel() - self._resid(z, still)[0].ravel())[: 3]  # rows V lead self.rows
        xw = V / max(speed, 1e-12)  # drag axis
        zw = np.cross(xw, [0.0, 1.0, 0.0])  # wind z (down, normal to V in the plane of symmetry)
        drag, lift = -float(f_aero @ xw), -float(f_aero @ zw)
        out["gamma_deg"] = float(np.degrees(np.arcsin(np.clip(-sink / speed, -1.0, 1.0)))) if speed > 0 else 0.0
        out["sink_rate_m_s"] = sink
        out["lift_to_drag"] = lift / drag if drag != 0 else float("nan")
        return out

    def _solve(self, cond: FlightCondition, start: "Trim | None", tol: float, relaxed: bool = False,
               continuation: bool = True) -> Trim:
        t0 = time.perf_counter()
        model, lay = self.model, self.model.layout
        lb, ub, par = self.bounds(cond, relaxed)
        p_model = par[: self.n_p]  # the model's whole parameter vector at the condition
        sc = self.scales(cond)
        if start is not None and start.z is not None:
            z0 = start.z.copy()
            iv = lay.groups["V"]
            z0[iv] *= cond.speed / max(np.linalg.norm(z0[iv]), 1e-9)
        else:
            z0 = np.zeros(self.n_z)
            z0[lay.index("u")] = cond.speed
            z0[lay.index("z_D")] = -cond.altitude
            for j, name in enumerate(model.controls):
                if name == "throttle":
                    z0[lay.n + j] = 0.3
        z0 = np.clip(z0, lb, ub)
        kin_scale = self.kinematic_scales(cond)
        n_free = int(np.sum(lb < ub))
        dropped = ~np.isfinite(kin_scale)  # conditions a glide drops (no constraint: infinite bounds)
        lsq = self.n_dyn + self.kin_n - int(dropped.sum()) > n_free  # IPOPT's problem in least-squares form
        self._form = lsq
        found, how = None, ""
        if start is not None:  # continuation: Newton from the neighbouring trim, IPOPT if it fails
            found, how = self._newton(z0, lb, ub, par, sc, kin_scale, tol, J0=start.jacobian), "Newton continuation"
        if found is None and self._chain_rule:  # exact beams: continuation in load, not IPOPT (its derivatives
            found = self._continued_in_load(cond, z0, lb, ub, par, sc, kin_scale, tol)  # are the large graphs)
            how = "Newton continuation in load"
            if found is None:
                x, u = z0[: lay.n], z0[lay.n : lay.n + len(model.controls)]
                return Trim(self.kind, cond, False, self._residual(z0, par, sc, kin_scale),
                            "no convergence of the continuation in load (Newton) beyond load fraction "
                            f"{self.reached:.3g}", x, u, np.zeros(model.n_wind),
                            p_model, self._unknowns(z0, par), _deflections(model, x, u, p_model), 0,
                            time.perf_counter() - t0, None, continuation_stopped=True)
        if found is not None:
            z, J = found
            x, u = z[: lay.n], z[lay.n : lay.n + len(model.controls)]
            res = self._residual(z, par, sc, kin_scale)
            return Trim(self.kind, cond, True, res, how, x, u, np.zeros(model.n_wind),
                        p_model, self._unknowns(z, par), _deflections(model, x, u, p_model), 0,
                        time.perf_counter() - t0, z.copy(), J)
        z, res, status, iterations, solved = self._ipopt(lsq, False, z0, lb, ub, par, sc, kin_scale, tol, dropped)
        ok = res <= tol and bool(np.all(np.isfinite(z)))  # the residual decides, not IPOPT's status
        J = None
        if not ok:  # never "Solve_Succeeded" alone beside a residual that does not hold
            form = "least-squares form" if lsq else "equations"
            status = f"IPOPT ({form}) returned {status} with the equations unbalanced"
        if not ok and lsq and self._may_fall_back(cond, solved, relaxed):  # the fallbacks, the same acceptance test
            z, res, status, more, J = self._fallback(cond, start, tol, relaxed, continuation, z0, lb, ub, par, sc,
                                                     kin_scale, dropped, z, res, status)
            iterations += more
            ok = res <= tol and bool(np.all(np.isfinite(z)))
        x, u = z[: lay.n], z[lay.n : lay.n + len(model.controls)]
        at_bound = [name for j, name in enumerate(model.controls)
                    if lb[lay.n + j] < ub[lay.n + j] and min(u[j] - lb[lay.n + j], ub[lay.n + j] - u[j]) < 1e-9]
        if at_bound and res > tol:
            status += f"; control at its limit: {', '.join(at_bound)}"
        return Trim(self.kind, cond, ok, res, status, x, u, np.zeros(model.n_wind), p_model,
                    self._unknowns(z, par),
                    _deflections(model, x, u, p_model), iterations,
                    time.perf_counter() - t0, z.copy() if ok else None, J if ok else None)

    def _ipopt(self, lsq, limited_memory, z0, lb, ub, par, sc, kin_scale, tol, dropped):
        """IPOPT from ``z0`` (its warm restarts and Gauss-Newton polish): (z, scaled residual, IPOPT's status,
        iterations, whether IPOPT's last solve reported a solved problem: its status one of CONVERGED)."""
        solver = self._solver(lsq, limited_memory)
        n_g = self.n_dyn + self.kin_n
        g_lim = np.zeros(n_g)
        g_lim[self.n_dyn:][dropped] = np.inf
        if lsq:
            big = np.full(self.n_dyn, np.inf)
            z0, lb, ub = np.concatenate([z0, np.zeros(self.n_dyn)]), np.concatenate([lb, -big]), np.concatenate([ub, big])
        iterations, polished = 0, False
        for _ in range(3):  # a warm restart polishes what the quasi-Newton iteration left at 'acceptable'
            sol = solver(x0=z0, lbx=lb, ubx=ub, lbg=-g_lim, ubg=g_lim, p=np.concatenate([par, sc]))
            stats = solver.stats()
            iterations += int(stats.get("iter_count", 0))
            z_all = np.array(sol["x"]).ravel()
            z = z_all[: self.n_z]
            res = self._residual(z, par, sc, kin_scale)
            if res <= tol or not np.all(np.isfinite(z_all)):
                break
            if stats.get("return_status") == "Maximum_Iterations_Exceeded":
                # out of iterations, not stalled at 'acceptable': near a solution the dual infeasibility of the
                # equations form's regularization can keep its quasi-Newton iteration going for all of max_iter
                # twice more (so did the least-squares form's before its Gauss-Newton Hessian: the flying wing's
                # first trims, 600 iterations); Gauss-Newton from here (quadratic near the solution) first, the
                # restarts only if it fails
                found = self._newton(np.clip(z, lb[: self.n_z], ub[: self.n_z]), lb[: self.n_z], ub[: self.n_z],
                                     par, sc, kin_scale, tol, max_iter=20)
                if found is not None:
                    z, res, polished = found[0], self._residual(found[0], par, sc, kin_scale), True
                    break
            z0 = z_all
        lb, ub = lb[: self.n_z], ub[: self.n_z]
        solved = stats.get("return_status") in self.CONVERGED  # IPOPT's own verdict, before any polish
        if polished:
            stats = dict(stats, return_status=str(stats.get("return_status", "")) + " + Gauss-Newton polish")
        elif res > tol and np.all(np.isfinite(z)):
            # IPOPT stalled short of the tolerance ('acceptable', restarts spent): Gauss-Newton from there
            # converges quadratically where it is near a solution
            found = self._newton(np.clip(z, lb, ub), lb, ub, par, sc, kin_scale, tol, max_iter=20)
            if found is not None:
                zp = found[0]
                z, res = zp, self._residual(zp, par, sc, kin_scale)
                stats = dict(stats, return_status=str(stats.get("return_status", "")) + " + Gauss-Newton polish")
        return z, res, str(stats.get("return_status", "")), iterations, solved

    SPEED_FACTORS = (1.5, 2.0)  # the speeds (x the condition's) whose trims a continuation in speed starts from
    CONVERGED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")  # IPOPT's statuses of a solved problem

    def _may_fall_back(self, cond: FlightCondition, ipopt_solved: bool, relaxed: bool) -> bool:
        """Whether a failed least-squares trim tries the fallbacks (_fallback): only where IPOPT itself failed (a
        solved least-squares problem with the equations unbalanced is a local minimum of |e|: no trim there, as at
        a control's limit), where a trim can exist (level, turning or pulling-up flight needs thrust: diagnose's
        missing freedom), and not for the diagnosis's solve with the limits relaxed (as before the fallbacks)."""
        thrust = "throttle" in self.model.controls and sum(e.max_thrust for e in self.model.spec.engines) > 0
        return not relaxed and not ipopt_solved and (thrust or cond.maneuver == "glide")

    def _fallback(self, cond, start, tol, relaxed, continuation, z0, lb, ub, par, sc, kin_scale, dropped,
                  z, res, status):
        """Where IPOPT's least-squares form with its Gauss-Newton Hessian fails (its steps follow the
        jacobian's weak directions far off: the Peters-inflow flying wing read from the apex, sideslip
        15-18 deg and residuals 1e5-1e9 at 20-60 m/s, where a trim exists), in order: (1) the same problem
        with IPOPT's limited-memory Hessian from the same start; (2) Newton continuation in speed (steps halved
        where Newton fails, as _continued_in_load) from ``start`` (a converged neighbouring trim) or else from
        a trim of this condition at SPEED_FACTORS x its speed (cold, by either Hessian, no nested
        continuation). Each result passes the same test (scaled residual <= tol). Returns (z, residual,
        status, iterations, jacobian or None): the trim found, or the attempts' best iterate with a status
        saying what was tried."""
        gn = f"with the Gauss-Newton Hessian {status.removeprefix('IPOPT (least-squares form) ')} (residual {res:.2g})"
        best = (z, res, "the Gauss-Newton Hessian's")
        z2, res2, status2, iterations, _ = self._ipopt(True, True, z0, lb, ub, par, sc, kin_scale, tol, dropped)
        if res2 <= tol and np.all(np.isfinite(z2)):
            return z2, res2, f"{status2} (limited-memory Hessian; {gn})", iterations, None
        tried = [gn, f"with the limited-memory Hessian returned {status2} (residual {res2:.2g})"]
        if np.isfinite(res2) and not res2 >= res:
            best = (z2, res2, "the limited-memory Hessian's")
        if continuation:
            near = [start] if start is not None and start.z is not None and start.speed != cond.speed else []
            for base in near + list(self.SPEED_FACTORS):
                if not isinstance(base, Trim):  # a factor: this condition's trim at that multiple of its speed
                    factor = base
                    base = _validated(self.model, self._solve(replace(cond, speed=cond.speed * factor), None, tol,
                                                              relaxed, continuation=False))
                    iterations += base.iterations
                    if not base.converged:
                        tried.append(f"no trim at {base.speed:.4g} m/s to continue from (residual {base.residual:.2g})")
                        continue
                found = self._continued_in_speed(base, cond, tol, relaxed)
                if found is not None:
                    zc, Jc = found
                    return (zc, self._residual(zc, par, sc, kin_scale), f"Newton continuation in speed from "
                            f"{base.speed:.4g} m/s (IPOPT's least-squares form at {cond.speed:.4g} m/s: "
                            f"{'; '.join(tried)})", iterations, Jc)
                tried.append(f"Newton continuation in speed from the trim at {base.speed:.4g} m/s stopped at "
                             f"{self.reached_speed:.4g} m/s")
        z, res, which = best
        return (z, res, f"IPOPT (least-squares form) {'; '.join(tried)}; the state given is {which} last iterate",
                iterations, None)

    def _continued_in_speed(self, base: Trim, cond: FlightCondition, tol: float, relaxed: bool):
        """Gauss-Newton along the speeds from the converged trim ``base`` to ``cond``'s (every other quantity of
        ``cond`` held), from a quarter of the way on, the step halved where Newton fails down to 1/64 and
        doubled (to half the way) after a success: (z, jacobian) or None; ``reached_speed`` the last speed
        trimmed."""
        iv = self.model.layout.groups["V"]

        def speed(frac):
            return cond.speed if frac == 1.0 else base.speed + frac * (cond.speed - base.speed)

        def at(frac, z, J):
            c = replace(cond, speed=speed(frac)) if frac < 1.0 else cond
            lb, ub, par = self.bounds(c, relaxed)
            z0 = z.copy()
            z0[iv] *= c.speed / max(np.linalg.norm(z0[iv]), 1e-9)
            return self._newton(np.clip(z0, lb, ub), lb, ub, par, self.scales(c), self.kinematic_scales(c), tol, J0=J)

        found, frac = _continued(at, base.z, base.jacobian)
        self.reached_speed = speed(frac) if frac > 0.0 else base.speed
        return found


class _LeastSquares:
    """``_LeastSquares(A)(b)``: the x of least |A x - b| (the solution where A is square), A factored once for
    every right-hand side (_exact_chord's steps on one chord matrix): LU where square, else QR with column
    pivoting (Golub & Van Loan 2013, sec. 5.4.2: the rank-revealing factorization LAPACK's gelsy starts from);
    where A is singular or of numerically deficient rank (a pivot below n eps of the largest), gelsy on each
    right-hand side."""

    def __init__(self, A: np.ndarray):
        m, n = A.shape
        self.A, self._lu, self._qr = A, None, None
        if m == n and n:
            with warnings.catch_warnings():  # an exactly singular A warns: the gelsy steps below take it
                warnings.simplefilter("ignore", sla.LinAlgWarning)
                lu, piv = sla.lu_factor(A, check_finite=False)
            d = np.abs(np.diagonal(lu))
            if d.min() > n * np.finfo(float).eps * d.max():
                self._lu = (lu, piv)
        elif m > n and n:
            Q, R, P = sla.qr(A, mode="economic", pivoting=True, check_finite=False)
            d = np.abs(np.diagonal(R))
            if d[-1] > n * np.finfo(float).eps * d[0]:
                self._qr = (Q, R, P)

    def __call__(self, b: np.ndarray) -> np.ndarray:
        if self._lu is not None:
            return sla.lu_solve(self._lu, b, check_finite=False)
        if self._qr is not None:
            Q, R, P = self._qr
            x = np.empty(R.shape[1])
            x[P] = sla.solve_triangular(R, Q.T @ b, check_finite=False)
            return x
        return sla.lstsq(self.A, b, lapack_driver="gelsy")[0]


def _continued(at, z, J):
    """The continuation both trims' paths take (in load, in speed): ``at(fraction, z, J)`` solves at a fraction of
    the way from the start ``z`` (its jacobian ``J`` or None), (z, J) or None; steps from a quarter of the way,
    halved where it fails down to 1/64, doubled (to half the way) after a success. Returns ((z, J) or None, the
    fraction reached)."""
    frac, step = 0.0, 0.25
    while frac < 1.0:
        nxt = min(1.0, frac + step)
        found = at(nxt, z, J)
        if found is None:
            step /= 2
            if step < 1.0 / 64:
                return None, frac
            continue
        (z, J), frac, step = found, nxt, min(2 * step, 0.5)
    return (z, J), frac


def _validated(model: Model, tr: Trim) -> Trim:
    """``tr``, not converged if its state is outside the model's range (model/validity.py)."""
    if tr.converged:
        invalid = state_problem(model, tr.x)
        if invalid:
            return replace(tr, converged=False, status=f"the trim is outside the model's range: {invalid}",
                           z=None, jacobian=None, invalid=invalid)
    return tr


def control_limit(model: Model, name: str) -> float:
    """Largest input magnitude that keeps every surface driven by ``name`` within its deflection limit."""
    lims = [cs.max_deflection / abs(cs.gain) for c in model.spec.components for cs in c.controls if cs.input == name]
    return min(lims) if lims else np.inf


def _unknowns(model: Model, x: np.ndarray, u: np.ndarray, omega_turn: float) -> dict:
    lay = model.layout
    V = x[lay.groups["V"]]
    speed = float(np.linalg.norm(V))
    out = {
        "alpha_deg": float(np.degrees(np.arctan2(V[2], V[0]))),
        "beta_deg": float(np.degrees(np.arcsin(V[1] / speed))) if speed > 0 else 0.0,
        "phi_deg": float(np.degrees(x[lay.index("phi")])),
        "theta_deg": float(np.degrees(x[lay.index("theta")])),
        "p_rad_s": float(x[lay.index("p")]), "q_rad_s": float(x[lay.index("q")]), "r_rad_s": float(x[lay.index("r")]),
        "turn_rate_rad_s": float(omega_turn),
    }
    for j, name in enumerate(model.controls):
        out["throttle" if name == "throttle" else f"{name}_deg"] = float(u[j] if name == "throttle" else np.degrees(u[j]))
    thrust = sum(e.max_thrust for e in model.spec.engines) * (u[model.controls.index("throttle")] if model.spec.engines else 0.0)
    out["thrust_N"] = float(thrust)
    return out


def _deflections(model: Model, x: np.ndarray, u: np.ndarray, p: np.ndarray) -> dict:
    """Static tip deflection and twist, and root loads, of every component at a steady state."""
    y = model.functions.dense("outputs_as_built")(equilibrium_rates(model, x), x, u, np.zeros(model.n_wind),
                                                  p)[0].ravel()
    out = {}
    units = {"tip_deflection": ("tip_deflection_m", 1.0), "tip_twist": ("tip_twist_deg", np.degrees(1.0)),
             "root_shear": ("root_shear_N", 1.0), "root_bending": ("root_bending_Nm", 1.0),
             "root_torsion": ("root_torsion_Nm", 1.0)}
    for i, o in enumerate(model.outputs):
        if o.component is not None:
            label, scale = units[o.quantity]
            out.setdefault(o.component, {})[label] = float(y[i] * scale)
    return out


def condition_key(cond: FlightCondition) -> tuple:
    """What a continuation may change between two trims: only the speed (and fc) differ within a key."""
    return (cond.maneuver, cond.rho, cond.g, cond.altitude, cond.gamma, cond.bank, cond.turn_rate, cond.load_factor,
            cond.load_scale)


class TrimContinuation:
    """The trims of one sweep: each starts from the converged trim of the same condition nearest in speed
    (explicit continuation; a new continuation starts from scratch)."""

    def __init__(self, solver: TrimSolver):
        self.solver = solver
        self._done: dict[tuple, list[Trim]] = {}

    def __call__(self, cond: FlightCondition) -> Trim:
        near = self._done.get(condition_key(cond), [])
        start = min(near, key=lambda t: abs(t.speed - cond.speed)) if near else None
        tr = self.solver.solve(cond, start)
        if tr.converged and tr.z is not None:
            near.append(tr)
            del near[:-64]
            self._done[condition_key(cond)] = near
        return tr


def trim(model: Model, cond: FlightCondition, kind: str = "flexible", start: Trim | None = None,
         thrust_limits: bool = True) -> Trim:
    """Trim ``model`` at ``cond`` with a new solver (a run context keeps solvers: RunContext.trim_solver)."""
    return TrimSolver(model, kind, thrust_limits).solve(cond, start)
