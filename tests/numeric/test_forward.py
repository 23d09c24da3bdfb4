"""Forward dynamics inverts inverse dynamics: τ → q̈ = H⁻¹(τ − h − G) → τ, at random states;
it is the backends' ``fd`` program (one algorithm), and it reports H not positive definite."""
import numpy as np
import pytest

from anadyn import derive, load
from anadyn.dynamics.functions import standard_functions
from anadyn.symbolic.program import build
from anadyn.errors import InputError
from anadyn.numeric import reference as ref
from anadyn.numeric.closure import NotPositiveDefinite
from anadyn.numeric.evaluate import Evaluator
from anadyn.numeric.forward import ForwardDynamics
from anadyn.verify.random_robots import random_model, random_state


@pytest.fixture(scope="module")
def paper():
    return {n: derive(load(n)) for n in ("telegin-fig1", "telegin-fig2", "telegin-fig3")}


def _states(rng, N, n=40):
    q = rng.uniform(-np.pi, np.pi, (n, N))
    return q, rng.normal(size=(n, N)), rng.normal(scale=5.0, size=(n, N))


def _lapack(ev, q, dq, tau):
    """q̈ = H⁻¹(τ − h − G) by LAPACK on the evaluated H, h, G (an independent solve)."""
    return np.linalg.solve(ev.H(q), (tau - ev.h(q, dq) - ev.G(q))[..., None])[..., 0]


@pytest.mark.parametrize("name", ["telegin-fig1", "telegin-fig2", "telegin-fig3"])
def test_inverts_inverse_dynamics_paper(paper, name):
    dyn = paper[name]
    rng = np.random.default_rng(1)
    values = {"mo4": 3.7} if name != "telegin-fig3" else {"mo4": 2.5, "I2z": 0.8}
    fd = ForwardDynamics(dyn, values)
    ev = Evaluator(dyn, values)
    q, dq, tau = _states(rng, dyn.N)
    ddq = fd(q, dq, tau)                                 # batch
    assert ddq.shape == q.shape
    assert np.allclose(ev.tau(q, dq, ddq), tau, rtol=1e-11, atol=1e-10)
    assert np.allclose(_lapack(ev, q, dq, tau), ddq, rtol=1e-10, atol=1e-10)
    for i in range(5):                                   # one state at a time (scalar code)
        assert np.allclose(fd(q[i], dq[i], tau[i]), ddq[i], rtol=1e-12, atol=1e-12)
    # and against the independent Newton–Euler: τ_ref(q, dq, ddq) = τ
    nm = dyn.model.numeric(values)
    for i in range(5):
        assert np.allclose(ref.rnea(nm, q[i], dq[i], ddq[i]), tau[i], rtol=1e-10, atol=1e-9)


def test_inverts_inverse_dynamics_random_robots():
    rng = np.random.default_rng(7)
    for n in (1, 3, 5):
        model = random_model(rng, n)
        dyn = derive(model)
        nm = model.numeric()
        fd = ForwardDynamics(dyn)
        for _ in range(5):
            q, dq, ddq = random_state(rng, n)
            tau = ref.rnea(nm, q, dq, ddq)
            assert np.allclose(fd(q, dq, tau), ddq, rtol=1e-8, atol=1e-8)
        # LAPACK on the evaluated H, h, G gives the same numbers
        q, dq, tau = _states(rng, n, 10)
        assert np.allclose(_lapack(Evaluator(dyn), q, dq, tau), fd(q, dq, tau),
                           rtol=1e-9, atol=1e-9)


def test_one_algorithm_the_backends_fd(paper):
    """The program run here is the one the C and NumPy backends print as ``fd``."""
    for dyn in paper.values():
        fd = ForwardDynamics(dyn)
        backend = build(dyn, standard_functions(dyn, ["fd"])[0])
        assert fd.program.assignments == backend.assignments
        assert fd.program.outputs == backend.outputs
        assert fd.program.ops == backend.ops


def test_free_motion_default_and_generated_source(paper):
    dyn = paper["telegin-fig3"]
    fd = ForwardDynamics(dyn)
    q = np.array([0.2, -0.4, 0.9, 0.3])
    ddq = fd(q, np.zeros(4))                     # Q = 0: H q̈ = −G at rest
    nm = dyn.model.numeric()
    assert np.allclose(ref.mass_matrix(nm, q) @ ddq, -ref.gravity_forces(nm, q), atol=1e-11)
    src = fd.source
    assert "def fd(q, dq, Q)" in src and "fd_D3" in src
    assert "sqrt" not in src                     # LDLᵀ: no square roots
    assert "fd_L1_2" not in src                  # L is lower triangular: only i > j


def test_not_positive_definite_is_reported(paper):
    dyn = paper["telegin-fig3"]
    values = {"I1y": -3.0}                       # H(q) indefinite at some states
    fd = ForwardDynamics(dyn, values)
    ev = Evaluator(dyn, values)
    q = np.random.default_rng(0).uniform(-3, 3, (100, 4))
    bad = np.linalg.eigvalsh(ev.H(q)).min(axis=1) <= 0
    assert 0 < bad.sum() < len(q)
    ddq = fd(q, np.zeros_like(q))                # batch: NaN exactly where H is not PD
    assert np.array_equal(np.isnan(ddq).any(axis=1), bad)
    assert not np.isnan(ddq[~bad]).any()
    i = int(np.argmax(bad))
    with pytest.raises(NotPositiveDefinite, match="not positive definite"):
        fd(q[i], np.zeros(4))                    # scalar: an error naming the pivot
    with pytest.raises(NotPositiveDefinite, match="mo4"):
        ForwardDynamics(dyn, {"mo4": -1.0})      # a parameter-level pivot: at once


def test_takes_a_name_and_bad_input(paper):
    fd = ForwardDynamics("telegin-fig3")
    q = np.array([0.2, -0.4, 0.9, 0.3])
    assert np.allclose(fd(q, q), ForwardDynamics(paper["telegin-fig3"])(q, q), rtol=1e-13)
    with pytest.raises(InputError):
        fd(np.zeros(3), np.zeros(3))
    with pytest.raises(InputError):
        ForwardDynamics(42)
