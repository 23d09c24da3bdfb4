"""make bench, part 4: ``anadyn.compile`` on a batch, the C function itself, a Python loop of
``pin.rnea``; and the whole-process time of a first and a second ``anadyn eval``.

1. For each robot, a batch of B = 10⁵ random states: the per-state time of ``arm.tau`` (one
   call over the batch: conversion, the C loop, the output array), of the same generated C
   function called in a plain C loop over the same states (a harness compiled with the same
   flags, timed with ``clock_gettime`` inside the process), and of a Python loop of
   ``pin.rnea``.  Reported: ``compile / C`` (target ≤ 2) and ``pin loop / compile``
   (target ≥ 10).
2. The vectorised batch entry points (:mod:`anadyn.codegen.c_simd`) against the scalar
   functions: for τ, H and q̈ (fd) of each robot and a random 6-body robot, the per-state time of
   ``<name>_<f>_batch`` over B = 10⁵ states (the library ``anadyn.compile`` builds) and of
   ``<name>_<f>`` in a plain C loop over the same states (compiled as the plain library is, C99
   ``-O2``; and, for reference, with the vector flags), both timed inside the process by the
   thread's CPU clock (best of 7: the machine is shared).  Reported: ``batch / scalar`` (target
   ≤ 0.25; also at B = 10⁴, where the arrays stay in the caches: at 10⁵ the N² entries of H per
   state are written at the memory's bandwidth) and the largest difference relative to the
   largest entry (target ≤ 1e-12).
3. A random 6-body YAML robot (unaligned axes, full inertia tensors): ``anadyn eval`` run twice
   in fresh processes with an empty cache folder; the second must neither derive nor compile
   (target ≤ 0.5 s whole process).  Also ``anadyn --help`` and ``anadyn list``.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import anadyn
from anadyn.numeric.compiled import FLAGS, SIMD_FLAGS, _compiler

sys.path.insert(0, str(Path(__file__).parent))
import machine  # noqa: E402
from numpy_bench import best  # noqa: E402  (the same timing rule as part 3)

B = 100_000
ROBOTS = ["puma560", "ur5", "panda", "telegin-fig1"]

HARNESS = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "%(header)s"
static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t);
                          return t.tv_sec + 1e-9 * t.tv_nsec; }
int main(int argc, char **argv) {
    long n = atol(argv[1]), N = %(N)d, i, r;
    double *q = malloc(sizeof(double) * n * N), *dq = malloc(sizeof(double) * n * N),
           *ddq = malloc(sizeof(double) * n * N), *tau = malloc(sizeof(double) * n * N);
    double p[%(P)d] = {%(p)s}, best = 1e30, sink = 0;
    FILE *f = fopen(argv[2], "rb");
    if (fread(q, sizeof(double), n * N, f) != (size_t)(n * N) ||
        fread(dq, sizeof(double), n * N, f) != (size_t)(n * N) ||
        fread(ddq, sizeof(double), n * N, f) != (size_t)(n * N)) return 1;
    fclose(f);
    (void)p;
    for (r = 0; r < 5; ++r) {
        double t = now();
        for (i = 0; i < n; ++i) %(call)s;
        t = now() - t;
        if (t < best) best = t;
        sink += tau[0];
    }
    printf("%%.6e %%g\n", best / n, sink);
    return 0;
}
"""


def c_itself(arm, q, dq, ddq, work: Path) -> float:
    """Seconds per state of ``<name>_tau`` in a C loop over the same states."""
    folder = arm._main.folder
    man = arm._main.manifest
    prefix, stem = man["prefix"], man["lib"][: -len(".so")]
    has_p = bool(man["params"])
    call = f"{prefix}_tau(q + i * N, dq + i * N, ddq + i * N, tau + i * N{', p' if has_p else ''})"
    src = HARNESS % dict(header=str(folder / f"{stem}.h"), N=arm.N, P=max(1, len(arm.params)),
                         p=", ".join(repr(float(x)) for x in arm.p), call=call)
    (work / "harness.c").write_text(src)
    data = work / "states.bin"
    data.write_bytes(np.concatenate([q.ravel(), dq.ravel(), ddq.ravel()]).tobytes())
    exe = work / "harness"
    cc = _compiler()
    flags = [f for f in FLAGS if f not in ("-shared", "-fPIC")]
    subprocess.run([cc, *flags, str(work / "harness.c"), str(folder / f"{stem}.c"), "-o",
                    str(exe), "-lm"], check=True)
    out = subprocess.run([str(exe), str(len(q)), str(data)], capture_output=True, text=True,
                         check=True).stdout
    return float(out.split()[0])


def batch_table() -> None:
    import pinocchio as pin

    from anadyn.verify.pinocchio_model import build_pinocchio

    print("| robot | B | compile tau ns/state | C loop ns/state | compile / C | "
          "pin.rnea loop ns/state | pin / compile |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    rng = np.random.default_rng(1)
    for name in ROBOTS:
        arm = anadyn.compile(anadyn.load(name).without_drives())   # like pin.rnea
        q, dq, ddq = rng.normal(size=(3, B, arm.N))
        arm.tau(q, dq, ddq)                    # warm: pages of the library and the arrays
        t_comp = best(lambda: arm.tau(q, dq, ddq), 7) / B
        with tempfile.TemporaryDirectory() as d:
            t_c = c_itself(arm, q, dq, ddq, Path(d))
        pm, pd = build_pinocchio(arm.model.numeric(arm.values))
        n_pin = 20_000
        t_pin = best(lambda: [pin.rnea(pm, pd, q[i], dq[i], ddq[i]) for i in range(n_pin)],
                     2) / n_pin
        print(f"| {name} | {B} | {t_comp * 1e9:.0f} | {t_c * 1e9:.0f} | {t_comp / t_c:.2f} | "
              f"{t_pin * 1e9:.0f} | {t_pin / t_comp:.0f}x |")


SIMD_HARNESS = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "%(header)s"
%(proto)s;
static double now(void) { struct timespec t; clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
                          return t.tv_sec + 1e-9 * t.tv_nsec; }
int main(int argc, char **argv) {
    long n = atol(argv[1]), N = %(N)d, S = %(S)d, i, r;
    double *x = malloc(sizeof(double) * n * N), *y = malloc(sizeof(double) * n * N),
           *z = malloc(sizeof(double) * n * N), *out = malloc(sizeof(double) * n * S);
    double p[%(P)d] = {%(p)s}, best = 1e30;
    FILE *f = fopen(argv[2], "rb"), *o;
    if (fread(x, sizeof(double), n * N, f) != (size_t)(n * N) ||
        fread(y, sizeof(double), n * N, f) != (size_t)(n * N) ||
        fread(z, sizeof(double), n * N, f) != (size_t)(n * N)) return 1;
    fclose(f);
    (void)p; (void)x; (void)y; (void)z; (void)i;
    for (r = 0; r < 7; ++r) {
        double t = now();
        %(loop)s;
        t = now() - t;
        if (t < best) best = t;
    }
    o = fopen(argv[3], "wb");
    fwrite(out, sizeof(double), n * S, o);
    fclose(o);
    printf("%%.6e\n", best / n);
    return 0;
}
"""
SIMD_FUNCTIONS = (("tau", "x, y, z"), ("H", "x"), ("fd", "x, y, z"))
B_CACHE = 10_000             # a batch whose inputs and outputs stay in the caches


def simd_table() -> None:
    from anadyn.codegen import c_simd
    from anadyn.model.io.export import model_to_yaml as to_yaml
    from anadyn.verify.random_robots import random_model

    cc = _compiler()
    print(f"\nmachine: {machine.line(machine.describe(cc))}")
    print(f"\n| robot | f | scalar -O2 ns/state | scalar -O3 -march=native ns/state | "
          f"batch ns/state | batch / scalar | batch / scalar at B = {B_CACHE} | "
          f"max rel. difference |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    rng = np.random.default_rng(2)
    figures = {}
    with tempfile.TemporaryDirectory() as d:
        work = Path(d)
        rnd = work / "random6.yaml"
        rnd.write_text(to_yaml(random_model(np.random.default_rng(6), 6, exact=False,
                                            name="random6")))
        for name in [*ROBOTS, str(rnd)]:
            arm = anadyn.compile(name)
            folder, man = arm._main.folder, arm._main.manifest
            if man.get("batch") != "simd":
                print(f"| {name} | (no vectorised build: {man.get('batch')}) |")
                continue
            prefix, stem = man["prefix"], man["lib"][: -len(".so")]
            data = work / "states.bin"
            q = rng.uniform(-np.pi, np.pi, (B, arm.N))
            dq, ddq = rng.normal(0, 1.5, (2, B, arm.N))
            data.write_bytes(np.concatenate([q.ravel(), dq.ravel(), ddq.ravel()]).tobytes())
            small = work / "small.bin"
            small.write_bytes(np.concatenate([x[:B_CACHE].ravel() for x in (q, dq, ddq)])
                              .tobytes())
            for f, ins in SIMD_FUNCTIONS:
                size = arm.N * arm.N if f == "H" else arm.N
                pa = ", p" if man["params"] else ""
                xs = ins.split(", ")
                scalar = (f"for (i = 0; i < n; ++i) {prefix}_{f}("
                          + ", ".join(f"{a} + i * N" for a in xs) + f", out + i * S{pa})")
                batch = f"{prefix}_{f}_batch(n, {ins}, out, p)"
                proto = (f"void {prefix}_{f}_batch(long n, "
                         + "".join("const double *, " for _ in xs) + "double *, const double *)")
                res = {}
                for kind, loop, flags, srcs, libs in [
                        ("O2", scalar, [f for f in FLAGS if f not in ("-shared", "-fPIC")],
                         [f"{stem}.c"], ["-lm"]),
                        ("O3", scalar, [f for f in SIMD_FLAGS if f not in ("-shared", "-fPIC")],
                         [f"{stem}.c"], ["-lm"]),
                        ("batch", batch, [f for f in SIMD_FLAGS if f not in ("-shared", "-fPIC")],
                         [f"{stem}.c", f"{stem}_simd.c"], list(c_simd.LIBS))]:
                    src = SIMD_HARNESS % dict(header=str(folder / f"{stem}.h"), N=arm.N, S=size,
                                              P=max(1, len(arm.params)),
                                              p=", ".join(repr(float(x)) for x in arm.p),
                                              loop=loop, proto=proto)
                    (work / "h.c").write_text(src)
                    exe = work / f"h-{kind}"
                    subprocess.run([cc, *flags, str(work / "h.c"),
                                    *(str(folder / x) for x in srcs), "-o", str(exe), *libs],
                                   check=True)
                    for n, states in ((B, data), (B_CACHE, small)):
                        out = work / f"out-{kind}.bin"
                        t = float(subprocess.run([str(exe), str(n), str(states), str(out)],
                                                 capture_output=True, text=True,
                                                 check=True).stdout)
                        res[kind, n] = (t, np.fromfile(out))
                ref = res["O2", B][1]
                err = np.abs(res["batch", B][1] - ref).max() / np.abs(ref).max()
                label = Path(name).stem if name.endswith(".yaml") else name
                ratio = res["batch", B][0] / res["O2", B][0]
                small_ratio = res["batch", B_CACHE][0] / res["O2", B_CACHE][0]
                figures[f"{label}/{f}"] = ratio
                print(f"| {label} | {f} | {res['O2', B][0] * 1e9:.0f} | "
                      f"{res['O3', B][0] * 1e9:.0f} | {res['batch', B][0] * 1e9:.1f} | "
                      f"{ratio:.3f} | {small_ratio:.3f} | {err:.1e} |")
    print(json.dumps({"batch_over_scalar": figures}))


def timed(cmd, env) -> float:
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    dt = time.perf_counter() - t
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: {p.stderr}")
    return dt


def eval_table() -> None:
    from anadyn.model.io.export import model_to_yaml as to_yaml
    from anadyn.verify.random_robots import random_model

    exe = str(Path(sys.executable).parent / "anadyn")
    with tempfile.TemporaryDirectory() as d:
        robot = Path(d) / "random6.yaml"
        robot.write_text(to_yaml(random_model(np.random.default_rng(6), 6, exact=False,
                                              name="random6")))
        env = dict(os.environ, ANADYN_CACHE_DIR=str(Path(d) / "cache"))
        q = ",".join(["0.1"] * 6)
        cmd = [exe, "eval", str(robot), "--q", q, "--dq", q, "--json"]
        first = timed(cmd, env)
        second = min(timed(cmd, env) for _ in range(3))
        helps = min(timed([exe, "--help"], env) for _ in range(3))
        lists = min(timed([exe, "list"], env) for _ in range(3))
    print(f"\n| whole process | seconds |\n|---|---:|\n| first `anadyn eval` (random 6-body "
          f"robot, empty cache) | {first:.2f} |\n| second `anadyn eval` (target ≤ 0.5) | "
          f"{second:.2f} |\n| `anadyn --help` (target ≤ 0.3) | {helps:.2f} |\n"
          f"| `anadyn list` (target ≤ 0.3) | {lists:.2f} |")
    print(json.dumps({"eval_first_s": first, "eval_second_s": second, "help_s": helps,
                      "list_s": lists}))


def main() -> int:
    batch_table()
    simd_table()
    eval_table()
    return 0


if __name__ == "__main__":
    sys.exit(main())
