"""Constraints of Section V: gradients against finite differences, hysteresis, validation."""

import math

import numpy as np
import pytest

from fcgrasp import synthesize
from fcgrasp.closure.constraints import (AvoidArc, LowCurvature, MaxOpening, MinOpening,
                                         NearCenter, build_constraints, check_priorities,
                                         constraint_terms)
from fcgrasp.shapes import ellipse, pen, star
from common import MU, fd_gradient as _fd


def _opening_error(contour, s, goal):
    """e_d of eq. (11) over R^2, computed from the points alone."""
    p = contour.point(s[:, 0]) - contour.point(s[:, 1])
    return 0.5 * (np.sum(p * p, axis=1) - goal ** 2) / contour.scale ** 2


def test_d_of_eq_14_against_finite_differences():
    c = star(amplitude=0.2, lobes=5)
    s = np.random.default_rng(0).uniform(0, c.length, (300, 2))
    con = MaxOpening(1.0)
    v, grad, _, _ = constraint_terms(c, con, s)
    e = _opening_error(c, s, con.target)
    np.testing.assert_allclose(v, 0.5 * e ** 2, rtol=1e-12)
    # D (eq. (14)), over R^2: grad V_d = e_d D
    f1, f2 = c.evaluate(s[:, 0]), c.evaluate(s[:, 1])
    diff = f1.points - f2.points
    d_eq14 = np.column_stack([np.sum(diff * f1.tangents, axis=1),
                              -np.sum(diff * f2.tangents, axis=1)]) / c.scale ** 2
    np.testing.assert_allclose(grad, e[:, None] * d_eq14, rtol=1e-10, atol=1e-14)
    fd = _fd(lambda x: _opening_error(c, x, con.target), s, 1e-4 * c.scale)
    np.testing.assert_allclose(d_eq14, fd, rtol=1e-7, atol=1e-9)


@pytest.mark.parametrize("con", [MaxOpening(1.0), MinOpening(1.5), NearCenter(),
                                 NearCenter(max_distance=0.3), LowCurvature(),
                                 LowCurvature(max_curvature=2.0), AvoidArc(0.3, 0.45)],
                         ids=lambda c: f"{c.name}{'-hard' if c.hard else '-soft'}")
def test_constraint_gradients_against_finite_differences(con):
    c = star(amplitude=0.2, lobes=5, center=(0.4, -0.2))
    rng = np.random.default_rng(1)
    s = rng.uniform(0, c.length, (300, 2))
    h = 1e-4 * c.scale
    if isinstance(con, AvoidArc):  # V is not differentiable at the arc's middle and ends
        mid = (con.start + 0.5 * con.span) * c.length
        lo, hi = (con.start - con.margin) * c.length, (con.start + con.span + con.margin) * c.length
        far = np.all((np.abs(s - mid) > 10 * h) & (np.abs(s - lo) > 10 * h)
                     & (np.abs(s - hi) > 10 * h), axis=1)
        s = s[far]
    v, grad, _, _ = constraint_terms(c, con, s)
    fd = _fd(lambda x: constraint_terms(c, con, x)[0], s, h)
    scale = max(1.0, np.abs(fd).max())
    np.testing.assert_allclose(grad / scale, fd / scale, atol=1e-7, err_msg=con.name)
    assert np.all(v >= 0)


def test_constraint_values_from_their_definitions():
    c = ellipse(3.0, 2.0)
    L = c.length
    s = np.array([[0.0, 0.5 * L], [0.25 * L, 0.75 * L]])
    # near-center: the midpoint of axis-end pairs is the centroid
    v, _, _, _ = constraint_terms(c, NearCenter(), s)
    np.testing.assert_allclose(v, 0.0, atol=1e-20)
    # low curvature: kappa = a/b^2 at the major-axis ends, b/a^2 at the minor-axis ends
    v, _, _, _ = constraint_terms(c, LowCurvature(), s)
    R = c.scale
    np.testing.assert_allclose(v, [(3 / 4) ** 2 * R ** 2, (2 / 9) ** 2 * R ** 2], rtol=1e-9)
    # avoid: a contact inside [0.2, 0.3) violates; one outside the widened arc releases
    con = AvoidArc(0.2, 0.3, margin=0.02)
    _, _, vio, rel = constraint_terms(c, con, np.array([[0.25, 0.7], [0.1, 0.7], [0.305, 0.7]]) * L)
    np.testing.assert_array_equal(vio, [True, False, False])
    np.testing.assert_array_equal(rel, [False, True, False])


def test_max_opening_hysteresis_along_a_run():
    """kappa switches on at c >= d_max and off only when e_d <= 0 (eq. (12))."""
    c = pen()
    con = MaxOpening(3.0)
    for law in ["lm", "tanh"]:
        g = synthesize(c, mu=MU, start=(0.02, 0.52), law=law, constraints=[con], max_iter=3000)
        kappa = g.trajectory_active[:, 0]
        p1 = c.point(g.trajectory[:, 0])
        p2 = c.point(g.trajectory[:, 1])
        dist = np.linalg.norm(p1 - p2, axis=1)
        assert kappa[0] and dist[0] >= con.d_max
        expect = np.zeros_like(kappa)
        for t in range(len(dist)):
            prev = expect[t - 1] if t else False
            released = dist[t] <= 1.005 * con.target  # e_d <= 0, to 0.5 % of d
            expect[t] = dist[t] >= con.d_max or (prev and not released)
        np.testing.assert_array_equal(kappa, expect, err_msg=law)
        assert not kappa[-1] and kappa.sum() < len(kappa)
        # while on, the opening decreases (the constraint law drives e_d down)
        on = np.nonzero(kappa[:-1])[0]
        assert np.all(np.diff(dist)[on] < 0), law


@pytest.mark.parametrize("kwargs,match", [
    ({"max_opening": 0.0}, "max_opening: expected a positive number"),
    ({"max_opening": -2.0}, "max_opening: expected a positive number"),
    ({"max_opening": 2.0, "min_opening": 3.0}, "min_opening: 3 must be below max_opening 2"),
    ({"max_opening": 2.0, "opening_goal": 2.5}, "opening goal: expected a value below"),
    ({"opening_goal": 1.0}, "opening_goal: needs max_opening"),
    ({"avoid": [(0.2, 1.2)]}, r"avoid end: expected a fraction of the perimeter in \[0, 1\)"),
    ({"avoid": [(-0.1, 0.2)]}, r"avoid start: expected a fraction"),
    ({"avoid": [(0.3, 0.3)]}, "is empty"),
    ({"avoid": [(0.5, 0.499)]}, "covers the whole contour"),
    ({"avoid": [0.5]}, "avoid: expected"),
    ({"constraints": [MaxOpening(3.0), MaxOpening(2.0)]}, "at most one max_opening"),
    ({"constraints": ["max"]}, "constraints: expected constraint objects"),
])
def test_bad_constraint_options(kwargs, match):
    with pytest.raises(ValueError, match=match):
        synthesize(ellipse(2.0, 1.0), mu=MU, **kwargs)


def test_gains_must_keep_the_priority_order_of_eq_20():
    with pytest.raises(ValueError, match="breaks the priority order"):
        MaxOpening(2.0, gain=1.0)
    with pytest.raises(ValueError, match="breaks the priority order"):
        NearCenter(gain=0.5)
    check_priorities([MaxOpening(2.0, gain=5.0), MinOpening(0.5, gain=1.5)])
    assert [c.name for c in build_constraints(max_opening=2.0, min_opening=0.5,
                                              prefer_center=True, prefer_flat=True,
                                              avoid=[(0.1, 0.2)])] == \
        ["max_opening", "min_opening", "avoid", "center", "flat"]
    assert math.isclose(MaxOpening(4.0).target, 2.0)
