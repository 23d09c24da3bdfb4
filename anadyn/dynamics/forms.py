"""The three forms of the equations of motion, as result objects over shared definitions.

Form 1 — Q_j from the recursion of :mod:`joint_forces` over the plain algebra: explicit
quasi-accelerations ω̇_i^ξ and quasi-velocities ω_i^ξ (with their recursions 1.8–1.10).

Form 2 — Q = H q̈ + h + G + F (F the joints' friction and H_jj holding the armature I_a,j:
:mod:`anadyn.dynamics.drives`; both zero without drives). H_jk is the channel q̈_k of Q_j in the
channel algebra (the multiplier of q̈_k in the j-th equation, exactly as the paper defines it);
both triangles are computed, the printed matrix uses the cheaper of H_jk, H_kj and the symmetry
H_jk ≡ H_kj is proved symbolically in :mod:`anadyn.verify.proofs`. h is form 1 with q̈ = 0, g = 0
(it keeps the quasi-velocities); G comes from the bold moments **m**_j (:mod:`moments`).

Form 3 — h in generalized velocities only:  h_j = Σ_{k≤l} c_jkl q̇_k q̇_l, the channels
(q̇_k, q̇_l) of Q_j.  With Γ_jkl = Γ_jlk the symmetric coefficients (Γ_jkk = c_jkk,
Γ_jkl = c_jkl/2), the split rule is the Christoffel one, h = C q̇ with C = ½Ḣ + S, S skew:

    ½(Ḣ q̇)_j = ½ Σ_{k,l} (Γ_jkl + Γ_kjl) q̇_k q̇_l       (power-carrying part)
    g_j      = ½ Σ_{k,l} (Γ_jkl − Γ_kjl) q̇_k q̇_l       (gyroscopic forces, Σ_j g_j q̇_j ≡ 0)

because ∂H_jk/∂q_l = Γ_jkl + Γ_kjl for the Christoffel symbols of the first kind.  The rule
needs no derivative of H; the identity it rests on is checked (Ḣ − 2C skew).  Each part is
written as centrifugal terms (q̇_k²) and Coriolis terms (q̇_k q̇_l, k < l).
"""
from __future__ import annotations

from dataclasses import dataclass

import symengine as se

HALF = se.Rational(1, 2)


@dataclass(frozen=True)
class Form1:
    """The first form: Q_j (0-based j) as the recursion of eqs. 1.1–1.2 gives it, in the
    quasi-accelerations ω̇_i^ξ and quasi-velocities ω_i^ξ (gravity included), plus the drive
    terms I_a,j q̈_j + F_j(q̇_j) (:mod:`anadyn.dynamics.drives`); ``links`` without them."""

    Q: tuple                      # Q_j, j = 0..N−1 (0-based), acceleration-level
    links: tuple = ()             # Q_j of the links alone, without the drives' I_a,j q̈_j + F_j


@dataclass(frozen=True)
class Form2:
    """The second form Q = H(q) q̈ + h + G(q) + F(q̇): H (the printed symmetric matrix, armature
    on the diagonal, each H_jk = H_kj the
    cheaper of the two rows), both triangles as derived (H_lower from row j for j ≥ k, H_upper for
    j ≤ k: the symmetry proof compares them), h with quasi-velocities and G."""

    H: tuple                      # N×N printed (symmetric) matrix
    H_lower: tuple                # H_jk taken from row j for j ≥ k (both triangles, for the proof)
    H_upper: tuple                # H_jk taken from row j for j ≤ k
    h: tuple                      # with quasi-velocities
    G: tuple
    F: tuple = ()                 # friction F_j(q̇_j) (:mod:`anadyn.dynamics.drives`)


@dataclass(frozen=True)
class Form3:
    """h_j = Σ_{k≤l} (centrifugal/Coriolis)_jkl q̇_k q̇_l + g_j, g_j gyroscopic."""

    c: tuple            # c[j]: {(k, l): coefficient of q̇_k q̇_l in h_j}, k ≤ l (0-based)
    power: tuple        # same layout: the ½ Ḣ q̇ part
    gyro: tuple         # same layout: the gyroscopic part g_j

    def Gamma(self, j, k, l):
        """Γ_jkl, symmetric in k, l."""
        return gamma(self.c, j, k, l)


def gamma(c: tuple, j: int, k: int, l: int):
    """Γ_jkl = Γ_jlk from the coefficients c_jkl of h_j = Σ_{k≤l} c_jkl q̇_k q̇_l:
    Γ_jkk = c_jkk, Γ_jkl = c_jkl / 2 for k ≠ l."""
    k, l = min(k, l), max(k, l)
    x = c[j].get((k, l), se.Integer(0))
    return x if k == l else x * HALF


def split_gyroscopic(c: tuple, simplify=lambda e: e) -> tuple[tuple, tuple]:
    """The power-carrying and gyroscopic parts of h by the Christoffel rule (module docstring)."""
    N = len(c)

    def G(j, k, l):
        return gamma(c, j, k, l)

    power, gyro = [], []
    for j in range(N):
        pj, gj = {}, {}
        for k in range(N):
            for l in range(k, N):
                if k == l:
                    p = HALF * (G(j, k, k) + G(k, j, k))
                    g = HALF * (G(j, k, k) - G(k, j, k))
                else:
                    sym = HALF * (G(k, j, l) + G(l, j, k))
                    p = G(j, k, l) + sym
                    g = G(j, k, l) - sym
                p, g = simplify(p), simplify(g)
                if p != 0:
                    pj[(k, l)] = p
                if g != 0:
                    gj[(k, l)] = g
        power.append(pj)
        gyro.append(gj)
    return tuple(power), tuple(gyro)
