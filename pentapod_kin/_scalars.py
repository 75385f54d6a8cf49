"""Checks for scalar options: one rule for every entry point of the package.

A scalar option is a real number (or an integer, or one of a few names)
that a caller passes by keyword. The rule, everywhere:

- ``bool`` is not a number here (``dt=True`` is a mistake, not ``dt=1.0``);
- strings, None, complex numbers and arrays of more than one value are
  refused, and so are NaN and infinities unless a range says otherwise;
- a value outside the accepted range is refused, the range named;
- every refusal is a ``ValueError`` whose message starts with the option's
  name and ends with the value received, so one line tells the user what to
  change.

The functions return the checked value as a plain ``float`` (or ``int``,
``str``), so a NumPy scalar becomes a Python one.
"""

from __future__ import annotations

import math
import numbers
import operator
import reprlib
from collections.abc import Iterable
from typing import Any

import numpy as np

__all__ = ["integer", "leg_indices", "non_negative", "one_of", "positive", "real"]


#: Short reprs for messages: a huge or deeply nested value is summarised, never recursed into.
_SHORT = reprlib.Repr()
_SHORT.maxlevel, _SHORT.maxstring, _SHORT.maxother, _SHORT.maxlong = 3, 60, 80, 40


def _received(value: Any) -> str:
    """``value`` for an error message, cut short: a user may pass anything."""
    text = _SHORT.repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _as_real(value: Any, name: str) -> float:
    """``value`` as a float, refusing bools and non-numbers."""
    kind = type(value)
    if kind is float or kind is int or kind is np.float64:  # the common case, fast
        try:
            return float(value)
        except OverflowError:  # an integer too large for a float
            raise ValueError(f"{name} must be a real number of float range, got "
                             f"{_received(value)}") from None
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be a real number, not a bool, got {value!r}")
    if isinstance(value, np.ndarray) and value.shape == ():
        value = value[()]
    if not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a real number, got {_received(value)}")
    try:
        return float(value)
    except (OverflowError, ValueError):  # an integer too large for a float
        raise ValueError(f"{name} must be a real number of float range, got "
                         f"{_received(value)}") from None


def _interval(low: float, high: float, low_open: bool, high_open: bool) -> str:
    left = "(" if low_open else "["
    right = ")" if high_open else "]"
    return f"{left}{low:g}, {high:g}{right}"


def real(value: Any, name: str, *, low: float = -math.inf, high: float = math.inf,
         low_open: bool = False, high_open: bool = False) -> float:
    """Check a finite real option inside ``[low, high]`` (ends open where asked).

    Parameters
    ----------
    value : Any
        What the caller passed.
    name : str
        The option's name, for the message.
    low, high : float
        The accepted range; infinite ends are open.
    low_open, high_open : bool
        Whether ``low``/``high`` themselves are refused.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        If ``value`` is a bool, not a real number, NaN, infinite or out of
        range.
    """
    v = _as_real(value, name)
    if not math.isfinite(v) or v < low or v > high or (low_open and v == low) or (
            high_open and v == high):
        raise ValueError(f"{name} must be {_accepted(low, high, low_open, high_open)}, got "
                         f"{_received(value)}")
    return v


def _accepted(low: float, high: float, low_open: bool, high_open: bool) -> str:
    """Say the accepted range in words: 'a positive finite number', say."""
    if high == math.inf and low == 0.0:
        return "a positive finite number" if low_open else "a non-negative finite number"
    if high == math.inf and low == -math.inf:
        return "a finite number"
    return f"a finite number in {_interval(low, high, low_open, high_open)}"


def positive(value: Any, name: str, *, high: float = math.inf) -> float:
    """Check a finite option in ``(0, high]``; see :func:`real`."""
    return real(value, name, low=0.0, high=high, low_open=True)


def non_negative(value: Any, name: str, *, high: float = math.inf) -> float:
    """Check a finite option in ``[0, high]``; see :func:`real`."""
    return real(value, name, low=0.0, high=high)


def integer(value: Any, name: str, *, low: int | None = None, high: int | None = None) -> int:
    """Check an integer option inside ``[low, high]`` (either end may be None).

    Integral floats (``3.0``) are refused: a count typed as a float is a
    mistake worth saying.

    Raises
    ------
    ValueError
        If ``value`` is a bool, not an integer, or out of range.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be an integer, got {_received(value)}")
    v = int(value)
    if (low is not None and v < low) or (high is not None and v > high):
        lo = "-inf" if low is None else str(low)
        hi = "inf" if high is None else str(high)
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {_received(value)}")
    return v


def one_of(value: Any, name: str, choices: Iterable[str]) -> str:
    """Check that ``value`` is one of the strings ``choices``.

    Raises
    ------
    ValueError
        Naming the choices, if it is not.
    """
    options = tuple(choices)
    if not isinstance(value, str) or value not in options:
        raise ValueError(f"{name} must be one of {options}, got {_received(value)}")
    return value


def leg_indices(legs: Any, n_legs: int, name: str = "disabled_legs") -> tuple[int, ...]:
    """``legs`` as a sorted tuple of distinct leg indices, else ValueError naming them."""
    try:
        values = [operator.index(leg) for leg in legs]
    except TypeError:
        raise ValueError(f"{name} must be a sequence of leg indices, got {_received(legs)}"
                         ) from None
    if len(set(values)) != len(values) or not all(0 <= v < n_legs for v in values):
        raise ValueError(f"{name} must be distinct indices in [0, {n_legs}), got {values}")
    return tuple(sorted(values))
