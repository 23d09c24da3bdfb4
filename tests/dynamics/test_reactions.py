"""Joint reactions F_j, M_j against Pinocchio's ``data.f`` and the reference Newton–Euler."""
import json

import numpy as np
import pytest
import symengine as se

from anadyn import derive, load
from anadyn.dynamics.reactions import joint_reactions
from anadyn.numeric import reference as ref
from anadyn.numeric.evaluate import Evaluator
from anadyn.numeric.extras import ExtraEvaluator, eval_extras
from anadyn.symbolic.trig import normal_form
from anadyn.verify.checks import random_states, rel_error
from anadyn.verify.random_robots import random_model
from tests.conftest import derived

TOL = 1e-9
CASES = [(seed, 1 + seed % 5, ("revolute", "prismatic", "helical")) for seed in range(9)] + \
        [(50 + k, 3, (t,)) for k, t in enumerate(["revolute", "prismatic", "helical"])]


@pytest.mark.parametrize("seed,n,types", CASES)
def test_random_robots_against_pinocchio_and_reference(seed, n, types):
    pin = pytest.importorskip("pinocchio")  # noqa: F841
    from anadyn.verify.pinocchio_model import build_pinocchio, pin_joint_wrenches

    rng = np.random.default_rng(3000 + seed)
    model = random_model(rng, n, joint_types=types, exact=seed % 2 == 0,
                         aligned_axes_prob=0.5 if seed % 3 else 0.0)
    dyn = derive(model)
    ex = ExtraEvaluator(dyn)
    nm = model.numeric()
    pm, pd = build_pinocchio(nm)
    q, dq, ddq = random_states(n, 12, seed)
    F, M = ex.reactions(q, dq, ddq)
    Fb, Mb = ex.reactions_body(q, dq, ddq)
    tau = Evaluator(dyn).tau(q, dq, ddq)
    for i, s in enumerate(zip(q, dq, ddq)):
        pF, pM = pin_joint_wrenches(pm, pd, *s)
        rF, rM = ref.joint_wrenches(nm, *s)
        scale = max(np.abs(pF).max(), np.abs(pM).max())
        assert rel_error(F[i], pF, scale) < TOL and rel_error(M[i], pM, scale) < TOL
        assert rel_error(F[i], rF, scale) < TOL and rel_error(M[i], rM, scale) < TOL
        # frame-j components rotate into the base-frame ones
        A = ref.kinematics(nm, s[0]).A
        assert rel_error(np.einsum("jab,jb->ja", A, Fb[i]), F[i], scale) < TOL
        assert rel_error(np.einsum("jab,jb->ja", A, Mb[i]), M[i], scale) < TOL
        # the driving component of each wrench is τ_j
        rot = nm.rotates.astype(float)
        drive = rot * np.einsum("jk,jk->j", nm.axis, Mb[i]) + \
            nm.rho * np.einsum("jk,jk->j", nm.axis, Fb[i])
        assert rel_error(drive, tau[i], scale) < TOL
    Q, Fr, Mr = ex.reaction_split(q, dq, ddq)
    a = nm.axis
    rot = nm.rotates.astype(float)
    # reaction wrench + driving wrench = the whole wrench; the reaction does no work
    Fd = np.where(rot[:, None] > 0, 0.0, Q[..., None] * a)
    Md = np.where(rot[:, None] > 0, Q[..., None] * a, 0.0)
    assert np.abs(Fr + Fd - Fb).max() < TOL * scale and np.abs(Mr + Md - Mb).max() < TOL * scale
    work = rot * np.einsum("jk,bjk->bj", a, Mr) + nm.rho * np.einsum("jk,bjk->bj", a, Fr)
    assert np.abs(work).max() < TOL * scale


def test_reaction_components_vanish_along_the_drive_symbolically():
    """Revolute: a·M^r ≡ 0; prismatic: a·F^r ≡ 0; screw: a·M^r + ρ a·F^r ≡ 0 (on every
    configuration)."""
    for name in ("telegin-fig1", "alyushin-rrh"):
        dyn = derive(load(name))
        R = joint_reactions(dyn)
        inline = R.defs.inline               # the reactions' own layer over the derivation's
        for jr in R:
            a = jr.axis
            e = sum(inline(x) * c for x, c in zip(jr.M_react, a)) if jr.type != "prismatic" \
                else 0
            e += inline(jr.rho) * sum(inline(x) * c for x, c in zip(jr.F_react, a))
            assert normal_form(se.expand(e), dyn.frames.pairs) == 0, (name, jr.j)


def test_hanging_pendulum_by_hand():
    """At rest, hanging: the pivot carries the weight (F = +m g y) and no moment; spinning at
    q̇ about z the pivot also supplies the centripetal force m l q̇² toward the axis."""
    from anadyn.model.library import load_yaml

    dyn = derive(load_yaml("""
name: pendulum
gravity: {axis: -y, value: 9.81}
bodies:
  - joint: {type: revolute, axis: z}
    mass: 2
    com: {direction: -y, distance: 0.5}
    inertia: {xx: 0.1, yy: 0.1, zz: 0.1, at: com}
"""))
    ex = ExtraEvaluator(dyn)
    F, M = ex.reactions([0.0], [0.0], [0.0])
    assert np.allclose(F, [[0, 2 * 9.81, 0]], atol=1e-12) and np.allclose(M, 0, atol=1e-12)
    F, M = ex.reactions([0.0], [3.0], [0.0])
    assert np.allclose(F, [[0, 2 * 9.81 + 2 * 0.5 * 9.0, 0]], atol=1e-12)
    # tilted by q = π/2 (mass centre on +x), held still: F = m g up, M_z = m g l (drive)
    F, M = ex.reactions([np.pi / 2], [0.0], [0.0])
    assert np.allclose(F, [[0, 2 * 9.81, 0]], atol=1e-12)
    assert np.allclose(M, [[0, 0, 2 * 9.81 * 0.5]], atol=1e-12)


def test_eval_extras_contract():
    """The keys `anadyn eval --energy --reactions` adds: numbers, base frame, about O_j."""
    dyn = derived("telegin-fig3")
    nm = dyn.model.numeric()
    q, dq, ddq = [0.1, 0.2, 0.3, 0.4], [1.0, -2.0, 0.5, 0.3], [0.3, 0.1, -1.0, 2.0]
    out = eval_extras(dyn, {}, q, dq, ddq, energy=True, reactions=True)
    json.dumps(out)
    assert set(out) == {"Ek", "Ep", "power", "reactions"}
    assert all(isinstance(out[k], float) for k in ("Ek", "Ep", "power"))
    assert out["Ek"] == pytest.approx(ref.kinetic_energy(nm, q, dq), rel=1e-12)
    assert out["Ep"] == pytest.approx(ref.potential_energy(nm, q), rel=1e-12)
    tau = ref.rnea(nm, q, dq, ddq)
    assert out["power"] == pytest.approx(float(tau @ np.array(dq)), rel=1e-12)
    F, M = ref.joint_wrenches(nm, q, dq, ddq)
    assert len(out["reactions"]) == 4
    for j, r in enumerate(out["reactions"]):
        assert set(r) == {"F", "M"} and len(r["F"]) == 3 and len(r["M"]) == 3
        assert np.allclose(r["F"], F[j], rtol=1e-12, atol=1e-12)
        assert np.allclose(r["M"], M[j], rtol=1e-12, atol=1e-12)
    assert eval_extras(dyn, {}, q, dq, ddq, energy=False, reactions=False) == {}
    assert set(eval_extras(dyn, {"mo4": 1.0}, q, dq, ddq, True, False)) == {"Ek", "Ep", "power"}
