"""The on-disk store of sealed derivations and of their compiled C.

A derivation is a pure function of the model's content and of anadyn's code, so its result can
be kept and used again.  Entries live under

    <root>/derived-<FORMAT>/<fingerprint>/<key>/dynamics.pickle      the sealed Dynamics
    <root>/derived-<FORMAT>/<fingerprint>/<key>/c-<flags>/…          its compiled C library

``root`` is ``--cache-dir``, else ``$ANADYN_CACHE_DIR``, else ``$XDG_CACHE_HOME/anadyn``, else
``~/.cache/anadyn``.  The **fingerprint** hashes every source file of the installed anadyn
package (and the SymEngine and Python versions): a changed anadyn never sees the entries of
another.  The **key** hashes the model's content — every field of every body, the gravity, the
defaults, the names — but not the path it was read from (the result does not depend on it; the
caller's model is put back into the loaded result).

An entry is one header line (JSON: format, fingerprint, key, the SHA-256 of the rest), one line
with the table of expression nodes (JSON) and a pickle of the result whose expressions refer to
that table.  Expressions are kept as nodes (symbol, number, sum, product, power, sin, cos, …),
each sum and product with its arguments in SymEngine's own order of iteration, and rebuilt by
inserting them in the reverse of that order.  The order in which SymEngine iterates (and
prints) the arguments of a sum depends on how the sum was built; a fresh derivation therefore
returns its result rebuilt from the very bytes it keeps (:func:`decode` of :func:`encode`), so
that a fresh and a kept result are built by the same code from the same bytes and print the
same bytes (the text, the C, the NumPy code; tested).  (:func:`relaid` makes again only what
the rebuilding changes: the sums and what holds them; a product, a power or a function of
symbols, numbers and such products, which SymEngine orders alike whatever their history, is
kept as it is, the same expression in all but identity.)  Loading checks the header and the digest
before anything is read, builds the expressions from the table with SymEngine's constructors
(nothing is evaluated), and unpickles the rest with an allow-list (anadyn's own classes and
plain containers), so a truncated, corrupt or foreign entry is ignored — and rebuilt by the
caller — never trusted and never a crash.  Writes are atomic (:mod:`anadyn.files`): concurrent
processes may both derive, the last one's complete entry wins, and a reader never sees half a
file.
The cache folder is the user's own: it is protected against accidents, not against someone who
can write into it and forge a digest.
"""
from __future__ import annotations

import dataclasses
import hashlib
import io
import json
import pickle
import sys
from pathlib import Path

FORMAT = 1
_FINGERPRINT: str | None = None


def default_root() -> Path:
    """``$ANADYN_CACHE_DIR``, else ``$XDG_CACHE_HOME/anadyn``, else ``~/.cache/anadyn``."""
    from anadyn.files import default_cache_root

    return default_cache_root()


def fingerprint() -> str:
    """A hash of anadyn's own code (every .py and template of the package), SymEngine's and
    Python's versions."""
    global _FINGERPRINT
    if _FINGERPRINT is None:
        import symengine

        pkg = Path(__file__).resolve().parent
        h = hashlib.blake2b(digest_size=12)
        h.update(f"{FORMAT}|{symengine.__version__}|{sys.version_info[:2]}|".encode())
        for path in sorted(pkg.rglob("*")):
            if path.suffix in (".py", ".j2") and "__pycache__" not in path.parts:
                h.update(str(path.relative_to(pkg)).encode() + b"\0")
                h.update(path.read_bytes() + b"\0")
        _FINGERPRINT = h.hexdigest()
    return _FINGERPRINT


def _canonical(x) -> object:
    """A JSON-able, deterministic image of a model (dataclasses, containers, expressions)."""
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return {"@": type(x).__name__,
                **{f.name: _canonical(getattr(x, f.name)) for f in dataclasses.fields(x)
                   if f.name != "source"}}
    if isinstance(x, (tuple, list)):
        return [_canonical(v) for v in x]
    if hasattr(x, "items"):
        return {str(k): _canonical(v) for k, v in sorted(x.items(), key=lambda kv: str(kv[0]))}
    if isinstance(x, float):
        return float.hex(x)
    if x is None or isinstance(x, (bool, int, str)):
        return x
    return f"{type(x).__name__}:{x}"          # SymEngine expressions: their canonical text


def model_key(model) -> str:
    """The hash of a model's content (not of the path it came from)."""
    text = json.dumps(_canonical(model), sort_keys=True, separators=(",", ":"))
    return hashlib.blake2b(text.encode(), digest_size=16).hexdigest()


_FUNCTIONS = ("sin", "cos", "tan", "log", "asin", "acos", "atan", "sinh", "cosh", "tanh",
              "sign")


class _Unencodable(Exception):
    pass


class _Pickler(pickle.Pickler):
    """Pickles a result with every SymEngine expression replaced by its node in ``table``."""

    def __init__(self, f, build: bool = False):
        super().__init__(f, protocol=5)
        _Basic()
        self.table: list = []
        self.built: list | None = [] if build else None   # with ``build``: _build(table)
        # with ``build``: kept[i] — built[i] is the expression first met as node i itself, not
        # made again (:meth:`_walk`); never where a Python class of symbols other than
        # SymEngine's Dummy exists (:func:`_plain_symbols`)
        self.kept: list = []
        self._keep = build and _plain_symbols()
        self._index: dict = {}        # node → its index (of the compound nodes: see _walk)
        self._merged = False          # two unequal expressions met with one node
        self._atoms: dict = {}        # symbol or integer → its index
        self._seen: dict = {}         # an expression met before → its index

    def persistent_id(self, obj):
        """A SymEngine expression's index in the node table, None for anything else."""
        return self._node(obj) if isinstance(obj, _BASIC) else None

    def _add(self, node, e=None, kept: bool = False) -> int:
        i = self._index.get(node)
        if i is None:
            i = self._index[node] = len(self.table)
            self.table.append(node)
            if self.built is not None:
                self.built.append(e if kept else _made(node, self.built))
                self.kept.append(kept)
        elif not self._merged:
            # the first node of two unequal expressions (a symbol and a dummy of one name, …):
            # from now on compound nodes may repeat too, so all of them are indexed
            self._merged = True
            self._index.update((n, k) for k, n in enumerate(self.table) if n[0] in "+*^")
        return i

    def _walk(self, e) -> int:
        """The index of the node of ``e``, met for the first time: its arguments' nodes first,
        each looked up if met before (a shared subexpression, reached again from another
        parent, is not walked again: the table is the same, in the same order, as a walk of
        every occurrence would give)."""
        tag = _COMPOUND.get(type(e))
        if tag is None and (e.is_Add or e.is_Mul or e.is_Pow):
            tag = "+" if e.is_Add else "*" if e.is_Mul else "^"
        if tag is not None:             # sums, products and powers: most nodes
            seen, walk, ids = self._seen, self._walk, []
            args = e.args
            for a in args:
                i = seen.get(a)
                if i is None:
                    i = seen[a] = walk(a)
                ids.append(i)
            node = (tag, tuple(ids))
            built = self.built
            # with ``build``, a product or a power is kept (built[i] is ``e`` itself, not made
            # again) where every argument is of a class of _KEPT and its node's expression was
            # kept: _made would make the same — equal expressions of those classes are the same
            # but for their identity (:func:`_plain_symbols`), and SymEngine keeps the factors
            # of a product sorted whatever the order they were multiplied in; only the order
            # of a sum's terms is its history, so a sum, and all that holds one, is made again
            kept = self._keep and tag != "+" and \
                all(map(self.kept.__getitem__, ids)) and _KEPT.issuperset(map(type, args))
            if self._merged:
                return self._add(node, e, kept)
            # until two unequal expressions have met with one node (:meth:`_add`), this node is
            # new: its arguments' indices stand each for one expression (up to equality), and a
            # sum, product or power is determined by its arguments in order, so an equal node
            # would be an equal expression, met before; it is appended without a look-up
            table = self.table
            i = len(table)
            table.append(node)
            if kept:
                built.append(e)
                self.kept.append(True)
            elif built is not None:     # _made's sum, product or power, inline
                self.kept.append(False)
                if tag == "*":
                    built.append(se_Mul(built[ids[1]], built[ids[0]]) if len(ids) == 2 else
                                 se_Mul(*[built[k] for k in reversed(ids)]))
                elif tag == "+":
                    built.append(se_Add(*[built[k] for k in reversed(ids)]))
                else:
                    built.append(se_Pow(built[ids[0]], built[ids[1]]))
            return i
        return self._other(e)

    def _other(self, e) -> int:
        # a symbol or an integer met before is looked up (equal atoms of these kinds have
        # equal nodes)
        # (with ``build``, an atom of a class of _KEPT is the expression _made makes of its
        # node, and so is a function of such an argument: they are kept)
        kept = self._keep and type(e) in _KEPT
        if e.is_Symbol or e.is_Integer:
            i = self._atoms.get(e)
            if i is None:
                i = self._atoms[e] = self._add(("s", str(e)) if e.is_Symbol else ("i", str(e)),
                                               e, kept)
            return i
        kind = type(e).__name__
        if e.is_Rational:
            p, q = e.get_num_den()
            return self._add(("q", str(p), str(q)), e, kept)
        if kind == "RealDouble":
            return self._add(("f", float(e).hex()), e, kept)
        if e == _pi() or e == _E():
            return self._add(("c", str(e)), e, kept)
        a = e.args
        args = tuple(self._node(x) for x in a)
        name = kind.lower()
        if name in _FUNCTIONS and len(args) == 1:
            return self._add(("F", name, args), e,
                             kept and self.kept[args[0]] and type(a[0]) in _KEPT)
        raise _Unencodable(kind)

    def _node(self, e) -> int:
        """The index of ``e``'s node (walked if not met before)."""
        i = self._seen.get(e)
        if i is None:
            i = self._seen[e] = self._walk(e)
        return i


_BASIC = None


_COMPOUND: dict = {}            # the classes of sums, products and powers → their tags
#: the classes of the expressions that :func:`_made` makes again as they are (given their
#: arguments as they are): products, powers, the functions of the table, symbols (not
#: dummies, which come back as symbols), integers, rationals, floats, π and e — not sums
_KEPT: set = set()
se_Add = se_Mul = se_Pow = None  # their constructors (symengine imported when first needed)


def _Basic():
    global _BASIC
    import symengine

    _COMPOUND.update({symengine.Add: "+", symengine.Mul: "*", symengine.Pow: "^"})
    if not _KEPT:
        _KEPT.update({symengine.Mul, symengine.Pow, symengine.Symbol, symengine.Integer,
                      symengine.Rational, symengine.RealDouble, type(symengine.pi),
                      type(symengine.E)}
                     | {type(symengine.Integer(k)) for k in (-1, 0, 1)}
                     | {type(symengine.Rational(1, 2))}
                     | {getattr(symengine, f) for f in _FUNCTIONS})
    global se_Add, se_Mul, se_Pow
    se_Add, se_Mul, se_Pow = symengine.Add, symengine.Mul, symengine.Pow
    _BASIC = symengine.Basic
    return _BASIC


def _plain_symbols() -> bool:
    """Whether SymEngine's Symbol has no Python subclass but its own Dummy.  A symbol of another
    such class (SymEngine's PySymbol) equals the Symbol of its name, and an expression holding
    it equals the one holding the Symbol instead; :func:`_made` makes a Symbol of it — so an
    expression that equals one kept (:class:`_Pickler`) is the same in every respect but its
    identity only where no such class exists."""
    import symengine

    todo, found = [symengine.Symbol], set()
    while todo:
        for c in todo.pop().__subclasses__():
            if c not in found:
                found.add(c)
                todo.append(c)
    return found <= {symengine.Dummy}


def _pi():
    import symengine

    return symengine.pi


def _E():
    import symengine

    return symengine.E


def _build(table) -> list:
    """The expressions of a node table (children precede their parents)."""
    out: list = []
    for node in table:
        out.append(_made(node, out))
    return out


def _made(node, out: list):
    """The expression of ``node``, its arguments' expressions in ``out`` (by index): a sum or a
    product of its arguments inserted in the reverse of their order; nothing evaluated."""
    import symengine as se

    tag = node[0]
    if tag == "*":
        a = node[1]
        if len(a) == 2:
            return se.Mul(out[a[1]], out[a[0]])
        return se.Mul(*[out[i] for i in reversed(a)])
    if tag == "+":
        return se.Add(*[out[i] for i in reversed(node[1])])
    if tag == "s":
        return se.Symbol(node[1])
    if tag == "^":
        return se.Pow(out[node[1][0]], out[node[1][1]])
    if tag == "i":
        return se.Integer(int(node[1]))
    if tag == "q":
        return se.Rational(int(node[1]), int(node[2]))
    if tag == "f":
        return se.RealDouble(float.fromhex(node[1]))
    if tag == "c":
        return se.pi if node[1] == "pi" else se.E
    if tag == "F" and node[1] in _FUNCTIONS:
        return getattr(se, node[1])(out[node[2][0]])
    raise ValueError(f"unknown node {tag!r}")


def _encoded(obj, build: bool = False) -> tuple:
    """(the node table of ``obj``'s expressions, the pickle of the rest, and with ``build``
    the expressions of the table, :func:`_build`'s, each built as soon as its node is new)."""
    buf = io.BytesIO()
    pk = _Pickler(buf, build)
    try:
        pk.dump(obj)
    except _Unencodable as e:
        raise ValueError(f"cannot keep an expression of kind {e}") from None
    return (pk.table, buf.getvalue()) + ((pk.built,) if build else ())


def _written(table: list, pickled: bytes) -> bytes:
    return json.dumps(table, separators=(",", ":")).encode() + b"\n" + pickled


def encode(obj) -> bytes:
    """``obj`` as bytes: the node table of its expressions (JSON) and a pickle of the rest.
    Raises ValueError if an expression has a kind the table does not know."""
    return _written(*_encoded(obj))


def decode(data: bytes):
    """The object of :func:`encode`; raises on anything malformed or not allowed."""
    table, pickled = data.split(b"\n", 1)
    return _Unpickler(io.BytesIO(pickled), _build(json.loads(table))).load()


def relaid(obj, keep: bool = True) -> tuple[object, bytes | None]:
    """(``decode(encode(obj))``, ``encode(obj)``), the table not sent through its JSON text to
    be rebuilt (the text holds the table's strings and integers as they are, its tuples as
    lists, which :func:`_build` reads alike), each node's expression built as soon as the walk
    appends it (the same constructors on the same arguments as :func:`_build`, in the same
    order) — or kept, where that would make it again as it is (a product, a power or a function
    that holds no sum, :meth:`_Pickler._walk`: the same expression but for its identity, so the
    same printed text, the same bytes of :func:`encode`); without ``keep`` the bytes are not
    written (None)."""
    table, pickled, nodes = _encoded(obj, build=True)
    back = _Unpickler(io.BytesIO(pickled), nodes).load()
    return back, (_written(table, pickled) if keep else None)


def model_bytes(model) -> bytes:
    """A :class:`~anadyn.model.model.Model` as bytes for another process (:func:`encode`, its
    defaults as a plain dict); raises ValueError if an expression has a kind the table does
    not know."""
    return encode(dataclasses.replace(model, defaults=dict(model.defaults)))


def model_from_bytes(data: bytes):
    """The model of :func:`model_bytes` (its sums rebuilt from the table: the same model, the
    same key, :func:`model_key`)."""
    from types import MappingProxyType

    m = decode(data)
    return dataclasses.replace(m, defaults=MappingProxyType(dict(m.defaults)))


class _Unpickler(pickle.Unpickler):
    """Unpickles only anadyn's own classes and plain containers; expressions come from the
    node table."""

    SAFE_BUILTINS = {"set", "frozenset", "tuple", "list", "dict", "complex", "slice"}

    def __init__(self, f, nodes):
        super().__init__(f)
        self.nodes = nodes

    def persistent_load(self, pid):
        """The expression of node ``pid`` of the table."""
        return self.nodes[pid]

    def find_class(self, module, name):
        """Only plain built-in containers and anadyn's own classes; anything else raises
        UnpicklingError."""
        if module == "builtins" and name in self.SAFE_BUILTINS:
            return super().find_class(module, name)
        if module.startswith("anadyn."):
            obj = super().find_class(module, name)
            if isinstance(obj, type) and obj.__module__.startswith("anadyn."):
                return obj
        raise pickle.UnpicklingError(f"{module}.{name} is not allowed in a cache entry")


class Store:
    """The cache folder of derived results (module docstring)."""

    def __init__(self, root=None):
        self.root = Path(root).expanduser() if root is not None else default_root()
        self.base = self.root / f"derived-{FORMAT}" / fingerprint()

    def entry(self, model) -> Path:
        """The folder of ``model``'s entry (not created)."""
        return self.base / model_key(model)

    # -- sealed results -------------------------------------------------------------------
    def save_encoded(self, model, data: bytes) -> Path | None:
        """Keep the :func:`encode`-d Dynamics of ``model`` (its model left out); None if the
        folder cannot be written."""
        return self._write(self.entry(model) / "dynamics.pickle", model, data)

    def load_dynamics(self, model):
        """The kept Dynamics of ``model`` (its own model put back), or None."""
        state = self.load_object(self.entry(model) / "dynamics.pickle", model)
        kind = type(state)
        if (kind.__module__, kind.__name__) != ("anadyn.derivation", "Dynamics"):
            return None
        try:
            return dataclasses.replace(state, model=model)
        except (TypeError, ValueError):
            return None

    # -- any object -----------------------------------------------------------------------
    def save_object(self, path: Path, model, obj) -> Path | None:
        """Keep ``obj`` for ``model`` at ``path``; None if it cannot be kept (the folder is not
        writable, or an expression has a kind the node table does not know)."""
        try:
            payload = encode(obj)
        except ValueError:
            return None
        return self._write(path, model, payload)

    def _write(self, path: Path, model, payload: bytes) -> Path | None:
        from anadyn.files import atomic_write

        head = {"format": FORMAT, "fingerprint": fingerprint(), "key": model_key(model),
                "sha256": hashlib.sha256(payload).hexdigest()}
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            return atomic_write(path, json.dumps(head, sort_keys=True).encode() + b"\n" + payload)
        except OSError:
            return None

    def load_object(self, path: Path, model):
        """The object kept at ``path`` for ``model``, or None (missing, corrupt, foreign)."""
        try:
            data = path.read_bytes()
        except OSError:
            return None
        try:
            line, payload = data.split(b"\n", 1)
            head = json.loads(line)
            if not isinstance(head, dict) or head.get("format") != FORMAT or \
                    head.get("fingerprint") != fingerprint() or \
                    head.get("key") != model_key(model) or \
                    head.get("sha256") != hashlib.sha256(payload).hexdigest():
                return None
            return decode(payload)
        except Exception:          # anything wrong with an entry means: derive again
            return None
