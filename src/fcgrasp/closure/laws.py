"""Control laws that move a contact pair along the contour (Section IV).

Every law decreases the Lyapunov function ``V = (theta1**2 + theta2**2) / 2``
of eq. (7). They differ in how far they step along its descent direction:

``GradientLaw`` -- the paper's law (8)-(9) as written
    ``u = -lambda (A1^T e1 + A2^T e2)``, ``s <- s + dt u``. Along the flow,
    ``V_dot = -lambda |grad V|**2 < 0`` away from critical points; the
    sampled law keeps ``V`` decreasing when the step ``eta = lambda dt`` is
    below ``2 / lambda_max(J^T J)`` (about ``2 / (kappa + 1/d)**2``).
    The default gain ``lambda = R**2`` (``R = L / 2 pi``) with ``dt = 0.5``
    makes it scale-free; it is slow on flat faces, where ``grad V`` nearly
    vanishes.

``TanhLaw`` -- the normalised form of eq. (18) without constraints
    ``u = -lambda tanh(R grad V)`` elementwise: each component keeps the sign
    of the gradient, so ``V_dot = -lambda sum |g_i| tanh(R |g_i|) < 0``;
    the speed is bounded by ``lambda``. Measuring the gradient in units of
    ``R`` (the paper leaves the units free) makes it scale-free; default
    ``lambda = R`` with ``dt = 0.05``.

``LevenbergMarquardt`` -- the default
    A damped Gauss-Newton step on the residual ``e = (phi1, phi2)``:
    ``ds = -(J^T J + nu I)^-1 J^T e``, clipped to ``max_step R``. A step is
    accepted only if ``V`` decreases (then ``nu`` shrinks), otherwise it is
    rejected and ``nu`` grows; so ``V`` decreases at every accepted step and
    is a Lyapunov function of the sampled closed loop. Near a grasp it
    converges quadratically: a handful of iterations where the fixed-step
    gradient needs hundreds (``benchmarks/bench_synthesis.py``).

All laws wrap ``s`` modulo ``L`` (eq. (9)), stop at a target quality, on a
stall, on a collapse of the two contacts, or at an iteration cap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from ..geometry.fourier import _frame_at_s, _wrap
from .constraints import _constraint_terms
from .errors import _pair_from_frames

__all__ = ["GradientLaw", "TanhLaw", "LevenbergMarquardt", "LAWS", "get_law",
           "CONVERGED", "STALLED", "MAX_ITER", "COLLAPSED", "STATUS_NAMES"]

CONVERGED = 0
STALLED = 1
MAX_ITER = 2
COLLAPSED = 3
#: Status names by code.
STATUS_NAMES = ("converged", "stalled", "max_iter", "collapsed")

_GRADIENT = 0
_TANH = 1
_LM = 2
#: An accepted LM step that lowers V by less than this fraction is a stall:
#: near a zero of e the decrease is quadratic, so a creeping decrease means a
#: local minimum of V with e != 0 (or a plateau of it).
_SLOW = 1e-6


def _positive(value, name):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not math.isfinite(value) or value <= 0:
        raise ValueError(f"{name}: expected a positive number, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class GradientLaw:
    """The paper's gradient law, eq. (8)-(9).

    Parameters
    ----------
    gain : float, optional
        ``lambda`` in length**2 per unit time; default ``R**2``.
    dt : float
        Sampling time ``Delta t``; the step is ``eta = lambda dt``.
    constraint_step : float
        Base step of the tanh-normalised constraint terms (eq. (18)) while a
        constraint is on, as a multiple of ``R`` (times the constraint's gain).
    """

    gain: float | None = None
    dt: float = 0.5
    constraint_step: float = 0.05
    name = "gradient"
    default_max_iter = 2000

    def __post_init__(self):
        if self.gain is not None:
            _positive(self.gain, "gain")
        _positive(self.dt, "dt")
        _positive(self.constraint_step, "constraint_step")

    def kernel_params(self, scale: float) -> tuple[int, np.ndarray]:
        lam = scale * scale if self.gain is None else float(self.gain)
        return _GRADIENT, np.array([lam * self.dt, 0.0, 0.0, 0.0, self.constraint_step * scale])


@dataclass(frozen=True)
class TanhLaw:
    """The tanh-normalised law of eq. (18) (force-closure term only).

    Parameters
    ----------
    gain : float, optional
        ``lambda`` in length per unit time; default ``R``.
    dt : float
        Sampling time ``Delta t``; a step is at most ``lambda dt``.
    """

    gain: float | None = None
    dt: float = 0.05
    name = "tanh"
    default_max_iter = 2000

    def __post_init__(self):
        if self.gain is not None:
            _positive(self.gain, "gain")
        _positive(self.dt, "dt")

    def kernel_params(self, scale: float) -> tuple[int, np.ndarray]:
        lam = scale if self.gain is None else float(self.gain)
        return _TANH, np.array([lam * self.dt, scale, 0.0, 0.0, lam * self.dt])


@dataclass(frozen=True)
class LevenbergMarquardt:
    """Damped Gauss-Newton (Levenberg-Marquardt) descent of ``V`` with backtracking.

    Parameters
    ----------
    damping : float
        Initial damping ``nu R**2`` (dimensionless).
    max_step : float
        Largest step, as a multiple of ``R``.
    constraint_step : float
        Largest step while a constraint is on, as a multiple of ``R``.
    """

    damping: float = 1e-2
    max_step: float = 1.0
    constraint_step: float = 0.5
    name = "lm"
    default_max_iter = 100

    def __post_init__(self):
        _positive(self.damping, "damping")
        _positive(self.max_step, "max_step")
        _positive(self.constraint_step, "constraint_step")

    def kernel_params(self, scale: float) -> tuple[int, np.ndarray]:
        r2 = scale * scale
        return _LM, np.array([self.damping / r2, 1e-9 / r2, 1e8 / r2, self.max_step * scale,
                              self.constraint_step * scale])


#: Law classes by name.
LAWS = {"lm": LevenbergMarquardt, "gradient": GradientLaw, "tanh": TanhLaw}


def get_law(law):
    """A law instance from ``None`` (the default), a name or an instance.

    Raises
    ------
    ValueError
        For an unknown name; the message lists the valid ones.
    """
    if law is None:
        return LevenbergMarquardt()
    if isinstance(law, str):
        try:
            return LAWS[law]()
        except KeyError:
            raise ValueError(f"law: unknown law {law!r}, expected one of "
                             f"{', '.join(sorted(LAWS))}") from None
    if isinstance(law, (GradientLaw, TanhLaw, LevenbergMarquardt)):
        return law
    raise ValueError(f"law: expected a law name or instance, got {type(law).__name__}")


@numba.njit(cache=True, inline="always")
def _record(traj, row, s1, s2, phi1, phi2, mask):
    if row < traj.shape[0]:
        traj[row, 0] = s1
        traj[row, 1] = s2
        traj[row, 2] = abs(phi1)
        traj[row, 3] = abs(phi2)
        traj[row, 4] = mask


@numba.njit(cache=True, inline="always")
def _constraints(mask, ckind, cparam, cgain, s1, s2, x1, y1, t1x, t1y, k1, x2, y2, t2x, t2y,
                 k2, curve, law, cstep):
    """Hysteresis update of the constraints' on/off bits and their control term.

    A constraint switches on where it is violated and off where it is released
    (eq. (12)); the returned step is the constraint part of eq. (19) for the
    constraints that are on.

    Returns ``(mask, any_violated, u1, u2)``.
    """
    scale = curve[4] / (2.0 * math.pi)
    any_violated = False
    u1 = 0.0
    u2 = 0.0
    vsum = 0.0
    for i in range(ckind.shape[0]):
        v, g1, g2, violated, released = _constraint_terms(
            ckind[i], cparam[i], s1, s2, x1, y1, t1x, t1y, k1, x2, y2, t2x, t2y, k2, curve)
        bit = np.int64(1) << i
        if violated:
            any_violated = True
            mask |= bit
        elif released:
            mask &= ~bit
        if mask & bit:
            if law == _LM:  # gradient of V_c = sum gain_i V_i
                vsum += cgain[i] * v
                u1 += cgain[i] * g1
                u2 += cgain[i] * g2
            else:  # eq. (18)-(19): tanh-normalised terms
                u1 -= cgain[i] * cstep * math.tanh(scale * g1)
                u2 -= cgain[i] * cstep * math.tanh(scale * g2)
    if law == _LM and mask != 0:
        # Gauss-Newton step to V_c = 0, reading V_c as e**2 / 2:
        # ds = -e grad e / |grad e|**2 = -2 V_c grad V_c / |grad V_c|**2
        g2sum = u1 * u1 + u2 * u2
        if g2sum > 0.0:
            f = -2.0 * vsum / g2sum
            u1 *= f
            u2 *= f
        else:
            u1 = 0.0
            u2 = 0.0
    return mask, any_violated, u1, u2


@numba.njit(cache=True)
def _run_pair(s1, s2, curve, law, params, target, min_d, stall_tol, max_iter, traj,
              ckind, cparam, cgain, good):
    """Run one contact pair to a stop, under the hard constraints given.

    Parameters
    ----------
    s1, s2 : float
        Start arc lengths.
    curve : tuple
        Kernel arguments of the contour.
    law : int
        0 gradient, 1 tanh, 2 Levenberg-Marquardt.
    params : ndarray of shape (5,)
        Law parameters from ``kernel_params``; ``params[4]`` is the base step of
        the constraint terms.
    target : float
        Stop when ``max(theta1, theta2) <= target`` (radians) and no hard
        constraint is violated.
    min_d : float
        Smallest admissible opening ``|p1 - p2|``.
    stall_tol : float
        Steps shorter than this (length) count as a stall.
    max_iter : int
    traj : ndarray of shape (T, 5)
        Filled with ``s1, s2, theta1, theta2, mask`` per iteration (row 0 is
        the start; ``mask`` has bit ``i`` set while constraint ``i`` is on)
        while rows last; pass shape (0, 5) not to record.
    ckind, cparam, cgain : ndarray of shape (k,), (k, 4), (k,)
        Hard constraints (see :mod:`fcgrasp.closure.constraints`); ``k = 0``
        for none.
    good : float
        Once ``max theta <= good`` (a grasp good enough), also stop as
        converged when a step fails to halve ``V``: the convergence has become
        linear (a degenerate grasp, or a fixed-step law) and going on to
        ``target`` would only creep. Pass ``good = target`` to stop at ``target``.

    Returns
    -------
    s1, s2, status, iterations

    Notes
    -----
    While any constraint is on, the step is the constraint part of eq. (19)
    with the force-closure gain switched off (eq. (21)): the sum of
    ``gain_i * step * tanh(R grad V_i)`` for the gradient and tanh laws (the
    constraint errors are not angles, which is why the paper normalises them
    by tanh). The Levenberg-Marquardt law takes instead the Gauss-Newton step
    that zeroes ``V_c = sum gain_i V_i`` over the constraints that are on
    (the gains of eq. (20) as weights), capped at ``params[4]``: it reaches
    the constraint's goal in a few iterations where the tanh terms, linear
    near the goal, creep. Otherwise the force-closure law steps; the Levenberg-Marquardt law
    also rejects a trial that would violate a hard constraint, so that once
    inside the constraints it stays there.
    """
    length = curve[4]
    cstep = params[4]
    s1 = _wrap(s1, length)
    s2 = _wrap(s2, length)
    x1, y1, t1x, t1y, k1 = _frame_at_s(s1, curve)
    x2, y2, t2x, t2y, k2 = _frame_at_s(s2, curve)
    phi1, phi2, j11, j12, j21, j22, d = _pair_from_frames(x1, y1, t1x, t1y, k1,
                                                          x2, y2, t2x, t2y, k2)
    mask, violated, cu1, cu2 = _constraints(np.int64(0), ckind, cparam, cgain, s1, s2,
                                            x1, y1, t1x, t1y, k1, x2, y2, t2x, t2y, k2,
                                            curve, law, cstep)
    _record(traj, 0, s1, s2, phi1, phi2, mask)
    status = MAX_ITER
    it = 0
    if d < min_d:
        return s1, s2, COLLAPSED, 0
    v = 0.5 * (phi1 * phi1 + phi2 * phi2)
    nu = params[0]
    rejected_close = False
    while True:
        if max(abs(phi1), abs(phi2)) <= target and not violated:
            status = CONVERGED
            break
        if it >= max_iter:
            status = MAX_ITER
            break
        it += 1
        if mask != 0 or law != _LM:
            # the constraint phase (any law), or the fixed-step laws
            if mask != 0:
                d1 = cu1
                d2 = cu2
                if law == _LM:
                    norm = math.sqrt(d1 * d1 + d2 * d2)
                    if norm > params[4]:
                        d1 *= params[4] / norm
                        d2 *= params[4] / norm
            else:
                g1 = j11 * phi1 + j21 * phi2
                g2 = j12 * phi1 + j22 * phi2
                if law == _GRADIENT:
                    d1 = -params[0] * g1
                    d2 = -params[0] * g2
                else:
                    d1 = -params[0] * math.tanh(params[1] * g1)
                    d2 = -params[0] * math.tanh(params[1] * g2)
            s1 = _wrap(s1 + d1, length)
            s2 = _wrap(s2 + d2, length)
            x1, y1, t1x, t1y, k1 = _frame_at_s(s1, curve)
            x2, y2, t2x, t2y, k2 = _frame_at_s(s2, curve)
            phi1, phi2, j11, j12, j21, j22, d = _pair_from_frames(x1, y1, t1x, t1y, k1,
                                                                  x2, y2, t2x, t2y, k2)
            mask, violated, cu1, cu2 = _constraints(mask, ckind, cparam, cgain, s1, s2,
                                                    x1, y1, t1x, t1y, k1, x2, y2, t2x, t2y,
                                                    k2, curve, law, cstep)
            _record(traj, it, s1, s2, phi1, phi2, mask)
            if d < min_d:
                status = COLLAPSED
                break
            vn = 0.5 * (phi1 * phi1 + phi2 * phi2)
            if mask == 0 and not violated and max(abs(phi1), abs(phi2)) <= good \
                    and vn > 0.5 * v:
                status = CONVERGED  # good enough, and only creeping on
                v = vn
                break
            v = vn
            if max(abs(d1), abs(d2)) < stall_tol and (max(abs(phi1), abs(phi2)) > target
                                                       or violated):
                status = STALLED
                break
            continue
        # Levenberg-Marquardt on the force-closure errors, inside the constraints
        g1 = j11 * phi1 + j21 * phi2
        g2 = j12 * phi1 + j22 * phi2
        h11 = j11 * j11 + j21 * j21 + nu
        h12 = j11 * j12 + j21 * j22
        h22 = j12 * j12 + j22 * j22 + nu
        det = h11 * h22 - h12 * h12
        d1 = -(h22 * g1 - h12 * g2) / det
        d2 = -(h11 * g2 - h12 * g1) / det
        norm = math.sqrt(d1 * d1 + d2 * d2)
        if norm < stall_tol:
            status = STALLED  # a critical point of V (or V at machine precision)
            it -= 1
            break
        if norm > params[3]:
            d1 *= params[3] / norm
            d2 *= params[3] / norm
        t1 = _wrap(s1 + d1, length)
        t2 = _wrap(s2 + d2, length)
        a1, b1, a1x, a1y, ka = _frame_at_s(t1, curve)
        a2, b2, a2x, a2y, kb = _frame_at_s(t2, curve)
        q1, q2, m11, m12, m21, m22, dn = _pair_from_frames(a1, b1, a1x, a1y, ka,
                                                           a2, b2, a2x, a2y, kb)
        vn = 0.5 * (q1 * q1 + q2 * q2)
        tmask, tviol, tu1, tu2 = _constraints(mask, ckind, cparam, cgain, t1, t2, a1, b1,
                                              a1x, a1y, ka, a2, b2, a2x, a2y, kb, curve, law,
                                              cstep)
        if dn >= min_d and vn < v and not tviol:
            s1 = t1
            s2 = t2
            x1, y1, t1x, t1y, k1, x2, y2, t2x, t2y, k2 = a1, b1, a1x, a1y, ka, a2, b2, a2x, a2y, kb
            phi1, phi2, j11, j12, j21, j22, d = q1, q2, m11, m12, m21, m22, dn
            mask, violated, cu1, cu2 = tmask, tviol, tu1, tu2
            slow = v - vn < _SLOW * v
            creep = vn > 0.5 * v
            v = vn
            nu = max(nu / 3.0, params[1])
            rejected_close = False
            _record(traj, it, s1, s2, phi1, phi2, mask)
            theta = max(abs(phi1), abs(phi2))
            if creep and theta <= good:
                status = CONVERGED  # good enough, and only creeping on
                break
            if slow and theta > target:
                status = STALLED  # creeping into a local minimum
                break
        else:
            rejected_close = dn < min_d
            nu *= 4.0
            _record(traj, it, s1, s2, phi1, phi2, mask)
            if nu > params[2]:
                status = COLLAPSED if rejected_close else STALLED
                break
    return s1, s2, status, it


@numba.njit(cache=True, parallel=True)
def _run_batch(starts, curve, law, params, target, min_d, stall_tol, max_iter, ckind, cparam,
               cgain, good):
    """Run a batch of starts ``(B, 2)``; returns final ``s (B, 2)``, status, iterations.

    The starts are independent and run on all cores (``numba.prange``).
    """
    n = starts.shape[0]
    final = np.empty((n, 2))
    status = np.empty(n, dtype=np.int64)
    iters = np.empty(n, dtype=np.int64)
    empty = np.empty((0, 5))
    for i in numba.prange(n):
        a, b, st, it = _run_pair(starts[i, 0], starts[i, 1], curve, law, params, target,
                                 min_d, stall_tol, max_iter, empty, ckind, cparam, cgain,
                                 good)
        final[i, 0] = a
        final[i, 1] = b
        status[i] = st
        iters[i] = it
    return final, status, iters


#: No constraints, as kernel arrays.
NO_CONSTRAINTS = (np.zeros(0, dtype=np.int64), np.zeros((0, 4)), np.zeros(0))
