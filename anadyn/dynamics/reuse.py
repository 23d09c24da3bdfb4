"""Reuse of derived formulas across manipulators and runs (the paper's §3: Example 2 reuses the
formulas of Example 1's bodies 3–6, with q_3 replaced by q_13 = q_1 + q_3).

What is reused
--------------
A derivation spends its time in two pure steps: choosing the cheapest form of each new named
quantity (:func:`anadyn.symbolic.trig.simplify_core`) and writing the equations out
(:meth:`anadyn.symbolic.compact.Compactor.core`).  Both treat every symbol as an atom known
only by its level (parameter, configuration, velocity, acceleration) and, for s_j and c_j, by
its pair — so a result found for one expression holds, renamed, for every expression of the
same shape.  This module keeps those results on disk and replays them inside an otherwise
ordinary derivation: every definition is still made by the same code in the same order, only
the search among forms is skipped.  The equations are therefore *byte-identical* to those of a
fresh derivation (tested: the text of the three forms and the generated C), whatever was cached.

The canonical form (how one subsystem is recognised in another robot)
--------------------------------------------------------------------
Expressions are written with every symbol replaced by a token that says what it *is*, not what
it is called:

* joint variables and s_j, c_j by their joint index (``q#5``, ``s#5``);
* the quasi-velocities, quasi-accelerations and pole accelerations of frame i by their role
  (``w#5.x``: the component ω_5^x).  These are the subsystem's *inputs*: the motion of the frame
  it hangs from.  Their values depend on the bodies before it, but the formulas after them do
  not — they use the named quantity, never its value;
* when bodies 1..k−1 are all prismatic and joint k turns about +x, +y or +z, ω_k is q̇_k
  itself: q̇_k and q̈_k get the tokens of ω_k and ω̇_k.  So the formulas of a subsystem on a
  translating carriage (Fig. 1) are those of the same subsystem on a turning column (Fig. 2)
  with q̇_3 → ω_3^y = q̇_1 + q̇_3 — the paper's substitution q_3 → q_13, exactly;
* every other named quantity by a hash of its own canonical expression (a Merkle hash), and a
  model parameter by its name, a number exactly (floats in hex).

Indices are then shifted so that the smallest one is 0 (the *index shift*: body 5 of one robot
is body 3 of another).  Two expressions with the same canonical form differ only by a renaming
that keeps levels and (s, c) pairs, so the cached choice, renamed back, is exactly the choice a
fresh computation would make.  Whatever cannot be put in that form (an unknown function, a
clash of tokens) is simply computed.

Floating-point numbers are the exception: a sum of floats depends on the order in which
SymEngine happens to add them, and that order follows the names of the symbols.  An expression
with a float is therefore kept under its *exact* text (actual names, SymEngine's own order of
arguments) and with the whole robot (bodies 1..N): a later run of the same robot reuses it,
another robot computes it.

Subsystems and their keys
-------------------------
A cached result belongs to the tail subsystem "body k and all after it" whose smallest index it
mentions.  Results are stored per subsystem, in one file per *subsystem key*: a hash of the
kinematic and inertial scheme of pairs and bodies k..N (joint types, axes, pitches, offsets,
masses, first moments, inertia tensors; parameters by name, numbers exactly).  A derivation
loads the files of all its tails; a tail that differs in one axis or one inertia term has
another key and is not loaded (its smaller tails still are).  Each result is, besides, stored
under the hash of its full canonical expression, so nothing is ever used for an expression it
was not computed for.

The cache
---------
``~/.cache/anadyn`` unless ``ANADYN_CACHE_DIR`` (or ``XDG_CACHE_HOME``) or an argument says
otherwise; below it one folder per format and fingerprint of the code whose results are kept
(a change of those files, or of SymEngine, starts a new folder).  Files are JSON, written
through a temporary file and ``os.replace`` under an exclusive lock (merge, never overwrite), so
concurrent derivations neither corrupt nor lose each other's results; a reader never locks.
Nothing in a cache file is ever evaluated: expressions are rebuilt from a small grammar.
"""
from __future__ import annotations

import hashlib
import json
import os
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import symengine as se

from anadyn.symbolic.canonical import add as canonical_add, mul as canonical_mul, \
    text as canonical_text
from anadyn.symbolic.defs import ACCEL, PARAM, VELOCITY, Defs
from anadyn.symbolic.trig import simplify, simplify_core, simplify_finish

FORMAT = 1
_MOTION = re.compile(r"^(w|dw|ddr)(\d+)([xyz])(h?)(?:_\d+)?$")
_MOTION_KINDS = {"omega", "domega", "acc"}
_JOINT = re.compile(r"^(d{0,2})q(\d+)$")
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_MARK = re.compile(r"#(\d+)")
_FUNCS = {"sin", "cos", "tan", "exp", "log", "asin", "acos", "atan", "sinh", "cosh", "tanh"}
_PARSE = re.compile(r"[+*^]\(|F[a-z]+\(|,|\)|[^(),]+")
_FLOAT = re.compile(r"(?:^|[(,])[fJ]")
_MISS = object()


class Uncacheable(Exception):
    """An expression that cannot be put in canonical form (it is then simply computed)."""


def _hash(text: str, size: int = 16) -> str:
    return hashlib.blake2b(text.encode(), digest_size=size).hexdigest()


def _origin(text: str) -> int:
    marks = _MARK.findall(text)
    return min(map(int, marks)) if marks else 0


def _shift(text: str, by: int) -> str:
    if not by:
        return text
    return _MARK.sub(lambda m: f"#{int(m.group(1)) - by}", text)


# -- the cache location and the code fingerprint ------------------------------------------------
def default_cache_dir() -> Path:
    """``$ANADYN_CACHE_DIR``, else ``$XDG_CACHE_HOME/anadyn``, else ``~/.cache/anadyn``."""
    from anadyn.files import default_cache_root

    return default_cache_root()


_FINGERPRINT = None


def fingerprint() -> str:
    """A hash of the code whose results are cached (and of SymEngine's version)."""
    global _FINGERPRINT
    if _FINGERPRINT is None:
        from anadyn.symbolic import canonical, compact, defs, ops, trig

        h = hashlib.blake2b(digest_size=16)
        h.update(f"{FORMAT}|{se.__version__}|".encode())
        for mod in (trig, ops, compact, canonical, defs, sys.modules[__name__]):
            h.update(Path(mod.__file__).read_bytes())
        _FINGERPRINT = h.hexdigest()
    return _FINGERPRINT


# -- canonical text of expressions ----------------------------------------------------------------
def _number(e) -> str:
    if e.is_Integer:
        return f"i{int(e)}"
    if e.is_Rational:
        p, q = e.get_num_den()
        return f"r{int(p)}/{int(q)}"
    if type(e).__name__ == "RealDouble":
        return "f" + float(e).hex()
    raise Uncacheable(f"number {e!r}")


def _atom_number(e) -> str | None:
    if e.is_Number:
        return _number(e)
    if e == se.pi:
        return "Kpi"
    if e == se.E:
        return "KE"
    return None


def encode(e, token, memo: dict | None) -> str:
    """The canonical text of ``e`` with every symbol written as ``token(symbol)``; arguments of
    sums and products sorted, so that equal expressions have equal texts.  ``memo=None``: the
    arguments in SymEngine's own order instead (the text then also records how ``e`` is laid
    out, which floating-point arithmetic depends on)."""
    if memo is None:
        return _encode_ordered(e, token)
    r = memo.get(e)
    if r is not None:
        return r
    if e.is_Symbol:
        r = token(e)
    elif e.is_Atom:
        r = _atom_number(e)
        if r is None:
            raise Uncacheable(f"atom {e!r}")
    elif e.is_Add:
        r = "+(" + ",".join(sorted(encode(a, token, memo) for a in e.args)) + ")"
    elif e.is_Mul:
        r = "*(" + ",".join(sorted(encode(a, token, memo) for a in e.args)) + ")"
    elif e.is_Pow:
        b, x = e.args
        r = "^(" + encode(b, token, memo) + "," + encode(x, token, memo) + ")"
    elif e.is_Function and type(e).__name__ in _FUNCS:
        r = "F" + type(e).__name__ + "(" + ",".join(encode(a, token, memo) for a in e.args) + ")"
    else:
        raise Uncacheable(f"{type(e).__name__} {e!r}")
    memo[e] = r
    return r


def _encode_ordered(e, token) -> str:
    if e.is_Symbol:
        return token(e)
    if e.is_Atom:
        r = _atom_number(e)
        if r is None:
            raise Uncacheable(f"atom {e!r}")
        return r
    if e.is_Add or e.is_Mul or e.is_Pow:
        op = "+" if e.is_Add else "*" if e.is_Mul else "^"
    elif e.is_Function and type(e).__name__ in _FUNCS:
        op = "F" + type(e).__name__
    else:
        raise Uncacheable(f"{type(e).__name__} {e!r}")
    return op + "(" + ",".join(_encode_ordered(a, token) for a in e.args) + ")"


def _inexact(text: str) -> bool:
    """Whether a canonical text has a floating-point number (or stands for a chain with one)."""
    return bool(_FLOAT.search(text))


def decode(text: str, symbol) -> se.Basic:
    """The expression of a canonical text (``symbol(token)`` gives each symbol back), built as
    :func:`anadyn.symbolic.canonical.canonical` builds it."""
    stack: list = [[]]
    ops: list = []
    texts: dict = {}            # order texts of the built parts (canonical order)
    leaves: dict = {}
    for t in _PARSE.findall(text):
        if t[-1] == "(":
            ops.append(t[:-1])
            stack.append([])
        elif t == ",":
            continue
        elif t == ")":
            args = stack.pop()
            op = ops.pop()
            if op == "+":
                v = canonical_add(args, texts)
            elif op == "*":
                v = canonical_mul(args, texts)
            elif op == "^":
                v = se.Pow(*args)
            elif op[1:] in _FUNCS:
                v = getattr(se, op[1:])(*args)
            else:
                raise ValueError(f"unknown operation {op!r}")
            stack[-1].append(v)
        else:
            v = leaves.get(t)
            if v is None:
                v = leaves[t] = _leaf(t, symbol)
            stack[-1].append(v)
    if ops or len(stack) != 1 or len(stack[0]) != 1:
        raise ValueError("malformed canonical text")
    return stack[0][0]


def _leaf(t: str, symbol):
    c = t[0]
    if c == "i":
        return se.Integer(int(t[1:]))
    if c == "r":
        p, q = t[1:].split("/")
        return se.Rational(int(p), int(q))
    if c == "f":
        return se.RealDouble(float.fromhex(t[1:]))
    if t == "Kpi":
        return se.pi
    if t == "KE":
        return se.E
    return symbol(t)


def scheme(model, k: int) -> list[str]:
    """The kinematic and inertial scheme of pairs and bodies k..N, one line per body: joint type,
    axis, pitch, offset, mass, first moment, inertia (parameters by name, numbers exactly)."""
    memo: dict = {}

    def enc(v):
        return canonical_text(se.sympify(v), memo)

    lines = []
    for b in model.bodies[k - 1:]:
        j = b.joint
        lines.append(" ".join([
            j.type.name, "axis", "[" + ",".join(enc(x) for x in j.axis) + "]",
            "pitch", enc(j.pitch if j.pitch is not None else 0),
            "offset", "[" + ",".join(enc(x) for x in b.offset) + "]",
            "mass", enc(b.mass),
            "moment", "[" + ",".join(enc(x) for x in b.first_moment) + "]",
            "inertia", "[" + ",".join(enc(x) for row in b.inertia for x in row) + "]"]))
    return lines


def subsystem_key(model, k: int) -> str:
    """The key of the tail subsystem "body k and all after it" (1 ≤ k ≤ N)."""
    return _hash(f"{FORMAT}|" + "\n".join(scheme(model, k)), 16)


# -- the on-disk store ----------------------------------------------------------------------------
class _Lock:
    """An exclusive advisory lock on a file (no-op where fcntl is missing)."""

    def __init__(self, path: Path):
        self.path = path
        self.fd = None

    def __enter__(self):
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            import fcntl

            fcntl.flock(self.fd, fcntl.LOCK_EX)
        except ImportError:         # pragma: no cover - not POSIX
            pass
        return self

    def __exit__(self, *exc):
        try:
            import fcntl

            fcntl.flock(self.fd, fcntl.LOCK_UN)
        except ImportError:         # pragma: no cover
            pass
        os.close(self.fd)
        return False


def _read_json(path: Path):
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("format") != FORMAT or \
            not isinstance(data.get("entries"), dict):
        return None
    return data


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` whole or not at all (:func:`anadyn.files.atomic_write`)."""
    from anadyn.files import atomic_write

    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, text)


@dataclass
class _Bucket:
    """The results kept for one subsystem key (one file)."""

    key: str
    found: bool = False          # the file existed when first read
    first: str = ""              # the derivation that stored it first ("telegin-fig1 bodies 3-6")
    entries: int = 0             # results read from the file
    pending: dict = field(default_factory=dict)
    meta: dict = field(default_factory=dict)


class ReuseCache:
    """A cache folder, and the results read from it and computed in this process.

    One object serves any number of derivations (:meth:`bind` attaches one); :meth:`save` merges
    what they computed into the files.  ``write=False`` only reads.
    """

    def __init__(self, cache_dir=None, *, write: bool = True):
        self.base = Path(cache_dir).expanduser() if cache_dir is not None else default_cache_dir()
        self.root = self.base / f"v{FORMAT}-{fingerprint()}"
        self.write = write
        self.entries: dict[str, tuple] = {}     # hash → (value, seconds, bucket key, from disk)
        self.buckets: dict[str, _Bucket] = {}
        self.stored = 0                         # results written by save()
        self.errors: list[str] = []             # files that could not be written

    def path(self, key: str) -> Path:
        """The file that keeps the results of subsystem key ``key``."""
        return self.root / "tails" / key[:2] / f"{key}.json"

    def _load(self, key: str) -> _Bucket:
        b = self.buckets.get(key)
        if b is not None:
            return b
        b = self.buckets[key] = _Bucket(key)
        data = _read_json(self.path(key))
        if data is not None:
            b.found = True
            b.first = str(data.get("first", ""))
            for h, v in data["entries"].items():
                if isinstance(v, list) and len(v) == 2 and isinstance(v[0], str) and \
                        isinstance(v[1], (int, float)):
                    if h not in self.entries:
                        self.entries[h] = (v[0], float(v[1]), key, True)
                    b.entries += 1
        return b

    def bind(self, model, defs: Defs) -> "Memo":
        """The memo of one derivation of ``model`` over ``defs``; reads the files of its tails."""
        keys = [None] + [subsystem_key(model, k) for k in range(1, model.N + 1)]
        for k in range(1, model.N + 1):
            b = self._load(keys[k])
            if not b.meta:
                b.meta = {"first": f"{model.name} bodies {k}-{model.N}",
                          "scheme": scheme(model, k)}
        return Memo(self, model, defs, keys)

    def lookup(self, h: str):
        """The kept entry (value, seconds, bucket key, read from disk) of result hash ``h``, or
        None."""
        return self.entries.get(h)

    def record(self, key: str, h: str, value: str, seconds: float) -> None:
        """Keep a result computed in this process (``value`` for hash ``h``, ``seconds`` to
        compute) under subsystem key ``key``, to be written by :meth:`save`; a hash already known
        is left as it is."""
        if h not in self.entries:
            self.entries[h] = (value, seconds, key, False)
            self.buckets[key].pending[h] = [value, round(seconds, 6)]

    def save(self) -> int:
        """Merge the results computed since the last save into the files (under a lock per
        file, through a temporary file and os.replace); the number of results written."""
        if not self.write:
            return 0
        total = 0
        for key, b in self.buckets.items():
            if not b.pending:
                continue
            path = self.path(key)
            try:
                with _Lock(self.root / "locks" / f"{key}.lock"):
                    data = _read_json(path) or {
                        "format": FORMAT, "fingerprint": fingerprint(), "key": key,
                        "first": b.meta.get("first", ""), "scheme": b.meta.get("scheme", []),
                        "entries": {}}
                    entries = data["entries"]
                    new = {h: v for h, v in b.pending.items() if h not in entries}
                    if new:
                        entries.update(new)
                        write_atomic(path, json.dumps(data, sort_keys=True,
                                                      separators=(",", ":")))
            except OSError as exc:
                self.errors.append(f"{path}: {exc}")
                continue
            total += len(new)
            b.pending = {}
        self.stored += total
        return total

    def clear(self) -> None:
        """Remove this code version's folder of the cache (and forget what was read)."""
        import shutil

        shutil.rmtree(self.root, ignore_errors=True)
        self.entries.clear()
        self.buckets.clear()


# -- the memo of one derivation -------------------------------------------------------------------
class Memo:
    """Canonical forms over one derivation's definitions, and the two cached steps.

    Installed as ``defs.memo``: :class:`~anadyn.symbolic.algebra.PlainAlgebra` (and the channel
    algebra) and :class:`~anadyn.symbolic.compact.Compactor` ask it instead of computing.
    """

    def __init__(self, cache: ReuseCache, model, defs: Defs, keys):
        self.cache = cache
        self.model = model
        self.defs = defs
        self.keys = keys                    # keys[k]: subsystem key of bodies k..N
        N = model.N
        self.reused = [0] * (N + 1)         # results read from the cache files, by origin k
        self.reused_by_key: dict[str, int] = {}
        self.repeated = 0                   # results computed earlier in this process
        self.computed = [0] * (N + 1)       # results computed (and stored), by origin k
        self.direct = 0                     # calls with nothing of a subsystem in them
        self.uncacheable = 0                # expressions without a canonical form
        self.rejected = 0                   # cached results that could not be read back
        self.saved_s = 0.0                  # what the reused results took to compute [s]
        self.compute_s = 0.0                # what this derivation spent computing [s]
        self.total_s = 0.0                  # time inside the memo, computing included [s]
        self._tok: dict = {}                # symbol → token (every definition an atom)
        self._ctok: dict = {}               # (compactor id, symbol) → token
        self._rev: dict = {}                # token → symbol
        self._role_of: dict = {}            # symbol → role token or None
        self._enc: dict = {}                # expression → text (every definition an atom)
        self._cenc: dict = {}               # compactor id → {expression → text}
        self._aliases = self._alias_tokens(model)
        self._trig_done = 0
        self._pairs_ok: dict = {}

    # tokens -------------------------------------------------------------------------------------
    @staticmethod
    def _alias_tokens(model) -> dict:
        """q̇_k → ω_k, q̈_k → ω̇_k for the first turning joint k when the bodies before it only
        translate and its axis is +x, +y or +z (then ω_k = q̇_k e and ω̇_k = q̈_k e exactly)."""
        from anadyn.symbolic.notation import ddq, dq

        for k, b in enumerate(model.bodies, start=1):
            if not b.joint.type.rotates:
                continue
            a = [se.sympify(x) for x in b.joint.axis]
            nz = [i for i in range(3) if a[i] != 0]
            if len(nz) == 1 and a[nz[0]] == 1:
                ax = "xyz"[nz[0]]
                return {dq(k): f"w#{k}.{ax}:{VELOCITY}", ddq(k): f"dw#{k}.{ax}:{ACCEL}"}
            return {}
        return {}

    def _claim(self, sym, tok: str) -> str:
        """``tok`` for ``sym``, unless another symbol has it (tokens are one-to-one)."""
        other = self._rev.get(tok)
        if other is None:
            self._rev[tok] = sym
        elif other != sym:
            raise Uncacheable(f"tokens of {other} and {sym} clash")
        return tok

    def _trig_tokens(self) -> None:
        """Tokens of every s_j, c_j (a result may use the partner its input lacks)."""
        n = len(self.defs)
        if n == self._trig_done:
            return
        for d in self.defs._items[self._trig_done:n]:
            if d.kind == "trig" and d.symbol not in self._tok:
                self._tok[d.symbol] = self._make_token(d.symbol)
        self._trig_done = n

    def _pairs_full(self, pairs) -> bool:
        """Whether ``pairs`` are all the (s_j, c_j) of the derivation (the only case cached)."""
        ok = self._pairs_ok.get(id(pairs))
        if ok is None:
            full = [(d.symbol, d.expr) for d in self.defs if d.kind == "trig"
                    and self._role(d) is not None]
            sines = {str(e.args[0]): s for s, e in full if type(e).__name__ == "sin"}
            cosines = {str(e.args[0]): s for s, e in full if type(e).__name__ == "cos"}
            want = {(sines[q], cosines[q]) for q in sines if q in cosines}
            ok = self._pairs_ok[id(pairs)] = (set(map(tuple, pairs)) == want, pairs)
        return ok[0]

    def token(self, sym) -> str:
        """The canonical token of a symbol, every definition an atom."""
        t = self._tok.get(sym, _MISS)
        if t is _MISS:
            t = self._tok[sym] = self._make_token(sym)
        if t is None:
            raise Uncacheable(f"symbol {sym}")
        return t

    def _make_token(self, sym, deps_done: bool = False):
        try:
            d = self.defs.get(sym)
            if d is not None:
                return self._def_token(d, deps_done)
            alias = self._aliases.get(sym)
            if alias is not None:
                return self._claim(sym, alias)
            name = str(sym)
            m = _JOINT.match(name)
            if m and sym in self.defs._levels:
                return self._claim(sym, f"{m.group(1)}q#{m.group(2)}")
            if not _NAME.match(name):
                return None
            if self.defs._levels.get(sym) == PARAM:
                return self._claim(sym, "p" + name)
            return self._claim(sym, f"x{name}:{self.defs.level(sym)}")
        except Uncacheable:
            return None

    @staticmethod
    def _role(d) -> str | None:
        """The token of s_j, c_j and of the motion of a frame (ω, ω̇, r̈ of the plain and h
        recursions), which stand for themselves; None for a quantity known by its expression."""
        e = d.expr
        if d.kind == "trig" and e.is_Function and type(e).__name__ in ("sin", "cos") \
                and e.args[0].is_Symbol:
            m = _JOINT.match(str(e.args[0]))
            if m and not m.group(1):
                return f"{type(e).__name__[0]}#{m.group(2)}"
        if d.kind in _MOTION_KINDS and d.level >= VELOCITY:
            m = _MOTION.match(d.name)
            if m:
                base, i, ax, tag = m.groups()
                return f"{base}#{i}.{ax}{tag}:{d.level}"
        return None

    def _is_role(self, sym) -> bool:
        r = self._role_of.get(sym, _MISS)
        if r is _MISS:
            d = self.defs.get(sym)
            r = self._role_of[sym] = None if d is None else self._role(d)
        return r is not None

    def _def_token(self, d, deps_done: bool = False) -> str:
        role = self._role(d)
        if role is not None:
            return self._claim(d.symbol, role)
        text = self._encode(d.expr) if deps_done else self._deps_then(d.expr, self._encode)
        o = _origin(text)
        tok = f"D{d.level}{_hash(f'{d.level}|{_shift(text, o)}')}" + (f"#{o}" if o else "")
        return self._claim(d.symbol, tok)

    def _deps_then(self, e, enc):
        """``enc(e)`` after the tokens of the definitions ``e`` rests on are made, deepest first
        (so that long chains of definitions need no deep recursion)."""
        tok = self._tok
        self._ensure(e, lambda s: s in tok,
                     lambda s: tok.__setitem__(s, self._make_token(s, deps_done=True)),
                     lambda s: not self._is_role(s))
        return enc(e)

    def _ensure(self, e, done, make, descend):
        """``make`` every definition under ``e`` that ``descend`` enters and that is not
        ``done``, each after the definitions its own expression uses."""
        get = self.defs.get
        stack = [(s, False) for s in e.free_symbols
                 if not done(s) and get(s) is not None and descend(s)]
        while stack:
            s, expanded = stack.pop()
            if done(s):
                continue
            if expanded:
                make(s)
                continue
            stack.append((s, True))
            for t in get(s).expr.free_symbols:
                if not done(t) and get(t) is not None and descend(t):
                    stack.append((t, False))

    def _encode(self, e) -> str:
        return encode(e, self.token, self._enc)

    # the compactor's tokens: kept quantities are atoms, the others stand for their chain
    def _ctoken(self, comp, sym) -> str:
        t = self._ctok.get((comp._reuse_id, sym), _MISS)
        if t is _MISS:
            t = self._ctok[(comp._reuse_id, sym)] = self._make_ctoken(comp, sym)
        if t is None:
            raise Uncacheable(f"symbol {sym}")
        return t

    def _make_ctoken(self, comp, sym, deps_done: bool = False):
        try:
            d = self.defs.get(sym)
            if d is None or comp._kept(sym):
                return self._deps_then(sym, self.token) if d is not None else self.token(sym)
            text = self._cencode(comp, d.expr, deps_done)
            o = _origin(text)
            tag = "J" if _inexact(text) else "I"     # J: the chain has a float
            return f"{tag}{_hash(_shift(text, o))}" + (f"#{o}" if o else "")
        except Uncacheable:
            return None

    def _cencode(self, comp, e, deps_done: bool = False) -> str:
        cid = comp._reuse_id
        memo = self._cenc.setdefault(cid, {})
        ctok = self._ctok

        def make(s):
            ctok[(cid, s)] = self._make_ctoken(comp, s, deps_done=True)

        if not deps_done:
            self._ensure(e, lambda s: (cid, s) in ctok, make, lambda s: not comp._kept(s))
        return encode(e, lambda s: self._ctoken(comp, s), memo)

    # exact texts (expressions with floats): actual names and SymEngine's order
    def _ntoken(self, sym) -> str:
        name = str(sym)
        if not _NAME.match(name):
            raise Uncacheable(f"symbol name {name!r}")
        return f"n{name}:{self.defs.level(sym)}"

    def _by_name(self, t: str):
        name, _, lvl = t[1:].rpartition(":")
        if t[0] != "n" or not _NAME.match(name):
            raise ValueError(f"unknown token {t!r}")
        sym = se.Symbol(name)
        if str(self.defs.level(sym)) != lvl:
            raise ValueError(f"level of {name} changed")
        return sym

    def _etoken(self, comp, sym) -> str:
        key = ("exact", comp._reuse_id, sym)
        t = self._ctok.get(key, _MISS)
        if t is _MISS:
            try:
                d = self.defs.get(sym)
                if d is None or comp._kept(sym):
                    t = self._ntoken(sym)
                else:
                    t = "X" + _hash(encode(d.expr, lambda x: self._etoken(comp, x), None))
            except Uncacheable:
                t = None
            self._ctok[key] = t
        if t is None:
            raise Uncacheable(f"symbol {sym}")
        return t

    def _exact_ctext(self, comp, e) -> str:
        cid = comp._reuse_id
        ctok = self._ctok

        def make(x):
            self._etoken(comp, x)

        self._ensure(e, lambda x: ("exact", cid, x) in ctok, make, lambda x: not comp._kept(x))
        return encode(e, lambda x: self._etoken(comp, x), None)

    def _symbol(self, origin: int):
        def symbol(t: str):
            if "#" in t:
                t = _shift(t, -origin)
            s = self._rev.get(t)
            if s is None and t[:2] in ("s#", "c#"):
                self._trig_tokens()
                s = self._rev.get(t)
            if s is not None:
                return s
            m = re.match(r"^(d{0,2})q#(\d+)$", t)
            if m:
                return se.Symbol(f"{m.group(1)}q{m.group(2)}")
            if t.startswith("p") and _NAME.match(t[1:]):
                return se.Symbol(t[1:])
            raise ValueError(f"unknown token {t!r}")
        return symbol

    # the cached steps ---------------------------------------------------------------------------
    def _use(self, kind: str, text: str, compute, exact: str | None = None):
        """The result for canonical ``text`` (absolute indices) — or, when ``exact`` is given,
        for that exact text, kept with the whole robot: cached, or ``compute()``."""
        if exact is not None:
            o, bucket, h, symbol = 0, 1, _hash(f"E{kind}|{exact}", 20), self._by_name
        else:
            o = _origin(text)
            if not o:               # nothing of a subsystem in it: computed, not kept
                self.direct += 1
                return compute()
            bucket, h, symbol = o, _hash(f"{kind}|{_shift(text, o)}", 20), self._symbol(o)
        got = self.cache.lookup(h)
        if got is not None:
            value, seconds, key, from_disk = got
            try:
                best = None if value == "=" else decode(value, symbol)
            except Exception:       # a damaged entry: computed again
                best = _MISS
                self.rejected += 1
            if best is not _MISS:
                if from_disk:
                    self.reused[bucket] += 1
                    self.reused_by_key[key] = self.reused_by_key.get(key, 0) + 1
                    self.saved_s += seconds
                else:
                    self.repeated += 1
                return best
        t = time.perf_counter()
        best = compute()
        dt = time.perf_counter() - t
        self.compute_s += dt
        self.computed[bucket] += 1
        try:
            if best is None:
                value = "="
            elif exact is not None:
                value = encode(best, self._ntoken, {})
            else:
                self._trig_tokens()
                value = _shift(self._encode(best), o)
        except Uncacheable:
            return best
        self.cache.record(self.keys[bucket], h, value, dt)
        return best

    def simplify(self, e, pairs, is_slow, name_coeff):
        """:func:`~anadyn.symbolic.trig.simplify` with its search among forms cached (the
        caller's ``is_slow`` must be "is a parameter", as in the algebras)."""
        e = se.sympify(e)
        if e.is_Atom:
            return e
        t = time.perf_counter()
        best = _MISS
        if self._pairs_full(pairs):
            head = "S400|" + ("" if is_slow is None else "slow|")
            try:
                text = head + self._deps_then(e, self._encode)
                exact = head + encode(e, self._ntoken, None) if _inexact(text) else None
            except Uncacheable:
                self.uncacheable += 1
            else:
                best = self._use("S", text, lambda: simplify_core(e, pairs, is_slow), exact)
        self.total_s += time.perf_counter() - t
        if best is _MISS:
            return simplify(e, pairs, is_slow, name_coeff)
        return simplify_finish(e, best, is_slow, name_coeff)

    def compact(self, comp, e):
        """:meth:`Compactor.core <anadyn.symbolic.compact.Compactor.core>`, cached."""
        if not self._pairs_full(comp.pairs):
            return comp.core(e)
        t = time.perf_counter()
        if not hasattr(comp, "_reuse_id"):
            comp._reuse_id = ",".join(sorted(comp.keep_kinds)) + f"|{comp.max_terms}"
        head = f"C|{comp._reuse_id}|"
        try:
            text = head + self._cencode(comp, e)
            exact = head + self._exact_ctext(comp, e) if _inexact(text) else None
        except Uncacheable:
            self.uncacheable += 1
            self.total_s += time.perf_counter() - t
            return comp.core(e)
        best = self._use("C", text, lambda: comp.core(e), exact)
        self.total_s += time.perf_counter() - t
        return best

    @property
    def lookups(self) -> int:
        """Cached steps asked for: reused from disk + repeated in this process + computed."""
        return sum(self.reused) + self.repeated + sum(self.computed)


@dataclass
class ReuseReport:
    """What one derivation took from the cache (returned by
    :func:`anadyn.derivation.derive_with_reuse`)."""

    robot: str
    N: int
    cache: ReuseCache
    memo: Memo

    @property
    def reused(self) -> int:
        """Results read from the cache files."""
        return sum(self.memo.reused)

    @property
    def lookups(self) -> int:
        """Cached steps the derivation asked for (:attr:`Memo.lookups`)."""
        return self.memo.lookups

    def reused_from(self) -> int | None:
        """k of the largest subsystem "bodies k..N" whose cached results were used, or None."""
        for k in range(1, self.N + 1):
            if self.memo.reused_by_key.get(self.memo.keys[k]):
                return k
        return None

    def subsystems(self) -> list[dict]:
        """Per tail "bodies k..N": its key, whether the cache had it, who stored it first, and
        how many of its results were used."""
        out = []
        for k in range(1, self.N + 1):
            key = self.memo.keys[k]
            b = self.cache.buckets.get(key)
            out.append({"k": k, "key": key, "found": bool(b and b.found),
                        "first": b.first if b else "",
                        "reused": self.memo.reused_by_key.get(key, 0)})
        return out

    def save(self) -> int:
        """Store what was computed since (code generation, …); the number of results written."""
        return self.cache.save()

    def summary(self) -> str:
        """One line for ``anadyn derive``."""
        m, N = self.memo, self.N
        k = self.reused_from()
        done = f"{self.reused} of {self.lookups} simplification results from the cache"
        if m.saved_s:
            done += f" (~{m.saved_s:.2f} s of work skipped)"
        stored = f"{self.cache.stored} new results stored in {self.cache.base}" \
            if self.cache.write else f"cache {self.cache.base} read only"
        if self.cache.errors:
            stored += f" (could not write {len(self.cache.errors)} file(s): " \
                      f"{self.cache.errors[0]})"
        if k is None:
            return f"reuse: no cached subsystem of {self.robot} matched; {stored}"
        b = self.cache.buckets[m.keys[k]]
        what = f"bodies {k}-{N}" if k > 1 else f"all bodies 1-{N}"
        first = f", first derived as {b.first}" if b.first else ""
        return f"reuse: {what} of {self.robot} from the cache (subsystem key " \
               f"{m.keys[k][:12]}{first}); {done}; {stored}"


__all__ = ["ReuseCache", "ReuseReport", "default_cache_dir", "subsystem_key",
           "scheme", "encode", "decode", "fingerprint"]
