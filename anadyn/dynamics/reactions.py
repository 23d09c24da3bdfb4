"""Joint reactions: the full force F_j and moment M_j in every joint (eqs. 1.1–1.2).

The form-1 recursion of :mod:`anadyn.dynamics.joint_forces` over the plain algebra already
writes, for every joint j, the resultant force F_j and moment M_j (about the pole O_j) that body
j−1 exerts on body j, gravity included (r̈_0 = −g), in frame-j components:

    F_j = m_oj r̈_j + ω̇_j × m_cj c_j + ω_j × (ω_j × m_cj c_j) + D_{j+1} F_{j+1}
    M_j = K̇_j + m_cj c_j × r̈_j + D_{j+1} M_{j+1} + R_{j+1} × D_{j+1} F_{j+1}

Only their driving component Q_j enters the equations of motion; the other components are the
joint's reactions.  :func:`joint_reactions` re-runs that recursion over the derivation's own
definitions (hash-consing returns the very definitions ``derive`` made: F3x, M3y, …, so nothing
is computed twice) and splits every wrench W_j = (F_j, M_j) into

* the **driving wrench**, what the actuator applies:
  Q_j·(0, a_j) — a pure moment along the axis — for revolute and helical joints,
  Q_j·(a_j, 0) — a pure force along the axis — for prismatic joints, with
  Q_j = [rotating] a_j·M_j + ρ_j a_j·F_j (the generalized force, ρ_j = h_j/2π for a screw);
* the **reaction wrench** W_j − driving wrench, carried by the pair's constraints; it does no
  work on the joint's motion (ω = a_j q̇_j, v = ρ_j a_j q̇_j):  a_j·M_j^r + ρ_j a_j·F_j^r = 0.
  Revolute: F_j^r = F_j (three components), M_j^r = M_j − (a_j·M_j) a_j (two).  Prismatic:
  F_j^r = F_j − (a_j·F_j) a_j (two), M_j^r = M_j (three).  Screw pair: F_j^r = F_j (the axial
  component a_j·F_j is the load on the thread), M_j^r = M_j − Q_j a_j, whose axial component
  −ρ_j a_j·F_j is the thread's counter-moment to that load.

Components are given in body frame j and in the base frame, F_j⁰ = A_j F_j, M_j⁰ = A_j M_j with
A_j = D_1 ⋯ D_j (entries the direction cosines ξ_j^η of :mod:`anadyn.kinematics.frames`).
"""
from __future__ import annotations

from dataclasses import dataclass

import symengine as se

from anadyn.dynamics.joint_forces import backward
from anadyn.kinematics.quasi import forward
from anadyn.symbolic.algebra import PlainAlgebra, _dot, _mat
from anadyn.symbolic.notation import AXES

__all__ = ["JointReaction", "Reactions", "joint_reactions", "base_rotations"]

ZERO = se.Integer(0)


@dataclass(frozen=True)
class JointReaction:
    """The wrench in joint j (1-based ``j``) on body j from body j−1, about the pole O_j.

    Vectors are 3-tuples of expressions (named definitions where not trivial).
    """

    j: int
    type: str               # revolute | prismatic | helical
    axis: tuple             # a_j (frame j−1 = frame j)
    rho: se.Basic           # ρ_j
    F: tuple                # F_j, frame j
    M: tuple                # M_j about O_j, frame j
    F_base: tuple           # A_j F_j, base frame
    M_base: tuple           # A_j M_j, base frame
    Q: se.Basic             # driving component (generalized force) Q_j
    F_drive: tuple          # driving wrench, frame j
    M_drive: tuple
    F_react: tuple          # reaction wrench, frame j
    M_react: tuple
    F_axial: se.Basic       # a_j·F_j
    M_axial: se.Basic       # a_j·M_j


@dataclass(frozen=True)
class Reactions:
    """All joints; ``joints[j-1]`` is joint j."""

    joints: tuple
    defs: object = None     # the layer of definitions the wrenches are named in

    def __iter__(self):
        return iter(self.joints)

    def __len__(self):
        return len(self.joints)

    def __getitem__(self, i):
        return self.joints[i]


def base_rotations(dyn, defs) -> tuple:
    """A_j = D_1 D_2 ⋯ D_j (frame j → base), j = 0..N, entries named as the paper's direction
    cosines ξ_j^η (row η, column ξ), the same definitions :func:`build_frames` made (new ones go
    into ``defs``, a child layer of ``dyn.defs``)."""
    fr = dyn.frames
    eye = tuple(tuple(se.Integer(int(r == k)) for k in range(3)) for r in range(3))
    A = [eye]
    for j in range(1, dyn.N + 1):
        D = fr.D[j]
        if all(D[r][k] == eye[r][k] for r in range(3) for k in range(3)):
            A.append(A[-1])
            continue
        P = A[-1]
        M = tuple(tuple(se.expand(sum(P[r][m] * D[m][k] for m in range(3))) for k in range(3))
                  for r in range(3))
        A.append(tuple(tuple(defs.define(f"{AXES[k]}{j}{AXES[r]}", M[r][k], kind="dc",
                                         latex=f"{AXES[k]}_{{{j}}}^{{{AXES[r]}}}")
                             for k in range(3)) for r in range(3)))
    return tuple(A)


def joint_reactions(dyn, defs=None) -> Reactions:
    """F_j, M_j of every joint, split into driving and reaction wrenches (module docstring).

    New definitions go into ``defs`` (default: a fresh ``dyn.defs.child()``), never into the
    sealed derivation; the result carries the layer as ``.defs``."""
    return _build(dyn, dyn.defs.child() if defs is None else defs)


def _build(dyn, defs) -> Reactions:
    model, fr = dyn.model, dyn.frames
    alg = PlainAlgebra(defs, fr.pairs)
    jf = backward(model, fr, forward(model, fr, alg), alg)
    A = base_rotations(dyn, defs)
    out = []
    for j in range(1, dyn.N + 1):
        b = model.bodies[j - 1]
        a, rho = fr.axis[j], fr.rho[j]
        F, M = jf.F[j], jf.M[j]
        Fa = alg.simp(_dot(a, F))
        Ma = alg.simp(_dot(a, M))
        Q = alg.simp(dyn.form1.links[j - 1])      # the links' Q_j: the drives act outside
        rotates = b.joint.type.rotates
        if rotates:
            Fd, Md = (ZERO,) * 3, tuple(alg.simp(Q * x) for x in a)
            Fr = F
            Mr = tuple(alg.simp(M[k] - Q * a[k]) for k in range(3))
        else:
            Fd, Md = tuple(alg.simp(Q * x) for x in a), (ZERO,) * 3
            Fr = tuple(alg.simp(F[k] - Q * a[k]) for k in range(3))
            Mr = M
        Fr = tuple(alg.define(f"Fr{j}{ax}", x, "reaction") for ax, x in zip("xyz", Fr))
        Mr = tuple(alg.define(f"Mr{j}{ax}", x, "reaction") for ax, x in zip("xyz", Mr))
        F0 = tuple(alg.define(f"F{j}{ax}0", x, "reaction") for ax, x in zip("xyz", _mat(A[j], F)))
        M0 = tuple(alg.define(f"M{j}{ax}0", x, "reaction") for ax, x in zip("xyz", _mat(A[j], M)))
        out.append(JointReaction(j, b.joint.type.name, a, rho, F, M, F0, M0, Q, Fd, Md, Fr, Mr,
                                 Fa, Ma))
    return Reactions(tuple(out), defs)
