"""Tracking a force-closure grasp while the object moves and deforms (Section VI).

:class:`Tracker` carries the contacts from frame to frame by their place in the
world and runs a few iterations of the control law per frame, re-synthesising
when force closure is lost; :func:`track` runs it over a stream of contours or
a time-varying curve such as :class:`DeformingEllipse` (the paper's Fig. 7,
:func:`fig7_motion`). Video and folders of frames: :func:`fcgrasp.tracking.frames.track_frames`.
"""

from ..geometry.motion import DeformingEllipse, fig7_motion
from .carry import nearest_arc_length
from .tracker import FRAME_STATUSES, TrackFrame, Tracker, track

__all__ = ["Tracker", "TrackFrame", "track", "FRAME_STATUSES", "DeformingEllipse",
           "fig7_motion", "nearest_arc_length"]
