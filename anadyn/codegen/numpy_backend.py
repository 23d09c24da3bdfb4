"""The NumPy backend: a standalone module of straight-line, batch-vectorised functions.

Printer (:class:`~anadyn.codegen.printer.NumpyPrinter`) + template
(``templates/numpy_module.j2``), as every backend.

Every function takes arrays whose last axis is the joint (or parameter) index and any leading
batch shape, runs its :class:`~anadyn.symbolic.program.Program` (each definition computed once)
and returns an array of shape ``batch + out_shape``.  The module imports nothing but NumPy.
"""
from __future__ import annotations

import keyword

import numpy as np

from anadyn.codegen.printer import NumpyPrinter
from anadyn.symbolic.program import build
from anadyn.codegen.template import render as render_template

def render(dyn, functions=None, *, title: str, p_default=None, programs=None) -> str:
    """Python source of a module defining the derivation's programs (every standard function,
    each the cheapest program the derivation chose), or ``programs``, or the programs of
    ``functions`` (:class:`~anadyn.dynamics.functions.Function`, e.g. the extras)."""
    pr = NumpyPrinter()
    model = dyn.model
    params = [str(s) for s in dyn.params]
    if programs is None:
        programs = dyn.programs if functions is None else [build(dyn, f) for f in functions]
    ops = "; ".join(f"{p.name} {o.mul}/{o.add}/{o.div}/{o.trig}/{o.call}"
                    for p in programs for o in [p.ops])
    functions = []
    for prog in programs:
        names = {str(x) for x, _, _ in prog.reads} | {str(x) for x, _ in prog.assignments}
        pr.avoid({"np", "p", "out", "P_DEFAULT", "N", "PARAMS", *prog.inputs, prog.name,
                  *(pname for pname, _ in prog.parts),
                  *keyword.kwlist}, names)
        body = [f"{a} = np.asarray({a}, dtype=float)" for a in prog.inputs]
        body.append("p = np.asarray(p, dtype=float)")
        body += [f"{pr(x)} = {a}[..., {i}]" for x, a, i in prog.reads]
        body += [f"{pr(x)} = {pr(e)}" for x, e in prog.assignments]
        batch = f"np.shape({prog.inputs[0]})[:-1]"
        parts = prog.out_parts
        for pname, shape, first in parts:
            out = "out" if len(parts) == 1 else pname
            body.append(f"{out} = np.zeros({batch} + {tuple(shape)!r})")
            size = int(np.prod(shape))
            body += [f"{out}[..., {_index(idx, shape)}] = {pr(e)}"
                     for idx, e in enumerate(prog.outputs[first:first + size]) if e != 0]
        body.append("return out" if len(parts) == 1
                    else f"return {', '.join(pname for pname, _, _ in parts)}")
        functions.append(dict(name=prog.name, args=", ".join(prog.inputs) + ", p=P_DEFAULT",
                              doc=prog.doc, body=body))
    joints = ", ".join(f"{b.joint.name or 'j%d' % (i + 1)} ({b.joint.type.name})"
                       for i, b in enumerate(model.bodies))
    p_default = [float(x) for x in p_default] if p_default is not None else []
    return render_template("numpy_module.j2",
        title=title, source=_source(model), N=model.N, joints=joints,
        params=", ".join(params) or "none", param_tuple=repr(tuple(params)),
        p_default=repr(p_default), ops=ops, functions=functions)


def _source(model) -> str:
    """The description a file was generated from, without the machine's folders."""
    from pathlib import Path

    return Path(model.source).name if model.source and "/" in model.source else model.source


def _index(idx, shape):
    if len(shape) == 1:
        return str(idx)
    r, c = divmod(idx, shape[1])
    return f"{r}, {c}"


def load_module(source: str, name: str = "anadyn_generated"):
    """Execute generated source as a fresh module object (the source is anadyn's own output)."""
    import types

    mod = types.ModuleType(name)
    exec(compile(source, f"<{name}>", "exec"), mod.__dict__)
    return mod
