"""Errors raised for bad input, and the checks that raise them.

Every check names the parameter and its valid range in a one-line message; the
command line turns a :class:`ParameterError` into that line and exit code 2.
This module imports nothing but the standard library and NumPy.
"""

from __future__ import annotations

import math
import numbers

import numpy as np


class ParameterError(ValueError):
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
        super().__init__(f"{name}: {message}")


def check_finite(name, value):
    """Return ``value`` if every element is finite, else raise ParameterError."""
    arr = np.asarray(value)
    if arr.dtype == object:
        try:
            arr = arr.astype(float)
        except (TypeError, ValueError):
            raise ParameterError(name, f"must be a real number, got {value!r}") from None
    if not np.issubdtype(arr.dtype, np.number) or np.iscomplexobj(arr):
        raise ParameterError(name, f"must be a real number, got {value!r}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(name, f"must be finite, got {value!r}")
    return value


def check_open_interval(name, value, lo, hi):
    """Check ``lo < value < hi`` elementwise (and finiteness)."""
    check_finite(name, value)
    arr = np.asarray(value, dtype=float)
    if not np.all((arr > lo) & (arr < hi)):
        raise ParameterError(name, f"must be in ({lo:g}, {hi:g}), got {value!r}")
    return value


def check_h(value, name="h"):
    """The overlap parameter h of a contact potential: 0 < h < 1."""
    return check_open_interval(name, value, 0.0, 1.0)


def check_positive(name, value):
    """Check ``value > 0`` elementwise (and finiteness)."""
    check_finite(name, value)
    if not np.all(np.asarray(value, dtype=float) > 0):
        raise ParameterError(name, f"must be > 0, got {value!r}")
    return value


def check_int(name, value, minimum=1):
    """An integer (not a bool, not a float with a fraction) >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        if isinstance(value, float) and math.isfinite(value) and value.is_integer():
            value = int(value)
        else:
            raise ParameterError(name, f"must be an integer >= {minimum}, got {value!r}")
    if value < minimum:
        raise ParameterError(name, f"must be an integer >= {minimum}, got {value!r}")
    return int(value)
