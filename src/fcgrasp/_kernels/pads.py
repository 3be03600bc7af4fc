"""Flat pads against an object's boundary, compiled: the pad fit of a parallel-jaw gripper.

Used by :func:`fcgrasp.gripper.fit.pad_fit`, which documents the test. One
pass over the boundary samples per contact: a contact pair's pads see a few
hundred to a few thousand samples, and a direct loop beats building neighbour
lists (a k-d tree's ball queries cost ~40x more at these sizes).
Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["pad_strips"]


@numba.njit(cache=True)
def pad_strips(samples, p, c, half_jaw, back, tol, alpha, spacing, face):
    """The strip of each pad: what stands proud of its contact, and its contact length.

    Parameters
    ----------
    samples : ndarray of shape (M, 2)
        The boundary, in order.
    p, c : ndarray of shape (n, 2)
        Contacts and their closing directions (unit: into the object).
    half_jaw : float
        Half the pad's width: the strip is ``|across| <= half_jaw``.
    back : float
        Clearance + jaw depth: the jaw's body reaches ``along >= -back``.
    tol : float
        Contact tolerance.
    alpha : float
        Friction-cone half-angle; ``< 0``: no tilted-face allowance.
    spacing : float
        Mean distance between consecutive samples.
    face : float
        How far along the boundary from the contact the first touch may lie and
        still be on the contact's own face (one pad width).

    Returns
    -------
    fits : ndarray of bool, shape (n,)
    protrusion : ndarray of shape (n,)
    length : ndarray of shape (n,)
    """
    n = p.shape[0]
    m = samples.shape[0]
    fits = np.empty(n, dtype=np.bool_)
    protrusion = np.empty(n)
    length = np.empty(n)
    for k in range(n):
        px, py, cx, cy = p[k, 0], p[k, 1], c[k, 0], c[k, 1]
        best = 0.0          # what stands proud: max(0, -along) over the jaw's body
        first = -1          # the most proud sample (the first the pad touches)
        first_across = 0.0
        lo = 0.0
        hi = 0.0
        own = 0
        own_d = np.inf
        for j in range(m):
            rx, ry = samples[j, 0] - px, samples[j, 1] - py
            d = rx * rx + ry * ry
            if d < own_d:
                own_d = d
                own = j
            along = rx * cx + ry * cy
            across = ry * cx - rx * cy
            if abs(across) > half_jaw:
                continue
            if along >= -back and -along > best:
                best = -along
                first = j
                first_across = across
            if abs(along) <= tol:
                lo = min(lo, across)
                hi = max(hi, across)
        ok = best <= tol
        if not ok and alpha >= 0.0 and first >= 0:
            tilt = math.atan2(best, abs(first_across))
            steps = abs(first - own)
            steps = min(steps, m - steps)
            ok = tilt <= alpha and steps * spacing <= face
        fits[k] = ok
        protrusion[k] = best
        length[k] = hi - lo
    return fits, protrusion, length
