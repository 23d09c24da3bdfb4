"""The built-in robots (Telegin 2022, Figs. 1–3) and the name-or-path entry point."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import symengine as se

import anadyn
from anadyn.errors import InputError
from anadyn.model import library
from anadyn.model.library import list_robots, load_robot, register_loader, robot_path
from anadyn.model.checks import realisable
from anadyn.model.io.fields import parse_yaml_text

BUILTINS = ["telegin-fig1", "telegin-fig2", "telegin-fig3"]

X, Y, Z = (1, 0, 0), (0, 1, 0), (0, 0, 1)
NX, NY, NZ = (-1, 0, 0), (0, -1, 0), (0, 0, -1)
O = (0, 0, 0)

# (types, axes, com directions) from FORMALISM.md §6
EXPECTED = {
    "telegin-fig1": ("PPRPRR", [Z, X, Y, NY, Z, Y], [NZ, NX, NY, Y, NY, NY]),
    "telegin-fig2": ("RPRPRR", [Y, X, Y, NY, Z, Y], [X, NX, NY, Y, NY, NY]),
    "telegin-fig3": ("RRRP", [Y, Z, Y, NY], [Y, NY, NY, O]),
}
LETTER = {"P": "prismatic", "R": "revolute"}
# bodies whose principal moments satisfy I^x = I^z (the paper's statement)
IX_EQ_IZ = {"telegin-fig1": [5, 6], "telegin-fig2": [5, 6], "telegin-fig3": [1, 2, 3, 4]}


def num(e) -> float:
    return float(se.sympify(e).evalf())


def test_list_robots():
    robots = list_robots()
    names = [n for n, _ in robots]
    assert set(BUILTINS) <= set(names) and "alyushin-rrh" in names   # more built-ins may follow
    assert robots == sorted(robots)
    for name, title in robots:
        if name in BUILTINS:
            assert "Telegin 2022" in title and f"Fig. {name[-1]}" in title


@pytest.mark.parametrize("name", BUILTINS)
def test_builtin_structure(name):
    m = load_robot(name)
    types, axes, coms = EXPECTED[name]
    assert m.name == name == robot_path(name).stem
    assert m.source == str(robot_path(name))
    assert m.N == len(types) == {"telegin-fig1": 6, "telegin-fig2": 6, "telegin-fig3": 4}[name]
    assert [b.joint.type.name for b in m.bodies] == [LETTER[t] for t in types]
    for b, axis, c in zip(m.bodies, axes, coms):
        assert tuple(b.joint.axis) == tuple(se.Integer(v) for v in axis)
        assert all(e == 0 for e in b.offset)                      # all R_i offsets vanish
        assert b.joint.pitch is None
        # first moment = m_ci * c_i with the paper's direction
        i = m.bodies.index(b) + 1
        mc = se.Symbol(f"mc{i}")
        if c == O:
            assert all(e == 0 for e in b.first_moment)
        else:
            assert tuple(b.first_moment) == tuple(mc * v for v in c)
        assert b.mass == se.Symbol(f"mo{i}")
        # principal at the pole (no products of inertia)
        assert all(b.inertia[r][k] == 0 for r in range(3) for k in range(3) if r != k)
    assert tuple(m.gravity) == (0, -se.Symbol("g"), 0)


@pytest.mark.parametrize("name", BUILTINS)
def test_builtin_paper_symbols(name):
    m = load_robot(name)
    for i in IX_EQ_IZ[name]:
        I = m.bodies[i - 1].inertia
        assert I[0][0] == I[2][2] == se.Symbol(f"I{i}z")
        assert I[1][1] == se.Symbol(f"I{i}y")
    names = {str(s) for s in m.parameters}
    assert "g" in names
    assert {f"mo{i}" for i in range(1, m.N + 1)} <= names


@pytest.mark.parametrize("name", BUILTINS)
def test_builtin_defaults_cover_every_parameter(name):
    m = load_robot(name)
    values = m.parameter_values()              # raises if a parameter has no default
    assert set(values) == {str(s) for s in m.parameters}
    assert set(m.defaults) == set(values)      # and no stray defaults
    assert values["g"] == 9.81
    n = m.numeric()
    assert np.all(n.mass > 0)
    d = np.linalg.norm(n.com, axis=1)
    assert np.all((d == 0) | ((d >= 0.05) & (d <= 0.5)))


@pytest.mark.parametrize("name", BUILTINS)
def test_builtin_inertias_are_realisable(name):
    m = load_robot(name)
    n = m.numeric()
    for i, ic in enumerate(n.inertia_com):
        assert realisable(ic) is None, (name, i + 1, np.diag(ic))
        lam = np.linalg.eigvalsh(ic)
        assert lam[0] > 0                      # strictly: a solid body, not a rod
    # the symbolic mass-centre tensor agrees with NumericModel's
    vals = {se.Symbol(k): v for k, v in m.defaults.items()}
    for b, ic in zip(m.bodies, n.inertia_com):
        sym = np.array([[num(e.subs(vals)) for e in row] for row in b.inertia_com])
        assert np.allclose(sym, ic)


@pytest.mark.parametrize("name", BUILTINS)
def test_builtin_file_cites_the_paper(name):
    text = robot_path(name).read_text()
    assert "10.14529/ctcr220103" in text and f"Fig. {name[-1]}" in text
    assert parse_yaml_text(text, name)["name"] == name


def test_load_by_path(tmp_path):
    src = robot_path("telegin-fig3")
    for arg in (src, str(src)):
        assert load_robot(arg).name == "telegin-fig3"
    copy = tmp_path / "mine.yml"
    copy.write_text(src.read_text())
    m = load_robot(copy)
    assert m.source == str(copy) and m.N == 4
    assert anadyn.load(str(copy)).N == 4
    assert anadyn.load("telegin-fig1").N == 6


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="no such file") as info:
        load_robot(str(tmp_path / "absent.yaml"))
    assert "absent.yaml" in str(info.value)


def test_unknown_name_lists_builtins():
    with pytest.raises(InputError) as info:
        load_robot("telegin-fig9")
    msg = str(info.value)
    assert "unknown robot 'telegin-fig9'" in msg
    for n in BUILTINS:
        assert n in msg
    with pytest.raises(InputError, match="built-in robots"):
        robot_path("nope")


def test_urdf_goes_to_the_urdf_loader(tmp_path):
    for arg in ("missing.urdf", str(tmp_path / "absent.urdf")):
        with pytest.raises(InputError, match="no such file"):
            load_robot(arg)


def test_unknown_suffix(tmp_path):
    p = tmp_path / "arm.json"
    p.write_text("{}")
    with pytest.raises(InputError, match="unknown description format '.json'"):
        load_robot(str(p))


def test_bad_argument():
    for bad in ("", "   ", None, 3):
        with pytest.raises(InputError):
            load_robot(bad)


def test_register_loader_hook(tmp_path, monkeypatch):
    monkeypatch.setattr(library, "LOADERS", dict(library.LOADERS))
    seen = []

    def fake(path, **kw):
        seen.append((Path(path), kw))
        return load_robot("telegin-fig3")

    register_loader("dh", fake)
    p = tmp_path / "arm.dh"
    p.write_text("x")
    assert load_robot(p, scale=2).name == "telegin-fig3"
    assert seen == [(p, {"scale": 2})]
