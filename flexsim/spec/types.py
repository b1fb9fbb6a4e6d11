"""Plain typed aircraft description, SI units and radians throughout.

These objects are what the rest of flexsim consumes. They are built by
:func:`flexsim.spec.load_aircraft` from a validated TOML file (degrees in the file,
radians here) or directly in code (e.g. :func:`flexsim.spec.typical_section`).

Axes: body axes x forward, y right, z down (flight-mechanics convention), origin at
the aircraft reference point O. Inertia tensors are J = [[Ixx, -Ixy, -Ixz], [-Ixy,
Iyy, -Iyz], [-Ixz, -Iyz, Izz]] with products of inertia Ixy = int x y dm.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import OutsideRange, SpecError

COMPONENT_KINDS = ("wing", "htail", "vtail", "fuselage")
SIDES = ("right", "left", "up", "down", "fore", "aft")
SHAPE_FAMILIES = ("eigen", "polynomial", "rigid")
CONTROL_INPUTS = ("elevator", "aileron", "rudder", "flap", "canard")
CHORDWISE_SPACINGS = ("uniform", "cosine")  # panel spacings (flexsim/aero/panels/lattice.py)
SPANWISE_SPACINGS = ("uniform", "cosine", "half_cosine")
SECTIONS = ("streamwise", "normal")


@dataclass(frozen=True)
class PanelLayout:
    """How a lifting component is divided into panels (flexsim/aero/panels/lattice.py): ``nx`` chordwise, ``ny``
    spanwise, their spacings and the direction of the section lines. A file's component that does not give ``ny``
    gets it from ``default_spanwise_panels`` (spec/schema.py ComponentFile.panel_layout); 12 is its least."""

    nx: int = 8
    ny: int = 12
    chordwise: str = "uniform"  # uniform | cosine
    spanwise: str = "uniform"  # uniform | cosine | half_cosine
    sections: str = "streamwise"  # streamwise | normal

    def __post_init__(self):
        if self.nx < 1 or self.ny < 1:
            raise SpecError(f"panels: nx and ny must be >= 1 (got nx = {self.nx}, ny = {self.ny})")
        for key, value, allowed in (("chordwise", self.chordwise, CHORDWISE_SPACINGS),
                                    ("spanwise", self.spanwise, SPANWISE_SPACINGS),
                                    ("sections", self.sections, SECTIONS)):
            if value not in allowed:
                raise SpecError(f"panels: {key} = {value!r} is not one of {', '.join(allowed)}")


PANEL_ASPECT_MAX = 3.0  # the largest spanwise / chordwise side of a panel the default spanwise count allows


def default_spanwise_panels(nx: int, length: float, mean_chord: float, n_breaks: int) -> int:
    """``ny`` of a lifting component whose file does not give it: the layout's default (12), or more so that a
    panel of the mean chord is at most PANEL_ASPECT_MAX times as wide (along the elastic axis) as it is long,
    ny >= nx L / (PANEL_ASPECT_MAX c_mean), and so that every interior station and control edge has a panel edge
    (ny >= n_breaks + 1). The doublet lattice's boxes should be nearly square, with an aspect ratio below about 3
    (Rodden & Johnson, MSC Nastran Aeroelastic Analysis User's Guide, 1994, sec. 2.3, its modelling guidelines): the
    lattice's lift and its flutter speeds converge spanwise only then (README "The doublet lattice in the model",
    Patil's HALE wing: 26.6 m/s at boxes of aspect ratio 10.7)."""
    rule = int(np.ceil(nx * length / (PANEL_ASPECT_MAX * mean_chord) - 1e-9)) if mean_chord > 0 else 1
    return max(PanelLayout.ny, rule, n_breaks + 1)


@dataclass(frozen=True)
class Station:
    """Section properties at span coordinate ``s`` (m from the root along the elastic axis).

    Properties vary linearly between stations.
    """

    s: float  # m
    EI_flap: float = 0.0  # N m^2, out-of-plane bending stiffness
    EI_chord: float = 0.0  # N m^2, in-plane (chordwise) bending stiffness
    GJ: float = 0.0  # N m^2, torsional stiffness
    EA: float = 0.0  # N, axial stiffness (exact beams: the elements stretch when it is > 0; modal beams: unused)
    m: float = 0.0  # kg/m, mass per unit length
    I_theta: float = 0.0  # kg m, torsional mass moment of inertia per length about the elastic axis
    cg_offset: float = 0.0  # m, section centre of mass aft of the elastic axis
    chord: float = 0.0  # m, chord normal to the elastic axis (0: no aerodynamics here)
    ea: float = 0.25  # elastic-axis position, fraction of chord aft of the leading edge
    ac: float = 0.25  # aerodynamic centre, fraction of chord aft of the leading edge
    cla: float = 2.0 * np.pi  # 1/rad, section lift-curve slope
    cl0: float = 0.0  # section lift coefficient at zero angle of attack
    cm0: float = 0.0  # section moment coefficient about the aerodynamic centre (nose up +)
    cd0: float = 0.0  # section profile drag coefficient
    k_drag: float = 0.0  # section drag polar factor: cd = cd0 + k_drag cl^2
    twist: float = 0.0  # rad, built-in twist (nose up +), added to the incidence
    k_flap: float = 0.0  # N/m per m, elastic foundation in flap (plunge) direction
    k_torsion: float = 0.0  # N m/rad per m, elastic foundation in torsion
    curvature_flap: float = 0.0  # 1/m, exact beams: initial curvature of the elastic axis towards the upper surface
    curvature_chord: float = 0.0  # 1/m, exact beams: initial curvature towards +e2 (the leading edge)


@dataclass(frozen=True)
class ControlSurface:
    """A trailing-edge control surface on a span range of its component."""

    name: str
    input: str  # which aircraft control input drives it (elevator, aileron, rudder, ...)
    s_start: float  # m
    s_end: float  # m
    effectiveness: float  # d(alpha_eff)/d(delta): change of effective angle of attack per rad of deflection
    cm_delta: float = 0.0  # d(cm_ac)/d(delta) per rad
    gain: float = 1.0  # local deflection = gain * input (sign convention: + = trailing edge down)
    max_deflection: float = np.deg2rad(25.0)  # rad


@dataclass(frozen=True)
class SlenderBody:
    """The cross-section areas S(s) = pi r(s)^2 of a fuselage component (r linear between the given points, s along
    the component from its root) for its slender-body loads (Munk 1924; flexsim/aero/slender_body.py), integrated at
    ``n_points`` Gauss points."""

    s: tuple[float, ...]  # m
    radius: tuple[float, ...]  # m, equivalent radius of the cross-section area
    n_points: int = 16

    def area(self, s) -> np.ndarray:
        return np.pi * np.interp(s, self.s, self.radius) ** 2


@dataclass(frozen=True)
class Downwash:
    """The wing's wake at the tails (flexsim/aero/downwash.py): ``model`` 'none' (no wake), 'horseshoe' (every
    strip of the ``wings`` a horseshoe vortex of its circulation, the velocity it induces at the 3/4-chord points
    of the ``tails``' strips) or 'gradient' (a uniform downwash angle eps = deps_dcl C_L,w at the tails, C_L,w
    from the wings' strips); ``lag``: that velocity is the wing's at t - dx/V (first order in dx/V)."""

    model: str = "none"  # none | horseshoe | gradient
    wings: tuple[str, ...] = ()
    tails: tuple[str, ...] = ()
    lag: bool = True
    core_radius: float = 0.0  # m, vortex core (Scully) smoothing the legs' 1/h near them
    body_radius: float = 0.0  # m, the wings' trailing vorticity inboard of |y| = body_radius leaves at the junction
    deps_dcl: float = 0.0  # model 'gradient': d eps / d C_L of the wing (rad per unit C_L)


@dataclass(frozen=True)
class Component:
    """A flexible component: a beam cantilevered to the body axes at ``root``.

    Component frame (columns of :attr:`frame` in body axes): e1 along the elastic
    axis, outward from the root; e2 the section's forward chord direction (towards the
    leading edge); e3 = e1 x e2. Flap displacement is along e3, chord displacement along
    e2, twist about e1. ``up`` is the section's upper-surface normal (+e3 or -e3).
    """

    name: str
    kind: str  # wing | htail | vtail | fuselage
    side: str  # right | left | up | down | fore | aft
    root: np.ndarray  # m, body axes
    sweep: float = 0.0  # rad, positive tip aft
    dihedral: float = 0.0  # rad, positive tip up
    incidence: float = 0.0  # rad, positive nose up
    shapes: str = "eigen"  # eigen | polynomial | rigid
    n_flap: int = 2
    n_chord: int = 0
    n_torsion: int = 2
    damping_ratio: float = 0.0  # zeta of D = (2 zeta / omega_1) K, or of every clamped mode (damping = 'modal')
    damping: str = "stiffness"  # stiffness (proportional) | modal (one zeta per clamped mode)
    n_strips: int = 16  # aerodynamic strips (Gauss points) over the span; 0 = no aerodynamics
    parent: str | None = None  # component whose elastic motion at parent_s carries this one (None: the body)
    parent_s: float = 0.0  # m, span station of the parent where this component is attached
    flap_polynomials: tuple[tuple[float, ...], ...] | None = None  # coefficients in powers of s/L
    chord_polynomials: tuple[tuple[float, ...], ...] | None = None
    torsion_polynomials: tuple[tuple[float, ...], ...] | None = None
    stations: tuple[Station, ...] = ()
    controls: tuple[ControlSurface, ...] = ()
    slender_body: SlenderBody | None = None  # a fuselage's sections for slender-body loads (aero/slender_body.py)
    beam: str = "modal"  # modal (shapes x coordinates) | exact (strain-based, flexsim/structure/strain_beam.py)
    n_elements: int = 20  # beam = 'exact': equal constant-strain elements
    panels: PanelLayout = PanelLayout()  # the panels of a lifting component (aero_theory 'vlm', 'dlm')

    @property
    def length(self) -> float:
        return self.stations[-1].s

    @property
    def exact(self) -> bool:
        return self.beam == "exact"

    @property
    def extensible(self) -> bool:
        """An exact beam with EA > 0 at every station: its elements stretch (strain_beam.py)."""
        return self.exact and all(st.EA > 0 for st in self.stations)

    @property
    def n_dof(self) -> int:
        if self.exact:  # the motions of strain_beam.StrainBeam.of (axial where EA is given everywhere)
            return self.n_elements * (sum(n > 0 for n in (self.n_flap, self.n_chord, self.n_torsion))
                                      + int(self.extensible))
        return self.n_flap + self.n_chord + self.n_torsion


@dataclass(frozen=True)
class RigidBody:
    """Mass properties of the parts not modelled as flexible components (about their own CG)."""

    mass: float  # kg
    cg: np.ndarray  # m, body axes
    inertia: np.ndarray  # kg m^2, 3x3 about the CG, body axes


@dataclass(frozen=True)
class LumpedMass:
    """A store, engine or payload mass. On a component (at span ``s``, ``offset`` from the
    elastic-axis point in body axes) or on the rigid body (``component`` None, ``offset`` is
    then the position of its CG in body axes)."""

    name: str
    kind: str  # store | engine | payload | ballast
    mass: float  # kg
    component: str | None = None
    s: float = 0.0  # m
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))  # m, body axes
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))  # kg m^2 about its CG


@dataclass(frozen=True)
class Engine:
    """A thrust line. Thrust = throttle * max_thrust along ``thrust_axis`` (body axes, undeformed);
    on a component the axis follows the local elastic rotation (Nguyen & Tuzcu 2009 eqs. 70-73).
    ``rotor_angular_momentum`` h (kg m^2/s): the rotor spinning at constant speed has the angular momentum
    h * thrust_axis (positive right-handed about the thrust axis), which turns with the section when the thrust
    follows the structure; its gyroscopic moment on the aircraft is -Omega x h (flexsim/model/parts/propulsion.py). The
    rotor's mass and transverse inertia are the engine's lumped mass (``mass``, ``inertia``)."""

    name: str
    max_thrust: float  # N
    component: str | None = None
    s: float = 0.0  # m
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))  # m, body axes (see LumpedMass)
    thrust_axis: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0]))
    follows_structure: bool = True  # False: the thrust direction stays fixed in the body axes
    rotor_angular_momentum: float = 0.0  # kg m^2/s, along thrust_axis (right-handed)


@dataclass(frozen=True)
class PointLoad:
    """An applied force (N) and moment (N m) at span ``s`` of a component, ``offset`` (m, body axes) from the
    elastic-axis point there, both in body axes as declared (the undeformed aircraft). The model applies them
    times its load scale p[3]. ``follower``: the force and moment turn with the section (the local elastic
    rotation); otherwise they stay fixed in body axes (dead loads; inertial for a clamped component)."""

    name: str
    component: str
    s: float  # m
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))  # m, body axes
    force: np.ndarray = field(default_factory=lambda: np.zeros(3))  # N, body axes
    moment: np.ndarray = field(default_factory=lambda: np.zeros(3))  # N m, body axes
    follower: bool = False


@dataclass(frozen=True)
class Compressibility:
    """Lift-curve-slope correction factor fc(M): none (1), Prandtl-Glauert 1/sqrt(1-M^2),
    or a table linearly interpolated between the given Mach numbers (Tuzcu 2008 Fig. 2)."""

    model: str = "none"  # none | prandtl_glauert | table
    mach: tuple[float, ...] = ()
    fc: tuple[float, ...] = ()

    def factor(self, mach: float) -> float:
        if self.model == "none":
            return 1.0
        if self.model == "prandtl_glauert":
            if not 0.0 <= mach < 1.0:
                raise OutsideRange(f"Prandtl-Glauert correction needs 0 <= M < 1 (got {mach})")
            return 1.0 / np.sqrt(1.0 - mach * mach)
        tol = 1e-9 * max(1.0, self.mach[-1])  # a Mach number computed from a speed may round past the end
        if not self.mach[0] - tol <= mach <= self.mach[-1] + tol:
            raise OutsideRange(
                f"Mach {mach:.4g} is outside the correction table ({self.mach[0]} to {self.mach[-1]})"
            )
        return float(np.interp(mach, self.mach, self.fc))


@dataclass(frozen=True)
class Reference:
    area: float = 0.0  # m^2
    span: float = 0.0  # m
    chord: float = 0.0  # m


@dataclass(frozen=True)
class AircraftSpec:
    name: str
    components: tuple[Component, ...]
    rigid: RigidBody | None = None  # None: clamped (only RA and CW views exist)
    masses: tuple[LumpedMass, ...] = ()
    engines: tuple[Engine, ...] = ()
    point_loads: tuple[PointLoad, ...] = ()  # static applied loads, times the load scale p[3]
    compressibility: Compressibility = Compressibility()
    reference: Reference = Reference()
    body_drag_area: float = 0.0  # m^2, D/q of the parts without strips
    downwash: Downwash = Downwash()  # the wing's wake at the tails (none by default)
    source: Path | None = None
    description: str = ""
    warnings: tuple[str, ...] = ()  # legal but outside the range of real aircraft (spec/limits.py)
    # exact beams whose highest clamped frequency is above what flexsim follows by their elements (limits.FineMesh):
    # loadable, refused by the analyses that follow every mode (limits.check_followed)
    fine_meshes: tuple = field(default=(), compare=False, hash=False)
    # the file values that made it (path -> value, as load_aircraft took them): a variant is the file with more
    overrides: tuple = field(default=(), compare=False, hash=False)

    def control_inputs(self) -> list[str]:
        """The aircraft's control inputs: every control-surface input in file order, then the throttle."""
        names: list[str] = []
        for c in self.components:
            for cs in c.controls:
                if cs.input not in names:
                    names.append(cs.input)
        if self.engines:
            names.append("throttle")
        return names

    def component(self, name: str) -> Component:
        for c in self.components:
            if c.name == name:
                return c
        raise KeyError(name)
