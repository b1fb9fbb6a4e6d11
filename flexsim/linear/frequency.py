"""Frequency-domain models for p-k and V-g, built from a linear model and its aerodynamic couplings.

A linear model whose aerodynamic parts are quasi-steady carries each part's coupling (model.py AeroCoupling): J =
J0 + sum_c G_c H_c, with G_c the loads per unit of the part's open input and H_c its quasi-steady value per state.
In harmonic motion the input is the part's transfer T_c(omega) times its quasi-steady value, so the aerodynamic
operator on the model's coordinates is

    Z(omega) = sum_c G_c T_c(omega) H_c        (complex n x n),        E x' = (J0 + Z(omega)) x,

strips: T = diag(C(k_j)), k_j = omega b_j / U_j (Steele 1982 App. B; Hodges & Pierce sec. 5.5); a doublet lattice:
its generalized aerodynamic forces through the panels' pressures per normalwash. The p-k method takes the real pair
of Hassig's form (Steele 1982 App. B eq. B-3): E_k = E - Im Z(omega) / omega, J_k = J0 + Re Z(omega), and
Z(0) = sum G T(0) H, the quasi-steady limit (T(0) = 1 for strips: C(0) = 1). A part whose state-space residual
does not hold its loads (the doublet lattice without its rational-function fit: ``in_model`` False) adds nothing
to J, so J0 = J - sum over the others of G H.

A transfer (``Transfer``) gives its values at a stack of frequencies, says whether it is diagonal (one value per
input, as strips are) and which of its arrays change with the airspeed (speed_polynomial.py fits them).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..errors import AnalysisError
from .model import AeroCoupling, LinearModel


class Transfer(Protocol):
    """An aerodynamic part's open input per unit of its quasi-steady value in harmonic motion (module docstring)."""

    diagonal: bool  # values (m, size): one per input; otherwise (m, size, size)
    in_model: bool  # the linear model's J holds G H (strips: alpha_eff = alpha_qs); False: J is J0 (no closure)
    name: str  # what the frequency-domain results call it ('theodorsen', 'doublet lattice')
    omega_max: float  # rad/s, the highest frequency its values cover (inf: every one)
    k_max: float  # the highest reduced frequency its values cover (inf: every one); omega_max = k_max U / b

    def chordwise_for(self, omega: float) -> dict[str, int]:
        """The chordwise panels per component with which it would cover ``omega`` (empty: it does, or no panels)."""

    @property
    def size(self) -> int: ...

    def values(self, omega) -> np.ndarray:
        """At every omega of ``omega`` (m,), rad/s; omega = 0 is the aperiodic (quasi-steady) limit."""

    def quasi_steady(self, omega) -> np.ndarray:
        """The quasi-steady transfer at every omega (the shape of ``values``)."""

    def varying(self) -> dict[str, np.ndarray]:
        """Its arrays that change with the airspeed (the rest is fixed by the part)."""

    def with_varying(self, arrays: dict) -> "Transfer": ...

    def same_form(self, other) -> bool:
        """``other`` differs from it only in ``varying``."""


def _times(c: AeroCoupling, t: np.ndarray) -> np.ndarray:
    """G T H for a stack of transfer values t ((m, size) diagonal or (m, size, size)): (m, n, n)."""
    if c.transfer.diagonal:
        return np.matmul(c.G[None] * t[:, None, :], c.H)
    return np.matmul(c.G[None], np.matmul(t, c.H))


@dataclass(frozen=True)
class FrequencyDomainModel:
    """E x' = (J0 + Z(omega)) x with the aerodynamic operator Z of the couplings (module docstring)."""

    E: np.ndarray
    J0: np.ndarray
    couplings: tuple[AeroCoupling, ...]
    linear: LinearModel  # the quasi-steady linear model it was built from (names, metric, point)

    def Z_each(self, omega, quasi_steady: bool = False) -> np.ndarray:
        """Z(omega_i) (m, n, n) complex for every omega_i of ``omega``; ``quasi_steady``: every transfer at its
        quasi-steady value."""
        omega = np.asarray(omega, float)
        Z = np.zeros((omega.size,) + self.E.shape, complex)
        for c in self.couplings:
            Z = Z + _times(c, c.transfer.quasi_steady(omega) if quasi_steady else c.transfer.values(omega))
        return Z

    def Z(self, omega: float) -> np.ndarray:
        return self.Z_each(np.array([omega]))[0]

    def pair_each(self, omega) -> tuple[np.ndarray, np.ndarray]:
        """The real p-k pairs (E_k, J_k) = (E - Im Z / omega, J0 + Re Z) at every omega (m,), stacked (m, n, n);
        omega = 0 is the aperiodic limit (no damping term)."""
        omega = np.asarray(omega, float)
        scale = np.where(omega > 0, 1.0 / np.where(omega > 0, omega, 1.0), 0.0)
        E, J = self.E[None], self.J0[None]
        owned = False  # E and J are stacks of this call's own (summed in place), not the model's arrays
        for c in self.couplings:
            t = c.transfer.values(omega)
            if c.transfer.diagonal:  # G diag(Re t) H and G diag(Im t / omega) H as one stack of products
                GT = np.empty((2, omega.size) + c.G.shape)
                np.multiply(c.G[None], t.real[:, None, :], out=GT[0])
                np.multiply(c.G[None], (t.imag * scale[:, None])[:, None, :], out=GT[1])
                GH = np.matmul(GT, c.H)
                GH_re, GH_im = GH[0], GH[1]
            else:
                GH_re = np.matmul(c.G[None], np.matmul(t.real, c.H))
                GH_im = np.matmul(c.G[None], np.matmul(t.imag * scale[:, None, None], c.H))
            if owned:
                E -= GH_im
                J += GH_re
            else:
                E, J, owned = np.subtract(E, GH_im, out=GH_im), np.add(J, GH_re, out=GH_re), True
        return E, J

    def pair(self, omega: float) -> tuple[np.ndarray, np.ndarray]:
        """``pair_each`` at one omega."""
        E, J = self.pair_each(np.array([omega]))
        return E[0], J[0]

    def harmonic_loads(self, n: int, s, omega, quasi_steady: bool = False) -> np.ndarray:
        """The aerodynamic loads on the rows n: of the motion [q; s q] of the first n coordinates (the second-order
        form [q; q'] of an elastic view, V-g): sum G[n:] T(omega) (H_q + s H_q'), for s (m,) and omega (m,)
        together, (m, n', n); ``quasi_steady``: the transfers at their quasi-steady values."""
        omega = np.asarray(omega, float)
        s = np.asarray(s, complex)[..., None, None]
        out = 0.0
        for c in self.couplings:
            t = c.transfer.quasi_steady(omega) if quasi_steady else c.transfer.values(omega)
            Gd, Hq, Hd = c.G[n:], c.H[:, :n], c.H[:, n:]
            if c.transfer.diagonal:
                out = out + np.matmul(Gd * t[..., None, :], Hq + s * Hd)
            else:
                out = out + np.matmul(Gd[None], np.matmul(t, Hq + s * Hd))
        return out

    def state_matrix_qs(self) -> np.ndarray:
        """The quasi-steady state matrix (every transfer at omega = 0), the linear model's own."""
        return np.linalg.solve(self.E, self.J0 + self.Z_each(np.zeros(1), quasi_steady=True)[0].real)

    def varying(self) -> dict[str, np.ndarray]:
        """Every array of the model that changes with the airspeed, by name (speed_polynomial.py): E, J0 and each
        coupling's G, H and transfer arrays (one coupling: G, H, U, ...; several: G0, H0, ...)."""
        out = {"E": self.E, "J0": self.J0}
        one = len(self.couplings) == 1
        for i, c in enumerate(self.couplings):
            tag = "" if one else str(i)
            out[f"G{tag}"], out[f"H{tag}"] = c.G, c.H
            for k, v in c.transfer.varying().items():
                out[f"{k}{tag}"] = v
        return out

    def with_varying(self, arrays: dict) -> "FrequencyDomainModel":
        """The same model with the arrays of ``varying`` replaced (a speed polynomial's values)."""
        one = len(self.couplings) == 1
        cs = []
        for i, c in enumerate(self.couplings):
            tag = "" if one else str(i)
            tr = c.transfer.with_varying({k: arrays[f"{k}{tag}"] for k in c.transfer.varying()})
            cs.append(AeroCoupling(arrays[f"G{tag}"], arrays[f"H{tag}"], tr, c.H_u))
        return FrequencyDomainModel(arrays["E"], arrays["J0"], tuple(cs), self.linear)

    def same_form(self, other: "FrequencyDomainModel") -> bool:
        """The same couplings (parts, inputs) up to their speed-dependent arrays."""
        return len(self.couplings) == len(other.couplings) and all(
            a.transfer.same_form(b.transfer) for a, b in zip(self.couplings, other.couplings))


def frequency_domain(lin: LinearModel) -> FrequencyDomainModel:
    """The frequency-domain model of a linear model with its couplings (linearized with ``circulatory=True``)."""
    cs = lin.couplings
    if cs is None:
        raise AnalysisError(f"the frequency-domain methods need a quasi-steady linear model with its aerodynamic "
                            f"couplings (view {lin.view}, {lin.description.aero_model})")
    J0 = lin.J
    for c in cs:
        if c.transfer.in_model:
            J0 = J0 - c.G @ c.H
    return FrequencyDomainModel(lin.E, J0, cs, lin)
