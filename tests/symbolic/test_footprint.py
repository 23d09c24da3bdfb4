"""The estimated machine code of a straight-line program (symbolic/footprint.py), and the
derivation's use of it: a ∂τ that would not fit the instruction cache gives way to a smaller one."""
import shutil
import subprocess

import numpy as np
import pytest

from anadyn import load
from anadyn.derivation import code, derive
from anadyn.codegen import c_backend
from anadyn.symbolic import footprint as fp
from tests.conftest import derived
from tests.symbolic.test_schedule import live_counts, random_program

CC = shutil.which("cc") or shutil.which("gcc")


def test_spills_by_hand():
    # a, b, c defined, then one store reads all three
    defines, reads = ["a", "b", "c", None], [[], [], [], ["a", "b", "c"]]
    order = [0, 1, 2, 3]
    assert fp.spills(defines, reads, order, registers=3) == (0, 0)
    # two registers: c's definition gives up a (the first of two read equally far ahead),
    # stored once and loaded back by the store
    assert fp.spills(defines, reads, order, registers=2) == (1, 1)
    # inputs are loaded from their arrays each time they are brought in, never stored: with
    # two registers x is given up for y (x and a read equally far ahead, x held first) and
    # loaded again by the store
    d2, r2 = ["a", "b", None], [["x"], ["y"], ["a", "b", "x"]]
    assert fp.spills(d2, r2, [0, 1, 2], registers=8) == (2, 0)
    assert fp.spills(d2, r2, [0, 1, 2], registers=2) == (3, 0)


def test_one_register():
    # v1 gives v0 up (stored), v0's store gives v1 up (stored) and loads v0; v0 is freed
    # there, v2 takes the register, and the last store loads v1 back
    defines = ["v0", "v1", None, "v2", None]
    reads = [[], [], ["v0"], [], ["v1", "v2"]]
    assert fp.spills(defines, reads, list(range(5)), registers=1) == (2, 2)
    # in this order, which frees v0 before v1 is made, nothing is spilled with two
    assert fp.spills(defines, reads, [0, 2, 1, 3, 4], registers=2) == (0, 0)


@pytest.mark.parametrize("seed", range(6))
def test_spills_on_random_programs(seed):
    rng = np.random.default_rng(seed)
    defines, reads = random_program(rng, 300)
    reads = [sorted(r) for r in reads]
    order = list(range(len(defines)))
    inputs = {x for r in reads for x in r if x not in set(defines)}
    most = max(live_counts(defines, reads, order)) + len(inputs) + 4
    # enough registers for every value and input: each input loaded once, nothing stored
    assert fp.spills(defines, reads, order, registers=most) == (len(inputs), 0)
    for k in (4, 8, 16):
        loads, stores = fp.spills(defines, reads, order, registers=k)
        # a value is stored only where it is read again, and then loaded back at least once
        assert loads >= stores + len(inputs)
        assert stores <= sum(d is not None for d in defines)
    tight = fp.spills(defines, reads, order, registers=4)
    assert tight[1] > 0


def test_footprint_counts_the_program_as_printed():
    prog = derived("puma560").program("tau_derivatives")
    f = fp.footprint(prog)
    o = prog.ops
    assert f.operations == o.mul + o.add + o.div
    # the sines and cosines are read like inputs, not scheduled
    trig = {s for s, e in prog.assignments if e.is_Function and str(e).startswith(("sin", "cos"))}
    defines, _ = fp.statements(prog)
    assert trig and not trig & set(defines)
    assert sum(d is None for d in defines) == len(prog.outputs)
    # fewer registers, more traffic
    assert fp.footprint(prog, registers=16).loads > f.loads
    assert f == fp.footprint(prog)                          # the same estimate each time


def test_leanest_keeps_the_cheapest_where_it_fits(monkeypatch):
    a = derived("puma560").program("tau_derivatives")
    b = derived("ur5").program("tau_derivatives")          # smaller code
    assert fp.footprint(b).code_bytes < fp.footprint(a).code_bytes
    assert code._leanest(a, [a, b]) is a
    monkeypatch.setattr(fp, "L1I_BUDGET", 1000)             # neither fits: the smaller
    assert code._leanest(a, [a, b]) is b
    assert code._leanest(a, [a]) is a
    # ... only if smaller by more than LEANER_BY (the estimate's error)
    ratio = fp.footprint(b).code_bytes / fp.footprint(a).code_bytes
    monkeypatch.setattr(code, "LEANER_BY", 1 - ratio + 0.01)
    assert code._leanest(a, [a, b]) is a
    monkeypatch.setattr(code, "LEANER_BY", 1 - ratio - 0.01)
    assert code._leanest(a, [a, b]) is b


def test_a_dtau_that_does_not_fit_gives_way_to_less_code(monkeypatch):
    # with the budget below the Stanford arm's ∂τ the derivation keeps the candidate of least
    # estimated code (an adjoint of the recursion: more operations, fewer values spilled)
    kept = derived("stanford").program("tau_derivatives")
    assert fp.fits(kept)
    monkeypatch.setenv("ANADYN_DERIVE_JOBS", "1")
    monkeypatch.setattr(fp, "L1I_BUDGET", fp.footprint(kept).code_bytes - 1)
    lean = derive(load("stanford")).program("tau_derivatives")
    assert fp.footprint(lean).code_bytes < fp.footprint(kept).code_bytes
    assert lean.ops.mul + lean.ops.add > kept.ops.mul + kept.ops.add


@pytest.mark.parametrize("robot", ["iiwa14", "puma560", "ur5", "rx90"])
def test_the_arms_dtau_fits_the_instruction_cache(robot):
    # (the Panda's does not: its fewest-operation ∂τ, 2048/1705 mul/add, is estimated at
    # 40.7 KB; the kept one, an adjoint of the recursion with 2258/1872, at 36.9 KB)
    prog = derived(robot).program("tau_derivatives")
    assert fp.fits(prog), fp.footprint(prog)


@pytest.mark.skipif(not CC, reason="no C compiler")
@pytest.mark.parametrize("robot", ["puma560", "iiwa14"])
def test_the_estimate_is_near_what_gcc_makes(robot, tmp_path):
    # the ∂τ built as the constants were fitted (ISO C99, -O3, 32 vector registers: AVX-512,
    # compiled only, for any x86-64 host; its FMAs written out), its size read from the
    # object's symbol table (estimate / size 1.03 and 1.02 on 2026-12-24, GCC 12)
    dyn = derived(robot)
    prog = dyn.program("tau_derivatives")
    _, c = c_backend.write(dyn, tmp_path, c_backend.programs(dyn, names=("tau_derivatives",)))
    obj = tmp_path / "f.o"
    res = subprocess.run([CC, "-std=c99", "-O3", "-march=skylake-avx512", "-w", "-c", str(c),
                          "-o", str(obj)], capture_output=True, text=True)
    if res.returncode:
        pytest.skip(f"the compiler cannot target AVX-512: {res.stderr[:200]}")
    size = _dtau_size(obj)
    assert abs(fp.footprint(prog).code_bytes / size - 1) < 0.08, (fp.footprint(prog), size)


def _dtau_size(obj) -> int:
    """The bytes of ``<name>_tau_derivatives`` in the object file ``obj`` (its symbol table)."""
    nm = subprocess.run(["nm", "-S", str(obj)], capture_output=True, text=True, check=True)
    return next(int(line.split()[1], 16) for line in nm.stdout.splitlines()
                if line.endswith("_tau_derivatives"))


def test_cost_is_operations_and_traffic_at_16_registers():
    prog = derived("puma560").program("tau_derivatives")
    f16 = fp.footprint(prog, fp.NARROW_REGISTERS)
    assert fp.cost(prog) == f16.operations + f16.loads + f16.stores
    assert fp.cost(prog, fp.REGISTERS) < fp.cost(prog)      # more registers, less traffic


def test_narrowest_only_where_cheaper_at_16_registers_by_more_than_narrower_by(monkeypatch):
    dyn = derived("puma560")
    a, b = dyn.program("tau_derivatives"), dyn.narrow_program("tau_derivatives")
    assert b is not None and b is not a
    assert fp.cost(b) < (1 - code.NARROWER_BY) * fp.cost(a)
    assert code._narrowest(a, [a]) is None
    assert code._narrowest(a, [a, b]) is b
    assert code._narrowest(b, [a, b]) is None         # a costs more there
    ratio = fp.cost(b) / fp.cost(a)
    monkeypatch.setattr(code, "NARROWER_BY", 1 - ratio + 0.01)
    assert code._narrowest(a, [a, b]) is None


def test_a_dtau_that_is_cheapest_at_16_registers_too_has_no_narrow_program():
    # the Panda's kept ∂τ (an adjoint, for the instruction cache) is also the one of least
    # cost with 16 registers; the paper's small robots have no other candidate worth it
    for robot in ("panda", "telegin-fig1"):
        assert derived(robot).narrow == ()


@pytest.mark.skipif(not CC, reason="no C compiler")
@pytest.mark.parametrize("robot", ["puma560", "iiwa14"])
def test_the_program_for_16_registers_is_less_code_there(robot, tmp_path):
    # built for x86-64-v3 (AVX2: 16 vector registers), compiled only, once with each program:
    # the one for 16 keeps fewer values live, so GCC spills fewer and makes less code (0.86 and
    # 0.82 of the other's on 2026-12-24 with the FMAs written out, GCC 12; the PUMA 560 with its
    # drives)
    dyn = derived(robot)
    _, c = c_backend.write(dyn, tmp_path, c_backend.programs(dyn, names=("tau_derivatives",)))
    sizes = []
    for registers in (16, 32):
        obj = tmp_path / f"f{registers}.o"
        res = subprocess.run([CC, "-std=c99", "-O3", "-march=x86-64-v3", "-w",
                              f"-DANADYN_REGISTERS={registers}", "-c", str(c), "-o", str(obj)],
                             capture_output=True, text=True)
        if res.returncode:
            pytest.skip(f"the compiler cannot target x86-64-v3: {res.stderr[:200]}")
        sizes.append(_dtau_size(obj))
    assert sizes[0] < 0.95 * sizes[1], sizes
