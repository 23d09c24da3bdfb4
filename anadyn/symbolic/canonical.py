"""Expressions rebuilt in an order that depends on their value only.

SymEngine keeps the terms of a sum and the factors of a product in a hash table: two *equal*
expressions built in different orders iterate their arguments differently, and whatever walks
``.args`` (the code printers, common-subexpression elimination, the naming of parameter groups)
sees the difference.  :func:`canonical` rebuilds an expression bottom-up, inserting the
arguments of every sum and product in one fixed order (by an exact, order-free text of each
argument), so that equal expressions become identical in layout too.  The derivation applies it
to the result of each simplification and each written-out entry, so that a result taken from the
cache (:mod:`anadyn.dynamics.reuse`) and a result computed afresh are the same object, argument
order included — and the equations, their text and the generated code are the same bytes.
"""
from __future__ import annotations

import symengine as se


def _text(e, memo=None) -> str:
    """An exact text of ``e`` that does not depend on the order of its arguments."""
    if memo is not None:
        r = memo.get(e)
        if r is not None:
            return r
    if e.is_Symbol:
        r = str(e)
    elif e.is_Number:
        r = float(e).hex() if type(e).__name__ == "RealDouble" else str(e)
        r = f"#{r}"
    elif e.is_Atom:
        r = f"{type(e).__name__}:{e}"
    else:
        parts = [_text(a, memo) for a in e.args]
        if e.is_Add or e.is_Mul:
            parts.sort()
        r = f"{type(e).__name__}({len(parts)}:{chr(1).join(parts)})"
    if memo is not None:
        memo[e] = r
    return r


def _order(args, memo=None):
    """Arguments in the order that makes SymEngine iterate them by their text (it iterates a
    small table in the reverse order of insertion).  Any fixed order would make the layout
    canonical; this one also reads well and, not following the hash of the names, makes the
    same choices (the sign of a named parameter group, …) in robots that share a subsystem under
    other indices."""
    return sorted(args, key=lambda a: _text(a, memo), reverse=True)


def add(args, memo=None):
    """The sum of canonical ``args``, built in the canonical order."""
    return se.Add(*_order(args, memo))


def mul(args, memo=None):
    """The product of canonical ``args``, built in the canonical order."""
    return se.Mul(*_order(args, memo))


def canonical(e, memo: dict | None = None):
    """``e`` rebuilt with the arguments of every sum and product inserted in a fixed order."""
    if e is None or e.is_Atom:
        return e
    return _canon(e, {} if memo is None else memo, {})


def _canon(e, memo, texts):
    if e.is_Atom:
        return e
    r = memo.get(e)
    if r is not None:
        return r
    args = [_canon(a, memo, texts) for a in e.args]
    if e.is_Add:
        r = se.Add(*_order(args, texts))
    elif e.is_Mul:
        r = se.Mul(*_order(args, texts))
    elif e.is_Pow:
        r = se.Pow(*args)
    elif e.is_Function:
        r = type(e)(*args)
    else:
        r = e
    memo[e] = r
    return r


def text(e, memo: dict | None = None) -> str:
    """An exact text of ``e`` that does not depend on the order of its arguments."""
    return _text(e, memo)
