"""Speed sweeps with mode tracking, crossing detection and refinement (p method).

Modes are followed from speed to speed by assignment (scipy's linear_sum_assignment) on a
cost built from eigenvector correlation (MAC) and eigenvalue distance, never by sorting by
frequency. A crossing of the imaginary axis from left to right is bracketed between two
speeds of the grid and refined with Brent's method on the real part of the tracked root:
flutter if the root is complex, divergence if it is real (Tuzcu 2008 sec. 3).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.optimize import brentq, linear_sum_assignment

from ..errors import AnalysisError
from .eigen import Eigen

IMAG_TOL = 1e-6  # relative: |Im| below IMAG_TOL * (1 + |lambda|) is a real root


RIGID_BODY = ("phugoid", "short period", "Dutch roll", "roll subsidence", "spiral", "heading", "altitude",
              "position", "bank", "pitch attitude", "longitudinal", "lateral", "rigid")


BFF_ELASTIC_SHARE = 0.2  # elastic share of the kinetic energy above which a rigid-body oscillation is BFF


def is_rigid_body(name: str) -> bool:
    return name.startswith(RIGID_BODY)


def _is_real(lam: complex) -> bool:
    return abs(lam.imag) <= IMAG_TOL * (1.0 + abs(lam))


def match(prev: Eigen, cur: Eigen) -> np.ndarray:
    """perm such that cur.values[perm[i]] continues prev.values[i]."""
    mac = np.abs(prev.vectors.conj().T @ cur.vectors) ** 2
    lp, lc = prev.values[:, None], cur.values[None, :]
    dist = np.abs(lp - lc) / (np.abs(lp) + np.abs(lc) + 1e-9)
    _, cols = linear_sum_assignment((1.0 - mac) + 2.0 * dist)
    return cols


@dataclass
class Crossing:
    kind: str  # 'flutter' or 'divergence'
    speed: float
    frequency: float  # rad/s (0 for divergence)
    branch: int
    mode: str
    eigenvalue: complex
    at_crossing: str = ""  # the mode's name from its shape at the crossing (``mode`` is its low-speed identity)
    vector: np.ndarray | None = None  # eigenvector at the crossing, on ``states``
    states: np.ndarray | None = None


@dataclass
class Sweep:
    speeds: np.ndarray
    values: np.ndarray  # (n_speeds, n_modes) tracked eigenvalues
    names: list[str]  # branch names at the first speed
    crossings: list[Crossing] = field(default_factory=list)
    unstable_at_start: list[str] = field(default_factory=list)
    stopped: str = ""  # why the sweep ended before the last speed (e.g. no trim)

    def first(self, kind: str) -> Crossing | None:
        c = [x for x in self.crossings if x.kind == kind]
        return min(c, key=lambda x: x.speed) if c else None


def _select(eig: Eigen, ref_vec: np.ndarray, ref_val: complex) -> int:
    mac = np.abs(eig.vectors.conj().T @ ref_vec) ** 2
    dist = np.abs(eig.values - ref_val) / (np.abs(ref_val) + np.abs(eig.values) + 1e-9)
    return int(np.argmin((1.0 - mac) + 2.0 * dist))


def _refine(eig_of, V1, V2, l1, l2, v_ref, rtol, depth: int = 0):
    """Speed where the root continuing (l1, v_ref) at V1 crosses Re = 0 before V2: Brent's method on the
    root selected by eigenvector correlation; if the selection at the two ends disagrees in sign (a
    fast-changing mode), the bracket is subdivided and followed step by step."""

    def root_at(V, ref_vec, ref_val):
        e = eig_of(V)
        j = _select(e, ref_vec, ref_val)
        return e.values[j], e, j

    def interp(V):
        t = (V - V1) / (V2 - V1)
        return (1 - t) * l1 + t * l2

    a, b = root_at(V1, v_ref, l1)[0], root_at(V2, v_ref, l2)[0]
    if a.real < 0 <= b.real:
        Vc = brentq(lambda V: root_at(V, v_ref, interp(V))[0].real, V1, V2, xtol=rtol * V1, rtol=1e-12)
        lam, e, j = root_at(Vc, v_ref, interp(Vc))
        return Vc, lam, e, j
    if depth >= 2:
        return None
    grid = np.linspace(V1, V2, 9)
    lam_prev, vec_prev = l1, v_ref
    for k in range(1, grid.size):
        lam, e, j = root_at(grid[k], vec_prev, lam_prev)
        if lam_prev.real < 0 <= lam.real:
            return _refine(eig_of, grid[k - 1], grid[k], lam_prev, lam, vec_prev, rtol, depth + 1)
        lam_prev, vec_prev = lam, e.vectors[:, j]
    return None


def _crossing_candidates(l1: np.ndarray, l2: np.ndarray) -> list[tuple[int, bool]]:
    """Branches whose root moves into Re >= 0 between two speeds, with 'real root' flags;
    of a complex pair only the branch with Im > 0 counts."""
    out = []
    zero = 1e-9 * max(np.abs(l1).max(initial=0.0), np.abs(l2).max(initial=0.0), 1.0)
    for b in np.flatnonzero((l1.real < 0) & (l2.real >= 0)):
        if abs(l1[b]) < zero and abs(l2[b]) < zero:
            continue  # a structural zero eigenvalue (position, heading) dithering about 0
        real_root = _is_real(l1[b]) and _is_real(l2[b])
        if real_root or (l1[b].imag > 0 and l2[b].imag > 0):
            out.append((int(b), real_root))
    return out


def sweep(eig_of: Callable[[float], Eigen], speeds, names_of: Callable[[Eigen], list[str]],
          rtol: float = 1e-5, elastic_of: Callable[[Eigen, int], float] | None = None) -> Sweep:
    """Track modes over ``speeds`` (names from the first speed) and find every crossing into
    Re > 0, refined to ``rtol`` relative in speed. ``elastic_of(e, j)``, the elastic share of a mode's
    kinetic energy, keeps an oscillatory rigid-body-named crossing with a large elastic part (body-freedom
    flutter) as flutter."""
    speeds = np.asarray(speeds, dtype=float)
    prev = eig_of(speeds[0])
    names = names_of(prev)
    values = np.empty((speeds.size, prev.values.size), dtype=complex)
    values[0] = prev.values
    brackets = []
    stopped = ""
    for i in range(1, speeds.size):
        try:
            cur = eig_of(speeds[i])
        except AnalysisError as e:  # e.g. the aircraft cannot be trimmed beyond this speed
            stopped = f"sweep stopped at {speeds[i]:.6g} m/s: {e}"
            speeds, values = speeds[:i], values[:i]
            break
        perm = match(prev, cur)
        cur = Eigen(cur.values[perm], cur.vectors[:, perm], cur.states, cur.x0, cur.basis)
        values[i] = cur.values
        for b, real_root in _crossing_candidates(values[i - 1], values[i]):
            brackets.append((i - 1, b, real_root, prev.vectors[:, b].copy()))
        prev = cur
    sw = Sweep(speeds, values, names, stopped=stopped)
    zero0 = 1e-9 * max(np.abs(values[0]).max(initial=0.0), 1.0)
    for b, lam0 in enumerate(values[0]):
        if lam0.real >= 0 and abs(lam0) > zero0 and (_is_real(lam0) or lam0.imag > 0):
            sw.unstable_at_start.append(names[b])
    for i, b, real_root, v_ref in brackets:
        try:
            found = _refine(eig_of, speeds[i], speeds[i + 1], values[i, b], values[i + 1, b], v_ref, rtol)
        except AnalysisError as err:  # e.g. no trim inside the bracket
            sw.stopped = (sw.stopped + "; " if sw.stopped else "") + (
                f"the crossing of {names[b]} between {speeds[i]:.6g} and {speeds[i + 1]:.6g} m/s could not be "
                f"refined ({err}) and is not reported")
            continue
        if found is None:
            sw.stopped = (sw.stopped + "; " if sw.stopped else "") + (
                f"a crossing of {names[b]} between {speeds[i]:.6g} and {speeds[i + 1]:.6g} m/s could not be "
                "followed continuously and is not reported")
            continue
        Vc, lam, e, j = found
        kind = "divergence" if real_root or _is_real(lam) else "flutter"
        at_crossing = names_of(e)[j]
        bff = kind == "flutter" and ("short period" in (names[b], at_crossing) or (
            elastic_of is not None and elastic_of(e, j) > BFF_ELASTIC_SHARE))
        if is_rigid_body(names[b]) and is_rigid_body(at_crossing) and not bff:
            # e.g. the spiral or the Dutch roll going unstable: flight dynamics, not aeroelasticity; an
            # oscillatory short-period instability, or a rigid-body oscillation carrying a good part of its
            # energy in the structure, stays flutter (body-freedom flutter, Steele's pitch-mode flutter)
            kind = "flight dynamics"
        # a flutter mode keeps its low-speed identity; a divergence is named by its static shape
        name = at_crossing if kind == "divergence" else names[b]
        sw.crossings.append(Crossing(kind, Vc, abs(lam.imag) if kind != "divergence" else 0.0, b, name, lam,
                                     at_crossing, e.full_vectors()[:, j], e.states))
    sw.crossings.sort(key=lambda c: c.speed)
    return sw
