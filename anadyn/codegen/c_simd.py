"""Vectorised batch entry points of the C backend (``anadyn_<name>_simd.c``).

For each program ``f`` (:mod:`anadyn.symbolic.program`) the same batch signature as the plain
loop of :func:`anadyn.codegen.c_backend.render_batch`:

    void <name>_<f>_batch(long n, const double *q, …, double *out, const double *p);

(row-major (n, N) inputs, (n, size) outputs, ``p`` the parameter vector, ignored without
parameters), written for the compiler to vectorise *across states*: the states are taken in
blocks of :data:`W` = 8; a block's inputs are transposed into lane arrays ``q_[k][l]``
(structure of arrays), one ``#pragma omp simd simdlen(W)`` loop over the lanes runs the
function's straight-line program with lane-local scalars into lane rows of the outputs
``o_[r][l]``, one row per distinct output expression (H_jk and H_kj share one, and so do the
zeros of H: a symmetric H is computed and stored once per pair), and the rows go back to the
row-major arrays:

* with AVX (``__AVX__``), in vector registers: eight consecutive outputs j … j+7 of the
  block's eight states are one 8×8 transposition (``anadyn_transpose8``: AVX-512's 512-bit
  shuffles, else four 4×4 ones) and eight stores of a state's eight consecutive outputs, the
  last n mod 8 outputs 4×4 transpositions (``anadyn_transpose4``) — GNU C vector extensions
  (``__builtin_shuffle``; clang's ``__builtin_shufflevector``).  Where a call's output is
  larger than ``ANADYN_STREAM_BYTES`` = 8 MiB (beyond the caches: H of 10⁵ states), the
  transpositions write a block buffer on the stack instead, which leaves by non-temporal
  stores of the whole 64-byte lines of the block's contiguous W·size doubles
  (``anadyn_stream``: the lines found at run time, whatever the array's alignment; the
  partial lines at the block's ends by plain stores; one ``sfence`` after the loop): a line
  overwritten whole is then never read for ownership, and no 64-byte store straddles two
  lines (the direct stores of state k start at k·size doubles, mostly mid-line; the arrays
  of malloc and NumPy start 16 bytes into a line).  Measured on a Zen 4 (same process,
  interleaved, outputs 16 bytes into a line), fig1's H at 10⁵ states: 25–28 → 12–13
  ns/state; at 10⁴ (2.9 MB, in the caches) the buffer with streaming or with plain aligned
  stores was slower (12–16 against 8–11 ns/state), and so was streaming at 4.8 MB (τ of 10⁵
  states): hence the threshold.  The output lines of the next block are not prefetched
  (``__builtin_prefetch(…, 1, 3)`` of its lines before a block, as this file did before
  streaming): below the threshold it cost fig1's H 1–3 ns/state of 11–15 at 10⁴ (PUMA's
  H 32 → 23) and gained nothing measurable on τ and fd at 10⁵;
* without, by one store per output and state (GCC vectorises neither the shuffles nor the
  streaming well for SSE2 alone).

The inputs' transposition, with AVX-512, is the same 8×8 (4×4) one in reverse: the eight
states' runs of eight consecutive coordinates (loads that may reach into the next state: the
lane arrays have rows up to the next multiple of 4 or 8, and a block whose loads would pass
the end of an array copies lane by lane instead) become eight lane rows — for the arrays
where that takes fewer operations than the copy loop's one load and one insertion per lane
of each coordinate the program reads (GCC drops the others): 3 of 6 and more.  On fig1's τ
and fd (three arrays) the copy loop was ~5 ns/state of 12–17.  With AVX2 alone (four 4×4
transpositions per 8×8) it was slower than the copy loop (fig1's τ 19 → 24 ns/state,
-march=x86-64-v3 on the same Zen 4), so there the copy loop stays.

What reads no state (parameters, numbers, and the outputs made of them) is computed once per
call, before the loop, into lane rows the loop leaves alone.  The loop's body — the lane loads,
the assignments, the stores into the lane rows and the range checks of the trig arguments — is
printed in the order of :func:`anadyn.symbolic.schedule.schedule`, as the scalar functions are:
fewer values live, fewer spilled (with 16 vector registers the stack accesses GCC 12 makes of
the loops of τ, H and fd went down in 10 of 12 (PUMA 560, Panda, fig1, random6): the Panda's fd
944 → 796, random6's H 555 → 453; up by at most 4 % in the two others).  The n mod W states
after the last full block go through the scalar function ``<name>_<f>`` (the library holds both).

sin and cos, in the loop, are the file's own inline functions ``anadyn_sin`` / ``anadyn_cos``:
x = k·π/2 + r, k the nearest integer to 2x/π (x·2/π + 1.5·2⁵², whose low mantissa bits are k's),
r = x − k·π/2 with π/2 in fdlibm's four pieces (Cody–Waite; k times the first three exact for
|k| < 2²⁰), fdlibm's minimax polynomials of sin and cos on |r| ≤ π/4, the quadrant k mod 4 by
bit operations (a select and a sign flip, no branch).  Inlined, they cost no call — a call to
libmvec clobbers every vector register, so that everything live is spilled around it — and
sin x and cos x of one x share the reduction and both polynomials (GCC's CSE: the same pure
expressions), which the two libmvec calls did not: on fig1's H (sin and cos of two angles per
state) that was ~40% of the time.  Within 2 ulp of libm's for |x| ≤ ``ANADYN_TRIG_MAX`` = 10⁵
(the tests measure it); the loop ORs ``!(fabs(x) <= ANADYN_TRIG_MAX)`` over its arguments (a
``reduction(|:big)`` of a ``long``: 64-bit lanes like the doubles', else GCC 12 picks 256-bit
vectors), and a block with one past it, or a NaN, is run by the scalar functions instead.
What reads no state (parameters) takes libm's sin and cos, once per call.

libm's ``tan``, ``exp``, ``log`` and ``pow`` are declared ``#pragma omp declare simd
notinbranch`` under names of their own bound to libm's symbols (``anadyn_vexp`` …
``__asm__("exp")``): GCC then calls glibc's vector math library libmvec inside the loop
(``_ZGVeN8v_exp`` with AVX-512, ``_ZGVdN4v_exp`` twice with AVX2, …; glibc documents ≤ 4 ulp
for them, and the tests measure it), without treating them as its built-ins.  √x is x^0.5
through the vector pow (libm's ``sqrt`` may set errno, which keeps the loop scalar), and sign x
is printed ``(double)((x > 0.0) - (x < 0.0))``, which GCC if-converts.

Where GCC tunes for Zen 1 (``__tune_znver1__``: what ``-march=native`` gives there), it prefers
128-bit vectors, a 256-bit operation being two 128-bit micro-ops on Zen 1's units, and
vectorises these loops two states wide; the file then raises the preference to 256 bits
(``#pragma GCC target("prefer-vector-width=256")``; it never lowers it: an AVX-512 machine keeps
its own choice).  The loops are chains of dependent operations, and four states to an
instruction hide their latency better: on a Zen 1 (same process, interleaved, best of 3 rounds),
fig1, PUMA 560, Panda and a random 6-body robot took 9–31 % less time per state for τ, 6–18 %
for H, 0–28 % for fd (random6's τ 169 → 118 ns, the Panda's fd 259–274 → 186–198 ns).

Written for (the file's header states it): ``cc -std=gnu99 -O3 -march=native -fopenmp-simd``
and ``-lmvec -lm`` (GCC ≥ 6 on x86-64 with glibc ≥ 2.22; tan ≥ 2.35) — GNU C rather than C99
for the contraction of ``a*b + c`` into fused multiply–adds.  Where the compiler lacks these
flags or libmvec, :mod:`anadyn.numeric.compiled` compiles the plain loop instead.  The results
are those of the scalar functions up to rounding (the inline sin/cos and libmvec's functions
differ from libm's in the last bits; fused multiply–adds); the tests hold them to 1e-12
relative.
"""
from __future__ import annotations

from anadyn.codegen.c_backend import C_RESERVED, CPrinter, c_name
from anadyn.symbolic.schedule import schedule
from anadyn.codegen.template import render as render_template
from anadyn.symbolic.program import Program

W = 8                        # states per block: the width of anadyn_transpose8
FLAGS = ("-std=gnu99", "-O3", "-march=native", "-fopenmp-simd")
LIBS = ("-lmvec", "-lm")
# libm's functions that have a vector variant in libmvec (glibc ≥ 2.22; tan ≥ 2.35), declared
# under names of their own bound to libm's symbols (``__asm__("sin")``): GCC neither treats them
# as its built-ins (it would fuse sin x and cos x into one sincos call, which it cannot
# vectorise) nor needs -fno-math-errno, and the vector variants keep libm's names
# (_ZGVdN4v_sin, …); √x is x^0.5 through the vector pow (libm's sqrt sets errno: not vectorised)
VECTOR_MATH = {"sin": 1, "cos": 1, "tan": 1, "exp": 1, "log": 1, "pow": 2}
# the kernel's own names: never a program variable
KERNEL_NAMES = {"n", "i", "j", "l", "W", "out", "p", "o_"} | \
    {f"anadyn_v{f}" for f in [*VECTOR_MATH, "sqrt"]} | \
    {"anadyn_v4", "anadyn_i4", "anadyn_v8", "anadyn_i8", "anadyn_transpose4",
     "anadyn_transpose8", "ANADYN_SHUFFLE", "ANADYN_SHUFFLE8", "anadyn_sin", "anadyn_cos",
     "anadyn_reduce", "anadyn_ksin", "anadyn_kcos", "anadyn_quadrant", "ANADYN_TRIG_MAX",
     "big", "stream", "anadyn_stream", "ANADYN_STREAM_BYTES"}


class SimdPrinter(CPrinter):
    """The C printer with libm's functions through their vector declarations
    (``anadyn_vsin`` …, :data:`VECTOR_MATH`), powers above 4 and real powers through the vector
    pow, √x as ``anadyn_vsqrt(x)`` (a macro: x^0.5 by the vector pow).

    With ``lanes`` (the body of the vector loop), sin and cos are the file's inline kernels
    ``anadyn_sin`` / ``anadyn_cos`` instead, and the text of each distinct argument is kept in
    ``trig_args`` (in order of appearance, with the symbols each reads): the kernels hold for
    |x| ≤ ``ANADYN_TRIG_MAX``, and the loop checks its arguments against it."""

    funcs = {**{f: f"anadyn_v{f}" for f in VECTOR_MATH}, "sqrt": "anadyn_vsqrt"}
    lanes = False

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.trig_args: dict[str, set] = {}        # printed argument -> the symbols it reads

    def power(self, base: str, k: int) -> str:
        return "*".join([base] * k) if k <= 4 else f"anadyn_vpow({base}, {k}.0)"

    def real_power(self, base: str, ex: str) -> str:
        return f"anadyn_vpow({base}, {ex})"

    def print(self, e) -> str:
        """As :meth:`CPrinter.print`, with sign x as ``((double)((x > 0.0) - (x < 0.0)))``: the
        same +1, −1, 0, as one integer difference GCC vectorises (the scalar form, a difference
        of two converted comparisons, keeps it from if-converting the loop); in the loop's body,
        sin x and cos x as ``anadyn_sin(x)`` and ``anadyn_cos(x)``."""
        if e.is_Function and type(e).__name__ == "sign":
            x = self.print(e.args[0])
            x = x if e.args[0].is_Atom else f"({x})"
            return f"((double)(({x} > 0.0) - ({x} < 0.0)))"
        if self.lanes and e.is_Function and type(e).__name__ in ("sin", "cos"):
            x = self.print(e.args[0])
            self.trig_args.setdefault(x, set(e.args[0].free_symbols))
            return f"anadyn_{type(e).__name__}({x})"
        return super().print(e)


def _kernel(prefix: str, prog: Program, has_params: bool, N: int) -> dict:
    """The context of one vectorised function: its signature, the assignments that read no
    state (parameters and numbers only: run once per call, before the loop), those that do (the
    body of the ``omp simd`` loop), the lane rows of the outputs — one per distinct output
    expression, numbered in the order of first appearance (the same text each run), those that
    read no state stored once, before the loop (by a loop of their own: GCC 12 does not
    vectorise a loop that stores many loop-invariant values at a stride) — and the two ways
    back to the row-major arrays: the transpositions (for each output array, runs of eight
    consecutive entries while eight are left, then of four: the rows of the run, the last row
    repeated past the end of the array, the destination, the array's stride and how many
    entries of the run are stored) and the plain stores ``out[(i + l) * size + j] = o_[r][l]``.
    """
    pr = SimdPrinter()
    size = 1
    for d in prog.shape:
        size *= d
    names = {str(s) for s, _, _ in prog.reads} | {str(s) for s, _ in prog.assignments}
    lanes = [f"{a}_" for a in prog.inputs]
    pr.avoid(C_RESERVED | KERNEL_NAMES | set(prog.inputs) | set(lanes) |
             {f"anadyn_{x}{k}" for x in "sd" for k in range(len(prog.out_parts))} |
             {pname for pname, _ in prog.parts} |
             {f"{prefix}_{prog.name}", f"{prefix}_{prog.name}_batch"}, names)
    parts = []                                   # (output array, its size, first flat index)
    for pname, shape, first in prog.out_parts:
        n_ = 1
        for d in shape:
            n_ *= d
        parts.append(("out" if len(prog.out_parts) == 1 else pname, n_, first))
    args = [f"const double *{a}" for a in prog.inputs] + [f"double *{o}" for o, _, _ in parts] + \
        ["const double *p"]
    call = [f"{a} + i * {N}" for a in prog.inputs] + [f"{o} + i * {n_}" for o, n_, _ in parts]
    if has_params:
        call.append("p")
    lane = {s for s, a, _ in prog.reads if a != "p"}      # what differs from state to state
    pre, fixed = [], []
    # the loop's statements (defined symbol or None, symbols read, line), printed in the order
    # of :func:`~anadyn.symbolic.schedule.schedule`, as the scalar functions are
    stmts: list = []
    for s, a, i in prog.reads:
        if a == "p":
            pre.append(f"const double {pr(s)} = p[{i}];")
        else:
            stmts.append((s, (), f"const double {pr(s)} = {a}_[{i}][l];"))

    def lanewise(e) -> str:
        pr.lanes = True
        try:
            return pr(e)
        finally:
            pr.lanes = False

    for s, e in prog.assignments:
        if e.free_symbols & lane:
            lane.add(s)
            stmts.append((s, e.free_symbols, f"const double {pr(s)} = {lanewise(e)};"))
        else:
            pre.append(f"const double {pr(s)} = {pr(e)};")
    rows: dict = {}                              # output expression -> its lane row
    row_of = []                                  # flat output index -> lane row
    for e in prog.outputs:
        if e not in rows:
            rows[e] = len(rows)
            if e.free_symbols & lane:
                stmts.append((None, e.free_symbols, f"o_[{rows[e]}][l] = {lanewise(e)};"))
            else:
                fixed.append(f"o_[{rows[e]}][l] = {pr(e)};")
        row_of.append(rows[e])
    # the kernels' range: an argument past it (or NaN) sends the block to the scalar function
    stmts += [(None, syms, f"big |= !(fabs({x}) <= ANADYN_TRIG_MAX);")
              for x, syms in pr.trig_args.items()]
    body = [stmts[i][2] for i in schedule([d for d, _, _ in stmts], [r for _, r, _ in stmts])]
    transposes = []                              # (rows, destination, stride, entries stored)
    for k_, (o, n_, first) in enumerate(parts):
        j = 0
        while j < n_:
            w = 8 if n_ - j >= 8 else 4
            r = [row_of[first + min(j + k, n_ - 1)] for k in range(w)]
            transposes.append((r, f"anadyn_d{k_} + {j}", n_, min(w, n_ - j)))
            j += w
    inputs = [a for a in prog.inputs if any(x == a and s in lane for s, x, _ in prog.reads)]
    lane_call = [c.replace("i * ", "(i + l) * ") for c in call]    # state i + l of a block
    in_runs, reach = [], 0                       # (first column, width) of the inputs' blocks
    while reach < N:
        in_runs.append((reach, 8 if N - reach > 4 else 4))
        reach += in_runs[-1][1]
    # an input array whose block is transposed in vector registers: where that takes fewer
    # operations than a load and an insertion per lane of each column the program reads (the
    # copy loop's, of which GCC keeps only those): 8 loads, 24 shuffles and 8 stores per run of
    # 8 columns, 8, 16 and 8 per run of 4
    cost = sum(40 if w == 8 else 32 for _, w in in_runs)
    used = {a: len({i for s, x, i in prog.reads if x == a and s in lane}) for a in inputs}
    vin = [a for a in inputs if 16 * used[a] > cost]
    return dict(name=prog.name, signature=f"{prefix}_{prog.name}_batch(long n, {', '.join(args)})",
                inputs=inputs, N=N, in_runs=in_runs, in_reach=reach, vin=vin,
                copied=[a for a in inputs if a not in vin], size=size, rows=len(rows), parts=parts,
                has_params=has_params, pre=pre, body=body, fixed=fixed, transposes=transposes,
                out_bytes=f"{sum(n_ for _, n_, _ in parts)} * sizeof(double)",
                stores=[f"{o}[(i + l) * {n_} + {j}] = o_[{row_of[first + j]}][l];"
                        for o, n_, first in parts for j in range(n_)],
                scalar_call=f"{prefix}_{prog.name}({', '.join(call)})",
                trig=bool(pr.trig_args), block_call=f"{prefix}_{prog.name}({', '.join(lane_call)})")


def render(dyn, progs, stem: str) -> str:
    """The text of ``<stem>_simd.c``: the vectorised batch entry points of ``progs`` (template
    ``c_simd.j2``); it includes ``<stem>.h`` for the declarations only."""
    from anadyn import __version__

    prefix = c_name(dyn.model.name)
    has_params = bool(dyn.params)
    funcs = [_kernel(prefix, p, has_params, dyn.N) for p in progs]
    return render_template("c_simd.j2", version=__version__, header=f"{stem}.h", W=W,
                           functions=funcs, flags=" ".join(FLAGS), libs=" ".join(LIBS),
                           vector_math=VECTOR_MATH)
