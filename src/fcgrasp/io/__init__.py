"""Files in and out: contour files, images and frames in; whole files, videos and progress out.

The names are loaded on first use (PEP 562): whole-file writes do not load the
image or video readers.
"""

from ..lazy import lazy_names

__all__ = ["atomic_write_bytes", "atomic_write_text", "atomic_path", "CONTOUR_SUFFIXES",
           "load_contour", "read_points", "VIDEO_SUFFIXES", "FrameSource", "open_frames",
           "Progress", "OUTPUT_VIDEO_SUFFIXES", "VideoWriter"]

#: Public name -> the module of this package that defines it.
_LAZY = {"atomic_write_bytes": "atomic", "atomic_write_text": "atomic", "atomic_path": "atomic",
         "CONTOUR_SUFFIXES": "inputs", "load_contour": "inputs", "read_points": "inputs",
         "VIDEO_SUFFIXES": "frames", "FrameSource": "frames", "open_frames": "frames",
         "Progress": "progress", "OUTPUT_VIDEO_SUFFIXES": "video", "VideoWriter": "video"}


__getattr__, __dir__ = lazy_names(__name__, _LAZY, __all__)
