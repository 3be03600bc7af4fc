"""The end-game of the ``n``-contact search, compiled: exact epsilon climbed by sequential
linear programs in a trust region.

At the top of its basin the Ferrari-Canny quality (Q1 of :mod:`fcgrasp._kernels.multi`) is a
kink, the minimum of several facet offsets ``b_f(s)``; the soft-min law (Q2) zigzags there,
ever colder. Here each step solves the linear model of the minimum in a box of half-width
``r`` (in units of ``R = L / 2 pi``) about the contacts::

    max t  s.t.  t <= b_f + g_f . d  (every facet f),   |d_i| <= r            (P1)

with ``g_f = db_f/ds`` (:func:`fcgrasp._kernels.multi.hull_facets`), a linear program of
``n + 1`` unknowns that :func:`lp_max_min` solves by the simplex method. A trial ``s + d``
is accepted when the exact epsilon rises by at least a tenth of the model's gain
``t - epsilon``; the box doubles after a good step that reached its wall and shrinks
fourfold after a rejected one::

    rho = (epsilon(s + d) - epsilon(s)) / (t - epsilon(s))                    (P2)

Where ``n + 1`` facets meet at the top (the generic case), the steps converge
quadratically; the run ends when the model gains nothing more (:data:`GAIN_TOL`), a step
gains less than :data:`SLOW_GAIN`, or the box is below :data:`MIN_RADIUS`. Epsilon rises,
so ``V = (1 - epsilon)**2 / 2`` (the Lyapunov function of the law at ``T = 0``) falls at
every accepted step; a step never collapses two contacts or breaks a hard constraint. Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import numba
import numpy as np

from .curve import TWO_PI, Curve, wrap
from .multi import (COLLAPSED, COLLAPSED_BIT, CONVERGED, MAX_ITER, STALLED, VIOLATED,
                    MultiProblem, hull_facets, run_fingers, violation, wrenches_from_frames)
from .multi import _frames, _record

__all__ = ["lp_max_min", "polish_fingers", "fingers_batch", "START_RADIUS",
           "MIN_RADIUS", "GAIN_TOL", "SLOW_GAIN", "ACCEPT", "GOOD"]

#: The box's first half-width and the smallest one (times ``R``).
START_RADIUS = 0.03
MIN_RADIUS = 1e-9
#: The model's gain (P1) below which the contacts are at the top, and the rise of epsilon
#: of an accepted step below which they are as good as there (a step along a curved ridge,
#: where the linear model gains little at a time, ends the run).
GAIN_TOL = 1e-10
SLOW_GAIN = 1e-6
#: Accept a trial at ``rho >= ACCEPT`` (P2); double the box at ``rho >= GOOD`` on its wall.
ACCEPT = 0.1
GOOD = 0.75
#: Pivots of a simplex before it gives up (then no step).
MAX_PIVOTS = 200
#: Reduced costs and pivots below this are zero.
PIVOT_TOL = 1e-12


@numba.njit(cache=True)
def lp_max_min(offsets, grads, k, radius, d):
    """Solve (P1) over the first ``k`` facets: the step ``d`` (n,) in the box ``|d_i| <=
    radius`` that maximises ``min_f offsets[f] + grads[f] . d``; returns that maximum
    (``-inf`` if the simplex fails: then ``d`` is zero).

    Facets that cannot be the minimum anywhere in the box are dropped first. With
    ``x = d + radius`` (in ``[0, 2 radius]``) and ``t = tau - shift``, ``shift`` making the
    corner ``x = 0, tau = 0`` feasible, (P1) is ``max tau`` over ``x, tau >= 0`` with
    ``tau - g_f . x <= b_f - radius sum_i g_fi + shift`` and ``x_i <= 2 radius``: a dense
    tableau from the slack basis, Bland's rule against cycling.
    """
    n = grads.shape[1]
    upper = np.inf
    for f in range(k):
        g1 = 0.0
        for i in range(n):
            g1 += abs(grads[f, i])
        upper = min(upper, offsets[f] + radius * g1)
    keep = np.empty(k, dtype=np.int64)
    rows = 0
    shift = 0.0
    for f in range(k):
        g1 = 0.0
        gs = 0.0
        for i in range(n):
            g1 += abs(grads[f, i])
            gs += grads[f, i]
        if offsets[f] - radius * g1 <= upper:
            keep[rows] = f
            rows += 1
            shift = max(shift, radius * gs - offsets[f])
    m = rows + n
    cols = n + 1 + m
    tab = np.zeros((m + 1, cols + 1))
    basis = np.empty(m, dtype=np.int64)
    for r in range(rows):
        f = keep[r]
        gs = 0.0
        for i in range(n):
            tab[r, i] = -grads[f, i]
            gs += grads[f, i]
        tab[r, n] = 1.0
        tab[r, cols] = max(offsets[f] - radius * gs + shift, 0.0)
    for i in range(n):
        tab[rows + i, i] = 1.0
        tab[rows + i, cols] = 2.0 * radius
    for r in range(m):
        tab[r, n + 1 + r] = 1.0
        basis[r] = n + 1 + r
    tab[m, n] = -1.0  # the objective row: z - tau = 0
    for i in range(n):
        d[i] = 0.0
    optimal = False
    for _ in range(MAX_PIVOTS):
        enter = -1
        for j in range(cols):
            if tab[m, j] < -PIVOT_TOL:
                enter = j
                break
        if enter < 0:
            optimal = True
            break
        leave = -1
        best = np.inf
        for r in range(m):
            if tab[r, enter] > PIVOT_TOL:
                ratio = tab[r, cols] / tab[r, enter]
                if ratio < best or (ratio == best and leave >= 0 and basis[r] < basis[leave]):
                    best = ratio
                    leave = r
        if leave < 0:
            return -np.inf  # unbounded: impossible in a box, a numerical failure
        p = tab[leave, enter]
        for j in range(cols + 1):
            tab[leave, j] /= p
        for r in range(m + 1):
            if r != leave and tab[r, enter] != 0.0:
                a = tab[r, enter]
                for j in range(cols + 1):
                    tab[r, j] -= a * tab[leave, j]
        basis[leave] = enter
    if not optimal:
        return -np.inf
    for r in range(m):
        if basis[r] < n:
            d[basis[r]] = tab[r, cols]
    for i in range(n):
        d[i] = min(max(d[i] - radius, -radius), radius)
    value = np.inf  # the model's minimum at the rounded step, not the tableau's tau
    for r in range(rows):
        f = keep[r]
        v = offsets[f]
        for i in range(n):
            v += grads[f, i] * d[i]
        value = min(value, v)
    return value


@numba.njit(cache=True)
def _facets_at(s, curve, centroid, problem, fr, w, dw, offsets, grads):
    """``(epsilon, mask, k)`` at contacts ``s``, the facets (scaled to steps in units of
    ``R``) into ``offsets`` and ``grads``."""
    scale = curve.length / TWO_PI
    _frames(s, curve, fr)
    mask = violation(s, fr, curve.length, problem.min_opening * scale, problem.min_spacing,
                     problem.max_span, problem.arcs)
    wrenches_from_frames(fr, centroid[0], centroid[1], problem.alpha, 1.0 / scale, w, dw)
    k = hull_facets(w, dw, offsets, grads)
    eps = -1.0  # no plane: as hull_quality
    if k > 0:
        eps = np.inf
        for f in range(k):
            eps = min(eps, offsets[f])
            for i in range(grads.shape[1]):
                grads[f, i] *= scale
    return eps, mask, k


@numba.njit(cache=True)
def polish_fingers(start, curve, centroid, problem, traj, out):
    """Climb the exact epsilon (Q1) from contacts ``start`` (n,) by the steps (P1)-(P2).

    Parameters
    ----------
    start : ndarray of shape (n,)
        Start arc lengths (wrapped here).
    curve : Curve
    centroid : ndarray of shape (2,)
    problem : MultiProblem
        ``alpha``, the constraints, ``max_step`` (the largest box, times ``R``),
        ``target`` and ``max_iter`` (accepted steps) are used; the law's fields are not.
    traj : ndarray of shape (T, n + 3)
        As :func:`fcgrasp._kernels.multi.run_fingers` records: the arc lengths, epsilon,
        ``V = (1 - epsilon)**2 / 2`` and the stage (0) per accepted step, row 0 the start.
    out : ndarray of shape (n,)
        The final arc lengths.

    Returns
    -------
    status, iterations, epsilon, mask
        As :func:`fcgrasp._kernels.multi.run_fingers`: converged (at the top, force
        closure), stalled (at the top without), max_iter, collapsed or violated (the start).
    """
    curve = Curve(*curve)
    problem = MultiProblem(*problem)
    n = start.shape[0]
    length = curve.length
    scale = length / TWO_PI
    rows = 2 * (2 * n) * (2 * n - 1) * (2 * n - 2) // 6
    fr = np.empty((n, 5))
    w = np.empty((2 * n, 3))
    dw = np.empty((2 * n, 3))
    offsets = np.empty(rows)
    grads = np.empty((rows, n))
    t_offsets = np.empty(rows)
    t_grads = np.empty((rows, n))
    s = np.empty(n)
    trial = np.empty(n)
    d = np.empty(n)
    for i in range(n):
        s[i] = wrap(start[i], length)
    eps, mask, k = _facets_at(s, curve, centroid, problem, fr, w, dw, offsets, grads)
    _record(traj, 0, s, eps, 0.5 * (1.0 - eps) * (1.0 - eps), 0.0)
    if mask & COLLAPSED_BIT:
        status = COLLAPSED
    elif mask != 0:
        status = VIOLATED
    else:
        status = CONVERGED
    it = 0
    radius = min(START_RADIUS, problem.max_step)
    while status == CONVERGED and k > 0 and eps < problem.target:
        if it >= problem.max_iter:
            status = MAX_ITER
            break
        if radius < MIN_RADIUS:
            break
        top = lp_max_min(offsets, grads, k, radius, d)
        gain = top - eps
        if not gain > GAIN_TOL:
            if top == -np.inf:
                radius *= 0.25  # the simplex failed: a smaller box is better conditioned
                continue
            break
        wall = 0.0
        for i in range(n):
            trial[i] = wrap(s[i] + scale * d[i], length)
            wall = max(wall, abs(d[i]))
        eps_t, mask_t, k_t = _facets_at(trial, curve, centroid, problem, fr, w, dw,
                                        t_offsets, t_grads)
        rho = (eps_t - eps) / gain
        if mask_t == 0 and k_t > 0 and eps_t > eps and rho >= ACCEPT:
            it += 1
            slow = eps_t - eps < SLOW_GAIN
            for i in range(n):
                s[i] = trial[i]
            for f in range(k_t):
                offsets[f] = t_offsets[f]
                for i in range(n):
                    grads[f, i] = t_grads[f, i]
            k = k_t
            eps = eps_t
            _record(traj, it, s, eps, 0.5 * (1.0 - eps) * (1.0 - eps), 0.0)
            if slow:
                break
            if rho >= GOOD and wall >= 0.99 * radius:
                radius = min(2.0 * radius, problem.max_step)
        else:
            radius *= 0.25
    for i in range(n):
        out[i] = s[i]
    if status == CONVERGED and not eps > 0.0:
        status = STALLED
    return status, it, eps, mask


@numba.njit(cache=True)
def fingers_batch(starts, curve, centroid, problem, traj, polish):
    """The N-finger law (:func:`~fcgrasp._kernels.multi.run_fingers`) or, with ``polish``,
    the end-game (:func:`polish_fingers`) from each row of ``starts`` (B, n), one after the
    other (a search's batch takes a millisecond or two: less than the threads of a parallel
    region take to wake on a busy machine), recording into ``traj[r]`` (``traj``: (B, T,
    n + 3), or (B, 0, n + 3) not to record); returns the final arc lengths (B, n), status,
    iterations, epsilon and violation mask (B,) each."""
    b = starts.shape[0]
    n = starts.shape[1]
    final = np.empty((b, n))
    status = np.empty(b, dtype=np.int64)
    iters = np.empty(b, dtype=np.int64)
    eps = np.empty(b)
    mask = np.empty(b, dtype=np.int64)
    for r in range(b):
        if polish:
            st, it, e, m = polish_fingers(starts[r], curve, centroid, problem, traj[r], final[r])
        else:
            st, it, e, m = run_fingers(starts[r], curve, centroid, problem, traj[r], final[r])
        status[r] = st
        iters[r] = it
        eps[r] = e
        mask[r] = m
    return final, status, iters, eps, mask
