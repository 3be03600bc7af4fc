"""Tracking a force-closure grasp while the object moves and deforms (Section VI).

:class:`Tracker` carries the contacts from frame to frame by their place in the
world and runs a few iterations of the control law per frame, re-synthesising
when force closure is lost; :func:`track` runs it over a stream of contours or
a time-varying curve such as :class:`DeformingEllipse` (the paper's Fig. 7,
:func:`fig7_motion`). On an object with holes (a :class:`~fcgrasp.geometry.shape.Shape`),
``Tracker`` is a :class:`ShapeTracker`: the grasp may be across a rim or inside a hole
(:mod:`fcgrasp.tracking.holes`). Video and folders of frames:
:func:`fcgrasp.tracking.frames.track_frames`.
"""

from ..geometry.motion import DeformingEllipse, fig7_motion
from .carry import nearest_arc_length
from .tracker import FRAME_STATUSES, ShapeTracker, TrackFrame, Tracker, track

__all__ = ["Tracker", "ShapeTracker", "TrackFrame", "track", "FRAME_STATUSES",
           "DeformingEllipse", "fig7_motion", "nearest_arc_length"]
