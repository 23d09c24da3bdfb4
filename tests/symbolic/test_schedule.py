"""The print order of straight-line statements (symbolic/schedule.py): a topological order that
keeps few values live, checked against the dependencies and against the order as written."""
import numpy as np
import pytest

from anadyn.codegen.c_backend import _sincos_pairs
from anadyn.symbolic.schedule import schedule
from tests.conftest import derived


def live_counts(defines, reads, order):
    """The number of values live after each statement of ``order`` (a value is live from the
    statement that defines it to its last reader)."""
    pos = {i: k for k, i in enumerate(order)}
    index = {d: i for i, d in enumerate(defines) if d is not None}
    last = {}
    for i, r in enumerate(reads):
        for x in r:
            if x in index:
                last[index[x]] = max(last.get(index[x], -1), pos[i])
    delta = [0] * (len(order) + 1)
    for j, end in last.items():
        delta[pos[j]] += 1
        delta[end] -= 1
    out, cur = [], 0
    for k in range(len(order)):
        cur += delta[k]
        out.append(cur)
    return out


def random_program(rng, n):
    """n statements: assignments v_i reading up to three earlier values or inputs, and stores
    (None) reading one or two values; the values read by nothing are stored at the end."""
    defines, reads = [], []
    for i in range(n):
        vals = [d for d in defines if d is not None]
        k = int(rng.integers(0, 4))
        r = {vals[int(j)] for j in rng.integers(0, len(vals), k)} if vals else set()
        r.add(f"in{int(rng.integers(0, 3))}")
        if vals and rng.random() < 0.2:
            defines.append(None)
        else:
            defines.append(f"v{i}")
        reads.append(r)
    read = set().union(*reads)
    for d in [d for d in defines if d is not None and d not in read]:
        defines.append(None)
        reads.append({d})
    return defines, reads


def test_order_is_a_permutation_that_respects_every_dependency():
    rng = np.random.default_rng(5)
    for n in (1, 2, 10, 200):
        defines, reads = random_program(rng, n)
        order = schedule(defines, reads)
        assert sorted(order) == list(range(len(defines)))
        pos = {i: k for k, i in enumerate(order)}
        index = {d: i for i, d in enumerate(defines) if d is not None}
        for i, r in enumerate(reads):
            for x in r:
                if x in index:
                    assert pos[index[x]] < pos[i]


def test_stores_follow_their_value_and_values_wait_for_their_use():
    # a, b computed first, stored last as written: the schedule stores each at once, and
    # computes b only after a's store has freed a
    defines = ["a", "b", None, None]
    reads = [{"x"}, {"y"}, {"a"}, {"b"}]
    assert schedule(defines, reads) == [0, 2, 1, 3]
    # ties by position: two independent chains keep their order
    assert schedule(["a", None, "b", None], [{"x"}, {"a"}, {"y"}, {"b"}]) == [0, 1, 2, 3]


def test_a_statement_that_frees_values_goes_before_one_that_frees_none():
    # a = f(x); b = g(x); c = h(y); w = a + b; out = w + c: once a and b are computed, w frees
    # both (Δ = −1) and is taken before c (Δ = +1), which is written before it
    defines = ["a", "b", "c", "w", None]
    reads = [{"x"}, {"x"}, {"y"}, {"a", "b"}, {"w", "c"}]
    order = schedule(defines, reads)
    assert order == [0, 1, 3, 2, 4]
    assert max(live_counts(defines, reads, order)) < max(
        live_counts(defines, reads, list(range(5))))


def test_a_forward_reference_is_refused():
    with pytest.raises(ValueError, match="statement 0 reads the value of statement 1"):
        schedule(["a", "b"], [{"b"}, {"x"}])


def test_the_order_does_not_depend_on_how_the_reads_are_listed():
    # the same statements with each one's operands listed in reverse (and repeated): the same
    # order — nothing rests on the iteration order of a set
    rng = np.random.default_rng(9)
    defines, reads = random_program(rng, 300)
    listed = [sorted(r, reverse=True) * 2 for r in reads]
    assert schedule(defines, reads) == schedule(defines, listed)


@pytest.mark.parametrize("robot", ["puma560", "telegin-fig2"])
def test_fewer_values_live_on_the_programs_printed(robot):
    # the C backend's statements of ∂τ and τ: the scheduled order holds fewer values live
    # than the program's own (outputs last) at the peak and on average (PUMA 560's ∂τ: peak
    # 181 → 157, mean −16 %)
    dyn = derived(robot)
    for name in ("tau_derivatives", "tau"):
        prog = dyn.program(name)
        _, rest = _sincos_pairs(prog)
        defines = [s for s, _ in rest] + [None] * len(prog.outputs)
        reads = [e.free_symbols for _, e in rest] + [e.free_symbols for e in prog.outputs]
        order = schedule(defines, reads)
        before = live_counts(defines, reads, list(range(len(defines))))
        after = live_counts(defines, reads, order)
        assert max(after) < max(before)
        assert sum(after) < (0.9 if name == "tau_derivatives" else 1.0) * sum(before)
