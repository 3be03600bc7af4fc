"""The principal-axis baseline every photo score is printed beside.

On the same mask fcgrasp computes: the grasp across the short side of the mask's
minimum-area rectangle, centred at the mask's centroid, as the gripper's
rectangle (as long as the short side plus two clearances, one jaw wide). It
needs no contour, no friction and no search: what a score must beat to show that
the choice among force-closure grasps is worth more than no choice.
"""

from __future__ import annotations

import numpy as np

__all__ = ["min_area_rectangle", "principal_axis_rectangle"]


def min_area_rectangle(points) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The minimum-area enclosing rectangle of points (rotating calipers on the hull).

    Parameters
    ----------
    points : array_like of shape (N, 2), N >= 3, not all on a line

    Returns
    -------
    center : ndarray of shape (2,)
    axes : ndarray of shape (2, 2)
        Unit directions of the rectangle's sides (rows), the short side first.
    sides : ndarray of shape (2,)
        Side lengths, short first.
    """
    from scipy.spatial import ConvexHull

    pts = np.asarray(points, dtype=float)
    hull = pts[ConvexHull(pts).vertices]
    edges = np.roll(hull, -1, axis=0) - hull
    u = edges / np.hypot(edges[:, 0], edges[:, 1])[:, None]
    v = np.column_stack([-u[:, 1], u[:, 0]])
    a = hull @ u.T      # (H points, E edge directions)
    b = hull @ v.T
    w = a.max(axis=0) - a.min(axis=0)
    h = b.max(axis=0) - b.min(axis=0)
    k = int(np.argmin(w * h))
    ca = 0.5 * (a[:, k].max() + a[:, k].min())
    cb = 0.5 * (b[:, k].max() + b[:, k].min())
    center = ca * u[k] + cb * v[k]
    if w[k] <= h[k]:
        return center, np.array([u[k], v[k]]), np.array([w[k], h[k]])
    return center, np.array([v[k], u[k]]), np.array([h[k], w[k]])


def principal_axis_rectangle(mask, gripper) -> np.ndarray:
    """The baseline's gripper rectangle on an object mask (module docstring).

    Parameters
    ----------
    mask : ndarray of bool, shape (rows, cols)
    gripper : Gripper

    Returns
    -------
    ndarray of shape (4, 2)
        Corners in pixels ``(x, y)``, the Cornell convention (edge 0 -> 1 along
        the closing direction).
    """
    rows, cols = np.nonzero(np.asarray(mask, dtype=bool))
    if rows.size < 3:
        raise ValueError("mask: fewer than 3 object pixels")
    # the pixels' corners, so that a one-pixel-wide object has a width
    xy = np.column_stack([cols, rows]).astype(float)
    corners = np.vstack([xy + [dx, dy] for dx in (-0.5, 0.5) for dy in (-0.5, 0.5)])
    _, axes, sides = min_area_rectangle(corners)
    centroid = xy.mean(axis=0)
    half = 0.5 * sides[0] * axes[0]
    return gripper.rectangle(centroid - half, centroid + half)
