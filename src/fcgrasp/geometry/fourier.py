"""Fourier curves and their arc-length parametrisation (compiled kernels).

A closed curve is stored as a finite Fourier series in a parameter ``u`` of
period 1 (the elliptic Fourier descriptors of Kuhl & Giardina, in pyefd's
coefficient layout)::

    x(u) = cx + sum_n a_n cos(2 pi n u) + b_n sin(2 pi n u)
    y(u) = cy + sum_n c_n cos(2 pi n u) + d_n sin(2 pi n u)

with ``coefficients[n - 1] = (a_n, b_n, c_n, d_n)``. The parameter ``u`` is not
arc length; :func:`arc_length_table` tabulates ``u(s)`` at ``K + 1`` nodes
uniform in arc length ``s`` together with the exact derivatives
``du/ds = 1/|p'(u)|`` and ``d2u/ds2``, and :func:`fcgrasp._kernels.curve.u_of_s` interpolates it
with quintic Hermite polynomials (position error 4e-11 of the perimeter at
2048 nodes on a 10:1 ellipse, 5e-8 at 512; ``tests/geometry/test_fourier.py``). Position,
tangent and curvature are always evaluated analytically at ``u(s)``; they are
never interpolated (see ``docs/conventions.md``).

The compiled kernels behind these functions live in
:mod:`fcgrasp._kernels.curve`, which receives a curve as the
:class:`~fcgrasp._kernels.curve.Curve` named tuple of :attr:`fcgrasp.Contour.curve`
(``docs/conventions.md``, "The compiled kernels").
"""

from __future__ import annotations

import numpy as np

from .._kernels.curve import curve_batch, frames_batch, slopes_batch, speed_batch

__all__ = ["arc_length_table", "evaluate_u", "evaluate_s", "DEFAULT_NODES"]

#: Default number of arc-length table intervals (~1e-9 relative position error).
DEFAULT_NODES = 2048

_GL_ORDER = 8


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
    coef = np.ascontiguousarray(coefficients, dtype=float).view()
    coef.flags.writeable = False  # as a contour's own: one compiled variant, not two
    return curve_batch(u, coef, float(center[0]), float(center[1]))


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
    speed = speed_batch(u_gl, coef, cx, cy).reshape(n_seg, _GL_ORDER)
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
    table_du, table_ddu = slopes_batch(table_u, coef, cx, cy)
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
    curve : Curve
        A contour as the kernels see it (:attr:`fcgrasp.Contour.curve`).
    s : ndarray of shape (M,)

    Returns
    -------
    ndarray of shape (M, 5)
        Columns ``x, y, tau_x, tau_y, kappa``.
    """
    s = np.ascontiguousarray(s, dtype=float).ravel()
    return frames_batch(s, curve)
