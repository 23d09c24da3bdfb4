"""Numeric checks of a derivation at random states, against independent computations.

* the derived τ, H, h (forms 2 and 3) and G against anadyn's own recursive Newton–Euler
  (:mod:`anadyn.numeric.reference`, written in the base frame from first principles) and, when
  the ``pin`` package is installed, against Pinocchio on the same robot;
* H symmetric positive definite;  Σ g_i q̇_i = 0;  Ḣ − 2C skew-symmetric (Ḣ by a five-point
  difference of H along q̇).

Errors are relative to the size of the compared quantity over all sampled states.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from anadyn.numeric import reference as ref
from anadyn.numeric.evaluate import Evaluator

TOL = 1e-9


@dataclass
class Check:
    """One numeric check: its name, the error found (relative, :func:`rel_error`), the tolerance
    it must stay within and a detail for the report."""

    name: str
    error: float
    tol: float = TOL
    detail: str = ""

    @property
    def ok(self) -> bool:
        """Whether error ≤ tol."""
        return bool(self.error <= self.tol)


def rel_error(a, b, floor: float = 0.0) -> float:
    """max |a − b| over max(|a|, |b|, floor): relative to the size of the compared quantity.

    ``floor`` is the natural scale of the dynamics for quantities that may vanish identically
    (h of a single joint, G of a horizontal arm), where a relative error would compare noise.
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = max(np.abs(b).max(initial=0.0), np.abs(a).max(initial=0.0), floor)
    return float(np.abs(a - b).max(initial=0.0) / scale) if scale > 0 else 0.0


def random_states(N: int, n: int, seed: int = 0):
    """``n`` random states (q, q̇, q̈), each an (n, N) array: q uniform on [−π, π], q̇ ~ N(0,
    1.5²), q̈ ~ N(0, 3²), from a generator seeded with ``seed``."""
    rng = np.random.default_rng(seed)
    return (rng.uniform(-np.pi, np.pi, (n, N)), rng.normal(0, 1.5, (n, N)),
            rng.normal(0, 3.0, (n, N)))


def numeric_checks(dyn, values: Mapping[str, float] | None = None, n_states: int = 100,
                   seed: int = 0, pinocchio: bool = True, ev=None) -> list[Check]:
    """The identities of the module docstring at ``n_states`` random states, the derived
    equations evaluated by :class:`~anadyn.numeric.evaluate.Evaluator` (parameters: the
    model's defaults over ``values``; ``ev`` an evaluator the caller already has):

    * τ, H, h (forms 2 and 3) and G ≡ anadyn's reference recursive Newton–Euler (the armature
      in both; τ's friction F(q̇) ≡ its closed form
      :func:`~anadyn.numeric.reference.friction_forces`);
    * τ = H(q) q̈ + h(q, q̇) + G(q) + F(q̇);  H = Hᵀ;  H positive definite (smallest eigenvalue > 0);
    * Σ_j g_j q̇_j = 0 for the gyroscopic forces of form 3;
    * Ḣ − 2C skew-symmetric (Ḣ along q̇ by a five-point difference, tolerance 1e-7);
    * with ``pinocchio``, the checks of :func:`pinocchio_checks`."""
    ev = Evaluator(dyn, values) if ev is None else ev
    nm = dyn.model.numeric(ev.values)
    N = dyn.N
    q, dq, ddq = random_states(N, n_states, seed)
    tau, H, h, h3, G = ev.tau(q, dq, ddq), ev.H(q), ev.h(q, dq), ev.h3(q, dq), ev.G(q)
    F = ev.F(dq)
    r_F = np.array([ref.friction_forces(nm, v) for v in dq])
    r_tau = np.array([ref.rnea(nm, *s) for s in zip(q, dq, ddq)]) + r_F
    r_H = np.array([ref.mass_matrix(nm, x) for x in q])
    r_h = np.array([ref.bias(nm, x, v) for x, v in zip(q, dq)])
    r_G = np.array([ref.gravity_forces(nm, x) for x in q])
    # natural scales: inertial forces at the sampled velocities, and all of τ
    s_h = np.abs(r_H).max() * np.abs(dq).max() ** 2
    s_tau = np.abs(r_tau).max()
    out = [
        Check("tau = reference RNEA", rel_error(tau, r_tau)),
        Check("H = reference", rel_error(H, r_H)),
        Check("h (form 2) = reference", rel_error(h, r_h, s_h)),
        Check("h (form 3) = reference", rel_error(h3, r_h, s_h)),
        Check("G = reference", rel_error(G, r_G, s_tau)),
        Check("tau = H ddq + h + G + F",
              rel_error(tau, np.einsum("bjk,bk->bj", H, ddq) + h + G + F)),
        Check("H symmetric", rel_error(H, np.swapaxes(H, -1, -2))),
    ]
    if dyn.model.has_friction:
        out.append(Check("F = closed form", rel_error(F, r_F, s_tau),
                         detail="F_j = Fv_j dq_j + Fc+_j if dq_j > 0, - Fc-_j if dq_j < 0"))
    lam = np.linalg.eigvalsh(H).min(axis=-1)
    out.append(Check("H positive definite", 0.0 if lam.min() > 0 else 1.0, tol=0.0,
                     detail=f"smallest eigenvalue {lam.min():.3g}"))
    gy = ev.gyro(q, dq)
    power = np.einsum("bj,bj->b", gy, dq)
    scale = max(np.abs(gy).max(), s_h) * np.abs(dq).max()
    out.append(Check("gyroscopic power zero", float(np.abs(power).max() / scale)))
    # Ḣ along q̇ by a five-point difference (error O(ε⁴))
    eps = 1e-3
    Hd = (-ev.H(q + 2 * eps * dq) + 8 * ev.H(q + eps * dq) - 8 * ev.H(q - eps * dq)
          + ev.H(q - 2 * eps * dq)) / (12 * eps)
    C = ev.C(q, dq)
    skew = Hd - 2 * C
    sym_part = np.abs(skew + np.swapaxes(skew, -1, -2)).max()
    s_c = max(np.abs(Hd).max(), np.abs(C).max(), np.abs(r_H).max() * np.abs(dq).max())
    out.append(Check("Hdot - 2C skew", float(sym_part / s_c), tol=1e-7,
                     detail="Hdot by a five-point difference"))
    if pinocchio:
        out += pinocchio_checks(nm, q, dq, ddq, tau - F, H, h, G, s_h, s_tau)
    return out


def pinocchio_checks(nm, q, dq, ddq, tau, H, h, G, s_h=0.0, s_tau=0.0) -> list[Check]:
    """τ ≡ Pinocchio's rnea, H ≡ crba, h ≡ nle − g, G ≡ computeGeneralizedGravity on the same
    numeric model ``nm`` (the armature as ``model.armature``) at the states (q, q̇, q̈); ``tau``
    without the friction, which Pinocchio does not model — errors relative as in
    :func:`numeric_checks` (``s_h``, ``s_tau`` the floors of h and G); one skipped check when
    ``pin`` is not installed."""
    try:
        from anadyn.verify.pinocchio_model import (build_pinocchio, pin_crba, pin_gravity,
                                                   pin_nle, pin_rnea)
        pm, pd = build_pinocchio(nm)
    except ImportError:
        return [Check("Pinocchio", 0.0, detail="skipped: pin is not installed")]
    p_tau = np.array([pin_rnea(pm, pd, *s) for s in zip(q, dq, ddq)])
    p_H = np.array([pin_crba(pm, pd, x) for x in q])
    p_G = np.array([pin_gravity(pm, pd, x) for x in q])
    p_h = np.array([pin_nle(pm, pd, x, v) for x, v in zip(q, dq)]) - p_G
    return [Check("tau = Pinocchio rnea", rel_error(tau, p_tau)),
            Check("H = Pinocchio crba", rel_error(H, p_H)),
            Check("h = Pinocchio nle - g", rel_error(h, p_h, s_h)),
            Check("G = Pinocchio", rel_error(G, p_G, s_tau))]
