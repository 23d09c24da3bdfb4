"""The JAX backend: a module of pure ``jax.numpy`` functions that ``jit``, ``vmap`` and ``grad``.

Printer (:class:`JaxPrinter`) + template (``templates/jax_module.j2``), as every backend.
Each program (:mod:`anadyn.symbolic.program`) becomes a module-level function of one state:

    tau(q, dq, ddq[, p]) -> (N,)       τ = H(q) q̈ + h(q, q̇) + G(q) (+ F(q̇))
    H(q[, p]) -> (N, N)                the inertia matrix, H[i, j] = H_ij
    h(q, dq[, p]) -> (N,),  G(q[, p]) -> (N,)
    fd(q, dq, Q[, p]) -> (N,)          q̈ = H⁻¹(Q − h − G (− F))
    fk(q[, p]), jacobian(q[, p])       (where the derivation has them)

and any other program asked for by name; one of several outputs (``tau_derivatives``,
``fd_derivatives``, ``fk_jacobian``) returns the tuple of its parts.

``p`` (the vector of the model's symbolic parameters) is the last argument, defaulting to
``P_DEFAULT`` when the model gives every parameter a value, and absent for a model without
parameters.  The bodies are straight-line: the inputs' elements read by ``_split``, scalar
assignments, and the outputs put in place by ``_assemble`` (no in-place writes), so ``jax.jit``,
``jax.vmap`` (batches) and ``jax.grad``/``jax.jacobian`` apply.  The module switches JAX to
64-bit floats (``jax_enable_x64``) when imported and imports nothing but JAX.

``_assemble`` (in the template) writes the output array as a chain of selects on the element
index, ``out = where(k == i, y_i, out)``, a matrix as the selects of its rows, not as
``jnp.stack``: XLA:CPU's fusion emitters (JAX 0.10) evaluate the shared graph again for every
operand of a concatenate fused with it, so a stacked Panda τ under ``jit(vmap(...))`` took
10.6 µs per state, and with the selects it takes 34 ns (``bench/jax_batch_bench.py``).  A
select, unlike a sum of one-hot products, leaves a non-finite element where it is.  For the
same reason ``_split`` (a ``jax.custom_jvp``) reads a vector's elements by slices, and their
tangents by masked sums, Σ_k [k = i] ẋ_k: reverse mode transposes those into a sum of masked
vectors, where it transposed the slices into a sum of pads (``jax.jacrev`` of the Panda's τ
under ``vmap``: 37 µs per state with slices, 1.0 µs with the masked sums).
"""
from __future__ import annotations

import keyword
import math

from anadyn.codegen import framework
from anadyn.codegen.printer import Printer
from anadyn.codegen.template import render as render_template


class JaxPrinter(Printer):
    """The printer of the JAX backend: ``jnp.sin``, …, ``jnp.pi``; sign x (Coulomb friction) as
    ``jnp.sign`` (+1, −1, and 0 at x = 0; derivative 0)."""

    funcs = {k: f"jnp.{v}" for k, v in {**Printer.funcs, "sign": "sign", "abs": "abs"}.items()}
    pi = "jnp.pi"


def render(dyn, programs=None, *, title: str, p_default=None) -> str:
    """Python source of a module with one ``jax.numpy`` function per program: ``programs``
    (names or programs) or the derivation's tau, H, h, G, fd, fk, jacobian (those it has);
    ``p_default``: the default parameter vector, exported as ``P_DEFAULT``."""
    pr = JaxPrinter()
    programs = framework.select(dyn, programs)
    ctx = framework.context(dyn, programs, title=title, p_default=p_default)
    n_p = ctx["n_params"]
    p_arg = ([] if not n_p else ["p"] if ctx["p_default"] is None else ["p=P_DEFAULT"])
    functions = []
    for prog in programs:
        names = {str(x) for x, _, _ in prog.reads} | {str(x) for x, _ in prog.assignments}
        pr.avoid({"jax", "jnp", "p", "_assemble", "_row", "_split", "_split_jvp", "P_DEFAULT", "N",
                  "PARAMS", *prog.inputs, *(f"_{a}" for a in (*prog.inputs, "p")), prog.name,
                  *(pname for pname, _ in prog.parts), *keyword.kwlist}, names)
        body = [f"{a} = jnp.asarray({a}, dtype=jnp.float64)" for a in prog.inputs]
        if n_p:
            body.append("p = jnp.asarray(p, dtype=jnp.float64)")
        split = []
        for x, a, i in prog.reads:
            if a not in split:
                split.append(a)
                body.append(f"_{a} = _split({a})")
            body.append(f"{pr(x)} = _{a}[{i}]")
        body += [f"{pr(x)} = {pr(e)}" for x, e in prog.assignments]
        outs = [pr(e) if e != 0 else "0.0" for e in prog.outputs]
        parts = prog.out_parts
        for pname, shape, first in parts:
            size = math.prod(shape)
            body.append(f"{'return' if len(parts) == 1 else pname + ' ='} "
                        f"_assemble({tuple(shape)!r}, [")
            body += [f"    {o}," for o in outs[first:first + size]]
            body.append("])")
        if len(parts) > 1:
            body.append(f"return {', '.join(pname for pname, _, _ in parts)}")
        returns = (f"shape {tuple(prog.shape)!r}" if len(parts) == 1 else
                   "(" + ", ".join(f"{pname} {tuple(sh)!r}" for pname, sh, _ in parts) + ")")
        functions.append(dict(name=prog.name, args=", ".join(list(prog.inputs) + p_arg),
                              returns=returns, doc=prog.doc, body=body))
    return render_template("jax_module.j2", functions=functions, **ctx)
