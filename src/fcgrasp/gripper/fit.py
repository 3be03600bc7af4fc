"""What a gripper can execute on a contour, and what it takes to hold the object.

For a contact pair ``(p1, p2)`` each finger closes along the chord: finger 1
moves along ``c = (p2 - p1) / |p2 - p1|`` onto ``p1``, finger 2 along ``-c``
onto ``p2``. The object is known by samples of its boundary (the input
outline, or the exact contour), ``tol`` the distance below which two surfaces
count as touching (the input's contact tolerance).

* **Pad fit** (parallel jaw): the pad is a segment ``jaw`` wide across ``c``.
  Before closing it stands ``clearance`` outside where it lands and the jaw's
  body extends ``jaw_depth`` behind it: nothing else of the object may lie in
  that strip (by more than ``tol``), or the jaw lands on it or closes on it
  first -- a pad does not bridge a notch, and does not reach between two parts
  of the object closer than its own body. It lands on the contact itself
  (nothing stands proud of it), on its own face tilted by less than the
  friction angle beside it, or -- on a concave wall, the inside of a hole --
  by its two edges either side of it (a **V-contact**): a flat pad ``W`` wide
  against a wall of radius ``R`` stands ``R - sqrt(R^2 - W^2/4)`` short of the
  contact, touching at its edges, where the wall's normals are turned
  ``+-asin(W / 2R)`` away from the chord. Each edge's force may lie anywhere in
  its friction cone; the pad holds as the nominal contact does when the two
  can push along the chord with no moment about it
  (:func:`~fcgrasp._kernels.pads.two_point_push`): their normal forces alone
  do on a symmetric V, whatever the wall's turn, and the V centres the pad.
  The two edges must touch level with each other (within ``tol``), on the
  contact's own face (within one pad width of it along the boundary), each on
  a wall turned away from the contact by more than the outline resolves
  (``sin > tol / (W / 2)``): the flat lips of a notch narrower than the pad
  are not a V, and the pad does not bridge it.
* **Fingertip fit**: the fingertip is a disk of radius ``r`` touching ``p``
  from outside (centre ``p - r n``, ``n`` the inward normal), swept in from
  ``clearance`` outside: no boundary point may lie inside the swept disk (by
  more than ``tol``). This is contact with the object closed by a disk of
  radius ``r``: a crevice narrower than the fingertip is never a contact.
* **Contact length**: the extent, across the closing direction, of the
  boundary within ``tol`` of the pad's face (the fingertip's circle): the
  patch that bears the load.
* **Lift force** (:func:`lift_force`): the grip force that holds the object
  against its weight, in units of that weight, when it is lifted off the
  table (gravity along the view): both contacts bear half the weight by
  friction, and the pads' friction torque about the grasp axis balances the
  weight's torque about it, ``m g d`` with ``d`` the distance of the centroid
  from the axis. With a pad's friction limit as the ellipse
  ``(f / mu' N)^2 + (tau / (mu' N l / 4))^2 <= 1`` (a uniform line contact of
  length ``l``) and the in-plane friction the squeeze leaves,
  ``mu' = sqrt(mu^2 cos^2 theta - sin^2 theta)`` at the worse contact angle
  ``theta``::

      N / (m g) = sqrt(1/4 + (4 d / (l1 + l2))^2) / mu'

  It is 1 / (2 mu) for a grasp through the centroid with the chord along
  both normals, and grows without bound as the chord approaches the edge of
  a friction cone or as the centroid leaves an axis held at short contacts.
  It is invariant under similarity transforms of the object.

Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import numpy as np

from .model import PARALLEL_JAW

__all__ = ["PAD_CONTACTS", "boundary_samples", "pad_fit", "fingertip_fit", "finger_fit",
           "squeeze_stable", "lift_force", "axis_distance"]

#: How a pad meets its contact (:func:`pad_fit`'s ``how``), where it fits.
PAD_CONTACTS = ("flat", "tilted", "v")

#: At most this many boundary samples (a dense input is used as it is).
MAX_SAMPLES = 20000


def boundary_samples(points: np.ndarray, spacing: float) -> np.ndarray:
    """A closed polygon's vertices, with edges longer than ``spacing`` subdivided.

    Parameters
    ----------
    points : ndarray of shape (N, 2)
        Closed polygon, no repeated end point.
    spacing : float
        Largest distance between consecutive samples (raised if it would give
        more than :data:`MAX_SAMPLES`).

    Returns
    -------
    ndarray of shape (M, 2)
    """
    pts = np.asarray(points, dtype=float)
    edges = np.roll(pts, -1, axis=0) - pts
    seg = np.hypot(edges[:, 0], edges[:, 1])
    spacing = max(float(spacing), float(seg.sum()) / MAX_SAMPLES)
    k = np.maximum(1, np.ceil(seg / spacing).astype(int))
    if k.max() == 1:
        return pts
    idx = np.repeat(np.arange(pts.shape[0]), k)
    t = np.arange(idx.size) - np.repeat(np.cumsum(k) - k, k)
    return pts[idx] + edges[idx] * (t / k[idx])[:, None]


def _frames(points: np.ndarray, internal: bool = False):
    """Contacts ``(2B, 2)`` and their closing directions ``(2B, 2)`` of pairs ``(B, 2, 2)``:
    towards the other contact, or away from it for fingers opening outward (``internal``)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2, 2)
    d = p[:, 1] - p[:, 0] if not internal else p[:, 0] - p[:, 1]
    c = d / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-300)[:, None]
    return p.reshape(-1, 2), np.stack([c, -c], axis=1).reshape(-1, 2)


def _tree(samples):
    from scipy.spatial import cKDTree

    return cKDTree(samples)


def _near(tree, centres, radius):
    """Pairs ``(contact, sample)`` with the sample within ``radius`` of the contact's centre.

    Returns
    -------
    k, m : ndarray of int
        Contact and sample indices of every near pair, grouped by contact.
    """
    lists = tree.query_ball_point(centres, r=radius)
    counts = np.fromiter((len(x) for x in lists), dtype=np.int64, count=len(lists))
    m = np.fromiter((i for x in lists for i in x), dtype=np.int64, count=int(counts.sum()))
    return np.repeat(np.arange(len(lists)), counts), m


def _group_max(values, k, n, empty=0.0):
    out = np.full(n, empty)
    np.maximum.at(out, k, values)
    return out


def _extent(across, patch, k, n):
    """Extent of ``across`` over the patch samples of each contact (the contact itself at 0)."""
    lo = np.zeros(n)
    hi = np.zeros(n)
    np.minimum.at(lo, k[patch], across[patch])
    np.maximum.at(hi, k[patch], across[patch])
    return hi - lo


def pad_fit(samples, points, *, jaw: float, clearance: float, jaw_depth: float, tol: float,
            alpha: float | None = None, internal: bool = False):
    """Whether flat pads fit at contact pairs, their contact lengths, and how they meet them.

    A pad fits when nothing of the object stands proud of its contact inside
    the jaw's strip by more than ``tol``; or, with ``alpha``, when what it
    touches first is on the same face (within one pad width of the contact
    along the boundary) and the face from the contact to it is tilted against
    the pad by less than the friction angle: the pad then closes on it a
    little beside the contact and the grasp holds there; or, with ``alpha``,
    when it meets a concave wall by its two edges (a V-contact, module
    docstring). In the last two the jaw's body reaches ``clearance + jaw_depth``
    behind where the pad lands. The rims of a notch deeper than ``tan(alpha)``
    times its half-width, and another part of the object, do not pass.

    Parameters
    ----------
    samples : ndarray of shape (M, 2)
        The object's boundary, in order (:func:`boundary_samples`).
    points : ndarray of shape (B, 2, 2)
        Contact pairs.
    jaw, clearance, jaw_depth : float
        The gripper (:class:`~fcgrasp.gripper.Gripper`).
    tol : float
        Contact tolerance.
    alpha : float, optional
        Friction-cone half-angle, radians.
    internal : bool
        The fingers open outward against the walls of a hole (an internal grasp):
        each jaw's body lies on the side of the other contact.

    Returns
    -------
    fits : ndarray of bool, shape (B, 2)
    protrusion : ndarray of shape (B, 2)
        How far the object stands proud of the contact inside the jaw's strip
        (0 when nothing does); where the pad fits, how far short of the contact
        it lands.
    length : ndarray of shape (B, 2)
        Contact length (of a V-contact: the extent across the pad of what it
        touches, its two edges).
    how : ndarray of str, shape (B, 2)
        :data:`PAD_CONTACTS`, ``"flat"``, ``"tilted"``, ``"v"``
        (it fits), ``"proud"`` (its own face stands proud of it) or ``"blocked"``
        (another part of the object is in the jaw's way).
    """
    from .._kernels.pads import pad_strips

    p, c = _frames(points, internal)
    samples = np.ascontiguousarray(samples, dtype=float)
    spacing = float(np.hypot(*np.diff(np.vstack([samples, samples[:1]]), axis=0).T).mean())
    fits, protrusion, length, how = pad_strips(samples, np.ascontiguousarray(p),
                                               np.ascontiguousarray(c), 0.5 * float(jaw),
                                               float(clearance) + float(jaw_depth), float(tol),
                                               -1.0 if alpha is None else float(alpha),
                                               spacing, float(jaw))
    shape = np.shape(points)[:-2] + (2,)
    # kernel codes FLAT 0, TILTED 1, V_CONTACT 2, PROUD -1, BLOCKED -2
    names = np.array(PAD_CONTACTS + ("blocked", "proud"))
    return (fits.reshape(shape), protrusion.reshape(shape), length.reshape(shape),
            names[how].reshape(shape))


def fingertip_fit(samples, points, normals, *, radius: float, clearance: float, tol: float,
                  internal: bool = False):
    """Whether round fingertips fit at contact pairs, and their contact lengths.

    Parameters
    ----------
    samples : ndarray of shape (M, 2)
    points, normals : ndarray of shape (B, 2, 2)
        Contact pairs and their unit normals into the material.
    radius, clearance : float
    tol : float
    internal : bool
        The fingers open outward against the walls of a hole (:func:`pad_fit`).

    Returns
    -------
    fits : ndarray of bool, shape (B, 2)
    penetration : ndarray of shape (B, 2)
        Deepest boundary point inside the swept fingertip (0 when none is).
    length : ndarray of shape (B, 2)
    """
    p, c = _frames(points, internal)
    n_c = p.shape[0]
    nrm = np.asarray(normals, dtype=float).reshape(-1, 2)
    centre = p - radius * nrm
    start = centre - clearance * c
    k, m = _near(_tree(samples), 0.5 * (centre + start), radius + 0.5 * clearance + tol)
    x = samples[m]
    seg = (centre - start)[k]
    if clearance > 0:
        u = np.clip(np.einsum("ij,ij->i", x - start[k], seg) / clearance ** 2, 0.0, 1.0)
        nearest = start[k] + u[:, None] * seg
    else:
        nearest = centre[k]
    dist = np.hypot(*(x - nearest).T)
    penetration = _group_max(radius - dist, k, n_c).clip(min=0.0)
    rel = x - centre[k]
    gap = np.hypot(rel[:, 0], rel[:, 1]) - radius
    across = rel[:, 1] * nrm[k, 0] - rel[:, 0] * nrm[k, 1]
    length = _extent(across, np.abs(gap) <= tol, k, n_c)
    shape = np.shape(points)[:-2] + (2,)
    return ((penetration <= tol).reshape(shape), penetration.reshape(shape),
            length.reshape(shape))


def finger_fit(gripper, samples, points, normals, *, tol: float, alpha: float | None = None,
               internal: bool = False):
    """:func:`pad_fit` (without how the pads meet their contacts) or :func:`fingertip_fit`,
    by the gripper's kind: ``(fits, protrusion or penetration, length)``."""
    if gripper.kind == PARALLEL_JAW:
        return pad_fit(samples, points, jaw=gripper.jaw, clearance=gripper.clearance,
                       jaw_depth=gripper.jaw_depth, tol=tol, alpha=alpha, internal=internal)[:3]
    return fingertip_fit(samples, points, normals, radius=gripper.finger_radius,
                         clearance=gripper.clearance, tol=tol, internal=internal)


def squeeze_stable(curvature, opening) -> np.ndarray:
    """Whether squeezing the pair is stable against the object turning in the fingers.

    Two fingers squeezing a convex object along a chord that is normal at both
    contacts hold it at a critical point of its width in the closing
    direction, ``w(phi)``; ``w'' + w = rho1 + rho2`` (``rho_i = 1 / kappa_i``,
    the radii of curvature at the contacts; round fingertips add their radius
    to both sides). The pose is a local *minimum* of the width -- a small turn
    of the object widens the jaws' opening, and squeezing turns it back --
    iff ``rho1 + rho2 > w``; at a maximum (an ellipse held by the ends of its
    major axis, a pen by its ends) any error turns the object in the closing
    jaws towards a minimum (Goldberg 1993, the squeeze function of a part).

    Parameters
    ----------
    curvature : array_like of shape (B, 2)
        Signed curvature at the contacts (``> 0`` convex; flat or concave is
        ``rho = inf``).
    opening : array_like of shape (B,)

    Returns
    -------
    ndarray of bool, shape (B,)
    """
    k = np.asarray(curvature, dtype=float)
    with np.errstate(divide="ignore"):
        rho = np.where(k > 0, 1.0 / np.where(k > 0, k, 1.0), np.inf)
    return rho.sum(axis=-1) > np.asarray(opening, dtype=float)


def axis_distance(points, centroid) -> np.ndarray:
    """Distance of ``centroid (2,)`` from the grasp axes (lines ``p1 p2``) of pairs ``(B, 2, 2)``."""
    p = np.asarray(points, dtype=float).reshape(-1, 2, 2)
    d = p[:, 1] - p[:, 0]
    q = np.asarray(centroid, dtype=float) - p[:, 0]
    out = np.abs(d[:, 0] * q[:, 1] - d[:, 1] * q[:, 0]) / np.maximum(np.hypot(d[:, 0], d[:, 1]),
                                                                  1e-300)
    return out.reshape(np.shape(points)[:-2])


def lift_force(distance, length, theta_max, mu: float):
    """Grip force that lifts the object, per unit of its weight (module docstring).

    Parameters
    ----------
    distance : array_like of shape (B,)
        The centroid's distance from the grasp axis (:func:`axis_distance`).
    length : array_like of shape (B, 2)
        Contact lengths of the two contacts.
    theta_max : array_like of shape (B,)
        The worse angle between the chord and a contact's normal, radians.
    mu : float

    Returns
    -------
    ndarray of shape (B,)
        ``inf`` where the chord leaves a friction cone.
    """
    theta = np.asarray(theta_max, dtype=float)
    budget2 = (mu * np.cos(theta)) ** 2 - np.sin(theta) ** 2
    total = np.asarray(length, dtype=float).sum(axis=-1)
    torque = np.where(total > 0, 4.0 * np.asarray(distance, dtype=float) / np.where(
        total > 0, total, 1.0), np.where(np.asarray(distance) > 0, np.inf, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.sqrt(0.25 + torque ** 2) / np.sqrt(np.where(budget2 > 0, budget2, 0.0))
    return np.where(budget2 > 0, out, np.inf)
