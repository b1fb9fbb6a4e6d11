"""The residual's jacobians (E, J, Bu, Bw) of a model with exact beams from the local blocks of its cut form
(structure/cuts.py; issue 23 item 1): the same numbers as ``ca.jacobian`` of the whole residual (functions.lin),
from functions whose size grows linearly with the elements.

With the cut symbols z (the beams' node states, chain nodes and tip-to-root resultants) the residual is
r = B(v, z) and z = d(v, z), v = [xdot, x, u, w]; each of B and d reads only a few neighbouring z, so their
jacobians B_v, B_z, d_v, d_z have O(n) nonzeros and CasADi builds them in O(n) (sparse SX). d_z is strictly lower
triangular in the order of the cuts, so by the implicit-function theorem (the chain rule of the recursion)

    dz/dv = (I - d_z)^-1 d_v,        dr/dv = B_v + B_z (I - d_z)^-1 d_v,

one sparse unit-triangular solve (scipy), on the side with fewer right-hand sides: the columns of d_v that are
not empty, or (adjoint) the rows of B_z. The product has O(n^2) numbers (every node state depends on every
element inboard of it), but each costs a few flops, not an expression of its own. E = dr/dxdot, J = -dr/dx,
Bu = -dr/du, Bw = -dr/dw as functions.lin gives them (dense numpy arrays).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve_triangular

from .symbols import ModelSymbols


def block_function(sym: ModelSymbols) -> ca.Function:
    """(xdot, x, u, w, p) -> (B_v, B_z, d_v, d_z) at z = z(v) (sparse), v = [xdot, x, u, w]."""
    b = sym.blocks
    v = ca.vertcat(sym.xdot, sym.x, sym.u, sym.w)
    nv, vz = v.numel(), ca.vertcat(v, b.z)
    JB, JD = _arrow_jacobian(b.residual, vz), _arrow_jacobian(b.definitions, vz)
    outs = ca.substitute([JB[:, :nv], JB[:, nv:], JD[:, :nv], JD[:, nv:]], [b.z], [b.values])
    return ca.Function("chain_blocks", sym.inputs, outs, ["xdot", "x", "u", "w", "p"], ["Bv", "Bz", "Dv", "Dz"])


def _arrow_jacobian(expr, wrt):
    """ca.jacobian(expr, wrt) with its dense rows (the body's equations: sums of every load) taken apart: with
    them, no two columns could share a seed (and no two rows, where every row reads the body states), so
    CasADi's colouring would seed each column alone; without them the sparse rows colour well, the few dense
    ones take a seed each in reverse mode (the arrowhead pattern)."""
    counts = np.diff(np.asarray(ca.jacobian_sparsity(expr, wrt).T.colind()))  # nonzeros per row
    if not counts.size:
        return ca.jacobian(expr, wrt)
    dense = counts > 8 * max(float(np.median(counts)), 1.0) + 16
    if not dense.any() or dense.all():
        return ca.jacobian(expr, wrt)
    thin, thick = np.flatnonzero(~dense), np.flatnonzero(dense)
    J = ca.vertcat(ca.jacobian(expr[thin.tolist()], wrt), ca.jacobian(expr[thick.tolist()], wrt))
    order = np.argsort(np.concatenate([thin, thick]))
    return J[order.tolist(), :]


class BlockJacobian:
    """``BlockJacobian(f, sizes)(xdot, x, u, w, p) -> (E, J, Bu, Bw)``: f a block_function, sizes the lengths
    of xdot, x, u, w (dense arrays as DenseFunction(functions.lin()) gives them)."""

    def __init__(self, f: ca.Function, sizes: tuple[int, int, int, int]):
        self.f, self.sizes = f, tuple(int(n) for n in sizes)
        self._buf, self._trig = f.buffer()
        self._in = [np.zeros(f.nnz_in(i)) for i in range(f.n_in())]
        for i, a in enumerate(self._in):
            self._buf.set_arg(i, memoryview(a))
        self._data, self._pattern = [], []
        for i in range(f.n_out()):
            s = f.sparsity_out(i)
            d = np.zeros(s.nnz())
            self._buf.set_res(i, memoryview(d))
            self._data.append(d)
            self._pattern.append((np.asarray(s.row(), np.int64), np.asarray(s.colind(), np.int64), s.shape))
        n_z = f.size_out(1)[1]
        self._eye = sp.identity(n_z, format="csr")
        self._cols = _nonempty_columns(self._pattern[2])  # the columns of d_v that are not empty (the v cuts read)
        self._rows = np.unique(self._pattern[1][0])  # the rows of B_z that are not empty (rows reading cuts)

    def _matrix(self, i: int) -> sp.csc_matrix:
        row, colind, shape = self._pattern[i]
        return sp.csc_matrix((self._data[i], row, colind), shape=shape)

    def __call__(self, *args):
        for dst, a in zip(self._in, args):
            dst[:] = np.asarray(a, dtype=float).ravel()
        self._trig()
        Bv, Bz, Dv, Dz = (self._matrix(i) for i in range(4))
        R = Bv.toarray()
        if self._rows.size and self._cols.size:
            A = (self._eye - Dz).tocsr()
            if self._cols.size <= self._rows.size:  # dz/dv on the columns the cuts read
                X = spsolve_triangular(A, Dv[:, self._cols].toarray(), lower=True, unit_diagonal=True)
                R[:, self._cols] += Bz @ X
            else:  # adjoint: dr/dz on the rows that read cuts
                Y = spsolve_triangular(A.T.tocsr(), Bz[self._rows].T.toarray(), lower=False, unit_diagonal=True)
                R[self._rows] += (Dv.T @ Y).T
        n_xd, n_x, n_u, n_w = self.sizes
        a, b, c = n_xd, n_xd + n_x, n_xd + n_x + n_u
        return R[:, :a], -R[:, a:b], -R[:, b:c], -R[:, c:c + n_w]


def _nonempty_columns(pattern) -> np.ndarray:
    _, colind, _ = pattern
    return np.flatnonzero(np.diff(colind) > 0)
