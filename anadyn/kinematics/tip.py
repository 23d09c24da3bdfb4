"""The tip frame: its pose T(q), its geometric Jacobian J(q), and J̇ q̇.

The tip frame is the frame of the last body N (origin at its pole O_N, axes parallel to the base
at q = 0) moved by the model's constant tool transform (``Model.tool``: offset t in frame N,
rotation R_t from the tip frame to frame N); a URDF's ``--tip`` link gives that transform.
With A_j = D_1 ⋯ D_j the orientation of frame j (base components; the direction cosines
ξ_j^η of :mod:`anadyn.kinematics.frames`, shared with the dynamics), z_j = A_{j−1} a_j the
axis of joint j in the base frame, and the tip's offsets from the poles, accumulated inward,

    d_N = A_N t,    d_{j−1} = d_j + A_{j−1} R_j        (d_j = O_j→tip, base frame; d_0 = O→tip)

the pose and the Jacobian (Pinocchio's LOCAL_WORLD_ALIGNED: linear rows 0–2 are the velocity
of the tip's origin, angular rows 3–5 the angular velocity, base components) are

    T = [[A_N R_t, d_0], [0 0 0 1]],
    J_{:3, j} = σ_j z_j × d_j + ρ_j z_j,     J_{3:, j} = σ_j z_j,

σ_j = 1 for a joint that rotates (revolute, helical), 0 for a prismatic one, ρ_j its
translation per unit q_j (0, 1, h/2π).  J̇ q̇ is the time derivative of the tip twist J q̇ at
q̈ = 0, the directional derivative of the program of J q̇ along q̇
(:func:`anadyn.symbolic.tangent.differentiate`).
"""
from __future__ import annotations

from dataclasses import dataclass

import symengine as se

from anadyn.kinematics.frames import EYE, ONE, ZERO, Frames, compose
from anadyn.model.model import Model
from anadyn.symbolic.defs import Defs
from anadyn.symbolic.notation import AXES


@dataclass(frozen=True)
class Tip:
    """The tip frame's pose ``T`` (4×4 rows), Jacobian ``J`` (6×N rows: linear, then angular
    velocity, base frame) and the joint axes ``z`` (z_j, base frame, j = 1..N)."""

    T: tuple
    J: tuple
    z: tuple


def _mat(A, v):
    return tuple(se.expand(A[r][0] * v[0] + A[r][1] * v[1] + A[r][2] * v[2]) for r in range(3))


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def tip_kinematics(model: Model, frames: Frames, defs: Defs) -> Tip:
    """T(q), J(q) of the tip frame (module docstring), their quantities named in ``defs``: the
    orientations A_j (the same names and definitions as the direction cosines of
    :func:`~anadyn.kinematics.frames.build_frames`), the offsets d_j = O_j→tip
    (``d{j}x``, …) and the tip orientation (``T{r}{c}``)."""
    N = model.N
    A = [EYE]
    for j in range(1, N + 1):
        if frames.D[j] is EYE:
            A.append(A[-1])
            continue
        M = compose(A[-1], frames.D[j])
        A.append(tuple(tuple(defs.define(f"{AXES[k]}{j}{AXES[r]}", M[r][k], kind="dc",
                                         latex=f"{AXES[k]}_{{{j}}}^{{{AXES[r]}}}")
                             for k in range(3)) for r in range(3)))
    offset, R_t = model.tool_transform
    d = [None] * (N + 1)
    d[N] = tuple(defs.define(f"d{N}{AXES[r]}", x, kind="tip", latex=f"d_{{{N}}}^{{{AXES[r]}}}")
                 for r, x in enumerate(_mat(A[N], offset)))
    for j in range(N, 0, -1):
        step = _mat(A[j - 1], frames.R[j])
        d[j - 1] = tuple(defs.define(f"d{j - 1}{AXES[r]}", d[j][r] + step[r], kind="tip",
                                     latex=f"d_{{{j - 1}}}^{{{AXES[r]}}}") for r in range(3))
    Rtip = compose(A[N], R_t)
    Rtip = tuple(tuple(defs.define(f"T{r + 1}{c + 1}", Rtip[r][c], kind="tip",
                                   latex=f"T_{{{r + 1}{c + 1}}}") for c in range(3))
                 for r in range(3))
    T = tuple(tuple(Rtip[r]) + (d[0][r],) for r in range(3)) + ((ZERO, ZERO, ZERO, ONE),)
    cols, z = [], []
    for j in range(1, N + 1):
        b = model.bodies[j - 1]
        zj = _mat(A[j - 1], frames.axis_up[j] if frames.axis_up else frames.axis[j])
        z.append(zj)
        rho = frames.rho[j]
        if b.joint.type.rotates:
            lin = tuple(x + rho * y for x, y in zip(_cross(zj, d[j]), zj))
            ang = zj
        else:
            lin, ang = tuple(rho * y for y in zj), (ZERO, ZERO, ZERO)
        cols.append(lin + ang)
    J = tuple(tuple(cols[j][r] for j in range(N)) for r in range(6))
    return Tip(T, J, tuple(z))


__all__ = ["Tip", "tip_kinematics"]
