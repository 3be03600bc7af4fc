"""Carrying contacts to a new contour by their place in the world (Section VI).

Arc length is invariant to translation and scaling but not to rotation, and an
outline traced from a new frame starts at an arbitrary point, so a contact's
old ``s`` means nothing on the next contour: a contact is carried instead to
the point of the new contour nearest to where it was -- a coarse pass over
samples, then safeguarded Newton steps, and every other local minimum that
could hide a nearer point (the algorithm and its guarantee:
:mod:`fcgrasp._kernels.nearest`).

Both contacts share the coarse pass. The compiled search is
:mod:`fcgrasp._kernels.nearest`. Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import numpy as np

from .. import checks
from .._kernels.nearest import SAMPLES, nearest_batch

__all__ = ["nearest_arc_length", "check_samples", "DEFAULT_CARRY_SAMPLES"]

#: Samples of the coarse pass (one of ``SAMPLES``).
DEFAULT_CARRY_SAMPLES = 64


def check_samples(samples) -> int:
    """Validate a number of coarse samples: 16, 32, 64, 128 or 256."""
    valid = SAMPLES
    if isinstance(samples, bool) or samples not in valid:
        raise ValueError(f"samples: expected one of {', '.join(map(str, valid))}, "
                         f"got {samples!r}")
    return int(samples)


def nearest_arc_length(contour, points, *, samples: int = DEFAULT_CARRY_SAMPLES):
    """Arc lengths of the points of ``contour`` nearest to ``points``.

    Parameters
    ----------
    contour : Contour
    points : array_like of shape (M, 2) or (2,)
        World points ``(x, y)``.
    samples : int
        Samples of the coarse pass: 16, 32, 64, 128 or 256.

    Returns
    -------
    ndarray of shape (M,), or float for one point
        In ``[0, L)``.

    Examples
    --------
    >>> from fcgrasp.shapes import ellipse
    >>> e = ellipse(3.0, 2.0)
    >>> s = nearest_arc_length(e, [[3.5, 0.0], [0.0, -1.0]])
    >>> bool(abs(s[0]) < 1e-12), bool(abs(s[1] - 0.75 * e.length) < 1e-9)
    (True, True)
    """
    single = np.ndim(points) == 1
    q = checks.points(np.atleast_2d(points) if single else points, "points")
    check_samples(samples)
    s = nearest_batch(q, contour.curve, int(samples))
    return float(s[0]) if single else s
