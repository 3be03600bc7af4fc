"""Video helpers in process: frame sources, the pipeline on arrays, drawing, writing, progress."""

import io
import math

import numpy as np
import pytest

from fcgrasp.shapes import ellipse
from fcgrasp.tracking import Tracker
from fcgrasp.tracking.video import (FrameResult, Progress, VideoWriter, draw_overlay,
                                    open_frames, render_silhouette, track_frames)
from common import MU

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


def test_open_frames_errors(tmp_path):
    import imageio.v3 as iio

    with pytest.raises(ValueError, match="no such file"):
        open_frames(tmp_path / "nope")
    with pytest.raises(ValueError, match="no images"):
        open_frames(tmp_path)
    with pytest.raises(ValueError, match="unsupported"):
        (tmp_path / "x.csv").write_text("1,2\n")
        open_frames(tmp_path / "x.csv")
    with pytest.raises(ValueError, match="matches no image"):
        open_frames(str(tmp_path / "*.png"))
    frames = _frames(3)
    for k, f in enumerate(frames):
        iio.imwrite(tmp_path / f"frame{k * 5}.png", f)  # 0, 5, 10: natural order
    src = open_frames(tmp_path)
    assert src.count == 3 and src.shape == SHAPE
    assert [p.rsplit("/", 1)[-1] for p in src.paths] == ["frame0.png", "frame5.png",
                                                         "frame10.png"]
    (tmp_path / "frame7.png").write_bytes(b"broken")
    items = list(open_frames(str(tmp_path / "frame*.png")))
    assert [i for i, _, _ in items] == [0, 1, 2, 3]
    assert items[2][1] is None and "cannot read frame7.png" in items[2][2]
    iio.imwrite(tmp_path / "frame20.png", np.zeros((10, 10), np.uint8))
    with pytest.raises(ValueError, match="changing size"):
        open_frames(tmp_path)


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


def test_video_writer_is_atomic_and_checks(tmp_path):
    with pytest.raises(ValueError, match="unsupported"):
        VideoWriter(tmp_path / "x.avi")
    with pytest.raises(ValueError, match="fps"):
        VideoWriter(tmp_path / "x.gif", fps=0)
    target = tmp_path / "out.gif"
    with pytest.raises(RuntimeError):
        with VideoWriter(target) as w:
            w.write(np.zeros(SHAPE, np.uint8))
            raise RuntimeError("stop")
    assert not target.exists() and list(tmp_path.iterdir()) == []
    with pytest.raises(ValueError, match="no frames"):
        with VideoWriter(target):
            pass
    assert not target.exists()
    with pytest.raises(ValueError, match="size"):
        with VideoWriter(target) as w:
            w.write(np.zeros(SHAPE, np.uint8))
            w.write(np.zeros((10, 10), np.uint8))
    assert list(tmp_path.iterdir()) == []


def test_progress_line():
    stream = io.StringIO()
    p = Progress(10, stream=stream, interval=0.0)
    for _ in range(3):
        p.update()
    p.close()
    text = stream.getvalue()
    assert text.startswith("\r") and "3/10 frames" in text and text.endswith("\n")
    quiet = io.StringIO()
    q = Progress(None, enabled=False, stream=quiet)
    q.update()
    q.close()
    assert quiet.getvalue() == ""
    unknown = io.StringIO()
    u = Progress(None, stream=unknown, interval=0.0)
    u.update(4)
    u.close()
    assert "4 frames" in unknown.getvalue()


def test_overlay_of_a_track_frame_and_float_images():
    c = ellipse(40.0, 25.0, center=(80.0, 60.0))
    frame = Tracker(c, mu=MU).frame
    img = render_silhouette(c, SHAPE).astype(float) / 255.0
    out = draw_overlay(img, frame)
    assert out.shape == SHAPE + (3,) and out.max() == 255
    rgba = np.dstack([np.repeat(render_silhouette(c, SHAPE)[..., None], 3, axis=2),
                      np.full(SHAPE, 255, np.uint8)])
    assert draw_overlay(rgba, FrameResult(0, frame, None, 0.0, 0.0)).shape == SHAPE + (3,)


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
