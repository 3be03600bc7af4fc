"""Exact analytic curves and example outlines.

The curves are :class:`~fcgrasp.geometry.contour.Contour` objects built from
their own Fourier series: the ellipse (one harmonic) and the smooth star
``r = R (1 + e cos k phi)`` (``k + 1`` harmonics) are exact; the superellipse
is its polar form's Fourier series truncated where the coefficients fall
below ``1e-14`` of its size. The ``*_outline`` functions return *points*,
like a contour file or a traced image would, for :meth:`Contour.from_points`.
"""

from __future__ import annotations

import math

import numpy as np

from .. import checks
from .contour import Contour
from .fourier import DEFAULT_NODES

__all__ = ["ellipse", "star", "superellipse", "pen", "rounded_rectangle_outline",
           "phone_outline", "rotate_coefficients"]


def rotate_coefficients(coefficients: np.ndarray, angle: float) -> np.ndarray:
    """The Fourier coefficients of a curve rotated by ``angle`` about its centre.

    Parameters
    ----------
    coefficients : ndarray of shape (H, 4)
        Rows ``[a_k, b_k, c_k, d_k]``: ``x = sum a_k cos + b_k sin``,
        ``y = sum c_k cos + d_k sin`` (:class:`~fcgrasp.Contour`).
    angle : float
        Radians, counter-clockwise.

    Returns
    -------
    ndarray of shape (H, 4)
        ``R(angle)`` applied to the ``x`` and ``y`` series; the arc-length
        parametrisation (and so ``s = 0``) turns with the curve.
    """
    c, s = math.cos(angle), math.sin(angle)
    out = np.empty_like(coefficients)
    out[:, 0] = c * coefficients[:, 0] - s * coefficients[:, 2]
    out[:, 1] = c * coefficients[:, 1] - s * coefficients[:, 3]
    out[:, 2] = s * coefficients[:, 0] + c * coefficients[:, 2]
    out[:, 3] = s * coefficients[:, 1] + c * coefficients[:, 3]
    return out


def _place(coef: np.ndarray, center, angle: float) -> tuple[np.ndarray, np.ndarray]:
    """Rotate Fourier coefficients by ``angle`` and return them with the center."""
    return rotate_coefficients(coef, angle), checks.points(center, "center", shape=(2,))


def ellipse(a: float, b: float, *, center=(0.0, 0.0), angle: float = 0.0,
            nodes: int = DEFAULT_NODES) -> Contour:
    """The ellipse ``(a cos phi, b sin phi)``, rotated by ``angle`` about ``center``.

    ``s = 0`` is the end of the ``a`` semi-axis.

    Examples
    --------
    >>> from fcgrasp.shapes import ellipse
    >>> e = ellipse(3.0, 2.0)
    >>> round(e.area, 10) == round(3.14159265358979 * 6, 10)
    True
    """
    a = checks.positive(a, "a")
    b = checks.positive(b, "b")
    coef, ctr = _place(np.array([[a, 0.0, 0.0, b]]), center, angle)
    return Contour(coef, ctr, nodes=nodes)


def star(*, amplitude: float = 0.2, lobes: int = 5, radius: float = 1.0,
         center=(0.0, 0.0), angle: float = 0.0, nodes: int = DEFAULT_NODES) -> Contour:
    """The smooth star ``r(phi) = radius (1 + amplitude cos(lobes phi))``.

    It is concave for ``amplitude > 1 / (1 + lobes**2)``; it stays a simple
    regular curve for ``amplitude < 1``.
    """
    e = checks.positive(amplitude, "amplitude")
    if e >= 1.0:
        raise ValueError(f"amplitude: expected a number in (0, 1), got {amplitude!r}")
    k = checks.integer(lobes, "lobes", low=2)
    r = checks.positive(radius, "radius")
    coef = np.zeros((k + 1, 4))
    coef[0, 0] += r
    coef[0, 3] += r
    # r e cos(k phi) (cos phi, sin phi) = r e / 2 (cos((k+1)phi) + cos((k-1)phi),
    #                                             sin((k+1)phi) - sin((k-1)phi))
    coef[k, 0] += 0.5 * r * e
    coef[k, 3] += 0.5 * r * e
    coef[k - 2, 0] += 0.5 * r * e
    coef[k - 2, 3] -= 0.5 * r * e
    coef, ctr = _place(coef, center, angle)
    return Contour(coef, ctr, nodes=nodes)


def superellipse(a: float, b: float, *, exponent: float = 4.0, center=(0.0, 0.0),
                 angle: float = 0.0, max_harmonics: int = 512,
                 nodes: int = DEFAULT_NODES) -> Contour:
    """The superellipse ``|x/a|**n + |y/b|**n = 1`` (a rounded rectangle for large ``n``).

    Built from the Fourier series of its polar form, which is analytic for even
    integer ``exponent``; truncated at the first harmonic after which every
    coefficient is below ``1e-14 max(a, b)`` (at most ``max_harmonics``).
    """
    a = checks.positive(a, "a")
    b = checks.positive(b, "b")
    n = checks.positive(exponent, "exponent")
    if n < 2.0:
        raise ValueError(f"exponent: expected a number >= 2 (a convex smooth curve), got {exponent!r}")
    m = 8192
    phi = 2.0 * math.pi * np.arange(m) / m
    c, s = np.cos(phi), np.sin(phi)
    r = (np.abs(c / a) ** n + np.abs(s / b) ** n) ** (-1.0 / n)
    fx = np.fft.rfft(r * c) / m
    fy = np.fft.rfft(r * s) / m
    hmax = min(max_harmonics, m // 2 - 1)
    coef = np.column_stack([2 * fx.real[1:hmax + 1], -2 * fx.imag[1:hmax + 1],
                            2 * fy.real[1:hmax + 1], -2 * fy.imag[1:hmax + 1]])
    big = np.nonzero(np.max(np.abs(coef), axis=1) > 1e-14 * max(a, b))[0]
    h = int(big[-1]) + 1 if big.size else 1
    coef, ctr = _place(coef[:h], center, angle)
    return Contour(coef, ctr, nodes=nodes)


def pen(length: float = 10.0, width: float = 1.0, *, exponent: float = 4.0,
        center=(0.0, 0.0), angle: float = 0.0, nodes: int = DEFAULT_NODES) -> Contour:
    """A pen-like outline (the paper's Fig. 6): a superellipse ``length x width``.

    Along ``x`` before rotation; ``s = 0`` is the tip at ``+x``. Its ends are
    rounded, so force-closure grasps across the taper near a tip can be
    narrower than ``width`` (0.63 for the default 10 x 1 at ``mu = 0.364``).
    """
    length = checks.positive(length, "length")
    width = checks.positive(width, "width")
    if width >= length:
        raise ValueError(f"width: expected less than the length {length:g}, got {width:g}")
    return superellipse(0.5 * length, 0.5 * width, exponent=exponent, center=center,
                        angle=angle, max_harmonics=1024, nodes=nodes)


def rounded_rectangle_outline(width: float, height: float, radius: float, *,
                              n: int = 512) -> np.ndarray:
    """Points of a rectangle with rounded corners, uniform in arc length.

    Parameters
    ----------
    width, height : float
        Outer size along ``x`` and ``y``; centred at the origin.
    radius : float
        Corner radius, ``0 < radius <= min(width, height) / 2``.
    n : int
        Number of points.

    Returns
    -------
    ndarray of shape (n, 2)
        Counter-clockwise, starting at the middle of the right side.
    """
    w = checks.positive(width, "width")
    h = checks.positive(height, "height")
    r = checks.positive(radius, "radius")
    if r > 0.5 * min(w, h):
        raise ValueError(f"radius: expected at most {0.5 * min(w, h)}, got {radius!r}")
    hx, hy = 0.5 * w - r, 0.5 * h - r
    # pieces: (length, function of local arc length)
    arc = 0.5 * math.pi * r
    pieces = [
        (hy, lambda t: (hx + r + 0 * t, t)),
        (arc, lambda t: (hx + r * np.cos(t / r), hy + r * np.sin(t / r))),
        (2 * hx, lambda t: (hx - t, hy + r + 0 * t)),
        (arc, lambda t: (-hx - r * np.sin(t / r), hy + r * np.cos(t / r))),
        (2 * hy, lambda t: (-hx - r + 0 * t, hy - t)),
        (arc, lambda t: (-hx - r * np.cos(t / r), -hy - r * np.sin(t / r))),
        (2 * hx, lambda t: (-hx + t, -hy - r + 0 * t)),
        (arc, lambda t: (hx + r * np.sin(t / r), -hy - r * np.cos(t / r))),
        (hy, lambda t: (hx + r + 0 * t, -hy + t)),
    ]
    total = sum(p[0] for p in pieces)
    s = np.arange(n) * (total / n)
    out = np.empty((n, 2))
    start = 0.0
    for length, fn in pieces:
        sel = (s >= start) & (s < start + length)
        if np.any(sel):
            x, y = fn(s[sel] - start)
            out[sel, 0] = x
            out[sel, 1] = y
        start += length
    return out


def phone_outline(*, n: int = 400) -> np.ndarray:
    """A phone-like outline (as the paper's Fig. 5): 5.8 x 11.5 with 0.9 corners.

    Returns
    -------
    ndarray of shape (n, 2)
    """
    return rounded_rectangle_outline(5.8, 11.5, 0.9, n=n)
