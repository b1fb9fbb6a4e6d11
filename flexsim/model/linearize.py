"""Linear models of a built model at an equilibrium (Tuzcu 2008 sec. 3, first-order equations).

E, J, B_u, B_w are the exact CasADi jacobians of the implicit residual r(xdot, x, u, w, p) at the equilibrium,
the output matrices those of the output function; a view (flexsim.linear.views) keeps its rows and columns.
The mass metric is built from the kinetic-energy Hessian M(q0) = d2T/dnu2 at the equilibrium
(flexsim.linear.model.state_metric).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Callable

import numpy as np

from ..errors import AnalysisError, NotAvailable, NotConverged, failure_text
from ..linear.model import AeroCoupling, LinearModel, OperatingPoint, state_metric
from ..linear.panel_fit import PanelFit, panel_fit
from ..linear.rfa_model import with_rational_fit
from ..linear.views import View, ViewStructure, restrict, view_structure
from .build import Model
from .description import deformed_component_shapes
from .fitted import fitted_model, fitted_parameters
from .validity import check_state


def equilibrium_rates(model: Model, x0: np.ndarray) -> np.ndarray:
    """xdot at a steady (or quasi-steady) flight state: the position and the attitude move,
    Rdot = C_bi^T V and Thetadot = E(Theta) omega (Etkin eqs. 4.4, 4.5); velocities, elastic and lag states
    are steady."""
    lay = model.layout
    xd = np.zeros(lay.n)
    phi, th, psi = x0[lay.groups["Theta"]]
    p, q, r = x0[lay.groups["omega"]]
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(th), np.sin(th), np.cos(psi), np.sin(psi)
    C = np.array([[ct * cp, ct * sp, -st],
                  [sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct],
                  [cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct]])
    xd[lay.groups["R"]] = C.T @ x0[lay.groups["V"]]
    xd[lay.groups["Theta"]] = [p + (q * sf + r * cf) * st / ct, q * cf - r * sf, (q * sf + r * cf) / ct]
    return xd


def point_at(model: Model, x, u=None, w=None, p=(1.225, 1.0, 9.80665), altitude: float = 0.0) -> OperatingPoint:
    """An operating point from arrays (the state x, controls u, strip winds w, parameters p = [rho, fc, g,
    load_scale]; load_scale 1 if p has three; a model's parts' own parameters at the speed of x and ``altitude``
    follow, Model.parameters)."""
    x = np.asarray(x, float)
    u = np.zeros(len(model.controls)) if u is None else np.asarray(u, float)
    w = np.zeros(model.n_wind) if w is None else np.asarray(w, float)
    speed = float(np.linalg.norm(x[model.layout.groups["V"]]))
    return OperatingPoint(x, u, w, model.parameters(p, speed, altitude), equilibrium_rates(model, x), speed,
                          altitude, None, None, model.functions.dense("kinetic")(x)[1])


def operating_point(model: Model, eq) -> OperatingPoint:
    """The operating point of an equilibrium (clamped or free-flight trim)."""
    x = np.asarray(eq.x, float)
    trim = None
    if getattr(eq, "unknowns", None) is not None:
        trim = {**eq.unknowns, "converged": bool(eq.converged)}
    V = x[model.layout.groups["V"]]
    M = model.functions.dense("kinetic")(x)[1]
    return OperatingPoint(x, np.asarray(eq.u, float), np.asarray(eq.w, float), np.asarray(eq.p, float),
                          equilibrium_rates(model, x), float(getattr(eq, "speed", np.linalg.norm(V))),
                          float(getattr(eq, "altitude", 0.0)), trim, None, M, getattr(eq, "fixed_mach", None))


def aero_couplings(model: Model, point: OperatingPoint) -> tuple[AeroCoupling, ...]:
    """The couplings of the model's aerodynamic parts at ``point``: each part's G and H (functions.coupling: its open
    input linearized) with its frequency transfer at the values of its transfer inputs there and the point itself
    (its speed, density, altitude: a panel method's Mach number; strips: Theodorsen's C(k_j) at each strip's
    airspeed)."""
    args = (point.xdot, point.x, point.u, point.w, point.p)
    if not model.quasi_steady:
        raise ValueError("the aerodynamic couplings (p-k, V-g) are taken on the quasi-steady model (aero = 'qs')")
    for part in model.aero_parts:
        if not part.frequency_domain:
            raise NotAvailable(f"aero_theory = {part.key!r} has no frequency-domain operator for p-k and V-g: they "
                               "take aero_theory = 'dlm' (the doublet lattice's Q(k, M)); the p method is "
                               "quasi-steady with it")
    G, H, T, Hu = model.functions.dense("coupling")(*args)
    T = T.ravel()
    out, at, at_t = [], 0, 0
    for o in model.functions.symbols().open_inputs:
        part = next(pt for pt in model.aero_parts if pt.key == o.part)
        m, mt = o.size, int(o.transfer_inputs.numel())
        out.append(AeroCoupling(G[:, at:at + m], H[at:at + m], part.transfer(T[at_t:at_t + mt], point),
                                Hu[at:at + m]))
        at, at_t = at + m, at_t + mt
    return tuple(out)


def full_linear_model(model: Model, eq, *, outputs: bool = True, circulatory: bool = False,
                      winds: bool = True) -> LinearModel:
    """The linear model of every state at ``eq`` (a clamped equilibrium, a trim or an OperatingPoint), before
    any view: what a view restricts, and what the time marching of a restrained run takes its rows from.
    ``winds``: with the strip winds' input columns B_w, D_w (without: none, LinearModel.has_winds False; their
    jacobian is then never built)."""
    point = eq if isinstance(eq, OperatingPoint) else operating_point(model, eq)
    fn = model.functions
    args = (point.xdot, point.x, point.u, point.w, point.p)
    n = model.layout.n
    if winds:
        E, J, Bu, Bw = fn.dense("lin")(*args)
    else:
        E, J, Bu = fn.dense("lin_states")(*args)
        Bw = np.zeros((n, 0))
    nu, nw = Bu.shape[1], Bw.shape[1]
    if outputs:
        y0, Cxd, Cx, Du, Dw = fn.dense("output_jacobians")(*args)
        Dw = Dw[:, :nw]
        point = replace(point, y=y0.ravel())
    else:
        Cx, Cxd, Du, Dw = np.zeros((0, n)), np.zeros((0, n)), np.zeros((0, nu)), np.zeros((0, nw))
    couplings = aero_couplings(model, point) if circulatory else None
    desc = model.description
    st = model.structure
    if st.nonlinear and (np.any(point.x[model.layout.groups["q"]] != 0) or st.curved):
        # mode shapes about the bent (or curved) beams (nonlinear kinematics), in their deformed section axes
        desc = replace(desc, shapes=deformed_component_shapes(model, point.x))
    return LinearModel(View("UA"), desc, point, E, J, Bu, Bw, Cx, Cxd, Du, Dw, np.arange(n),
                       tuple(model.layout.names), state_metric(model.layout, point.mass_matrix), None,
                       model.description.mirror, None, couplings)


def linearize(model: Model, eq, view: View | str | ViewStructure = "UA", *, outputs: bool = True,
              circulatory: bool = False, winds: bool = True) -> LinearModel:
    """The linear model of ``model`` at the equilibrium ``eq`` (a clamped equilibrium or a trim, or an
    OperatingPoint) in ``view``; ``outputs``: with the output matrices; ``circulatory``: with the aerodynamic
    parts' couplings for p-k and V-g (quasi-steady models only); ``winds``: with the strip winds' input columns
    (full_linear_model)."""
    vs = view if isinstance(view, ViewStructure) else model_view(model, View.parse(view))
    point = eq if isinstance(eq, OperatingPoint) else operating_point(model, eq)
    check_state(model, point.x)  # exact beams' element rotations, modal deflections (model/validity.py)
    lin = restrict(full_linear_model(model, point, outputs=outputs, circulatory=circulatory, winds=winds),
                   vs.view, vs)
    if not (np.all(np.isfinite(lin.E)) and np.all(np.isfinite(lin.J))):
        raise AnalysisError(f"the linear model of {vs.view} at V = {lin.point.speed:.6g} m/s is not finite")
    return lin


def model_view(model: Model, view: View) -> ViewStructure:
    """view_structure of the model's description, made once per model and view (its mirror blocks cost tens of
    milliseconds on a model of a thousand states)."""
    held = model.views.get(view)
    if held is None or held[0] is not model.description:
        held = model.views[view] = (model.description, view_structure(model.description, view))
    return held[1]


def needs_fit(model: Model) -> bool:
    """Whether an aerodynamic part of the model holds its loads outside the state-space residual (the doublet
    lattice: ``AeroPart.loads_in_residual`` False), so that its state space needs their rational-function fit."""
    return any(not p.loads_in_residual for p in model.aero_parts)


def fits_increment(model: Model) -> bool:
    """Whether the model's doublet lattice is the loaded form (a free aircraft, parts/lattice_increment.py), whose
    state space with the unsteady increment is the model of the increment's fit (``increment_linearize``)."""
    return any(getattr(p, "increment_fit", False) for p in model.aero_parts)


def fitted_part_model(model: Model, eq, view: View | str = "UA", build=None) -> tuple[Model, object, PanelFit]:
    """(model, equilibrium, fit): the doublet lattice's pressures fitted about the equilibrium ``eq`` (a clamped
    equilibrium or a trim; linear/panel_fit.py, on the linear model of ``view`` with its coupling) and the model
    whose aerodynamic part holds that fit as lag states (parts/fitted_lattice.py), with ``eq`` on its layout (the
    lag states at rest). ``build(spec, options)``: how the model is made (a run context's ``model``; default
    fitted.py ``fitted_model``: the loaded form's fits about the trims of one model share one model's functions, their
    numbers in p)."""
    # the loaded form's fit takes no wind columns (the clamped form's checks them: rfa_model.with_rational_fit)
    lin = linearize(model, eq, view, outputs=False, circulatory=True, winds=not fits_increment(model))
    fit = panel_fit(lin, gust_point=model.aero_parts[0].gust_reference())
    o = replace(model.options, fit=fit)
    fm = build(model.spec, o) if build is not None else fitted_model(model, o)
    x = np.zeros(fm.layout.n)
    x[[fm.layout.names.index(n) for n in model.layout.names]] = eq.x
    p = fitted_parameters(model, fm, eq.p, eq.speed, eq.altitude)
    return fm, replace(eq, x=x, w=np.zeros(fm.n_wind), p=p), fit


def increment_linearize(model: Model, eq, view: View | str | ViewStructure = "UA", *,
                        outputs: bool = True, winds: bool = True) -> LinearModel:
    """The state space of the loaded doublet lattice (``fits_increment``) at the trim ``eq``: the model of its
    increment's fit about ``eq`` (``fitted_part_model``, the fit taken on every coordinate: view 'UA') linearized
    there in ``view``: the vortex lattice's quasi-steady model plus the fitted increment T(k) - I's lag states,
    named and typed as rfa_model.with_rational_fit names a clamped model's (<coordinate>.rfa_lag<l>, the controls',
    the body velocities', gust_angle.rfa_lag<l>: the fit's ModelFit.states), the fit's error in ``aero_fit`` and the
    first note; ``winds`` as linearize's."""
    v = check_fit_view(view.view if isinstance(view, ViewStructure) else View.parse(view))
    fm, feq, fit = fitted_part_model(model, eq)
    vs = view_structure(fm.description, v)
    return with_fit_names(linearize(fm, feq, vs, outputs=outputs, winds=winds), fm, fit)


def check_fit_view(view: View) -> View:
    """``view``, refused (NotAvailable) if it is a symmetric or antisymmetric one: the fitted part's lag states have
    no mirror image (``with_fit_names``), so there is no basis of its motions by symmetry."""
    if view.symmetry is not None:
        raise NotAvailable(f"the view {view} with the doublet lattice's fitted increment: its lag states have no "
                           "mirror image (take the view without ':sym' / ':anti')")
    return view


def with_fit_names(lin: LinearModel, fm: Model, fit: PanelFit) -> LinearModel:
    """A linear model of a fitted part's model ``fm`` (``fitted_part_model``) with its lag states named as the
    fit's (ModelFit.states), the fit in ``aero_fit`` and its note first, and no mirror operator: the part's lag
    states are not mirrored by the layout (the inputs' lag states have no image; rfa_model.with_rational_fit drops
    the mirror with control columns too), so the eigenvalues are taken on the whole state."""
    part = fm.aero_parts[0]
    name_of = dict(zip(part.state_indices(fm.layout).tolist(), (s.name for s in fit.model_fit.states)))
    names = tuple(name_of.get(int(s), n) for s, n in zip(lin.states, lin.state_names))
    return replace(lin, state_names=names, aero_fit=fit.model_fit, notes=(fit.model_fit.note(),) + tuple(lin.notes),
                   mirror=None, mirror_blocks=None)


def fitted_linearize(model: Model, eq, view: View | str | ViewStructure = "UA", *, outputs: bool = True,
                     lag_roots=None, winds: bool = True) -> LinearModel:
    """``linearize``, with the loads of a part outside the state space (``needs_fit``) as the lag states of their
    rational-function fit (flexsim.linear.rfa_model: Roger's form of G T(ik) H at the point's speed and Mach
    number, the fit's error in the model's ``aero_fit`` and first note), the loaded doublet lattice's
    (``fits_increment``) as ``increment_linearize``'s; the same as ``linearize`` otherwise (``winds`` as
    linearize's: the fitted models keep their wind columns, which their gust columns extend). Those parts'
    couplings are taken on the quasi-steady model."""
    if fits_increment(model):
        if lag_roots is not None:
            raise NotAvailable("chosen lag roots with the loaded doublet lattice's fit (its default roots only)")
        return increment_linearize(model, eq, view, outputs=outputs, winds=winds)
    if not needs_fit(model):
        return linearize(model, eq, view, outputs=outputs, winds=winds)
    return with_rational_fit(linearize(model, eq, view, outputs=outputs, circulatory=True), lag_roots)


def linear_family(model: Model, equilibrium_of: Callable[[float], object], view: View | str, *,
                  outputs: bool = False, circulatory: bool = False, fitted: bool = False,
                  winds: bool = False) -> Callable[[float], LinearModel]:
    """speed -> linear model of ``view`` at the equilibrium ``equilibrium_of(speed)``; an equilibrium that does
    not converge raises NotConverged with its cause (the analyses report it). ``fitted``: ``fitted_linearize``
    (panel loads as lag states of their rational-function fit). Like the outputs, the strip winds' columns are
    left out unless asked for (``winds``): the flutter methods take none of them."""
    vs = view_structure(model.description, View.parse(view))

    def at(V: float) -> LinearModel:
        eq = equilibrium_of(V)
        if not eq.converged:  # the cause first (a trim at a limit, ...), the solver's words second
            raise NotConverged(f"no equilibrium at V = {V:.6g} m/s: {failure_text(eq, vs.view.kind)}",
                               getattr(eq, "cause", None))
        if fitted:
            return fitted_linearize(model, eq, vs, outputs=outputs, winds=winds)
        return linearize(model, eq, vs, outputs=outputs, circulatory=circulatory, winds=winds)

    return at
