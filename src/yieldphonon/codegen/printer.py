"""Printers: SymPy expressions -> NumPy or mpmath source, with the package's functions."""

from __future__ import annotations

from sympy.printing.numpy import NumPyPrinter
from sympy.printing.pycode import MpmathPrinter


class KernelNumPyPrinter(NumPyPrinter):
    """NumPy printer (``numpy.`` prefix) that knows the functions of :mod:`.functions`."""

    def __init__(self, settings=None):
        super().__init__({"fully_qualified_modules": True, **(settings or {})})

    def _print_Pos(self, expr):
        return f"numpy.maximum({self._print(expr.args[0])}, 0.0)"

    def _print_Contact(self, expr):
        return f"numpy.where(({self._print(expr.args[0])}) > 0, 1.0, 0.0)"

    def _print_SafeDiv(self, expr):
        return f"_safe_div({self._print(expr.args[0])}, {self._print(expr.args[1])})"

    def _print_Clip(self, expr):
        return f"numpy.clip({self._print(expr.args[0])}, -1.0, 1.0)"

    def _print_CopySign(self, expr):
        return f"numpy.copysign({self._print(expr.args[0])}, {self._print(expr.args[1])})"

    def _print_Minimum(self, expr):
        return f"numpy.minimum({self._print(expr.args[0])}, {self._print(expr.args[1])})"

    def _print_Maximum(self, expr):
        return f"numpy.maximum({self._print(expr.args[0])}, {self._print(expr.args[1])})"

    def _print_Piecewise(self, expr):
        """Nested ``numpy.where`` (``numpy.select`` costs ~100 us per call on small arrays: 9x a Hertz pair kernel).

        Same values: every branch is evaluated either way, the first true condition wins, and a Piecewise
        without a final ``True`` branch gives NaN where no condition holds.
        """
        args = list(expr.args)
        if args[-1].cond == True:  # noqa: E712 (SymPy's true)
            out = self._branch(args[-1].expr)
            args = args[:-1]
        else:
            out = "numpy.nan"
        for e, c in reversed(args):
            out = f"numpy.where({self._print(c)}, {self._branch(e)}, {out})"
        return out

    def _branch(self, e):
        """A branch of a Piecewise; a number as a float literal (a float array, and ``where`` casts nothing: ~3 k
        instructions a call)."""
        return repr(float(e)) if e.is_Number else self._print(e)


class KernelMpmathPrinter(MpmathPrinter):
    """mpmath printer that knows the functions of :mod:`.functions` (scalar arguments)."""

    def __init__(self, settings=None):
        super().__init__({"fully_qualified_modules": True, **(settings or {})})

    def _print_Pos(self, expr):
        a = self._print(expr.args[0])
        return f"_pos({a})"

    def _print_Contact(self, expr):
        a = self._print(expr.args[0])
        return f"_contact({a})"

    def _print_SafeDiv(self, expr):
        return f"_safe_div({self._print(expr.args[0])}, {self._print(expr.args[1])})"

    def _print_Clip(self, expr):
        return f"max(mpmath.mpf(-1), min(mpmath.mpf(1), {self._print(expr.args[0])}))"

    def _print_CopySign(self, expr):
        x, y = self._print(expr.args[0]), self._print(expr.args[1])
        return f"(abs({x}) if ({y}) >= 0 else -abs({x}))"

    def _print_Minimum(self, expr):
        return f"min({self._print(expr.args[0])}, {self._print(expr.args[1])})"

    def _print_Maximum(self, expr):
        return f"max({self._print(expr.args[0])}, {self._print(expr.args[1])})"
