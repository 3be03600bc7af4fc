"""Whether contact pairs are grasps, compiled: the one test used everywhere.

A pair is a grasp when it is force closure (``max theta <= alpha``), satisfies
every hard constraint and has not collapsed (``|p1 - p2| >= min_opening R``):
:func:`fcgrasp._kernels.pair.is_grasp`. :func:`assess` applies it to a batch
of pairs with the problem of :mod:`fcgrasp._kernels.law`. Conventions:
``docs/conventions.md``.
"""

from __future__ import annotations

import numba
import numpy as np

from .constraints import violation_mask
from .curve import TWO_PI, Curve, frame_at_s
from .law import TRAJECTORY_COLUMNS, Problem, run_pair, run_state
from .outline import check_pairs
from .pair import fill_rows, is_grasp, pair_from_frames

__all__ = ["assess", "run_one", "run_checked", "run_assess", "ASSESS_COLUMNS"]

#: Columns of :func:`assess`.
ASSESS_COLUMNS = ("theta1", "theta2", "opening", "violated_mask", "grasp")


@numba.njit(cache=True)
def assess(s, curve, problem):
    """Errors, opening, violated hard constraints and the grasp test of pairs ``s`` (B, 2).

    Returns
    -------
    ndarray of shape (B, 5)
        :data:`ASSESS_COLUMNS`; the mask has bit ``i`` set where hard
        constraint ``i`` is violated, ``grasp`` is 1.0 or 0.0.
    """
    curve = Curve(*curve)
    problem = Problem(*problem)
    min_d = problem.min_opening * curve.length / TWO_PI
    out = np.empty((s.shape[0], 5))
    for b in range(s.shape[0]):
        s1 = s[b, 0]
        s2 = s[b, 1]
        x1, y1, t1x, t1y, k1 = frame_at_s(s1, curve)
        x2, y2, t2x, t2y, k2 = frame_at_s(s2, curve)
        phi1, phi2, _, _, _, _, d = pair_from_frames(x1, y1, t1x, t1y, k1, x2, y2, t2x, t2y, k2)
        mask = violation_mask(problem.ckind, problem.cparam, s1, s2, x1, y1, t1x, t1y, k1,
                              x2, y2, t2x, t2y, k2, curve)
        out[b, 0] = abs(phi1)
        out[b, 1] = abs(phi2)
        out[b, 2] = d
        out[b, 3] = mask
        out[b, 4] = 1.0 if is_grasp(max(abs(phi1), abs(phi2)), d, mask, problem.alpha,
                                    min_d) else 0.0
    return out


@numba.njit(cache=True)
def run_one(s1, s2, curve, problem, traj, rows):
    """One run of the law from ``(s1, s2)`` recording ``traj`` (T, 5), then the grasp test.

    Fills ``rows`` (6, 2) with the final arc lengths, the two points, the two inward
    normals and ``theta1, theta2`` (a row each); returns ``(status, iterations,
    violated_mask, grasp)``.
    """
    curve = Curve(*curve)
    problem = Problem(*problem)
    a, b, status, it = run_pair(s1, s2, curve, problem, traj)
    x1, y1, t1x, t1y, k1 = frame_at_s(a, curve)
    x2, y2, t2x, t2y, k2 = frame_at_s(b, curve)
    phi1, phi2, _, _, _, _, d = pair_from_frames(x1, y1, t1x, t1y, k1, x2, y2, t2x, t2y, k2)
    mask = violation_mask(problem.ckind, problem.cparam, a, b, x1, y1, t1x, t1y, k1, x2, y2,
                          t2x, t2y, k2, curve)
    fill_rows(rows, a, b, x1, y1, t1x, t1y, x2, y2, t2x, t2y, phi1, phi2)
    min_d = problem.min_opening * curve.length / TWO_PI
    return status, it, mask, is_grasp(max(abs(phi1), abs(phi2)), d, mask, problem.alpha, min_d)


@numba.njit(cache=True)
def run_checked(s1, s2, curve, problem, traj, rows, polygon, half_width):
    """:func:`run_one`, then, if the final pair is a grasp, its check on the input polygon
    (:func:`fcgrasp._kernels.outline.check_pairs`), in one call.

    ``polygon`` is ``(xy, cum, length, origin, cell, side, start, edges, sagitta)``
    (:meth:`fcgrasp.geometry.outline.Outline.polygon`). Returns :func:`run_one`'s
    ``(status, iterations, violated_mask, grasp)`` and the check's ``theta1, theta2,
    distance1, distance2`` (zeros when the pair is no grasp: not checked).
    """
    status, it, mask, grasp = run_one(s1, s2, curve, problem, traj, rows)
    if not grasp:
        return status, it, mask, grasp, 0.0, 0.0, 0.0, 0.0
    xy, cum, length, origin, cell, side, start, edges, sagitta = polygon
    out = check_pairs(rows[0:1], curve, xy, cum, length, origin, cell, side, start, edges,
                      sagitta, half_width)
    return status, it, mask, grasp, out[0, 0], out[0, 1], out[0, 2], out[0, 3]


@numba.njit(cache=True, parallel=True)
def run_assess(starts, curve, problem):
    """Run a batch of starts ``(B, 2)`` on all cores and assess each final pair, in one loop.

    Returns ``rows`` (B, 6, 2) as :func:`run_one` fills them (final
    arc lengths, points, inward normals, ``theta1, theta2``), status ``(B,)``, iterations
    ``(B,)`` and the columns of :func:`assess` ``(B, 5)`` (errors,
    opening, violated hard constraints, the grasp test), taken from the run's final state:
    it holds the frames at the final arc lengths.
    """
    curve = Curve(*curve)
    problem = Problem(*problem)
    n = starts.shape[0]
    rows = np.empty((n, 6, 2))
    status = np.empty(n, dtype=np.int64)
    iters = np.empty(n, dtype=np.int64)
    out = np.empty((n, 5))
    min_d = problem.min_opening * curve.length / TWO_PI
    empty = np.empty((0, TRAJECTORY_COLUMNS))
    for b in numba.prange(n):
        st, code, it = run_state(starts[b, 0], starts[b, 1], curve, problem, empty)
        status[b] = code
        iters[b] = it
        mask = violation_mask(problem.ckind, problem.cparam, st.s1, st.s2, st.x1, st.y1,
                              st.t1x, st.t1y, st.k1, st.x2, st.y2, st.t2x, st.t2y, st.k2, curve)
        fill_rows(rows[b], st.s1, st.s2, st.x1, st.y1, st.t1x, st.t1y, st.x2, st.y2, st.t2x,
                  st.t2y, st.phi1, st.phi2)
        theta = max(abs(st.phi1), abs(st.phi2))
        out[b, 0] = abs(st.phi1)
        out[b, 1] = abs(st.phi2)
        out[b, 2] = st.d
        out[b, 3] = mask
        out[b, 4] = 1.0 if is_grasp(theta, st.d, mask, problem.alpha, min_d) else 0.0
    return rows, status, iters, out
