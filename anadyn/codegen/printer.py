"""Printing SymEngine expressions as code.

One :class:`Printer` walks the expression tree; a backend subclasses it to name its functions,
its power operator and its numbers.  Output is deterministic: anadyn rebuilds what it prints in
a fixed order (symbolic/canonical.py), so the same derivation always prints the same text.
"""
from __future__ import annotations

import symengine as se


class Printer:
    """Prints a SymEngine expression as code (``printer(e)``): sums with ``+``/``-``, products
    with ``*`` and ``/`` for negative powers, integer powers through :meth:`power`, x^½ as
    ``sqrt``, functions through ``funcs``; a backend overrides the names, numbers and powers."""

    funcs = {"sin": "sin", "cos": "cos", "tan": "tan", "sqrt": "sqrt", "exp": "exp", "log": "log"}
    pi = "pi"

    def number(self, e) -> str:
        """A number as a literal: an integer as ``k.0`` (``float_literals``) or ``k``, a rational
        as its correctly rounded float, any other number as ``repr(float)``."""
        if e.is_Integer:
            return f"{int(e)}.0" if self.float_literals else str(int(e))
        if e.is_Rational:
            from fractions import Fraction

            p, q = e.get_num_den()
            return repr(float(Fraction(int(p), int(q))))   # correctly rounded, never overflows
        return repr(float(e))

    float_literals = True
    rename: dict = {}

    def symbol(self, e) -> str:
        """A symbol's name, or the name :meth:`avoid` gave it."""
        return self.rename.get(str(e), str(e))

    def avoid(self, taken, names) -> None:
        """Print every symbol whose name is in ``taken`` (arguments, keywords, library
        functions) with a trailing underscore instead, kept unique among ``names``."""
        self.rename = {}
        used = set(names) | set(taken)
        for n in sorted(names):
            if n in taken:
                m = n + "_"
                while m in used:
                    m += "_"
                used.add(m)
                self.rename[n] = m

    def power(self, base: str, k: int) -> str:
        """base^k for an integer k ≥ 1: ``b*b`` for k = 2, ``b**k`` otherwise."""
        if k == 2:
            return f"{base}*{base}"
        return f"{base}**{k}"

    def __call__(self, e) -> str:
        return self.print(se.sympify(e))

    def _paren(self, e) -> str:
        s = self.print(e)
        return s if (e.is_Atom or e.is_Function) and not (e.is_Number and e < 0) else f"({s})"

    def print(self, e) -> str:
        """The code text of ``e`` (an already sympified expression)."""
        if e.is_Symbol:
            return self.symbol(e)
        if e.is_Number:
            return self.number(e)
        if e == se.pi:
            return self.pi
        if e.is_Add:
            out = ""
            for i, a in enumerate(e.args):
                s = self.print(a)
                if i == 0:
                    out = s
                elif s.startswith("-"):
                    out += " - " + s[1:]
                else:
                    out += " + " + s
            return out
        if e.is_Mul:
            args = list(e.args)
            sign = ""
            if args and args[0].is_Number and args[0] < 0:
                c = -args[0]
                sign = "-"
                args = ([c] if c != 1 else []) + args[1:]
            num, den = [], []
            for a in args:
                if a.is_Pow and a.args[1].is_Number and a.args[1] < 0:
                    den.append(se.Pow(a.args[0], -a.args[1]))
                else:
                    num.append(a)
            s = "*".join(self._paren(a) if a.is_Add else self._factor(a) for a in num) or "1.0"
            for a in den:
                s += "/" + (self._paren(a) if not a.is_Symbol else self.print(a))
            return sign + s
        if e.is_Pow:
            base, ex = e.args
            b = self._paren(base)
            if ex.is_Integer and int(ex) > 0:
                return self.power(b, int(ex))
            if ex == se.Rational(1, 2):
                return f"{self.funcs['sqrt']}({self.print(base)})"
            if ex.is_Integer and int(ex) < 0:
                return f"1.0/{self._paren(se.Pow(base, -ex))}"
            return self.real_power(b, self._paren(ex))
        if e.is_Function:
            name = type(e).__name__.lower()
            return f"{self.funcs.get(name, name)}({', '.join(self.print(a) for a in e.args)})"
        raise TypeError(f"cannot print {e!r}")

    def real_power(self, base: str, ex: str) -> str:
        """base^ex for an exponent that is not an integer or ½ (Python's ``**``; both texts
        come parenthesised where needed)."""
        return f"{base}**{ex}"

    def _factor(self, a) -> str:
        s = self.print(a)
        if a.is_Pow and not s.startswith(self.funcs["sqrt"]) and "**" not in s:
            return f"({s})"
        return s


class NumpyPrinter(Printer):
    """The printer of the NumPy backend: functions and π as ``np.sin``, …, ``np.pi``; sign q̇
    (Coulomb friction) as ``np.sign``."""

    funcs = {k: f"np.{v}" for k, v in {**Printer.funcs, "sign": "sign"}.items()}
    pi = "np.pi"
