"""Grasp synthesis by control: one start, or the best of a batch of starts.

The runs themselves are compiled (:func:`fcgrasp._kernels.grasp.run_assess`), on
the problem of :class:`fcgrasp.closure.problem.Problem`; this module chooses
the starts, picks the best grasp and explains a failure. Conventions:
``docs/conventions.md``.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass

import numpy as np

from .. import checks
from .._kernels.grasp import assess, run_assess, run_checked, run_one
from .._kernels.law import CONVERGED, STATUS_NAMES, TRAJECTORY_COLUMNS
from .._kernels.nearest import nearest_batch
from ..closure.constraints import build_constraints, constraint_terms
from ..closure.problem import DEFAULT_TARGET_QUALITY, MIN_OPENING, STALL_STEP, Problem
from ..geometry.contour import Contour
from .result import Grasp
from .starts import (DEFAULT_STARTS, _plain_start, check_start_fractions, default_starts,
                     shape_seeds, spread_starts, start_fractions)
from .verify import check_on_input, checked, judged, polygon_grasp

__all__ = ["synthesize", "run_starts", "StartsResult", "spread_starts", "shape_seeds",
           "check_start_fractions",
           "DEFAULT_STARTS", "DEFAULT_TARGET_QUALITY", "MIN_OPENING", "STALL_STEP"]

#: With ``refine``, runs go on past the target quality until
#: ``max theta <= REFINE_THETA * alpha``, or until a step fails to halve V
#: (linear convergence: degenerate grasps, fixed-step laws).
REFINE_THETA = 1e-9
#: Qualities within this of the best tie (then preferences, then the opening decide).
QUALITY_TOLERANCE = 1e-6
#: ... and within this when soft preferences are given, so that they can act.
PREFERENCE_TOLERANCE = 0.05
#: Soft costs (dimensionless V of the preferences) within this of the best tie:
#: 0.005 is a midpoint 0.1 R farther from the centroid, or |kappa| R 0.1 larger.
SOFT_TOLERANCE = 0.005

def _describe(problem: Problem, status: str, theta_max: float, quality: float,
              iters: int) -> str:
    if status == "converged":
        return f"reached quality {quality:.3f} in {iters} iterations"
    if status == "collapsed":
        return "the two contacts ran together on a concave arc"
    where = problem.describe_theta(theta_max)
    if status == "stalled":
        return (f"stopped in a local minimum ({where})" if theta_max > problem.alpha
                else f"no further progress ({where})")
    return f"iteration cap of {iters} reached ({where})"


def _mask_bits(mask: np.ndarray, k: int) -> np.ndarray:
    if k == 0:
        return np.zeros(mask.shape + (0,), dtype=bool)
    m = np.asarray(mask).astype(np.int64)
    return (m[..., None] >> np.arange(k)) & 1 == 1


@dataclass(frozen=True, init=False)
class StartsResult:
    """Final states of a batch of starts run together.

    Attributes
    ----------
    start : ndarray of shape (B, 2)
        Start arc lengths.
    s : ndarray of shape (B, 2)
        Final arc lengths.
    theta : ndarray of shape (B, 2)
        Final errors, radians.
    opening : ndarray of shape (B,)
        Final ``|p1 - p2|``.
    quality : ndarray of shape (B,)
    force_closure : ndarray of bool, shape (B,)
        Force closure, every hard constraint satisfied, not collapsed: a grasp.
    violations : ndarray of bool, shape (B, k)
        Which hard constraint (in ``constraint_names`` order) each final state violates.
    constraint_names : tuple of str
        The hard constraints.
    status : ndarray of int, shape (B,)
        Codes into :data:`fcgrasp.closure.laws.STATUS_NAMES`.
    iterations : ndarray of int, shape (B,)
    """

    start: np.ndarray
    s: np.ndarray
    theta: np.ndarray
    opening: np.ndarray
    quality: np.ndarray
    force_closure: np.ndarray
    violations: np.ndarray
    constraint_names: tuple
    status: np.ndarray
    iterations: np.ndarray

    def __init__(self, start, s, theta, opening, quality, force_closure, violations,
                 constraint_names, status, iterations):
        # all fields in one assignment (a generated frozen __init__ sets them one by one)
        object.__setattr__(self, "__dict__", {
            "start": start, "s": s, "theta": theta, "opening": opening, "quality": quality,
            "force_closure": force_closure, "violations": violations,
            "constraint_names": constraint_names, "status": status, "iterations": iterations})

    @property
    def status_names(self) -> list[str]:
        """list of str: the status of each start by name."""
        return [STATUS_NAMES[k] for k in self.status]

    @property
    def feasible(self) -> np.ndarray:
        """ndarray of bool, shape (B,): no hard constraint violated."""
        return ~self.violations.any(axis=1)


def _batch(contour, problem: Problem, s0: np.ndarray, kp=None) -> StartsResult:
    return _run_batch(contour, problem, s0, kp)[0]


def _run_batch(contour, problem: Problem, s0: np.ndarray, kp=None):
    """The batch's :class:`StartsResult` and its final rows ``(B, 6, 2)`` (arc lengths,
    points, normals, errors: :func:`fcgrasp._kernels.grasp.run_assess`)."""
    kp = problem.kernel(contour) if kp is None else kp
    rows, status, iters, state = run_assess(np.ascontiguousarray(s0, dtype=float),
                                            contour.curve, kp)
    theta = state[:, :2]
    return StartsResult(s0, np.ascontiguousarray(rows[:, 0]), theta, state[:, 2],
                        problem.quality(np.maximum(theta[:, 0], theta[:, 1])),
                        state[:, 4] == 1.0, _mask_bits(state[:, 3], len(problem.hard)),
                        problem.hard_names, status, iters), rows


def run_starts(contour, *, mu: float, starts, law=None,
               target_quality: float = DEFAULT_TARGET_QUALITY,
               max_iter: int | None = None, **constraint_options) -> StartsResult:
    """Run a batch of starts to a stop, in one compiled loop.

    Parameters
    ----------
    contour : Contour
    mu : float
    starts : int or array_like of shape (B, 2)
        Number of spread starts (:func:`spread_starts`) or start fractions
        ``s / L`` in ``[0, 1)``.
    law, target_quality, max_iter
        As in :func:`synthesize`.
    **constraint_options
        The constraint keywords of :func:`synthesize`.

    Returns
    -------
    StartsResult
    """
    checks.instance(contour, "contour", Contour)
    problem = Problem.from_options(mu=mu, law=law, target_quality=target_quality,
                                   max_iter=max_iter, **constraint_options)
    return _batch(contour, problem, start_fractions(None, starts) * contour.length)


def _soft_cost(contour, problem, s) -> np.ndarray:
    """Sum of the soft preferences' Lyapunov functions at final states ``(B, 2)``."""
    cost = np.zeros(s.shape[0])
    for c in problem.soft:
        cost += constraint_terms(contour, c, s)[0]
    return cost


def _best(contour, problem, batch, grasps, tolerance) -> int:
    """The best of a batch's grasps (indices ``grasps``, ascending): by quality (to
    ``tolerance``), then preferences, then opening."""
    quality = batch.quality[grasps]
    tied = grasps[quality >= np.maximum.reduce(quality) - tolerance]
    if problem.soft:
        cost = _soft_cost(contour, problem, batch.s[tied])
        tied = tied[cost <= cost.min() + SOFT_TOLERANCE]
    return int(tied[batch.opening[tied].argmin()])


def _others(batch, grasps, first) -> np.ndarray:
    """The grasps but ``first``, by quality (then opening)."""
    rest = grasps[np.lexsort((batch.opening[grasps], -batch.quality[grasps]))]
    return rest[rest != first]


def _pick_failure(contour, problem, batch) -> int:
    """The run closest to a grasp: feasible first, then quality."""
    usable = batch.opening >= problem.min_distance(contour)
    feasible = batch.feasible & usable
    pool = feasible if feasible.any() else usable
    if not pool.any():
        return 0
    return int(np.argmax(np.where(pool, batch.quality, -np.inf)))


def _blocking(contour, problem, fractions, batch) -> tuple[str, tuple, str]:
    """Status, violated names and reason when no start gave a grasp under hard constraints."""
    n = fractions.shape[0]
    names = batch.constraint_names
    unconstrained = _batch(contour, problem.unconstrained(), fractions * contour.length)
    if not unconstrained.force_closure.any():
        fc = (batch.quality >= 0) & (batch.opening >= problem.min_distance(contour))
        if fc.any():  # force closure reached only outside the constraints
            name = names[int(np.argmax(batch.violations[fc].sum(axis=0)))]
            return ("violated", (name,), f"every force-closure state of the {n} starts "
                    f"violates {name}")
        return "no_force_closure", (), ""
    kp = problem.kernel(contour)
    good = unconstrained.s[unconstrained.force_closure]
    counts = _mask_bits(assess(good, contour.curve, kp)[:, 3], len(names)).sum(axis=0)
    name = names[int(np.argmax(counts))]
    detail = ""
    if name in ("max_opening", "min_opening"):
        op = unconstrained.opening[unconstrained.force_closure]
        detail = (f" (the force-closure grasps found have openings "
                  f"{op.min():.4g} to {op.max():.4g})")
    return ("violated", (name,), f"no force-closure grasp satisfies {name}{detail}; "
            f"{int(counts.max())} of {int(unconstrained.force_closure.sum())} unconstrained "
            f"grasps violate it")


def _choose(contour, problem, batch, tolerance):
    """The start to report: the best-ranked grasp that holds on the input outline (else the
    best-ranked grasp), or the run closest to a grasp; and what the input check found."""
    grasps = batch.force_closure.nonzero()[0]
    if not grasps.size:
        return _pick_failure(contour, problem, batch), None
    # the best first: it usually holds, and the others need no check (nor ranking) then
    first = _best(contour, problem, batch, grasps, tolerance)
    n = int(grasps.size)
    outline = contour.outline
    if outline is not None:  # one pair on the outline, as a single start's check
        row = outline.check(contour, batch.s[first:first + 1], outline.window(contour.scale))[0]
        holds, limit = judged(contour, problem.alpha, *row.tolist())
        theta, distance = row[:2], row[2:]
    else:
        holds, theta, distance, limit = checked(contour, batch.s[first:first + 1],
                                                problem.alpha, batch.theta[[first]])
        holds, theta, distance = bool(holds[0]), theta[0], distance[0]
    if not holds and n > 1:
        others = _others(batch, grasps, first)
        rest = check_on_input(contour, batch.s[others], alpha=problem.alpha,
                              theta=batch.theta[others])
        held = np.nonzero(rest.holds)[0]
        if held.size:
            k = int(held[0])
            return int(others[k]), (True, rest.theta[k], rest.distance[k], rest.limit, n)
    return first, (holds, theta, distance, limit, n)


def _explain(contour, problem, fractions, batch, s, st, it, theta, theta_max, violated, fc,
             on_input):
    """Status, reason, violated constraints and the input's errors of the reported pair
    (``theta_max``: ``theta.max()``; ``fractions``: None for a single start)."""
    status_name = STATUS_NAMES[st]
    reason = _describe(problem, status_name, theta_max, float(problem.quality(theta_max)), it)
    if on_input is None:
        input_theta = check_on_input(contour, s, alpha=problem.alpha, theta=theta[None]).theta[0]
    else:
        held, input_theta, distance, limit, n_grasps = on_input
        if not held:
            fc = False
            status_name = "fails_on_input"
            worst = int(np.argmax(input_theta))
            why = (f"contact {worst + 1} is {distance[worst]:.3g} from the outline (limit "
                   f"{limit:.3g})" if distance.max() > limit else
                   f"on the outline {problem.describe_theta(float(input_theta.max()))}")
            reason = (f"none of the {n_grasps} force-closure grasps of the fitted contour holds "
                      f"on the input outline; the best: {why}")
    if violated:
        reason = f"{reason}; violates {', '.join(violated)}"
        if not fc:
            status_name = "violated"
    if not fc and fractions is not None and fractions.shape[0] > 1 and (
            status_name != "fails_on_input"):
        counts = {name: int(np.sum(batch.status == k)) for k, name in enumerate(STATUS_NAMES)}
        parts = ", ".join(f"{v} {k}" for k, v in counts.items() if v)
        status_name, why = "no_force_closure", ""
        if problem.hard:
            status_name, violated, why = _blocking(contour, problem, fractions, batch)
        reason = (f"no force-closure grasp from {fractions.shape[0]} starts ({parts})"
                  + (f": {why}" if why else "") + f"; closest: {reason}")
    return status_name, reason, violated, input_theta


def synthesize(contour, *, mu: float, start=None, starts=None, law=None,
               target_quality: float = DEFAULT_TARGET_QUALITY,
               max_iter: int | None = None, refine: bool | None = None,
               quality_tolerance: float | None = None, max_opening: float | None = None,
               opening_goal: float | None = None,
               min_opening: float | None = None, prefer_center: bool = False,
               prefer_flat: bool = False, avoid=None, constraints=None) -> Grasp:
    """Find two force-closure grasping points by control (Sections IV-V).

    The contacts move along the contour under the control law until the
    grasp reaches ``target_quality`` inside every hard constraint, stalls, or
    hits ``max_iter``.

    Parameters
    ----------
    contour : Contour
    mu : float
        Coulomb friction coefficient, ``alpha = atan(mu)``.
    start : array_like of shape (2,), optional
        One start pair as fractions ``s / L`` in ``[0, 1)``.
    starts : int or array_like of shape (B, 2), optional
        Without ``start``: the number of spread starts (default
        :data:`DEFAULT_STARTS`, see :func:`spread_starts`) or explicit start
        fractions. All starts run as one compiled batch (:func:`run_starts`).
    law : str or law instance, optional
        ``"lm"`` (default), ``"gradient"`` (the paper's eq. (8)) or
        ``"tanh"`` (eq. (18)); see :mod:`fcgrasp.closure.laws`.
    target_quality : float
        Stop a run once ``m >= target_quality``, in ``[0, 1)``.
    max_iter : int, optional
        Iteration cap per start (default: the law's).
    refine : bool, optional
        Run past ``target_quality`` while the errors keep converging fast
        (until ``max theta <= 1e-9 alpha``, or a step that does not halve
        ``V``), so that every run ends at the best grasp of its basin and
        qualities compare; a run past ``target_quality`` is ``"converged"``. Default: on for several
        starts, off for a single ``start`` (which then stops at the target).
    quality_tolerance : float, optional
        Grasps whose quality is within this of the best count as equally
        good; among them the soft preferences, then the smaller opening,
        decide. Default ``1e-6``, or ``0.05`` with soft preferences.
    max_opening : float, optional
        Hard limit ``d_max`` on ``|p1 - p2|`` (eq. (10)-(14)).
    opening_goal : float, optional
        The opening ``d`` the ``max_opening`` constraint drives to (eq. (11));
        default ``max_opening / 2``.
    min_opening : float, optional
        Hard lower limit on ``|p1 - p2|``.
    prefer_center, prefer_flat : bool
        Soft preferences: rank grasps of equal quality by the distance of the
        contacts' midpoint from the area centroid, or by the curvature at the
        contacts.
    avoid : list of (float, float), optional
        Arcs ``(start, end)`` of perimeter fractions the contacts must stay out of.
    constraints : list of Constraint, optional
        Further constraint objects (:mod:`fcgrasp.closure.constraints`).

    Returns
    -------
    Grasp
        For several starts: the best grasp -- force closure, every hard
        constraint satisfied -- of highest quality (to ``quality_tolerance``;
        then the soft preferences, then the smaller opening). Runs whose contacts
        collapsed are never reported as grasps. If no run gives a grasp, the
        run closest to one is returned with ``force_closure=False`` and the
        reason in ``status``: ``"no_force_closure"``, or ``"violated"`` with
        ``violated`` naming the hard constraint that no force-closure grasp
        satisfies.

    Examples
    --------
    >>> import fcgrasp
    >>> from fcgrasp.shapes import ellipse
    >>> g = fcgrasp.synthesize(ellipse(3.0, 2.0), mu=0.364, start=(0.1, 0.4))
    >>> bool(g.force_closure), g.status
    (True, 'converged')
    >>> g = fcgrasp.synthesize(ellipse(3.0, 2.0), mu=0.364, max_opening=3.0)
    >>> bool(g.force_closure), g.status, g.violated
    (False, 'violated', ('max_opening',))
    """
    t0 = time.perf_counter()
    checks.instance(contour, "contour", Contour)
    if (constraints is None and max_opening is None and opening_goal is None
            and min_opening is None and avoid is None and not prefer_center and not prefer_flat):
        cons = ()  # what build_constraints gives for no constraint keyword
    else:
        cons = build_constraints(constraints=constraints, max_opening=max_opening,
                                 opening_goal=opening_goal, min_opening=min_opening,
                                 prefer_center=prefer_center, prefer_flat=prefer_flat,
                                 avoid=avoid)
    problem = Problem.build(mu=mu, law=law, target_quality=target_quality, max_iter=max_iter,
                            constraints=cons)
    pair = _plain_start(start) if starts is None and start is not None else None
    if pair is not None:  # one start of two plain numbers, already checked
        fractions = None
    elif start is None and starts is None:  # the default search: spread starts and seeds
        exact = None if problem.constraints or contour.outline is None else polygon_grasp(
            contour, alpha=problem.alpha, min_opening=problem.min_distance(contour),
            tolerance=QUALITY_TOLERANCE)
        if exact is not None:  # a polygon with straight sides: exact on the input itself
            return _on_polygon(contour, problem, exact, t0)
        fractions = default_starts(contour, problem)
    else:
        fractions = start_fractions(start, starts)
        if fractions.shape[0] == 1:
            pair, fractions = tuple(fractions[0].tolist()), None
    n = 1 if fractions is None else int(fractions.shape[0])
    refine = n > 1 if refine is None else checks.boolean(refine, "refine")
    if quality_tolerance is None:
        quality_tolerance = PREFERENCE_TOLERANCE if problem.soft else QUALITY_TOLERANCE
    else:
        quality_tolerance = checks.in_range(quality_tolerance, "quality_tolerance", 0.0, 1.0,
                                            closed="both")
    run = problem.refined(REFINE_THETA * problem.alpha) if refine else problem
    if fractions is None:
        fields, batch, on_input = _run_single(contour, problem, run, pair)
    else:
        fields, batch, on_input = _run_multi(contour, problem, run, fractions, quality_tolerance)
    s, theta, st, it, fc = (fields["s"], fields["theta"], fields["status"],
                            fields["iterations"], fields["force_closure"])
    t1, t2 = theta.tolist()
    theta_max = max(t1, t2)
    if refine and st != CONVERGED and theta_max <= problem.target and fc:
        st = CONVERGED  # refined as far as it went, past the target
    status_name, reason, violated, input_theta = _explain(
        contour, problem, fractions, batch, s, st, it, theta,
        t1 if t1 >= t2 or t1 != t1 else t2,  # theta.max(): NaN if either is
        fields["violated"], fc, on_input)
    fields.update(
        contour=contour, mu=problem.mu, quality=float(problem.quality(theta_max)),
        force_closure=bool(fc and status_name != "fails_on_input"), status=status_name,
        reason=reason, violated=violated, law=problem.law.name,
        target_quality=problem.target_quality, n_starts=n,
        total_iterations=int(it if batch is None else np.add.reduce(batch.iterations)),
        constraints=tuple(c.report(contour, s) for c in problem.constraints)
        if problem.constraints else (), hard_constraints=problem.hard_names,
        input_theta=input_theta)
    fields["elapsed_s"] = time.perf_counter() - t0
    return Grasp._of(fields)


#: Samples of the coarse pass that carries a polygon grasp's contacts to the fit.
_CARRY_SAMPLES = 256


def _on_polygon(contour, problem, exact, t0) -> Grasp:
    """The grasp of :func:`fcgrasp.synthesis.verify.polygon_grasp` as a result: its contacts,
    normals and errors are the polygon's, ``s`` the arc lengths of the fit's points nearest
    to them; no run (``iterations`` 0, a one-row trajectory at the grasp)."""
    s = contour.wrap(nearest_batch(exact.points, contour.curve, _CARRY_SAMPLES))
    theta_max = float(exact.theta.max())
    where = {0: "both on sides", 1: "one at a corner", 2: "both at corners"}[exact.corners]
    fields = {
        "contour": contour, "mu": problem.mu, "s": s, "points": exact.points,
        "normals": exact.normals, "theta": exact.theta,
        "quality": float(problem.quality(theta_max)), "force_closure": True,
        "status": "converged",
        "reason": (f"the best grasp on the input polygon itself ({exact.n_corners} corners, "
                   f"straight sides; contacts {where})"),
        "iterations": 0, "law": problem.law.name, "start": s.copy(),
        "trajectory": s[None].copy(), "trajectory_theta": exact.theta[None].copy(),
        "target_quality": problem.target_quality, "n_starts": 0, "total_iterations": 0,
        "trajectory_active": np.zeros((1, 0), dtype=bool), "constraints": (),
        "hard_constraints": (), "violated": (), "input_theta": exact.theta, "execution": None}
    for name in ("s", "points", "normals", "theta", "start", "trajectory", "trajectory_theta",
                 "trajectory_active", "input_theta"):
        fields[name].setflags(write=False)
    fields["elapsed_s"] = time.perf_counter() - t0
    return Grasp._of(fields)


def _run_single(contour, problem, run, pair):
    """One start (two fractions): its run is the result, trajectory recorded; and the input
    check of a grasp. Returns the fields so far, no batch and what the input check found."""
    length = contour.length
    a, b = pair[0] * length, pair[1] * length
    traj = np.empty((problem.max_iter + 1, TRAJECTORY_COLUMNS))
    rows = np.empty((6, 2))
    outline = contour.outline
    if outline is not None:  # the run and the input check of a grasp in one call
        st, it, mask, fc, t1, t2, d1, d2 = run_checked(
            a, b, contour.curve, run.kernel(contour), traj, rows, outline.polygon(),
            outline.window(contour.scale))
    else:
        st, it, mask, fc = run_one(a, b, contour.curve, run.kernel(contour), traj, rows)
    rows.setflags(write=False)
    start_s = np.array([a, b])
    start_s.setflags(write=False)
    # the trajectory is recorded; its read-only fields are cut from the buffer on first use
    fields = {"s": rows[0], "points": rows[1:3], "normals": rows[3:5], "theta": rows[5],
              "start": start_s, "status": st, "iterations": int(it),
              "_trajectory": functools.partial(_trajectory_fields, traj, it, len(problem.hard)),
              "force_closure": fc, "violated": tuple(
                  n for i, n in enumerate(problem.hard_names) if mask >> i & 1) if mask else ()}
    on_input = None
    if fc and outline is not None:
        holds, limit = judged(contour, problem.alpha, t1, t2, d1, d2)
        on_input = (holds, np.array([t1, t2]), np.array([d1, d2]), limit, 1)
    elif fc:
        holds, theta, distance, limit = checked(contour, fields["s"], problem.alpha,
                                                fields["theta"][None])
        on_input = (bool(holds[0]), theta[0], distance[0], limit, 1)
    return fields, None, on_input


def _run_multi(contour, problem, run, fractions, quality_tolerance):
    """A batch: the chosen start's final state from it, its trajectory on first use.
    Returns the fields so far, the batch and what the input check found."""
    kp = run.kernel(contour)
    batch, all_rows = _run_batch(contour, run, fractions * contour.length, kp)
    pick, on_input = _choose(contour, problem, batch, quality_tolerance)
    start_s = batch.start[pick].copy()
    rows = all_rows[pick].copy()
    rows.setflags(write=False)
    start_s.setflags(write=False)
    fields = {"s": rows[0], "points": rows[1:3], "normals": rows[3:5], "theta": rows[5],
              "start": start_s}
    fields.update(status=int(batch.status[pick]), iterations=int(batch.iterations[pick]),
                  force_closure=bool(batch.force_closure[pick]), violated=tuple(
                      n for n, v in zip(problem.hard_names, batch.violations[pick]) if v)
                  if problem.hard_names else ())
    # deterministic: the run again from its start is the batch's run, step for step
    fields["_trajectory"] = functools.partial(_trajectory, start_s, contour.curve, kp,
                                              problem.max_iter, len(problem.hard))
    return fields, batch, on_input


def _trajectory(start_s, curve, kp, max_iter: int, k: int) -> tuple:
    """The trajectory fields of the run from ``start_s`` (arc lengths) on the kernel
    problem ``kp``, with ``k`` hard constraints: run again, recorded."""
    traj = np.empty((max_iter + 1, TRAJECTORY_COLUMNS))
    _, it, _, _ = run_one(start_s[0], start_s[1], curve, kp, traj, np.empty((6, 2)))
    return _trajectory_fields(traj, it, k)


def _trajectory_fields(traj: np.ndarray, it: int, k: int) -> tuple:
    """``trajectory``, ``trajectory_theta`` and ``trajectory_active`` of a recorded run of
    ``it`` iterations (read-only)."""
    rows = it + 1
    if traj.shape[0] > max(4 * rows, 1024):
        traj = traj[:rows].copy()  # do not keep a long cap's buffer alive
    traj.setflags(write=False)
    active = (np.zeros((rows, 0), dtype=bool) if k == 0 else
              _mask_bits(traj[:rows, 4], k))
    active.setflags(write=False)
    return traj[:rows, :2], traj[:rows, 2:4], active
