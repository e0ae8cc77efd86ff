"""Safe arithmetic expressions: user text is parsed as data, never executed.

Potentials, spacings, cutoffs and exact lattice constants are written as short
arithmetic expressions (``"4*kappa*((d/r)**12 - (d/r)**6)"``,
``"2**(1/6) - 1/10"``, ``"sqrt(3)/2"``). This module parses such text with
:func:`ast.parse` in ``eval`` mode and accepts only a whitelist of nodes:
numbers, the names given by the caller, the constants ``pi`` and ``E``, the
operators ``+ - * / **`` and unary ``+ -``, and calls of a few elementary
functions (``sqrt exp log sin cos tan sinh cosh tanh atan``). Nothing is
ever evaluated by Python: the checked tree is turned into a float here
(:func:`evaluate`) or into SymPy in :mod:`yieldphonon.symbolic`
(``to_sympy``), node by node.

Limits keep hostile text harmless: at most :data:`MAX_CHARS` characters,
:data:`MAX_DEPTH` levels of nesting and integer exponents up to
:data:`MAX_INT_EXPONENT` in magnitude (``9**9**9`` is refused, not computed).

Standard library only.
"""

from __future__ import annotations

import ast
import decimal
import functools
import math
import numbers
import re
from dataclasses import dataclass
from fractions import Fraction

from yieldphonon.errors import ParameterError

MAX_CHARS = 2000
MAX_DEPTH = 40
MAX_INT_EXPONENT = 64
FUNCTIONS = ("sqrt", "exp", "log", "sin", "cos", "tan", "sinh", "cosh", "tanh", "atan")
CONSTANTS = ("pi", "E")

_BINOPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**"}
_UNARY = {ast.UAdd: "+", ast.USub: "-"}


@dataclass(frozen=True)
class Expr:
    """A checked expression tree.

    ``node`` is a nested tuple: ``("num", Fraction)``, ``("name", str)``,
    ``("const", "pi" | "E")``, ``("op", symbol, left, right)``,
    ``("neg", operand)``, ``("call", function, argument)``. ``text`` is the
    source as given; ``names`` the free names it uses.
    """

    text: str
    node: tuple
    names: frozenset

    def __str__(self):
        return self.text


def _number(value, name):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(name, f"only numbers, names and arithmetic are allowed, got the literal {value!r}")
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ParameterError(name, "numbers must be finite")
        return Fraction(value).limit_denominator(10**15) if value != int(value) or abs(value) > 2**53 else Fraction(int(value))
    return Fraction(value)


def _decimal(text):
    """A decimal literal as an exact Fraction (``"0.1"`` is 1/10, not the nearest float)."""
    return Fraction(text)


def _convert(node, allowed, name, depth, used, src, functions=FUNCTIONS):
    if depth > MAX_DEPTH:
        raise ParameterError(name, f"expression nested deeper than {MAX_DEPTH} levels")
    if isinstance(node, ast.Constant):
        if isinstance(node.value, float):
            seg = ast.get_source_segment(src, node)
            try:
                return ("num", _decimal(seg))
            except (TypeError, ValueError):
                return ("num", _number(node.value, name))
        return ("num", _number(node.value, name))
    if isinstance(node, ast.Name):
        if node.id in CONSTANTS:
            return ("const", node.id)
        if node.id not in allowed:
            valid = ", ".join(sorted(allowed) + list(CONSTANTS))
            raise ParameterError(name, f"unknown name {node.id!r} (allowed: {valid})")
        used.add(node.id)
        return ("name", node.id)
    if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
        left = _convert(node.left, allowed, name, depth + 1, used, src, functions)
        right = _convert(node.right, allowed, name, depth + 1, used, src, functions)
        op = _BINOPS[type(node.op)]
        if op == "**" and right[0] == "num" and right[1].denominator == 1 and abs(right[1]) > MAX_INT_EXPONENT:
            raise ParameterError(name, f"integer exponents are limited to |n| <= {MAX_INT_EXPONENT}")
        if op == "**" and right[0] == "op" and right[1] == "**":
            raise ParameterError(name, "nested exponents a**b**c are not allowed; use parentheses")
        return ("op", op, left, right)
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        inner = _convert(node.operand, allowed, name, depth + 1, used, src, functions)
        return inner if isinstance(node.op, ast.UAdd) else ("neg", inner)
    if isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name) or node.func.id not in functions:
            fn = node.func.id if isinstance(node.func, ast.Name) else ast.dump(node.func)[:40]
            raise ParameterError(name, f"unknown function {fn!r} (allowed: {', '.join(functions)})")
        if len(node.args) != 1 or node.keywords:
            raise ParameterError(name, f"{node.func.id}() takes exactly one argument")
        return ("call", node.func.id, _convert(node.args[0], allowed, name, depth + 1, used, src, functions))
    what = type(node).__name__
    raise ParameterError(name, f"only numbers, names, + - * / ** and {', '.join(FUNCTIONS)}() are allowed (found {what})")


def parse(text, allowed=(), name="expression", functions=()) -> Expr:
    """Parse ``text`` into a checked :class:`Expr` (never executed).

    Parameters
    ----------
    text : str or int or float or Expr
        The expression; numbers are accepted as themselves.
    allowed : iterable of str
        Free names it may use (e.g. ``("r", "d", "kappa")``).
    name : str
        The parameter's public name, for error messages.
    functions : iterable of str
        Extra functions beyond :data:`FUNCTIONS` (``"Gamma"`` for series coefficients).

    Raises
    ------
    ParameterError
        Text that is not such an expression (named ``name``).

    Examples
    --------
    >>> parse("2**(1/6) - 1/10").node[0]
    'op'
    >>> evaluate(parse("sqrt(3)/2"))
    0.8660254037844386
    >>> parse("__import__('os')", name="--potential")
    Traceback (most recent call last):
    ...
    yieldphonon.errors.ParameterError: --potential: only numbers, names and arithmetic are allowed, got "__import__('os')"
    >>> parse("open('f')", name="--potential")
    Traceback (most recent call last):
    ...
    yieldphonon.errors.ParameterError: --potential: unknown function 'open' (allowed: sqrt, exp, log, sin, cos, tan, sinh, cosh, tanh, atan)
    """
    if isinstance(text, Expr):
        if not text.names <= set(allowed):
            raise ParameterError(name, f"uses names {sorted(text.names - set(allowed))} not allowed here")
        return text
    num = _as_number(text, name)
    if num is not None:
        text = num
    if not isinstance(text, str):
        raise ParameterError(name, f"must be a string expression or a number, got {type(text).__name__}")
    if len(text) > MAX_CHARS:
        raise ParameterError(name, f"expression longer than {MAX_CHARS} characters")
    if not text.strip():
        raise ParameterError(name, "empty expression")
    return _parse_text(text, frozenset(allowed), name, tuple(functions))


@functools.lru_cache(maxsize=4096)
def _parse_text(text, allowed, name, functions) -> Expr:
    """:func:`parse` of a string (memoised: models are built by the thousand from the same few texts)."""
    if "__" in text or "lambda" in text:
        raise ParameterError(name, f"only numbers, names and arithmetic are allowed, got {text[:60]!r}")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        raise ParameterError(name, f"not an arithmetic expression: {text[:60]!r}") from None
    used: set = set()
    try:
        node = _convert(tree.body, allowed, name, 0, used, text.strip(), FUNCTIONS + functions)
    except RecursionError:
        raise ParameterError(name, f"expression nested deeper than {MAX_DEPTH} levels") from None
    return Expr(text=text.strip(), node=node, names=frozenset(used))


def _as_number(value, name):
    """The text of a number of any numeric type (int, float, Fraction, Decimal, NumPy scalars), else None.

    Integers and fractions exactly (``p/q``); floats by their shortest repr (the
    decimal that rounds back to them: ``0.1`` is 1/10, as typed). Bools, complex
    and non-finite numbers are refused.
    """
    if isinstance(value, bool):
        raise ParameterError(name, f"must be an expression or a number, got {value!r}")
    if isinstance(value, (str, Expr)):
        return None
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Rational):
        return f"{int(value.numerator)}/{int(value.denominator)}"
    if isinstance(value, (numbers.Real, decimal.Decimal)):
        try:
            x = float(value)
        except (OverflowError, ValueError):
            x = math.inf
        if not math.isfinite(x) or (isinstance(value, decimal.Decimal) and not value.is_finite()):
            raise ParameterError(name, f"must be finite, got {value!r}")
        return str(value) if isinstance(value, decimal.Decimal) else repr(x)
    if isinstance(value, numbers.Complex):
        raise ParameterError(name, f"must be real, got the complex number {value!r}")
    return None


class _Undefined(Exception):
    """A fold that cannot represent a node (e.g. an irrational value in exact rational arithmetic)."""


def fold(node, num, const, name, func, op):
    """Evaluate a checked tree bottom-up with one backend: the single walker of every evaluator.

    ``num(Fraction)``, ``const("pi" | "E")``, ``name(str)``, ``func(fname, value)``
    and ``op(symbol, a, b)`` (symbol in ``+ - * / **``) give the backend's values;
    negation is ``op("-", 0, a)`` with ``num(0)``.
    """
    kind = node[0]
    if kind == "num":
        return num(node[1])
    if kind == "const":
        return const(node[1])
    if kind == "name":
        return name(node[1])
    if kind == "neg":
        return op("-", num(Fraction(0)), fold(node[1], num, const, name, func, op))
    if kind == "call":
        return func(node[1], fold(node[2], num, const, name, func, op))
    return op(node[1], fold(node[2], num, const, name, func, op), fold(node[3], num, const, name, func, op))


def arith(sym, a, b, power=None):
    """a sym b for the five operators (``power(a, b)`` if given, else a ** b)."""
    if sym == "+":
        return a + b
    if sym == "-":
        return a - b
    if sym == "*":
        return a * b
    if sym == "/":
        return a / b
    return power(a, b) if power is not None else a**b


_MATH = {"sqrt": math.sqrt, "exp": math.exp, "log": math.log, "sin": math.sin, "cos": math.cos, "tan": math.tan,
         "sinh": math.sinh, "cosh": math.cosh, "tanh": math.tanh, "atan": math.atan, "Gamma": math.gamma}


def evaluate_mp(expr: Expr, env=None):
    """The value of ``expr`` in mpmath at the current working precision (names bound by ``env``)."""
    import mpmath as mp

    fns = {"sqrt": mp.sqrt, "exp": mp.exp, "log": mp.log, "sin": mp.sin, "cos": mp.cos, "tan": mp.tan,
           "sinh": mp.sinh, "cosh": mp.cosh, "tanh": mp.tanh, "atan": mp.atan, "Gamma": mp.gamma}
    env = env or {}
    return fold(expr.node, lambda q: mp.mpf(q.numerator) / q.denominator, lambda c: +mp.pi if c == "pi" else +mp.e,
                lambda n: mp.mpf(env[n]), lambda f, x: fns[f](x), arith)


def evaluate(expr: Expr, env=None, name="expression") -> float:
    """The float value of ``expr`` with the names bound by ``env`` (a dict of numbers).

    Raises ParameterError if a name is unbound or the value is not a finite real.
    """
    env = env or {}
    missing = expr.names - set(env)
    if missing:
        raise ParameterError(name, f"needs values for {sorted(missing)}")
    try:
        v = fold(expr.node, float, lambda c: math.pi if c == "pi" else math.e, lambda n: float(env[n]),
                 lambda f, x: _MATH[f](x), lambda o, a, b: arith(o, a, b, math.pow))
    except (ValueError, ZeroDivisionError, OverflowError) as exc:
        raise ParameterError(name, f"cannot evaluate {expr.text!r}: {exc}") from None
    if not math.isfinite(v):
        raise ParameterError(name, f"{expr.text!r} is not finite")
    return v


def exact_fraction(expr: Expr):
    """The exact rational value of ``expr`` if it is built from numbers and + - * / and small integer powers, else None."""

    def undefined(*_):
        raise _Undefined

    def op(o, a, b):
        if o == "/" and b == 0:
            raise _Undefined
        if o == "**" and not (b.denominator == 1 and abs(b) <= MAX_INT_EXPONENT and not (a == 0 and b < 0)):
            raise _Undefined
        return arith(o, a, b, lambda x, y: x ** int(y))

    try:
        return fold(expr.node, lambda q: q, undefined, undefined, undefined, op)
    except _Undefined:
        return None


MAX_SURD = 10**12
"""Largest radicand :func:`exact_surd` factors (beyond, the value is not represented exactly)."""


def _squarefree(n: int):
    """(k, m) with n = k^2 m, m squarefree (n >= 1, at most MAX_SURD), or None if n is larger."""
    if n > MAX_SURD:
        return None
    k, m, p = 1, 1, 2
    while p * p <= n:
        e = 0
        while n % p == 0:
            n //= p
            e += 1
        k *= p ** (e // 2)
        if e % 2:
            m *= p
        p += 1 if p == 2 else 2
    return k, m * n


def surd_mul(a: dict, b: dict):
    """The product of two surds {m: c} (sum of c sqrt(m), m squarefree), or None if a radicand is too large."""
    out: dict = {}
    for m1, c1 in a.items():
        for m2, c2 in b.items():
            km = _squarefree(m1 * m2)
            if km is None:
                return None
            k, m = km
            out[m] = out.get(m, Fraction(0)) + c1 * c2 * k
    return {m: c for m, c in out.items() if c != 0}


def _surd_inv(a: dict):
    """1 / a for a surd with at most two terms (rationalised), else None."""
    if not a:
        return None
    if len(a) == 1:
        (m, c), = a.items()
        return {m: 1 / (c * m)}  # 1/(c sqrt m) = sqrt(m) / (c m)
    if len(a) == 2 and 1 in a:
        (m, c), = [(m, c) for m, c in a.items() if m != 1]
        r = a[1]
        den = r * r - c * c * m  # (r + c sqrt m)(r - c sqrt m)
        return None if den == 0 else {1: r / den, m: -c / den}
    return None


def surd_text(a: dict) -> str:
    """The canonical text of a surd {m: c} (``"sqrt(3)/2"``, ``"1/2 - 3*sqrt(2)/4"``; ``"0"`` for {})."""
    parts = []
    for m in sorted(a):
        c = a[m]
        if c == 0:
            continue
        sign = "-" if c < 0 else "+"
        p, q = abs(c.numerator), c.denominator
        if m == 1:
            body = str(p)
        else:
            body = f"sqrt({m})" if p == 1 else f"{p}*sqrt({m})"
        if q != 1:
            body = f"{body}/{q}"
        parts.append((sign, body))
    if not parts:
        return "0"
    text = ("-" if parts[0][0] == "-" else "") + parts[0][1]
    return text + "".join(f" {sg} {b}" for sg, b in parts[1:])


def exact_surd(expr: Expr):
    """The exact value of ``expr`` as a sum of c sqrt(m) (c rational, m squarefree): ``{m: c}``, else None.

    Covers numbers, + - * /, integer powers and square roots of rationals
    (``sqrt(3)/2``, ``1/sqrt(2)``, ``(1/2)**(1/2)``): enough to get exact Gram
    matrices of lattices given with such entries. Anything else (pi, cos, nested
    roots, division by three or more terms) gives None.
    """

    def undefined(*_):
        raise _Undefined

    def num(q):
        return {1: q} if q != 0 else {}

    def rational(a):
        if any(m != 1 for m in a):
            raise _Undefined
        return a.get(1, Fraction(0))

    def root(a):
        q = rational(a)
        if q < 0:
            raise _Undefined
        if q == 0:
            return {}
        km = _squarefree(q.numerator * q.denominator)  # sqrt(p/q) = sqrt(p q) / q
        if km is None:
            raise _Undefined
        k, m = km
        return {m: Fraction(k, q.denominator)}

    def mul(a, b):
        out = surd_mul(a, b)
        if out is None:
            raise _Undefined
        return out

    def func(f, a):
        if f != "sqrt":
            raise _Undefined
        return root(a)

    def op(o, a, b):
        if o in "+-":
            out = dict(a)
            for m, c in b.items():
                out[m] = out.get(m, Fraction(0)) + (c if o == "+" else -c)
            return {m: c for m, c in out.items() if c != 0}
        if o == "*":
            return mul(a, b)
        if o == "/":
            inv = _surd_inv(b)
            if inv is None:
                raise _Undefined
            return mul(a, inv)
        e = rational(b)  # a ** e
        if e.denominator == 1 and abs(e) <= MAX_INT_EXPONENT:
            base = a if e >= 0 else _surd_inv(a)
            if base is None:
                raise _Undefined
            out = {1: Fraction(1)}
            for _ in range(int(abs(e))):
                out = mul(out, base)
            return out
        if e.denominator == 2 and abs(e) <= MAX_INT_EXPONENT:
            return op("**", root(a), {1: Fraction(int(e * 2))})
        raise _Undefined

    try:
        return fold(expr.node, num, undefined, undefined, func, op)
    except (_Undefined, ZeroDivisionError):
        return None


_NUMBER = re.compile(r"^\s*([+-]?)\s*([0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE]([+-]?[0-9]{1,3}))?\s*(?:/\s*([0-9]+)\s*)?$")


def parse_number(text, name="value") -> Fraction:
    """A strict number: an integer, a decimal (``1.5``, ``2e-3``) or a fraction ``p/q``, exactly.

    The grammar is a regular expression; nothing is evaluated.

    Examples
    --------
    >>> parse_number("5/2")
    Fraction(5, 2)
    >>> parse_number("1.5")
    Fraction(3, 2)
    """
    if isinstance(text, Fraction):
        return text
    if isinstance(text, bool):
        raise ParameterError(name, f"must be a number or a fraction p/q, got {text!r}")
    if isinstance(text, numbers.Integral):
        return Fraction(int(text))
    if isinstance(text, numbers.Rational):
        return Fraction(int(text.numerator), int(text.denominator))
    if isinstance(text, numbers.Real):
        x = float(text)
        if not math.isfinite(x):
            raise ParameterError(name, f"must be finite, got {text!r}")
        return Fraction(repr(x)) if "e" not in repr(x) else Fraction(x)
    if not isinstance(text, str) or len(text) > 64:
        raise ParameterError(name, f"must be a number or a fraction p/q, got {text!r}"[:200])
    m = _NUMBER.match(text)
    if not m:
        raise ParameterError(name, f"must be a number or a fraction p/q (e.g. 3/2 or 1.5), got {text!r}")
    value = Fraction(m.group(2))
    if m.group(3):
        e = int(m.group(3))
        value *= Fraction(10) ** e
    if m.group(4):
        q = int(m.group(4))
        if q == 0:
            raise ParameterError(name, f"division by zero in {text!r}")
        value /= q
    return -value if m.group(1) == "-" else value
