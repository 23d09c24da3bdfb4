"""make bench: the JAX backend vmapped over a large batch, against the vectorised batch C.

For each robot and each of τ, H and q̈ (``--functions``), B random states (default 10⁶;
``--states``): the per-state time of ``jax.jit(jax.vmap(f))`` of the module ``anadyn derive
--jax`` writes (64-bit, the arrays already on the device, ``block_until_ready``) and of
``anadyn.compile(robot).f`` (the vectorised batch C, one call over the batch), best of 5 after a
warm-up, both in this process, and the largest difference between the two relative to the
largest |f|.  ``dtau`` (on B/10 states) is JAX's reverse-mode ``jax.jacrev(tau, (0, 1))``
against the closed-form ∂τ/∂q, ∂τ/∂q̇ of the batch C (``tau_derivatives``).

JAX runs on whatever device it finds: a GPU when one is installed (``jax[cuda12]``), else the
CPU — the header line says which.  The figures of the issue asked for a GPU; without one they
are the CPU's, reported as such.
"""
from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from numpy_bench import best  # noqa: E402  (the timing rule of the other benches)

ROBOTS = ["puma560", "ur5", "panda", "telegin-fig1"]


def warm_best(f, repeat=5):
    """The best of ``repeat`` timed calls after one untimed (JAX compiles on the first)."""
    f()
    return best(f, repeat)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--states", type=int, default=1_000_000)
    ap.add_argument("--robots", nargs="*", default=ROBOTS)
    ap.add_argument("--functions", nargs="*", default=["tau", "H", "fd", "dtau"],
                    choices=["tau", "H", "fd", "dtau"])
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    try:
        import jax
    except ImportError:
        print("jax_batch_bench: JAX is not installed (pip install anadyn[jax]); skipped")
        return 0
    import anadyn
    from anadyn import derive, load
    from anadyn.codegen import jax_backend
    from anadyn.codegen.numpy_backend import load_module

    warnings.simplefilter("ignore")
    jax.config.update("jax_enable_x64", True)
    device = jax.devices()[0]
    print(f"jax_batch_bench: B = {a.states} states; JAX {jax.__version__} on "
          f"{device.platform} ({device.device_kind})")
    rows = []
    rng = np.random.default_rng(2026)
    for name in a.robots:
        model = load(name).without_drives()
        dyn = derive(model, cache=True)
        arm = anadyn.compile(dyn)
        mod = load_module(jax_backend.render(dyn, title=name), f"jax_{name.replace('-', '_')}")
        N = dyn.N
        x = [rng.uniform(-1, 1, (a.states, N)) for _ in range(3)]
        p = [np.array(arm.p)] if dyn.params else []
        for fn in a.functions:
            B = a.states // 10 if fn == "dtau" else a.states
            args = [v[:B] for v in (x[:1] if fn == "H" else x)]
            on_device = [jax.device_put(v) for v in args]
            if fn == "dtau":
                f = jax.jit(jax.vmap(jax.jacrev(lambda *s: mod.tau(*s, *p), argnums=(0, 1))))
                c = arm.tau_derivatives
            else:
                g = getattr(mod, fn)
                f = jax.jit(jax.vmap(lambda *s, g=g: g(*s, *p)))
                c = getattr(arm, fn)
            t_jax = warm_best(lambda: jax.block_until_ready(f(*on_device)))
            t_c = warm_best(lambda: c(*args))
            ref, got = np.asarray(c(*args)), np.asarray(f(*on_device))
            err = float(np.abs(got - ref).max() / np.abs(ref).max())
            rows.append(dict(robot=name, N=N, function=fn, states=B, jax_ns=1e9 * t_jax / B,
                             c_ns=1e9 * t_c / B, batch=arm.batch, err=err,
                             device=device.platform))
            r = rows[-1]
            print(f"  {name} {fn}: jax {r['jax_ns']:.1f} ns/state, C ({r['batch']}) "
                  f"{r['c_ns']:.1f} ns/state, jax/C {r['jax_ns'] / r['c_ns']:.2f}, "
                  f"max rel diff {err:.1e}", flush=True)
    print("\n| robot | function | JAX jit(vmap) ns/state | batch C ns/state | JAX / C | max diff |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['robot']} | {r['function']} | {r['jax_ns']:.1f} | {r['c_ns']:.1f} | "
              f"{r['jax_ns'] / r['c_ns']:.2f} | {r['err']:.1e} |")
    if a.json:
        Path(a.json).parent.mkdir(parents=True, exist_ok=True)
        Path(a.json).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
