"""A tracked grasp drawn into the frame's pixels (for the frames of ``fcgrasp track --video``).

Unlike the other plots, this draws with numpy and scikit-image straight into
a copy of the image, fast enough for every frame of a video; points are in the
pixel coordinates of :mod:`fcgrasp.images` (``x`` = column, ``y`` = row;
``docs/conventions.md``).
"""

from __future__ import annotations

import numpy as np

from ..io.video import rgb_frame

__all__ = ["draw_overlay"]

_GREEN = (40, 200, 60)
_RED = (230, 40, 40)
_YELLOW = (250, 200, 0)
#: The contacts' colours, in finger order (two fingers: blue and red, as the figures).
_CONTACT = ((30, 120, 255), (255, 60, 60), (255, 150, 0), (160, 60, 220), (0, 170, 170),
            (220, 0, 150), (120, 120, 0), (90, 90, 90))
_OUTLINE = (0, 230, 230)


def _line(out, p, q, color):
    from skimage.draw import line

    shape = out.shape[:2]
    r, c = line(int(round(p[1])), int(round(p[0])), int(round(q[1])), int(round(q[0])))
    ok = (r >= 0) & (r < shape[0]) & (c >= 0) & (c < shape[1])
    out[r[ok], c[ok]] = color


def _outline_pixels(x, y, shape):
    """``(rows, cols)`` of the closed polygon through the pixels nearest ``(x, y)``, in the image.

    The pixels of :func:`skimage.draw.polygon_perimeter` (Bresenham lines from each
    vertex to the next and from the last back to the first), drawn in one pass: the
    vertices, and a line only where two vertices are more than one pixel apart
    (rare for points a pixel apart along the curve).
    """
    from skimage.draw import line

    r = np.round(y).astype(np.intp)
    c = np.round(x).astype(np.intp)
    r1, c1 = np.roll(r, -1), np.roll(c, -1)
    far = np.nonzero(np.maximum(np.abs(r1 - r), np.abs(c1 - c)) > 1)[0]
    rr, cc = [r], [c]
    for i in far:
        lr, lc = line(r[i], c[i], r1[i], c1[i])
        rr.append(lr)
        cc.append(lc)
    rr, cc = np.concatenate(rr), np.concatenate(cc)
    ok = (rr >= 0) & (rr < shape[0]) & (cc >= 0) & (cc < shape[1])
    return rr[ok], cc[ok]


def draw_overlay(image, result) -> np.ndarray:
    """A frame with the traced outline (and its holes'), the contacts and their normals drawn on it.

    Parameters
    ----------
    image : array_like of shape (rows, cols) or (rows, cols, 3|4)
    result : FrameResult or TrackFrame or FingerTrackFrame or None
        ``None`` or a bad frame: the frame gets a red border.

    Returns
    -------
    ndarray of uint8, shape (rows, cols, 3)
        The line joining two contacts (the polygon through N, in finger order)
        is green for a grasp, yellow on a re-synthesised frame, red without
        force closure.
    """
    from skimage.draw import disk

    out = rgb_frame(image).copy()
    frame = getattr(result, "track", result)  # a FrameResult holds its TrackFrame
    rows, cols = out.shape[:2]
    if frame is None:
        b = max(2, min(rows, cols) // 80)
        out[:b], out[-b:], out[:, :b], out[:, -b:] = _RED, _RED, _RED, _RED
        return out
    contour = frame.contour
    shape = getattr(frame, "shape", None)  # an object with holes: its holes' outlines too
    for curve in (contour, *(getattr(shape, "holes", None) or ())):
        pts = curve.sample(int(min(4096, max(64, curve.length))))
        r, c = _outline_pixels(pts[:, 0], pts[:, 1], (rows, cols))
        out[r, c] = _OUTLINE
    color = _YELLOW if frame.recovered else (_GREEN if frame.force_closure else _RED)
    points = np.asarray(frame.points)
    n = points.shape[0]
    for i in range(n if n > 2 else 1):
        _line(out, points[i], points[(i + 1) % n], color)
    size = 0.25 * contour.scale
    radius = max(2.5, 0.01 * min(rows, cols))
    for p, normal, col in zip(points, frame.normals, _CONTACT):
        _line(out, p, p + size * normal, col)
        rr, cc = disk((p[1], p[0]), radius, shape=(rows, cols))
        out[rr, cc] = col
    return out
