"""The steady vortex lattice as a model part: horseshoe vortices on the panels of every lifting component
(flexsim/aero/panels/lattice.py, each component's ``panels`` layout), all surfaces solved together, so that the
tails see the wings' wake (downwash and sidewash are results of the lattice, not inputs: the aircraft file's
[downwash] table is for strips and unused here).

Per panel j (Katz & Plotkin, Low-Speed Aerodynamics, 2nd ed., ch. 12; aero/panels/vlm.py):

- normalwash at its collocation point (three-quarter chord), a material point of the structure (the point map,
  structure/points.py, at the panel's address: owner component, span s, chordwise offset):
  w_j = n_j . (v_wind - v_j) / U, with v_j the point's velocity (body motion and elastic rates), n_j the panel's
  normal (built-in twist and camber) turned by a control's deflection about its hinge axis (Rodrigues' rotation,
  + trailing edge down) and then by the section's rotation there, and U the aircraft's airspeed;
- pressure coefficients cp = Q(M) w, Q(M) = -A(M)^-1 PanelAero's influence matrix of the undeformed lattice with
  Prandtl-Glauert compressibility at the operating point's Mach number (0 when the aircraft's [compressibility]
  model is 'none', as the strips' factor is 1 then);
- loads at its load point (the bound vortex's midpoint, a material point too): the pressure force
  q A_j cp_j n_j along the normal turned there, less its part along the local flow (which the leading-edge
  suction cancels in linear theory: a flat plate has no drag but the induced one); the induced drag from the
  Trefftz plane,
  D / q = g . (K g), g = cp l / 2 (Munk; aero/panels/vlm.py trefftz_matrix), shared among the panels as
  g_j (K g)_j, and the sections' profile drag q A_j cd0, both along the air's velocity at the load point.
  The loads reach the generalized forces by their virtual work through the point map (Assembly loads).

The spline (structures with linear kinematics): the load points' map B (3 per point by the elastic coordinates,
r_j = a_j + B_j q) maps the displacements to the panels and its transpose the panel forces to the generalized
forces, Q = B^T f, so the virtual work f . (B dq) = Q . dq holds exactly; the collocation points' B_c and section
rotations R_c (the slopes) give the normalwash's elastic part from the same map. Exact beams: the points are
the deformed ones (their section's exact pose), so normals and velocities are those of the deformed state.

The influence matrix is that of the undeformed lattice: what the deformation changes in the geometry of the
vortices (the bound vortices and wake moving with the bending, e.g. a wing's dihedral from its deflection)
is neglected; the deformation enters through the normals and the motion of the collocation points.

How the Mach-dependent influence matrix enters one CasADi model for every Mach number: as parameters. The
model's p holds, after rho, fc, g and load_scale, the n x n entries of Q(M) (column-major), given as numbers at
each operating point by ``parameters(mach)`` (computed once per Mach number and kept), so cp = reshape(p) w is
one dense product in the model and its jacobians are exact; a model needs no rebuild per Mach number and no
interpolation in it. The cost is a graph of n^2 products in the model (a few hundred panels).

A component without a mirror twin (a half model: a cantilever wing rooted at a wall, as Goland's) gets its mirror
image as panels of the lattice with the mirror motion (a reflection plane): the image's normalwash equals its
original's, so its pressures come from Q_real,real + Q_real,image; only the real panels load the structure.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ...aero.panels.lattice import Lattice, aircraft_lattice
from ...aero.panels.vlm import VortexLattice, trefftz_matrix
from ...structure.assembly import interpolate_stations
from .base import AERODYNAMIC, AeroBuilt, AeroPart, Assembly, dm, rodrigues

WIND_AXES = ("north", "east", "down")
TWINS = {"right": "left", "left": "right"}


def panel_components(spec) -> list:
    """The components that carry panels: lifting surfaces (not fuselages) with strips and a chord."""
    return [c for c in spec.components
            if c.kind != "fuselage" and c.n_strips > 0 and any(st.chord > 0 for st in c.stations)]


def half_models(comps) -> list[str]:
    """The names of the panel components without a mirror twin (same kind, the other side) among them: the
    lattice gets their mirror images (a reflection plane at y = 0)."""
    sides = {(c.kind, c.side) for c in comps}
    return [c.name for c in comps if c.side in TWINS and (c.kind, TWINS[c.side]) not in sides]


class VortexLatticeAero(AeroPart):
    """The steady vortex lattice on every lifting component (module docstring)."""

    key = "vlm"
    frequency_domain = False  # steady: p-k and V-g take the doublet lattice's Q(k, M)
    couples_every_point = True  # each panel's load reads every panel's normalwash (the influence matrix)

    def __init__(self, spec, structure, images: list[str] | None = None):
        """``images``: the components paneled with their mirror image (default ``half_models``)."""
        self.spec = spec
        comps = panel_components(spec)
        self.components = [c.name for c in comps]
        self.images = half_models(comps) if images is None else list(images)
        self.lattice: Lattice = aircraft_lattice(spec, {c.name: c.panels for c in comps}, self.images)
        lat = self.lattice
        self.real = np.flatnonzero(~lat.mirrored)
        image = np.full(lat.n, -1)  # the real panel each image panel mirrors
        for name in self.images:
            image[lat.surface(name, True).panels] = lat.surface(name, False).panels
        self._image_of = image
        self._vl = VortexLattice(lat)
        self._q: dict[float, np.ndarray] = {}
        K = trefftz_matrix(lat) if lat.n else np.zeros((0, 0))
        self.trefftz = self._fold(K)  # D / q = g . (K_eff g) over the real panels (their images' share included)
        self._points = lat.collocation[self.real]
        owner = np.asarray(lat.owner)[self.real]
        self.owner_names = [lat.components[i] for i in owner]
        # the sections' profile drag coefficient at each real panel's load point
        self.cd0 = np.zeros(self.real.size)
        by_name = {c.name: c for c in comps}
        for i, j in enumerate(self.real):
            c = by_name[self.owner_names[i]]
            self.cd0[i] = float(interpolate_stations(c, np.clip([lat.s_load[j]], 0.0, c.length))["cd0"][0])
        # each real panel's control: (input index name, gain, hinge axis) or None
        self.control_of: list = [None] * self.real.size
        where = {int(j): i for i, j in enumerate(self.real)}
        for cp in lat.controls:
            for p, axis in zip(cp.panels, cp.axis):
                if int(p) in where:
                    self.control_of[where[int(p)]] = (cp.input, cp.gain, np.asarray(axis, float))

    # ------------------------------------------------------------------ numbers
    def _fold(self, M: np.ndarray) -> np.ndarray:
        """M on the real panels with each image's column added to its original's (mirror motion)."""
        r = self.real
        out = M[np.ix_(r, r)].copy()
        pos = {int(j): i for i, j in enumerate(r)}
        for k in np.flatnonzero(self._image_of >= 0):
            out[:, pos[int(self._image_of[k])]] += M[r, k]
        return out

    @property
    def n(self) -> int:
        return int(self.real.size)

    def qjj(self, mach: float) -> np.ndarray:
        """Q_eff(M) (n, n): the real panels' pressure coefficients per unit normalwash of the real panels (their
        images moving as their mirrors), PanelAero's influence matrix at Mach ``mach``, kept per Mach number."""
        key = float(mach)
        if key not in self._q:
            self._q[key] = self._fold(self._vl.qjj(key))
        return self._q[key]

    @property
    def n_parameters(self) -> int:
        return self.n * self.n

    def parameters(self, mach: float) -> np.ndarray:
        return self.qjj(mach).ravel(order="F")  # CasADi's reshape is column-major

    # ------------------------------------------------------------------ the part's interface
    @property
    def lag_states(self) -> dict[str, int]:
        return {c.name: 0 for c in self.spec.components}

    @property
    def n_wind_points(self) -> int:
        return self.n

    @property
    def wind_points(self) -> np.ndarray:
        """The real panels' undeformed collocation points (body axes)."""
        return self._points

    def wind_names(self, structure) -> tuple[str, ...]:
        count: dict[str, int] = {}
        out = []
        for comp in self.owner_names:
            count[comp] = count.get(comp, 0) + 1
            out += [f"{comp}.panel{count[comp]}.wind_{a}" for a in WIND_AXES]
        return tuple(out)

    @property
    def aero_model(self) -> str:
        return "vortex-lattice"

    def chord_weights(self) -> tuple[np.ndarray, np.ndarray]:
        """Per chordwise strip of real panels its width and chord (their width-weighted mean: S / b, as strips)."""
        lat, w, c = self.lattice, [], []
        for sf in lat.surfaces:
            if sf.mirrored:
                continue
            for j in range(sf.ny):
                idx = sf.start + j * sf.nx + np.arange(sf.nx)
                chord = float(lat.chord[idx].sum())
                w.append(float(lat.area[idx].sum()) / chord)
                c.append(chord)
        return np.array(w), np.array(c)

    def normalwash(self, a: Assembly):
        """Per real panel: (its load point, its normal there, the air's velocity relative to the load point, and
        the normalwash w_j at its collocation point) as expressions, and U."""
        lat, pm, V, w, qd = self.lattice, a.points, a.V, a.omega, a.qd
        va = V - a.mean_wind_body()
        U = ca.sqrt(ca.dot(va, va) + 1e-12)
        rows = []
        for i, j in enumerate(self.real):
            name = self.owner_names[i]
            n0 = lat.normal[j]
            ctrl = self.control_of[i]
            if ctrl is not None:
                n0 = rodrigues(n0, ctrl[2], ctrl[1] * a.u[a.controls.index(ctrl[0])])
            pc = pm.at(name, float(lat.s_colloc[j]), lat.offset_colloc[j])
            pl = pm.at(name, float(lat.s_load[j]), lat.offset_load[j])
            wind_b = ca.mtimes(a.Cbi, a.wind_of(self.key, i))
            wn = ca.dot(pc.rotate(n0), wind_b - pc.velocity(V, w, qd)) / U
            rows.append((pc, pl, pl.rotate(n0), wind_b - pl.velocity(V, w, qd), wn))
        return rows, U

    def quasi_steady_pressures(self, a: Assembly):
        """(rows, U, cp) of the normalwash rows, the airspeed and the lattice's pressures cp = Q(M) w (Q(M) the
        model's parameters); cp None without panels."""
        rows, U = self.normalwash(a)
        n = self.n
        if not n:
            return rows, U, None
        wn = ca.vertcat(*[r[4] for r in rows])
        Q = ca.reshape(a.parameters_of(self.key, n * n), n, n)
        return rows, U, ca.mtimes(Q, wn)

    def build(self, a: Assembly) -> AeroBuilt:
        rows, U, cp = self.quasi_steady_pressures(a)
        if cp is None:
            return AeroBuilt()
        self.add_loads(a, rows, cp, U, a.loads[AERODYNAMIC])
        return AeroBuilt([], [r[0].r for r in rows])

    def add_loads(self, a: Assembly, rows, cp, U, loads, cp_drag=None) -> None:
        """The panels' pressure forces, induced and profile drag at their load points (module docstring); the
        induced drag from ``cp_drag`` (default ``cp``: a part whose pressures are an open input keeps the Trefftz
        plane's drag on their steady value)."""
        lat = self.lattice
        area, chord = lat.area[self.real], lat.chord[self.real]
        qdyn = 0.5 * a.rho * U * U
        g = (cp if cp_drag is None else cp_drag) * dm(0.5 * chord)
        Kg = ca.mtimes(dm(self.trefftz), g)
        owner_index = {name: a.component_index(name) for name in self.components}
        for i, (pc, pl, n_l, vrel, _) in enumerate(rows):
            e_air = vrel / ca.sqrt(ca.dot(vrel, vrel) + 1e-12)
            drag_area = g[i] * Kg[i] + area[i] * self.cd0[i]
            # the pressure force across the flow (its part along the flow is the leading-edge suction's to cancel,
            # linear theory), the Trefftz plane's induced drag and the profile drag along it
            f = qdyn * (area[i] * cp[i] * (n_l - ca.dot(n_l, e_air) * e_air) + drag_area * e_air)
            loads.force(f, pl.r, pl, owner_index[self.owner_names[i]])
