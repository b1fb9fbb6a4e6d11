"""Flutter and divergence by the p, p-k and V-g methods, on families of linear models, with one result type.

- ``p_method``: eigenvalues of the state-space models (quasi-steady, or finite-state lag states: Jones /
  Peters) over a speed sweep with tracking and refinement (sweep.py).
- ``pk_method``: Theodorsen p-k (pk.py) on the frequency-domain form of a quasi-steady family with its
  aerodynamic couplings; divergence is the static limit (C(0) = 1), found by the p method on the same family.
  Quasi-steady p-k is the p method on the quasi-steady family (Steele 1982 eq. B-9).
- ``vg_method``: k method (vg.py) on an elastic linear model at a reference speed and the same in vacuum.

A family is a function speed -> LinearModel (flexsim.model.linearize.linear_family builds one from a model
and its equilibria; a test can write one by hand).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import AnalysisError, OutsideRange
from ..linear.frequency import frequency_domain
from ..linear.model import LinearModel, OperatingPoint
from ..linear.speed_polynomial import fit_family
from ..numerics import bracketed_root, linear_algebra
from . import pk as pk_module
from . import vg as vg_module
from .coverage import K_CLEAR, MODE_MARGIN, GridCoverage, ModeCoverage, first_covered
from .divergence import static_divergence
from .eigen import Eigen, eigen
from .modes import Mode, classify
from .shapes import ModeShape, mode_shape
from .sweep import FLIGHT_REDUCED_FREQUENCY, Crossing, sweep

Family = Callable[[float], LinearModel]


@dataclass
class Instability:
    """The first flutter (or divergence) of a method: speed, frequency (rad/s; 0 for divergence), the mode by
    its low-speed identity and by the identity it earns at the crossing, and the operating point there."""

    speed: float
    mode: Mode
    mode_at_crossing: Mode | None = None
    frequency: float = 0.0
    reduced_frequency: float | None = None
    body_freedom: bool = False  # a flight-dynamic mode coalescing with the structure
    point: OperatingPoint | None = None
    shape: ModeShape | None = None


@dataclass
class Branch:
    """One tracked root over the sweep: p and p-k give re, im (and k) per speed; V-g gives g, omega, V per k."""

    mode: Mode
    re: np.ndarray | None = None
    im: np.ndarray | None = None
    k: np.ndarray | None = None
    g: np.ndarray | None = None
    omega: np.ndarray | None = None
    V: np.ndarray | None = None


@dataclass
class FlutterResult:
    view: str
    aero: str  # 'QS' or 'US'
    method: str  # 'p', 'pk', 'vg'
    aero_model: str  # 'quasi-steady', 'jones', 'peters6', 'theodorsen'
    n_states: int
    flutter: Instability | None = None
    divergence: Instability | None = None
    speeds: np.ndarray | None = None  # p, p-k
    k: np.ndarray | None = None  # V-g
    omega_ref: float | None = None  # V-g: the lowest structural frequency
    branches: list[Branch] = field(default_factory=list)
    flight_dynamics: list[Crossing] = field(default_factory=list)  # rigid-body instabilities (not flutter)
    notes: list[str] = field(default_factory=list)
    stopped: str = ""  # why the sweep ended before its last speed
    coverage: GridCoverage | None = None  # p-k on a frequency-limited transfer: the modes it follows, from where
    undetermined: str = ""  # why the sweep found no flutter but cannot clear its range (a failure entry)
    seconds: float = 0.0
    aero_fit: dict | None = None  # the rational-function fit of panel forces at the first speed (rfa_model.py)


def _instability(c: Crossing, b_ref: float) -> Instability:
    periodic = c.kind != "divergence"
    return Instability(c.speed, c.mode, c.at_crossing, c.frequency,
                       c.frequency * b_ref / c.speed if periodic else None, c.body_freedom, c.linear.point,
                       mode_shape(c.linear, c.vector))


def _flight_note(c: Crossing, b_ref: float) -> str:
    if c.kind == "divergence" or c.frequency == 0.0 or c.eigenvalue.imag == 0.0:
        return f"{c.mode.name} at {c.speed:.6g} m/s"
    k = c.frequency * b_ref / c.speed
    slow = " (a slow rigid-body oscillation, not flutter)" if k < FLIGHT_REDUCED_FREQUENCY else ""
    return f"{c.mode.name} at {c.speed:.6g} m/s, {c.frequency:.4g} rad/s, k = {k:.2g}{slow}"


def p_method(family: Family, speeds, aero: str = "US", rtol: float = 1e-5,
             divergence_only: bool = False) -> FlutterResult:
    """Flutter and divergence of a family of state-space linear models by eigenvalues over ``speeds``;
    ``divergence_only``: oscillatory crossings clear of the real axis are not refined (sweep.py), so the flutter
    is not found (the p-k's static limit)."""
    t0 = time.perf_counter()
    sw = sweep(family, speeds, rtol, divergence_only)
    first = sw.first_linear
    desc = first.description
    res = FlutterResult(str(first.view), aero, "p", desc.aero_model, int(sw.values.shape[1]), speeds=sw.speeds)
    f, d = sw.first("flutter"), sw.first("divergence")
    b_ref = desc.reference_semichord
    if f:
        res.flutter = _instability(f, b_ref)
    if d:
        res.divergence = _instability(d, b_ref)
    if sw.unstable_at_start:
        names = ", ".join(m.name for m in sw.unstable_at_start)
        res.notes.append(f"unstable already at {sw.speeds[0]:.6g} m/s: {names}")
    res.notes += sw.notes
    fit = first.aero_fit
    if fit is not None:  # the fit's error first (its relative error does not change with speed at one Mach number)
        res.notes.insert(0, fit.note())
        res.aero_fit = fit.to_json()
    res.stopped = sw.stopped
    res.flight_dynamics = [c for c in sw.crossings if c.kind == "flight dynamics"]
    if res.flight_dynamics:
        res.notes.append("flight-dynamic instabilities (not counted as flutter or divergence): " + ", ".join(
            _flight_note(c, b_ref) for c in res.flight_dynamics))
    # one of each complex pair (Im >= 0 at the first speed), no lag roots
    res.branches = [Branch(m, sw.values[:, b].real, sw.values[:, b].imag) for b, m in enumerate(sw.modes)
                    if m.kind != "lag" and sw.values[0, b].imag >= 0]
    res.seconds = time.perf_counter() - t0
    return res


def start_modes(lin: LinearModel) -> tuple[list[tuple[complex, np.ndarray]], list[Mode]]:
    """Oscillatory roots of the quasi-steady (k = 0) model with their identities: the modes p-k follows
    (structural modes and, for free aircraft, the rigid-body oscillations)."""
    e = eigen(lin)
    modes = classify(e)
    keep = [i for i in range(e.values.size) if e.values[i].imag > 1e-9 * (1 + abs(e.values[i]))]
    return [(e.values[i], e.vectors[:, i]) for i in keep], [modes[i] for i in keep]


def transfer_name(lin: LinearModel) -> str:
    """What the frequency-domain results call the aerodynamics of ``lin``'s couplings ('theodorsen' for strips)."""
    names = [c.transfer.name for c in lin.couplings or ()]
    return " + ".join(dict.fromkeys(names)) or "theodorsen"


def frequency_limit(lin: LinearModel) -> float:
    """The highest frequency (rad/s) every coupling's transfer covers at ``lin``'s speed (inf for strips)."""
    return min((float(c.transfer.omega_max) for c in lin.couplings or ()), default=np.inf)


def _chordwise_for(lin: LinearModel, omega: float) -> dict[str, int]:
    """The chordwise panels per component with which every coupling's transfer covers ``omega`` at ``lin``'s
    speed (empty: it does already, or a transfer without panels)."""
    out: dict[str, int] = {}
    for c in lin.couplings or ():
        for comp, n in c.transfer.chordwise_for(omega).items():
            out[comp] = max(n, out.get(comp, 0))
    return out


def _coverage(lin0: LinearModel, starts, modes, speeds: np.ndarray) -> tuple[GridCoverage | None, list[int]]:
    """The sweep's coverage by its transfers (coverage.py) and, per start root, the index of the first speed at
    which it is followed (``speeds.size``: never). None (and every root from the first speed) for transfers that
    cover every frequency (strips)."""
    top = frequency_limit(lin0)
    if not np.isfinite(top):
        return None, [0] * len(starts)
    per = MODE_MARGIN * top / float(speeds[0])  # omega_max = k_max U / b: proportional to the airspeed
    k_max = min(float(c.transfer.k_max) for c in lin0.couplings)
    first = [first_covered(abs(p.imag), per, speeds) for p, _ in starts]
    cov = GridCoverage(k_max, float(lin0.description.reference_semichord), per, float(speeds[0]), float(speeds[-1]))
    for (p, _), m, i in zip(starts, modes, first):
        if i >= speeds.size:
            cov.truncated.append(ModeCoverage(m, abs(p.imag)))
        elif i > 0:
            cov.late.append(ModeCoverage(m, abs(p.imag), float(speeds[i])))
    if cov.needed():
        cov.panels = _chordwise_for(lin0, max(m.frequency for m in cov.needed()) / MODE_MARGIN)
    return cov, first


def _padded(m: pk_module.PKMode, i0: int, n: int) -> pk_module.PKMode:
    """A mode followed from speed index i0, on all n speeds (NaN before: not followed there)."""
    def pad(a, fill):
        return np.concatenate([np.full(i0, fill, dtype=np.asarray(a).dtype), a])
    return pk_module.PKMode(m.mode, pad(m.p, np.nan + 1j * np.nan), pad(m.k, np.nan), pad(m.iterations, 0),
                            pad(m.converged, True), pad(m.sign, 0))


def _follow_late(cov: GridCoverage, late_starts: dict, pk: pk_module.PKResult, fd_of, exact_of,
                 speeds: np.ndarray, b_ref: float, rtol: float) -> None:
    """Follow each group of late modes (coverage.py) from the first speed its transfer covers it, starting from
    its quasi-steady root at the lowest speed, and add its branches (NaN before) and crossings to ``pk``; mark the
    modes already unstable there. A group whose frequencies leave the transfer's range on the way is not followed
    (its modes go to the truncated ones: not known anywhere)."""
    by_mode = {id(m.mode): m for m in cov.late}
    for i0, (starts, modes) in sorted(late_starts.items()):
        try:
            late = pk_module.pk_method(fd_of, speeds[i0:], starts, modes, b_ref, rtol, exact_of=exact_of)
        except OutsideRange as e:
            pk.notes.append(f"p-k: {', '.join(m.name for m in modes)} not followed from {speeds[i0]:.6g} m/s: {e}")
            for m in modes:
                cov.late.remove(by_mode[id(m)])
                cov.truncated.append(ModeCoverage(m, by_mode[id(m)].frequency))
            continue
        for m in late.modes:
            if m.sign[0] > 0:
                c = by_mode[id(m.mode)]
                cov.late[cov.late.index(c)] = ModeCoverage(c.mode, c.frequency, c.followed_from, True)
            pk.modes.append(_padded(m, i0, speeds.size))
        pk.flutter += late.flutter
        pk.notes += late.notes
    pk.flutter.sort(key=lambda f: f[0])


def _static_divergence_fd(fd_of, speeds: np.ndarray) -> float | None:
    """Divergence of an elastic view ([q; qd]) whose state-space model lacks the aerodynamics (a transfer not in
    the model): the lowest speed of the sweep's range where the static stiffness K_s(V) = -(J0 + Z(0))_qd,q (the
    structure's less the steady aerodynamic stiffness, the limit k -> 0) becomes singular, as the first zero of
    det(K^-1 K_s(V)) = prod (1 - V^2 / V_i^2) (K the structure's: 1 at V = 0), bracketed on the speeds and refined
    (Bisplinghoff, Ashley & Halfman sec. 8-2)."""
    def stiffness(fd, aero: bool):
        n = fd.E.shape[0] // 2
        J = fd.J0 + (fd.Z_each(np.zeros(1), quasi_steady=True)[0].real if aero else 0.0)
        return -J[n:, :n]

    K = stiffness(fd_of(float(speeds[0])), False)

    def d(V):
        with linear_algebra("the static stiffness (divergence)"):
            return float(np.linalg.det(np.linalg.solve(K, stiffness(fd_of(float(V)), True))))

    vals = [d(V) for V in speeds]
    for i in range(1, speeds.size):
        if vals[i - 1] > 0 >= vals[i]:
            return float(bracketed_root(d, speeds[i - 1], speeds[i], xtol=1e-9 * speeds[i], rtol=1e-12))
    return None


def pk_method(family_qs: Family, speeds, rtol: float = 1e-5) -> FlutterResult:
    """p-k flutter (strips: Theodorsen) of a quasi-steady family with its couplings; divergence from the static
    (k = 0) limit. Where the family is a checked polynomial in the speed (flexsim.linear.speed_polynomial: an
    equilibrium that does not change with speed), the sweep evaluates it instead of linearizing at every speed,
    the crossings are evaluated on exact linearizations, and divergence comes from the static problem
    (divergence.py); otherwise every speed is linearized and divergence is found by the p method on the same
    family."""
    t0 = time.perf_counter()
    speeds = np.asarray(speeds, float)
    lins = {}

    def linear_at(V):  # each speed linearized once: the sweep's, the fit's and the refinements' speeds
        V = float(V)
        if V not in lins:
            lins[V] = family_qs(V)
        return lins[V]

    lin0 = linear_at(speeds[0])
    desc = lin0.description
    b_ref = desc.reference_semichord
    starts, modes = start_modes(lin0)
    n_states = int(starts[0][1].size) if starts else 0
    in_model = all(c.transfer.in_model for c in lin0.couplings or ())

    exact = {}

    def exact_of(V):
        if V not in exact:
            exact[V] = frequency_domain(linear_at(V))
        return exact[V]

    poly, why = fit_family(linear_at, float(speeds[0]), float(speeds[-1])) if speeds.size > 8 else \
        (None, "")
    stopped = ""
    if poly is None:  # every speed linearized: the sweep ends where the equilibria do, as the p method's
        for i, V in enumerate(speeds):
            try:
                exact_of(float(V))
            except AnalysisError as e:
                if i < 2:
                    raise
                stopped, speeds = f"sweep stopped at {V:.6g} m/s: {e}", speeds[:i]
                break
    fd_of = poly.frequency_domain if poly is not None else exact_of
    # the modes the aerodynamic grid covers at the lowest speed, and the groups it covers from a later one
    coverage, first = _coverage(lin0, starts, modes, speeds)
    group = {g: [j for j, i in enumerate(first) if i == g] for g in sorted(set(first)) if g < speeds.size}
    main = group.pop(0, [])
    late_starts = {g: ([starts[j] for j in js], [modes[j] for j in js]) for g, js in group.items()}
    starts, modes = [starts[j] for j in main], [modes[j] for j in main]
    pk = pk_module.pk_method(fd_of, speeds, starts, modes, b_ref, rtol, exact_of=exact_of)
    res = FlutterResult(str(lin0.view), "US", "pk", transfer_name(lin0), n_states, speeds=speeds)
    if coverage is not None:
        _follow_late(coverage, late_starts, pk, fd_of, exact_of, speeds, b_ref, rtol)
        res.coverage = coverage
        if coverage.truncated:
            res.notes.append(f"p-k: modes above {coverage.truncation:.6g} rad/s (beyond the aerodynamic grid's "
                             f"reduced frequencies at {speeds[-1]:.6g} m/s) are not followed: "
                             f"{', '.join(m.mode.name for m in coverage.truncated)}")
        if coverage.late:
            res.notes.append(f"p-k: modes above {coverage.limit(speeds[0]):.6g} rad/s at {speeds[0]:.6g} m/s are "
                             f"followed from the speed at which the aerodynamic grid covers them: "
                             f"{coverage.late_text()}")
    if pk.flutter and not (coverage is not None and coverage.unstable_below(pk.flutter[0][0])):
        V, om, mode, fd = pk.flutter[0]  # (a late mode unstable where first followed at or below it: lower)
        res.flutter = Instability(V, mode, None, om, om * b_ref / V, False, fd.linear.point)
    if coverage is not None:
        res.undetermined = coverage.failure(res.flutter.speed if res.flutter else None) or ""
    bad = [m.name for m in pk.modes if not m.converged.all()]
    if bad:
        res.notes.append(f"k iteration did not converge at some speeds for: {', '.join(bad)}")
    res.notes += pk.notes
    if not in_model:
        if lin0.has_rigid_body():
            res.notes.append("no divergence: the static problem of a free aircraft is its trim")
        else:
            Vd = _static_divergence_fd(fd_of, speeds)
            res.divergence = Instability(Vd, Mode("other", "static")) if Vd is not None else None
        res.stopped = stopped
    elif poly is not None and not lin0.has_rigid_body():
        crossing, notes = static_divergence(poly.parts["J"], linear_at)
        res.notes += notes
        res.divergence = _instability(crossing, b_ref) if crossing is not None else None
    else:  # no speed linearized twice (the p-k's, and those the p method's refinement asks for again)
        static = p_method(linear_at, speeds, "US", rtol, divergence_only=True)
        res.divergence = static.divergence
        res.stopped = stopped or static.stopped
    res.branches = [Branch(m.mode, m.p.real, m.p.imag, m.k) for m in pk.modes]
    res.seconds = time.perf_counter() - t0
    return res


def vg_method(lin: LinearModel, vacuum: LinearModel, k_grid, unsteady: bool = True, g_s: float = 0.0,
              speed_range: tuple[float, float] | None = None) -> FlutterResult:
    """V-g (k method) with Theodorsen's C(k) (US) or C = 1 (QS), on an elastic quasi-steady linear model at a
    reference speed (with its couplings) and the same model in vacuum. With ``speed_range``, the
    flutter is the lowest crossing inside it (the k grid maps to speeds far outside the range asked for;
    crossings beyond it are notes, as the other methods see nothing there); so is the divergence."""
    t0 = time.perf_counter()
    so = vg_module.second_order(lin, vacuum, unsteady)
    with linear_algebra(f"the structural modes of {lin.view}"):
        w2, vec = np.linalg.eig(np.linalg.solve(so.M, so.K))
    order = np.argsort(w2.real)
    vec = vec[:, order].real
    n = so.M.shape[0]
    # the vacuum modes named on the model's [q; qd] coordinates
    e = Eigen(np.sqrt(np.abs(w2[order].real)) * 1j, np.vstack([vec, np.zeros_like(vec)]), vacuum)
    modes = classify(e)
    vg = vg_module.vg_method(so, k_grid, modes, vec, g_s)
    res = FlutterResult(str(lin.view), "US" if unsteady else "QS", "vg", transfer_name(lin) if unsteady else
                        "quasi-steady", 2 * n, k=vg.k, omega_ref=float(np.sqrt(abs(w2[order][0].real))))
    lo, hi = speed_range if speed_range is not None else (0.0, np.inf)
    inside = [f for f in vg.flutter if lo <= f[0] <= hi]
    beyond = [f for f in vg.flutter if not lo <= f[0] <= hi]
    if inside:
        V, om, k, mode = inside[0]
        res.flutter = Instability(V, mode, None, om, k)
    if beyond:
        res.notes.append("V-g crossings outside " + f"{lo:.6g}-{hi:.6g} m/s, not reported: " +
                         ", ".join(f"{m.name} at {V:.4g} m/s" for V, _, _, m in beyond[:4]) +
                         (f" and {len(beyond) - 4} more" if len(beyond) > 4 else ""))
    if vg.divergence is not None and lo <= vg.divergence <= hi:
        res.divergence = Instability(vg.divergence, Mode("other", "static"))
    elif vg.divergence is not None:
        res.notes.append(f"V-g: static divergence at {vg.divergence:.6g} m/s, outside {lo:.6g}-{hi:.6g} m/s")
    res.notes += vg.notes
    res.branches = [Branch(m.mode, g=m.g, omega=m.omega, V=m.V) for m in vg.modes]
    if res.flutter is None and speed_range is not None and np.isfinite(frequency_limit(lin)):
        res.undetermined = _vg_clearance(vg, float(np.max(k_grid)), lo, hi, so.b_ref)
    res.seconds = time.perf_counter() - t0
    return res


def _vg_clearance(vg: vg_module.VGResult, k_top: float, lo: float, hi: float, b_ref: float) -> str:
    """Why V-g on a frequency-limited transfer (the panels' grid) cannot clear ``lo``-``hi`` (empty: it can): a
    mode reaches only the speeds V = omega b / k of the k grid, from omega b / k_top up, so one whose lowest speed is
    above ``lo`` is not known below it, and one whose lowest speed is above ``hi`` with a reduced frequency at ``hi``
    below K_CLEAR could flutter there unseen (coverage.py, the rule of p-k's clearance)."""
    late, unseen = [], []
    for m in vg.modes:
        i = int(np.argmax(vg.k))  # the highest k: each mode's lowest speed
        V0, om = float(m.V[i]), float(m.omega[i])
        if not (np.isfinite(V0) and np.isfinite(om)) or V0 <= lo:
            continue
        if V0 <= hi:
            late.append(f"{m.name} (from {V0:.4g} m/s)")
        elif om * b_ref / hi < K_CLEAR:
            unseen.append(f"{m.name} ({om:.4g} rad/s, k = {om * b_ref / hi:.3g} at {hi:.6g} m/s)")
    if not (late or unseen):
        return ""
    what = "; ".join(x for x in (f"reached only at higher speeds: {', '.join(late)}" if late else "",
                                 f"beyond the k grid at every speed, below k = {K_CLEAR}: {', '.join(unseen)}"
                                 if unseen else "") if x)
    return (f"no flutter is not established between {lo:.6g} and {hi:.6g} m/s: the k grid ends at {k_top:.4g} "
            f"(the panels' grid or k_range.max), so modes are {what}")

