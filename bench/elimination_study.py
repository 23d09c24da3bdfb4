"""Which accumulation order of :func:`~anadyn.symbolic.tangent.differentiate` wins, by size.

For each random chain (:func:`~anadyn.verify.random_robots.random_model`, seeds ``--seeds``,
sizes ``--sizes``, with the axes drawn aligned with probability 1/2 — chains with oblique axes,
mostly — and with probability 1: none) the derivation is run up to its derivative stage, and on
the programs it differentiates there — τ (and τ's runner-up ``second`` where there is one),
∂/∂(q, q̇); q̈ (``fd``), ∂/∂Q — every order of :data:`~anadyn.symbolic.tangent.MODES` is
accumulated and ranked as mode ``"auto"`` ranks them (operations before CSE, the first of
equals).  One line per program: the winner, its cost, and each order's cost relative to it.
The last lines: for each program kind, the orders that ever won (the study behind
``anadyn.derivation.code.DTAU_ORDERS`` and ``HINV_ORDERS``: seeds 1–6 at 8, 10, 12 and 14
bodies, and ``--seeds 2026 --sizes 20``).
"""
from __future__ import annotations

import argparse
import sys
import time

import numpy as np

import anadyn.derivation.code as code
from anadyn import derive
from anadyn.symbolic.tangent import MODES, ONE, _accumulated, _cost
from anadyn.verify.random_robots import random_model


class _Stop(Exception):
    pass


def captured(model) -> dict:
    """{"tau": [the programs of τ differentiated], "fd": the program of q̈} of ``model``'s
    derivation (stopped before its derivative stage)."""
    got: dict = {}

    def hook(st, programs, recursions=(), second=None):
        by = {p.name: p for p in programs}
        got["tau"] = [by["tau"]] + ([second] if second is not None else [])
        got["fd"] = by["fd"]
        raise _Stop

    orig = code.derivative_programs
    code.derivative_programs = hook
    try:
        derive(model)
    except _Stop:
        pass
    finally:
        code.derivative_programs = orig
    return got


def costs(prog, wrt) -> list:
    """The cost (operations before CSE) of each order of MODES for the Jacobian of ``prog``'s
    outputs with respect to the inputs ``wrt``, as :func:`differentiate` computes them."""
    taken = {str(s) for s, _ in prog.assignments} | {str(s) for s, _, _ in prog.reads}
    index = {(a, i): s for s, a, i in prog.reads}
    N = prog.n_joints

    seeds = {index[(a, k)]: {b * N + k: ONE} for b, a in enumerate(wrt) for k in range(N)
             if (a, k) in index}
    suffix = {b * N + k: f"{a}{k + 1}" for b, a in enumerate(wrt) for k in range(N)}.get
    options = [_accumulated(prog, seeds, len(wrt) * N, suffix, taken, m) for m in MODES[:2]]
    options += _accumulated(prog, seeds, len(wrt) * N, suffix, taken, MODES[2:])
    memo: dict = {}
    return [_cost(*o, memo) for o in options]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="1,2,3,4,5,6")
    ap.add_argument("--sizes", default="8,10,12,14")
    ap.add_argument("--aligned", default="0.5,1", help="probabilities of an aligned axis")
    a = ap.parse_args(argv)
    won: dict = {"tau": {}, "fd": {}}
    print("kind  seed  N  p_al  program  winner  cost  " + "  ".join(MODES), flush=True)
    for p_al in [float(x) for x in a.aligned.split(",")]:
        for N in [int(x) for x in a.sizes.split(",")]:
            for seed in [int(x) for x in a.seeds.split(",")]:
                t0 = time.perf_counter()
                model = random_model(np.random.default_rng(seed), N, name=f"random-{N}",
                                     aligned_axes_prob=p_al)
                got = captured(model)
                rows = [("tau", i, t, ("q", "dq")) for i, t in enumerate(got["tau"])]
                rows.append(("fd", 0, got["fd"], ("Q",)))
                for kind, i, prog, wrt in rows:
                    c = costs(prog, wrt)
                    w = c.index(min(c))
                    won[kind].setdefault(MODES[w], []).append((seed, N, p_al, i))
                    print(f"{kind:4s} {seed:4d} {N:3d} {p_al:4.2f} {i:2d} {MODES[w]:24s} "
                          f"{c[w]:7d}  " + " ".join(f"{x / c[w]:.3f}" for x in c),
                          f"({time.perf_counter() - t0:.0f} s)", flush=True)
    for kind, d in won.items():
        print(f"{kind}: orders that won: " + "; ".join(f"{m} {len(v)}x" for m, v in d.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
