"""The joint types: the drive projection Q = [rotates] a·M + ρ a·F, one method for all."""
from __future__ import annotations

import numpy as np
import pytest
import symengine as se

from anadyn.model.joints import JOINT_TYPES


@pytest.mark.parametrize("seed", range(3))
def test_drive_is_the_power_conjugate_projection(seed):
    """Q δq is the virtual work of (F, M) on the joint's twist (ρ a δq, rotates·a δq)."""
    rng = np.random.default_rng(seed)
    a = rng.normal(size=3)
    a /= np.linalg.norm(a)
    F, M = rng.normal(size=3), rng.normal(size=3)
    h = rng.uniform(0.01, 0.2)
    for name, rho in (("revolute", 0.0), ("prismatic", 1.0), ("helical", h / (2 * np.pi))):
        jt = JOINT_TYPES[name]
        q = float(jt.drive(tuple(se.Float(x) for x in a), tuple(se.Float(x) for x in F),
                           tuple(se.Float(x) for x in M), se.Float(rho)))
        work = rho * (a @ F) + (a @ M if jt.rotates else 0.0)
        assert q == pytest.approx(work, rel=1e-12, abs=1e-14)


def test_drive_symbolic():
    a = (se.Integer(0), se.Integer(0), se.Integer(1))
    F = se.symbols("Fx Fy Fz")
    M = se.symbols("Mx My Mz")
    rho = se.Symbol("rho")
    assert JOINT_TYPES["revolute"].drive(a, F, M, 0) == M[2]
    assert JOINT_TYPES["prismatic"].drive(a, F, M, 1) == F[2]
    assert se.expand(JOINT_TYPES["helical"].drive(a, F, M, rho) - (M[2] + rho * F[2])) == 0
    assert JOINT_TYPES["helical"].drive(a, F, M, 0) == M[2]     # a screw of pitch 0
