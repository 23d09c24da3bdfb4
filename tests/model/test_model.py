"""The model layer: the one parallel-axis theorem, and how a model shows itself."""
from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest
import symengine as se

from anadyn.model.library import list_robots, load_robot
from anadyn.model.model import inertia_about_com, inertia_about_pole, parallel_axis


def _cloud(seed):
    """Point masses: their total mass, mass centre and tensors about it and about the origin,
    summed directly (independent of the theorem)."""
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(9, 3)) + rng.normal(size=3)
    ms = rng.uniform(0.1, 2.0, size=9)
    M = ms.sum()
    c = (ms[:, None] * pts).sum(0) / M

    def about(o):
        return sum(m * ((p - o) @ (p - o) * np.eye(3) - np.outer(p - o, p - o))
                   for m, p in zip(ms, pts))

    return M, c, about(c), about(np.zeros(3))


@pytest.mark.parametrize("seed", range(4))
def test_parallel_axis_moves_a_point_cloud(seed):
    M, c, I_C, I_O = _cloud(seed)
    assert np.allclose(np.array(inertia_about_pole(I_C, M, c), float), I_O, rtol=1e-12)
    assert np.allclose(np.array(inertia_about_com(I_O, M, c), float), I_C, atol=1e-12)
    assert np.allclose(np.array(inertia_about_com(I_O, M, first_moment=M * c), float), I_C,
                       atol=1e-12)


def test_parallel_axis_symbolic():
    m, x, mc = se.symbols("m x mc")
    assert parallel_axis(m, (x, 0, 0)) == ((0, 0, 0), (0, m * x**2, 0), (0, 0, m * x**2))
    # from the first moment m_c along y: (|f|²E − f fᵀ)/m
    shift = parallel_axis(m, first_moment=(0, mc, 0))
    assert se.expand(shift[0][0] - mc**2 / m) == 0 and shift[1][1] == 0
    with pytest.raises(TypeError):
        parallel_axis(m)


def test_numeric_and_symbolic_tensor_about_the_mass_centre_agree():
    m = load_robot("puma560")
    n = m.numeric()
    for b, ic in zip(m.bodies, n.inertia_com):
        assert np.allclose(np.array(b.inertia_com, dtype=float), ic, rtol=1e-12, atol=1e-15)


def test_repr_and_summary_are_short_and_complete():
    m = load_robot("telegin-fig1")
    r = repr(m)
    assert "\n" not in r and len(r) < 300 and "telegin-fig1" in r and "joints=P" in r
    s = m.summary()
    for b in m.bodies:
        assert b.name in s and b.joint.name in s
    assert len(s.splitlines()) == 5 + m.N


@pytest.mark.parametrize("name", [n for n, _ in list_robots()])
def test_html_contains_every_body(name):
    m = load_robot(name)
    html = m._repr_html_()
    rows = re.findall(r"<tr><td>(\d+)</td><td>([^<]*)</td>", html)
    assert [(int(i), b) for i, b in rows] == [(i, b.name) for i, b in enumerate(m.bodies, 1)]
    for b in m.bodies:
        assert f"<td>{b.joint.type.name}</td>" in html
    latex = m._repr_latex_()
    assert latex.startswith("$$\\begin{array}") and latex.count("\\\\") >= m.N + 3


def test_html_and_latex_escape_names():
    m = load_robot("telegin-fig3")
    evil = dataclasses.replace(m, title="<script>alert(1)</script> & co",
                               bodies=(dataclasses.replace(m.bodies[0], name="<b>arm_1</b>"),
                                       *m.bodies[1:]))
    html = evil._repr_html_()
    assert "<script>" not in html and "<b>arm_1" not in html
    assert "&lt;b&gt;arm_1&lt;/b&gt;" in html and "&amp; co" in html
    for b in evil.bodies[1:]:
        assert f"<td>{b.name}</td>" in html
    latex = evil._repr_latex_()
    assert r"arm\_1" in latex and r"\& co" in latex
