"""The energy balance of every part of the mechanism (bodies j..N): the power of the wrench body
j−1 exerts on body j plus the drive powers of the joints inside equals the rate of the part's
energy plus the friction dissipated inside it — on the paper's robots, the PUMA with its drives
and random robots with drives of every joint type; and it catches injected errors."""
from __future__ import annotations

import numpy as np
import pytest

from anadyn import derive
from anadyn.numeric.extras import ExtraEvaluator
from anadyn.verify.energy_checks import (ENERGY_FLOW_TOL, subsystem_energy_balance,
                                         subsystem_energy_checks)
from anadyn.verify.random_robots import random_model, with_random_drives
from tests.conftest import derived


@pytest.mark.parametrize("name", ["telegin-fig1", "telegin-fig2", "telegin-fig3",
                                  "alyushin-rrh", "puma560"])
def test_every_part_balances(name):
    dyn = derived(name)
    checks = subsystem_energy_checks(dyn, n_samples=60)
    assert len(checks) == dyn.N and all(c.ok for c in checks), [c.error for c in checks]


@pytest.mark.parametrize("seed", [0, 1])
def test_random_robot_with_drives(seed):
    rng = np.random.default_rng(900 + seed)
    model = with_random_drives(random_model(rng, 4, exact=False, name=f"r{seed}"), rng,
                               exact=False)
    assert model.has_friction
    checks = subsystem_energy_checks(derive(model), n_samples=60)
    assert all(c.ok for c in checks), [c.error for c in checks]


def test_j1_is_the_whole_balance_less_joint_1s_drive():
    """With body 0 fixed, F_1·v_O1 + M_1·ω_1 is the links' part of Q_1 q̇_1: column 1 of the
    balance is the whole-robot balance with joint 1's rotor and friction taken out."""
    dyn = derived("puma560")
    ex = ExtraEvaluator(dyn)
    t, P, R = subsystem_energy_balance(dyn, n_samples=40, ev=ex)
    assert np.abs(P - R).max() <= ENERGY_FLOW_TOL * np.abs(P).max()
    assert np.abs(P[:, 0]).max() > 1.0                     # not a balance of zeros


class _Wrong(ExtraEvaluator):
    """Reactions with an injected error: the moment M_j of one joint 0.01 % too large."""

    def __init__(self, dyn, *, body):
        super().__init__(dyn)
        self.body = body

    def reactions(self, q, dq, ddq):
        F, M = super().reactions(q, dq, ddq)
        M = M.copy()
        M[..., self.body, :] *= 1 + 1e-4
        return F, M


def test_catches_a_wrong_moment_in_one_joint():
    dyn = derived("telegin-fig2")
    checks = subsystem_energy_checks(dyn, n_samples=60, ev=_Wrong(dyn, body=2))
    assert [c.ok for c in checks] == [j != 2 for j in range(dyn.N)]
    assert checks[2].error > 10 * ENERGY_FLOW_TOL


def test_catches_a_rotor_counted_in_the_wrong_part():
    """The rotor of joint j belongs to the part of joint j−1, not to bodies j..N: putting its
    power I_a,j q̈_j q̇_j into part j as well breaks every part's balance."""
    dyn = derived("puma560")
    ex = ExtraEvaluator(dyn)
    t, P, R = subsystem_energy_balance(dyn, n_samples=60, ev=ex)
    nm = dyn.model.numeric(ex.values)
    from anadyn.verify.energy_checks import prescribed_motion

    q, dq, ddq = prescribed_motion(dyn.N, 0)(t)
    P_wrong = P + nm.Ia * ddq * dq          # joint j's rotor power put into part j as well
    err = np.abs(P_wrong - R).max(0) / np.abs(R).max(0)
    assert (err > 1e3 * ENERGY_FLOW_TOL).all()
