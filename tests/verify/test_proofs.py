"""Symbolic proofs: they pass on correct derivations and fail on injected errors."""
import dataclasses

import numpy as np
import pytest
import symengine as se

from anadyn import derive, load
from anadyn.verify.proofs import Prover
from anadyn.verify.random_robots import random_model
from tests.conftest import derived


@pytest.mark.parametrize("name", ["telegin-fig1", "telegin-fig2", "telegin-fig3"])
def test_paper_examples_proved(name):
    proofs = Prover(derive(load(name))).all()
    assert [p.status for p in proofs] == ["proved"] * len(proofs), \
        [(p.name, p.detail) for p in proofs]


@pytest.mark.parametrize("seed", range(6))
def test_small_random_robots_proved(seed):
    """Exact rational random robots of 2–3 bodies, aligned and unaligned axes."""
    rng = np.random.default_rng(seed)
    model = random_model(rng, 2 + seed % 2, aligned_axes_prob=1.0 if seed < 3 else 0.5,
                         exact=True)
    proofs = Prover(derive(model)).all()
    assert all(p.status == "proved" for p in proofs), [(p.name, p.status, p.detail) for p in proofs]


def _with(dyn, name, **kw):
    """A copy of ``dyn`` whose written-out form ``name`` has the fields ``kw`` replaced."""
    new = dataclasses.replace(dyn)
    new.__dict__[name] = dataclasses.replace(getattr(dyn, name), **kw)
    return new


def _with_form2(dyn, **kw):
    return _with(dyn, "form2", **kw)


def test_injected_errors_are_caught():
    dyn = derived("telegin-fig3")
    s2 = dyn.frames.pairs[0][0]
    # a dropped term in one triangle of H breaks symmetry
    Hl = [list(r) for r in dyn.form2.H_lower]
    Hl[0][2] = Hl[0][2] + s2 * se.Symbol("I3y")
    Hl[2][0] = Hl[0][2]
    bad = Prover(_with_form2(dyn, H_lower=tuple(map(tuple, Hl)))).symmetry()
    assert bad.status == "failed" and "H13" in bad.detail
    # a sign error in the printed H contradicts both the recursion and the Christoffel identity
    H = [list(r) for r in dyn.form2.H]
    H[1][1] = -H[1][1]
    wrong = _with_form2(dyn, H=tuple(map(tuple, H)))
    assert Prover(wrong).printed_H().status == "failed"
    assert Prover(wrong).christoffel().status == "failed"
    # a gyroscopic coefficient changed in one equation only no longer has zero power
    gy = [dict(g) for g in dyn.form3.gyro]
    k = next(iter(gy[0]))
    gy[0][k] = 2 * gy[0][k]
    assert Prover(_with(dyn, "form3", gyro=tuple(gy))).gyroscopic_power().status == "failed"


def test_equivalent_forms_are_equal():
    """The normal form treats 1 - s² and c² as the same polynomial."""
    from anadyn.symbolic.trig import normal_form

    s, c, a = se.symbols("s5 c5 a")
    assert normal_form(a * (1 - s ** 2) - a * c ** 2, [(s, c)]) == 0
    assert normal_form(c ** 4 - (1 - s ** 2) ** 2, [(s, c)]) == 0
    assert normal_form(c ** 3 - c, [(s, c)]) != 0


def test_a_parameter_named_like_a_sine_does_not_break_the_christoffel_proof():
    """The sine of joint 2 is s2_2 when a parameter is called s2: ∂/∂q_2 must still find it."""
    from anadyn.model.library import load_yaml

    model = load_yaml("""
name: s2-parameter
gravity: {axis: -y, value: g}
bodies:
  - joint: {type: revolute, axis: z}
    mass: m1
    com: {direction: x, distance: l1}
    inertia: {xx: I1, yy: I1, zz: I1}
  - joint: {type: revolute, axis: y}
    offset: [s2, 0, 0]
    mass: m2
    com: {direction: x, distance: l2}
    inertia: {xx: I2, yy: I2, zz: 2*I2}
""")
    dyn = derive(model)
    assert "s2_2" in {d.name for d in dyn.defs}
    christoffel = Prover(dyn).christoffel()
    assert christoffel.status == "proved", christoffel
