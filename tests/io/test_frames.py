"""Frame sources: folders, globs, GIFs and MP4s, with their errors."""

import gc
import warnings

import numpy as np
import pytest

from fcgrasp.io.frames import FrameSource, open_frames
from fcgrasp.io.video import VideoWriter
from fcgrasp.shapes import ellipse
from rendering import render_silhouette

SHAPE = (120, 160)


def _frames(n=8):
    return [render_silhouette(ellipse(40.0 - k, 25.0 + k, center=(80.0 + 2 * k, 60.0),
                                      angle=0.05 * k), SHAPE) for k in range(n)]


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


def test_library_errors_name_the_argument(tmp_path):
    for bad in (tmp_path / "nope", tmp_path):
        with pytest.raises(ValueError, match=r"^source: "):
            open_frames(bad)
    broken = tmp_path / "broken.mp4"
    broken.write_bytes(b"\x00\x01 not a video" * 40)
    with pytest.raises(ValueError, match=r"^source: cannot read video"):
        open_frames(broken)


def test_gif_source_reads_every_frame_and_its_rate(tmp_path):
    import imageio.v3 as iio

    frames = np.stack(_frames(4))
    iio.imwrite(tmp_path / "clip.gif", frames, duration=250, loop=0)  # 4 frames per second
    src = open_frames(tmp_path / "clip.gif")
    assert (src.kind, src.count, src.shape) == ("video", 4, SHAPE)
    assert src.fps == pytest.approx(4.0)
    read = np.stack([np.asarray(img)[..., 0] if np.ndim(img) == 3 else img
                     for _, img, _ in src])
    np.testing.assert_array_equal(read, frames)  # a gray GIF is lossless


def test_mp4_source(tmp_path):
    path = tmp_path / "clip.mp4"
    with VideoWriter(path, fps=12) as w:
        for f in _frames(6):
            w.write(f)
    src = open_frames(path)
    assert src.kind == "video" and src.fps == pytest.approx(12.0) and src.shape == SHAPE
    items = list(src)
    assert [i for i, _, _ in items] == list(range(6))
    assert all(img.shape == SHAPE + (3,) and err is None for _, img, err in items)


def test_single_image_and_changing_size_while_reading(tmp_path):
    import imageio.v3 as iio

    iio.imwrite(tmp_path / "one.png", _frames(1)[0])
    src = open_frames(tmp_path / "one.png")
    assert src.kind == "images" and src.count == 1
    assert list(src)[0][1].shape == SHAPE
    iio.imwrite(tmp_path / "a.png", _frames(1)[0])
    iio.imwrite(tmp_path / "b.png", np.zeros((50, 50), np.uint8))
    mixed = FrameSource("mixed", "images", (str(tmp_path / "a.png"), str(tmp_path / "b.png")))
    with pytest.raises(ValueError, match="source: frames of changing size"):
        list(mixed)


def test_mp4_frames_are_imageio_s_reader_s(tmp_path):
    """The raw ffmpeg frames are the same arrays as imageio's ffmpeg reader gives, writable."""
    import imageio.v2 as iio2

    path = tmp_path / "clip.mp4"
    with VideoWriter(path, fps=12) as w:
        for f in _frames(5):
            w.write(f)
    ours = [img for _, img, _ in open_frames(path)]
    # reading collected only its own garbage (ffmpeg's pipes, without a ResourceWarning:
    # the warnings are errors here) and left nothing frozen
    assert gc.get_freeze_count() == 0
    # a caller's own freeze (a process that freezes before forking) is kept
    held = [[i] for i in range(1000)]
    gc.freeze()
    try:
        frozen = gc.get_freeze_count()
        again = [img for _, img, _ in open_frames(path)]
        assert frozen > 1000 and gc.get_freeze_count() > 0.9 * frozen  # not unfrozen (0)
    finally:
        gc.unfreeze()
    assert len(again) == 5 and len(held) == 1000
    with warnings.catch_warnings():  # imageio-ffmpeg leaves an exited ffmpeg's pipes to gc
        warnings.simplefilter("ignore", ResourceWarning)
        reader = iio2.get_reader(path, format="FFMPEG")
        theirs = [np.array(img) for img in reader]
        reader.close()
        del reader
        gc.collect()
    assert len(ours) == len(theirs) == 5
    for a, b in zip(ours, theirs):
        assert a.dtype == np.uint8 and a.flags.writeable
        np.testing.assert_array_equal(a, b)
