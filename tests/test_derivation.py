"""The sealed derivation: computed once, in one order, never changed afterwards.

Printed output must not depend on what was printed before (checked in separate processes with
different hash seeds), nothing may add definitions to a sealed result, the extras live in their
own layer, and a result kept in the store prints exactly what a fresh one prints.
"""
import os
import subprocess
import sys

import numpy as np
import pytest
import symengine as se

import anadyn
from anadyn import load
from anadyn.codegen import c_backend, latex_backend, numpy_backend, text
from anadyn.derivation import Dynamics, derive
from anadyn.dynamics.extras import extras


@pytest.fixture(scope="module")
def fig3():
    return derive(load("telegin-fig3"))


def test_derive_accepts_names_paths_and_models(tmp_path):
    from anadyn.model.library import robot_path

    a = anadyn.derive("telegin-fig3")
    b = anadyn.derive(robot_path("telegin-fig3"))
    assert isinstance(a, Dynamics) and isinstance(b, Dynamics)
    assert text.render(a) == text.render(b).replace(str(b.model.source), str(a.model.source))


def test_the_result_is_complete_and_sealed(fig3):
    dyn = fig3
    assert dyn.form1_written and dyn.form2 is not None and dyn.form3 is not None
    assert [p.name for p in dyn.programs] == ["tau", "H", "h", "G", "h3", "gyro", "C", "fd",
                                              "fk", "jacobian", "fk_jacobian", "Jdot_dq",
                                              "tau_derivatives", "fd_derivatives"]
    n = len(dyn.defs)
    with pytest.raises(RuntimeError, match="sealed"):
        dyn.defs.define("brand_new", se.Symbol("q1") * se.Symbol("mo4") + se.Symbol("q2"))
    with pytest.raises(Exception):
        dyn.form1 = None                     # frozen
    # rendering everything adds nothing
    text.render(dyn)
    c_backend.render(dyn, extras=True)
    numpy_backend.render(dyn, title="x")
    latex_backend.render(dyn)
    assert len(dyn.defs) == n
    assert "_anadyn" not in "".join(vars(dyn))


def test_extras_live_in_their_own_layer(fig3):
    n = len(fig3.defs)
    ex = extras(fig3)
    assert len(ex.defs) > n and len(fig3.defs) == n
    # the extras' layer sees the derivation's names (hash-consing: the recursion is not redone)
    assert all(ex.defs.get(d.symbol) is d for d in fig3.defs)
    ex2 = extras(fig3)
    assert [d.name for d in ex2.defs] == [d.name for d in ex.defs]


RENDER = r"""
import sys
from anadyn import load
from anadyn.derivation import derive
from anadyn.codegen import text
dyn = derive(load(sys.argv[1]))
out = []
for f in sys.argv[2].split(","):
    out.append(text.render(dyn, tuple(f)))
sys.stdout.write("\x00".join(out))
"""


def _render(robot, order, seed):
    env = dict(os.environ, PYTHONHASHSEED=str(seed))
    p = subprocess.run([sys.executable, "-c", RENDER, robot, order], capture_output=True,
                       text=True, env=env, timeout=600)
    assert p.returncode == 0, p.stderr
    return p.stdout.split("\x00")


@pytest.mark.parametrize("robot", ["telegin-fig3", "telegin-fig1"])
def test_printed_forms_do_not_depend_on_what_was_printed_first(robot):
    # each form alone, then all, in one process; all first, then each, in another (other seed)
    a = _render(robot, "1,2,3,123", seed=1)
    b = _render(robot, "123,3,2,1", seed=2)
    one, two, three, every = a
    every_b, three_b, two_b, one_b = b
    assert (one, two, three, every) == (one_b, two_b, three_b, every_b)
    head = every.split("Form 1:")[0]
    assert every == head + "\n\n".join(x[len(head):].rstrip("\n") for x in (one, two, three)) + "\n"


def test_a_kept_result_prints_the_same_bytes(tmp_path):
    # the result a derivation returns as it writes the store, and the one read back from it
    # (that a derivation without a store returns the same bytes: tests/test_store.py, the fresh
    # result relaid with and without the encoding)
    for robot in ("telegin-fig1", "puma560"):
        model = load(robot)
        first = derive(model, cache=tmp_path)
        kept = derive(model, cache=tmp_path)
        assert kept is not first
        for render in (text.render, lambda d: c_backend.render(d), latex_backend.render,
                       lambda d: numpy_backend.render(d, title="t")):
            assert render(first) == render(kept)


def test_the_collector_is_paused_and_given_back():
    import gc

    from anadyn.derivation import _collector_paused

    assert gc.isenabled()
    with _collector_paused():
        assert not gc.isenabled()
    assert gc.isenabled()
    with pytest.raises(KeyError), _collector_paused():
        raise KeyError("x")
    assert gc.isenabled()
    gc.disable()
    try:
        with _collector_paused():
            pass
        assert not gc.isenabled()        # a caller's paused collector stays paused
    finally:
        gc.enable()


def test_a_derivation_leaves_no_cycles_behind():
    # the collector is paused during a derivation: what it leaves must go by reference counts
    import gc

    model = load("telegin-fig3")
    derive(model)                        # imports and first-use caches
    gc.collect()
    gc.disable()
    try:
        derive(model)
        assert gc.collect() < 100
    finally:
        gc.enable()


def test_counts_derivations(monkeypatch, tmp_path):
    import anadyn.derivation as dv

    calls = []
    real = dv._derive
    monkeypatch.setattr(dv, "_derive", lambda *a, **k: calls.append(1) or real(*a, **k))
    model = load("telegin-fig3")
    d1 = derive(model, cache=tmp_path)
    d2 = derive(model, cache=tmp_path)
    assert len(calls) == 1 and d1.model is model and d2.model is model
    derive(model)
    assert len(calls) == 2


def test_numbers_of_a_kept_result_are_the_fresh_ones(tmp_path):
    from anadyn.numeric.evaluate import Evaluator

    model = load("alyushin-rrh")              # pi in the pitch: constants survive the store
    a, b = derive(model), (derive(model, cache=tmp_path), derive(model, cache=tmp_path))[1]
    rng = np.random.default_rng(3)
    q, dq, ddq = rng.normal(size=(3, 20, model.N))
    assert np.array_equal(Evaluator(a).tau(q, dq, ddq), Evaluator(b).tau(q, dq, ddq))


def test_repr_for_notebooks(fig3):
    html = fig3._repr_html_()
    assert "telegin-fig3" in html and "<table>" in html and "H1_1" in html
    tex = fig3._repr_latex_()
    assert tex.startswith("$$") and "H_{11}" in tex and "\\ddot q_{1}" in tex
    from latex2mathml.converter import convert

    convert(tex.strip("$"))                  # parses
    assert "telegin-fig3" in repr(fig3)


def test_the_searched_elimination_starts_from_the_greedy_one(monkeypatch):
    # below DTAU_SEARCH_BELOW bodies the search on the program of τ whose greedy eliminations
    # won is handed that program's greedy derivative, computed once; the result is the one of
    # the search run from scratch
    import anadyn.dynamics.derivatives as dv
    from anadyn.derivation.code import DTAU_SEARCH, DTAU_SEARCH_BELOW

    calls = []
    plain = dv.tau_derivatives

    def recorded(tau, search=0, greedy=None, **kw):
        out = plain(tau, search, greedy, **kw)
        calls.append((tau, search, greedy, out))
        return out

    monkeypatch.setattr(dv, "tau_derivatives", recorded)
    model = load("ur5")
    assert model.N < DTAU_SEARCH_BELOW
    derive(model)
    searches = [c for c in calls if c[1]]
    assert [c[1] for c in searches] == [DTAU_SEARCH]
    tau, _, greedy, out = searches[0]
    assert any(c[0] is tau and not c[1] and c[3] is greedy for c in calls)
    alone = plain(tau, DTAU_SEARCH)
    assert (alone.assignments, alone.outputs) == (out.assignments, out.outputs)


@pytest.mark.parametrize("seed, aligned", [(4, 0.5), (1, 1.0)])
def test_from_orders_from_bodies_on_the_orders_compared_are_those_that_won(monkeypatch, seed,
                                                                           aligned):
    # two 8-body chains of bench/elimination_study.py: ∂τ won by markowitz-fill2-reverse (seed 4,
    # oblique axes) and markowitz-fill4-reverse, H⁻¹ by markowitz (every elimination tied with
    # it) and markowitz-fill4 (seed 1, aligned axes); the derivatives compared only in
    # DTAU_ORDERS and HINV_ORDERS are those of every order
    import anadyn.dynamics.derivatives as dv
    from anadyn.derivation.code import DTAU_ORDERS, HINV_ORDERS, ORDERS_FROM
    from anadyn.symbolic.tangent import MODES
    from anadyn.verify.random_robots import random_model

    calls = []
    plain = dv.differentiate

    def recorded(prog, wrt, **kw):
        out = plain(prog, wrt, **kw)
        calls.append((prog, wrt, kw, out))
        return out

    monkeypatch.setattr(dv, "differentiate", recorded)
    model = random_model(np.random.default_rng(seed), 8, aligned_axes_prob=aligned)
    assert model.N >= ORDERS_FROM
    derive(model)
    assert sorted({(c[1], c[2]["modes"]) for c in calls}) == \
        [(("Q",), HINV_ORDERS), (("q", "dq"), DTAU_ORDERS)]
    for prog, wrt, kw, out in calls:
        every = plain(prog, wrt, **{**kw, "modes": MODES})
        assert (every.assignments, every.outputs) == (out.assignments, out.outputs), wrt


@pytest.mark.parametrize("which", ["puma560", "random-drives"])
def test_a_twin_with_the_spin_tensors_has_the_twins_programs_of_spin_free(which):
    # what standard_programs does not build again for the twin with W_j: H, G and F, the same
    # programs as the twin's; τ and h are not (that twin is a candidate for them)
    from anadyn.derivation.code import SPIN_FREE
    from anadyn.derivation.stages import recursion, with_code_parts, with_spin
    from anadyn.dynamics.functions import standard_functions
    from anadyn.dynamics.regroup import regroup
    from anadyn.symbolic.program import build
    from anadyn.verify.random_robots import random_model, with_random_drives

    rng = np.random.default_rng(3)
    model = load(which) if which == "puma560" else with_random_drives(random_model(rng, 4), rng)
    alt = with_code_parts(recursion(regroup(model), None, {}), form3=False)
    spun = with_spin(alt)
    names = ("tau", "h") + SPIN_FREE
    fs = {f.name: f for f in standard_functions(alt, names)}
    gs = {f.name: f for f in standard_functions(spun, names)}
    assert set(fs) == set(names) - ({"F"} if not model.has_friction else set())
    for name in fs:
        a, b = build(alt, fs[name]), build(spun, gs[name])
        same = (a.assignments, a.outputs, a.reads) == (b.assignments, b.outputs, b.reads)
        assert same == (name in SPIN_FREE), name


def test_hinv_is_accumulated_once_for_every_base(monkeypatch):
    # below TWIN_ONLY_FROM bodies ∂q̈ is built on several derivatives of τ: H⁻¹, the same for
    # each, is accumulated once and handed to each; each result is the one computed from scratch
    import anadyn.dynamics.derivatives as dv

    diffs, fds = [], []
    plain_diff, plain_fd = dv.differentiate, dv.fd_derivatives
    monkeypatch.setattr(dv, "differentiate",
                        lambda prog, wrt, **kw: diffs.append(wrt) or plain_diff(prog, wrt, **kw))

    def recorded(fd, dtau, ddq, modes=dv.MODES, inv=None):
        out = plain_fd(fd, dtau, ddq, modes, inv)
        fds.append((fd, dtau, ddq, inv, out))
        return out

    monkeypatch.setattr(dv, "fd_derivatives", recorded)
    derive(load("puma560"))
    assert len(fds) > 1 and diffs.count(("Q",)) == 1
    assert all(c[3] is fds[0][3] is not None for c in fds)
    for fd, dtau, ddq, _, out in fds:
        alone = plain_fd(fd, dtau, ddq)
        assert (alone.assignments, alone.outputs) == (out.assignments, out.outputs)


@pytest.mark.parametrize("name", ["puma560", "random8"])
def test_the_derivative_programs_are_weighed_once_each_and_one_alone_not(monkeypatch, name):
    # derivative_programs weighs each candidate once (weight counts all of a program's
    # operations) and a choice of one not at all (from TWIN_ONLY_FROM bodies, for a chain with
    # oblique axes: one ∂τ, one ∂q̈); what it returns is what the first of the cheapest gives
    import anadyn.derivation.code as code
    import anadyn.symbolic.program as program
    from anadyn.verify.random_robots import random_model

    plain, weighed, stage = program.weight, [], []

    def counted(p):
        # the weighing of derivative_programs itself (not that of a search, in tangent.py)
        if stage and sys._getframe(1).f_code.co_filename == code.__file__:
            weighed.append(p)
        return plain(p)

    monkeypatch.setattr(program, "weight", counted)
    derivatives = code.derivative_programs

    def recorded(*a):
        stage.append(a)
        try:
            return derivatives(*a)
        finally:
            stage.clear()

    monkeypatch.setattr(code, "derivative_programs", recorded)
    model = load(name) if name == "puma560" else \
        random_model(np.random.default_rng(2026), 8, name="random-8")
    dyn = derive(model)
    assert len({id(p) for p in weighed}) == len(weighed)
    if model.N >= code.TWIN_ONLY_FROM:
        assert weighed == []
    else:
        assert len(weighed) >= 3
    dtau, dfd = dyn.program("tau_derivatives"), dyn.program("fd_derivatives")
    assert all(plain(dtau) <= plain(p) for p in weighed if p.name == "tau_derivatives")
    assert all(plain(dfd) <= plain(p) for p in weighed if p.name == "fd_derivatives")


def test_the_closure_cost_counts_each_needed_definition_once():
    """``_closure_cost`` (one walk, the definitions' reads kept between calls) is the cost of
    the expression plus that of every non-parameter definition of its closure
    (``Defs.closure``), repeated calls with one memo included."""
    from anadyn.derivation.stages import _closure_cost
    from anadyn.symbolic.defs import PARAM
    from anadyn.symbolic.ops import cost
    from tests.conftest import derived

    skipped = 0
    for robot in ("puma560", "telegin-fig2"):
        dyn = derived(robot)
        exprs = [x for row in dyn.H_rows for x in row] + list(dyn.form2.G) + list(dyn.h_quasi)
        memo: dict = {}
        for e in exprs + exprs:
            need = dyn.defs.closure([e])
            want = cost(e) + sum(cost(d.expr) for d in need if d.level > PARAM)
            assert _closure_cost(dyn.defs, e, memo) == want == _closure_cost(dyn.defs, e, {}), e
            skipped += sum(1 for d in need if d.level == PARAM and cost(d.expr) > 0)
    assert skipped > 0


@pytest.fixture(scope="module")
def aside_chain():
    """A random 8-body chain with oblique axes, derived with ASIDE_FROM = 8 in one process and
    with a second one: (the model, {jobs: (the result, its bytes)})."""
    import anadyn.derivation as derivation
    from anadyn.verify.random_robots import random_model

    mp = pytest.MonkeyPatch()
    mp.setattr(derivation, "ASIDE_FROM", derivation.code.TWIN_ONLY_FROM)
    model = random_model(np.random.default_rng(2026), 8, name="random-8")
    out = {}
    try:
        mp.setenv("ANADYN_DERIVE_JOBS", "1")
        out[1] = derivation._derive(model)
        mp.setenv("ANADYN_DERIVE_JOBS", "2")
        # the second process must compute them: the parent's own way is made to fail
        mp.setattr(derivation, "_twin_form3_programs",
                   lambda m: pytest.fail("form 3 computed in the parent"))
        out[2] = derivation._derive(model)
    finally:
        mp.undo()
    return model, out


def test_from_aside_from_bodies_on_either_process_gives_the_same_bytes(aside_chain):
    # the programs of form 3 are twin_form3's, a pure function of the model: the same result,
    # byte for byte, whether the second process computed them or this one did
    from anadyn.dynamics.regroup import has_oblique_axes

    model, out = aside_chain
    assert has_oblique_axes(model)
    assert out[1][1] is not None and out[1][1] == out[2][1]
    names = [p.name for p in out[2][0].programs]
    assert {"h3", "gyro", "C", "tau_derivatives"} <= set(names)
    assert all(p is not None for p in out[2][0].programs)


def test_the_programs_of_the_second_process_are_right(aside_chain):
    # h₃, the gyroscopic forces and C from the twin of the other process against the reference
    # recursion (h₃), zero power, Ḣ − 2C skew
    from anadyn.verify.checks import numeric_checks

    model, out = aside_chain
    dyn = out[2][0]
    checks = {c.name: c for c in numeric_checks(dyn, n_states=12, pinocchio=False)}
    for name in ("h (form 3) = reference", "gyroscopic power zero", "Hdot - 2C skew",
                 "tau = reference RNEA", "H = reference"):
        assert checks[name].ok, (name, checks[name].error)


def test_a_second_process_only_from_aside_from_bodies_on_and_for_a_model_the_codec_carries(
        monkeypatch):
    import anadyn.derivation as derivation
    import anadyn.store as store
    from anadyn.verify.random_robots import random_model

    monkeypatch.setenv("ANADYN_DERIVE_JOBS", "1")       # no child: only the decision is tested
    rng = np.random.default_rng(3)
    small = random_model(rng, derivation.ASIDE_FROM - 1, name="small")
    large = random_model(rng, derivation.ASIDE_FROM, name="large")
    assert derivation._aside(small) is None
    a = derivation._aside(large)
    assert a is not None and not a.started and store.model_from_bytes(a.payload) is not None
    assert store.model_key(store.model_from_bytes(a.payload)) == store.model_key(large)
    for error in (ValueError, TypeError):
        def refused(model, error=error):
            raise error("cannot carry it")
        monkeypatch.setattr(store, "model_bytes", refused)
        assert derivation._aside(large) is None
