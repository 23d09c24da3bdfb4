"""The accumulations of a Jacobian (anadyn.symbolic.tangent): every vertex elimination against
forward accumulation — an independent computation, itself checked against differences and
Pinocchio in tests/dynamics/test_derivatives.py — on random straight-line programs and on the
programs of τ of robots, exactly (1e-12 relative)."""
import numpy as np
import pytest
import symengine as se

from anadyn import derive
from anadyn.symbolic.program import Program, weight
from anadyn.symbolic.tangent import (ELIMINATIONS, MODES, _cost, _Sums, differentiate, eliminated,
                                     searched)
from anadyn.verify.random_robots import random_model
from tests.conftest import derived


def _values(prog: Program, point: dict) -> np.ndarray:
    """The outputs of ``prog`` at ``point`` ({input symbol: float}), assignment by assignment."""
    env = {s: se.RealDouble(v) for s, v in point.items()}
    for s, e in prog.assignments:
        env[s] = se.RealDouble(float(e.xreplace({x: env[x] for x in e.free_symbols})))
    return np.array([float(se.sympify(e).xreplace({x: env[x] for x in se.sympify(e).free_symbols}))
                     for e in prog.outputs])


def _random_program(rng, n: int = 3, length: int = 40) -> Program:
    """A program over q, dq (n each) in the shape of a recursion: sines and cosines, rotations of
    pairs by a joint angle, products, squares, numbers, a sign(…), and n outputs that are sums
    of late assignments."""
    q = [se.Symbol(f"q{k + 1}") for k in range(n)]
    dq = [se.Symbol(f"dq{k + 1}") for k in range(n)]
    A, pool = [], list(dq)
    for k in range(n):
        A += [(se.Symbol(f"s{k + 1}"), se.sin(q[k])), (se.Symbol(f"c{k + 1}"), se.cos(q[k]))]
    pool.append(q[0])
    for i in range(length):
        k = int(rng.integers(n))
        s, c = A[2 * k][0], A[2 * k + 1][0]
        a, b, d = (pool[int(j)] for j in rng.integers(len(pool), size=3))
        num = se.Rational(int(rng.integers(1, 9)), int(rng.integers(1, 9)))
        kind = i % 6
        if kind == 0:                  # a rotation of (a, b) by q_k: two assignments
            x, y = se.Symbol(f"x{i}"), se.Symbol(f"y{i}")
            A += [(x, c * a + s * b), (y, c * b - s * a)]
            pool += [x, y]
            continue
        e = [a * b + num * d, a ** 2 - num * b, c * a - s * d + b, num * a + b * d,
             a * d + se.sign(b) * num][kind - 1]
        t = se.Symbol(f"t{i}")
        A.append((t, e))
        pool.append(t)
    outs = [se.Add(*pool[-1 - 2 * j: -4 - 2 * j: -1]) for j in range(n)]
    reads = tuple((x, "q", k) for k, x in enumerate(q)) + tuple((x, "dq", k)
                                                                 for k, x in enumerate(dq))
    return Program("f", ("q", "dq"), reads, tuple(A), tuple(outs), (n,), "", n_joints=n)


def _agree(prog: Program, rng, modes=MODES, states: int = 3) -> dict:
    """Each mode's derivative program against forward accumulation at random points:
    {mode: weight}."""
    ref = differentiate(prog, ("q", "dq"), name="d", doc="", mode="forward")
    progs = {m: differentiate(prog, ("q", "dq"), name="d", doc="", mode=m) for m in modes}
    for _ in range(states):
        point = {s: float(rng.normal()) for s, _, _ in ref.reads}
        want = _values(ref, point)
        scale = max(1.0, np.abs(want).max())
        for m, p in progs.items():
            got = _values(p, {s: point[s] for s, _, _ in p.reads})
            assert np.abs(got - want).max() <= 1e-12 * scale, m
    return {m: weight(p) for m, p in progs.items()}


@pytest.mark.parametrize("seed", range(6))
def test_every_elimination_agrees_with_forward_on_random_programs(seed):
    rng = np.random.default_rng(40 + seed)
    _agree(_random_program(rng, n=2 + seed % 3), rng)


@pytest.mark.parametrize("seed", range(3))
def test_every_elimination_agrees_with_forward_on_random_robots(seed):
    rng = np.random.default_rng(90 + seed)
    tau = derive(random_model(rng, 3 + seed)).program("tau")
    _agree(tau, rng, states=2)


def test_elimination_is_cheaper_than_forward_and_reverse_on_the_puma():
    """The PUMA 560's τ: every vertex elimination agrees with forward accumulation, and the one
    that ``auto`` keeps costs fewer operations than forward or reverse accumulation."""
    rng = np.random.default_rng(5)
    w = _agree(derived("puma560").program("tau"), rng, modes=MODES + ("auto",), states=2)
    assert w["auto"] == min(w[m] for m in MODES if m not in ("forward", "reverse"))
    assert w["auto"] < 0.9 * min(w["forward"], w["reverse"])


def test_every_intermediate_vertex_is_eliminated():
    """Whatever the order, only input → output edges are left: the Jacobian of a chain
    y = x·x·…·x (each vertex with one predecessor and one successor) is n·xⁿ⁻¹."""
    x = se.Symbol("x")
    A = [(se.Symbol("v1"), x * x)] + [(se.Symbol(f"v{i + 1}"), se.Symbol(f"v{i}") * x)
                                      for i in range(1, 6)]
    for kind in ELIMINATIONS:
        for order in (kind, kind + "-reverse"):
            new, rows = eliminated(A, [se.Symbol("v6")], [x], set(), order)
            env = {x: se.RealDouble(1.5)}
            for s, e in A + new:
                env[s] = se.RealDouble(float(e.xreplace(env)))
            assert abs(float(rows[0][0].xreplace(env)) - 7 * 1.5 ** 6) < 1e-12, order


def test_a_sum_is_written_with_a_named_sum_where_cheaper():
    """c·b − s·a is the named y = c·b − s·a; c·b − s·a + 3·d is y + 3·d; a sum sharing only one
    of y's terms stays as it is."""
    a, b, c, s, d, y = se.symbols("a b c s d y")
    sums = _Sums([(y, c * b - s * a)])
    assert sums.written(c * b - s * a) == y
    assert sums.written(-c * b + s * a) == -y
    assert sums.written(c * b - s * a + 3 * d) == y + 3 * d
    assert sums.written(c * b + s * d) == c * b + s * d


def _searched_rows_agree(prog: Program, rng, tries: int, states: int = 2) -> None:
    """The Jacobian of :func:`searched` itself (not only the cheapest of it and the greedy
    eliminations) against forward accumulation at random points."""
    ref = differentiate(prog, ("q", "dq"), name="d", doc="", mode="forward")
    N, n_out = prog.n_joints, len(prog.outputs)
    by = {(a, k): x for x, a, k in prog.reads}
    cols = [(b, k) for b, a in enumerate(("q", "dq")) for k in range(N) if (a, k) in by]
    wrt = [by[("q", "dq")[b], k] for b, k in cols]
    taken = {str(x) for x, _ in prog.assignments} | {str(x) for x, _, _ in prog.reads}
    new, rows = searched(prog.assignments, prog.outputs, wrt, taken,
                         lambda new, rows: _cost(new, rows, {}), tries)
    for _ in range(states):
        point = {x: float(rng.normal()) for x, _, _ in prog.reads}
        want = _values(ref, {x: point[x] for x, _, _ in ref.reads})
        env = {x: se.RealDouble(v) for x, v in point.items()}
        for x, e in list(prog.assignments) + list(new):
            env[x] = se.RealDouble(float(e.xreplace({y: env[y] for y in e.free_symbols})))
        got = np.zeros((2, n_out, N))
        for c, (b, k) in enumerate(cols):
            for i in range(n_out):
                got[b, i, k] = float(se.sympify(rows[i][c]).xreplace(env))
        got = got.ravel()
        assert np.abs(got - want).max() <= 1e-12 * max(1.0, np.abs(want).max())


@pytest.mark.parametrize("seed", range(4))
def test_the_searched_elimination_agrees_with_forward_on_random_programs(seed):
    rng = np.random.default_rng(70 + seed)
    _searched_rows_agree(_random_program(rng, n=2 + seed % 3), rng, tries=9)


def test_the_searched_elimination_agrees_with_forward_on_a_random_robot():
    rng = np.random.default_rng(77)
    _searched_rows_agree(derive(random_model(rng, 4)).program("tau"), rng, tries=6)


def test_a_search_finds_a_cheaper_derivative_of_the_puma_and_is_repeatable():
    """The PUMA 560's τ: 48 perturbed eliminations give a derivative of fewer operations than
    every greedy one (the program kept agrees with forward accumulation), the same program
    twice; and a search never keeps a dearer program than the greedy eliminations' best."""
    rng = np.random.default_rng(6)
    tau = derived("puma560").program("tau")
    w = _agree(tau, rng, modes=("auto",), states=2)
    got = differentiate(tau, ("q", "dq"), name="d", doc="", search=48)
    assert weight(got) < w["auto"]
    again = differentiate(tau, ("q", "dq"), name="d", doc="", search=48)
    assert (again.assignments, again.outputs) == (got.assignments, got.outputs)
    ref = differentiate(tau, ("q", "dq"), name="d", doc="", mode="forward")
    for _ in range(2):
        point = {x: float(rng.normal()) for x, _, _ in ref.reads}
        want = _values(ref, point)
        assert np.abs(_values(got, {x: point[x] for x, _, _ in got.reads}) - want).max() \
            <= 1e-12 * max(1.0, np.abs(want).max())
    small = _random_program(np.random.default_rng(3), n=2)
    for tries in (1, 4):
        assert weight(differentiate(small, ("q", "dq"), name="d", doc="", search=tries)) <= \
            weight(differentiate(small, ("q", "dq"), name="d", doc=""))


def _interleaved(base, inner, outs, n, order, perturbed=None):
    """The vertex elimination as it was written before the sequence was found on the edges
    alone: the greedy choice and the symbolic elimination interleaved, one heap (an independent
    reference for :func:`~anadyn.symbolic.tangent._eliminate`)."""
    import heapq

    from anadyn.symbolic.tangent import ZERO, _label, _trivial

    if perturbed is None:
        kind, rev, _ = order.partition("-reverse")
        lam = ELIMINATIONS[kind]
    else:
        lam, scale, ties = perturbed
        rev = ""
    pred = [d if d is None else dict(d) for d in base[0]]
    succ = [d if d is None else dict(d) for d in base[1]]
    new, name, sums = list(base[2]), base[3].copy(), base[4].copy()

    def factor(u, v):
        c = pred[v][u]
        if _trivial(c):
            return c
        c = pred[v][u] = succ[u][v] = _label(c, f"c{u}_{v}", sums, name, new)
        return c

    def eliminate(v):
        P, S = pred[v], succ[v]
        for u in list(P):
            a = factor(u, v)
            su = succ[u]
            for w in list(S):
                x = a * factor(v, w)
                old = su.get(w)
                su[w] = pred[w][u] = x if old is None else old + x
            del su[v]
        for w in S:
            del pred[w][v]
        pred[v] = succ[v] = None

    def markowitz(v):
        P, S = pred[v], succ[v]
        m = len(P) * len(S)
        have = sum(len(succ[u].keys() & S.keys()) for u in P)
        return m + lam * (m - have - len(P) - len(S)) if lam else m

    degree = markowitz if perturbed is None else (lambda v: markowitz(v) * scale[v])
    tie = {v: (-v if rev else v) for v in inner} if perturbed is None else ties
    heap = [(degree(v), tie[v], v) for v in inner]
    heapq.heapify(heap)
    live = set(inner)
    while heap:
        deg, rank, v = heapq.heappop(heap)
        if v not in live:
            continue
        if degree(v) != deg:
            heapq.heappush(heap, (degree(v), rank, v))
            continue
        near = [u for u in pred[v] if u in live] + [w for w in succ[v] if w in live]
        eliminate(v)
        live.discard(v)
        for x in near:
            heapq.heappush(heap, (degree(x), tie[x], x))
    return new, [[pred[o].get(k, ZERO) for k in range(n)] for o in outs]


def _graph_of(prog: Program):
    from anadyn.symbolic.tangent import _graph

    N = prog.n_joints
    by = {(a, k): x for x, a, k in prog.reads}
    wrt = [by[a, k] for a in ("q", "dq") for k in range(N) if (a, k) in by]
    taken = {str(x) for x, _ in prog.assignments} | {str(x) for x, _, _ in prog.reads}
    return _graph(prog.assignments, prog.outputs, wrt, taken), wrt, taken


def _same(a, b) -> bool:
    """Two (new assignments, rows) alike, names and the layout of every sum included."""
    return [(str(s), str(e)) for s, e in a[0]] == [(str(s), str(e)) for s, e in b[0]] and \
        [[str(x) for x in r] for r in a[1]] == [[str(x) for x in r] for r in b[1]]


@pytest.mark.parametrize("which", ["random0", "random1", "random2", "puma560"])
def test_the_sequence_found_on_the_edges_eliminates_as_the_interleaved_greedy_choice(which):
    # every greedy order and perturbed ones (as the search draws them): the same assignments,
    # names and rows as the reference that chooses while it eliminates
    import random

    from anadyn.symbolic.tangent import _eliminate

    prog = derived("puma560").program("tau") if which == "puma560" else \
        _random_program(np.random.default_rng(20 + int(which[-1])), n=2 + int(which[-1]))
    (base, inner, outs), wrt, _ = _graph_of(prog)
    for order in MODES[2:]:
        assert _same(_eliminate(base, inner, outs, len(wrt), order),
                     _interleaved(base, inner, outs, len(wrt), order)), order
    rng = random.Random(1)
    for lam in (0, 1, 3):
        perturbed = (lam, {v: 1 + 0.3 * rng.random() for v in inner},
                     {v: rng.random() for v in inner})
        assert _same(_eliminate(base, inner, outs, len(wrt), None, perturbed),
                     _interleaved(base, inner, outs, len(wrt), None, perturbed)), lam


def test_orders_of_one_sequence_are_eliminated_once(monkeypatch):
    # the eliminations of one graph in several orders: each order's result is the one it gives
    # alone, and a sequence met again (a chain: every order is the same) is not run again
    import anadyn.symbolic.tangent as tg

    prog = _random_program(np.random.default_rng(24), n=3)
    (base, inner, outs), wrt, taken = _graph_of(prog)
    together = eliminated(prog.assignments, prog.outputs, wrt, taken, MODES[2:])
    for order, got in zip(MODES[2:], together):
        assert _same(got, eliminated(prog.assignments, prog.outputs, wrt, taken, order)), order
    x = se.Symbol("x")
    chain = [(se.Symbol("v1"), x * x)] + [(se.Symbol(f"v{i + 1}"), se.Symbol(f"v{i}") * x)
                                          for i in range(1, 6)]
    runs = []
    run = tg._eliminated_in
    monkeypatch.setattr(tg, "_eliminated_in", lambda *a: runs.append(a[-1]) or run(*a))
    got = eliminated(chain, [se.Symbol("v6")], [x], set(), MODES[2:])
    assert len(runs) == 1 and all(g is got[0] for g in got)


def test_a_search_given_the_greedy_best_gives_what_it_gives_alone(monkeypatch):
    # ``greedy``: the program of the same call without the search, not accumulated again
    import anadyn.symbolic.tangent as tg

    tau = derived("ur5").program("tau")
    alone = differentiate(tau, ("q", "dq"), name="d", doc="", search=12)
    greedy = differentiate(tau, ("q", "dq"), name="d", doc="")
    accumulated = tg._accumulated
    monkeypatch.setattr(tg, "_accumulated", lambda *a: pytest.fail("accumulated again"))
    given = differentiate(tau, ("q", "dq"), name="d", doc="", search=12, greedy=greedy)
    assert (given.assignments, given.outputs, given.reads) == \
        (alone.assignments, alone.outputs, alone.reads)
    with pytest.raises(ValueError):
        differentiate(tau, ("q", "dq"), name="other", doc="", search=12, greedy=greedy)
    monkeypatch.setattr(tg, "_accumulated", accumulated)


def _costs(prog: Program) -> list:
    """Mode "auto"'s ranking: the operations before CSE of each order of MODES on ``prog``."""
    import anadyn.symbolic.tangent as tg

    ranked = []
    accumulated = tg._accumulated

    def recorded(*a):
        got = accumulated(*a)
        ranked.extend(got if isinstance(a[-1], tuple) else [got])
        return got

    tg._accumulated = recorded
    try:
        differentiate(prog, ("q", "dq"), name="d", doc="")
    finally:
        tg._accumulated = accumulated
    memo: dict = {}
    return [_cost(*o, memo) for o in ranked]


@pytest.mark.parametrize("seed", range(4))
def test_the_orders_compared_can_be_fewer(seed):
    # mode "auto" over a subset of MODES holding the winner among all of them gives the program
    # of all of them, whatever the order the subset is given in; without the winner, the
    # program of the cheapest of the subset's; an unknown order or none is refused
    prog = _random_program(np.random.default_rng(60 + seed), n=2 + seed % 2)
    costs = _costs(prog)
    assert len(costs) == len(MODES)
    win = costs.index(min(costs))
    full = differentiate(prog, ("q", "dq"), name="d", doc="")
    others = [m for k, m in enumerate(MODES) if k != win]
    for subset in ((MODES[win],), (MODES[win],) + tuple(others[::2]),
                   tuple(others[1::2]) + (MODES[win],)):
        got = differentiate(prog, ("q", "dq"), name="d", doc="", modes=subset)
        assert (got.assignments, got.outputs) == (full.assignments, full.outputs), subset
    rest = [costs[MODES.index(m)] for m in others]
    second = others[rest.index(min(rest))]
    got = differentiate(prog, ("q", "dq"), name="d", doc="", modes=tuple(others))
    alone = differentiate(prog, ("q", "dq"), name="d", doc="", mode=second)
    assert (got.assignments, got.outputs) == (alone.assignments, alone.outputs)
    for bad in ((), ("markowitz", "markowitz-fill3"), "reverse"):
        with pytest.raises(ValueError):
            differentiate(prog, ("q", "dq"), name="d", doc="", modes=bad)


def test_each_distinct_accumulation_is_costed_once_and_one_alone_not_at_all(monkeypatch):
    # eliminations in one sequence give one pair (new assignments, rows), costed once; an
    # accumulation without a rival is not costed; the program is the first of the cheapest
    import anadyn.symbolic.tangent as tg

    costed, ranked = [], []
    cost, accumulated = tg._cost, tg._accumulated
    monkeypatch.setattr(tg, "_cost", lambda *a: costed.append(a[:2]) or cost(*a))

    def recorded(*a):
        got = accumulated(*a)
        ranked.extend(got if isinstance(a[-1], tuple) else [got])
        return got

    monkeypatch.setattr(tg, "_accumulated", recorded)
    x, dx = se.Symbol("x"), se.Symbol("dx")
    chain = [(se.Symbol("v1"), x * x * dx)] + [(se.Symbol(f"v{i + 1}"),
                                                se.Symbol(f"v{i}") * x + dx)
                                               for i in range(1, 6)]
    prog = Program("f", ("q", "dq"), ((x, "q", 0), (dx, "dq", 0)), tuple(chain),
                   (se.Symbol("v6"),), (1,), "", n_joints=1)
    got = differentiate(prog, ("q", "dq"), name="d", doc="", modes=MODES[2:])
    assert len(ranked) == len(MODES) - 2 and all(o is ranked[0] for o in ranked)
    assert costed == []                 # every elimination of a chain is one sequence
    alone = differentiate(prog, ("q", "dq"), name="d", doc="", mode=MODES[2])
    assert (got.assignments, got.outputs) == (alone.assignments, alone.outputs)
    ranked.clear()
    differentiate(prog, ("q", "dq"), name="d", doc="", modes=("reverse",))
    assert len(ranked) == 1 and costed == []
    for seed in range(3):
        prog = _random_program(np.random.default_rng(80 + seed), n=3)
        ranked.clear()
        costed.clear()
        got = differentiate(prog, ("q", "dq"), name="d", doc="")
        distinct = list({id(o): o for o in ranked}.values())
        assert len(costed) == len(distinct) and \
            sorted(map(id, (c[0] for c in costed))) == sorted(id(o[0]) for o in distinct)
        memo: dict = {}
        costs = [cost(*o, memo) for o in ranked]
        win = MODES[costs.index(min(costs))]
        alone = differentiate(prog, ("q", "dq"), name="d", doc="", mode=win)
        assert (got.assignments, got.outputs) == (alone.assignments, alone.outputs), seed
