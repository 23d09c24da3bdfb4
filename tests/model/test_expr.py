"""The safe expression parser: what it accepts, what it refuses, and that it never runs code."""
from __future__ import annotations

import inspect
import re
import os
import subprocess
import time

import pytest
import symengine as se
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from anadyn.errors import InputError
import anadyn.model.expr as expr_module
from anadyn.model.expr import MAX_LENGTH, check_name, parse_expr

x, l1, m4, l4, g = se.symbols("x l1 m4 l4 g")
WHERE = {"source": "arm.yaml", "body": 3, "body_name": "elbow", "field": "inertia.xy"}


@pytest.mark.parametrize("value, expected", [
    (3, se.Integer(3)),
    (-7, se.Integer(-7)),
    (0.1, se.Rational(1, 10)),
    (2.5, se.Rational(5, 2)),
    (1e-3, se.Rational(1, 1000)),
    ("0.1", se.Rational(1, 10)),
    ("1e-3", se.Rational(1, 1000)),
    ("2*l1", 2 * l1),
    ("m4*l4**2/12", m4 * l4 ** 2 / 12),
    ("pi/2", se.pi / 2),
    ("-x", -x),
    ("+x", x),
    ("--x", x),
    ("(x + 1) * (x - 1)", (x + 1) * (x - 1)),
    ("2**-2", se.Rational(1, 4)),
    ("2**0.5", se.sqrt(2)),
    ("sqrt(2)/2", se.sqrt(2) / 2),
    ("sin(pi/6)", se.Rational(1, 2)),
    ("cos(x)**2 + sin(x)**2", se.cos(x) ** 2 + se.sin(x) ** 2),
    ("  g  ", g),
    ("1_000", se.Integer(1000)),
])
def test_accepts(value, expected):
    got = parse_expr(value, where=WHERE)
    assert isinstance(got, se.Basic)
    assert se.expand(got - expected) == 0


def test_numbers_are_exact():
    assert parse_expr(0.1) + parse_expr(0.2) == se.Rational(3, 10)
    assert parse_expr("0.1 + 0.2") == se.Rational(3, 10)
    assert isinstance(parse_expr(5), se.Integer)
    assert str(parse_expr("1.25*m")) == str(parse_expr("5/4*m"))


def test_names_are_symbols():
    e = parse_expr("a*b_2 + Izz")
    assert {str(s) for s in e.free_symbols} == {"a", "b_2", "Izz"}
    assert parse_expr("pi").free_symbols == set()


@pytest.mark.parametrize("text, words", [
    ("__import__('os').system('echo pwned')", ["call", "not allowed"]),
    ("x.real", ["attribute access"]),
    ("x[0]", ["subscript"]),
    ("lambda: 1", ["lambda"]),
    ("open('f')", ["call of 'open'"]),
    ("exp(1)", ["call of 'exp'"]),
    ("sqrt(x, 2)", ["2 arguments"]),
    ("sqrt()", ["0 arguments"]),
    ("sin(x=1)", ["keyword argument"]),
    ("sqrt(*x)", ["arguments"]),
    ("'text'", ["string"]),
    ("b'x'", ["string"]),
    ("x ^ 2", ["'^'", "use **"]),
    ("x // 2", ["'//'"]),
    ("x % 2", ["'%'"]),
    ("x < 2", ["comparison"]),
    ("x and y", ["boolean operator"]),
    ("not x", ["'not'"]),
    ("~x", ["'~'"]),
    ("x if y else z", ["conditional"]),
    ("[1, 2]", ["list"]),
    ("(1, 2)", ["tuple"]),
    ("{1: 2}", ["dict"]),
    ("f'{x}'", ["f-string"]),
    ("(y := 2)", ["assignment expression"]),
    ("[i for i in x]", ["comprehension"]),
    ("True", ["constant True"]),
    ("None", ["constant None"]),
    ("1j", ["complex"]),
    ("sin", ["without an argument"]),
    ("x = 1", ["malformed"]),
    ("x; y", ["malformed"]),
    ("2 x", ["malformed"]),
    ("(x", ["malformed"]),
    ("import os", ["malformed"]),
    ("", ["empty"]),
    ("   ", ["empty"]),
    ("1/0", ["division by zero"]),
    ("x/(1-1)", ["division by zero"]),
    ("0**-1", ["division by zero"]),
    ("sqrt(-1)", ["negative"]),
    ("(-8)**(1/3)", ["not a real number"]),
    ("1e999", ["too large"]),
    ("2**100000", ["exponent"]),
    ("9**9**9**9", ["exponent"]),
    ("(10**500)**900", ["too large"]),
    ("_hidden", ["not a valid parameter name"]),
    ("\u03b1", ["not a valid parameter name"]),
    ("(" * 220 + "x" + ")" * 220, ["malformed"]),
])
def test_refuses(text, words):
    with pytest.raises(InputError) as info:
        parse_expr(text, where=WHERE)
    msg = str(info.value)
    for w in words:
        assert w in msg, msg
    # where it happened is in the message and on the exception
    assert msg.startswith("arm.yaml: body 3 (elbow): field 'inertia.xy': ")
    assert (info.value.source, info.value.body, info.value.field) == ("arm.yaml", 3, "inertia.xy")


def test_refusals_say_what_is_allowed():
    with pytest.raises(InputError, match=r"allowed: numbers, parameter names, \+ - \* / \*\*"):
        parse_expr("x.y")


@pytest.mark.parametrize("name", ["q1", "q12", "dq3", "ddq4"])
def test_joint_variables_are_reserved(name):
    with pytest.raises(InputError, match="reserved for joint coordinates"):
        parse_expr(f"2*{name}", where=WHERE)


@pytest.mark.parametrize("name", ["q", "qq1", "dddq1", "q1a", "Q1", "dq"])
def test_near_reserved_names_are_fine(name):
    assert str(parse_expr(name)) == name


@pytest.mark.parametrize("value, words", [
    (True, "boolean"), (False, "boolean"), (None, "empty"), ([1, 2], "a list"),
    ({"a": 1}, "a mapping"), (float("nan"), "finite"), (float("inf"), "finite"),
    (object(), "object"),
])
def test_refuses_non_expressions(value, words):
    with pytest.raises(InputError, match=words):
        parse_expr(value, where=WHERE)


def test_length_limit():
    long = "+".join(["x"] * (MAX_LENGTH // 2 + 1))
    assert len(long) > MAX_LENGTH
    with pytest.raises(InputError, match="characters long"):
        parse_expr(long)
    ok = "+".join(["x"] * (MAX_LENGTH // 2 - 1))
    assert parse_expr(ok) == (MAX_LENGTH // 2 - 1) * x


def test_long_flat_and_unary_chains():
    # the walk is iterative: long chains are fine within the length limit
    assert parse_expr("+".join(["x"] * 240)) == 240 * x
    assert parse_expr("-" * 201 + "x") == -x
    assert parse_expr("*".join(["x"] * 240)) == x ** 240


def test_power_bombs_are_fast():
    t0 = time.perf_counter()
    for text in ["9**9**9**9", "(10**99)**999", "((2**999)**999)**999", "2**(2**(2**(2**9)))"]:
        with pytest.raises(InputError):
            parse_expr(text)
    assert time.perf_counter() - t0 < 2.0


def test_check_name():
    assert check_name("mo1") == "mo1"
    for bad in ["q1", "1a", "a-b", "", "sqrt", "pi", 3]:
        with pytest.raises(InputError):
            check_name(bad, WHERE)


def test_deterministic_output():
    texts = ["m4*l4**2/12 + 0.3*x", "sqrt(2)/2*l1 - pi*x/3"]
    assert [str(parse_expr(t)) for t in texts] == [str(parse_expr(t)) for t in texts]


# --- fuzz ------------------------------------------------------------------------------------

FRAGMENTS = ["x", "l1", "q1", "pi", "sqrt", "sin", "cos", "__import__", "os", "system", "eval",
             "exec", "open", "(", ")", "[", "]", "{", "}", ".", ",", ":", ";", "'", '"', "=",
             "+", "-", "*", "/", "**", "^", "%", "@", "lambda", "1", "0", "2.5", "1e9", "9",
             " ", "_", "__class__", "__subclasses__", "#", "\\", "\n", "if", "else", "not"]


class _Tripwire(Exception):
    pass


@pytest.fixture
def tripwires(monkeypatch):
    calls = []

    def trip(*a, **k):
        calls.append(a)
        raise _Tripwire(a)

    # eval/exec/compile as seen from the parser's module (patching builtins would break imports)
    for name in ("eval", "exec", "compile", "__import__"):
        monkeypatch.setattr(expr_module, name, trip, raising=False)
    monkeypatch.setattr(os, "system", trip)
    monkeypatch.setattr(subprocess, "Popen", trip)
    return calls


def _check_one(text, calls):
    try:
        out = parse_expr(text, where=WHERE)
    except InputError as err:
        assert str(err).startswith("arm.yaml: body 3 (elbow): field 'inertia.xy': ")
    else:
        assert isinstance(out, se.Basic)
    assert not calls


@settings(max_examples=400, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.sampled_from(FRAGMENTS), max_size=30).map("".join))
def test_fuzz_fragments(tripwires, text):
    _check_one(text, tripwires)


@settings(max_examples=400, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.text(max_size=80))
def test_fuzz_text(tripwires, text):
    _check_one(text, tripwires)


@settings(max_examples=200, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.one_of(st.integers(), st.floats(), st.booleans(), st.none(),
                 st.lists(st.integers(), max_size=3)))
def test_fuzz_values(tripwires, value):
    _check_one(value, tripwires)


def test_parser_source_never_evaluates_text():
    src = inspect.getsource(expr_module)
    assert not re.search(r"(?<![\w.])(eval|exec|compile|__import__)\(", src)
    assert not re.search(r"sympify\((text|value)", src)
