"""What each root of a linear model is: typed modes (kind, component, symmetry, motion, index) and their names.

Rigid-body modes are the flight-dynamic modes: most of their kinetic energy in the motion of the mean axes
(rigid_content: the rigid motion with the root's momentum; a free vibration has none), and little strain energy
(under a quarter of the kinetic) or slow (|lambda| below a fifth of the lowest structural frequency). Each is
named as follows. Lateral ones are named from the rigid-body content of their eigenvectors (the body states made
dimensionless: velocities by V, rates by V/c, positions by c), not from their rank: a lateral aperiodic root is
the roll subsidence when its roll rate exceeds its yaw rate, else the spiral (in a coordinated spiral r = g phi /
V >> p = lambda phi); the lateral oscillation with the largest sideslip share is the Dutch roll; a longitudinal
oscillation is the phugoid when its speed share exceeds its angle-of-attack share (u/V against w/V: the phugoid
trades speed and pitch attitude at nearly constant angle of attack, Lanchester's omega = sqrt(2) g / V), else the
short period (angle of attack and pitch rate at nearly constant speed; Etkin & Reid 1996 sec. 6.2). A second
root earning a name already taken is numbered in its family ('lateral aperiodic 1'). The zero eigenvalues are position and heading. Elastic modes are
identified by the component group, symmetry and motion that hold most of their strain energy, numbered by
frequency: 'wing sym bending 1', 'htail anti torsion 1', 'fuselage vertical bending 1'; without a mirror symmetry
on the model's coordinates (one component, or an asymmetric aircraft) by the component name: 'wing torsion 1'.
Real roots of an elastic coordinate are overdamped (not numbered): 'overdamped structural' when the structural
damping holds them on the real axis (their structural dissipation |lambda| q^H D q at least half their strain
energy q^H K q; with stiffness-proportional D = (2 zeta / omega_1) K an element mode of frequency omega >> omega_1
has a damping ratio zeta omega / omega_1 and splits into a root near -2 zeta omega^2 / omega_1 and one near
-omega_1 / (2 zeta)), else 'overdamped' (by the aerodynamics); real roots dominated by lag states (judged with the
rigid-body states made dimensionless) are aerodynamic lag roots.
The ``name`` of a mode is for display; analyses read its typed fields.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..linear.model import LinearModel
from ..numerics import optimal_assignment
from .eigen import Eigen

LON = ("x_N", "z_D", "theta", "u", "w", "q")
LAT = ("y_E", "phi", "psi", "v", "p", "r")
ZERO_NAMES = {"x_N": "position x", "y_E": "position y", "z_D": "altitude", "psi": "heading",
              "phi": "bank", "theta": "pitch attitude"}
ZERO_SYMMETRY = {"x_N": "sym", "z_D": "sym", "theta": "sym", "y_E": "anti", "psi": "anti", "phi": "anti"}
KINDS = ("rigid", "zero", "elastic", "lag", "other")
LAG_RESIDUAL = 1e-3  # a complex root whose lag states nearly solve the lag equations alone is a lag root
STRUCTURAL_DISSIPATION = 0.5  # |lambda| q^H D q / q^H K q above which a real elastic root is overdamped structural


@dataclass(frozen=True)
class Mode:
    """One root's identity. ``kind``: 'rigid' (a flight-dynamic mode), 'zero' (a position or heading
    eigenvalue), 'elastic', 'lag' (aerodynamic lag root) or 'other'. Elastic modes carry ``component`` (the
    component group with a mirror symmetry, else the component's name), ``motion`` and ``index`` (by frequency;
    None when overdamped) and ``structural`` (overdamped by the structural damping: kept out of the flight-mode
    names, the flutter legends and the axis ranges); rigid ones ``flight_mode`` ('phugoid', 'short period',
    'Dutch roll', 'roll subsidence', 'spiral', ...). ``symmetry``: 'sym', 'anti' or '' (longitudinal
    rigid-body motion is 'sym', lateral 'anti')."""

    kind: str
    name: str
    symmetry: str = ""
    component: str | None = None
    motion: str | None = None
    index: int | None = None
    flight_mode: str | None = None
    structural: bool = False

    @property
    def rigid_body(self) -> bool:
        return self.kind in ("rigid", "zero")

    @property
    def overdamped(self) -> bool:
        return self.kind == "elastic" and self.index is None

    @property
    def overdamped_structural(self) -> bool:
        """A real root held on the real axis by structural damping (an exact beam's element mode, ...)."""
        return self.overdamped and self.structural

    def to_json(self) -> dict:
        return {"name": self.name, "kind": self.kind, "symmetry": self.symmetry, "component": self.component,
                "motion": self.motion, "index": self.index, "flight_mode": self.flight_mode,
                **({"overdamped_structural": True} if self.structural else {})}


def _rigid_scale(V: float, L: float) -> dict[str, float]:
    return {"u": 1 / V, "v": 1 / V, "w": 1 / V, "p": L / V, "q": L / V, "r": L / V, "x_N": 1 / L, "y_E": 1 / L,
            "z_D": 1 / L, "phi": 1.0, "theta": 1.0, "psi": 1.0}


def _velocities(lin: LinearModel, v_full: np.ndarray) -> tuple[np.ndarray, np.ndarray, int, float]:
    """A full-state vector's velocity part nu, the mass matrix M (identity without one), the number of body
    velocities leading nu, and the kinetic energy nu^H M nu."""
    lay = lin.layout
    vel = lay.velocities
    M = lin.point.mass_matrix
    nu = v_full[vel]
    nr = lay.groups["V"].size + lay.groups["omega"].size
    if M is None:
        M = np.eye(vel.size)
    return nu, M, nr, float(np.real(nu.conj() @ M @ nu))


def _velocity_energy(lin: LinearModel, v_full: np.ndarray) -> tuple[float, float]:
    """(total, rigid-body) kinetic energy of a full-state vector's velocity part in the mass matrix."""
    nu, M, nr, ek = _velocities(lin, v_full)
    ek_r = float(np.real(nu[:nr].conj() @ M[:nr, :nr] @ nu[:nr]))
    return ek, ek_r


def rigid_content(lin: LinearModel, v_full: np.ndarray) -> tuple[float, np.ndarray]:
    """Share of a full-state vector's kinetic energy in the motion of its mean axes, and that motion.

    The body velocities nu_r = [V; omega] plus the elastic velocities nu_e projected M-orthogonally on the
    rigid-body velocities give c = nu_r + M_rr^-1 M_re nu_e, the rigid motion with the vector's linear and angular
    momentum (M_rr c = M_rr nu_r + M_re nu_e); its share c^H M_rr c / nu^H M nu lies in [0, 1]: 1 for a
    rigid-body motion, 0 for a free vibration (no momentum), whatever the body does relative to the structure."""
    nu, M, nr, ek = _velocities(lin, v_full)
    Mrr = M[:nr, :nr]
    c = nu[:nr] + np.linalg.solve(Mrr, M[:nr, nr:] @ nu[nr:])
    er = float(np.real(c.conj() @ Mrr @ c))
    return (min(er / ek, 1.0) if ek > 0 else 1.0), c


def elastic_share(eig: Eigen, j: int) -> float:
    """Share of mode j's kinetic energy in the motion relative to its mean axes, 1 - rigid_content: 0 for a
    rigid-body motion, 1 for a free vibration; tells body-freedom flutter from a flight-dynamic instability
    (stability/sweep.py). It is nu_e^H (M_ee - M_er M_rr^-1 M_re) nu_e / nu^H M nu (the Schur complement of the
    rigid block, >= 0 for a positive definite M), in [0, 1]. The body-axis velocities' energy nu_r^H M_rr nu_r
    is no part of nu^H M nu: the cross term 2 Re nu_r^H M_re nu_e is negative when the structure moves against
    the body axes (a very flexible wing's mass swinging against the reference point), and 1 - nu_r^H M_rr nu_r /
    nu^H M nu, used before, fell below 0 (-0.35 on the flying wing of aircraft/flying_wing.toml at 25.3 m/s)."""
    lin = eig.linear
    if not lin.has_rigid_body():
        return 1.0
    return 1.0 - rigid_content(lin, eig.full_vectors(j))[0]


def _lag_coordinates(lin: LinearModel) -> np.ndarray:
    """Indices of the linear model's coordinates that are lag states (basis columns supported on lag states)."""
    lag = np.isin(lin.states, lin.layout.lag)
    if lin.basis is None:
        return np.flatnonzero(lag)
    on = np.abs(lin.basis) > 0
    return np.flatnonzero(on.any(axis=0) & ~on[~lag].any(axis=0))


def classify(eig: Eigen) -> list[Mode]:
    """The typed identity of every root of ``eig`` (module docstring). Complex lag roots (Peters inflow) are
    told apart by the lag equations: their lag states z nearly satisfy lambda z = J_zz z on their own,
    ||J_zz z - lambda z|| < LAG_RESIDUAL |lambda| ||z|| (a structural mode drives its lag states)."""
    lin = eig.linear
    desc = lin.description
    lay = desc.layout
    in_view = np.zeros(lay.n, bool)
    in_view[lin.states] = True
    symmetric = lin.mirror is not None
    q_states = lay.groups["q"]
    labels = {}  # full state index -> (group or component, motion, stiffness)
    for k, coord in enumerate(desc.coordinates):
        i = int(q_states[k])
        if in_view[i]:
            labels[i] = (coord.group if symmetric else coord.component, coord.motion, coord.stiffness,
                         coord.damping)
    lag_mask = np.zeros(lay.n, bool)
    lag_mask[lay.lag] = True
    lag_mask &= in_view
    rigid_in = [int(i) for i in lay.rigid if in_view[i]]
    V = max(lin.speed, 1.0)
    L = max(desc.reference_chord, 1.0)
    scale = _rigid_scale(V, L)
    row_scale = np.ones(lay.n)
    for s in rigid_in:
        row_scale[s] = scale[lay.names[s]]
    lam_scale = max(np.abs(eig.values).max(initial=1.0), 1.0)
    omega1 = desc.lowest_frequency
    vectors = eig.full_vectors()
    zo = _lag_coordinates(lin)
    Jzz = lin.J[np.ix_(zo, zo)] if zo.size else None
    kinds: list[tuple] = []
    for i, lam in enumerate(eig.values):
        v = vectors[:, i]
        real = abs(lam.imag) < 1e-9 * (1 + abs(lam))
        sym = ""
        if symmetric:
            vo = eig.vectors[:, i]
            Pv = lin.mirror @ vo
            if np.linalg.norm(vo - Pv) < 0.2 * np.linalg.norm(vo):
                sym = "sym"
            elif np.linalg.norm(vo + Pv) < 0.2 * np.linalg.norm(vo):
                sym = "anti"
        # the lag share is judged on the vector with the rigid-body states made dimensionless (velocities
        # by V, rates by V/c, positions by c): in raw units drift in u, w or altitude hides a lag mode
        vs = v * row_scale
        if lag_mask.any() and real and np.linalg.norm(vs[lag_mask]) > 0.5 * np.linalg.norm(vs):
            kinds.append(("lag", sym))
            continue
        if Jzz is not None and not real:
            z = eig.vectors[zo, i]
            nz = np.linalg.norm(z)
            if nz > 0 and np.linalg.norm(Jzz @ z - lam * z) < LAG_RESIDUAL * abs(lam) * nz:
                kinds.append(("lag", sym))
                continue
        # a rigid-body mode moves the mean axes (most of its kinetic energy in the rigid motion with its
        # momentum), a free vibration does not, however much it moves the body relative to the structure
        es = sum(k * abs(v[s]) ** 2 for s, (_, _, k, _) in labels.items())
        ds = sum(d * abs(v[s]) ** 2 for s, (_, _, _, d) in labels.items())
        rigid_share, rates = rigid_content(lin, v) if rigid_in else (0.0, None)
        # held on the real axis by the structural damping, and moving the structure more than the body
        structural = bool(real and es > 0 and abs(lam) * ds >= STRUCTURAL_DISSIPATION * es and rigid_share < 0.5)
        zero = abs(lam) < 1e-10 * lam_scale
        # and it stores little strain energy (an elastic mode as much as kinetic), or is slow (far below the
        # lowest structural frequency, where it carries quasi-static deflections)
        strain_ratio = es / ek if rigid_in and (ek := _velocity_energy(lin, v)[0]) > 0 else 0.0
        slow = abs(lam) < 0.2 * omega1
        if rigid_in and (zero or (not structural and rigid_share > 0.5 and (strain_ratio < 0.25 or slow))):
            comp = {lay.names[s]: abs(v[s]) * scale[lay.names[s]] for s in rigid_in}
            # the body's velocities and rates as the mean axes' (the rigid motion with the root's momentum)
            for n, c in zip(("u", "v", "w", "p", "q", "r"), rates):
                if n in comp:
                    comp[n] = abs(c) * scale[n]
            lon = sum(comp[n] ** 2 for n in LON if n in comp)
            lat = sum(comp[n] ** 2 for n in LAT if n in comp)
            if zero:
                kinds.append(("zero", sym, comp))
            else:
                # a pair split off the real axis by a lag root (damping ratio ~1) is still a subsidence
                aperiodic = real or -lam.real > 0.995 * abs(lam)
                axis = "lon" if (sym == "sym" or (not sym and lon >= lat)) else "lat"
                kinds.append(("rigid", sym, axis, aperiodic, abs(lam), comp))
            continue
        e: dict[tuple[str, str], float] = {}
        for s, (group, motion, k, _) in labels.items():
            e[(group, motion)] = e.get((group, motion), 0.0) + k * abs(v[s]) ** 2
        if not e or max(e.values()) == 0:
            kinds.append(("other", sym))
            continue
        group, motion = max(e, key=e.get)
        kinds.append(("elastic", sym, group, motion, 0.0 if real else abs(lam.imag), structural))
    return _identify(kinds)


def _flight_name(axis: str, aperiodic: bool, comp: dict[str, float]) -> tuple[str | None, float]:
    """The flight mode a rigid-body root's content makes it (module docstring), with the share of that content
    (which of two claimants keeps the name); None for a longitudinal aperiodic root."""
    c = {n: comp.get(n, 0.0) for n in ("u", "w", "v", "p", "r", "phi", "psi")}
    if axis == "lon":  # oscillations by speed against angle of attack; aperiodic roots are numbered
        if aperiodic:
            return None, 0.0
        total = c["u"] + c["w"] or 1.0
        return ("phugoid", c["u"] / total) if c["u"] > c["w"] else ("short period", c["w"] / total)
    if aperiodic:
        total = c["p"] + c["r"] or 1.0
        return ("roll subsidence", c["p"] / total) if c["p"] > c["r"] else ("spiral", c["r"] / total)
    total = np.sqrt(sum(c[n] ** 2 for n in ("v", "p", "r", "phi", "psi"))) or 1.0
    return "Dutch roll", c["v"] / total


def _identify(kinds: list[tuple]) -> list[Mode]:
    out: list[Mode | None] = [None] * len(kinds)
    for i, k in enumerate(kinds):
        if k[0] == "lag":
            out[i] = Mode("lag", "aero lag", k[1])
        elif k[0] == "other":
            out[i] = Mode("other", "mode", k[1])
    # zero eigenvalues: each a distinct position/heading name by assignment on the state shares
    zeros = [i for i, k in enumerate(kinds) if k[0] == "zero"]
    if zeros:
        cand = list(ZERO_NAMES)
        cost = np.array([[-kinds[i][2].get(c, 0.0) for c in cand] for i in zeros])
        rows, cols = optimal_assignment(cost)
        for r, c in zip(rows, cols):
            out[zeros[r]] = Mode("zero", ZERO_NAMES[cand[c]], ZERO_SYMMETRY[cand[c]], flight_mode=ZERO_NAMES[cand[c]])
        for r in set(range(len(zeros))) - set(rows.tolist()):
            out[zeros[r]] = Mode("zero", "zero", kinds[zeros[r]][1])
    # rigid-body modes: each named from its eigenvector's rigid-body content (flight_name); a second root of a
    # family earning a name already taken by a root of stronger content is numbered within its family
    best: dict[str, tuple[float, float]] = {}  # name -> (content, |lambda|) of its holder
    named = {}
    for i, k in enumerate(kinds):
        if k[0] == "rigid":
            name, content = _flight_name(k[2], k[3], k[5])
            named[i] = name
            mag = round(k[4], 9)
            if name is not None and (name not in best or content > best[name][0]):
                best[name] = (content, mag)
    generic: dict[tuple, list] = {}
    for i, k in enumerate(kinds):
        if k[0] == "rigid" and (
                named[i] is None or best[named[i]][1] != round(k[4], 9)):
            generic.setdefault((k[2], k[3]), set()).add(round(k[4], 9))
    generic = {key: sorted(v) for key, v in generic.items()}
    for i, k in enumerate(kinds):
        if k[0] != "rigid":
            continue
        axis, aperiodic, mag = k[2], k[3], round(k[4], 9)
        name = named[i]
        if name is None or best[name][1] != mag:
            j = generic[(axis, aperiodic)].index(mag) + 1
            name = f"{'longitudinal' if axis == 'lon' else 'lateral'} {'aperiodic' if aperiodic else 'oscillation'} {j}"
        out[i] = Mode("rigid", name, "sym" if axis == "lon" else "anti", flight_mode=name)
    # elastic modes: oscillatory ones numbered by frequency within each (group, symmetry, motion); real roots of
    # an elastic coordinate (overdamped by the aerodynamics, or a lag root carrying the coordinate) are not
    freqs: dict[tuple, list] = {}
    for k in kinds:
        if k[0] == "elastic" and k[4] > 0:
            freqs.setdefault((k[1], k[2], k[3]), set()).add(round(k[4], 9))
    freqs = {key: sorted(v) for key, v in freqs.items()}
    for i, k in enumerate(kinds):
        if k[0] != "elastic":
            continue
        sym, group, motion, w, structural = k[1], k[2], k[3], k[4], k[5]
        label = f"{group} {sym} {motion}" if sym else f"{group} {motion}"
        if w > 0:
            index = freqs[(sym, group, motion)].index(round(w, 9)) + 1
            out[i] = Mode("elastic", f"{label} {index}", sym, group, motion, index)
        else:
            tag = "overdamped structural" if structural else "overdamped"
            out[i] = Mode("elastic", f"{label} {tag}", sym, group, motion, None, structural=structural)
    return out
