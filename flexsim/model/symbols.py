"""The typed symbols and expressions of a built model: what build.py assembles from the parts and functions.py
turns into CasADi functions (residual, jacobians, coupling, kinetic energy, loads, outputs, time marching).

The inputs are the model's symbols (xdot, x, u, w, p). An aerodynamic part may leave an input of its loads open
(``OpenInput``): the strips' circulatory angle of attack alpha_eff, which the residual ``residual_open`` takes as
a symbol of its own; ``residual`` has every open input closed (alpha_eff = its lag states' output, or its
quasi-steady value), and the frequency-domain methods take the coupling through it (functions.coupling: G =
-d residual_open / d open at the quasi-steady value, H = d quasi_steady / dx).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca


class Merged:
    """Expressions whose repeated subexpressions are merged into one graph (``ca.cse``) when first read
    (``merged``), with ``raw``, the expressions as built: the same numbers where evaluated (the same operations
    on the same values), but the merged graph is smaller and its derivatives are the ones every function takes
    (reverse mode sums a shared node's adjoints before it propagates them). For the exact beams' chains, whose
    substitutions leave many repeats (build.py), the merge costs more than the graph's building (3.6 s of CPU at 45
    elements per wing), and a trim and its linear models (from the cut form's blocks) never need it. ``merge``
    False (no repeats worth merging): ``merged`` is ``raw``."""

    def __init__(self, exprs, merge: bool):
        self.raw = tuple(exprs)
        self.merges = merge
        self._merged = None if merge else self.raw

    @property
    def made(self) -> bool:
        """Whether ``merged`` has been made (or needs no merge)."""
        return self._merged is not None

    @property
    def merged(self) -> tuple:
        if self._merged is None:
            self._merged = tuple(ca.cse(list(self.raw)))
        return self._merged


@dataclass(frozen=True)
class OpenInput:
    """An aerodynamic part's input left open in ``ModelSymbols.residual_open``: ``symbol`` (m,), its quasi-steady
    value ``quasi_steady`` and its value in the state-space model ``closure`` (expressions of the model's symbols),
    and ``transfer_inputs``, the expressions whose values at an operating point fix the part's frequency transfer
    (strips: the airspeed of each strip). The first two are entries ``at`` (a slice) of the model's merged
    expressions ``graph`` (its merged[2] and [3]: every part's, ModelSymbols.graph)."""

    part: str  # the aerodynamic part's name (its registry key)
    symbol: ca.SX
    graph: Merged
    at: slice
    transfer_inputs: ca.SX

    @property
    def quasi_steady(self) -> ca.SX:
        return self.graph.merged[2][self.at]

    @property
    def closure(self) -> ca.SX:
        return self.graph.merged[3][self.at]

    @property
    def size(self) -> int:
        return int(self.symbol.numel())


@dataclass(frozen=True)
class ChainBlocks:
    """The residual in local form (structure/cuts.py; models with exact beams): ``residual`` = B(xdot, x, u, w,
    p, z) with the cut symbols z (the beams' node states and resultants), ``definitions`` = d(xdot, x, u, w, p, z)
    with z = d (each entry reading only the z before it), both with every open input closed; ``values`` z of the
    model's symbols (z eliminated), for evaluating the blocks' jacobians (model/block_jacobian.py); ``sizes``
    how many z of each group (cuts.GROUPS: chain, state, load, force) in their order; ``units`` each z's unit
    (cuts.Cuts.units: the loads of one section share one; -1 none), ``residual_units`` each residual row's (an
    element's generalized forces, a strip's lag equations; -1 none): template_jacobian.py."""

    z: ca.SX
    definitions: ca.SX
    residual: ca.SX
    values: ca.SX
    sizes: dict
    units: tuple = ()
    residual_units: tuple = ()


@dataclass(frozen=True)
class ModelSymbols:
    """The symbols of a model and its expressions (module docstring). ``outputs_open`` and ``loads_open`` are
    written with the open inputs as symbols (``closed`` substitutes their closures); ``wind_points`` are the
    body-axis positions (3, P) of the points where the aerodynamic parts sample the wind (3 inputs of w each, in
    their order); ``beam_nodes`` (3, N) the element nodes of the structure parts that have them."""

    xdot: ca.SX
    x: ca.SX
    u: ca.SX
    w: ca.SX
    p: ca.SX
    graph: Merged  # [residual_open, residual, every open input's quasi-steady value, their closures]
    kinetic_energy: ca.SX
    velocities: ca.SX  # nu = [V, omega, qd], the kinetic energy's variables
    outputs_open: ca.SX
    loads_open: ca.SX
    wind_points: ca.SX
    beam_nodes: ca.SX
    open_inputs: tuple[OpenInput, ...] = ()
    blocks: ChainBlocks | None = None  # the residual in local form (exact beams), for its jacobians
    # the kinetic energy of the rigid body and the parts with linear kinematics (closed-form integrals), and the
    # mass points of the others (exact beams), whose terms make the rest of T (mass_matrix.py; None: no such part)
    kinetic_energy_integrals: ca.SX | None = None
    mass_points: object | None = None  # mass_matrix.MassKinematics

    @property
    def residual_open(self) -> ca.SX:
        """The residual with the open inputs as symbols (merged: Merged)."""
        return self.graph.merged[0]

    @property
    def residual(self) -> ca.SX:
        """The residual, every open input closed (merged: Merged)."""
        return self.graph.merged[1]

    @property
    def residual_as_built(self) -> ca.SX:
        """``residual`` before its repeats are merged (Merged.raw): the same numbers where only evaluated."""
        return self.graph.raw[1]

    @property
    def inputs(self) -> list:
        """[xdot, x, u, w, p]: the arguments of the model's functions."""
        return [self.xdot, self.x, self.u, self.w, self.p]

    @property
    def open_symbols(self):
        return ca.vertcat(*[o.symbol for o in self.open_inputs]) if self.open_inputs else ca.SX(0, 1)

    @property
    def quasi_steady(self):
        return ca.vertcat(*[o.quasi_steady for o in self.open_inputs]) if self.open_inputs else ca.SX(0, 1)

    @property
    def closures(self):
        return ca.vertcat(*[o.closure for o in self.open_inputs]) if self.open_inputs else ca.SX(0, 1)

    @property
    def transfer_inputs(self):
        return ca.vertcat(*[o.transfer_inputs for o in self.open_inputs]) if self.open_inputs else ca.SX(0, 1)

    def closed(self, expr):
        """``expr`` with every open input replaced by its closure."""
        if not self.open_inputs:
            return expr
        return ca.substitute(expr, self.open_symbols, self.closures)

    def closed_as_built(self, expr):
        """``closed``, with the closures before their repeats are merged (Merged.raw): the same numbers where only
        evaluated."""
        if not self.open_inputs:
            return expr
        return ca.substitute(expr, self.open_symbols, self.graph.raw[3])

    def content(self) -> list:
        """Every expression of the model (the function store's key, function_store.py)."""
        b = [] if self.blocks is None else [self.blocks.z, self.blocks.definitions, self.blocks.residual]
        return [self.residual_open, self.residual, self.quasi_steady, self.transfer_inputs, self.kinetic_energy,
                self.velocities, self.outputs_open, self.wind_points, self.loads_open, self.closures,
                self.beam_nodes, *b]
