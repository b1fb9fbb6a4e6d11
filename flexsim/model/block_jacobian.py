"""The residual's jacobians (E, J, Bu, Bw) of a model with exact beams from the local blocks of its cut form
(structure/cuts.py; issue 23 item 1): the same numbers as ``ca.jacobian`` of the whole residual (functions.lin),
from functions whose size grows linearly with the elements.

With the cut symbols z (the beams' node states, chain nodes and tip-to-root resultants) the residual is
r = B(v, z) and z = d(v, z), v = [xdot, x, u, w]; each of B and d reads only a few neighbouring z, so their
jacobians B_v, B_z, d_v, d_z have O(n) nonzeros and CasADi builds them in O(n) (sparse SX). d_z is strictly lower
triangular in the order of the cuts, so by the implicit-function theorem (the chain rule of the recursion)

    dz/dv = (I - d_z)^-1 d_v,        dr/dv = B_v + B_z (I - d_z)^-1 d_v,

one sparse unit-triangular solve (by levels, numpy and scipy.sparse), on the side with fewer right-hand sides:
the columns of d_v that are not empty, or (adjoint) the rows of B_z. The product has O(n^2) numbers (every node state depends on every
element inboard of it), but each costs a few flops, not an expression of its own. E = dr/dxdot, J = -dr/dx,
Bu = -dr/du, Bw = -dr/dw as functions.lin gives them (dense numpy arrays).

The locality is the form's whole gain: where an aerodynamic part's loads at every point read the motion of every
point (a panel lattice), the eliminated loads' blocks are dense, and below a size ``ca.jacobian`` of the whole
residual is the cheaper (jacobian_form.py: which form a model's jacobians take).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import scipy.sparse as sp

from .. import threads
from .symbols import ModelSymbols
from .template_jacobian import Deferred, Pool, forward_jacobian


def block_function(sym: ModelSymbols) -> ca.Function:
    """(xdot, x, u, w, p) -> (B_v, B_z, d_v, d_z) at z = z(v) (sparse), v = [xdot, x, u, w], z the cuts other
    than the loads on the beams' points: those read no other load, so they are eliminated here by sparse products
    of their local blocks (z_l = d_lv v + d_lk z_k; B and the resultants then read the node states through them),
    which leaves the triangular solve to the chain, node states and resultants (a third of the cuts).

    An MX function: the jacobians JB = dB/d[v, z], JD = dd/d[v, z] are template_jacobian.Deferred, their
    nonzeros one MX vector (template_jacobian.Pool: each kind of unit's template one mapped call over its units,
    the other derivatives one SX function), and the four sparse products are MX products (numerical). Built so,
    not as one SX function with the templates inlined and the products symbolic (as before: 4.1M
    instructions at 45 elements per wing), the 45-element setup takes about 1.2 s less and its
    peak memory is 620 -> 430 MB (`python benchmarks/exact_scaling.py 45`); its evaluation is as fast. The numbers are the
    inlined build's to rounding, not bit for bit: CasADi folds constants while it builds SX operations
    (SXElem::binary, casadi/core/sx_elem.cpp; template_jacobian's docstring), in the inlined templates and in the
    symbolic products (a constant entry of one factor folded into a c * x entry of the other), which a numerical
    evaluation makes as two roundings; per output max |difference| / max |entry| = 1.3e-16 at 45 elements
    (tests/test_template_jacobian.py asserts 1e-14)."""
    b = sym.blocks
    v = ca.vertcat(sym.xdot, sym.x, sym.u, sym.w)
    nv, vz = v.numel(), ca.vertcat(v, b.z)
    ins = [ca.MX.sym(n, sx.sparsity()) for n, sx in zip(("xdot", "x", "u", "w", "p"), sym.inputs)]
    values = ca.Function("chain_values", sym.inputs, [b.values])
    # the rows of a unit by their kind's template (template_jacobian.py: built once per kind of unit: a section's
    # loads, an element's generalized forces, a strip's lag equations), one mapped call per kind; the other
    # derivatives one SX function
    pool = Pool(ca.vertcat(*sym.inputs, b.z))
    JB = _arrow_jacobian(b.residual, vz, pool, b.residual_units or None)
    JD = _arrow_jacobian(b.definitions, vz, pool, b.units or None)
    nz, where = pool.nonzeros(ca.vertcat(*ins, values(*ins)))
    JB, JD = JB.mx(nz, where), JD.mx(nz, where)
    at, leaf = 0, np.zeros(b.z.numel(), bool)
    for g, n in b.sizes.items():
        leaf[at:at + n] = g == "load"
        at += n
    k, l = (np.flatnonzero(~leaf) + nv).tolist(), (np.flatnonzero(leaf) + nv).tolist()
    kr, lr = (np.asarray(k) - nv).tolist(), (np.asarray(l) - nv).tolist()
    Bv, Bk, Bl = JB[:, :nv], JB[:, k], JB[:, l]
    Dkv, Dkk, Dkl = JD[kr, :nv], JD[kr, k], JD[kr, l]
    Dlv, Dlk = JD[lr, :nv], JD[lr, k]
    if l:
        Bv, Bk = Bv + ca.mtimes(Bl, Dlv), Bk + ca.mtimes(Bl, Dlk)
        Dkv, Dkk = Dkv + ca.mtimes(Dkl, Dlv), Dkk + ca.mtimes(Dkl, Dlk)
    o = _by_level(Dkk.sparsity()).tolist()  # the kept cuts ordered by level (BlockJacobian solves level by level)
    return ca.Function("chain_blocks", ins, [Bv, Bk[:, o], Dkv[o, :], Dkk[o, o]], ["xdot", "x", "u", "w", "p"],
                       ["Bv", "Bz", "Dv", "Dz"])


def called_instructions(f: ca.Function) -> int:
    """The instructions of the SX functions an MX function calls (each function once; block_function's symbolic
    size): a mapped function's once per unit it maps (the instructions it evaluates, as many as the template's
    copies inlined would have). Functions are told apart by their object, not their name (every template's map of
    N units is called ``mapN_template_jacobian``)."""
    if f.is_a("SXFunction"):
        return f.n_instructions()
    if f.is_a("Map"):
        g = f.get_function("f")
        return called_instructions(g) * (f.size2_in(0) // max(g.size2_in(0), 1))
    seen = {}
    for i in range(f.n_instructions()):
        node = f.instruction_MX(i)
        if node.is_call():
            g = node.which_function()
            seen[hash(g)] = called_instructions(g)  # CasADi's hash: the shared object's address
    return sum(seen.values())


def _levels(sp_dz: ca.Sparsity) -> np.ndarray:
    """Each cut's level: one more than the highest level of the cuts it reads (0: it reads none), from d_z's
    sparsity (strictly lower triangular in the order of the cuts)."""
    rows, colind = np.asarray(sp_dz.row()), np.asarray(sp_dz.colind())
    n = sp_dz.size1()
    level = np.zeros(n, np.int64)
    reads = [[] for _ in range(n)]
    for j in range(n):
        for i in rows[colind[j]:colind[j + 1]]:
            reads[i].append(j)
    for i in range(n):
        if reads[i]:
            level[i] = 1 + level[reads[i]].max()
    return level


def _by_level(sp_dz: ca.Sparsity) -> np.ndarray:
    return np.argsort(_levels(sp_dz), kind="stable")


def _arrow_jacobian(expr, wrt, pool: Pool, units=None) -> Deferred:
    """ca.jacobian(expr, wrt) with its dense rows (the body's equations: sums of every load) taken apart: with
    them, no two columns could share a seed (and no two rows, where every row reads the body states), so
    CasADi's colouring would seed each column alone; without them the sparse rows colour well, the few dense
    ones take a seed each in reverse mode (the arrowhead pattern). The sparse rows' jacobian is
    ``_split_forward``'s (the same expressions as CasADi's one call); ``units`` (one per row, or None) as
    template_jacobian.forward_jacobian takes them, for the rows differentiated in forward mode; the result a
    template_jacobian.Deferred, its nonzeros in ``pool``."""
    sparsity = ca.jacobian_sparsity(expr, wrt)
    counts = np.diff(np.asarray(sparsity.T.colind()))  # nonzeros per row
    if not counts.size:
        return Deferred.of_sx(ca.jacobian(expr, wrt), pool)
    dense = counts > 8 * max(float(np.median(counts)), 1.0) + 16
    if not dense.any() or dense.all():
        return _split_forward(expr, wrt, counts, pool, units, sparsity)
    thin, thick = np.flatnonzero(~dense), np.flatnonzero(dense)
    parts = [_split_forward(expr[thin.tolist()], wrt, counts[thin], pool,
                            None if units is None else np.asarray(units)[thin]),
             Deferred.of_sx(ca.jacobian(expr[thick.tolist()], wrt), pool)]
    return Deferred.vertcat(parts).rows(np.argsort(np.concatenate([thin, thick])))


# CasADi's choice between forward and reverse mode for an SX jacobian (FunctionInternal::get_partition): forward
# when AD_WEIGHT * (forward colours) <= (1 - AD_WEIGHT) * (reverse colours); its default weight, measured on
# dense m x n jacobians of CasADi 3.8 (forward up to n = 2 m, reverse beyond). FORWARD_BATCH: the directions one
# forward sweep carries (its max_num_dir), so a row with more nonzeros than that needs sweeps of its own.
AD_WEIGHT, FORWARD_BATCH = 0.33, 64


def _split_forward(expr, wrt, counts, pool: Pool, units=None, sparsity=None) -> Deferred:
    """ca.jacobian(expr, wrt), the same expressions, cheaper where CasADi takes forward mode: a few rows with many
    nonzeros (the force rows of the body, sums of every strip's load: 300 at 45 elements per wing) set the number
    of forward directions (colours) for every row, and each direction is a sweep over the whole graph (8 s of
    the 45-element flying wing's 9); taken apart, in forward mode each, the wide rows sweep their own small graph
    with their many directions and the others the large graph with few. A forward-mode derivative of one output
    is the same expression whichever outputs are differentiated with it (the seeds of one colour never meet in a
    row that reads them), so the numbers are the same bit for bit. Where CasADi's pick of the mode is not clearly
    forward (within 10 % of its threshold), or no row is wide, the one call. With ``units`` (one per row: see
    template_jacobian.py), the rows in forward mode of a unit by their templates (the same operations, evaluated
    by mapped calls: the numbers to rounding, template_jacobian's docstring);
    ``sparsity`` the jacobian's, if known; ``pool`` as _arrow_jacobian's (the result a Deferred)."""
    wide = counts > max(FORWARD_BATCH, 2 * float(np.median(counts)))
    if (not wide.any() or wide.all()) and units is None:
        return Deferred.of_sx(ca.jacobian(expr, wrt), pool)
    sp = ca.jacobian_sparsity(expr, wrt) if sparsity is None else sparsity
    forward, reverse = sp.uni_coloring(sp.T).size2(), sp.T.uni_coloring(sp).size2()
    if not 1.1 * AD_WEIGHT * forward < (1 - AD_WEIGHT) * reverse:
        return Deferred.of_sx(ca.jacobian(expr, wrt), pool)
    units = np.full(counts.size, -1) if units is None else np.asarray(units)
    if not wide.any() or wide.all():  # CasADi's one call is in forward mode (above)
        return forward_jacobian(expr, wrt, units, pool, sp)
    a, b = np.flatnonzero(wide), np.flatnonzero(~wide)
    pattern = ca.DM(sp, 1.0)  # the rows' sparsity, for the templates' check
    parts = [forward_jacobian(expr[r.tolist()], wrt, units[r], pool, pattern[r.tolist(), :].sparsity())
             for r in (a, b)]
    return Deferred.vertcat(parts).rows(np.argsort(np.concatenate([a, b])))


class BlockJacobian:
    """``BlockJacobian(f, sizes)(xdot, x, u, w, p) -> (E, J, Bu, Bw)``: f a block_function, sizes the lengths of
    xdot, x, u, w; dense arrays as DenseFunction(functions.lin()) gives them.

    The unit lower triangular solve runs by levels of the cuts' dependency graph (a cut's level: one more than
    the highest of the cuts it reads; the cuts of one level are independent): the cuts ordered by level, each
    level's rows are one sparse-times-dense product of CSR rows with the rows already solved (forward), or with
    the later levels in reverse (adjoint). The levels are the recursions' depth (about the nodes of the longest
    beam twice), so a few tens of products whatever the size."""

    def __init__(self, f: ca.Function, sizes: tuple[int, int, int, int]):
        self.f, self.sizes = f, tuple(int(n) for n in sizes)
        self._buf, self._trig = f.buffer()
        self._held = None  # the products of the last evaluation (__call__)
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
        level = _levels(f.sparsity_out(3))  # block_function orders the cuts by level
        if np.any(np.diff(level) < 0):
            raise ValueError("chain_blocks: the cuts are not ordered by level")
        bounds = np.searchsorted(level, np.arange(level.max(initial=-1) + 2))
        levels = [(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:]) if b > a]
        Bz, Dv = self._matrix(1), self._matrix(2)
        self._rows = np.flatnonzero(np.diff(Bz.tocsr().indptr) > 0)  # the rows that read cuts
        self._cols = np.flatnonzero(np.diff(Dv.tocsc().indptr) > 0)  # the v the cuts read
        self._forward = self._cols.size <= self._rows.size
        # one CSR matrix per level over views of one buffer, refilled from d_z's nonzeros at each call: forward,
        # the rows of d_z (CSR of d_z: a permutation of CasADi's column-major nonzeros); adjoint, the rows of
        # d_z^T (its CSR is d_z's CCS as CasADi gives it). Each level's rows read only earlier (forward) or later
        # (adjoint) levels, so each multiplies the whole solution array.
        row, colind, shape = self._pattern[3]
        n = shape[0]
        if self._forward:
            P = sp.csc_matrix((np.arange(row.size, dtype=float), row, colind), shape=shape).tocsr()
            indptr, indices, self._perm = P.indptr, P.indices, P.data.astype(np.int64)
            steps = levels[1:]
        else:
            indptr, indices, self._perm = colind, row, None
            steps = list(reversed(levels[:-1]))
        self._buffer = np.zeros(row.size)
        self._steps = []
        for a, b in steps:
            lo, hi = int(indptr[a]), int(indptr[b])
            if hi > lo:
                m = sp.csr_matrix((self._buffer[lo:hi].copy(), indices[lo:hi], indptr[a:b + 1] - lo),
                                  shape=(b - a, n))
                m.data = self._buffer[lo:hi]  # the view (the constructor may copy)
                self._steps.append((a, b, m))
        if any(not np.shares_memory(m.data, self._buffer) for _, _, m in self._steps):
            raise RuntimeError("chain_blocks: scipy copied a level's nonzeros")

    def _matrix(self, i: int) -> sp.csc_matrix:
        row, colind, shape = self._pattern[i]
        return sp.csc_matrix((self._data[i], row, colind), shape=shape)

    def __call__(self, *args, winds: bool = True, beside=None):
        """(E, J, Bu, Bw); ``winds`` False: (E, J, Bu), the winds' columns never formed (each column of the
        products is its own sum, so the others are the same numbers). The last evaluation is kept: a call at the
        same inputs (bit for bit: a trim's last jacobian and the linearization there) gives its numbers again
        without evaluating the blocks, forming only the columns not formed yet. ``beside``: a call made once in
        the caller's thread while the solve's halves run in theirs (CasADi work, which holds the GIL, beside the
        solve's numpy, which does not: a trim's prefetch of its linearization's mass matrix); its result is
        dropped."""
        new = [np.asarray(a, dtype=float).ravel() for a in args]
        if self._held is None or not all(np.array_equal(d, a) for d, a in zip(self._in, new)):
            for dst, a in zip(self._in, new):
                dst[:] = a
            self._trig()
            self._held = {}  # this evaluation's products: "states" (xdot, x, u columns), "winds", "WT"
        n_xd, n_x, n_u, n_w = self.sizes
        a, b, c = n_xd, n_xd + n_x, n_xd + n_x + n_u
        held = self._held
        if "states" not in held:
            held["states"], beside = self._columns(0, c, beside), None
        if beside is not None:
            beside()
        R = held["states"]
        if not winds:
            return R[:, :a].copy(), -R[:, a:b], -R[:, b:c]
        if "winds" not in held:
            held["winds"] = self._columns(c, c + n_w)
        return R[:, :a].copy(), -R[:, a:b], -R[:, b:c], -held["winds"]

    def _columns(self, lo: int, hi: int, beside=None) -> np.ndarray:
        """dr/dv's columns lo:hi from the blocks of the last evaluation. The solve's right-hand sides (forward: the
        columns of d_v the cuts read; adjoint: the rows of B_z) are independent, so they are solved in two halves
        side by side where that is worth a thread (flexsim/threads.py): each number is the same sum as in one
        solve, bit for bit. ``beside``: __call__'s, made here beside the solve (or before it, if there is none)."""
        Bv, Bz, Dv = (self._matrix(i) for i in range(3))
        R = Bv[:, lo:hi].toarray()
        rows, cols = self._rows, self._cols[(self._cols >= lo) & (self._cols < hi)]
        first = [] if beside is None else [beside]  # concurrently's first call runs in this thread
        if not (rows.size and cols.size):
            for f in first:
                f()
            return R
        if "buffer" not in self._held:
            d = self._data[3]
            self._buffer[:] = d if self._perm is None else d[self._perm]
            self._held["buffer"] = True
        if self._forward:  # X = dz/dv on the columns the cuts read: X = d_v + d_z X, level by level
            parts = self._halves(cols.size)

            def solved(p):
                X = Dv[:, cols[p]].toarray(order="C")  # C order: each level's rows a view
                for l0, l1, m in self._steps:
                    X[l0:l1] += m @ X
                return Bz @ X
            solves = threads.concurrently(*first, *(lambda p=p: solved(p) for p in parts),
                                          parallel=len(parts) > 1)[len(first):]
            for p, BzX in zip(parts, solves):
                R[:, cols[p] - lo] += BzX
        else:  # adjoint: W = dr/dz on the rows that read cuts, W^T = B_z^T + d_z^T W^T (the same for all columns)
            if "WT" not in self._held:
                parts = self._halves(rows.size)
                Bzr = Bz.tocsr()

                def solved(p):
                    WT = Bzr[rows[p]].T.toarray(order="C")
                    for l0, l1, m in self._steps:
                        WT[l0:l1] += m @ WT
                    return WT
                solves = threads.concurrently(*first, *(lambda p=p: solved(p) for p in parts),
                                              parallel=len(parts) > 1)[len(first):]
                self._held["WT"] = tuple(zip(parts, solves))
                first = []
            DvT = Dv[:, lo:hi].T.tocsr()
            held = self._held["WT"]
            products = threads.concurrently(*first, *(lambda WT=WT: (DvT @ WT).T for _, WT in held),
                                            parallel=len(held) > 1)[len(first):]
            for (p, _), P in zip(held, products):
                R[rows[p]] += P
        return R

    def _halves(self, k: int) -> list[np.ndarray]:
        """The right-hand sides' indices in two halves where solving them side by side is worth a thread (the
        solve's multiply-adds: d_z's nonzeros per right-hand side), else in one."""
        two = threads.worth(self._buffer.size * k) and k > 1
        return np.array_split(np.arange(k), 2) if two else [np.arange(k)]


def _nonempty_columns(m: sp.csc_matrix) -> np.ndarray:
    return np.flatnonzero(np.diff(m.indptr) > 0)
