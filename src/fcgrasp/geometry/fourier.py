"""Fourier curves and their arc-length parametrisation (compiled kernels).

A closed curve is stored as a finite Fourier series in a parameter ``u`` of
period 1 (the elliptic Fourier descriptors of Kuhl & Giardina, in pyefd's
coefficient layout)::

    x(u) = cx + sum_n a_n cos(2 pi n u) + b_n sin(2 pi n u)
    y(u) = cy + sum_n c_n cos(2 pi n u) + d_n sin(2 pi n u)

with ``coefficients[n - 1] = (a_n, b_n, c_n, d_n)``. The parameter ``u`` is not
arc length; :func:`arc_length_table` tabulates ``u(s)`` at ``K + 1`` nodes
uniform in arc length ``s`` together with the exact derivatives
``du/ds = 1/|p'(u)|`` and ``d2u/ds2``, and :func:`_u_of_s` interpolates it
with quintic Hermite polynomials (position error 4e-11 of the perimeter at
2048 nodes on a 10:1 ellipse, 5e-8 at 512; ``tests/geometry/test_fourier.py``). Position,
tangent and curvature are always evaluated analytically at ``u(s)``; they are
never interpolated (see ``docs/conventions.md`` and NUMERICS).

The functions whose names start with an underscore are numba kernels used by
the control laws; a curve is passed to them as the tuple
``(coefficients, center, table_u, table_du, length, table_ddu)`` built by
:meth:`fcgrasp.Contour.kernel_args`.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["arc_length_table", "evaluate_u", "evaluate_s", "DEFAULT_NODES"]

#: Default number of arc-length table intervals (~1e-9 relative position error).
DEFAULT_NODES = 2048

_TWO_PI = 2.0 * math.pi
_GL_ORDER = 8


@numba.njit(cache=True, inline="always", fastmath={"contract"})
def _curve_at_u(u, coef, cx, cy):
    """Point and first two derivatives with respect to ``u`` at one ``u``.

    ``cos(n w)``, ``sin(n w)`` come from angle-addition recurrences in four
    interleaved chains (harmonics ``n = 1, 2, 3, 4 (mod 4)``), which keeps the
    floating-point pipeline busy: 1.5-1.8x faster than one chain at H >= 32.
    """
    w = _TWO_PI * u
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
    return cx + x, cy + y, _TWO_PI * dx, _TWO_PI * dy, -_TWO_PI * _TWO_PI * ddx, -_TWO_PI * _TWO_PI * ddy


@numba.njit(cache=True)
def _speed_batch(u, coef, cx, cy):
    out = np.empty(u.shape[0])
    for i in range(u.shape[0]):
        _, _, dx, dy, _, _ = _curve_at_u(u[i], coef, cx, cy)
        out[i] = math.sqrt(dx * dx + dy * dy)
    return out


@numba.njit(cache=True)
def _slopes_batch(u, coef, cx, cy):
    """``du/ds = 1/|p'|`` and ``d2u/ds2 = -(p'.p'')/|p'|**4`` at each ``u``."""
    du = np.empty(u.shape[0])
    ddu = np.empty(u.shape[0])
    for i in range(u.shape[0]):
        _, _, dx, dy, ddx, ddy = _curve_at_u(u[i], coef, cx, cy)
        sp2 = dx * dx + dy * dy
        du[i] = 1.0 / math.sqrt(sp2)
        ddu[i] = -(dx * ddx + dy * ddy) / (sp2 * sp2)
    return du, ddu


@numba.njit(cache=True, inline="always")
def _wrap(s, length):
    """``s`` modulo ``length`` in ``[0, length)``; cheap when already inside."""
    if 0.0 <= s < length:
        return s
    s = s % length
    return s if s < length else 0.0


@numba.njit(cache=True, inline="always")
def _u_of_s(s, tab_u, tab_du, tab_ddu, length):
    """Quintic Hermite interpolation of the table ``u(s)``; ``s`` is wrapped."""
    k_int = tab_u.shape[0] - 1
    h = length / k_int
    s = _wrap(s, length)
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
def _frame_at_s(s, curve):
    """Point, unit tangent and signed curvature at arc length ``s``.

    Returns ``(x, y, tx, ty, kappa)``; the inward normal is ``(-ty, tx)``
    (eq. (3)) and ``dn/ds = -kappa * tau``.
    """
    coef, center, tab_u, tab_du, length, tab_ddu = curve
    u = _u_of_s(s, tab_u, tab_du, tab_ddu, length)
    x, y, dx, dy, ddx, ddy = _curve_at_u(u, coef, center[0], center[1])
    sp2 = dx * dx + dy * dy
    sp = math.sqrt(sp2)
    kappa = (dx * ddy - dy * ddx) / (sp2 * sp)
    return x, y, dx / sp, dy / sp, kappa


@numba.njit(cache=True)
def _third_at_u(u, coef):
    """First, second and third ``u``-derivatives ``(x1, y1, x2, y2, x3, y3)`` at one ``u``."""
    c1 = math.cos(_TWO_PI * u)
    s1 = math.sin(_TWO_PI * u)
    cn = c1
    sn = s1
    dx = 0.0
    dy = 0.0
    ddx = 0.0
    ddy = 0.0
    d3x = 0.0
    d3y = 0.0
    for n in range(coef.shape[0]):
        k = _TWO_PI * (n + 1)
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
def _dkappa_ds(s, curve):
    """Arc-length derivative of the signed curvature at ``s``."""
    coef, center, tab_u, tab_du, length, tab_ddu = curve
    u = _u_of_s(s, tab_u, tab_du, tab_ddu, length)
    dx, dy, ddx, ddy, d3x, d3y = _third_at_u(u, coef)
    sp2 = dx * dx + dy * dy
    sp = math.sqrt(sp2)
    num = dx * ddy - dy * ddx
    dnum = dx * d3y - dy * d3x
    dk_du = dnum / (sp2 * sp) - 3.0 * num * (dx * ddx + dy * ddy) / (sp2 * sp2 * sp)
    return dk_du / sp


@numba.njit(cache=True)
def _frames_batch(s, curve):
    out = np.empty((s.shape[0], 5))
    for i in range(s.shape[0]):
        x, y, tx, ty, k = _frame_at_s(s[i], curve)
        out[i, 0] = x
        out[i, 1] = y
        out[i, 2] = tx
        out[i, 3] = ty
        out[i, 4] = k
    return out


@numba.njit(cache=True)
def _curve_batch(u, coef, cx, cy):
    out = np.empty((u.shape[0], 6))
    for i in range(u.shape[0]):
        r = _curve_at_u(u[i], coef, cx, cy)
        for j in range(6):
            out[i, j] = r[j]
    return out


def _gl_integral_basis(order: int):
    """Gauss-Legendre nodes/weights on [-1, 1] and the monomial coefficients of
    the integrals ``W_i(x) = int_{-1}^{x} l_i`` of the Lagrange basis ``l_i``."""
    x, w = np.polynomial.legendre.leggauss(order)
    vander = np.vander(x, order, increasing=True)  # V[j, k] = x_j**k
    lag = np.linalg.inv(vander)  # column i: coefficients of l_i
    integ = np.zeros((order + 1, order))
    integ[1:, :] = lag / np.arange(1, order + 1)[:, None]
    # W_i(-1) = 0
    integ[0, :] = -np.polynomial.polynomial.polyval(-1.0, integ)
    return x, w, integ


_GL_X, _GL_W, _GL_INTEG = _gl_integral_basis(_GL_ORDER)


def evaluate_u(coefficients: np.ndarray, center: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Evaluate a Fourier curve and its ``u``-derivatives.

    Parameters
    ----------
    coefficients : ndarray of shape (H, 4)
        ``(a_n, b_n, c_n, d_n)`` for ``n = 1 .. H``.
    center : ndarray of shape (2,)
    u : ndarray of shape (M,)
        Curve parameter, period 1.

    Returns
    -------
    ndarray of shape (M, 6)
        Columns ``x, y, x', y', x'', y''`` (derivatives with respect to ``u``).
    """
    u = np.ascontiguousarray(u, dtype=float).ravel()
    return _curve_batch(u, np.ascontiguousarray(coefficients, dtype=float),
                        float(center[0]), float(center[1]))


def arc_length_table(coefficients: np.ndarray, center: np.ndarray, *,
                     nodes: int = DEFAULT_NODES):
    """Tabulate the inverse arc-length map ``u(s)`` of a Fourier curve.

    Parameters
    ----------
    coefficients : ndarray of shape (H, 4)
    center : ndarray of shape (2,)
    nodes : int
        Number ``K`` of table intervals, uniform in arc length.

    Returns
    -------
    table_u : ndarray of shape (K + 1,)
        ``u`` at ``s_k = k L / K``; ``table_u[0] = 0`` and ``table_u[K] = 1``.
    table_du : ndarray of shape (K + 1,)
        The exact slope ``du/ds = 1 / |p'(u)|`` at the nodes.
    table_ddu : ndarray of shape (K + 1,)
        The exact ``d2u/ds2 = -(p'.p'') / |p'|**4`` at the nodes.
    length : float
        The perimeter ``L``.

    Notes
    -----
    The speed ``|p'(u)|`` is sampled at 8 Gauss-Legendre points on each of
    ``M`` equal ``u``-segments; on each segment ``s(u)`` is the exact integral
    of the degree-7 interpolant of the speed, which is inverted by Newton's
    method without further curve evaluations. The curve must be regular
    (``p' != 0``).
    """
    coef = np.ascontiguousarray(coefficients, dtype=float)
    cx, cy = float(center[0]), float(center[1])
    harmonics = coef.shape[0]
    n_seg = max(nodes // 2, 4 * harmonics, 64)
    hu = 1.0 / n_seg
    u_seg = np.arange(n_seg) * hu
    u_gl = (u_seg[:, None] + (_GL_X[None, :] + 1.0) * (0.5 * hu)).ravel()
    speed = _speed_batch(u_gl, coef, cx, cy).reshape(n_seg, _GL_ORDER)
    if not np.all(np.isfinite(speed)) or speed.min() <= 0.0:
        raise ValueError("coefficients: the curve is not regular (zero speed)")
    seg_len = 0.5 * hu * speed @ _GL_W
    cum = np.concatenate(([0.0], np.cumsum(seg_len)))
    length = float(cum[-1])
    # monomial coefficients (in x in [-1, 1]) of s(x) - cum_j on each segment
    poly = 0.5 * hu * speed @ _GL_INTEG.T  # (n_seg, order + 1)
    dpoly = poly[:, 1:] * np.arange(1, _GL_ORDER + 1)

    targets = np.arange(nodes + 1) * (length / nodes)
    seg = np.clip(np.searchsorted(cum, targets, side="right") - 1, 0, n_seg - 1)
    rem = targets - cum[seg]
    x = np.clip(-1.0 + 2.0 * rem / seg_len[seg], -1.0, 1.0)
    pc = poly[seg][:, ::-1]
    dc = dpoly[seg][:, ::-1]
    for _ in range(8):
        f = _horner(pc, x) - rem
        df = _horner(dc, x)
        x = np.clip(x - f / df, -1.0, 1.0)
    table_u = u_seg[seg] + (x + 1.0) * (0.5 * hu)
    table_u[0] = 0.0
    table_u[-1] = 1.0
    table_du, table_ddu = _slopes_batch(table_u, coef, cx, cy)
    return table_u, table_du, table_ddu, length


def _horner(coef_desc: np.ndarray, x: np.ndarray) -> np.ndarray:
    out = coef_desc[:, 0].copy()
    for j in range(1, coef_desc.shape[1]):
        out = out * x + coef_desc[:, j]
    return out


def evaluate_s(curve, s: np.ndarray) -> np.ndarray:
    """Evaluate point, unit tangent and curvature at arc lengths ``s``.

    Parameters
    ----------
    curve : tuple
        Kernel arguments of a contour (:meth:`fcgrasp.Contour.kernel_args`).
    s : ndarray of shape (M,)

    Returns
    -------
    ndarray of shape (M, 5)
        Columns ``x, y, tau_x, tau_y, kappa``.
    """
    s = np.ascontiguousarray(s, dtype=float).ravel()
    return _frames_batch(s, curve)
