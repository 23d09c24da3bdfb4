"""Writing a :class:`~anadyn.model.model.Model` back out: the YAML formal description and URDF.

:func:`model_to_yaml` writes the formal description that :func:`anadyn.model.library.load_yaml`
reads back into the same model (exact numbers stay exact: a rational whose float does not spell
it is written as ``"p/q"``; expressions in the safe parser's syntax).  For a body whose mass and
first moment are numbers the inertia is written about the mass centre (``at: com``) — the
numbers a URDF or a data sheet shows; otherwise about the pole, as stored.

:func:`model_to_urdf` writes a URDF of the same chain, numbers only (parameters take the
model's defaults): link ``base_link`` is the base; joint j has the origin ``offset_j`` (no
rotation: link frames are parallel to the base frame at q = 0, with their origins at the poles),
the axis ``a_j`` and type ``revolute`` or ``prismatic``, each with the ``<limit>`` URDF requires
(the joint's own limits where the model has them, else wide ones: ±1000 rad or m, velocity
1e3; effort 1e6).  ``revolute``, not ``continuous``: a continuous joint has two configuration
variables in Pinocchio (cos q, sin q), so the chain would not have nq = N.  Link j's
``<inertial>`` holds the mass, the mass centre and the tensor about it (URDF's ixy… are the
tensor's entries).  URDF has
no gravity and no screw joint: the gravity vector is not written (a comment says what it was;
give it back with ``--gravity`` or ``load_urdf(..., gravity=...)``, whose default is ROS's
[0, 0, -9.81]), and a helical joint is an error.  A joint's drive is written as
``<dynamics damping="F_v" friction="F_c"/>`` (URDF's viscous and symmetric Coulomb friction; an
asymmetric Coulomb friction is an error) with the armature I_a as the attribute ``armature``
(anadyn's own: URDF has none, other readers ignore it).  Output is deterministic.
"""
from __future__ import annotations

import dataclasses
from fractions import Fraction
from xml.sax.saxutils import quoteattr

import symengine as se

from anadyn.errors import InputError
from anadyn.model.expr import is_numeric
from anadyn.model.model import Model

#: Joint limits written to URDF for a joint without limits of its own (URDF requires them):
#: ±LIMIT rad or m, VELOCITY rad/s or m/s.
LIMIT, EFFORT, VELOCITY = "1000", "1000000", "1000"

AXIS_NAMES = {(1, 0, 0): "x", (-1, 0, 0): "-x", (0, 1, 0): "y", (0, -1, 0): "-y",
              (0, 0, 1): "z", (0, 0, -1): "-z"}
_ZERO = se.Integer(0)


# --------------------------------------------------------------------------------------------
# values

def _is_rational(e) -> bool:
    return e.is_Rational or e.is_Integer


def yaml_value(e):
    """A value for YAML: an int, a float that reads back exactly, or an expression string."""
    e = se.sympify(e)
    if isinstance(e, se.RealDouble):
        return float(e)
    if e.is_Integer:
        return int(e)
    if e.is_Rational:
        f = Fraction(str(e))
        x = f.numerator / f.denominator
        if Fraction(repr(x)) == f:
            return x
        return f"{f.numerator}/{f.denominator}"
    if e.atoms(se.RealDouble):
        e = e.xreplace({a: _float_rational(a) for a in e.atoms(se.RealDouble)})
    return str(e)


def _float_rational(a):
    f = Fraction(repr(float(a)))
    return se.Integer(f.numerator) if f.denominator == 1 else se.Rational(f.numerator,
                                                                           f.denominator)


def _float_text(x: float) -> str:
    """A limit (a float) as text that reads back to the same number."""
    return repr(float(x))


def _scalar(e) -> str:
    """One value as YAML flow text."""
    v = yaml_value(e)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, int):
        return str(v)
    return _quote(v)


def _quote(s: str) -> str:
    return "'" + s.replace("'", "''") + "'"


def _vec(v) -> str:
    return "[" + ", ".join(_scalar(c) for c in v) + "]"


def _axis_text(a) -> str:
    key = tuple(int(c) if _is_rational(se.sympify(c)) and se.sympify(c) in (-1, 0, 1) else None
                for c in a)
    if key in AXIS_NAMES and all(k is not None for k in key):
        return AXIS_NAMES[key]
    return _vec(a)


def _label(s: str) -> str:
    """A name as YAML text: plain when YAML reads it back as that text, else quoted."""
    import yaml

    try:
        plain = yaml.safe_load(s) == s and ":" not in s and "#" not in s
    except yaml.YAMLError:
        plain = False
    return s if plain else _quote(s)


def _comment_text(text: str) -> str:
    """Text safe inside an XML comment (no "--")."""
    return text.replace("--", "- -")


def _comment(text: str) -> str:
    return "\n".join("# " + line if line else "#" for line in text.splitlines())


# --------------------------------------------------------------------------------------------
# YAML

def _gravity_text(g) -> str:
    g = [se.sympify(c) for c in g]
    nz = [k for k in range(3) if g[k] != 0]
    if len(nz) == 1:
        k = nz[0]
        c = g[k]
        neg = (c.is_Number and c < 0) or (not c.is_Number and str(c).startswith("-"))
        axis = ("-" if neg else "") + "xyz"[k]
        return f"{{axis: {axis}, value: {_scalar(-c if neg else c)}}}"
    return _vec(g)


def _com_text(b):
    f = [se.sympify(c) for c in b.first_moment]
    if all(c == 0 for c in f):
        return None
    nz = [k for k in range(3) if f[k] != 0]
    if len(nz) == 1 and not (is_numeric(b.mass) and is_numeric(f[nz[0]])):
        k = nz[0]
        c = f[k]
        neg = (c.is_Number and c < 0) or (not c.is_Number and str(c).startswith("-"))
        return f"{{direction: {'-' if neg else ''}{'xyz'[k]}, moment: {_scalar(-c if neg else c)}}}"
    return _vec(se.expand(c / b.mass) for c in f)


def _angle_text(x: float) -> str:
    """An angle: a multiple of π/4 as ``pi``, ``-pi/2``, … (read back exactly), else digits."""
    import math

    k = round(x / (math.pi / 4))
    if abs(x - k * math.pi / 4) < 1e-12:
        if k == 0:
            return "0"
        num, den = Fraction(k, 4).numerator, Fraction(k, 4).denominator
        head = {1: "pi", -1: "-pi"}.get(num, f"{num}*pi")
        return head if den == 1 else f"{head}/{den}"
    return repr(float(x))


def _tool_text(tool) -> str:
    """``{offset: [...], rpy: [...]}`` of a model's tool (the rotation as roll, pitch, yaw)."""
    from anadyn.model.io.fields import matrix_rpy

    offset, R = tool
    rpy = ", ".join(_angle_text(a) for a in matrix_rpy(R))
    return f"{{offset: {_vec(offset)}, rpy: [{rpy}]}}"


def _inertia_text(b) -> str:
    numeric = is_numeric(b.mass) and all(is_numeric(c) for c in b.first_moment)
    T = b.inertia_com if numeric else b.inertia
    parts = [f"xx: {_scalar(T[0][0])}", f"yy: {_scalar(T[1][1])}", f"zz: {_scalar(T[2][2])}"]
    for name, (r, c) in (("xy", (0, 1)), ("xz", (0, 2)), ("yz", (1, 2))):
        v = se.expand(-se.sympify(T[r][c]))
        if v != 0:
            parts.append(f"{name}: {_scalar(v)}")
    if numeric:
        parts.append("at: com")
    return "{" + ", ".join(parts) + "}"


def model_to_yaml(model: Model, header: str | None = None) -> str:
    """The YAML formal description of ``model`` (round-trips through the loader).

    ``header``: comment lines put first (default: where the model came from).
    """
    lines = []
    if header is None:
        from pathlib import PurePath

        header = (f"Formal description of {model.name}, written by anadyn from "
                  f"{PurePath(model.source).name}.")
    if header:
        lines += [_comment(header)]
    lines.append(f"name: {model.name}")
    lines.append(f"title: {_quote(model.title)}")
    lines.append(f"gravity: {_gravity_text(model.gravity)}")
    if model.defaults:
        lines.append("defaults:")
        for k in sorted(model.defaults):
            lines.append(f"  {k}: {repr(float(model.defaults[k]))}")
    if model.unrealisable:
        lines.append("unrealisable:")
        lines.append(f"  bodies: [{', '.join(str(i) for i in model.unrealisable)}]")
        lines.append(f"  reason: {_quote(model.unrealisable_reason)}")
    if model.tool is not None:
        lines.append(f"tool: {_tool_text(model.tool)}")
    lines.append("bodies:")
    for b in model.bodies:
        j = b.joint
        jparts = [f"type: {j.type.name}", f"axis: {_axis_text(j.axis)}"]
        if j.pitch is not None:
            jparts.append(f"pitch: {_scalar(j.pitch)}")
        jparts.append(f"name: {_label(j.name)}")
        if se.sympify(j.armature) != 0:
            jparts.append(f"armature: {_scalar(j.armature)}")
        fparts = []
        if se.sympify(j.viscous) != 0:
            fparts.append(f"viscous: {_scalar(j.viscous)}")
        cp, cn = (se.sympify(c) for c in j.coulomb)
        if cp == cn and cp != 0:
            fparts.append(f"coulomb: {_scalar(cp)}")
        elif cp != cn:
            fparts.append(f"coulomb: [{_scalar(cp)}, {_scalar(cn)}]")
        if fparts:
            jparts.append(f"friction: {{{', '.join(fparts)}}}")
        if j.limits is not None:
            lo, hi, dqmax = j.limits
            lparts = ([f"q: [{_float_text(lo)}, {_float_text(hi)}]"] if lo is not None else []) + \
                ([f"dq: {_float_text(dqmax)}"] if dqmax is not None else [])
            if lparts:
                jparts.append(f"limits: {{{', '.join(lparts)}}}")
        lines.append(f"  - name: {_label(b.name)}")
        lines.append(f"    joint: {{{', '.join(jparts)}}}")
        if any(se.sympify(c) != 0 for c in b.offset):
            lines.append(f"    offset: {_vec(b.offset)}")
        lines.append(f"    mass: {_scalar(b.mass)}")
        com = _com_text(b)
        if com is not None:
            lines.append(f"    com: {com}")
        lines.append(f"    inertia: {_inertia_text(b)}")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# URDF

def _num(x: float) -> str:
    x = float(x)
    if x == 0:
        return "0"
    return repr(x)


def _exact_num(e) -> str:
    """A numeric SymEngine value as URDF text: the exact decimal when it has one, else repr."""
    e = se.sympify(e)
    if e.is_Rational or e.is_Integer:
        f = Fraction(str(e))
        x = f.numerator / f.denominator
        if Fraction(repr(x)) == f:
            return _num(x)
    return _num(float(e.evalf()))


def _triple(v) -> str:
    return " ".join(_exact_num(c) for c in v)


def model_to_urdf(model: Model, values=None) -> str:
    """A URDF of ``model`` (module docstring); parameters from ``model.defaults`` and ``values``.

    InputError for a helical joint (URDF has none) or a parameter without a value.
    """
    vals = model.parameter_values(values)
    sub = {se.Symbol(k): v for k, v in vals.items()}

    def num(e):
        e = se.sympify(e)
        return e.subs(sub) if sub and e.free_symbols else e

    names = {b.name for b in model.bodies}
    base = "base_link"
    while base in names:
        base = "_" + base
    from pathlib import PurePath

    g = ",".join(_exact_num(num(c)) for c in model.gravity)
    out = ['<?xml version="1.0"?>',
           f"<!-- URDF of {_comment_text(model.name)}, written by anadyn from "
           f"{_comment_text(PurePath(model.source).name)}; link frames are",
           "     parallel to the base frame at q = 0 with their origins at the joint axes.",
           f"     URDF has no gravity: this model's, [{g.replace(',', ', ')}], is not written;",
           "     give it when loading the file (the gravity option), or ROS's [0, 0, -9.81] "
           "is assumed. -->",
           f"<robot name={quoteattr(model.name)}>",
           f"  <link name={quoteattr(base)}/>"]
    parent = base
    for i, b in enumerate(model.bodies, start=1):
        jt = b.joint.type.name
        if jt == "helical":
            raise InputError("URDF has no screw joint; this joint is helical", source=model.source,
                             body=i, body_name=b.name, field="joint.type")
        m = num(b.mass)
        f = [num(c) for c in b.first_moment]
        com = [se.expand(c / m) for c in f]
        Ic = [[se.expand(num(c)) for c in row] for row in dataclasses.replace(
            b, mass=m, first_moment=tuple(f),
            inertia=tuple(tuple(num(c) for c in row) for row in b.inertia)).inertia_com]
        utype = jt        # revolute | prismatic
        out.append(f"  <joint name={quoteattr(b.joint.name)} type=\"{utype}\">")
        out.append(f"    <parent link={quoteattr(parent)}/>")
        out.append(f"    <child link={quoteattr(b.name)}/>")
        out.append(f"    <origin xyz=\"{_triple(num(c) for c in b.offset)}\" rpy=\"0 0 0\"/>")
        out.append(f"    <axis xyz=\"{_triple(num(c) for c in b.joint.axis)}\"/>")
        lo, hi, dqmax = b.joint.limits if b.joint.limits is not None else (None, None, None)
        lower, upper = (f"-{LIMIT}", f"{LIMIT}") if lo is None else (_float_text(lo),
                                                                       _float_text(hi))
        vel = VELOCITY if dqmax is None else _float_text(dqmax)
        out.append(f'    <limit lower="{lower}" upper="{upper}" effort="{EFFORT}" '
                   f'velocity="{vel}"/>')
        cp, cn = (num(c) for c in b.joint.coulomb)
        if cp != cn:
            raise InputError("URDF has only a symmetric Coulomb friction; this joint's is "
                             f"[{cp}, {cn}]", source=model.source, body=i, body_name=b.name,
                             field="joint.friction.coulomb")
        Ia = num(b.joint.armature)
        if num(b.joint.viscous) != 0 or cp != 0 or Ia != 0:
            out.append(f'    <dynamics damping="{_exact_num(num(b.joint.viscous))}" '
                       f'friction="{_exact_num(cp)}"'
                       + (f' armature="{_exact_num(Ia)}"' if Ia != 0 else "") + "/>")
        out.append("  </joint>")
        out.append(f"  <link name={quoteattr(b.name)}>")
        out.append("    <inertial>")
        out.append(f"      <origin xyz=\"{_triple(com)}\" rpy=\"0 0 0\"/>")
        out.append(f"      <mass value=\"{_exact_num(m)}\"/>")
        out.append("      <inertia " + " ".join(
            f"{n}=\"{_exact_num(Ic[r][c])}\"" for n, (r, c) in
            (("ixx", (0, 0)), ("ixy", (0, 1)), ("ixz", (0, 2)), ("iyy", (1, 1)),
             ("iyz", (1, 2)), ("izz", (2, 2)))) + "/>")
        out.append("    </inertial>")
        out.append("  </link>")
        parent = b.name
    out.append("</robot>")
    return "\n".join(out) + "\n"


__all__ = ["model_to_yaml", "model_to_urdf", "yaml_value"]
