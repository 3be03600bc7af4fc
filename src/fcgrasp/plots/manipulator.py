"""Figures and animations of a reach (Section VII, Fig. 8).

Like :mod:`fcgrasp.plots.synthesis`, these take finished results, draw on
given axes (or a new :class:`matplotlib.figure.Figure`, never pyplot state)
and return what they drew; animation frames are rendered off-screen (Agg) to
RGB arrays, and :func:`save_animation` writes them whole as GIF or MP4.
"""

from __future__ import annotations

import numpy as np

from ..io.video import OUTPUT_VIDEO_SUFFIXES, VideoWriter

__all__ = ["plot_robot", "plot_scene", "plot_tracking_errors", "plot_lyapunov", "plot_reach",
           "render_frames", "save_animation", "ANIMATION_SUFFIXES"]

_COLORS = ("#1f77b4", "#d62728")  # contact 1, contact 2 (as plots.synthesis)
_ARM = "#555555"
_FINGER = "#2ca02c"
#: File suffixes :func:`save_animation` writes: those of :class:`fcgrasp.io.video.VideoWriter`.
ANIMATION_SUFFIXES = OUTPUT_VIDEO_SUFFIXES


def _axes(ax):
    if ax is None:
        from matplotlib.figure import Figure

        ax = Figure(layout="constrained").subplots()
    return ax


def _outline(contour, n=512):
    pts = contour.sample(n)
    return np.vstack([pts, pts[:1]])


def _robot_lines(robot, q):
    arm, fingers, _ = robot.link_points(q)
    palm = np.stack([fingers[0][..., 0, :], arm[..., -1, :], fingers[1][..., 0, :]], axis=-2)
    return arm, palm, fingers


def plot_robot(robot, q=None, *, ax=None, alpha: float = 1.0, label: str | None = None):
    """Draw the arm, the palm and the fingers at posture ``q``.

    Parameters
    ----------
    robot : ArmHand
    q : ndarray of shape (nq,), optional
        Default the initial posture.
    ax : matplotlib Axes, optional
    alpha : float
    label : str, optional
        Legend label of the arm.

    Returns
    -------
    list of Line2D
        The arm, the palm, finger 1 and finger 2.
    """
    ax = _axes(ax)
    arm, palm, fingers = _robot_lines(robot, q)
    out = ax.plot(arm[:, 0], arm[:, 1], "-o", color=_ARM, lw=4, ms=5, alpha=alpha, label=label,
                  solid_capstyle="round")
    out += ax.plot(palm[:, 0], palm[:, 1], "-", color=_ARM, lw=4, alpha=alpha,
                   solid_capstyle="round")
    for f in fingers:
        out += ax.plot(f[:, 0], f[:, 1], "-o", color=_FINGER, lw=2.5, ms=3.5, alpha=alpha,
                       solid_capstyle="round")
    ax.set_aspect("equal")
    return out


def _run(result, scheme):
    if scheme == "synchronised":
        return result.synchronised
    if scheme == "sequential":
        if result.sequential is None:
            raise ValueError("scheme: this result has no sequential run")
        return result.sequential
    raise ValueError(f"scheme: unknown scheme {scheme!r}, expected synchronised or sequential")


def plot_scene(result, *, ax=None, scheme: str = "synchronised"):
    """The object, the robot at its start (faint) and its end, the contacts' and fingertips' paths.

    Parameters
    ----------
    result : ReachResult
    ax : matplotlib Axes, optional
    scheme : {"synchronised", "sequential"}

    Returns
    -------
    matplotlib Axes
    """
    ax = _axes(ax)
    run = _run(result, scheme)
    if run.outlines is not None:
        ax.plot(run.outlines[0][:, 0], run.outlines[0][:, 1], "-", color="0.7", lw=1)
        last = np.vstack([run.outlines[-1], run.outlines[-1][:1]])
        ax.plot(last[:, 0], last[:, 1], "-", color="0.2", lw=1.2)
    else:
        pts = _outline(result.contour)
        ax.plot(pts[:, 0], pts[:, 1], "-", color="0.2", lw=1.2)
    plot_robot(result.robot, run.q[0], ax=ax, alpha=0.25)
    plot_robot(result.robot, run.q[-1], ax=ax)
    for i, c in enumerate(_COLORS):
        ax.plot(run.fingertips[:, i, 0], run.fingertips[:, i, 1], "--", color=c, lw=1,
                label=f"fingertip on contact {i + 1}")
        ax.plot(run.references[:, i, 0], run.references[:, i, 1], ".", color=c, ms=2.5)
        ax.plot(run.goals[-1, i, 0], run.goals[-1, i, 1], "o", color=c, ms=7, mfc="none",
                mew=1.5)
    t = run.time_to_grasp_s
    when = f"grasp at {t:.2f} s" if t is not None else run.status
    ax.set_title(f"(a) {scheme} reach: {when}")
    ax.legend(loc="lower right", fontsize="x-small")
    ax.set_aspect("equal")
    return ax


def _marks(ax, result):
    sync, seq = result.synchronised, result.sequential
    ax.axvline(sync.synthesis_time_s, color="0.4", ls=":", lw=1,
               label=f"synthesis ends ({sync.synthesis_time_s:.2f} s)")
    if sync.time_to_grasp_s is not None:
        ax.axvline(sync.time_to_grasp_s, color="k", ls="-", lw=1,
                   label=f"grasp, synchronised ({sync.time_to_grasp_s:.2f} s)")
    if seq is not None and seq.time_to_grasp_s is not None:
        ax.axvline(seq.time_to_grasp_s, color="k", ls="--", lw=1,
                   label=f"grasp, sequential ({seq.time_to_grasp_s:.2f} s)")


def plot_tracking_errors(result, *, ax=None):
    """Fingertip errors over time: ``|f_i - p_i*|`` (synchronised) and to the grasp (sequential).

    Parameters
    ----------
    result : ReachResult
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib Axes
        Its first two lines are ``|e1|``, ``|e2|`` of the synchronised run.
    """
    ax = _axes(ax)
    sync, seq = result.synchronised, result.sequential
    floor = 1e-3 * result.tolerance
    for i, c in enumerate(_COLORS):
        ax.plot(sync.t, np.maximum(sync.tracking_error[:, i], floor), "-", color=c,
                label=f"|e{i + 1}| synchronised")
    if seq is not None:
        for i, c in enumerate(_COLORS):
            ax.plot(seq.t, np.maximum(seq.grasp_error[:, i], floor), "--", color=c, lw=1,
                    label=f"|f{i + 1} - grasp| sequential")
    ax.axhline(result.tolerance, color="0.5", lw=0.8, label=f"tolerance {result.tolerance:.3g}")
    _marks(ax, result)
    ax.set_yscale("log")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("fingertip error")
    ax.set_title("(b) tracking errors")
    ax.legend(loc="upper right", fontsize="x-small")
    return ax


def plot_lyapunov(result, *, ax=None):
    """``V_s`` of eq. (24) over time, for both schemes.

    Parameters
    ----------
    result : ReachResult
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib Axes
        Its first line is ``V_s`` of the synchronised run.
    """
    ax = _axes(ax)
    sync, seq = result.synchronised, result.sequential
    floor = 1e-6 * result.tolerance ** 2
    ax.plot(sync.t, np.maximum(sync.V, floor), "-", color="k", label="V_s synchronised")
    if seq is not None:
        ax.plot(seq.t, np.maximum(seq.V, floor), "--", color="0.4", label="V_s sequential")
    _marks(ax, result)
    ax.set_yscale("log")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("V_s")
    ax.set_title("(c) Lyapunov function V_s (eq. 24)")
    ax.legend(loc="upper right", fontsize="x-small")
    return ax


def plot_reach(result, *, figure=None):
    """Three panels: the scene, the tracking errors and ``V_s`` over time.

    Parameters
    ----------
    result : ReachResult
    figure : matplotlib Figure, optional

    Returns
    -------
    matplotlib Figure
    """
    if figure is None:
        from matplotlib.figure import Figure

        figure = Figure(figsize=(14, 4.8), layout="constrained")
    axes = figure.subplots(1, 3, gridspec_kw={"width_ratios": [1.1, 1.2, 1.2]})
    plot_scene(result, ax=axes[0])
    plot_tracking_errors(result, ax=axes[1])
    plot_lyapunov(result, ax=axes[2])
    return figure


def _frame_ticks(n_ticks, dt, fps, max_frames):
    step = max(1, int(round(1.0 / (fps * dt))))
    ticks = np.arange(0, n_ticks, step)
    if ticks.shape[0] > max_frames:
        ticks = np.unique(np.linspace(0, n_ticks - 1, max_frames).round().astype(int))
    if ticks[-1] != n_ticks - 1:
        ticks = np.append(ticks, n_ticks - 1)
    return ticks


def render_frames(result, *, scheme: str = "synchronised", fps: int = 25,
                  size=(640, 480), max_frames: int = 400, hold: float = 0.6):
    """Render the reach as RGB frames: the arm, the fingers, the object and the contacts travelling.

    Parameters
    ----------
    result : ReachResult
    scheme : {"synchronised", "sequential"}
    fps : int
        Frames per second of simulated time (one frame every ``1 / (fps dt)`` ticks).
    size : (int, int)
        Width and height in pixels (multiples of 16 suit MP4 encoders).
    max_frames : int
        At most this many frames (then evenly spaced).
    hold : float
        Seconds the last frame is repeated.

    Yields
    ------
    ndarray of shape (height, width, 3), uint8
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    run = _run(result, scheme)
    width, height = (int(v) for v in size)
    fig = Figure(figsize=(width / 100.0, height / 100.0), dpi=100, layout="constrained")
    canvas = FigureCanvasAgg(fig)
    ax = fig.subplots()
    # the view: everything the run visits
    arm0, fingers0, _ = result.robot.link_points(run.q)
    pts = [arm0.reshape(-1, 2), fingers0[0].reshape(-1, 2), fingers0[1].reshape(-1, 2),
           run.references.reshape(-1, 2)]
    if run.outlines is not None:
        pts.append(run.outlines.reshape(-1, 2))
        obj = ax.plot([], [], "-", color="0.2", lw=1.2)[0]
    else:
        outline = _outline(result.contour)
        pts.append(outline)
        ax.plot(outline[:, 0], outline[:, 1], "-", color="0.2", lw=1.2)
        obj = None
    allp = np.vstack(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    mid, half = 0.5 * (lo + hi), 0.55 * (hi - lo)
    aspect = height / width  # widen the view to the frame's shape, equal axes
    half = np.maximum(half, [half[1] / aspect, half[0] * aspect])
    ax.set_xlim(mid[0] - half[0], mid[0] + half[0])
    ax.set_ylim(mid[1] - half[1], mid[1] + half[1])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xticks([])
    ax.set_yticks([])
    goal = run.goals[-1]
    for i, c in enumerate(_COLORS):
        ax.plot(goal[i, 0], goal[i, 1], "o", color=c, ms=9, mfc="none", mew=1.2, alpha=0.5)
    arm_line = ax.plot([], [], "-o", color=_ARM, lw=4, ms=5, solid_capstyle="round")[0]
    palm_line = ax.plot([], [], "-", color=_ARM, lw=4, solid_capstyle="round")[0]
    finger_lines = [ax.plot([], [], "-o", color=_FINGER, lw=2.5, ms=3.5,
                            solid_capstyle="round")[0] for _ in range(2)]
    trails = [ax.plot([], [], "-", color=c, lw=1, alpha=0.6)[0] for c in _COLORS]
    contacts = [ax.plot([], [], "o", color=c, ms=6)[0] for c in _COLORS]
    title = ax.set_title("")
    ticks = _frame_ticks(run.t.shape[0], result.dt, fps, max_frames)
    n_hold = max(0, int(round(hold * fps)))
    syn = run.synthesis_time_s
    frame = None
    for k in ticks:
        arm, palm, fingers = _robot_lines(result.robot, run.q[k])
        arm_line.set_data(arm[:, 0], arm[:, 1])
        palm_line.set_data(palm[:, 0], palm[:, 1])
        for line, f in zip(finger_lines, fingers):
            line.set_data(f[:, 0], f[:, 1])
        for i in range(2):
            trails[i].set_data(run.references[:k + 1, i, 0], run.references[:k + 1, i, 1])
            contacts[i].set_data([run.references[k, i, 0]], [run.references[k, i, 1]])
        if obj is not None:
            o = np.vstack([run.outlines[k], run.outlines[k][:1]])
            obj.set_data(o[:, 0], o[:, 1])
        t = run.t[k]
        phase = "synthesising" if t < syn else "grasp known"
        if k == run.t.shape[0] - 1:
            phase = "grasped" if run.reached else run.status
        title.set_text(f"{scheme}: t = {t:.2f} s  ({phase})")
        canvas.draw()
        frame = np.asarray(canvas.buffer_rgba())[..., :3].copy()
        yield frame
    for _ in range(n_hold):
        yield frame


def save_animation(result, path, *, scheme: str = "synchronised", fps: int = 25,
                   size=(640, 480), max_frames: int = 400) -> int:
    """Write the reach as an animated GIF or an MP4 video, whole (temporary file, then rename).

    The frames go through :class:`fcgrasp.io.video.VideoWriter`, the writer of
    ``fcgrasp track --video``.

    Parameters
    ----------
    result : ReachResult
    path : str or path-like
        Ending in ``.gif`` or ``.mp4``.
    scheme, fps, size, max_frames
        As in :func:`render_frames`.

    Returns
    -------
    int
        Number of frames written.
    """
    writer = VideoWriter(path, fps=fps, quality=7)  # checks the file type first
    frames = render_frames(result, scheme=scheme, fps=fps, size=size, max_frames=max_frames)
    with writer:
        for frame in frames:
            writer.write(frame)
    return writer.frames
