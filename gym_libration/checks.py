"""The one rule for numbers given by a user (keywords, scenario files, configs, gains) and the
two conversions of JSON's missing numbers.

:func:`check_number`: a real number (Python's or numpy's, e.g. ``np.float32``; not ``bool``,
not a string), finite, inside its interval; otherwise ``ValueError`` naming the field and the
allowed range; :func:`check_array` is the same rule for an array of numbers (a reset state, an
action): real numbers only (no strings, ``bool`` or complex values), finite, of one shape.
:func:`finite_or_none` writes a non-finite figure as JSON ``null``;
:func:`none_as_inf` reads a ``null`` damping time back as ``inf`` (not settled).
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np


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


def check_array(name: str, value: Any, shape: tuple[int, ...] | None = None,
                what: str = "", finite: bool = True) -> np.ndarray:
    """``value`` as a float64 array, or ``ValueError`` naming ``name``: the rule of
    :func:`check_number` for every entry (a real number: ``int``, ``float`` or a numpy real;
    not ``bool``, not a string, not complex; finite), and the ``shape`` when given.

    :param name: the field as the user wrote it (``"reset option 'state'"``, ``"action"``).
    :param shape: the shape required (``None``: any).
    :param what: how the entries read in the message (``"[psi, dpsi, phi, dphi]"``).
    :param finite: refuse NaN and ±inf (``False``: the caller names the entry that is not).
    """
    if type(value) is np.ndarray and value.dtype.kind == "f" and (
            shape is None or value.shape == shape):  # the fast path (an env step, 1 µs)
        a = value.astype(np.float64)
        if not finite or np.isfinite(a).all():
            return a
    want = (f"{'' if shape is None else f'an array of shape {shape} of '}finite real numbers"
            f"{' ' + what if what else ''}")
    try:
        a = np.asarray(value)
    except (ValueError, TypeError):  # ragged nesting, e.g. SB3's (action, state) tuple
        raise ValueError(f"{name} must be {want}, got {value!r}") from None
    if not isinstance(value, np.ndarray) and a.dtype.kind in "iuf" and a.size:
        # a list may mix booleans into numbers ([0, True] is an int array): look at the entries
        if any(isinstance(v, (bool, np.bool_)) for v in np.asarray(value, dtype=object).ravel()):
            raise ValueError(f"{name} must be {want}, got booleans: {value!r}")
    if a.dtype.kind == "O":  # mixed objects: each entry must pass the scalar rule
        try:
            a = np.array([check_number(name, v) for v in a.ravel()], dtype=np.float64
                         ).reshape(a.shape)
        except ValueError:
            raise ValueError(f"{name} must be {want}, got {value!r}") from None
    if a.dtype.kind not in "iuf":  # b: bool, U/S: strings, c: complex, V/M/m: others
        kind = {"b": "booleans", "U": "strings", "S": "bytes", "c": "complex numbers"}.get(
            a.dtype.kind, f"dtype {a.dtype}")
        raise ValueError(f"{name} must be {want}, got {kind}: {value!r}")
    a = a.astype(np.float64)
    if shape is not None and a.shape != tuple(shape):
        raise ValueError(f"{name} must be {want}, got shape {a.shape}: {value!r}")
    if finite and not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be {want} (no NaN or inf), got {value!r}")
    return a


def finite_or_none(v: float) -> float | None:
    """``float(v)``, or ``None`` (JSON ``null``) when ``v`` is NaN or ±inf."""
    return float(v) if math.isfinite(v) else None


def none_as_inf(v: float | None) -> float:
    """``float(v)``, or ``inf`` for ``None`` (a ``null`` damping time: not settled)."""
    return math.inf if v is None else float(v)
