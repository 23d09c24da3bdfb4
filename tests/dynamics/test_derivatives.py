"""Closed-form derivatives of inverse and forward dynamics, against central differences of the
closed form and against Pinocchio's analytical derivatives, on random robots of every joint type,
with armature and friction."""
import dataclasses

import numpy as np
import pytest
import symengine as se

from anadyn import derive
from anadyn.numeric.evaluate import Evaluator
from anadyn.verify.derivative_checks import derivative_checks
from anadyn.verify.random_robots import random_model, random_state, with_random_drives
from tests.conftest import derived


@pytest.mark.parametrize("seed", range(8))
def test_random_robots_against_differences_and_pinocchio(seed):
    rng = np.random.default_rng(700 + seed)
    model = random_model(rng, 1 + seed % 7)
    if seed % 3 == 1:
        model = with_random_drives(model, rng)          # armature, viscous and Coulomb friction
    checks = derivative_checks(derive(model), n_states=6, seed=seed)
    names = [c.name for c in checks]
    assert ("dtau/dq = Pinocchio" in names) == (not model.has_friction)
    for c in checks:
        assert c.ok, (c.name, c.error)


def test_armature_without_friction_agrees_with_pinocchio():
    """Pinocchio's model.armature enters rnea, aba and their derivatives as anadyn's I_a does."""
    rng = np.random.default_rng(11)
    model = with_random_drives(random_model(rng, 5), rng)
    model = dataclasses.replace(model, bodies=tuple(
        dataclasses.replace(b, joint=dataclasses.replace(b.joint, viscous=se.Integer(0),
                                                         coulomb=(se.Integer(0),) * 2))
        for b in model.bodies))
    assert model.has_drives and not model.has_friction
    checks = {c.name: c for c in derivative_checks(derive(model), n_states=6)}
    for name in ("dtau/dq = Pinocchio", "dtau/ddq = Pinocchio", "dddq/dq = Pinocchio",
                 "dddq/ddq = Pinocchio", "Hinv = Pinocchio Minv"):
        assert checks[name].ok and checks[name].error < 1e-11, (name, checks[name].error)


def test_viscous_friction_is_on_the_diagonal_and_coulomb_has_no_derivative():
    """τ_j gains F_v,j q̇_j + Coulomb: ∂τ/∂q̇ with friction − without = diag(F_v)."""
    rng = np.random.default_rng(3)
    rigid = random_model(rng, 4)
    driven = with_random_drives(rigid, rng)
    Ia = np.array([float(b.joint.armature) for b in driven.bodies])
    Fv = np.array([float(b.joint.viscous) for b in driven.bodies])
    armed = dataclasses.replace(rigid, bodies=tuple(
        dataclasses.replace(b, joint=dataclasses.replace(b.joint, armature=d.joint.armature))
        for b, d in zip(rigid.bodies, driven.bodies)))
    a, b = Evaluator(derive(armed)), Evaluator(derive(driven))
    for _ in range(5):
        q, dq, ddq = random_state(rng, 4)
        A1, B1 = a.tau_derivatives(q, dq, ddq)
        A2, B2 = b.tau_derivatives(q, dq, ddq)
        assert np.allclose(A2, A1, rtol=1e-12, atol=1e-12)
        assert np.allclose(B2 - B1, np.diag(Fv), rtol=1e-12, atol=1e-12)
        assert Ia.shape == (4,)


def test_hinv_is_the_inverse_and_fd_derivatives_invert_tau_derivatives():
    """At q̈ = fd(q, q̇, Q): ∂q̈/∂q = −H⁻¹ ∂τ/∂q and ∂q̈/∂q̇ = −H⁻¹ ∂τ/∂q̇ (evaluated separately)."""
    ev = Evaluator(derived("puma560"))
    rng = np.random.default_rng(2)
    q, dq, Q = rng.normal(size=(3, 7, 6))
    X, Y, Hi = ev.fd_derivatives(q, dq, Q)
    ddq = ev.fd(q, dq, Q)
    A, B = ev.tau_derivatives(q, dq, ddq)
    H = ev.H(q)
    assert np.allclose(Hi, np.linalg.inv(H), rtol=1e-10, atol=0)
    assert np.allclose(X, -np.linalg.solve(H, A), rtol=1e-9, atol=1e-9 * np.abs(X).max())
    assert np.allclose(Y, -np.linalg.solve(H, B), rtol=1e-9, atol=1e-9 * np.abs(Y).max())


def test_derivative_programs_share_the_recursion():
    """The derivatives are written from the named definitions, not expanded: ∂τ costs a small
    multiple of τ (PUMA 560: about 5×, and far less than N = 6 copies of the program per
    variable would); the first joint's derivative column of a vertical-axis arm is zero."""
    dyn = derived("puma560")
    tau, d = dyn.program("tau").ops, dyn.program("tau_derivatives").ops
    assert d.mul + d.add < 7 * (tau.mul + tau.add)
    A, _ = Evaluator(dyn).tau_derivatives(np.ones(6), np.ones(6), np.ones(6))
    assert np.all(A[:, 0] == 0)          # nothing depends on the angle about the vertical
