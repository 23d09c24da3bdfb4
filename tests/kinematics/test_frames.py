"""Direction cosines between any two frames against rotation matrices computed with NumPy."""
import re

import numpy as np
import pytest
import symengine as se

from anadyn import derive
from anadyn.kinematics.frames import product_cosines, relative_rotation, written_rotations
from anadyn.verify.random_robots import random_model
from tests.conftest import derived

AXES = "xyz"


def _rot(a, q):
    """Rot(a, q) by Rodrigues' formula."""
    a = np.asarray(a, dtype=float)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(q) * K + (1 - np.cos(q)) * K @ K


def _numeric(dyn, q):
    """Frame j → frame i rotations from NumPy, and a substitution s_j, c_j → numbers."""
    R = [np.eye(3)]
    for b, qj in zip(dyn.model.bodies, q):
        R.append(_rot([float(x) for x in b.joint.axis], qj) if b.joint.type.rotates
                 else np.eye(3))
    sub = {}
    it = iter(dyn.frames.pairs)
    for b, qj in zip(dyn.model.bodies, q):
        if b.joint.type.rotates:
            s, c = next(it)
            sub[s], sub[c] = se.Float(np.sin(qj)), se.Float(np.cos(qj))

    def between(i, j):
        M = np.eye(3)
        for k in range(i + 1, j + 1):
            M = M @ R[k]
        return M
    return between, sub


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_relative_rotation_is_the_product_of_the_joint_rotations(seed):
    rng = np.random.default_rng(seed)
    dyn = derive(random_model(rng, 4, aligned_axes_prob=0.4))
    q = rng.uniform(-np.pi, np.pi, dyn.N)
    between, sub = _numeric(dyn, q)
    D = written_rotations(dyn.frames, dyn.defs)
    for i in range(dyn.N + 1):
        for j in range(i, dyn.N + 1):
            R = relative_rotation(D, i, j)
            got = np.array([[float(se.sympify(x).xreplace(sub)) for x in row] for row in R])
            assert np.allclose(got, between(i, j), atol=1e-12), (seed, i, j)


@pytest.mark.parametrize("robot", ["telegin-fig1", "telegin-fig2", "puma560"])
def test_product_cosines_are_the_named_direction_cosines(robot):
    dyn = derived(robot)
    table = product_cosines(dyn.frames, dyn.defs)
    assert table
    rng = np.random.default_rng(3)
    q = rng.uniform(-np.pi, np.pi, dyn.N)
    between, sub = _numeric(dyn, q)
    sizes = [sum(p.values()) for _, _, p in table]
    assert sizes == sorted(sizes, reverse=True)
    for sym, sign, powers in table:
        xi, j, i, eta = re.fullmatch(r"([xyz])(\d)(\d?)([xyz])", str(sym)).groups()
        cosine = between(int(i or 0), int(j))[AXES.index(eta), AXES.index(xi)]
        product = sign * np.prod([float(sub[b]) ** k for b, k in powers.items()])
        assert len(powers) >= 2 and abs(cosine - product) < 1e-12, (sym, sign, powers)


def _table(robot):
    dyn = derived(robot)
    return {str(m[0]): (m[1], {str(b) for b in m[2]}) for m in product_cosines(dyn.frames,
                                                                               dyn.defs)}


def test_paper_direction_cosines():
    # Telegin 2022: x_5^z = -s3 c5 in Example 1; x_51^z = -s3 c5, y_51^z = s3 s5 in Example 2
    # (whose frame 1 turns about y, so x_5^z there is no product); the first pair (i, j) names
    assert _table("telegin-fig1")["x5z"] == (-1, {"s3", "c5"})
    fig2 = _table("telegin-fig2")
    assert fig2["x51z"] == (-1, {"s3", "c5"}) and fig2["y51z"] == (1, {"s3", "s5"})
    assert "x5z" not in fig2
