"""The CasADi backend: its functions against Pinocchio, against the NumPy module (DM numbers),
CasADi's own derivatives against finite differences and the closed form (∂τ/∂q̈ = H), the
golden file and the worked example of docs/casadi_trajectory.md."""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

from anadyn.codegen import casadi_backend, framework
from anadyn.codegen.numpy_backend import load_module
from tests.codegen.framework_cases import (CASES, case, close, has_joint_types, numpy_module,
                                           p_vector, pinocchio, states, tau_jacobians,
                                           wide_expected, wide_program)
from tests.conftest import check_golden, derived

ca = pytest.importorskip("casadi")
GOLDEN = Path(__file__).parent / "golden"
ROOT = Path(__file__).resolve().parents[2]


def module(dyn, p_default=None):
    return load_module(casadi_backend.render(dyn, title="t", p_default=p_default),
                       "anadyn_casadi_test")


def call(f, *args):
    """A casadi.Function evaluated with numbers: the result as an array of f's output shape."""
    out = f(*args)
    return np.array(out, dtype=float) if out.shape[1] > 1 else np.array(out, float).ravel()


def test_golden():
    dyn = derived("alyushin-rrh")
    vals = dyn.model.parameter_values()
    src = casadi_backend.render(dyn, title=dyn.model.title,
                                p_default=[vals[str(s)] for s in dyn.params])
    assert src == casadi_backend.render(dyn, title=dyn.model.title,
                                        p_default=[vals[str(s)] for s in dyn.params])
    check_golden(GOLDEN / "anadyn_alyushin_rrh_casadi.py.txt", src)


def test_the_random_robot_has_screw_and_prismatic_pairs():
    assert has_joint_types(case("random-hph")[0], "helical", "prismatic")


@pytest.mark.parametrize("name", CASES)
def test_against_pinocchio(name):
    pytest.importorskip("pinocchio")
    dyn, vals = case(name)
    mod = module(dyn)
    p = [p_vector(dyn, vals)] if dyn.params else []
    for q, dq, ddq in states(dyn.N, 3, seed=1):
        ref = pinocchio(dyn, vals, q, dq, ddq)
        assert close(call(mod.tau, q, dq, ddq, *p), ref["tau"])
        assert close(call(mod.H, q, *p), ref["H"])
        assert close(call(mod.h, q, dq, *p), ref["h"])
        assert close(call(mod.G, q, *p), ref["G"])
        assert close(call(mod.fd, q, dq, ddq, *p), ref["fd"])


@pytest.mark.parametrize("name", ["puma560", "alyushin-rrh"])
def test_every_function_equals_the_numpy_module(name):
    """DM numbers through every emitted program (fk and jacobian too where the derivation has
    them) equal the NumPy module to 1e-12; the PUMA 560 with its drives covers sign(q̇) of the
    Coulomb friction, one joint at rest (sign 0)."""
    dyn = derived(name)
    pd = p_vector(dyn, dyn.model.parameter_values()) if dyn.params else None
    mod, num = module(dyn, pd), numpy_module(dyn, pd)
    progs = framework.select(dyn)
    assert [p.name for p in progs][:5] == ["tau", "H", "h", "G", "fd"]
    for q, dq, ddq in states(dyn.N, 3, seed=2):
        dq[1] = 0.0
        x = dict(q=q, dq=dq, ddq=ddq, Q=ddq)
        for prog in progs:
            f = getattr(mod, prog.name)
            args = [x[a] for a in prog.inputs]
            assert f.name_in() == list(prog.inputs) + (["p"] if pd else [])
            want = getattr(num, prog.name)(*args)
            got = call(f, *args, *([pd] if pd else []))
            assert close(got, want, 1e-12), prog.name


def test_parameters_are_the_last_input_and_p_default_is_exported():
    dyn, vals = case("telegin-fig3")
    mod = module(dyn, p_vector(dyn, dyn.model.parameter_values()))
    assert mod.PARAMS == tuple(str(s) for s in dyn.params)
    assert len(mod.P_DEFAULT) == len(mod.PARAMS)
    assert mod.tau.name_in() == ["q", "dq", "ddq", "p"] and mod.fd.name_out() == ["ddq"]
    assert mod.H.size_out(0) == (dyn.N, dyn.N) and mod.tau.size_out(0) == (dyn.N, 1)
    rigid = module(case("puma560-rigid")[0], None)
    assert rigid.tau.name_in() == ["q", "dq", "ddq"] and not hasattr(rigid, "P_DEFAULT")


def test_a_non_square_matrix_keeps_its_rows_and_columns():
    dyn = derived("telegin-fig3")
    src = casadi_backend.render(dyn, [wide_program(dyn), "G"], title="t")
    mod = load_module(src, "wide")
    q = np.array([0.3, -0.7, 1.1, 0.2])
    assert mod.wide.size_out(0) == (2, 4) and mod.wide.name_in() == ["q", "p"]
    assert close(call(mod.wide, q, [0.0] * len(dyn.params)), wide_expected(q), 1e-15)
    assert not hasattr(mod, "tau")


@pytest.mark.parametrize("name", ["puma560", "telegin-fig3", "random-hph"])
def test_casadi_derivatives(name):
    """CasADi's jacobian of the generated τ: ∂τ/∂q, ∂τ/∂q̇ equal anadyn's closed-form
    derivatives (1e-11 relative), ∂τ/∂q̈ equals the generated H (closed form, 1e-12)."""
    dyn, vals = (derived(name), None) if name == "puma560" else case(name)
    vals = dyn.model.parameter_values() if vals is None and dyn.params else vals
    p = p_vector(dyn, vals) if dyn.params else []
    mod, num = module(dyn), numpy_module(dyn)
    N = dyn.N
    q, dq, ddq = (ca.SX.sym(n, N) for n in ("q", "dq", "ddq"))
    P = [ca.SX.sym("p", len(p))] if p else []
    tau = mod.tau(q, dq, ddq, *P)
    J = ca.Function("J", [q, dq, ddq, *P],
                    [ca.jacobian(tau, q), ca.jacobian(tau, dq), ca.jacobian(tau, ddq)])
    for x in states(N, 2, seed=4):
        Jq, Jdq, Jddq = (np.array(m) for m in J(*x, *([p] if p else [])))
        Fq, Fdq = tau_jacobians(dyn, num, *x, p)
        assert close(Jq, Fq, 1e-11) and close(Jdq, Fdq, 1e-11)
        assert close(Jddq, call(mod.H, x[0], *([p] if p else [])), 1e-12)


def test_the_module_needs_only_casadi(monkeypatch):
    import sys

    src = casadi_backend.render(derived("telegin-fig3"), title="t")
    monkeypatch.setitem(sys.modules, "anadyn", None)       # import anadyn would fail
    mod = load_module(src, "standalone")
    assert [ln for ln in src.splitlines() if ln.startswith(("import", "from"))] == \
        ["import casadi as ca"]
    assert isinstance(mod.tau, ca.Function)


def _example():
    spec = importlib.util.spec_from_file_location("casadi_trajectory",
                                                  ROOT / "docs" / "casadi_trajectory.py")
    ex = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ex)
    return ex


def test_worked_example_reaches_the_goal():
    """docs/casadi_trajectory.py with M = 20 single RK4 steps: Ipopt converges; the NumPy module's
    fd through the same RK4 steps reproduces the optimiser's states (the shooting constraints hold,
    evaluated independently of CasADi); DOP853 on the optimal torques ends at rest at q1 within
    the discretisation error; the limits hold."""
    ex = _example()
    dyn = derived("panda")
    model = dyn.model
    limits = [b.joint.limits for b in model.bodies]
    mod, num = module(dyn), numpy_module(dyn)
    r = ex.solve(mod, ex.Q0, ex.Q1, limits, M=20, substeps=1)
    assert r["status"] == "Solve_Succeeded" and r["cost"] > 0
    N, dt = dyn.N, r["dt"]

    def f(x, u):
        return np.concatenate([x[N:], num.fd(x[:N], x[N:], u)])

    x = r["x"][0]
    assert close(x, np.concatenate([ex.Q0, np.zeros(N)]), 1e-8)
    for k, u in enumerate(r["tau"]):
        k1 = f(x, u)
        k2 = f(x + dt / 2 * k1, u)
        k3 = f(x + dt / 2 * k2, u)
        k4 = f(x + dt * k3, u)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        assert close(x, r["x"][k + 1], 1e-7)
    assert close(x, np.concatenate([ex.Q1, np.zeros(N)]), 1e-7)
    q, dq = ex.simulate(num.fd, ex.Q0, r["tau"], dt)
    assert np.abs(q - ex.Q1).max() < 1e-2 and np.abs(dq).max() < 5e-2
    lo, hi, dqmax = (np.array(v) for v in zip(*limits))
    qs, dqs = r["x"][:, :N], r["x"][:, N:]
    assert (qs >= lo - 1e-6).all() and (qs <= hi + 1e-6).all()
    assert (np.abs(dqs) <= dqmax + 1e-6).all()


def test_a_program_of_several_outputs_returns_them_by_name():
    """The closed-form derivatives and fk_jacobian, asked for by name, are Functions of one
    output per part (∂τ/∂q, ∂τ/∂q̇; ∂q̈/∂q, ∂q̈/∂q̇, H⁻¹; T, J), each equal to the NumPy
    module's (1e-12), in its shape."""
    dyn = derived("puma560")
    names = ["tau_derivatives", "fd_derivatives", "fk_jacobian"]
    mod = load_module(casadi_backend.render(dyn, names, title="t"), "parts")
    num = numpy_module(dyn)
    q, dq, ddq = states(dyn.N, 1, seed=3)[0]
    for name in names:
        prog, f = dyn.program(name), getattr(mod, name)
        args = [dict(q=q, dq=dq, ddq=ddq, Q=ddq)[a] for a in prog.inputs]
        assert f.name_out() == [pname for pname, _ in prog.parts]
        got = f(*args)
        for k, ((_, shape), want) in enumerate(zip(prog.parts, getattr(num, name)(*args))):
            assert f.size_out(k) == tuple(shape)
            assert close(np.array(got[k], dtype=float), want, 1e-12), (name, k)
