"""The generator: argument order, joint CSE, validation, printing, module files.

How it works
------------
A :class:`KernelSpec` names a function, its arguments (SymPy symbols, in the
order of the generated signature) and its outputs (name, expression). The
:class:`Generator` checks that every free symbol of every output is an
argument, runs one joint :func:`sympy.cse` over all outputs of a kernel (with
deterministic ``x0, x1, ...`` names), and prints straight-line assignments with
a printer (NumPy for the kernels, mpmath for the 50-digit reference path).
NumPy outputs are broadcast to the common shape of the arguments, so a
constant output keeps the array shape. Module text is deterministic for a
given SymPy version; its header (:mod:`yieldphonon._header`) records the
generator version, the SymPy version, the key of its inputs and a hash of the
body. Staleness is checked by regenerating in memory and comparing the text
(:func:`yieldphonon.codegen.targets.check`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from yieldphonon._header import header
from yieldphonon.codegen.printer import KernelMpmathPrinter, KernelNumPyPrinter
from yieldphonon.model.kernels import GENERATOR_VERSION

_NUMPY_PRELUDE = '''
import numpy


def _safe_div(a, b):
    """a / b, and 0 where b == 0 (there a == 0 too: the k = 0 mode)."""
    q = numpy.true_divide(a, b)
    if numpy.ndim(q) == 0:
        return q if b != 0 else 0.0
    q[numpy.asarray(b) == 0] = 0.0
    return q


def _shaped(outs, *args):
    """Broadcast every output to the common shape of the arguments (0-d -> float)."""
    first = args[0].shape if type(args[0]) is numpy.ndarray else ()
    if first:  # the common case, checked without numpy.shape: arguments and outputs arrays of one shape
        for x in args[1:] + tuple(outs):
            if type(x) is not numpy.ndarray or x.shape != first:
                break
        else:
            return tuple(outs)
    shape = numpy.shape(args[0]) if len(args) == 1 else numpy.broadcast_shapes(*(numpy.shape(a) for a in args))
    if shape and all(numpy.shape(o) == shape for o in outs):
        return tuple(outs)
    res = []
    for o in outs:
        if shape == ():
            res.append(float(o))
        elif numpy.shape(o) != shape:
            res.append(numpy.broadcast_to(numpy.asarray(o, dtype=float), shape).copy())
        else:
            res.append(o)
    return tuple(res)
'''

_MPMATH_PRELUDE = '''
import mpmath


def _pos(x):
    return x if x > 0 else mpmath.mpf(0)


def _safe_div(a, b):
    return a / b if b != 0 else mpmath.mpf(0)


def _contact(x):
    return mpmath.mpf(1) if x > 0 else mpmath.mpf(0)
'''


@dataclass
class Call:
    """A stage that calls another generated function of the same module.

    Attributes
    ----------
    func : str
    args : list of sympy.Expr
    outputs : list of sympy.Symbol
        Names bound to the returned tuple.
    """

    func: str
    args: list
    outputs: list


@dataclass
class KernelSpec:
    """One generated function.

    Attributes
    ----------
    name : str
    args : list of sympy.Symbol
        Signature order.
    outputs : list of (str, sympy.Expr)
    doc : str
        The docstring body (numpydoc).
    """

    name: str
    args: list
    outputs: list
    doc: str = ""
    numpy: bool = True
    mpmath: bool = True
    stages: list = field(default_factory=list)
    """Optional list of stages, each a list of (sympy.Symbol, expr) assignments or
    a :class:`Call` of another kernel, computed before the outputs; later stages
    and the outputs may use the symbols of earlier ones. Staging keeps array work
    lean (e.g. Lambda's entries first, then its eigenvalues from them), which a
    single CSE does not find, and a Call reuses a kernel instead of repeating it."""


@dataclass
class Generator:
    """Prints :class:`KernelSpec` objects into a module."""

    backend: str = "numpy"
    cse: bool | None = None
    """Joint CSE (default: on for NumPy; off for mpmath, where a subexpression hoisted out of an untaken
    Piecewise branch would raise ZeroDivisionError instead of giving an unused inf)."""
    _printer: KernelNumPyPrinter | KernelMpmathPrinter = field(init=False, repr=False)

    def __post_init__(self):
        if self.backend not in ("numpy", "mpmath"):
            raise ValueError(f"backend must be 'numpy' or 'mpmath', got {self.backend!r}")
        if self.cse is None:
            self.cse = self.backend == "numpy"
        self._printer = KernelNumPyPrinter() if self.backend == "numpy" else KernelMpmathPrinter()

    @staticmethod
    def validate(spec: KernelSpec):
        """Every free symbol of every output must be an argument (or a stage symbol)."""
        allowed = set(spec.args)
        for stage in spec.stages:
            if isinstance(stage, Call):
                missing = set().union(*(sp.sympify(a, strict=True).free_symbols for a in stage.args)) - allowed
                if missing:
                    raise ValueError(f"kernel {spec.name}: call {stage.func} depends on {sorted(map(str, missing))}")
                allowed |= set(stage.outputs)
                continue
            for sym, expr in stage:
                missing = sp.sympify(expr, strict=True).free_symbols - allowed
                if missing:
                    raise ValueError(f"kernel {spec.name}: stage {sym} depends on {sorted(map(str, missing))}")
            allowed |= {sym for sym, _ in stage}
        for name, expr in spec.outputs:
            missing = sp.sympify(expr, strict=True).free_symbols - allowed
            if missing:
                raise ValueError(f"kernel {spec.name}: output {name} depends on {sorted(map(str, missing))}, not arguments")

    def _block(self, names, exprs, numbered):
        p = self._printer
        if self.cse:
            reps, reduced = sp.cse(exprs, symbols=numbered, optimizations=None, order="canonical")
        else:
            reps, reduced = [], exprs
        body = [f"{p._print(sym)} = {p._print(e)}" for sym, e in reps]
        body += [f"{n} = {p._print(e)}" for n, e in zip(names, reduced)]
        return body

    def function_source(self, spec: KernelSpec) -> str:
        """Source text of one function."""
        self.validate(spec)
        p = self._printer
        argnames = [p._print(a) for a in spec.args]
        lines = [f"def {spec.name}({', '.join(argnames)}):"]
        doc = spec.doc.strip("\n")
        lines.append('    """' + doc.replace("\n", "\n    ").rstrip() + "\n    \"\"\"")
        numbered = sp.numbered_symbols("x")
        body = []
        for stage in spec.stages:
            if isinstance(stage, Call):
                outs = ", ".join(p._print(s) for s in stage.outputs)
                body.append(f"{outs}, = {stage.func}({', '.join(p._print(a) for a in stage.args)})")
                continue
            body += self._block([p._print(sym) for sym, _ in stage], [sp.sympify(e, strict=True) for _, e in stage], numbered)
        outnames = [n for n, _ in spec.outputs]
        body += self._block(outnames, [sp.sympify(e, strict=True) for _, e in spec.outputs], numbered)
        if self.backend == "numpy":
            lines.append('    with numpy.errstate(invalid="ignore", divide="ignore", over="ignore"):')
            lines += ["        " + b for b in body]
            lines.append(f"    return _shaped(({', '.join(outnames)},), {', '.join(argnames)})")
        else:
            lines += ["    " + b for b in body]
            lines.append(f"    return ({', '.join(outnames)},)")
        return "\n".join(lines) + "\n"

    def module_source(self, specs, *, title: str, key: str, kind: str, constants: dict | None = None) -> str:
        """The whole module: header (:mod:`yieldphonon._header`), prelude, constants, functions."""
        parts = []
        for spec in specs:
            if (self.backend == "numpy" and spec.numpy) or (self.backend == "mpmath" and spec.mpmath):
                parts.append(self.function_source(spec))
        consts = ""
        for k, v in (constants or {}).items():
            consts += f"{k} = {v!r}\n"
        body = (
            f'"""{title}\n\nGenerated from the SymPy derivation in yieldphonon.symbolic; do not edit.\n"""\n'
            + (_NUMPY_PRELUDE if self.backend == "numpy" else _MPMATH_PRELUDE)
            + "\n"
            + consts
            + "\n\n"
            + "\n\n".join(parts)
        )
        return header(f"{kind}, backend {self.backend}", GENERATOR_VERSION, sp.__version__, key, body) + body
