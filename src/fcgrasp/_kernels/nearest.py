"""The nearest point of a contour to a world point, compiled (Section VI).

Arc length is invariant to translation and scaling but not to rotation, and an
outline traced from a new frame starts at an arbitrary point, so a contact's
old ``s`` means nothing on the next contour. A contact is carried instead to
the point of the new contour nearest to where it was:

1. a coarse pass over ``n`` samples uniform in the Fourier parameter ``u``
   (points only, with no trigonometric call: each harmonic is an entry of a
   table of ``cos, sin(2 pi j / 256)``, or, with many harmonics, all samples
   come from one FFT of size ``n``) picks the nearest sample;
2. safeguarded Newton steps in arc length on the slope of half the squared
   distance,

       f(s) = (p(s) - q) . tau(s) = 0,    f'(s) = 1 + kappa(s) (p(s) - q) . n(s)

   (``d tau / ds = kappa n``), polish it to machine precision inside the arc
   of the sample's two neighbours;
3. every other local minimum of the sampled distance that could hide a nearer
   point (closer than the polished distance plus ``0.75`` of its longer chord:
   a point of an arc is within half the arc's length of one of its ends) is
   polished too, and the nearest result kept. For a contact that moved little
   that happens only where the contour folds back within a sample spacing of
   it, so the usual cost is the coarse pass and a few Newton steps.

The result is the true nearest point unless the distance has several minima
between two samples (a feature of the contour finer than the sampling, and a
point farther from the contour than that feature): carried contacts are close
to the new contour, the case this is for.

Both contacts share the coarse pass (:func:`nearest_pair`). Used by
:mod:`fcgrasp.tracking.carry`. Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .curve import Curve, frame, wrap

__all__ = ["TABLE", "nearest_one", "nearest_pair", "nearest_batch", "coarse", "coarse_direct",
           "coarse_fft", "polish", "SAMPLES"]

#: Valid numbers of coarse samples (powers of two dividing :data:`TABLE`).
SAMPLES = (16, 32, 64, 128, 256)
TABLE = 256
COS = np.cos(2.0 * np.pi * np.arange(TABLE) / TABLE)
SIN = np.sin(2.0 * np.pi * np.arange(TABLE) / TABLE)
NEWTON_STEPS = 24
#: Above this many harmonics the coarse pass is an FFT (measured break-even: 8-16).
FFT_HARMONICS = 12
#: An arc is searched when its nearer end is within the best distance plus
#: this fraction of its chord (the arc is longer than its chord).
ARC_FACTOR = 0.75


@numba.njit(cache=True, inline="always")
def s_of_u(u, tab_u, length):
    """Arc length at parameter ``u`` in ``[0, 1]``, linear in the table (a start, not exact)."""
    lo = 0
    hi = tab_u.shape[0] - 1
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if tab_u[mid] <= u:
            lo = mid
        else:
            hi = mid
    h = length / (tab_u.shape[0] - 1)
    du = tab_u[hi] - tab_u[lo]
    f = (u - tab_u[lo]) / du if du > 0.0 else 0.0
    return (lo + f) * h


@numba.njit(cache=True)
def polish(s, qx, qy, curve, lo, hi):
    """Newton on ``(p(s) - q) . tau(s) = 0`` inside ``[lo, hi]`` (unwrapped arc lengths).

    A step that leaves the bracket, or a point where ``f' <= 0`` (``q``
    beyond the centre of curvature), is replaced by bisection; the bracket
    shrinks on the sign of ``f`` (the slope of the squared distance). A
    Newton step below ``1e-9 L`` is the last: convergence is quadratic, so
    the error after it is of order ``kappa * step**2``, far below rounding.

    Returns ``(s, squared distance)`` with ``s`` wrapped into ``[0, L)``.
    """
    length = curve.length
    tol = 1e-7 * length
    x, y, tx, ty, k = frame(s, curve)
    for _ in range(NEWTON_STEPS):
        dx = x - qx
        dy = y - qy
        f = dx * tx + dy * ty
        if f == 0.0:
            break
        fp = 1.0 + k * (dy * tx - dx * ty)
        if f > 0.0:
            hi = s
        else:
            lo = s
        sn = s - f / fp if fp > 0.0 else hi + 1.0
        if lo <= sn <= hi:
            if abs(sn - s) <= tol:
                s = sn
                break
        else:
            sn = 0.5 * (lo + hi)  # bisection
        s = sn
        x, y, tx, ty, k = frame(s, curve)
    return wrap(s, length), (x - qx) * (x - qx) + (y - qy) * (y - qy)


@numba.njit(cache=True)
def polish_sample(k, qx, qy, xs, ys, curve):
    """Polish coarse sample ``k`` inside the arc of its two neighbours.

    Newton starts at the vertex of the parabola through the three samples'
    squared distances (in arc length), which saves about one step.
    """
    n = xs.shape[0]
    tab_u = curve.table_u
    length = curve.length
    margin = 2.0 * length / (tab_u.shape[0] - 1)  # the linear start in s is not exact
    km = k - 1 if k > 0 else n - 1
    kp = k + 1 if k + 1 < n else 0
    s = s_of_u(k / n, tab_u, length)
    lo = s_of_u(km / n, tab_u, length)
    hi = s_of_u((k + 1) / n, tab_u, length)
    if lo > s:
        lo -= length
    if hi < s:
        hi += length
    fa = (xs[km] - qx) ** 2 + (ys[km] - qy) ** 2
    fb = (xs[k] - qx) ** 2 + (ys[k] - qy) ** 2
    fc = (xs[kp] - qx) ** 2 + (ys[kp] - qy) ** 2
    da = s - lo
    dc = hi - s
    den = dc * (fa - fb) + da * (fc - fb)
    if den > 0.0:
        v = s + 0.5 * (dc * dc * (fa - fb) - da * da * (fc - fb)) / den
        if lo < v < hi:
            s = v
    return polish(s, qx, qy, curve, lo - margin, hi + margin)


@numba.njit(cache=True)
def nearest_one(qx, qy, xs, ys, curve):
    """The nearest point to ``q`` given the coarse samples ``xs, ys`` at ``u_k = k / n``."""
    n = xs.shape[0]
    kb = 0
    best = np.inf
    for k in range(n):
        d = (xs[k] - qx) * (xs[k] - qx) + (ys[k] - qy) * (ys[k] - qy)
        if d < best:
            best = d
            kb = k
    s_best, e2 = polish_sample(kb, qx, qy, xs, ys, curve)
    d_best = math.sqrt(e2)
    # every other local minimum of the sampled distance whose arc may hold a
    # nearer point: within d_best + 0.75 of its longer chord
    km = n - 1
    dm = (xs[km] - qx) * (xs[km] - qx) + (ys[km] - qy) * (ys[km] - qy)
    dk = (xs[0] - qx) * (xs[0] - qx) + (ys[0] - qy) * (ys[0] - qy)
    for k in range(n):
        kp = k + 1 if k + 1 < n else 0
        dp = (xs[kp] - qx) * (xs[kp] - qx) + (ys[kp] - qy) * (ys[kp] - qy)
        if k != kb and dk <= dm and dk < dp:
            chord2 = max((xs[kp] - xs[k]) ** 2 + (ys[kp] - ys[k]) ** 2,
                         (xs[km] - xs[k]) ** 2 + (ys[km] - ys[k]) ** 2)
            if math.sqrt(dk) - ARC_FACTOR * math.sqrt(chord2) < d_best:
                sc, c2 = polish_sample(k, qx, qy, xs, ys, curve)
                if c2 < e2:
                    e2 = c2
                    s_best = sc
                    d_best = math.sqrt(c2)
        km = k
        dm = dk
        dk = dp
    return s_best


@numba.njit(cache=True)
def coarse_direct(curve, n):
    """Points of ``curve`` at ``u_k = k / n``, summing the harmonics: O(n H)."""
    curve = Curve(*curve)
    coef = curve.coefficients
    center = curve.center
    stride = TABLE // n
    mask = TABLE - 1
    xs = np.empty(n)
    ys = np.empty(n)
    for k in range(n):
        step = (k * stride) & mask
        j = step
        x = center[0]
        y = center[1]
        for m in range(coef.shape[0]):  # harmonic m + 1 at u_k: table entry (m + 1) k stride
            c = COS[j]
            sn = SIN[j]
            x += coef[m, 0] * c + coef[m, 1] * sn
            y += coef[m, 2] * c + coef[m, 3] * sn
            j = (j + step) & mask
        xs[k] = x
        ys[k] = y
    return xs, ys


@numba.njit(cache=True)
def coarse_fft(curve, n):
    """Points of ``curve`` at ``u_k = k / n`` by one complex FFT of size ``n``: O(n log n + H).

    With ``A_m = a_m - i b_m`` and ``w = exp(2 pi i / n)``, ``x_k = cx + Re sum_m A_m w^(m k)``;
    ``w^(m k)`` has period ``n`` in ``m``, so the harmonics fold exactly into ``n`` bins
    ``B_j``. The Hermitian part ``(B_j + conj(B_-j)) / 2`` transforms to the real part
    alone, so ``x`` (real) and ``y`` (imaginary) come out of one transform.
    """
    curve = Curve(*curve)
    coef = curve.coefficients
    center = curve.center
    bx = np.zeros(n, dtype=np.complex128)
    by = np.zeros(n, dtype=np.complex128)
    for m in range(coef.shape[0]):
        j = (m + 1) & (n - 1)
        bx[j] += complex(coef[m, 0], -coef[m, 1])
        by[j] += complex(coef[m, 2], -coef[m, 3])
    z = np.empty(n, dtype=np.complex128)
    for j in range(n):
        jn = (n - j) & (n - 1)
        hx = 0.5 * (bx[j] + bx[jn].conjugate())
        hy = 0.5 * (by[j] + by[jn].conjugate())
        z[j] = hx + 1j * hy
    # iterative radix-2 transform, Z_k = sum_j z_j w^(j k): bit reversal, then butterflies
    j = 0
    for i in range(1, n):
        bit = n >> 1
        while j & bit:
            j ^= bit
            bit >>= 1
        j |= bit
        if i < j:
            z[i], z[j] = z[j], z[i]
    size = 2
    while size <= n:
        half = size >> 1
        tstep = TABLE // size  # w_size^k is table entry k * 256 / size
        for start in range(0, n, size):
            for k in range(half):
                w = complex(COS[k * tstep], SIN[k * tstep])
                a = z[start + k]
                b = z[start + k + half] * w
                z[start + k] = a + b
                z[start + k + half] = a - b
        size <<= 1
    xs = np.empty(n)
    ys = np.empty(n)
    for k in range(n):
        xs[k] = center[0] + z[k].real
        ys[k] = center[1] + z[k].imag
    return xs, ys


@numba.njit(cache=True)
def coarse(curve, n):
    """Points of ``curve`` at ``u_k = k / n`` (``n`` a power of two dividing :data:`TABLE`):
    a direct sum for few harmonics, an FFT beyond (where ``n log2 n`` is below ``n H``)."""
    if curve.coefficients.shape[0] <= FFT_HARMONICS:
        return coarse_direct(curve, n)
    return coarse_fft(curve, n)


@numba.njit(cache=True)
def nearest_pair(q1x, q1y, q2x, q2y, curve, n):
    """Arc lengths of the points of ``curve`` nearest to ``q1`` and ``q2``."""
    curve = Curve(*curve)
    xs, ys = coarse(curve, n)
    return nearest_one(q1x, q1y, xs, ys, curve), nearest_one(q2x, q2y, xs, ys, curve)


@numba.njit(cache=True)
def nearest_batch(q, curve, n):
    curve = Curve(*curve)
    xs, ys = coarse(curve, n)
    out = np.empty(q.shape[0])
    for i in range(q.shape[0]):
        out[i] = nearest_one(q[i, 0], q[i, 1], xs, ys, curve)
    return out
