"""Forces and moments in the joints (eqs. 1.1–1.2) and their driving components.

The paper's proof of (1.1)–(1.2) goes through the recursions F_j = b_j + F_{j+1},
M_j = b_j + M_{j+1} (+ R_{j+1} × F_{j+1}); anadyn writes the equations in that recursive form,
which shares every subsystem sum between the joints.  In frame-j components:

    F_j = m_oj r̈_j + ω̇_j × m_cj c_j + ω_j × (ω_j × m_cj c_j) + D_{j+1} F_{j+1}
    M_j = K̇_j + m_cj c_j × r̈_j + D_{j+1} M_{j+1} + R_{j+1} × D_{j+1} F_{j+1}
    K̇_j = I_j ω̇_j + ω_j × (I_j ω_j)                                    (1.5, 1.7)

with F_{N+1} = M_{N+1} = 0, F_j the force on body j from body j−1 and M_j its moment about O_j.
Unrolled, these are exactly (1.1)–(1.2).  The driving component (``JointType.drive``):

    Q_j = [rotating] a_j·M_j + ρ_j a_j·F_j.
"""
from __future__ import annotations

from dataclasses import dataclass

import symengine as se

from anadyn.kinematics.frames import Frames
from anadyn.kinematics.quasi import Motion
from anadyn.model.model import Model


@dataclass(frozen=True)
class JointForces:
    """The inward pass over one algebra: F_j (force on body j from body j−1) and M_j (its moment
    about O_j) in frame-j components, and the driving components
    Q_j = [rotating] a_j·M_j + ρ_j a_j·F_j; index 0 unused."""

    F: tuple      # F_j, j = 1..N (index 0 unused), frame j
    M: tuple      # M_j about O_j, frame j
    Q: tuple      # driving components Q_j


def backward(model: Model, fr: Frames, mo: Motion, alg, *,
             name_prefix=("F", "M", "Q"), moment: bool = False) -> JointForces:
    """The inward recursion (module docstring), j = N..1, with F_{N+1} = M_{N+1} = 0:

        F_j = m_oj r̈_j + ω̇_j × m_cj c_j + ω_j × (ω_j × m_cj c_j) + D_{j+1} F_{j+1}
        M_j = I_j ω̇_j + ω_j × (I_j ω_j) + m_cj c_j × r̈_j + D_{j+1} M_{j+1}
              + R_{j+1} × D_{j+1} F_{j+1}
        Q_j = [rotating] a_j·M_j + ρ_j a_j·F_j          (``JointType.drive``)

    (ω̇_j × m_cj c_j + ω_j × (ω_j × m_cj c_j) as W_j m_cj c_j when ``mo`` carries the spin
    tensors W_j; with ``moment`` also K̇_j as vex(W_j J_j − J_j W_jᵀ) for a tensor with two or
    more products of inertia, :func:`_spin_moment`) over the kinematics ``mo`` of
    :func:`~anadyn.kinematics.quasi.forward` and the algebra ``alg``;
    F_j, M_j are named ``{F}{j}``, ``{M}{j}`` after the first two prefixes of ``name_prefix`` (the
    third is not used: Q_j is returned unnamed)."""
    N = model.N
    F = [None] * (N + 2)
    M = [None] * (N + 2)
    Q = [None] * (N + 1)
    F[N + 1], M[N + 1] = alg.zero(), alg.zero()
    pf, pm, pq = name_prefix
    for j in range(N, 0, -1):
        b = model.bodies[j - 1]
        ms, I, mass = b.first_moment, b.inertia, b.mass
        w, dw, ddr = mo.omega[j], mo.domega[j], mo.ddr[j]
        Fn = alg.mat(fr.D[j + 1], F[j + 1])
        Mn = alg.mat(fr.D[j + 1], M[j + 1])
        if mo.spin:                   # ω̇_j × s + ω_j × (ω_j × s) = W_j s
            Fb = alg.add(alg.scale(ddr, mass), alg.mat(mo.spin[j], ms), Fn)
        else:
            Fb = alg.add(alg.scale(ddr, mass), alg.crossc(dw, ms),
                         alg.cross(w, alg.crossc(w, ms)), Fn)
        F[j] = alg.name(Fb, f"{pf}{j}", "force")
        if moment and mo.spin and _full(I):   # I ω̇ + ω × I ω = vex(W J − J Wᵀ)
            K = _spin_moment(mo.spin[j], I)
        else:
            K = alg.add(alg.mat(I, dw), alg.cross(w, alg.mat(I, w)))
        M[j] = alg.name(alg.add(K, alg.ccross(ms, ddr), Mn, alg.ccross(fr.R[j + 1], Fn)),
                        f"{pm}{j}", "moment")
        Q[j] = b.joint.type.drive(fr.axis[j], F[j], M[j], fr.rho[j], alg)
    return JointForces(tuple(F[:N + 1]), tuple(M[:N + 1]), tuple(Q))


def _full(I) -> bool:
    """Whether the tensor has two or more non-zero products of inertia (with fewer,
    I ω̇ + ω × (I ω) is short already, and would not need every entry of W)."""
    return sum(1 for r, c in ((0, 1), (0, 2), (1, 2)) if se.sympify(I[r][c]) != 0) >= 2


def _spin_moment(W, I):
    """K̇ = I ω̇ + ω × (I ω) through the spin tensor W = [ω̇]ₓ + [ω]ₓ² (plain algebra):
    K̇ = ∫ r × (W r) dm = vex(X − Xᵀ), X = W J, with J = ∫ r rᵀ dm = ½ tr(I) E − I the second
    moments about the pole — 18 products for a full tensor, against 24."""
    I = [[se.sympify(x) for x in row] for row in I]
    tr = (I[0][0] + I[1][1] + I[2][2]) / 2
    J = [[se.expand((tr if r == c else 0) - I[r][c]) for c in range(3)] for r in range(3)]

    def X(r, c):
        return se.Add(*[W[r][k] * J[k][c] for k in range(3)])

    return (X(2, 1) - X(1, 2), X(0, 2) - X(2, 0), X(1, 0) - X(0, 1))
