"""An object with holes: its outer contour and the contours of its holes.

Every curve is a :class:`~fcgrasp.Contour` (counter-clockwise, normal pointing
into its inside). For the outer curve the inside is the material; for a hole
it is empty space, so a contact on a hole's wall pushes against the material
along the hole's normal reversed (:mod:`fcgrasp.synthesis.holes`).
Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import checks
from .contour import Contour

__all__ = ["Shape", "inside_polygon"]


def inside_polygon(points, polygon) -> np.ndarray:
    """Whether points lie inside a closed polygon (even-odd crossings).

    Parameters
    ----------
    points : array_like of shape (M, 2)
    polygon : array_like of shape (N, 2)

    Returns
    -------
    ndarray of bool, shape (M,)
    """
    p = np.atleast_2d(np.asarray(points, dtype=float))
    a = np.asarray(polygon, dtype=float)
    b = np.roll(a, -1, axis=0)
    x, y = p[:, 0][:, None], p[:, 1][:, None]
    up = (a[:, 1] <= y) != (b[:, 1] <= y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    return (np.sum(up & (x < xc), axis=1) % 2) == 1


@dataclass(frozen=True)
class Shape:
    """An object's outer contour and its holes.

    Attributes
    ----------
    outer : Contour
    holes : tuple of Contour
        Each inside ``outer``, apart from the others.
    """

    outer: Contour
    holes: tuple = ()

    def __post_init__(self):
        checks.instance(self.outer, "outer", Contour)
        if isinstance(self.holes, Contour) or not isinstance(self.holes, (list, tuple)):
            raise ValueError(f"holes: expected a list of contours, got "
                             f"{type(self.holes).__name__}")
        holes = tuple(self.holes)
        for k, h in enumerate(holes):
            checks.instance(h, f"holes[{k}]", Contour)
        object.__setattr__(self, "holes", holes)
        outer = self.outer.sample(1024)
        for k, h in enumerate(holes):
            pts = h.sample(512)
            if not inside_polygon(pts, outer).all():
                raise ValueError(f"holes[{k}]: not inside the outer contour (a hole that "
                                 "reaches the outer boundary is a notch: part of the outline)")
            for j in range(k):
                if inside_polygon(pts, holes[j].sample(512)).any() or \
                        inside_polygon(holes[j].sample(512), pts).any():
                    raise ValueError(f"holes[{k}]: overlaps holes[{j}]")

    @classmethod
    def from_points(cls, outer, holes=(), **fit) -> Shape:
        """Fit every curve (:meth:`Contour.from_points`, with ``fit``'s keywords)."""
        if not isinstance(holes, (list, tuple)):
            raise ValueError(f"holes: expected a list of (N, 2) point arrays, got "
                             f"{type(holes).__name__}")
        return cls(Contour.from_points(outer, **fit),
                   tuple(Contour.from_points(h, **fit) for h in holes))

    @property
    def curves(self) -> tuple:
        """tuple of Contour: curve 0 is the outer one, curve ``k`` hole ``k``."""
        return (self.outer,) + self.holes
