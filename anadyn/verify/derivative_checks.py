"""Checks of the tip kinematics and of the derivatives, each against an independent computation.

* T(q) ≡ the pose by the reference outward recursion (:func:`anadyn.numeric.reference.tip_pose`);
* J(q) q̇ ≡ the tip's twist by the recursion, J̇ q̇ + J q̈ ≡ its acceleration
  (:func:`~anadyn.numeric.reference.tip_motion`);
* ∂τ/∂q, ∂τ/∂q̇ ≡ central differences of the closed-form τ (step 1e-6, tolerance 1e-6); the
  same for ∂q̈/∂q, ∂q̈/∂q̇ of the closed-form q̈; H⁻¹ H = E;
* with ``pinocchio``: T, J, J̇ q̇ ≡ Pinocchio's frame placement, ``getFrameJacobian`` and
  ``getFrameJacobianTimeVariation`` (LOCAL_WORLD_ALIGNED), ∂τ ≡ ``computeRNEADerivatives``,
  ∂q̈ ≡ ``computeABADerivatives`` (the rigid-body terms and the armature; without friction,
  which Pinocchio does not model: those checks are made on models without friction only).

Coulomb friction makes τ jump at q̇_j = 0; the sampled velocities are kept away from zero
(|q̇_j| ≥ 0.1) so that a central difference does not straddle a jump.
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

from anadyn.numeric import reference as ref
from anadyn.numeric.evaluate import Evaluator
from anadyn.verify.checks import Check, random_states, rel_error

EPS = 1e-6
FD_TOL = 1e-6


def _states(N, n, seed):
    q, dq, ddq = random_states(N, n, seed)
    dq = np.where(np.abs(dq) < 0.1, np.copysign(0.1, dq) + dq, dq)
    return q, dq, ddq


def _central(f, x, k, *rest, first=True):
    """(f(x + ε e_k) − f(x − ε e_k)) / 2ε for a batch x (…, N); ``first``: x is the first
    argument, else the second."""
    e = np.zeros(x.shape[-1])
    e[k] = EPS
    if first:
        return (f(x + e, *rest) - f(x - e, *rest)) / (2 * EPS)
    return (f(rest[0], x + e, *rest[1:]) - f(rest[0], x - e, *rest[1:])) / (2 * EPS)


def kinematic_checks(dyn, values: Mapping[str, float] | None = None, n_states: int = 50,
                     seed: int = 0, pinocchio: bool = True, ev=None) -> list[Check]:
    """T, J, J̇ q̇ of the tip frame against the reference recursion (and Pinocchio)."""
    ev = Evaluator(dyn, values) if ev is None else ev
    nm = dyn.model.numeric(ev.values)
    q, dq, ddq = _states(dyn.N, n_states, seed + 1)
    T, J, Jd = ev.fk(q), ev.jacobian(q), ev.Jdot_dq(q, dq)
    r_T = np.array([ref.tip_pose(nm, x) for x in q])
    motion = [ref.tip_motion(nm, *s) for s in zip(q, dq, ddq)]
    twist = np.array([m[0] for m in motion])
    acc = np.array([m[1] for m in motion])
    # natural scales (a tip on the only joint's axis has no velocity at all): the rotation's
    # entries, |J| |q̇| and |J| (|q̇|² + |q̈|)
    s_v = max(np.abs(J).max(), 1.0) * np.abs(dq).max()
    s_a = max(np.abs(J).max(), 1.0) * (np.abs(dq).max() ** 2 + np.abs(ddq).max())
    out = [Check("fk = reference pose", rel_error(T, r_T, 1.0)),
           Check("J dq = tip velocity (recursion)",
                 rel_error(np.einsum("bij,bj->bi", J, dq), twist, s_v)),
           Check("Jdot dq + J ddq = tip acceleration (recursion)",
                 rel_error(Jd + np.einsum("bij,bj->bi", J, ddq), acc, s_a))]
    if pinocchio:
        try:
            from anadyn.verify.pinocchio_model import add_tip_frame, build_pinocchio, pin_tip
            pm, _ = build_pinocchio(nm)
        except ImportError:
            return out + [Check("Pinocchio kinematics", 0.0, detail="skipped: pin is not "
                                                                     "installed")]
        fid = add_tip_frame(pm, nm)
        pd = pm.createData()
        p = [pin_tip(pm, pd, fid, x, v) for x, v in zip(q, dq)]
        out += [Check("fk = Pinocchio frame placement",
                      rel_error(T, np.array([x[0] for x in p]), 1.0)),
                Check("J = Pinocchio getFrameJacobian",
                      rel_error(J, np.array([x[1] for x in p]), 1.0)),
                Check("Jdot dq = Pinocchio", rel_error(Jd, np.array([x[2] for x in p]), s_a))]
    return out


def derivative_checks(dyn, values: Mapping[str, float] | None = None, n_states: int = 20,
                      seed: int = 0, pinocchio: bool = True, ev=None) -> list[Check]:
    """∂τ and ∂q̈ in closed form against central differences (and Pinocchio)."""
    ev = Evaluator(dyn, values) if ev is None else ev
    N = dyn.N
    q, dq, ddq = _states(N, n_states, seed + 2)
    A, B = ev.tau_derivatives(q, dq, ddq)
    nA = np.stack([_central(lambda x, v, a: ev.tau(x, v, a), q, k, dq, ddq)
                   for k in range(N)], axis=-1)
    nB = np.stack([_central(lambda x, v, a: ev.tau(x, v, a), dq, k, q, ddq, first=False)
                   for k in range(N)], axis=-1)
    Q = ev.tau(q, dq, ddq)
    X, Y, Hi = ev.fd_derivatives(q, dq, Q)
    nX = np.stack([_central(lambda x, v, u: ev.fd(x, v, u), q, k, dq, Q)
                   for k in range(N)], axis=-1)
    nY = np.stack([_central(lambda x, v, u: ev.fd(x, v, u), dq, k, q, Q, first=False)
                   for k in range(N)], axis=-1)
    H = ev.H(q)
    eye = np.broadcast_to(np.eye(N), H.shape)
    # natural scales, for derivatives that vanish identically (∂τ/∂q̇ of one joint)
    sH, sHi = np.abs(H).max(), np.abs(Hi).max()
    fA = sH * (np.abs(ddq).max() + np.abs(dq).max() ** 2) + np.abs(ev.G(q)).max()
    fB = sH * np.abs(dq).max()
    out = [Check("dtau/dq = finite differences", rel_error(A, nA, fA), tol=FD_TOL),
           Check("dtau/ddq = finite differences", rel_error(B, nB, fB), tol=FD_TOL),
           Check("dddq/dq = finite differences", rel_error(X, nX, sHi * fA), tol=FD_TOL),
           Check("dddq/ddq = finite differences", rel_error(Y, nY, sHi * fB), tol=FD_TOL),
           Check("Hinv H = E", rel_error(np.einsum("bij,bjk->bik", Hi, H), eye))]
    if pinocchio and not dyn.model.has_friction:
        try:
            from anadyn.verify.pinocchio_model import (build_pinocchio, pin_aba_derivatives,
                                                       pin_rnea_derivatives)
            pm, pd = build_pinocchio(dyn.model.numeric(ev.values))
        except ImportError:
            return out + [Check("Pinocchio derivatives", 0.0,
                                detail="skipped: pin is not installed")]
        r = [pin_rnea_derivatives(pm, pd, *s) for s in zip(q, dq, ddq)]
        a = [pin_aba_derivatives(pm, pd, *s) for s in zip(q, dq, Q)]
        out += [Check("dtau/dq = Pinocchio", rel_error(A, np.array([x[0] for x in r]), fA)),
                Check("dtau/ddq = Pinocchio", rel_error(B, np.array([x[1] for x in r]), fB)),
                Check("dddq/dq = Pinocchio", rel_error(X, np.array([x[0] for x in a]), sHi * fA)),
                Check("dddq/ddq = Pinocchio",
                      rel_error(Y, np.array([x[1] for x in a]), sHi * fB)),
                Check("Hinv = Pinocchio Minv", rel_error(Hi, np.array([x[2] for x in a])))]
    return out


__all__ = ["kinematic_checks", "derivative_checks"]
