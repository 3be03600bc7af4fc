"""Unilateral constraints of a contact pair, compiled (Section V, eq. (10)-(21)).

Each hard constraint reaches the kernels as a kind code (``MAX_OPENING`` ...),
four parameters and a gain (:func:`fcgrasp.closure.constraints.kernel_arrays`).
:func:`constraint_terms` gives one constraint's Lyapunov function ``V_c``, its
gradient in ``(s1, s2)`` and whether it is violated (switches on) or released
(switches off, eq. (12)); :func:`update` is the hysteresis of all of them and
the constraint part of the law (eq. (19)-(21)). The meaning of each kind and
its parameters: :mod:`fcgrasp.closure.constraints`. Conventions:
``docs/conventions.md``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .curve import Curve, dkappa_ds, frame_at_s, wrap

__all__ = ["MAX_OPENING", "MIN_OPENING", "AVOID_ARC", "NEAR_CENTER", "LOW_CURVATURE",
           "RELEASE", "NPARAM", "LM", "constraint_terms", "terms_batch", "violations",
           "violation_mask", "update"]

MAX_OPENING = 0
MIN_OPENING = 1
AVOID_ARC = 2
NEAR_CENTER = 3
LOW_CURVATURE = 4
#: Parameters per constraint.
NPARAM = 4
#: A driven error approaches its goal only asymptotically, so "until e <= 0"
#: of eq. (12) is read as "until within 0.5 % of the goal" for the openings
#: (and within half the margin of the arc's end for an avoided arc).
RELEASE = 1.005
#: The law code of Levenberg-Marquardt (:mod:`fcgrasp._kernels.law`), whose
#: constraint phase is a Gauss-Newton step instead of tanh terms.
LM = 2


@numba.njit(cache=True)
def constraint_terms(kind, p, s1, s2, x1, y1, t1x, t1y, k1, x2, y2, t2x, t2y, k2, curve):
    """One constraint at one contact pair.

    Returns ``(V, dV/ds1, dV/ds2, violated, released)``.
    """
    length = curve.length
    r = length / (2.0 * math.pi)
    r2 = r * r
    dx = x1 - x2
    dy = y1 - y2
    if kind == MAX_OPENING or kind == MIN_OPENING:
        c2 = dx * dx + dy * dy
        d1 = (dx * t1x + dy * t1y) / r2   # D of eq. (14), over R**2
        d2 = -(dx * t2x + dy * t2y) / r2
        if kind == MAX_OPENING:
            e = 0.5 * (c2 - p[1] * p[1]) / r2  # eq. (11)
            violated = c2 >= p[0] * p[0]       # eq. (12)
            released = c2 <= (RELEASE * p[1]) ** 2
        else:
            e = 0.5 * (p[1] * p[1] - c2) / r2
            d1 = -d1
            d2 = -d2
            violated = c2 <= p[0] * p[0]
            released = c2 >= (p[1] / RELEASE) ** 2
        return 0.5 * e * e, e * d1, e * d2, violated, released
    if kind == AVOID_ARC:
        start = p[0]
        span = p[1]
        margin = p[2]
        ext = span + 2.0 * margin
        v = 0.0
        g1 = 0.0
        g2 = 0.0
        violated = False
        released = True
        for i in range(2):
            s = s1 if i == 0 else s2
            t = wrap(s - (start - margin), length)
            if t < ext:
                if 0.5 * margin < t < ext - 0.5 * margin:
                    released = False
                if margin <= t < margin + span:
                    violated = True
                # depth: arc-length distance to the nearer end of the widened arc
                if t < 0.5 * ext:
                    e = t / r
                    g = e / r
                else:
                    e = (ext - t) / r
                    g = -e / r
                v += 0.5 * e * e
                if i == 0:
                    g1 = g
                else:
                    g2 = g
        return v, g1, g2, violated, released
    if kind == NEAR_CENTER:
        mx = 0.5 * (x1 + x2) - p[0]
        my = 0.5 * (y1 + y2) - p[1]
        dist2 = mx * mx + my * my
        v = 0.5 * dist2 / r2
        g1 = 0.5 * (mx * t1x + my * t1y) / r2
        g2 = 0.5 * (mx * t2x + my * t2y) / r2
        if p[2] <= 0.0:
            return v, g1, g2, False, True
        return v, g1, g2, dist2 >= p[2] * p[2], dist2 <= 0.25 * p[2] * p[2]
    if kind == LOW_CURVATURE:
        e1 = k1 * r
        e2 = k2 * r
        v = 0.5 * (e1 * e1 + e2 * e2)
        g1 = e1 * r * dkappa_ds(s1, curve)
        g2 = e2 * r * dkappa_ds(s2, curve)
        kmax = max(abs(k1), abs(k2))
        if p[0] <= 0.0:
            return v, g1, g2, False, True
        return v, g1, g2, kmax >= p[0], kmax <= 0.5 * p[0]
    return 0.0, 0.0, 0.0, False, True


@numba.njit(cache=True)
def terms_batch(kind, p, s, curve):
    """One constraint at pairs ``s`` (B, 2): columns ``V, dV/ds1, dV/ds2, violated, released``."""
    curve = Curve(*curve)
    out = np.empty((s.shape[0], 5))
    for i in range(s.shape[0]):
        x1, y1, t1x, t1y, k1 = frame_at_s(s[i, 0], curve)
        x2, y2, t2x, t2y, k2 = frame_at_s(s[i, 1], curve)
        v, g1, g2, vio, rel = constraint_terms(kind, p, s[i, 0], s[i, 1], x1, y1, t1x, t1y,
                                                k1, x2, y2, t2x, t2y, k2, curve)
        out[i, 0] = v
        out[i, 1] = g1
        out[i, 2] = g2
        out[i, 3] = vio
        out[i, 4] = rel
    return out


@numba.njit(cache=True)
def violations(s, curve, ckind, cparam):
    """Which hard constraints each pair of ``s`` (B, 2) violates: ``(B, k)`` bool."""
    curve = Curve(*curve)
    out = np.zeros((s.shape[0], ckind.shape[0]), dtype=np.bool_)
    for b in range(s.shape[0]):
        x1, y1, t1x, t1y, k1 = frame_at_s(s[b, 0], curve)
        x2, y2, t2x, t2y, k2 = frame_at_s(s[b, 1], curve)
        for i in range(ckind.shape[0]):
            out[b, i] = constraint_terms(ckind[i], cparam[i], s[b, 0], s[b, 1], x1, y1, t1x,
                                          t1y, k1, x2, y2, t2x, t2y, k2, curve)[3]
    return out


@numba.njit(cache=True, inline="always")
def violation_mask(ckind, cparam, s1, s2, x1, y1, t1x, t1y, k1, x2, y2, t2x, t2y, k2, curve):
    """Bit ``i`` set where hard constraint ``i`` is violated at the pair."""
    mask = 0
    for i in range(ckind.shape[0]):
        if constraint_terms(ckind[i], cparam[i], s1, s2, x1, y1, t1x, t1y, k1, x2, y2, t2x,
                             t2y, k2, curve)[3]:
            mask |= 1 << i
    return mask


@numba.njit(cache=True, inline="always")
def update(mask, ckind, cparam, cgain, s1, s2, x1, y1, t1x, t1y, k1, x2, y2, t2x, t2y, k2,
           curve, law, cstep):
    """Hysteresis update of the constraints' on/off bits and their control term.

    A constraint switches on where it is violated and off where it is released
    (eq. (12)); the returned step is the constraint part of eq. (19) for the
    constraints that are on.

    Returns ``(mask, any_violated, u1, u2, V_c)`` with ``V_c = sum gain_i V_i`` over
    the constraints that are on.
    """
    scale = curve.length / (2.0 * math.pi)
    any_violated = False
    u1 = 0.0
    u2 = 0.0
    vsum = 0.0
    for i in range(ckind.shape[0]):
        v, g1, g2, violated, released = constraint_terms(
            ckind[i], cparam[i], s1, s2, x1, y1, t1x, t1y, k1, x2, y2, t2x, t2y, k2, curve)
        bit = np.int64(1) << i
        if violated:
            any_violated = True
            mask |= bit
        elif released:
            mask &= ~bit
        if mask & bit:
            vsum += cgain[i] * v  # V_c = sum gain_i V_i over the constraints that are on
            if law == LM:  # its gradient
                u1 += cgain[i] * g1
                u2 += cgain[i] * g2
            else:  # eq. (18)-(19): tanh-normalised terms
                u1 -= cgain[i] * cstep * math.tanh(scale * g1)
                u2 -= cgain[i] * cstep * math.tanh(scale * g2)
    if law == LM and mask != 0:
        # Gauss-Newton step to V_c = 0, reading V_c as e**2 / 2:
        # ds = -e grad e / |grad e|**2 = -2 V_c grad V_c / |grad V_c|**2
        g2sum = u1 * u1 + u2 * u2
        if g2sum * scale * scale > 1e-24 * vsum * vsum:  # else no direction: a stationary V_c
            f = -2.0 * vsum / g2sum
            u1 *= f
            u2 *= f
        else:
            u1 = 0.0
            u2 = 0.0
    return mask, any_violated, u1, u2, vsum
