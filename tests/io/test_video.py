"""The one video writer: whole files, its checks, MP4 and GIF."""

import numpy as np
import pytest

from fcgrasp.io.video import OUTPUT_VIDEO_SUFFIXES, VideoWriter, rgb_frame

SHAPE = (120, 160)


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


@pytest.mark.parametrize("suffix", OUTPUT_VIDEO_SUFFIXES)
def test_frames_written_and_counted(tmp_path, suffix):
    import imageio.v3 as iio

    path = tmp_path / f"clip{suffix}"
    with VideoWriter(path, fps=8, quality=7) as w:
        for k in range(4):
            w.write(np.full((31, 41), 60 * k, np.uint8))  # odd sizes are padded for MP4
    assert w.frames == 4 and path.exists()
    assert not list(tmp_path.glob(".fcgrasp-*"))
    if suffix == ".gif":
        assert iio.improps(path).n_images == 4
    else:
        import imageio_ffmpeg

        assert imageio_ffmpeg.count_frames_and_secs(str(path))[0] == 4
    with pytest.raises(ValueError, match="quality"):
        VideoWriter(path, quality=11)


def test_rgb_frame_forms():
    gray = np.arange(12, dtype=np.uint8).reshape(3, 4)
    out = rgb_frame(gray)
    assert out.shape == (3, 4, 3) and out.dtype == np.uint8 and out.flags.c_contiguous
    np.testing.assert_array_equal(out[..., 1], gray)
    assert rgb_frame(np.ones((3, 4))).max() == 255  # floats in [0, 1]
    assert rgb_frame(np.full((3, 4, 4), 9, np.uint8)).shape == (3, 4, 3)  # alpha dropped
    wide = rgb_frame(np.array([[0.0, 1000.0, 500.0]] * 3))
    assert wide.min() == 0 and wide.max() == 255  # scaled from its range


def test_docstring_examples():
    import doctest

    import fcgrasp.io.video

    result = doctest.testmod(fcgrasp.io.video)
    assert result.attempted > 0 and result.failed == 0
