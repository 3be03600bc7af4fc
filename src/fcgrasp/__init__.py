"""fcgrasp: two-finger force-closure grasps on planar contours, found and tracked by control.

The method is that of *Control-Based Synthesis and Tracking of Grasping Points*:
two contacts travel along a smooth contour (elliptic Fourier descriptors in
arc length), driven by a Lyapunov-stable control law, until each lies inside
the other's friction cone. Conventions: ``docs/conventions.md``.
"""

from .closure import GradientLaw, LevenbergMarquardt, TanhLaw, contact_errors, quality
from . import shapes
from .geometry import Contour
from .images import contour_from_image
from .synthesis import Grasp, brute_force, synthesize
from .tracking import TrackFrame, Tracker, track

from .version import __version__

__all__ = ["Contour", "contour_from_image", "Grasp", "synthesize", "brute_force", "shapes",
           "contact_errors", "quality", "GradientLaw", "LevenbergMarquardt", "TanhLaw", "Tracker",
           "TrackFrame", "track", "__version__"]
