"""Turning a chain described at q = 0 in base coordinates into a :class:`Model`.

The URDF and DH readers (:mod:`anadyn.model.io`) reduce their input to the same facts about
each body j, all at q = 0 and in base-frame components:

* the pole O_j: a point on joint j's axis (the joint origin);
* the unit axis a_j of joint j;
* the body's mass m_j, the position of its mass centre C_j and its inertia tensor about C_j.

:func:`model_from_poses` then writes the formal description's quantities, with every body frame
parallel to the base frame at q = 0 (so base components *are* body components at q = 0):

    offset_j       = O_j − O_{j−1}            (O_0 = base origin)
    d_j            = C_j − O_j,   first_moment_j = m_j d_j
    I_Oj           = I_Cj + m_j (|d_j|² E − d_j d_jᵀ)      (parallel-axis theorem)

The exact 3×3 algebra the readers compose their frames with is here too (:func:`matmul`,
:func:`matvec`, :func:`transpose`, :func:`compose`, :func:`rotate_tensor`).

Numbers stay exact where the input is: arithmetic is done in SymEngine on exact numbers, and a
float rotation within SNAP_TOL (1e-10) of a signed permutation — a multiple of 90° written to
ten or more digits, 1.5707963268 — is taken as that exact rotation.  A mass, length or inertia
that picked up floating-point arithmetic (a rotation by a generic angle) is rounded to 15
significant digits and stored as the rational it spells (:func:`clean`), so that the same input
always gives the same model and decimal input combined by a few float operations comes back as
the decimal (0.1 + 0.2 → 3/10).  Axes are exactly unit when exact; an axis turned by a generic
rotation stays a float unit vector (:func:`unit_axis`), so the equations of such a robot carry
floating-point direction cosines.
"""
from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping, Sequence

import numpy as np
import symengine as se

from anadyn.errors import InputError
from anadyn.model.checks import check_physical
from anadyn.model.expr import is_numeric, number
from anadyn.model.joints import JOINT_TYPES
from anadyn.model.model import Body, Joint, Model, inertia_about_pole

ZERO, ONE = se.Integer(0), se.Integer(1)
SNAP_TOL = 1e-10

# exact values a float axis component or rotation entry is snapped to
_NICE = [ZERO, ONE, -ONE, se.Rational(1, 2), se.Rational(-1, 2),
         se.sqrt(2) / 2, -se.sqrt(2) / 2, se.sqrt(3) / 2, -se.sqrt(3) / 2]
_NICE_F = [float(x) for x in _NICE]


@dataclass(frozen=True)
class PoseBody:
    """One body of a chain, at q = 0, in base-frame components (see the module docstring)."""

    name: str
    joint_name: str
    joint_type: str                 # "revolute" | "prismatic"
    origin: tuple                   # O_j
    axis: tuple                     # a_j (unit, or made unit by unit_axis)
    mass: se.Basic
    com: tuple                      # C_j
    inertia_com: tuple              # 3×3 tensor about C_j, base axes
    armature: se.Basic = ZERO       # the joint's drive (:class:`~anadyn.model.model.Joint`)
    viscous: se.Basic = ZERO
    coulomb: tuple = (ZERO, ZERO)   # (F_c+, F_c−)


def has_float(e) -> bool:
    """True when the SymEngine expression holds a floating-point number."""
    e = se.sympify(e)
    return bool(e.atoms(se.RealDouble)) if not isinstance(e, se.RealDouble) else True


def clean(e) -> se.Basic:
    """An exact number for a float-tainted numeric value: rounded to 15 significant digits."""
    e = se.sympify(e)
    if not has_float(e):
        return se.expand(e) if not e.is_Number else e
    if not is_numeric(e):
        return e
    x = float(e.evalf())
    if abs(x) < 1e-300:
        return ZERO
    return number(float(f"{x:.15g}"))


def snap_rotation(R) -> tuple | None:
    """The exact signed permutation matrix within SNAP_TOL of the float matrix R, or None."""
    R = np.asarray(R, dtype=float)
    S = np.rint(R)
    if np.max(np.abs(R - S)) > SNAP_TOL:
        return None
    if not np.all(np.isin(S, (-1.0, 0.0, 1.0))) or abs(abs(np.linalg.det(S)) - 1) > 1e-9:
        return None
    return tuple(tuple(se.Integer(int(v)) for v in row) for row in S)


def rotation_entries(R) -> tuple:
    """A 3×3 float rotation as SymEngine entries: exact when it snaps, else RealDouble."""
    exact = snap_rotation(R)
    if exact is not None:
        return exact
    R = np.asarray(R, dtype=float)
    return tuple(tuple(se.RealDouble(float(v)) for v in row) for row in R)


def snap_component(x: float):
    """The exact value among 0, ±1, ±1/2, ±√2/2, ±√3/2 within SNAP_TOL of ``x``, or None."""
    for v, f in zip(_NICE, _NICE_F):
        if abs(x - f) <= SNAP_TOL:
            return v
    return None


def unit_axis(v: Sequence, what: str = "axis") -> tuple:
    """A unit vector along ``v``, exactly unit.

    Exact input: divided by its exact length (unchanged when already unit).  Float-tainted input
    (an axis turned by a generic rotation): each component within SNAP_TOL of 0, ±1, ±1/2, ±√2/2,
    ±√3/2 is snapped when the snapped vector is exactly unit; otherwise the axis stays a
    floating-point unit vector (se.RealDouble).  An exactly-unit rational approximation would do
    no good here: its long numerators and denominators multiply through the chain of direction
    cosines into numbers of hundreds of digits, while the input is only known to double precision.
    """
    v = tuple(se.sympify(c) for c in v)
    if not any(has_float(c) for c in v):
        n2 = se.expand(sum((c * c for c in v), ZERO))
        if n2 == 0:
            raise ValueError(f"the {what} has zero length")
        if n2 == 1:
            return tuple(se.expand(c) for c in v)
        n = se.sqrt(n2)
        return tuple(se.expand(c / n) for c in v)
    f = np.array([float(se.sympify(c).evalf()) for c in v])
    n = float(np.linalg.norm(f))
    if not n > 1e-300:
        raise ValueError(f"the {what} has zero length")
    f = f / n
    snapped = [snap_component(x) for x in f]
    if all(s is not None for s in snapped):
        if se.expand(sum((s * s for s in snapped), ZERO)) == 1:
            return tuple(snapped)
    return tuple(se.RealDouble(float(x)) for x in f)


def matmul(A, B) -> tuple:
    """A B of 3×3 tuples, entries expanded."""
    return tuple(tuple(se.expand(sum((A[r][m] * B[m][c] for m in range(3)), ZERO))
                       for c in range(3)) for r in range(3))


def matvec(A, v) -> tuple:
    """A v, entries expanded."""
    return tuple(se.expand(sum((A[r][m] * v[m] for m in range(3)), ZERO)) for r in range(3))


def transpose(A) -> tuple:
    """Aᵀ."""
    return tuple(tuple(A[c][r] for c in range(3)) for r in range(3))


def compose(T1, T2) -> tuple:
    """(R1, p1)·(R2, p2) = (R1 R2, R1 p2 + p1): frame 2 given in frame 1, given in frame 0."""
    R1, p1 = T1
    R2, p2 = T2
    q = matvec(R1, p2)
    return matmul(R1, R2), tuple(se.expand(q[k] + p1[k]) for k in range(3))


def rotate_tensor(R, I) -> tuple:
    """R I Rᵀ, made exactly symmetric (the upper triangle is kept)."""
    M = matmul(matmul(R, I), transpose(R))
    return tuple(tuple(M[min(r, c)][max(r, c)] for c in range(3)) for r in range(3))


def model_from_poses(*, name: str, title: str, bodies: Sequence[PoseBody], gravity: Sequence,
                     defaults: Mapping[str, float] | None = None, source: str = "<model>",
                     check: bool = True, unrealisable: tuple[int, ...] = (),
                     unrealisable_reason: str = "", tip: tuple | None = None) -> Model:
    """The :class:`Model` of a chain given by :class:`PoseBody` records (module docstring).

    Float-tainted values are made exact by :func:`clean`, axes by :func:`unit_axis`.  With
    ``check`` the model goes through :func:`anadyn.model.checks.check_physical` (positive
    masses, realisable inertia tensors, except the ``unrealisable`` bodies a file lets through).
    ``tip``: the pose (R, p) of the tip frame at q = 0, base frame (the model's tool is then
    that frame relative to the last body's frame: offset p − O_N, rotation R); None: the last
    body's frame.
    """
    out = []
    prev = (ZERO, ZERO, ZERO)
    for i, b in enumerate(bodies, start=1):
        jt = JOINT_TYPES[b.joint_type]
        try:
            axis = unit_axis(b.axis)
        except ValueError as err:
            raise InputError(str(err), source=source, body=i, body_name=b.name,
                             field="joint.axis") from None
        origin = tuple(clean(c) for c in b.origin)
        com = tuple(clean(c) for c in b.com)
        mass = clean(b.mass)
        offset = tuple(se.expand(origin[k] - prev[k]) for k in range(3))
        d = tuple(se.expand(com[k] - origin[k]) for k in range(3))
        Ic = tuple(tuple(clean(b.inertia_com[min(r, c)][max(r, c)]) for c in range(3))
                   for r in range(3))
        Io = inertia_about_pole(Ic, mass, d)
        out.append(Body(name=b.name, joint=Joint(type=jt, axis=axis, name=b.joint_name,
                                                armature=b.armature, viscous=b.viscous,
                                                coulomb=tuple(b.coulomb)),
                        offset=offset, mass=mass,
                        first_moment=tuple(se.expand(mass * c) for c in d), inertia=Io))
        prev = origin
    model = Model(name=name, title=title, bodies=tuple(out),
                  gravity=tuple(clean(g) for g in gravity),
                  defaults=MappingProxyType(dict(defaults or {})), source=source,
                  unrealisable=tuple(unrealisable), unrealisable_reason=unrealisable_reason,
                  tool=_tool(tip, prev))
    if check:
        check_physical(model, {})
    return model


def _tool(tip, origin) -> tuple | None:
    """The model's tool of a tip frame (R, p) at q = 0 whose last pole is at ``origin``: None when
    it is the last body's frame itself."""
    if tip is None:
        return None
    R, p = tip
    offset = tuple(clean(se.expand(se.sympify(p[k]) - origin[k])) for k in range(3))
    R = tuple(tuple(clean(x) for x in row) for row in R)
    if all(x == 0 for x in offset) and all(R[r][c] == (ONE if r == c else ZERO)
                                            for r in range(3) for c in range(3)):
        return None
    return offset, R
