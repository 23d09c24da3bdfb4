"""make bench, part 5: the base parameters and the operation count of the base regressor, against
the published figures of the symbolic tools, and the time to build them.

PUMA 560 and RX-90 as rigid arms (their drives removed: the published figures have none), and the
built-in PUMA 560 with its published drives.  The base-parameter count is checked against the
numeric rank of the full regressor at random states.
"""
from __future__ import annotations

import sys
import time
import warnings

import numpy as np

from anadyn import load
from anadyn.dynamics.regressor import regressor
from anadyn.numeric.regressor import _random_states, base_parameters, evaluate_columns
from anadyn.symbolic.program import build

PUBLISHED = {"puma560": "36 base parameters (Khalil & Dombre); symbolic base regressors of "
                        "OpenSYMORO/SymPyBotics: a few hundred to ~1000 operations",
             "rx90": "36 base parameters (Khalil & Dombre)"}


def rank(reg, states=200, seed=0) -> int:
    rng = np.random.default_rng(seed)
    W = evaluate_columns(reg, range(len(reg.names)), _random_states(rng, reg.N, states, True))
    W = W.reshape(-1, W.shape[-1])
    s = np.linalg.svd(W / np.maximum(np.abs(W).max(0), 1e-300), compute_uv=False)
    return int((s > s[0] * 1e-10).sum())


def main() -> int:
    # puma560 keeps link 3's published (unrealisable) tensor on purpose: the warning is known
    warnings.filterwarnings("ignore", message=".*no rigid body has this inertia")
    print("| robot | standard | base | numeric rank | base regressor mul/add/trig | build [s] |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, rigid in (("puma560", True), ("rx90", True), ("puma560", False)):
        model = load(name)
        if rigid:
            model = model.without_drives()
        t = time.perf_counter()
        reg = regressor(model)
        base = base_parameters(reg)
        prog = build(reg, base.function())
        dt = time.perf_counter() - t
        o = prog.ops
        label = name + ("" if rigid else " (with its drives)")
        print(f"| {label} | {len(reg.names)} | {len(base.parameters)} | {rank(reg)} | "
              f"{o.mul}/{o.add}/{o.trig} | {dt:.2f} |")
    for name, text in PUBLISHED.items():
        print(f"published, {name}: {text}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
