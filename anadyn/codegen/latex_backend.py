"""The LaTeX backend: the three forms in the paper's notation, as a standalone document.

Printer (:class:`LatexPrinter`) + template (``templates/latex_document.j2``, the document
around the equations), as every backend.

Each form: the named intermediate quantities (``x_{5}^{z}``, ``\\omega_{5}^{x}``,
``I_{56}^{a}``, …) in dependency order, then one equation per joint.  Expressions are printed by
SymPy's LaTeX printer with anadyn's names mapped to the paper's symbols
(:func:`anadyn.symbolic.notation.latex_name`).
"""
from __future__ import annotations

import re

import symengine as se
import sympy
from sympy.printing.latex import LatexPrinter as SympyLatexPrinter

from anadyn.kinematics.frames import product_cosines
from anadyn.symbolic.display import Display
from anadyn.symbolic.notation import latex_name
from anadyn.symbolic.polynomial import quadratic
from anadyn.codegen.template import render as render_template

GROUPS = [("param", "Parameter sums"), ("mass", "Subsystem masses"),
          ("trig", "Sines and cosines"), ("dc", "Direction cosines"),
          ("omega", "Quasi-velocities (1.8)"), ("domega", "Quasi-accelerations (1.9)--(1.10)")]


class _SharedLatex(SympyLatexPrinter):
    """SymPy's LaTeX printer (``symbol_names`` and ``mul_symbol=" "``), kept for a whole
    document: the LaTeX of every subexpression printed without context (no keyword: not a
    function raised to a power, not a symbol in a style) is kept and reused — the same sines,
    products and sums recur across a document's definitions and equations, and SymPy's printer
    orders the terms of each sum and asks each product for a sign every time (a 5-body random
    robot's document: 9.0 → 6.5 s).  The LaTeX of an expression is a function of the expression
    and the settings alone, so the text is the same (SymPy ≥ 1.13: 2.0 and 2 are different
    keys, as they print differently); the names ``symbol_names`` are added to before each
    expression and never changed."""

    def __init__(self):
        super().__init__({"symbol_names": {}, "mul_symbol": " "})
        self.names = self._settings["symbol_names"]
        self._memo: dict = {}

    def _print(self, expr, **kwargs):
        if kwargs:
            return super()._print(expr, **kwargs)
        tex = self._memo.get(expr)
        if tex is None:
            tex = self._memo[expr] = super()._print(expr)
        return tex


class LatexPrinter:
    """SymPy's LaTeX with the paper's names (one :class:`_SharedLatex` per printer).  With
    ``fold``, products of sines and cosines that are direction cosines are printed as those
    (c_3 c_5 → x_{5}^{x}, s_3 s_5 → y_{51}^{z}); the cosines so used are collected in ``folded``
    (symbol → its value)."""

    def __init__(self, dyn, fold: bool = False, defs=None):
        self.dyn = dyn
        # the layer of definitions names are looked up in (the extras' child layer sees all)
        self.defs = defs if defs is not None else (dyn.defs if dyn is not None else None)
        self._names: dict = {}
        self._sympy = _SharedLatex()
        self.folded: dict = {}
        self._fold = None
        if fold and dyn is not None and dyn.frames.pairs:
            disp = Display(dyn.frames.pairs, product_cosines(dyn.frames, dyn.defs))
            self._mono = disp.monomials
            self._fold = disp

    def name(self, sym) -> str:
        """The LaTeX name of ``sym``: the one its definition carries (ω_5^x, x_5^z, **m**_3, …),
        else :func:`~anadyn.symbolic.notation.latex_name` of its name."""
        s = str(sym)
        if s not in self._names:
            d = self.defs.get(sym) if self.defs is not None else None
            self._names[s] = d.latex if d is not None and d.latex else latex_name(s)
        return self._names[s]

    def fold(self, e):
        """``e`` with its products of sines and cosines written as direction cosines."""
        e = se.sympify(e)
        if self._fold is None or e.is_Atom:
            return e
        if e.is_Add:
            return se.Add(*[self.fold(a) for a in e.args])
        if e.is_Pow:
            return se.Pow(self.fold(e.args[0]), e.args[1])
        if e.is_Mul:
            trig = self._fold.trig
            is_trig = [(a.is_Symbol and a in trig) or
                       (a.is_Pow and a.args[0] in trig and a.args[1].is_Integer) for a in e.args]
            mono = [a for a, t in zip(e.args, is_trig) if t]
            rest = [self.fold(a) for a, t in zip(e.args, is_trig) if not t]
            if len(mono) >= 2:
                t = self._fold.fold(se.Mul(*mono))
                for x in t.free_symbols - trig:
                    if x not in self.folded:
                        self.folded[x] = next(m for m in self._mono if m[0] == x)
                return se.Mul(t, *rest)
            return se.Mul(*mono, *rest)
        return e

    def __call__(self, e) -> str:
        e = self.fold(se.sympify(e))
        sp = sympy.sympify(str(e)) if not e.free_symbols else e._sympy_()
        self._sympy.names.update((sympy.Symbol(str(s)), self.name(s)) for s in e.free_symbols)
        out = self._sympy.doprint(sp)
        return re.sub(r"\\left\(|\\right\)", lambda m: "(" if "left" in m.group() else ")", out)


def _definitions(pr, exprs) -> list[str]:
    """The named quantities ``exprs`` need, grouped by kind, in dependency order."""
    from anadyn.symbolic.defs import grouped

    titles = dict(GROUPS)
    out = []
    for kind, continued, ds in grouped(pr.defs.closure(exprs), [k for k, _ in GROUPS]):
        title = titles.get(kind, "Intermediate quantities")
        out.append(f"\\paragraph{{{title}{' (continued)' if continued else ''}}}")
        out.append("\\begin{align*}")
        out += [f"  {pr.name(d.symbol)} &= {pr(d.expr)} \\\\" for d in ds]
        out[-1] = out[-1].rstrip(" \\")
        out.append("\\end{align*}")
    return out


def _drive(dyn, j) -> str:
    t = dyn.model.bodies[j].joint.type
    return f"{'F' if t.name == 'prismatic' else 'M'}_{{{j + 1}}}"


def _equations(lines) -> list[str]:
    if not lines:
        return []
    body = [f"  {l} \\\\" for l in lines]
    body[-1] = body[-1].rstrip(" \\")
    return ["\\begin{align*}", *body, "\\end{align*}"]


def _folded(pr) -> list[str]:
    """The direction cosines the printer wrote for products of sines and cosines."""
    if not pr.folded:
        return []
    out = ["\\paragraph{Direction cosines written for products of sines and cosines "
           "($\\xi_{ji}^{\\eta} = \\boldsymbol{\\xi}_j\\cdot\\boldsymbol{\\eta}_i$, "
           "$\\xi_{j}^{\\eta} = \\xi_{j0}^{\\eta}$)}", "\\begin{align*}"]
    rows = []
    for sym, sign, powers in sorted(pr.folded.values(), key=lambda m: str(m[0])):
        val = sign * se.Mul(*[b ** k for b, k in sorted(powers.items(), key=lambda x: str(x[0]))])
        names = {sympy.Symbol(str(b)): pr.name(b) for b in powers}
        tex = sympy.latex(sympy.sympify(str(val)), symbol_names=names, mul_symbol=" ")
        rows.append(f"  {pr.name(sym)} &= {tex} \\\\")
    rows[-1] = rows[-1].rstrip(" \\")
    return out + rows + ["\\end{align*}"]


def render(dyn) -> str:
    """The whole document: the three forms, then the energies, the drive power and the joint
    wrenches (built in a child layer of the sealed definitions, :mod:`anadyn.dynamics.extras`)."""
    from anadyn.dynamics.extras import extras

    m = dyn.model
    ex = extras(dyn)
    pr = LatexPrinter(dyn, fold=True, defs=ex.defs)
    N = dyn.N
    f3 = dyn.form3
    esc = lambda s: re.sub(r"([&%$#_{}])", r"\\\1", s)  # noqa: E731
    doc = ["\\section*{Form 1: quasi-velocities and quasi-accelerations}"]
    Q1 = dyn.form1_written
    doc += _definitions(pr, Q1)
    doc += _equations([f"{_drive(dyn, j)} &= {pr(e)}" for j, e in enumerate(Q1)])
    friction = m.has_friction
    doc.append("\\section*{Form 2: $H(q)\\ddot q + h + G" + (" + F^{\\mathrm{f}}(\\dot q)"
               if friction else "") + " = Q$}")
    if friction:
        doc.append("$F^{\\mathrm{f}}$ is the joint friction (its own vector: $h$ and $G$ are the "
                   "links' alone); the armature is on the diagonal of $H$.")
    elif m.has_drives:
        doc.append("The armature is on the diagonal of $H$.")
    upper = [dyn.H[j][k] for j in range(N) for k in range(j, N)]
    hw = dyn.h_written
    doc += _definitions(pr, [*upper, *hw, *dyn.G])
    doc += _equations([f"H_{{{j + 1}{k + 1}}} &= {pr(dyn.H[j][k])}" for j in range(N)
                       for k in range(j, N) if dyn.H[j][k] != 0])
    doc += _equations([f"h_{{{j + 1}}} &= {pr(e)}" for j, e in enumerate(hw)]
                      + [f"G_{{{j + 1}}} &= {pr(e)}" for j, e in enumerate(dyn.G)]
                      + ([f"F^{{\\mathrm{{f}}}}_{{{j + 1}}} &= {pr(e)}"
                          for j, e in enumerate(dyn.F)] if friction else []))
    doc.append("\\section*{Form 3: centrifugal, Coriolis and gyroscopic forces}")
    doc.append("Gyroscopic forces $g = S\\dot q$ with $C = \\tfrac12\\dot H + S$, $S$ skew "
               "(so $\\sum_j g_j \\dot q_j = 0$).")
    doc += _definitions(pr, [x for part in (f3.c, f3.gyro) for cj in part
                                  for x in cj.values()])
    lines = []
    for j in range(N):
        lines.append(f"h_{{{j + 1}}} &= {pr(quadratic(f3.c[j], dyn.dq))}")
        lines.append(f"g_{{{j + 1}}} &= {pr(quadratic(f3.gyro[j], dyn.dq))}")
    doc += _equations(lines)
    if friction:
        doc.append("With friction, $Q = H(q)\\ddot q + h + G + F^{\\mathrm{f}}(\\dot q)$, "
                   "$F^{\\mathrm{f}}$ of form 2.")
    doc += _energy_and_reactions(ex, pr)
    doc += _tip(dyn, pr)
    return render_template("latex_document.j2",
        title=esc(m.title), source=esc(m.source.split("/")[-1]), body=_folded(pr) + doc)


def _tip(dyn, pr) -> list[str]:
    """The tip frame's pose T and geometric Jacobian J (:mod:`anadyn.kinematics.tip`): the
    direction cosines and the offsets d_j they use, then T's rotation and origin and J column by
    column (rows: the velocity of the tip's origin, then the angular velocity, base frame)."""
    pr = LatexPrinter(dyn, defs=pr.defs)          # the direction cosines as themselves
    tip = dyn.tip
    N = dyn.N

    def value(x):                  # T_rc named as such is printed as its right-hand side
        d = pr.defs.get(x) if x.is_Symbol else None
        return d.expr if d is not None and d.kind == "tip" and d.name.startswith("T") else x

    T = [value(tip.T[r][c]) for r in range(3) for c in range(4)]
    J = [x for row in tip.J for x in row]
    doc = [r"\section*{Kinematics of the tip frame}",
           r"$T = \begin{pmatrix} A_N R_t & d_0 \\ 0 & 1 \end{pmatrix}$ with "
           r"$d_N = A_N t$, $d_{j-1} = d_j + A_{j-1} R_j$ (the tip's origin from $O_j$); "
           r"column $j$ of $J$ is $(\sigma_j z_j \times d_j + \rho_j z_j;\ \sigma_j z_j)$, "
           r"$z_j = A_{j-1} a_j$ (base frame: the velocity of the tip's origin, then the "
           r"angular velocity)."]
    doc += _definitions(pr, T + J)
    doc += _equations([f"T_{{{r + 1}{c + 1}}} &= {pr(T[4 * r + c])}" for r in range(3)
                       for c in range(4)])
    rows = ("v^x", "v^y", "v^z", r"\omega^x", r"\omega^y", r"\omega^z")
    doc += _equations([f"J_{{{rows[r]},{j + 1}}} &= {pr(tip.J[r][j])}" for j in range(N)
                       for r in range(6) if tip.J[r][j] != 0])
    return doc


def _energy_and_reactions(ex, pr) -> list[str]:
    """Kinetic and potential energy, drive power, and the joint forces and moments (frame j,
    about the pole O_j) — :mod:`anadyn.dynamics.energy` and :mod:`anadyn.dynamics.reactions`."""
    en, pw = ex.energy, ex.power
    doc = ["\\section*{Energy and drive power}"]
    doc += _definitions(pr, [en.Ek, en.Ep])
    doc += _equations([f"E_k &= {pr(en.Ek)}", f"E_p &= {pr(en.Ep)}",
                       f"W &= \\textstyle\\sum_j Q_j \\dot q_j = {pr(pw.full)}"])
    rs = ex.reactions
    items = list(rs.joints)
    doc.append("\\section*{Forces and moments in the joints (frame $j$, about $O_j$)}")
    exprs = [x for r in items for x in (*r.F, *r.M)]
    doc += _definitions(pr, exprs)
    lines = []
    for r in items:
        for name, vec in (("F", r.F), ("M", r.M)):
            for ax, x in zip("xyz", vec):
                lines.append(f"{name}_{{{r.j}}}^{{{ax}}} &= {pr(x)}")
    doc += _equations(lines)
    return doc

