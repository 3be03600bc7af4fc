"""The whole object, with its edges on the image's edges: a seeded watershed.

The cues (colour against the paper's shading, height above the table) say
*where* an object is; they do not say where its edge lies to a pixel, and a
threshold on them takes a soft shadow with a dark object or leaves the pale
half of a two-coloured one. Here the cues only plant seeds, and the boundary is
the one the image draws:

* **object seeds**: the candidate region (its pixels that differ from the paper,
  hysteresis-grown from the strong ones, so both halves of a two-coloured
  object), eroded by :data:`BAND` pixels, without its *shadow-like* pixels,
  with what the depth cue finds raised;
* **background seeds**: everything farther than :data:`BAND` pixels from the
  candidate, pixels within the noise of the paper and other candidates;
* the rest (the anti-aliased edge, a soft shadow, a faint rim) goes to whichever
  seed floods it first over the colour gradient magnitude:
  :func:`skimage.segmentation.watershed` (a minimum-spanning-forest cut on the
  pixel graph, Meyer's flooding; on 8-bit photos its compiled replica, the same
  labels: :func:`_watershed`). A soft shadow's edge is weak and the object's
  is sharp, so the shadow is flooded from the paper.

A pixel is *shadow-like* (Finlayson et al.'s shadow model for one light: a shadow
scales the paper's colour by one factor in every channel) when its colour is
the local paper's times ``k`` with ``SHADOW_FLOOR <= k < 1``, each channel's ratio
within three noise levels of ``k``. A region that is shadow-like throughout
keeps its seeds: a shadow is cast by an object beside it, and a grey object
alone is an object. Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from .._kernels.masks import AGE_BITS, squared_sobel, watershed4
from .morphology import dilate, erode

__all__ = ["refine", "shadow_like", "SHADOW_FLOOR", "BAND"]

#: The watershed decides a band this many pixels either side of the candidate's edge
#: (anti-aliasing, blur and the cues' own smoothing are a pixel or two).
BAND = 2

#: A shadow leaves at least this fraction of the paper's light (the room's other lights and
#: the paper's own scattering fill it; a darker neutral region is an object).
SHADOW_FLOOR = 0.5


def _squared_gradient(rgb: np.ndarray) -> np.ndarray:
    """The colour gradient magnitude's square: the Sobel gradient's over the channels.

    An 8-bit image's is an integer (int64, below 6 (4 x 255)^2 < 2^23), computed in
    integers (:func:`fcgrasp._kernels.masks.squared_sobel`: SciPy's Sobel responses, the
    same numbers); other images' in float64.
    """
    if rgb.dtype == np.uint8 and rgb.shape[2] <= 3:
        return squared_sobel(np.ascontiguousarray(rgb))
    g = np.zeros(rgb.shape[:2])
    for c in range(rgb.shape[2]):
        ch = rgb[..., c].astype(np.float64)
        g += ndimage.sobel(ch, axis=0) ** 2 + ndimage.sobel(ch, axis=1) ** 2
    return g


def _watershed(squared: np.ndarray, markers: np.ndarray) -> np.ndarray:
    """``skimage.segmentation.watershed(sqrt(squared), markers)``, the same labels.

    An 8-bit photo's squared gradient is an integer below 2^23: the compiled replica of
    scikit-image's flooding (:func:`fcgrasp._kernels.masks.watershed4`) floods it by those
    integers, whose order and ties are their square roots' (distinct integers below 2^24
    have distinct square roots in float64), without the GIL and with one integer
    comparison per step. Other images go to scikit-image itself.
    """
    if squared.dtype == np.int64 and int(squared.max()) < 2 ** (63 - AGE_BITS):
        return watershed4(squared, markers)
    from skimage.segmentation import watershed

    return watershed(np.sqrt(squared.astype(np.float64)), markers)


def shadow_like(rgb: np.ndarray, paper: np.ndarray, *, where=None) -> np.ndarray:
    """ndarray of bool: pixels whose colour is the paper's scaled by one factor (docstring).

    Parameters
    ----------
    rgb : ndarray of float, shape (rows, cols, 3)
    paper : ndarray of bool, shape (rows, cols)
        Pixels of the bare paper near them: their median is the paper's colour and
        the spread of their channel ratios the noise.
    where : ndarray of bool, shape (rows, cols), optional
        Only these pixels are tested (the others are ``False``); each pixel's test is
        its own, so the answer on them is the same. Default: all.
    """
    ref = np.median(rgb[paper], axis=0)
    ref = np.maximum(ref, 1.0)
    qp = rgb[paper] / ref
    kp = qp.mean(axis=1)
    noise = 1.4826 * np.median(np.abs(qp - kp[:, None]).max(axis=1)) + 1e-3
    at = np.ones(rgb.shape[:2], dtype=bool) if where is None else where
    # channel by channel (the mean over the three as numpy sums them, in order): the same
    # numbers as over an (N, 3) array, without its slow reductions over an axis of three
    q = [rgb[..., c][at] / ref[c] for c in range(3)]
    k = (q[0] + q[1] + q[2]) / 3.0
    dev = np.maximum(np.maximum(np.abs(q[0] - k), np.abs(q[1] - k)), np.abs(q[2] - k))
    out = np.zeros(rgb.shape[:2], dtype=bool)
    # the ratios' noise grows as the light falls (the same sensor noise over less signal)
    out[at] = (k >= SHADOW_FLOOR) & (k < 1.0) & (dev * k < 3.0 * noise)
    return out


def refine(image: np.ndarray, labels: np.ndarray, label: int, *, background: np.ndarray,
           above=None) -> np.ndarray:
    """The object of candidate ``label`` cut by a seeded watershed (module docstring).

    Parameters
    ----------
    image : ndarray of shape (rows, cols, 3) or (rows, cols)
    labels : ndarray of int, shape (rows, cols)
        The candidates (:func:`fcgrasp.images.objects.candidates`).
    label : int
        The one to refine.
    background : ndarray of bool, shape (rows, cols)
        Pixels within the paper's noise (background seeds).
    above : ndarray of bool, optional
        The depth cue's raised pixels.

    Returns
    -------
    ndarray of bool, shape (rows, cols)
        The object; the candidate itself where the seeds leave nothing to decide.
    """
    region = labels == label
    rows, cols = region.shape
    ys, xs = np.nonzero(region)
    m = BAND + 2
    y0, y1 = max(ys.min() - m, 0), min(ys.max() + m + 1, rows)
    x0, x1 = max(xs.min() - m, 0), min(xs.max() + m + 1, cols)
    win = (slice(y0, y1), slice(x0, x1))
    reg = region[win]
    raw = np.asarray(image)[win]
    raw = (raw if raw.ndim == 3 else raw[..., None])[..., :3]
    rgb = raw.astype(float)
    # the object's edge is within BAND pixels of the candidate's; farther out is background
    outer = dilate(reg, BAND)
    bg = ~outer | (background[win] & ~reg) | ((labels[win] != 0) & ~reg)
    seeds = erode(reg, BAND)
    ring = outer & ~reg
    if rgb.shape[2] == 3 and (bg & ring).sum() >= 20:
        shade = shadow_like(rgb, bg & ring, where=seeds)
        kept = seeds & ~shade
        if kept.sum() >= max(4, 0.05 * seeds.sum()):
            seeds = kept
    if above is not None:
        # what stands up is object
        seeds |= erode(above[win]) & reg
    if not seeds.any():
        return region
    markers = np.zeros(reg.shape, dtype=np.int32)
    markers[bg & ~seeds] = 2
    markers[seeds] = 1
    cut = _watershed(_squared_gradient(raw), markers) == 1
    out = np.zeros_like(region)
    out[win] = cut
    return out
