"""Files in and out: contour files and images as input, whole-file (atomic) writes."""

from .atomic import atomic_write_bytes, atomic_write_text, atomic_path
from .inputs import CONTOUR_SUFFIXES, load_contour, read_points

__all__ = ["atomic_write_bytes", "atomic_write_text", "atomic_path", "CONTOUR_SUFFIXES",
           "load_contour", "read_points"]
