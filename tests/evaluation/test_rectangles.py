"""Grasp rectangles and the rectangle metric (Jiang et al. 2011)."""

import math

import numpy as np
import pytest

from fcgrasp.evaluation.rectangles import (convex_iou, grasp_rectangle, polygon_area,
                                           read_rectangles, rectangle_angle, rectangle_match)

GRID = 400  # cells per side of the brute-force area count
# the count misses about sqrt(perimeter / cell) boundary cells (their errors cancel at
# random): ~30 cells of (5 / 400)**2 in a union of area ~4, about 1e-3 of the IoU
IOU_ATOL = 2e-3


def _rect(center, width, jaw, angle):
    """A rectangle of the metric: edge 0 -> 1 of length ``width`` at ``angle`` (radians)."""
    u = np.array([math.cos(angle), math.sin(angle)])
    p = np.asarray(center, dtype=float)
    return grasp_rectangle(p - 0.5 * width * u, p + 0.5 * width * u, jaw)


def _inside(poly, x, y):
    """Points (x, y) inside a convex polygon of either orientation (half-plane tests)."""
    sides = []
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        sides.append((b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]))
    sides = np.array(sides)
    return (sides >= 0).all(axis=0) | (sides <= 0).all(axis=0)


def _pixel_iou(a, b):
    """IoU by counting cell centres on a grid over both polygons (independent of clipping)."""
    both = np.vstack([a, b])
    lo, hi = both.min(axis=0), both.max(axis=0)
    xs = lo[0] + (np.arange(GRID) + 0.5) * (hi[0] - lo[0]) / GRID
    ys = lo[1] + (np.arange(GRID) + 0.5) * (hi[1] - lo[1]) / GRID
    x, y = np.meshgrid(xs, ys)
    ia, ib = _inside(a, x, y), _inside(b, x, y)
    return (ia & ib).sum() / (ia | ib).sum()


def test_grasp_rectangle_spans_the_contacts_along_the_closing_direction():
    p1, p2, jaw = np.array([1.0, 2.0]), np.array([4.0, 6.0]), 1.5
    r = grasp_rectangle(p1, p2, jaw)
    assert r.shape == (4, 2)
    np.testing.assert_allclose(r.mean(axis=0), 0.5 * (p1 + p2), atol=1e-12)
    np.testing.assert_allclose(r[1] - r[0], p2 - p1, atol=1e-12)  # edge 0 -> 1: the opening
    np.testing.assert_allclose(r[2] - r[3], p2 - p1, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(r[2] - r[1]), jaw, atol=1e-12)  # a jaw edge
    assert abs(np.dot(r[2] - r[1], p2 - p1)) < 1e-12
    assert polygon_area(r) == pytest.approx(5.0 * jaw, rel=1e-12)
    assert rectangle_angle(r) == pytest.approx(math.atan2(4.0, 3.0), abs=1e-12)


def test_grasp_rectangle_of_coincident_contacts_is_a_flat_segment():
    r = grasp_rectangle([2.0, 3.0], [2.0, 3.0], 1.0)
    assert np.isfinite(r).all()
    assert polygon_area(r) == 0.0
    np.testing.assert_allclose(r.mean(axis=0), [2.0, 3.0])


def test_polygon_area_either_orientation():
    square = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 3.0], [0.0, 3.0]])
    assert polygon_area(square) == 6.0
    assert polygon_area(square[::-1]) == 6.0


def test_iou_of_axis_aligned_rectangles_by_interval_overlap():
    a = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 2.0], [0.0, 2.0]])
    b = a + [3.0, 1.0]  # overlap 1 x 1
    assert convex_iou(a, b) == pytest.approx(1.0 / (8 + 8 - 1), rel=1e-12)
    assert convex_iou(a, a) == pytest.approx(1.0, rel=1e-12)
    assert convex_iou(a, a + [5.0, 0.0]) == 0.0  # apart
    assert convex_iou(a, a + [4.0, 0.0]) == pytest.approx(0.0, abs=1e-12)  # touching
    inner = np.array([[1.0, 0.5], [2.0, 0.5], [2.0, 1.5], [1.0, 1.5]])
    assert convex_iou(a, inner) == pytest.approx(1.0 / 8.0, rel=1e-12)
    assert convex_iou(inner, a) == pytest.approx(1.0 / 8.0, rel=1e-12)
    tilted_inner = _rect((2.0, 1.0), 1.0, 0.5, 0.7)  # rotated, inside: IoU = area ratio
    assert convex_iou(a, tilted_inner) == pytest.approx(0.5 / 8.0, rel=1e-12)


def test_iou_of_rotated_rectangles_against_a_pixel_count():
    rng = np.random.default_rng(7)
    seen = []
    for _ in range(12):
        a = _rect(rng.uniform(-1, 1, 2), rng.uniform(1, 3), rng.uniform(0.5, 2),
                  rng.uniform(0, math.pi))
        b = _rect(rng.uniform(-1, 1, 2), rng.uniform(1, 3), rng.uniform(0.5, 2),
                  rng.uniform(0, math.pi))
        if rng.random() < 0.5:
            b = b[::-1]  # clockwise corners: the metric does not depend on the order
        iou = convex_iou(a, b)
        assert iou == pytest.approx(convex_iou(b, a), abs=1e-12)
        np.testing.assert_allclose(iou, _pixel_iou(a, b), atol=IOU_ATOL,
                                   err_msg=f"a={a.tolist()} b={b.tolist()}")
        seen.append(iou)
    assert min(seen) < 0.1 and max(seen) > 0.3  # the draws cover small and large overlaps


def test_angle_of_the_closing_direction_ignores_its_sense():
    r = _rect((0, 0), 2.0, 1.0, math.radians(100))
    assert rectangle_angle(r) == pytest.approx(math.radians(100))
    flipped = _rect((0, 0), 2.0, 1.0, math.radians(-80))  # the same line, the other way
    assert rectangle_angle(flipped) == pytest.approx(math.radians(100))
    assert 0.0 <= rectangle_angle(_rect((0, 0), 2.0, 1.0, -1e-9)) < math.pi


@pytest.mark.parametrize("degrees,correct", [(0, True), (29, True), (31, False), (90, False)])
def test_match_needs_the_angle_within_30_degrees(degrees, correct):
    label = _rect((10.0, 5.0), 4.0, 3.0, 0.2)
    pred = _rect((10.0, 5.0), 4.0, 3.0, 0.2 + math.radians(degrees))
    assert convex_iou(pred, label) > 0.25  # overlap alone would pass at every angle here
    ok, iou, angle = rectangle_match(pred, label[None])
    assert ok is correct
    assert angle == pytest.approx(degrees, abs=1e-9)
    if correct:
        assert iou == pytest.approx(convex_iou(pred, label), abs=1e-12)
    else:
        assert iou == 0.0  # labels beyond the angle give no IoU


def test_match_angle_wraps_through_180_degrees():
    label = _rect((0, 0), 4.0, 2.0, math.radians(179))
    pred = _rect((0, 0), 4.0, 2.0, math.radians(1))
    ok, iou, angle = rectangle_match(pred, label[None])
    assert angle == pytest.approx(2.0, abs=1e-9)
    assert ok and iou > 0.9


def test_match_needs_iou_above_a_quarter_and_takes_the_best_label():
    label = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 1.0], [0.0, 1.0]])
    # shifted along the closing direction by s: IoU = (4 - s) / (4 + s)
    quarter = label + [12.0 / 5.0, 0.0]  # IoU exactly 0.25: not above it
    assert convex_iou(quarter, label) == pytest.approx(0.25, abs=1e-12)
    ok, iou, _ = rectangle_match(quarter + [1e-6, 0.0], label[None])
    assert not ok and iou < 0.25
    ok, iou, _ = rectangle_match(label + [2.0, 0.0], label[None])
    assert ok and iou == pytest.approx(2.0 / 6.0)
    far = label + [100.0, 0.0]
    tilted = _rect((2.0, 0.5), 4.0, 1.0, math.radians(45))  # overlaps, but 45 degrees off
    ok, iou, angle = rectangle_match(label + [1.0, 0.0], np.stack([far, tilted, label]))
    assert ok and iou == pytest.approx(3.0 / 5.0) and angle == pytest.approx(0.0, abs=1e-9)
    ok, iou, angle = rectangle_match(label, np.zeros((0, 4, 2)))
    assert not ok and iou == 0.0 and angle == 180.0


def _write(path, rects):
    path.write_text("\n".join(f"{x} {y}" for r in rects for x, y in r) + "\n")


def test_read_rectangles_skips_the_ones_with_nan(tmp_path):
    a, b = _rect((1, 2), 3, 1, 0.3), _rect((5, 6), 2, 1, 1.0)
    bad = a.copy()
    bad[2, 1] = np.nan
    path = tmp_path / "pcd0100cpos.txt"
    _write(path, [a, bad, b])
    assert "nan" in path.read_text()
    rects = read_rectangles(path)
    assert rects.shape == (2, 4, 2)
    np.testing.assert_allclose(rects, np.stack([a, b]), atol=1e-12)


# np.loadtxt warns on an empty file (the labels reader does not silence it)
@pytest.mark.filterwarnings("ignore:loadtxt. input contained no data:UserWarning")
def test_read_rectangles_of_an_empty_file(tmp_path):
    path = tmp_path / "empty.txt"
    path.write_text("")
    assert read_rectangles(path).shape == (0, 4, 2)


@pytest.mark.parametrize("text", ["1 2 3\n4 5 6\n7 8 9\n1 2 3\n", "1 2\n3 4\n5 6\n"],
                         ids=["three-columns", "not-four-lines"])
def test_read_rectangles_rejects_other_layouts_naming_the_labels(tmp_path, text):
    path = tmp_path / "bad.txt"
    path.write_text(text)
    with pytest.raises(ValueError, match=r"^labels: .*bad\.txt is not 4 lines of 'x y'"):
        read_rectangles(path)
