"""The built-in puma560 is the Robotics Toolbox's (Corke's) published PUMA 560: link inertias as
published (link 3's unrealisable I_yy = 0.086, by the file's opt-in), armature G² J_m, viscous
G² B and asymmetric Coulomb |G| T_c± friction.  ``anadyn eval puma560`` equals the toolbox's
``Puma560().rne(q, qd, qdd)``: against a stored fixture the toolbox computed
(data/make_puma560_rtb.py), and live when ``roboticstoolbox`` is importable."""
from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

from anadyn import load
from anadyn.errors import InputError
from anadyn.model.checks import UnrealisableInertiaWarning
from anadyn.model.io.dh import model_from_dh
from anadyn.numeric.evaluate import Evaluator
from anadyn.verify.pinocchio_model import build_pinocchio
from tests.cli import run
from tests.conftest import derived

FIXTURE = Path(__file__).parent / "data" / "puma560_rtb.json"


def rel(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def fixture_states():
    return json.loads(FIXTURE.read_text())["states"]


def test_fixture_from_the_toolbox_equals_anadyn_tau():
    ev = Evaluator(derived("puma560"))
    for s in fixture_states():
        tau = ev.tau(np.array(s["q"]), np.array(s["qd"]), np.array(s["qdd"]))
        assert rel(tau, s["tau"]) < 1e-9, s


def test_anadyn_eval_json_equals_the_toolbox_fixture():
    s = fixture_states()[0]
    args = [f"--q={','.join(map(repr, s['q']))}", f"--dq={','.join(map(repr, s['qd']))}",
            f"--ddq={','.join(map(repr, s['qdd']))}"]
    rc, out, err = run("eval", "puma560", *args, "--json", "--no-cache")
    assert rc == 0, err
    assert rel(json.loads(out)["tau"], s["tau"]) < 1e-9
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("anadyn: warning: ") \
        and "body 3 (link3)" in lines[0] and "unrealisable" in lines[0], err


def test_live_against_the_toolbox():
    rtb = pytest.importorskip("roboticstoolbox")
    robot = rtb.models.DH.Puma560()
    ev = Evaluator(derived("puma560"))
    rng = np.random.default_rng(11)
    for _ in range(20):
        q, qd, qdd = rng.uniform(-3, 3, 6), rng.uniform(-2, 2, 6), rng.uniform(-5, 5, 6)
        assert rel(ev.tau(q, qd, qdd), robot.rne(q, qd, qdd)) < 1e-9
    # each part on its own: gravity, armature (qd = 0), one-sided Coulomb friction
    z = np.zeros(6)
    q = rng.uniform(-3, 3, 6)
    for qd, qdd in ((z, z), (z, rng.uniform(-5, 5, 6)), (np.full(6, 1e-3), z),
                    (np.full(6, -1e-3), z)):
        assert rel(ev.tau(q, qd, qdd), robot.rne(q, qd, qdd)) < 1e-9


def test_drives_are_the_toolbox_formulas():
    """I_a = G² J_m, F_v = G² B, F_c+ = |G| T_c+, F_c− = −|G| T_c− (joint 1: G = −62.6111)."""
    j = load("puma560").bodies[0].joint
    G = 62.6111
    assert float(j.armature) == pytest.approx(G**2 * 200e-6, rel=1e-14)
    assert float(j.viscous) == pytest.approx(G**2 * 1.48e-3, rel=1e-14)
    assert [float(c) for c in j.coulomb] == pytest.approx([G * 0.395, G * 0.435], rel=1e-14)


def test_pinocchio_agrees_with_the_armature():
    pin = pytest.importorskip("pinocchio")
    model = load("puma560")
    ev = Evaluator(derived("puma560"))
    pm, pd = build_pinocchio(model.numeric(ev.values))
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, qd, qdd = rng.uniform(-3, 3, 6), rng.uniform(-2, 2, 6), rng.uniform(-5, 5, 6)
        tau = pin.rnea(pm, pd, q, qd, qdd) + ev.F(qd)
        assert rel(ev.tau(q, qd, qdd), tau) < 1e-9
        assert rel(ev.H(q), pin.crba(pm, pd, q)) < 1e-9


def _table(**top):
    link = {"type": "revolute", "d": 0, "a": 0.3, "alpha": 0, "mass": 1.0,
            "inertia": {"xx": 0.066, "yy": 0.086, "zz": 0.0125}}
    return {"name": "t", "dh": {"convention": "standard", "links": [link]}, **top}


def test_unrealisable_tensor_needs_the_opt_in():
    with pytest.raises(InputError, match="no rigid body") as info:
        model_from_dh(_table(), "<t>")
    assert info.value.body == 1 and info.value.field == "inertia"
    with pytest.warns(UnrealisableInertiaWarning, match="body 1"):
        m = model_from_dh(_table(unrealisable={"bodies": [1], "reason": "published"}), "<t>")
    assert m.unrealisable == (1,) and m.unrealisable_reason == "published"


@pytest.mark.parametrize("opt, field", [
    ({"bodies": [1]}, "unrealisable.reason"),
    ({"bodies": [2], "reason": "x"}, "unrealisable.bodies"),
    ({"bodies": "1", "reason": "x"}, "unrealisable.bodies"),
    ({"bodies": [1], "reason": "x", "extra": 1}, None),
])
def test_bad_opt_in(opt, field):
    with pytest.raises(InputError) as info:
        model_from_dh(_table(unrealisable=opt), "<t>")
    if field:
        assert info.value.field == field


def test_opt_in_of_a_realisable_body_is_an_error():
    data = _table(unrealisable={"bodies": [1], "reason": "x"})
    data["dh"]["links"][0]["inertia"]["yy"] = 0.07
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError, match="listed under 'unrealisable'") as info:
            model_from_dh(data, "<t>")
    assert info.value.field == "unrealisable"


@pytest.mark.parametrize("motor, field", [
    ({"Jm": 1e-4}, "motor.G"),                     # G is required
    ({"G": 0}, "motor.G"),
    ({"G": 10, "Jm": -1e-4}, "motor.Jm"),
    ({"G": 10, "B": -1}, "motor.B"),
    ({"G": 10, "Tc": [0.1, 0.2]}, "motor.Tc[1]"),   # Tc- must be <= 0
    ({"G": 10, "Tc": [0.1, 0.2, 0.3]}, "motor.Tc"),
])
def test_bad_motor(motor, field):
    data = _table()
    data["dh"]["links"][0]["inertia"]["yy"] = 0.07
    data["dh"]["links"][0]["motor"] = motor
    with pytest.raises(InputError) as info:
        model_from_dh(data, "<t>")
    assert info.value.field == field


def test_formal_description_has_the_same_opt_in():
    from anadyn.model.io.description import model_from_dict

    body = {"joint": {"type": "revolute", "axis": "z"}, "mass": 1.0,
            "inertia": {"xx": 0.066, "yy": 0.086, "zz": 0.0125, "at": "com"}}
    with pytest.raises(InputError, match="no rigid body"):
        model_from_dict({"name": "t", "bodies": [body]}, "<t>")
    with pytest.warns(UnrealisableInertiaWarning, match="allowed by the file's 'unrealisable'"):
        m = model_from_dict({"name": "t", "bodies": [body],
                             "unrealisable": {"bodies": [1], "reason": "published"}}, "<t>")
    assert m.unrealisable == (1,)
