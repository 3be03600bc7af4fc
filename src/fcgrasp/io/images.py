"""Image files to arrays: the one decoder of fcgrasp.

Photos, silhouettes, depth images and the frames of a folder or a glob are
all read by :func:`decode_image` (through imageio, from the file's bytes: a
decoder that fails leaks no handle). Arrays keep the image's ``(row, col)``
layout; the flip to ``(x, y)`` happens later, once, where outlines leave
:mod:`fcgrasp.images` (``docs/conventions.md``).
"""

from __future__ import annotations

import os

import numpy as np

__all__ = ["IMAGE_SUFFIXES", "ImageReadError", "decode_image", "read_color_image"]

#: File suffixes read as images.
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".gif", ".tif", ".tiff", ".bmp")


class ImageReadError(ValueError):
    """A file that cannot be read as an image.

    Attributes
    ----------
    path : str
    reason : str
        Why, in a few words (``"damaged, or not an image file"``, or the
        operating system's reason).
    """

    def __init__(self, name: str, path: str, reason: str):
        self.path = path
        self.reason = reason
        super().__init__(f"{name}: cannot read image {path!r}: {reason}")


def decode_image(path, *, name: str = "path") -> np.ndarray:
    """The first image of a file, as decoded (any shape and type).

    Parameters
    ----------
    path : str or path-like
    name : str
        The argument named in the error message.

    Raises
    ------
    ImageReadError
        If the file is missing or cannot be decoded.
    """
    import imageio.v3 as iio

    path = os.fspath(path)
    try:
        with open(path, "rb") as fh:  # imageio leaks the handle when decoding fails
            data = fh.read()
    except OSError as exc:
        raise ImageReadError(name, path, (exc.strerror or type(exc).__name__).lower()) from None
    try:
        return np.asarray(iio.imread(data, index=0, extension=os.path.splitext(path)[1] or None))
    except Exception:  # any decoder failure: the file is not an image we can read
        raise ImageReadError(name, path, "damaged, or not an image file") from None


def read_color_image(path, *, name: str = "path") -> np.ndarray:
    """Read an image file as an array (gray ``(rows, cols)`` or colour ``(rows, cols, 3|4)``).

    Parameters
    ----------
    path : str or path-like
    name : str
        The argument named in error messages.

    Returns
    -------
    ndarray of shape (rows, cols) or (rows, cols, 3|4)

    Raises
    ------
    ValueError
        If the file is missing or cannot be decoded (:class:`ImageReadError`),
        or is not a 2-D image of at least 3 x 3 pixels.
    """
    img = decode_image(path, name=name)
    if img.ndim not in (2, 3) or min(img.shape[:2]) < 3:
        raise ValueError(f"{name}: expected a 2-D image, got shape {img.shape}")
    return img
