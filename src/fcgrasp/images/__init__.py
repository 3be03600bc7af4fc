"""Image input: object outlines from silhouettes and photos, and the one image pipeline.

:mod:`~fcgrasp.io.images` decodes every image file, :mod:`~fcgrasp.images.photo`
and :mod:`~fcgrasp.images.silhouette` segment it, :mod:`~fcgrasp.images.pipeline`
fits the contour (the same for ``synth``, ``eval``, ``track`` and the API), and
:mod:`~fcgrasp.tracking.frames` runs the tracker over a stream of frames.
"""

from ..io.images import IMAGE_SUFFIXES, read_color_image
from .pipeline import ImageContour, contour_from_array, contour_from_image
from .silhouette import (Outline, outline_from_array, outline_from_image, outline_from_mask,
                         read_image, segment, to_gray)

__all__ = ["IMAGE_SUFFIXES", "Outline", "outline_from_array", "outline_from_image",
           "outline_from_mask", "read_image", "segment", "to_gray", "read_color_image",
           "ImageContour", "contour_from_array", "contour_from_image", "FrameResult",
           "track_frames"]
