"""Wrenches of point contacts with friction and the Ferrari-Canny quality, for ``n >= 2``.

Each contact gives the two edges of its friction cone as unit-force wrenches
``(f_x, f_y, tau / R)`` about the contour's centroid, ``R = L / 2 pi`` (eq. (W1) of
:mod:`fcgrasp._kernels.multi`). The contacts are force closure when the origin lies strictly
inside the convex hull of their ``2n`` wrenches; the quality ``epsilon`` is the radius of the
largest ball about the origin inside that hull (Ferrari-Canny, L1, unit contact forces), and
``<= 0`` is not force closure (then the most negative facet offset). Dimensionless, so the same
under moving, rotating and scaling the object, and under the order of the contacts. For two
contacts it agrees with the pair test ``max theta <= alpha`` (``m >= 0``) of
:mod:`fcgrasp.closure.errors`. Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import numpy as np

from .. import checks
from .._kernels.curve import frames_batch
from .._kernels.multi import epsilon_batch, soft_batch, wrenches_from_frames
from .errors import friction_half_angle

__all__ = ["contact_arcs", "edge_wrenches", "epsilon", "soft_epsilon", "MAX_FINGERS"]

#: The most contacts a grasp may have: the hull is enumerated over triples of the ``2n``
#: wrenches, ``O(n**4)`` per evaluation.
MAX_FINGERS = 8


def contact_arcs(s, name: str = "s") -> np.ndarray:
    """Arc lengths of contacts, ``(n,)`` or a batch ``(B, n)`` with ``2 <= n <=``
    :data:`MAX_FINGERS`, as a float64 ``(B, n)`` array."""
    try:
        arr = np.array(s, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected arc lengths of shape (n,) or (B, n)") from None
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or not 2 <= arr.shape[1] <= MAX_FINGERS or arr.shape[0] < 1:
        raise ValueError(f"{name}: wrong shape {np.shape(s)}, expected (n,) or (B, n) with "
                         f"2 <= n <= {MAX_FINGERS}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name}: arc lengths must be finite")
    return np.ascontiguousarray(arr)


def edge_wrenches(contour, s, *, mu: float) -> np.ndarray:
    """The friction-cone edge wrenches of contacts ``s`` (n,) on ``contour``.

    Parameters
    ----------
    contour : Contour
    s : array_like of shape (n,)
        Arc lengths.
    mu : float
        Coulomb friction coefficient.

    Returns
    -------
    ndarray of shape (n, 2, 3)
        ``(f_x, f_y, tau / R)`` of the edges ``cos(alpha) n + sigma sin(alpha) tau``,
        ``sigma = +1, -1``, of each contact (eq. (W1)).
    """
    alpha = friction_half_angle(mu)
    arr = contact_arcs(s)
    if arr.shape[0] != 1:
        raise ValueError(f"s: wrong shape {np.shape(s)}, expected (n,)")
    fr = frames_batch(arr[0], contour.curve)
    n = arr.shape[1]
    w = np.empty((2 * n, 3))
    dw = np.empty((2 * n, 3))
    c = contour.centroid
    wrenches_from_frames(fr, float(c[0]), float(c[1]), alpha, 1.0 / contour.scale, w, dw)
    return w.reshape(n, 2, 3)


def epsilon(contour, s, *, mu: float):
    """The Ferrari-Canny quality (Q1) of contacts ``s`` on ``contour``.

    Parameters
    ----------
    contour : Contour
    s : array_like of shape (n,) or (B, n)
        Arc lengths, ``2 <= n <=`` :data:`MAX_FINGERS`.
    mu : float

    Returns
    -------
    float or ndarray of shape (B,)
        ``> 0`` exactly when force closure.

    Examples
    --------
    >>> import math
    >>> from fcgrasp.shapes import ellipse
    >>> disk = ellipse(1.0, 1.0)
    >>> round(epsilon(disk, [0.0, 2 * math.pi / 3, 4 * math.pi / 3], mu=0.364), 3)
    0.342
    """
    alpha = friction_half_angle(mu)
    arr = contact_arcs(s)
    out = epsilon_batch(arr, contour.curve, np.ascontiguousarray(contour.centroid, dtype=float),
                        alpha)
    return float(out[0]) if np.ndim(s) == 1 else out


def soft_epsilon(contour, s, *, mu: float, temperature: float):
    """The soft-min ``Q_T`` (Q2) of the facet offsets and its gradient along the arc lengths.

    Parameters
    ----------
    contour : Contour
    s : array_like of shape (B, n)
    mu : float
    temperature : float
        ``T > 0``; ``Q_T <= epsilon`` and ``Q_T -> epsilon`` as ``T -> 0``.

    Returns
    -------
    q : ndarray of shape (B,)
    grad : ndarray of shape (B, n)
        ``dQ_T / ds_i`` (units ``1 / length``).
    """
    alpha = friction_half_angle(mu)
    t = checks.positive(temperature, "temperature")
    arr = contact_arcs(s)
    return soft_batch(arr, contour.curve, np.ascontiguousarray(contour.centroid, dtype=float),
                      alpha, t)
