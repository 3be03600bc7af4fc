"""Videos out: one writer for ``fcgrasp track --video`` and ``fcgrasp reach --animation``.

:class:`VideoWriter` writes frames to an MP4 (ffmpeg, H.264) or an animated
GIF, whole: to a temporary file beside the target, renamed onto it when the
writer closes without an error (:func:`fcgrasp.io.atomic.atomic_path`).
"""

from __future__ import annotations

import os
import sys

import numpy as np

from ..checks import in_range, one_of, positive
from .atomic import atomic_path

__all__ = ["OUTPUT_VIDEO_SUFFIXES", "VideoWriter", "rgb_frame"]

#: Suffixes :class:`VideoWriter` writes.
OUTPUT_VIDEO_SUFFIXES = (".mp4", ".gif")

#: x264's speed preset for MP4s: ``superfast`` encodes the 640x480 overlays of ``fcgrasp
#: track`` on a photo-like video in 6.5 ms of ffmpeg's CPU a frame, against 10.6-15 for
#: ``veryfast`` (and three times that for the default ``medium``), into a file twice as large
#: at the same constant quality (400 kB for 60 frames); the encoder shares the two cores
#: with the tracking (``benchmarks/bench_tracking.py``).
X264_PRESET = "superfast"
#: x264's presets, fastest first.
X264_PRESETS = ("ultrafast", "superfast", "veryfast", "faster", "fast", "medium", "slow",
                "slower", "veryslow")


def rgb_frame(image) -> np.ndarray:
    """An image as a C-contiguous ``(rows, cols, 3)`` uint8 frame.

    Gray images are repeated over the channels, alpha is dropped; other types
    are scaled: floats in ``[0, 1]`` by 255, values outside ``[0, 255]`` from
    their range to ``[0, 255]``.
    """
    img = np.asarray(image)
    if img.ndim == 3 and img.shape[2] == 4:
        img = img[..., :3]
    elif img.ndim == 3 and img.shape[2] == 1:
        img = img[..., 0]
    if img.dtype != np.uint8:
        f = img.astype(float)
        lo, hi = float(f.min()), float(f.max())
        if img.dtype.kind == "f" and lo >= 0.0 and hi <= 1.0:
            f = f * 255.0
        elif hi > 255.0 or lo < 0.0:
            f = (f - lo) * (255.0 / (hi - lo)) if hi > lo else np.zeros_like(f)
        img = np.clip(np.rint(f), 0, 255).astype(np.uint8)
    if img.ndim == 2:
        img = np.repeat(img[..., None], 3, axis=2)
    return np.ascontiguousarray(img)


class VideoWriter:
    """Write frames to an MP4 (ffmpeg, H.264, preset :data:`X264_PRESET`) or an animated GIF, whole.

    Use it as a context manager; the file appears only when the block ends
    without an error and at least one frame was written. A GIF keeps its
    frames in memory until it closes; prefer MP4 for long inputs.

    Parameters
    ----------
    path : str or path-like
        Ending in ``.mp4`` or ``.gif``.
    fps : float
        Frame rate.
    quality : float, optional
        MP4 only: ffmpeg's quality from 0 to 10 (imageio's scale; default 5).
    preset : str
        MP4 only: x264's speed preset (``ultrafast`` ... ``veryslow``); default
        :data:`X264_PRESET`.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> from fcgrasp.io.video import VideoWriter
    >>> path = os.path.join(tempfile.mkdtemp(), "clip.gif")
    >>> with VideoWriter(path, fps=5) as w:
    ...     for k in range(3):
    ...         w.write(np.full((16, 16), 80 * k, np.uint8))
    >>> w.frames
    3
    """

    def __init__(self, path, *, fps: float = 10.0, quality: float | None = None,
                 preset: str = X264_PRESET):
        path = os.fspath(path)
        suffix = os.path.splitext(path)[1].lower()
        if suffix not in OUTPUT_VIDEO_SUFFIXES:
            raise ValueError(f"path: unsupported file type {suffix or path!r}, expected one of "
                             f"{', '.join(OUTPUT_VIDEO_SUFFIXES)}")
        self.path = path
        self.fps = positive(fps, "fps")
        self.quality = None if quality is None else in_range(quality, "quality", 0, 10,
                                                              closed="both")
        self.preset = one_of(preset, "preset", X264_PRESETS, what="x264 preset")
        self._suffix = suffix
        self._ctx = None
        self._writer = None
        self._shape = None
        self.frames = 0

    def __enter__(self):
        self._ctx = atomic_path(self.path, suffix=self._suffix)
        tmp = self._ctx.__enter__()
        try:
            if self._suffix == ".gif":
                import imageio.v3 as iio

                self._writer = iio.imopen(tmp, "w", extension=".gif")
            else:
                import imageio.v2 as iio2

                extra = {} if self.quality is None else {"quality": self.quality}
                self._writer = iio2.get_writer(tmp, format="FFMPEG", fps=self.fps,
                                               codec="libx264", pixelformat="yuv420p",
                                               macro_block_size=1, ffmpeg_log_level="error",
                                               output_params=["-preset", self.preset], **extra)
        except BaseException:
            self._ctx.__exit__(*sys.exc_info())
            raise
        return self

    def write(self, frame) -> None:
        """Append one frame: ``(rows, cols, 3)`` uint8 (other forms go through :func:`rgb_frame`)."""
        img = rgb_frame(frame)
        if self._suffix == ".mp4" and (img.shape[0] % 2 or img.shape[1] % 2):
            # H.264 in yuv420p needs even sizes
            img = np.pad(img, ((0, img.shape[0] % 2), (0, img.shape[1] % 2), (0, 0)), mode="edge")
        if self._shape is None:
            self._shape = img.shape
        elif img.shape != self._shape:
            raise ValueError(f"frame: size {img.shape[1]}x{img.shape[0]}, the first was "
                             f"{self._shape[1]}x{self._shape[0]}")
        if self._suffix == ".gif":
            self._writer.write(img, duration=1000.0 / self.fps, loop=0)
        else:
            self._writer.append_data(img)
        self.frames += 1

    def __exit__(self, kind, value, tb):
        try:
            self._writer.close()
            if kind is None and self.frames == 0:
                raise ValueError("path: no frames to write")
        except BaseException:
            if kind is None:
                self._ctx.__exit__(*sys.exc_info())  # removes the temporary file
                raise
        return self._ctx.__exit__(kind, value, tb)
