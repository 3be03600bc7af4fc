"""Grasp synthesis by control: one start, or the best of a batch of starts."""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from ..closure.constraints import _violations, build_constraints, constraint_terms, kernel_arrays
from ..closure.errors import _pair_states, friction_half_angle
from ..closure.laws import COLLAPSED, CONVERGED, STATUS_NAMES, _run_batch, _run_pair, get_law
from .result import Grasp

__all__ = ["synthesize", "run_starts", "StartsResult", "spread_starts", "DEFAULT_STARTS",
           "DEFAULT_TARGET_QUALITY"]

#: Number of spread starts when neither ``start`` nor ``starts`` is given.
DEFAULT_STARTS = 32
#: Stop a run once its quality ``m`` reaches this value.
DEFAULT_TARGET_QUALITY = 0.99
#: Contacts closer than this (times ``R``) have collapsed together.
MIN_OPENING = 1e-3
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
#: Steps shorter than this (times ``R``) mean no more progress.
STALL_STEP = {"lm": 1e-12, "gradient": 1e-9, "tanh": 1e-9}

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
    i = np.arange(n)
    f1 = (i + 0.5) / n
    f2 = f1 + 0.25 + 0.5 * np.mod(i * _GOLDEN + 0.5 / n, 1.0)
    return np.mod(np.column_stack([f1, f2]), 1.0)


def _check_fractions(value, name) -> np.ndarray:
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


def _check_int(value, name, low=1):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise ValueError(f"{name}: expected an integer >= {low}, got {value!r}")
    return int(value)


def _describe(status: str, theta_max: float, alpha: float, quality: float, iters: int) -> str:
    deg = math.degrees
    if status == "converged":
        return f"reached quality {quality:.3f} in {iters} iterations"
    if status == "collapsed":
        return "the two contacts ran together on a concave arc"
    fc = theta_max <= alpha
    where = (f"max theta {deg(theta_max):.2f} deg "
             f"{'<=' if fc else '>'} alpha {deg(alpha):.2f} deg")
    if status == "stalled":
        return (f"stopped in a local minimum ({where})" if not fc
                else f"no further progress ({where})")
    return f"iteration cap of {iters} reached ({where})"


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


@dataclass(frozen=True)
class _Setup:
    alpha: float
    law: object
    code: int
    params: np.ndarray
    target: float
    good: float
    min_d: float
    stall: float
    max_iter: int
    target_quality: float
    constraints: tuple
    hard: tuple
    soft: tuple
    ckind: np.ndarray
    cparam: np.ndarray
    cgain: np.ndarray


def _setup(contour, mu, law, target_quality, max_iter, constraints=()) -> _Setup:
    alpha = friction_half_angle(mu)
    law = get_law(law)
    if isinstance(target_quality, bool) or not isinstance(target_quality, (int, float)) \
            or not (0.0 <= target_quality < 1.0):
        raise ValueError(f"target_quality: expected a number in [0, 1), got {target_quality!r}")
    max_iter = law.default_max_iter if max_iter is None else _check_int(max_iter, "max_iter")
    scale = contour.scale
    code, params = law.kernel_params(scale)
    constraints = tuple(constraints)
    ckind, cparam, cgain = kernel_arrays(constraints, contour)
    return _Setup(alpha=alpha, law=law, code=code, params=params,
                  target=alpha * (1.0 - float(target_quality)),
                  good=alpha * (1.0 - float(target_quality)), min_d=MIN_OPENING * scale,
                  stall=STALL_STEP[law.name] * scale, max_iter=max_iter,
                  target_quality=float(target_quality), constraints=constraints,
                  hard=tuple(c for c in constraints if c.hard),
                  soft=tuple(c for c in constraints if not c.hard),
                  ckind=ckind, cparam=cparam, cgain=cgain)


def _batch(contour, setup: _Setup, s0: np.ndarray) -> StartsResult:
    curve = contour.kernel_args
    final, status, iters = _run_batch(np.ascontiguousarray(s0, dtype=float), curve, setup.code,
                                      setup.params, setup.target, setup.min_d, setup.stall,
                                      setup.max_iter, setup.ckind, setup.cparam, setup.cgain,
                                      setup.good)
    state = _pair_states(final, curve)
    theta = np.abs(state[:, :2])
    theta_max = theta.max(axis=1)
    violations = _violations(final, curve, setup.ckind, setup.cparam)
    return StartsResult(start=s0, s=final, theta=theta, opening=state[:, 6],
                        quality=(setup.alpha - theta_max) / setup.alpha,
                        force_closure=((theta_max <= setup.alpha) & (status != COLLAPSED)
                                       & ~violations.any(axis=1)),
                        violations=violations,
                        constraint_names=tuple(c.name for c in setup.hard),
                        status=status, iterations=iters)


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
    setup = _setup(contour, mu, law, target_quality, max_iter,
                   build_constraints(**constraint_options))
    return _batch(contour, setup, _start_fractions(None, starts) * contour.length)


def _start_fractions(start, starts) -> np.ndarray:
    if start is not None and starts is not None:
        raise ValueError("start: give either start or starts, not both")
    if start is not None:
        fractions = _check_fractions(start, "start")
        if fractions.shape[0] != 1:
            raise ValueError(f"start: wrong shape {np.shape(start)}, expected (2,)")
        return fractions
    if starts is None or isinstance(starts, (int, np.integer)) and not isinstance(starts, bool):
        return spread_starts(DEFAULT_STARTS if starts is None else _check_int(starts, "starts"))
    return _check_fractions(starts, "starts")


def _soft_cost(contour, setup, s) -> np.ndarray:
    """Sum of the soft preferences' Lyapunov functions at final states ``(B, 2)``."""
    cost = np.zeros(s.shape[0])
    for c in setup.soft:
        cost += constraint_terms(contour, c, s)[0]
    return cost


def _pick(contour, setup, batch, tolerance) -> int:
    """The best grasp of a batch: quality (to ``tolerance``), then preferences, then opening."""
    ok = batch.force_closure
    score = np.where(ok, batch.quality, -np.inf)
    tied = np.nonzero(score >= score.max() - tolerance)[0]
    if setup.soft:
        cost = _soft_cost(contour, setup, batch.s[tied])
        near = cost <= cost.min() + SOFT_TOLERANCE
        tied = tied[near]
    return int(tied[np.argmin(batch.opening[tied])])


def _pick_failure(batch) -> int:
    """The run closest to a grasp: feasible first, then quality."""
    usable = batch.status != COLLAPSED
    feasible = batch.feasible & usable
    pool = feasible if feasible.any() else usable
    if not pool.any():
        return 0
    score = np.where(pool, batch.quality, -np.inf)
    return int(np.argmax(score))


def _blocking(contour, setup, fractions, batch) -> tuple[str, str]:
    """Status and reason when no start gave a grasp under hard constraints."""
    n = fractions.shape[0]
    names = batch.constraint_names
    free = _setup(contour, math.tan(setup.alpha), setup.law,
                  setup.target_quality, setup.max_iter)
    unconstrained = _batch(contour, free, fractions * contour.length)
    if not unconstrained.force_closure.any():
        fc = (batch.quality >= 0) & (batch.status != COLLAPSED)
        if fc.any():  # force closure reached only outside the constraints
            name = names[int(np.argmax(batch.violations[fc].sum(axis=0)))]
            return (f"violated:{name}", f"every force-closure state of the {n} starts "
                    f"violates {name}")
        return "no_force_closure", ""
    viol = _violations(unconstrained.s[unconstrained.force_closure], contour.kernel_args,
                       setup.ckind, setup.cparam)
    counts = viol.sum(axis=0)
    name = names[int(np.argmax(counts))]
    detail = ""
    if name in ("max_opening", "min_opening"):
        op = unconstrained.opening[unconstrained.force_closure]
        detail = (f" (the force-closure grasps found have openings "
                  f"{op.min():.4g} to {op.max():.4g})")
    return (f"violated:{name}", f"no force-closure grasp satisfies {name}{detail}; "
            f"{int(counts.max())} of {int(unconstrained.force_closure.sum())} unconstrained "
            f"grasps violate it")


def synthesize(contour, *, mu: float, start=None, starts=None, law=None,
               target_quality: float = DEFAULT_TARGET_QUALITY,
               max_iter: int | None = None, refine: bool | None = None,
               quality_tolerance: float | None = None, max_opening: float | None = None, opening_goal: float | None = None,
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
        reason in ``status`` (``"no_force_closure"``, or ``"violated:NAME"``
        naming the hard constraint that no force-closure grasp satisfies).

    Examples
    --------
    >>> import fcgrasp
    >>> from fcgrasp.shapes import ellipse
    >>> g = fcgrasp.synthesize(ellipse(3.0, 2.0), mu=0.364, start=(0.1, 0.4))
    >>> bool(g.force_closure), g.status
    (True, 'converged')
    >>> g = fcgrasp.synthesize(ellipse(3.0, 2.0), mu=0.364, max_opening=3.0)
    >>> bool(g.force_closure), g.status
    (False, 'violated:max_opening')
    """
    t0 = time.perf_counter()
    cons = build_constraints(constraints=constraints, max_opening=max_opening,
                             opening_goal=opening_goal, min_opening=min_opening,
                             prefer_center=prefer_center, prefer_flat=prefer_flat, avoid=avoid)
    setup = _setup(contour, mu, law, target_quality, max_iter, cons)
    fractions = _start_fractions(start, starts)
    if refine is None:
        refine = fractions.shape[0] > 1
    if quality_tolerance is None:
        quality_tolerance = PREFERENCE_TOLERANCE if setup.soft else QUALITY_TOLERANCE
    elif isinstance(quality_tolerance, bool) or not isinstance(quality_tolerance, (int, float)) \
            or not (0.0 <= quality_tolerance <= 1.0):
        raise ValueError(f"quality_tolerance: expected a number in [0, 1], got "
                         f"{quality_tolerance!r}")
    run = setup
    if refine:
        run = dataclasses.replace(setup, target=REFINE_THETA * setup.alpha)
    batch = _batch(contour, run, fractions * contour.length)
    success = bool(batch.force_closure.any())
    pick = _pick(contour, setup, batch, quality_tolerance) if success else _pick_failure(batch)

    # re-run the chosen start, recording its trajectory (deterministic)
    curve = contour.kernel_args
    traj = np.empty((setup.max_iter + 1, 5))
    a, b, st, it = _run_pair(batch.start[pick, 0], batch.start[pick, 1], curve, run.code,
                             run.params, run.target, run.min_d, run.stall, run.max_iter,
                             traj, run.ckind, run.cparam, run.cgain, run.good)
    s = np.array([a, b])
    frame = contour.evaluate(s)
    theta = np.abs(_pair_states(s[None, :], curve)[0, :2])
    alpha = setup.alpha
    theta_max = float(max(theta[0], theta[1]))
    q = (alpha - theta_max) / alpha
    violated = _violations(s[None, :], curve, setup.ckind, setup.cparam)[0]
    fc = bool(theta_max <= alpha and st != COLLAPSED and not violated.any())
    if refine and st != CONVERGED and theta_max <= setup.target and fc:
        st = CONVERGED  # refined as far as it went, past the target
    status_name = STATUS_NAMES[st]
    reason = _describe(status_name, theta_max, alpha, q, it)
    if violated.any():
        names = [c.name for c, v in zip(setup.hard, violated) if v]
        reason = f"{reason}; violates {', '.join(names)}"
    if not fc and fractions.shape[0] > 1:
        counts = {name: int(np.sum(batch.status == k)) for k, name in enumerate(STATUS_NAMES)}
        parts = ", ".join(f"{v} {k}" for k, v in counts.items() if v)
        status_name = "no_force_closure"
        why = ""
        if setup.hard:
            status_name, why = _blocking(contour, setup, fractions, batch)
        reason = (f"no force-closure grasp from {fractions.shape[0]} starts ({parts})"
                  + (f": {why}" if why else "") + f"; closest: {reason}")
    elif not fc and violated.any():
        status_name = f"violated:{names[0]}"
    reports = tuple(c.report(contour, s) for c in setup.constraints)
    return Grasp(
        contour=contour, mu=float(mu), s=s, points=frame.points, normals=frame.normals,
        theta=theta, quality=q, force_closure=fc, status=status_name, reason=reason,
        iterations=int(it), law=setup.law.name, start=batch.start[pick],
        trajectory=traj[:it + 1, :2], trajectory_theta=traj[:it + 1, 2:4],
        trajectory_active=_mask_bits(traj[:it + 1, 4], len(setup.hard)),
        target_quality=setup.target_quality, n_starts=int(fractions.shape[0]),
        total_iterations=int(batch.iterations.sum()), elapsed_s=time.perf_counter() - t0,
        constraints=reports, hard_constraints=tuple(c.name for c in setup.hard))


def _mask_bits(mask: np.ndarray, k: int) -> np.ndarray:
    m = mask.astype(np.int64)
    return (m[:, None] >> np.arange(k)[None, :]) & 1 == 1
