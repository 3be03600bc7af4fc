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


def test_label_is_scipys_label():
    from fcgrasp.images.morphology import label

    rng = np.random.default_rng(11)
    for trial in range(400):
        rows, cols = rng.integers(1, 60, size=2)
        mask = rng.random((rows, cols)) < rng.uniform(0.0, 1.0)
        if trial % 5 == 0:  # a strided view: the copy is the caller's business, not the answer's
            mask = np.repeat(mask, 2, axis=1)[:, ::2]
        labels, n = label(mask)
        ref, m = ndimage.label(mask)
        assert labels.dtype == np.int32 and n == m, trial
        np.testing.assert_array_equal(labels, ref, err_msg=f"trial {trial}")


@pytest.mark.parametrize("kind", ["empty", "full", "checkerboard", "stripes", "spiral"])
def test_label_special_masks(kind):
    from fcgrasp.images.morphology import label

    yy, xx = np.mgrid[:31, :37]
    mask = {"empty": np.zeros((31, 37), bool), "full": np.ones((31, 37), bool),
            "checkerboard": (yy + xx) % 2 == 0,  # every pixel its own component
            "stripes": xx % 2 == 0,
            "spiral": (np.maximum(abs(yy - 15), abs(xx - 18)) % 4 == 0)
            | ((xx == 18) & (yy < 15))}[kind]
    labels, n = label(mask)
    ref, m = ndimage.label(mask)
    assert n == m
    np.testing.assert_array_equal(labels, ref)


def test_hull_area_of_a_region_by_qhull_on_its_pixel_corners():
    rng = np.random.default_rng(12)
    for trial in range(100):
        rows, cols = rng.integers(1, 40, size=2)
        region = rng.random((rows, cols)) < rng.uniform(0.02, 1.0)
        if not region.any():
            continue
        yy, xx = np.nonzero(region)
        corners = np.concatenate([np.column_stack([xx + dx, yy + dy])
                                  for dx in (0, 1) for dy in (0, 1)])
        assert _hull_area(region) == pytest.approx(ConvexHull(corners).volume, abs=1e-9), trial


def test_watershed4_is_scikit_images_flooding_ties_and_all():
    """Few levels (many ties, whose winners depend on the heap's layout), several labels."""
    from skimage.segmentation import watershed

    from fcgrasp._kernels.masks import watershed4

    rng = np.random.default_rng(13)
    for trial in range(1500):
        rows, cols = rng.integers(1, 45, size=2)
        levels = rng.integers(0, rng.integers(1, 9), size=(rows, cols)).astype(np.int64)
        markers = np.zeros((rows, cols), dtype=np.int32)
        seeds = rng.random((rows, cols)) < rng.uniform(0.0, 0.7)
        markers[seeds] = rng.integers(1, 4, size=int(seeds.sum()))
        ref = watershed(np.sqrt(levels.astype(float)), markers)
        np.testing.assert_array_equal(watershed4(levels, markers), ref, err_msg=f"trial {trial}")


def test_watershed4_floods_never_fall():
    """The level of a flood never falls along its path: two seeds on a valley share it."""
    from fcgrasp._kernels.masks import watershed4

    levels = np.array([[1, 0, 0, 0, 0, 1]], dtype=np.int64)
    markers = np.array([[1, 0, 0, 0, 0, 2]], dtype=np.int32)
    np.testing.assert_array_equal(watershed4(levels, markers), [[1, 1, 1, 2, 2, 2]])
    levels[0, 0] = 5  # the lower seed floods the valley first
    np.testing.assert_array_equal(watershed4(levels, markers), [[1, 2, 2, 2, 2, 2]])


@pytest.mark.parametrize("dtype", [np.uint8, np.float64])
def test_refine_watershed_is_scikit_images_on_photo_gradients(dtype):
    from skimage.segmentation import watershed

    from fcgrasp.images.refine import _squared_gradient, _watershed

    rng = np.random.default_rng(14)
    for trial in range(40):
        rows, cols = rng.integers(8, 90, size=2)
        rgb = ndimage.uniform_filter(rng.integers(0, 256, size=(rows, cols, 3)).astype(float),
                                     size=(3, 3, 1))
        rgb = np.round(rgb).astype(dtype)
        squared = _squared_gradient(rgb)
        markers = np.zeros((rows, cols), dtype=np.int32)
        markers[rng.random((rows, cols)) < 0.4] = 2
        markers[rows // 4:rows // 2, cols // 4:cols // 2] = 1
        ref = watershed(np.sqrt(squared.astype(np.float64)), markers)
        np.testing.assert_array_equal(_watershed(squared, markers), ref, err_msg=f"{trial}")
