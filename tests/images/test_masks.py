"""The compiled mask kernels (``fcgrasp._kernels.masks``) against SciPy: the same numbers."""

import numpy as np
import pytest
from scipy import ndimage
from scipy.spatial import ConvexHull

from fcgrasp._kernels.masks import hull_area2, squared_distance
from fcgrasp.images.objects import _hull_area


def test_squared_distance_is_scipys_euclidean_distance_squared():
    rng = np.random.default_rng(3)
    for trial in range(300):
        rows, cols = rng.integers(1, 70, size=2)
        mask = rng.random((rows, cols)) < rng.uniform(0.3, 0.999)
        mask.flat[rng.integers(mask.size)] = False  # one background pixel at least
        sq = squared_distance(mask)
        assert sq.dtype == np.int64
        ref = ndimage.distance_transform_edt(mask)
        # exact: the square roots are scipy's distances bit for bit
        np.testing.assert_array_equal(np.sqrt(sq.astype(float)), ref, err_msg=f"trial {trial}")
        np.testing.assert_array_equal(sq[~mask], 0)


@pytest.mark.parametrize("shape", [(1, 1), (1, 9), (9, 1), (40, 3)])
def test_squared_distance_thin_arrays_and_no_background(shape):
    mask = np.ones(shape, dtype=bool)
    assert squared_distance(mask).min() >= (shape[0] + shape[1]) ** 2
    mask[0, 0] = False
    yy, xx = np.mgrid[:shape[0], :shape[1]]
    np.testing.assert_array_equal(squared_distance(mask), yy * yy + xx * xx)


def test_a_disc_s_distance_by_brute_force():
    yy, xx = np.mgrid[:41, :41]
    mask = (xx - 20) ** 2 + (yy - 20) ** 2 <= 15 ** 2
    by, bx = np.nonzero(~mask)
    brute = np.min((yy[..., None] - by) ** 2 + (xx[..., None] - bx) ** 2, axis=-1)
    np.testing.assert_array_equal(squared_distance(mask), brute)


def test_hull_area2_is_qhulls_area():
    rng = np.random.default_rng(4)
    for trial in range(200):
        n = int(rng.integers(3, 300))
        pts = np.unique(rng.integers(-50, 400, size=(n, 2)), axis=0).astype(np.int64)
        if len(pts) < 3 or np.linalg.matrix_rank(pts[1:] - pts[0]) < 2:
            continue
        assert hull_area2(pts) == pytest.approx(2 * ConvexHull(pts).volume, abs=1e-7), trial
    line = np.array([[0, 0], [1, 1], [2, 2], [5, 5]], dtype=np.int64)
    assert hull_area2(line) == 0 and hull_area2(line[:2]) == 0


def test_a_region_s_hull_area_covers_its_pixel_squares():
    rng = np.random.default_rng(5)
    for trial in range(50):
        region = ndimage.binary_dilation(rng.random((40, 50)) < 0.01, iterations=3)
        if not region.any():
            continue
        yy, xx = np.nonzero(region)
        corners = np.concatenate([np.column_stack([xx + dx, yy + dy])
                                  for dx in (0, 1) for dy in (0, 1)])
        assert _hull_area(region) == pytest.approx(ConvexHull(corners).volume, abs=1e-7), trial



def test_the_segment_table_is_scikit_images():
    from skimage.measure._find_contours_cy import _get_contour_segments

    from fcgrasp._kernels.masks import _SEGMENTS

    names = {0: "top", 1: "left", 2: "right", 3: "bottom"}
    where = {"top": (0, 0.5), "left": (0.5, 0), "right": (0.5, 1), "bottom": (1, 0.5)}
    for case in range(16):
        square = np.array([[case & 1, case >> 1 & 1], [case >> 2 & 1, case >> 3 & 1]], float)
        ours = [(where[names[a]], where[names[b]]) for a, b in _SEGMENTS[case].reshape(2, 2)
                if a >= 0]
        assert ours == _get_contour_segments(square, 0.5, False, None), case


def _skimage_longest(mask):
    from skimage import measure

    contours = measure.find_contours(mask.astype(float), 0.5)
    return max(contours, key=len) if contours else np.empty((0, 2))


def test_longest_contour_is_scikit_images_point_for_point():
    """Random masks (specks, holes, diagonal touches, several regions) and smooth blobs:
    the same points, in the same order, from the same start."""
    from fcgrasp._kernels.masks import longest_contour

    rng = np.random.default_rng(9)
    masks = [np.zeros((2, 2), bool), np.ones((3, 3), bool), np.eye(4, dtype=bool)]
    for trial in range(150):
        rows, cols = rng.integers(2, 40, size=2)
        masks.append(rng.random((rows, cols)) < rng.uniform(0.05, 0.95))
    yy, xx = np.mgrid[:90, :120]
    for trial in range(40):
        blob = np.zeros((90, 120))
        for _ in range(int(rng.integers(1, 5))):
            cx, cy, r = rng.uniform(20, 100), rng.uniform(20, 70), rng.uniform(5, 25)
            blob += np.exp(-((xx - cx) ** 2 + (yy - cy) ** 2) / (2 * r * r))
        blob += rng.normal(0, 0.05, blob.shape)
        masks.append(np.pad(blob > rng.uniform(0.3, 0.8), 1))
    for k, mask in enumerate(masks):
        np.testing.assert_array_equal(longest_contour(mask), _skimage_longest(mask),
                                      err_msg=f"mask {k}")
