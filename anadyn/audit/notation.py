"""The meanings of the paper's names on one derived robot: a token's key → an expression.

A hand formula's names are read as tokens by :mod:`anadyn.audit.tokens`; :class:`Notation` gives
each token's key its meaning on the robot, in parameters, joint variables and s_j, c_j.  The
inertial parameters come from the model; the direction cosines from the derivation's frames
(:func:`anadyn.kinematics.frames.relative_rotation`), the quasi-velocities and
quasi-accelerations from its outward pass (:func:`anadyn.kinematics.quasi.forward`), both
written out:

===========================================  =================================================
``q_3`` ``q3``                               joint coordinate q_3
``dq3`` ``dq_3`` ``\\dot q_3`` ``\\dot{q}_3``   q̇_3;  ``ddq3``, ``\\ddot q_3``: q̈_3
``s5`` ``s_5`` ``c5`` ``c_5``                sin q_5, cos q_5
``x5z`` ``x_5^z`` ``x_{5}^{z}``              direction cosine x_5^z = x_5·z (frame-5 axis x, base z)
``x51z`` ``x_51^z`` ``x_{5,1}^{z}``          x_51^z = x_5·z_1 (frame-5 axis x, frame-1 axis z)
``w5x`` ``omega_5^x`` ``\\omega_5^x``         quasi-velocity ω_5^x (1.8)
``dw5x`` ``\\dot\\omega_5^x`` ``domega_5^x``   quasi-acceleration ω̇_5^x (1.9–1.10)
``m_o4`` ``mo4``                             mass of body 4;  ``m_c5`` ``mc5``: m_c5 = m_o5·|O_5C_5|
``m_c56`` ``mc56``                           m_c5 + m_c6 (any range k..l)
``m_4`` ``m4``                               subsystem mass m_4 = m_o4 + … + m_oN;  ``m_g4``: m_4·g
``I_5^z`` ``I5z`` ``I_5^{xy}``               moment / product of inertia of body 5 (about its pole)
``I_5^a`` ``I_5^b`` ``I_5^c``                I^z − I^y, I^x − I^z, I^y − I^x
``I_56^z`` ``I_36^y`` ``I_{3,6}^a``          sums over bodies k..l
``g``                                        gravity (the model's parameter, else |g|)
===========================================  =================================================

The paper's ``\\omega_5^{x2}`` is (ω_5^x)².  Two-digit indices mean two numbers (j, i or a
range k..l) when the robot has fewer than ten bodies; write ``x_{10,2}^z`` otherwise.

A name of the audit file's ``where:`` section, or of another entry (``g_1``, ``H_33``), wins
over these meanings; then come the model's parameters (a plain name such as ``mc5``), then the
table above, then anadyn's own named definitions (``P_2``, ``mb3x``) — the order in which
:mod:`anadyn.audit.formulas` asks.  Sines and cosines of joint angles and of their sums
(``sin(q1 + q3)``) are written in s_j, c_j by :func:`trig_to_pairs`.
"""
from __future__ import annotations

import re
from dataclasses import replace
from functools import cached_property

import symengine as se

from anadyn.kinematics.frames import relative_rotation, written_rotations
from anadyn.kinematics.quasi import forward
from anadyn.symbolic.algebra import PlainAlgebra
from anadyn.symbolic.notation import AXES
from anadyn.symbolic.trig import normal_form


def _split(digits: str, N: int, pair: bool) -> tuple[int, ...]:
    """'51' → (5, 1) (with N < 10), '5' → (5,), '10,2' → (10, 2)."""
    if "," in digits:
        parts = digits.split(",")
        if len(parts) != 2 or not all(p.isdigit() for p in parts):
            raise ValueError
        return int(parts[0]), int(parts[1])
    if len(digits) == 1:
        return (int(digits),)
    if len(digits) == 2 and N < 10:
        return int(digits[0]), int(digits[1])
    if pair:
        raise ValueError
    return (int(digits),)


def _magnitude(v) -> se.Basic:
    """|v| for a vector with one non-zero component given as ±(a symbol expression)."""
    nz = [se.sympify(x) for x in v if se.sympify(x) != 0]
    if not nz:
        return se.Integer(0)
    if len(nz) == 1:
        x = nz[0]
        if (x.is_Number and x < 0) or (x.is_Mul and x.args[0].is_Number and x.args[0] < 0):
            return -x
        return x
    return se.sqrt(se.Add(*[x ** 2 for x in nz]))


class _WrittenOut(PlainAlgebra):
    """The outward pass's algebra with nothing named: ω_j and ω̇_j come out written in full
    (expanded), the pole accelerations are left unexpanded (they are not used here)."""

    def __init__(self):
        super().__init__(defs=None, pairs=())

    def name(self, v, base: str, kind: str):
        """ω_j and ω̇_j expanded in full instead of named; any other value returned as it is."""
        return tuple(se.expand(x) for x in v) if kind in ("omega", "domega") else v


class UnknownName(Exception):
    """A name with no meaning on this robot (the message says why)."""


class Notation:
    """The meanings of the table in the module docstring on one derived robot ``dyn``."""

    def __init__(self, dyn):
        self.dyn = dyn
        self.model = dyn.model
        self.N = dyn.N
        self.params = {str(s): s for s in dyn.params}
        it = iter(dyn.frames.pairs)
        self.trig = {}
        for j, b in enumerate(self.model.bodies, start=1):
            if b.joint.type.rotates:
                self.trig[j] = next(it)
        self.pairs = tuple(dyn.frames.pairs)
        self._rotations: dict = {}

    # -- the derivation's kinematics, written out in s_j, c_j -----------------------------------
    @cached_property
    def D(self) -> tuple:
        """D[j]: frame j → frame j−1, written in s_j, c_j (the derivation's frames)."""
        return written_rotations(self.dyn.frames, self.dyn.defs)

    def dc(self, xi: str, j: int, eta: str, i: int = 0) -> se.Basic:
        """ξ_ji^η = ξ_j · η_i (i = 0: the base axes), in normal form modulo s² + c² = 1."""
        if i > j:
            return self.dc(eta, i, xi, j)
        if (i, j) not in self._rotations:
            self._rotations[i, j] = relative_rotation(self.D, i, j)
        R = self._rotations[i, j]
        return normal_form(R[AXES.index(eta)][AXES.index(xi)], self.pairs)

    @cached_property
    def _motion(self):
        frames = replace(self.dyn.frames, D=self.D)
        return forward(self.model, frames, _WrittenOut(), gravity=False)

    @property
    def omega(self) -> tuple:
        """ω_j in frame-j components (1.8), j = 0..N, in q̇ and s_j, c_j."""
        return self._motion.omega

    @property
    def domega(self) -> tuple:
        """ω̇_j in frame-j components (1.9–1.10), j = 0..N, in q̇, q̈ and s_j, c_j."""
        return self._motion.domega

    # -- inertial parameters ----------------------------------------------------------------------
    def _body(self, i: int, key: str):
        if not 1 <= i <= self.N:
            raise UnknownName(f"there is no body {i} (the robot has {self.N})")
        return self.model.bodies[i - 1]

    def inertia(self, i: int, sup: str) -> se.Basic:
        """I_i^sup about the pole: a moment (x, y, z), a product with the paper's sign (xy, xz,
        yz: minus the tensor's entry) or a difference I^a = I^z − I^y, I^b, I^c."""
        T = self._body(i, sup).inertia
        d = {"x": T[0][0], "y": T[1][1], "z": T[2][2], "xy": -T[0][1], "xz": -T[0][2],
             "yz": -T[1][2]}
        d["a"] = d["z"] - d["y"]
        d["b"] = d["x"] - d["z"]
        d["c"] = d["y"] - d["x"]
        return se.sympify(d[sup])

    def mass(self, i: int) -> se.Basic:
        """m_oi, the mass of body i."""
        return se.sympify(self._body(i, "").mass)

    def moment(self, i: int) -> se.Basic:
        """m_ci = m_oi·|O_iC_i|, the magnitude of the first moment of body i."""
        return _magnitude(self._body(i, "").first_moment)

    def subsystem_mass(self, j: int) -> se.Basic:
        """m_j = m_oj + … + m_oN, the mass of bodies j..N."""
        self._body(j, "")
        return se.Add(*[self.mass(k) for k in range(j, self.N + 1)])

    def subsystem_names(self) -> dict:
        """{m_oj + … + m_oN (expanded): the symbol m_j} for the sums of two or more masses, by
        which a displayed expression names them."""
        out = {}
        for j in range(1, self.N):
            e = se.expand(self.subsystem_mass(j))
            if e.is_Add:
                out[e] = se.Symbol(f"m{j}")
        return out

    @property
    def gravity(self) -> se.Basic:
        """g: the model's parameter g, else the magnitude of its gravity vector."""
        return self.params["g"] if "g" in self.params else _magnitude(self.model.gravity)

    def _range(self, digits: str):
        idx = _split(digits, self.N, pair=False)
        if len(idx) == 2:
            k, l = idx
            if k >= l:
                raise UnknownName(f"the range {k}..{l} of a sum must go upward")
            return range(k, l + 1)
        return range(idx[0], idx[0] + 1)

    def _joint(self, k: int) -> int:
        if not 1 <= k <= self.N:
            raise UnknownName(f"there is no joint {k} (the robot has {self.N})")
        return k - 1

    # -- the table ----------------------------------------------------------------------------
    def meaning(self, key: str) -> se.Basic | None:
        """The meaning of a canonical key, or None when it is none of the table's names.

        Raises UnknownName when the key has the shape of a table name but no meaning here
        (a body the robot does not have, …)."""
        dyn = self.dyn
        try:
            m = re.fullmatch(r"(dd|d)?q(\d+)", key)
            if m:
                k = self._joint(int(m.group(2)))
                return {None: dyn.q, "d": dyn.dq, "dd": dyn.ddq}[m.group(1)][k]
            m = re.fullmatch(r"([sc])_?(\d+)", key)
            if m:
                k = int(m.group(2))
                self._joint(k)
                if k in self.trig:
                    return self.trig[k][0 if m.group(1) == "s" else 1]
                f = se.sin if m.group(1) == "s" else se.cos
                return f(dyn.q[k - 1])
            m = re.fullmatch(r"([xyz])_?(\d+(?:,\d+)?)\^?([xyz])", key)
            if m:
                idx = _split(m.group(2), self.N, pair=True)
                j, i = (idx[0], 0) if len(idx) == 1 else idx
                for b in (j, i):
                    if b and not 1 <= b <= self.N:
                        raise UnknownName(f"there is no frame {b} (the robot has {self.N} "
                                          "bodies; frame 0 is the base)")
                return self.dc(m.group(1), j, m.group(3), i)
            m = re.fullmatch(r"(d|dd)?(w|omega)_?(\d+)\^?([xyz])", key)
            if m:
                j = int(m.group(3))
                self._body(j, "")
                if m.group(1) == "dd":
                    return None
                src = self.domega if m.group(1) else self.omega
                return src[j][AXES.index(m.group(4))]
            m = re.fullmatch(r"m_?o(\d+)", key)
            if m:
                return self.mass(int(m.group(1)))
            m = re.fullmatch(r"m_?c(\d+(?:,\d+)?)", key)
            if m:
                return se.Add(*[self.moment(k) for k in self._range(m.group(1))])
            m = re.fullmatch(r"m_?g(\d+)", key)
            if m:
                return self.subsystem_mass(int(m.group(1))) * self.gravity
            m = re.fullmatch(r"m_?(\d+)", key)
            if m:
                return self.subsystem_mass(int(m.group(1)))
            m = re.fullmatch(r"I_?(\d+(?:,\d+)?)\^?(xy|xz|yz|x|y|z|a|b|c)", key)
            if m:
                return se.Add(*[self.inertia(k, m.group(2)) for k in self._range(m.group(1))])
            if key == "g":
                return self.gravity
        except ValueError:
            raise UnknownName("its index is ambiguous (write two numbers as {j,i})") from None
        return None


# -- sines and cosines of sums: sin(q1 + q3) → s1*c3 + c1*s3 -------------------------------------
def trig_to_pairs(e: se.Basic, notation: Notation) -> se.Basic:
    """Write sin/cos of joint angles (and of their sums) in the robot's s_j, c_j."""
    funcs = [f for f in _atoms(e) if isinstance(f, (se.sin, se.cos))]
    if not funcs:
        return e
    import sympy

    sub = {}
    qmap = {}
    for k, (s, c) in notation.trig.items():
        qk = notation.dyn.q[k - 1]
        qmap[sympy.sin(sympy.Symbol(str(qk)))] = sympy.Symbol(str(s))
        qmap[sympy.cos(sympy.Symbol(str(qk)))] = sympy.Symbol(str(c))
    for f in funcs:
        x = sympy.expand_trig(sympy.sympify(str(f)))
        sub[f] = se.sympify(x.xreplace(qmap))
    return e.xreplace(sub)


def _atoms(e):
    out, stack, seen = [], [se.sympify(e)], set()
    while stack:
        x = stack.pop()
        if x in seen:
            continue
        seen.add(x)
        if x.is_Function:
            out.append(x)
        stack.extend(x.args)
    return out
