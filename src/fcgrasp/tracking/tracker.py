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
from dataclasses import dataclass, field

import numpy as np

from .. import checks
from .._kernels.law import STATUS_NAMES, with_fields
from .._kernels.track import track_step
from ..closure.constraints import CONTOUR_FREE, build_constraints, kernel_arrays
from ..closure.problem import MIN_OPENING, Problem
from ..geometry.contour import Contour
from ..synthesis.result import Grasp
from ..synthesis.synthesize import (DEFAULT_STARTS, DEFAULT_TARGET_QUALITY, check_start_fractions,
                                    spread_starts, synthesize)
from .base import FrameRecord, FrameValues, finite_or_none
from .carry import DEFAULT_CARRY_SAMPLES, check_samples
from .multi import FingerTracker, check_finger_tracker_options

__all__ = ["Tracker", "TrackFrame", "track", "check_tracker_options", "FRAME_STATUSES"]

#: What a frame's ``status`` can be.
FRAME_STATUSES = {
    "synthesized": "the first frame: a grasp synthesised on the first contour",
    "tracking": "force closure kept: the carried pair was a grasp and still is after control",
    "regained": "the carried pair was not a grasp; the frame's control iterations made it one",
    "resynthesized": "force closure lost and not regained within the frame's budget; "
                     "re-synthesised (recovered=True)",
    "lost": "no grasp at the end of the frame (recover=False, or re-synthesis found none)",
}

@dataclass(frozen=True, init=False)
class TrackFrame(FrameValues):
    """The tracked grasp on one frame's contour.

    Attributes
    ----------
    index : int
        Frame number of the tracker, 0 for the contour it was built on.
    s : ndarray of shape (2,)
        Arc lengths of the contacts on this frame's contour, in ``[0, L)``.
    points : ndarray of shape (2, 2)
        Contact points (rows), world coordinates.
    normals : ndarray of shape (2, 2)
        Unit inward normals at the contacts (rows).
    theta : ndarray of shape (2,)
        Errors of eq. (5)-(6), radians.
    quality : float
        ``m = (alpha - max theta) / alpha`` at the end of the frame.
    force_closure : bool
        The pair is a grasp at the end of the frame: force closure, every hard
        constraint satisfied, contacts apart.
    status : str
        One of :data:`FRAME_STATUSES`.
    recovered : bool
        The pair was re-synthesised this frame (``status == "resynthesized"``).
    elapsed_s : float
        Wall time of the tracker's work on the frame (carry, control and any
        re-synthesis), seconds; contour extraction is not included.
    contour : Contour
        This frame's contour.
    mu : float
    iterations : int
        Control iterations run on the tracked pair this frame.
    arrival_quality : float
        Quality of the carried pair before control (NaN for a synthesised frame 0).
    control_status : str
        How the law stopped: ``"converged"`` (target quality), ``"max_iter"``
        (the frame's budget), ``"stalled"``, ``"collapsed"``, or ``"synthesis"``.
    reason : str
        One sentence on the frame.
    violated : tuple of str
        Hard constraints violated at the end of the frame.
    """

    index: int
    s: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    theta: np.ndarray
    quality: float
    force_closure: bool
    status: str
    recovered: bool
    elapsed_s: float
    contour: object = field(repr=False)
    mu: float = 0.0
    iterations: int = 0
    arrival_quality: float = math.nan
    control_status: str = ""
    reason: str = ""
    violated: tuple = ()

    def __init__(self, index, s, points, normals, theta, quality, force_closure, status,
                 recovered, elapsed_s, contour, mu=0.0, iterations=0, arrival_quality=math.nan,
                 control_status="", reason="", violated=()):
        # all fields in one assignment: the generated frozen __init__ sets them one by one
        # (17 object.__setattr__ calls), which costs as much as the frame's control step
        object.__setattr__(self, "__dict__", {
            "index": index, "s": s, "points": points, "normals": normals, "theta": theta,
            "quality": quality, "force_closure": force_closure, "status": status,
            "recovered": recovered, "elapsed_s": elapsed_s, "contour": contour, "mu": mu,
            "iterations": iterations, "arrival_quality": arrival_quality,
            "control_status": control_status, "reason": reason, "violated": violated})

    @property
    def opening(self) -> float:
        """float: the finger opening ``|p1 - p2|``."""
        return float(math.hypot(*(self.points[0] - self.points[1])))

    def to_dict(self) -> dict:
        """A JSON-ready summary (degrees for angles; NaN as ``None``)."""
        return {"frame": int(self.index), "status": self.status, "reason": self.reason,
                "force_closure": bool(self.force_closure), "quality": float(self.quality),
                "recovered": bool(self.recovered), "iterations": int(self.iterations),
                "control_status": self.control_status,
                "arrival_quality": finite_or_none(self.arrival_quality),
                "opening": self.opening, "elapsed_ms": 1e3 * float(self.elapsed_s),
                "mu": float(self.mu), "alpha_deg": math.degrees(self.alpha),
                "contour": {"length": float(self.contour.length),
                            "harmonics": int(self.contour.harmonics)},
                "contacts": self.contacts(), "violated": list(self.violated)}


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
        rows.setflags(write=False)
        self._q = rows[1:3]
        problem = self._problem
        arrival_quality = problem.quality(arrival_theta)
        status = "tracking"
        reason = "force closure kept"
        if not grasp:
            why = self._why_not(mask, theta_max, opening / contour.scale)
            if self._recover:
                grasp = self._resynthesize(contour, (s1, s2))
                if grasp.force_closure:
                    return self._from_grasp(
                        grasp, "resynthesized", True, t0, iterations=iterations,
                        arrival_quality=arrival_quality,
                        reason=f"force closure lost ({why}) after {iterations} iterations; "
                        f"re-synthesised from {grasp.n_starts} starts: m = {grasp.quality:.3f}")
                why += (f"; re-synthesis from {grasp.n_starts} starts found no grasp "
                        f"({grasp.status})")
            status = "lost"
            reason = f"no grasp after {iterations} iterations: {why}"
        elif not arrived:
            status = "regained"
            reason = (f"force closure lost on arrival (m = {arrival_quality:.3f}), regained in "
                      f"{iterations} iterations")
        return TrackFrame(self._count, rows[0], rows[1:3], rows[3:5], rows[5],
                          problem.quality(theta_max), bool(grasp), status, False,
                          time.perf_counter() - t0, contour, problem.mu, iterations,
                          arrival_quality, STATUS_NAMES[law_status], reason,
                          self._names(mask) if mask else ())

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
                          fingers: int = 2, **constraint_options) -> None:
    """Raise the ``ValueError`` that :class:`Tracker` would raise for these options,
    without a contour, so that a stream can be refused before any of its frames is read."""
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
