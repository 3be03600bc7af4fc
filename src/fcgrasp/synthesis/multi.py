"""Grasps of ``n >= 2`` fingers by control: the law on ``n`` arc lengths from many starts.

The ``n`` contacts move along the contour (eq. (9), one arc length each) up the soft-min of
the Ferrari-Canny quality (:mod:`fcgrasp.closure.wrenches`), by the gradient or the damped
Gauss-Newton law of :func:`fcgrasp._kernels.multi.run_fingers`. The starts -- the best
tuples of a coarse sampling spread by arc length and by turning
(:func:`fcgrasp.synthesis.multi_brute.finger_seeds`) and a few spread ``n``-tuples -- run
through the broad first temperature as one compiled batch (capped); the :data:`POLISHED`
best feasible ones then climb the exact epsilon to the top of their basins by the end-game
of :mod:`fcgrasp._kernels.polish` (linear programs on the hull's facets, where the soft-min
zigzags at the kink), and the best of those is the grasp. A single start is the law's own
run: on through the colder stages. Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .. import checks
from .._kernels.curve import frames_batch
from .._kernels.polish import fingers_batch
from .._kernels.multi import (COLLAPSED, CONVERGED, MULTI_COLUMNS, STATUS_NAMES, VIOLATED,
                              violation_batch)
from ..closure.constraints import build_constraints
from ..closure.contacts import Contacts
from ..closure.fingers import (COARSE_MAX_ITER, COARSE_SLOW, COARSE_TEMPERATURES,
                               FINE_TEMPERATURES, SEARCH_COARSE_MAX_ITER, FingerProblem)
from ..geometry.contour import Contour
from .multi_brute import finger_seeds
from .result import contour_report

__all__ = ["FingerGrasp", "synthesize_fingers", "spread_tuples", "DEFAULT_FINGER_STARTS",
           "POLISHED"]

#: Spread starts of the default search (besides the coarse seeds of :func:`finger_seeds`).
DEFAULT_FINGER_STARTS = 2
#: Runs taken on from the coarse phase through the second one (a search: the end-game of
#: :mod:`fcgrasp._kernels.polish`, a few microseconds each).
POLISHED = 4

_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


def spread_tuples(n_starts: int, fingers: int) -> np.ndarray:
    """``n_starts`` start tuples of ``fingers`` contacts spread over the contour.

    The first contact of start ``b`` is at ``(b + 1/2) / n_starts``, the others follow
    about ``1 / fingers`` apart, each gap jittered by up to a quarter of it (golden-ratio
    sequence): every part of the contour holds a first contact once and no start is
    symmetric (symmetric starts can sit on saddles).

    Returns
    -------
    ndarray of shape (n_starts, fingers)
        Fractions of the perimeter in ``[0, 1)``.
    """
    b = checks.integer(n_starts, "starts")
    n = checks.integer(fingers, "fingers", low=2)
    k = np.arange(b)[:, None] * n + np.arange(n)[None, :]
    jitter = (np.mod(k * _GOLDEN, 1.0) - 0.5) * 0.5 / n
    jitter[:, 0] = 0.0
    f = (np.arange(b)[:, None] + 0.5) / b + np.arange(n)[None, :] / n + jitter
    return np.mod(f, 1.0)


def _frozen(a, dtype=float) -> np.ndarray:
    arr = np.array(a, dtype=dtype)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class FingerGrasp:
    """``n`` contact points on a contour, with how they were found.

    Attributes
    ----------
    contour : Contour
    mu : float
    fingers : int
    s : ndarray of shape (n,)
        Arc lengths in ``[0, L)``, in the order of the run.
    points, normals : ndarray of shape (n, 2)
        Contact points and unit inward normals (rows).
    epsilon : float
        The Ferrari-Canny quality (Q1 of :mod:`fcgrasp._kernels.multi`); ``> 0`` iff
        force closure.
    force_closure : bool
        A grasp: force closure, every hard constraint satisfied, no two contacts collapsed.
    status : str
        ``"converged"`` (the top of a basin, force closure), ``"stalled"`` (a local maximum
        without force closure), ``"max_iter"``, ``"collapsed"``, ``"violated"`` (naming the
        constraints in ``violated``) or, for a multi-start search without a grasp,
        ``"no_force_closure"``.
    reason : str
    violated : tuple of str
    iterations : int
        Of the reported run.
    law : str
    start : ndarray of shape (n,)
        Start arc lengths of the reported run.
    trajectory : ndarray of shape (T, n)
        Arc lengths per accepted step (row 0 the start).
    trajectory_epsilon, trajectory_v, trajectory_stage : ndarray of shape (T,)
        Epsilon, the Lyapunov function ``V = (1 - Q_T)**2 / 2`` and the temperature's stage;
        a search's end-game is the stage after the coarse one, with ``T = 0`` (``Q_T`` is
        epsilon).
    n_starts, total_iterations : int
    elapsed_s : float
    constraints : tuple of dict
        ``name``, ``value``, ``limit``, ``holds`` per constraint.
    """

    contour: Contour
    mu: float
    fingers: int
    s: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    epsilon: float
    force_closure: bool
    status: str
    reason: str
    violated: tuple
    iterations: int
    law: str
    start: np.ndarray
    trajectory: np.ndarray
    trajectory_epsilon: np.ndarray
    trajectory_v: np.ndarray
    trajectory_stage: np.ndarray
    n_starts: int
    total_iterations: int
    elapsed_s: float
    constraints: tuple = ()

    def __post_init__(self):
        for name in ("s", "points", "normals", "start", "trajectory", "trajectory_epsilon",
                     "trajectory_v", "trajectory_stage"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))

    @property
    def alpha(self) -> float:
        """float: ``atan(mu)``, radians."""
        return math.atan(self.mu)

    @property
    def quality(self) -> float:
        """float: the quality of an ``n``-finger grasp is ``epsilon``."""
        return self.epsilon

    @property
    def fractions(self) -> np.ndarray:
        """ndarray of shape (n,): ``s / L``."""
        return self.s / self.contour.length

    @property
    def opening(self) -> float:
        """float: the span, the largest distance between two contacts."""
        n = self.fingers
        return max(float(np.hypot(*(self.points[i] - self.points[j]))) for i in range(n)
                   for j in range(i + 1, n))

    @property
    def contacts(self) -> Contacts:
        """The contacts; ``theta`` (the pair's errors of eq. (5)-(6)) is NaN: it has no
        meaning for more than two fingers (JSON: ``null``)."""
        return Contacts(s=self.s, points=self.points, normals=self.normals,
                        theta=np.full(self.fingers, np.nan), length=self.contour.length)

    def plot(self, **kwargs):
        """Draw the contour and the ``n`` friction cones; see
        :func:`fcgrasp.plots.plot_fingers`."""
        from ..plots.fingers import plot_fingers

        return plot_fingers(self, **kwargs)

    def to_dict(self) -> dict:
        """A JSON-ready summary, as written by ``fcgrasp synth --fingers N --json``."""
        return {
            "status": self.status, "violated": list(self.violated), "reason": self.reason,
            "force_closure": bool(self.force_closure), "fingers": int(self.fingers),
            "quality": float(self.epsilon), "epsilon": float(self.epsilon),
            "mu": float(self.mu), "alpha_deg": math.degrees(self.alpha), "law": self.law,
            "iterations": int(self.iterations), "starts": int(self.n_starts),
            "total_iterations": int(self.total_iterations),
            "elapsed_ms": 1e3 * float(self.elapsed_s), "opening": self.opening,
            "contour": contour_report(self.contour), "contacts": self.contacts.to_json(),
            "constraints": [dict(c) for c in self.constraints],
        }


def _start_arcs(contour, problem, start, starts) -> np.ndarray:
    n = problem.fingers
    if start is not None and starts is not None:
        raise ValueError("start: give either start or starts, not both")
    if start is not None:
        f = np.asarray(start, dtype=float)
        if f.shape != (n,):
            raise ValueError(f"start: wrong shape {f.shape}, expected ({n},) fractions")
        f = f[None, :]
    elif starts is None or isinstance(starts, (int, np.integer)) and not isinstance(starts,
                                                                                  bool):
        count = DEFAULT_FINGER_STARTS if starts is None else checks.integer(starts, "starts")
        f = spread_tuples(count, n)
        if starts is None:
            seeds = finger_seeds(contour, problem)
            f = np.vstack([f, seeds]) if seeds.size else f
    else:
        f = np.asarray(starts, dtype=float)
        if f.ndim != 2 or f.shape[1] != n or f.shape[0] < 1:
            raise ValueError(f"starts: wrong shape {f.shape}, expected (B, {n}) fractions")
    if not np.isfinite(f).all() or f.min() < 0.0 or f.max() >= 1.0:
        raise ValueError("start: fractions must lie in [0, 1)" if start is not None else
                         "starts: fractions must lie in [0, 1)")
    return np.ascontiguousarray(f * contour.length)


def _failed(contour, problem, status, reason, violated, t0, n_starts) -> FingerGrasp:
    n = problem.fingers
    s = np.arange(n) * contour.length / n
    fr = frames_batch(s, contour.curve)
    empty = np.empty((0, n))
    return FingerGrasp(
        contour=contour, mu=problem.mu, fingers=n, s=s, points=fr[:, :2],
        normals=np.column_stack([-fr[:, 3], fr[:, 2]]), epsilon=-math.inf,
        force_closure=False, status=status, reason=reason, violated=violated, iterations=0,
        law=problem.law, start=s, trajectory=empty, trajectory_epsilon=empty[:, 0],
        trajectory_v=empty[:, 0], trajectory_stage=empty[:, 0], n_starts=n_starts,
        total_iterations=0, elapsed_s=time.perf_counter() - t0,
        constraints=problem.constraint_reports(contour, fr[:, :2], s))


def _reason(problem, status, eps, iters, violated) -> str:
    if status == "converged":
        return f"force closure, epsilon {eps:.4f} after {iters} iterations"
    if status == "collapsed":
        return "two contacts start closer than the minimal opening"
    if status == "violated":
        return f"the start breaks {', '.join(violated)}"
    if status == "max_iter":
        return f"iteration cap of {iters} reached (epsilon {eps:.4f})"
    return f"stopped at a local maximum without force closure (epsilon {eps:.4f} <= 0)"


def _two_phases(contour, problem, s0, centroid, search):
    """Every start (rows of ``s0``, arc lengths) through the coarse stages, then the
    :data:`POLISHED` best feasible ones on: for a ``search`` (more than one start) by the
    exact end-game of :mod:`fcgrasp._kernels.polish`, else (one start: the law's own run)
    through the fine stages. The best of those is the reported run, its trajectory both
    phases (the second phase numbered after the coarse stages).

    Returns ``(start, final, status, iterations, epsilon, mask, trajectory, total)``.
    """
    n = problem.fingers
    curve = contour.curve
    cap = min(SEARCH_COARSE_MAX_ITER if search else COARSE_MAX_ITER, problem.max_iter)
    coarse = problem.kernel(contour, temps=COARSE_TEMPERATURES, slow=COARSE_SLOW, max_iter=cap)
    traj_a = np.empty((s0.shape[0], cap + 1, n + MULTI_COLUMNS))
    fa, sta, ita, epsa, maska = fingers_batch(s0, curve, centroid, coarse, traj_a, False)
    ok = (sta != COLLAPSED) & (sta != VIOLATED) & (maska == 0)
    if not ok.any():  # every start infeasible: the first one's run is the report
        return (s0[0], fa[0], sta[0], ita[0], epsa[0], maska[0], traj_a[0, :ita[0] + 1],
                int(ita.sum()))
    score = np.where(ok, epsa, -np.inf)
    top = np.argsort(-score, kind="stable")[:POLISHED]
    top = top[score[top] > -np.inf]
    rest = problem.max_iter - cap
    if search:   # the end-game for a search, the law's own fine stages for one start
        fine = problem.kernel(contour, max_iter=rest)
    else:
        fine = problem.kernel(contour, temps=FINE_TEMPERATURES, max_iter=rest)
    traj_b = np.empty((top.shape[0], rest + 1, n + MULTI_COLUMNS))
    fb, stb, itb, epsb, maskb = fingers_batch(np.ascontiguousarray(fa[top]), curve, centroid,
                                              fine, traj_b, bool(search))
    best = int(np.argmax(np.where((stb != COLLAPSED) & (maskb == 0), epsb, -np.inf)))
    w = top[best]
    tail = traj_b[best, 1:itb[best] + 1].copy()
    tail[:, n + 2] += len(COARSE_TEMPERATURES)
    traj = np.vstack([traj_a[w, :ita[w] + 1], tail])
    return (s0[w], fb[best], stb[best], ita[w] + itb[best], epsb[best], maskb[best], traj,
            int(ita.sum() + itb.sum()))


def synthesize_fingers(contour, *, fingers: int, mu: float, start=None, starts=None,
                       law=None, max_iter: int | None = None,
                       target_epsilon: float | None = None, max_opening=None,
                       min_opening=None, avoid=None, constraints=None) -> FingerGrasp:
    """Find ``fingers`` force-closure grasping points by control.

    Parameters
    ----------
    contour : Contour
    fingers : int
        ``2 <= fingers <=`` :data:`fcgrasp.closure.wrenches.MAX_FINGERS`.
    mu : float
    start : array_like of shape (fingers,), optional
        One start as fractions ``s / L`` in ``[0, 1)``.
    starts : int or array_like of shape (B, fingers), optional
        The number of spread starts (:func:`spread_tuples`) or explicit fractions. Default:
        :data:`DEFAULT_FINGER_STARTS` spread starts and the coarse seeds of
        :func:`fcgrasp.synthesis.multi_brute.finger_seeds`. Every start runs the coarse
        phase, the :data:`POLISHED` best the end-game (:mod:`fcgrasp._kernels.polish`); a
        single start runs on through the fine stages (:mod:`fcgrasp.closure.fingers`).
    law : {"lm", "gradient"}, optional
    max_iter : int, optional
        Iteration cap per run, over all temperature stages.
    target_epsilon : float, optional
        Stop a run once ``epsilon >= target_epsilon`` (default: at the top of its basin).
    max_opening, min_opening : float, optional
        The hand's span and the fingers' spacing (hard).
    avoid : list of (float, float), optional
        Arcs of perimeter fractions every contact stays out of.
    constraints : list of Constraint, optional

    Returns
    -------
    FingerGrasp
        The feasible run of highest epsilon; a run is never a grasp with collapsed
        contacts. Without a grasp, the run of highest epsilon with ``force_closure=False``,
        or ``"violated"`` when no start (or no placement at all) satisfies the constraints.

    Examples
    --------
    >>> from fcgrasp.shapes import ellipse
    >>> g = synthesize_fingers(ellipse(1.0, 1.0), fingers=3, mu=0.364)
    >>> bool(g.force_closure), round(g.epsilon, 2)
    (True, 0.34)
    """
    t0 = time.perf_counter()
    checks.instance(contour, "contour", Contour)
    cons = build_constraints(constraints=constraints, max_opening=max_opening,
                             min_opening=min_opening, avoid=avoid)
    problem = FingerProblem.build(fingers=fingers, mu=mu, law=law, max_iter=max_iter,
                                  target=target_epsilon, constraints=cons)
    why = problem.capacity_reason(contour)
    if why is not None:
        return _failed(contour, problem, "violated", why, ("min_opening",), t0, 0)
    s0 = _start_arcs(contour, problem, start, starts)
    kp = problem.kernel(contour)
    curve = contour.curve
    centroid = np.ascontiguousarray(contour.centroid, dtype=float)
    n_starts = s0.shape[0]
    if s0.shape[0] > 1:
        feasible = violation_batch(s0, curve, kp) == 0
        if not feasible.any():
            return _failed(contour, problem, "violated", f"none of {s0.shape[0]} starts "
                           f"satisfies the constraints", problem.violated_names(
                               int(np.bitwise_or.reduce(violation_batch(s0, curve, kp)))),
                           t0, s0.shape[0])
        s0 = s0[feasible]
    run = _two_phases(contour, problem, s0, centroid, n_starts > 1)
    start_s, final, st, it, eps, mask, traj, total = run
    n = problem.fingers
    status = STATUS_NAMES[st]
    violated = problem.violated_names(mask)
    grasp = st == CONVERGED and mask == 0 and eps > 0.0
    if not grasp and n_starts > 1 and status in ("stalled", "converged"):
        status = "no_force_closure"
    fr = frames_batch(final, curve)
    reason = _reason(problem, status, eps, it, violated)
    if status == "no_force_closure":
        reason = (f"no run of {n_starts} starts reached force closure (best epsilon "
                  f"{eps:.4f})")
    return FingerGrasp(
        contour=contour, mu=problem.mu, fingers=n, s=final, points=fr[:, :2],
        normals=np.column_stack([-fr[:, 3], fr[:, 2]]), epsilon=float(eps),
        force_closure=bool(grasp), status=status, reason=reason, violated=violated,
        iterations=int(it), law=problem.law, start=np.mod(start_s, contour.length),
        trajectory=traj[:, :n], trajectory_epsilon=traj[:, n], trajectory_v=traj[:, n + 1],
        trajectory_stage=traj[:, n + 2], n_starts=int(n_starts),
        total_iterations=int(total),
        elapsed_s=time.perf_counter() - t0,
        constraints=problem.constraint_reports(contour, fr[:, :2], final))
