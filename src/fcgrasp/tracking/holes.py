"""Tracking a grasp on an object with holes: each contact on its own curve of a Shape.

A grasp on a :class:`~fcgrasp.geometry.shape.Shape` is ``external`` (both
contacts on the outer contour), ``rim`` (one on the outer contour, one on a
hole's wall, normals into the material) or ``internal`` (both in one hole,
opening outward) -- the kinds of :mod:`fcgrasp.synthesis.holes`, with its errors
and quality. :class:`~fcgrasp.tracking.tracker.ShapeTracker` follows it; this
module holds what it needs besides the control step:

* **Which curve a contact is on in the new frame** (:func:`nearest_curves`):
  the curve of the new shape -- the outer contour or a hole -- whose nearest
  point is nearest to the contact's last position. A contact lies on its curve
  and moves a little between frames, so the rule finds its curve again as long
  as the motion is below half the distance to any other curve (the width of the
  rim), whatever order the holes of a traced frame come in. A hole contact whose
  nearest curve is now the outer contour, or the two contacts of an internal
  grasp nearest to the outer contour, means that the hole vanished (closed, shrank
  below the width a finger can enter, or merged into the outside as a notch), and
  an internal grasp's contacts nearest to two different holes that it split:
  :func:`curve_change` says so, and the tracker re-synthesises on the frame.
* **The hard constraints that apply across curves** (:func:`check_hole_constraints`):
  the opening's (``max_opening``, ``min_opening``; a gripper's widest opening is one),
  checked on every frame's grasp of any kind (:func:`opening_mask`). An avoided arc
  is a fraction of one contour's perimeter and a hard centre distance one contour's
  centroid: they are refused with holes.
* **A frame of a video as a Shape** (:func:`frame_shape`): the traced object's
  holes (:func:`~fcgrasp.images.pipeline.hole_contours`, the path of ``fcgrasp synth
  --holes``) around its contour.

Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import checks
from ..closure.constraints import MaxOpening, MinOpening
from ..closure.contacts import Contacts
from ..geometry.contour import Contour
from ..geometry.shape import Shape
from .base import TrackFrame
from .carry import nearest_arc_length

__all__ = ["ShapeTrackFrame", "as_shape", "nearest_curves", "curve_change",
           "check_hole_constraints", "opening_mask", "frame_shape", "rim_kernels_cold"]


@dataclass(frozen=True, init=False)
class ShapeTrackFrame(TrackFrame):
    """A tracked frame of a grasp on an object with holes: a :class:`TrackFrame` whose
    contacts may be on different curves.

    Attributes
    ----------
    kind : str
        ``"external"``, ``"rim"`` or ``"internal"``.
    curves : tuple of int
        The curve of each contact in this frame's shape: 0 the outer contour, ``k`` hole
        ``k`` (:attr:`Shape.curves`).
    lengths : tuple of float
        Perimeters of the two contacts' curves (``s`` is an arc length on each).
    shape : Shape
        This frame's shape; ``contour`` is its outer contour.

    Notes
    -----
    ``normals`` point into the material (a hole contact's is its hole's normal reversed;
    an internal grasp's both), ``theta`` are the errors of
    :mod:`fcgrasp.synthesis.holes` (an internal grasp's force reversed).
    """

    kind: str = "external"
    curves: tuple = (0, 0)
    lengths: tuple = ()
    shape: object = field(default=None, repr=False)

    def __init__(self, *fields, kind, curves, lengths, shape, **named):
        TrackFrame.__init__(self, *fields, **named)
        self.__dict__.update(kind=kind, curves=tuple(int(c) for c in curves),
                             lengths=tuple(float(v) for v in lengths), shape=shape)

    @property
    def fractions(self) -> np.ndarray:
        """ndarray of shape (2,): each ``s`` over its own curve's perimeter."""
        return self.s / np.asarray(self.lengths)

    def contacts(self) -> list[dict]:
        """The contacts as in ``fcgrasp synth --holes``'s JSON: ``curve`` and ``kind``, then
        the keys of :meth:`~fcgrasp.closure.contacts.Contacts.to_json` (``fraction`` of the
        contact's own curve)."""
        return [{"curve": self.curves[i], "kind": self.kind,
                 **Contacts(s=self.s[i:i + 1], points=self.points[i:i + 1],
                            normals=self.normals[i:i + 1], theta=self.theta[i:i + 1],
                            length=self.lengths[i]).to_json()[0]}
                for i in range(2)]

    def to_dict(self) -> dict:
        """:meth:`TrackFrame.to_dict` with the grasp's ``kind``, and ``curve`` and ``kind`` in
        each contact."""
        return {**super().to_dict(), "kind": self.kind}


def as_shape(shape, name: str = "shape") -> Shape:
    """A :class:`Shape`; a :class:`~fcgrasp.Contour` is the shape without holes."""
    if isinstance(shape, Shape):
        return shape
    if isinstance(shape, Contour):
        return Shape(shape)
    raise ValueError(f"{name}: expected a Shape or a Contour, got {type(shape).__name__}")


def nearest_curves(shape: Shape, points, *, samples: int = 64):
    """The curve of ``shape`` nearest to each point, and the distance to it.

    Parameters
    ----------
    shape : Shape
    points : array_like of shape (M, 2)
    samples : int
        Coarse samples of each nearest-point search (:func:`~fcgrasp.tracking.carry.
        nearest_arc_length`).

    Returns
    -------
    curves : ndarray of int, shape (M,)
        0 for the outer contour, ``k`` for hole ``k``; the first on a tie.
    distances : ndarray of shape (M,)
    """
    q = checks.points(points, "points")
    d = np.empty((len(shape.curves), q.shape[0]))
    for k, c in enumerate(shape.curves):
        s = nearest_arc_length(c, q, samples=samples)
        d[k] = np.hypot(*(c.point(s) - q).T)
    best = np.argmin(d, axis=0)
    return best, d[best, np.arange(q.shape[0])]


def curve_change(kind: str, curves, near) -> str | None:
    """Why a grasp of ``kind`` on ``curves`` (last frame) cannot go on to the curves
    ``near`` (:func:`nearest_curves` of its contacts in the new frame), or ``None``.

    An external grasp's contacts stay on the outer contour. A rim's hole contact must be
    nearest to a hole, an internal grasp's two contacts nearest to one hole.
    """
    if kind == "external":
        return None
    hole = curves[1]
    if kind == "rim":
        if near[1] != 0:
            return None
        return (f"hole {hole} vanished: contact 2 is now nearest the outer contour (the hole "
                "closed, shrank below the entry width or merged into the outside)")
    if near[0] == near[1] != 0:
        return None
    if near[0] != 0 and near[1] != 0:
        return (f"hole {hole} split: its contacts are now nearest holes {int(near[0])} and "
                f"{int(near[1])}")
    return (f"hole {hole} vanished: its contacts are now nearest curves {int(near[0])} and "
            f"{int(near[1])} (0: the outer contour)")


def check_hole_constraints(hard) -> None:
    """Refuse the hard constraints that do not apply to a grasp across curves.

    Raises
    ------
    ValueError
        Naming ``constraints``, for a hard constraint other than ``max_opening`` and
        ``min_opening`` (module docstring).
    """
    for c in hard:
        if not isinstance(c, (MaxOpening, MinOpening)):
            raise ValueError(f"constraints: with holes only max_opening and min_opening hold "
                             f"across curves; {c.name} is a constraint on one contour")


def opening_mask(hard, opening: float) -> int:
    """The violation bits (in the order of ``hard``) of the opening constraints at
    ``opening``, as the kernels' test sets them (eq. (12))."""
    mask = 0
    for i, c in enumerate(hard):
        if isinstance(c, MaxOpening) and opening >= c.d_max or \
                isinstance(c, MinOpening) and opening <= c.d_min:
            mask |= 1 << i
    return mask


def frame_shape(traced, *, min_width: float = 0.0) -> Shape:
    """A traced frame's object as a :class:`Shape`: its contour and its holes at least
    ``min_width`` wide (:func:`~fcgrasp.images.pipeline.hole_contours`, as ``fcgrasp synth
    --holes`` finds them).

    A hole whose fit is not inside the contour's or overlaps another hole's (a rim
    thinner than the fits' error) is left out: it cannot be told from a notch.

    Parameters
    ----------
    traced : ImageContour
    min_width : float
        Pixels: the width of the gripper's pad or fingertip.

    Returns
    -------
    Shape
    """
    from ..images.pipeline import hole_contours

    shape = Shape(traced.contour)
    for hole in hole_contours(traced, min_width=min_width):
        try:
            shape = Shape(traced.contour, shape.holes + (hole,))
        except ValueError:
            continue
    return shape


def rim_kernels_cold() -> bool:
    """Whether the two-curve kernels of a rim grasp will compile on first use: they are not
    among those of the ``track`` command (:data:`fcgrasp._kernels.cache.KERNELS`), whose
    notice and warm-up cover a grasp on one contour."""
    from .._kernels import twocurves
    from .._kernels.cache import module_cached

    return not module_cached(twocurves)
