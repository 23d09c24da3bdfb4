"""Straight-line programs as Python functions, with the parameters bound once.

The numeric layer runs the same :class:`~anadyn.symbolic.program.Program` the backends print
(:func:`anadyn.symbolic.program.build`: the definitions its outputs need, common subexpressions
eliminated), printed by the backends' printer (:mod:`anadyn.codegen.printer`).  What it adds is
how the function is called inside a simulation loop:

* the parameter vector p is bound once, in a closure: ``make(p)`` reads the parameters and
  computes every assignment that depends on parameters only, and returns the function of the
  remaining inputs;
* a **scalar** variant works on sequences of Python floats (``math``), the fastest for one
  state (e.g. inside an ODE solver), and returns a list (row-major);
* a **batch** variant works on NumPy arrays whose last axis is the input index (any leading
  batch shape) and returns an array of shape ``batch + prog.shape``;
* ``positive``: expressions that must be > 0 (the pivots D_j of H = L D Lᵀ): the scalar
  variant raises :class:`NotPositiveDefinite` as soon as one is not, the batch variant returns
  NaN for those states.
"""
from __future__ import annotations

import keyword
from typing import Mapping, Sequence

import numpy as np
import symengine as se

from anadyn.codegen.printer import NumpyPrinter, Printer
from anadyn.errors import InputError

__all__ = ["compile_program", "program_source", "parameter_vector", "NotPositiveDefinite"]


class NotPositiveDefinite(InputError):
    """A pivot D_j of H = L D Lᵀ is not positive: H(q) is not positive definite at that state."""


class MathPrinter(Printer):
    """The printer of the scalar variant: the functions of :mod:`math` on Python floats."""

    funcs = {k: f"math.{v}" for k, v in Printer.funcs.items()}
    pi = "math.pi"

    def print(self, e) -> str:
        """As :meth:`Printer.print`, with sign x (Coulomb friction) as
        ``(float(x > 0.0) - float(x < 0.0))``: math has no sign."""
        if e.is_Function and type(e).__name__ == "sign":
            x = self.print(e.args[0])
            return f"(float(({x}) > 0.0) - float(({x}) < 0.0))"
        return super().print(e)


def parameter_vector(dyn, values: Mapping[str, float] | None) -> np.ndarray:
    """p: the values of ``dyn.params`` in order (model defaults overridden by ``values``)."""
    vals = dyn.model.parameter_values(values)
    return np.array([vals[str(s)] for s in dyn.params], dtype=float)


def program_source(prog, *, batch: bool = False, positive: Sequence = ()) -> str:
    """Python source defining ``make(p)``, which returns the function ``prog.name(*inputs)``
    (see the module docstring)."""
    pr = NumpyPrinter() if batch else MathPrinter()
    names = {str(x) for x, _, _ in prog.reads} | {str(x) for x, _ in prog.assignments}
    pr.avoid({"np", "math", "p", "out", "make", "ok", *prog.inputs, prog.name, *keyword.kwlist},
             names)
    params = {x for x, a, _ in prog.reads if a == "p"}
    hoisted = set(params)           # computed in make(p): parameters and what needs only them
    for x, e in prog.assignments:
        if e.free_symbols <= hoisted:
            hoisted.add(x)
    checks = [se.sympify(c) for c in positive]
    for c in checks:
        if not c.free_symbols and not float(c) > 0:
            raise NotPositiveDefinite(f"the inertia matrix is not positive definite (pivot {c})")
    checks = [c for c in checks if c.free_symbols]
    known: set = set()
    placed: set = set()

    def checks_now(indent):
        """The scalar checks whose symbols are all computed now (each placed once)."""
        out = []
        for i, c in enumerate(checks):
            if i not in placed and c.free_symbols <= known:
                placed.add(i)
                out.append(f"{indent}if not {pr(c)} > 0.0:")
                out.append(f"{indent}    raise NotPositiveDefinite('the inertia matrix is not "
                           f"positive definite (pivot {c} = %g)' % ({pr(c)},))")
        return out if not batch else []

    lines = ["import math", "import numpy as np", "", "", "def make(p):"]
    for x, a, i in prog.reads:
        if a == "p":
            lines.append(f"    {pr(x)} = float(p[{i}])")
            known.add(x)
    lines += checks_now("    ")
    for x, e in prog.assignments:
        if x in hoisted:
            lines.append(f"    {pr(x)} = {pr(e)}")
            known.add(x)
            lines += checks_now("    ")
    lines += ["", f"    def {prog.name}({', '.join(prog.inputs)}):"]
    body = []
    for a in prog.inputs:
        reads = {i: x for x, b, i in prog.reads if b == a}
        if not reads:
            continue
        index = "..., " if batch else ""
        body += [f"{pr(x)} = {a}[{index}{i}]" for i, x in sorted(reads.items())]
        known.update(reads.values())
        body += checks_now("")
    for x, e in prog.assignments:
        if x not in hoisted:
            body.append(f"{pr(x)} = {pr(e)}")
            known.add(x)
            body += checks_now("")
    outs = list(prog.outputs)
    if batch:
        size = len(outs)
        body.append(f"out = np.zeros(np.shape({prog.inputs[0]})[:-1] + ({size},))")
        body += [f"out[..., {k}] = {pr(e)}" for k, e in enumerate(outs) if e != 0]
        if checks:
            body.append("ok = " + " & ".join(f"({pr(c)} > 0.0)" for c in checks))
            body.append("out[~np.broadcast_to(ok, out.shape[:-1])] = np.nan")
        body.append(f"return out.reshape(out.shape[:-1] + {tuple(prog.shape)!r})")
    else:
        if len(placed) != len(checks):
            raise ValueError("program_source: a positivity check refers to symbols the "
                             "program does not compute")
        body.append(f"return [{', '.join(pr(e) if e != 0 else '0.0' for e in outs)}]")
    lines += ["        " + b for b in body]
    lines.append(f"    return {prog.name}")
    return "\n".join(lines) + "\n"


def compile_program(prog, p, *, batch: bool = False, positive: Sequence = ()):
    """The function of ``prog`` with the parameter vector ``p`` bound (module docstring)."""
    src = program_source(prog, batch=batch, positive=positive)
    ns: dict = {"NotPositiveDefinite": NotPositiveDefinite}
    exec(compile(src, f"<anadyn {prog.name}{' batch' if batch else ''}>", "exec"), ns)
    fn = ns["make"](np.asarray(p, dtype=float))
    fn.source = src
    return fn
