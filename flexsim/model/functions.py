"""The CasADi functions of a built model, made on first use and kept with the model they belong to.

All are functions of the model's symbols (build.py): the implicit residual r(xdot, x, u, w, p) = E(x) xdot - f,
its exact jacobians, the aerodynamic parts' coupling, the kinetic energy and mass matrix, the loads and the outputs,
and the explicit right-hand side used by time marching. ``dense(name)`` evaluates one into numpy arrays
through CasADi's buffer API (evaluate.py). Building a jacobian of a large model takes seconds, so each is
built once, when first asked for; the answers never depend on what was asked before.
"""

from __future__ import annotations

import hashlib
import inspect

import casadi as ca
import numpy as np

from ..linear.states import StateLayout
from .jacobian_form import JacobianForm
from .kinematics import c_bi
from .symbols import ModelSymbols


class ModelFunctions:
    """Lazily built CasADi functions of one model (see the module docstring)."""

    def __init__(self, sym: ModelSymbols, layout: StateLayout, store=None, structure=None, form=None):
        self._sym, self._layout = sym, layout
        # how dense("lin") builds the jacobians (jacobian_form.JacobianRule; default: the cut form where there is one)
        self._form = form if form is not None else (JacobianForm.BLOCKS if sym.blocks is not None
                                                    else JacobianForm.WHOLE)
        self._structure = structure  # the AircraftStructure (for functions of material points: section_points)
        self._built: dict = {}
        self._dense: dict = {}
        self._jacobians: dict = {}  # the residual's jacobians as expressions (_jacobian)
        self._store = store  # a FunctionStore (function_store.py): built functions kept on disk between runs

    def _get(self, key, make):
        if key not in self._built:
            if self._store is None:
                self._built[key] = make()
            else:
                name = key if isinstance(key, str) else "_".join(str(k) for k in key if k is not None)
                self._built[key] = self._store.get(name, make)
        return self._built[key]

    def wait_for_store(self) -> None:
        """Until the built functions being written to the function store are on disk (their compression and
        writing run in a thread beside the caller; a benchmark waits so as not to time them)."""
        if self._store is not None:
            self._store.wait()

    def stored(self, name: str, make, source) -> ca.Function:
        """A function of this model derived elsewhere (e.g. a trim solver, by the code of module ``source``):
        built once per model and kept in the function store like the model's own (``make`` builds it)."""
        tag = hashlib.sha256(inspect.getsource(source).encode()).hexdigest()[:12]
        return self._get(f"{name}_{tag}", make)

    @property
    def from_blocks(self) -> bool:
        """Whether lin's jacobians come from the cut form's blocks (dense("lin_states") then takes ``beside``:
        block_jacobian.BlockJacobian.__call__)."""
        return self._form is JacobianForm.BLOCKS

    def dense(self, name: str):
        """The function ``name`` ('lin', 'lin_states', 'dae', 'kinetic', 'outputs', ...) evaluated into dense numpy
        arrays. 'lin' is evaluated as its two parts, lin_states and lin_winds, each built when first asked for
        (what needs no gust columns never builds them). A model whose residual has a cut form (exact beams:
        symbols.ChainBlocks) gives lin's arrays from its local blocks (lin_from_blocks: the same numbers from
        functions whose size grows linearly with the elements), where its form is BLOCKS (jacobian_form.JacobianRule:
        not where a panel lattice couples every point of a small model)."""
        from .evaluate import DenseFunction, Remembered

        if name in ("lin", "lin_states") and self._form is JacobianForm.BLOCKS:
            blocks = self.lin_from_blocks()
            return blocks if name == "lin" else (lambda *args, beside=None: blocks(*args, winds=False, beside=beside))
        if name == "lin":  # its two parts, each built when first asked for (lin_states, lin_winds)
            if "lin" not in self._dense:
                states, winds = self.dense("lin_states"), self.dense("lin_winds")
                self._dense["lin"] = lambda *args: states(*args) + winds(*args)
            return self._dense["lin"]
        if name not in self._dense:
            f = DenseFunction(getattr(self, name)())
            # the mass matrix at a trim's solution: the trim evaluates it beside its last jacobian's solve
            # (free_flight.py _chain_jacobian), its linearization reads it there
            self._dense[name] = Remembered(f) if name == "kinetic" else f
        return self._dense[name]

    # ------------------------------------------------------------------ the residual and its jacobians
    def dae(self) -> ca.Function:
        """(x, u, w, p) -> (E, f) of E xdot = f."""
        def make():
            s = self._sym
            f = -ca.substitute(s.residual, s.xdot, ca.DM.zeros(self._layout.n))
            return ca.Function("dae", [s.x, s.u, s.w, s.p], [self._jacobian("E"), f], ["x", "u", "w", "p"],
                               ["E", "f"])
        return self._get("dae", make)

    def residual(self) -> ca.Function:
        """(xdot, x, u, w, p) -> r: the residual itself (linear in xdot)."""
        def make():
            s = self._sym
            return ca.Function("residual", s.inputs, [s.residual], ["xdot", "x", "u", "w", "p"], ["r"])
        return self._get("residual", make)

    def residual_as_built(self) -> ca.Function:
        """(xdot, x, u, w, p) -> r: ``residual`` from the residual as built, before its repeated subexpressions are
        merged (symbols.Merged): the same numbers, for a caller that only evaluates it (a trim of a model with exact
        beams, whose jacobians come from the cut form's blocks), so that the merge is made only for the functions
        that need it (those differentiated, and the time marching, which evaluates the residual at every step: the
        merged one is the cheaper, 5.9 against 7.9 ms at 45 elements per wing). The residual itself where nothing
        is merged."""
        s = self._sym
        if not s.graph.merges:
            return self.residual()

        def make():
            return ca.Function("residual", s.inputs, [s.residual_as_built], ["xdot", "x", "u", "w", "p"], ["r"])
        return self._get("residual_as_built", make)

    def _jacobian(self, name: str) -> ca.SX:
        """One of the residual's exact jacobians as an expression: E = dr/dxdot, J = -dr/dx, Bu = -dr/du, Bw =
        -dr/dw; each is built once per model (seconds for a large one) and shared by the functions that hold it
        (lin, lin_states, lin_winds, dae: the same expressions, so the same numbers)."""
        if name not in self._jacobians:
            s = self._sym
            jac = ca.jacobian(s.residual, {"E": s.xdot, "J": s.x, "Bu": s.u, "Bw": s.w}[name])
            self._jacobians[name] = jac if name == "E" else -jac
        return self._jacobians[name]

    def lin(self) -> ca.Function:
        """(xdot, x, u, w, p) -> (E, J, Bu, Bw): exact jacobians of the residual."""
        def make():
            return ca.Function("lin", self._sym.inputs, [self._jacobian(n) for n in ("E", "J", "Bu", "Bw")],
                               ["xdot", "x", "u", "w", "p"], ["E", "J", "Bu", "Bw"])
        return self._get("lin", make)

    def lin_states(self) -> ca.Function:
        """(xdot, x, u, w, p) -> (E, J, Bu): lin's jacobians in the states and the controls (a linear model
        without the strip winds' columns: what trims and flutter take)."""
        def make():
            return ca.Function("lin_states", self._sym.inputs, [self._jacobian(n) for n in ("E", "J", "Bu")],
                               ["xdot", "x", "u", "w", "p"], ["E", "J", "Bu"])
        return self._get("lin_states", make)

    def lin_winds(self) -> ca.Function:
        """(xdot, x, u, w, p) -> Bw: lin's jacobian in the strip winds (gust inputs)."""
        def make():
            return ca.Function("lin_winds", self._sym.inputs, [self._jacobian("Bw")], ["xdot", "x", "u", "w", "p"],
                               ["Bw"])
        return self._get("lin_winds", make)

    def lin_blocks(self) -> ca.Function:
        """(xdot, x, u, w, p) -> (B_v, B_z, d_v, d_z): the local blocks of the residual's cut form (models with
        exact beams; block_jacobian.py), from which ``lin_from_blocks`` gives lin's (E, J, Bu, Bw)."""
        from .block_jacobian import block_function

        if self._sym.blocks is None:
            raise ValueError("the model has no cut form (no exact beams): its jacobians are lin()")
        return self._get("lin_blocks", lambda: block_function(self._sym))

    def lin_from_blocks(self):
        """lin's (E, J, Bu, Bw) as dense arrays, from lin_blocks by the chain rule of the cuts (block_jacobian.py)."""
        from .block_jacobian import BlockJacobian

        if "lin_from_blocks" not in self._dense:
            s = self._sym
            self._dense["lin_from_blocks"] = BlockJacobian(self.lin_blocks(), tuple(
                int(v.numel()) for v in (s.xdot, s.x, s.u, s.w)))
        return self._dense["lin_from_blocks"]

    def coupling(self) -> ca.Function:
        """(xdot, x, u, w, p) -> (G, H, T, Hu): the aerodynamic parts' open inputs (symbols.py) linearized, G = -d
        residual_open / d open at open = its quasi-steady value (strips: loads per unit circulatory angle of attack
        of each strip), H = d quasi_steady / dx, the values their frequency transfers are taken at (strips: each
        strip's airspeed) and Hu = d quasi_steady / du (the control columns)."""
        def make():
            s = self._sym
            a = s.open_symbols
            if not s.graph.made and forward_clear(s.graph.raw[0], a):
                # without the whole graph's merge (symbols.Merged: 0.3 s of the 20-element exact Goland wing's p-k,
                # which needs no other merged function): G by forward mode on the residual as built, H and Hu in
                # reverse mode on the quasi-steady values merged alone; the same numbers as on the merged graph
                # (forward mode differentiates a repeated subexpression into repeats of one derivative, and the
                # quasi-steady values' merged graph is the same graph whether merged alone or with the rest;
                # tests/test_exact_build.py compares them bit for bit). Where the merge is made already (a run that
                # also marches or takes output jacobians), the merged graph: the same numbers, 0.1 s cheaper
                r_open, qs = s.graph.raw[0], ca.cse(s.graph.raw[2])
            else:
                r_open, qs = s.residual_open, s.quasi_steady
            G = -ca.substitute(ca.jacobian(r_open, a), a, qs)
            H = ca.jacobian(qs, s.x)
            return ca.Function("coupling", s.inputs, [G, H, s.transfer_inputs, ca.jacobian(qs, s.u)],
                               ["xdot", "x", "u", "w", "p"], ["G", "H", "T", "Hu"])
        return self._get("coupling", make)

    def kinetic(self) -> ca.Function:
        """x -> (T, M(q) = d2T/dnu2), nu = [V, omega, qd]: CasADi's Hessian of T, or for a model with exact beams
        (their mass points) ``kinetic_assembled`` (the same matrix up to rounding, built in time linear in the
        elements; CasADi's Hessian costs the cube of them to build). The mode tracker's exact ties, which the
        mass metric's rounding once decided, have a rule of their own (stability/tracking.py _canonical)."""
        if self._sym.mass_points is not None:
            return self.kinetic_assembled()

        def make():
            s = self._sym
            T = s.kinetic_energy
            return ca.Function("kinetic", [s.x], [T, ca.hessian(T, s.velocities)[0]], ["x"], ["T", "M"])
        return self._get("kinetic", make)

    def kinetic_assembled(self) -> ca.Function:
        """x -> (T, M) of a model with exact beams, M assembled from their mass points' velocity maps and the
        Hessian of the rest of T (mass_matrix.py)."""
        from .mass_matrix import mass_matrix_function

        s = self._sym
        if s.mass_points is None:
            raise ValueError("the model has no exact beams: its mass matrix is kinetic()'s Hessian")
        g = self._layout.groups
        return self._get("kinetic_assembled", lambda: mass_matrix_function(
            s.x, s.kinetic_energy, s.kinetic_energy_integrals, s.velocities, np.asarray(g["q"], int),
            np.asarray(g["qd"], int), s.mass_points))

    def kinetic_parametric(self) -> ca.Function:
        """(x, p) -> (T, M): the kinetic energy of a model whose mass points' places are parameters
        (placement.py; PlacedFunctions gives each placed model its own ``kinetic``)."""
        def make():
            s = self._sym
            T = s.kinetic_energy
            return ca.Function("kinetic_parametric", [s.x, s.p], [T, ca.hessian(T, s.velocities)[0]], ["x", "p"],
                               ["T", "M"])
        return self._get("kinetic_parametric", make)

    # ------------------------------------------------------------------ loads and outputs
    def loads(self) -> ca.Function:
        """(xdot, x, u, w, p) -> [F_aero, M_aero, F_thrust, M_thrust, F_gravity, M_gravity] (18), body axes,
        moments about O; the aerodynamic loads include the apparent-mass terms (which need xdot)."""
        def make():
            s = self._sym
            return ca.Function("loads", s.inputs, [s.closed(s.loads_open)], ["xdot", "x", "u", "w", "p"], ["loads"])
        return self._get("loads", make)

    def outputs(self) -> ca.Function:
        """(xdot, x, u, w, p) -> named outputs (Model.output_names): per component tip deflection (m, up +), tip
        twist (rad, nose up +), root shear (N, up +), root bending (N m, tip up +), root torsion (N m, nose
        up +), all relative to its root; load_factor (-(F_aero + F_thrust)_z / W), alpha, beta (rad),
        airspeed (m/s) and altitude (m)."""
        def make():
            s = self._sym
            return ca.Function("outputs", s.inputs, [s.closed(s.outputs_open)], ["xdot", "x", "u", "w", "p"], ["y"])
        return self._get("outputs", make)

    def outputs_as_built(self) -> ca.Function:
        """``outputs`` with the open inputs' closures as built (symbols.Merged; ``residual_as_built``): the same
        numbers, for a caller that only evaluates them (a trim's deflections); ``outputs`` itself where nothing is
        merged."""
        s = self._sym
        if not s.graph.merges:
            return self.outputs()

        def make():
            return ca.Function("outputs", s.inputs, [s.closed_as_built(s.outputs_open)], ["xdot", "x", "u", "w", "p"],
                               ["y"])
        return self._get("outputs_as_built", make)

    def output_jacobians(self) -> ca.Function:
        """(xdot, x, u, w, p) -> (y, dy/dxdot, dy/dx, dy/du, dy/dw): the outputs linearized."""
        def make():
            ins = self._sym.inputs
            y = self.outputs()(*ins)
            return ca.Function("output_jacobians", ins, [y] + [ca.jacobian(y, v) for v in ins[:4]])
        return self._get("output_jacobians", make)

    def parametric_outputs(self) -> ca.Function:
        """(x, xdot, u, w, p) -> the outputs (argument order of the time-marching evaluators)."""
        def make():
            s = self._sym
            y = ca.cse(s.closed(s.outputs_open))  # a third fewer instructions (45-element wings)
            return ca.Function("flexsim_outputs", [s.x, s.xdot, s.u, s.w, s.p], [y])
        return self._get("parametric_outputs", make)

    # ------------------------------------------------------------------ time marching
    def parametric_rhs(self, free: np.ndarray | None = None) -> tuple[ca.Function, np.ndarray]:
        """(x, u, w, p) -> (explicit rows, E_dd, rhs_d) of the ODE and the dynamic rows (explicit_rates with
        pieces): independent of the disturbances and inputs, so one function serves every run of the model."""
        held = None if free is None else tuple(int(i) for i in np.sort(free))
        key = ("parametric_rhs", None if held is None else hashlib.sha256(str(held).encode()).hexdigest()[:16])

        def make():
            s = self._sym
            expl, _, Edd, rhs_d = explicit_rates(self._layout, s.residual, s.xdot, free, pieces=True)
            return ca.Function("flexsim_rhs", [s.x, s.u, s.w, s.p], [expl, Edd, rhs_d])
        return self._get(key, make), dynamic_rows(self._layout, free)

    def beam_nodes(self) -> ca.Function:
        """x -> body-axis positions (3, N) of the element nodes of every exact beam (model order, root to tip
        each, n_elements + 1 per beam)."""
        def make():
            s = self._sym
            return ca.Function("beam_nodes", [s.x], [s.beam_nodes], ["x"], ["nodes"])
        return self._get("beam_nodes", make)

    def section_points(self, points: tuple) -> ca.Function:
        """x -> body-axis positions (3, P) of material points of exact beams, ``points`` a tuple of (component,
        s, delta): span station s and offset delta (3,) from the elastic axis in the component frame (straight
        reference section axes), at root pose x (p(s) + Lambda(s) delta) with the exact section frame and
        elastic-axis point of strain_beam.py eq. (1) and the root's pose on the body or on its parent
        (points.PointMap.section_point; no linearization: the deformed leading and trailing edges a recording
        draws). A node's station gives beam_nodes' position exactly."""
        points = tuple((str(n), float(s), tuple(float(d) for d in delta)) for n, s, delta in points)
        key = ("section_points", hashlib.sha256(repr(points).encode()).hexdigest()[:16])

        def make():
            x = self._sym.x
            r = self._section_points(points)
            return ca.Function("section_points", [x], [r], ["x"], ["r"])
        return self._get(key, make)

    def section_point_jacobians(self, points: tuple) -> ca.Function:
        """x -> (r (3, P), dr/dq (3 P, n_q)) of section_points' points: the positions and their first-order
        change in the elastic coordinates at a (deformed) state, for mode shapes about it."""
        points = tuple((str(n), float(s), tuple(float(d) for d in delta)) for n, s, delta in points)
        key = ("section_point_jacobians", hashlib.sha256(repr(points).encode()).hexdigest()[:16])

        def make():
            x = self._sym.x
            r = self._section_points(points)
            q = self._layout.groups["q"]
            chains = _point_chains(self._structure, points)
            if chains is not None:  # beams fixed on the body: dr/dq is their points' velocity map (mass_matrix.py)
                from .mass_matrix import position_jacobian_function

                return position_jacobian_function(x, r, np.asarray(q, int), chains)
            Jx = ca.jacobian(ca.vec(r), x)
            return ca.Function("section_point_jacobians", [x], [r, Jx[:, q.tolist()]], ["x"], ["r", "dr_dq"])
        return self._get(key, make)

    def dense_section_point_jacobians(self, points: tuple):
        """section_point_jacobians(points) evaluated into dense numpy arrays (evaluate.DenseFunction), made once per
        set of points (a linear model about a deformed state takes them at every linearization)."""
        from .evaluate import DenseFunction

        points = tuple((str(n), float(s), tuple(float(d) for d in delta)) for n, s, delta in points)
        key = ("section_point_jacobians", points)
        if key not in self._dense:
            self._dense[key] = DenseFunction(self.section_point_jacobians(points))
        return self._dense[key]

    def _section_points(self, points: tuple):
        from ..structure.points import PointMap

        st, x, g = self._structure, self._sym.x, self._layout.groups
        pm = PointMap(st, x[g["q"]], x[g["qd"]])
        cols = []
        for name, s, delta in points:
            cols.append(pm.section_point(name, s, delta))
        return ca.horzcat(*cols) if cols else ca.SX(3, 0)

    def wind_positions(self) -> ca.Function:
        """x -> inertial positions R + C_bi^T r_j(q) of the aerodynamic parts' wind points (3, n_wind_points:
        strips, their three-quarter-chord points); on exact beams r_j(q) is the exact deformed position (the
        point's section point, structure/points.py)."""
        def make():
            s = self._sym
            x, g = s.x, self._layout.groups
            return ca.Function("strip_positions", [x], [x[g["R"]] + ca.mtimes(c_bi(x[g["Theta"]]).T, s.wind_points)])
        return self._get("strip_positions", make)

    def wind_body_positions(self) -> ca.Function:
        """x -> body-axis positions r_j(q) of the wind points (3, n_wind_points)."""
        def make():
            s = self._sym
            return ca.Function("strip_r", [s.x], [s.wind_points])
        return self._get("strip_body_positions", make)

    def symbols(self) -> ModelSymbols:
        """The model's symbols and expressions (symbols.py), for building other functions of the same model (the
        simulators' symbolic ODE)."""
        return self._sym


def forward_clear(expr, wrt) -> bool:
    """Whether CasADi's jacobian of ``expr`` in ``wrt`` is clearly taken in forward mode (its test on the colourings
    of the sparsity, FunctionInternal::get_partition, block_jacobian.AD_WEIGHT; not within 10 % of its threshold):
    then it gives the same numbers on a graph with repeated subexpressions as on the merged one."""
    from .block_jacobian import AD_WEIGHT

    if not (expr.numel() and wrt.numel()):
        return False
    sp = ca.jacobian_sparsity(expr, wrt)
    forward, reverse = sp.uni_coloring(sp.T).size2(), sp.T.uni_coloring(sp).size2()
    return 1.1 * AD_WEIGHT * forward < (1 - AD_WEIGHT) * reverse


def _point_chains(structure, points: tuple):
    """section_point_jacobians' points as runs of one exact beam each (mass_matrix.BeamChain), in their order, or
    None if any is on a component that eq. (2) of mass_matrix.py does not take as written (its root on another)."""
    from .mass_matrix import beam_chain

    runs: list[list] = []
    for name, s, delta in points:
        if not runs or runs[-1][0] != name:
            runs.append([name, []])
        runs[-1][1].append((s, delta))
    chains = [beam_chain(structure, name, pts) if structure is not None else None for name, pts in runs]
    return None if not chains or any(c is None for c in chains) else chains


def dynamic_rows(layout: StateLayout, free: np.ndarray | None = None) -> np.ndarray:
    """The rows of the velocities [V, omega, qd] that a run with the states ``free`` marches (all if None)."""
    g = layout.groups
    mask = np.ones(layout.n, bool) if free is None else np.isin(np.arange(layout.n), free)
    dyn = np.concatenate([g["V"], g["omega"], g["qd"]]).astype(int)
    return dyn[mask[dyn]]


def explicit_rates(layout: StateLayout, r, xdot, free: np.ndarray | None = None, pieces: bool = False):
    """xdot = E^-1 f of the residual r (linear in xdot), solving only the dynamic rows. With ``free`` (state
    indices), the other states are held (a restrained or clamped run: their derivatives are zero, except the
    inertial position, which keeps moving with the held body velocity). With ``pieces``: (explicit part,
    dynamic rows, E_dd, rhs_d), for the caller to solve E_dd nu_dot = rhs_d numerically."""
    g = layout.groups
    n = layout.n
    E = ca.jacobian(r, xdot)
    f = -ca.substitute(r, xdot, ca.DM.zeros(n))
    mask = np.ones(n, bool) if free is None else np.isin(np.arange(n), free)
    mask[g["R"]] = True
    kin = np.concatenate([g["R"], g["Theta"], g["q"]]).astype(int)
    kin = kin[mask[kin]]
    dyn = dynamic_rows(layout, free)
    lag = layout.lag.astype(int)
    lag = lag[mask[lag]]
    out = ca.SX.zeros(n)
    out[kin] = f[kin]  # kinematic rows: identity in E
    if lag.size:
        out[lag] = f[lag]  # lag rows: identity in E
    other = np.concatenate([kin, lag])
    if pieces:
        rhs = f[dyn] - ca.mtimes(E[dyn, other], out[other]) if dyn.size else ca.SX(0, 1)
        return out, dyn, E[dyn, dyn], rhs
    if dyn.size:
        rhs = f[dyn] - ca.mtimes(E[dyn, other], out[other])
        out[dyn] = ca.solve(E[dyn, dyn], rhs)
    return out


class PlacedFunctions:
    """The functions of a model whose placement is a parameter (placement.py): those of its family (``shared``, built
    once for every placed model of it: p carries the placement), except the kinetic energy, which is a function of x
    alone, ``kinetic``, at the model's own placement (``p``: a parameter vector whose placement entries are the
    model's; T reads no other entry)."""

    def __init__(self, shared: ModelFunctions, p: np.ndarray):
        self._shared, self._p = shared, np.asarray(p, float)
        self._kinetic = None
        self._dense_kinetic = None

    def kinetic(self) -> ca.Function:
        """x -> (T, M(q)) at this model's placement."""
        if self._kinetic is None:
            x = ca.SX.sym("x", self._shared.symbols().x.numel())
            T, M = self._shared.kinetic_parametric()(x, ca.DM(self._p))
            self._kinetic = ca.Function("kinetic", [x], [T, M], ["x"], ["T", "M"])
        return self._kinetic

    def dense(self, name: str):
        if name != "kinetic":
            return self._shared.dense(name)
        if self._dense_kinetic is None:
            from .evaluate import DenseFunction, Remembered

            self._dense_kinetic = Remembered(DenseFunction(self.kinetic()))  # as ModelFunctions.dense's
        return self._dense_kinetic

    def __getattr__(self, name: str):
        return getattr(self._shared, name)
