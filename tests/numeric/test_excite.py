"""Excitation trajectories: the Fourier series against finite differences, rest at t = 0, the
limits (given and default), and the optimiser lowering cond(Y_base) below its start's."""
import numpy as np
import pytest

from anadyn import load
from anadyn.dynamics.regressor import regressor
from anadyn.model.io.description import model_from_dict
from anadyn.numeric.excite import (DEFAULT_DQ, condition, excite, fourier, joint_limits,
                                   within)
from anadyn.numeric.regressor import base_parameters, evaluate_columns

TWO_LINK = {"name": "two", "gravity": {"axis": "-y", "value": 9.81}, "bodies": [
    {"joint": {"type": "revolute", "axis": "z", "limits": {"q": [-1.0, 2.0], "dq": 1.5}},
     "mass": 2.0, "com": [0.2, 0, 0], "inertia": {"zz": 0.05, "xx": 0.03, "yy": 0.04, "at": "com"}},
    {"joint": {"type": "prismatic", "axis": "x", "limits": {"dq": 0.5},
               "friction": {"viscous": 0.3, "coulomb": 0.2}},
     "offset": [0.4, 0, 0], "mass": 1.0, "com": [0.1, 0.02, 0]}]}


@pytest.fixture(scope="module")
def two():
    m = model_from_dict(TWO_LINK, "<two>")
    return m, base_parameters(regressor(m))


def test_series_derivatives_are_finite_differences_and_start_at_rest():
    rng = np.random.default_rng(1)
    N, K, T = 3, 4, 2.5
    s = fourier(rng.normal(size=2 * N * (K - 1)), N, K, rng.normal(size=N), T)
    q, dq, ddq = s(np.array([0.0]))
    assert np.abs(dq).max() < 1e-13 and np.abs(ddq).max() < 1e-12
    assert np.abs(q[0] - s.q0).max() < 1e-13
    t = rng.uniform(0, T, 5)
    h = 1e-5
    qp, dqp, _ = s(t + h)
    qm, dqm, _ = s(t - h)
    _, dq, ddq = s(t)
    assert np.abs((qp - qm) / (2 * h) - dq).max() < 1e-7 * max(1, np.abs(dq).max())
    assert np.abs((dqp - dqm) / (2 * h) - ddq).max() < 1e-7 * max(1, np.abs(ddq).max())
    q1, dq1, ddq1 = s(t + T)                                       # periodic
    assert np.abs(q1 - s(t)[0]).max() < 1e-10 and np.abs(ddq1 - ddq).max() < 1e-9


def test_limits_from_the_yaml_and_the_defaults(two):
    m, _ = two
    lo, hi, vmax = joint_limits(m)
    assert lo.tolist() == [-1.0, -1.0] and hi.tolist() == [2.0, 1.0]
    assert vmax.tolist() == [1.5, 0.5]
    lo, hi, vmax = joint_limits(load("puma560"))
    assert np.allclose(lo, -np.pi) and np.allclose(hi, np.pi)
    assert vmax.tolist() == [DEFAULT_DQ["revolute"]] * 6


def test_optimised_trajectory_meets_the_limits_and_lowers_the_condition(two):
    m, bp = two
    ex = excite(bp, 3, 4.0, 40, seed=2, restarts=1, maxiter=30)
    assert ex.limits_ok and within(ex.limits, ex.q, ex.dq)
    assert ex.condition < ex.initial
    # the limits hold between the samples too (a dense grid)
    q, dq, _ = ex.series(np.linspace(0, 4.0, 2001))
    lo, hi, vmax = joint_limits(m)
    assert np.all(q >= lo - 1e-12) and np.all(q <= hi + 1e-12)
    assert np.all(np.abs(dq) <= vmax + 1e-12)
    assert np.abs(ex.dq[0]).max() < 1e-12 and np.abs(ex.ddq[0]).max() < 1e-12
    # the reported figure is cond of the base regressor stacked at the samples, recomputed
    W = evaluate_columns(bp.regressor, bp.columns, (ex.q, ex.dq, ex.ddq)).reshape(40 * 2, -1)
    assert abs(condition(W) - ex.condition) <= 1e-8 * ex.condition


def test_limits_are_validated():
    from anadyn.errors import InputError

    for lim, field in (({"q": [1.0, 0.5]}, "joint.limits.q"), ({"dq": -1}, "joint.limits.dq"),
                       ({"q": [0, "a"]}, "joint.limits.q[1]"), ({"v": 1}, "joint.limits.v")):
        data = {**TWO_LINK, "bodies": [{**TWO_LINK["bodies"][0],
                                        "joint": {"type": "revolute", "axis": "z",
                                                  "limits": lim}}]}
        with pytest.raises(InputError, match=field.replace("[", r"\[").replace("]", r"\]")):
            model_from_dict(data, "<two>")


def test_urdf_limits_are_read(tmp_path):
    from anadyn.model.io.urdf import load_urdf

    m = load_urdf(str(_data("chain_fixed_rpy.urdf")))
    lims = [b.joint.limits for b in m.bodies]
    assert (-3.0, 3.0, 1.0) in lims


def _data(name):
    from pathlib import Path

    return Path(__file__).resolve().parents[1] / "model" / "data" / name
