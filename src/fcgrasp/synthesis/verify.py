"""Every reported grasp holds on the input itself, not only on its fitted model.

A contour fitted to an outline (:meth:`fcgrasp.Contour.from_points`, images)
keeps the outline (:class:`fcgrasp.geometry.outline.Outline`). Before a grasp
on it is reported as force closure, :func:`check_on_input` checks it there:

* each contact lies on the outline: its distance to the outline's edges is at
  most :data:`CONTACT_DISTANCE` times the fit's tolerance (the noise the fit
  was allowed not to follow);
* each contact lies in the other's friction cone by the outline's *own*
  normals (a line fitted to the outline's vertices around the contact, over
  the noise scale), with the chord between the two points on the outline.

A contour without an outline (an exact shape) is its own input.

A polygon with straight sides and sharp corners (:meth:`fcgrasp.geometry.outline.Outline.corners`)
is not followed by any smooth fit: within a few tolerances of a corner the fit is inside
it, and its grasps there fail on the input. For such an input (the fit farther from it than
the contact limit) the default search is exact
on the polygon itself (:func:`polygon_grasp`, compiled in
:func:`fcgrasp._kernels.polygon.best_polygon_grasp`): every pair of its elements -- an edge
with its one normal, a corner with the arc of normals between its two edges' (a
fingertip sees a convex corner as a rounded one, and presses on both edges of a concave
one) -- gets its best chord, and the best pair is the grasp. Conventions:
``docs/conventions.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._kernels.polygon import best_polygon_grasp

__all__ = ["InputCheck", "PolygonGrasp", "check_on_input", "checked", "judged", "polygon_grasp",
           "CONTACT_DISTANCE"]

#: A contact may lie at most this many fit tolerances from the outline.
CONTACT_DISTANCE = 3.0


@dataclass(frozen=True)
class InputCheck:
    """Contact pairs checked on the input outline.

    Attributes
    ----------
    holds : ndarray of bool, shape (B,)
        Force closure on the outline, both contacts on it.
    theta : ndarray of shape (B, 2)
        The errors of eq. (5)-(6) by the outline's normals (radians); the
        fit's own errors for a contour without an outline.
    distance : ndarray of shape (B, 2)
        Distance of each contact to the outline (0 without an outline).
    limit : float
        The largest distance allowed.
    """

    holds: np.ndarray
    theta: np.ndarray
    distance: np.ndarray
    limit: float


def check_on_input(contour, s, *, alpha: float, theta=None) -> InputCheck:
    """Check contact pairs of ``contour`` on its input outline.

    Parameters
    ----------
    contour : Contour
    s : array_like of shape (B, 2)
        Arc lengths of the pairs on the contour.
    alpha : float
        Friction-cone half-angle, radians.
    theta : ndarray of shape (B, 2), optional
        The pairs' errors on the contour, returned for a contour without an
        outline.

    Returns
    -------
    InputCheck
    """
    return InputCheck(*checked(contour, s, alpha, theta))


def checked(contour, s, alpha: float, theta=None) -> tuple:
    """:func:`check_on_input` as the tuple of :class:`InputCheck`'s fields."""
    s = np.asarray(s, dtype=float)
    if s.ndim != 2:
        s = s[None] if s.ndim == 1 else np.atleast_2d(s)
    outline = contour.outline
    if outline is None:
        th = np.zeros(s.shape) if theta is None else np.asarray(theta, dtype=float)
        return np.maximum(th[:, 0], th[:, 1]) <= alpha, th, np.zeros(s.shape), 0.0
    out = outline.check(contour, s, outline.window(contour.scale))
    th = out[:, :2]
    dist = out[:, 2:]
    limit = CONTACT_DISTANCE * contour.fit_tolerance
    if out.shape[0] == 1:  # the usual question, one pair
        return (np.array([judged(contour, alpha, *out[0].tolist())[0]]), th, dist,
                float(limit))
    holds = ((np.maximum(th[:, 0], th[:, 1]) <= alpha)
             & (np.maximum(dist[:, 0], dist[:, 1]) <= limit))
    return holds, th, dist, float(limit)


def judged(contour, alpha: float, theta1: float, theta2: float, distance1: float,
           distance2: float) -> tuple:
    """One pair's check on the input outline from its errors there and its contacts'
    distances (a row of :meth:`fcgrasp.geometry.outline.Outline.check`): whether it holds
    (NaN holds nowhere) and the limit on the distances."""
    limit = float(CONTACT_DISTANCE * contour.fit_tolerance)
    return (theta1 <= alpha and theta2 <= alpha and distance1 <= limit
            and distance2 <= limit), limit


@dataclass(frozen=True)
class PolygonGrasp:
    """The best grasp on a polygon with straight sides (:func:`polygon_grasp`).

    Attributes
    ----------
    points : ndarray of shape (2, 2)
        The contacts, on the polygon's edges or at its corners.
    normals : ndarray of shape (2, 2)
        Inward unit normals: an edge's own, or at a corner the normal of its arc nearest
        to the chord.
    theta : ndarray of shape (2,)
        Errors of eq. (5)-(6) by those normals (radians).
    corners : int
        How many of the two contacts are at a corner.
    n_corners : int
        The polygon's corners.
    """

    points: np.ndarray
    normals: np.ndarray
    theta: np.ndarray
    corners: int
    n_corners: int


def polygon_grasp(contour, *, alpha: float, min_opening: float,
                  max_opening: float = math.inf, tolerance: float = 0.0):
    """The exact best grasp of a contour's input when it is a polygon with straight sides.

    Every pair of elements of the polygon (edges, corners) is given its chord of least
    ``max theta`` (:func:`fcgrasp._kernels.polygon.best_polygon_grasp`: the middle of the
    parallel chords of that direction, within the openings); among the force-closure
    pairs the best ``max theta`` wins, and among those within ``tolerance * alpha`` of it
    (``tolerance`` in quality), fewer contacts at a corner (a side forgives a finger
    placed a little off), then the smaller opening.

    Parameters
    ----------
    contour : Contour
    alpha : float
        Friction-cone half-angle, radians.
    min_opening, max_opening : float
        Openings allowed.
    tolerance : float
        Qualities within this of the best tie.

    Returns
    -------
    PolygonGrasp or None
        None when the input is not such a polygon, when the fit follows it within the
        input check's limit (:data:`CONTACT_DISTANCE` fit tolerances: the grasps of the
        fit hold there; a pixel staircase is such a polygon, its corners are the
        pixels' and not the object's), or when it has no force-closure pair.
    """
    outline = contour.outline
    corners = None if outline is None else outline.corners()
    if corners is None or contour.fit_max <= CONTACT_DISTANCE * contour.fit_tolerance:
        return None  # not such a polygon, or one whose corners the fit follows
    row = best_polygon_grasp(corners, float(min_opening), float(max_opening), float(alpha),
                             float(tolerance * alpha))
    if row[0] != row[0]:
        return None
    normals = np.column_stack([np.cos(row[6:8]), np.sin(row[6:8])])
    return PolygonGrasp(row[2:6].reshape(2, 2).copy(), normals, row[:2].copy(), int(row[8]),
                        int(corners.shape[0]))
