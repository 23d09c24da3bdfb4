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

then the definitions are sealed.  Stages 1–4 are :mod:`anadyn.derivation.stages`, stages 5–7
(with the thresholds they were measured to: DTAU_SEARCH, ORDERS_FROM, …)
:mod:`anadyn.derivation.code`; this module runs them in that order, seals the result and keeps
it.  From ASIDE_FROM bodies on, the programs of TWIN_ONLY (h₃, the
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

from anadyn.derivation import code
from anadyn.derivation.stages import Stages, recursion, with_code_parts, written_forms
from anadyn.dynamics.forms import Form2, Form3
from anadyn.kinematics.tip import Tip, tip_kinematics
from anadyn.model.model import Model

# the stages, in order, as the progress callback names them
STAGES = ("recursion", "form 1", "channels", "form 2", "form 3", "code", "regrouped code",
          "kinematics", "derivatives", "twin form 3")

# From ASIDE_FROM bodies on, the programs of TWIN_ONLY are :func:`twin_form3`'s: built from a
# derivation of the first regrouped twin alone (its own simplifications, the model passed
# through the store's codec), a pure function of the model, so that a second process
# (:mod:`anadyn.aside`, where this one may use two CPUs) computes them while this one derives
# everything else — the twin's channel recursion and the CSE of those programs, about 40 % of
# a 20-body derivation.  The twin of this process then has no channels (only its H from the
# composite subsystems).  The programs are the same whichever process computes them.
ASIDE_FROM = 12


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
    same function is estimated to run faster there:
    :func:`~anadyn.derivation.code._narrowest`; the C backend compiles them for such targets).
    The definitions are sealed: extras build on ``defs.child()``.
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
        st = recursion(model, reuse, {})
        if bound is not None:
            bound.append(st.defs.memo)
        written = written_forms(st, step)
        st = dataclasses.replace(st, H_rows=written.pop("H_rows"), c_raw=written.pop("c_raw"))
        st = with_code_parts(st)
        programs, recursions, second = code.standard_programs(st, reuse, step, aside is not None)
        step("kinematics")
        tip = tip_kinematics(st.model, st.frames, st.defs)
        programs += code.kinematic_programs(st, tip)
        step("derivatives")
        derivatives, narrow = code.derivative_programs(st, programs, recursions, second)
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
    """The twin whose programs of TWIN_ONLY are built (:func:`~anadyn.derivation.code.
    standard_programs`): the regrouped model in Denavit–Hartenberg frames for a chain with
    oblique rotating axes, else the regrouped model."""
    from anadyn.dynamics.regroup import has_oblique_axes, reframe, regroup

    framed = reframe(model)
    return regroup(framed if framed is not model and has_oblique_axes(model) else model)


def _twin_form3_programs(model: Model) -> tuple:
    """The programs of TWIN_ONLY of :func:`_first_twin`, from a derivation of that twin alone
    (no reuse, its own simplifications), built together."""
    from anadyn.dynamics.functions import standard_functions
    from anadyn.symbolic.program import build_together

    alt = with_code_parts(recursion(_first_twin(model), None, {}))
    return build_together(alt, standard_functions(alt, code.TWIN_ONLY), params=model.parameters)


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

    if model.N < max(ASIDE_FROM, code.TWIN_ONLY_FROM):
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
