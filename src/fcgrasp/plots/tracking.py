"""Figures of a tracked grasp, like the paper's Fig. 7.

The functions take finished frames (:class:`fcgrasp.tracking.TrackFrame`), draw
on given axes or on a new :class:`matplotlib.figure.Figure` (no pyplot state)
and return what they drew on; they never show or save -- the caller decides
(:func:`fcgrasp.plots.save_figure`).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["plot_tracking", "plot_tracking_quality", "plot_track"]

_COLORS = ("#1f77b4", "#d62728")


def _new_axes(ax):
    if ax is None:
        from matplotlib.figure import Figure

        ax = Figure(figsize=(6, 6), layout="constrained").subplots()
    return ax


def _check_frames(frames) -> list:
    frames = list(frames)
    if not frames:
        raise ValueError("frames: expected at least one frame")
    return frames


def _closed(contour, n=512):
    pts = contour.sample(n)
    return np.vstack([pts, pts[:1]])


def plot_tracking(frames, *, ax=None, snapshots: int = 3, y_down: bool = False):
    """The contours at the start and the end, and the traces of both contacts (Fig. 7).

    Parameters
    ----------
    frames : sequence of TrackFrame
        A run, in order (:func:`fcgrasp.tracking.track`, ``Tracker.frames``).
    ax : matplotlib Axes, optional
    snapshots : int
        Intermediate contours drawn faintly, evenly spaced in the run.
    y_down : bool
        Invert the y axis (pixel coordinates of an image).

    Returns
    -------
    matplotlib Axes
        The first contour is dashed, the last solid; the grasps on them are
        drawn as segments with their contacts; frames re-synthesised are
        marked with crosses.
    """
    frames = _check_frames(frames)
    ax = _new_axes(ax)
    first, last = frames[0], frames[-1]
    if snapshots > 0 and len(frames) > 2:
        for k in np.linspace(0, len(frames) - 1, snapshots + 2)[1:-1].round().astype(int):
            pts = _closed(frames[k].contour)
            ax.plot(pts[:, 0], pts[:, 1], "-", color="0.75", lw=0.8)
    pts = _closed(first.contour)
    ax.plot(pts[:, 0], pts[:, 1], "--", color="0.35", lw=1.2, label="first contour")
    pts = _closed(last.contour)
    ax.plot(pts[:, 0], pts[:, 1], "-", color="0.1", lw=1.4, label="last contour")
    trace = np.array([f.points for f in frames])  # (T, 2, 2)
    for i, c in enumerate(_COLORS):
        ax.plot(trace[:, i, 0], trace[:, i, 1], "-", color=c, lw=1.5, label=f"contact {i + 1}")
    for f, style in ((first, "o"), (last, "s")):
        ax.plot(f.points[:, 0], f.points[:, 1], "-", color="0.5", lw=0.8)
        for p, c in zip(f.points, _COLORS):
            ax.plot(p[0], p[1], style, color=c, ms=7, mfc="white" if f is first else c)
    rec = np.array([f.points for f in frames if f.recovered]).reshape(-1, 2)
    if rec.size:
        ax.plot(rec[:, 0], rec[:, 1], "x", color="k", ms=7, label="re-synthesised")
    ax.set_aspect("equal")
    if y_down:
        ax.invert_yaxis()
    ax.legend(loc="best", fontsize="small")
    n_fc = sum(bool(f.force_closure) for f in frames)
    ax.set_title(f"{len(frames)} frames, force closure in {n_fc}")
    return ax


def plot_tracking_quality(frames, *, ax=None):
    """The quality ``m`` of every frame, with its minimum and the force-closure limit ``m = 0``.

    Parameters
    ----------
    frames : sequence of TrackFrame
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib Axes
    """
    frames = _check_frames(frames)
    ax = _new_axes(ax)
    idx = np.array([f.index for f in frames])
    q = np.array([f.quality for f in frames])
    ax.plot(idx, q, "-", color="k", lw=1.2, label="quality m")
    k = int(np.argmin(q))
    ax.plot(idx[k], q[k], "v", color=_COLORS[1], ms=8, label=f"min m = {q[k]:.3f}")
    lost = np.array([not f.force_closure for f in frames])
    if lost.any():
        ax.plot(idx[lost], q[lost], ".", color=_COLORS[1], ms=5, label="no force closure")
    rec = np.array([f.recovered for f in frames])
    if rec.any():
        ax.plot(idx[rec], q[rec], "x", color="k", ms=7, label="re-synthesised")
    ax.axhline(0.0, color="k", ls="--", lw=1)
    ax.set_xlabel("frame")
    ax.set_ylabel("quality m")
    ax.set_ylim(min(-0.05, float(q.min()) - 0.05), 1.05)
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.legend(loc="lower left", fontsize="small")
    alpha = math.degrees(frames[0].alpha)
    ax.set_title(f"quality per frame (alpha = {alpha:.1f} deg)")
    return ax


def plot_track(frames, *, figure=None, y_down: bool = False):
    """Fig. 7 with the quality: the contours and contact traces, and ``m`` per frame.

    Parameters
    ----------
    frames : sequence of TrackFrame
    figure : matplotlib Figure, optional
    y_down : bool
        Invert the y axis of the contour panel (pixel coordinates).

    Returns
    -------
    matplotlib Figure
    """
    frames = _check_frames(frames)
    if figure is None:
        from matplotlib.figure import Figure

        figure = Figure(figsize=(12, 5.2), layout="constrained")
    axes = figure.subplots(1, 2, gridspec_kw={"width_ratios": [1, 1.2]})
    plot_tracking(frames, ax=axes[0], y_down=y_down)
    plot_tracking_quality(frames, ax=axes[1])
    return figure
