"""Regrouping of inertial parameters: an equivalent model with fewer non-zero parameters.

The joint torques depend on each body's parameters (m_j, first moment **s**_j = m_j O_jC_j, inertia
I_j about the pole) only through some combinations.  Going from the last body to the first,
parts of body j that move with body j−1 anyway are handed to body j−1 (for j = 1, to the base,
where they do nothing):

* revolute joint, axis a along a frame axis k (the tensor α(E − a aᵀ) is unchanged by a rotation
  about a and stores no kinetic energy of the relative rotation, since (E − a aᵀ)a = 0):
  α(E − a aᵀ) with α = I_j[p][p] (p the second axis perpendicular to a, so I_j[p][p] becomes 0);
  the mass m_j and the first-moment component μ = **s**_j·a (points on the axis through O_j, a
  point of body j−1) — added to body j−1 about O_{j−1} with O_{j−1}O_j = R_j:
      Δm = m_j,  Δ**s** = m_j R_j + μ a,
      ΔI = m_j(|R_j|² E − R_j R_jᵀ) + 2(R_j·b) E − R_j bᵀ − b R_jᵀ,   b = μ a;
* helical joint (aligned axis): α(E − a aᵀ) only (the pole slides along the axis);
* prismatic joint: the whole inertia tensor I_j (body j does not rotate relative to j−1, and a
  pure inertia does not depend on the point it is attached at).

The regrouped model has the same τ(q, q̇, q̈) — hence the same H, h, G — but not the same joint
reactions; anadyn uses it only to generate code (and checks every generated function against
Pinocchio on the original model).
"""
from __future__ import annotations

import dataclasses

import symengine as se

from anadyn.model.model import Model

ZERO = se.Integer(0)


def _aligned(a):
    nz = [k for k in range(3) if a[k] != 0]
    return nz[0] if len(nz) == 1 and abs(a[nz[0]]) == 1 else None


def _add(M, N_):
    return tuple(tuple(se.expand(M[r][c] + N_[r][c]) for c in range(3)) for r in range(3))


def regroup(model: Model) -> Model:
    """The equivalent model for code generation (rules in the module docstring)."""
    m = [se.sympify(b.mass) for b in model.bodies]
    s = [tuple(se.sympify(x) for x in b.first_moment) for b in model.bodies]
    I = [tuple(tuple(se.sympify(x) for x in row) for row in b.inertia) for b in model.bodies]
    E = ((1, 0, 0), (0, 1, 0), (0, 0, 1))
    for j in range(model.N - 1, -1, -1):
        b = model.bodies[j]
        a = tuple(se.sympify(x) for x in b.joint.axis)
        k = _aligned(a)
        t = b.joint.type.name
        give_I = ((ZERO,) * 3,) * 3
        give_m, give_s = ZERO, (ZERO,) * 3
        if t == "prismatic":
            give_I, I[j] = I[j], ((ZERO,) * 3,) * 3
        elif k is not None:
            p = (k + 2) % 3                      # z → y, x → z, y → x
            alpha = I[j][p][p]
            P = tuple(tuple(alpha * (E[r][c] - a[r] * a[c]) for c in range(3)) for r in range(3))
            I[j] = _add(I[j], tuple(tuple(-x for x in row) for row in P))
            give_I = P
            if t == "revolute":
                mu = s[j][k] * a[k]              # s·a (a = ±e_k)
                give_m, m[j] = m[j], ZERO
                s[j] = tuple(ZERO if r == k else s[j][r] for r in range(3))
                give_s = tuple(mu * a[r] for r in range(3))
        if j == 0:
            continue                              # the base takes it
        R = tuple(se.sympify(x) for x in b.offset)
        RR = sum(x * x for x in R)
        Rb = sum(R[r] * give_s[r] for r in range(3))
        shift = tuple(tuple(give_m * (RR * E[r][c] - R[r] * R[c])
                            + 2 * Rb * E[r][c] - R[r] * give_s[c] - give_s[r] * R[c]
                            for c in range(3)) for r in range(3))
        m[j - 1] = se.expand(m[j - 1] + give_m)
        s[j - 1] = tuple(se.expand(s[j - 1][r] + give_m * R[r] + give_s[r]) for r in range(3))
        I[j - 1] = _add(_add(I[j - 1], give_I), shift)
    bodies = tuple(dataclasses.replace(b, mass=m[i], first_moment=s[i], inertia=I[i])
                   for i, b in enumerate(model.bodies))
    return dataclasses.replace(model, bodies=bodies)



def _slides(model: Model) -> list:
    """The slides t_j (index 1..N, 0 = none) of :func:`shift_poles`, run by run (module
    docstring of that function)."""
    N = model.N
    R = [None] + [[se.sympify(x) for x in b.offset] for b in model.bodies] + [[ZERO] * 3]
    k = [None] + [_aligned(tuple(se.sympify(x) for x in b.joint.axis)) for b in model.bodies]
    sign = [None] + [None if k[j] is None else int(se.sympify(model.bodies[j - 1].joint.axis[k[j]]))
                     for j in range(1, N + 1)]
    t = [ZERO] * (N + 1)
    j = 1
    while j <= N:
        if k[j] is None:
            j += 1
            continue
        p, c = j, k[j]
        while j + 1 <= N and k[j + 1] == c:
            j += 1
        q = j
        j += 1
        vals = [R[i][c] for i in range(p, q + 2)]           # (R_p … R_{q+1})_c
        if not all(v.is_Number for v in vals):
            continue
        counted = [i for i in range(p, q + 2) if 1 < i <= N]
        free = [i for i in range(p, q + 2) if not 1 < i <= N]
        S = sum(vals)
        if free:
            target = {i: ZERO for i in counted}
        else:
            if sum(1 for i in counted if R[i][c] != 0) <= 1:
                continue
            # S stays in one place: an offset with other non-zero components if there is one
            at = max(counted, key=lambda i: (sum(1 for r in range(3) if r != c and R[i][r] != 0),
                                             -i))
            target = {i: (S if i == at else ZERO) for i in counted}
        # c_p = R_p + u_p, c_i = R_i + u_i − u_{i−1}, c_{q+1} = R_{q+1} − u_q (u_i = σ_i t_i)
        u = {}
        if p > 1:
            u[p] = target[p] - R[p][c]
            for i in range(p + 1, q + 1):
                u[i] = target[i] - R[i][c] + u[i - 1]
        else:
            u[q] = R[q + 1][c] - target[q + 1] if q < N else ZERO
            for i in range(q, p, -1):
                u[i - 1] = R[i][c] + u[i] - target[i]
        for i in range(p, q + 1):
            t[i] = se.sympify(u[i]) * sign[i]
    return t


def shift_poles(model: Model) -> Model:
    """The same chain with poles O_j slid along their (frame-aligned) joint axes,
    O_j' = O_j + t_j a_j, so that offset components vanish; the joint torques are unchanged.

    Sliding O_j along a_j changes R_j' = R_j + t_j a_j and R_{j+1}' = R_{j+1} − t_j a_j (a_j has
    the same components in frames j−1 and j), and moves the moment about the pole by
    (t_j a_j) × F_j, whose a_j-component vanishes: Q_j = [rotating] a_j·M_j + ρ_j a_j·F_j stays.
    Body j's parameters are taken about the new pole, p = t_j a_j:

        s' = s − m p,   I' = I − 2(s·p) E + s pᵀ + p sᵀ + m(|p|² E − p pᵀ).

    The slides act run by run: in a maximal run j = p..q of consecutive joints whose axes lie
    along the same frame axis k (numeric offsets), the components (R_p)_k … (R_{q+1})_k can be
    made anything with the same sum.  R_1 costs nothing (ω_0 = ω̇_0 = 0) and R_{N+1} does not
    enter τ; with one of them in the run every other component is made zero, otherwise the sum
    is put in one place, and only where that leaves fewer non-zero components.  A tool transform
    is re-expressed from the new O_N."""
    N = model.N
    t = _slides(model)
    if all(x == 0 for x in t):
        return model
    axes = [None] + [tuple(se.sympify(x) for x in b.joint.axis) for b in model.bodies]
    R = [None] + [[se.sympify(x) for x in b.offset] for b in model.bodies]
    for j in range(1, N + 1):
        R[j] = [R[j][r] + t[j] * axes[j][r] - (t[j - 1] * axes[j - 1][r] if j > 1 else ZERO)
                for r in range(3)]
    bodies = []
    for j, b in enumerate(model.bodies, start=1):
        p = tuple(se.expand(t[j] * x) for x in axes[j])
        m = se.sympify(b.mass)
        s = tuple(se.sympify(x) for x in b.first_moment)
        I = tuple(tuple(se.sympify(x) for x in row) for row in b.inertia)
        sp = sum(s[r] * p[r] for r in range(3))
        pp = sum(x * x for x in p)
        I2 = tuple(tuple(se.expand(I[r][c] - 2 * sp * (r == c) + s[r] * p[c] + p[r] * s[c]
                                   + m * (pp * (r == c) - p[r] * p[c])) for c in range(3))
                   for r in range(3))
        s2 = tuple(se.expand(s[r] - m * p[r]) for r in range(3))
        bodies.append(dataclasses.replace(b, offset=tuple(R[j]), first_moment=s2, inertia=I2))
    out = dataclasses.replace(model, bodies=tuple(bodies))
    if model.tool is not None and t[N] != 0:
        tt, Rt = model.tool
        a = axes[N]
        out = dataclasses.replace(out, tool=(tuple(se.expand(se.sympify(tt[r]) - t[N] * a[r])
                                                   for r in range(3)), Rt))
    return out
