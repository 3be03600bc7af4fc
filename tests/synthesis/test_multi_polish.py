"""The exact end-game of the N-finger search: the hull's facets against qhull and finite
differences, the linear program against scipy's, the climb to the disk's known top, V
decreasing, the constraints kept."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

from fcgrasp._kernels.curve import frames_batch
from fcgrasp._kernels.multi import (COLLAPSED, CONVERGED, VIOLATED, hull_facets,
                                    wrenches_from_frames)
from fcgrasp._kernels.polish import lp_max_min, polish_fingers
from fcgrasp.closure.fingers import FingerProblem
from fcgrasp.closure.wrenches import edge_wrenches, epsilon
from fcgrasp.shapes import ellipse, star
from fcgrasp.synthesis.multi import synthesize_fingers

from ..closure.test_wrenches import HULL_ATOL, independent_epsilon
from ..common import ALPHA, MU

#: The LP's optimum against HiGHS: both exact up to the rounding of O(1) data.
LP_ATOL = 1e-9
#: The disk's top: the end-game stops once a step gains less than SLOW_GAIN = 1e-6, after
#: quadratic steps (measured: within 1e-15 from epsilon 0.019 in 5 steps).
TOP_ATOL = 1e-7


def facets(contour, s):
    """``(offsets (k,), gradients (k, n))`` of the hull of contacts ``s`` (n,)."""
    n = s.shape[0]
    fr = frames_batch(s, contour.curve)
    w = np.empty((2 * n, 3))
    dw = np.empty((2 * n, 3))
    c = contour.centroid
    wrenches_from_frames(fr, c[0], c[1], ALPHA, 1.0 / contour.scale, w, dw)
    rows = 2 * math.comb(2 * n, 3)
    off = np.empty(rows)
    grad = np.empty((rows, n))
    k = hull_facets(w, dw, off, grad)
    return off[:k].copy(), grad[:k].copy()


@pytest.mark.parametrize("n", [3, 4])
def test_facets_are_qhulls(n):
    c = star()
    rng = np.random.default_rng(20 + n)
    checked = 0
    for s in rng.uniform(0.0, c.length, (100, n)):
        off, _ = facets(c, s)
        hull = ConvexHull(edge_wrenches(c, s, mu=MU).reshape(-1, 3))
        ref = np.sort(-hull.equations[:, 3])
        assert off.min() == pytest.approx(epsilon(c, s, mu=MU), abs=1e-15)
        if off.shape == ref.shape:  # generic: one triangle per facet in both
            np.testing.assert_allclose(np.sort(off), ref, atol=HULL_ATOL)
            checked += 1
    assert checked >= 95, checked


def test_facet_gradients_match_finite_differences():
    c = star()
    rng = np.random.default_rng(31)
    h = 1e-5 * c.scale
    agree = total = 0
    for s in rng.uniform(0.0, c.length, (40, 3)):
        off, grad = facets(c, s)
        fd = np.empty_like(grad)
        same = True
        for i in range(3):
            e = np.zeros(3)
            e[i] = h
            vals = [facets(c, s + m * e)[0] for m in (2, 1, -1, -2)]
            same &= all(v.shape == off.shape for v in vals)
            if same:
                fd[:, i] = (-vals[0] + 8 * vals[1] - 8 * vals[2] + vals[3]) / (12 * h)
        if same:  # the same facets all over the stencil
            total += 1
            agree += np.abs(fd - grad).max() <= 1e-6 / c.scale
    assert total >= 35 and agree >= total - 1, (agree, total)


def test_lp_matches_scipy():
    rng = np.random.default_rng(4)
    for _ in range(300):
        n = int(rng.integers(2, 9))
        k = int(rng.integers(1, 30))
        b = rng.normal(size=k)
        g = rng.normal(size=(k, n))
        r = float(rng.uniform(1e-3, 1.0))
        d = np.empty(n)
        value = lp_max_min(b, g, k, r, d)
        # max t  s.t.  t - g d <= b, |d_i| <= r  (variables d, t)
        ref = linprog(np.r_[np.zeros(n), -1.0], A_ub=np.hstack([-g, np.ones((k, 1))]),
                      b_ub=b, bounds=[(-r, r)] * n + [(None, None)], method="highs")
        assert ref.status == 0
        assert value == pytest.approx(-ref.fun, abs=LP_ATOL)
        assert np.abs(d).max() <= r * (1 + 1e-12)
        assert (b + g @ d).min() == pytest.approx(value, abs=1e-12)  # the step attains it


def test_climbs_to_the_disks_top_with_v_decreasing():
    """On the unit disk every torque is +-sin(alpha), so no ball about the origin is wider
    than that slab: epsilon <= sin(alpha), reached at 120 deg (and on a plateau around)."""
    disk = ellipse(1.0, 1.0)
    ang = np.array([0.0, 2.0, 4.0]) * math.pi / 3
    pts = np.column_stack([np.cos(ang), np.sin(ang)])
    top = independent_epsilon(pts, -pts, np.zeros(2), 1.0)
    assert top == pytest.approx(math.sin(ALPHA), abs=HULL_ATOL)
    kp = FingerProblem.build(fingers=3, mu=MU).kernel(disk)
    traj = np.empty((200, 6))
    out = np.empty(3)
    start = np.array([0.0, 0.8, 2.5])  # epsilon 0.019: two contacts close
    st, it, eps, mask = polish_fingers(start, disk.curve, disk.centroid.copy(), kp, traj, out)
    assert st == CONVERGED and mask == 0 and it >= 2
    assert top - TOP_ATOL <= eps <= top + HULL_ATOL
    on = np.column_stack([np.cos(out), np.sin(out)])  # the contacts on the exact circle
    assert independent_epsilon(on, -on, np.zeros(2), 1.0) == pytest.approx(eps, abs=HULL_ATOL)
    rows = traj[:it + 1]
    np.testing.assert_allclose(rows[0, :3], start, atol=1e-15)
    assert np.all(np.diff(rows[:, 4]) < 0) and np.all(np.diff(rows[:, 3]) > 0)
    np.testing.assert_allclose(rows[:, 4], 0.5 * (1 - rows[:, 3]) ** 2, atol=1e-15)
    assert rows[-1, 3] == eps and epsilon(disk, out, mu=MU) == pytest.approx(eps, abs=1e-15)


def test_keeps_the_constraints_and_rejects_bad_starts():
    c = ellipse(3.0, 2.0)
    p = FingerProblem.build(fingers=3, mu=MU, constraints=[])
    none = np.empty((0, 6))
    out = np.empty(3)
    st, it, _, _ = polish_fingers(np.array([1.0, 1.0, 8.0]), c.curve, c.centroid.copy(),
                                  p.kernel(c), none, out)
    assert st == COLLAPSED and it == 0
    span = FingerProblem.build(fingers=3, mu=MU, constraints=_span(4.0))
    free = synthesize_fingers(c, fingers=3, mu=MU)
    assert free.opening > 4.5  # the constraint binds
    start = synthesize_fingers(c, fingers=3, mu=MU, max_opening=4.0, max_iter=5).s
    st, _, eps, mask = polish_fingers(start, c.curve, c.centroid.copy(), span.kernel(c), none,
                                      out)
    assert st == CONVERGED and mask == 0 and eps > 0
    pts = c.evaluate(out).points
    assert max(np.hypot(*(pts[i] - pts[j])) for i in range(3) for j in range(i)) <= 4.0
    st, _, _, _ = polish_fingers(free.s, c.curve, c.centroid.copy(), span.kernel(c), none, out)
    assert st == VIOLATED


def _span(d_max):
    from fcgrasp.closure.constraints import MaxOpening

    return [MaxOpening(d_max)]


def test_search_reports_the_end_game_as_the_stage_after_the_coarse():
    g = synthesize_fingers(star(), fingers=3, mu=MU)
    stage, v, e = g.trajectory_stage, g.trajectory_v, g.trajectory_epsilon
    assert set(np.unique(stage)) == {0.0, 1.0}
    same = stage[1:] == stage[:-1]
    assert (np.diff(v)[same] < 0).all()
    end = stage == 1.0
    np.testing.assert_allclose(v[end], 0.5 * (1 - e[end]) ** 2, atol=1e-15)
    assert g.status == "converged" and g.epsilon == e[-1]
