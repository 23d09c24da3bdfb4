"""Timofeev's law with and without the gyroscopic forces: error convergence and stability margin.

    .venv/bin/python bench/gyro_study.py [--quick] [--plots DIR] [--json FILE]

The question the paper leaves open (Telegin 2022, §5): how much does dropping the gyroscopic
forces g from  Q = H[q̈_p − A ẋ − B x] + h + G  change the error convergence and the stability
margin?  With the model exact, the full law gives ẍ + A ẋ + B x = 0; the law without g gives

    ẍ + A ẋ + B x = −H(q)⁻¹ g(q, q̇),     q̇ = q̇_p + ẋ.

Measured on the paper's examples (telegin-fig1..3) and two industrial arms (PUMA 560, Panda, from
the library when present, otherwise seeded random 6R arms), each tracking a sinusoid on every
joint (amplitude a_j = 0.5 rad or 0.1 m, periods 1.5…3 s spread over the joints, divided by a
speed factor s), gains A = 2ζω E, B = ω² E with ζ = 1:

1. residual error: max_t max_j |x_j|/a_j from x(0) = 0 over T = 4 s, versus ω;
2. convergence: a small initial error (10⁻⁴ a_j) as the difference of two runs, and the time
   after which it stays below 1 % (critically damped linear loop: ωt = 6.64);
3. stability margin: the smallest ω for which the loop stays bounded — the error never exceeds
   the programmed amplitude (max |x_j|/a_j < 1) and the integration does not blow up — for
   s = 0.5, 1, 2, found by bisection; with g kept it is 0 (checked at the bottom of the range);
4. with perturbed parameters (±20 %, five seeds; only models with symbolic parameters);
5. the operation count of the law each way (the cheapest form of each).

Integration: DOP853 at rtol = atol = 1e-10 on the generated code (the Taylor integrator gives the
same numbers; the tests check both).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np
import symengine as se

from anadyn import derive, load
from anadyn.model.library import list_robots
from anadyn.numeric.control import Sinusoid, Timofeev, gains, velocity_terms, _ops
from anadyn.numeric.forward import ForwardDynamics
from anadyn.numeric.simulate import _scipy_integrate
from anadyn.verify.random_robots import random_model

T_RUN = 4.0
OMEGAS = (1.0, 2.0, 3.0, 5.0, 7.0, 10.0, 15.0, 20.0, 30.0, 50.0)


def robots():
    names = {n for n, _ in list_robots()}
    out = [(n, derive(load(n))) for n in ("telegin-fig1", "telegin-fig2", "telegin-fig3")]
    arms = [n for n in ("puma560", "panda") if n in names]
    for n in arms:
        out.append((n, derive(load(n).without_drives())))   # the tables: rigid bodies
    seed = 1
    while len(out) < 5:
        m = random_model(np.random.default_rng(seed), 6, joint_types=("revolute",),
                         aligned_axes_prob=0.5, name=f"random-6R-s{seed}", gravity="default")
        out.append((f"random-6R (seed {seed})", derive(m)))
        seed += 1
    return out


class Case:
    """One robot: its programmed motion, and the two laws bound once (gains set per run)."""

    def __init__(self, label, dyn, values=None):
        self.label, self.dyn = label, dyn
        N = self.N = dyn.N
        pr = np.array([b.joint.type.name == "prismatic" for b in dyn.model.bodies])
        self.amp = np.where(pr, 0.1, 0.5)
        self.center = np.where(pr, 0.2, 0.3)
        self.periods = np.linspace(1.5, 3.0, N)
        self.values = dyn.model.parameter_values(values)
        self.fd = ForwardDynamics(dyn, self.values).scalar
        self.laws = {}

    def trajectory(self, speed):
        return Sinusoid(self.center, self.amp, 2 * math.pi * speed / self.periods)

    def law(self, gyro, perturb=0.0, seed=0):
        key = (gyro, perturb, seed)
        if key not in self.laws:
            self.laws[key] = Timofeev(self.trajectory(1.0), gyro=gyro, perturb=perturb,
                                      seed=seed).bind(self.dyn, self.values)
        return self.laws[key]

    def run(self, omega, gyro, speed=1.0, x0=None, perturb=0.0, seed=0, samples=801,
            tol=1e-10):
        """(t, x) or None when the integration blew up / failed."""
        law = self.law(gyro, perturb, seed)
        law.trajectory = traj = self.trajectory(speed)
        law.A, law.B = gains(self.N, omega, 1.0)
        N, fd, ctrl = self.N, self.fd, law.scalar
        qp0, dqp0, _ = traj.eval(0.0)
        y0 = np.r_[qp0 + (0 if x0 is None else x0), dqp0]
        bound = 50.0 * self.amp.max() + 10.0

        def fun(t, y):
            s = y.tolist()
            q, dq = s[:N], s[N:]
            return dq + fd(q, dq, ctrl(t, q, dq))

        t_eval = np.linspace(0.0, T_RUN, samples)
        try:
            with np.errstate(all="ignore"):
                t, Y, *_ = _scipy_integrate("dop853", _guard(fun, bound, N), T_RUN, y0, t_eval,
                                            tol, tol, math.inf, None)
        except Exception:
            return None
        if len(t) < len(t_eval):
            return None
        qp, _, _ = traj.eval(t)
        return t, Y[:, :N] - qp


class _Blowup(Exception):
    pass


def _guard(fun, bound, N):
    def f(t, y):
        if abs(y[:N]).max() > bound or not np.all(np.isfinite(y)):
            raise _Blowup
        return fun(t, y)
    return f


def rel(case, x):
    return float((np.abs(x) / case.amp).max())


def residual(case, omega, gyro, speed=1.0, **kw):
    r = case.run(omega, gyro, speed, **kw)
    return math.inf if r is None else rel(case, r[1])


def settling(case, omega, gyro, eps=1e-4):
    """Time after which a small initial error stays below 1 % (difference of two runs)."""
    sign = np.where(np.arange(case.N) % 2 == 0, 1.0, -1.0)
    r0 = case.run(omega, gyro, tol=1e-12)
    r1 = case.run(omega, gyro, x0=eps * case.amp * sign, tol=1e-12)
    if r0 is None or r1 is None:
        return math.nan, None
    t, dx = r0[0], (r1[1] - r0[1]) / (eps * case.amp)
    env = np.abs(dx).max(axis=1)
    above = np.nonzero(env >= 0.01)[0]
    ts = (t[above[-1] + 1] if len(above) and above[-1] + 1 < len(t)
          else (math.nan if len(above) else 0.0))
    return float(ts), (t, env)


def min_stable_omega(case, speed, lo=0.25, hi=100.0, iters=10):
    """Smallest ω with a bounded loop (max |x|/a < 1, no blow-up) without g; bisection in log ω."""
    ok = lambda w: residual(case, w, False, speed, samples=201, tol=1e-9) < 1.0  # noqa: E731
    if ok(lo):
        return lo
    if not ok(hi):
        return math.inf
    for _ in range(iters):
        mid = math.sqrt(lo * hi)
        lo, hi = (lo, mid) if ok(mid) else (mid, hi)
    return hi


def law_ops(dyn):
    N = dyn.N
    v = [se.Symbol(f"_v{k}") for k in range(N)]
    out = {}
    for gyro in (True, False):
        vt = velocity_terms(dyn, gyro)
        exprs = [se.Add(*[dyn.H_composite[j][k] * v[k] for k in range(N)]) + vt.exprs[j]
                 + dyn.moments.G[j + 1] for j in range(N)]
        out[gyro] = (_ops(dyn, exprs), vt.form)
    return out


def study(quick=False):
    res = []
    for label, dyn in robots():
        t0 = time.perf_counter()
        case = Case(label, dyn)
        omegas = OMEGAS[::2] if quick else OMEGAS
        r = {"robot": label, "N": dyn.N, "omegas": list(omegas)}
        r["residual_gyro"] = [residual(case, w, True) for w in omegas]
        r["residual_nogyro"] = [residual(case, w, False) for w in omegas]
        r["gyro_ok_at_0.25"] = residual(case, 0.25, True) < 1e-6
        r["settling"] = {}
        r["envelopes"] = {}
        for w in ((10.0,) if quick else (5.0, 10.0, 20.0)):
            tg, eg = settling(case, w, True)
            tn, en = settling(case, w, False)
            r["settling"][w] = (tg, tn)
            r["envelopes"][w] = (eg, en)
        r["omega_min"] = {s: min_stable_omega(case, s, iters=6 if quick else 10)
                          for s in ((1.0,) if quick else (0.5, 1.0, 2.0))}
        if dyn.params:
            pert = []
            for seed in range(2 if quick else 5):
                pert.append((residual(case, 10.0, True, perturb=0.2, seed=seed),
                             residual(case, 10.0, False, perturb=0.2, seed=seed)))
            r["perturbed"] = pert
        r["ops"] = {str(k): v for k, v in law_ops(dyn).items()}
        # an example run for the plot: x(0) = 0.1 a, ω = 5
        sign = np.where(np.arange(dyn.N) % 2 == 0, 1.0, -1.0)
        r["example"] = {g: case.run(5.0, g, x0=0.1 * case.amp * sign) for g in (True, False)}
        r["case"] = case
        res.append(r)
        print(f"{label}: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    return res


def fmt(x, spec=".1e"):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "—"
    if isinstance(x, float) and math.isinf(x):
        return "diverges"
    return format(x, spec)


def report(res):
    L = []
    L.append("Residual tracking error max_t max_j |x_j|/a_j from x(0) = 0 (T = 4 s, speed 1) "
             "without the gyroscopic forces; with them every entry is below "
             f"{max(max(r['residual_gyro']) for r in res):.0e} (the integration tolerance).\n")
    om = res[0]["omegas"]
    L.append("| robot | " + " | ".join(f"ω = {w:g}" for w in om) + " |")
    L.append("|---|" + "---:|" * len(om))
    for r in res:
        L.append(f"| {r['robot']} | " + " | ".join(fmt(x, ".2g") for x in r["residual_nogyro"])
                 + " |")
    L.append("\nSettling time of a small initial error (to 1 %), with g / without g "
             "[s] (linear loop: 6.64/ω):\n")
    ws = list(res[0]["settling"])
    L.append("| robot | " + " | ".join(f"ω = {w:g}: with / without" for w in ws) + " |")
    L.append("|---|" + "---:|" * len(ws))
    for r in res:
        L.append(f"| {r['robot']} | " + " | ".join(
            f"{fmt(r['settling'][w][0], '.3f')} / {fmt(r['settling'][w][1], '.3f')}"
            for w in ws) + " |")
    L.append("\nSmallest ω (ζ = 1) that keeps the loop bounded (max |x_j|/a_j < 1, no "
             "blow-up) without g, by speed factor s; with g the loop is bounded for every ω "
             "tried (down to 0.25 rad/s):\n")
    ss = list(res[0]["omega_min"])
    L.append("| robot | " + " | ".join(f"s = {s:g}" for s in ss) + " | with g at ω = 0.25 |")
    L.append("|---|" + "---:|" * (len(ss) + 1))
    for r in res:
        L.append(f"| {r['robot']} | " + " | ".join(fmt(r['omega_min'][s], '.2f') for s in ss)
                 + f" | {'bounded' if r['gyro_ok_at_0.25'] else 'NOT bounded'} |")
    pr = [r for r in res if "perturbed" in r]
    if pr:
        L.append("\nParameters perturbed by ±20 % (uniform, each parameter but g), ω = 10, "
                 "residual max |x_j|/a_j, with g / without g, per seed:\n")
        L.append("| robot | " + " | ".join(f"seed {i}" for i in range(len(pr[0]["perturbed"])))
                 + " |")
        L.append("|---|" + "---:|" * len(pr[0]["perturbed"]))
        for r in pr:
            L.append(f"| {r['robot']} | " + " | ".join(f"{fmt(a, '.2g')} / {fmt(b, '.2g')}"
                                                      for a, b in r["perturbed"]) + " |")
    L.append("\nOperations of the law Q = H v + (velocity terms) + G (cheapest form each way; "
             "parameter-only definitions excluded):\n")
    L.append("| robot | with g | form | without g | form |")
    L.append("|---|---:|---|---:|---|")
    for r in res:
        (a, fa), (b, fb) = r["ops"]["True"], r["ops"]["False"]
        L.append(f"| {r['robot']} | {a} | {fa} | {b} | {fb} |")
    return "\n".join(L)


def plots(res, out_dir):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 4.5), layout="constrained")
    ax = fig.subplots()
    for i, r in enumerate(res):
        c = f"C{i}"
        ax.loglog(r["omegas"], [min(x, 1e3) for x in r["residual_nogyro"]], "o-", color=c,
                  label=f"{r['robot']} without g")
        ax.loglog(r["omegas"], np.maximum(r["residual_gyro"], 1e-13), ":", color=c, lw=0.8)
    w = np.array([5.0, 50.0])
    ax.loglog(w, 0.5 * (w / 5.0) ** -2, "k--", lw=0.8, label="slope ω⁻²")
    ax.axhline(1.0, color="grey", lw=0.6)
    ax.set_xlabel("ω [rad/s] (A = 2ω E, B = ω² E)")
    ax.set_ylabel("max_t max_j |x_j| / a_j   (x(0) = 0)")
    ax.set_title("Residual tracking error of Timofeev's law without the gyroscopic forces\n"
                 "(dotted: with them — the integration tolerance)", fontsize="medium")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize="small", ncol=2)
    fig.savefig(f"{out_dir}/control_gyro_residual.png", dpi=110)

    fig = Figure(figsize=(7.5, 4.2), layout="constrained")
    ax = fig.subplots()
    w = 10.0
    for i, r in enumerate(res):
        eg, en = r["envelopes"].get(w, (None, None))
        if en is not None:
            ax.semilogy(en[0], np.maximum(en[1], 1e-9), color=f"C{i}",
                        label=f"{r['robot']} without g")
        if i == 0 and eg is not None:
            ax.semilogy(eg[0], np.maximum(eg[1], 1e-9), "k--", lw=1.2, label="with g (every robot)")
    t = np.linspace(0, T_RUN, 400)
    ax.semilogy(t, (1 + w * t) * np.exp(-w * t), "k:", lw=0.8, label="(1 + ωt) e^{−ωt}")
    ax.axhline(0.01, color="grey", lw=0.6)
    ax.set_ylim(1e-6, 3)
    ax.set_xlim(0, 2.0)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("max_j |δx_j(t)| / |δx_j(0)|")
    ax.set_title(f"Decay of a small initial error, ω = {w:g} rad/s, ζ = 1", fontsize="medium")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize="small", ncol=2)
    fig.savefig(f"{out_dir}/control_gyro_convergence.png", dpi=110)

    ex = [r for r in res if r["robot"] in ("puma560", "panda")] or res[-2:]
    fig = Figure(figsize=(7.5, 3.0 * len(ex)), layout="constrained")
    axes = fig.subplots(len(ex), 1, squeeze=False)[:, 0]
    for ax, r in zip(axes, ex):
        for g, style in ((True, "--"), (False, "-")):
            run = r["example"][g]
            if run is None:
                continue
            t, x = run
            for j in range(x.shape[1]):
                ax.plot(t, x[:, j], style, color=f"C{j}", lw=1.0 if g else 1.3,
                        label=(f"x{j + 1}" if not g else None))
        ax.set_ylabel("x = q − q_p [rad]")
        ax.set_title(f"{r['robot']}: ω = 5 rad/s, x(0) = ±0.05 rad — dashed: with g, solid: "
                     "without g", fontsize="medium")
        ax.grid(alpha=0.3)
        ax.legend(fontsize="x-small", ncol=7)
    axes[-1].set_xlabel("t [s]")
    fig.savefig(f"{out_dir}/control_gyro_tracking.png", dpi=110)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--plots", default=None)
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    res = study(a.quick)
    print(report(res))
    if a.plots:
        plots(res, a.plots)
    if a.json:
        keep = ("robot", "N", "omegas", "residual_gyro", "residual_nogyro", "settling",
                "omega_min", "perturbed", "ops", "gyro_ok_at_0.25")
        with open(a.json, "w") as f:
            json.dump([{k: r[k] for k in keep if k in r} for r in res], f, indent=1, default=str)


if __name__ == "__main__":
    main()
