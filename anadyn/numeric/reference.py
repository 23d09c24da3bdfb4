"""An independent numeric recursive Newton–Euler algorithm: the reference for every derivation.

Written from first principles, in the **base frame**, around the **mass centres**, with none of
the machinery of the symbolic derivation (no quasi-velocities, no bold m_j, no direction-cosine
tables).  It is deliberately plain: one loop outward for the kinematics, one loop inward for the
forces.  Conventions (DESIGN.md, FORMALISM.md §1):

* body frames are parallel to the base frame at q = 0; joint j joins body j−1 to body j and has the
  unit axis a_j, constant in frame j−1 (and equal in frame j);
* the pole moves by ``R_j = offset_j + ρ_j q_j a_j`` (frame j−1 components), ρ_j = 0 (revolute),
  1 (prismatic), h/2π (helical);
* ``A_j = A_{j−1} Rot(a_j, q_j)`` for revolute and helical joints, ``A_j = A_{j−1}`` for
  prismatic ones (A_j maps frame-j components to base-frame components);
* body j: mass m_j, mass centre O_jC_j = first_moment/m_j (frame j), inertia tensor about O_j
  (frame j); gravity g (base frame);
* F_j, M_j: force and moment about O_j exerted on body j by body j−1 (base frame);
  the drive is ``Q_j = a_j·M_j + ρ_j a_j·F_j`` (which reduces to a_j·M_j for a revolute joint; for
  a prismatic joint the moment term is dropped and Q_j = a_j·F_j).

All functions take a :class:`~anadyn.model.model.NumericModel` first and numpy arrays of length N.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from anadyn.model.model import NumericModel

__all__ = ["rot", "forward_kinematics", "kinematics", "rnea", "joint_wrenches", "mass_matrix",
           "bias", "gravity_forces", "kinetic_energy", "potential_energy", "friction_forces"]


def rot(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rot(a, θ) = cos θ E + sin θ [a]ₓ + (1 − cos θ) a aᵀ (Rodrigues; right-hand rule)."""
    a = np.asarray(axis, dtype=float)
    c, s = np.cos(angle), np.sin(angle)
    ax = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return c * np.eye(3) + s * ax + (1.0 - c) * np.outer(a, a)


@dataclass(frozen=True)
class Kinematics:
    """Base-frame kinematics of every body (arrays indexed by body, 0-based).

    A: orientation of frame j; r: pole O_j; rc: mass centre C_j; axis: a_j in base components;
    omega, eps: absolute angular velocity and acceleration; v, acc: velocity and acceleration of
    O_j; vc, accc: velocity and acceleration of C_j.
    """

    A: np.ndarray
    r: np.ndarray
    rc: np.ndarray
    axis: np.ndarray
    omega: np.ndarray
    eps: np.ndarray
    v: np.ndarray
    acc: np.ndarray
    vc: np.ndarray
    accc: np.ndarray


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b of two 3-vectors (``np.cross`` checks and moves axes, about 20 μs a call)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def _vec(x, n: int) -> np.ndarray:
    x = np.asarray(x, dtype=float).reshape(-1)
    if x.shape != (n,):
        raise ValueError(f"expected {n} joint values, got {x.shape[0]}")
    return x


def kinematics(nm: NumericModel, q, dq=None, ddq=None) -> Kinematics:
    """Outward recursion, base frame (ω_0 = ε_0 = 0, O_0 = O fixed), for j = 1..N::

        a_j⁰ = A_{j−1} a_j,          R_j⁰ = A_{j−1} (offset_j + ρ_j q_j a_j)
        A_j  = A_{j−1} Rot(a_j, q_j)  (rotating joints),   A_j = A_{j−1}  (prismatic)
        r_j  = r_{j−1} + R_j⁰
        ω_j  = ω_{j−1} + σ_j q̇_j a_j⁰                         (σ_j = 1 if the joint rotates)
        ε_j  = ε_{j−1} + σ_j (q̈_j a_j⁰ + q̇_j ω_{j−1} × a_j⁰)
        v_j  = v_{j−1} + ω_{j−1} × R_j⁰ + ρ_j q̇_j a_j⁰
        ẍ_j  = ẍ_{j−1} + ε_{j−1} × R_j⁰ + ω_{j−1} × (ω_{j−1} × R_j⁰)
               + 2 ρ_j q̇_j ω_{j−1} × a_j⁰ + ρ_j q̈_j a_j⁰
        ρ_Cj = A_j O_jC_j,  r_Cj = r_j + ρ_Cj,  v_Cj = v_j + ω_j × ρ_Cj,
        a_Cj = ẍ_j + ε_j × ρ_Cj + ω_j × (ω_j × ρ_Cj)

    (a_j and the sliding part of R_j are fixed in body j−1, whence the ω_{j−1} terms.)
    """
    n = nm.N
    q = _vec(q, n)
    dq = np.zeros(n) if dq is None else _vec(dq, n)
    ddq = np.zeros(n) if ddq is None else _vec(ddq, n)
    com = nm.com
    A = np.empty((n, 3, 3))
    r, rc, ax, om, ep, v, acc, vc, accc = (np.empty((n, 3)) for _ in range(9))
    A_p, r_p, om_p, ep_p, v_p, acc_p = np.eye(3), np.zeros(3), np.zeros(3), np.zeros(3), \
        np.zeros(3), np.zeros(3)
    for j in range(n):
        a0 = A_p @ nm.axis[j]
        R0 = A_p @ (nm.offset[j] + nm.rho[j] * q[j] * nm.axis[j])
        rho = nm.rho[j]
        if nm.types[j] == "prismatic":
            A[j] = A_p
            om[j] = om_p
            ep[j] = ep_p
        else:
            A[j] = A_p @ rot(nm.axis[j], q[j])
            om[j] = om_p + dq[j] * a0
            ep[j] = ep_p + ddq[j] * a0 + dq[j] * _cross(om_p, a0)
        r[j] = r_p + R0
        ax[j] = a0
        v[j] = v_p + _cross(om_p, R0) + rho * dq[j] * a0
        acc[j] = (acc_p + _cross(ep_p, R0) + _cross(om_p, _cross(om_p, R0))
                  + 2.0 * rho * dq[j] * _cross(om_p, a0) + rho * ddq[j] * a0)
        d = A[j] @ com[j]
        rc[j] = r[j] + d
        vc[j] = v[j] + _cross(om[j], d)
        accc[j] = acc[j] + _cross(ep[j], d) + _cross(om[j], _cross(om[j], d))
        A_p, r_p, om_p, ep_p, v_p, acc_p = A[j], r[j], om[j], ep[j], v[j], acc[j]
    return Kinematics(A, r, rc, ax, om, ep, v, acc, vc, accc)


def forward_kinematics(nm: NumericModel, q) -> tuple[np.ndarray, np.ndarray]:
    """Orientations A_j (N, 3, 3) and pole positions r_j = OO_j (N, 3), base frame."""
    k = kinematics(nm, q)
    return k.A, k.r


def tip_pose(nm: NumericModel, q) -> np.ndarray:
    """The 4×4 pose of the tip frame: [[A_N R_t, r_N + A_N t], [0 0 0 1]] (t, R_t the model's
    tool; zero and the identity without one)."""
    k = kinematics(nm, q)
    t, Rt = _tool(nm)
    T = np.eye(4)
    T[:3, :3] = k.A[-1] @ Rt
    T[:3, 3] = k.r[-1] + k.A[-1] @ t
    return T


def tip_motion(nm: NumericModel, q, dq, ddq=None) -> tuple[np.ndarray, np.ndarray]:
    """(twist, acceleration) of the tip frame by the outward recursion, base frame, each
    (v, ω) stacked: v = v_N + ω_N × ρ, the acceleration a = ẍ_N + ε_N × ρ + ω_N × (ω_N × ρ)
    and ε_N, with ρ = A_N t the tip's offset from O_N."""
    k = kinematics(nm, q, dq, ddq)
    t, _ = _tool(nm)
    rho = k.A[-1] @ t
    w, e = k.omega[-1], k.eps[-1]
    v = k.v[-1] + _cross(w, rho)
    a = k.acc[-1] + _cross(e, rho) + _cross(w, _cross(w, rho))
    return np.r_[v, w], np.r_[a, e]


def _tool(nm: NumericModel):
    t = np.zeros(3) if nm.tool_offset is None else np.asarray(nm.tool_offset, float)
    R = np.eye(3) if nm.tool_rotation is None else np.asarray(nm.tool_rotation, float)
    return t, R


def _wrenches(nm: NumericModel, k: Kinematics, g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inward recursion (F_{N+1} = M_{N+1} = 0), for j = N..1, base frame::

        I_Cj⁰ = A_j I_Cj A_jᵀ                                   (I_Cj about C_j, frame j)
        F_j = m_j a_Cj − m_j g + F_{j+1}                        (Newton, body j)
        M_j = I_Cj⁰ ε_j + ω_j × I_Cj⁰ ω_j − (r_j − r_Cj) × F_j
              + M_{j+1} + (r_{j+1} − r_Cj) × F_{j+1}            (Euler about C_j)

    body j+1 acts on body j with −F_{j+1} at O_{j+1} and −M_{j+1}.
    """
    n = nm.N
    Ic = nm.inertia_com
    F = np.zeros((n, 3))
    M = np.zeros((n, 3))
    F_c, M_c, r_c = np.zeros(3), np.zeros(3), np.zeros(3)
    for j in reversed(range(n)):
        I0 = k.A[j] @ Ic[j] @ k.A[j].T
        dK = I0 @ k.eps[j] + _cross(k.omega[j], I0 @ k.omega[j])
        F[j] = nm.mass[j] * (k.accc[j] - g) + F_c
        M[j] = dK - _cross(k.r[j] - k.rc[j], F[j]) + M_c + _cross(r_c - k.rc[j], F_c)
        F_c, M_c, r_c = F[j], M[j], k.r[j]
    return F, M


def _project(nm: NumericModel, k: Kinematics, F: np.ndarray, M: np.ndarray) -> np.ndarray:
    """Q_j = a_j·M_j + ρ_j a_j·F_j (rotating joints), Q_j = a_j·F_j (prismatic)."""
    tau = np.empty(nm.N)
    for j in range(nm.N):
        a = k.axis[j]
        if nm.types[j] == "prismatic":
            tau[j] = a @ F[j]
        else:
            tau[j] = a @ M[j] + nm.rho[j] * (a @ F[j])
    return tau


def joint_wrenches(nm: NumericModel, q, dq, ddq) -> tuple[np.ndarray, np.ndarray]:
    """(F, M), each (N, 3), base frame: force on body j from body j−1, and its moment about O_j.

    Gravity included (see :func:`_wrenches` for the equations).
    """
    k = kinematics(nm, q, dq, ddq)
    return _wrenches(nm, k, nm.gravity)


def rnea(nm: NumericModel, q, dq, ddq, gravity: bool = True) -> np.ndarray:
    """Inverse dynamics τ = H(q) q̈ + h(q, q̇) + G(q) (G dropped when ``gravity`` is False),
    without the friction (:func:`friction_forces`).

    τ_j = a_j·M_j + ρ_j a_j·F_j + I_a,j q̈_j, with F_j, M_j from the two recursions
    (:func:`kinematics`, :func:`_wrenches`) and I_a,j the armature of joint j (its rotor
    reflected to the joint, turning with the joint coordinate: H_jj gains I_a,j).
    """
    k = kinematics(nm, q, dq, ddq)
    g = nm.gravity if gravity else np.zeros(3)
    F, M = _wrenches(nm, k, g)
    return _project(nm, k, F, M) + nm.Ia * _vec(ddq, nm.N)


def mass_matrix(nm: NumericModel, q) -> np.ndarray:
    """H(q), column i = τ(q, q̇ = 0, q̈ = e_i) without gravity."""
    n = nm.N
    H = np.empty((n, n))
    zero = np.zeros(n)
    for i in range(n):
        H[:, i] = rnea(nm, q, zero, np.eye(n)[i], gravity=False)
    return H


def bias(nm: NumericModel, q, dq) -> np.ndarray:
    """h(q, q̇) = τ(q, q̇, q̈ = 0) without gravity (centrifugal, Coriolis and gyroscopic forces)."""
    return rnea(nm, q, dq, np.zeros(nm.N), gravity=False)


def gravity_forces(nm: NumericModel, q) -> np.ndarray:
    """G(q) = τ(q, q̇ = 0, q̈ = 0) with gravity."""
    z = np.zeros(nm.N)
    return rnea(nm, q, z, z, gravity=True)


def friction_forces(nm: NumericModel, dq) -> np.ndarray:
    """F(q̇): F_j = F_v,j q̇_j + F_c+,j for q̇_j > 0, − F_c−,j for q̇_j < 0, 0 at rest."""
    dq = _vec(dq, nm.N)
    out = np.empty(nm.N)
    for j in range(nm.N):
        fv = 0.0 if nm.viscous is None else nm.viscous[j]
        cp, cn = (0.0, 0.0) if nm.coulomb is None else nm.coulomb[j]
        out[j] = fv * dq[j] + (cp if dq[j] > 0 else -cn if dq[j] < 0 else 0.0)
    return out


def kinetic_energy(nm: NumericModel, q, dq) -> float:
    """E_k = Σ_j [½ m_j |v_Cj|² + ½ ω_jᵀ (A_j I_Cj A_jᵀ) ω_j + ½ I_a,j q̇_j²] (König's theorem,
    and the rotors of the armatures)."""
    k = kinematics(nm, q, dq)
    Ic = nm.inertia_com
    e = 0.5 * float(nm.Ia @ (_vec(dq, nm.N) ** 2))
    for j in range(nm.N):
        I0 = k.A[j] @ Ic[j] @ k.A[j].T
        e += 0.5 * nm.mass[j] * (k.vc[j] @ k.vc[j]) + 0.5 * (k.omega[j] @ I0 @ k.omega[j])
    return float(e)


def potential_energy(nm: NumericModel, q) -> float:
    """E_p = −Σ_j m_j g·r_Cj (zero at the base origin), so that G = ∂E_p/∂q."""
    k = kinematics(nm, q)
    return float(-sum(nm.mass[j] * (nm.gravity @ k.rc[j]) for j in range(nm.N)))
