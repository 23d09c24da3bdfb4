"""The joint-torque regressor and the base parameters, against independent computations: the
reference Newton–Euler (τ = Y θ, τ = Y_base θ_base), the numeric rank of Y (the number of base
parameters) and Pinocchio's computeJointTorqueRegressor (the same columns)."""
import dataclasses

import numpy as np
import pytest
import symengine as se

from anadyn import load
from anadyn.dynamics.regressor import COMPONENTS, regressor, standard_names, standard_values
from anadyn.numeric.regressor import base_parameters, evaluate_columns
from anadyn.numeric.reference import rnea
from anadyn.verify.random_robots import random_model

ROBOTS = ("telegin-fig1", "telegin-fig2", "telegin-fig3", "alyushin-rrh", "puma560", "rx90",
          "stanford", "ur5", "panda", "iiwa14")
TOL = 1e-9


def _random_models():
    out = []
    for seed in range(8):
        rng = np.random.default_rng(100 + seed)
        out.append(random_model(rng, 2 + seed % 5, aligned_axes_prob=(0.0, 0.5, 0.9)[seed % 3],
                                name=f"random{seed}"))
    out.append(random_model(np.random.default_rng(7), 4, joint_types=("helical",),
                            aligned_axes_prob=0.5, name="helical4"))
    out.append(random_model(np.random.default_rng(8), 5, joint_types=("prismatic", "revolute"),
                            aligned_axes_prob=1.0, name="aligned5"))
    return out


RANDOM = _random_models()
MODELS = [load(n).without_drives() for n in ROBOTS] + RANDOM   # Y: no drive columns yet
IDS = [m.name for m in MODELS]


def _states(seed, N, S):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-np.pi, np.pi, (S, N)), rng.normal(size=(S, N)), rng.normal(size=(S, N)))


def _theta(nm):
    """θ of a NumericModel, in the order of standard_names."""
    I = nm.inertia
    return np.concatenate([[nm.mass[j], *nm.first_moment[j], I[j][0, 0], I[j][0, 1], I[j][0, 2],
                            I[j][1, 1], I[j][1, 2], I[j][2, 2]] for j in range(nm.N)])


def _with_theta(nm, th):
    N = nm.N
    t = th.reshape(N, 10)
    I = np.zeros((N, 3, 3))
    for j in range(N):
        xx, xy, xz, yy, yz, zz = t[j, 4:]
        I[j] = [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]
    return dataclasses.replace(nm, mass=t[:, 0].copy(), first_moment=t[:, 1:4].copy(), inertia=I)


def _close(a, b):
    scale = max(1.0, float(np.abs(b).max()))
    assert np.abs(np.asarray(a) - np.asarray(b)).max() <= TOL * scale


def _numeric_rank(W):
    """The rank of W by the SVD, columns that are round-off only (below 1e-10 of the largest)
    dropped, the others scaled to unit norm."""
    n = np.linalg.norm(W, axis=0)
    W = W[:, n > 1e-10 * n.max()]
    sv = np.linalg.svd(W / np.linalg.norm(W, axis=0), compute_uv=False)
    return int((sv > 1e-8 * sv[0]).sum())


@pytest.fixture(scope="module")
def regs():
    return {m.name: regressor(m) for m in MODELS}


@pytest.fixture(scope="module")
def bases(regs):
    return {k: base_parameters(r) for k, r in regs.items()}


def test_standard_parameters_are_the_models_own():
    m = load("telegin-fig3")
    names = standard_names(m.N)
    assert names[:10] == tuple(f"{c}1" for c in COMPONENTS)
    th = standard_values(m)
    b = m.bodies[1]
    assert th[10] == b.mass and th[11:14] == tuple(se.sympify(x) for x in b.first_moment)
    assert th[15] == b.inertia[0][1] and th[18] == b.inertia[1][2]


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_regressor_times_theta_is_the_reference_torque(model, regs):
    """Y(q, q̇, q̈) θ = τ of the reference Newton–Euler, for the model's own θ and for random
    θ (τ is linear in θ: any numbers)."""
    reg = regs[model.name]
    N = model.N
    states = _states(1, N, 5)
    Y = evaluate_columns(reg, None, states)
    assert Y.shape == (5, N, 10 * N)
    nm = model.numeric()
    rng = np.random.default_rng(2)
    for th in (_theta(nm), rng.normal(size=10 * N)):
        other = _with_theta(nm, th)
        for s in range(5):
            q, dq, ddq = (x[s] for x in states)
            _close(Y[s] @ th, rnea(other, q, dq, ddq))


def test_regressor_keeps_the_geometry_symbols(regs):
    """Telegin Fig. 1 keeps l_i, g symbolic: Y at other values of them is Y of that robot."""
    m = load("telegin-fig1")
    reg = regs[m.name]
    vals = {k: v * 1.37 for k, v in m.parameter_values().items()}
    states = _states(3, m.N, 4)
    Y = evaluate_columns(reg, None, states, vals)
    nm = m.numeric(vals)
    for s in range(4):
        _close(Y[s] @ _theta(nm), rnea(nm, *(x[s] for x in states)))
    geometry = {str(x) for b in m.bodies for v in (b.offset, b.joint.axis) for e in v
                for x in se.sympify(e).free_symbols}
    geometry |= {str(x) for e in m.gravity for x in se.sympify(e).free_symbols}
    closure = reg.defs.closure([e for row in reg.Y for e in row])
    used = {str(x) for d in closure for x in d.expr.free_symbols}
    used |= {str(x) for row in reg.Y for e in row for x in se.sympify(e).free_symbols}
    assert geometry & used                           # the geometry is read, symbolic
    assert not used & {str(t) for t in reg.theta}   # θ never does


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_base_parameter_count_is_the_numeric_rank(model, regs, bases):
    reg, base = regs[model.name], bases[model.name]
    S = 60 + 10 * model.N
    W = evaluate_columns(reg, None, _states(11, model.N, S)).reshape(S * model.N, -1)
    assert base.rank == _numeric_rank(W)
    Wb = evaluate_columns(reg, base.columns, _states(12, model.N, S)).reshape(S * model.N, -1)
    assert _numeric_rank(Wb) == base.rank


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_base_regressor_times_base_parameters_is_the_reference_torque(model, regs, bases):
    reg, base = regs[model.name], bases[model.name]
    N = model.N
    states = _states(21, N, 5)
    Yb = evaluate_columns(reg, base.columns, states)
    nm = model.numeric()
    rng = np.random.default_rng(22)
    for th in (_theta(nm), rng.normal(size=10 * N)):
        tb = base.values(th)
        other = _with_theta(nm, th)
        for s in range(5):
            _close(Yb[s] @ tb, rnea(other, *(x[s] for x in states)))


def test_puma560_and_rx90_have_36_exact_base_parameters(bases):
    for name in ("puma560", "rx90"):
        base = bases[name]
        assert base.rank == 36
        assert all(b.exact for b in base.parameters)


def test_grouping_by_the_rules_on_a_symbolic_robot(bases):
    """Telegin Fig. 3 (R R R P): the rules alone give the base set, coefficients exact in the
    model's symbols; body 4 (prismatic, last) keeps only its mass and first moments."""
    base = bases["telegin-fig3"]
    assert all(b.exact for b in base.parameters)
    names = [b.name for b in base.parameters]
    assert not any(n[-2:] in ("X4", "Y4", "Z4") or n[-3:-1] in ("X4", "Y4", "Z4")
                   for n in names)
    free = set()
    for b in base.parameters:
        free |= {str(x) for x in se.sympify(b.combination).free_symbols}
    assert free - set(standard_names(4)) <= {str(s) for s in load("telegin-fig3").parameters}


def test_base_regressor_program_counts():
    from anadyn.symbolic.program import build

    reg = regressor(load("puma560").without_drives())     # the rigid arm of the published table
    base = base_parameters(reg)
    full, small = build(reg, reg.function()), build(reg, base.function())
    assert small.shape == (6, 36) and full.shape == (6, 60)
    assert 0 < small.ops.mul < full.ops.mul


def _pin():
    return pytest.importorskip("pinocchio")


# Pinocchio's order per joint: m, m c_x, m c_y, m c_z, Ixx, Ixy, Iyy, Ixz, Iyz, Izz
PIN_ORDER = ("m", "mx", "my", "mz", "XX", "XY", "YY", "XZ", "YZ", "ZZ")


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_regressor_is_pinocchios(model, regs):
    """Pinocchio's joint frame j is our frame j at the pole O_j (the builder's placement
    SE3(E, offset_j)), so its ten parameters are ours, permuted: Y_pin = Y P elementwise."""
    pin = _pin()
    from anadyn.verify.pinocchio_model import build_pinocchio

    nm = model.numeric()
    pm, pd = build_pinocchio(nm)
    reg = regs[model.name]
    N = model.N
    perm = [10 * j + COMPONENTS.index(c) for j in range(N) for c in PIN_ORDER]
    states = _states(31, N, 4)
    Y = evaluate_columns(reg, None, states)
    for s in range(4):
        q, dq, ddq = (x[s] for x in states)
        Yp = pin.computeJointTorqueRegressor(pm, pd, q, dq, ddq)
        _close(Y[s][:, perm], Yp)
        th_pin = np.concatenate([pm.inertias[j + 1].toDynamicParameters() for j in range(N)])
        _close(Yp @ th_pin, Y[s] @ _theta(nm))
