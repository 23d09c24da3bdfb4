"""The base parameters of a regressor as a LaTeX document (the regressor's code itself goes
through the C and NumPy backends like every other function).

Each base parameter is printed as ``\\mathrm{ZZ}_{1}^{R} = …``: the standard parameters as
m_j, \\mathrm{mx}_j, …, \\mathrm{ZZ}_j (body j, about the pole O_j, tensor entries), the model's
own symbols by :func:`anadyn.symbolic.notation.latex_name`.
"""
from __future__ import annotations

import re

import symengine as se
import sympy

from anadyn.symbolic.notation import latex_name

_STANDARD = re.compile(r"^(m|mx|my|mz|XX|XY|XZ|YY|YZ|ZZ)(\d+)(R?)$")


def _name(s: str) -> str:
    m = _STANDARD.match(s)
    if not m:
        return latex_name(s)
    c, j, r = m.groups()
    head = "m" if c == "m" else rf"\mathrm{{{c}}}"
    return f"{head}_{{{j}}}" + ("^{R}" if r else "")


def render_latex(base) -> str:
    """A standalone LaTeX document: the rank and one line per base parameter,
    θ_base,k = Σ coefficients × standard parameters."""
    model = base.regressor.model
    lines = [r"\documentclass{article}", r"\usepackage{amsmath}", r"\begin{document}",
             rf"\section*{{Base parameters of {_tex_text(model.name)}}}",
             rf"{base.rank} base parameters of {len(base.regressor.names)} standard ones "
             r"(per body $j$: $m_j$, $\mathrm{mx}_j, \mathrm{my}_j, \mathrm{mz}_j$ $= m_j O_jC_j$, "
             r"the inertia tensor's entries $\mathrm{XX}_j, \dots, \mathrm{ZZ}_j$ about $O_j$); "
             r"$\tau = Y_{\mathrm{base}}(q, \dot q, \ddot q)\,\theta_{\mathrm{base}}$.",
             r"\begin{align*}"]
    rows = []
    for b in base.parameters:
        e = se.sympify(b.combination)._sympy_()
        names = {s: _name(str(s)) for s in e.free_symbols}
        tex = sympy.latex(e, symbol_names=names)
        rows.append(f"{_name(b.name)} &= {tex}" + ("" if b.exact else r"\quad\text{(numeric)}"))
    lines.append(" \\\\\n".join(rows))
    lines += [r"\end{align*}", r"\end{document}", ""]
    return "\n".join(lines)


def _tex_text(s: str) -> str:
    return re.sub(r"([_&%$#{}])", r"\\\1", s)
