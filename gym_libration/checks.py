"""The one rule for numbers given by a user (keywords, scenario files, configs, gains) and the
two conversions of JSON's missing numbers.

:func:`check_number`: a real number (Python's or numpy's, e.g. ``np.float32``; not ``bool``,
not a string), finite, inside its interval; otherwise :class:`InputError` (the package's error
type, a ``ValueError``) naming the field and the allowed range;
:func:`check_array` is the same rule for an array of numbers (a reset state, an
action): real numbers only (no strings, ``bool`` or complex values), finite, of one shape.
:func:`finite_or_none` writes a non-finite figure as JSON ``null``;
:func:`none_as_inf` reads a ``null`` damping time back as ``inf`` (not settled).
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np


class InputError(ValueError):
    """A value given by a user that the package refuses: the message names the field (the
    keyword, the file and its entry, the flag) and the allowed range or form. A
    ``ValueError``, so that ``except ValueError`` still catches it."""


def shown(value: Any, width: int = 120) -> str:
    """``repr(value)`` for a message, cut to ``width`` characters; an integer too long to print
    (or too large for a float) is written by its size."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 1000:
        return f"{'-' if value < 0 else ''}<an integer of about {int(value.bit_length() * 0.30103)} digits>"
    try:
        text = repr(value)
    except ValueError:  # e.g. an integer beyond sys.get_int_max_str_digits() inside
        text = f"<{type(value).__name__} that does not print>"
    text = " ".join(text.split())  # one line (a masked array's repr has several)
    return text if len(text) <= width else text[:width - 3] + "..."


def interval(lo: float, hi: float, lo_open: bool = False, hi_open: bool = False) -> str:
    """``[lo, hi]`` with ``(``/``)`` for open ends, as the error messages write it."""
    return f"{'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"


def check_number(name: str, value: Any, lo: float = -math.inf, hi: float = math.inf,
                 lo_open: bool = False, hi_open: bool = False) -> float:
    """``float(value)``, or :class:`InputError` naming ``name`` and the allowed range.

    :param name: the field as the user wrote it (``"K"``, ``"field 'K'"``, ``"--kp1"``).
    :param value: a real number: ``int``, ``float`` or a numpy scalar; ``bool``, strings,
        arrays and other objects are refused, as are NaN, ±inf and integers too large for a
        float (``10**400``).
    :param lo: lower end. :param hi: upper end (infinite ends are open whatever the flags).
    :param lo_open: ``lo`` excluded. :param hi_open: ``hi`` excluded.
    """
    allowed = interval(lo, hi, lo_open or math.isinf(lo), hi_open or math.isinf(hi))
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise InputError(f"{name} must be a real number in {allowed}, got {shown(value)}")
    try:
        v = float(value)
    except OverflowError:  # an int beyond float range: not a finite number
        raise InputError(f"{name}={shown(value)} must be a finite number in {allowed}"
                         ) from None
    given = value if type(value) in (int, float) else v  # numpy scalars as plain floats
    if not math.isfinite(v):
        raise InputError(f"{name}={given!r} must be a finite number in {allowed}")
    if (v <= lo if lo_open else v < lo) or (v >= hi if hi_open else v > hi):
        raise InputError(f"{name}={shown(given)} is outside the allowed range {allowed}")
    return v


def check_array(name: str, value: Any, shape: tuple[int, ...] | None = None,
                what: str = "", finite: bool = True) -> np.ndarray:
    """``value`` as a float64 array, or :class:`InputError` naming ``name``: the rule of
    :func:`check_number` for every entry (a real number: ``int``, ``float`` or a numpy real;
    not ``bool``, not a string, not complex; finite), and the ``shape`` when given. A numpy
    masked array with masked entries is refused (its mask would be ignored).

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
    if isinstance(value, np.ma.MaskedArray) and np.ma.getmaskarray(value).any():
        raise InputError(f"{name} must be {want}, got a masked array with "
                         f"{int(np.ma.getmaskarray(value).sum())} masked entries: {shown(value)}")
    try:
        a = np.asarray(value)
    except (ValueError, TypeError, OverflowError):  # ragged nesting, e.g. SB3's (action, state)
        raise InputError(f"{name} must be {want}, got {shown(value)}") from None
    if not isinstance(value, np.ndarray) and a.dtype.kind in "iuf" and a.size:
        # a list may mix booleans into numbers ([0, True] is an int array): look at the entries
        if any(isinstance(v, (bool, np.bool_)) for v in np.asarray(value, dtype=object).ravel()):
            raise InputError(f"{name} must be {want}, got booleans: {shown(value)}")
    if a.dtype.kind == "O":  # mixed objects: each entry must pass the scalar rule
        try:
            a = np.array([check_number(name, v) for v in a.ravel()], dtype=np.float64
                         ).reshape(a.shape)
        except ValueError:
            raise InputError(f"{name} must be {want}, got {shown(value)}") from None
    if a.dtype.kind not in "iuf":  # b: bool, U/S: strings, c: complex, V/M/m: others
        kind = {"b": "booleans", "U": "strings", "S": "bytes", "c": "complex numbers"}.get(
            a.dtype.kind, f"dtype {a.dtype}")
        raise InputError(f"{name} must be {want}, got {kind}: {shown(value)}")
    a = a.astype(np.float64)
    if shape is not None and a.shape != tuple(shape):
        raise InputError(f"{name} must be {want}, got shape {a.shape}: {shown(value)}")
    if finite and not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be {want} (no NaN or inf), got {shown(value)}")
    return a


def finite_or_none(v: float) -> float | None:
    """``float(v)``, or ``None`` (JSON ``null``) when ``v`` is NaN or ±inf."""
    return float(v) if math.isfinite(v) else None


def none_as_inf(v: float | None) -> float:
    """``float(v)``, or ``inf`` for ``None`` (a ``null`` damping time: not settled)."""
    return math.inf if v is None else float(v)
