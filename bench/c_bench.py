"""make bench, part 2: generated C against Pinocchio's C++ in one process, same compiler flags.

For every robot: anadyn writes its C (``anadyn_<name>.c``); a generated C++ harness builds the
equivalent Pinocchio model (the mapping of anadyn.verify.pinocchio_model) and times, at the same
random states, ``<name>_tau`` vs ``pinocchio::rnea``, ``<name>_H`` vs ``pinocchio::crba`` and
``<name>_fd`` vs ``pinocchio::aba``: median over blocks of the mean time per call.  It also
checks that both sides give the same numbers.  Pinocchio's headers and library come from the
``pin`` wheel, Eigen's from ``cmeel-eigen``.  Prints a Markdown table; ``--json FILE`` saves it.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import sysconfig
import time
from pathlib import Path

import numpy as np

from anadyn import derive, load
from anadyn.codegen import c_backend
from anadyn.model.library import list_robots
from anadyn.numeric.evaluate import Evaluator

ROBOTS = ["puma560", "rx90", "ur5", "panda", "telegin-fig1", "telegin-fig2", "telegin-fig3"]
#: the flags of every side (anadyn's C, CasADi's C, Pinocchio's C++).  The C files are built as
#: ``-std=c99``, which in GCC also turns off the contraction of a·b + c into one FMA instruction
#: (``-ffp-contract=off``, GCC's default in ISO C modes only; its C++ and GNU C contract):
#: ``-ffp-contract=fast`` gives the C sides GCC's default back (on 2026-12-23, Zen 5: ∂τ of the
#: Panda 559 → 292 ns, CasADi's AD of it 1113 → 840 ns; README, *Rerun on a Zen 5*)
FLAGS = ["-O3", "-march=native", "-DNDEBUG", "-ffp-contract=fast"]
STATES = 64


def pin_defines(pre: Path) -> list[str]:
    """The compile definitions Pinocchio's CMake package gives its users (Boost limits for its
    25-type joint variant), read from the installed pinocchioTargets.cmake."""
    import re

    text = (pre / "lib" / "cmake" / "pinocchio" / "pinocchioTargets.cmake").read_text()
    m = re.search(r'INTERFACE_COMPILE_DEFINITIONS "([^"]*BOOST[^"]*)"', text)
    return [f"-D{d}" for d in m.group(1).split(";")] if m else []


def prefix_dir() -> Path:
    return Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix"


def cpp_model(ident: str, nm) -> str:
    lines = [f"static pinocchio::Model build_{ident}() {{", "  pinocchio::Model m;",
             "  m.gravity.linear(Eigen::Vector3d({:.17g}, {:.17g}, {:.17g}));".format(*nm.gravity),
             "  pinocchio::JointIndex parent = 0;"]
    Ic = nm.inertia_com
    for j in range(nm.N):
        a, o = nm.axis[j], nm.offset[j]
        t = nm.types[j]
        if t == "revolute":
            jm = ("pinocchio::JointModel jm((pinocchio::JointModelRevoluteUnaligned({:.17g}, "
                  "{:.17g}, {:.17g})));").format(*a)
        elif t == "prismatic":
            jm = ("pinocchio::JointModel jm((pinocchio::JointModelPrismaticUnaligned({:.17g}, "
                  "{:.17g}, {:.17g})));").format(*a)
        else:
            jm = ("pinocchio::JointModel jm((pinocchio::JointModelHelicalUnaligned("
                  "Eigen::Vector3d({:.17g}, {:.17g}, {:.17g}), {:.17g})));").format(*a, nm.rho[j])
        com = nm.first_moment[j] / nm.mass[j] if nm.mass[j] > 0 else np.zeros(3)
        I = Ic[j] if nm.mass[j] > 0 else nm.inertia[j]
        lines += ["  {", f"    {jm}",
                  "    pinocchio::JointIndex id = m.addJoint(parent, jm, pinocchio::SE3("
                  "Eigen::Matrix3d::Identity(), Eigen::Vector3d({:.17g}, {:.17g}, {:.17g})), "
                  "\"j{}\");".format(*o, j + 1),
                  "    Eigen::Matrix3d I; I << " + ", ".join(f"{x:.17g}" for x in I.ravel()) + ";",
                  "    m.appendBodyToJoint(id, pinocchio::Inertia({:.17g}, Eigen::Vector3d("
                  "{:.17g}, {:.17g}, {:.17g}), I), pinocchio::SE3::Identity());".format(
                      nm.mass[j], *com),
                  "    parent = id;", "  }"]
    lines += ["  return m;", "}"]
    return "\n".join(lines)


def harness(robots) -> str:
    out = ["#include <pinocchio/multibody.hpp>",
           "#include <pinocchio/algorithm/rnea.hpp>", "#include <pinocchio/algorithm/crba.hpp>",
           "#include <pinocchio/algorithm/aba.hpp>", "#include <algorithm>", "#include <chrono>",
           "#include <cmath>", "#include <cstdio>", "#include <vector>"]
    for r in robots:
        out.append(f'#include "{r["header"]}"')
    out.append("""
static volatile double sink;
template <class F> static double median_ns(F f, int n, int blocks) {
  std::vector<double> t(blocks);
  for (int b = 0; b < blocks; ++b) {
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) f(i);
    auto t1 = std::chrono::steady_clock::now();
    t[b] = std::chrono::duration<double, std::nano>(t1 - t0).count() / n;
  }
  std::nth_element(t.begin(), t.begin() + blocks / 2, t.end());
  return t[blocks / 2];
}
""")
    for r in robots:
        out.append(cpp_model(r["ident"], r["nm"]))
    out.append("int main() {\n  const int S = %d, B = 301;" % STATES)
    for r in robots:
        N, i = r["N"], r["ident"]
        arr = lambda a: ", ".join(f"{x:.17g}" for x in np.asarray(a).ravel())  # noqa: E731
        p = arr(r["p"]) if len(r["p"]) else "0.0"
        pa = ", p" if len(r["p"]) else ""
        out.append(f"""  {{
    static const double q[] = {{{arr(r['q'])}}}, v[] = {{{arr(r['v'])}}}, a[] = {{{arr(r['a'])}}};
    static const double p[] = {{{p}}}; (void)p;
    pinocchio::Model model = build_{i}(); pinocchio::Data data(model);
    double out[{N * N}];
    Eigen::VectorXd Q({N}), V({N}), A({N});
    double err = 0;
    for (int s = 0; s < S; ++s) {{
      for (int k = 0; k < {N}; ++k) {{
        Q[k] = q[s*{N}+k]; V[k] = v[s*{N}+k]; A[k] = a[s*{N}+k];
      }}
      {i}_tau(q + s*{N}, v + s*{N}, a + s*{N}, out{pa});
      pinocchio::rnea(model, data, Q, V, A);
      for (int k = 0; k < {N}; ++k)
        err = std::max(err, std::fabs(out[k] - data.tau[k]) / (1 + std::fabs(data.tau[k])));
      {i}_fd(q + s*{N}, v + s*{N}, a + s*{N}, out{pa});
      pinocchio::aba(model, data, Q, V, A);
      for (int k = 0; k < {N}; ++k)
        err = std::max(err, std::fabs(out[k] - data.ddq[k]) / (1 + std::fabs(data.ddq[k])));
    }}
    std::vector<Eigen::VectorXd> QS(S, Eigen::VectorXd({N})), VS = QS, AS = QS;
    for (int s = 0; s < S; ++s) for (int k = 0; k < {N}; ++k) {{
      QS[s][k] = q[s*{N}+k]; VS[s][k] = v[s*{N}+k]; AS[s][k] = a[s*{N}+k];
    }}
    double t_tau = median_ns([&](int s) {{
      {i}_tau(q + s*{N}, v + s*{N}, a + s*{N}, out{pa}); sink = out[0]; }}, S, B);
    double t_H = median_ns([&](int s) {{ {i}_H(q + s*{N}, out{pa}); sink = out[0]; }}, S, B);
    double t_fd = median_ns([&](int s) {{
      {i}_fd(q + s*{N}, v + s*{N}, a + s*{N}, out{pa}); sink = out[0]; }}, S, B);
    double t_rnea = median_ns([&](int s) {{
      pinocchio::rnea(model, data, QS[s], VS[s], AS[s]); sink = data.tau[0]; }}, S, B);
    double t_crba = median_ns([&](int s) {{
      pinocchio::crba(model, data, QS[s]); sink = data.M(0, 0); }}, S, B);
    double t_aba = median_ns([&](int s) {{
      pinocchio::aba(model, data, QS[s], VS[s], AS[s]); sink = data.ddq[0]; }}, S, B);
    std::printf("{{\\"robot\\": \\"{r['name']}\\", \\"tau\\": %.1f, \\"H\\": %.1f, "
                "\\"fd\\": %.1f, \\"rnea\\": %.1f, \\"crba\\": %.1f, \\"aba\\": %.1f, "
                "\\"err\\": %.3g}}\\n", t_tau, t_H, t_fd, t_rnea, t_crba, t_aba, err);
  }}""")
    out.append("  return 0;\n}")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", nargs="*", default=None)
    ap.add_argument("--build", default="build/bench")
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    known = {n for n, _ in list_robots()}
    names = [n for n in (args.robots or ROBOTS) if n in known]
    missing = [n for n in (args.robots or ROBOTS) if n not in known]
    build = Path(args.build)
    build.mkdir(parents=True, exist_ok=True)
    pre = prefix_dir()
    if not (pre / "include" / "eigen3").exists():
        print("c_bench: Eigen headers missing: pip install cmeel-eigen (make bench does)")
        return 1
    rng = np.random.default_rng(2026)
    robots, gen = [], {}
    for n in names:
        model = load(n).without_drives()   # rnea/crba/aba: the rigid-body dynamics
        t0 = time.perf_counter()
        dyn = derive(model)
        progs = c_backend.programs(dyn)
        h, c = c_backend.write(dyn, build / n, progs)
        gen[n] = time.perf_counter() - t0
        ops = {p.name: p.ops for p in progs}
        ev = Evaluator(dyn)
        N = model.N
        robots.append(dict(name=n, ident=c_backend.c_name(model.name), N=N,
                           header=str(h.resolve()),
                           source=str(c.resolve()), nm=model.numeric(ev.values), p=ev.p,
                           q=rng.uniform(-np.pi, np.pi, (STATES, N)),
                           v=rng.normal(0, 1, (STATES, N)),
                           a=rng.normal(0, 1, (STATES, N)), ops=ops))
    cpp = build / "bench_main.cpp"
    cpp.write_text(harness(robots))
    objs = []
    for r in robots:
        o = build / f"{r['ident']}.o"
        subprocess.run(["cc", "-std=c99", *FLAGS, "-c", r["source"], "-o", str(o)], check=True)
        objs.append(str(o))
    exe = build / "bench_main"
    print("c_bench: compiling the Pinocchio harness (about a minute)...", flush=True)
    subprocess.run(["c++", "-std=c++17", *FLAGS, "-w", *pin_defines(pre), f"-I{pre / 'include'}",
                    f"-I{pre / 'include' / 'eigen3'}", str(cpp), *objs, f"-L{pre / 'lib'}",
                    "-lpinocchio_default", f"-Wl,-rpath,{pre / 'lib'}", "-o", str(exe)], check=True)
    res = subprocess.run([str(exe)], capture_output=True, text=True, check=True,
                         env={**os.environ, "OMP_NUM_THREADS": "1"})
    rows = [json.loads(l) for l in res.stdout.splitlines() if l.startswith("{")]
    print("\n| robot | tau mul/add | tau ns | rnea ns | rnea/tau | H ns | crba ns | crba/H "
          "| fd ns | aba ns | aba/fd | derive+C s |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r, row in zip(robots, rows):
        o = r["ops"]["tau"]
        print(f"| {row['robot']} | {o.mul}/{o.add} | {row['tau']:.0f} | {row['rnea']:.0f} | "
              f"{row['rnea'] / row['tau']:.1f}x | {row['H']:.0f} | {row['crba']:.0f} | "
              f"{row['crba'] / row['H']:.1f}x | {row['fd']:.0f} | {row['aba']:.0f} | "
              f"{row['aba'] / row['fd']:.1f}x | {gen[r['name']]:.2f} |")
        assert row["err"] < 1e-9, f"{row['robot']}: generated C and Pinocchio differ ({row['err']})"
    if missing:
        print(f"\n(not in this build: {', '.join(missing)})")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
