"""The YAML formal description → Model: every field form, the conversions, and the errors."""
from __future__ import annotations

import textwrap
from types import MappingProxyType

import numpy as np
import pytest
import symengine as se
import yaml

from anadyn.errors import InputError
from anadyn.model.joints import JOINT_TYPES
from anadyn.model.io.description import model_from_dict
from anadyn.model.library import load_yaml
from anadyn.model.model import Model

S = se.Symbol
ZERO3 = (0, 0, 0)


def one_body(**body) -> dict:
    b = {"joint": {"type": "revolute", "axis": "z"}, "mass": 2}
    b.update(body)
    return {"name": "t", "bodies": [b]}


def load_body(**body):
    return model_from_dict(one_body(**body), "<test>").bodies[0]


def same(a, b) -> bool:
    return se.expand(se.sympify(a) - se.sympify(b)) == 0


def same_vec(u, v) -> bool:
    return len(u) == len(v) and all(same(a, b) for a, b in zip(u, v))


def num(e) -> float:
    return float(se.sympify(e).evalf())


def nmat(m) -> np.ndarray:
    return np.array([[num(x) for x in row] for row in m])


# --- the minimal description and the defaults of every field ------------------------------------

MINIMAL = """
name: tiny
bodies:
  - joint: {type: revolute, axis: z}
    mass: m1
"""


def test_minimal_text():
    m = load_yaml(MINIMAL)
    assert isinstance(m, Model)
    assert (m.name, m.title, m.source, m.N) == ("tiny", "tiny", "<string>", 1)
    b = m.bodies[0]
    assert (b.name, b.joint.name) == ("body1", "j1")
    assert b.joint.type is JOINT_TYPES["revolute"]
    assert b.joint.pitch is None
    assert same_vec(b.joint.axis, (0, 0, 1))
    assert same_vec(b.offset, ZERO3)
    assert same(b.mass, S("m1"))
    assert same_vec(b.first_moment, ZERO3)
    assert all(same(x, 0) for row in b.inertia for x in row)   # point mass at the pole
    assert same_vec(m.gravity, (0, -S("g"), 0))                 # default gravity −g·y
    assert isinstance(m.defaults, MappingProxyType) and dict(m.defaults) == {}
    assert [str(s) for s in m.parameters] == ["g", "m1"]


def test_load_from_file_sets_source(tmp_path):
    p = tmp_path / "tiny.yaml"
    p.write_text(MINIMAL)
    for arg in (p, str(p)):
        m = load_yaml(arg)
        assert m.source == str(p)
    assert load_yaml(MINIMAL, source="mine").source == "mine"


def test_every_value_is_a_symengine_expression():
    b = load_body(offset=[1, "2*a", 0.5], com=[0, "l", 0],
                  inertia={"xx": "I1", "yy": 1.5, "zz": "I1/2 + 1"})
    for e in (*b.offset, b.mass, *b.first_moment, *(x for r in b.inertia for x in r),
              *b.joint.axis):
        assert isinstance(e, se.Basic)
    assert same_vec(b.offset, (1, 2 * S("a"), se.Rational(1, 2)))


def test_title_and_names():
    data = one_body(name="upper-arm", joint={"type": "revolute", "axis": "z", "name": "shoulder"})
    data["title"] = "  A   two-line\n title "
    m = model_from_dict(data, "<t>")
    assert m.title == "A two-line title"
    assert (m.bodies[0].name, m.bodies[0].joint.name) == ("upper-arm", "shoulder")


# --- joints ----------------------------------------------------------------------------------

@pytest.mark.parametrize("spelling, name", [
    ("revolute", "revolute"), ("prismatic", "prismatic"), ("continuous", "revolute"),
    ("R", "revolute"), ("P", "prismatic"), ("translational", "prismatic"),
])
def test_joint_types_and_aliases(spelling, name):
    b = load_body(joint={"type": spelling, "axis": "x"})
    assert b.joint.type.name == name


@pytest.mark.parametrize("axis, expected", [
    ("x", (1, 0, 0)), ("y", (0, 1, 0)), ("z", (0, 0, 1)), ("+y", (0, 1, 0)),
    ("-x", (-1, 0, 0)), ("-y", (0, -1, 0)), ("-z", (0, 0, -1)),
    ([0, 0, 1], (0, 0, 1)),
    ([0, 0, 5], (0, 0, 1)),
    ([3, 4, 0], (se.Rational(3, 5), se.Rational(4, 5), 0)),
    ([0.6, 0, -0.8], (se.Rational(3, 5), 0, se.Rational(-4, 5))),
    ([1, 1, 0], (se.sqrt(2) / 2, se.sqrt(2) / 2, 0)),
    (["sqrt(2)/2", 0, "sqrt(2)/2"], (se.sqrt(2) / 2, 0, se.sqrt(2) / 2)),
    (["cos(pi/6)", "sin(pi/6)", 0], (se.sqrt(3) / 2, se.Rational(1, 2), 0)),
    ([1, 2, 3], tuple(se.Integer(c) / se.sqrt(14) for c in (1, 2, 3))),
])
def test_axis_forms_are_normalised_exactly(axis, expected):
    b = load_body(joint={"type": "revolute", "axis": axis})
    assert same_vec(b.joint.axis, expected)
    assert same(sum(c * c for c in b.joint.axis), 1)


def test_arbitrary_axis_is_unit_numerically():
    rng = np.random.default_rng(1)
    for _ in range(20):
        v = rng.normal(size=3)
        b = load_body(joint={"type": "prismatic", "axis": [float(c) for c in v]})
        a = np.array([num(c) for c in b.joint.axis])
        assert np.allclose(a, v / np.linalg.norm(v), rtol=0, atol=1e-14)


def test_helical_pitch():
    b = load_body(joint={"type": "helical", "axis": "x", "pitch": "h"})
    assert b.joint.type.name == "helical"
    assert same(b.joint.pitch, S("h"))
    assert same(b.joint.rho, S("h") / (2 * se.pi))
    b = load_body(joint={"type": "screw", "axis": "-z", "pitch": 0.004})
    assert same(b.joint.pitch, se.Rational(1, 250))
    assert num(b.joint.rho) == pytest.approx(0.004 / (2 * np.pi))


def test_prismatic_and_revolute_rho():
    assert same(load_body(joint={"type": "prismatic", "axis": "y"}).joint.rho, 1)
    assert same(load_body().joint.rho, 0)


# --- mass centre and first moment ----------------------------------------------------------------

def test_com_vector():
    b = load_body(mass="m", com=["a", 0, "-b"])
    assert same_vec(b.first_moment, (S("m") * S("a"), 0, -S("m") * S("b")))


def test_com_direction_distance():
    b = load_body(mass="m", com={"direction": "-z", "distance": "l"})
    assert same_vec(b.first_moment, (0, 0, -S("m") * S("l")))
    b = load_body(mass=2, com={"direction": [3, 0, 4], "distance": 0.5})
    assert same_vec(b.first_moment, (se.Rational(3, 5), 0, se.Rational(4, 5)))


def test_com_direction_moment():
    b = load_body(mass="mo1", com={"direction": "y", "moment": "mc1"})
    assert same_vec(b.first_moment, (0, S("mc1"), 0))
    assert not any(S("mo1") in se.sympify(c).free_symbols for c in b.first_moment)


def test_com_omitted_or_zero():
    assert same_vec(load_body().first_moment, ZERO3)
    assert same_vec(load_body(com=[0, 0, 0]).first_moment, ZERO3)


# --- inertia -----------------------------------------------------------------------------------

def test_inertia_at_pole_paper_signs():
    b = load_body(inertia={"xx": "A", "yy": "B", "zz": "C", "xy": "D", "xz": "E", "yz": "F"})
    A, B, C, D, E, F = se.symbols("A B C D E F")
    expected = ((A, -D, -E), (-D, B, -F), (-E, -F, C))
    for row, erow in zip(b.inertia, expected):
        assert same_vec(row, erow)


def test_inertia_products_default_zero_and_at_pole_default():
    b = load_body(inertia={"xx": 1, "yy": 2, "zz": 2})
    assert np.array_equal(nmat(b.inertia), np.diag([1.0, 2.0, 2.0]))
    c = load_body(inertia={"xx": 1, "yy": 2, "zz": 2, "at": "pole"})
    assert c.inertia == b.inertia


def _point_cloud(seed):
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(12, 3)) * [0.3, 0.1, 0.2] + [0.2, -0.1, 0.05]
    ms = rng.uniform(0.1, 1.0, size=12)
    M = ms.sum()
    d = (ms[:, None] * pts).sum(0) / M

    def tensor(about):
        r = pts - about
        return sum(m * (v @ v * np.eye(3) - np.outer(v, v)) for m, v in zip(ms, r))

    return M, d, tensor(d), tensor(np.zeros(3))


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_inertia_at_com_matches_point_cloud(seed):
    M, d, I_C, I_O = _point_cloud(seed)
    inertia = {"xx": float(I_C[0, 0]), "yy": float(I_C[1, 1]), "zz": float(I_C[2, 2]),
               "xy": float(-I_C[0, 1]), "xz": float(-I_C[0, 2]), "yz": float(-I_C[1, 2]),
               "at": "com"}
    b = load_body(mass=float(M), com=[float(c) for c in d], inertia=inertia)
    assert np.allclose(nmat(b.inertia), I_O, rtol=1e-12, atol=1e-14)
    assert np.allclose([num(c) for c in b.first_moment], M * d, rtol=1e-12)
    # and the same body given about its pole loads to the same tensor
    pole = {"xx": float(I_O[0, 0]), "yy": float(I_O[1, 1]), "zz": float(I_O[2, 2]),
            "xy": float(-I_O[0, 1]), "xz": float(-I_O[0, 2]), "yz": float(-I_O[1, 2])}
    b2 = load_body(mass=float(M), com=[float(c) for c in d], inertia=pole)
    assert np.allclose(nmat(b2.inertia), nmat(b.inertia), rtol=1e-12, atol=1e-14)
    assert np.allclose(nmat(b2.inertia_com), I_C, rtol=1e-9, atol=1e-13)


def test_inertia_at_com_symbolic_distance():
    # a thin rod of length 2l along x, about its centre, centre at distance l along +x
    b = load_body(mass="m", com={"direction": "x", "distance": "l"},
                  inertia={"xx": 0, "yy": "m*(2*l)**2/12", "zz": "m*(2*l)**2/12", "at": "com"})
    m, l = S("m"), S("l")
    # rod about its end
    expected = ((0, 0, 0), (0, 4 * m * l ** 2 / 3, 0), (0, 0, 4 * m * l ** 2 / 3))
    for row, erow in zip(b.inertia, expected):
        assert same_vec(row, erow)


def test_inertia_at_com_with_moment():
    # I_O = I_C + m_c^2/m_o (E − c cᵀ) for c = −y
    b = load_body(mass="mo", com={"direction": "-y", "moment": "mc"},
                  inertia={"xx": "Ix", "yy": "Iy", "zz": "Iz", "at": "com"})
    mo, mc, Ix, Iy, Iz = se.symbols("mo mc Ix Iy Iz")
    s = mc ** 2 / mo
    expected = ((Ix + s, 0, 0), (0, Iy, 0), (0, 0, Iz + s))
    for row, erow in zip(b.inertia, expected):
        assert same_vec(row, erow)
    for row, erow in zip(b.inertia_com, ((Ix, 0, 0), (0, Iy, 0), (0, 0, Iz))):
        assert same_vec(row, erow)


def test_inertia_omitted_is_point_mass_at_com():
    b = load_body(mass=2, com=[0, 0.5, 0])
    assert np.allclose(nmat(b.inertia), np.diag([0.5, 0, 0.5]))


# --- gravity and defaults ------------------------------------------------------------------------

@pytest.mark.parametrize("gravity, expected", [
    (None, (0, -S("g"), 0)),
    ({"axis": "-y", "value": "g"}, (0, -S("g"), 0)),
    ({"value": 9.81}, (0, se.Rational(-981, 100), 0)),
    ({"axis": "-z"}, (0, 0, -S("g"))),
    ({"axis": "x", "value": "g0*2"}, (2 * S("g0"), 0, 0)),
    ({"axis": [0, -3, -4], "value": 10}, (0, -6, -8)),
    ([0, "-g", 0], (0, -S("g"), 0)),
    (["gx", "gy", 0.5], (S("gx"), S("gy"), se.Rational(1, 2))),
    ([0, 0, 0], ZERO3),
])
def test_gravity_forms(gravity, expected):
    data = one_body()
    if gravity is not None:
        data["gravity"] = gravity
    assert same_vec(model_from_dict(data, "<t>").gravity, expected)


def test_defaults():
    data = one_body(mass="m1")
    data["defaults"] = {"m1": 12.5, "g": 9.81, "n": 3, "small": "1e-3", "half_pi": "pi/2"}
    m = model_from_dict(data, "<t>")
    assert isinstance(m.defaults, MappingProxyType)
    assert dict(m.defaults) == {"m1": 12.5, "g": 9.81, "n": 3.0, "small": 0.001,
                                "half_pi": pytest.approx(np.pi / 2)}
    assert all(type(v) is float for v in m.defaults.values())
    assert m.parameter_values() == {"g": 9.81, "m1": 12.5}
    with pytest.raises(TypeError):
        m.defaults["g"] = 1.0    # read-only


def test_model_is_deterministic():
    text = textwrap.dedent("""
        name: two
        bodies:
          - joint: {type: revolute, axis: [1, 1, 0]}
            mass: 0.3*m
            com: {direction: [1, 2, 2], distance: 0.1}
            inertia: {xx: 0.2, yy: 0.3, zz: 0.4, xy: 0.01, at: com}
          - joint: {type: helical, axis: z, pitch: h}
            offset: [0.5, 0, 0]
            mass: 1
    """)
    a, b = load_yaml(text), load_yaml(text)
    assert repr(a.bodies) == repr(b.bodies) and repr(a.gravity) == repr(b.gravity)


def test_numeric_model_roundtrip():
    m = model_from_dict({
        "name": "x", "defaults": {"m": 2.0, "l": 0.5, "g": 9.81},
        "bodies": [{"joint": {"type": "prismatic", "axis": "-y"}, "offset": [0, 1, 0],
                    "mass": "m", "com": {"direction": "z", "distance": "l"},
                    "inertia": {"xx": 0.1, "yy": 0.1, "zz": 0.05, "at": "com"}}]}, "<t>")
    n = m.numeric()
    assert np.allclose(n.com, [[0, 0, 0.5]])
    assert np.allclose(n.inertia_com, [np.diag([0.1, 0.1, 0.05])])
    assert np.allclose(n.gravity, [0, -9.81, 0])
    assert np.allclose(n.axis, [[0, -1, 0]])


# --- errors ------------------------------------------------------------------------------------

GOOD_BODY = """\
  - name: base
    joint: {type: revolute, axis: y}
    mass: 2
"""


def _doc(second_body: str, top: str = "") -> str:
    return "name: bad\n" + top + "bodies:\n" + GOOD_BODY + textwrap.indent(
        textwrap.dedent(second_body), "  ")


BAD = [
    # (id, text, field, body-index, words in the message)
    ("yaml-syntax", "name: bad\nbodies: [\n  {joint: {type: revolute\n", None, None,
     ["YAML syntax error", "line", "column"]),
    ("yaml-tab", "name: bad\nbodies:\n\t- mass: 1\n", None, None, ["YAML syntax error", "line 3"]),
    ("not-a-mapping", "- one\n- two\n", None, None, ["expected a mapping", "a list of 2"]),
    ("empty-file", "", None, None, ["empty"]),
    ("missing-name", "bodies:\n" + GOOD_BODY, "name", None, ["missing required field"]),
    ("bad-name", "name: Bad Name\nbodies:\n" + GOOD_BODY, "name", None, ["lower-case"]),
    ("missing-bodies", "name: bad\n", "bodies", None, ["missing required field"]),
    ("empty-bodies", "name: bad\nbodies: []\n", "bodies", None, ["empty"]),
    ("bodies-not-list", "name: bad\nbodies: {a: 1}\n", "bodies", None, ["expected a list"]),
    ("unknown-top", "name: bad\ncolour: red\nbodies:\n" + GOOD_BODY, "colour", None,
     ["unknown field 'colour'", "allowed: name, title, gravity, defaults, bodies"]),
    ("body-not-mapping", _doc("- 42\n"), None, 2, ["expected a mapping"]),
    ("unknown-body-key", _doc("""\
        - name: arm
          joint: {type: revolute, axis: y}
          mass: 1
          colour: red
        """), "colour", 2, ["unknown field 'colour'", "allowed: name, joint, offset"]),
    ("misspelt-key", _doc("""\
        - name: arm
          joint: {type: revolute, axis: y}
          mas: 1
        """), "mas", 2, ["did you mean 'mass'"]),
    ("missing-joint", _doc("- {name: arm, mass: 1}\n"), "joint", 2, ["missing required field"]),
    ("missing-mass", _doc("- {name: arm, joint: {type: revolute, axis: y}}\n"), "mass", 2,
     ["missing required field"]),
    ("unknown-joint-key", _doc("- {name: arm, mass: 1, joint: {type: revolute, axes: y}}\n"),
     "joint.axes", 2, ["unknown field 'axes'", "did you mean 'axis'"]),
    ("unknown-joint-type", _doc("- {name: arm, mass: 1, joint: {type: spherical, axis: y}}\n"),
     "joint.type", 2, ["unknown joint type 'spherical'", "revolute, prismatic, helical"]),
    ("missing-joint-type", _doc("- {name: arm, mass: 1, joint: {axis: y}}\n"), "joint.type", 2,
     ["missing required field"]),
    ("missing-axis", _doc("- {name: arm, mass: 1, joint: {type: revolute}}\n"), "joint.axis", 2,
     ["missing required field"]),
    ("axis-zero", _doc("- {name: arm, mass: 1, joint: {type: revolute, axis: [0, 0, 0]}}\n"),
     "joint.axis", 2, ["zero length"]),
    ("axis-wrong-length", _doc("- {name: arm, mass: 1, joint: {type: revolute, axis: [0, 1]}}\n"),
     "joint.axis", 2, ["3-vector", "a list of 2"]),
    ("axis-symbolic", _doc("- {name: arm, mass: 1, joint: {type: revolute, axis: [a, 0, 1]}}\n"),
     "joint.axis", 2, ["numeric", "a"]),
    ("axis-bad-name", _doc("- {name: arm, mass: 1, joint: {type: revolute, axis: up}}\n"),
     "joint.axis", 2, ["x, y, z, -x, -y, -z"]),
    ("axis-bad-component", _doc("- {name: arm, mass: 1, "
                                "joint: {type: revolute, axis: [0, 'x.y', 1]}}\n"),
     "joint.axis.y", 2, ["attribute access"]),
    ("helical-no-pitch", _doc("- {name: arm, mass: 1, joint: {type: helical, axis: x}}\n"),
     "joint.pitch", 2, ["missing required field", "pitch"]),
    ("pitch-on-revolute", _doc("- {name: arm, mass: 1, "
                               "joint: {type: revolute, axis: x, pitch: h}}\n"),
     "joint.pitch", 2, ["only a helical joint"]),
    ("negative-mass", _doc("- {name: arm, mass: -2, joint: {type: revolute, axis: y}}\n"),
     "mass", 2, ["must be positive", "-2"]),
    ("zero-mass", _doc("- {name: arm, mass: '3 - 3', joint: {type: revolute, axis: y}}\n"),
     "mass", 2, ["must be positive"]),
    ("zero-mass-by-default", _doc("- {name: arm, mass: m2, joint: {type: revolute, axis: y}}\n",
                                  top="defaults: {m2: 0}\n"),
     "mass", 2, ["must be positive", "m2 = 0"]),
    ("malformed-mass", _doc("- {name: arm, mass: '2 *', joint: {type: revolute, axis: y}}\n"),
     "mass", 2, ["malformed expression"]),
    ("injection", _doc("- {name: arm, mass: \"__import__('os').system('rm -rf /')\", "
                       "joint: {type: revolute, axis: y}}\n"),
     "mass", 2, ["not allowed", "call"]),
    ("dunder-name", _doc("- {name: arm, mass: '().__class__', joint: {type: revolute, axis: y}}\n"),
     "mass", 2, ["not allowed"]),
    ("reserved-name", _doc("- {name: arm, mass: 2*q1, joint: {type: revolute, axis: y}}\n"),
     "mass", 2, ["reserved for joint coordinates"]),
    ("mass-is-list", _doc("- {name: arm, mass: [1, 2], joint: {type: revolute, axis: y}}\n"),
     "mass", 2, ["a list"]),
    ("mass-is-bool", _doc("- {name: arm, mass: true, joint: {type: revolute, axis: y}}\n"),
     "mass", 2, ["boolean"]),
    ("offset-wrong-length", _doc("- {name: arm, mass: 1, offset: [1, 2, 3, 4], "
                                 "joint: {type: revolute, axis: y}}\n"),
     "offset", 2, ["3-vector", "a list of 4"]),
    ("offset-scalar", _doc("- {name: arm, mass: 1, offset: 3, joint: {type: revolute, axis: y}}\n"),
     "offset", 2, ["3-vector"]),
    ("com-wrong-length", _doc("- {name: arm, mass: 1, com: [1, 2], "
                              "joint: {type: revolute, axis: y}}\n"),
     "com", 2, ["3-vector", "a list of 2"]),
    ("com-negative-distance", _doc("- {name: arm, mass: 1, com: {direction: x, distance: -0.2}, "
                                   "joint: {type: revolute, axis: y}}\n"),
     "com.distance", 2, ["zero or positive"]),
    ("com-negative-moment", _doc("- {name: arm, mass: 1, com: {direction: x, moment: -0.2}, "
                                 "joint: {type: revolute, axis: y}}\n"),
     "com.moment", 2, ["zero or positive"]),
    ("com-both", _doc("- {name: arm, mass: 1, com: {direction: x, moment: 1, distance: 1}, "
                      "joint: {type: revolute, axis: y}}\n"),
     "com", 2, ["exactly one", "not both"]),
    ("com-neither", _doc("- {name: arm, mass: 1, com: {direction: x}, "
                         "joint: {type: revolute, axis: y}}\n"),
     "com", 2, ["exactly one"]),
    ("com-no-direction", _doc("- {name: arm, mass: 1, com: {distance: 1}, "
                              "joint: {type: revolute, axis: y}}\n"),
     "com.direction", 2, ["missing required field"]),
    ("com-zero-direction", _doc("- {name: arm, mass: 1, com: {direction: [0, 0, 0], distance: 1}, "
                                "joint: {type: revolute, axis: y}}\n"),
     "com.direction", 2, ["zero length"]),
    ("com-unknown-key", _doc("- {name: arm, mass: 1, com: {direction: x, length: 1}, "
                             "joint: {type: revolute, axis: y}}\n"),
     "com.length", 2, ["unknown field 'length'", "allowed: direction, distance, moment"]),
    ("inertia-unknown-key", _doc("- {name: arm, mass: 1, inertia: {xx: 1, yy: 1, zz: 1, ixy: 0}, "
                                 "joint: {type: revolute, axis: y}}\n"),
     "inertia.ixy", 2, ["unknown field 'ixy'", "xx, yy, zz, xy, xz, yz, at"]),
    ("inertia-missing-zz", _doc("- {name: arm, mass: 1, inertia: {xx: 1, yy: 1}, "
                                "joint: {type: revolute, axis: y}}\n"),
     "inertia.zz", 2, ["missing required field"]),
    ("inertia-bad-product", _doc("- {name: arm, mass: 1, "
                                 "inertia: {xx: 1, yy: 1, zz: 1, xy: 'a b'}, "
                                 "joint: {type: revolute, axis: y}}\n"),
     "inertia.xy", 2, ["malformed"]),
    ("inertia-bad-at", _doc("- {name: arm, mass: 1, inertia: {xx: 1, yy: 1, zz: 1, at: centre}, "
                            "joint: {type: revolute, axis: y}}\n"),
     "inertia.at", 2, ["'pole' or 'com'"]),
    ("inertia-negative-moment", _doc("- {name: arm, mass: 1, inertia: {xx: -1, yy: 1, zz: 1}, "
                                     "joint: {type: revolute, axis: y}}\n"),
     "inertia.xx", 2, ["zero or positive"]),
    ("inertia-triangle", _doc("- {name: arm, mass: 1, inertia: {xx: 1, yy: 1, zz: 3}, "
                              "joint: {type: revolute, axis: y}}\n"),
     "inertia", 2, ["no rigid body", "triangle"]),
    ("inertia-not-psd", _doc("- {name: arm, mass: 1, inertia: {xx: 1, yy: 1, zz: 1, xy: 2}, "
                             "joint: {type: revolute, axis: y}}\n"),
     "inertia", 2, ["no rigid body", "positive semidefinite"]),
    ("inertia-pole-too-small", _doc("- {name: arm, mass: 2, com: [0, 0.5, 0], "
                                    "inertia: {xx: 0.1, yy: 0.1, zz: 0.1}, "
                                    "joint: {type: revolute, axis: y}}\n"),
     "inertia", 2, ["no rigid body", "about the mass centre"]),
    ("inertia-impossible-by-default", _doc("- {name: arm, mass: 1, inertia: {xx: A, yy: A, zz: C}, "
                                           "joint: {type: revolute, axis: y}}\n",
                                           top="defaults: {A: 1, C: 5}\n"),
     "inertia", 2, ["no rigid body", "A = 1", "C = 5"]),
    ("defaults-not-numeric", "name: bad\ndefaults: {m: heavy}\nbodies:\n" + GOOD_BODY,
     "defaults.m", None, ["must be a number"]),
    ("defaults-list", "name: bad\ndefaults: {m: [1]}\nbodies:\n" + GOOD_BODY,
     "defaults.m", None, ["must be a number"]),
    ("defaults-bad-name", "name: bad\ndefaults: {'2m': 1}\nbodies:\n" + GOOD_BODY,
     "defaults.2m", None, ["not a valid parameter name"]),
    ("defaults-reserved", "name: bad\ndefaults: {q1: 1}\nbodies:\n" + GOOD_BODY,
     "defaults.q1", None, ["reserved"]),
    ("gravity-wrong-length", "name: bad\ngravity: [0, -9.81]\nbodies:\n" + GOOD_BODY,
     "gravity", None, ["3-vector", "a list of 2"]),
    ("gravity-unknown-key",
     "name: bad\ngravity: {axis: -y, magnitude: 9.81}\nbodies:\n" + GOOD_BODY,
     "gravity.magnitude", None, ["unknown field 'magnitude'", "axis, value"]),
    ("gravity-bad-value", "name: bad\ngravity: {axis: -y, value: 'g.x'}\nbodies:\n" + GOOD_BODY,
     "gravity.value", None, ["attribute access"]),
    ("duplicate-key", _doc("- {name: arm, mass: 1, mass: 2, joint: {type: revolute, axis: y}}\n"),
     None, None, ["duplicate key 'mass'", "line 6"]),
    ("duplicate-body-name", _doc("- {name: base, mass: 1, joint: {type: revolute, axis: y}}\n"),
     "name", 2, ["already used by body 1"]),
]


@pytest.mark.parametrize("text, field, body, words", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_input(tmp_path, text, field, body, words):
    path = tmp_path / "robot.yaml"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        load_yaml(path)
    err = info.value
    msg = str(err)
    assert err.source == str(path)
    assert msg.startswith(str(path) + ": ")
    assert err.field == field
    if field:
        assert f"field '{field}'" in msg
    assert err.body == body
    if body == 2:
        assert "body 2 (arm)" in msg or "body 2" in msg
    for w in words:
        assert w in msg, msg
    assert "\n" not in msg            # one line at the command line


def test_at_least_twelve_bad_inputs():
    assert len({b[0] for b in BAD}) >= 12


def test_error_names_the_body_by_index_and_name(tmp_path):
    path = tmp_path / "arm.yaml"
    path.write_text(_doc("""\
        - name: forearm
          joint: {type: revolute, axis: y}
          mass: 1
          inertia: {xx: 1, yy: 1, zz: 1, xy: 'x.__class__'}
        """))
    with pytest.raises(InputError) as info:
        load_yaml(str(path))
    assert str(info.value).startswith(f"{path}: body 2 (forearm): field 'inertia.xy': ")
    assert (info.value.body, info.value.body_name) == (2, "forearm")


def test_yaml_error_position():
    with pytest.raises(InputError) as info:
        load_yaml("name: bad\nbodies:\n  - joint: {type: revolute\n    mass: 1\n", source="x.yaml")
    assert "line 4" in str(info.value) or "line 3" in str(info.value)
    assert info.value.source == "x.yaml"


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="no such file") as info:
        load_yaml(tmp_path / "nope.yaml")
    assert info.value.source.endswith("nope.yaml")
    with pytest.raises(InputError, match="no such file"):
        load_yaml(str(tmp_path / "nope.yml"))


def test_not_utf8(tmp_path):
    p = tmp_path / "bin.yaml"
    p.write_bytes(b"name: \xff\xfe\n")
    with pytest.raises(InputError, match="UTF-8"):
        load_yaml(p)


def test_yaml_tags_are_not_constructed():
    with pytest.raises(InputError, match="YAML"):
        load_yaml("!!python/object/apply:os.system ['echo hi']\n")


def test_model_from_dict_directly():
    m = model_from_dict(yaml.safe_load(MINIMAL), "given.yaml")
    assert m.source == "given.yaml"
    with pytest.raises(InputError) as info:
        model_from_dict({"name": "x", "bodies": [{"mass": 1}]}, "given.yaml")
    assert str(info.value).startswith("given.yaml: body 1: field 'joint': ")
