"""URDF import: fixtures written here, malformed files, and the serial arms of example-robot-data,
each against Pinocchio loading the same URDF (derived tau, H, h, G at 50 random states)."""
from __future__ import annotations

import sys

import numpy as np
import pytest
import symengine as se

from anadyn.errors import InputError
from anadyn.model.library import load_robot
from anadyn.model.io.urdf import load_urdf
from anadyn.numeric import reference as ref
from tests.model.urdf_helpers import DATA, PinChain, compare_derived, erd_robots_dir, rel, states

pytest.importorskip("pinocchio")

TOL = 1e-9
FIXTURE = DATA / "chain_fixed_rpy.urdf"
FORK = DATA / "branching.urdf"


def joint_names(model):
    return [b.joint.name for b in model.bodies]


def ref_vs_pin(model, pc, n=30):
    nm = model.numeric()
    q, dq, ddq = states(model.N, n, 1)
    return rel(np.array([ref.rnea(nm, *s) for s in zip(q, dq, ddq)]),
               np.array([pc.tau(*s) for s in zip(q, dq, ddq)]))


# --------------------------------------------------------------------------------------------
# fixtures

def test_fixture_agrees_with_pinocchio():
    """Fixed-joint merging, generic rpy origins, arbitrary axes, continuous and prismatic."""
    m = load_robot(FIXTURE)
    assert [b.name for b in m.bodies] == ["upper", "fore", "rod"]
    assert joint_names(m) == ["shoulder", "elbow", "slide"]
    assert [b.joint.type.name for b in m.bodies] == ["revolute", "revolute", "prismatic"]
    assert tuple(m.gravity) == (0, 0, se.Rational(-981, 100))
    err = compare_derived(m, PinChain(FIXTURE, joint_names(m)))
    assert max(err.values()) < TOL, err


def _rpy(r, p, y):
    """URDF's fixed-axis roll-pitch-yaw: R = Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return Rz @ Ry @ Rx


def _T(xyz, rpy):
    T = np.eye(4)
    T[:3, :3] = _rpy(*rpy)
    T[:3, 3] = xyz
    return T


def test_fixed_joint_merging_by_hand():
    """Body 1 = link 'upper' + link 'upper_cover' (fixed), combined here from the file's numbers
    without Pinocchio: masses add, mass centres average, inertias rotate and shift to the pole."""
    m = load_robot(FIXTURE).numeric()
    T_pole = _T([0.1, 0, 0.05], [0, 0, np.pi / 2]) @ _T([0, 0, 0.3], [0, 0, 0])
    T_cover = T_pole @ _T([0.05, -0.02, 0.2], [0.3, -0.2, 0.5])
    parts = [  # (frame of the inertial, mass, tensor about the centre in that frame)
        (T_pole @ _T([0.02, 0.01, 0.15], [0, 0, 0]), 2.5,
         np.array([[0.02, 0.001, -0.002], [0.001, 0.025, 0.0005], [-0.002, 0.0005, 0.01]])),
        (T_cover @ _T([0.01, 0, 0.02], [0.1, 0.4, -0.3]), 0.8,
         np.array([[0.004, 0, 0.0003], [0, 0.003, 0], [0.0003, 0, 0.002]])),
    ]
    pole = T_pole[:3, 3]
    mass = sum(p[1] for p in parts)
    first = sum(p[1] * (p[0][:3, 3] - pole) for p in parts)
    I_pole = np.zeros((3, 3))
    for T, mi, Ic in parts:
        d = T[:3, 3] - pole
        I_pole += T[:3, :3] @ Ic @ T[:3, :3].T + mi * (d @ d * np.eye(3) - np.outer(d, d))
    assert np.isclose(m.mass[0], mass, rtol=1e-14)
    assert np.allclose(m.first_moment[0], first, rtol=1e-12, atol=1e-14)
    assert np.allclose(m.inertia[0], I_pole, rtol=1e-12, atol=1e-14)
    assert np.allclose(m.offset[0], pole, atol=1e-15)
    # axis of the continuous joint: (1, 2, 2)/3 turned by the frames above it
    R_elbow = T_cover[:3, :3] @ _rpy(np.pi / 2, 0, 0)
    assert np.allclose(m.axis[1], R_elbow @ np.array([1, 2, 2]) / 3, atol=1e-14)


def test_axis_aligned_urdf_stays_exact():
    m = load_robot(FORK, tip="finger_a")
    values = [c for b in m.bodies for c in (*b.joint.axis, *b.offset, b.mass, *b.first_moment,
                                            *(x for row in b.inertia for x in row))]
    assert all(se.sympify(v).is_Rational or se.sympify(v).is_Integer for v in values)
    assert tuple(m.bodies[1].offset) == (se.Rational(3, 10), 0, 0)
    assert tuple(m.bodies[1].joint.axis) == (0, -1, 0)    # z turned by rpy (pi/2, 0, 0)


def test_branching_needs_a_tip():
    with pytest.raises(InputError) as info:
        load_robot(FORK)
    msg = str(info.value)
    assert "branching.urdf" in msg and "--tip" in msg and "finger_a, finger_b" in msg
    assert "\n" not in msg


@pytest.mark.parametrize("opts,chain", [
    ({"tip": "finger_a"}, ["j1", "j2", "finger_a_joint"]),
    ({"tip": "wrist"}, ["j1", "j2"]),
    ({"base": "arm", "tip": "finger_a"}, ["j2", "finger_a_joint"]),
])
def test_branching_chains(opts, chain):
    """The other branches are held at zero and merged, as pin.buildReducedModel does."""
    m = load_robot(FORK, **opts)
    assert joint_names(m) == chain
    assert ref_vs_pin(m, PinChain(FORK, chain)) < TOL


def test_mimic_on_the_chain_is_an_error():
    with pytest.raises(InputError, match=r"joint 'finger_b_joint': field 'mimic'"):
        load_robot(FORK, tip="finger_b")


def test_chain_option_errors():
    with pytest.raises(InputError, match="is not below the base link 'finger_a'"):
        load_robot(FORK, base="finger_a", tip="arm")
    with pytest.raises(InputError, match=r"--tip: the URDF has no link 'hand'; its links: base"):
        load_robot(FORK, tip="hand")
    with pytest.raises(InputError, match="no movable joint"):
        load_robot(FORK, base="finger_a")
    with pytest.raises(InputError, match="not a URDF file"):
        load_robot("telegin-fig1", tip="x")


def test_gravity_option():
    m = load_robot(FORK, tip="wrist", gravity="0, 0, -1.62")
    assert tuple(m.gravity) == (0, 0, se.Rational(-162, 100))
    assert load_urdf(FORK, tip="wrist", gravity=[0, -9.81, 0]).gravity[1] == se.Rational(-981, 100)
    m2 = load_robot("telegin-fig3", gravity="0,-9.81,0")
    assert tuple(m2.gravity) == (0, se.Rational(-981, 100), 0)
    with pytest.raises(InputError, match="three comma-separated"):
        load_robot(FORK, tip="wrist", gravity="1,2")


def test_missing_pinocchio(monkeypatch):
    monkeypatch.setitem(sys.modules, "pinocchio", None)
    with pytest.raises(InputError, match="needs Pinocchio"):
        load_urdf(FIXTURE)


# --------------------------------------------------------------------------------------------
# malformed files: one line naming the file, the link or joint and the field

LINK = ('<link name="{n}"><inertial><mass value="{m}"/>'
        '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>')
JOINT = ('<joint name="{n}" type="{t}"><parent link="{p}"/><child link="{c}"/>'
         '<axis xyz="{a}"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')


def _robot(*parts):
    return "<robot name='bad'>" + "".join(parts) + "</robot>"


def _ok_links(*names, m=1):
    return [LINK.format(n=n, m=m) for n in names]


BAD = {
    "unknown parent": (_robot(*_ok_links("a", "b"), JOINT.format(n="j1", t="revolute", p="nowhere",
                                                                  c="b", a="0 0 1")),
                       ["joint 'j1'", "field 'parent'", "unknown link 'nowhere'"]),
    "cycle": (_robot(*_ok_links("root", "a", "b", "c"),
                     JOINT.format(n="j0", t="revolute", p="root", c="a", a="0 0 1"),
                     JOINT.format(n="j1", t="revolute", p="b", c="c", a="0 0 1"),
                     JOINT.format(n="j2", t="revolute", p="c", c="b", a="0 0 1")),
              ["cycle", "'b'", "'c'"]),
    "two parents": (_robot(*_ok_links("a", "b", "c"),
                           JOINT.format(n="j1", t="revolute", p="a", c="c", a="0 0 1"),
                           JOINT.format(n="j2", t="revolute", p="b", c="c", a="0 0 1")),
                    ["joint 'j2'", "field 'child'", "already has the parent joint 'j1'"]),
    "missing inertial": (_robot(*_ok_links("a"), '<link name="b"/>',
                                JOINT.format(n="j1", t="revolute", p="a", c="b", a="0 0 1")),
                         ["link 'b'", "field 'inertial'", "missing"]),
    "zero mass": (_robot(*_ok_links("a"), LINK.format(n="b", m=0),
                         JOINT.format(n="j1", t="revolute", p="a", c="b", a="0 0 1")),
                  ["link 'b'", "field 'inertial.mass'", "must be positive, found 0"]),
    "negative mass": (_robot(*_ok_links("a"), LINK.format(n="b", m=-2),
                             JOINT.format(n="j1", t="revolute", p="a", c="b", a="0 0 1")),
                      ["link 'b'", "field 'inertial.mass'", "must be positive, found -2"]),
    "zero axis": (_robot(*_ok_links("a", "b"),
                         JOINT.format(n="j1", t="revolute", p="a", c="b", a="0 0 0")),
                  ["joint 'j1'", "field 'axis.xyz'", "zero length"]),
    "bad number": (_robot(*_ok_links("a", "b"), JOINT.format(
        n="j1", t="revolute", p="a", c="b", a="0 0 x")), ["joint 'j1'", "field 'axis.xyz'"]),
    "unknown type": (_robot(*_ok_links("a", "b"),
                            JOINT.format(n="j1", t="hinge", p="a", c="b", a="0 0 1")),
                     ["joint 'j1'", "field 'type'", "'hinge'"]),
    "floating": (_robot(*_ok_links("a", "b"),
                        JOINT.format(n="j1", t="floating", p="a", c="b", a="0 0 1")),
                 ["joint 'j1'", "field 'type'", "floating joints are not supported"]),
    "planar": (_robot(*_ok_links("a", "b"),
                      JOINT.format(n="j1", t="planar", p="a", c="b", a="0 0 1")),
               ["joint 'j1'", "field 'type'", "planar joints are not supported"]),
    "no limit": (_robot(*_ok_links("a", "b"), '<joint name="j1" type="revolute"><parent '
                        'link="a"/><child link="b"/></joint>'),
                 ["joint 'j1'", "field 'limit'"]),
    "inertia missing": (_robot(*_ok_links("a"), '<link name="b"><inertial><mass value="1"/>'
                               '</inertial></link>',
                               JOINT.format(n="j1", t="revolute", p="a", c="b", a="0 0 1")),
                        ["link 'b'", "field 'inertial.inertia'", "missing"]),
    "not xml": ("<robot name='x'><link name='a'></robot>", ["not well-formed XML at line 1"]),
    "not urdf": ("<sdf version='1.6'/>", ["not a URDF file"]),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_malformed_urdf(tmp_path, case, capsys):
    text, expected = BAD[case]
    path = tmp_path / "bad_arm.urdf"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        load_robot(path)
    msg = str(info.value)
    assert msg.startswith(str(path) + ": ") and "\n" not in msg, msg
    for part in expected:
        assert part in msg, (part, msg)
    from anadyn.cli import main

    assert main(["convert", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bad_arm.urdf" in err and "Traceback" not in err


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        load_robot(str(tmp_path / "absent.urdf"))


# --------------------------------------------------------------------------------------------
# example-robot-data: every serial arm it ships

ERD_ARMS = [
    ("ur_description/urdf/ur3_robot.urdf", {}),
    ("ur_description/urdf/ur5_robot.urdf", {}),
    ("ur_description/urdf/ur10_robot.urdf", {}),
    ("panda_description/urdf/panda.urdf", {"tip": "panda_hand"}),
    ("panda_description/urdf/panda.urdf", {"tip": "panda_leftfinger"}),
    ("kinova_description/robots/kinova.urdf", {}),
    ("z1_description/urdf/z1.urdf", {}),
    ("xarm_description/urdf/xarm7.urdf", {}),
    ("talos_data/robots/talos_left_arm.urdf", {}),
    ("so_arm_description/urdf/so100.urdf", {}),
    ("so_arm_description/urdf/so101.urdf", {}),
    ("double_pendulum_description/urdf/double_pendulum_continuous.urdf", {}),
    ("finger_edu_description/robots/finger_edu.urdf", {}),
]
ERD = erd_robots_dir()


@pytest.mark.skipif(ERD is None, reason="example-robot-data is not installed "
                    "(pip install example-robot-data, ~130 MB) - the fixtures above cover the code")
@pytest.mark.parametrize("path,opts", ERD_ARMS,
                         ids=[p.split("/")[-1] + ("-" + o["tip"] if o else "")
                              for p, o in ERD_ARMS])
def test_example_robot_data_arm(path, opts):
    file = ERD / path
    m = load_robot(file, **opts)
    err = compare_derived(m, PinChain(file, joint_names(m)), n_states=50)
    assert max(err.values()) < TOL, err


def test_example_robot_data_arms_are_all_there():
    """When example-robot-data is installed, every arm listed above is in it (a renamed file
    would otherwise skip silently); when it is not, the skip is reported."""
    if ERD is None:
        pytest.skip("example-robot-data is absent: its URDF arms are skipped "
                    "(pip install example-robot-data to run them)")
    missing = [p for p, _ in ERD_ARMS if not (ERD / p).is_file()]
    assert not missing, missing
