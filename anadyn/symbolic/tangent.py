"""Derivatives of straight-line programs by forward, reverse or cross-country accumulation (the
chain rule, assignment by assignment), keeping every shared subexpression shared.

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
often cheaper.  :func:`eliminated` accumulates the Jacobian by vertex elimination on the graph
of the partials in a greedy order (Markowitz's criterion with the fill-in), of which forward
and reverse are two particular orders; :func:`differentiate` keeps the cheapest of them all,
and on request (``search``) compares the best of a seeded random search over perturbed greedy
orders (:func:`searched`).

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

    def copy(self) -> "_Namer":
        """A namer that avoids the same names and takes its new ones apart from this one."""
        return _Namer(self.taken)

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


def _neg(t):
    """−t of a term of a sum, written as SymEngine writes the terms of sums (−1 · t, not −(t))."""
    return se.Mul(se.Integer(-1), t)


def _arith(e) -> int:
    """The arithmetic operations of ``e`` (divisions weighted as in ``weight``)."""
    from anadyn.symbolic.ops import count_ops

    o = count_ops(e)
    return o.mul + o.add + 4 * o.div


class _Sums:
    """The named sums s = a₁ + … + a_m of a program, indexed by their terms, so that a new sum
    P can be written ±s + (P ∓ s) where that costs fewer operations (:meth:`written`)."""

    def __init__(self, assignments=()):
        self.by_term: dict = {}
        self.rhs: dict = {}
        self.negated: dict = {}         # {t: _neg(t)}, shared by the copies
        for s, e in assignments:
            self.add(s, e)

    def copy(self) -> "_Sums":
        """An independent copy (for one of several eliminations of one graph)."""
        out = _Sums()
        out.by_term = {t: list(ss) for t, ss in self.by_term.items()}
        out.rhs = dict(self.rhs)
        out.negated = self.negated
        return out

    def add(self, s, e) -> None:
        """Index the assignment s = e (if e is a sum)."""
        if e.is_Add:
            self.rhs[s] = e
            by_term, negated = self.by_term, self.negated
            for t in e.args:
                by_term.setdefault(t, []).append((s, 1))
                m = negated.get(t)
                if m is None:
                    m = negated[t] = _neg(t)
                by_term.setdefault(m, []).append((s, -1))

    def written(self, p):
        """``p`` as σ s + (p − σ s), σ = ±1 and s the named sum that shares the most terms with
        ``p`` (more than half of its own; the first by name of equals), repeatedly while that
        costs fewer operations; ``p`` itself where it does not."""
        best = None
        done = p
        while done.is_Add:
            count: dict = {}
            for t in done.args:
                for key in self.by_term.get(t, ()):
                    count[key] = count.get(key, 0) + 1
            if not count:
                break
            (s, sign), n = min(count.items(), key=lambda kv: (-kv[1], str(kv[0][0]), -kv[0][1]))
            if 2 * n <= len(self.rhs[s].args):
                break
            rest = se.Add(*done.args, *[_neg(t) if sign == 1 else t for t in self.rhs[s].args])
            cand = rest + (s if sign == 1 else -s)
            best = _arith(p) if best is None else best
            if _arith(cand) >= best:
                break
            best, done = _arith(cand), cand
        return done


#: the vertex eliminations of :func:`eliminated`: {name: λ, the weight of the fill-in}
ELIMINATIONS = {"markowitz": 0, "markowitz-fill": 1, "markowitz-fill2": 2, "markowitz-fill4": 4}


def _label(c, base: str, sums, name, new):
    """The edge label ``c`` as it is used: itself if trivial, else ± a named sum + the rest where
    that is cheaper (:meth:`_Sums.written`), named ``base`` (appended to ``new``, known to
    ``sums``) unless what is left is trivial."""
    if _trivial(c):
        return c
    c = sums.written(c)
    if not _trivial(c):
        t = name(base)
        new.append((t, c))
        sums.add(t, c)
        c = t
    return c


def eliminated(assignments, outputs, wrt, taken, order="markowitz-fill"):
    """Cross-country accumulation of the Jacobian of ``outputs`` with respect to the symbols
    ``wrt`` by vertex elimination on the linearised computational graph (Griewank & Walther,
    *Evaluating Derivatives*, ch. 10; Naumann, *Optimal Jacobian accumulation*): (the new
    assignments, in order; the Jacobian, one row of ``len(wrt)`` expressions per output).

    The vertices are the inputs ``wrt``, the active assignments s = e and the outputs; the edge
    a → s carries the local partial c_{a,s} = ∂e/∂a (named once unless it is an atom or a
    number times one).  The sine and cosine of an input x are no vertices: an assignment that
    reads them has the one edge x → s of ∂e/∂s_x · c_x − ∂e/∂c_x · s_x (+ ∂e/∂x), and that
    partial, like every sum that gets named, is written ±(a named sum) + the rest where that
    is cheaper (:class:`_Sums`: the derivative of a vector rotated by x is the rotated vector
    turned by 90°).  Eliminating an intermediate vertex v replaces each path u → v → w by

        c_{u,w} ← c_{u,w} + c_{u,v} · c_{v,w}      (every predecessor u, successor w of v),

    a label that serves as a factor named first unless trivial; when no intermediate vertex is
    left, c_{x_k, y_i} = ∂y_i/∂x_k (eliminating in program order would be forward
    accumulation, in reverse order reverse accumulation).  ``order``: a name of
    :data:`ELIMINATIONS`, optionally with
    ``-reverse``: always the vertex v of the least

        m + λ (m − e − |pred(v)| − |succ(v)|),     m = |pred(v)|·|succ(v)|,

    m the products its elimination costs (Markowitz's criterion), e the edges pred(v) → succ(v)
    already there, so that the bracket counts the edges it adds net (the fill-in), the
    earliest in program order of equals (with ``-reverse``: the latest); a tuple of such
    names: the list of the results of each, the graph built once.  Each elimination costs
    O(|pred|·|succ|) and the criteria of its neighbours O(|pred| + |succ|) set intersections
    each, with a heap whose entries are checked (and pushed again) when popped.
    """
    base, inner, outs = _graph(assignments, outputs, wrt, taken)
    if isinstance(order, str):
        return _eliminate(base, inner, outs, len(wrt), order)
    done: dict = {}                 # orders that eliminate in one sequence give one result
    return [_eliminate(base, inner, outs, len(wrt), o, done=done) for o in order]


def _graph(assignments, outputs, wrt, taken) -> tuple:
    """The linearised computational graph of :func:`eliminated`: ((pred, succ, new assignments,
    namer, sums), the intermediate vertices in program order, the output vertices)."""
    name = _Namer(taken)
    trig = _trig_names(assignments)
    new: list = []
    index = {x: k for k, x in enumerate(wrt)}       # vertices 0 … n−1: the inputs
    pred: list = [{} for _ in wrt]                  # pred[v] = {u: c_{u,v}}
    succ: list = [{} for _ in wrt]                  # succ[u] = {v: c_{u,v}}
    alias = {}                                      # {s_x: (x, c_x), c_x: (x, −s_x)}
    for e, s in trig.items():
        x = e.args[0]
        if x in index:
            other = trig.get((se.cos if type(e).__name__ == "sin" else se.sin)(x))
            if other is not None:
                alias[s] = (x, other if type(e).__name__ == "sin" else -other)
    sums = _Sums(assignments)

    def vertex(e, base):
        v = len(pred)
        pred.append({})
        succ.append({})
        signs = None
        labels: dict = {}
        for a in sorted(e.free_symbols, key=str):
            x, d = alias.get(a, (a, None))
            u = index.get(x)
            if u is None:
                continue
            if signs is None:
                signs = _signs(e) if "sign" in str(e) else set()
            c = partial(e, a, trig, signs)
            if c == 0:
                continue
            c = c if d is None else c * d
            labels[u] = c if u not in labels else labels[u] + c
        for u, c in labels.items():
            if c == 0:
                continue
            c = _label(c, f"{base}_d{wrt[u] if u < len(wrt) else u}", sums, name, new)
            pred[v][u] = succ[u][v] = c
        return v

    inner = []
    for s, e in assignments:
        if s in alias:
            continue
        v = vertex(e, str(s))
        if pred[v]:
            index[s] = v
            inner.append(v)
    outs = [vertex(se.sympify(e), f"out{i}") for i, e in enumerate(outputs)]
    return (pred, succ, new, name, sums), inner, outs


def _eliminate(base, inner, outs, n, order, perturbed=None, done=None) -> tuple:
    """The vertex elimination of :func:`eliminated` in ``order`` on a copy of the graph
    ``base`` = (pred, succ, new assignments, namer, sums): (new assignments, Jacobian rows).
    ``perturbed`` = (λ, scale, tie) instead of ``order``: the criterion of vertex v times
    ``scale[v]``, equals taken by ``tie[v]`` (:func:`searched`).  ``done``: {sequence of
    eliminated vertices: its result} of the eliminations of ``base`` run before — the result is
    a function of the sequence alone (:func:`_sequence`), so a sequence met again is not
    eliminated again."""
    seq = _sequence(base, inner, order, perturbed)
    if done is not None:
        got = done.get(seq)
        if got is None:
            got = done[seq] = _eliminated_in(base, outs, n, seq)
        return got
    return _eliminated_in(base, outs, n, seq)


def _sequence(base, inner, order, perturbed=None) -> tuple:
    """The intermediate vertices of ``base`` in the order :func:`_eliminate` eliminates them
    (arguments there): always the vertex of the least criterion (module docstring of
    :func:`eliminated`), from a heap whose entries are checked (and pushed again) when popped.
    The criterion reads the edges only, never their labels, and eliminating v adds the edges
    pred(v) → succ(v) and removes v's, whatever the labels: the sequence is found on the edges
    alone (sets), and the symbolic elimination (:func:`_eliminated_in`) follows it.  A heap's
    entries (criterion, rank, v) are distinct but for copies of one entry, so what is popped
    does not depend on the order of the pushes."""
    import heapq

    if perturbed is None:
        kind, rev, _ = order.partition("-reverse")
        lam = ELIMINATIONS[kind]
    else:
        lam, scale, ties = perturbed
        rev = ""
    pred = [d if d is None else set(d) for d in base[0]]
    succ = [d if d is None else set(d) for d in base[1]]

    def markowitz(v):
        P, S = pred[v], succ[v]
        m = len(P) * len(S)
        if not lam:
            return m
        have = 0
        for u in P:
            have += len(succ[u] & S)
        return m + lam * (m - have - len(P) - len(S))

    if perturbed is None:
        degree = markowitz
        sign = -1 if rev else 1
        tie = {v: sign * v for v in inner}
    else:
        def degree(v):
            return markowitz(v) * scale[v]
        tie = ties
    heap = [(degree(v), tie[v], v) for v in inner]
    heapq.heapify(heap)
    live = set(inner)
    seq = []
    while heap:
        deg, rank, v = heapq.heappop(heap)
        if v not in live:
            continue
        now = degree(v)
        if now != deg:                  # its neighbourhood changed since it was pushed
            heapq.heappush(heap, (now, rank, v))
            continue
        P, S = pred[v], succ[v]
        near = [u for u in P if u in live] + [w for w in S if w in live]
        for u in P:
            su = succ[u]
            su |= S
            su.discard(v)
        for w in S:
            pw = pred[w]
            pw |= P
            pw.discard(v)
        pred[v] = succ[v] = None
        live.discard(v)
        seq.append(v)
        for x in near:
            heapq.heappush(heap, (degree(x), tie[x], x))
    return tuple(seq)


def _eliminated_in(base, outs, n, seq) -> tuple:
    """(new assignments, Jacobian rows) of the vertex elimination of ``base`` (as in
    :func:`_eliminate`) in the sequence ``seq``: eliminating v replaces each path u → v → w by
    c_{u,w} ← c_{u,w} + c_{u,v} · c_{v,w}, each label used as a factor named first unless
    trivial."""
    pred = [d if d is None else dict(d) for d in base[0]]
    succ = [d if d is None else dict(d) for d in base[1]]
    new, name, sums = list(base[2]), base[3].copy(), base[4].copy()

    def factor(u, v):
        # the label c_{u,v} as a factor: named once unless trivial
        c = pred[v][u]
        if _trivial(c):
            return c
        c = pred[v][u] = succ[u][v] = _label(c, f"c{u}_{v}", sums, name, new)
        return c

    for v in seq:
        P, S = pred[v], succ[v]
        for u in list(P):
            a = factor(u, v)
            su = succ[u]
            for w in list(S):
                x = a * factor(v, w)
                old = su.get(w)
                su[w] = pred[w][u] = x if old is None else old + x
            del su[v]
        for w in S:
            del pred[w][v]
        pred[v] = succ[v] = None
    return new, [[pred[o].get(k, ZERO) for k in range(n)] for o in outs]


#: the perturbed eliminations of :func:`searched`: the fill-in weights λ and the spreads ε of
#: the scales 1 + ε u (u uniform in [0, 1)) that its random starts take in turn, and the share of
#: the scales drawn again in each step of its local search
SEARCH_LAMBDAS = (0, 1, 2, 3, 4)
SEARCH_SPREADS = (0.05, 0.1, 0.2, 0.3, 0.5)
SEARCH_REDRAWN = 0.1


def searched(assignments, outputs, wrt, taken, cost, tries: int, seed: int = 0) -> tuple:
    """The vertex elimination of :func:`eliminated` found by a seeded random search: (the new
    assignments, the Jacobian rows) of the cheapest by ``cost(new, rows)`` of ``tries``
    perturbed greedy eliminations (the first of equals).  Each is Markowitz's with the fill-in
    weighted λ (module docstring of :func:`eliminated`), the criterion of each vertex v scaled
    by its own 1 + ε u_v and equals taken in a random order; the first third start afresh
    (λ, ε taking the values of SEARCH_LAMBDAS, SEARCH_SPREADS in turn, u and the order drawn),
    the rest each redraw a share SEARCH_REDRAWN of the u of the cheapest so far (a local search;
    it replaces the cheapest where cheaper).  ``random.Random(seed)`` draws: the same inputs
    give the same elimination.  A try whose perturbed criterion eliminates in the sequence of
    one before (:func:`_sequence`) has that one's result and cost, not computed again."""
    import random

    base, inner, outs = _graph(assignments, outputs, wrt, taken)
    rng = random.Random(seed)
    n = len(wrt)
    best = None
    fresh = max(1, tries // 3)
    met: dict = {}                  # {sequence of eliminated vertices: (result, its cost)}
    for k in range(tries):
        if k < fresh or best is None:
            lam = SEARCH_LAMBDAS[k % len(SEARCH_LAMBDAS)]
            eps = SEARCH_SPREADS[(k // len(SEARCH_LAMBDAS)) % len(SEARCH_SPREADS)]
            u = [rng.random() for _ in inner]
            ties = {v: rng.random() for v in inner}
        else:
            _, _, lam, eps, u, ties = best
            u = [rng.random() if rng.random() < SEARCH_REDRAWN else x for x in u]
        seq = _sequence(base, inner, None,
                        (lam, {v: 1 + eps * x for v, x in zip(inner, u)}, ties))
        had = met.get(seq)
        if had is None:
            got = _eliminated_in(base, outs, n, seq)
            had = met[seq] = (got, cost(*got))
        got, c = had
        if best is None or c < best[0]:
            best = (c, got, lam, eps, u, ties)
    return best[1]


#: the accumulations of a Jacobian that :func:`differentiate` compares in mode ``"auto"``
MODES = ("forward", "reverse") + tuple(k + r for k in ELIMINATIONS for r in ("", "-reverse"))


def differentiate(prog: Program, wrt, *, name: str, doc: str, parts=None,
                  directional: dict | None = None, mode: str = "auto",
                  search: int = 0, greedy: Program | None = None, modes=MODES) -> Program:
    """The program of the derivatives of ``prog``'s outputs.

    ``wrt``: input names among ``prog.inputs`` (``("q", "dq")``): the outputs are, for each
    name in order, the matrix ∂y/∂x (row i = output i, column k = x_k), row-major, one part
    each (``parts``: their names; default ``dy_dq``, …).  ``directional``: instead of ``wrt``,
    {input name: tangent symbols} — one direction (e.g. {"q": q̇} for d/dt at q̈ = 0); the
    output is then the vector ẏ.  The original assignments stay (the derivatives read them);
    the new ones are CSE'd and appended; inputs are ``prog.inputs`` plus those the tangents read.

    ``mode``: how the Jacobian is accumulated, one of :data:`MODES` — ``"forward"``
    (:func:`tangents`), ``"reverse"`` (:func:`adjoints`) or a vertex elimination
    (:func:`eliminated`) — or ``"auto"``: every one of ``modes`` (default :data:`MODES`; a
    subset of them, taken in the order of :data:`MODES`), and the program of the one whose new
    assignments and outputs have the fewest operations before CSE (the first of equals; the
    ranking that CSE leaves, to within a few operations) CSE'd: where the one that wins among
    all of :data:`MODES` is in ``modes``, the same program as with all of them.  A directional
    derivative is always forward.  ``search`` (mode ``"auto"``): that many perturbed
    eliminations more (:func:`searched`), the cheapest of them CSE'd too, and of the two
    programs the one of the lower :func:`~anadyn.symbolic.program.weight` kept (the first of
    equals: a search never makes a program dearer).  ``greedy`` (with ``search``): the program
    this call gives without ``search`` (the same arguments otherwise), already computed — the
    one the search must beat, not accumulated again.
    """
    taken = {str(s) for s, _ in prog.assignments} | {str(s) for s, _, _ in prog.reads}
    if directional is not None:
        seeds: dict = {}
        for s, a, k in prog.reads:
            if a in directional and directional[a][k] != 0:
                seeds[s] = {0: directional[a][k]}
        new, outs = tangents(prog.assignments, prog.outputs, seeds, 1, taken, lambda d: "dt")
        return _finished(prog, name, doc, new, [o[0] for o in outs], prog.shape, (),
                         dict(directional), taken)
    index = {(a, i): s for s, a, i in prog.reads}
    N, n_out = prog.n_joints, len(prog.outputs)
    seeds = {index[(a, k)]: {b * N + k: ONE} for b, a in enumerate(wrt) for k in range(N)
             if (a, k) in index}
    suffix = {b * N + k: f"{a}{k + 1}" for b, a in enumerate(wrt) for k in range(N)}.get
    names = parts or tuple(f"d{prog.name}_d{a}" for a in wrt)
    parts_t = tuple((pn, (n_out, N)) for pn in names)

    def finished(new, outs):
        flat = [outs[i][b * N + k] for b in range(len(wrt)) for i in range(n_out)
                for k in range(N)]
        return _finished(prog, name, doc, new, flat, (len(flat),), parts_t, {}, taken)

    if mode != "auto":
        return finished(*_accumulated(prog, seeds, len(wrt) * N, suffix, taken, mode))
    memo: dict = {}
    if greedy is not None and search:
        if greedy.name != name or greedy.n_joints != N:
            raise ValueError(f"the greedy program {greedy.name!r} is not this derivative's")
        out = greedy
    else:
        wanted = _modes(modes)
        simple = tuple(m for m in wanted if m in MODES[:2])
        orders = tuple(m for m in wanted if m not in MODES[:2])
        options = [_accumulated(prog, seeds, len(wrt) * N, suffix, taken, m) for m in simple]
        if orders:
            options += _accumulated(prog, seeds, len(wrt) * N, suffix, taken, orders)
        # each distinct accumulation costed once (eliminations in one sequence give one,
        # :func:`_accumulated`); one alone is not costed
        distinct = {id(o): o for o in options}
        if len(distinct) == 1:
            out = finished(*options[0])
        else:
            cost_of = {k: _cost(*o, memo) for k, o in distinct.items()}
            costs = [cost_of[id(o)] for o in options]
            out = finished(*options[costs.index(min(costs))])
    if search:
        from anadyn.symbolic.program import weight

        order, spread = _spread_columns(seeds, len(wrt) * N)
        got = searched(prog.assignments, prog.outputs, order, taken,
                       lambda new, rows: _cost(*spread(new, rows), memo), search)
        other = finished(*spread(*got))
        if weight(other) < weight(out):
            out = other
    return out


def _modes(modes) -> tuple:
    """``modes``, names of :data:`MODES`, in the order of :data:`MODES` (so that the first of
    equals is the one it is among all of them); ValueError for none or an unknown one."""
    unknown = set(modes) - set(MODES)
    if unknown or not modes:
        raise ValueError(f"no accumulation to compare: {sorted(unknown) or 'none given'}; "
                         f"the modes are {', '.join(MODES)}")
    return tuple(m for m in MODES if m in modes)


def _accumulated(prog, seeds, n_dirs, suffix, taken, mode) -> tuple:
    """(new assignments, the outputs' derivatives: one list of ``n_dirs`` per output) of the
    Jacobian columns ``seeds`` ({input symbol: {column: 1}}) accumulated in ``mode``; for a
    tuple of vertex eliminations, the list of those pairs, one per elimination (the very same
    pair for eliminations in one sequence)."""
    if mode == "forward":
        return tangents(prog.assignments, prog.outputs, seeds, n_dirs, taken, suffix)
    order, spread = _spread_columns(seeds, n_dirs)
    if mode == "reverse":
        return spread(*adjoints(prog.assignments, prog.outputs, order, taken))
    got = eliminated(prog.assignments, prog.outputs, order, taken, mode)
    if isinstance(mode, str):
        return spread(*got)
    # eliminations in one sequence give one result (:func:`eliminated`): one pair for them
    spread_of: dict = {}
    for g in got:
        if id(g) not in spread_of:
            spread_of[id(g)] = spread(*g)
    return [spread_of[id(g)] for g in got]


def _spread_columns(seeds, n_dirs) -> tuple:
    """(the seeded inputs in the order of their columns, ``spread``): ``spread(new, rows)``
    turns Jacobian rows over those inputs into rows over all ``n_dirs`` columns."""
    order = sorted(seeds, key=lambda x: next(iter(seeds[x])))
    col = {next(iter(seeds[x])): c for c, x in enumerate(order)}

    def spread(new, rows):
        return new, [[row[col[d]] if d in col else ZERO for d in range(n_dirs)] for row in rows]

    return order, spread


def _cost(new, outs, memo: dict) -> int:
    """The operations of new assignments and outputs before CSE (to rank accumulations);
    ``memo``: {expression: its operations}, shared by the accumulations compared."""
    total = 0
    for e in [e for _, e in new] + [x for o in outs for x in o]:
        c = memo.get(e)
        if c is None:
            c = memo[e] = _arith(se.sympify(e))
        total += c
    return total


def _finished(prog, name, doc, new, flat, shape, parts_t, extra_inputs, taken) -> Program:
    """The program of ``prog``'s assignments, then ``new`` CSE'd, with outputs ``flat``."""
    taken = taken | {str(s) for s, _ in new}
    temps, reduced = eliminate_common([e for _, e in new] + flat, taken)
    rhs, flat = reduced[:len(new)], reduced[len(new):]
    tail = _order(temps, list(zip([s for s, _ in new], rhs)), flat)
    assignments = _live(list(prog.assignments) + tail, flat)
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
