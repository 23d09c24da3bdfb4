"""A minimum-effort point-to-point motion of the Franka Panda in CasADi, from generated code.

    anadyn derive panda --casadi panda_casadi.py > /dev/null
    python docs/casadi_trajectory.py [panda_casadi.py] [--intervals 20]

(the CasADi module from the file, or rendered in memory without one; the joint limits and the
NumPy module of the check from anadyn's own derivation of the Panda).
The problem (direct multiple shooting, CasADi ``Opti`` + Ipopt): move from rest at q0 to rest
at q1 in T = 1 s,

    minimise   Σ_k |τ_k|² Δt               (piecewise-constant joint torques τ_k, k < M)
    subject to x_{k+1} = RK4(x_k, τ_k, Δt)  (4 steps of Δt/4),  x = (q, q̇),
               q̈ = fd(q, q̇, τ)  (the generated ``fd``),
               x_0 = (q0, 0), x_M = (q1, 0),  q_lo ≤ q_k ≤ q_hi,  |q̇_k| ≤ q̇_max

with the joint limits (q_lo, q_hi, q̇_max) of the model's description.  The check is independent
of the discretisation: the optimal torques, applied to the NumPy module's ``fd`` by SciPy's
adaptive integrator (``solve_ivp``, DOP853), must bring the arm to rest at q1.
"""
from __future__ import annotations

import argparse
import importlib.util
import time

import casadi as ca
import numpy as np

Q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
Q1 = np.array([1.0, 0.3, -0.5, -1.5, 0.5, 1.2, 0.0])


def load_file(path, name="generated"):
    """A generated module (``anadyn derive … --casadi/--python FILE``) imported from its file."""
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def rk4_step(fd, N, dt, substeps=4):
    """x⁺ = ``substeps`` RK4 steps of ẋ = (q̇, fd(q, q̇, τ)) over ``dt``, one
    casadi.Function(x, τ)."""
    x0, u = ca.SX.sym("x", 2 * N), ca.SX.sym("u", N)

    def f(x):
        return ca.vertcat(x[N:], fd(x[:N], x[N:], u))

    h, x = dt / substeps, x0
    for _ in range(substeps):
        k1 = f(x)
        k2 = f(x + h / 2 * k1)
        k3 = f(x + h / 2 * k2)
        k4 = f(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.Function("F", [x0, u], [x])


def solve(mod, q0, q1, limits, *, T=1.0, M=20, substeps=4):
    """The optimal motion (see the module docstring) with the functions of CasADi module ``mod``:
    a dict with the torques ``tau`` (M×N), the states ``x`` ((M+1)×2N), the cost Σ|τ|²Δt,
    Ipopt's ``iterations`` and ``status`` and the solve time ``seconds``."""
    N = len(q0)
    dt = T / M
    F = rk4_step(mod.fd, N, dt, substeps)
    lo, hi, dqmax = (np.array(v, dtype=float) for v in zip(*limits))
    opti = ca.Opti()
    X = opti.variable(2 * N, M + 1)
    U = opti.variable(N, M)
    opti.minimize(ca.sumsqr(U) * dt)
    for k in range(M):
        opti.subject_to(X[:, k + 1] == F(X[:, k], U[:, k]))
    opti.subject_to(X[:, 0] == np.concatenate([q0, np.zeros(N)]))
    opti.subject_to(X[:, M] == np.concatenate([q1, np.zeros(N)]))
    for k in range(1, M):
        opti.subject_to(opti.bounded(lo, X[:N, k], hi))
        opti.subject_to(opti.bounded(-dqmax, X[N:, k], dqmax))
    # initial guess: the straight line at rest, held against gravity
    s = np.linspace(0.0, 1.0, M + 1)
    guess = q0[:, None] + (q1 - q0)[:, None] * s
    opti.set_initial(X[:N, :], guess)
    opti.set_initial(U, np.hstack([np.array(mod.G(guess[:, k])) for k in range(M)]))
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes"})
    t = time.perf_counter()
    sol = opti.solve()
    seconds = time.perf_counter() - t
    stats = sol.stats()
    return dict(tau=np.array(sol.value(U)).T, x=np.array(sol.value(X)).T,
                cost=float(sol.value(opti.f)), iterations=int(stats["iter_count"]),
                status=stats["return_status"], seconds=seconds, dt=dt)


def simulate(fd_numpy, q0, tau, dt, *, rtol=1e-10, atol=1e-12):
    """The final state (q, q̇) of ``fd_numpy`` (the NumPy module's forward dynamics) driven by
    the piecewise-constant torques ``tau`` (M×N) from rest at q0, with SciPy's DOP853."""
    from scipy.integrate import solve_ivp

    N = len(q0)
    x = np.concatenate([q0, np.zeros(N)])
    for u in tau:
        r = solve_ivp(lambda t, x: np.concatenate([x[N:], fd_numpy(x[:N], x[N:], u)]),
                      (0.0, dt), x, method="DOP853", rtol=rtol, atol=atol)
        x = r.y[:, -1]
    return x[:N], x[N:]


def _modules(path):
    """(CasADi module, NumPy module, joint limits): from ``path`` (and the Panda's limits), or
    derived here."""
    from anadyn import load
    from anadyn.codegen import casadi_backend, numpy_backend
    from anadyn.derivation import derive

    model = load("panda")
    limits = [b.joint.limits for b in model.bodies]
    dyn = derive(model)
    cas = load_file(path) if path else numpy_backend.load_module(
        casadi_backend.render(dyn, title=model.title), "panda_casadi")
    return cas, numpy_backend.load_module(numpy_backend.render(dyn, title=model.title)), limits


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("module", nargs="?", help="the module of `anadyn derive panda --casadi`")
    ap.add_argument("--intervals", type=int, default=20, help="M, the shooting intervals")
    a = ap.parse_args(argv)
    cas, num, limits = _modules(a.module)
    r = solve(cas, Q0, Q1, limits, M=a.intervals)
    q, dq = simulate(num.fd, Q0, r["tau"], r["dt"])
    lo, hi, dqmax = (np.array(v) for v in zip(*limits))
    qs, dqs = r["x"][:, :len(Q0)], r["x"][:, len(Q0):]
    margin = min((qs - lo).min(), (hi - qs).min())
    print(f"M = {a.intervals}: {r['status']} after {r['iterations']} iterations "
          f"({r['seconds']:.2f} s)")
    print(f"cost sum |tau|^2 dt = {r['cost']:.6g} N^2 m^2 s; max |tau| = "
          f"{np.abs(r['tau']).max():.4g} N m")
    print(f"simulated (DOP853): |q(T) - q1|_max = {np.abs(q - Q1).max():.3g} rad, "
          f"|dq(T)|_max = {np.abs(dq).max():.3g} rad/s")
    print(f"closest approach to a position limit {margin:.3g} rad; "
          f"max |dq|/dq_max = {(np.abs(dqs) / dqmax).max():.3f}")


if __name__ == "__main__":
    main()
