"""Time marching of the nonlinear unified model from a trim: exponential time differencing about the trim
(ETD2RK, the default) or CVODES (inputs and the frozen gust field inside the ODE, so the integrator never
restarts for them).

E(x) xdot = f(x, u(t), w(x)), written explicitly block by block: the kinematic and lag rows of E are
identities, so only the dynamic rows (body velocities and elastic velocities) need a linear solve. The wind of
each strip is the disturbance field at the strip's own inertial position, R + C_bi^T r_j(q): gust penetration
by construction. The evaluators (and compiled libraries) come from a SimulationFunctions that the run context
keeps per model, so a gust family builds them once.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np
from scipy.linalg.lapack import dgesv, dgetrs

from ..aero.gusts import OneMinusCosine, wind_array, wind_at
from ..errors import AnalysisError, NotConverged, SingularMatrix
from ..linear.model import LinearModel
from ..model.build import Model
from ..model.functions import dynamic_rows, explicit_rates
from ..model.kinematics import c_bi
from ..model.validity import StateScreen
from .functions import SimulationFunctions, fingerprint
from .history import History, Limits, clip_to_load_factor, deflection_bounds, first_bad
from .inputs import InputSet
from .linear_run import strip_wind_along_trim


def wind_expression(model: Model, x, disturbances):
    """Inertial wind at every strip (3 per strip, north-east-down) as an expression of the state."""
    s = model.functions.symbols()
    lay = model.layout
    R = x[lay.groups["R"]]
    C = c_bi(x[lay.groups["Theta"]])
    r_body = ca.substitute(s.wind_points, s.x, x)
    out = []
    for j in range(model.n_wind_points):
        X = R + ca.mtimes(C.T, r_body[:, j])
        out += list(wind_at(disturbances, X[0], X[1], X[2]))
    return ca.vertcat(*out) if out else ca.SX(0, 1)


@dataclass(frozen=True)
class SymbolicOde:
    """The ODE of a run with its inputs and wind field substituted: time t, state x (MX),
    xdot(t, x), and the function (t, x) -> (outputs, controls, wind at O)."""

    t: object
    x: object
    xdot: object
    out: ca.Function


def _ode_with_jacobian(t, x, expl, dyn, Edd, rhs) -> ca.Function:
    """xdot(t, x) = e + S E_dd^-1 b for CVODES: the explicit rows e(t, x) (kinematic, lag), the dynamic rows
    solved numerically (E_dd(t, x) nu' = b(t, x), LU), S placing them. Its Jacobian (CVODES' Newton matrix) is
    assembled from the pieces, differentiating E_dd nu' - b with nu' held at the rates' value:

        dxdot/dz = de/dz + S E_dd^-1 (db/dz - d(E_dd nu')/dz|_nu'),  z = x or t,

    (differentiating E_dd nu' = b), given to CasADi as the function's custom Jacobian; CasADi's own Jacobian of
    the solved rates (a symbolic solve, or the solve node's derivative through every direction of E_dd) costs
    several times more to build and to evaluate."""
    n, nd = x.numel(), dyn.size
    y = ca.SX.sym("nu_dot", nd)
    g = rhs - ca.mtimes(Edd, y) if nd else ca.SX(0, 1)
    pieces = ca.Function("pieces", [t, x], [expl, Edd, rhs])
    dpieces = ca.Function("dpieces", [t, x, y], [ca.jacobian(expl, x), ca.jacobian(g, x),
                                                 ca.jacobian(expl, t), ca.jacobian(g, t)])
    S = ca.DM(ca.Sparsity.triplet(n, nd, [int(i) for i in dyn], list(range(nd))), 1.0)  # places the dynamic rows
    tm, xm, xdot = ca.MX.sym("t"), ca.MX.sym("x", n), ca.MX.sym("xdot", n)
    e, A, b = pieces(tm, xm)
    de_x, g_x, de_t, g_t = dpieces(tm, xm, xdot[dyn.tolist()] if nd else ca.MX(0, 1))
    if nd:
        rates = e + ca.mtimes(S, ca.solve(A, b, "lapacklu"))
        jx = de_x + ca.mtimes(S, ca.solve(A, g_x, "lapacklu"))
        jt = de_t + ca.mtimes(S, ca.solve(A, g_t, "lapacklu"))
    else:
        rates, jx, jt = e, de_x, de_t
    jac = ca.Function("jac_rates", [tm, xm, xdot], [jt, jx], ["t", "x", "out_xdot"], ["jac_xdot_t", "jac_xdot_x"])
    # forward and reverse modes off: CasADi then differentiates the rates through the custom Jacobian only
    return ca.Function("rates", [tm, xm], [rates], ["t", "x"], ["xdot"],
                       {"custom_jacobian": jac, "jac_penalty": 0, "enable_forward": False, "enable_reverse": False,
                        "enable_fd": False})


class NonlinearSimulator:
    """The ODE of a model at fixed parameters p with a disturbance field and control histories.

    Two evaluations of the same equations: for CVODES, the inputs and the wind field substituted into one
    symbolic right-hand side (built on first use: seconds for a large model); for the ETD march, the model's
    parametric right-hand side and outputs (x, u, w, p), shared by every run of the model, with u(t) and the
    strip winds evaluated in numpy, in CasADi's virtual machine or as machine code from a cached library
    (flexsim.model.compiled; ``compiled``: True compiles now, False never, "auto" uses the library if it is
    cached and otherwise compiles it in the background while this run uses the virtual machine)."""

    def __init__(self, model: Model, p, u_trim, disturbances=(), inputs: InputSet = InputSet(),
                 rtol: float = 1e-8, atol: float = 1e-9, free: np.ndarray | None = None, compiled: bool | str = "auto",
                 functions: SimulationFunctions | None = None):
        self.model = model
        self.p = model.parameters(p)
        self.u_trim, self.inputs, self.disturbances = np.asarray(u_trim, float), inputs, tuple(disturbances)
        self.free = free
        self.rtol, self.atol = rtol, atol
        self.compiled = compiled
        self.functions = functions if functions is not None else SimulationFunctions(model)
        self._n_strips = model.n_wind_points
        self._gusts_only = all(isinstance(d, OneMinusCosine) for d in self.disturbances)
        self._integrators: dict = {}
        self._parametric_rhs: ParametricRhs | None = None
        self._positions = None  # the strip positions' evaluator of the run (strip_winds)

    @property
    def symbolic_ode(self) -> "SymbolicOde":
        """The run's ODE (t, x, xdot(t, x), outputs) as CVODES integrates it (built on first use)."""
        return self._symbolic

    @cached_property
    def _symbolic(self) -> "SymbolicOde":
        """The inputs and the wind field substituted into the model: t, x, xdot(t, x), u(t), the outputs."""
        model = self.model
        s = model.functions.symbols()
        t = ca.SX.sym("t")
        x = s.x
        u_expr = ca.DM(self.u_trim) + ca.vertcat(*self.inputs.delta(model.controls, t)) if model.controls \
            else ca.SX(0, 1)
        w_expr = wind_expression(model, x, self.disturbances)
        subs_in, subs_out = [s.u, s.w, s.p], [u_expr, w_expr, ca.DM(self.p)]
        r = ca.substitute([s.residual], subs_in, subs_out)[0]
        R = x[model.layout.groups["R"]]
        wind_O = ca.vertcat(*wind_at(self.disturbances, R[0], R[1], R[2])) if self.disturbances else ca.DM.zeros(3)
        y_of = s.closed(s.outputs_open)
        y_of = ca.substitute([y_of], subs_in, subs_out)[0]
        expl, dyn, Edd, rhs = explicit_rates(model.layout, r, s.xdot, self.free, pieces=True)
        ode = _ode_with_jacobian(t, x, expl, dyn, Edd, rhs)
        tm, xm = ca.MX.sym("t"), ca.MX.sym("x", x.numel())
        xdot_m = ode(tm, xm)
        yfun = ca.Function("y_of", [t, x, s.xdot], [y_of, u_expr, wind_O])
        return SymbolicOde(tm, xm, xdot_m, ca.Function("out", [tm, xm], yfun(tm, xm, xdot_m)))

    def parametric_rhs(self) -> "ParametricRhs":
        """F(t, x) of the ETD march (built on first use, compiled if asked; see ParametricRhs)."""
        if self._parametric_rhs is None:
            self._parametric_rhs = ParametricRhs(self, compile=self.compiled)
        return self._parametric_rhs

    @property
    def rhs_kind(self) -> str:
        """How the right-hand side runs: 'virtual machine', 'compiled', or why compiling failed."""
        return self._parametric_rhs.kind if self._parametric_rhs is not None else "virtual machine"

    def controls_at(self, t: np.ndarray) -> np.ndarray:
        """u(t) at the times t: (n_t, n_controls)."""
        t = np.atleast_1d(np.asarray(t, float))
        return self.u_trim[None, :] + self.inputs.delta_array(self.model.controls, t).T

    def strip_winds(self, X: np.ndarray) -> np.ndarray:
        """Inertial wind at every strip (strip-major, 3 per strip) for the states X (n_t, n_x): the
        disturbance field at R + C_bi^T r_j(q), as wind_expression (n_t, 3 n_strips)."""
        model = self.model
        n_s = self._n_strips
        if not (self.disturbances and n_s):
            return np.zeros((X.shape[0], 3 * n_s))
        if X.shape[0] == 1:  # the march's right-hand side: one state, through the cached evaluator
            if self._positions is None:  # compiled as the march is; fetched once per run (run_etd)
                self._positions = self.functions.wind_positions(self.compiled)
            P = self._positions(X[0])[0]  # (3, n_s)
            if self._gusts_only:  # 1-cos gusts: nothing to evaluate until a strip is inside one
                north = P[0]
                lo, hi = north.min(), north.max()
                if all(hi < g.x_start or lo > g.x_start + 2 * g.gradient for g in self.disturbances):
                    return np.zeros((1, 3 * n_s))
            return wind_array(self.disturbances, P[0], P[1], P[2]).reshape(1, 3 * n_s)
        f = model.functions.wind_positions()
        P = np.asarray(f.map(X.shape[0])(X.T)).reshape(3, n_s, X.shape[0], order="F")
        return wind_array(self.disturbances, P[0].T, P[1].T, P[2].T).reshape(X.shape[0], 3 * n_s)

    def integrator(self, dt: float, n: int):
        key = (dt, n)
        if key not in self._integrators:
            sym = self._symbolic
            t0 = type(sym.t).sym("t0")
            tau = sym.t
            ode = ca.substitute(sym.xdot, tau, tau + t0)
            # steps no longer than the output interval: a smooth start must not let the integrator step over a
            # gust or an input that comes later
            opts = {"reltol": self.rtol, "abstol": self.atol, "max_num_steps": 100000, "max_step_size": dt}
            self._integrators[key] = ca.integrator("march", "cvodes", {"x": sym.x, "t": tau, "p": t0, "ode": ode},
                                                   0.0, list(dt * np.arange(1, n + 1)), opts)
        return self._integrators[key]

    def run_etd(self, x0, A, t_end: float, dt: float, step: float = 0.01, limits: Limits = Limits(),
                lin: LinearModel | None = None, exact_outputs: bool = False) -> History:
        """March by exponential time differencing (ExponentialMarcher) with internal step ``step`` (a multiple of
        dt); A: the jacobian of the ODE at x0 (the trim's E^-1 J, zero rows and columns for held states);
        lin: the linear model of the trim at x0, for the outputs' linear part (without it, or with
        ``exact_outputs``, the nonlinear output function is evaluated at every sample)."""
        t_start = time.perf_counter()
        self._positions = None  # asked again: a background compile may have written the library since
        m = ExponentialMarcher(self, x0, A, dt, min(step, t_end), lin)
        t, X, F, complete, message, t_int = m.run(t_end, limits)
        Y, U, W = m.outputs(t, X, F, exact_outputs)
        model = self.model
        h = History("nonlinear", t, X, Y, U, W, model.layout.names, model.output_names, model.controls,
                    complete, message, time.perf_counter() - t_start, t_int,
                    {"scheme": "etd2", "step": m.h, "rhs": getattr(m._rhs, "kind", self.rhs_kind),
                     "outputs": "exact" if exact_outputs or lin is None else "linear + interpolated remainder"})
        return clip_to_load_factor(h, limits)

    def run(self, x0, t_end: float, dt: float, limits: Limits = Limits(), chunk: int = 200) -> History:
        """March from x0 over [0, t_end] with outputs every dt by CVODES (adaptive BDF, steps no longer than dt);
        stops early (incomplete) on a failure."""
        t_start = time.perf_counter()
        model = self.model
        n_out = int(round(t_end / dt))
        chunk = min(chunk, n_out) if n_out else 1
        rotations = StateScreen.of(model)
        F = self.integrator(dt, chunk)
        xs = [np.asarray(x0, float)]
        complete, message = True, ""
        t_int = 0.0
        k = 0
        while k < n_out:
            m = min(chunk, n_out - k)
            Fm = F if m == chunk else self.integrator(dt, m)
            t0 = time.perf_counter()
            try:
                res = Fm(x0=xs[-1], p=k * dt)
            except RuntimeError as e:
                complete, message = False, f"integrator failure after {k * dt:.6g} s: {str(e).splitlines()[0]}"
                break
            t_int += time.perf_counter() - t0
            X = np.array(res["xf"]).T
            bad = first_bad(model, X, limits, rotations)
            if bad is not None:
                i, why = bad
                xs.extend(X[:i])
                complete, message = False, f"run stopped at t = {(k + i + 1) * dt:.6g} s: {why}"
                break
            xs.extend(X)
            k += m
        X = np.array(xs)
        t = dt * np.arange(X.shape[0])
        Y, U, Wd = _outputs(self._symbolic.out, t, X)
        h = History("nonlinear", t, X, Y, U, Wd, model.layout.names, model.output_names, model.controls,
                    complete, message, time.perf_counter() - t_start, t_int)
        return clip_to_load_factor(h, limits)


class ExponentialMarcher:
    """Second-order exponential time differencing (ETD2RK, Cox & Matthews, J. Comput. Phys. 176, 2002) of the
    nonlinear model about its trim: with y = x - x0 and A the exact jacobian at the trim, y' = A y + N(y, t) with
    N = F(x0 + y, t) - A y. The linear part is integrated exactly (e^{hA}, phi1, phi2 from one block matrix
    exponential), so the stiff, lightly damped elastic and lag dynamics put no limit on the step; the step only
    has to resolve the nonlinear remainder and the inputs (gusts, controls). Outputs at every output sample
    between steps come from the scheme's own interpolant: y(tau) = e^{tau A} y_n + tau phi1(tau A) N_n +
    (tau^2/h) phi2(tau A)(N_a - N_n), ydot(tau) = A y(tau) + N_n + (tau/h)(N_a - N_n), sampled by the exact
    first-order hold at dt (EtdCoefficients): one matrix product per sample for all steps at once.

    Output quantities (loads, angles) the same way, exact linear part plus a smooth nonlinear remainder: with
    the trim's output jacobians, y = y_lin + r, y_lin = y0 + C_x dx + C_xd dxd + C_u du + C_w dw (dw: strip
    winds along the trim path, as the linear model), evaluated at every sample (matrix products), and
    r = y - y_lin evaluated exactly at every step end and interpolated between them (cubic spline, split at
    the inputs' jumps, where both sides are evaluated exactly). ``outputs="exact"`` evaluates the full
    nonlinear output function at every sample instead (about 10 times the cost of the march itself)."""

    def __init__(self, sim: "NonlinearSimulator", x0: np.ndarray, A: np.ndarray, dt: float, step: float,
                 lin: LinearModel | None = None):
        self.sim, self.x0, self.A, self.lin = sim, np.asarray(x0, float), A, lin
        self.K = max(1, int(round(step / dt)))
        self.dt, self.h = dt, self.K * dt
        self.c = sim.functions.etd_coefficients(A, dt, self.K)
        # exact beams: the mass matrix iteration about the trim's (ResidualRhs), not E(x) built every call
        self._rhs = ResidualRhs(sim, self.x0, A, lin, ResidualRhs.tolerance(self.h)) if sim.model.structure.nonlinear else sim.parametric_rhs()
        self._end_winds: list[np.ndarray] = []  # the strip winds at the step ends of the last run

    def run(self, t_end: float, limits: Limits) -> tuple[np.ndarray, np.ndarray, "_Forcing", bool, str, float]:
        """(t, X, F, complete, message, integrate seconds) at the output samples, F the interpolant's forcing
        N_n + (tau/h)(N_a - N_n) (xdot = A (x - x0) + F) as a _Forcing. The march keeps the step ends; the
        samples between them come from the first-order hold at dt, marched for all steps at once."""
        model = self.sim.model
        c = self.c
        n_out = int(round(t_end / self.dt))
        n_steps = int(np.ceil(n_out / self.K))
        n = self.A.shape[0]
        K = self.K
        screen = _Screen(model, limits)
        y = np.zeros(n)
        f0 = self._rhs(0.0, self.x0)
        F_n = f0
        self._end_winds = [self._rhs.w]  # the strip winds at each step end (the outputs' exact evaluations there)
        # the march in F = A y + N (c.P1 A = c.E - I): a = y + P1 F_n, y_next = a + P2 F_a - (P2 E) F_n, three
        # products per step; N_n = F_n - A y_n and N_a - N_n = F_a - E F_n follow for all steps at once below
        Ystart = np.zeros((n_steps + 1, n))  # y at each step start (and the last end)
        Fn, Fa = np.zeros((n_steps, n)), np.zeros((n_steps, n))
        complete, message = True, ""
        t0 = time.perf_counter()
        done = n_steps
        for i in range(n_steps):
            tn = i * self.h
            a = y + c.P1 @ F_n
            try:
                F_a = self._rhs(tn + self.h, self.x0 + a)
            except (np.linalg.LinAlgError, AnalysisError) as e:  # a singular mass matrix, the mass-matrix iteration diverging
                done, complete, message = i, False, f"run stopped at t = {tn:.6g} s: {e}"
                break
            Fn[i], Fa[i] = F_n, F_a
            y = a + c.P2 @ F_a - c.P2E @ F_n
            Ystart[i + 1] = y
            x_new = self.x0 + y
            # cheap screen every step (finite, deflection bound); the reason is worked out only when it trips
            if not screen.ok(x_new):
                bad = first_bad(model, x_new[None, :], limits, screen.rotations)
                done = i + 1
                complete, message = False, f"run stopped at t = {tn + self.h:.6g} s: {bad[1] if bad else 'limit'}"
                break
            try:
                F_n = self._rhs(tn + self.h, x_new)
            except (np.linalg.LinAlgError, AnalysisError) as e:
                done, complete, message = i + 1, False, f"run stopped at t = {tn + self.h:.6g} s: {e}"
                break
            self._end_winds.append(self._rhs.w)
        t_int = time.perf_counter() - t0
        Nn = Fn[:done] - Ystart[:done] @ self.A.T
        dN = Fa[:done] - Fn[:done] @ c.E.T
        X = np.empty((1 + done * K, n))
        X[0] = self.x0
        X3 = X[1:].reshape(done, K, n)
        # y_{j+1} = Phi y_j + I1 N_n + (Gb/K) dN + j (I1/K) dN for every step at once (EtdCoefficients)
        alpha = Nn @ c.I1.T + dN @ (c.Gb.T / K)
        beta = dN @ (c.I1.T / K) if K > 2 else None  # first added at j = 1: none for K <= 2 samples per step
        PhiT = c.Phi.T
        cur, nxt = Ystart[:done].copy(), np.empty((done, n))
        for j in range(K - 1):
            np.matmul(cur, PhiT, out=nxt)
            if j:
                alpha += beta  # now alpha + j beta
            nxt += alpha
            X3[:, j] = nxt
            cur, nxt = nxt, cur
        X3[:, K - 1] = Ystart[1:done + 1]  # the step ends the march continued from
        X[1:] += self.x0
        X = X[: n_out + 1]
        if not complete:
            bad = first_bad(model, X, limits, screen.rotations)
            X = X[: bad[0] if bad is not None else X.shape[0]]
        return self.dt * np.arange(X.shape[0]), X, _Forcing(f0, Nn, dN, K, X.shape[0]), complete, message, t_int

    def rates(self, X: np.ndarray, F: np.ndarray) -> np.ndarray:
        """xdot at samples: A (x - x0) + F."""
        return (X - self.x0) @ self.A.T + F

    def _exact(self, t: np.ndarray, X: np.ndarray, Xd: np.ndarray, samples: np.ndarray | None = None) -> np.ndarray:
        """The nonlinear output function at the samples (one buffer evaluation each: cheaper than a mapped
        function for the few hundred step ends). ``samples``: the sample indices of the rows; at a step end
        (sample i K) the state is x0 + y_i, the state the march's right-hand side was called at (the same sum),
        so its strip winds are the march's (_end_winds), not evaluated again."""
        sim = self.sim
        # outputs compiled as the right-hand side is asked to be (not again where compiling it failed)
        mode = sim.compiled if sim.compiled == "auto" or self._rhs.compiled else False
        f = sim.functions.outputs(mode).buffer
        Y = np.empty((t.size, f.shapes[0][0]))
        U = sim.controls_at(t)
        ends = self._end_winds
        for k in range(t.size):
            i, at_end = divmod(int(samples[k]), self.K) if samples is not None else (0, 1)
            w = ends[i] if at_end == 0 and i < len(ends) else sim.strip_winds(X[k:k + 1])[0]
            Y[k] = f(X[k], Xd[k], U[k], w, sim.p)[0][:, 0]
        return Y

    def _nodes(self, n: int) -> list[np.ndarray]:
        """Sample indices of the exact evaluations, one array per segment between input jumps: every step
        end, and the samples on both sides of each jump."""
        cuts = sorted({int(np.ceil(b / self.dt - 1e-9)) for b in self.sim.inputs.breakpoints()} - {0})
        cuts = [c for c in cuts if 0 < c < n]
        edges = [0] + cuts + [n]
        steps = np.arange(0, n, self.K)
        segs = []
        for a, b in zip(edges[:-1], edges[1:]):
            segs.append(np.unique(np.concatenate([[a, b - 1], steps[(steps >= a) & (steps < b)]])))
        return segs

    def outputs(self, t: np.ndarray, X: np.ndarray, F: "_Forcing", exact: bool = False):
        """Outputs (loads, angles, load factor) at every sample: exact at the step ends (and at input jumps),
        exact linear part plus the interpolated nonlinear remainder in between (class docstring); or the full
        nonlinear output function at every sample (``exact``)."""
        from scipy.interpolate import CubicSpline

        sim = self.sim
        model = sim.model
        U = np.asarray(sim.u_trim, float)[None, :] + sim.inputs.delta_array(model.controls, t).T
        if exact or self.lin is None or t.size < 3:
            Y = self._exact(t, X, self.rates(X, F.at(np.arange(t.size))), np.arange(t.size))
        else:
            lin = self.lin
            pt = lin.point
            n = X.shape[1]
            # y0 + C_x dx + C_xd dxd with dxd = A (x - x0) + F - xdot0: two products, no rates at every sample
            Cx, Cxd = np.zeros((lin.C_x.shape[0], n)), np.zeros((lin.C_x.shape[0], n))
            Cx[:, lin.states], Cxd[:, lin.states] = lin.C_x, lin.C_xd
            Cx += Cxd @ self.A
            Y = X @ Cx.T + F.project(Cxd) + (U - pt.u) @ lin.D_u.T
            Y += pt.y - pt.x @ Cx.T + (pt.x - self.x0) @ (Cxd @ self.A).T - pt.xdot @ Cxd.T
            if sim.disturbances:
                dw = strip_wind_along_trim(model, pt, sim.disturbances)(t) - pt.w[None, :]
                nz = dw != 0.0
                rows, cols = np.flatnonzero(nz.any(axis=1)), np.flatnonzero(nz.any(axis=0))
                Y[rows] += dw[np.ix_(rows, cols)] @ lin.D_w[:, cols].T
            for nodes in self._nodes(t.size):
                r = self._exact(t[nodes], X[nodes], self.rates(X[nodes], F.at(nodes)), nodes) - Y[nodes]
                span = slice(nodes[0], nodes[-1] + 1)
                Y[span] += CubicSpline(t[nodes], r, axis=0)(t[span]) if nodes.size > 1 else r
        R = X[:, model.layout.groups["R"]]
        W = wind_array(sim.disturbances, R[:, 0], R[:, 1], R[:, 2])
        return Y, U, W


class _Forcing:
    """The ETD2 interpolant's forcing at the samples: F_0 = f0, and sample j = 1..K of step i
    F = N_n(i) + (j/K) (N_a - N_n)(i) (held per step, formed only where asked)."""

    def __init__(self, f0: np.ndarray, Nn: np.ndarray, dN: np.ndarray, K: int, n_samples: int):
        self.f0, self.Nn, self.dN, self.K, self.n = f0, Nn, dN, K, n_samples

    def at(self, samples: np.ndarray) -> np.ndarray:
        samples = np.asarray(samples, int)
        i = np.maximum(samples - 1, 0) // self.K
        frac = (samples - i * self.K) / self.K
        out = self.Nn[i] + frac[:, None] * self.dN[i]
        out[samples == 0] = self.f0
        return out

    def project(self, C: np.ndarray) -> np.ndarray:
        """C F at every sample (n_samples, r), from per-step products."""
        a, b = self.Nn @ C.T, self.dN @ C.T
        frac = np.arange(1, self.K + 1) / self.K
        body = (a[:, None, :] + frac[None, :, None] * b[:, None, :]).reshape(-1, C.shape[0])
        return np.concatenate([(C @ self.f0)[None, :], body])[: self.n]


class _Screen:
    """The per-step test of a march: every state finite, every elastic coordinate within its bound and every
    exact beam's element within its rotation bound (first_bad's test, in a few reductions; first_bad then names
    what tripped)."""

    def __init__(self, model, limits: Limits):
        self.rotations = StateScreen.of(model)
        idx, lim = deflection_bounds(model, limits)
        lo = int(idx.min()) if idx.size else 0
        contiguous = idx.size and np.array_equal(idx, np.arange(lo, lo + idx.size))
        self.q = slice(lo, lo + idx.size) if contiguous else idx
        self.scale = 2.0 / lim if idx.size else lim

    def ok(self, x: np.ndarray) -> bool:
        if not np.isfinite(x.sum()):
            return False
        if self.rotations is not None and not self.rotations.ok(x):
            return False
        return not self.scale.size or float(np.max(np.abs(x[self.q]) * self.scale)) <= 1.0


class ParametricRhs:
    """F(t, x) of a simulator as numpy: u(t) and the wind at every strip's inertial position in numpy, then
    the parametric right-hand side (explicit rows, dynamic block E_dd, rhs_d; CasADi buffer API, compiled
    or in the virtual machine) and the small dense solve E_dd nu_dot = rhs_d by LAPACK."""

    def __init__(self, sim: "NonlinearSimulator", compile: bool | str = False):
        ev, self.dyn = sim.functions.rhs(sim.free, compile)
        self.f, self.kind, self.compiled = ev.buffer, ev.kind, ev.compiled
        self.sim = sim
        self.u_const = sim.controls_at(0.0)[0] if not sim.inputs.inputs else None
        self.w: np.ndarray | None = None

    def __call__(self, t: float, x: np.ndarray) -> np.ndarray:
        sim = self.sim
        u = self.u_const if self.u_const is not None else sim.controls_at(t)[0]
        self.w = sim.strip_winds(x[None, :])[0]  # the last call's strip winds (the march's outputs reuse them)
        expl, Edd, rhs = self.f(x, u, self.w, sim.p)
        out = expl[:, 0].copy()
        if self.dyn.size:
            _, _, sol, info = dgesv(Edd, rhs[:, 0], overwrite_a=True, overwrite_b=True)
            if info != 0:
                raise SingularMatrix(f"singular mass matrix block at t = {t:.6g} s")
            out[self.dyn] = sol
        return out


class ResidualRhs:
    """F(t, x) of a model with exact beams: E(x) x' = f(x) solved by the stationary iteration
    x'_{k+1} = x'_k - E_0^-1 r(x'_k, x), E_0 the trim's E (one LU factorization; E(x) factorized afresh where
    the iteration slows down), r the residual (linear in x'). Its mass matrix depends on q through the beams'
    chains, so building E(x) at every call (the parametric right-hand side) costs tens of residual evaluations;
    near the trim the iteration converges in a few.

    - Block form: the kinematic and lag rows of E are identity rows (explicit_rates), so E_0^-1 r is r in those
      rows and one LU solve of the dynamic block E_0,dd (276 of 728 states at 45 elements per wing) in the others.
    - Start: the previous call's rates moved by the march's linear model, A (x - x_prev) + B ([u; w] - [u; w]_prev)
      (B = E^-1 [B_u, B_w] of the trim's linear model, when the march has one: a gust changes the strip winds
      between calls by more than the state does).
    - Stop: the last correction, or the error it implies at the observed contraction rate rho (rho / (1 - rho)
      times the correction), below ``tol`` relative to max(1, |x'|); or a stall on the residual's round-off below
      FLOOR. A march asks for tolerance(h): 1e-4 at its step h = 20 ms, as h^2 below (the scheme's order), so
      that the iteration's error stays a small part of the march's own: on the flying wing's gust
      (benchmarks/exact_beam.py) it changes the 10 s history by 0.4 % of the discretization error of the step
      (against a 5 ms march) and 1e-4 relative to 1e-6 takes 1.9 instead of 2.7 residual evaluations per call
      (README, time marching of exact beams).

    Held states (a restrained run) keep x' = 0 (the inertial position still follows the body velocity). Not
    converging (with a fresh E(x)) is an error."""

    MAX_ITER = 50
    TOL = 1e-6  # relative, for calls outside a march (class docstring)
    TOL_20MS = 1e-4  # relative, a march at 20 ms steps (tolerance)
    FLOOR = 1e-7  # a stall below this (relative) is the residual's round-off, accepted
    REFRESH = 12  # iterations beyond which E is factorized afresh at the point

    def __init__(self, sim: "NonlinearSimulator", x0: np.ndarray, A: np.ndarray | None = None,
                 lin: LinearModel | None = None, tol: float | None = None):
        model = sim.model
        ev = sim.functions.residual(sim.compiled)
        self.sim, self.kind, self.r = sim, f"{ev.kind} (mass-matrix iteration)", ev.buffer
        self.compiled = ev.compiled
        self.tol = self.TOL if tol is None else float(tol)
        self.u_const = sim.controls_at(0.0)[0] if not sim.inputs.inputs else None
        lay = model.layout
        mask = np.ones(lay.n, bool) if sim.free is None else np.isin(np.arange(lay.n), sim.free)
        mask[lay.groups["R"]] = True
        self.free = np.flatnonzero(mask)
        self._all_free = self.free.size == lay.n  # then d[self.free] is d itself
        self.dyn = dynamic_rows(lay, sim.free)
        self.other = np.setdiff1d(self.free, self.dyn)
        u0 = self.u_const if self.u_const is not None else sim.controls_at(0.0)[0]
        w0 = sim.strip_winds(x0[None, :])[0]
        self.A, self.last = A, np.zeros(lay.n)
        self._now = self._before = None  # (t, remainder) of the last call, and of the last at an earlier time
        self._lin_at = None  # (x, A x + B [u; w]) of the call in progress

        def setup():  # what depends on the trim, its linear model and the march's A alone
            self._factorize(x0, u0, w0, self._mass_matrix_of(lin, x0, u0, w0))
            self.B = self._input_matrix(lin, mask, len(u0), w0.size) if A is not None else None
            self._rows = np.concatenate([self.dyn, self.other]) if self.block else self.free
            self._AB = None if A is None else self._split(A, self.B)
            return self.lu, self.Edo, self.block, self.B, self._rows, self._AB

        # made once per trim, linear model and A for a gust family (its arrays are only read: _factorize, where
        # the iteration slows down, replaces them on this instance)
        key = (None if A is None else fingerprint(A), lin, x0.tobytes(), u0.tobytes(), w0.tobytes(),
               np.asarray(sim.p, float).tobytes(), self.free.tobytes())
        self.lu, self.Edo, self.block, self.B, self._rows, self._AB = sim.functions.kept("residual rhs", key, setup)
        self.iterations = 0  # residual evaluations (the notes and the benchmark)
        self.w: np.ndarray | None = None  # the last call's strip winds

    def _split(self, A, B):
        """(A_d, A_o, B_d, B_o): the linear model's rows for _linear, dense in the dynamic rows and sparse in
        the others (all dense rows when not in block form)."""
        import scipy.sparse as sp

        d = self.dyn if self.block else self.free
        o = self.other if self.block else np.zeros(0, int)
        dense = lambda M, r: np.ascontiguousarray(M[r])  # noqa: E731
        return (dense(A, d), sp.csr_matrix(A[o]), None if B is None else dense(B, d),
                None if B is None else sp.csr_matrix(B[o]))

    @staticmethod
    def _input_matrix(lin, mask, n_u, n_w):
        """E^-1 [B_u, B_w] of the linear model in full rows (zero in held rows), or None."""
        if lin is None or lin.basis is not None or lin.B_u.shape[1] != n_u or lin.B_w.shape[1] != n_w:
            return None  # none, a symmetric view's combined coordinates, or other inputs
        B = np.zeros((mask.size, n_u + n_w))
        B[lin.states] = lin.input_matrix()
        B[~mask] = 0.0
        return B

    @classmethod
    def tolerance(cls, h: float) -> float:
        """The iteration's tolerance for a march at step h (s): TOL_20MS (h / 20 ms)^2, at least the round-off
        FLOOR / 10 and at most TOL_20MS."""
        return float(np.clip(cls.TOL_20MS * (h / 0.02) ** 2, 0.1 * cls.FLOOR, cls.TOL_20MS))

    def _mass_matrix_of(self, lin, x0, u0, w0) -> np.ndarray | None:
        """The march's linear model's E in full rows, where it is E(x0) (taken at this state, controls, winds and
        parameters, in the layout's own coordinates, every state but the inertial position's identity rows):
        saves evaluating the jacobians again; else None."""
        if lin is None or lin.basis is not None:
            return None
        pt, lay = lin.point, self.sim.model.layout
        if not (np.array_equal(pt.x, x0) and np.array_equal(pt.u, u0) and np.array_equal(pt.w, w0)
                and np.array_equal(pt.p, self.sim.p)):
            return None
        st = np.asarray(lin.states, int)
        if not np.isin(np.setdiff1d(np.arange(lay.n), st), lay.groups["R"]).all():
            return None
        E = np.eye(lay.n)
        E[np.ix_(st, st)] = lin.E
        return E

    def _factorize(self, x, u, w, E: np.ndarray | None = None):
        """E(x) as the iteration's preconditioner: the dynamic block's LU where the other free rows of E are
        identity rows (with the block E_do), else the LU of E over the free states."""
        import scipy.linalg as sla

        lay = self.sim.model.layout
        if E is None:
            E = self.sim.model.functions.dense("lin_states")(np.zeros(lay.n), x, u, w, self.sim.p)[0]
        o, d, f = self.other, self.dyn, self.free
        Eo = E[np.ix_(o, f)]
        if np.array_equal(Eo, np.eye(f.size)[np.searchsorted(f, o)]):
            self.lu = sla.lu_factor(E[np.ix_(d, d)])
            Edo = E[np.ix_(d, o)]
            self.Edo = Edo if np.any(Edo) else None
            self.block = True
        else:
            self.lu, self.Edo, self.block = sla.lu_factor(E[np.ix_(f, f)]), None, False

    def _correction(self, r: np.ndarray) -> np.ndarray:
        """E_0^-1 r over the free states (in their order). LAPACK's getrs on the LU straight (what
        scipy.linalg.lu_solve calls, without its per-call checks and batching wrapper: the same numbers)."""
        lu, piv = self.lu
        if not self.block:
            return _solve_lu(lu, piv, r[self.free])
        d = np.empty_like(r)
        d[self.other] = r[self.other]
        rd = r[self.dyn] if self.Edo is None else r[self.dyn] - self.Edo @ r[self.other]
        d[self.dyn] = _solve_lu(lu, piv, rd)
        return d if self._all_free else d[self.free]

    def _linear(self, x, ins):
        """A x + B [u; w] in the free rows (self._rows: the dynamic rows, dense, then the others, sparse: the
        kinematic and lag rows depend on few states). The other rows are exact after the first correction
        whatever their start, but through E_do (the attitude rates, where the wind blows) their start is felt
        in the dynamic rows' first correction."""
        Ad, Ao, Bd, Bo = self._AB
        nd = Ad.shape[0]
        out = np.empty(nd + Ao.shape[0])
        np.matmul(Ad, x, out=out[:nd])
        out[nd:] = 0.0
        _csr_times(Ao, x, out[nd:])
        if Bd is not None:
            out[:nd] += Bd @ ins
            out[nd:] += _csr_times(Bo, ins, np.zeros(Bo.shape[0]))
        return out

    def _guess(self, t, x, ins):
        """The start: the linear model's rates at x plus the remainder N = x' - A x - B [u; w] of the last call,
        extrapolated linearly in time from the last two times called (a march moves on smoothly)."""
        if self.A is None or self._now is None:
            return self.last
        t1, N1 = self._now
        N = N1
        if self._before is not None and t > t1:
            t0, N0 = self._before
            N = N1 + (t - t1) / (t1 - t0) * (N1 - N0)
        guess = self.last.copy()
        self._lin_at = (x, self._linear(x, ins))
        guess[self._rows] = self._lin_at[1] + N
        return guess

    def _remember(self, t, x, ins, xd):
        self.last = xd
        if self.A is None:
            return
        at = self._lin_at
        N = xd[self._rows] - (at[1] if at is not None and at[0] is x else self._linear(x, ins))
        self._lin_at = None
        if self._now is not None and t > self._now[0]:
            self._before = self._now
        elif self._now is not None and t < self._now[0]:  # called back in time: start the history again
            self._before = None
        self._now = (t, N)

    def __call__(self, t: float, x: np.ndarray) -> np.ndarray:
        sim = self.sim
        u = self.u_const if self.u_const is not None else sim.controls_at(t)[0]
        w = self.w = sim.strip_winds(x[None, :])[0]  # the last call's strip winds (the march's outputs reuse them)
        ins = np.concatenate([u, w])
        guess = self._guess(t, x, ins)
        for attempt in range(2):
            xd = guess.copy()
            prev = np.inf
            for k in range(self.MAX_ITER):
                self.iterations += 1
                d = self._correction(self.r(xd, x, u, w, sim.p)[0].ravel())
                if self._all_free:
                    xd -= d
                else:
                    xd[self.free] -= d
                step = np.abs(d).max()
                if not np.isfinite(step):
                    break
                scale = self.tol * max(1.0, np.abs(xd).max())
                rho = step / prev if k else np.nan  # the contraction rate (none after one correction)
                # converged; or converged by the contraction rate; or stalled on the residual's round-off
                if step <= scale or (rho < 0.5 and rho / (1.0 - rho) * step <= scale) or \
                        (rho > 0.5 and step <= self.FLOOR / self.tol * scale):
                    self._remember(t, x, ins, xd)
                    if k >= self.REFRESH:  # converging slowly: E(x) has moved away from E_0, factorize it here
                        self._factorize(x, u, w)
                    return xd
                prev = step
            if attempt == 0:  # diverging or too slow: E(x) itself, once
                self._factorize(x, u, w)
        raise NotConverged(f"the mass-matrix iteration did not converge at t = {t:.6g} s")


try:  # scipy's compiled CSR product, the one csr_matrix @ v calls (scipy/sparse/_compressed.py, _matmul_vector)
    from scipy.sparse._sparsetools import csr_matvec as _csr_matvec
except ImportError:  # a scipy whose private parts differ: the public product
    _csr_matvec = None


def _csr_times(M, v: np.ndarray, y: np.ndarray) -> np.ndarray:
    """y + M v for a float64 CSR matrix M, into y (zeros: M @ v bit for bit, as scipy's product adds into zeros),
    without the sparse product's per-call dispatch (~10 us, twice per right-hand-side call of a march)."""
    if _csr_matvec is None:
        y += M @ v
    else:
        _csr_matvec(M.shape[0], M.shape[1], M.indptr, M.indices, M.data, v, y)
    return y


def _solve_lu(lu: np.ndarray, piv: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x with A x = b from scipy.linalg.lu_factor's (lu, piv) by LAPACK getrs (b, a fresh array, overwritten)."""
    x, info = dgetrs(lu, piv, b, overwrite_b=True)
    if info != 0:
        raise ValueError(f"getrs: illegal value in argument {-info}")
    return x


def _outputs(out_fun: ca.Function, t: np.ndarray, X: np.ndarray):
    if X.shape[0] == 0:
        return np.zeros((0, out_fun.size1_out(0))), np.zeros((0, out_fun.size1_out(1))), np.zeros((0, 3))
    mapped = out_fun.map(X.shape[0])
    y, u, w = mapped(t[None, :], X.T)
    return np.array(y).T, np.array(u).T, np.array(w).T


