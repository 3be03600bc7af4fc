"""Polygon predicates, compiled: orientation, segment intersection, simplicity.

Used by :mod:`fcgrasp.geometry.polygon` on outlines a user gives and on
sampled Fourier fits. Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["orient", "on_segment", "segments_meet", "self_intersects", "self_intersects_pairs",
           "bin_edges"]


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
def self_intersects_pairs(xy):
    """Whether a closed polygon crosses or touches itself, testing every pair of edges
    whose bounding boxes overlap: O(N**2), the reference for :func:`self_intersects`."""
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


@numba.njit(cache=True)
def bin_edges(xy, side):
    """Bin the edges of a closed polygon ``(N, 2)`` into a ``side x side`` grid over its
    bounding box; returns ``(origin (2,), cell, start (side*side + 1,), edges)``: the
    edges of cell ``c`` are ``edges[start[c]:start[c + 1]]``."""
    n = xy.shape[0]
    x0 = xy[0, 0]
    x1 = xy[0, 0]
    y0 = xy[0, 1]
    y1 = xy[0, 1]
    for i in range(n):
        x0 = min(x0, xy[i, 0])
        x1 = max(x1, xy[i, 0])
        y0 = min(y0, xy[i, 1])
        y1 = max(y1, xy[i, 1])
    cell = max(x1 - x0, y1 - y0, 1e-300) / side * (1.0 + 1e-9)  # > 0 even for one point
    origin = np.array([x0, y0])
    count = np.zeros(side * side + 1, dtype=np.int64)
    for pass_ in range(2):
        if pass_ == 1:
            for c in range(side * side):
                count[c + 1] += count[c]
            fill = count[:-1].copy()
            edges = np.empty(count[-1], dtype=np.int64)
        for i in range(n):
            k = (i + 1) % n
            a0 = int((min(xy[i, 0], xy[k, 0]) - x0) / cell)
            a1 = int((max(xy[i, 0], xy[k, 0]) - x0) / cell)
            b0 = int((min(xy[i, 1], xy[k, 1]) - y0) / cell)
            b1 = int((max(xy[i, 1], xy[k, 1]) - y0) / cell)
            for a in range(a0, a1 + 1):
                for b in range(b0, b1 + 1):
                    if pass_ == 0:
                        count[a * side + b + 1] += 1
                    else:
                        edges[fill[a * side + b]] = i
                        fill[a * side + b] += 1
    return origin, cell, count, edges


@numba.njit(cache=True)
def self_intersects(xy):
    """Whether a closed polygon ``(N, 2)`` crosses or touches itself.

    The edges are binned into a uniform grid of about ``N`` cells over the
    polygon's bounding box (:func:`bin_edges`: each edge into every cell its
    bounding box covers), and only edges sharing a cell are tested
    (:func:`segments_meet`): about O(N) for an outline whose edges are of
    similar length. Adjacent edges (which share a vertex) are not tested
    against each other.
    """
    n = xy.shape[0]
    if n < 4:
        return False
    side = int(math.sqrt(n)) + 1
    _, cell, start, edges = bin_edges(xy, side)
    if cell * side < 1e-290:
        return True  # all vertices at one point
    cells = side * side
    for c in range(cells):
        for p in range(start[c], start[c + 1]):
            i = edges[p]
            i1 = (i + 1) % n
            for q in range(p + 1, start[c + 1]):
                j = edges[q]
                if j == i1 or i == (j + 1) % n:
                    continue  # adjacent edges share a vertex
                j1 = (j + 1) % n
                if (max(xy[i, 0], xy[i1, 0]) < min(xy[j, 0], xy[j1, 0])
                        or max(xy[j, 0], xy[j1, 0]) < min(xy[i, 0], xy[i1, 0])
                        or max(xy[i, 1], xy[i1, 1]) < min(xy[j, 1], xy[j1, 1])
                        or max(xy[j, 1], xy[j1, 1]) < min(xy[i, 1], xy[i1, 1])):
                    continue  # boxes apart (as the all-pairs test: no rounding near collinear)
                if segments_meet(xy[i, 0], xy[i, 1], xy[i1, 0], xy[i1, 1],
                                 xy[j, 0], xy[j, 1], xy[j1, 0], xy[j1, 1]):
                    return True
    return False
