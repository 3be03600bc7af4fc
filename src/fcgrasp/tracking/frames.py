"""A grasp tracked through a stream of images: each frame through the image pipeline, then the tracker.

:func:`track_frames` sends every frame through the image pipeline
(:func:`~fcgrasp.images.photo.segment_photo`, then
:func:`~fcgrasp.images.pipeline.contour_from_segmentation`: the two halves of
:func:`fcgrasp.images.pipeline.contour_from_array`, the pipeline of ``fcgrasp
synth`` and ``eval``, so a frame segmented whole gives the same object and the
same contour as the same picture given to ``synth``) and then through
:class:`~fcgrasp.tracking.Tracker`. A frame that fails (no object, an
unreadable file) is a :class:`FrameResult` with its ``error``, and the tracker
goes on with the next one. Frames come from :func:`fcgrasp.io.frames.open_frames`
or any iterable of arrays.

**Following the object.** A frame need not be segmented from scratch when
an earlier frame's object says where it is: frame ``k`` is searched only in a
region (:func:`search_region`) around the object of frame ``k -``
:data:`FOLLOW_STRIDE` (two frames back, so that two followed segmentations run
side by side), its box grown by :data:`FOLLOW_MARGIN` pixels, by
:data:`FOLLOW_MOTION` times the largest move of the box's sides over the
stride before it (the motion of two frames, so the margin is two frames'),
and, for a photo, by :data:`FOLLOW_CONTEXT` of the box's size (the colour cue
fits the paper's shading around the object). The region's result is kept only
when (:func:`kept_in_region`) the object lies :data:`FOLLOW_GUARD` pixels or
more inside every side of the region that is not the image's (else it may go on
outside), its area changed by less than :data:`FOLLOW_AREA`, and its centroid
moved by less than the region's margin. Otherwise -- on the first
:data:`FOLLOW_STRIDE` frames, after a bad frame (for the frame a stride later),
and where the region would be the whole image -- the whole frame is segmented,
as ``fcgrasp synth`` segments it. Whether a frame is a silhouette or a photo is
decided on the whole frame and kept for the regions. Each frame's region
depends only on the frames ``k - 2, k - 4, ...`` before it, never on timing:
the frames make :data:`FOLLOW_STRIDE` interleaved chains, each run in order by
its own thread (segmentation, outline and contour fit of a frame in one task),
the chains side by side and beside the tracker's thread; the results do not
depend on the threads.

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

from ..checks import boolean, instance, integer
from ..closure.problem import DEFAULT_TARGET_QUALITY
from ..images.photo import segment_photo
from ..images.pipeline import contour_from_segmentation
from ..synthesis.holes import with_holes
from .holes import frame_shape
from .tracker import Tracker, check_tracker_options

__all__ = ["FrameResult", "track_frames", "search_region", "kept_in_region", "Followed",
           "DEFAULT_WORKERS", "FRAME_NODES", "FOLLOW_STRIDE", "FOLLOW_MARGIN", "FOLLOW_MOTION",
           "FOLLOW_CONTEXT", "FOLLOW_GUARD", "FOLLOW_AREA"]

#: Threads of the image pipeline in :func:`track_frames`.
DEFAULT_WORKERS = 2
#: Arc-length table of the per-frame contours: 512 intervals are accurate to
#: 5e-8 of the perimeter (far below a pixel) and 4x cheaper than the default.
FRAME_NODES = 512

#: Frame k is searched around the object of frame k - FOLLOW_STRIDE: the frames make this many
#: chains, segmented side by side (module docstring).
FOLLOW_STRIDE = 2
#: The search region of a frame: the object's box grown by this many pixels
#: (the seeded watershed's band and its window, :mod:`fcgrasp.images.refine`, twice) ...
FOLLOW_MARGIN = 8
#: ... and by this many times the largest move of a side of the box over the stride before
#: it (the object may speed up to twice its last motion) ...
FOLLOW_MOTION = 2.0
#: ... and, for a photo, by this fraction of the box's larger side: the colour cue needs the
#: paper around the object (at least a fifth of the region, :mod:`fcgrasp.images.colour`; an
#: object that fills its box leaves it 1 - 1/1.2^2 = 30%).
FOLLOW_CONTEXT = 0.1
#: A region's object must lie this many pixels inside every side of the region that is not
#: the image's; nearer, it may go on outside ...
FOLLOW_GUARD = 4
#: ... and its area must differ from that frame's (a stride before) by less than this fraction.
FOLLOW_AREA = 0.3


@dataclass(frozen=True)
class Followed:
    """What one frame's object says about where to search the frame a stride later.

    Attributes
    ----------
    box : tuple of int
        ``(x0, y0, x1, y1)``, end exclusive, of the object's mask.
    area : int
        Pixels of the mask.
    centroid : ndarray of shape (2,)
        ``(x, y)`` of the mask's pixels.
    motion : float
        Largest move of a side of ``box`` since the frame a stride before
        (:data:`FOLLOW_STRIDE`), pixels (0 when that frame had no object).
    silhouette : bool
        The frames are silhouettes (else photos), as the whole frame said.
    """

    box: tuple
    area: int
    centroid: np.ndarray
    motion: float
    silhouette: bool

    @classmethod
    def of(cls, traced, before=None):
        """The :class:`Followed` of a :class:`~fcgrasp.images.photo.Segmentation` (or anything
        with its ``mask`` and ``method``).

        ``before`` is the frame's a stride before (for the motion), or ``None``. The mask is
        read within the segmentation's box of the object (``box``) if it has one, else
        within its searched region (``frame``), where its object lies.
        """
        rows_, cols_ = traced.mask.shape
        x0, y0, x1, y1 = (getattr(traced, "box", None) or getattr(traced, "frame", None)
                          or (0, 0, 0, 0))
        if not (0 <= x0 < x1 <= cols_ and 0 <= y0 < y1 <= rows_):
            x0, y0, x1, y1 = 0, 0, cols_, rows_
        mask = traced.mask[y0:y1, x0:x1]
        cols = np.nonzero(mask.any(axis=0))[0]
        rows = np.nonzero(mask.any(axis=1))[0]
        box = (int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1)
        yy, xx = np.nonzero(mask[box[1]:box[3], box[0]:box[2]])
        centroid = np.array([xx.mean() + box[0] + x0, yy.mean() + box[1] + y0])
        box = (box[0] + x0, box[1] + y0, box[2] + x0, box[3] + y0)
        motion = 0.0 if before is None else float(np.max(np.abs(np.subtract(box, before.box))))
        return cls(box=box, area=int(xx.size), centroid=centroid, motion=motion,
                   silhouette=traced.method == "silhouette")


def search_region(last: Followed, shape) -> tuple | None:
    """The region of frame k to search for the object ``last`` (frame k - 2's) describes.

    Parameters
    ----------
    last : Followed
    shape : (rows, cols)
        Of the frames.

    Returns
    -------
    (x0, y0, x1, y1) or None
        End exclusive, within the image (module docstring); ``None`` when it
        would be the whole image.
    """
    rows, cols = shape[:2]
    x0, y0, x1, y1 = last.box
    m = FOLLOW_MARGIN + FOLLOW_MOTION * last.motion
    if not last.silhouette:
        m += FOLLOW_CONTEXT * max(x1 - x0, y1 - y0)
    m = int(np.ceil(m))
    region = (max(0, x0 - m), max(0, y0 - m), min(cols, x1 + m), min(rows, y1 + m))
    return None if region == (0, 0, cols, rows) else region


def kept_in_region(now: Followed, last: Followed, region, shape) -> str | None:
    """Why a region's object cannot stand for the whole frame's, or ``None`` if it can.

    Parameters
    ----------
    now : Followed
        The object found in ``region``.
    last : Followed
        The frame's a stride before, from which ``region`` was drawn (:func:`search_region`).
    region : (x0, y0, x1, y1)
    shape : (rows, cols)

    Returns
    -------
    str or None
        The reason for segmenting the whole frame instead (module docstring).
    """
    rows, cols = shape[:2]
    rx0, ry0, rx1, ry1 = region
    x0, y0, x1, y1 = now.box
    g = FOLLOW_GUARD
    if ((rx0 > 0 and x0 - rx0 < g) or (ry0 > 0 and y0 - ry0 < g)
            or (rx1 < cols and rx1 - x1 < g) or (ry1 < rows and ry1 - y1 < g)):
        return "the object reaches the edge of the searched region"
    if abs(now.area - last.area) >= FOLLOW_AREA * last.area:
        return f"the area changed from {last.area} to {now.area} pixels"
    step = float(np.hypot(*(now.centroid - last.centroid)))
    reach = FOLLOW_MARGIN + FOLLOW_MOTION * last.motion
    if step >= reach:
        return f"the object moved {step:.1f} pixels (the region allowed {reach:.1f})"
    return None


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
        Why the frame could not be used (no object, unreadable, an outline too small for
        the run's harmonics).
    image_s : float
        Wall time of the image pipeline (segmentation, outline and contour fit), seconds.
    read_s : float
        Wall time spent reading (decoding) the frame, seconds.
    image : ndarray
        The decoded frame.
    searched : tuple of int or None
        ``(x0, y0, x1, y1)``: the region segmented (the whole frame, or the region
        around the object a stride before: module docstring); ``None`` for an
        unreadable frame.
    """

    index: int
    track: object
    error: str | None
    image_s: float
    read_s: float
    image: np.ndarray = field(repr=False, default=None)
    searched: tuple | None = None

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
        ``recovered``, ``iterations``, ``opening``, ``reason``; on an object with holes
        (``holes``) ``kind`` and, in each contact, ``curve`` and ``kind`` (as ``fcgrasp synth
        --holes``: :meth:`~fcgrasp.tracking.holes.ShapeTrackFrame.contacts`); for a bad frame
        ``status = "bad_frame"`` and ``error``.
        """
        if self.track is None:
            return {"frame": self.index, "status": "bad_frame", "force_closure": False,
                    "quality": None, "contacts": None, "elapsed_ms": 0.0,
                    "image_ms": 1e3 * self.image_s, "error": self.error}
        t = self.track
        kind = {"kind": t.kind} if hasattr(t, "kind") else {}  # on an object with holes
        return {"frame": self.index, "status": t.status, "force_closure": bool(t.force_closure),
                "quality": float(t.quality), **kind, "contacts": t.contacts(),
                "elapsed_ms": 1e3 * float(t.elapsed_s), "image_ms": 1e3 * self.image_s,
                "recovered": bool(t.recovered), "iterations": int(t.iterations),
                "opening": t.opening, "reason": t.reason}


def _segment_of(image, last=None, follow=True):
    """The segmentation of one frame, searching around ``last`` (a :class:`Followed`).

    Returns ``(Segmentation or None, error or None, seconds, searched region, Followed or
    None)``.
    """
    t0 = time.perf_counter()
    shape = np.shape(image)[:2]
    region = None if last is None or not follow else search_region(last, shape)
    seg = None
    if region is not None:
        try:
            seg = segment_photo(image, roi=region, silhouette=last.silhouette)
        except ValueError:  # nothing there: the whole frame decides
            seg = None
        if seg is not None:
            now = Followed.of(seg, last)
            if kept_in_region(now, last, region, shape) is not None:
                seg = None
    if seg is None:
        region = (0, 0, shape[1], shape[0])
        try:
            seg = segment_photo(image)
        except ValueError as exc:
            return None, str(exc), time.perf_counter() - t0, region, None
        now = Followed.of(seg, last)
    return seg, None, time.perf_counter() - t0, region, now


def _contour_of(segmented, harmonics, nodes, entry=None):
    """The contour of a frame's segmentation (:func:`_segment_of`'s result): ``(contour or
    None, error or None, seconds, searched region, Followed or None)``; with holes (their
    smallest width ``entry``), a :class:`~fcgrasp.geometry.shape.Shape`."""
    seg, error, seconds, region, now = segmented
    if seg is None:
        return None, error, seconds, region, now
    t0 = time.perf_counter()
    try:  # an outline the run's harmonics cannot fit (too few points): a bad frame
        traced = contour_from_segmentation(seg, harmonics=harmonics, nodes=nodes)
    except ValueError as exc:
        return None, str(exc), seconds + time.perf_counter() - t0, region, now
    contour = traced.contour if entry is None else frame_shape(traced, min_width=entry)
    return contour, None, seconds + time.perf_counter() - t0, region, now


def _prepare(image, previous, follow, harmonics, nodes, entry=None):
    """A frame's image stage: segmented around the object of ``previous`` (frame k -
    :data:`FOLLOW_STRIDE`'s stage, a ``Future`` or :class:`_Done`, or ``None``), then its
    contour; the tuple of :func:`_contour_of` and the harmonics decided so far (``None``
    while no frame up to this one has an object).

    ``harmonics`` is a number, or, while the harmonics are not known yet, a tuple of the
    stage of the frame before this one (empty for the first): the first frame with a
    contour chose them, and if none up to the one before has, this frame chooses
    (:func:`track_frames`). The segmentation does not wait for it, and each frame waits
    for one stage only: a long run of frames without an object costs no more per frame.
    """
    last = None if previous is None or not follow else _value(previous)[4]
    segmented = _segment_of(image, last, follow)
    if isinstance(harmonics, tuple):
        harmonics = _value(harmonics[0])[5] if harmonics else None
    out = _contour_of(segmented, harmonics, nodes, entry)
    return out + (harmonics if harmonics is not None or out[0] is None
                  else getattr(out[0], "outer", out[0]).harmonics,)


def _value(prepared):
    """The result of a frame's image stage, a ``Future`` or :class:`_Done`."""
    return prepared.result()


class _Done:
    """A finished result, with the interface of a ``Future``."""

    def __init__(self, value):
        self.value = value

    def result(self):
        return self.value

    def cancel(self):
        return False


def _hand_options(gripper, fingers, options) -> dict:
    """The tracker's keywords with the hand's: N point fingers, or a gripper's widest
    contact opening as a hard ``max_opening`` constraint."""
    options = dict(options)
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
    return options


def _gripper_start(contour, mu, gripper, rank, options):
    """The first grasp with a gripper: the one it can execute, as ``fcgrasp synth`` chooses it
    on an image (on a Shape, as ``synth --holes``: across a rim where that is narrower)."""
    from ..synthesis.choice import grasp_for_gripper

    hard = [c for c in options.get("constraints") or [] if c.name != "max_opening"]
    grasp = grasp_for_gripper(
        getattr(contour, "outer", contour), mu=mu, gripper=gripper, rank=rank,
        law=options.get("law"),
        target_quality=options.get("target_quality", DEFAULT_TARGET_QUALITY), constraints=hard)
    return grasp if not hasattr(contour, "holes") else with_holes(grasp, contour.holes,
                                                                   gripper=gripper)


def track_frames(frames, *, mu: float, harmonics: int | None = None, nodes: int = FRAME_NODES,
                 workers: int | None = None, gripper=None, rank: str = "lift",
                 fingers: int = 2, follow: bool = True, holes: bool = False, **options):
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
        CPUs); 1 runs everything in the calling thread. Following the object
        (``follow``), frame k's segmentation needs frame k - 2's: the frames
        make :data:`FOLLOW_STRIDE` chains, one thread each (more workers add
        none). The results do not depend on it.
    gripper : Gripper, optional
        The hand the grasp must fit: the first frame's grasp is the one it can
        execute (:func:`~fcgrasp.synthesis.choice.grasp_for_gripper`, as ``fcgrasp
        synth`` chooses it on an image), and its widest contact opening is a
        hard ``max_opening`` constraint through the frames.
    rank : {"lift", "quality"}
        With a gripper: how the first grasp is chosen.
    fingers : int
        Point fingers of the tracked grasp (``Tracker(..., fingers=N)``); a gripper is two.
    follow : bool
        Search each frame around the object of the frame a stride before,
        the whole frame only when it is not found there (module docstring);
        ``False``: every frame whole.
    holes : bool
        Each frame a Shape: the object and the holes its fingers can enter, as ``fcgrasp synth
        --holes`` finds them; the grasp may be across a rim or in a hole (``ShapeTracker``).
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
    options = _hand_options(gripper, fingers, options)
    check_tracker_options(mu=mu, holes=holes, **options)
    entry = None if not holes else 0.0 if gripper is None else gripper.width
    workers = (min(DEFAULT_WORKERS, os.cpu_count() or 1) if workers is None
               else integer(workers, "workers", low=1))
    follow = boolean(follow, "follow")
    tracker = None
    harmonics = [harmonics]  # None until the first frame with an object is fitted

    def finish(index, image, error, read_s, prepared):
        nonlocal tracker
        contour, image_s, searched = None, 0.0, None
        if error is None:
            contour, error, image_s, searched = _value(prepared)[:4]
        if error is not None:
            return FrameResult(index, None, error, image_s, read_s, image, searched)
        if harmonics[0] is None:  # the first frame with an object chose them
            harmonics[0] = getattr(contour, "outer", contour).harmonics
            choosers.clear()
        if tracker is None:
            first = dict(options)
            if gripper is not None:
                first["start"] = _gripper_start(contour, mu, gripper, rank, first)
            tracker = Tracker(contour, mu=mu, **{"history": 1, **first})
            frame = tracker.frame
        else:
            frame = tracker.update(contour)
        return FrameResult(index, frame, None, image_s, read_s, image, searched)

    # following, frame k is searched around frame k - FOLLOW_STRIDE's object: the frames
    # make FOLLOW_STRIDE chains, each run in order by its own thread (a chain's frames go to
    # one single-thread pool), the chains side by side; every frame's segmentation and fit
    # are one task. Not following, one pool of `workers` threads.
    pools = []
    if workers > 1:
        pools = ([ThreadPoolExecutor(1, thread_name_prefix=f"fcgrasp-chain{c}")
                  for c in range(FOLLOW_STRIDE)] if follow
                 else [ThreadPoolExecutor(workers, thread_name_prefix="fcgrasp-frames")])
    # frames read ahead: the workers kept busy, the memory bounded; none without workers
    ahead = 0 if not pools else 2 * FOLLOW_STRIDE if follow else 2 * (workers - 1)
    choosers = []  # the stage of the last frame read before the harmonics were known
    pending = collections.deque()
    # the image stages of the last FOLLOW_STRIDE frames (None: a bad frame), oldest first
    stages = collections.deque([None] * FOLLOW_STRIDE, maxlen=FOLLOW_STRIDE)
    stream = iter(frames)
    index = -1
    position = 0  # of the frame in the stream: its chain is position % FOLLOW_STRIDE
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
            if error is None:
                # the first frame with an object chooses the harmonics for all (a per-frame
                # choice follows the pixel noise and jumps between frames of the same object);
                # until it is known, a frame's fit waits for the frames before it, its
                # segmentation does not
                chosen = (harmonics[0] if harmonics[0] is not None
                          else tuple(choosers[-1:]))
                if pools:
                    pool = pools[position % FOLLOW_STRIDE] if follow else pools[0]
                    prepared = pool.submit(_prepare, image, stages[0], follow, chosen, nodes,
                                           entry)
                else:
                    prepared = _Done(_prepare(image, stages[0], follow, chosen, nodes, entry))
                if harmonics[0] is None:
                    choosers[:] = [prepared]   # the next frame waits for this one
            stages.append(prepared)
            position += 1
            pending.append((index, image, error, read_s, prepared))
            if len(pending) > ahead:
                yield finish(*pending.popleft())
        while pending:
            yield finish(*pending.popleft())
    finally:
        for pool in pools:
            pool.shutdown(wait=True, cancel_futures=True)
