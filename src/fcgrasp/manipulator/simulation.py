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
from .reaching import ReachingLaw, lyapunov
from .results import ReachResult, ReachRun
from .robot import ArmHand, default_robot

__all__ = ["reach", "reach_moving", "reach_targets", "DEFAULT_DT", "DEFAULT_TOLERANCE",
           "DEFAULT_MAX_TIME", "DEFAULT_LAW"]

#: Sampling time of the loop, seconds.
DEFAULT_DT = 0.01
#: Reach tolerance, as a multiple of the object's scale ``R = L / (2 pi)``.
DEFAULT_TOLERANCE = 0.01
#: Simulated time allowed after the grasp is known, seconds.
DEFAULT_MAX_TIME = 20.0
#: Synthesis law of a reach: the tanh law of eq. (18), whose bounded step
#: (``lambda dt = 0.05 R`` per iteration) gives smooth references.
DEFAULT_LAW = "tanh"
#: ``V_s`` falling by less than this fraction over :data:`STALL_TIME` is a stall.
STALL_DECREASE = 1e-3
#: Seconds over which a stall is judged.
STALL_TIME = 1.0
#: ``sigma_min / sigma_max`` of ``[J1; J2]`` below this at a stall: a singular posture.
SINGULAR_STALL = 1e-2

#: Quality at which a tracked grasp on a moving object is ready to close on.
DEFAULT_READY_QUALITY = 0.5
#: How the fingers are paired with the contacts (see :func:`reach`).
PAIRINGS = ("final", "start")


def _pairing(tips, contacts) -> tuple:
    """The finger for contact 1 and contact 2: the pairing of smaller squared distance."""
    straight = np.sum((tips - contacts) ** 2)
    crossed = np.sum((tips[::-1] - contacts) ** 2)
    return (0, 1) if straight <= crossed else (1, 0)


class _Source:
    """References ``p*_k``, goals and readiness per tick, computed once, in order."""

    def __init__(self, reference, goal, ready, outline=None):
        self._reference = reference
        self._goal = goal
        self._ready = ready
        self._outline = outline

    def reference(self, k):
        return self._reference(k)

    def goal(self, k):
        return self._goal(k)

    def ready(self, k):
        return self._ready(k)

    def outline(self, k):
        return None if self._outline is None else self._outline(k)


def _pursue(robot: ArmHand, law: ReachingLaw, source: _Source, *, dt: float, tolerance: float,
            hold: bool, max_steps: int, scheme: str, pair_with=None) -> ReachRun:
    """The loop of one scheme; see the module docstring.

    ``pair_with`` (2, 2): the contacts the fingers are paired with; default
    those known when the arm starts (the references of that tick).
    """
    q = robot.initial_posture.copy()
    started = not hold
    order = (0, 1)
    if pair_with is not None:
        order = _pairing(robot.fingertips(q), pair_with)
    elif started:
        order = _pairing(robot.fingertips(q), source.reference(0))
    start_step = 0 if started else None
    ready_step = None
    window = max(int(round(STALL_TIME / dt)), 10)
    rec = {k: [] for k in ("q", "tips", "ref", "goal", "V", "sat", "frozen", "outline")}
    status, reason, reached_at = "timeout", "", None
    k = 0
    while True:
        ref = source.reference(k)
        goal = source.goal(k)
        ready = source.ready(k)
        if ready and ready_step is None:
            ready_step = k
        if not started and ready:
            started, start_step = True, k
            if pair_with is None:
                order = _pairing(robot.fingertips(q), goal)
        tips = robot.fingertips(q)[list(order)]
        v = float(lyapunov(tips - ref))
        rec["q"].append(q.copy())
        rec["tips"].append(tips)
        rec["ref"].append(ref)
        rec["goal"].append(goal)
        rec["V"].append(v)
        rec["outline"].append(source.outline(k))
        if ready and np.linalg.norm(tips - goal, axis=1).max() <= tolerance:
            status, reached_at = "reached", k
            rec["sat"].append(False)
            rec["frozen"].append(np.zeros(robot.nq, dtype=bool))
            break
        if k >= max_steps:
            rec["sat"].append(False)
            rec["frozen"].append(np.zeros(robot.nq, dtype=bool))
            break
        if started and ready_step is not None and k - max(ready_step, start_step) >= window:
            v_then = rec["V"][k - window]
            if v > (1.0 - STALL_DECREASE) * v_then:
                status = "stalled"
                rec["sat"].append(False)
                rec["frozen"].append(np.zeros(robot.nq, dtype=bool))
                break
        if started:
            q, info = law.step(robot, q, ref, source.reference(k + 1), dt, order=order)
            rec["sat"].append(info["saturated"])
            rec["frozen"].append(info["frozen"])
        else:
            rec["sat"].append(False)
            rec["frozen"].append(np.zeros(robot.nq, dtype=bool))
        k += 1

    t = dt * np.arange(k + 1)
    tips = np.array(rec["tips"])
    refs = np.array(rec["ref"])
    goals = np.array(rec["goal"])
    track = np.linalg.norm(tips - refs, axis=2)
    grasp_err = np.linalg.norm(tips - goals, axis=2)
    caught = np.nonzero(track.max(axis=1) <= tolerance)[0]
    max_track = float(track[caught[0]:].max()) if caught.size else None
    syn_step = ready_step
    q_end = rec["q"][-1]
    if status == "reached":
        reason = (f"both fingertips within {tolerance:.3g} of the grasp at "
                  f"t = {t[reached_at]:.3f} s")
    else:
        status, reason = _diagnose(robot, law, q_end, goals[-1], order, status, tolerance,
                                   grasp_err[-1], t[-1], ready_step is not None)
    outlines = None
    if rec["outline"][0] is not None:
        outlines = np.array(rec["outline"])
    return ReachRun(
        scheme=scheme, status=status, reason=reason,
        time_to_grasp_s=None if reached_at is None else float(t[reached_at]),
        synthesis_time_s=float(dt * syn_step) if syn_step is not None else float("nan"),
        start_time_s=float(dt * start_step) if start_step is not None else float("nan"),
        t=t, q=np.array(rec["q"]), fingertips=tips, references=refs, goals=goals,
        V=np.array(rec["V"]), tracking_error=track, grasp_error=grasp_err,
        saturated=np.array(rec["sat"], dtype=bool), frozen=np.array(rec["frozen"], dtype=bool),
        fingers=tuple(int(i) for i in order), max_tracking_error=max_track, outlines=outlines)


def _diagnose(robot, law, q, goal, order, stop, tolerance, error, t_end, ready):
    """Status and reason of a run that did not reach the grasp."""
    miss = f"fingertips {error[0]:.3g} and {error[1]:.3g} from the grasp (tolerance " \
           f"{tolerance:.3g})"
    if not ready:
        return "timeout", f"the grasp was not ready by t = {t_end:.3f} s; {miss}"
    why = robot.unreachable(goal)
    if why:
        return "unreachable", f"{why}; {miss}"
    _, info = law.velocity(robot, q, goal, np.zeros((2, 2)), order=order)
    frozen = info["frozen"]
    if frozen.any():
        names = robot.joint_names
        parts = []
        for j in np.nonzero(frozen)[0]:
            lo, hi = robot.joint_limits[j]
            side, value = ("lower", lo) if q[j] <= lo else ("upper", hi)
            parts.append(f"{names[j]} at its {side} limit {math.degrees(value):.4g} deg")
        verb = "blocks" if len(parts) == 1 else "block"
        return "joint_limits", f"{', '.join(parts)} {verb} the reach; {miss}"
    ratio = robot.singularity(q)
    if ratio < SINGULAR_STALL:
        return "singular", (f"stuck at a singular posture (sigma_min / sigma_max of [J1; J2] "
                            f"= {ratio:.2g}): the contacts are likely not reachable at once; "
                            f"{miss}")
    if stop == "stalled":
        return "stalled", f"V_s stopped decreasing; {miss}"
    return "timeout", f"not reached by t = {t_end:.3f} s; {miss}"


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


def _synthesis(contour, mu, law, options):
    """The synthesis to play back: the best start of a multi-start search, run to the target.

    A multi-start :func:`fcgrasp.synthesize` refines every run past the target
    quality so that their grasps compare; the grasp is decided once the target
    is reached, so the chosen start is run again without refinement (its
    trajectory is a prefix of the refined one). An explicit ``refine`` is kept.
    """
    from ..synthesis import DEFAULT_STARTS, synthesize

    if "start" not in options and "starts" not in options:
        # spread starts without the shape's seeds: a seed starts at a grasp already, and
        # the reach is the motion of the fingers from where the synthesis starts them
        options = dict(options, starts=DEFAULT_STARTS)
    best = synthesize(contour, mu=mu, law=law, **options)
    if "refine" in options or best.n_starts == 1 or not best.force_closure:
        return best
    single = {k: v for k, v in options.items() if k not in ("start", "starts")}
    start = tuple(float(v) for v in np.mod(best.start / contour.length, 1.0))
    run = synthesize(contour, mu=mu, law=law, start=start, refine=False, **single)
    return run if run.force_closure else best


def reach(contour, *, mu: float, robot: ArmHand | None = None, grasp=None, law=None,
          controller: ReachingLaw | None = None, dt: float = DEFAULT_DT,
          tolerance: float | None = None, max_time: float | None = None,
          sequential: bool = True, pairing: str = "final",
          **synthesis_options) -> ReachResult:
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
        Also run the sequential baseline.
    pairing : {"final", "start"}
        Which finger pursues which contact: paired with the final grasp
        (default; the synthesis has run when the playback starts, and the
        multi-start selection needs the final grasps anyway), or, as a purely
        causal loop would, with the start contacts -- which crosses the fingers
        whenever the contacts swap sides during the synthesis. The sequential
        baseline always pairs with the final grasp.
    **synthesis_options
        Passed to :func:`fcgrasp.synthesize`: ``start``, ``starts``,
        ``target_quality``, ``max_iter``, ``max_opening`` and the other constraints.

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
    if grasp is None:
        grasp = _synthesis(contour, mu, DEFAULT_LAW if law is None else law, synthesis_options)
    elif synthesis_options or law is not None:
        raise ValueError("grasp: give either a grasp or synthesis options, not both")
    path = contour.point(grasp.trajectory.reshape(-1)).reshape(-1, 2, 2)
    n_syn = path.shape[0] - 1
    final = path[-1].copy()
    max_steps = _max_steps(dt, max_time, n_syn)

    def ref_sync(k):
        return path[min(k, n_syn)]

    def final_goal(k):
        return final

    def ready(k):
        return k >= n_syn

    sync = _pursue(robot, controller, _Source(ref_sync, final_goal, ready), dt=dt,
                   tolerance=tol, hold=False, max_steps=max_steps, scheme="synchronised",
                   pair_with=final if pairing == "final" else None)
    seq = None
    if sequential:
        seq = _pursue(robot, controller, _Source(final_goal, final_goal, ready), dt=dt,
                      tolerance=tol, hold=True, max_steps=max_steps, scheme="sequential",
                      pair_with=final)
    status, reason = sync.status, sync.reason
    if not grasp.force_closure:
        status = "no_grasp"
        reason = (f"the synthesis found no force-closure grasp ({grasp.status}: "
                  f"{grasp.reason}); the arm went for the closest pair: {sync.status}, "
                  f"{sync.reason}")
    return ReachResult(status=status, reason=reason, grasp=grasp, robot=robot, contour=contour,
                       synchronised=sync, sequential=seq, dt=dt, tolerance=tol,
                       law=controller)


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

    return _pursue(robot, controller, _Source(fixed, fixed, lambda k: True), dt=dt,
                   tolerance=tol, hold=False, max_steps=_max_steps(dt, max_time, 0),
                   scheme="sequential", pair_with=goal)


def reach_moving(object_at, *, mu: float, duration: float, robot: ArmHand | None = None,
                 start=None, law=None, max_opening: float | None = None,
                 iterations_per_frame: int = 1, target_quality: float | None = None,
                 ready_quality: float = DEFAULT_READY_QUALITY,
                 controller: ReachingLaw | None = None, dt: float = DEFAULT_DT,
                 tolerance: float | None = None, sequential: bool = True,
                 outline_points: int = 200, **tracker_options) -> ReachResult:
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
        default the start of the best run of a multi-start synthesis there
        (the start a static :func:`reach` would play back).
    law : str or law instance, optional
        Synthesis law, default :data:`DEFAULT_LAW`.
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
    target_quality = DEFAULT_TARGET_QUALITY if target_quality is None else target_quality
    ready_quality = checks.in_range(ready_quality, "ready_quality", 0.0, 1.0)
    law = DEFAULT_LAW if law is None else law
    if start is None:
        best = synthesize(first, mu=mu, law=law, target_quality=target_quality,
                          max_opening=max_opening)
        start = tuple(float(v) for v in np.mod(best.start / first.length, 1.0))
    seed = synthesize(first, mu=mu, law=law, start=start, max_iter=1,
                      target_quality=target_quality, max_opening=max_opening)
    options = {"recover": False}
    options.update(tracker_options)
    tracker = Tracker(first, mu=mu, start=seed, iterations_per_frame=iterations_per_frame,
                      law=law, max_opening=max_opening, target_quality=target_quality,
                      **options)
    frames, outlines = [tracker.frame], [first.sample(outline_points)]

    def frame(k):
        while len(frames) <= k:
            c = contour_at(len(frames))
            frames.append(tracker.update(c))
            outlines.append(c.sample(outline_points))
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
    source = _Source(reference, reference, ready, outline)
    sync = _pursue(robot, controller, source, dt=dt, tolerance=tol, hold=False,
                   max_steps=max_steps, scheme="synchronised")
    seq = None
    if sequential:
        seq = _pursue(robot, controller, source, dt=dt, tolerance=tol, hold=True,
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
