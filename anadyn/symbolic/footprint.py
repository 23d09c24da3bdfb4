"""How much machine code a straight-line program becomes, estimated before it is printed.

A generated function runs once through per call, so its machine code is read from the
instruction cache on every call.  Where it fits (32 KiB of L1 instruction cache per core on
AMD Zen 2–5 and on most Intel cores), the fewest operations run fastest; where it does not, each
call streams its code from L2 and takes a time that follows its bytes.  Measured on a Zen 5
(GCC 12, ``-O3 -march=native``, 2026-12-23), the candidate ∂τ programs of the Panda: compiled
with contraction into FMAs (GNU C), the one of fewest operations (2048/1705 mul/add, 32.6 KB)
ran in 290 or 490 ns as its start moved by 16 bytes, an adjoint of the recursion (2258/1872,
29.3 KB) in 323 ns at each of eight placements; compiled as ISO C99 (``-std=c99``, which in
GCC turns the contraction off) before the C backend wrote its fused multiply–adds out
(``ANADYN_FMA``), every candidate exceeded the cache and the times followed the bytes: 36.9,
41.2, 44.7, 46.6 KB in 550, 625, 680, 705 ns.

:func:`footprint` estimates the code of a program as the C backend prints it: its statements in
the order of :func:`~anadyn.symbolic.schedule.schedule`, the values live between them held in
REGISTERS vector registers and the rest spilled, the register of the value read furthest ahead
given up first (Belady's rule: a value is stored when first given up, loaded again when read
while not held; inputs are loaded from their arrays).  The bytes are then

    bytes ≈ BYTES_PER_OPERATION · (multiplications + additions + divisions)
            + BYTES_PER_ACCESS · (loads + stores) + BYTES_FIXED,

the three constants fitted by least squares to the ISO C99 build (``-std=c99 -O3
-march=skylake-avx512``, GCC 12, 32 registers, the products and sums fused as the C backend
writes them) of the 25 candidate ∂τ programs of the Panda, iiwa, PUMA 560, UR5, random6 and
random6-aligned (2026-12-24): 2.3 % error r.m.s., 3.8 % at most, and the same against the
build for this Zen 5 (``-march=native``: 2.2 %, 4.2 %).  BYTES_FIXED is mostly the sine/cosine
routine inlined into the function.  (Fitted to the unfused code before, without it, the
estimate was 3 % r.m.s. and 8 % at most off.)  :func:`fits`: the estimate within L1I_BUDGET,
the cache less what the caller's loop takes.

:func:`cost` estimates the time of a program that fits the cache, for a target of a given
register file: x86 without AVX-512 has 16 vector registers (``-O2`` with no ``-march``,
``-march=x86-64-v3``, Zen 1–3, Intel's client cores), AVX-512 and AArch64 have 32.  Measured on a
Zen 5 (GCC 12, 2026-12-24) over the 25 candidate ∂τ programs of the PUMA 560, UR5, iiwa,
random6 and random6-aligned, each robot's candidates against each other, the time follows

    32 registers (``-march=native``):  operations                        (2.1 % r.m.s.)
    16 registers (``-march=znver1``):  operations + 1.15 · (loads + stores) (2.6 % r.m.s.)

— spills cost nothing measurable where there are 32 registers (few are needed, and the core
renames the stack), and about one operation each where there are 16.  :func:`cost` is
operations + loads + stores at the given number of registers.
"""
from __future__ import annotations

from dataclasses import dataclass

from anadyn.symbolic.program import Program
from anadyn.symbolic.schedule import schedule

REGISTERS = 32
#: the vector registers of x86 without AVX-512 (SSE2, AVX, AVX2)
NARROW_REGISTERS = 16
BYTES_PER_OPERATION = 4.7
BYTES_PER_ACCESS = 7.7
BYTES_FIXED = 1900
#: 32 KiB of L1 instruction cache less 2 KiB for the caller's loop and what else it runs
L1I_BUDGET = 30 * 1024


@dataclass(frozen=True)
class Footprint:
    """The estimate of :func:`footprint`: arithmetic operations, and the loads and stores of
    values that do not stay in registers."""

    operations: int
    loads: int
    stores: int

    @property
    def code_bytes(self) -> int:
        """The estimated bytes of machine code (module docstring)."""
        return round(BYTES_PER_OPERATION * self.operations
                     + BYTES_PER_ACCESS * (self.loads + self.stores) + BYTES_FIXED)


def statements(prog: Program) -> tuple[list, list]:
    """(defines, reads) of the statements the C backend schedules: every assignment but the
    sines and cosines (computed together before the rest, read from memory like the inputs),
    then one store (``None``) per output; reads in name order."""
    defines, reads = [], []
    for s, e in prog.assignments:
        if e.is_Function and type(e).__name__.lower() in ("sin", "cos"):
            continue
        defines.append(s)
        reads.append(sorted(e.free_symbols, key=str))
    for e in prog.outputs:
        defines.append(None)
        reads.append(sorted(e.free_symbols, key=str))
    return defines, reads


def spills(defines, reads, order, registers: int = REGISTERS) -> tuple[int, int]:
    """(loads, stores) of the statements in ``order`` with ``registers`` registers: before a
    statement its operands are brought into registers (a load for an input, or for a value
    given up before), after it the operands read for the last time are freed and its value
    takes a register; where none is free, the value read furthest ahead is given up (stored
    the first time)."""
    index = {d: i for i, d in enumerate(defines) if d is not None}
    uses: dict = {}
    for pos, i in enumerate(order):
        for x in reads[i]:
            uses.setdefault(x, []).append(pos)
    at = dict.fromkeys(uses, 0)

    def next_use(x, pos: int) -> int:
        """The first position after ``pos`` that reads x (a large number for none)."""
        u, k = uses.get(x, ()), at.get(x, 0)
        while k < len(u) and u[k] <= pos:
            k += 1
        at[x] = k
        return u[k] if k < len(u) else 1 << 60

    held: dict = {}                       # values in registers (insertion order: ties)
    stored: set = set()
    loads = stores = 0

    def give_up(pos: int, keep) -> None:
        nonlocal stores
        far, victim = -1, None
        for x in held:
            if x not in keep:
                n = next_use(x, pos)
                if n > far:
                    far, victim = n, x
        if victim is None:                # every register holds an operand of this statement
            return
        if victim in index and victim not in stored:
            stores += 1
            stored.add(victim)
        del held[victim]

    for pos, i in enumerate(order):
        ops = reads[i]
        keep = set(ops)
        for x in ops:
            if x not in held:
                if len(held) >= registers:
                    give_up(pos, keep)
                held[x] = True
                if x in stored or x not in index:
                    loads += 1
        for x in ops:
            if next_use(x, pos) == 1 << 60:
                held.pop(x, None)
        d = defines[i]
        if d is not None and d in uses:
            if len(held) >= registers:
                give_up(pos, set())
            held[d] = True
    return loads, stores


def footprint(prog: Program, registers: int = REGISTERS) -> Footprint:
    """The estimated machine code of ``prog`` as printed (module docstring)."""
    defines, reads = statements(prog)
    loads, stores = spills(defines, reads, schedule(defines, reads), registers)
    o = prog.ops
    return Footprint(o.mul + o.add + o.div, loads, stores)


def cost(prog: Program, registers: int = NARROW_REGISTERS) -> int:
    """Operations + loads + stores of ``prog`` as printed, with ``registers`` registers: what
    its time follows with 16 (module docstring)."""
    f = footprint(prog, registers)
    return f.operations + f.loads + f.stores


def fits(prog: Program) -> bool:
    """Whether the estimated machine code of ``prog`` fits L1I_BUDGET."""
    return footprint(prog).code_bytes <= L1I_BUDGET


__all__ = ["Footprint", "footprint", "fits", "cost", "spills", "statements", "REGISTERS",
           "NARROW_REGISTERS", "L1I_BUDGET", "BYTES_PER_OPERATION", "BYTES_PER_ACCESS",
           "BYTES_FIXED"]
