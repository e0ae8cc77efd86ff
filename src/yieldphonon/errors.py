"""The package's exceptions, and the checks that raise them.

Hierarchy
---------
:class:`YieldphononError`
    Base of every error the package raises on purpose.
:class:`ParameterError` (also a :class:`ValueError`)
    An input is outside its valid range or malformed. ``.name`` is the
    parameter's public name: the argument name in Python (``"h"``,
    ``"potential"``), the flag as typed on the command line (``"--h"``).
:class:`ConvergenceError` (also an :class:`ArithmeticError`)
    A numerical method did not reach its tolerance. ``.method`` names the
    method and ``.tried`` says what it tried; the input was valid.
:class:`NoYieldError` (a :class:`ParameterError` on the strain path)
    The crystal does not yield by softening on the strain path asked for.

The command line maps :class:`ParameterError` to exit code 2 and
:class:`ConvergenceError` to exit code 3, each with a one-line message.
This module imports nothing but the standard library and NumPy.
"""

from __future__ import annotations

import math
import numbers

import numpy as np


class YieldphononError(Exception):
    """Base class of the package's errors."""


class ParameterError(YieldphononError, ValueError):
    """A parameter is outside its valid range.

    Parameters
    ----------
    name : str
        The parameter, as the user spelled it (``"h"``, ``"--N"``, ``"order"``).
    message : str
        What is wrong and what is valid, e.g. ``"must be in (0, 1), got 1.5"``.
    """

    def __init__(self, name: str, message: str):
        self.name = name
        self.message = message
        super().__init__(f"{name}: {message}")

    def renamed(self, name: str) -> "ParameterError":
        """The same error under another public name (a CLI flag for an argument)."""
        new = type(self).__new__(type(self))
        ParameterError.__init__(new, name, self.message)
        return new


class NoYieldError(ParameterError):
    """The crystal does not yield by softening on the requested strain path."""


class ConvergenceError(YieldphononError, ArithmeticError):
    """A numerical method did not reach its tolerance on valid input.

    Parameters
    ----------
    method : str
        The method (``"continuum yield (brentq on min_u lambda_min)"``).
    tried : str
        What it tried and how far it got.
    """

    def __init__(self, method: str, tried: str):
        self.method = method
        self.tried = tried
        super().__init__(f"{method}: {tried}")


def check_finite(name, value):
    """Return ``value`` if every element is a finite real number, else raise ParameterError.

    Complex input is refused (its imaginary part would be lost silently).
    """
    if type(value) is float:  # the common case, without NumPy
        if math.isfinite(value):
            return value
        raise ParameterError(name, f"must be finite, got {value!r}")
    if isinstance(value, (str, bytes)):
        raise ParameterError(name, f"must be a real number, got {value!r}")
    if np.iscomplexobj(value) or isinstance(value, complex):
        raise ParameterError(name, f"must be real, got a complex value {value!r}")
    arr = np.asarray(value)
    if arr.dtype == object:
        try:
            arr = arr.astype(float)
        except OverflowError:  # an int beyond the float range
            raise ParameterError(name, "must be finite, got an integer beyond the float range") from None
        except (TypeError, ValueError):
            raise ParameterError(name, f"must be a real number, got {value!r}") from None
    if arr.dtype == bool or not np.issubdtype(arr.dtype, np.number):
        raise ParameterError(name, f"must be a real number, got {value!r}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(name, f"must be finite, got {value!r}")
    return value


def check_real(name, value) -> float:
    """A finite real scalar as a float."""
    check_finite(name, value)
    if np.ndim(value) != 0:
        raise ParameterError(name, f"must be a single number, got an array of shape {np.shape(value)}")
    return float(value)


def check_open_interval(name, value, lo, hi):
    """Check ``lo < value < hi`` elementwise (and finiteness)."""
    check_finite(name, value)
    arr = np.asarray(value, dtype=float)
    if not np.all((arr > lo) & (arr < hi)):
        raise ParameterError(name, f"must be in ({lo:g}, {hi:g}), got {value!r}")
    return value


H_MIN = 1e-12
"""Smallest overlap h of a contact (the one h range of the package: H_MIN <= h < 1)."""


def check_h(value, name="h"):
    """The overlap parameter h of a contact potential: H_MIN <= h < 1 (as :class:`~yieldphonon.model.Model`)."""
    check_finite(name, value)
    arr = np.asarray(value, dtype=float)
    if not np.all((arr >= H_MIN) & (arr < 1)):
        raise ParameterError(name, f"must be in [{H_MIN:g}, 1), got {value!r}")
    return value


def check_positive(name, value):
    """Check ``value > 0`` elementwise (and finiteness)."""
    if type(value) is float and value > 0 and math.isfinite(value):  # the common case, without NumPy
        return value
    check_finite(name, value)
    if not np.all(np.asarray(value, dtype=float) > 0):
        raise ParameterError(name, f"must be > 0, got {value!r}")
    return value


def check_int(name, value, minimum=1, maximum=None):
    """An integer (not a bool, not a float with a fraction) in [minimum, maximum]."""
    rng = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum}]"
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        if isinstance(value, float) and math.isfinite(value) and value.is_integer() and abs(value) < 2**53:
            value = int(value)
        else:
            raise ParameterError(name, f"must be an integer {rng}, got {value!r}")
    if value < minimum or (maximum is not None and value > maximum):
        raise ParameterError(name, f"must be an integer {rng}, got {value!r}")
    return int(value)


def check_choice(name, value, choices):
    """``value`` must be one of ``choices`` (strings)."""
    if not isinstance(value, str) or value not in choices:
        raise ParameterError(name, f"must be one of {', '.join(map(str, choices))}, got {value!r}")
    return value
