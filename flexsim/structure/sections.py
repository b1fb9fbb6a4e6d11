"""A component's frame and its section properties along the span (numbers only), shared by every structure part:
the component frame from sweep, dihedral and incidence, section properties interpolated between stations, and
Gauss-Legendre points over the intervals between breakpoints."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..spec.types import Component, Station

STATION_FIELDS = tuple(f for f in Station.__dataclass_fields__ if f != "s")


def skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrix: skew(a) @ b = a x b."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def skews(v: np.ndarray) -> np.ndarray:
    """skew of each vector of v (..., 3): (..., 3, 3)."""
    out = np.zeros(v.shape + (3,))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return out


def component_frame(c: Component) -> tuple[np.ndarray, float]:
    """Columns e1, e2, e3 of the component frame in body axes, and the sign of the
    upper-surface normal along e3 (+1: up = e3, -1: up = -e3).

    wing/htail: e1 from sweep (tip aft +) and dihedral (tip up +); vtail: e1 up (or
    down) tilted aft by the sweep; e2 is the body x axis made normal to e1, then rotated
    nose-up by the incidence. fuselage: e1 = +x (fore) or -x (aft), e3 up.
    """
    lam, gam = c.sweep, c.dihedral
    if c.side in ("right", "left"):
        sy = 1.0 if c.side == "right" else -1.0
        e1 = np.array([-np.sin(lam) * np.cos(gam), sy * np.cos(lam) * np.cos(gam), -np.sin(gam)])
        up0 = np.array([0.0, 0.0, -1.0])
    elif c.side in ("up", "down"):
        sz = -1.0 if c.side == "up" else 1.0
        e1 = np.array([-np.sin(lam), 0.0, sz * np.cos(lam)])
        up0 = np.array([0.0, -sz, 0.0])  # fin "upper" surface: the right side (+y) for an upward fin
    else:  # fuselage: e3 up, so that "flap" is vertical bending (up +) and "chord" lateral bending
        e1 = np.array([1.0 if c.side == "fore" else -1.0, 0.0, 0.0])
        e3 = np.array([0.0, 0.0, -1.0])
        return np.column_stack([e1, np.cross(e3, e1), e3]), 1.0
    x = np.array([1.0, 0.0, 0.0])
    e2 = x - e1 * (x @ e1)
    e2 /= np.linalg.norm(e2)
    e3 = np.cross(e1, e2)
    sign = 1.0 if e3 @ up0 >= 0 else -1.0
    up = sign * e3
    e2 = np.cos(c.incidence) * e2 + np.sin(c.incidence) * up  # nose up: LE towards up
    e3 = np.cross(e1, e2)
    return np.column_stack([e1, e2, e3]), sign


def interpolate_stations(c: Component, s: np.ndarray) -> dict[str, np.ndarray]:
    """Section properties at span points s, linear between stations."""
    xs = np.array([st.s for st in c.stations])
    return {f: np.interp(s, xs, [getattr(st, f) for st in c.stations]) for f in STATION_FIELDS}


@lru_cache(maxsize=64)
def _legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre points and weights of order n on [-1, 1] (read-only; numpy's leggauss costs 1 ms at 64
    points, and every component is built at every study point's validation)."""
    xg, wg = np.polynomial.legendre.leggauss(n)
    xg.flags.writeable = wg.flags.writeable = False
    return xg, wg


def gauss_points(breaks: np.ndarray, n_total: int, n_min: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre points and weights over consecutive intervals of ``breaks``."""
    breaks = np.unique(np.asarray(breaks, dtype=float))
    n_int = len(breaks) - 1
    n_each = max(n_min, int(np.ceil(n_total / n_int)))
    xg, wg = _legendre(n_each)
    pts, wts = [], []
    for a, b in zip(breaks[:-1], breaks[1:]):
        pts.append(0.5 * (b - a) * xg + 0.5 * (a + b))
        wts.append(0.5 * (b - a) * wg)
    return np.concatenate(pts), np.concatenate(wts)
