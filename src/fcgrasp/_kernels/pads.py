"""Flat pads against an object's boundary, compiled: the pad fit of a parallel-jaw gripper.

Used by :func:`fcgrasp.gripper.fit.pad_fit`, which documents the test. One
pass over the boundary samples per contact (two more for a pad that lands on
a concave wall): a contact pair's pads see a few hundred to a few thousand
samples, and a direct loop beats building neighbour lists (a k-d tree's ball
queries cost ~40x more at these sizes).
Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["pad_strips", "two_point_push", "FLAT", "TILTED", "V_CONTACT", "PROUD", "BLOCKED"]

#: How a pad meets its contact (``how`` of :func:`pad_strips`): on the contact itself ...
FLAT = 0
#: ... on its own face tilted by less than the friction angle, beside the contact ...
TILTED = 1
#: ... by its two edges on a concave wall either side of the contact (a V-contact);
V_CONTACT = 2
#: it does not fit: its own face stands proud of it where it cannot hold ...
PROUD = -1
#: ... or another part of the object lies in the jaw's way.
BLOCKED = -2


@numba.njit(cache=True)
def _cone_interval(ex, ey, a, b, lo, hi):
    """Narrow ``[lo, hi]`` to where ``ex (a_y + b_y v) - ey (a_x + b_x v) >= 0`` ... written
    as ``cross(e, a + b v) >= 0`` for a cone edge ``e`` and a force ``a + b v``."""
    c0 = ex * a[1] - ey * a[0]
    c1 = ex * b[1] - ey * b[0]
    if c1 > 0.0:
        lo = max(lo, -c0 / c1)
    elif c1 < 0.0:
        hi = min(hi, -c0 / c1)
    elif c0 < 0.0:
        hi = -np.inf
    return lo, hi


@numba.njit(cache=True)
def two_point_push(ql, nl, qr, nr, alpha):
    """Whether two contacts can push along the chord: forces ``f_l``, ``f_r`` in their
    friction cones with ``f_l + f_r = (1, 0)`` and no moment about the origin.

    In the pad's frame (``x`` along the closing direction, into the object; ``y``
    across it; the contact at the origin), a pad touching the object at ``ql``
    (``y < 0``) and ``qr`` (``y > 0``) exerts the squeeze of the nominal contact
    -- a force along the chord, its line of action the chord -- iff this holds.
    With ``f_l = (u, v)``, ``f_r = (1 - u, -v)`` the moment
    ``ql x f_l + qr x f_r = 0`` fixes ``u(v) = (y_r - v (x_l - x_r)) / (y_r - y_l)``;
    each cone edge is a half-plane, so ``v`` ranges over an interval.

    Parameters
    ----------
    ql, nl, qr, nr : ndarray of shape (2,)
        The contacts and their unit normals into the material, pad frame.
    alpha : float
        Friction-cone half-angle, radians.

    Returns
    -------
    float
        The length of the interval of ``v`` (``<= 0``: no such forces).
    """
    width = qr[1] - ql[1]
    if width <= 0.0:
        return -1.0
    u0 = qr[1] / width
    u1 = -(ql[0] - qr[0]) / width
    ca, sa = math.cos(alpha), math.sin(alpha)
    lo, hi = -np.inf, np.inf
    fl_a = np.array([u0, 0.0])
    fl_b = np.array([u1, 1.0])
    fr_a = np.array([1.0 - u0, 0.0])
    fr_b = np.array([-u1, -1.0])
    for n, a, b in ((nl, fl_a, fl_b), (nr, fr_a, fr_b)):
        # the cone's edges: n turned by -alpha (f to its left) and +alpha (f to its right)
        lo, hi = _cone_interval(ca * n[0] + sa * n[1], -sa * n[0] + ca * n[1], a, b, lo, hi)
        lo, hi = _cone_interval(-(ca * n[0] - sa * n[1]), -(sa * n[0] + ca * n[1]), a, b,
                                lo, hi)
    return hi - lo


@numba.njit(cache=True)
def _normal(samples, j, c, reach):
    """The boundary's unit normal at sample ``j`` into the object (``. c > 0``), by the
    samples ``reach`` either side, in the pad's frame ``(along, across)``."""
    m = samples.shape[0]
    a, b = samples[(j + reach) % m], samples[(j - reach) % m]
    tx, ty = a[0] - b[0], a[1] - b[1]
    t = math.hypot(tx, ty)
    nx, ny = -ty / max(t, 1e-300), tx / max(t, 1e-300)
    along = nx * c[0] + ny * c[1]
    across = ny * c[0] - nx * c[1]
    if along < 0.0:
        along, across = -along, -across
    return np.array([along, across])


@numba.njit(cache=True)
def _leaves_strip(samples, j, p, c, half_jaw):
    """Whether a neighbour of sample ``j`` lies outside the strip ``|across| <= half_jaw``."""
    m = samples.shape[0]
    for i in ((j - 1) % m, (j + 1) % m):
        across = (samples[i, 1] - p[1]) * c[0] - (samples[i, 0] - p[0]) * c[1]
        if abs(across) > half_jaw:
            return True
    return False


@numba.njit(cache=True)
def _v_contact(samples, p, c, own, half_jaw, back, tol, alpha, spacing, face):
    """A pad meeting a concave wall by its two edges (:func:`pad_strips`, case ``V_CONTACT``).

    Returns
    -------
    how : int
        ``V_CONTACT``, ``PROUD`` or ``BLOCKED``.
    landing : float
        How far the pad stops short of the contact (0 when it is not a V).
    length : float
        The extent across the pad of what it touches.
    """
    m = samples.shape[0]
    px, py, cx, cy = p[0], p[1], c[0], c[1]
    s_l, s_r = -np.inf, -np.inf
    jl, jr = -1, -1
    a_l, a_r = 0.0, 0.0
    # the contact's own face: the samples within ``face`` of it along the boundary
    w = int(face / max(spacing, 1e-300)) + 1
    span = m if 2 * w + 1 >= m else 2 * w + 1
    start = 0 if span == m else own - w
    for i in range(span):
        j = (start + i) % m
        rx, ry = samples[j, 0] - px, samples[j, 1] - py
        across = ry * cx - rx * cy
        if abs(across) > half_jaw or across == 0.0:
            continue
        steps = abs(j - own)
        steps = min(steps, m - steps)
        if steps * spacing > face:
            continue
        proud = -(rx * cx + ry * cy)
        # the most proud; of a level top, its outermost sample (whatever the samples' order)
        if across < 0.0 and (proud > s_l or (proud == s_l and -across > a_l)):
            s_l, jl, a_l = proud, j, -across
        elif across > 0.0 and (proud > s_r or (proud == s_r and across > a_r)):
            s_r, jr, a_r = proud, j, across
    s = max(s_l, s_r)
    # both edges touch (the wall stands proud of the contact on both sides, level with
    # each other), else the pad meets one side first: not a V
    if jl < 0 or jr < 0 or s <= tol or min(s_l, s_r) < s - tol:
        return PROUD, 0.0, 0.0
    # by the pad's edges: what it meets on each side is where the wall leaves its strip (a
    # crest inside the strip, the ridged lip of a notch, is a convex corner: not a V)
    if not (_leaves_strip(samples, jl, p, c, half_jaw)
            and _leaves_strip(samples, jr, p, c, half_jaw)):
        return PROUD, 0.0, 0.0
    # the jaw's body, from where the pad lands: no other part of the object in it
    lo, hi = 0.0, 0.0
    for j in range(m):
        rx, ry = samples[j, 0] - px, samples[j, 1] - py
        across = ry * cx - rx * cy
        if abs(across) > half_jaw:
            continue
        along = rx * cx + ry * cy
        if along < -(s + back) or along > -s + tol:
            continue
        steps = abs(j - own)
        steps = min(steps, m - steps)
        if steps * spacing > face or along < -s - tol:
            return BLOCKED, 0.0, 0.0
        lo = min(lo, across)
        hi = max(hi, across)
    # each edge on a wall turned away from the contact (a wall the outline resolves:
    # beyond its tolerance over half the pad), and the two can push along the chord
    reach = max(1, int(round(tol / max(spacing, 1e-300))))
    nl = _normal(samples, jl, c, reach)
    nr = _normal(samples, jr, c, reach)
    turn = tol / half_jaw
    if nl[1] > -turn or nr[1] < turn:
        return PROUD, 0.0, 0.0
    ql = np.array([-s_l, (samples[jl, 1] - py) * cx - (samples[jl, 0] - px) * cy])
    qr = np.array([-s_r, (samples[jr, 1] - py) * cx - (samples[jr, 0] - px) * cy])
    if two_point_push(ql, nl, qr, nr, alpha) <= 0.0:
        return PROUD, 0.0, 0.0
    return V_CONTACT, s, hi - lo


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
        Clearance + jaw depth: the jaw's body reaches ``along >= -back`` (from
        where the pad lands).
    tol : float
        Contact tolerance.
    alpha : float
        Friction-cone half-angle; ``< 0``: neither the tilted-face nor the
        V-contact allowance.
    spacing : float
        Mean distance between consecutive samples.
    face : float
        How far along the boundary from the contact the first touch may lie and
        still be on the contact's own face (one pad width).

    Returns
    -------
    fits : ndarray of bool, shape (n,)
    protrusion : ndarray of shape (n,)
        What stands proud of the contact within the jaw's reach; of a V-contact,
        how far short of the contact the pad lands.
    length : ndarray of shape (n,)
    how : ndarray of int, shape (n,)
        ``FLAT``, ``TILTED``, ``V_CONTACT``, ``PROUD`` or ``BLOCKED``.
    """
    n = p.shape[0]
    m = samples.shape[0]
    fits = np.empty(n, dtype=np.bool_)
    protrusion = np.empty(n)
    length = np.empty(n)
    how = np.empty(n, dtype=np.int64)
    for k in range(n):
        px, py, cx, cy = p[k, 0], p[k, 1], c[k, 0], c[k, 1]
        best = 0.0          # what stands proud: max(0, -along) over the jaw's body
        first = -1          # the most proud sample (the first the pad touches)
        first_across = 0.0
        lo = 0.0
        hi = 0.0
        own = 0
        own_d = np.inf
        beyond = -np.inf    # the nearest of the strip beyond the body's reach from the contact
        left = -np.inf      # the most proud of the strip either side (a V needs both > 0)
        right = -np.inf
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
            if across < 0.0:
                left = max(left, -along)
            elif across > 0.0:
                right = max(right, -along)
            if along >= -back and -along > best:
                best = -along
                first = j
                first_across = across
            elif along < -back and along > beyond:
                beyond = along
            if abs(along) <= tol:
                lo = min(lo, across)
                hi = max(hi, across)
        ok = best <= tol
        kind = FLAT if ok else PROUD
        extent = hi - lo
        if not ok and alpha >= 0.0:
            # level on both sides of the contact: a V; else it meets one side first
            if left > 0.0 and right > 0.0:
                kind, landing, extent = _v_contact(samples, p[k], c[k], own, half_jaw, back,
                                                   tol, alpha, spacing, face)
                if kind == V_CONTACT:
                    best = landing      # where the pad lands, short of the contact
            ok = kind == V_CONTACT
            if not ok:
                extent = hi - lo
                tilt = math.atan2(best, abs(first_across))
                steps = abs(first - own)
                steps = min(steps, m - steps)
                on_face = steps * spacing <= face
                # the pad lands ``best`` short of the contact: its body reaches that far more
                clear = beyond < -(best + back)
                ok = tilt <= alpha and on_face and clear
                if ok:
                    kind = TILTED
                elif not (on_face and clear):
                    kind = BLOCKED
        fits[k] = ok
        protrusion[k] = best
        length[k] = extent
        how[k] = kind
    return fits, protrusion, length, how
