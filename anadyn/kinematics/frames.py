"""Frames and direction cosines (the paper's Tables 1–2, generalised to any axis).

All body frames are parallel to the base frame at q = 0, so joint j is fully described by its
unit axis a_j.  The rotation from frame j to frame j−1 is D_j = Rot(a_j, q_j) (identity for a
prismatic joint): its entries are the direction cosines η_{j−1}·ξ_j between consecutive frames,
for an axis along ±x, ±y, ±z exactly the paper's Table 1 (0, ±1, c_j, ±s_j); for any other axis
Rodrigues' formula  D = c E + s [a]_× + (1 − c) a aᵀ, each entry a named definition.

Also here: the direction cosines ξ_j·η of frame j with the base axis η along which gravity acts
(x_5^y, y_5^y, z_5^y, …), propagated by ξ-components u_j = D_jᵀ u_{j−1}; and the direction
cosines between any two frames, ξ_ji^η = ξ_j·η_i = (D_{i+1} ⋯ D_j)_{ηξ} (x_51^z), written out in
s_j, c_j (:func:`relative_rotation`, :func:`product_cosines`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import symengine as se

from anadyn.model.model import Model
from anadyn.symbolic.algebra import Factored
from anadyn.symbolic.compact import _powers
from anadyn.symbolic.defs import CONFIG, Defs
from anadyn.symbolic.notation import AXES, q
from anadyn.symbolic.trig import normal_form

ONE, ZERO = se.Integer(1), se.Integer(0)
EYE = ((ONE, ZERO, ZERO), (ZERO, ONE, ZERO), (ZERO, ZERO, ONE))


@dataclass(frozen=True)
class Frames:
    """Configuration-level kinematics of a chain (index 0 = base, 1..N bodies; 0 unused)."""

    D: tuple            # D[j]: frame j → frame j−1 rotation (3×3 tuples)
    axis: tuple         # a_j, frame j (= frame j−1 unless the body is turned)
    rho: tuple          # ρ_j (0, 1, h/2π)
    R: tuple            # R_j = offset_j + ρ_j q_j a_j, frame j−1 (R[N+1] = 0)
    pairs: tuple        # ((s_j, c_j), …) of rotating joints
    gravity: tuple      # g expressed in frame j, j = 0..N
    angle_sums: tuple = ()   # ((S, C, s_j, c_j, S', C'), …): S' = sin(θ + q_j) for parallel axes
    axis_up: tuple = ()      # a_j in frame j−1, D_j a_j (= axis[j] unless body j is turned)


def _is_axis_aligned(a):
    nz = [i for i in range(3) if a[i] != 0]
    return len(nz) == 1 and abs(a[nz[0]]) == 1


def rotation(a, s, c):
    """Rot(a, q) with s = sin q, c = cos q: c E + s [a]_× + (1 − c) a aᵀ."""
    ax = [[ZERO, -a[2], a[1]], [a[2], ZERO, -a[0]], [-a[1], a[0], ZERO]]
    return tuple(tuple(se.expand((c if r == k else ZERO) + s * ax[r][k] + (1 - c) * a[r] * a[k])
                       for k in range(3)) for r in range(3))


def build_frames(model: Model, defs: Defs) -> Frames:
    """The configuration-level kinematics of ``model`` (module docstring), its quantities named
    in ``defs``:

    * s_j = sin q_j, c_j = cos q_j of every rotating joint, and D_j = Rot(a_j, q_j) (E for a
      prismatic joint; an oblique axis's entries named x_{j,j−1}^y, …); D_{N+1} = E; for a
      turned body (``Body.turn``) D_j = B_j Rot(a_j, q_j + θ_j), a
      :class:`~anadyn.symbolic.algebra.Factored` product (:func:`_turned`);
    * ρ_j (named ``rho{j}`` when symbolic) and R_j = offset_j + ρ_j q_j a_j (frame j−1),
      R_{N+1} = 0;
    * the direction cosines ξ_j^η = (D_1 ⋯ D_j)_{ηξ} with the base axes of every frame j that
      a rotating joint leads into;
    * gravity in every frame, g_j = D_jᵀ g_{j−1} (for g along a base axis η: g times the paper's
      cosines x_j^η, y_j^η, z_j^η);
    * the sines and cosines of sums of angles of consecutive parallel axes (Table 2)."""
    N = model.N
    D, axis, up, rho, R, pairs = [EYE], [None], [None], [ZERO], [None], []
    for j, b in enumerate(model.bodies, start=1):
        a = tuple(se.sympify(x) for x in b.joint.axis)
        axis.append(a)
        r = se.sympify(b.joint.rho)
        if not r.is_Number:                     # ρ_j = h/(2π): named once, not divided each time
            r = defs.define(f"rho{j}", r, kind="param", latex=f"\\rho_{{{j}}}")
        rho.append(r)
        if b.joint.type.rotates:
            if b.turn is not None:
                M, s, c = _turned(defs, j, b, a)
                pairs.append((s, c))
            else:
                s = defs.define(f"s{j}", se.sin(q(j)), kind="trig", latex=f"s_{{{j}}}")
                c = defs.define(f"c{j}", se.cos(q(j)), kind="trig", latex=f"c_{{{j}}}")
                pairs.append((s, c))
                M = rotation(a, s, c)
                if not _is_axis_aligned(a):
                    M = tuple(tuple(defs.define(f"{AXES[k]}{j}{j - 1}{AXES[r_]}", M[r_][k],
                                                kind="dc",
                                                latex=f"{AXES[k]}_{{{j}{j - 1}}}^{{{AXES[r_]}}}")
                                    for k in range(3)) for r_ in range(3))
            D.append(M)
        else:
            D.append(EYE if b.turn is None else
                     tuple(tuple(se.sympify(x) for x in row) for row in b.turn))
        up.append(a if b.turn is None else
                  tuple(se.expand(sum(se.sympify(b.turn[r_][k]) * a[k] for k in range(3)))
                        for r_ in range(3)))
        off = tuple(se.sympify(x) for x in b.offset)
        R.append(tuple(off[k] + r * q(j) * up[j][k] for k in range(3)))
    R.append((ZERO, ZERO, ZERO))
    D.append(EYE)

    # direction cosines ξ_j·η of every frame with the base axes (the paper's x_5^z, …): named
    # once, so that equations can be written with them (only those used are ever printed)
    A = EYE
    for j in range(1, N + 1):
        if D[j] is EYE:
            continue
        A = compose(A, D[j])
        A = tuple(tuple(defs.define(f"{AXES[k]}{j}{AXES[r]}", A[r][k], kind="dc",
                                    latex=f"{AXES[k]}_{{{j}}}^{{{AXES[r]}}}")
                        for k in range(3)) for r in range(3))

    # gravity in every frame: g = value·(±η) along a base axis gets the paper's cosines ξ_j^η
    g0 = tuple(se.sympify(x) for x in model.gravity)
    nz = [k for k in range(3) if g0[k] != 0]
    grav = [g0]
    if len(nz) == 1:
        eta = AXES[nz[0]]
        u = tuple(ONE if k == nz[0] else ZERO for k in range(3))
        for j in range(1, N + 1):
            u = tuple(defs.define(f"{AXES[k]}{j}{eta}", se.expand(v), kind="dc",
                                  latex=f"{AXES[k]}_{{{j}}}^{{{eta}}}")
                      for k, v in enumerate(_matT(D[j], u)))
            grav.append(tuple(g0[nz[0]] * x for x in u))
    else:
        g = g0
        for j in range(1, N + 1):
            g = tuple(defs.define(f"g{j}{AXES[k]}", se.expand(v), kind="dc")
                      for k, v in enumerate(_matT(D[j], g)))
            grav.append(g)
    return Frames(tuple(D), tuple(axis), tuple(rho), tuple(R), tuple(pairs), tuple(grav),
                  _angle_sums(model, defs, pairs), tuple(up))


def _turned(defs: Defs, j: int, b, a):
    """(D_j = B_j Rot(a_j, q_j + θ_j), sin(q_j + θ_j), cos(q_j + θ_j)) of a turned body
    (:class:`~anadyn.model.model.Body`): where θ_j is a multiple of π/2, ± s_j, c_j (s_j = sin q_j
    named ``s{j}``, …), otherwise sin(q_j + θ_j) and cos(q_j + θ_j) themselves, named ``st{j}``,
    ``ct{j}`` (one addition in the argument, no products)."""
    ct, st = (se.sympify(x) for x in (b.phase or (1, 0)))
    if ct != 0 and st != 0:
        x = q(j) + se.Float(math.atan2(float(st), float(ct)) % (2 * math.pi))   # θ_j > 0:
        # sin(q_j + θ_j) stays itself (not −sin(−θ_j − q_j))
        s2 = defs.define(f"st{j}", se.sin(x), kind="trig", latex=f"s_{{{j}}}'")
        c2 = defs.define(f"ct{j}", se.cos(x), kind="trig", latex=f"c_{{{j}}}'")
    else:
        s = defs.define(f"s{j}", se.sin(q(j)), kind="trig", latex=f"s_{{{j}}}")
        c = defs.define(f"c{j}", se.cos(q(j)), kind="trig", latex=f"c_{{{j}}}")
        s2, c2 = se.expand(s * ct + c * st), se.expand(c * ct - s * st)
    B = tuple(tuple(se.sympify(x) for x in row) for row in b.turn)
    return Factored(B, rotation(a, s2, c2)), s2, c2


def _angle_sums(model: Model, defs: Defs, pairs) -> tuple:
    """Sines and cosines of sums of angles of consecutive joints with the same axis (the paper's
    Table 2: s_{23} = sin(q_2 + q_3) = s_2 c_3 + c_2 s_3, c_{23} = c_2 c_3 − s_2 s_3, then
    s_{234}, …), as named definitions written with products, so that they cost no call.
    Returned as rules (S, C, s_j, c_j, S', C') for writing equations out with them."""
    trig = {}
    it = iter(pairs)
    for j, b in enumerate(model.bodies, start=1):
        if b.joint.type.rotates:
            trig[j] = next(it)
    # maximal runs of consecutive rotating joints with the same axis
    runs, cur = [], []
    for j in range(1, model.N + 1):
        b = model.bodies[j - 1]
        if j in trig and cur and b.turn is None and tuple(se.sympify(x) for x in b.joint.axis) == \
                tuple(se.sympify(x) for x in model.bodies[cur[-1] - 1].joint.axis):
            cur.append(j)
        else:
            if len(cur) > 1:
                runs.append(cur)
            cur = [j] if j in trig else []
    if len(cur) > 1:
        runs.append(cur)
    rules = []
    for run in runs:
        for i, first in enumerate(run[:-1]):     # every sub-run: s23, s234, s34, …
            S, C = trig[first]
            for j in run[i + 1:]:
                s_j, c_j = trig[j]
                name = "".join(str(k) for k in range(first, j + 1))
                S2 = defs.define(f"s{name}", S * c_j + C * s_j, kind="trig",
                                 latex=f"s_{{{name}}}")
                C2 = defs.define(f"c{name}", C * c_j - S * s_j, kind="trig",
                                 latex=f"c_{{{name}}}")
                rules.append((S, C, s_j, c_j, S2, C2))
                S, C = S2, C2
    return tuple(rules)


def compose(A, B):
    """The product A·B of two rotations, each entry expanded: with A frame j → frame i and B
    frame k → frame j, the rotation frame k → frame i."""
    return tuple(tuple(se.expand(sum(A[r][m] * B[m][k] for m in range(3))) for k in range(3))
                 for r in range(3))


def relative_rotation(D, i: int, j: int):
    """Frame j → frame i (0 ≤ i ≤ j): D_{i+1} ⋯ D_j.  Its entry (η, ξ) is the direction cosine
    ξ_ji^η = ξ_j·η_i of axis ξ of frame j with axis η of frame i (i = 0: ξ_j^η, a base axis)."""
    M = EYE
    for k in range(i + 1, j + 1):
        M = compose(M, D[k])
    return M


def written_rotations(frames: Frames, defs: Defs) -> tuple:
    """The rotations D_j of ``frames`` written out in s_j, c_j and parameters: the named direction
    cosines of an oblique axis (x_21^y, …) substituted, the sines and cosines kept."""
    trig = [x for p in frames.pairs for x in p]
    return tuple(tuple(tuple(defs.inline(x, keep=trig) for x in row) for row in Dj)
                 for Dj in frames.D)


def product_cosines(frames: Frames, defs: Defs) -> list:
    """The direction cosines ξ_ji^η (0 ≤ i < j ≤ N) that are ± a product of two or more distinct
    sines and cosines (x_5^z = −s_3 c_5, y_51^z = s_3 s_5), as ``(Symbol, sign, {s/c: 1})``:
    each product once, under the name of the first frame pair (i, j) in which it occurs
    (``x5z`` for i = 0, ``x51z`` otherwise), the longest products first.  The table by which
    products of sines and cosines are written as the direction cosines they are."""
    D = written_rotations(frames, defs)
    N = len(frames.axis) - 1
    trig = {x for p in frames.pairs for x in p}
    seen, out = set(), []
    for i in range(0, N):
        R = EYE
        for j in range(i + 1, N + 1):
            R = compose(R, D[j])
            for xi in AXES:
                for eta in AXES:
                    e = normal_form(R[AXES.index(eta)][AXES.index(xi)], frames.pairs)
                    pw = _powers(e, strict=True) if not e.is_Number else None
                    if not pw or len(pw[1]) < 2 or not set(pw[1]) <= trig \
                            or any(k != 1 for k in pw[1].values()):
                        continue
                    key = tuple(sorted((str(b), k) for b, k in pw[1].items()))
                    if key in seen:
                        continue
                    seen.add(key)
                    name = f"{xi}{j}{eta}" if i == 0 else f"{xi}{j}{i}{eta}"
                    out.append((se.Symbol(name), pw[0], pw[1]))
    out.sort(key=lambda m: -sum(m[2].values()))
    return out


def _matT(M, v):
    return tuple(M[0][r] * v[0] + M[1][r] * v[1] + M[2][r] * v[2] for r in range(3))


__all__ = ["Frames", "build_frames", "rotation", "compose", "relative_rotation",
           "written_rotations", "product_cosines", "CONFIG"]
