"""Physical shape of a mode: the elastic part of an eigenvector turned into each component's deflection
along its span (flap along the upper-surface normal, up +; chordwise along e2; twist nose up +), for the flutter-mode figures."""

from __future__ import annotations

import numpy as np

from ..model.build import Model


def mode_shape(model: Model, vector: np.ndarray, states: np.ndarray, n: int = 21) -> dict:
    """{component: {'s', 'flap', 'chord', 'twist'}}, real parts in the phase that makes the largest flap
    deflection real and 1 (the twist in rad per unit of it); components without elastic coordinates are left
    out."""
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
    return {name: {"s": v["s"].tolist(), **{k: (v[k] / phase / scale).real.tolist() for k in ("flap", "chord", "twist")}}
            for name, v in out.items()}
