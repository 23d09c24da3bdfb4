"""Trigonometric rules and regrouping of parameters.

Expressions of a derivation are polynomials in s_i = sin q_i, c_i = cos q_i (and in prismatic
coordinates and parameters).  Two tools:

* :func:`simplify` picks, among equivalent forms of a small expression, the one with the fewest
  operations: as built, expanded, reduced by s_i² + c_i² = 1 (c_i² → 1 − s_i² or s_i² → 1 − c_i²),
  each with the parameter factors of every trigonometric monomial grouped (I5z·s5² + I6z·s5²
  → (I5z + I6z)·s5²).
* :func:`normal_form` is canonical: modulo the ideal (s_i² + c_i² − 1) every polynomial has a unique
  form with each c_i of degree ≤ 1.  Two expressions are identical on every configuration iff their
  normal forms are equal — the symbolic proofs (symmetry of H, …) rest on it.
"""
from __future__ import annotations

from typing import Callable, Sequence

import symengine as se

from anadyn.symbolic.canonical import canonical
from anadyn.symbolic.ops import cost

Pair = tuple[se.Symbol, se.Symbol]   # (s_i, c_i)


def _terms(e: se.Basic):
    return e.args if e.is_Add else (e,)


def _factors(t: se.Basic):
    return t.args if t.is_Mul else (t,)


def _reduce_term(t: se.Basic, pairs: Sequence[Pair], which: int, targets=None) -> se.Basic:
    """Rewrite every c² (which=1) or s² (which=0) factor of a monomial through s² + c² = 1.
    ``targets``: :func:`_targets` of the pairs, if at hand."""
    if targets is None:
        targets = _targets(pairs, which)
    factors = _factors(t)
    for f in factors:                 # most terms have no such factor: returned as they are
        if f.is_Pow:
            base, k = f.args
            if base in targets and k.is_Integer and int(k) >= 2:
                break
    else:
        return t
    out = se.Integer(1)
    for f in factors:
        if f.is_Pow and f.args[1].is_Integer and int(f.args[1]) >= 2:
            base, k = f.args[0], int(f.args[1])
            other = targets.get(base)
            if other is not None:
                tgt = base
                out = out * tgt ** (k % 2) * (1 - other ** 2) ** (k // 2)
            else:
                out = out * f
        else:
            out = out * f
    return se.expand(out)


def _targets(pairs: Sequence[Pair], which: int) -> dict:
    """{c_i: s_i} (which=1) or {s_i: c_i} (which=0), the first pair of each target kept."""
    out: dict = {}
    for s, c in pairs:
        tgt, other = (c, s) if which == 1 else (s, c)
        if tgt not in out:
            out[tgt] = other
    return out


def has_squares(e: se.Basic, pairs: Sequence[Pair]) -> bool:
    """Whether an expanded polynomial has a factor s_i^k or c_i^k with k ≥ 2."""
    trig = {x for p in pairs for x in p}
    for t in _terms(e):
        for f in _factors(t):
            if f.is_Pow and f.args[0] in trig and f.args[1].is_Integer and int(f.args[1]) >= 2:
                return True
    return False


def reduce_squares(e: se.Basic, pairs: Sequence[Pair], which: int = 1) -> se.Basic:
    """Apply c_i² → 1 − s_i² (which=1) or s_i² → 1 − c_i² (which=0) to an expanded polynomial."""
    if not pairs or not has_squares(se.expand(e), pairs):
        return e
    targets = _targets(pairs, which)
    prev = None
    while prev != e:
        prev = e
        e = se.Add(*[_reduce_term(t, pairs, which, targets) for t in _terms(se.expand(e))])
    return e


def normal_form(e, pairs: Sequence[Pair]) -> se.Basic:
    """The canonical form modulo s_i² + c_i² = 1 (every c_i of degree ≤ 1)."""
    return reduce_squares(se.expand(se.sympify(e)), pairs, which=1)


def group(e: se.Basic, is_slow: Callable[[se.Basic], bool],
          name_coeff: Callable[[se.Basic], se.Basic] | None = None) -> se.Basic:
    """Group an expanded sum by its fast factors: Σ_m (Σ slow coefficients)·m.

    ``is_slow(symbol)`` tells which symbols belong to the coefficient (parameters).  A grouped
    coefficient is passed through ``name_coeff`` (to become a named parameter definition).
    """
    return _grouped(*_by_fast_factors(e, is_slow), name_coeff)


def _by_fast_factors(e, is_slow) -> tuple[dict, list]:
    """({fast part m: [the slow factors of each term of m], …}, the fast parts in the order
    of the terms of ``e``) — the terms of :func:`group`, before anything is added up."""
    groups: dict[se.Basic, list] = {}
    order: list[se.Basic] = []
    is_slow = _memoised(is_slow)
    known: dict = {}                  # factor → whether it is slow (factors repeat)
    for t in (e.args if e.is_Add else (e,)):
        slow, fast = [], []
        for f in (t.args if t.is_Mul else (t,)):
            r = known.get(f)
            if r is None:
                r = known[f] = _slow_factor(f, is_slow)
            (slow if r else fast).append(f)
        # the product of one factor is that factor
        key = (fast[0] if len(fast) == 1 else se.Mul(*fast)) if fast else _ONE
        g = groups.get(key)
        if g is None:
            g = groups[key] = []
            order.append(key)
        g.append(slow)
    return groups, order


def _grouped(groups: dict, order: list, name_coeff=None) -> se.Basic:
    """The sum Σ_m (Σ slow coefficients)·m of :func:`_by_fast_factors`' terms."""
    out = []
    for key in order:
        coeff = se.Add(*[(slow[0] if len(slow) == 1 else se.Mul(*slow)) if slow else _ONE
                         for slow in groups[key]])
        if coeff == _ZERO:
            continue
        if name_coeff is not None and coeff.is_Add:
            coeff = name_coeff(coeff)
        out.append(coeff * key)
    return se.Add(*out) if out else se.Integer(0)


def _regrouped(f, is_slow) -> se.Basic | None:
    """``group(f, is_slow)``, or None where no two terms of the expanded ``f`` share their fast
    part: each term is then its own group, (slow factors)·(fast factors) is the term again, and
    the grouped sum is ``f`` itself (equal, so no other candidate of :func:`simplify_core`)."""
    if not _shares_fast_part(f, is_slow):
        return None
    return _grouped(*_by_fast_factors(f, is_slow))


def _shares_fast_part(f, is_slow) -> bool:
    """Whether two terms of the expanded ``f`` have the same fast part (the product of their
    factors that are not slow, :func:`_slow_factor`) — :func:`_by_fast_factors`' question
    without building any product: the fast factors of a term, in the order of its arguments
    (a product's factors are kept sorted), stand for its fast part."""
    terms = _terms(f)
    if len(terms) < 2:
        return False
    seen: set = set()
    known: dict = {}
    for t in terms:
        if t.is_Mul:
            fast = []
            for x in t.args:
                r = known.get(x)
                if r is None:
                    r = known[x] = _slow_factor(x, is_slow)
                if not r:
                    fast.append(x)
            key = tuple(fast)
        else:
            r = known.get(t)
            if r is None:
                r = known[t] = _slow_factor(t, is_slow)
            key = () if r else (t,)
        if key in seen:
            return True
        seen.add(key)
    return False


def _slow_factor(f, is_slow) -> bool:
    """Whether the factor ``f`` is a number or has slow symbols only (a symbol and a power of a
    symbol are answered without their set of free symbols)."""
    if f.is_Number:
        return True
    if f.is_Symbol:
        return is_slow(f)
    if f.is_Pow:
        base, ex = f.args
        if base.is_Symbol and ex.is_Number:
            return is_slow(base)
    return all(is_slow(s) for s in f.free_symbols)


def simplify(e, pairs: Sequence[Pair], is_slow: Callable[[se.Basic], bool] | None = None,
             name_coeff=None, max_size: int = 400, cache: dict | None = None) -> se.Basic:
    """The cheapest of the equivalent forms listed in the module docstring.

    ``cache``: a dict that keeps the choices of :func:`simplify_core` (a pure function of the
    expression, the pairs and which of its symbols are slow), shared by the derivations of one
    run (a model and its regrouped twin repeat many of them)."""
    e = se.sympify(e)
    if e.is_Atom:
        return e
    if is_slow is not None:
        is_slow = _memoised(is_slow)      # one question per symbol for the key, choice, groups
    if cache is None:
        best = simplify_core(e, pairs, is_slow, max_size)
    else:
        slow = None if is_slow is None else frozenset(s for s in e.free_symbols if is_slow(s))
        key = (e, tuple(pairs), slow, max_size)
        best = cache.get(key, _MISS)
        if best is _MISS:
            best = cache[key] = simplify_core(e, pairs, is_slow, max_size)
    return simplify_finish(e, best, is_slow, name_coeff)


_MISS = object()


def simplify_core(e: se.Basic, pairs: Sequence[Pair], is_slow=None,
                  max_size: int = 400) -> se.Basic | None:
    """The choice :func:`simplify` makes, before any parameter group is named: the cheapest
    form (rebuilt in :func:`~anadyn.symbolic.canonical.canonical` order), or None when that is
    ``e`` itself.  A pure function of ``e`` that treats every symbol as an atom known only by its
    slowness and its (s, c) pair — which is what lets :mod:`anadyn.dynamics.reuse` keep its
    results across derivations (exactly so with exact numbers; see there for floats)."""
    best = _choice(e, pairs, is_slow, max_size)
    return None if best is None else canonical(best)


def _choice(e: se.Basic, pairs: Sequence[Pair], is_slow=None, max_size: int = 400):
    """:func:`simplify_core`'s choice as found, before it is rebuilt in canonical order (None
    when it is ``e`` itself)."""
    ex = se.expand(e)
    if len(_terms(ex)) > max_size:
        return None
    cands = [e, ex]
    forms = [ex]
    if pairs and has_squares(ex, pairs):
        forms += [reduce_squares(ex, pairs, 1), reduce_squares(ex, pairs, 0)]
        cands += forms[1:]
    if is_slow is not None:
        is_slow = _memoised(is_slow)
        for f in forms:
            g = _regrouped(f, is_slow)
            if g is not None:
                cands.append(g)
    cands = _distinct(cands)
    if len(cands) == 1:               # e is the only form (expanded, nothing to reduce or group)
        return None
    if is_slow is None:
        best = min(cands, key=cost)
    else:
        memo = getattr(is_slow, "cost_memo", None)
        if memo is None:
            memo = {}
        best = min(cands, key=lambda c: fast_cost(c, is_slow, memo))
    return None if best is e else best


def simplify_renamed(e, ren: dict, slow: frozenset, pairs: Sequence[Pair], is_slow,
                     template_slow, name_coeff=None, max_size: int = 400,
                     cache: dict | None = None):
    """``simplify(e, pairs, is_slow, name_coeff, max_size)``, its choice made on the template
    t = ``e.xreplace(ren)`` and shared by every expression with the same template.

    ``ren`` renames symbols of ``e`` one-to-one ({symbol of e: new symbol}), none of them slow
    nor of a pair of ``pairs``, into symbols that are not in ``e``; ``slow``: the slow symbols
    of ``e`` (so of t); ``template_slow`` answers ``is_slow`` for the symbols of t (False for
    the new ones).  :func:`simplify_core` treats every symbol as an atom known only by its
    slowness and its (s, c) pair: with exact numbers (no floating-point number in ``e``, whose
    sums would depend on the order SymEngine keeps the terms in, which follows the names) its
    choice for ``e`` is its choice for t renamed back, in the canonical order of ``e``'s own
    names.  The choice for t (not rebuilt in canonical order) is kept in ``cache`` (a dict for
    these ``pairs`` only) under the template: the channels of a recursion
    (:class:`~anadyn.symbolic.algebra.ChannelAlgebra`) repeat the same few shapes in every pair
    of joints, their names apart."""
    if e.is_Atom:
        return e
    t = e.xreplace(ren)
    key = (t, slow, max_size)
    best = _MISS if cache is None else cache.get(key, _MISS)
    if best is _MISS:
        best = _choice(t, pairs, template_slow, max_size)
        if cache is not None:
            cache[key] = best
    if best is not None:
        best = canonical(best.xreplace({v: k for k, v in ren.items()}))
    return simplify_finish(e, best, is_slow, name_coeff)


def _distinct(cands: list) -> list:
    """``cands`` without the repeats of an earlier equal candidate (which cost the same, so
    ``min`` would never choose them): the first of equals is kept, so the choice is unchanged."""
    seen: set = set()
    out = []
    for c in cands:
        if c not in seen:
            seen.add(c)
            out.append(c)
    return out


def simplify_finish(e: se.Basic, best: se.Basic | None, is_slow=None, name_coeff=None):
    """The last step of :func:`simplify`: the parameter groups of ``best`` named."""
    if best is None:
        return e
    if name_coeff is not None and is_slow is not None:
        best = group(se.expand(best), is_slow, name_coeff) if best.is_Add else best
    return best


def fast_cost(e: se.Basic, is_slow, memo: dict | None = None) -> int:
    """Cost of ``e`` counting every subexpression of slow symbols only as free.

    Parameter-only subexpressions are computed once per model, not per evaluation.  This is
    ``cost(_strip(e, is_slow)[0])``, computed in the same pass as the strip: a subtree that the
    strip leaves as it is is counted from its arguments' counts, only a rebuilt one (where
    SymEngine may merge what became equal) is counted again.  ``memo``: a dict of the subtrees
    already met, to share between calls with the same ``is_slow`` (the candidate forms of one
    expression have many terms in common); with a memo, ``is_slow`` is called as it is (pass
    it through :func:`_memoised` once)."""
    if memo is None:
        memo, is_slow = {}, _memoised(is_slow)
    return _strip_cost(se.sympify(e), is_slow, memo)[2]


def _memoised(is_slow):
    """``is_slow`` answering each symbol from a dict after its first call (the symbols of one
    expression are asked about many times)."""
    if getattr(is_slow, "memoised", False):
        return is_slow
    known: dict = {}

    def slow(s):
        r = known.get(s)
        if r is None:
            r = known[s] = bool(is_slow(s))
        return r

    slow.memoised = True
    return slow


def _strip_cost(x, is_slow, memo):
    """(``_strip(x)``: the stripped tree, its state; the cost of the stripped tree; whether the
    stripped tree differs from ``x``).  Atoms are answered in their parent's loop."""
    if x.is_Atom:
        if x.is_Symbol:
            return x, (1 if is_slow(x) else 2), 0, False
        return x, 0, 0, False
    r = memo.get(x)
    if r is not None:
        return r
    is_mul = x.is_Mul
    if not (is_mul or x.is_Add or x.is_Pow):
        syms = x.free_symbols
        state = 0 if not syms else 1 if all(is_slow(s) for s in syms) else 2
        r = (_SLOW, 1, 0, True) if state == 1 else (x, state, cost(x), False)
        memo[x] = r
        return r
    args = x.args
    state, changed, total, n = 0, False, 0, -1
    parts = []
    for a in args:
        if a.is_Atom:
            if a.is_Symbol:
                if is_slow(a):
                    if state == 0:
                        state = 1
                else:
                    state = 2
                n += 1
            elif a.is_Number:
                if a != _ONE and a != _MINUS_ONE:
                    n += 1
            else:
                n += 1
            parts.append((a, 0))
            continue
        p = memo.get(a)
        if p is None:
            p = _strip_cost(a, is_slow, memo)
        st = p[1]
        if st > state:
            state = st
        if p[3]:
            changed = True
        elif not (is_mul and a.is_Pow and _negative(a.args[1])):
            n += 1
        total += p[2]
        parts.append((p[0], p[2]))
    if state == 1:
        r = (_SLOW, 1, 0, True)
    elif state == 0 or not changed:
        if is_mul:
            c = max(n, 0) + total
        elif x.is_Add:
            c = len(args) - 1 + total
        else:
            c = _node_cost(x, args, [q[1] for q in parts])
        r = (x, state, c, False)
    else:
        y = type(x)(*[q[0] for q in parts])
        r = (y, 2, _known_cost(y, dict(parts)), True)
    memo[x] = r
    return r


def _known_cost(y, known) -> int:
    """cost(y), taking the cost of a subtree in ``known`` from there."""
    if y.is_Atom:
        return 0
    c = known.get(y)
    if c is not None:
        return c
    if not (y.is_Add or y.is_Mul or y.is_Pow):
        return cost(y)
    args = y.args
    return _node_cost(y, args, [_known_cost(a, known) for a in args])


def _node_cost(x, args, costs) -> int:
    """cost(x) of a sum, product or power ``x`` from the costs of its arguments ``args``
    (:func:`~anadyn.symbolic.ops.cost`'s weights, :func:`~anadyn.symbolic.ops.count_ops`'s
    rules)."""
    if x.is_Add:
        return len(args) - 1 + sum(costs)
    if x.is_Mul:
        # n−1 multiplications for the factors other than ±1 and the reciprocals (each a
        # division, counted in its own cost as a power)
        n = -1
        for a in args:
            if a.is_Number:
                if a != _ONE and a != _MINUS_ONE:
                    n += 1
            elif not (a.is_Pow and _negative(a.args[1])):
                n += 1
        return max(n, 0) + sum(costs)
    base_cost = costs[0]
    ex = args[1]
    if ex.is_Number and ex.is_negative:
        return 2 + _pow_cost(-ex) + base_cost
    return _pow_cost(ex) + base_cost


def _negative(ex) -> bool:
    return ex.is_Number and ex.is_negative


def _pow_cost(ex) -> int:
    """The cost of raising to ``ex`` (:func:`~anadyn.symbolic.ops.count_ops`: k − 1
    multiplications for an integer k, a call otherwise; nothing for 1)."""
    if ex == _ONE:
        return 0
    if ex.is_Integer:
        return int(ex) - 1
    return 8


def _strip(x, is_slow):
    """(``x`` with every subexpression of slow symbols only replaced by one symbol, its state):
    state 0 — no symbols, 1 — slow symbols only, 2 — a fast symbol.  One pass bottom-up; a
    subtree with nothing replaced is returned as it is (not rebuilt)."""
    if x.is_Atom:
        if x.is_Symbol:
            return x, (1 if is_slow(x) else 2)
        return x, 0
    if not (x.is_Add or x.is_Mul or x.is_Pow):
        syms = x.free_symbols
        state = 0 if not syms else 1 if all(is_slow(s) for s in syms) else 2
        return (_SLOW, 1) if state == 1 else (x, state)
    args = x.args
    parts = [_strip(a, is_slow) for a in args]
    state = max(p[1] for p in parts)
    if state == 1:
        return _SLOW, 1
    if state == 0 or all(p[0] is a for p, a in zip(parts, args)):
        return x, state
    return type(x)(*[p[0] for p in parts]), 2


_SLOW = se.Symbol("_slow_")
_ZERO = se.Integer(0)
_ONE, _MINUS_ONE = se.Integer(1), se.Integer(-1)
