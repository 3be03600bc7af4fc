"""One frame of grasp tracking, compiled (Section VI): carry the contacts, run the law.

:func:`track_step` carries both contacts to the new contour by their place in
the world (the nearest point, :mod:`fcgrasp._kernels.nearest`), runs the
problem's control law from there for at most its ``max_iter`` iterations (the
frame's budget) and tests the result with the one grasp test
(:func:`fcgrasp._kernels.pair.is_grasp`), on arrival and at the end.

:func:`track_two_step` is the same frame for a pair whose contacts are on two
curves (a rim of an object with holes): each contact is carried to the nearest
point of its own curve and the two-curve law runs from there
(:func:`fcgrasp._kernels.twocurves.run_two`, eq. (9) per curve).
Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

from collections import namedtuple

import numba
import numpy as np

from .constraints import violation_mask
from .curve import TWO_PI, Curve, frame
from .law import COLLAPSED, TRAJECTORY_COLUMNS, Problem, run_pair
from .nearest import coarse, nearest_one, nearest_pair
from .pair import fill_rows, is_grasp, pair_from_frames
from .twocurves import run_two, two_state

__all__ = ["TrackStep", "track_step", "track_two_step"]

#: The outcome of a frame, as :func:`track_step` returns it: the final arc lengths;
#: how the law stopped and after how many iterations; whether the pair is a grasp at
#: the end and was one on arrival; the violated hard constraints (bit masks) at the end
#: and on arrival; the largest error at the end and on arrival; the final opening;
#: whether the carried contacts had run together.
TrackStep = namedtuple("TrackStep", [
    "s1", "s2", "law_status", "iterations", "grasp", "arrived", "mask", "arrival_mask",
    "theta_max", "arrival_theta", "opening", "carried_collapsed"])


@numba.njit(cache=True)
def track_step(q, curve, problem, samples, rows):
    """Carry the world points ``q`` (2, 2) to ``curve`` and run the law.

    ``samples`` is the coarse pass of the nearest-point search. Fills ``rows``
    (6, 2) with the final arc lengths, the two points, the two inward normals
    and the errors ``theta1, theta2`` (a row each) and returns the fields of
    :data:`TrackStep` as a plain tuple (numba boxes a named tuple through its
    class on every call).
    """
    curve = Curve(*curve)
    problem = Problem(*problem)
    min_d = problem.min_opening * curve.length / TWO_PI
    s1, s2 = nearest_pair(q[0, 0], q[0, 1], q[1, 0], q[1, 1], curve, samples)
    # the law records its start -- the carried pair -- in row 0: theta and the
    # violated constraints on arrival without evaluating the pair again
    traj = np.empty((1, TRAJECTORY_COLUMNS))
    a, b, status, it = run_pair(s1, s2, curve, problem, traj)
    arrival = max(traj[0, 2], traj[0, 3])
    amask = np.int64(traj[0, 4])
    carried_collapsed = status == COLLAPSED and it == 0  # refused at the start
    x1, y1, t1x, t1y, k1 = frame(a, curve)
    x2, y2, t2x, t2y, k2 = frame(b, curve)
    phi1, phi2, _, _, _, _, d = pair_from_frames(x1, y1, t1x, t1y, k1, x2, y2, t2x, t2y, k2)
    mask = violation_mask(problem.ckind, problem.cparam, a, b, x1, y1, t1x, t1y, k1, x2, y2,
                          t2x, t2y, k2, curve)
    theta = max(abs(phi1), abs(phi2))
    # on arrival, the carried pair's opening is only known to be below min_d when the
    # law refused it; at the end, the one grasp test on the final pair
    arrived = arrival <= problem.alpha and not carried_collapsed and amask == 0
    fill_rows(rows, a, b, x1, y1, t1x, t1y, x2, y2, t2x, t2y, phi1, phi2)
    return (a, b, status, it, is_grasp(theta, d, mask, problem.alpha, min_d), arrived, mask,
            amask, theta, arrival, d, carried_collapsed)


@numba.njit(cache=True)
def track_two_step(q, a, b, sign_b, alpha, target, max_iter, min_d, samples, rows):
    """Carry ``q[0]`` to curve ``a`` and ``q[1]`` to curve ``b`` and run the two-curve law.

    ``a``, ``b``, ``sign_b``, ``alpha``, ``target``, ``max_iter`` and ``min_d`` are those of
    :func:`~fcgrasp._kernels.twocurves.run_two` (``max_iter``: the frame's budget);
    ``samples`` is the coarse pass of each nearest-point search. Fills ``rows`` (6, 2) as
    :func:`track_step` does, the normals pointing into the material (contact 2's that of
    ``b`` travelled with ``sign_b``), and returns ``(s1, s2, status, iterations, theta_max,
    arrival_theta, opening, arrival_opening)``.
    """
    ca = Curve(*a)
    cb = Curve(*b)
    xs, ys = coarse(ca, samples)
    s0 = np.empty((1, 2))
    s0[0, 0] = nearest_one(q[0, 0], q[0, 1], xs, ys, ca)
    xs, ys = coarse(cb, samples)
    s0[0, 1] = nearest_one(q[1, 0], q[1, 1], xs, ys, cb)
    p1, p2, _, _, _, _, d0 = two_state(s0[0, 0], s0[0, 1], ca, cb, sign_b)
    arrival = max(abs(p1), abs(p2))
    s, status, iters = run_two(s0, a, b, sign_b, alpha, target, max_iter, min_d)
    s1 = s[0, 0]
    s2 = s[0, 1]
    phi1, phi2, _, _, _, _, d = two_state(s1, s2, ca, cb, sign_b)
    x1, y1, t1x, t1y, _ = frame(s1, ca)
    x2, y2, t2x, t2y, _ = frame(s2, cb)
    fill_rows(rows, s1, s2, x1, y1, t1x, t1y, x2, y2, sign_b * t2x, sign_b * t2y, phi1, phi2)
    return (s1, s2, status[0], iters[0], max(abs(phi1), abs(phi2)), arrival, d, d0)
