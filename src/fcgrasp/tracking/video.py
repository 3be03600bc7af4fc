"""Tracking through video: frames in, the image pipeline, the tracker, frames out.

* :func:`open_frames` opens a video file (through imageio's ffmpeg plugin; an
  animated GIF through pillow), a folder of frames or a glob, and checks what
  can be checked before any work: that there are frames, that a video can be
  read, that every frame has the same size.
* :func:`track_frames` sends each frame through :func:`fcgrasp.images.outline_from_array`
  and :meth:`fcgrasp.Contour.from_points`, then :class:`~fcgrasp.tracking.Tracker`;
  a frame that fails (no object, an unreadable file) is a :class:`FrameResult`
  with its ``error`` and the tracker goes on with the next one.
* :func:`draw_overlay` draws the outline and the contacts on a frame, and
  :class:`VideoWriter` writes frames whole (MP4 through ffmpeg, or GIF).
* :func:`render_silhouette` rasterises a contour into an anti-aliased frame, to
  make synthetic videos.

Image rows and columns become ``x = col``, ``y = row`` in
:mod:`fcgrasp.images`; everything here is in those pixel coordinates.
"""

from __future__ import annotations

import collections
import glob
import math
import os
import re
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from ..images import IMAGE_SUFFIXES, outline_from_array

__all__ = ["VIDEO_SUFFIXES", "FrameSource", "FrameResult", "open_frames", "track_frames",
           "draw_overlay", "VideoWriter", "Progress", "render_silhouette",
           "OUTPUT_VIDEO_SUFFIXES"]

#: Suffixes read as videos through ffmpeg.
VIDEO_SUFFIXES = (".mp4", ".m4v", ".mov", ".avi", ".mkv", ".webm", ".mpg", ".mpeg", ".wmv",
                  ".flv", ".ogv")
#: Threads of the image pipeline in :func:`track_frames`.
DEFAULT_WORKERS = 2
#: Suffixes :class:`VideoWriter` writes.
OUTPUT_VIDEO_SUFFIXES = (".mp4", ".gif")
#: Arc-length table of the per-frame contours: 512 intervals are accurate to
#: 5e-8 of the perimeter (far below a pixel) and 4x cheaper than the default.
FRAME_NODES = 512

_GLOB_CHARS = re.compile(r"[*?\[]")


def _natural_key(path: str):
    """Sort ``frame2.png`` before ``frame10.png``."""
    return [int(t) if t.isdigit() else t.lower() for t in re.split(r"(\d+)", path)]


def _first_line(exc: Exception) -> str:
    """``Type: first sentence`` of an exception's message, at most 160 characters."""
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
                    raise ValueError(f"INPUT: frames of changing size: frame {index} is "
                                     f"{image.shape[1]}x{image.shape[0]}, the first is "
                                     f"{shape[1]}x{shape[0]} (width x height)")
            yield index, image, error

    def _images(self):
        import imageio.v3 as iio

        for index, path in enumerate(self.paths):
            try:
                with open(path, "rb") as fh:
                    data = fh.read()
                image = np.asarray(iio.imread(data, index=0,
                                              extension=os.path.splitext(path)[1] or None))
            except Exception as exc:  # imageio and pillow raise many types
                yield index, None, f"cannot read {os.path.basename(path)} ({_first_line(exc)})"
                continue
            yield index, image, None

    def _video(self):
        path = self.paths[0]
        if path.lower().endswith(".gif"):
            import imageio.v3 as iio

            reader = None
            frames = iio.imiter(path)
        else:
            reader = _open_video(path)
            frames = iter(reader)
        index = -1
        try:
            while True:
                try:
                    image = next(frames)
                except StopIteration:
                    break
                except Exception as exc:
                    raise ValueError(f"INPUT: cannot read frame {index + 1} of {self.name!r} "
                                     f"({_first_line(exc)})") from None
                index += 1
                yield index, np.asarray(image), None
        finally:
            close = getattr(frames, "close", None)
            if close is not None:
                close()
            if reader is not None:
                reader.close()
        if index < 0:
            raise ValueError(f"INPUT: no frames in {self.name!r}")


def _open_video(path):
    import imageio.v2 as iio2

    try:
        return iio2.get_reader(path, format="FFMPEG")
    except Exception as exc:
        raise ValueError(f"INPUT: cannot read video {path!r} ({_first_line(exc)})") from None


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
            raise ValueError(f"INPUT: frames of changing size in {name!r}: "
                             f"{os.path.basename(first[0])} is {first[1][0]}x{first[1][1]}, "
                             f"{os.path.basename(path)} is {size[0]}x{size[1]} (width x height)")
    return None if first is None else (first[1][1], first[1][0])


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
            raise ValueError(f"INPUT: no images ({', '.join(s[1:] for s in IMAGE_SUFFIXES)}) "
                             f"in the folder {name!r}")
        return FrameSource(name, "images", tuple(paths), len(paths),
                           shape=_common_shape(paths, name))
    if os.path.isfile(name):
        suffix = os.path.splitext(name)[1].lower()
        if suffix == ".gif":
            import imageio.v3 as iio

            try:
                props = iio.improps(name)
            except Exception as exc:
                raise ValueError(f"INPUT: cannot read {name!r} ({_first_line(exc)})") from None
            count = props.n_images if props.is_batch else 1
            try:
                duration = float(iio.immeta(name, index=0).get("duration") or 0.0)  # ms
            except Exception:
                duration = 0.0
            return FrameSource(name, "video", (name,), count,
                               fps=1000.0 / duration if duration > 0 else None,
                               shape=tuple(props.shape[1:3] if props.is_batch else
                                           props.shape[:2]))
        if suffix in VIDEO_SUFFIXES:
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
        if suffix in IMAGE_SUFFIXES:
            return FrameSource(name, "images", (name,), 1)
        raise ValueError(f"INPUT: unsupported file type {suffix or name!r}, expected a video "
                         f"({', '.join(VIDEO_SUFFIXES + ('.gif',))}), a folder of frames or a "
                         "glob")
    if _GLOB_CHARS.search(name):
        paths = _image_files(glob.glob(name))
        if not paths:
            raise ValueError(f"INPUT: the pattern {name!r} matches no image files")
        return FrameSource(name, "images", tuple(paths), len(paths),
                           shape=_common_shape(paths, name))
    raise ValueError(f"INPUT: no such file or folder {name!r}")


@dataclass(frozen=True)
class FrameResult:
    """One input frame through the image pipeline and the tracker.

    Attributes
    ----------
    index : int
        Frame number in the input, from 0.
    track : TrackFrame or None
        The tracked grasp, or ``None`` for a bad frame.
    error : str or None
        Why the frame could not be used (no object, unreadable).
    image_s : float
        Wall time of the image pipeline (outline and contour fit), seconds.
    read_s : float
        Wall time spent reading (decoding) the frame, seconds.
    image : ndarray
        The decoded frame.
    """

    index: int
    track: object
    error: str | None
    image_s: float
    read_s: float
    image: np.ndarray = field(repr=False, default=None)

    @property
    def ok(self) -> bool:
        """bool: the frame was tracked."""
        return self.track is not None

    def to_dict(self) -> dict:
        """The JSON object of ``fcgrasp track --jsonl`` for this frame.

        ``frame``, ``status``, ``force_closure``, ``quality``, ``contacts`` (as
        in ``fcgrasp synth``), ``elapsed_ms`` (the tracker's control update)
        and ``image_ms`` (outline and contour fit); for a tracked frame also
        ``recovered``, ``iterations``, ``opening``, ``reason``; for a bad
        frame ``status = "bad_frame"`` and ``error``.
        """
        if self.track is None:
            return {"frame": self.index, "status": "bad_frame", "force_closure": False,
                    "quality": None, "contacts": None, "elapsed_ms": 0.0,
                    "image_ms": 1e3 * self.image_s, "error": self.error}
        t = self.track
        return {"frame": self.index, "status": t.status, "force_closure": bool(t.force_closure),
                "quality": float(t.quality), "contacts": t.contacts(),
                "elapsed_ms": 1e3 * float(t.elapsed_s), "image_ms": 1e3 * self.image_s,
                "recovered": bool(t.recovered), "iterations": int(t.iterations),
                "opening": t.opening, "reason": t.reason}


def _clean_error(exc: Exception) -> str:
    msg = str(exc)
    for prefix in ("path: ", "image: ", "xy: "):
        if msg.startswith(prefix):
            msg = msg[len(prefix):]
    return msg


def _contour_of(image, harmonics, nodes):
    """The image pipeline of one frame: ``(contour or None, error or None, seconds)``."""
    from ..geometry.contour import Contour

    t0 = time.perf_counter()
    try:
        outline = outline_from_array(image)
        contour = Contour.from_points(outline.points, harmonics=harmonics,
                                      tolerance=outline.tolerance, nodes=nodes)
    except ValueError as exc:
        return None, _clean_error(exc), time.perf_counter() - t0
    return contour, None, time.perf_counter() - t0


class _Done:
    """A finished result, with the interface of a ``Future``."""

    def __init__(self, value):
        self.value = value

    def result(self):
        return self.value

    def cancel(self):
        return False


def _check_workers(workers) -> int:
    if workers is None:
        return min(DEFAULT_WORKERS, os.cpu_count() or 1)
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise ValueError(f"workers: expected an integer >= 1, got {workers!r}")
    return int(workers)


def track_frames(frames, *, mu: float, harmonics: int | None = None, nodes: int = FRAME_NODES,
                 workers: int | None = None, **options):
    """Track a grasp through a stream of images.

    Parameters
    ----------
    frames : FrameSource or iterable
        A :class:`FrameSource`, or ``(index, image, error)`` triples, or plain
        image arrays.
    mu : float
    harmonics : int, optional
        EFD harmonics of every frame's contour; by default chosen on the first
        frame with an object (:meth:`~fcgrasp.Contour.from_points`) and kept.
    nodes : int
        Arc-length table intervals of the contours.
    workers : int, optional
        Threads for the image pipeline (outline and contour fit), which
        releases the GIL in its heavy parts: frames ahead are prepared while
        the tracker, which must go in order, works on the current one. Default
        :data:`DEFAULT_WORKERS` (at most the number of CPUs); 1 runs everything
        in the calling thread. The results do not depend on it.
    **options
        Keywords of :class:`~fcgrasp.tracking.Tracker`.

    Yields
    ------
    FrameResult
        One per frame, in order. The tracker starts on the first frame that
        has an object.

    Raises
    ------
    ValueError
        For invalid options (before any frame is read) and for the errors of
        :class:`FrameSource`.
    """
    from .tracker import Tracker, check_tracker_options

    check_tracker_options(mu=mu, **options)
    workers = _check_workers(workers)
    tracker = None

    def finish(index, image, error, read_s, prepared):
        nonlocal tracker
        contour, image_s = None, 0.0
        if error is None:
            contour, error, image_s = prepared.result() if workers > 1 else prepared
        if error is not None:
            return FrameResult(index, None, error, image_s, read_s, image)
        if tracker is None:
            tracker = Tracker(contour, mu=mu, **{"history": 1, **options})
            frame = tracker.frame
        else:
            frame = tracker.update(contour)
        return FrameResult(index, frame, None, image_s, read_s, image)

    pool = ThreadPoolExecutor(workers, thread_name_prefix="fcgrasp-frames") \
        if workers > 1 else None
    pending = collections.deque()
    stream = iter(frames)
    index = -1
    try:
        while True:
            t0 = time.perf_counter()
            try:
                item = next(stream)
            except StopIteration:
                break
            read_s = time.perf_counter() - t0
            if isinstance(item, tuple):
                index, image, error = item
            else:
                index, image, error = index + 1, item, None
            prepared = None
            if error is None and harmonics is None:
                # the first frame with an object chooses the harmonics for all: a per-frame
                # choice sits at the pixel-noise tolerance and jumps (8 <-> 128) between
                # frames of the same object
                done = _contour_of(image, None, nodes)
                if done[0] is not None:
                    harmonics = done[0].harmonics
                prepared = _Done(done) if pool else done
            elif error is None:
                prepared = (pool.submit(_contour_of, image, harmonics, nodes) if pool
                            else _contour_of(image, harmonics, nodes))
            pending.append((index, image, error, read_s, prepared))
            if len(pending) > 2 * (workers - 1):  # keep the workers busy, memory bounded
                yield finish(*pending.popleft())
        while pending:
            yield finish(*pending.popleft())
    finally:
        if pool is not None:
            for *_, prepared in pending:
                if prepared is not None:
                    prepared.cancel()
            pool.shutdown(wait=True)


# --------------------------------------------------------------- drawing
_GREEN = (40, 200, 60)
_RED = (230, 40, 40)
_YELLOW = (250, 200, 0)
_CONTACT = ((30, 120, 255), (255, 60, 60))
_OUTLINE = (0, 230, 230)


def _as_rgb(image) -> np.ndarray:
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


def _line(out, p, q, color):
    from skimage.draw import line

    shape = out.shape[:2]
    r, c = line(int(round(p[1])), int(round(p[0])), int(round(q[1])), int(round(q[0])))
    ok = (r >= 0) & (r < shape[0]) & (c >= 0) & (c < shape[1])
    out[r[ok], c[ok]] = color


def draw_overlay(image, result) -> np.ndarray:
    """A frame with the traced outline, the contacts and their normals drawn on it.

    Parameters
    ----------
    image : array_like of shape (rows, cols) or (rows, cols, 3|4)
    result : FrameResult or TrackFrame or None
        ``None`` or a bad frame: the frame gets a red border.

    Returns
    -------
    ndarray of uint8, shape (rows, cols, 3)
        The joining line of the contacts is green for a grasp, yellow on a
        re-synthesised frame, red without force closure.
    """
    from skimage.draw import disk, polygon_perimeter

    out = _as_rgb(image).copy()
    frame = result.track if isinstance(result, FrameResult) else result
    rows, cols = out.shape[:2]
    if frame is None:
        b = max(2, min(rows, cols) // 80)
        out[:b], out[-b:], out[:, :b], out[:, -b:] = _RED, _RED, _RED, _RED
        return out
    contour = frame.contour
    pts = contour.sample(int(min(4096, max(64, contour.length))))
    r, c = polygon_perimeter(pts[:, 1].round(), pts[:, 0].round(), shape=(rows, cols),
                             clip=False)
    ok = (r >= 0) & (r < rows) & (c >= 0) & (c < cols)
    out[r[ok], c[ok]] = _OUTLINE
    color = _YELLOW if frame.recovered else (_GREEN if frame.force_closure else _RED)
    _line(out, frame.points[0], frame.points[1], color)
    size = 0.25 * contour.scale
    radius = max(2.5, 0.01 * min(rows, cols))
    for p, n, col in zip(frame.points, frame.normals, _CONTACT):
        _line(out, p, p + size * n, col)
        rr, cc = disk((p[1], p[0]), radius, shape=(rows, cols))
        out[rr, cc] = col
    return out


class VideoWriter:
    """Write frames to an MP4 (ffmpeg, H.264) or an animated GIF, whole.

    The frames go to a temporary file beside ``path``, renamed onto it when
    the writer closes without an error (:func:`fcgrasp.io.atomic.atomic_path`).
    A GIF keeps its frames in memory until it closes; prefer MP4 for long
    inputs.

    Parameters
    ----------
    path : str or path-like
        Ending in ``.mp4`` or ``.gif``.
    fps : float
        Frame rate.
    """

    def __init__(self, path, *, fps: float = 10.0):
        path = os.fspath(path)
        suffix = os.path.splitext(path)[1].lower()
        if suffix not in OUTPUT_VIDEO_SUFFIXES:
            raise ValueError(f"video: unsupported output {suffix or path!r}, expected one of "
                             f"{', '.join(OUTPUT_VIDEO_SUFFIXES)}")
        if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
            raise ValueError(f"fps: expected a positive number, got {fps!r}")
        self.path = path
        self.fps = float(fps)
        self._suffix = suffix
        self._ctx = None
        self._writer = None
        self._shape = None
        self.frames = 0

    def __enter__(self):
        from ..io.atomic import atomic_path

        self._ctx = atomic_path(self.path, suffix=self._suffix)
        tmp = self._ctx.__enter__()
        try:
            if self._suffix == ".gif":
                import imageio.v3 as iio

                self._writer = iio.imopen(tmp, "w", extension=".gif")
            else:
                import imageio.v2 as iio2

                self._writer = iio2.get_writer(tmp, format="FFMPEG", fps=self.fps,
                                               codec="libx264", pixelformat="yuv420p",
                                               macro_block_size=1, ffmpeg_log_level="error")
        except BaseException:
            self._ctx.__exit__(*sys.exc_info())
            raise
        return self

    def write(self, frame) -> None:
        """Append one frame: ``(rows, cols, 3)`` uint8 (other forms are converted)."""
        img = _as_rgb(frame)
        if self._suffix == ".mp4":  # H.264 in yuv420p needs even sizes
            img = np.pad(img, ((0, img.shape[0] % 2), (0, img.shape[1] % 2), (0, 0)), mode="edge")
        if self._shape is None:
            self._shape = img.shape
        elif img.shape != self._shape:
            raise ValueError(f"video: frame of size {img.shape[1]}x{img.shape[0]}, the first was "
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
                raise ValueError("video: no frames to write")
        except BaseException:
            if kind is None:
                self._ctx.__exit__(*sys.exc_info())  # removes the temporary file
                raise
        return self._ctx.__exit__(kind, value, tb)


class Progress:
    """A one-line progress report on a stream (standard error by default).

    Redrawn at most every ``interval`` seconds with a carriage return;
    :meth:`close` ends the line. Disabled, it does nothing.

    Parameters
    ----------
    total : int or None
        Frames expected, if known.
    enabled : bool
    stream : file, optional
    interval : float
    """

    def __init__(self, total=None, *, enabled: bool = True, stream=None, interval: float = 0.2,
                 label: str = "track"):
        self.total = total
        self.enabled = enabled
        self.stream = sys.stderr if stream is None else stream
        self.interval = interval
        self.label = label
        self._start = time.perf_counter()
        self._last = -math.inf
        self._drawn = False
        self.count = 0

    def _text(self, now) -> str:
        rate = self.count / (now - self._start) if now > self._start else 0.0
        if self.total:
            width = 24
            frac = min(1.0, self.count / self.total)
            bar = "#" * int(round(width * frac)) + "-" * (width - int(round(width * frac)))
            return (f"{self.label} [{bar}] {self.count}/{self.total} frames "
                    f"{rate:.1f} fps")
        return f"{self.label} {self.count} frames {rate:.1f} fps"

    def update(self, n: int = 1) -> None:
        """Count ``n`` more frames; redraw if the interval has passed."""
        self.count += n
        if not self.enabled:
            return
        now = time.perf_counter()
        if now - self._last >= self.interval:
            self._last = now
            self.stream.write("\r" + self._text(now))
            self.stream.flush()
            self._drawn = True

    def close(self) -> None:
        """Draw the final count and end the line."""
        if self.enabled and (self._drawn or self.count):
            self.stream.write("\r" + self._text(time.perf_counter()) + "\n")
            self.stream.flush()


def _fill_polygon(x, y, rows: int, cols: int) -> np.ndarray:
    """Pixels whose centres ``(c, r)`` are inside the closed polygon ``x, y`` (even-odd
    rule, scanlines: O(rows * cols + vertices) where a point-in-polygon test per pixel
    would be O(rows * cols * vertices))."""
    x0, y0 = x, y
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    lo = np.ceil(np.minimum(y0, y1)).astype(np.int64)  # rows r with min <= r < max
    hi = np.ceil(np.maximum(y0, y1)).astype(np.int64)
    lo = np.clip(lo, 0, rows)
    hi = np.clip(hi, 0, rows)
    count = np.maximum(hi - lo, 0)
    edge = np.repeat(np.arange(x.size), count)
    r = lo[edge] + (np.arange(edge.size) - np.repeat(np.cumsum(count) - count, count))
    xr = x0[edge] + (r - y0[edge]) * (x1[edge] - x0[edge]) / (y1[edge] - y0[edge])
    order = np.lexsort((xr, r))
    r, xr = r[order], xr[order]
    start = np.clip(np.ceil(xr[0::2]), 0, cols).astype(np.int64)  # pairs on each row
    stop = np.clip(np.ceil(xr[1::2]), 0, cols).astype(np.int64)
    diff = np.zeros((rows, cols + 1), dtype=np.int32)
    np.add.at(diff, (r[0::2], start), 1)
    np.add.at(diff, (r[1::2], stop), -1)
    return np.cumsum(diff, axis=1)[:, :cols] > 0


def render_silhouette(contour, shape, *, supersample: int = 4, foreground=255,
                      background=0) -> np.ndarray:
    """Rasterise the region inside a contour into an anti-aliased gray frame.

    Parameters
    ----------
    contour : Contour
        In pixel coordinates, ``x`` = column, ``y`` = row.
    shape : (int, int)
        ``(rows, cols)`` of the frame.
    supersample : int
        Sub-pixels per pixel along each axis; a pixel's value is the fraction
        of its sub-pixel centres inside the contour (a polygon of the contour's
        points a quarter of a sub-pixel apart).
    foreground, background : int
        Gray levels inside and outside.

    Returns
    -------
    ndarray of uint8, shape (rows, cols)
    """
    rows, cols = (int(v) for v in shape)
    k = int(supersample)
    if k < 1 or rows < 3 or cols < 3:
        raise ValueError(f"shape, supersample: expected a frame of at least 3x3 and "
                         f"supersample >= 1, got {shape!r}, {supersample!r}")
    pts = contour.sample(int(min(200_000, max(256, 4 * k * contour.length))))
    # sub-pixel (R, C) has its centre at pixel coordinates ((R + 0.5) / k - 0.5, ...)
    fine = _fill_polygon((pts[:, 0] + 0.5) * k - 0.5, (pts[:, 1] + 0.5) * k - 0.5,
                         rows * k, cols * k)
    cover = fine.reshape(rows, k, cols, k).mean(axis=(1, 3))
    img = background + (foreground - background) * cover
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)
