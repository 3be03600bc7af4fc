"""Binary morphology by the 4-neighbour cross, by array shifts; its connected components.

The same sets as :func:`scipy.ndimage.binary_erosion`, ``binary_dilation`` and
``binary_opening`` with their default structure (the cross
``generate_binary_structure(2, 1)``) and ``border_value=0``: outside the image
is background, so erosion eats the border pixels. Each step is four shifted
logical operations over the mask, 10-30 times faster than SciPy's generic
structuring-element loop on the masks of a photo; the results are the same
bits (``tests/images/test_morphology.py`` checks them against SciPy). :func:`label` numbers
the components connected by the same cross, as :func:`scipy.ndimage.label` numbers them
(compiled, without the GIL: :func:`fcgrasp._kernels.masks.label4`), 5-10 times faster on
the small masks of a searched region, where SciPy's call costs more than its work.
Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import numpy as np

from .._kernels.masks import label4
from ..checks import integer

__all__ = ["erode", "dilate", "opening", "label"]


def _as_mask(mask, iterations):
    m = np.asarray(mask, dtype=bool)
    if m.ndim != 2:
        raise ValueError(f"mask: expected a 2-D mask, got shape {m.shape}")
    return m, integer(iterations, "iterations", low=0)


def dilate(mask, iterations: int = 1) -> np.ndarray:
    """``mask`` grown ``iterations`` times by the cross (a diamond of that radius).

    Parameters
    ----------
    mask : ndarray of bool, shape (rows, cols)
    iterations : int

    Returns
    -------
    ndarray of bool, shape (rows, cols)
        A new array.
    """
    m, k = _as_mask(mask, iterations)
    out = m.copy()
    for _ in range(k):
        src = out.copy()
        out[1:] |= src[:-1]
        out[:-1] |= src[1:]
        out[:, 1:] |= src[:, :-1]
        out[:, :-1] |= src[:, 1:]
    return out


def erode(mask, iterations: int = 1) -> np.ndarray:
    """``mask`` shrunk ``iterations`` times by the cross, outside the image counted as background.

    Parameters
    ----------
    mask : ndarray of bool, shape (rows, cols)
    iterations : int

    Returns
    -------
    ndarray of bool, shape (rows, cols)
        A new array.
    """
    m, k = _as_mask(mask, iterations)
    out = m.copy()
    for _ in range(k):
        src = out.copy()
        out[1:] &= src[:-1]
        out[:-1] &= src[1:]
        out[:, 1:] &= src[:, :-1]
        out[:, :-1] &= src[:, 1:]
        out[0] = out[-1] = False
        out[:, 0] = out[:, -1] = False
    return out


def opening(mask, iterations: int = 1) -> np.ndarray:
    """``dilate(erode(mask, iterations), iterations)``: what the cross's diamond fits into."""
    return dilate(erode(mask, iterations), iterations)


def label(mask):
    """``scipy.ndimage.label(mask)``, the same labels: the compiled
    :func:`~fcgrasp._kernels.masks.label4` (its parameters and returns) on any mask array.
    """
    labels, n = label4(np.ascontiguousarray(_as_mask(mask, 0)[0]))
    return labels, int(n)
