"""The inertia matrix from the subsystems (composite bodies): the multiplier of q̈_k.

With all velocities zero and only q̈_k = 1, bodies k..N move as one rigid subsystem ("body k and
all after it", the paper's m_k, **m**_k); its inertia tensor about the pole O_k, frame k, is

    I^c_k = I_k + D_{k+1} I^c_{k+1} D_{k+1}ᵀ + m_{k+1}(|R|² E − R Rᵀ) + 2(R·b) E − R bᵀ − b Rᵀ,

with R = R_{k+1} and b = D_{k+1} **m**_{k+1} (the parallel-axis theorem for a body given by its
mass, first moment and inertia about another point).  The force and moment (about O_k) that
accelerate it are

    revolute   F = a_k × **m**_k,            M = I^c_k a_k
    prismatic  F = m_k a_k,                  M = **m**_k × a_k
    helical    F = a_k × **m**_k + ρ m_k a_k,  M = I^c_k a_k + ρ **m**_k × a_k

and, carried down the chain (F ← D F,  M ← D M + R × D F), their driving component at joint
j ≤ k (``JointType.drive``) is H_jk — the cheapest way to H for code (a composite-rigid-body
algorithm written in the paper's subsystem quantities).
"""
from __future__ import annotations

import symengine as se

from anadyn.symbolic.algebra import PlainAlgebra, _cross, _dot, _mat

ZERO = se.Integer(0)


def _rot_sym(D, X):
    """D X Dᵀ for a symmetric 3×3 X."""
    DX = [[sum(D[r][m] * X[m][c] for m in range(3)) for c in range(3)] for r in range(3)]
    return [[sum(DX[r][m] * D[c][m] for m in range(3)) for c in range(3)] for r in range(3)]


def composite_H(dyn) -> tuple:
    """H (N×N, symmetric) from the composite subsystems (module docstring): for each k = N..1
    the composite tensor I^c_k (named ``Ic{k}xy``, …), the wrench (F, M) that gives subsystem k
    the unit acceleration q̈_k = 1, carried down to every joint j ≤ k by F ← D_{j+1} F,
    M ← D_{j+1} M + R_{j+1} × F (named ``Fc{k}_{j}``, ``Mc{k}_{j}``), and
    H_jk = H_kj = [rotating_j] a_j·M + ρ_j a_j·F."""
    model, fr, defs = dyn.model, dyn.frames, dyn.defs
    mo = dyn.moments
    N = model.N
    alg = PlainAlgebra(defs, fr.pairs)
    E = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    Ic = [None] * (N + 2)
    for k in range(N, 0, -1):
        b = model.bodies[k - 1]
        X = [[se.sympify(b.inertia[r][c]) for c in range(3)] for r in range(3)]
        if k < N:
            D, R = fr.D[k + 1], fr.R[k + 1]
            Y = _rot_sym(D, Ic[k + 1])
            bb = _mat(D, mo.mb[k + 1])
            M1 = mo.m[k + 1]
            RR = _dot(R, R)
            Rb = _dot(R, bb)
            for r in range(3):
                for c in range(3):
                    X[r][c] += Y[r][c] + M1 * (RR * E[r][c] - R[r] * R[c]) \
                        + 2 * Rb * E[r][c] - R[r] * bb[c] - bb[r] * R[c]
        Ic[k] = [[None] * 3 for _ in range(3)]
        for r in range(3):
            for c in range(r, 3):
                Ic[k][r][c] = Ic[k][c][r] = alg.define(f"Ic{k}{'xyz'[r]}{'xyz'[c]}", X[r][c],
                                                       "composite")
    H = [[ZERO] * N for _ in range(N)]
    for k in range(N, 0, -1):
        b = model.bodies[k - 1]
        a, rho, mb, m = fr.axis[k], fr.rho[k], mo.mb[k], mo.m[k]
        F, M = [ZERO] * 3, [ZERO] * 3
        if b.joint.type.rotates:
            F = list(_cross(a, mb))
            M = [sum(Ic[k][r][c] * a[c] for c in range(3)) for r in range(3)]
        if rho != 0:
            F = [F[r] + rho * m * a[r] for r in range(3)]
            M = [M[r] + rho * x for r, x in enumerate(_cross(mb, a))]
        for j in range(k, 0, -1):
            if j < k:
                D, R = fr.D[j + 1], fr.R[j + 1]
                F = list(_mat(D, F))
                M = [x + y for x, y in zip(_mat(D, M), _cross(R, F))]
            F = list(alg.name(F, f"Fc{k}_{j}", "composite"))
            M = list(alg.name(M, f"Mc{k}_{j}", "composite"))
            bj = model.bodies[j - 1]
            H[j - 1][k - 1] = H[k - 1][j - 1] = alg.simp(
                bj.joint.type.drive(fr.axis[j], F, M, fr.rho[j], alg))
    return tuple(tuple(r) for r in H)
