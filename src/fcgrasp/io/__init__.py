"""Files in and out: contour files, images and frames in; whole files, videos and progress out."""

from .atomic import atomic_path, atomic_write_bytes, atomic_write_text
from .frames import VIDEO_SUFFIXES, FrameSource, open_frames
from .inputs import CONTOUR_SUFFIXES, load_contour, read_points
from .progress import Progress
from .video import OUTPUT_VIDEO_SUFFIXES, VideoWriter

__all__ = ["atomic_write_bytes", "atomic_write_text", "atomic_path", "CONTOUR_SUFFIXES",
           "load_contour", "read_points", "VIDEO_SUFFIXES", "FrameSource", "open_frames",
           "Progress", "OUTPUT_VIDEO_SUFFIXES", "VideoWriter"]
