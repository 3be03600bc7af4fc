"""Contours that move: rigid motions and deformations as functions of time (Sections VI-VII).

A moving object is any callable ``t -> Contour``: :func:`fcgrasp.tracking.track`
takes one with the times to sample it at, :func:`fcgrasp.manipulator.reach_moving`
one in seconds.

* :func:`rigid_motion` -- a contour turning and translating at constant
  velocities (the moving object of ``fcgrasp reach --object-velocity``).
* :class:`DeformingEllipse` -- the curve of the paper's Fig. 7: an ellipse
  whose semi-axes, orientation and centre change linearly in time -- the
  paper's ``a <- a + dt v_a``, ``b <- b + dt v_b``, ``beta <- beta + dt omega_beta``
  at a constant sampling time.

Both turn a contour by rotating its Fourier coefficients
(:func:`~fcgrasp.geometry.shapes.rotate_coefficients`), so ``s = 0`` turns with
the curve. Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import checks
from .contour import Contour
from .fourier import DEFAULT_NODES
from .shapes import ellipse, rotate_coefficients

__all__ = ["DeformingEllipse", "fig7_motion", "rigid_motion"]


def _pair(value, name) -> tuple[float, float]:
    """``(start, end)``: two finite numbers."""
    a, b = checks.points(value, name, shape=(2,))
    return float(a), float(b)


@dataclass(frozen=True)
class DeformingEllipse:
    """An ellipse moving and deforming linearly over ``t`` in ``[0, 1]``.

    At time ``t`` it is ``ellipse(a(t), b(t), center=center(t), angle=angle(t))``
    (:func:`fcgrasp.shapes.ellipse`: ``s = 0`` at the end of the ``a``
    semi-axis, so ``s`` turns with the ellipse), each parameter interpolated
    linearly between its start and end value.

    Parameters
    ----------
    a, b : (float, float)
        Semi-axes at ``t = 0`` and ``t = 1``; positive.
    angle : (float, float)
        Orientation of the ``a`` axis at ``t = 0`` and ``t = 1``, radians.
    center : ((float, float), (float, float))
        Centre at ``t = 0`` and ``t = 1``.
    nodes : int
        Arc-length table intervals of the contours.

    Examples
    --------
    >>> motion = fig7_motion()
    >>> motion.parameters(1.0)[:2]
    (4.0, 0.5)
    >>> contour = motion(0.5)    # the Contour at t = 0.5
    """

    a: tuple = (3.0, 4.0)
    b: tuple = (3.0, 0.5)
    angle: tuple = (0.0, math.pi / 4)
    center: tuple = ((0.0, 0.0), (0.0, 0.0))
    nodes: int = DEFAULT_NODES

    def __post_init__(self):
        for name in ("a", "b"):
            lo, hi = _pair(getattr(self, name), name)
            if lo <= 0 or hi <= 0:
                raise ValueError(f"{name}: expected positive semi-axes, "
                                 f"got {getattr(self, name)!r}")
            object.__setattr__(self, name, (lo, hi))
        object.__setattr__(self, "angle", _pair(self.angle, "angle"))
        c = checks.points(self.center, "center", shape=(2, 2))
        object.__setattr__(self, "center", (tuple(map(float, c[0])), tuple(map(float, c[1]))))

    def parameters(self, t: float) -> tuple[float, float, float, tuple[float, float]]:
        """``(a, b, angle, center)`` at time ``t`` in ``[0, 1]``."""
        t = checks.in_range(t, "t", 0.0, 1.0, closed="both")

        def lerp(v):
            return v[0] + t * (v[1] - v[0])

        c0, c1 = self.center
        return (lerp(self.a), lerp(self.b), lerp(self.angle),
                (c0[0] + t * (c1[0] - c0[0]), c0[1] + t * (c1[1] - c0[1])))

    def __call__(self, t: float):
        """The :class:`~fcgrasp.Contour` at time ``t``."""
        a, b, angle, center = self.parameters(t)
        return ellipse(a, b, center=center, angle=angle, nodes=self.nodes)

    @staticmethod
    def times(frames: int) -> np.ndarray:
        """ndarray of shape (frames,): ``frames`` times uniform in ``[0, 1]``, ends included."""
        return np.linspace(0.0, 1.0, checks.integer(frames, "frames", low=2))

    def contours(self, frames: int):
        """Iterator over the contours at :meth:`times` ``(frames)``."""
        return (self(t) for t in self.times(frames))


def fig7_motion(*, nodes: int = DEFAULT_NODES) -> DeformingEllipse:
    """The curve of Fig. 7: a circle of radius 3 deforming to an ellipse ``a = 4, b = 0.5``
    while it turns counter-clockwise from 0 to 45 degrees."""
    return DeformingEllipse(a=(3.0, 4.0), b=(3.0, 0.5), angle=(0.0, math.pi / 4), nodes=nodes)


def rigid_motion(contour: Contour, *, velocity=(0.0, 0.0), angular_velocity: float = 0.0,
                 center=None):
    """A contour moving rigidly: ``t -> Contour`` rotated by ``omega t`` and translated by ``v t``.

    Parameters
    ----------
    contour : Contour
    velocity : array_like of shape (2,)
        Translation velocity, object units per second.
    angular_velocity : float
        Rad/s, counter-clockwise, about ``center``.
    center : array_like of shape (2,), optional
        Default the contour's area centroid.

    Returns
    -------
    callable
        ``object_at(t) -> Contour``.

    Examples
    --------
    >>> import math
    >>> from fcgrasp.geometry.motion import rigid_motion
    >>> from fcgrasp.shapes import ellipse
    >>> move = rigid_motion(ellipse(3.0, 2.0), velocity=(1.0, 0.0), angular_velocity=math.pi)
    >>> [round(float(v), 9) + 0.0 for v in move(1.0).point([0.0])[0]]   # (3, 0) turned half
    [-2.0, 0.0]
    """
    v = checks.points(velocity, "velocity", shape=(2,))
    omega = checks.number(angular_velocity, "angular_velocity")
    pivot = contour.centroid if center is None else checks.points(center, "center", shape=(2,))
    coef0 = np.asarray(contour.coefficients, dtype=float)
    ctr0 = np.asarray(contour.center, dtype=float)

    def object_at(t: float) -> Contour:
        a = omega * float(t)
        c, s = math.cos(a), math.sin(a)
        rot = np.array([[c, -s], [s, c]])
        ctr = pivot + rot @ (ctr0 - pivot) + v * float(t)
        return Contour(rotate_coefficients(coef0, a), ctr)

    return object_at
