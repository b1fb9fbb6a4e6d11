"""Physical shape of a mode: the elastic part of an eigenvector turned into each component's deflection
along its span (flap along the upper-surface normal, up +; chordwise along e2; twist nose up +), for the flutter-mode figures."""

from __future__ import annotations

import numpy as np

from ..model.build import Model


BODY = {"theta": ("pitch (rad)", 1.0), "z_D": ("plunge, up + (m)", -1.0), "phi": ("roll (rad)", 1.0),
        "y_E": ("sideslip displacement (m)", 1.0)}


def mode_shape(model: Model, vector: np.ndarray, states: np.ndarray, n: int = 21, speed: float | None = None) -> dict:
    """{component: {'s', 'flap', 'chord', 'twist'}}, real parts in the phase that makes the largest flap
    deflection real and 1 (the twist in rad per unit of it); components without elastic coordinates are left
    out. With rigid-body states in the vector, '_body' holds their participation per unit of that flap
    deflection: {quantity: (magnitude, phase in deg relative to the flap)} for pitch, plunge, roll and, with
    ``speed``, the angle of attack w / V."""
    lay = model.layout
    st = model.structure
    q = np.zeros(st.n_q, complex)
    pos = {int(s): k for k, s in enumerate(states)}
    for k, i in enumerate(lay.groups["q"]):
        if int(i) in pos:
            q[k] = vector[pos[int(i)]]
    out = {}
    for cs in model.structures:
        if not cs.n:
            continue
        c = cs.component
        s = np.linspace(0.0, c.length, n)
        pts = st.points(c.name, s, np.zeros(3))
        C = cs.frame
        disp = np.einsum("ji,pjn,n->pi", C, pts.B, q)  # component axes (e1, e2, e3)
        rot = np.einsum("ji,pjn,n->pi", C, pts.R, q)
        # up + and nose up + as the reported tip deflections (a left wing's e3 points down)
        out[c.name] = {"s": s, "flap": cs.up_sign * disp[:, 2], "chord": disp[:, 1], "twist": cs.up_sign * rot[:, 0]}
    if not out:
        return {}
    ref = max((v["flap"][np.argmax(np.abs(v["flap"]))] for v in out.values()), key=abs)  # largest flap
    if abs(ref) == 0:
        ref = max((v["twist"][np.argmax(np.abs(v["twist"]))] for v in out.values()), key=abs)
    if abs(ref) == 0:
        return {}
    phase, scale = ref / abs(ref), abs(ref)
    shape = {name: {"s": v["s"].tolist(), **{k: (v[k] / phase / scale).real.tolist() for k in ("flap", "chord", "twist")}}
             for name, v in out.items()}
    body = {}
    for name, (label, sign) in BODY.items():
        i = lay.names.index(name) if name in lay.names else None
        if i is not None and i in pos:
            body[label] = sign * vector[pos[i]] / ref
    if speed and "w" in lay.names and lay.names.index("w") in pos:
        body["angle of attack w/V (rad)"] = vector[pos[lay.names.index("w")]] / speed / ref
    if body:  # (magnitude, phase); a quantity that does not take part (e.g. roll in a symmetric mode) has no phase
        shape["_body"] = {k: (float(abs(z)), float(np.degrees(np.angle(z))) if abs(z) > 1e-12 else 0.0)
                          for k, z in body.items()}
    return shape
