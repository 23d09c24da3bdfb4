"""The JAX backend: its functions against Pinocchio and the NumPy module; jit and vmap equal
plain calls; jax.jacobian of τ against finite differences of the NumPy closed form and against
the closed form ∂τ/∂q̈ = H; jax.grad of the kinetic energy equals H q̇; the golden file."""
from pathlib import Path

import numpy as np
import pytest

from anadyn.codegen import framework, jax_backend
from anadyn.codegen.numpy_backend import load_module
from tests.codegen.framework_cases import (CASES, case, close, numpy_module, p_vector, pinocchio,
                                           states, tau_jacobians, wide_expected, wide_program)
from tests.conftest import check_golden, derived

jax = pytest.importorskip("jax")
GOLDEN = Path(__file__).parent / "golden"


def module(dyn, p_default=None):
    return load_module(jax_backend.render(dyn, title="t", p_default=p_default),
                       "anadyn_jax_test")


def test_golden():
    dyn = derived("alyushin-rrh")
    vals = dyn.model.parameter_values()
    pd = [vals[str(s)] for s in dyn.params]
    src = jax_backend.render(dyn, title=dyn.model.title, p_default=pd)
    assert src == jax_backend.render(dyn, title=dyn.model.title, p_default=pd)
    check_golden(GOLDEN / "anadyn_alyushin_rrh_jax.py.txt", src)


@pytest.mark.parametrize("name", CASES)
def test_against_pinocchio(name):
    pytest.importorskip("pinocchio")
    dyn, vals = case(name)
    mod = module(dyn)
    p = [np.array(p_vector(dyn, vals))] if dyn.params else []
    for q, dq, ddq in states(dyn.N, 3, seed=1):
        ref = pinocchio(dyn, vals, q, dq, ddq)
        tau = mod.tau(q, dq, ddq, *p)
        assert tau.dtype == np.float64 and close(tau, ref["tau"])
        assert close(mod.H(q, *p), ref["H"])
        assert close(mod.h(q, dq, *p), ref["h"])
        assert close(mod.G(q, *p), ref["G"])
        assert close(mod.fd(q, dq, ddq, *p), ref["fd"])


@pytest.mark.parametrize("name", ["puma560", "alyushin-rrh"])
def test_jit_and_vmap_equal_the_numpy_module(name):
    """Every emitted program (fk and jacobian too where the derivation has them), jitted, equals
    the NumPy module to 1e-12 (the PUMA's friction with one joint at rest: sign 0); vmap over a
    batch equals the loop; p defaults to P_DEFAULT."""
    dyn = derived(name)
    pd = p_vector(dyn, dyn.model.parameter_values()) if dyn.params else None
    mod, num = module(dyn, pd), numpy_module(dyn, pd)
    batch = states(dyn.N, 5, seed=2)
    for s in batch:
        s[1][1] = 0.0
    for prog in framework.select(dyn):
        f = getattr(mod, prog.name)
        cols = [np.array([dict(q=q, dq=dq, ddq=ddq, Q=ddq)[a] for q, dq, ddq in batch])
                for a in prog.inputs]
        jf = jax.jit(f)
        loop = np.array([jf(*args) for args in zip(*cols)])
        assert close(loop, num.__dict__[prog.name](*cols), 1e-12), prog.name
        assert close(f(*[c[0] for c in cols]), loop[0], 1e-13)          # not jitted
        assert close(jax.jit(jax.vmap(f))(*cols), loop, 1e-13), prog.name


def test_parameters_are_an_argument():
    dyn, vals = case("telegin-fig3")
    defaults = p_vector(dyn, dyn.model.parameter_values())
    mod = module(dyn, defaults)
    assert mod.PARAMS == tuple(str(s) for s in dyn.params) and mod.P_DEFAULT == tuple(defaults)
    q, dq, ddq = states(dyn.N, 1, seed=5)[0]
    assert close(mod.tau(q, dq, ddq), mod.tau(q, dq, ddq, np.array(defaults)), 1e-15)
    other = mod.tau(q, dq, ddq, np.array(p_vector(dyn, vals)))
    assert not close(other, mod.tau(q, dq, ddq), 1e-6)
    # vmap over parameter vectors (identification, ensembles)
    P = np.array([p_vector(dyn, vals), defaults])
    assert close(jax.vmap(mod.tau, in_axes=(None, None, None, 0))(q, dq, ddq, P),
                 np.array([other, mod.tau(q, dq, ddq)]), 1e-13)
    without = module(dyn, None)           # no defaults: p is required
    with pytest.raises(TypeError):
        without.tau(q, dq, ddq)
    rigid = module(case("puma560-rigid")[0])
    assert not hasattr(rigid, "P_DEFAULT") and rigid.PARAMS == ()


def test_a_non_square_matrix_keeps_its_rows_and_columns():
    dyn = derived("telegin-fig3")
    mod = load_module(jax_backend.render(dyn, [wide_program(dyn), "G"], title="t"), "wide")
    q = np.array([0.3, -0.7, 1.1, 0.2])
    assert close(mod.wide(q, np.zeros(len(dyn.params))), wide_expected(q), 1e-15)
    assert close(jax.vmap(mod.wide, in_axes=(0, None))(np.array([q, 2 * q]),
                                                       np.zeros(len(dyn.params))),
                 np.array([wide_expected(q), wide_expected(2 * q)]), 1e-15)
    assert not hasattr(mod, "tau")


@pytest.mark.parametrize("name", ["puma560", "telegin-fig3", "random-hph"])
def test_jax_jacobian(name):
    """jax.jacobian(tau, argnums=0/1) equals anadyn's closed-form derivatives (1e-11
    relative); argnums=2 equals the generated H (∂τ/∂q̈ = H, 1e-12); jax.grad of
    T = ½ q̇ᵀ H(q) q̇ with respect to q̇ equals H q̇."""
    dyn, vals = (derived(name), None) if name == "puma560" else case(name)
    vals = dyn.model.parameter_values() if vals is None and dyn.params else vals
    p = [np.array(p_vector(dyn, vals))] if dyn.params else []
    mod, num = module(dyn), numpy_module(dyn)
    jac = jax.jit(jax.jacobian(mod.tau, argnums=(0, 1, 2)))
    fwd = jax.jit(jax.jacfwd(mod.tau, argnums=(0, 1, 2)))
    T = jax.grad(lambda q, dq: 0.5 * dq @ mod.H(q, *p) @ dq, argnums=1)
    for x in states(dyn.N, 2, seed=4):
        Jq, Jdq, Jddq = jac(*x, *p)
        Fq, Fdq = tau_jacobians(dyn, num, *x, *(p or [[]]))
        assert close(Jq, Fq, 1e-11) and close(Jdq, Fdq, 1e-11)
        H = mod.H(x[0], *p)
        assert close(Jddq, H, 1e-12)
        assert all(close(a, b, 1e-12) for a, b in zip(fwd(*x, *p), (Jq, Jdq, Jddq)))
        assert close(T(x[0], x[1]), H @ x[1], 1e-12)


def test_second_derivatives_through_the_reads():
    """jax.hessian of w·τ(q, q̇, q̈) with respect to q (forward over reverse, through the
    custom JVP of the reads) equals central differences of jax.grad, 1e-6 relative."""
    dyn = derived("puma560")
    mod = module(dyn)
    q, dq, ddq = states(dyn.N, 1, seed=7)[0]
    w = np.linspace(0.5, 1.5, dyn.N)

    def f(x):
        return w @ mod.tau(x, dq, ddq)

    hess, grad = jax.jit(jax.hessian(f)), jax.jit(jax.grad(f))
    eps = 1e-5
    fd = np.array([(grad(q + eps * e) - grad(q - eps * e)) / (2 * eps) for e in np.eye(dyn.N)])
    assert close(hess(q), fd, 1e-6) and close(hess(q), hess(q).T, 1e-12)


def test_the_module_needs_only_jax_and_enables_64_bit(monkeypatch):
    import sys

    dyn = derived("telegin-fig3")
    src = jax_backend.render(dyn, title="t",
                             p_default=p_vector(dyn, dyn.model.parameter_values()))
    assert 'jax.config.update("jax_enable_x64", True)' in src
    monkeypatch.setitem(sys.modules, "anadyn", None)
    mod = load_module(src, "standalone")
    assert [ln for ln in src.splitlines() if ln.startswith(("import", "from"))] == \
        ["import jax", "import jax.numpy as jnp"]
    assert jax.config.jax_enable_x64 and mod.G(np.zeros(4)).dtype == np.float64


def test_outputs_are_selected_into_place_not_concatenated():
    """Every function, its jacrev and its jacfwd, under jit(vmap(...)), lower without a
    concatenate or a pad (XLA:CPU's fusion emitters evaluate the shared graph again for each
    operand of a fused concatenate: 10.6 µs against 34 ns per state for the Panda's τ, and
    37 µs against 1.0 µs for its jacrev, where the slices' transposes were pads);
    ``_assemble`` leaves a non-finite element where it is, literal zeros as zeros, and lays
    the values out row-major."""
    dyn = derived("puma560")
    mod = module(dyn)
    for prog in framework.select(dyn):
        cols = [np.zeros((3, dyn.N)) for _ in prog.inputs]
        f = getattr(mod, prog.name)
        argnums = tuple(range(len(prog.inputs)))
        for g in (f, jax.jacrev(f, argnums), jax.jacfwd(f, argnums)):
            hlo = jax.jit(jax.vmap(g)).lower(*cols).as_text()
            assert "concatenate" not in hlo and "stablehlo.pad" not in hlo, prog.name
    out = np.asarray(mod._assemble((2, 3), [np.inf, 1.0, 0.0, -2.0, np.nan, 0.0]))
    assert out.shape == (2, 3) and out[0, 0] == np.inf and np.isnan(out[1, 1])
    assert list(out[0, 1:]) == [1.0, 0.0] and out[1, 0] == -2.0 and out[1, 2] == 0.0


def test_a_program_of_several_outputs_returns_a_tuple():
    """The closed-form derivatives and fk_jacobian, asked for by name, return one array per
    part, each equal to the NumPy module's (1e-12), under jit(vmap) too."""
    dyn = derived("puma560")
    names = ["tau_derivatives", "fd_derivatives", "fk_jacobian"]
    mod = load_module(jax_backend.render(dyn, names, title="t"), "parts")
    num = numpy_module(dyn)
    batch = states(dyn.N, 3, seed=3)
    for name in names:
        prog = dyn.program(name)
        cols = [np.array([dict(q=q, dq=dq, ddq=ddq, Q=ddq)[a] for q, dq, ddq in batch])
                for a in prog.inputs]
        want = getattr(num, name)(*cols)
        one = getattr(mod, name)(*[c[0] for c in cols])
        many = jax.jit(jax.vmap(getattr(mod, name)))(*cols)
        assert isinstance(one, tuple) and len(one) == len(prog.parts) == len(want)
        for (_, shape), a, b, w in zip(prog.parts, one, many, want):
            assert a.shape == tuple(shape) and close(a, w[0], 1e-12), name
            assert close(b, w, 1e-12), name
