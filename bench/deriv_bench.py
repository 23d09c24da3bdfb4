"""make bench: anadyn's closed-form derivatives and tip kinematics vs Pinocchio and CasADi's AD.

For every robot, in one C++ process, with the same compiler flags (c_bench's FLAGS: -O3
-march=native -DNDEBUG -ffp-contract=fast; with ``--iso`` the two C sides without
-ffp-contract=fast, as GCC builds ISO C, where it contracts nothing: anadyn's C still fuses the
products it writes as ``ANADYN_FMA``, CasADi's none) and at the same random states, it times

* ``<name>_tau_derivatives`` (∂τ/∂q, ∂τ/∂q̇) against ``pinocchio::computeRNEADerivatives`` and
  against CasADi's AD of a robot-specific Newton–Euler compiled to C
  (:mod:`anadyn.verify.casadi_reference`: ``ca.jacobian`` of the SX τ, ``f.generate()``);
* ``<name>_fd_derivatives`` (∂q̈/∂q, ∂q̈/∂q̇, H⁻¹) against ``pinocchio::computeABADerivatives``;
* ``<name>_fk_jacobian`` (tip pose and tip Jacobian LOCAL_WORLD_ALIGNED in one call, their sines
  and cosines shared; ``_fk`` and ``_jacobian`` alone are timed too) against
  ``pinocchio::forwardKinematics`` + ``computeJointJacobians`` + ``updateFramePlacement`` +
  ``getFrameJacobian(LOCAL_WORLD_ALIGNED)`` of the tip frame (and Pinocchio's one-pass
  ``computeFrameJacobian``; ``fk`` and ``jacobian`` apart, and N sin/cos pairs alone);
* ``<name>_tau`` against CasADi's straight-line Newton–Euler τ (and ``pinocchio::rnea``).

The harness is linked twice, the second time with 1040 bytes of padding before the generated
code, and the generated functions' times in both are printed side by side (a function near the
size of the instruction cache takes a time that depends on where it lies).  The timed functions
of every robot take turns inside every block (so that a busy machine slows them alike);
each figure is the median over blocks of the mean time per call.  Before timing, the harness
checks that all sides agree to 1e-9 (relative) at every state.  Operation counts: anadyn's from
its programs (for a target of 16 vector registers, of the programs the C compiles for it:
``Dynamics.narrow``), CasADi's from the instruction list of its SX function (``count_ops``).  Prints
Markdown tables; ``--json FILE`` saves the figures.  Pinocchio's headers and library come from the
``pin`` wheel (bench/c_bench.py's helpers), Eigen's from ``cmeel-eigen`` (or ``--eigen DIR``,
``$EIGEN3_INCLUDE_DIR``).
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from c_bench import FLAGS, cpp_model, pin_defines, prefix_dir  # noqa: E402

import machine  # noqa: E402
from anadyn import derive, load  # noqa: E402
from anadyn.codegen import c_backend  # noqa: E402
from anadyn.numeric.evaluate import Evaluator  # noqa: E402
from anadyn.verify import casadi_reference as cr  # noqa: E402
from anadyn.verify.random_robots import random_model  # noqa: E402

ROBOTS = ["puma560", "ur5", "panda", "random6", "random6-aligned"]
STATES = 64
BLOCKS = 501
# the timed functions, in the harness's order
TIMED = ["dtau", "pin_dtau", "ca_dtau", "dfd", "pin_dfd", "fkj", "pin_fkj", "tau", "ca_tau",
         "pin_rnea", "fk", "jac", "pin_fj", "trig"]


def robot_model(name: str):
    """The benchmark's robots: built-in ones without drives (Pinocchio has no friction),
    ``random6`` = random_model(default_rng(6), 6) (general axes, all joint types) and
    ``random6-aligned``: six revolute joints with axes along ±x/±y/±z, general offsets."""
    if name == "random6":
        return random_model(np.random.default_rng(6), 6, name="random6")
    if name == "random6-aligned":
        return random_model(np.random.default_rng(6), 6, joint_types=("revolute",),
                            aligned_axes_prob=1.0, name="random6_aligned")
    return load(name).without_drives()


def compiled_registers(source, flags) -> int | None:
    """The ANADYN_REGISTERS that ``source`` (a generated C file) sets when compiled with
    ``flags`` (16 or 32: which program of a function with two it compiles); None if it sets
    none (it has no function with two programs)."""
    out = subprocess.run(["cc", "-std=c99", *flags, "-dM", "-E", str(source)],
                         capture_output=True, text=True, check=True).stdout
    for line in out.splitlines():
        if line.startswith("#define ANADYN_REGISTERS "):
            return int(line.split()[2])
    return None


def tip_frame(nm) -> str:
    t = np.zeros(3) if nm.tool_offset is None else np.asarray(nm.tool_offset, float)
    R = np.eye(3) if nm.tool_rotation is None else np.asarray(nm.tool_rotation, float)
    return ("    { Eigen::Matrix3d Rt; Rt << " + ", ".join(f"{x:.17g}" for x in R.ravel()) + ";\n"
            "      model.addFrame(pinocchio::Frame(\"tip\", model.njoints - 1, 0, pinocchio::SE3("
            "Rt, Eigen::Vector3d({:.17g}, {:.17g}, {:.17g})), pinocchio::OP_FRAME)); }}"
            .format(*t))


def harness(robots) -> str:
    """The C++ program: per robot a struct that builds its Pinocchio model and CasADi work
    arrays, checks that all sides agree (``check``), times one block of every timed function
    (``block``) and prints its medians (``report``); ``main`` checks every robot, then runs the
    blocks with every robot's functions in turn inside each (so that a slow spell of the
    machine falls on all of them alike)."""
    out = ["#include <pinocchio/multibody.hpp>", "#include <pinocchio/algorithm/rnea.hpp>",
           "#include <pinocchio/algorithm/rnea-derivatives.hpp>",
           "#include <pinocchio/algorithm/aba-derivatives.hpp>",
           "#include <pinocchio/algorithm/kinematics.hpp>",
           "#include <pinocchio/algorithm/jacobian.hpp>",
           "#include <pinocchio/algorithm/frames.hpp>",
           "#include <algorithm>", "#include <chrono>", "#include <cmath>", "#include <cstdio>",
           "#include <vector>"]
    for r in robots:
        out += [f'#include "{r["header"]}"', f'#include "{r["ca_header"]}"']
    out.append("""
static volatile double sink;
static const int S = %d, B = %d;
static double median(std::vector<double> t) {
  std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
  return t[t.size() / 2];
}
static double rel(double x, double y) { return std::fabs(x - y) / (1 + std::fabs(y)); }
#define NOW() std::chrono::steady_clock::now()
#define TIME(K, BODY) { auto t0 = NOW(); for (int s = 0; s < S; ++s) { BODY; } auto t1 = NOW(); \\
  tt[K][b] = std::chrono::duration<double, std::nano>(t1 - t0).count() / S; }
""" % (STATES, BLOCKS))
    for r in robots:
        out.append(cpp_model(r["ident"], r["nm"]))
    arr = lambda a: ", ".join(f"{x:.17g}" for x in np.asarray(a).ravel())  # noqa: E731
    for r in robots:
        N, i = r["N"], r["ident"]
        p = arr(r["p"]) if len(r["p"]) else "0.0"
        pa = ", p" if len(r["p"]) else ""
        out.append(f"""
static const double {i}_q[] = {{{arr(r['q'])}}}, {i}_v[] = {{{arr(r['v'])}}},
    {i}_a[] = {{{arr(r['a'])}}}, {i}_p[] = {{{p}}};
static pinocchio::Model {i}_model() {{
  pinocchio::Model model = build_{i}();
{tip_frame(r['nm'])}
  return model;
}}
struct Robot_{i} {{
  const double *q = {i}_q, *v = {i}_v, *a = {i}_a, *p = {i}_p;
  static const int N = {N};
  pinocchio::Model model = {i}_model();
  pinocchio::Data data{{model}};
  const pinocchio::FrameIndex tip = model.getFrameId("tip");
  double d1[{N * N}], d2[{N * N}], d3[{N * N}], c1[{N * N}], c2[{N * N}], T[16], J[{6 * N}];
  double tau[{N}], ctau[{N}];
  Eigen::MatrixXd Jp = Eigen::MatrixXd::Zero(6, N), Jp2 = Eigen::MatrixXd::Zero(6, N);
  std::vector<const double*> arg;
  std::vector<double*> res;
  std::vector<casadi_int> iw;
  std::vector<double> w;
  std::vector<Eigen::VectorXd> QS, VS, AS;
  std::vector<std::vector<double>> tt;
  double e_dtau = 0, e_ca = 0, e_dfd = 0, e_fkj = 0, e_tau = 0;
  Robot_{i}() : QS(S, Eigen::VectorXd(N)), VS(QS), AS(QS),
                tt({len(TIMED)}, std::vector<double>(B)) {{
    (void)p;
    casadi_int na, nr, niw, nw, na2, nr2, niw2, nw2;
    {i}_ca_dtau_work(&na, &nr, &niw, &nw);
    {i}_ca_tau_work(&na2, &nr2, &niw2, &nw2);
    arg.resize(std::max<casadi_int>(std::max(na, na2), 3));
    res.resize(std::max<casadi_int>(std::max(nr, nr2), 2));
    iw.resize(std::max<casadi_int>(std::max(niw, niw2), 1));
    w.resize(std::max<casadi_int>(std::max(nw, nw2), 1));
    for (int s = 0; s < S; ++s) for (int k = 0; k < N; ++k) {{
      QS[s][k] = q[s*N+k]; VS[s][k] = v[s*N+k]; AS[s][k] = a[s*N+k];
    }}
  }}
  void ca_dtau(int s) {{
    arg[0] = q + s*N; arg[1] = v + s*N; arg[2] = a + s*N; res[0] = c1; res[1] = c2;
    {i}_ca_dtau(arg.data(), res.data(), iw.data(), w.data(), 0); }}
  void ca_tau(int s) {{
    arg[0] = q + s*N; arg[1] = v + s*N; arg[2] = a + s*N; res[0] = ctau;
    {i}_ca_tau(arg.data(), res.data(), iw.data(), w.data(), 0); }}
  void pin_fkj(int s) {{
    pinocchio::forwardKinematics(model, data, QS[s]);
    pinocchio::computeJointJacobians(model, data);
    pinocchio::updateFramePlacement(model, data, tip);
    pinocchio::getFrameJacobian(model, data, tip, pinocchio::LOCAL_WORLD_ALIGNED, Jp); }}
  void pin_fj(int s) {{
    pinocchio::computeFrameJacobian(model, data, QS[s], tip, pinocchio::LOCAL_WORLD_ALIGNED,
                                    Jp2); }}
  void check() {{
    for (int s = 0; s < S; ++s) {{
      {i}_tau_derivatives(q + s*N, v + s*N, a + s*N, d1, d2{pa});
      pinocchio::computeRNEADerivatives(model, data, QS[s], VS[s], AS[s]);
      ca_dtau(s);
      for (int r = 0; r < N; ++r) for (int k = 0; k < N; ++k) {{
        e_dtau = std::max({{e_dtau, rel(d1[r*N+k], data.dtau_dq(r, k)),
                            rel(d2[r*N+k], data.dtau_dv(r, k))}});
        e_ca = std::max({{e_ca, rel(c1[k*N+r], data.dtau_dq(r, k)),
                          rel(c2[k*N+r], data.dtau_dv(r, k))}});
      }}
      {i}_fd_derivatives(q + s*N, v + s*N, a + s*N, d1, d2, d3{pa});
      pinocchio::computeABADerivatives(model, data, QS[s], VS[s], AS[s]);
      for (int r = 0; r < N; ++r) for (int k = 0; k < N; ++k)
        e_dfd = std::max({{e_dfd, rel(d1[r*N+k], data.ddq_dq(r, k)),
                           rel(d2[r*N+k], data.ddq_dv(r, k)),
                           rel(d3[r*N+k], data.Minv(std::min(r, k), std::max(r, k)))}});
      {i}_fk_jacobian(q + s*N, T, J{pa});
      pin_fkj(s);
      const pinocchio::SE3 & M = data.oMf[tip];
      for (int r = 0; r < 3; ++r) {{
        for (int k = 0; k < 3; ++k) e_fkj = std::max(e_fkj, rel(T[4*r+k], M.rotation()(r, k)));
        e_fkj = std::max(e_fkj, rel(T[4*r+3], M.translation()[r]));
      }}
      pin_fj(s);
      for (int r = 0; r < 6; ++r) for (int k = 0; k < N; ++k)
        e_fkj = std::max({{e_fkj, rel(J[r*N+k], Jp(r, k)), rel(J[r*N+k], Jp2(r, k))}});
      {i}_tau(q + s*N, v + s*N, a + s*N, tau{pa});
      ca_tau(s);
      pinocchio::rnea(model, data, QS[s], VS[s], AS[s]);
      for (int k = 0; k < N; ++k)
        e_tau = std::max({{e_tau, rel(tau[k], data.tau[k]), rel(ctau[k], data.tau[k])}});
    }}
  }}
  void block(int b) {{
    TIME(0, {i}_tau_derivatives(q + s*N, v + s*N, a + s*N, d1, d2{pa}); sink = d1[0])
    TIME(1, pinocchio::computeRNEADerivatives(model, data, QS[s], VS[s], AS[s]);
            sink = data.dtau_dq(0, 0))
    TIME(2, ca_dtau(s); sink = c1[0])
    TIME(3, {i}_fd_derivatives(q + s*N, v + s*N, a + s*N, d1, d2, d3{pa}); sink = d1[0])
    TIME(4, pinocchio::computeABADerivatives(model, data, QS[s], VS[s], AS[s]);
            sink = data.ddq_dq(0, 0))
    TIME(5, {i}_fk_jacobian(q + s*N, T, J{pa}); sink = T[3] + J[0])
    TIME(6, pin_fkj(s); sink = Jp(0, 0))
    TIME(7, {i}_tau(q + s*N, v + s*N, a + s*N, tau{pa}); sink = tau[0])
    TIME(8, ca_tau(s); sink = ctau[0])
    TIME(9, pinocchio::rnea(model, data, QS[s], VS[s], AS[s]); sink = data.tau[0])
    TIME(10, {i}_fk(q + s*N, T{pa}); sink = T[3])
    TIME(11, {i}_jacobian(q + s*N, J{pa}); sink = J[0])
    TIME(12, pin_fj(s); sink = Jp2(0, 0))
    TIME(13, double acc = 0;
             for (int k = 0; k < N; ++k) acc += std::sin(q[s*N+k]) * std::cos(q[s*N+k]);
             sink = acc)
  }}
  void report() {{
    std::printf("{{\\"robot\\": \\"{r['name']}\\"");
    const char* names[] = {{{', '.join(f'"{t}"' for t in TIMED)}}};
    for (int k = 0; k < {len(TIMED)}; ++k) std::printf(", \\"%s\\": %.1f", names[k], median(tt[k]));
    std::printf(", \\"err_dtau\\": %.3g, \\"err_ca_dtau\\": %.3g, \\"err_dfd\\": %.3g, "
                "\\"err_fkj\\": %.3g, \\"err_tau\\": %.3g}}\\n", e_dtau, e_ca, e_dfd, e_fkj, e_tau);
    std::fflush(stdout);
  }}
}};""")
    out.append("int main() {")
    out += [f"  static Robot_{r['ident']} r_{r['ident']};\n  r_{r['ident']}.check();"
            for r in robots]
    out.append("  for (int b = 0; b < B; ++b) {")
    out += [f"    r_{r['ident']}.block(b);" for r in robots]
    out.append("  }")
    out += [f"  r_{r['ident']}.report();" for r in robots]
    out.append("  return 0;\n}")
    return "\n".join(out)


def casadi_c(nm, ident: str, build: Path):
    """CasADi's C for the robot: ``<ident>_ca_tau`` (Newton–Euler τ) and ``<ident>_ca_dtau``
    (its AD ∂τ/∂q, ∂τ/∂q̇), one file and header; returns (header, source, op counts)."""
    import casadi as ca

    f_tau = cr.tau_function(nm, name=f"{ident}_ca_tau")
    f_dtau = cr.dtau_function(nm, name=f"{ident}_ca_dtau")
    cg = ca.CodeGenerator(f"{ident}_casadi.c", {"with_header": True})
    cg.add(f_tau)
    cg.add(f_dtau)
    build.mkdir(parents=True, exist_ok=True)
    cg.generate(str(build) + os.sep)
    return (build / f"{ident}_casadi.h", build / f"{ident}_casadi.c",
            {"ca_tau": cr.count_ops(f_tau), "ca_dtau": cr.count_ops(f_dtau)})


def _ma(o) -> str:
    return f"{o['mul']}/{o['add']}"


#: the padding linked before the generated code in the second build of the harness: 1040 bytes
#: (16 more than a multiple of 64), so every function of anadyn and CasADi starts at another
#: place in its cache line and maps to other sets of the instruction cache
PAD_ASM = (".section .note.GNU-stack,\"\",@progbits\n.text\n.globl anadyn_bench_pad\n"
           "anadyn_bench_pad:\n.skip 1039, 0x90\nret\n")


def placement_table(robots, rows, moved) -> str:
    """The generated functions' times in the two builds of the harness, which differ only by
    where the linker puts the code: a function near the size of the instruction cache takes a
    time that depends on that (README, *Rerun on a Zen 5*)."""
    by, mv = ({row["robot"]: row for row in rs} for rs in (rows, moved))
    keys = (("dtau", "∂τ"), ("ca_dtau", "CasADi ∂τ"), ("dfd", "∂q̈"), ("fkj", "FK + J"),
            ("tau", "τ"))
    out = ["Placement: ns in the harness as built, then with 1040 bytes of padding linked before "
           "the generated code (the same objects)", "",
           "| robot | " + " | ".join(label for _, label in keys) + " |",
           "|---|" + "---:|" * len(keys)]
    for r in robots:
        a, b = by[r["name"]], mv[r["name"]]
        out.append(f"| {r['name']} | " + " | ".join(f"{a[k]:.0f} / {b[k]:.0f}" for k, _ in keys)
                   + " |")
    return "\n".join(out)


def tables(robots, rows) -> str:
    by = {row["robot"]: row for row in rows}
    out = ["∂τ/∂q, ∂τ/∂q̇: `tau_derivatives` vs `pinocchio::computeRNEADerivatives` and CasADi's "
           "AD of its Newton–Euler (targets: Pinocchio/anadyn ≥ 5, anadyn/CasADi ≤ 0.5)", "",
           "| robot | anadyn mul/add | anadyn ns | Pinocchio ns | Pinocchio/anadyn "
           "| CasADi AD mul/add | CasADi ns | anadyn/CasADi |",
           "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in robots:
        b = by[r["name"]]
        out.append(f"| {r['name']} | {_ma(r['ops']['tau_derivatives'])} | {b['dtau']:.0f} | "
                   f"{b['pin_dtau']:.0f} | {b['pin_dtau'] / b['dtau']:.1f}x | "
                   f"{_ma(r['ops']['ca_dtau'])} | {b['ca_dtau']:.0f} | "
                   f"{b['dtau'] / b['ca_dtau']:.2f} |")
    out += ["", "∂q̈/∂q, ∂q̈/∂q̇, H⁻¹: `fd_derivatives` vs `pinocchio::computeABADerivatives`", "",
            "| robot | anadyn mul/add/div | anadyn ns | Pinocchio ns | Pinocchio/anadyn |",
            "|---|---:|---:|---:|---:|"]
    for r in robots:
        b, o = by[r["name"]], r["ops"]["fd_derivatives"]
        out.append(f"| {r['name']} | {o['mul']}/{o['add']}/{o['div']} | {b['dfd']:.0f} | "
                   f"{b['pin_dfd']:.0f} | {b['pin_dfd'] / b['dfd']:.1f}x |")
    out += ["", "Tip pose + Jacobian: `fk` + `jacobian` vs `pinocchio::forwardKinematics` + "
            "`computeJointJacobians` + `updateFramePlacement` + `getFrameJacobian` "
            "(LOCAL_WORLD_ALIGNED) (target ≥ 5); the split, and Pinocchio's one-pass "
            "`computeFrameJacobian` (which also places the tip frame)", "",
            "| robot | anadyn mul/add | anadyn ns | Pinocchio ns | Pinocchio/anadyn "
            "| fk ns | jacobian ns | N sin+cos ns | computeFrameJacobian ns | its ratio |",
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in robots:
        b, o1, o2 = by[r["name"]], r["ops"]["fk"], r["ops"]["jacobian"]
        out.append(f"| {r['name']} | {o1['mul'] + o2['mul']}/{o1['add'] + o2['add']} | "
                   f"{b['fkj']:.0f} | {b['pin_fkj']:.0f} | {b['pin_fkj'] / b['fkj']:.1f}x | "
                   f"{b['fk']:.0f} | {b['jac']:.0f} | {b['trig']:.0f} | {b['pin_fj']:.0f} | "
                   f"{b['pin_fj'] / b['fkj']:.1f}x |")
    out += ["", "τ: `tau` vs CasADi's straight-line Newton–Euler (and `pinocchio::rnea`)", "",
            "| robot | anadyn mul/add | anadyn ns | CasADi NE mul/add | CasADi ns "
            "| anadyn/CasADi | rnea ns |", "|---|---:|---:|---:|---:|---:|---:|"]
    for r in robots:
        b = by[r["name"]]
        out.append(f"| {r['name']} | {_ma(r['ops']['tau'])} | {b['tau']:.0f} | "
                   f"{_ma(r['ops']['ca_tau'])} | {b['ca_tau']:.0f} | "
                   f"{b['tau'] / b['ca_tau']:.2f} | {b['pin_rnea']:.0f} |")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", nargs="*", default=None)
    ap.add_argument("--build", default="build/deriv_bench")
    ap.add_argument("--json", default=None)
    ap.add_argument("--iso", action="store_true",
                    help="build the C of anadyn and CasADi without -ffp-contract=fast, as GCC "
                         "builds ISO C (-std=c99: no a*b + c contracted into an FMA but those "
                         "the source writes as fma()); Pinocchio's C++ as always")
    ap.add_argument("--eigen", default=None,
                    help="Eigen's include directory (default: the cmeel-eigen wheel's)")
    args = ap.parse_args(argv)
    names = args.robots or ROBOTS
    build = Path(args.build)
    build.mkdir(parents=True, exist_ok=True)
    pre = prefix_dir()
    eigen = Path(args.eigen or os.environ.get("EIGEN3_INCLUDE_DIR") or pre / "include" / "eigen3")
    if not (eigen / "Eigen").exists():
        print("deriv_bench: Eigen headers missing: pip install cmeel-eigen (make bench does)")
        return 1
    c_flags = [f for f in FLAGS if not (args.iso and f == "-ffp-contract=fast")]
    rng = np.random.default_rng(2026)
    robots = []
    for n in names:
        model = robot_model(n)
        t0 = time.perf_counter()
        dyn = derive(model)
        progs = c_backend.programs(dyn)
        h, c = c_backend.write(dyn, build / n, progs)
        if compiled_registers(c, c_flags) == 16:      # the programs for 16 registers are timed
            progs = [dyn.narrow_program(p.name) or p for p in progs]
        ops = {p.name: dict(mul=p.ops.mul, add=p.ops.add, div=p.ops.div, trig=p.ops.trig)
               for p in progs}
        ev = Evaluator(dyn)
        nm = model.numeric(ev.values)
        ident = c_backend.c_name(model.name)
        ch, cc, ca_ops = casadi_c(nm, ident, build / n)
        ops.update(ca_ops)
        N = model.N
        robots.append(dict(name=n, ident=ident, N=N, header=str(h.resolve()),
                           source=str(c.resolve()), ca_header=str(ch.resolve()),
                           ca_source=str(cc.resolve()), nm=nm, p=ev.p,
                           q=rng.uniform(-np.pi, np.pi, (STATES, N)),
                           v=rng.normal(0, 1, (STATES, N)), a=rng.normal(0, 1, (STATES, N)),
                           ops=ops, generate_s=time.perf_counter() - t0))
    cpp = build / "deriv_main.cpp"
    cpp.write_text(harness(robots))
    objs = []
    for r in robots:
        for src, tag in ((r["source"], ""), (r["ca_source"], "_casadi")):
            o = build / f"{r['ident']}{tag}.o"
            subprocess.run(["cc", "-std=c99", *c_flags, "-w", "-c", src, "-o", str(o)],
                           check=True)
            objs.append(str(o))
    print("deriv_bench: compiling the Pinocchio harness (a few minutes)...", flush=True)
    main_o = build / "deriv_main.o"
    subprocess.run(["c++", "-std=c++17", *FLAGS, "-w", *pin_defines(pre), f"-I{pre / 'include'}",
                    f"-I{eigen}", "-c", str(cpp), "-o", str(main_o)], check=True)
    pad = build / "pad.s"
    pad.write_text(PAD_ASM)
    subprocess.run(["cc", "-c", str(pad), "-o", str(build / "pad.o")], check=True)
    runs = []
    for exe, before in ((build / "deriv_main", []), (build / "deriv_main_moved",
                                                     [str(build / "pad.o")])):
        subprocess.run(["c++", str(main_o), *before, *objs, f"-L{pre / 'lib'}",
                        "-lpinocchio_default", f"-Wl,-rpath,{pre / 'lib'}", "-o", str(exe)],
                       check=True)
        res = subprocess.run([str(exe)], capture_output=True, text=True, check=True,
                             env={**os.environ, "OMP_NUM_THREADS": "1"})
        runs.append([json.loads(line) for line in res.stdout.splitlines()
                     if line.startswith("{")])
    rows, moved = runs
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    where = machine.line(machine.describe("c++"))
    print(f"\n{when}; {where}; C {' '.join(c_flags)}, C++ {' '.join(FLAGS)}; median of "
          f"{BLOCKS} blocks of {STATES} states\n")
    print(tables(robots, rows))
    print("\n" + placement_table(robots, rows, moved))
    errs = {k: max(row[k] for row in rows) for k in rows[0] if k.startswith("err")}
    print("\nlargest relative disagreement over all states and robots: "
          + ", ".join(f"{k[4:]} {v:.1g}" for k, v in errs.items()))
    bad = [(row["robot"], k, row[k]) for row in rows for k in row
           if k.startswith("err") and not row[k] < 1e-9]
    assert not bad, f"the sides differ: {bad}"
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(
            dict(date=when, machine=where, flags=FLAGS, c_flags=c_flags, rows=rows,
                 rows_moved=moved, ops={r["name"]: r["ops"] for r in robots}), indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
