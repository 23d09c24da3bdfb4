"""What makes a large derivation faster (issue 13) computes what the plain computation does:
``fast_cost`` against a reference that strips top-down, the shared simplification cache against
no cache, and the cache's promise — each choice of ``simplify_core`` is made once per run."""
from collections import Counter

import numpy as np
import symengine as se

import anadyn.symbolic.trig as trig
from anadyn.derivation import derive
from anadyn.symbolic.algebra import has_float
from anadyn.symbolic.defs import PARAM
from anadyn.symbolic.ops import cost
from anadyn.symbolic.trig import fast_cost, simplify
from anadyn.verify.random_robots import random_model
from tests.conftest import derived


def _reference_fast_cost(e, is_slow):
    """The cost with every subexpression of slow symbols only replaced by one symbol, stripped
    top-down (free symbols computed at every node, every sum and product rebuilt)."""
    slow = se.Symbol("_slow_")

    def strip(x):
        if x.is_Atom:
            return x
        syms = x.free_symbols
        if syms and all(is_slow(s) for s in syms):
            return slow
        return type(x)(*[strip(a) for a in x.args]) if (x.is_Add or x.is_Mul or x.is_Pow) \
            else x
    return cost(strip(e))


def test_fast_cost_matches_the_top_down_strip():
    dyn = derived("telegin-fig2")
    is_slow = lambda s: dyn.defs.level(s) == PARAM  # noqa: E731
    exprs = [d.expr for d in dyn.defs] + [se.expand(dyn.defs.inline(e)) for e in dyn.G]
    exprs += [x for p in dyn.programs[:4] for _, x in p.assignments]
    assert len(exprs) > 200
    assert any(fast_cost(e, is_slow) < cost(e) for e in exprs)   # something is stripped
    for e in exprs:
        assert fast_cost(e, is_slow) == _reference_fast_cost(e, is_slow), e


def test_fast_cost_counts_what_the_strip_merges():
    """Slow subtrees that become equal once stripped merge (l1²·c2 + l2²·c2 → 2·_slow_·c2, one
    operation fewer) or cancel (s1·l1² − s1·l2² → 0): counted as the stripped tree is, also with
    one memo shared by several expressions (as the candidates of one simplification share it)."""
    l1, l2, m, s1, c2 = se.symbols("l1 l2 m s1 c2")
    slow = {l1, l2, m}
    is_slow = slow.__contains__
    exprs = [c2 * l1**2 + c2 * l2**2, s1 * l1**2 - s1 * l2**2 + c2,
             c2 * (s1 * l1**2 - s1 * l2**2 + m * s1) + s1, (c2 + l1 * l2) / (m + l1) + s1 / l2,
             se.sin(s1 + l1**2) * (l1 + l2) ** 2 * c2 ** 3 + 2 * c2 * (l1 + m) ** -2,
             (s1 * l1**2 + 1) ** 3 + s1 ** se.Rational(1, 2) * (l1 + l2) ** se.Rational(-1, 2)]
    assert fast_cost(exprs[0], is_slow) == 2 and fast_cost(exprs[1], is_slow) == 0
    memo: dict = {}
    for e in exprs + [se.expand(e) for e in exprs]:
        assert fast_cost(e, is_slow) == _reference_fast_cost(e, is_slow), e
        assert fast_cost(e, is_slow, memo) == _reference_fast_cost(e, is_slow), e
        assert fast_cost(e, is_slow) == cost(trig._strip(e, is_slow)[0]), e    # its docstring


def test_a_sum_without_shared_fast_parts_groups_to_itself():
    # simplify_core leaves out the grouped form where no two terms share their fast part,
    # as it would be the expanded form again; elsewhere it is group's
    dyn = derived("telegin-fig2")
    is_slow = lambda s: dyn.defs.level(s) == PARAM  # noqa: E731
    exprs = [se.expand(d.expr) for d in dyn.defs] + [se.expand(dyn.defs.inline(e)) for e in dyn.G]
    l1, l2, c2, s2 = se.symbols("l1 l2 c2 s2")
    exprs += [l1 * c2 + l2 * c2 + s2, l1 * l2 + l1 + 3 * c2]    # shared: c2; the slow-only terms
    slow = {"l1", "l2"}
    is_slow = lambda s, f=is_slow: str(s) in slow or f(s)  # noqa: E731
    left = 0
    for e in exprs:
        g = trig._regrouped(e, is_slow)
        if g is None:
            left += 1
            assert trig.group(e, is_slow) == e, e
        else:
            assert g == trig.group(e, is_slow), e
    assert 0 < left < len(exprs) - 2


def test_cached_simplify_gives_what_simplify_gives():
    dyn = derived("stanford")
    is_slow = lambda s: dyn.defs.level(s) == PARAM  # noqa: E731
    pairs = dyn.frames.pairs
    cache: dict = {}
    exprs = [se.expand(dyn.defs.inline(e, max_level=2)) for e in dyn.h_quasi]
    exprs += [d.expr for d in dyn.defs if d.level > PARAM][:300]
    for e in exprs + exprs:              # the second pass is answered from the cache
        assert simplify(e, pairs, is_slow, cache=cache) == simplify(e, pairs, is_slow)
    assert 0 < len(cache) <= len(exprs)


def test_each_choice_of_simplify_is_made_once(monkeypatch):
    """A model and its regrouped twin share the choices of ``simplify_core``: none is computed
    twice in one derivation, and some are answered for the twin from the model's."""
    made: Counter = Counter()
    core = trig.simplify_core

    def counted(e, pairs, is_slow=None, max_size=400):
        slow = None if is_slow is None else frozenset(s for s in e.free_symbols if is_slow(s))
        made[(e, tuple(pairs), slow, max_size)] += 1
        return core(e, pairs, is_slow, max_size)

    asked = Counter()
    simp = trig.simplify

    def counted_simplify(e, *a, **k):
        asked[0] += 1
        return simp(e, *a, **k)

    monkeypatch.setattr(trig, "simplify_core", counted)
    monkeypatch.setattr("anadyn.symbolic.algebra.simplify", counted_simplify)
    derive(random_model(np.random.default_rng(7), 4))
    assert made and max(made.values()) == 1
    assert sum(made.values()) < asked[0]


def test_form3_programs_from_the_twin_alone_for_large_models(monkeypatch):
    """From TWIN_ONLY_FROM bodies on, the model's own h3, gyro and C are not built (only the
    regrouped twin's), and those programs still give h (against the reference Newton–Euler),
    the gyroscopic forces (no power) and h = C q̇.  TWIN_ONLY_FROM is lowered so that a 3-body
    chain runs the rule, and CSE_BLOCK so that its programs are eliminated block by block (τ
    against the reference too)."""
    import anadyn.derivation.code as code
    import anadyn.symbolic.program as program
    from anadyn.numeric import reference as ref
    from anadyn.numeric.evaluate import Evaluator

    built: list = []
    build = program.build

    def counted(dyn, f, **k):
        built.append((f.name, "params" in k))
        return build(dyn, f, **k)

    together = program.build_together

    def counted_together(dyn, fs, **k):
        built.extend((f.name, "together") for f in fs)
        return together(dyn, fs, **k)

    monkeypatch.setattr(code, "TWIN_ONLY_FROM", 3)
    monkeypatch.setattr(program, "build", counted)
    monkeypatch.setattr(program, "build_together", counted_together)
    monkeypatch.setattr(program, "CSE_BLOCK", 25)
    blocks = []
    by_blocks = program._eliminate_by_blocks
    monkeypatch.setattr(program, "_eliminate_by_blocks",
                        lambda exprs, taken, tail=(): blocks.append(len(exprs))
                        or by_blocks(exprs, taken, tail))
    model = random_model(np.random.default_rng(11), 3)
    dyn = derive(model)
    own = {name for name, twin in built if twin is False}
    twin = {name for name, is_twin in built if is_twin is True}
    joint = [name for name, how in built if how == "together"]
    assert own.isdisjoint(code.TWIN_ONLY) and twin.isdisjoint(code.TWIN_ONLY)
    assert sorted(joint) == sorted(code.TWIN_ONLY)     # once each, in one elimination
    assert {"tau", "H", "fd"} <= own                   # the others are still compared
    assert blocks and max(blocks) > 25
    ev, nm = Evaluator(dyn), model.numeric()
    rng = np.random.default_rng(3)
    for _ in range(3):
        q, dq = rng.uniform(-2, 2, 3), rng.uniform(-2, 2, 3)
        ddq = rng.uniform(-2, 2, 3)
        tau = ref.rnea(nm, q, dq, ddq)
        assert np.allclose(ev.tau(q, dq, ddq), tau, rtol=1e-9, atol=1e-9 * np.abs(tau).max())
        h = ref.bias(nm, q, dq)
        assert np.allclose(ev.h3(q, dq), h, rtol=1e-9, atol=1e-9 * np.abs(h).max())
        assert np.allclose(ev.C(q, dq) @ dq, h, rtol=1e-9, atol=1e-9 * np.abs(h).max())
        assert abs(ev.gyro(q, dq) @ dq) <= 1e-9 * np.abs(h).max() * np.abs(dq).max()


def test_programs_built_together_compute_what_each_alone_computes():
    """build_together (one closure, one CSE) gives programs equal in value to build's, each
    reading only what it needs."""
    from anadyn.dynamics.functions import standard_functions
    from anadyn.numeric.closure import compile_program
    from anadyn.numeric.evaluate import parameter_vector
    from anadyn.symbolic.program import build, build_together

    model = random_model(np.random.default_rng(12), 4, joint_types=("revolute", "helical"))
    dyn = derive(model)
    fs = standard_functions(dyn, ["h3", "gyro", "C", "G"])
    joint = build_together(dyn, fs)
    p = parameter_vector(dyn)[1]
    rng = np.random.default_rng(5)
    for f, a in zip(fs, joint):
        b = build(dyn, f)
        assert a.name == b.name and a.shape == b.shape and a.inputs == b.inputs
        assert {r[0] for r in a.reads} == {r[0] for r in b.reads}
        fa, fb = compile_program(a, p), compile_program(b, p)
        for _ in range(3):
            args = [rng.uniform(-2, 2, dyn.N) for _ in a.inputs]
            x, y = np.asarray(fa(*args)), np.asarray(fb(*args))
            assert np.allclose(x, y, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(y).max()))
    assert all(len(a.assignments) > 0 for a in joint)


def test_the_quick_question_of_grouping_is_the_grouping_question():
    """``_shares_fast_part`` (fast factors as a tuple, no product built) answers whether two
    terms share their fast part exactly as ``_by_fast_factors``' groups do."""
    dyn = derived("telegin-fig2")
    is_slow = lambda s: dyn.defs.level(s) == PARAM  # noqa: E731
    exprs = [se.expand(d.expr) for d in dyn.defs] + [se.expand(dyn.defs.inline(e)) for e in dyn.G]
    l1, l2, c2, s2 = se.symbols("l1 l2 c2 s2")
    exprs += [l1 * c2 + l2 * c2 + s2, l1 * l2 + l1 + 3 * c2, c2 + 2 * c2 * l1, l1 + l2 + s2,
              c2 ** 2 * l1 + c2 ** 2 + c2 * s2, 3 * c2 * s2 ** 2 - l2 * s2 ** 2 * c2]
    slow = {"l1", "l2"}
    is_slow = lambda s, f=is_slow: str(s) in slow or f(s)  # noqa: E731
    answers = set()
    for e in exprs:
        groups, order = trig._by_fast_factors(e, is_slow)
        want = len(order) < len(trig._terms(e))
        assert trig._shares_fast_part(e, is_slow) == want, e
        answers.add(want)
    assert answers == {True, False}


def test_the_algebras_keep_each_symbols_slowness():
    """The algebras' ``is_slow`` keeps each known symbol's answer (the level of a defined symbol
    never changes) and is "of parameter level" for every symbol; a symbol it does not know is
    answered afresh, and once defined gets its own level's answer."""
    from anadyn.symbolic.algebra import PlainAlgebra

    dyn = derived("stanford")
    defs = dyn.defs.child()
    alg = PlainAlgebra(defs, dyn.frames.pairs)
    syms = list(dyn.params) + list(dyn.q) + list(dyn.dq) + [d.symbol for d in defs]
    for s in syms + syms:
        assert alg._is_slow(s) == (defs.level(s) == PARAM), s
    new = se.Symbol("fresh_w")
    assert alg._is_slow(new)                       # unknown: parameter level, not kept
    sym = defs.define("fresh_w", dyn.dq[0] * dyn.q[1] + dyn.dq[1], "omega")
    assert not alg._is_slow(sym) and alg._is_slow.memoised


def test_simplify_core_with_the_algebras_cost_memo_chooses_what_it_chooses_without():
    """One memo of stripped costs kept across the simplifications of an algebra (its
    ``is_slow``) gives the choices a fresh memo per call gives, repeated or not."""
    from anadyn.symbolic.algebra import ChannelAlgebra

    dyn = derived("stanford")
    pairs = dyn.frames.pairs
    alg = ChannelAlgebra(dyn.defs.child(), pairs)
    plain = lambda s: dyn.defs.level(s) == PARAM  # noqa: E731
    exprs = [se.expand(dyn.defs.inline(e, max_level=2)) for e in dyn.h_quasi]
    exprs += [d.expr for d in dyn.defs if d.level > PARAM][:300]
    exprs += [e * d.expr for e, d in zip(exprs[:40], list(dyn.defs)[-40:])]
    chosen = 0
    for e in exprs + exprs:
        a = trig.simplify_core(e, pairs, alg._is_slow)
        assert a == trig.simplify_core(e, pairs, plain), e
        chosen += a is not None
    assert chosen > 0 and len(alg._is_slow.cost_memo) > 0


def _layout(e):
    """``e`` as nested tuples in the order SymEngine iterates its arguments (which printers and
    CSE follow; ``str`` sorts the terms of a sum itself)."""
    if e.is_Atom:
        return str(e)
    return (type(e).__name__,) + tuple(_layout(a) for a in e.args)


def test_simplify_through_a_renaming_is_simplify():
    """``simplify_renamed`` — the choice made on the expression with some fast symbols renamed,
    renamed back — gives simplify's result, layout included, also where the choice is that of
    another expression with the same template (a renaming of this one, kept in the cache)."""
    dyn = derived("stanford")
    pairs = dyn.frames.pairs
    trig_syms = {x for p in pairs for x in p}

    def is_slow(s):
        return not str(s).endswith("_copy") and dyn.defs.level(s) == PARAM

    exprs = [se.expand(dyn.defs.inline(e, max_level=2)) for e in dyn.h_quasi]
    exprs += [d.expr for d in dyn.defs if d.level > PARAM][:300]
    exprs += [e * d.expr for e, d in zip(exprs[:40], list(dyn.defs)[-40:])]
    exprs = [e for e in exprs if not e.is_Atom and not has_float(e)]
    cache: dict = {}
    chosen = calls = 0
    for e in exprs:
        fast = sorted([s for s in e.free_symbols if not is_slow(s) and s not in trig_syms],
                      key=str)
        if not fast:
            continue
        ren = {s: se.Dummy(f"t{i}") for i, s in enumerate(fast)}
        held = set(ren.values())
        slow = frozenset(s for s in e.free_symbols if is_slow(s))
        copy = {s: se.Symbol(f"{s}_copy") for s in fast}
        for x, r in ((e, ren), (e.xreplace(copy), {copy[s]: h for s, h in ren.items()})):
            got = trig.simplify_renamed(x, r, slow, pairs, is_slow,
                                        lambda s: False if s in held else is_slow(s),
                                        cache=cache)
            want = simplify(x, pairs, is_slow)
            assert got == want and _layout(got) == _layout(want), x
            chosen += got is not x
            calls += 1
    assert chosen > 0 and len(cache) <= calls / 2
