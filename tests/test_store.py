"""The store of sealed derivations: keyed by content and code, never trusting a bad entry."""
import dataclasses
import json
import multiprocessing as mp
import pickle

import pytest
import symengine as se

from anadyn import load
from anadyn.codegen import text
from anadyn.derivation import derive
from anadyn.store import Store, decode, encode, model_key, relaid


@pytest.fixture()
def model():
    return load("telegin-fig3")


def _entry(tmp_path, model):
    return Store(tmp_path).entry(model) / "dynamics.pickle"


def test_the_key_is_the_content_not_the_path(model):
    moved = dataclasses.replace(model, source="/elsewhere/fig3.yaml")
    assert model_key(moved) == model_key(model)
    b = model.bodies[3]
    heavier = dataclasses.replace(model, bodies=model.bodies[:3] + (
        dataclasses.replace(b, mass=b.mass * 2),))
    assert model_key(heavier) != model_key(model)
    renamed = dataclasses.replace(model, name="other")
    assert model_key(renamed) != model_key(model)
    assert model_key(dataclasses.replace(model, defaults={**model.defaults, "g": 1.0})) != \
        model_key(model)


def _fresh_text(model):
    return text.render(derive(model))


@pytest.mark.parametrize("damage", ["truncate", "flip", "garbage", "empty", "foreign",
                                    "other-model", "evil-pickle"])
def test_a_bad_entry_is_ignored_and_rebuilt(tmp_path, model, damage, monkeypatch):
    import anadyn.derivation as dv

    derive(model, cache=tmp_path)
    path = _entry(tmp_path, model)
    data = path.read_bytes()
    head, payload = data.split(b"\n", 1)
    h = json.loads(head)
    if damage == "truncate":
        path.write_bytes(data[: len(data) // 2])
    elif damage == "flip":
        path.write_bytes(data[:-10] + bytes([data[-10] ^ 0xFF]) + data[-9:])
    elif damage == "garbage":
        path.write_bytes(b"\x00\xff" * 1000)
    elif damage == "empty":
        path.write_bytes(b"")
    elif damage == "foreign":              # another anadyn's entry
        h["fingerprint"] = "0" * 24
        path.write_bytes(json.dumps(h).encode() + b"\n" + payload)
    elif damage == "other-model":
        h["key"] = "f" * 32
        path.write_bytes(json.dumps(h).encode() + b"\n" + payload)
    elif damage == "evil-pickle":          # a consistent digest over a pickle that calls os.system
        import hashlib

        class Evil:
            def __reduce__(self):
                import os
                return (os.system, ("touch " + str(tmp_path / "pwned"),))

        evil = b"[]\n" + pickle.dumps(Evil())
        h["sha256"] = hashlib.sha256(evil).hexdigest()
        path.write_bytes(json.dumps(h).encode() + b"\n" + evil)
    calls = []
    real = dv._derive
    monkeypatch.setattr(dv, "_derive", lambda *a, **k: calls.append(1) or real(*a, **k))
    dyn = derive(model, cache=tmp_path)
    assert calls == [1]                              # derived again
    assert not (tmp_path / "pwned").exists()
    assert text.render(dyn) == _fresh_text(model)
    monkeypatch.setattr(dv, "_derive", lambda *a, **k: pytest.fail("derived a third time"))
    derive(model, cache=tmp_path)                    # the rebuilt entry is good


def test_an_unwritable_cache_still_derives(tmp_path, model):
    ro = tmp_path / "ro"
    ro.write_text("a file where a folder should be")
    dyn = derive(model, cache=ro)
    assert dyn.form2 is not None


def test_encoding_keeps_every_kind_of_expression():
    x, y = se.symbols("x y")
    exprs = [x + 2 * y, se.Rational(3, 7) * x ** 3, se.RealDouble(0.1) * se.sin(x) * se.cos(y),
             se.pi * x / 2, se.sqrt(2) * y, se.Integer(-1) * x, se.E ** x, se.log(y) + se.tan(x)]
    back = decode(encode(exprs))
    assert back == exprs and [str(e) for e in back] == [str(e) for e in exprs]


def _derive_in_child(root, barrier):
    barrier.wait()                       # both processes derive and write at the same moment
    derive(load("telegin-fig3"), cache=root)


def test_concurrent_writers_leave_one_good_entry(tmp_path, model):
    ctx = mp.get_context("spawn")
    barrier = ctx.Barrier(2)
    ps = [ctx.Process(target=_derive_in_child, args=(tmp_path, barrier)) for _ in range(2)]
    for p in ps:
        p.start()
    for p in ps:
        p.join(600)
        assert p.exitcode == 0
    assert not [p for p in tmp_path.rglob("*") if p.suffix == ".tmp"]   # no half-written file
    assert len(list(tmp_path.rglob("dynamics.pickle"))) == 1
    assert Store(tmp_path).load_dynamics(model) is not None


ENCODE = r"""
import dataclasses, hashlib, sys
from anadyn import load
from anadyn.derivation import derive
from anadyn.store import encode
dyn = derive(load("telegin-fig3"))
sys.stdout.write(hashlib.sha256(encode(dataclasses.replace(dyn, model=None))).hexdigest())
"""


def test_the_encoding_does_not_depend_on_the_hash_seed():
    # the kept bytes of one derivation are the same in processes with different string hashes
    # (sets of names are written sorted)
    import os
    import subprocess
    import sys

    digests = set()
    for seed in ("1", "2"):
        p = subprocess.run([sys.executable, "-c", ENCODE], capture_output=True, text=True,
                           env=dict(os.environ, PYTHONHASHSEED=seed), timeout=300)
        assert p.returncode == 0, p.stderr
        digests.add(p.stdout)
    assert len(digests) == 1


def test_shared_subexpressions_are_one_node():
    # a subexpression met from several parents is one node of the table, and comes back equal
    x, y, z = se.symbols("x y z")
    s = x * y + se.sin(z)
    exprs = [s * x, s * y, (s + 1) ** 2, s]
    data = encode(exprs)
    table = json.loads(data.split(b"\n", 1)[0])
    assert sum(1 for n in table if n[0] == "F") == 1
    assert len(table) == len({json.dumps(n) for n in table})
    assert decode(data) == exprs


def test_relaid_is_decode_of_encode_without_the_text():
    # the rebuilt object of relaid is decode(encode(·))'s, layout included (its printed text and
    # its own encoding are the same bytes), and its bytes are encode(·)'s unless not asked for
    x, y, z = se.symbols("x y z")
    s = x * y + se.sin(z) - se.Rational(2, 3) * z ** 3
    obj = {"e": [s * x, 2 * s * y + x, (s + 1) ** -2, se.RealDouble(0.25) * s, se.pi * z],
           "t": (s, x)}
    back, data = relaid(obj)
    assert data == encode(obj)
    ref = decode(data)
    assert [str(e) for e in back["e"]] == [str(e) for e in ref["e"]] and back == ref
    assert encode(back) == encode(ref)
    assert relaid(obj, keep=False)[1] is None
    assert encode(relaid(obj, keep=False)[0]) == encode(ref)


def test_unequal_expressions_of_one_node_share_it_and_so_do_their_parents():
    # a dummy prints as the symbol of its name: both are one node, and from then on the sums,
    # products and powers over them are one node each too — also those met before the dummy
    x, y, z = se.symbols("x y z")
    d = se.Dummy("x")
    obj = [x + y * z, (x + 1) ** 2 * y, d + y * z, (d + 1) ** 2 * y, [x + y * z, d * z]]
    data = encode(obj)
    table = json.loads(data.split(b"\n", 1)[0])
    assert len(table) == len({json.dumps(n) for n in table})
    assert sorted(n for n in table if n[0] == "s") == [["s", "x"], ["s", "y"], ["s", "z"]]
    back, kept = relaid(obj)
    assert kept == data and encode(back) == encode(decode(data))
    assert back[2] == back[0] and back[2] is back[0]       # d comes back as the symbol x


def test_relaid_of_a_derivation_is_decode_of_encode():
    # the nodes built as the walk meets them are those of the table built afterwards
    from anadyn.store import _build, _encoded

    dyn = dataclasses.replace(derive(load("telegin-fig3")), model=None)
    table, pickled, nodes = _encoded(dyn, build=True)
    assert _encoded(dyn)[:2] == (table, pickled)
    assert [str(e) for e in nodes] == [str(e) for e in _build(table)]
    back, data = relaid(dyn)
    assert data == encode(dyn) and encode(back) == encode(decode(data))
    assert text.render(dataclasses.replace(back, model=load("telegin-fig3"))) == \
        text.render(dataclasses.replace(decode(data), model=load("telegin-fig3")))


def _layout(e):
    """``e`` as nested (class name, its arguments' layouts in SymEngine's order), down to the
    atoms' text: two expressions with one layout print and encode alike."""
    if not e.args:
        return type(e).__name__, str(e)
    return type(e).__name__, tuple(_layout(a) for a in e.args)


def test_relaid_keeps_what_it_would_make_again_and_makes_sums_again():
    # a product, a power or a function of symbols, numbers and such products comes back as
    # the very object (SymEngine sorts a product's factors whatever their history); a sum, and
    # what holds one, is made again (here the terms' order of the rebuilt sum is not the
    # fresh one's), and so is what holds a dummy (it comes back as the symbol of its name) —
    # every one laid out as decode(encode(·)) lays it out
    xs = se.symbols("a0:40")
    s = se.Integer(0)
    for x in xs:
        s = s + x
    y, z = se.symbols("y z")
    assert _layout(decode(encode(s))) != _layout(s)       # else the test could not fail
    kept = [se.Rational(3, 4) * y * z ** 2, se.RealDouble(0.5) * se.sin(y) * z, y ** -3,
            se.pi * y * se.cos(z * y), se.Integer(-1) * z]
    made = [y * s, s ** 2, s, se.Dummy("y") * z, se.sin(s) * y]
    obj = {"k": kept, "m": made, "t": (kept[0], made[0])}
    ref = decode(encode(obj))
    for keep in (False, True):
        back, data = relaid(obj, keep)
        assert all(b is k for b, k in zip(back["k"], kept))
        assert not any(b is m for b, m in zip(back["m"], made))
        assert [_layout(e) for e in back["k"] + back["m"]] == \
            [_layout(e) for e in ref["k"] + ref["m"]]
        assert back["t"][0] is back["k"][0] and back["t"][1] is back["m"][0]
        assert encode(back) == encode(ref) and data == (encode(obj) if keep else None)


NAMED = r"""
import symengine as se
from anadyn.store import _plain_symbols, decode, encode, relaid


class Named(se.Symbol):
    pass


def layout(e):
    return (type(e).__name__, str(e)) if not e.args else \
        (type(e).__name__, tuple(layout(a) for a in e.args))


y, z = se.symbols("y z")
obj = [y * z, Named("y") * z ** 2, (Named("z") * y) ** 3]
assert Named in {type(a) for a in obj[1].args} and obj[1] == y * z ** 2
assert not _plain_symbols()
back, _ = relaid(obj, keep=False)
layouts = [layout(e) for e in back]
assert not any(b is o for b, o in zip(back, obj))
assert layouts == [layout(e) for e in decode(encode(obj))] and "Named" not in str(layouts)
print("ok")
"""


def test_relaid_keeps_nothing_where_a_python_class_of_symbols_exists():
    # a product of a symbol of such a class (SymEngine's PySymbol) equals the product of the
    # Symbol of its name, so a product met later could hold it where the one kept holds the
    # Symbol: nothing is kept while such a class exists, and the symbol comes back as the
    # Symbol, as decode makes it (in a process of its own: the class is never freed, and
    # would keep the other tests of the session from keeping anything)
    import subprocess
    import sys

    from anadyn.store import _plain_symbols

    assert _plain_symbols()
    p = subprocess.run([sys.executable, "-c", NAMED], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0 and p.stdout == "ok\n", p.stderr


ROBOTS_RELAID = ("telegin-fig3", "puma560", "random4")


@pytest.mark.parametrize("name", ROBOTS_RELAID)
def test_a_fresh_result_prints_as_the_kept_one(name, monkeypatch):
    # the fresh result that a derivation rebuilds (relaid, with and without the bytes) is
    # decode(encode(·)) of what it derived: the same node table and pickle (encoded again), the
    # same C, LaTeX and text, byte for byte
    import io

    import numpy as np

    from anadyn import derivation
    from anadyn.codegen import c_backend, latex_backend
    from anadyn.store import _Pickler
    from anadyn.verify.random_robots import random_model

    got = []

    def unsealed(dyn, keep=True):
        got.append(dyn)
        return dyn, None

    monkeypatch.setattr(derivation, "_relaid", unsealed)
    model = load(name) if name != "random4" else \
        random_model(np.random.default_rng(2026), 4, name="random-4")
    derivation.derive(model)
    fresh = dataclasses.replace(got[0], model=None)
    data = encode(fresh)
    walk = _Pickler(io.BytesIO(), build=True)
    walk.dump(fresh)
    assert any(walk.kept) and not all(walk.kept)        # some kept, some made again
    ref = dataclasses.replace(decode(data), model=model)
    printed = {"encoded": lambda d: encode(dataclasses.replace(d, model=None)),
               "C": lambda d: c_backend.render(d, extras=True), "LaTeX": latex_backend.render,
               "text": text.render}
    want = {k: p(ref) for k, p in printed.items()}   # the reference printed once: the slow part
    for keep in (False, True):
        back, kept = relaid(fresh, keep)
        assert kept == (data if keep else None)
        back = dataclasses.replace(back, model=model)
        for k, p in printed.items():
            assert p(back) == want[k], (k, keep)
