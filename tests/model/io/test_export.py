"""Export: YAML formal description and URDF, round trips that keep the dynamics,
`anadyn convert`."""
from __future__ import annotations

import numpy as np
import pytest
import symengine as se

from anadyn.errors import InputError
from anadyn.model.io.export import model_to_urdf, model_to_yaml
from anadyn.model.io.urdf import load_urdf
from anadyn.model.library import list_robots, load_robot, load_yaml
from anadyn.numeric import reference as ref
from anadyn.verify.random_robots import random_model
from tests.model.urdf_helpers import DATA, PinChain, rel, states

TOL = 1e-9


def same_model(a, b) -> bool:
    """Exactly the same bodies (expressions compared after expansion) and gravity."""
    def eq(x, y):
        return se.expand(se.sympify(x) - se.sympify(y)) == 0
    if a.N != b.N or not all(eq(x, y) for x, y in zip(a.gravity, b.gravity)):
        return False
    for p, q in zip(a.bodies, b.bodies):
        if (p.name, p.joint.name, p.joint.type.name) != (q.name, q.joint.name, q.joint.type.name):
            return False
        vals = [(p.joint.axis, q.joint.axis), (p.offset, q.offset),
                (p.first_moment, q.first_moment), ((p.mass,), (q.mass,))]
        vals += [(r, s) for r, s in zip(p.inertia, q.inertia)]
        if p.joint.pitch is not None or q.joint.pitch is not None:
            vals.append(((p.joint.pitch,), (q.joint.pitch,)))
        if not all(eq(x, y) for u, v in vals for x, y in zip(u, v)):
            return False
    return dict(a.defaults) == dict(b.defaults)


def tau_error(m1, m2, n=30, seed=0, values=None) -> float:
    a, b = m1.numeric(values), m2.numeric(values)
    q, dq, ddq = states(m1.N, n, seed)
    return rel(np.array([ref.rnea(a, *s) for s in zip(q, dq, ddq)]),
               np.array([ref.rnea(b, *s) for s in zip(q, dq, ddq)]))


@pytest.mark.parametrize("name", [n for n, _ in list_robots()])
def test_yaml_round_trip_of_builtins(name):
    m = load_robot(name)
    back = load_yaml(model_to_yaml(m), source="<exported>")
    assert same_model(m, back)
    assert model_to_yaml(back, header="") == model_to_yaml(m, header="")   # deterministic


@pytest.mark.parametrize("seed", range(6))
def test_yaml_round_trip_of_random_robots(seed):
    m = random_model(np.random.default_rng(seed), 1 + seed)
    assert same_model(m, load_yaml(model_to_yaml(m)))


@pytest.mark.parametrize("seed", range(6))
def test_yaml_urdf_yaml_keeps_tau(seed):
    """YAML → URDF → YAML: the same τ at random states (random axes, offsets, full tensors)."""
    pytest.importorskip("pinocchio")
    rng = np.random.default_rng(50 + seed)
    m = random_model(rng, 2 + seed, joint_types=("revolute", "prismatic"), gravity="random")
    m = load_yaml(model_to_yaml(m))
    via = load_urdf(model_to_urdf(m), source="<urdf>", gravity=m.gravity)   # URDF has none
    assert [b.name for b in via.bodies] == [b.name for b in m.bodies]
    back = load_yaml(model_to_yaml(via))
    assert tau_error(m, back) < TOL
    assert tau_error(m, via) < TOL


def test_urdf_yaml_urdf_keeps_tau():
    """URDF → YAML → URDF: Pinocchio gives the same τ on the written URDF as on the original."""
    pytest.importorskip("pinocchio")
    src = DATA / "chain_fixed_rpy.urdf"
    m = load_urdf(src)
    again = model_to_urdf(load_yaml(model_to_yaml(m)))
    joints = [b.joint.name for b in m.bodies]
    p1 = PinChain(src, joints)
    p2 = PinChain(None, joints, text=again)
    q, dq, ddq = states(m.N, 50, 2)
    assert rel(np.array([p1.tau(*s) for s in zip(q, dq, ddq)]),
               np.array([p2.tau(*s) for s in zip(q, dq, ddq)])) < TOL
    # gravity is not URDF: none is written, and the reader assumes ROS's unless told
    text = model_to_urdf(load_robot("telegin-fig3"))
    assert "<gravity" not in text
    assert tuple(load_urdf(text, source="<fig3>").gravity) == (0, 0, se.Rational(-981, 100))
    g = load_urdf(text, source="<fig3>", gravity="0,-9.81,0").gravity
    assert tuple(g) == (0, se.Rational(-981, 100), 0)


def test_puma560_with_its_asymmetric_friction_is_refused_by_urdf():
    with pytest.raises(InputError, match="symmetric Coulomb"):
        model_to_urdf(load_robot("puma560"))


def test_exported_puma560_has_one_coordinate_per_joint():
    """URDF export writes revolute joints with limits, not continuous ones: Pinocchio reads
    PUMA 560 with nq = nv = 6 (a continuous joint would take two, cos q and sin q), and the
    same τ as the model at random states."""
    pin = pytest.importorskip("pinocchio")
    m = load_robot("puma560").without_drives()     # URDF: no asymmetric Coulomb friction
    text = model_to_urdf(m)
    assert "<gravity" not in text and 'type="continuous"' not in text
    assert text.count('type="revolute"') == 6 and text.count("<limit ") == 6
    pm = pin.buildModelFromXML(text)
    assert (pm.nq, pm.nv) == (6, 6)
    assert all(pm.joints[k].nq == 1 for k in range(1, pm.njoints))
    joints = [b.joint.name for b in m.bodies]
    chain = PinChain(None, joints, gravity=[float(c) for c in m.gravity], text=text)
    nm = m.numeric()
    q, dq, ddq = states(m.N, 20, 5)
    assert rel(np.array([chain.tau(*s) for s in zip(q, dq, ddq)]),
               np.array([ref.rnea(nm, *s) for s in zip(q, dq, ddq)])) < TOL


def test_telegin_to_urdf_keeps_tau():
    pytest.importorskip("pinocchio")
    m = load_robot("telegin-fig1")
    via = load_urdf(model_to_urdf(m), source="<fig1>", gravity=m.numeric().gravity)
    assert tau_error(m, via) < TOL


def test_urdf_export_refuses_helical():
    with pytest.raises(InputError, match="no screw joint"):
        model_to_urdf(random_model(np.random.default_rng(1), 2, joint_types=("helical",)))


def test_yaml_output_is_readable():
    text = model_to_yaml(load_robot(DATA / "branching.urdf", tip="wrist"))
    assert "name: forked" in text and "gravity: {axis: -z, value: 9.81}" in text
    # the URDF's <limit lower="-3" upper="3" velocity="1"> is kept
    assert "joint: {type: revolute, axis: z, name: j1, limits: {q: [-3.0, 3.0], dq: 1.0}}" in text
    assert "offset: [0, 0, 0.2]" in text
    assert "at: com" in text


def test_convert_command(tmp_path, capsys):
    from anadyn.cli import main

    assert main(["convert", "telegin-fig3"]) == 0
    out = capsys.readouterr().out
    assert same_model(load_yaml(out), load_robot("telegin-fig3"))
    pytest.importorskip("pinocchio")
    target = tmp_path / "fork.yaml"
    assert main(["convert", str(DATA / "branching.urdf"), "--tip", "finger_a",
                 "--gravity", "0,-9.81,0", "--out", str(target)]) == 0
    m = load_yaml(target)
    assert [b.joint.name for b in m.bodies] == ["j1", "j2", "finger_a_joint"]
    assert tuple(m.gravity) == (0, se.Rational(-981, 100), 0)
    urdf = tmp_path / "fig3.urdf"
    assert main(["convert", "telegin-fig3", "--to", "urdf", "--out", str(urdf)]) == 0
    assert tau_error(load_robot("telegin-fig3"), load_robot(urdf, gravity="0,-9.81,0")) < TOL
    assert main(["convert", "telegin-fig3", "--to", "sdf"]) == 2
    assert "--to expects yaml or urdf" in capsys.readouterr().err


def test_joint_limits_are_written_and_read_back(tmp_path):
    """`limits:` survive a YAML round trip, and the URDF gets the joint's own <limit>."""
    from anadyn.model.io.export import model_to_urdf, model_to_yaml
    from anadyn.model.library import load_yaml

    text = """
name: limited
gravity: {axis: -y, value: 9.81}
bodies:
  - joint: {type: revolute, axis: z, limits: {q: [-2.8, 2.75], dq: 3.5}}
    mass: 1
    com: {direction: x, distance: 0.2}
    inertia: {xx: 0.01, yy: 0.02, zz: 0.02, at: com}
  - joint: {type: prismatic, axis: x, limits: {dq: 0.4}}
    mass: 0.5
    inertia: {xx: 0.001, yy: 0.001, zz: 0.001, at: com}
"""
    m = load_yaml(text)
    back = load_yaml(model_to_yaml(m))
    assert [b.joint.limits for b in back.bodies] == [b.joint.limits for b in m.bodies]
    assert m.bodies[0].joint.limits[:2] == (-2.8, 2.75)
    urdf = model_to_urdf(m)
    assert 'lower="-2.8" upper="2.75"' in urdf and 'velocity="3.5"' in urdf
    assert 'velocity="0.4"' in urdf
