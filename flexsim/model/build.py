"""The unified flexible-aircraft model built symbolically with CasADi.

Equations (FORMULATION.md; Meirovitch & Tuzcu 2004; Tuzcu 2008 eqs. 1-9): Lagrange's
equations in quasi-coordinates for the body velocities [V, omega] and ordinary Lagrange
equations for the elastic coordinates q, from the kinetic energy T(q, nu) = 1/2 nu^T M(q) nu
(built from the mass-point integrals of the whole aircraft, so that the rigid/elastic inertial
coupling is kept in full), the strain energy 1/2 q^T K q, the structural damping D and the
generalized forces of gravity, aerodynamics and thrust obtained from the velocity map of
their points of application, (dv/dnu)^T f.

The model is assembled from parts (parts/base.py): the structure parts of its components (flexsim/structure:
their coordinates, stiffness, mass points and the point map), its aerodynamic parts (parts/strips.py) and its force
parts (gravity, propulsion, point loads, slender bodies, body drag), by name (parts/registry.py,
structure/registry.py); every part adds its loads to one Assembly, and the equations are written once from the sums.

The model is an implicit residual, linear in xdot,

    r(xdot, x, u, w, p) = E(x) xdot - f(x, u, w, p) = 0

so that the apparent-mass (non-circulatory) loads, which depend on accelerations, simply add
to E. Rows follow the states: kinematics (Rdot, Thetadot), dynamics (V, omega), qdot = qd,
elastic dynamics, lag states.

Inputs: u controls (names in ``Model.controls``), w the inertial wind velocity at each wind point of the
aerodynamic parts (3 per point, north-east-down, strips: at each strip; gust penetration enters through it), and
p = [rho (kg/m^3), fc (compressibility factor on lift), g (m/s^2), load_scale (the factor on the aircraft
file's point loads, [[point_load]]; unused by a model without them)], then the aerodynamic parts' own parameters
(the vortex lattice: its influence matrix at the operating point's Mach number; ``Model.parameters`` completes a
p of four at a speed and altitude), then, for a model built with a placement (placement.py), the places and shapes of
its placed points (``Model.placement_values``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import casadi as ca
import numpy as np
import scipy.sparse as sp

from ..linear.model import AIRCRAFT_OUTPUTS, COMPONENT_OUTPUTS, UNITS, ModelDescription, Output
from ..linear.states import StateLayout, build_layout
from ..spec.types import AircraftSpec
from ..structure.aircraft import AircraftStructure, MassSet, build_aircraft_structure, mass_set
from ..structure.assembly import ComponentStructure
from ..structure.sections import skew
from ..structure.cuts import GROUPS as CUT_GROUPS
from ..structure.cuts import Cuts
from ..structure.points import PointMap
from .description import describe
from .cache import FunctionCache
from .functions import ModelFunctions
from .kinematics import euler_rates
from .mass_matrix import MassKinematics, beam_chain, mass_kinematics_of
from .options import AeroOptions, lag_name
from .parts import registry
from .parts.base import AERODYNAMIC, EXTERNAL, GRAVITY, INERTIA, AeroPart, Assembly
from .placement import Placed, PlacedMass, Placement
from .symbols import ChainBlocks, Merged, ModelSymbols, OpenInput

PARAMS = ("rho", "fc", "g", "load_scale")
PARAM_DEFAULTS = (1.225, 1.0, 9.80665, 1.0)


def model_parameters(p) -> np.ndarray:
    """p = [rho, fc, g, load_scale] as a float array; a shorter p (the three parameters of models before point
    loads) is completed by the defaults (load_scale 1)."""
    p = np.asarray(p, float).ravel()
    if p.size > len(PARAMS):
        raise ValueError(f"the model has {len(PARAMS)} parameters {PARAMS} (got {p.size})")
    return np.concatenate([p, PARAM_DEFAULTS[p.size:]])


@dataclass(eq=False)
class Model:
    """A built model: its symbols (``symbols``), the layout, the parts and the numbers they came from, and the typed
    description every linear model of it carries (``description``); its CasADi functions (``functions``) are kept by
    the run context that built it (``cache``: cache.py)."""

    spec: AircraftSpec
    options: AeroOptions
    layout: StateLayout
    controls: list[str]
    structure: AircraftStructure
    aero_parts: tuple[AeroPart, ...]
    n_wind: int
    symbols: ModelSymbols = field(repr=False)
    cache: FunctionCache = field(repr=False)
    output_names: list[str] = field(default_factory=list)
    outputs: list[Output] = field(default_factory=list)  # what each output is (same order as output_names)
    wind_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))  # undeformed, body axes
    description: ModelDescription | None = None
    # the points whose place is a parameter (placement.py; None: every place a number) and their values for
    # ``spec``, the last entries of p (``parameters``); models of one placement share their symbols and functions
    placement: Placement | None = None
    placement_values: np.ndarray = field(default_factory=lambda: np.zeros(0))
    _range_checks: list | None = field(default=None, init=False, repr=False)
    views: dict = field(default_factory=dict, init=False, repr=False)  # linearize.model_view's, by view
    # validity.state_problems' last state (its bytes and the deflection fraction) and what it found
    last_state_check: tuple | None = field(default=None, init=False, repr=False)

    def range_checks(self) -> list:
        """(coordinate columns, RangeCheck) of each component with coordinates: its structure part's range
        (model/validity.py), made once per model."""
        if self._range_checks is None:
            self._range_checks = [(self.structure.cols(cs.component.name), cs.part.range_check(cs.component))
                                  for cs in self.structures if self.structure.component(cs.component.name).n]
        return self._range_checks

    @property
    def functions(self) -> ModelFunctions:
        """Its CasADi functions, built on first use and kept by its run context (``cache``)."""
        return self.cache.functions(self)

    @property
    def structures(self) -> list[ComponentStructure]:
        return self.structure.components

    @property
    def n_x(self) -> int:
        return self.layout.n

    @property
    def n_wind_points(self) -> int:
        return self.n_wind // 3

    @property
    def n_p(self) -> int:
        """The size of its parameter vector p: rho, fc, g, load_scale, then its aerodynamic parts' own, then its
        placement's."""
        return len(PARAMS) + sum(part.n_parameters for part in self.aero_parts) + self.placement_values.size

    def mach(self, speed: float, altitude: float) -> float:
        """The Mach number its panel methods take at true airspeed ``speed`` and ``altitude`` (standard
        atmosphere): 0 (incompressible) when the aircraft's [compressibility] model is 'none', as for strips."""
        if self.spec.compressibility.model == "none":
            return 0.0
        from ..atmosphere import speed_of_sound

        return float(speed) / float(speed_of_sound(altitude))

    def parameters(self, p, speed: float | None = None, altitude: float = 0.0) -> np.ndarray:
        """The whole parameter vector: ``p`` = [rho, fc, g, load_scale] (shorter: completed by the defaults; or
        already whole) followed by its aerodynamic parts' own parameters at the Mach number of ``speed`` and
        ``altitude`` (needed only by a model whose parts have parameters)."""
        p = np.asarray(p, float).ravel()
        if p.size == self.n_p and p.size >= len(PARAMS):
            return p
        base = model_parameters(p)
        own = [part for part in self.aero_parts if part.n_parameters]
        if not own:
            return np.concatenate([base, self.placement_values]) if self.placement_values.size else base
        if speed is None:
            raise ValueError("the parameters of a model with panel aerodynamics need the airspeed")
        mach = self.mach(speed, altitude)
        return np.concatenate([base, *[part.parameters(mach) for part in own], self.placement_values])

    @property
    def apparent_mass(self) -> bool:
        return self.options.apparent_mass

    @property
    def aero_model(self) -> str:
        """What its aerodynamic parts are ('quasi-steady', 'jones' or 'peters<N>' for strips)."""
        return " + ".join(part.aero_model for part in self.aero_parts) or "none"

    @property
    def quasi_steady(self) -> bool:
        """No aerodynamic part has states of its own (the frequency-domain methods take such models)."""
        return not any(sum(part.lag_states.values()) for part in self.aero_parts)

    # the strips' numbers (the strip part's, if the model has it)
    @property
    def strips(self) -> list:
        return [s for part in self.aero_parts for s in getattr(part, "strips", [])]

    @property
    def n_strips(self) -> int:
        return int(sum(s.n for s in self.strips))

    @property
    def strip_owner(self) -> np.ndarray:
        """The component index of every strip."""
        return np.concatenate([part.owner for part in self.aero_parts if hasattr(part, "owner")] or
                              [np.zeros(0, int)])

    def component_structure(self, name: str) -> ComponentStructure:
        return self.structure.component(name)


def _dm(a) -> ca.DM:
    """Numbers as a CasADi constant with exact zeros removed (they are structural: block-sparse
    couplings between components), which keeps the symbolic expressions small. A matrix is made from its
    nonzeros (column by column, as ``ca.sparsify(ca.DM(a))`` keeps them: the same constant), not through a
    dense DM (the mass integrals' n_q x n_q blocks: a second at 45 elements per wing)."""
    a = np.asarray(a, dtype=float)
    if a.ndim != 2:
        return ca.sparsify(ca.DM(a))
    c = sp.csc_matrix(a)
    c.eliminate_zeros()
    c.sort_indices()
    return ca.DM(ca.Sparsity(a.shape[0], a.shape[1], c.indptr.tolist(), c.indices.tolist()), c.data)


def kinetic_energy(ms: MassSet, V, w, q, qd, placed: tuple[PlacedMass, ...] = ()):
    """T = 1/2 sum m |V + omega x (a + B q) + B qd|^2 + 1/2 sum (omega + R qd)^T J (omega + R qd), from
    the integrals of the mass set, plus the same sum over the mass points ``placed`` by parameters (placement.py);
    also returns the first moment sum m r."""
    T, r_m = _fixed_energy(ms, V, w, q, qd)
    for pt in placed:  # one point's terms (their sum over the fixed points are the integrals below)
        n = q.numel()
        r = pt.a + ca.mtimes(pt.B, q) if n else pt.a
        v = V + ca.cross(w, r) + (ca.mtimes(pt.B, qd) if n else 0)
        om = w + ca.mtimes(pt.R, qd) if n else w
        T += 0.5 * pt.m * ca.dot(v, v) + 0.5 * ca.bilin(_dm(pt.J), om, om)
        r_m += pt.m * r
    return T, r_m


def _fixed_energy(ms: MassSet, V, w, q, qd):
    m, a, B, R, J = ms.m, ms.a, ms.B, ms.R, ms.J
    n = B.shape[2]
    if not m.size:  # every mass on exact beams (points.py)
        return ca.SX(0), ca.SX.zeros(3)
    s1 = m @ a
    Ma = np.einsum("p,pan->an", m, B)
    r_m = _dm(s1) + (ca.mtimes(_dm(Ma), q) if n else 0)
    P0 = np.einsum("p,pa,pb->ab", m, a, a)
    Jt = J.sum(axis=0)
    T = 0.5 * m.sum() * ca.dot(V, V) + ca.dot(V, ca.cross(w, r_m))
    if not n:
        P = _dm(P0)
        return T + 0.5 * ca.bilin(ca.trace(P) * ca.DM.eye(3) - P + _dm(Jt), w, w), r_m
    # the integrals over the columns of q that move these points only (an exact beam's are zero here: its mass
    # points are its own), placed among zeros: the same numbers without the n_q^2 work
    act = np.flatnonzero(np.any(B != 0.0, axis=(0, 1)) | np.any(R != 0.0, axis=(0, 1)))
    Bc, Rc = np.ascontiguousarray(B[:, :, act]), np.ascontiguousarray(R[:, :, act])  # their layout (einsum's order)
    La, N = np.zeros((3, 3, n)), np.zeros((3, 3, n, n))
    Cx, JR, RJR = np.zeros((3, n)), np.zeros((3, n)), np.zeros((n, n))
    La[:, :, act] = np.einsum("p,pa,pbn->abn", m, a, Bc)
    N[np.ix_(range(3), range(3), act, act)] = np.einsum("p,pan,pbm->abnm", m, Bc, Bc)
    Cx[:, act] = np.einsum("p,pab,pbn->an", m, np.array([skew(ai) for ai in a]), Bc)
    JR[:, act] = np.einsum("pab,pbn->an", J, Rc)
    RJR[np.ix_(act, act)] = np.einsum("pan,pab,pbm->nm", Rc, J, Rc)
    Nd = [[_dm(N[i, j]) for j in range(3)] for i in range(3)]
    Lq = ca.horzcat(*[ca.vertcat(*[ca.dot(_dm(La[i, j]), q) for i in range(3)]) for j in range(3)])
    Pqq = ca.horzcat(*[ca.vertcat(*[ca.bilin(Nd[i][j], q, q) for i in range(3)]) for j in range(3)])
    P = _dm(P0) + Lq + Lq.T + Pqq
    Ip = ca.trace(P) * ca.DM.eye(3) - P
    h = ca.vertcat(ca.bilin(Nd[1][2] - Nd[2][1], q, qd), ca.bilin(Nd[2][0] - Nd[0][2], q, qd),
                   ca.bilin(Nd[0][1] - Nd[1][0], q, qd))
    Mqq = _dm(N[0, 0] + N[1, 1] + N[2, 2] + RJR)
    T += 0.5 * ca.bilin(Ip + _dm(Jt), w, w) + ca.dot(V, ca.mtimes(_dm(Ma), qd))
    T += ca.dot(w, ca.mtimes(_dm(Cx + JR), qd) + h) + 0.5 * ca.bilin(Mqq, qd, qd)
    return T, r_m


def control_names(spec: AircraftSpec) -> list[str]:
    return spec.control_inputs()


def build_model(spec: AircraftSpec, aero: str = "QS", n_peters: int = 6, apparent_mass: bool = True,
                theory: str = "strip", cache: FunctionCache | None = None, *, unsteady: str = "jones",
                fit=None, placement: Placement | None = None) -> Model:
    """Build the model of ``spec`` from its parts: the structure parts of its components, the aerodynamic part
    ``theory`` (strips) and the force parts that apply; its functions are kept by ``cache`` (a run context; None: a
    cache of its own). ``aero`` as a scenario step's: "QS" (quasi-steady) or "US" (unsteady: the finite-state lag
    model ``unsteady``, "jones" or "peters" with ``n_peters`` states); a lag model's name ('qs', 'jones',
    'peters', the spelling before issue 24) is read too. ``fit``: the doublet lattice's pressures fitted about an
    equilibrium (linear/panel_fit.py PanelFit: a time run's model, parts/fitted_lattice.py). ``placement``: the
    points whose place is a parameter (placement.py; ``placed_model`` gives the model of one aircraft from it)."""
    options = AeroOptions(lag_name(aero, unsteady), n_peters, apparent_mass, theory, fit)
    if placement is not None and not (placement and placement.placeable(spec)):
        raise ValueError(f"{placement} cannot place the points of {spec.name!r} by parameters (placement.py)")
    st = build_aircraft_structure(spec)
    aero_parts = registry.aero_parts(spec, st, options)
    layout = build_layout([(cs.component.name, cs.dofs) for cs in st.components],
                          [(part.key, part.lag_states) for part in aero_parts])
    controls = control_names(spec)
    n_points = sum(part.n_wind_points for part in aero_parts)
    offsets, k = {}, 0
    for part in aero_parts:
        offsets[part.key] = k
        k += part.n_wind_points
    p_offsets, k_p = {}, len(PARAMS)
    for part in aero_parts:
        p_offsets[part.key] = k_p
        k_p += part.n_parameters
    k_placed = k_p  # the placement's parameters follow the parts' own
    k_p += placement.size(st) if placement is not None else 0

    x = ca.SX.sym("x", layout.n)
    xdot = ca.SX.sym("xdot", layout.n)
    u = ca.SX.sym("u", len(controls))
    wind = ca.SX.sym("w", 3 * n_points)
    p = ca.SX.sym("p", k_p)
    g = layout.groups
    V, w = x[g["V"]], x[g["omega"]]
    q, qd = x[g["q"]], x[g["qd"]]

    # ---------- kinetic energy (the structure parts) ----------
    # parts with linear kinematics (modal beams) and the rigid body: the closed-form integrals of their mass
    # points; the others (exact beams): the sum over their mass points on their own kinematics, and their inertia
    # in the residual in Kane's form, as d'Alembert loads (structure/exact_beam.py)
    own = [ci for ci, cs in enumerate(st.components) if not cs.part.linear_kinematics]
    pm = PointMap(st, q, qd, Cuts() if own else None)  # exact beams: their recursions cut at the nodes (cuts.py)
    ms_all = mass_set(st)
    ms = _linear_part(ms_all, own)
    placed = Placed()
    if placement is not None:  # the placed points: out of the integrals, their own terms from p (placement.py)
        ms, placed = placement.fixed(ms), placement.expand(st, p[k_placed:], q)
    T_modal, first_moment = kinetic_energy(ms, V, w, q, qd, placed.masses)
    T = T_modal + sum((st.components[ci].part.kinetic_energy(pm, st.components[ci].component.name, V, w)
                       for ci in own), 0)
    # the same sum's terms point by point, for the mass matrix (mass_matrix.py; the placed points are in T_modal)
    mk_terms = [st.components[ci].part.mass_kinematics(pm, st.components[ci].component.name) for ci in own]
    m_own, J_own, groups_own, mk_exprs = mass_kinematics_of(mk_terms)
    mk_chains = tuple(beam_chain(st, st.components[ci].component.name, [(key[1], key[2:5]) for *_, key in terms])
                      for ci, terms in zip(own, mk_terms) if terms)
    a = Assembly(spec, st, layout, controls, x, xdot, u, wind, p, pm, ms, first_moment, n_points,
                 wind_offsets=offsets, parameter_offsets=p_offsets, placed=placed)
    inertia = a.loads[INERTIA]  # gravity and d'Alembert loads of those parts' mass points
    for ci in own:
        cs = st.components[ci]
        cs.part.inertia(pm, cs.component.name, ci, V, w, xdot[g["V"]], xdot[g["omega"]], a.g_b, inertia)

    # ---------- the aerodynamic parts, then the force parts ----------
    built = [part.build(a) for part in aero_parts]
    for part in registry.force_parts(spec):
        part.build(a)

    # ---------- Lagrange's equations in quasi-coordinates ----------
    # (T_modal: the parts with linear kinematics and the rigid body; the others' inertia is in ``inertia``)
    gravity, loads = a.loads[GRAVITY], a.loads[AERODYNAMIC]
    external = [a.loads[kind] for kind in EXTERNAL if kind in a.loads]  # propulsion (always), point loads
    nu = ca.vertcat(V, w, qd)
    pnu = ca.gradient(T_modal, nu)
    pV, pw = pnu[0:3], pnu[3:6]
    dp = ca.jtimes(pnu, x, xdot)
    F = gravity.F + loads.F + sum((e.F for e in external[1:]), external[0].F) + inertia.F
    M = gravity.M + loads.M + sum((e.M for e in external[1:]), external[0].M) + inertia.M
    Th = x[g["Theta"]]
    rows = [
        xdot[g["R"]] - ca.mtimes(a.Cbi.T, V),
        xdot[g["Theta"]] - euler_rates(Th, w),
        dp[0:3] + ca.cross(w, pV) - F,
        dp[3:6] + ca.cross(V, pV) + ca.cross(w, pw) - M,
    ]
    if st.n_q:
        K = _dm(_blockdiag([cs.K for cs in st.components]))
        D = _dm(_blockdiag([cs.D for cs in st.components]))
        Qx = gravity.Q + loads.Q + sum((e.Q for e in external[1:]), external[0].Q) + inertia.Q
        rows += [xdot[g["q"]] - qd, dp[6:] - ca.gradient(T_modal, q) + ca.mtimes(K, q) + ca.mtimes(D, qd) - Qx]
    r_core = ca.vertcat(*rows, *[row for b in built for row in b.rows])
    outputs, out_exprs = _outputs(a, [loads, *external], float(ms_all.m.sum()))
    load_vec = ca.vertcat(loads.F, loads.M, external[0].F, external[0].M, gravity.F + inertia.F,
                          gravity.M + inertia.M)
    out_all = ca.vertcat(*out_exprs)
    opened = [(part, b) for part, b in zip(aero_parts, built) if b.open_symbol is not None and b.open_symbol.numel()]
    alpha_qs = ca.vertcat(*[b.quasi_steady for _, b in opened]) if opened else ca.SX(0, 1)
    U_all = ca.vertcat(*[b.transfer_inputs for _, b in opened]) if opened else ca.SX(0, 1)
    strip_r = [r for b in built for r in b.wind_points]
    nodes = [p_k for cs in st.components for p_k in pm.body_nodes(cs.component.name)]
    nodes_all = ca.horzcat(*nodes) if nodes else ca.SX(3, 0)
    holders, rates = pm.finish(xdot[g["qd"]])
    z_cut, z_def, z_sizes = pm.cuts.ordered() if pm.cuts is not None else (ca.SX(0, 1), ca.SX(0, 1), ())
    strip_all = ca.horzcat(*strip_r) if strip_r else ca.SX(3, 0)
    if holders.numel():  # the exact beams' rates, all at once (points.py)
        r_core, alpha_qs, U_all, T, out_all, load_vec, strip_all, z_def = ca.substitute(
            [r_core, alpha_qs, U_all, T, out_all, load_vec, strip_all, z_def], [holders], [rates])
        mk_exprs = ca.substitute(mk_exprs, [holders], [rates])
    alpha_eff = ca.vertcat(*[b.open_symbol for _, b in opened]) if opened else ca.SX(0, 1)
    blocks = None
    if z_cut.numel():  # the local form r = B(x, z), z = d(x, z) (cuts.py), closed; then z eliminated in order
        aeff_z = _closure(opened, alpha_qs, x, layout)
        r_z, d_z = ((ca.substitute(e, alpha_eff, aeff_z) for e in (r_core, z_def)) if opened else (r_core, z_def))
        z_val, (r_core, alpha_qs, U_all, T, out_all, load_vec, strip_all, nodes_all) = ca.substitute_inplace(
            [z_cut], [z_def], [r_core, alpha_qs, U_all, T, out_all, load_vec, strip_all, nodes_all], False)
        blocks = ChainBlocks(z_cut, d_z, r_z, z_val[0], dict(zip(CUT_GROUPS, z_sizes)), pm.cuts.units(),
                             _residual_units(st, r_z.numel(), len(rows), [b.rows for b in built]))
        mk_exprs = ca.substitute(mk_exprs, [z_cut], [z_val[0]])  # (apart: the lists above as before)
    strip_r = [strip_all[:, i] for i in range(strip_all.shape[1])]
    # each open input's closure (strips: alpha_eff = C z + D alpha_qs by the lag states, or alpha_qs)
    aeff = _closure(opened, alpha_qs, x, layout)
    r_closed = ca.substitute(r_core, alpha_eff, aeff) if opened else r_core
    # one graph for the repeated subexpressions the substitution leaves (exact beams' chains), made when a function
    # first reads it (symbols.Merged)
    graph = Merged([r_core, r_closed, alpha_qs, aeff], merge=bool(holders.numel()))
    if blocks is not None:  # the cut values as the closed model has them (the resultants read alpha_eff); only
        # evaluated, never differentiated (block_jacobian.py), so its repeated subexpressions are left (ca.cse would
        # cost more to build than they cost to evaluate, and gives the same numbers)
        blocks = replace(blocks, values=ca.substitute(blocks.values, alpha_eff, aeff) if opened else blocks.values)

    open_inputs, at, at_t = [], 0, 0
    for part, b in opened:
        m, mt = b.open_symbol.numel(), b.transfer_inputs.numel()
        one = len(opened) == 1
        open_inputs.append(OpenInput(part.key, b.open_symbol, graph, slice(None) if one else slice(at, at + m),
                                     U_all if one else U_all[at_t:at_t + mt]))
        at, at_t = at + m, at_t + mt
    mass = MassKinematics(m_own, J_own, groups_own, mk_chains, *mk_exprs) if groups_own else None
    sym = ModelSymbols(xdot, x, u, wind, p, graph, T, nu, out_all, load_vec,
                       ca.horzcat(*strip_r) if strip_r else ca.SX(3, 0), nodes_all, tuple(open_inputs), blocks,
                       T_modal, mass)
    model = Model(
        spec=spec, options=options, layout=layout, controls=controls, structure=st, aero_parts=tuple(aero_parts),
        n_wind=3 * n_points, symbols=sym, cache=cache if cache is not None else FunctionCache(),
        output_names=[o.name for o in outputs], outputs=outputs,
        wind_points=np.concatenate([part.wind_points for part in aero_parts] or [np.zeros((0, 3))]),
        placement=placement, placement_values=placement.values(st) if placement is not None else np.zeros(0),
    )
    model.description = describe(model)
    return model


def placed_model(family: Model, spec: AircraftSpec) -> Model:
    """The model of ``spec`` from ``family``, a model built with a placement (build_model's ``placement``) for an
    aircraft that differs from ``spec`` only in the places of that placement's points (Placement.key): its
    symbols, functions, layout and aerodynamic parts are the family's; its structure, description and placement
    values (the last entries of p) are ``spec``'s."""
    placement = family.placement
    if placement is None or placement.key(spec) != placement.key(family.spec):
        raise ValueError(f"{spec.name!r} differs from the placed model's aircraft beyond the places of {placement}")
    st = build_aircraft_structure(spec)
    model = replace(family, spec=spec, structure=st, placement_values=placement.values(st), description=None)
    model.description = describe(model)
    return model


def _residual_units(st, n_rows: int, n_core: int, aero_rows: list) -> tuple[int, ...]:
    """Each residual row's unit (symbols.ChainBlocks.residual_units): the generalized forces of one element of an
    exact beam (its part's dof_elements), the rows of one entry of an aerodynamic part's own rows (a strip's lag
    equations); -1 the others. The residual's rows: R, Theta, F, M (3 each), q and qd (n_q each, with elastic
    coordinates: ``n_core`` the blocks of these), then the parts' rows in order."""
    if n_core != (6 if st.n_q else 4):
        raise ValueError("residual units: the residual's blocks are not R, Theta, F, M, q, qd")
    units, n_units = np.full(n_rows, -1, dtype=np.int64), 0
    if st.n_q:
        qd0, cols = 12 + st.n_q, np.arange(st.n_q)
        for cs in st.components:
            el = cs.part.dof_elements(cs.component)
            if el is not None:
                units[qd0 + cols[st.cols(cs.component.name)]] = n_units + np.asarray(el)
                n_units += int(np.max(el, initial=-1)) + 1
    at = 12 + (2 * st.n_q if st.n_q else 0)
    for rows in aero_rows:
        for row in rows:
            units[at:at + row.numel()] = n_units
            n_units += 1
            at += row.numel()
    if at != n_rows:
        raise ValueError("residual units: the rows do not add up")
    return tuple(units.tolist())


def _closure(opened, alpha_qs, x, layout):
    """Each open input's closure (strips: alpha_eff = C z + D alpha_qs by the lag states, or alpha_qs)."""
    pieces, at = [], 0
    for part, b in opened:
        m = b.open_symbol.numel()
        pieces.append(part.close(alpha_qs[at:at + m] if len(opened) > 1 else alpha_qs, x, layout))
        at += m
    return ca.vertcat(*pieces) if opened else ca.SX(0, 1)


def _blockdiag(mats):
    n = sum(m.shape[0] for m in mats)
    out = np.zeros((n, n))
    i = 0
    for m in mats:
        out[i : i + m.shape[0], i : i + m.shape[0]] = m
        i += m.shape[0]
    return out


def _linear_part(ms: MassSet, own: list[int]) -> MassSet:
    """The mass points of the components with linear kinematics and of the rigid body (the components ``own``,
    whose parts sum their kinetic energy themselves, left out)."""
    keep = ~np.isin(ms.owner, own)
    return MassSet(*(getattr(ms, f)[keep] for f in MassSet.__dataclass_fields__))


def _outputs(a: Assembly, load_sets, total_mass: float):
    """Output names and expressions (see Model.outputs). Root loads of a component and everything attached
    to it: external loads plus gravity plus the inertial loads, the latter from the subtree's linear and angular
    momenta P = dT_S/dV, H = dT_S/domega (T_S its kinetic energy): F_in = -(Pdot + omega x P),
    M_in,O = -(Hdot + omega x H + V x P); moments are taken about the root point."""
    st, x, xdot, layout, ms, g_b = a.structure, a.x, a.xdot, a.layout, a.mass, a.g_b
    V, w, q, qd, pm, inertia = a.V, a.omega, a.q, a.qd, a.points, a.loads[INERTIA]
    names, exprs = [], []
    n = st.n_q
    for ci, cs in enumerate(st.components):
        c = cs.component
        qc = x[layout.component_q[c.name]]
        up = cs.up_sign * np.array([0.0, 0.0, 1.0])
        tip_d, tip_t = cs.part.tip_motion(pm, cs, qc)  # along the unloaded up direction; twist nose up
        sub = set(st.subtree(c.name))
        r0 = pm.at(c.name, 0.0).r if n else _dm(cs.root)
        pick = np.flatnonzero(np.isin(ms.owner, list(sub)))
        part = MassSet(*(getattr(ms, f)[pick] for f in MassSet.__dataclass_fields__))
        placed = tuple(pt for pt in a.placed.masses if pt.owner in sub)  # placement.py
        Ts, first = kinetic_energy(part, V, w, q, qd, placed)
        P, H = ca.gradient(Ts, V), ca.gradient(Ts, w)
        mass = float(part.m.sum()) + sum(pt.m for pt in placed) if placed else float(part.m.sum())
        F = mass * g_b - (ca.jtimes(P, x, xdot) + ca.cross(w, P))
        M = ca.cross(first, g_b) - (ca.jtimes(H, x, xdot) + ca.cross(w, H) + ca.cross(V, P))
        for ld in load_sets + [inertia]:  # inertia: the exact beams' gravity and d'Alembert loads
            for owner, f, rm in ld.items:
                if owner in sub:
                    if f is None:
                        M += rm
                    else:
                        F += f
                        M += ca.cross(rm, f)
        M = M - ca.cross(r0, F)
        e1 = _dm(cs.frame[:, 0])
        u_b = _dm(cs.frame @ up)
        names += [Output(f"{c.name}.{k}", k, UNITS[k], c.name, c.kind) for k in COMPONENT_OUTPUTS]
        exprs += [tip_d, tip_t, ca.dot(F, u_b), ca.dot(M, ca.cross(e1, u_b)), ca.dot(M, ca.cross(_dm(cs.frame[:, 1]), u_b))]
    ext = sum((ld.F for ld in load_sets), ca.SX.zeros(3))
    weight = total_mass * ca.norm_2(g_b)
    va = V - a.mean_wind_body()
    names += [Output(k, k, UNITS[k]) for k in AIRCRAFT_OUTPUTS]
    speed = ca.sqrt(ca.dot(va, va) + 1e-6)
    exprs += [ca.if_else(weight > 0, -ext[2] / ca.fmax(weight, 1e-300), 0.0), ca.atan2(va[2], va[0]),
              ca.asin(va[1] / speed), speed, -x[layout.groups["R"]][2]]
    return names, exprs
