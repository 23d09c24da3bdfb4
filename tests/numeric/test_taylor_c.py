"""The compiled Taylor integrator (numeric/taylor_c.py, codegen/c_taylor.py) against the NumPy
tape (its independent check: the tape's linear solve for orders ≥ 1, LAPACK's Cholesky), the
forward dynamics, DOP853, energy conservation; its fallback without a compiler; its C text."""
import shutil
import subprocess

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from anadyn import derive, load
from anadyn.errors import InputError
from anadyn.numeric.control import Sinusoid, Timofeev
from anadyn.numeric.forward import ForwardDynamics
from anadyn.numeric.simulate import simulate
from anadyn.numeric.taylor import TaylorIntegrator, TaylorSystem
from anadyn.numeric.taylor_c import source
from anadyn.verify.random_robots import random_model
from tests.conftest import derived

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")


@pytest.fixture(scope="module")
def random_arm():
    m = random_model(np.random.default_rng(7), 4, name="random-4", gravity="default")
    return derive(m)


def _state(N, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1, 1, N), rng.uniform(-1.5, 1.5, N)


@pytest.mark.parametrize("name", ["telegin-fig1", "telegin-fig3", "random"])
def test_coefficients_match_the_numpy_tape(name, random_arm):
    """C's recurrences vs the NumPy tape (factored Jacobian for orders ≥ 1): the state's and
    every node's coefficients, each order weighed by h^k (h: the step they give), to 1e-13;
    and y_1 = (q̇, q̈) against the unrolled LDLᵀ forward dynamics."""
    dyn = random_arm if name == "random" else derived(name)
    s = TaylorSystem(dyn)
    K = 20
    c = TaylorIntegrator(s, order=K, rtol=1e-10, atol=1e-10, backend="c")
    n = TaylorIntegrator(s, order=K, rtol=1e-10, atol=1e-10, backend="numpy")
    assert (c.backend, n.backend) == ("c", "numpy")
    for seed in range(3):
        q, dq = _state(dyn.N, seed)
        Yc, Yn = c.coefficients(0.0, q, dq), n.coefficients(0.0, q, dq)
        h = n.step_size(Yn)
        w = h ** np.arange(K + 1)[:, None]
        assert np.abs((Yc - Yn) * w).max() <= 1e-13 * np.abs(Yn * w).max()
        assert c.step_size(Yc) == pytest.approx(h, rel=1e-12)
        wT = h ** np.arange(K)[None, :]
        Tc, Tn = c.T[:, :K] * wT, n.T[:, :K] * wT
        scale = np.abs(Tn).max(axis=1, keepdims=True) + 1e-300
        assert np.all(np.abs(Tc - Tn) <= 1e-13 * scale)
        fd = ForwardDynamics(dyn)(q, dq)
        assert np.allclose(Yc[1], np.r_[dq, fd], rtol=1e-12, atol=1e-12 * np.abs(fd).max())


def _dop853(dyn, y0, T, t_eval):
    fd = ForwardDynamics(dyn).scalar
    N = dyn.N
    Z = [0.0] * N

    def f(t, y):
        s = y.tolist()
        return s[N:] + fd(s[:N], s[N:], Z)

    return solve_ivp(f, (0, T), y0, method="DOP853", rtol=1e-13, atol=1e-13,
                     t_eval=t_eval).y.T


@pytest.mark.parametrize("name", ["telegin-fig1", "telegin-fig3", "random"])
def test_trajectory_at_1e10_against_dop853_and_the_numpy_tape(name, random_arm):
    dyn = random_arm if name == "random" else derived(name)
    q0, dq0 = _state(dyn.N, 11)
    T = 1.5
    t_eval = np.linspace(0.0, T, 16)
    ref = _dop853(dyn, np.r_[q0, dq0], T, t_eval)
    s = TaylorSystem(dyn)
    rc = TaylorIntegrator(s, rtol=1e-10, atol=1e-10, backend="c").integrate(0, T, q0, dq0,
                                                                            t_eval=t_eval)
    rn = TaylorIntegrator(s, rtol=1e-10, atol=1e-10, backend="numpy").integrate(
        0, T, q0, dq0, t_eval=t_eval)
    Yc, Yn = np.c_[rc.q, rc.dq], np.c_[rn.q, rn.dq]
    assert np.array_equal(rc.t, t_eval) and rc.steps == rn.steps > 1
    assert np.abs(Yc - ref).max() < 1e-8 * np.abs(ref).max()
    assert np.abs(Yc - Yn).max() < 1e-11 * np.abs(ref).max()
    assert rc.step_sizes == pytest.approx(rn.step_sizes, rel=1e-9)
    assert rc.wall > 0


def test_step_ends_fixed_step_and_chunks(random_arm):
    """Without t_eval the states at the step ends (t_{j+1} = t_j + h_j); a fixed step as in
    NumPy; the C loop resumed after every 2 steps gives the same numbers; progress is told."""
    s = TaylorSystem(random_arm)
    q0, dq0 = _state(random_arm.N, 3)
    c = TaylorIntegrator(s, order=12, rtol=1e-9, atol=1e-9, backend="c")
    r = c.integrate(0.0, 0.8, q0, dq0)
    assert len(r.t) == r.steps + 1 and r.t[-1] == pytest.approx(0.8, abs=1e-15)
    assert np.allclose(np.diff(r.t), r.step_sizes, rtol=1e-12)
    seen = []
    y0 = np.r_[q0, dq0]
    t, Y, sizes = c._c.integrate(0.0, 0.8, y0, 12, 1e-9, 1e-9, None, np.inf, chunk=2,
                                 progress=seen.append)
    t2, Y2, sizes2 = c._c.integrate(0.0, 0.8, y0, 12, 1e-9, 1e-9, None, np.inf, chunk=2)
    assert np.array_equal(t, r.t) and np.array_equal(Y, np.c_[r.q, r.dq])
    assert np.array_equal(Y2, Y) and sizes == sizes2 == r.step_sizes
    assert len(seen) == (r.steps + 63) // 64 and seen[-1] == r.t[-1]
    fc = TaylorIntegrator(s, order=8, step=0.05, backend="c").integrate(0.0, 0.5, q0, dq0)
    fn = TaylorIntegrator(s, order=8, step=0.05, backend="numpy").integrate(0.0, 0.5, q0, dq0)
    assert fc.steps == fn.steps == 10
    assert np.abs(np.c_[fc.q, fc.dq] - np.c_[fn.q, fn.dq]).max() < 1e-12
    with pytest.raises(InputError, match="more than 3 steps"):
        c.integrate(0.0, 0.8, q0, dq0, max_steps=3)


def test_energy_drift_of_a_conservative_robot():
    """Free motion under gravity (no friction): E = E_k + E_p kept to the tolerance, as by
    DOP853 at the same tolerance."""
    dyn = derived("telegin-fig3")
    kw = dict(duration=3.0, q0=[0.3, 0.5, 0.2, 0.1], dq0=[1.0, 1.0, -1.0, 0.5], rtol=1e-10,
              atol=1e-10, samples=301)
    c = simulate(dyn, integrator="taylor", backend="c", **kw)
    d = simulate(dyn, integrator="dop853", **kw)
    assert c.info["backend"] == "c" and d.info["backend"] == "python"
    assert c.energy_drift() < 1e-9 and c.energy_drift() < 20 * max(d.energy_drift(), 1e-11)
    assert np.abs(c.q - d.q).max() < 1e-8
    assert "compiled C tape" in repr(c)


def test_control_law_with_c_coefficients():
    """Under Timofeev's law (exogenous inputs: one C call per step) as with the NumPy tape."""
    dyn = derived("telegin-fig3")
    traj = Sinusoid([0, 0.3, 0, 0.2], [0.5, 0.3, 0.4, 0.1], [3, 2, 4, 5])
    kw = dict(duration=0.5, integrator="taylor", samples=26, rtol=1e-11, atol=1e-11,
              control=Timofeev(traj, omega=8.0), x0=[0.05, -0.05, 0.05, 0.01])
    c, n = simulate(dyn, backend="c", **kw), simulate(dyn, backend="numpy", **kw)
    assert c.info["backend"] == "c" and n.info["backend"] == "numpy"
    assert c.steps == n.steps and np.abs(c.q - n.q).max() < 1e-12


def test_not_positive_definite_is_an_input_error():
    dyn = derived("telegin-fig3")
    bad = {"mo4": -50.0}
    s = TaylorSystem(dyn, bad)
    with pytest.raises(InputError, match="not positive definite"):
        TaylorIntegrator(s, backend="c").integrate(0.0, 1.0, np.zeros(4), np.zeros(4))


def test_fallback_without_a_compiler(monkeypatch):
    monkeypatch.setenv("CC", "no-such-compiler-anadyn")
    dyn = derived("telegin-fig1")
    s = TaylorSystem(dyn)
    assert TaylorIntegrator(s).backend == "numpy"
    with pytest.raises(InputError, match="needs a C compiler"):
        TaylorIntegrator(s, backend="c")
    res = simulate(dyn, duration=0.5, q0=[0.1] * 6, dq0=[0.2] * 6, samples=11)
    assert res.info["backend"] == "numpy" and res.steps > 0
    monkeypatch.delenv("CC")
    again = simulate(dyn, duration=0.5, q0=[0.1] * 6, dq0=[0.2] * 6, samples=11)
    assert again.info["backend"] == "c"
    assert np.abs(again.q - res.q).max() < 1e-12


def test_generated_c_is_deterministic_and_clean(tmp_path):
    """The same tape prints the same bytes (also from a derivation made afresh); the C
    compiles with -Wall -Wextra -pedantic -Werror."""
    dyn = derived("telegin-fig2")
    a = source(TaylorSystem(dyn))
    assert a == source(TaylorSystem(dyn))
    assert a == source(TaylorSystem(derive(load("telegin-fig2"))))
    assert a.startswith("/* Generated by anadyn") and "do not edit" in a.splitlines()[0]
    assert source(TaylorSystem(dyn, {"mo2": 2.5})) != a         # the values are constants
    path = tmp_path / "taylor.c"
    path.write_text(a)
    res = subprocess.run(["cc", "-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-O1",
                          "-c", str(path), "-o", str(tmp_path / "taylor.o")],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr


def test_store_and_a_store_that_cannot_be_written(tmp_path):
    """The library is kept in the store and found there by a later process; a store that
    cannot be written leaves a library built for this process only."""
    from anadyn.numeric import taylor_c
    from anadyn.store import Store

    s = TaylorSystem(derived("telegin-fig3"), {"mo4": 3.25})
    taylor_c._LOADED.clear()
    a = taylor_c.compiled_tape(s, cache=tmp_path / "store")
    kept = list((Store(tmp_path / "store").base / "taylor-c").glob("*/taylor.so"))
    assert len(kept) == 1
    built = kept[0].stat().st_mtime_ns
    taylor_c._LOADED.clear()
    b = taylor_c.compiled_tape(s, cache=tmp_path / "store")        # loaded, not compiled
    assert list((Store(tmp_path / "store").base / "taylor-c").glob("*/taylor.so")) == kept
    assert kept[0].stat().st_mtime_ns == built
    q, dq = _state(4, 5)
    assert np.array_equal(a.coefficients(q, dq, 12)[0], b.coefficients(q, dq, 12)[0])
    blocked = tmp_path / "file"
    blocked.write_text("not a folder")
    taylor_c._LOADED.clear()
    c = taylor_c.compiled_tape(s, cache=blocked)
    assert np.array_equal(c.coefficients(q, dq, 12)[0], a.coefficients(q, dq, 12)[0])
