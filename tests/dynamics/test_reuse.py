"""Reuse of subsystem formulas (anadyn.dynamics.reuse): a derivation that takes results from the
cache is the fresh derivation, byte for byte (text of the three forms, generated C); the cache
serves a subsystem when it is the same and never when it differs in one axis or one inertia
term; concurrent writers neither corrupt nor lose results.  Every test uses its own temporary
cache folder.
"""
from __future__ import annotations

import dataclasses
import json
import multiprocessing as mp
import os

import numpy as np
import pytest
import symengine as se

from anadyn import derive, load
from anadyn.codegen import c_backend, text
from anadyn.dynamics import reuse
from anadyn.derivation import derive_with_reuse as derive_cached
from anadyn.dynamics.reuse import ReuseCache, decode, encode, subsystem_key
from anadyn.model.joints import JOINT_TYPES
from anadyn.model.model import Body, Joint, Model
from anadyn.numeric import reference as ref
from anadyn.numeric.evaluate import Evaluator
from anadyn.symbolic.canonical import canonical
from anadyn.verify.checks import random_states, rel_error
from anadyn.verify.random_robots import random_model


def outputs(dyn):
    """What must not change: the text of the three forms and the C header and source."""
    return text.render(dyn), c_backend.render(dyn)


def fresh(model):
    return outputs(derive(model))


def with_body(model, i, **changes):
    """``model`` with body i (1-based) changed."""
    bodies = list(model.bodies)
    joint = changes.pop("joint", None)
    b = bodies[i - 1]
    if joint is not None:
        b = dataclasses.replace(b, joint=dataclasses.replace(b.joint, **joint))
    bodies[i - 1] = dataclasses.replace(b, **changes)
    return dataclasses.replace(model, bodies=tuple(bodies))


def test_fig2_after_fig1_reuses_the_subsystem_of_bodies_3_to_6(tmp_path):
    """The paper's Example 2: Fig. 2 takes the formulas of Fig. 1's bodies 3-6 (q_3 → q_13)."""
    fig1, fig2 = load("telegin-fig1"), load("telegin-fig2")
    dyn1, rep1 = derive_cached(fig1, tmp_path)
    assert rep1.reused == 0 and rep1.reused_from() is None
    assert "no cached subsystem" in rep1.summary()
    assert outputs(dyn1) == fresh(fig1)
    dyn2, rep2 = derive_cached(fig2, tmp_path)
    assert outputs(dyn2) == fresh(fig2)
    subs = {s["k"]: s for s in rep2.subsystems()}
    for k in (3, 4, 5, 6):                        # the same pairs and bodies k..6 in both robots
        assert subs[k]["key"] == subsystem_key(fig1, k) and subs[k]["found"]
        assert subs[k]["first"] == f"telegin-fig1 bodies {k}-6"
    assert subs[1]["key"] != subsystem_key(fig1, 1) and not subs[1]["found"]
    assert subs[3]["reused"] > 50 and subs[5]["reused"] > 50
    assert rep2.reused_from() <= 3
    assert 0.4 < rep2.reused / rep2.lookups < 1.0
    line = rep2.summary()
    assert line.startswith(f"reuse: bodies {rep2.reused_from()}-6 of telegin-fig2 from the cache")
    assert "telegin-fig1" in line


def test_a_later_run_takes_everything_from_the_cache(tmp_path):
    model = load("telegin-fig2")
    dyn, rep = derive_cached(model, tmp_path)
    c_cold = c_backend.render(dyn)
    assert rep.cache.stored > 0                   # every result, the programs' too, stored
    assert rep.save() == 0                        # ... before derive_with_reuse returned
    dyn2, rep2 = derive_cached(model, tmp_path)
    assert rep2.reused == rep2.lookups > 100 and rep2.reused_from() == 1
    assert rep2.memo.computed == [0] * (model.N + 1)
    assert rep2.summary().startswith("reuse: all bodies 1-6 of telegin-fig2 from the cache")
    assert text.render(dyn2) == text.render(dyn) == text.render(derive(model))
    assert c_backend.render(dyn2) == c_cold == c_backend.render(derive(model))
    assert rep2.save() == 0                       # nothing new


def test_a_subsystem_differing_in_one_axis_is_not_reused(tmp_path):
    fig2 = load("telegin-fig2")
    derive_cached(fig2, tmp_path)
    other = with_body(fig2, 5, joint={"axis": (se.Integer(1), se.Integer(0), se.Integer(0))})
    dyn, rep = derive_cached(other, tmp_path)
    subs = {s["k"]: s for s in rep.subsystems()}
    for k in range(1, 6):                         # every tail that contains pair 5
        assert not subs[k]["found"] and subs[k]["reused"] == 0
    assert subs[6]["found"] and rep.reused_from() in (6, None)
    assert outputs(dyn) == fresh(other)


def test_a_subsystem_differing_in_one_inertia_term_is_not_reused(tmp_path):
    fig1 = load("telegin-fig1")
    derive_cached(fig1, tmp_path)
    b4 = fig1.bodies[3]
    inertia = tuple(tuple((se.Symbol("I4yy") if (r, c) == (1, 1) else x) for c, x in enumerate(row))
                    for r, row in enumerate(b4.inertia))
    other = with_body(fig1, 4, inertia=inertia)
    dyn, rep = derive_cached(other, tmp_path)
    subs = {s["k"]: s for s in rep.subsystems()}
    for k in range(1, 5):
        assert not subs[k]["found"] and subs[k]["reused"] == 0
    assert subs[5]["found"] and subs[5]["reused"] > 0 and rep.reused_from() == 5
    assert outputs(dyn) == fresh(other)


def test_the_reused_derivation_agrees_with_the_reference_newton_euler(tmp_path):
    fig1, fig2 = load("telegin-fig1"), load("telegin-fig2")
    derive_cached(fig1, tmp_path)
    dyn, rep = derive_cached(fig2, tmp_path)
    assert rep.reused > 0
    ev = Evaluator(dyn)
    nm = fig2.numeric()
    q, dq, ddq = random_states(fig2.N, 50, seed=3)
    tau = ev.tau(q, dq, ddq)
    assert rel_error(tau, np.array([ref.rnea(nm, *s) for s in zip(q, dq, ddq)])) < 1e-9
    assert rel_error(ev.H(q), np.array([ref.mass_matrix(nm, x) for x in q])) < 1e-9
    assert rel_error(ev.G(q), np.array([ref.gravity_forces(nm, x) for x in q])) < 1e-9
    assert rel_error(ev.h3(q, dq), np.array([ref.bias(nm, x, v) for x, v in zip(q, dq)])) < 1e-9


def _arm(head, wrist, name):
    return Model(name=name, title=name, bodies=tuple(head) + tuple(wrist),
                 gravity=(se.Integer(0), -se.Symbol("g"), se.Integer(0)), source=f"<{name}>")


def _body(i, jtype, axis, offset=(0, 0, 0), com=(0, 0, 0), full=False):
    S = se.Symbol
    a = tuple(se.Integer(x) for x in axis)
    off = tuple(se.sympify(x) for x in offset)
    if full:
        xx, yy, zz, xy, xz, yz = (S(f"I{i}{p}") for p in ("xx", "yy", "zz", "xy", "xz", "yz"))
        inertia = ((xx, -xy, -xz), (-xy, yy, -yz), (-xz, -yz, zz))
    else:
        inertia = ((S(f"I{i}x"), 0, 0), (0, S(f"I{i}y"), 0), (0, 0, S(f"I{i}z")))
    inertia = tuple(tuple(se.sympify(x) for x in row) for row in inertia)
    return Body(name=f"b{i}", joint=Joint(JOINT_TYPES[jtype], a, None, f"j{i}"), offset=off,
                mass=S(f"mo{i}"), first_moment=tuple(se.sympify(x) * S(f"mc{i}") for x in com),
                inertia=inertia)


def test_a_wrist_is_reused_under_another_arm_with_an_index_shift(tmp_path):
    """The same three-body wrist (parameters named after the wrist) after a two-body and a
    three-body arm: bodies 3-5 of one robot are bodies 4-6 of the other."""
    wrist = [_body("w1", "revolute", (1, 0, 0), offset=("lw", 0, 0), com=(1, 0, 0)),
             _body("w2", "revolute", (0, 0, 1), com=(0, -1, 0), full=True),
             _body("w3", "revolute", (1, 0, 0), com=(1, 0, 0))]
    two = _arm([_body(1, "revolute", (0, 1, 0), com=(1, 0, 0)),
                _body(2, "prismatic", (1, 0, 0), com=(-1, 0, 0))], wrist, "rp-wrist")
    three = _arm([_body(1, "prismatic", (0, 0, 1), com=(0, 0, -1)),
                  _body(2, "prismatic", (1, 0, 0), com=(-1, 0, 0)),
                  _body(3, "revolute", (0, 1, 0), offset=(0, "l3", 0), com=(0, 1, 0))],
                 wrist, "ppr-wrist")
    derive_cached(two, tmp_path)
    dyn, rep = derive_cached(three, tmp_path)
    subs = {s["k"]: s for s in rep.subsystems()}
    assert subs[4]["key"] == subsystem_key(two, 3) and subs[4]["found"]
    assert subs[4]["reused"] > 20 and rep.reused_from() == 4
    assert outputs(dyn) == fresh(three)


@pytest.mark.parametrize("exact", [True, False])
def test_random_robots_sharing_a_tail(tmp_path, exact):
    """Random chains (unaligned axes, full inertia tensors, offsets): a tail shared by robots
    with different heads is reused, and every derivation is its fresh derivation byte for byte.
    With floating-point parameters only a later run of the same robot reuses results (a sum of
    floats depends on the order of its terms, which follows the symbols' names)."""
    rng = np.random.default_rng(77)
    tail = random_model(rng, 2, aligned_axes_prob=0.3, exact=exact).bodies
    for seed in range(2):
        r = np.random.default_rng(seed)
        head = random_model(r, 1 + seed, aligned_axes_prob=0.5, exact=exact).bodies
        m = dataclasses.replace(random_model(r, 1, exact=exact), bodies=head + tail,
                                name=f"random-{seed}")
        want = text.render(derive(m), ("2", "3"))
        dyn, rep = derive_cached(m, tmp_path)
        assert text.render(dyn, ("2", "3")) == want
        if seed and exact:
            assert rep.memo.reused_by_key.get(rep.memo.keys[m.N - 1], 0) > 20
    dyn, rep = derive_cached(m, tmp_path)      # a later run
    assert rep.reused == rep.lookups and text.render(dyn, ("2", "3")) == want


def test_damaged_cache_files_and_entries_are_never_used(tmp_path):
    model = load("telegin-fig3")
    derive_cached(model, tmp_path)
    cache = ReuseCache(tmp_path)
    files = sorted(cache.root.glob("tails/*/*.json"))
    assert files
    files[0].write_text("{ not json")                           # a torn or foreign file
    data = json.loads(files[-1].read_text())
    for h in data["entries"]:
        data["entries"][h] = ["+(pNOPE,*(", 0.1]                 # entries that do not parse
    files[-1].write_text(json.dumps(data))
    dyn, rep = derive_cached(model, tmp_path)
    assert rep.memo.rejected > 0
    assert outputs(dyn) == fresh(model)


def test_canonical_text_round_trip():
    x, y = se.symbols("x y")
    exprs = [se.Float(0.1) * x ** 3 - se.Rational(2, 7) * se.sin(y) * x + se.pi * se.cos(x + y),
             (x + 1.2345678901234567) ** 2 / y, se.Integer(-3) * x * y + se.sqrt(2) * x]
    tok = {"px": x, "py": y}
    for e in exprs:
        t = encode(e, lambda s: "p" + str(s), {})
        back = decode(t, tok.__getitem__)
        assert back == e
        assert encode(back, lambda s: "p" + str(s), {}) == t
        assert str(back) == str(canonical(e))
    # equal expressions built in different orders: one text, one layout after canonical()
    a, b, c = se.symbols("I4y I5y I6y")
    assert canonical(se.Add(a, b, c)).args == canonical(se.Add(c, a, b)).args


def test_the_cache_folder_follows_the_environment(tmp_path, monkeypatch):
    monkeypatch.setenv("ANADYN_CACHE_DIR", str(tmp_path / "here"))
    assert reuse.default_cache_dir() == tmp_path / "here"
    assert ReuseCache().root.parent == tmp_path / "here"
    monkeypatch.delenv("ANADYN_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert reuse.default_cache_dir() == tmp_path / "xdg" / "anadyn"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert reuse.default_cache_dir() == reuse.Path.home() / ".cache" / "anadyn"


# -- concurrency -----------------------------------------------------------------------------
def _derive_in_child(args):
    name, folder, barrier = args
    model = load(name)
    barrier.wait()                                       # both start together
    dyn, rep = derive_cached(model, folder)
    return text.render(dyn), rep.cache.stored


def _write_in_child(args):
    folder, key, worker, n, barrier = args
    cache = ReuseCache(folder)
    b = cache._load(key)
    b.meta = {"first": f"worker {worker}", "scheme": []}
    barrier.wait()                                       # all writers start together
    for i in range(n):
        cache.record(key, f"{worker:02d}-{i:04d}", f"i{worker * 10000 + i}", 0.0)
        cache.save()
    return worker


def test_concurrent_derivations_share_one_cache_safely(tmp_path):
    """Two processes derive the same robot into one empty cache at once: both get the fresh
    equations, the files are whole, and a third run takes everything from the cache."""
    ctx = mp.get_context("spawn")
    with ctx.Manager() as manager, ctx.Pool(2) as pool:
        barrier = manager.Barrier(2)
        got = pool.map(_derive_in_child, [("telegin-fig3", str(tmp_path), barrier)] * 2)
    want = text.render(derive(load("telegin-fig3")))
    assert [t for t, _ in got] == [want, want]
    entries = 0
    for f in ReuseCache(tmp_path).root.glob("tails/*/*.json"):
        entries += len(json.loads(f.read_text())["entries"])   # every file is whole JSON
    assert entries == sum(n for _, n in got) > 0                # each result stored once
    assert not list(ReuseCache(tmp_path).root.glob("tails/*/*.tmp"))
    dyn, rep = derive_cached(load("telegin-fig3"), tmp_path)
    assert rep.reused == rep.lookups and text.render(dyn) == want


def test_concurrent_writers_of_one_key_lose_nothing(tmp_path):
    """Four processes merge 100 results each into the same file at the same time, one save per
    result: the file ends with all 400 (merge under a lock, write through a temporary file and
    os.replace), and is whole JSON throughout."""
    key = "ab" + "0" * 30
    ctx = mp.get_context("spawn")
    with ctx.Manager() as manager, ctx.Pool(4) as pool:
        barrier = manager.Barrier(4)
        pool.map(_write_in_child, [(str(tmp_path), key, w, 100, barrier) for w in range(4)])
    cache = ReuseCache(tmp_path)
    data = json.loads(cache.path(key).read_text())
    assert len(data["entries"]) == 400
    assert data["first"].startswith("worker ")
    assert not [p for p in os.listdir(cache.path(key).parent) if p.endswith(".tmp")]
