"""The aircraft's geometry for recordings: per component the leading edge, elastic axis and trailing edge as
points at span stations, the elastic coordinates' names, and the deformed positions of those points for states
x (``AircraftGeometry.deformed``, numbers for flexsim/output/rerun_log.py).

Modal components deform linearly, r = a + B q (their shapes at the stations). Exact beams (``beam = "exact"``)
are drawn from their exact kinematics, nonlinear in q: the section points root + C (p(s) + Lambda(s) delta) of
strain_beam.py eq. (1) (``ModelFunctions.section_points``) and the element nodes (``ModelFunctions.beam_nodes``),
so a large deflection shows its foreshortening and the sections' rotation; a and B of an exact component are its
undeformed points and their shapes linearized at q = 0 (strain_beam.shapes), kept for reference. The stations
are equally spaced, 9 per component, or, with exact beams, the fewest above 8 that hold every exact beam's
nodes (each beam's elastic axis is then drawn through its nodes)."""

from __future__ import annotations

from dataclasses import dataclass
from math import lcm

import numpy as np

from ..linear.states import StateLayout

MAX_STATIONS = 65  # beyond (exact beams whose element counts have a large common multiple): 9 stations


@dataclass(frozen=True)
class LineSet:
    """Points of one component: positions a (K, 3) and shapes B (K, 3, n_q) of the lines LE, EA, TE."""

    component: str
    a: np.ndarray  # (3, K, 3): line, station, xyz
    B: np.ndarray  # (3, K, 3, n_q)
    lifting: bool
    nonlinear: bool = False  # kinematics nonlinear in q (an exact beam): drawn from its section points, not a + B q
    offsets: np.ndarray | None = None  # (3, K, 3) offsets from the elastic axis (component frame) of the points
    s: np.ndarray | None = None  # (K,) span stations


def stations(model, n_stations: int = 9) -> int:
    """The number of span stations of every component's lines: ``n_stations``, or with exact beams the fewest
    m n + 1 >= n_stations with n the common multiple of their element counts (their nodes are stations)."""
    nodes = [cs.part.node_stations(cs.component) for cs in model.structure.components]
    counts = [s.size - 1 for s in nodes if s is not None]
    if not counts:
        return n_stations
    n = lcm(*counts)
    K = n * int(np.ceil((n_stations - 1) / n)) + 1
    return K if K <= MAX_STATIONS else n_stations


def aircraft_lines(model, n_stations: int = 9) -> list[LineSet]:
    """LE, EA and TE lines of every component (the elastic axis alone for a component without chord)."""
    st = model.structure
    out = []
    for cs in st.components:
        c = cs.component
        s = np.linspace(0.0, c.length, n_stations)
        chord = np.interp(s, [x.s for x in c.stations], [x.chord for x in c.stations])
        ea = np.interp(s, [x.s for x in c.stations], [x.ea for x in c.stations])
        lifting = bool(np.all(chord > 0))
        lines_a, lines_B, offsets = [], [], []
        for frac in ((ea, 0.0 * ea, -(1 - ea)) if lifting else (0.0 * s, 0.0 * s, 0.0 * s)):
            delta = np.zeros((s.size, 3))
            delta[:, 1] = frac * chord
            bp = st.points(c.name, s, delta)
            lines_a.append(bp.a)
            lines_B.append(bp.B)
            offsets.append(delta)
        out.append(LineSet(c.name, np.array(lines_a), np.array(lines_B), lifting, not cs.part.linear_kinematics,
                           np.array(offsets), s))
    return out


@dataclass(frozen=True)
class DeformedGeometry:
    """The drawn geometry at F states (numbers): ``lines`` (F, 3 n_components, K, 3) the LE, EA, TE of every
    component in the order of the aircraft file (body axes), ``lifting`` which components have a surface,
    ``nodes`` (F, N, 3) the element nodes of the exact beams (beam_nodes; N = 0 without exact beams)."""

    lines: np.ndarray
    lifting: list[bool]
    nodes: np.ndarray


@dataclass(frozen=True)
class AircraftGeometry:
    layout: StateLayout
    lines: list[LineSet]
    dofs: dict[str, list[str]]  # component -> names of its elastic coordinates
    exact_points: object = None  # ModelFunctions.section_points of the exact beams' line points (or None)
    nodes: object = None  # ModelFunctions.beam_nodes (or None)

    def deformed(self, X: np.ndarray) -> DeformedGeometry:
        """The drawn geometry at the states X (F, n_x): modal components a + B q, exact beams their exact
        section points and nodes (the module docstring)."""
        X = np.atleast_2d(np.asarray(X, float))
        F = X.shape[0]
        q = X[:, self.layout.groups["q"]]
        exact = _evaluate(self.exact_points, X)  # (F, P, 3)
        K = self.lines[0].a.shape[1] if self.lines else 0
        lines = np.empty((F, sum(ls.a.shape[0] for ls in self.lines), K, 3))
        row, at = 0, 0
        for ls in self.lines:
            part = lines[:, row:row + ls.a.shape[0]]  # written in place: no concatenation of the components
            if ls.nonlinear:
                n = ls.a.shape[0] * ls.a.shape[1]
                part[...] = exact[:, at:at + n].reshape(F, *ls.a.shape)
                at += n
            else:
                np.add(ls.a[None], np.einsum("lkan,fn->flka", ls.B, q), out=part)
            row += ls.a.shape[0]
        return DeformedGeometry(lines, [ls.lifting for ls in self.lines], _evaluate(self.nodes, X))


def _evaluate(f, X: np.ndarray) -> np.ndarray:
    """(F, P, 3) of a function x -> (3, P) at every row of X (one call of its map)."""
    F = X.shape[0]
    if f is None or f.size2_out(0) == 0 or F == 0:
        return np.zeros((F, 0, 3))
    P = f.size2_out(0)
    r = np.asarray(f.map(F)(X.T))  # (3, F P): frame after frame
    return r.reshape(3, F, P).transpose(1, 2, 0)


def aircraft_geometry(model, n_stations: int = 9) -> AircraftGeometry:
    lines = aircraft_lines(model, stations(model, n_stations))
    points = tuple((ls.component, float(s), tuple(d)) for ls in lines if ls.nonlinear
                   for line in ls.offsets for s, d in zip(ls.s, line))
    fn = model.functions
    return AircraftGeometry(model.layout, lines, {cs.component.name: list(cs.dofs) for cs in model.structures},
                            fn.section_points(points) if points else None, fn.beam_nodes() if points else None)
