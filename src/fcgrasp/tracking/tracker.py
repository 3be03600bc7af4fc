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

Steps 1-2 are one compiled call (:func:`_track_step`): a few microseconds a
frame (``benchmarks/bench_tracking.py``). Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numba
import numpy as np

from ..closure.constraints import (LOW_CURVATURE, MAX_OPENING, MIN_OPENING, _constraint_terms,
                                   build_constraints, kernel_arrays)
from ..closure.errors import _pair_from_frames, friction_half_angle
from ..closure.laws import COLLAPSED, STATUS_NAMES, _run_pair, get_law
from ..geometry.contour import Contour
from ..synthesis.result import Grasp
from ..synthesis.synthesize import (DEFAULT_STARTS, DEFAULT_TARGET_QUALITY, MIN_OPENING as
                                    _MIN_OPENING, STALL_STEP, spread_starts, synthesize)
from .carry import DEFAULT_CARRY_SAMPLES, _frame, _nearest_pair, check_samples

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

#: Hard constraints whose kernel parameters do not depend on the contour
#: (the others -- avoided arcs in fractions of L, the centroid -- are rebuilt each frame).
_CONTOUR_FREE = (MAX_OPENING, MIN_OPENING, LOW_CURVATURE)


@numba.njit(cache=True, inline="always")
def _violation_mask(ckind, cparam, s1, s2, x1, y1, t1x, t1y, k1, x2, y2, t2x, t2y, k2, curve):
    mask = 0
    for i in range(ckind.shape[0]):
        if _constraint_terms(ckind[i], cparam[i], s1, s2, x1, y1, t1x, t1y, k1, x2, y2, t2x,
                             t2y, k2, curve)[3]:
            mask |= 1 << i
    return mask


_CFG = 18  # length of the kernel's configuration array


@numba.njit(cache=True)
def _track_step(q, curve, cfg, ckind, cparam, cgain, out):
    """Carry the contacts at world points ``q`` (2, 2) to ``curve`` and run the law.

    ``cfg`` (18,): the law's parameters as ``coef * R**power`` [0:5], [5:10],
    then target, good (radians), minimal opening and stall step (times ``R``),
    coarse samples, law code, iteration budget and ``alpha``. Fills ``out``
    (11, 2): rows ``s``, ``p1``, ``p2``, ``n1``, ``n2``, ``theta``, then (law
    status, iterations), (grasp at the end, grasp on arrival), (violated
    masks at the end and on arrival), (max theta on arrival, max theta at the
    end), (opening at the end, whether the carried contacts had run together).
    ``q`` is overwritten with the final points.
    """
    scale = curve[4] / (2.0 * np.pi)
    params = np.empty(5)
    for i in range(5):
        params[i] = cfg[i] * scale ** cfg[5 + i]
    min_d = cfg[12] * scale
    alpha = cfg[17]
    s1, s2 = _nearest_pair(q[0, 0], q[0, 1], q[1, 0], q[1, 1], curve, int(cfg[14]))
    # the law records its start -- the carried pair -- in row 0 of traj: theta and the
    # violated constraints on arrival without evaluating the pair again
    traj = np.empty((1, 5))
    a, b, status, it = _run_pair(s1, s2, curve, int(cfg[15]), params, cfg[10], min_d,
                                 cfg[13] * scale, int(cfg[16]), traj, ckind, cparam, cgain,
                                 cfg[11])
    arrival = max(traj[0, 2], traj[0, 3])
    amask = traj[0, 4]
    collapsed = status == COLLAPSED and it == 0  # the law refuses a pair closer than min_d
    arrived = arrival <= alpha and not collapsed and amask == 0.0
    x1, y1, t1x, t1y, k1 = _frame(a, curve)
    x2, y2, t2x, t2y, k2 = _frame(b, curve)
    phi1, phi2, _, _, _, _, d = _pair_from_frames(x1, y1, t1x, t1y, k1, x2, y2, t2x, t2y, k2)
    mask = _violation_mask(ckind, cparam, a, b, x1, y1, t1x, t1y, k1, x2, y2, t2x, t2y, k2,
                           curve)
    theta = max(abs(phi1), abs(phi2))
    out[0, 0] = a
    out[0, 1] = b
    out[1, 0] = x1
    out[1, 1] = y1
    out[2, 0] = x2
    out[2, 1] = y2
    out[3, 0] = -t1y  # inward normal n = (-tau_y, tau_x), eq. (3)
    out[3, 1] = t1x
    out[4, 0] = -t2y
    out[4, 1] = t2x
    out[5, 0] = abs(phi1)
    out[5, 1] = abs(phi2)
    out[6, 0] = status
    out[6, 1] = it
    # a grasp by geometry: the law's "collapsed" can also mean that its last trial
    # step was refused for running the contacts together, from a pair still apart
    out[7, 0] = theta <= alpha and d >= min_d and mask == 0
    out[7, 1] = arrived
    out[8, 0] = mask
    out[8, 1] = amask
    out[9, 0] = arrival
    out[9, 1] = theta
    out[10, 0] = d
    out[10, 1] = collapsed
    q[0, 0] = x1
    q[0, 1] = y1
    q[1, 0] = x2
    q[1, 1] = y2


def _law_config(law):
    """``coef, power`` with ``law.kernel_params(R) == coef * R**power``, or None."""
    _, p1 = law.kernel_params(1.0)
    _, p2 = law.kernel_params(2.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        power = np.where(p1 != 0.0, np.round(np.log2(np.abs(p2 / p1))), 0.0)
    power = np.nan_to_num(power)
    _, p3 = law.kernel_params(3.0)
    if not np.allclose(p1 * 3.0 ** power, p3, rtol=1e-12, atol=0.0):
        return None
    return p1, power


def _finite_or_none(value):
    return None if value is None or not math.isfinite(value) else float(value)


@dataclass(frozen=True)
class TrackFrame:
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

    @property
    def alpha(self) -> float:
        """float: half-angle of the friction cone, radians."""
        return math.atan(self.mu)

    @property
    def opening(self) -> float:
        """float: the finger opening ``|p1 - p2|``."""
        return float(math.hypot(*(self.points[0] - self.points[1])))

    @property
    def fractions(self) -> np.ndarray:
        """ndarray of shape (2,): ``s / L`` on this frame's contour."""
        return self.s / self.contour.length

    def contacts(self) -> list[dict]:
        """The two contacts as in ``fcgrasp synth``'s JSON (``s``, ``fraction``, ``point``,
        ``normal``, ``theta_deg``)."""
        length = self.contour.length
        return [{"s": float(self.s[i]), "fraction": float(self.s[i] / length),
                 "point": [float(v) for v in self.points[i]],
                 "normal": [float(v) for v in self.normals[i]],
                 "theta_deg": math.degrees(float(self.theta[i]))} for i in range(2)]

    def to_dict(self) -> dict:
        """A JSON-ready summary (degrees for angles; NaN as ``None``)."""
        return {"frame": int(self.index), "status": self.status, "reason": self.reason,
                "force_closure": bool(self.force_closure), "quality": float(self.quality),
                "recovered": bool(self.recovered), "iterations": int(self.iterations),
                "control_status": self.control_status,
                "arrival_quality": _finite_or_none(self.arrival_quality),
                "opening": self.opening, "elapsed_ms": 1e3 * float(self.elapsed_s),
                "mu": float(self.mu), "alpha_deg": math.degrees(self.alpha),
                "contour": {"length": float(self.contour.length),
                            "harmonics": int(self.contour.harmonics)},
                "contacts": self.contacts(), "violated": list(self.violated)}


def _check_contour(contour, name="contour"):
    if not isinstance(contour, Contour):
        raise ValueError(f"{name}: expected a Contour, got {type(contour).__name__}")
    return contour


def _check_int(value, name, low):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise ValueError(f"{name}: expected an integer >= {low}, got {value!r}")
    return int(value)


_NEW = object.__new__
_SET = object.__setattr__


def _new_frame(fields: dict) -> TrackFrame:
    """A TrackFrame from a dict of all its fields, without the dataclass ``__init__``
    (its 17 frozen ``setattr`` calls cost about as much as the control update)."""
    frame = _NEW(TrackFrame)
    _SET(frame, "__dict__", fields)
    return frame


class Tracker:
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

    def __init__(self, contour, *, mu: float, start=None, iterations_per_frame: int = 1,
                 law=None, target_quality: float = DEFAULT_TARGET_QUALITY,
                 max_opening: float | None = None, opening_goal: float | None = None,
                 min_opening: float | None = None, prefer_center: bool = False,
                 prefer_flat: bool = False, avoid=None, constraints=None, recover: bool = True,
                 starts: int = DEFAULT_STARTS, carry_samples: int = DEFAULT_CARRY_SAMPLES,
                 history: int | None = None):
        _check_contour(contour)
        self._alpha = friction_half_angle(mu)
        self._mu = float(mu)
        self._law = get_law(law)
        if isinstance(target_quality, bool) or not isinstance(target_quality, (int, float)) \
                or not (0.0 <= target_quality < 1.0):
            raise ValueError(f"target_quality: expected a number in [0, 1), got {target_quality!r}")
        self._target_quality = float(target_quality)
        self._target = self._alpha * (1.0 - self._target_quality)
        self._ipf = _check_int(iterations_per_frame, "iterations_per_frame", 0)
        self._constraints = tuple(build_constraints(
            constraints=constraints, max_opening=max_opening, opening_goal=opening_goal,
            min_opening=min_opening, prefer_center=prefer_center, prefer_flat=prefer_flat,
            avoid=avoid))
        self._hard = tuple(c for c in self._constraints if c.hard)
        self._per_frame_constraints = any(c.kind not in _CONTOUR_FREE for c in self._hard)
        self._carray = kernel_arrays(self._hard, contour)
        if not isinstance(recover, bool):
            raise ValueError(f"recover: expected True or False, got {recover!r}")
        self._recover = recover
        self._starts = _check_int(starts, "starts", 1)
        self._samples = check_samples(carry_samples)
        if history is not None:
            history = _check_int(history, "history", 1)
        self._history = history
        # the kernel's configuration (see _track_step)
        self._cfg = np.zeros(_CFG)
        config = _law_config(self._law)
        self._law_pow = None if config is None else config[1]
        if config is not None:
            self._cfg[0:5], self._cfg[5:10] = config
        self._cfg[10:18] = (self._target, self._target, _MIN_OPENING,
                            STALL_STEP[self._law.name], self._samples,
                            self._law.kernel_params(1.0)[0], self._ipf, self._alpha)
        self._q = np.zeros((2, 2))
        self._frames: list[TrackFrame] = []
        self._count = 0
        self._first(contour, start)

    # ------------------------------------------------------------ properties
    @property
    def frames(self) -> list:
        """list of TrackFrame: the frames so far (the last ``history`` of them)."""
        return self._frames

    @property
    def frame(self) -> TrackFrame:
        """TrackFrame: the latest frame."""
        return self._frames[-1]

    @property
    def mu(self) -> float:
        """float: the friction coefficient."""
        return self._mu

    @property
    def alpha(self) -> float:
        """float: half-angle of the friction cone, radians."""
        return self._alpha

    @property
    def iterations_per_frame(self) -> int:
        """int: the control budget of a frame."""
        return self._ipf

    @property
    def law(self):
        """The control law instance."""
        return self._law

    @property
    def constraints(self) -> tuple:
        """tuple of Constraint: hard and soft, as in synthesis."""
        return self._constraints

    # ------------------------------------------------------------- tracking
    def update(self, contour) -> TrackFrame:
        """Carry the grasp to the next frame's contour and control it.

        Parameters
        ----------
        contour : Contour
            The new frame's contour, in the same world coordinates.

        Returns
        -------
        TrackFrame
            Also appended to :attr:`frames`.
        """
        t0 = time.perf_counter()
        _check_contour(contour)
        return self._append(self._step(contour, t0))

    def _step(self, contour, t0) -> TrackFrame:
        if self._law_pow is None:  # a law whose parameters are not powers of R
            self._cfg[0:5] = self._law.kernel_params(contour.scale)[1]
        if self._per_frame_constraints:
            self._carray = kernel_arrays(self._hard, contour)
        out = np.empty((11, 2))
        _track_step(self._q, contour.kernel_args, self._cfg, *self._carray, out)
        out.setflags(write=False)
        law_status, iterations, fc, arrived, mask, _, arrival, theta_max, opening, _ = \
            out[6:].ravel().tolist()
        alpha = self._alpha
        iterations = int(iterations)
        arrival_quality = (alpha - arrival) / alpha
        status = "tracking"
        reason = "force closure kept"
        if not fc:
            why = self._why_not(mask, theta_max, opening / contour.scale)
            if self._recover:
                grasp = self._resynthesize(contour, out[0])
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
        return _new_frame({
            "index": self._count, "s": out[0], "points": out[1:3], "normals": out[3:5],
            "theta": out[5], "quality": (alpha - theta_max) / alpha, "force_closure": fc == 1.0,
            "status": status, "recovered": False, "elapsed_s": time.perf_counter() - t0,
            "contour": contour, "mu": self._mu, "iterations": iterations,
            "arrival_quality": arrival_quality, "control_status": STATUS_NAMES[int(law_status)],
            "reason": reason, "violated": self._names(mask) if mask else ()})

    def _names(self, mask) -> tuple:
        if mask == 0.0:
            return ()
        m = int(mask)
        return tuple(c.name for i, c in enumerate(self._hard) if m >> i & 1)

    def _why_not(self, mask, theta_max, opening) -> str:
        if opening < _MIN_OPENING:
            return "the contacts ran together"
        if mask != 0.0:
            return "violates " + ", ".join(self._names(mask))
        return (f"max theta {math.degrees(theta_max):.2f} deg > alpha "
                f"{math.degrees(self._alpha):.2f} deg")

    def _append(self, frame: TrackFrame) -> TrackFrame:
        self._frames.append(frame)
        if self._history is not None and len(self._frames) > self._history:
            del self._frames[0]
        self._count += 1
        return frame

    # ------------------------------------------------------------ synthesis
    def _synthesize(self, contour, **start):
        return synthesize(contour, mu=self._mu, law=self._law,
                          target_quality=self._target_quality, constraints=list(self._constraints),
                          **start)

    def _resynthesize(self, contour, s) -> Grasp:
        fractions = spread_starts(self._starts)
        tracked = np.mod(np.asarray(s) / contour.length, 1.0)
        gap = abs(tracked[0] - tracked[1])
        if min(gap, 1.0 - gap) > 1e-6 and np.all(tracked < 1.0):
            fractions = np.vstack([tracked, fractions])
        return self._synthesize(contour, starts=fractions)

    def _from_grasp(self, grasp: Grasp, status, recovered, t0, *, iterations=None,
                    arrival_quality=math.nan, reason=None) -> TrackFrame:
        out = np.empty((6, 2))
        out[0] = grasp.s
        out[1:3] = grasp.points
        out[3:5] = grasp.normals
        out[5] = grasp.theta
        out.setflags(write=False)
        self._q[:] = grasp.points
        violated = tuple(c["name"] for c in grasp.constraints
                         if not c["holds"] and c["name"] in grasp.hard_constraints)
        return TrackFrame(index=self._count, s=out[0], points=out[1:3], normals=out[3:5],
                          theta=out[5], quality=float(grasp.quality),
                          force_closure=bool(grasp.force_closure), status=status,
                          recovered=recovered, elapsed_s=time.perf_counter() - t0,
                          contour=grasp.contour, mu=self._mu,
                          iterations=grasp.iterations if iterations is None else iterations,
                          arrival_quality=arrival_quality, control_status="synthesis",
                          reason=reason or grasp.reason, violated=violated)

    def _first(self, contour, start) -> None:
        t0 = time.perf_counter()
        if isinstance(start, Grasp):
            self._q[:] = start.points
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
        return (f"Tracker(mu={self._mu:g}, law={self._law.name!r}, "
                f"iterations_per_frame={self._ipf}, frames={self._count})")


def check_tracker_options(*, mu: float, **options) -> None:
    """Raise the ``ValueError`` that :class:`Tracker` would raise for these options.

    Builds a tracker on a small circle (one start, no recovery), so that a
    stream can be refused before any of its frames is read.
    """
    from ..geometry.shapes import ellipse
    from ..synthesis.synthesize import _check_fractions

    probe = dict(options)
    start = probe.pop("start", None)
    if start is not None and not isinstance(start, Grasp):
        _check_fractions(start, "start")
    if not isinstance(probe.get("recover", True), bool):
        raise ValueError(f"recover: expected True or False, got {probe['recover']!r}")
    probe["recover"] = False
    Tracker(ellipse(1.0, 1.0, nodes=64), mu=mu, start=(0.0, 0.5), **probe)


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
