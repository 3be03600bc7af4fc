"""Closed polygons: cleaning, orientation and simplicity checks.

The outline a user gives (a contour file, a traced image) is a polygon; these
functions turn it into the clean, counter-clockwise, simple polygon that the
elliptic Fourier fit expects, or say why it cannot be one. The compiled
predicates are :mod:`fcgrasp._kernels.polygon`; conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import numpy as np

from .. import checks
from .._kernels import polygon as kern

__all__ = ["as_points", "clean_polygon", "signed_area", "self_intersects",
           "MIN_POINTS"]

#: Fewest distinct points accepted for an outline.
MIN_POINTS = 8


def as_points(xy, name: str = "xy") -> np.ndarray:
    """Validate an array of 2-D points.

    Parameters
    ----------
    xy : array_like of shape (N, 2)
    name : str
        Argument name used in error messages.

    Returns
    -------
    ndarray of shape (N, 2), float64

    Raises
    ------
    ValueError
        If ``xy`` is not real numbers of shape (N, 2) or holds NaN/inf
        (:func:`fcgrasp.checks.points`).
    """
    return checks.points(xy, name)


def signed_area(xy: np.ndarray) -> float:
    """Signed area of a closed polygon (shoelace; > 0 when counter-clockwise).

    Parameters
    ----------
    xy : ndarray of shape (N, 2)
        Vertices, without a repeated closing point.
    """
    x = xy[:, 0] - xy[:, 0].mean()
    y = xy[:, 1] - xy[:, 1].mean()
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def self_intersects(xy: np.ndarray) -> bool:
    """Whether a closed polygon crosses or touches itself.

    Parameters
    ----------
    xy : ndarray of shape (N, 2)
        Vertices without a repeated closing point and without consecutive
        duplicates.
    """
    return bool(kern.self_intersects(np.ascontiguousarray(xy, dtype=float)))


def clean_polygon(xy, name: str = "xy") -> np.ndarray:
    """Validate an outline and return it as a simple counter-clockwise polygon.

    Consecutive duplicate points and a repeated closing point are dropped.
    A clockwise outline is reversed *keeping its first point first*, so that
    arc length ``s = 0`` stays at the input's first point.

    Parameters
    ----------
    xy : array_like of shape (N, 2)
    name : str
        Argument name used in error messages.

    Returns
    -------
    ndarray of shape (M, 2)
        Counter-clockwise vertices, ``M >= MIN_POINTS``.

    Raises
    ------
    ValueError
        Fewer than ``MIN_POINTS`` distinct points, NaN/inf, zero area, or a
        self-intersecting outline.
    """
    pts = as_points(xy, name)
    if pts.shape[0] == 0:
        raise ValueError(f"{name}: no points given, expected at least {MIN_POINTS}")
    scale = float(np.max(np.ptp(pts, axis=0))) if pts.shape[0] > 1 else 0.0
    tol = 1e-12 * max(scale, np.finfo(float).tiny)
    keep = np.ones(pts.shape[0], dtype=bool)
    step = np.diff(pts, axis=0)
    keep[1:] = np.hypot(step[:, 0], step[:, 1]) > tol    # hypot: no underflow of tiny steps
    pts = pts[keep]
    while pts.shape[0] > 1 and np.hypot(*(pts[-1] - pts[0])) <= tol:
        pts = pts[:-1]  # a repeated closing point
    # with many points, few distinct ones mean a degenerate outline, which the area and
    # simplicity checks below refuse anyway: count them only where it is cheap and decides
    n_distinct = len(np.unique(pts, axis=0)) if pts.shape[0] < 64 * MIN_POINTS else pts.shape[0]
    if n_distinct < MIN_POINTS:
        raise ValueError(
            f"{name}: expected at least {MIN_POINTS} distinct points, got {n_distinct}")
    area = signed_area(pts)
    if abs(area) <= 1e-9 * scale * scale:
        raise ValueError(f"{name}: the outline encloses zero area")
    if self_intersects(pts):
        raise ValueError(f"{name}: the outline intersects itself")
    if area < 0.0:
        pts = np.concatenate([pts[:1], pts[:0:-1]])
    return pts
