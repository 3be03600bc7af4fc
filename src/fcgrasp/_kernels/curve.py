"""Fourier curves in arc length: the compiled evaluation of a contour.

A closed curve is a finite Fourier series in a parameter ``u`` of period 1
(elliptic Fourier descriptors, pyefd's layout ``coefficients[n - 1] = (a_n,
b_n, c_n, d_n)``) re-parametrised by arc length ``s`` through a table of
``u(s)`` with exact ``du/ds``, ``d2u/ds2`` at the nodes (quintic Hermite
interpolation). A curve reaches the kernels as a :class:`Curve` named tuple
(:attr:`fcgrasp.Contour.curve`). Position, tangent and curvature are always
evaluated analytically at ``u(s)``, never interpolated. Conventions:
``docs/conventions.md`` (section "The compiled kernels").
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba
import numpy as np

__all__ = ["Curve", "TWO_PI", "curve_at_u", "third_at_u", "wrap", "u_of_s", "frame_at_s",
           "frame", "dkappa_ds", "frames_batch", "curve_batch", "speed_batch", "slopes_batch"]

#: A contour as the kernels see it: Fourier coefficients ``(H, 4)``, the constant
#: term ``(2,)``, the arc-length table ``u(s)`` with its exact first and second
#: derivatives at the ``K + 1`` nodes (each ``(K + 1,)``) and the perimeter ``L``.
Curve = namedtuple("Curve", ["coefficients", "center", "table_u", "table_du", "table_ddu",
                             "length"])

TWO_PI = 2.0 * math.pi


@numba.njit(cache=True, inline="always", fastmath={"contract"})
def curve_at_u(u, coef, cx, cy):
    """Point and first two derivatives with respect to ``u`` at one ``u``.

    ``cos(n w)``, ``sin(n w)`` come from angle-addition recurrences in four
    interleaved chains (harmonics ``n = 1, 2, 3, 4 (mod 4)``), which keeps the
    floating-point pipeline busy: 1.5-1.8x faster than one chain at H >= 32.
    """
    w = TWO_PI * u
    c1 = math.cos(w)
    s1 = math.sin(w)
    c2 = c1 * c1 - s1 * s1; s2 = 2.0 * s1 * c1
    c3 = c2 * c1 - s2 * s1; s3 = s2 * c1 + c2 * s1
    c4 = c2 * c2 - s2 * s2; s4 = 2.0 * s2 * c2
    # chains at harmonics 1..4, advanced by 4 w
    ca = c1; sa = s1; cb = c2; sb = s2; cc = c3; sc = s3; cd = c4; sd = s4
    x = 0.0; y = 0.0; dx = 0.0; dy = 0.0; ddx = 0.0; ddy = 0.0
    h = coef.shape[0]
    n = 0
    while n + 4 <= h:
        k1 = n + 1.0; k2 = n + 2.0; k3 = n + 3.0; k4 = n + 4.0
        xa = coef[n, 0] * ca + coef[n, 1] * sa
        ya = coef[n, 2] * ca + coef[n, 3] * sa
        xb = coef[n + 1, 0] * cb + coef[n + 1, 1] * sb
        yb = coef[n + 1, 2] * cb + coef[n + 1, 3] * sb
        xc = coef[n + 2, 0] * cc + coef[n + 2, 1] * sc
        yc = coef[n + 2, 2] * cc + coef[n + 2, 3] * sc
        xd = coef[n + 3, 0] * cd + coef[n + 3, 1] * sd
        yd = coef[n + 3, 2] * cd + coef[n + 3, 3] * sd
        x += (xa + xb) + (xc + xd)
        y += (ya + yb) + (yc + yd)
        dx += (k1 * (coef[n, 1] * ca - coef[n, 0] * sa) + k2 * (coef[n + 1, 1] * cb - coef[n + 1, 0] * sb)) + \
              (k3 * (coef[n + 2, 1] * cc - coef[n + 2, 0] * sc) + k4 * (coef[n + 3, 1] * cd - coef[n + 3, 0] * sd))
        dy += (k1 * (coef[n, 3] * ca - coef[n, 2] * sa) + k2 * (coef[n + 1, 3] * cb - coef[n + 1, 2] * sb)) + \
              (k3 * (coef[n + 2, 3] * cc - coef[n + 2, 2] * sc) + k4 * (coef[n + 3, 3] * cd - coef[n + 3, 2] * sd))
        ddx += (k1 * k1 * xa + k2 * k2 * xb) + (k3 * k3 * xc + k4 * k4 * xd)
        ddy += (k1 * k1 * ya + k2 * k2 * yb) + (k3 * k3 * yc + k4 * k4 * yd)
        ca, sa = ca * c4 - sa * s4, sa * c4 + ca * s4
        cb, sb = cb * c4 - sb * s4, sb * c4 + cb * s4
        cc, sc = cc * c4 - sc * s4, sc * c4 + cc * s4
        cd, sd = cd * c4 - sd * s4, sd * c4 + cd * s4
        n += 4
    while n < h:
        k1 = n + 1.0
        xa = coef[n, 0] * ca + coef[n, 1] * sa
        ya = coef[n, 2] * ca + coef[n, 3] * sa
        x += xa; y += ya
        dx += k1 * (coef[n, 1] * ca - coef[n, 0] * sa)
        dy += k1 * (coef[n, 3] * ca - coef[n, 2] * sa)
        ddx += k1 * k1 * xa; ddy += k1 * k1 * ya
        ca, sa = ca * c1 - sa * s1, sa * c1 + ca * s1
        n += 1
    return cx + x, cy + y, TWO_PI * dx, TWO_PI * dy, -TWO_PI * TWO_PI * ddx, -TWO_PI * TWO_PI * ddy


@numba.njit(cache=True)
def speed_batch(u, coef, cx, cy):
    out = np.empty(u.shape[0])
    for i in range(u.shape[0]):
        _, _, dx, dy, _, _ = curve_at_u(u[i], coef, cx, cy)
        out[i] = math.sqrt(dx * dx + dy * dy)
    return out


@numba.njit(cache=True)
def slopes_batch(u, coef, cx, cy):
    """``du/ds = 1/|p'|`` and ``d2u/ds2 = -(p'.p'')/|p'|**4`` at each ``u``."""
    du = np.empty(u.shape[0])
    ddu = np.empty(u.shape[0])
    for i in range(u.shape[0]):
        _, _, dx, dy, ddx, ddy = curve_at_u(u[i], coef, cx, cy)
        sp2 = dx * dx + dy * dy
        du[i] = 1.0 / math.sqrt(sp2)
        ddu[i] = -(dx * ddx + dy * ddy) / (sp2 * sp2)
    return du, ddu


@numba.njit(cache=True, inline="always")
def wrap(s, length):
    """``s`` modulo ``length`` in ``[0, length)``; cheap when already inside."""
    if 0.0 <= s < length:
        return s
    s = s % length
    return s if s < length else 0.0


@numba.njit(cache=True, inline="always")
def u_of_s(s, tab_u, tab_du, tab_ddu, length):
    """Quintic Hermite interpolation of the table ``u(s)``; ``s`` is wrapped."""
    k_int = tab_u.shape[0] - 1
    h = length / k_int
    s = wrap(s, length)
    x = s / h
    k = int(x)
    if k >= k_int:
        k = k_int - 1
    f = x - k
    f2 = f * f
    f3 = f2 * f
    f4 = f3 * f
    f5 = f4 * f
    h0 = 1.0 - 10.0 * f3 + 15.0 * f4 - 6.0 * f5
    h1 = f - 6.0 * f3 + 8.0 * f4 - 3.0 * f5
    h2 = 0.5 * (f2 - 3.0 * f3 + 3.0 * f4 - f5)
    h3 = 10.0 * f3 - 15.0 * f4 + 6.0 * f5
    h4 = -4.0 * f3 + 7.0 * f4 - 3.0 * f5
    h5 = 0.5 * (f3 - 2.0 * f4 + f5)
    hh = h * h
    return (h0 * tab_u[k] + h1 * h * tab_du[k] + h2 * hh * tab_ddu[k]
            + h3 * tab_u[k + 1] + h4 * h * tab_du[k + 1] + h5 * hh * tab_ddu[k + 1])


@numba.njit(cache=True, inline="always")
def frame_at_s(s, curve):
    """Point, unit tangent and signed curvature at arc length ``s``.

    Returns ``(x, y, tx, ty, kappa)``; the inward normal is ``(-ty, tx)``
    (eq. (3)) and ``dn/ds = -kappa * tau``.
    """
    u = u_of_s(s, curve.table_u, curve.table_du, curve.table_ddu, curve.length)
    x, y, dx, dy, ddx, ddy = curve_at_u(u, curve.coefficients, curve.center[0], curve.center[1])
    sp2 = dx * dx + dy * dy
    sp = math.sqrt(sp2)
    kappa = (dx * ddy - dy * ddx) / (sp2 * sp)
    return x, y, dx / sp, dy / sp, kappa


@numba.njit(cache=True)
def third_at_u(u, coef):
    """First, second and third ``u``-derivatives ``(x1, y1, x2, y2, x3, y3)`` at one ``u``."""
    c1 = math.cos(TWO_PI * u)
    s1 = math.sin(TWO_PI * u)
    cn = c1
    sn = s1
    dx = 0.0
    dy = 0.0
    ddx = 0.0
    ddy = 0.0
    d3x = 0.0
    d3y = 0.0
    for n in range(coef.shape[0]):
        k = TWO_PI * (n + 1)
        xc = coef[n, 0] * cn + coef[n, 1] * sn
        yc = coef[n, 2] * cn + coef[n, 3] * sn
        xs = coef[n, 1] * cn - coef[n, 0] * sn
        ys = coef[n, 3] * cn - coef[n, 2] * sn
        dx += k * xs
        dy += k * ys
        ddx -= k * k * xc
        ddy -= k * k * yc
        d3x -= k * k * k * xs
        d3y -= k * k * k * ys
        cn, sn = cn * c1 - sn * s1, sn * c1 + cn * s1
    return dx, dy, ddx, ddy, d3x, d3y


@numba.njit(cache=True)
def dkappa_ds(s, curve):
    """Arc-length derivative of the signed curvature at ``s``."""
    u = u_of_s(s, curve.table_u, curve.table_du, curve.table_ddu, curve.length)
    dx, dy, ddx, ddy, d3x, d3y = third_at_u(u, curve.coefficients)
    sp2 = dx * dx + dy * dy
    sp = math.sqrt(sp2)
    num = dx * ddy - dy * ddx
    dnum = dx * d3y - dy * d3x
    dk_du = dnum / (sp2 * sp) - 3.0 * num * (dx * ddx + dy * ddy) / (sp2 * sp2 * sp)
    return dk_du / sp


@numba.njit(cache=True)
def frames_batch(s, curve):
    curve = Curve(*curve)
    out = np.empty((s.shape[0], 5))
    for i in range(s.shape[0]):
        x, y, tx, ty, k = frame_at_s(s[i], curve)
        out[i, 0] = x
        out[i, 1] = y
        out[i, 2] = tx
        out[i, 3] = ty
        out[i, 4] = k
    return out


@numba.njit(cache=True)
def curve_batch(u, coef, cx, cy):
    out = np.empty((u.shape[0], 6))
    for i in range(u.shape[0]):
        r = curve_at_u(u[i], coef, cx, cy)
        for j in range(6):
            out[i, j] = r[j]
    return out


@numba.njit(cache=True)
def frame(s, curve):
    """:func:`frame_at_s`, compiled once: that kernel is inlined into every caller at
    numba's level (``inline="always"``), and each inlined call site costs compilation
    time; LLVM still inlines this wrapper where it pays. Use it in kernels that call
    the frame at many sites."""
    return frame_at_s(s, curve)
