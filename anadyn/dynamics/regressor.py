"""The joint-torque regressor τ = Y(q, q̇, q̈) θ and the base parameters.

**Standard parameters.**  θ holds ten inertial parameters per body j = 1..N, in anadyn's
conventions (body frame j, at the pole O_j), in this order::

    m_j, mx_j, my_j, mz_j, XX_j, XY_j, XZ_j, YY_j, YZ_j, ZZ_j

m_j the mass m_oj; (mx_j, my_j, mz_j) = m_oj·O_jC_j the first mass moment; XX_j … ZZ_j the
entries of the inertia tensor about O_j exactly as :class:`~anadyn.model.model.Model` stores it
— the physical tensor, so XY_j = I_j[0][1] = −∫ x y dm (the paper's −I^{xy}), XZ_j = −I^{xz},
YZ_j = −I^{yz}; the same sign as Pinocchio's ``Ixy``.

**Drive parameters.**  After the 10N inertial columns come, joint by joint, the parameters of
the drives the model declares (a value that is not zero, or a symbol; :func:`drive_columns`),
each with its column in row j alone (τ_j = … + I_a,j q̈_j + F_j(q̇_j), :mod:`anadyn.dynamics.drives`):

    Ia<j>   the armature I_a,j        column q̈_j e_j
    Fv<j>   viscous friction F_v,j    column q̇_j e_j
    Fc<j>   Coulomb F_c (symmetric)   column sign(q̇_j) e_j
    Fcp<j>  Coulomb F_c+ (q̇_j > 0)   column ½(sign q̇_j + sign² q̇_j) e_j = [q̇_j > 0] e_j
    Fcm<j>  Coulomb F_c− (q̇_j < 0)   column ½(sign q̇_j − sign² q̇_j) e_j = −[q̇_j < 0] e_j

(Fcp/Fcm when the model's two Coulomb values differ, Fc when they are the same.)

**The regressor.**  τ is linear in θ, so Y_ji = ∂τ_j/∂θ_i.  :func:`regressor` runs anadyn's own
recursion (:func:`~anadyn.kinematics.quasi.forward`, :func:`~anadyn.dynamics.joint_forces.backward`)
on a copy of the model whose inertial values are fresh symbols (the geometry — axes, offsets,
pitches, gravity — keeps the user's values and symbols), then differentiates through the named
definitions in order (forward mode: ∂d/∂θ_i = ∂e/∂θ_i + Σ_a ∂e/∂a · ∂a/∂θ_i over the
definitions a that d = e reads), naming every derivative: the columns share the kinematics and
each other's subexpressions, and contain no θ.

**Grouping.**  :func:`grouped` applies the closed-form grouping rules of
:func:`~anadyn.dynamics.regroup.regroup` to the symbolic θ — what of body j moves with body j−1
(revolute and helical joints about a frame axis, prismatic joints) is handed to body j−1 — which
gives candidate parameters φ_k(θ), exact linear combinations with the model's geometry in the
coefficients, with τ = Σ_k Y_k φ_k (Y_k the column of the regrouped entry k).  What the rules
leave is found numerically by :func:`anadyn.numeric.regressor.base_parameters`.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import symengine as se

from anadyn.dynamics.functions import Function
from anadyn.dynamics.joint_forces import backward
from anadyn.dynamics.regroup import regroup
from anadyn.kinematics.frames import build_frames
from anadyn.kinematics.quasi import forward
from anadyn.model.model import Model
from anadyn.symbolic.algebra import PlainAlgebra
from anadyn.symbolic.defs import ACCEL, CONFIG, PARAM, VELOCITY, Defs
from anadyn.symbolic.notation import joint_symbols

#: the ten standard parameters of a body, in the order of θ (suffix: the body's number)
COMPONENTS = ("m", "mx", "my", "mz", "XX", "XY", "XZ", "YY", "YZ", "ZZ")
_TENSOR = {"XX": (0, 0), "XY": (0, 1), "XZ": (0, 2), "YY": (1, 1), "YZ": (1, 2), "ZZ": (2, 2)}


def standard_names(N: int, model: Model | None = None) -> tuple[str, ...]:
    """The names of θ: m1, mx1, my1, mz1, XX1, XY1, XZ1, YY1, YZ1, ZZ1, m2, …, then (given the
    ``model``) its drive parameters Ia1, Fv1, Fc1, … (:func:`drive_columns`)."""
    names = tuple(f"{c}{j}" for j in range(1, N + 1) for c in COMPONENTS)
    if model is None:
        return names
    return names + tuple(name for name, _, _ in drive_columns(model))


def _declared(x) -> bool:
    return se.sympify(x) != 0


def drive_columns(model: Model) -> tuple:
    """The drive parameters ``model`` declares, in θ's order: (name, joint index j (0-based),
    kind) with kind ``Ia`` (armature), ``Fv`` (viscous), ``Fc`` (symmetric Coulomb: both values
    the same), ``Fcp``/``Fcm`` (F_c+ and F_c−, when they differ); a parameter is declared when
    its value is not zero (a number ≠ 0 or an expression)."""
    out = []
    for j, b in enumerate(model.bodies):
        jt = b.joint
        cp, cn = (se.sympify(c) for c in jt.coulomb)
        if _declared(jt.armature):
            out.append((f"Ia{j + 1}", j, "Ia"))
        if _declared(jt.viscous):
            out.append((f"Fv{j + 1}", j, "Fv"))
        if _declared(cp) or _declared(cn):
            if cp == cn:
                out.append((f"Fc{j + 1}", j, "Fc"))
            else:
                out += [(f"Fcp{j + 1}", j, "Fcp"), (f"Fcm{j + 1}", j, "Fcm")]
    return tuple(out)


def _drive_value(joint, kind: str) -> se.Basic:
    return {"Ia": lambda: joint.armature, "Fv": lambda: joint.viscous,
            "Fc": lambda: joint.coulomb[0], "Fcp": lambda: joint.coulomb[0],
            "Fcm": lambda: joint.coulomb[1]}[kind]()


def drive_column(kind: str, dq, ddq) -> se.Basic:
    """The entry of a drive parameter's column in its joint's row (module docstring)."""
    s = se.sign(dq)
    half = se.Rational(1, 2)
    return {"Ia": lambda: ddq, "Fv": lambda: dq, "Fc": lambda: s,
            "Fcp": lambda: half * (s + s ** 2), "Fcm": lambda: half * (s - s ** 2)}[kind]()


def _body_parameters(model: Model, j: int) -> tuple:
    """The ten standard parameters of body j (0-based) as stored by ``model``."""
    b = model.bodies[j]
    I = b.inertia
    return (se.sympify(b.mass), *(se.sympify(x) for x in b.first_moment),
            *(se.sympify(I[r][c]) for r, c in _TENSOR.values()))


def standard_values(model: Model) -> tuple:
    """θ of ``model``: its standard parameters (expressions of its own symbols), in order, the
    drive parameters it declares (:func:`drive_columns`) last."""
    inertial = tuple(x for j in range(model.N) for x in _body_parameters(model, j))
    return inertial + tuple(se.sympify(_drive_value(model.bodies[j].joint, kind))
                            for _, j, kind in drive_columns(model))


def _with_parameters(model: Model, theta) -> Model:
    """``model`` with body j's inertial values replaced by θ[10j : 10j+10] and its declared
    drive parameters by the entries of θ after 10N (in the order of :func:`drive_columns`)."""
    N = model.N
    drives: dict = {}
    for (_, j, kind), t in zip(drive_columns(model), theta[10 * N:]):
        drives.setdefault(j, {})[kind] = t
    bodies = []
    for j, b in enumerate(model.bodies):
        t = theta[10 * j:10 * j + 10]
        I = [[None] * 3 for _ in range(3)]
        for k, (r, c) in enumerate(_TENSOR.values()):
            I[r][c] = I[c][r] = t[4 + k]
        jt = b.joint
        d = drives.get(j, {})
        if d:
            cp, cn = jt.coulomb
            if "Fc" in d:
                cp = cn = d["Fc"]
            cp, cn = d.get("Fcp", cp), d.get("Fcm", cn)
            jt = dataclasses.replace(jt, armature=d.get("Ia", jt.armature),
                                     viscous=d.get("Fv", jt.viscous), coulomb=(cp, cn))
        bodies.append(dataclasses.replace(b, joint=jt, mass=t[0], first_moment=tuple(t[1:4]),
                                          inertia=tuple(tuple(row) for row in I)))
    return dataclasses.replace(model, bodies=tuple(bodies))


@dataclass(frozen=True, eq=False)
class Regressor:
    """τ = Y θ for ``model``: ``Y`` (N rows of 10N + D expressions over ``defs``, D the drive
    parameters of :func:`drive_columns`), ``theta`` the
    symbols standing for θ in the recursion (named ``names`` for people), ``q``, ``dq``, ``ddq``
    the joint symbols and ``params`` the model's own parameters (the order of p[] in code;
    :func:`anadyn.symbolic.program.build` reads these attributes)."""

    model: Model
    defs: Defs
    theta: tuple
    names: tuple
    Y: tuple
    q: tuple
    dq: tuple
    ddq: tuple
    params: tuple

    @property
    def N(self) -> int:
        """N, the number of joints (rows of Y)."""
        return self.model.N

    @property
    def drives(self) -> tuple:
        """The names of the drive parameters (the columns after the 10N inertial ones)."""
        return self.names[10 * self.N:]

    def function(self, columns=None, name: str = "Y") -> Function:
        """``Y(q, dq, ddq)`` (N × len(columns), row-major), the columns of θ in ``columns``
        (default all)."""
        cols = range(len(self.theta)) if columns is None else columns
        out = tuple(self.Y[j][i] for j in range(self.N) for i in cols)
        return Function(name, ("q", "dq", "ddq"), out, (self.N, len(cols)),
                        "Joint-torque regressor: tau = Y theta.", defs=self.defs)


def regressor(model: Model) -> Regressor:
    """The regressor of ``model`` (module docstring): one run of the recursion on the model
    with symbolic inertial values, and the derivatives ∂τ_j/∂θ_i through its definitions."""
    N = model.N
    own = {str(s) for s in model.parameters}
    names = standard_names(N, model)
    theta = []
    for n in names:
        k, s = 0, f"theta_{n}"
        while s in own:
            k += 1
            s = f"theta{k}_{n}"
        theta.append(se.Symbol(s))
    tm = _with_parameters(model, theta)
    links = _with_parameters(model.without_drives(), theta[:10 * N])
    q, dq, ddq = joint_symbols(N)
    lv = {s: PARAM for s in tm.parameters}
    lv.update({s: CONFIG for s in q})
    lv.update({s: VELOCITY for s in dq})
    lv.update({s: ACCEL for s in ddq})
    defs = Defs(lv, taken=[str(s) for s in tm.parameters] + list(names))
    fr = build_frames(links, defs)
    plain = PlainAlgebra(defs, fr.pairs)
    tau = [plain.simp(e) for e in backward(links, fr, forward(links, fr, plain), plain).Q[1:]]

    index = {s: i for i, s in enumerate(theta)}
    D: dict = {}              # definition symbol → {θ index: its derivative}

    def derivatives(e) -> dict:
        e = se.sympify(e)
        out: dict = {}
        for s in e.free_symbols:
            if s in index:
                terms = [(index[s], se.diff(e, s))]
            elif s in D:
                de = se.diff(e, s)
                terms = [(i, de * x) for i, x in D[s].items()]
            else:
                continue
            for i, x in terms:
                out[i] = out.get(i, 0) + x
        return out              # not expanded: the products keep their factors

    for d in defs.closure(tau):
        ds = derivatives(d.expr)
        named = {}
        for i, x in ds.items():
            if x != 0:
                named[i] = defs.define(f"Y{d.name}_{names[i]}", x, kind="regressor")
        if named:
            D[d.symbol] = named
    Y = []
    for j in range(N):
        ds = derivatives(tau[j])
        row = [ds.get(i, se.Integer(0)) for i in range(10 * N)]
        for _, k, kind in drive_columns(model):
            row.append(drive_column(kind, dq[j], ddq[j]) if k == j else se.Integer(0))
        Y.append(tuple(row))
    th = set(theta)
    for row in Y:
        for d in defs.closure(row):
            if se.expand(d.expr).free_symbols & th:
                raise AssertionError(f"the regressor column {d.name} depends on θ")
    defs.seal()
    return Regressor(model, defs, tuple(theta), names, tuple(Y), tuple(q), tuple(dq),
                     tuple(ddq), model.parameters)


def grouped(reg: Regressor) -> tuple:
    """The closed-form grouping rules of :func:`~anadyn.dynamics.regroup.regroup` applied to the
    symbolic θ: φ (10N exact linear combinations of ``reg.theta``, coefficients in the model's
    geometry, then the drive parameters themselves, which no rule touches) with
    τ = Σ_k Y_k φ_k, Y_k the column of θ_k; φ_k = 0 where the rules leave body j's parameter k
    nothing (it was handed to body j−1)."""
    return standard_values(regroup(_with_parameters(reg.model, reg.theta)))

