"""make bench: how the time of one derivation grows with the number of bodies (issue 13).

For each N of ``--sizes`` (default 6, 10, 15, 20, 30) one random N-body chain
(:func:`~anadyn.verify.random_robots.random_model`, seed ``--seed``) is derived once with
:func:`anadyn.derive` (every stage: form 1, the channels, forms 2 and 3 written out, the programs
of the model and of its regrouped twin, the tip kinematics, the derivative programs) and the wall
time of each stage is printed, as ``progress(stage)`` names them, with "seal" — encoding the
sealed result and rebuilding it from those bytes — split off the last stage.  The last line is the
growth exponent between N = 10 and N = 20, log(t20 / t10) / log 2 (the issue asks for ≤ 2.5 and
t20 < 20 s).  Wall time counts what other processes take from this one: compare figures of one
run only; the CPU time of the process (and of its second one, :mod:`anadyn.aside`) is printed
beside it.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

import anadyn.derivation as derivation
from anadyn import derive
from anadyn.derivation import STAGES
from anadyn.verify.random_robots import random_model

sys.path.insert(0, str(Path(__file__).resolve().parent))
import machine  # noqa: E402

COLUMNS = STAGES + ("seal",)


def timed(N: int, seed: int) -> dict:
    """{"N", "total", "cpu" (its second process's too, "aside_cpu"), "stages": {stage: wall
    seconds}} of one derivation of the random N-body chain of ``seed``."""
    model = random_model(np.random.default_rng(seed), N, name=f"random-{N}")
    marks: list = []
    relaid = derivation._relaid

    def sealing(dyn, *a, **k):
        marks.append(("seal", time.perf_counter()))
        return relaid(dyn, *a, **k)

    derivation._relaid = sealing
    try:
        c0, k0, t0 = time.process_time(), _children_cpu(), time.perf_counter()
        derive(model, progress=lambda stage: marks.append((stage, time.perf_counter())))
        t1, c1, k1 = time.perf_counter(), time.process_time(), _children_cpu()
    finally:
        derivation._relaid = relaid
    marks.append(("", t1))
    stages = {s: 0.0 for s in COLUMNS}
    for (s, a), (_, b) in zip(marks, marks[1:]):
        stages[s] += b - a
    return {"N": N, "total": t1 - t0, "cpu": c1 - c0 + k1 - k0, "aside_cpu": k1 - k0,
            "stages": stages}


def _children_cpu() -> float:
    """The CPU time of this process's children that have ended (the derivation's second
    process, :mod:`anadyn.aside`)."""
    import resource

    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def growth(rows, a: int = 10, b: int = 20):
    """log(t_b / t_a) / log(b / a) of the total times, or None without both sizes."""
    t = {r["N"]: r["total"] for r in rows}
    return math.log(t[b] / t[a]) / math.log(b / a) if a in t and b in t else None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="6,10,15,20,30", help="numbers of bodies (comma-separated)")
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--json", type=Path, help="also write the figures to this file")
    a = ap.parse_args(argv)
    sizes = [int(x) for x in a.sizes.split(",")]
    short = {"regrouped code": "regroup", "derivatives": "deriv.", "kinematics": "kinem.",
             "recursion": "recurs.", "channels": "chan.", "twin form 3": "tw. f3"}
    heads = [short.get(s, s) for s in COLUMNS]
    where = machine.describe()
    print(f"machine: {machine.line(where)}")
    print(f"{'N':>3s} {'total [s]':>9s} {'cpu [s]':>8s} " + " ".join(f"{h:>8s}" for h in heads))
    rows = []
    for N in sizes:
        r = timed(N, a.seed)
        rows.append(r)
        print(f"{N:3d} {r['total']:9.2f} {r['cpu']:8.2f} "
              + " ".join(f"{r['stages'][s]:8.2f}" for s in COLUMNS), flush=True)
    g = growth(rows)
    if g is not None:
        t20 = next(r["total"] for r in rows if r["N"] == 20)
        print(f"growth 10 -> 20 bodies: t ~ N^{g:.2f}; 20 bodies in {t20:.1f} s")
    if a.json:
        a.json.parent.mkdir(parents=True, exist_ok=True)
        a.json.write_text(json.dumps({"seed": a.seed, "machine": where, "rows": rows,
                                     "growth_10_20": g},
                                     indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
