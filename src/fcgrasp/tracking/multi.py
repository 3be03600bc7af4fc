"""Tracking an ``n``-finger force-closure grasp while the object moves and deforms.

The ``n``-finger form of :class:`fcgrasp.tracking.Tracker` (``Tracker(..., fingers=N)``
builds one). Per frame the :class:`FingerTracker`

1. carries every contact to the point of the new contour nearest to where it was in the
   world (the compiled search of :mod:`fcgrasp.tracking.carry`), not by its old arc length;
2. runs ``iterations_per_frame`` iterations of the ``n``-contact law
   (:func:`fcgrasp._kernels.multi.run_fingers`: contacts up the soft-min of the
   Ferrari-Canny quality, eq. (Q2)) from there, under the hard constraints of synthesis
   (span, spacing, avoided arcs; collapsed contacts are never a grasp);
3. if the contacts are then not a grasp (``epsilon > 0``, every hard constraint, contacts
   apart) it says so and, with ``recover``, re-synthesises by multi-start
   (:func:`fcgrasp.synthesis.multi.synthesize_fingers`, the tracked contacts among the
   starts). The frame statuses are those of the two-finger tracker.

Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .. import checks
from .._kernels.curve import frames_batch
from .._kernels.multi import COLLAPSED, COLLAPSED_BIT, STATUS_NAMES, VIOLATED, run_fingers
from .._kernels.nearest import nearest_batch
from ..closure.constraints import build_constraints
from ..closure.fingers import FingerProblem
from ..geometry.contour import Contour
from ..synthesis.multi import DEFAULT_FINGER_STARTS, FingerGrasp, spread_tuples, synthesize_fingers
from ..synthesis.multi_brute import finger_seeds
from .base import FrameRecord, FrameValues, finite_or_none
from .carry import DEFAULT_CARRY_SAMPLES, check_samples

__all__ = ["FingerTracker", "FingerTrackFrame", "check_finger_tracker_options"]

#: Options of the two-finger tracker with no ``n``-finger meaning, and why.
_PAIR_ONLY = {"target_quality": "the quality m of a pair; give target_epsilon",
              "opening_goal": "a preference of pairs", "prefer_center": "a preference of pairs",
              "prefer_flat": "a preference of pairs"}


@dataclass(frozen=True)
class FingerTrackFrame(FrameValues):
    """The tracked ``n``-finger grasp on one frame's contour.

    The fields of :class:`fcgrasp.tracking.TrackFrame` for ``n`` contacts, with the
    Ferrari-Canny ``epsilon`` as the quality.

    Attributes
    ----------
    index : int
    s : ndarray of shape (n,)
        Arc lengths on this frame's contour, in ``[0, L)``.
    points, normals : ndarray of shape (n, 2)
        Contact points (world coordinates) and unit inward normals (rows).
    epsilon : float
        The Ferrari-Canny quality (Q1 of :mod:`fcgrasp._kernels.multi`) at the end of the
        frame; ``> 0`` iff force closure.
    force_closure : bool
        A grasp at the end of the frame: force closure, every hard constraint, contacts apart.
    status : str
        One of :data:`fcgrasp.tracking.FRAME_STATUSES`.
    recovered : bool
    elapsed_s : float
        Wall time of the tracker's work on the frame (carry, control, any re-synthesis).
    contour : Contour
    mu : float
    iterations : int
        Control iterations on the tracked contacts this frame.
    arrival_epsilon : float
        Epsilon of the carried contacts before control (NaN for a synthesised frame).
    control_status : str
        ``"converged"``, ``"max_iter"`` (the frame's budget), ``"stalled"``,
        ``"collapsed"``, ``"violated"`` or ``"synthesis"``.
    reason : str
    violated : tuple of str
    """

    index: int
    s: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    epsilon: float
    force_closure: bool
    status: str
    recovered: bool
    elapsed_s: float
    contour: object = field(repr=False)
    mu: float = 0.0
    iterations: int = 0
    arrival_epsilon: float = math.nan
    control_status: str = ""
    reason: str = ""
    violated: tuple = ()

    @property
    def fingers(self) -> int:
        """int: the number of contacts."""
        return int(self.s.shape[0])

    @property
    def quality(self) -> float:
        """float: the quality of an ``n``-finger grasp is ``epsilon``."""
        return self.epsilon

    @property
    def arrival_quality(self) -> float:
        """float: ``arrival_epsilon``."""
        return self.arrival_epsilon

    @property
    def theta(self) -> np.ndarray:
        """ndarray of shape (n,): NaN; the pair's errors (eq. (5)-(6)) have no meaning here."""
        return np.full(self.fingers, np.nan)

    @property
    def opening(self) -> float:
        """float: the span, the largest distance between two contacts."""
        d = self.points[:, None, :] - self.points[None, :, :]
        return float(np.sqrt((d * d).sum(axis=2)).max())

    def to_dict(self) -> dict:
        """A JSON-ready summary (NaN as ``None`` once written by the JSON writers)."""
        return {"frame": int(self.index), "status": self.status, "reason": self.reason,
                "force_closure": bool(self.force_closure), "fingers": self.fingers,
                "quality": float(self.epsilon), "epsilon": float(self.epsilon),
                "recovered": bool(self.recovered), "iterations": int(self.iterations),
                "control_status": self.control_status,
                "arrival_epsilon": finite_or_none(self.arrival_epsilon),
                "opening": self.opening, "elapsed_ms": 1e3 * float(self.elapsed_s),
                "mu": float(self.mu), "alpha_deg": math.degrees(self.alpha),
                "contour": {"length": float(self.contour.length),
                            "harmonics": int(self.contour.harmonics)},
                "contacts": self.contacts(), "violated": list(self.violated)}


def _frozen(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def _options(*, fingers, mu, start, iterations_per_frame, law, target_epsilon, recover,
             starts, carry_samples, history, max_opening, min_opening, avoid, constraints,
             **pair_only) -> dict:
    for name, value in pair_only.items():
        if name not in _PAIR_ONLY:
            raise TypeError(f"Tracker() got an unexpected keyword argument {name!r}")
        if value is not None and value is not False:
            raise ValueError(f"{name}: {_PAIR_ONLY[name]}; it has no form for {fingers} fingers")
    ipf = checks.integer(iterations_per_frame, "iterations_per_frame", low=0)
    problem = FingerProblem.build(
        fingers=fingers, mu=mu, law=law, max_iter=max(ipf, 1), target=target_epsilon,
        constraints=build_constraints(constraints=constraints, max_opening=max_opening,
                                      min_opening=min_opening, avoid=avoid))
    n = problem.fingers
    if start is not None and not isinstance(start, FingerGrasp):
        f = np.asarray(start, dtype=float)
        if f.shape != (n,) or not np.isfinite(f).all() or f.min() < 0.0 or f.max() >= 1.0:
            raise ValueError(f"start: expected {n} fractions of the perimeter in [0, 1), a "
                             f"FingerGrasp or None, got {start!r}")
    elif isinstance(start, FingerGrasp) and start.fingers != n:
        raise ValueError(f"start: a grasp of {start.fingers} fingers, expected {n}")
    return {"problem": problem, "iterations_per_frame": ipf,
            "recover": checks.boolean(recover, "recover"),
            "starts": checks.integer(starts, "starts"),
            "carry_samples": check_samples(carry_samples),
            "history": None if history is None else checks.integer(history, "history")}


def check_finger_tracker_options(*, fingers, mu, start=None, iterations_per_frame=1, law=None,
                                 target_epsilon=None, recover=True,
                                 starts=DEFAULT_FINGER_STARTS,
                                 carry_samples=DEFAULT_CARRY_SAMPLES, history=None,
                                 max_opening=None, min_opening=None, avoid=None,
                                 constraints=None, **pair_only) -> None:
    """Raise the ``ValueError`` that :class:`FingerTracker` would raise for these options,
    without a contour."""
    _options(fingers=fingers, mu=mu, start=start, iterations_per_frame=iterations_per_frame,
             law=law, target_epsilon=target_epsilon, recover=recover, starts=starts,
             carry_samples=carry_samples, history=history, max_opening=max_opening,
             min_opening=min_opening, avoid=avoid, constraints=constraints, **pair_only)


class FingerTracker(FrameRecord):
    """Keep an ``n``-finger force-closure grasp on a moving, deforming contour.

    Built by ``Tracker(contour, fingers=N, ...)`` for ``N > 2``.

    Parameters
    ----------
    contour : Contour
        The first frame's contour (frame 0).
    fingers : int
        ``3 <= fingers <=`` :data:`fcgrasp.closure.wrenches.MAX_FINGERS`.
    mu : float
    start : None, FingerGrasp or array_like of shape (fingers,)
        ``None``: a multi-start synthesis on ``contour``; a :class:`FingerGrasp`: its points
        are carried to ``contour`` and controlled like any frame; fractions of the
        perimeter: a single-start synthesis from there (then, without a grasp and with
        ``recover``, a multi-start one).
    iterations_per_frame : int
        Iterations of the law per frame (0: carry only).
    law : {"lm", "gradient"}, optional
    target_epsilon : float, optional
        A frame's control stops once ``epsilon >= target_epsilon`` (default: it runs the
        frame's budget, or until the law stalls).
    max_opening, min_opening, avoid, constraints
        The hard constraints of :func:`fcgrasp.synthesis.multi.synthesize_fingers`, every
        frame (``avoid``: fractions of each frame's perimeter from its ``s = 0``).
    recover : bool
        Re-synthesise when a frame ends without a grasp.
    starts : int
        Spread starts of a (re-)synthesis, besides the coarse seeds and the tracked contacts.
    carry_samples : int
        Coarse samples of the nearest-point search (16, 32, 64, 128 or 256).
    history : int, optional
        Keep only the last ``history`` frames.
    """

    def __init__(self, contour, *, fingers: int, mu: float, start=None,
                 iterations_per_frame: int = 1, law=None, target_epsilon=None,
                 max_opening=None, min_opening=None, avoid=None, constraints=None,
                 recover: bool = True, starts: int = DEFAULT_FINGER_STARTS,
                 carry_samples: int = DEFAULT_CARRY_SAMPLES, history=None, **pair_only):
        checks.instance(contour, "contour", Contour)
        o = _options(fingers=fingers, mu=mu, start=start,
                     iterations_per_frame=iterations_per_frame, law=law,
                     target_epsilon=target_epsilon, recover=recover, starts=starts,
                     carry_samples=carry_samples, history=history, max_opening=max_opening,
                     min_opening=min_opening, avoid=avoid, constraints=constraints,
                     **pair_only)
        self._problem = o["problem"]
        self._ipf = o["iterations_per_frame"]
        self._recover = o["recover"]
        self._starts = o["starts"]
        self._samples = o["carry_samples"]
        self._history = o["history"]
        self._n = self._problem.fingers
        self._kernel = self._problem.kernel(contour, max_iter=self._ipf)
        self._arrival = np.empty((1, self._n + 3))  # run_fingers records the start's row
        self._q = np.zeros((self._n, 2))
        self._frames: list = []
        self._count = 0
        self._first(contour, start)

    @property
    def fingers(self) -> int:
        """int: the number of contacts."""
        return self._n

    def _step(self, contour, t0) -> FingerTrackFrame:
        n = self._n
        curve = contour.curve
        if self._problem.arcs:  # avoided arcs are fractions of each frame's perimeter
            self._kernel = self._problem.kernel(contour, max_iter=self._ipf)
        s0 = nearest_batch(self._q, curve, self._samples)
        out = np.empty(n)
        st, it, eps, mask = run_fingers(s0, curve, np.ascontiguousarray(contour.centroid),
                                        self._kernel, self._arrival, out)
        arrival = float(self._arrival[0, n])
        arrived = arrival > 0.0 and st not in (COLLAPSED, VIOLATED)
        grasp = eps > 0.0 and mask == 0
        violated = self._problem.violated_names(mask)
        status, reason = "tracking", "force closure kept"
        if not grasp:
            why = ("the contacts ran together" if st == COLLAPSED or mask & COLLAPSED_BIT else
                   f"violates {', '.join(violated)}" if violated else
                   f"epsilon {eps:.4f} <= 0")
            if self._recover:
                g = self._search(contour, out)
                if g.force_closure:
                    return self._from_grasp(
                        g, "resynthesized", True, t0, iterations=it, arrival=arrival,
                        reason=f"force closure lost ({why}) after {it} iterations; "
                        f"re-synthesised from {g.n_starts} starts: epsilon = {g.epsilon:.4f}")
                why += f"; re-synthesis from {g.n_starts} starts found no grasp ({g.status})"
            status, reason = "lost", f"no grasp after {it} iterations: {why}"
        elif not arrived:
            status = "regained"
            reason = (f"force closure lost on arrival (epsilon = {arrival:.4f}), regained in "
                      f"{it} iterations")
        fr = frames_batch(out, curve)
        points = _frozen(fr[:, :2])
        self._q = np.ascontiguousarray(points)
        return FingerTrackFrame(
            index=self._count, s=_frozen(out), points=points,
            normals=_frozen(np.column_stack([-fr[:, 3], fr[:, 2]])), epsilon=float(eps),
            force_closure=bool(grasp), status=status, recovered=False,
            elapsed_s=time.perf_counter() - t0, contour=contour, mu=self._problem.mu,
            iterations=int(it), arrival_epsilon=arrival, control_status=STATUS_NAMES[st],
            reason=reason, violated=violated)

    def _search(self, contour, s=None, *, start=None) -> FingerGrasp:
        """A synthesis: from ``start`` fractions alone, else multi-start from the spread
        starts, the coarse seeds and the contacts at arc lengths ``s``."""
        p = self._problem
        opts = {"fingers": p.fingers, "mu": p.mu, "law": p.law,
                "constraints": list(p.constraints)}
        if start is not None:
            return synthesize_fingers(contour, start=start, **opts)
        rows = [spread_tuples(self._starts, p.fingers), finger_seeds(contour, p)]
        if s is not None:
            f = np.mod(np.asarray(s, dtype=float) / contour.length, 1.0)
            rows.insert(0, np.where(f < 1.0, f, 0.0)[None, :])
        return synthesize_fingers(contour, starts=np.vstack(rows), **opts)

    def _from_grasp(self, g: FingerGrasp, status, recovered, t0, *, iterations=None,
                    arrival=math.nan, reason=None) -> FingerTrackFrame:
        self._q = np.ascontiguousarray(g.points)
        return FingerTrackFrame(
            index=self._count, s=g.s, points=g.points, normals=g.normals,
            epsilon=float(g.epsilon), force_closure=bool(g.force_closure), status=status,
            recovered=recovered, elapsed_s=time.perf_counter() - t0, contour=g.contour,
            mu=self._problem.mu, iterations=g.iterations if iterations is None else iterations,
            arrival_epsilon=arrival, control_status="synthesis", reason=reason or g.reason,
            violated=tuple(g.violated))

    def _first(self, contour, start) -> None:
        t0 = time.perf_counter()
        if isinstance(start, FingerGrasp):
            self._q = np.ascontiguousarray(start.points)
            self._append(self._step(contour, t0))
            return
        g = self._search(contour, start=start) if start is not None else self._search(contour)
        if g.force_closure or not self._recover or start is None:
            self._append(self._from_grasp(g, "synthesized" if g.force_closure else "lost",
                                          False, t0))
            return
        first = g
        g = self._search(contour, g.start)
        if g.force_closure:
            reason = (f"no grasp from the start {tuple(map(float, start))} ({first.status}); "
                      f"re-synthesised from {g.n_starts} starts: epsilon = {g.epsilon:.4f}")
            self._append(self._from_grasp(g, "resynthesized", True, t0, reason=reason))
        else:
            self._append(self._from_grasp(g, "lost", False, t0))

    def __repr__(self) -> str:
        return (f"Tracker(fingers={self._n}, mu={self.mu:g}, law={self._problem.law!r}, "
                f"iterations_per_frame={self._ipf}, frames={self._count})")
