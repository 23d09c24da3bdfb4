"""Writing an expression compactly in the paper's notation, for people to read.

:class:`Display` takes a polynomial in parameters, joint variables and s_j, c_j and writes it

* in its canonical form modulo s_j² + c_j² = 1 (:func:`anadyn.symbolic.trig.normal_form`),
* grouped by the monomials in the velocities and accelerations, then by the monomials in the
  sines and cosines,
* with each parameter coefficient named as the paper names its sums (I_5^y + I_6^y → I56y,
  m_c5 + m_c6 → mc56, m_o4 + … + m_oN → m4, after taking out a common factor),
* with the products of sines and cosines written as the direction cosines they are (−s_3 c_5 →
  x5z, from a table such as :func:`anadyn.kinematics.frames.product_cosines`).

The result is an expression again (its symbols carry the paper's names, printed by
:func:`anadyn.symbolic.notation.latex_name` as ``I_{56}^{y}``, ``x_{5}^{z}``); :func:`text_of`
prints one as anadyn prints equations.
"""
from __future__ import annotations

from math import gcd

import symengine as se

from anadyn.symbolic.compact import fold_term, paper_name
from anadyn.symbolic.trig import normal_form


class Display:
    """The paper's notation for the expressions of one robot.

    ``pairs``: the (s_j, c_j) of its rotating joints; ``monomials``: direction cosines that are
    ± a product of sines and cosines, ``(symbol, sign, {trig symbol: power})``, longest first;
    ``params``: the model's parameters; ``velocities``: the q̇ and q̈ symbols; ``names``: further
    parameter sums by name, ``{expanded sum: symbol}`` (the subsystem masses m_j)."""

    def __init__(self, pairs, monomials, params=(), velocities=(), names=None):
        self.pairs = tuple(pairs)
        self.monomials = list(monomials)
        self.trig = {x for p in self.pairs for x in p}
        self.params = set(params)
        self.fast_v = set(velocities)
        self.names = dict(names or {})

    def fold(self, t: se.Basic) -> se.Basic:
        """One monomial with its products of sines/cosines as direction cosines."""
        return fold_term(t, self.monomials)

    def name_coeff(self, e: se.Basic) -> se.Basic:
        """A sum of parameters by its paper name (I5y + I6y → I56y, g·m_o4 + g·m_o5 + g·m_o6 →
        g·m4, mc5/2 + mc6/2 → mc56/2), else as it is."""
        e = se.expand(e)
        if not e.is_Add:
            return e
        # a common factor: the rational content and the symbols every term has
        c = _common_factor(e)
        if c is not None:
            rest = se.expand(e / c)
            if rest != e:
                return c * self.name_coeff(rest)
        for sign in (1, -1):
            x = se.expand(sign * e)
            if x in self.names:
                return sign * self.names[x]
            name = paper_name(x)
            if name is not None:
                return sign * se.Symbol(name)
        return e

    def __call__(self, e) -> se.Basic:
        """``e`` in the paper's notation (see the module docstring)."""
        e = normal_form(se.expand(se.sympify(e)), self.pairs)
        if e == 0:
            return e
        out = []
        for key, parts in _grouped(e, lambda f: bool(f.free_symbols & self.fast_v)):
            coeff = self._config(se.Add(*parts))
            if coeff != 0:
                out.append(coeff * key)
        return se.Add(*out)

    def _config(self, e: se.Basic) -> se.Basic:
        """A configuration-level polynomial grouped by its monomials in s_j, c_j."""
        e = se.expand(e)
        out = []
        for key, parts in _grouped(e, lambda f: bool(f.free_symbols & self.trig)):
            c = se.Add(*parts)
            if c != 0:
                key = self.fold(key) if key != 1 else key
                out.append(self.coefficient(c) * key)
        return se.Add(*out)

    def coefficient(self, e: se.Basic) -> se.Basic:
        """A polynomial in parameters and prismatic coordinates: a common factor out, then the
        parameter sum of each monomial in the coordinates named (I24a + mo4*q4^2)."""
        e = se.expand(e)
        if not e.is_Add:
            return e
        c = _common_factor(e)
        if c is not None:
            return c * self.coefficient(se.expand(e / c))
        groups = _grouped(e, lambda f: not (f.is_Number or f.free_symbols <= self.params))
        if len(groups) == 1 and groups[0][0] == 1:
            return self.name_coeff(e)
        return se.Add(*[self.name_coeff(se.Add(*parts)) * k for k, parts in groups])


def _grouped(e: se.Basic, is_key) -> list:
    """The terms of ``e`` grouped by the product of their factors for which ``is_key`` holds:
    ``[(key, [cofactor, …]), …]`` in the order the keys first occur."""
    groups: dict = {}
    for t in (e.args if e.is_Add else (e,)):
        key, rest = [], []
        for f in (t.args if t.is_Mul else (t,)):
            (key if is_key(f) else rest).append(f)
        groups.setdefault(se.Mul(*key), []).append(se.Mul(*rest))
    return list(groups.items())


def _common_factor(e: se.Basic) -> se.Basic | None:
    """The common factor of the terms of a sum — the rational content of their coefficients
    times the symbol powers every term has — or None when it is ±1."""
    fac = [_factors(t) for t in e.args]
    common = dict(fac[0][1])
    for _, f in fac[1:]:
        common = {b: min(k, f.get(b, 0)) for b, k in common.items() if f.get(b, 0)}
    content = _content([f[0] for f in fac])
    if common or content not in (1, -1):
        return content * se.Mul(*[b ** k for b, k in common.items()])
    return None


def _factors(t) -> tuple:
    """(numeric factor, {base: power}) of a monomial."""
    num, p = se.Integer(1), {}
    for f in (t.args if t.is_Mul else (t,)):
        if f.is_Number:
            num = num * f
        elif f.is_Pow and f.args[1].is_Integer and int(f.args[1]) > 0:
            p[f.args[0]] = p.get(f.args[0], 0) + int(f.args[1])
        else:
            p[f] = p.get(f, 0) + 1
    return num, p


def _content(nums) -> se.Basic:
    """The rational content of numeric coefficients (gcd of numerators / lcm of denominators),
    with the sign of the first; 1 unless every coefficient is rational."""
    if not all(n.is_Rational or n.is_Integer for n in nums):
        return se.Integer(1)
    g, l = 0, 1
    for n in nums:
        p, q = (int(x) for x in n.get_num_den())
        g = gcd(g, abs(p))
        l = l * q // gcd(l, q)
    if g == 0:
        return se.Integer(1)
    c = se.Rational(g, l)
    return -c if nums[0] < 0 else c


def text_of(e) -> str:
    """An expression as text, with ``^`` for powers (as anadyn prints equations)."""
    return str(se.sympify(e)).replace("**", "^")


def latex_of(e, defs=None) -> str:
    """``e`` in LaTeX with the paper's names (each definition's own ``latex``, else
    :func:`~anadyn.symbolic.notation.latex_name`): SymPy's printer, ``\\left(`` written ``(``."""
    import re

    import sympy

    from anadyn.symbolic.notation import latex_name

    e = se.sympify(e)
    names = {}
    for s in e.free_symbols:
        d = defs.get(s) if defs is not None else None
        names[sympy.Symbol(str(s))] = d.latex if d is not None and d.latex else latex_name(str(s))
    sp = sympy.sympify(str(e)) if not e.free_symbols else e._sympy_()
    out = sympy.latex(sp, symbol_names=names, mul_symbol=" ")
    return re.sub(r"\\left\(|\\right\)", lambda m: "(" if "left" in m.group() else ")", out)
