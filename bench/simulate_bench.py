"""Simulation benchmark (not a test): the Taylor-series method against SciPy's DOP853 and RK45.

    .venv/bin/python bench/simulate_bench.py [--quick] [--plots DIR] [--json FILE]

For each robot (telegin-fig1 and two 6-joint arms: PUMA 560 / Panda / UR5 when the library has
them, otherwise two seeded random 6R arms) a free motion under gravity from a moving start is
integrated over T seconds by

* taylor — orders 10, 20, 30 at tolerances 1e-6 … 1e-14 (the step from the last coefficients);
* dop853 — rtol = atol = 1e-5 … 1e-13;   rk45 — 1e-4 … 1e-10,

each on anadyn's generated equations (the Taylor tape — compiled as C when there is a compiler,
``--backend numpy`` for the NumPy tape; the generated scalar forward dynamics for SciPy).
``bench/taylor_bench.py`` compares the compiled tape with DOP853 and heyoka at one tolerance.
Reported: steps, evaluations (RHS calls; tape passes for Taylor), wall time (best of
several runs), steps per second, the relative error of y(T) against a reference (Taylor order 30
at 1e-16, checked against DOP853 at 1e-14), and the energy error |E(T) − E(0)| relative to the
kinetic energy scale.  ``--plots`` writes the work–precision diagram and an energy-drift plot.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np

from anadyn import derive, load
from anadyn.model.library import list_robots
from anadyn.numeric.simulate import _rhs, _scipy_integrate, energy
from anadyn.numeric.taylor import TaylorIntegrator, TaylorSystem
from anadyn.verify.random_robots import random_model

INDUSTRIAL = ("puma560", "panda", "ur5", "iiwa14", "kuka-iiwa")


def robots():
    names = {n for n, _ in list_robots()}
    out = [("telegin-fig1", derive(load("telegin-fig1")))]
    arms = [n for n in INDUSTRIAL if n in names][:2]
    for n in arms:
        out.append((n, derive(load(n).without_drives())))   # the tables: rigid bodies
    seed = 1
    while len(out) < 3:
        m = random_model(np.random.default_rng(seed), 6, joint_types=("revolute",),
                         aligned_axes_prob=0.5, name=f"random-6R-s{seed}", gravity="default")
        out.append((f"random-6R (seed {seed})", derive(m)))
        seed += 1
    return out


def start_state(dyn):
    N = dyn.N
    rev = np.array([b.joint.type.name != "prismatic" for b in dyn.model.bodies])
    q0 = np.where(rev, np.linspace(0.3, 1.2, N), 0.1)
    dq0 = np.where(rev, np.linspace(1.5, -1.0, N), 0.2)
    return q0, dq0


def best_of(fn, repeat):
    best, out = math.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


BACKEND = "auto"          # the Taylor tape: compiled C when there is a compiler (--backend)


def run_taylor(dyn, q0, dq0, T, order, tol, repeat=3):
    system = TaylorSystem(dyn)
    ti = TaylorIntegrator(system, order=order, rtol=tol, atol=tol, backend=BACKEND)
    ti.integrate(0.0, min(T, 0.05), q0, dq0)      # warm up (imports, factor set-up)
    wall, r = best_of(lambda: ti.integrate(0.0, T, q0, dq0), repeat)
    return wall, r.steps, r.passes, np.r_[r.q[-1], r.dq[-1]]


def run_scipy(dyn, method, q0, dq0, T, tol, repeat=3):
    fun = _rhs(dyn, dyn.model.parameter_values(), None, None)
    y0 = np.r_[q0, dq0]
    wall, (t, Y, steps, nfev, _) = best_of(
        lambda: _scipy_integrate(method, fun, T, y0, np.array([T]), tol, tol, math.inf, None),
        repeat)
    return wall, steps, nfev, Y[-1]


def bench_robot(label, dyn, T, quick):
    q0, dq0 = start_state(dyn)
    N = dyn.N
    values = dyn.model.parameter_values()
    _, _, _, y_ref = run_taylor(dyn, q0, dq0, T, 30, 1e-16, repeat=1)
    _, _, _, y_chk = run_scipy(dyn, "dop853", q0, dq0, T, 1e-14, repeat=1)
    scale = np.abs(y_ref).max()
    ref_diff = np.abs(y_ref - y_chk).max() / scale
    Ek0, Ep0 = energy(dyn, values, q0[None], dq0[None])
    E0 = float(Ek0[0] + Ep0[0])

    def eerr(y):
        Ek, Ep = energy(dyn, values, y[None, :N], y[None, N:])
        return abs(float(Ek[0] + Ep[0]) - E0) / max(abs(float(Ek0[0])), 1e-300)

    rows = []
    orders = (10, 20) if quick else (10, 20, 30)
    tols_t = (1e-6, 1e-10, 1e-14) if quick else (1e-6, 1e-8, 1e-10, 1e-12, 1e-14)
    tols_d = (1e-5, 1e-9, 1e-13) if quick else (1e-5, 1e-7, 1e-9, 1e-11, 1e-13)
    tols_r = (1e-4, 1e-7) if quick else (1e-4, 1e-6, 1e-8, 1e-10)
    rep = 1 if quick else 3
    for K in orders:
        for tol in tols_t:
            wall, steps, ev, y = run_taylor(dyn, q0, dq0, T, K, tol, rep)
            rows.append(dict(method=f"taylor-{K}", tol=tol, wall=wall, steps=steps, evals=ev,
                             err=np.abs(y - y_ref).max() / scale, energy=eerr(y)))
    for method, tols in (("dop853", tols_d), ("rk45", tols_r)):
        for tol in tols:
            wall, steps, ev, y = run_scipy(dyn, method, q0, dq0, T, tol, rep)
            rows.append(dict(method=method, tol=tol, wall=wall, steps=steps, evals=ev,
                             err=np.abs(y - y_ref).max() / scale, energy=eerr(y)))
    for r in rows:
        r["steps_per_s"] = r["steps"] / r["wall"]
    tape = TaylorSystem(dyn).describe()
    return dict(robot=label, N=N, T=T, q0=q0.tolist(), dq0=dq0.tolist(), ref_diff=ref_diff,
                tape=tape, rows=rows)


def cost_for(rows, method_prefix, target):
    ok = [r for r in rows if r["method"].startswith(method_prefix) and r["err"] <= target]
    return min(ok, key=lambda r: r["wall"]) if ok else None


def report(results):
    lines = []
    for res in results:
        lines.append(f"\n### {res['robot']} (N = {res['N']}, T = {res['T']} s)\n")
        lines.append(f"Taylor tape: {res['tape']}.  Reference (Taylor order 30, ε = 1e-16) vs "
                     f"DOP853 at 1e-14: {res['ref_diff']:.1e}.\n")
        lines.append("| method | tol | steps | evaluations | wall [ms] | steps/s | "
                     "rel. error y(T) | energy error |")
        lines.append("|---|---:|---:|---:|---:|---:|---:|---:|")
        for r in res["rows"]:
            lines.append(f"| {r['method']} | {r['tol']:.0e} | {r['steps']} | {r['evals']} | "
                         f"{1e3 * r['wall']:.1f} | {r['steps_per_s']:.0f} | {r['err']:.1e} | "
                         f"{r['energy']:.1e} |")
        lines.append("\nCheapest run reaching a relative error (wall time in ms):\n")
        lines.append("| target | taylor (order) | dop853 | rk45 |")
        lines.append("|---|---:|---:|---:|")
        for target in (1e-6, 1e-8, 1e-10, 1e-12):
            cells = []
            for m in ("taylor", "dop853", "rk45"):
                b = cost_for(res["rows"], m, target)
                cells.append("—" if b is None else f"{1e3 * b['wall']:.1f}"
                             + (f" ({b['method'].split('-')[1]})" if m == "taylor" else ""))
            lines.append(f"| {target:.0e} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def plots(results, out_dir, T_energy=5.0):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.0 * len(results), 4.2), layout="constrained")
    axes = fig.subplots(1, len(results), squeeze=False)[0]
    styles = {"dop853": ("C0", "s"), "rk45": ("C1", "^"), "taylor-10": ("C2", "o"),
              "taylor-20": ("C3", "o"), "taylor-30": ("C4", "o")}
    for ax, res in zip(axes, results):
        methods = sorted({r["method"] for r in res["rows"]})
        for m in methods:
            rs = [r for r in res["rows"] if r["method"] == m]
            c, mk = styles.get(m, ("k", "x"))
            ax.loglog([max(r["err"], 1e-17) for r in rs], [1e3 * r["wall"] for r in rs],
                      marker=mk, color=c, label=m)
        ax.set_xlabel("relative error of y(T)")
        ax.set_ylabel("wall time [ms]")
        ax.set_title(f"{res['robot']}, free motion, T = {res['T']:g} s", fontsize="medium")
        ax.grid(alpha=0.3, which="both")
        ax.invert_xaxis()
        ax.legend(fontsize="small")
    fig.savefig(f"{out_dir}/simulation_work_precision.png", dpi=110)

    # energy drift over a longer free motion of the first arm (or robot), at two tolerances
    from anadyn.numeric.simulate import simulate

    pick = results[1] if len(results) > 1 else results[0]
    label, dyn = pick["robot"], pick["dyn"]
    q0, dq0 = start_state(dyn)
    fig = Figure(figsize=(7.5, 4.2), layout="constrained")
    ax = fig.subplots()
    runs = (("taylor", 1e-8, "C3", "-"), ("dop853", 1e-8, "C0", "-"), ("rk45", 1e-8, "C1", "-"),
            ("taylor", 1e-12, "C3", "--"), ("dop853", 1e-12, "C0", "--"))
    for integ, tol, c, ls in runs:
        kw = {"order": 20} if integ == "taylor" else {}
        s = simulate(dyn, duration=T_energy, integrator=integ, q0=q0, dq0=dq0, rtol=tol,
                     atol=tol, samples=1001, **kw)
        relE = np.abs(s.E - s.E[0]) / np.abs(s.Ek).max()
        ax.semilogy(s.t, np.maximum(relE, 1e-17), ls, color=c, lw=1.0,
                    label=f"{integ}{' (order 20)' if integ == 'taylor' else ''}, tol {tol:g}: "
                          f"{s.steps} steps, {1e3 * s.wall:.0f} ms")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("|E(t) − E(0)| / max E_k")
    ax.set_title(f"{label}: energy error of a free motion under gravity", fontsize="medium")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize="small")
    fig.savefig(f"{out_dir}/simulation_energy.png", dpi=110)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer tolerances, one repetition")
    ap.add_argument("--duration", type=float, default=2.0)
    ap.add_argument("--plots", default=None, help="folder for the PNG plots")
    ap.add_argument("--json", default=None, help="write the raw figures as JSON")
    ap.add_argument("--backend", default="auto", help="the Taylor tape: auto, c or numpy")
    a = ap.parse_args(argv)
    global BACKEND
    BACKEND = a.backend
    results = []
    for label, dyn in robots():
        t = time.perf_counter()
        res = bench_robot(label, dyn, a.duration, a.quick)
        res["dyn"] = dyn
        results.append(res)
        print(f"{label}: benchmarked in {time.perf_counter() - t:.1f} s", file=sys.stderr)
    print(report(results))
    if a.json:
        with open(a.json, "w") as f:
            json.dump([{k: v for k, v in r.items() if k != "dyn"} for r in results], f, indent=1)
    if a.plots:
        plots(results, a.plots)


if __name__ == "__main__":
    main()
