"""Figures of an ``n``-finger grasp: the contour, the ``n`` friction cones, the paths.

Like :mod:`fcgrasp.plots.synthesis`, these take finished results, draw on given axes (or a
new figure) and return it; never shown or saved here.
"""

from __future__ import annotations

import math

import numpy as np

from .synthesis import plot_contour

__all__ = ["plot_fingers"]


def plot_fingers(grasp, *, ax=None, trajectories: bool = True):
    """Draw an ``n``-finger grasp: contour, ``n`` friction cones, the contacts' paths.

    Parameters
    ----------
    grasp : FingerGrasp
        With ``contour``, ``points`` (n, 2), ``normals`` (n, 2), ``alpha``, ``trajectory``
        (T, n), ``epsilon`` and ``force_closure``.
    ax : matplotlib Axes, optional
        Default: a new figure's.
    trajectories : bool
        Draw the paths of the contacts along the contour.

    Returns
    -------
    matplotlib Figure
    """
    from matplotlib.figure import Figure
    from matplotlib.patches import Polygon

    if ax is None:
        fig = Figure(figsize=(7, 6), layout="constrained")
        ax = fig.subplots()
    fig = ax.figure
    contour = grasp.contour
    plot_contour(contour, ax=ax)
    size = 0.5 * min(contour.scale, float(np.ptp(contour.sample(256), axis=0).min()))
    n = grasp.points.shape[0]
    colors = [f"C{i % 10}" for i in range(n)]
    if trajectories and grasp.trajectory.shape[0] > 1:
        for i, c in enumerate(colors):
            path = contour.point(grasp.trajectory[:, i])
            ax.plot(path[:, 0], path[:, 1], ".", color=c, ms=3, alpha=0.6)
    for p, nrm, c in zip(grasp.points, grasp.normals, colors):
        ang = math.atan2(nrm[1], nrm[0])
        a = np.linspace(ang - grasp.alpha, ang + grasp.alpha, 16)
        tip = np.column_stack([np.cos(a), np.sin(a)]) * size + p
        ax.add_patch(Polygon(np.vstack([p, tip]), closed=True, facecolor=c, alpha=0.25,
                             edgecolor=c, lw=0.8))
        ax.plot(p[0], p[1], "o", color=c, ms=7)
    label = "force closure" if grasp.force_closure else "no force closure"
    ax.set_title(f"{n} fingers: {label}, epsilon = {grasp.epsilon:.3f}")
    ax.set_aspect("equal")
    return fig
