"""Photos: segmentation on a shaded, noisy paper background, depth, ROI, the pipeline."""

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
from PIL import Image

from fcgrasp import synthesize
from fcgrasp.images.photo import parse_roi, segment_photo, table_height
from fcgrasp.images.pipeline import contour_from_array, contour_from_image
from common import ALPHA, MU, SHARED_DATA, call_cli, exact_theta, run_cli

ROWS, COLS = 240, 320


def _photo(mask, *, colour=(40, 40, 45), seed=0, floor=True):
    """A camera-like photo: white paper with a shading gradient and noise, a dark floor
    at the border, the object (``mask``) in ``colour``."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[:ROWS, :COLS]
    shade = 235 - 25 * (xx / COLS) - 15 * (yy / ROWS)  # lighting gradient
    img = np.repeat(shade[..., None], 3, axis=2) + rng.normal(0, 3, (ROWS, COLS, 3))
    img[..., 2] += 5  # paper slightly bluish
    if floor:
        border = (xx < 15) | (xx > COLS - 15) | (yy > ROWS - 12)
        img[border] = (70, 60, 50) + rng.normal(0, 5, (border.sum(), 3))
    img[mask] = np.asarray(colour) + rng.normal(0, 4, (mask.sum(), 3))
    return np.clip(img, 0, 255).astype(np.uint8)


def _ellipse_mask(cx=160, cy=120, a=60, b=25, angle=0.4):
    yy, xx = np.mgrid[:ROWS, :COLS]
    x, y = xx - cx, yy - cy
    c, s = np.cos(angle), np.sin(angle)
    u, v = c * x + s * y, -s * x + c * y
    return (u / a) ** 2 + (v / b) ** 2 <= 1


def _exact_theta_on_ellipse(points, cx, cy, a, b, angle):
    """theta of a grasp on the exact ellipse of the drawing (normals from its equation)."""
    c, s = np.cos(angle), np.sin(angle)
    rot = np.array([[c, s], [-s, c]])
    local = (points - [cx, cy]) @ rot.T
    t = np.arctan2(local[:, 1] / b, local[:, 0] / a)
    on = np.column_stack([a * np.cos(t), b * np.sin(t)])
    grad = on / [a * a, b * b]
    n_local = -grad / np.linalg.norm(grad, axis=1)[:, None]
    world = on @ rot + [cx, cy]
    return exact_theta(world, n_local @ rot), np.linalg.norm(world - points, axis=1)


@pytest.mark.parametrize("colour", [(40, 40, 45), (200, 40, 40), (60, 150, 60)],
                         ids=["dark", "red", "green"])
def test_object_on_shaded_paper_with_a_dark_floor(colour):
    mask = _ellipse_mask()
    seg = segment_photo(_photo(mask, colour=colour))
    # the dark floor at the border is a candidate too, cut by the frame and ranked after
    assert seg.method == "colour" and [o.cut_by_frame for o in seg.objects] == [False, True]
    inter = (seg.mask & mask).sum()
    assert inter / (seg.mask | mask).sum() > 0.95  # IoU with the drawn object


def test_pipeline_grasp_holds_on_the_exact_drawn_shape():
    cx, cy, a, b, angle = 160, 120, 60.5, 25.5, 0.4  # pixel edges: half a pixel out
    traced = contour_from_array(_photo(_ellipse_mask(cx, cy, 60, 25, angle)))
    g = synthesize(traced.contour, mu=MU)
    assert g.force_closure
    theta, off = _exact_theta_on_ellipse(g.points, cx, cy, a, b, angle)
    assert off.max() < 1.5  # the contacts are on the drawn outline (pixels)
    assert theta.max() <= ALPHA
    # the noise-aware choice keeps few harmonics on a round object
    assert traced.contour.harmonics <= 16
    assert traced.tolerance >= 0.3


def test_depth_finds_a_white_box_on_white_paper():
    box = np.zeros((ROWS, COLS), dtype=bool)
    box[90:150, 120:220] = True
    photo = _photo(box, colour=(232, 232, 236), floor=False)  # nearly invisible in colour
    yy, xx = np.mgrid[:ROWS, :COLS]
    # a tilted table seen by a pinhole camera: inverse depth affine in pixels
    inv = 1.0 / 1.2 + 1e-4 * xx + 3e-4 * yy
    inv[box] += 0.05  # the box stands out of the table, towards the camera
    rng = np.random.default_rng(1)
    depth = 1.0 / inv + rng.normal(0, 5e-4, inv.shape)
    height, inliers = table_height(depth)
    assert inliers > 0.85
    assert np.median(height[box]) > 20 and abs(np.median(height[~box])) < 2
    seg = segment_photo(photo, depth=depth)
    assert "depth" in seg.method
    inter = (seg.mask & box).sum()
    assert inter / (seg.mask | box).sum() > 0.9


def test_depth_separates_a_box_from_the_wall_it_touches():
    # a wall rises from the top border (towards the camera, as in the Cornell photos);
    # a white box stands at its foot: the two touch in the image, the depth steps
    # between them. Without the cut the box goes with the wall (off the border).
    box = np.zeros((ROWS, COLS), dtype=bool)
    box[50:110, 140:180] = True
    photo = _photo(box, colour=(232, 232, 236), floor=False)  # colour cannot see it
    yy, xx = np.mgrid[:ROWS, :COLS]
    inv = 1.0 / 1.2 + 1e-4 * xx + 3e-4 * yy
    wall = yy < 60
    inv[wall] += 5e-3 + 1.7e-3 * (60 - yy[wall])  # a wall, rising from its foot
    inv[box] += 0.033  # the box's top: above the wall's foot, below its top
    rng = np.random.default_rng(2)
    depth = 1.0 / inv + rng.normal(0, 5e-4, inv.shape)
    seg = segment_photo(photo, depth=depth)
    assert "depth" in seg.method
    inter = (seg.mask & box).sum()
    assert inter / (seg.mask | box).sum() > 0.95
    assert (seg.mask & wall & ~box).sum() < 0.01 * box.sum()


def test_depth_traces_a_standing_box_at_half_its_height(tmp_path):
    # the photo shows the box's top and its front wall (both dark); the depth camera sees
    # the top 0.05 (inverse depth) above the table and the wall falling to it
    top = np.zeros((ROWS, COLS), dtype=bool)
    top[60:110, 110:210] = True
    wall = np.zeros_like(top)
    wall[110:140, 110:210] = True
    photo = _photo(top | wall, floor=False)
    yy, xx = np.mgrid[:ROWS, :COLS]
    table = 1.0 / 1.2 + 1e-4 * xx + 3e-4 * yy
    inv = table.copy()
    inv[top] += 0.05
    inv[wall] += (0.05 * (140 - yy[wall]) / 30.0)
    rng = np.random.default_rng(3)
    depth = 1.0 / inv + rng.normal(0, 5e-4, inv.shape)
    seg = segment_photo(photo, depth=depth)
    rows = np.nonzero(seg.mask.any(axis=1))[0]
    # the section: the top and the wall down to where it is half as high as the top
    # (1/d is linear in the wall's rows, the height above the table nearly so): row ~125
    assert abs(rows.min() - 60) <= 2 and abs(rows.max() - 125) <= 3
    assert seg.box == _mask_box(seg.mask)  # the section's own box
    half = 0.5 * np.median((1.0 / table - 1.0 / inv)[top])
    assert seg.section_height == pytest.approx(half, rel=0.1)
    flat = segment_photo(photo, depth=1.0 / table + rng.normal(0, 5e-4, inv.shape))
    assert flat.section_height is None      # nothing stands up: colour's whole object
    whole = segment_photo(photo, depth=depth, grasp_height=0.0)
    assert whole.section_height is None and np.nonzero(whole.mask.any(axis=1))[0].max() >= 138
    assert whole.box == _mask_box(whole.mask) and flat.box == _mask_box(flat.mask)
    for bad in (1.0, -0.1, float("nan")):
        with pytest.raises(ValueError, match="grasp_height"):
            segment_photo(photo, depth=depth, grasp_height=bad)
    path, dpath, out = tmp_path / "box.png", tmp_path / "box.tiff", tmp_path / "g.json"
    Image.fromarray(photo).save(path)
    Image.fromarray(depth.astype(np.float32)).save(dpath)
    from fcgrasp.cli.main import main
    assert main(["synth", str(path), "--depth", str(dpath), "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["image"]["section_height"] == pytest.approx(seg.section_height, rel=1e-6)


def test_roi_and_several_objects():
    m1 = _ellipse_mask(90, 120, 40, 20, 0.0)
    m2 = _ellipse_mask(240, 110, 25, 15, 0.3)
    photo = _photo(m1 | m2)
    seg = segment_photo(photo)
    assert sum(not o.cut_by_frame for o in seg.objects) == 2  # and the floor
    assert (seg.mask & m1).sum() > 0.9 * m1.sum()  # the larger, nearer the centre
    seg2 = segment_photo(photo, roi=(190, 60, 300, 170))
    assert (seg2.mask & m2).sum() > 0.9 * m2.sum() and not (seg2.mask & m1).any()


@pytest.mark.parametrize("roi,match", [((0, 0, 400, 10), "outside the image"),
                                       ((10, 10, 5, 50), "empty or outside"),
                                       ((0, 0, 4, 4), "smaller than 8 x 8"),
                                       (("a", 0, 1, 1), "expected X0,Y0,X1,Y1")])
def test_bad_roi(roi, match):
    with pytest.raises(ValueError, match=match):
        parse_roi(roi, (ROWS, COLS))


def test_bad_images_and_depth(tmp_path):
    photo = _photo(_ellipse_mask())
    with pytest.raises(ValueError, match="depth: size"):
        segment_photo(photo, depth=np.ones((10, 10)))
    plain = _photo(np.zeros((ROWS, COLS), dtype=bool), floor=False)
    with pytest.raises(ValueError, match="no object"):
        segment_photo(plain)
    Image.fromarray(np.full((50, 60), 255, dtype=np.uint8)).save(tmp_path / "white.png")
    with pytest.raises(ValueError, match="no object"):
        contour_from_image(tmp_path / "white.png")
    Image.fromarray(photo).save(tmp_path / "p.png")
    np.save(tmp_path / "d.npy", np.ones((5, 5)))
    (tmp_path / "bad.tiff").write_bytes(b"not a tiff")
    with pytest.raises(ValueError, match="depth: cannot read"):
        contour_from_image(tmp_path / "p.png", depth=tmp_path / "bad.tiff")


@pytest.fixture
def _run(capsys):
    """``fcgrasp ARGS`` in process, with the fields of a finished subprocess."""
    def call(*args):
        code, out, err = call_cli(capsys, *args)
        return SimpleNamespace(returncode=code, stdout=out, stderr=err)

    return call


def test_cli_photo_with_scale_plot_and_objects(tmp_path, _run):
    m1 = _ellipse_mask(100, 120, 50, 22, 0.2)
    m2 = _ellipse_mask(250, 100, 20, 12, 0.0)
    path = tmp_path / "photo.png"
    Image.fromarray(_photo(m1 | m2)).save(path)
    # the one real subprocess of this file: a photo through `fcgrasp synth` as a user runs it
    r = run_cli("synth", path, "--scale", "0.5", "--plot", tmp_path / "o.png", "--json", "-")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    objects = doc["image"]["objects"]
    assert doc["image"]["n_objects"] == len(objects) and doc["image"]["segmentation"] == "colour"
    assert sum(not o["cut_by_frame"] for o in objects) == 2
    assert doc["opening_mm"] == pytest.approx(0.5 * doc["opening"])
    assert doc["contour_length_mm"] == pytest.approx(0.5 * doc["contour"]["length"])
    assert (tmp_path / "o.png").read_bytes()[:4] == b"\x89PNG"
    for args, needle in ((["--roi", "0,0,999,9"], "roi:"), (["--depth", tmp_path / "x.tiff"],
                                                             "depth: no such file")):
        r = _run("synth", path, *args)
        assert r.returncode == 2 and needle in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_segmentation_thresholds_reach_the_segmentation(tmp_path, _run):
    photo = _photo(_ellipse_mask(), colour=(150, 150, 155))  # a pale grey object
    base = contour_from_array(photo)
    assert base.method == "colour"
    with pytest.raises(ValueError, match="no object"):  # nothing is that far from the paper
        contour_from_array(photo, colour_threshold=1e6)
    for name, expected in (("height_threshold", "a positive number"),
                           ("colour_threshold", "a positive number"),
                           ("colour_floor", "a number >= 0")):
        with pytest.raises(ValueError, match=f"{name}: expected {expected}"):
            segment_photo(photo, **{name: -1.0})
    path = tmp_path / "pale.png"
    Image.fromarray(photo).save(path)
    r = _run("synth", path, "--colour-threshold", "1e6")
    assert r.returncode == 2 and "no object" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    r = _run("synth", path, "--height-threshold", "0")
    assert r.returncode == 2 and "--height-threshold: expected a positive number" in r.stderr
    np.savetxt(tmp_path / "c.csv", base.outline, delimiter=",")
    r = _run("synth", tmp_path / "c.csv", "--colour-threshold", "5")
    assert r.returncode == 2 and "--colour-threshold: applies to image inputs only" in r.stderr
    r = _run("eval", "silhouettes", tmp_path, "--height-threshold", "5")
    assert r.returncode == 2 and "--height-threshold: applies to eval cornell only" in r.stderr
    from fcgrasp.evaluation import evaluate_cornell

    with pytest.raises(ValueError, match="height_threshold: expected a positive number"):
        evaluate_cornell(tmp_path, height_threshold=float("nan"))  # before any photo
    segment_photo(photo, height_threshold=np.int64(8), colour_floor=0.0)  # numpy ints, no floor


def _cornell_like(folder, n=3):
    """A tiny Cornell-like folder: photos and positive rectangles across the object."""
    folder.mkdir()
    for k in range(n):
        angle = 0.3 * k
        mask = _ellipse_mask(160, 120, 50, 15, angle)
        Image.fromarray(_photo(mask, seed=k)).save(folder / f"pcd{k:04d}r.png")
        c, s = np.cos(angle), np.sin(angle)
        u = np.array([-s, c])  # across the minor axis
        v = np.array([c, s])
        m = np.array([160.0, 120.0])
        rect = [m - 18 * u - 10 * v, m + 18 * u - 10 * v, m + 18 * u + 10 * v, m - 18 * u + 10 * v]
        np.savetxt(folder / f"pcd{k:04d}cpos.txt", np.array(rect))


def test_cli_eval_cornell_on_a_folder_the_test_draws(tmp_path, _run):
    folder = tmp_path / "cornell"
    _cornell_like(folder)
    out = tmp_path / "rep.json"
    r = _run("eval", "cornell", folder, "--max-opening", "80", "--json", out,
             "--figures", tmp_path / "figs")
    assert r.returncode == 0, r.stderr
    rep = json.loads(out.read_text())
    assert rep["success_rate"] == 1.0 and len(rep["images"]) == 3
    assert rep["settings"]["height_threshold"] == 8.0 and rep["settings"]["colour_threshold"] == 6.0
    assert all(im["correct"] for im in rep["images"])
    assert len(list((tmp_path / "figs").glob("*.png"))) == 3
    assert "fcgrasp 100.0%" in r.stdout and "principal-axis baseline" in r.stdout
    r = _run("eval", "cornell", tmp_path / "nowhere")
    assert r.returncode == 2 and "no such folder" in r.stderr
    (tmp_path / "empty").mkdir()
    r = _run("eval", "silhouettes", tmp_path / "empty")
    assert r.returncode == 2 and "no silhouettes" in r.stderr


CORNELL = SHARED_DATA / "cornell"
MPEG7 = SHARED_DATA / "mpeg7"


@pytest.mark.skipif(not CORNELL.is_dir(), reason=f"Cornell photos not found at {CORNELL}")
def test_cornell_photos_regression():
    from fcgrasp.evaluation import evaluate_cornell

    rep = evaluate_cornell(CORNELL, progress=False)   # the cornell gripper, the lift rank
    assert len(rep.images) == 50
    assert not [r for r in rep.images if r.error], "every photo gives an outline"
    # scored with the gripper's rectangle (issue 12): force closure counts only grasps the
    # gripper can execute, and the baseline runs on the same masks. Measured 0.90 against
    # a baseline of 0.82, force closure 1.0 (README), with the objects traced at half their
    # height: the floors are 3 photos under
    assert rep.force_closure_rate >= 0.94
    assert rep.success_rate >= 0.84
    assert rep.success_rate >= rep.baseline_rate - 0.1


@pytest.mark.skipif(not MPEG7.is_dir(), reason=f"MPEG-7 silhouettes not found at {MPEG7}")
def test_silhouettes_have_force_closure_grasps():
    from fcgrasp.evaluation import evaluate_silhouettes

    rep = evaluate_silhouettes(MPEG7, progress=False)
    assert len(rep.images) == 270
    assert rep.force_closure_rate >= 0.98


def test_otsu_from_a_counted_histogram_matches_scikit_image():
    from skimage.filters import threshold_otsu

    from fcgrasp.images.silhouette import _otsu

    rng = np.random.default_rng(3)
    for k in range(4):
        values = np.concatenate([rng.normal(0.1, 0.03, 5000), rng.normal(0.4 + 0.1 * k, 0.1, 2000)])
        values = values.astype(np.float32).reshape(70, 100)
        assert _otsu(values) == pytest.approx(float(threshold_otsu(values)), abs=1e-6)


def test_fill_holes_matches_scipy():
    from scipy import ndimage

    from fcgrasp.images.photo import _fill_holes

    rng = np.random.default_rng(4)
    for _ in range(5):
        mask = ndimage.binary_opening(rng.random((60, 80)) < 0.55)
        assert np.array_equal(_fill_holes(mask), ndimage.binary_fill_holes(mask))


def test_walls_keep_a_steep_face_whole_and_leave_the_object():
    from fcgrasp.images.photo import _walls

    # rows 0-5: a wall face from the border, rising 30 per row (more than the step);
    # rows 6-12: an object standing at its foot, 100 high
    height = np.zeros((20, 12))
    height[:6, :] = 30.0 * (6 - np.arange(6))[:, None]
    height[6:13, 3:9] = 100.0
    above = height > 8
    walls = _walls(above, height, 24.0)
    assert walls[:6].all()  # every row of the face, though each is cut from the next
    assert not walls[6:].any()  # the object is not a wall


def test_table_height_of_a_noiseless_flat_table_far_from_zero():
    # rounding, not noise: a flat table at 1e4 units must not show objects
    yy, xx = np.mgrid[:480, :640]
    depth = 1e4 + 0.5 * xx + 0.2 * yy + 1e-4 * xx * yy
    height, inliers = table_height(depth)
    assert inliers > 0.99 and np.abs(height).max() < 8


def _ring_photo(rows=160, cols=200, r_out=40.0, r_in=22.0, seed=0):
    """A dark ring (a tape roll seen from above) on white paper."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[:rows, :cols]
    r = np.hypot(xx - 100.0, yy - 80.0)
    img = np.full((rows, cols, 3), 230.0) + rng.normal(0, 2, (rows, cols, 3))
    ring = (r <= r_out) & (r >= r_in)
    img[ring] = (60, 50, 45) + rng.normal(0, 3, (ring.sum(), 3))
    return np.clip(img, 0, 255).astype(np.uint8)


def test_a_ring_keeps_its_hole_and_is_grasped_across_its_rim(tmp_path):
    from fcgrasp.images.pipeline import contour_from_array, hole_contours
    from fcgrasp.cli.main import main

    traced = contour_from_array(_ring_photo())
    holes = hole_contours(traced)
    assert len(holes) == 1
    # the hole's fit is the inner circle: radius 22 about (100, 80), to a pixel
    r = np.hypot(*(holes[0].sample(256) - [100.0, 80.0]).T)
    assert np.abs(r - 22.0).max() < 1.0
    assert hole_contours(traced, min_width=50.0) == ()    # wider than the hole: no entry
    path = tmp_path / "ring.png"
    Image.fromarray(_ring_photo()).save(path)
    out = tmp_path / "g.json"
    assert main(["synth", str(path), "--holes", "--jaw", "10", "--max-opening", "60",
                 "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["kind"] == "rim" and [c["curve"] for c in doc["contacts"]] == [0, 1]
    # across the rim: 18 px, radial, both contacts within a pixel of the exact circles
    assert doc["opening"] == pytest.approx(18.0, abs=1.0)
    p_out, p_in = (np.array(c["point"]) for c in doc["contacts"])
    assert np.hypot(*(p_out - [100, 80])) == pytest.approx(40.0, abs=1.0)
    assert np.hypot(*(p_in - [100, 80])) == pytest.approx(22.0, abs=1.0)
    radial = (p_out - [100, 80]) / np.linalg.norm(p_out - [100, 80])
    chord = (p_in - p_out) / np.linalg.norm(p_in - p_out)
    assert math.degrees(math.acos(np.clip(-radial @ chord, -1, 1))) < 20.0
    assert len(doc["gripper"]["rectangle"]) == 4
    # without --holes: the ring is grasped from outside, across its whole width
    assert main(["synth", str(path), "--json", str(out)]) == 0
    assert "kind" not in json.loads(out.read_text())


def test_the_kind_of_image_can_be_given():
    """``silhouette=`` says what the image is instead of the image: a photo read as a photo
    (the default) and given as one are the same; a two-level frame given as a photo goes
    through the cues and finds the same object."""
    mask = _ellipse_mask()
    photo = _photo(mask, floor=False)
    np.testing.assert_array_equal(segment_photo(photo, silhouette=False).mask,
                                  segment_photo(photo).mask)
    two = np.where(mask, 255, 0).astype(np.uint8)
    assert segment_photo(two).method == "silhouette"
    as_photo = segment_photo(two, silhouette=False)
    assert as_photo.method != "silhouette"
    assert (as_photo.mask != mask).sum() <= 0.02 * mask.sum()
    with pytest.raises(ValueError, match="silhouette"):
        segment_photo(photo, silhouette="no")
    with pytest.raises(ValueError, match="silhouette: a silhouette has no depth"):
        segment_photo(photo, depth=np.ones((ROWS, COLS)), silhouette=True)


def _mask_box(mask):
    rows = np.nonzero(mask.any(axis=1))[0]
    cols = np.nonzero(mask.any(axis=0))[0]
    return (cols[0], rows[0], cols[-1] + 1, rows[-1] + 1)


@pytest.mark.parametrize("roi", [None, (60, 40, 290, 210)])
def test_the_segmentation_s_box_lets_the_outline_skip_its_labelling(roi):
    """``Segmentation.box`` is its mask's box, the mask one 4-connected region without holes;
    traced within it, the outline is the one traced from the mask alone."""
    from scipy import ndimage

    from fcgrasp.images.silhouette import outline_from_mask

    yy, xx = np.mgrid[:ROWS, :COLS]
    ring = _ellipse_mask() & ~(((xx - 170) ** 2 + (yy - 118) ** 2) < 9 ** 2)
    strand = (np.abs(yy - 150) < 1.5) & (xx > 180) & (xx < 260)  # pruned off
    cases = [_photo(ring), _photo(_ellipse_mask(a=50, b=40) | strand, colour=(200, 40, 40)),
             np.where((_ellipse_mask(b=35) | strand)[..., None], 30, 220).astype(np.uint8)
             * np.ones(3, dtype=np.uint8)]
    for image in cases:
        seg = segment_photo(image, roi=roi)
        assert seg.box == _mask_box(seg.mask)
        labels, n = ndimage.label(seg.mask)
        assert n == 1 and not (ndimage.binary_fill_holes(seg.mask) & ~seg.mask).any()
        fast, slow = outline_from_mask(seg.mask, box=seg.box), outline_from_mask(seg.mask)
        np.testing.assert_array_equal(fast.points, slow.points)
        np.testing.assert_array_equal(fast.mask, slow.mask)
        assert fast.n_objects == slow.n_objects == 1
