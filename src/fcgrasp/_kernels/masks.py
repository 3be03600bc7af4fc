"""Pixel masks, compiled: the exact Euclidean distance transform and a convex hull's area.

Used by :mod:`fcgrasp.images.objects` (strand pruning, the compactness of a candidate).
Both are exact in integers: the squared distances are those of
:func:`scipy.ndimage.distance_transform_edt` squared (whose square roots they give bit
for bit, ``sqrt`` being correctly rounded), and the hull's doubled area is the integer
the shoelace formula gives on integer vertices. Both release the GIL (the frames of a
video are segmented in two threads). Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["squared_distance", "hull_area2"]


@numba.njit(cache=True, nogil=True)
def squared_distance(mask):
    """Squared Euclidean distance of each pixel to the nearest ``False`` pixel.

    Meijster, Roerdink and Hesselink's two-pass algorithm (2000): per column the
    distance to the nearest background pixel of the column, then per row the lower
    envelope of the parabolas ``(x - i)^2 + g(i)^2``, all in integers.

    Parameters
    ----------
    mask : ndarray of bool, shape (rows, cols)

    Returns
    -------
    ndarray of int64, shape (rows, cols)
        0 on the ``False`` pixels. Without any ``False`` pixel every entry is at
        least ``(rows + cols)^2`` (no background within the array).
    """
    m, n = mask.shape
    inf = m + n
    g = np.empty((m, n), dtype=np.int64)
    for x in range(n):
        g[0, x] = inf if mask[0, x] else 0
    for y in range(1, m):
        for x in range(n):
            g[y, x] = g[y - 1, x] + 1 if mask[y, x] else 0
    for y in range(m - 2, -1, -1):
        for x in range(n):
            if g[y + 1, x] < g[y, x]:
                g[y, x] = g[y + 1, x] + 1
    out = np.empty((m, n), dtype=np.int64)
    s = np.empty(n, dtype=np.int64)  # the envelope's parabolas (their columns) ...
    t = np.empty(n, dtype=np.int64)  # ... and where each starts to be the lowest
    f = np.empty(n, dtype=np.int64)  # the row's squared column distances
    for y in range(m):
        for x in range(n):
            f[x] = g[y, x] * g[y, x]
        q = 0
        s[0] = 0
        t[0] = 0
        for u in range(1, n):
            fu = f[u]
            while q >= 0:
                a = t[q] - s[q]
                b = t[q] - u
                if a * a + f[s[q]] <= b * b + fu:
                    break
                q -= 1
            if q < 0:
                q = 0
                s[0] = u
            else:
                i = s[q]
                # the first column where u's parabola is below i's (floor division)
                w = 1 + (u * u - i * i + fu - f[i]) // (2 * (u - i))
                if w < n:
                    q += 1
                    s[q] = u
                    t[q] = w
        for u in range(n - 1, -1, -1):
            d = u - s[q]
            out[y, u] = d * d + f[s[q]]
            if u == t[q]:
                q -= 1
    return out


@numba.njit(cache=True, nogil=True)
def hull_area2(points):
    """Twice the area of the convex hull of integer points (Andrew's monotone chain).

    Parameters
    ----------
    points : ndarray of int64, shape (N, 2)
        Sorted by ``x``, then ``y`` (``numpy.unique(..., axis=0)``'s order).

    Returns
    -------
    int
        0 for fewer than 3 points or collinear ones.
    """
    n = points.shape[0]
    if n < 3:
        return 0
    hull = np.empty((2 * n, 2), dtype=np.int64)
    k = 0
    for half in range(2):  # the lower chain left to right, then the upper right to left
        start = k
        for j in range(n):
            i = j if half == 0 else n - 1 - j
            px, py = points[i, 0], points[i, 1]
            while k - start >= 2 and ((hull[k - 1, 0] - hull[k - 2, 0]) * (py - hull[k - 2, 1])
                                      - (hull[k - 1, 1] - hull[k - 2, 1])
                                      * (px - hull[k - 2, 0])) <= 0:
                k -= 1
            hull[k, 0] = px
            hull[k, 1] = py
            k += 1
        k -= 1  # each chain's last point is the other's first
    area = 0
    for i in range(k):
        j = i + 1 if i + 1 < k else 0
        area += hull[i, 0] * hull[j, 1] - hull[i, 1] * hull[j, 0]
    return abs(area)
