"""Simulation: free motion under gravity, or tracking a programmed motion under Timofeev's law.

Three lines in a notebook::

    from anadyn.numeric.simulate import simulate
    res = simulate("telegin-fig3", duration=2.0, integrator="taylor")
    res.plot("out/")                      # or res.t, res.q, res.dq, res.E, res.to_csv(...)

The equations integrated are H(q) q̈ + h(q, q̇) + G(q) + F(q̇) = Q (form 2, the armature in H and
the joints' friction F), as the first-order system y = (q, q̇), ẏ = (q̇, H⁻¹(Q − h − G − F)), by

* ``"taylor"`` — the power-series method of :mod:`anadyn.numeric.taylor` (``order``, ``step``),
  its tape compiled as C (:mod:`anadyn.numeric.taylor_c`: the whole step loop in one call) when
  a C compiler is there, else run in NumPy (``backend``);
* ``"dop853"``, ``"rk45"`` — SciPy's explicit Runge–Kutta pairs, on the forward dynamics of
  :mod:`anadyn.numeric.forward` (the backends' ``fd``: the unrolled LDLᵀ solve of
  H q̈ = Q − h − G, as scalar straight-line code).

``robot`` is a :class:`~anadyn.derivation.Dynamics` (used as it is, never derived again),
a Model, a built-in name or a path.

``Q`` is zero (free motion), a constant vector, or a :class:`~anadyn.numeric.control.Timofeev`
law.  The result carries the energy E = E_k + E_p with E_k = ½ q̇ᵀ H(q) q̇ and
E_p = −Σ_i m_oi g·r_Ci (closed form, :func:`potential_energy_expr`; ∂E_p/∂q = G), the drive
power Σ_i Q_i q̇_i, the power friction dissipates (and its integral, in the energy drift's
balance), and the cost (steps, evaluations, wall time); it shows itself as a short
summary (``repr`` and, in a notebook, an HTML table), never as its arrays.
"""
from __future__ import annotations

import html
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import numpy as np
import symengine as se

from anadyn.errors import InputError

__all__ = ["simulate", "Simulation", "INTEGRATORS", "energy"]

INTEGRATORS = ("taylor", "dop853", "rk45")


def _vec(x, N: int, name: str) -> np.ndarray:
    if x is None:
        return np.zeros(N)
    a = np.asarray(x, dtype=float).reshape(-1)
    if a.shape != (N,):
        raise InputError(f"{name}: expected {N} values (one per joint), got {a.size}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name}: the values must be finite numbers")
    return a


def potential_energy_expr(dyn):
    """E_p = −m_1 g·R_1 − g_1·**m**_1 (closed form, zero at the base origin; ∂E_p/∂q = G).

    m_1 is the mass of the whole chain, R_1 = O O_1 (base frame), **m**_1 the bold first moment
    of the chain about O_1 and g_1 gravity, both in frame 1 (eq. 1.23).
    """
    fr, mo = dyn.frames, dyn.moments
    dot = lambda a, b: se.Add(*[x * y for x, y in zip(a, b)])   # noqa: E731
    return -mo.m[1] * dot(fr.gravity[0], fr.R[1]) - dot(fr.gravity[1], mo.mb[1])


def energy(dyn, values: Mapping[str, float], q, dq) -> tuple[np.ndarray, np.ndarray]:
    """(E_k, E_p) at a batch of states: E_k = ½ q̇ᵀ H(q) q̇ (H from the composite subsystems),
    E_p = −Σ m_oi g·r_Ci (closed form, :func:`potential_energy_expr`)."""
    from anadyn.dynamics.functions import Function
    from anadyn.symbolic.program import build
    from anadyn.numeric.closure import compile_program, parameter_vector

    q = np.atleast_2d(np.asarray(q, float))
    dq = np.atleast_2d(np.asarray(dq, float))
    N = dyn.N
    f = Function("HEp", ("q",), tuple(x for row in dyn.H_composite for x in row)
                 + (potential_energy_expr(dyn),), (N * N + 1,), "H(q) and E_p(q).")
    out = compile_program(build(dyn, f), parameter_vector(dyn, values), batch=True)(q)
    H = out[:, :N * N].reshape(len(q), N, N)
    Ek = 0.5 * np.einsum("ni,nij,nj->n", dq, H, dq)
    return Ek, out[:, N * N].copy()


@dataclass(repr=False)
class Simulation:
    """A simulated motion: samples ``t`` (n,), ``q``, ``dq``, ``Q`` (n, N), energies (n,).

    ``repr(sim)`` and ``sim._repr_html_()`` (a notebook) show a summary: robot, integrator,
    order and tolerances, duration, steps, samples, energy drift and, under control, the final
    and the worst tracking error — never the arrays.
    """

    robot: str
    dyn: object
    values: dict
    integrator: str
    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    Q: np.ndarray
    Ek: np.ndarray
    Ep: np.ndarray
    steps: int
    evaluations: int          # RHS evaluations (SciPy) or tape passes, one per order (Taylor)
    wall: float               # seconds spent integrating
    order: int | None = None
    rtol: float | None = None
    atol: float | None = None
    control: object = None    # BoundTimofeev or None
    qp: np.ndarray | None = None
    dqp: np.ndarray | None = None
    info: dict = field(default_factory=dict)
    step: float | None = None  # the fixed step of the Taylor method (None: controlled)

    @property
    def N(self) -> int:
        """N, the number of joints (columns of q)."""
        return self.q.shape[1]

    @property
    def E(self) -> np.ndarray:
        """Total mechanical energy E_k + E_p."""
        return self.Ek + self.Ep

    @property
    def power(self) -> np.ndarray:
        """Drive power Σ_i Q_i q̇_i (zero for free motion)."""
        return np.einsum("ni,ni->n", self.Q, self.dq)

    @property
    def dissipation(self) -> np.ndarray:
        """The power the joints' friction dissipates, P_f = Σ_i F_i(q̇_i) q̇_i ≥ 0 (zeros without
        friction)."""
        model = self.dyn.model
        if not model.has_friction:
            return np.zeros(len(self.t))
        F = model.numeric(self.values).friction(self.dq)
        return np.einsum("ni,ni->n", F, self.dq)

    @property
    def dissipated(self) -> np.ndarray:
        """The energy friction has dissipated since t_0, ∫ P_f dt (trapezoid rule over the
        samples: as exact as the sampling is fine)."""
        P = self.dissipation
        dt = np.diff(self.t)
        return np.concatenate([[0.0], np.cumsum(0.5 * dt * (P[1:] + P[:-1]))])

    @property
    def x(self) -> np.ndarray | None:
        """Tracking error q − q_p (None without control)."""
        return None if self.qp is None else self.q - self.qp

    @property
    def dx(self) -> np.ndarray | None:
        """Velocity tracking error ẋ = q̇ − q̇_p (None without control)."""
        return None if self.dqp is None else self.dq - self.dqp

    def energy_drift(self) -> float:
        """max |E − E(0)| / max(|E_k|, |E_p − E_p(0)|, 1e-300): relative energy error (free
        motion)."""
        return self.energy_error()[1]

    def energy_error(self) -> tuple[float, float]:
        """(max |E' − E'(0)|, the same relative to max(|E_k|, |E_p − E_p(0)|, 1e-300)) for the
        quantity the motion conserves: E' = E_k + E_p − Q·(q − q(0)) + W_f under constant drive
        forces Q (E' = E for free motion, Q = 0), W_f the energy friction dissipated
        (:attr:`dissipated`, by the trapezoid rule over the samples).  Under control the drives
        do work: NaN, NaN."""
        if self.control is not None:
            return math.nan, math.nan
        E = self.E - np.einsum("ni,ni->n", self.Q, self.q - self.q[0]) + self.dissipated
        scale = max(np.abs(self.Ek).max(), np.abs(self.Ep - self.Ep[0]).max(), 1e-300)
        drift = float(np.abs(E - E[0]).max())
        return drift, drift / scale

    def tracking_error(self) -> tuple[float, float, float]:
        """(max_j |x_j(T)|, max over the samples of max_j |x_j|, the time of that worst error),
        x = q − q_p (NaN, NaN, NaN without control)."""
        if self.x is None:
            return math.nan, math.nan, math.nan
        ax = np.abs(self.x).max(axis=1)
        k = int(np.argmax(ax))
        return float(ax[-1]), float(ax[k]), float(self.t[k])

    # -- how it shows itself --------------------------------------------------------------------
    def _summary_rows(self) -> list[tuple[str, str]]:
        """(label, value) pairs of the summary, shared by ``repr`` and the HTML table."""
        tape = {"c": ", compiled C tape", "numpy": ", NumPy tape"}.get(self.info.get("backend"),
                                                                       "")
        rows = [("robot", self.robot),
                ("integrator", self.integrator + (f", order {self.order}" if self.order else "")
                 + tape),
                ("tolerances", f"fixed step {self.step:g} s" if self.step is not None
                 else f"rtol {self.rtol:.1e}, atol {self.atol:.1e}"),
                ("duration", f"{self.t[-1] - self.t[0]:g} s"),
                ("steps", f"{self.steps} ({self.evaluations} evaluations, {self.wall:.3g} s)"),
                ("samples", f"{len(self.t)}")]
        if self.control is None:
            drift, rel = self.energy_error()
            what = "energy drift" if not np.any(self.Q) else "energy drift (E − Q·Δq)"
            if self.dyn.model.has_friction:
                what += " + dissipated"
                rows.append(("dissipated", f"{self.dissipated[-1]:.6g} J by friction"))
            rows.append((what, f"max |E − E0| = {drift:.3e} (relative {rel:.2e})"))
        else:
            final, worst, tw = self.tracking_error()
            rows.append(("control", f"Timofeev, {self.control.h_form}"
                         + ("" if self.control.gyro else ", without g")))
            rows.append(("tracking error", f"final max|x| = {final:.3e}, worst {worst:.3e} "
                         f"at t = {tw:g} s"))
        return rows

    def __repr__(self) -> str:
        rows = self._summary_rows()
        w = max(len(k) for k, _ in rows)
        return "Simulation(\n" + "".join(f"  {k:<{w}}  {v}\n" for k, v in rows) + ")"

    def _repr_html_(self) -> str:
        cells = "".join(f"<tr><th style='text-align:left'>{html.escape(k)}</th>"
                        f"<td style='text-align:left'>{html.escape(v)}</td></tr>"
                        for k, v in self._summary_rows())
        return f"<table><caption>Simulation</caption>{cells}</table>"

    # -- output -------------------------------------------------------------------------------
    def to_csv(self, path) -> Path:
        """``t,q1..qN,dq1..dqN,E`` — one row per sample."""
        path = Path(path)
        N = self.N
        header = ",".join(["t"] + [f"q{i}" for i in range(1, N + 1)]
                          + [f"dq{i}" for i in range(1, N + 1)] + ["E"])
        data = np.column_stack([self.t, self.q, self.dq, self.E])
        np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.16g")
        return path

    def control_csv(self, path) -> Path:
        """``t,qp1..,x1..,Q1..,power`` (tracking; with a control law only)."""
        path = Path(path)
        N = self.N
        cols = (["t"] + [f"qp{i}" for i in range(1, N + 1)] + [f"x{i}" for i in range(1, N + 1)]
                + [f"Q{i}" for i in range(1, N + 1)] + ["power"])
        data = np.column_stack([self.t, self.qp, self.x, self.Q, self.power])
        np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="", fmt="%.16g")
        return path

    def plot(self, out_dir=None, dpi: int = 110) -> dict:
        """Figures (matplotlib, no pyplot state): joints, errors (with control), energy, power.

        With ``out_dir`` each is written there as ``<name>.png``; returns {name: Figure}.
        """
        from anadyn.numeric.plots import simulation_figures

        figs = simulation_figures(self)
        if out_dir is not None:
            out = Path(out_dir)
            out.mkdir(parents=True, exist_ok=True)
            for name, fig in figs.items():
                fig.savefig(out / f"{name}.png", dpi=dpi)
        return figs

    def save(self, out_dir, plots: bool = True) -> list[Path]:
        """trajectory.csv (+ control.csv with a law) and the PNG plots, in ``out_dir``."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        files = [self.to_csv(out / "trajectory.csv")]
        if self.control is not None:
            files.append(self.control_csv(out / "control.csv"))
        if plots:
            files += [out / f"{n}.png" for n in self.plot(out)]
        return files

    def summary(self) -> str:
        """One line: robot, integrator, duration, cost, energy drift or final tracking error."""
        s = (f"{self.robot}: {self.integrator}"
             + (f" order {self.order}" if self.order else "")
             + f", t = 0..{self.t[-1]:g} s, {self.steps} steps, {self.evaluations} evaluations, "
             f"{self.wall:.3g} s")
        if self.control is None:
            s += f"; energy drift {self.energy_drift():.2e}"
        else:
            final, worst, _ = self.tracking_error()
            s += f"; final |x| {final:.2e}, worst {worst:.2e}"
        return s


class _Progress:
    """A rich progress bar over simulated time (on stderr)."""

    def __init__(self, duration: float, label: str):
        from rich.console import Console
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

        self.p = Progress(TextColumn("{task.description}"), BarColumn(),
                          TextColumn("t = {task.completed:.3f} / {task.total:g} s"),
                          TimeElapsedColumn(), console=Console(stderr=True), transient=True)
        self.duration = duration
        self.label = label

    def __enter__(self):
        self.p.__enter__()
        self.task = self.p.add_task(self.label, total=self.duration)
        return self

    def __call__(self, t: float):
        self.p.update(self.task, completed=min(t, self.duration))

    def __exit__(self, *a):
        return self.p.__exit__(*a)


def _scipy_integrate(method, fun, t1, y0, t_eval, rtol, atol, max_step, progress):
    """ẏ = fun(t, y) from t = 0 to t1 by SciPy's DOP853 or RK45, step by step, the dense output
    sampled at ``t_eval``; returns (t, y, steps, evaluations, wall time)."""
    from scipy.integrate import DOP853, RK45

    cls = {"dop853": DOP853, "rk45": RK45}[method]
    solver = cls(fun, 0.0, y0, t1, rtol=rtol, atol=atol, max_step=max_step)
    ts, ys = [], []
    pos = 0
    if len(t_eval) and t_eval[0] == 0.0:
        ts.append(0.0)
        ys.append(np.array(y0))
        pos = 1
    steps = 0
    start = time.perf_counter()
    while solver.status == "running":
        msg = solver.step()
        if solver.status == "failed":
            raise InputError(f"{method}: integration failed at t = {solver.t:g}: {msg}")
        steps += 1
        stop = pos
        while stop < len(t_eval) and t_eval[stop] <= solver.t:
            stop += 1
        if stop > pos:
            sol = solver.dense_output()
            ys.extend(sol(t_eval[pos:stop]).T)
            ts.extend(t_eval[pos:stop])
            pos = stop
        if progress is not None:
            progress(solver.t)
        if not np.all(np.isfinite(solver.y)):
            raise InputError(f"{method}: the solution blew up at t = {solver.t:g}")
    wall = time.perf_counter() - start
    return np.array(ts), np.array(ys), steps, solver.nfev, wall


def simulate(robot, duration: float = 2.0, integrator: str = "taylor", *, order: int = 20,
             step: float | None = None, rtol: float = 1e-10, atol: float = 1e-10,
             q0=None, dq0=None, params: Mapping[str, float] | None = None, Q=None,
             control=None, x0=None, dx0=None, samples: int = 401, t_eval=None,
             max_step: float = math.inf, progress: bool = False, backend: str = "auto",
             cache=True) -> Simulation:
    """Simulate ``robot`` for ``duration`` seconds (see the module docstring).

    ``params``: the plant's parameter values over the model's defaults.  ``Q``: constant drive
    forces (free motion: None).  ``control``: a :class:`~anadyn.numeric.control.Timofeev` law
    (or ``"timofeev"``: hold q0 with ω = 10 rad/s, ζ = 1).  The initial state is (q0, dq0)
    without control; with control it is (q_p(0) + x0, q̇_p(0) + dx0), where a law without a
    trajectory holds q_p ≡ q0 — unless q0 / dq0 are given together with a trajectory, in which
    case they are the initial state.  Output at ``samples`` equally spaced times (or ``t_eval``).

    ``backend`` (Taylor only): ``"auto"`` — the tape compiled as C when a C compiler is there
    (:mod:`anadyn.numeric.taylor_c`), else the NumPy tape — or ``"c"``, ``"numpy"``; ``cache``:
    where the compiled C is kept (True: the store's default folder, a folder, or False).
    ``info`` of the result has ``backend`` (``c``/``numpy``; ``python`` for SciPy, whose
    right-hand side is the generated forward dynamics run as Python) and ``setup_s`` (seconds
    to build the tape and load or compile its C; not in ``wall``).
    """
    from anadyn.numeric.control import Timofeev
    from anadyn.numeric.forward import dynamics_of

    if integrator not in INTEGRATORS:
        raise InputError(f"integrator must be one of {', '.join(INTEGRATORS)}, not '{integrator}'")
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise InputError(f"duration must be a positive number of seconds, got {duration!r}")
    dyn = dynamics_of(robot)
    N = dyn.N
    model = dyn.model
    known = {str(s) for s in dyn.params}
    for k in (params or {}):
        if k not in known:
            raise InputError(f"parameter '{k}': the model has no such parameter "
                             f"(its parameters: {', '.join(sorted(known)) or 'none'})",
                             source=model.source)
    values = model.parameter_values(params)
    from anadyn.model.checks import check_physical

    check_physical(model, values)
    if t_eval is None:
        if not (isinstance(samples, (int, np.integer)) and samples >= 2):
            raise InputError(f"samples must be an integer ≥ 2, got {samples!r}")
        t_eval = np.linspace(0.0, float(duration), int(samples))
    t_eval = np.asarray(t_eval, dtype=float)
    if t_eval.ndim != 1 or np.any(np.diff(t_eval) < 0) or t_eval[0] < 0 or t_eval[-1] > duration:
        raise InputError("t_eval must be increasing times within [0, duration]")

    law = None
    if control is not None:
        if isinstance(control, str):
            if control != "timofeev":
                raise InputError(f"control must be 'timofeev' or a Timofeev law, not '{control}'")
            control = Timofeev()
        if not isinstance(control, Timofeev):
            raise InputError("control must be a anadyn.numeric.control.Timofeev law")
        if Q is not None:
            raise InputError("give either a control law or constant drive forces Q, not both")
        hold = control.trajectory is None
        law = control.bind(dyn, values, q0=_vec(q0, N, "q0") if hold else None)
        qp0, dqp0, _ = law.trajectory.eval(0.0)
        if not hold and q0 is not None:
            if x0 is not None:
                raise InputError("give either q0 or x0 with a programmed trajectory, not both")
            qs = _vec(q0, N, "q0")
        else:
            qs = qp0 + _vec(x0, N, "x0")
        if not hold and dq0 is not None:
            if dx0 is not None:
                raise InputError("give either dq0 or dx0 with a programmed trajectory, not both")
            dqs = _vec(dq0, N, "dq0")
        else:
            dqs = dqp0 + _vec(dx0, N, "dx0")
    else:
        if x0 is not None or dx0 is not None:
            raise InputError("x0 and dx0 (initial tracking errors) need a control law")
        qs, dqs = _vec(q0, N, "q0"), _vec(dq0, N, "dq0")
    Qc = None if Q is None else _vec(Q, N, "Q")

    bar = _Progress(float(duration), f"{model.name} ({integrator})") if progress else None
    with (bar if bar is not None else _Null()) as cb:
        cb = cb if bar is not None else None
        if integrator == "taylor":
            from anadyn.numeric.taylor import TaylorIntegrator, TaylorSystem

            start = time.perf_counter()
            system = TaylorSystem(dyn, values, law if law is not None else Qc)
            ti = TaylorIntegrator(system, order=order, rtol=rtol, atol=atol, step=step,
                                  max_step=max_step, backend=backend, cache=cache)
            setup = time.perf_counter() - start
            r = ti.integrate(0.0, float(duration), qs, dqs, t_eval=t_eval, progress=cb)
            t, q, dq, steps, evals, wall = r.t, r.q, r.dq, r.steps, r.passes, r.wall
            info = {"tape": system.describe(), "step_sizes": np.array(r.step_sizes),
                    "backend": ti.backend, "setup_s": setup}
        else:
            if step is not None:
                raise InputError(f"--step is for the Taylor integrator; {integrator} controls "
                                 "its own step (use rtol/atol)")
            if backend not in ("auto", "python"):
                raise InputError(f"backend {backend}: for the Taylor integrator only "
                                 f"({integrator} runs the forward dynamics as Python)")
            start = time.perf_counter()
            fun = _rhs(dyn, values, law, Qc)
            setup = time.perf_counter() - start
            t, Y, steps, evals, wall = _scipy_integrate(integrator, fun, float(duration),
                                                        np.concatenate([qs, dqs]), t_eval,
                                                        rtol, atol, max_step, cb)
            q, dq = Y[:, :N], Y[:, N:]
            info = {"backend": "python", "setup_s": setup}
    if law is not None:
        Qs = law.Q(t, q, dq)
        qp, dqp, _ = law.trajectory.eval(t)
    else:
        Qs = np.zeros_like(q) if Qc is None else np.broadcast_to(Qc, q.shape).copy()
        qp = dqp = None
    Ek, Ep = energy(dyn, values, q, dq)
    return Simulation(model.name, dyn, values, integrator, t, q, dq, Qs, Ek, Ep, steps, evals,
                      wall, order if integrator == "taylor" else None, rtol, atol, law, qp, dqp,
                      info, step if integrator == "taylor" else None)


class _Null:
    def __enter__(self):
        return None

    def __exit__(self, *a):
        return False


def _rhs(dyn, values, law, Qc):
    """ẏ = (q̇, q̈) with q̈ = H⁻¹(Q − h − G) (:class:`~anadyn.numeric.forward.ForwardDynamics`,
    scalar code on lists of floats) and Q constant (``Qc``, zero when None) or Q = the law's
    H v + h + G at (t, q, q̇)."""
    from anadyn.numeric.closure import NotPositiveDefinite
    from anadyn.numeric.forward import ForwardDynamics

    N = dyn.N
    fd = ForwardDynamics(dyn, values).scalar
    Z = [0.0] * N if Qc is None else [float(x) for x in Qc]
    ctrl = law.scalar if law is not None else None

    def fun(t, y):
        s = y.tolist()
        q, dq = s[:N], s[N:]
        try:
            return dq + fd(q, dq, Z if ctrl is None else ctrl(t, q, dq))
        except NotPositiveDefinite as e:
            raise InputError(f"at t = {t:g}: {e}") from None
    return fun
