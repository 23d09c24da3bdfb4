"""The immutable robot model.

A :class:`Model` is what every later stage reads; it never changes after loading.  Conventions
(DESIGN.md): SI units; every body frame is parallel to the base frame at q = 0; joint j leads
from body j−1 into body j; its axis a_j is a constant unit vector of frame j−1 (equal to its
components in frame j); the inertia tensor of body i is taken about its pole O_i in frame i and
stored as the physical tensor, whose off-diagonal entries are −I^{xy}, −I^{xz}, −I^{yz} with the
paper's products of inertia.  The mass centre enters only through the first mass moment
``first_moment`` = m_oi·O_iC_i = m_ci·c_i (frame i), which is all the dynamics need.

The parallel-axis theorem (Huygens–Steiner) lives here, once: :func:`parallel_axis` is the
tensor m(|d|²E − d dᵀ) of a point mass m at d, and every reader, writer and numeric model moves
tensors between the pole and the mass centre with it.

A model shows itself: ``repr(model)`` is one line, :meth:`Model.summary` a text table, and in a
notebook ``_repr_html_`` / ``_repr_latex_`` give a table of the bodies.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Mapping

import numpy as np
import symengine as se

from anadyn.errors import InputError
from anadyn.model.joints import JointType

Vec3 = tuple[se.Basic, se.Basic, se.Basic]
Mat3 = tuple[Vec3, Vec3, Vec3]


def parallel_axis(mass, d=None, *, first_moment=None) -> tuple:
    """The inertia tensor about a point O of a point mass m at d = OC (3×3 tuples):

        m(|d|²E − d dᵀ)  =  (|f|²E − f fᵀ)/m   with f = m d, the first moment,

    given either ``d`` or ``first_moment`` (the form that keeps the input exact).  Steiner's
    theorem: I_O = I_C + parallel_axis(m, d).  Entries are expanded SymEngine expressions for
    symbolic input and plain floats for float input.
    """
    if (d is None) == (first_moment is None):
        raise TypeError("give exactly one of d and first_moment")
    if d is not None:
        v, scale = tuple(d), (lambda e: mass * e)
    else:
        v, scale = tuple(first_moment), (lambda e: e / mass)
    v2 = sum(c * c for c in v)

    def entry(i: int, j: int):
        e = scale((v2 if i == j else 0) - v[i] * v[j])
        return se.expand(e) if isinstance(e, se.Basic) else e

    return tuple(tuple(entry(i, j) for j in range(3)) for i in range(3))


def _shifted(tensor, shift, sign: int) -> tuple:
    def entry(x, y):
        e = x + y if sign > 0 else x - y
        return se.expand(e) if isinstance(e, se.Basic) else e

    return tuple(tuple(entry(tensor[i][j], shift[i][j]) for j in range(3)) for i in range(3))


def inertia_about_pole(inertia_com, mass, d) -> tuple:
    """I_O = I_C + m(|d|²E − d dᵀ), d = OC (the parallel-axis theorem)."""
    return _shifted(inertia_com, parallel_axis(mass, d), +1)


def inertia_about_com(inertia_pole, mass, d=None, *, first_moment=None) -> tuple:
    """I_C = I_O − m(|d|²E − d dᵀ) = I_O − (|f|²E − f fᵀ)/m (the parallel-axis theorem)."""
    return _shifted(inertia_pole, parallel_axis(mass, d, first_moment=first_moment), -1)


_ZERO = se.Integer(0)


@dataclass(frozen=True)
class Joint:
    """Joint j: its type, unit axis a_j (frame j−1), for a screw pair the pitch h, and its drive:
    the armature I_a,j (rotor inertia reflected to the joint, e.g. G²·J_m, added to H_jj) and the
    friction F_j(q̇_j) = F_v,j q̇_j + F_c+,j [q̇_j > 0] − F_c−,j [q̇_j < 0] (viscous ``viscous``,
    Coulomb ``coulomb`` = (F_c+, F_c−); zero at q̇_j = 0).  All zero: a joint without a drive.
    ``limits`` = (q_lo, q_hi, q̇_max), floats or None where not given (None: no limits given);
    the dynamics never read them (trajectory design does, :mod:`anadyn.numeric.excite`)."""

    type: JointType
    axis: Vec3
    pitch: se.Basic | None = None
    name: str = ""
    armature: se.Basic = _ZERO
    viscous: se.Basic = _ZERO
    coulomb: tuple = (_ZERO, _ZERO)     # (F_c+, F_c−)
    limits: tuple | None = None         # (q_lo, q_hi, dq_max), floats or None each

    @property
    def has_drive(self) -> bool:
        """Whether the joint has an armature or friction (any of them not identically zero)."""
        return any(se.sympify(x) != 0 for x in (self.armature, self.viscous, *self.coulomb))

    @property
    def has_friction(self) -> bool:
        """Whether F_j(q̇_j) is not identically zero."""
        return any(se.sympify(x) != 0 for x in (self.viscous, *self.coulomb))

    @property
    def rho(self) -> se.Basic:
        """ρ_j with R_j = offset_j + ρ_j q_j a_j (0 revolute, 1 prismatic, h/2π helical)."""
        return self.type.rho(self.pitch)


@dataclass(frozen=True)
class Body:
    """Body i with the joint that leads into it."""

    name: str
    joint: Joint
    offset: Vec3            # constant part of R_i = O_{i-1}O_i, frame i−1
    mass: se.Basic          # m_oi
    first_moment: Vec3      # m_oi · O_iC_i  (= m_ci c_i), frame i
    inertia: Mat3           # tensor about O_i, frame i (off-diagonals −I^{xy}, …)
    #: for anadyn's re-expressed models only (code generation, :func:`~anadyn.dynamics.regroup.
    #: reframe`): frame i is turned against the convention, D_i = B_i Rot(a_i, q_i + θ_i) with
    #: ``turn`` = B_i (numbers) and ``phase`` = (cos θ_i, sin θ_i); a_i is then in frame i (in
    #: frame i−1 it is B_i a_i); offsets, first moments and tensors are in the turned frames.  None:
    #: the convention (B_i = E, θ_i = 0, frames parallel at q = 0)
    turn: Mat3 | None = None
    phase: tuple | None = None

    @property
    def com(self) -> Vec3:
        """O_iC_i = first_moment / m_oi, frame i."""
        return tuple(se.expand(se.sympify(c) / self.mass) for c in self.first_moment)

    @property
    def inertia_com(self) -> Mat3:
        """The tensor about the mass centre, I_C = I_O − (|f|²E − f fᵀ)/m, f the first moment."""
        return inertia_about_com(tuple(tuple(se.sympify(x) for x in row) for row in self.inertia),
                                 se.sympify(self.mass),
                                 first_moment=tuple(se.sympify(c) for c in self.first_moment))


@dataclass(frozen=True)
class Model:
    """A serial chain of bodies 1..N on a fixed base 0."""

    name: str
    title: str
    bodies: tuple[Body, ...]
    gravity: Vec3                      # the vector g (m/s²), base frame
    defaults: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    source: str = "<model>"
    #: bodies (1-based) whose inertia tensor is allowed to be one no rigid body can have (the
    #: file's explicit ``unrealisable: {bodies: [...], reason: ...}``), and why
    unrealisable: tuple[int, ...] = ()
    unrealisable_reason: str = ""
    #: the tip frame relative to the last body's frame: (offset t in frame N, rotation R_t from
    #: the tip frame to frame N), numbers; None for the last body's frame itself
    tool: tuple | None = None

    @property
    def tool_transform(self) -> tuple:
        """(t, R_t) of :attr:`tool`: zero and the identity when the model has no tool."""
        if self.tool is None:
            one, zero = se.Integer(1), _ZERO
            return ((zero,) * 3,
                    tuple(tuple(one if r == c else zero for c in range(3)) for r in range(3)))
        return self.tool

    @property
    def N(self) -> int:
        """N, the number of moving bodies (= joints = coordinates)."""
        return len(self.bodies)

    @property
    def has_drives(self) -> bool:
        """Whether any joint has an armature or friction (:class:`Joint`)."""
        return any(b.joint.has_drive for b in self.bodies)

    @property
    def has_friction(self) -> bool:
        """Whether any joint has friction (the vector F(q̇) is not identically zero)."""
        return any(b.joint.has_friction for b in self.bodies)

    def without_drives(self) -> "Model":
        """The rigid-body model: the same bodies with every joint's armature and friction zero
        (what Pinocchio's ``rnea``/``crba`` compute without ``armature``)."""
        if not self.has_drives:
            return self
        return replace(self, bodies=tuple(
            replace(b, joint=replace(b.joint, armature=_ZERO, viscous=_ZERO,
                                     coulomb=(_ZERO, _ZERO))) for b in self.bodies))

    # ---------------------------------------------------------------------------------------
    # showing the model

    def __repr__(self) -> str:
        joints = "".join(_JOINT_LETTER.get(b.joint.type.name, "?") for b in self.bodies)
        params = self.parameters
        shown = ", ".join(str(p) for p in params[:8]) + (", …" if len(params) > 8 else "")
        return (f"Model({self.name!r}, N={self.N}, joints={joints}, "
                f"gravity=[{', '.join(_text(g) for g in self.gravity)}], "
                f"parameters=[{shown}])")

    def _rows(self) -> list[dict[str, str]]:
        """One dict of display texts per body (the columns of :data:`_COLUMNS`)."""
        rows = []
        for i, b in enumerate(self.bodies, start=1):
            j = b.joint
            I = b.inertia
            rows.append({
                "i": str(i), "body": b.name, "joint": j.name, "type": j.type.name,
                "axis": _axis_text(j.axis),
                "pitch": _text(j.pitch) if j.pitch is not None else "",
                "offset": _vec_text(b.offset), "mass": _text(b.mass),
                "com": _vec_text(b.com) if any(se.sympify(c) != 0 for c in b.first_moment)
                else "0",
                "inertia": ", ".join(f"{k}={_text(v)}" for k, v in _inertia_entries(I)
                                     if k in ("xx", "yy", "zz") or se.sympify(v) != 0),
            })
        return rows

    def summary(self) -> str:
        """A text table of the model: title, source, gravity, parameters and one row per body
        (joint name, type, axis, pitch, offset, mass, mass centre O_iC_i and the inertia about
        the pole, products with the paper's sign), then one line per joint with a drive
        (armature, viscous and Coulomb friction)."""
        rows = self._rows()
        head = [c for c, _ in _COLUMNS]
        width = {c: max([len(t) for t, k in _COLUMNS if k == c] + [len(r[c]) for r in rows])
                 for c in head}
        titles = dict(_COLUMNS)
        lines = [f"{self.name}: {self.title}", f"source: {self.source}",
                 f"gravity: [{', '.join(_text(g) for g in self.gravity)}]",
                 "parameters: " + (", ".join(_param_text(p, self.defaults)
                                             for p in self.parameters) or "none"),
                 "  ".join(titles[c].ljust(width[c]) for c in head).rstrip()]
        lines += ["  ".join(r[c].ljust(width[c]) for c in head).rstrip() for r in rows]
        for b in self.bodies:
            j = b.joint
            if j.has_drive:
                cp, cn = j.coulomb
                c = _text(cp) if se.sympify(cp) == se.sympify(cn) else \
                    f"[{_text(cp)}, {_text(cn)}]"
                lines.append(f"drive of {j.name}: armature {_text(j.armature)}, friction "
                             f"viscous {_text(j.viscous)}, coulomb {c}")
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        """An HTML table of the bodies under the title, source, gravity and parameters
        (every text escaped)."""
        from html import escape

        params = ", ".join(_param_text(p, self.defaults) for p in self.parameters) or "none"
        out = [f"<div><strong>{escape(self.name)}</strong>: {escape(self.title)}<br>",
               f"<small>source: {escape(self.source)}; gravity: "
               f"[{escape(', '.join(_text(g) for g in self.gravity))}]; "
               f"parameters: {escape(params)}</small>",
               "<table>", "<thead><tr>"
               + "".join(f"<th>{escape(t)}</th>" for _, t in _COLUMNS) + "</tr></thead>",
               "<tbody>"]
        for r in self._rows():
            out.append("<tr>" + "".join(f"<td>{escape(r[c])}</td>" for c, _ in _COLUMNS)
                       + "</tr>")
        out += ["</tbody>", "</table>", "</div>"]
        return "\n".join(out)

    def _repr_latex_(self) -> str:
        """A LaTeX array of the bodies: i, name, joint type and axis, ρ_i, offset, m_oi,
        O_iC_i and the inertia about the pole."""
        def tex(e) -> str:
            import sympy

            e = se.sympify(e)
            if e.is_Number and not e.is_Integer:
                return _text(e)
            return sympy.latex(e._sympy_())

        def vec(v) -> str:
            return r"\left(" + ", ".join(tex(c) for c in v) + r"\right)"

        lines = [r"\begin{array}{rllllll}",
                 r"\multicolumn{7}{l}{\text{" + _tex_text(f"{self.name}: {self.title}")
                 + r"}}\\",
                 r"\multicolumn{7}{l}{\mathbf{g} = " + vec(self.gravity) + r"}\\",
                 r"i & \text{body} & \text{joint} & a_i & \text{offset} & m_{oi} & "
                 r"O_iC_i,\ I_{O_i}\\ \hline"]
        for i, b in enumerate(self.bodies, start=1):
            j = b.joint
            jt = f"\\text{{{_tex_text(j.type.name)}}}" + (
                f",\\ h = {tex(j.pitch)}" if j.pitch is not None else "")
            ent = ", ".join(f"I^{{{k}}} = {tex(v)}" for k, v in _inertia_entries(b.inertia)
                            if k in ("xx", "yy", "zz") or se.sympify(v) != 0)
            lines.append(f"{i} & \\text{{{_tex_text(b.name)}}} & {jt} & "
                         f"{vec(j.axis)} & {vec(b.offset)} & {tex(b.mass)} & "
                         f"{vec(b.com)};\\ {ent}\\\\")
        lines.append(r"\end{array}")
        return "$$" + "\n".join(lines) + "$$"

    @property
    def parameters(self) -> tuple[se.Symbol, ...]:
        """Every free symbol of the model, sorted by name (the order of ``p[]`` in generated
        code)."""
        syms: set = set()
        for b in self.bodies:
            j = b.joint
            for e in (*j.axis, j.pitch or se.Integer(0), j.armature, j.viscous, *j.coulomb,
                      *b.offset, b.mass,
                      *b.first_moment, *(x for row in b.inertia for x in row)):
                syms |= se.sympify(e).free_symbols
        for e in self.gravity:
            syms |= se.sympify(e).free_symbols
        if self.tool is not None:
            for e in (*self.tool[0], *(x for row in self.tool[1] for x in row)):
                syms |= se.sympify(e).free_symbols
        return tuple(sorted(syms, key=lambda s: str(s)))

    def parameter_values(self, values: Mapping[str, float] | None = None) -> dict[str, float]:
        """Numeric values of every parameter: the model's defaults overridden by ``values``.

        Raises InputError naming a value given for a name that is not a parameter of the model
        (a misspelling), or the first parameter left without a value.
        """
        known = {str(s) for s in self.parameters}
        unknown = sorted(k for k in (values or {}) if k not in known)
        if unknown:
            raise InputError(
                f"'{unknown[0]}' is not a parameter of {self.name} (its parameters: "
                f"{', '.join(sorted(known)) or 'none'})", source=self.source)
        merged = dict(self.defaults)
        merged.update(values or {})
        missing = [str(s) for s in self.parameters if str(s) not in merged]
        if missing:
            raise InputError(
                f"parameter '{missing[0]}' has no value: give it with --param {missing[0]}=VALUE"
                + (f" (also missing: {', '.join(missing[1:])})" if len(missing) > 1 else ""),
                source=self.source)
        return {str(s): float(merged[str(s)]) for s in self.parameters}

    def numeric(self, values: Mapping[str, float] | None = None) -> "NumericModel":
        """The model with every parameter replaced by a number (defaults, then ``values``)."""
        vals = self.parameter_values(values)
        sub = {se.Symbol(k): v for k, v in vals.items()}

        def num(e) -> float:
            return float(se.sympify(e).subs(sub).evalf())

        def vec(v):
            return np.array([num(x) for x in v], dtype=float)

        return NumericModel(
            name=self.name,
            types=tuple(b.joint.type.name for b in self.bodies),
            axis=np.array([vec(b.joint.axis) for b in self.bodies]).reshape(self.N, 3),
            rho=np.array([num(b.joint.rho) for b in self.bodies]),
            offset=np.array([vec(b.offset) for b in self.bodies]).reshape(self.N, 3),
            mass=np.array([num(b.mass) for b in self.bodies]),
            first_moment=np.array([vec(b.first_moment) for b in self.bodies]).reshape(self.N, 3),
            inertia=np.array([[vec(r) for r in b.inertia]
                              for b in self.bodies]).reshape(self.N, 3, 3),
            gravity=vec(self.gravity),
            armature=np.array([num(b.joint.armature) for b in self.bodies]),
            viscous=np.array([num(b.joint.viscous) for b in self.bodies]),
            coulomb=np.array([[num(c) for c in b.joint.coulomb]
                              for b in self.bodies]).reshape(self.N, 2),
            tool_offset=vec(self.tool_transform[0]),
            tool_rotation=np.array([vec(r) for r in self.tool_transform[1]]),
        )


@dataclass(frozen=True)
class NumericModel:
    """The same chain with numbers only (arrays indexed by body, 0-based)."""

    name: str
    types: tuple[str, ...]
    axis: np.ndarray          # (N, 3) unit axes a_j, frame j−1
    rho: np.ndarray           # (N,)   R_j = offset_j + rho_j q_j a_j
    offset: np.ndarray        # (N, 3) frame j−1
    mass: np.ndarray          # (N,)
    first_moment: np.ndarray  # (N, 3) m_oi O_iC_i, frame i
    inertia: np.ndarray       # (N, 3, 3) about the pole, frame i
    gravity: np.ndarray       # (3,) base frame
    armature: np.ndarray | None = None   # (N,) I_a,j (None: no drives)
    viscous: np.ndarray | None = None    # (N,) F_v,j
    coulomb: np.ndarray | None = None    # (N, 2) (F_c+,j, F_c−,j)
    tool_offset: np.ndarray | None = None    # (3,) tip origin from O_N, frame N
    tool_rotation: np.ndarray | None = None  # (3, 3) tip frame → frame N

    @property
    def N(self) -> int:
        """N, the number of moving bodies."""
        return len(self.types)

    @property
    def Ia(self) -> np.ndarray:
        """(N,) the armatures I_a,j (zeros when the model has none)."""
        return np.zeros(self.N) if self.armature is None else np.asarray(self.armature, float)

    def friction(self, dq) -> np.ndarray:
        """F(q̇) (…, N): F_j = F_v,j q̇_j + F_c+,j [q̇_j > 0] − F_c−,j [q̇_j < 0]."""
        dq = np.asarray(dq, dtype=float)
        Fv = np.zeros(self.N) if self.viscous is None else self.viscous
        Fc = np.zeros((self.N, 2)) if self.coulomb is None else self.coulomb
        return Fv * dq + np.where(dq > 0, Fc[:, 0], 0.0) - np.where(dq < 0, Fc[:, 1], 0.0)

    @property
    def rotates(self) -> np.ndarray:
        """(N,) booleans: joint j rotates (revolute or helical; not prismatic)."""
        return np.array([t != "prismatic" for t in self.types])

    @property
    def com(self) -> np.ndarray:
        """(N, 3) pole-to-mass-centre vectors O_iC_i in frame i."""
        return self.first_moment / self.mass[:, None]

    @property
    def inertia_com(self) -> np.ndarray:
        """(N, 3, 3) inertia tensors about the mass centres, frame i (parallel-axis theorem)."""
        com = self.com
        return np.array([inertia_about_com(self.inertia[i], float(self.mass[i]), com[i])
                         for i in range(self.N)], dtype=float).reshape(self.N, 3, 3)


# ------------------------------------------------------------------------------------------------
# display helpers

_JOINT_LETTER = {"revolute": "R", "prismatic": "P", "helical": "H"}
_COLUMNS = (("i", "i"), ("body", "body"), ("joint", "joint"), ("type", "type"), ("axis", "axis"),
            ("pitch", "pitch"), ("offset", "offset"), ("mass", "mass"), ("com", "com O_iC_i"),
            ("inertia", "inertia about the pole"))
_AXIS_NAMES = {(1, 0, 0): "x", (-1, 0, 0): "-x", (0, 1, 0): "y", (0, -1, 0): "-y",
               (0, 0, 1): "z", (0, 0, -1): "-z"}


def _text(e) -> str:
    """A value for display: a number to 6 significant digits, an expression as written."""
    e = se.sympify(e)
    if e.is_Number and not e.is_Integer:
        return f"{float(e):.6g}"
    return str(e)


def _vec_text(v) -> str:
    return "[" + ", ".join(_text(c) for c in v) + "]"


def _axis_text(a) -> str:
    key = tuple(se.sympify(c) for c in a)
    if all(c.is_Integer for c in key) and tuple(int(c) for c in key) in _AXIS_NAMES:
        return _AXIS_NAMES[tuple(int(c) for c in key)]
    return _vec_text(a)


def _inertia_entries(I) -> list[tuple[str, se.Basic]]:
    """The six entries of a stored tensor as a description writes them (xy = −I[0][1], …)."""
    return [("xx", I[0][0]), ("yy", I[1][1]), ("zz", I[2][2]),
            ("xy", se.expand(-se.sympify(I[0][1]))), ("xz", se.expand(-se.sympify(I[0][2]))),
            ("yz", se.expand(-se.sympify(I[1][2])))]


def _param_text(p, defaults) -> str:
    return f"{p} = {defaults[str(p)]:g}" if str(p) in defaults else str(p)


_TEX_SPECIAL = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#",
                "_": r"\_", "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}",
                "^": r"\textasciicircum{}"}


def _tex_text(s: str) -> str:
    """Text for ``\\text{…}``: LaTeX's special characters escaped."""
    return "".join(_TEX_SPECIAL.get(ch, ch) for ch in s)
