"""The brute-force baseline, compiled: every pair of ``N`` contour samples.

Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["best_pair", "seed_pairs", "pair_score"]


@numba.njit(cache=True, inline="always")
def pair_score(frames, i, j):
    """``(min(cos theta1, cos theta2), opening)`` of samples ``i``, ``j`` of ``frames``."""
    dx = frames[j, 0] - frames[i, 0]
    dy = frames[j, 1] - frames[i, 1]
    d = math.sqrt(dx * dx + dy * dy)
    if d == 0.0:
        return -1.0, 0.0
    c1 = (frames[i, 2] * dy - frames[i, 3] * dx) / d   # n1 . l12 with n1 = (-tau_y, tau_x)
    c2 = (frames[j, 3] * dx - frames[j, 2] * dy) / d   # -(n2 . l12)
    return min(c1, c2), d


@numba.njit(cache=True)
def best_pair(frames, min_d, max_d):
    """The pair of rows of ``frames`` (N, 5: x, y, tau_x, tau_y, kappa) with the smallest
    ``max(theta1, theta2)`` among openings in ``[min_d, max_d)``; ties go to the smaller
    opening. Returns ``(i, j, min(cos theta1, cos theta2))``, ``-inf`` if no pair qualifies.
    """
    n = frames.shape[0]
    best = -np.inf  # the largest min(cos theta1, cos theta2) = the smallest max theta
    best_d = np.inf
    bi = 0
    bj = 1
    for i in range(n):
        for j in range(i + 1, n):
            c, d = pair_score(frames, i, j)
            if d < min_d or d >= max_d:
                continue
            if c > best or (c == best and d < best_d):
                best = c
                best_d = d
                bi = i
                bj = j
    return bi, bj, best


@numba.njit(cache=True)
def seed_pairs(frames, min_d, max_d, k, gap):
    """Up to ``k`` good and mutually distant pairs of rows of ``frames`` (N, 5).

    Pairs are ranked by ``min(cos theta1, cos theta2)`` (openings in
    ``[min_d, max_d)``); each chosen pair suppresses every pair within ``gap``
    samples of it in both indices (cyclically, either order), so that the seeds
    lie in different basins. Returns ``(m, 2)`` sample indices, best first.
    """
    n = frames.shape[0]
    score = np.full((n, n), -np.inf)
    for i in range(n):
        for j in range(i + 1, n):
            c, d = pair_score(frames, i, j)
            if min_d <= d < max_d:
                score[i, j] = c
    out = np.empty((k, 2), dtype=np.int64)
    m = 0
    while m < k:
        best = -np.inf
        bi = -1
        bj = -1
        for i in range(n):
            for j in range(i + 1, n):
                if score[i, j] > best:
                    best = score[i, j]
                    bi = i
                    bj = j
        if bi < 0:
            break
        out[m, 0] = bi
        out[m, 1] = bj
        m += 1
        for di in range(-gap, gap + 1):
            for dj in range(-gap, gap + 1):
                a = (bi + di) % n
                b = (bj + dj) % n
                score[min(a, b), max(a, b)] = -np.inf
    return out[:m]
