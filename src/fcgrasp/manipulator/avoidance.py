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
way eq. (12)'s switch turns a constraint on), ``r_k = -gamma (d_k - d_safe)``.
The tracking term acts in what the active constraints leave free.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import checks

__all__ = ["Avoidance", "damped_velocity"]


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
    """

    clearance: float
    safe: float | None = None
    activation: float | None = None
    gain: float = 5.0
    approach_time: float = 0.25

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

    @property
    def approach_speed(self) -> float:
        """float: speed of the closing along the normal (units/s)."""
        return self.clearance / self.approach_time


def damped_velocity(q_task, gradients, distance, *, safe: float, activation: float,
                    gain: float, eps: float, free=None):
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
