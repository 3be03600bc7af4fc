"""Grasp rectangles and the rectangle metric of Jiang et al. (2011).

A grasp rectangle is ``(4, 2)`` corners; the edge from corner 0 to corner 1
runs across the object, along the closing direction of a two-finger gripper
(its length is the opening), and the jaws lie along edges (1, 2) and (3, 0).
A predicted grasp is correct when its angle is within 30 degrees of a labelled
positive rectangle and their intersection over union exceeds 0.25.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["read_rectangles", "grasp_rectangle", "polygon_area", "convex_iou",
           "rectangle_angle", "rectangle_match"]


def read_rectangles(path) -> np.ndarray:
    """Read a Cornell ``cpos``/``cneg`` file: 4 lines of ``x y`` per rectangle.

    Rectangles with a NaN coordinate are skipped.

    Returns
    -------
    ndarray of shape (K, 4, 2)
    """
    values = np.loadtxt(path, ndmin=2)
    if values.size == 0:
        return np.zeros((0, 4, 2))
    if values.shape[1] != 2 or values.shape[0] % 4:
        raise ValueError(f"labels: {path} is not 4 lines of 'x y' per rectangle")
    rects = values.reshape(-1, 4, 2)
    return rects[~np.isnan(rects).any(axis=(1, 2))]


def grasp_rectangle(p1, p2, jaw: float) -> np.ndarray:
    """The rectangle of a two-finger grasp: centred on the contacts' midpoint.

    Parameters
    ----------
    p1, p2 : array_like of shape (2,)
        The contacts.
    jaw : float
        Jaw size (the rectangle's extent across the closing direction).

    Returns
    -------
    ndarray of shape (4, 2)
        Corners 0 -> 1 along the closing direction (length ``|p2 - p1|``).
    """
    p1 = np.asarray(p1, dtype=float)
    p2 = np.asarray(p2, dtype=float)
    d = p2 - p1
    width = float(np.hypot(*d))
    u = d / width if width > 0 else np.array([1.0, 0.0])
    v = np.array([-u[1], u[0]])
    m = 0.5 * (p1 + p2)
    hw, hj = 0.5 * width, 0.5 * jaw
    return np.array([m - hw * u - hj * v, m + hw * u - hj * v, m + hw * u + hj * v,
                     m - hw * u + hj * v])


def polygon_area(poly: np.ndarray) -> float:
    """Unsigned area of a polygon ``(N, 2)`` (shoelace)."""
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def _ccw(poly):
    x, y = poly[:, 0], poly[:, 1]
    signed = float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    return poly if signed >= 0 else poly[::-1]


def _clip(subject: np.ndarray, clip: np.ndarray) -> np.ndarray:
    """Sutherland-Hodgman: ``subject`` clipped by the convex counter-clockwise ``clip``."""
    out = list(subject)
    for i in range(len(clip)):
        a, b = clip[i], clip[(i + 1) % len(clip)]
        inp, out = out, []
        if not inp:
            break
        edge = b - a

        def inside(p):
            return edge[0] * (p[1] - a[1]) - edge[1] * (p[0] - a[0]) >= 0

        s = inp[-1]
        for e in inp:
            if inside(e):
                if not inside(s):
                    out.append(_intersect(s, e, a, b))
                out.append(e)
            elif inside(s):
                out.append(_intersect(s, e, a, b))
            s = e
    return np.array(out).reshape(-1, 2)


def _intersect(p, q, a, b):
    r = q - p
    s = b - a
    den = r[0] * s[1] - r[1] * s[0]
    t = ((a[0] - p[0]) * s[1] - (a[1] - p[1]) * s[0]) / den
    return p + t * r


def convex_iou(a: np.ndarray, b: np.ndarray) -> float:
    """Intersection over union of two convex polygons ``(N, 2)``, ``(M, 2)``."""
    a, b = _ccw(np.asarray(a, dtype=float)), _ccw(np.asarray(b, dtype=float))
    inter = _clip(a, b)
    ai = polygon_area(inter) if inter.shape[0] >= 3 else 0.0
    union = polygon_area(a) + polygon_area(b) - ai
    return ai / union if union > 0 else 0.0


def rectangle_angle(rect: np.ndarray) -> float:
    """Angle of the closing direction (edge 0 -> 1), radians in ``[0, pi)``."""
    d = rect[1] - rect[0]
    return math.atan2(d[1], d[0]) % math.pi


def rectangle_match(pred: np.ndarray, labels: np.ndarray, *, max_angle_deg: float = 30.0,
                    min_iou: float = 0.25) -> tuple[bool, float, float]:
    """Whether a predicted rectangle matches any labelled one.

    Returns
    -------
    correct : bool
    best_iou : float
        Largest IoU among labels within the angle.
    best_angle_deg : float
        Smallest angle difference to any label, degrees.
    """
    pa = rectangle_angle(pred)
    best_iou, best_angle, ok = 0.0, 180.0, False
    for lab in labels:
        da = abs(pa - rectangle_angle(lab)) % math.pi
        da = math.degrees(min(da, math.pi - da))
        best_angle = min(best_angle, da)
        if da <= max_angle_deg:
            iou = convex_iou(pred, lab)
            best_iou = max(best_iou, iou)
            if iou > min_iou:
                ok = True
    return ok, best_iou, best_angle
