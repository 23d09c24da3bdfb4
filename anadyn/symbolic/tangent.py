"""Derivatives of straight-line programs by forward or reverse accumulation (the chain rule,
assignment by assignment), keeping every shared subexpression shared.

A :class:`~anadyn.symbolic.program.Program` is a list of assignments ``s = e(a, b, …)`` whose
arguments are earlier assignments or inputs.  Given *seeds* — the tangent ``ẋ_d`` of some inputs
``x`` in directions ``d`` (``q_k`` ↦ {k: 1} for a Jacobian column, ``q_k`` ↦ {0: q̇_k} for a time
derivative) — :func:`tangents` computes, in the program's own order,

    ṡ_d = Σ_a (∂e/∂a) ȧ_d       for every assignment s = e and every direction d,

with ∂e/∂a by SymEngine's differentiation of the *one* right-hand side (a few operations: the
program is already split into small named pieces), each partial that serves several directions
named once, and each nonzero tangent named.  Tangents that are structurally zero are never
formed (the sparsity of a serial chain: τ_i does not depend on q_k through the bodies inward of
joint k).  The derivatives of sin q_j and cos q_j are the program's own c_j and −s_j.

:func:`adjoints` is the reverse accumulation: the partials once, then one backward sweep per
output (s̄ = ∂y/∂s, ā += ∂e/∂a · s̄); for N outputs and 2N variables (∂τ/∂q, ∂τ/∂q̇) it is
often cheaper, and :func:`differentiate` keeps whichever of the two programs costs less.

The sign function (Coulomb friction) has derivative zero away from its jump, and is treated so:
``sign(x)`` is held constant.  Cost: a tangent costs at most a few times the operations of the
program per direction, usually far less; the resulting program is CSE'd once more.
"""
from __future__ import annotations

import symengine as se

from anadyn.symbolic.program import Program, _live, _order, eliminate_common

ZERO, ONE = se.Integer(0), se.Integer(1)


def _trivial(e) -> bool:
    return e.is_Atom or (e.is_Mul and len(e.args) == 2 and e.args[0].is_Number
                         and e.args[1].is_Atom)


class _Namer:
    """Fresh names ``{base}_{suffix}`` (``_2``, ``_3``, … on a clash) for new assignments."""

    def __init__(self, taken):
        self.taken = set(taken)

    def __call__(self, base: str) -> se.Symbol:
        name, k = base, 2
        while name in self.taken:
            name = f"{base}_{k}"
            k += 1
        self.taken.add(name)
        return se.Symbol(name)


def _signs(e):
    """Every ``sign(…)`` node of ``e``."""
    out = set()
    stack = [e]
    while stack:
        x = stack.pop()
        if x.is_Atom:
            continue
        if x.is_Function and type(x).__name__ == "sign":
            out.add(x)
            continue
        stack.extend(x.args)
    return out


def _trig_names(assignments) -> dict:
    """{sin(x): s, cos(x): c} of the program's assignments s = sin x, c = cos x."""
    return {e: s for s, e in assignments
            if e.is_Function and type(e).__name__ in ("sin", "cos")}


def partial(e, a, trig: dict, signs=None):
    """∂e/∂a of one right-hand side, with sign(…) held constant and sin/cos of a joint variable
    replaced by the program's named s_j, c_j (``trig``: {sin(q_j): s_j, cos(q_j): c_j}).
    ``signs``: the sign(…) nodes of ``e`` when already known (:func:`_signs`)."""
    sg = signs if signs is not None else _signs(e) if "sign" in str(e) else set()
    if sg:
        hold = {x: se.Symbol(f"__sign{i}") for i, x in enumerate(sorted(sg, key=str))}
        d = se.diff(e.xreplace(hold), a).xreplace({v: k for k, v in hold.items()})
    else:
        d = se.diff(e, a)
    return d.xreplace(trig) if trig and not d.is_Number else d


def tangents(assignments, outputs, seeds: dict, n_dirs: int, taken, suffix) -> tuple:
    """Forward accumulation (module docstring) over ``assignments`` (((s, e), …) in order) for
    ``outputs``: (the new assignments, in order, each after what it reads; the tangents of the
    outputs, one list of ``n_dirs`` expressions each).  ``seeds``: {input symbol: {direction:
    tangent}}; ``suffix(d)``: the name suffix of direction d (``"q3"``); ``taken``: names in use."""
    name = _Namer(taken)
    trig = _trig_names(assignments)
    grad: dict = {x: dict(g) for x, g in seeds.items()}
    new: list = []

    def combine(e, base):
        acc: dict = {}
        signs = None                 # found once per right-hand side, when first needed
        for a in sorted(e.free_symbols, key=str):
            ga = grad.get(a)
            if not ga:
                continue
            if signs is None:
                signs = _signs(e) if "sign" in str(e) else set()
            pa = partial(e, a, trig, signs)
            if pa == 0:
                continue
            if len(ga) > 1 and not _trivial(pa):
                s = name(f"{base}_d{a}")
                new.append((s, pa))
                pa = s
            for d, v in ga.items():
                t = pa * v
                acc[d] = t if d not in acc else acc[d] + t
        return acc

    for s, e in assignments:
        acc = combine(e, str(s))
        g = {}
        for d in sorted(acc):
            v = acc[d]
            if v == 0:
                continue
            if not _trivial(v):
                t = name(f"d{s}_{suffix(d)}")
                new.append((t, v))
                v = t
            g[d] = v
        if g:
            grad[s] = g
    outs = []
    for i, e in enumerate(outputs):
        acc = combine(se.sympify(e), f"out{i}")
        outs.append([acc.get(d, ZERO) for d in range(n_dirs)])
    return new, outs


def adjoints(assignments, outputs, wrt, taken) -> tuple:
    """Reverse accumulation over ``assignments`` for ``outputs`` with respect to the symbols
    ``wrt``: (the new assignments, in order; the Jacobian, one row of ``len(wrt)`` expressions per
    output).  The partials ∂e/∂a of every active assignment s = e are taken (and named) once;
    then, per output y_i, the adjoints ȳ_s = ∂y_i/∂s are accumulated from the last assignment
    back to the inputs, ā += (∂e/∂a) s̄ — one backward sweep per output instead of one forward
    sweep per input variable."""
    name = _Namer(taken)
    trig = _trig_names(assignments)
    active = set(wrt)
    partials: dict = {}
    new: list = []
    for s, e in assignments:
        ps = []
        for a in sorted(e.free_symbols & active, key=str):
            pa = partial(e, a, trig)
            if pa == 0:
                continue
            if not _trivial(pa):
                t = name(f"{s}_d{a}")
                new.append((t, pa))
                pa = t
            ps.append((a, pa))
        if ps:
            active.add(s)
            partials[s] = ps
    rows = []
    for i, y in enumerate(outputs):
        y = se.sympify(y)
        adj: dict = {}
        for a in sorted(y.free_symbols & active, key=str):
            pa = partial(y, a, trig)
            if pa != 0:
                adj[a] = pa
        for s, _ in reversed(assignments):
            v = adj.get(s)
            if v is None or s not in partials:
                continue
            if v == 0:
                continue
            if not _trivial(v):
                t = name(f"b{i + 1}_{s}")
                new.append((t, v))
                v = t
            for a, pa in partials[s]:
                x = pa * v
                adj[a] = x if a not in adj else adj[a] + x
        rows.append([adj.get(x, ZERO) for x in wrt])
    return new, rows


def differentiate(prog: Program, wrt, *, name: str, doc: str, parts=None,
                  directional: dict | None = None, mode: str = "auto") -> Program:
    """The program of the derivatives of ``prog``'s outputs.

    ``wrt``: input names among ``prog.inputs`` (``("q", "dq")``): the outputs are, for each
    name in order, the matrix ∂y/∂x (row i = output i, column k = x_k), row-major, one part
    each (``parts``: their names; default ``dy_dq``, …).  ``directional``: instead of ``wrt``,
    {input name: tangent symbols} — one direction (e.g. {"q": q̇} for d/dt at q̈ = 0); the
    output is then the vector ẏ.  The original assignments stay (the derivatives read them);
    the new ones are CSE'd and appended; inputs are ``prog.inputs`` plus those the tangents read.
    ``mode``: ``"forward"`` (:func:`tangents`), ``"reverse"`` (:func:`adjoints`) or ``"auto"``,
    the program of the two with the smaller :func:`~anadyn.symbolic.program.weight` (forward
    on a tie); a directional derivative is always forward.
    """
    if directional is None and mode == "auto":
        from anadyn.symbolic.program import weight

        options = [differentiate(prog, wrt, name=name, doc=doc, parts=parts, mode=m)
                   for m in ("forward", "reverse")]
        return min(options, key=weight)              # the first of the cheapest
    index = {(a, i): s for s, a, i in prog.reads}
    by_arg: dict = {}
    for s, a, i in prog.reads:
        by_arg.setdefault(a, {})[i] = s
    seeds: dict = {}
    if directional is None:
        n_out = len(prog.outputs)
        blocks = []
        off = 0
        for a in wrt:
            n = prog.n_joints
            for k in range(n):
                s = index.get((a, k))
                if s is not None:
                    seeds[s] = {off + k: ONE}
            blocks.append((a, off, n))
            off += n
        n_dirs = off
        names = {off_ + k: f"{a}{k + 1}" for a, off_, n in blocks for k in range(n)}
        suffix = names.get
    else:
        n_dirs = 1
        for a, tang in directional.items():
            for k, s in by_arg.get(a, {}).items():
                if tang[k] != 0:
                    seeds[s] = {0: tang[k]}
        suffix = lambda d: "dt"  # noqa: E731
    taken = {str(s) for s, _ in prog.assignments} | {str(s) for s, _, _ in prog.reads}
    if directional is None and mode == "reverse":
        order = sorted(seeds, key=lambda x: next(iter(seeds[x])))
        new, rows = adjoints(prog.assignments, prog.outputs, order, taken)
        col = {next(iter(seeds[x])): c for c, x in enumerate(order)}
        outs = [[row[col[d]] if d in col else ZERO for d in range(n_dirs)] for row in rows]
    else:
        new, outs = tangents(prog.assignments, prog.outputs, seeds, n_dirs, taken, suffix)
    if directional is None:
        flat, shape_parts = [], []
        for a, off, n in blocks:
            flat += [outs[i][off + k] for i in range(n_out) for k in range(n)]
            shape_parts.append((a, (n_out, n)))
        part_names = parts or tuple(f"d{prog.name}_d{a}" for a, _ in shape_parts)
        parts_t = tuple((pn, sh) for pn, (_, sh) in zip(part_names, shape_parts))
        shape = (len(flat),)
    else:
        flat = [o[0] for o in outs]
        parts_t = ()
        shape = prog.shape
    taken |= {str(s) for s, _ in new}
    temps, reduced = eliminate_common([e for _, e in new] + flat, taken)
    rhs, flat = reduced[:len(new)], reduced[len(new):]
    tail = _order(temps, list(zip([s for s, _ in new], rhs)), flat)
    assignments = _live(list(prog.assignments) + tail, flat)
    extra_inputs = {a: tang for a, tang in (directional or {}).items()}
    return _assemble(prog, name, doc, assignments, flat, shape, parts_t, extra_inputs)


def _assemble(prog, name, doc, assignments, outputs, shape, parts, extra_inputs) -> Program:
    """A program over ``prog``'s arguments: the reads that the assignments and outputs use."""
    used: set = set()
    for _, e in assignments:
        used |= e.free_symbols
    for e in outputs:
        used |= e.free_symbols
    reads, have = [], set()
    for r in prog.reads:
        if r[0] in used and r[0] not in have:
            reads.append(r)
            have.add(r[0])
    inputs = list(prog.inputs)
    for a, tang in extra_inputs.items():
        for k, s in enumerate(tang):
            if s in used and s not in have:
                reads.append((s, a, k))
                have.add(s)
    for a in ("q", "dq", "ddq", "Q"):
        if any(r[1] == a for r in reads) and a not in inputs:
            inputs.append(a)
    order = {a: i for i, a in enumerate(("q", "dq", "ddq", "Q", "p"))}
    reads.sort(key=lambda r: (order.get(r[1], 9), r[2]))
    inputs.sort(key=lambda a: order[a])
    return Program(name, tuple(inputs), tuple(reads), tuple(assignments), tuple(outputs),
                   tuple(shape), doc, parts=tuple(parts), n_joints=prog.n_joints)
