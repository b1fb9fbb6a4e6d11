"""A frozen gust met by every wind point of a linear model: one input per direction, each point's transport
delay as a Pade approximant.

A frozen field moves past the aircraft at its flight speed: the point j whose inertial north position is
d_j behind the foremost wind point (the nose of the strips) meets the nose's wind tau_j = d_j / V_N later
(V_N the trim's north velocity: flexsim's gusts and turbulence are fields of the north position,
flexsim.aero.gusts). Each distinct delay is a Pade approximant of order n of exp(-s tau),
P_n(s) = sum_k c_k (-s tau)^k / sum_k c_k (s tau)^k, c_k = (2n - k)! n! / ((2n)! k! (n - k)!)
(Baker & Graves-Morris, *Pade Approximants*, 2nd ed., 1996, sec. 1.2), realized by scipy.signal.tf2ss.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import factorial

import numpy as np

from .model import LinearModel

DIRECTIONS = ("north", "east", "down")


def pade_coefficients(tau: float, order: int) -> tuple[np.ndarray, np.ndarray]:
    """(numerator, denominator) of the order-``order`` Pade approximant of exp(-s tau), highest power first."""
    n = int(order)
    c = np.array([factorial(2 * n - k) * factorial(n) / (factorial(2 * n) * factorial(k) * factorial(n - k))
                  for k in range(n + 1)])
    num = np.array([c[k] * (-tau) ** k for k in range(n + 1)])[::-1]
    den = np.array([c[k] * tau ** k for k in range(n + 1)])[::-1]
    return num, den


def _inertial(theta: np.ndarray) -> np.ndarray:
    """C_bi^T (body to north-east-down), 3-2-1 Euler angles (flexsim.model.kinematics)."""
    phi, th, psi = theta
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(th), np.sin(th), np.cos(psi), np.sin(psi)
    C = np.array([[ct * cp, ct * sp, -st],
                  [sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct],
                  [cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct]])
    return C.T


def wind_point_delays(lin: LinearModel) -> np.ndarray:
    """tau_j (s) of every wind point behind the foremost one (its undeformed position at the trim attitude)."""
    desc = lin.description
    pts = desc.wind_points
    if pts is None or len(pts) == 0:
        raise ValueError(f"{desc.aircraft}: the linear model has no wind points (no strips): no gust input")
    lay = lin.layout
    x0 = lin.point.x
    C = _inertial(x0[lay.groups["Theta"]])
    north = (C @ np.asarray(pts, float).T)[0]
    v_north = float((C @ x0[lay.groups["V"]])[0])
    if not v_north > 0:
        raise ValueError(f"{desc.aircraft}: the trim does not fly north (V_N = {v_north:.6g} m/s): a frozen gust "
                         "along the north axis never reaches the strips")
    return (north.max() - north) / v_north


@dataclass(frozen=True)
class GustDelays:
    """The delay system from the gust inputs (one per direction, at the nose) to every strip wind input:
    z' = A z + B g, w = C z + D g, with w in the linear model's wind order (point-major, north-east-down)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    directions: tuple[str, ...]
    delays: np.ndarray  # (P,) s, per wind point
    order: int


def gust_delays(lin: LinearModel, order: int = 2, directions: tuple[str, ...] = DIRECTIONS) -> GustDelays:
    """One delay system per distinct delay (points at the same distance behind the nose, e.g. the two wings'
    mirror strips, share it) and direction; order 0 is no delay (every point meets the gust at once)."""
    if int(order) != order or order < 0:
        raise ValueError(f"pade_order must be a whole number >= 0, not {order!r}")
    bad = [d for d in directions if d not in DIRECTIONS]
    if bad or not directions:
        raise ValueError(f"gust directions must be among {', '.join(DIRECTIONS)}, not {list(directions)}")
    tau = wind_point_delays(lin)
    P = tau.size
    key = np.round(tau, 12)
    unique, which = np.unique(key, return_inverse=True)
    blocks = []  # (a, b, c, d) of one delay
    for t in unique:
        if order == 0 or t == 0.0:
            blocks.append((np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1))))
        else:  # scipy.signal imported here: 0.5 s of CPU, for a run that asks for delays only
            from scipy.signal import tf2ss

            a, b, c, d = tf2ss(*pade_coefficients(float(t), int(order)))
            blocks.append((a, b, c, d))
    nd = len(directions)
    n_per = sum(b[0].shape[0] for b in blocks)
    A = np.zeros((nd * n_per, nd * n_per))
    B = np.zeros((nd * n_per, nd))
    C = np.zeros((3 * P, nd * n_per))
    D = np.zeros((3 * P, nd))
    for g, direction in enumerate(directions):
        col = DIRECTIONS.index(direction)
        k0 = g * n_per
        offsets = []
        for a, b, c, d in blocks:
            m = a.shape[0]
            A[k0:k0 + m, k0:k0 + m] = a
            B[k0:k0 + m, g] = b[:, 0]
            offsets.append((k0, m, c[0], d[0, 0]))
            k0 += m
        for j in range(P):
            k, m, c, d = offsets[which[j]]
            C[3 * j + col, k:k + m] = c
            D[3 * j + col, g] = d
    return GustDelays(A, B, C, D, tuple(directions), tau, int(order))
