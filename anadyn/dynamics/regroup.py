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
import math
from fractions import Fraction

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
        if b.turn is not None:                    # to frame j−1: B P Bᵀ, B μa (turned body)
            B = tuple(tuple(se.sympify(x) for x in row) for row in b.turn)
            give_I = tuple(tuple(se.expand(sum(B[r][u] * give_I[u][v] * B[c][v]
                                               for u in range(3) for v in range(3)))
                                 for c in range(3)) for r in range(3))
            give_s = tuple(se.expand(sum(B[r][u] * give_s[u] for u in range(3)))
                           for r in range(3))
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
    k = [None] + [None if b.turn is not None else _aligned(tuple(se.sympify(x)
                                                                for x in b.joint.axis))
                  for b in model.bodies]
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
        # E_rc as the integer 1 or 0: a Python bool would enter SymEngine as the Boolean True
        I2 = tuple(tuple(se.expand(I[r][c] - 2 * sp * int(r == c) + s[r] * p[c] + p[r] * s[c]
                                   + m * (pp * int(r == c) - p[r] * p[c])) for c in range(3))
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


def _fraction(x) -> Fraction | None:
    """The exact value of a SymEngine number (a float by its binary value); None if not one."""
    x = se.sympify(x)
    if not x.is_Number:
        return None
    if isinstance(x, (se.Integer, se.Rational)):
        return Fraction(str(x))
    return Fraction(float(x))


def _number(num: Fraction, den2: Fraction):
    """num/√den2 as a SymEngine number: exact where √den2 is rational, a float otherwise."""
    if num == 0:
        return ZERO
    r = (_isqrt(den2.numerator), _isqrt(den2.denominator))
    if None not in r:
        v = num * Fraction(r[1], r[0])
        return se.Rational(v.numerator, v.denominator)
    return se.Float(float(num) / math.sqrt(den2))


def _isqrt(n: int) -> int | None:
    k = math.isqrt(n)
    return k if k * k == n else None


def _dotf(u, v) -> Fraction:
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def _crossf(u, v) -> tuple:
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def _foot(P1, a1, P2, a2):
    """(t, u): the feet P1 + t a1, P2 + u a2 of the common normal of two skew or intersecting
    lines (unit directions, not parallel)."""
    w = tuple(x - y for x, y in zip(P1, P2))
    b, d, e = _dotf(a1, a2), _dotf(a1, w), _dotf(a2, w)
    den = 1 - b * b
    return (b * e - d) / den, (e - b * d) / den


def reframe(model: Model) -> Model:
    """The same chain in modified Denavit–Hartenberg frames (same τ; :class:`~anadyn.model.
    model.Body` ``turn``, a code candidate of :mod:`anadyn.derivation`):
    every rotating joint's axis becomes the z axis of its body's frame, that frame's x axis the
    common normal with the next rotating axis, and the poles slide along the axes to the feet
    of the common normals, so that D_j = B_j Rot(e_z, q_j + θ_j) with B_j = Rx(α_j) where the
    previous frame has an axis perpendicular to a_j (4 products for D_j, against a Rodrigues
    matrix for an oblique axis), a_j·M_j = M_j^z and the offsets R_j = a x + d z.

    With C_j the constant rotation from frame j' to frame j (C_j = C_{j−1} for a prismatic
    joint, C_0 = E), a body's quantities are re-expressed: a_j' = C_jᵀ a_j, R_j' = C_{j−1}ᵀ R_j,
    s_j' = C_jᵀ s_j, I_j' = C_jᵀ I_j C_j, after the pole slide O_j' = O_j + t_j a_j of
    :func:`shift_poles` (R_j += t_j a_j, R_{j+1} −= t_j a_j, s −= m p, I about the new pole);
    then D_j' = C_{j−1}ᵀ D_j C_j = C_{j−1}ᵀ C_j Rot(e_z, q_j).  O_j goes to the foot on axis j
    of the common normal with axis j − 1 (both rotating; the projection of O_{j−1}' for
    parallel axes), else with axis j + 1.  Exact arithmetic decides which entries are 0; the
    others are exact where rational, floats otherwise.

    The tip transform is dropped (the twin serves the joint-space functions only).  ``model``
    itself where it is not all numbers (exact unit axes) or has no rotating joint."""
    N = model.N
    bodies = model.bodies
    vals = [[_fraction(x) for x in (*b.joint.axis, *b.offset, b.mass, *b.first_moment,
                                    *(y for row in b.inertia for y in row))]
            for b in bodies]
    if any(v is None for row in vals for v in row) or any(b.turn is not None for b in bodies):
        return model
    a = [None] + [tuple(v[0:3]) for v in vals]
    off = [None] + [tuple(v[3:6]) for v in vals]
    rot = [None] + [b.joint.type.rotates for b in bodies]
    if any(_dotf(a[j], a[j]) != 1 for j in range(1, N + 1)) or not any(rot[1:]):
        return model
    P = [(Fraction(0),) * 3]                     # the poles at q = 0, base frame
    for j in range(1, N + 1):
        P.append(tuple(x + y for x, y in zip(P[-1], off[j])))
    t = [Fraction(0)] * (N + 2)                  # the slides O_j' = O_j + t_j a_j
    O = list(P)
    for j in range(1, N + 1):
        if not rot[j]:
            continue
        if j > 1 and rot[j - 1]:
            n = _crossf(a[j - 1], a[j])
            if any(n):
                t[j] = _foot(O[j - 1], a[j - 1], P[j], a[j])[1]
            else:
                t[j] = _dotf(a[j], tuple(x - y for x, y in zip(O[j - 1], P[j])))
        elif j < N and rot[j + 1] and any(_crossf(a[j], a[j + 1])):
            t[j] = _foot(P[j], a[j], P[j + 1], a[j + 1])[0]
        O[j] = tuple(x + t[j] * y for x, y in zip(P[j], a[j]))
    # the frames: columns (vector, squared norm), x along the common normals
    E3 = [((Fraction(1), Fraction(0), Fraction(0)), Fraction(1)),
          ((Fraction(0), Fraction(1), Fraction(0)), Fraction(1)),
          ((Fraction(0), Fraction(0), Fraction(1)), Fraction(1))]
    C = [E3]
    for j in range(1, N + 1):
        if not rot[j]:
            C.append(C[-1])
            continue
        k = next((i for i in range(j + 1, N + 1) if rot[i]), None)
        n = _crossf(a[j], a[k]) if k is not None else (0, 0, 0)
        if not any(n) and k == j + 1:
            # parallel axes: x along the perpendicular between them where that turns frame j
            # by a multiple of π/2 (a phase sin(q_j + θ_j) cost more time than the offset
            # component it saves)
            v = tuple(x - y for x, y in zip(O[k], O[j]))
            n = tuple(x - _dotf(v, a[j]) * y for x, y in zip(v, a[j]))
            c = next((c for c, _ in C[-1] if _dotf(c, a[j]) == 0), None)
            if c is not None and _dotf(n, c) != 0 and any(_crossf(n, c)):
                n = (0, 0, 0)
        if not any(n):
            c = next((c for c, _ in C[-1] if _dotf(c, a[j]) == 0), None)
            n = c if c is not None else _crossf(a[j], E3[min(range(3),
                                                             key=lambda i: abs(a[j][i]))][0])
        x = (tuple(n), _dotf(n, n))
        C.append([x, (_crossf(a[j], x[0]), x[1]), (a[j], Fraction(1))])

    def comps(frame, v):
        return tuple(_number(_dotf(c, v), n2) for c, n2 in frame)

    out = []
    for j, b in enumerate(bodies, start=1):
        Cp, Cj = C[j - 1], C[j]
        R = tuple(off[j][r] + t[j] * a[j][r] - (t[j - 1] * a[j - 1][r] if j > 1 else 0)
                  for r in range(3))
        v = vals[j - 1]
        m, s = v[6], tuple(v[7:10])
        I = [v[10:13], v[13:16], v[16:19]]
        p = tuple(t[j] * x for x in a[j])
        sp, pp = _dotf(s, p), _dotf(p, p)
        I2 = [[I[r][c] - 2 * sp * (r == c) + s[r] * p[c] + p[r] * s[c]
               + m * (pp * (r == c) - p[r] * p[c]) for c in range(3)] for r in range(3)]
        s2 = tuple(s[r] - m * p[r] for r in range(3))
        It = tuple(tuple(_number(_dotf(cu, tuple(_dotf(I2[r], cv) for r in range(3))), nu * nv)
                         for cv, nv in Cj) for cu, nu in Cj)
        fields = dict(offset=comps(Cp, R), first_moment=comps(Cj, s2), inertia=It)
        if rot[j]:
            # C̃_j = [c, a_j × c, a_j] with c the first axis of frame j−1 perpendicular to a_j:
            # B_j = C_{j−1}ᵀ C̃_j (row of c: e_xᵀ), θ_j the angle from c to x_j about a_j
            c = next((cn for cn in Cp if _dotf(cn[0], a[j]) == 0), Cj[0])
            Ct = [c, (_crossf(a[j], c[0]), c[1]), (a[j], Fraction(1))]
            B = tuple(tuple(_number(_dotf(u, w), nu * nw) for w, nw in Ct) for u, nu in Cp)
            xj, nx = Cj[0]
            phase = (_number(_dotf(c[0], xj), c[1] * nx),
                     _number(_dotf(_crossf(c[0], xj), a[j]), c[1] * nx))
            fields.update(turn=B, phase=phase, joint=dataclasses.replace(
                b.joint, axis=(ZERO, ZERO, se.Integer(1))))
        else:
            fields.update(joint=dataclasses.replace(b.joint, axis=comps(Cp, a[j])))
        out.append(dataclasses.replace(b, **fields))
    return dataclasses.replace(model, bodies=tuple(out), tool=None)


def has_oblique_axes(model: Model) -> bool:
    """Whether some rotating joint's axis is not ±x, ±y or ±z."""
    return any(b.joint.type.rotates and _aligned(tuple(se.sympify(x) for x in b.joint.axis)) is None
               for b in model.bodies)
