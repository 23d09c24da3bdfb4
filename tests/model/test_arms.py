"""The built-in industrial arms: they load, derive, and pass the numeric checks (reference RNEA
and Pinocchio); their files cite their sources; the URDF-converted ones match their sources."""
from __future__ import annotations

import numpy as np
import pytest

from anadyn.model.arms import ARMS, SOURCES_DIR, arm_yaml
from anadyn.model.library import list_robots, load_robot, robot_path
from anadyn.verify.checks import numeric_checks
from tests.conftest import derived
from tests.model.urdf_helpers import PinChain, erd_robots_dir, rel, states

ARM_NAMES = ["puma560", "stanford", "rx90", "ur5", "panda", "iiwa14"]
DOF = {"puma560": 6, "stanford": 6, "rx90": 6, "ur5": 6, "panda": 7, "iiwa14": 7}
CITES = {"puma560": ["Armstrong", "Corke"], "stanford": ["Paul", "AIM-177"],
         "rx90": ["Khalil", "Dombre", "ILLUSTRATIVE"],
         "ur5": ["ur_description", "Universal Robots"],
         "panda": ["Gaz", "franka"], "iiwa14": ["Drake", "iiwa"]}


def test_listed():
    names = [n for n, _ in list_robots()]
    for n in ARM_NAMES:
        assert n in names


@pytest.mark.parametrize("name", ARM_NAMES)
def test_arm_derives_and_checks(name):
    m = load_robot(name)
    assert m.N == DOF[name] and m.name == name
    assert not m.parameters                       # numbers only
    assert tuple(float(x) for x in m.numeric().gravity) == (0.0, 0.0, -9.81)
    checks = numeric_checks(derived(name), n_states=20)
    bad = [(c.name, c.error) for c in checks if not c.ok]
    assert not bad, bad
    assert any(c.name == "tau = Pinocchio rnea" for c in checks)


@pytest.mark.parametrize("name", ARM_NAMES)
def test_arm_file_cites_its_source(name):
    head = robot_path(name).read_text().split("\nname:")[0]
    for word in CITES[name]:
        assert word in head, (name, word)


@pytest.mark.parametrize("name", sorted(ARMS))
def test_converted_arms_match_their_sources(name):
    """robots/<name>.yaml is exactly what the importer + exporter write from the source URDF."""
    pytest.importorskip("pinocchio")
    assert robot_path(name).read_text() == arm_yaml(name)


@pytest.mark.parametrize("name", sorted(ARMS))
def test_converted_arms_agree_with_pinocchio_on_the_source(name):
    pytest.importorskip("pinocchio")
    m = load_robot(name)
    src, opts, _, _ = ARMS[name]
    pc = PinChain(SOURCES_DIR / src, [b.joint.name for b in m.bodies])
    from anadyn.numeric import reference as ref

    nm = m.numeric()
    q, dq, ddq = states(m.N, 30, 4)
    assert rel(np.array([ref.rnea(nm, *s) for s in zip(q, dq, ddq)]),
               np.array([pc.tau(*s) for s in zip(q, dq, ddq)])) < 1e-9


ERD = erd_robots_dir()


@pytest.mark.skipif(ERD is None, reason="example-robot-data is not installed")
@pytest.mark.parametrize("name,path", [("ur5", "ur_description/urdf/ur5_robot.urdf"),
                                       ("panda", "panda_description/urdf/panda.urdf")])
def test_sources_are_the_published_urdfs(name, path):
    """The trimmed sources give the same model as the full example-robot-data files."""
    from anadyn.model.arms import arm_model
    from anadyn.model.io.urdf import load_urdf

    full = load_urdf(ERD / path, **ARMS[name][1])
    ours = arm_model(name)
    assert [b.inertia for b in full.bodies] == [b.inertia for b in ours.bodies]
    assert [b.offset for b in full.bodies] == [b.offset for b in ours.bodies]
    assert [b.joint.axis for b in full.bodies] == [b.joint.axis for b in ours.bodies]
