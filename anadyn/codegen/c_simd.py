"""Vectorised batch entry points of the C backend (``anadyn_<name>_simd.c``).

For each program ``f`` (:mod:`anadyn.symbolic.program`) the same batch signature as the plain
loop of :func:`anadyn.codegen.c_backend.render_batch`:

    void <name>_<f>_batch(long n, const double *q, …, double *out, const double *p);

(row-major (n, N) inputs, (n, size) outputs, ``p`` the parameter vector, ignored without
parameters), written for the compiler to vectorise *across states*: the states are taken in
blocks of :data:`W`; a block's inputs are transposed into lane arrays ``q_[k][l]`` (structure of
arrays), one ``#pragma omp simd simdlen(W)`` loop over the lanes runs the function's
straight-line program with lane-local scalars into lane arrays of the outputs ``o_[k][l]``,
which are transposed back.  What reads no state (parameters, numbers, and the outputs made of
them) is computed once per call, before the loop.  The n mod W states after the last full
block go through the scalar function ``<name>_<f>`` (the library holds both).

libm's ``sin``, ``cos``, ``tan``, ``exp``, ``log`` and ``pow`` are declared ``#pragma omp
declare simd notinbranch`` under names of their own bound to libm's symbols (``anadyn_vsin``
… ``__asm__("sin")``): GCC then calls glibc's vector math library libmvec inside the loop
(``_ZGVeN8v_sin`` with AVX-512, ``_ZGVdN4v_sin`` twice with AVX2, …; glibc documents ≤ 4 ulp
for them, and the tests measure it), without treating them as its built-ins (it would fuse
sin x and cos x into one ``sincos``, which it does not vectorise).  √x is x^0.5 through the
vector pow (libm's ``sqrt`` may set errno, which keeps the loop scalar), and sign x is printed
``(double)((x > 0.0) - (x < 0.0))``, which GCC if-converts.

Written for (the file's header states it): ``cc -std=gnu99 -O3 -march=native -fopenmp-simd``
and ``-lmvec -lm`` (GCC ≥ 6 on x86-64 with glibc ≥ 2.22; tan ≥ 2.35) — GNU C rather than C99
for the contraction of ``a*b + c`` into fused multiply–adds.  Where the compiler lacks these
flags or libmvec, :mod:`anadyn.numeric.compiled` compiles the plain loop instead.  The results
are those of the scalar functions up to rounding (the vector sin/cos differ from libm's in
the last bits; fused multiply–adds); the tests hold them to 1e-12 relative.
"""
from __future__ import annotations

from anadyn.codegen.c_backend import C_RESERVED, CPrinter, c_name
from anadyn.codegen.template import render as render_template
from anadyn.symbolic.program import Program

W = 8                                           # states per block (a multiple of 2, 4 and 8)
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
    {f"anadyn_v{f}" for f in [*VECTOR_MATH, "sqrt"]}


class SimdPrinter(CPrinter):
    """The C printer with libm's functions through their vector declarations
    (``anadyn_vsin`` …, :data:`VECTOR_MATH`), powers above 4 and real powers through the vector
    pow, √x as ``anadyn_vsqrt(x)`` (a macro: x^0.5 by the vector pow)."""

    funcs = {**{f: f"anadyn_v{f}" for f in VECTOR_MATH}, "sqrt": "anadyn_vsqrt"}

    def power(self, base: str, k: int) -> str:
        return "*".join([base] * k) if k <= 4 else f"anadyn_vpow({base}, {k}.0)"

    def real_power(self, base: str, ex: str) -> str:
        return f"anadyn_vpow({base}, {ex})"

    def print(self, e) -> str:
        """As :meth:`CPrinter.print`, with sign x as ``((double)((x > 0.0) - (x < 0.0)))``: the
        same +1, −1, 0, as one integer difference GCC vectorises (the scalar form, a difference
        of two converted comparisons, keeps it from if-converting the loop)."""
        if e.is_Function and type(e).__name__ == "sign":
            x = self.print(e.args[0])
            x = x if e.args[0].is_Atom else f"({x})"
            return f"((double)(({x} > 0.0) - ({x} < 0.0)))"
        return super().print(e)


def _kernel(prefix: str, prog: Program, has_params: bool, N: int) -> dict:
    """The context of one vectorised function: its signature, the assignments that read no
    state (parameters and numbers only: run once per call, before the loop), those that do (the
    body of the ``omp simd`` loop), and the outputs of each kind (those that read no state are
    stored by a loop of their own: GCC 12 does not vectorise a loop that stores many
    loop-invariant values at a stride)."""
    pr = SimdPrinter()
    size = 1
    for d in prog.shape:
        size *= d
    names = {str(s) for s, _, _ in prog.reads} | {str(s) for s, _ in prog.assignments}
    lanes = [f"{a}_" for a in prog.inputs]
    pr.avoid(C_RESERVED | KERNEL_NAMES | set(prog.inputs) | set(lanes) |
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
    pre, body, fixed = [], [], []
    for s, a, i in prog.reads:
        if a == "p":
            pre.append(f"const double {pr(s)} = p[{i}];")
        else:
            body.append(f"const double {pr(s)} = {a}_[{i}][l];")
    for s, e in prog.assignments:
        if e.free_symbols & lane:
            lane.add(s)
            body.append(f"const double {pr(s)} = {pr(e)};")
        else:
            pre.append(f"const double {pr(s)} = {pr(e)};")
    for k, e in enumerate(prog.outputs):
        (body if e.free_symbols & lane else fixed).append(f"o_[{k}][l] = {pr(e)};")
    inputs = [a for a in prog.inputs if any(x == a and s in lane for s, x, _ in prog.reads)]
    return dict(name=prog.name, signature=f"{prefix}_{prog.name}_batch(long n, {', '.join(args)})",
                inputs=inputs, N=N, size=size, parts=parts, has_params=has_params, pre=pre,
                body=body,
                fixed=fixed, scalar_call=f"{prefix}_{prog.name}({', '.join(call)})")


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
