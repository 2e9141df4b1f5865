"""The one rule for numbers given by a user (keywords, scenario files, configs, gains) and the
two conversions of JSON's missing numbers.

:func:`check_number`: a real number (Python's or numpy's, e.g. ``np.float32``; not ``bool``,
not a string), finite, inside its interval; otherwise ``ValueError`` naming the field and the
allowed range. :func:`finite_or_none` writes a non-finite figure as JSON ``null``;
:func:`none_as_inf` reads a ``null`` damping time back as ``inf`` (not settled).
"""

from __future__ import annotations

import math
import numbers
from typing import Any


def interval(lo: float, hi: float, lo_open: bool = False, hi_open: bool = False) -> str:
    """``[lo, hi]`` with ``(``/``)`` for open ends, as the error messages write it."""
    return f"{'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"


def check_number(name: str, value: Any, lo: float = -math.inf, hi: float = math.inf,
                 lo_open: bool = False, hi_open: bool = False) -> float:
    """``float(value)``, or ``ValueError`` naming ``name`` and the allowed range.

    :param name: the field as the user wrote it (``"K"``, ``"field 'K'"``, ``"--kp1"``).
    :param value: a real number: ``int``, ``float`` or a numpy scalar; ``bool``, strings,
        arrays and other objects are refused, as are NaN and ±inf.
    :param lo: lower end. :param hi: upper end (infinite ends are open whatever the flags).
    :param lo_open: ``lo`` excluded. :param hi_open: ``hi`` excluded.
    """
    allowed = interval(lo, hi, lo_open or math.isinf(lo), hi_open or math.isinf(hi))
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a real number in {allowed}, got {value!r}")
    v = float(value)
    shown = value if type(value) in (int, float) else v  # numpy scalars as plain floats
    if not math.isfinite(v):
        raise ValueError(f"{name}={shown!r} must be a finite number in {allowed}")
    if (v <= lo if lo_open else v < lo) or (v >= hi if hi_open else v > hi):
        raise ValueError(f"{name}={shown!r} is outside the allowed range {allowed}")
    return v


def finite_or_none(v: float) -> float | None:
    """``float(v)``, or ``None`` (JSON ``null``) when ``v`` is NaN or ±inf."""
    return float(v) if math.isfinite(v) else None


def none_as_inf(v: float | None) -> float:
    """``float(v)``, or ``inf`` for ``None`` (a ``null`` damping time: not settled)."""
    return math.inf if v is None else float(v)
