"""The derived equations against independent computations.

Expected values come from anadyn's own base-frame Newton–Euler (anadyn.numeric.reference) and from
Pinocchio, never from the derivation itself; tolerances are relative, 1e-9.
"""
import numpy as np
import pytest
import symengine as se

from anadyn import derive, load
from anadyn.numeric import reference as ref
from anadyn.numeric.evaluate import Evaluator
from anadyn.verify.checks import numeric_checks, random_states, rel_error
from anadyn.verify.random_robots import random_model

PAPER = ["telegin-fig1", "telegin-fig2", "telegin-fig3"]
TOL = 1e-9


@pytest.fixture(scope="module", params=PAPER)
def paper(request):
    model = load(request.param)
    return model, derive(model)


def random_values(model, rng):
    """Random physically valid values: each body's mass, first moment and inertia scaled by one
    random factor (the mass centre stays, the tensor about it stays realisable), plus a random
    positive term added to each principal moment (keeps the triangle inequalities)."""
    import re

    scale = {i: rng.uniform(0.5, 2.0) for i in range(1, model.N + 1)}
    out = {}
    for k, v in model.defaults.items():
        m = re.match(r"^(mo|mc|I)(\d)", k)
        if not m:
            out[k] = v * rng.uniform(0.5, 2.0)
            continue
        out[k] = v * scale[int(m.group(2))]
        if m.group(1) == "I":
            out[k] += rng.uniform(0, 0.5)
    return out


def test_paper_examples_agree_with_reference_and_pinocchio(paper):
    pin = pytest.importorskip("pinocchio")  # noqa: F841
    from anadyn.verify.pinocchio_model import (build_pinocchio, pin_crba, pin_gravity, pin_nle,
                                               pin_rnea)

    model, dyn = paper
    rng = np.random.default_rng(7)
    for trial in range(3):                       # three random parameter sets
        values = random_values(model, rng)
        ev = Evaluator(dyn, values)
        nm = model.numeric(values)
        pm, pd = build_pinocchio(nm)
        q, dq, ddq = random_states(model.N, 100, seed=trial)
        tau, H, h, G = ev.tau(q, dq, ddq), ev.H(q), ev.h(q, dq), ev.G(q)
        p_tau = np.array([pin_rnea(pm, pd, *s) for s in zip(q, dq, ddq)])
        p_H = np.array([pin_crba(pm, pd, x) for x in q])
        p_G = np.array([pin_gravity(pm, pd, x) for x in q])
        p_h = np.array([pin_nle(pm, pd, x, v) for x, v in zip(q, dq)]) - p_G
        assert rel_error(tau, p_tau) < TOL
        assert rel_error(H, p_H) < TOL
        assert rel_error(h, p_h) < TOL
        assert rel_error(ev.h3(q, dq), p_h) < TOL
        assert rel_error(G, p_G) < TOL
        r_tau = np.array([ref.rnea(nm, *s) for s in zip(q, dq, ddq)])
        assert rel_error(tau, r_tau) < TOL


CASES = [(seed, 1 + seed % 8) for seed in range(16)]


@pytest.mark.parametrize("seed,n", CASES)
def test_random_robots(seed, n):
    """Random chains: every numeric identity of `anadyn verify` holds (incl. Pinocchio)."""
    rng = np.random.default_rng(1000 + seed)
    model = random_model(rng, n, aligned_axes_prob=0.5 if seed % 3 else 0.0, exact=False)
    dyn = derive(model)
    checks = numeric_checks(dyn, n_states=30, seed=seed)
    bad = [(c.name, c.error) for c in checks if not c.ok]
    assert not bad, bad
    names = {c.name for c in checks}
    assert "tau = Pinocchio rnea" in names or "Pinocchio" in names


def test_single_pendulum_by_hand():
    """A pendulum about z with its mass centre at distance l along -y:
    tau = (I_C + m l²) q̈ + m g l sin q."""
    text = """
name: pendulum
gravity: {axis: -y, value: 9.81}
bodies:
  - joint: {type: revolute, axis: z}
    mass: 2
    com: {direction: -y, distance: 0.5}
    inertia: {xx: 0.1, yy: 0.1, zz: 0.1, at: com}
"""
    from anadyn.model.library import load_yaml

    dyn = derive(load_yaml(text))
    ev = Evaluator(dyn)
    q, ddq = 0.3, 1.7
    expect = (0.1 + 2 * 0.25) * ddq + 2 * 9.81 * 0.5 * np.sin(q)
    assert ev.tau([q], [0.4], [ddq])[0] == pytest.approx(expect, rel=1e-12)
    assert ev.H([q])[0, 0] == pytest.approx(0.6, rel=1e-12)


def test_fig1_inertia_matrix_is_the_papers():
    """Fig. 1: the written-out H is the paper's printed matrix, with a = m_c5 + m_c6 and the
    paper's H_55 = I_56^a corrected to I_56^z (the paper's own definition line names I_56^z; the
    numeric tests above confirm our H against Pinocchio)."""
    dyn = derive(load("telegin-fig1"))
    S = se.Symbol
    s3, c3, s5, c5 = (se.sin(S("q3")), se.cos(S("q3")), se.sin(S("q5")), se.cos(S("q5")))
    a = S("mc5") + S("mc6")
    x5x, y5x, x5z, y5z = c3 * c5, -c3 * s5, -s3 * c5, s3 * s5
    I36y = S("I3y") + S("I4y") + S("I5y") + S("I6y")
    I56a = S("I5z") + S("I6z") - S("I5y") - S("I6y")
    m = [se.Add(*[S(f"mo{k}") for k in range(j, 7)]) for j in range(1, 7)]
    Z = 0
    paper_H = [[m[0], Z, a * y5x, Z, a * x5z, Z],
               [Z, m[1], -a * y5z, Z, a * x5x, Z],
               [a * y5x, -a * y5z, I36y + I56a * s5 ** 2, Z, Z, S("I6y") * c5],
               [Z, Z, Z, m[3], -a * s5, Z],
               [a * x5z, a * x5x, Z, -a * s5, S("I5z") + S("I6z"), Z],
               [Z, Z, S("I6y") * c5, Z, Z, S("I6y")]]
    for j in range(6):
        for k in range(6):
            diff = se.expand(dyn.inline(dyn.H[j][k]) - paper_H[j][k])
            assert diff == 0, (j + 1, k + 1, diff)


def test_paper_entries_are_short(paper):
    """Each printed entry of H and G fits in a line or two, as in the paper."""
    _, dyn = paper
    N = dyn.N
    for j in range(N):
        for k in range(j, N):
            assert len(str(dyn.H[j][k])) <= 60, (j + 1, k + 1, dyn.H[j][k])
        assert len(str(dyn.G[j])) <= 60


def test_symbols_stay_symbols_and_numbers_fold():
    """Symbolic parameters stay in the equations; numeric ones are folded in."""
    from anadyn.model.library import load_yaml

    dyn = derive(load_yaml("""
name: mixed
bodies:
  - joint: {type: revolute, axis: z}
    mass: 2
    com: {direction: x, moment: mc1}
    inertia: {xx: 1, yy: 1, zz: 0.5}
  - joint: {type: prismatic, axis: x}
    mass: m2
"""))
    assert {str(s) for s in dyn.params} == {"g", "mc1", "m2"}
    H11 = dyn.inline(dyn.H[0][0])
    assert se.Symbol("m2") in H11.free_symbols and se.Rational(1, 2) in se.expand(H11).args


def test_derivation_is_deterministic():
    from anadyn.codegen.text import render

    texts = {render(derive(load("telegin-fig2"))) for _ in range(2)}
    assert len(texts) == 1


def test_helical_joint_chain():
    """Screw pairs with aligned and unaligned axes, against the reference."""
    rng = np.random.default_rng(5)
    model = random_model(rng, 3, joint_types=("helical",), exact=False)
    dyn = derive(model)
    ev = Evaluator(dyn)
    nm = model.numeric()
    q, dq, ddq = random_states(3, 20, seed=1)
    r = np.array([ref.rnea(nm, *s) for s in zip(q, dq, ddq)])
    assert rel_error(ev.tau(q, dq, ddq), r) < TOL
