"""Counting arithmetic operations of expressions.

Rules (the same for every generated function):
* an n-ary sum costs n−1 additions (a subtraction is an addition);
* an n-ary product costs n−1 multiplications; a numeric factor ±1 is free (negation is free);
* x**k for an integer k ≥ 2 costs k−1 multiplications (x·x is one), x**(−k) one division more;
* sin, cos and every other function call count as calls (sin and cos of one angle are two).
Counts are taken on the expression tree as written: a repeated subtree is counted each time,
which is why shared subexpressions are named definitions.
"""
from __future__ import annotations

from dataclasses import dataclass

import symengine as se


@dataclass
class Ops:
    """Operation counts of an expression or a program: multiplications, additions (subtractions
    included), divisions, sin/cos calls and other calls (rules in the module docstring)."""

    mul: int = 0
    add: int = 0
    div: int = 0
    trig: int = 0
    call: int = 0

    def __iadd__(self, o: "Ops"):
        self.mul += o.mul
        self.add += o.add
        self.div += o.div
        self.trig += o.trig
        self.call += o.call
        return self

    def __add__(self, o: "Ops") -> "Ops":
        r = Ops(**self.as_dict())
        r += o
        return r

    @property
    def total(self) -> int:
        """Every operation: mul + add + div + trig + call."""
        return self.mul + self.add + self.div + self.trig + self.call

    @property
    def arith(self) -> int:
        """The arithmetic operations only: mul + add + div."""
        return self.mul + self.add + self.div

    def as_dict(self) -> dict:
        """The counts as a dict {"mul": …, "add": …, "div": …, "trig": …, "call": …}."""
        return {"mul": self.mul, "add": self.add, "div": self.div, "trig": self.trig,
                "call": self.call}


def count_ops(expr) -> Ops:
    """Operations needed to evaluate ``expr`` as written (rules in the module docstring)."""
    out = Ops()
    _count(se.sympify(expr), out)
    return out


def cost(expr) -> int:
    """A scalar cost used to choose between equivalent forms (calls weigh more)."""
    o = count_ops(expr)
    return o.mul + o.add + 2 * o.div + 8 * (o.trig + o.call)


def _count(e, out: Ops) -> None:
    if e.is_Atom:
        return
    if e.is_Add:
        args = e.args
        out.add += len(args) - 1
        for a in args:
            _count(a, out)
        return
    if e.is_Mul:
        # n−1 multiplications for n factors; a numeric factor ±1 is free, and a reciprocal
        # factor is a division instead of a multiplication
        n = -1
        for a in e.args:
            if a.is_Number:
                if a != _ONE and a != _MINUS_ONE:
                    n += 1
                continue
            if a.is_Pow:
                base, ex = a.args
                if ex.is_Number and ex.is_negative:
                    out.div += 1
                    _count_pow(base, -ex, out, top=False)
                    continue
            n += 1
            _count(a, out)
        out.mul += max(n, 0)
        return
    if e.is_Pow:
        base, ex = e.args
        if ex.is_Number and ex.is_negative:
            out.div += 1
            _count_pow(base, -ex, out, top=False)
        else:
            _count_pow(base, ex, out, top=True)
        return
    if e.is_Function:
        name = type(e).__name__.lower()
        if name in ("sin", "cos", "tan"):
            out.trig += 1
        else:
            out.call += 1
        for a in e.args:
            _count(a, out)
        return
    for a in e.args:
        _count(a, out)


# numbers compared with as SymEngine numbers (a Python int is converted at every comparison)
_ONE, _MINUS_ONE, _HALF = se.Integer(1), se.Integer(-1), se.Rational(1, 2)


def _count_pow(base, ex, out: Ops, top: bool) -> None:
    if ex == _ONE:
        _count(base, out)
        return
    if ex.is_Integer:
        out.mul += int(ex) - 1
    elif ex == _HALF:
        out.call += 1  # sqrt
    else:
        out.call += 1  # pow
    _count(base, out)
