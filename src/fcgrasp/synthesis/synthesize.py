"""Grasp synthesis by control: one start, or the best of a batch of starts.

The runs themselves are compiled (:func:`fcgrasp._kernels.grasp.run_assess`), on
the problem of :class:`fcgrasp.closure.problem.Problem`; this module chooses
the starts, picks the best grasp and explains a failure. Conventions:
``docs/conventions.md``.
"""

from __future__ import annotations

import functools
import math
import time
import weakref
from dataclasses import dataclass

import numpy as np

from .. import checks
from .._kernels.brute import seed_pairs
from .._kernels.curve import frames_batch
from .._kernels.grasp import assess, run_assess, run_one
from .._kernels.law import CONVERGED, STATUS_NAMES, TRAJECTORY_COLUMNS
from ..closure.constraints import build_constraints, constraint_terms
from ..closure.problem import DEFAULT_TARGET_QUALITY, MIN_OPENING, STALL_STEP, Problem
from ..geometry.contour import Contour
from .result import Grasp
from .verify import check_on_input

__all__ = ["synthesize", "run_starts", "StartsResult", "spread_starts", "shape_seeds",
           "check_start_fractions",
           "DEFAULT_STARTS", "DEFAULT_TARGET_QUALITY", "MIN_OPENING", "STALL_STEP"]

#: Number of spread starts when neither ``start`` nor ``starts`` is given.
DEFAULT_STARTS = 32
#: The default search runs this many spread starts and the shape's own seeds
#: (:func:`shape_seeds`): the best pairs of this many samples ...
SEEDED_SPREAD = 16
SEED_SAMPLES = 64
#: ... at most this many of them ...
SEED_COUNT = 16
#: ... each at least this many samples from the others.
SEED_GAP = 2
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

_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


def spread_starts(n: int) -> np.ndarray:
    """``n`` start pairs spread over the torus of contact fractions.

    ``f1 = (i + 1/2) / n`` and ``f2 = f1 + 1/4 + frac(i * golden) / 2``: every
    part of the contour is a first contact once, the second contact is across
    the contour, and no two pairs are symmetric (symmetric starts can sit on
    saddles of ``V``).

    Parameters
    ----------
    n : int

    Returns
    -------
    ndarray of shape (n, 2)
        Fractions of the perimeter in ``[0, 1)``.
    """
    return _spread(checks.integer(n, "starts")).copy()


@functools.lru_cache(maxsize=32)
def _spread(n: int) -> np.ndarray:
    """:func:`spread_starts` of a checked ``n``, computed once (read-only)."""
    i = np.arange(n)
    f1 = (i + 0.5) / n
    f2 = f1 + 0.25 + 0.5 * np.mod(i * _GOLDEN + 0.5 / n, 1.0)
    out = np.mod(np.column_stack([f1, f2]), 1.0)
    out.setflags(write=False)
    return out


def check_start_fractions(value, name: str) -> np.ndarray:
    """Start pairs as fractions of the perimeter: ``(2,)`` or ``(B, 2)`` in ``[0, 1)``,
    the two contacts of each pair apart. Returns ``(B, 2)``."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected fractions of the perimeter in [0, 1)") from None
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 1:
        raise ValueError(f"{name}: wrong shape {np.shape(value)}, expected (2,) or (B, 2)")
    if not np.isfinite(arr).all() or arr.min() < 0.0 or arr.max() >= 1.0:
        raise ValueError(f"{name}: fractions must lie in [0, 1)")
    gap = np.abs(arr[:, 0] - arr[:, 1])
    if np.minimum(gap, 1.0 - gap).min() < 1e-9:
        raise ValueError(f"{name}: the two contacts of a start must differ")
    return arr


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
        return np.zeros(np.shape(mask) + (0,), dtype=bool)
    m = np.asarray(mask).astype(np.int64)
    return (m[..., None] >> np.arange(k)) & 1 == 1


@dataclass(frozen=True)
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
    return StartsResult(start=s0, s=np.ascontiguousarray(rows[:, 0]), theta=theta,
                        opening=state[:, 2],
                        quality=problem.quality(np.maximum(theta[:, 0], theta[:, 1])),
                        force_closure=state[:, 4] == 1.0,
                        violations=_mask_bits(state[:, 3], len(problem.hard)),
                        constraint_names=problem.hard_names, status=status,
                        iterations=iters), rows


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
    return _batch(contour, problem, _start_fractions(None, starts) * contour.length)


def _start_fractions(start, starts) -> np.ndarray:
    if start is not None and starts is not None:
        raise ValueError("start: give either start or starts, not both")
    if start is not None:
        fractions = _plain_start(start)
        if fractions is not None:
            return fractions
        fractions = check_start_fractions(start, "start")
        if fractions.shape[0] != 1:
            raise ValueError(f"start: wrong shape {np.shape(start)}, expected (2,)")
        return fractions
    if starts is None or isinstance(starts, (int, np.integer)) and not isinstance(starts, bool):
        return _spread(DEFAULT_STARTS if starts is None else checks.integer(starts, "starts"))
    return check_start_fractions(starts, "starts")


def _plain_start(start):
    """A start given as two plain numbers that pass :func:`check_start_fractions`, as its
    ``(1, 2)`` array; else None (that check then runs and says what is wrong)."""
    if type(start) not in (tuple, list) or len(start) != 2:
        return None
    a, b = start
    if type(a) not in (float, int) or type(b) not in (float, int):
        return None
    a, b = float(a), float(b)
    gap = abs(a - b)
    if not (0.0 <= a < 1.0 and 0.0 <= b < 1.0) or min(gap, 1.0 - gap) < 1e-9:
        return None
    return np.array([[a, b]])


def shape_seeds(contour, problem: Problem, *, samples: int = SEED_SAMPLES,
                count: int = SEED_COUNT) -> np.ndarray:
    """Start pairs from the shape: the best pairs of a coarse all-pairs pass.

    The ``samples (samples - 1) / 2`` pairs of ``samples`` points uniform in
    arc length are ranked by their worse friction-cone angle, within the
    problem's opening limits; the best ``count`` that lie in different basins
    (each suppresses the pairs within :data:`SEED_GAP` samples of it) become
    starts, so that the control law refines the grasps a brute-force search
    would find instead of hoping to fall into their basins.

    Returns
    -------
    ndarray of shape (m, 2)
        Fractions of the perimeter, ``m <= count``.
    """
    lo = problem.min_distance(contour)
    hi = np.inf
    for c in problem.hard:
        if c.name == "max_opening":
            hi = c.d_max
        elif c.name == "min_opening":
            lo = max(lo, c.d_min)
    return _seeds(contour, int(samples), int(count), float(lo), float(hi)).copy()


#: Shape seeds by contour (a contour does not change), then by what they depend on.
_SEEDS = weakref.WeakKeyDictionary()


def _seeds(contour, samples: int, count: int, lo: float, hi: float) -> np.ndarray:
    """:func:`shape_seeds` of its checked values, computed once per contour (read-only)."""
    memo = _SEEDS.get(contour)
    if memo is None:
        memo = _SEEDS[contour] = {}
    key = (samples, count, lo, hi)
    out = memo.get(key)
    if out is None:
        frac = np.arange(samples) / samples
        frames = frames_batch(frac * contour.length, contour.curve)
        out = frac[seed_pairs(frames, lo, hi, count, SEED_GAP)]
        out.setflags(write=False)
        if len(memo) < 16:
            memo[key] = out
    return out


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
    tied = grasps[quality >= quality.max() - tolerance]
    if problem.soft:
        cost = _soft_cost(contour, problem, batch.s[tied])
        tied = tied[cost <= cost.min() + SOFT_TOLERANCE]
    return int(tied[np.argmin(batch.opening[tied])])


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
    grasps = np.flatnonzero(batch.force_closure)
    if not grasps.size:
        return _pick_failure(contour, problem, batch), None
    # the best first: it usually holds, and the others need no check (nor ranking) then
    first = _best(contour, problem, batch, grasps, tolerance)
    n = int(grasps.size)
    check = check_on_input(contour, batch.s[[first]], alpha=problem.alpha,
                           theta=batch.theta[[first]])
    if not check.holds[0] and n > 1:
        others = _others(batch, grasps, first)
        rest = check_on_input(contour, batch.s[others], alpha=problem.alpha,
                              theta=batch.theta[others])
        held = np.nonzero(rest.holds)[0]
        if held.size:
            k = int(held[0])
            return int(others[k]), (True, rest.theta[k], rest.distance[k], rest.limit, n)
    return first, (bool(check.holds[0]), check.theta[0], check.distance[0], check.limit, n)


def _explain(contour, problem, fractions, batch, s, st, it, theta, violated, fc, on_input):
    """Status, reason, violated constraints and the input's errors of the reported pair."""
    theta_max = float(theta.max())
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
    if not fc and fractions.shape[0] > 1 and status_name != "fails_on_input":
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
    if start is None and starts is None:  # the default search: spread starts and seeds
        fractions = np.vstack([_spread(SEEDED_SPREAD), shape_seeds(contour, problem)])
    else:
        fractions = _start_fractions(start, starts)
    refine = fractions.shape[0] > 1 if refine is None else checks.boolean(refine, "refine")
    if quality_tolerance is None:
        quality_tolerance = PREFERENCE_TOLERANCE if problem.soft else QUALITY_TOLERANCE
    else:
        quality_tolerance = checks.in_range(quality_tolerance, "quality_tolerance", 0.0, 1.0,
                                            closed="both")
    run = problem.refined(REFINE_THETA * problem.alpha) if refine else problem
    curve = contour.curve
    kp = run.kernel(contour)
    k = len(problem.hard)
    if fractions.shape[0] == 1:  # one start: its run is the result, trajectory recorded
        batch, on_input, start_s = None, None, fractions[0] * contour.length
        traj = np.empty((problem.max_iter + 1, TRAJECTORY_COLUMNS))
        rows = np.empty((6, 2))
        st, it, mask, fc = run_one(start_s[0], start_s[1], curve, kp, traj, rows)
        violated = tuple(n for i, n in enumerate(problem.hard_names) if mask >> i & 1)
    else:  # the chosen start's final state from the batch; its trajectory on first use
        batch, all_rows = _run_batch(contour, run, fractions * contour.length, kp)
        pick, on_input = _choose(contour, problem, batch, quality_tolerance)
        start_s = batch.start[pick]
        rows = all_rows[pick].copy()
        st, it, fc = int(batch.status[pick]), int(batch.iterations[pick]), bool(
            batch.force_closure[pick])
        violated = tuple(n for n, v in zip(problem.hard_names, batch.violations[pick]) if v)
    rows.setflags(write=False)
    s, theta = rows[0], rows[5]
    theta_max = float(max(theta[0], theta[1]))
    q = float(problem.quality(theta_max))
    if batch is None and fc:
        check = check_on_input(contour, s, alpha=problem.alpha, theta=theta[None])
        on_input = (bool(check.holds[0]), check.theta[0], check.distance[0], check.limit, 1)
    if refine and st != CONVERGED and theta_max <= problem.target and fc:
        st = CONVERGED  # refined as far as it went, past the target
    status_name, reason, violated, input_theta = _explain(
        contour, problem, fractions, batch, s, st, it, theta, violated, fc, on_input)
    fc = fc and status_name != "fails_on_input"
    fields = dict(
        contour=contour, mu=problem.mu, s=s, points=rows[1:3], normals=rows[3:5],
        theta=theta, quality=q, force_closure=bool(fc), status=status_name, reason=reason,
        violated=violated, iterations=int(it), law=problem.law.name, start=start_s,
        target_quality=problem.target_quality, n_starts=int(fractions.shape[0]),
        total_iterations=int(it if batch is None else batch.iterations.sum()),
        constraints=tuple(c.report(contour, s) for c in problem.constraints),
        hard_constraints=problem.hard_names, input_theta=input_theta)
    if batch is None:
        trajectory, trajectory_theta, active = _trajectory_fields(traj, it, k)
        return Grasp(trajectory=trajectory, trajectory_theta=trajectory_theta,
                     trajectory_active=active, elapsed_s=time.perf_counter() - t0, **fields)
    # deterministic: the run again from its start is the batch's run, step for step
    return Grasp._deferred(functools.partial(_trajectory, start_s, curve, kp, problem.max_iter,
                                             k), elapsed_s=time.perf_counter() - t0, **fields)


def _trajectory(start_s, curve, kp, max_iter: int, k: int) -> tuple:
    """The trajectory fields of the run from ``start_s`` (arc lengths) on the kernel
    problem ``kp``, with ``k`` hard constraints: run again, recorded."""
    traj = np.empty((max_iter + 1, TRAJECTORY_COLUMNS))
    _, it, _, _ = run_one(start_s[0], start_s[1], curve, kp, traj, np.empty((6, 2)))
    return _trajectory_fields(traj, it, k)


def _trajectory_fields(traj: np.ndarray, it: int, k: int) -> tuple:
    """``trajectory``, ``trajectory_theta`` and ``trajectory_active`` of a recorded run of
    ``it`` iterations (read-only)."""
    trajectory = traj[:it + 1]
    if traj.shape[0] > 4 * (it + 1):
        trajectory = trajectory.copy()  # do not keep a long cap's buffer alive
    trajectory.setflags(write=False)
    active = _mask_bits(trajectory[:, 4], k)
    active.setflags(write=False)
    return trajectory[:, :2], trajectory[:, 2:4], active
