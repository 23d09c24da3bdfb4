"""Fast numeric functions of the derived equations, in NumPy.

:class:`Evaluator` prints the programs of a sealed :class:`~anadyn.derivation.Dynamics` with the
NumPy backend (straight-line code, every definition computed once) and offers

    tau(q, dq, ddq)   Q of the first form
    H(q)              the inertia matrix of the second form
    h(q, dq)          h of the second form (through the quasi-velocities)
    G(q)              the generalized gravity forces
    h3(q, dq)         h of the third form  Σ c_jkl q̇_k q̇_l
    gyro(q, dq)       the gyroscopic forces g of the third form
    C(q, dq)          the Christoffel matrix, h = C q̇ (C = ½Ḣ + S)
    fd(q, dq, Q)      forward dynamics q̈ = H⁻¹(Q − h − G − F)
    F(dq)             the joints' friction F(q̇) (zeros for a model without friction)
    fk(q), jacobian(q), Jdot_dq(q, dq)          the tip frame's pose, Jacobian and J̇ q̇
    tau_derivatives(q, dq, ddq)                 (∂τ/∂q, ∂τ/∂q̇)
    fd_derivatives(q, dq, Q)                    (∂q̈/∂q, ∂q̈/∂q̇, H⁻¹)

Each accepts one state (1-D arrays) or a batch (arrays with a leading batch axis).  A value for
a name that is not a parameter of the model, or a parameter without a value, raises InputError
(a ValueError) before anything is compiled.  It never derives: the programs are the
derivation's.  (:func:`anadyn.compile` runs the generated C instead.)
"""
from __future__ import annotations

from functools import cached_property
from typing import Mapping

import numpy as np

from anadyn.codegen.numpy_backend import load_module, render


def parameter_vector(dyn, values: Mapping[str, float] | None = None):
    """(values of every parameter, p[] in the derivation's order): the model's defaults
    overridden by ``values``; misspelled or missing names raise InputError."""
    vals = dyn.model.parameter_values(values)
    return vals, np.array([vals[str(s)] for s in dyn.params], dtype=float)


class Evaluator:
    """The derived equations of a sealed derivation as NumPy functions (module docstring), with
    the parameter vector p[] bound (the model's defaults overridden by ``values``)."""

    def __init__(self, dyn, values: Mapping[str, float] | None = None):
        self.dyn = dyn
        self.values, self.p = parameter_vector(dyn, values)
        self.N = dyn.N

    @cached_property
    def module(self):
        """The NumPy module of the derivation's programs (printed and loaded on first use)."""
        src = render(self.dyn, None, title=self.dyn.model.title, p_default=self.p)
        return load_module(src, "anadyn_" + self.dyn.model.name.replace("-", "_"))

    def tau(self, q, dq, ddq):
        """τ = Q = H(q) q̈ + h(q, q̇) + G(q), evaluated by the first form."""
        return self.module.tau(q, dq, ddq, self.p)

    def H(self, q):
        """The inertia matrix H(q), (…, N, N), from the composite subsystems."""
        return self.module.H(q, self.p)

    def h(self, q, dq):
        """h(q, q̇) of the second form, through the quasi-velocities ω_i^ξ."""
        return self.module.h(q, dq, self.p)

    def G(self, q):
        """The generalized gravity forces G(q)."""
        return self.module.G(q, self.p)

    def h3(self, q, dq):
        """h(q, q̇) = Σ_j Σ_{k≤l} c_jkl q̇_k q̇_l of the third form (generalized velocities)."""
        return self.module.h3(q, dq, self.p)

    def gyro(self, q, dq):
        """The gyroscopic forces g(q, q̇) of the third form (Σ_j g_j q̇_j = 0)."""
        return self.module.gyro(q, dq, self.p)

    def C(self, q, dq):
        """The Christoffel matrix C(q, q̇), C_jk = Σ_l Γ_jkl q̇_l, with h = C q̇."""
        return self.module.C(q, dq, self.p)

    def fd(self, q, dq, Q):
        """q̈ = H⁻¹(Q − h − G − F), H with the armature on its diagonal."""
        return self.module.fd(q, dq, Q, self.p)

    def F(self, dq):
        """The friction F(q̇), F_j = F_v,j q̇_j + F_c+,j [q̇_j > 0] − F_c−,j [q̇_j < 0] (zeros
        without friction: that model has no program F)."""
        if not self.dyn.model.has_friction:
            return np.zeros(np.shape(dq), dtype=float)
        return self.module.F(dq, self.p)

    def fk(self, q):
        """The pose T(q) of the tip frame, (…, 4, 4): rotation and origin in the base frame."""
        return self.module.fk(q, self.p)

    def jacobian(self, q):
        """The tip frame's geometric Jacobian J(q), (…, 6, N): rows 0–2 the velocity of its
        origin, rows 3–5 the angular velocity, base frame."""
        return self.module.jacobian(q, self.p)

    def fk_jacobian(self, q):
        """(T(q), J(q)) in one call, their sines and cosines shared."""
        return self.module.fk_jacobian(q, self.p)

    def Jdot_dq(self, q, dq):
        """J̇(q, q̇) q̇, (…, 6): the tip's acceleration at q̈ = 0."""
        return self.module.Jdot_dq(q, dq, self.p)

    def tau_derivatives(self, q, dq, ddq):
        """(∂τ/∂q, ∂τ/∂q̇), each (…, N, N); ∂τ/∂q̈ = H."""
        return self.module.tau_derivatives(q, dq, ddq, self.p)

    def fd_derivatives(self, q, dq, Q):
        """(∂q̈/∂q, ∂q̈/∂q̇, H⁻¹), each (…, N, N), at q̈ = fd(q, q̇, Q)."""
        return self.module.fd_derivatives(q, dq, Q, self.p)
