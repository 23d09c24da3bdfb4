"""The LaTeX backend: the paper's notation, every equation readable by a LaTeX renderer.

Every line of every align environment of the three examples is converted by latex2mathml (a
LaTeX-to-MathML renderer; the test extra installs it): it must be valid (balanced braces, no
unknown command, no line break inside an equation).  When a TeX engine is installed the whole
document is also compiled to PDF.
"""
import re
import shutil
import subprocess

import pytest

from anadyn import derive, load
from anadyn.codegen.latex_backend import render

PAPER = ["telegin-fig1", "telegin-fig2", "telegin-fig3"]


@pytest.fixture(scope="module", params=PAPER)
def tex(request):
    return request.param, render(derive(load(request.param)))


def _equations(doc: str):
    """(lhs, rhs) of every line of every align* environment."""
    for block in re.findall(r"\\begin\{align\*\}\n(.*?)\n\\end\{align\*\}", doc, re.S):
        for line in block.split("\n"):
            line = line.strip()
            if line.endswith("\\\\"):
                line = line[:-2].rstrip()
            lhs, sep, rhs = line.partition("&=")
            assert sep, line
            yield lhs.strip(), rhs.strip()


def _balanced(s: str) -> bool:
    depth = 0
    for ch in s:
        depth += {"{": 1, "}": -1}.get(ch, 0)
        if depth < 0:
            return False
    return depth == 0


def test_every_equation_is_parsed_by_a_latex_renderer(tex):
    conv = pytest.importorskip("latex2mathml.converter")
    name, doc = tex
    n = 0
    for lhs, rhs in _equations(doc):
        for part in (lhs, rhs):
            assert _balanced(part), part
            assert "\\\\" not in part, part            # no line break inside an equation
            ml = conv.convert(part)
            assert "<mi>\\" not in ml, (part, ml)         # an unknown command
            assert "linebreak" not in ml, part
        n += 1
    assert n > 50, name


def test_paper_notation(tex):
    name, doc = tex
    assert "\\omega_{" in doc and "\\dot{q}_{" in doc and "\\ddot{q}_{" in doc
    assert "\\\\omega" not in doc and "\\\\dot" not in doc
    if name == "telegin-fig1":
        assert "H_{55} &= I_{56}^{z}" in doc
        assert "H_{33} &= I_{36}^{y} + I_{56}^{a} s_{5}^{2}" in doc
        assert "H_{15} &= m_{c56} x_{5}^{z}" in doc
        assert "x_{5}^{z} &= - c_{5} s_{3}" in doc
    if name == "telegin-fig2":
        # the paper's direction cosines between frames 5 and 1: H_12 = -a y_51^z
        assert "H_{12} &= - m_{c56} y_{51}^{z}" in doc
        assert "H_{15} &= - m_{c56} q_{2} x_{51}^{z}" in doc
        assert "y_{51}^{z} &= s_{3} s_{5}" in doc
    if name == "telegin-fig3":
        assert "H_{13} &= I_{34}^{y} c_{2}" in doc


TEX = shutil.which("pdflatex") or shutil.which("lualatex") or shutil.which("xelatex")


@pytest.mark.skipif(TEX is None, reason="no TeX engine installed")
def test_compiles_to_pdf(tex, tmp_path):
    name, doc = tex
    f = tmp_path / f"{name}.tex"
    f.write_text(doc)
    p = subprocess.run([TEX, "-interaction=nonstopmode", "-halt-on-error", f.name],
                       cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout[-3000:]
    assert (tmp_path / f"{name}.pdf").exists()


def test_the_shared_printer_prints_as_sympy_does():
    # one printer for a whole document, its subexpressions' LaTeX kept: every expression
    # printed after the others as SymPy's own latex() prints it alone — the same subtree in
    # other contexts (a factor in parentheses, a negated term, an exponent), 2.0 and 2, a
    # function raised to a power (printed with a keyword: not kept), a name added later
    import sympy

    from anadyn.codegen.latex_backend import _SharedLatex

    x, y, z, w = sympy.symbols("x y z w")
    names = {x: r"\omega_{1}^{x}", y: "y_{2}", z: "c_{3}", w: "w_{4}"}
    exprs = [x + y, 2 * (x + y) * z, -(x + y), z - (x + y), (x + y) ** 2, 2.0 * x, 2 * x,
             sympy.Float(0.5) * x, x / 2, sympy.sin(x) ** 2, sympy.sin(x), sympy.cos(x + y) ** 3,
             (x + y) / (z + 1), -x * y, x * y - 2.0 * z, sympy.sqrt(x + y), w * (x + y)]
    pr = _SharedLatex()
    got = []
    for e in exprs + exprs[::-1]:
        pr.names.update((s, names[s]) for s in e.free_symbols)
        got.append(pr.doprint(e))
    want = [sympy.latex(e, symbol_names=names, mul_symbol=" ") for e in exprs + exprs[::-1]]
    assert got == want
    assert got[5] != got[6]                     # 2.0 x and 2 x are different keys
    assert x + y in pr._memo and pr._memo[x + y] == want[0]
