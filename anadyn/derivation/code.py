"""Stages 5–7 of the derivation (:mod:`anadyn.derivation`): the code — each function's
straight-line program, the cheapest of the candidates compared.

5. :func:`standard_programs`: τ, H, h, G, h₃, g, C, q̈ (:mod:`anadyn.dynamics.functions`) of
   the derivation and of its twins — the regrouped model (:mod:`anadyn.dynamics.regroup`), the
   regrouped model with its poles slid along the axes
   (:func:`~anadyn.dynamics.regroup.shift_poles`), both with and without the spin tensors W_j
   (:func:`~anadyn.kinematics.quasi.spin_tensor`), and the regrouped model in Denavit–Hartenberg
   frames with them (numeric models, :func:`~anadyn.dynamics.regroup.reframe`) — for a chain
   with oblique rotating axes, of the latter with and without W_j instead;
6. :func:`kinematic_programs`: the tip frame's T, J, both in one program, J̇ q̇
   (:mod:`anadyn.kinematics.tip`);
7. :func:`derivative_programs`: ∂τ/∂q, ∂τ/∂q̇ and ∂q̈/∂q, ∂q̈/∂q̇, H⁻¹
   (:mod:`anadyn.dynamics.derivatives`, :mod:`anadyn.dynamics.recursive_derivatives`), the
   cheapest of the vertex eliminations and the adjoints, checked against the instruction cache
   (:func:`_leanest`), and a second ∂τ for 16 vector registers (:func:`_narrowest`).

The constants below are the measured thresholds of those choices; each says what it was
measured on.
"""
from __future__ import annotations

from anadyn.derivation.stages import Stages, recursion, with_code_parts, with_spin
from anadyn.kinematics.tip import Tip

# From TWIN_ONLY_FROM bodies on, the programs of form 3 (TWIN_ONLY: h₃, the gyroscopic forces and
# the Christoffel matrix, O(N³) coefficients each) are the regrouped model's, built together (one
# CSE of the coefficients they share: :func:`~anadyn.symbolic.program.build_together`), without
# building the model's own to compare: the regrouped ones were the cheaper (by 5–35 %) for each of
# the ten built-in robots and random chains of 6, 8, 9 and 10 bodies, and the three CSE passes over
# O(N³) definitions the comparison costs were most of a large derivation.  Every built-in robot has
# fewer bodies (its programs are chosen by comparison, as always).
TWIN_ONLY = ("h3", "gyro", "C")
TWIN_ONLY_FROM = 8
# The functions that read neither form 1 nor h (H from the composite subsystems, G, F): a twin
# with the spin tensors (:func:`with_spin`, in the twin's own definitions, its H and moments
# shared) has the very same programs of them as the twin, which are not built again.
SPIN_FREE = ("H", "G", "F")


def standard_programs(st: Stages, reuse, step, aside: bool = False) -> tuple:
    """Stage 5: every standard function as the cheapest program of ``st``, of the regrouped
    model (same τ, fewer parameters) with and without the spin tensors W_j in its recursion
    (:func:`with_spin`) and, where sliding the poles along the axes zeroes offset components,
    of the regrouped slid model with them (:func:`~anadyn.dynamics.regroup.shift_poles`, same
    τ) and of the regrouped model in Denavit–Hartenberg frames with them (a numeric model,
    :func:`~anadyn.dynamics.regroup.reframe`) — for a chain with oblique rotating axes, of the
    latter with and without W_j instead — compared
    by :func:`~anadyn.symbolic.program.weight` (the first of equals); the winner of
    each function of :data:`FACTORED` is built again with equal numeric factors taken together,
    and that kept where cheaper.  Returns (the programs, the regrouped recursions whose adjoint
    :func:`derivative_programs` compares: the regrouped model's and, where there is one, the
    regrouped slid model's, led by the Denavit–Hartenberg twin's where there is one (for a chain
    with oblique axes that twin's alone, below TWIN_ONLY_FROM bodies); τ's best without the
    Denavit–Hartenberg twin where
    that twin won τ as the extra candidate of a chain without oblique axes, else None).  With
    ``aside`` (from ASIDE_FROM bodies on) the programs of TWIN_ONLY are None
    (:func:`~anadyn.derivation.twin_form3`'s in their place,
    :func:`~anadyn.derivation._derive_paused`) and the first twin has no channels."""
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
        alt = with_code_parts(recursion(regroup(framed), None, cache), form3=not aside)
        cands = [alt, with_spin(alt, moment=True)]
        # its adjoint lost to the vertex elimination on random chains of 10 and 20 bodies
        recursions = (alt,) if st.N < TWIN_ONLY_FROM else ()
    else:
        alt = with_code_parts(recursion(regroup(st.model), reuse, cache), form3=not aside)
        shifted = shift_poles(st.model)
        cands = [alt, with_spin(alt)]
        recursions = (alt,)
        if shifted is not st.model:
            cands.append(with_spin(with_code_parts(recursion(regroup(shifted), reuse, cache),
                                                   form3=False)))
            recursions += (cands[-1],)
        if framed is not st.model:
            cands.append(with_spin(with_code_parts(recursion(regroup(framed), None, cache),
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


def kinematic_programs(st: Stages, tip: Tip) -> tuple:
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
#: estimated code is smaller by more than this fraction (the estimate's error: 2.3 % r.m.s.,
#: 3.8 % at most; :mod:`anadyn.symbolic.footprint`)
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


def derivative_programs(st: Stages, programs, recursions=(), second=None) -> tuple:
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
