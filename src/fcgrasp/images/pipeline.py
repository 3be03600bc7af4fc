"""From an image (photo or silhouette) to a :class:`~fcgrasp.Contour`: the one pipeline.

Every caller -- ``fcgrasp synth`` and ``eval``, every frame of ``fcgrasp
track``, the API -- goes through :func:`contour_from_array`, so a picture
gives the same object and the same contour whichever command reads it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyefd

from ..checks import non_negative
from ..geometry.contour import Contour
from ..geometry.fourier import DEFAULT_NODES, evaluate_u
from ..geometry.polygon import clean_polygon
from ..io.images import read_color_image
from .photo import COLOUR_THRESHOLD, HEIGHT_THRESHOLD, Segmentation, read_depth, segment_photo
from .morphology import label
from .section import GRASP_HEIGHT
from .silhouette import PIXEL_TOLERANCE, outline_from_mask

__all__ = ["ImageContour", "contour_from_image", "contour_from_array",
           "contour_from_segmentation", "hole_contours",
           "noise_tolerance",
           "frame_arcs", "read_color_image"]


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
        Candidate objects found (``len(objects)``).
    method : str
        Segmentation cue(s) used.
    tolerance : float
        RMS fit tolerance used to choose the harmonics (pixels).
    image_shape : tuple of int
    mask : ndarray of bool
        The traced object, holes filled.
    objects : tuple of Candidate
        Every candidate object, best first (:mod:`fcgrasp.images.objects`).
    chosen : int
        The rank of the traced one.
    unfilled : ndarray of bool or None
        ``mask`` before its holes were filled (its inner boundaries are the holes').
    cut_by_frame : bool
        The object leaves the picture: part of its outline is the image's frame.
    frame_arcs : tuple of (float, float)
        The arcs of ``contour`` on the frame, ``(start, end)`` perimeter fractions
        (``end < start`` wraps through 0); no contact belongs there
        (:func:`frame_arcs`).
    table_residual : float or None
        With depth: the table fit's RMS residual (depth units).
    section_height : float or None
        With depth: the height of the cross-section traced, above the table (depth
        units), for an object tall enough to cut (:func:`~fcgrasp.images.photo.grasp_section`).
    """

    contour: Contour
    outline: np.ndarray
    n_objects: int
    method: str
    tolerance: float
    image_shape: tuple
    mask: np.ndarray
    objects: tuple = ()
    chosen: int = 0
    unfilled: np.ndarray | None = None
    cut_by_frame: bool = False
    frame_arcs: tuple = ()
    table_residual: float | None = None
    section_height: float | None = None


def frame_arcs(contour: Contour, frame, *, tolerance: float = PIXEL_TOLERANCE) -> tuple:
    """The arcs of a traced contour that lie on the frame of the picture.

    Parameters
    ----------
    contour : Contour
        In pixels (``x`` = column, ``y`` = row).
    frame : (x0, y0, x1, y1)
        The searched region, end exclusive; its outline runs half a pixel outside
        the pixel centres (``x = x0 - 0.5``, ...), where marching squares closes a
        region that leaves it.
    tolerance : float
        The fit's RMS tolerance: a point within ``1 + 3 tolerance`` pixels of the
        frame's line is on it.

    Returns
    -------
    tuple of (float, float)
        ``(start, end)`` perimeter fractions, ``end < start`` wrapping through 0;
        empty when the contour stays off the frame.
    """
    x0, y0, x1, y1 = frame
    n = int(max(256, np.ceil(2 * contour.length)))
    p = contour.sample(n)
    d = np.min(np.abs(np.column_stack([p[:, 0] - (x0 - 0.5), p[:, 0] - (x1 - 0.5),
                                       p[:, 1] - (y0 - 0.5), p[:, 1] - (y1 - 0.5)])), axis=1)
    on = d < 1.0 + 3.0 * tolerance
    if not on.any() or on.all():
        return ()
    # runs of samples on the frame, the first run joined to the last through s = 0
    k = int(np.argmin(on))  # a sample off the frame: start there
    rolled = np.roll(on, -k)
    edges = np.diff(np.concatenate(([0], rolled.view(np.int8), [0])))
    starts = np.nonzero(edges == 1)[0]
    ends = np.nonzero(edges == -1)[0]
    return tuple((float(((a + k) % n) / n), float(((b + k) % n) / n))
                 for a, b in zip(starts, ends))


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
                       nodes: int = DEFAULT_NODES, point=None,
                       object_rank: int | None = None,
                       silhouette: bool | None = None,
                       grasp_height: float = GRASP_HEIGHT) -> ImageContour:
    """Segment the object of an image array and fit its contour.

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
    point : (x, y), optional
        Trace the candidate object under this pixel.
    object_rank : int, optional
        Trace the candidate object of this rank (0: the first; see
        :mod:`fcgrasp.images.objects`).
    silhouette : bool, optional
        A silhouette or a photo; by default decided from the image
        (:func:`~fcgrasp.images.photo.segment_photo`).
    grasp_height : float
        With depth: the fraction of the object's height it is traced at
        (:func:`~fcgrasp.images.section.grasp_section`).

    Returns
    -------
    ImageContour
    """
    seg: Segmentation = segment_photo(image, depth=depth, roi=roi,
                                      height_threshold=height_threshold,
                                      colour_threshold=colour_threshold, point=point,
                                      object_rank=object_rank, silhouette=silhouette,
                                      grasp_height=grasp_height)
    return contour_from_segmentation(seg, harmonics=harmonics, nodes=nodes)


def contour_from_segmentation(seg: Segmentation, *, harmonics: int | None = None,
                              nodes: int = DEFAULT_NODES) -> ImageContour:
    """The second half of :func:`contour_from_array`: trace a segmentation's object, fit it.

    Parameters
    ----------
    seg : Segmentation
        From :func:`~fcgrasp.images.photo.segment_photo`.
    harmonics, nodes
        As :func:`contour_from_array`'s.

    Returns
    -------
    ImageContour
    """
    outline = outline_from_mask(seg.mask, box=seg.box)
    tol = noise_tolerance(outline.points) if harmonics is None else PIXEL_TOLERANCE
    contour = Contour.from_points(outline.points, harmonics=harmonics, tolerance=tol,
                                  nodes=nodes)
    arcs = frame_arcs(contour, seg.frame, tolerance=tol) if seg.cut_by_frame else ()
    return ImageContour(contour=contour, outline=outline.points, n_objects=seg.n_objects,
                        method=seg.method, tolerance=tol, image_shape=tuple(seg.mask.shape),
                        mask=seg.mask, objects=seg.objects, chosen=seg.chosen,
                        unfilled=seg.unfilled, cut_by_frame=seg.cut_by_frame,
                        frame_arcs=arcs, table_residual=seg.table_residual,
                        section_height=seg.section_height)


def hole_contours(traced: ImageContour, *, min_width: float = 0.0) -> tuple:
    """The holes of a traced object as contours, those at least ``min_width`` wide.

    A hole is a connected region inside the object's outline that is not object
    (``traced.mask & ~traced.unfilled``); its width is the diameter of the
    largest disk inside it, so a finger or jaw of that width can enter it.
    Each is fitted as :func:`contour_from_array` fits the outline (harmonics
    against its own noise), in pixels ``(x, y)``.

    Parameters
    ----------
    traced : ImageContour
    min_width : float
        Pixels.

    Returns
    -------
    tuple of Contour
        Largest first.
    """
    from scipy import ndimage

    non_negative(min_width, "min_width")
    if traced.unfilled is None:
        return ()
    holes = traced.mask & ~traced.unfilled
    labels, n = label(holes)
    out = []
    for k in range(1, n + 1):
        region = labels == k
        box = ndimage.find_objects(region.astype(np.int8))[0]
        padded = np.pad(region[box], 1)
        width = 2.0 * float(ndimage.distance_transform_edt(padded).max())
        if region.sum() < 16 or width < max(min_width, 2.0):
            continue
        outline = outline_from_mask(region)
        tol = noise_tolerance(outline.points)
        out.append((region.sum(), Contour.from_points(outline.points, tolerance=tol)))
    return tuple(c for _, c in sorted(out, key=lambda t: -t[0]))


def contour_from_image(path, *, depth=None, roi=None, harmonics: int | None = None,
                       height_threshold: float = HEIGHT_THRESHOLD,
                       colour_threshold: float = COLOUR_THRESHOLD, point=None,
                       object_rank: int | None = None,
                       grasp_height: float = GRASP_HEIGHT) -> ImageContour:
    """:func:`contour_from_array` on an image file; ``depth`` may be a path or an array."""
    img = read_color_image(path)
    if depth is not None and not isinstance(depth, np.ndarray):
        depth = read_depth(depth, img.shape[:2])
    return contour_from_array(img, depth=depth, roi=roi, harmonics=harmonics,
                              height_threshold=height_threshold,
                              colour_threshold=colour_threshold, point=point,
                              object_rank=object_rank, grasp_height=grasp_height)
