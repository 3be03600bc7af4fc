"""fcgrasp: two-finger force-closure grasps on planar contours, found and tracked by control.

The method is that of *Control-Based Synthesis and Tracking of Grasping Points*:
two contacts travel along a smooth contour (elliptic Fourier descriptors in
arc length), driven by a Lyapunov-stable control law, until each lies inside
the other's friction cone. Conventions: ``docs/conventions.md``.

The names below are loaded on first use (PEP 562), so that ``import fcgrasp``
-- and every ``fcgrasp`` command -- pays only for what it touches: a contour
file never loads the image stack.
"""

from .version import __version__

__all__ = ["Contour", "contour_from_image", "Grasp", "synthesize", "brute_force", "shapes",
           "contact_errors", "quality", "GradientLaw", "LevenbergMarquardt", "TanhLaw", "Tracker",
           "TrackFrame", "track", "__version__"]

#: Public name -> the module that defines it.
_LAZY = {
    "Contour": "geometry.contour", "contour_from_image": "images.pipeline",
    "Grasp": "synthesis.result", "synthesize": "synthesis", "brute_force": "synthesis",
    "contact_errors": "closure.errors", "quality": "closure.errors",
    "GradientLaw": "closure.laws", "LevenbergMarquardt": "closure.laws", "TanhLaw": "closure.laws",
    "Tracker": "tracking.tracker", "TrackFrame": "tracking.tracker", "track": "tracking.tracker",
}


def __getattr__(name):
    import importlib

    if name == "shapes":
        return importlib.import_module(".shapes", __name__)
    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
