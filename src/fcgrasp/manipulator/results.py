"""Results of a reach: one :class:`ReachRun` per scheme, gathered in a :class:`ReachResult`.

:func:`fcgrasp.manipulator.reach` and :func:`~fcgrasp.manipulator.reach_moving`
return a :class:`ReachResult`: the synchronised run, its sequential baseline,
and the grasp they went for. Failures are values: ``status`` is one of
:data:`REACH_STATUSES`, ``reason`` one sentence on how the run ended. Arrays
follow ``docs/conventions.md`` (trajectories ``(T, ...)``, points ``(x, y)``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .reaching import ReachingLaw
from .robot import ArmHand

__all__ = ["ReachRun", "ReachResult", "REACH_STATUSES"]

#: Status values of a reach.
REACH_STATUSES = ("reached", "unreachable", "joint_limits", "collision", "singular", "stalled",
                  "timeout", "no_grasp")


@dataclass(frozen=True)
class ReachRun:
    """One simulated reach: the arm's motion, sampled at every tick.

    Attributes
    ----------
    scheme : str
        ``"synchronised"`` or ``"sequential"``.
    status : str
        One of :data:`REACH_STATUSES` (``"no_grasp"`` is set on the result, not here).
    reason : str
        One sentence on how the run ended.
    time_to_grasp_s : float or None
        When both fingertips were first within the tolerance of the final
        grasp, the grasp being final; ``None`` if never.
    synthesis_time_s : float
        When the grasp became final (synthesis iterations times ``dt``, or
        the first tick the tracked grasp was ready).
    start_time_s : float
        When the arm started moving (0, or the synthesis time for the sequential scheme).
    t : ndarray of shape (T,)
        Tick times, seconds.
    q : ndarray of shape (T, nq)
        Joint angles, radians.
    fingertips : ndarray of shape (T, 2, 2)
        The fingertips in *contact* order: row ``i`` is the finger pursuing contact ``i + 1``.
    references : ndarray of shape (T, 2, 2)
        ``p1*, p2*`` at every tick (the sequential scheme: the final grasp).
    goals : ndarray of shape (T, 2, 2)
        The grasp the fingertips are measured against (the final grasp; for a
        moving object the tracked contacts).
    V : ndarray of shape (T,)
        ``V_s`` of eq. (24) against the references.
    tracking_error : ndarray of shape (T, 2)
        ``|f_i - p_i*|``.
    grasp_error : ndarray of shape (T, 2)
        ``|f_i - goal_i|``.
    saturated : ndarray of bool, shape (T,)
        The joint-speed bound scaled ``q_dot`` down at that tick.
    frozen : ndarray of bool, shape (T, nq)
        Joints held at a limit at that tick.
    fingers : tuple of int
        The finger (0 or 1) pursuing contact 1 and contact 2.
    max_tracking_error : float or None
        Largest ``max_i |f_i - p_i*|`` after the fingertips first caught up
        with their references (both within the tolerance) -- the approach from
        the initial posture is not a tracking error; ``None`` if they never
        caught up.
    outlines : ndarray of shape (T, N, 2) or None
        The object's outline at every tick, for a moving object.
    clearance : ndarray of shape (T,) or None
        The smallest clearance of the links, palm, fingers and (until they
        close on their contacts) fingertips at every tick
        (:mod:`~fcgrasp.manipulator.clearance`); ``inf`` without collision terms.
    clearance_capsule : tuple of str or None
        The capsule of that smallest clearance, per tick.
    approach_offset : ndarray of shape (T,) or None
        How far outside its contact (along the normal) each fingertip's target stood.
    pre_contact : float
        The approach length: the pre-contact points stand this far out.
    approach_start_s : float or None
        When both fingertips were at their pre-contact points and began to close.
    """

    scheme: str
    status: str
    reason: str
    time_to_grasp_s: float | None
    synthesis_time_s: float
    start_time_s: float
    t: np.ndarray = field(repr=False)
    q: np.ndarray = field(repr=False)
    fingertips: np.ndarray = field(repr=False)
    references: np.ndarray = field(repr=False)
    goals: np.ndarray = field(repr=False)
    V: np.ndarray = field(repr=False)
    tracking_error: np.ndarray = field(repr=False)
    grasp_error: np.ndarray = field(repr=False)
    saturated: np.ndarray = field(repr=False)
    frozen: np.ndarray = field(repr=False)
    fingers: tuple = (0, 1)
    max_tracking_error: float | None = None
    outlines: np.ndarray | None = field(default=None, repr=False)
    clearance: np.ndarray | None = field(default=None, repr=False)
    clearance_capsule: tuple | None = field(default=None, repr=False)
    approach_offset: np.ndarray | None = field(default=None, repr=False)
    pre_contact: float = 0.0
    approach_start_s: float | None = None

    def __post_init__(self):
        for name in ("t", "q", "fingertips", "references", "goals", "V", "tracking_error",
                     "grasp_error", "saturated", "frozen", "outlines", "clearance",
                     "approach_offset"):
            value = getattr(self, name)
            if value is None:
                continue
            arr = np.array(value)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    @property
    def reached(self) -> bool:
        """bool: both fingertips arrived at the final grasp."""
        return self.status == "reached"

    @property
    def fingertips_final(self) -> np.ndarray:
        """ndarray of shape (2, 2): the fingertips at the end, in contact order."""
        return self.fingertips[-1]

    @property
    def q_final(self) -> np.ndarray:
        """ndarray of shape (nq,): the joint angles at the end (radians, robot order)."""
        return self.q[-1]

    @property
    def min_clearance(self) -> float | None:
        """float or None: the smallest clearance over the run (``None``: no collision terms)."""
        if self.clearance is None or not np.isfinite(self.clearance).any():
            return None
        return float(np.min(self.clearance))

    @property
    def min_clearance_capsule(self) -> str | None:
        """str or None: the capsule of :attr:`min_clearance`."""
        if self.min_clearance is None or not self.clearance_capsule:
            return None
        return self.clearance_capsule[int(np.argmin(self.clearance))]


@dataclass(frozen=True)
class ReachResult:
    """A synchronised reach of a synthesised grasp, with its sequential baseline.

    Attributes
    ----------
    status : str
        ``"reached"``, ``"unreachable"``, ``"joint_limits"``, ``"singular"``,
        ``"stalled"``, ``"timeout"`` (of the synchronised run) or
        ``"no_grasp"`` (the synthesis found no force-closure grasp; the arm
        went for the closest pair).
    reason : str
    grasp : Grasp or None
        The synthesised grasp (``None`` for a moving object; see ``final_frame``).
    robot : ArmHand
    contour : Contour
        The object (for a moving object: at ``t = 0``).
    synchronised : ReachRun
    sequential : ReachRun or None
    dt : float
        Sampling time, seconds.
    tolerance : float
        Reach tolerance (object units).
    law : ReachingLaw
    final_frame : object or None
        The tracker's last frame, for a moving object.
    rejected : tuple of dict
        The grasps the reach did not go for, and why (``fractions``, ``reason``):
        beyond the hand's opening, not fitting its fingertips, not force closure
        on the input, or reached later (or not at all) by the arm.
    sequential_grasp : Grasp or None
        The grasp the sequential baseline went for: among the same candidates, the
        one it reaches first (``None`` without a baseline, or for a moving object).
    """

    status: str
    reason: str
    grasp: object = field(repr=False)
    robot: ArmHand = field(repr=False)
    contour: object = field(repr=False)
    synchronised: ReachRun = field(repr=False)
    sequential: ReachRun | None = field(repr=False)
    dt: float
    tolerance: float
    law: ReachingLaw = field(repr=False)
    final_frame: object = field(default=None, repr=False)
    rejected: tuple = field(default=(), repr=False)
    sequential_grasp: object = field(default=None, repr=False)

    @property
    def reached(self) -> bool:
        """bool: the synchronised run reached a force-closure grasp."""
        return self.status == "reached"

    @property
    def time_to_grasp_s(self) -> float | None:
        """float or None: time to grasp of the synchronised scheme, synthesis included."""
        return self.synchronised.time_to_grasp_s

    @property
    def sequential_time_to_grasp_s(self) -> float | None:
        """float or None: time to grasp of the sequential baseline, synthesis included."""
        return None if self.sequential is None else self.sequential.time_to_grasp_s

    @property
    def max_tracking_error(self) -> float | None:
        """float or None: see :attr:`ReachRun.max_tracking_error` (synchronised run)."""
        return self.synchronised.max_tracking_error

    @property
    def fingertips_final(self) -> np.ndarray:
        """ndarray of shape (2, 2): fingertips at the end, in contact order."""
        return self.synchronised.fingertips_final

    def to_dict(self) -> dict:
        """JSON-ready summary, as written by ``fcgrasp reach --json``.

        Keys: ``status``, ``reason``, ``grasp`` (as ``fcgrasp synth --json``; for a
        moving object the tracker's last frame),
        ``fingertips_final`` ``[[x, y], [x, y]]`` (the fingertips on contact 1 and
        contact 2), ``time_to_grasp_s``, ``sequential_time_to_grasp_s``,
        ``max_tracking_error`` (``null`` when not reached / never caught up),
        ``synthesis_time_s``, ``time_saved_s``, ``tracking_error_at_synthesis_end``,
        ``sequential_status``, ``sequential_grasp_fractions`` (the contacts, as
        perimeter fractions, of the grasp the baseline went for),
        ``fingers`` (finger 1 or 2 on contact 1 and 2),
        ``dt_s``, ``tolerance``, ``reaching_law``, ``robot`` (as a robot file),
        ``joints_final_deg`` (the final joint angles in the robot file's joint order,
        ``joint_names``), ``min_clearance`` and ``min_clearance_link`` (the smallest
        clearance of the links, palm, fingers and closing fingertips over the
        synchronised run, and where), ``approach`` (per contact: ``finger``,
        ``pre_contact``, ``length``, ``start_s``, ``normal_distance`` -- the fingertip
        surface's distance from the contact along the normal at the end -- and
        ``direction_error_deg`` of the closing motion from the inward normal) and
        ``rejected`` (the grasps not gone for, and why). ``fingertips_final`` are the
        fingertips' centres, ``fingertip_radius`` off the contacts.
        """
        sync, seq = self.synchronised, self.sequential

        def num(x):  # times are multiples of dt: drop the float noise of k * dt
            return None if x is None or not math.isfinite(x) else round(float(x), 9)

        saved = None
        if self.time_to_grasp_s is not None and self.sequential_time_to_grasp_s is not None:
            saved = self.sequential_time_to_grasp_s - self.time_to_grasp_s
        k = int(np.searchsorted(sync.t, sync.synthesis_time_s - 1e-9 * self.dt))
        lag = None
        if k < sync.t.shape[0]:
            lag = float(sync.tracking_error[k].max())
        if self.grasp is not None:
            grasp = self.grasp.to_dict()
        else:  # a moving object: the tracker's last frame, as ``fcgrasp track`` writes it
            grasp = {} if self.final_frame is None else self.final_frame.to_dict()
        return {
            "status": self.status,
            "reason": self.reason,
            "grasp": grasp,
            "fingertips_final": [[float(v) for v in p] for p in self.fingertips_final],
            "time_to_grasp_s": num(self.time_to_grasp_s),
            "sequential_time_to_grasp_s": num(self.sequential_time_to_grasp_s),
            "max_tracking_error": num(self.max_tracking_error),
            "synthesis_time_s": num(sync.synthesis_time_s),
            "time_saved_s": num(saved),
            "tracking_error_at_synthesis_end": lag,
            "sequential_status": None if seq is None else seq.status,
            "sequential_grasp_fractions": None if self.sequential_grasp is None else
            [float(v) for v in self.sequential_grasp.fractions],
            "fingers": [int(f) + 1 for f in sync.fingers],
            "dt_s": float(self.dt),
            "tolerance": float(self.tolerance),
            "reaching_law": {"metric": self.law.metric, "gain": self.law.rate,
                             "damping": float(self.law.damping)},
            "robot": self.robot.to_dict(),
            "joints_final_deg": [math.degrees(float(v)) for v in sync.q_final],
            "joint_names": list(self.robot.joint_names),
            "min_clearance": num(sync.min_clearance),
            "min_clearance_link": sync.min_clearance_capsule,
            "sequential_min_clearance": None if seq is None else num(seq.min_clearance),
            "approach": self._approach(),
            "rejected": [dict(r) for r in self.rejected],
        }

    def _approach(self) -> list:
        """Per contact: the finger, its pre-contact point and how it arrived along the normal."""
        sync = self.synchronised
        if self.grasp is not None:
            points, normals = self.grasp.points, self.grasp.normals
        elif self.final_frame is not None:
            points, normals = self.final_frame.points, self.final_frame.normals
        else:
            return []
        points, normals = np.asarray(points, float), np.asarray(normals, float)
        rt = self.robot.fingertip_radius
        k0 = None if sync.approach_start_s is None else \
            int(round(sync.approach_start_s / self.dt))
        out = []
        for i in range(2):
            n, p = normals[i], points[i]
            tip = sync.fingertips[-1, i]
            item = {"finger": int(sync.fingers[i]) + 1, "length": float(sync.pre_contact),
                    "pre_contact": [float(v) for v in p - (rt + sync.pre_contact) * n],
                    "start_s": None if k0 is None else round(k0 * self.dt, 9),
                    # the fingertip surface's distance from its contact along the normal
                    "normal_distance": float(np.dot(p - tip, n) - rt),
                    "direction_error_deg": None}
            if k0 is not None and sync.reached:
                move = tip - sync.fingertips[k0, i]
                norm = float(np.linalg.norm(move))
                if norm > 0:
                    cosang = float(np.clip(np.dot(move, n) / norm, -1.0, 1.0))
                    item["direction_error_deg"] = math.degrees(math.acos(cosang))
            out.append(item)
        return out

    def plot(self, **kwargs):
        """Scene, tracking errors, ``V_s``: :func:`fcgrasp.plots.manipulator.plot_reach`."""
        from ..plots.manipulator import plot_reach

        return plot_reach(self, **kwargs)
