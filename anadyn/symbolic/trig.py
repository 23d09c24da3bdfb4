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


def _reduce_term(t: se.Basic, pairs: Sequence[Pair], which: int) -> se.Basic:
    """Rewrite every c² (which=1) or s² (which=0) factor of a monomial through s² + c² = 1."""
    out = se.Integer(1)
    changed = False
    for f in _factors(t):
        if f.is_Pow and f.args[1].is_Integer and int(f.args[1]) >= 2:
            base, k = f.args[0], int(f.args[1])
            for s, c in pairs:
                tgt, other = (c, s) if which == 1 else (s, c)
                if base == tgt:
                    out = out * tgt ** (k % 2) * (1 - other ** 2) ** (k // 2)
                    changed = True
                    break
            else:
                out = out * f
        else:
            out = out * f
    return se.expand(out) if changed else t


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
    prev = None
    while prev != e:
        prev = e
        e = se.Add(*[_reduce_term(t, pairs, which) for t in _terms(se.expand(e))])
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
    groups: dict[se.Basic, list[se.Basic]] = {}
    order: list[se.Basic] = []
    for t in _terms(e):
        slow, fast = [], []
        for f in _factors(t):
            syms = f.free_symbols
            (slow if (f.is_Number or all(is_slow(s) for s in syms)) else fast).append(f)
        key = se.Mul(*fast) if fast else se.Integer(1)
        if key not in groups:
            groups[key] = []
            order.append(key)
        groups[key].append(se.Mul(*slow) if slow else se.Integer(1))
    out = []
    for key in order:
        coeff = se.Add(*groups[key])
        if coeff == _ZERO:
            continue
        if name_coeff is not None and coeff.is_Add:
            coeff = name_coeff(coeff)
        out.append(coeff * key)
    return se.Add(*out) if out else se.Integer(0)


def simplify(e, pairs: Sequence[Pair], is_slow: Callable[[se.Basic], bool] | None = None,
             name_coeff=None, max_size: int = 400, cache: dict | None = None) -> se.Basic:
    """The cheapest of the equivalent forms listed in the module docstring.

    ``cache``: a dict that keeps the choices of :func:`simplify_core` (a pure function of the
    expression, the pairs and which of its symbols are slow), shared by the derivations of one
    run (a model and its regrouped twin repeat many of them)."""
    e = se.sympify(e)
    if e.is_Atom:
        return e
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
    ex = se.expand(e)
    if len(_terms(ex)) > max_size:
        return None
    cands = [e, ex]
    forms = [ex]
    if pairs and has_squares(ex, pairs):
        forms += [reduce_squares(ex, pairs, 1), reduce_squares(ex, pairs, 0)]
        cands += forms[1:]
    if is_slow is not None:
        for f in forms:
            cands.append(group(f, is_slow, None))
    cands = _distinct(cands)
    if is_slow is None:
        best = min(cands, key=cost)
    else:
        best = min(cands, key=lambda c: fast_cost(c, is_slow))
    return None if best is e else canonical(best)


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


def fast_cost(e: se.Basic, is_slow) -> int:
    """Cost of ``e`` counting every subexpression of slow symbols only as free.

    Parameter-only subexpressions are computed once per model, not per evaluation.
    """
    return cost(_strip(e, is_slow)[0])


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
