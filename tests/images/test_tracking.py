"""The per-frame pipeline in process: frames through the image pipeline and the tracker."""

import math

import numpy as np
import pytest

from fcgrasp.images import contour_from_array, contour_from_image
from fcgrasp.tracking.frames import track_frames
from fcgrasp.io.frames import open_frames
from fcgrasp.io.inputs import load_input
from fcgrasp.shapes import ellipse
from common import ALPHA, MU, exact_theta
from rendering import render_photo, render_silhouette

SHAPE = (120, 160)


def _frames(n=8):
    return [render_silhouette(ellipse(40.0 - k, 25.0 + k, center=(80.0 + 2 * k, 60.0),
                                      angle=0.05 * k), SHAPE) for k in range(n)]


def test_render_silhouette_covers_the_exact_area():
    c = ellipse(40.0, 25.0, center=(80.0, 60.0), angle=0.3)
    img = render_silhouette(c, SHAPE, supersample=4)
    assert img.shape == SHAPE and img.dtype == np.uint8
    area = img.astype(float).sum() / 255.0
    assert area == pytest.approx(math.pi * 40.0 * 25.0, rel=2e-3)
    rows, cols = np.nonzero(img > 127)
    assert cols.mean() == pytest.approx(80.0, abs=0.05)  # x = column, y = row
    assert rows.mean() == pytest.approx(60.0, abs=0.05)


def test_track_frames_on_arrays_with_a_bad_frame():
    frames = _frames()
    frames[3] = np.zeros(SHAPE, np.uint8)  # no object
    results = list(track_frames(frames, mu=MU))
    assert [r.index for r in results] == list(range(8))
    bad = results[3]
    assert not bad.ok and bad.track is None and "no object" in bad.error
    assert bad.to_dict()["status"] == "bad_frame" and bad.to_dict()["contacts"] is None
    good = [r for r in results if r.ok]
    assert all(r.track.force_closure for r in good)
    assert [r.track.index for r in good] == list(range(7))  # the tracker skips the bad one
    assert all(r.image_s > 0 for r in results)
    doc = results[4].to_dict()
    assert {"frame", "status", "force_closure", "quality", "contacts", "elapsed_ms",
            "image_ms"} <= set(doc) and doc["frame"] == 4


def test_track_frames_starts_on_the_first_good_frame_and_checks_options():
    frames = _frames(4)
    frames[0] = np.full(SHAPE, 200, np.uint8)
    results = list(track_frames(frames, mu=MU, iterations_per_frame=2))
    assert not results[0].ok and all(r.ok for r in results[1:])
    assert results[1].track.status == "synthesized"
    with pytest.raises(ValueError, match="mu"):
        next(track_frames(frames, mu=0.0))
    with pytest.raises(ValueError, match="iterations_per_frame"):
        next(track_frames(frames, mu=MU, iterations_per_frame=-2))


def test_results_do_not_depend_on_the_workers():
    frames = _frames(6)
    frames[2] = np.zeros(SHAPE, np.uint8)
    one = list(track_frames(frames, mu=MU, workers=1))
    two = list(track_frames(frames, mu=MU, workers=2))
    assert [r.error for r in one] == [r.error for r in two]
    for a, b in zip(one, two):
        if a.ok:
            np.testing.assert_array_equal(a.track.points, b.track.points)
    with pytest.raises(ValueError, match="workers"):
        next(track_frames(frames, mu=MU, workers=0))
    stream = track_frames(frames, mu=MU, workers=2)
    next(stream)
    stream.close()  # stopping early shuts the pool down


def test_contacts_json_is_the_contacts_value():
    from fcgrasp.closure.contacts import CONTACT_KEYS

    r = next(track_frames(_frames(1), mu=MU))
    doc = r.to_dict()
    assert [set(c) for c in doc["contacts"]] == [set(CONTACT_KEYS)] * 2
    np.testing.assert_allclose([c["point"] for c in doc["contacts"]], r.track.points)
    np.testing.assert_allclose([c["fraction"] for c in doc["contacts"]],
                               r.track.s / r.track.contour.length)


@pytest.mark.parametrize("kind", ["silhouette", "photo"])
def test_a_frame_gives_synth_s_contour(tmp_path, kind):
    """One image pipeline: the same picture, read by synth's loader and by track's, is the
    same object with the same contour (coefficients equal)."""
    import imageio.v3 as iio

    c = ellipse(36.0, 21.0, center=(82.0, 58.0), angle=0.4)  # a tenth of the view
    img = (render_silhouette(c, SHAPE) if kind == "silhouette"
           else render_photo(c, SHAPE, colour=(150, 60, 50)))
    path = tmp_path / "frame.png"
    iio.imwrite(path, img)
    synth_contour, traced = load_input(path)  # what `fcgrasp synth` reads
    tracked = next(track_frames(open_frames(path), mu=MU))  # what `fcgrasp track` reads
    assert tracked.ok, tracked.error
    np.testing.assert_array_equal(tracked.track.contour.coefficients, synth_contour.coefficients)
    np.testing.assert_array_equal(tracked.track.contour.center, synth_contour.center)
    assert traced.method == ("silhouette" if kind == "silhouette" else "colour")
    np.testing.assert_array_equal(contour_from_image(path).contour.coefficients,
                                  contour_from_array(img).contour.coefficients)


def _paper_video(n):
    """An ellipse-like dark-blue object sliding and turning on textured paper."""
    out, truth = [], []
    for k in range(n):
        a, b, angle, cx = 34.0 - 0.5 * k, 20.0 + 0.4 * k, 0.35 + 0.06 * k, 72.0 + 2.0 * k
        c = ellipse(a, b, center=(cx, 60.0), angle=angle)
        out.append(render_photo(c, SHAPE, colour=(60, 50, 140), seed=k))
        truth.append((a, b, angle, np.array([cx, 60.0])))
    return out, truth


def test_a_photo_like_video_is_tracked_through_the_photo_segmentation():
    frames, truth = _paper_video(8)
    assert contour_from_array(frames[0]).method == "colour"  # not a silhouette
    results = list(track_frames(frames, mu=MU))
    assert all(r.ok and r.track.force_closure for r in results), [r.error for r in results]
    for r, (a, b, angle, centre) in zip(results, truth):
        # the grasp holds on the exact drawn ellipse of that frame
        rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
        local = (r.track.points - centre) @ rot
        t = np.arctan2(local[:, 1] / b, local[:, 0] / a)
        on = np.column_stack([a * np.cos(t), b * np.sin(t)])
        grad = on / [a * a, b * b]
        normals = (-grad / np.linalg.norm(grad, axis=1)[:, None]) @ rot.T
        assert np.linalg.norm(local - on, axis=1).max() < 1.5, r.index  # pixels
        assert exact_theta(on @ rot.T + centre, normals).max() <= ALPHA, r.index


def test_a_gripper_chooses_the_first_grasp_and_bounds_the_opening_through_the_frames():
    from fcgrasp.gripper import Gripper

    g = Gripper.parallel_jaw(max_opening=80.0, jaw=10.0, clearance=3.0)
    results = list(track_frames(_frames(6), mu=MU, gripper=g))
    assert all(r.ok and r.track.force_closure for r in results)
    first = results[0].track
    # across the ellipse's minor axis (2 b = 50 at frame 0; its major axis is 80 wide)
    assert np.linalg.norm(first.points[1] - first.points[0]) == pytest.approx(50.0, abs=1.5)
    for r in results:
        assert np.linalg.norm(r.track.points[1] - r.track.points[0]) <= g.contact_opening
    with pytest.raises(ValueError, match="gripper"):
        next(track_frames(_frames(2), mu=MU, gripper="cornell"))
    with pytest.raises(ValueError, match="start: the gripper chooses"):
        next(track_frames(_frames(2), mu=MU, gripper=g, start=(0.1, 0.6)))
