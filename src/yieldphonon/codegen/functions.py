"""SymPy functions with the semantics the kernels need, and how they print.

``Pos(x)`` is max(x, 0) (its derivative is ``Contact(x)``); ``Contact(x)`` is
the contact switch Theta(x) with Theta(0) = 0 (derivative taken as 0: the
kernels are evaluated away from the measure-zero contact surface);
``SafeDiv(a, b)`` is a / b with 0 where b = 0; ``Clip(x)`` clips to [-1, 1].
"""

import sympy as sp


class Contact(sp.Function):
    """Theta(x): 1 for x > 0, else 0."""

    nargs = 1

    def fdiff(self, argindex=1):
        return sp.Integer(0)

    @classmethod
    def eval(cls, x):
        if x.is_positive:
            return sp.Integer(1)
        if x.is_nonpositive:
            return sp.Integer(0)
        return None


class Pos(sp.Function):
    """max(x, 0)."""

    nargs = 1

    def fdiff(self, argindex=1):
        return Contact(self.args[0])

    @classmethod
    def eval(cls, x):
        if x.is_nonnegative:
            return x
        if x.is_negative:
            return sp.Integer(0)
        return None


class SafeDiv(sp.Function):
    """a / b, with 0 where b == 0 (used for omega_-^2 = 2 det / (tr + root) at k = 0)."""

    nargs = 2

    def fdiff(self, argindex=1):
        a, b = self.args
        return 1 / b if argindex == 1 else -a / b**2


class Clip(sp.Function):
    """min(max(x, -1), 1): the argument of acos in the 3x3 eigenvalue formula, guarded against rounding."""

    nargs = 1

    def fdiff(self, argindex=1):
        return sp.Integer(1)


class CopySign(sp.Function):
    """|x| with the sign of y (y = 0 counts as positive)."""

    nargs = 2


class Minimum(sp.Function):
    """Elementwise min(x, y)."""

    nargs = 2


class Maximum(sp.Function):
    """Elementwise max(x, y)."""

    nargs = 2
