"""The linear model: the one boundary between the nonlinear model and every analysis.

The first-order (perturbation) equations about an equilibrium (Tuzcu 2008 eq. 9), in descriptor form,

    E dx' = J dx + B_u du + B_w dw,        dy = C_x dx + C_xd dx' + D_u du + D_w dw,

with dx the perturbation of the model's own coordinates (all states, the states a view keeps, or a symmetric
basis of them), du the controls, dw the strip winds (north, east, down per strip; gust penetration) and dy the
derived outputs (tip deflections and twists, root loads, load factor, alpha, beta, airspeed, altitude). With
A = E^-1 J the state-space form is dx' = A dx + B [du; dw], dy = C dx + D [du; dw] (C = C_x + C_xd A,
D = [D_u, D_w] + C_xd B).

Everything an analysis needs travels with it as typed data: the names of states, inputs and outputs; the
layout of the full model and how these coordinates embed into it; the elastic coordinates (component, motion,
stiffness); the mirror operator; the mass metric; the reference chord; the mode-shape basis; and, for the
frequency-domain methods (p-k, V-g), the aerodynamic parts' couplings J = J0 + sum G H (strips: G the loads per
unit circulatory angle of attack of each strip, H = d alpha_qs / dx; Theodorsen's C(k) multiplies alpha_qs strip
by strip: the transfer of each coupling).
Nothing here refers back to the aircraft file or the CasADi model.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from ..numerics import linear_algebra
from .states import StateLayout
from .symmetry import MirrorBlocks
from .view import View


@dataclass(frozen=True)
class Coordinate:
    """One elastic generalized coordinate of the full model."""

    component: str  # component name
    group: str  # component kind (wing, htail, vtail, fuselage): twins of a mirror pair share it
    motion: str  # bending, chord bending, torsion, extension, vertical bending, lateral bending, plunge, pitch
    stiffness: float  # diagonal stiffness K_ii (weight of the coordinate's strain energy)
    damping: float = 0.0  # diagonal structural damping D_ii (weight of its structural dissipation)


COMPONENT_OUTPUTS = ("tip_deflection", "tip_twist", "root_shear", "root_bending", "root_torsion")
AIRCRAFT_OUTPUTS = ("load_factor", "alpha", "beta", "airspeed", "altitude")
UNITS = {"tip_deflection": "m", "tip_twist": "rad", "root_shear": "N", "root_bending": "N m", "root_torsion": "N m",
         "load_factor": "", "alpha": "rad", "beta": "rad", "airspeed": "m/s", "altitude": "m"}


@dataclass(frozen=True)
class Output:
    """One derived output: per component (tip deflection up +, tip twist nose up +, root shear up +, root
    bending tip up +, root torsion nose up +, relative to its root) or of the aircraft (load factor, alpha,
    beta, airspeed, altitude)."""

    name: str
    quantity: str  # one of COMPONENT_OUTPUTS or AIRCRAFT_OUTPUTS
    unit: str
    component: str | None = None
    component_kind: str | None = None  # wing, htail, vtail, fuselage


@dataclass(frozen=True)
class ComponentShape:
    """Deflections of one component sampled along its span, per unit of every elastic coordinate of the model:
    for q (n_q,), flap = flap_per_q @ q (along the upper-surface normal, up +), chord = chord_per_q @ q (along
    e2, forward +), twist = twist_per_q @ q (rad, nose up +)."""

    component: str
    s: np.ndarray  # (n,) m from the root
    flap_per_q: np.ndarray  # (n, n_q)
    chord_per_q: np.ndarray
    twist_per_q: np.ndarray


@dataclass(frozen=True)
class ModelDescription:
    """Numbers describing a built model, shared by all its linear models (built once per model)."""

    aircraft: str
    aero_model: str  # 'quasi-steady', 'jones', 'peters<N>'
    layout: StateLayout
    control_names: tuple[str, ...]
    wind_names: tuple[str, ...]
    outputs: tuple[Output, ...]
    coordinates: tuple[Coordinate, ...]  # one per elastic coordinate (layout.groups['q'] order)
    mirror: np.ndarray | None  # full-state mirror operator about the x-z plane, None if asymmetric
    reference_chord: float  # m ([reference] chord, else the strips' mean chord)
    lowest_frequency: float  # rad/s, lowest clamped natural frequency of any component (inf if none)
    free_flight: bool  # the aircraft has a rigid body: UA and QR exist
    shapes: tuple[ComponentShape, ...] = ()
    lag_states_per_strip: int = 0
    wind_points: np.ndarray | None = None  # (P, 3) undeformed body-axis positions of the wind points

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.outputs)

    @property
    def reference_semichord(self) -> float:
        return 0.5 * self.reference_chord


@dataclass(frozen=True)
class OperatingPoint:
    """The equilibrium a linear model was taken at (full state)."""

    x: np.ndarray
    u: np.ndarray
    w: np.ndarray
    p: np.ndarray  # rho (kg/m^3), fc, g (m/s^2), load_scale (the factor on point loads)
    xdot: np.ndarray  # steady rates (position and attitude move in free flight)
    speed: float  # m/s true airspeed
    altitude: float = 0.0  # m
    trim: dict | None = None  # free-flight trim unknowns (alpha_deg, elevator_deg, thrust_N, ...)
    y: np.ndarray | None = None  # outputs at the point
    mass_matrix: np.ndarray | None = None  # d2T/dnu2 at x on the velocities nu = layout.velocities
    # the Mach number its panel methods take when fixed (a non-matched analysis: a correction step's curves at
    # fixed Mach numbers); None: the flight Mach number of speed and altitude (the parts' ``mach``)
    fixed_mach: float | None = None

    @property
    def density(self) -> float:
        return float(self.p[0])

    def panel_mach(self, flight: Callable[[float, float], float]) -> float:
        """The Mach number of its panel methods: ``fixed_mach`` if set, else ``flight(speed, altitude)`` (a part's
        flight Mach number)."""
        return float(self.fixed_mach) if self.fixed_mach is not None else flight(self.speed, self.altitude)

    def in_vacuum(self) -> "OperatingPoint":
        """The same state with the air density set to zero (structural frequencies)."""
        p = np.array(self.p, float)
        p[0] = 0.0
        return replace(self, p=p)


@dataclass(frozen=True)
class AeroCoupling:
    """One aerodynamic part's quasi-steady loads through its open input (flexsim.model.symbols.OpenInput), J = J0 +
    G H: G (n, m) the loads per unit of the input (strips: per unit circulatory angle of attack of each strip), H
    (m, n) the input's quasi-steady value per state, and ``transfer`` (flexsim.linear.frequency.Transfer) the input
    per unit of its quasi-steady value in harmonic motion (strips: C(k_j) strip by strip, k_j = omega b_j / U_j;
    a panel method: its pressures per normalwash), so that the aerodynamic operator on the model's coordinates is
    Z(omega) = G T(omega) H; ``H_u`` (m, n_controls) the input's quasi-steady value per control input, whose
    G T(omega) H_u are the control columns (a doublet lattice's Q_hc)."""

    G: np.ndarray
    H: np.ndarray
    transfer: object
    H_u: np.ndarray | None = None

    def rows_cols(self, rows: np.ndarray, cols: np.ndarray) -> "AeroCoupling":
        """On the coordinates ``rows`` (of G) and ``cols`` (of H): a view's states."""
        return AeroCoupling(self.G[rows], self.H[:, cols], self.transfer, self.H_u)

    def project(self, T: np.ndarray) -> "AeroCoupling":
        """On the basis T (a symmetric view): T^T G, H T."""
        return AeroCoupling(T.T @ self.G, self.H @ T, self.transfer, self.H_u)


@dataclass(frozen=True)
class StateGroups:
    """Indices of a linear model's coordinates by group (components with none are empty)."""

    rigid: np.ndarray
    elastic: dict[str, np.ndarray]
    lag: dict[str, np.ndarray]


@dataclass(frozen=True, eq=False)
class LinearModel:
    """A named linear model (module docstring). ``states`` are the full-layout indices its coordinates span;
    with a ``basis`` (len(states) x n) its coordinates are combinations of them (symmetric views)."""

    view: View
    description: ModelDescription
    point: OperatingPoint
    E: np.ndarray
    J: np.ndarray
    B_u: np.ndarray
    B_w: np.ndarray
    C_x: np.ndarray
    C_xd: np.ndarray
    D_u: np.ndarray
    D_w: np.ndarray
    states: np.ndarray
    state_names: tuple[str, ...]
    mass_metric: object  # (n, n) symmetric positive definite (scipy.sparse or ndarray): the metric of mode tracking
    basis: np.ndarray | None = None
    mirror: np.ndarray | None = None  # (n, n) mirror operator on these coordinates, None if not closed
    mirror_blocks: "MirrorBlocks | None" = None  # orthonormal bases of its +1 / -1 subspaces
    couplings: tuple[AeroCoupling, ...] | None = None  # the aerodynamic parts' couplings (p-k, V-g); None: not taken
    notes: tuple[str, ...] = field(default_factory=tuple)
    aero_fit: object | None = None  # the rational-function fit its lag states realize (rfa_model.ModelFit), if any

    # ---------------------------------------------------------------- sizes and names
    @property
    def n(self) -> int:
        return self.E.shape[0]

    @property
    def layout(self) -> StateLayout:
        return self.description.layout

    @property
    def speed(self) -> float:
        return self.point.speed

    @property
    def control_names(self) -> tuple[str, ...]:
        return self.description.control_names

    @property
    def input_names(self) -> tuple[str, ...]:
        return self.description.control_names + (self.description.wind_names if self.has_winds else ())

    @property
    def has_winds(self) -> bool:
        """Whether the model has the strip winds' input columns (a linear model for flutter has none:
        model/linearize.py, ``winds``)."""
        return self.B_w.shape[1] > 0

    @property
    def output_names(self) -> tuple[str, ...]:
        return self.description.output_names if self.C_x.shape[0] else ()

    @property
    def has_outputs(self) -> bool:
        return self.C_x.shape[0] > 0

    # ---------------------------------------------------------------- state-space form
    def state_matrix(self) -> np.ndarray:
        """A = E^-1 J."""
        with linear_algebra(f"the state matrix of {self.view} at V = {self.speed:.6g} m/s (E singular)"):
            return _solve_descriptor(self.E, self.J)

    def input_matrix(self) -> np.ndarray:
        """B = E^-1 [B_u, B_w] (controls, then strip winds)."""
        with linear_algebra(f"the input matrix of {self.view} at V = {self.speed:.6g} m/s (E singular)"):
            return _solve_descriptor(self.E, np.hstack([self.B_u, self.B_w]))

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, C, D) with inputs [du; dw] and outputs dy (perturbations from the operating point)."""
        A = self.state_matrix()
        B = self.input_matrix()
        C = self.C_x + self.C_xd @ A
        D = np.hstack([self.D_u, self.D_w]) + self.C_xd @ B
        return A, B, C, D

    # ---------------------------------------------------------------- embedding into the full model
    def embedding(self) -> np.ndarray:
        """T (n_full, n): the full-state perturbation of own coordinates dx is T dx."""
        T = np.zeros((self.layout.n, self.n))
        T[self.states] = np.eye(self.states.size) if self.basis is None else self.basis
        return T

    def full_vectors(self, v: np.ndarray) -> np.ndarray:
        """Own-coordinate vectors (n,) or (n, k) as full-state vectors."""
        v = np.asarray(v)
        out = np.zeros((self.layout.n,) + v.shape[1:], dtype=np.result_type(v, float))
        out[self.states] = v if self.basis is None else self.basis @ v
        return out

    def state_groups(self) -> "StateGroups":
        """Which of this model's coordinates are rigid-body states, elastic states (coordinates and their rates,
        per component) and aerodynamic lag states (per component). A basis coordinate (symmetric views) belongs
        to the kind of the states it combines and to the first component among them."""
        lay = self.layout
        kind = np.full(lay.n, "", dtype=object)
        owner = np.full(lay.n, "", dtype=object)
        kind[lay.rigid] = "rigid"
        for c in lay.component_q:
            for group, idx in (("elastic", lay.component_q[c]), ("elastic", lay.component_qd[c]),
                               ("lag", lay.component_lag[c])):
                kind[idx], owner[idx] = group, c
        T = self.embedding()
        rigid, elastic, lag = [], {c: [] for c in lay.component_q}, {c: [] for c in lay.component_q}
        for j in range(self.n):
            touched = np.flatnonzero(np.abs(T[:, j]) > 0)
            kinds = set(kind[touched])
            if kinds == {"rigid"}:
                rigid.append(j)
            elif len(kinds) == 1 and "" not in kinds:  # (the lag states of an input, a fit's, have no component)
                (elastic if kinds == {"elastic"} else lag)[owner[touched[0]]].append(j)
        as_idx = lambda v: np.asarray(v, int)  # noqa: E731
        return StateGroups(as_idx(rigid), {c: as_idx(v) for c, v in elastic.items()},
                           {c: as_idx(v) for c, v in lag.items()})

    def is_elastic_only(self) -> bool:
        """No rigid-body states (restrained and cantilever views)."""
        return not np.isin(self.states, self.layout.rigid).any()

    def has_rigid_body(self) -> bool:
        return bool(np.isin(self.states, self.layout.rigid).any())


def _solve_descriptor(E: np.ndarray, X: np.ndarray) -> np.ndarray:
    """E^-1 X using the rows of E that are exactly unit rows (the kinematic and lag equations, x'_K = ...): with
    K those rows and D the others, (E^-1 X)_K = X_K and (E^-1 X)_D = E_DD^-1 (X_D - E_DK X_K), a solve of the
    dynamic rows only (a third of the states of a flexible aircraft), exact."""
    n = E.shape[0]
    if n < 16:
        return np.linalg.solve(E, X)
    diag = np.diagonal(E)
    unit = (diag == 1.0) & (np.count_nonzero(E, axis=1) == 1)
    K, D = np.flatnonzero(unit), np.flatnonzero(~unit)
    if K.size == 0:
        return np.linalg.solve(E, X)
    out = np.empty(X.shape, dtype=np.result_type(E, X))
    out[K] = X[K]
    if D.size:
        out[D] = np.linalg.solve(E[np.ix_(D, D)], X[D] - E[np.ix_(D, K)] @ X[K])
    return out


def state_metric(layout: StateLayout, M: np.ndarray | None):
    """The mass metric of full state vectors (a sparse matrix): the mass matrix M = d2T/dnu2 on the velocities
    nu = [V, omega, qd] and the same matrix on the matching coordinates [R, Theta, q], so that the modal assurance
    criterion of a state vector weights displacement and velocity parts by the inertia they move; lag states
    (dimensionless) are weighted by the mean diagonal of the rest. Without M: the identity."""
    from scipy.sparse import coo_matrix, identity

    n = layout.n
    if M is None:
        return identity(n, format="csr")
    M = 0.5 * (np.asarray(M, float) + np.asarray(M, float).T)
    vel, pos = layout.velocities, layout.positions
    k = vel.size
    r = np.repeat(np.arange(k), k)
    c = np.tile(np.arange(k), k)
    z = layout.lag
    d = np.diag(M)
    lag_weight = float(d[d > 0].mean()) if np.any(d > 0) else 1.0
    rows = np.concatenate([vel[r], pos[r], z])
    cols = np.concatenate([vel[c], pos[c], z])
    vals = np.concatenate([M.ravel(), M.ravel(), np.full(z.size, lag_weight)])
    return coo_matrix((vals, (rows, cols)), shape=(n, n)).tocsr()


def sub_metric(W, idx: np.ndarray):
    """The metric on the coordinates idx (sparse or dense)."""
    from scipy.sparse import issparse

    return W[idx][:, idx] if issparse(W) else W[np.ix_(idx, idx)]
