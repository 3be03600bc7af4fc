"""The ``n``-finger brute-force baseline: every ``n``-tuple of ``N`` arc-length samples.

Compiled (:func:`fcgrasp._kernels.multi.best_tuple`, on all cores); ``C(N, n)`` tuples,
(``C(128, 3) = 341,376`` triples of ``N = 128`` samples). The benchmark and the
tests compare the control law's grasps with it; the law's multi-start search seeds from
the best tuples of a coarse sampling spread by arc length and by turning
(:func:`finger_seeds`, :func:`turning_samples`). Conventions:
``docs/conventions.md``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .. import checks
from .._kernels.curve import frames_batch
from .._kernels.tuples import best_tuple, top_tuples
from ..closure.constraints import build_constraints
from ..closure.fingers import FingerProblem
from ..geometry.contour import Contour

__all__ = ["FingerBruteForce", "brute_force_fingers", "finger_seeds", "turning_samples",
           "SEED_SAMPLES", "SEED_TUPLES", "SEED_COUNT"]

#: The coarse seeds: the best tuples of at most this many samples (fewer for more fingers,
#: so that the tuples are at most :data:`SEED_TUPLES`) ...
SEED_SAMPLES = 32
SEED_TUPLES = 5000
#: ... at most this many, with different first contacts.
SEED_COUNT = 8
#: Samples of the turning table of the seeds' sampling.
_TURNING_SAMPLES = 512
#: The most tuples a brute force may try.
MAX_TUPLES = 50_000_000


@dataclass(frozen=True)
class FingerBruteForce:
    """The best ``n``-tuple of samples.

    Attributes
    ----------
    s : ndarray of shape (n,)
        Arc lengths of the best tuple (NaN when no tuple qualifies).
    epsilon : float
        Its quality; ``-inf`` when no tuple qualifies.
    samples, tuples : int
        ``N`` and the number of tuples tried.
    elapsed_s : float
    """

    s: np.ndarray
    epsilon: float
    samples: int
    tuples: int
    elapsed_s: float

    @property
    def force_closure(self) -> bool:
        """bool: the best tuple is force closure."""
        return self.epsilon > 0.0


def _sampled(contour, problem, samples, s=None):
    s = np.arange(samples) * contour.length / samples if s is None else s
    frames = frames_batch(s, contour.curve)
    ok = np.ones(samples, dtype=np.bool_)
    for arc in problem.arcs:
        ok &= ~arc.inside(s / contour.length)
    c = contour.centroid
    return s, frames, ok, float(c[0]), float(c[1])


def brute_force_fingers(contour, *, fingers: int, mu: float, samples: int = 128,
                        max_opening=None, min_opening=None, avoid=None,
                        constraints=None) -> FingerBruteForce:
    """The best ``fingers``-tuple of ``samples`` equally spaced arc lengths by epsilon.

    Parameters
    ----------
    contour : Contour
    fingers : int
    mu : float
    samples : int
        ``N``; ``C(N, fingers)`` tuples, at most 50 million.
    max_opening, min_opening, avoid, constraints
        As :func:`fcgrasp.synthesis.multi.synthesize_fingers`; tuples breaking them, or
        with two contacts collapsed, are skipped.

    Returns
    -------
    FingerBruteForce
    """
    t0 = time.perf_counter()
    checks.instance(contour, "contour", Contour)
    cons = build_constraints(constraints=constraints, max_opening=max_opening,
                             min_opening=min_opening, avoid=avoid)
    problem = FingerProblem.build(fingers=fingers, mu=mu, constraints=cons)
    n_samples = checks.integer(samples, "samples", low=problem.fingers)
    total = math.comb(n_samples, problem.fingers)
    if total > MAX_TUPLES:
        raise ValueError(f"samples: {n_samples} samples give {total} tuples of "
                         f"{problem.fingers}, more than {MAX_TUPLES}")
    s, frames, ok, cx, cy = _sampled(contour, problem, n_samples)
    idx, q, count = best_tuple(frames, ok, problem.fingers, cx, cy, problem.alpha,
                               1.0 / contour.scale, problem.min_distance(contour),
                               problem.min_spacing, problem.max_span)
    best = s[idx] if q > -np.inf else np.full(problem.fingers, np.nan)
    best = np.array(best)
    best.setflags(write=False)
    return FingerBruteForce(s=best, epsilon=float(q), samples=n_samples, tuples=int(count),
                            elapsed_s=time.perf_counter() - t0)


def turning_samples(contour, samples: int, offsets=(0.5,)) -> np.ndarray:
    """Arc lengths ``(len(offsets), samples)`` equally spaced in
    ``g(s) = (s / L + A(s) / A(L)) / 2``, ``A(s)`` the absolute turning ``int |kappa| ds``
    up to ``s``: half the samples spread by arc length, half by the turn of the normal, so
    that rounded corners, where the normal sweeps its directions over a short arc, hold
    samples. Row ``r`` places sample ``k`` at ``g = (k + offsets[r]) / samples``."""
    L = contour.length
    ds = L / _TURNING_SAMPLES
    s = np.arange(_TURNING_SAMPLES) * ds
    turn = np.abs(frames_batch(s, contour.curve)[:, 4])
    a = np.concatenate([[0.0], np.cumsum(0.5 * (turn[1:] + turn[:-1]) * ds)])
    total = a[-1] + 0.5 * (turn[-1] + turn[0]) * ds  # >= 2 pi on a closed curve
    g = np.append(0.5 * s / L + 0.5 * a / total, 1.0)
    t = (np.arange(samples)[None, :] + np.asarray(offsets, dtype=float)[:, None]) / samples
    return np.mod(np.interp(t, g, np.append(s, L)), L)


def finger_seeds(contour, problem, *, samples: int = SEED_SAMPLES,
                 count: int = SEED_COUNT) -> np.ndarray:
    """Start fractions ``(m, n)``, ``m <= count``: the best ``n``-tuples of at most
    ``samples`` contour samples (:func:`turning_samples`; at most :data:`SEED_TUPLES`
    tuples) that satisfy the problem's constraints, one per first contact."""
    n = problem.fingers
    m = samples
    while m > 2 * n and math.comb(m, n) > SEED_TUPLES:
        m -= 1
    if math.comb(m, n) > 20 * SEED_TUPLES:
        return np.empty((0, n))
    grid, shifted = turning_samples(contour, m, offsets=(0.5, 0.75))
    s, frames, ok, cx, cy = _sampled(contour, problem, m, grid)
    idx, _ = top_tuples(frames, ok, n, cx, cy, problem.alpha, 1.0 / contour.scale,
                        problem.min_distance(contour), problem.min_spacing, problem.max_span,
                        count)
    # the odd contacts a quarter sample on: seeds off the sampling grid, never symmetric
    seeds = grid[idx]
    seeds[:, 1::2] = shifted[idx][:, 1::2]
    return np.mod(seeds / contour.length, 1.0)
