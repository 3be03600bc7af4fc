"""Time-varying exact curves: contours as functions of time (Section VI, Fig. 7).

A time-varying curve is any callable ``t -> Contour``; :func:`fcgrasp.tracking.track`
takes one with the times to sample it at. :class:`DeformingEllipse` is the
curve of the paper's Fig. 7: an ellipse whose semi-axes, orientation and centre
change linearly in time -- the paper's ``a <- a + dt v_a``, ``b <- b + dt v_b``,
``beta <- beta + dt omega_beta`` at a constant sampling time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry.fourier import DEFAULT_NODES
from ..geometry.shapes import ellipse

__all__ = ["DeformingEllipse", "fig7_motion"]


def _pair(value, name) -> tuple[float, float]:
    try:
        a, b = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected (start, end), got {value!r}") from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise ValueError(f"{name}: expected finite numbers, got {value!r}")
    return a, b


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
        try:
            c = np.asarray(self.center, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"center: expected ((x0, y0), (x1, y1)), "
                             f"got {self.center!r}") from None
        if c.shape != (2, 2) or not np.isfinite(c).all():
            raise ValueError(f"center: wrong shape {c.shape}, expected (2, 2): "
                             "((x0, y0), (x1, y1))")
        object.__setattr__(self, "center", (tuple(map(float, c[0])), tuple(map(float, c[1]))))

    def parameters(self, t: float) -> tuple[float, float, float, tuple[float, float]]:
        """``(a, b, angle, center)`` at time ``t`` in ``[0, 1]``."""
        t = float(t)
        if not (0.0 <= t <= 1.0):
            raise ValueError(f"t: expected a time in [0, 1], got {t!r}")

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
        if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or frames < 2:
            raise ValueError(f"frames: expected an integer >= 2, got {frames!r}")
        return np.linspace(0.0, 1.0, int(frames))

    def contours(self, frames: int):
        """Iterator over the contours at :meth:`times` ``(frames)``."""
        return (self(t) for t in self.times(frames))


def fig7_motion(*, nodes: int = DEFAULT_NODES) -> DeformingEllipse:
    """The curve of Fig. 7: a circle of radius 3 deforming to an ellipse ``a = 4, b = 0.5``
    while it turns counter-clockwise from 0 to 45 degrees."""
    return DeformingEllipse(a=(3.0, 4.0), b=(3.0, 0.5), angle=(0.0, math.pi / 4), nodes=nodes)
