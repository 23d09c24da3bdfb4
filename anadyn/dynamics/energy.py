"""Kinetic and potential energy in closed form, and the drive power (papers 1 and 2).

**Kinetic energy of body j** about its pole P = O_j, which moves and in general is not the mass
centre C_j (König's theorem written for a moving pole, *with* the cross term that the second
paper's eq. (39) drops):

    E_kj = ½ m_oj v_P² + m_oj v_P·(ω × PC) + E_kj^rot
    E_kj^rot = ½ ωᵀ I_P ω
             = ½ (J^x ω_x² + J^y ω_y² + J^z ω_z²) − J^yz ω_y ω_z − J^xz ω_x ω_z − J^xy ω_x ω_y

(paper 2, eqs. 30 and 39), where ω_x, ω_y, ω_z are the components of the body's angular velocity
along the **observer's** (base) axes, J^x, J^y, J^z the current polar (axial) moments of inertia
about the axes through P parallel to the observer's axes and J^xy, J^xz, J^yz the current
centrifugal moments ∫(x − x_P)(y − y_P) dm, …: the current tensor about P in observer axes is
A_j I_j A_jᵀ (I_j the constant tensor of the model, frame j; A_j = D_1⋯D_j), with the paper's sign
J^xy = −(A_j I_j A_jᵀ)_xy.  The polar moments and the products change as the body turns.
m_oj PC = A_j m_cj c_j is the body's first moment (base frame).  The observer-frame components
come from the base-frame recursions (a_j⁰ = A_{j−1} a_j, R_j⁰ = A_{j−1} R_j, ω_0 = v_0 = 0)

    ω_j⁰ = ω_{j−1}⁰ + σ_j q̇_j a_j⁰                       (σ_j = 1 for a rotating joint)
    v_j⁰ = v_{j−1}⁰ + ω_{j−1}⁰ × R_j⁰ + ρ_j q̇_j a_j⁰

``frame="body"`` writes the same energy in body-frame components instead: the quasi-velocities
ω_j^ξ of the equations of motion, the constant tensor I_j, and v_j = D_jᵀ (v_{j−1} + ω_{j−1} ×
R_j + ρ_j q̇_j a_j) — the cheaper form, used as a cross-check.  The total is E_k = Σ_j E_kj
(= ½ q̇ᵀ H q̇).  A joint's armature adds its rotor's ½ I_a,j q̇_j² to E_kj (the body the joint
drives), consistent with H_jj holding I_a,j (:mod:`anadyn.dynamics.drives`).

**Potential energy** in the gravity field g, zero at the base origin O:

    E_pj = −m_oj g·r_Cj = −m_oj Σ_{k≤j} g_{k−1}·R_k − g_j·(m_cj c_j)

(g_k: g in frame-k components, i.e. the paper's direction cosines ξ_k^η times g), and the total
through the bold moment of the whole chain about O_1 (eq. 1.23) in two products:

    E_p = Σ_j E_pj = −m_1 g·R_1 − g_1·**m**_1,      G_j = ∂E_p/∂q_j.

**Drive power.**  W_e = Σ_j Q_j q̇_j with Q_j of form 1.  Because the gyroscopic forces of
form 3 do no work (Σ_j g_j q̇_j ≡ 0; paper 1, §5), the same power is

    W_e = Σ_j q̇_j (Σ_k H_jk q̈_k + G_j) + Σ_j q̇_j (h_j − g_j)
        = q̇ᵀ H q̈ + ½ q̇ᵀ Ḣ q̇ + G·q̇ + F·q̇  = dE_k/dt + dE_p/dt + F·q̇,

which :func:`drive_power` writes as the "formula with the gyroscopic forces dropped", the
velocity part collected into the cubic monomials q̇_a q̇_b q̇_c (a ≤ b ≤ c, coefficient π_abc
the sum of the power-carrying coefficients of h − g that make it) and nested by first index:

    W_e = Σ_a q̇_a [ G_a + F_a + Σ_k H_ak q̈_k + Σ_{b≥a} q̇_b Σ_{c≥b} π_abc q̇_c ]
(F·q̇ the power the joints' friction dissipates, zero without friction).

The gyroscopic forces drop out of the collected coefficients by themselves (their own cubic
coefficients sum to zero identically); :func:`closure_ops` counts what each formula costs.
"""
from __future__ import annotations

from dataclasses import dataclass

import symengine as se

from anadyn.dynamics.reactions import base_rotations
from anadyn.kinematics.quasi import forward
from anadyn.symbolic.algebra import PlainAlgebra, _cross, _dot, _mat, _matT
from anadyn.symbolic.defs import PARAM
from anadyn.symbolic.ops import Ops, count_ops

__all__ = ["BodyEnergy", "Energy", "Power", "energy", "drive_power", "closure_ops"]

HALF = se.Rational(1, 2)
ZERO = se.Integer(0)


@dataclass(frozen=True)
class BodyEnergy:
    """Body j (1-based): the pieces of its kinetic and potential energy (module docstring)."""

    j: int
    omega: tuple           # ω_j (base components for frame="base", quasi-velocities for "body")
    v: tuple               # velocity of the pole O_j, same components
    s: tuple               # first moment m_oj·O_jC_j, same components
    J: tuple               # (J^x, J^y, J^z, J^xy, J^xz, J^yz) about O_j, paper's sign
    translational: se.Basic   # ½ m_oj v_P²
    cross: se.Basic           # m_oj v_P·(ω × PC)
    rotational: se.Basic      # ½ ωᵀ I_P ω
    T: se.Basic               # E_kj (a named definition "Ek<j>")
    V: se.Basic               # E_pj (a named definition "Ep<j>")


@dataclass(frozen=True)
class Energy:
    """The kinetic and potential energy in closed form (module docstring): per body (``bodies``),
    E_k = Σ_j E_kj, E_p = −m_1 g·R_1 − g_1·**m**_1 and E_p summed body by body (the same value),
    in base-frame (observer) or body-frame components as ``frame`` says."""

    frame: str             # "base" (observer-frame components, paper 2) or "body"
    bodies: tuple          # BodyEnergy per body
    Ek: se.Basic           # Σ_j E_kj
    Ep: se.Basic           # −m_1 g·R_1 − g_1·**m**_1
    Ep_sum: se.Basic       # Σ_j E_pj (the same number, body by body)
    defs: object = None    # the layer of definitions the energies are named in


@dataclass(frozen=True)
class Power:
    """W_e = Σ Q_j q̇_j two ways (module docstring); ``cubic[(a, b, c)]`` the coefficient of
    q̇_a q̇_b q̇_c (0-based, a ≤ b ≤ c) in ½ q̇ᵀ Ḣ q̇."""

    full: se.Basic         # Σ_j Q_j q̇_j, Q_j of form 1
    nogyro: se.Basic       # Σ_a q̇_a [G_a + Σ_k H_ak q̈_k + Σ_{b≥a} q̇_b Σ_{c≥b} π_abc q̇_c]
    cubic: dict
    defs: object = None    # the layer of definitions the power is written in


def energy(dyn, frame: str = "base", defs=None) -> Energy:
    """The closed-form kinetic and potential energy of ``dyn`` (module docstring).

    New definitions go into ``defs`` (default: a fresh ``dyn.defs.child()``), never into the
    sealed derivation; the result carries the layer as ``.defs``."""
    if frame not in ("base", "body"):
        raise ValueError(f"frame must be 'base' or 'body', not {frame!r}")
    return _energy(dyn, frame, dyn.defs.child() if defs is None else defs)


def _energy(dyn, frame: str, defs) -> Energy:
    model, fr = dyn.model, dyn.frames
    alg = PlainAlgebra(defs, fr.pairs)
    tag = "0" if frame == "base" else ""
    A = base_rotations(dyn, defs)
    if frame == "body":
        omega_body = forward(model, fr, alg).omega        # the quasi-velocities ω_j^ξ
    w, v = (ZERO,) * 3, (ZERO,) * 3
    bodies = []
    V_total_parts = []
    gr = ZERO        # g·r_j, accumulated
    for j, b in enumerate(model.bodies, start=1):
        a, R, rho = fr.axis_up[j] if fr.axis_up else fr.axis[j], fr.R[j], fr.rho[j]  # frame j−1
        dq = dyn.dq[j - 1]
        if frame == "base":
            a0 = tuple(alg.simp(x) for x in _mat(A[j - 1], a))
            R0 = tuple(alg.simp(x) for x in _mat(A[j - 1], R))
            vj = _vadd(v, _cross(w, R0), tuple(rho * dq * x for x in a0))
            v = tuple(alg.define(f"v{j}{ax}{tag}", x, "velocity") for ax, x in zip("xyz", vj))
            if b.joint.type.rotates:
                w = tuple(alg.define(f"w{j}{ax}{tag}", x, "omega0")
                          for ax, x in zip("xyz", _vadd(w, tuple(dq * x for x in a0))))
            s = tuple(alg.define(f"s{j}{ax}{tag}", x, "moment")
                      for ax, x in zip("xyz", _mat(A[j], b.first_moment)))
            I0 = _rotate_tensor(A[j], b.inertia)
            J = (I0[0][0], I0[1][1], I0[2][2], -I0[0][1], -I0[0][2], -I0[1][2])
            J = tuple(alg.define(f"J{j}{n}", x, "inertia")
                      for n, x in zip(("x", "y", "z", "xy", "xz", "yz"), J))
        else:
            vj = _matT(fr.D[j], _vadd(v, _cross(w, R), tuple(rho * dq * x for x in a)))
            v = tuple(alg.define(f"v{j}{ax}", x, "velocity") for ax, x in zip("xyz", vj))
            w = omega_body[j]
            s = tuple(se.sympify(x) for x in b.first_moment)
            I = b.inertia
            J = (I[0][0], I[1][1], I[2][2], -I[0][1], -I[0][2], -I[1][2])
            J = tuple(se.sympify(x) for x in J)
        trans = HALF * b.mass * _dot(v, v)
        cross = _dot(v, _cross(w, s))
        Jx, Jy, Jz, Jxy, Jxz, Jyz = J
        wx, wy, wz = w
        rot = (HALF * (Jx * wx ** 2 + Jy * wy ** 2 + Jz * wz ** 2)
               - Jyz * wy * wz - Jxz * wx * wz - Jxy * wx * wy)
        # the rotor of joint j (armature I_a,j): ½ I_a,j q̇_j², so that E_k = ½ q̇ᵀ H q̇
        Ia = se.sympify(b.joint.armature)
        Tj = trans + cross + rot if Ia == 0 else trans + cross + rot + HALF * Ia * dq ** 2
        T = alg.define(f"Ek{j}{'_b' if frame == 'body' else ''}", Tj, "energy")
        # potential energy of body j
        gr = gr + _dot(fr.gravity[j - 1], R)
        Vj = alg.define(f"Ep{j}", -b.mass * gr - _dot(fr.gravity[j], b.first_moment), "energy")
        V_total_parts.append(Vj)
        bodies.append(BodyEnergy(j, tuple(w), tuple(v), tuple(s), J, trans, cross, rot, T, Vj))
    mo = dyn.moments
    Ep = alg.simp(-mo.m[1] * _dot(fr.gravity[0], fr.R[1]) - _dot(fr.gravity[1], mo.mb[1]))
    return Energy(frame, tuple(bodies), se.Add(*[x.T for x in bodies]), Ep,
                  se.Add(*V_total_parts), defs)


def drive_power(dyn, defs=None) -> Power:
    """The drive power Σ Q_j q̇_j, and the same with the gyroscopic forces dropped (new
    definitions in ``defs``, default a fresh ``dyn.defs.child()``)."""
    return _power(dyn, dyn.defs.child() if defs is None else defs)


def _power(dyn, defs) -> Power:
    N, dq, ddq = dyn.N, dyn.dq, dyn.ddq
    alg = PlainAlgebra(defs, dyn.frames.pairs)
    full = se.Add(*[dyn.tau[j] * dq[j] for j in range(N)])
    H = dyn.H
    # ½ q̇ᵀ Ḣ q̇ = Σ_j q̇_j (h_j − g_j), collected by cubic monomial
    cubic: dict = {}
    for j, pj in enumerate(dyn.form3.power):
        for (k, l), x in pj.items():
            key = tuple(sorted((j, k, l)))
            cubic[key] = cubic.get(key, ZERO) + x
    cubic = {key: alg.simp(x) for key, x in sorted(cubic.items())}
    cubic = {key: x for key, x in cubic.items() if x != 0}
    rows = []
    for a in range(N):
        inner = [dyn.G[a]] + ([dyn.F[a]] if dyn.F[a] != 0 else []) \
            + [H[a][k] * ddq[k] for k in range(N) if H[a][k] != 0]
        for b in range(a, N):
            c_terms = [x * dq[c] for (a_, b_, c), x in cubic.items() if a_ == a and b_ == b]
            if c_terms:
                inner.append(dq[b] * se.Add(*c_terms))
        rows.append(dq[a] * se.Add(*inner))
    return Power(full, se.Add(*rows), cubic, defs)


def closure_ops(defs, exprs) -> Ops:
    """count_ops of ``exprs`` plus every definition they need in ``defs`` (each counted once),
    leaving out parameter-only definitions (computed once per model, not per evaluation)."""
    exprs = list(exprs)
    total = Ops()
    for e in exprs:
        total += count_ops(e)
    for d in defs.closure(exprs):
        if d.level > PARAM:
            total += count_ops(d.expr)
    return total


def _vadd(*vs):
    return tuple(se.Add(*[v[r] for v in vs]) for r in range(3))


def _rotate_tensor(A, I):
    """A I Aᵀ (entries expanded)."""
    AI = [[se.Add(*[A[r][m] * I[m][k] for m in range(3)]) for k in range(3)] for r in range(3)]
    return [[se.expand(se.Add(*[AI[r][m] * A[c][m] for m in range(3)])) for c in range(3)]
            for r in range(3)]
