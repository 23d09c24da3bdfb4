"""The base parameters of a regressor: the minimal set of combinations of θ that τ depends on.

:func:`base_parameters` starts from the closed-form grouping of
:func:`anadyn.dynamics.regressor.grouped` (candidates φ_k with τ = Σ_k Y_k φ_k) and finds what
the rules leave (arbitrary axes, parameters that vanish from τ altogether) numerically: the
candidate columns, sampled at random states and scaled to unit norm, are taken in order and
kept when independent of those kept before (relative residual above 1e-7, Gram–Schmidt twice);
columns below 1e-12 of the largest are round-off and dropped; a dropped column that is a
combination Y_d = Σ_k β_dk Y_k of the kept ones (least squares) moves its parameter into theirs,
φ_k + β_dk φ_d.  β is made exact — a fraction with a denominator up to 10⁴ — when it is one
within 1e-11 and does not change when the model's parameter values change; otherwise it is a
float at the model's parameter values.  The number of base parameters is the rank of Y, and
τ = Y_base θ_base with Y_base the kept columns.

The drive columns (armature q̈_j e_j, friction q̇_j e_j and sign q̇_j e_j, after the 10N inertial
ones) go through the same test: friction columns are independent of everything else, but an
armature column can be one of the inertial columns the rules leave — for the first joint,
revolute about a frame axis, ZZ1R's column is q̈_1 e_1 too; on the PUMA 560 YY2R's is q̈_2 e_2
(the rod-like tensor the rules leave of body 2, about joint 2's axis, is not seen by joint 1's
rotation); for a prismatic first joint perpendicular to gravity, m1R's — and is then dropped,
I_a,j joining that base parameter (ZZ1R = ZZ1 + … + Ia1, YY2R = YY2 + … + Ia2).  With Coulomb
columns a quarter of the sampled q̇_j are exactly 0, so that the asymmetric pair (whose
difference is sign² q̇_j, 1 whenever the joint moves) is not taken for a constant column such
as gravity's.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import symengine as se

from anadyn.dynamics.functions import Function
from anadyn.dynamics.regressor import Regressor, grouped


@dataclass(frozen=True)
class BaseParameter:
    """One base parameter: its ``name`` (the standard parameter whose column of Y it multiplies,
    with ``R`` appended when others are grouped into it — Khalil's convention), that column's
    index in θ, the ``combination`` of standard parameters (symbols named as in
    :func:`standard_names`; coefficients in the model's geometry symbols) and whether its
    coefficients are ``exact`` (False: floats at the model's parameter values)."""

    name: str
    column: int
    combination: se.Basic
    exact: bool = True


@dataclass(frozen=True, eq=False)
class Base:
    """The base parameters of a :class:`Regressor`: τ = Y_base θ_base with Y_base the columns
    ``columns`` of Y and θ_base the ``parameters``' combinations; ``rank`` = len(parameters);
    ``at`` the values of the model's parameters they were found at."""

    regressor: Regressor
    parameters: tuple
    at: dict

    @property
    def rank(self) -> int:
        """The number of base parameters (= the rank of Y)."""
        return len(self.parameters)

    @property
    def columns(self) -> tuple:
        """The θ indices of the columns of Y that form Y_base."""
        return tuple(b.column for b in self.parameters)

    def function(self, name: str = "regressor") -> Function:
        """``regressor(q, dq, ddq)``: the base regressor Y_base, N × rank, row-major."""
        f = self.regressor.function(self.columns, name)
        return dataclasses.replace(
            f, doc=f"Base regressor Y_base (N x {self.rank}, row-major): tau = Y_base theta_base.")

    def values(self, theta, params=None) -> np.ndarray:
        """θ_base for numeric standard parameters ``theta`` (10N numbers, then the drive
        parameters: one per name of ``regressor.names``) and values of the
        model's own parameters ``params`` (default: ``at``)."""
        reg = self.regressor
        sub = {se.Symbol(k): v for k, v in (self.at if params is None else params).items()}
        sub.update({se.Symbol(n): float(x) for n, x in zip(reg.names, theta)})
        return np.array([float(se.sympify(b.combination).xreplace(sub)) for b in self.parameters])


def columns_function(reg: Regressor, columns, params=None):
    """``f(q, dq, ddq)`` → Y[:, columns], arrays (S, N) → (S, N, k): the NumPy backend's module,
    built once (``params``: values of the model's parameters, default its defaults)."""
    from anadyn.codegen.numpy_backend import load_module, render
    from anadyn.symbolic.program import build

    vals = reg.model.parameter_values(params)
    p = np.array([vals[str(s)] for s in reg.params], dtype=float)
    prog = build(reg, reg.function(columns))
    mod = load_module(render(reg, programs=[prog], title="regressor", p_default=p))
    return lambda q, dq, ddq: mod.Y(q, dq, ddq, p)


def evaluate_columns(reg: Regressor, columns, states, params=None) -> np.ndarray:
    """Y[:, columns] at ``states`` = (q, dq, ddq) arrays of shape (S, N): shape (S, N, k), by
    the NumPy backend (``params``: values of the model's parameters, default its defaults)."""
    return columns_function(reg, columns, params)(*states)


def _random_states(rng, N: int, S: int, rest: bool = False):
    """S random states; with ``rest`` a quarter of the q̇_j exactly 0 (sign² q̇_j = 1 away from
    rest would make the asymmetric Coulomb columns look like constant, gravity-like ones)."""
    q, dq, ddq = (rng.uniform(-np.pi, np.pi, (S, N)), rng.normal(size=(S, N)),
                  rng.normal(size=(S, N)))
    if rest:
        dq[rng.random((S, N)) < 0.25] = 0.0
    return q, dq, ddq


def _exact(x: float, tol: float = 1e-11):
    """x as a fraction with a denominator up to 10⁴ when it is one within ``tol`` (relative)."""
    f = Fraction(x).limit_denominator(10000)
    return f if abs(float(f) - x) <= tol * max(1.0, abs(x)) else None


def _independent(W: np.ndarray, tol: float) -> list:
    """The columns of W kept in order when independent of those kept before (relative
    residual above ``tol``, by Gram–Schmidt twice)."""
    basis: list = []
    keep = []
    for i in range(W.shape[1]):
        w = W[:, i]
        n = np.linalg.norm(w)
        if n == 0:
            continue
        r = w / n
        for _ in range(2):
            for b in basis:
                r = r - (b @ r) * b
        nr = np.linalg.norm(r)
        if nr > tol:
            basis.append(r / nr)
            keep.append(i)
    return keep


def base_parameters(reg: Regressor, values=None, *, states: int = 0, seed: int = 0,
                    tol: float = 1e-7) -> Base:
    """The base parameters of ``reg`` (module docstring: the grouping rules, then the numeric
    independence of the columns they leave at ``states`` random states, by default
    20 + 20·candidates/N and at least 40), at the model's parameter values (its defaults
    overridden by ``values``)."""
    model, N = reg.model, reg.N
    theta = reg.theta
    disp = {t: se.Symbol(n) for t, n in zip(theta, reg.names)}
    phi = grouped(reg)
    cand = [k for k in range(len(theta)) if phi[k] != 0]
    S = states or max(40, 20 + 20 * len(cand) // max(N, 1))
    rng = np.random.default_rng(seed)
    vals = model.parameter_values(values)
    rest = any(n.startswith("Fc") for n in reg.drives)
    W = evaluate_columns(reg, cand, _random_states(rng, N, S, rest), vals)
    W = W.reshape(S * N, len(cand))
    scale = np.linalg.norm(W, axis=0)
    big = scale.max() if scale.size else 0.0
    live = [i for i in range(len(cand)) if scale[i] > 1e-12 * max(big, 1.0)]
    Wn = W[:, live] / scale[live]
    keep = [live[i] for i in _independent(Wn, tol)]
    drop = [i for i in live if i not in keep]
    beta = np.zeros((len(keep), len(drop)))
    if drop:
        beta = np.linalg.lstsq(W[:, keep], W[:, drop], rcond=None)[0]
    # coefficients that are fractions and do not change with the geometry's values are exact
    stable = np.ones_like(beta, dtype=bool)
    if drop and model.parameters:
        other = {k: v * (1 + 0.2 * rng.uniform(-1, 1)) for k, v in vals.items()}
        W2 = evaluate_columns(reg, [cand[i] for i in keep + drop],
                              _random_states(rng, N, S, rest), other).reshape(S * N, -1)
        b2 = np.linalg.lstsq(W2[:, :len(keep)], W2[:, len(keep):], rcond=None)[0]
        stable = np.abs(b2 - beta) <= 1e-9 * np.maximum(1.0, np.abs(beta))
    out = []
    for a, i in enumerate(keep):
        k = cand[i]
        expr, exact = phi[k], True
        for d, idx in enumerate(drop):
            c = beta[a, d]
            if abs(c) <= 1e-10:
                continue
            f = _exact(c) if stable[a, d] else None
            exact = exact and f is not None
            coef = se.Rational(f.numerator, f.denominator) if f is not None else se.Float(c)
            expr = expr + coef * phi[cand[idx]]
        expr = se.expand(expr).xreplace(disp)
        name = reg.names[k] + ("" if expr == disp[theta[k]] else "R")
        out.append(BaseParameter(name, k, expr, exact))
    return Base(reg, tuple(out), vals)
