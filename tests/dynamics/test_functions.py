"""The unrolled LDLᵀ solve behind every backend's ``fd``: H x = b for any right-hand side, no
entries of L for structural zeros that no fill-in reaches, pivots D with Π D_j = det H."""
import numpy as np
import symengine as se

from anadyn.dynamics.functions import ldlt_solve


def _evaluate(solve, values):
    """x and D of ``solve`` at numeric ``values`` ({symbol: float}), assignment by assignment."""
    env = dict(values)
    for s, e in solve.assignments:
        env[s] = float(se.sympify(e).xreplace(env))
    num = lambda e: float(se.sympify(e).xreplace(env))     # noqa: E731
    return np.array([num(x) for x in solve.x]), np.array([num(d) for d in solve.D])


def _symbolic(pattern):
    """A symmetric H of symbols h_ij where ``pattern`` is True, zero elsewhere."""
    n = len(pattern)
    return [[se.Symbol(f"h{min(i, j)}{max(i, j)}") if pattern[i][j] else se.Integer(0)
             for j in range(n)] for i in range(n)]


def _spd(rng, pattern):
    n = len(pattern)
    while True:
        M = rng.normal(size=(n, n))
        H = (M + M.T) * np.array(pattern) + n * np.eye(n)
        if np.linalg.eigvalsh(H).min() > 0.1:
            return H


def _check(pattern, seed):
    rng = np.random.default_rng(seed)
    n = len(pattern)
    Hs = _symbolic(pattern)
    bs = [se.Symbol(f"b{i}") for i in range(n)]
    solve = ldlt_solve(Hs, bs, "t_")
    H, b = _spd(rng, pattern), rng.normal(size=n)
    values = {bs[i]: b[i] for i in range(n)}
    values.update({Hs[i][j]: H[i, j] for i in range(n) for j in range(n) if pattern[i][j]})
    x, D = _evaluate(solve, values)
    assert np.allclose(x, np.linalg.solve(H, b), rtol=1e-12, atol=1e-12)
    assert np.isclose(np.prod(D), np.linalg.det(H), rtol=1e-12)
    return {str(s) for s, _ in solve.assignments}


def test_skips_structural_zeros():
    names = _check([[1, 0, 0], [0, 1, 1], [0, 1, 1]], 0)
    assert "t_L2_1" not in names and "t_L3_1" not in names      # zeros with no fill-in
    assert "t_L3_2" in names
    assert not any(n.startswith("t_L1_") for n in names)        # only i > j


def test_keeps_fill_in():
    # H_32 = 0, but L_32 = −L_31 L_21 D_1 / D_2 ≠ 0 (fill-in through the first column)
    names = _check([[1, 1, 1], [1, 1, 0], [1, 0, 1]], 1)
    assert "t_L3_2" in names


def test_dense_any_right_hand_side():
    for seed in range(3):
        names = _check([[1] * 5 for _ in range(5)], seed)
        assert sum(n.startswith("t_L") for n in names) == 10
