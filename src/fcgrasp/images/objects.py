"""Which region of a segmented image is the object: candidates, an objectness prior, a choice.

Every connected region of a segmentation's foreground that is large enough is a
:class:`Candidate`. Padding -- the constant fill (black or white) that a
rotated, shifted crop brings into the frame -- is no photograph of anything and
is dropped: a region that touches the frame and has no sensor noise (more than
half its pixels at exactly one colour). The others are ranked:

1. regions wholly inside the frame before those that touch it (walls, a floor,
   an object cut by the frame: :attr:`Candidate.cut_by_frame`), which are
   taken only when nothing is wholly in view;
2. within each, by the **objectness** score, a product of factors in ``[0, 1]``
   (:func:`objectness`):

   * ``centre = exp(-2 d^2)``, ``d`` the distance of the region's centroid from
     the image centre over half the image diagonal (a camera is pointed at what
     it is to grasp);
   * ``compact``: the region's solidity, area over its convex hull's area;
   * ``thick = sqrt(w / r_area)``, ``w = 2 area / perimeter`` the region's mean
     width, ``r_area = sqrt(area / pi)`` (1 for a disc, small for a thin strand
     such as a cable or a crease);
   * ``size = sqrt(area / largest area)`` of its kind (whole or cut; a speck is no
     object);
   * ``inside``: the fraction of the region's boundary that is not on the frame;
   * ``above``: where depth exists, the fraction of the region standing above
     the table (a shadow or a print on the table has none); 1 without depth.

``--point X,Y`` chooses the candidate under a pixel and ``--object K`` the
``K``-th by rank (:func:`choose`). The hull's area and the strands' distance transforms
are compiled (:mod:`fcgrasp._kernels.masks`). Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from .._kernels.masks import hull_area2, squared_distance
from .morphology import label

__all__ = ["Candidate", "candidates", "objectness", "choose", "prune_strands", "STRAND_FRACTION"]

#: A strand is thinner than this fraction of the region's thickest part (the radius of its
#: largest inscribed disc): a cable hanging off headphones, not a spoon's handle.
STRAND_FRACTION = 0.2


@dataclass(frozen=True)
class Candidate:
    """One region an image's object may be.

    Attributes
    ----------
    rank : int
        0 for the first choice (module docstring).
    label : int
        Its label in the segmentation's label image.
    box : tuple of int
        ``(x0, y0, x1, y1)`` in pixels, ``x`` = column, ``y`` = row, end exclusive.
    area : int
        Pixels.
    score : float
        The objectness prior, in ``[0, 1]`` (:func:`objectness`).
    cut_by_frame : bool
        It touches the image frame.
    factors : dict
        The score's factors (``centre``, ``compact``, ``thick``, ``size``, ``inside``,
        ``above``).
    """

    rank: int
    label: int
    box: tuple
    area: int
    score: float
    cut_by_frame: bool
    factors: dict

    def to_json(self) -> dict:
        return {"rank": self.rank, "box": list(self.box), "area": self.area,
                "score": round(self.score, 4), "cut_by_frame": self.cut_by_frame,
                **{k: round(v, 4) for k, v in self.factors.items()}}


def _frame_edges(region: np.ndarray, box, shape) -> int:
    """Pixel edges of ``region`` (a crop at ``box`` of an image of ``shape``) on the frame."""
    rows, cols = shape
    n = 0
    if box[0].start == 0:
        n += int(region[0].sum())
    if box[0].stop == rows:
        n += int(region[-1].sum())
    if box[1].start == 0:
        n += int(region[:, 0].sum())
    if box[1].stop == cols:
        n += int(region[:, -1].sum())
    return n


def _perimeter_edges(region: np.ndarray) -> int:
    """Pixel edges between ``region`` and the rest, the frame counted as outside."""
    p = np.pad(region, 1)
    return int(np.sum(p[1:] != p[:-1]) + np.sum(p[:, 1:] != p[:, :-1]))


def _is_padding(values: np.ndarray) -> bool:
    """No sensor noise: more than half the pixels at exactly the median colour."""
    if values.size == 0:
        return False
    med = np.median(values, axis=0)
    return bool(np.mean(np.all(values == med, axis=-1)) > 0.5)


def _hull_area(region: np.ndarray) -> float:
    """Area of the convex hull of a region's pixels (as unit squares): the hull of the
    outer corners of each row's first and last pixel (Andrew's monotone chain, compiled:
    :func:`fcgrasp._kernels.masks.hull_area2`, exact in integers)."""
    rows = np.nonzero(region.any(axis=1))[0]
    first = np.argmax(region[rows], axis=1)
    last = region.shape[1] - 1 - np.argmax(region[rows, ::-1], axis=1)
    pts = np.concatenate([np.column_stack([first, rows]), np.column_stack([first, rows + 1]),
                          np.column_stack([last + 1, rows]), np.column_stack([last + 1, rows + 1])])
    # the distinct corners sorted by x, then y (np.unique(..., axis=0)'s order), by one sort
    # of the integer keys x * (rows + 1) + y, 0 <= y <= rows
    span = region.shape[0] + 1
    keys = np.unique(pts[:, 0].astype(np.int64) * span + pts[:, 1])
    return 0.5 * float(hull_area2(np.column_stack([keys // span, keys % span])))


def objectness(region: np.ndarray, box, shape, *, above=None, largest: float | None = None) -> dict:
    """The factors of the objectness prior of one region (module docstring).

    Parameters
    ----------
    region : ndarray of bool
        The region inside its box ``box`` (a pair of slices) of an image of ``shape``.
    above : ndarray of bool, optional
        The same box of the depth cue's raised pixels.
    largest : float, optional
        The largest candidate's area (default this one's).

    Returns
    -------
    dict
        ``centre``, ``compact``, ``thick``, ``size``, ``inside``, ``above`` and their
        product ``score``.
    """
    rows, cols = shape
    area = float(region.sum())
    yy, xx = np.nonzero(region)
    cy, cx = yy.mean() + box[0].start, xx.mean() + box[1].start
    d = np.hypot(cx - (cols - 1) / 2, cy - (rows - 1) / 2) / (0.5 * np.hypot(rows, cols))
    centre = float(np.exp(-2.0 * d * d))
    compact = float(min(1.0, area / max(_hull_area(region), 1.0)))
    edges = _perimeter_edges(region)
    # mean width 2A/P over the radius of the disc of the same area: 1 for a disc (a pixel
    # outline is 4/pi times as long as the curve it follows)
    width = 2.0 * area / (np.pi / 4.0 * max(edges, 1))
    thick = float(min(1.0, np.sqrt(width / np.sqrt(area / np.pi))))
    size = float(np.sqrt(area / max(largest or area, area)))
    inside = 1.0 - _frame_edges(region, box, shape) / max(edges, 1)
    up = 1.0 if above is None else float(above[region].mean())
    f = {"centre": centre, "compact": compact, "thick": thick, "size": size, "inside": inside,
         "above": up}
    f["score"] = float(np.prod(list(f.values())))
    return f


def candidates(mask: np.ndarray, *, image=None, above=None, min_size: int = 16):
    """The candidate objects of a foreground mask, ranked (module docstring).

    Parameters
    ----------
    mask : ndarray of bool, shape (rows, cols)
    image : ndarray of shape (rows, cols, 3) or (rows, cols), optional
        The photo: padding (noise-free regions at the frame) is told by it.
    above : ndarray of bool, shape (rows, cols), optional
        The depth cue's raised pixels.
    min_size : int
        Smaller regions are no candidates.

    Returns
    -------
    labels : ndarray of int, shape (rows, cols)
    found : tuple of Candidate
        Best first; empty if nothing is large enough.
    """
    labels, n = label(mask)
    if n == 0:
        return labels, ()
    sizes = np.bincount(labels.ravel(), minlength=n + 1)
    boxes = ndimage.find_objects(labels)
    rows, cols = mask.shape
    found = []
    largest = float(sizes[1:].max())
    for k in range(1, n + 1):
        if sizes[k] < min_size:
            continue
        box = boxes[k - 1]
        region = labels[box] == k
        cut = (box[0].start == 0 or box[1].start == 0 or box[0].stop == rows
               or box[1].stop == cols)
        if cut and image is not None:
            pix = np.asarray(image)[box][region]
            if _is_padding(pix.reshape(pix.shape[0], -1)):
                continue
        f = objectness(region, box, mask.shape, above=None if above is None else above[box],
                       largest=largest)
        score = f.pop("score")
        found.append((cut, -score, k, box, f, score))
    for kind in (False, True):  # size among the regions of the same kind
        areas = [float(sizes[t[2]]) for t in found if t[0] == kind]
        for i, t in enumerate(found):
            if t[0] == kind:
                old = t[4]["size"]
                new = float(np.sqrt(sizes[t[2]] / max(areas)))
                score = t[5] / max(old, 1e-12) * new
                found[i] = (t[0], -score, t[2], t[3], {**t[4], "size": new}, score)
    found.sort(key=lambda t: t[:3])
    out = tuple(Candidate(rank=i, label=k, box=(box[1].start, box[0].start, box[1].stop,
                                                box[0].stop),
                          area=int(sizes[k]), score=score, cut_by_frame=cut, factors=f)
                for i, (cut, _, k, box, f, score) in enumerate(found))
    return labels, out


def choose(labels: np.ndarray, found, *, point=None, object_rank=None):
    """The chosen candidate: under ``point`` (x, y pixels), the ``object_rank``-th, or the first.

    Raises
    ------
    ValueError
        Naming ``point`` or ``object_rank`` when no candidate is there.
    """
    if point is not None and object_rank is not None:
        raise ValueError("point: give either a point or an object rank, not both")
    if not found:
        raise ValueError("image: no object found")
    if object_rank is not None:
        if not 0 <= object_rank < len(found):
            raise ValueError(f"object_rank: there are {len(found)} candidate objects "
                             f"(ranks 0 to {len(found) - 1}), got {object_rank}")
        return found[object_rank]
    if point is not None:
        x, y = (int(round(float(v))) for v in point)
        rows, cols = labels.shape
        if not (0 <= x < cols and 0 <= y < rows):
            raise ValueError(f"point: ({x}, {y}) is outside the image ({cols} x {rows})")
        k = int(labels[y, x])
        for c in found:
            if c.label == k:
                return c
        raise ValueError(f"point: ({x}, {y}) is on no candidate object "
                         f"({len(found)} found)")
    return found[0]


def prune_strands(region: np.ndarray) -> np.ndarray:
    """``region`` without the strands thinner than :data:`STRAND_FRACTION` of its thickest part.

    An opening by a disc of that radius removes them; its largest piece, grown
    back by the radius within ``region``, keeps the rest's edges and corners.
    Regions thinner than 3 px at their thickest are returned as they are. The
    work is done on the region's bounding box (morphology is local): the same
    answer, at the cost of the object, not of the image.
    """
    box = ndimage.find_objects(region.astype(np.int8))
    if not box or box[0] is None:
        return region
    (r0, r1), (c0, c1) = ((sl.start, sl.stop) for sl in box[0])
    out = np.zeros_like(region)
    out[r0:r1, c0:c1] = _prune(region[r0:r1, c0:c1])
    return out


def _prune(region: np.ndarray) -> np.ndarray:
    # the squared distance of each pixel to the background, outside the box being background
    # (exact integers, :func:`fcgrasp._kernels.masks.squared_distance`: the distances of
    # scipy's distance_transform_edt squared; d <= k is d^2 <= k^2 for integer k)
    inside = squared_distance(np.pad(region, 1))
    r = STRAND_FRACTION * float(np.sqrt(float(inside.max())))
    if r < 1.5:
        return region
    k = int(round(r))
    kk = k * k
    # the opening by the disc x^2 + y^2 <= k^2, by exact distance transforms: a pixel
    # stays in the erosion when no background pixel is within k of it, and is in the
    # dilation of a set when one of its pixels is (the same sets as binary_opening with
    # that disc, in time linear in the pixels instead of their number times the disc's).
    # The erosion is the distance above, padded: the nearest background of a pixel is
    # the same however wide the background around the box
    pad = k + 2
    eroded = np.pad(inside > kk, pad - 1)
    opened = (squared_distance(~eroded) <= kk)[pad:-pad, pad:-pad]
    lab, n = label(opened)
    if n == 0:
        return region
    sizes = np.bincount(lab.ravel())[1:]
    core = lab == (int(np.argmax(sizes)) + 1)
    grown = (squared_distance(~core) <= kk) & region
    lab, n = label(grown)
    if n > 1:  # the grown core hangs together; bits of strand beside it do not
        sizes = np.bincount(lab[core])
        grown = lab == int(np.argmax(sizes))
    return grown
