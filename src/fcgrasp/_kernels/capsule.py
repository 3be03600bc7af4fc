"""Segments against a closed polygon, compiled: the clearance of an arm-hand's capsules.

Used by :mod:`fcgrasp.manipulator.clearance` at every tick of a reach.
Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["segments_polygon"]


@numba.njit(cache=True)
def _closest(px, py, ax, ay, bx, by):
    """Distance of ``p`` from segment ``ab`` and the closest point."""
    ex, ey = bx - ax, by - ay
    den = ex * ex + ey * ey
    t = 0.0
    if den > 0.0:
        t = ((px - ax) * ex + (py - ay) * ey) / den
        t = min(1.0, max(0.0, t))
    cx, cy = ax + t * ex, ay + t * ey
    return math.hypot(px - cx, py - cy), cx, cy


@numba.njit(cache=True)
def _cross(ox, oy, ax, ay, bx, by):
    return (ax - ox) * (by - oy) - (ay - oy) * (bx - ox)


@numba.njit(cache=True)
def segments_polygon(a, b, poly):
    """Signed distance of segments ``a[i] b[i]`` (S, 2) from a closed polygon (E, 2).

    Returns ``(distance (S,), on_segment (S, 2), on_polygon (S, 2))``: outside, the
    distance and the closest points; a segment meeting the polygon (crossing an edge
    or with an end inside) has ``-depth``, the farthest inside of its end points from
    the boundary (0 for a crossing with both ends outside).
    """
    ns, ne = a.shape[0], poly.shape[0]
    dist = np.empty(ns)
    on_seg = np.empty((ns, 2))
    on_poly = np.empty((ns, 2))
    for i in range(ns):
        ax, ay, bx, by = a[i, 0], a[i, 1], b[i, 0], b[i, 1]
        best, da, db = math.inf, math.inf, math.inf
        sx, sy, qx, qy = ax, ay, ax, ay
        cross = False
        ina, inb = False, False
        for e in range(ne):
            p0x, p0y = poly[e, 0], poly[e, 1]
            f = e + 1 if e + 1 < ne else 0
            p1x, p1y = poly[f, 0], poly[f, 1]
            d, cx, cy = _closest(ax, ay, p0x, p0y, p1x, p1y)
            da = min(da, d)
            if d < best:
                best, sx, sy, qx, qy = d, ax, ay, cx, cy
            d, cx, cy = _closest(bx, by, p0x, p0y, p1x, p1y)
            db = min(db, d)
            if d < best:
                best, sx, sy, qx, qy = d, bx, by, cx, cy
            d, cx, cy = _closest(p0x, p0y, ax, ay, bx, by)
            if d < best:
                best, sx, sy, qx, qy = d, cx, cy, p0x, p0y
            d1 = _cross(p0x, p0y, p1x, p1y, ax, ay)
            d2 = _cross(p0x, p0y, p1x, p1y, bx, by)
            d3 = _cross(ax, ay, bx, by, p0x, p0y)
            d4 = _cross(ax, ay, bx, by, p1x, p1y)
            if ((d1 > 0.0) != (d2 > 0.0)) and ((d3 > 0.0) != (d4 > 0.0)):
                cross = True
            if (p0y > ay) != (p1y > ay):
                if ax < p0x + (ay - p0y) * (p1x - p0x) / (p1y - p0y):
                    ina = not ina
            if (p0y > by) != (p1y > by):
                if bx < p0x + (by - p0y) * (p1x - p0x) / (p1y - p0y):
                    inb = not inb
        if cross or ina or inb:
            depth = 0.0
            if ina:
                depth = max(depth, da)
            if inb:
                depth = max(depth, db)
            best = -depth
        dist[i] = best
        on_seg[i, 0], on_seg[i, 1] = sx, sy
        on_poly[i, 0], on_poly[i, 1] = qx, qy
    return dist, on_seg, on_poly
