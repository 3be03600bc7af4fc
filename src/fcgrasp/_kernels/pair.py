"""A contact pair: signed errors, their Jacobian, the opening, and whether it is a grasp.

For contacts ``p1 = p(s1)``, ``p2 = p(s2)`` with unit inward normals
``n_i = (-tau_iy, tau_ix)`` (eq. (3)): ``phi1`` is the signed angle from
``n1`` to ``l12 = (p2 - p1)/d`` and ``phi2`` from ``n2`` to ``-l12``, so that
``theta_i = |phi_i|`` are the errors of eq. (5)-(6). With ``lp = l12``
rotated by +90 degrees and signed curvature ``kappa`` (``dn/ds = -kappa tau``)::

    J = d(phi1, phi2)/d(s1, s2) = [[-lp.tau1/d - kappa1,  lp.tau2/d         ],
                                   [-lp.tau1/d,           lp.tau2/d - kappa2]]

``grad V = J^T phi`` equals the Appendix's ``A1^T e1 + A2^T e2`` (eq. (8))
and stays exact at ``theta = 0``. Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .curve import Curve, frame_at_s

__all__ = ["pair_from_frames", "pair_state", "pair_states", "is_grasp", "collapsed", "fill_rows"]


@numba.njit(cache=True, inline="always")
def pair_from_frames(x1, y1, t1x, t1y, k1, x2, y2, t2x, t2y, k2):
    """Signed errors, their Jacobian and the opening from the two contact frames.

    Returns ``(phi1, phi2, j11, j12, j21, j22, d)``; a pair at one point
    (``d = 0``) has ``phi = (pi, pi)`` and ``J = 0``.
    """
    dx = x2 - x1
    dy = y2 - y1
    d = math.sqrt(dx * dx + dy * dy)
    if d == 0.0:
        return math.pi, math.pi, 0.0, 0.0, 0.0, 0.0, 0.0
    lx = dx / d
    ly = dy / d
    n1x = -t1y
    n1y = t1x
    n2x = -t2y
    n2y = t2x
    phi1 = math.atan2(n1x * ly - n1y * lx, n1x * lx + n1y * ly)
    phi2 = math.atan2(n2y * lx - n2x * ly, -(n2x * lx + n2y * ly))
    a1 = (-ly * t1x + lx * t1y) / d  # lp = (-ly, lx)
    a2 = (-ly * t2x + lx * t2y) / d
    return phi1, phi2, -a1 - k1, a2, -a1, a2 - k2, d


@numba.njit(cache=True, inline="always")
def pair_state(s1, s2, curve):
    """:func:`pair_from_frames` at arc lengths ``(s1, s2)`` of ``curve``."""
    x1, y1, t1x, t1y, k1 = frame_at_s(s1, curve)
    x2, y2, t2x, t2y, k2 = frame_at_s(s2, curve)
    return pair_from_frames(x1, y1, t1x, t1y, k1, x2, y2, t2x, t2y, k2)


@numba.njit(cache=True)
def pair_states(s, curve):
    """:func:`pair_state` of each row of ``s`` (B, 2): ``(B, 7)``."""
    curve = Curve(*curve)
    out = np.empty((s.shape[0], 7))
    for i in range(s.shape[0]):
        r = pair_state(s[i, 0], s[i, 1], curve)
        for j in range(7):
            out[i, j] = r[j]
    return out


@numba.njit(cache=True, inline="always")
def collapsed(d, min_d):
    """The one definition of collapsed fingers: contacts closer than ``min_d``."""
    return d < min_d


@numba.njit(cache=True, inline="always")
def is_grasp(theta_max, d, violated_mask, alpha, min_d):
    """Whether a pair is a grasp: force closure (``max theta <= alpha``), every hard
    constraint satisfied (no bit of ``violated_mask`` set) and not collapsed."""
    return theta_max <= alpha and not collapsed(d, min_d) and violated_mask == 0


@numba.njit(cache=True, inline="always")
def fill_rows(rows, a, b, x1, y1, t1x, t1y, x2, y2, t2x, t2y, phi1, phi2):
    """Write a pair's arc lengths, points, inward normals ``(-tau_y, tau_x)`` (eq. (3)) and
    ``theta1, theta2`` into the rows of ``rows`` (6, 2), in that order."""
    rows[0, 0] = a
    rows[0, 1] = b
    rows[1, 0] = x1
    rows[1, 1] = y1
    rows[2, 0] = x2
    rows[2, 1] = y2
    rows[3, 0] = -t1y
    rows[3, 1] = t1x
    rows[4, 0] = -t2y
    rows[4, 1] = t2x
    rows[5, 0] = abs(phi1)
    rows[5, 1] = abs(phi2)
