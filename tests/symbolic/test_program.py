"""The elimination of common subexpressions in pieces (long lists: the programs of form 3 of
a large model) against the expressions it eliminates: the temporaries and reduced expressions
evaluate to the expressions themselves, cost no more than each piece's own CSE, and what the
pieces share is computed once."""
import random

import symengine as se

import anadyn.symbolic.program as program
from anadyn.symbolic.ops import Ops, count_ops

SYMS = se.symbols("a b c d e f g h s1 c1 x0 x2")      # x0, x2: names the temporaries skip


def _expressions(seed: int, n: int) -> list:
    """``n`` random sums of products over SYMS, drawn from a small pool of shared
    subexpressions (so that pieces share some and repeat some)."""
    rng = random.Random(seed)
    pool = []
    for _ in range(30):
        x, y, z = rng.sample(SYMS, 3)
        pool.append(rng.choice([x * y, x + y, x * y * z, x * y + z, (x + y) * z,
                                se.Rational(rng.randint(1, 5), rng.randint(1, 4)) * x * y]))
    out = []
    for _ in range(n):
        terms = [rng.choice(pool) * rng.choice(SYMS) + rng.choice(pool)
                 for _ in range(rng.randint(1, 4))]
        out.append(se.expand(se.Add(*terms)) if rng.random() < 0.3 else se.Add(*terms))
    return out


def _values(assignments, exprs, point) -> list:
    """The values of ``exprs`` at ``point`` after the assignments, in order."""
    env = dict(point)

    def value(e):
        return float(e.xreplace({s: se.RealDouble(env[s]) for s in e.free_symbols}))

    for s, e in assignments:
        env[s] = value(e)
    return [value(e) for e in exprs]


def _ops(temps, reduced) -> Ops:
    total = Ops()
    for _, e in temps:
        total += count_ops(e)
    for e in reduced:
        total += count_ops(e)
    return total


def test_pieces_compute_the_expressions_and_share_what_they_have_in_common(monkeypatch):
    monkeypatch.setattr(program, "CSE_BLOCK", 40)
    exprs = _expressions(3, 130)
    tail = [10, 10, 5]                  # the last 25 on their own, in three pieces
    taken = {"x1", "x3"}
    temps, reduced = program.eliminate_common(exprs, taken, tail)
    assert len(reduced) == len(exprs)
    names = [str(s) for s, _ in temps]
    assert len(set(names)) == len(names)
    assert not set(names) & (taken | {"x0", "x2"} | {str(s) for s in SYMS})
    order = program._order(temps, [], reduced)
    assert len(order) == len(temps)     # every temporary assigned once, before it is read
    rng = random.Random(5)
    for _ in range(3):
        point = {s: rng.uniform(-2, 2) for s in SYMS}
        want = _values([], exprs, point)
        got = _values(order, reduced, point)
        for x, y in zip(got, want):
            assert abs(x - y) <= 1e-12 * max(1.0, abs(y))
    # each piece by SymEngine's CSE alone, nothing shared between them: never cheaper
    bounds = [0, 20, 40, 60, 80, 100, 105, 115, 125, 130]
    alone = Ops()
    for i, j in zip(bounds, bounds[1:]):
        alone += _ops(*se.cse(exprs[i:j]))
    mine = _ops(temps, reduced)
    assert mine.mul <= alone.mul and mine.add <= alone.add
    assert mine.mul + mine.add < alone.mul + alone.add
    # deterministic: the same temporaries and reduced expressions again
    again = program.eliminate_common(exprs, taken, tail)
    assert again == (temps, reduced)


def test_a_subtree_in_two_pieces_is_computed_once(monkeypatch):
    a, b, c, d = se.symbols("a b c d")
    monkeypatch.setattr(program, "CSE_BLOCK", 2)
    # (a + b)·c occurs once in each of the three pieces: no piece's CSE names it
    exprs = [(a + b) * c + d, (a + b) * c - a, se.sin((a + b) * c)]
    temps, reduced = program.eliminate_common(exprs, set(), (1,))
    assert [e for _, e in temps] == [(a + b) * c]
    x = temps[0][0]
    assert reduced == [x + d, x - a, se.sin(x)]
    # a temporary of an earlier piece is the one used where a later piece repeats it
    monkeypatch.setattr(program, "CSE_BLOCK", 1)
    exprs = [(a + b) ** 2 + (a + b), (c + d) * (a + b) + (a + b) * d]
    temps, reduced = program.eliminate_common(exprs, set(), (1,))
    assert [e for _, e in temps] == [a + b]
    assert _ops(temps, reduced).add == 1 + 1 + 1 + 1


def test_rows_of_the_outputs():
    assert program._rows(9, 3) == [3, 3, 3]
    assert program._rows(7, 3) == [3, 3, 1]
    assert program._rows(4, 4) == [4]
    assert program._rows(2, 0) == [1, 1]


def test_without_a_tail_the_blocks_are_of_cse_block(monkeypatch):
    """Without ``tail`` a long list is cut in blocks of CSE_BLOCK (as before pieces were found
    to share): what each block's CSE gives, then what the blocks share, never dearer."""
    monkeypatch.setattr(program, "CSE_BLOCK", 30)
    exprs = _expressions(8, 95)
    pieces = []
    cse = se.cse
    monkeypatch.setattr(program.se, "cse", lambda xs: pieces.append(len(xs)) or cse(xs))
    temps, reduced = program.eliminate_common(exprs, set())
    assert pieces == [30, 30, 30, 5]
    monkeypatch.setattr(program.se, "cse", cse)
    alone = Ops()
    for i in range(0, 95, 30):
        alone += _ops(*cse(exprs[i:i + 30]))
    mine = _ops(temps, reduced)
    assert mine.mul <= alone.mul and mine.add <= alone.add
    point = {s: random.Random(2).uniform(-2, 2) for s in SYMS}
    got = _values(program._order(temps, [], reduced), reduced, point)
    for x, y in zip(got, _values([], exprs, point)):
        assert abs(x - y) <= 1e-12 * max(1.0, abs(y))


def test_clashing_temporaries_are_renamed_as_by_the_whole_renaming(monkeypatch):
    # temporaries named as symbols that are taken (x0, x1, … of a program being differentiated)
    # become t0, t1, …: each expression renamed through the renamings of its own symbols only is
    # the expression the whole renaming gives, its sums' terms in the same order; every
    # expression goes through xreplace, one with none of them too
    exprs = _expressions(11, 40)
    taken = {f"x{k}" for k in range(200)}
    calls = []
    renamed = program._renamed
    monkeypatch.setattr(program, "_renamed", lambda e, ren: calls.append(ren) or renamed(e, ren))
    temps, reduced = program.eliminate_common(exprs, taken)
    repl, red = se.cse(list(exprs))
    assert len(calls) == len(repl) + len(red) and len(repl) > 3
    ren = calls[0]
    assert sorted(map(str, ren.values())) == sorted(f"t{k}" for k in range(len(ren)))
    want = [(ren.get(s, s), e.xreplace(ren)) for s, e in repl], [e.xreplace(ren) for e in red]
    assert [(str(s), str(e)) for s, e in temps] == [(str(s), str(e)) for s, e in want[0]]
    assert [str(e) for e in reduced] == [str(e) for e in want[1]]
    assert all(not str(s).startswith("x") for s, _ in temps)
