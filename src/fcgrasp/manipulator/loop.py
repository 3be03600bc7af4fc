"""The sampled loop of one reach: pursuit, the collision terms and the approach along the normal.

At every tick (``docs/conventions.md``: trajectories ``(T, ...)``) the
fingertips' *centres* pursue points standing off the contacts along their
outward normal: ``c_i = p_i* - (r + off) n_i*`` with ``r`` the fingertip
radius (the disk then touches ``p_i*`` when ``off = 0``). While the grasp is
not final and until both fingertips are at their pre-contact points,
``off = clearance``; then both close along the inward normal at the approach
speed, ``off`` falling to 0 (the approach phase). The reaching law
(:class:`~fcgrasp.manipulator.ReachingLaw`) is the tracking term; the dampers
of :mod:`~fcgrasp.manipulator.avoidance` take priority over it, for every
capsule throughout (on a moving object counting the rate at which the object
itself closes in on each capsule, from its polygons at this tick and the next);
while closing, the fingertips' ``d_safe`` shrinks with ``off`` to 0 (they are
meant to touch; on a moving object their dampers are off, the reaching law bringing
them onto the moving surface, which a damper measured on the polygon sampled
once a tick would push them off), the distal links' to a floor
(:data:`DISTAL_FLOOR`), and the fingertips' clearance is left out of the
reported minimum. Below the tracking
term, the redundancy keeps the links off the object
(:func:`~fcgrasp.manipulator.avoidance.null_space_clearance`). A capsule at
clearance ``<= 0`` ends the run with ``status = "collision"`` naming it, as does
a fingertip entering the object by more than the tolerance while it closes.
"""

from __future__ import annotations

import math

import numpy as np

from .avoidance import damped_velocity, null_space_clearance
from .clearance import clearances, distance_gradients
from .reaching import lyapunov
from .results import ReachRun

__all__ = ["Source", "pairing", "pursue", "STALL_DECREASE", "STALL_TIME", "SINGULAR_STALL"]

#: The distal links' safe distance while the fingertips close, as a fraction of how far
#: the fingertip's disk stands out of its link (``fingertip_radius - link_radius``).
DISTAL_FLOOR = 0.1
#: ``V_s`` falling by less than this fraction over :data:`STALL_TIME` is a stall.
STALL_DECREASE = 1e-3
#: Seconds over which a stall is judged.
STALL_TIME = 1.0
#: ``sigma_min / sigma_max`` of ``[J1; J2]`` below this at a stall: a singular posture.
SINGULAR_STALL = 1e-2


def pairing(tips, contacts) -> tuple:
    """The finger for contact 1 and contact 2: the pairing of smaller squared distance."""
    straight = np.sum((tips - contacts) ** 2)
    crossed = np.sum((tips[::-1] - contacts) ** 2)
    return (0, 1) if straight <= crossed else (1, 0)


class Source:
    """Per tick: the contacts ``p*`` and normals, the grasp aimed at, readiness, the object.

    Each argument is a function of the tick ``k``; ``normals`` and
    ``goal_normals`` return ``(2, 2)`` inward unit normals; ``polygon`` the
    object's outline ``(E, 2)`` at that tick (``None``: no collision terms);
    ``outline`` what is recorded for an animation (moving objects).
    """

    def __init__(self, reference, goal, ready, *, normals, goal_normals, polygon=None,
                 outline=None):
        self.reference, self.goal, self.ready = reference, goal, ready
        self.normals, self.goal_normals = normals, goal_normals
        self._polygon, self._outline = polygon, outline

    def polygon(self, k):
        return None if self._polygon is None else self._polygon(k)

    def outline(self, k):
        return None if self._outline is None else self._outline(k)


def _centres(points, normals, radius, offset):
    return points - (radius + offset) * normals


class _Rec:
    def __init__(self):
        self.d = {k: [] for k in ("q", "tips", "ref", "goal", "V", "sat", "frozen", "outline",
                                  "clear", "clear_at", "off", "active")}

    def add(self, **kw):
        for k, v in kw.items():
            self.d[k].append(v)


def pursue(robot, law, source: Source, *, dt: float, tolerance: float, hold: bool,
           max_steps: int, scheme: str, pair_with=None, avoidance=None) -> ReachRun:
    """The loop of one scheme (module docstring; the schemes in
    :mod:`~fcgrasp.manipulator.simulation`).

    ``pair_with`` (2, 2): the contacts the fingers are paired with; default
    those known when the arm starts. ``avoidance``: an
    :class:`~fcgrasp.manipulator.avoidance.Avoidance`, or ``None`` for no
    collision terms and no approach phase.
    """
    q = robot.initial_posture.copy()
    rt = robot.fingertip_radius
    c = 0.0 if avoidance is None else avoidance.clearance
    started = not hold
    order = (0, 1)
    if pair_with is not None:
        order = pairing(robot.fingertips(q), pair_with)
    elif started:
        order = pairing(robot.fingertips(q), source.reference(0))
    start_step, ready_step, approach_step = (0 if started else None), None, None
    window = max(int(round(STALL_TIME / dt)), 10)
    rec = _Rec()
    status, reason, reached_at, hit = "timeout", "", None, None
    names = None
    off, approaching = c, False
    m1, m2 = robot.n_finger
    distal = [robot.n_arm + m1, robot.n_arm + m1 + m2]  # capsule index of each distal link
    # a distal link lying along a flat face beside its touching fingertip stands rt - rl off it:
    # while closing, it keeps DISTAL_FLOOR of that (only the fingertips are meant to touch)
    floor = DISTAL_FLOOR * max(0.0, rt - robot.link_radius)
    k = 0
    while True:
        ready = source.ready(k)
        if ready and ready_step is None:
            ready_step = k
        if not started and ready:
            started, start_step = True, k
            if pair_with is None:
                order = pairing(robot.fingertips(q), source.goal(k))
        ref = _centres(source.reference(k), source.normals(k), rt, off)
        goal_pts, goal_n = source.goal(k), source.goal_normals(k)
        pre = _centres(goal_pts, goal_n, rt, off)
        target = _centres(goal_pts, goal_n, rt, 0.0)
        tips = robot.fingertips(q)[list(order)]
        poly = source.polygon(k) if avoidance is not None else None
        clear = None
        if poly is not None:
            names, clear, on_seg, on_poly, piv = clearances(robot, q, poly)
            considered = np.ones(len(names), dtype=bool)
            if approaching:
                considered[-2:] = False
            j = int(np.argmin(np.where(considered, clear, np.inf)))
            rec.add(clear=float(clear[j]), clear_at=j)
            if clear[j] <= 0.0:
                status, hit = "collision", (names[j], float(clear[j]))
            elif approaching and clear[-2:].min() < -tolerance:
                j = len(names) - 2 + int(np.argmin(clear[-2:]))
                status, hit = "collision", (names[j], float(clear[j]))
        else:
            rec.add(clear=math.inf, clear_at=-1)
        rec.add(q=q.copy(), tips=tips, ref=ref, goal=target, V=float(lyapunov(tips - ref)),
                outline=source.outline(k), off=off)
        done = hit is not None or k >= max_steps
        if not done and ready and off == 0.0 and \
                np.linalg.norm(tips - target, axis=1).max() <= tolerance:
            status, reached_at, done = "reached", k, True
        if not done and started and ready_step is not None and not approaching \
                and k - max(ready_step, start_step) >= window:
            if rec.d["V"][-1] > (1.0 - STALL_DECREASE) * rec.d["V"][k - window]:
                status, done = "stalled", True
        if done:
            rec.add(sat=False, frozen=np.zeros(robot.nq, dtype=bool),
                    active=np.zeros(0 if names is None else len(names), dtype=bool))
            break
        if ready and not approaching and np.linalg.norm(tips - pre, axis=1).max() <= tolerance:
            approaching, approach_step = True, k
        off_next = max(0.0, off - avoidance.approach_speed * dt) if approaching and c else off
        if started:
            nxt = _centres(source.reference(k + 1), source.normals(k + 1), rt, off_next)
            q_new, info = law.step(robot, q, ref, nxt, dt, order=order)
            active = np.zeros(0 if names is None else len(names), dtype=bool)
            if clear is not None:
                use = np.ones(len(names), dtype=bool)
                grads = distance_gradients(on_seg, on_poly, piv, robot.nq)
                safe = np.full(len(names), avoidance.safe)
                poly_next = source.polygon(k + 1)
                drift = None
                if poly_next is not poly:  # a moving object: its own rate at each capsule
                    drift = (clearances(robot, q, poly_next)[1] - clear) / dt
                if approaching:  # the fingertips close onto the contacts, the distal links
                    safe[distal] = np.maximum(safe[distal] * off / c, floor)  # to a floor
                    if drift is None:  # d_safe to 0: the arm cannot press one tip in
                        safe[-2:] *= off / c
                    else:  # they follow the moving surface: the reaching law alone
                        use[-2:] = False
                q_task = info["q_dot"]
                if avoidance.null_gain > 0.0:
                    links = slice(0, len(names) - 2)  # the fingertips are the task itself
                    q_null = null_space_clearance(
                        robot.stacked_jacobian(q), grads[links], clear[links],
                        reach=2.0 * avoidance.activation, gain=avoidance.null_gain,
                        scale=robot.scale, free=~info["frozen"])
                    # the lowest priority: only the joint speed the tracking term leaves
                    room = robot.max_joint_speed - float(np.max(np.abs(q_task)))
                    peak = float(np.max(np.abs(q_null)))
                    if peak > 0.0:
                        q_task = q_task + q_null * (max(0.0, min(1.0, room / peak)))
                qd, act = damped_velocity(q_task, grads[use], clear[use],
                                          safe=safe[use], activation=avoidance.activation,
                                          gain=avoidance.gain, eps=(1e-3 * robot.scale) ** 2,
                                          free=~info["frozen"],
                                          drift=None if drift is None else drift[use])
                active[np.nonzero(use)[0][act]] = True
                if act.any() or q_task is not info["q_dot"]:
                    peak = float(np.max(np.abs(qd)))
                    if peak > robot.max_joint_speed:
                        qd = qd * (robot.max_joint_speed / peak)
                    q_new = robot.clip(q + dt * qd)
            q = q_new
            rec.add(sat=info["saturated"], frozen=info["frozen"], active=active)
            off = off_next
        else:
            rec.add(sat=False, frozen=np.zeros(robot.nq, dtype=bool),
                    active=np.zeros(0 if names is None else len(names), dtype=bool))
        k += 1
    return _run(robot, law, rec.d, dt=dt, k=k, order=order, status=status, hit=hit,
                reached_at=reached_at, start_step=start_step, ready_step=ready_step,
                approach_step=approach_step, tolerance=tolerance, scheme=scheme, names=names,
                clearance=c)


def _run(robot, law, rec, *, dt, k, order, status, hit, reached_at, start_step, ready_step,
         approach_step, tolerance, scheme, names, clearance) -> ReachRun:
    """The recorded loop as a :class:`ReachRun`, with its status and reason."""
    t = dt * np.arange(k + 1)
    tips, refs, goals = (np.array(rec[x]) for x in ("tips", "ref", "goal"))
    track = np.linalg.norm(tips - refs, axis=2)
    grasp_err = np.linalg.norm(tips - goals, axis=2)
    caught = np.nonzero(track.max(axis=1) <= tolerance)[0]
    max_track = float(track[caught[0]:].max()) if caught.size else None
    q_end = rec["q"][-1]
    clear = np.array(rec["clear"], dtype=float)
    active = rec["active"]
    if status == "reached":
        reason = (f"both fingertips within {tolerance:.3g} of the grasp at "
                  f"t = {t[reached_at]:.3f} s")
    elif status == "collision":
        reason = (f"{hit[0]} enters the object (clearance {hit[1]:.3g}) at t = {t[-1]:.3f} s; "
                  "the collision terms could not keep it out")
    else:
        status, reason = diagnose(robot, law, q_end, goals[-1], order, status, tolerance,
                                  grasp_err[-1], t[-1], ready_step is not None)
        blockers = sorted({names[j] for a in active[-10:] for j in np.nonzero(a)[0]}) \
            if names is not None else []
        if blockers and status in ("stalled", "timeout"):
            reason += f"; held off the object by {', '.join(blockers)}"
    outlines = np.array(rec["outline"]) if rec["outline"][0] is not None else None
    at = np.array(rec["clear_at"], dtype=int)
    return ReachRun(
        scheme=scheme, status=status, reason=reason,
        time_to_grasp_s=None if reached_at is None else float(t[reached_at]),
        synthesis_time_s=float(dt * ready_step) if ready_step is not None else float("nan"),
        start_time_s=float(dt * start_step) if start_step is not None else float("nan"),
        t=t, q=np.array(rec["q"]), fingertips=tips, references=refs, goals=goals,
        V=np.array(rec["V"]), tracking_error=track, grasp_error=grasp_err,
        saturated=np.array(rec["sat"], dtype=bool), frozen=np.array(rec["frozen"], dtype=bool),
        fingers=tuple(int(i) for i in order), max_tracking_error=max_track, outlines=outlines,
        clearance=clear, clearance_capsule=tuple(names[j] if j >= 0 else "" for j in at)
        if names is not None else None,
        approach_offset=np.array(rec["off"], dtype=float), pre_contact=clearance,
        approach_start_s=None if approach_step is None else float(dt * approach_step))


def diagnose(robot, law, q, goal, order, stop, tolerance, error, t_end, ready):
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
