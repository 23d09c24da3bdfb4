"""∂τ/∂q, ∂τ/∂q̇ by the adjoint of the recursion (:mod:`anadyn.dynamics.recursive_derivatives`)
against the derivative of the program of τ (to 1e-12), against Pinocchio's analytical
derivatives and against fourth-order central differences of the reference Newton–Euler
(:mod:`anadyn.numeric.reference`, to 1e-9), on built-in robots and on random robots of every
joint type, with armature, friction and symbolic parameters; and that the derivation keeps the
cheaper of the two programs."""
import dataclasses

import numpy as np
import pytest

from anadyn import derive
from anadyn.derivation.stages import recursion
from anadyn.dynamics.derivatives import tau_derivatives
from anadyn.dynamics.recursive_derivatives import recursive_tau_derivatives
from anadyn.dynamics.regroup import reframe, regroup, shift_poles
from anadyn.numeric import reference as ref
from anadyn.numeric.evaluate import Evaluator
from anadyn.symbolic.program import build, weight
from anadyn.verify.checks import rel_error
from anadyn.verify.random_robots import random_model, random_state, with_random_drives
from tests.conftest import derived


def _evaluator(dyn, prog):
    """An Evaluator whose ``tau_derivatives`` is the program ``prog``."""
    return Evaluator(dataclasses.replace(dyn, programs=(dyn.program("tau"), dyn.program("H"),
                                                        prog)))


def _recursions(model):
    """The recursions the derivation compares: the model's, the regrouped one's, the regrouped
    slid one's and the regrouped one's in Denavit–Hartenberg frames (turned bodies)."""
    out = [recursion(model), recursion(regroup(model))]
    shifted = shift_poles(model)
    if shifted is not model:
        out.append(recursion(regroup(shifted)))
    framed = reframe(model)
    if framed is not model:                         # turned body frames (numeric chains)
        out.append(recursion(regroup(framed)))
    return out


def _states(rng, N, n=4):
    out = []
    for _ in range(n):
        q, dq, ddq = random_state(rng, N)
        dq = np.where(np.abs(dq) < 0.1, np.copysign(0.1, dq) + dq, dq)   # Coulomb: no jump
        out.append((q, dq, ddq))
    return out


def _same_as_program_derivative(dyn, rng):
    """Every recursion's adjoint program = the derivative of the program of τ, to 1e-12."""
    ad = _evaluator(dyn, tau_derivatives(dyn.program("tau")))
    states = _states(rng, dyn.N)
    for st in _recursions(dyn.model):
        mine = _evaluator(dyn, build(st, recursive_tau_derivatives(st), params=dyn.params))
        for q, dq, ddq in states:
            A0, B0 = ad.tau_derivatives(q, dq, ddq)
            A1, B1 = mine.tau_derivatives(q, dq, ddq)
            scale = np.abs(ad.H(q)).max() * (1 + np.abs(dq).max() ** 2 + np.abs(ddq).max())
            assert rel_error(A1, A0, scale) < 1e-12
            assert rel_error(B1, B0, scale) < 1e-12


def _derivative(f, x, k, h):
    """f'(x) along e_k by the fourth-order central difference (error O(h⁴))."""
    e = np.zeros_like(x)
    e[k] = h
    return (-f(x + 2 * e) + 8 * f(x + e) - 8 * f(x - e) + f(x - 2 * e)) / (12 * h)


def _against_reference_and_pinocchio(dyn, rng, pinocchio=True):
    """The derivation's ∂τ/∂q, ∂τ/∂q̇ (whichever program it kept) against differences of the
    reference Newton–Euler (friction added) and, without friction, Pinocchio, to 1e-9."""
    ev = Evaluator(dyn)
    nm = dyn.model.numeric(ev.values)
    N = dyn.N

    def tau(q, dq, ddq):
        return ref.rnea(nm, q, dq, ddq) + ref.friction_forces(nm, dq)

    for q, dq, ddq in _states(rng, N, 3):
        A, B = ev.tau_derivatives(q, dq, ddq)
        nA = np.stack([_derivative(lambda x: tau(x, dq, ddq), q, k, 1e-3) for k in range(N)], -1)
        nB = np.stack([_derivative(lambda v: tau(q, v, ddq), dq, k, 1e-3) for k in range(N)], -1)
        scale = np.abs(ev.H(q)).max() * (1 + np.abs(dq).max() ** 2 + np.abs(ddq).max())
        assert rel_error(A, nA, scale) < 1e-9
        assert rel_error(B, nB, scale) < 1e-9
        if pinocchio and not dyn.model.has_friction:
            from anadyn.verify.pinocchio_model import build_pinocchio, pin_rnea_derivatives

            pm, pd = build_pinocchio(nm)
            pA, pB, _ = pin_rnea_derivatives(pm, pd, q, dq, ddq)
            assert rel_error(A, pA, scale) < 1e-9
            assert rel_error(B, pB, scale) < 1e-9


@pytest.mark.parametrize("name", ["puma560", "stanford", "telegin-fig1", "alyushin-rrh"])
def test_builtin_robots(name):
    """Revolute, prismatic and helical joints; symbolic parameters (the Telegin and Alyushin
    robots), evaluated at the description's values."""
    dyn = derived(name)
    rng = np.random.default_rng(5)
    _same_as_program_derivative(dyn, rng)
    _against_reference_and_pinocchio(dyn, rng)


@pytest.mark.parametrize("seed, types", [
    (0, ("revolute",)), (1, ("prismatic",)), (2, ("helical",)),
    (3, ("revolute", "prismatic", "helical")), (4, ("revolute", "prismatic", "helical")),
    (5, ("revolute", "helical"))])
def test_random_robots_of_every_joint_type(seed, types):
    rng = np.random.default_rng(900 + seed)
    model = random_model(rng, 2 + seed % 4, joint_types=types)
    if seed >= 4:
        model = with_random_drives(model, rng)       # armature, viscous and Coulomb friction
    dyn = derive(model)
    _same_as_program_derivative(dyn, rng)
    _against_reference_and_pinocchio(dyn, rng)


def test_the_derivation_keeps_the_cheaper_program():
    """``tau_derivatives`` weighs no more than the derivative of the program of τ, and no more
    than the adjoint of the model's own recursion; on the RX-90 the adjoint is the cheaper (on
    the PUMA 560 the vertex elimination of the program ties with it)."""
    dyn = derived("rx90")
    kept = weight(dyn.program("tau_derivatives"))
    ad = weight(tau_derivatives(dyn.program("tau")))
    st = recursion(dyn.model)
    own = weight(build(st, recursive_tau_derivatives(st), params=dyn.params))
    assert kept <= min(ad, own)
    assert kept < ad


def test_turned_frames_oblique_axes():
    """The adjoint over a Denavit–Hartenberg twin (turned body frames: D_j = B_j Rot(a_j, q_j),
    the axis in frame j−1 is B_j a_j) equals the program derivative, on chains with oblique axes
    of every joint type; the PUMA 560's twin is checked by test_builtin_robots."""
    for seed, types in ((31, ("revolute",)), (32, ("revolute", "prismatic", "helical")),
                        (34, ("helical", "prismatic"))):
        rng = np.random.default_rng(seed)
        model = random_model(rng, 4, joint_types=types, aligned_axes_prob=0.0)
        framed = reframe(model)
        assert any(b.turn is not None for b in framed.bodies)
        _same_as_program_derivative(derive(model), rng)
