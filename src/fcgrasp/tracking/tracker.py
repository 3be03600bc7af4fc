"""Tracking a force-closure grasp while the object moves and deforms (Section VI).

The paper's second claim: the control law that synthesises a grasp also keeps
it, "without any extra computational effort", while the contour moves and
deforms. Per frame the :class:`Tracker`

1. carries both contacts to the new contour by where they are in the world --
   the nearest point of the new contour (:mod:`fcgrasp.tracking.carry`) --
   not by their old arc lengths, which rotation and an arbitrary start point
   of a traced outline make meaningless;
2. runs ``iterations_per_frame`` iterations of the control law from there,
   under the same hard constraints as synthesis (eq. (10)-(21));
3. if the pair is then not a grasp (force closure, every hard constraint,
   contacts apart) it says so and, with ``recover``, re-synthesises from
   several starts (the tracked pair among them) so that the next frames are
   tracked from a grasp again.

Steps 1-2 are one compiled call (:func:`fcgrasp._kernels.track.track_step`): a
few microseconds a frame (``benchmarks/bench_tracking.py``). Conventions:
``docs/conventions.md``.
"""

from __future__ import annotations

import math
import time

import numpy as np

from .. import checks
from .._kernels.law import STATUS_NAMES, with_fields
from .._kernels.pair import is_grasp
from .._kernels.track import track_step, track_two_step
from ..closure.constraints import CONTOUR_FREE, build_constraints, kernel_arrays
from ..closure.problem import MIN_OPENING, Problem
from ..geometry.contour import Contour
from ..geometry.shape import Shape
from ..synthesis.holes import ShapeGrasp, with_holes
from ..synthesis.result import Grasp
from ..synthesis.synthesize import (DEFAULT_STARTS, DEFAULT_TARGET_QUALITY, check_start_fractions,
                                    spread_starts, synthesize)
from .base import FrameRecord, TrackFrame
from .carry import DEFAULT_CARRY_SAMPLES, check_samples
from .holes import (ShapeTrackFrame, as_shape, check_hole_constraints, curve_change,
                    nearest_curves, opening_mask)
from .multi import FingerTracker, check_finger_tracker_options

__all__ = ["Tracker", "ShapeTracker", "TrackFrame", "track", "check_tracker_options",
           "FRAME_STATUSES"]

#: What a frame's ``status`` can be.
FRAME_STATUSES = {
    "synthesized": "the first frame: a grasp synthesised on the first contour",
    "tracking": "force closure kept: the carried pair was a grasp and still is after control",
    "regained": "the carried pair was not a grasp; the frame's control iterations made it one",
    "resynthesized": "force closure lost and not regained within the frame's budget; "
                     "re-synthesised (recovered=True)",
    "lost": "no grasp at the end of the frame (recover=False, or re-synthesis found none)",
}

class Tracker(FrameRecord):
    """Keep a two-finger force-closure grasp on a moving, deforming contour.

    Parameters
    ----------
    contour : Contour
        The first frame's contour (frame 0).
    mu : float
        Coulomb friction coefficient, ``alpha = atan(mu)``.
    start : None, Grasp or (float, float)
        ``None``: synthesise a grasp on ``contour`` from ``starts`` spread
        starts. A :class:`~fcgrasp.Grasp` (on this or an earlier contour): its
        points are carried to ``contour`` and controlled like any frame.
        Fractions ``(f1, f2)`` of the perimeter: a single-start synthesis from
        there (then, if it finds no grasp and ``recover``, a multi-start one).
    iterations_per_frame : int
        Control iterations per frame (0: carry only). One is enough for the
        paper's Fig. 7 with the default law.
    law : str or law instance, optional
        As in :func:`fcgrasp.synthesize`; default Levenberg-Marquardt.
    target_quality : float
        A frame's control stops early once ``m >= target_quality``.
    max_opening, opening_goal, min_opening, prefer_center, prefer_flat, avoid, constraints
        The constraints of :func:`fcgrasp.synthesize` (Section V). Hard ones
        apply every frame; soft ones rank the grasps of a (re-)synthesis.
        ``avoid`` arcs are fractions of each frame's perimeter from its
        ``s = 0``, which is only meaningful when the contours share a start
        point (exact time-varying curves, not traced outlines).
    recover : bool
        Re-synthesise when a frame ends without a grasp.
    starts : int
        Spread starts of a (re-)synthesis (the tracked pair is added as one more).
    carry_samples : int
        Coarse samples of the nearest-point search (16, 32, 64, 128 or 256).
    history : int, optional
        Keep only the last ``history`` frames in :attr:`frames` (default: all).
    fingers : int
        2 (the default): this pair tracker. More: a
        :class:`~fcgrasp.tracking.multi.FingerTracker` of ``fingers`` point contacts and
        the Ferrari-Canny epsilon (its options: ``target_epsilon`` for ``target_quality``,
        the hard constraints only, ``start`` a ``FingerGrasp`` or ``fingers`` fractions).

    Examples
    --------
    >>> from fcgrasp.tracking import Tracker, fig7_motion
    >>> motion = fig7_motion()
    >>> tracker = Tracker(motion(0.0), mu=0.364, start=(0.1, 0.6))
    >>> for t in motion.times(50)[1:]:
    ...     frame = tracker.update(motion(t))
    >>> frame.index, bool(all(f.force_closure for f in tracker.frames))
    (49, True)

    Notes
    -----
    Frame ``k`` is ``frames[k]`` while the history is complete. Each frame's
    control starts afresh from the carried pair (the damping of the
    Levenberg-Marquardt law is not carried over), stops early at the target
    quality, and never runs more than ``iterations_per_frame`` iterations on
    the tracked pair.
    """

    def __new__(cls, contour=None, *, fingers: int = 2, **options):
        if isinstance(contour, Shape) and cls is Tracker:
            if not _pair(fingers):
                raise ValueError(f"fingers: a grasp on an object with holes has two fingers, "
                                 f"not {fingers!r}")
            return super().__new__(ShapeTracker)
        if _pair(fingers):
            return super().__new__(cls)
        checks.integer(fingers, "fingers", low=2)  # raises for a non-integer
        return FingerTracker(contour, fingers=fingers, **options)

    def __init__(self, contour, *, mu: float, start=None, iterations_per_frame: int = 1,
                 law=None, target_quality: float = DEFAULT_TARGET_QUALITY,
                 max_opening: float | None = None, opening_goal: float | None = None,
                 min_opening: float | None = None, prefer_center: bool = False,
                 prefer_flat: bool = False, avoid=None, constraints=None, recover: bool = True,
                 starts: int = DEFAULT_STARTS, carry_samples: int = DEFAULT_CARRY_SAMPLES,
                 history: int | None = None, fingers: int = 2):
        checks.instance(contour, "contour", Contour)
        o = _options(mu=mu, start=start, iterations_per_frame=iterations_per_frame, law=law,
                     target_quality=target_quality, max_opening=max_opening,
                     opening_goal=opening_goal, min_opening=min_opening,
                     prefer_center=prefer_center, prefer_flat=prefer_flat, avoid=avoid,
                     constraints=constraints, recover=recover, starts=starts,
                     carry_samples=carry_samples, history=history)
        self._problem = o["problem"]
        self._ipf = o["iterations_per_frame"]
        self._recover = o["recover"]
        self._starts = o["starts"]
        self._samples = o["carry_samples"]
        self._history = o["history"]
        self._hard = self._problem.hard
        self._per_frame_constraints = any(c.kind not in CONTOUR_FREE for c in self._hard)
        # the compiled problem of a frame: the frame's budget as its iteration cap
        self._kernel = self._problem.kernel(contour, max_iter=self._ipf)
        self._q = np.zeros((2, 2))
        self._frames: list[TrackFrame] = []
        self._count = 0
        self._first(contour, start)

    # ------------------------------------------------------------ properties
    @property
    def alpha(self) -> float:
        """float: half-angle of the friction cone, radians."""
        return self._problem.alpha

    @property
    def law(self):
        """The control law instance."""
        return self._problem.law

    @property
    def constraints(self) -> tuple:
        """tuple of Constraint: hard and soft, as in synthesis."""
        return self._problem.constraints

    # ------------------------------------------------------------- tracking
    def _step(self, contour, t0) -> TrackFrame:
        kp = self._kernel
        if self._per_frame_constraints:
            kp = self._kernel = with_fields(kp, cparam=kernel_arrays(self._hard, contour)[1])
        rows = np.empty((6, 2))
        # the fields of TrackStep, unpacked (naming them costs as much as the control step)
        (s1, s2, law_status, iterations, grasp, arrived, mask, _, theta_max, arrival_theta,
         opening, _) = track_step(self._q, contour.curve, kp, self._samples, rows)
        return self._decide(contour, t0, rows, s1, s2, law_status, iterations, grasp, arrived,
                            mask, theta_max, arrival_theta, opening)

    def _decide(self, contour, t0, rows, s1, s2, law_status, iterations, grasp, arrived, mask,
                theta_max, arrival_theta, opening) -> TrackFrame:
        """The frame from a control step's outcome (``rows`` as
        :func:`~fcgrasp._kernels.track.track_step` fills them): kept, regained, re-synthesised
        or lost."""
        rows.setflags(write=False)
        self._q = rows[1:3]
        problem = self._problem
        arrival_quality = problem.quality(arrival_theta)
        status = "tracking"
        reason = "force closure kept"
        if not grasp:
            why = self._why_not(mask, theta_max, opening / contour.scale)
            if self._recover:  # (``grasp`` stays the control step's test: False)
                found = self._resynthesize(contour, (s1, s2))
                if found.force_closure:
                    return self._from_grasp(
                        found, "resynthesized", True, t0, iterations=iterations,
                        arrival_quality=arrival_quality,
                        reason=f"force closure lost ({why}) after {iterations} iterations; "
                        f"re-synthesised {self._searched(found)}: m = {found.quality:.3f}")
                why += (f"; re-synthesis {self._searched(found)} found no grasp "
                        f"({found.status})")
            status = "lost"
            reason = f"no grasp after {iterations} iterations: {why}"
        elif not arrived:
            status = "regained"
            reason = (f"force closure lost on arrival (m = {arrival_quality:.3f}), regained in "
                      f"{iterations} iterations")
        return self._frame(self._count, rows[0], rows[1:3], rows[3:5], rows[5],
                           problem.quality(theta_max), bool(grasp), status, False,
                           time.perf_counter() - t0, contour, problem.mu, iterations,
                           arrival_quality, STATUS_NAMES[law_status], reason,
                           self._names(mask) if mask else ())

    #: The frame of a control step (its fields in order).
    _frame = TrackFrame

    @staticmethod
    def _searched(grasp) -> str:
        """Where a re-synthesis searched, for reasons."""
        return f"from {grasp.n_starts} starts"

    def _names(self, mask) -> tuple:
        m = int(mask)
        return tuple(c.name for i, c in enumerate(self._hard) if m >> i & 1)

    def _why_not(self, mask, theta_max, opening) -> str:
        if opening < MIN_OPENING:
            return "the contacts ran together"
        if mask != 0:
            return "violates " + ", ".join(self._names(mask))
        return self._problem.describe_theta(theta_max)

    # ------------------------------------------------------------ synthesis
    def _synthesize(self, contour, **start):
        p = self._problem
        return synthesize(contour, mu=p.mu, law=p.law, target_quality=p.target_quality,
                          constraints=list(p.constraints), **start)

    def _resynthesize(self, contour, s) -> Grasp:
        fractions = spread_starts(self._starts)
        tracked = np.mod(np.asarray(s) / contour.length, 1.0)
        gap = abs(tracked[0] - tracked[1])
        if min(gap, 1.0 - gap) > 1e-6 and np.all(tracked < 1.0):
            fractions = np.vstack([tracked, fractions])
        return self._synthesize(contour, starts=fractions)

    def _from_grasp(self, grasp: Grasp, status, recovered, t0, *, iterations=None,
                    arrival_quality=math.nan, reason=None) -> TrackFrame:
        self._q = grasp.points
        return TrackFrame(index=self._count, s=grasp.s, points=grasp.points,
                          normals=grasp.normals, theta=grasp.theta, quality=float(grasp.quality),
                          force_closure=bool(grasp.force_closure), status=status,
                          recovered=recovered, elapsed_s=time.perf_counter() - t0,
                          contour=grasp.contour, mu=self._problem.mu,
                          iterations=grasp.iterations if iterations is None else iterations,
                          arrival_quality=arrival_quality, control_status="synthesis",
                          reason=reason or grasp.reason, violated=tuple(grasp.violated))

    def _first(self, contour, start) -> None:
        t0 = time.perf_counter()
        if isinstance(start, Grasp):
            self._q = start.points
            self._append(self._step(contour, t0))
            return
        if start is None:
            grasp = self._synthesize(contour, starts=self._starts)
            status = "synthesized" if grasp.force_closure else "lost"
            self._append(self._from_grasp(grasp, status, False, t0))
            return
        grasp = self._synthesize(contour, start=start)
        if grasp.force_closure or not self._recover:
            status = "synthesized" if grasp.force_closure else "lost"
            self._append(self._from_grasp(grasp, status, False, t0))
            return
        first = grasp
        grasp = self._synthesize(contour, starts=np.vstack([np.asarray(start, dtype=float),
                                                            spread_starts(self._starts)]))
        if grasp.force_closure:
            reason = (f"no grasp from the start {tuple(map(float, start))} ({first.status}); "
                      f"re-synthesised from {grasp.n_starts} starts: m = {grasp.quality:.3f}")
            self._append(self._from_grasp(grasp, "resynthesized", True, t0, reason=reason))
        else:
            self._append(self._from_grasp(grasp, "lost", False, t0))

    def plot(self, **kwargs):
        """Draw the run like the paper's Fig. 7; see :func:`fcgrasp.plots.tracking.plot_track`."""
        from ..plots.tracking import plot_track

        return plot_track(self._frames, **kwargs)

    def __repr__(self) -> str:
        return (f"Tracker(mu={self.mu:g}, law={self.law.name!r}, "
                f"iterations_per_frame={self._ipf}, frames={self._count})")


class ShapeTracker(Tracker):
    """Keep a two-finger grasp on a moving object with holes: external, across a rim, or
    inside a hole (:mod:`fcgrasp.synthesis.holes`).

    ``Tracker(shape, ...)`` with a :class:`~fcgrasp.geometry.shape.Shape` is one; its
    options are :class:`Tracker`'s, and ``start`` may also be a
    :class:`~fcgrasp.synthesis.holes.ShapeGrasp`. Per frame (:meth:`update` takes a Shape,
    or a Contour: a shape without holes):

    1. each contact's curve is the new shape's curve nearest to its last position
       (:func:`~fcgrasp.tracking.holes.nearest_curves`); if its hole vanished
       (:func:`~fcgrasp.tracking.holes.curve_change`) the frame is re-synthesised
       (``recover``; the reason says why) or, without ``recover``, both contacts are
       carried to the outer contour as an external pair;
    2. an external grasp is tracked as :class:`Tracker` tracks it on the outer contour, an
       internal one as on its hole's contour taken for an object (its force and normals
       reversed, as synthesis finds it), a rim grasp by the two-curve law, each contact
       carried to and moving on its own curve
       (:func:`~fcgrasp._kernels.track.track_two_step`, eq. (9) per curve; damped
       Gauss-Newton, whatever ``law``);
    3. the grasp test is synthesis's: force closure, contacts apart, the hard opening
       constraints (the only hard ones that apply across curves:
       :func:`~fcgrasp.tracking.holes.check_hole_constraints`); a lost grasp is
       re-synthesised on the shape: the outer contour's grasp, or a rim or internal one
       where it needs a smaller opening (:func:`~fcgrasp.synthesis.holes.with_holes`).

    Frames are :class:`~fcgrasp.tracking.holes.ShapeTrackFrame`.

    Examples
    --------
    >>> from fcgrasp.geometry.shape import Shape
    >>> from fcgrasp.shapes import ellipse
    >>> ring = [Shape(ellipse(3.0, 3.0, center=(x, 0.0)), (ellipse(2.0, 2.0, center=(x, 0.0)),))
    ...         for x in (0.0, 0.1, 0.2)]
    >>> last = track(ring, mu=0.364)[-1]
    >>> last.kind, last.curves, bool(last.force_closure), round(last.opening, 6)
    ('rim', (0, 1), True, 1.0)
    """

    def __init__(self, shape, *, start=None, **options):
        self._shape = as_shape(shape)
        self._kind, self._curves, self._note = "external", (0, 0), ""
        self._start = start
        if isinstance(start, ShapeGrasp):
            start = None  # carried in _first
        super().__init__(self._shape.outer, start=start, **options)

    def update(self, shape):
        """Carry the grasp to the next frame's shape (or contour) and control it."""
        t0 = time.perf_counter()
        return self._append(self._step(as_shape(shape), t0))

    @property
    def kind(self) -> str:
        """str: the kind of the grasp being tracked."""
        return self._kind

    def _step(self, shape, t0):
        self._shape = shape
        kind = self._kind
        if kind != "external":
            near, _ = nearest_curves(shape, self._q, samples=self._samples)
            gone = curve_change(kind, self._curves, near)
            if gone is not None:
                return self._vanished(shape, gone, t0)
            self._curves = (0, int(near[1])) if kind == "rim" else (int(near[0]),) * 2
        if kind == "rim":
            return self._rim_step(shape, t0)
        return Tracker._step(self, shape.curves[self._curves[0]], t0)

    def _rim_step(self, shape, t0):
        a, b = shape.outer, shape.curves[self._curves[1]]
        p = self._problem
        min_d = p.min_distance(a)
        rows = np.empty((6, 2))
        s1, s2, status, it, theta_max, arrival, d, d0 = track_two_step(
            self._q, a.curve, b.curve, -1.0, p.alpha, p.target, self._ipf, min_d,
            self._samples, rows)
        mask, amask = opening_mask(self._hard, d), opening_mask(self._hard, d0)
        return self._decide(a, t0, rows, s1, s2, status, it,
                            is_grasp(theta_max, d, mask, p.alpha, min_d),
                            is_grasp(arrival, d0, amask, p.alpha, min_d), mask, theta_max,
                            arrival, d)

    def _vanished(self, shape, why, t0):
        if self._recover:
            grasp = self._on_shape(self._synthesize(shape.outer, starts=self._starts))
            found = "" if grasp.force_closure else " no grasp"
            return self._from_grasp(
                grasp, "resynthesized" if grasp.force_closure else "lost", grasp.force_closure,
                t0, iterations=0, reason=f"{why}; re-synthesised {self._searched(grasp)}:"
                f"{found} m = {grasp.quality:.3f}")
        self._kind, self._curves, self._note = "external", (0, 0), why
        return Tracker._step(self, shape.outer, t0)

    def _frame(self, index, s, points, normals, theta, *fields):
        kind, curves, shape = self._kind, self._curves, self._shape
        fields = list(fields)
        fields[5] = shape.outer                       # the frame's contour
        if self._note:
            fields[10] = f"{self._note}; {fields[10]}"  # the reason
            self._note = ""
        return ShapeTrackFrame(index, s, points, -normals if kind == "internal" else normals,
                               theta, *fields, kind=kind, curves=curves, shape=shape,
                               lengths=tuple(shape.curves[c].length for c in curves))

    def _searched(self, grasp) -> str:
        n = len(self._shape.holes)
        where = f"on the outer contour and its {n} hole{'s' * (n != 1)}"
        return where if isinstance(grasp, ShapeGrasp) else f"{where} (outer: " \
            f"{grasp.n_starts} starts)"

    def _on_shape(self, grasp):
        """The better of ``grasp`` (on the outer contour) and the shape's rim and internal
        grasps (:func:`~fcgrasp.synthesis.holes.with_holes`), within the hard openings."""
        widest = [c.d_max for c in self._hard if c.name == "max_opening"]
        inner = with_holes(grasp, self._shape.holes, max_opening=min(widest, default=None))
        if inner is not grasp and opening_mask(self._hard, inner.opening):
            return grasp  # a rim narrower than min_opening
        return inner

    def _resynthesize(self, contour, s):
        outer = self._shape.outer
        if self._kind == "external":
            return self._on_shape(Tracker._resynthesize(self, outer, s))
        return self._on_shape(self._synthesize(outer, starts=self._starts))

    def _from_grasp(self, grasp, status, recovered, t0, *, iterations=None,
                    arrival_quality=math.nan, reason=None):
        shape = self._shape
        if isinstance(grasp, ShapeGrasp):
            self._kind, self._curves = grasp.kind, tuple(grasp.curves)
        else:
            self._kind, self._curves = "external", (0, 0)
        self._q = grasp.points
        curves = self._curves
        return ShapeTrackFrame(
            self._count, grasp.s, grasp.points, grasp.normals, grasp.theta,
            float(grasp.quality), bool(grasp.force_closure), status, recovered,
            time.perf_counter() - t0, shape.outer, self._problem.mu,
            getattr(grasp, "iterations", 0) if iterations is None else iterations,
            arrival_quality, "synthesis", reason or grasp.reason,
            tuple(getattr(grasp, "violated", ())), kind=self._kind, curves=curves,
            shape=shape, lengths=tuple(shape.curves[c].length for c in curves))

    def _first(self, contour, start) -> None:
        check_hole_constraints(self._hard)
        t0 = time.perf_counter()
        start = self._start
        if isinstance(start, (Grasp, ShapeGrasp)):
            self._kind = getattr(start, "kind", "external")
            self._curves = tuple(getattr(start, "curves", (0, 0)))
            self._q = start.points
            self._append(self._step(self._shape, t0))
            return
        outer = self._shape.outer
        grasp = self._synthesize(outer, **({"starts": self._starts} if start is None
                                           else {"start": start}))
        if start is not None and not grasp.force_closure and self._recover:
            grasp = self._synthesize(outer, starts=np.vstack([np.asarray(start, dtype=float),
                                                              spread_starts(self._starts)]))
        grasp = self._on_shape(grasp)
        self._append(self._from_grasp(grasp, "synthesized" if grasp.force_closure else "lost",
                                      False, t0))

    def __repr__(self) -> str:
        return (f"ShapeTracker(mu={self.mu:g}, kind={self._kind!r}, "
                f"iterations_per_frame={self._ipf}, frames={self._count})")


def _pair(fingers) -> bool:
    """``fingers`` asks for the pair tracker (the integer 2)."""
    return isinstance(fingers, (int, np.integer)) and not isinstance(fingers, bool) \
        and fingers == 2


def _options(*, mu, start, iterations_per_frame, law, target_quality, recover, starts,
             carry_samples, history, **constraint_options) -> dict:
    """Validate the options of :class:`Tracker` (no contour needed) and build its problem."""
    if start is not None and not isinstance(start, Grasp):
        check_start_fractions(start, "start")
    ipf = checks.integer(iterations_per_frame, "iterations_per_frame", low=0)
    problem = Problem.build(mu=mu, law=law, target_quality=target_quality,
                            max_iter=max(ipf, 1),
                            constraints=build_constraints(**constraint_options))
    return {"problem": problem, "iterations_per_frame": ipf,
            "recover": checks.boolean(recover, "recover"),
            "starts": checks.integer(starts, "starts"),
            "carry_samples": check_samples(carry_samples),
            "history": None if history is None else checks.integer(history, "history")}


def check_tracker_options(*, mu: float, start=None, iterations_per_frame: int = 1, law=None,
                          target_quality: float = DEFAULT_TARGET_QUALITY, recover: bool = True,
                          starts: int = DEFAULT_STARTS,
                          carry_samples: int = DEFAULT_CARRY_SAMPLES, history=None,
                          fingers: int = 2, holes: bool = False, **constraint_options) -> None:
    """Raise the ``ValueError`` that :class:`Tracker` would raise for these options,
    without a contour, so that a stream can be refused before any of its frames is read
    (``holes``: of a :class:`ShapeTracker`, the frames being shapes)."""
    if checks.boolean(holes, "holes"):
        if not _pair(fingers):
            raise ValueError(f"fingers: a grasp on an object with holes has two fingers, "
                             f"not {fingers!r}")
        check_hole_constraints(_options(
            mu=mu, start=start, iterations_per_frame=iterations_per_frame, law=law,
            target_quality=target_quality, recover=recover, starts=starts,
            carry_samples=carry_samples, history=history,
            **constraint_options)["problem"].hard)
        return
    if not _pair(fingers):
        checks.integer(fingers, "fingers", low=2)
        given = {"start": start, "iterations_per_frame": iterations_per_frame, "law": law,
                 "recover": recover, "carry_samples": carry_samples, "history": history,
                 **constraint_options}
        if target_quality != DEFAULT_TARGET_QUALITY:
            given["target_quality"] = target_quality
        if starts != DEFAULT_STARTS:
            given["starts"] = starts
        check_finger_tracker_options(fingers=fingers, mu=mu, **given)
        return
    _options(mu=mu, start=start, iterations_per_frame=iterations_per_frame, law=law,
             target_quality=target_quality, recover=recover, starts=starts,
             carry_samples=carry_samples, history=history, **constraint_options)


def track(contours, *, mu: float, times=None, **options) -> list:
    """Track a force-closure grasp through a stream of contours.

    Parameters
    ----------
    contours : iterable of Contour, or callable
        The frames' contours in order, or a time-varying curve ``t -> Contour``
        (such as :class:`~fcgrasp.tracking.DeformingEllipse`) sampled at ``times``.
    mu : float
    times : array_like of shape (T,), optional
        Required with a callable ``contours``.
    **options
        Keywords of :class:`Tracker` (``start``, ``iterations_per_frame``,
        ``law``, the constraints, ``recover``, ...).

    Returns
    -------
    list of TrackFrame
        One per contour; frame 0 is the first contour's.

    Examples
    --------
    >>> from fcgrasp.tracking import fig7_motion, track
    >>> frames = track(fig7_motion(), times=fig7_motion().times(20), mu=0.364)
    >>> len(frames), bool(all(f.force_closure for f in frames))
    (20, True)
    """
    if "history" in options:
        raise ValueError("history: track keeps every frame; use Tracker for a bounded history")
    if callable(contours) and not hasattr(contours, "__iter__"):
        if times is None:
            raise ValueError("times: required with a time-varying curve")
        ts = np.asarray(times, dtype=float).ravel()
        stream = (contours(float(t)) for t in ts)
    elif times is not None:
        raise ValueError("times: only with a time-varying curve (a callable)")
    else:
        stream = iter(contours)
    try:
        first = next(stream)
    except StopIteration:
        raise ValueError("contours: the stream is empty") from None
    tracker = Tracker(first, mu=mu, **options)
    for contour in stream:
        tracker.update(contour)
    return list(tracker.frames)
