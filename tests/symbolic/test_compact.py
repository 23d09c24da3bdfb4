"""Naming of parameter sums in the paper's notation, and the trigonometric simplifier."""
import symengine as se

from anadyn.symbolic.compact import paper_name
from anadyn.symbolic.trig import simplify

S = se.Symbol


def test_paper_names():
    assert paper_name(S("I3y") + S("I4y") + S("I5y") + S("I6y")) == "I36y"
    assert paper_name(S("I5z") + S("I6z") - S("I5y") - S("I6y")) == "I56a"
    assert paper_name(S("I2x") - S("I2z")) == "I2b"
    assert paper_name(S("mc5") + S("mc6")) == "mc56"
    assert paper_name(S("I3y") + S("I5y")) is None          # not a consecutive range
    assert paper_name(S("I3y") + S("mc4")) is None


def test_simplify_uses_pythagoras_and_groups_parameters():
    s5, c5 = S("s5"), S("c5")
    Iy, Iz = S("I5y"), S("I5z")
    slow = lambda x: str(x).startswith("I")  # noqa: E731
    e = simplify(Iz * s5 ** 2 + Iy * c5 ** 2, [(s5, c5)], slow)
    assert se.expand(e - (Iy + (Iz - Iy) * s5 ** 2)) == 0
    assert simplify(Iz * s5 ** 2 + Iz * c5 ** 2, [(s5, c5)], slow) == Iz


def test_angle_sums_fold_exactly():
    """s2 c3 + c2 s3 → s23 and c2 c3 − s2 s3 → c23, with a common cofactor; nothing else."""
    from anadyn.symbolic.compact import _fold_sum

    s2, c2, s3, c3, s23, c23, a, b = (S(n) for n in "s2 c2 s3 c3 s23 c23 a b".split())
    e = se.expand(a * (s2 * c3 + c2 * s3) + 2 * b * (c2 * c3 - s2 * s3) + a * s2 * s3)
    out = _fold_sum(e, s2, c2, s3, c3, s23, c23)
    assert se.expand(out - (a * s23 + 2 * b * c23 + a * s2 * s3)) == 0
    assert _fold_sum(se.expand(a * s2 * c3 + b * c2 * s3), s2, c2, s3, c3, s23, c23) is None


def test_parallel_axes_printed_with_angle_sums():
    from tests.conftest import derived

    dyn = derived("ur5")
    names = {str(x) for row in dyn.H for e in row for x in se.sympify(e).free_symbols}
    assert "s23" in names or "s234" in names


def test_the_written_out_size_is_exact_up_to_the_bound():
    """``Compactor.size`` (memoised per symbol, stopping above ``max_size``) is the operations
    of the expression and, recursively, of each definition it reads that is not kept — exactly
    where that is at most ``max_size``, and some number above it otherwise — for bounds that
    stop it often and never."""
    from anadyn.derivation.stages import CONFIG_ATOMS
    from anadyn.symbolic.compact import Compactor
    from anadyn.symbolic.ops import cost
    from tests.conftest import derived

    dyn = derived("stanford")
    exprs = [x for row in dyn.H_rows for x in row] + list(dyn.h_quasi)
    exprs += [d.expr for d in dyn.defs][-200:]

    def written(comp, e):
        return cost(e) + sum(written(comp, comp.defs.get(s).expr) for s in e.free_symbols
                             if not comp._kept(s))

    outcomes = set()
    for bound in (40, 300, 10 ** 9):
        comp = Compactor(dyn.defs, dyn.frames.pairs, CONFIG_ATOMS, max_size=bound)
        for e in exprs + exprs[::-1]:
            want, got = written(comp, e), comp.size(e)
            assert got == want if want <= bound else got > bound, e
            outcomes.add(want <= bound)
    assert outcomes == {True, False}
