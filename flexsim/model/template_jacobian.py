"""Forward-mode jacobians of rows made of repeated pieces (a model's strips, mass points), each piece's
derivative built once (issue 23 item 1: the build's time at scale).

CasADi's forward mode sweeps every instruction of a row's graph once per direction (colour) its inputs take; a
strip's loads read about 50 inputs (node states, element coordinates and rates, body states, lag states, winds),
so their jacobian costs about 1.2 us of CPU per jacobian instruction to build, while calling (inlining) an SX
function costs about 0.35 us per instruction (measurements: NOTES-setup35.md, NOTES-tmpl35.md). The rows of one
piece (a ``unit``: structure/cuts.py, the loads at one section) are one small SX function of the symbols they read;
pieces of the same kind have the same algorithm up to their constants (stations, offsets, chords, coefficients). So
per kind the algorithm is rebuilt once with its constants as inputs (a template), its forward-mode jacobian taken
once, and that jacobian called on each piece's symbols and constants.

Exactness: the template's algorithm is the piece's, instruction for instruction, so its forward derivatives are
the operations CasADi's forward mode makes on the piece (a forward-mode derivative of an output is the same
expression whichever other outputs or columns are differentiated with it: block_jacobian._split_forward); the
constants come back as themselves when the template is called, and CasADi folds them as it builds the call's
graph, as it folded them while differentiating the piece. Two pieces are of one kind when their printed algorithms
(Function.str(True), the constants masked) are the same text: the same operations on the same work variables,
inputs and outputs. ``pow`` prints the same for a constant and a variable exponent, so a kind with it (or with any
operation outside ``_SAFE``) is differentiated by CasADi directly. The result's sparsity is checked against
``ca.jacobian_sparsity``; the numbers are the same bit for bit on the flying wing's load rows (tmpl35's A/B).
"""

from __future__ import annotations

import os as _os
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


def forward_jacobian(expr: ca.SX, wrt: ca.SX, units, sparsity: ca.Sparsity | None = None, pool: Pool | None = None):
    """``ca.jacobian(expr, wrt, {"allow_reverse": False})``: the rows of each unit (``units[i]``: row i's unit,
    -1 none) through their kind's template, the others by CasADi (module docstring). ``wrt`` a vector of
    symbols; symbols of ``expr`` not in it (parameters) are inputs of the templates, not differentiated;
    ``sparsity`` the jacobian's (ca.jacobian_sparsity), if known. With a ``pool``, a ``Deferred`` jacobian: each
    group of units of one template one mapped call of it (the template's jacobian evaluated per unit, not
    inlined), the other rows' derivatives SX nonzeros of the pool."""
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
        same: dict[tuple, list] = {}  # the members by their baked constants (places, values)
        for rows, syms, consts, f in members:
            values = np.array([f.instruction_constant(k) for k in consts], dtype=float)
            kept = baked if pool is None else _evaluated(values, baked)
            same.setdefault((tuple(kept), tuple(values[kept].tolist())), []).append((rows, syms, values))
        work = list(same.items())
        while work:
            (kept_at, kept), group = work.pop(0)
            if len(group) < 2:  # a template of one would cost more than CasADi's derivative
                loose += [g[0] for g in group]
                continue
            fn, Jr, Jc = _template_jacobian(members[0][3], algorithm, list(kept_at), kept, dvars)
            lifted = np.setdiff1d(np.arange(len(members[0][2])), kept_at)
            if pool is not None:
                unsafe = [] if _os.environ.get('FLEXSIM_TJ_NO_UNSAFE') else _unsafe(fn)  # EXPERIMENT toggle
                if unsafe:  # keep those as numbers too: the group by their values
                    more = tuple(sorted(set(kept_at).union(lifted[unsafe].tolist())))
                    split: dict[tuple, list] = {}
                    for g in group:
                        split.setdefault((more, tuple(g[2][list(more)].tolist())), []).append(g)
                    work += list(split.items())
                    continue
            for rows, syms, values in group:
                cols = np.array([col_of[syms[j].element_hash()] for j in dvars], dtype=np.int64)
                r_all.append(rows[Jr])
                c_all.append(cols[Jc])
                if pool is None:
                    nz_all.append(fn(ca.vertcat(*syms), ca.DM(values[lifted].reshape(-1, 1))))
            if pool is not None:
                first = pool.add_call(fn, np.array([[pool.index[x.element_hash()] for x in g[1]] for g in group]).T,
                                      np.array([g[2][lifted] for g in group], dtype=float).reshape(len(group), -1).T)
                nz_all += np.split(first, len(group))
    rest = np.concatenate(loose)
    if rest.size:
        Jrest = ca.jacobian(expr[rest.tolist()], wrt, _FORWARD)
        rr, cc = (np.asarray(a, dtype=np.int64) for a in Jrest.sparsity().get_triplet())
        r_all.append(rest[rr])
        c_all.append(cc)
        if pool is None:
            nz_all.append(Jrest.nz[:] if Jrest.nnz() else ca.SX(0, 1))
        else:
            nz_all.append(pool.add_sx(Jrest.nz[:] if Jrest.nnz() else ca.SX(0, 1)))
    if pool is not None:
        cat = (lambda a: np.concatenate(a) if a else np.zeros(0, np.int64))
        J = Deferred((n_rows, n_cols), cat(r_all), cat(c_all), cat(nz_all))
        if J.sparsity() != (ca.jacobian_sparsity(expr, wrt) if sparsity is None else sparsity):
            raise RuntimeError("forward_jacobian: the templates' sparsity is not the jacobian's")
        return J
    if not r_all:
        return ca.SX(n_rows, n_cols)
    r, c = np.concatenate(r_all), np.concatenate(c_all)
    order = np.lexsort((r, c))  # CasADi's nonzeros are column-major
    J = ca.SX(ca.Sparsity.triplet(n_rows, n_cols, r[order].tolist(), c[order].tolist()),
              ca.vertcat(*nz_all)[order.tolist()])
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


_SPECIAL = frozenset((0.0, 1.0, -1.0, 2.0, -2.0, 0.5, -0.5))


def _evaluated(values: np.ndarray, baked: list[int]) -> list[int]:
    """The constants a template evaluated numerically (a mapped call: Pool) keeps as numbers: the ``baked`` ones,
    and those whose value is special (0, +-1, +-2, +-1/2) or that of another constant of the unit. CasADi
    simplifies an expression as it builds it by the values of constants (0 * x -> 0) and by the identity of its
    operands ((a * y) / y -> a, x - x -> 0), and equal constants are one node; so inlined, such a constant could
    make the piece's expressions other than the template's (an identity rule: other rounding), while evaluated,
    the template's operations are made as they are."""
    value, seen = np.asarray(values, float), {}
    for v in np.abs(value).tolist():
        seen[v] = seen.get(v, 0) + 1
    extra = [k for k, v in enumerate(value.tolist()) if v in _SPECIAL or seen[abs(v)] > 1 or v != v]
    return sorted(set(baked).union(extra))


_CONSTANT_RULES = frozenset((ca.OP_ADD, ca.OP_SUB, ca.OP_MUL, ca.OP_DIV))


def _unsafe(fn: ca.Function) -> list[int]:
    """The lifted constants (entries of ``fn``'s second input) that CasADi could simplify with, were ``fn`` inlined
    with them as numbers, by rules that depend on an operand's being a constant: constants folded, reordered or
    cancelled (c1 * (c2 * x) -> (c1 c2) * x, (x / c) * c -> x), all one level deep (SXElem::binary). A lifted
    constant is safe where every operation reading it has no other constant operand and no operand that itself reads a
    constant, and every operation reading that one's result has no constant operand: then the operations are the
    same whether the constant is a number or a symbol, and the mapped call evaluates what inlining would build."""
    kind: list[int] = []  # per instruction: -2 an operation, -1 a constant (OP_CONST), j >= 0 lifted constant j
    reads: list[tuple] = []  # the instructions whose results an instruction reads
    ops: list[int] = []
    at: dict[int, int] = {}  # work variable -> the instruction that last wrote it
    for k in range(fn.n_instructions()):
        op = fn.instruction_id(k)
        ops.append(op)
        if op == ca.OP_OUTPUT:
            kind.append(-2)
            reads.append(())
            continue
        i, o = fn.instruction_input(k), fn.instruction_output(k)
        if op == ca.OP_INPUT:
            kind.append(i[1] if i[0] == 1 else -2)
            reads.append(())
        elif op == ca.OP_CONST:
            kind.append(-1)
            reads.append(())
        else:
            kind.append(-2)
            reads.append(tuple(at[j] for j in i))
        at[o[0]] = k
    const = [c != -2 for c in kind]
    # an operation reading a constant, or its negation or if_else_zero (rules move those outward: -(a) * c ->
    # -(a * c)); carry: the lifted constants it reads so
    near, carry = [False] * len(kind), [()] * len(kind)
    for k, r in enumerate(reads):
        if any(const[j] for j in r):
            near[k], carry[k] = True, tuple(kind[j] for j in r if kind[j] >= 0)
        elif ops[k] in (ca.OP_NEG, ca.OP_IF_ELSE_ZERO) and any(near[j] for j in r):
            near[k], carry[k] = True, tuple(c for j in r for c in carry[j])
    unsafe = set()
    for k, r in enumerate(reads):
        lifted = [kind[j] for j in r if kind[j] >= 0]
        if not lifted:
            continue
        if len(r) < 2 or sum(const[j] or near[j] for j in r) > 1:
            unsafe.update(lifted)
    for k, r in enumerate(reads):  # the readers of an operation that read a lifted constant
        for j in r:
            if near[j] and any(const[m] for m in r if m != j):
                unsafe.update(carry[j])
    return sorted(unsafe)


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
