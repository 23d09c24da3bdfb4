"""Drives in the model: armature and friction, and a payload.

Independent computations compared: the reference Newton–Euler with the armature plus the closed
form of the friction (numpy, written in the test), Pinocchio with ``model.armature``, the energy
balance with the dissipated power, the compiled C and the NumPy backend; YAML and URDF round
trips; the payload against the last body edited by hand.
"""
import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest
import symengine as se

from anadyn.codegen import c_backend, latex_backend, numpy_backend, text
from anadyn.derivation import derive
from anadyn.errors import InputError
from anadyn.model.io.export import model_to_urdf, model_to_yaml
from anadyn.model.library import load_yaml
from anadyn.numeric import reference as ref
from anadyn.numeric.evaluate import Evaluator
from anadyn.verify.checks import numeric_checks, random_states, rel_error
from anadyn.verify.energy_checks import energy_balance, energy_flow_check, extra_checks
from anadyn.verify.proofs import Prover
from anadyn.verify.random_robots import random_model, with_random_drives
from tests.conftest import derived

ARM = """\
name: drv
gravity: {axis: -z, value: g}
defaults: {g: 9.81, m1: 2.0, Ia1: 0.1, Fc2: 0.4}
bodies:
  - joint: {type: revolute, axis: z, armature: Ia1,
            friction: {viscous: 0.3, coulomb: [0.2, 0.1]}}
    mass: m1
    com: [0.3, 0, 0]
    inertia: {xx: 0.1, yy: 0.1, zz: 0.1, at: com}
  - joint: {type: prismatic, axis: x, armature: 0.2, friction: {coulomb: Fc2}}
    offset: [0.5, 0, 0]
    mass: 1
    com: [0, 0.1, 0]
  - joint: {type: revolute, axis: y, friction: {viscous: 0.05}}
    offset: [0, 0.2, 0.1]
    mass: 0.7
    com: [0.1, 0, 0.05]
    inertia: {xx: 0.02, yy: 0.03, zz: 0.04, xy: 0.001, at: com}
"""


def friction_closed_form(nm, dq):
    """F_j = F_v q̇_j + F_c+ (q̇_j > 0), − F_c− (q̇_j < 0), 0 at rest — written out here."""
    dq = np.atleast_2d(dq)
    out = np.zeros_like(dq)
    for j in range(nm.N):
        fv, (cp, cn) = nm.viscous[j], nm.coulomb[j]
        out[:, j] = fv * dq[:, j] + np.select([dq[:, j] > 0, dq[:, j] < 0], [cp, -cn], 0.0)
    return out


@pytest.fixture(scope="module")
def arm():
    return derive(load_yaml(ARM))


@pytest.fixture(scope="module", params=[3, 4, 11])
def random_drives(request):
    rng = np.random.default_rng(request.param)
    return derive(with_random_drives(random_model(rng, 3), rng))


# ---------------------------------------------------------------------------------------------
# the model

def test_model_reads_the_drives():
    m = load_yaml(ARM)
    j1, j2, j3 = (b.joint for b in m.bodies)
    assert (j1.armature, j1.viscous, j1.coulomb) == (se.Symbol("Ia1"), se.Rational(3, 10),
                                                    (se.Rational(1, 5), se.Rational(1, 10)))
    assert j2.coulomb == (se.Symbol("Fc2"), se.Symbol("Fc2")) and j2.viscous == 0
    assert j3.armature == 0 and j3.coulomb == (0, 0) and j3.has_friction
    assert {"Ia1", "Fc2"} <= {str(s) for s in m.parameters}
    with pytest.raises(dataclasses.FrozenInstanceError):
        j1.armature = 1
    assert "drive of j1: armature Ia1, friction viscous 0.3, coulomb [0.2, 0.1]" in m.summary()
    assert "drive of j3: armature 0, friction viscous 0.05, coulomb 0" in m.summary()
    nm = m.numeric()
    assert np.allclose(nm.armature, [0.1, 0.2, 0.0]) and np.allclose(nm.coulomb[0], [0.2, 0.1])


def test_a_robot_without_drives_is_unchanged():
    """No program F, no friction lines, τ's doc as before (the golden files check the bytes)."""
    dyn = derived("telegin-fig1")
    assert not dyn.model.has_drives
    assert "F" not in [p.name for p in dyn.programs]
    assert "Ff" not in text.render(dyn) and all(f == 0 for f in dyn.F)
    assert dyn.form1.Q == dyn.form1.links


# ---------------------------------------------------------------------------------------------
# the equations against the references

def test_random_robots_with_drives_agree_with_reference_and_pinocchio(random_drives):
    dyn = random_drives
    assert dyn.model.has_drives
    checks = numeric_checks(dyn, n_states=40)
    bad = [(c.name, c.error) for c in checks if not c.ok]
    assert not bad
    names = {c.name for c in checks}
    assert "tau = Pinocchio rnea" in names
    # and directly: τ = RNEA(armature) + F closed form, H = reference (armature on the diagonal)
    ev, nm = Evaluator(dyn), dyn.model.numeric()
    q, dq, ddq = random_states(dyn.N, 20, seed=5)
    r = np.array([ref.rnea(nm, *s) for s in zip(q, dq, ddq)]) + friction_closed_form(nm, dq)
    assert rel_error(ev.tau(q, dq, ddq), r) < 1e-9
    assert rel_error(ev.F(dq), friction_closed_form(nm, dq)) < 1e-12
    links = dataclasses.replace(nm, armature=np.zeros(nm.N))
    H0 = np.array([ref.mass_matrix(links, x) for x in q])
    assert np.abs(ev.H(q) - H0 - np.diag(nm.armature)).max() < 1e-9 * np.abs(H0).max()


def test_forward_dynamics_inverts_tau_with_drives(random_drives):
    ev = Evaluator(random_drives)
    q, dq, ddq = random_states(random_drives.N, 20, seed=2)
    assert rel_error(ev.fd(q, dq, ev.tau(q, dq, ddq)), ddq) < 1e-9


def test_the_proofs_cope_with_drives(random_drives):
    proofs = Prover(random_drives).all()
    assert all(p.status == "proved" for p in proofs), [(p.name, p.status) for p in proofs]


def test_friction_is_zero_at_rest_and_each_branch(arm):
    ev = Evaluator(arm)
    F = ev.F(np.array([[0.0, 0.0, 0.0], [2.0, 1.0, 1.0], [-2.0, -1.0, -1.0]]))
    assert np.allclose(F[0], 0.0)
    assert np.allclose(F[1], [0.3 * 2 + 0.2, 0.4, 0.05])
    assert np.allclose(F[2], [-0.3 * 2 - 0.1, -0.4, -0.05])


# ---------------------------------------------------------------------------------------------
# energy

def test_energy_balance_with_friction(random_drives):
    dyn = random_drives
    checks = extra_checks(dyn, n_states=30)
    assert all(c.ok for c in checks), [(c.name, c.error) for c in checks if not c.ok]
    t, W, dE, Pf = energy_balance(dyn, n_samples=60)
    assert Pf.min() >= 0 and Pf.max() > 0
    assert rel_error(W, dE + Pf) < 1e-8
    # without the dissipated power the balance fails: the check can fail
    assert rel_error(W, dE) > 1e-4


def test_energy_flow_check_names_the_dissipation(arm):
    c = energy_flow_check(arm, n_samples=60)
    assert c.ok and "friction dissipates" in c.detail


# ---------------------------------------------------------------------------------------------
# backends

def test_c_and_numpy_backends_with_friction(arm, tmp_path):
    lib = c_backend.compile_shared(arm, tmp_path)
    vals = arm.model.parameter_values()
    p = np.array([vals[str(s)] for s in arm.params])
    mod = numpy_backend.load_module(numpy_backend.render(arm, title="t", p_default=p))
    nm = arm.model.numeric()
    q, dq, ddq = random_states(arm.N, 10, seed=7)
    dq[0] = 0.0                                        # sign(0) = 0 in every backend
    for x, v, a in zip(q, dq, ddq):
        r = ref.rnea(nm, x, v, a) + friction_closed_form(nm, v)[0]
        assert rel_error(lib("tau", x, v, a, p=p), r) < 1e-9
        assert rel_error(lib("F", v, p=p), friction_closed_form(nm, v)[0]) < 1e-12
        assert rel_error(mod.F(v, p), friction_closed_form(nm, v)[0]) < 1e-12
        assert rel_error(lib("fd", x, v, r, p=p), a) < 1e-9
    src = c_backend.render(arm)[2]
    assert "> 0.0) - (double)(" in src


def test_anadyn_compile_with_friction(arm, tmp_path):
    import anadyn

    fn = anadyn.compile(arm, cache=tmp_path)
    nm = arm.model.numeric()
    q, dq, ddq = random_states(arm.N, 8, seed=9)
    r = np.array([ref.rnea(nm, *s) for s in zip(q, dq, ddq)]) + friction_closed_form(nm, dq)
    assert rel_error(fn.tau(q, dq, ddq), r) < 1e-9
    assert rel_error(fn.F(dq), friction_closed_form(nm, dq)) < 1e-12
    assert np.all(anadyn.compile("telegin-fig1").F(np.ones((2, 6))) == 0)


def test_text_and_latex_state_the_friction(arm):
    out = text.render(arm)
    assert "  Ff1 = (3/10)*dq1 + (1/20)*sign(dq1)^2 + (3/20)*sign(dq1)\n" in out
    assert "  Ff2 = Fc2*sign(dq2)\n" in out and "  Ff3 = (1/20)*dq3\n" in out
    assert "  M3 = H1_3*ddq1 + H2_3*ddq2 + H3_3*ddq3 + h3 + G3 + Ff3 " in out
    tex = latex_backend.render(arm)
    assert "F^{\\mathrm{f}}_{1} &=" in tex


# ---------------------------------------------------------------------------------------------
# input and output

def test_yaml_round_trip_keeps_the_drives():
    m = load_yaml(ARM)
    back = load_yaml(model_to_yaml(m))
    assert [b.joint for b in back.bodies] == [b.joint for b in m.bodies]


def test_urdf_round_trip_keeps_the_drives():
    from anadyn.model.io.urdf import load_urdf

    m = load_yaml(ARM.replace("coulomb: [0.2, 0.1]", "coulomb: 0.2"))
    u = model_to_urdf(m)
    assert '<dynamics damping="0.3" friction="0.2" armature="0.1"/>' in u
    back = load_urdf(u, gravity=[0, 0, -9.81])
    nm, nb = m.numeric(), back.numeric()
    for f in ("armature", "viscous", "coulomb"):
        assert np.allclose(getattr(nm, f), getattr(nb, f))
    with pytest.raises(InputError, match="symmetric Coulomb"):
        model_to_urdf(load_yaml(ARM))


def test_urdf_dynamics_is_read_as_friction():
    from anadyn.model.io.urdf import load_urdf

    u = """<robot name="r"><link name="base"/>
      <joint name="j1" type="continuous"><parent link="base"/><child link="l1"/>
        <axis xyz="0 0 1"/><dynamics damping="0.7" friction="0.25"/></joint>
      <link name="l1"><inertial><mass value="1"/><origin xyz="0.1 0 0"/>
        <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
    </robot>"""
    j = load_urdf(u).bodies[0].joint
    assert float(j.viscous) == 0.7 and tuple(map(float, j.coulomb)) == (0.25, 0.25)
    with pytest.raises(InputError, match=r"joint 'j1'.*dynamics\.damping.*zero or positive"):
        load_urdf(u.replace('damping="0.7"', 'damping="-1"'))


@pytest.mark.parametrize("edit, field, message", [
    ("armature: Ia1", "joint.armature", "zero or positive"),
    ("viscous: 0.3", "joint.friction.viscous", "zero or positive"),
    ("coulomb: [0.2, 0.1]", "joint.friction.coulomb", "one value F_c or two"),
    ("coulomb: [0.2, 0.1]", "joint.friction.coulomb[1]", "zero or positive"),
    ("viscous: 0.3", "joint.friction.visc", "unknown field 'visc'"),
])
def test_bad_drives_are_one_line_errors(edit, field, message):
    bad = {"armature: Ia1": "armature: -0.1",
           "viscous: 0.3": "viscous: -0.3" if field.endswith("viscous") else "visc: 0.3",
           "coulomb: [0.2, 0.1]": "coulomb: [0.2, 0.1, 3]" if "two" in message
           else "coulomb: [0.2, -0.1]"}[edit]
    with pytest.raises(InputError) as e:
        load_yaml(ARM.replace(edit, bad), source="arm.yaml")
    msg = str(e.value)
    assert "\n" not in msg and "arm.yaml" in msg and "body 1" in msg
    assert f"'{field}'" in msg
    assert message in msg


def test_negative_drive_through_defaults_is_an_error():
    with pytest.raises(InputError, match=r"body 2.*joint\.friction\.coulomb.*Fc2 = -1"):
        load_yaml(ARM.replace("Fc2: 0.4", "Fc2: -1"), source="arm.yaml")


def test_eval_json_adds_F_only_with_friction(tmp_path):
    path = tmp_path / "arm.yaml"
    path.write_text(ARM)
    run = [sys.executable, "-m", "anadyn.cli", "eval"]
    state = ["--q", "0.1,0.2,0.3", "--dq", "0.5,-0.3,0", "--ddq", "1,2,3", "--json",
             "--energy", "--no-cache"]
    out = json.loads(subprocess.run(run + [str(path)] + state, capture_output=True, text=True,
                                    check=True).stdout)
    nm = load_yaml(ARM).numeric()
    F = friction_closed_form(nm, [0.5, -0.3, 0])[0]
    assert np.allclose(out["F"], F)
    assert np.allclose(out["tau"], ref.rnea(nm, [0.1, 0.2, 0.3], [0.5, -0.3, 0], [1, 2, 3]) + F)
    assert np.isclose(out["dissipated"], F @ [0.5, -0.3, 0])
    plain = json.loads(subprocess.run(run + ["telegin-fig1", "--q", "0,0,0,0,0,0", "--json",
                                             "--no-cache"], capture_output=True, text=True,
                                      check=True).stdout)
    assert "F" not in plain and "dissipated" not in plain


# ---------------------------------------------------------------------------------------------
# simulation

def test_simulation_with_friction():
    from anadyn.numeric.simulate import simulate

    m = load_yaml(ARM)
    sim = simulate(m, 1.0, "dop853", dq0=[1.0, 0.5, -0.5], samples=2001)
    assert sim.dissipated[-1] > 0.01
    assert sim.energy_drift() < 1e-5           # E + ∫ P_f dt, the integral by the trapezoid rule
    assert np.abs(sim.E - sim.E[0]).max() > 100 * np.abs(sim.E + sim.dissipated
                                                         - sim.E[0]).max()
    with pytest.raises(InputError, match="Coulomb friction"):
        simulate(m, 1.0, "taylor")
    viscous = load_yaml(ARM.replace("coulomb: [0.2, 0.1]", "coulomb: 0")
                        .replace("coulomb: Fc2", "coulomb: 0"))
    a = simulate(viscous, 1.0, "taylor", dq0=[1.0, 0.5, -0.5])
    b = simulate(viscous, 1.0, "dop853", dq0=[1.0, 0.5, -0.5])
    assert np.abs(a.q - b.q).max() < 1e-7


def test_timofeev_law_cancels_the_friction():
    """The law adds F(q̇): the closed loop is ẍ + A ẋ + B x = 0 exactly, Coulomb friction too."""
    from anadyn.numeric.control import Sinusoid, Timofeev, closed_loop_error
    from anadyn.numeric.simulate import simulate

    dyn = derive(load_yaml(ARM))
    traj = Sinusoid([0.1, 0.05, -0.2], [0.5, 0.1, 0.4], [2.0, 3.0, 2.5])
    x0, dx0 = np.array([0.03, -0.02, 0.04]), np.array([0.1, 0.0, -0.1])
    res = simulate(dyn, duration=1.0, integrator="dop853", control=Timofeev(traj, omega=6.0),
                   x0=x0, dx0=dx0, rtol=1e-12, atol=1e-12, samples=41)
    A, B = 12.0 * np.eye(3), 36.0 * np.eye(3)
    x_exact, _ = closed_loop_error(A, B, x0, dx0, res.t)
    assert np.abs(res.x - x_exact).max() < 1e-8


# ---------------------------------------------------------------------------------------------
# payload

PAYLOAD = "payload: {mass: 0.8, com: [0.05, -0.02, 0.12], inertia: {xx: 0.004, yy: 0.005, " \
          "zz: 0.003, xy: 0.0005, at: com}}\n"


def test_payload_equals_editing_the_last_body():
    with_payload = load_yaml(PAYLOAD + ARM)
    # the last body edited by hand: masses add, the mass centre is the weighted mean and the
    # tensors about it add after moving each from its own mass centre (Steiner, numpy)
    m1, c1 = 0.7, np.array([0.1, 0, 0.05])
    I1 = np.array([[0.02, -0.001, 0], [-0.001, 0.03, 0], [0, 0, 0.04]])
    m2, c2 = 0.8, np.array([0.05, -0.02, 0.12])
    I2 = np.array([[0.004, -0.0005, 0], [-0.0005, 0.005, 0], [0, 0, 0.003]])
    m = m1 + m2
    c = (m1 * c1 + m2 * c2) / m

    def steiner(mass, d):
        return mass * (d @ d * np.eye(3) - np.outer(d, d))

    Ic = I1 + steiner(m1, c1 - c) + I2 + steiner(m2, c2 - c)
    edited = ARM.replace(
        "    mass: 0.7\n    com: [0.1, 0, 0.05]\n"
        "    inertia: {xx: 0.02, yy: 0.03, zz: 0.04, xy: 0.001, at: com}\n",
        f"    mass: {m!r}\n    com: [{', '.join(repr(float(x)) for x in c)}]\n"
        f"    inertia: {{xx: {float(Ic[0, 0])!r}, yy: {float(Ic[1, 1])!r}, "
        f"zz: {float(Ic[2, 2])!r}, xy: {float(-Ic[0, 1])!r}, xz: {float(-Ic[0, 2])!r}, "
        f"yz: {float(-Ic[1, 2])!r}, at: com}}\n")
    assert edited != ARM
    a, b = Evaluator(derive(with_payload)), Evaluator(derive(load_yaml(edited)))
    q, dq, ddq = random_states(3, 30, seed=1)
    assert rel_error(a.tau(q, dq, ddq), b.tau(q, dq, ddq)) < 1e-9
    assert rel_error(a.tau(q, dq, ddq), Evaluator(derive(load_yaml(ARM))).tau(q, dq, ddq)) > 1e-3


def test_bad_payload_names_its_field():
    with pytest.raises(InputError, match=r"body 3.*'payload\.mass'.*positive"):
        load_yaml("payload: {mass: -1}\n" + ARM, source="arm.yaml")
    with pytest.raises(InputError, match=r"'payload\.inertial'.*unknown field 'inertial'"):
        load_yaml("payload: {mass: 1, inertial: 2}\n" + ARM, source="arm.yaml")
