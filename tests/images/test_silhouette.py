"""Outlines from images the tests draw, and from the shared silhouettes when present."""

import numpy as np
import pytest
from PIL import Image

from fcgrasp import Contour, synthesize
from fcgrasp.images import (contour_from_image, outline_from_image, outline_from_mask, read_image,
                            segment)
from common import ALPHA, MU, SHARED_DATA, exact_theta


def _ellipse_mask(shape=(120, 160), center=(80, 60), axes=(50, 30)):
    yy, xx = np.mgrid[: shape[0], : shape[1]]
    return ((xx - center[0]) / axes[0]) ** 2 + ((yy - center[1]) / axes[1]) ** 2 <= 1


@pytest.mark.parametrize("polarity", ["white_on_black", "black_on_white"])
def test_either_polarity_gives_the_same_outline(tmp_path, polarity):
    mask = _ellipse_mask()
    img = np.where(mask, 255, 0).astype(np.uint8)
    if polarity == "black_on_white":
        img = 255 - img
    path = tmp_path / "s.png"
    Image.fromarray(img).save(path)
    o = outline_from_image(path)
    np.testing.assert_array_equal(o.mask, mask)
    # the traced outline is the ellipse (x = col, y = row), to within a pixel
    x, y = o.points[:, 0], o.points[:, 1]
    r = np.hypot((x - 80) / 50.5, (y - 60) / 30.5)
    assert np.abs(r - 1).max() < 1.0 / 30
    assert o.n_objects == 1


def test_largest_object_holes_filled_and_border_touching(tmp_path):
    mask = np.zeros((100, 140), dtype=bool)
    mask[10:60, 0:70] = True  # touches the left border
    mask[30:40, 20:30] = False  # a hole
    mask[80:90, 100:110] = True  # a smaller object
    o = outline_from_mask(mask)
    assert o.n_objects == 2
    assert o.mask[35, 25] and not o.mask[85, 105]
    assert o.points[:, 0].min() == pytest.approx(-0.5, abs=0.01)  # closed past the border
    c = Contour.from_points(o.points, tolerance=o.tolerance)
    assert c.area == pytest.approx(50 * 70, rel=0.02)


def test_grasp_on_a_drawn_silhouette_matches_the_exact_shape(tmp_path):
    path = tmp_path / "e.gif"
    Image.fromarray(np.where(_ellipse_mask(), 255, 0).astype(np.uint8)).save(path)
    c = contour_from_image(path).contour
    g = synthesize(c, mu=MU)
    assert g.force_closure
    # on the exact (pixel-edge) ellipse, the grasp is close to the minor-axis ends
    a, b = 50.5, 30.5
    p = g.points - [80.0, 60.0]
    t = np.arctan2(p[:, 1] / b, p[:, 0] / a)
    exact_p = np.column_stack([a * np.cos(t), b * np.sin(t)])
    grad = exact_p / [a * a, b * b]
    n = -grad / np.linalg.norm(grad, axis=1)[:, None]
    assert np.max(exact_theta(exact_p, n)) <= ALPHA
    np.testing.assert_allclose(np.abs(p[:, 1]), [30.0, 30.0], atol=1.0)


def test_bad_images(tmp_path):
    (tmp_path / "junk.png").write_bytes(b"junk")
    with pytest.raises(ValueError, match="cannot read image"):
        read_image(tmp_path / "junk.png")
    Image.fromarray(np.full((20, 20), 7, dtype=np.uint8)).save(tmp_path / "flat.png")
    with pytest.raises(ValueError, match="no object"):
        outline_from_image(tmp_path / "flat.png")
    with pytest.raises(ValueError, match="whole image"):
        outline_from_mask(np.ones((10, 10), dtype=bool))
    with pytest.raises(ValueError, match="no object"):
        segment(np.zeros((10, 10)))


MPEG7 = SHARED_DATA / "mpeg7"


@pytest.mark.skipif(not MPEG7.is_dir(), reason=f"shared silhouettes not found at {MPEG7}")
@pytest.mark.parametrize("name", ["cellular_phone-1", "pencil-1", "apple-1", "cup-1", "key-1"])
def test_shared_silhouettes_give_force_closure_grasps(name):
    path = MPEG7 / f"{name}.gif"
    if not path.exists():
        pytest.skip(f"{path} not in the shared data")
    c = contour_from_image(path).contour
    g = synthesize(c, mu=MU)
    assert g.force_closure, g.reason
    th = exact_theta(g.points, g.normals)
    assert np.max(th) <= ALPHA
