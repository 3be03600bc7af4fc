"""Polygon predicates, compiled: orientation, segment intersection, simplicity.

Used by :mod:`fcgrasp.geometry.polygon` on outlines a user gives and on
sampled Fourier fits. Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["orient", "on_segment", "segments_meet", "self_intersects"]


@numba.njit(cache=True)
def orient(ax, ay, bx, by, cx, cy):
    v = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    if v > 0.0:
        return 1
    if v < 0.0:
        return -1
    return 0


@numba.njit(cache=True)
def on_segment(ax, ay, bx, by, cx, cy):
    return (min(ax, bx) <= cx <= max(ax, bx)) and (min(ay, by) <= cy <= max(ay, by))


@numba.njit(cache=True)
def segments_meet(ax, ay, bx, by, cx, cy, dx, dy):
    o1 = orient(ax, ay, bx, by, cx, cy)
    o2 = orient(ax, ay, bx, by, dx, dy)
    o3 = orient(cx, cy, dx, dy, ax, ay)
    o4 = orient(cx, cy, dx, dy, bx, by)
    if o1 != o2 and o3 != o4:
        return True
    if o1 == 0 and on_segment(ax, ay, bx, by, cx, cy):
        return True
    if o2 == 0 and on_segment(ax, ay, bx, by, dx, dy):
        return True
    if o3 == 0 and on_segment(cx, cy, dx, dy, ax, ay):
        return True
    if o4 == 0 and on_segment(cx, cy, dx, dy, bx, by):
        return True
    return False


@numba.njit(cache=True)
def self_intersects(xy):
    n = xy.shape[0]
    lo_x = np.empty(n)
    hi_x = np.empty(n)
    lo_y = np.empty(n)
    hi_y = np.empty(n)
    for i in range(n):
        j = (i + 1) % n
        lo_x[i] = min(xy[i, 0], xy[j, 0])
        hi_x[i] = max(xy[i, 0], xy[j, 0])
        lo_y[i] = min(xy[i, 1], xy[j, 1])
        hi_y[i] = max(xy[i, 1], xy[j, 1])
    for i in range(n):
        i1 = (i + 1) % n
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue  # adjacent through the closing edge
            if hi_x[j] < lo_x[i] or lo_x[j] > hi_x[i] or hi_y[j] < lo_y[i] or lo_y[j] > hi_y[i]:
                continue
            j1 = (j + 1) % n
            if segments_meet(xy[i, 0], xy[i, 1], xy[i1, 0], xy[i1, 1],
                              xy[j, 0], xy[j, 1], xy[j1, 0], xy[j1, 1]):
                return True
    return False
