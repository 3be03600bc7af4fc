"""Image input: object outlines from silhouettes and plain-background photos."""

from .silhouette import (IMAGE_SUFFIXES, Outline, outline_from_array, outline_from_image,
                         outline_from_mask, read_image, segment, to_gray)

__all__ = ["IMAGE_SUFFIXES", "Outline", "outline_from_array", "outline_from_image",
           "outline_from_mask", "read_image", "segment", "to_gray"]
