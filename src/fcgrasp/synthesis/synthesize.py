"""Grasp synthesis by control: one start, or the best of a batch of starts."""

from __future__ import annotations

import math
import time

import numpy as np

from ..closure.errors import _pair_states, friction_half_angle
from ..closure.laws import COLLAPSED, STATUS_NAMES, _run_batch, _run_pair, get_law
from .result import Grasp

__all__ = ["synthesize", "spread_starts", "DEFAULT_STARTS", "DEFAULT_TARGET_QUALITY"]

#: Number of spread starts when neither ``start`` nor ``starts`` is given.
DEFAULT_STARTS = 32
#: Stop a run once its quality ``m`` reaches this value.
DEFAULT_TARGET_QUALITY = 0.99
#: Contacts closer than this (times ``R``) have collapsed together.
MIN_OPENING = 1e-3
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
    if not np.all(np.isfinite(arr)) or np.any(arr < 0.0) or np.any(arr >= 1.0):
        raise ValueError(f"{name}: fractions must lie in [0, 1)")
    gap = np.abs(arr[:, 0] - arr[:, 1])
    if np.any(np.minimum(gap, 1.0 - gap) < 1e-9):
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


def synthesize(contour, *, mu: float, start=None, starts=None, law=None,
               target_quality: float = DEFAULT_TARGET_QUALITY,
               max_iter: int | None = None) -> Grasp:
    """Find two force-closure grasping points by control (Section IV).

    The contacts move along the contour under the control law until the
    grasp reaches ``target_quality``, stalls, or hits ``max_iter``.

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
        fractions. All starts run as one compiled batch.
    law : str or law instance, optional
        ``"lm"`` (default), ``"gradient"`` (the paper's eq. (8)) or
        ``"tanh"`` (eq. (18)); see :mod:`fcgrasp.closure.laws`.
    target_quality : float
        Stop a run once ``m >= target_quality``, in ``[0, 1)``.
    max_iter : int, optional
        Iteration cap per start (default: the law's).

    Returns
    -------
    Grasp
        For several starts: the force-closure run of highest quality, where
        qualities at or above ``target_quality`` count as equal and the
        smaller finger opening wins among them. Runs whose contacts collapsed
        are never reported as grasps. If no run reaches force closure, the
        run closest to it is returned with ``force_closure=False`` and
        ``status="no_force_closure"``.

    Examples
    --------
    >>> import fcgrasp
    >>> from fcgrasp.shapes import ellipse
    >>> g = fcgrasp.synthesize(ellipse(3.0, 2.0), mu=0.364, start=(0.1, 0.4))
    >>> bool(g.force_closure), g.status
    (True, 'converged')
    """
    t0 = time.perf_counter()
    alpha = friction_half_angle(mu)
    law = get_law(law)
    if isinstance(target_quality, bool) or not isinstance(target_quality, (int, float)) \
            or not (0.0 <= target_quality < 1.0):
        raise ValueError(f"target_quality: expected a number in [0, 1), got {target_quality!r}")
    max_iter = law.default_max_iter if max_iter is None else _check_int(max_iter, "max_iter")
    if start is not None and starts is not None:
        raise ValueError("start: give either start or starts, not both")
    if start is not None:
        fractions = _check_fractions(start, "start")
        if fractions.shape[0] != 1:
            raise ValueError(f"start: wrong shape {np.shape(start)}, expected (2,)")
    elif starts is None or isinstance(starts, (int, np.integer)) and not isinstance(starts, bool):
        n = DEFAULT_STARTS if starts is None else _check_int(starts, "starts")
        fractions = spread_starts(n)
    else:
        fractions = _check_fractions(starts, "starts")

    scale = contour.scale
    curve = contour.kernel_args
    code, params = law.kernel_params(scale)
    target = alpha * (1.0 - float(target_quality))
    min_d = MIN_OPENING * scale
    stall = STALL_STEP[law.name] * scale
    s0 = fractions * contour.length

    final, status, iters = _run_batch(s0, curve, code, params, target, min_d, stall, max_iter)
    state = _pair_states(final, curve)
    theta_max = np.max(np.abs(state[:, :2]), axis=1)
    qual = (alpha - theta_max) / alpha
    ok = (theta_max <= alpha) & (status != COLLAPSED)
    if np.any(ok):
        score = np.where(ok, np.minimum(qual, target_quality), -np.inf)
        best = np.max(score)
        tied = np.nonzero(score >= best - 1e-12)[0]
        pick = int(tied[np.argmin(state[tied, 6])])
    else:
        score = np.where(status != COLLAPSED, qual, -np.inf)
        pick = int(np.argmax(score)) if np.any(np.isfinite(score)) else 0

    # re-run the chosen start, recording its trajectory (deterministic)
    traj = np.empty((max_iter + 1, 4))
    a, b, st, it = _run_pair(s0[pick, 0], s0[pick, 1], curve, code, params, target,
                             min_d, stall, max_iter, traj)
    s = np.array([a, b])
    frame = contour.evaluate(s)
    phi = _pair_states(s[None, :], curve)[0, :2]
    theta = np.abs(phi)
    q = (alpha - float(np.max(theta))) / alpha
    fc = bool(np.max(theta) <= alpha and st != COLLAPSED)
    status_name = STATUS_NAMES[st]
    reason = _describe(status_name, float(np.max(theta)), alpha, q, it)
    if not fc and fractions.shape[0] > 1:
        counts = {name: int(np.sum(status == code_)) for code_, name in enumerate(STATUS_NAMES)}
        parts = ", ".join(f"{v} {k}" for k, v in counts.items() if v)
        reason = (f"no force-closure grasp from {fractions.shape[0]} starts ({parts}); "
                  f"closest: {reason}")
        status_name = "no_force_closure"
    return Grasp(
        contour=contour, mu=float(mu), s=s, points=frame.points, normals=frame.normals,
        theta=theta, quality=q, force_closure=fc, status=status_name, reason=reason,
        iterations=int(it), law=law.name, start=s0[pick], trajectory=traj[:it + 1, :2],
        trajectory_theta=traj[:it + 1, 2:], target_quality=float(target_quality),
        n_starts=int(fractions.shape[0]), total_iterations=int(np.sum(iters)),
        elapsed_s=time.perf_counter() - t0)
