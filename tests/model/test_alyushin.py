"""The second paper's robot (alyushin-rrh): its description, and its kinetic energy against a
brute-force ½∫v² dm over the links' solids, moved by the paper's own equations (41)–(43)."""
import importlib.util
from pathlib import Path

import numpy as np
import pytest
import symengine as se

from anadyn.dynamics.energy import energy
from anadyn.numeric.extras import ExtraEvaluator
from anadyn.verify import alyushin as al
from anadyn.verify.checks import numeric_checks, rel_error
from tests.conftest import derived

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def dyn():
    return derived("alyushin-rrh")


def test_description_is_the_papers(dyn):
    m = dyn.model
    S = se.Symbol
    assert [b.joint.type.name for b in m.bodies] == ["revolute", "revolute", "helical"]
    assert [tuple(b.joint.axis) for b in m.bodies] == [(0, 0, 1), (0, 1, 0), (1, 0, 0)]
    assert tuple(m.gravity) == (0, 0, -S("g"))                     # z up
    assert tuple(m.bodies[1].offset) == (0, 0, S("H"))              # A(0, 0, H)
    assert tuple(m.bodies[2].offset) == (S("L1"), 0, 0)             # B(L1, 0, H)
    assert m.bodies[2].joint.pitch == S("h")
    assert {"H", "L1", "h", "mD", "L2"} <= {str(s) for s in m.parameters}
    assert m.bodies[2].mass == S("mo3") + S("mD")


def test_solids_have_the_models_mass_properties(dyn):
    """The YAML defaults are exactly the solids of anadyn.verify.alyushin (mass, first moment
    and inertia about each pole)."""
    nm = dyn.model.numeric()
    H, L1 = al.GEOMETRY["H"], al.GEOMETRY["L1"]
    for s, pole in zip(al.solids(), [(0, 0, 0), (0, 0, H), (L1, 0, H)]):
        m, first, inertia = al.mass_properties(s, pole)
        j = s.link - 1
        assert m == pytest.approx(nm.mass[j], rel=1e-12)
        assert np.allclose(first, nm.first_moment[j], rtol=0, atol=1e-12)
        assert np.allclose(inertia, nm.inertia[j], rtol=0, atol=1e-12)


def test_kinetic_energy_per_link_equals_the_integral_over_the_mass(dyn):
    """Link 3 turns about three axes and its pole slides; links 1 and 2 about one and two."""
    ex = ExtraEvaluator(dyn)
    rng = np.random.default_rng(11)
    q = rng.uniform(-np.pi, np.pi, (60, 3)) * np.array([1, 1, 3])
    dq = rng.normal(0, 2.0, (60, 3)) * np.array([1, 1, 4])
    brute = al.kinetic_energy(q, dq)
    closed = ex.Ek_bodies(q, dq)
    for j in range(3):
        assert rel_error(closed[:, j], brute[:, j]) < 1e-12, j + 1
    # the observer-frame (paper 2) form, body by body
    from anadyn.dynamics.functions import Function
    from anadyn.codegen.numpy_backend import load_module, render

    en = energy(dyn, "base")
    mod = load_module(render(dyn, [Function("T", ("q", "dq"), tuple(b.T for b in en.bodies),
                                            (3,), defs=en.defs)], title="observer",
                             p_default=ex.p))
    assert rel_error(mod.T(q, dq, ex.p), brute) < 1e-12
    # without the cross term (the paper's eq. 39 for a moving pole) link 3 is wrong
    mod = load_module(render(dyn, [Function("T", ("q", "dq"),
                                            tuple(b.translational + b.rotational
                                                  for b in en.bodies), (3,), defs=en.defs)],
                             title="no cross term", p_default=ex.p))
    assert rel_error(mod.T(q, dq, ex.p)[:, 2], brute[:, 2]) > 1e-2


def test_the_quadrature_sees_the_products_of_inertia_change():
    """The brute force is not blind to rotation about x_3: with I^y ≠ I^z the energy of link 3
    at fixed angular rates changes with q3 (the paper's remark on the centrifugal moments)."""
    q = np.array([[0.3, 0.5, 0.0], [0.3, 0.5, 1.0]])
    dq = np.array([[1.0, 1.0, 0.0]] * 2)
    T = al.kinetic_energy(q, dq)[:, 2]
    assert abs(T[0] - T[1]) > 1e-3 * abs(T[0])


def test_all_checks_pass(dyn):
    from anadyn.verify.energy_checks import extra_checks

    checks = numeric_checks(dyn, n_states=30) + extra_checks(dyn, n_states=30)
    bad = [(c.name, c.error) for c in checks if not c.ok]
    assert not bad, bad


def test_docs_page_is_generated_by_anadyn():
    spec = importlib.util.spec_from_file_location("make_alyushin",
                                                  ROOT / "docs" / "make_alyushin.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    page = mod.build_page()
    for needle in ("Form 1:", "Form 2:", "Form 3:", "Kinetic energy (observer axes",
                   "Ek3 = ", "## The energy balance along a motion", "Worst relative residual",
                   "Joint reactions"):
        assert needle in page, needle
    assert "/work/" not in page and str(ROOT) not in page
    assert (ROOT / "docs" / "alyushin-rrh.md").exists()
