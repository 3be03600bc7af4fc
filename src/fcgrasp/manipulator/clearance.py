"""Capsules of an arm-hand posture and their clearance from the object.

Every link of the arm, the palm (the segment between the finger attachments)
and every finger link is a *capsule*: a segment with the robot's
``link_radius``. The fingertips are disks of ``fingertip_radius`` centred on
the kinematic tips; the distal finger link's capsule stops where the tip's
disk begins (``fingertip_radius`` before the tip), since the tip is what
touches the object. The object is a closed polygon (a dense sampling of the
contour, counter-clockwise, ``docs/conventions.md``).

The clearance of a capsule is its segment's distance from the polygon minus
its radius, *signed*: a segment that crosses the boundary or lies inside has
distance ``-depth`` (``depth`` the farthest inside of its end points from the
boundary, 0 for a crossing segment with both ends outside), so that ``<= 0``
means the capsule enters the object.

Pure functions of plain arrays; ``ArmHand`` postures through
:func:`capsules`.
"""

from __future__ import annotations

import numpy as np

from .._kernels.capsule import segments_polygon
from . import kinematics as kin

__all__ = ["capsules", "segment_polygon_distance", "clearances", "distance_gradients"]


def segment_polygon_distance(a, b, poly):
    """Signed distance of segments from a closed polygon, with the closest points.

    Parameters
    ----------
    a, b : ndarray of shape (S, 2)
        Segment end points.
    poly : ndarray of shape (E, 2)
        Closed polygon, no repeated end point.

    Returns
    -------
    distance : ndarray of shape (S,)
        Positive outside; ``-depth`` for a segment meeting the polygon (module docstring).
    on_segment : ndarray of shape (S, 2)
        The segment's point closest to the boundary.
    on_polygon : ndarray of shape (S, 2)
        The boundary's point closest to the segment.
    """
    return segments_polygon(np.ascontiguousarray(a, dtype=float),
                            np.ascontiguousarray(b, dtype=float),
                            np.ascontiguousarray(poly, dtype=float))


def capsules(robot, q):
    """The capsules of a posture: names, segments, radii and the joints that move each.

    Parameters
    ----------
    robot : ArmHand
    q : ndarray of shape (nq,)

    Returns
    -------
    names : list of str
        ``arm1 .. armN``, ``palm``, ``finger1.1 ..``, ``finger2.1 ..``,
        ``fingertip1``, ``fingertip2`` (the disks: zero-length segments).
    a, b : ndarray of shape (C, 2)
        Segment ends.
    radius : ndarray of shape (C,)
    pivots : list of list of (int, ndarray of shape (2,))
        The joints (index into ``q``) that move each capsule, with their pivots.
    """
    arm, fingers, _ = kin.link_points(q, *robot._args())
    n = robot.n_arm
    rl, rt = robot.link_radius, robot.fingertip_radius
    names, a, b, radius, piv = [], [], [], [], []
    arm_piv = [(j, arm[j]) for j in range(n)]
    for k in range(n):
        names.append(f"arm{k + 1}")
        a.append(arm[k])
        b.append(arm[k + 1])
        radius.append(rl)
        piv.append(arm_piv[:k + 1])
    names.append("palm")
    a.append(fingers[0][0])
    b.append(fingers[1][0])
    radius.append(rl)
    piv.append(arm_piv)
    start = n
    tip_piv = []
    for i, f in enumerate(fingers):
        m = f.shape[0] - 1
        fp = arm_piv + [(start + k, f[k]) for k in range(m)]
        for k in range(m):
            end = f[k + 1]
            if k == m - 1:  # the distal link stops where the fingertip's disk begins
                d = f[k + 1] - f[k]
                length = float(np.hypot(d[0], d[1]))
                end = f[k] + d * max(0.0, 1.0 - rt / length) if length > 0 else f[k]
            names.append(f"finger{i + 1}.{k + 1}")
            a.append(f[k])
            b.append(end)
            radius.append(rl)
            piv.append(fp[:n + k + 1])
        tip_piv.append(fp)
        start += m
    for i, f in enumerate(fingers):
        names.append(f"fingertip{i + 1}")
        a.append(f[-1])
        b.append(f[-1])
        radius.append(rt)
        piv.append(tip_piv[i])
    return names, np.array(a), np.array(b), np.array(radius), piv


def clearances(robot, q, poly):
    """Clearance of every capsule at ``q``: signed distance minus radius.

    Returns
    -------
    names : list of str
    clearance : ndarray of shape (C,)
    on_segment, on_polygon : ndarray of shape (C, 2)
    pivots : list
        As :func:`capsules`.
    """
    names, a, b, radius, piv = capsules(robot, q)
    d, cs, cp = segment_polygon_distance(a, b, poly)
    return names, d - radius, cs, cp, piv


def distance_gradients(on_segment, on_polygon, pivots, nq):
    """``G[k] = d d_k / d q``: the rate of each capsule's distance per joint speed.

    With ``u_k`` the unit vector from the boundary's closest point to the
    segment's, ``d_dot = u_k . J_c q_dot`` where ``J_c`` is the Jacobian of the
    segment's closest point (a point fixed on its link): for a revolute joint
    ``j`` moving it, the column ``z x (c - c_j)``.

    Returns
    -------
    ndarray of shape (C, nq)
    """
    out = np.zeros((on_segment.shape[0], nq))
    diff = on_segment - on_polygon
    norm = np.linalg.norm(diff, axis=1)
    u = np.where(norm[:, None] > 0, diff / np.where(norm > 0, norm, 1.0)[:, None], 0.0)
    for k, plist in enumerate(pivots):
        c = on_segment[k]
        for j, p in plist:
            r = c - p
            out[k, j] = u[k, 0] * -r[1] + u[k, 1] * r[0]
    return out
