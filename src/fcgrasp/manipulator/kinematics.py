"""Kinematics of a planar arm-hand: forward kinematics and the fingertip Jacobians of eq. (22).

The manipulator is a kinematic tree of revolute joints: an arm of ``n`` links
from a base pose ``(x, y, angle)`` ends at the wrist, which carries a palm;
two fingers of ``m1`` and ``m2`` links are attached to the palm at fixed
offsets. The joint vector is ``q = [q_arm (n), q_finger1 (m1), q_finger2 (m2)]``
(the paper's ``q = [q_arm^T, q_finger1^T, q_finger2^T]^T``), radians.

Angles are absolute along each chain: arm link ``k`` points along
``base_angle + q_1 + ... + q_k``; the palm frame is that of the last arm link
(``x`` along it, ``y`` to its left); finger ``i``'s link ``k`` points along the
palm angle plus ``q_fi,1 + ... + q_fi,k``, so that a finger with zero joint
angles points straight on along the arm.

These are pure functions of plain arrays, batch-first: ``q`` is ``(nq,)`` or
``(..., nq)`` and every result leads with the same batch shape
(``docs/conventions.md``). :class:`fcgrasp.manipulator.ArmHand` is the thin
object over them.
"""

from __future__ import annotations

import numpy as np

__all__ = ["link_points", "fingertips", "fingertip_jacobians", "stacked_jacobian", "widest_opening"]


def _unit(phi: np.ndarray) -> np.ndarray:
    return np.stack([np.cos(phi), np.sin(phi)], axis=-1)


def _check_q(q, nq: int) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.ndim < 1 or q.shape[-1] != nq:
        raise ValueError(f"q: wrong shape {q.shape}, expected ({nq},) or (..., {nq})")
    return q


def link_points(q, arm_lengths, finger_lengths, palm_offsets, base):
    """Joint and tip positions of the arm and of both fingers.

    Parameters
    ----------
    q : ndarray of shape (..., nq)
        Joint angles ``[q_arm, q_finger1, q_finger2]``, radians.
    arm_lengths : ndarray of shape (n,)
    finger_lengths : tuple of two ndarrays of shapes (m1,), (m2,)
    palm_offsets : ndarray of shape (2, 2)
        Where finger ``i`` is attached, in the palm frame (rows).
    base : ndarray of shape (3,)
        Base pose ``(x, y, angle)``.

    Returns
    -------
    arm : ndarray of shape (..., n + 1, 2)
        The base, the arm's joints and the wrist (its last row).
    fingers : tuple of two ndarrays of shapes (..., m1 + 1, 2), (..., m2 + 1, 2)
        Each finger from its attachment to its tip (last row).
    angles : tuple of three ndarrays of shapes (..., n), (..., m1), (..., m2)
        Absolute link angles of the arm and of the fingers.
    """
    arm_lengths = np.asarray(arm_lengths, dtype=float)
    n = arm_lengths.shape[0]
    m1, m2 = (len(f) for f in finger_lengths)
    q = _check_q(q, n + m1 + m2)
    phi = base[2] + np.cumsum(q[..., :n], axis=-1)
    steps = arm_lengths[:, None] * _unit(phi)
    origin = np.broadcast_to(np.asarray(base[:2], dtype=float), q.shape[:-1] + (1, 2))
    arm = np.concatenate([origin, origin + np.cumsum(steps, axis=-2)], axis=-2)
    wrist = arm[..., -1, :]
    palm = phi[..., -1]
    c, s = np.cos(palm)[..., None], np.sin(palm)[..., None]
    fingers, angles = [], [phi]
    start = n
    for i, lengths in enumerate(finger_lengths):
        lengths = np.asarray(lengths, dtype=float)
        off = palm_offsets[i]
        root = wrist + np.concatenate([c * off[0] - s * off[1], s * off[0] + c * off[1]], axis=-1)
        psi = palm[..., None] + np.cumsum(q[..., start:start + lengths.shape[0]], axis=-1)
        start += lengths.shape[0]
        chain = root[..., None, :] + np.cumsum(lengths[:, None] * _unit(psi), axis=-2)
        fingers.append(np.concatenate([root[..., None, :], chain], axis=-2))
        angles.append(psi)
    return arm, tuple(fingers), tuple(angles)


def fingertips(q, arm_lengths, finger_lengths, palm_offsets, base) -> np.ndarray:
    """Fingertip positions ``f1, f2``.

    Parameters
    ----------
    q, arm_lengths, finger_lengths, palm_offsets, base
        As in :func:`link_points`.

    Returns
    -------
    ndarray of shape (..., 2, 2)
        ``f1`` and ``f2`` (rows), in the base's world frame.
    """
    _, fingers, _ = link_points(q, arm_lengths, finger_lengths, palm_offsets, base)
    return np.stack([fingers[0][..., -1, :], fingers[1][..., -1, :]], axis=-2)


def fingertip_jacobians(q, arm_lengths, finger_lengths, palm_offsets, base) -> np.ndarray:
    """The fingertip Jacobians ``J1, J2`` of eq. (22): ``f_i_dot = J_i q_dot``.

    Parameters
    ----------
    q, arm_lengths, finger_lengths, palm_offsets, base
        As in :func:`link_points`.

    Returns
    -------
    ndarray of shape (..., 2, 2, nq)
        ``J[..., i, :, :]`` is ``J_{i+1}`` (2 x nq).

    Notes
    -----
    For a revolute joint ``j`` on the chain of fingertip ``i`` with its pivot
    at ``c_j``, the column is ``z x (f_i - c_j) = (-(f_iy - c_jy), f_ix - c_jx)``;
    it is zero for the joints of the other finger. The arm's joints move both
    fingertips, which couples ``J1`` and ``J2``.
    """
    arm, fingers, _ = link_points(q, arm_lengths, finger_lengths, palm_offsets, base)
    n = arm.shape[-2] - 1
    m = [f.shape[-2] - 1 for f in fingers]
    nq = n + m[0] + m[1]
    out = np.zeros(arm.shape[:-2] + (2, 2, nq))
    starts = (n, n + m[0])
    for i, finger in enumerate(fingers):
        tip = finger[..., -1, :]
        pivots = np.concatenate([arm[..., :-1, :], finger[..., :-1, :]], axis=-2)
        r = tip[..., None, :] - pivots  # (..., n + m_i, 2)
        cols = np.stack([-r[..., 1], r[..., 0]], axis=-2)  # (..., 2, n + m_i)
        out[..., i, :, :n] = cols[..., :n]
        out[..., i, :, starts[i]:starts[i] + m[i]] = cols[..., n:]
    return out


def stacked_jacobian(q, arm_lengths, finger_lengths, palm_offsets, base) -> np.ndarray:
    """``J = [J1; J2]``, the Jacobian of the stacked fingertips ``(f1, f2)``.

    Returns
    -------
    ndarray of shape (..., 4, nq)
    """
    jac = fingertip_jacobians(q, arm_lengths, finger_lengths, palm_offsets, base)
    return jac.reshape(jac.shape[:-3] + (4, jac.shape[-1]))


def _tips_in_palm(q, lengths, offset):
    """Fingertip positions in the palm frame for joint angles ``q (..., m)``."""
    psi = np.cumsum(q, axis=-1)
    return offset + np.sum(np.asarray(lengths)[:, None] * _unit(psi), axis=-2)


def _grid(limits, per_joint):
    lo = np.maximum(limits[:, 0], -np.pi)
    hi = np.minimum(limits[:, 1], np.pi)
    axes = [np.linspace(a, b, per_joint) for a, b in zip(lo, hi)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(axes))


def widest_opening(finger_lengths, palm_offsets, finger_limits, *, samples: int = 1500):
    """The widest the hand opens: ``max |f1 - f2|`` over the finger joints within their limits.

    The arm does not move the fingertips apart (both hang from the palm), so this is a
    question in the palm frame. A grid of each finger's joints (about ``samples`` postures
    a finger) gives the start, a pattern search on all finger joints (steps halved down to
    ``1e-9`` rad, clipped to the limits) the maximum.

    Parameters
    ----------
    finger_lengths : tuple of two ndarrays of shapes (m1,), (m2,)
    palm_offsets : ndarray of shape (2, 2)
    finger_limits : tuple of two ndarrays of shapes (m1, 2), (m2, 2)
        ``[low, high]`` per finger joint, radians (infinite bounds allowed).

    Returns
    -------
    opening : float
        The largest fingertip distance.
    q : ndarray of shape (m1 + m2,)
        Finger joint angles where it is reached.
    """
    sets, grids = [], []
    for i in range(2):
        lim = np.asarray(finger_limits[i], dtype=float)
        per = max(3, int(samples ** (1.0 / lim.shape[0])))
        g = _grid(lim, per)
        grids.append(g)
        sets.append(_tips_in_palm(g, finger_lengths[i], palm_offsets[i]))
    d = np.linalg.norm(sets[0][:, None, :] - sets[1][None, :, :], axis=-1)
    i, j = np.unravel_index(int(np.argmax(d)), d.shape)
    m1 = grids[0].shape[1]
    q = np.concatenate([grids[0][i], grids[1][j]])
    lim = np.vstack([finger_limits[0], finger_limits[1]])

    def opening(x):
        return float(np.linalg.norm(_tips_in_palm(x[:m1], finger_lengths[0], palm_offsets[0])
                                    - _tips_in_palm(x[m1:], finger_lengths[1],
                                                    palm_offsets[1])))

    best = opening(q)
    step = 2.0 * np.pi / 8.0
    while step > 1e-9:
        moved = False
        for k in range(q.shape[0]):
            for sgn in (1.0, -1.0):
                x = q.copy()
                x[k] = np.clip(x[k] + sgn * step, lim[k, 0], lim[k, 1])
                v = opening(x)
                if v > best:
                    q, best, moved = x, v, True
        if not moved:
            step *= 0.5
    return best, q
