"""Synchronised and sequential reaching of a synthesised grasp (Section VII, Fig. 8).

Time is simulated, in seconds, at one sampling time ``dt``: at every tick the
synthesis advances one control iteration (its contacts ``p*(t)``) and the arm
one step of the reaching law (:meth:`fcgrasp.manipulator.ReachingLaw.step`),
with the joint velocity held over the tick (``q <- clip(q + dt q_dot)``). The
synthesis time is its iterations times ``dt``; the wall-clock time of the
computation is not simulated.

Two schemes, both counting the synthesis time:

``synchronised`` (the paper's)
    The arm moves from ``t = 0``, pursuing the contacts while the synthesis is
    still moving them: ``p*_k`` is the contact pair of iteration ``k`` and
    ``p*_dot_k = (p*_{k+1} - p*_k) / dt`` (from contour points, so the wrap of
    ``s`` modulo ``L`` does not matter). After the synthesis has ended at
    ``T_syn = iterations * dt`` the references stay at the final grasp.
``sequential`` (the baseline)
    The arm waits for the synthesis to end, then reaches the final grasp as a
    fixed target (``p*_dot = 0``) with the same law.

Among the candidate grasps of a static reach (:func:`~fcgrasp.manipulator.grasps.candidates`)
each scheme goes for the one it reaches first: the baseline is not handed the
synchronised scheme's choice. The synchronised arm gains about the synthesis time
of its grasp (a little more or less: it first heads for the start contacts, which may be
nearer its fingertips than the final grasp; ``benchmarks/bench_reach.py --paper``
measures the gain within two ticks of ``T_syn``); on a grasp whose start already is one
at the target quality (no iteration: ``T_syn = 0``) the two schemes are the same loop,
tick for tick.

For a static object the synthesis is computed first by
:func:`fcgrasp.synthesize` and played back one iteration per tick. The
synthesis is causal (iteration ``k + 1`` depends only on iteration ``k``), so
this is the same closed loop as calling the control law once per tick, without
losing the law's state between calls (the Levenberg-Marquardt damping, the
constraints' on/off hysteresis of eq. (12)). Without a ``start``, the start
played back is the best of ``fcgrasp synth``'s multi-start search, run to the
target quality (see :func:`reach`). For a moving object (:func:`reach_moving`)
the tracker is advanced inside the loop, one frame per tick.

The time to grasp is the first tick at which the grasp is final (the synthesis
has ended, or the tracked grasp is force closure at a ready quality) and
both fingertips are within ``tolerance`` of its contacts. Each finger pursues
one contact throughout: the pairing (finger to contact) with the smaller sum of
squared distances from the initial fingertips, to the final grasp (static
objects, by default) or to the contacts known when the arm starts (a moving
object; ``pairing="start"``).

The results (:class:`~fcgrasp.manipulator.ReachResult`, one
:class:`~fcgrasp.manipulator.ReachRun` per scheme) are in
:mod:`fcgrasp.manipulator.results`; moving objects (:func:`~fcgrasp.geometry.motion.rigid_motion`,
:class:`~fcgrasp.geometry.motion.DeformingEllipse`) in :mod:`fcgrasp.geometry.motion`.
"""

from __future__ import annotations

import math

import numpy as np

from .. import checks
from .avoidance import Avoidance
from .grasps import candidates as hand_candidates
from .grasps import hand_gripper
from .loop import Source, pursue
from .reaching import ReachingLaw
from .results import ReachResult, ReachRun
from .robot import ArmHand, default_robot

__all__ = ["reach", "reach_moving", "reach_targets", "DEFAULT_DT", "DEFAULT_TOLERANCE",
           "DEFAULT_MAX_TIME", "DEFAULT_LAW", "DEFAULT_TRACKING_LAW", "DEFAULT_REACH_QUALITY"]

#: Sampling time of the loop, seconds.
DEFAULT_DT = 0.01
#: Reach tolerance, as a multiple of the object's scale ``R = L / (2 pi)``.
DEFAULT_TOLERANCE = 0.01
#: Simulated time allowed after the grasp is known, seconds.
DEFAULT_MAX_TIME = 20.0
#: Synthesis law of a reach: the tanh law of eq. (18), whose bounded step
#: (``lambda dt = 0.05 R`` per iteration) gives smooth references.
DEFAULT_LAW = "tanh"
#: Law of the tracker a moving object's reach runs in the loop (one iteration a tick): the
#: damped Gauss-Newton law. The bounded tanh step cannot follow a contact whose radius of
#: curvature shrinks below it (Fig. 7's ellipse ends, kappa -> 16): the tracked pair
#: chatters between two non-force-closure pairs and the grasp is lost.
DEFAULT_TRACKING_LAW = "lm"
#: Quality at which a tracked grasp on a moving object is ready to close on.
DEFAULT_READY_QUALITY = 0.5
#: Target quality of the synthesis a static reach plays back: a force-closure grasp at
#: this quality is one the arm may close on (as a moving object's ready quality). Higher
#: targets cost the bounded tanh law many iterations, and may take a start that is
#: already a good grasp (the hand's straddle seed) away from it.
DEFAULT_REACH_QUALITY = DEFAULT_READY_QUALITY
#: How the fingers are paired with the contacts (see :func:`reach`).
PAIRINGS = ("final", "start")


def _arm(contour, robot, controller, tolerance):
    """The robot (default: placed for ``contour``), the reaching law and the tolerance, checked."""
    controller = ReachingLaw() if controller is None else \
        checks.instance(controller, "controller", ReachingLaw, "a ReachingLaw")
    robot = default_robot(contour) if robot is None else \
        checks.instance(robot, "robot", ArmHand, "an ArmHand")
    tol = DEFAULT_TOLERANCE * contour.scale if tolerance is None \
        else checks.positive(tolerance, "tolerance")
    return robot, controller, tol


def _max_steps(dt, max_time, extra_steps):
    max_time = DEFAULT_MAX_TIME if max_time is None else checks.positive(max_time, "max_time")
    return int(extra_steps + math.ceil(max_time / dt))


#: Pre-contact clearance of a reach, times ``R``.
DEFAULT_CLEARANCE = 0.1
#: Candidate grasps a reach simulates (the one reached first is kept).
DEFAULT_CANDIDATES = 4
#: Points of the object's polygon for the collision terms.
POLYGON_POINTS = 512


def _avoidance(avoid, contour):
    if avoid is None or avoid is True:
        return Avoidance(clearance=DEFAULT_CLEARANCE * contour.scale)
    if avoid is False:
        return None
    return checks.instance(avoid, "avoid", Avoidance, "an Avoidance, True or False")


def _static_source(contour, grasp, polygon, *, sequential: bool):
    """References of a played-back synthesis (sequential: the final grasp throughout)."""
    s = np.asarray(grasp.trajectory, dtype=float)
    if sequential:
        s = s[-1:]
    f = contour.evaluate(s.reshape(-1))
    path, normals = f.points.reshape(-1, 2, 2), f.normals.reshape(-1, 2, 2)
    n_syn = np.asarray(grasp.trajectory).shape[0] - 1
    last = path.shape[0] - 1

    def at(arr):
        return lambda k: arr[min(k, last)]

    return Source(at(path), lambda k: path[-1], lambda k: k >= n_syn, normals=at(normals),
                  goal_normals=lambda k: normals[-1], polygon=lambda k: polygon), n_syn


def _simulate(contour, grasp, robot, controller, *, dt, tol, max_time, pairing, avoidance,
              polygon, sequential):
    """The synchronised run of one grasp, and its sequential baseline if asked."""
    src, n_syn = _static_source(contour, grasp, polygon, sequential=False)
    final = np.asarray(grasp.points, dtype=float)
    common = dict(dt=dt, tolerance=tol, max_steps=_max_steps(dt, max_time, n_syn),
                  avoidance=avoidance)
    sync = pursue(robot, controller, src, hold=False, scheme="synchronised",
                  pair_with=final if pairing == "final" else None, **common)
    seq = None
    if sequential:
        src, _ = _static_source(contour, grasp, polygon, sequential=True)
        seq_src = Source(src.reference, src.goal, lambda k: k >= n_syn, normals=src.normals,
                         goal_normals=src.goal_normals, polygon=lambda k: polygon)
        seq = pursue(robot, controller, seq_src, hold=True, scheme="sequential",
                     pair_with=final, **common)
    return sync, seq


def reach(contour, *, mu: float, robot: ArmHand | None = None, grasp=None, law=None,
          controller: ReachingLaw | None = None, dt: float = DEFAULT_DT,
          tolerance: float | None = None, max_time: float | None = None,
          sequential: bool = True, pairing: str = "final", avoid=None,
          candidates: int = DEFAULT_CANDIDATES, **synthesis_options) -> ReachResult:
    """Synthesise a grasp while the arm-hand reaches for it (Section VII).

    Parameters
    ----------
    contour : Contour
        The object, in the robot's world frame.
    mu : float
        Friction coefficient.
    robot : ArmHand, optional
        Default :func:`~fcgrasp.manipulator.default_robot` placed and sized for the object.
    grasp : Grasp, optional
        A synthesis already run on ``contour`` (its trajectory is played back);
        otherwise :func:`fcgrasp.synthesize` runs with ``law`` and
        ``synthesis_options``: from ``start``, or the best start of a multi-start
        search (``starts``) run again to the target quality without the
        refinement that ranks the starts.
    law : str or law instance, optional
        Synthesis law, default :data:`DEFAULT_LAW`.
    controller : ReachingLaw, optional
        The reaching law (27)-(28) and its gains.
    dt : float
        Sampling time, seconds: one synthesis iteration and one arm step per tick.
    tolerance : float, optional
        Reach tolerance in object units; default ``0.01 R``.
    max_time : float, optional
        Simulated seconds allowed after the synthesis has ended (default 20).
    sequential : bool
        Also run the sequential baseline, on the candidate it reaches first
        (``ReachResult.sequential_grasp``; not necessarily the synchronised one's).
    pairing : {"final", "start"}
        Which finger pursues which contact: paired with the final grasp
        (default; the synthesis has run when the playback starts, and the
        multi-start selection needs the final grasps anyway), or, as a purely
        causal loop would, with the start contacts -- which crosses the fingers
        whenever the contacts swap sides during the synthesis. The sequential
        baseline always pairs with the final grasp.
    **synthesis_options
        Passed to :func:`fcgrasp.synthesize`: ``start``, ``starts``,
        ``target_quality`` (default :data:`DEFAULT_REACH_QUALITY`), ``max_iter``,
        ``max_opening`` and the other constraints.

    Returns
    -------
    ReachResult
        Failures are values: ``status`` says what stopped the arm (see
        :class:`~fcgrasp.manipulator.ReachResult`); never an exception for a grasp out of reach.

    Examples
    --------
    >>> import fcgrasp
    >>> from fcgrasp.manipulator import reach
    >>> r = reach(fcgrasp.shapes.ellipse(3.0, 2.0), mu=0.364, start=(0.1, 0.45))
    >>> r.status, r.time_to_grasp_s < r.sequential_time_to_grasp_s
    ('reached', True)
    """
    dt = checks.positive(dt, "dt")
    checks.one_of(pairing, "pairing", PAIRINGS, what="pairing")
    robot, controller, tol = _arm(contour, robot, controller, tolerance)
    avoidance = _avoidance(avoid, contour)
    count = checks.integer(candidates, "candidates", low=1)
    law = DEFAULT_LAW if law is None else law
    polygon = contour.sample(POLYGON_POINTS) if avoidance is not None else None
    clearance = 0.0 if avoidance is None else avoidance.clearance
    kw = dict(dt=dt, tol=tol, max_time=max_time, pairing=pairing, avoidance=avoidance,
              polygon=polygon)
    rejected, choice = [], None
    if grasp is not None:
        if synthesis_options:
            raise ValueError("grasp: give either a grasp or synthesis options, not both")
        pool = (grasp,)
    else:
        options = {"target_quality": DEFAULT_REACH_QUALITY, **synthesis_options}
        if options["target_quality"] is None:
            options["target_quality"] = DEFAULT_REACH_QUALITY
        found = hand_candidates(contour, robot, mu=mu, law=law, clearance=clearance,
                                count=count, options=options)
        rejected = list(found.rejected)
        pool = found.grasps
        choice = found
    if not pool:
        # nothing the hand can execute: aim at the gripper model's verdict, say why
        g = choice.failure
        sync, seq = _simulate(contour, g, robot, controller, sequential=sequential, **kw)
        reason = (f"no force-closure grasp the hand can execute: its widest opening "
                  f"{robot.max_opening:.4g} (fingertip radius {robot.fingertip_radius:.4g}, "
                  f"pre-contact clearance {clearance:.4g}) leaves a contact opening of "
                  f"{choice.cap:.4g}; {g.reason}")
        return ReachResult(status="unreachable", reason=reason, grasp=g, robot=robot,
                           contour=contour, synchronised=sync, sequential=seq, dt=dt,
                           tolerance=tol, law=controller, rejected=tuple(rejected),
                           sequential_grasp=None if seq is None else g)
    # each scheme goes for its own fastest candidate: the baseline is not handed the
    # synchronised scheme's choice (a grasp needing no synthesis may be its fastest)
    runs = [_simulate(contour, g, robot, controller, sequential=sequential, **kw) for g in pool]
    best = _fastest([r[0] for r in runs])
    for i, (g, (r, _)) in enumerate(zip(pool, runs)):
        if i != best:
            why = (f"reached at t = {r.time_to_grasp_s:.3f} s, later than the chosen grasp"
                   if r.reached else f"{r.status}: {r.reason}")
            rejected.append({"fractions": [float(v) for v in g.fractions], "reason": why})
    grasp, sync = pool[best], runs[best][0]
    seq, seq_grasp = None, None
    if sequential:
        own = _fastest([r[1] for r in runs], default=best)
        seq, seq_grasp = runs[own][1], pool[own]
    status, reason = sync.status, sync.reason
    if not grasp.force_closure:
        status = "no_grasp"
        reason = (f"the synthesis found no force-closure grasp ({grasp.status}: "
                  f"{grasp.reason}); the arm went for the closest pair: {sync.status}, "
                  f"{sync.reason}")
    return ReachResult(status=status, reason=reason, grasp=grasp, robot=robot, contour=contour,
                       synchronised=sync, sequential=seq, dt=dt, tolerance=tol,
                       law=controller, rejected=tuple(rejected), sequential_grasp=seq_grasp)


def _fastest(runs, default=0) -> int:
    """Index of the run reached first (the first such on a tie), else ``default``."""
    reached = [i for i, r in enumerate(runs) if r.reached]
    return min(reached, key=lambda i: runs[i].time_to_grasp_s) if reached else default


def reach_targets(robot: ArmHand, targets, *, controller: ReachingLaw | None = None,
                  dt: float = DEFAULT_DT, tolerance: float | None = None,
                  max_time: float | None = None) -> ReachRun:
    """Reach two fixed points with the fingertips (the reaching phase of the sequential scheme).

    Parameters
    ----------
    robot : ArmHand
    targets : array_like of shape (2, 2)
        Where fingertips go (rows); the fingers are paired with them as in :func:`reach`.
    controller, dt, max_time
        As in :func:`reach`.
    tolerance : float, optional
        Default ``1e-3`` of the robot's length.

    Returns
    -------
    ReachRun
        ``status`` ``"reached"``, ``"unreachable"``, ``"joint_limits"``,
        ``"singular"``, ``"stalled"`` or ``"timeout"``.
    """
    dt = checks.positive(dt, "dt")
    controller = ReachingLaw() if controller is None else controller
    goal = checks.points(targets, "targets", shape=(2, 2))
    tol = 1e-3 * robot.scale if tolerance is None else checks.positive(tolerance, "tolerance")

    def fixed(k):
        return goal

    zero = np.zeros((2, 2))
    src = Source(fixed, fixed, lambda k: True, normals=lambda k: zero, goal_normals=lambda k: zero)
    return pursue(robot, controller, src, dt=dt,
                   tolerance=tol, hold=False, max_steps=_max_steps(dt, max_time, 0),
                   scheme="sequential", pair_with=goal)


def _first_candidate(contour, robot, *, mu, law, clearance, target_quality, max_opening):
    """Start fractions of the first grasp a static reach tries (one the hand straddles),
    else of the best multi-start synthesis."""
    from ..synthesis import synthesize

    found = hand_candidates(contour, robot, mu=mu, law=law, clearance=clearance, count=1,
                            options={"target_quality": target_quality,
                                     "max_opening": max_opening})
    best = found.grasps[0] if found.grasps else synthesize(
        contour, mu=mu, law=law, target_quality=target_quality, max_opening=max_opening)
    return tuple(float(v) for v in np.mod(best.start / contour.length, 1.0))


def reach_moving(object_at, *, mu: float, duration: float, robot: ArmHand | None = None,
                 start=None, law=None, max_opening: float | None = None,
                 iterations_per_frame: int = 1, target_quality: float | None = None,
                 ready_quality: float = DEFAULT_READY_QUALITY,
                 controller: ReachingLaw | None = None, dt: float = DEFAULT_DT,
                 tolerance: float | None = None, sequential: bool = True,
                 outline_points: int = 200, avoid=None, **tracker_options) -> ReachResult:
    """Reach for grasping points synthesised and tracked on a moving object (Sections VI-VII).

    At every tick the object is observed (``object_at(t)``), the tracker
    (:class:`fcgrasp.tracking.Tracker`) carries the contacts onto it and runs
    ``iterations_per_frame`` control iterations, and the fingertips pursue the
    contacts with the reaching law; ``p*_dot`` includes the object's own motion.
    The synthesis itself runs in the loop: the tracker is seeded with the
    start contacts (after one iteration), not with a finished grasp, and does
    not re-synthesise (``recover=False``) unless asked to. The grasp is *ready*
    at a tick whose tracked contacts are force closure at ``ready_quality``;
    the time to grasp is the first ready tick with both fingertips within
    ``tolerance`` of the tracked contacts. The sequential baseline waits for
    the first ready tick, then pursues the tracked contacts with the same law.
    The fingers are paired with the contacts of the tick the arm starts at.

    Parameters
    ----------
    object_at : callable or sequence of Contour
        ``object_at(t) -> Contour`` (e.g. :func:`~fcgrasp.geometry.motion.rigid_motion`,
        :class:`~fcgrasp.geometry.motion.DeformingEllipse` scaled to seconds), or one
        contour per tick (the last one is held after the end).
    mu : float
    duration : float
        Simulated seconds at most.
    robot : ArmHand, optional
        Default :func:`~fcgrasp.manipulator.default_robot` for the object at ``t = 0``.
    start : (float, float), optional
        Start contacts as perimeter fractions on the object at ``t = 0``;
        default that of the first grasp a static :func:`reach` would try there (the
        hand's first candidate, :func:`~fcgrasp.manipulator.grasps.candidates`).
    law : str or law instance, optional
        Synthesis and tracking law, default :data:`DEFAULT_TRACKING_LAW`.
    max_opening : float, optional
        Hard maximal opening (Section V), as in :func:`fcgrasp.synthesize`.
    iterations_per_frame : int
        Control iterations per tick.
    target_quality : float, optional
        The tracker's per-frame target quality (its control stops there);
        default that of :func:`fcgrasp.synthesize`.
    ready_quality : float
        Quality at which a tracked force-closure grasp is ready to close on.
        Lower than ``target_quality``: on a moving object the tracked contacts
        lag the best grasp, and the quality settles below the synthesis target.
    controller, dt, tolerance, sequential
        As in :func:`reach` (``tolerance`` default ``0.01 R`` of the object at ``t = 0``).
    outline_points : int
        Points of the object's outline recorded per tick (for animations).
    avoid : bool or Avoidance, optional
        The collision terms and approach of :func:`reach` (default on) on every tick's
        object: the dampers count the object's own rate toward each capsule; the
        pre-contact points stand off the tracked contacts along their moving normals.
    **tracker_options
        Further :class:`~fcgrasp.tracking.Tracker` options (``recover``, ...).

    Returns
    -------
    ReachResult
        ``grasp`` is ``None``; ``final_frame`` is the tracker's frame at the
        end of the synchronised run.
    """
    from ..synthesis import synthesize
    from ..synthesis.synthesize import DEFAULT_TARGET_QUALITY
    from ..tracking import Tracker

    dt = checks.positive(dt, "dt")
    duration = checks.positive(duration, "duration")
    if callable(object_at):
        def contour_at(k):
            return object_at(k * dt)
    else:
        contours = list(object_at)
        if not contours:
            raise ValueError("object_at: expected a callable or a non-empty sequence of contours")

        def contour_at(k):
            return contours[min(k, len(contours) - 1)]
    first = contour_at(0)
    robot, controller, tol = _arm(first, robot, controller, tolerance)
    avoidance = _avoidance(avoid, first)
    # the hand's widest contact opening is a hard constraint of the tracked synthesis too
    clearance = 0.0 if avoidance is None else avoidance.clearance
    cap = hand_gripper(robot, clearance).contact_opening
    max_opening = cap if max_opening is None else min(float(max_opening), cap)
    target_quality = DEFAULT_TARGET_QUALITY if target_quality is None else target_quality
    ready_quality = checks.in_range(ready_quality, "ready_quality", 0.0, 1.0)
    law = DEFAULT_TRACKING_LAW if law is None else law
    if start is None:
        start = _first_candidate(first, robot, mu=mu, law=law, clearance=clearance,
                                 target_quality=target_quality, max_opening=max_opening)
    seed = synthesize(first, mu=mu, law=law, start=start, max_iter=1,
                      target_quality=target_quality, max_opening=max_opening)
    options = {"recover": False}
    options.update(tracker_options)
    tracker = Tracker(first, mu=mu, start=seed, iterations_per_frame=iterations_per_frame,
                      law=law, max_opening=max_opening, target_quality=target_quality,
                      **options)
    frames, outlines = [tracker.frame], [first.sample(outline_points)]
    polygons = [first.sample(POLYGON_POINTS)]

    def frame(k):
        while len(frames) <= k:
            c = contour_at(len(frames))
            frames.append(tracker.update(c))
            outlines.append(c.sample(outline_points))
            polygons.append(c.sample(POLYGON_POINTS))
        return frames[k]

    def reference(k):
        return np.asarray(frame(k).points, dtype=float)

    def ready(k):
        f = frame(k)
        return bool(f.force_closure) and float(f.quality) >= ready_quality

    def outline(k):
        frame(k)
        return outlines[k]

    max_steps = int(math.ceil(duration / dt))
    def normals(k):
        return np.asarray(frame(k).normals, dtype=float)

    def polygon(k):
        frame(k)
        return polygons[k]

    source = Source(reference, reference, ready, normals=normals, goal_normals=normals,
                    polygon=polygon, outline=outline)
    sync = pursue(robot, controller, source, dt=dt, tolerance=tol, hold=False, avoidance=avoidance,
                   max_steps=max_steps, scheme="synchronised")
    seq = None
    if sequential:
        seq = pursue(robot, controller, source, dt=dt, tolerance=tol, hold=True, avoidance=avoidance,
                      max_steps=max_steps, scheme="sequential")
    last = frames[sync.t.shape[0] - 1]
    status, reason = sync.status, sync.reason
    if not any(ready(k) for k in range(sync.t.shape[0])):
        status = "no_grasp"
        reason = (f"the tracked contacts never reached force closure at quality "
                  f"{ready_quality:g} in {sync.t[-1]:g} s; {sync.reason}")
    return ReachResult(status=status, reason=reason, grasp=None, robot=robot, contour=first,
                       synchronised=sync, sequential=seq, dt=dt, tolerance=tol,
                       law=controller, final_frame=last)
