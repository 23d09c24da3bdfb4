"""The tip frame's pose, Jacobian and J̇ q̇: against the reference recursion, Pinocchio (on our
chain and on Pinocchio's own reading of the URDF files), a DH product computed here, and the
tool's YAML reading."""
import warnings

import numpy as np
import pytest

from anadyn import derive
from anadyn.errors import InputError
from anadyn.model.io.export import model_to_yaml
from anadyn.model.library import load_yaml
from anadyn.numeric.evaluate import Evaluator
from anadyn.verify.derivative_checks import kinematic_checks
from anadyn.verify.random_robots import random_model
from tests.conftest import derived

pin = pytest.importorskip("pinocchio")


def _with_tool(model, rng):
    import dataclasses

    from anadyn.model.io.fields import rpy_matrix
    from anadyn.verify.random_robots import _frac
    import symengine as se

    off = tuple(se.Rational(*_frac(x).as_integer_ratio()) for x in rng.normal(0, 0.2, 3))
    R = rpy_matrix(*(se.RealDouble(x) for x in rng.uniform(-3, 3, 3)))
    return dataclasses.replace(model, tool=(off, R))


@pytest.mark.parametrize("seed", range(8))
def test_random_robots_agree_with_the_recursion_and_pinocchio(seed):
    rng = np.random.default_rng(300 + seed)
    model = random_model(rng, 1 + seed % 6)
    if seed % 2:
        model = _with_tool(model, rng)
    checks = kinematic_checks(derive(model), n_states=20, seed=seed)
    assert len(checks) == 6
    for c in checks:
        assert c.ok, (c.name, c.error)
        assert c.error < 1e-12, (c.name, c.error)


URDFS = [("ur5", "tool0"), ("panda", "panda_hand"), ("iiwa14", "iiwa_link_ee")]


@pytest.mark.parametrize("name,tip", URDFS)
def test_built_in_arms_match_pinocchio_on_the_urdf_itself(name, tip):
    """Pinocchio reads the URDF source; we read our converted YAML (frames made parallel to the
    base, inertias moved): the tip link's pose and Jacobian must be the same."""
    from anadyn.model.arms import SOURCES_DIR

    pm = pin.buildModelFromUrdf(str(SOURCES_DIR / f"{name}.urdf"))
    if name == "panda":                        # the fingers are held closed in our chain
        lock = [pm.getJointId(n) for n in ("panda_finger_joint1", "panda_finger_joint2")]
        pm = pin.buildReducedModel(pm, lock, pin.neutral(pm))
    assert pm.nq == pm.nv == 7 if name != "ur5" else pm.nq == 6
    pd = pm.createData()
    fid = pm.getFrameId(tip)
    ev = Evaluator(derived(name))
    rng = np.random.default_rng(5)
    for _ in range(10):
        q = rng.uniform(-np.pi, np.pi, pm.nq)
        dq = rng.normal(size=pm.nq)
        pin.forwardKinematics(pm, pd, q, dq)
        pin.updateFramePlacements(pm, pd)
        pin.computeJointJacobians(pm, pd, q)
        J = pin.getFrameJacobian(pm, pd, fid, pin.LOCAL_WORLD_ALIGNED)
        pin.computeJointJacobiansTimeVariation(pm, pd, q, dq)
        dJ = pin.getFrameJacobianTimeVariation(pm, pd, fid, pin.LOCAL_WORLD_ALIGNED)
        # the files write π/2 as 1.570796325 (2e-9 short); the importer snaps such rotations
        # to exact ones, whence differences of ~1e-11 m
        assert np.allclose(ev.fk(q), pd.oMf[fid].homogeneous, rtol=0, atol=1e-10)
        assert np.allclose(ev.jacobian(q), J, rtol=0, atol=1e-10)
        assert np.allclose(ev.Jdot_dq(q, dq), dJ @ dq, rtol=0, atol=1e-10)


def _dh(theta, d, a, alpha):
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                     [0, sa, ca, d], [0, 0, 0, 1]])


def test_puma560_tip_is_the_last_dh_frame():
    """Standard DH: T = Π Rz(q_j) Tz(d_j) Tx(a_j) Rx(α_j), the table of Corke's Puma560."""
    import yaml

    from anadyn.model.library import robot_path

    links = yaml.safe_load(robot_path("puma560").read_text())["dh"]["links"]
    ev = Evaluator(derived("puma560"))
    rng = np.random.default_rng(1)

    def num(x):
        return float(eval(str(x), {"pi": np.pi})) if x is not None else 0.0  # test data

    for _ in range(10):
        q = rng.uniform(-np.pi, np.pi, 6)
        T = np.eye(4)
        for j, L in enumerate(links):
            T = T @ _dh(q[j] + num(L.get("theta")), num(L.get("d")), num(L.get("a")),
                        num(L.get("alpha")))
        assert np.allclose(ev.fk(q), T, rtol=0, atol=1e-12)


def test_tool_of_a_description_moves_the_tip():
    text = """
name: arm2
gravity: [0, 0, -9.81]
tool: {offset: [0.1, 0, 0.05], rpy: [0, pi/2, 0]}
bodies:
  - joint: {type: revolute, axis: z}
    mass: 1
    com: [0.2, 0, 0]
  - joint: {type: revolute, axis: z}
    offset: [0.4, 0, 0]
    mass: 1
    com: [0.15, 0, 0]
"""
    m = load_yaml(text)
    ev = Evaluator(derive(m))
    q = np.array([0.3, -0.7])
    c1, s1, c12, s12 = np.cos(0.3), np.sin(0.3), np.cos(-0.4), np.sin(-0.4)
    A = np.array([[c12, -s12, 0], [s12, c12, 0], [0, 0, 1]])
    Ry = np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]])
    p = np.array([0.4 * c1, 0.4 * s1, 0]) + A @ np.array([0.1, 0, 0.05])
    T = ev.fk(q)
    assert np.allclose(T[:3, :3], A @ Ry, atol=1e-15) and np.allclose(T[:3, 3], p, atol=1e-15)
    # the planar Jacobian by hand: J_v = [z × (p − 0), z × (p − O_2)], J_ω = [z, z]
    z = np.array([0, 0, 1.0])
    O2 = np.array([0.4 * c1, 0.4 * s1, 0])
    J = np.column_stack([np.r_[np.cross(z, p), z], np.r_[np.cross(z, p - O2), z]])
    assert np.allclose(ev.jacobian(q), J, atol=1e-15)
    # the tool is kept by the exporter and read back
    again = load_yaml(model_to_yaml(m))
    assert again.tool == m.tool
    # and never enters the dynamics
    import dataclasses

    plain = Evaluator(derive(dataclasses.replace(m, tool=None)))
    assert np.array_equal(plain.tau(q, q, q), ev.tau(q, q, q))


@pytest.mark.parametrize("tool,field,words", [
    ("{offset: [0, 0], rpy: [0, 0, 0]}", "tool.offset", "3-vector"),
    ("{offset: [0, 0, 0], rpy: [0, 0]}", "tool.rpy", "three angles"),
    ("{offset: [0, 0, 0], rpy: [a, 0, 0]}", "tool.rpy.roll", "numeric"),
    ("{offst: [0, 0, 0]}", "tool.offst", "did you mean 'offset'"),
    ("[1, 2, 3]", "tool", "a mapping"),
])
def test_bad_tools_are_named(tool, field, words):
    text = f"""
name: bad
tool: {tool}
bodies:
  - joint: {{type: revolute, axis: z}}
    mass: 1
"""
    with pytest.raises(InputError) as e:
        load_yaml(text)
    assert field in str(e.value) and words in str(e.value)


def test_urdf_tip_link_is_the_tip_frame(tmp_path):
    """--tip a link fixed to the last body: the tip frame is that link's frame."""
    from anadyn.model.arms import SOURCES_DIR
    from anadyn.model.library import load_robot

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a = load_robot(str(SOURCES_DIR / "ur5.urdf"))                 # wrist_3_link
        b = load_robot(str(SOURCES_DIR / "ur5.urdf"), tip="tool0")
    ea, eb = Evaluator(derive(a)), Evaluator(derive(b))
    q = np.linspace(-1, 1, 6)
    Ta, Tb = ea.fk(q), eb.fk(q)
    # tool0 is 0.0823 m along wrist_3_link's y axis
    assert np.allclose(Tb[:3, 3], Ta[:3, 3] + Ta[:3, :3] @ [0, 0.0823, 0], atol=1e-12)
    assert np.allclose(ea.tau(q, q, q), eb.tau(q, q, q), rtol=1e-13)
