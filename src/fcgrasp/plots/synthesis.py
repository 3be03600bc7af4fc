"""Figures of a grasp synthesis, like the paper's Fig. 5.

Plotting is kept apart from computation: these functions take finished
results, draw on given axes (or a new figure) and return the figure; they
never show or save it -- the caller (the CLI, a notebook) decides.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["plot_contour", "plot_contacts", "plot_errors", "plot_synthesis"]

_COLORS = ("#1f77b4", "#d62728")


def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots()
    return ax


def plot_contour(contour, *, ax=None, n: int = 1024, **style):
    """Draw a contour as a closed line.

    Parameters
    ----------
    contour : Contour
    ax : matplotlib Axes, optional
    n : int
        Samples along the curve.

    Returns
    -------
    list of Line2D
    """
    ax = _axes(ax)
    pts = contour.sample(n)
    pts = np.vstack([pts, pts[:1]])
    kw = {"color": "0.2", "lw": 1.2}
    kw.update(style)
    lines = ax.plot(pts[:, 0], pts[:, 1], **kw)
    ax.set_aspect("equal")
    return lines


def _normals(ax, points, normals, length, colors=_COLORS):
    for p, n, c in zip(points, normals, colors):
        tip = p + length * n
        ax.annotate("", xy=tip, xytext=p, annotation_clip=False,
                    arrowprops={"arrowstyle": "->", "color": c, "lw": 1.5})
        ax.update_datalim([tip])  # keep the arrow inside the view


def _cones(ax, points, normals, alpha, length, colors=_COLORS):
    from matplotlib.patches import Polygon

    for p, n, c in zip(points, normals, colors):
        ang = math.atan2(n[1], n[0])
        a = np.linspace(ang - alpha, ang + alpha, 16)
        tip = np.column_stack([np.cos(a), np.sin(a)]) * length + p
        ax.add_patch(Polygon(np.vstack([p, tip]), closed=True, facecolor=c, alpha=0.2,
                             edgecolor=c, lw=0.8))


def plot_contacts(grasp, *, ax=None, initial: bool = False, trajectories: bool = True,
                  cones: bool = True):
    """Draw a grasp on its contour.

    Parameters
    ----------
    grasp : Grasp
    ax : matplotlib Axes, optional
    initial : bool
        Draw the start contacts with their normals (Fig. 5a) instead of the
        final ones.
    trajectories : bool
        Draw the paths of the contacts along the contour (Fig. 5b).
    cones : bool
        Draw the friction cones at the final contacts.

    Returns
    -------
    matplotlib Axes
    """
    ax = _axes(ax)
    contour = grasp.contour
    plot_contour(contour, ax=ax)
    size = 0.35 * min(contour.scale, float(np.ptp(contour.sample(256), axis=0).min()))
    if initial:
        f = contour.evaluate(grasp.start)
        ax.plot(f.points[:, 0], f.points[:, 1], "o", color="k", ms=5)
        _normals(ax, f.points, f.normals, size)
        ax.set_title("(a) initial contacts")
        return ax
    if trajectories and grasp.trajectory.shape[0] > 1:
        for i, c in enumerate(_COLORS):
            path = contour.point(grasp.trajectory[:, i])
            ax.plot(path[:, 0], path[:, 1], ".", color=c, ms=3, alpha=0.7)
    if cones:
        _cones(ax, grasp.points, grasp.normals, grasp.alpha, 1.5 * size)
    ax.plot(grasp.points[:, 0], grasp.points[:, 1], "-", color="0.5", lw=0.8)
    for p, c in zip(grasp.points, _COLORS):
        ax.plot(p[0], p[1], "o", color=c, ms=7)
    label = "force closure" if grasp.force_closure else "no force closure"
    ax.set_title(f"(b) {label}, m = {grasp.quality:.2f}")
    return ax


def plot_errors(grasp, *, ax=None):
    """Draw ``theta1`` and ``theta2`` over the iterations with the line ``alpha`` (Fig. 5c).

    Parameters
    ----------
    grasp : Grasp
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib Axes
    """
    ax = _axes(ax)
    th = np.degrees(grasp.trajectory_theta)
    it = np.arange(th.shape[0])
    for i, c in enumerate(_COLORS):
        ax.plot(it, th[:, i], "-", color=c, label=f"theta{i + 1}")
    ax.axhline(math.degrees(grasp.alpha), color="k", ls="--", lw=1,
               label=f"alpha = {math.degrees(grasp.alpha):.1f} deg")
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("iteration")
    ax.set_ylabel("angle (deg)")
    ax.set_ylim(bottom=0)
    ax.legend(loc="upper right", fontsize="small")
    ax.set_title("(c) errors")
    return ax


def plot_synthesis(grasp, *, figure=None):
    """The three panels of Fig. 5: initial contacts, final grasp, errors.

    Parameters
    ----------
    grasp : Grasp
    figure : matplotlib Figure, optional

    Returns
    -------
    matplotlib Figure
    """
    if figure is None:
        from matplotlib.figure import Figure

        figure = Figure(figsize=(13, 4.4), layout="constrained")
    axes = figure.subplots(1, 3, gridspec_kw={"width_ratios": [1, 1, 1.3]})
    plot_contacts(grasp, ax=axes[0], initial=True)
    plot_contacts(grasp, ax=axes[1])
    plot_errors(grasp, ax=axes[2])
    return figure
