"""Flutter and divergence of a model view by the p, p-k and V-g methods, with one result type.

- ``p``: eigenvalues of the state-space view (quasi-steady, or finite-state lag states:
  Jones / Peters) over a speed sweep with tracking and refinement (sweep.py).
- ``pk``: Theodorsen p-k (pk.py); quasi-steady p-k is the p method on the quasi-steady model
  (Steele 1982 eq. B-9). Divergence is the static limit (C(0) = 1), found on the k = 0 system.
- ``vg``: k method (vg.py) on elastic views; linearized once at a reference speed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import AnalysisError
from ..linear import FrequencyDomainModel, frequency_domain, linearize, state_matrix, view_basis
from ..model.build import Model
from ..trim import Equilibrium
from .eigen import Eigen, eigen, elastic_share, name_modes
from .pk import pk_method
from .shapes import mode_shape
from .sweep import is_rigid_body, sweep
from .vg import second_order, vg_method

EquilibriumOf = Callable[[Model, float], Equilibrium]


@dataclass
class MethodResult:
    case: str
    aero: str  # 'QS' or 'US'
    method: str  # 'p', 'pk', 'vg'
    aero_model: str  # 'quasi-steady', 'jones', 'peters6', 'theodorsen'
    n_states: int
    flutter: dict | None = None  # speed, frequency, mode, (reduced_frequency)
    divergence: dict | None = None  # speed, mode
    curves: dict = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    seconds: float = 0.0


def aero_model_name(model: Model) -> str:
    return {"qs": "quasi-steady"}.get(model.aero, model.aero)


def reference_semichord(model: Model) -> float:
    if model.spec.reference.chord > 0:
        return 0.5 * model.spec.reference.chord
    w = np.concatenate([s.width for s in model.strips])
    c = np.concatenate([s.chord for s in model.strips])
    return float(0.5 * (w @ c) / w.sum())


def _checked(eq: Equilibrium, V: float) -> Equilibrium:
    if not eq.converged:
        status = f", {eq.status}" if getattr(eq, "status", "") else ""
        raise AnalysisError(f"no equilibrium at V = {V:.6g} m/s (residual {eq.residual:.3e}{status})")
    return eq


def eig_function(model: Model, view: str, eq_of: EquilibriumOf) -> Callable[[float], Eigen]:
    def eig_of(V: float) -> Eigen:
        eq = _checked(eq_of(model, V), V)
        A, idx, basis = state_matrix(linearize(model, eq.x, eq.u, eq.w, eq.p), view)
        if not np.all(np.isfinite(A)):
            raise AnalysisError(f"state matrix of {view} at V = {V:.6g} m/s is not finite")
        e = eigen(A, idx, model.mirror, basis)
        e.x0 = eq.x
        return e

    return eig_of


def fd_function(model: Model, view: str, eq_of: EquilibriumOf, rho_scale: float = 1.0):
    idx, basis = view_basis(model, view)

    def fd_of(V: float) -> FrequencyDomainModel:
        eq = _checked(eq_of(model, V), V)
        p = eq.p.copy()
        p[0] *= rho_scale
        return frequency_domain(model, eq.x, eq.u, eq.w, p).restrict(idx, basis)

    return fd_of


def _sweep_curves(sw, keep) -> dict:
    return {
        "speeds": sw.speeds.tolist(),
        "modes": [
            {"name": sw.names[b], "re": sw.values[:, b].real.tolist(), "im": sw.values[:, b].imag.tolist()}
            for b in keep
        ],
    }


def _structural_branches(model: Model, sw) -> list[int]:
    """Branches to plot: one of each complex pair (Im >= 0 at the first speed), no lag modes."""
    return [b for b, n in enumerate(sw.names) if n != "aero lag" and sw.values[0, b].imag >= 0]


def run_p(model: Model, view: str, speeds, eq_of: EquilibriumOf, aero: str) -> MethodResult:
    t0 = time.perf_counter()
    eig_of = eig_function(model, view, eq_of)
    sw = sweep(eig_of, speeds, lambda e: name_modes(model, e, getattr(e, "x0", None), model.mirror),
               elastic_of=(lambda e, j: elastic_share(model, e, j)) if len(model.layout.rigid) else None)
    res = MethodResult(view, aero, "p", aero_model_name(model), int(sw.values.shape[1]))
    f, d = sw.first("flutter"), sw.first("divergence")
    if f:
        res.flutter = {"speed": f.speed, "frequency": f.frequency, "mode": f.mode,
                       "reduced_frequency": f.frequency * reference_semichord(model) / f.speed,
                       "mode_at_flutter": f.at_crossing, "body_freedom": is_rigid_body(f.mode)}  # a rigid-body mode coalescing with the structure
    if d:
        res.divergence = {"speed": d.speed, "mode": d.mode}
    for entry, c in ((res.flutter, f), (res.divergence, d)):
        if entry is not None and c.vector is not None and model.structure.n_q:
            entry["shape"] = mode_shape(model, c.vector, c.states, speed=c.speed)
            if "_body" in entry["shape"]:  # rigid-body participation per unit of the largest flap deflection
                entry["body_participation"] = entry["shape"]["_body"]
    if sw.unstable_at_start:
        res.notes.append(f"unstable already at {sw.speeds[0]:.6g} m/s: {', '.join(sw.unstable_at_start)}")
    if sw.stopped:
        res.notes.append(sw.stopped)
    rigid = [c for c in sw.crossings if c.kind == "flight dynamics"]
    if rigid:
        res.notes.append("flight-dynamic instabilities (not counted as flutter or divergence): " + ", ".join(
            f"{c.mode} at {c.speed:.6g} m/s" for c in rigid))
    _attach_trim(res, model, eq_of)
    res.curves = _sweep_curves(sw, _structural_branches(model, sw))
    res.seconds = time.perf_counter() - t0
    return res


def _attach_trim(res: MethodResult, model: Model, eq_of: EquilibriumOf) -> None:
    """Free flight: the trim at the flutter and divergence speeds (Tuzcu 2008 Table 1)."""
    for entry in (res.flutter, res.divergence):
        if entry is not None:
            eq = eq_of(model, entry["speed"])
            if hasattr(eq, "unknowns"):
                entry["trim"] = {**eq.unknowns, "converged": eq.converged}


def start_modes(model: Model, view: str, eq_of: EquilibriumOf, V: float):
    """Oscillatory roots of the quasi-steady (k = 0) system at the first speed, with names: the modes
    p-k follows (structural modes and, for free aircraft, the rigid-body oscillations)."""
    fd = fd_function(model, view, eq_of)(V)
    idx, basis = view_basis(model, view)
    e = eigen(np.linalg.solve(fd.E, fd.J0 + fd.G @ fd.H), idx, model.mirror, basis)
    e.x0 = eq_of(model, V).x
    names = name_modes(model, e, e.x0, model.mirror)
    keep = [i for i in range(e.values.size) if e.values[i].imag > 1e-9 * (1 + abs(e.values[i]))]
    return [(e.values[i], e.vectors[:, i]) for i in keep], [names[i] for i in keep]


def run_pk(model_qs: Model, view: str, speeds, eq_of: EquilibriumOf) -> MethodResult:
    """Theodorsen p-k flutter; divergence from the static (k = 0) limit."""
    t0 = time.perf_counter()
    speeds = np.asarray(speeds, float)
    b_ref = reference_semichord(model_qs)
    fd_of = fd_function(model_qs, view, eq_of)
    starts, names = start_modes(model_qs, view, eq_of, speeds[0])
    pk = pk_method(fd_of, speeds, starts, names, b_ref)
    res = MethodResult(view, "US", "pk", "theodorsen", int(starts[0][1].size if starts else 0))
    if pk.flutter:
        V, om, mode = pk.flutter[0]
        res.flutter = {"speed": V, "frequency": om, "mode": mode, "reduced_frequency": om * b_ref / V}
    bad = [m.name for m in pk.modes if not m.converged.all()]
    if bad:
        res.notes.append(f"k iteration did not converge at some speeds for: {', '.join(bad)}")
    static = run_p(model_qs, view, speeds, eq_of, "US")
    res.divergence = static.divergence
    _attach_trim(res, model_qs, eq_of)
    res.curves = {
        "speeds": speeds.tolist(),
        "modes": [{"name": m.name, "re": m.p.real.tolist(), "im": m.p.imag.tolist(), "k": m.k.tolist()}
                  for m in pk.modes],
    }
    res.seconds = time.perf_counter() - t0
    return res


def run_vg(model_qs: Model, view: str, eq_of: EquilibriumOf, V_ref: float, k_grid, unsteady: bool = True,
           g_s: float = 0.0) -> MethodResult:
    """V-g (k method) with Theodorsen's C(k) (US) or C = 1 (QS), on an elastic view."""
    t0 = time.perf_counter()
    idx, basis = view_basis(model_qs, view)
    if basis is not None:
        raise AnalysisError(f"the V-g method takes elastic views without a symmetry filter (got {view})")
    if np.isin(idx, model_qs.layout.rigid).any():
        raise AnalysisError(f"the V-g method applies to elastic views (RA, CW:...), not {view}")
    b_ref = reference_semichord(model_qs)
    fd = fd_function(model_qs, view, eq_of)(V_ref)
    fd_s = fd_function(model_qs, view, eq_of, rho_scale=0.0)(V_ref)
    so = second_order(fd, fd_s, V_ref, b_ref, unsteady)
    w2, vec = np.linalg.eig(np.linalg.solve(so.M, so.K))
    order = np.argsort(w2.real)
    vec = vec[:, order].real
    n = so.M.shape[0]
    e = Eigen(np.sqrt(np.abs(w2[order].real)) * 1j, np.vstack([vec, np.zeros_like(vec)]), idx[: 2 * n])
    names = name_modes(model_qs, e, P=model_qs.mirror)
    vg = vg_method(so, k_grid, names, vec, g_s)
    res = MethodResult(view, "US" if unsteady else "QS", "vg", "theodorsen" if unsteady else "quasi-steady", 2 * n)
    if vg.flutter:
        V, om, k, mode = vg.flutter[0]
        res.flutter = {"speed": V, "frequency": om, "mode": mode, "reduced_frequency": k}
    if vg.divergence is not None:
        res.divergence = {"speed": vg.divergence, "mode": "static"}
    res.curves = {
        "k": vg.k.tolist(),
        "modes": [{"name": m.name, "g": m.g.tolist(), "omega": m.omega.tolist(), "V": m.V.tolist()} for m in vg.modes],
        "omega_ref": float(np.sqrt(abs(w2[order][0].real))),
    }
    res.seconds = time.perf_counter() - t0
    return res
