"""The code candidate in modified Denavit–Hartenberg frames (:func:`~anadyn.dynamics.regroup.
reframe`): the same τ, H, h, G as the reference Newton–Euler on the original model and as the
untransformed model's programs, at random states of random chains of every joint type."""
import numpy as np
import pytest
import symengine as se

from anadyn.derivation.stages import recursion, with_code_parts, with_spin
from anadyn.dynamics.functions import standard_functions
from anadyn.dynamics.regroup import reframe, regroup
from anadyn.numeric.closure import compile_program
from anadyn.numeric.reference import bias, gravity_forces, mass_matrix, rnea
from anadyn.symbolic.program import build
from anadyn.verify.checks import random_states, rel_error
from anadyn.verify.random_robots import random_model

SEEDS = (10, 11, 12, 60, 61, 0, 5)


def _model(seed):
    """General chains (half the axes oblique), two with 5 bodies; seeds < 10: frame-aligned
    revolute chains (the turns are then signed permutations)."""
    if seed < 10:
        return random_model(np.random.default_rng(seed), 6, aligned_axes_prob=1.0,
                            joint_types=("revolute",))
    return random_model(np.random.default_rng(seed), 5 if seed >= 60 else 6)


def _programs(model, names=("tau", "H", "h", "G"), moment=False):
    st = with_spin(with_code_parts(recursion(model, None, {})), moment=moment)
    return {f.name: compile_program(build(st, f), []) for f in standard_functions(st, names)}


@pytest.mark.parametrize("seed", SEEDS)
def test_reframed_model_keeps_the_dynamics(seed):
    """τ, H, h, G of the reframed (and the reframed regrouped) model's programs, with the spin
    tensors in the moments too (K̇ = vex(W J − J Wᵀ)), against the reference Newton–Euler on the
    original model and against the original model's programs, to 1e-12 relative."""
    model = _model(seed)
    framed = reframe(model)
    assert framed is not model
    nm = model.numeric()
    plain = _programs(model)
    q, dq, ddq = random_states(model.N, 6, seed=seed)
    for cand in (framed, regroup(framed)):
        fs = _programs(cand, moment=True)
        for k in range(6):
            args = {"tau": (q[k], dq[k], ddq[k]), "H": (q[k],), "h": (q[k], dq[k]),
                    "G": (q[k],)}
            ref = {"tau": rnea(nm, q[k], dq[k], ddq[k]),
                   "H": mass_matrix(nm, q[k]).ravel(), "h": bias(nm, q[k], dq[k]),
                   "G": gravity_forces(nm, q[k])}
            for name, fn in fs.items():
                got = np.ravel(fn(*args[name]))
                assert rel_error(got, ref[name]) < 1e-12, name
                assert rel_error(got, np.ravel(plain[name](*args[name]))) < 1e-12, name


def test_reframed_frames_have_the_structure():
    """Every rotating axis is e_z of its frame; a body after a rotating one is turned by
    B = Rx(α) (first row e_x, B[0][2] = 0 exactly); the offset between two rotating joints of
    axes that are not parallel has a zero y component (R = a x + d z); prismatic bodies are not
    turned."""
    for seed in SEEDS:
        model = _model(seed)
        framed = reframe(model)
        for j, (b, f) in enumerate(zip(model.bodies, framed.bodies)):
            if not b.joint.type.rotates:
                assert f.turn is None
                continue
            assert tuple(se.sympify(x) for x in f.joint.axis) == (0, 0, 1)
            prev = model.bodies[j - 1].joint.type.rotates if j else False
            if prev:
                assert tuple(se.sympify(x) for x in f.turn[0]) == (1, 0, 0)
                a, b_ = (np.array([float(x) for x in c.joint.axis])
                         for c in (model.bodies[j - 1], b))
                if np.linalg.norm(np.cross(a, b_)) > 1e-9:
                    assert f.offset[1] == 0


def test_reframe_leaves_symbolic_and_translating_models():
    """Nothing exact with symbols, nothing to turn without a rotating joint: the model itself."""
    import dataclasses

    sliding = random_model(np.random.default_rng(3), 4, joint_types=("prismatic",))
    assert reframe(sliding) is sliding
    model = _model(10)
    b = dataclasses.replace(model.bodies[2], mass=se.Symbol("m3"))
    symbolic = dataclasses.replace(model, bodies=model.bodies[:2] + (b,) + model.bodies[3:])
    assert reframe(model) is not model and reframe(symbolic) is symbolic


def test_reframe_is_deterministic():
    """The same model twice: equal reframed models (entries compared as text)."""
    model = _model(10)
    a, b = reframe(model), reframe(model)
    text = lambda m: repr([(x.offset, x.first_moment, x.inertia, x.turn, x.phase)  # noqa: E731
                           for x in m.bodies])
    assert text(a) == text(b)


RENDER = r"""
import sys
import numpy as np
from anadyn import derive
from anadyn.codegen import c_backend
from anadyn.verify.random_robots import random_model
model = random_model(np.random.default_rng(int(sys.argv[1])), 6, name="oblique")
sys.stdout.write("\x00".join(c_backend.render(derive(model))[1:]))
"""


def test_generated_c_of_a_reframed_chain_is_byte_identical_across_processes():
    """The C of a chain whose code comes from the turned frames (phases, floats, sincos of
    q_j + θ_j), rendered in two processes with different hash seeds: the same bytes."""
    import os
    import re
    import subprocess
    import sys

    out = []
    for seed in ("1", "2"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        p = subprocess.run([sys.executable, "-c", RENDER, "11"], capture_output=True, text=True,
                           env=env, timeout=600)
        assert p.returncode == 0, p.stderr
        out.append(p.stdout)
    assert out[0] == out[1] and re.search(r"\bst\d = ", out[0])


def test_spin_moment_is_the_rate_of_angular_momentum():
    """vex(W J − J Wᵀ), J = ½ tr(I) E − I, W = [ω̇]ₓ + [ω]ₓ²: I ω̇ + ω × (I ω) for random
    symmetric I, ω, ω̇."""
    from anadyn.dynamics.joint_forces import _spin_moment

    rng = np.random.default_rng(4)
    for _ in range(10):
        w, dw = rng.normal(size=(2, 3))
        A = rng.normal(size=(3, 3))
        I = A @ A.T
        sk = lambda v: np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])  # noqa: E731
        W = sk(dw) + sk(w) @ sk(w)
        K = _spin_moment([[se.Float(x) for x in row] for row in W],
                         [[se.Float(x) for x in row] for row in I])
        want = I @ dw + np.cross(w, I @ w)
        assert np.allclose([float(x) for x in K], want, rtol=1e-12, atol=1e-12)
