"""Synthetic frames for the tests and the benchmarks: a contour rasterised into pixels.

Not part of the library. ``render_silhouette`` makes anti-aliased gray
silhouettes; ``render_photo`` puts the object on a light, textured, shaded
sheet of paper, as a camera over a table would see it. Pixel coordinates as in
``fcgrasp.images``: ``x`` = column, ``y`` = row.
"""

from __future__ import annotations

import numpy as np


def fill_polygon(x, y, rows: int, cols: int) -> np.ndarray:
    """Pixels whose centres ``(c, r)`` are inside the closed polygon ``x, y`` (even-odd
    rule, scanlines: O(rows * cols + vertices) where a point-in-polygon test per pixel
    would be O(rows * cols * vertices))."""
    x0, y0 = x, y
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    lo = np.ceil(np.minimum(y0, y1)).astype(np.int64)  # rows r with min <= r < max
    hi = np.ceil(np.maximum(y0, y1)).astype(np.int64)
    lo = np.clip(lo, 0, rows)
    hi = np.clip(hi, 0, rows)
    count = np.maximum(hi - lo, 0)
    edge = np.repeat(np.arange(x.size), count)
    r = lo[edge] + (np.arange(edge.size) - np.repeat(np.cumsum(count) - count, count))
    xr = x0[edge] + (r - y0[edge]) * (x1[edge] - x0[edge]) / (y1[edge] - y0[edge])
    order = np.lexsort((xr, r))
    r, xr = r[order], xr[order]
    start = np.clip(np.ceil(xr[0::2]), 0, cols).astype(np.int64)  # pairs on each row
    stop = np.clip(np.ceil(xr[1::2]), 0, cols).astype(np.int64)
    diff = np.zeros((rows, cols + 1), dtype=np.int32)
    np.add.at(diff, (r[0::2], start), 1)
    np.add.at(diff, (r[1::2], stop), -1)
    return np.cumsum(diff, axis=1)[:, :cols] > 0


def coverage(contour, shape, *, supersample: int = 4) -> np.ndarray:
    """ndarray of float, shape (rows, cols): the fraction of each pixel inside the contour.

    A pixel's value is the fraction of its ``supersample**2`` sub-pixel centres
    inside a polygon of the contour's points a quarter of a sub-pixel apart.
    """
    rows, cols = (int(v) for v in shape)
    k = int(supersample)
    if k < 1 or rows < 3 or cols < 3:
        raise ValueError(f"shape, supersample: expected a frame of at least 3x3 and "
                         f"supersample >= 1, got {shape!r}, {supersample!r}")
    pts = contour.sample(int(min(200_000, max(256, 4 * k * contour.length))))
    # sub-pixel (R, C) has its centre at pixel coordinates ((R + 0.5) / k - 0.5, ...)
    fine = fill_polygon((pts[:, 0] + 0.5) * k - 0.5, (pts[:, 1] + 0.5) * k - 0.5,
                        rows * k, cols * k)
    return fine.reshape(rows, k, cols, k).mean(axis=(1, 3))


def render_silhouette(contour, shape, *, supersample: int = 4, foreground=255,
                      background=0) -> np.ndarray:
    """Rasterise the region inside a contour into an anti-aliased gray frame.

    Parameters
    ----------
    contour : Contour
        In pixel coordinates, ``x`` = column, ``y`` = row.
    shape : (int, int)
        ``(rows, cols)`` of the frame.
    supersample : int
        Sub-pixels per pixel along each axis (:func:`coverage`).
    foreground, background : int
        Gray levels inside and outside.

    Returns
    -------
    ndarray of uint8, shape (rows, cols)
    """
    cover = coverage(contour, shape, supersample=supersample)
    img = background + (foreground - background) * cover
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def paper(shape, *, seed: int = 0) -> np.ndarray:
    """A light sheet of paper under a lamp: shading gradient, fibre texture, sensor noise.

    Returns
    -------
    ndarray of float, shape (rows, cols, 3), values about 200-240
    """
    from scipy import ndimage

    rows, cols = (int(v) for v in shape)
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[:rows, :cols]
    shade = 236.0 - 22.0 * (xx / cols) - 12.0 * (yy / rows)  # the lamp's gradient
    texture = ndimage.gaussian_filter(rng.normal(0.0, 1.0, (rows, cols)), 1.5)
    texture *= 2.5 / max(float(texture.std()), 1e-12)  # fibres: a few gray levels
    img = np.repeat((shade + texture)[..., None], 3, axis=2)
    img[..., 2] += 4.0  # slightly bluish
    return img + rng.normal(0.0, 2.0, img.shape)


def render_photo(contour, shape, *, colour=(70, 60, 160), seed: int = 0,
                 supersample: int = 4) -> np.ndarray:
    """The object inside ``contour`` in ``colour`` on textured paper (:func:`paper`).

    Edges are anti-aliased (:func:`coverage`); the object has its own noise.

    Returns
    -------
    ndarray of uint8, shape (rows, cols, 3)
    """
    rng = np.random.default_rng(seed + 1)
    cover = coverage(contour, shape, supersample=supersample)[..., None]
    obj = np.asarray(colour, dtype=float) + rng.normal(0.0, 3.0, cover.shape[:2] + (3,))
    img = (1.0 - cover) * paper(shape, seed=seed) + cover * obj
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)
