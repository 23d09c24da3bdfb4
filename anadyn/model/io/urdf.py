"""URDF → :class:`~anadyn.model.model.Model`: one serial chain of a URDF tree.

The parser is Pinocchio's (``pinocchio.buildModelFromXML``, built on ROS's urdfdom): it reads
the kinematic tree (rpy/xyz origins, joint axes, ``continuous`` = unbounded revolute) and merges
every link attached by a ``fixed`` joint into the body of its parent joint (mass, mass centre and
inertia combined).  Before it, the file is checked here with the standard library's XML parser,
so that a malformed file gets one line naming the file, the link or joint and the field (urdfdom
only says "does not contain a valid URDF model").

Chain selection (``base``, ``tip``: link names):

* ``base`` defaults to the root link; its frame is the base frame of the model.
* ``tip`` defaults to the end of the single chain below ``base``; when the movable joints below
  ``base`` branch, the error lists the tips to choose from.  ``tip`` may name any link of the
  body it belongs to (e.g. a ``tool0`` fixed to the last link).
* The chain is every movable joint on the path base → tip.  Movable joints *off* the path (a
  gripper's fingers, the other arm of a humanoid) are held at zero and their links merged into
  the chain body they hang from, as Pinocchio's ``buildReducedModel`` does; joints above
  ``base`` are held at zero too and do not matter (the base is fixed).
* Mimic, floating and planar joints on the chain are an error.
* The tip link's frame is the model's tip frame (``Model.tool``: its pose relative to the
  last body's frame), what forward kinematics and the Jacobian are of.

A joint's ``<dynamics damping="F_v" friction="F_c"/>`` is read as its viscous and symmetric
Coulomb friction, and the attribute ``armature`` (anadyn's own, written by its exporter) as its
armature (:mod:`anadyn.dynamics.drives`).

Conversion (at q = 0, base frame = frame of ``base``): the pole of body j is the origin of joint
j's frame, its axis that joint's axis, and its mass, mass centre and inertia about the mass
centre those of the merged body, rotated into the base axes;
:func:`anadyn.model.poses.model_from_poses` writes the formal description from them.  Body names
are the URDF child links of the joints, joint names the URDF joint names (characters outside
``[A-Za-z0-9_.-]`` become ``_``).

URDF has no gravity: the default is ROS's ``[0, 0, -9.81]`` (z up); ``gravity`` overrides it.
"""
from __future__ import annotations

import math
import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Sequence

import numpy as np
import symengine as se

from anadyn.errors import InputError
from anadyn.model.io.fields import float_axis, from_float, parse_gravity, read_file
from anadyn.model.model import Model
from anadyn.model.poses import (PoseBody, compose, matvec, model_from_poses, rotate_tensor,
                                rotation_entries, transpose)

ROS_GRAVITY = (0.0, 0.0, -9.81)
JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
_BAD_CHARS = re.compile(r"[^A-Za-z0-9_.-]")
MAX_BYTES = 50_000_000


def _pin():
    try:
        import pinocchio
    except ImportError:
        raise InputError("URDF import needs Pinocchio's URDF parser: pip install pin "
                         "(or pip install 'anadyn[urdf]')") from None
    return pinocchio


# --------------------------------------------------------------------------------------------
# the XML check

class _Tree:
    """What the XML check learned: links, joints, parent/child maps and the root."""

    def __init__(self):
        self.robot_name = ""
        self.links: dict[str, ET.Element] = {}
        self.joints: dict[str, ET.Element] = {}
        self.jtype: dict[str, str] = {}
        self.parent_of: dict[str, str] = {}      # child link → joint
        self.jparent: dict[str, str] = {}        # joint → parent link
        self.jchild: dict[str, str] = {}         # joint → child link
        self.root = ""


def _floats(text: str | None, n: int, err, field: str, default=None):
    if text is None:
        if default is None:
            raise err("missing", field)
        return default
    parts = text.split()
    if len(parts) != n:
        raise err(f"expected {n} numbers, found {text.strip()!r}", field)
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        raise err(f"expected {n} numbers, found {text.strip()!r}", field) from None
    if not all(math.isfinite(v) for v in vals):
        raise err(f"the numbers must be finite, found {text.strip()!r}", field)
    return vals


def _float_attr(elem: ET.Element, attr: str, err, field: str) -> float:
    v = elem.get(attr)
    if v is None:
        raise err("missing", field)
    return _floats(v, 1, err, field)[0]


def check_urdf_text(text: str, source: str) -> _Tree:
    """Check a URDF text's structure; InputError naming the link or joint and the field."""
    def error(what: str):
        def err(message: str, field: str | None = None) -> InputError:
            f = f"field '{field}': " if field else ""
            return InputError(f"{what}: {f}{message}", source=source)
        return err

    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        line, col = exc.position
        raise InputError(f"not well-formed XML at line {line}, column {col + 1}",
                         source=source) from None
    if root.tag != "robot":
        raise InputError(f"not a URDF file: the root element is <{root.tag}>, not <robot>",
                         source=source)
    t = _Tree()
    t.robot_name = root.get("name") or ""
    for el in root.findall("link"):
        name = el.get("name")
        if not name:
            raise InputError("a <link> has no name", source=source)
        if name in t.links:
            raise InputError(f"link '{name}' is defined twice", source=source)
        t.links[name] = el
        err = error(f"link '{name}'")
        inert = el.find("inertial")
        if inert is not None:
            m = inert.find("mass")
            if m is None:
                raise err("missing", "inertial.mass")
            mass = _float_attr(m, "value", err, "inertial.mass")
            if mass < 0:
                raise err(f"the mass must be positive, found {m.get('value')}",
                          "inertial.mass")
            I = inert.find("inertia")
            if I is None:
                raise err("missing", "inertial.inertia")
            for a in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                _float_attr(I, a, err, f"inertial.inertia.{a}")
            o = inert.find("origin")
            if o is not None:
                _floats(o.get("xyz"), 3, err, "inertial.origin.xyz", [0, 0, 0])
                _floats(o.get("rpy"), 3, err, "inertial.origin.rpy", [0, 0, 0])
    if not t.links:
        raise InputError("the URDF has no <link>", source=source)
    for el in root.findall("joint"):
        name = el.get("name")
        if not name:
            raise InputError("a <joint> has no name", source=source)
        if name in t.joints:
            raise InputError(f"joint '{name}' is defined twice", source=source)
        err = error(f"joint '{name}'")
        jtype = el.get("type")
        if jtype not in JOINT_TYPES:
            raise err(f"unknown joint type {jtype!r}; URDF types: {', '.join(JOINT_TYPES)}",
                      "type")
        links = {}
        for tag in ("parent", "child"):
            e = el.find(tag)
            if e is None or not e.get("link"):
                raise err("missing", f"{tag}.link")
            if e.get("link") not in t.links:
                raise err(f"unknown link '{e.get('link')}'", tag)
            links[tag] = e.get("link")
        if links["parent"] == links["child"]:
            raise err(f"the joint connects link '{links['child']}' to itself", "child")
        child = links["child"]
        if child in t.parent_of:
            raise err(f"link '{child}' already has the parent joint '{t.parent_of[child]}' "
                      "(a URDF is a tree)", "child")
        o = el.find("origin")
        if o is not None:
            _floats(o.get("xyz"), 3, err, "origin.xyz", [0, 0, 0])
            _floats(o.get("rpy"), 3, err, "origin.rpy", [0, 0, 0])
        if jtype in ("revolute", "continuous", "prismatic", "planar"):
            ax = el.find("axis")
            v = _floats(ax.get("xyz") if ax is not None else None, 3, err, "axis.xyz",
                        [1.0, 0.0, 0.0])
            if math.sqrt(sum(x * x for x in v)) < 1e-12:
                raise err(f"the axis [{', '.join(f'{x:g}' for x in v)}] has zero length",
                          "axis.xyz")
        dyn = el.find("dynamics")
        if dyn is not None:
            for a in ("damping", "friction", "armature"):
                if dyn.get(a) is not None and _float_attr(dyn, a, err, f"dynamics.{a}") < 0:
                    raise err(f"must be zero or positive, found {dyn.get(a)}", f"dynamics.{a}")
        if jtype in ("revolute", "prismatic"):
            lim = el.find("limit")
            if lim is None:
                raise err(f"a {jtype} joint needs <limit> (URDF); use type 'continuous' for "
                          "an unlimited revolute joint", "limit")
        t.joints[name] = el
        t.jtype[name] = jtype
        t.parent_of[child] = name
        t.jparent[name] = links["parent"]
        t.jchild[name] = child
    roots = [n for n in t.links if n not in t.parent_of]
    if not roots:
        raise InputError("the joints form a cycle: " + _cycle(t, next(iter(t.links))),
                         source=source)
    # every link must be reachable from a root; the rest sit on a cycle
    children: dict[str, list[str]] = {}
    for j, p in t.jparent.items():
        children.setdefault(p, []).append(t.jchild[j])
    seen, stack = set(), list(roots)
    while stack:
        n = stack.pop()
        seen.add(n)
        stack.extend(children.get(n, []))
    lost = [n for n in t.links if n not in seen]
    if lost:
        raise InputError("the joints form a cycle: " + _cycle(t, lost[0]), source=source)
    if len(roots) > 1:
        raise InputError(f"the links form {len(roots)} separate trees, with the roots "
                         f"{', '.join(roots)}; a URDF robot is one tree", source=source)
    t.root = roots[0]
    return t


def _cycle(t: _Tree, start: str) -> str:
    path, n = [start], start
    while n in t.parent_of:
        n = t.jparent[t.parent_of[n]]
        if n in path:
            path = path[path.index(n):] + [n]
            break
        path.append(n)
    return " <- ".join(f"'{x}'" for x in path) + " (link <- parent link)"


# --------------------------------------------------------------------------------------------
# chain selection and conversion

def _label(name: str, used: set) -> str:
    s = _BAD_CHARS.sub("_", name)[:64] or "x"
    if not re.match(r"[A-Za-z0-9_]", s[0]):
        s = "_" + s[:63]
    base, k = s, 2
    while s in used:
        suffix = f"_{k}"
        s = base[:64 - len(suffix)] + suffix
        k += 1
    used.add(s)
    return s


def _model_name(robot: str, path: Path) -> str:
    s = re.sub(r"[^a-z0-9_-]+", "-", (robot or path.stem).lower()).strip("-")
    return s or "urdf-robot"


def load_urdf(path_or_text: str | os.PathLike, *, base: str | None = None,
              tip: str | None = None, gravity: Sequence | None = None,
              source: str | None = None) -> Model:
    """The :class:`Model` of the chain base → tip of a URDF file (or URDF text).

    ``base``/``tip``: link names (module docstring); ``gravity``: a 3-vector in the base frame
    (numbers or expressions), default ``[0, 0, -9.81]``.
    """
    text_given = isinstance(path_or_text, str) and path_or_text.lstrip().startswith("<")
    if text_given:
        text, src, path = path_or_text, source or "<string>", Path("robot.urdf")
    else:
        path = Path(path_or_text)
        src = source or str(path)
        text = read_file(path, src, MAX_BYTES)
    tree = check_urdf_text(text, src)
    pin = _pin()
    try:
        pm = pin.buildModelFromXML(text)
    except Exception as exc:  # urdfdom's messages are multi-line
        msg = " ".join(str(exc).split())
        raise InputError(f"Pinocchio's URDF parser rejected the file: {msg}", source=src) from None

    for label, link in (("--base", base), ("--tip", tip)):
        if link is not None and link not in tree.links:
            raise InputError(f"{label}: the URDF has no link '{link}'; its links: "
                             + ", ".join(tree.links), source=src)
    base = base or tree.root
    if not pm.existFrame(base, pin.FrameType.BODY):
        raise InputError(f"link '{base}' is not in Pinocchio's model", source=src)
    b_joint = pm.frames[pm.getFrameId(base, pin.FrameType.BODY)].parentJoint
    children: dict[int, list[int]] = {}
    for j in range(1, pm.njoints):
        children.setdefault(pm.parents[j], []).append(j)

    def child_link(j: int) -> str:
        return tree.jchild[pm.names[j]]

    if tip is None:
        path_j, j = [], b_joint
        while True:
            kids = children.get(j, [])
            if not kids:
                break
            if len(kids) > 1:
                tips = _tips(children, b_joint, child_link)
                raise InputError(f"the URDF branches below link '{base}'; choose the chain's "
                                 f"end with --tip, one of: {', '.join(tips)}", source=src)
            j = kids[0]
            path_j.append(j)
        if not path_j:
            raise InputError(f"no movable joint below link '{base}'", source=src)
        tip = child_link(path_j[-1])
    else:
        t_joint = pm.frames[pm.getFrameId(tip, pin.FrameType.BODY)].parentJoint
        path_j, j = [], t_joint
        while j != b_joint and j != 0:
            path_j.append(j)
            j = pm.parents[j]
        if j != b_joint:
            raise InputError(f"--tip: link '{tip}' is not below the base link '{base}'",
                             source=src)
        if not path_j:
            raise InputError(f"no movable joint between link '{base}' and link '{tip}' (they "
                             "are fixed to each other)", source=src)
        path_j.reverse()

    for j in path_j:
        jn = pm.names[j]
        jel = tree.joints[jn]
        if jel.find("mimic") is not None:
            raise InputError(f"joint '{jn}': field 'mimic': mimic joints are not supported "
                             "(a chain joint must have its own coordinate)", source=src)
        if tree.jtype[jn] in ("floating", "planar"):
            raise InputError(f"joint '{jn}': field 'type': {tree.jtype[jn]} joints are not "
                             "supported (revolute, continuous, prismatic and fixed are)",
                             source=src)

    lock = [j for j in range(1, pm.njoints) if j not in path_j]
    red = pin.buildReducedModel(pm, lock, pin.neutral(pm)) if lock else pm
    data = red.createData()
    q0 = pin.neutral(red)
    pin.computeJointJacobians(red, data, q0)
    # the base frame and the joint frames, composed exactly from the parent-relative placements
    oMb = red.frames[red.getFrameId(base, pin.FrameType.BODY)].placement
    Rb = rotation_entries(oMb.rotation)
    pb = tuple(from_float(x) for x in oMb.translation)
    RbT = transpose(Rb)
    mp = matvec(RbT, pb)
    frames = {0: (RbT, tuple(-x for x in mp))}          # frame of joint 0 (universe) in base
    used_b: set = set()
    used_j: set = set()
    poses = []
    drives = []
    limits = []
    for k in range(1, red.njoints):
        jn = red.names[k]
        drives.append(_drive(tree.joints[jn].find("dynamics")))
        limits.append(_limit(tree.joints[jn].find("limit")))
        lp = red.jointPlacements[k]
        R, p = compose(frames[red.parents[k]],
                       (rotation_entries(lp.rotation),
                        tuple(from_float(x) for x in lp.translation)))
        frames[k] = (R, p)
        J = np.array(pin.getJointJacobian(red, data, k, pin.ReferenceFrame.LOCAL)).reshape(6, -1)
        S = J[:, red.idx_vs[k]]
        lin, ang = S[:3], S[3:]
        jt = "prismatic" if np.linalg.norm(ang) < 1e-12 else "revolute"
        u = lin if jt == "prismatic" else ang
        link = tree.jchild[jn]
        inertia = red.inertias[k]
        m = float(inertia.mass)
        merged = [f.name for f in red.frames
                  if f.parentJoint == k and f.type == pin.FrameType.BODY]
        if not m > 0:
            with_inertial = [n for n in merged if tree.links.get(n) is not None
                             and tree.links[n].find("inertial") is not None]
            if not with_inertial:
                raise InputError(f"link '{link}': field 'inertial': missing; the body moved by "
                                 f"joint '{jn}' (links {', '.join(merged)}) has no mass",
                                 source=src)
            raise InputError(f"link '{link}': field 'inertial.mass': the mass must be positive, "
                             f"found {m:g} (for the body moved by joint '{jn}': links "
                             f"{', '.join(merged)})", source=src)
        mass = from_float(m)
        c = tuple(from_float(x) for x in inertia.lever)
        Ic = tuple(tuple(from_float(inertia.inertia[r, s]) for s in range(3)) for r in range(3))
        axis = matvec(R, float_axis(u))
        rc = matvec(R, c)
        poses.append(PoseBody(name=_label(link, used_b), joint_name=_label(jn, used_j),
                              joint_type=jt, origin=p, axis=axis, mass=mass,
                              com=tuple(se.expand(p[i] + rc[i]) for i in range(3)),
                              inertia_com=rotate_tensor(R, Ic)))

    g = parse_gravity(ROS_GRAVITY if gravity is None else gravity, src)
    name = _model_name(tree.robot_name, path)
    title = f"{tree.robot_name or name} (URDF {path.name if not text_given else src}, " \
            f"chain {base} -> {tip})"
    tf = red.frames[red.getFrameId(tip, pin.FrameType.BODY)]
    tip_pose = compose(frames[tf.parentJoint],
                       (rotation_entries(tf.placement.rotation),
                        tuple(from_float(x) for x in tf.placement.translation)))
    model = model_from_poses(name=name, title=title, bodies=poses, gravity=g, source=src,
                             tip=tip_pose)
    if any(any(x != 0 for x in d) for d in drives):
        import dataclasses

        model = dataclasses.replace(model, bodies=tuple(
            dataclasses.replace(b, joint=dataclasses.replace(
                b.joint, viscous=Fv, coulomb=(Fc, Fc), armature=Ia))
            for b, (Fv, Fc, Ia) in zip(model.bodies, drives)))
    if any(lim is not None for lim in limits):
        import dataclasses

        model = dataclasses.replace(model, bodies=tuple(
            dataclasses.replace(b, joint=dataclasses.replace(b.joint, limits=lim))
            for b, lim in zip(model.bodies, limits)))
    return model


def _limit(el) -> tuple | None:
    """(q_lo, q_hi, q̇_max) of a joint's ``<limit lower upper velocity>`` (None each where not
    given, ``lower`` = ``upper`` meaning no position limits, ``velocity`` ≤ 0 none); None
    without ``<limit>``."""
    if el is None:
        return None

    def get(a):
        try:
            return float(el.get(a)) if el.get(a) is not None else None
        except ValueError:
            return None
    lo, hi, v = get("lower"), get("upper"), get("velocity")
    if lo is None or hi is None or not lo < hi:
        lo = hi = None
    if v is not None and not v > 0:
        v = None
    return None if lo is None and v is None else (lo, hi, v)


def _drive(el) -> tuple:
    """(F_v, F_c, I_a) of a joint's ``<dynamics damping="F_v" friction="F_c"/>`` (URDF's viscous
    and symmetric Coulomb friction) and anadyn's ``armature`` attribute; zeros when absent."""
    if el is None:
        return (se.Integer(0),) * 3
    return tuple(from_float(float(el.get(a))) if el.get(a) is not None else se.Integer(0)
                 for a in ("damping", "friction", "armature"))


def _tips(children: dict, start: int, child_link) -> list[str]:
    out, stack = [], [start]
    while stack:
        j = stack.pop()
        kids = children.get(j, [])
        if not kids and j != start:
            out.append(child_link(j))
        stack.extend(kids)
    return sorted(out)


__all__ = ["load_urdf", "check_urdf_text", "ROS_GRAVITY"]
