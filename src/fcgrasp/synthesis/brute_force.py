"""The brute-force baseline: every pair of ``N`` arc-length samples.

This is how antipodal grasp samplers search; it is the reference the control
laws are benchmarked against (``benchmarks/bench_synthesis.py``) and an
independent check in the tests.
"""

from __future__ import annotations

import math
import time

import numba
import numpy as np

from ..closure.errors import friction_half_angle
from ..geometry.fourier import _frames_batch
from .result import Grasp

__all__ = ["brute_force"]


@numba.njit(cache=True)
def _best_pair(frames, min_d, max_d):
    n = frames.shape[0]
    best = -np.inf  # the largest min(cos theta1, cos theta2) = the smallest max theta
    best_d = np.inf
    bi = 0
    bj = 1
    for i in range(n):
        x1 = frames[i, 0]
        y1 = frames[i, 1]
        n1x = -frames[i, 3]
        n1y = frames[i, 2]
        for j in range(i + 1, n):
            dx = frames[j, 0] - x1
            dy = frames[j, 1] - y1
            d = math.sqrt(dx * dx + dy * dy)
            if d < min_d or d >= max_d:
                continue
            lx = dx / d
            ly = dy / d
            n2x = -frames[j, 3]
            n2y = frames[j, 2]
            c1 = n1x * lx + n1y * ly
            c2 = -(n2x * lx + n2y * ly)
            c = min(c1, c2)
            if c > best or (c == best and d < best_d):
                best = c
                best_d = d
                bi = i
                bj = j
    return bi, bj, best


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
    alpha = friction_half_angle(mu)
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 3:
        raise ValueError(f"samples: expected an integer >= 3, got {samples!r}")
    s_all = np.arange(samples) * (contour.length / samples)
    frames = _frames_batch(s_all, contour.kernel_args)
    lo = 1e-3 * contour.scale
    hi = np.inf
    if max_opening is not None:
        if not (isinstance(max_opening, (int, float)) and max_opening > 0):
            raise ValueError(f"max_opening: expected a positive number, got {max_opening!r}")
        hi = float(max_opening)
    if min_opening is not None:
        if not (isinstance(min_opening, (int, float)) and min_opening > 0):
            raise ValueError(f"min_opening: expected a positive number, got {min_opening!r}")
        lo = max(lo, float(min_opening) * (1 + 1e-12))
    i, j, best = _best_pair(frames, lo, hi)
    if not np.isfinite(best):
        raise ValueError("max_opening: no sampled pair has an opening in the allowed range")
    s = s_all[[i, j]]
    f = contour.evaluate(s)
    d = f.points[1] - f.points[0]
    ell = d / np.linalg.norm(d)
    theta = np.arccos(np.clip([f.normals[0] @ ell, -(f.normals[1] @ ell)], -1.0, 1.0))
    q = (alpha - float(np.max(theta))) / alpha
    fc = bool(np.max(theta) <= alpha)
    return Grasp(
        contour=contour, mu=float(mu), s=s, points=f.points, normals=f.normals, theta=theta,
        quality=q, force_closure=fc, status="converged" if fc else "no_force_closure",
        reason=(f"best of {samples * (samples - 1) // 2} sampled pairs: "
                f"max theta {math.degrees(float(np.max(theta))):.2f} deg"),
        iterations=0, law="brute_force", start=s, trajectory=s[None, :],
        trajectory_theta=theta[None, :], target_quality=0.0, n_starts=1,
        total_iterations=0, elapsed_s=time.perf_counter() - t0)
