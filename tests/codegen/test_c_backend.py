"""The generated C: compiles warning-free, runs clean under sanitizers, agrees with Pinocchio,
is byte-identical across runs, and is guarded by golden files for the paper's examples.

Golden files are rewritten with ``ANADYN_UPDATE_GOLDEN=1 make test``.
"""
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import check_golden, derived

from anadyn import derive, load
from anadyn.codegen import c_backend
from anadyn.numeric.evaluate import Evaluator
from anadyn.numeric.reference import friction_forces
from anadyn.verify.checks import random_states, rel_error
from anadyn.verify.random_robots import random_model, with_random_drives

GOLDEN = Path(__file__).parent / "golden"
PAPER = ["telegin-fig1", "telegin-fig2", "telegin-fig3"]
CC = shutil.which("cc") or shutil.which("gcc")
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")


ARMS = ["puma560", "rx90", "ur5", "panda"]


def _robots():
    out = [(n, load(n)) for n in PAPER + ARMS]
    for seed in range(3):
        rng = np.random.default_rng(300 + seed)
        out.append((f"random{seed}", random_model(rng, 3 + 2 * seed, exact=False,
                                                  name=f"random-{seed}")))
    # exact oblique axes: the code candidate in Denavit–Hartenberg frames (regroup.reframe)
    rng = np.random.default_rng(12)
    out.append(("oblique", with_random_drives(random_model(rng, 6, name="oblique"), rng)))
    return out


@pytest.mark.parametrize("name,model", _robots(), ids=lambda x: x if isinstance(x, str) else "")
def test_compiled_c_agrees_with_pinocchio(name, model, tmp_path):
    pytest.importorskip("pinocchio")
    import pinocchio as pin

    from anadyn.verify.pinocchio_model import (build_pinocchio, pin_crba, pin_gravity, pin_nle,
                                               pin_rnea)

    dyn = derived(name) if name in PAPER + ARMS else derive(model)
    lib = c_backend.compile_shared(dyn, tmp_path)
    ev = Evaluator(dyn)
    p = ev.p
    nm = model.numeric()
    pm, pd = build_pinocchio(nm)
    q, dq, ddq = random_states(model.N, 100, seed=3)
    got = {k: [] for k in ("tau", "H", "h", "G", "fd")}
    want = {k: [] for k in got}
    for x, v, a in zip(q, dq, ddq):
        got["tau"].append(lib("tau", x, v, a, p=p))
        got["H"].append(lib("H", x, p=p))
        got["h"].append(lib("h", x, v, p=p))
        got["G"].append(lib("G", x, p=p))
        got["fd"].append(lib("fd", x, v, a, p=p))          # a used as the drive Q
        Ff = friction_forces(nm, v)            # no Pinocchio counterpart: the reference's F
        want["tau"].append(pin_rnea(pm, pd, x, v, a) + Ff)
        want["H"].append(pin_crba(pm, pd, x))
        G = pin_gravity(pm, pd, x)
        want["G"].append(G)
        want["h"].append(pin_nle(pm, pd, x, v) - G)
        want["fd"].append(pin.aba(pm, pd, x, v, a - Ff).copy())
    scale_h = np.abs(want["H"]).max() * np.abs(dq).max() ** 2
    for k in got:
        floor = scale_h if k == "h" else np.abs(want["tau"]).max() if k == "G" else 0
        assert rel_error(got[k], want[k], floor) < 1e-9, k


def test_sanitizers_clean(tmp_path):
    """Every function of fig1 run under AddressSanitizer and UBSan."""
    dyn = derived("telegin-fig1")
    h, c = c_backend.write(dyn, tmp_path)
    N = dyn.N
    ev = Evaluator(dyn)
    p = ", ".join(repr(float(x)) for x in ev.p)
    main = tmp_path / "main.c"
    main.write_text(f"""#include <stdio.h>
#include "{h.name}"
int main(void) {{
    double q[{N}], dq[{N}], ddq[{N}], out[{N}], H[{N * N}];
    const double p[] = {{{p}}};
    int i, k;
    for (k = 0; k < 50; ++k) {{
        for (i = 0; i < {N}; ++i) {{
            q[i] = 0.1 * (i + k); dq[i] = 0.3 - 0.05 * i * k; ddq[i] = 1.0 + i;
        }}
        telegin_fig1_tau(q, dq, ddq, out, p);
        telegin_fig1_H(q, H, p);
        telegin_fig1_h(q, dq, out, p);
        telegin_fig1_G(q, out, p);
        telegin_fig1_fd(q, dq, ddq, out, p);
    }}
    printf("%.6f\\n", out[0] + H[0]);
    return 0;
}}
""")
    exe = tmp_path / "san"
    flags = ["-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-g",
             "-fsanitize=address,undefined", "-fno-sanitize-recover=all"]
    res = subprocess.run([CC, *flags, str(main), str(c), "-o", str(exe), "-lm"],
                         capture_output=True, text=True)
    assert res.returncode == 0 and not res.stderr.strip(), res.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True)
    assert run.returncode == 0 and not run.stderr.strip(), run.stderr


def test_byte_identical_across_runs():
    a = c_backend.render(derive(load("telegin-fig2")))
    b = c_backend.render(derive(load("telegin-fig2")))
    assert a == b


@pytest.mark.parametrize("name", PAPER)
def test_golden(name):
    stem, h, c = c_backend.render(derived(name))
    for suffix, text in ((".h", h), (".c", c)):
        check_golden(GOLDEN / f"{stem}{suffix}", text)


def test_header_states_the_contract():
    dyn = derived("telegin-fig1")
    _, h, _ = c_backend.render(dyn)
    assert "N = 6 joints" in h and f"p[0] = {dyn.params[0]}" in h
    assert "void telegin_fig1_fd(const double q[], const double dq[], const double Q[], " \
           "double ddq[], const double p[]);" in h
    for name in ("tau", "H", "h", "G", "fd", "fk", "jacobian", "Jdot_dq"):
        assert f"telegin_fig1_{name}(" in h
    assert "void telegin_fig1_tau_derivatives(const double q[], const double dq[], const double " \
           "ddq[], double dtau_dq[], double dtau_ddq[], const double p[]);" in h
    assert "void telegin_fig1_fd_derivatives(const double q[], const double dq[], const double " \
           "Q[], double dddq_dq[], double dddq_ddq[], double Hinv[], const double p[]);" in h
    ops = dict(c_backend.programs(dyn)[0].ops.as_dict())
    width = len("tau_derivatives")       # the longest name sets the column
    assert f"tau{' ' * (width - 3)} {ops['mul']:5d}  {ops['add']:5d}" in h


def test_header_defaults_are_the_models(tmp_path):
    """The header lists each parameter's default and a P_DEFAULT initialiser that a program
    can use as it is: τ with it equals τ with the model's defaults."""
    dyn = derived("telegin-fig3")
    stem, h, c = c_backend.render(dyn)
    (tmp_path / f"{stem}.h").write_text(h)
    (tmp_path / f"{stem}.c").write_text(c)
    assert "p[15] = mo4   (default 4.0)" in h
    main = tmp_path / "main.c"
    main.write_text(f"""#include <stdio.h>
#include "{stem}.h"
int main(void) {{
    const double p[] = TELEGIN_FIG3_P_DEFAULT;
    double q[4] = {{0.1, 0.2, 0.3, 0.4}}, dq[4] = {{1, 2, 3, 4}}, ddq[4] = {{0.5, -1, 2, 1}};
    double tau[4];
    int i;
    telegin_fig3_tau(q, dq, ddq, tau, p);
    for (i = 0; i < 4; ++i) printf("%.17g\\n", tau[i]);
    return sizeof p / sizeof p[0] == TELEGIN_FIG3_NPARAMS ? 0 : 3;
}}
""")
    exe = tmp_path / "main"
    res = subprocess.run([CC, "-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", str(main),
                          str(tmp_path / f"{stem}.c"), "-o", str(exe), "-lm"],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True)
    assert run.returncode == 0
    got = np.array([float(x) for x in run.stdout.split()])
    want = Evaluator(dyn).tau([0.1, 0.2, 0.3, 0.4], [1, 2, 3, 4], [0.5, -1, 2, 1])
    assert rel_error(got, want) < 1e-14


def test_c_extras_energy_power_and_joint_forces(tmp_path):
    """--c-extras: Ek, Ep, the two drive powers and the joint forces, against the reference."""
    from anadyn.numeric import reference as ref

    model = load("alyushin-rrh")
    dyn = derive(model)
    lib = c_backend.compile_shared(dyn, tmp_path, extras=True)
    ev = Evaluator(dyn)
    nm = model.numeric(ev.values)
    q, dq, ddq = random_states(model.N, 20, seed=9)
    for x, v, a in zip(q, dq, ddq):
        tau = ref.rnea(nm, x, v, a)
        F, M = ref.joint_wrenches(nm, x, v, a)
        assert lib("Ek", x, v, p=ev.p)[0] == pytest.approx(ref.kinetic_energy(nm, x, v), rel=1e-10)
        assert lib("Ep", x, p=ev.p)[0] == pytest.approx(ref.potential_energy(nm, x), rel=1e-10,
                                                        abs=1e-10)
        P = float(tau @ v)
        assert lib("power", x, v, a, p=ev.p)[0] == pytest.approx(P, rel=1e-9, abs=1e-9)
        assert lib("power_nogyro", x, v, a, p=ev.p)[0] == pytest.approx(P, rel=1e-9, abs=1e-9)
        assert rel_error(lib("joint_F", x, v, a, p=ev.p), F) < 1e-9
        assert rel_error(lib("joint_M", x, v, a, p=ev.p), M) < 1e-9


def test_powers_that_are_not_integers_compile(tmp_path):
    """A description may hold l1**1.5 or 1/sqrt(…): the C must compile and agree with NumPy."""
    from anadyn.model.library import load_yaml

    model = load_yaml("""
name: odd-powers
gravity: {axis: -y, value: 9.81}
defaults: {m1: 2.0, l1: 0.7}
bodies:
  - joint: {type: revolute, axis: z}
    mass: m1
    com: {direction: x, distance: l1**1.5}
    inertia: {xx: m1*l1**1.5, yy: m1*l1**2.5, zz: m1*l1**2.5 + m1*l1**1.5, at: pole}
  - joint: {type: revolute, axis: y}
    offset: [l1**0.5, 0, 0]
    mass: m1/2
    com: {direction: x, distance: l1}
    inertia: {xx: 0.01, yy: m1*l1**1.5/3, zz: m1*l1**1.5/3, at: com}
""")
    dyn = derive(model)
    lib = c_backend.compile_shared(dyn, tmp_path)
    ev = Evaluator(dyn)
    q, dq, ddq = random_states(model.N, 10, seed=3)
    for x, v, a in zip(q, dq, ddq):
        assert rel_error(lib("tau", x, v, a, p=ev.p), ev.tau(x, v, a)) < 1e-13
        assert rel_error(lib("H", x, p=ev.p), ev.H(x)) < 1e-13


def test_sums_ordered_by_ready_cycle_keep_their_value():
    """The C printer adds the terms of a sum in the order their operands are ready (a tree for a
    long sum), each product term fused into ANADYN_FMA; at random operand times the printed text
    still evaluates to the expression, negated sums -(a + b), nested sums and powers included."""
    import math
    import random

    import symengine as se

    xs = se.symbols("a b c d e f")
    rnd = random.Random(7)
    vals = {str(s): rnd.uniform(-2, 2) for s in xs}

    def expr(depth):
        if depth == 0 or rnd.random() < 0.25:
            return rnd.choice(list(xs) + [se.Integer(rnd.randint(-3, 3)), se.Rational(-5, 7)])
        kind = rnd.choice(["add", "add", "neg", "mul", "div", "pow"])
        if kind == "pow":                     # x^k, k ≤ 4, is fused as x^(k−1)·x + c
            return se.Pow(expr(depth - 1), rnd.randint(2, 4))
        if kind == "add":
            return se.Add(*[expr(depth - 1) for _ in range(rnd.randint(2, 6))])
        if kind == "neg":                     # kept unevaluated, as folded programs have it
            return se.Mul(se.Integer(-1), se.Add(*[expr(depth - 1) for _ in range(3)]))
        if kind == "mul":
            return se.Mul(*[expr(depth - 1) for _ in range(rnd.randint(2, 3))])
        return expr(depth - 1) / (se.Integer(5) + rnd.choice(xs) ** 2)

    # with the products of sums fused into ANADYN_FMA(a, b, c) = a·b + c, and without
    fused = c_backend.CPrinter()
    plain = c_backend.CPrinter()
    plain.fma = None
    env = {"math": math, fused.fma: lambda a, b, c: a * b + c}
    calls = 0
    for _ in range(1500):
        e = expr(4)
        want = float(e.subs({s: vals[str(s)] for s in xs}))
        ready = {s: rnd.randint(0, 40) for s in xs}
        for pr in (fused, plain):
            pr.ready = ready
            text = pr(e)
            got = eval(text, env, vals)
            assert abs(got - want) <= 1e-12 * (1 + abs(want)), (e, text)
        assert fused.fma not in pr(e)
        calls += fused(e).count(fused.fma)
    assert calls > 1000             # sums of products are fused: a wrong sign would show above


def test_sincos_of_large_and_special_angles():
    """anadyn_sincos (all joint angles at once) against libm through the compiled τ: angles of
    every size up to its fallback to libm beyond |q| = 823550, and that fallback."""
    import anadyn
    from anadyn.numeric.reference import rnea

    dyn = derived("puma560")                  # revolute joints only
    arm = anadyn.compile(dyn)                 # the run's cache folder (conftest.py)
    nm = dyn.model.numeric()
    rng = np.random.default_rng(5)
    for scale in (1.0, 30.0, 1e3, 1e5, 8e5, 1e7):
        q = rng.uniform(-scale, scale, 6)
        dq, ddq = rng.normal(size=6), rng.normal(size=6)
        want = rnea(nm, q, dq, ddq) + friction_forces(nm, dq)
        got = arm.tau(q, dq, ddq)
        assert np.max(np.abs(got - want) / (1 + np.abs(want))) < 1e-9, scale


def test_both_programs_of_dtau_agree_with_the_evaluator(tmp_path):
    # the PUMA 560's C has two programs of tau_derivatives (Dynamics.narrow); each, compiled
    # with ANADYN_REGISTERS chosen, gives the closed form's ∂τ at random states
    import ctypes

    dyn = derived("puma560")
    main, narrow = dyn.program("tau_derivatives"), dyn.narrow_program("tau_derivatives")
    assert narrow is not None and narrow.ops != main.ops
    _, c = c_backend.write(dyn, tmp_path)
    text = c.read_text()
    assert text.count("void puma560_tau_derivatives(") == 2
    assert f"/* {narrow.ops.mul} mul, {narrow.ops.add} add: fewer values live */" in text
    ev = Evaluator(dyn)
    q, dq, ddq = random_states(dyn.N, 30, seed=11)
    A, B = ev.tau_derivatives(q, dq, ddq)
    ptr = ctypes.POINTER(ctypes.c_double)
    got = {}
    for registers in (16, 32):
        lib = tmp_path / f"dtau{registers}.so"
        subprocess.run([CC, "-std=c99", "-O2", "-shared", "-fPIC",
                        f"-DANADYN_REGISTERS={registers}", str(c), "-o", str(lib), "-lm"],
                       check=True)
        f = ctypes.CDLL(str(lib)).puma560_tau_derivatives
        out = []
        for x, v, a in zip(q, dq, ddq):
            d1, d2 = np.zeros((dyn.N, dyn.N)), np.zeros((dyn.N, dyn.N))
            f(*(np.ascontiguousarray(y).ctypes.data_as(ptr) for y in (x, v, a, d1, d2)))
            out.append((d1, d2))
        got[registers] = np.array(out)
        assert rel_error(got[registers][:, 0], A, 1.0) < 1e-12
        assert rel_error(got[registers][:, 1], B, 1.0) < 1e-12
    # two programs, not one twice: they round differently somewhere
    assert not np.array_equal(got[16], got[32])


@pytest.mark.parametrize("flags,registers", [(["-march=x86-64"], 16),
                                             (["-march=x86-64-v3"], 16),
                                             (["-march=x86-64-v4"], 32),
                                             (["-march=x86-64-v3", "-DANADYN_REGISTERS=32"], 32)])
def test_the_program_is_chosen_by_the_targets_registers(flags, registers, tmp_path):
    # ANADYN_REGISTERS as the preprocessor sets it: 16 on x86 without AVX-512, 32 with it
    # (x86-64-v4), or as given
    import platform

    if platform.machine() not in ("x86_64", "AMD64"):
        pytest.skip("x86-64 targets")
    _, c = c_backend.write(derived("puma560"), tmp_path)
    res = subprocess.run([CC, "-std=c99", *flags, "-dM", "-E", str(c)], capture_output=True,
                         text=True)
    if res.returncode:
        pytest.skip(f"the compiler cannot target {flags}: {res.stderr[:200]}")
    assert f"#define ANADYN_REGISTERS {registers}" in res.stdout.splitlines()


def _host_has_fma() -> bool:
    try:
        return " fma " in f" {Path('/proc/cpuinfo').read_text()} ".replace("\n", " ")
    except OSError:
        return False


def test_fused_multiply_adds_are_written_out(tmp_path):
    # every addition of a product term is ANADYN_FMA(a, b, c): with FMA3 (x86-64-v3) GCC inlines
    # fma() as one instruction even in ISO C, where it contracts nothing itself; -DANADYN_NO_FMA
    # and a target without FMAs give a product and a sum (no call of libm's fma either way)
    import ctypes
    import platform
    import re

    if platform.machine() not in ("x86_64", "AMD64"):
        pytest.skip("x86-64 targets")
    dyn = derived("puma560")
    _, c = c_backend.write(dyn, tmp_path)
    assert c.read_text().count("ANADYN_FMA(") > 500

    def asm(*flags):
        res = subprocess.run([CC, "-std=c99", "-O2", *flags, "-S", "-o", "-", str(c)],
                             capture_output=True, text=True)
        if res.returncode:
            pytest.skip(f"the compiler cannot target {flags}: {res.stderr[:200]}")
        assert "fma@" not in res.stdout and "call\tfma" not in res.stdout
        # scalar FMAs (GCC's vectoriser pairs a few products and sums into vfmsubadd…pd
        # even where it contracts nothing else)
        return len(re.findall(r"^\s*vfn?m(?:add|sub)\d{3}sd\b", res.stdout, re.M))

    assert asm("-march=x86-64-v3") > 500
    # (-ffp-contract=off: GCC's ISO C default, not clang's, which contracts a·b + c itself)
    assert asm("-march=x86-64-v3", "-DANADYN_NO_FMA", "-ffp-contract=off") == 0
    assert asm("-march=x86-64") == 0
    if not _host_has_fma():
        return
    # both builds give the closed form's τ and ∂τ; they round differently (fused or not)
    ev = Evaluator(dyn)
    q, dq, ddq = random_states(dyn.N, 30, seed=12)
    want = np.array([ev.tau(x, v, a) for x, v, a in zip(q, dq, ddq)])
    A, B = ev.tau_derivatives(q, dq, ddq)
    ptr = ctypes.POINTER(ctypes.c_double)
    got = {}
    for tag, flags in (("fma", []), ("plain", ["-DANADYN_NO_FMA", "-ffp-contract=off"])):
        lib = tmp_path / f"{tag}.so"
        subprocess.run([CC, "-std=c99", "-O2", "-march=x86-64-v3", *flags, "-shared", "-fPIC",
                        str(c), "-o", str(lib), "-lm"], check=True)
        so = ctypes.CDLL(str(lib))
        rows = []
        for x, v, a in zip(q, dq, ddq):
            tau, d1, d2 = np.zeros(dyn.N), np.zeros((dyn.N, dyn.N)), np.zeros((dyn.N, dyn.N))
            args = [np.ascontiguousarray(y).ctypes.data_as(ptr) for y in (x, v, a, tau, d1, d2)]
            so.puma560_tau(*args[:4])
            so.puma560_tau_derivatives(*args[:3], *args[4:])
            rows.append(np.concatenate([tau, d1.ravel(), d2.ravel()]))
        got[tag] = np.array(rows)
        N2 = dyn.N * dyn.N
        assert rel_error(got[tag][:, :dyn.N], want, 1.0) < 1e-12
        assert rel_error(got[tag][:, dyn.N:dyn.N + N2].reshape(A.shape), A, 1.0) < 1e-12
        assert rel_error(got[tag][:, dyn.N + N2:].reshape(B.shape), B, 1.0) < 1e-12
    assert not np.array_equal(got["fma"], got["plain"])
