"""Two algebras of 3-vectors over named definitions, for one recursion written once.

The kinematic and force recursions (:mod:`anadyn.kinematics.quasi`,
:mod:`anadyn.dynamics.joint_forces`) are written against the small interface below, and run
over either algebra:

* :class:`PlainAlgebra` — a value is a 3-tuple of expressions; velocity- and acceleration-level
  components are named definitions (quasi-velocities ω_i^ξ, quasi-accelerations ω̇_i^ξ, …).
  This gives the paper's first form, and h with quasi-velocities.
* :class:`ChannelAlgebra` — a value is linear in q̈ and quadratic in q̇ and is kept as its
  *channels*: ``{(ddq_k,): v, (dq_k, dq_l): v, (): v}`` with configuration-level coefficient
  vectors v.  The channel (ddq_k,) of Q_j is H_jk; the channel (dq_k, dq_l) is the coefficient
  of q̇_k q̇_l in h_j.  So H, and h in generalized velocities, come out of the same recursion
  without expanding anything.

Configuration quantities (rotation entries, axes, offsets, inertia) are plain tuples of
expressions in both algebras.
"""
from __future__ import annotations

from typing import Callable

import symengine as se

from anadyn.symbolic.compact import name_param
from anadyn.symbolic.defs import PARAM, Defs
from anadyn.symbolic.trig import simplify, simplify_renamed

ZERO = se.Integer(0)
_TEMPLATES = "templates"        # the key of the templates' choices in a shared cache
_HOLDER_OF: dict = {}           # (stem, places) → the templates' symbol (ChannelAlgebra._holder)
_HOLDERS: set = set()           # those symbols


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


class Factored(tuple):
    """A 3×3 matrix M = A·B (its rows, the entries of the product) that keeps its factors:
    M v = A (B v) and Mᵀ v = Bᵀ (Aᵀ v) are written with them (the rotation B_j Rz(q_j + θ_j)
    of a turned frame, :func:`~anadyn.kinematics.frames.build_frames`: 8 products, not 12)."""

    factors: tuple

    def __new__(cls, A, B):
        rows = tuple(tuple(se.expand(sum(A[r][m] * B[m][k] for m in range(3))) for k in range(3))
                     for r in range(3))
        self = super().__new__(cls, rows)
        self.factors = (A, B)
        return self


def _mat(M, v):
    if isinstance(M, Factored):
        A, B = M.factors
        return _mat(A, _mat(B, v))
    return tuple(M[r][0] * v[0] + M[r][1] * v[1] + M[r][2] * v[2] for r in range(3))


def _matT(M, v):
    if isinstance(M, Factored):
        A, B = M.factors
        return _matT(B, _matT(A, v))
    return tuple(M[0][r] * v[0] + M[1][r] * v[1] + M[2][r] * v[2] for r in range(3))


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _vadd(*vs):
    return tuple(se.Add(*[v[r] for v in vs]) for r in range(3))


def _slowness(defs: Defs):
    """``is_slow(s)``: whether symbol ``s`` is of parameter level in ``defs``, each known
    symbol's answer kept after its first question (a symbol's level never changes: the
    definitions only grow); flagged ``memoised`` for :func:`~anadyn.symbolic.trig.simplify`."""
    known: dict = {}

    def slow(s) -> bool:
        r = known.get(s)
        if r is None:
            lv = defs.known_level(s)
            if lv is None:                # not a symbol of ``defs`` (yet): not kept
                return defs.level(s) == PARAM
            r = known[s] = lv == PARAM
        return r

    slow.memoised = True
    slow.cost_memo = {}
    return slow


class _Base:
    def __init__(self, defs: Defs, pairs, tag: str = ""):
        self.defs = defs
        self.pairs = pairs
        self.tag = tag
        self._is_slow = _slowness(defs)

    def _name_coeff(self, e):
        return name_param(self.defs, e)

    def simp(self, e):
        """``e`` in its cheapest equivalent form (:func:`~anadyn.symbolic.trig.simplify`:
        s² + c² = 1, parameter groups named), through the derivation's memo when one is bound."""
        memo = self.defs.memo
        if memo is not None:
            return memo.simplify(e, self.pairs, self._is_slow, self._name_coeff)
        return simplify(e, self.pairs, self._is_slow, self._name_coeff,
                        cache=self.defs.simplify_cache)

    def define(self, name, e, kind, channel=None):
        """Simplify ``e`` and name it ``name`` (of ``kind``) in the definitions; a parameter-only
        result becomes a named parameter group instead
        (:func:`~anadyn.symbolic.compact.name_param`).  ``channel``: the channel ``e`` is a
        coefficient of (:class:`ChannelAlgebra`)."""
        e = self.simp(e) if channel is None else self.simp(e, channel)
        level = self.defs.level(e)
        if level == PARAM:
            return name_param(self.defs, e)
        return self.defs.define(name, e, kind, level=level)


class PlainAlgebra(_Base):
    """Values are 3-tuples of expressions."""

    def zero(self):
        """The zero vector (0, 0, 0)."""
        return (ZERO, ZERO, ZERO)

    def const(self, c):
        """A configuration-level vector c as a value (its components sympified)."""
        return tuple(se.sympify(x) for x in c)

    def add(self, *vs):
        """The sum v_1 + v_2 + … of values."""
        return _vadd(*vs)

    def mat(self, M, v):
        """The matrix product M·v (M a 3×3 configuration matrix, e.g. D_{j+1} F_{j+1})."""
        return _mat(M, v)

    def matT(self, M, v):
        """The transposed product Mᵀ·v (e.g. D_iᵀ ω_{i−1}: frame i−1 → frame i)."""
        return _matT(M, v)

    def cross(self, u, v):
        """The cross product u × v."""
        return _cross(u, v)

    ccross = cross      # config × value
    crossc = cross      # value × config

    def scale(self, v, e):
        """The scalar multiple e·v (e a configuration expression)."""
        return tuple(e * x for x in v)

    def var(self, c, sym):
        """The vector c·s of a configuration vector c times a joint variable s (a_i q̈_i)."""
        return tuple(x * sym for x in c)

    def mulvar(self, v, sym):
        """The value v times a joint variable s (v·q̇_i)."""
        return tuple(x * sym for x in v)

    def dot(self, c, v):
        """The scalar product c·v of a configuration vector c with a value v (a_j·M_j)."""
        return _dot(c, v)

    def sadd(self, *ss):
        """The sum of scalar values s_1 + s_2 + …."""
        return se.Add(*ss)

    def sscale(self, s, e):
        """The scalar value s times the configuration expression e."""
        return e * s

    def name(self, v, base: str, kind: str):
        """The value v with each component simplified and named ``{base}{x|y|z}{tag}`` (of
        ``kind``), e.g. ``w5x`` for ω_5^x."""
        return tuple(self.define(f"{base}{ax}{self.tag}", x, kind) for ax, x in zip("xyz", v))

    def name_scalar(self, s, base: str, kind: str):
        """The scalar value s simplified and named ``{base}{tag}``."""
        return self.define(base + self.tag, s, kind)


def _key(*syms) -> tuple:
    return tuple(sorted(syms, key=lambda s: (len(str(s)), str(s))))


def _tag(key) -> str:
    return "_" + "".join(str(s).replace("ddq", "a").replace("dq", "d") for s in key) if key else ""


class ChannelAlgebra(_Base):
    """Values are dicts ``monomial → 3-tuple`` of configuration expressions.

    A coefficient is simplified through its template (:func:`~anadyn.symbolic.trig.
    simplify_renamed`): the coefficients named here for a channel κ (``F3x_d1d2`` for κ =
    (q̇_1, q̇_2)) are renamed, in a coefficient of a channel μ ⊇ κ, after their name's stem and
    the places of κ's variables in μ (a dummy ``F3x_0.1``), so that the same recursion step in
    another pair of joints is one template — where the model's numbers are exact
    (:func:`has_float`)."""

    def __init__(self, defs: Defs, pairs, tag: str = "", exact: bool = False):
        super().__init__(defs, pairs, tag)
        #: whether no number of the recursion is a floating-point one (the caller's promise)
        self.exact = exact
        self._named: dict = {}          # a symbol named here → (its stem, its channel)
        self._claimed: set = set()      # the (stem, channel) pairs of those symbols
        holders, slow = _HOLDERS, self._is_slow
        self._trig = {x for p in pairs for x in p}

        def template_slow(s) -> bool:
            return False if s in holders else slow(s)

        template_slow.memoised = True
        template_slow.cost_memo = {}
        self._template_slow = template_slow
        # the choices by template: in the derivation's shared cache, one dict per pairs
        cache = defs.simplify_cache
        self._templates = {} if cache is None or not exact else \
            cache.setdefault((_TEMPLATES, tuple(pairs)), {})

    def simp(self, e, channel=None):
        """``e`` in its cheapest equivalent form (:meth:`_Base.simp`); with ``channel`` (the
        channel's monomial, a tuple of joint variables), through its template where the numbers
        are exact and no memo of the derivation is bound."""
        if channel is None or not self.exact or self.defs.memo is not None:
            return super().simp(e)
        e = se.sympify(e)
        if e.is_Atom:
            return e
        place: dict = {}
        for x in channel:
            if x not in place:
                place[x] = len(place)
        ren = {}
        slow = []
        named, is_slow = self._named, self._is_slow
        for s in e.free_symbols:
            r = named.get(s)
            if r is None:
                if is_slow(s):
                    slow.append(s)
                continue
            stem, kappa = r
            places = []
            for x in kappa:
                p = place.get(x)
                if p is None:
                    break
                places.append(p)
            else:
                ren[s] = self._holder(stem, tuple(places))
        if not ren:
            return super().simp(e)
        return simplify_renamed(e, ren, frozenset(slow), self.pairs, is_slow,
                                self._template_slow, self._name_coeff, cache=self._templates)

    @staticmethod
    def _holder(stem: str, places: tuple):
        """The template's symbol for the coefficient ``stem`` of the channel whose variables
        are at ``places`` of the channel at hand: a dummy, equal to no symbol of a derivation,
        the same one for every channel algebra (their templates are shared)."""
        k = (stem, places)
        h = _HOLDER_OF.get(k)
        if h is None:
            h = _HOLDER_OF[k] = se.Dummy(f"{stem}_{'.'.join(map(str, places))}")
            _HOLDERS.add(h)
        return h

    def _record(self, sym, stem: str, channel) -> None:
        """Keep ``sym`` (just named for ``channel``) as the coefficient ``stem`` of that channel
        for the templates: only a symbol of configuration level or above, of no pair, not kept
        already, and the first one for (stem, channel) (the renaming stays one-to-one); none
        where the numbers are not exact (no template is made)."""
        if not self.exact or not sym.is_Symbol or sym in self._named or sym in self._trig \
                or (stem, channel) in self._claimed or self._is_slow(sym):
            return
        self._named[sym] = (stem, channel)
        self._claimed.add((stem, channel))

    def zero(self):
        """The zero value (no channels)."""
        return {}

    def const(self, c):
        """A configuration-level vector c as the value {(): c} (no channel for c = 0)."""
        c = tuple(se.sympify(x) for x in c)
        return {(): c} if any(x != 0 for x in c) else {}

    def add(self, *vs):
        """The sum v_1 + v_2 + …, channel by channel."""
        out: dict = {}
        for v in vs:
            for k, x in v.items():
                out[k] = _vadd(out[k], x) if k in out else x
        return out

    def _map(self, v, f: Callable):
        return {k: f(x) for k, x in v.items()}

    def mat(self, M, v):
        """The matrix product M·v, channel by channel."""
        return self._map(v, lambda x: _mat(M, x))

    def matT(self, M, v):
        """The transposed product Mᵀ·v, channel by channel."""
        return self._map(v, lambda x: _matT(M, x))

    def cross(self, u, v):
        """The cross product u × v of two values: the channels multiply, (μ) × (ν) → (μν) (e.g.
        ω × (ω × R) gives the channels (q̇_k, q̇_l))."""
        out: dict = {}
        for ku, xu in u.items():
            for kv, xv in v.items():
                k = _key(*ku, *kv)
                c = _cross(xu, xv)
                out[k] = _vadd(out[k], c) if k in out else c
        return out

    def ccross(self, c, v):
        """The cross product c × v of a configuration vector c with a value v."""
        return self._map(v, lambda x: _cross(c, x))

    def crossc(self, v, c):
        """The cross product v × c of a value v with a configuration vector c."""
        return self._map(v, lambda x: _cross(x, c))

    def scale(self, v, e):
        """The scalar multiple e·v (e a configuration expression), channel by channel."""
        return self._map(v, lambda x: tuple(e * y for y in x))

    def var(self, c, sym):
        """The value c·s as the single channel {(s,): c} (a_i q̈_i → channel q̈_i)."""
        c = tuple(se.sympify(x) for x in c)
        return {(sym,): c} if any(x != 0 for x in c) else {}

    def mulvar(self, v, sym):
        """The value v times a joint variable s: every channel μ moves to μs."""
        return {_key(*k, sym): x for k, x in v.items()}

    def dot(self, c, v):
        """The scalar product c·v, channel by channel (a_j·M_j)."""
        return {k: _dot(c, x) for k, x in v.items()}

    def sadd(self, *ss):
        """The sum of scalar values, channel by channel."""
        out: dict = {}
        for s in ss:
            for k, x in s.items():
                out[k] = out.get(k, ZERO) + x
        return out

    def sscale(self, s, e):
        """The scalar value s times the configuration expression e, channel by channel."""
        return {k: e * x for k, x in s.items()}

    def name(self, v, base: str, kind: str):
        """The value v with every component of every channel simplified and named
        ``{base}{x|y|z}_{channel}`` (e.g. ``F3x_d1d2``); channels that vanish are dropped."""
        out = {}
        for k in sorted(v, key=lambda k: [str(s) for s in k]):
            tag = _tag(k)
            x = []
            for ax, y in zip("xyz", v[k]):
                z = self.define(f"{base}{ax}{tag}", y, kind, k)
                self._record(z, f"{base}{ax}", k)
                x.append(z)
            if any(y != 0 for y in x):
                out[k] = tuple(x)
        return out

    def name_scalar(self, s, base: str, kind: str):
        """The scalar value s with every channel simplified and named ``{base}_{channel}``;
        vanishing channels are dropped."""
        out = {}
        for k in sorted(s, key=lambda k: [str(x) for x in k]):
            y = self.define(f"{base}{_tag(k)}", s[k], kind, k)
            self._record(y, base, k)
            if y != 0:
                out[k] = y
        return out


def has_float(*values) -> bool:
    """Whether a floating-point number is in any of ``values`` (expressions, or nested tuples
    and lists of them, e.g. the rows of a rotation; None is skipped)."""
    stack = list(values)
    while stack:
        x = stack.pop()
        if isinstance(x, (tuple, list)):
            stack.extend(x)
            continue
        if x is None:
            continue
        x = se.sympify(x)
        if x.is_Number:
            if not isinstance(x, (se.Integer, se.Rational)):
                return True
        elif not x.is_Atom:
            stack.extend(x.args)
    return False
