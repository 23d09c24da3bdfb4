"""Denavit–Hartenberg tables (standard and modified) → :class:`~anadyn.model.model.Model`.

A DH description is a YAML file with a top-level ``dh`` key instead of ``bodies``
(:func:`anadyn.model.library.load_yaml` dispatches on it, so it has the ``.yaml`` suffix and
loads by name or path like any robot)::

    name: puma560
    title: Unimation PUMA 560 (Corke & Armstrong-Helouvry 1994)
    gravity: [0, 0, -9.81]          # default for DH tables: -9.81 along z_0
    defaults: {a2: 0.4318}          # optional, as in the formal description
    dh:
      convention: standard          # standard (Denavit-Hartenberg, Paul, Corke's DH)
                                    # | modified (Craig, Khalil & Kleinfinger, Corke's MDH)
      links:
        - name: link1               # optional (default link<j>); joint_name: optional (j<j>)
          type: revolute            # or sigma: 0 (revolute) | 1 (prismatic); default revolute
          theta: 0                  # revolute: the joint offset, θ_j = q_j + theta
          d: 0.672                  # prismatic: the joint offset, d_j = q_j + d
          a: 0
          alpha: pi/2
          mass: 22.9
          com: [0, 0, 0]            # mass centre, DH frame j (default: its origin)
          inertia: {xx: .., yy: .., zz: .., xy: 0, xz: 0, yz: 0, at: com}
          motor: {Jm: 200e-6, G: -62.6111, B: 1.48e-3, Tc: [0.395, -0.435]}   # optional
    unrealisable: {bodies: [3], reason: "..."}   # optional opt-in (anadyn.model.checks)

Frames (F_0 = the base frame, F_j fixed to link j):

* standard: F_j = F_{j−1} Rz(θ_j) Tz(d_j) Tx(a_j) Rx(α_j); joint j moves about/along z_{j−1}.
* modified: F_j = F_{j−1} Rx(α_j) Tx(a_j) Rz(θ_j) Tz(d_j), where row j holds Craig's α_{j−1},
  a_{j−1}, θ_j, d_j (Khalil's α_j, d_j, θ_j, r_j); joint j moves about/along z_j.

``com`` and ``inertia`` are given in DH frame j (the frame of link j), the inertia about the mass
centre (``at: com``, the default, as textbooks and Corke's toolbox give it) or about the origin of
frame j (``at: frame``); products of inertia have the formal description's sign (the tensor's
off-diagonal entries are −xy, −xz, −yz).  θ and α must be numeric (they fix the joint axes); d,
a and the inertial data may be expressions with parameters.

Conversion to the formal description (all at q = 0, base components;
:func:`anadyn.model.poses.model_from_poses` does the rest): the pole of body j is the origin of
F_{j−1} (standard) or of F_j (modified), a point on joint j's axis; the axis is z_{j−1}
(standard) or z_j (modified); the mass centre is O_{F_j} + R_j c_j and the tensor about it
R_j I_j R_jᵀ.

``motor`` gives the joint's drive as Corke's toolbox does (``Link.Jm, G, B, Tc``, all on the
motor side of a gearbox of ratio G, T_c = [T_c+, T_c−] with T_c− ≤ 0, a single T_c meaning
[T_c, −T_c]); the toolbox's ``rne`` adds G² J_m q̈_j + |G| (|G| B q̇_j + T_c±) to joint j, so
the joint gets the armature I_a = G² J_m, the viscous friction F_v = G² B and the Coulomb
friction F_c+ = |G| T_c+, F_c− = −|G| T_c− (:class:`~anadyn.model.model.Joint`).  G must be a
number (its sign is kept only for the record: it enters squared or as |G|).
"""
from __future__ import annotations

import math
from typing import Any

import symengine as se

from anadyn.model.expr import is_numeric, to_float
from anadyn.model.io import fields as fl
from anadyn.model.io.fields import Context
from anadyn.model.joints import joint_type
from anadyn.model.model import Model, inertia_about_com
from anadyn.model.poses import ONE, ZERO, PoseBody, compose, matvec, model_from_poses, \
    rotate_tensor

DH_TOP_KEYS = ("name", "title", "gravity", "defaults", "dh", "unrealisable", "tool")
MOTOR_KEYS = ("Jm", "G", "B", "Tc")
DH_KEYS = ("convention", "links")
LINK_KEYS = ("name", "joint_name", "type", "sigma", "theta", "d", "a", "alpha", "mass", "com",
             "inertia", "motor")
CONVENTIONS = {"standard": "standard", "dh": "standard", "sdh": "standard", "classic": "standard",
               "modified": "modified", "mdh": "modified", "craig": "modified",
               "khalil": "modified"}
DH_GRAVITY = [0, 0, "-9.81"]

EYE = ((ONE, ZERO, ZERO), (ZERO, ONE, ZERO), (ZERO, ZERO, ONE))


def _cos_sin(ctx: Context, angle: se.Basic, field: str):
    """(cos, sin) of a numeric angle: exact when SymEngine evaluates them, else floats."""
    if not is_numeric(angle):
        names = ", ".join(sorted(str(s) for s in angle.free_symbols))
        raise ctx.error(f"the angle must be numeric (it fixes a joint axis); it holds the "
                        f"parameter(s) {names}", field)
    c, s = se.cos(angle), se.sin(angle)
    if c.atoms(se.cos, se.sin) or s.atoms(se.cos, se.sin):
        x = to_float(angle)
        return se.RealDouble(math.cos(x)), se.RealDouble(math.sin(x))
    return se.expand(c), se.expand(s)


def _rz(c, s):
    return ((c, -s, ZERO), (s, c, ZERO), (ZERO, ZERO, ONE))


def _rx(c, s):
    return ((ONE, ZERO, ZERO), (ZERO, c, -s), (ZERO, s, c))


def _link_type(ctx: Context, data: dict) -> str:
    if data.get("type") is not None and data.get("sigma") is not None:
        raise ctx.error("give 'type' or 'sigma', not both", "sigma")
    if data.get("sigma") is not None:
        s = data["sigma"]
        if isinstance(s, bool) or s not in (0, 1):
            raise ctx.error(f"sigma is 0 (revolute) or 1 (prismatic), found {fl.kind(s)}", "sigma")
        return "prismatic" if s == 1 else "revolute"
    t = data.get("type", "revolute")
    jt = joint_type(t) if isinstance(t, str) else None
    if jt is None or jt.name not in ("revolute", "prismatic"):
        raise ctx.error(f"a DH joint is revolute or prismatic, found {fl.kind(t)}", "type")
    return jt.name


def _inertia(ctx: Context, value: Any, mass: se.Basic, c) -> tuple:
    """The tensor about the mass centre, DH frame j axes: as given (``at: com``) or moved from
    the frame origin (``at: frame``) by I_C = I_O − m(|c|²E − c cᵀ); omitted: 0."""
    if value is None:
        return tuple(tuple(ZERO for _ in range(3)) for _ in range(3))
    t, at = fl.inertia(ctx, value, ("com", "frame"),
                       "a mapping {xx: ..., yy: ..., zz: ..., xy: 0, xz: 0, yz: 0, at: com|frame}")
    return t if at == "com" else inertia_about_com(t, mass, c)


def _motor(ctx: Context, value: Any) -> tuple:
    """(I_a, F_v, (F_c+, F_c−)) of ``motor: {Jm, G, B, Tc}`` (module docstring): G² J_m, G² B,
    |G| T_c+ and −|G| T_c−; zeros when absent."""
    if value is None:
        return ZERO, ZERO, (ZERO, ZERO)
    data = fl.mapping(ctx, value, MOTOR_KEYS, "motor",
                      "a mapping {Jm: ..., G: ..., B: ..., Tc: [Tc+, Tc-]}")
    G = ctx.expr(fl.required(ctx, data, "G", "motor", "the gear ratio G, a number"), "motor.G")
    if not is_numeric(G) or to_float(G) == 0:
        raise ctx.error(f"the gear ratio must be a non-zero number, found {G}", "motor.G")
    absG = se.Abs(G)
    Jm = ctx.expr(data["Jm"], "motor.Jm") if data.get("Jm") is not None else ZERO
    fl.positive(ctx, Jm, "motor.Jm", "the motor inertia", strict=False)
    B = ctx.expr(data["B"], "motor.B") if data.get("B") is not None else ZERO
    fl.positive(ctx, B, "motor.B", "the motor's viscous friction", strict=False)
    raw = data.get("Tc")
    if raw is None:
        tp, tn = ZERO, ZERO
    elif isinstance(raw, list):
        if len(raw) != 2:
            raise ctx.error(f"expected Tc or [Tc+, Tc-], found a list of {len(raw)}", "motor.Tc")
        tp, tn = (ctx.expr(x, f"motor.Tc[{i}]") for i, x in enumerate(raw))
    else:
        tp = ctx.expr(raw, "motor.Tc")
        tn = -tp
    fl.positive(ctx, tp, "motor.Tc[0]", "the Coulomb friction Tc+", strict=False)
    if is_numeric(tn) and to_float(tn) > 0:
        raise ctx.error(f"Tc- is the Coulomb friction torque at negative speed, zero or "
                        f"negative (the toolbox's sign), found {tn}", "motor.Tc[1]")
    return (se.expand(G**2 * Jm), se.expand(G**2 * B),
            (se.expand(absG * tp), se.expand(-absG * tn)))


def is_dh(data: Any) -> bool:
    """True for the data of a DH description (a mapping with a ``dh`` key)."""
    return isinstance(data, dict) and "dh" in data


def model_from_dh(data: Any, source: str = "<model>") -> Model:
    """Build and validate the :class:`Model` of the data of a DH description (module
    docstring); InputError naming the file, the link and the field for anything it cannot use."""
    ctx = Context(source)
    data = fl.mapping(ctx, data, DH_TOP_KEYS, "",
                      "a mapping with fields " + ", ".join(DH_TOP_KEYS))
    name = fl.model_name(ctx, data)
    title = fl.title(ctx, data, name)
    gravity = fl.gravity(ctx, data.get("gravity"), DH_GRAVITY)
    defaults = fl.defaults(ctx, data.get("defaults"))
    dh = fl.mapping(ctx, data["dh"], DH_KEYS, "dh",
                  "a mapping {convention: standard|modified, links: [...]}")
    conv = fl.required(ctx, dh, "convention", "dh", "standard or modified")
    if not isinstance(conv, str) or conv.lower() not in CONVENTIONS:
        raise ctx.error(f"expected standard or modified (Craig/Khalil), found {fl.kind(conv)}",
                        "dh.convention")
    conv = CONVENTIONS[conv.lower()]
    rows = fl.required(ctx, dh, "links", "dh", "the DH table, one mapping per link")
    if not isinstance(rows, list) or not rows:
        raise ctx.error(f"expected a non-empty list of links, found {fl.kind(rows)}", "dh.links")

    F = (EYE, (ZERO, ZERO, ZERO))          # F_{j-1} at q = 0
    poses = []
    names: dict[str, int] = {}
    jnames: dict[str, int] = {}
    for j, row in enumerate(rows, start=1):
        lctx = Context(source, j, f"link{j}")
        if isinstance(row, dict) and isinstance(row.get("name"), str) \
                and fl.LABEL_RE.match(row["name"]):
            lctx.body_name = row["name"]
        row = fl.mapping(lctx, row, LINK_KEYS, "", "a mapping with fields " + ", ".join(LINK_KEYS))
        lname = fl.label(lctx, row["name"], "name") if row.get("name") is not None else f"link{j}"
        lctx.body_name = lname
        jname = fl.label(lctx, row["joint_name"], "joint_name") \
            if row.get("joint_name") is not None else f"j{j}"
        if lname in names:
            raise lctx.error(f"link name '{lname}' is already used by link {names[lname]}", "name")
        if jname in jnames:
            raise lctx.error(f"joint name '{jname}' is already used by link {jnames[jname]}",
                             "joint_name")
        names[lname], jnames[jname] = j, j
        jt = _link_type(lctx, row)
        val = {k: lctx.expr(row[k], k) if row.get(k) is not None else ZERO
               for k in ("theta", "d", "a", "alpha")}
        ct, st = _cos_sin(lctx, val["theta"], "theta")
        ca, sa = _cos_sin(lctx, val["alpha"], "alpha")
        mass = fl.mass(lctx, row, "the link's mass")
        c = fl.com(lctx, row.get("com"), mass, directional=False)[1]
        Ic = _inertia(lctx, row.get("inertia"), mass, c)
        Ia, Fv, Fc = _motor(lctx, row.get("motor"))
        rot_z = (_rz(ct, st), (ZERO, ZERO, val["d"]))
        rot_x = (_rx(ca, sa), (val["a"], ZERO, ZERO))
        if conv == "standard":
            Fj = compose(compose(F, rot_z), rot_x)
            origin, axis = F[1], tuple(F[0][r][2] for r in range(3))
        else:
            Fj = compose(compose(F, rot_x), rot_z)
            origin, axis = Fj[1], tuple(Fj[0][r][2] for r in range(3))
        R, p = Fj
        rc = matvec(R, c)
        poses.append(PoseBody(name=lname, joint_name=jname, joint_type=jt, origin=origin,
                              axis=axis, mass=mass,
                              com=tuple(se.expand(p[k] + rc[k]) for k in range(3)),
                              inertia_com=rotate_tensor(R, Ic), armature=Ia, viscous=Fv,
                              coulomb=Fc))
        F = Fj
    exempt, why = fl.unrealisable(ctx, data.get("unrealisable"), len(poses))
    extra = fl.tool(ctx, data.get("tool"))
    if extra is not None:          # a tool of a DH table is given in the last DH frame
        F = compose(F, (extra[1], extra[0]))
    return model_from_poses(name=name, title=title, bodies=poses, gravity=gravity,
                            defaults=defaults, source=source, unrealisable=exempt,
                            unrealisable_reason=why, tip=F)


__all__ = ["model_from_dh", "is_dh"]
