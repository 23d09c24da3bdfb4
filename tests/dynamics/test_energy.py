"""Kinetic and potential energy, drive power and the energy balance.

Expected values come from independent computations: ½ q̇ᵀ H q̇ (H from the force recursion), the
reference Newton–Euler's kinetic_energy / potential_energy, Pinocchio, and the time derivative of
the energies along a prescribed motion; never from the energy definitions themselves.
"""
import numpy as np
import pytest
import symengine as se

from anadyn import derive, load
from anadyn.dynamics.energy import closure_ops, drive_power, energy
from anadyn.numeric import reference as ref
from anadyn.numeric.evaluate import Evaluator
from anadyn.numeric.extras import ExtraEvaluator
from anadyn.verify.checks import random_states, rel_error
from anadyn.verify.energy_checks import (energy_flow, energy_flow_check, energy_proofs,
                                         extra_checks)
from anadyn.verify.proofs import Prover
from anadyn.verify.random_robots import random_model
from tests.conftest import derived

ROBOTS = ["telegin-fig1", "telegin-fig2", "telegin-fig3", "alyushin-rrh"]
TOL = 1e-9


@pytest.fixture(scope="module", params=ROBOTS)
def robot(request):
    return derive(load(request.param))


def test_robots_pass_every_energy_and_reaction_check(robot):
    checks = extra_checks(robot, n_states=40, seed=3)
    bad = [(c.name, c.error) for c in checks if not c.ok]
    assert not bad, bad
    assert any("Pinocchio" in c.name for c in checks)


def test_robots_energy_identities_are_proved(robot):
    proofs = energy_proofs(robot)
    assert [p.status for p in proofs] == ["proved"] * 4, [(p.name, p.status) for p in proofs]


# exact random chains (rational numbers, so that the symbolic proofs are exact)
CASES = [(seed, 1 + seed % 4) for seed in range(8)]


@pytest.mark.parametrize("seed,n", CASES)
def test_random_robots(seed, n):
    rng = np.random.default_rng(2000 + seed)
    model = random_model(rng, n, aligned_axes_prob=0.5 if seed % 3 else 0.0)
    dyn = derive(model)
    ev, ex = Evaluator(dyn), ExtraEvaluator(dyn)
    nm = model.numeric()
    q, dq, ddq = random_states(n, 25, seed)
    Ek = ex.Ek(q, dq)
    assert rel_error(Ek, 0.5 * np.einsum("bj,bjk,bk->b", dq, ev.H(q), dq)) < TOL
    assert rel_error(Ek, [ref.kinetic_energy(nm, *s) for s in zip(q, dq)]) < TOL
    assert rel_error(ex.Ek_bodies(q, dq).sum(-1), Ek) < TOL
    Ep = ex.Ep(q)
    r_Ep = np.array([ref.potential_energy(nm, x) for x in q])
    assert np.abs(Ep - r_Ep).max() < TOL * (1 + np.abs(r_Ep).max())
    assert np.abs(ex.Ep_bodies(q).sum(-1) - Ep).max() < TOL * (1 + np.abs(r_Ep).max())
    W = ex.power(q, dq, ddq)
    assert rel_error(W, np.einsum("bj,bj->b", ref_tau(nm, q, dq, ddq), dq)) < TOL
    assert rel_error(ex.power_nogyro(q, dq, ddq), W) < TOL
    c = energy_flow_check(dyn, n_samples=60, seed=seed)
    assert c.ok, c.error
    if n <= 3:
        proofs = energy_proofs(dyn)
        assert all(p.status == "proved" for p in proofs), [(p.name, p.status) for p in proofs]


def ref_tau(nm, q, dq, ddq):
    return np.array([ref.rnea(nm, *s) for s in zip(q, dq, ddq)])


def test_observer_frame_form_equals_body_frame_form_symbolically():
    """The paper-2 form (observer axes, current products of inertia) ≡ the body-frame form."""
    for name in ("telegin-fig3", "alyushin-rrh"):
        dyn = derive(load(name))
        layer = dyn.defs.child()            # both energies in one layer of the sealed derivation
        base, body = energy(dyn, "base", layer), energy(dyn, "body", layer)
        pr = Prover(dyn, defs=layer)
        for b0, b1 in zip(base.bodies, body.bodies):
            assert pr.zero(b0.T - b1.T), (name, b0.j)


def test_dropping_the_cross_term_is_caught():
    """The paper's eq. (39) without m v_P·(ω × PC) is wrong for a moving pole off the mass
    centre: the proof E_k ≡ ½ q̇ᵀ H q̇ fails, and the balance numbers differ."""
    dyn = derived("alyushin-rrh")
    en = energy(dyn, "base")
    N, dq = dyn.N, dyn.dq
    quad = se.Add(*[dyn.H[j][k] * dq[j] * dq[k] for j in range(N) for k in range(N)]) / 2
    pr = Prover(dyn, defs=en.defs)
    assert pr.zero(en.Ek - quad)
    no_cross = se.Add(*[b.translational + b.rotational for b in en.bodies])
    assert not pr.zero(no_cross - quad)
    assert en.bodies[2].cross != 0 and en.bodies[0].cross == 0


def test_energy_flow_catches_a_wrong_energy():
    dyn = derived("telegin-fig3")
    ex = ExtraEvaluator(dyn)
    t, W, dE = energy_flow(dyn, n_samples=50, ev=ex)
    assert rel_error(W, dE) < 1e-9

    class Wrong:
        def __init__(self, ev):
            self.ev = ev

        def power(self, *a):
            return self.ev.power(*a)

        def Ek(self, q, dq):
            return 1.001 * self.ev.Ek(q, dq)

        def Ep(self, q):
            return self.ev.Ep(q)

    t, W, dE = energy_flow(dyn, n_samples=50, ev=Wrong(ex))
    assert rel_error(W, dE) > 1e-4


def test_pendulum_by_hand():
    """A pendulum about z, mass centre at distance l along −y, gravity −g y:
    E_k = ½ (I_C + m l²) q̇², E_p = −m g l cos q (zero at the pivot), W = τ q̇."""
    from anadyn.model.library import load_yaml

    dyn = derive(load_yaml("""
name: pendulum
gravity: {axis: -y, value: 9.81}
bodies:
  - joint: {type: revolute, axis: z}
    offset: [0.2, 0.1, 0]
    mass: 2
    com: {direction: -y, distance: 0.5}
    inertia: {xx: 0.1, yy: 0.1, zz: 0.1, at: com}
"""))
    ex = ExtraEvaluator(dyn)
    q, v, a = 0.3, 0.4, 1.7
    assert ex.Ek([q], [v]) == pytest.approx(0.5 * (0.1 + 2 * 0.25) * v * v, rel=1e-12)
    # the pivot is 0.1 m above the base origin
    assert ex.Ep([q]) == pytest.approx(2 * 9.81 * (0.1 - 0.5 * np.cos(q)), rel=1e-12)
    tau = (0.1 + 2 * 0.25) * a + 2 * 9.81 * 0.5 * np.sin(q)
    assert ex.power([q], [v], [a]) == pytest.approx(tau * v, rel=1e-12)
    assert ex.power_nogyro([q], [v], [a]) == pytest.approx(tau * v, rel=1e-12)


def test_potential_energy_closed_form_is_two_products():
    """E_p = −m_1 g·R_1 − g_1·**m**_1: for Fig. 3 (R_1 = 0) one product of g with a bold moment."""
    dyn = derived("telegin-fig3")
    en = energy(dyn)
    assert closure_ops(en.defs, [en.Ep]).mul <= 2 + closure_ops(dyn.defs, dyn.moments.mb[1]).mul


def test_power_without_gyroscopic_forces_is_cheaper_than_form3_with_them():
    """The paper's remark (§5): dropping the gyroscopic forces shortens the power formula."""
    from anadyn.symbolic.polynomial import quadratic_rows

    for name in ("telegin-fig1", "telegin-fig3", "alyushin-rrh"):
        dyn = derive(load(name))
        N, dq, ddq = dyn.N, dyn.dq, dyn.ddq
        h3 = quadratic_rows(dyn.form3.c, dq)
        with_gyro = se.Add(*[(se.Add(*[dyn.H[j][k] * ddq[k] for k in range(N)]) + h3[j]
                              + dyn.G[j]) * dq[j] for j in range(N)])
        pw = drive_power(dyn)
        assert closure_ops(pw.defs, [pw.nogyro]).arith < closure_ops(pw.defs, [with_gyro]).arith
        assert Prover(dyn, defs=pw.defs).zero(with_gyro - pw.nogyro)


def test_generated_module_is_standalone_and_batched():
    from anadyn.codegen.numpy_backend import load_module, render
    from anadyn.dynamics.functions import extra_functions

    dyn = derived("telegin-fig2")
    ex = ExtraEvaluator(dyn)
    src = render(dyn, extra_functions(ex.extras), title="extras", p_default=ex.p)
    assert "import anadyn" not in src
    mod = load_module(src, "extras_test")
    q, dq, ddq = random_states(dyn.N, 7, 1)
    assert mod.Ek(q, dq).shape == (7, 1)
    assert mod.joint_F(q, dq, ddq).shape == (7, dyn.N, 3)
    assert np.allclose(mod.Ek(q, dq)[:, 0], ex.Ek(q, dq), rtol=1e-13, atol=0)
    assert isinstance(ex.Ek(q[0], dq[0]), float)
