"""The Ferrari-Canny quality against an independent convex hull (scipy's qhull), the pair
test, finite differences and invariances."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull, QhullError

from fcgrasp.closure.errors import contact_errors
from fcgrasp.closure.wrenches import edge_wrenches, epsilon, soft_epsilon
from fcgrasp.shapes import ellipse, star

from ..common import ALPHA, MU

#: qhull's facet offsets agree with the enumeration to rounding of unit-size wrenches.
HULL_ATOL = 1e-9


def independent_epsilon(points, normals, centroid, scale, alpha=ALPHA):
    """Ferrari-Canny L1 by qhull from contact points and inward normals (no fcgrasp code)."""
    w = []
    for p, n in zip(points, normals):
        t = np.array([n[1], -n[0]])  # tau with n = (-tau_y, tau_x)
        for sg in (1.0, -1.0):
            f = math.cos(alpha) * n + sg * math.sin(alpha) * t
            r = p - centroid
            w.append([f[0], f[1], (r[0] * f[1] - r[1] * f[0]) / scale])
    try:
        hull = ConvexHull(np.array(w))
    except QhullError:
        return None  # flat: never force closure
    return float(np.min(-hull.equations[:, 3]))


def frames(contour, s):
    f = contour.evaluate(np.asarray(s))
    return f.points, f.normals


def test_disk_three_fingers_at_120_degrees():
    disk = ellipse(1.0, 1.0)
    s = np.array([0.0, 1.0, 2.0]) * 2 * math.pi / 3
    ang = s  # unit disk: s is the polar angle
    pts = np.column_stack([np.cos(ang), np.sin(ang)])
    ref = independent_epsilon(pts, -pts, np.zeros(2), 1.0)
    assert ref == pytest.approx(0.342, abs=5e-4)
    assert epsilon(disk, s, mu=MU) == pytest.approx(ref, abs=HULL_ATOL)
    # the best pair, antipodal: 0.234 in the same units
    assert epsilon(disk, [0.0, math.pi], mu=MU) == pytest.approx(0.234, abs=5e-4)


@pytest.mark.parametrize("n", [2, 3, 4, 5])
@pytest.mark.parametrize("name", ["ellipse", "star"])
def test_matches_qhull_on_random_tuples(name, n):
    c = {"ellipse": ellipse(3.0, 2.0, center=(1.0, -2.0), angle=0.3), "star": star()}[name]
    rng = np.random.default_rng(n)
    s = rng.uniform(0.0, c.length, (200, n))
    eps = epsilon(c, s, mu=MU)
    checked = 0
    for row, e in zip(s, eps):
        ref = independent_epsilon(*frames(c, row), c.centroid, c.scale)
        if ref is None:
            assert e <= 0.0
            continue
        checked += 1
        if ref > 0:
            assert e == pytest.approx(ref, abs=HULL_ATOL), row
        else:
            assert e <= 0.0, row
    assert checked > 150


def test_two_fingers_agree_with_the_pair_test():
    rng = np.random.default_rng(7)
    for c in (ellipse(3.0, 2.0), star(), star(amplitude=0.15, lobes=6)):
        s = rng.uniform(0.0, c.length, (3000, 2))
        theta = contact_errors(c, s)
        tmax = theta.max(axis=-1)
        keep = np.abs(tmax - ALPHA) > 1e-6
        fc_pair = tmax[keep] <= ALPHA
        fc_eps = epsilon(c, s[keep], mu=MU) > 0.0
        assert fc_pair.any() and (~fc_pair).any()
        np.testing.assert_array_equal(fc_eps, fc_pair)


def test_invariant_under_similarity_and_order():
    a = ellipse(3.0, 2.0)
    b = ellipse(6.0, 4.0, center=(5.0, -3.0), angle=0.9)  # scaled 2x, rotated, moved
    rng = np.random.default_rng(3)
    s = rng.uniform(0.0, a.length, (50, 3))
    ea = epsilon(a, s, mu=MU)
    np.testing.assert_allclose(epsilon(b, 2.0 * s, mu=MU), ea, atol=1e-9)
    for perm in itertools.permutations(range(3)):
        np.testing.assert_allclose(epsilon(a, s[:, perm], mu=MU), ea, atol=1e-12)


def test_wrenches_are_unit_forces():
    w = edge_wrenches(star(), [0.3, 2.0, 4.0], mu=MU)
    assert w.shape == (3, 2, 3)
    np.testing.assert_allclose(np.hypot(w[..., 0], w[..., 1]), 1.0, atol=1e-12)


@pytest.mark.parametrize("temp", [0.03, 0.003])
def test_soft_gradient_matches_finite_differences(temp):
    c = star()
    rng = np.random.default_rng(11)
    s = rng.uniform(0.0, c.length, (40, 3))
    q, g = soft_epsilon(c, s, mu=MU, temperature=temp)
    assert (q <= epsilon(c, s, mu=MU) + 1e-12).all()
    h = 1e-5 * c.scale

    def f(x):
        return soft_epsilon(c, x[None], mu=MU, temperature=temp)[0][0]
    agree = 0
    for b in range(s.shape[0]):
        fd = np.empty(3)
        for i in range(3):
            e = np.zeros(3)
            e[i] = h
            fd[i] = (-f(s[b] + 2 * e) + 8 * f(s[b] + e) - 8 * f(s[b] - e)
                     + f(s[b] - 2 * e)) / (12 * h)
        agree += np.abs(fd - g[b]).max() <= 1e-6 / c.scale
    # a point whose hull changes its facets inside the stencil may disagree: rare
    assert agree >= 38, agree


def test_bad_input():
    c = ellipse(1.0, 1.0)
    with pytest.raises(ValueError, match="^s: wrong shape"):
        epsilon(c, [0.0], mu=MU)
    with pytest.raises(ValueError, match="^mu:"):
        epsilon(c, [0.0, 1.0], mu=0.0)
    with pytest.raises(ValueError, match="^temperature:"):
        soft_epsilon(c, [[0.0, 1.0]], mu=MU, temperature=0.0)
