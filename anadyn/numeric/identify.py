"""Identification of the inertial (and drive) parameters from measured joint data.

The data: S samples of t, q, q̇, q̈, τ (:func:`read_csv`; q̇ and q̈ may be missing and are then
estimated from q: zero-phase Butterworth low-pass filtering, order 4, cut-off f_c = f_s/20 —
a tenth of the Nyquist frequency —, by ``scipy.signal.filtfilt``, then central differences;
the 60 samples = 3 f_s/f_c at each end, where the filter starts up, are then dropped).
Stacking τ = Y(q, q̇, q̈) θ over the samples gives the overdetermined linear system
``W θ = y`` (W: S·N × P, sample-major, rows joint 1..N of sample 1, then sample 2, …).  Only the
base parameters θ_b = K θ are determined (:func:`anadyn.numeric.regressor.base_parameters`:
τ = Y_base θ_b, Y_base the columns ``base.columns`` of Y, K the base parameters' coefficients);
the columns of Y are treated generically by their names, so drive columns (``Ia<j>``, ``Fv<j>``,
``Fc<j>``, ``Fcp<j>``, ``Fcm<j>``), when the regressor has them, are identified as well.

Methods (:func:`identify`):

* ``ols``: θ_b = argmin ‖W_b θ_b − y‖², σ̂² = ‖ρ‖²/(S·N − b), cov θ_b = σ̂² (W_bᵀ W_b)⁻¹
  (ρ the residual, b the number of base parameters), σ_i = √cov_ii;
* ``wls`` (Gautier's weighting): an OLS pass, then each joint j's residual standard deviation
  σ_j² = ‖ρ_j‖²/(S − b) (ρ_j joint j's residuals; S − b at least 1), rows of joint j divided
  by σ_j, and OLS again on the weighted system (cov from it as above);
* ``physical`` (the default): a full standard θ that a rigid body can have — per body the
  pseudo-inertia ``J = [[½ tr(I) E − I, h], [hᵀ, m]] ⪰ 0`` (I the tensor about the pole as the
  model stores it, h = (mx, my, mz) the first moment, m the mass: J = ∫ [r; 1][r; 1]ᵀ dm) and
  every drive coefficient ≥ 0 — by semidefinite programming (cvxpy, Clarabel) minimising
  ``‖W θ − y‖² + λ ‖Nᵀ(θ − θ_0)‖²``: N an orthonormal basis of the null space of K (the
  directions τ does not see), θ_0 the robot file's values, λ = 10⁻⁶ ‖W‖_F² / P.  The
  regularisation acts only on the unidentifiable directions, so it fixes them without biasing
  the base parameters; θ_b = K θ is reported with the OLS covariance's σ.

The identified robot (:func:`identified_model`) is the model with body j's mass, first moment
and tensor (and the drives' coefficients) replaced by the numbers of θ; for ``ols``/``wls`` θ is
the nearest θ to θ_0 with K θ = θ_b (θ_0 + K⁺(θ_b − K θ_0)), so its τ equals the fit's
prediction Y_base θ_b too (but it need not be physically consistent).
"""
from __future__ import annotations

import dataclasses
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import symengine as se

from anadyn.errors import InputError

METHODS = ("ols", "wls", "physical")
#: order of the Butterworth filter, and f_c / f_s, used to estimate q̇, q̈ from q; the samples
#: dropped at each end then (the filter's start-up: 3 f_s/f_c = 60 samples)
FILTER_ORDER, CUTOFF_RATIO, EDGE = 4, 0.05, 60
#: λ / (‖W‖_F² / P): the weight of the regularisation towards the robot file's values
REGULARISATION = 1e-6
#: a column-scaled stacked base regressor with σ_min/σ_max below this does not excite θ_b
RANK_TOL = 1e-10
_DRIVE = re.compile(r"^(Ia|Fv|Fc|Fcp|Fcm)(\d+)$")


# --------------------------------------------------------------------------------------------
# the data

@dataclass(frozen=True, eq=False)
class Data:
    """Measured samples: ``t`` (S,), ``q``, ``dq``, ``ddq``, ``tau`` (S, N); ``estimated`` the
    names of the groups estimated from q ("dq", "ddq"), ``cutoff`` the filter's f_c (Hz) when
    they were, ``fs`` the sampling rate (Hz)."""

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    tau: np.ndarray
    source: str = "<data>"
    estimated: tuple = ()
    cutoff: float | None = None
    fs: float = 0.0

    @property
    def S(self) -> int:
        """The number of samples."""
        return len(self.t)


def _lowpass(x: np.ndarray, fs: float) -> np.ndarray:
    from scipy.signal import butter, filtfilt

    b, a = butter(FILTER_ORDER, 2 * CUTOFF_RATIO)       # Wn = f_c / (f_s/2)
    return filtfilt(b, a, x, axis=0)


def estimate_derivatives(t: np.ndarray, q: np.ndarray, dq: np.ndarray | None = None):
    """(q̇, q̈, f_c): q low-pass filtered (zero phase, Butterworth order 4, f_c = f_s/20), then
    central differences (``np.gradient``, second order at the ends); a given q̇ is filtered and
    differentiated for q̈."""
    dt = (t[-1] - t[0]) / (len(t) - 1)
    fs = 1.0 / dt
    if dq is None:
        dq = np.gradient(_lowpass(q, fs), dt, axis=0, edge_order=2)
        ddq = np.gradient(dq, dt, axis=0, edge_order=2)
    else:
        ddq = np.gradient(_lowpass(dq, fs), dt, axis=0, edge_order=2)
    return dq, ddq, CUTOFF_RATIO * fs


def multisine(N: int, S: int, fs: float, seed: int = 0):
    """(t, q, q̇, q̈), S samples at fs Hz of an exciting motion for demonstrations and tests:
    q_j = Σ_{k=1..5} a_jk sin(ω_jk t + φ_jk), ω_jk = 2π·0.1·k·(1 + 0.1 j), a_jk ~ N(0, 0.8/k),
    φ_jk uniform (seeded), with its exact derivatives."""
    rng = np.random.default_rng(seed)
    t = np.arange(S) / fs
    q, dq, ddq = (np.zeros((S, N)) for _ in range(3))
    for j in range(N):
        for k in range(1, 6):
            w = 2 * np.pi * 0.1 * k * (1 + 0.1 * j)
            a, ph = rng.normal() * 0.8 / k, rng.uniform(0, 2 * np.pi)
            q[:, j] += a * np.sin(w * t + ph)
            dq[:, j] += a * w * np.cos(w * t + ph)
            ddq[:, j] -= a * w * w * np.sin(w * t + ph)
    return t, q, dq, ddq


def read_csv(path, N: int) -> Data:
    """DATA.csv with the header ``t,q1..qN,dq1..dqN,ddq1..ddqN,tau1..tauN`` (any order; dq and
    ddq may be absent: :func:`estimate_derivatives`).  InputError (one line naming the file) for
    a missing, unknown or repeated column, a value that is not a finite number, fewer than
    20 samples, or t not increasing at a constant step (relative spread above 10⁻³)."""
    path = Path(path)
    src = str(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise InputError(f"cannot read the data: {e.strerror or e}", source=src) from None
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise InputError("the file is empty (expected a header t,q1..,tau1..)", source=src)
    header = [h.strip() for h in lines[0].split(",")]
    groups = {g: [f"{g}{j}" for j in range(1, N + 1)] for g in ("q", "dq", "ddq", "tau")}
    known = {"t", *(n for g in groups.values() for n in g)}
    for h in header:
        if h not in known:
            raise InputError(f"unknown column '{h}' (expected t, q1..q{N}, dq1..dq{N}, "
                             f"ddq1..ddq{N}, tau1..tau{N} for {N} joints)", source=src)
    dup = sorted({h for h in header if header.count(h) > 1})
    if dup:
        raise InputError(f"column '{dup[0]}' appears twice", source=src)
    present = {g: [n in header for n in names] for g, names in groups.items()}
    for g in ("q", "tau"):
        if not all(present[g]):
            miss = groups[g][present[g].index(False)]
            raise InputError(f"missing column '{miss}'", source=src)
    if "t" not in header:
        raise InputError("missing column 't'", source=src)
    for g in ("dq", "ddq"):
        if any(present[g]) and not all(present[g]):
            miss = groups[g][present[g].index(False)]
            raise InputError(f"missing column '{miss}' (give all of {g}1..{g}{N} or none)",
                             source=src)
    rows = []
    for k, ln in enumerate(lines[1:], start=2):
        parts = ln.split(",")
        if len(parts) != len(header):
            raise InputError(f"row {k}: {len(parts)} values for {len(header)} columns",
                             source=src)
        try:
            rows.append([float(p) for p in parts])
        except ValueError:
            raise InputError(f"row {k}: a value is not a number", source=src) from None
    A = np.array(rows, dtype=float).reshape(len(rows), len(header))
    bad = np.argwhere(~np.isfinite(A))
    if bad.size:
        r, c = bad[0]
        raise InputError(f"row {r + 2}, column '{header[c]}': the value is not a finite number "
                         f"({A[r, c]})", source=src)
    S = A.shape[0]
    if S < 20:
        raise InputError(f"too few samples: {S} (at least 20)", source=src)

    def col(names):
        return A[:, [header.index(n) for n in names]]

    t = A[:, header.index("t")]
    dt = np.diff(t)
    if np.any(dt <= 0):
        k = int(np.argmax(dt <= 0))
        raise InputError(f"t is not increasing at row {k + 3} ({t[k + 1]} after {t[k]})",
                         source=src)
    step = (t[-1] - t[0]) / (S - 1)
    if np.max(np.abs(dt - step)) > 1e-3 * step:
        raise InputError(f"t is not uniformly sampled (steps from {dt.min():g} to "
                         f"{dt.max():g} s)", source=src)
    q, tau = col(groups["q"]), col(groups["tau"])
    dq = col(groups["dq"]) if all(present["dq"]) else None
    ddq = col(groups["ddq"]) if all(present["ddq"]) else None
    estimated, cutoff = (), None
    if ddq is None:
        estimated = ("dq", "ddq") if dq is None else ("ddq",)
        if S < 2 * EDGE + 20:
            raise InputError(f"too few samples to estimate {' and '.join(estimated)}: {S} "
                             f"(at least {2 * EDGE + 20}; {EDGE} are dropped at each end)",
                             source=src)
        dq, ddq, cutoff = estimate_derivatives(t, q, dq)
        keep = slice(EDGE, S - EDGE)
        t, q, dq, ddq, tau = t[keep], q[keep], dq[keep], ddq[keep], tau[keep]
    elif dq is None:
        raise InputError("ddq1.. given without dq1..: give dq too, or neither", source=src)
    return Data(t, q, dq, ddq, tau, src, estimated, cutoff, 1.0 / step)


def write_csv(path, t, q, dq, ddq, tau) -> None:
    """Write samples in :func:`read_csv`'s format (dq/ddq None: those columns left out)."""
    N = q.shape[1]
    cols, names = [t[:, None]], ["t"]
    for g, x in (("q", q), ("dq", dq), ("ddq", ddq), ("tau", tau)):
        if x is not None:
            cols.append(x)
            names += [f"{g}{j}" for j in range(1, N + 1)]
    np.savetxt(path, np.hstack(cols), delimiter=",", header=",".join(names), comments="",
               fmt="%.17g")


# --------------------------------------------------------------------------------------------
# the fit

@dataclass(frozen=True, eq=False)
class Identification:
    """The result of :func:`identify`: ``names`` of θ (the regressor's columns) and ``theta``
    (P numbers: the physical solution, or for ols/wls the nearest to θ_0 with K θ = θ_b),
    ``base`` (the :class:`~anadyn.numeric.regressor.Base`), ``K`` (b × P: θ_b = K θ),
    ``theta_base`` and its standard deviations ``sigma``, ``cond`` the condition number of the
    stacked base regressor W_b, ``rms`` per joint and ``relative`` (rms / rms of τ_j) of the
    fit's residual, ``weights`` (wls: 1/σ_j; else ones), ``values`` the model's parameter
    values, ``data`` the samples fitted."""

    method: str
    model: object
    names: tuple
    theta: np.ndarray
    theta0: np.ndarray
    base: object
    K: np.ndarray
    theta_base: np.ndarray
    sigma: np.ndarray
    cond: float
    rms: np.ndarray
    relative: np.ndarray
    weights: np.ndarray
    values: dict
    data: Data
    info: dict = field(default_factory=dict)

    @property
    def base_names(self) -> tuple:
        """The base parameters' names."""
        return tuple(b.name for b in self.base.parameters)

    def predict(self, data: Data) -> np.ndarray:
        """τ̂ = Y_base(q, q̇, q̈) θ_b at ``data``'s samples, (S, N)."""
        Yb = evaluate(self.base.regressor, self.base.columns, data, self.values)
        return Yb @ self.theta_base

    def validate(self, data: Data) -> dict:
        """The prediction error on ``data``: per joint RMS(τ − τ̂) and that over RMS(τ)."""
        return errors(data.tau, self.predict(data))


def errors(tau: np.ndarray, pred: np.ndarray) -> dict:
    """``{"rms": [...], "relative": [...]}``: per joint RMS(τ_j − τ̂_j) and / RMS(τ_j)."""
    r = np.sqrt(np.mean((tau - pred) ** 2, axis=0))
    s = np.sqrt(np.mean(tau ** 2, axis=0))
    return {"rms": r, "relative": r / np.where(s > 0, s, 1.0)}


def evaluate(reg, columns, data: Data, values: dict) -> np.ndarray:
    """Y[:, columns] at every sample of ``data``: (S, N, k), batched by the NumPy backend."""
    from anadyn.numeric.regressor import evaluate_columns

    return evaluate_columns(reg, list(columns), (data.q, data.dq, data.ddq), values)


def standard_theta(model, names, values: dict) -> np.ndarray:
    """θ_0: the model's own values of the regressor's columns ``names`` (10 per body, then the
    drive coefficients by name)."""
    from anadyn.dynamics.regressor import standard_values

    sub = {se.Symbol(k): v for k, v in values.items()}
    inertial = [float(se.sympify(x).xreplace(sub)) for x in standard_values(model)]
    out = []
    for i, n in enumerate(names):
        m = _DRIVE.match(n)
        if i < len(inertial) and m is None:
            out.append(inertial[i])
            continue
        j = model.bodies[int(m.group(2)) - 1].joint
        e = {"Ia": j.armature, "Fv": j.viscous, "Fc": j.coulomb[0], "Fcp": j.coulomb[0],
             "Fcm": j.coulomb[1]}[m.group(1)]
        out.append(float(se.sympify(e).xreplace(sub)))
    return np.array(out)


def coefficients(base, names, values: dict) -> np.ndarray:
    """K (b × P): θ_b = K θ, the base parameters' combinations at the parameter values."""
    sub = {se.Symbol(k): v for k, v in values.items()}
    syms = [se.Symbol(n) for n in names]
    K = np.zeros((len(base.parameters), len(names)))
    for i, b in enumerate(base.parameters):
        e = se.expand(se.sympify(b.combination))
        for k, s in enumerate(syms):
            c = se.diff(e, s)
            if c != 0:
                K[i, k] = float(c.xreplace(sub))
    return K


def _lstsq(W: np.ndarray, y: np.ndarray):
    """θ, residual, σ (standard deviations: σ̂² (WᵀW)⁻¹, σ̂² = ‖ρ‖²/(rows − cols))."""
    theta = np.linalg.lstsq(W, y, rcond=None)[0]
    rho = y - W @ theta
    dof = max(W.shape[0] - W.shape[1], 1)
    s2 = float(rho @ rho) / dof
    cov = s2 * np.linalg.pinv(W.T @ W)
    return theta, rho, np.sqrt(np.maximum(np.diag(cov), 0.0))


def pseudo_inertia(theta10) -> np.ndarray:
    """J = [[½ tr(I) E − I, h], [hᵀ, m]] of one body's ten standard parameters (m, mx, my, mz,
    XX, XY, XZ, YY, YZ, ZZ: I the tensor about the pole, h the first moment)."""
    m, mx, my, mz, XX, XY, XZ, YY, YZ, ZZ = (float(x) for x in theta10)
    I = np.array([[XX, XY, XZ], [XY, YY, YZ], [XZ, YZ, ZZ]])
    J = np.zeros((4, 4))
    J[:3, :3] = 0.5 * np.trace(I) * np.eye(3) - I
    J[:3, 3] = J[3, :3] = (mx, my, mz)
    J[3, 3] = m
    return J


def _physical(W, y, names, theta0, K, Nbodies):
    """The SDP of the module docstring; θ."""
    try:
        import cvxpy as cp
    except ImportError:
        raise InputError("--method physical needs cvxpy and clarabel: "
                         "pip install anadyn[identify]") from None
    P = len(names)
    # ‖Wθ − y‖² = ‖Rθ − Qᵀy‖² + const (QR): P rows instead of S·N
    Q, R = np.linalg.qr(W)
    z = Q.T @ y
    scale = max(float(np.linalg.norm(z)), 1e-300)
    U, s, Vt = np.linalg.svd(K)
    rank = int(np.sum(s > 1e-12 * s.max())) if s.size else 0
    Nul = Vt[rank:].T                                   # P × (P − b), orthonormal
    lam = REGULARISATION * float(np.sum(W * W)) / P
    # minimising the norm (a second-order cone) rather than its square keeps the solver's
    # relative accuracy on θ; columns scaled to unit norm for the solver
    d = np.linalg.norm(R, axis=0)
    d = np.where(d > 0, d, 1.0)
    u = cp.Variable(P)
    th = cp.multiply(1.0 / d, u)
    res = [R @ th / scale - z / scale]
    if Nul.shape[1]:
        res.append(np.sqrt(lam) / scale * (Nul.T @ (th - theta0)))
    obj = cp.norm(cp.hstack(res), 2)
    cons = []
    # the symmetric 4×4 J of body j as a linear map of its ten parameters
    for j in range(Nbodies):
        t = th[10 * j:10 * j + 10]
        m, mx, my, mz, XX, XY, XZ, YY, YZ, ZZ = (t[k] for k in range(10))
        J = cp.Variable((4, 4), symmetric=True)
        cons += [J >> 0,
                 J[0, 0] == 0.5 * (-XX + YY + ZZ), J[1, 1] == 0.5 * (XX - YY + ZZ),
                 J[2, 2] == 0.5 * (XX + YY - ZZ), J[0, 1] == -XY, J[0, 2] == -XZ,
                 J[1, 2] == -YZ, J[0, 3] == mx, J[1, 3] == my, J[2, 3] == mz, J[3, 3] == m]
    drive = [i for i, n in enumerate(names) if _DRIVE.match(n)]
    if drive:
        cons.append(th[drive] >= 0)
    prob = cp.Problem(cp.Minimize(obj), cons)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")      # "optimal_inaccurate" is reported in info
            prob.solve(solver=cp.CLARABEL, tol_gap_abs=1e-11, tol_gap_rel=1e-11,
                       tol_feas=1e-11, tol_ktratio=1e-9, max_iter=500)
    except cp.error.SolverError as e:
        raise InputError(f"the semidefinite program failed: {e}") from None
    if u.value is None or prob.status not in ("optimal", "optimal_inaccurate"):
        raise InputError(f"the semidefinite program ended '{prob.status}'")
    theta = np.array(u.value, dtype=float) / d
    # round-off: project each J onto the PSD cone (eigenvalues ≥ 0), drives onto ≥ 0
    for j in range(Nbodies):
        lam_, V = np.linalg.eigh(pseudo_inertia(theta[10 * j:10 * j + 10]))
        J = (V * np.maximum(lam_, 0.0)) @ V.T
        S3 = J[:3, :3]
        I = np.trace(S3) * np.eye(3) - S3                  # I = tr(Σ) E − Σ
        theta[10 * j:10 * j + 10] = (J[3, 3], *J[:3, 3], I[0, 0], I[0, 1], I[0, 2], I[1, 1],
                                     I[1, 2], I[2, 2])
    theta[drive] = np.maximum(theta[drive], 0.0)
    return theta, prob.status


def identify(model, data: Data, method: str = "physical", values=None, *, reg=None,
             base=None) -> Identification:
    """Identify θ_b (and for ``physical`` a consistent θ) of ``model`` from ``data`` by
    ``method`` (module docstring), at the model's parameter values (defaults, then ``values``).
    InputError when the motion does not excite the base parameters (the column-scaled stacked
    base regressor's σ_min/σ_max below 10⁻¹⁰)."""
    from anadyn.dynamics.regressor import regressor
    from anadyn.numeric.regressor import base_parameters

    if method not in METHODS:
        raise InputError(f"--method: unknown method '{method}' (one of {', '.join(METHODS)})")
    if data.q.shape[1] != model.N:
        raise InputError(f"the data have {data.q.shape[1]} joints, {model.name} has {model.N}",
                         source=data.source)
    vals = model.parameter_values(values)
    reg = reg if reg is not None else regressor(model)
    bp = base if base is not None else base_parameters(reg, vals)
    names = tuple(reg.names)
    P, b, S, N = len(names), bp.rank, data.S, model.N
    if S * N <= b:
        raise InputError(f"too few samples: {S} samples x {N} joints = {S * N} equations for "
                         f"{b} base parameters", source=data.source)
    K = coefficients(bp, names, vals)
    theta0 = standard_theta(model, names, vals)
    Yfull = evaluate(reg, range(P), data, vals)                       # (S, N, P)
    W = Yfull.reshape(S * N, P)
    Wb = W[:, list(bp.columns)]
    y = data.tau.reshape(S * N)
    cn = np.linalg.norm(Wb, axis=0)
    sv = np.linalg.svd(Wb / np.where(cn > 0, cn, 1.0), compute_uv=False)
    if sv[-1] <= RANK_TOL * sv[0]:
        weak = bp.parameters[int(np.argmin(cn))].name if cn.min() == 0 else None
        raise InputError(
            "the motion does not excite the base parameters: the stacked base regressor is "
            f"rank-deficient (column-scaled condition number {sv[0] / max(sv[-1], 1e-300):.3g}"
            + (f"; {weak} is not excited at all" if weak else "") + ")", source=data.source)
    cond = float(np.linalg.cond(Wb))
    info: dict = {}
    weights = np.ones(N)
    if method in ("ols", "physical"):
        theta_b, rho, sigma = _lstsq(Wb, y)
    else:
        theta_b, rho, _ = _lstsq(Wb, y)
        r = rho.reshape(S, N)
        sj = np.sqrt(np.sum(r ** 2, axis=0) / max(S - b, 1))
        weights = 1.0 / np.where(sj > 0, sj, max(sj.max(), 1e-300))
        w = np.tile(weights, S)
        theta_b, _, sigma = _lstsq(Wb * w[:, None], y * w)
        info["joint_sigma"] = sj.tolist()
    if method == "physical":
        theta, status = _physical(W, y, names, theta0, K, N)
        theta_b = K @ theta
        info["status"] = status
        info["regularisation"] = REGULARISATION
    else:
        theta = theta0 + np.linalg.pinv(K) @ (theta_b - K @ theta0)
    pred = (Wb @ theta_b).reshape(S, N)
    e = errors(data.tau, pred)
    return Identification(method, model, names, theta, theta0, bp, K, theta_b, sigma, cond,
                          e["rms"], e["relative"], weights, vals, data, info)


# --------------------------------------------------------------------------------------------
# the identified robot

def identified_model(ident: Identification):
    """The robot with the identified values: body j's mass, first moment and tensor about the
    pole from θ[10j : 10j+10], drive coefficients from their columns; the defaults kept for the
    parameters still used (geometry, gravity)."""
    model = ident.model
    th = ident.theta
    idx = {n: i for i, n in enumerate(ident.names)}
    bodies = []
    for j, b in enumerate(model.bodies):
        t = [se.Float(float(x)) if float(x) != 0 else se.Integer(0)
             for x in th[10 * j:10 * j + 10]]
        I = ((t[4], t[5], t[6]), (t[5], t[7], t[8]), (t[6], t[8], t[9]))
        jt = b.joint
        upd = {}
        for key, attr in (("Ia", "armature"), ("Fv", "viscous")):
            if f"{key}{j + 1}" in idx:
                upd[attr] = se.Float(float(th[idx[f"{key}{j + 1}"]]))
        if f"Fc{j + 1}" in idx:
            c = se.Float(float(th[idx[f"Fc{j + 1}"]]))
            upd["coulomb"] = (c, c)
        if f"Fcp{j + 1}" in idx:
            upd["coulomb"] = (se.Float(float(th[idx[f"Fcp{j + 1}"]])),
                              se.Float(float(th[idx[f"Fcm{j + 1}"]])))
        bodies.append(dataclasses.replace(b, joint=dataclasses.replace(jt, **upd), mass=t[0],
                                          first_moment=(t[1], t[2], t[3]), inertia=I))
    out = dataclasses.replace(model, bodies=tuple(bodies))
    used = {str(s) for s in out.parameters}
    return dataclasses.replace(out, defaults={k: v for k, v in model.defaults.items()
                                              if k in used})


def identified_yaml(ident: Identification) -> str:
    """The YAML formal description of :func:`identified_model`; InputError when a body's
    identified mass is not positive (the description needs m > 0)."""
    from anadyn.model.io.export import model_to_yaml

    m = identified_model(ident)
    for j, b in enumerate(m.bodies, start=1):
        if not float(b.mass) > 0:
            raise InputError(f"--out: the identified mass of body {j} is {float(b.mass):g}, "
                             "not positive: a description cannot hold it (try --method "
                             "physical)")
    return model_to_yaml(m, header=f"{ident.model.name} identified by anadyn ({ident.method}) "
                                   f"from {Path(ident.data.source).name}.")
