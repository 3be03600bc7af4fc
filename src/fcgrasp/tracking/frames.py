"""A grasp tracked through a stream of images: each frame through the image pipeline, then the tracker.

:func:`track_frames` sends every frame through
:func:`fcgrasp.images.pipeline.contour_from_array` -- the pipeline of
``fcgrasp synth`` and ``eval``, so a frame gives the same object and the same
contour as the same picture given to ``synth`` -- and then through
:class:`~fcgrasp.tracking.Tracker`. A frame that fails (no object, an
unreadable file) is a :class:`FrameResult` with its ``error``, and the tracker
goes on with the next one. Frames come from :func:`fcgrasp.io.frames.open_frames`
or any iterable of arrays.

Everything is in the pixel coordinates of :mod:`fcgrasp.images`: ``x`` =
column, ``y`` = row (``docs/conventions.md``).
"""

from __future__ import annotations

import collections
import os
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from ..checks import instance, integer
from ..closure.contacts import Contacts
from ..closure.problem import DEFAULT_TARGET_QUALITY
from ..images.pipeline import contour_from_array
from .tracker import Tracker, check_tracker_options

__all__ = ["FrameResult", "track_frames", "DEFAULT_WORKERS", "FRAME_NODES"]

#: Threads of the image pipeline in :func:`track_frames`.
DEFAULT_WORKERS = 2
#: Arc-length table of the per-frame contours: 512 intervals are accurate to
#: 5e-8 of the perimeter (far below a pixel) and 4x cheaper than the default.
FRAME_NODES = 512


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
        Wall time of the image pipeline (segmentation, outline and contour fit), seconds.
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
        in ``fcgrasp synth``: :meth:`fcgrasp.closure.contacts.Contacts.to_json`),
        ``elapsed_ms`` (the tracker's control update) and ``image_ms``
        (segmentation, outline and contour fit); for a tracked frame also
        ``recovered``, ``iterations``, ``opening``, ``reason``; for a bad frame
        ``status = "bad_frame"`` and ``error``.
        """
        if self.track is None:
            return {"frame": self.index, "status": "bad_frame", "force_closure": False,
                    "quality": None, "contacts": None, "elapsed_ms": 0.0,
                    "image_ms": 1e3 * self.image_s, "error": self.error}
        t = self.track
        contacts = Contacts(s=t.s, points=t.points, normals=t.normals, theta=t.theta,
                            length=t.contour.length)
        return {"frame": self.index, "status": t.status, "force_closure": bool(t.force_closure),
                "quality": float(t.quality), "contacts": contacts.to_json(),
                "elapsed_ms": 1e3 * float(t.elapsed_s), "image_ms": 1e3 * self.image_s,
                "recovered": bool(t.recovered), "iterations": int(t.iterations),
                "opening": t.opening, "reason": t.reason}


def _contour_of(image, harmonics, nodes):
    """The image pipeline of one frame: ``(contour or None, error or None, seconds)``."""
    t0 = time.perf_counter()
    try:
        contour = contour_from_array(image, harmonics=harmonics, nodes=nodes).contour
    except ValueError as exc:
        return None, str(exc), time.perf_counter() - t0
    return contour, None, time.perf_counter() - t0


class _Done:
    """A finished result, with the interface of a ``Future``."""

    def __init__(self, value):
        self.value = value

    def result(self):
        return self.value

    def cancel(self):
        return False


def track_frames(frames, *, mu: float, harmonics: int | None = None, nodes: int = FRAME_NODES,
                 workers: int | None = None, gripper=None, rank: str = "lift",
                 fingers: int = 2, **options):
    """Track a grasp through a stream of images.

    Parameters
    ----------
    frames : FrameSource or iterable
        A :class:`~fcgrasp.io.frames.FrameSource`, or ``(index, image, error)``
        triples, or plain image arrays.
    mu : float
    harmonics : int, optional
        EFD harmonics of every frame's contour; by default chosen on the first
        frame with an object, against its outline's noise (as ``fcgrasp
        synth`` chooses them: :func:`~fcgrasp.images.pipeline.contour_from_array`),
        and kept.
    nodes : int
        Arc-length table intervals of the contours.
    workers : int, optional
        Threads for the image pipeline (segmentation, outline and contour
        fit), which releases the GIL in its heavy parts: frames ahead are
        prepared while the tracker, which must go in order, works on the
        current one. Default :data:`DEFAULT_WORKERS` (at most the number of
        CPUs); 1 runs everything in the calling thread. The results do not
        depend on it.
    gripper : Gripper, optional
        The hand the grasp must fit: the first frame's grasp is the one it can
        execute (:func:`~fcgrasp.synthesis.choice.grasp_for_gripper`, as ``fcgrasp
        synth`` chooses it on an image), and its widest contact opening is a
        hard ``max_opening`` constraint through the frames.
    rank : {"lift", "quality"}
        With a gripper: how the first grasp is chosen.
    fingers : int
        Point fingers of the tracked grasp (``Tracker(..., fingers=N)``); a gripper is two.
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
        the frame source.
    """
    if fingers != 2:
        if gripper is not None:
            raise ValueError(f"gripper: a gripper is a two-finger hand, not {fingers} fingers")
        options["fingers"] = fingers
    if gripper is not None:
        from ..closure.constraints import MaxOpening
        from ..gripper import Gripper

        instance(gripper, "gripper", Gripper)
        if options.get("start") is not None:
            raise ValueError("start: the gripper chooses the first grasp; give one or the other")
        if gripper.contact_opening is not None:
            options["constraints"] = list(options.get("constraints") or []) + [
                MaxOpening(gripper.contact_opening)]
    check_tracker_options(mu=mu, **options)
    workers = (min(DEFAULT_WORKERS, os.cpu_count() or 1) if workers is None
               else integer(workers, "workers", low=1))
    tracker = None

    def finish(index, image, error, read_s, prepared):
        nonlocal tracker
        contour, image_s = None, 0.0
        if error is None:
            contour, error, image_s = prepared.result() if workers > 1 else prepared
        if error is not None:
            return FrameResult(index, None, error, image_s, read_s, image)
        if tracker is None:
            first = dict(options)
            if gripper is not None:
                from ..synthesis.choice import grasp_for_gripper

                hard = [c for c in first.get("constraints") or [] if c.name != "max_opening"]
                first["start"] = grasp_for_gripper(
                    contour, mu=mu, gripper=gripper, rank=rank, law=first.get("law"),
                    target_quality=first.get("target_quality", DEFAULT_TARGET_QUALITY),
                    constraints=hard)
            tracker = Tracker(contour, mu=mu, **{"history": 1, **first})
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
                # choice follows the pixel noise and jumps between frames of the same object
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
