"""Queries on an input polygon, compiled: nearest points and the polygon's own normals.

The polygon's edges are binned once into a uniform grid
(:func:`fcgrasp._kernels.polygon.bin_edges`);
:func:`nearest` then searches rings of cells around a query point until no
unsearched cell can hold a nearer edge. :func:`window_normals` fits a line
(total least squares) to the vertices within an arc-length window, from prefix
sums of their moments. Used by :mod:`fcgrasp.geometry.outline`; conventions:
``docs/conventions.md``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .curve import Curve, frame_at_s
from .polygon import bin_edges

__all__ = ["nearest", "nearest_vertex", "window_normals", "check_pairs"]


@numba.njit(cache=True, inline="always")
def _foot(xy, i, qx, qy):
    n = xy.shape[0]
    k = (i + 1) % n
    ax = xy[i, 0]
    ay = xy[i, 1]
    ex = xy[k, 0] - ax
    ey = xy[k, 1] - ay
    len2 = ex * ex + ey * ey
    t = ((qx - ax) * ex + (qy - ay) * ey) / len2 if len2 > 0.0 else 0.0
    t = min(max(t, 0.0), 1.0)
    fx = ax + t * ex
    fy = ay + t * ey
    return (fx - qx) * (fx - qx) + (fy - qy) * (fy - qy), t, fx, fy


@numba.njit(cache=True, inline="always")
def _nearest_one(qx, qy, xy, cum, length, origin, cell, side, start, edges):
    """``(distance, foot x, foot y, arc)`` of the polygon's nearest point to ``q``."""
    n = xy.shape[0]
    ca = min(max(int((qx - origin[0]) / cell), 0), side - 1)
    cb = min(max(int((qy - origin[1]) / cell), 0), side - 1)
    best = np.inf
    bi = 0
    bt = 0.0
    bx = 0.0
    by = 0.0
    ring = 0
    while True:
        for a in range(ca - ring, ca + ring + 1):
            if a < 0 or a >= side:
                continue
            for b in range(cb - ring, cb + ring + 1):
                if b < 0 or b >= side or max(abs(a - ca), abs(b - cb)) != ring:
                    continue  # outside the grid, or an inner cell already searched
                c = a * side + b
                for p in range(start[c], start[c + 1]):
                    d2, t, fx, fy = _foot(xy, edges[p], qx, qy)
                    if d2 < best:
                        best = d2
                        bi = edges[p]
                        bt = t
                        bx = fx
                        by = fy
        # every cell beyond this ring is at least ``ring`` cells from the query
        if (best < np.inf and math.sqrt(best) <= ring * cell) or ring > side:
            break
        ring += 1
    k = (bi + 1) % n
    s = cum[bi] + bt * math.sqrt((xy[k, 0] - xy[bi, 0]) ** 2 + (xy[k, 1] - xy[bi, 1]) ** 2)
    return math.sqrt(best), bx, by, s - length if s >= length else s


@numba.njit(cache=True)
def nearest(q, xy, cum, length, origin, cell, side, start, edges):
    """Nearest points of the polygon ``xy`` (cumulative arc length ``cum`` at its vertices,
    perimeter ``length``) to the points ``q`` (M, 2), by the grid of :func:`bin_edges`.

    Returns ``(M, 4)``: distance, the foot point ``x, y`` and its arc length.
    """
    out = np.empty((q.shape[0], 4))
    for m in range(q.shape[0]):
        d, fx, fy, s = _nearest_one(q[m, 0], q[m, 1], xy, cum, length, origin, cell, side,
                                    start, edges)
        out[m, 0] = d
        out[m, 1] = fx
        out[m, 2] = fy
        out[m, 3] = s
    return out


@numba.njit(cache=True)
def nearest_vertex(q, xy, origin, cell, side, start, edges):
    """Distances ``(M,)`` from the points ``q`` (M, 2) to the nearest vertex of ``xy``, by
    the grid of :func:`bin_edges` (the rings of :func:`nearest`).

    A vertex lies in the cells of the edge that starts at it, so testing the first vertex
    of every edge binned in a cell tests every vertex in that cell.
    """
    out = np.empty(q.shape[0])
    for m in range(q.shape[0]):
        qx = q[m, 0]
        qy = q[m, 1]
        ca = min(max(int((qx - origin[0]) / cell), 0), side - 1)
        cb = min(max(int((qy - origin[1]) / cell), 0), side - 1)
        best = np.inf
        ring = 0
        while True:
            for a in range(ca - ring, ca + ring + 1):
                if a < 0 or a >= side:
                    continue
                for b in range(cb - ring, cb + ring + 1):
                    if b < 0 or b >= side or max(abs(a - ca), abs(b - cb)) != ring:
                        continue
                    c = a * side + b
                    for p in range(start[c], start[c + 1]):
                        i = edges[p]
                        dx = qx - xy[i, 0]
                        dy = qy - xy[i, 1]
                        best = min(best, dx * dx + dy * dy)
            if (best < np.inf and math.sqrt(best) <= ring * cell) or ring > side:
                break
            ring += 1
        out[m] = math.sqrt(best)
    return out


@numba.njit(cache=True, inline="always")
def _normal_at(s, half_width, xy, cum, length):
    """The polygon's inward unit normal at arc length ``s`` (see :func:`window_normals`)."""
    n = xy.shape[0]
    s = s % length
    k = _edge_at(s, cum)
    k1 = (k + 1) % n
    ex = xy[k1, 0] - xy[k, 0]
    ey = xy[k1, 1] - xy[k, 1]
    # vertices within the window, walking both ways from the edge (the window is
    # short against the perimeter: a few noise levels, at most R / 4)
    sw = 0.0
    sx = 0.0
    sy = 0.0
    sxx = 0.0
    syy = 0.0
    sxy = 0.0
    first = k  # the window's extreme vertices, orienting the fitted line
    last = k1
    ox = xy[k, 0]
    oy = xy[k, 1]
    for direction in range(2):
        j = k if direction == 0 else k1
        for _ in range(n):
            gap = (cum[j] - s + 0.5 * length) % length - 0.5 * length
            if abs(gap) > half_width:
                break
            x = xy[j, 0] - ox
            y = xy[j, 1] - oy
            sw += 1.0
            sx += x
            sy += y
            sxx += x * x
            syy += y * y
            sxy += x * y
            if direction == 0:
                first = j
                j = (j - 1) % n
            else:
                last = j
                j = (j + 1) % n
            if j == (k1 if direction == 0 else k):
                break
    if sw >= 2.0:
        mx = sx / sw
        my = sy / sw
        cxx = sxx / sw - mx * mx
        cyy = syy / sw - my * my
        cxy = sxy / sw - mx * my
        angle = 0.5 * math.atan2(2.0 * cxy, cxx - cyy)
        tx = math.cos(angle)
        ty = math.sin(angle)
        spx = xy[last, 0] - xy[first, 0]
        spy = xy[last, 1] - xy[first, 1]
        if tx * spx + ty * spy < 0.0:
            tx = -tx
            ty = -ty
    else:
        norm = math.sqrt(ex * ex + ey * ey)
        tx = ex / norm
        ty = ey / norm
    return -ty, tx


@numba.njit(cache=True)
def window_normals(arc, half_width, xy, cum, length):
    """Inward unit normals of the polygon at arc lengths ``arc`` (M,): the normal of the
    line fitted to the vertices within ``half_width`` of arc length, oriented along the
    polygon; the edge's own where fewer than two vertices are in the window."""
    out = np.empty((arc.shape[0], 2))
    for m in range(arc.shape[0]):
        out[m, 0], out[m, 1] = _normal_at(arc[m], half_width, xy, cum, length)
    return out


@numba.njit(cache=True, inline="always")
def _edge_at(s, cum):
    """The edge under arc length ``s`` in ``[0, length)``: the last vertex at or before it."""
    lo = 0
    hi = cum.shape[0]
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if cum[mid] <= s:
            lo = mid
        else:
            hi = mid
    return lo


@numba.njit(cache=True)
def check_pairs(s, curve, xy, cum, length, origin, cell, side, start, edges, sagitta,
                half_width):
    """Contact pairs ``s`` (B, 2) of ``curve`` checked on the polygon ``xy``.

    Each contact is carried to its nearest point on the polygon; the errors of
    eq. (5)-(6) are taken there, with the polygon's own normals
    (:func:`window_normals`) and the chord between the two polygon points.

    Returns ``(B, 4)``: ``theta1, theta2`` (radians; ``pi`` for a chord of
    length 0) and the two contacts' distances to the polygon beyond the
    ``sagitta`` (N,) of the edge they are nearest to (0 within it).
    """
    curve = Curve(*curve)
    out = np.empty((s.shape[0], 4))
    for b in range(s.shape[0]):
        x1, y1, _, _, _ = frame_at_s(s[b, 0], curve)
        x2, y2, _, _, _ = frame_at_s(s[b, 1], curve)
        d1, f1x, f1y, a1 = _nearest_one(x1, y1, xy, cum, length, origin, cell, side, start,
                                        edges)
        d2, f2x, f2y, a2 = _nearest_one(x2, y2, xy, cum, length, origin, cell, side, start,
                                        edges)
        n1x, n1y = _normal_at(a1, half_width, xy, cum, length)
        n2x, n2y = _normal_at(a2, half_width, xy, cum, length)
        lx = f2x - f1x
        ly = f2y - f1y
        chord = math.sqrt(lx * lx + ly * ly)
        if chord > 0.0:
            out[b, 0] = math.atan2(abs(n1x * ly - n1y * lx), n1x * lx + n1y * ly)
            out[b, 1] = math.atan2(abs(n2y * lx - n2x * ly), -(n2x * lx + n2y * ly))
        else:
            out[b, 0] = math.pi
            out[b, 1] = math.pi
        out[b, 2] = max(d1 - sagitta[_edge_at(a1, cum)], 0.0)
        out[b, 3] = max(d2 - sagitta[_edge_at(a2, cum)], 0.0)
    return out
