"""Carrying contacts to a new contour by their place in the world (Section VI).

Arc length is invariant to translation and scaling but not to rotation, and an
outline traced from a new frame starts at an arbitrary point, so a contact's
old ``s`` means nothing on the next contour. A contact is carried instead to
the point of the new contour nearest to where it was:

1. a coarse pass over ``n`` samples uniform in the Fourier parameter ``u``
   (points only, with no trigonometric call: each harmonic is an entry of a
   table of ``cos, sin(2 pi j / 256)``, or, with many harmonics, all samples
   come from one FFT of size ``n``) picks the nearest sample;
2. safeguarded Newton steps in arc length on the slope of half the squared
   distance,

       f(s) = (p(s) - q) . tau(s) = 0,    f'(s) = 1 + kappa(s) (p(s) - q) . n(s)

   (``d tau / ds = kappa n``), polish it to machine precision inside the arc
   of the sample's two neighbours;
3. every other local minimum of the sampled distance that could hide a nearer
   point (closer than the polished distance plus ``0.75`` of its longer chord:
   a point of an arc is within half the arc's length of one of its ends) is
   polished too, and the nearest result kept. For a contact that moved little
   that happens only where the contour folds back within a sample spacing of
   it, so the usual cost is the coarse pass and a few Newton steps.

The result is the true nearest point unless the distance has several minima
between two samples (a feature of the contour finer than the sampling, and a
point farther from the contour than that feature): carried contacts are close
to the new contour, the case this is for.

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
