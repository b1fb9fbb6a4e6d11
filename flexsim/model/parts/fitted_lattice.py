"""The doublet lattice of a time run: its panel pressures as states, linear about the equilibrium the run starts
from (the fit of linear/panel_fit.py), their forces through the structure's point map.

The part is the doublet lattice's panels (doublet_lattice.py: load points, normals turned with the sections and the
controls) whose pressure coefficients, instead of an open input, are Roger's realization of their fit about the
equilibrium x_t (panel_fit.py, with p = s b / U):

    cp = A0 (q - q_t) + (b/U) A1 q' + (b/U)^2 A2 q'' + sum_l A_{2+l} x_l + [controls' and gust's lag terms],
    x_l' = -(U/b) beta_l x_l + q',

with the fit's lag states as the part's states (one per coordinate and root, then the controls' and the gust's:
y_l' = (U/b)(du - beta_l y_l), z_l' = (U/b)(a - beta_l z_l)); a = -(C_bi w)_z / U is the gust angle at its one
wind point, the foremost collocation point x_0 (the gust column's reference: every panel's own delay behind x_0 is
in the fit). The loads q cp_j A_j n_j act at the panels' load points through the point map, the normals and points
following the deformed sections, so the generalized forces are their virtual work and the root loads include them.

What it is: the structure's nonlinear equations with the lattice's pressures linear about x_t. Linearized at x_t
(cp_t = 0 there: the doublet lattice's equilibria carry no steady panel pressures) it is rfa_model.with_rational_fit's
model; away from x_t the pressures stay the linear fit's (no change of the aerodynamic influence with the
deformation, the dynamic pressure and U/b of the lags at the fit's airspeed) while the forces turn with the sections:
the difference from the linear run is of second order in the excursion. Its gust input is the vertical (body z)
component only: a lateral or fore-and-aft wind is not seen by it.

About a loaded equilibrium (a free aircraft, lattice_increment.py) the part is the vortex lattice's, its pressures
cp_qs = Q_VLM(M) w nonlinear in the state as there, plus the fitted doublet-lattice increment (panel_fit.py,
``increment``: A0 = 0, the rates perturbed about the trim's body velocities), its gust angle read from the wind at
the foremost panel's wind point (the vortex lattice's own gust response, each panel's wind at its own point,
stays in cp_qs). The Trefftz plane's induced drag keeps cp_qs.
"""

from __future__ import annotations

import copy

import casadi as ca
import numpy as np

from ...linear.panel_fit import PanelFit
from .base import AERODYNAMIC, AeroBuilt, Assembly, dm
from .doublet_lattice import DoubletLatticePart
from .lattice_increment import LoadedDoubletLattice

WIND_AXES = ("north", "east", "down")


def fit_numbers(f: PanelFit) -> dict:
    """The numbers of a fit (a PanelFit) that its part's expressions take (``fitted_pressures``), by what they are:
    CasADi constants (``dm``: exact zeros structural), the time scale s = b / U and U as floats."""
    out = {"x_trim": dm(f.x_trim), "rate_trim": dm(f.rate_trim), "A0": dm(f.fit.A0), "A1": dm(f.fit.A1),
           "A2": dm(f.fit.A2), "s": f.b_ref / f.speed, "speed": f.speed}
    out.update({("lag", l_): dm(f.fit.lags[l_]) for l_ in range(f.fit.n_lag)})
    for name, fit, trim in (("control", f.control_fit, f.u_trim[:f.n_controls]), ("state", f.state_fit, f.state_trim),
                            ("gust", f.gust_fit, None)):
        if fit is not None:
            out[(name, "direct")] = dm(fit.A0 + fit.lags.sum(axis=0))
            out.update({(name, l_): dm(fit.lags[l_]) for l_ in range(fit.n_lag)})
            if trim is not None:
                out[(name, "trim")] = dm(trim)
    return out


def as_parameters(numbers: dict, symbols) -> dict:
    """``numbers`` (``fit_numbers``) taken from the parameter symbols ``symbols`` in order, each with its constant's
    sparsity (its exact zeros stay structural): the same expressions with the fit's values in p (``fit_values``)."""
    out, at = {}, 0
    for key, v in numbers.items():
        sp = ca.DM(v).sparsity()
        out[key] = ca.SX(sp, symbols[at:at + sp.nnz()]) if isinstance(v, ca.DM) else symbols[at]
        at += sp.nnz()
    return out


def fit_values(numbers: dict) -> np.ndarray:
    """The values of ``numbers`` (``fit_numbers``) in the order ``as_parameters`` takes them from p."""
    return np.concatenate([np.asarray(ca.DM(v).nonzeros(), float) for v in numbers.values()] or [np.zeros(0)])


def fit_structure(f: PanelFit) -> np.ndarray:
    """What the expressions of a fit's numbers taken as parameters (``as_parameters``) still take from the fit: its
    indices, lag roots, gust point and each number's sparsity (``fit_numbers``). Fits with equal structures and
    components have parts of one model (FittedLatticeIncrement.refitted)."""
    parts = [f.positions, f.rates, f.fit.lag_roots, [float(f.increment)], f.gust_point, f.state_columns]
    for g in (f.control_fit, f.gust_fit, f.state_fit):
        parts.append(g.lag_roots if g is not None else [-1.0])
    for v in fit_numbers(f).values():
        sp = ca.DM(v).sparsity()
        parts += [[sp.size1(), sp.size2()], sp.colind(), sp.row()]
    return np.concatenate([np.asarray(p, float).ravel() for p in parts])


def fit_pattern(f: PanelFit) -> tuple:
    """A hashable key of a fit's structure and components (``fit_structure``)."""
    return fit_structure(f).tobytes(), tuple(f.components)


def fitted_pressures(part, a: Assembly, gust_angle, num: dict | None = None):
    """(cp, rows): the pressures of a part's fit (``part.fit``, a PanelFit) as expressions of the state, its rates,
    the controls and ``gust_angle`` (an expression, or None), and its lag states' rows (index, row), module
    docstring; the fit's numbers ``num`` (``fit_numbers``: constants, or ``as_parameters``: in p)."""
    f = part.fit
    num = fit_numbers(f) if num is None else num
    x, xdot, u = a.x, a.xdot, a.u
    idx = part.state_indices(a.layout)
    m, nl = f.n_coordinates, f.fit.n_lag
    s = num["s"]  # b / U of the fit
    P, R = f.positions, f.rates
    rate = x[R] - num["rate_trim"]
    cp = (ca.mtimes(num["A0"], x[P] - num["x_trim"]) + s * ca.mtimes(num["A1"], rate)
          + s * s * ca.mtimes(num["A2"], xdot[R]))
    rows = []
    for l_, beta in enumerate(f.fit.lag_roots):
        own = idx[l_ * m:(l_ + 1) * m]  # the lag states of root l, one per coordinate
        z = x[own]
        cp += ca.mtimes(num[("lag", l_)], z)
        rows.extend(zip(own, ca.vertsplit(xdot[own] - (-(beta / s) * z + rate))))
    at = nl * m

    def inputs(name, fit, v):  # an input column's terms and lag rows: A_0 v + sum_l A_l (v - beta_l y_l)
        nonlocal at, cp
        n = v.shape[0]
        cp += ca.mtimes(num[(name, "direct")], v)
        for l_, beta in enumerate(fit.lag_roots):
            own = idx[at:at + n]
            y = x[own]
            cp -= beta * ca.mtimes(num[(name, l_)], y)
            rows.extend(zip(own, ca.vertsplit(xdot[own] - (v - beta * y) / s)))
            at += n

    if f.control_fit is not None:
        inputs("control", f.control_fit, u[:f.n_controls] - num[("control", "trim")])
    if f.state_fit is not None:  # the body velocities (loaded form): input columns driven by their perturbations
        inputs("state", f.state_fit, x[f.state_columns] - num[("state", "trim")])
    if f.gust_fit is not None and gust_angle is not None:
        inputs("gust", f.gust_fit, gust_angle)
    return cp, rows


def ordered(rows) -> list:
    """A part's rows in the layout's order of its states (build.py: rows follow the states)."""
    return [r for _, r in sorted(rows, key=lambda t: int(t[0]))]


class FittedStates:
    """The lag states of a part's fit (``self.fit``, a PanelFit) in the layout, for the parts below."""

    def owners(self) -> list[str]:
        first = self.spec.components[0].name
        return [c if c is not None else first for c in self.fit.lag_owners()]

    @property
    def lag_states(self) -> dict[str, int]:
        out = {c.name: 0 for c in self.spec.components}
        for c in self.owners():
            out[c] += 1
        return out

    def state_indices(self, layout) -> np.ndarray:
        """The layout's indices of its lag states in the fit's order (PanelFit.lag_owners)."""
        own = layout.part_lag[self.key]
        taken = {c: 0 for c in own}
        out = []
        for c in self.owners():
            out.append(int(own[c][taken[c]]))
            taken[c] += 1
        return np.asarray(out, int)

    def fixed_numbers(self) -> np.ndarray:
        return self.fit.numbers()

    def close(self, quasi_steady, x, layout):
        return quasi_steady

    def transfer(self, values, point):
        return None


class FittedDoubletLattice(FittedStates, DoubletLatticePart):
    """The doublet lattice with its pressures as the lag states of their fit about an equilibrium (module
    docstring)."""

    key = "dlm"
    loads_in_residual = True  # its loads are in the residual (the fit's)
    frequency_domain = False  # p-k and V-g take the lattice itself (doublet_lattice.py), not its fit
    couples_every_point = True  # the fit's lag states read every point's motion, every load reads them

    def __init__(self, spec, structure, fit: PanelFit, kernel: str = "parabolic"):
        super().__init__(spec, structure, kernel)
        self.fit = fit

    @property
    def n_wind_points(self) -> int:
        return 1 if self.fit.gust_fit is not None else 0

    @property
    def wind_points(self) -> np.ndarray:
        return self.fit.gust_point[None, :] if self.n_wind_points else np.zeros((0, 3))

    def wind_names(self, structure) -> tuple[str, ...]:
        return tuple(f"gust_reference.wind_{d}" for d in WIND_AXES) if self.n_wind_points else ()

    @property
    def aero_model(self) -> str:
        return f"doublet lattice ({self.tables.dl.kernel}) + roger{self.fit.fit.n_lag}"

    def build(self, a: Assembly) -> AeroBuilt:
        f = self.fit
        wind_points, angle = [], None
        if f.gust_fit is not None:
            angle = -ca.mtimes(a.Cbi[2, :], a.wind_of(self.key, 0)) / f.speed
            wind_points.append(dm(f.gust_point))
        cp, rows = fitted_pressures(self, a, angle)
        self.apply_pressures(a, cp, self.normals(a))
        return AeroBuilt(ordered(rows), wind_points)


class FittedLatticeIncrement(FittedStates, LoadedDoubletLattice):
    """The vortex lattice's pressures with the doublet lattice's increment as the lag states of its fit about a
    trim (module docstring). The fit's numbers are parameters of the model, after the vortex lattice's own
    (``fit_numbers`` in p): the models of the fits of one aircraft about its trims differ only in p, so they share
    one model's expressions and functions (model/fitted.py); ``fixed_numbers`` holds what the expressions still
    take from the fit (its indices, lag roots, gust point and sparsity)."""

    key = "dlm"
    loads_in_residual = True
    frequency_domain = False
    increment_fit = False  # it is the fit

    def __init__(self, spec, structure, fit: PanelFit, kernel: str = "parabolic"):
        super().__init__(spec, structure, kernel)
        self.fit = fit
        self.gust_panel = int(np.argmin(np.abs(self.wind_points - fit.gust_point).sum(axis=1)))
        self.fit_values = fit_values(fit_numbers(fit))

    @property
    def aero_model(self) -> str:
        return f"vortex lattice + doublet-lattice increment ({self.tables.dl.kernel}) + roger{self.fit.fit.n_lag}"

    @property
    def n_parameters(self) -> int:
        return LoadedDoubletLattice.n_parameters.fget(self) + self.fit_values.size

    def parameters(self, mach: float) -> np.ndarray:
        return np.concatenate([LoadedDoubletLattice.parameters(self, mach), self.fit_values])

    def refitted(self, fit: PanelFit) -> "FittedLatticeIncrement":
        """This part with the fit ``fit`` in its parameters: a fit of the same structure (``fit_pattern``) about another
        trim of the same aircraft."""
        if fit_pattern(fit) != fit_pattern(self.fit):
            raise ValueError("a fit of another pattern cannot take this part's expressions")
        new = copy.copy(self)
        new.fit, new.fit_values = fit, fit_values(fit_numbers(fit))
        return new

    def fixed_numbers(self) -> np.ndarray:
        return np.concatenate([LoadedDoubletLattice.fixed_numbers(self), fit_structure(self.fit)])

    def build(self, a: Assembly) -> AeroBuilt:
        loads = a.loads[AERODYNAMIC]
        rows, U, cp_qs = self.quasi_steady_pressures(a)
        if cp_qs is None:
            return AeroBuilt()
        own = a.parameters_of(self.key, self.n_parameters)
        num = as_parameters(fit_numbers(self.fit), own[LoadedDoubletLattice.n_parameters.fget(self):])
        angle = -ca.mtimes(a.Cbi[2, :], a.wind_of(self.key, self.gust_panel)) / num["speed"]
        dcp, lag_rows = fitted_pressures(self, a, angle, num)
        self.add_loads(a, rows, cp_qs + dcp, U, loads, cp_drag=cp_qs)
        return AeroBuilt(ordered(lag_rows), [r[0].r for r in rows])
