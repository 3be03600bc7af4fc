"""The grasp drawn into a frame's pixels (the frames of ``fcgrasp track --video``)."""

import numpy as np

from fcgrasp.tracking.frames import FrameResult, track_frames
from fcgrasp.io.frames import open_frames
from fcgrasp.io.video import VideoWriter
from fcgrasp.plots.raster import draw_overlay
from fcgrasp.shapes import ellipse
from fcgrasp.tracking import Tracker
from common import MU
from rendering import render_silhouette

SHAPE = (120, 160)


def _frames(n=8):
    return [render_silhouette(ellipse(40.0 - k, 25.0 + k, center=(80.0 + 2 * k, 60.0),
                                      angle=0.05 * k), SHAPE) for k in range(n)]


def test_gif_source_and_writer(tmp_path):
    frames = _frames(5)
    path = tmp_path / "clip.gif"
    with VideoWriter(path, fps=5) as w:
        for f in frames:
            w.write(f)
    src = open_frames(path)
    assert src.kind == "video" and src.count == 5
    read = [img for _, img, _ in src]
    assert len(read) == 5 and read[0].shape[:2] == SHAPE
    results = list(track_frames(src, mu=MU))
    assert all(r.ok and r.track.force_closure for r in results)
    out = draw_overlay(read[2], results[2])
    assert out.shape == SHAPE + (3,) and out.dtype == np.uint8
    p = np.rint(results[2].track.points).astype(int)
    assert np.any(out[p[0, 1], p[0, 0]] != read[2][p[0, 1], p[0, 0]][:3])  # a contact drawn
    border = draw_overlay(read[2], None)
    assert tuple(border[0, 0]) == (230, 40, 40)


def test_overlay_of_a_track_frame_and_float_images():
    c = ellipse(40.0, 25.0, center=(80.0, 60.0))
    frame = Tracker(c, mu=MU).frame
    img = render_silhouette(c, SHAPE).astype(float) / 255.0
    out = draw_overlay(img, frame)
    assert out.shape == SHAPE + (3,) and out.max() == 255
    rgba = np.dstack([np.repeat(render_silhouette(c, SHAPE)[..., None], 3, axis=2),
                      np.full(SHAPE, 255, np.uint8)])
    assert draw_overlay(rgba, FrameResult(0, frame, None, 0.0, 0.0)).shape == SHAPE + (3,)
    bad = draw_overlay(img, FrameResult(1, None, "no object", 0.0, 0.0))
    assert tuple(bad[0, 0]) == (230, 40, 40) and tuple(bad[60, 80]) == (255, 255, 255)


def test_overlay_of_a_grasp_on_an_object_with_holes_draws_the_hole():
    """A tracked rim grasp's frame: the hole's outline is drawn as well as the outer one."""
    from fcgrasp.geometry.shape import Shape

    outer = ellipse(45.0, 45.0, center=(80.0, 60.0))
    hole = ellipse(20.0, 20.0, center=(85.0, 60.0))
    frame = Tracker(Shape(outer, (hole,)), mu=MU).frame
    img = np.full(SHAPE, 255, np.uint8)
    out = draw_overlay(img, frame)
    # pixels on the hole's circle, away from the grasp's line and markers, are drawn
    angles = np.linspace(0.0, 2 * np.pi, 64, endpoint=False)
    ring = np.column_stack([85.0 + 20.0 * np.cos(angles), 60.0 + 20.0 * np.sin(angles)])
    far = np.min(np.linalg.norm(ring[:, None] - np.asarray(frame.points)[None], axis=2), axis=1) > 6
    px = np.rint(ring[far]).astype(int)
    drawn = np.any(out[px[:, 1], px[:, 0]] != 255, axis=1)
    assert drawn.mean() > 0.9
