"""The compiled Taylor integrator against DOP853 and heyoka (a benchmark, not a test).

    .venv/bin/python bench/taylor_bench.py [--duration T] [--tol 1e-10] [--quick] [--json FILE]

For telegin-fig1, -fig2, -fig3, the PUMA 560, the UR5 and the Panda (the arms as rigid bodies,
as in their published tables) a free motion under gravity from a moving start (q₀ = 0.3 … 1.2
rad on revolute joints, 0.1 m on prismatic ones; q̇₀ = 1.5 … −1.0 rad/s, 0.2 m/s) is integrated
over T seconds at rtol = atol = tol by

* taylor-c — anadyn's Taylor method with the tape compiled as C (:mod:`anadyn.numeric.taylor_c`;
  order 20, the default, and the fastest order of 12 … 30), one ctypes call for the interval;
* taylor-numpy — the same method on the NumPy tape (order 20);
* dop853 — ``scipy.integrate`` DOP853 on the fastest right-hand side anadyn offers: the
  generated scalar forward dynamics run as Python (``numeric/forward.py``) or the generated C
  ``fd`` called through ctypes, whichever is faster for the robot (both are timed);
* heyoka — ``heyoka.taylor_adaptive`` (an LLVM Taylor integrator, its own order and step from
  ``tol``) on the same ODE, built from the same straight-line program as the C ``fd``
  (q̈ = H⁻¹(Q − h − G) by the unrolled LDLᵀ), JIT-compiled once (the compile time is reported,
  not counted) and timed in ``propagate_until``.  Without heyoka the column says so.

Wall times are the best of several runs of the integration alone (set-up, code generation and
compilation excluded).  Error: ‖y(T) − y_ref(T)‖∞ / ‖y_ref(T)‖∞ against taylor-c order 30 at
ε = 1e-16 (itself checked against DOP853 at 1e-13); energy: |E(T) − E(0)| / E_k(0).
"""
from __future__ import annotations

import argparse
import ctypes
import json
import math
import sys
import tempfile
import time

import numpy as np

from anadyn import derive, load
from anadyn.numeric.simulate import _rhs, _scipy_integrate, energy
from anadyn.numeric.taylor import TaylorIntegrator, TaylorSystem

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from simulate_bench import best_of, start_state  # noqa: E402

ROBOTS = ("telegin-fig1", "telegin-fig2", "telegin-fig3", "puma560", "ur5", "panda")
ARMS = ("puma560", "ur5", "panda")


def c_fd_rhs(dyn, values):
    """ẏ = (q̇, q̈) with q̈ from the generated C ``fd`` (compiled here, called through ctypes on
    the solver's own arrays: no copies but the result)."""
    from anadyn.codegen.c_backend import c_name, compile_shared

    lib = compile_shared(dyn, tempfile.mkdtemp(prefix="anadyn-bench-"),
                         flags=("-std=c99", "-O2")).lib
    f = getattr(lib, c_name(dyn.model.name) + "_fd")
    f.restype = None
    N = dyn.N
    p = np.array([values[str(s)] for s in dyn.params] or [0.0])
    Z = np.zeros(N)
    extra = (p.ctypes.data,) if dyn.params else ()
    f.argtypes = [ctypes.c_void_p] * (4 + len(extra))
    za, off = Z.ctypes.data, 8 * N

    def fun(t, y):
        a = y.ctypes.data
        r = np.empty(2 * N)
        r[:N] = y[N:]
        f(a, a + off, za, r.ctypes.data + off, *extra)
        return r
    fun.keep = (lib, p, Z)
    return fun


def heyoka_integrator(dyn, values, y0, tol):
    """(taylor_adaptive, JIT seconds) of ẏ = (q̇, fd(q, q̇, 0)), the expressions those of the
    straight-line program ``fd`` (parameters as numbers), or (None, reason)."""
    try:
        import heyoka as hy
    except ImportError:
        return None, "heyoka is not installed"
    import symengine as se

    prog = dyn.program("fd")
    N = dyn.N
    qv = hy.make_vars(*[f"q{j}" for j in range(N)])
    dqv = hy.make_vars(*[f"dq{j}" for j in range(N)])
    env = {}
    for s, arr, i in prog.reads:
        env[s] = {"q": lambda: qv[i], "dq": lambda: dqv[i], "Q": lambda: 0.0,
                  "p": lambda: float(values[str(dyn.params[i])])}[arr]()
    memo = {}

    def conv(e):
        r = memo.get(e)
        if r is not None:
            return r
        if e.is_Number:
            r = float(e)
        elif e == se.pi:
            r = math.pi
        elif e.is_Symbol:
            r = env[e]
        elif e.is_Add:
            args = [conv(a) for a in e.args]
            c = sum(a for a in args if isinstance(a, float))
            xs = [a for a in args if not isinstance(a, float)]
            r = c if not xs else (hy.sum(xs) + c if c else (xs[0] if len(xs) == 1 else hy.sum(xs)))
        elif e.is_Mul:
            r = 1.0
            for a in e.args:
                r = r * conv(a)
        elif e.is_Pow:
            b, x = e.args
            r = conv(b) ** (int(x) if x.is_Integer else float(x))
        elif type(e).__name__ in ("sin", "cos"):
            r = getattr(hy, type(e).__name__)(conv(e.args[0]))
        else:
            raise ValueError(f"heyoka bench: cannot convert {e}")
        memo[e] = r
        return r

    for s, e in prog.assignments:
        env[s] = conv(e)
    ddq = [conv(e) for e in prog.outputs]
    ex = lambda x: x if not isinstance(x, float) else hy.expression(x)    # noqa: E731
    sys_ = [(qv[j], dqv[j]) for j in range(N)] + [(dqv[j], ex(ddq[j])) for j in range(N)]
    t = time.perf_counter()
    ta = hy.taylor_adaptive(sys_, list(y0), tol=tol, compact_mode=len(prog.assignments) > 400)
    return ta, time.perf_counter() - t


def bench_robot(name, T, tol, quick):
    model = load(name)
    dyn = derive(model.without_drives() if name in ARMS else model)
    values = dyn.model.parameter_values()
    q0, dq0 = start_state(dyn)
    y0 = np.r_[q0, dq0]
    N = dyn.N
    rep = 3 if quick else 7
    system = TaylorSystem(dyn)
    Ek0, Ep0 = energy(dyn, values, q0[None], dq0[None])
    E0 = float(Ek0[0] + Ep0[0])

    def eerr(y):
        Ek, Ep = energy(dyn, values, y[None, :N], y[None, N:])
        return abs(float(Ek[0] + Ep[0]) - E0) / max(abs(float(Ek0[0])), 1e-300)

    ref = TaylorIntegrator(system, order=30, rtol=1e-16, atol=1e-16).integrate(0.0, T, q0, dq0)
    y_ref = np.r_[ref.q[-1], ref.dq[-1]]
    scale = np.abs(y_ref).max()
    rows = {}

    def row(key, wall, steps, y, **kw):
        rows[key] = dict(wall=wall, steps=steps, err=float(np.abs(y - y_ref).max() / scale),
                         energy=eerr(y), **kw)

    def taylor(K, backend, repeat):
        t = time.perf_counter()
        ti = TaylorIntegrator(system, order=K, rtol=tol, atol=tol, backend=backend)
        setup = time.perf_counter() - t
        ti.integrate(0.0, min(T, 0.05), q0, dq0)                # warm up
        wall, r = best_of(lambda: ti.integrate(0.0, T, q0, dq0), repeat)
        return wall, r, setup

    c_orders = (12, 16, 20, 24, 30)
    best = None
    for K in c_orders:
        wall, r, setup = taylor(K, "c", rep)
        row(f"taylor-c-{K}", wall, r.steps, np.r_[r.q[-1], r.dq[-1]], setup=setup)
        if best is None or wall < rows[best]["wall"]:
            best = f"taylor-c-{K}"
    wall, r, _ = taylor(20, "numpy", 1 if quick else 3)
    row("taylor-numpy-20", wall, r.steps, np.r_[r.q[-1], r.dq[-1]])
    for label, fun in (("dop853-py", _rhs(dyn, values, None, None)),
                       ("dop853-c", c_fd_rhs(dyn, values))):
        fun(0.0, y0)
        wall, (_, Y, steps, nfev, _) = best_of(
            lambda: _scipy_integrate("dop853", fun, T, y0, np.array([T]), tol, tol, math.inf,
                                     None), rep)
        row(label, wall, steps, Y[-1], evaluations=nfev)
    _, (_, Ychk, _, _, _) = best_of(lambda: _scipy_integrate(
        "dop853", c_fd_rhs(dyn, values), T, y0, np.array([T]), 1e-13, 1e-13, math.inf, None), 1)
    ref_diff = float(np.abs(Ychk[-1] - y_ref).max() / scale)
    ta, jit = heyoka_integrator(dyn, values, y0, tol)
    heyoka = None
    if ta is not None:
        def prop():
            ta.time = 0.0
            ta.state[:] = y0
            return ta.propagate_until(T)
        prop()
        wall, out = best_of(prop, rep)
        row("heyoka", wall, int(out[3]), ta.state.copy(), order=ta.order, jit=jit)
        heyoka = "ok"
    else:
        heyoka = jit
    dop = min(("dop853-py", "dop853-c"), key=lambda k: rows[k]["wall"])
    return dict(robot=name, N=N, T=T, tol=tol, tape=system.describe(), ref_diff=ref_diff,
                rows=rows, best_order=best, dop853=dop, heyoka=heyoka,
                ratio=rows["taylor-c-20"]["wall"] / rows[dop]["wall"])


def report(results) -> str:
    tol = results[0]["tol"]
    lines = [f"Free motion, T = {results[0]['T']:g} s, rtol = atol = {tol:g}; wall time in ms "
             "(best of several), steps in brackets.\n",
             "| robot | tape | taylor-c (K = 20) | taylor-c best K | taylor-numpy (20) | "
             "dop853 (Python fd) | dop853 (C fd) | heyoka | taylor-c / dop853 |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    cell = lambda r: f"{1e3 * r['wall']:.3g} ({r['steps']})"      # noqa: E731
    for res in results:
        R = res["rows"]
        b = res["best_order"]
        hy = cell(R["heyoka"]) + f" [K = {R['heyoka']['order']}]" if "heyoka" in R else \
            f"— ({res['heyoka']})"
        lines.append(
            f"| {res['robot']} | {res['tape'].split(',')[0]} | {cell(R['taylor-c-20'])} | "
            f"{cell(R[b])} [K = {b.rsplit('-', 1)[1]}] | {cell(R['taylor-numpy-20'])} | "
            f"{cell(R['dop853-py'])} | {cell(R['dop853-c'])} | {hy} | {res['ratio']:.3f} |")
    lines += ["", "Relative error of y(T) and energy error |E(T) − E(0)|/E_k(0):", "",
              "| robot | taylor-c (20) | dop853 | heyoka | reference vs DOP853 1e-13 | "
              "heyoka JIT [s] |", "|---|---:|---:|---:|---:|---:|"]
    for res in results:
        R = res["rows"]
        f = lambda r: f"{r['err']:.1e} / {r['energy']:.1e}"        # noqa: E731
        lines.append(f"| {res['robot']} | {f(R['taylor-c-20'])} | {f(R[res['dop853']])} | "
                     + (f"{f(R['heyoka'])} | " if "heyoka" in R else "— | ")
                     + f"{res['ref_diff']:.1e} | "
                     + (f"{R['heyoka']['jit']:.2f} |" if "heyoka" in R else "— |"))
    worst = max(r["ratio"] for r in results)
    lines.append(f"\nTarget taylor-c ≤ 0.5 × dop853 on every robot: worst ratio {worst:.3f} — "
                 + ("met" if worst <= 0.5 else "NOT met"))
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=1.0)
    ap.add_argument("--tol", type=float, default=1e-10)
    ap.add_argument("--quick", action="store_true", help="fewer repetitions")
    ap.add_argument("--robots", default=",".join(ROBOTS))
    ap.add_argument("--json", default=None, help="write the raw figures as JSON")
    a = ap.parse_args(argv)
    results = []
    for name in a.robots.split(","):
        t = time.perf_counter()
        results.append(bench_robot(name, a.duration, a.tol, a.quick))
        print(f"{name}: benchmarked in {time.perf_counter() - t:.1f} s", file=sys.stderr)
    print(report(results))
    if a.json:
        from pathlib import Path

        Path(a.json).parent.mkdir(parents=True, exist_ok=True)
        Path(a.json).write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
