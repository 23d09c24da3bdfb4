"""Quasi-velocities and quasi-accelerations (eqs. 1.8–1.10), and the accelerations of the poles.

In frame-i components (ω_0 = ω̇_0 = 0):

    ω_i  = D_iᵀ ω_{i−1} + a_i q̇_i                                    (1.8)
    ω̇_i  = D_iᵀ ω̇_{i−1} + a_i q̈_i + q̇_i (ω_i × a_i)                  (1.9–1.10)

(the a_i terms only for rotating joints), and the acceleration of the pole O_i,
r̈_i = r̈_{i−1} + R̈_i with R_i = offset_i + ρ_i q_i a_i fixed in frame i−1:

    r̈_i = D_iᵀ [ r̈_{i−1} + ω̇_{i−1} × R_i + ω_{i−1} × (ω_{i−1} × R_i)
                 + ρ_i (2 q̇_i ω_{i−1} × a_i + q̈_i a_i) ]

Gravity enters as r̈_0 = −g (d'Alembert), so that the same recursion gives G.
"""
from __future__ import annotations

from dataclasses import dataclass

from anadyn.kinematics.frames import Frames
from anadyn.model.model import Model
from anadyn.symbolic.notation import ddq, dq


@dataclass(frozen=True)
class Motion:
    """The outward pass over one algebra: ω_i (quasi-velocities ω_i^ξ), ω̇_i (quasi-accelerations
    ω̇_i^ξ) and the pole accelerations r̈_i (r̈_0 = −g when gravity is on), each in frame-i
    components, i = 0..N."""

    omega: tuple      # ω_i, i = 0..N (algebra values)
    domega: tuple     # ω̇_i
    ddr: tuple        # r̈_i


def forward(model: Model, fr: Frames, alg, *, accelerations: bool = True,
            gravity: bool = True) -> Motion:
    """Run 1.8–1.10 and the pole accelerations over ``alg``, i = 1..N (module docstring):

        ω_i  = D_iᵀ ω_{i−1} + a_i q̇_i                                    (1.8)
        ω̇_i  = D_iᵀ ω̇_{i−1} + a_i q̈_i + q̇_i (ω_i × a_i)                  (1.9–1.10)
        r̈_i  = D_iᵀ [r̈_{i−1} + ω̇_{i−1} × R_i + ω_{i−1} × (ω_{i−1} × R_i)
                     + ρ_i (2 q̇_i ω_{i−1} × a_i + q̈_i a_i)]

    (ω_i = ω_{i−1}, ω̇_i = ω̇_{i−1} for a prismatic joint), named ``w{i}``, ``dw{i}``,
    ``ddr{i}``.  ``accelerations=False`` sets q̈ = 0 (the h-pass), ``gravity=False`` drops
    r̈_0 = −g.
    """
    w, dw = [alg.zero()], [alg.zero()]
    ddr = [alg.const(tuple(-x for x in fr.gravity[0])) if gravity else alg.zero()]
    for i, b in enumerate(model.bodies, start=1):
        a, D, R, rho = fr.axis[i], fr.D[i], fr.R[i], fr.rho[i]
        wp, dwp = w[-1], dw[-1]
        acc = alg.add(ddr[-1], alg.crossc(dwp, R), alg.cross(wp, alg.crossc(wp, R)))
        if rho != 0:
            extra = [alg.scale(alg.mulvar(alg.crossc(wp, a), dq(i)), 2 * rho)]
            if accelerations:
                extra.append(alg.scale(alg.var(a, ddq(i)), rho))
            acc = alg.add(acc, *extra)
        ddr.append(alg.name(alg.matT(D, acc), f"ddr{i}", "acc"))
        if b.joint.type.rotates:
            wi = alg.name(alg.add(alg.matT(D, wp), alg.var(a, dq(i))), f"w{i}", "omega")
            terms = [alg.matT(D, dwp), alg.mulvar(alg.crossc(wi, a), dq(i))]
            if accelerations:
                terms.append(alg.var(a, ddq(i)))
            dwi = alg.name(alg.add(*terms), f"dw{i}", "domega")
        else:
            wi, dwi = wp, dwp
        w.append(wi)
        dw.append(dwi)
    return Motion(tuple(w), tuple(dw), tuple(ddr))
