"""Reading the paper's notation: tokens and their keys, nothing evaluated."""
import pytest

from anadyn.audit.tokens import canonical, translate


def test_tokens_and_keys():
    text, toks = translate(r"a*x_{51}^{z}*\dot q_3^2 + \omega_5^{x2} - s5^2")
    assert "**2" in text and len(toks) == 5
    assert {t.key for t in toks.values()} == {"a", "x51z", "dq3", "omega5x", "s5"}
    assert [t.power for t in toks.values() if t.key == "omega5x"] == [2]


def test_latex_operators_and_dotted_quasi_velocities():
    text, toks = translate(r"\left[I_5^a \cdot \dot{\omega}_5^x\right] \times ω_6^y")
    assert [t.key for t in toks.values()] == ["I5a", "domega5x", "omega6y"]
    assert text.count("*") == 2 and "(" in text and ")" in text


@pytest.mark.parametrize("name,key", [("m_{q4}", "mq4"), ("I_{24}^a", "I24a"), ("x_5^z", "x5z"),
                                      ("H_33", "H33"), ("mc5", "mc5")])
def test_canonical(name, key):
    assert canonical(name) == key


@pytest.mark.parametrize("text", [r"\frac{1}{2}", r"\dot x_3", "x_{5 + 1", "x_ + 1"])
def test_unreadable_text(text):
    with pytest.raises(ValueError):
        translate(text)
