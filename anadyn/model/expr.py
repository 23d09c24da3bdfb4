"""The safe expression parser of the formal description.

Every value of a description (a mass, a distance, an inertia, a pitch, a gravity value, an axis
component) is a number or a small arithmetic expression: numbers, parameter names, ``+ - * / **``,
unary ``+``/``-``, parentheses, the one-argument functions ``sqrt``, ``sin``, ``cos`` and the
constant ``pi``.  The text is read with :func:`ast.parse` in ``eval`` mode and the tree is walked
against a whitelist of node types; nothing the user wrote is ever evaluated by Python (no
``eval``, ``exec`` or ``sympify`` of user text).

Numbers become exact SymEngine numbers: integers ``se.Integer``, decimal literals the rational
they spell (``0.1`` → 1/10, via the shortest decimal ``repr`` of the float), so that the algebra
downstream stays exact and its output deterministic.
"""
from __future__ import annotations

import ast
import math
import numbers
import re
import warnings
from fractions import Fraction
from typing import Any, Callable, Mapping

import symengine as se
from numpy import bool_ as np_bool

from anadyn.errors import InputError

MAX_LENGTH = 500          # characters of one expression
MAX_EXPONENT = 1000       # |n| of a numeric exponent
MAX_BITS = 100_000        # size of an exact number built by a power

#: Joint coordinates and their derivatives: q1, dq1, ddq1, … (never parameters).
RESERVED_RE = re.compile(r"^d{0,2}q\d+$")
#: A parameter name: an ASCII identifier starting with a letter.
NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")

FUNCTIONS = {"sqrt": se.sqrt, "sin": se.sin, "cos": se.cos}
CONSTANTS = {"pi": se.pi}

ALLOWED = ("numbers, parameter names, + - * / **, parentheses, "
           "sqrt(x), sin(x), cos(x) and pi")

_BINOPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**"}
_OTHER_OPS = {ast.FloorDiv: "//", ast.Mod: "%", ast.MatMult: "@", ast.BitXor: "^",
              ast.BitAnd: "&", ast.BitOr: "|", ast.LShift: "<<", ast.RShift: ">>"}
_NODE_NAMES = {
    ast.Attribute: "attribute access", ast.Subscript: "subscript", ast.Lambda: "lambda",
    ast.Compare: "comparison", ast.BoolOp: "boolean operator", ast.IfExp: "conditional",
    ast.List: "list", ast.Tuple: "tuple", ast.Dict: "dict", ast.Set: "set",
    ast.ListComp: "comprehension", ast.SetComp: "comprehension", ast.DictComp: "comprehension",
    ast.GeneratorExp: "generator", ast.JoinedStr: "f-string", ast.Starred: "starred argument",
    ast.NamedExpr: "assignment expression", ast.Await: "await", ast.Yield: "yield",
    ast.YieldFrom: "yield", ast.Slice: "slice",
}


def _where(where: Mapping[str, Any] | None) -> dict:
    w = dict(where or {})
    return {k: w.get(k) for k in ("source", "body", "body_name", "field")}


def _fail(message: str, where) -> InputError:
    return InputError(message, **_where(where))


def _short(text: str, n: int = 60) -> str:
    text = " ".join(text.split())
    return text if len(text) <= n else text[: n - 1] + "…"


def check_name(name: Any, where: Mapping[str, Any] | None = None, what: str = "name") -> str:
    """Check that ``name`` can be a parameter: an ASCII identifier, not reserved. Returns it."""
    if not isinstance(name, str) or not NAME_RE.match(name):
        raise _fail(f"{what} {name!r} is not a valid parameter name (letters, digits and '_', "
                    "starting with a letter)", where)
    if RESERVED_RE.match(name):
        raise _fail(f"{what} '{name}' is reserved for joint coordinates (q1, dq1, ddq1, …); "
                    "choose another parameter name", where)
    if name in FUNCTIONS or name in CONSTANTS:
        raise _fail(f"{what} '{name}' is a built-in function or constant, not a parameter", where)
    return name


def number(x: float | int, where: Mapping[str, Any] | None = None) -> se.Basic:
    """The exact SymEngine number of a Python int or float (floats via their shortest repr)."""
    if isinstance(x, (bool, np_bool)):
        raise _fail(f"expected a number or an expression, found the boolean {x}", where)
    if isinstance(x, numbers.Integral):
        x = int(x)
    elif isinstance(x, numbers.Real):
        x = float(x)
    if isinstance(x, int):
        return se.Integer(x)
    if isinstance(x, float):
        if not math.isfinite(x):
            raise _fail(f"expected a finite number, found {x}", where)
        f = Fraction(repr(x))
        if f.denominator == 1:
            return se.Integer(f.numerator)
        return se.Rational(f.numerator, f.denominator)
    raise _fail(f"expected a number, found {type(x).__name__}", where)


def parse_expr(value: Any, *, where: Mapping[str, Any] | None = None,
               names: Callable[[str], se.Basic] | None = None,
               max_length: int = MAX_LENGTH) -> se.Basic:
    """Read one value of a description: a Python int/float (not bool) or an expression string.

    ``where`` (keys ``source``, ``body``, ``body_name``, ``field``) says where the value came
    from; it goes into the :class:`InputError` raised for anything not allowed.  ``names``, when
    given, resolves every name that is not ``pi`` or a function (it returns an expression or
    raises :class:`InputError`); without it a name is a parameter symbol (joint variables are
    refused).  ``max_length`` bounds the length of the text.
    """
    if isinstance(value, (numbers.Real, np_bool)):
        return number(value, where)
    if value is None:
        raise _fail(f"empty value; expected a number or an expression ({ALLOWED})", where)
    if not isinstance(value, str):
        kind = {list: "a list", dict: "a mapping", tuple: "a tuple"}.get(type(value),
                                                                         type(value).__name__)
        raise _fail(f"expected a number or an expression, found {kind}", where)
    text = value.strip()
    if not text:
        raise _fail(f"empty expression; expected a number or an expression ({ALLOWED})", where)
    if len(text) > max_length:
        raise _fail(f"expression is {len(text)} characters long; at most {max_length} are allowed",
                    where)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")         # e.g. "invalid decimal literal"
            tree = ast.parse(text, mode="eval")
    except SyntaxError as err:
        msg = err.msg or "invalid syntax"
        col = f" at column {err.offset}" if err.offset else ""
        raise _fail(f"malformed expression {_short(text)!r}: {msg}{col}; allowed: {ALLOWED}",
                    where) from None
    except (ValueError, MemoryError, RecursionError, OverflowError) as err:
        raise _fail(f"malformed expression {_short(text)!r}: {err}; allowed: {ALLOWED}",
                    where) from None
    result = _Walker(text, where, names).run(tree.body)
    if result.has(se.I) or (is_numeric(result) and not _real(result)):
        raise _fail(f"expression {_short(text)!r} is not a real number (it is "
                    f"{_short(str(result), 40)})", where)
    return result


def _real(e: se.Basic) -> bool:
    try:
        z = complex(e.evalf())
    except (TypeError, ValueError, RuntimeError, OverflowError):
        return True   # cannot tell numerically; SymEngine keeps it exact
    return abs(z.imag) <= 1e-12 * max(1.0, abs(z.real))


def is_numeric(e: se.Basic) -> bool:
    """True when ``e`` has no free symbols (it may still hold pi, sqrt(2), …)."""
    return not se.sympify(e).free_symbols


def to_float(e: se.Basic) -> float:
    """The float value of a numeric expression (±inf when it is beyond the float range)."""
    e = se.sympify(e)
    try:
        if e.is_Rational or e.is_Integer:     # correctly rounded (evalf divides two doubles)
            p, q = e.get_num_den()
            return float(Fraction(int(p), int(q)))
        return float(e.evalf())
    except OverflowError:  # pragma: no cover - SymEngine returns inf itself today
        return math.inf if se.sympify(e) > 0 else -math.inf


class _Walker:
    """Checks every node against the whitelist and builds the SymEngine expression.

    The walk is iterative (an explicit stack), so a long flat sum such as ``x+x+…+x`` cannot
    exhaust Python's recursion limit.
    """

    def __init__(self, text: str, where, names=None):
        self.text = text
        self.where = where
        self.names = names

    def fail(self, found: str) -> InputError:
        """The InputError for a construct outside the whitelist (``found``)."""
        return _fail(f"in expression {_short(self.text)!r}: {found} is not allowed; "
                     f"allowed: {ALLOWED}", self.where)

    def error(self, message: str) -> InputError:
        """The InputError for an allowed construct with a bad value (``message``)."""
        return _fail(f"in expression {_short(self.text)!r}: {message}", self.where)

    def segment(self, node: ast.AST) -> str | None:
        """The source text of ``node``, or None."""
        try:
            return ast.get_source_segment(self.text, node)
        except Exception:  # pragma: no cover - defensive
            return None

    def run(self, root: ast.AST) -> se.Basic:
        """The SymEngine expression of the tree ``root``, built bottom-up without recursion."""
        values: list[se.Basic] = []
        stack: list[tuple[ast.AST, bool]] = [(root, False)]
        while stack:
            node, ready = stack.pop()
            if ready:
                values.append(self.combine(node, values))
                continue
            children = self.children(node)
            if children is None:            # a leaf
                values.append(self.leaf(node))
                continue
            stack.append((node, True))
            stack.extend((c, False) for c in reversed(children))
        assert len(values) == 1
        return values[0]

    def children(self, node: ast.AST) -> list[ast.AST] | None:
        """The operands of an allowed inner node, None for an allowed leaf; raise otherwise."""
        if isinstance(node, (ast.Constant, ast.Name)):
            return None
        if isinstance(node, ast.UnaryOp):
            if not isinstance(node.op, (ast.USub, ast.UAdd)):
                op = {ast.Not: "'not'", ast.Invert: "'~'"}.get(type(node.op), "this operator")
                raise self.fail(f"the operator {op}")
            return [node.operand]
        if isinstance(node, ast.BinOp):
            op = type(node.op)
            if op not in _BINOPS:
                sym = _OTHER_OPS.get(op, op.__name__)
                hint = " (use ** for powers)" if op is ast.BitXor else ""
                raise self.fail(f"the operator '{sym}'{hint}")
            return [node.left, node.right]
        if isinstance(node, ast.Call):
            f = node.func
            if not isinstance(f, ast.Name):
                raise self.fail(f"the call of {_short(self.segment(f) or type(f).__name__)!r}")
            if f.id not in FUNCTIONS:
                raise self.fail(f"the call of '{f.id}' (the functions are sqrt, sin, cos)")
            if node.keywords:
                raise self.fail(f"a keyword argument in {f.id}()")
            if len(node.args) != 1 or isinstance(node.args[0], ast.Starred):
                raise self.fail(f"{f.id}() with {len(node.args)} arguments (it takes exactly one)")
            return [node.args[0]]
        kind = _NODE_NAMES.get(type(node), type(node).__name__)
        seg = self.segment(node)
        raise self.fail(f"{kind} {_short(seg)!r}" if seg else kind)

    def leaf(self, node: ast.AST) -> se.Basic:
        """The value of a constant or a name."""
        if isinstance(node, ast.Constant):
            return self.constant(node)
        return self.name(node.id)

    def combine(self, node: ast.AST, values: list[se.Basic]) -> se.Basic:
        """The value of an inner node from its operands' values (popped off ``values``): ±a, a ∘
        b, or an allowed function of its argument (sqrt of a negative number refused)."""
        if isinstance(node, ast.UnaryOp):
            a = values.pop()
            return -a if isinstance(node.op, ast.USub) else a
        if isinstance(node, ast.BinOp):
            b = values.pop()
            a = values.pop()
            return self.binop(type(node.op), a, b)
        arg = values.pop()                  # an allowed call
        fname = node.func.id
        if fname == "sqrt" and is_numeric(arg) and to_float(arg) < 0:
            raise self.error(f"sqrt of the negative number {_short(str(arg), 30)}")
        return FUNCTIONS[fname](arg)

    def constant(self, node: ast.Constant) -> se.Basic:
        """An int or float literal as an exact number; any other constant refused."""
        v = node.value
        if isinstance(v, bool) or v is None or v is Ellipsis:
            raise self.fail(f"the constant {v!r}")
        if isinstance(v, (int, float)):
            if isinstance(v, float) and not math.isfinite(v):
                raise self.error("the number is too large")
            return number(v, self.where)
        if isinstance(v, complex):
            raise self.fail(f"the complex number {v!r}")
        if isinstance(v, (str, bytes)):
            raise self.fail(f"the string {_short(repr(v))}")
        raise self.fail(f"the constant {_short(repr(v))}")  # pragma: no cover

    def name(self, ident: str) -> se.Basic:
        """A name as ``pi``, through the caller's ``names``, or as a parameter symbol
        (joint-variable names and non-identifiers refused)."""
        if ident in CONSTANTS:
            return CONSTANTS[ident]
        if ident in FUNCTIONS:
            raise self.fail(f"the function name '{ident}' without an argument "
                            f"(write {ident}(x))")
        if self.names is not None:
            return self.names(ident)
        if RESERVED_RE.match(ident):
            raise self.error(f"the name '{ident}' is reserved for joint coordinates (q1, dq1, "
                             "ddq1, …); a description holds constant parameters only")
        if not NAME_RE.match(ident):
            raise self.error(f"the name {ident!r} is not a valid parameter name (ASCII letters, "
                             "digits and '_', starting with a letter)")
        return se.Symbol(ident)

    def binop(self, op: type, a: se.Basic, b: se.Basic) -> se.Basic:
        """a + b, a − b, a·b, a / b (b ≠ 0) or a ** b; a non-finite result refused."""
        if op is ast.Add:
            r = a + b
        elif op is ast.Sub:
            r = a - b
        elif op is ast.Mult:
            r = a * b
        elif op is ast.Div:
            if is_numeric(b) and b == 0:
                raise self.error("division by zero")
            r = a / b
        else:
            r = self.power(a, b)
        if r.has(se.zoo) or r.has(se.nan) or r.has(se.oo):
            raise self.error("the value is not finite")
        return r

    def power(self, a: se.Basic, b: se.Basic) -> se.Basic:
        """a ** b, refused when the exponent or the exact number would be too large."""
        if is_numeric(b):
            bv = float(b) if b.is_Number else to_float(b)
            if not abs(bv) <= MAX_EXPONENT:
                raise self.error(f"exponent {_short(str(b), 30)} is too large (at most "
                                 f"{MAX_EXPONENT} in size)")
            if is_numeric(a) and a == 0 and bv < 0:
                raise self.error("division by zero")
            if isinstance(a, se.Rational):
                fa = Fraction(str(a))
                bits = (abs(fa.numerator).bit_length() + fa.denominator.bit_length()) * abs(bv)
                if bits > MAX_BITS:
                    raise self.error(f"the number {_short(str(a), 30)}**{b} is too large")
        return a ** b
