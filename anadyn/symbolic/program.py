"""Straight-line programs: what every backend prints.

:func:`build` turns a :class:`~anadyn.dynamics.functions.Function` over a derivation's named
definitions into a :class:`Program` — an ordered list of assignments ``name = expr`` followed by
the outputs — in three steps:

1. take only the definitions the outputs need (dependency closure, in order);
2. eliminate the common subexpressions left between them (SymEngine's CSE over all right-hand
   sides at once; its temporaries ``x0, x1, …`` are renamed ``t0, t1, …`` only where a name
   clashes with a symbol already in use);
3. count the operations of the result (:mod:`anadyn.symbolic.ops`), which is what the header of
   a generated file reports and ``anadyn ops`` prints.

A backend only prints: the program is the same for C and NumPy, so are the counts.
"""
from __future__ import annotations

import weakref
from dataclasses import dataclass

import symengine as se

from anadyn.symbolic.ops import Ops, count_ops


@dataclass(frozen=True)
class Program:
    """A straight-line program: the arguments it reads (``reads``: joint variables and parameters
    p[]), its assignments in evaluation order (definitions and CSE temporaries), its flat
    outputs (row-major) with their shape, and the one-line ``doc`` of its function."""

    name: str
    inputs: tuple                  # argument names among "q", "dq", "ddq", "Q"
    reads: tuple                   # (symbol, argument, index) read from the arguments
    assignments: tuple             # ((symbol, expr), …) in evaluation order
    outputs: tuple                 # flat output expressions (row-major)
    shape: tuple
    doc: str
    #: the output arrays of a function with several (``(("dtau_dq", (N, N)), …)``, the flat
    #: outputs in that order); empty for one output of shape ``shape``
    parts: tuple = ()
    n_joints: int = 0              # N: the length of each of q, dq, ddq, Q

    @property
    def out_parts(self) -> tuple:
        """((name, shape, first flat index), …) of the output arrays; one ``("out", shape, 0)``
        for a single output."""
        if not self.parts:
            return (("out", self.shape, 0),)
        out, k = [], 0
        for name, shape in self.parts:
            out.append((name, shape, k))
            size = 1
            for d in shape:
                size *= d
            k += size
        return tuple(out)

    @property
    def ops(self) -> Ops:
        """The operation count of every assignment and output (:func:`count_ops`)."""
        total = Ops()
        for _, e in self.assignments:
            total += count_ops(e)
        for e in self.outputs:
            total += count_ops(e)
        return total


def build(dyn, f, *, cse: bool = True, extra_inputs: dict | None = None,
          params=None, factor: bool = False) -> Program:
    """The straight-line program of function ``f`` (see the module docstring).

    ``params`` is the order of the parameter vector p[] (default: ``dyn.params``); ``factor``:
    terms of a sum with the same numeric factor taken together first (:func:`_factor`).
    """
    params = dyn.params if params is None else params
    inputs = {"q": dyn.q, "dq": dyn.dq, "ddq": dyn.ddq,
              "Q": tuple(se.Symbol(f"fd_Q{j + 1}") for j in range(dyn.N))}
    inputs.update(extra_inputs or {})
    fold = (lambda e: _factor(_fold(e))) if factor else _fold  # noqa: E731
    extra = [(s, fold(e)) for s, e in f.extra]
    defs = f.defs if getattr(f, "defs", None) is not None else dyn.defs
    closure = defs.closure(list(f.outputs) + [e for _, e in extra])
    names = [d.symbol for d in closure] + [s for s, _ in extra]
    rhs = _folded_rhs(defs, closure, fold, factor) + [e for _, e in extra]
    outs = [fold(se.sympify(e)) for e in f.outputs]
    if cse and (rhs or outs):
        taken = {str(s) for s in names} | {str(s) for s in params}
        temps, reduced = eliminate_common(rhs + outs, taken)
        rhs, outs = reduced[:len(rhs)], reduced[len(rhs):]
        assignments = _order(temps, list(zip(names, rhs)), outs)
    else:
        assignments = list(zip(names, rhs))
    assignments = _live(assignments, outs)
    used = set()
    for _, e in assignments:
        used |= e.free_symbols
    for e in outs:
        used |= e.free_symbols
    return _program(dyn, f, inputs, params, assignments, outs, used)


def _folded_rhs(defs, closure, fold, factor) -> list:
    """The folded right-hand sides of the definitions ``closure``, each folded once per set of
    definitions and kind of folding (:data:`_FOLDED`)."""
    folded = _FOLDED.setdefault(defs, {}).setdefault(bool(factor), {})
    return [folded[d.symbol] if d.symbol in folded else folded.setdefault(d.symbol, fold(d.expr))
            for d in closure]


def _program(dyn, f, inputs, params, assignments, outs, used) -> Program:
    """The Program of ``f`` with these assignments and outputs, reading the arguments among
    ``inputs`` and ``params`` that are in ``used`` (the symbols they read)."""
    reads = tuple((s, a, i) for a in f.inputs for i, s in enumerate(inputs[a]) if s in used)
    reads += tuple((s, "p", i) for i, s in enumerate(params) if s in used)
    return Program(f.name, tuple(f.inputs), reads, tuple(assignments), tuple(outs),
                   tuple(f.shape), f.doc, parts=tuple(getattr(f, "parts", ())), n_joints=dyn.N)


def build_together(dyn, fs, *, params=None) -> tuple:
    """The programs of the functions ``fs`` (no extra definitions, no factoring) from one
    closure and one CSE over all their right-hand sides and outputs (:func:`eliminate_common`;
    for a list longer than CSE_BLOCK in pieces, the outputs one row of each function per piece),
    each program then keeping only the assignments its own outputs need.  Functions over mostly
    the same definitions (the coefficients c_jkl read by h₃, the gyroscopic forces and the
    Christoffel matrix) share the elimination of those definitions' common subexpressions
    instead of repeating it per function; the programs compute what :func:`build` would, with
    temporaries chosen over the union (so their operation counts may differ slightly)."""
    params = dyn.params if params is None else params
    inputs = {"q": dyn.q, "dq": dyn.dq, "ddq": dyn.ddq}
    for f in fs:
        if f.extra or getattr(f, "defs", None) is not None or set(f.inputs) - set(inputs):
            raise ValueError(f"{f.name}: build_together takes plain functions of q, dq, ddq")
    outputs = [se.sympify(e) for f in fs for e in f.outputs]
    closure = dyn.defs.closure(outputs)
    names = [d.symbol for d in closure]
    rhs = _folded_rhs(dyn.defs, closure, _fold, False)
    outs = [_fold(e) for e in outputs]
    taken = {str(x) for x in names} | {str(x) for x in params}
    # the outputs eliminated in pieces of (at most) one row each where the list is long
    tail = [n for f in fs for n in _rows(len(f.outputs), f.shape[-1] if f.shape else 1)]
    temps, reduced = eliminate_common(rhs + outs, taken, tail)
    rhs, outs = reduced[:len(rhs)], reduced[len(rhs):]
    assignments = _order(temps, list(zip(names, rhs)), outs)
    reads_of = [e.free_symbols for _, e in assignments]     # once, for every program's pass
    programs, k = [], 0
    for f in fs:
        mine = outs[k:k + len(f.outputs)]
        k += len(f.outputs)
        used: set = set()
        for e in mine:
            used |= e.free_symbols
        keep = []
        for i in range(len(assignments) - 1, -1, -1):    # _live, with the reads known
            if assignments[i][0] in used:
                keep.append(assignments[i])
                used |= reads_of[i]
        programs.append(_program(dyn, f, inputs, params, keep[::-1], mine, used))
    return tuple(programs)


def eliminate_common(exprs, taken, tail=()) -> tuple[list, list]:
    """SymEngine's CSE over ``exprs``: (temporaries ((symbol, expr), …), reduced expressions).
    SymEngine names its temporaries x0, x1, …; they are renamed t0, t1, … only where a name
    clashes with one in ``taken`` or with a symbol of ``exprs`` (the derivative of a program
    whose own temporaries are x0, x1, …: each expression is handed only the renamings of the
    symbols it has, :func:`_renamed`).  A list longer than CSE_BLOCK is eliminated in pieces
    (:func:`_eliminate_by_blocks`; ``tail``: the lengths of the last pieces, there)."""
    if not exprs:
        return [], []
    if len(exprs) > CSE_BLOCK:
        return _eliminate_by_blocks(list(exprs), taken, tail)
    repl, reduced = se.cse(list(exprs))
    syms: set = set()
    for e in exprs:
        syms |= e.free_symbols
    taken = set(taken) | {str(x) for x in syms}
    clash = [sym for sym, _ in repl if str(sym) in taken]
    if clash:
        ren, k = {}, 0
        for sym in clash:
            while f"t{k}" in taken:
                k += 1
            ren[sym] = se.Symbol(f"t{k}")
            k += 1
        repl = [(ren.get(s, s), _renamed(e, ren)) for s, e in repl]
        reduced = [_renamed(e, ren) for e in reduced]
    return list(repl), list(reduced)


def _renamed(e, ren: dict):
    """``e.xreplace(ren)`` for ``ren`` a dict of symbols, passed only the symbols ``e`` has (the
    same expression: a key that is a symbol matches only a symbol of ``e``; xreplace converts
    its whole dict at every call, so the full one made renaming the reduced expressions of a
    large CSE quadratic).  It is called even where ``e`` has none of them: xreplace rebuilds
    every sum, which sets the order of its terms, and that order is printed."""
    return e.xreplace({x: ren[x] for x in e.free_symbols if x in ren})


# SymEngine's CSE (its pass over the arguments of every sum and product) takes time growing
# faster than the number of expressions, most of all over long sums: a list longer than
# CSE_BLOCK (only the programs of form 3 of a large model: 15 000 expressions at 20 bodies, over
# 45 000 at 30; no built-in robot's program comes near) is eliminated in pieces — consecutive
# blocks of CSE_BLOCK // 2 definitions, then each of the ``tail`` pieces (the outputs: h₃, the
# gyroscopic forces, each row of C, N sums each) on its own — and what the pieces share is found
# afterwards (:func:`_eliminate_by_blocks`).  At 20 bodies that gave programs of form 3 cheaper
# by 1–2 % than blocks of CSE_BLOCK with the outputs among them did, in about half the time
# (blocks of 1000 definitions: 0.4 % dearer, hardly faster; the outputs together: dearer and
# slower).  Without ``tail`` the blocks are of CSE_BLOCK, as before, what they share found too.
CSE_BLOCK = 4000


def _eliminate_by_blocks(exprs: list, taken, tail=()) -> tuple[list, list]:
    """:func:`eliminate_common` over pieces of ``exprs`` — blocks of CSE_BLOCK // 2 up to the
    last ``sum(tail)``, then pieces of the lengths ``tail`` (without ``tail``: blocks of
    CSE_BLOCK, the pieces of before) — each by SymEngine's CSE, and then
    over the pieces: a temporary equal to one of an earlier piece is that one
    (:func:`_renamed_piece`), and every subtree still repeated in the temporaries and reduced
    expressions of all the pieces becomes a temporary too (:func:`_shared_subtrees`).  The
    temporaries are named x0, x1, … in order, skipping names in ``taken`` or among the
    symbols."""
    syms: set = set()
    for e in exprs:
        syms |= e.free_symbols
    used = set(taken) | {str(x) for x in syms}
    names = _fresh_names(used)
    head = len(exprs) - sum(tail)
    step = max(1, CSE_BLOCK // 2) if tail else CSE_BLOCK
    bounds = list(range(0, head, step)) + [head]
    for n in tail:
        bounds.append(bounds[-1] + n)
    temps: list = []
    reduced: list = []
    known: dict = {}                  # expression of a temporary → its symbol
    for i, j in zip(bounds, bounds[1:]):
        if i < j:
            _renamed_piece(se.cse(exprs[i:j]), names, known, temps, reduced)
    return _shared_subtrees(temps, reduced, known, names)


def _fresh_names(used: set):
    """A function returning x0, x1, … in turn, skipping (and then adding to) ``used``."""
    k = [0]

    def fresh():
        while f"x{k[0]}" in used:
            k[0] += 1
        name = f"x{k[0]}"
        used.add(name)
        k[0] += 1
        return se.Symbol(name)
    return fresh


def _renamed_piece(piece, fresh, known: dict, temps: list, reduced: list) -> None:
    """Append the temporaries and reduced expressions of one piece's CSE (``piece``: SymEngine's
    (replacements, reduced)) to ``temps`` and ``reduced``, its temporaries renamed: one equal (once
    renamed) to a temporary already in ``known`` ({expression: symbol}) is that symbol, any
    other gets the next name of ``fresh`` and goes into ``known``."""
    repl, red = piece
    local: dict = {}

    def renamed(e):
        mine = {x: local[x] for x in e.free_symbols if x in local}
        return e.xreplace(mine) if mine else e

    for sym, e in repl:
        e = renamed(e)
        s = known.get(e)
        if s is None:
            s = known[e] = fresh()
            temps.append((s, e))
        local[sym] = s
    reduced.extend(renamed(e) for e in red)


def _shared_subtrees(temps: list, reduced: list, known: dict, fresh) -> tuple[list, list]:
    """(temporaries, reduced expressions) with every subtree that occurs more than once among
    the expressions of ``temps`` and ``reduced`` (counted as a tree: the subtrees of a
    repeated one are not counted again) assigned to a new temporary (named by ``fresh``), and
    every subtree equal to the expression of a temporary of ``known`` replaced by that
    temporary (outside its own assignment)."""
    seen: set = set()
    repeated: set = set()
    stack = [a for _, e in temps if not e.is_Atom for a in e.args] + list(reduced)
    while stack:                      # the subtrees met twice (a set: the order is no matter)
        e = stack.pop()
        if e.is_Atom or e in known:
            continue
        if e in seen:
            repeated.add(e)
            continue
        seen.add(e)
        stack.extend(e.args)
    new: list = []
    done: dict = {}

    def top(e):                       # e with its arguments rebuilt (a temporary's own too)
        if e.is_Atom:
            return e
        args = e.args
        parts = [rebuilt(a) for a in args]
        if all(p is a for p, a in zip(parts, args)):
            return e
        return type(e)(*parts) if (e.is_Add or e.is_Mul or e.is_Pow) else e.func(*parts)

    def rebuilt(e):
        if e.is_Atom:
            return e
        s = known.get(e)
        if s is not None:
            return s
        r = done.get(e)
        if r is not None:
            return r
        y = top(e)
        if e in repeated:
            s = fresh()
            new.append((s, y))
            y = s
        done[e] = y
        return y

    temps = [(s, top(e)) for s, e in temps]
    reduced = [rebuilt(e) for e in reduced]
    top = rebuilt = None            # the closures refer to each other: a cycle otherwise
    return temps + new, reduced


def _rows(n: int, width: int) -> list:
    """The lengths of the rows of ``n`` flat outputs ``width`` wide (the last one shorter)."""
    width = max(1, width)
    return [min(width, n - k) for k in range(0, n, width)]


def _live(assignments, outs):
    """Drop assignments no output needs (CSE can leave a definition without readers)."""
    need = set()
    for e in outs:
        need |= e.free_symbols
    keep = []
    for s, e in reversed(assignments):
        if s in need:
            keep.append((s, e))
            need |= e.free_symbols
    return keep[::-1]


# the folded right-hand side of each definition, per set of definitions (the programs of one
# derivation share most of their definitions) and per kind of folding (factored or not)
_FOLDED: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _fold(e):
    """Every subexpression without symbols (1/(2π), √2/2, …) as one floating-point number."""
    return _folded(se.sympify(e))[0]


def _folded(e):
    """(``e`` folded as :func:`_fold` says, whether ``e`` has a symbol), in one pass bottom-up.
    Every sum and product is rebuilt (that sets the order of its arguments, which the printers
    follow)."""
    if e.is_Atom:
        if e.is_Symbol:
            return e, True
        return (se.RealDouble(float(e)) if (e == _PI or e == _E) else e), False
    new, has = [], False
    for a in e.args:              # an atom answered here, as the call for it would
        if a.is_Atom:
            if a.is_Symbol:
                new.append(a)
                has = True
            else:
                new.append(se.RealDouble(float(a)) if (a == _PI or a == _E) else a)
        else:
            x, h = _folded(a)
            new.append(x)
            has = has or h
    if not has:
        return se.RealDouble(float(e)), False
    return (type(e)(*new) if (e.is_Add or e.is_Mul or e.is_Pow) else e.func(*new)), True


_PI, _E = se.pi, se.E


def _factor(e):
    """Terms of a sum with the same numeric factor up to sign taken together,
    c·a + c·b − c·d → c·(a + b − d): one multiplication for the group (the regrouped
    parameters and the offsets make such numbers common)."""
    if e.is_Atom:
        return e
    args = [_factor(a) for a in e.args]
    if not e.is_Add:
        return type(e)(*args) if (e.is_Mul or e.is_Pow) else e.func(*args)
    groups: dict = {}
    order = []
    for a in args:
        c, rest = _split(a)
        key = abs(float(c)) if c is not None else None
        if key is None or key == 1.0:
            order.append(("one", a))
            continue
        if key not in groups:
            groups[key] = []
            order.append(("group", key))
        groups[key].append((c, rest))
    out = []
    for kind, x in order:
        if kind == "one":
            out.append(x)
            continue
        terms = groups[x]
        if len(terms) == 1:
            c, rest = terms[0]
            out.append(se.Mul(c, rest))
            continue
        c0 = terms[0][0]
        inner = [rest if float(c) == float(c0) else se.Mul(se.Integer(-1), rest)
                 for c, rest in terms]
        out.append(se.Mul(c0, se.Add(*inner)))
    return se.Add(*out) if len(out) > 1 else out[0]


def _split(a):
    """(numeric factor, the rest) of a product with a number other than ±1 first; (None, a)
    otherwise."""
    if a.is_Mul and a.args[0].is_Number and a.args[0] != 1 and a.args[0] != -1:
        rest = a.args[1:]
        return a.args[0], (rest[0] if len(rest) == 1 else se.Mul(*rest))
    return None, a


def _order(temps, defs, outs):
    """Interleave CSE temporaries with the definitions so that each is assigned before use."""
    pending = {s: e for s, e in temps}
    done: set = set()
    out = []

    def need(e):
        # the temporaries e reads and that are not assigned yet, by name (only those are sorted)
        for s in sorted([s for s in e.free_symbols if s in pending and s not in done], key=str):
            if s not in done:
                t = pending[s]
                need(t)
                done.add(s)
                out.append((s, t))

    for s, e in defs:
        need(e)
        out.append((s, e))
    for e in outs:
        need(e)
    need = None         # the closure refers to itself: a cycle for the collector otherwise
    return out


def weight(prog: Program) -> int:
    """The cost used to choose between programs: operations, calls and divisions weighted."""
    o = prog.ops
    return o.mul + o.add + 4 * o.div + 10 * (o.trig + o.call)


def ops_table(programs) -> dict:
    """{function name: {"mul": …, "add": …, "div": …, "trig": …, "call": …}}."""
    return {p.name: p.ops.as_dict() for p in programs}
