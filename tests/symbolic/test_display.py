"""The paper's notation for people: parameter sums named, products of sines written as cosines."""
import symengine as se

from anadyn.symbolic.display import Display, text_of

S = se.Symbol
s3, c3, s5, c5 = S("s3"), S("c3"), S("s5"), S("c5")
dq3, dq5 = S("dq3"), S("dq5")
PARAMS = [S(n) for n in ("I5y", "I6y", "I5z", "I6z", "mc5", "mc6", "mo5", "mo6", "g")]
# x_5^z = -s3 c5, y_5^z = s3 s5 (Telegin 2022, Example 1)
MONO = [(S("x5z"), -1, {s3: 1, c5: 1}), (S("y5z"), 1, {s3: 1, s5: 1})]


def display():
    return Display([(s3, c3), (s5, c5)], MONO, PARAMS, [dq3, dq5],
                   {se.expand(S("mo5") + S("mo6")): S("m5")})


def test_parameter_sums_get_the_papers_names():
    d = display()
    assert d(S("I5y") + S("I6y")) == S("I56y")
    assert d(S("I5z") - S("I5y") + S("I6z") - S("I6y")) == S("I56a")
    assert d(S("mc5") / 2 + S("mc6") / 2) == S("mc56") / 2          # a common factor out
    assert d(S("g") * S("mo5") + S("g") * S("mo6")) == S("g") * S("m5")


def test_products_of_sines_and_cosines_become_direction_cosines():
    d = display()
    e = (S("mc5") + S("mc6")) * s3 * c5 * dq3 ** 2
    assert d(e) == -S("mc56") * S("x5z") * dq3 ** 2
    # s² + c² = 1 first, then grouped by the velocity monomials
    e = S("I5y") * (s5 ** 2 + c5 ** 2) * dq5 + S("I6y") * dq5 + s3 * s5 * S("mc5") * dq3
    assert se.expand(d(e) - (S("I56y") * dq5 + S("mc5") * S("y5z") * dq3)) == 0
    # the normal form keeps each c_j to degree ≤ 1: c5² → 1 − s5²
    assert se.expand(d(S("I5y") * c5 ** 2) - (S("I5y") - S("I5y") * s5 ** 2)) == 0
    assert text_of(s5 ** 2 * dq3) in ("s5^2*dq3", "dq3*s5^2")
