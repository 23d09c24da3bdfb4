"""The paper's notation: joint variables, and the names and LaTeX of derived quantities.

Joint variables are the symbols ``q{i}``, ``dq{i}`` (q̇_i), ``ddq{i}`` (q̈_i), i = 1..N.
Derived quantities are named after the paper: ``s3``/``c3`` for sin q_3 / cos q_3, ``w5x`` for the
quasi-velocity ω_5^x, ``dw5x`` for the quasi-acceleration ω̇_5^x, ``x5y`` for the direction cosine
x_5^y = x_5·y between the axis x of frame 5 and the base axis y, ``m3`` for the subsystem mass
m_3 = m_o3 + … + m_oN, ``mb3x`` for the x component (frame 3) of the bold first moment **m**_3.
"""
from __future__ import annotations

import re
from functools import lru_cache

import symengine as se

AXES = "xyz"
_RESERVED = re.compile(r"^d{0,2}q\d+$")


def is_reserved(name: str) -> bool:
    """True for the joint-variable names q1, dq1, ddq1, … that a parameter may not take."""
    return bool(_RESERVED.match(name))


@lru_cache(maxsize=None)
def q(i: int) -> se.Symbol:
    """The joint coordinate q_i, symbol ``q{i}``."""
    return se.Symbol(f"q{i}")


@lru_cache(maxsize=None)
def dq(i: int) -> se.Symbol:
    """The generalized velocity q̇_i, symbol ``dq{i}``."""
    return se.Symbol(f"dq{i}")


@lru_cache(maxsize=None)
def ddq(i: int) -> se.Symbol:
    """The generalized acceleration q̈_i, symbol ``ddq{i}``."""
    return se.Symbol(f"ddq{i}")


def joint_symbols(N: int):
    """(q, dq, ddq): three lists of N symbols."""
    return ([q(i) for i in range(1, N + 1)], [dq(i) for i in range(1, N + 1)],
            [ddq(i) for i in range(1, N + 1)])


_LATEX_RULES = [
    (re.compile(r"^ddq(\d+)$"), r"\ddot{{q}}_{{{0}}}"),
    (re.compile(r"^dq(\d+)$"), r"\dot{{q}}_{{{0}}}"),
    (re.compile(r"^q(\d+)$"), r"q_{{{0}}}"),
    (re.compile(r"^dw(\d+)([xyz])$"), r"\dot{{\omega}}_{{{0}}}^{{{1}}}"),
    (re.compile(r"^w(\d+)([xyz])$"), r"\omega_{{{0}}}^{{{1}}}"),
    (re.compile(r"^([sc])(\d+)$"), r"{0}_{{{1}}}"),
    (re.compile(r"^([xyz])(\d+)([xyz])$"), r"{0}_{{{1}}}^{{{2}}}"),
    (re.compile(r"^mb(\d+)([xyz])$"), r"\mathbf{{m}}_{{{0}}}^{{{1}}}"),
    (re.compile(r"^mo(\d+)$"), r"m_{{o{0}}}"),
    (re.compile(r"^mc(\d+)$"), r"m_{{c{0}}}"),
    (re.compile(r"^m(\d+)$"), r"m_{{{0}}}"),
    (re.compile(r"^I(\d+)([xyz]{1,2}|[abc])$"), r"I_{{{0}}}^{{{1}}}"),
]


def latex_name(name: str) -> str:
    """LaTeX for a symbol name in the paper's notation (falls back to an escaped name)."""
    for rx, fmt in _LATEX_RULES:
        m = rx.match(name)
        if m:
            return fmt.format(*m.groups())
    m = re.match(r"^([A-Za-z]+)_?(\d+)$", name)
    if m:
        return f"{m.group(1)}_{{{m.group(2)}}}"
    return name.replace("_", r"\_")
