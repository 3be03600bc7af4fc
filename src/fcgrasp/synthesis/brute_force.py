"""The brute-force baseline: every pair of ``N`` arc-length samples.

This is how antipodal grasp samplers search; it is the reference the control
laws are benchmarked against (``benchmarks/bench_synthesis.py``) and an
independent check in the tests. The pairs are scanned by
:func:`fcgrasp._kernels.brute.best_pair` and the best one judged by the same
grasp test as synthesis; conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import math
import time

import numpy as np

from .. import checks
from .._kernels.brute import best_pair
from .._kernels.curve import frames_batch
from .._kernels.grasp import assess
from ..closure.problem import Problem
from ..geometry.contour import Contour
from .result import Grasp

__all__ = ["brute_force"]


def brute_force(contour, *, mu: float, samples: int = 256, max_opening: float | None = None,
                min_opening: float | None = None) -> Grasp:
    """The best grasp among all pairs of ``samples`` points uniform in arc length.

    Parameters
    ----------
    contour : Contour
    mu : float
        Friction coefficient.
    samples : int
        Number ``N`` of arc-length samples; ``N (N - 1) / 2`` pairs are tried.
    max_opening, min_opening : float, optional
        Only pairs with ``min_opening < |p1 - p2| < max_opening`` are tried
        (the baseline for the opening constraints).

    Returns
    -------
    Grasp
        The pair of smallest ``max(theta1, theta2)`` (law ``"brute_force"``,
        no iterations), ``status="converged"`` if it is force closure and
        ``"no_force_closure"`` otherwise.
    """
    t0 = time.perf_counter()
    checks.instance(contour, "contour", Contour)
    samples = checks.integer(samples, "samples", low=3)
    problem = Problem.from_options(mu=mu, max_opening=max_opening, min_opening=min_opening)
    s_all = np.arange(samples) * (contour.length / samples)
    frames = frames_batch(s_all, contour.curve)
    lo = problem.min_distance(contour)
    hi = np.inf
    if max_opening is not None:
        hi = float(max_opening)
    if min_opening is not None:
        lo = max(lo, float(min_opening) * (1 + 1e-12))
    i, j, best = best_pair(frames, lo, hi)
    if not np.isfinite(best):
        raise ValueError("max_opening: no sampled pair has an opening in the allowed range")
    s = s_all[[i, j]]
    f = contour.evaluate(s)
    state = assess(s[None, :], contour.curve, problem.kernel(contour))[0]
    theta = state[:2]
    theta_max = float(theta.max())
    fc = bool(state[4] == 1.0)
    return Grasp(
        contour=contour, mu=problem.mu, s=s, points=f.points, normals=f.normals, theta=theta,
        quality=float(problem.quality(theta_max)), force_closure=fc,
        status="converged" if fc else "no_force_closure",
        reason=(f"best of {samples * (samples - 1) // 2} sampled pairs: "
                f"max theta {math.degrees(theta_max):.2f} deg"),
        iterations=0, law="brute_force", start=s, trajectory=s[None, :],
        trajectory_theta=theta[None, :], target_quality=0.0, n_starts=1,
        total_iterations=0, elapsed_s=time.perf_counter() - t0,
        constraints=tuple(c.report(contour, s) for c in problem.constraints),
        hard_constraints=problem.hard_names)
