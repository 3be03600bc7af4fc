"""Frames in: a video file, a folder of images or a glob, as one sequence of arrays.

:func:`open_frames` opens the input and checks what can be checked before any
work: that there are frames, that a video can be read, that every frame has
the same size. Iterating the :class:`FrameSource` decodes the frames: videos
through imageio's ffmpeg plugin (an animated GIF through pillow), image files
through :func:`fcgrasp.io.images.read_color_image`, the reader of every image
fcgrasp reads. Arrays keep the image's ``(row, col)`` layout; the flip to
``(x, y)`` is :mod:`fcgrasp.images`' (``docs/conventions.md``).
"""

from __future__ import annotations

import contextlib
import gc
import glob
import math
import os
import re
import warnings
from dataclasses import dataclass

import numpy as np

from .images import IMAGE_SUFFIXES, ImageReadError, read_color_image

__all__ = ["VIDEO_SUFFIXES", "FrameSource", "open_frames"]

#: Suffixes read as videos through ffmpeg.
VIDEO_SUFFIXES = (".mp4", ".m4v", ".mov", ".avi", ".mkv", ".webm", ".mpg", ".mpeg", ".wmv",
                  ".flv", ".ogv")

_GLOB_CHARS = re.compile(r"[*?\[]")


#: Threads of ffmpeg's decoder of a video's frames: one decodes a 640x480 H.264 frame in
#: 2 ms, several times faster than the pipeline after it uses the frames.
DECODE_THREADS = 1


def _natural_key(path: str):
    """Sort ``frame2.png`` before ``frame10.png``."""
    return [int(t) if t.isdigit() else t.lower() for t in re.split(r"(\d+)", path)]


def _first_line(exc: Exception) -> str:
    """``Type: first sentence`` of an exception's message, at most 160 characters.

    For the messages of third-party decoders, which can run over many lines.
    """
    text = str(exc).strip().splitlines()
    if not text:
        return type(exc).__name__
    line = text[0].split(". ")[0].rstrip(".")
    if len(line) > 160:
        line = line[:157] + "..."
    return f"{type(exc).__name__}: {line}"


@dataclass(frozen=True)
class FrameSource:
    """A sequence of frames: a video, or image files in order.

    Attributes
    ----------
    name : str
        The input as given.
    kind : str
        ``"video"`` (one file of several frames) or ``"images"``.
    paths : tuple of str
        The image files, in order (``kind == "images"``), or the video file.
    count : int or None
        Number of frames, if known (for a video: estimated from its duration).
    fps : float or None
        Frame rate of a video (of a GIF: from its first frame's duration).
    shape : tuple of int or None
        ``(rows, cols)`` of every frame, when known before reading.
    """

    name: str
    kind: str
    paths: tuple
    count: int | None = None
    fps: float | None = None
    shape: tuple | None = None

    def __iter__(self):
        """Yield ``(index, image, error)``: an image array and ``None``, or ``None`` and a message.

        Raises
        ------
        ValueError
            When a video cannot be read on, or a frame's size differs from
            the first frame's.
        """
        shape = self.shape
        for index, image, error in (self._video() if self.kind == "video" else self._images()):
            if image is not None:
                if shape is None:
                    shape = image.shape[:2]
                elif image.shape[:2] != shape:
                    raise ValueError(f"source: frames of changing size: frame {index} is "
                                     f"{image.shape[1]}x{image.shape[0]}, the first is "
                                     f"{shape[1]}x{shape[0]} (width x height)")
            yield index, image, error

    def _images(self):
        for index, path in enumerate(self.paths):
            try:
                image = read_color_image(path)
            except ImageReadError as exc:
                yield index, None, f"cannot read {os.path.basename(path)}: {exc.reason}"
                continue
            except ValueError as exc:  # not a 2-D image
                yield index, None, f"cannot use {os.path.basename(path)} ({exc})"
                continue
            yield index, image, None

    def _video(self):
        path = self.paths[0]
        if path.lower().endswith(".gif"):
            import imageio.v3 as iio

            frames = iio.imiter(path)
        else:
            frames = _mp4_frames(path)
        index = -1
        collecting = _young_garbage()  # ffmpeg's pipes, made from here on, collected at the end
        collecting.__enter__()
        try:
            while True:
                try:
                    with _quiet_pipes(collect=False):  # ffmpeg exits at the end
                        image = next(frames)
                except StopIteration:
                    break
                except Exception as exc:
                    raise ValueError(f"source: cannot read frame {index + 1} of {self.name!r} "
                                     f"({_first_line(exc)})") from None
                index += 1
                yield index, np.asarray(image), None
        finally:
            try:
                with _quiet_pipes(collect=False):
                    frames.close()
            finally:
                collecting.__exit__(None, None, None)
        if index < 0:
            raise ValueError(f"source: no frames in {self.name!r}")


def _mp4_frames(path):
    """The frames of a video through ffmpeg, as ``(rows, cols, 3)`` uint8 arrays.

    imageio-ffmpeg's raw frame generator, which imageio's ffmpeg reader wraps: the
    same bytes and the same arrays (a writable copy of each frame), without the
    reader's per-frame wrapping (a third of the reading time of a 640x480 frame). The
    decoder runs in one thread (:data:`DECODE_THREADS`): the same frames (H.264 decoding
    is exact whatever its threads), and on the two cores the frames' segmentation shares
    with it, a tenth less of ffmpeg's CPU a frame and none of its threads' waits.
    """
    import imageio_ffmpeg

    raw = imageio_ffmpeg.read_frames(path, pix_fmt="rgb24",
                                     input_params=["-threads", str(DECODE_THREADS)])
    try:
        cols, rows = next(raw)["size"]
        for data in raw:
            yield np.frombuffer(data, dtype=np.uint8).reshape(rows, cols, 3).copy()
    finally:
        raw.close()


def _open_video(path):
    """imageio's ffmpeg reader of ``path``; inside :func:`_quiet_pipes` (a broken file leaves
    the pipes of an ffmpeg that has exited)."""
    import imageio.v2 as iio2

    try:
        return iio2.get_reader(path, format="FFMPEG")
    except Exception as exc:
        message = f"source: cannot read video {path!r} ({_first_line(exc)})"
    raise ValueError(message)


@contextlib.contextmanager
def _quiet_pipes(*, collect: bool = True):
    """Collect the pipes of a finished ffmpeg without a ``ResourceWarning``.

    imageio-ffmpeg (0.4 to 0.8 at least) closes the pipes of an ffmpeg that is
    still running, not those of one that has already exited (at the end of a
    video, or on a broken file); they are closed when the reader is collected,
    which happens here (:func:`_young_garbage`: only what was made in the block).
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ResourceWarning)
        if not collect:
            yield
            return
        with _young_garbage():
            yield


@contextlib.contextmanager
def _young_garbage():
    """Collect, on leaving, the garbage made inside the block, and only that.

    A full collection of a process that has loaded the kernels scans every object
    it holds (150-200 ms, longer than reading a short video). Collections skip
    frozen objects (:func:`gc.freeze`): where the caller has frozen what it holds
    (the command line does after its start-up) a collection is all it takes, and
    the caller's freeze is kept. Where nothing is frozen, what the process held on
    entering is frozen until the collection is done, then unfrozen: nothing else
    was frozen to lose.
    """
    mine = gc.get_freeze_count() == 0
    if mine:
        gc.freeze()
    try:
        yield
    finally:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ResourceWarning)
            try:
                gc.collect()
            finally:
                if mine:
                    gc.unfreeze()


def _image_files(paths) -> list:
    return sorted((p for p in paths if os.path.isfile(p)
                   and os.path.splitext(p)[1].lower() in IMAGE_SUFFIXES), key=_natural_key)


def _common_shape(paths, name) -> tuple | None:
    """The size of every readable image of ``paths`` from the headers; error if they differ."""
    from PIL import Image

    first = None
    for path in paths:
        try:
            with Image.open(path) as im:
                size = im.size
        except Exception:  # an unreadable frame is reported when it is reached
            continue
        if first is None:
            first = (path, size)
        elif size != first[1]:
            raise ValueError(f"source: frames of changing size in {name!r}: "
                             f"{os.path.basename(first[0])} is {first[1][0]}x{first[1][1]}, "
                             f"{os.path.basename(path)} is {size[0]}x{size[1]} (width x height)")
    return None if first is None else (first[1][1], first[1][0])


def _gif_source(name: str) -> FrameSource:
    import imageio.v3 as iio

    try:
        props = iio.improps(name)
    except Exception as exc:
        raise ValueError(f"source: cannot read {name!r} ({_first_line(exc)})") from None
    count = props.n_images if props.is_batch else 1
    try:
        duration = float(iio.immeta(name, index=0).get("duration") or 0.0)  # ms
    except Exception:
        duration = 0.0
    return FrameSource(name, "video", (name,), count,
                       fps=1000.0 / duration if duration > 0 else None,
                       shape=tuple(props.shape[1:3] if props.is_batch else props.shape[:2]))


def _video_source(name: str) -> FrameSource:
    with _quiet_pipes():  # the probe's ffmpeg, made and collected in the block
        reader = _open_video(name)
        try:
            meta = reader.get_meta_data()
        finally:
            reader.close()
    fps = meta.get("fps")
    duration = meta.get("duration")
    count = meta.get("nframes")
    if not isinstance(count, int):
        count = (int(round(fps * duration)) if fps and duration
                 and math.isfinite(fps * duration) else None)
    size = meta.get("size")
    return FrameSource(name, "video", (name,), count, fps=float(fps) if fps else None,
                       shape=None if size is None else (int(size[1]), int(size[0])))


def open_frames(source) -> FrameSource:
    """Open a video file, a folder of frames or a glob of image files.

    Parameters
    ----------
    source : str or path-like
        A video (``.mp4``, ``.avi``, ``.mov``, ... through ffmpeg; an animated
        ``.gif``), a single image, a folder (its image files in natural order:
        ``2.png`` before ``10.png``) or a glob pattern such as ``"frames/*.png"``.

    Returns
    -------
    FrameSource

    Raises
    ------
    ValueError
        No such file or folder, a folder or glob without images, an unreadable
        video, or images of different sizes.
    """
    name = os.fspath(source)
    if os.path.isdir(name):
        paths = _image_files(os.path.join(name, p) for p in os.listdir(name))
        if not paths:
            raise ValueError(f"source: no images ({', '.join(s[1:] for s in IMAGE_SUFFIXES)}) "
                             f"in the folder {name!r}")
        return FrameSource(name, "images", tuple(paths), len(paths),
                           shape=_common_shape(paths, name))
    if os.path.isfile(name):
        suffix = os.path.splitext(name)[1].lower()
        if suffix == ".gif":
            return _gif_source(name)
        if suffix in VIDEO_SUFFIXES:
            return _video_source(name)
        if suffix in IMAGE_SUFFIXES:
            return FrameSource(name, "images", (name,), 1)
        raise ValueError(f"source: unsupported file type {suffix or name!r}, expected a video "
                         f"({', '.join(VIDEO_SUFFIXES + ('.gif',))}), a folder of frames or a "
                         "glob")
    if _GLOB_CHARS.search(name):
        paths = _image_files(glob.glob(name))
        if not paths:
            raise ValueError(f"source: the pattern {name!r} matches no image files")
        return FrameSource(name, "images", tuple(paths), len(paths),
                           shape=_common_shape(paths, name))
    raise ValueError(f"source: no such file or folder {name!r}")
