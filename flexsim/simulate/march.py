"""Time marching of the unified model from a trim: the nonlinear model with CVODES (inputs and the
frozen gust field inside the ODE, so the integrator never restarts for them), and the linear
perturbation model of the same trim by exact first-order-hold discretization.

Nonlinear: E(x) xdot = f(x, u(t), w(x)), written explicitly block by block: the kinematic and lag rows
of E are identities, so only the dynamic rows (body velocities and elastic velocities) need a linear
solve, done symbolically inside the ODE. The wind of each strip is the disturbance field at the
strip's own inertial position, R + C_bi^T r_j(q): gust penetration by construction.
Linear: d/dt dx = A dx + B [du; dw], dw the wind of each strip along the trim trajectory.
"""

from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass, field
from functools import cached_property

import casadi as ca
import numpy as np
import scipy.linalg as sla
from scipy.linalg.lapack import dgesv

from ..aero.gusts import wind_at
from ..linear import LinearModel, equilibrium_xdot
from ..model.build import Model
from ..model.kinematics import c_bi
from .inputs import InputSet


@dataclass
class History:
    """A time history at the output samples: states x (n_t, n_x), outputs y (n_t, n_y), controls u, wind
    at the body origin, and whether the run reached its end."""

    model: str  # 'nonlinear' or 'linear'
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    wind: np.ndarray  # (n_t, 3) inertial wind at the aircraft reference point O
    state_names: list[str]
    output_names: list[str]
    control_names: list[str]
    complete: bool = True
    message: str = ""
    seconds: float = 0.0
    integrate_seconds: float = 0.0
    extra: dict = field(default_factory=dict)

    def output(self, name: str) -> np.ndarray:
        return self.y[:, self.output_names.index(name)]

    def state(self, name: str) -> np.ndarray:
        return self.x[:, self.state_names.index(name)]


@dataclass(frozen=True)
class Limits:
    """A run stops (incomplete) when a state is not finite, |load factor| exceeds ``load_factor``, or a tip
    deflection exceeds ``tip_fraction`` of its component's length."""

    load_factor: float = 20.0
    tip_fraction: float = 0.5


def _explicit_xdot(model: Model, r, xdot, free: np.ndarray | None = None, pieces: bool = False):
    """xdot = E^-1 f of the residual r (linear in xdot), solving only the dynamic rows. With ``free`` (state
    indices), the other states are held (a restrained or clamped run: their derivatives are zero, except the
    inertial position, which keeps moving with the held body velocity)."""
    lay = model.layout
    g = lay.groups
    n = lay.n
    E = ca.jacobian(r, xdot)
    f = -ca.substitute(r, xdot, ca.DM.zeros(n))
    mask = np.ones(n, bool) if free is None else np.isin(np.arange(n), free)
    mask[g["R"]] = True
    kin = np.concatenate([g["R"], g["Theta"], g["q"]]).astype(int)
    kin = kin[mask[kin]]
    dyn = np.concatenate([g["V"], g["omega"], g["qd"]]).astype(int)
    dyn = dyn[mask[dyn]]
    lag = lay.lag.astype(int)
    lag = lag[mask[lag]]
    out = ca.SX.zeros(n)
    out[kin] = f[kin]  # kinematic rows: identity in E
    if lag.size:
        out[lag] = f[lag]  # lag rows: identity in E
    other = np.concatenate([kin, lag])
    if pieces:  # (explicit part, dynamic rows, E_dd, rhs_d): the caller solves E_dd nu_dot = rhs_d numerically
        rhs = f[dyn] - ca.mtimes(E[dyn, other], out[other]) if dyn.size else ca.SX(0, 1)
        return out, dyn, E[dyn, dyn], rhs
    if dyn.size:
        rhs = f[dyn] - ca.mtimes(E[dyn, other], out[other])
        out[dyn] = ca.solve(E[dyn, dyn], rhs)
    return out


def wind_expression(model: Model, x, disturbances):
    """Inertial wind at every strip (3 per strip, north-east-down) as an expression of the state."""
    s = model._sym
    lay = model.layout
    R = x[lay.groups["R"]]
    C = c_bi(x[lay.groups["Theta"]])
    r_body = ca.substitute(s["strip_r"], s["x"], x)
    out = []
    for j in range(model.n_strips):
        X = R + ca.mtimes(C.T, r_body[:, j])
        out += list(wind_at(disturbances, X[0], X[1], X[2]))
    return ca.vertcat(*out) if out else ca.SX(0, 1)


class NonlinearSimulator:
    """The ODE of a model at fixed parameters p with a disturbance field and control histories.

    Two evaluations of the same equations: for CVODES, the inputs and the wind field substituted into one
    symbolic right-hand side (built on first use: seconds for a large model); for the ETD march, the model's
    parametric right-hand side and outputs (x, u, w, p), shared by every run of the model, with u(t) and the
    strip winds evaluated in numpy, in CasADi's virtual machine or, with ``compiled``, as machine code from a
    cached library (flexsim.model.compiled)."""

    def __init__(self, model: Model, p, u_trim, disturbances=(), inputs: InputSet = InputSet(),
                 rtol: float = 1e-8, atol: float = 1e-9, free: np.ndarray | None = None, compiled: bool = False):
        self.model = model
        self.p = np.asarray(p, float)
        self.u_trim, self.inputs, self.disturbances = np.asarray(u_trim, float), inputs, tuple(disturbances)
        self.free = free
        self.rtol, self.atol = rtol, atol
        self.compiled = compiled
        self.rhs_kind = "virtual machine"
        self._integrators: dict = {}
        self._dense_rhs = None

    @cached_property
    def _symbolic(self) -> dict:
        """The inputs and the wind field substituted into the model: t, x, xdot(t, x), u(t), the outputs."""
        model, s = self.model, self.model._sym
        t = ca.SX.sym("t")
        x = s["x"]
        u_expr = ca.DM(self.u_trim) + ca.vertcat(*self.inputs.delta(model.controls, t)) if model.controls \
            else ca.SX(0, 1)
        w_expr = wind_expression(model, x, self.disturbances)
        subs_in, subs_out = [s["u"], s["w"], s["p"]], [u_expr, w_expr, ca.DM(self.p)]
        r = ca.substitute([s["r_closed"]], subs_in, subs_out)[0]
        xdot = _explicit_xdot(model, r, s["xdot"], self.free)
        y = ca.substitute([ca.substitute(s["outputs"], s["alpha_eff"], model._aeff)], subs_in + [s["xdot"]],
                          subs_out + [xdot])[0]
        R = x[model.layout.groups["R"]]
        wind_O = ca.vertcat(*wind_at(self.disturbances, R[0], R[1], R[2])) if self.disturbances else ca.DM.zeros(3)
        return {"t": t, "x": x, "xdot": xdot, "out": ca.Function("out", [t, x], [y, u_expr, wind_O])}

    def controls_at(self, t: np.ndarray) -> np.ndarray:
        """u(t) at the times t: (n_t, n_controls)."""
        t = np.atleast_1d(np.asarray(t, float))
        return self.u_trim[None, :] + self.inputs.delta_array(self.model.controls, t).T

    def strip_winds(self, X: np.ndarray) -> np.ndarray:
        """Inertial wind at every strip (strip-major, 3 per strip) for the states X (n_t, n_x): the
        disturbance field at R + C_bi^T r_j(q), as wind_expression (n_t, 3 n_strips)."""
        model = self.model
        n_s = model.n_strips
        if not (self.disturbances and n_s):
            return np.zeros((X.shape[0], 3 * n_s))
        if X.shape[0] == 1:  # the march's right-hand side: one state, through the cached dense evaluator
            P = dense_strip_positions(model)(X[0])[0][:, :, None]
        else:
            P = np.asarray(strip_positions(model).map(X.shape[0])(X.T)).reshape(3, n_s, X.shape[0], order="F")
        comps = wind_at(self.disturbances, P[0], P[1], P[2])  # each (n_s, n_t)
        W = np.stack([np.broadcast_to(c, (n_s, X.shape[0])) for c in comps], axis=0)  # (3, n_s, n_t)
        return W.transpose(2, 1, 0).reshape(X.shape[0], 3 * n_s)

    def integrator(self, dt: float, n: int):
        key = (dt, n)
        if key not in self._integrators:
            t0 = ca.SX.sym("t0")
            sym = self._symbolic
            tau = sym["t"]
            ode = ca.substitute(sym["xdot"], tau, tau + t0)
            # steps no longer than the output interval: a smooth start must not let the integrator step over a
            # gust or an input that comes later
            opts = {"reltol": self.rtol, "abstol": self.atol, "max_num_steps": 100000, "max_step_size": dt}
            self._integrators[key] = ca.integrator("march", "cvodes", {"x": sym["x"], "t": tau, "p": t0, "ode": ode},
                                                   0.0, list(dt * np.arange(1, n + 1)), opts)
        return self._integrators[key]

    def run_etd(self, x0, A, t_end: float, dt: float, step: float = 0.01, limits: Limits = Limits(),
                lin: LinearModel | None = None, exact_outputs: bool = False) -> History:
        """March by exponential time differencing (ExponentialMarcher) with internal step ``step`` (a multiple of
        dt); A: the jacobian of the ODE at x0 (the trim's E^-1 J, zero rows and columns for held states);
        lin: the linear model of the trim at x0, for the outputs' linear part (without it, or with
        ``exact_outputs``, the nonlinear output function is evaluated at every sample)."""
        t_start = time.perf_counter()
        m = ExponentialMarcher(self, x0, A, dt, min(step, t_end), lin)
        t, X, Xd, complete, message, t_int = m.run(t_end, limits)
        Y, U, W = m.outputs(t, X, Xd, exact_outputs)
        model = self.model
        return History("nonlinear", t, X, Y, U, W, model.layout.names, model.output_names, model.controls,
                       complete, message, time.perf_counter() - t_start, t_int,
                       {"scheme": "etd2", "step": m.h, "rhs": self.rhs_kind,
                        "outputs": "exact" if exact_outputs or lin is None else "linear + interpolated remainder"})

    def run(self, x0, t_end: float, dt: float, limits: Limits = Limits(), chunk: int = 200) -> History:
        """March from x0 over [0, t_end] with outputs every dt by CVODES (adaptive BDF, steps no longer than dt);
        stops early (incomplete) on a failure."""
        t_start = time.perf_counter()
        model = self.model
        n_out = int(round(t_end / dt))
        chunk = min(chunk, n_out) if n_out else 1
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
            bad = _first_bad(model, X, limits)
            if bad is not None:
                i, why = bad
                xs.extend(X[:i])
                complete, message = False, f"run stopped at t = {(k + i + 1) * dt:.6g} s: {why}"
                break
            xs.extend(X)
            k += m
        X = np.array(xs)
        t = dt * np.arange(X.shape[0])
        Y, U, Wd = _outputs(self._symbolic["out"], t, X)
        return History("nonlinear", t, X, Y, U, Wd, model.layout.names, model.output_names, model.controls,
                       complete, message, time.perf_counter() - t_start, t_int)


class ExponentialMarcher:
    """Second-order exponential time differencing (ETD2RK, Cox & Matthews, J. Comput. Phys. 176, 2002) of the
    nonlinear model about its trim: with y = x - x0 and A the exact jacobian at the trim, y' = A y + N(y, t) with
    N = F(x0 + y, t) - A y. The linear part is integrated exactly (e^{hA}, phi1, phi2 from one block matrix
    exponential), so the stiff, lightly damped elastic and lag dynamics put no limit on the step; the step only
    has to resolve the nonlinear remainder and the inputs (gusts, controls). Outputs at every output sample
    between steps come from the scheme's own interpolant: y(tau) = e^{tau A} y_n + tau phi1(tau A) N_n +
    (tau^2/h) phi2(tau A)(N_a - N_n), ydot(tau) = A y(tau) + N_n + (tau/h)(N_a - N_n).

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
        key = (hashlib.sha1(np.ascontiguousarray(A, float).tobytes()).hexdigest(), dt, self.K)
        cache = _model_cache(sim.model, "_etd_coefficients")
        if key not in cache:  # a gust family marches the same trim: build the coefficients once
            cache.clear()  # (one trim at a time: the matrices are large)
            cache[key] = _etd_coefficients(A, dt, self.K)
        self.E, self.P1, self.P2, self.S = cache[key]
        if sim._dense_rhs is None:
            if sim.compiled:
                from ..model.compiled import CompileError

                try:
                    sim._dense_rhs, sim.rhs_kind = ParametricRhs(sim, compile=True), "compiled"
                except CompileError as e:  # keep the virtual machine, and say so in the history
                    sim.rhs_kind = f"virtual machine (compiling failed: {e})"
            if sim._dense_rhs is None:
                sim._dense_rhs = ParametricRhs(sim, compile=False)
        self._rhs = sim._dense_rhs

    def run(self, t_end: float, limits: Limits) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool, str, float]:
        """(t, X, Xdot, complete, message, integrate seconds) at the output samples. The march keeps the step
        ends; the samples in between come from one matrix product with the interpolant's coefficients."""
        model = self.sim.model
        n_out = int(round(t_end / self.dt))
        n_steps = int(np.ceil(n_out / self.K))
        n = self.A.shape[0]
        K = self.K
        SK = self.S[(K - 1) * n:]  # the step end
        q_idx, q_lim = _deflection_bounds(model, limits)
        y = np.zeros(n)
        f0 = self._rhs(0.0, self.x0)
        N_n = f0 - self.A @ y
        Z = np.zeros((n_steps, 3 * n))
        complete, message = True, ""
        t0 = time.perf_counter()
        done = n_steps
        for i in range(n_steps):
            tn = i * self.h
            a = self.E[-1] @ y + self.P1[-1] @ N_n
            N_a = self._rhs(tn + self.h, self.x0 + a) - self.A @ a
            Z[i] = np.concatenate([y, N_n, N_a - N_n])
            y = SK @ Z[i]
            x_new = self.x0 + y
            # cheap screen every step (finite, deflection bound); the reason is worked out only when it trips
            bad = _first_bad(model, x_new[None, :], limits) if not (
                np.all(np.isfinite(x_new)) and np.all(np.abs(x_new[q_idx]) * 2.0 <= q_lim)) else None
            if bad is not None:
                done = i + 1
                complete, message = False, f"run stopped at t = {tn + self.h:.6g} s: {bad[1]}"
                break
            N_n = self._rhs(tn + self.h, self.x0 + y) - self.A @ y
        t_int = time.perf_counter() - t0
        Z = Z[:done]
        taus = self.dt * np.arange(1, K + 1)
        dN = Z[:, 2 * n:]
        X = np.empty((1 + done * K, n))
        Xd = np.empty((1 + done * K, n))
        X[0], Xd[0] = self.x0, f0
        Ys = np.matmul(Z, self.S.T, out=X[1:].reshape(done, K * n)).reshape(done, K, n)  # samples 1..K
        Yd = Xd[1:].reshape(done, K, n)
        np.matmul(Ys, self.A.T, out=Yd)
        Yd += Z[:, None, n:2 * n] + taus[None, :, None] / self.h * dN[:, None, :]
        X[1:] += self.x0
        X, Xd = X[: n_out + 1], Xd[: n_out + 1]
        if not complete:
            bad = _first_bad(model, X, limits)
            keep = bad[0] if bad is not None else X.shape[0]
            X, Xd = X[:keep], Xd[:keep]
        return self.dt * np.arange(X.shape[0]), X, Xd, complete, message, t_int

    def _exact(self, t: np.ndarray, X: np.ndarray, Xd: np.ndarray) -> np.ndarray:
        sim = self.sim
        f = parametric_outputs(sim.model)
        if sim.rhs_kind == "compiled":  # the library of the outputs too (built once per model, cached)
            cache = _model_cache(sim.model, "_compiled_outputs")
            if "f" not in cache:
                from ..model.compiled import CompileError, compiled

                try:
                    cache["f"] = compiled(f)
                except CompileError:
                    cache["f"] = f
            f = cache["f"]
        if t.size == 0:
            return np.zeros((0, f.size1_out(0)))
        U, W = sim.controls_at(t), sim.strip_winds(X)
        P = np.broadcast_to(sim.p[:, None], (sim.p.size, t.size))
        return np.array(f.map(t.size, "thread", 2)(X.T, Xd.T, U.T, W.T, P)).T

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

    def outputs(self, t: np.ndarray, X: np.ndarray, Xd: np.ndarray, exact: bool = False):
        """Outputs (loads, angles, load factor) at every sample: exact at the step ends (and at input jumps),
        exact linear part plus the interpolated nonlinear remainder in between (class docstring); or the full
        nonlinear output function at every sample (``exact``)."""
        from scipy.interpolate import CubicSpline

        sim = self.sim
        model = sim.model
        U = np.asarray(sim.u_trim, float)[None, :] + sim.inputs.delta_array(model.controls, t).T
        if exact or self.lin is None or t.size < 3:
            Y = self._exact(t, X, Xd)
        else:
            lin = self.lin
            xd0 = equilibrium_xdot(model, lin.x0)
            y0, Cxd, Cx, Cu, Cw = output_jacobians(lin)
            dw = strip_wind_along_trim(model, lin, sim.disturbances)(t) - lin.w0[None, :] if sim.disturbances \
                else np.zeros((t.size, Cw.shape[1]))
            Y = y0.ravel()[None, :] + (X - lin.x0) @ Cx.T + (Xd - xd0) @ Cxd.T + (U - lin.u0) @ Cu.T + dw @ Cw.T
            for nodes in self._nodes(t.size):
                r = self._exact(t[nodes], X[nodes], Xd[nodes]) - Y[nodes]
                span = slice(nodes[0], nodes[-1] + 1)
                Y[span] += CubicSpline(t[nodes], r, axis=0)(t[span]) if nodes.size > 1 else r
        R = X[:, model.layout.groups["R"]]
        W = np.column_stack([np.broadcast_to(c, t.shape) for c in wind_at(sim.disturbances, R[:, 0], R[:, 1], R[:, 2])]) \
            if sim.disturbances else np.zeros((t.size, 3))
        return Y, U, W


def _etd_coefficients(A: np.ndarray, dt: float, K: int):
    """e^{tau A}, tau phi1(tau A) and tau^2 phi2(tau A) / h at tau = k dt, k = 1..K (h = K dt), and the
    stacked (K n, 3 n) interpolant matrix. One block exponential for the sample interval dt: e^{dt A},
    I1 = int_0^dt e^{sA} ds = dt phi1(dt A), I2 = int_0^dt e^{sA} (dt - s) ds = dt^2 phi2(dt A); longer
    intervals by composition: I1(k+1) = e^{dt A} I1(k) + I1(1), I2(k+1) = e^{dt A} I2(k) + I2(1) + k dt I1(1)."""
    n, h = A.shape[0], K * dt
    Mx = np.zeros((3 * n, 3 * n))
    Mx[:n, :n] = dt * A
    Mx[:n, n:2 * n] = np.eye(n)
    Mx[n:2 * n, 2 * n:] = np.eye(n)
    ex = sla.expm(Mx)
    E1, I1_1, I2_1 = ex[:n, :n], dt * ex[:n, n:2 * n], dt * dt * ex[:n, 2 * n:]
    E, P1, P2 = [], [], []
    Ek, I1, I2 = E1.copy(), I1_1.copy(), I2_1.copy()
    for k in range(1, K + 1):
        tau = k * dt
        E.append(Ek)
        P1.append(I1)
        P2.append(I2 / h)
        Ek, I1, I2 = E1 @ Ek, E1 @ I1 + I1_1, E1 @ I2 + I2_1 + tau * I1_1
    return E, P1, P2, np.hstack([np.vstack(m) for m in (E, P1, P2)])


def _model_cache(model: Model, name: str) -> dict:
    return model.__dict__.setdefault(name, {})


def output_jacobians(lin: LinearModel):
    """y0, C_xd, C_x, C_u, C_w of the outputs at the trim of ``lin`` (evaluated once per linear model)."""
    if "_output_jacobians" not in lin.__dict__:
        xd0 = equilibrium_xdot(lin.model, lin.x0)
        lin.__dict__["_output_jacobians"] = lin.model.dense("output_jacobians")(xd0, lin.x0, lin.u0, lin.w0, lin.p)
    return lin.__dict__["_output_jacobians"]


def parametric_rhs(model: Model, free: np.ndarray | None = None) -> tuple[ca.Function, np.ndarray]:
    """(x, u, w, p) -> (explicit rows, E_dd, rhs_d) of the model's ODE (as _explicit_xdot) and the dynamic
    rows: independent of the disturbances and inputs, so one function (and one compiled library) serves every
    run of the model; cached on it."""
    key = None if free is None else tuple(int(i) for i in np.sort(free))
    cache = _model_cache(model, "_parametric_rhs")
    if key not in cache:
        s = model._sym
        expl, dyn, Edd, rhs_d = _explicit_xdot(model, s["r_closed"], s["xdot"], free, pieces=True)
        cache[key] = (ca.Function("flexsim_rhs", [s["x"], s["u"], s["w"], s["p"]], [expl, Edd, rhs_d]), dyn)
    return cache[key]


def parametric_outputs(model: Model) -> ca.Function:
    """(x, xdot, u, w, p) -> the output quantities (loads, angles, load factor); cached on the model."""
    cache = _model_cache(model, "_parametric_outputs")
    if "f" not in cache:
        s = model._sym
        y = ca.substitute(s["outputs"], s["alpha_eff"], model._aeff)
        cache["f"] = ca.Function("flexsim_outputs", [s["x"], s["xdot"], s["u"], s["w"], s["p"]], [y])
    return cache["f"]


def strip_positions(model: Model) -> ca.Function:
    """x -> inertial positions R + C_bi^T r_j(q) of the strips' three-quarter-chord points (3, n_strips)."""
    cache = _model_cache(model, "_strip_positions")
    if "f" not in cache:
        s = model._sym
        x, g = s["x"], model.layout.groups
        cache["f"] = ca.Function("strip_positions", [x], [x[g["R"]] + ca.mtimes(c_bi(x[g["Theta"]]).T, s["strip_r"])])
    return cache["f"]


def dense_strip_positions(model: Model):
    """strip_positions as a cached dense evaluator (one state per call)."""
    from ..model.evaluate import DenseFunction

    cache = _model_cache(model, "_strip_positions")
    if "dense" not in cache:
        cache["dense"] = DenseFunction(strip_positions(model))
    return cache["dense"]


class ParametricRhs:
    """F(t, x) of a simulator as numpy: u(t) and the wind at every strip's inertial position in numpy, then
    the parametric right-hand side (explicit rows, dynamic block E_dd, rhs_d; CasADi buffer API, compiled
    or in the virtual machine) and the small dense solve E_dd nu_dot = rhs_d by LAPACK."""

    def __init__(self, sim: "NonlinearSimulator", compile: bool = False):
        from ..model.compiled import compiled
        from ..model.evaluate import DenseFunction

        model = sim.model
        f, self.dyn = parametric_rhs(model, sim.free)
        key = (None if sim.free is None else tuple(int(i) for i in np.sort(sim.free)), compile)
        cache = _model_cache(model, "_dense_rhs")  # evaluators (and libraries) shared by a gust family
        if key not in cache:
            cache[key] = DenseFunction(compiled(f) if compile else f)
        self.sim, self.f = sim, cache[key]
        self.u_const = sim.controls_at(0.0)[0] if not sim.inputs.inputs else None

    def __call__(self, t: float, x: np.ndarray) -> np.ndarray:
        sim = self.sim
        u = self.u_const if self.u_const is not None else sim.controls_at(t)[0]
        out, Edd, rhs = self.f(x, u, sim.strip_winds(x[None, :])[0], sim.p)
        out = out.ravel()
        if self.dyn.size:
            _, _, sol, info = dgesv(Edd, rhs.ravel(), overwrite_a=True, overwrite_b=True)
            if info != 0:
                raise np.linalg.LinAlgError(f"singular mass matrix block at t = {t:.6g} s")
            out[self.dyn] = sol
        return out


def _deflection_bounds(model: Model, limits: Limits) -> tuple[np.ndarray, np.ndarray]:
    """Elastic state indices and the bound on 2 |q| for each (the test of _first_bad, flattened)."""
    lay = model.layout
    idx = [lay.component_q[cs.component.name] for cs in model.structures]
    lim = [np.full(i.size, limits.tip_fraction * cs.component.length) for i, cs in zip(idx, model.structures)]
    return (np.concatenate(idx).astype(int), np.concatenate(lim)) if idx else (np.zeros(0, int), np.zeros(0))


def _first_bad(model: Model, X: np.ndarray, limits: Limits):
    """(index, reason) of the first sample that breaks a limit, or None (vectorized over the samples)."""
    bad_rows = [(np.flatnonzero(~np.all(np.isfinite(X), axis=1)), "a state is not finite (NaN or infinity)")]
    lay = model.layout
    for cs in model.structures:
        idx = lay.component_q[cs.component.name]
        if idx.size:
            over = np.abs(X[:, idx]).max(axis=1) * 2.0 > limits.tip_fraction * cs.component.length
            bad_rows.append((np.flatnonzero(over),
                             f"{cs.component.name}: elastic deflection beyond {limits.tip_fraction:g} of its length"))
    first = [(rows[0], why) for rows, why in bad_rows if rows.size]
    return min(first, key=lambda r: r[0]) if first else None


def _outputs(out_fun: ca.Function, t: np.ndarray, X: np.ndarray):
    if X.shape[0] == 0:
        return np.zeros((0, out_fun.size1_out(0))), np.zeros((0, out_fun.size1_out(1))), np.zeros((0, 3))
    mapped = out_fun.map(X.shape[0])
    y, u, w = mapped(t[None, :], X.T)
    return np.array(y).T, np.array(u).T, np.array(w).T


class LinearSimulator:
    """The perturbation model of a trim, d/dt dx = A dx + Bu du + Bw dw, marched exactly with inputs linear
    between samples (first-order hold), and its outputs linearized the same way."""

    def __init__(self, lin: LinearModel, dt: float, free: np.ndarray | None = None, discretize: bool = True):
        model = lin.model
        self.lin, self.dt = lin, dt
        n_x = lin.E.shape[0]
        keep = np.arange(n_x) if free is None else np.sort(np.asarray(free, int))
        self.keep = keep
        E = lin.E[np.ix_(keep, keep)]
        A = np.zeros((n_x, n_x))
        B = np.zeros((n_x, lin.Bu.shape[1] + lin.Bw.shape[1]))
        A[np.ix_(keep, keep)] = np.linalg.solve(E, lin.J[np.ix_(keep, keep)])
        B[keep] = np.linalg.solve(E, np.hstack([lin.Bu, lin.Bw])[keep])
        self.A, self.B = A, B
        if not discretize:
            return
        n, m = self.B.shape
        Mx = np.zeros((n + 2 * m, n + 2 * m))
        Mx[:n, :n] = self.A * dt
        Mx[:n, n : n + m] = self.B * dt
        Mx[n : n + m, n + m :] = np.eye(m)
        ex = sla.expm(Mx)
        self.Phi = ex[:n, :n]
        F1, F2 = ex[:n, n : n + m], ex[:n, n + m :]
        self.G0, self.G1 = F1 - F2, F2
        xd0 = equilibrium_xdot(model, lin.x0)
        y0, Cxd, Cx, Cu, Cw = output_jacobians(lin)
        self.y0 = y0.ravel()
        self.Cx, self.Cxd, self.Cu, self.Cw = Cx, Cxd, Cu, Cw

    def run(self, t_end: float, du_of_t, dw_of_t, wind_O_of_t=None) -> History:
        t_start = time.perf_counter()
        lin, model = self.lin, self.lin.model
        n_out = int(round(t_end / self.dt))
        t = self.dt * np.arange(n_out + 1)
        du = np.atleast_2d(du_of_t(t)).reshape(len(model.controls), -1).T if model.controls else np.zeros((t.size, 0))
        dw = dw_of_t(t)
        inp = np.hstack([du, dw])
        g = inp[:-1] @ self.G0.T + inp[1:] @ self.G1.T
        X = np.zeros((t.size, self.Phi.shape[0]))
        t0 = time.perf_counter()
        for k in range(n_out):
            X[k + 1] = self.Phi @ X[k] + g[k]
        t_int = time.perf_counter() - t0
        Xd = X @ self.A.T + inp @ self.B.T
        Y = self.y0 + X @ self.Cx.T + Xd @ self.Cxd.T + du @ self.Cu.T + dw @ self.Cw.T
        complete, message = True, ""
        if not np.all(np.isfinite(X)):
            bad = int(np.argmax(~np.all(np.isfinite(X), axis=1)))
            X, Y, t, du, dw = X[:bad], Y[:bad], t[:bad], du[:bad], dw[:bad]
            complete, message = False, f"run stopped at t = {bad * self.dt:.6g} s: a state is not finite"
        wind_O = wind_O_of_t(t) if wind_O_of_t is not None else np.zeros((t.size, 3))
        return History("linear", t, X + lin.x0, Y, du + lin.u0, wind_O, model.layout.names, model.output_names,
                       model.controls, complete, message, time.perf_counter() - t_start, t_int)


def strip_wind_along_trim(model: Model, lin: LinearModel, disturbances):
    """dw(t): the wind of every strip (n_t, 3 n_strip) along the trim trajectory (inertial positions of the
    undeformed strips moving with the trim inertial velocity)."""
    lay = model.layout
    x0 = lin.x0
    C = np.array(c_bi(x0[lay.groups["Theta"]]))
    R0 = x0[lay.groups["R"]]
    v_in = C.T @ x0[lay.groups["V"]]
    r_body = np.array(ca.Function("r", [model._sym["x"]], [model._sym["strip_r"]])(x0))
    P0 = R0[:, None] + C.T @ r_body  # (3, n_strip)

    def dw(t):
        t = np.asarray(t, float)
        pos = P0[None, :, :] + v_in[None, :, None] * t[:, None, None]  # (n_t, 3, n_strip)
        comps = wind_at(disturbances, pos[:, 0, :], pos[:, 1, :], pos[:, 2, :])
        out = np.zeros((t.size, 3 * model.n_strips))
        for k in range(3):
            out[:, k::3] = np.broadcast_to(comps[k], (t.size, model.n_strips))
        return out

    return dw
