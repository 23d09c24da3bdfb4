"""The driver: model → frames → kinematics → joint forces → the three forms → programs, sealed.

:func:`derive` runs every stage once, in one fixed order, and returns a :class:`Dynamics`: the
immutable result that holds the named definitions, the equations in the paper's three forms and
the straight-line programs every backend prints.  Nothing is computed later and nothing is added
to it afterwards (its definitions are sealed), so what a backend prints never depends on what
was printed before.  The order is

1. the recursion of form 1 over the plain algebra (eqs. 1.1–1.2 with the kinematics 1.8–1.10),
   and the same recursion with q̈ = 0, g = 0 for h of form 2 (quasi-velocities kept);
2. form 1 written out in quasi-velocities and quasi-accelerations;
3. the recursion over the channel algebra: H_jk (both triangles) and the coefficients c_jkl of
   q̇_k q̇_l in h_j;
4. form 2 written out (H, G), h of form 2 written out, form 3 written out with the gyroscopic
   split (Christoffel rule, :mod:`anadyn.dynamics.forms`);
5. the code: H from the composite subsystems, the functions τ, H, h, G, h₃, g, C, q̈
   (:mod:`anadyn.dynamics.functions`), each as the cheapest straight-line program of this
   derivation, of the regrouped model's (:mod:`anadyn.dynamics.regroup`) and of the regrouped
   model's with its poles slid along the axes (:func:`~anadyn.dynamics.regroup.shift_poles`),
   the last two with and without the spin tensors W_j
   (:func:`~anadyn.kinematics.quasi.spin_tensor`), and of the regrouped model in
   Denavit–Hartenberg frames with them (numeric models, :func:`~anadyn.dynamics.regroup.reframe`)
   — for a chain with oblique rotating axes, of the latter with and without W_j instead;
6. the kinematics of the tip frame: T, J, both in one program, J̇ q̇
   (:mod:`anadyn.kinematics.tip`);
7. the derivatives: ∂τ/∂q, ∂τ/∂q̇ the cheapest of the derivatives of the programs of τ (the
   Jacobian accumulated by forward, reverse or vertex elimination in greedy orders,
   :mod:`anadyn.symbolic.tangent` — from ORDERS_FROM bodies on in those of DTAU_ORDERS only:
   reverse and the eliminations markowitz-fill-reverse, markowitz-fill2(-reverse) and
   markowitz-fill4(-reverse), the orders that ever won on random chains of 8 to 20 bodies) and
   the adjoints of the twins' recursions
   (:mod:`anadyn.dynamics.recursive_derivatives`) — below DTAU_SEARCH_BELOW bodies, for a chain
   without oblique rotating axes, the derivative of the program of τ whose greedy orders won
   being the cheaper of those and of DTAU_SEARCH seeded perturbed orders (the searched
   elimination, :func:`~anadyn.symbolic.tangent.searched`), unless an adjoint already beats it
   by more than SEARCH_MARGIN; ∂q̈/∂q, ∂q̈/∂q̇ and H⁻¹ from them and the program of q̈
   (:mod:`anadyn.dynamics.derivatives`; H⁻¹ = ∂q̈/∂Q the cheapest of every order, from
   ORDERS_FROM bodies on of those of HINV_ORDERS: markowitz, markowitz-fill2 and
   markowitz-fill4);

then the definitions are sealed.  From ASIDE_FROM bodies on, the programs of TWIN_ONLY (h₃, the
gyroscopic forces, C) are :func:`twin_form3`'s, computed alongside stages 1–7 by a second
process where this one may use two CPUs (:mod:`anadyn.aside`; the same bytes where this one
computes them itself).  Extras (energy, power, joint reactions) are computed by their
own functions into a child layer of the definitions and returned as their own result objects.

``derive(model, cache=...)`` keeps the sealed result on disk (:mod:`anadyn.store`), keyed by the
model's content and a fingerprint of anadyn's code, and returns the kept one when there is one.
"""
from __future__ import annotations

import contextlib
import dataclasses
import gc
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import symengine as se

from anadyn.dynamics.drives import armature, drive_terms, friction
from anadyn.dynamics.forms import Form1, Form2, Form3, split_gyroscopic
from anadyn.dynamics.joint_forces import backward
from anadyn.dynamics.moments import Moments, subsystem_moments
from anadyn.kinematics.frames import Frames, build_frames
from anadyn.kinematics.quasi import forward
from anadyn.kinematics.tip import Tip, tip_kinematics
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

# the stages, in order, as the progress callback names them
STAGES = ("recursion", "form 1", "channels", "form 2", "form 3", "code", "regrouped code",
          "kinematics", "derivatives", "twin form 3")

# From TWIN_ONLY_FROM bodies on, the programs of form 3 (TWIN_ONLY: h₃, the gyroscopic forces and
# the Christoffel matrix, O(N³) coefficients each) are the regrouped model's, built together (one
# CSE of the coefficients they share: :func:`~anadyn.symbolic.program.build_together`), without
# building the model's own to compare: the regrouped ones were the cheaper (by 5–35 %) for each of
# the ten built-in robots and random chains of 6, 8, 9 and 10 bodies, and the three CSE passes over
# O(N³) definitions the comparison costs were most of a large derivation.  Every built-in robot has
# fewer bodies (its programs are chosen by comparison, as always).
TWIN_ONLY = ("h3", "gyro", "C")
TWIN_ONLY_FROM = 8
# From ASIDE_FROM bodies on, the programs of TWIN_ONLY are :func:`twin_form3`'s: built from a
# derivation of the first regrouped twin alone (its own simplifications, the model passed
# through the store's codec), a pure function of the model, so that a second process
# (:mod:`anadyn.aside`, where this one may use two CPUs) computes them while this one derives
# everything else — the twin's channel recursion and the CSE of those programs, about 40 % of
# a 20-body derivation.  The twin of this process then has no channels (only its H from the
# composite subsystems).  The programs are the same whichever process computes them.
ASIDE_FROM = 12
# The functions that read neither form 1 nor h (H from the composite subsystems, G, F): a twin
# with the spin tensors (:func:`_with_spin`, in the twin's own definitions, its H and moments
# shared) has the very same programs of them as the twin, which are not built again.
SPIN_FREE = ("H", "G", "F")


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


@dataclass(frozen=True, eq=False)
class Dynamics(Stages):
    """The sealed result of :func:`derive`: every form and every program, computed once.

    ``form1_written`` (Q_j written out in quasi-velocities and quasi-accelerations where short),
    ``form2`` (H, h, G; H the cheaper of rows j and k for H_jk = H_kj), ``h_written`` (h of form
    2 written out), ``form3`` (h in q̇ only, with the gyroscopic forces singled out),
    ``programs`` (one :class:`~anadyn.symbolic.program.Program` per function of
    :data:`~anadyn.dynamics.functions.STANDARD`, the cheapest of the plain and the regrouped
    model; then those of :data:`~anadyn.dynamics.functions.KINEMATICS` and
    :data:`~anadyn.dynamics.functions.DERIVATIVES`), ``tip`` (the tip frame's pose and
    Jacobian, :mod:`anadyn.kinematics.tip`), ``narrow`` (programs of functions of ``programs``
    for targets with 16 vector registers — x86 without AVX-512 —, where another program of the
    same function is estimated to run faster there: :func:`_narrowest`; the C backend compiles
    them for such targets).  The definitions are sealed: extras build on ``defs.child()``.
    """

    form1_written: tuple = ()
    form2: Form2 | None = None
    h_written: tuple = ()
    form3: Form3 | None = None
    programs: tuple = ()
    tip: Tip | None = None
    narrow: tuple = ()

    def narrow_program(self, name: str):
        """The program of function ``name`` for targets with 16 vector registers, None where
        it is the one of :meth:`program`."""
        return next((p for p in self.narrow if p.name == name), None)

    @property
    def H(self):
        """The inertia matrix H(q) of form 2 (symmetric; ``form2.H``)."""
        return self.form2.H

    @property
    def h(self):
        """h(q, q̇) of form 2 as derived, through the quasi-velocities ω_i^ξ (Q_j with q̈ = 0,
        g = 0)."""
        return self.form2.h

    @property
    def G(self):
        """The generalized gravity forces G(q) of form 2, written out (G_j from the bold moments
        **m**_j, eq. 1.23)."""
        return self.form2.G

    @property
    def F(self):
        """The friction vector F(q̇) of form 2, F_j = F_v,j q̇_j + Coulomb term
        (:mod:`anadyn.dynamics.drives`; zeros without friction)."""
        return self.form2.F

    def program(self, name: str):
        """The straight-line program of function ``name`` (``tau``, ``H``, ``h``, …)."""
        for p in self.programs:
            if p.name == name:
                return p
        raise KeyError(f"no program {name!r}; there are {', '.join(p.name for p in self.programs)}")

    def inline(self, expr):
        """``expr`` in parameters and joint variables only (every definition substituted)."""
        return self.defs.inline(expr)

    # -- display ----------------------------------------------------------------------------
    def _repr_latex_(self) -> str:
        """Form 2 for a notebook: H_jk, h_j, G_j (F_j) and Q_j = Σ H_jk q̈_k + h_j + G_j (+ F_j), one
        ``aligned`` block in the paper's notation."""
        from anadyn.symbolic.display import latex_of

        N, H, G = self.N, self.H, self.G
        tex = lambda e: latex_of(e, self.defs)  # noqa: E731
        drive = ["F" if b.joint.type.name == "prismatic" else "M" for b in self.model.bodies]
        lines = [f"H_{{{j + 1}{k + 1}}} &= {tex(H[j][k])}" for j in range(N)
                 for k in range(j, N) if H[j][k] != 0]
        lines += [f"h_{{{j + 1}}} &= {tex(e)}" for j, e in enumerate(self.h_written)]
        lines += [f"G_{{{j + 1}}} &= {tex(e)}" for j, e in enumerate(G) if e != 0]
        lines += [f"F^{{\\mathrm{{f}}}}_{{{j + 1}}} &= {tex(e)}" for j, e in enumerate(self.F)
                  if e != 0]
        for j in range(N):
            terms = [f"H_{{{min(j, k) + 1}{max(j, k) + 1}}} \\ddot q_{{{k + 1}}}"
                     for k in range(N) if H[j][k] != 0]
            terms += [f"h_{{{j + 1}}}"] + ([f"G_{{{j + 1}}}"] if G[j] != 0 else [])
            terms += [f"F^{{\\mathrm{{f}}}}_{{{j + 1}}}"] if self.F[j] != 0 else []
            lines.append(f"{drive[j]}_{{{j + 1}}} &= " + " + ".join(terms))
        return "$$\\begin{aligned}\n" + " \\\\\n".join(lines) + "\n\\end{aligned}$$"

    def _repr_html_(self) -> str:
        """A notebook view: the robot, the operation counts of the programs, H and G."""
        from html import escape

        m, N = self.model, self.N
        show = lambda e: escape(str(e).replace("**", "^"))  # noqa: E731
        rows = "".join(f"<tr><td>{escape(p.name)}</td><td>{o.mul}</td><td>{o.add}</td>"
                       f"<td>{o.div}</td><td>{o.trig}</td></tr>"
                       for p in self.programs for o in [p.ops])
        eqs = "".join(f"<li><code>H{j + 1}_{k + 1} = {show(self.H[j][k])}</code></li>"
                      for j in range(N) for k in range(j, N) if self.H[j][k] != 0)
        eqs += "".join(f"<li><code>G{j + 1} = {show(g)}</code></li>"
                       for j, g in enumerate(self.G) if g != 0)
        joints = ", ".join(f"{escape(b.joint.name or str(i + 1))} {b.joint.type.name}"
                           for i, b in enumerate(m.bodies))
        return (f"<div><b>{escape(m.name)}</b>: {escape(m.title)}<br>N = {N}; joints: {joints};"
                f" {len(self.defs)} named definitions<br><table><tr><th>function</th>"
                f"<th>mul</th><th>add</th><th>div</th><th>trig</th></tr>{rows}</table>"
                f"<p>Form 2, H(q) ddq + h + G(q) = Q:</p><ul>{eqs}</ul></div>")

    def __repr__(self) -> str:
        m = self.model
        return (f"<Dynamics of {m.name}: N = {m.N}, {len(self.defs)} named definitions, "
                f"programs {', '.join(p.name for p in self.programs)}>")


def _levels(model: Model):
    q, dq, ddq = joint_symbols(model.N)
    lv = {s: PARAM for s in model.parameters}
    lv.update({s: CONFIG for s in q})
    lv.update({s: VELOCITY for s in dq})
    lv.update({s: ACCEL for s in ddq})
    return q, dq, ddq, lv


def _recursion(model: Model, reuse=None, cache: dict | None = None) -> Stages:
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


def _with_spin(st: Stages, moment: bool = False) -> Stages:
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


def _with_code_parts(st: Stages, form3: bool = True) -> Stages:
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


def _written_forms(st: Stages, step) -> dict:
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


def _programs(st: Stages, reuse, step, aside: bool = False) -> tuple:
    """Stage 5: every standard function as the cheapest program of ``st``, of the regrouped
    model (same τ, fewer parameters) with and without the spin tensors W_j in its recursion
    (:func:`_with_spin`) and, where sliding the poles along the axes zeroes offset components,
    of the regrouped slid model with them (:func:`~anadyn.dynamics.regroup.shift_poles`, same
    τ) and of the regrouped model in Denavit–Hartenberg frames with them (a numeric model,
    :func:`~anadyn.dynamics.regroup.reframe`) — for a chain with oblique rotating axes, of the
    latter with and without W_j instead — compared
    by :func:`~anadyn.symbolic.program.weight` (the first of equals); the winner of
    each function of :data:`FACTORED` is built again with equal numeric factors taken together,
    and that kept where cheaper.  Returns (the programs, the regrouped recursions whose adjoint
    :func:`_derivative_programs` compares: the regrouped model's and, where there is one, the
    regrouped slid model's, led by the Denavit–Hartenberg twin's where there is one (for a chain
    with oblique axes that twin's alone, below TWIN_ONLY_FROM bodies); τ's best without the
    Denavit–Hartenberg twin where
    that twin won τ as the extra candidate of a chain without oblique axes, else None).  With
    ``aside`` (from ASIDE_FROM bodies on) the programs of TWIN_ONLY are None (:func:`twin_form3`'s
    in their place, :func:`_derive_paused`) and the first twin has no channels."""
    from anadyn.dynamics.functions import standard_functions
    from anadyn.dynamics.regroup import has_oblique_axes, reframe, regroup, shift_poles
    from anadyn.symbolic.program import build, build_together, weight

    step("code")
    twin_only = TWIN_ONLY if st.N >= TWIN_ONLY_FROM else ()
    fs = standard_functions(st)
    best = {f.name: (None if f.name in twin_only else build(st, f), st, f) for f in fs}
    step("regrouped code")
    cache = st.defs.simplify_cache
    # the twin in Denavit–Hartenberg frames (numeric models; the store's subsystem keys know
    # no turned frames: no reuse)
    framed = reframe(st.model)
    if framed is not st.model and has_oblique_axes(st.model):
        # it was the cheaper in every function against the regrouped and the slid twins on
        # random chains with oblique axes: they are left out
        alt = _with_code_parts(_recursion(regroup(framed), None, cache), form3=not aside)
        cands = [alt, _with_spin(alt, moment=True)]
        # its adjoint lost to the vertex elimination on random chains of 10 and 20 bodies
        recursions = (alt,) if st.N < TWIN_ONLY_FROM else ()
    else:
        alt = _with_code_parts(_recursion(regroup(st.model), reuse, cache), form3=not aside)
        shifted = shift_poles(st.model)
        cands = [alt, _with_spin(alt)]
        recursions = (alt,)
        if shifted is not st.model:
            cands.append(_with_spin(_with_code_parts(_recursion(regroup(shifted), reuse, cache),
                                                       form3=False)))
            recursions += (cands[-1],)
        if framed is not st.model:
            cands.append(_with_spin(_with_code_parts(_recursion(regroup(framed), None, cache),
                                                       form3=False), moment=True))
            recursions = (cands[-1],) + recursions    # compared below TWIN_ONLY_FROM only
    extra = cands[-1] if framed is not st.model and not has_oblique_axes(st.model) else None
    runner = best["tau"]            # τ's best without ``extra``
    for i, cand in enumerate(cands):
        # form 3's long programs (O(N³)) from the first twin only: the spin tensors and the
        # slid poles change the recursion of τ and h, not the coefficients of form 3
        # (and from a twin with the spin tensors, none of SPIN_FREE: the twin's own programs)
        spun = i > 0 and cand.defs is cands[0].defs and cand.moments is cands[0].moments \
            and cand.H_composite is cands[0].H_composite and cand.model is cands[0].model
        gs = standard_functions(cand, None if i == 0 and not aside else
                                [f.name for f in fs if f.name not in TWIN_ONLY and
                                 not (spun and f.name in SPIN_FREE)])
        together = [g for g in gs if g.name in twin_only]
        built = dict(zip([g.name for g in together],
                         build_together(cand, together, params=st.params) if together else ()))
        for g in gs:
            b = built[g.name] if g.name in built else build(cand, g, params=st.params)
            a = best[g.name][0]
            if a is None or weight(b) < weight(a):
                best[g.name] = (b, cand, g)
            if g.name == "tau" and cand is not extra and \
                    (runner[0] is None or weight(b) < weight(runner[0])):
                runner = (b, cand, g)

    def chosen(name, entry):
        prog, cand, g = entry
        if name in FACTORED:
            b = build(cand, g, params=st.params, factor=True)
            prog = b if weight(b) < weight(prog) else prog
        return prog

    out = tuple(chosen(f.name, best[f.name]) for f in fs)
    second = chosen("tau", runner) if best["tau"][1] is extra is not None else None
    return out, recursions, second


#: the functions whose programs are also built with equal numeric factors taken together
#: (:func:`~anadyn.symbolic.program.build`, ``factor=True``), the cheaper kept
FACTORED = ("tau", "h", "G", "fd")


def _kinematic_programs(st: Stages, tip: Tip) -> tuple:
    """The programs of the tip frame: ``fk`` (T, 4×4), ``jacobian`` (J, 6×N), ``fk_jacobian``
    (both, one call) and ``Jdot_dq``
    (J̇ q̇, the derivative of the tip twist J q̇ along q̇)."""
    from anadyn.dynamics.functions import kinematic_functions
    from anadyn.symbolic.program import build
    from anadyn.symbolic.tangent import differentiate

    fk, jac, both, twist = (build(st, f) for f in kinematic_functions(st, tip))
    jdot = differentiate(twist, None, name="Jdot_dq", directional={"q": st.dq},
                         doc="Jdot dq: the tip's acceleration (linear, angular; base frame) at "
                             "ddq = 0, d/dt (J dq) with ddq = 0.")
    return fk, jac, both, jdot


#: the perturbed vertex eliminations (:func:`~anadyn.symbolic.tangent.searched`) tried, below
#: DTAU_SEARCH_BELOW bodies, on the program of τ whose greedy eliminations gave the cheaper
#: ``tau_derivatives``: with 64 the PUMA 560, UR5, Panda and random6-aligned lost 1–6 % of their
#: ∂τ operations for 0.7–2.7 s more of derivation (96 gained little more for twice that, on
#: both programs of τ; 32 about half as much)
DTAU_SEARCH = 64
DTAU_SEARCH_BELOW = 8
#: the search is not run for a chain with oblique rotating axes (random 6-body chains: nothing
#: gained for 2–3 s more, 60–90 % of their derivation), nor where an adjoint of the recursion is
#: cheaper than the greedy eliminations' best by more than this factor (the search gained at
#: most 6 % on the robots above)
SEARCH_MARGIN = 1.06


#: From ORDERS_FROM bodies on, the Jacobians of the derivative programs are accumulated in the
#: orders of DTAU_ORDERS (∂τ/∂q, ∂τ/∂q̇ through a program of τ) and HINV_ORDERS (H⁻¹ = ∂q̈/∂Q
#: through the program of q̈) only, not in every one of :data:`~anadyn.symbolic.tangent.MODES`:
#: the orders that won (the first of the cheapest, as mode "auto" ranks them) on every program
#: of τ and of q̈ that the derivation differentiates, for random chains of seeds 1–6 at 8, 10, 12
#: and 14 bodies with the axes drawn aligned with probability 1/2 and 1, and of seed 2026 at 20
#: bodies (``bench/elimination_study.py``): ∂τ, 67 programs — markowitz-fill4-reverse 25,
#: markowitz-fill4 20, markowitz-fill2-reverse 10, reverse 6, markowitz-fill-reverse 3,
#: markowitz-fill2 3 (the last two on chains without oblique axes only), never forward,
#: markowitz(-reverse) or markowitz-fill; H⁻¹, 50 programs — markowitz 46 (with oblique axes
#: always, every elimination tied with it), markowitz-fill2 3, markowitz-fill4 1.  Where the
#: winner among all orders is one of these, the program is the one they all give; at 20 bodies
#: (seed 2026) the derivative stage took about a third less time.  Every built-in robot has
#: fewer bodies (compared in every order, as always).
ORDERS_FROM = 8
DTAU_ORDERS = ("reverse", "markowitz-fill-reverse", "markowitz-fill2", "markowitz-fill2-reverse",
               "markowitz-fill4", "markowitz-fill4-reverse")
HINV_ORDERS = ("markowitz", "markowitz-fill2", "markowitz-fill4")


#: a candidate replaces the cheapest ∂τ that does not fit the instruction cache only if its
#: estimated code is smaller by more than this fraction (the estimate's error: 3 % r.m.s., 8 % at
#: most; :mod:`anadyn.symbolic.footprint`)
LEANER_BY = 0.05


def _leanest(chosen, candidates):
    """``chosen`` (the fewest operations) where its machine code is estimated to fit the
    instruction cache (:func:`~anadyn.symbolic.footprint.fits`), else the candidate of the least
    estimated code where that is smaller by more than LEANER_BY (the first of equals): a
    function that does not fit takes a time that follows its bytes, and near the edge one that
    changes with where the linker puts it (:mod:`anadyn.symbolic.footprint`)."""
    from anadyn.symbolic import footprint as fp

    rest = [c for c in candidates if c is not chosen]
    if not rest:
        return chosen
    mine = fp.footprint(chosen).code_bytes
    if mine <= fp.L1I_BUDGET:                  # fits, as :func:`~anadyn.symbolic.footprint.fits`
        return chosen
    size, best = min((fp.footprint(p).code_bytes, k) for k, p in enumerate(rest))
    return rest[best] if size < (1 - LEANER_BY) * mine else chosen


#: a candidate is compiled for 16 vector registers instead of the chosen ∂τ only if its
#: estimated cost there is lower by more than this fraction (the estimate's error: 2.6 % r.m.s.)
NARROWER_BY = 0.05


def _narrowest(chosen, candidates):
    """The candidate of the least :func:`~anadyn.symbolic.footprint.cost` at 16 vector
    registers (operations + loads + stores: what the time follows there), where that is lower
    than ``chosen``'s by more than NARROWER_BY (the first of equals); else None.  With 32
    registers the fewest operations run fastest, with 16 a program that keeps fewer values
    live can run faster though it has more operations (:mod:`anadyn.symbolic.footprint`).  On
    a Zen 5 (``bench/registers_bench.py``, 2026-12-24), built for AVX2 (16 registers), the
    programs chosen so for the PUMA 560, iiwa, RX90 and Stanford arm ran 6–17 % faster than
    those of fewest operations (PUMA 560 137–139 against 164–166 ns), the UR5's 0–3 %; with 32
    registers the latter were 4–7 % faster on four of the five.  A ∂q̈ built on the narrow ∂τ
    was estimated 0.5–4.5 % cheaper there than the kept one: not kept (within the error)."""
    from anadyn.symbolic import footprint as fp

    rest = [c for c in candidates if c is not chosen]
    if not rest:
        return None
    mine = fp.cost(chosen)
    least, best = min((fp.cost(p), k) for k, p in enumerate(rest))
    return rest[best] if least < (1 - NARROWER_BY) * mine else None


def _derivative_programs(st: Stages, programs, recursions=(), second=None) -> tuple:
    """((``tau_derivatives``, ``fd_derivatives``), the narrow ``tau_derivatives`` — () or one:
    :func:`_narrowest` of the candidates below) (:mod:`anadyn.dynamics.derivatives`) from the
    chosen programs of τ and q̈: ∂τ/∂q, ∂τ/∂q̇ the cheapest (by
    :func:`~anadyn.symbolic.program.weight`, the first of equals) of the derivative of the
    program of τ, of
    the derivative of ``second`` where given (τ's best program without the
    Denavit–Hartenberg twin of a chain without oblique axes, which won τ: a cheaper τ does not
    always differentiate cheaper) and of the adjoint of each recursion of ``recursions``
    (:mod:`anadyn.dynamics.recursive_derivatives`; from TWIN_ONLY_FROM bodies on, of the last
    one only: the regrouped slid model's, else the regrouped one's, the cheaper of the two on
    random chains of 8, 12 and 20 bodies — none for a chain with oblique axes, whose
    Denavit–Hartenberg twin's adjoint lost to the vertex elimination at 10 and 20 bodies); ∂q̈
    the cheapest of those built on each derivative
    of a program of τ and on the chosen ∂τ (below TWIN_ONLY_FROM bodies, on the chosen one
    only from there on).  Below DTAU_SEARCH_BELOW bodies the cheaper of those two derivatives
    of programs of τ is the cheaper of its greedy vertex eliminations' best and DTAU_SEARCH
    perturbed ones' (:func:`~anadyn.symbolic.tangent.searched`; the former, already computed, is
    handed to the search, not accumulated again) — for a chain without oblique rotating axes,
    unless an adjoint is cheaper than the former by more than SEARCH_MARGIN.  The Jacobians
    are accumulated in every order of :data:`~anadyn.symbolic.tangent.MODES` below ORDERS_FROM
    bodies, from there on in those of DTAU_ORDERS (∂τ) and HINV_ORDERS (H⁻¹) only.  Where the
    cheapest ∂τ's machine code is estimated not to fit the instruction cache, the candidate of
    the least estimated code is taken instead (:func:`_leanest`); for 16 vector registers the
    one of the least estimated cost there, where it is another (:func:`_narrowest`)."""
    from anadyn.dynamics.derivatives import fd_derivatives, hinv, tau_derivatives
    from anadyn.dynamics.recursive_derivatives import recursive_tau_derivatives
    from anadyn.dynamics.regroup import has_oblique_axes
    from anadyn.symbolic.program import build, weight
    from anadyn.symbolic.tangent import MODES

    by = {p.name: p for p in programs if p is not None}
    taus = [by["tau"]] + ([second] if second is not None else [])
    big = st.N >= ORDERS_FROM
    weights: dict = {}

    def w(prog) -> int:
        # the weight of each program counted once (it counts every operation of the program);
        # the program is held with it, so that its id names no other meanwhile
        got = weights.get(id(prog))
        if got is None or got[0] is not prog:
            got = weights[id(prog)] = (prog, weight(prog))
        return got[1]

    ads = [tau_derivatives(t, modes=DTAU_ORDERS if big else MODES) for t in taus]
    # the first of the cheapest (one alone is not weighed)
    best = 0 if len(ads) == 1 else min(range(len(ads)), key=lambda k: w(ads[k]))
    adjoints = [build(rec, recursive_tau_derivatives(rec), params=st.params)
                for rec in (recursions if st.N < TWIN_ONLY_FROM else recursions[-1:])]
    if st.N < DTAU_SEARCH_BELOW and not has_oblique_axes(st.model) and \
            all(w(ads[best]) <= SEARCH_MARGIN * w(b) for b in adjoints):
        # the search on the program of τ whose greedy eliminations won (never dearer)
        ads[best] = tau_derivatives(taus[best], DTAU_SEARCH, greedy=ads[best])
    dtau = ads[best]
    for b in adjoints:
        if w(b) < w(dtau):
            dtau = b
    dtau = _leanest(dtau, [*ads, *adjoints])
    narrow = _narrowest(dtau, [*ads, *adjoints])
    bases = [dtau] + ([a for a in ads if a is not dtau] if st.N < TWIN_ONLY_FROM else [])
    inv = hinv(by["fd"], HINV_ORDERS if big else MODES)     # H⁻¹ once, for every base
    fds = [fd_derivatives(by["fd"], d, st.ddq, inv=inv) for d in bases]
    return (dtau, (fds[0] if len(fds) == 1 else min(fds, key=w))), \
        (() if narrow is None else (narrow,))


@contextlib.contextmanager
def _collector_paused():
    """Python's cyclic garbage collector paused (if it runs) for the block: a derivation holds
    millions of live objects and makes no cycles, so each full collection walks them all for
    nothing (a tenth of the time of a 14-body chain).  What it computes does not change."""
    running = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if running:
            gc.enable()


def _derive(model: Model, reuse=None, progress: Callable[[str], None] | None = None,
            bound: list | None = None, keep: bool = True) -> tuple[Dynamics, bytes | None]:
    """One fresh derivation of ``model``, every stage in the order of the module docstring:
    (the sealed result, its encoding for the store — None without ``keep``); ``bound`` receives
    the reuse binding of its definitions, for a report.  The collector is paused meanwhile
    (:func:`_collector_paused`)."""
    with _collector_paused():
        return _derive_paused(model, reuse, progress, bound, keep)


def _derive_paused(model, reuse, progress, bound, keep) -> tuple[Dynamics, bytes | None]:
    """:func:`_derive`'s work."""
    step = progress or (lambda stage: None)
    aside = _aside(model)
    with aside if aside is not None else contextlib.nullcontext():
        step("recursion")
        st = _recursion(model, reuse, {})
        if bound is not None:
            bound.append(st.defs.memo)
        written = _written_forms(st, step)
        st = dataclasses.replace(st, H_rows=written.pop("H_rows"), c_raw=written.pop("c_raw"))
        st = _with_code_parts(st)
        programs, recursions, second = _programs(st, reuse, step, aside is not None)
        step("kinematics")
        tip = tip_kinematics(st.model, st.frames, st.defs)
        programs += _kinematic_programs(st, tip)
        step("derivatives")
        derivatives, narrow = _derivative_programs(st, programs, recursions, second)
        programs += derivatives
        if aside is not None:
            step("twin form 3")
            programs = _with_twin_form3(programs, aside)
    st.defs.memo = st.defs.simplify_cache = None
    st.defs.seal()
    dyn = Dynamics(**{f.name: getattr(st, f.name) for f in dataclasses.fields(Stages)},
                   **written, programs=programs, tip=tip, narrow=narrow)
    return _relaid(dyn, keep)


def _first_twin(model: Model) -> Model:
    """The twin whose programs of TWIN_ONLY are built (:func:`_programs`): the regrouped model in
    Denavit–Hartenberg frames for a chain with oblique rotating axes, else the regrouped
    model."""
    from anadyn.dynamics.regroup import has_oblique_axes, reframe, regroup

    framed = reframe(model)
    return regroup(framed if framed is not model and has_oblique_axes(model) else model)


def _twin_form3_programs(model: Model) -> tuple:
    """The programs of TWIN_ONLY of :func:`_first_twin`, from a derivation of that twin alone
    (no reuse, its own simplifications), built together."""
    from anadyn.dynamics.functions import standard_functions
    from anadyn.symbolic.program import build_together

    alt = _with_code_parts(_recursion(_first_twin(model), None, {}))
    return build_together(alt, standard_functions(alt, TWIN_ONLY), params=model.parameters)


def twin_form3(payload: bytes) -> bytes:
    """The programs of TWIN_ONLY of the model of ``payload`` (:func:`anadyn.store.model_bytes`),
    :func:`_twin_form3_programs`, encoded (:func:`anadyn.store.encode`; empty where an
    expression cannot be): the task of the second process (:mod:`anadyn.aside`), a pure
    function of its bytes."""
    from anadyn.store import encode, model_from_bytes

    with _collector_paused():
        programs = _twin_form3_programs(model_from_bytes(payload))
        try:
            return encode(programs)
        except ValueError:
            return b""


def _aside(model: Model):
    """From ASIDE_FROM bodies on (and where the model can be encoded), the
    :class:`~anadyn.aside.Aside` computing :func:`twin_form3` of ``model``; else None."""
    from anadyn.aside import Aside
    from anadyn.store import model_bytes

    if model.N < max(ASIDE_FROM, TWIN_ONLY_FROM):
        return None
    try:
        payload = model_bytes(model)
    except (ValueError, TypeError):     # an expression or a field the codec cannot carry
        return None
    return Aside(twin_form3, payload)


def _with_twin_form3(programs: tuple, aside) -> tuple:
    """``programs`` with the programs of TWIN_ONLY in their places (the Nones): the second
    process's (:func:`twin_form3`), decoded, else this process's own, rebuilt as decoding
    would rebuild them (:func:`anadyn.store.relaid`, without writing the bytes out) — the same
    objects either way (as they are where they cannot be encoded, in either process)."""
    from anadyn.store import decode, model_from_bytes, relaid

    data = aside.answer()
    if data:
        got = decode(data)
    else:
        got = _twin_form3_programs(model_from_bytes(aside.payload))
        try:
            got = relaid(got, keep=False)[0]
        except ValueError:
            pass
    it = iter(got)
    return tuple(next(it) if p is None else p for p in programs)


def _relaid(dyn: Dynamics, keep: bool = True) -> tuple[Dynamics, bytes | None]:
    """(``dyn`` rebuilt from its encoding, the encoding): a kept result is rebuilt from the same
    bytes, so a fresh result and a kept one print the same bytes (:mod:`anadyn.store`);
    (``dyn``, None) if it cannot be kept.  Without ``keep`` the encoding is not written out
    (None in its place): the result is rebuilt all the same, from what the bytes would hold
    (:func:`~anadyn.store.relaid`)."""
    from anadyn.store import relaid

    try:
        back, data = relaid(dataclasses.replace(dyn, model=None), keep)
    except ValueError:
        return dyn, None
    return dataclasses.replace(back, model=dyn.model), data


def derive(model, *, cache=None, reuse=None, progress=None) -> Dynamics:
    """Derive the three forms and the programs of ``model`` (a :class:`Model`, a built-in
    robot's name or a description's path), sealed.

    ``cache``: None or False — derive in memory only; True — keep and reuse the result in the
    default cache folder (``$ANADYN_CACHE_DIR`` or ``~/.cache/anadyn``); a path — in that folder.
    A kept result is returned only if it was derived from the same model content by the same
    anadyn code (:mod:`anadyn.store`).  ``reuse``: a
    :class:`~anadyn.dynamics.reuse.ReuseCache` of subsystem formulas a fresh derivation may use
    (recording them costs about a third more on a first derivation and saves little across
    robots, so it is asked for, never implied: :func:`derive_with_reuse`).  ``progress(stage)``
    is called as each stage starts.  The result is the same whatever the cache holds.
    """
    if not isinstance(model, Model):
        from anadyn.model.library import load_robot

        model = load_robot(model)
    if cache is None or cache is False:
        return _derive(model, reuse, progress, keep=False)[0]
    from anadyn.store import Store

    store = Store(None if cache is True else Path(cache))
    dyn = store.load_dynamics(model)
    if dyn is not None:
        return dyn
    dyn, data = _derive(model, reuse, progress)
    if reuse is not None:
        reuse.save()
    if data is not None:
        store.save_encoded(model, data)
    return dyn


def derive_with_reuse(model: Model, cache_dir=None, *, cache=None, write: bool = True,
                      progress=None, store: bool = False):
    """Derive ``model`` afresh, reusing cached subsystem formulas: (Dynamics, ReuseReport).

    ``cache_dir``: the folder (default ``$ANADYN_CACHE_DIR`` or ``~/.cache/anadyn``); ``cache``:
    a :class:`~anadyn.dynamics.reuse.ReuseCache` to share between derivations instead;
    ``write=False`` reads only.  The result is ``derive(model)``'s, byte for byte; the new
    results are saved before returning, and with ``store`` the sealed result too
    (:mod:`anadyn.store`, in the same folder).  ``report.summary()`` is the line ``anadyn derive
    --cache`` prints ("reuse: bodies 3-6 of telegin-fig2 from the cache (subsystem key …)").
    """
    from anadyn.dynamics.reuse import ReuseCache, ReuseReport

    cache = cache if cache is not None else ReuseCache(cache_dir, write=write)
    bound: list = []
    dyn, data = _derive(model, cache, progress, bound)
    cache.save()
    if store and data is not None:
        from anadyn.store import Store

        Store(cache_dir).save_encoded(model, data)
    return dyn, ReuseReport(model.name, model.N, cache, bound[0])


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
