"""make bench, part 7: the generated τ against CasADi's straight-line Newton–Euler, robots without
DH structure.

For every robot (random 6-body chains with frame-aligned revolute axes and general offsets, a few
random general chains, PUMA 560 and UR5 for reference) two C functions of τ(q, q̇, q̈):

* anadyn's ``<name>_tau`` (``derive(model).program("tau")``, :mod:`anadyn.codegen.c_backend`);
* a robot-specific recursive Newton–Euler written in CasADi SX with the numbers baked in (the
  conventions of :func:`anadyn.numeric.reference.rnea`: frames parallel to the base at q = 0,
  body-frame recursion, inertia about the pole), ``ca.Function`` → ``CodeGenerator`` C:

      ω_j = D_jᵀ ω_{j−1} + a_j q̇_j,   ω̇_j = D_jᵀ ω̇_{j−1} + a_j q̈_j + q̇_j ω_j × a_j
      r̈_j = D_jᵀ [r̈_{j−1} + ω̇_{j−1} × R_j + ω_{j−1} × (ω_{j−1} × R_j)
                   + ρ_j (2 q̇_j ω_{j−1} × a_j + q̈_j a_j)],      r̈_0 = −g
      F_j = m_j r̈_j + ω̇_j × s_j + ω_j × (ω_j × s_j) + D_{j+1} F_{j+1}
      M_j = I_j ω̇_j + ω_j × I_j ω_j + s_j × r̈_j + D_{j+1} M_{j+1} + R_{j+1} × D_{j+1} F_{j+1}
      τ_j = [rotating] a_j·M_j + ρ_j a_j·F_j

  with D_j = a aᵀ + c_j (E − a aᵀ) + s_j [a]ₓ written entry by entry (zero entries left out).

Both compiled with ``cc -O3 -march=native`` into separate objects and timed by one C harness over
the same random states (median over blocks of the mean ns per call); the harness also checks
that both give the same τ.  Operation counts: anadyn's ``Program.ops``; CasADi's by counting the
SX instructions (mul, add/sub; negation free as in anadyn's count; ``n_instructions`` too).
Prints a Markdown table; ``--json FILE`` saves the rows.  ``--baseline DIR`` (the ``--build``
folder of an earlier run, e.g. of an older anadyn) times that run's C in the same harness too:
the table then gives before → after.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

FLAGS = ["-O3", "-march=native", "-DNDEBUG"]
STATES = 64
BLOCKS = 401
ALIGNED_SEEDS = (0, 1, 2, 3, 4, 5)
GENERAL_SEEDS = (10, 11, 12)


def robots(quick: bool = False):
    """(label, model) of the benchmark: frame-aligned random 6-body revolute chains, random
    general chains (any joint type, half the axes oblique), PUMA 560 and UR5 (no drives)."""
    from anadyn import load
    from anadyn.verify.random_robots import random_model

    out = []
    for s in ALIGNED_SEEDS[:2] if quick else ALIGNED_SEEDS:
        m = random_model(np.random.default_rng(s), 6, aligned_axes_prob=1.0,
                         joint_types=("revolute",), name=f"aligned{s}")
        out.append((f"aligned-{s}", m))
    for s in GENERAL_SEEDS[:1] if quick else GENERAL_SEEDS:
        m = random_model(np.random.default_rng(s), 6, name=f"general{s}")
        out.append((f"general-{s}", m))
    for n in ("puma560", "ur5"):
        out.append((n, load(n).without_drives()))
    return out


def _rotation(a, s, c):
    """D = a aᵀ + c (E − a aᵀ) + s [a]ₓ for numeric a, with the SX s, c; numeric zero entries
    stay 0.0 (so that no operation is spent on them)."""
    ax = [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]]
    D = []
    for r in range(3):
        row = []
        for k in range(3):
            aa = a[r] * a[k]
            e = (1.0 if r == k else 0.0) - aa
            x = 0.0
            if aa != 0.0:
                x = aa
            if e != 0.0:
                x = x + (c if e == 1.0 else e * c)
            if ax[r][k] != 0.0:
                x = x + (s if ax[r][k] == 1.0 else (-s if ax[r][k] == -1.0 else ax[r][k] * s))
            row.append(x)
        D.append(row)
    return D


def _mul(x, y):
    if isinstance(x, float) and x == 0.0 or isinstance(y, float) and y == 0.0:
        return 0.0
    if isinstance(x, float) and x == 1.0:
        return y
    if isinstance(y, float) and y == 1.0:
        return x
    return x * y


def _sum(*xs):
    xs = [x for x in xs if not (isinstance(x, float) and x == 0.0)]
    if not xs:
        return 0.0
    out = xs[0]
    for x in xs[1:]:
        out = out + x
    return out


def _neg(x):
    return -x if not _zero(x) else 0.0


def _zero(x):
    return isinstance(x, float) and x == 0.0


def _cross(u, v):
    return [_sum(_mul(u[1], v[2]), _neg(_mul(u[2], v[1]))),
            _sum(_mul(u[2], v[0]), _neg(_mul(u[0], v[2]))),
            _sum(_mul(u[0], v[1]), _neg(_mul(u[1], v[0])))]


def _mat(M, v):
    return [_sum(*(_mul(M[r][k], v[k]) for k in range(3))) for r in range(3)]


def _matT(M, v):
    return [_sum(*(_mul(M[k][r], v[k]) for k in range(3))) for r in range(3)]


def _vadd(*vs):
    return [_sum(*(v[r] for v in vs)) for r in range(3)]


def _scale(v, x):
    return [_mul(x, e) for e in v]


def _dot(u, v):
    return _sum(*(_mul(u[k], v[k]) for k in range(3)))


def casadi_rnea(nm, name: str):
    """The CasADi SX function ``name(q, dq, ddq) -> tau`` of the Newton–Euler recursion of the
    module docstring for the numeric model ``nm``, numbers baked in."""
    import casadi as ca

    N = nm.N
    q, dq, ddq = ca.SX.sym("q", N), ca.SX.sym("dq", N), ca.SX.sym("ddq", N)
    f = lambda x: [float(v) for v in x]  # noqa: E731
    eye = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    D, R, A = [eye], [None], [None]
    for j in range(N):
        a = f(nm.axis[j])
        A.append(a)
        rot = nm.types[j] != "prismatic"
        D.append(_rotation(a, ca.sin(q[j]), ca.cos(q[j])) if rot else eye)
        off = f(nm.offset[j])
        rho = float(nm.rho[j])
        R.append([_sum(off[k], _mul(rho * a[k], q[j]) if rho * a[k] != 0.0 else 0.0)
                  for k in range(3)])
    D.append(eye)
    R.append([0.0, 0.0, 0.0])
    w, dw, ddr = [[0.0] * 3], [[0.0] * 3], [[-float(x) for x in nm.gravity]]
    for j in range(1, N + 1):
        a, Dj, Rj, rho = A[j], D[j], R[j], float(nm.rho[j - 1])
        wp, dwp = w[-1], dw[-1]
        acc = _vadd(ddr[-1], _cross(dwp, Rj), _cross(wp, _cross(wp, Rj)))
        if rho != 0.0:
            acc = _vadd(acc, _scale(_cross(wp, a), 2.0 * rho * dq[j - 1]),
                        _scale(a, rho * ddq[j - 1]))
        ddr.append(_matT(Dj, acc))
        if nm.types[j - 1] != "prismatic":
            wi = _vadd(_matT(Dj, wp), _scale(a, dq[j - 1]))
            dwi = _vadd(_matT(Dj, dwp), _scale(_cross(wi, a), dq[j - 1]), _scale(a, ddq[j - 1]))
        else:
            wi, dwi = wp, dwp
        w.append(wi)
        dw.append(dwi)
    F, M, tau = [0.0] * 3, [0.0] * 3, [None] * N
    for j in range(N, 0, -1):
        s, I, m = f(nm.first_moment[j - 1]), [f(r) for r in nm.inertia[j - 1]], \
            float(nm.mass[j - 1])
        Fn, Mn = _mat(D[j + 1], F), _mat(D[j + 1], M)
        wj, dwj, ddrj = w[j], dw[j], ddr[j]
        F = _vadd(_scale(ddrj, m), _cross(dwj, s), _cross(wj, _cross(wj, s)), Fn)
        M = _vadd(_mat(I, dwj), _cross(wj, _mat(I, wj)), _cross(s, ddrj), Mn,
                  _cross(R[j + 1], Fn))
        rho = float(nm.rho[j - 1])
        t = _dot(A[j], M) if nm.types[j - 1] != "prismatic" else 0.0
        if rho != 0.0:
            t = _sum(t, _mul(rho, _dot(A[j], F)))
        tau[j - 1] = t
    out = ca.vertcat(*[ca.SX(x) if isinstance(x, float) else x for x in tau])
    return ca.Function(name, [q, dq, ddq], [out])


def casadi_ops(fn) -> dict:
    """Operation counts of an SX function's instructions, by anadyn's rules (a negation is free;
    sin and cos are calls)."""
    import casadi as ca

    mul = add = div = trig = call = 0
    for k in range(fn.n_instructions()):
        op = fn.instruction_id(k)
        if op in (ca.OP_MUL, ca.OP_SQ):
            mul += 1
        elif op in (ca.OP_ADD, ca.OP_SUB, ca.OP_TWICE):
            add += 1
        elif op in (ca.OP_DIV, ca.OP_INV):
            div += 1
        elif op in (ca.OP_SIN, ca.OP_COS):
            trig += 1
        elif op in (ca.OP_CONST, ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_NEG):
            pass
        else:
            call += 1
    return dict(mul=mul, add=add, div=div, trig=trig, call=call, n=fn.n_instructions())


def harness(rows) -> str:
    out = ["#include <math.h>", "#include <stdio.h>", "#include <stdlib.h>", "#include <string.h>",
           "#include <time.h>"]
    for r in rows:
        out.append(f'#include "{r["header"]}"')
    out.append('#include "casadi_rnea.h"')
    out.append("""
static volatile double sink;
static double now_ns(void) {
  struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec * 1e9 + t.tv_nsec;
}
static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b; return (x > y) - (x < y);
}
static double median(double *t, int n) { qsort(t, n, sizeof(double), cmp); return t[n / 2]; }
""")
    for r in rows:
        if r.get("base"):
            pa = ", const double p[]" if len(r["p"]) else ""
            out.append(f"void {r['ident']}_base_tau(const double q[], const double dq[], "
                       f"const double ddq[], double tau[]{pa});")
    out.append(f"int main(void) {{\n  const int S = {STATES}, B = {BLOCKS};\n"
               "  static double tb[3][4096];")
    for r in rows:
        N, i, c = r["N"], r["ident"], r["cas"]
        arr = lambda a: ", ".join(f"{x:.17g}" for x in np.asarray(a).ravel())  # noqa: E731
        p = arr(r["p"]) if len(r["p"]) else "0.0"
        pa = ", p" if len(r["p"]) else ""
        base = (f"{{ double t3 = now_ns(); for (int s = 0; s < S; ++s) {{ "
                f"{i}_base_tau(q + s*{N}, v + s*{N}, a + s*{N}, t1{pa}); sink = t1[0]; }} "
                f"tb[2][b] = (now_ns() - t3) / S; }}" if r.get("base") else "")
        out.append(f"""  {{
    static const double q[] = {{{arr(r['q'])}}}, v[] = {{{arr(r['v'])}}}, a[] = {{{arr(r['a'])}}};
    static const double p[] = {{{p}}}; (void)p;
    double t1[{N}], t2[{N}], err = 0;
    const casadi_real *arg[{max(r['sz_arg'], 3)}]; casadi_real *res[{max(r['sz_res'], 1)}];
    casadi_int iw[{max(r['sz_iw'], 1)}]; casadi_real w[{max(r['sz_w'], 1)}];
    res[0] = t2;
    for (int s = 0; s < S; ++s) {{
      {i}_tau(q + s*{N}, v + s*{N}, a + s*{N}, t1{pa});
      arg[0] = q + s*{N}; arg[1] = v + s*{N}; arg[2] = a + s*{N};
      {c}(arg, res, iw, w, 0);
      for (int k = 0; k < {N}; ++k) {{
        double e = fabs(t1[k] - t2[k]) / (1 + fabs(t2[k])); if (e > err) err = e;
      }}
    }}
    for (int b = 0; b < B; ++b) {{
      double t0 = now_ns();
      for (int s = 0; s < S; ++s) {{ {i}_tau(q + s*{N}, v + s*{N}, a + s*{N}, t1{pa});
        sink = t1[0]; }}
      double t_1 = now_ns();
      for (int s = 0; s < S; ++s) {{
        arg[0] = q + s*{N}; arg[1] = v + s*{N}; arg[2] = a + s*{N};
        {c}(arg, res, iw, w, 0); sink = t2[0]; }}
      double t_2 = now_ns();
      tb[0][b] = (t_1 - t0) / S; tb[1][b] = (t_2 - t_1) / S;
      {base}
    }}
    printf("{{\\"robot\\": \\"{r['label']}\\", \\"anadyn_ns\\": %.2f, \\"casadi_ns\\": %.2f, "
           "\\"base_ns\\": %.2f, \\"err\\": %.3g}}\\n", median(tb[0], B), median(tb[1], B),
           {"median(tb[2], B)" if r.get("base") else "0.0"}, err);
  }}""")
    out.append("  return 0;\n}")
    return "\n".join(out)


def _baseline(folder: Path, build: Path, r) -> dict | None:
    """The earlier run's C of robot ``r`` (``folder/<robot>/anadyn_<name>.[ch]``) copied into
    ``build`` with its τ renamed ``<name>_base_tau``, and its operation count (from the header):
    {"source", "ops"}; None if that run has no such robot."""
    stem = f"anadyn_{r['ident']}"
    src = folder / r["label"] / f"{stem}.c"
    if not src.exists():
        return None
    out = build / r["label"] / "base"
    out.mkdir(parents=True, exist_ok=True)
    for ext in ("c", "h"):
        text = (folder / r["label"] / f"{stem}.{ext}").read_text()
        (out / f"{stem}.{ext}").write_text(text.replace(f"{r['ident']}_tau(",
                                                        f"{r['ident']}_base_tau("))
    m = re.search(r"^ \*   tau +(\d+) +(\d+)", (out / f"{stem}.h").read_text(), re.M)
    return {"source": str(out / f"{stem}.c"),
            "ops": {"mul": int(m.group(1)), "add": int(m.group(2))} if m else None}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default="build/bench/general_ops")
    ap.add_argument("--json", default=None, help="write the rows as JSON")
    ap.add_argument("--baseline", default=None, metavar="DIR",
                    help="time the C of an earlier run's --build folder too (before -> after)")
    ap.add_argument("--quick", action="store_true", help="2 aligned, 1 general robot, PUMA, UR5")
    args = ap.parse_args(argv)
    import warnings

    warnings.simplefilter("ignore")
    import casadi as ca

    from anadyn import derive
    from anadyn.codegen import c_backend
    from anadyn.numeric.evaluate import Evaluator

    build = Path(args.build).resolve()
    build.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(2026)
    cg = ca.CodeGenerator("casadi_rnea.c", {"with_header": True})
    rows = []
    for label, model in robots(args.quick):
        model = dataclasses.replace(model, name=label)
        t0 = time.perf_counter()
        dyn = derive(model)
        prog = dyn.program("tau")
        h, c = c_backend.write(dyn, build / label, [prog])
        derive_s = time.perf_counter() - t0
        ev = Evaluator(dyn)
        nm = model.numeric(ev.values)
        ident = c_backend.c_name(model.name)
        fn = casadi_rnea(nm, f"cas_{ident}")
        cg.add(fn)
        N = model.N
        rows.append(dict(label=label, ident=ident, cas=f"cas_{ident}", N=N, header=str(h),
                         source=str(c), p=ev.p, q=rng.uniform(-np.pi, np.pi, (STATES, N)),
                         v=rng.normal(0, 1, (STATES, N)), a=rng.normal(0, 1, (STATES, N)),
                         ops=prog.ops.as_dict(), cas_ops=casadi_ops(fn), derive_s=derive_s,
                         sz_arg=fn.sz_arg(), sz_res=fn.sz_res(), sz_iw=fn.sz_iw(),
                         sz_w=fn.sz_w()))
        print(f"general_ops_bench: {label}: derived in {derive_s:.1f} s", flush=True)
    if args.baseline:
        for r in rows:
            r["base"] = _baseline(Path(args.baseline), build, r)
    cg.generate(str(build) + os.sep)
    (build / "harness.c").write_text(harness(rows))
    objs = []
    for src in [r["source"] for r in rows] + [r["base"]["source"] for r in rows if r.get("base")] \
            + [str(build / "casadi_rnea.c"),
                                              str(build / "harness.c")]:
        o = str(Path(src).with_suffix(".o"))
        subprocess.run(["cc", "-std=gnu99", *FLAGS, "-w", f"-I{build}", "-c", src, "-o", o],
                       check=True)
        objs.append(o)
    exe = build / "harness"
    subprocess.run(["cc", *objs, "-lm", "-o", str(exe)], check=True)
    res = subprocess.run([str(exe)], capture_output=True, text=True, check=True)
    timed = {d["robot"]: d for d in map(json.loads, res.stdout.splitlines())}
    before = any(r.get("base") for r in rows)
    if before:
        print("\n| robot | anadyn mul/add before → after | CasADi mul/add (instr.) | anadyn ns "
              "before → after | CasADi ns | ratio before → after |")
    else:
        print("\n| robot | anadyn mul/add | CasADi mul/add (instr.) | anadyn ns | CasADi ns "
              "| ratio |")
    print("|---|---:|---:|---:|---:|---:|")
    table = []
    for r in rows:
        t, o, co = timed[r["label"]], r["ops"], r["cas_ops"]
        ratio = t["anadyn_ns"] / t["casadi_ns"]
        row = dict(robot=r["label"], anadyn_ops=o, casadi_ops=co, anadyn_ns=t["anadyn_ns"],
                   casadi_ns=t["casadi_ns"], ratio=ratio, err=t["err"], derive_s=r["derive_s"])
        ops, ns, rat = f"{o['mul']}/{o['add']}", f"{t['anadyn_ns']:.0f}", f"{ratio:.2f}x"
        b = r.get("base")
        if b:
            bo = b["ops"] or {"mul": "?", "add": "?"}
            ops = f"{bo['mul']}/{bo['add']} → {ops}"
            ns = f"{t['base_ns']:.0f} → {ns}"
            rat = f"{t['base_ns'] / t['casadi_ns']:.2f}x → {rat}"
            row.update(base_ops=b["ops"], base_ns=t["base_ns"],
                       base_ratio=t["base_ns"] / t["casadi_ns"])
        print(f"| {r['label']} | {ops} | {co['mul']}/{co['add']} ({co['n']}) | {ns} | "
              f"{t['casadi_ns']:.0f} | {rat} |")
        assert t["err"] < 1e-9, f"{r['label']}: anadyn's tau and CasADi's differ ({t['err']})"
        table.append(row)
    aligned = [t["ratio"] for t in table if t["robot"].startswith("aligned")]
    if aligned:
        print(f"\naligned random robots: median ratio {np.median(aligned):.2f}x "
              f"(max {max(aligned):.2f}x)")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(table, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
