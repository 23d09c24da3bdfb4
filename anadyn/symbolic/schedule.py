"""The order in which a straight-line function's statements are printed: fewer values live.

A program (:mod:`anadyn.symbolic.program`) lists its assignments in an order of the derivation
(the recursion's, then its derivative's) and its outputs last, so every value an output reads
stays live from where it is computed to the end of the function.  Compilers keep the order of a
straight-line body nearly as written (GCC schedules x86 code after register allocation only),
so in a long function (∂τ of a 6- or 7-body arm: 900 statements, 100–170 values live at once
against 32 vector registers) most of what is live is spilled to the stack and loaded back.

:func:`schedule` reorders the statements — assignments ``x = f(…)`` and stores ``out[i] = f(…)``
— as a list scheduler that keeps the number of live values low: among the statements whose
operands are all computed, it takes the one that changes the live count the least,

    Δ(s) = [s defines a value that is read later] − #{operands of s read by s last},

ties going to the statement written first; each store is thus made as soon as its value can be,
and a value is computed when what it frees pays for it.  The printed operations are the same,
in an order that respects every dependency; only the order of independent statements changes
(the same text each run: every choice is by Δ, then by position).  Measured on the ∂τ of
random6 (GCC 12, ``-O3 -march=native``): 1574 → 1179 stack accesses, the mean live count
167 → 100, 32.5 → 26.7 KB of machine code, 0.59–0.66 → 0.44–0.49 of the time of CasADi's AD
(``bench/deriv_bench.py``; a function longer than the instruction cache takes a time that
follows its bytes of code).
"""
from __future__ import annotations

import heapq


def schedule(defines, reads) -> list[int]:
    """The order (a permutation of ``range(n)``) in which to print n statements.

    ``defines[i]``: the value statement i defines (any hashable; None for a store), ``reads[i]``:
    the values it reads (those no statement defines — inputs — are ignored).  Every statement
    comes after those that define what it reads (the given order must be one such order); of
    the statements ready at each step the one of least Δ (module docstring) is taken, the first
    written of equals.
    """
    n = len(defines)
    index = {d: i for i, d in enumerate(defines) if d is not None}
    deps = [sorted({index[x] for x in r if x in index}) for r in reads]
    users: list[list[int]] = [[] for _ in range(n)]
    for i, ds in enumerate(deps):
        for j in ds:
            if j >= i:
                raise ValueError(f"statement {i} reads the value of statement {j}, "
                                 "which comes after it")
            users[j].append(i)
    left = [len(u) for u in users]             # users of each value not yet printed
    waiting = [len(ds) for ds in deps]         # operands of each statement not yet computed
    done = [False] * n

    def delta(i: int) -> int:
        return (1 if users[i] else 0) - sum(1 for j in deps[i] if left[j] == 1)

    heap = [(delta(i), i) for i in range(n) if not waiting[i]]
    heapq.heapify(heap)
    order: list[int] = []
    while heap:
        d, i = heapq.heappop(heap)
        if done[i] or d != delta(i):
            continue                           # printed already, or a stale Δ (a newer is queued)
        done[i] = True
        order.append(i)
        for j in deps[i]:
            left[j] -= 1
            if left[j] == 1:                   # its last reader now frees it: a lower Δ
                u = next(u for u in users[j] if not done[u])
                if not waiting[u]:
                    heapq.heappush(heap, (delta(u), u))
        for u in users[i]:
            waiting[u] -= 1
            if not waiting[u]:
                heapq.heappush(heap, (delta(u), u))
    return order
