"""Speed sweeps of a family of linear models with mode tracking, crossing detection and refinement (p method).

Modes are followed from speed to speed by the one tracker (tracking.py: MAC in the mass metric plus an
optimal assignment), never by sorting by frequency. A root counts as neutral while its real part lies within
a band tied to its size, |Re| <= NEUTRAL_RTOL |lambda| + ROUNDOFF max|lambda| (an undamped mode, e.g. in-plane
bending without drag, stays there up to round-off); a crossing is a move from the left half-plane (beyond the
band) to the right (beyond it), possibly through neutral samples. It is bracketed between two speeds of the
grid and refined with Brent's method on the real part of the tracked root, the root being re-selected at every
evaluation by the tracker; a crossing that the refinement cannot confirm is a note, never a result:
flutter if the root is complex, divergence if it is real (Tuzcu 2008 sec. 3).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import AnalysisError
from ..numerics import bracketed_root
from ..linear.model import LinearModel
from . import tracking
from .eigen import Eigen, eigen
from .modes import Mode, classify, elastic_share
from .quasi_static import inertia_free_roots, matching_root

IMAG_TOL = 1e-6  # relative: |Im| below IMAG_TOL * (1 + |lambda|) is a real root
NEUTRAL_RTOL = 1e-8  # a real part within this fraction of |lambda| is neutral
ROUNDOFF = 1e-12  # ... or within this fraction of the largest |lambda| of the system
FLIGHT_REDUCED_FREQUENCY = 0.01  # below this k = omega b / V a flight-dynamic oscillation is called slow (notes)

Family = Callable[[float], LinearModel]


def is_real(lam: complex) -> bool:
    return abs(lam.imag) <= IMAG_TOL * (1.0 + abs(lam))


def neutral_band(values: np.ndarray) -> np.ndarray:
    """Half-width of the neutral band of each root of one system."""
    values = np.asarray(values)
    return NEUTRAL_RTOL * np.abs(values) + ROUNDOFF * np.abs(values).max(initial=0.0)


def signs(values: np.ndarray) -> np.ndarray:
    """-1 (stable beyond the band), 0 (neutral), +1 (unstable beyond the band) for each root."""
    band = neutral_band(values)
    return np.where(values.real < -band, -1, np.where(values.real > band, 1, 0))


@dataclass
class Crossing:
    kind: str  # 'flutter', 'divergence' or 'flight dynamics'
    speed: float
    frequency: float  # rad/s (0 for divergence)
    branch: int
    mode: Mode  # the branch's identity at the lowest speed
    at_crossing: Mode  # the identity its eigenvector earns at the crossing
    eigenvalue: complex
    vector: np.ndarray  # eigenvector at the crossing, on the linear model's coordinates
    linear: LinearModel  # the linear model at the crossing
    body_freedom: bool = False
    elastic_share: float = 0.0
    inertia_free: complex | None = None  # a rigid-body root's continuation without the structure's inertia


@dataclass
class Sweep:
    speeds: np.ndarray
    values: np.ndarray  # (n_speeds, n_modes) tracked eigenvalues
    modes: list[Mode]  # branch identities at the first speed
    crossings: list[Crossing] = field(default_factory=list)
    unstable_at_start: list[Mode] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # crossings that could not be confirmed
    stopped: str = ""  # why the sweep ended before its last speed (e.g. no trim)
    first_linear: LinearModel | None = None

    @property
    def names(self) -> list[str]:
        return [m.name for m in self.modes]

    def first(self, kind: str) -> Crossing | None:
        c = [x for x in self.crossings if x.kind == kind]
        return min(c, key=lambda x: x.speed) if c else None


def _root_at(family: Family, V: float, ref_vec: np.ndarray, ref_val: complex) -> tuple[complex, Eigen, int]:
    e = eigen(family(V))
    j = tracking.follow(ref_val, ref_vec, e.values, e.vectors, e.metric)
    return e.values[j], e, j


def _refine(family: Family, V1, V2, l1, l2, v_ref, rtol, depth: int = 0):
    """Speed where the root continuing (l1, v_ref) at V1 leaves the left half-plane before V2: Brent's method on
    its real part (less the neutral band when it starts neutral); if the selection at the two ends disagrees in
    sign (a fast-changing mode), the bracket is subdivided and followed step by step. None if not confirmed."""

    def interp(V):
        t = (V - V1) / (V2 - V1)
        return (1 - t) * l1 + t * l2

    a, ea, ja = _root_at(family, V1, v_ref, l1)
    b, eb, jb = _root_at(family, V2, v_ref, l2)
    sa = signs(ea.values)[ja]
    sb = signs(eb.values)[jb]
    if sa <= 0 < sb:
        def f(V):
            lam, e, j = _root_at(family, V, v_ref, interp(V))
            return lam.real - (neutral_band(e.values)[j] if sa == 0 else 0.0)

        Vc = bracketed_root(f, V1, V2, xtol=rtol * V1, rtol=1e-12)
        lam, e, j = _root_at(family, Vc, v_ref, interp(Vc))
        return Vc, lam, e, j
    if depth >= 2:
        return None
    grid = np.linspace(V1, V2, 9)
    lam_prev, vec_prev, s_prev = l1, v_ref, sa
    for k in range(1, grid.size):
        lam, e, j = _root_at(family, grid[k], vec_prev, lam_prev)
        s = signs(e.values)[j]
        if s_prev <= 0 < s:
            return _refine(family, grid[k - 1], grid[k], lam_prev, lam, vec_prev, rtol, depth + 1)
        lam_prev, vec_prev, s_prev = lam, e.vectors[:, j], s
    return None


def body_freedom(e: Eigen, j: int) -> tuple[bool, complex]:
    """Whether root j of a free aircraft (unstable at e's speed) is body-freedom flutter rather than a
    flight-dynamic instability, from the physics, never from the mode's name or a share: body-freedom flutter
    needs the structure's dynamics (the short period coupled with wing bending; Weisshaar & Zeiler 1983, J.
    Aircraft 20(12); Love et al. 2005, AIAA 2005-1947), a flight-dynamic instability of the elastic aircraft does
    not (Waszak & Schmidt 1988, J. Aircraft 25(6): it lives in the quasi-static elastic aircraft, its static
    aeroelastic derivatives). So the root is followed (quasi_static.matching_root) into the same aircraft with
    the structure's inertia removed (quasi_static.inertia_free_roots: stiffness, damping, the deflection's rate
    and the body's inertial load on the structure kept); if that root is unstable too at this speed (beyond the
    neutral band), the instability is flight dynamics, else body-freedom flutter. Returns (bff, that root)."""
    w, v = inertia_free_roots(e.linear, float(np.abs(e.values).max(initial=1.0)))
    k, _ = matching_root(e.linear, e.values[j], e.vectors[:, j], w, v)
    band = NEUTRAL_RTOL * abs(w[k]) + ROUNDOFF * np.abs(e.values).max(initial=0.0)
    return bool(w[k].real <= band), complex(w[k])


BFF_MARGIN = 0.01  # body_freedom is judged this fraction of the crossing speed beyond it (not on the grid)


def _past_crossing(family: Family, Vc: float, lam: complex, e: Eigen, j: int, grid_eig: Eigen, b: int):
    """(eigen, index) of the root that crossed at Vc, at Vc (1 + BFF_MARGIN): where body_freedom judges it, so
    that the decision does not depend on the sweep's grid; the first unstable grid speed's if that speed's
    linear model cannot be made (e.g. no trim there) or lies beyond the grid's."""
    V = Vc * (1.0 + BFF_MARGIN)
    if V >= grid_eig.linear.speed:  # the grid's first unstable speed is nearer the crossing
        return grid_eig, b
    try:
        _, ep, jp = _root_at(family, V, e.vectors[:, j], lam)
    except AnalysisError:
        return grid_eig, b
    return ep, jp


def _structural_zero(l1: complex, l2: complex, values1, values2) -> bool:
    zero = 1e-9 * max(np.abs(values1).max(initial=0.0), np.abs(values2).max(initial=0.0), 1.0)
    return abs(l1) < zero and abs(l2) < zero  # a position or heading eigenvalue dithering about 0


def sweep(family: Family, speeds, rtol: float = 1e-5, divergence_only: bool = False) -> Sweep:
    """Track modes over ``speeds`` (identities from the first speed) and find every crossing into Re > 0,
    refined to ``rtol`` relative in speed. A rigid-body oscillation that goes unstable only with the structure's
    dynamics stays flutter: body-freedom flutter (body_freedom, judged 1 % of the crossing speed beyond it:
    _past_crossing). ``divergence_only``: the crossings of an oscillatory root that stays clear of the real axis
    across its bracket (|l1 - l0| < Im l0, Im l1: the segment between them does not reach the axis) are not refined
    and not reported (flutter, which a caller asking for the divergence alone does not read)."""
    speeds = np.asarray(speeds, dtype=float)
    prev = eigen(family(speeds[0]))
    prev0 = prev.linear
    modes = classify(prev)
    values = np.empty((speeds.size, prev.values.size), dtype=complex)
    values[0] = prev.values
    sgn = signs(prev.values)
    last_stable = np.where(sgn < 0, 0, -1)  # last speed index where each branch was stable beyond the band
    last_eig = {0: prev}  # the eigenpairs at those speeds (for the reference vectors of a bracket)
    brackets = []
    stopped = ""
    unstable = sgn > 0
    for i in range(1, speeds.size):
        try:
            cur = eigen(family(speeds[i]))
        except AnalysisError as e:  # e.g. the aircraft cannot be trimmed beyond this speed
            stopped = f"sweep stopped at {speeds[i]:.6g} m/s: {e}"
            speeds, values = speeds[:i], values[:i]
            break
        perm = tracking.assign(prev.values, prev.vectors, cur.values, cur.vectors, cur.metric,
                               W_prev=prev.weighted(), W_cur=cur.weighted())
        cur = cur.permuted(perm)
        values[i] = cur.values
        s = signs(cur.values)
        for b in np.flatnonzero((s > 0) & (last_stable >= 0) & ~unstable):
            i0 = last_stable[b]
            l0, l1 = values[i0, b], values[i, b]
            if _structural_zero(l0, l1, values[i0], values[i]):
                continue
            real_root = is_real(l0) and is_real(l1)
            if divergence_only and not real_root and abs(l1 - l0) < min(l0.imag, l1.imag):
                continue
            if real_root or (l0.imag > 0 and l1.imag > 0):
                brackets.append((i0, i, b, real_root, last_eig[i0].vectors[:, b].copy(), cur))
        unstable |= s > 0
        stable_now = s < 0
        unstable &= ~stable_now  # a root back in the left half-plane can cross again
        last_stable[stable_now] = i
        last_eig[i] = cur
        for k in set(last_eig) - set(last_stable[last_stable >= 0].tolist()):
            del last_eig[k]  # no branch refers to that speed any more
        prev = cur
    sw = Sweep(speeds, values, modes, stopped=stopped, first_linear=prev0)
    zero0 = 1e-9 * max(np.abs(values[0]).max(initial=0.0), 1.0)
    s0 = signs(values[0])
    for b, lam0 in enumerate(values[0]):
        if s0[b] > 0 and abs(lam0) > zero0 and (is_real(lam0) or lam0.imag > 0):
            sw.unstable_at_start.append(modes[b])
    for i0, i1, b, real_root, v_ref, unstable_eig in brackets:
        V1, V2 = speeds[i0], speeds[i1]
        try:
            found = _refine(family, V1, V2, values[i0, b], values[i1, b], v_ref, rtol)
        except AnalysisError as err:  # e.g. no trim inside the bracket, no sign change
            sw.notes.append(f"the crossing of {modes[b].name} between {V1:.6g} and {V2:.6g} m/s could not be "
                            f"refined ({err}) and is not reported")
            continue
        if found is None:
            sw.notes.append(f"a crossing of {modes[b].name} between {V1:.6g} and {V2:.6g} m/s could not be "
                            "followed continuously and is not reported")
            continue
        Vc, lam, e, j = found
        kind = "divergence" if real_root or is_real(lam) else "flutter"
        at_crossing = classify(e)[j]
        share = elastic_share(e, j)
        free = None
        if modes[b].rigid_body and at_crossing.rigid_body:
            # e.g. the spiral or the Dutch roll going unstable, or a slow pitch-speed oscillation: flight
            # dynamics, not aeroelasticity, when the aircraft without the structure's inertia is unstable too; a
            # rigid-body oscillation that needs the structure's dynamics stays flutter (body-freedom flutter,
            # Steele's pitch-mode flutter)
            bff, free = body_freedom(*_past_crossing(family, Vc, lam, e, j, unstable_eig, b)) \
                if kind == "flutter" else (False, None)
            if not bff:
                kind = "flight dynamics"
        # a flutter mode keeps its low-speed identity; a divergence is named by its static shape
        mode = at_crossing if kind == "divergence" else modes[b]
        sw.crossings.append(Crossing(kind, Vc, abs(lam.imag) if kind != "divergence" else 0.0, b, mode, at_crossing,
                                     lam, e.vectors[:, j], e.linear, kind == "flutter" and mode.rigid_body, share,
                                     free))
    sw.crossings.sort(key=lambda c: c.speed)
    return sw
