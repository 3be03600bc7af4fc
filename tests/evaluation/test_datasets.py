"""The evaluations over a folder: Cornell-like photos and silhouettes the tests draw."""

import json
import math

import numpy as np
import pytest
from PIL import Image

from fcgrasp import Contour, synthesize
from fcgrasp.synthesis import DEFAULT_STARTS
from fcgrasp.evaluation import evaluate_cornell, evaluate_silhouettes
from fcgrasp.evaluation.datasets import grasp_near_center
from fcgrasp.shapes import phone_outline
from common import MU

ROWS, COLS = 120, 160
CENTER = np.array([80.0, 60.0])
A, B = 40.0, 14.0  # the drawn ellipse's semi-axes: the grasp closes across 2 B
LABEL_WIDTH, LABEL_JAW = 36.0, 20.0


def _ellipse(angle, shape=(ROWS, COLS), center=CENTER, a=A, b=B):
    yy, xx = np.mgrid[:shape[0], :shape[1]]
    x, y = xx - center[0], yy - center[1]
    c, s = math.cos(angle), math.sin(angle)
    return ((c * x + s * y) / a) ** 2 + ((-s * x + c * y) / b) ** 2 <= 1


def _photo(mask, seed):
    """A dark object on white paper with a lighting gradient and camera noise."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[:ROWS, :COLS]
    shade = 235 - 25 * (xx / COLS) - 15 * (yy / ROWS)
    img = np.repeat(shade[..., None], 3, axis=2) + rng.normal(0, 3, (ROWS, COLS, 3))
    img[mask] = (40, 40, 45) + rng.normal(0, 4, (mask.sum(), 3))
    return np.clip(img, 0, 255).astype(np.uint8)


def _label(angle, across=True):
    """A positive rectangle centred on the ellipse: across its minor axis, or along its major."""
    c, s = math.cos(angle), math.sin(angle)
    u = np.array([-s, c]) if across else np.array([c, s])  # the closing direction
    v = np.array([-u[1], u[0]])
    hw, hj = 0.5 * LABEL_WIDTH, 0.5 * LABEL_JAW
    return np.array([CENTER - hw * u - hj * v, CENTER + hw * u - hj * v,
                     CENTER + hw * u + hj * v, CENTER - hw * u + hj * v])


def _cornell(folder, photos):
    """``photos``: (angle, labels or None) per ``pcdNNNNr.png``; None: no ``cpos`` file."""
    folder.mkdir()
    for k, (angle, labels) in enumerate(photos):
        Image.fromarray(_photo(_ellipse(angle), seed=k)).save(folder / f"pcd{k:04d}r.png")
        if labels is not None:
            np.savetxt(folder / f"pcd{k:04d}cpos.txt", np.concatenate(labels))
    return folder


def test_cornell_scores_each_photo_by_the_rectangle_metric(tmp_path):
    nan_label = np.full((4, 2), np.nan)
    folder = _cornell(tmp_path / "cornell", [
        (0.3, [_label(0.3)]),                   # the grasp closes across: correct
        (0.8, [_label(0.8, across=False)]),     # labelled along the object: 90 degrees off
        (0.0, None),                            # no labels file
        (0.5, [nan_label]),                     # its only rectangle has a NaN: none left
    ])
    (folder / "notes.txt").write_text("not a photo")
    rep = evaluate_cornell(folder, mu=MU, max_opening=60.0, progress=False)
    names = [r.name for r in rep.images]
    assert names == ["pcd0000", "pcd0001", "pcd0002", "pcd0003"]
    good, off, missing, empty = rep.images
    assert good.correct and good.force_closure and good.error is None
    assert good.angle_deg < 5.0
    # aligned, concentric rectangles of equal jaw: IoU = shorter width / longer width
    assert good.opening == pytest.approx(2 * B, abs=1.5)
    assert good.iou == pytest.approx(min(good.opening, LABEL_WIDTH) /
                                     max(good.opening, LABEL_WIDTH), abs=0.03)
    assert off.force_closure and off.correct is False
    assert off.angle_deg > 80.0 and off.iou == 0.0
    assert missing.status == "error" and not missing.correct and "pcd0002cpos.txt" in missing.error
    assert empty.status == "error" and "no positive rectangle" in empty.error
    assert rep.success_rate == 0.25 and rep.force_closure_rate == 0.5
    assert 0 < rep.median_ms <= rep.max_ms
    doc = json.loads(json.dumps(rep.to_dict()))
    assert doc["settings"]["mu"] == MU and doc["settings"]["max_opening"] == 60.0
    assert [im["correct"] for im in doc["images"]] == [True, False, False, False]


def test_cornell_reads_the_depth_image_only_with_use_depth(tmp_path):
    folder = _cornell(tmp_path / "cornell", [(0.3, [_label(0.3)])])
    (folder / "pcd0000d.tiff").write_bytes(b"not a tiff")
    with_depth = evaluate_cornell(folder, max_opening=60.0, progress=False)
    assert with_depth.images[0].status == "error" and "depth" in with_depth.images[0].error
    without = evaluate_cornell(folder, max_opening=60.0, use_depth=False, progress=False)
    assert without.images[0].correct and without.settings["use_depth"] is False


def test_cornell_writes_a_figure_per_photo_it_could_process(tmp_path):
    folder = _cornell(tmp_path / "cornell", [(0.3, [_label(0.3)]), (0.0, None)])
    figures = tmp_path / "figures" / "new"
    evaluate_cornell(folder, max_opening=60.0, figures=figures, progress=False)
    assert sorted(p.name for p in figures.iterdir()) == ["pcd0000.png"]
    assert (figures / "pcd0000.png").read_bytes()[:4] == b"\x89PNG"


def test_cornell_folder_errors(tmp_path):
    with pytest.raises(ValueError, match="no such folder"):
        evaluate_cornell(tmp_path / "nowhere")
    (tmp_path / "other").mkdir()
    Image.fromarray(_photo(_ellipse(0.0), 0)).save(tmp_path / "other" / "photo.png")
    with pytest.raises(ValueError, match=r"no Cornell photos .*pcd\*r\.png"):
        evaluate_cornell(tmp_path / "other")
    with pytest.raises(ValueError, match="colour_threshold"):
        evaluate_cornell(tmp_path / "nowhere", colour_threshold=0.0)  # checked first


def test_silhouettes_report_force_closure_per_image(tmp_path):
    folder = tmp_path / "silhouettes"
    folder.mkdir()
    shape = (100, 140)
    Image.fromarray(255 * _ellipse(0.0, shape, (70.0, 50.0), 45.0, 20.0).astype(np.uint8)).save(
        folder / "ellipse.png")
    Image.fromarray(255 * _ellipse(0.0, shape, (60.0, 50.0), 30.0, 30.0).astype(np.uint8)).save(
        folder / "disc.gif")
    Image.fromarray(np.zeros((60, 60), np.uint8)).save(folder / "blank.png")
    (folder / "notes.txt").write_text("not an image")
    rep = evaluate_silhouettes(folder, mu=0.5, progress=False)
    assert [r.name for r in rep.images] == ["blank", "disc", "ellipse"]
    blank, disc, ellipse = rep.images
    assert blank.status == "error" and "no object" in blank.error and not blank.force_closure
    assert disc.force_closure and disc.opening == pytest.approx(60.0, abs=1.5)
    assert ellipse.force_closure and ellipse.opening == pytest.approx(40.0, abs=1.5)
    assert ellipse.segmentation == "silhouette" and ellipse.n_objects == 1
    assert rep.force_closure_rate == pytest.approx(2 / 3)
    assert rep.settings == {"mu": 0.5}
    assert len(rep.to_dict()["images"]) == 3


def test_silhouette_folder_errors(tmp_path):
    with pytest.raises(ValueError, match="no such folder"):
        evaluate_silhouettes(tmp_path / "nowhere")
    (tmp_path / "notes.txt").write_text("x")
    with pytest.raises(ValueError, match=r"no silhouettes \(gif/png/bmp/tif\)"):
        evaluate_silhouettes(tmp_path)


@pytest.fixture(scope="module")
def phone():
    return Contour.from_points(phone_outline(), harmonics=32)


def _midpoint_offset(grasp, contour):
    """Distance of the contacts' midpoint from the area centroid, in units of R."""
    return np.linalg.norm(grasp.points.mean(axis=0) - contour.centroid) / contour.scale


def test_grasp_near_center_keeps_the_midpoint_near_the_centroid(phone):
    # the policy's own search: the spread starts (grasp_near_center's docstring)
    anywhere = synthesize(phone, mu=MU, quality_tolerance=0.05, starts=DEFAULT_STARTS)
    assert _midpoint_offset(anywhere, phone) > 0.5  # the best grasp is off-centre here
    near = grasp_near_center(phone, mu=MU, center=0.5)
    assert near.force_closure
    assert _midpoint_offset(near, phone) <= 0.5 + 1e-9
    plain = grasp_near_center(phone, mu=MU, center=0.0)  # no preference: the best anywhere
    np.testing.assert_allclose(plain.fractions, anywhere.fractions, atol=1e-12)


def test_grasp_near_center_falls_back_to_the_best_grasp_anywhere(phone):
    # no grasp within this opening: the near-centre search fails, the fallback answers
    fallback = grasp_near_center(phone, mu=MU, max_opening=0.05 * phone.scale)
    plain = synthesize(phone, mu=MU, max_opening=0.05 * phone.scale, quality_tolerance=0.05,
                       starts=DEFAULT_STARTS)
    assert not fallback.force_closure
    assert fallback.status == plain.status
    np.testing.assert_allclose(fallback.fractions, plain.fractions, atol=1e-12)
    assert "center" not in [c["name"] for c in fallback.constraints]
