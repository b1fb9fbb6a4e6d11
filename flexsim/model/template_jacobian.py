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


def forward_jacobian(expr: ca.SX, wrt: ca.SX, units, sparsity: ca.Sparsity | None = None) -> ca.SX:
    """``ca.jacobian(expr, wrt, {"allow_reverse": False})``: the rows of each unit (``units[i]``: row i's unit,
    -1 none) through their kind's template, the others by CasADi (module docstring). ``wrt`` a vector of
    symbols; symbols of ``expr`` not in it (parameters) are inputs of the templates, not differentiated;
    ``sparsity`` the jacobian's (ca.jacobian_sparsity), if known."""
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
        for kept, group in same.items():
            if len(group) < 2:  # a template of one would cost more than CasADi's derivative
                loose += [g[0] for g in group]
                continue
            fn, Jr, Jc = _template_jacobian(members[0][3], algorithm, baked, kept, dvars)
            lifted = np.setdiff1d(np.arange(len(members[0][2])), baked)
            for rows, syms, values in group:
                cols = np.array([col_of[syms[j].element_hash()] for j in dvars], dtype=np.int64)
                r_all.append(rows[Jr])
                c_all.append(cols[Jc])
                nz_all.append(fn(ca.vertcat(*syms), ca.DM(values[lifted].reshape(-1, 1))))
    rest = np.concatenate(loose)
    if rest.size:
        Jrest = ca.jacobian(expr[rest.tolist()], wrt, _FORWARD)
        rr, cc = (np.asarray(a, dtype=np.int64) for a in Jrest.sparsity().get_triplet())
        r_all.append(rest[rr])
        c_all.append(cc)
        nz_all.append(Jrest.nz[:] if Jrest.nnz() else ca.SX(0, 1))
    if not r_all:
        return ca.SX(n_rows, n_cols)
    r, c = np.concatenate(r_all), np.concatenate(c_all)
    order = np.lexsort((r, c))  # CasADi's nonzeros are column-major
    J = ca.SX(ca.Sparsity.triplet(n_rows, n_cols, r[order].tolist(), c[order].tolist()),
              ca.vertcat(*nz_all)[order.tolist()])
    if J.sparsity() != (ca.jacobian_sparsity(expr, wrt) if sparsity is None else sparsity):
        raise RuntimeError("forward_jacobian: the templates' sparsity is not the jacobian's")
    return J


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
