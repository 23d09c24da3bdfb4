"""Checks of the energy, the drive power and the joint reactions (numeric and symbolic).

* :func:`energy_flow_check` — the energy balance of the second paper, W_e = W_k + W_p (+ the
  friction's dissipation Σ F_j q̇_j for a model with friction): along a
  smooth prescribed motion q(t) (a sum of sines per joint), the drive power Σ Q_j q̇_j of the
  derived equations equals d(E_k + E_p)/dt + Σ F_j q̇_j, the derivative taken of the closed-form
  energies (E_k with the rotors' ½ I_a,j q̇_j², so that E_k = ½ q̇ᵀ H q̇) by
  an eighth-order central difference in time.  Reported: the worst relative residual over the
  samples.  The two sides come from different derivations (the force recursion for Q, the
  kinematics for E), so the check tests both.
* :func:`subsystem_energy_checks` — the same balance on every part of the mechanism, one check
  per joint j: the bodies j..N are driven by the wrench (F_j, M_j) body j−1 exerts on body j
  (:mod:`anadyn.dynamics.reactions`, moment about the pole O_j) and by the drives of the joints
  inside them, k > j (the drive k acts between bodies k−1 and k, both inside: its torque does
  work Q_k q̇_k on the relative motion, and its rotor and friction are inside too).  So, with
  E_kj the kinetic energy of body j and of its rotor ½ I_a,j q̇_j² (rotor j turns with joint j,
  between bodies j−1 and j, and belongs to the subsystem of joint j−1):

      F_j·v_Oj + M_j·ω_j + Σ_{k>j} Q_k q̇_k
          = d/dt [Σ_{i≥j} (E_ki + E_pi) − ½ I_a,j q̇_j²] + Σ_{k>j} F_k(q̇_k) q̇_k,

  v_Oj and ω_j the velocity of body j's point O_j and its angular velocity (base frame, from
  the reference kinematics, :func:`anadyn.numeric.reference.kinematics`; F_j, M_j in base
  components from the derived reactions).  For j = 1 the wrench's power is the links' part of
  Q_1 q̇_1 and the check is the whole balance less joint 1's rotor and friction.
* :func:`extra_checks` — at random states: E_k = ½ q̇ᵀ H q̇ and = the reference; E_k in observer
  components = E_k in body components; E_p = the reference and = Σ_j E_pj; the power with the
  gyroscopic forces dropped = Σ Q_j q̇_j; the joint wrenches = the reference Newton–Euler and
  Pinocchio (``data.f``); the driving component of each wrench = τ_j; the reaction wrench does
  no work on the joint's motion; and the energy flow.
* :func:`energy_proofs` — identities on every configuration (normal forms, as in
  :mod:`anadyn.verify.proofs`): E_k ≡ ½ q̇ᵀ H q̇, G_j ≡ ∂E_p/∂q_j, E_p ≡ Σ_j E_pj and the two
  power formulas.
"""
from __future__ import annotations

from typing import Mapping

import numpy as np
import symengine as se

from anadyn.numeric import reference as ref
from anadyn.numeric.evaluate import Evaluator
from anadyn.numeric.extras import ExtraEvaluator
from anadyn.symbolic.ops import cost
from anadyn.verify.checks import Check, random_states, rel_error

__all__ = ["energy_flow_check", "energy_flow", "energy_balance", "extra_checks", "energy_proofs",
           "prescribed_motion", "subsystem_energy_balance", "subsystem_energy_checks",
           "ENERGY_FLOW_TOL"]

ENERGY_FLOW_TOL = 1e-8
# first derivative, central differences of order 8 (offsets −4..4)
_D1 = np.array([1 / 280, -4 / 105, 1 / 5, -4 / 5, 0.0, 4 / 5, -1 / 5, 4 / 105, -1 / 280])


def prescribed_motion(N: int, seed: int = 0, n_harmonics: int = 3):
    """A smooth motion q(t) = q0 + Σ_k a_k sin(Ω_k t + φ_k) per joint; returns a function
    t ↦ (q, q̇, q̈) for an array of times t (arrays of shape (len(t), N))."""
    rng = np.random.default_rng(seed)
    q0 = rng.uniform(-np.pi, np.pi, N)
    a = rng.uniform(0.2, 1.0, (n_harmonics, N))
    w = rng.uniform(0.5, 3.0, (n_harmonics, N))
    ph = rng.uniform(0, 2 * np.pi, (n_harmonics, N))

    def motion(t):
        t = np.asarray(t, dtype=float)[..., None, None]
        arg = w * t + ph
        q = q0 + (a * np.sin(arg)).sum(-2)
        dq = (a * w * np.cos(arg)).sum(-2)
        ddq = -(a * w * w * np.sin(arg)).sum(-2)
        return q, dq, ddq

    return motion


def energy_flow(dyn, values: Mapping[str, float] | None = None, n_samples: int = 200,
                seed: int = 0, duration: float = 4.0, step: float = 2e-3, ev=None):
    """(t, W_e, dE/dt + P_f) along :func:`prescribed_motion` (arrays of n_samples): the drive
    power and what it must equal, the rate of the energy plus the power P_f = Σ F_j q̇_j the
    friction dissipates (zero without friction; :func:`energy_balance` gives the parts)."""
    t, W, dE, Pf = energy_balance(dyn, values, n_samples, seed, duration, step, ev)
    return t, W, dE + Pf


def energy_balance(dyn, values: Mapping[str, float] | None = None, n_samples: int = 200,
                   seed: int = 0, duration: float = 4.0, step: float = 2e-3, ev=None):
    """(t, W_e, dE/dt, P_f) along :func:`prescribed_motion`: W_e = Σ Q_j q̇_j of the derived
    τ, dE/dt of the closed-form E_k + E_p (the rotors' ½ I_a q̇² in E_k) by an eighth-order
    central difference, and P_f = Σ_j F_j(q̇_j) q̇_j of the derived friction F (program ``F``);
    W_e = dE/dt + P_f."""
    ev = ev or ExtraEvaluator(dyn, values)
    motion = prescribed_motion(dyn.N, seed)
    t = np.linspace(0.0, duration, n_samples)
    q, dq, ddq = motion(t)
    W = ev.power(q, dq, ddq)
    offs = np.arange(-4, 5) * step
    tt = (t[:, None] + offs[None, :]).reshape(-1)
    qq, vv, _ = motion(tt)
    E = (ev.Ek(qq, vv) + ev.Ep(qq)).reshape(n_samples, 9)
    dE = E @ _D1 / step
    Pf = np.einsum("bj,bj->b", ev._evaluator.F(dq), dq) if dyn.model.has_friction \
        else np.zeros(n_samples)
    return t, np.asarray(W), dE, Pf


def energy_flow_check(dyn, values: Mapping[str, float] | None = None, n_samples: int = 200,
                      seed: int = 0, duration: float = 4.0, ev=None) -> Check:
    """W_e = dE_k/dt + dE_p/dt + P_f along a prescribed motion (P_f = Σ F_j q̇_j the friction's
    dissipation, 0 without friction); the worst relative residual max |W_e − dE/dt − P_f| /
    max(|W_e|, |dE/dt + P_f|) over ``n_samples`` instants of ``duration`` s; the detail reports
    the dissipated power."""
    ev = ev or ExtraEvaluator(dyn, values)
    t, W, dE, Pf = energy_balance(dyn, values, n_samples, seed, duration, ev=ev)
    detail = f"{n_samples} instants of a prescribed motion, dE/dt by 8th-order differences"
    if not dyn.model.has_friction:
        return Check("energy flow: power = dEk/dt + dEp/dt", rel_error(W, dE),
                     tol=ENERGY_FLOW_TOL, detail=detail)
    return Check("energy flow: power = dEk/dt + dEp/dt + friction", rel_error(W, dE + Pf),
                 tol=ENERGY_FLOW_TOL, detail=detail + f"; friction dissipates up to "
                 f"{Pf.max():.4g} W (mean {Pf.mean():.4g} W, never negative: {Pf.min() >= 0})")


def subsystem_energy_balance(dyn, values: Mapping[str, float] | None = None,
                             n_samples: int = 200, seed: int = 0, duration: float = 4.0,
                             step: float = 2e-3, ev=None):
    """(t, P_in, dE_f): arrays (n_samples, N) along :func:`prescribed_motion`; column j (0-based)
    is, for the subsystem of bodies j+1..N, the power entering it F_j·v_Oj + M_j·ω_j +
    Σ_{k>j} Q_k q̇_k and what it must equal, d/dt [Σ_{i≥j} (E_ki + E_pi) − ½ I_a,j q̇_j²]
    + Σ_{k>j} F_k q̇_k (the module docstring; dE/dt by an eighth-order central difference)."""
    ev = ev or ExtraEvaluator(dyn, values)
    nm = dyn.model.numeric(ev.values)
    N = dyn.N
    motion = prescribed_motion(N, seed)
    t = np.linspace(0.0, duration, n_samples)
    q, dq, ddq = motion(t)
    F, M = ev.reactions(q, dq, ddq)
    kin = [ref.kinematics(nm, *x) for x in zip(q, dq, ddq)]
    v = np.array([k.v for k in kin])
    om = np.array([k.omega for k in kin])
    P_wrench = np.einsum("bjk,bjk->bj", F, v) + np.einsum("bjk,bjk->bj", M, om)
    tau = ev._evaluator.tau(q, dq, ddq)
    Ff = ev._evaluator.F(dq) if dyn.model.has_friction else np.zeros_like(dq)

    def after(x):                 # Σ_{k>j} x_k, column j
        c = np.cumsum(x[:, ::-1], axis=1)[:, ::-1]
        return np.concatenate([c[:, 1:], np.zeros((len(x), 1))], axis=1)

    P_in = P_wrench + after(tau * dq)
    offs = np.arange(-4, 5) * step
    tt = (t[:, None] + offs[None, :]).reshape(-1)
    qq, vv, _ = motion(tt)
    Eb = ev.Ek_bodies(qq, vv) + ev.Ep_bodies(qq)
    Esub = np.cumsum(Eb[:, ::-1], axis=1)[:, ::-1] - 0.5 * nm.Ia * vv**2   # Σ_{i≥j} − rotor j
    dE = np.einsum("bsj,s->bj", Esub.reshape(n_samples, 9, N), _D1) / step
    return t, P_in, dE + after(Ff * dq)


def subsystem_energy_checks(dyn, values: Mapping[str, float] | None = None,
                            n_samples: int = 200, seed: int = 0, duration: float = 4.0,
                            ev=None) -> list[Check]:
    """One check per joint j: the energy balance of the bodies j..N (module docstring), the
    worst relative residual over ``n_samples`` instants, scaled by max |power| of that j."""
    t, P, R = subsystem_energy_balance(dyn, values, n_samples, seed, duration, ev=ev)
    out = []
    for j in range(dyn.N):
        scale = max(np.abs(P[:, j]).max(), np.abs(R[:, j]).max(), 1e-300)
        out.append(Check(f"energy flow into bodies {j + 1}..{dyn.N}",
                         float(np.abs(P[:, j] - R[:, j]).max() / scale), tol=ENERGY_FLOW_TOL,
                         detail=f"F{j + 1}.v + M{j + 1}.w + drives inside = dE/dt + friction "
                         f"inside; {n_samples} instants, power up to {scale:.4g} W"))
    return out


def extra_checks(dyn, values: Mapping[str, float] | None = None, n_states: int = 100,
                 seed: int = 0, pinocchio: bool = True, extras=None, ev=None) -> list[Check]:
    """The energy, power and reaction checks of the module docstring, at random states
    (``extras``: the :class:`~anadyn.dynamics.extras.Extras` if the caller has built them)."""
    ev = Evaluator(dyn, values) if ev is None else ev
    ex = ExtraEvaluator(dyn, ev.values, extras)
    nm = dyn.model.numeric(ev.values)
    N = dyn.N
    q, dq, ddq = random_states(N, n_states, seed)
    H = ev.H(q)
    tau = ev.tau(q, dq, ddq)
    Ek = ex.Ek(q, dq)
    Ep = ex.Ep(q)
    r_Ek = np.array([ref.kinetic_energy(nm, x, v) for x, v in zip(q, dq)])
    r_Ep = np.array([ref.potential_energy(nm, x) for x in q])
    out = [
        Check("Ek = 1/2 dq.H.dq", rel_error(Ek, 0.5 * np.einsum("bj,bjk,bk->b", dq, H, dq))),
        Check("Ek = reference", rel_error(Ek, r_Ek)),
        Check("Ek observer form = body form", rel_error(_observer_Ek(dyn, ex.values, q, dq), Ek)),
        Check("Ep = reference", rel_error(Ep, r_Ep, np.abs(r_Ep).max() + _ep_scale(nm))),
        Check("Ep = sum of bodies", rel_error(Ep, ex.Ep_bodies(q).sum(-1), _ep_scale(nm))),
    ]
    W, W0 = ex.power(q, dq, ddq), ex.power_nogyro(q, dq, ddq)
    out += [Check("power = sum tau_j dq_j", rel_error(W, np.einsum("bj,bj->b", tau, dq))),
            Check("power = power without gyroscopic forces", rel_error(W0, W))]
    F, M = ex.reactions(q, dq, ddq)
    rF, rM = zip(*(ref.joint_wrenches(nm, *s) for s in zip(q, dq, ddq)))
    rF, rM = np.array(rF), np.array(rM)
    s_w = max(np.abs(rF).max(), np.abs(rM).max())
    out += [Check("reactions F = reference", rel_error(F, rF, s_w)),
            Check("reactions M = reference", rel_error(M, rM, s_w))]
    Fb, Mb = ex.reactions_body(q, dq, ddq)
    axis, rho = nm.axis, nm.rho
    rot = nm.rotates.astype(float)
    drive = (rot * np.einsum("jk,bjk->bj", axis, Mb) + rho * np.einsum("jk,bjk->bj", axis, Fb))
    links_tau = tau - nm.Ia * ddq - ev.F(dq)        # τ less the drives' I_a q̈ + F(q̇)
    out.append(Check("driving component = tau", rel_error(drive, links_tau, s_w)))
    _, Fr, Mr = ex.reaction_split(q, dq, ddq)
    work = rot * np.einsum("jk,bjk->bj", axis, Mr) + rho * np.einsum("jk,bjk->bj", axis, Fr)
    out.append(Check("reaction wrench does no work", float(np.abs(work).max() / s_w)))
    if pinocchio:
        try:
            from anadyn.verify.pinocchio_model import build_pinocchio, pin_joint_wrenches
            pm, pd = build_pinocchio(nm)
        except ImportError:
            out.append(Check("Pinocchio reactions", 0.0, detail="skipped: pin is not installed"))
        else:
            pF, pM = zip(*(pin_joint_wrenches(pm, pd, *s) for s in zip(q, dq, ddq)))
            out += [Check("reactions F = Pinocchio data.f", rel_error(F, np.array(pF), s_w)),
                    Check("reactions M = Pinocchio data.f", rel_error(M, np.array(pM), s_w))]
    out.append(energy_flow_check(dyn, ev.values, seed=seed, ev=ex))
    out += subsystem_energy_checks(dyn, ev.values, seed=seed, ev=ex)
    return out


def _ep_scale(nm) -> float:
    """m g ℓ: the natural size of E_p (it may vanish, e.g. a horizontal arm)."""
    ell = max(1e-3, float(np.abs(nm.offset).sum() + np.abs(nm.com).sum()))
    return float(nm.mass.sum() * np.linalg.norm(nm.gravity) * ell)


def _observer_Ek(dyn, values, q, dq):
    """E_k from the observer-frame (paper 2) definitions, compiled on their own."""
    from anadyn.dynamics.functions import Function
    from anadyn.codegen.numpy_backend import load_module, render
    from anadyn.dynamics.energy import energy

    en = energy(dyn, "base")
    p = np.array([values[str(s)] for s in dyn.params], dtype=float)
    mod = load_module(render(dyn, [Function("Ek", ("q", "dq"), (en.Ek,), (1,), defs=en.defs)],
                             title="observer-frame kinetic energy", p_default=p))
    return mod.Ek(q, dq, p)[..., 0]


def energy_proofs(dyn, max_terms: int = 20000, max_size: int = 150_000, ex=None):
    """Symbolic proofs (:class:`anadyn.verify.proofs.Proof`) of the energy identities.

    A proof whose written-out form would exceed ``max_size`` operations (counted as a tree,
    before expanding) or ``max_terms`` terms is reported as skipped; the numeric checks of
    :func:`extra_checks` cover those robots.
    """
    from anadyn.dynamics.extras import extras
    from anadyn.verify.proofs import Proof, Prover

    ex = extras(dyn) if ex is None else ex
    pr = Prover(dyn, max_terms=max_terms, defs=ex.defs)
    N, dq = dyn.N, dyn.dq
    trig = {x for p in dyn.frames.pairs for x in p}
    memo: dict = {}

    def size(e) -> int:
        total = cost(e)
        for s in se.sympify(e).free_symbols:
            d = ex.defs.get(s)
            if d is None or s in trig:
                continue
            if s not in memo:
                memo[s] = min(size(d.expr), max_size + 1)
            total += memo[s]
            if total > max_size:
                break
        return total

    def run(name, items):
        items = list(items)
        if any(size(e) > max_size for _, e in items):
            return Proof(name, status="skipped", detail="written-out form too large",
                         items=len(items))
        return pr._run(name, items)

    en = ex.energy
    quad = se.Add(*[dyn.H[j][k] * dq[j] * dq[k] for j in range(N) for k in range(N)]) / 2
    out = [run("Ek = 1/2 dq.H.dq", [("Ek", en.Ek - quad)])]
    # G_j ≡ ∂E_p/∂q_j, written out only when E_p is small
    if size(en.Ep) <= max_size:
        out.append(pr._run("G = dEp/dq", ((f"G{l + 1}", dyn.G[l] - pr.dq(en.Ep, l))
                                          for l in range(N))))
    else:
        out.append(Proof("G = dEp/dq", status="skipped", detail="written-out form too large"))
    out.append(run("Ep = sum of bodies", [("Ep", en.Ep - en.Ep_sum)]))
    pw = ex.power
    out.append(run("power = power without gyroscopic forces", [("W", pw.full - pw.nogyro)]))
    return out
