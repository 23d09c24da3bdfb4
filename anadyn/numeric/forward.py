"""Forward dynamics, the "second problem": q̈ = H(q)⁻¹ (Q − h(q, q̇) − G(q)).

There is one algorithm for it in anadyn, the one every backend emits as ``fd``
(:func:`anadyn.dynamics.functions.forward_dynamics`): an unrolled LDLᵀ factorisation of H (from
the composite subsystems) that skips structural zeros,

    D_j  = H_jj − Σ_{k<j} L_jk² D_k,   L_ij = (H_ij − Σ_{k<j} L_ik L_jk D_k) / D_j   (i > j),
    L y = b,  z = y / D,  Lᵀ q̈ = z,   b = Q − h − G,

built into one straight-line program with the definitions H, h, G need
(:func:`anadyn.symbolic.program.build`, common subexpressions eliminated) and run as Python with
the parameters bound (:mod:`anadyn.numeric.closure`): a scalar variant over Python floats (the
fastest for one state, inside an ODE solver) and a batch variant over NumPy arrays.  A pivot
D_j ≤ 0 (H not positive definite, e.g. unphysical parameters) raises
:class:`~anadyn.numeric.closure.NotPositiveDefinite` in the scalar variant and gives NaN in the
batch variant.
"""
from __future__ import annotations

import os
from functools import cached_property
from typing import Mapping

import numpy as np

from anadyn.errors import InputError

__all__ = ["ForwardDynamics", "dynamics_of"]

_DERIVED: dict = {}


def dynamics_of(robot):
    """A :class:`~anadyn.derivation.Dynamics` for a name, a path, a Model or a Dynamics.

    A Dynamics is returned as it is (never derived again); a Model is derived; derivations of
    built-in names and files are kept for the session (keyed by the file's path and
    modification time).
    """
    from anadyn.derivation import Dynamics, derive
    from anadyn.model.model import Model

    if isinstance(robot, Dynamics):
        return robot
    if isinstance(robot, Model):
        return derive(robot)
    if not isinstance(robot, (str, os.PathLike)):
        raise InputError(f"expected a robot name, a path, a Model or a Dynamics, "
                         f"got {type(robot).__name__}")
    from anadyn.model.library import load_robot

    model = load_robot(robot)
    try:
        key = (model.source, os.path.getmtime(model.source))
    except (OSError, TypeError):
        key = None
    if key is not None and key in _DERIVED:
        return _DERIVED[key]
    dyn = derive(model)
    if key is not None:
        _DERIVED[key] = dyn
    return dyn


class ForwardDynamics:
    """q̈ = H(q)⁻¹ (Q − h(q, q̇) − G(q)) of a robot (a Dynamics, Model, name or path), with the
    parameters bound (module docstring).

    ``ForwardDynamics(dyn, values)(q, dq, Q)`` accepts one state (1-D) or a batch (leading
    axes); ``Q`` defaults to zero (free motion under gravity).  :attr:`scalar` is the fastest
    one-state function, on sequences of floats: ``scalar(q, dq, Q) -> list``; :attr:`program`
    the straight-line program both run (the one the C and NumPy backends print as ``fd``).
    """

    def __init__(self, robot, values: Mapping[str, float] | None = None):
        from anadyn.dynamics.functions import forward_dynamics, forward_solve
        from anadyn.symbolic.program import build
        from anadyn.numeric.closure import compile_program, parameter_vector

        self.dyn = dyn = dynamics_of(robot)
        self.N = dyn.N
        self.values = dyn.model.parameter_values(values)
        self.p = parameter_vector(dyn, self.values)
        solve = forward_solve(dyn)
        self.pivots = solve.D
        self.program = build(dyn, forward_dynamics(dyn, solve))
        self.scalar = compile_program(self.program, self.p, positive=self.pivots)

    @cached_property
    def batch(self):
        """q̈ at a batch of states: ``batch(q, dq, Q)`` over arrays of shape (..., N)."""
        from anadyn.numeric.closure import compile_program

        return compile_program(self.program, self.p, batch=True, positive=self.pivots)

    @property
    def source(self) -> str:
        """The Python source of the scalar variant."""
        return self.scalar.source

    def __call__(self, q, dq, Q=None) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        dq = np.asarray(dq, dtype=float)
        if q.shape[-1:] != (self.N,) or dq.shape != q.shape:
            raise InputError(f"forward dynamics: q and dq must have shape (..., {self.N}), got "
                             f"{q.shape} and {dq.shape}")
        Q = np.zeros_like(q) if Q is None else np.broadcast_to(np.asarray(Q, dtype=float),
                                                                q.shape)
        if q.ndim == 1:
            return np.array(self.scalar(q.tolist(), dq.tolist(), Q.tolist()))
        return self.batch(q, dq, Q)

    ddq = __call__
