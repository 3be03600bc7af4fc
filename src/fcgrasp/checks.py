"""The argument checks: one family for the whole library.

Every public function validates its arguments with these before any work
starts. Each check returns the value in its canonical type (``float``,
``int``, a float64 array, ...) and raises :class:`ValueError` whose message
starts with the argument's name and says what was expected and what came::

    max_iter: expected an integer >= 1, got 0

The command line maps the argument's name to its flag (``max_iter`` ->
``--max-iter``), so the library never writes a flag or a metavariable.
``bool`` is never a number here (``True`` is not 1), and numpy scalars are
numbers (``np.float32(0.5)`` is accepted wherever ``0.5`` is).
"""

from __future__ import annotations

import math
import numbers

import numpy as np

__all__ = ["number", "positive", "non_negative", "in_range", "integer", "fraction",
           "boolean", "one_of", "points", "instance"]


def _is_number(value) -> bool:
    return (isinstance(value, (numbers.Real, np.integer, np.floating))
            and not isinstance(value, (bool, np.bool_)))


def number(value, name: str) -> float:
    """A finite real number, as ``float``."""
    if not _is_number(value) or not math.isfinite(float(value)):
        raise ValueError(f"{name}: expected a finite number, got {value!r}")
    return float(value)


def positive(value, name: str) -> float:
    """A finite number ``> 0``, as ``float``."""
    if not _is_number(value) or not math.isfinite(float(value)) or not float(value) > 0.0:
        raise ValueError(f"{name}: expected a positive number, got {value!r}")
    return float(value)


def non_negative(value, name: str) -> float:
    """A finite number ``>= 0``, as ``float``."""
    if not _is_number(value) or not math.isfinite(float(value)) or not float(value) >= 0.0:
        raise ValueError(f"{name}: expected a number >= 0, got {value!r}")
    return float(value)


def in_range(value, name: str, low: float, high: float, *, closed: str = "left") -> float:
    """A number in an interval, as ``float``.

    Parameters
    ----------
    closed : {"left", "right", "both", "neither"}
        Which ends belong to the interval; default ``[low, high)``.
    """
    lo_ok = {"left": True, "both": True, "right": False, "neither": False}[closed]
    hi_ok = {"right": True, "both": True, "left": False, "neither": False}[closed]
    text = f"{'[' if lo_ok else '('}{low:g}, {high:g}{']' if hi_ok else ')'}"
    if not _is_number(value):
        raise ValueError(f"{name}: expected a number in {text}, got {value!r}")
    v = float(value)
    inside = ((v >= low) if lo_ok else (v > low)) and ((v <= high) if hi_ok else (v < high))
    if not inside:
        raise ValueError(f"{name}: expected a number in {text}, got {value!r}")
    return v


def integer(value, name: str, *, low: int = 1, high: int | None = None) -> int:
    """An integer in ``[low, high]``, as ``int`` (``3.0`` is not an integer here)."""
    what = f"an integer >= {low}" if high is None else f"an integer in [{low}, {high}]"
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Integral, np.integer)):
        raise ValueError(f"{name}: expected {what}, got {value!r}")
    v = int(value)
    if v < low or (high is not None and v > high):
        raise ValueError(f"{name}: expected {what}, got {value!r}")
    return v


def fraction(value, name: str) -> float:
    """A fraction of the perimeter in ``[0, 1)``."""
    if not _is_number(value) or not (0.0 <= float(value) < 1.0):
        raise ValueError(f"{name}: expected a fraction of the perimeter in [0, 1), got {value!r}")
    return float(value)


def boolean(value, name: str) -> bool:
    """``True`` or ``False`` (numpy booleans too), as ``bool``."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name}: expected True or False, got {value!r}")
    return bool(value)


def one_of(value, name: str, options, *, what: str = "value") -> str:
    """One of a list of names; the message says what they are and lists them
    (``law: unknown law 'fast', expected one of gradient, lm, tanh``)."""
    options = tuple(options)
    if not isinstance(value, str) or value not in options:
        raise ValueError(f"{name}: unknown {what} {value!r}, expected one of "
                         f"{', '.join(sorted(options))}")
    return value


def instance(value, name: str, cls, what: str | None = None):
    """An instance of ``cls`` (a type or a tuple of types)."""
    if not isinstance(value, cls):
        if what is None:
            types = cls if isinstance(cls, tuple) else (cls,)
            what = " or ".join(t.__name__ for t in types)
        raise ValueError(f"{name}: expected {what}, got {type(value).__name__}")
    return value


def points(value, name: str, *, shape=(None, 2), min_rows: int = 0) -> np.ndarray:
    """A real float64 array of a given shape, finite everywhere.

    Parameters
    ----------
    shape : tuple
        Expected shape; ``None`` matches any length on that axis. The default
        ``(None, 2)`` is a list of points ``(N, 2)``.
    min_rows : int
        Smallest length of the first axis.

    Returns
    -------
    ndarray, float64, C-contiguous
    """
    expected = "(" + ", ".join("N" if d is None else str(d) for d in shape) + \
        ("," if len(shape) == 1 else "") + ")"
    if value is None or isinstance(value, (str, bytes, dict)):
        raise ValueError(f"{name}: expected numbers of shape {expected}, "
                         f"got {type(value).__name__}")
    raw = np.asarray(value)
    if raw.dtype.kind == "c":
        raise ValueError(f"{name}: expected real numbers, got a complex array")
    if raw.dtype.kind not in "biuf":
        try:
            raw = raw.astype(float)
        except (TypeError, ValueError):
            raise ValueError(f"{name}: expected numbers of shape {expected}") from None
    if raw.ndim != len(shape) or any(d is not None and d != n for d, n in zip(shape, raw.shape)):
        raise ValueError(f"{name}: wrong shape {raw.shape}, expected {expected}")
    if raw.shape[0] < min_rows:
        raise ValueError(f"{name}: expected at least {min_rows} rows, got {raw.shape[0]}")
    arr = np.ascontiguousarray(raw, dtype=float)
    if not np.isfinite(arr).all():
        raise ValueError(f"{name}: contains NaN or infinite values")
    return arr
