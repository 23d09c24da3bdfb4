"""The C backend: ``anadyn_<name>.h`` and ``anadyn_<name>.c`` (C99, libm only).

Printer + templates (``templates/c_header.j2``, ``templates/c_source.j2``) over the same
straight-line programs as every backend (:mod:`anadyn.symbolic.program`).  Functions:

    void <name>_tau(const double q[], const double dq[], const double ddq[], double tau[]);
    void <name>_H(const double q[], double H[]);          (row-major, full N×N)
    void <name>_h(const double q[], const double dq[], double h[]);
    void <name>_G(const double q[], double G[]);
    void <name>_fd(const double q[], const double dq[], const double Q[], double ddq[]);
    void <name>_gyro(const double q[], const double dq[], double g[]);
    void <name>_fk(const double q[], double T[]);          (4×4 row-major pose of the tip frame)
    void <name>_jacobian(const double q[], double J[]);    (6×N: tip velocity, angular velocity)
    void <name>_fk_jacobian(const double q[], double T[], double J[]);   (both, trig shared)
    void <name>_Jdot_dq(const double q[], const double dq[], double Jdq[]);
    void <name>_tau_derivatives(const double q[], const double dq[], const double ddq[],
                                double dtau_dq[], double dtau_ddq[]);   (∂τ/∂q, ∂τ/∂q̇, N×N)
    void <name>_fd_derivatives(const double q[], const double dq[], const double Q[],
                               double dddq_dq[], double dddq_ddq[], double Hinv[]);

each with ``const double p[]`` last when the model keeps free symbolic parameters.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import symengine as se

from anadyn.codegen.printer import Printer
from anadyn.symbolic.schedule import schedule
from anadyn.symbolic.program import Program
from anadyn.codegen.template import render as render_template

EMITTED = ("tau", "H", "h", "G", "fd", "fk", "jacobian", "fk_jacobian", "Jdot_dq",
           "tau_derivatives",
           "fd_derivatives")
# with extras=True also (issue 5): energies, drive power with and without the gyroscopic forces,
# joint forces and moments (base frame, about the pole) — from the plain model, never the
# regrouped one (regrouping keeps τ but not the reactions)
EXTRAS = ("Ek", "Ep", "power", "power_nogyro", "joint_F", "joint_M")
OUT_NAME = {"tau": "tau", "H": "H", "h": "h", "G": "G", "fd": "ddq", "gyro": "g", "F": "F",
            "joint_F": "F", "joint_M": "M", "regressor": "Y", "fk": "T", "jacobian": "J",
            "Jdot_dq": "Jdq"}


class CPrinter(Printer):
    """The printer of the C backend (C99, libm): ``sin``, ``cos``, ``sqrt``, …, π as a literal,
    every number a double literal."""

    funcs = {"sin": "sin", "cos": "cos", "tan": "tan", "sqrt": "sqrt", "exp": "exp",
             "log": "log"}
    pi = "3.141592653589793"
    #: print sums of three or more terms in the order of their operands' ready cycles
    order_sums = True
    #: the macro of the source that takes a·b + c in one rounding (:meth:`_sum` writes each
    #: product term of a sum into it; ``c_source.j2`` defines it as C99's ``fma`` where
    #: ``<math.h>`` says that is fast, else as a·b + c); None: products and sums as written
    fma = "ANADYN_FMA"

    def number(self, e) -> str:
        """A number as a C double literal (``2.0``, ``0.5``, ``1e-06``)."""
        x = float(e)
        s = repr(x)
        if "e" not in s and "." not in s and "inf" not in s and "nan" not in s:
            s += ".0"
        return s

    def power(self, base: str, k: int) -> str:
        """base^k: repeated products up to k = 4, ``pow(base, k.0)`` above."""
        if k <= 4:
            return "*".join([base] * k)
        return f"pow({base}, {k}.0)"

    def real_power(self, base: str, ex: str) -> str:
        """base^ex for any other exponent (1.5, −½, a symbol): libm's ``pow``."""
        return f"pow({base}, {ex})"

    def print(self, e) -> str:
        """As :meth:`Printer.print`, with sign x (Coulomb friction) as
        ``((double)(x > 0.0) - (double)(x < 0.0))``: +1, −1, and 0 at x = 0."""
        if e.is_Add and self.ready is not None and (len(e.args) >= 3 or self.fma is not None and
                                                    any(_factors(_unsigned(a)[0])
                                                        for a in e.args)):
            return self._sum(e)[0]
        if e.is_Function and type(e).__name__ == "sign":
            x = self.print(e.args[0])
            x = x if e.args[0].is_Atom else f"({x})"
            return f"((double)({x} > 0.0) - (double)({x} < 0.0))"
        return super().print(e)

    #: {symbol: the cycle its value is ready} of the function being printed (None: sums are
    #: printed as written)
    ready: dict | None = None

    def time(self, e) -> int:
        """The cycle at which ``e`` is ready when every operation starts as soon as its operands
        are (LAT cycles per operation; a call CALL)."""
        if e.is_Symbol:
            return self.ready.get(e, 0) if self.ready else 0
        if e.is_Number or e.is_Atom:
            return 0
        if e.is_Add:
            return self._sum(e)[1] if self.ready is not None else \
                max(map(self.time, e.args)) + LAT * (len(e.args) - 1)
        if e.is_Mul:
            ts = sorted(self.time(a) for a in e.args if not a.is_Number)
            n = len(ts) - 1 + sum(1 for a in e.args if a.is_Number and abs(float(a)) != 1)
            return (ts[-1] if ts else 0) + LAT * max(n, 0)
        if e.is_Pow:
            return self.time(e.args[0]) + LAT * 2
        return max([self.time(a) for a in e.args] + [0]) + CALL

    def _sum(self, e) -> tuple[str, int]:
        """(text, ready cycle) of a sum of three or more terms, or of two of which one is a
        product to fuse (:meth:`_fusable`), added in the order that makes it ready soonest: the
        two terms ready first are added first, their sum goes back among the terms (so a long
        sum becomes a tree, and the term of a long chain, the moment of the next body, comes in
        last).  With :attr:`fma` each addition of a product term a·b (no division) is one fused
        a·b + c, as GCC contracts under ``-ffp-contract=fast``, but written out, so that ISO C
        builds (``-std=c99``, where GCC does not contract) fuse it too: of two products, the
        one ready later is fused (the other is multiplied meanwhile); a is the product of the
        factors but the one ready last, b that one.  (A sum of two terms and no product is
        printed as written: on a Zen 5 the ∂τ of the PUMA 560 ran 2–3 % slower with those in
        the order of this method, built with contraction.)"""
        import heapq

        heap = []
        for k, a in enumerate(e.args):
            b, neg = _unsigned(a)
            heap.append((self.time(a), k, self.print(b), neg, b.is_Add, self._fusable(b)))
        heapq.heapify(heap)
        k = len(heap)
        while len(heap) > 1:
            first, second = heapq.heappop(heap), heapq.heappop(heap)
            if second[5] is not None or first[5] is not None:
                fused, other = (second, first) if second[5] is not None else (first, second)
                (x, y, t), (t_other, _, z, n_other, c_other, _) = fused[5], other
                if fused[3] == n_other:                  # ±(x·y + z)
                    text, neg = f"{self.fma}({x}, {y}, {z})", n_other
                elif fused[3]:                           # z − x·y
                    text, neg = f"{self.fma}({_negated(x)}, {y}, {z})", False
                else:                                    # x·y − z
                    text, neg = f"{self.fma}({x}, {y}, {_negated(z, c_other)})", False
                heapq.heappush(heap, (max(t, t_other) + LAT, k, text, neg, False, None))
                k += 1
                continue
            t1, _, x, nx, cx, _ = first
            t2, _, y, ny, cy, _ = second
            x, y = (f"({x})" if cx else x), (f"({y})" if cy else y)
            if nx == ny:
                text, neg = f"{x} + {y}", nx
            elif ny:
                text, neg = f"{x} - {y}", False
            else:
                text, neg = f"{y} - {x}", False
            heapq.heappush(heap, (max(t1, t2) + LAT, k, text, neg, True, None))
            k += 1
        t, _, text, neg, _, _ = heap[0]
        return (f"-({text})" if neg else text), t

    def _fusable(self, b):
        """(a, b, the cycle both are ready) — the texts of the two factors of a fused a·b + c —
        of a product term ``b`` (positive; a square, cube or fourth power too) where
        :attr:`fma` is set and it has no division; else None.  b is the factor ready last (the
        first of equals), a the product of the others."""
        factors = None if self.fma is None else _factors(b)
        if factors is None:
            return None
        times = [self.time(f) for f in factors]
        last = max(range(len(factors)), key=lambda i: (times[i], -i))
        rest = factors[:last] + factors[last + 1:]
        x = rest[0] if len(rest) == 1 else se.Mul(*rest)
        y = factors[last]
        text = self.print(x)
        return (f"({text})" if x.is_Add else text), self.print(y), max(self.time(x), times[last])


def _factors(b):
    """The factors of a product term ``b`` that can be fused into a·b + c — its arguments, or
    x^(k−1) and x for x^k, k = 2 … 4 —; None for anything else (a sum, a call, a division)."""
    if b.is_Pow and b.args[1].is_Integer and 2 <= int(b.args[1]) <= 4:
        base, k = b.args[0], int(b.args[1])
        return [base if k == 2 else se.Pow(base, k - 1), base]
    if b.is_Mul and not any(f.is_Pow and f.args[1].is_Number and f.args[1] < 0 for f in b.args):
        return list(b.args)
    return None


def _unsigned(a):
    """(|a|, whether a is negative) of a term of a sum: a negative number or a product with a
    negative numeric factor is printed as its negation, subtracted."""
    neg = a.is_Mul and a.args[0].is_Number and a.args[0] < 0 or a.is_Number and a < 0
    return (-a if neg else a), neg


def _negated(text: str, compound: bool = False) -> str:
    """−text: a name or a number with a leading minus, anything else (a sum, ``compound``, a
    product, a call) as −(text) — GCC folds a negated product or FMA into the FMA that reads
    it (vfmsub, vfnmadd), where −a·b, parsed (−a)·b, costs a negation of its own."""
    return f"-{text}" if not compound and re.fullmatch(r"[\w.]+", text) else f"-({text})"


LAT, CALL = 4, 20      # cycles of a floating-point addition or multiplication, and of a call


def c_name(model_name: str) -> str:
    """The C identifier of a robot: its name with ``-`` (and anything else) → ``_``."""
    s = re.sub(r"[^0-9A-Za-z_]", "_", model_name)
    return s if re.match(r"[A-Za-z_]", s) else "_" + s


@dataclass
class _CFunction:
    name: str
    signature: str
    doc: str
    body: list
    ops: object
    sincos: bool = False           # whether the body calls anadyn_sincos
    #: the same function from the derivation's program for 16 vector registers
    #: (``Dynamics.narrow``), compiled instead where the target has no more
    narrow: "_CFunction | None" = None


C_RESERVED = {"auto", "break", "case", "char", "const", "continue", "default", "do", "double",
              "else", "enum", "extern", "float", "for", "goto", "if", "inline", "int", "long",
              "register", "restrict", "return", "short", "signed", "sizeof", "static", "struct",
              "switch", "typedef", "union", "unsigned", "void", "volatile", "while", "sin", "cos",
              "tan", "sqrt", "exp", "log", "pow", "main"}


def _function(prefix: str, prog: Program, has_params: bool, pr: CPrinter) -> _CFunction:
    args = [f"const double {a}[]" for a in prog.inputs]
    outs = [(OUT_NAME.get(prog.name, "out"), 0)] if not prog.parts else \
        [(name, first) for name, _, first in prog.out_parts]
    names = {str(s) for s, _, _ in prog.reads} | {str(s) for s, _ in prog.assignments}
    pr.avoid(C_RESERVED | set(prog.inputs) | {o for o, _ in outs} | {"p", f"{prefix}_{prog.name}"},
             names)
    args += [f"double {o}[]" for o, _ in outs]
    if has_params:
        args.append("const double p[]")
    sig = f"{prefix}_{prog.name}({', '.join(args)})"
    body = []
    read = {a for _, a, _ in prog.reads}
    for a in [*prog.inputs, "p"] if has_params else prog.inputs:
        if a not in read:
            body.append(f"(void){a};")
    for s, a, i in prog.reads:
        body.append(f"const double {pr(s)} = {a}[{i}];")
    trig, rest = _sincos_pairs(prog)
    if trig:
        n = len(trig)
        body.append(f"double {SINCOS_X}[{n}] = {{{', '.join(pr(x) for x in trig)}}}, "
                    f"{SINCOS_S}[{n}], {SINCOS_C}[{n}];")
        body.append(f"anadyn_sincos({n}, {SINCOS_X}, {SINCOS_S}, {SINCOS_C});")
        for k, x in enumerate(trig):
            for sym, (fn, arg) in trig_defs(prog).items():
                if arg == x:
                    body.append(f"const double {pr(sym)} = "
                                f"{SINCOS_S if fn == 'sin' else SINCOS_C}[{k}];")
    if pr.order_sums:
        pr.ready = {s: (CALL if s in trig_defs(prog) else 0) for s, _ in prog.assignments}
    defines, reads, lines = [], [], []
    for s, e in rest:
        defines.append(s)
        reads.append(e.free_symbols)
        lines.append(f"const double {pr(s)} = {pr(e)};")
        if pr.ready is not None:
            pr.ready[s] = pr.time(e)
    starts = [first for _, first in outs] + [len(prog.outputs)]
    for (o, first), end in zip(outs, starts[1:]):
        for idx in range(first, end):
            defines.append(None)
            reads.append(prog.outputs[idx].free_symbols)
            lines.append(f"{o}[{idx - first}] = {pr(prog.outputs[idx])};")
    pr.ready = None
    body += [lines[i] for i in schedule(defines, reads)]
    return _CFunction(prog.name, sig, prog.doc, body, prog.ops, bool(trig))


SINCOS_X, SINCOS_S, SINCOS_C = "anadyn_sc_x", "anadyn_sc_s", "anadyn_sc_c"


def trig_defs(prog: Program) -> dict:
    """{symbol: ("sin" | "cos", x)} of the assignments ``s = sin(x)``, ``c = cos(x)`` of a
    program whose x is one of its joint variables (``s_j = sin q_j``, ``c_j = cos q_j``) or one
    plus a number (sin(q_j + θ_j) of a frame turned by θ_j, :mod:`anadyn.dynamics.regroup`)."""
    reads = {s for s, _, _ in prog.reads}
    assigned = dict(prog.assignments)

    def angle(x):
        """x itself, its expression where x is a temporary q_j + θ_j; None if not an angle."""
        if x in reads:
            return x
        x = assigned.get(x, x)
        if x.is_Add and len(x.args) == 2 and sum(1 for a in x.args if a in reads) == 1 \
                and any(a.is_Number for a in x.args):
            return x
        return None

    out = {}
    for s, e in prog.assignments:
        if e.is_Function and type(e).__name__.lower() in ("sin", "cos"):
            x = angle(e.args[0])
            if x is not None:
                out[s] = (type(e).__name__.lower(), x)
    return out


def _sincos_pairs(prog: Program):
    """(the angles x whose sine or cosine the program assigns, the other assignments): the
    sines and cosines of joint variables are computed together by ``anadyn_sincos``."""
    td = trig_defs(prog)
    angles = []
    for _, (_, x) in td.items():
        if x not in angles:
            angles.append(x)
    # a temporary q_j + θ_j read by its sine and cosine only is written into the angles
    args = {e.args[0] for s, e in prog.assignments if s in td}
    used = set()
    for s, e in prog.assignments:
        if s not in td:
            used |= e.free_symbols
    for e in prog.outputs:
        used |= e.free_symbols
    return angles, [(s, e) for s, e in prog.assignments
                    if s not in td and not (s in args and s not in used)]


def programs(dyn, extras=False, names=EMITTED) -> list[Program]:
    """The programs the C backend emits (also what ``anadyn ops`` counts): the derivation's own
    (``names``), and with ``extras`` (True, or an :class:`~anadyn.dynamics.extras.Extras`) those
    of :data:`EXTRAS`, built over the extras' layer of definitions."""
    if names is EMITTED and dyn.model.has_friction:
        names = EMITTED + ("F",)          # the friction vector F(dq), with friction only
    progs = [dyn.program(n) for n in names]
    if extras:
        from anadyn.dynamics.extras import Extras, extras as build_extras
        from anadyn.dynamics.functions import extra_functions
        from anadyn.symbolic.program import build

        ex = extras if isinstance(extras, Extras) else build_extras(dyn)
        progs += [build(dyn, f) for f in extra_functions(ex) if f.name in EXTRAS]
    return progs


def render(dyn, progs=None, extras: bool = False, stem: str | None = None) -> tuple[str, str, str]:
    """(file stem, header text, source text); ``progs`` from :func:`programs` if already built;
    ``stem`` the file stem (default ``anadyn_<name>``)."""
    from anadyn import __version__

    model = dyn.model
    prefix = c_name(model.name)
    stem = stem or f"anadyn_{prefix}"
    pr = CPrinter()
    has_params = bool(dyn.params)
    # a derivation's programs for 16 vector registers (a regressor's layer has none)
    narrow_of = getattr(dyn, "narrow_program", lambda name: None)
    funcs = []
    for p in progs or programs(dyn, extras):
        f = _function(prefix, p, has_params, pr)
        narrow = narrow_of(p.name)
        if narrow is not None and p is dyn.program(p.name):
            f.narrow = _function(prefix, narrow, has_params, pr)
        funcs.append(f)
    joints = []
    for i, b in enumerate(model.bodies):
        t = b.joint.type
        joints.append(f"q[{i}]: {b.joint.name or 'j%d' % (i + 1)} ({t.name}; body {b.name}; "
                      f"q in {t.coordinate}, Q in {t.unit.replace('·', '*')})")
    defaults = dict(model.defaults)
    params = [(str(s), _c_number(defaults[str(s)]) if str(s) in defaults else None)
              for s in dyn.params]
    ctx = dict(title=model.title, version=__version__, source=Path(model.source).name,
               N=model.N, joints=joints, params=params,
               all_defaults=bool(params) and all(v is not None for _, v in params), functions=funcs,
               name_width=max([8] + [len(f.name) for f in funcs]),
               guard=f"{c_name(stem).upper()}_H", NAME=prefix.upper(), header=f"{stem}.h",
               sincos=any(f.sincos or (f.narrow is not None and f.narrow.sincos) for f in funcs),
               narrow=any(f.narrow is not None for f in funcs),
               fma=any(f"{pr.fma}(" in line for g in funcs for h in (g, g.narrow) if h
                       for line in h.body))
    return stem, render_template("c_header.j2", **ctx), \
        render_template("c_source.j2", **ctx)


def _c_number(x: float) -> str:
    """A parameter default as a C double literal that reads back to the same number."""
    return CPrinter().number(float(x))


def write(dyn, folder, progs=None, extras: bool = False, stem: str | None = None) -> list[Path]:
    """Write the header and source into ``folder`` (both, or neither: atomic writes); ``stem``
    as for :func:`render`."""
    from anadyn.files import atomic_write_many

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    stem, h, c = render(dyn, progs, extras, stem)
    return atomic_write_many([(folder / f"{stem}.h", h), (folder / f"{stem}.c", c)])


def render_batch(dyn, progs, stem: str) -> str:
    """The batch entry points ``<name>_<f>_batch(n, inputs…, out, p)`` over the functions of
    ``progs`` (template ``c_batch.j2``): each calls ``<name>_<f>`` on n consecutive states of
    row-major arrays — one call from Python for a whole batch (:mod:`anadyn.numeric.compiled`)."""
    from anadyn import __version__

    prefix = c_name(dyn.model.name)
    N = dyn.N
    has_params = bool(dyn.params)
    funcs = []
    for prog in progs:
        outs = []
        for name, shape, _ in prog.out_parts:
            size = 1
            for d in shape:
                size *= d
            outs.append((name, size))
        args = [f"const double *{a}" for a in prog.inputs] + \
            [f"double *{o}" for o, _ in outs] + ["const double *p"]
        call = [f"{a} + i * {N}" for a in prog.inputs] + [f"{o} + i * {n}" for o, n in outs]
        if has_params:
            call.append("p")
        funcs.append(dict(batch_signature=f"{prefix}_{prog.name}_batch(long n, {', '.join(args)})",
                          call=f"{prefix}_{prog.name}({', '.join(call)})"))
    return render_template("c_batch.j2", version=__version__, header=f"{stem}.h",
                                                 functions=funcs, has_params=has_params)


CFLAGS = ("-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-O2")


def compile_shared(dyn, folder, cc: str = "cc", flags=CFLAGS,
                   extras: bool = False) -> "CLibrary":
    """Write, compile (as a shared library, warnings are errors) and load the generated C."""
    import subprocess

    folder = Path(folder)
    h, c = write(dyn, folder, extras=extras)
    lib = folder / f"{c.stem}.so"
    cmd = [cc, *flags, "-shared", "-fPIC", str(c), "-o", str(lib), "-lm"]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0 or res.stderr.strip():
        raise RuntimeError(f"{' '.join(cmd)}\n{res.stderr}")
    return CLibrary(dyn, lib)


class CLibrary:
    """The compiled functions, called through ctypes one state at a time (for tests)."""

    def __init__(self, dyn, path):
        import ctypes

        self.N = dyn.N
        self.prefix = c_name(dyn.model.name)
        self.lib = ctypes.CDLL(str(path))
        self._ct = ctypes

    def __call__(self, fname: str, *arrays, p=None, out_shape=None):
        import numpy as np

        ct = self._ct
        f = getattr(self.lib, f"{self.prefix}_{fname}")
        bufs = [np.ascontiguousarray(a, dtype=float) for a in arrays]
        n = {"H": self.N * self.N, "Ek": 1, "Ep": 1, "power": 1, "power_nogyro": 1,
             "joint_F": 3 * self.N, "joint_M": 3 * self.N}.get(fname, self.N)
        out = np.zeros(n)
        args = [b.ctypes.data_as(ct.POINTER(ct.c_double)) for b in bufs]
        args.append(out.ctypes.data_as(ct.POINTER(ct.c_double)))
        if p is not None and len(p):
            pb = np.ascontiguousarray(p, dtype=float)
            args.append(pb.ctypes.data_as(ct.POINTER(ct.c_double)))
            bufs.append(pb)
        f.restype = None
        f(*args)
        if fname == "H":
            return out.reshape(self.N, self.N)
        return out.reshape(self.N, 3) if fname.startswith("joint_") else out
