"""Object outlines from images: silhouettes and objects on a plain background.

This is where image ``(row, col)`` coordinates become Cartesian ``(x, y)``
with ``x = col`` and ``y = row`` -- once (``docs/conventions.md``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from skimage.filters import threshold_otsu

from .._kernels.masks import longest_contour
from ..io.images import IMAGE_SUFFIXES, read_color_image
from .morphology import label

__all__ = ["Outline", "read_image", "to_gray", "segment", "outline_from_mask",
           "outline_from_array", "outline_from_image", "IMAGE_SUFFIXES"]

#: RMS fit tolerance for traced outlines, pixels: marching squares on a
#: binary mask deviates from the true edge by about 0.25 px RMS (the
#: staircase), and a fit closer than that follows the staircase.
PIXEL_TOLERANCE = 0.3


@dataclass(frozen=True)
class Outline:
    """The traced outline of the largest object in an image.

    Attributes
    ----------
    points : ndarray of shape (N, 2)
        Sub-pixel outline, ``x = col``, ``y = row``.
    tolerance : float
        Fit tolerance suited to the outline (pixels).
    n_objects : int
        Objects found (the largest is traced).
    image_shape : tuple of int
        ``(rows, cols)``.
    mask : ndarray of bool, shape (rows, cols)
        The traced object.
    """

    points: np.ndarray
    tolerance: float
    n_objects: int
    image_shape: tuple
    mask: np.ndarray


def read_image(path) -> np.ndarray:
    """Read an image as a float gray-level array in ``[0, 1]``.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    ndarray of shape (rows, cols)

    Raises
    ------
    ValueError
        If the file cannot be read as an image
        (:func:`~fcgrasp.io.images.read_color_image`).
    """
    return to_gray(read_color_image(path), "path")


def to_gray(image, name: str = "image") -> np.ndarray:
    """An image array as float gray levels in ``[0, 1]``.

    Parameters
    ----------
    image : array_like of shape (rows, cols), (rows, cols, 1), (rows, cols, 3) or (rows, cols, 4)
        Gray, RGB or RGBA (alpha is ignored), any numeric type.
    name : str
        Argument name used in error messages.

    Returns
    -------
    ndarray of shape (rows, cols)
    """
    img = np.asarray(image)
    if img.ndim == 3 and img.shape[2] in (3, 4):
        rgb = img[..., :3].astype(float)
        img = rgb @ np.array([0.2126, 0.7152, 0.0722])
    elif img.ndim == 3 and img.shape[2] == 1:
        img = img[..., 0]
    if img.ndim != 2 or min(img.shape) < 3:
        raise ValueError(f"{name}: expected a 2-D image, got shape {img.shape}")
    try:
        img = img.astype(float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a numeric image") from None
    if not np.isfinite(img).all():
        raise ValueError(f"{name}: the image contains NaN or infinite values")
    lo, hi = float(img.min()), float(img.max())
    return (img - lo) / (hi - lo) if hi > lo else np.zeros_like(img)


def _reaching_border(labels: np.ndarray, n: int, *, background: bool) -> np.ndarray:
    """ndarray of bool, shape (n + 1,): which labels reach the image border.

    Entry 0 (the unlabelled pixels) is ``background``; index it with the
    labels for a mask.
    """
    edge = np.zeros(n + 1, dtype=bool)
    edge[labels[0]] = edge[labels[-1]] = edge[labels[:, 0]] = edge[labels[:, -1]] = True
    edge[0] = background
    return edge


def _fill_holes(mask: np.ndarray) -> np.ndarray:
    """``mask`` with its holes filled: what of its complement does not reach the border.

    The same as :func:`scipy.ndimage.binary_fill_holes` (4-connected holes), by
    one labelling instead of an iterated dilation.
    """
    labels, n = label(~mask)
    if n == 0:
        return mask.copy()
    return ~_reaching_border(labels, n, background=False)[labels]


def _otsu(values: np.ndarray, nbins: int = 256) -> float:
    """Otsu's threshold of ``values`` over ``nbins`` bins spanning their range.

    :func:`skimage.filters.threshold_otsu` exactly, given the histogram that
    :func:`numpy.histogram` would count (its edges and its rule for values on
    an edge), counted in one pass instead of blocks.
    """
    edges = np.histogram_bin_edges(values, bins=nbins)
    v = values.ravel().astype(edges.dtype, copy=False)
    first, last = v.min(), v.max()
    idx = (((v - first) / (last - first)) * nbins).astype(np.intp)
    idx[idx == nbins] -= 1
    idx[v < edges[idx]] -= 1  # numpy's correction within an ulp of an edge
    idx[(v >= edges[idx + 1]) & (idx != nbins - 1)] += 1
    counts = np.bincount(idx, minlength=nbins)
    centers = (edges[:-1] + edges[1:]) / 2.0
    return float(threshold_otsu(hist=(counts, centers)))


def segment(gray: np.ndarray) -> np.ndarray:
    """Separate foreground from background by Otsu's threshold.

    The class that covers most of the image border is the background, so a
    silhouette of either polarity works.

    Parameters
    ----------
    gray : ndarray of shape (rows, cols)

    Returns
    -------
    ndarray of bool, shape (rows, cols)
        The foreground.

    Raises
    ------
    ValueError
        If the image is uniform (no object).
    """
    lo, hi = gray.min(), gray.max()
    if float(hi) <= float(lo):
        raise ValueError("image: no object found (the image is uniform)")
    if not np.any((gray != lo) & (gray != hi)):  # binary
        thr = 0.5 * (lo + hi)
    else:  # numpy's histogram for floats (counted in one pass), one bin per level for integers
        thr = _otsu(gray) if gray.dtype.kind == "f" else threshold_otsu(gray)
    bright = gray > thr
    border = np.concatenate([bright[0], bright[-1], bright[1:-1, 0], bright[1:-1, -1]])
    return ~bright if border.mean() > 0.5 else bright


def outline_from_mask(mask: np.ndarray, *, box=None) -> Outline:
    """Trace the largest connected region of a mask with marching squares.

    Holes are filled; the mask is padded before tracing so that a region
    touching the border still gives a closed outline.

    Parameters
    ----------
    mask : ndarray of bool, shape (rows, cols)
    box : (x0, y0, x1, y1), optional
        The box (end exclusive) of ``mask``'s pixels when they are known to be one
        4-connected region without holes (:attr:`fcgrasp.images.photo.Segmentation.box`):
        the region is traced as it is, without labelling and filling it (the same
        outline, for less).

    Returns
    -------
    Outline

    Raises
    ------
    ValueError
        If the mask is empty or covers the whole image.
    """
    mask = np.asarray(mask, dtype=bool)
    if mask.ndim != 2:
        raise ValueError(f"mask: wrong shape {mask.shape}, expected (rows, cols)")
    if not mask.any():
        raise ValueError("image: no object found in the image")
    if mask.all():
        raise ValueError("image: the whole image is one object (no background)")
    if box is not None:  # one region, no holes: it is its own largest region, filled
        x0, y0, x1, y1 = box
        box = (slice(y0, y1), slice(x0, x1))
        crop = mask[box]
        obj = mask.copy()
        n_objects = 1
    else:
        # only the box of the mask's pixels: every region is in it (a photo's mask is one
        # object in a wide frame)
        rows = np.nonzero(mask.any(axis=1))[0]
        cols = np.nonzero(mask.any(axis=0))[0]
        outer = (slice(rows[0], rows[-1] + 1), slice(cols[0], cols[-1] + 1))
        labels, n = label(mask[outer])
        sizes = np.bincount(labels.ravel())[1:]
        largest = int(np.argmax(sizes)) + 1
        n_objects = int(np.sum(sizes >= max(16, 0.01 * sizes.max())))
        inner = ndimage.find_objects(labels, max_label=largest)[largest - 1]  # its box only
        box = tuple(slice(o.start + i.start, o.start + i.stop) for o, i in zip(outer, inner))
        crop = _fill_holes(labels[inner] == largest)
        obj = np.zeros_like(mask)
        obj[box] = crop
    # marching squares at 0.5 on the padded region: the longest contour of
    # skimage.measure.find_contours, compiled (point for point: tests/images/test_masks.py)
    traced = longest_contour(np.pad(crop, 1))
    if not len(traced):
        raise ValueError("image: no object outline found")
    rc = traced - 1.0 + np.array([box[0].start, box[1].start])
    if np.allclose(rc[0], rc[-1]):
        rc = rc[:-1]
    xy = np.ascontiguousarray(rc[:, ::-1])  # (row, col) -> (x, y)
    return Outline(points=xy, tolerance=PIXEL_TOLERANCE, n_objects=max(n_objects, 1),
                   image_shape=tuple(mask.shape), mask=obj)


def outline_from_array(image) -> Outline:
    """The outline of the largest object in an image array.

    Parameters
    ----------
    image : array_like of shape (rows, cols) or (rows, cols, 3|4)
        A silhouette or an object on a plain background.

    Returns
    -------
    Outline
        ``x`` = column, ``y`` = row.
    """
    return outline_from_mask(segment(to_gray(image)))


def outline_from_image(path) -> Outline:
    """The outline of the largest object in an image file.

    Parameters
    ----------
    path : str or path-like
        A binary silhouette (either polarity) or an object on a plain
        background.

    Returns
    -------
    Outline
    """
    return outline_from_mask(segment(read_image(path)))
