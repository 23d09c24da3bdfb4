"""What the CasADi and JAX backend tests share: the robots, Pinocchio's values, the NumPy module
and the derivatives of τ they are compared with."""
import functools

import numpy as np

from anadyn.codegen import numpy_backend
from tests.conftest import derived, derived_model

TOL = 1e-9
# the four robots: PUMA 560 rigid arm (Pinocchio has no friction), UR5, a random chain with
# helical and prismatic joints, and telegin-fig3 with its symbolic parameters (other values)
CASES = ["puma560-rigid", "ur5", "random-hph", "telegin-fig3"]


def close(a, b, tol=TOL):
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert a.shape == b.shape, (a.shape, b.shape)
    return np.abs(a - b).max() <= tol * max(1.0, np.abs(b).max())


@functools.lru_cache(maxsize=None)
def case(name):
    """(sealed derivation, the parameter values used: dict) of test robot ``name``."""
    from anadyn import load
    from anadyn.verify.random_robots import random_model

    if name == "puma560-rigid":
        dyn = derived_model(load("puma560").without_drives())
    elif name == "random-hph":
        dyn = derived_model(random_model(np.random.default_rng(7), 4,
                                         joint_types=("helical", "prismatic", "revolute")))
    else:
        dyn = derived(name)
    vals = dyn.model.parameter_values() if dyn.params else {}
    if name == "telegin-fig3":      # not the defaults: p really is an argument
        rng = np.random.default_rng(3)
        vals = {k: v * (1 + 0.3 * rng.random()) for k, v in vals.items()}
    return dyn, vals


def p_vector(dyn, vals):
    return [vals[str(s)] for s in dyn.params]


def numpy_module(dyn, p_default=None):
    return numpy_backend.load_module(numpy_backend.render(dyn, title="t", p_default=p_default),
                                     "anadyn_numpy_ref")


def has_joint_types(dyn, *types):
    return {b.joint.type.name for b in dyn.model.bodies} >= set(types)


def pinocchio(dyn, vals, q, dq, ddq):
    """Pinocchio's τ, H, h, G and q̈ = fd(q, q̇, τ = ddq) of the model with ``vals``."""
    from anadyn.verify.pinocchio_model import (build_pinocchio, pin_aba, pin_crba, pin_gravity,
                                               pin_nle, pin_rnea)

    pm, pd = build_pinocchio(dyn.model.numeric(vals))
    G = pin_gravity(pm, pd, q)
    return dict(tau=pin_rnea(pm, pd, q, dq, ddq), H=pin_crba(pm, pd, q),
                h=pin_nle(pm, pd, q, dq) - G, G=G, fd=pin_aba(pm, pd, q, dq, ddq))


def states(N, n, seed):
    rng = np.random.default_rng(seed)
    return [tuple(rng.uniform(-1.5, 1.5, size=(3, N))) for _ in range(n)]


def tau_jacobians(dyn, num, q, dq, ddq, p):
    """The reference ∂τ/∂q and ∂τ/∂q̇ (N×N each): the closed-form derivative program
    ``tau_derivatives`` of the NumPy module ``num`` (itself checked against central differences
    and Pinocchio in tests/dynamics/test_derivatives.py)."""
    A, B = num.tau_derivatives(q, dq, ddq, p)
    return np.asarray(A), np.asarray(B)


def wide_program(dyn):
    """A 2×N program of q alone, element (i, j) = (i + 1) sin q_{j+1} + j (what a (6, N)
    'jacobian' looks like to a backend): row-major in, (i, j) out, whatever the storage order."""
    import symengine as se

    from anadyn.dynamics.functions import Function
    from anadyn.symbolic.program import build

    N = dyn.N
    outs = tuple((i + 1) * se.sin(dyn.q[j]) + j for i in range(2) for j in range(N))
    return build(dyn, Function("wide", ("q",), outs, (2, N), "A 2xN test matrix."))


def wide_expected(q):
    return np.array([[(i + 1) * np.sin(x) + j for j, x in enumerate(q)] for i in range(2)])
