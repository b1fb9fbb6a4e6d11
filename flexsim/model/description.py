"""The typed description of a built model that its linear models carry (flexsim.linear.ModelDescription):
state layout, names of controls, strip winds and outputs, what each elastic coordinate is, the mirror
operator, the reference chord, the lowest structural frequency and the mode-shape basis."""

from __future__ import annotations

import numpy as np

from ..linear.model import ComponentShape, Coordinate, ModelDescription
from .symmetry import mirror_operator

MOTION = {"flap": "bending", "chord": "chord bending", "torsion": "torsion", "axial": "extension"}
FUSELAGE_MOTION = {"flap": "vertical bending", "chord": "lateral bending", "torsion": "torsion", "axial": "extension"}
RIGID_MOTION = {"flap": "plunge", "chord": "chord translation", "torsion": "pitch"}


def coordinates(model) -> tuple[Coordinate, ...]:
    out = []
    for cs in model.structures:
        c = cs.component
        table = RIGID_MOTION if c.shapes == "rigid" else (FUSELAGE_MOTION if c.kind == "fuselage" else MOTION)
        for k, motion in enumerate(cs.motions):
            out.append(Coordinate(c.name, c.kind, table[motion], float(cs.K[k, k]), float(cs.D[k, k])))
    return tuple(out)


def component_shapes(model, n: int = 21) -> tuple[ComponentShape, ...]:
    """Flap (up +), chordwise and twist (nose up +) deflection per unit elastic coordinate along each component
    with elastic coordinates (as the reported tip deflections: a left wing's e3 points down)."""
    st = model.structure
    out = []
    for cs in model.structures:
        if not cs.n:
            continue
        c = cs.component
        s = np.linspace(0.0, c.length, n)
        pts = st.points(c.name, s, np.zeros(3))
        disp = np.einsum("ji,pjn->pin", cs.frame, pts.B)  # component axes (e1, e2, e3)
        rot = np.einsum("ji,pjn->pin", cs.frame, pts.R)
        out.append(ComponentShape(c.name, s, cs.up_sign * disp[:, 2, :], disp[:, 1, :], cs.up_sign * rot[:, 0, :]))
    return tuple(out)


def deformed_component_shapes(model, x: np.ndarray, n: int = 21) -> tuple[ComponentShape, ...]:
    """component_shapes about the state x: on exact beams the first-order change of the elastic-axis points and
    section frames in q at x (section_point_jacobians), flap along the deformed section's upper-surface normal,
    chordwise along its chord, twist (nose up +) about its deformed span axis; modal components as at q = 0
    (their shapes are constant). At q = 0 the same numbers as component_shapes."""
    base = {sh.component: sh for sh in model.description.shapes}
    exact = [cs for cs in model.structures if cs.n and not cs.part.linear_kinematics]
    points = tuple((cs.component.name, float(s), d) for cs in exact for s in np.linspace(0.0, cs.component.length, n)
                   for d in ((0.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)))
    if not points:
        return model.description.shapes
    r, J = model.functions.dense_section_point_jacobians(points)(x)
    r = r.T.reshape(len(exact), n, 3, 3)  # component, station, offset (axis, e2, e3), body axes
    J = J.reshape(len(exact), n, 3, 3, -1)
    out = dict(base)
    for k, cs in enumerate(exact):
        chord_dir, up_dir = r[k, :, 1] - r[k, :, 0], r[k, :, 2] - r[k, :, 0]  # the deformed section's e2, e3
        u = cs.up_sign
        out[cs.component.name] = ComponentShape(
            cs.component.name, np.linspace(0.0, cs.component.length, n),
            u * np.einsum("pa,pan->pn", up_dir, J[k, :, 0]), np.einsum("pa,pan->pn", chord_dir, J[k, :, 0]),
            u * np.einsum("pa,pan->pn", up_dir, J[k, :, 1] - J[k, :, 0]))
    return tuple(out[sh.component] for sh in model.description.shapes)


def reference_chord(model) -> float:
    """The [reference] chord, or the aerodynamic parts' weighted mean chord (strips: by their widths)."""
    if model.spec.reference.chord > 0:
        return float(model.spec.reference.chord)
    pairs = [part.chord_weights() for part in model.aero_parts]
    w = np.concatenate([p[0] for p in pairs] or [np.zeros(0)])
    if not w.size:
        return 1.0
    c = np.concatenate([p[1] for p in pairs])
    return float((w @ c) / w.sum())


def wind_names(model) -> tuple[str, ...]:
    return tuple(n for part in model.aero_parts for n in part.wind_names(model.structure))


def describe(model) -> ModelDescription:
    omega1 = min((cs.omega1 for cs in model.structures if cs.n), default=np.inf)
    return ModelDescription(
        aircraft=model.spec.name, aero_model=model.aero_model, layout=model.layout,
        control_names=tuple(model.controls), wind_names=wind_names(model), outputs=tuple(model.outputs),
        coordinates=coordinates(model), mirror=mirror_operator(model), reference_chord=reference_chord(model),
        lowest_frequency=float(omega1), free_flight=model.spec.rigid is not None, shapes=component_shapes(model),
        lag_states_per_strip=max((part.states_per_point for part in model.aero_parts), default=0),
        wind_points=np.asarray(model.wind_points, float).reshape(-1, 3))
