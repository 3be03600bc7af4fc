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

A contour without an outline (an exact shape) is its own input. Conventions:
``docs/conventions.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["InputCheck", "check_on_input", "checked", "judged", "CONTACT_DISTANCE"]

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
