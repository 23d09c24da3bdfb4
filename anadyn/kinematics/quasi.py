"""Quasi-velocities and quasi-accelerations (eqs. 1.8–1.10), and the accelerations of the poles.

In frame-i components (ω_0 = ω̇_0 = 0):

    ω_i  = D_iᵀ ω_{i−1} + a_i q̇_i                                    (1.8)
    ω̇_i  = D_iᵀ ω̇_{i−1} + a_i q̈_i + q̇_i (ω_i × a_i)                  (1.9–1.10)

(the a_i terms only for rotating joints), and the acceleration of the pole O_i,
r̈_i = r̈_{i−1} + R̈_i with R_i = offset_i + ρ_i q_i a_i fixed in frame i−1:

    r̈_i = D_iᵀ [ r̈_{i−1} + ω̇_{i−1} × R_i + ω_{i−1} × (ω_{i−1} × R_i)
                 + ρ_i (2 q̇_i ω_{i−1} × a_i + q̈_i a_i) ]

Gravity enters as r̈_0 = −g (d'Alembert), so that the same recursion gives G.  Inside the
bracket a_i has its frame-(i−1) components (``Frames.axis_up``: D_i a_i, the same numbers as
in frame i unless body i is turned, :func:`~anadyn.dynamics.regroup.reframe`).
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
    #: W_i = [ω̇_i]ₓ + [ω_i]ₓ² (so that W_i v = ω̇_i × v + ω_i × (ω_i × v)), i = 0..N, with
    #: ``spin=True`` only; empty otherwise
    spin: tuple = ()


def spin_tensor(alg, w, dw, i: int):
    """W_i = [ω̇_i]ₓ + [ω_i]ₓ² = [ω̇_i]ₓ + ω_i ω_iᵀ − |ω_i|² E, its entries named ``W{i}xy`` …
    (plain algebra): W_i v = ω̇_i × v + ω_i × (ω_i × v) costs 9 products for any v, against 18
    for the two cross products."""
    sq = [w[k] ** 2 for k in range(3)]
    W = [[None] * 3 for _ in range(3)]
    for r in range(3):
        for c in range(3):
            if r == c:
                W[r][c] = -sum(sq[k] for k in range(3) if k != r)
            else:
                m = 3 - r - c                       # [ω̇]ₓ[r][c] = ∓ω̇_m
                sign = 1 if (r, c) in ((1, 0), (2, 1), (0, 2)) else -1
                W[r][c] = w[r] * w[c] + sign * dw[m]
    return tuple(tuple(alg.define(f"W{i}{'xyz'[r]}{'xyz'[c]}{alg.tag}", W[r][c], "spin")
                       for c in range(3)) for r in range(3))


def forward(model: Model, fr: Frames, alg, *, accelerations: bool = True,
            gravity: bool = True, spin: bool = False) -> Motion:
    """Run 1.8–1.10 and the pole accelerations over ``alg``, i = 1..N (module docstring):

        ω_i  = D_iᵀ ω_{i−1} + a_i q̇_i                                    (1.8)
        ω̇_i  = D_iᵀ ω̇_{i−1} + a_i q̈_i + q̇_i (ω_i × a_i)                  (1.9–1.10)
        r̈_i  = D_iᵀ [r̈_{i−1} + ω̇_{i−1} × R_i + ω_{i−1} × (ω_{i−1} × R_i)
                     + ρ_i (2 q̇_i ω_{i−1} × a_i + q̈_i a_i)]

    (ω_i = ω_{i−1}, ω̇_i = ω̇_{i−1} for a prismatic joint), named ``w{i}``, ``dw{i}``,
    ``ddr{i}``.  ``accelerations=False`` sets q̈ = 0 (the h-pass), ``gravity=False`` drops
    r̈_0 = −g.  ``spin=True`` (plain algebra) writes ω̇_{i−1} × R_i + ω_{i−1} × (ω_{i−1} × R_i) as
    W_{i−1} R_i with the named spin tensors W_i of :func:`spin_tensor` (also kept for the force
    recursion).
    """
    w, dw = [alg.zero()], [alg.zero()]
    zero3 = (alg.zero(),) * 3
    W = [zero3]
    ddr = [alg.const(tuple(-x for x in fr.gravity[0])) if gravity else alg.zero()]
    for i, b in enumerate(model.bodies, start=1):
        a, D, R, rho = fr.axis[i], fr.D[i], fr.R[i], fr.rho[i]
        up = fr.axis_up[i] if fr.axis_up else a          # a_i in frame i−1
        wp, dwp = w[-1], dw[-1]
        if spin:
            acc = alg.add(ddr[-1], alg.mat(W[-1], R))
        else:
            acc = alg.add(ddr[-1], alg.crossc(dwp, R), alg.cross(wp, alg.crossc(wp, R)))
        if rho != 0:
            extra = [alg.scale(alg.mulvar(alg.crossc(wp, up), dq(i)), 2 * rho)]
            if accelerations:
                extra.append(alg.scale(alg.var(up, ddq(i)), rho))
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
        if spin:
            W.append(spin_tensor(alg, wi, dwi, i) if b.joint.type.rotates else W[-1])
    return Motion(tuple(w), tuple(dw), tuple(ddr), tuple(W) if spin else ())
