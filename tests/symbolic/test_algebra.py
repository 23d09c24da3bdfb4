"""The channel algebra's simplification through templates (one choice per recursion step and
shape, shared by every pair of joints) against the plain simplification of every coefficient,
and the test for floating-point numbers that allows it."""
import numpy as np
import pytest
import symengine as se

import anadyn.derivation.stages as stages
from anadyn.derivation.stages import _channels, _has_float_data, recursion
from anadyn.dynamics.regroup import reframe, regroup
from anadyn.model.library import load_robot
from anadyn.symbolic.algebra import _TEMPLATES, has_float
from anadyn.verify.random_robots import random_model
from tests.symbolic.test_derive_speed import _layout


def _listing(st):
    return [(d.name, _layout(d.expr), d.level, d.kind) for d in st.defs]


def _models():
    return [random_model(np.random.default_rng(5), 5),
            random_model(np.random.default_rng(6), 4, aligned_axes_prob=1.0),
            load_robot("telegin-fig2"), load_robot("alyushin-rrh")]


@pytest.mark.parametrize("k", range(4))
def test_channels_through_templates_are_the_plain_ones(monkeypatch, k):
    """The rows of H, the coefficients c_jkl and every definition (name, right-hand side as
    laid out, level, kind, in order) of the channel recursion are the same through templates as
    through the plain simplification of each coefficient; the templates are used (fewer choices
    than simplifications) and the exact models are taken as exact."""
    model = _models()[k]
    fast = recursion(model, None, {})
    assert not _has_float_data(model, fast.frames)
    asked = []
    simp = stages.ChannelAlgebra.simp

    def counted(self, e, channel=None):
        asked.append(channel is not None)
        return simp(self, e, channel)

    monkeypatch.setattr(stages.ChannelAlgebra, "simp", counted)
    got = _channels(fast)
    monkeypatch.setattr(stages, "_has_float_data", lambda model, fr: True)
    plain = recursion(model, None, {})
    want = _channels(plain)
    assert [[_layout(x) for x in row] for row in got[0]] == [[_layout(x) for x in row]
                                                             for row in want[0]]
    assert [{kl: _layout(x) for kl, x in cj.items()} for cj in got[1]] == \
        [{kl: _layout(x) for kl, x in cj.items()} for cj in want[1]]
    assert _listing(fast) == _listing(plain)
    templates = fast.defs.simplify_cache[(_TEMPLATES, tuple(fast.frames.pairs))]
    assert 0 < len(templates) < sum(asked) / 2
    assert (_TEMPLATES, tuple(plain.frames.pairs)) not in plain.defs.simplify_cache


def test_the_twin_in_denavit_hartenberg_frames_is_not_exact():
    """A model reframed in Denavit–Hartenberg frames has floating-point rotations: its channels
    are simplified one by one."""
    model = random_model(np.random.default_rng(5), 5)
    framed = regroup(reframe(model))
    assert framed is not model
    st = recursion(framed, None, {})
    assert _has_float_data(framed, st.frames)
    _channels(st)
    assert (_TEMPLATES, tuple(st.frames.pairs)) not in st.defs.simplify_cache


def test_has_float():
    x, y = se.symbols("x y")
    assert not has_float(x, (1, se.Rational(1, 3) * x), [[x + 2, None], (se.pi * y,)])
    assert has_float((x, (y, 0.5 * x)))
    assert has_float(se.sin(x + se.RealDouble(1.25)))
    assert has_float([[x, 0], [0, 1.0]])
    assert not has_float(se.sqrt(2) * x ** -2, se.Integer(7))
