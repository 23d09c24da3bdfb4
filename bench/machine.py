"""What the benchmarks ran on: the CPU by name *and* by microarchitecture, its vector unit, the
compiler.  ``python bench/machine.py`` prints the line (``make bench`` does, first); ``--json``
the record.

The model name alone does not say enough: "AMD EPYC" has been a Zen 1 (family 23 model 1:
128-bit floating-point datapaths, 16 vector registers) on one day and a Zen 4 (AVX-512, 32
vector registers) on another, and the figures of generated C follow the microarchitecture —
the batch functions' gain over the scalar ones (two doubles per micro-op against eight), how
much of a long straight-line function is spilled (16 registers against 32).  So the record
names what ``-march=native`` resolves to for the compiler that built the code
(``cc -march=native -Q --help=target``), the x86 family/model/stepping, the widest vector
extension and the vector registers it gives, and the vector width GCC prefers for that target
(``-mprefer-vector-width``: 128 on Zen 1, where a 256-bit operation is two 128-bit ones).
"""
from __future__ import annotations

import json
import os
import platform
import re
import subprocess
import sys
from pathlib import Path


def _cpuinfo(text: str) -> dict:
    """The first processor's fields of ``/proc/cpuinfo`` (``key: value`` lines up to the first
    blank line)."""
    info = {}
    for line in text.splitlines():
        if not line.strip():
            if info:
                break
            continue
        key, sep, value = line.partition(":")
        if sep:
            info.setdefault(key.strip(), value.strip())
    return info


def _gcc_target(out: str) -> dict:
    """``-march=`` and ``-mprefer-vector-width=`` from the output of
    ``cc -march=native -Q --help=target`` (their first values; "" where absent)."""
    found = {}
    for key in ("march", "mprefer-vector-width"):
        m = re.search(rf"^\s*-{key}=\s+(\S+)", out, re.M)
        found[key] = m.group(1) if m else ""
    return found


def vector_unit(flags: set[str]) -> tuple[str, int]:
    """The widest x86 vector extension among the CPU's ``flags`` and the vector registers it
    gives: AVX-512 → 32 (zmm0–31, and xmm16–31 for scalar doubles), AVX2/AVX/SSE2 → 16."""
    if "avx512f" in flags:
        return "AVX-512", 32
    for name, flag in (("AVX2", "avx2"), ("AVX", "avx"), ("SSE2", "sse2")):
        if flag in flags:
            return name, 16
    return "", 0


def describe(cc: str = "cc", cpuinfo: str | None = None) -> dict:
    """The record (module docstring); ``cpuinfo``: the text of ``/proc/cpuinfo`` (read when
    None; empty where the file is missing)."""
    if cpuinfo is None:
        try:
            cpuinfo = Path("/proc/cpuinfo").read_text()
        except OSError:
            cpuinfo = ""
    info = _cpuinfo(cpuinfo)
    flags = set(info.get("flags", "").split())
    unit, registers = vector_unit(flags)
    try:
        target = subprocess.run([cc, "-march=native", "-Q", "--help=target"],
                                capture_output=True, text=True, timeout=60).stdout
        version = subprocess.run([cc, "--version"], capture_output=True, text=True,
                                 timeout=60).stdout.splitlines()
    except (OSError, subprocess.SubprocessError):
        target, version = "", []
    gcc = _gcc_target(target)
    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        usable = os.cpu_count() or 0
    return {"cpu": info.get("model name") or platform.processor() or platform.machine(),
            "vendor": info.get("vendor_id", ""),
            "family": info.get("cpu family", ""), "model": info.get("model", ""),
            "stepping": info.get("stepping", ""),
            "march_native": gcc["march"], "prefer_vector_width": gcc["mprefer-vector-width"],
            "vector": unit, "vector_registers": registers,
            "logical_cpus": os.cpu_count() or 0, "usable_cpus": usable,
            "compiler": version[0] if version else cc}


def _preference(width: str) -> str:
    """GCC's ``-mprefer-vector-width`` in words: ``none`` sets no preference (the tuning's and
    the enabled extensions' defaults decide, as for ``-march=native`` on a CPU newer than the
    compiler)."""
    if not width:
        return ""
    if width == "none":
        return "no vector width preferred by GCC"
    return f"GCC prefers {width}-bit vectors"


def line(d: dict) -> str:
    """The record in one line: ``AMD EPYC (znver1: family 23 model 1 stepping 2; AVX2, 16 vector
    registers, GCC prefers 128-bit vectors), 2 logical CPUs, cc (Debian 12.2.0-14) 12.2.0``."""
    ident = " ".join(f"{k} {d[k]}" for k in ("family", "model", "stepping") if d[k])
    vec = ", ".join(x for x in (
        d["vector"] and f"{d['vector']}, {d['vector_registers']} vector registers",
        _preference(d["prefer_vector_width"])) if x)
    head = ": ".join(x for x in (d["march_native"], ident) if x)
    inside = "; ".join(x for x in (head, vec) if x)
    cpus = f"{d['logical_cpus']} logical CPUs"
    if d["usable_cpus"] != d["logical_cpus"]:
        cpus += f" ({d['usable_cpus']} usable)"
    return f"{d['cpu']}{f' ({inside})' if inside else ''}, {cpus}, {d['compiler']}"


def main(argv=None) -> int:
    d = describe()
    if "--json" in (argv if argv is not None else sys.argv[1:]):
        print(json.dumps(d, indent=1))
    else:
        print(f"machine: {line(d)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
