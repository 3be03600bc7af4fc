"""With depth, the outline a gripper closes on: the object's cross-section at its grasp height.

Used by :func:`fcgrasp.images.photo.segment_photo`. Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import numpy as np

from .morphology import label
from .silhouette import _fill_holes

__all__ = ["grasp_section", "GRASP_HEIGHT", "TOP_PERCENTILE"]

#: With depth, a gripper coming down from above closes its pads at this fraction of the
#: object's height: the outline is the object's cross-section there (:func:`grasp_section`).
GRASP_HEIGHT = 0.5
#: The object's height is this percentile of its pixels' heights (a robust top: the
#: depth's spikes at edges are a few pixels).
TOP_PERCENTILE = 95


def grasp_section(mask, unfilled, height, threshold: float, *, fraction: float = GRASP_HEIGHT):
    """The object's cross-section at the height its gripper closes (``fraction`` of it).

    Seen from above through a lens, an object shows its top and, in perspective, the
    walls below it; a gripper coming down closes its pads at half its height, and
    touches only what reaches up to them. With the object solid below its top
    surface (a 2.5-D object), that is the part of the mask whose surface is at least
    that high: for a box standing up, its top face and the upper half of the walls in
    view; for a pen or a ball lying, all of it (their upper halves cover their
    outline). Pixels of unknown depth are kept; the largest piece is the section,
    its holes filled. An object whose half height is within the height threshold
    (flat at the depth's resolution) is its whole mask.

    Parameters
    ----------
    mask, unfilled : ndarray of bool, shape (rows, cols)
        The object, holes filled, and before they were filled.
    height : ndarray of float, shape (rows, cols)
        Height above the table in noise levels, NaN where unknown (:class:`TableFit`).
    threshold : float
        The depth cue's height threshold, noise levels.
    fraction : float
        Of the object's height (:data:`GRASP_HEIGHT`); 0: the whole mask.

    Returns
    -------
    mask, unfilled : ndarray of bool, shape (rows, cols)
    level : float or None
        The section's height in noise levels, ``None`` for the whole mask.
    """
    known = np.isfinite(height)
    inside = height[mask & known]
    if inside.size == 0:
        return mask, unfilled, None
    level = fraction * float(np.percentile(inside, TOP_PERCENTILE))
    if fraction <= 0 or level <= threshold:
        return mask, unfilled, None
    cut = mask & ~(known & (height < level))
    lab, n = label(cut)
    if n == 0:
        return mask, unfilled, None
    if n > 1:
        cut = lab == int(np.argmax(np.bincount(lab.ravel())[1:])) + 1
    cut = _fill_holes(cut)
    return cut, unfilled & cut, level
