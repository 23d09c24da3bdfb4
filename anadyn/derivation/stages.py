"""Stages 1–4 of the derivation (:mod:`anadyn.derivation`): the recursions and the forms
written out.

:func:`recursion` runs the recursion of form 1 over the plain algebra (eqs. 1.1–1.2 with the
kinematics 1.8–1.10) and the same recursion with q̈ = 0, g = 0 for h of form 2; :func:`_channels`
the recursion over the channel algebra (H_jk from the channels q̈_k, the coefficients c_jkl of
q̇_k q̇_l in h_j); :func:`written_forms` writes forms 1, 2 and 3 out (the shortest form found of
each entry, the gyroscopic split of form 3).  :func:`with_spin` and :func:`with_code_parts` give
a :class:`Stages` what the code candidates of :mod:`anadyn.derivation.code` read: form 1 and h
with the spin tensors W_j, H from the composite subsystems and the raw coefficients of form 3.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import symengine as se

from anadyn.dynamics.drives import armature, drive_terms, friction
from anadyn.dynamics.forms import Form1, Form2, Form3, split_gyroscopic
from anadyn.dynamics.joint_forces import backward
from anadyn.dynamics.moments import Moments, subsystem_moments
from anadyn.kinematics.frames import Frames, build_frames
from anadyn.kinematics.quasi import forward
from anadyn.model.model import Model
from anadyn.symbolic.algebra import ChannelAlgebra, PlainAlgebra, has_float
from anadyn.symbolic.compact import Compactor
from anadyn.symbolic.defs import ACCEL, CONFIG, PARAM, VELOCITY, Defs
from anadyn.symbolic.notation import joint_symbols
from anadyn.symbolic.ops import cost

# named quantities an equation of the written-out forms keeps as atoms
CONFIG_ATOMS = ("trig", "dc", "mass", "param")
VELOCITY_ATOMS = CONFIG_ATOMS + ("omega",)
ACCEL_ATOMS = VELOCITY_ATOMS + ("domega",)


@dataclass(frozen=True, eq=False)
class Stages:
    """What the recursions produce, before anything is written out (for a model and for its
    regrouped twin).  Symbols: ``q``, ``dq``, ``ddq``, ``params``."""

    model: Model
    defs: Defs
    frames: Frames
    moments: Moments
    q: tuple
    dq: tuple
    ddq: tuple
    params: tuple
    form1: Form1
    h_quasi: tuple          # h_j of form 2 with quasi-velocities, as derived
    H_rows: tuple = ()      # H_rows[j][k]: the channel q̈_k of Q_j (both triangles)
    c_raw: tuple = ()       # c_raw[j]: {(k, l): coefficient of q̇_k q̇_l in h_j}, as derived
    H_composite: tuple = ()  # H from the composite subsystems (for code)
    form3_raw: Form3 | None = None   # the gyroscopic split of the coefficients as derived

    @property
    def N(self) -> int:
        """N, the number of moving bodies (and of joint coordinates)."""
        return self.model.N

    @property
    def tau(self):
        """Q_j of the first form (the cheapest way to the driving forces)."""
        return self.form1.Q


def _levels(model: Model):
    q, dq, ddq = joint_symbols(model.N)
    lv = {s: PARAM for s in model.parameters}
    lv.update({s: CONFIG for s in q})
    lv.update({s: VELOCITY for s in dq})
    lv.update({s: ACCEL for s in ddq})
    return q, dq, ddq, lv


def recursion(model: Model, reuse=None, cache: dict | None = None) -> Stages:
    """Stage 1: the recursion of form 1, and h of form 2 (q̈ = 0, no gravity).  ``cache``:
    the simplifications shared with the other derivations of this run (a plain dict)."""
    q, dq, ddq, lv = _levels(model)
    defs = Defs(lv, taken=[str(s) for s in model.parameters])
    defs.simplify_cache = cache
    if reuse is not None:
        defs.memo = reuse.bind(model, defs)
    fr = build_frames(model, defs)
    mo = subsystem_moments(model, fr, defs)
    form1, h = _plain_passes(model, fr, defs, dq, ddq)
    return Stages(model, defs, fr, mo, tuple(q), tuple(dq), tuple(ddq), model.parameters,
                  form1, h)


def _plain_passes(model: Model, fr, defs: Defs, dq, ddq, spin: bool = False,
                  moment: bool = False):
    """(form 1, h of form 2) by the plain algebra's recursion over ``defs``; ``spin``: with the
    spin tensors W_j (:func:`~anadyn.kinematics.quasi.spin_tensor`), for code only; ``moment``:
    with them in K̇_j too (:func:`~anadyn.dynamics.joint_forces.backward`)."""
    plain = PlainAlgebra(defs, fr.pairs)
    f1 = backward(model, fr, forward(model, fr, plain, spin=spin), plain, moment=moment)
    hpass = PlainAlgebra(defs, fr.pairs, tag="h")
    fh = backward(model, fr, forward(model, fr, hpass, accelerations=False, gravity=False,
                                     spin=spin), hpass,
                  name_prefix=("F", "M", "h"), moment=moment)
    h = tuple(hpass.simp(e) for e in fh.Q[1:])
    links = tuple(plain.simp(e) for e in f1.Q[1:])
    drive = drive_terms(model, dq, ddq)
    return Form1(tuple(_plus(e, d) for e, d in zip(links, drive)), links), h


def with_spin(st: Stages, moment: bool = False) -> Stages:
    """``st`` with form 1 and h recomputed with the spin tensors W_j, in ``st``'s own
    definitions (equal quantities keep their names; the channels and H are shared);
    ``moment``: K̇_j = vex(W_j J_j − J_j W_jᵀ) where the tensor has two or more products of
    inertia (the Denavit–Hartenberg twins)."""
    form1, h = _plain_passes(st.model, st.frames, st.defs, st.dq, st.ddq, spin=True,
                             moment=moment)
    return dataclasses.replace(st, form1=form1, h_quasi=h)


def _channels(st: Stages) -> tuple[tuple, tuple]:
    """Stage 3: the recursion over the channel algebra — the channel q̈_k of Q_j is H_jk, the
    channel (q̇_k, q̇_l) the coefficient of q̇_k q̇_l in h_j."""
    model, fr, defs, N = st.model, st.frames, st.defs, st.N
    chan = ChannelAlgebra(defs, fr.pairs, exact=not _has_float_data(model, fr))
    fc = backward(model, fr, forward(model, fr, chan, gravity=False), chan,
                  name_prefix=("F", "M", "Q"))
    zero = se.Integer(0)
    Ia = armature(model)
    rows = tuple(tuple(_plus(chan.simp(fc.Q[j + 1].get((st.ddq[k],), zero), (st.ddq[k],)),
                             Ia[j] if j == k else zero) for k in range(N))
                 for j in range(N))
    index = {s: i for i, s in enumerate(st.dq)}
    c = []
    for j in range(N):
        cj = {}
        for key, x in fc.Q[j + 1].items():
            if len(key) == 2 and key[0] in index:
                x = chan.simp(x, key)
                if x != 0:
                    cj[tuple(sorted((index[key[0]], index[key[1]])))] = x
        c.append(cj)
    return rows, tuple(c)


def _has_float_data(model: Model, fr: Frames) -> bool:
    """Whether a floating-point number is among what the recursions over the channel algebra
    read: the rotations D_j (their factors too), axes, offsets R_j, ρ_j and each body's mass,
    first moment and inertia tensor (without one, no coefficient of a channel has one:
    :class:`~anadyn.symbolic.algebra.ChannelAlgebra` may simplify through templates)."""
    D = [getattr(d, "factors", ()) for d in fr.D if d is not None]
    return has_float(*[x for x in (fr.D, D, fr.axis, fr.rho, fr.R, fr.axis_up) if x],
                     *[(b.mass, b.first_moment, b.inertia) for b in model.bodies])


def with_code_parts(st: Stages, form3: bool = True) -> Stages:
    """The composite-subsystem H and, with ``form3``, the channels and the split of the raw
    coefficients (what the programs of form 3 read; a candidate whose form-3 programs are never
    built is spared its channel recursion)."""
    from anadyn.dynamics.inertia import composite_H

    if form3:
        if not st.H_rows:
            rows, c = _channels(st)
            st = dataclasses.replace(st, H_rows=rows, c_raw=c)
        power, gyro = split_gyroscopic(st.c_raw, lambda e: se.expand(e))
        st = dataclasses.replace(st, form3_raw=Form3(st.c_raw, power, gyro))
    Ia = armature(st.model)
    H = tuple(tuple(_plus(x, Ia[j]) if j == k else x for k, x in enumerate(row))
              for j, row in enumerate(composite_H(st)))
    return dataclasses.replace(st, H_composite=H)


def written_forms(st: Stages, step) -> dict:
    """Stages 2–4: the forms written out (each entry the shortest form found)."""
    defs, fr, N = st.defs, st.frames, st.N

    def compactor(atoms):
        return Compactor(defs, fr.pairs, atoms, angle_sums=fr.angle_sums)

    step("form 1")
    drive = drive_terms(st.model, st.dq, st.ddq)
    form1_written = tuple(_plus(compactor(ACCEL_ATOMS)(e), d)
                          for e, d in zip(st.form1.links, drive))
    step("channels")
    rows, c_raw = _channels(st)
    step("form 2")
    comp = compactor(CONFIG_ATOMS)
    H = [[None] * N for _ in range(N)]
    costs: dict = {}
    for j in range(N):
        for k in range(j, N):
            a, b = comp(rows[j][k]), comp(rows[k][j])
            H[j][k] = H[k][j] = (a if _closure_cost(defs, a, costs) <= _closure_cost(defs, b, costs)
                                 else b)
    lower = tuple(tuple(rows[j][k] if j >= k else rows[k][j] for k in range(N)) for j in range(N))
    upper = tuple(tuple(rows[j][k] if j <= k else rows[k][j] for k in range(N)) for j in range(N))
    G = tuple(comp(g) for g in st.moments.G[1:])
    form2 = Form2(tuple(map(tuple, H)), lower, upper, st.h_quasi, G, friction(st.model, st.dq))
    h_written = tuple(map(compactor(VELOCITY_ATOMS), st.h_quasi))
    step("form 3")
    c = tuple({kl: y for kl, x in cj.items() for y in [comp(x)] if y != 0} for cj in c_raw)
    power, gyro = split_gyroscopic(c, comp)
    return dict(H_rows=rows, c_raw=c_raw, form1_written=form1_written, form2=form2,
                h_written=h_written, form3=Form3(c, power, gyro))


def _plus(e, d):
    """e + d, and ``e`` itself (the same object, so that it prints the same) for d = 0: a robot
    without drives derives exactly what it derived before drives existed."""
    return e if d == 0 else se.Add(e, d)


def _closure_cost(defs: Defs, e, memo: dict) -> int:
    """The operations of ``e`` and of every non-parameter definition it needs, directly or
    through other definitions (``memo``: {symbol: (the cost of its definition, 0 for one of
    parameter level or none, the defined symbols its definition reads)} of each symbol already
    met, shared by the calls: the entries of H read mostly the same definitions)."""
    total = cost(e)
    seen: set = set()
    stack = list(se.sympify(e).free_symbols)
    while stack:
        s = stack.pop()
        if s in seen:
            continue
        seen.add(s)
        r = memo.get(s)
        if r is None:
            d = defs.get(s)
            r = memo[s] = (0, ()) if d is None else \
                (cost(d.expr) if d.level > PARAM else 0,
                 tuple(x for x in d.expr.free_symbols if defs.is_defined(x)))
        total += r[0]
        stack.extend(r[1])
    return total
