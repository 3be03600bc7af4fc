"""Where the runs of a synthesis start: spread pairs, the shape's own seeds, given fractions.

Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import functools
import math
import weakref

import numpy as np

from .. import checks
from .._kernels.brute import seed_pairs
from .._kernels.curve import frames_batch

__all__ = ["spread_starts", "shape_seeds", "default_starts", "check_start_fractions",
           "start_fractions",
           "DEFAULT_STARTS", "SEEDED_SPREAD", "SEED_SAMPLES", "SEED_COUNT", "SEED_GAP"]

#: Number of spread starts when neither ``start`` nor ``starts`` is given.
DEFAULT_STARTS = 32
#: The default search runs this many spread starts and the shape's own seeds
#: (:func:`shape_seeds`): the best pairs of this many samples ...
SEEDED_SPREAD = 16
SEED_SAMPLES = 64
#: ... at most this many of them ...
SEED_COUNT = 16
#: ... each at least this many samples from the others.
SEED_GAP = 2

_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


def spread_starts(n: int) -> np.ndarray:
    """``n`` start pairs spread over the torus of contact fractions.

    ``f1 = (i + 1/2) / n`` and ``f2 = f1 + 1/4 + frac(i * golden) / 2``: every
    part of the contour is a first contact once, the second contact is across
    the contour, and no two pairs are symmetric (symmetric starts can sit on
    saddles of ``V``).

    Parameters
    ----------
    n : int

    Returns
    -------
    ndarray of shape (n, 2)
        Fractions of the perimeter in ``[0, 1)``.
    """
    return _spread(checks.integer(n, "starts")).copy()


def _spread(n: int) -> np.ndarray:
    """:func:`spread_starts` of a checked ``n`` (read-only), computed once for up to
    1024 starts."""
    return _spread_small(n) if n <= 1024 else _spread_pairs(n)


@functools.lru_cache(maxsize=32)
def _spread_small(n: int) -> np.ndarray:
    return _spread_pairs(n)


def _spread_pairs(n: int) -> np.ndarray:
    i = np.arange(n)
    f1 = (i + 0.5) / n
    f2 = f1 + 0.25 + 0.5 * np.mod(i * _GOLDEN + 0.5 / n, 1.0)
    out = np.mod(np.column_stack([f1, f2]), 1.0)
    out.setflags(write=False)
    return out


def check_start_fractions(value, name: str) -> np.ndarray:
    """Start pairs as fractions of the perimeter: ``(2,)`` or ``(B, 2)`` in ``[0, 1)``,
    the two contacts of each pair apart. Returns ``(B, 2)``."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected fractions of the perimeter in [0, 1)") from None
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 1:
        raise ValueError(f"{name}: wrong shape {np.shape(value)}, expected (2,) or (B, 2)")
    if not np.isfinite(arr).all() or arr.min() < 0.0 or arr.max() >= 1.0:
        raise ValueError(f"{name}: fractions must lie in [0, 1)")
    gap = np.abs(arr[:, 0] - arr[:, 1])
    if np.minimum(gap, 1.0 - gap).min() < 1e-9:
        raise ValueError(f"{name}: the two contacts of a start must differ")
    return arr


def start_fractions(start, starts) -> np.ndarray:
    """The start fractions ``(B, 2)`` of :func:`fcgrasp.synthesize`'s ``start`` or ``starts``
    (``starts`` an int: that many :func:`spread_starts`; neither: :data:`DEFAULT_STARTS`)."""
    if start is not None and starts is not None:
        raise ValueError("start: give either start or starts, not both")
    if start is not None:
        pair = _plain_start(start)
        if pair is not None:
            return np.array([pair])
        fractions = check_start_fractions(start, "start")
        if fractions.shape[0] != 1:
            raise ValueError(f"start: wrong shape {np.shape(start)}, expected (2,)")
        return fractions
    if type(starts) is int and starts >= 1:  # checked
        return _spread(starts)
    if starts is None or isinstance(starts, (int, np.integer)) and not isinstance(starts, bool):
        return _spread(DEFAULT_STARTS if starts is None else checks.integer(starts, "starts"))
    return check_start_fractions(starts, "starts")


def _plain_start(start):
    """A start given as two plain numbers that pass :func:`check_start_fractions`, as a
    tuple of two floats; else None (that check then runs and says what is wrong)."""
    if type(start) not in (tuple, list) or len(start) != 2:
        return None
    a, b = start
    if type(a) not in (float, int) or type(b) not in (float, int):
        return None
    a, b = float(a), float(b)
    gap = abs(a - b)
    if not (0.0 <= a < 1.0 and 0.0 <= b < 1.0) or min(gap, 1.0 - gap) < 1e-9:
        return None
    return a, b


def shape_seeds(contour, problem, *, samples: int = SEED_SAMPLES,
                count: int = SEED_COUNT) -> np.ndarray:
    """Start pairs from the shape: the best pairs of a coarse all-pairs pass.

    The ``samples (samples - 1) / 2`` pairs of ``samples`` points uniform in
    arc length are ranked by their worse friction-cone angle, within the
    problem's opening limits; the best ``count`` that lie in different basins
    (each suppresses the pairs within :data:`SEED_GAP` samples of it) become
    starts, so that the control law refines the grasps a brute-force search
    would find instead of hoping to fall into their basins.

    Returns
    -------
    ndarray of shape (m, 2)
        Fractions of the perimeter, ``m <= count``.
    """
    return _seeds(contour, int(samples), int(count), *_opening_limits(contour, problem)).copy()


def default_starts(contour, problem) -> np.ndarray:
    """The default search's starts: :data:`SEEDED_SPREAD` spread starts, then the
    :func:`shape_seeds`; computed once per contour and opening limits (read-only)."""
    lo, hi = _opening_limits(contour, problem)
    memo = _memo(contour)
    key = ("default", lo, hi)
    out = memo.get(key)
    if out is None:
        out = np.vstack([_spread(SEEDED_SPREAD), _seeds(contour, SEED_SAMPLES, SEED_COUNT,
                                                        lo, hi)])
        out.setflags(write=False)
        if len(memo) < 16:
            memo[key] = out
    return out


def _opening_limits(contour, problem) -> tuple:
    """The smallest and largest opening of a grasp of ``problem`` on ``contour``."""
    lo = problem.min_distance(contour)
    hi = np.inf
    for c in problem.hard:
        if c.name == "max_opening":
            hi = c.d_max
        elif c.name == "min_opening":
            lo = max(lo, c.d_min)
    return float(lo), float(hi)


#: Shape seeds by contour (a contour does not change), then by what they depend on.
_SEEDS = weakref.WeakKeyDictionary()


def _memo(contour) -> dict:
    memo = _SEEDS.get(contour)
    if memo is None:
        memo = _SEEDS[contour] = {}
    return memo


def _seeds(contour, samples: int, count: int, lo: float, hi: float) -> np.ndarray:
    """:func:`shape_seeds` of its checked values, computed once per contour (read-only)."""
    memo = _memo(contour)
    key = (samples, count, lo, hi)
    out = memo.get(key)
    if out is None:
        frac = np.arange(samples) / samples
        frames = frames_batch(frac * contour.length, contour.curve)
        out = frac[seed_pairs(frames, lo, hi, count, SEED_GAP)]
        out.setflags(write=False)
        if len(memo) < 16:
            memo[key] = out
    return out
