"""make bench, part 3: the generated NumPy functions on a batch of states against a Python loop
of Pinocchio's ``pin.rnea`` / ``pin.crba`` over the same states (both in this process)."""
from __future__ import annotations

import sys
import time

import numpy as np

from anadyn import derive, load
from anadyn.model.library import list_robots
from anadyn.numeric.evaluate import Evaluator
from anadyn.verify.pinocchio_model import build_pinocchio

ROBOTS = ["puma560", "rx90", "ur5", "panda", "telegin-fig1", "telegin-fig2", "telegin-fig3"]
B = 10000


def best(f, repeat=5):
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return min(ts)


def main() -> int:
    import pinocchio as pin

    known = {n for n, _ in list_robots()}
    print("| robot | batch | numpy tau us/state | pin.rnea loop us/state | ratio | "
          "numpy H us/state | pin.crba loop us/state | ratio |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    rng = np.random.default_rng(1)
    for n in [r for r in ROBOTS if r in known]:
        model = load(n).without_drives()   # like pin.rnea/crba: no friction
        ev = Evaluator(derive(model))
        pm, pd = build_pinocchio(model.numeric(ev.values))
        N = model.N
        q, dq, ddq = rng.normal(size=(3, B, N))
        ev.tau(q[:2], dq[:2], ddq[:2])
        t_np = best(lambda: ev.tau(q, dq, ddq))
        t_H = best(lambda: ev.H(q))
        t_pin = best(lambda: [pin.rnea(pm, pd, q[i], dq[i], ddq[i]) for i in range(B)], 2)
        t_crba = best(lambda: [pin.crba(pm, pd, q[i]) for i in range(B)], 2)
        us = 1e6 / B
        print(f"| {n} | {B} | {t_np * us:.2f} | {t_pin * us:.2f} | {t_pin / t_np:.1f}x | "
              f"{t_H * us:.2f} | {t_crba * us:.2f} | {t_crba / t_H:.1f}x |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
