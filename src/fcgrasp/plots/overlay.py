"""A grasp drawn over the photo or silhouette it was found on."""

from __future__ import annotations

import math

import numpy as np

from .synthesis import _COLORS, _cones, _normals

__all__ = ["plot_overlay"]


def plot_overlay(image, grasp, *, outline=None, labels=None, rectangle=None, zoom: bool = False,
                 ax=None, title: str | None = None):
    """Draw the image, the traced outline, the fitted curve and the grasp.

    Parameters
    ----------
    image : ndarray of shape (rows, cols) or (rows, cols, 3|4)
    grasp : Grasp
        Found on a contour in the image's pixel coordinates (x = col, y = row).
    outline : ndarray of shape (N, 2), optional
        The traced outline (marching squares), drawn thin.
    labels : ndarray of shape (K, 4, 2), optional
        Labelled grasp rectangles (e.g. Cornell positives), drawn in green with
        their closing edge (corners 0 -> 1) thick.
    rectangle : ndarray of shape (4, 2), optional
        The grasp's own rectangle, drawn in red.
    zoom : bool
        Show the region around the object (and the labels), not the whole image.
    ax : matplotlib Axes, optional
    title : str, optional

    Returns
    -------
    matplotlib Axes
    """
    if ax is None:
        from matplotlib.figure import Figure

        ax = Figure(figsize=(8, 6), layout="constrained").subplots()
    img = np.asarray(image)
    ax.imshow(img, cmap="gray" if img.ndim == 2 else None)
    if outline is not None:
        q = np.vstack([outline, outline[:1]])
        ax.plot(q[:, 0], q[:, 1], "-", color="yellow", lw=0.8, label="traced outline")
    c = grasp.contour
    pts = c.sample(1024)
    pts = np.vstack([pts, pts[:1]])
    ax.plot(pts[:, 0], pts[:, 1], "-", color="cyan", lw=1.2,
            label=f"EFD fit, {c.harmonics} harmonics")
    size = 0.35 * min(c.scale, float(np.ptp(pts, axis=0).min()))
    if grasp.force_closure:
        _cones(ax, grasp.points, grasp.normals, grasp.alpha, 1.2 * size)
    _normals(ax, grasp.points, grasp.normals, size)
    ax.plot(grasp.points[:, 0], grasp.points[:, 1], "-", color="white", lw=1)
    for p, col in zip(grasp.points, _COLORS):
        ax.plot(p[0], p[1], "o", color=col, ms=6, mec="white")
    label = "force closure" if grasp.force_closure else f"no force closure ({grasp.status})"
    ax.set_title(title or f"{label}, m = {grasp.quality:.2f}, opening {grasp.opening:.1f} px, "
                 f"theta = {math.degrees(grasp.theta.max()):.1f} deg")
    if labels is not None:
        for k, r in enumerate(np.asarray(labels, dtype=float).reshape(-1, 4, 2)):
            q = np.vstack([r, r[:1]])
            ax.plot(q[:, 0], q[:, 1], "-", color="limegreen", lw=0.8,
                    label="labelled grasps" if k == 0 else None)
            ax.plot(r[:2, 0], r[:2, 1], "-", color="limegreen", lw=2.0)
    if rectangle is not None:
        q = np.vstack([rectangle, rectangle[:1]])
        ax.plot(q[:, 0], q[:, 1], "-", color="red", lw=1.2, label="grasp rectangle")
    ax.legend(loc="lower right", fontsize="small")
    if zoom:
        seen = [pts] + [np.asarray(extra, dtype=float).reshape(-1, 2)
                        for extra in (labels, rectangle) if extra is not None]
        lo, hi = np.vstack(seen).min(axis=0), np.vstack(seen).max(axis=0)
        half = 0.65 * float(np.max(hi - lo)) + 10.0
        mid = 0.5 * (lo + hi)
        ax.set_xlim(mid[0] - half, mid[0] + half)
        ax.set_ylim(mid[1] + half, mid[1] - half)
    else:
        ax.set_xlim(0, img.shape[1])
        ax.set_ylim(img.shape[0], 0)
    return ax
