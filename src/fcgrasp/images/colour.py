"""The colour cue of a photo: what differs from the paper's own smooth shading.

On white paper an object is darker or more coloured than the paper: the
channel ``max(1 - value, saturation)`` (HSV) is thresholded (Otsu) to find the
paper (the largest bright, unsaturated region, holes filled), and the channel
is compared with the paper's shading, a quadratic fitted robustly over the
paper, so that thin and pale objects show. Used by
:func:`fcgrasp.images.photo.segment_photo`; conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import numpy as np

from .morphology import label
from .silhouette import _fill_holes, _otsu

__all__ = ["colour_cue"]


def _paper_region(image_rgb: np.ndarray, objectness: np.ndarray, thr: float):
    """The largest background region (paper), holes filled; None if it is small."""
    paper = objectness <= thr
    labels, n = label(paper)
    if n == 0:
        return None
    sizes = np.bincount(labels.ravel())[1:]
    big = labels == (int(np.argmax(sizes)) + 1)
    if big.mean() < 0.2:
        return None
    return _fill_holes(big)


def _deshade(obj: np.ndarray, region: np.ndarray, *, samples: int = 6000, start=None):
    """``obj`` minus a quadratic surface fitted robustly over ``region``, and its noise.

    The trimmed fit starts from the samples of ``start`` (default: all of
    ``region``) and then trims over all of ``region``.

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
    keep = np.ones(z.size, dtype=bool) if start is None else start[yy, xx]
    if keep.sum() < basis.shape[1] * 10:
        keep = np.ones(z.size, dtype=bool)
    for _ in range(3):  # trimmed least squares: the object is an outlier
        # by the 6 x 6 normal equations (the basis is well conditioned on [-0.5, 0.5]^2):
        # LAPACK's tall least squares is 40 times slower when its threads meet a busy machine
        bk = basis[keep]
        coef = np.linalg.lstsq(bk.T @ bk, bk.T @ z[keep], rcond=None)[0]
        r = z - basis @ coef
        mad = 1.4826 * np.median(np.abs(r[keep] - np.median(r[keep]))) + 1e-12
        keep = np.abs(r) < 2.5 * mad
    gx = np.arange(cols) / cols - 0.5
    gy = (np.arange(rows) / rows - 0.5)[:, None]
    # the quadratic as (rows x 3) @ C @ (3 x cols): C[j, i] multiplies y^j x^i
    cmat = np.array([[coef[0], coef[1], coef[3]], [coef[2], coef[4], 0.0], [coef[5], 0.0, 0.0]])
    surface = (gy ** np.arange(3)) @ cmat @ (gx[:, None] ** np.arange(3)).T
    return obj - surface.astype(obj.dtype), mad


def colour_cue(img, gray, rs, cs, colour_threshold, colour_floor):
    """The colour cue: (strong, weak, background) masks of the region, or None if uniform.

    ``strong`` differs from the paper's shading by ``colour_threshold`` noise
    levels, ``weak`` by half of it, ``background`` by less than 2 (within the
    paper's noise).
    """
    if img.ndim == 3 and img.shape[2] >= 3:
        r, g, b = (img[rs, cs, k] for k in range(3))
        value = np.maximum(np.maximum(r, g), b).astype(np.float32)
        low = np.minimum(np.minimum(r, g), b).astype(np.float32)
        top = float(value.max()) or 1.0
        # HSV value and saturation, without the hue
        sat = (value - low) / np.maximum(value, np.float32(1e-12))
        obj = np.maximum(1.0 - value / np.float32(top), sat)
    else:
        g = gray[rs, cs]
        # the object is the minority that differs from the border's level
        border = np.concatenate([g[0], g[-1], g[:, 0], g[:, -1]])
        obj = np.abs(g - np.median(border))
    if not float(obj.max()) > float(obj.min()):
        return None
    thr = _otsu(obj)
    paper = _paper_region(img, obj, thr)
    if paper is None:
        strong = obj > thr
        return strong, strong, ~strong
    # against the paper's smooth shading, over the whole view: what lies outside the
    # paper (a wall, padding, an object cut by the frame) is a candidate too. The robust
    # fit of the shading starts from the paper's own pixels (below the Otsu threshold), not
    # from the objects its hole filling took in: a large object (a quarter of a crop) pulls
    # a fit started on it and inflates the noise past its own contrast
    resid, noise = _deshade(obj, paper, start=obj <= thr)
    strong = resid > max(colour_threshold * noise, colour_floor)
    weak = resid > max(0.5 * colour_threshold * noise, 0.5 * colour_floor)
    return strong, weak, resid < 2.0 * noise
