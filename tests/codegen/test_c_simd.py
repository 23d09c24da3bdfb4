"""The vectorised batch entry points (anadyn.codegen.c_simd): equal to the scalar functions to
1e-12 on the built-in arms, a random robot and a model with symbolic parameters, for every
batch size (the remainder states too) and each of the three ways back to the row-major
arrays (no AVX, AVX2, AVX-512) for every output size modulo 8; really vectorised (GCC's
report); the inline sin/cos within 2 ulp of libm's, blocks with arguments past their range run
by the scalar functions; libmvec's exp/log/pow within their documented 4 ulp of libm's; the
plain loop where the build fails."""
import ctypes
import ctypes.util
import platform
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import anadyn
from anadyn.codegen import c_backend, c_simd
from anadyn.numeric import compiled
from anadyn.verify.checks import random_states
from tests.conftest import check_golden, derived

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
GOLDEN = Path(__file__).parent / "golden"
TOL = 1e-12
MAIN = (("tau", 3), ("H", 1), ("h", 2), ("G", 1), ("fd", 3))


def _simd_builds(tmp: Path) -> bool:
    """Whether this compiler and C library build a vectorised kernel (the flags, libmvec)."""
    src = tmp / "probe.c"
    src.write_text("#pragma omp declare simd notinbranch\n"
                   "extern double anadyn_vsin(double) __asm__(\"sin\");\n"
                   "void f(long n, const double *x, double *y)\n{\n    long i;\n"
                   "#pragma omp simd\n    for (i = 0; i < n; ++i) y[i] = anadyn_vsin(x[i]);\n}\n")
    cmd = ["cc", *compiled.SIMD_FLAGS, str(src), "-o", str(tmp / "probe.so"), *c_simd.LIBS]
    return subprocess.run(cmd, capture_output=True).returncode == 0


@pytest.fixture(scope="module")
def simd_ok(tmp_path_factory):
    return _simd_builds(tmp_path_factory.mktemp("probe"))


def _random_robot():
    from anadyn.verify.random_robots import random_model

    return random_model(np.random.default_rng(13), 6, exact=False, name="random6")


def _pair(dyn, cache=True):
    """The same derivation compiled with the vectorised and with the plain batch loop (by
    default in the run's cache folder, conftest.py: a test that only reads a robot's libraries
    shares them with every other such test)."""
    return (anadyn.compile(dyn, cache=cache), anadyn.compile(dyn, cache=cache, simd=False))


def _rel(x, y):
    return np.abs(x - y).max() / max(np.abs(y).max(), 1e-300)


@pytest.mark.parametrize("name", ["puma560", "ur5", "panda", "telegin-fig1", "random"])
def test_equal_to_the_scalar_functions(name, simd_ok):
    from anadyn.derivation import derive

    dyn = derive(_random_robot()) if name == "random" else derived(name)
    v, s = _pair(dyn)
    assert s.batch == "loop"
    assert v.batch == ("simd" if simd_ok else "loop")
    q, dq, ddq = random_states(dyn.N, 8 * 12 + 5, seed=7)      # 12 blocks and 5 left
    args = {1: (q,), 2: (q, dq), 3: (q, dq, ddq)}
    for f, k in MAIN:
        x, y = getattr(v, f)(*args[k]), getattr(s, f)(*args[k])
        assert _rel(x, y) < TOL, f
    if dyn.params:                              # other parameter values reach the kernel
        vals = {str(p): 1.0 + 0.1 * i for i, p in enumerate(dyn.params)}
        assert _rel(v.with_values(vals).tau(q, dq, ddq), s.with_values(vals).tau(q, dq, ddq)) \
            < TOL
        assert _rel(v.with_values(vals).tau(q, dq, ddq), v.tau(q, dq, ddq)) > 1e-6


def test_functions_that_read_no_state(tmp_path):
    """A prismatic chain: H and G are constants (the kernel has no vector loop for them)."""
    from anadyn.verify.random_robots import random_model

    m = random_model(np.random.default_rng(3), 3, joint_types=("prismatic",), name="prism3")
    v, s = _pair(m, tmp_path)
    q, dq, ddq = random_states(3, 19, seed=1)
    assert np.ptp(s.H(q), axis=0).max() == 0 and np.abs(s.G(q)).max() > 0
    for f, k in MAIN:
        assert _rel(getattr(v, f)(*(q, dq, ddq)[:k]), getattr(s, f)(*(q, dq, ddq)[:k])) < TOL


@pytest.mark.parametrize("n", [1, 7, 8, 9, 16, 23])
def test_every_batch_size(n):
    v, s = _pair(derived("telegin-fig1"))
    q, dq, ddq = random_states(v.N, n, seed=n)
    for f, k in MAIN:
        a = (q, dq, ddq)[:k]
        x = getattr(v, f)(*a)
        assert _rel(x, getattr(s, f)(*a)) < TOL
        one = np.array([getattr(s, f)(*(z[i] for z in a)) for i in range(n)])
        assert _rel(x, one) < TOL


def _cpu_flags() -> set:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return set()
    m = re.search(r"^flags\s*:(.*)$", text, re.M)
    return set(m.group(1).split()) if m else set()


# the three ways back to the row-major arrays (c_simd's module docstring): output by output
# (no AVX: x86-64-v2), 4x4 blocks (AVX2, no AVX-512: x86-64-v3), 8x8 and 4x4 blocks (AVX-512:
# x86-64-v4), with the CPU features each needs
MARCHES = {"x86-64-v2": {"sse4_2"}, "x86-64-v3": {"avx2", "fma"},
           "x86-64-v4": {"avx512f", "avx512bw", "avx512dq", "avx512vl", "avx512cd"}}
# H of 4, 9, 25, 36 entries, τ of 2, 3, 5, 6 (every size modulo 4 and 8 of the last run),
# fk_jacobian's and tau_derivatives's several output arrays
SIZES = (2, 3, 5)
PROGS = ("tau", "H", "fk_jacobian", "tau_derivatives")


@pytest.fixture(scope="module")
def small_robots():
    from anadyn.derivation import derive
    from anadyn.verify.random_robots import random_model

    return [derive(random_model(np.random.default_rng(20 + N), N, exact=False, name=f"r{N}"))
            for N in SIZES] + [derived("telegin-fig1")]


def _build(dyn, progs, folder: Path, march: str) -> ctypes.CDLL:
    """The scalar and the vectorised functions of ``progs`` in one library, compiled with the
    library's vector flags and ``-march=march`` after them (the last -march counts)."""
    stem, h, c = c_backend.render(dyn, progs)
    (folder / f"{stem}.h").write_text(h)
    (folder / f"{stem}.c").write_text(c)
    (folder / f"{stem}_simd.c").write_text(c_simd.render(dyn, progs, stem))
    so = folder / f"{stem}.so"
    subprocess.run(["cc", *compiled.SIMD_FLAGS, f"-march={march}", str(folder / f"{stem}.c"),
                    str(folder / f"{stem}_simd.c"), "-o", str(so), *c_simd.LIBS], check=True)
    return ctypes.CDLL(str(so))


@pytest.mark.parametrize("march", sorted(MARCHES))
def test_every_way_back_and_every_size(march, small_robots, tmp_path, simd_ok):
    """Each ``-march`` compiles the file (the AVX-512, the AVX and the plain path), and its
    batch functions equal the scalar ones state by state for n = 0, 1, 7, 8, 9, 16, 17, 23, 24
    (no block, the remainder alone, full blocks, blocks and a remainder; the inputs' vector
    transposition where its loads stay in the arrays), writing nothing past the n states."""
    if not simd_ok or platform.machine() not in ("x86_64", "AMD64"):
        pytest.skip("no vectorised build, or not x86-64")
    if not MARCHES[march] <= _cpu_flags():
        pytest.skip(f"this CPU cannot run -march={march}")
    probe = tmp_path / "probe.c"
    probe.write_text("int f(void) { return 0; }\n")
    if subprocess.run(["cc", f"-march={march}", "-c", str(probe), "-o", str(tmp_path / "p.o")],
                      capture_output=True).returncode != 0:
        pytest.skip(f"the compiler does not know -march={march}")
    dp = ctypes.POINTER(ctypes.c_double)
    rng = np.random.default_rng(1)
    for dyn in small_robots:
        progs = [p for p in c_backend.programs(dyn) if p.name in PROGS]
        folder = tmp_path / dyn.model.name
        folder.mkdir()
        lib = _build(dyn, progs, folder, march)
        prefix = c_backend.c_name(dyn.model.name)
        values = dyn.model.parameter_values(None)
        p = np.array([values[str(s)] for s in dyn.params] or [0.0])
        for prog in progs:
            sizes = [int(np.prod(shape)) for _, shape, _ in prog.out_parts]
            for n in (0, 1, 7, 8, 9, 16, 17, 23, 24):
                ins = [rng.uniform(-np.pi, np.pi, (n, dyn.N)) for _ in prog.inputs]
                outs = [np.full((n + 1, k), np.nan) for k in sizes]     # a row past the end
                getattr(lib, f"{prefix}_{prog.name}_batch")(
                    ctypes.c_long(n), *(a.ctypes.data_as(dp) for a in ins),
                    *(o.ctypes.data_as(dp) for o in outs), p.ctypes.data_as(dp))
                for i in range(n):
                    one = [np.empty(k) for k in sizes]
                    getattr(lib, f"{prefix}_{prog.name}")(
                        *(a[i].ctypes.data_as(dp) for a in ins),
                        *(o.ctypes.data_as(dp) for o in one),
                        *([p.ctypes.data_as(dp)] if dyn.params else []))
                    for o, r in zip(outs, one):
                        assert _rel(o[i], r) < TOL, (dyn.model.name, prog.name, n, i)
                assert all(np.isnan(o[n]).all() for o in outs)


@pytest.mark.parametrize("f, n", [("H", 8 * 3 + 5), ("H", 29_131), ("tau", 174_763 + 13)])
def test_any_alignment_of_the_outputs(f, n):
    """Outputs at every offset from a 64-byte line (0 … 7 doubles): the plain-store path (a few
    blocks) and, past ANADYN_STREAM_BYTES = 8 MiB of output (fig1's H: n ≥ 29 128; τ:
    n ≥ 174 763), the block buffer leaving by non-temporal whole lines and plain stores at the
    ends: every entry equal to the plain loop's, nothing written before or after."""
    v, s = _pair(derived("telegin-fig1"))
    q, dq, ddq = random_states(v.N, n, seed=3)
    a = (q,) if f == "H" else (q, dq, ddq)
    ref = getattr(s, f)(*a).reshape(n, -1)
    fn, _, shapes = v._main.functions[f]
    size = int(np.prod(shapes[0]))
    dp = ctypes.POINTER(ctypes.c_double)
    buf = np.full(n * size + 32, np.nan)
    base = (-buf.ctypes.data // 8) % 8 + 8             # buf[base] starts a 64-byte line
    for off in range(8):
        buf[:] = np.nan
        out = buf[base + off: base + off + n * size]
        fn(n, *(np.ascontiguousarray(x).ctypes.data_as(dp) for x in a), out.ctypes.data_as(dp),
           v.p.ctypes.data_as(dp))
        assert _rel(out.reshape(n, size), ref) < TOL, off
        assert np.isnan(buf[:base + off]).all() and np.isnan(buf[base + off + n * size:]).all()


def test_no_read_past_the_inputs():
    """Input arrays that end where an unreadable page begins (mmap, mprotect PROT_NONE): the
    inputs' vector transposition, whose loads of the last state's run of 8 coordinates reach
    2 past fig1's 6, must copy the last block lane by lane instead (else: SIGSEGV), for every
    n from 8 to 24; the results equal the plain loop's."""
    import mmap

    if platform.system() != "Linux":
        pytest.skip("mprotect through the C library: Linux")
    libc = ctypes.CDLL(None, use_errno=True)
    libc.mprotect.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int]
    v, s = _pair(derived("telegin-fig1"))
    fn, _, _ = v._main.functions["tau"]
    dp = ctypes.POINTER(ctypes.c_double)
    page = mmap.PAGESIZE
    maps = []
    for n in range(8, 25):
        q, dq, ddq = random_states(v.N, n, seed=n)
        ins = []
        for x in (q, dq, ddq):
            m = mmap.mmap(-1, 2 * page)
            maps.append(m)
            addr = ctypes.addressof(ctypes.c_char.from_buffer(m))
            assert libc.mprotect(addr + page, page, 0) == 0       # the second page: PROT_NONE
            a = np.frombuffer(m, dtype=np.float64, count=x.size,
                              offset=page - x.nbytes).reshape(x.shape)
            a[:] = x
            ins.append(a)
        out = np.empty((n, v.N))
        fn(n, *(a.ctypes.data_as(dp) for a in ins), out.ctypes.data_as(dp),
           v.p.ctypes.data_as(dp))
        assert _rel(out, s.tau(q, dq, ddq)) < TOL, n
        del ins, a
    for m in maps:
        addr = ctypes.addressof(ctypes.c_char.from_buffer(m))
        libc.mprotect(addr + page, page, 3)                       # readable again to unmap


def test_form3_and_extras():
    v, s = _pair(derived("telegin-fig1"))
    q, dq, ddq = random_states(v.N, 21, seed=5)
    for f, a in [("h3", (q, dq)), ("gyro", (q, dq)), ("C", (q, dq)), ("Ek", (q, dq)),
                 ("Ep", (q,)), ("power", (q, dq, ddq)), ("joint_F", (q, dq, ddq)),
                 ("joint_M", (q, dq, ddq))]:
        assert _rel(getattr(v, f)(*a), getattr(s, f)(*a)) < TOL, f


def test_fallback_to_the_plain_loop(tmp_path, monkeypatch):
    """A compiler that refuses the flags: the plain loop, with the same numbers."""
    monkeypatch.setattr(compiled, "SIMD_FLAGS", compiled.SIMD_FLAGS + ("-fno-such-flag",))
    v = anadyn.compile(derived("telegin-fig1"), cache=tmp_path)
    assert v.batch == "loop"
    monkeypatch.undo()
    s = anadyn.compile(derived("telegin-fig1"), cache=tmp_path, simd=False)
    q, dq, ddq = random_states(v.N, 11, seed=2)
    assert np.array_equal(v.tau(q, dq, ddq), s.tau(q, dq, ddq))


@pytest.mark.parametrize("name", ["puma560", "telegin-fig1"])
def test_the_loops_are_vectorised(name, tmp_path, simd_ok):
    """GCC reports every `omp simd` loop vectorised (PUMA 560: Coulomb friction's sign;
    fig1: symbolic parameters, constant entries of H; the derivatives' loops are fig1's: the
    PUMA 560's file took GCC 16.7 s with them and 5.7 s without, on a Zen 1 on 2026-12-23)."""
    version = subprocess.run(["cc", "--version"], capture_output=True, text=True).stdout
    if not simd_ok or "Free Software Foundation" not in version:
        pytest.skip("not GCC (the report read here is GCC's -fopt-info)")
    dyn = derived(name)
    progs = [p for p in c_backend.programs(dyn)
             if name != "puma560" or p.name not in compiled.DERIVATIVES]
    stem, h, c = c_backend.render(dyn, progs)
    (tmp_path / f"{stem}.h").write_text(h)
    src = tmp_path / "simd.c"
    text = c_simd.render(dyn, progs, stem)
    src.write_text(text)
    res = subprocess.run(["cc", *compiled.SIMD_FLAGS, "-c", str(src), "-o", str(tmp_path / "o"),
                          "-fopt-info-vec-optimized"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    lines = text.split("\n")
    loops = [i + 3 for i, x in enumerate(lines) if x.startswith("#pragma omp simd")]  # 1-based
    done = {int(m) for m in re.findall(r"simd\.c:(\d+):\d+: optimized: loop vectorized",
                                      res.stderr)}
    assert len(loops) == len(progs)
    assert set(loops) <= done, sorted(set(loops) - done)


def _libm(*names):
    libm = ctypes.CDLL(ctypes.util.find_library("m"))
    for f in names:
        getattr(libm, f).restype = ctypes.c_double
        getattr(libm, f).argtypes = [ctypes.c_double]
    return libm


def _ulp(v, r):
    return np.abs(v - r) / np.spacing(np.abs(r))


def _kernel_library(src, text: str):
    """``text`` written to ``src`` (a .c path) and built as the vectorised library is (the
    flags and libraries of the batch C), loaded."""
    src.write_text(text)
    so = src.with_suffix(".so")
    subprocess.run(["cc", *compiled.SIMD_FLAGS, str(src), "-o", str(so), *c_simd.LIBS],
                   check=True)
    return ctypes.CDLL(str(so))


def test_inline_sin_cos_within_2_ulp(tmp_path, simd_ok):
    """The file's own sin and cos (``anadyn_sin``, ``anadyn_cos``: the kernels' reduction and
    polynomials), in an `omp simd` loop as the kernels call them, against libm's at 6·10⁵
    points of [−π, π], [−10⁵, 10⁵] and within 10⁻⁶ of multiples of π/2 (where the reduction
    cancels; and at π, π/2, 0, ±10⁵): within 2 ulp (libmvec's bound is 4)."""
    if not simd_ok:
        pytest.skip("no vectorised build")
    (tmp_path / "x.h").write_text("")
    (tmp_path / "x_simd.c").write_text(c_simd.render(derived("telegin-fig1"), [], "x"))
    lib = _kernel_library(
        tmp_path / "k.c",
        '#include "x_simd.c"\n'
        "void f(long n, const double *x, double *s, double *c)\n{\n    long i;\n"
        "#pragma omp simd simdlen(8)\n    for (i = 0; i < n; ++i) {\n"
        "        s[i] = anadyn_sin(x[i]);\n        c[i] = anadyn_cos(x[i]);\n"
        "    }\n}\n")
    libm = _libm("sin", "cos")
    rng = np.random.default_rng(0)
    k = rng.integers(-60_000, 60_000, 200_000)
    x = np.concatenate([rng.uniform(-np.pi, np.pi, 200_000), rng.uniform(-1e5, 1e5, 200_000),
                        k * (np.pi / 2) + rng.uniform(-1e-6, 1e-6, k.size),
                        [np.pi, -np.pi, np.pi / 2, 0.0, 1e5, -1e5, 1e-300]])
    s, c = np.empty_like(x), np.empty_like(x)
    dp = ctypes.POINTER(ctypes.c_double)
    lib.f(ctypes.c_long(len(x)), *(a.ctypes.data_as(dp) for a in (x, s, c)))
    assert _ulp(s, np.array([libm.sin(t) for t in x])).max() <= 2.0
    assert _ulp(c, np.array([libm.cos(t) for t in x])).max() <= 2.0


def test_arguments_past_the_kernels_range():
    """A block with an angle past ANADYN_TRIG_MAX (10²², where the reduction means nothing),
    or a NaN, is run by the scalar functions: the same numbers as they give, the NaN where
    they put it; the other blocks unchanged."""
    v, s = _pair(derived("telegin-fig1"))
    q, dq, ddq = random_states(v.N, 8 * 4 + 3, seed=4)
    q[9, 2], q[20, 4], q[34, 5] = 1e22, -3e5, 1e22
    q[26, 5] = np.nan
    for f, k in MAIN:
        a = (q, dq, ddq)[:k]
        x, y = getattr(v, f)(*a), getattr(s, f)(*a)
        assert np.array_equal(np.isnan(x), np.isnan(y)), f
        ok = ~np.isnan(y)
        assert np.abs(x[ok] - y[ok]).max() / np.abs(y[ok]).max() < TOL, f


def test_vector_math_within_4_ulp(tmp_path, simd_ok):
    """libmvec's exp, log and pow (√x), as the kernels call them, against libm's at 2·10⁵
    points each: within glibc's documented bound of 4 ulp."""
    if not simd_ok:
        pytest.skip("no libmvec")
    lib = _kernel_library(
        tmp_path / "v.c",
        "".join(f"#pragma omp declare simd notinbranch\n"
                f"extern double anadyn_v{f}({a}) __asm__(\"{f}\");\n"
                for f, a in (("exp", "double"), ("log", "double"), ("pow", "double, double"))) +
        "void f(long n, const double *x, double *e, double *g, double *r)\n{\n"
        "    long i;\n#pragma omp simd simdlen(8)\n    for (i = 0; i < n; ++i) {\n"
        "        e[i] = anadyn_vexp(x[i] / 1000.0);\n"
        "        g[i] = anadyn_vlog(x[i] + 1e5);\n"
        "        r[i] = anadyn_vpow(x[i] + 1e5, 0.5);\n    }\n}\n")
    assert "ZGV" in subprocess.run(["nm", "-D", lib._name], capture_output=True,
                                   text=True).stdout            # the vector variants
    libm = _libm("exp", "log", "sqrt")
    x = np.random.default_rng(0).uniform(-1e5, 1e5, 200_000)
    e, g, r = (np.empty_like(x) for _ in range(3))
    dp = ctypes.POINTER(ctypes.c_double)
    lib.f(ctypes.c_long(len(x)), *(a.ctypes.data_as(dp) for a in (x, e, g, r)))
    for v, f, t in ((e, libm.exp, x / 1000.0), (g, libm.log, x + 1e5), (r, libm.sqrt, x + 1e5)):
        assert _ulp(v, np.array([f(y) for y in t])).max() <= 4.0


def test_the_library_is_built_with_the_flags_the_file_states():
    assert compiled.SIMD_FLAGS[:len(c_simd.FLAGS)] == c_simd.FLAGS
    text = c_simd.render(derived("telegin-fig1"), [], "x")
    assert f"cc {' '.join(c_simd.FLAGS)} ... {' '.join(c_simd.LIBS)}" in text


def test_golden():
    dyn = derived("telegin-fig1")
    stem = "anadyn_telegin_fig1"
    check_golden(GOLDEN / f"{stem}_simd.c", c_simd.render(dyn, c_backend.programs(dyn), stem))


def test_zen1_gets_256_bit_vectors(tmp_path, simd_ok):
    """Tuned for Zen 1 (which prefers 128-bit vectors), the loops are vectorised four doubles
    wide (32-byte vectors); for another target the file leaves GCC's choice alone (x86-64-v3:
    its own 32 bytes; Zen 1's 16 bytes without the file's pragma).  Compiled only: any x86-64
    GCC compiles for -march=znver1."""
    version = subprocess.run(["cc", "--version"], capture_output=True, text=True).stdout
    if not simd_ok or "Free Software Foundation" not in version or \
            platform.machine() not in ("x86_64", "AMD64"):
        pytest.skip("not GCC on x86-64 (the report read here is GCC's -fopt-info)")
    dyn = derived("telegin-fig1")
    progs = [p for p in c_backend.programs(dyn) if p.name in ("tau", "H")]
    stem, h, _ = c_backend.render(dyn, progs)
    (tmp_path / f"{stem}.h").write_text(h)
    text = c_simd.render(dyn, progs, stem)

    def widths(src_text, march):
        src = tmp_path / f"simd-{march}.c"
        src.write_text(src_text)
        res = subprocess.run(["cc", *compiled.SIMD_FLAGS, f"-march={march}", "-c", str(src),
                              "-o", str(tmp_path / "o"), "-fopt-info-vec-optimized"],
                             capture_output=True, text=True)
        if res.returncode != 0 and "march" in res.stderr:
            pytest.skip(f"the compiler does not know -march={march}")
        assert res.returncode == 0, res.stderr
        lines = src_text.split("\n")
        loops = {i + 3 for i, x in enumerate(lines) if x.startswith("#pragma omp simd")}
        found = {int(a): int(b) for a, b in re.findall(
            rf"{src.name}:(\d+):\d+: optimized: loop vectorized using (\d+) byte vectors",
            res.stderr)}
        assert loops <= set(found), (march, sorted(loops - set(found)))
        return {found[i] for i in loops}

    assert widths(text, "znver1") == {32}
    assert widths(text, "x86-64-v3") == {32}
    plain = text.replace('#pragma GCC target("prefer-vector-width=256")', "")
    assert widths(plain, "znver1") == {16}          # what the pragma changes


def test_the_loop_body_is_printed_in_the_schedulers_order():
    # the statements of the vector loop (lane loads, assignments, stores into the lane rows,
    # range checks) keep fewer values live as printed than in the program's own order (loads
    # first, the stores and checks last), as the scalar functions do: read back from the text
    from tests.symbolic.test_schedule import live_counts

    dyn = derived("puma560")
    prog = dyn.program("tau")
    stem, _, _ = c_backend.render(dyn, [prog])
    text = c_simd.render(dyn, [prog], stem)
    loop = text.split("#pragma omp simd")[1]
    body = loop.split("for (l = 0; l < W; ++l) {\n", 1)[1].split("\n        }\n")[0]
    lines = [x.strip() for x in body.split("\n") if x.strip()]
    assert any(x.startswith("big |=") for x in lines) and any(x.startswith("o_[") for x in lines)
    defined = [re.match(r"const double (\w+) =", x) for x in lines]
    defines = [m.group(1) if m else None for m in defined]
    names = {d for d in defines if d}
    reads = [{t for t in re.findall(r"\b\w+\b", x.split("=", 1)[1] if m else x) if t in names}
             for x, m in zip(lines, defined)]
    # the program's own order: loads, assignments, stores, checks
    rank = [0 if x.endswith("[l];") and m else 3 if x.startswith("big") else
            2 if x.startswith("o_[") else 1 for x, m in zip(lines, defined)]
    written = sorted(range(len(lines)), key=lambda i: (rank[i], _program_position(prog, defines[i],
                                                                                  lines[i])))
    printed = list(range(len(lines)))
    assert max(live_counts(defines, reads, printed)) < max(live_counts(defines, reads, written))
    assert sum(live_counts(defines, reads, printed)) < sum(live_counts(defines, reads, written))


def _program_position(prog, name, line):
    """The place of an assignment ``name`` in ``prog`` (of a store: its row number), for the
    program's own order of the loop's statements."""
    for k, (s, _) in enumerate(prog.assignments):
        if str(s) == name:
            return k
    m = re.match(r"o_\[(\d+)\]", line)
    return int(m.group(1)) if m else 0
