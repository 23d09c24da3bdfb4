"""Writing an equation out in a few lines: inline a chain of definitions and simplify.

The recursions leave each entry of H, h, G as the end of a chain of named vector components.
:class:`Compactor` substitutes that chain back (keeping the paper's named quantities — sines and
cosines, direction cosines, subsystem masses, quasi-velocities — as atoms), expands, applies
s² + c² = 1 and groups the parameters of every trigonometric monomial into named sums in the
paper's notation (I_3^y + … + I_6^y → I36y, (I_5^z − I_5^y) + (I_6^z − I_6^y) → I56a).  It gives up,
keeping the chain, when the written-out form would be large.
"""
from __future__ import annotations

import re
from typing import Iterable

import symengine as se

from anadyn.symbolic.canonical import canonical
from anadyn.symbolic.defs import PARAM, Defs
from anadyn.symbolic.ops import cost
from anadyn.symbolic.trig import _distinct, fast_cost, group, normal_form, reduce_squares

_NAME = re.compile(r"^([A-Za-z]+?)(\d)([a-z]*)$")
# I^a = I^z − I^y, I^b = I^x − I^z, I^c = I^y − I^x (paper, after eq. 1.5)
_DIFFS = {"a": ("z", "y"), "b": ("x", "z"), "c": ("y", "x")}


def paper_name(e: se.Basic) -> str | None:
    """A name for a sum of parameters in the paper's notation, or None."""
    terms = e.args if e.is_Add else (e,)
    coef: dict[str, int] = {}
    for t in terms:
        if t.is_Symbol:
            coef[str(t)] = coef.get(str(t), 0) + 1
        elif t.is_Mul and len(t.args) == 2 and t.args[0] == -1 and t.args[1].is_Symbol:
            coef[str(t.args[1])] = coef.get(str(t.args[1]), 0) - 1
        else:
            return None
    parts = {}
    for n, c in coef.items():
        m = _NAME.match(n)
        if not m:
            return None
        parts[n] = (m.group(1), int(m.group(2)), m.group(3), c)
    prefixes = {p[0] for p in parts.values()}
    if len(prefixes) != 1:
        return None
    prefix = prefixes.pop()
    idx = sorted({p[1] for p in parts.values()})
    if idx != list(range(idx[0], idx[-1] + 1)):
        return None
    rng = f"{idx[0]}{idx[-1]}" if len(idx) > 1 else f"{idx[0]}"
    sufs = {(p[2], p[3]) for p in parts.values()}
    if len(sufs) == 1 and len(parts) == len(idx):
        suf, c = sufs.pop()
        if c == 1 and len(idx) > 1:
            return f"{prefix}{rng}{suf}"
    if prefix == "I":
        for tag, (plus, minus) in _DIFFS.items():
            want = {}
            for k in idx:
                want[f"I{k}{plus}"] = 1
                want[f"I{k}{minus}"] = -1
            if want == coef:
                return f"I{rng}{tag}"
    return None


class Compactor:
    """Writes an expression out in the kept quantities (``keep_kinds``: sines and cosines,
    direction cosines, masses, quasi-velocities, …): ``comp(e)`` inlines the rest of the
    chain, expands, chooses the cheapest of the expanded form, its normal form in s, c and the
    form with s² + c² = 1 applied, folds sums of angles and direction cosines back and names
    the parameter groups; ``e`` is kept as it is when the written-out form would exceed
    ``max_size`` operations or ``max_terms`` terms."""

    def __init__(self, defs: Defs, pairs, keep_kinds: Iterable[str], max_size: int = 3000,
                 max_terms: int = 80, angle_sums=()):
        self.defs = defs
        self.pairs = tuple(pairs)
        self.angle_sums = tuple(angle_sums)
        self.keep_kinds = set(keep_kinds)
        self.max_size = max_size
        self.max_terms = max_terms
        self._size: dict = {}
        self._memo: dict = {}
        self._slow: dict = {}           # symbol → whether it is of parameter level
        self._cost_memo: dict = {}      # fast_cost's subtrees, shared by every call

    def _kept(self, sym) -> bool:
        # direction cosines are written out for simplifying and folded back afterwards
        d = self.defs.get(sym)
        return d is None or (d.kind in self.keep_kinds and d.kind != "dc")

    def size(self, e) -> int:
        """Operations of ``e`` with the non-kept chain written out (memoised, DAG-shared):
        exactly so up to ``max_size``, else some number above it (the sum stops there, before
        the operations of ``e`` itself are counted if its chain is too large already)."""
        total = 0
        for s in se.sympify(e).free_symbols:
            if self._kept(s):
                continue
            if s not in self._size:
                self._size[s] = self.size(self.defs.get(s).expr)
            total += self._size[s]
            if total > self.max_size:
                return total
        return total + cost(e)

    def inline(self, e):
        """``e`` with every definition not kept substituted back, recursively (memoised)."""
        e = se.sympify(e)
        sub = {}
        for s in e.free_symbols:
            if self._kept(s):
                continue
            if s not in self._memo:
                self._memo[s] = self.inline(self.defs.get(s).expr)
            sub[s] = self._memo[s]
        return e.xreplace(sub) if sub else e

    def _is_slow(self, s) -> bool:
        """Whether ``s`` is of parameter level (answered from a dict for a symbol whose level
        is known: it never changes)."""
        r = self._slow.get(s)
        if r is None:
            lv = self.defs.known_level(s)
            if lv is None:
                return self.defs.level(s) == PARAM
            r = self._slow[s] = lv == PARAM
        return r

    def _name_param(self, e):
        return name_param(self.defs, e)

    def _monomials(self):
        """Direction cosines that are ± a product of sines and cosines, largest first."""
        if not hasattr(self, "_mono"):
            trig = {s for pair in self.pairs for s in pair}
            mono = []
            for d in self.defs:
                if d.kind != "dc" or d.kind not in self.keep_kinds:
                    continue
                pw = _powers(d.expr, strict=True)
                if pw and set(pw[1]) <= trig and len(pw[1]) > 1:
                    mono.append((d.symbol, pw[0], pw[1]))
            self._mono = sorted(mono, key=lambda m: -sum(m[2].values()))
        return self._mono

    def fold(self, e):
        """Write products of sines and cosines as the direction cosines they are (s2·c3 → x3y)."""
        mono = self._monomials()
        if not mono:
            return e
        return se.Add(*[fold_term(t, mono) for t in (e.args if e.is_Add else (e,))])

    def __call__(self, e):
        e = se.sympify(e)
        if e.is_Number or self.size(e) > self.max_size:
            return e
        memo = self.defs.memo
        best = self.core(e) if memo is None else memo.compact(self, e)
        return e if best is None else self.finish(best)

    def core(self, e):
        """The written-out form of ``e`` before direction cosines are folded back and parameter
        groups named, or None to keep ``e`` (too large).  A pure function of ``inline(e)`` that
        treats the kept quantities as atoms (what :mod:`anadyn.dynamics.reuse` relies on)."""
        ex = se.expand(self.inline(e))
        if ex.is_Add and len(ex.args) > self.max_terms * 4:
            return None
        cands = [ex]
        if self.pairs:
            cands += [normal_form(ex, self.pairs), reduce_squares(ex, self.pairs, 0)]
        grouped = _distinct([group(c, self._is_slow) for c in _distinct(cands)])
        # the costs of the subtrees kept between calls (the candidates of one expression, and
        # the coefficients of one form, share many): the same costs, counted once
        best = min(grouped, key=lambda c: fast_cost(c, self._is_slow, self._cost_memo))
        if best.is_Add and len(best.args) > self.max_terms:
            return None
        return canonical(best)

    def finish(self, best):
        """Fold sums of angles and direction cosines back and name the parameter groups (these
        depend on the whole derivation, so they are never cached)."""
        best = self.fold(self.fold_sums(se.expand(best)))
        return group(best, self._is_slow, self._name_param) if best.is_Add else best

    def fold_sums(self, e):
        """Write s_i c_j + c_i s_j as s_ij and c_i c_j − s_i s_j as c_ij (parallel axes)."""
        if not self.angle_sums or not e.is_Add:
            return e
        changed = True
        while changed:
            changed = False
            for S, C, s, c, S2, C2 in self.angle_sums:
                new = _fold_sum(e, S, C, s, c, S2, C2)
                if new is not None:
                    e, changed = new, True
        return e


def fold_term(t, monomials):
    """One monomial with its products of sines and cosines written as the direction cosines
    ``monomials`` ((symbol, sign, {trig symbol: power}), largest first) they are."""
    pw = _powers(t)
    if pw is None:
        return t
    sign, p = pw[0], dict(pw[1])
    rest = [f for f in (t.args if t.is_Mul else (t,))
            if not (f.is_Number and abs(float(f)) == 1.0) and not _is_power_of(f, p)]
    extra = []
    changed = True
    while changed:
        changed = False
        for sym, sg, mp in monomials:
            if all(p.get(b, 0) >= k for b, k in mp.items()):
                for b, k in mp.items():
                    p[b] -= k
                sign *= sg
                extra.append(sym)
                changed = True
                break
    if not extra:
        return t
    return sign * se.Mul(*rest, *extra, *[b ** k for b, k in p.items() if k])


def name_param(defs: Defs, e):
    """A parameter-only expression as a named parameter definition, in the paper's notation."""
    e = se.sympify(e)
    if e.is_Atom or defs.level(e) != PARAM:
        return e
    e = se.expand(defs.inline(e))      # flat sums of the model's own parameters
    if e.is_Atom:
        return e
    if e.is_Add:
        # take out a common numeric factor: −2·mc5 − 2·mc6 = −2·mc56
        coeffs = [t.args[0] if (t.is_Mul and t.args[0].is_Number) else se.Integer(1)
                  for t in e.args]
        if all(c.is_Integer for c in coeffs):
            from math import gcd
            g = 0
            for c in coeffs:
                g = gcd(g, abs(int(c)))
            if g > 1 and coeffs[0] < 0:
                g = -g
            if abs(g) > 1:
                return g * name_param(defs, se.expand(e / g))
    name = paper_name(e)
    if name is None and e.is_Add:
        neg = paper_name(se.expand(-e))
        if neg is not None:
            return -defs.define(neg, se.expand(-e), kind="param")
    return defs.define(name or "P", e, kind="param")


def _powers(t, strict: bool = False):
    """(sign, {symbol: power}) of a monomial whose non-numeric factors are symbol powers.

    ``strict``: None unless every numeric factor is ±1 (so that the monomial is ± the product).
    """
    sign = 1
    p = {}
    for f in (t.args if t.is_Mul else (t,)):
        if f.is_Number:
            if float(f) == -1.0:           # -1 or -1.0
                sign = -sign
            elif strict and float(f) != 1.0:
                return None                # a numeric factor: not ± a product of symbols
            continue
        if f.is_Symbol:
            p[f] = p.get(f, 0) + 1
        elif f.is_Pow and f.args[0].is_Symbol and f.args[1].is_Integer and int(f.args[1]) > 0:
            p[f.args[0]] = p.get(f.args[0], 0) + int(f.args[1])
        else:
            return None
    return sign, p


def _is_power_of(f, p) -> bool:
    if f.is_Symbol:
        return f in p
    return f.is_Pow and f.args[0] in p


def _monomial(t):
    """(coefficient, {symbol: power}) of an expanded term, or None."""
    coeff = se.Integer(1)
    p = {}
    for f in (t.args if t.is_Mul else (t,)):
        if f.is_Number:
            coeff = coeff * f
        elif f.is_Symbol:
            p[f] = p.get(f, 0) + 1
        elif f.is_Pow and f.args[0].is_Symbol and f.args[1].is_Integer and int(f.args[1]) > 0:
            p[f.args[0]] = p.get(f.args[0], 0) + int(f.args[1])
        else:
            return None
    return coeff, p


def _key(p: dict) -> tuple:
    return tuple(sorted(((str(k), v) for k, v in p.items() if v)))


def _fold_sum(e, S, C, s, c, S2, C2):
    """One rewriting pass of sin/cos of a sum in an expanded sum, or None when nothing folds.

    A·S·c + A·C·s → A·S2 and A·C·c − A·S·s → A·C2 (same cofactor A and coefficient)."""
    terms = []
    for t in e.args:
        m = _monomial(t)
        if m is None:
            return None
        terms.append(m)
    index = {}
    for i, (k, p) in enumerate(terms):
        index.setdefault(_key(p), []).append(i)
    used = set()
    out = []
    for i, (k, p) in enumerate(terms):
        if i in used:
            continue
        for (x, y, u, v, target, sign) in ((S, c, C, s, S2, 1), (C, c, S, s, C2, -1)):
            if p.get(x, 0) < 1 or p.get(y, 0) < 1:
                continue
            rest = dict(p)
            rest[x] -= 1
            rest[y] -= 1
            partner = dict(rest)
            partner[u] = partner.get(u, 0) + 1
            partner[v] = partner.get(v, 0) + 1
            j = next((j for j in index.get(_key(partner), [])
                      if j not in used and j != i and terms[j][0] == sign * k), None)
            if j is not None:
                used.update((i, j))
                out.append(k * target * se.Mul(*[b ** n for b, n in rest.items() if n]))
                break
    out += [k * se.Mul(*[b ** n for b, n in p.items() if n])
            for i, (k, p) in enumerate(terms) if i not in used]
    if len(used) == 0:
        return None
    return se.Add(*out)
