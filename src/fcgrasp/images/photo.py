"""One object on a plain background: photos from a camera over a table.

Two cues, each optional, combined:

* **colour** -- on white paper an object is darker or more coloured than the
  paper: the channel ``max(1 - value, saturation)`` (HSV) is thresholded
  (Otsu) to find the paper (the largest bright, unsaturated region, holes
  filled); over the whole view the channel is compared with the paper's own
  smooth shading (a robust quadratic fit fitted on the paper), so that thin and
  pale objects show; strong differences seed regions that weaker ones grow
  (hysteresis);
* **depth** -- a depth image of the same size: the table is fitted robustly
  as a smooth surface (:func:`table_fit`: Tukey-biweight IRLS of a cubic in the
  pixel coordinates, starting in the middle of the view; a real table through a
  real lens is not a plane to better than centimetres), and what stands above
  it by more than a few noise levels is object. This is what separates a
  white box on white paper. Raised surfaces that reach the border (walls) are
  dropped, cut off from an object standing at their foot where the depth
  steps between them.

The cues' regions are candidates (:mod:`fcgrasp.images.objects`: padding dropped,
ranked by an objectness prior, ``point``/``object_rank`` choose); the chosen one's
edge is put on the image's edge by a seeded watershed
(:mod:`fcgrasp.images.refine`), its strands are pruned, and its holes are kept
apart (``Segmentation.unfilled``) before they are filled.

Binary silhouettes (two grey levels, either polarity), and two-tone ones whose
other levels are only their soft edges (the anti-aliasing of a rendered frame,
the ringing of a compressed video), go straight through
:func:`fcgrasp.images.silhouette.segment`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ..checks import boolean, in_range, integer, non_negative, points, positive
from ..io.images import decode_image
from .colour import colour_cue
from .morphology import dilate, label, opening
from .section import GRASP_HEIGHT, grasp_section
from .silhouette import _fill_holes, _reaching_border, segment, to_gray

__all__ = ["Segmentation", "segment_photo", "table_fit", "TableFit", "table_height", "read_depth",
           "parse_roi", "check_thresholds", "HEIGHT_THRESHOLD", "COLOUR_THRESHOLD"]

#: Depth cue: what stands above the table by more than this many noise levels is object.
HEIGHT_THRESHOLD = 8.0

#: Colour cue: what differs from the paper's shading by more than this many noise
#: levels is object.
COLOUR_THRESHOLD = 6.0

#: Depth cue: a jump of this many height thresholds between raised neighbours
#: separates two surfaces (an object from a wall behind it); walls and slanted
#: faces seen from above rise by 1-4 noise levels per pixel.
STEP_FACTOR = 3.0

#: Two-tone silhouettes (:func:`_two_tone`): a pixel within this fraction of the grey
#: range from the darkest or the brightest level is at that level ...
TWO_TONE_BAND = 0.1
#: ... the others are edges, with both levels within this many pixels (an 8 x 8 block
#: of a compressed video rings about half a block) ...
TWO_TONE_REACH = 4
#: ... and at most this fraction of the image is edges.
TWO_TONE_EDGES = 0.1

#: Smallest object accepted, as a fraction of the image (or ROI) area.
MIN_OBJECT_FRACTION = 2e-4



@dataclass(frozen=True)
class Segmentation:
    """The object mask of a photo, the other candidates, and how it was found.

    Attributes
    ----------
    mask : ndarray of bool, shape (rows, cols)
        The chosen object, holes filled (full image size).
    n_objects : int
        Candidate objects found (``len(objects)``).
    method : str
        ``"silhouette"``, ``"colour"``, ``"depth"`` or ``"colour+depth"``.
    objects : tuple of Candidate
        Every candidate, best first (:mod:`fcgrasp.images.objects`), boxes in the
        searched region's pixels.
    chosen : int
        The rank of the object in ``mask``.
    unfilled : ndarray of bool, shape (rows, cols)
        ``mask`` before its holes were filled: its inner boundaries are the holes'.
    cut_by_frame : bool
        The object touches the frame of the searched region (the image or the ROI):
        part of it is out of view, and its outline there is the frame's, not its own.
    frame : tuple of int
        ``(x0, y0, x1, y1)`` of the searched region.
    table_residual : float or None
        With depth: the RMS residual of the table fit's inliers (depth units).
    section_height : float or None
        With depth, for an object tall enough to cut: the height above the table of
        the cross-section ``mask`` is (:func:`grasp_section`, depth units); ``None``
        when ``mask`` is the whole object seen from above.
    box : tuple of int or None
        ``(x0, y0, x1, y1)``, end exclusive, of ``mask``'s pixels, which are one
        4-connected region without holes (as :func:`segment_photo` makes it: the outline
        traces it without labelling it, :func:`~fcgrasp.images.silhouette.outline_from_mask`);
        ``None`` when not known.
    """

    mask: np.ndarray
    n_objects: int
    method: str
    objects: tuple = ()
    chosen: int = 0
    unfilled: np.ndarray | None = None
    cut_by_frame: bool = False
    frame: tuple = (0, 0, 0, 0)
    table_residual: float | None = None
    section_height: float | None = None
    box: tuple | None = None


def _box_of(mask: np.ndarray, offset=(0, 0)) -> tuple:
    """``(x0, y0, x1, y1)``, end exclusive, of a mask's pixels, shifted by ``(x, y)`` offset."""
    rows = np.nonzero(mask.any(axis=1))[0]
    cols = np.nonzero(mask.any(axis=0))[0]
    return (int(cols[0]) + offset[0], int(rows[0]) + offset[1], int(cols[-1]) + 1 + offset[0],
            int(rows[-1]) + 1 + offset[1])


def parse_roi(roi, shape) -> tuple[slice, slice]:
    """Validate a region of interest ``(x0, y0, x1, y1)`` in pixels; returns (rows, cols) slices.

    Raises
    ------
    ValueError
        If it is not four numbers, is empty, or lies outside the image.
    """
    try:
        x0, y0, x1, y1 = (int(round(float(v))) for v in roi)
    except (TypeError, ValueError):
        raise ValueError(f"roi: expected X0,Y0,X1,Y1, got {roi!r}") from None
    rows, cols = shape[:2]
    if not (0 <= x0 < x1 <= cols and 0 <= y0 < y1 <= rows):
        raise ValueError(f"roi: ({x0}, {y0}, {x1}, {y1}) is empty or outside the image "
                         f"(x in [0, {cols}], y in [0, {rows}])")
    if x1 - x0 < 8 or y1 - y0 < 8:
        raise ValueError(f"roi: ({x0}, {y0}, {x1}, {y1}) is smaller than 8 x 8 pixels")
    return slice(y0, y1), slice(x0, x1)


def read_depth(path, shape) -> np.ndarray:
    """Read a depth image (e.g. the Cornell ``.tiff``) of the given ``(rows, cols)``.

    Raises
    ------
    ValueError
        If it cannot be read, is not 2-D, or its size differs from the photo's.
    """
    depth = np.asarray(decode_image(path, name="depth"), dtype=float)
    if depth.ndim == 3 and depth.shape[2] == 1:
        depth = depth[..., 0]
    if depth.ndim != 2:
        raise ValueError(f"depth: expected a 2-D depth image, got shape {depth.shape}")
    if depth.shape != tuple(shape[:2]):
        raise ValueError(f"depth: size {depth.shape[1]}x{depth.shape[0]} differs from the "
                         f"photo's {shape[1]}x{shape[0]}")
    return depth


@dataclass(frozen=True)
class TableFit:
    """The table under a depth image: a smooth surface fitted robustly.

    Attributes
    ----------
    height : ndarray of float, shape (rows, cols)
        ``(table - depth) / noise``: positive towards the camera; NaN where the
        depth is invalid.
    noise : float
        The inliers' robust spread (1.4826 MAD), depth units.
    residual : float
        RMS of the inliers' residuals, depth units.
    inliers : float
        Fraction of the fitted pixels on the table (weight > 0).
    iterations : int
        Reweighting steps to convergence.
    coefficients : ndarray of shape (10,)
        The cubic's coefficients (about the fitted pixels' median depth).
    """

    height: np.ndarray
    noise: float
    residual: float
    inliers: float
    iterations: int
    coefficients: np.ndarray


#: Tukey's biweight constant (95% efficiency at Gaussian noise).
TUKEY_C = 4.685

#: The cubic's monomials ``x^i y^j``, ``i + j <= 3``.
_POWERS = ((0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2), (3, 0), (2, 1), (1, 2), (0, 3))


def table_fit(depth: np.ndarray, *, region=None, start=None, samples: int = 6000,
              max_iter: int = 100) -> TableFit:
    """Fit the table under a depth image (an M-estimate with a defined start).

    Parameters
    ----------
    depth : ndarray of shape (rows, cols)
        Depth (distance from the camera); non-finite or non-positive pixels are
        ignored.
    region : ndarray of bool, shape (rows, cols), optional
        Where the table may be; default everywhere.
    start : ndarray of bool, shape (rows, cols), optional
        The pixels of the start fit; default the middle of the view (the central
        60% in each direction), where the camera looks at the table.
    samples : int
        About this many pixels, a regular subsample, are fitted.
    max_iter : int
        Reweighting steps at most.

    Returns
    -------
    TableFit

    Notes
    -----
    The table is fitted as a smooth surface, not a plane: the depth of a real
    table seen through a real lens departs from a plane by centimetres (the
    Cornell photos: RMS 3-4 cm for a plane, 1 mm MAD for this fit). A cubic in
    the pixel coordinates is fitted by least squares to the start pixels; then
    iteratively reweighted least squares with Tukey's biweight at ``TUKEY_C
    sigma`` (objects, walls and the floor get weight 0), ``sigma`` the MAD of
    the start's residuals, then of the current inliers', runs until the
    surface moves by less than
    ``1e-2 sigma``. The weights are smooth in the residuals, so the fit has one
    answer near its start, unlike hard trimming, which can cycle between inlier
    sets; the result does not depend on where in the table the start lies.
    """
    rows, cols = depth.shape
    ok = np.isfinite(depth) & (depth > 0)
    valid = ok if region is None else ok & region
    step = max(1, int(np.sqrt(rows * cols / samples)))
    sub = valid[::step, ::step]
    if sub.sum() < 100:
        raise ValueError("depth: fewer than 100 valid pixels")
    yy, xx = np.nonzero(sub)
    yy = yy * step
    xx = xx * step
    x = xx / cols - 0.5
    y = yy / rows - 0.5
    z0 = float(np.median(depth[yy, xx]))
    z = depth[yy, xx] - z0  # about the table's level: the normal equations stay well conditioned
    floor = 1e-9 * max(abs(z0), 1e-300)  # below this, differences are rounding, not noise
    xp = np.vstack([np.ones_like(x), x, x * x, x * x * x])
    yp = np.vstack([np.ones_like(y), y, y * y, y * y * y])
    At = np.vstack([xp[i] * yp[j] for i, j in _POWERS])  # (10, n)
    if start is None:
        first = (np.abs(x) < 0.3) & (np.abs(y) < 0.3)
    else:
        first = np.asarray(start, dtype=bool)[yy, xx]
    if first.sum() < 20:
        first = np.ones(z.size, dtype=bool)
    Ak = At[:, first]
    coef = np.linalg.lstsq(Ak @ Ak.T, Ak @ z[first], rcond=None)[0]
    r = z - coef @ At
    rk = r[first]
    sigma = max(1.4826 * float(np.median(np.abs(rk - np.median(rk)))), floor)
    it = 0
    for it in range(1, max_iter + 1):
        if it > 1:  # the scale of the current inliers' residuals
            ri = r[np.abs(r) < TUKEY_C * sigma]
            sigma = max(1.4826 * float(np.median(np.abs(ri - np.median(ri)))), floor)
        u = r / (TUKEY_C * sigma)
        w = np.where(np.abs(u) < 1.0, (1.0 - u * u) ** 2, 0.0)
        Aw = At * w
        new = np.linalg.lstsq(Aw @ At.T, Aw @ z, rcond=None)[0]
        moved = float(np.max(np.abs((new - coef) @ At)))
        coef = new
        r = z - coef @ At
        if moved < 1e-2 * sigma:
            break
    inl = np.abs(r) < TUKEY_C * sigma
    ri = r[inl]
    noise = max(1.4826 * float(np.median(np.abs(ri - np.median(ri)))), floor)
    # the cubic on the whole grid as (rows x 4) @ C @ (4 x cols): C[j, i] multiplies v^j u^i
    cmat = np.zeros((4, 4))
    for c, (i, j) in zip(coef, _POWERS):
        cmat[j, i] = c
    gu = (np.arange(cols) / cols - 0.5)[:, None] ** np.arange(4)
    gv = (np.arange(rows) / rows - 0.5)[:, None] ** np.arange(4)
    height = (gv @ cmat @ gu.T - (depth - z0)) / noise
    height[~ok] = np.nan
    return TableFit(height=height, noise=noise, residual=float(np.sqrt(np.mean(ri * ri))),
                    inliers=float(inl.mean()), iterations=it, coefficients=coef)


def table_height(depth: np.ndarray, *, region=None, samples: int = 6000):
    """Height above the table, in units of the table fit's noise (:func:`table_fit`).

    Returns
    -------
    height : ndarray of shape (rows, cols)
        ``(table - depth) / noise``: positive towards the camera; NaN where the
        depth is invalid.
    inliers : float
        Fraction of the fitted pixels on the table.
    """
    fit = table_fit(depth, region=region, samples=samples)
    return fit.height, fit.inliers


def _walls(above: np.ndarray, height: np.ndarray, step: float) -> np.ndarray:
    """The raised surfaces of ``above`` that reach the border (walls), cut off at depth steps.

    Where an object stands against another raised surface that reaches the
    border (a box in front of a wall) the two touch in the image but the depth
    jumps between them. Pixels that lie ``step`` or more below a raised
    4-neighbour are cut (the far side of the jump; the object's edge is kept)
    before the components reaching the border are found; the cut pixels that
    hang together with them go with them.
    """
    h = np.where(above, height, -1e300)
    low = np.zeros_like(above)
    low[1:] |= h[:-1] - h[1:] >= step
    low[:-1] |= h[1:] - h[:-1] >= step
    low[:, 1:] |= h[:, :-1] - h[:, 1:] >= step
    low[:, :-1] |= h[:, 1:] - h[:, :-1] >= step
    low &= above
    walls = above & ~_off_border(above & ~low) & ~low
    # the cut pixels that hang together with a wall go with it (a face rising by more
    # than `step` per pixel is cut all along); the object's near side was never cut
    labels, n = label(walls | low)
    if n == 0:
        return walls
    of_wall = np.zeros(n + 1, dtype=bool)
    of_wall[labels[walls]] = True
    of_wall[0] = False
    return of_wall[labels]


def _off_border(mask: np.ndarray) -> np.ndarray:
    """``mask`` without its components that touch the border (walls, the world around)."""
    labels, n = label(mask)
    if n == 0:
        return mask
    return ~_reaching_border(labels, n, background=True)[labels]


def _two_tone(gray: np.ndarray, lo: float, hi: float) -> bool:
    """A silhouette with soft edges: two grey levels and, between them, only their edges.

    Every pixel is within :data:`TWO_TONE_BAND` of the range from the darkest or
    the brightest level, except pixels that have both levels within
    :data:`TWO_TONE_REACH` pixels: the anti-aliased edge of a rendered frame, the
    ringing of a compressed one. A photo fails at once: its paper's shading,
    texture and noise are neither level, far from any edge.
    """
    if not hi > lo:
        return False
    band = TWO_TONE_BAND * (float(hi) - float(lo))
    low = gray <= lo + band
    high = gray >= hi - band
    between = ~(low | high)
    if between.mean() > TWO_TONE_EDGES:
        return False
    if not between.any():
        return True
    # only around the edges: their box, widened by the reach
    r = TWO_TONE_REACH
    rows = np.nonzero(np.any(between, axis=1))[0]
    cols = np.nonzero(np.any(between, axis=0))[0]
    box = (slice(max(rows[0] - r, 0), rows[-1] + r + 1),
           slice(max(cols[0] - r, 0), cols[-1] + r + 1))
    near_low = ndimage.maximum_filter(low[box].view(np.uint8), size=2 * r + 1)
    near_high = ndimage.maximum_filter(high[box].view(np.uint8), size=2 * r + 1)
    return not np.any(between[box] & ~(near_low.view(bool) & near_high.view(bool)))


def check_thresholds(*, height_threshold=HEIGHT_THRESHOLD, colour_threshold=COLOUR_THRESHOLD):
    """Raise ``ValueError`` naming the threshold that is not a positive finite number."""
    positive(height_threshold, "height_threshold")
    positive(colour_threshold, "colour_threshold")


def _depth_cue(depth, rs, cs, height_threshold):
    """The depth cue: raised pixels off the border (walls cut off), and the table fit."""
    fit = table_fit(depth)
    h = np.nan_to_num(fit.height[rs, cs], nan=0.0)
    above = h > height_threshold
    above &= ~_walls(above, h, STEP_FACTOR * height_threshold)
    above = _off_border(opening(above, 2))
    return above, fit


def _grown(weak, strong):
    """The components of ``weak`` that hold a ``strong`` pixel (hysteresis)."""
    lab, n = label(weak)
    if n == 0:
        return weak
    hit = np.zeros(n + 1, dtype=bool)
    hit[lab[strong & weak]] = True
    hit[0] = False
    return hit[lab]


def _placed(obj, shape, rs, cs):
    """The object of a searched region in the whole image: strands pruned, its holes filled
    (and before), whether it touches the region's frame, and its box in the image."""
    from .objects import prune_strands

    box = ndimage.find_objects(obj.astype(np.int8))[0]
    obj_box = prune_strands(obj[box])
    unfilled = np.zeros(shape, dtype=bool)
    unfilled[rs, cs][box] = obj_box
    full = np.zeros(shape, dtype=bool)
    full[rs, cs][box] = _fill_holes(obj_box)
    sr, sc = full[rs, cs].shape
    cut = bool(box[0].start == 0 or box[1].start == 0 or box[0].stop == sr or box[1].stop == sc)
    return full, unfilled, cut, _box_of(obj_box, (cs.start + box[1].start,
                                                  rs.start + box[0].start))


def segment_photo(image, *, depth=None, roi=None, height_threshold: float = HEIGHT_THRESHOLD,
                  colour_threshold: float = COLOUR_THRESHOLD, colour_floor: float = 0.05,
                  point=None, object_rank=None, silhouette: bool | None = None,
                  grasp_height: float = GRASP_HEIGHT) -> Segmentation:
    """Segment the object of a photo (plain background), optionally with depth.

    Parameters
    ----------
    image : array_like of shape (rows, cols) or (rows, cols, 3|4)
    depth : ndarray of shape (rows, cols), optional
        Depth image of the same size (see :func:`table_fit`).
    roi : (x0, y0, x1, y1), optional
        Only this region is searched (pixels, x = column, y = row).
    height_threshold : float
        Depth cue: what stands above the table by more than this many noise
        levels is object.
    colour_threshold : float
        Colour cue: what differs from the paper's shading by more than this many
        noise levels seeds an object (half as much grows it).
    colour_floor : float
        ... and by at least this much.
    point : (x, y), optional
        Take the candidate under this pixel (:func:`fcgrasp.images.objects.choose`).
    object_rank : int, optional
        Take the candidate of this rank (0: the first).
    silhouette : bool, optional
        Whether the image is a silhouette (two grey levels, or two with soft
        edges: :func:`~fcgrasp.images.silhouette.segment`) or a photo (the cues);
        by default decided from the image (region). Tracking decides it on a
        whole frame and keeps it for the regions it searches after
        (:mod:`fcgrasp.tracking.frames`). Not with ``depth``.
    grasp_height : float
        With depth: the object is traced at this fraction of its height, where its
        gripper closes (:func:`~fcgrasp.images.section.grasp_section`); 0: the whole
        object seen from above.

    Returns
    -------
    Segmentation

    Raises
    ------
    ValueError
        If no object is found, or the whole image (region) is one object, or no
        candidate is at ``point`` or of rank ``object_rank``.
    """
    from .objects import candidates, choose
    from .refine import refine

    check_thresholds(height_threshold=height_threshold, colour_threshold=colour_threshold)
    non_negative(colour_floor, "colour_floor")
    in_range(grasp_height, "grasp_height", 0.0, 1.0)
    if object_rank is not None:
        integer(object_rank, "object_rank", low=0)
    if point is not None:
        point = points(point, "point", shape=(2,))
    if silhouette is not None:
        boolean(silhouette, "silhouette")
        if silhouette and depth is not None:
            raise ValueError("silhouette: a silhouette has no depth; give one or the other")
    img = np.asarray(image)
    rgb8 = img.ndim == 3 and img.shape[2] in (3, 4) and img.dtype == np.uint8
    gray = None if rgb8 else to_gray(img, "image")  # an 8-bit colour image needs none
    rows, cols = img.shape[:2]
    rs, cs = (slice(0, rows), slice(0, cols)) if roi is None else parse_roi(roi, (rows, cols))
    if depth is not None:
        depth = np.asarray(depth, dtype=float)
        if depth.shape != (rows, cols):
            raise ValueError(f"depth: size {depth.shape[1]}x{depth.shape[0]} differs from the "
                             f"photo's {cols}x{rows}")
    sub_img = img[rs, cs]
    # 8-bit colour: only to tell binary images, the channels' sum (exact in 16 bits) there
    sub_gray = (sub_img[..., 0].astype(np.uint16) + sub_img[..., 1] + sub_img[..., 2] if rgb8
                else gray[rs, cs])
    lo, hi = float(sub_gray.min()), float(sub_gray.max())
    if silhouette is None:
        binary = not np.any((sub_gray != lo) & (sub_gray != hi))
        silhouette = depth is None and (binary or _two_tone(sub_gray, lo, hi))
    above = fit = None
    if silhouette:
        # two grey levels, or two with soft edges (a rendered or compressed frame)
        mask = segment(sub_gray)
        strong = background = None
        method = "silhouette"
    else:
        cue = colour_cue(img, gray, rs, cs, colour_threshold, colour_floor)
        methods = []
        if cue is not None:
            strong, weak, background = cue
            mask = _grown(weak, strong)
            methods.append("colour")
        if depth is not None:
            above, fit = _depth_cue(depth, rs, cs, height_threshold)
            if above.sum() >= 4 * max(16, int(MIN_OBJECT_FRACTION * above.size)):
                if methods:
                    # depth says where objects stand (shadows lie on the table), colour
                    # gives their edges, depth what colour cannot see (white on white)
                    # a colour region that holds a raised pixel is taken whole (a thin
                    # object's depth shows in parts), unless it reaches the frame (a
                    # wall or floor around it): then only near what is raised
                    near = dilate(above, 4)
                    held = _grown(mask, above)
                    mask = (_off_border(held) | (held & near) | above)
                    strong = strong | above
                    background = background & ~near
                else:
                    mask, strong, background = above, above, ~dilate(above, 4)
                methods.append("depth")
            else:
                above = None
        if not methods:
            raise ValueError("image: no object found (the image is uniform)")
        mask = opening(mask, 1)
        method = "+".join(methods)
    if not mask.any():
        raise ValueError("image: no object found")
    if mask.all():
        raise ValueError("image: the whole image is one object (no background)")
    min_size = max(16, int(MIN_OBJECT_FRACTION * mask.size))
    labels, found = candidates(mask, image=None if method == "silhouette" else sub_img,
                               above=above, min_size=min_size)
    if not found:
        raise ValueError("image: no object found (nothing larger than "
                         f"{min_size} pixels)")
    offset = np.array([cs.start, rs.start], dtype=float)
    chosen = choose(labels, found, point=None if point is None else point - offset,
                    object_rank=object_rank)
    if strong is None:
        obj = labels == chosen.label
    else:
        obj = refine(sub_img, labels, chosen.label, background=background,
                     above=above)
        lab, n = label(obj)
        if n > 1:
            obj = lab == int(np.argmax(np.bincount(lab.ravel())[1:])) + 1
        if obj.sum() < min_size:
            obj = labels == chosen.label
    full, unfilled, cut, box = _placed(obj, (rows, cols), rs, cs)
    level = None
    if above is not None:   # the mask is empty outside the region searched
        full, unfilled, level = grasp_section(full, unfilled, fit.height, height_threshold,
                                              fraction=grasp_height)
        box = box if level is None else _box_of(full)  # the section: one piece, filled
    return Segmentation(mask=full, n_objects=len(found), method=method, objects=found,
                        chosen=chosen.rank, unfilled=unfilled, cut_by_frame=cut,
                        frame=(cs.start, rs.start, cs.stop, rs.stop),
                        table_residual=None if fit is None else fit.residual,
                        section_height=None if level is None else level * fit.noise,
                        box=box)
