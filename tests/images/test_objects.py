"""Which object, the whole object, and where it leaves the picture (issue 13, items 1, 2, 4)."""

import json

import numpy as np
import pytest
from PIL import Image
from scipy import ndimage

from fcgrasp.images.objects import candidates, choose, prune_strands
from fcgrasp.images.photo import segment_photo, table_fit
from fcgrasp.images.pipeline import contour_from_array
from common import run_cli

ROWS, COLS = 200, 260
YY, XX = np.mgrid[:ROWS, :COLS]


def _paper(seed=0):
    """White paper under a lamp: a shading gradient and sensor noise (float RGB)."""
    rng = np.random.default_rng(seed)
    shade = 232 - 20 * (XX / COLS) - 10 * (YY / ROWS)
    img = np.repeat(shade[..., None], 3, axis=2) + rng.normal(0, 2.5, (ROWS, COLS, 3))
    img[..., 2] += 4
    return img


def _paint(img, mask, colour, seed=1):
    rng = np.random.default_rng(seed)
    img[mask] = np.asarray(colour, float) + rng.normal(0, 3, (int(mask.sum()), 3))
    return img


def _u8(img):
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def _ellipse(cx, cy, a, b, angle=0.0):
    c, s = np.cos(angle), np.sin(angle)
    u, v = c * (XX - cx) + s * (YY - cy), -s * (XX - cx) + c * (YY - cy)
    return (u / a) ** 2 + (v / b) ** 2 <= 1


def _iou(a, b):
    return (a & b).sum() / (a | b).sum()


def test_a_two_coloured_object_is_found_whole():
    tube = (np.abs(XX - 130) < 55) & (np.abs(YY - 100) < 16)
    dark = tube & (XX < 130)
    img = _paint(_paper(), dark, (40, 60, 150))
    img = _paint(img, tube & ~dark, (225, 200, 120), seed=2)  # pale yellow half
    seg = segment_photo(_u8(img))
    assert _iou(seg.mask, tube) > 0.93, "both halves"


def _shadowed(seed=0):
    """A pale, warm object with a soft grey shadow (darker than the object) beside it."""
    obj = _ellipse(120, 100, 45, 28)
    shadow = ndimage.gaussian_filter(_ellipse(132, 110, 47, 30).astype(float), 3.0)
    img = _paper(seed) * (1.0 - 0.4 * shadow[..., None])  # the paper's colour, less light
    return _u8(_paint(img, obj, (236, 214, 170))), obj


def test_the_object_not_its_shadow_without_depth():
    img, obj = _shadowed()
    seg = segment_photo(img)
    assert _iou(seg.mask, obj) > 0.9
    assert (seg.mask & ~ndimage.binary_dilation(obj, iterations=2)).sum() < 0.02 * obj.sum()


def test_the_object_not_its_shadow_with_depth():
    img, obj = _shadowed(seed=3)
    rng = np.random.default_rng(4)
    depth = 1.0 + 2e-4 * XX + rng.normal(0, 5e-4, XX.shape)
    depth[obj] -= 0.03  # the object stands 3 cm above the table; its shadow lies on it
    seg = segment_photo(img, depth=depth)
    assert "depth" in seg.method
    assert _iou(seg.mask, obj) > 0.9


def test_a_dark_padding_corner_loses_to_the_object():
    obj = _ellipse(150, 95, 30, 18, 0.5)
    img = _paint(_paper(), obj, (90, 50, 40))
    corner = XX + YY < 70  # the constant fill of a rotated crop: no noise at all
    img[corner] = 0
    seg = segment_photo(_u8(img))
    assert _iou(seg.mask, obj) > 0.9
    assert not any(o.box[0] == 0 and o.box[1] == 0 for o in seg.objects), "padding dropped"


def _two():
    a, b = _ellipse(70, 100, 35, 20), _ellipse(185, 95, 38, 24, 0.4)
    img = _paint(_paper(), a, (50, 50, 60))
    return _u8(_paint(img, b, (170, 40, 40), seed=5)), a, b


def test_two_objects_are_both_reported_and_a_point_chooses():
    img, a, b = _two()
    traced = contour_from_array(img)
    assert traced.n_objects == 2 == len(traced.objects)
    assert [o.rank for o in traced.objects] == [0, 1]
    assert traced.objects[0].score >= traced.objects[1].score
    at_b = contour_from_array(img, point=(185, 95))
    assert _iou(at_b.mask, b) > 0.9
    other = contour_from_array(img, object_rank=1 - traced.chosen)
    assert _iou(other.mask, a if _iou(traced.mask, b) > 0.5 else b) > 0.9
    with pytest.raises(ValueError, match="^point: .* on no candidate object"):
        contour_from_array(img, point=(5, 5))
    with pytest.raises(ValueError, match="^object_rank: there are 2"):
        contour_from_array(img, object_rank=2)


def test_cli_point_object_and_bad_choices(tmp_path):
    img, a, b = _two()
    path = tmp_path / "two.png"
    Image.fromarray(img).save(path)
    r = run_cli("synth", path, "--point", "185,95", "--json", "-")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert len(doc["image"]["objects"]) == 2 and doc["image"]["cut_by_frame"] is False
    assert {"box", "area", "score"} <= set(doc["image"]["objects"][0])
    mid = np.mean([c["point"] for c in doc["contacts"]], axis=0)
    assert b[int(round(mid[1])), int(round(mid[0]))]
    for args, needle in ((["--point", "3,3"], "--point: (3, 3) is on no candidate object"),
                         (["--object", "7"], "--object: there are 2 candidate objects")):
        r = run_cli("synth", path, *args)
        assert r.returncode == 2 and needle in r.stderr, r.stderr
        assert len(r.stderr.strip().splitlines()) == 1
    Image.fromarray(_u8(_paper())).save(tmp_path / "blank.png")
    r = run_cli("synth", tmp_path / "blank.png")
    assert r.returncode == 2 and "no object found" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_an_object_cut_by_the_frame_has_no_contact_on_it(tmp_path):
    disc = _ellipse(20, 100, 60, 60)  # a disc cut by the left edge
    img = _u8(_paint(_paper(), disc, (60, 60, 160)))
    traced = contour_from_array(img)
    assert traced.cut_by_frame and len(traced.frame_arcs) == 1
    pts = traced.contour.sample(400)
    frac = np.arange(400) / 400
    a0, a1 = traced.frame_arcs[0]
    inside = np.mod(frac - a0, 1.0) < np.mod(a1 - a0, 1.0)
    assert np.all(pts[inside, 0] < 2.5) and np.all(pts[~inside, 0] > -1.0)
    path = tmp_path / "cut.png"
    Image.fromarray(img).save(path)
    r = run_cli("synth", path, "--json", "-")
    doc = json.loads(r.stdout)
    assert doc["image"]["cut_by_frame"] is True and doc["image"]["frame_arcs"]
    assert any(c["name"] == "avoid" for c in doc["constraints"])
    if r.returncode == 0:
        for c in doc["contacts"]:
            assert c["point"][0] > 1.5, "no contact on the frame"


def test_the_table_fit_has_one_answer_from_any_start():
    rng = np.random.default_rng(7)
    rows, cols = 240, 320
    yy, xx = np.mgrid[:rows, :cols]
    u, v = xx / cols - 0.5, yy / rows - 0.5
    table = 1.2 + 0.05 * u + 0.12 * v + 0.02 * u * u - 0.015 * u * v * v
    depth = table + rng.normal(0, 5e-4, table.shape)
    depth[(np.abs(xx - 150) < 40) & (np.abs(yy - 110) < 25)] -= 0.04  # a box
    depth[yy < 30] -= 0.1 + 0.004 * (30 - yy[yy < 30])  # a wall
    # starts on the table (an M-estimate has one answer near its start; a start pulled
    # by the wall, as a least-squares fit to the whole view, is not one of them)
    starts = [None, (u < 0.1) & (v > -0.3), (u > -0.1) & (v > -0.2)]
    fits = [table_fit(depth, start=s) for s in starts]
    ref = fits[0]
    on = np.abs(ref.height) < 3
    assert ref.residual == pytest.approx(5e-4, rel=0.2)
    for f in fits[1:]:
        assert np.max(np.abs(f.height - ref.height)[on]) < 0.5, "the same surface"
        assert f.residual == pytest.approx(ref.residual, rel=0.05)


def test_candidates_rank_and_strands():
    mask = np.zeros((100, 100), dtype=bool)
    mask[40:60, 40:62] = True  # a block in the middle
    mask[5:7, 5:90] = True  # a thin strand
    labels, found = candidates(mask)
    assert len(found) == 2 and found[0].area == 20 * 22
    assert found[0].factors["thick"] > found[1].factors["thick"]
    assert choose(labels, found, point=(50, 50)) is found[0]
    cups = np.zeros((80, 120), dtype=bool)
    cups[20:60, 10:50] = cups[20:60, 70:110] = True
    cups[34:46, 50:70] = True  # a headband, 12 px
    cups[59:61, 30:31] = False
    cable = cups.copy()
    cable[60:78, 29:31] = True  # a cable, 2 px
    pruned = prune_strands(cable)
    assert not pruned[70:, :].any() and pruned[40, 60]


def _reference_prune(region):
    """prune_strands by scipy's binary opening and dilation with the disc itself."""
    from scipy import ndimage

    from fcgrasp.images.objects import STRAND_FRACTION

    r = STRAND_FRACTION * float(ndimage.distance_transform_edt(np.pad(region, 1)).max())
    if r < 1.5:
        return region
    k = int(round(r))
    yy, xx = np.mgrid[-k:k + 1, -k:k + 1]
    se = xx * xx + yy * yy <= k * k
    n = se.shape[0]
    opened = ndimage.binary_opening(np.pad(region, n), structure=se)[n:-n, n:-n]
    lab, m = ndimage.label(opened)
    if m == 0:
        return region
    core = lab == (int(np.argmax(np.bincount(lab.ravel())[1:])) + 1)
    grown = ndimage.binary_dilation(core, structure=se) & region
    lab, m = ndimage.label(grown)
    if m > 1:
        grown = lab == int(np.argmax(np.bincount(lab[core])))
    return grown


def test_prune_strands_is_the_opening_by_the_disc():
    from fcgrasp.images.objects import prune_strands

    rng = np.random.default_rng(5)
    for k in range(6):
        yy, xx = np.mgrid[:120, :160]
        blob = (xx - 80) ** 2 / rng.uniform(300, 900) + (yy - 60) ** 2 / rng.uniform(200, 600) < 1
        strand = (np.abs(yy - 60 - 0.3 * (xx - 80)) < rng.uniform(1, 3)) & (xx > 30)
        region = blob | strand | (rng.random((120, 160)) < 0.002)
        np.testing.assert_array_equal(prune_strands(region), _reference_prune(region))
