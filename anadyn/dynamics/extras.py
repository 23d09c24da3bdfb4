"""The extras of a sealed derivation — energies, drive power, joint reactions — as one result.

:func:`extras` builds them, in one fixed order (the kinetic and potential energy in body-frame
components, the drive power with and without the gyroscopic forces, the joint wrenches), in one
child layer of the derivation's definitions (``dyn.defs.child()``): the derivation itself is
never changed, and every name the extras add lives in ``Extras.defs``.  See
:mod:`anadyn.dynamics.energy` and :mod:`anadyn.dynamics.reactions` for the equations.
"""
from __future__ import annotations

from dataclasses import dataclass

from anadyn.dynamics.energy import Energy, Power, drive_power, energy
from anadyn.dynamics.reactions import Reactions, joint_reactions


@dataclass(frozen=True, eq=False)
class Extras:
    """The extras of one sealed derivation: the energies (body-frame form), the drive power
    W_e = Σ Q_j q̇_j (also with the gyroscopic forces dropped) and the joint reactions, all named
    in one child layer ``defs`` of the derivation's definitions."""

    dynamics: object        # the sealed Dynamics they were built from
    defs: object            # the child layer of definitions they are named in
    energy: Energy          # E_k (body-frame form), E_p, per body
    power: Power            # W_e = Σ Q_j q̇_j, and with the gyroscopic forces dropped
    reactions: Reactions    # F_j, M_j of every joint, driving and reaction parts


def extras(dyn) -> Extras:
    """Energy (body frame), drive power and joint reactions of ``dyn``, in one child layer."""
    defs = dyn.defs.child()
    en = energy(dyn, "body", defs)
    pw = drive_power(dyn, defs)
    rs = joint_reactions(dyn, defs)
    defs.seal()
    return Extras(dyn, defs, en, pw, rs)
