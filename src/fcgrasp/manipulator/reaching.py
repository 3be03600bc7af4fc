"""The reaching law of eq. (23)-(28): the fingertips pursue the contact points.

With the fingertip errors ``e_i = f_i - p_i*`` (eq. (23)) and
``V_s = (|e1|**2 + |e2|**2) / 2`` (eq. (24)), the paper's law (27)-(28) is

    q_dot = -lambda A^T + A^T B / (A A^T),
    A = e1^T J1 + e2^T J2,    B = e1^T p1*_dot + e2^T p2*_dot,

so that ``V_s_dot = A q_dot - B = -lambda A A^T <= 0`` (eq. (25)-(26)): the
gradient term ``-lambda A^T = -lambda grad_q V_s`` pulls the fingertips onto the
references, the feed-forward term ``A^T B / (A A^T)`` (the smallest ``q_dot``
with ``A q_dot = B``) cancels what the references' motion adds to ``V_s``.

Two metrics
-----------
The argument holds with ``A^T`` replaced by ``W A^T`` for any positive
definite ``W``: ``q_dot = -lambda W A^T + W A^T B / (A W A^T)`` gives
``V_s_dot = -lambda A W A^T <= 0``. Two choices are offered:

``metric="identity"`` -- the paper's law as written (``W = I``)
    A Jacobian-transpose law: with ``J = [J1; J2]`` (4 x nq), ``A^T = J^T e``.
    It converges at ``lambda sigma_i**2`` along each singular direction of
    ``J``, and the directions that only the short finger links serve have
    singular values ~30 times smaller than the arm's: the last millimetres take
    tens of seconds, and the discrete loop (stable while
    ``lambda dt sigma_max**2 < 2``) cannot take a larger gain to compensate.
    ``lambda = gain / l**2`` (``l`` the robot's length, ``J`` scales as ``l``).
``metric="damped"`` (default) -- ``W = (J^T J + nu**2 I)^-1``
    Then ``W A^T = J^T (J J^T + nu**2 I)^-1 e`` is the damped least-squares
    step, ``J W A^T ~ e`` and ``A W A^T ~ |e|**2``: both fingertips move
    straight at their references and ``V_s`` decays as ``exp(-2 lambda t)``
    whatever the conditioning, as the Levenberg-Marquardt law does for the
    synthesis. ``lambda = gain`` (1/s); ``nu = damping * l``.

Where ``A W A^T -> 0``
----------------------
``A W A^T`` vanishes when ``e -> 0`` or at a singular posture.

* ``e -> 0`` (the fingertips on their references): ``W A^T B / (A W A^T)`` is
  homogeneous of degree 0 in ``e`` and bounded by ``|p*_dot|`` over the
  smallest singular value: nothing needs damping. Only ``e = 0`` exactly is
  ``0 / 0``; there the term is taken as 0 (when the references move, the next
  sample has ``e != 0`` and the term acts again).
* A singular posture (a stretched arm facing an unreachable contact, a
  straight finger) with ``e != 0``: the term grows without bound.

So the denominator is damped *relative to the error*: ``A W A^T + (rho |e|)**2``
with ``rho = damping * l`` for the identity metric (a singular value) and
``rho = damping`` for the damped one (``A W A^T / |e|**2`` is at most 1). This
leaves the law as it is wherever the posture is well-conditioned -- there
``V_s_dot = -lambda A W A^T - B (rho |e|)**2 / (A W A^T + (rho |e|)**2)
~= -lambda A W A^T``, so ``V_s`` decreases and the fingertips converge to, then
stay on, their references (up to the lag of the sampled loop, of order
``dt |p*_dot|``) -- and bounds the term at any posture. With fixed references
(``p*_dot = 0``, the sequential baseline) ``B = 0`` and ``V_s_dot = -lambda A W A^T``
exactly.

Bounds and limits
-----------------
``q_dot`` is then scaled down as a whole so that every ``|q_dot_j|`` is at most
the robot's ``max_joint_speed`` (scaling keeps the direction, so with fixed
references it stays a descent direction of ``V_s``). A joint at a limit whose
``q_dot_j`` would push it further is frozen: its column is removed from ``J``
(so from ``A`` and ``W``) and the law recomputed through the other joints
(``V_s`` still decreases, as ``-lambda A_free W_free A_free^T``); a step that
would overshoot a limit is clipped onto it.

The sampled loop (:meth:`ReachingLaw.step`) holds ``q_dot`` over a sampling time
``dt``. A step that would leave the fingertips farther from the next references
than not moving at all is halved (up to :data:`MAX_HALVINGS` times, then not
taken): near a singular posture the bounded step can still overshoot, and the
arm would chatter about it. With fixed references this makes the sampled
``V_s`` non-increasing, as the continuous one is.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import checks

__all__ = ["ReachingLaw", "reaching_velocity", "lyapunov", "METRICS", "MAX_HALVINGS"]

#: Metrics of the reaching law.
METRICS = ("damped", "identity")
#: Halvings of a sampled step that would increase the error to the next references.
MAX_HALVINGS = 8



def lyapunov(errors) -> np.ndarray:
    """``V_s = (|e1|**2 + |e2|**2) / 2`` of eq. (24).

    Parameters
    ----------
    errors : ndarray of shape (..., 2, 2)
        ``e1, e2`` (rows).

    Returns
    -------
    ndarray of shape (...)
    """
    e = np.asarray(errors, dtype=float)
    return 0.5 * np.sum(e * e, axis=(-2, -1))


def reaching_velocity(errors, jacobians, reference_velocity, *, gain: float,
                      metric: str = "damped", nu: float = 0.0, rho: float = 0.0, free=None):
    """The joint velocity of eq. (27)-(28) in a metric ``W``, damped where ``A W A^T -> 0``.

    Parameters
    ----------
    errors : ndarray of shape (..., 2, 2)
        ``e_i = f_i - p_i*`` (eq. (23)), rows ``i``.
    jacobians : ndarray of shape (..., 2, 2, nq)
        ``J1, J2``.
    reference_velocity : ndarray of shape (..., 2, 2)
        ``p1*_dot, p2*_dot``.
    gain : float
        ``lambda``.
    metric : {"damped", "identity"}
        ``W = (J^T J + nu**2 I)^-1`` or ``W = I`` (the paper's).
    nu : float
        Damping of ``W`` (length); used by ``"damped"``.
    rho : float
        Damping of the denominator: ``A W A^T + (rho |e|)**2``; 0 for none.
    free : ndarray of bool, shape (..., nq), optional
        Joints that may move; the others' columns are removed from ``J`` and
        they get ``q_dot_j = 0``.

    Returns
    -------
    q_dot : ndarray of shape (..., nq)
    A : ndarray of shape (..., nq)
        ``e1^T J1 + e2^T J2`` (the frozen joints' entries zeroed).
    B : ndarray of shape (...)
        ``e1^T p1*_dot + e2^T p2*_dot``.

    Notes
    -----
    ``q_dot = -lambda W A^T + W A^T B / (A W A^T + (rho |e|)**2)``, the second
    term 0 where ``e = 0``; see the module docstring.
    """
    checks.one_of(metric, "metric", METRICS, what="metric")
    e = np.asarray(errors, dtype=float)
    jac = np.asarray(jacobians, dtype=float)
    nq = jac.shape[-1]
    js = jac.reshape(jac.shape[:-3] + (4, nq))
    if free is not None:
        js = np.where(np.asarray(free)[..., None, :], js, 0.0)
    es = e.reshape(e.shape[:-2] + (4,))
    a = np.einsum("...i,...ik->...k", es, js)
    if metric == "identity":
        g = a
    else:  # W A^T = J^T (J J^T + nu**2 I)^-1 e
        jjt = np.einsum("...ik,...jk->...ij", js, js) + nu * nu * np.eye(4)
        g = np.einsum("...ik,...i->...k", js, np.linalg.solve(jjt, es[..., None])[..., 0])
    b = np.einsum("...ij,...ij->...", e, np.asarray(reference_velocity, dtype=float))
    agt = np.sum(a * g, axis=-1)
    ee = np.sum(es * es, axis=-1)
    den = agt + rho * rho * ee
    ff = np.where(den > 0.0, b / np.where(den > 0.0, den, 1.0), 0.0)
    qdot = g * (ff[..., None] - gain)
    return qdot, a, b


@dataclass(frozen=True)
class ReachingLaw:
    """The reaching law (27)-(28) with its safeguards (module docstring).

    Parameters
    ----------
    gain : float, optional
        A rate (1/s). ``"damped"``: ``lambda = gain``, each fingertip error
        decays as ``exp(-gain t)`` (default 5). ``"identity"``:
        ``lambda = gain / l**2`` with ``l`` the robot's
        :attr:`~fcgrasp.manipulator.ArmHand.scale` (default 20; stable while
        ``gain dt (sigma_max / l)**2 < 2``).
    metric : {"damped", "identity"}
        ``W`` of the module docstring; ``"identity"`` is the paper's law as written.
    damping : float
        ``nu / l`` of ``W`` and ``rho`` of the denominator (``rho / l`` for the
        identity metric).

    Examples
    --------
    >>> from fcgrasp.manipulator import ReachingLaw
    >>> ReachingLaw().lam(10.0), ReachingLaw(metric="identity").lam(10.0)
    (5.0, 0.2)
    """

    gain: float | None = None
    metric: str = "damped"
    damping: float = 0.01

    def __post_init__(self):
        checks.one_of(self.metric, "metric", METRICS, what="metric")
        if self.gain is not None:
            checks.positive(self.gain, "gain")
        checks.positive(self.damping, "damping")

    @property
    def rate(self) -> float:
        """float: the gain as a rate (1/s), the default filled in."""
        if self.gain is not None:
            return float(self.gain)
        return 5.0 if self.metric == "damped" else 20.0

    def lam(self, scale: float) -> float:
        """float: ``lambda`` for a robot of length ``scale``."""
        return self.rate if self.metric == "damped" else self.rate / scale ** 2

    def velocity(self, robot, q, references, reference_velocity, *, order=(0, 1)):
        """``q_dot`` at posture ``q`` for references ``p*`` moving at ``p*_dot``.

        Parameters
        ----------
        robot : ArmHand
        q : ndarray of shape (nq,)
        references, reference_velocity : ndarray of shape (2, 2)
            ``p1*, p2*`` and their velocities (contact order).
        order : (int, int)
            The finger that pursues contact 1 and contact 2.

        Returns
        -------
        q_dot : ndarray of shape (nq,)
            Bounded by ``robot.max_joint_speed``, zero for frozen joints.
        info : dict
            ``A`` (before freezing), ``A_free``, ``B``, ``frozen`` (bool (nq,)),
            ``saturated`` (the speed bound scaled ``q_dot`` down), ``errors``
            and ``fingertips`` (2, 2) in contact order.
        """
        order = list(order)
        tips = robot.fingertips(q)[order]
        jac = robot.jacobians(q)[order]
        e = tips - references
        scale = robot.scale
        kw = {"gain": self.lam(scale), "metric": self.metric, "nu": self.damping * scale,
              "rho": self.damping * (scale if self.metric == "identity" else 1.0)}
        qdot, a_full, b = reaching_velocity(e, jac, reference_velocity, **kw)
        lo, hi = robot.joint_limits[:, 0], robot.joint_limits[:, 1]
        frozen = np.zeros(q.shape[0], dtype=bool)
        a = a_full
        for _ in range(q.shape[0]):
            push = ((q <= lo) & (qdot < 0.0)) | ((q >= hi) & (qdot > 0.0))
            if not (push & ~frozen).any():
                break
            frozen |= push
            qdot, a, b = reaching_velocity(e, jac, reference_velocity, free=~frozen, **kw)
        peak = float(np.max(np.abs(qdot))) if qdot.size else 0.0
        saturated = peak > robot.max_joint_speed
        if saturated:
            qdot = qdot * (robot.max_joint_speed / peak)
        return qdot, {"A": a_full, "A_free": a, "B": float(b), "frozen": frozen,
                      "saturated": bool(saturated), "errors": e, "fingertips": tips}

    def step(self, robot, q, references, next_references, dt: float, *, order=(0, 1)):
        """One sampling time: ``q <- clip(q + dt q_dot)``, with ``p*_dot`` from the references.

        Parameters
        ----------
        robot : ArmHand
        q : ndarray of shape (nq,)
        references, next_references : ndarray of shape (2, 2)
            ``p*`` at this tick and the next; ``p*_dot = (next - this) / dt``.
        dt : float
        order : (int, int)
            The finger that pursues contact 1 and contact 2.

        Returns
        -------
        q_next : ndarray of shape (nq,)
        info : dict
            As :meth:`velocity`, with ``q_dot`` (the velocity held) and ``halvings``.
        """
        qdot, info = self.velocity(robot, q, references, (next_references - references) / dt,
                                   order=order)
        order = list(order)

        def err(x):
            return float(lyapunov(robot.fingertips(x)[order] - next_references))

        stay = err(q)
        halvings = 0
        q_next = robot.clip(q + dt * qdot)
        while err(q_next) > stay:
            if halvings == MAX_HALVINGS:
                qdot = np.zeros_like(qdot)
                q_next = q.copy()
                break
            halvings += 1
            qdot = 0.5 * qdot
            q_next = robot.clip(q + dt * qdot)
        info["q_dot"] = qdot
        info["halvings"] = halvings
        return q_next, info
