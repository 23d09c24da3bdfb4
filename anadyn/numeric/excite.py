"""Excitation trajectories for identification: periodic finite Fourier series (Swevers et al.)
whose base regressor, stacked over one period, is as well conditioned as the optimiser finds.

**The trajectory.**  Joint j follows, with ω = 2π/T and ω_l = l ω,

    q_j(t)  = q0_j + Σ_{l=1..K} [ (a_jl/ω_l) sin ω_l t − (b_jl/ω_l) cos ω_l t + b_jl/ω_l ]
    q̇_j(t)  = Σ_l [ a_jl cos ω_l t + b_jl sin ω_l t ]
    q̈_j(t)  = Σ_l ω_l [ −a_jl sin ω_l t + b_jl cos ω_l t ]

(the constant Σ_l b_jl/ω_l puts q_j(0) = q0_j).  It starts at rest by construction:
q̇_j(0) = Σ_l a_jl = 0 and q̈_j(0) = Σ_l ω_l b_jl = 0 fix the first harmonic,

    a_j1 = −Σ_{l≥2} a_jl,      b_j1 = −Σ_{l≥2} l b_jl,

so the free coefficients are a_jl, b_jl for l = 2..K (K ≥ 2), 2N(K − 1) numbers x; q, q̇, q̈ at
any time are linear in x.  q0_j is the middle of joint j's position limits.

**Limits.**  q_lo,j ≤ q_j(t) ≤ q_hi,j and |q̇_j(t)| ≤ q̇_max,j, from ``Joint.limits`` (the YAML
``limits: {q: [lo, hi], dq: max}``, URDF ``<limit lower upper velocity>``); where not given,
:data:`DEFAULT_Q` (±π rad for revolute and helical joints, ±1 m for prismatic ones) and
:data:`DEFAULT_DQ` (2 rad/s, 1 m/s).  They are imposed as linear inequalities on x at
M = 16K equally spaced times, tightened by the margin μ = cos(πK/M) for the extrema between
them, and checked (``limits_ok``) at the S samples returned and at 20M times over the period.

**The criterion.**  The base regressor Y_base (:mod:`anadyn.numeric.regressor`, drive columns
included) at the S samples t_k = kT/S is stacked into W (S·N × r); the optimiser (SciPy's
SLSQP, from ``restarts`` random feasible starting points drawn from ``seed``) minimises
log cond(W), cond(W) = σ_max/σ_min (from the eigenvalues σ² of WᵀW while optimising, by the
SVD of W for the figure reported), with the gradient by forward differences (the regressor
evaluated once for the 2N(K−1) + 1 points).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DEFAULT_Q = {"revolute": (-np.pi, np.pi), "helical": (-np.pi, np.pi), "prismatic": (-1.0, 1.0)}
DEFAULT_DQ = {"revolute": 2.0, "helical": 2.0, "prismatic": 1.0}
_HUGE = 1e300


def joint_limits(model) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q_lo, q_hi, q̇_max), arrays of N: each joint's limits, the defaults where not given."""
    lo, hi, dq = [], [], []
    for b in model.bodies:
        jt = b.joint
        lim = jt.limits or (None, None, None)
        dlo, dhi = DEFAULT_Q[jt.type.name]
        lo.append(dlo if lim[0] is None else float(lim[0]))
        hi.append(dhi if lim[1] is None else float(lim[1]))
        dq.append(DEFAULT_DQ[jt.type.name] if lim[2] is None else float(lim[2]))
    return np.array(lo), np.array(hi), np.array(dq)


@dataclass(frozen=True)
class Fourier:
    """The finite Fourier series of the module docstring: ``a``, ``b`` (N × K, first harmonic
    included), ``q0`` (N), the period ``T``."""

    a: np.ndarray
    b: np.ndarray
    q0: np.ndarray
    T: float

    @property
    def K(self) -> int:
        """The number of harmonics."""
        return self.a.shape[1]

    def __call__(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, q̇, q̈) at the times ``t`` (shape (S,)): arrays (S, N)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        w = 2 * np.pi / self.T * np.arange(1, self.K + 1)           # ω_l
        s, c = np.sin(np.outer(t, w)), np.cos(np.outer(t, w))        # (S, K)
        q = self.q0 + (s / w) @ self.a.T - (c / w) @ self.b.T + (self.b / w).sum(axis=1)
        dq = c @ self.a.T + s @ self.b.T
        ddq = (-s * w) @ self.a.T + (c * w) @ self.b.T
        return q, dq, ddq


def fourier(x: np.ndarray, N: int, K: int, q0, T: float) -> Fourier:
    """The series of the free coefficients x = (a_jl, b_jl for l = 2..K, joint by joint: a then
    b), with a_j1 = −Σ_{l≥2} a_jl and b_j1 = −Σ_{l≥2} l b_jl (rest at t = 0)."""
    x = np.asarray(x, dtype=float).reshape(N, 2, K - 1)
    a2, b2 = x[:, 0], x[:, 1]
    l = np.arange(2, K + 1)
    a = np.concatenate([-a2.sum(axis=1, keepdims=True), a2], axis=1)
    b = np.concatenate([-(b2 * l).sum(axis=1, keepdims=True), b2], axis=1)
    return Fourier(a, b, np.asarray(q0, dtype=float), float(T))


def _linear_maps(N: int, K: int, T: float, t):
    """Matrices P, V (len(t)·N × 2N(K−1)) with q − q0 = P x and q̇ = V x at the times t (rows
    time-major, joint inner): the series is linear in x."""
    n = 2 * N * (K - 1)
    P = np.empty((len(t) * N, n))
    V = np.empty((len(t) * N, n))
    zero = np.zeros(N)
    for i in range(n):
        e = np.zeros(n)
        e[i] = 1.0
        q, dq, _ = fourier(e, N, K, zero, T)(t)
        P[:, i], V[:, i] = q.ravel(), dq.ravel()
    return P, V


@dataclass(frozen=True)
class Excitation:
    """An optimised excitation trajectory: the ``series``, cond(W) at its samples
    (``condition``) and at the best starting point (``initial``), the sample times ``t`` and
    (q, q̇, q̈) there, and whether they satisfy the limits (``limits_ok``)."""

    series: Fourier
    condition: float
    initial: float
    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    limits_ok: bool
    limits: tuple


def condition(W: np.ndarray) -> float:
    """cond(W) = σ_max/σ_min (inf when σ_min = 0)."""
    sv = np.linalg.svd(W, compute_uv=False)
    return float(sv[0] / sv[-1]) if sv[-1] > 0 else float("inf")


def within(limits, q, dq, tol: float = 1e-9) -> bool:
    """Whether q_lo ≤ q ≤ q_hi and |q̇| ≤ q̇_max (up to ``tol``) at every sample."""
    lo, hi, vmax = limits
    return bool(np.all(q >= lo - tol) and np.all(q <= hi + tol)
                and np.all(np.abs(dq) <= vmax + tol))


def excite(base, K: int, T: float, samples: int = 100, *, seed: int = 0, restarts: int = 3,
           maxiter: int = 100, params=None) -> Excitation:
    """The excitation trajectory of ``base`` (a :class:`~anadyn.numeric.regressor.Base`): K
    harmonics, period T, ``samples`` samples over one period; SLSQP from ``restarts`` random
    feasible starts (module docstring)."""
    from scipy.optimize import minimize

    from anadyn.numeric.regressor import columns_function

    if K < 2:
        raise ValueError("K must be at least 2 (rest at t = 0 fixes the first harmonic)")
    reg = base.regressor
    model, N = reg.model, reg.N
    Y = columns_function(reg, base.columns, base.at if params is None else params)
    limits = joint_limits(model)
    lo, hi, vmax = limits
    q0 = (lo + hi) / 2
    half = (hi - lo) / 2
    t = np.arange(samples) * T / samples
    M = 16 * K
    grid = np.arange(M) * T / M
    P, V = _linear_maps(N, K, T, grid)
    # |P x| ≤ μ·half (per joint), |V x| ≤ μ·vmax, μ = cos(πK/M): A x ≤ c
    mu = np.cos(np.pi * K / M)
    A = np.vstack([P, -P, V, -V])
    c = mu * np.concatenate([np.tile(half, M)] * 2 + [np.tile(vmax, M)] * 2)
    n = 2 * N * (K - 1)

    def log_conds(X) -> np.ndarray:
        """log cond(W) at each row of X, the regressor evaluated once for all of them."""
        X = np.atleast_2d(X)
        states = [fourier(x, N, K, q0, T)(t) for x in X]
        q, dq, ddq = (np.concatenate([s_[i] for s_ in states]) for i in range(3))
        W = Y(q, dq, ddq).reshape(len(X), samples * N, -1)
        lam = np.linalg.eigvalsh(np.einsum("kij,kil->kjl", W, W))      # σ² of each W
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.sqrt(lam[:, -1] / np.maximum(lam[:, 0], 0.0))
        return np.log(np.minimum(np.nan_to_num(r, nan=_HUGE), _HUGE))

    memo: dict = {}

    def both(x):
        key = x.tobytes()
        if key not in memo:
            h = 1e-6 * np.maximum(1.0, np.abs(x))
            f = log_conds(np.vstack([x, x + np.diag(h)]))
            memo.clear()
            memo[key] = (float(f[0]), (f[1:] - f[0]) / h)
        return memo[key]

    cons = [{"type": "ineq", "fun": lambda x: c - A @ x, "jac": lambda x: -A}]
    rng = np.random.default_rng(seed)
    best = None
    for _ in range(max(1, restarts)):
        x0 = rng.normal(size=n)
        x0 *= 0.8 / max(np.max(np.abs(A @ x0) / c), 1e-300)     # feasible, 80 % of the limits
        f0 = float(log_conds(x0)[0])
        res = minimize(lambda x: both(x)[0], x0, jac=lambda x: both(x)[1], method="SLSQP",
                       constraints=cons, options={"maxiter": maxiter, "ftol": 1e-8})
        x, f = x0, f0
        if np.all(A @ res.x <= c + 1e-9):            # SLSQP may end slightly outside
            fx = float(log_conds(res.x)[0])
            if fx < f0:
                x, f = res.x, fx
        if best is None or f < best[0]:
            best = (f, x, x0)
    _, x, x0 = best

    def cond_at(x):
        return condition(Y(*fourier(x, N, K, q0, T)(t)).reshape(samples * N, -1))

    series = fourier(x, N, K, q0, T)
    q, dq, ddq = series(t)
    dense = series(np.arange(20 * M) * T / (20 * M))
    ok = within(limits, q, dq) and within(limits, dense[0], dense[1])
    return Excitation(series, cond_at(x), cond_at(x0), t, q, dq, ddq, ok, limits)


def csv_text(ex: Excitation) -> str:
    """``t,q1..qN,dq1..dqN,ddq1..ddqN`` and one row per sample (17 significant digits)."""
    N = ex.q.shape[1]
    head = ["t"] + [f"{p}{j}" for p in ("q", "dq", "ddq") for j in range(1, N + 1)]
    rows = np.column_stack([ex.t, ex.q, ex.dq, ex.ddq])
    return "\n".join([",".join(head)] + [",".join(f"{v:.17g}" for v in r) for r in rows]) + "\n"
