"""The Taylor-series method: series arithmetic on the tape, accuracy, energy, step control."""
import math

import numpy as np
import pytest
import symengine as se
import mpmath
import sympy as sp
from scipy.integrate import solve_ivp

from anadyn import derive, load
from anadyn.errors import InputError
from anadyn.numeric.forward import ForwardDynamics
from anadyn.numeric.simulate import simulate
from anadyn.numeric.taylor import Compiler, TapeBuilder, TaylorIntegrator, TaylorSystem
from tests.conftest import derived

PENDULUM = """\
name: double-pendulum
title: A planar double pendulum
gravity: {axis: -y, value: g}
defaults: {g: 9.81, m1: 1.0, l1: 0.5, m2: 0.6, l2: 0.35, L: 1.0}
bodies:
  - joint: {type: revolute, axis: z}
    mass: m1
    com: {direction: -y, distance: l1}
    inertia: {xx: 0.08, yy: 0.01, zz: 0.08, at: com}
  - joint: {type: revolute, axis: z}
    offset: [0, -L, 0]
    mass: m2
    com: {direction: -y, distance: l2}
    inertia: {xx: 0.03, yy: 0.004, zz: 0.03, at: com}
"""


@pytest.fixture(scope="module")
def pendulum(tmp_path_factory):
    p = tmp_path_factory.mktemp("robots") / "double-pendulum.yaml"
    p.write_text(PENDULUM)
    return derive(load(str(p)))


@pytest.fixture(scope="module")
def fig3():
    return derived("telegin-fig3")


def test_series_arithmetic_against_mpmath():
    """Coefficients of sums, products, sin/cos, powers, division, sqrt of given series.

    The reference is mpmath's Taylor expansion of the same function of t at 40 digits (an
    independent oracle for the test only; the integrator itself never differentiates numerically).
    """
    x, y, a = se.symbols("x y a")
    exprs = [se.sin(x * y + a) * x ** 3 / (1 + y ** 2),
             se.sqrt(2 + x) * se.cos(y) ** 2 - x ** (-2),
             a * x + 3,
             x * y * x * y * se.sin(x) - se.cos(se.sin(y)),
             (x + y) ** se.Rational(3, 2)]
    b = TapeBuilder()
    X, Y = b.input("x"), b.input("y")
    comp = Compiler(b, None, {x: X, y: Y}, {"a": 0.7})
    outs = [b.node(comp(e)) for e in exprs]
    tape = b.build()
    K = 10
    xs, ys = [0.3, 2.0, -1.0], [0.5, 1.0, 0.0, 0.25]
    T = tape.series({X: xs, Y: ys}, outs, K)
    mpmath.mp.dps = 40
    xt = lambda t: mpmath.mpf("0.3") + 2 * t - t ** 2          # noqa: E731
    yt = lambda t: mpmath.mpf("0.5") + t + t ** 3 / 4          # noqa: E731
    tx, ty, ta = sp.symbols("x y a")
    for e, row in zip(exprs, T):
        f = sp.lambdify((tx, ty, ta), sp.sympify(str(e)), "mpmath")
        ref = np.array([float(c) for c in
                        mpmath.taylor(lambda t: f(xt(t), yt(t), mpmath.mpf("0.7")), 0, K)])
        assert np.allclose(row, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())


def test_linear_solve_equals_recurrences(fig3):
    """Orders ≥ 1 by the factored Jacobian give the same numbers as the wave-by-wave recurrences."""
    s = TaylorSystem(fig3)
    ti = TaylorIntegrator(s, order=14, backend="numpy")
    q, dq = np.array([0.3, -0.2, 0.5, 0.1]), np.array([1.0, -0.5, 0.8, 0.3])
    Y = ti.coefficients(0.0, q, dq)
    T1 = ti.T.copy()
    T2 = s.tape.new_table(14)
    T2[:, :] = T1
    T2[[i for i in range(s.tape.n)
        if s.tape.nodes[i][0] != "in" and s.tape.nodes[i][0] != "const"], 1:] = 0
    for k in range(1, 14):
        s.tape.run_waves(T2, k)
    assert np.allclose(T1[:, :14], T2[:, :14], rtol=1e-12, atol=1e-12 * np.abs(T1).max())
    # the first coefficients are the state and the forward dynamics
    fd = ForwardDynamics(fig3)
    assert np.allclose(Y[1, :4], dq) and np.allclose(Y[1, 4:], fd(q, dq), rtol=1e-12)


def _dop853_reference(dyn, q0, dq0, T, t_eval):
    fd = ForwardDynamics(dyn).scalar
    N = dyn.N
    Z = [0.0] * N

    def f(t, y):
        s = y.tolist()
        return s[N:] + fd(s[:N], s[N:], Z)

    sol = solve_ivp(f, (0, T), np.r_[q0, dq0], method="DOP853", rtol=1e-13, atol=1e-13,
                    t_eval=t_eval)
    return sol.y.T


def test_taylor_reaches_1e10_on_a_pendulum(pendulum):
    """Orders 10, 16, 24 against DOP853 at rtol 1e-13: relative error below 1e-10 everywhere."""
    q0, dq0 = np.array([0.8, -0.4]), np.array([0.0, 1.5])
    T = 3.0
    t_eval = np.linspace(0, T, 31)
    ref = _dop853_reference(pendulum, q0, dq0, T, t_eval)
    steps = []
    for order in (10, 16, 24):
        ti = TaylorIntegrator(TaylorSystem(pendulum), order=order, rtol=1e-14, atol=1e-14)
        r = ti.integrate(0.0, T, q0, dq0, t_eval=t_eval)
        Y = np.column_stack([r.q, r.dq])
        assert np.allclose(r.t, t_eval)
        err = np.abs(Y - ref).max() / np.abs(ref).max()
        assert err < 1e-10, (order, err)
        steps.append(r.steps)
    assert steps[0] > 2 * steps[1] and steps[1] > 1.5 * steps[2]   # higher orders: longer steps


def test_fixed_step_converges_with_the_order(pendulum):
    q0, dq0 = np.array([0.5, 0.2]), np.array([0.3, -0.2])
    ref = _dop853_reference(pendulum, q0, dq0, 1.0, [1.0])[-1]
    errs = []
    for K in (4, 8, 12):
        ti = TaylorIntegrator(TaylorSystem(pendulum), order=K, step=0.05)
        r = ti.integrate(0.0, 1.0, q0, dq0)
        assert r.steps == 20
        errs.append(np.abs(np.r_[r.q[-1], r.dq[-1]] - ref).max())
    # a fixed step h: the error falls like h^K, by orders of magnitude from K = 4 to 8 to 12
    assert errs[0] > 1e4 * errs[1] and errs[1] > 1e3 * errs[2] and errs[2] < 1e-11


@pytest.mark.parametrize("integrator,tol", [("taylor", 1e-12), ("dop853", 1e-10), ("rk45", 1e-9)])
def test_free_motion_conserves_energy(fig3, integrator, tol):
    res = simulate(fig3, duration=2.0, integrator=integrator, q0=[0.3, 0.5, 0.2, 0.1],
                   dq0=[1.0, 1.0, -1.0, 0.5], rtol=tol, atol=tol, samples=101)
    drift = res.energy_drift()
    assert drift < 200 * tol, drift
    assert res.steps > 0 and res.evaluations > 0


def test_step_size_control_from_last_coefficients(fig3):
    ti = TaylorIntegrator(TaylorSystem(fig3), order=20, rtol=1e-12, atol=1e-12)
    Y = ti.coefficients(0.0, np.array([0.3, 0.5, 0.2, 0.1]), np.array([1.0, 1.0, -1.0, 0.5]))
    h = ti.step_size(Y)
    eps = 1e-12 + 1e-12 * np.abs(Y[0]).max()
    rho = min((eps / np.abs(Y[19]).max()) ** (1 / 19), (eps / np.abs(Y[20]).max()) ** (1 / 20))
    assert h == pytest.approx(math.exp(-0.7 / 19) * rho)
    looser = TaylorIntegrator(TaylorSystem(fig3), order=20, rtol=1e-6, atol=1e-6)
    assert looser.step_size(Y) > h


def test_at_rest_in_equilibrium_one_step(pendulum):
    # hanging still: all higher coefficients vanish, so the step is the whole interval
    assert np.allclose(ForwardDynamics(pendulum)(np.zeros(2), np.zeros(2)), 0)
    r = TaylorIntegrator(TaylorSystem(pendulum), order=10).integrate(0.0, 5.0, np.zeros(2),
                                                                       np.zeros(2))
    assert r.steps == 1 and np.allclose(r.q[-1], 0) and np.allclose(r.dq[-1], 0)


def test_bad_parameters(fig3):
    s = TaylorSystem(fig3)
    with pytest.raises(InputError):
        TaylorIntegrator(s, order=1)
    with pytest.raises(InputError):
        TaylorIntegrator(s, step=-0.1)
    with pytest.raises(InputError):
        TaylorIntegrator(s, rtol=0, atol=0)
    b = TapeBuilder()
    with pytest.raises(InputError):
        Compiler(b, None, {}, {})(se.exp(se.Symbol("x")))
