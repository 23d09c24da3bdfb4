"""What the framework backends (CasADi, JAX) share: which programs a module holds, and its
header.

Both print the derivation's straight-line programs (:mod:`anadyn.symbolic.program`) as
functions of one state whose arguments are the program's inputs (``q``, ``dq``, ``ddq``, ``Q``)
and, when the model keeps symbolic parameters, the parameter vector ``p`` last.
"""
from __future__ import annotations

# the programs a module holds by default, in this order, where the derivation has them
DEFAULT = ("tau", "H", "h", "G", "fd", "fk", "jacobian")


def select(dyn, programs=None) -> list:
    """The programs to print: ``programs`` (names or :class:`~anadyn.symbolic.program.Program`
    objects, in the given order), or every name of :data:`DEFAULT` that ``dyn.programs`` has."""
    if programs is None:
        have = {p.name for p in dyn.programs}
        return [dyn.program(n) for n in DEFAULT if n in have]
    return [dyn.program(p) if isinstance(p, str) else p for p in programs]


def context(dyn, programs, *, title: str, p_default=None) -> dict:
    """The template context common to both backends: title, source, joints, parameters, the
    defaults (``p_default``: a list of floats or None) and the operation counts."""
    from anadyn.codegen.numpy_backend import _source

    model = dyn.model
    params = [str(s) for s in dyn.params]
    joints = ", ".join(f"{b.joint.name or 'j%d' % (i + 1)} ({b.joint.type.name})"
                       for i, b in enumerate(model.bodies))
    ops = "; ".join(f"{p.name} {o.mul}/{o.add}/{o.div}/{o.trig}/{o.call}"
                    for p in programs for o in [p.ops])
    defaults = None
    if params and p_default is not None:
        defaults = repr(tuple(float(x) for x in p_default))
    return dict(title=title, source=_source(model), N=model.N, joints=joints,
                params=", ".join(params) or "none", param_tuple=repr(tuple(params)),
                n_params=len(params), p_default=defaults, ops=ops)


def index(idx: int, shape) -> str:
    """The subscript of flat (row-major) output ``idx`` of an output of ``shape``."""
    if len(shape) == 1:
        return str(idx)
    r, c = divmod(idx, shape[1])
    return f"{r}, {c}"
