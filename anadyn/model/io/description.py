"""The YAML formal description → :class:`~anadyn.model.model.Model`.

The schema is a contract (DESIGN.md, "The YAML formal description")::

    name: telegin-fig1                  # required, [a-z0-9_-]+
    title: ...                          # optional (default: the name)
    gravity: {axis: -y, value: g}       # default; value an expression; or a 3-vector [gx, gy, gz]
    defaults: {mo1: 12.5, g: 9.81}      # optional numeric values of parameters
    payload: {mass: mp, com: [0, 0, lp]}    # optional: held by the last body (its frame)
    tool: {offset: [0, 0, 0.1], rpy: [0, 0, 0]}   # optional: the tip frame in the last body's
    bodies:                             # required, non-empty; body i, base outward
      - name: carriage                  # optional, default body<i>
        joint: {type: prismatic, axis: z, name: j1}   # helical also needs pitch: h
        # optional drive: armature: Ia1, friction: {viscous: Fv1, coulomb: Fc1 | [Fcp, Fcn]}
        # optional limits: limits: {q: [lo, hi], dq: max}   (numbers; for trajectory design)
        offset: [0, 0, 0]               # optional, frame i-1
        mass: m1                        # required
        com: {direction: -z, distance: l1}   # or {direction: ..., moment: mc1}, or [x, y, z]
        inertia: {xx: I1x, yy: I1y, zz: I1z, xy: 0, xz: 0, yz: 0, at: pole}

:func:`model_from_dict` reads the data of such a description (a DH table, with ``dh`` instead
of ``bodies``, is :mod:`anadyn.model.io.dh`'s; :func:`anadyn.model.library.load_yaml` reads a
file or text and picks the reader).  Every value goes through the safe parser
:func:`anadyn.model.expr.parse_expr` (:mod:`anadyn.model.io.fields`).  Every error is an
:class:`InputError` naming the file, the body (1-based index and name) and the dotted field.

What it computes:

* ``com`` omitted means the mass centre is at the pole; ``first_moment = mass · O_iC_i`` (or
  ``moment · direction`` for the paper's m_ci).
* ``inertia`` is stored about the pole as the physical tensor ``[[xx, −xy, −xz], [−xy, yy, −yz],
  [−xz, −yz, zz]]``; ``at: com`` is moved to the pole by the parallel-axis theorem
  I_O = I_C + m(|d|²E − d dᵀ), d = O_iC_i.  ``inertia`` omitted means a point mass at the mass
  centre (I_C = 0).
* Axes and directions are numeric and normalised exactly (``[1, 1, 0]`` → ``[√2/2, √2/2, 0]``),
  except a vector of decimals whose length is 1 within 1e-12 but not exactly (a unit vector
  written to double precision, as the exporter writes an imported axis turned by a generic
  rotation): it is normalised in floating point.
* A joint's ``armature`` I_a (rotor inertia reflected to the joint, added to H_jj) and
  ``friction`` (F_j = F_v q̇_j + F_c+ for q̇_j > 0, − F_c− for q̇_j < 0, zero at rest; one
  ``coulomb`` value is F_c+ = F_c−) must be zero or positive when numeric
  (:mod:`anadyn.dynamics.drives`).
* A joint's ``limits: {q: [lo, hi], dq: max}`` (either key optional) are numbers or numeric
  expressions (``-pi/2``) with lo < hi and max > 0; they are kept on the joint
  (``Joint.limits``) for trajectory design and never enter the dynamics.
* A ``tool`` places the tip frame (forward kinematics, Jacobian) relative to the last body's
  frame: ``offset`` in that frame (numbers or expressions), ``rpy`` numeric roll, pitch, yaw
  (R = Rz(yaw) Ry(pitch) Rx(roll), URDF's convention); without it the tip frame is the last
  body's own.  It never enters the dynamics.
* A ``payload`` (mass, com, inertia with a body's rules, in the last body's frame) is added to
  the last body: masses, first moments and tensors about the pole add.
* A body's mass must be positive and its inertia one that a rigid body can have (about the mass
  centre: positive semidefinite, principal moments obeying the triangle inequalities); both are
  checked whenever the values are numeric, directly or through ``defaults``
  (:func:`anadyn.model.checks.check_physical`).
"""
from __future__ import annotations

from typing import Any

import symengine as se

from anadyn.model.checks import check_physical
from anadyn.model.io import fields as fl
from anadyn.model.io.fields import Context
from anadyn.model.joints import ALIASES, JOINT_TYPES, joint_type
from anadyn.model.model import Body, Joint, Model, inertia_about_pole, parallel_axis

TOP_KEYS = ("name", "title", "gravity", "defaults", "bodies")
BODY_KEYS = ("name", "joint", "offset", "mass", "com", "inertia")
JOINT_KEYS = ("type", "axis", "pitch", "name", "armature", "friction", "limits")
FRICTION_KEYS = ("viscous", "coulomb")
LIMIT_KEYS = ("q", "dq")
TOP_KEYS = TOP_KEYS + ("payload", "unrealisable", "tool")
PAYLOAD_KEYS = ("mass", "com", "inertia")

DEFAULT_GRAVITY = {"axis": "-y", "value": "g"}
_ZERO = se.Integer(0)


def _joint(ctx: Context, value: Any, index: int) -> Joint:
    data = fl.mapping(ctx, value, JOINT_KEYS, "joint",
                      "a mapping {type: revolute|prismatic|helical, axis: ...}")
    tname = fl.required(ctx, data, "type", "joint", "revolute, prismatic or helical")
    jt = joint_type(tname) if isinstance(tname, str) else None
    if jt is None:
        valid = ", ".join(JOINT_TYPES)
        aliases = ", ".join(f"{a}={t}" for a, t in ALIASES.items())
        raise ctx.error(f"unknown joint type {tname!r}; valid types: {valid} "
                        f"(also accepted: {aliases})", "joint.type")
    axis = fl.unit(ctx, fl.required(ctx, data, "axis", "joint",
                                    f"one of {fl.AXIS_NAMES} or a 3-vector"), "joint.axis")
    pitch = None
    if jt.needs_pitch:
        pitch = ctx.expr(fl.required(ctx, data, "pitch", "joint",
                                     f"a {jt.name} joint needs its pitch h (u = h*q/(2*pi))"),
                         "joint.pitch")
    elif "pitch" in data:
        raise ctx.error(f"only a helical joint has a pitch; this joint is {jt.name}",
                        "joint.pitch")
    name = fl.label(ctx, data["name"], "joint.name") if data.get("name") is not None \
        else f"j{index}"
    armature = _ZERO
    if data.get("armature") is not None:
        armature = ctx.expr(data["armature"], "joint.armature")
        fl.positive(ctx, armature, "joint.armature", "the armature", strict=False)
    viscous, coulomb = _friction(ctx, data.get("friction"))
    limits = _limits(ctx, data.get("limits"))
    return Joint(type=jt, axis=axis, pitch=pitch, name=name, armature=armature,
                 viscous=viscous, coulomb=coulomb, limits=limits)


def _number(ctx: Context, value: Any, field: str) -> float:
    e = ctx.expr(value, field)
    if not fl.is_numeric(e):
        raise ctx.error(f"a limit must be a number, found {e}", field)
    return fl.to_float(e)


def _limits(ctx: Context, value: Any) -> tuple | None:
    """(q_lo, q_hi, q̇_max) of ``limits: {q: [lo, hi], dq: max}`` (None where not given), with
    lo < hi and max > 0."""
    if value is None:
        return None
    data = fl.mapping(ctx, value, LIMIT_KEYS, "joint.limits",
                      "a mapping {q: [lo, hi], dq: max}")
    lo = hi = dq = None
    if data.get("q") is not None:
        raw = data["q"]
        if not isinstance(raw, list) or len(raw) != 2:
            raise ctx.error(f"expected two numbers [lo, hi], found {fl.kind(raw)}",
                            "joint.limits.q")
        lo, hi = (_number(ctx, x, f"joint.limits.q[{i}]") for i, x in enumerate(raw))
        if not lo < hi:
            raise ctx.error(f"the lower limit must be below the upper one, found [{lo:g}, "
                            f"{hi:g}]", "joint.limits.q")
    if data.get("dq") is not None:
        dq = _number(ctx, data["dq"], "joint.limits.dq")
        if not dq > 0:
            raise ctx.error(f"the velocity limit must be positive, found {dq:g}",
                            "joint.limits.dq")
    return (lo, hi, dq)


def _friction(ctx: Context, value: Any) -> tuple:
    """(F_v, (F_c+, F_c−)) of ``friction: {viscous: F_v, coulomb: F_c | [F_c+, F_c-]}``; every
    numeric value zero or positive."""
    if value is None:
        return _ZERO, (_ZERO, _ZERO)
    data = fl.mapping(ctx, value, FRICTION_KEYS, "joint.friction",
                      "a mapping {viscous: F_v, coulomb: F_c or [F_c+, F_c-]}")
    viscous = _ZERO
    if data.get("viscous") is not None:
        viscous = ctx.expr(data["viscous"], "joint.friction.viscous")
        fl.positive(ctx, viscous, "joint.friction.viscous", "the viscous friction coefficient",
                    strict=False)
    raw = data.get("coulomb")
    if raw is None:
        return viscous, (_ZERO, _ZERO)
    field = "joint.friction.coulomb"
    if isinstance(raw, list):
        if len(raw) != 2:
            raise ctx.error(f"expected one value F_c or two [F_c+, F_c-], found a list of "
                            f"{len(raw)}", field)
        pair = tuple(ctx.expr(x, f"{field}[{i}]") for i, x in enumerate(raw))
    else:
        c = ctx.expr(raw, field)
        pair = (c, c)
    for i, c in enumerate(pair):
        fl.positive(ctx, c, field if pair[0] is pair[1] else f"{field}[{i}]",
                    "the Coulomb friction force", strict=False)
    return viscous, pair


def _inertia(ctx: Context, value: Any, mass: se.Basic, d) -> tuple:
    """The tensor about the pole: as given (``at: pole``), moved from the mass centre
    (``at: com``), or m(|d|²E − d dᵀ) when omitted (a point mass)."""
    if value is None:
        return parallel_axis(mass, d)
    t, at = fl.inertia(ctx, value, ("pole", "com"),
                       "a mapping {xx: ..., yy: ..., zz: ..., xy: 0, xz: 0, yz: 0, at: pole|com}")
    return t if at == "pole" else inertia_about_pole(t, mass, d)


def _body(ctx: Context, value: Any, index: int) -> Body:
    if isinstance(value, dict) and isinstance(value.get("name"), str) \
            and fl.LABEL_RE.match(value["name"]):
        ctx.body_name = value["name"]
    data = fl.mapping(ctx, value, BODY_KEYS, "", "a mapping with fields " + ", ".join(BODY_KEYS))
    name = fl.label(ctx, data["name"], "name") if data.get("name") is not None \
        else f"body{index}"
    joint = _joint(ctx, fl.required(ctx, data, "joint", "", "the joint leading into this body"),
                   index)
    offset = fl.vector(ctx, data["offset"], "offset") if data.get("offset") is not None \
        else (_ZERO, _ZERO, _ZERO)
    mass = fl.mass(ctx, data)
    first_moment, d = fl.com(ctx, data.get("com"), mass)
    inertia = _inertia(ctx, data.get("inertia"), mass, d)
    return Body(name=name, joint=joint, offset=offset, mass=mass,
                first_moment=first_moment, inertia=inertia)


def model_from_dict(data: Any, source: str = "<model>") -> Model:
    """Build and validate the :class:`Model` of the data of a formal description (module
    docstring); InputError naming the file, body and field for anything it cannot use."""
    ctx = Context(source)
    if data is None:
        raise ctx.error("the description is empty; expected a mapping with fields "
                        + ", ".join(TOP_KEYS))
    if isinstance(data, dict) and "dh" in data:
        raise ctx.error("give either 'bodies' (the formal description) or 'dh' (a DH "
                        "table), not both" if "bodies" in data else
                        "this is a DH table: read it with anadyn.model.io.dh.model_from_dh "
                        "(load_robot and load_yaml pick the reader)", "dh")
    data = fl.mapping(ctx, data, TOP_KEYS, "", "a mapping with fields " + ", ".join(TOP_KEYS))
    name = fl.model_name(ctx, data)
    title = fl.title(ctx, data, name)
    gravity = fl.gravity(ctx, data.get("gravity"), DEFAULT_GRAVITY)
    defaults = fl.defaults(ctx, data.get("defaults"))
    raw = fl.required(ctx, data, "bodies", "", "a list of bodies, base outward")
    if not isinstance(raw, list):
        raise ctx.error(f"expected a list of bodies, found {fl.kind(raw)}", "bodies")
    if not raw:
        raise ctx.error("the list of bodies is empty; a robot needs at least one body", "bodies")
    bodies = []
    body_names: dict[str, int] = {}
    joint_names: dict[str, int] = {}
    for i, b in enumerate(raw, start=1):
        bctx = Context(source, i)
        body = _body(bctx, b, i)
        bctx.body_name = body.name
        if body.name in body_names:
            raise bctx.error(f"body name '{body.name}' is already used by body "
                             f"{body_names[body.name]}", "name")
        if body.joint.name in joint_names:
            raise bctx.error(f"joint name '{body.joint.name}' is already used by the joint of "
                             f"body {joint_names[body.joint.name]}", "joint.name")
        body_names[body.name] = i
        joint_names[body.joint.name] = i
        bodies.append(body)
    if data.get("payload") is not None:
        bodies[-1] = _with_payload(Context(source, len(bodies), bodies[-1].name),
                                   data["payload"], bodies[-1])
    exempt, why = fl.unrealisable(ctx, data.get("unrealisable"), len(bodies))
    model = Model(name=name, title=title, bodies=tuple(bodies), gravity=gravity,
                  defaults=defaults, source=source, unrealisable=exempt, unrealisable_reason=why,
                  tool=fl.tool(ctx, data.get("tool")))
    check_physical(model, {})
    return model


def _with_payload(ctx: Context, value: Any, body: Body) -> Body:
    """The last body with the payload held by it added: masses, first moments and tensors
    about the pole O_N add (the payload's tensor moved to O_N by the parallel-axis theorem);
    ``com`` and ``inertia`` are in the last body's frame, with a body's field rules."""
    data = fl.mapping(ctx, value, PAYLOAD_KEYS, "payload",
                      "a mapping {mass: ..., com: ..., inertia: ...}")
    pctx = _PayloadContext(ctx)
    m = fl.mass(pctx, data, "the payload's mass, a number or an expression")
    f, d = fl.com(pctx, data.get("com"), m)
    I = _inertia(pctx, data.get("inertia"), m, d)
    return Body(name=body.name, joint=body.joint, offset=body.offset,
                mass=se.expand(body.mass + m),
                first_moment=tuple(se.expand(a + b) for a, b in zip(body.first_moment, f)),
                inertia=tuple(tuple(se.expand(se.sympify(a) + b) for a, b in zip(r1, r2))
                              for r1, r2 in zip(body.inertia, I)))


class _PayloadContext(Context):
    """Errors of the payload: the file, the last body and the field ``payload.<field>``."""

    def __init__(self, ctx: Context):
        super().__init__(ctx.source, ctx.body, ctx.body_name)

    def where(self, field):
        """As :meth:`Context.where`, the field under ``payload``."""
        return super().where(f"payload.{field}" if field else "payload")


__all__ = ["model_from_dict"]
