"""Reading the fields of a description: the one module every reader shares.

Readers (:mod:`~anadyn.model.io.description`, :mod:`~anadyn.model.io.dh`,
:mod:`~anadyn.model.io.urdf`) never import each other; what they have in common is here:

* the error context :class:`Context` (the file, the body by 1-based index and name, the dotted
  field), so that every error is one :class:`~anadyn.errors.InputError` line naming them;
* reading files (UTF-8 text with a size limit) and YAML text (PyYAML's safe loader, duplicate
  keys refused);
* reading values: every number or expression through the safe parser
  :func:`anadyn.model.expr.parse_expr`; 3-vectors; unit axes (``x|y|z|-x|-y|-z`` or a numeric
  3-vector, normalised exactly); names; the header fields ``name``, ``title``, ``gravity``,
  ``defaults``; a mass (positive when numeric); a mass centre; an inertia block (six entries,
  products with the paper's sign, and where it is taken);
* reading a parser's doubles (URDF) as the short decimals they most likely were, and gravity
  given as ``"gx,gy,gz"`` on the command line.
"""
from __future__ import annotations

import difflib
import math
import os
import re
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping, Sequence

import numpy as np
import symengine as se
import yaml

from anadyn.errors import InputError
from anadyn.model.expr import check_name, is_numeric, number, parse_expr, to_float
from anadyn.model.poses import snap_component

MODEL_NAME_RE = re.compile(r"^[a-z0-9_-]+$")
LABEL_RE = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}$")   # body and joint names
MAX_TEXT = 1_000_000          # characters of a YAML description
GRAVITY_KEYS = ("axis", "value")
COM_KEYS = ("direction", "distance", "moment")
INERTIA_KEYS = ("xx", "yy", "zz", "xy", "xz", "yz", "at")

ZERO = se.Integer(0)
AXES: dict[str, tuple[se.Basic, se.Basic, se.Basic]] = {}
for _k, _v in {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}.items():
    AXES[_k] = AXES["+" + _k] = tuple(se.Integer(c) for c in _v)
    AXES["-" + _k] = tuple(se.Integer(-c) for c in _v)
AXIS_NAMES = "x, y, z, -x, -y, -z"
COMPONENTS = ("x", "y", "z")


# --------------------------------------------------------------------------------------------
# where we are

class Context:
    """Where a reader is: the file, the body (1-based) and its name; errors name all three."""

    def __init__(self, source: str, body: int | None = None, body_name: str | None = None):
        self.source, self.body, self.body_name = source, body, body_name

    def where(self, field: str | None) -> dict:
        """The location fields of an InputError here (source, body, body name, field)."""
        return {"source": self.source, "body": self.body, "body_name": self.body_name,
                "field": field}

    def error(self, message: str, field: str | None = None) -> InputError:
        """An InputError with ``message`` naming this file, body and ``field``."""
        return InputError(message, **self.where(field))

    def expr(self, value: Any, field: str) -> se.Basic:
        """A number or expression through the safe parser."""
        return parse_expr(value, where=self.where(field))


def kind(x: Any) -> str:
    """What a value is, for an error message ("a mapping", "the text 'abc'", …)."""
    if x is None:
        return "nothing"
    if isinstance(x, bool):
        return f"the boolean {x}"
    if isinstance(x, dict):
        return "a mapping"
    if isinstance(x, (list, tuple)):
        return f"a list of {len(x)}"
    if isinstance(x, str):
        return f"the text {x!r}" if len(x) < 40 else "a text"
    return f"{type(x).__name__} {x!r}"


def join(prefix: str, key: str) -> str:
    """The dotted field path ``prefix.key`` (``key`` alone at the top)."""
    return f"{prefix}.{key}" if prefix else key


# --------------------------------------------------------------------------------------------
# files and YAML

def read_file(path: Path, source: str, max_bytes: int | None = None) -> str:
    """The UTF-8 text of a file; InputError "no such file", "not UTF-8 text", too large, …"""
    if not path.is_file():
        raise InputError("no such file", source=source)
    try:
        if max_bytes is not None and path.stat().st_size > max_bytes:
            raise InputError(f"the file is larger than {max_bytes} bytes", source=source)
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as err:
        raise InputError(f"the file is not UTF-8 text ({err.reason} at byte {err.start})",
                         source=source) from None
    except OSError as err:
        raise InputError(f"cannot read the file: {err.strerror or err}", source=source) from None


class _YamlLoader(yaml.SafeLoader):
    """PyYAML's safe loader, refusing duplicate keys (a silent overwrite is a typo nobody sees)."""


def _construct_mapping(loader: _YamlLoader, node: yaml.MappingNode, deep: bool = False):
    loader.flatten_mapping(node)
    out = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=deep)
        try:
            hash(key)
        except TypeError:
            raise yaml.constructor.ConstructorError(
                None, None, "a mapping key must be a plain value", key_node.start_mark) from None
        if key in out:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark)
        out[key] = loader.construct_object(value_node, deep=deep)
    return out


_YamlLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def parse_yaml_text(text: str, source: str) -> Any:
    """The Python data of a YAML text (duplicate keys refused); InputError with line/column."""
    if len(text) > MAX_TEXT:
        raise InputError(f"the description is {len(text)} characters long; at most {MAX_TEXT} "
                         "are allowed", source=source)
    try:
        return yaml.load(text, Loader=_YamlLoader)  # noqa: S506 - a SafeLoader
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        what = err.problem or err.context or "invalid YAML"
        raise InputError(f"YAML syntax error{at}: {what}", source=source) from None
    except yaml.YAMLError as err:
        raise InputError(f"YAML syntax error: {err}", source=source) from None
    except RecursionError:
        raise InputError("YAML syntax error: the document is nested too deeply",
                         source=source) from None


def is_yaml_path(x: Any) -> bool:
    """True for a path-like, or a one-line string ending in .yaml/.yml or naming a file."""
    if isinstance(x, os.PathLike):
        return True
    if isinstance(x, str) and "\n" not in x and len(x) < 4096:
        return x.lower().endswith((".yaml", ".yml")) or os.path.isfile(x)
    return False


def read_yaml(path_or_text: str | os.PathLike | bytes, source: str | None = None
              ) -> tuple[Any, str]:
    """(data, source) of a YAML file path or YAML text (:func:`is_yaml_path` decides).

    A file's source is ``source`` or its path; text's is ``source`` or ``"<string>"``.
    """
    if isinstance(path_or_text, bytes):
        path_or_text = path_or_text.decode("utf-8", errors="replace")
    if is_yaml_path(path_or_text):
        path = Path(path_or_text)
        src = source or str(path)
        text = read_file(path, src)
    elif isinstance(path_or_text, str):
        text, src = path_or_text, source or "<string>"
    else:
        raise InputError(f"expected a path or YAML text, got {type(path_or_text).__name__}",
                         source=source)
    return parse_yaml_text(text, src), src


# --------------------------------------------------------------------------------------------
# values

def mapping(ctx: Context, data: Any, allowed: tuple[str, ...], field: str, what: str) -> dict:
    """``data`` itself, checked to be a mapping with text keys among ``allowed``."""
    if not isinstance(data, dict):
        raise ctx.error(f"expected {what}, found {kind(data)}", field or None)
    for key in data:
        if not isinstance(key, str):
            raise ctx.error(f"field names must be text, found {kind(key)}; allowed: "
                            + ", ".join(allowed), field or None)
        if key not in allowed:
            close = difflib.get_close_matches(key, allowed, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ctx.error(f"unknown field '{key}'{hint}; allowed: " + ", ".join(allowed),
                            join(field, key))
    return data


def required(ctx: Context, data: dict, key: str, field: str, what: str = "") -> Any:
    """``data[key]``; InputError "missing required field" when absent or null."""
    if key not in data or data[key] is None:
        raise ctx.error("missing required field" + (f" ({what})" if what else ""),
                        join(field, key))
    return data[key]


def vector(ctx: Context, value: Any, field: str) -> tuple[se.Basic, se.Basic, se.Basic]:
    """A 3-vector [x, y, z] of numbers or expressions."""
    if not isinstance(value, (list, tuple)):
        raise ctx.error(f"expected a 3-vector [x, y, z], found {kind(value)}", field)
    if len(value) != 3:
        raise ctx.error(f"expected a 3-vector [x, y, z], found a list of {len(value)}", field)
    return tuple(ctx.expr(v, f"{field}.{c}") for v, c in zip(value, COMPONENTS))


def unit(ctx: Context, value: Any, field: str) -> tuple[se.Basic, se.Basic, se.Basic]:
    """An axis name (x|y|z|-x|-y|-z) or a numeric 3-vector, normalised exactly.

    A vector of decimals whose length is 1 within 1e-12 but not exactly (a unit vector written
    to double precision) is normalised in floating point instead.
    """
    if isinstance(value, str):
        key = value.strip()
        if key in AXES:
            return AXES[key]
        raise ctx.error(f"expected one of {AXIS_NAMES} or a numeric 3-vector, found {value!r}",
                        field)
    if not isinstance(value, (list, tuple)):
        raise ctx.error(f"expected one of {AXIS_NAMES} or a numeric 3-vector, found "
                        f"{kind(value)}", field)
    v = vector(ctx, value, field)
    for c, comp in zip(v, COMPONENTS):
        if not is_numeric(c):
            names = ", ".join(sorted(str(s) for s in c.free_symbols))
            raise ctx.error(f"the direction must be numeric; component {comp} = {c} holds the "
                            f"parameter(s) {names}", field)
    n2 = se.expand(sum((c * c for c in v), ZERO))
    if n2 == 0 or to_float(n2) <= 1e-24:
        raise ctx.error(f"the direction [{', '.join(map(str, v))}] has zero length", field)
    if n2 == 1:
        return v
    if abs(to_float(n2) - 1) <= 1e-12 and all(c.is_Rational or c.is_Integer for c in v):
        # a unit vector written to double precision (an imported axis): normalised in floating
        # point, since an exact square root of its long rational length helps nobody
        f = [to_float(c) for c in v]
        n = math.sqrt(sum(x * x for x in f))
        return tuple(se.RealDouble(x / n) for x in f)
    n = se.sqrt(n2)
    return tuple(se.expand(c / n) for c in v)


def positive(ctx: Context, e: se.Basic, field: str, what: str, strict: bool) -> None:
    """InputError when a numeric ``e`` is ≤ 0 (``strict``) or < 0; symbolic ``e`` passes."""
    if is_numeric(e):
        x = to_float(e)
        if (x <= 0) if strict else (x < 0):
            rel = "positive" if strict else "zero or positive"
            raise ctx.error(f"{what} must be {rel}, found {e}", field)


def label(ctx: Context, value: Any, field: str) -> str:
    """A body or joint name: 1–64 of [A-Za-z0-9_.-], not starting with '.' or '-'."""
    if not isinstance(value, str) or not LABEL_RE.match(value):
        raise ctx.error(f"a name must be 1–64 letters, digits, '_', '-' or '.', starting with a "
                        f"letter, digit or '_'; found {kind(value)}", field)
    return value


def model_name(ctx: Context, data: dict) -> str:
    """The required ``name``: [a-z0-9_-]+."""
    name = required(ctx, data, "name", "", "the robot's name, [a-z0-9_-]+")
    if not isinstance(name, str) or not MODEL_NAME_RE.match(name):
        raise ctx.error(f"a robot name is lower-case letters, digits, '_' and '-'; found "
                        f"{kind(name)}", "name")
    return name


def title(ctx: Context, data: dict, name: str) -> str:
    """The optional ``title`` (default: the name), white space collapsed."""
    t = data.get("title")
    if t is None:
        return name
    if not isinstance(t, str):
        raise ctx.error(f"expected a text, found {kind(t)}", "title")
    return " ".join(t.split())


def gravity(ctx: Context, value: Any, default: Any) -> tuple[se.Basic, se.Basic, se.Basic]:
    """``gravity``: {axis: -y, value: g} (either part defaults to ``default``'s when that is a
    mapping) or a 3-vector [gx, gy, gz]; absent means ``default``."""
    if value is None:
        value = default
    if isinstance(value, (list, tuple)):
        return vector(ctx, value, "gravity")
    data = mapping(ctx, value, GRAVITY_KEYS, "gravity",
                   "a mapping {axis: -y, value: g} or a 3-vector [gx, gy, gz]")
    fallback = default if isinstance(default, dict) else {"axis": "-y", "value": "g"}
    axis = unit(ctx, data.get("axis", fallback["axis"]), "gravity.axis")
    g = ctx.expr(data.get("value", fallback["value"]), "gravity.value")
    return tuple(g * a for a in axis)


UNREALISABLE_KEYS = ("bodies", "reason")


def unrealisable(ctx: Context, value: Any, n_bodies: int) -> tuple[tuple[int, ...], str]:
    """The optional opt-in ``unrealisable: {bodies: [j, ...], reason: "..."}``: the bodies
    (1..N) whose inertia may be one no rigid body has, and the required reason (a text)."""
    if value is None:
        return (), ""
    what = "a mapping {bodies: [j, ...], reason: \"why (e.g. the published values)\"}"
    data = mapping(ctx, value, UNREALISABLE_KEYS, "unrealisable", what)
    raw = required(ctx, data, "bodies", "unrealisable", "a list of body numbers 1..N")
    if not isinstance(raw, list) or not raw or not all(
            isinstance(j, int) and not isinstance(j, bool) and 1 <= j <= n_bodies for j in raw):
        raise ctx.error(f"expected a non-empty list of body numbers 1..{n_bodies}, found "
                        f"{kind(raw)}", "unrealisable.bodies")
    reason = data.get("reason")
    if not isinstance(reason, str) or not reason.strip():
        raise ctx.error(f"expected a text saying why (e.g. the published values), found "
                        f"{kind(reason)}", "unrealisable.reason")
    return tuple(sorted(set(raw))), " ".join(reason.split())


def defaults(ctx: Context, value: Any) -> Mapping[str, float]:
    """``defaults``: parameter names to finite numbers."""
    if value is None:
        return MappingProxyType({})
    if not isinstance(value, dict):
        raise ctx.error(f"expected a mapping of parameter names to numbers, found {kind(value)}",
                        "defaults")
    out: dict[str, float] = {}
    for key, v in value.items():
        field = f"defaults.{key}"
        check_name(key, ctx.where(field), what="parameter")
        if isinstance(v, bool) or not isinstance(v, (int, float, str)):
            raise ctx.error(f"a default value must be a number, found {kind(v)}", field)
        e = ctx.expr(v, field)
        if not is_numeric(e):
            raise ctx.error(f"a default value must be a number, found {v!r}", field)
        x = to_float(e)
        if not math.isfinite(x):
            raise ctx.error(f"a default value must be a finite number, found {v!r}", field)
        out[key] = x
    return MappingProxyType(out)


def mass(ctx: Context, data: dict, what: str = "m_oi, a number or an expression") -> se.Basic:
    """The required ``mass``, positive when numeric."""
    m = ctx.expr(required(ctx, data, "mass", "", what), "mass")
    positive(ctx, m, "mass", "the mass", strict=True)
    return m


def com(ctx: Context, value: Any, m: se.Basic, *, directional: bool = True):
    """(first_moment, d) of a ``com`` field, d = O_iC_i and first_moment = m d.

    ``com`` is a 3-vector [x, y, z] (d), or, when ``directional``, {direction: u, distance: l}
    (d = l u) or {direction: u, moment: m_c} (first moment m_c u, the paper's m_ci).  Absent:
    the mass centre is at the origin.
    """
    if value is None:
        z = (ZERO, ZERO, ZERO)
        return z, z
    if isinstance(value, (list, tuple)) or not directional:
        d = vector(ctx, value, "com")
        return tuple(m * c for c in d), d
    data = mapping(ctx, value, COM_KEYS, "com",
                   "a 3-vector [x, y, z], or {direction: ..., distance: ...} or "
                   "{direction: ..., moment: ...}")
    u = unit(ctx, required(ctx, data, "direction", "com", f"one of {AXIS_NAMES} or a 3-vector"),
             "com.direction")
    has_d = data.get("distance") is not None
    has_m = data.get("moment") is not None
    if has_d == has_m:
        raise ctx.error("give exactly one of 'distance' (|O_iC_i|, m) and 'moment' "
                        "(m_ci = mass*distance, kg*m)" + (", not both" if has_d else ""), "com")
    if has_d:
        dist = ctx.expr(data["distance"], "com.distance")
        positive(ctx, dist, "com.distance", "the distance", strict=False)
        d = tuple(dist * c for c in u)
        return tuple(m * dist * c for c in u), d
    mom = ctx.expr(data["moment"], "com.moment")
    positive(ctx, mom, "com.moment", "the first mass moment", strict=False)
    return tuple(mom * c for c in u), tuple(mom / m * c for c in u)


def inertia(ctx: Context, value: Any, ats: tuple[str, str], expected: str):
    """(tensor, at) of an ``inertia`` mapping: the physical tensor [[xx, −xy, −xz],
    [−xy, yy, −yz], [−xz, −yz, zz]] (products with the paper's sign; xx, yy, zz required and
    ≥ 0 when numeric, the products default to 0) and its ``at``, one of ``ats`` (the first is
    the default)."""
    data = mapping(ctx, value, INERTIA_KEYS, "inertia", expected)
    e = {}
    for k in INERTIA_KEYS[:6]:
        if k in ("xx", "yy", "zz"):
            e[k] = ctx.expr(required(ctx, data, k, "inertia", "a moment of inertia"),
                            f"inertia.{k}")
            positive(ctx, e[k], f"inertia.{k}", "a moment of inertia", strict=False)
        else:
            e[k] = ctx.expr(data[k], f"inertia.{k}") if data.get(k) is not None else ZERO
    at = data.get("at", ats[0])
    if at not in ats:
        raise ctx.error(f"expected '{ats[0]}' or '{ats[1]}', found {kind(at)}", "inertia.at")
    t = ((e["xx"], -e["xy"], -e["xz"]),
         (-e["xy"], e["yy"], -e["yz"]),
         (-e["xz"], -e["yz"], e["zz"]))
    return t, at


# --------------------------------------------------------------------------------------------
# a parser's doubles and the command line's gravity

def from_float(x: float) -> se.Basic:
    """A float read from a parser (Pinocchio's doubles) as the short decimal it most likely was:
    rounded to 15 significant digits and made the exact rational that decimal spells."""
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"not a finite number: {x}")
    if x == 0.0:
        return ZERO
    return number(float(f"{x:.15g}"))


def float_axis(u: Sequence[float]) -> tuple:
    """A unit axis read as floats (a parser's output): exact when the input evidently was.

    Components within SNAP_TOL of 0, ±1, ±1/2, ±√2/2, ±√3/2 are snapped; otherwise the
    components' 15-digit decimals are used when they form an exactly unit vector (0.6, 0.8);
    otherwise the axis is the float unit vector (se.RealDouble).
    """
    f = np.asarray(u, dtype=float)
    n = float(np.linalg.norm(f))
    if not n > 1e-300:
        raise ValueError("the axis has zero length")
    f = f / n
    snapped = [snap_component(x) for x in f]
    if all(v is not None for v in snapped) and \
            se.expand(sum((v * v for v in snapped), ZERO)) == 1:
        return tuple(snapped)
    dec = tuple(from_float(x) for x in f)
    if se.expand(sum((v * v for v in dec), ZERO)) == 1:
        return dec
    return tuple(se.RealDouble(float(x)) for x in f)


def parse_gravity(value, source: str | None = None) -> tuple:
    """A gravity vector from ``"gx,gy,gz"`` or a 3-sequence of numbers or expressions (floats
    as :func:`from_float` reads them)."""
    if isinstance(value, str):
        parts = [p.strip() for p in value.split(",")]
    else:
        try:
            parts = list(value)
        except TypeError:
            parts = [value]
    if len(parts) != 3:
        raise InputError(f"--gravity expects three comma-separated values gx,gy,gz, got "
                         f"{value!r}", source=source)
    out = []
    for p, c in zip(parts, "xyz"):
        if isinstance(p, se.Basic):
            out.append(p)
        elif isinstance(p, float):
            out.append(from_float(p))
        else:
            out.append(parse_expr(p, where={"source": source, "field": f"gravity.{c}"}))
    return tuple(out)


TOOL_KEYS = ("offset", "rpy")


def rpy_matrix(r, p, y) -> tuple:
    """R = Rz(y) Ry(p) Rx(r) (URDF's roll-pitch-yaw about the fixed x, y, z axes), entries
    expanded."""
    cr, sr, cp, sp, cy, sy = (se.cos(r), se.sin(r), se.cos(p), se.sin(p), se.cos(y), se.sin(y))
    M = ((cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
         (sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
         (-sp, cp * sr, cp * cr))
    return tuple(tuple(se.expand(x) for x in row) for row in M)


def tool(ctx: Context, value: Any) -> tuple | None:
    """(t, R_t) of ``tool: {offset: [x, y, z], rpy: [roll, pitch, yaw]}`` (both optional; the
    tip frame relative to the last body's frame: offset in that frame, rotation
    Rz(yaw) Ry(pitch) Rx(roll)); None when absent.  Angles must be numeric."""
    if value is None:
        return None
    data = mapping(ctx, value, TOOL_KEYS, "tool",
                   "a mapping {offset: [x, y, z], rpy: [roll, pitch, yaw]}")
    offset = vector(ctx, data["offset"], "tool.offset") if data.get("offset") is not None \
        else (se.Integer(0),) * 3
    if data.get("rpy") is not None:
        rpy = data["rpy"]
        if not isinstance(rpy, (list, tuple)) or len(rpy) != 3:
            raise ctx.error(f"expected three angles [roll, pitch, yaw], found {kind(rpy)}",
                            "tool.rpy")
        angles = []
        for v, c in zip(rpy, ("roll", "pitch", "yaw")):
            a = ctx.expr(v, f"tool.rpy.{c}")
            if a.free_symbols:
                raise ctx.error("the tool's angles must be numeric, found "
                                f"{', '.join(sorted(map(str, a.free_symbols)))}",
                                f"tool.rpy.{c}")
            angles.append(a)
        R = rpy_matrix(*angles)
    else:
        one, zero = se.Integer(1), se.Integer(0)
        R = tuple(tuple(one if r == c else zero for c in range(3)) for r in range(3))
    return tuple(offset), R


def matrix_rpy(R) -> tuple[float, float, float]:
    """(roll, pitch, yaw) of a numeric rotation, R = Rz(yaw) Ry(pitch) Rx(roll) (the inverse of
    :func:`rpy_matrix`; pitch in [−π/2, π/2], roll = 0 at the singularity |pitch| = π/2)."""
    import math

    M = [[float(se.sympify(x).evalf()) for x in row] for row in R]
    sp = max(-1.0, min(1.0, -M[2][0]))
    pitch = math.asin(sp)
    if abs(sp) > 1 - 1e-12:
        return 0.0, pitch, math.atan2(-M[0][1], M[1][1])
    return math.atan2(M[2][1], M[2][2]), pitch, math.atan2(M[1][0], M[0][0])
