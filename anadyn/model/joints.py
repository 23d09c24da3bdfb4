"""The joint types, in one place.

Every kinematic pair anadyn knows is described by two facts about its single coordinate q_j and
its unit axis a_j (constant in frame j−1 and in frame j):

* ``rotates``: body j turns about a_j through the pole O_j by the angle q_j;
* ``rho``: the pole O_j slides along a_j by ρ·q_j, so that R_j = offset_j + ρ·q_j·a_j.

=========  =======  ================  ==========================================
type       rotates  ρ                 driving component (eq. 1.1–1.2 projected)
=========  =======  ================  ==========================================
revolute   yes      0                 Q_j = a_j·M_j                (moment)
prismatic  no       1                 Q_j = a_j·F_j                (force)
helical    yes      h/(2π)            Q_j = a_j·M_j + ρ a_j·F_j    (moment)
=========  =======  ================  ==========================================

The helical row is the power-conjugate drive of a screw pair with u = h·θ/(2π): the virtual work
of F_j, M_j on (δθ a_j, ρ δθ a_j) is (a_j·M_j + ρ a_j·F_j)·δθ.  :meth:`JointType.drive` is that
last column, written once: the joint forces, the gravity forces G_j and the columns of H all
project their wrenches on the drive through it.
"""
from __future__ import annotations

from dataclasses import dataclass

import symengine as se


@dataclass(frozen=True)
class JointType:
    """One kind of kinematic pair (module docstring): its name, whether body j turns about a_j
    (``rotates``), whether it needs a pitch h, and the SI units of its drive Q_j and its
    coordinate q_j; :meth:`drive` and :meth:`rho` are its two facts."""

    name: str
    rotates: bool
    needs_pitch: bool
    unit: str          # SI unit of the drive Q_j
    coordinate: str    # SI unit of q_j

    def drive(self, a, F, M, rho, alg=None):
        """The driving component of the wrench (F, M) at joint j (module docstring):

            Q_j = [rotates] a·M + ρ a·F
                = a·M (revolute),  a·F (prismatic, ρ = 1),  a·M + (h/2π) a·F (helical).

        ``rho`` is ρ_j as the caller names it (a number or a defined symbol); a term whose ρ is
        0 is left out.  ``alg`` supplies ``dot(a, v)``, ``sscale(s, k)`` (= k s) and
        ``sadd(*s)`` for the caller's kind of value (the algebras of
        :mod:`anadyn.symbolic.algebra`); by default plain SymEngine scalars.
        """
        alg = alg or _PLAIN
        parts = []
        if self.rotates:
            parts.append(alg.dot(a, M))
        if rho != 0:
            parts.append(alg.sscale(alg.dot(a, F), rho))
        return alg.sadd(*parts)

    def rho(self, pitch) -> se.Basic:
        """ρ in R_j = offset_j + ρ q_j a_j."""
        if self.name == "prismatic":
            return se.Integer(1)
        if self.name == "helical":
            return pitch / (2 * se.pi)
        return se.Integer(0)


class _Scalars:
    """Plain SymEngine scalars for :meth:`JointType.drive`."""

    @staticmethod
    def dot(a, v):
        """The scalar product a·v."""
        return a[0] * v[0] + a[1] * v[1] + a[2] * v[2]

    @staticmethod
    def sscale(s, k):
        """The scalar s times k."""
        return k * s

    @staticmethod
    def sadd(*ss):
        """The sum of scalars s_1 + s_2 + …."""
        return se.Add(*ss)


_PLAIN = _Scalars()

JOINT_TYPES: dict[str, JointType] = {
    "revolute": JointType("revolute", rotates=True, needs_pitch=False, unit="N·m",
                          coordinate="rad"),
    "prismatic": JointType("prismatic", rotates=False, needs_pitch=False, unit="N", coordinate="m"),
    "helical": JointType("helical", rotates=True, needs_pitch=True, unit="N·m", coordinate="rad"),
}
# Accepted spellings in a description.
ALIASES = {"continuous": "revolute", "screw": "helical", "rotational": "revolute",
           "translational": "prismatic", "R": "revolute", "P": "prismatic", "H": "helical"}


def joint_type(name: str) -> JointType | None:
    """The :class:`JointType` of a type name or an accepted alias (``continuous``, ``screw``,
    ``R``, ``P``, ``H``, …), or None for an unknown name."""
    name = ALIASES.get(name, name)
    return JOINT_TYPES.get(name)
