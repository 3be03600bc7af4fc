"""From an image (photo or silhouette) to a :class:`~fcgrasp.Contour`: the one pipeline.

Every caller -- ``fcgrasp synth`` and ``eval``, every frame of ``fcgrasp
track``, the API -- goes through :func:`contour_from_array`, so a picture
gives the same object and the same contour whichever command reads it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyefd

from ..geometry.contour import Contour
from ..geometry.fourier import DEFAULT_NODES, evaluate_u
from ..geometry.polygon import clean_polygon
from ..io.images import read_color_image
from .photo import COLOUR_THRESHOLD, HEIGHT_THRESHOLD, Segmentation, read_depth, segment_photo
from .silhouette import PIXEL_TOLERANCE, outline_from_mask

__all__ = ["ImageContour", "contour_from_image", "contour_from_array", "noise_tolerance",
           "read_color_image"]


@dataclass(frozen=True)
class ImageContour:
    """A contour traced in an image, with what the tracing found.

    Attributes
    ----------
    contour : Contour
        In pixels, ``x`` = column, ``y`` = row.
    outline : ndarray of shape (N, 2)
        The traced sub-pixel outline (marching squares).
    n_objects : int
        Objects found; the largest was traced.
    method : str
        Segmentation cue(s) used.
    tolerance : float
        RMS fit tolerance used to choose the harmonics (pixels).
    image_shape : tuple of int
    mask : ndarray of bool
    """

    contour: Contour
    outline: np.ndarray
    n_objects: int
    method: str
    tolerance: float
    image_shape: tuple
    mask: np.ndarray


def noise_tolerance(points: np.ndarray, *, floor: float = PIXEL_TOLERANCE) -> float:
    """RMS fit tolerance for a traced outline: its noise level, at least ``floor`` pixels.

    The RMS residual of an EFD fit falls with the harmonics until it reaches the
    outline's noise; the fit with the most harmonics the outline supports (up to
    128) estimates that level, and the tolerance is 1.15 times it (never below
    the staircase of marching squares, about 0.25 px).
    """
    pts = clean_polygon(points, "outline")
    h = int(min(128, (pts.shape[0] - 1) // 2))
    seg = np.linalg.norm(np.diff(np.vstack([pts, pts[:1]]), axis=0), axis=1)
    u = np.concatenate(([0.0], np.cumsum(seg[:-1]))) / seg.sum()
    coef = pyefd.elliptic_fourier_descriptors(pts, order=h)
    center = np.array(pyefd.calculate_dc_coefficients(pts))
    fit = evaluate_u(coef, center, u)[:, :2]
    rms = float(np.sqrt(np.mean(np.sum((fit - pts) ** 2, axis=1))))
    return max(floor, 1.15 * rms)


def contour_from_array(image, *, depth=None, roi=None, harmonics: int | None = None,
                       height_threshold: float = HEIGHT_THRESHOLD,
                       colour_threshold: float = COLOUR_THRESHOLD,
                       nodes: int = DEFAULT_NODES) -> ImageContour:
    """Segment the largest object of an image array and fit its contour.

    Parameters
    ----------
    image : array_like of shape (rows, cols) or (rows, cols, 3|4)
    depth : ndarray of shape (rows, cols), optional
    roi : (x0, y0, x1, y1), optional
    harmonics : int, optional
        EFD harmonics; by default chosen against the outline's noise
        (:func:`noise_tolerance`).
    height_threshold, colour_threshold : float
        The segmentation's thresholds, in noise levels (see
        :func:`~fcgrasp.images.photo.segment_photo`).
    nodes : int
        Intervals of the contour's arc-length table
        (:meth:`~fcgrasp.Contour.from_points`); they do not change its
        coefficients.

    Returns
    -------
    ImageContour
    """
    seg: Segmentation = segment_photo(image, depth=depth, roi=roi,
                                      height_threshold=height_threshold,
                                      colour_threshold=colour_threshold)
    outline = outline_from_mask(seg.mask)
    tol = noise_tolerance(outline.points) if harmonics is None else PIXEL_TOLERANCE
    contour = Contour.from_points(outline.points, harmonics=harmonics, tolerance=tol,
                                  nodes=nodes)
    return ImageContour(contour=contour, outline=outline.points, n_objects=seg.n_objects,
                        method=seg.method, tolerance=tol, image_shape=tuple(seg.mask.shape),
                        mask=seg.mask)


def contour_from_image(path, *, depth=None, roi=None, harmonics: int | None = None,
                       height_threshold: float = HEIGHT_THRESHOLD,
                       colour_threshold: float = COLOUR_THRESHOLD) -> ImageContour:
    """:func:`contour_from_array` on an image file; ``depth`` may be a path or an array."""
    img = read_color_image(path)
    if depth is not None and not isinstance(depth, np.ndarray):
        depth = read_depth(depth, img.shape[:2])
    return contour_from_array(img, depth=depth, roi=roi, harmonics=harmonics,
                              height_threshold=height_threshold,
                              colour_threshold=colour_threshold)
