"""The evaluations over a folder: Cornell-like photos and silhouettes the tests draw."""

import json
import math

import numpy as np
import pytest
from PIL import Image

from fcgrasp.evaluation import evaluate_cornell, evaluate_silhouettes
from fcgrasp.evaluation.datasets import bootstrap_interval
from fcgrasp.gripper import Gripper
from common import MU

ROWS, COLS = 120, 160
CENTER = np.array([80.0, 60.0])
A, B = 40.0, 14.0  # the drawn ellipse's semi-axes: the grasp closes across 2 B
LABEL_WIDTH, LABEL_JAW = 36.0, 20.0
#: A gripper for the drawn photos: its rectangle across the ellipse is 2 B + 2 * 4 = 36 long.
GRIPPER = Gripper.parallel_jaw(max_opening=60.0, jaw=LABEL_JAW, clearance=4.0)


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
    rep = evaluate_cornell(folder, mu=MU, gripper=GRIPPER, progress=False)
    names = [r.name for r in rep.images]
    assert names == ["pcd0000", "pcd0001", "pcd0002", "pcd0003"]
    good, off, missing, empty = rep.images
    assert good.correct and good.force_closure and good.error is None
    assert good.angle_deg < 5.0
    # aligned, concentric rectangles of equal jaw: IoU = shorter length / longer length,
    # the grasp's rectangle as long as the gripper's pre-grasp opening
    assert good.opening == pytest.approx(2 * B, abs=1.5)
    pre = good.opening + 2 * GRIPPER.clearance
    assert good.iou == pytest.approx(min(pre, LABEL_WIDTH) / max(pre, LABEL_WIDTH), abs=0.03)
    assert good.executable and good.lift_force == pytest.approx(1 / (2 * MU), rel=0.1)
    # the baseline across the short side of the mask's rectangle, at its centroid: right too
    assert good.baseline_correct and not off.baseline_correct
    assert off.force_closure and off.correct is False
    assert off.angle_deg > 80.0 and off.iou == 0.0
    assert missing.status == "error" and not missing.correct and "pcd0002cpos.txt" in missing.error
    assert empty.status == "error" and "no positive rectangle" in empty.error
    assert rep.success_rate == 0.25 and rep.force_closure_rate == 0.5
    assert rep.baseline_rate == 0.25
    assert rep.success_interval[0] <= 0.25 <= rep.success_interval[1]
    assert rep.difference_interval == (0.0, 0.0)  # the same photo right for both
    assert 0 < rep.median_ms <= rep.max_ms
    doc = json.loads(json.dumps(rep.to_dict()))
    assert doc["settings"]["mu"] == MU and doc["settings"]["gripper"]["max_opening"] == 60.0
    assert doc["settings"]["rank"] == "lift" and doc["baseline_rate"] == 0.25
    assert [im["correct"] for im in doc["images"]] == [True, False, False, False]


def test_cornell_reads_the_depth_image_only_with_use_depth(tmp_path):
    folder = _cornell(tmp_path / "cornell", [(0.3, [_label(0.3)])])
    (folder / "pcd0000d.tiff").write_bytes(b"not a tiff")
    with_depth = evaluate_cornell(folder, gripper=GRIPPER, progress=False)
    assert with_depth.images[0].status == "error" and "depth" in with_depth.images[0].error
    without = evaluate_cornell(folder, gripper=GRIPPER, use_depth=False, progress=False)
    assert without.images[0].correct and without.settings["use_depth"] is False


def test_cornell_writes_a_figure_per_photo_it_could_process(tmp_path):
    folder = _cornell(tmp_path / "cornell", [(0.3, [_label(0.3)]), (0.0, None)])
    figures = tmp_path / "figures" / "new"
    evaluate_cornell(folder, gripper=GRIPPER, figures=figures, progress=False)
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
    assert rep.settings == {"mu": 0.5, "holes": True}
    assert len(rep.to_dict()["images"]) == 3


def test_a_ring_silhouette_is_grasped_across_its_rim_by_fingertips_that_fit(tmp_path):
    from fcgrasp.gripper import Gripper

    folder = tmp_path / "rings"
    folder.mkdir()
    shape = (160, 160)
    yy, xx = np.mgrid[:shape[0], :shape[1]]
    r = np.hypot(xx - 80.0, yy - 80.0)
    Image.fromarray(255 * ((r <= 60) & (r >= 40)).astype(np.uint8)).save(folder / "ring.png")
    tips = Gripper.fingertips(radius=3.0, clearance=2.0)
    ring = evaluate_silhouettes(folder, mu=0.5, gripper=tips, progress=False).images[0]
    # across the rim (20 px), not across the ring (120 px)
    assert ring.kind == "rim" and ring.force_closure and ring.executable
    assert ring.opening == pytest.approx(20.0, abs=1.5)
    filled = evaluate_silhouettes(folder, mu=0.5, gripper=tips, holes=False,
                                  progress=False).images[0]
    assert filled.kind == "external" and filled.opening == pytest.approx(120.0, abs=1.5)
    # fingertips too wide to enter the hole side by side leave it to the outside grasp
    fat = Gripper.fingertips(radius=45.0, clearance=2.0)
    assert evaluate_silhouettes(folder, mu=0.5, gripper=fat, progress=False).images[0].kind \
        == "external"


def test_silhouette_folder_errors(tmp_path):
    with pytest.raises(ValueError, match="no such folder"):
        evaluate_silhouettes(tmp_path / "nowhere")
    (tmp_path / "notes.txt").write_text("x")
    with pytest.raises(ValueError, match=r"no silhouettes \(gif/png/bmp/tif\)"):
        evaluate_silhouettes(tmp_path)


def test_bootstrap_interval_brackets_the_mean_and_the_paired_difference():
    rng = np.random.default_rng(3)
    a = rng.random(200) < 0.7
    b = rng.random(200) < 0.5
    lo, hi = bootstrap_interval(a)
    assert lo < a.mean() < hi and hi - lo < 0.2
    # the normal approximation's half-width, 1.96 sqrt(p (1 - p) / n), within a fifth
    half = 1.96 * math.sqrt(a.mean() * (1 - a.mean()) / a.size)
    assert (hi - lo) / 2 == pytest.approx(half, rel=0.2)
    dlo, dhi = bootstrap_interval(a, paired=b)
    assert dlo < a.mean() - b.mean() < dhi
    assert bootstrap_interval(a) == bootstrap_interval(a)  # a fixed seed: the same report
    assert bootstrap_interval(a, paired=a) == (0.0, 0.0)
