"""Polygon predicates, compiled: orientation, segment intersection, simplicity; and the
exact two-finger grasp of a polygon (:func:`best_polygon_grasp`).

Used by :mod:`fcgrasp.geometry.polygon` on outlines a user gives and on
sampled Fourier fits, and by :mod:`fcgrasp.synthesis.verify` on polygons with
sharp corners. Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["orient", "on_segment", "segments_meet", "self_intersects", "self_intersects_pairs",
           "bin_edges", "best_polygon_grasp"]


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


# --- the exact grasps of a polygon -----------------------------------------------------
#
# A contact on a polygon lies on one of its elements: the interior of an edge k (the
# points of edge k, the one normal n_k) or a vertex k (the point v_k, every normal of the
# shorter arc from n_{k-1} to n_k: a fingertip of any radius rests on a convex corner as
# on a rounded one; in a concave corner it presses on both edges). For a pair of elements
# A, B the errors of eq. (5)-(6) depend on the chord's direction alone,
#
#     theta(u) = max(dist(u, C_A), dist(-u, C_B)),
#
# dist the angle from a direction to an arc of normals, over the arc U of directions
# ``q - p`` (p in A, q in B: the directions of the corners of the parallelogram B - A).
# theta is piecewise linear in the angle of u (slopes -1, 0, 1), so its minimum over U is
# at an end of U, an end of C_A or of -C_B, or where the two distances cross (a bisector
# of an end of C_A and an end of -C_B): 14 candidates, every one evaluated.


@numba.njit(cache=True, inline="always")
def _wrap_pi(a):
    """``a`` wrapped into ``(-pi, pi]``."""
    return a - 2.0 * math.pi * math.ceil((a - math.pi) / (2.0 * math.pi))


@numba.njit(cache=True, inline="always")
def _arc_distance(phi, centre, half):
    """Angle from direction ``phi`` to the arc ``centre +- half`` (0 inside)."""
    return max(abs(_wrap_pi(phi - centre)) - half, 0.0)


@numba.njit(cache=True)
def _elements(v):
    """The elements of a counter-clockwise polygon ``v`` (V, 2): edges ``0..V-1`` then
    vertices ``V..2V-1``; each its first point, its direction (zero for a vertex) and its
    arc of inward normals ``(centre, half-width)`` (angles)."""
    n = v.shape[0]
    pt = np.empty((2 * n, 2))
    ed = np.zeros((2 * n, 2))
    cone = np.zeros((2 * n, 2))
    for k in range(n):
        k1 = (k + 1) % n
        ex = v[k1, 0] - v[k, 0]
        ey = v[k1, 1] - v[k, 1]
        pt[k, 0] = v[k, 0]
        pt[k, 1] = v[k, 1]
        ed[k, 0] = ex
        ed[k, 1] = ey
        cone[k, 0] = math.atan2(ex, -ey)  # the inward (left) normal (-ey, ex)
    for k in range(n):
        a = cone[(k - 1) % n, 0]
        turn = _wrap_pi(cone[k, 0] - a)
        pt[n + k, 0] = v[k, 0]
        pt[n + k, 1] = v[k, 1]
        cone[n + k, 0] = a + 0.5 * turn
        cone[n + k, 1] = 0.5 * abs(turn)
    return pt, ed, cone


@numba.njit(cache=True, inline="always")
def _cone_normal(phi, centre, half):
    """The normal of the arc ``centre +- half`` nearest to direction ``phi`` (angle)."""
    d = _wrap_pi(phi - centre)
    return centre + min(max(d, -half), half)


@numba.njit(cache=True, inline="always")
def _corner_angles(pa, ea, pb, eb):
    """The arc of chord directions ``q - p`` between two elements: its first angle and its
    span (the nonzero corners of the parallelogram ``B - A``); span NaN if there is none,
    or none of one sign (the elements cross)."""
    ref = 0.0
    lo = 0.0
    hi = 0.0
    seen = False
    for i in range(2):
        for j in range(2):
            dx = pb[0] + j * eb[0] - pa[0] - i * ea[0]
            dy = pb[1] + j * eb[1] - pa[1] - i * ea[1]
            if dx == 0.0 and dy == 0.0:
                continue
            a = math.atan2(dy, dx)
            if not seen:
                ref = a
                seen = True
            r = _wrap_pi(a - ref)
            lo = min(lo, r)
            hi = max(hi, r)
    if not seen or hi - lo >= math.pi:
        return 0.0, math.nan
    return ref + lo, hi - lo


@numba.njit(cache=True)
def _pair_direction(pa, ea, ca, pb, eb, cb):
    """The chord direction (angle) of least ``theta`` between two elements, and that
    ``theta``; ``nan`` when the elements admit no chord of one sign."""
    u_lo, span = _corner_angles(pa, ea, pb, eb)
    if span != span:
        return math.nan, math.nan
    cbx = cb[0] + math.pi  # the arc of -n_B
    a0 = ca[0] - ca[1]
    a1 = ca[0] + ca[1]
    b0 = cbx - cb[1]
    b1 = cbx + cb[1]
    m00 = a0 + 0.5 * _wrap_pi(b0 - a0)
    m01 = a0 + 0.5 * _wrap_pi(b1 - a0)
    m10 = a1 + 0.5 * _wrap_pi(b0 - a1)
    m11 = a1 + 0.5 * _wrap_pi(b1 - a1)
    cand = (u_lo, u_lo + span, a0, a1, b0, b1, m00, m00 + math.pi, m01, m01 + math.pi,
            m10, m10 + math.pi, m11, m11 + math.pi)
    best = math.inf
    best_phi = math.nan
    c = 0
    for phi in cand:
        r = _wrap_pi(phi - u_lo)
        if r < 0.0:
            r += 2.0 * math.pi
        if c < 2 or r <= span:  # inside the directions the pair can take
            t = max(_arc_distance(phi, ca[0], ca[1]), _arc_distance(phi, cbx, cb[1]))
            if t < best:
                best = t
                best_phi = phi
        c += 1
    return best_phi, best


@numba.njit(cache=True, inline="always")
def _line_point(which, c0, c_a, c_b):
    """Where the line ``c0 + s c_b - r c_a = 0`` meets side ``which`` of the unit square
    (0, 1: ``r = 0, 1``; 2, 3: ``s = 0, 1``), clamped into it; ``(r, s, ok)``."""
    if which < 2:
        r = float(which)
        if c_b == 0.0:
            return r, 0.0, False
        return r, min(max((r * c_a - c0) / c_b, 0.0), 1.0), True
    s = float(which - 2)
    if c_a == 0.0:
        return 0.0, s, False
    return min(max((c0 + s * c_b) / c_a, 0.0), 1.0), s, True


@numba.njit(cache=True)
def _chord(phi, pa, ea, pb, eb):
    """The middle one of the chords of direction ``phi`` from element A to element B:
    ``(r, s)`` with ``p = pa + r ea``, ``q = pb + s eb``; and the longest one's ``(r, s)``."""
    ux = math.cos(phi)
    uy = math.sin(phi)
    c0 = ux * (pb[1] - pa[1]) - uy * (pb[0] - pa[0])
    c_a = ux * ea[1] - uy * ea[0]
    c_b = ux * eb[1] - uy * eb[0]
    if c_a == 0.0 and c_b == 0.0:  # two points, or two edges along the chord
        return 0.0, 0.0, 0.0, 0.0
    # the feasible points (the line inside the square: its equation holds after clamping);
    # the ends of the segment, along the line's direction (c_b, c_a) in (r, s); the longest
    # chord (length along u, linear on the segment) at one of them
    tol = 1e-9 * (abs(c0) + abs(c_a) + abs(c_b))
    lo_p = math.inf
    hi_p = -math.inf
    r_lo = s_lo = r_hi = s_hi = 0.0
    for which in range(4):
        r, s, ok = _line_point(which, c0, c_a, c_b)
        if not ok or abs(c0 + s * c_b - r * c_a) > tol:
            continue
        p = r * c_b + s * c_a
        if p < lo_p:
            lo_p = p
            r_lo = r
            s_lo = s
        if p > hi_p:
            hi_p = p
            r_hi = r
            s_hi = s
    if hi_p == -math.inf:
        return math.nan, math.nan, math.nan, math.nan
    t_lo = ux * (pb[0] + s_lo * eb[0] - pa[0] - r_lo * ea[0]) + \
        uy * (pb[1] + s_lo * eb[1] - pa[1] - r_lo * ea[1])
    t_hi = ux * (pb[0] + s_hi * eb[0] - pa[0] - r_hi * ea[0]) + \
        uy * (pb[1] + s_hi * eb[1] - pa[1] - r_hi * ea[1])
    r_far, s_far = (r_lo, s_lo) if t_lo > t_hi else (r_hi, s_hi)
    return 0.5 * (r_lo + r_hi), 0.5 * (s_lo + s_hi), r_far, s_far


@numba.njit(cache=True)
def _pair_grasp(a, b, pt, ed, cone, min_d, max_d, out):
    """The best chord between elements ``a`` and ``b`` into ``out`` (9,) (the row of
    :func:`best_polygon_grasp`); False if the pair has none within the openings."""
    phi, _ = _pair_direction(pt[a], ed[a], cone[a], pt[b], ed[b], cone[b])
    if phi != phi:
        return False
    r, s, r_far, s_far = _chord(phi, pt[a], ed[a], pt[b], ed[b])
    if r != r:
        return False
    x1 = y1 = x2 = y2 = 0.0
    for attempt in range(2):
        if attempt == 1:
            r = r_far
            s = s_far
        x1 = pt[a, 0] + r * ed[a, 0]
        y1 = pt[a, 1] + r * ed[a, 1]
        x2 = pt[b, 0] + s * ed[b, 0]
        y2 = pt[b, 1] + s * ed[b, 1]
        d = math.sqrt((x2 - x1) ** 2 + (y2 - y1) ** 2)
        if min_d <= d <= max_d:
            break
    if not (min_d <= d <= max_d):
        return False
    # the errors of the chord as placed (not of the ideal direction)
    w = math.atan2(y2 - y1, x2 - x1)
    out[0] = _arc_distance(w, cone[a, 0], cone[a, 1])
    out[1] = _arc_distance(w + math.pi, cone[b, 0], cone[b, 1])
    out[2] = x1
    out[3] = y1
    out[4] = x2
    out[5] = y2
    out[6] = _cone_normal(w, cone[a, 0], cone[a, 1])
    out[7] = _cone_normal(w + math.pi, cone[b, 0], cone[b, 1])
    out[8] = (a >= pt.shape[0] // 2) + (b >= pt.shape[0] // 2)
    return True


@numba.njit(cache=True)
def best_polygon_grasp(v, min_d, max_d, alpha, tie):
    """The best two-finger grasp of a polygon, over every pair of its elements.

    Parameters
    ----------
    v : ndarray of shape (V, 2)
        Counter-clockwise corners (no two consecutive edges collinear).
    min_d, max_d : float
        Openings allowed: the middle chord of the pair's best direction, else its
        longest, must be at least ``min_d`` and at most ``max_d``.
    alpha : float
        Only grasps of ``max theta <= alpha`` count.
    tie : float
        Pairs within ``tie`` (radians) of the least ``max theta`` tie; of them, fewer
        contacts at a corner win, then the smaller opening.

    Returns
    -------
    ndarray of shape (9,)
        ``theta1, theta2`` (radians), the contacts ``x1, y1, x2, y2``, the normals'
        angles ``phi1, phi2`` (the element's normal nearest to the chord) and the number
        of contacts at a corner (0, 1 or 2); all NaN if no pair is a grasp.

    Notes
    -----
    Elements: edges ``0..V-1``, vertices ``V..2V-1``; not an edge with itself or with its
    own end vertices (a chord along the edge). ``theta >= dist(C_A, -C_B) / 2`` (half the
    angle between the two arcs of normals) skips most pairs unseen: in the first pass
    those that cannot beat the best so far, in the second those that cannot tie it.
    """
    n = v.shape[0]
    pt, ed, cone = _elements(v)
    m = 2 * n
    row = np.empty(9)
    best = np.full(9, np.nan)
    least = alpha  # the first pass: the least max theta, at most alpha
    found = False
    for sweep in range(2):
        bound = least if sweep == 0 else least + tie
        key_c = 3.0
        key_d = math.inf
        for a in range(m):
            for b in range(a + 1, m):
                if a < n and b >= n and (b - n == a or b - n == (a + 1) % n):
                    continue  # an edge and its own end vertex
                gap = abs(_wrap_pi(cone[b, 0] + math.pi - cone[a, 0])) - cone[a, 1] - cone[b, 1]
                if gap > 2.0 * bound:
                    continue  # the arcs of normals are too far from opposite
                if not _pair_grasp(a, b, pt, ed, cone, min_d, max_d, row):
                    continue
                t = max(row[0], row[1])
                if sweep == 0:
                    if t <= least:
                        least = t
                        found = True
                    continue
                if t > bound:
                    continue
                d = math.sqrt((row[4] - row[2]) ** 2 + (row[5] - row[3]) ** 2)
                if row[8] < key_c or (row[8] == key_c and d < key_d):
                    key_c = row[8]
                    key_d = d
                    best[:] = row
        if not found:
            break
    return best
