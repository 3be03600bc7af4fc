"""Keeping the arm-hand out of the object: a repulsive term above the reaching law.

Each capsule ``k`` (:mod:`~fcgrasp.manipulator.clearance`) has a clearance
``d_k`` from the object and a gradient ``G_k = d d_k / d q``. Near the object
(``d_k < activation``) each is a constraint of the Lyapunov family of the
reaching law,

    V_c = 1/2 sum_k max(0, d_safe - d_k)**2,

kept by the velocity damper ``d_k_dot >= -gamma (d_k - d_safe)``: outside
``d_safe`` a capsule may approach the object no faster than exponentially
(so it never reaches ``d_safe`` in continuous time), inside it is pushed out
at ``gamma (d_safe - d_k)``, which makes ``V_c_dot <= -2 gamma V_c``.

Priority, as eq. (20) orders the constraints above the grasp quality: the
reaching law's ``q_dot`` (eq. (27)-(28), the tracking term) is kept where it
satisfies every damper, and otherwise changed by the least joint speed that
does -- ``q_dot = q_task + G_A^T (G_A G_A^T + eps I)^-1 (r_A - G_A q_task)``
over the active set ``A`` of violated dampers (added one round at a time, the
way eq. (12)'s switch turns a constraint on), ``r_k = -gamma (d_k - d_safe)``
(less the rate at which a moving object itself closes in on capsule ``k``).
The tracking term acts in what the active constraints leave free.

Below the tracking term, the arm-hand's redundancy (``nq`` joints for the
four fingertip coordinates) is used to keep the links away before a damper
has to act (:func:`null_space_clearance`): the gradient ascent of the
clearances within ``2 activation``, projected onto the null space of the
stacked fingertip Jacobian ``J = [J1; J2]`` (``N = I - J^+ J``), so that it
moves no fingertip (``J N = 0``) and leaves ``V_s_dot`` of eq. (25)-(26) as it
is. A finger whose distal link leans over the surface near its contact is so
turned away from it while the fingertip stays on its reference.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import checks

__all__ = ["Avoidance", "damped_velocity", "null_space_clearance"]


@dataclass(frozen=True)
class Avoidance:
    """How far the arm-hand keeps from the object, and how it approaches a contact.

    Parameters
    ----------
    clearance : float
        The pre-contact distance: each fingertip first comes to the point
        ``clearance`` outside its contact along the normal, then closes along
        the inward normal (object units).
    safe : float
        ``d_safe`` of the damper (object units); default ``clearance / 4``.
    activation : float
        Capsules nearer than this are constrained; default ``clearance``.
    gain : float
        ``gamma`` of the damper, 1/s.
    approach_time : float
        Seconds the closing along the normal takes (``clearance`` at constant speed).
    null_gain : float
        Rate (1/s) of the clearance ascent in the fingertips' null space
        (:func:`null_space_clearance`); 0 turns it off.
    """

    clearance: float
    safe: float | None = None
    activation: float | None = None
    gain: float = 5.0
    approach_time: float = 0.25
    null_gain: float = 2.0

    def __post_init__(self):
        c = checks.positive(self.clearance, "clearance")
        object.__setattr__(self, "clearance", c)
        safe = 0.25 * c if self.safe is None else checks.positive(self.safe, "safe")
        act = c if self.activation is None else checks.positive(self.activation, "activation")
        if safe >= act:
            raise ValueError(f"safe: {safe:g} must be below the activation distance {act:g}")
        object.__setattr__(self, "safe", safe)
        object.__setattr__(self, "activation", act)
        checks.positive(self.gain, "gain")
        checks.positive(self.approach_time, "approach_time")
        checks.non_negative(self.null_gain, "null_gain")

    @property
    def approach_speed(self) -> float:
        """float: speed of the closing along the normal (units/s)."""
        return self.clearance / self.approach_time


def damped_velocity(q_task, gradients, distance, *, safe: float, activation: float,
                    gain: float, eps: float, free=None, drift=None):
    """The least change of ``q_task`` that satisfies every active damper (module docstring).

    Parameters
    ----------
    q_task : ndarray of shape (nq,)
        The reaching law's joint velocity.
    gradients : ndarray of shape (C, nq)
        ``G_k``.
    distance : ndarray of shape (C,)
        ``d_k``.
    safe, activation, gain : float
        ``d_safe``, the activation distance, ``gamma``.
    eps : float
        Damping of ``G_A G_A^T`` (squared length).
    free : ndarray of bool, shape (nq,), optional
        Joints that may move (the others are at a limit).
    drift : ndarray of shape (C,), optional
        ``d_k_dot`` the object's own motion causes (a moving object; 0 for a static
        one): the damper is on the whole rate, ``G_k q_dot + drift_k >= -gamma (d_k -
        d_safe)``, so an object coming at a capsule is met, not only a capsule
        moving at it.

    Returns
    -------
    q_dot : ndarray of shape (nq,)
    active : ndarray of bool, shape (C,)
        The dampers that changed ``q_task``.
    """
    g = np.asarray(gradients, dtype=float)
    if free is not None:
        g = g * np.asarray(free, dtype=float)[None, :]
    d = np.asarray(distance, dtype=float)
    r = -gain * (d - safe)
    if drift is not None:
        r = r - np.asarray(drift, dtype=float)
    near = d < activation
    active = np.zeros(d.shape[0], dtype=bool)
    qdot = np.asarray(q_task, dtype=float)
    for _ in range(d.shape[0]):
        viol = near & ~active & (g @ qdot < r - 1e-12)
        if not viol.any():
            break
        active |= viol
        ga = g[active]
        lhs = ga @ ga.T + eps * np.eye(ga.shape[0])
        qdot = q_task + ga.T @ np.linalg.solve(lhs, r[active] - ga @ q_task)
    return qdot, active


def null_space_clearance(jacobian, gradients, distance, *, reach: float, gain: float,
                         scale: float, free=None, rcond: float = 1e-6):
    """Joint velocity raising the clearances near the object without moving the fingertips.

    ``q_dot_0 = gain sum_k w_k G_k^T / |G_k|**2`` with ``w_k = max(0, reach - d_k)``: each
    capsule alone would move away at ``d_k_dot = gain w_k`` (a descent direction of
    ``1/2 sum_k max(0, reach - d_k)**2`` in the metric that weighs capsule ``k`` by
    ``1 / |G_k|**2``), projected: ``N q_dot_0`` with ``N = I - J^+ J`` (module docstring).

    Parameters
    ----------
    jacobian : ndarray of shape (4, nq)
        The stacked fingertip Jacobian ``[J1; J2]``.
    gradients : ndarray of shape (C, nq)
        ``G_k`` of the capsules taken into account.
    distance : ndarray of shape (C,)
        Their clearances ``d_k``.
    reach : float
        Capsules nearer than this are pushed away.
    gain : float
        Rate, 1/s.
    scale : float
        The robot's length: ``|G_k|`` below ``1e-6 scale`` is a capsule the joints do not move.
    free : ndarray of bool, shape (nq,), optional
        Joints that may move (the others' columns are removed from ``J`` and ``G``).
    rcond : float
        Singular values of ``J`` below ``rcond`` times the largest are treated as zero.

    Returns
    -------
    ndarray of shape (nq,)
        With ``J @ q_dot = 0`` (to rounding).
    """
    jac = np.asarray(jacobian, dtype=float)
    g = np.asarray(gradients, dtype=float)
    if free is not None:
        mask = np.asarray(free, dtype=float)[None, :]
        jac, g = jac * mask, g * mask
    w = np.maximum(0.0, reach - np.asarray(distance, dtype=float))
    norm2 = np.sum(g * g, axis=1)
    w = np.where(norm2 > (1e-6 * scale) ** 2, w / np.where(norm2 > 0, norm2, 1.0), 0.0)
    q0 = gain * (w @ g)
    if not np.any(q0):
        return q0
    u, sv, vt = np.linalg.svd(jac, full_matrices=True)
    rank = int(np.sum(sv > rcond * sv[0])) if sv.size and sv[0] > 0 else 0
    rows = vt[rank:]  # an orthonormal basis of the null space of J
    out = rows.T @ (rows @ q0)
    if free is not None:
        out = out * np.asarray(free, dtype=float)
    return out
