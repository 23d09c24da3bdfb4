"""The CasADi Newton–Euler of the derivative benchmark (body frames, about the poles) against the
reference RNEA (base frame, about the mass centres), and its AD Jacobians against central
differences of the reference."""
import numpy as np
import pytest

from anadyn.numeric import reference
from anadyn.verify.random_robots import random_model, random_state, with_random_drives

ca = pytest.importorskip("casadi")
from anadyn.verify import casadi_reference as cr  # noqa: E402


def _ids(x):
    return str(x) if isinstance(x, int) else ""


def _robots():
    for seed in range(4):
        rng = np.random.default_rng(100 + seed)
        m = random_model(rng, 2 + seed, aligned_axes_prob=0.3 * seed)
        if seed % 2:
            m = with_random_drives(m, rng)
        yield seed, m.numeric({})


@pytest.mark.parametrize("seed,nm", list(_robots()), ids=_ids)
def test_tau_equals_reference(seed, nm):
    f = cr.tau_function(nm)
    rng = np.random.default_rng(seed)
    for _ in range(3):
        q, dq, ddq = random_state(rng, nm.N)
        want = reference.rnea(nm, q, dq, ddq)
        got = np.array(f(q, dq, ddq), dtype=float).ravel()
        assert np.max(np.abs(got - want) / (1 + np.abs(want))) < 1e-9


def test_helical_and_prismatic_covered():
    types = {t for _, nm in _robots() for t in nm.types}
    assert types == {"revolute", "prismatic", "helical"}


@pytest.mark.parametrize("seed,nm", list(_robots())[1::2], ids=_ids)
def test_dtau_equals_central_differences(seed, nm):
    f = cr.dtau_function(nm)
    rng = np.random.default_rng(seed)
    q, dq, ddq = random_state(rng, nm.N)
    Jq, Jv = (np.array(x, dtype=float) for x in f(q, dq, ddq))
    h = 1e-5
    E = np.eye(nm.N)
    Fq = np.column_stack([(reference.rnea(nm, q + h * E[k], dq, ddq)
                           - reference.rnea(nm, q - h * E[k], dq, ddq)) / (2 * h)
                          for k in range(nm.N)])
    Fv = np.column_stack([(reference.rnea(nm, q, dq + h * E[k], ddq)
                           - reference.rnea(nm, q, dq - h * E[k], ddq)) / (2 * h)
                          for k in range(nm.N)])
    assert np.max(np.abs(Jq - Fq)) < 1e-6 * (1 + np.max(np.abs(Fq)))
    assert np.max(np.abs(Jv - Fv)) < 1e-6 * (1 + np.max(np.abs(Fv)))
    assert np.max(np.abs(Jv)) > 0 and np.max(np.abs(Jq)) > 0


def test_count_ops():
    nm = next(_robots())[1]
    ops = cr.count_ops(cr.tau_function(nm))
    assert ops["mul"] > 0 and ops["add"] > 0 and ops["trig"] == 2 * sum(nm.rotates)
