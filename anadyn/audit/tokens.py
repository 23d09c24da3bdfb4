"""Reading the paper's notation in a hand formula: tokens, rewritten for the safe parser.

A hand formula is text for the safe parser of :mod:`anadyn.model.expr` (numbers, names,
``+ - * / **``, parentheses, ``sqrt``, ``sin``, ``cos``, ``pi``) in which a name may be written
the way the paper prints it: ``x_5^z``, ``x_{5,1}^{z}``, ``I_{56}^a``, ``\\omega_5^x``,
``\\dot q_3``, ``\\dot{\\omega}_5^x``, ``m_{c5}``.  :func:`translate` rewrites each such token
into a placeholder name (nothing is evaluated) and returns the tokens, each with its *key*: the
name's base, subscript and superscript run together (``x_{5}^{z}`` → ``x5z``, ``\\dot q_3`` →
``dq3``, ``\\omega_5^{x2}`` → ``omega5x`` to the power 2).  What a key means on a robot is
:mod:`anadyn.audit.notation`'s business.

Also: ``\\cdot`` and ``\\times`` are ``*``; ``\\left``, ``\\right``, ``\\big``… and ``\\,`` are
dropped; ``[ ]`` and ``{ }`` outside a token are parentheses; ``^`` followed by a digit or a
parenthesis is a power (``s5^2``), and ``ω`` is ``\\omega``.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

PLACEHOLDER = "zqtok{}_"


@dataclass(frozen=True)
class Token:
    """One name read from a hand-written equation: its text as written, its canonical key (base,
    subscript and superscript run together, ``x5z``) and a power folded into the superscript."""

    text: str            # as written
    key: str             # canonical form: base, subscript, superscript run together (x5z)
    power: int = 1       # the paper's ω^{x2}: a power folded into the superscript

    @property
    def plain(self) -> bool:
        """Written as a bare identifier (x5z, mc5), not in the paper's notation (x_5^z)."""
        return bool(re.fullmatch(r"[A-Za-z][A-Za-z0-9]*", self.text))


def _read_group(s: str, i: int) -> tuple[str, int]:
    """The content of ``{…}`` starting at s[i] == '{' (nested braces kept), and the end."""
    depth, j = 0, i
    while j < len(s):
        if s[j] == "{":
            depth += 1
        elif s[j] == "}":
            depth -= 1
            if depth == 0:
                return s[i + 1:j], j + 1
        j += 1
    raise ValueError("unbalanced '{'")


_GREEK = {"ω": "omega"}
_LATEX_BASES = {"omega": "omega", "q": "q"}
_DROP = {"left", "right", "big", "Big", "bigl", "bigr", "Bigl", "Bigr", ","}


def translate(text: str) -> tuple[str, dict[str, Token]]:
    """Rewrite the paper's tokens of ``text`` into placeholder names for the safe parser.

    Returns the new text and {placeholder: Token}.  Plain identifiers (``x5z``, ``mc5``,
    ``sqrt``) stay as they are.  Raises ValueError for text that cannot be read.
    """
    for g, name in _GREEK.items():       # ω_5^x → \omega_5^x, ωx → \omega x
        text = re.sub(g + "(?=[A-Za-z])", "\\\\" + name + " ", text).replace(g, "\\" + name)
    out: list[str] = []
    tokens: dict[str, Token] = {}
    i, n = 0, len(text)
    while i < n:
        ch = text[i]
        if ch == "\\" or ch.isalpha():
            tok, i = _token(text, i)
            if tok is None:             # \cdot, \left, …
                continue
            if isinstance(tok, str):    # an operator
                out.append(tok)
                continue
            if tok.plain and tok.power == 1 and tok.text in ("sin", "cos", "sqrt", "pi"):
                out.append(tok.text)
                continue
            ph = PLACEHOLDER.format(len(tokens))
            tokens[ph] = tok
            out.append(ph if tok.power == 1 else f"({ph}**{tok.power})")
            continue
        if ch == "^":
            out.append("**")
            i += 1
            if i < n and text[i] == "{":
                inner, i = _read_group(text, i)
                out.append(f"({inner})")
            continue
        out.append({"[": "(", "]": ")", "{": "(", "}": ")"}.get(ch, ch))
        i += 1
    return "".join(out), tokens


def _command(s: str, i: int) -> tuple[str, int]:
    m = re.compile(r"\\([A-Za-z]+|,)").match(s, i)
    if not m:
        raise ValueError(f"a lone backslash at column {i + 1}")
    return m.group(1), m.end()


def _skip(s: str, i: int) -> int:
    while i < len(s) and s[i] == " ":
        i += 1
    return i


def _token(s: str, i: int):
    start = i
    if s[i] == "\\":
        cmd, i = _command(s, i)
        if cmd in ("cdot", "times"):
            return "*", i
        if cmd in _DROP:
            return None, i
        if cmd in ("sin", "cos", "sqrt", "pi"):
            return Token(cmd, cmd), i
        if cmd in ("dot", "ddot"):
            i = _skip(s, i)
            braced = i < len(s) and s[i] == "{"
            if braced:
                inner, i = _read_group(s, i)
                inner = inner.strip()
            else:
                m = re.compile(r"\\?[A-Za-z]+").match(s, i)
                if not m:
                    raise ValueError(f"\\{cmd} without a variable at column {i + 1}")
                inner, i = m.group(), m.end()
            name = inner.lstrip("\\")
            if name not in _LATEX_BASES:
                raise ValueError(f"\\{cmd}{{{inner}}}: only q and \\omega can be dotted")
            base = ("d" if cmd == "dot" else "dd") + _LATEX_BASES[name]
        elif cmd in _LATEX_BASES:
            base = _LATEX_BASES[cmd]
        else:
            raise ValueError(f"the LaTeX command \\{cmd} is not understood")
    else:
        m = re.compile(r"[A-Za-z][A-Za-z0-9]*").match(s, i)
        base, i = m.group(), m.end()
    sub = sup = None
    power = 1
    while i < len(s) and s[i] in "_^":
        if s[i] == "_" and sub is None:
            i += 1
            if i < len(s) and s[i] == "{":
                sub, i = _read_group(s, i)
                sub = sub.replace(" ", "")
            else:
                m = re.compile(r"[A-Za-z0-9]+").match(s, i)
                if not m:
                    raise ValueError(f"'_' without a subscript at column {i}")
                sub, i = m.group(), m.end()
        elif s[i] == "^" and sup is None:
            j = i + 1
            if j < len(s) and s[j] == "{":
                inner, k = _read_group(s, j)
                inner = inner.replace(" ", "")
                m = re.fullmatch(r"([A-Za-z]{1,2})(\d*)", inner)
                if not m:                       # ^{2}: a power, not a superscript
                    break
                sup, i = m.group(1), k
                if m.group(2):
                    power = int(m.group(2))
            elif j < len(s) and s[j].isalpha():
                m = re.compile(r"[A-Za-z]").match(s, j)
                sup, i = m.group(), m.end()
            else:                                # ^2, ^(…): a power
                break
        else:
            break
    key = base + (sub or "") + (sup or "")
    return Token(s[start:i], key, power), i


def canonical(name: str) -> str:
    """The canonical key of a name as a ``where:`` key is written (m_q4 → mq4, I_{24}^a → I24a)."""
    text, toks = translate(name.strip())
    if len(toks) == 1 and text == next(iter(toks)):
        return next(iter(toks.values())).key
    raise ValueError(f"'{name}' is not a single name")
