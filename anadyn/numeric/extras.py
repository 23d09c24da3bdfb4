"""Numbers from the closed-form energy, power and joint reactions (a sibling of Evaluator).

:class:`ExtraEvaluator` builds the extras of a sealed derivation once
(:func:`anadyn.dynamics.extras.extras`: a child layer of its definitions, the derivation is
never changed), prints :func:`anadyn.dynamics.functions.extra_functions` with the NumPy backend
(every definition computed once) and offers

    Ek(q, dq), Ep(q)                   kinetic and potential energy (E_p zero at the base origin)
    Ek_bodies(q, dq), Ep_bodies(q)     the same per body, shape (…, N)
    power(q, dq, ddq)                  W_e = Σ Q_j q̇_j, Q of form 1
    power_nogyro(q, dq, ddq)           the same with the gyroscopic forces dropped
    reactions(q, dq, ddq)              (F, M), each (…, N, 3), base frame: force on body j from
                                       body j−1 and its moment about the pole O_j
    reactions_body(q, dq, ddq)         (F, M) in frame j
    reaction_split(q, dq, ddq)         (Q, F_r, M_r): driving component and reaction wrench, frame j

Each accepts one state (1-D arrays; scalars come back as floats) or a batch (a leading axis).
:func:`eval_extras` is what ``anadyn eval --energy --reactions`` adds to its JSON object.
"""
from __future__ import annotations

from functools import cached_property
from typing import Mapping

import numpy as np

from anadyn.codegen.numpy_backend import load_module, render

__all__ = ["ExtraEvaluator", "eval_extras"]


class ExtraEvaluator:
    """The energies, drive power and joint reactions of a sealed derivation as NumPy functions
    (module docstring), with the parameter vector p[] bound (defaults overridden by
    ``values``); ``extras``: an already built :class:`~anadyn.dynamics.extras.Extras` to
    print."""

    def __init__(self, dyn, values: Mapping[str, float] | None = None, extras=None):
        from anadyn.numeric.evaluate import parameter_vector

        self.dyn = dyn
        self.values, self.p = parameter_vector(dyn, values)
        self.N = dyn.N
        self._extras = extras

    @cached_property
    def extras(self):
        """The :class:`~anadyn.dynamics.extras.Extras` (built on first use)."""
        from anadyn.dynamics.extras import extras

        return self._extras if self._extras is not None else extras(self.dyn)

    @cached_property
    def module(self):
        """Every extra function, in one module (compiled on first use)."""
        from anadyn.dynamics.functions import extra_functions

        src = render(self.dyn, extra_functions(self.extras), title=self.dyn.model.title,
                     p_default=self.p)
        return load_module(src, "anadyn_extras_" + self.dyn.model.name.replace("-", "_"))

    @cached_property
    def _evaluator(self):
        from anadyn.numeric.evaluate import Evaluator

        return Evaluator(self.dyn, self.values)

    @staticmethod
    def _scalar(x):
        x = x[..., 0]
        return float(x) if x.ndim == 0 else x

    def Ek(self, q, dq):
        """E_k = Σ_j E_kj (= ½ q̇ᵀ H q̇), the kinetic energy."""
        return self._scalar(self.module.Ek(q, dq, self.p))

    def Ep(self, q):
        """E_p = −m_1 g·R_1 − g_1·**m**_1, the potential energy (zero at the base origin)."""
        return self._scalar(self.module.Ep(q, self.p))

    def Ek_bodies(self, q, dq):
        """E_kj of every body j, shape (…, N)."""
        return self.module.Ek_bodies(q, dq, self.p)

    def Ep_bodies(self, q):
        """E_pj = −m_oj g·r_Cj of every body j, shape (…, N)."""
        return self.module.Ep_bodies(q, self.p)

    def power(self, q, dq, ddq):
        """The drive power W_e = Σ_j Q_j q̇_j, Q of form 1."""
        return self._scalar(self.module.power(q, dq, ddq, self.p))

    def power_nogyro(self, q, dq, ddq):
        """The drive power with the gyroscopic forces dropped, W_e = q̇ᵀ H q̈ + ½ q̇ᵀ Ḣ q̇ + G·q̇
        (equal to :meth:`power`)."""
        return self._scalar(self.module.power_nogyro(q, dq, ddq, self.p))

    def reactions(self, q, dq, ddq):
        """(F, M), each (…, N, 3), base frame: F_j the force on body j from body j−1, M_j its
        moment about the pole O_j."""
        m = self.module
        return m.joint_F(q, dq, ddq, self.p), m.joint_M(q, dq, ddq, self.p)

    def reactions_body(self, q, dq, ddq):
        """(F, M) as :meth:`reactions`, in frame-j components."""
        m = self.module
        return m.joint_F_body(q, dq, ddq, self.p), m.joint_M_body(q, dq, ddq, self.p)

    def reaction_split(self, q, dq, ddq):
        """(Q, F_r, M_r): driving components (…, N) and reaction wrenches (…, N, 3), frame j."""
        m = self.module
        ev = self._evaluator
        # the links' driving components: τ less the drives' I_a q̈ + F(q̇)
        Q = ev.tau(q, dq, ddq) - self.dyn.model.numeric(self.values).Ia * np.asarray(ddq) \
            - ev.F(dq)
        return Q, m.joint_F_reaction(q, dq, ddq, self.p), m.joint_M_reaction(q, dq, ddq, self.p)


def eval_extras(dyn, values, q, dq, ddq, energy: bool, reactions: bool) -> dict:
    """The keys ``anadyn eval ROBOT … --json --energy --reactions`` adds to its JSON object.

    ``energy``: ``Ek`` (kinetic energy), ``Ep`` (potential energy, zero at the base origin,
    E_p = −Σ m_oi g·r_Ci), ``power`` (Σ Q_i q̇_i, Q = tau of the derived equations) and, for
    a model with friction, ``dissipated`` (Σ F_i q̇_i ≥ 0, the power friction takes);
    ``reactions``: a list, one per joint, of ``{"F": [fx, fy, fz], "M": [mx, my, mz]}`` — the
    force on body j from body j−1 and its moment about the pole O_j, base-frame components.
    ``values`` are parameter values (the model's defaults fill the rest); q, dq, ddq one state.
    """
    out: dict = {}
    if not (energy or reactions):
        return out
    ev = ExtraEvaluator(dyn, values)
    q, dq, ddq = (np.asarray(x, dtype=float).reshape(dyn.N) for x in (q, dq, ddq))
    if energy:
        out["Ek"] = float(ev.Ek(q, dq))
        out["Ep"] = float(ev.Ep(q))
        out["power"] = float(ev.power(q, dq, ddq))
        if dyn.model.has_friction:
            out["dissipated"] = float(ev._evaluator.F(dq) @ dq)
    if reactions:
        F, M = ev.reactions(q, dq, ddq)
        out["reactions"] = [{"F": [float(x) for x in F[j]], "M": [float(x) for x in M[j]]}
                            for j in range(dyn.N)]
    return out
