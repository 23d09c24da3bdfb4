"""Timofeev's control law (Telegin 2022, eq. 5.1) and programmed trajectories.

    Q = H(q) [q̈_p(t) − A ẋ − B x] + h(q, q̇) + G(q),      x = q − q_p(t),  ẋ = q̇ − q̇_p(t)

with A, B constant gain matrices (for a model with drives H holds the armature and the law adds
the friction F(q̇), which it then cancels).  With the controller's model equal to the plant, the
closed loop is exactly linear, ẍ + A ẋ + B x = 0.  Options:

* ``gyro=False`` drops the gyroscopic forces g (form 3, ``dyn.form3.gyro``) from the law:
  Q = H v + (h − g) + G, v = q̈_p − A ẋ − B x.  The closed loop then reads
  ẍ + A ẋ + B x = −H⁻¹ g(q, q̇): a disturbance that does no work on the actual motion
  (Σ g_j q̇_j ≡ 0), but need not vanish as x → 0 while q̇_p ≠ 0;
* ``params`` (stale values) and ``perturb`` (random relative errors) give the controller a model
  whose parameters differ from the plant's.

Gains: ``omega``, ``zeta`` give A = 2ζω E, B = ω² E (each error component a damped oscillator
with natural frequency ω and damping ratio ζ; ζ = 1 is critical damping), or pass ``A``, ``B``
(a number, a diagonal as a vector, or a matrix).

Trajectories q_p(t) know their Taylor coefficients at any t₀, so the law can also be propagated
by the Taylor integrator (:mod:`anadyn.numeric.taylor`) with no finite differences:
:class:`Polynomial` (any degree; :meth:`Polynomial.quintic` for a rest-to-rest move) and
:class:`Sinusoid` (q_p = c + a sin(ω t + φ), per joint).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np
import symengine as se

from anadyn.errors import InputError
from anadyn.symbolic.polynomial import quadratic_rows

__all__ = ["Trajectory", "Polynomial", "Sinusoid", "Timofeev", "BoundTimofeev", "gains",
           "closed_loop_error", "velocity_terms", "VelocityTerms"]


# ----------------------------------------------------------------------------------------------
# programmed trajectories
# ----------------------------------------------------------------------------------------------
class Trajectory:
    """q_p(t) for N joints: ``eval(t)`` → (q_p, q̇_p, q̈_p); ``taylor(t0, K)`` → coefficients."""

    N: int

    def eval(self, t):
        """(q_p(t), q̇_p(t), q̈_p(t)), each (…, N) for t of any shape."""
        raise NotImplementedError

    def taylor(self, t0: float, K: int) -> np.ndarray:
        """(K + 1, N): the Taylor coefficients of q_p at t0 (row k: q_p^{(k)}(t0)/k!)."""
        raise NotImplementedError


class Polynomial(Trajectory):
    """q_p(t) = Σ_i a_i t^i; ``coeffs`` has shape (degree + 1, N), row i = a_i."""

    def __init__(self, coeffs):
        a = np.atleast_2d(np.asarray(coeffs, dtype=float))
        if a.ndim != 2 or not np.all(np.isfinite(a)):
            raise InputError("Polynomial: coeffs must be a finite (degree + 1, N) array")
        self.a = a
        self.N = a.shape[1]

    @classmethod
    def quintic(cls, q_start, q_end, duration: float) -> "Polynomial":
        """Rest-to-rest move in ``duration``:

            q_p = q_s + (q_e − q_s)(10τ³ − 15τ⁴ + 6τ⁵),   τ = t/T.
        """
        if not duration > 0:
            raise InputError("Polynomial.quintic: the duration must be positive")
        qs, qe = np.asarray(q_start, float), np.asarray(q_end, float)
        d = qe - qs
        T = float(duration)
        a = np.zeros((6, len(qs)))
        a[0] = qs
        a[3], a[4], a[5] = 10 * d / T ** 3, -15 * d / T ** 4, 6 * d / T ** 5
        return cls(a)

    def taylor(self, t0: float, K: int) -> np.ndarray:
        """(K + 1, N): row k = q_p^{(k)}(t0)/k! = Σ_{i≥k} C(i, k) t0^{i−k} a_i."""
        deg = self.a.shape[0] - 1
        out = np.zeros((K + 1, self.N))
        for k in range(min(K, deg) + 1):
            out[k] = sum(math.comb(i, k) * t0 ** (i - k) * self.a[i] for i in range(k, deg + 1))
        return out

    def eval(self, t):
        """(q_p, q̇_p, q̈_p) at t: Σ a_i t^i, Σ i a_i t^{i−1}, Σ i(i−1) a_i t^{i−2} (Horner)."""
        t = np.asarray(t, dtype=float)
        a = self.a
        i = np.arange(a.shape[0])[:, None]
        da = (i * a)[1:]
        dda = (i * (i - 1) * a)[2:]
        return tuple(_horner(c, t, self.N) for c in (a, da, dda))


def _horner(c, t, N):
    out = np.zeros(t.shape + (N,))
    for row in c[::-1]:
        out = out * t[..., None] + row
    return out


class Sinusoid(Trajectory):
    """q_p(t) = center + amplitude · sin(omega · t + phase), each a number or a per-joint vector."""

    def __init__(self, center, amplitude, omega, phase=0.0, N: int | None = None):
        arrs = [np.atleast_1d(np.asarray(x, dtype=float))
                for x in (center, amplitude, omega, phase)]
        n = N or max(len(a) for a in arrs)
        try:
            self.c, self.amp, self.w, self.ph = (np.broadcast_to(a, (n,)).copy() for a in arrs)
        except ValueError:
            raise InputError(f"Sinusoid: center, amplitude, omega and phase must have 1 or {n} "
                             "entries") from None
        self.N = n

    def taylor(self, t0: float, K: int) -> np.ndarray:
        """(K + 1, N): row k = A ω^k sin(ω t0 + φ + kπ/2)/k!, plus the centre in row 0."""
        k = np.arange(K + 1)[:, None]
        fact = np.array([math.factorial(i) for i in range(K + 1)], dtype=float)[:, None]
        out = self.amp * self.w ** k * np.sin(self.w * t0 + self.ph + k * np.pi / 2) / fact
        out[0] += self.c
        return out

    def eval(self, t):
        """(q_p, q̇_p, q̈_p) = (c + A sin(ωt + φ), A ω cos(ωt + φ), −A ω² sin(ωt + φ))."""
        t = np.asarray(t, dtype=float)[..., None]
        arg = self.w * t + self.ph
        s, c = np.sin(arg), np.cos(arg)
        return self.c + self.amp * s, self.amp * self.w * c, -self.amp * self.w ** 2 * s


# ----------------------------------------------------------------------------------------------
# gains and the analytic closed loop
# ----------------------------------------------------------------------------------------------
def _gain(x, N: int, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim == 0:
        return float(a) * np.eye(N)
    if a.shape == (N,):
        return np.diag(a)
    if a.shape == (N, N):
        return a.copy()
    raise InputError(f"gain {name}: expected a number, {N} numbers or an {N}x{N} matrix, "
                     f"got shape {a.shape}")


def gains(N: int, omega: float = 10.0, zeta: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """A = 2ζω E, B = ω² E."""
    if not (omega > 0 and zeta > 0):
        raise InputError(f"gains: omega and zeta must be positive, got {omega}, {zeta}")
    return 2 * zeta * omega * np.eye(N), omega ** 2 * np.eye(N)


def closed_loop_error(A, B, x0, dx0, t) -> tuple[np.ndarray, np.ndarray]:
    """The solution of ẍ + A ẋ + B x = 0, x(0) = x0, ẋ(0) = dx0, at times ``t``.

    Exact: z = (x, ẋ), ż = M z with M = [[0, E], [−B, −A]], z(t) = expm(M t) z(0).
    """
    from scipy.linalg import expm

    A, B = np.asarray(A, float), np.asarray(B, float)
    N = A.shape[0]
    M = np.block([[np.zeros((N, N)), np.eye(N)], [-B, -A]])
    z0 = np.concatenate([np.asarray(x0, float), np.asarray(dx0, float)])
    Z = np.array([expm(M * ti) @ z0 for ti in np.atleast_1d(t)])
    return Z[:, :N], Z[:, N:]


# ----------------------------------------------------------------------------------------------
# the law
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Timofeev:
    """Q = H[q̈_p − A ẋ − B x] + h + G (module docstring); bind it to a derivation to use it.

    ``trajectory``: the programmed motion (None: hold the initial state, q_p = q(0)).
    ``params``: the controller's parameter values over the plant's (stale parameters);
    ``perturb``: each parameter but ``g`` multiplied by 1 + perturb·u, u uniform on [−1, 1]
    (seeded by ``seed``); ``gyro=False`` drops the gyroscopic forces.
    """

    trajectory: Trajectory | None = None
    omega: float = 10.0
    zeta: float = 1.0
    A: object = None
    B: object = None
    gyro: bool = True
    params: Mapping[str, float] = field(default_factory=dict)
    perturb: float = 0.0
    seed: int = 0
    keep: tuple = ("g",)

    def gains(self, N: int) -> tuple[np.ndarray, np.ndarray]:
        """(A, B): the given gains, or A = 2ζω E, B = ω² E."""
        A0, B0 = (gains(N, self.omega, self.zeta) if (self.A is None or self.B is None)
                  else (None, None))
        A = _gain(self.A, N, "A") if self.A is not None else A0
        B = _gain(self.B, N, "B") if self.B is not None else B0
        return A, B

    def controller_values(self, dyn, plant_values: Mapping[str, float]) -> dict[str, float]:
        """The parameter values the controller believes: the plant's, then ``params``, perturbed."""
        known = {str(s) for s in dyn.params}
        for k in self.params:
            if k not in known:
                raise InputError(f"controller parameter '{k}': the model has no such parameter "
                                 f"(its parameters: {', '.join(sorted(known)) or 'none'})",
                                 source=dyn.model.source)
        vals = dict(dyn.model.parameter_values(plant_values))
        vals.update({k: float(v) for k, v in self.params.items()})
        if self.perturb:
            if not self.perturb > 0:
                raise InputError(f"perturb must be positive, got {self.perturb}")
            rng = np.random.default_rng(self.seed)
            for k in sorted(vals):
                u = rng.uniform(-1.0, 1.0)
                if k not in self.keep:
                    vals[k] *= 1.0 + self.perturb * u
        return vals

    def bind(self, robot, plant_values: Mapping[str, float] | None = None, q0=None,
             velocity: "VelocityTerms | None" = None) -> "BoundTimofeev":
        """Q = H(q)[q̈_p − A ẋ − B x] + h + G for ``robot`` (a Dynamics — never derived again —,
        a Model, a name or a path), with the controller's parameter values
        (:meth:`controller_values` over ``plant_values``); ``q0`` is held when there is no
        trajectory.  ``velocity``: the choice of :func:`velocity_terms` when the caller keeps
        one for ``robot`` (it is made afresh otherwise)."""
        from anadyn.numeric.forward import dynamics_of

        dyn = dynamics_of(robot)
        N = dyn.N
        traj = self.trajectory
        if traj is None:
            c = np.zeros(N) if q0 is None else np.asarray(q0, float)
            traj = Polynomial(c[None, :])
        if traj.N != N:
            raise InputError(f"the programmed trajectory has {traj.N} joints, the robot {N}")
        A, B = self.gains(N)
        return BoundTimofeev(self, dyn, traj, A, B, self.controller_values(dyn, plant_values or {}),
                             velocity)


def _ops(dyn, exprs) -> int:
    """Operations to evaluate ``exprs`` at a state: the expressions and the definitions above
    the parameter level they need (those are computed once per model)."""
    from anadyn.symbolic.defs import PARAM
    from anadyn.symbolic.ops import Ops, count_ops

    o = Ops()
    for d in dyn.defs.closure(exprs):
        if d.level > PARAM:
            o += count_ops(d.expr)
    for e in exprs:
        o += count_ops(e)
    return o.total


@dataclass(frozen=True)
class VelocityTerms:
    """The velocity part of the law, chosen once: ``exprs[j]`` is h_j (``gyro``) or h_j − g_j
    (without the gyroscopic forces), written as ``form`` says, with ``ops`` operations."""

    form: str
    exprs: tuple
    gyro: bool
    ops: int


def velocity_terms(dyn, gyro: bool = True) -> VelocityTerms:
    """The velocity part of the law, in the cheapest of its equal forms (by operation count).

    With the gyroscopic forces, h_j: h of form 2 (quasi-velocities) or Σ_{k≤l} c_jkl q̇_k q̇_l
    of form 3.  Without, h_j − g_j: h − g, or the power-carrying part
    Σ_{k≤l} π_jkl q̇_k q̇_l = (½ Ḣ q̇)_j of form 3 directly.  Form 3 is taken as derived
    (``dyn.form3_raw``) and, where that is small (≤ 1500 operations, so writing it out is quick),
    also written out (``dyn.form3``).  Nothing is stored on ``dyn``: the caller keeps the result
    (:class:`BoundTimofeev` does).
    """
    h2 = dyn.h_quasi                # h of form 2, through the quasi-velocities

    def cands(f3, tag):
        if gyro:
            return [("h (form 3" + tag + ")", quadratic_rows(f3.c, dyn.dq))]
        g = quadratic_rows(f3.gyro, dyn.dq)
        return [("h - g (forms 2, 3" + tag + ")", tuple(h - gj for h, gj in zip(h2, g))),
                ("(1/2) dH/dt dq (form 3" + tag + ")", quadratic_rows(f3.power, dyn.dq))]

    raw = cands(dyn.form3_raw, "")
    out = ([("h (form 2)", tuple(h2))] if gyro else []) + raw
    costs = [(_ops(dyn, e), i) for i, (_, e) in enumerate(out)]
    if min(costs[len(out) - len(raw):])[0] <= 1500:
        extra = cands(dyn.form3, ", written out")
        costs += [(_ops(dyn, e), len(out) + i) for i, (_, e) in enumerate(extra)]
        out += extra
    ops, best = min(costs)
    return VelocityTerms(out[best][0], tuple(out[best][1]), gyro, ops)


class BoundTimofeev:
    """Timofeev's law bound to a derivation and to the controller's parameter values:

        Q_j = Σ_k H_jk(q) v_k + h_j(q, q̇) [− g_j(q, q̇)] + G_j(q),   v = q̈_p − A ẋ − B x,

    H from the composite subsystems and G as the backends emit them, the velocity part as
    :func:`velocity_terms` chose (:attr:`velocity`).  ``Q(t, q, dq)`` (one state, or a batch
    with a batch of t) runs the straight-line program of this law
    (:func:`anadyn.symbolic.program.build`, :mod:`anadyn.numeric.closure`) with the controller's
    parameters bound.  ``tape_expressions`` and ``exogenous`` serve the Taylor integrator.
    """

    def __init__(self, law: Timofeev, dyn, trajectory: Trajectory, A, B, values,
                 velocity: VelocityTerms | None = None):
        from anadyn.dynamics.functions import Function
        from anadyn.symbolic.program import build
        from anadyn.numeric.closure import compile_program, parameter_vector

        self.law, self.dyn, self.trajectory = law, dyn, trajectory
        self.A, self.B = A, B
        self.values = values
        self.gyro = law.gyro
        N = self.N = dyn.N
        if velocity is None or velocity.gyro != self.gyro:
            velocity = velocity_terms(dyn, self.gyro)
        self.velocity = velocity
        self.v_syms = tuple(se.Symbol(f"_v{k}") for k in range(N))
        f = Function("law", ("q", "dq", "v"),
                     tuple(self._law_expr(j, self.v_syms) for j in range(N)), (N,),
                     "Timofeev's law: Q = H v + h [- g] + G, v = ddq_p - A dx - B x.")
        self.program = build(dyn, f, extra_inputs={"v": self.v_syms})
        p = parameter_vector(dyn, values)
        self._scalar = compile_program(self.program, p)
        self._batch = compile_program(self.program, p, batch=True)

    @property
    def h_form(self) -> str:
        """How the velocity part is written (see :func:`velocity_terms`)."""
        return self.velocity.form

    @property
    def source(self) -> str:
        """The Python source of the scalar law."""
        return self._scalar.source

    def _law_expr(self, j, v):
        """Q_j = Σ_k H_jk v_k + (h_j [− g_j]) + G_j (+ F_j(q̇_j), the friction, for a model
        with friction; H with the armature)."""
        dyn = self.dyn
        e = (se.Add(*[dyn.H_composite[j][k] * v[k] for k in range(self.N)])
             + self.velocity.exprs[j] + dyn.moments.G[j + 1])
        return e if dyn.F[j] == 0 else e + dyn.F[j]

    def v(self, t, q, dq):
        """v = q̈_p − A ẋ − B x."""
        qp, dqp, ddqp = self.trajectory.eval(t)
        x, dx = np.asarray(q) - qp, np.asarray(dq) - dqp
        return ddqp - dx @ self.A.T - x @ self.B.T

    def Q(self, t, q, dq) -> np.ndarray:
        """Q = H v + h [− g] + G at one state (1-D q) or a batch (q of shape (n, N), t (n,))."""
        q = np.asarray(q, dtype=float)
        if q.ndim == 1:
            return np.array(self.scalar(t, q, dq))
        return self._batch(q, np.asarray(dq, float), self.v(np.asarray(t, float), q, dq))

    __call__ = Q

    def scalar(self, t: float, q, dq) -> list:
        """Q = H v + h [− g] + G at one state, on sequences of floats (inside an ODE solver)."""
        v = self.v(t, q, dq)
        return self._scalar(q, dq, v.tolist())

    # -- for the Taylor integrator ---------------------------------------------------------------
    def tape_expressions(self, dyn):
        """Q_j = Σ_k H_jk v_k + h_j [− g_j] + G_j with v_k = q̈_p,k − Σ_m A_km (q̇_m − q̇_p,m)
        − Σ_m B_km (q_m − q_p,m) over symbols of the programmed motion (its exogenous inputs)."""
        N = self.N
        qp = [se.Symbol(f"_qp{k}") for k in range(N)]
        dqp = [se.Symbol(f"_dqp{k}") for k in range(N)]
        ddqp = [se.Symbol(f"_ddqp{k}") for k in range(N)]
        A, B = self.A, self.B
        v = [ddqp[k] - se.Add(*[float(A[k, m]) * (dyn.dq[m] - dqp[m]) for m in range(N) if A[k, m]])
             - se.Add(*[float(B[k, m]) * (dyn.q[m] - qp[m]) for m in range(N) if B[k, m]])
             for k in range(N)]
        exprs = [self._law_expr(j, v) for j in range(N)]
        exo = {s: str(s) for s in qp + dqp + ddqp}
        return exprs, exo, self.values

    def exogenous(self, t0: float, K: int) -> dict:
        """The Taylor coefficients at t0 of q_p, q̇_p, q̈_p (orders 0..K): the tape's inputs."""
        c = self.trajectory.taylor(t0, K + 2)
        k = np.arange(K + 1)[:, None]
        d1 = (k + 1) * c[1:K + 2]
        d2 = (k + 1) * (k + 2) * c[2:K + 3]
        out = {}
        for j in range(self.N):
            out[f"_qp{j}"] = c[:K + 1, j]
            out[f"_dqp{j}"] = d1[:, j]
            out[f"_ddqp{j}"] = d2[:, j]
        return out
