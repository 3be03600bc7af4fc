"""The control loop of a contact pair, compiled (Sections IV-V, eq. (8)-(9), (18)-(21)).

A run is described by a :class:`Problem` (built by
:meth:`fcgrasp.closure.problem.Problem.kernel`): the law, its parameters as
multiples of powers of the contour's scale ``R = L / 2 pi`` (so one problem
serves every frame of a deforming contour), the target and "good enough"
angles, ``alpha``, the minimal opening and the stall step (times ``R``), the
iteration cap and the hard constraints' arrays. :func:`run_pair` is one loop
whose iterations are either a fixed step (:func:`fixed_step`: the gradient
and tanh laws, and any law's constraint phase of eq. (19)-(21)) or a
Levenberg-Marquardt step with backtracking (:func:`lm_step`). Every step
that is taken decreases ``V`` (the LM law) or follows ``-grad V`` (the fixed
steps), which is what makes ``V`` a Lyapunov function of the sampled loop.
Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba
import numpy as np

from .constraints import update
from .curve import TWO_PI, Curve, frame_at_s, wrap
from .pair import collapsed, pair_from_frames

__all__ = ["Problem", "State", "GRADIENT", "TANH", "LM", "CONVERGED", "STALLED", "MAX_ITER",
           "COLLAPSED", "STATUS_NAMES", "SLOW", "scaled_params", "evaluate", "fixed_step",
           "lm_step", "run_pair", "run_state", "run_batch", "TRAJECTORY_COLUMNS", "with_fields"]

GRADIENT = 0
TANH = 1
LM = 2

CONVERGED = 0
STALLED = 1
MAX_ITER = 2
COLLAPSED = 3
#: Status names by code.
STATUS_NAMES = ("converged", "stalled", "max_iter", "collapsed")
#: Armijo's sufficient-decrease constant of a fixed-step law's sampled step (the usual
#: 1e-4 of Nocedal and Wright, "Numerical Optimization", eq. (3.4)).
ARMIJO = 1e-4
_GO_ON = -1
_CRITICAL = -2  # an LM step too short to take: a critical point of V, not an iteration

#: An accepted LM step that lowers V by less than this fraction is a stall:
#: near a zero of e the decrease is quadratic, so a creeping decrease means a
#: local minimum of V with e != 0 (or a plateau of it).
SLOW = 1e-6
#: Halvings of a constraint step of the LM law before V_c is taken to be at its minimum.
MAX_HALVINGS = 8
#: Columns of a recorded trajectory row.
TRAJECTORY_COLUMNS = 5

#: What a control run solves. ``law``: GRADIENT, TANH or LM; ``coef``, ``power``
#: (5,): the law's parameters are ``coef * R**power`` (LM: the dimensionless damping,
#: its floor and ceiling, the largest step; gradient: the step ``lambda dt``; tanh: ``lambda dt``
#: and the gradient's scale; all: [4] the constraint step); ``target``, ``good``,
#: ``alpha`` (radians): stop at ``max theta <= target``, or once ``<= good`` when
#: a step no longer halves ``V``; ``min_opening``, ``stall`` (times ``R``);
#: ``max_iter``; ``ckind`` (k,), ``cparam`` (k, 4), ``cgain`` (k,): hard constraints.
Problem = namedtuple("Problem", ["law", "coef", "power", "target", "good", "alpha",
                                 "min_opening", "stall", "max_iter", "ckind", "cparam",
                                 "cgain"])



def with_fields(problem: tuple, **fields) -> tuple:
    """A problem (a plain tuple, as the kernels take it) with some fields replaced."""
    return tuple(Problem(*problem)._replace(**fields))


#: A contact pair with everything the loop needs: the two frames (point, unit
#: tangent, curvature), the signed errors and their Jacobian, the opening ``d``,
#: the constraints' on/off bits ``mask``, whether any hard constraint is violated,
#: the constraint step ``(cu1, cu2)`` of eq. (19) and ``V_c`` of the constraints on.
State = namedtuple("State", ["s1", "s2", "x1", "y1", "t1x", "t1y", "k1", "x2", "y2", "t2x",
                             "t2y", "k2", "phi1", "phi2", "j11", "j12", "j21", "j22", "d",
                             "mask", "violated", "cu1", "cu2", "vc"])


@numba.njit(cache=True, inline="always")
def _term(c, p, scale):
    # written out for the powers in use, so that the values are exactly the
    # ones a direct formula (damping / R**2, lambda dt with lambda = R**2) gives
    if p == 0.0:
        return c
    if p == 1.0:
        return c * scale
    if p == 2.0:
        return c * (scale * scale)
    if p == -2.0:
        return c / (scale * scale)
    return c * scale ** p


@numba.njit(cache=True, inline="always")
def scaled_params(problem, scale):
    """The law's five parameters at scale ``R``: ``coef * R**power``."""
    problem = Problem(*problem)
    c = problem.coef
    p = problem.power
    return (_term(c[0], p[0], scale), _term(c[1], p[1], scale), _term(c[2], p[2], scale),
            _term(c[3], p[3], scale), _term(c[4], p[4], scale))


@numba.njit(cache=True, inline="always")
def evaluate(s1, s2, mask, curve, law, ckind, cparam, cgain, cstep):
    """The :class:`State` at arc lengths ``(s1, s2)`` (already wrapped), updating the
    constraints' bits ``mask`` by their hysteresis (eq. (12)) for the law ``law`` and the
    hard constraints ``ckind, cparam, cgain``."""
    x1, y1, t1x, t1y, k1 = frame_at_s(s1, curve)
    x2, y2, t2x, t2y, k2 = frame_at_s(s2, curve)
    phi1, phi2, j11, j12, j21, j22, d = pair_from_frames(x1, y1, t1x, t1y, k1,
                                                         x2, y2, t2x, t2y, k2)
    mask, violated, cu1, cu2, vc = update(mask, ckind, cparam, cgain, s1, s2, x1, y1, t1x, t1y,
                                          k1, x2, y2, t2x, t2y, k2, curve, law, cstep)
    return State(s1, s2, x1, y1, t1x, t1y, k1, x2, y2, t2x, t2y, k2, phi1, phi2, j11, j12, j21,
                 j22, d, mask, violated, cu1, cu2, vc)


@numba.njit(cache=True, inline="always")
def _lyapunov(st):
    return 0.5 * (st.phi1 * st.phi1 + st.phi2 * st.phi2)


@numba.njit(cache=True, inline="always")
def _theta(st):
    return max(abs(st.phi1), abs(st.phi2))


@numba.njit(cache=True, inline="always")
def _record(traj, row, st):
    if row < traj.shape[0]:
        traj[row, 0] = st.s1
        traj[row, 1] = st.s2
        traj[row, 2] = abs(st.phi1)
        traj[row, 3] = abs(st.phi2)
        traj[row, 4] = st.mask


@numba.njit(cache=True, inline="always")
def _release(st):
    """The state with every constraint switched off (eq. (12)'s kappa = 0)."""
    return State(st.s1, st.s2, st.x1, st.y1, st.t1x, st.t1y, st.k1, st.x2, st.y2, st.t2x, st.t2y,
                 st.k2, st.phi1, st.phi2, st.j11, st.j12, st.j21, st.j22, st.d, np.int64(0),
                 st.violated, 0.0, 0.0, 0.0)


@numba.njit(cache=True)
def evaluated(s1, s2, mask, curve, law, ckind, cparam, cgain, cstep):
    """:func:`evaluate`, compiled once: the constraint phase calls it at several sites, and
    every site of an inlined kernel costs compilation time (the phase is rarely hot)."""
    return evaluate(s1, s2, mask, curve, law, ckind, cparam, cgain, cstep)


@numba.njit(cache=True)
def constraint_step(st, curve, law, ckind, cparam, cgain, params, stall_tol):
    """One step of the constraint phase of eq. (19)-(21), for any law.

    The force-closure term is off (eq. (21)). The gradient and tanh laws step
    ``-sum gain_i * step * tanh(R grad V_i)`` (eq. (18)); the LM law takes the
    Gauss-Newton step to ``V_c = 0``, capped at ``params[4]`` and halved until
    ``V_c`` decreases. A constraint is released (eq. (12)) when driven back to
    its goal -- or, where the goal cannot be reached (a goal opening below the
    object's width), at the minimum of ``V_c``: once the step no longer lowers
    ``V_c`` and no constraint is violated. A constraint still violated there
    cannot be satisfied from this pair: stalled.

    Returns ``(state, status)``; status ``-1`` to go on.
    """
    d1 = st.cu1
    d2 = st.cu2
    length = curve.length
    if max(abs(d1), abs(d2)) < stall_tol:
        # V_c is stationary (a symmetric pair, such as the two ends of a pen): its
        # gradient gives no direction, so step the length of a constraint step in the
        # best of the four diagonal directions
        best = st
        for k in range(4):
            e1 = params[4] if k < 2 else -params[4]
            e2 = params[4] if k % 2 == 0 else -params[4]
            trial = evaluated(wrap(st.s1 + e1, length), wrap(st.s2 + e2, length), st.mask, curve,
                             law, ckind, cparam, cgain, params[4])
            if trial.vc < best.vc:
                best = trial
        if best.vc < st.vc:
            return best, _GO_ON
        return (st, STALLED) if st.violated else (_release(st), _GO_ON)
    if law == LM:
        norm = math.sqrt(d1 * d1 + d2 * d2)
        if norm > params[4]:
            d1 *= params[4] / norm
            d2 *= params[4] / norm
        for _ in range(MAX_HALVINGS):
            trial = evaluated(wrap(st.s1 + d1, length), wrap(st.s2 + d2, length), st.mask, curve,
                             law, ckind, cparam, cgain, params[4])
            if trial.vc < st.vc:
                return trial, _GO_ON
            d1 *= 0.5
            d2 *= 0.5
        if st.violated:
            return st, STALLED
        return _release(st), _GO_ON
    trial = evaluated(wrap(st.s1 + d1, length), wrap(st.s2 + d2, length), st.mask, curve, law,
                     ckind, cparam, cgain, params[4])
    if trial.mask != 0 and trial.vc >= st.vc and not trial.violated:
        return _release(trial), _GO_ON  # the minimum of V_c, inside the constraints
    return trial, _GO_ON


@numba.njit(cache=True, inline="always")
def fixed_step(st, v, curve, law, target, good, ckind, cparam, cgain, params, min_d, stall_tol):
    """One step of a fixed-step law, or of any law's constraint phase.

    While a constraint is on, :func:`constraint_step`. Otherwise the gradient
    law steps ``-eta grad V`` (eq. (8)-(9)) and the tanh law
    ``-lambda dt tanh(R grad V)`` (eq. (18)).

    Returns ``(state, V, status)``; status ``-1`` to go on.
    """
    if st.mask != 0:
        st, status = constraint_step(st, curve, law, ckind, cparam, cgain, params, stall_tol)
        if status != _GO_ON:
            return st, v, status
        if collapsed(st.d, min_d):
            return st, v, COLLAPSED
        vn = _lyapunov(st)
        if st.mask == 0 and not st.violated and _theta(st) <= good and vn > 0.5 * v:
            return st, vn, CONVERGED
        return st, vn, _GO_ON
    g1 = st.j11 * st.phi1 + st.j21 * st.phi2
    g2 = st.j12 * st.phi1 + st.j22 * st.phi2
    if law == GRADIENT:
        d1 = -params[0] * g1
        d2 = -params[0] * g2
    else:
        d1 = -params[0] * math.tanh(params[1] * g1)
        d2 = -params[0] * math.tanh(params[1] * g2)
    length = curve.length
    trial = evaluate(wrap(st.s1 + d1, length), wrap(st.s2 + d2, length), st.mask, curve, law,
                     ckind, cparam, cgain, params[4])
    vn = _lyapunov(trial)
    # the sampled law must lower V (its Lyapunov function) by a part of what its gradient
    # promises (Armijo's condition): a step that does not overshot the valley it crosses
    # (the fixed step chatters across a kink of max theta) and is halved, down to the stall
    while vn > v + ARMIJO * (g1 * d1 + g2 * d2) and max(abs(d1), abs(d2)) >= stall_tol \
            and not collapsed(trial.d, min_d):
        d1 *= 0.5
        d2 *= 0.5
        trial = evaluate(wrap(st.s1 + d1, length), wrap(st.s2 + d2, length), st.mask, curve,
                         law, ckind, cparam, cgain, params[4])
        vn = _lyapunov(trial)
    st = trial
    if collapsed(st.d, min_d):
        return st, v, COLLAPSED
    theta = _theta(st)
    if st.mask == 0 and not st.violated and theta <= good and vn > 0.5 * v:
        return st, vn, CONVERGED  # good enough, and only creeping on
    if max(abs(d1), abs(d2)) < stall_tol and (theta > target or st.violated):
        return st, vn, STALLED
    return st, vn, _GO_ON


@numba.njit(cache=True, inline="always")
def lm_step(st, v, nu, curve, target, good, ckind, cparam, cgain, params, min_d, stall_tol,
            scale):
    """One damped Gauss-Newton step on ``e = (phi1, phi2)`` with backtracking.

    ``ds = -R (K^T K + nu I)^-1 K^T e`` with ``K = R J`` (``nu`` dimensionless:
    the step of damping ``nu / R**2`` on ``J``), clipped to ``params[3]``; the trial is
    accepted only if ``V`` decreases, the contacts stay apart and no hard
    constraint becomes violated (then ``nu`` shrinks to no less than
    ``params[1]``); otherwise it is rejected and ``nu`` grows fourfold, up to
    ``params[2]``.

    Returns ``(state, V, nu, status)``; status ``-1`` to go on, ``-2`` for a
    step too short to take (a critical point of ``V``).
    """
    # dimensionless K = R J, nu: no scale of the input under- or overflows det
    k11 = st.j11 * scale
    k12 = st.j12 * scale
    k21 = st.j21 * scale
    k22 = st.j22 * scale
    g1 = k11 * st.phi1 + k21 * st.phi2
    g2 = k12 * st.phi1 + k22 * st.phi2
    h11 = k11 * k11 + k21 * k21 + nu
    h12 = k11 * k12 + k21 * k22
    h22 = k12 * k12 + k22 * k22 + nu
    det = h11 * h22 - h12 * h12
    d1 = -scale * (h22 * g1 - h12 * g2) / det
    d2 = -scale * (h11 * g2 - h12 * g1) / det
    norm = math.sqrt(d1 * d1 + d2 * d2)
    if norm < stall_tol:
        return st, v, nu, _CRITICAL  # a critical point of V (or V at machine precision)
    if norm > params[3]:
        d1 *= params[3] / norm
        d2 *= params[3] / norm
    length = curve.length
    trial = evaluate(wrap(st.s1 + d1, length), wrap(st.s2 + d2, length), st.mask, curve, LM,
                     ckind, cparam, cgain, params[4])
    vn = _lyapunov(trial)
    if not collapsed(trial.d, min_d) and vn < v and not trial.violated:
        slow = v - vn < SLOW * v
        creep = vn > 0.5 * v
        nu = max(nu / 3.0, params[1])
        theta = _theta(trial)
        if creep and theta <= good:
            return trial, vn, nu, CONVERGED  # good enough, and only creeping on
        if slow and theta > target:
            return trial, vn, nu, STALLED  # creeping into a local minimum
        return trial, vn, nu, _GO_ON
    nu *= 4.0
    if nu > params[2]:
        return st, v, nu, COLLAPSED if collapsed(trial.d, min_d) else STALLED
    return st, v, nu, _GO_ON


@numba.njit(cache=True)
def run_pair(s1, s2, curve, problem, traj):
    """Run one contact pair to a stop: :func:`run_state`, returning
    ``s1, s2, status, iterations``."""
    st, status, it = run_state(s1, s2, curve, problem, traj)
    return st.s1, st.s2, status, it


@numba.njit(cache=True)
def run_state(s1, s2, curve, problem, traj):
    """Run one contact pair to a stop, under the problem's hard constraints.

    Parameters
    ----------
    s1, s2 : float
        Start arc lengths (wrapped here).
    curve : Curve
    problem : Problem
    traj : ndarray of shape (T, 5)
        Filled with ``s1, s2, theta1, theta2, mask`` per iteration (row 0 is
        the start; ``mask`` has bit ``i`` set while constraint ``i`` is on)
        while rows last; shape (0, 5) not to record.

    Returns
    -------
    state, status, iterations
        The final :class:`State` (its frames and errors at the final arc lengths).

    Notes
    -----
    The loop stops at ``max theta <= target`` with no hard constraint
    violated (converged), on a stall, on collapsed contacts, or at
    ``max_iter``. Once ``max theta <= good``, a step that fails to halve ``V``
    also ends the run as converged: the convergence has become linear (a
    degenerate grasp, or a fixed-step law). While a constraint is on, every
    law takes the constraint step of eq. (19)-(21) (:func:`fixed_step`);
    otherwise the LM law takes :func:`lm_step`, which rejects any trial that
    violates a hard constraint, so that once inside the constraints a run
    stays there.
    """
    curve = Curve(*curve)
    problem = Problem(*problem)
    length = curve.length
    scale = length / TWO_PI
    params = scaled_params(problem, scale)
    min_d = problem.min_opening * scale
    stall_tol = problem.stall * scale
    law = problem.law
    target = problem.target
    good = problem.good
    max_iter = problem.max_iter
    ckind = problem.ckind
    cparam = problem.cparam
    cgain = problem.cgain
    st = evaluate(wrap(s1, length), wrap(s2, length), np.int64(0), curve, law, ckind, cparam,
                  cgain, params[4])
    _record(traj, 0, st)
    if collapsed(st.d, min_d):
        return st, COLLAPSED, 0
    v = _lyapunov(st)
    nu = params[0]
    it = 0
    while True:
        if _theta(st) <= target and not st.violated:
            status = CONVERGED
            break
        if it >= max_iter:
            status = MAX_ITER
            break
        it += 1
        if st.mask != 0 or law != LM:
            st, v, status = fixed_step(st, v, curve, law, target, good, ckind, cparam, cgain,
                                       params, min_d, stall_tol)
        else:
            st, v, nu, status = lm_step(st, v, nu, curve, target, good, ckind, cparam, cgain,
                                        params, min_d, stall_tol, scale)
            if status == _CRITICAL:
                it -= 1
                status = STALLED
                break
        _record(traj, it, st)
        if status != _GO_ON:
            break
    return st, status, it


@numba.njit(cache=True, parallel=True)
def run_batch(starts, curve, problem):
    """Run a batch of starts ``(B, 2)`` on all cores; returns final ``s (B, 2)``,
    status ``(B,)`` and iterations ``(B,)``."""
    curve = Curve(*curve)
    problem = Problem(*problem)
    n = starts.shape[0]
    final = np.empty((n, 2))
    status = np.empty(n, dtype=np.int64)
    iters = np.empty(n, dtype=np.int64)
    empty = np.empty((0, TRAJECTORY_COLUMNS))
    for i in numba.prange(n):
        a, b, st, it = run_pair(starts[i, 0], starts[i, 1], curve, problem, empty)
        final[i, 0] = a
        final[i, 1] = b
        status[i] = st
        iters[i] = it
    return final, status, iters
