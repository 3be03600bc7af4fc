"""Reading outlines: contour files (``.csv``, ``.npy``) and images.

The image pipeline (:mod:`fcgrasp.images.pipeline`, scikit-image) loads only
when an image is read.
"""

from __future__ import annotations

import os

import numpy as np

from ..geometry.contour import Contour
from .images import IMAGE_SUFFIXES

__all__ = ["CONTOUR_SUFFIXES", "read_points", "load_contour", "load_input"]

#: File suffixes read as contour files.
CONTOUR_SUFFIXES = (".csv", ".txt", ".npy")


def read_points(path) -> np.ndarray:
    """Read outline points from a contour file.

    Parameters
    ----------
    path : str or path-like
        ``.csv``/``.txt``: rows ``x,y`` (comma or white space), with or
        without one header line; ``.npy``: an array of shape (N, 2).

    Returns
    -------
    ndarray of shape (N, 2)

    Raises
    ------
    ValueError
        If the file is missing, unreadable or not a list of x, y rows.
    """
    path = os.fspath(path)
    suffix = os.path.splitext(path)[1].lower()
    if not os.path.isfile(path):
        raise ValueError(f"input: no such file {path!r}")
    if suffix == ".npy":
        try:
            arr = np.load(path, allow_pickle=False)
        except Exception as exc:
            raise ValueError(f"input: cannot read {path!r} as .npy "
                             f"({type(exc).__name__})") from None
        return np.asarray(arr)
    if suffix not in (".csv", ".txt"):
        raise ValueError(f"input: unsupported file type {suffix!r}, expected one of "
                         f"{', '.join(CONTOUR_SUFFIXES + IMAGE_SUFFIXES)}")
    try:
        with open(path, encoding="utf-8") as fh:
            lines = [ln.strip() for ln in fh if ln.strip() and not ln.lstrip().startswith("#")]
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"input: cannot read {path!r} ({type(exc).__name__})") from None
    rows = []
    for k, line in enumerate(lines):
        parts = line.replace(",", " ").split()
        try:
            values = [float(p) for p in parts]
        except ValueError:
            if k == 0:
                continue  # a header line
            raise ValueError(f"input: line {k + 1} of {path!r} is not two numbers: "
                             f"{line[:40]!r}") from None
        if len(values) != 2:
            raise ValueError(f"input: line {k + 1} of {path!r} has {len(values)} values, "
                             "expected 2 (x, y)")
        rows.append(values)
    return np.array(rows, dtype=float).reshape(-1, 2)


def load_contour(path, *, harmonics: int | None = None) -> Contour:
    """A :class:`Contour` from a contour file or an image.

    Parameters
    ----------
    path : str or path-like
    harmonics : int, optional
        As in :meth:`Contour.from_points`.

    Returns
    -------
    Contour
        In the input's coordinates (for images: pixels, ``x`` = column,
        ``y`` = row).
    """
    path = os.fspath(path)
    suffix = os.path.splitext(path)[1].lower()
    if suffix in IMAGE_SUFFIXES:
        if not os.path.isfile(path):
            raise ValueError(f"input: no such file {path!r}")
        from ..images.pipeline import contour_from_image

        return contour_from_image(path, harmonics=harmonics).contour
    points = read_points(path)
    try:
        return Contour.from_points(points, harmonics=harmonics)
    except ValueError as exc:
        msg = str(exc)
        raise ValueError("input: " + msg[4:] if msg.startswith("xy: ") else msg) from None


def load_input(path, *, harmonics: int | None = None, depth=None, roi=None,
               height_threshold: float | None = None, colour_threshold: float | None = None,
               **choice):
    """A contour from a contour file or an image, with the image's tracing if any.

    Parameters
    ----------
    path : str or path-like
    harmonics : int, optional
    depth : str or path-like, optional
        A depth image of the same size (images only).
    roi : (x0, y0, x1, y1), optional
        Region of interest in pixels (images only).
    height_threshold, colour_threshold : float, optional
        Segmentation thresholds (images only; default: the pipeline's).
    **choice
        ``point`` or ``object_rank``: which candidate object of an image
        (:func:`fcgrasp.images.pipeline.contour_from_array`).

    Returns
    -------
    contour : Contour
    traced : ImageContour or None
        For an image: the outline, objects found, segmentation cue, mask.
    """
    path = os.fspath(path)
    suffix = os.path.splitext(path)[1].lower()
    if suffix in IMAGE_SUFFIXES:
        if not os.path.isfile(path):
            raise ValueError(f"input: no such file {path!r}")
        if depth is not None and not os.path.isfile(os.fspath(depth)):
            raise ValueError(f"depth: no such file {os.fspath(depth)!r}")
        from ..images.pipeline import contour_from_image

        thresholds = {k: v for k, v in (("height_threshold", height_threshold),
                                        ("colour_threshold", colour_threshold)) if v is not None}
        traced = contour_from_image(path, depth=depth, roi=roi, harmonics=harmonics,
                                    **thresholds, **choice)
        return traced.contour, traced
    if depth is not None or roi is not None:
        raise ValueError("depth: --depth and --roi apply to image inputs only")
    for name in choice:
        raise ValueError(f"{name}: applies to image inputs only, not to {path!r}")
    for name, value in (("height_threshold", height_threshold),
                        ("colour_threshold", colour_threshold)):
        if value is not None:
            raise ValueError(f"{name}: applies to image inputs only, not to {path!r}")
    return load_contour(path, harmonics=harmonics), None
