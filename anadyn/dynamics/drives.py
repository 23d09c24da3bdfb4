"""The drives of the joints: armature and friction, in closed form.

With drives the equations of motion are

    H(q) q̈ + h(q, q̇) + G(q) + F(q̇) = Q,

where H already holds the armature on its diagonal, H_jj = H_jj^links + I_a,j (the rotor inertia
reflected to joint j, e.g. G²·J_m for a gear ratio G and a rotor inertia J_m: a constant), and
F is the friction vector, F_j depending on q̇_j alone:

    F_j(q̇_j) = F_v,j q̇_j + F_c+,j [q̇_j > 0] − F_c−,j [q̇_j < 0]
             = F_v,j q̇_j + ½(F_c+,j + F_c−,j) sign q̇_j + ½(F_c+,j − F_c−,j) sign² q̇_j

(zero Coulomb force at rest; symmetric Coulomb friction F_c+ = F_c− = F_c is F_c sign q̇_j, and
is written so).  h and G are the links' alone.  The rotor's kinetic energy ½ I_a,j q̇_j² belongs
to E_k, so that E_k = ½ q̇ᵀ H q̇ holds with the H above, and the drive power splits as

    Σ_j Q_j q̇_j = dE/dt + Σ_j F_j q̇_j        (Σ F_j q̇_j ≥ 0: the power friction dissipates).
"""
from __future__ import annotations

import symengine as se

HALF = se.Rational(1, 2)
ZERO = se.Integer(0)


def armature(model) -> tuple:
    """(I_a,1, …, I_a,N), the armatures of the joints (0 where there is none)."""
    return tuple(se.sympify(b.joint.armature) for b in model.bodies)


def friction_term(joint, dq) -> se.Basic:
    """F_j(q̇_j) of one joint (module docstring), 0 for a joint without friction."""
    Fv = se.sympify(joint.viscous)
    cp, cn = (se.sympify(c) for c in joint.coulomb)
    s = se.sign(dq)
    parts = [Fv * dq]
    if cp == cn:
        parts.append(cp * s)
    else:
        parts += [HALF * (cp + cn) * s, HALF * (cp - cn) * s ** 2]
    return se.Add(*[p for p in parts if p != 0])


def friction(model, dq) -> tuple:
    """F(q̇) = (F_1(q̇_1), …, F_N(q̇_N)) of :func:`friction_term`."""
    return tuple(friction_term(b.joint, dq[j]) for j, b in enumerate(model.bodies))


def drive_terms(model, dq, ddq) -> tuple:
    """I_a,j q̈_j + F_j(q̇_j) for every joint: what the drives add to Q_j of the links."""
    Ia = armature(model)
    F = friction(model, dq)
    return tuple(se.Add(Ia[j] * ddq[j], F[j]) for j in range(model.N))
