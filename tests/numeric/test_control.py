"""Timofeev's law: the exact closed loop is ẍ + A ẋ + B x = 0; options drop g, perturb params."""

import numpy as np
import pytest

from anadyn.errors import InputError
from anadyn.numeric.control import (Polynomial, Sinusoid, Timofeev, closed_loop_error, gains)
from anadyn.numeric.evaluate import Evaluator
from anadyn.numeric.simulate import simulate
from tests.conftest import derived


@pytest.fixture(scope="module")
def fig3():
    return derived("telegin-fig3")


@pytest.fixture(scope="module")
def fig1():
    return derived("telegin-fig1")


@pytest.mark.parametrize("traj", [
    Polynomial([[0.1, -0.2], [1.0, 0.5], [0.3, -2.0], [-0.7, 0.25], [0.05, 0.1]]),
    Polynomial.quintic([0.0, 1.0], [1.0, -0.5], 2.0),
    Sinusoid([0.1, 0.2], [0.5, 0.3], [3.0, 1.5], [0.0, 0.4]),
])
def test_trajectory_taylor_coefficients(traj):
    t0, h = 0.37, 0.11
    C = traj.taylor(t0, 24)
    q, dq, ddq = traj.eval(t0)
    assert np.allclose(C[0], q) and np.allclose(C[1], dq) and np.allclose(2 * C[2], ddq)
    qh, dqh, _ = traj.eval(t0 + h)
    k = np.arange(25)[:, None]
    assert np.allclose((C * h ** k).sum(0), qh, rtol=1e-13, atol=1e-13)
    assert np.allclose((k[1:] * C[1:] * h ** (k[1:] - 1)).sum(0), dqh, rtol=1e-12, atol=1e-12)


def test_quintic_is_rest_to_rest():
    p = Polynomial.quintic([0.0, 1.0], [1.0, -0.5], 2.0)
    for t, q in ((0.0, [0.0, 1.0]), (2.0, [1.0, -0.5])):
        qq, dq, ddq = p.eval(t)
        assert np.allclose(qq, q) and np.allclose(dq, 0) and np.allclose(ddq, 0, atol=1e-12)


def test_law_is_H_v_plus_h_plus_G(fig3):
    traj = Sinusoid([0, 0.3, 0, 0.2], [0.5, 0.3, 0.4, 0.1], [3, 2, 4, 5])
    vals = {"mo4": 5.0}
    law = Timofeev(traj, omega=7.0, zeta=0.8).bind(fig3, vals)
    nog = Timofeev(traj, omega=7.0, zeta=0.8, gyro=False).bind(fig3, vals)
    ev = Evaluator(fig3, vals)
    rng = np.random.default_rng(3)
    t = rng.uniform(0, 2, 8)
    q, dq = rng.normal(size=(8, 4)), rng.normal(size=(8, 4))
    qp, dqp, ddqp = traj.eval(t)
    A, B = gains(4, 7.0, 0.8)
    v = ddqp - (dq - dqp) @ A.T - (q - qp) @ B.T
    expect = np.einsum("nij,nj->ni", ev.H(q), v) + ev.h(q, dq) + ev.G(q)
    assert np.allclose(law.Q(t, q, dq), expect, rtol=1e-12, atol=1e-11)
    assert np.allclose(law.Q(t[0], q[0], dq[0]), expect[0], rtol=1e-12, atol=1e-11)
    # without the gyroscopic forces: exactly g less
    assert np.allclose(law.Q(t, q, dq) - nog.Q(t, q, dq), ev.gyro(q, dq), rtol=1e-11, atol=1e-11)
    assert np.abs(ev.gyro(q, dq)).max() > 1e-3


@pytest.mark.parametrize("integrator", ["taylor", "dop853"])
@pytest.mark.parametrize("robot", ["telegin-fig1", "telegin-fig3"])
def test_exact_closed_loop_follows_the_linear_error_equation(robot, integrator, fig1, fig3):
    dyn = fig1 if robot == "telegin-fig1" else fig3
    N = dyn.N
    rng = np.random.default_rng(11)
    # coupled gains: A, B symmetric positive definite, so ẍ + A ẋ + B x = 0 is stable
    M = rng.normal(size=(N, N))
    A = 6.0 * np.eye(N) + 0.5 * (M + M.T) / N
    B = 40.0 * np.eye(N) + 2.0 * (M @ M.T) / N
    amp = [0.1 if b.joint.type.name == "prismatic" else 0.6 for b in dyn.model.bodies]
    traj = Sinusoid(np.full(N, 0.2), amp, np.linspace(2.0, 4.0, N))
    x0 = rng.uniform(-0.05, 0.05, N)
    dx0 = rng.uniform(-0.2, 0.2, N)
    res = simulate(dyn, duration=1.5, integrator=integrator, control=Timofeev(traj, A=A, B=B),
                   x0=x0, dx0=dx0, rtol=1e-12, atol=1e-12, samples=61)
    x_exact, dx_exact = closed_loop_error(A, B, x0, dx0, res.t)
    assert np.abs(res.x - x_exact).max() < 1e-9 * np.abs(x0).max() + 1e-11
    assert np.abs(res.dx - dx_exact).max() < 1e-8
    # the power the drives deliver is the rate of change of the energy (sampled)
    dE = np.gradient(res.E, res.t)
    assert np.abs(dE - res.power)[2:-2].max() < 2e-2 * np.abs(res.power).max()


def test_dropping_gyro_or_perturbing_breaks_the_linear_error(fig3):
    traj = Sinusoid([0, 0.3, 0, 0.2], [0.5, 0.3, 0.4, 0.1], [3, 2, 4, 5])
    x0 = [0.05, -0.05, 0.05, 0.01]
    runs = {}
    for key, law in {"exact": Timofeev(traj, omega=8.0),
                     "nogyro": Timofeev(traj, omega=8.0, gyro=False),
                     "stale": Timofeev(traj, omega=8.0, params={"mo4": 6.0}),
                     "perturbed": Timofeev(traj, omega=8.0, perturb=0.2, seed=1)}.items():
        for integ in ("taylor", "dop853"):
            runs[key, integ] = simulate(fig3, duration=2.0, integrator=integ, control=law, x0=x0,
                                        rtol=1e-11, atol=1e-11, samples=41)
    A, B = gains(4, 8.0)
    xa, _ = closed_loop_error(A, B, x0, np.zeros(4), runs["exact", "taylor"].t)
    assert np.abs(runs["exact", "taylor"].x - xa).max() < 1e-10
    for key in ("nogyro", "stale", "perturbed"):
        assert np.abs(runs[key, "taylor"].x - xa).max() > 1e-4, key
        # the two integrators agree on the perturbed closed loop too
        assert np.abs(runs[key, "taylor"].x - runs[key, "dop853"].x).max() < 1e-8, key


def test_controller_values(fig3):
    law = Timofeev(perturb=0.1, seed=4, params={"mo4": 6.0})
    plant = fig3.model.parameter_values({"mo4": 4.5})
    v = law.controller_values(fig3, {"mo4": 4.5})
    assert v["g"] == plant["g"]
    assert abs(v["mo4"] / 6.0 - 1) <= 0.1 + 1e-12
    assert any(abs(v[k] / plant[k] - 1) > 1e-3 for k in plant if k not in ("g", "mo4"))
    again = Timofeev(perturb=0.1, seed=4, params={"mo4": 6.0})     # the same seed, a new law
    assert v == again.controller_values(fig3, {"mo4": 4.5})
    with pytest.raises(InputError):
        Timofeev(params={"nosuch": 1.0}).controller_values(fig3, {})


def test_hold_and_initial_state(fig3):
    res = simulate(fig3, duration=0.5, integrator="dop853", control="timofeev",
                   q0=[0.1, 0.2, 0.3, 0.1], x0=[0.02, 0, 0, 0], samples=11)
    assert np.allclose(res.qp, [0.1, 0.2, 0.3, 0.1])
    assert np.allclose(res.q[0], [0.12, 0.2, 0.3, 0.1])
    A, B = gains(4, 10.0, 1.0)
    xa, _ = closed_loop_error(A, B, [0.02, 0, 0, 0], np.zeros(4), res.t)
    assert np.abs(res.x - xa).max() < 1e-8


def test_bad_gains_and_options(fig3):
    with pytest.raises(InputError):
        gains(4, omega=-1.0)
    with pytest.raises(InputError):
        Timofeev(A=[1, 2], B=1.0).bind(fig3)
    with pytest.raises(InputError):
        Timofeev(Sinusoid(0, 1, 1, N=3)).bind(fig3)
    with pytest.raises(InputError):
        simulate(fig3, duration=1.0, x0=[0, 0, 0, 0])          # x0 without control
    with pytest.raises(InputError):
        simulate(fig3, duration=1.0, control="pid")
    with pytest.raises(InputError):
        simulate(fig3, duration=1.0, integrator="euler")
    with pytest.raises(InputError):
        simulate(fig3, duration=0.0)
    with pytest.raises(InputError):
        simulate(fig3, duration=1.0, params={"nosuch": 1.0})


def test_progress_bar_and_plots(fig3, tmp_path, capsys):
    res = simulate(fig3, duration=0.3, integrator="taylor", control="timofeev",
                   x0=[0.01, 0, 0, 0], samples=7, progress=True)
    figs = res.plot(tmp_path / "plots")
    assert set(figs) == {"joints", "errors", "energy", "power"}
    assert (tmp_path / "plots" / "errors.png").exists()
    assert "t =" in res.summary() and res.steps >= 1


def test_bind_takes_a_name_model_or_dynamics(fig3):
    traj = Sinusoid([0, 0.3, 0, 0.2], [0.5, 0.3, 0.4, 0.1], [3, 2, 4, 5])
    law = Timofeev(traj, omega=7.0)
    rng = np.random.default_rng(5)
    t, q, dq = rng.uniform(0, 1, 6), rng.normal(size=(6, 4)), rng.normal(size=(6, 4))
    expect = law.bind(fig3, {"mo4": 5.0}).Q(t, q, dq)
    for robot in ("telegin-fig3", fig3.model):
        assert np.allclose(law.bind(robot, {"mo4": 5.0}).Q(t, q, dq), expect, rtol=1e-12,
                           atol=1e-12)
    assert not np.allclose(law.bind(fig3).Q(t, q, dq), expect)       # the values do matter
    with pytest.raises(InputError):
        law.bind(3.5)
