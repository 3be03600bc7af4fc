"""Every ``n``-tuple of contour samples, compiled: the brute-force baseline of the
``n``-finger law and the coarse seeds of its multi-start search.

A tuple's quality is the Ferrari-Canny epsilon (Q1 of :mod:`fcgrasp._kernels.multi`) of its
samples' edge wrenches; tuples with a sample in an avoided arc, two samples collapsed,
closer than the spacing or farther apart than the span are skipped. Tuples are the
increasing index sequences ``i1 < ... < in``. Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .multi import hull_above, hull_quality, wrenches_from_frames

__all__ = ["best_tuple", "top_tuples"]


@numba.njit(cache=True)
def _tuple_quality(idx, frames, ok, cx, cy, alpha, inv_r, min_d, min_spacing, max_span,
                   fr, w, dw):
    n = idx.shape[0]
    for a in range(n):
        if not ok[idx[a]]:
            return -np.inf
        for c in range(5):
            fr[a, c] = frames[idx[a], c]
    for a in range(n):
        for c in range(a + 1, n):
            d = math.hypot(fr[c, 0] - fr[a, 0], fr[c, 1] - fr[a, 1])
            if d < min_d or d < min_spacing or d > max_span:
                return -np.inf
    wrenches_from_frames(fr, cx, cy, alpha, inv_r, w, dw)
    return hull_quality(w)


@numba.njit(cache=True)
def _next_tuple(idx, lo, hi):
    """Advance ``idx[lo:]`` to the next increasing tuple below ``hi``; False when done."""
    n = idx.shape[0]
    p = n - 1
    while p >= lo and idx[p] == hi - n + p:
        p -= 1
    if p < lo:
        return False
    idx[p] += 1
    for q in range(p + 1, n):
        idx[q] = idx[q - 1] + 1
    return True


@numba.njit(cache=True, parallel=True)
def best_tuple(frames, ok, n, cx, cy, alpha, inv_r, min_d, min_spacing, max_span):
    """The best ``n``-tuple of rows of ``frames`` (N, 5) by the quality (Q1), every tuple
    ``i1 < ... < in`` tried, rows with ``ok`` False and tuples breaking the spacing or the
    span skipped. Returns the indices ``(n,)``, the quality (``-inf``: none qualifies) and
    the number of tuples."""
    m = frames.shape[0]
    best_q = np.full(m, -np.inf)
    best_idx = np.zeros((m, n), dtype=np.int64)
    count = np.zeros(m, dtype=np.int64)
    for first in numba.prange(m - n + 1):
        idx = np.empty(n, dtype=np.int64)
        fr = np.empty((n, 5))
        w = np.empty((2 * n, 3))
        dw = np.empty((2 * n, 3))
        idx[0] = first
        for a in range(1, n):
            idx[a] = first + a
        go = True
        while go:
            q = _tuple_quality(idx, frames, ok, cx, cy, alpha, inv_r, min_d, min_spacing,
                               max_span, fr, w, dw)
            count[first] += 1
            if q > best_q[first]:
                best_q[first] = q
                best_idx[first] = idx
            go = _next_tuple(idx, 1, m)
    k = np.argmax(best_q)
    return best_idx[k].copy(), best_q[k], count.sum()


@numba.njit(cache=True)
def _kth_largest(q, upto, k):
    """The ``k``-th largest of ``q[:upto]`` (``-inf`` if there are fewer)."""
    if upto < k:
        return -np.inf
    return np.sort(q[:upto])[upto - k]


#: Facets kept to drop tuples at once (:func:`top_tuples`).
WITNESSES = 4


@numba.njit(cache=True)
def top_tuples(frames, ok, n, cx, cy, alpha, inv_r, min_d, min_spacing, max_span, k):
    """Up to ``k`` best ``n``-tuples of rows of ``frames`` (N, 5), at most one per first
    index (so that they differ), best first: ``(m, n)`` indices and ``(m,)`` qualities.

    The samples' wrenches and which pairs may be held together are computed once; a tuple
    is dropped as soon as a facet of its hull is below both the best tuple of its first
    index so far and the ``k``-th best of the first indices before (it can enter neither),
    or at once when all its wrenches are below the plane of one of the last
    :data:`WITNESSES` facets that dropped a tuple (:func:`fcgrasp._kernels.multi.hull_above`).
    """
    m = frames.shape[0]
    wr = np.empty((2 * m, 3))
    dwr = np.empty((2 * m, 3))
    wrenches_from_frames(frames, cx, cy, alpha, inv_r, wr, dwr)
    pair = np.zeros((m, m), dtype=np.bool_)
    for a in range(m):
        for c in range(a + 1, m):
            d = math.hypot(frames[c, 0] - frames[a, 0], frames[c, 1] - frames[a, 1])
            pair[a, c] = ok[a] and ok[c] and not (d < min_d or d < min_spacing
                                                  or d > max_span)
    q_first = np.full(m, -np.inf)
    idx_first = np.zeros((m, n), dtype=np.int64)
    idx = np.empty(n, dtype=np.int64)
    w = np.empty((2 * n, 3))
    # unit normals of the last WITNESSES facets that dropped a tuple, and each sample's
    # support along them: a tuple whose samples all lie below one plane by more than the floor
    # (floor >= 0) cannot be better than the floor
    witness = np.zeros(3)
    support = np.full((WITNESSES, m), np.inf)
    slot = 0
    for first in range(m - n + 1):
        kth = _kth_largest(q_first, first, k)
        idx[0] = first
        for a in range(1, n):
            idx[a] = first + a
        go = True
        while go:
            fits = True
            for a in range(n):
                for c in range(a + 1, n):
                    if not pair[idx[a], idx[c]]:
                        fits = False
            floor = max(q_first[first], kth)
            if fits and floor >= 0.0:
                for r in range(WITNESSES):
                    h = -np.inf
                    for a in range(n):
                        h = max(h, support[r, idx[a]])
                    if h <= floor:
                        fits = False
                        break
            if fits:
                for a in range(n):
                    for e in range(2):
                        for c in range(3):
                            w[2 * a + e, c] = wr[2 * idx[a] + e, c]
                q = hull_above(w, floor, witness)
                if q <= floor and q != -1.0:  # dropped by a facet: a new witness
                    for j in range(m):
                        support[slot, j] = max(
                            witness[0] * wr[2 * j, 0] + witness[1] * wr[2 * j, 1]
                            + witness[2] * wr[2 * j, 2],
                            witness[0] * wr[2 * j + 1, 0] + witness[1] * wr[2 * j + 1, 1]
                            + witness[2] * wr[2 * j + 1, 2])
                    slot = (slot + 1) % WITNESSES
                if q > q_first[first] and q > kth:
                    q_first[first] = q
                    idx_first[first] = idx
            go = _next_tuple(idx, 1, m)
    order = np.argsort(-q_first)
    cnt = 0
    for r in range(m):
        if q_first[order[r]] > -np.inf:
            cnt += 1
    cnt = min(cnt, k)
    out = np.empty((cnt, n), dtype=np.int64)
    qs = np.empty(cnt)
    for r in range(cnt):
        out[r] = idx_first[order[r]]
        qs[r] = q_first[order[r]]
    return out, qs
