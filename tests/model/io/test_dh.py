"""DH tables (standard and modified) → model, against Pinocchio built directly from the same DH
frames (joint placements and link inertias taken from the DH transforms, not from the
converter), for random tables of 1–8 joints."""
from __future__ import annotations

import numpy as np
import pytest
import symengine as se
import yaml

from anadyn.errors import InputError
from anadyn.model.library import load_yaml
from anadyn.numeric import reference as ref
from tests.model.urdf_helpers import rel, states

pin = pytest.importorskip("pinocchio")

TOL = 1e-9
NICE_ANGLES = ["0", "pi/2", "-pi/2", "pi", "pi/3", "-pi/4", "2*pi/3"]


def _rz(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def _rx(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def _se3(R, p):
    return pin.SE3(np.asarray(R, float), np.asarray(p, float))


def _angle(text):
    return float(eval(text, {"pi": np.pi}))  # test-side only: our own literal strings


def random_table(rng, n, convention):
    """A random DH description (as YAML data) and the same numbers for the reference."""
    links, rows = [], []
    for j in range(n):
        jt = "prismatic" if rng.random() < 0.3 else "revolute"
        if rng.random() < 0.6:
            theta, alpha = (NICE_ANGLES[rng.integers(len(NICE_ANGLES))] for _ in range(2))
        else:
            theta, alpha = (repr(round(float(x), 6)) for x in rng.uniform(-np.pi, np.pi, 2))
        a, d = (round(float(x), 4) for x in rng.normal(0, 0.3, 2))
        m = round(float(rng.uniform(0.5, 5)), 3)
        c = [round(float(x), 4) for x in rng.normal(0, 0.1, 3)]
        # a valid tensor about the mass centre: Q diag(I1, I2, I3) Qᵀ with triangle-safe moments
        s = rng.uniform(0.002, 0.05, 3) * m
        p = np.array([s[1] + s[2], s[0] + s[2], s[0] + s[1]])
        Q = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        Ic = np.round(Q @ np.diag(p) @ Q.T, 6)
        at = "frame" if rng.random() < 0.3 else "com"
        I_given = Ic if at == "com" else Ic + m * (np.dot(c, c) * np.eye(3) - np.outer(c, c))
        row = {"type": jt, "theta": theta, "d": d, "a": a, "alpha": alpha, "mass": m, "com": c,
               "inertia": {"xx": float(I_given[0, 0]), "yy": float(I_given[1, 1]),
                           "zz": float(I_given[2, 2]), "xy": float(-I_given[0, 1]),
                           "xz": float(-I_given[0, 2]), "yz": float(-I_given[1, 2]), "at": at}}
        links.append(row)
        # the reference sees exactly the numbers the YAML holds
        I_ref = np.array([[row["inertia"]["xx"], -row["inertia"]["xy"], -row["inertia"]["xz"]],
                          [-row["inertia"]["xy"], row["inertia"]["yy"], -row["inertia"]["yz"]],
                          [-row["inertia"]["xz"], -row["inertia"]["yz"], row["inertia"]["zz"]]])
        if at == "frame":
            cc = np.array(c)
            I_ref = I_ref - m * (cc @ cc * np.eye(3) - np.outer(cc, cc))
        rows.append((jt, _angle(theta), d, a, _angle(alpha), m, np.array(c), I_ref))
    g = [0.0, 0.0, -9.81] if rng.random() < 0.5 else [float(x) for x in
                                                       np.round(rng.normal(0, 5, 3), 3)]
    data = {"name": f"dh-{convention}-{n}", "gravity": g,
            "dh": {"convention": convention, "links": links}}
    return data, rows, g


def pinocchio_from_dh(rows, convention, g):
    """Pinocchio's model of the DH chain: joint j about/along z of its DH frame."""
    model = pin.Model()
    parent = 0
    for j, (jt, th, d, a, al, m, c, Ic) in enumerate(rows):
        link = (_rz(th), np.array([0, 0, d]))       # Rz(θ) Tz(d), then Tx(a) Rx(α)
        if convention == "standard":
            # frame j-1 carries joint j; A_j = Rz(θ)Tz(d)Tx(a)Rx(α) puts frame j on link j
            prev = rows[j - 1] if j > 0 else None
            if prev is None:
                placement = pin.SE3.Identity()
            else:
                _, th0, d0, a0, al0 = prev[:5]
                placement = _se3(_rz(th0), [0, 0, d0]) * _se3(np.eye(3), [a0, 0, 0]) \
                    * _se3(_rx(al0), [0, 0, 0])
            body = _se3(_rz(th), [0, 0, d]) * _se3(np.eye(3), [a, 0, 0]) * _se3(_rx(al), [0, 0, 0])
        else:
            placement = _se3(_rx(al), [0, 0, 0]) * _se3(np.eye(3), [a, 0, 0]) \
                * _se3(link[0], link[1])
            body = pin.SE3.Identity()
        jm = pin.JointModelRZ() if jt == "revolute" else pin.JointModelPZ()
        jid = model.addJoint(parent, jm, placement, f"j{j + 1}")
        model.appendBodyToJoint(jid, pin.Inertia(m, c, Ic), body)
        parent = jid
    model.gravity.linear = np.array(g, dtype=float)
    return model, model.createData()


CASES = [(conv, n, seed) for conv in ("standard", "modified") for n, seed in
         zip(range(1, 9), range(8))]


@pytest.mark.parametrize("convention,n,seed", CASES)
def test_random_dh_tables(convention, n, seed):
    rng = np.random.default_rng(100 * n + seed + (0 if convention == "standard" else 7))
    data, rows, g = random_table(rng, n, convention)
    model = load_yaml(yaml.safe_dump(data, sort_keys=False))
    assert model.N == n
    nm = model.numeric()
    pm, pd = pinocchio_from_dh(rows, convention, g)
    q, dq, ddq = states(n, 40, seed)
    ours = np.array([ref.rnea(nm, *s) for s in zip(q, dq, ddq)])
    theirs = np.array([pin.rnea(pm, pd, *s) for s in zip(q, dq, ddq)])
    assert rel(ours, theirs) < TOL
    H = np.array([ref.mass_matrix(nm, x) for x in q[:5]])
    pH = np.array([np.triu(pin.crba(pm, pd, x)) + np.triu(pin.crba(pm, pd, x), 1).T for x in q[:5]])
    assert rel(H, pH) < TOL


def test_dh_derivation_agrees():
    """The derived equations of a DH robot (not only its model) agree with Pinocchio."""
    from anadyn import derive
    from tests.model.urdf_helpers import derived_functions

    rng = np.random.default_rng(5)
    data, rows, g = random_table(rng, 4, "modified")
    model = load_yaml(yaml.safe_dump(data, sort_keys=False))
    tau, H, h, G = derived_functions(derive(model))
    pm, pd = pinocchio_from_dh(rows, "modified", g)
    q, dq, ddq = states(4, 50, 3)
    assert rel(tau(q, dq, ddq), np.array([pin.rnea(pm, pd, *s) for s in zip(q, dq, ddq)])) < TOL


def test_exact_angles_give_exact_axes():
    text = """
name: two
dh:
  convention: standard
  links:
    - {alpha: pi/2, a: 0.5, mass: 1}
    - {sigma: 1, theta: pi/3, mass: 2, com: [0, 0, 0.1]}
"""
    m = load_yaml(text)
    assert tuple(m.bodies[0].joint.axis) == (0, 0, 1)
    assert tuple(m.bodies[1].joint.axis) == (0, -1, 0)     # z_1 = Rx(pi/2) z
    assert m.bodies[1].joint.type.name == "prismatic"
    assert tuple(m.bodies[1].offset) == (se.Rational(1, 2), 0, 0)
    assert tuple(m.gravity) == (0, 0, se.Rational(-981, 100))


def test_symbolic_lengths_and_masses():
    text = """
name: sym
defaults: {l1: 0.4, m1: 2.0, m2: 1.0}
dh:
  convention: modified
  links:
    - {mass: m1, com: [0, 0, 0.1]}
    - {alpha: pi/2, a: l1, mass: m2}
"""
    m = load_yaml(text)
    assert {str(s) for s in m.parameters} == {"l1", "m1", "m2"}
    assert m.bodies[1].offset[0] == se.Symbol("l1")


@pytest.mark.parametrize("row,field,words", [
    ("{alpha: a1, mass: 1}", "alpha", "must be numeric"),
    ("{type: helical, mass: 1}", "type", "revolute or prismatic"),
    ("{sigma: 2, mass: 1}", "sigma", "0 (revolute) or 1"),
    ("{sigma: 1, type: revolute, mass: 1}", "sigma", "not both"),
    ("{mass: -1}", "mass", "must be positive"),
    ("{mass: 1, lenght: 2}", "lenght", "unknown field"),
    ("{mass: 1, inertia: {xx: 1, yy: 1, zz: 1, at: pole}}", "inertia.at", "'com' or 'frame'"),
])
def test_dh_errors(row, field, words):
    text = f"name: bad\ndh:\n  convention: standard\n  links:\n    - {row}\n"
    with pytest.raises(InputError) as info:
        load_yaml(text, source="bad.yaml")
    msg = str(info.value)
    assert msg.startswith("bad.yaml: body 1 (link1): ") and f"field '{field}'" in msg, msg
    assert words in msg


def test_dh_top_level_errors():
    with pytest.raises(InputError, match="field 'dh.convention'.*standard or modified"):
        load_yaml("name: x\ndh: {convention: weird, links: [{mass: 1}]}\n")
    with pytest.raises(InputError, match="not both"):
        load_yaml("name: x\nbodies: []\ndh: {convention: standard, links: [{mass: 1}]}\n")
    with pytest.raises(InputError, match="non-empty list of links"):
        load_yaml("name: x\ndh: {convention: standard, links: []}\n")
