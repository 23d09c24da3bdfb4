"""anadyn.compile: the generated C over batches, against Pinocchio and the NumPy backend."""
import shutil
import warnings

import numpy as np
import pytest

import anadyn
from anadyn import load
from anadyn.derivation import derive
from anadyn.numeric.evaluate import Evaluator
from anadyn.verify.checks import random_states, rel_error
from tests.conftest import derived

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
TOL = 1e-9


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("compile-cache")


@pytest.fixture(scope="module")
def fig1(cache):
    return anadyn.compile("telegin-fig1", cache=cache)


def test_batch_agrees_with_pinocchio(fig1):
    pytest.importorskip("pinocchio")
    from anadyn.verify.pinocchio_model import (build_pinocchio, pin_aba, pin_crba, pin_gravity,
                                               pin_nle, pin_rnea)

    nm = fig1.model.numeric(fig1.values)
    pm, pd = build_pinocchio(nm)
    q, dq, ddq = random_states(fig1.N, 100, seed=4)
    tau = fig1.tau(q, dq, ddq)
    assert tau.shape == (100, fig1.N)
    assert rel_error(tau, [pin_rnea(pm, pd, *s) for s in zip(q, dq, ddq)]) < TOL
    assert rel_error(fig1.H(q), [pin_crba(pm, pd, x) for x in q]) < TOL
    assert rel_error(fig1.G(q), [pin_gravity(pm, pd, x) for x in q]) < TOL
    nle = np.array([pin_nle(pm, pd, *s) for s in zip(q, dq)])
    assert rel_error(fig1.h(q, dq) + fig1.G(q), nle) < TOL
    assert rel_error(fig1.h3(q, dq), fig1.h(q, dq)) < TOL
    assert rel_error(fig1.fd(q, dq, tau), ddq) < 1e-8
    assert rel_error(fig1.fd(q, dq, tau), [pin_aba(pm, pd, x, v, t) for x, v, t in
                                           zip(q, dq, tau)]) < 1e-8
    g = fig1.gyro(q, dq)
    assert np.abs(np.einsum("bj,bj->b", g, dq)).max() < 1e-9 * np.abs(g).max()
    C = fig1.C(q, dq)
    assert rel_error(np.einsum("bjk,bk->bj", C, dq), fig1.h(q, dq)) < TOL


def test_one_state_and_batch_shapes(fig1):
    q, dq, ddq = random_states(fig1.N, 5, seed=1)
    N = fig1.N
    assert fig1.tau(q[0], dq[0], ddq[0]).shape == (N,)
    assert fig1.H(q[0]).shape == (N, N) and fig1.H(q).shape == (5, N, N)
    assert np.array_equal(fig1.tau(q, dq, ddq)[2], fig1.tau(q[2], dq[2], ddq[2]))
    assert fig1.Ek(q, dq).shape == (5,) and fig1.Ep(q[0]).shape == ()
    assert fig1.joint_F(q, dq, ddq).shape == (5, N, 3)


def test_extras_agree_with_the_reference(fig1):
    from anadyn.numeric import reference as ref

    nm = fig1.model.numeric(fig1.values)
    q, dq, ddq = random_states(fig1.N, 30, seed=2)
    assert rel_error(fig1.Ek(q, dq), [ref.kinetic_energy(nm, *s) for s in zip(q, dq)]) < TOL
    W = np.einsum("bj,bj->b", fig1.tau(q, dq, ddq), dq)
    assert rel_error(fig1.power(q, dq, ddq), W) < TOL
    assert rel_error(fig1.power_nogyro(q, dq, ddq), W) < TOL
    F = np.array([ref.joint_wrenches(nm, *s)[0] for s in zip(q, dq, ddq)])
    assert rel_error(fig1.joint_F(q, dq, ddq), F) < TOL


@pytest.mark.parametrize("bad", [(6,), (7,), (2, 7), (2, 3, 6)])
def test_bad_shapes_are_value_errors(fig1, bad):
    ok = np.zeros(fig1.N)
    with pytest.raises(ValueError, match="shape"):
        fig1.tau(np.zeros(bad) if bad != (6,) else np.zeros((3, 5)), ok, ok)


def test_mixed_batch_sizes_are_value_errors(fig1):
    with pytest.raises(ValueError, match="same size"):
        fig1.tau(np.zeros((3, fig1.N)), np.zeros((4, fig1.N)), np.zeros((3, fig1.N)))
    with pytest.raises(ValueError, match="same size"):
        fig1.tau(np.zeros((3, fig1.N)), np.zeros(fig1.N), np.zeros((3, fig1.N)))


def test_parameters_bound_checked_and_rebound(cache):
    with pytest.raises(ValueError, match="'mo9' is not a parameter"):
        anadyn.compile("telegin-fig3", {"mo9": 1.0}, cache=cache)
    arm = anadyn.compile("telegin-fig3", {"mo4": 3.0}, cache=cache)
    q, dq, ddq = random_states(arm.N, 10, seed=5)
    ev = Evaluator(derive(load("telegin-fig3")), {"mo4": 3.0})
    assert rel_error(arm.tau(q, dq, ddq), ev.tau(q, dq, ddq)) < 1e-12
    heavy = arm.with_values({"mo4": 30.0})
    ev30 = Evaluator(derive(load("telegin-fig3")), {"mo4": 30.0})
    assert rel_error(heavy.tau(q, dq, ddq), ev30.tau(q, dq, ddq)) < 1e-12
    assert rel_error(arm.tau(q, dq, ddq), ev.tau(q, dq, ddq)) < 1e-12   # the first unchanged


def test_a_second_compile_neither_derives_nor_compiles(cache, monkeypatch):
    import subprocess

    import anadyn.derivation as dv

    anadyn.compile("telegin-fig2", cache=cache)
    monkeypatch.setattr(dv, "_derive", lambda *a, **k: pytest.fail("derived again"))
    monkeypatch.setattr(subprocess, "run", lambda *a, **k: pytest.fail("compiled again"))
    arm = anadyn.compile("telegin-fig2", cache=cache)
    assert arm.backend == "c"
    arm.tau(*random_states(arm.N, 3, seed=0))


def test_a_damaged_library_is_rebuilt(tmp_path):
    import subprocess
    import sys

    # built by another process (a library loaded here must never be overwritten in place)
    subprocess.run([sys.executable, "-c", "import sys, anadyn; "
                    "anadyn.compile('telegin-fig3', cache=sys.argv[1])", str(tmp_path)],
                   check=True, timeout=600)
    (lib,) = tmp_path.rglob("*.so")
    lib.write_bytes(b"not a shared library")
    arm = anadyn.compile("telegin-fig3", cache=tmp_path)
    q, dq, ddq = random_states(arm.N, 3, seed=0)
    ev = Evaluator(derive(load("telegin-fig3")))
    assert rel_error(arm.tau(q, dq, ddq), ev.tau(q, dq, ddq)) < 1e-14


def test_without_a_compiler_numpy_with_a_warning(tmp_path, monkeypatch):
    monkeypatch.setenv("CC", "no-such-compiler-anadyn")
    with pytest.warns(RuntimeWarning, match="no C compiler"):
        arm = anadyn.compile("telegin-fig3", cache=tmp_path)
    assert arm.backend == "numpy"
    q, dq, ddq = random_states(arm.N, 4, seed=0)
    ev = Evaluator(derive(load("telegin-fig3")))
    assert rel_error(arm.tau(q, dq, ddq), ev.tau(q, dq, ddq)) < 1e-14
    assert arm.Ek(q, dq).shape == (4,)


def test_a_derived_result_is_compiled_without_deriving(tmp_path, monkeypatch):
    import anadyn.derivation as dv

    dyn = derive(load("telegin-fig3"))
    monkeypatch.setattr(dv, "_derive", lambda *a, **k: pytest.fail("derived again"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        arm = anadyn.compile(dyn, cache=False)
    assert arm.tau(*random_states(arm.N, 2, seed=0)).shape == (2, arm.N)


@pytest.mark.parametrize("simd", [True, False])
def test_kinematics_and_derivatives_compiled_equal_the_numpy_module(simd):
    """fk, jacobian, Jdot_dq and both derivative functions of the compiled library (vectorised
    batches and the plain loop, a batch that is not a multiple of the block) equal the NumPy
    module's, one state and batches."""
    dyn = derived("puma560")
    arm = anadyn.compile(dyn, simd=simd)            # the run's cache folder (conftest.py)
    ev = Evaluator(dyn)
    rng = np.random.default_rng(9)
    q, dq, ddq = rng.normal(size=(3, 11, 6))
    assert np.allclose(arm.fk(q), ev.fk(q), rtol=1e-12, atol=1e-13)
    assert arm.jacobian(q).shape == (11, 6, 6) and arm.fk(q[0]).shape == (4, 4)
    assert np.allclose(arm.jacobian(q), ev.jacobian(q), rtol=1e-12, atol=1e-13)
    assert np.allclose(arm.Jdot_dq(q, dq), ev.Jdot_dq(q, dq), rtol=1e-12, atol=1e-12)
    T, J = arm.fk_jacobian(q)
    assert np.allclose(T, ev.fk(q), rtol=1e-12, atol=1e-13)
    assert np.allclose(J, ev.jacobian(q), rtol=1e-12, atol=1e-13)
    for a, b in zip(arm.tau_derivatives(q, dq, ddq), ev.tau_derivatives(q, dq, ddq)):
        assert a.shape == (11, 6, 6)
        assert np.allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(b).max())
    Q = ev.tau(q, dq, ddq)
    for a, b in zip(arm.fd_derivatives(q[3], dq[3], Q[3]), ev.fd_derivatives(q[3], dq[3], Q[3])):
        assert a.shape == (6, 6)
        assert np.allclose(a, b, rtol=1e-11, atol=1e-11 * np.abs(b).max())
