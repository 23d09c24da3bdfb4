"""The JAX backend: a module of pure ``jax.numpy`` functions that ``jit``, ``vmap`` and ``grad``.

Printer (:class:`JaxPrinter`) + template (``templates/jax_module.j2``), as every backend.
Each program (:mod:`anadyn.symbolic.program`) becomes a module-level function of one state:

    tau(q, dq, ddq[, p]) -> (N,)       τ = H(q) q̈ + h(q, q̇) + G(q) (+ F(q̇))
    H(q[, p]) -> (N, N)                the inertia matrix, H[i, j] = H_ij
    h(q, dq[, p]) -> (N,),  G(q[, p]) -> (N,)
    fd(q, dq, Q[, p]) -> (N,)          q̈ = H⁻¹(Q − h − G (− F))
    fk(q[, p]), jacobian(q[, p])       (where the derivation has them)

``p`` (the vector of the model's symbolic parameters) is the last argument, defaulting to
``P_DEFAULT`` when the model gives every parameter a value, and absent for a model without
parameters.  The bodies are straight-line: reads, scalar assignments and one ``jnp.stack`` (no
in-place writes), so ``jax.jit``, ``jax.vmap`` (batches) and ``jax.grad``/``jax.jacobian`` apply.
The module switches JAX to 64-bit floats (``jax_enable_x64``) when imported and imports nothing
but JAX.
"""
from __future__ import annotations

import keyword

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
        pr.avoid({"jax", "jnp", "p", "out", "P_DEFAULT", "N", "PARAMS", *prog.inputs,
                  prog.name, *keyword.kwlist}, names)
        body = [f"{a} = jnp.asarray({a}, dtype=jnp.float64)" for a in prog.inputs]
        if n_p:
            body.append("p = jnp.asarray(p, dtype=jnp.float64)")
        body += [f"{pr(x)} = {a}[{i}]" for x, a, i in prog.reads]
        body += [f"{pr(x)} = {pr(e)}" for x, e in prog.assignments]
        outs = [pr(e) if e != 0 else "0.0" for e in prog.outputs]
        body.append("out = jnp.stack([")
        body += [f"    {o}," for o in outs]
        body.append("])" if len(prog.shape) == 1 else f"]).reshape({tuple(prog.shape)!r})")
        body.append("return out")
        functions.append(dict(name=prog.name, args=", ".join(list(prog.inputs) + p_arg),
                              shape=tuple(prog.shape), doc=prog.doc, body=body))
    return render_template("jax_module.j2", functions=functions, **ctx)
