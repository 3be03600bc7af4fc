"""One object on a plain background: photos from a camera over a table.

Two cues, each optional, combined:

* **colour** -- on white paper an object is darker or more coloured than the
  paper: the channel ``max(1 - value, saturation)`` (HSV) is thresholded
  (Otsu) to find the paper (the largest bright, unsaturated region, holes
  filled), which removes a dark floor or a wall around it; inside the paper,
  the channel is compared with the paper's own smooth shading (a robust
  quadratic fit), so that thin and pale objects show (soft shadows do too);
* **depth** -- a depth image of the same size: the table is fitted robustly
  as a smooth surface (trimmed least squares of a cubic in the pixel
  coordinates, starting in the middle of the view; a real table through a
  real lens is not a plane to better than centimetres), and what stands above
  it by more than a few noise levels is object. This is what separates a
  white box on white paper. Raised surfaces that reach the border (walls) are
  dropped, cut off from an object standing at their foot where the depth
  steps between them.

Binary silhouettes (two grey levels, either polarity), and two-tone ones whose
other levels are only their soft edges (the anti-aliasing of a rendered frame,
the ringing of a compressed video), go straight through
:func:`fcgrasp.images.silhouette.segment`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ..checks import non_negative, positive
from ..io.images import decode_image
from .silhouette import _fill_holes, _otsu, _reaching_border, segment, to_gray

__all__ = ["Segmentation", "segment_photo", "table_height", "read_depth", "parse_roi",
           "check_thresholds", "HEIGHT_THRESHOLD", "COLOUR_THRESHOLD"]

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
    """The object mask of a photo and how it was found.

    Attributes
    ----------
    mask : ndarray of bool, shape (rows, cols)
        The largest object, holes filled (full image size).
    n_objects : int
        Separate objects found (the largest is ``mask``).
    method : str
        ``"silhouette"``, ``"colour"``, ``"depth"`` or ``"colour+depth"``.
    """

    mask: np.ndarray
    n_objects: int
    method: str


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


def table_height(depth: np.ndarray, *, region=None, samples: int = 20000):
    """Height above the table, in units of the table fit's noise.

    Parameters
    ----------
    depth : ndarray of shape (rows, cols)
        Depth (distance from the camera); non-finite or non-positive pixels are
        ignored.
    region : ndarray of bool, shape (rows, cols), optional
        Where the table may be (e.g. the paper found by colour); default everywhere.

    Returns
    -------
    height : ndarray of shape (rows, cols)
        ``(table - depth) / noise``: positive towards the camera; NaN where the
        depth is invalid.
    inliers : float
        Fraction of the fitted pixels on the table.

    Notes
    -----
    The table is fitted as a smooth surface in the image, not a plane: the depth
    of a real table seen through a real lens departs from a plane by
    centimetres (the Cornell photos: RMS 3-4 cm for a plane, 1 mm MAD for this
    fit). A cubic in the pixel coordinates is fitted by trimmed least squares
    (objects and walls are outliers) on a subsample, starting from the middle
    of the view, and the noise is the inliers' MAD.
    """
    rows, cols = depth.shape
    ok = np.isfinite(depth) & (depth > 0)
    valid = ok if region is None else ok & region
    # a regular subsample of about `samples` pixels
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

    # the ten monomials u^i v^j, i + j <= 3, as rows
    powers = ((0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2), (3, 0), (2, 1), (1, 2), (0, 3))
    xp = np.vstack([np.ones_like(x), x, x * x, x * x * x])
    yp = np.vstack([np.ones_like(y), y, y * y, y * y * y])
    At = np.vstack([xp[i] * yp[j] for i, j in powers])  # (10, n)
    keep = (np.abs(x) < 0.3) & (np.abs(y) < 0.3)  # start where the table is
    if keep.sum() < 20:
        keep = np.ones(z.size, dtype=bool)
    for _ in range(6):
        Ak = At[:, keep]
        coef = np.linalg.lstsq(Ak @ Ak.T, Ak @ z[keep], rcond=None)[0]  # normal equations
        r = z - coef @ At
        rk = r[keep]
        mid = np.median(rk)  # the table's level: the fit may be pulled by objects
        noise = max(1.4826 * float(np.median(np.abs(rk - mid))), floor)
        keep = np.abs(r - mid) < 3.0 * noise
    # the cubic on the whole grid as (rows x 4) @ C @ (4 x cols): C[j, i] multiplies v^j u^i
    cmat = np.zeros((4, 4))
    for c, (i, j) in zip(coef, powers):
        cmat[j, i] = c
    gu = (np.arange(cols) / cols - 0.5)[:, None] ** np.arange(4)
    gv = (np.arange(rows) / rows - 0.5)[:, None] ** np.arange(4)
    height = (gv @ cmat @ gu.T - (depth - z0)) / noise
    height[~ok] = np.nan
    return height, float(keep.mean())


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
    labels, n = ndimage.label(walls | low)
    if n == 0:
        return walls
    of_wall = np.zeros(n + 1, dtype=bool)
    of_wall[labels[walls]] = True
    of_wall[0] = False
    return of_wall[labels]


def _off_border(mask: np.ndarray) -> np.ndarray:
    """``mask`` without its components that touch the border (walls, the world around)."""
    labels, n = ndimage.label(mask)
    if n == 0:
        return mask
    return ~_reaching_border(labels, n, background=True)[labels]


def _paper_region(image_rgb: np.ndarray, objectness: np.ndarray, thr: float):
    """The largest background region (paper), holes filled; None if it is small."""
    paper = objectness <= thr
    labels, n = ndimage.label(paper)
    if n == 0:
        return None
    sizes = np.bincount(labels.ravel())[1:]
    big = labels == (int(np.argmax(sizes)) + 1)
    if big.mean() < 0.2:
        return None
    return _fill_holes(big)


def _deshade(obj: np.ndarray, region: np.ndarray, *, samples: int = 6000):
    """``obj`` minus a quadratic surface fitted robustly over ``region``, and its noise.

    The paper's lighting makes a smooth gradient in any colour channel; a thin
    or pale object is only visible against it once it is removed.
    """
    rows, cols = obj.shape
    step = max(1, int(np.sqrt(rows * cols / samples)))  # a regular subsample
    yy, xx = np.nonzero(region[::step, ::step])
    yy = yy * step
    xx = xx * step
    x = xx / cols - 0.5
    y = yy / rows - 0.5
    basis = np.column_stack([np.ones_like(x), x, y, x * x, x * y, y * y])
    z = obj[yy, xx]
    keep = np.ones(z.size, dtype=bool)
    for _ in range(3):  # trimmed least squares: the object is an outlier
        coef = np.linalg.lstsq(basis[keep], z[keep], rcond=None)[0]
        r = z - basis @ coef
        mad = 1.4826 * np.median(np.abs(r[keep] - np.median(r[keep]))) + 1e-12
        keep = np.abs(r) < 2.5 * mad
    gx = np.arange(cols) / cols - 0.5
    gy = (np.arange(rows) / rows - 0.5)[:, None]
    # the quadratic as (rows x 3) @ C @ (3 x cols): C[j, i] multiplies y^j x^i
    cmat = np.array([[coef[0], coef[1], coef[3]], [coef[2], coef[4], 0.0], [coef[5], 0.0, 0.0]])
    surface = (gy ** np.arange(3)) @ cmat @ (gx[:, None] ** np.arange(3)).T
    return obj - surface.astype(obj.dtype), mad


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


def _components(mask: np.ndarray, min_size: int):
    labels, n = ndimage.label(mask)
    if n == 0:
        return labels, np.zeros(0, dtype=int)
    sizes = np.bincount(labels.ravel())[1:]
    return labels, sizes


def check_thresholds(*, height_threshold=HEIGHT_THRESHOLD, colour_threshold=COLOUR_THRESHOLD):
    """Raise ``ValueError`` naming the threshold that is not a positive finite number."""
    positive(height_threshold, "height_threshold")
    positive(colour_threshold, "colour_threshold")


def segment_photo(image, *, depth=None, roi=None, height_threshold: float = HEIGHT_THRESHOLD,
                  colour_threshold: float = COLOUR_THRESHOLD,
                  colour_floor: float = 0.05) -> Segmentation:
    """Segment the largest object of a photo (plain background), optionally with depth.

    Parameters
    ----------
    image : array_like of shape (rows, cols) or (rows, cols, 3|4)
    depth : ndarray of shape (rows, cols), optional
        Depth image of the same size (see :func:`table_height`).
    roi : (x0, y0, x1, y1), optional
        Only this region is searched (pixels, x = column, y = row).
    height_threshold : float
        Depth cue: what stands above the table plane by more than this many
        noise levels is object.
    colour_threshold : float
        Colour cue on paper: what differs from the paper's shading by more than
        this many noise levels is object.
    colour_floor : float
        ... and by at least this much.

    Returns
    -------
    Segmentation

    Raises
    ------
    ValueError
        If no object is found, or the whole image (region) is one object.
    """
    check_thresholds(height_threshold=height_threshold, colour_threshold=colour_threshold)
    non_negative(colour_floor, "colour_floor")
    img = np.asarray(image)
    if img.ndim == 3 and img.shape[2] in (3, 4) and img.dtype == np.uint8:
        # only to tell binary images: the channels' sum (exact in 16 bits)
        gray = img[..., 0].astype(np.uint16) + img[..., 1] + img[..., 2]
    else:
        gray = to_gray(img, "image")
    rows, cols = gray.shape
    rs, cs = (slice(0, rows), slice(0, cols)) if roi is None else parse_roi(roi, gray.shape)
    if depth is not None:
        depth = np.asarray(depth, dtype=float)
        if depth.shape != gray.shape:
            raise ValueError(f"depth: size {depth.shape[1]}x{depth.shape[0]} differs from the "
                             f"photo's {cols}x{rows}")
    sub_gray = gray[rs, cs]
    full = np.zeros(gray.shape, dtype=bool)
    lo, hi = float(sub_gray.min()), float(sub_gray.max())
    binary = not np.any((sub_gray != lo) & (sub_gray != hi))
    if depth is None and (binary or _two_tone(sub_gray, lo, hi)):
        # two grey levels, or two with soft edges (a rendered or compressed frame)
        mask = segment(sub_gray)
        method = "silhouette"
    else:
        masks = []
        methods = []
        paper = None
        if img.ndim == 3 and img.shape[2] >= 3:
            r, g, b = (img[rs, cs, k] for k in range(3))
            value = np.maximum(np.maximum(r, g), b).astype(np.float32)
            low = np.minimum(np.minimum(r, g), b).astype(np.float32)
            top = float(value.max()) or 1.0
            # HSV value and saturation, without the hue
            sat = (value - low) / np.maximum(value, np.float32(1e-12))
            obj = np.maximum(1.0 - value / np.float32(top), sat)
        else:
            g = sub_gray
            # the object is the minority that differs from the border's level
            border = np.concatenate([g[0], g[-1], g[:, 0], g[:, -1]])
            obj = np.abs(g - np.median(border))
        if float(obj.max()) > float(obj.min()):
            thr = _otsu(obj)
            colour = obj > thr
            paper = _paper_region(img, obj, thr)
            if paper is not None:
                # inside the paper: the object against the paper's smooth shading
                resid, noise = _deshade(obj, paper)
                colour = paper & (resid > max(colour_threshold * noise, colour_floor))
            masks.append(colour)
            methods.append("colour")
        if depth is not None:
            # the whole view: the robust fit starts in the middle and trims walls,
            # floor and objects as outliers
            h, _ = table_height(depth)
            h = np.nan_to_num(h[rs, cs], nan=0.0)
            above = h > height_threshold
            above &= ~_walls(above, h, STEP_FACTOR * height_threshold)
            above = _off_border(ndimage.binary_opening(above, iterations=2))
            lab, n = ndimage.label(above)
            if n:  # the depth cue's object: its largest component, if it is one
                sizes = np.bincount(lab.ravel())[1:]
                above = lab == (int(np.argmax(sizes)) + 1)
            if above.sum() >= 4 * max(16, int(MIN_OBJECT_FRACTION * above.size)):
                if masks:
                    # depth says where the object stands (shadows lie on the table),
                    # colour gives its edges, depth what colour cannot see (white on white)
                    near = ndimage.binary_dilation(above, iterations=4)
                    masks = [(masks[0] & near) | above]
                else:
                    masks = [above]
                methods.append("depth")
        if not masks:
            raise ValueError("image: no object found (the image is uniform)")
        mask = np.logical_or.reduce(masks)
        mask = ndimage.binary_opening(mask, iterations=1)
        method = "+".join(methods)
    if not mask.any():
        raise ValueError("image: no object found")
    if mask.all():
        raise ValueError("image: the whole image is one object (no background)")
    labels, sizes = _components(mask, 0)
    min_size = max(16, int(MIN_OBJECT_FRACTION * mask.size))
    if sizes.size == 0 or sizes.max() < min_size:
        raise ValueError("image: no object found (nothing larger than "
                         f"{min_size} pixels)")
    k = int(np.argmax(sizes)) + 1
    largest = labels == k
    n_objects = int(np.sum(sizes >= max(min_size, 0.05 * sizes.max())))
    box = ndimage.find_objects(labels, max_label=k)[k - 1]
    filled = np.zeros_like(largest)
    filled[box] = _fill_holes(largest[box])
    full[rs, cs] = filled
    return Segmentation(mask=full, n_objects=n_objects, method=method)
