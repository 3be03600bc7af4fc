"""Polygon cleaning and validation."""

import numpy as np
import pytest

from fcgrasp.geometry.polygon import clean_polygon, self_intersects, signed_area
from common import ellipse_points


def test_clockwise_input_is_reversed_keeping_the_first_point():
    ccw = ellipse_points(2.0, 1.0, 40)
    cw = np.concatenate([ccw[:1], ccw[:0:-1]])
    assert signed_area(cw) < 0
    out = clean_polygon(cw)
    np.testing.assert_array_equal(out, ccw)
    assert signed_area(out) > 0


def test_duplicates_and_closing_point_are_dropped():
    pts = ellipse_points(2.0, 1.0, 20)
    noisy = np.concatenate([pts[:5], pts[4:5], pts[5:], pts[:1]])
    np.testing.assert_array_equal(clean_polygon(noisy), pts)


@pytest.mark.parametrize("bad,match", [
    (np.zeros((5, 3)), r"wrong shape \(5, 3\)"),
    (np.ones((0, 2)), "no points"),
    (ellipse_points(1, 1, 7), "at least 8 distinct points, got 7"),
    (np.tile([[0.0, 0.0], [1.0, 0.0]], (10, 1)), "distinct points, got 2"),
    (np.column_stack([np.arange(10.0), np.arange(10.0)]), "zero area"),
    ([["a", "b"]] * 9, "expected numbers"),
])
def test_bad_outlines(bad, match):
    with pytest.raises(ValueError, match=match):
        clean_polygon(bad)


def test_nan_is_rejected():
    pts = ellipse_points(1, 1, 20)
    pts[3, 1] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        clean_polygon(pts)


def test_figure_eight_is_self_intersecting():
    t = 2 * np.pi * np.arange(60) / 60
    eight = np.column_stack([np.sin(t), np.sin(t) * np.cos(t) * (1.5 + np.sin(t))])
    assert self_intersects(eight)
    with pytest.raises(ValueError, match="intersects itself"):
        clean_polygon(eight)
    assert not self_intersects(ellipse_points(2, 1, 60))


def test_touching_vertex_counts_as_self_intersection():
    # a "bow" polygon whose two loops share one vertex
    pts = np.array([[0, 0], [2, 1], [2, -1], [0, 0.0], [-2, 1], [-2, -1]])
    assert self_intersects(pts)
