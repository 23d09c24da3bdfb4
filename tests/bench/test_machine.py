"""bench/machine.py: the record of the CPU names its microarchitecture and vector unit."""
import importlib.util
import shutil
from pathlib import Path

import pytest

_spec = importlib.util.spec_from_file_location(
    "bench_machine", Path(__file__).parents[2] / "bench" / "machine.py")
machine = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(machine)

# the first processor of two /proc/cpuinfo files (shortened): both say "AMD EPYC"
ZEN1 = """processor\t: 0
vendor_id\t: AuthenticAMD
cpu family\t: 23
model\t\t: 1
model name\t: AMD EPYC
stepping\t: 2
flags\t\t: fpu sse sse2 avx fma avx2 bmi2

processor\t: 1
vendor_id\t: AuthenticAMD
cpu family\t: 99
model name\t: something else
flags\t\t: avx512f
"""
ZEN4 = """processor\t: 0
vendor_id\t: AuthenticAMD
cpu family\t: 25
model\t\t: 17
model name\t: AMD EPYC
stepping\t: 1
flags\t\t: sse2 avx avx2 avx512f avx512vl
"""
GCC_ZEN1 = """The following options are target specific:
  -m128bit-long-double        \t\t[enabled]
  -march=                     \t\tznver1
  -mprefer-avx128             \t\t-mprefer-vector-width=128
  -mprefer-vector-width=      \t\t128
  -mtune=                     \t\tznver1
  Known valid arguments for -march= option:
"""


def test_the_first_processor_only():
    info = machine._cpuinfo(ZEN1)
    assert (info["cpu family"], info["model"], info["model name"]) == ("23", "1", "AMD EPYC")
    assert "avx512f" not in info["flags"]


def test_vector_unit():
    assert machine.vector_unit(set(machine._cpuinfo(ZEN1)["flags"].split())) == ("AVX2", 16)
    assert machine.vector_unit(set(machine._cpuinfo(ZEN4)["flags"].split())) == ("AVX-512", 32)
    assert machine.vector_unit({"sse2"}) == ("SSE2", 16)
    assert machine.vector_unit(set()) == ("", 0)


def test_what_march_native_resolves_to():
    # the value, not the "-mprefer-avx128 ... -mprefer-vector-width=128" line before it
    assert machine._gcc_target(GCC_ZEN1) == {"march": "znver1", "mprefer-vector-width": "128"}
    assert machine._gcc_target("") == {"march": "", "mprefer-vector-width": ""}


def test_two_epycs_are_told_apart():
    one = dict(machine.describe("no-such-compiler-anadyn", ZEN1), march_native="znver1",
               prefer_vector_width="128", logical_cpus=2, usable_cpus=2, compiler="cc 12")
    four = dict(machine.describe("no-such-compiler-anadyn", ZEN4), march_native="znver4",
                prefer_vector_width="256", logical_cpus=2, usable_cpus=1, compiler="cc 12")
    assert machine.line(one) == ("AMD EPYC (znver1: family 23 model 1 stepping 2; AVX2, 16 "
                                 "vector registers, GCC prefers 128-bit vectors), 2 logical "
                                 "CPUs, cc 12")
    assert machine.line(four) == ("AMD EPYC (znver4: family 25 model 17 stepping 1; AVX-512, "
                                  "32 vector registers, GCC prefers 256-bit vectors), 2 logical "
                                  "CPUs (1 usable), cc 12")
    # GCC 12 on a Zen 5: -march=native names znver3 and leaves the width to the tuning ("none")
    five = dict(four, march_native="znver3", prefer_vector_width="none", usable_cpus=2)
    assert "AVX-512, 32 vector registers, no vector width preferred by GCC)" in machine.line(five)


def test_no_compiler_no_cpuinfo():
    d = machine.describe("no-such-compiler-anadyn", "")
    assert d["march_native"] == "" and d["compiler"] == "no-such-compiler-anadyn"
    assert machine.line(d).endswith(", no-such-compiler-anadyn")


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
def test_this_machine():
    d = machine.describe()
    assert d["logical_cpus"] >= 1 and d["compiler"]
    assert d["cpu"] in machine.line(d)
