"""make bench: ∂τ by register file — anadyn's two programs and CasADi's AD, built for 16 and 32.

x86 without AVX-512 has 16 vector registers (``-march=x86-64-v3``, plain ``-O2``, Zen 1–3,
Intel's client cores), AVX-512 and AArch64 have 32.  Where another candidate ∂τ keeps fewer
values live, the generated C compiles it for 16 registers (``ANADYN_REGISTERS``, chosen from the
target's macros; ``Dynamics.narrow``).  For every robot whose C has such a second program this
times, in one C process per build, every robot's three functions in turn inside every block,

* ``<name>_tau_derivatives`` compiled with ``-DANADYN_REGISTERS=16`` (the program for 16) and
  with ``-DANADYN_REGISTERS=32`` (the one of fewest operations),
* CasADi's AD of its Newton–Euler (as in ``bench/deriv_bench.py``),

each built as ``-O3 -march=x86-64`` (SSE2, what GCC targets without ``-march``),
``-march=x86-64-v3`` (AVX2 and FMA, where the CPU runs them) — 16 registers both — and
``-march=native``, with ``-ffp-contract=fast``.  Each figure is the median over blocks of
the mean time per call; the harness first checks that all three agree to 1e-9 (relative) at
every state.  Each harness is linked twice, the second time behind 1040 bytes of padding
(``bench/deriv_bench.py``'s), and both figures are printed: the same objects run some 10 %
apart from one process to the next.  Prints a Markdown table; ``--json FILE`` saves the figures.
"""
from __future__ import annotations

import argparse
import datetime
import json
import platform
import subprocess
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import machine  # noqa: E402
from c_bench import FLAGS  # noqa: E402
from deriv_bench import PAD_ASM, casadi_c, compiled_registers, robot_model  # noqa: E402
from anadyn import derive  # noqa: E402
from anadyn.codegen import c_backend  # noqa: E402
from anadyn.numeric.evaluate import Evaluator  # noqa: E402

ROBOTS = ["puma560", "ur5", "iiwa14", "rx90", "stanford", "panda", "random6", "random6-aligned"]
STATES = 64
BLOCKS = 401
#: the builds: (label, -march flag); x86-64-v3 only where the CPU runs AVX2 and FMA
BUILDS = [("x86-64 (SSE2, 16 registers)", "-march=x86-64"),
          ("x86-64-v3 (AVX2, 16 registers)", "-march=x86-64-v3"), ("native", "-march=native")]


def harness(robots) -> str:
    """A C program that checks, then times ``_r16``, ``_r32`` and CasADi's AD of every robot:
    each block runs every robot's three in turn (so that a slow spell of the machine falls on
    all of them alike), each figure the median over blocks."""
    arr = lambda a: ", ".join(f"{x:.17g}" for x in np.asarray(a).ravel())  # noqa: E731
    out = ["#define _POSIX_C_SOURCE 199309L", "#include <math.h>", "#include <stdio.h>",
           "#include <stdlib.h>", "#include <time.h>"]
    for r in robots:
        out.append(f'#include "{r["ca_header"]}"')
        pa = ", const double p[]" if len(r["p"]) else ""
        for v in ("r16", "r32"):
            out.append(f"void {r['ident']}_dtau_{v}(const double q[], const double dq[], "
                       f"const double ddq[], double a[], double b[]{pa});")
    out.append(f"""
enum {{ S = {STATES}, B = {BLOCKS} }};
static volatile double sink;
static double now(void) {{ struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t);
                          return t.tv_sec * 1e9 + t.tv_nsec; }}
static int cmp(const void *a, const void *b) {{ double x = *(const double *)a,
                                               y = *(const double *)b; return (x > y) - (x < y); }}
static double rel(double x, double y) {{ return fabs(x - y) / (1 + fabs(y)); }}
static const double *arg[8]; static double *res[8]; static casadi_int iw[8];
static double w[100000];""")
    for r in robots:
        N, i = r["N"], r["ident"]
        pa = ", p" if len(r["p"]) else ""
        out.append(f"""
static const double {i}_q[] = {{{arr(r['q'])}}}, {i}_v[] = {{{arr(r['v'])}}},
    {i}_a[] = {{{arr(r['a'])}}}, {i}_p[] = {{{arr(r['p']) if len(r['p']) else '0.0'}}};
static double {i}_d[3][2][{N * N}], {i}_t[3][B];
/* the largest relative difference of the three at the states, -1 if CasADi's work is too big */
static double {i}_check(void) {{
  const double *q = {i}_q, *v = {i}_v, *a = {i}_a, *p = {i}_p; (void)p;
  double (*d)[2][{N * N}] = {i}_d, err = 0;
  const int N = {N}, M = {N * N};
  casadi_int na, nr, niw, nw;
  {i}_ca_dtau_work(&na, &nr, &niw, &nw);
  if (na > 8 || nr > 8 || niw > 8 || nw > 100000) return -1;
  for (int s = 0; s < S; ++s) {{
    {i}_dtau_r16(q + s*N, v + s*N, a + s*N, d[0][0], d[0][1]{pa});
    {i}_dtau_r32(q + s*N, v + s*N, a + s*N, d[1][0], d[1][1]{pa});
    arg[0] = q + s*N; arg[1] = v + s*N; arg[2] = a + s*N; res[0] = d[2][0]; res[1] = d[2][1];
    {i}_ca_dtau(arg, res, iw, w, 0);
    /* CasADi's Jacobians are column-major, anadyn's row-major */
    for (int k = 0; k < M; ++k) for (int o = 0; o < 2; ++o) {{
      const double c = d[2][o][(k % N) * N + k / N];
      err = fmax(err, fmax(rel(d[0][o][k], c), rel(d[1][o][k], c)));
    }}
  }}
  return err;
}}
static void {i}_block(int b) {{
  const double *q = {i}_q, *v = {i}_v, *a = {i}_a, *p = {i}_p; (void)p;
  double (*d)[2][{N * N}] = {i}_d;
  const int N = {N};
  double t0 = now();
  for (int s = 0; s < S; ++s) {{ {i}_dtau_r16(q + s*N, v + s*N, a + s*N, d[0][0], d[0][1]{pa});
                                 sink = d[0][0][0]; }}
  double t1 = now();
  for (int s = 0; s < S; ++s) {{ {i}_dtau_r32(q + s*N, v + s*N, a + s*N, d[1][0], d[1][1]{pa});
                                 sink = d[1][0][0]; }}
  double t2 = now();
  for (int s = 0; s < S; ++s) {{ arg[0] = q + s*N; arg[1] = v + s*N; arg[2] = a + s*N;
    res[0] = d[2][0]; res[1] = d[2][1]; {i}_ca_dtau(arg, res, iw, w, 0); sink = d[2][0][0]; }}
  double t3 = now();
  {i}_t[0][b] = (t1 - t0) / S; {i}_t[1][b] = (t2 - t1) / S; {i}_t[2][b] = (t3 - t2) / S;
}}""")
    out.append("int main(void) {")
    for r in robots:
        out.append(f"  double {r['ident']}_err = {r['ident']}_check();\n"
                   f"  if ({r['ident']}_err < 0) return 1;")
    out.append("  for (int b = 0; b < B; ++b) {")
    out += [f"    {r['ident']}_block(b);" for r in robots]
    out.append("  }")
    for r in robots:
        i = r["ident"]
        out.append(f"""  for (int k = 0; k < 3; ++k) qsort({i}_t[k], B, sizeof(double), cmp);
  printf("{{\\"robot\\": \\"{r['name']}\\", \\"r16\\": %.2f, \\"r32\\": %.2f, "
         "\\"casadi\\": %.2f, \\"err\\": %.3g}}\\n", {i}_t[0][B/2], {i}_t[1][B/2],
         {i}_t[2][B/2], {i}_err);""")
    out.append("  return 0;\n}")
    return "\n".join(out)


def runs_avx2() -> bool:
    """Whether this CPU runs x86-64-v3 code (AVX2 and FMA)."""
    try:
        flags = Path("/proc/cpuinfo").read_text()
    except OSError:
        return False
    return all(f" {f}" in flags for f in ("avx2", "fma", "bmi2"))


def table(robots, rows) -> str:
    out = ["∂τ/∂q, ∂τ/∂q̇ by register file: anadyn's program for 16 registers and its program of "
           "fewest operations (for 32), each compiled on its own, against CasADi's AD (ns per "
           "call; each cell: the harness as built / linked behind 1040 bytes of padding)", "",
           "| robot | ops for 16 / for 32 | build | for 16 | for 32 | CasADi AD | "
           "compiled / CasADi |", "|---|---|---|---:|---:|---:|---:|"]
    for r in robots:
        o16, o32 = r["ops16"], r["ops32"]
        for label, _ in BUILDS:
            runs = rows.get((label, r["name"]))
            if runs is None:
                continue
            # what the C compiles for this build: the program for 16 where the target has 16
            mine = "r16" if label.endswith("16 registers)") or not r["native32"] else "r32"
            cell = lambda k: " / ".join(f"{x[k]:.0f}" for x in runs)  # noqa: E731
            ratio = " / ".join(f"{x[mine] / x['casadi']:.2f}" for x in runs)
            out.append(f"| {r['name']} | {o16} / {o32} | {label} | {cell('r16')} | "
                       f"{cell('r32')} | {cell('casadi')} | {ratio} |")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", nargs="*", default=None)
    ap.add_argument("--build", default="build/registers_bench")
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    build = Path(args.build)
    build.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(2026)
    robots, skipped = [], []
    for n in args.robots or ROBOTS:
        model = robot_model(n)
        dyn = derive(model)
        main_p = dyn.program("tau_derivatives")
        narrow = dyn.narrow_program("tau_derivatives")
        if narrow is None:
            skipped.append(n)
            continue
        ident = c_backend.c_name(model.name)
        h, c = c_backend.write(dyn, build / n, [main_p])
        ev = Evaluator(dyn)
        nm = model.numeric(ev.values)
        ch, cc, _ = casadi_c(nm, ident, build / n)
        N = model.N
        robots.append(dict(name=n, ident=ident, N=N, source=str(c.resolve()),
                           native32=compiled_registers(c, FLAGS) == 32,
                           ca_header=str(ch.resolve()), ca_source=str(cc.resolve()), p=ev.p,
                           q=rng.uniform(-np.pi, np.pi, (STATES, N)),
                           v=rng.normal(0, 1, (STATES, N)), a=rng.normal(0, 1, (STATES, N)),
                           ops16=f"{narrow.ops.mul}/{narrow.ops.add}",
                           ops32=f"{main_p.ops.mul}/{main_p.ops.add}"))
    if not robots:
        print("registers_bench: no robot has a program for 16 registers:", ", ".join(skipped))
        return 0
    (build / "main.c").write_text(harness(robots))
    where = machine.describe("cc")
    base = [f for f in FLAGS if not f.startswith("-march")]
    pad = build / "pad.o"
    (build / "pad.s").write_text(PAD_ASM)
    subprocess.run(["cc", "-c", str(build / "pad.s"), "-o", str(pad)], check=True)
    rows = {}
    for label, march in BUILDS:
        if march == "-march=x86-64-v3" and not runs_avx2() or \
                march.startswith("-march=x86-64") and platform.machine() not in ("x86_64",
                                                                                "AMD64"):
            continue
        tag = march.split("=")[1]
        objs = []
        for r in robots:
            for v in ("16", "32"):
                o = build / f"{r['ident']}_{tag}_r{v}.o"
                subprocess.run(["cc", "-std=c99", *base, march, "-w", f"-DANADYN_REGISTERS={v}",
                                f"-D{r['ident']}_tau_derivatives={r['ident']}_dtau_r{v}",
                                "-c", r["source"], "-o", str(o)], check=True)
                objs.append(str(o))
            o = build / f"{r['ident']}_{tag}_casadi.o"
            subprocess.run(["cc", "-std=c99", *base, march, "-w", "-c", r["ca_source"], "-o",
                            str(o)], check=True)
            objs.append(str(o))
        # linked twice, the second time behind the padding (as bench/deriv_bench.py does)
        for k, before in enumerate(([], [str(pad)])):
            exe = build / f"registers_{tag}_{k}"
            subprocess.run(["cc", "-std=c99", "-O2",
                            *[f"-I{Path(r['ca_header']).parent}" for r in robots],
                            str(build / "main.c"), *before, *objs, "-lm", "-o", str(exe)],
                           check=True)
            res = subprocess.run([str(exe)], capture_output=True, text=True, check=True)
            for line in res.stdout.splitlines():
                row = json.loads(line)
                assert row["err"] < 1e-9, f"the sides differ: {label} {row}"
                rows.setdefault((label, row["robot"]), []).append(row)
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    print(f"\n{when}; {machine.line(where)}; {' '.join(base)}; median of {BLOCKS} blocks of "
          f"{STATES} states\n")
    print(table(robots, rows))
    if skipped:
        print(f"\none program for every register file (not timed): {', '.join(skipped)}")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(dict(
            date=when, machine=machine.line(where), flags=base,
            rows=[dict(build=k[0], moved=bool(i), **v) for k, vs in rows.items()
                  for i, v in enumerate(vs)],
            ops={r["name"]: dict(for16=r["ops16"], for32=r["ops32"]) for r in robots}),
            indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
