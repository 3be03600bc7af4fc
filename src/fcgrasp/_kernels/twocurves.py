"""Two contacts on two closed curves: the pair law of eq. (9) with each contact on its own curve.

Contact 1 moves on curve ``a`` (its inward normal ``(-tau_y, tau_x)``, eq. (3),
points into the material: the object's outer boundary, counter-clockwise),
contact 2 on curve ``b`` travelled with orientation ``sign_b``: ``+1`` as it
is, ``-1`` reversed -- a hole's boundary, counter-clockwise as every contour,
has its normal pointing into the hole; reversed, into the material around it.
Reversing a curve turns its tangent and its signed curvature (``tau -> -tau``,
``kappa -> -kappa``) and its arc length (``ds' = -ds``), so the pair's errors
and Jacobian are those of :func:`~fcgrasp._kernels.pair.pair_from_frames` on
the turned frame, and the step on ``s2`` is turned back. With ``a = b`` and
``sign_b = +1`` this is the one-curve pair.

The law is the damped Gauss-Newton (Levenberg-Marquardt) step on
``V = |phi|^2 / 2`` of the core's family, scale-free (``K = R J``, ``R`` the
mean of the curves' scales), with backtracking: a step is taken only if it
lowers ``V`` (Lyapunov), else the damping grows. Conventions:
``docs/conventions.md``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .curve import Curve, frame_at_s, wrap
from .pair import pair_from_frames

__all__ = ["two_state", "two_states", "run_two", "CONVERGED", "STALLED", "MAX_ITER",
           "COLLAPSED"]

CONVERGED, STALLED, MAX_ITER, COLLAPSED = 0, 1, 2, 3

#: Largest step of a contact per iteration, relative to R.
MAX_STEP = 0.05


@numba.njit(cache=True, inline="always")
def two_state(s1, s2, a, b, sign_b):
    """``(phi1, phi2, j11, j12, j21, j22, d)`` of contact 1 at ``s1`` on ``a`` and contact 2
    at ``s2`` on ``b`` (orientation ``sign_b``); the Jacobian is by ``(s1, s2)``."""
    x1, y1, t1x, t1y, k1 = frame_at_s(s1, a)
    x2, y2, t2x, t2y, k2 = frame_at_s(s2, b)
    p1, p2, j11, j12, j21, j22, d = pair_from_frames(x1, y1, t1x, t1y, k1, x2, y2,
                                                     sign_b * t2x, sign_b * t2y,
                                                     sign_b * k2)
    return p1, p2, j11, sign_b * j12, j21, sign_b * j22, d


@numba.njit(cache=True)
def two_states(s, a, b, sign_b):
    """:func:`two_state` of each row of ``s`` (B, 2): ``(B, 7)``."""
    a = Curve(*a)
    b = Curve(*b)
    out = np.empty((s.shape[0], 7))
    for i in range(s.shape[0]):
        r = two_state(s[i, 0], s[i, 1], a, b, sign_b)
        for j in range(7):
            out[i, j] = r[j]
    return out


@numba.njit(cache=True)
def run_two(s0, a, b, sign_b, alpha, target, max_iter, min_d):
    """Run every start pair of ``s0`` (B, 2) to a stop.

    Parameters
    ----------
    s0 : ndarray of shape (B, 2)
        Start arc lengths: ``s1`` on ``a``, ``s2`` on ``b``.
    a, b : Curve tuples
    sign_b : float
        ``+1`` or ``-1``: the orientation ``b`` is travelled with.
    alpha : float
        Friction-cone half-angle (only to stop: a run stops once ``max theta <= target``).
    target : float
        The largest error at which a run stops, radians.
    max_iter : int
    min_d : float
        Contacts closer than this have collapsed.

    Returns
    -------
    s : ndarray of shape (B, 2)
    status : ndarray of int, shape (B,)
        :data:`CONVERGED`, :data:`STALLED`, :data:`MAX_ITER` or :data:`COLLAPSED`.
    iterations : ndarray of int, shape (B,)
    """
    a = Curve(*a)
    b = Curve(*b)
    r = 0.5 * (a.length + b.length) / (2.0 * math.pi)
    out = s0.copy()
    status = np.full(s0.shape[0], MAX_ITER, dtype=np.int64)
    iters = np.zeros(s0.shape[0], dtype=np.int64)
    for i in range(s0.shape[0]):
        s1 = wrap(s0[i, 0], a.length)
        s2 = wrap(s0[i, 1], b.length)
        p1, p2, j11, j12, j21, j22, d = two_state(s1, s2, a, b, sign_b)
        v = 0.5 * (p1 * p1 + p2 * p2)
        lam = 1e-3
        k = 0
        while k < max_iter:
            if d < min_d:
                status[i] = COLLAPSED
                break
            if max(abs(p1), abs(p2)) <= target:
                status[i] = CONVERGED
                break
            # K = R J: the step in units of R, J dimensionless
            k11, k12, k21, k22 = r * j11, r * j12, r * j21, r * j22
            g1 = k11 * p1 + k21 * p2
            g2 = k12 * p1 + k22 * p2
            h11 = k11 * k11 + k21 * k21
            h12 = k11 * k12 + k21 * k22
            h22 = k12 * k12 + k22 * k22
            taken = False
            while lam < 1e12:
                m11 = h11 + lam
                m22 = h22 + lam
                det = m11 * m22 - h12 * h12
                u1 = -(m22 * g1 - h12 * g2) / det
                u2 = -(m11 * g2 - h12 * g1) / det
                big = max(abs(u1), abs(u2))
                if big > MAX_STEP:
                    u1 *= MAX_STEP / big
                    u2 *= MAX_STEP / big
                n1 = wrap(s1 + r * u1, a.length)
                n2 = wrap(s2 + r * u2, b.length)
                q1, q2, c11, c12, c21, c22, dn = two_state(n1, n2, a, b, sign_b)
                vn = 0.5 * (q1 * q1 + q2 * q2)
                if vn < v:
                    s1, s2, v, d = n1, n2, vn, dn
                    p1, p2, j11, j12, j21, j22 = q1, q2, c11, c12, c21, c22
                    lam = max(lam * 0.3, 1e-9)
                    taken = True
                    break
                lam *= 10.0
            k += 1
            if not taken:
                status[i] = STALLED
                break
        else:
            if d < min_d:
                status[i] = COLLAPSED
            elif max(abs(p1), abs(p2)) <= target:
                status[i] = CONVERGED
        out[i, 0] = s1
        out[i, 1] = s2
        iters[i] = k
    return out, status, iters
