"""The CasADi backend: a module of ``casadi.Function`` objects, for optimal control.

Printer (:class:`CasadiPrinter`) + template (``templates/casadi_module.j2``), as every backend.
Each program (:mod:`anadyn.symbolic.program`) becomes a module-level SX function of the same
name, ready for CasADi's Opti, ``nlpsol`` or acados:

    tau(q, dq, ddq[, p]) -> tau        τ = H(q) q̈ + h(q, q̇) + G(q) (+ F(q̇))
    H(q[, p]) -> H                     the N×N inertia matrix, H[i, j] = H_ij
    h(q, dq[, p]) -> h,  G(q[, p]) -> G
    fd(q, dq, Q[, p]) -> ddq           q̈ = H⁻¹(Q − h − G (− F))
    fk(q[, p]) -> T,  jacobian(q[, p]) -> J   (where the derivation has them)

and any other program asked for by name; one of several outputs (``tau_derivatives``,
``fd_derivatives``, ``fk_jacobian``) has one output per part, named after it.

Inputs are column vectors (``N``×1, ``p`` of len(PARAMS)); ``p`` is the last input, present
only when the model keeps symbolic parameters.  Matrix outputs are built element by element
(``out[i, j] = …``), so CasADi's column-major storage never transposes them.  The module
imports nothing but CasADi.
"""
from __future__ import annotations

import keyword
import math

from anadyn.codegen import framework
from anadyn.codegen.printer import Printer
from anadyn.codegen.template import render as render_template

# the name of each function's output (CasADi names both inputs and outputs)
OUT_NAME = {"fd": "ddq", "fk": "T", "jacobian": "J"}


class CasadiPrinter(Printer):
    """The printer of the CasADi backend: ``ca.sin``, …, ``ca.pi``; sign x (Coulomb friction)
    as ``ca.sign`` (+1, −1, and 0 at x = 0), |x| as ``ca.fabs``."""

    funcs = {**{k: f"ca.{v}" for k, v in {**Printer.funcs, "sign": "sign"}.items()},
             "abs": "ca.fabs"}
    pi = "ca.pi"


def render(dyn, programs=None, *, title: str, p_default=None) -> str:
    """Python source of a module with one module-level ``casadi.Function`` per program:
    ``programs`` (names or programs) or the derivation's tau, H, h, G, fd, fk, jacobian (those
    it has); ``p_default``: the default parameter vector, exported as ``P_DEFAULT``."""
    pr = CasadiPrinter()
    programs = framework.select(dyn, programs)
    ctx = framework.context(dyn, programs, title=title, p_default=p_default)
    n_p = ctx["n_params"]
    functions = []
    for prog in programs:
        out = OUT_NAME.get(prog.name, prog.name)
        args = list(prog.inputs) + (["p"] if n_p else [])
        names = {str(x) for x, _, _ in prog.reads} | {str(x) for x, _ in prog.assignments}
        pr.avoid({"ca", "p", "out", "P_DEFAULT", "N", "PARAMS", *prog.inputs, prog.name,
                  f"_{prog.name}", *(pname for pname, _ in prog.parts), *keyword.kwlist}, names)
        body = [f'{a} = ca.SX.sym("{a}", {ctx["N"]})' for a in prog.inputs]
        if n_p:
            body.append(f'p = ca.SX.sym("p", {n_p})')
        body += [f"{pr(x)} = {a}[{i}]" for x, a, i in prog.reads]
        body += [f"{pr(x)} = {pr(e)}" for x, e in prog.assignments]
        parts = prog.out_parts
        variables = ["out"] if len(parts) == 1 else [pname for pname, _, _ in parts]
        out_names = [out] if len(parts) == 1 else variables
        for var, (_, shape, first) in zip(variables, parts):
            body.append(f"{var} = ca.SX.zeros({', '.join(map(str, _shape2(shape)))})")
            body += [f"{var}[{framework.index(idx, shape)}] = {pr(e)}"
                     for idx, e in enumerate(prog.outputs[first:first + math.prod(shape)])
                     if e != 0]
        body.append(f'return ca.Function("{prog.name}", [{", ".join(args)}], '
                    f'[{", ".join(variables)}], {args!r}, {out_names!r})'.replace("'", '"'))
        returns = ", ".join(f"{o}, shape {tuple(sh)!r}" for o, (_, sh, _) in zip(out_names, parts))
        functions.append(dict(name=prog.name, signature=f"{prog.name}({', '.join(args)}) -> "
                              f"{returns}", doc=prog.doc, body=body))
    return render_template("casadi_module.j2", functions=functions, **ctx)


def _shape2(shape) -> tuple:
    """A CasADi matrix shape: an N-vector is an N×1 column."""
    return (shape[0], 1) if len(shape) == 1 else tuple(shape)
