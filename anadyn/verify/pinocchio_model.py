"""The same chain as a Pinocchio model: the second, fully independent reference.

Mapping from a :class:`~anadyn.model.model.NumericModel`:

* joint j is attached to joint j−1 with the placement SE3(E, offset_j) — identity rotation, since
  every body frame is parallel to the base frame at q = 0 — so Pinocchio's joint frame j has its
  origin at our pole O_j and its axes along those of our frame j;
* revolute → ``JointModelRevoluteUnaligned(a_j)``,
  prismatic → ``JointModelPrismaticUnaligned(a_j)``,
  helical → ``JointModelHelicalUnaligned(a_j, ρ_j)``.  Pinocchio's helical *pitch* is the
  translation per radian (checked in tests/verify: a rotation q moves the frame by pitch·q along the
  axis), which is exactly our ρ_j = h/2π, not the pitch h per turn;
* body inertia ``pin.Inertia(m_j, O_jC_j, I_Cj)`` (inertia about the mass centre, frame j);
* ``model.gravity.linear = g``;
* the armatures I_a,j → ``model.armature`` (Pinocchio's rnea adds I_a,j q̈_j, crba I_a,j on
  the diagonal); friction has no Pinocchio counterpart and is checked on its own.

Pinocchio is imported lazily, so anadyn runs without it.
"""
from __future__ import annotations

import numpy as np

from anadyn.model.model import NumericModel

__all__ = ["build_pinocchio", "pin_rnea", "pin_crba", "pin_gravity", "pin_nle",
           "pin_joint_wrenches", "pin_forward_kinematics"]


def _pin():
    try:
        import pinocchio
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("Pinocchio is needed for this check: pip install pin") from exc
    return pinocchio


def build_pinocchio(nm: NumericModel):
    """(pin.Model, pin.Data) equivalent to ``nm`` (see the module docstring for the mapping)."""
    pin = _pin()
    model = pin.Model()
    model.name = nm.name
    Ic = nm.inertia_com
    com = nm.com
    parent = 0
    for j in range(nm.N):
        a = np.asarray(nm.axis[j], dtype=float)
        t = nm.types[j]
        if t == "revolute":
            jm = pin.JointModelRevoluteUnaligned(a)
        elif t == "prismatic":
            jm = pin.JointModelPrismaticUnaligned(a)
        elif t == "helical":
            jm = pin.JointModelHelicalUnaligned(a, float(nm.rho[j]))
        else:
            raise ValueError(f"body {j + 1}: joint type '{t}' has no Pinocchio equivalent")
        placement = pin.SE3(np.eye(3), np.asarray(nm.offset[j], dtype=float))
        jid = model.addJoint(parent, jm, placement, f"joint{j + 1}")
        inertia = pin.Inertia(float(nm.mass[j]), np.asarray(com[j], dtype=float),
                              np.asarray(Ic[j], dtype=float))
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        parent = jid
    model.gravity.linear = np.asarray(nm.gravity, dtype=float)
    model.armature = np.asarray(nm.Ia, dtype=float)     # rnea and crba add I_a q̈, I_a
    return model, model.createData()


def _q(x, pm) -> np.ndarray:
    return np.asarray(x, dtype=float).reshape(pm.nq)


def pin_rnea(pm, pd, q, dq, ddq) -> np.ndarray:
    """τ = H q̈ + h + G by Pinocchio's RNEA (gravity included)."""
    pin = _pin()
    return np.array(pin.rnea(pm, pd, _q(q, pm), _q(dq, pm), _q(ddq, pm)), dtype=float)


def pin_crba(pm, pd, q) -> np.ndarray:
    """H(q) by Pinocchio's CRBA, the full symmetric matrix (CRBA fills the upper triangle)."""
    pin = _pin()
    H = np.array(pin.crba(pm, pd, _q(q, pm)), dtype=float)
    return np.triu(H) + np.triu(H, 1).T


def pin_gravity(pm, pd, q) -> np.ndarray:
    """G(q) by Pinocchio."""
    pin = _pin()
    return np.array(pin.computeGeneralizedGravity(pm, pd, _q(q, pm)), dtype=float)


def pin_aba(pm, pd, q, dq, tau) -> np.ndarray:
    """q̈ = H⁻¹(τ − h − G) by Pinocchio's articulated-body algorithm."""
    pin = _pin()
    return np.array(pin.aba(pm, pd, _q(q, pm), _q(dq, pm), _q(tau, pm)), dtype=float)


def pin_nle(pm, pd, q, dq) -> np.ndarray:
    """h(q, q̇) + G(q), Pinocchio's non-linear effects."""
    pin = _pin()
    return np.array(pin.nonLinearEffects(pm, pd, _q(q, pm), _q(dq, pm)), dtype=float)


def pin_joint_wrenches(pm, pd, q, dq, ddq) -> tuple[np.ndarray, np.ndarray]:
    """(F, M), each (N, 3), base frame, from ``data.f`` after RNEA.

    ``data.f[j]`` is the spatial force that the parent exerts on body j (its whole subtree),
    expressed in joint frame j at the joint origin — our pole O_j — so the base-frame force is
    R_j f_lin and the moment about O_j is R_j f_ang, with R_j = ``data.oMi[j].rotation``.
    Pinocchio's RNEA fills ``data.liMi`` but leaves ``data.oMi`` stale, so the placements are
    recomputed by forward kinematics (which leaves ``data.f`` alone; it is copied first anyway).
    """
    pin = _pin()
    qq = _q(q, pm)
    pin.rnea(pm, pd, qq, _q(dq, pm), _q(ddq, pm))
    n = pm.njoints - 1
    f = [(np.array(pd.f[j + 1].linear), np.array(pd.f[j + 1].angular)) for j in range(n)]
    pin.forwardKinematics(pm, pd, qq)
    F = np.empty((n, 3))
    M = np.empty((n, 3))
    for j in range(n):
        R = pd.oMi[j + 1].rotation
        F[j] = R @ f[j][0]
        M[j] = R @ f[j][1]
    return F, M


def pin_forward_kinematics(pm, pd, q) -> tuple[np.ndarray, np.ndarray]:
    """Orientations (N, 3, 3) and origins (N, 3) of the joint frames, base frame."""
    pin = _pin()
    pin.forwardKinematics(pm, pd, _q(q, pm))
    n = pm.njoints - 1
    A = np.array([pd.oMi[j + 1].rotation for j in range(n)]).reshape(n, 3, 3)
    r = np.array([pd.oMi[j + 1].translation for j in range(n)]).reshape(n, 3)
    return A, r


def add_tip_frame(pm, nm) -> int:
    """Add the tip frame (the model's tool on the last joint) to ``pm``; its frame id (make a
    new Data afterwards)."""
    pin = _pin()
    t = np.zeros(3) if nm.tool_offset is None else np.asarray(nm.tool_offset, float)
    R = np.eye(3) if nm.tool_rotation is None else np.asarray(nm.tool_rotation, float)
    return pm.addFrame(pin.Frame("anadyn_tip", pm.njoints - 1, 0, pin.SE3(R, t),
                                 pin.FrameType.OP_FRAME))


def pin_tip(pm, pd, fid, q, dq) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(T 4×4, J 6×N, J̇ q̇) of frame ``fid``, LOCAL_WORLD_ALIGNED: forwardKinematics,
    computeJointJacobians, getFrameJacobian and getFrameJacobianTimeVariation."""
    pin = _pin()
    q, dq = _q(q, pm), _q(dq, pm)
    pin.forwardKinematics(pm, pd, q, dq)
    pin.updateFramePlacements(pm, pd)
    pin.computeJointJacobians(pm, pd, q)
    J = np.array(pin.getFrameJacobian(pm, pd, fid, pin.LOCAL_WORLD_ALIGNED)).reshape(6, -1)
    pin.computeJointJacobiansTimeVariation(pm, pd, q, dq)
    dJ = np.array(pin.getFrameJacobianTimeVariation(pm, pd, fid, pin.LOCAL_WORLD_ALIGNED)
                  ).reshape(6, -1)
    return np.array(pd.oMf[fid].homogeneous), J, dJ @ dq


def pin_rnea_derivatives(pm, pd, q, dq, ddq) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(∂τ/∂q, ∂τ/∂q̇, ∂τ/∂q̈) by computeRNEADerivatives."""
    pin = _pin()
    n = pm.nv
    a, b, c = pin.computeRNEADerivatives(pm, pd, _q(q, pm), _q(dq, pm), _q(ddq, pm))
    return tuple(np.array(x).reshape(n, n) for x in (a, b, c))


def pin_aba_derivatives(pm, pd, q, dq, tau) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ = H⁻¹) by computeABADerivatives."""
    pin = _pin()
    pin.computeABADerivatives(pm, pd, _q(q, pm), _q(dq, pm), _q(tau, pm))
    n = pm.nv
    M = np.array(pd.Minv).reshape(n, n)
    M = np.triu(M) + np.triu(M, 1).T       # Pinocchio fills the upper triangle
    return np.array(pd.ddq_dq).reshape(n, n), np.array(pd.ddq_dv).reshape(n, n), M
