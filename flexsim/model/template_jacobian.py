"""Forward-mode jacobians of rows made of repeated pieces (a model's strips, mass points), each piece's
derivative built once (issue 23 item 1: the build's time at scale).

CasADi's forward mode sweeps every instruction of a row's graph once per direction (colour) its inputs take; a
strip's loads read about 50 inputs (node states, element coordinates and rates, body states, lag states, winds),
so their jacobian costs about 1.2 us of CPU per jacobian instruction to build, while calling (inlining) an SX
function costs about 0.35 us per instruction (README, "Geometrically exact beams"). The rows of one
piece (a ``unit``: structure/cuts.py, the loads at one section) are one small SX function of the symbols they read;
pieces of the same kind have the same algorithm up to their constants (stations, offsets, chords, coefficients). So
per kind the algorithm is rebuilt once with its constants as inputs (a template), its forward-mode jacobian taken
once, and that jacobian called on each piece's symbols and constants.

The jacobian is ``Deferred``: its nonzeros are places in a ``Pool``, which makes them one MX vector of the
symbols (``Pool.nonzeros``): each group of units of one template **one mapped call** (``fn.map(N)``: the
template's jacobian evaluated numerically on each unit's symbols and constants), and the derivatives of the other
rows one SX function. Not inlined: inlining (calling the template on SX) costs 0.35 us per instruction of every
unit's copy and made the block function one SX function of 4.1M instructions at 45 elements per wing; mapped, each
template is built once and evaluated per unit (3.5M instructions evaluated, block_jacobian.called_instructions),
and the 45-element setup takes about 1.2 s less (of 10), its peak memory 620 -> 430 MB
(`python benchmarks/exact_scaling.py 45`; README, "Geometrically exact beams").

Exactness: the template's algorithm is the piece's, instruction for instruction, so its forward derivatives are
the operations CasADi's forward mode makes on the piece (a forward-mode derivative of an output is the same
expression whichever other outputs or columns are differentiated with it: block_jacobian._split_forward). Two
pieces are of one kind when their printed algorithms (Function.str(True), the constants masked) are the same text:
the same operations on the same work variables, inputs and outputs. ``pow`` prints the same for a constant and a
variable exponent, so a kind with it (or with any operation outside ``_SAFE``) is differentiated by CasADi directly.
The result's sparsity is checked against ``ca.jacobian_sparsity``. The numbers are CasADi's to rounding, not bit
for bit: CasADi simplifies an SX operation by the values of its constant operands as it builds it (SXElem::binary,
casadi/core/sx_elem.cpp: c1 * (c2 * x) -> (c1 c2) * x, (x / c) * c -> x, the swap x * c -> c * x, and the rules
of equal operands, equal constants being equal nodes), so CasADi's own derivative of a piece, or a template
inlined with the piece's constants, folds constants that the mapped call, evaluating the template's operations as
they are, multiplies one after the other. Measured (block function at 45 elements per wing, 3 inputs): per output
max |difference| / max |entry| = 1.3e-16, no NaN, some zeros of other sign (tests/test_template_jacobian.py asserts 1e-14 of
the largest entry).
The constants that an operation other than +, - and * reads stay numbers in the template (``_baked``), so the units
of a kind are grouped by their values too.
"""

from __future__ import annotations

import re

import casadi as ca
import numpy as np

_FORWARD = {"allow_reverse": False}
_CONST = re.compile(r"@\d+ = (?!input)[^@]*;$")  # an OP_CONST instruction as Function.str prints it
_SAFE = frozenset(getattr(ca, n) for n in (
    "OP_ADD", "OP_SUB", "OP_MUL", "OP_DIV", "OP_NEG", "OP_EXP", "OP_LOG", "OP_SQRT", "OP_SQ", "OP_TWICE",
    "OP_SIN", "OP_COS", "OP_TAN", "OP_ASIN", "OP_ACOS", "OP_ATAN", "OP_ATAN2", "OP_SINH", "OP_COSH", "OP_TANH",
    "OP_FABS", "OP_SIGN", "OP_INV", "OP_FMIN", "OP_FMAX", "OP_HYPOT", "OP_IF_ELSE_ZERO", "OP_LT", "OP_LE",
    "OP_EQ", "OP_NE", "OP_NOT", "OP_AND", "OP_OR", "OP_FLOOR", "OP_CEIL", "OP_COPYSIGN"))


def forward_jacobian(expr: ca.SX, wrt: ca.SX, units, pool: Pool, sparsity: ca.Sparsity | None = None) -> Deferred:
    """``ca.jacobian(expr, wrt, {"allow_reverse": False})`` (to rounding: module docstring) as a ``Deferred``
    jacobian of ``pool``: the rows of each unit (``units[i]``: row i's unit, -1 none) through their kind's template,
    each group of units of one template one mapped call of it, the other rows' derivatives CasADi's (SX nonzeros
    of the pool). ``wrt`` a vector of symbols; symbols of ``expr`` not in it (parameters) are inputs of the
    templates, not differentiated; ``sparsity`` the jacobian's (ca.jacobian_sparsity), if known."""
    units = np.asarray(units, dtype=np.int64)
    n_rows, n_cols = expr.numel(), wrt.numel()
    col_of = {w.element_hash(): i for i, w in enumerate(ca.vertsplit(wrt))}
    kinds: dict[tuple, list] = {}  # (algorithm text, which inputs are in wrt) -> the units of that kind
    loose = [np.flatnonzero(units < 0)]  # rows CasADi differentiates itself
    for u in np.unique(units[units >= 0]):
        rows = np.flatnonzero(units == u)
        e = expr[rows.tolist()]
        syms = ca.symvar(e)
        f = ca.Function("unit", [ca.vertcat(*syms)], [e])
        lines = f.str(True).split("\n")[2:]
        if len(lines) != f.n_instructions():
            loose.append(rows)
            continue
        consts = [k for k, line in enumerate(lines) if _CONST.match(line)]
        for k in consts:
            lines[k] = "C"
        d = tuple(s.element_hash() in col_of for s in syms)
        kinds.setdefault(("\n".join(lines), d), []).append((rows, syms, consts, f))
    r_all, c_all, nz_all = [], [], []
    for (_, d), members in kinds.items():
        algorithm = _algorithm(members[0][3]) if len(members) > 1 else None
        baked = _baked(algorithm) if algorithm is not None else None
        if baked is None:
            loose += [m[0] for m in members]
            continue
        dvars = [j for j, x in enumerate(d) if x]
        same: dict[tuple, list] = {}  # the members by the values of their baked constants
        for rows, syms, consts, f in members:
            values = np.array([f.instruction_constant(k) for k in consts], dtype=float)
            same.setdefault(tuple(values[baked].tolist()), []).append((rows, syms, values))
        lifted = np.setdiff1d(np.arange(len(members[0][2])), baked)
        for kept, group in same.items():
            if len(group) < 2:  # a template of one would cost more than CasADi's derivative
                loose += [g[0] for g in group]
                continue
            fn, Jr, Jc = _template_jacobian(members[0][3], algorithm, baked, kept, dvars)
            for rows, syms, _ in group:
                cols = np.array([col_of[syms[j].element_hash()] for j in dvars], dtype=np.int64)
                r_all.append(rows[Jr])
                c_all.append(cols[Jc])
            first = pool.add_call(fn, np.array([[pool.index[x.element_hash()] for x in g[1]] for g in group]).T,
                                  np.array([g[2][lifted] for g in group], dtype=float).reshape(len(group), -1).T)
            nz_all += np.split(first, len(group))
    rest = np.concatenate(loose)
    if rest.size:
        Jrest = ca.jacobian(expr[rest.tolist()], wrt, _FORWARD)
        rr, cc = (np.asarray(a, dtype=np.int64) for a in Jrest.sparsity().get_triplet())
        r_all.append(rest[rr])
        c_all.append(cc)
        nz_all.append(pool.add_sx(Jrest.nz[:] if Jrest.nnz() else ca.SX(0, 1)))
    cat = (lambda a: np.concatenate(a) if a else np.zeros(0, np.int64))
    J = Deferred((n_rows, n_cols), cat(r_all), cat(c_all), cat(nz_all))
    if J.sparsity() != (ca.jacobian_sparsity(expr, wrt) if sparsity is None else sparsity):
        raise RuntimeError("forward_jacobian: the templates' sparsity is not the jacobian's")
    return J


class Pool:
    """The nonzeros of ``Deferred`` jacobians over the symbols ``syms`` (a vector of symbols: every symbol the
    expressions read): SX vectors of them (one SX function when made MX) and mapped calls of templates (their
    inputs the entries of ``syms`` at given places, and constants); each nonzero known by its place in the order
    of adding (a ``Deferred``'s ``src``)."""

    def __init__(self, syms: ca.SX):
        self.syms = syms
        self.index = {x.element_hash(): i for i, x in enumerate(ca.vertsplit(syms))}
        self._sx: list[tuple[int, ca.SX]] = []
        self._calls: list[tuple[int, ca.Function, np.ndarray, np.ndarray]] = []
        self.n = 0

    def add_sx(self, nz: ca.SX) -> np.ndarray:
        """The places of an SX vector's entries."""
        self._sx.append((self.n, nz))
        self.n += nz.numel()
        return np.arange(self.n - nz.numel(), self.n, dtype=np.int64)

    def add_call(self, fn: ca.Function, at: np.ndarray, constants: np.ndarray) -> np.ndarray:
        """The places of ``fn``'s nonzeros (a column; ``fn(x, c)``) for each column k of ``at`` (x = syms[at[:, k]])
        and of ``constants`` (c), unit k's after unit k - 1's."""
        m = fn.nnz_out(0) * at.shape[1]
        self._calls.append((self.n, fn, np.asarray(at, np.int64), np.asarray(constants, float)))
        self.n += m
        return np.arange(self.n - m, self.n, dtype=np.int64)

    def nonzeros(self, syms: ca.MX) -> tuple[ca.MX, np.ndarray]:
        """(the pool's nonzeros as one MX vector of ``syms`` (the MX counterpart of the pool's symbols), the place
        in it of each nonzero added): the SX vectors first (one SX function), then the mapped calls."""
        where = np.zeros(self.n, np.int64)
        parts, at = [], 0
        if self._sx:
            sx = ca.vertcat(*[v for _, v in self._sx])
            parts.append(ca.Function("template_loose", [self.syms], [sx])(syms))
            for first, v in self._sx:
                where[first:first + v.numel()] = np.arange(at, at + v.numel())
                at += v.numel()
        for first, fn, ix, c in self._calls:
            n = ix.shape[1]
            x = ca.reshape(syms[ix.ravel(order="F").tolist()], ix.shape[0], n)
            parts.append(ca.vec(fn.map(n)(x, ca.DM(c))))
            m = fn.nnz_out(0) * n
            where[first:first + m] = np.arange(at, at + m)
            at += m
        return (ca.vertcat(*parts) if parts else ca.MX(0, 1)), where


class Deferred:
    """A sparse matrix whose nonzeros are in a ``Pool``: its shape and the triplets (row r, column c, place src
    of the nonzero in the pool), in any order."""

    def __init__(self, shape: tuple[int, int], r: np.ndarray, c: np.ndarray, src: np.ndarray):
        self.shape = (int(shape[0]), int(shape[1]))
        self.r, self.c, self.src = (np.asarray(a, np.int64) for a in (r, c, src))

    @staticmethod
    def of_sx(J: ca.SX, pool: Pool) -> Deferred:
        r, c = (np.asarray(a, np.int64) for a in J.sparsity().get_triplet())
        return Deferred(J.shape, r, c, pool.add_sx(J.nz[:] if J.nnz() else ca.SX(0, 1)))

    @staticmethod
    def vertcat(parts: list[Deferred]) -> Deferred:
        at = np.cumsum([0] + [p.shape[0] for p in parts])
        return Deferred((int(at[-1]), parts[0].shape[1]), np.concatenate([p.r + a for p, a in zip(parts, at)]),
                        np.concatenate([p.c for p in parts]), np.concatenate([p.src for p in parts]))

    def rows(self, order) -> Deferred:
        """``J[order, :]``, ``order`` a permutation of the rows."""
        new = np.empty(self.shape[0], np.int64)
        new[np.asarray(order, np.int64)] = np.arange(self.shape[0])
        return Deferred(self.shape, new[self.r], self.c, self.src)

    def _sorted(self):
        order = np.lexsort((self.r, self.c))  # CasADi's nonzeros are column-major
        return self.r[order], self.c[order], self.src[order]

    def sparsity(self) -> ca.Sparsity:
        r, c, _ = self._sorted()
        return ca.Sparsity.triplet(*self.shape, r.tolist(), c.tolist())

    def mx(self, nz: ca.MX, where: np.ndarray) -> ca.MX:
        """The matrix, its nonzeros taken from ``nz``, ``where`` as ``Pool.nonzeros`` gives them."""
        r, c, src = self._sorted()
        return ca.MX(ca.Sparsity.triplet(*self.shape, r.tolist(), c.tolist()), nz[where[src].tolist()])


def _algorithm(f: ca.Function) -> list[tuple]:
    """(operation, inputs, outputs) of each instruction of ``f``."""
    return [(f.instruction_id(k), f.instruction_input(k), f.instruction_output(k)) for k in range(f.n_instructions())]


def _baked(algorithm: list[tuple]):
    """The constants of an algorithm (their order in it) that its template keeps as numbers: those an operation
    other than +, -, * reads (a divisor's inverse, for one, CasADi folds into a constant as it differentiates, and
    a product with the inverse of a symbol becomes a division: other rounding); None where it has an operation
    outside ``_SAFE``."""
    const_at, baked, k_const = {}, set(), 0  # work variable -> the constant it holds
    for op, i, o in algorithm:
        if op == ca.OP_CONST:
            const_at[o[0]] = k_const
            k_const += 1
            continue
        if op == ca.OP_OUTPUT:
            continue
        if op != ca.OP_INPUT:
            if op not in _SAFE:
                return None
            if op not in (ca.OP_ADD, ca.OP_SUB, ca.OP_MUL):
                baked.update(const_at[j] for j in i if j in const_at)
        const_at.pop(o[0], None)
    return sorted(baked)


def _template_jacobian(f: ca.Function, algorithm: list[tuple], baked: list[int], kept: tuple, dvars: list[int]):
    """(function (inputs, lifted constants) -> the jacobian's nonzeros, their rows, their columns): ``f``'s
    algorithm (``_algorithm``) rebuilt with its constants as inputs but the ``baked`` ones (their values
    ``kept``), differentiated in forward mode in the inputs ``dvars``."""
    n_const = sum(op == ca.OP_CONST for op, _, _ in algorithm)
    xs, cs = ca.SX.sym("x", f.nnz_in(0)), ca.SX.sym("c", n_const - len(baked))
    x_k, c_k = ca.vertsplit(xs), ca.vertsplit(cs)  # their entries (one call, not one per entry)
    value = dict(zip(baked, kept))
    work, outs, k_const, k_lift = {}, {}, 0, 0
    for op, i, o in algorithm:
        if op == ca.OP_CONST:
            if k_const in value:
                work[o[0]] = ca.SX(value[k_const])
            else:
                work[o[0]] = c_k[k_lift]
                k_lift += 1
            k_const += 1
        elif op == ca.OP_INPUT:
            work[o[0]] = x_k[i[1]]
        elif op == ca.OP_OUTPUT:
            outs[o[1]] = work[i[0]]
        elif len(i) == 2:
            work[o[0]] = ca.SX.binary(op, work[i[0]], work[i[1]])
        else:
            work[o[0]] = ca.SX.unary(op, work[i[0]])
    if len(outs) != f.nnz_out(0):
        raise RuntimeError("template_jacobian: an output without its instruction")
    J = ca.jacobian(ca.vertcat(*[outs[j] for j in range(f.nnz_out(0))]), xs[dvars], _FORWARD)
    rows, cols = (np.asarray(a, dtype=np.int64) for a in J.sparsity().get_triplet())
    return ca.Function("template_jacobian", [xs, cs], [J.nz[:] if J.nnz() else ca.SX(0, 1)]), rows, cols
