"""Subsystem masses m_j, bold first moments **m**_j (eq. 1.23) and the gravity forces G_j.

    m_j = m_oj + m_o(j+1) + … + m_oN
    **m**_j = m_cj c_j + m_{j+1} R_{j+1} + **m**_{j+1},   **m**_N = m_cN c_N        (1.23)

in frame-j components, **m**_{j+1} brought from frame j+1 by D_{j+1}.  **m**_j is the first mass
moment of the subsystem "body j and all after it" about the pole O_j.  Gravity acts on that
subsystem as the force m_j g at its mass centre; the joint must supply (eqs. 1.1–1.2, gravity terms)

    F_j^G = −m_j g,   M_j^G = −**m**_j × g   (= g **m**_j × y for g = −g y),

and the generalized gravity force is their driving component
G_j = [rotating] a_j·M_j^G + ρ_j a_j·F_j^G (``JointType.drive``).
"""
from __future__ import annotations

from dataclasses import dataclass

import symengine as se

from anadyn.kinematics.frames import Frames
from anadyn.model.model import Model
from anadyn.symbolic.algebra import PlainAlgebra, _cross, _mat
from anadyn.symbolic.defs import Defs


@dataclass(frozen=True)
class Moments:
    """The subsystem masses m_j, bold first moments **m**_j (frame j, eq. 1.23) and the generalized
    gravity forces G_j, j = 1..N (index 0 unused)."""

    m: tuple        # m_j, j = 1..N (index 0 unused)
    mb: tuple       # **m**_j in frame j
    G: tuple        # G_j


def subsystem_moments(model: Model, fr: Frames, defs: Defs) -> Moments:
    """m_j = m_oj + … + m_oN, **m**_j = m_cj c_j + m_{j+1} R_{j+1} + D_{j+1} **m**_{j+1} (1.23;
    **m**_{N+1} = 0) and G_j = [rotating] a_j·M_j^G + ρ_j a_j·F_j^G with F_j^G = −m_j g,
    M_j^G = −**m**_j × g (g in frame j), each named in ``defs`` (module docstring)."""
    N = model.N
    alg = PlainAlgebra(defs, fr.pairs)
    m = [None] * (N + 2)
    mb = [None] * (N + 2)
    m[N + 1] = se.Integer(0)
    mb[N + 1] = (se.Integer(0),) * 3
    for j in range(N, 0, -1):
        b = model.bodies[j - 1]
        # flat sums, so that the same sum met anywhere else is recognised as m_j
        m[j] = defs.define(f"m{j}", se.Add(*[x.mass for x in model.bodies[j - 1:]]),
                           kind="mass", latex=f"m_{{{j}}}")
        v = tuple(se.sympify(b.first_moment[k]) + m[j + 1] * fr.R[j + 1][k]
                  + _mat(fr.D[j + 1], mb[j + 1])[k] for k in range(3))
        mb[j] = tuple(alg.define(f"mb{j}{ax}", x, "moment") for ax, x in zip("xyz", v))
    G = [None]
    for j in range(1, N + 1):
        g = fr.gravity[j]
        FG = tuple(-m[j] * x for x in g)
        MG = tuple(-x for x in _cross(mb[j], g))
        b = model.bodies[j - 1]
        G.append(alg.simp(b.joint.type.drive(fr.axis[j], FG, MG, fr.rho[j], alg)))
    return Moments(tuple(m[:N + 1]), tuple(mb[:N + 1]), tuple(G))
