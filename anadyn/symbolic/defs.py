"""Named definitions: the shared subexpressions of a derivation.

Every intermediate quantity the paper names (s_j, c_j, ω_i^ξ, ω̇_i^ξ, direction cosines, **m**_j,
…) becomes a :class:`Definition` ``name = expr`` whose ``expr`` refers only to parameters, joint
variables and earlier definitions.  :meth:`Defs.define` shares identical right-hand sides
(hash-consing), never names a trivial expression (a number, a symbol, ±symbol), and files each
definition under a *level* — the slowest-changing input it depends on:

=====  ============  ================================================
level  name          depends on
=====  ============  ================================================
0      param         model parameters only (computed once per model)
1      config        the joint coordinates q
2      velocity      also q̇
3      acceleration  also q̈
=====  ============  ================================================
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

import symengine as se

from anadyn.symbolic.notation import latex_name

PARAM, CONFIG, VELOCITY, ACCEL = 0, 1, 2, 3
LEVEL_NAMES = ("param", "config", "velocity", "acceleration")


@dataclass(frozen=True)
class Definition:
    """One named definition ``name = expr`` of a derivation: its symbol, right-hand side
    (parameters, joint variables and earlier definitions only), level (param, config,
    velocity, acceleration), kind (``trig``, ``omega``, ``dc``, ``moment``, …) and LaTeX name."""

    name: str
    symbol: se.Symbol
    expr: se.Basic
    level: int
    kind: str          # what the quantity is: "trig", "omega", "dc", "moment", …
    latex: str


def is_trivial(e: se.Basic) -> bool:
    """A number, a symbol, or a number times a symbol: never worth a name."""
    if e.is_Number or e.is_Symbol or e.is_Atom:
        return True
    if e.is_Mul and len(e.args) == 2:
        a, b = e.args
        return (a.is_Number and b.is_Symbol) or (b.is_Number and a.is_Symbol)
    return False


class Defs:
    """An ordered, append-only set of named definitions (topologically sorted by construction)."""

    def __init__(self, levels: dict[se.Symbol, int], taken: Iterable[str] = ()):
        self._levels = dict(levels)         # primitive symbols → level
        self._lv = dict(self._levels)       # every known symbol (primitive or defined) → level
        self._pos: dict[se.Symbol, int] = {}  # defined symbol → its place in _items
        self._items: list[Definition] = []
        self._by_symbol: dict[se.Symbol, Definition] = {}
        self._by_expr: dict[se.Basic, se.Symbol] = {}
        self._taken = set(taken) | {str(s) for s in levels}
        self._inline_memo: dict[se.Basic, se.Basic] = {}
        # the derivation's cache of simplifications (anadyn.dynamics.reuse), or None
        self.memo = None
        # the choices of simplify shared by the derivations of one run (symbolic.trig), or None
        self.simplify_cache = None
        self._sealed = False

    def seal(self) -> None:
        """Refuse every further definition: the derivation that built these is finished."""
        self._sealed = True

    @property
    def sealed(self) -> bool:
        """Whether :meth:`seal` was called (no further definition is accepted)."""
        return self._sealed

    def child(self) -> "Defs":
        """A new, open layer over these definitions: it sees every one of them (the same names,
        shared by hash-consing) and adds its own, leaving this one untouched — what the extras
        (energy, reactions, …) of a sealed derivation are built in."""
        c = Defs.__new__(Defs)
        c._levels = self._levels
        c._lv = dict(self._lv)
        c._pos = dict(self._pos)
        c._items = list(self._items)
        c._by_symbol = dict(self._by_symbol)
        c._by_expr = dict(self._by_expr)
        c._taken = set(self._taken)
        c._inline_memo = dict(self._inline_memo)
        c.memo = None
        c.simplify_cache = None
        c._sealed = False
        return c

    def __getstate__(self):
        # the memo of inlined expressions and the reuse binding are working state, not results
        state = dict(self.__dict__)
        state["_inline_memo"] = {}
        state["memo"] = None
        state.pop("_lv", None)        # rebuilt from the levels and the definitions
        state.pop("_pos", None)
        state.pop("simplify_cache", None)
        state["_taken"] = sorted(self._taken)   # a set's order depends on the hash seed
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._taken = set(self._taken)
        self.simplify_cache = None
        self._lv = dict(self._levels)
        self._lv.update((d.symbol, d.level) for d in self._items)
        self._pos = {d.symbol: i for i, d in enumerate(self._items)}

    # -- building -----------------------------------------------------------------------------
    def level(self, e: se.Basic) -> int:
        """The level of an expression: the highest level of the symbols it contains."""
        known = self._lv
        try:
            return known[e]           # a primitive symbol or a defined name
        except (KeyError, TypeError):
            pass
        return max([known.get(s, PARAM) for s in se.sympify(e).free_symbols], default=PARAM)

    def known_level(self, s) -> int | None:
        """The level of ``s`` if it is a primitive symbol or a defined name here, else None
        (such a level never changes: the definitions only grow)."""
        return self._lv.get(s)

    def fresh(self, name: str) -> str:
        """``name`` or, if a parameter or earlier definition has it, ``name_2``, ``name_3``, …"""
        if name not in self._taken:
            return name
        k = 2
        while f"{name}_{k}" in self._taken:
            k += 1
        return f"{name}_{k}"

    def define(self, name: str, expr, kind: str = "", latex: str | None = None,
               level: int | None = None) -> se.Basic:
        """Name ``expr`` (or return it as is when trivial, or the existing name of an equal one);
        ``level``: ``self.level(expr)`` where the caller has it already."""
        expr = se.sympify(expr)
        if is_trivial(expr):
            return expr
        sym = self._by_expr.get(expr)
        if sym is None and self._sealed:
            neg = self._by_expr.get(-expr)
            if neg is not None:
                return -neg
            raise RuntimeError(f"the definitions are sealed: cannot define {name} = {expr} "
                               "(build extras on defs.child())")
        if sym is not None:
            return sym
        neg = self._by_expr.get(-expr)
        if neg is not None:
            return -neg
        name = self.fresh(name)
        self._taken.add(name)
        sym = se.Symbol(name)
        d = Definition(name, sym, expr, self.level(expr) if level is None else level, kind,
                       latex or latex_name(name))
        self._pos[sym] = len(self._items)
        self._items.append(d)
        self._by_symbol[sym] = d
        self._lv[sym] = d.level
        self._by_expr[expr] = sym
        return sym

    def define_vec(self, base: str, vec, kind: str = "", suffixes: str = "xyz"):
        """The components of ``vec`` named ``{base}{x|y|z}`` (``suffixes``), each by
        :meth:`define`."""
        return tuple(self.define(f"{base}{s}", v, kind) for s, v in zip(suffixes, vec))

    # -- reading ------------------------------------------------------------------------------
    def __iter__(self):
        return iter(self._items)

    def __len__(self):
        return len(self._items)

    def get(self, sym) -> Definition | None:
        """The definition of ``sym``, or None if ``sym`` is not a defined name."""
        return self._by_symbol.get(sym)

    def is_defined(self, sym) -> bool:
        """Whether ``sym`` is the name of a definition here."""
        return sym in self._by_symbol

    def closure(self, exprs: Iterable) -> list[Definition]:
        """The definitions ``exprs`` need, directly or through other definitions, in order."""
        need: set = set()
        stack = [s for e in exprs for s in se.sympify(e).free_symbols]
        while stack:
            s = stack.pop()
            if s in need or s not in self._by_symbol:
                continue
            need.add(s)
            stack.extend(self._by_symbol[s].expr.free_symbols)
        items, pos = self._items, self._pos
        return [items[i] for i in sorted([pos[s] for s in need])]

    def inline(self, expr, max_level: int | None = None, keep: Iterable = ()) -> se.Basic:
        """``expr`` with definitions substituted back, recursively.

        With ``max_level`` only definitions of that level or above are substituted (so config
        definitions stay as atoms when inlining velocity ones); symbols in ``keep`` stay.
        """
        expr = se.sympify(expr)
        keep = set(keep)
        memo = self._inline_memo if (max_level is None and not keep) else {}
        sub = {}
        for s in expr.free_symbols:
            d = self._by_symbol.get(s)
            if d is None or s in keep or (max_level is not None and d.level < max_level):
                continue
            if s not in memo:
                memo[s] = self.inline(d.expr, max_level, keep)
            sub[s] = memo[s]
        return expr.xreplace(sub) if sub else expr


def grouped(closure: list[Definition], kinds) -> list[tuple[str, bool, list[Definition]]]:
    """``closure`` (in dependency order) as (kind, continued, definitions) groups for printing:
    the kinds in the order of ``kinds`` (the empty kind gathers the rest), each definition in
    the first group after everything it uses, so that the groups read in dependency order.  A
    kind reappears, ``continued``, when one of its definitions uses a later kind (UR5's s234 =
    c4 s23 + s4 z3z is a sine that needs the direction cosine z3z)."""
    known = set(kinds)
    order = list(kinds) + [""] if "" not in known else list(kinds)
    names = {d.symbol for d in closure}
    pending = list(closure)
    done: set = set()
    seen: set = set()
    out = []
    while pending:
        progressed = False
        for kind in order:
            group = []
            rest = []
            for d in pending:
                k = d.kind if d.kind in known else ""
                deps = d.expr.free_symbols & names
                if k == kind and deps <= done | {x.symbol for x in group}:
                    group.append(d)
                else:
                    rest.append(d)
            if group:
                out.append((kind, kind in seen, group))
                seen.add(kind)
                done |= {d.symbol for d in group}
                pending = rest
                progressed = True
        if not progressed:           # cannot happen for a closure in dependency order
            out.append(("", True, pending))
            break
    return out
