"""Code-only transformations that keep τ: poles slid along the axes (against the reference
Newton–Euler) and the spin tensors of the recursion."""
import numpy as np
import pytest
import symengine as se

from anadyn.dynamics.regroup import shift_poles
from anadyn.kinematics.quasi import spin_tensor
from anadyn.numeric.reference import rnea
from anadyn.verify.checks import random_states, rel_error
from anadyn.verify.random_robots import random_model


def _chains():
    out = []
    for seed in range(4):                      # frame-aligned axes, every joint type
        out.append(random_model(np.random.default_rng(40 + seed), 6, aligned_axes_prob=1.0))
    out.append(random_model(np.random.default_rng(50), 6, aligned_axes_prob=1.0,
                            joint_types=("revolute",), exact=False))
    out.append(random_model(np.random.default_rng(51), 5))          # oblique axes too
    return out


def _nonzero_offsets(model):
    """Non-zero offset components of R_2 … R_N (R_1 does not enter τ)."""
    return sum(1 for b in model.bodies[1:] for x in b.offset if se.sympify(x) != 0)


@pytest.mark.parametrize("model", _chains())
def test_slid_poles_keep_tau(model):
    """shift_poles: the same τ(q, q̇, q̈) (reference Newton–Euler on both models), with no more
    non-zero offset components.  (The regrouped slid model, whose masses the reference cannot
    take, is checked through the generated code against Pinocchio: tests/codegen.)"""
    slid = shift_poles(model)
    assert _nonzero_offsets(slid) <= _nonzero_offsets(model)
    # numbers stay numbers (the unit matrix once entered as the Boolean True: "c*True")
    for b in slid.bodies:
        for x in (*b.first_moment, *(y for row in b.inertia for y in row)):
            assert se.sympify(x).is_Number, x
    q, dq, ddq = random_states(model.N, 20, seed=9)
    a, b = model.numeric(), slid.numeric()
    for k in range(20):
        assert rel_error(rnea(b, q[k], dq[k], ddq[k]), rnea(a, q[k], dq[k], ddq[k])) < 1e-9


def test_slid_poles_zero_components_along_runs():
    """Along runs of joints about one frame axis the offset components along it vanish: strictly
    fewer non-zero components on these chains, and some slide happens."""
    fewer = 0
    for model in _chains()[:5]:
        slid = shift_poles(model)
        fewer += _nonzero_offsets(slid) < _nonzero_offsets(model)
    assert fewer >= 3


def test_spin_tensor_is_the_double_cross_product():
    """W = [ω̇]ₓ + [ω]ₓ²: W v = ω̇ × v + ω × (ω × v) for random ω, ω̇, v."""

    class Alg:
        tag = ""

        def define(self, name, e, kind):
            return e

    rng = np.random.default_rng(3)
    for _ in range(10):
        w, dw, v = rng.normal(size=(3, 3))
        W = spin_tensor(Alg(), tuple(se.Float(x) for x in w), tuple(se.Float(x) for x in dw), 1)
        Wn = np.array([[float(x) for x in row] for row in W])
        want = np.cross(dw, v) + np.cross(w, np.cross(w, v))
        assert np.allclose(Wn @ v, want, rtol=1e-12, atol=1e-12)
