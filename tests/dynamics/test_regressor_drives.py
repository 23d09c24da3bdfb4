"""The drive columns of the regressor (armature q̈_j, viscous q̇_j, Coulomb sign q̇_j or the
asymmetric pair), against the reference Newton–Euler with armature plus its friction forces, and
the numeric rank of Y at states where some joints are at rest."""
import dataclasses

import numpy as np
import pytest
import symengine as se

from anadyn import load
from anadyn.model.joints import JOINT_TYPES
from anadyn.dynamics.regressor import regressor, standard_values
from anadyn.numeric.reference import friction_forces, rnea
from anadyn.numeric.regressor import base_parameters, evaluate_columns
from anadyn.verify.random_robots import random_model, with_random_drives

TOL = 1e-9


def _models():
    out = []
    for seed in range(6):
        rng = np.random.default_rng(300 + seed)
        m = random_model(rng, 2 + seed % 3, aligned_axes_prob=(0.0, 0.6, 1.0)[seed % 3],
                         name=f"driven{seed}")
        out.append(with_random_drives(m, rng))
    return out


MODELS = _models()
IDS = [m.name for m in MODELS]


def _states(seed, N, S):
    rng = np.random.default_rng(seed)
    dq = rng.normal(size=(S, N))
    dq[rng.random((S, N)) < 0.3] = 0.0                    # some joints at rest
    return rng.uniform(-np.pi, np.pi, (S, N)), dq, rng.normal(size=(S, N))


def _tau(nm, q, dq, ddq):
    return rnea(nm, q, dq, ddq) + friction_forces(nm, dq)


def _numeric_rank(W):
    n = np.linalg.norm(W, axis=0)
    W = W[:, n > 1e-10 * n.max()]
    sv = np.linalg.svd(W / np.linalg.norm(W, axis=0), compute_uv=False)
    return int((sv > 1e-8 * sv[0]).sum())


def _close(a, b):
    assert np.abs(np.asarray(a) - np.asarray(b)).max() <= TOL * max(1.0, float(np.abs(b).max()))


@pytest.fixture(scope="module")
def regs():
    return {m.name: regressor(m) for m in MODELS}


def test_drive_columns_follow_the_declared_drives(regs):
    for m in MODELS:
        reg = regs[m.name]
        expect = []
        for j, b in enumerate(m.bodies):
            jt, k = b.joint, j + 1
            cp, cn = (se.sympify(c) for c in jt.coulomb)
            expect += [f"Ia{k}"] * (jt.armature != 0) + [f"Fv{k}"] * (jt.viscous != 0)
            if cp != 0 or cn != 0:
                expect += [f"Fc{k}"] if cp == cn else [f"Fcp{k}", f"Fcm{k}"]
        assert list(reg.drives) == expect
        assert len(reg.names) == len(reg.theta) == 10 * m.N + len(expect)
    assert any(n.startswith("Fcp") for r in regs.values() for n in r.drives)
    assert any(n.startswith("Fc") and n[2].isdigit() for r in regs.values() for n in r.drives)


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_regressor_with_drives_is_the_reference(model, regs):
    """Y θ = τ (links, armature) + F(q̇) for the model's θ and random θ (random drives too)."""
    reg = regs[model.name]
    N = model.N
    st = _states(1, N, 6)
    Y = evaluate_columns(reg, None, st)
    nm = model.numeric()
    th = np.array([float(se.sympify(x)) for x in standard_values(model)])
    for s in range(6):
        _close(Y[s] @ th, _tau(nm, *(x[s] for x in st)))
    # other drive values: the columns are the drives' alone
    rng = np.random.default_rng(5)
    other = with_random_drives(model, rng)
    if [n for n in regressor(other).drives] == list(reg.drives):
        th2 = np.array([float(se.sympify(x)) for x in standard_values(other)])
        nm2 = other.numeric()
        for s in range(6):
            _close(Y[s] @ th2, _tau(nm2, *(x[s] for x in st)))


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_base_parameters_with_drives(model, regs):
    """rank = the numeric rank of Y (states with joints at rest), Y_base θ_base = τ there."""
    reg = regs[model.name]
    base = base_parameters(reg)
    N = model.N
    S = 60 + 10 * N
    W = evaluate_columns(reg, None, _states(11, N, S)).reshape(S * N, -1)
    assert base.rank == _numeric_rank(W)
    st = _states(12, N, 6)
    Yb = evaluate_columns(reg, base.columns, st)
    th = np.array([float(se.sympify(x)) for x in standard_values(model)])
    tb = base.values(th)
    nm = model.numeric()
    for s in range(6):
        _close(Yb[s] @ tb, _tau(nm, *(x[s] for x in st)))
    # every drive parameter appears in some base parameter
    used = {str(x) for b in base.parameters for x in se.sympify(b.combination).free_symbols}
    assert set(reg.drives) <= used


def _with_drive(model, j, **kw):
    bodies = list(model.bodies)
    bodies[j] = dataclasses.replace(bodies[j], joint=dataclasses.replace(bodies[j].joint, **kw))
    return dataclasses.replace(model, bodies=tuple(bodies))


def test_armature_joins_ZZ1R_and_YY2R_on_the_puma():
    """PUMA 560: joint 1 revolute about z, ZZ1R's column is q̈_1 e_1 — the armature's; joint 2
    (about y, perpendicular to joint 1): what the rules leave of body 2's YY is the tensor
    e_y e_yᵀ, which joint 1's rotation about z does not see, so YY2R's column is q̈_2 e_2 too;
    Ia3 … Ia6 are base parameters of their own: 36 + 4."""
    m = _with_drive(load("puma560").without_drives(), 0, armature=se.Symbol("Ja1"))
    for j in range(1, 6):
        m = _with_drive(m, j, armature=se.Rational(1, 5 + j))
    base = base_parameters(regressor(m), {"Ja1": 0.3})
    assert base.rank == 40
    yy2 = [b for b in base.parameters if b.name == "YY2R"][0]
    assert se.Symbol("Ia2") in se.sympify(yy2.combination).free_symbols
    assert [b.name for b in base.parameters if b.name.startswith("Ia")] == \
        ["Ia3", "Ia4", "Ia5", "Ia6"]
    zz1 = [b for b in base.parameters if b.name == "ZZ1R"][0]
    rest = se.expand(se.sympify(zz1.combination) - se.Symbol("Ia1"))
    assert se.Symbol("ZZ1") in rest.free_symbols and se.Symbol("Ia1") not in rest.free_symbols


def test_armature_of_a_prismatic_first_joint_across_gravity_joins_m1R():
    """A prismatic first joint along x with gravity along −y: m1's column is q̈_1 e_1."""
    rng = np.random.default_rng(3)
    m = random_model(rng, 3, joint_types=("prismatic", "revolute"), aligned_axes_prob=1.0)
    b0 = m.bodies[0]
    m = dataclasses.replace(m, gravity=(0, -9.81, 0), bodies=(dataclasses.replace(
        b0, joint=dataclasses.replace(b0.joint, type=JOINT_TYPES["prismatic"], axis=(1, 0, 0),
                                      pitch=None, armature=se.Rational(3, 10))),)
        + m.bodies[1:])
    base = base_parameters(regressor(m))
    names = [b.name for b in base.parameters]
    assert "Ia1" not in names
    m1 = [b for b in base.parameters if b.name.startswith("m1")][0]
    assert se.Symbol("Ia1") in se.sympify(m1.combination).free_symbols
