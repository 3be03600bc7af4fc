"""Force closure of ``n >= 2`` point contacts, compiled: wrenches, the Ferrari-Canny quality,
its soft-min and the control law on ``n`` arc lengths.

Each contact ``p`` with unit tangent ``tau`` and inward normal ``nu = (-tau_y, tau_x)``
(eq. (3)) gives the two edges of its friction cone, unit forces
``f = cos(alpha) nu + sigma sin(alpha) tau`` (``sigma = +-1``), as the wrenches::

    w = (f_x, f_y, ((p - c) x f) / R)                                        (W1)

about the contour's centroid ``c``, with ``R = L / 2 pi``. With ``dtau/ds = kappa nu`` and
``dnu/ds = -kappa tau``::

    df/ds = kappa (-cos(alpha) tau + sigma sin(alpha) nu)
    d((p - c) x f)/ds = tau x f + (p - c) x df/ds                            (W2)

The ``2n`` wrenches span a hull ``{x : a_f . x <= b_f}`` (``|a_f| = 1``), enumerated here as
every triple of wrenches whose plane has all the others on one side. The quality is::

    epsilon = min_f b_f                                                      (Q1)

the radius of the largest ball about the origin inside the hull when the origin is strictly
inside (force closure: ``epsilon > 0``), and ``<= 0`` otherwise (Ferrari-Canny, L1, unit
contact forces). The control law climbs its soft-min at temperature ``T``::

    Q_T = min_f b_f - T log sum_f exp(-(b_f - min_f b_f) / T)  (<= epsilon)  (Q2)

whose gradient needs ``db_f/dw_k = lambda_k a_f`` (``lambda``: barycentric coordinates of
the plane's foot point ``b_f a_f`` in the facet's triangle; the envelope theorem on the
minimal-norm point of the plane). The Lyapunov function is ``V = (1 - Q_T)**2 / 2``
(``Q_T < 1``: the ball's projection on the force plane lies in the unit disk).
Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba
import numpy as np

from .curve import TWO_PI, Curve, frame, wrap

__all__ = ["MultiProblem", "GRADIENT", "LM", "CONVERGED", "STALLED", "MAX_ITER", "COLLAPSED",
           "VIOLATED", "STATUS_NAMES", "COLLAPSED_BIT", "MIN_SPACING_BIT", "MAX_SPAN_BIT",
           "AVOID_BIT", "MULTI_COLUMNS", "wrenches_from_frames", "hull_quality",
           "soft_quality", "epsilon_batch", "soft_batch", "violation", "violation_batch",
           "run_fingers", "hull_above", "hull_facets"]

GRADIENT = 0
LM = 2
CONVERGED = 0
STALLED = 1
MAX_ITER = 2
COLLAPSED = 3
VIOLATED = 4
#: Status names by code.
STATUS_NAMES = ("converged", "stalled", "max_iter", "collapsed", "violated")
#: Bits of a violation mask: two contacts closer than the minimal opening (collapsed), closer
#: than the minimal spacing, farther apart than the span, a contact in avoided arc ``j``
#: (bit ``AVOID_BIT + j``).
COLLAPSED_BIT = 1
MIN_SPACING_BIT = 2
MAX_SPAN_BIT = 4
AVOID_BIT = 3
#: A wrench off a facet's plane by more than this is on one side of it.
PLANE_TOL = 1e-12
#: Halvings of a gradient step before the stage ends.
MAX_HALVINGS = 30

#: What a run of the ``n``-finger law solves. ``law``: GRADIENT or LM; ``step``: the gradient
#: law's ``eta`` (the step is ``eta R**2 (1 - Q) grad Q``); ``nu0``, ``nu_min``, ``nu_max``:
#: the LM damping (dimensionless); ``max_step`` (times ``R``); ``temps`` (k,): the soft-min's
#: temperatures, one stage each; ``alpha`` (radians); ``min_opening``, ``stall`` (times ``R``);
#: ``min_spacing``, ``max_span`` (lengths, 0 and inf for none); ``arcs`` (k, 2): avoided arcs
#: as start and span in arc length; ``target``: stop once ``epsilon >= target``; ``slow``: an
#: accepted step lowering ``V`` by less than this fraction ends a stage; ``max_iter``.
MultiProblem = namedtuple("MultiProblem", ["law", "step", "nu0", "nu_min", "nu_max",
                                           "max_step", "temps", "alpha", "min_opening",
                                           "stall", "min_spacing", "max_span", "arcs",
                                           "target", "slow", "max_iter"])
#: Columns of a recorded trajectory after the ``n`` arc lengths: epsilon, V, stage.
MULTI_COLUMNS = 3


@numba.njit(cache=True)
def wrenches_from_frames(fr, cx, cy, alpha, inv_r, w, dw):
    """Edge wrenches (W1) of contacts ``fr`` (n, 5: x, y, tau_x, tau_y, kappa) into ``w``
    (2n, 3) and their derivatives (W2) along the own contact's arc length into ``dw``."""
    ca = math.cos(alpha)
    sa = math.sin(alpha)
    for i in range(fr.shape[0]):
        x = fr[i, 0] - cx
        y = fr[i, 1] - cy
        tx = fr[i, 2]
        ty = fr[i, 3]
        k = fr[i, 4]
        for e in range(2):
            sg = 1.0 if e == 0 else -1.0
            fx = -ca * ty + sg * sa * tx
            fy = ca * tx + sg * sa * ty
            dfx = k * (-ca * tx - sg * sa * ty)
            dfy = k * (-ca * ty + sg * sa * tx)
            r = 2 * i + e
            w[r, 0] = fx
            w[r, 1] = fy
            w[r, 2] = (x * fy - y * fx) * inv_r
            dw[r, 0] = dfx
            dw[r, 1] = dfy
            dw[r, 2] = (tx * fy - ty * fx + x * dfy - y * dfx) * inv_r


@numba.njit(cache=True, inline="always")
def _plane(w, i, j, l):
    """Unit normal, offset and ``|N|`` of the plane through wrenches ``i, j, l``."""
    ux = w[j, 0] - w[i, 0]
    uy = w[j, 1] - w[i, 1]
    uz = w[j, 2] - w[i, 2]
    vx = w[l, 0] - w[i, 0]
    vy = w[l, 1] - w[i, 1]
    vz = w[l, 2] - w[i, 2]
    nx = uy * vz - uz * vy
    ny = uz * vx - ux * vz
    nz = ux * vy - uy * vx
    nn = math.sqrt(nx * nx + ny * ny + nz * nz)
    if nn < 1e-14:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    nx /= nn
    ny /= nn
    nz /= nn
    return nx, ny, nz, nx * w[i, 0] + ny * w[i, 1] + nz * w[i, 2], nn


@numba.njit(cache=True, inline="always")
def _sides(w, ax, ay, az, b):
    """``(any wrench above the plane, any below)`` beyond :data:`PLANE_TOL`."""
    above = False
    below = False
    for k in range(w.shape[0]):
        h = ax * w[k, 0] + ay * w[k, 1] + az * w[k, 2] - b
        if h > PLANE_TOL:
            above = True
        elif h < -PLANE_TOL:
            below = True
    return above, below


@numba.njit(cache=True, inline="always")
def _lower_side(w, i, j, l):
    """The plane through wrenches ``i, j, l`` as a facet of their hull: its offset and unit
    outward normal, the lower of its two orientations that have every wrench inside;
    ``(inf, 0, 0, 0)`` when it is no facet."""
    ax, ay, az, b, nn = _plane(w, i, j, l)
    if nn == 0.0:
        return np.inf, 0.0, 0.0, 0.0
    above, below = _sides(w, ax, ay, az, b)
    if not below and (above or -b < b):
        return -b, -ax, -ay, -az
    if not above:
        return b, ax, ay, az
    return np.inf, 0.0, 0.0, 0.0


@numba.njit(cache=True)
def hull_quality(w):
    """The quality (Q1) of wrenches ``w`` (m, 3): ``min_f b_f`` over the hull's facets; -1.0
    when the wrenches span no plane."""
    m = w.shape[0]
    q = np.inf
    for i in range(m):
        for j in range(i + 1, m):
            for l in range(j + 1, m):
                q = min(q, _lower_side(w, i, j, l)[0])
    return q if q < np.inf else -1.0


@numba.njit(cache=True)
def hull_above(w, floor, witness):
    """:func:`hull_quality`, or, as soon as a facet's offset is ``<= floor``, that offset
    (the quality is then ``<= floor`` too: a search for the best tuple skips the rest),
    with the facet's unit outward normal ``a`` into ``witness`` (3,). Every wrench has
    ``a . w <= `` that offset, so a tuple whose wrenches all have ``a . w <= floor``, with
    ``floor >= 0``, has a quality ``<= floor`` too (its ball about the origin cannot reach
    beyond the plane)."""
    m = w.shape[0]
    q = np.inf
    for i in range(m):
        for j in range(i + 1, m):
            for l in range(j + 1, m):
                qf, ax, ay, az = _lower_side(w, i, j, l)
                if qf < q:
                    q = qf
                    if q <= floor:
                        witness[0] = ax
                        witness[1] = ay
                        witness[2] = az
                        return q
    return q if q < np.inf else -1.0


@numba.njit(cache=True, inline="always")
def _bary(w, i, j, l, ax, ay, az, b, r):
    """Barycentric coordinate, for vertex ``i``, of the foot point ``b a`` in triangle
    ``(i, j, l)``, oriented by ``a`` (the ratio of signed areas)."""
    px = b * ax
    py = b * ay
    pz = b * az
    ux = w[j, 0] - px
    uy = w[j, 1] - py
    uz = w[j, 2] - pz
    vx = w[l, 0] - px
    vy = w[l, 1] - py
    vz = w[l, 2] - pz
    return (ax * (uy * vz - uz * vy) + ay * (uz * vx - ux * vz) + az * (ux * vy - uy * vx)) / r


@numba.njit(cache=True, inline="always")
def _facet_gradient(w, dw, i, j, l, ax, ay, az, b, r, wt, grad):
    """Add ``wt`` times the gradient of the facet offset ``b`` (unit normal ``a``, triangle
    ``(i, j, l)`` with ``a . N = r``) along the arc lengths to ``grad`` (n,):
    ``db/ds_c = sum_k lambda_k a . dw_k`` over the triangle's wrenches ``k`` of contact
    ``c = k // 2``."""
    li = _bary(w, i, j, l, ax, ay, az, b, r)
    lj = _bary(w, j, l, i, ax, ay, az, b, r)
    ll = 1.0 - li - lj
    for k, lam in ((i, li), (j, lj), (l, ll)):
        grad[k // 2] += wt * lam * (ax * dw[k, 0] + ay * dw[k, 1] + az * dw[k, 2])


@numba.njit(cache=True)
def hull_facets(w, dw, offsets, grads):
    """Every facet of the hull of wrenches ``w`` (2n, 3): its offset ``b_f`` (Q1) into
    ``offsets`` and the gradient of ``b_f`` along the ``n`` arc lengths into the rows of
    ``grads`` (from ``dw``, eq. (W2)); returns the number of facets ``k`` (rows filled).

    ``offsets`` and ``grads`` need ``2 C(2n, 3)`` rows (a plane holding more than three
    wrenches counts once per triangle of them, each with its own gradient);
    ``min(offsets[:k])`` is epsilon (``k = 0``: the wrenches span no plane).
    """
    m = w.shape[0]
    k = 0
    for i in range(m):
        for j in range(i + 1, m):
            for l in range(j + 1, m):
                ax, ay, az, b, nn = _plane(w, i, j, l)
                if nn == 0.0:
                    continue
                above, below = _sides(w, ax, ay, az, b)
                for o in range(2):
                    if (o == 0 and above) or (o == 1 and below):
                        continue
                    sg = 1.0 if o == 0 else -1.0
                    offsets[k] = sg * b
                    for c in range(grads.shape[1]):
                        grads[k, c] = 0.0
                    _facet_gradient(w, dw, i, j, l, sg * ax, sg * ay, sg * az, sg * b,
                                    sg * nn, 1.0, grads[k])
                    k += 1
    return k


@numba.njit(cache=True)
def soft_quality(w, dw, temp, grad):
    """The soft-min (Q2) of wrenches ``w`` (2n, 3) at temperature ``temp``, and its gradient
    along the ``n`` arc lengths into ``grad`` (n,) from ``dw`` (2n, 3).

    One pass over the facets: the sum of ``exp(-(b_f - min) / T)`` and its gradient are
    rescaled whenever a lower offset comes (a streaming log-sum-exp), so ``epsilon``
    (Q1, the same value as :func:`hull_quality`) comes with it.

    Returns ``(Q_T, epsilon)``.
    """
    for c in range(grad.shape[0]):
        grad[c] = 0.0
    m = w.shape[0]
    lo = np.inf
    total = 0.0
    for i in range(m):
        for j in range(i + 1, m):
            for l in range(j + 1, m):
                ax, ay, az, b, nn = _plane(w, i, j, l)
                if nn == 0.0:
                    continue
                above, below = _sides(w, ax, ay, az, b)
                for o in range(2):
                    if (o == 0 and above) or (o == 1 and below):
                        continue
                    sg = 1.0 if o == 0 else -1.0
                    bx = sg * ax
                    by = sg * ay
                    bz = sg * az
                    bf = sg * b
                    if bf < lo:
                        if total > 0.0:
                            rescale = math.exp(-(lo - bf) / temp)
                            total *= rescale
                            for c in range(grad.shape[0]):
                                grad[c] *= rescale
                        lo = bf
                    wt = math.exp(-(bf - lo) / temp)
                    total += wt
                    _facet_gradient(w, dw, i, j, l, bx, by, bz, bf, sg * nn, wt, grad)
    if total == 0.0:
        return -1.0, -1.0  # no plane: as hull_quality
    for c in range(grad.shape[0]):
        grad[c] /= total
    return lo - temp * math.log(total), lo


@numba.njit(cache=True)
def violation(s, fr, length, min_d, min_spacing, max_span, arcs):
    """The violation mask of contacts at arc lengths ``s`` (n,) with frames ``fr`` (n, 5):
    :data:`COLLAPSED_BIT`, :data:`MIN_SPACING_BIT`, :data:`MAX_SPAN_BIT`, ``AVOID_BIT + j``."""
    mask = 0
    n = fr.shape[0]
    for i in range(n):
        for j in range(i + 1, n):
            d = math.hypot(fr[j, 0] - fr[i, 0], fr[j, 1] - fr[i, 1])
            if d < min_d:
                mask |= COLLAPSED_BIT
            if d < min_spacing:
                mask |= MIN_SPACING_BIT
            if d > max_span:
                mask |= MAX_SPAN_BIT
        for a in range(arcs.shape[0]):
            if (s[i] - arcs[a, 0]) % length < arcs[a, 1]:
                mask |= 1 << (AVOID_BIT + a)
    return mask


@numba.njit(cache=True)
def _frames(s, curve, fr):
    for i in range(s.shape[0]):
        x, y, tx, ty, k = frame(s[i], curve)
        fr[i, 0] = x
        fr[i, 1] = y
        fr[i, 2] = tx
        fr[i, 3] = ty
        fr[i, 4] = k


@numba.njit(cache=True)
def epsilon_batch(s, curve, centroid, alpha):
    """The quality (Q1) of each row of contacts ``s`` (B, n): ``(B,)``."""
    curve = Curve(*curve)
    n = s.shape[1]
    fr = np.empty((n, 5))
    w = np.empty((2 * n, 3))
    dw = np.empty((2 * n, 3))
    out = np.empty(s.shape[0])
    inv_r = TWO_PI / curve.length
    for b in range(s.shape[0]):
        _frames(s[b], curve, fr)
        wrenches_from_frames(fr, centroid[0], centroid[1], alpha, inv_r, w, dw)
        out[b] = hull_quality(w)
    return out


@numba.njit(cache=True)
def soft_batch(s, curve, centroid, alpha, temp):
    """``Q_T`` (Q2) ``(B,)`` and its gradient ``(B, n)`` at each row of ``s`` (B, n)."""
    curve = Curve(*curve)
    n = s.shape[1]
    fr = np.empty((n, 5))
    w = np.empty((2 * n, 3))
    dw = np.empty((2 * n, 3))
    q = np.empty(s.shape[0])
    g = np.empty((s.shape[0], n))
    inv_r = TWO_PI / curve.length
    for b in range(s.shape[0]):
        _frames(s[b], curve, fr)
        wrenches_from_frames(fr, centroid[0], centroid[1], alpha, inv_r, w, dw)
        q[b], _ = soft_quality(w, dw, temp, g[b])
    return q, g


@numba.njit(cache=True)
def violation_batch(s, curve, problem):
    """The violation mask of each row of ``s`` (B, n) under ``problem``: ``(B,)``."""
    curve = Curve(*curve)
    problem = MultiProblem(*problem)
    n = s.shape[1]
    fr = np.empty((n, 5))
    out = np.empty(s.shape[0], dtype=np.int64)
    scale = curve.length / TWO_PI
    for b in range(s.shape[0]):
        _frames(s[b], curve, fr)
        out[b] = violation(s[b], fr, curve.length, problem.min_opening * scale,
                           problem.min_spacing, problem.max_span, problem.arcs)
    return out


@numba.njit(cache=True)
def _evaluate(s, curve, centroid, problem, temp, fr, w, dw, grad):
    """``(V, epsilon, mask)`` at contacts ``s``, the gradient of ``Q_T`` into ``grad``."""
    scale = curve.length / TWO_PI
    _frames(s, curve, fr)
    mask = violation(s, fr, curve.length, problem.min_opening * scale, problem.min_spacing,
                     problem.max_span, problem.arcs)
    wrenches_from_frames(fr, centroid[0], centroid[1], problem.alpha, 1.0 / scale, w, dw)
    q, eps = soft_quality(w, dw, temp, grad)
    return 0.5 * (1.0 - q) * (1.0 - q), 1.0 - q, eps, mask


@numba.njit(cache=True)
def _record(traj, row, s, eps, v, stage):
    if row < traj.shape[0]:
        n = s.shape[0]
        for i in range(n):
            traj[row, i] = s[i]
        traj[row, n] = eps
        traj[row, n + 1] = v
        traj[row, n + 2] = stage


@numba.njit(cache=True)
def run_fingers(start, curve, centroid, problem, traj, out):
    """Run one ``n``-tuple of contacts up ``Q_T`` (Q2), stage by stage of temperature.

    Parameters
    ----------
    start : ndarray of shape (n,)
        Start arc lengths (wrapped here).
    curve : Curve
    centroid : ndarray of shape (2,)
    problem : MultiProblem
    traj : ndarray of shape (T, n + 3)
        Filled per iteration with the arc lengths, epsilon, V and the stage while rows last
        (row 0 is the start); ``(0, n + 3)`` not to record.
    out : ndarray of shape (n,)
        The final arc lengths.

    Returns
    -------
    status, iterations, epsilon, mask

    Notes
    -----
    The gradient law steps ``ds = eta R**2 (1 - Q_T) grad Q_T = -eta R**2 grad V`` halved
    until ``V`` decreases; the LM law takes the damped Gauss-Newton step on the residual
    ``e = 1 - Q_T``, ``ds = R e k / (|k|**2 + nu)`` with ``k = R grad Q_T`` (the
    Sherman-Morrison form of ``(k k^T + nu I)^-1 k e``), ``nu`` shrinking on an accepted
    step and growing fourfold on a rejected one. Both clip the step to ``max_step R`` and
    accept a trial only if ``V`` decreases and no contacts collapse or break a hard
    constraint, so ``V`` decreases along every stage and a feasible run stays feasible. A
    stage ends when the step stalls; the run ends after the last stage (converged when
    force closure, else stalled), once ``epsilon >= target``, or at ``max_iter``.
    """
    curve = Curve(*curve)
    problem = MultiProblem(*problem)
    n = start.shape[0]
    length = curve.length
    scale = length / TWO_PI
    fr = np.empty((n, 5))
    w = np.empty((2 * n, 3))
    dw = np.empty((2 * n, 3))
    grad = np.empty(n)
    tgrad = np.empty(n)
    trial = np.empty(n)
    s = np.empty(n)
    for i in range(n):
        s[i] = wrap(start[i], length)
    temps = problem.temps
    v, e, eps, mask = _evaluate(s, curve, centroid, problem, temps[0], fr, w, dw, grad)
    _record(traj, 0, s, eps, v, 0.0)
    it = 0
    status = CONVERGED
    if mask & COLLAPSED_BIT:
        status = COLLAPSED
    elif mask != 0:
        status = VIOLATED
    stage = 0
    while status == CONVERGED and stage < temps.shape[0]:
        temp = temps[stage]
        v, e, eps, mask = _evaluate(s, curve, centroid, problem, temp, fr, w, dw, grad)
        nu = problem.nu0
        halve = 1.0
        while True:
            if eps >= problem.target:
                stage = temps.shape[0]
                break
            if it >= problem.max_iter:
                status = MAX_ITER
                break
            norm = 0.0
            if problem.law == LM:
                gg = 0.0
                for i in range(n):
                    gg += (scale * grad[i]) ** 2
                c = scale * scale * e / (gg + nu)
            else:
                c = halve * problem.step * scale * scale * e
            for i in range(n):
                norm += (c * grad[i]) ** 2
            norm = math.sqrt(norm)
            if norm < problem.stall * scale:
                break
            clip = min(1.0, problem.max_step * scale / norm)
            for i in range(n):
                trial[i] = wrap(s[i] + clip * c * grad[i], length)
            vt, et, epst, maskt = _evaluate(trial, curve, centroid, problem, temp, fr, w, dw,
                                            tgrad)
            if vt < v and maskt == 0:
                it += 1
                slow = v - vt < problem.slow * v
                for i in range(n):
                    s[i] = trial[i]
                    grad[i] = tgrad[i]
                v, e, eps = vt, et, epst
                _record(traj, it, s, eps, v, float(stage))
                nu = max(nu / 3.0, problem.nu_min)
                halve = min(1.0, 2.0 * halve)
                if slow:
                    break
            elif problem.law == LM:
                nu *= 4.0
                if nu > problem.nu_max:
                    break
            else:
                halve *= 0.5
                if halve < 0.5 ** MAX_HALVINGS:
                    break
        stage += 1
    for i in range(n):
        out[i] = s[i]
    _frames(s, curve, fr)
    mask = violation(s, fr, length, problem.min_opening * scale, problem.min_spacing,
                     problem.max_span, problem.arcs)
    wrenches_from_frames(fr, centroid[0], centroid[1], problem.alpha, 1.0 / scale, w, dw)
    eps = hull_quality(w)
    if status == CONVERGED and not eps > 0.0:
        status = STALLED
    return status, it, eps, mask

