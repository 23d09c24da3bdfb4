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
    fd(q, dq, Q)      forward dynamics q̈ = H⁻¹(Q − h − G)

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
    def __init__(self, dyn, values: Mapping[str, float] | None = None):
        self.dyn = dyn
        self.values, self.p = parameter_vector(dyn, values)
        self.N = dyn.N

    @cached_property
    def module(self):
        src = render(self.dyn, None, title=self.dyn.model.title, p_default=self.p)
        return load_module(src, "anadyn_" + self.dyn.model.name.replace("-", "_"))

    def tau(self, q, dq, ddq):
        return self.module.tau(q, dq, ddq, self.p)

    def H(self, q):
        return self.module.H(q, self.p)

    def h(self, q, dq):
        return self.module.h(q, dq, self.p)

    def G(self, q):
        return self.module.G(q, self.p)

    def h3(self, q, dq):
        return self.module.h3(q, dq, self.p)

    def gyro(self, q, dq):
        return self.module.gyro(q, dq, self.p)

    def C(self, q, dq):
        return self.module.C(q, dq, self.p)

    def fd(self, q, dq, Q):
        """q̈ = H⁻¹(Q − h − G)."""
        return self.module.fd(q, dq, Q, self.p)
