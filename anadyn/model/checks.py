"""Physical realisability of a model: positive masses, inertia tensors a rigid body can have, and
armatures and friction coefficients that are zero or positive.

A tensor about the mass centre is realisable when it is symmetric, its principal moments are
≥ 0 and each is at most the sum of the other two (the triangle inequalities).  The tensor about
the mass centre comes from the stored one about the pole by the parallel-axis theorem,
I_C = I_O − (|f|²E − f fᵀ)/m (:attr:`anadyn.model.model.Body.inertia_com`).  Every reader runs
:func:`check_physical` on the model it builds; the command line runs it again with the
``--param`` values.

A file may exempt named bodies from the inertia test with an explicit top-level opt-in
``unrealisable: {bodies: [3], reason: "..."}`` (``Model.unrealisable``), for published
parameter sets that no rigid body has (the PUMA 560's link 3); each such body must really fail
the test, and loading it warns once on stderr (:class:`UnrealisableInertiaWarning`).
"""
from __future__ import annotations

from typing import Mapping

import warnings

import numpy as np
import symengine as se

from anadyn.errors import InputError
from anadyn.model.expr import is_numeric, to_float
from anadyn.model.model import Model


def realisable(tensor: np.ndarray, rtol: float = 1e-9) -> str | None:
    """None if a rigid body can have ``tensor`` as its inertia about its mass centre, else why.

    Condition: symmetric, principal moments ≥ 0 and each at most the sum of the other two.
    """
    t = np.asarray(tensor, dtype=float)
    if not np.all(np.isfinite(t)):
        return "it is not finite"
    scale = float(np.max(np.abs(t))) if t.size else 0.0
    tol = rtol * scale + 1e-300
    if np.max(np.abs(t - t.T)) > tol:
        return "it is not symmetric"
    lam = np.linalg.eigvalsh(t)
    shown = ", ".join(f"{x:.6g}" for x in lam)
    if lam[0] < -tol:
        return f"it is not positive semidefinite (principal moments {shown})"
    a, b, c = lam
    if a + b < c - tol:
        return (f"its principal moments ({shown}) violate the triangle inequality "
                f"{a:.6g} + {b:.6g} >= {c:.6g}")
    return None


class UnrealisableInertiaWarning(UserWarning):
    """A body's inertia is one no rigid body can have, allowed by the file's ``unrealisable``."""


def check_physical(model: Model, values: Mapping[str, float] | None = None) -> None:
    """Check every body's mass and inertia wherever they are numeric after substituting
    ``model.defaults`` overridden by ``values``; raise InputError (naming the source, the body
    and the field ``mass`` or ``inertia``) for the first impossible one.  A body listed in
    ``model.unrealisable`` must fail the inertia test (else InputError on ``unrealisable``) and
    is let through with an :class:`UnrealisableInertiaWarning`.
    """
    vals = dict(model.defaults)
    vals.update(values or {})
    sub = {se.Symbol(k): se.Float(float(v)) for k, v in vals.items()}
    for i, body in enumerate(model.bodies, start=1):
        def error(message: str, field: str) -> InputError:
            return InputError(message, source=model.source, body=i, body_name=body.name,
                              field=field)

        j = body.joint
        for field, e in (("joint.armature", j.armature), ("joint.friction.viscous", j.viscous),
                         ("joint.friction.coulomb", j.coulomb[0]),
                         ("joint.friction.coulomb", j.coulomb[1])):
            e = se.sympify(e)
            x = e.subs(sub) if sub and e.free_symbols else e
            if is_numeric(x) and to_float(x) < 0:
                used = ", ".join(f"{s} = {vals[str(s)]:g}" for s in sorted(e.free_symbols, key=str))
                raise error(f"must be zero or positive, found {to_float(x):g}"
                            + (f" (with {used})" if used else ""), field)
        m = body.mass.subs(sub) if sub else body.mass
        used = sorted(str(s) for s in body.mass.free_symbols)
        if not is_numeric(m):
            continue
        x = to_float(m)
        if not x > 0:
            via = f" (with {', '.join(f'{s} = {vals[s]:g}' for s in used)})" if used else ""
            raise error(f"the mass must be positive, found {x:g}{via}", "mass")
        ic = body.inertia_com
        syms = set()
        for row in ic:
            for e in row:
                syms |= e.free_symbols
        if any(str(s) not in vals for s in syms):
            continue
        num = np.array([[to_float(e.subs(sub)) if sub else to_float(e) for e in row]
                        for row in ic])
        why = realisable(num)
        if i in model.unrealisable:
            if not why:
                raise error("is listed under 'unrealisable' but its inertia is one a rigid body "
                            "can have: remove it from the list", "unrealisable")
            warnings.warn(f"{model.source}: body {i} ({body.name}): no rigid body has this "
                          f"inertia ({why}); allowed by the file's 'unrealisable': "
                          f"{model.unrealisable_reason}", UnrealisableInertiaWarning)
            continue
        if why:
            via = (" with the values " + ", ".join(f"{s} = {vals[str(s)]:g}" for s in
                                                  sorted(syms, key=str))) if syms else ""
            raise error("no rigid body has this inertia: about the mass centre "
                        f"(I_C = I_O - m(|d|^2 E - d d^T)){via}, {why}", "inertia")
