"""Figures and animations of a reach, drawn from the result without pyplot state."""

import numpy as np
import pytest
from matplotlib.figure import Figure

from fcgrasp.manipulator import default_robot, reach
from fcgrasp.plots import save_figure
from fcgrasp.plots.manipulator import (plot_lyapunov, plot_reach, plot_robot,
                                       plot_tracking_errors, render_frames, save_animation)
from fcgrasp.shapes import ellipse


@pytest.fixture(scope="module")
def result():
    return reach(ellipse(3.0, 2.0), mu=0.364, start=(0.1, 0.45))


def test_reach_figure_shows_the_run(result, tmp_path):
    fig = result.plot()
    assert isinstance(fig, Figure)
    scene, errors, lyap = fig.get_axes()
    sync = result.synchronised
    np.testing.assert_allclose(errors.lines[0].get_xydata()[:, 1],
                               np.maximum(sync.tracking_error[:, 0], 1e-3 * result.tolerance))
    np.testing.assert_allclose(lyap.lines[0].get_ydata(),
                               np.maximum(sync.V, 1e-6 * result.tolerance ** 2))
    assert f"{sync.time_to_grasp_s:.2f} s" in scene.get_title()
    assert errors.get_yscale() == "log" and lyap.get_yscale() == "log"
    out = tmp_path / "reach.png"
    save_figure(fig, out)
    assert out.read_bytes()[:4] == b"\x89PNG"
    given = Figure()
    assert plot_reach(result, figure=given) is given and len(given.get_axes()) == 3


def test_panels_on_given_axes(result):
    fig = Figure()
    ax = fig.subplots(1, 3)
    plot_tracking_errors(result, ax=ax[0])
    plot_lyapunov(result, ax=ax[1])
    robot = default_robot(size=6.0)
    lines = plot_robot(robot, ax=ax[2])
    arm, _, _ = robot.link_points()
    np.testing.assert_allclose(lines[0].get_xydata(), arm)
    assert len(lines) == 4


def test_frames_are_rgb_arrays(result):
    frames = list(render_frames(result, fps=10, size=(320, 240), hold=0.0))
    assert len(frames) >= 2
    assert all(f.shape == (240, 320, 3) and f.dtype == np.uint8 for f in frames)
    assert not np.array_equal(frames[0], frames[-1])  # the arm moved
    with pytest.raises(ValueError, match="scheme"):
        next(render_frames(result, scheme="parallel"))


@pytest.mark.parametrize("suffix, magic", [(".gif", b"GIF8"), (".mp4", b"ftyp")])
def test_animation_files(result, tmp_path, suffix, magic):
    out = tmp_path / f"reach{suffix}"
    n = save_animation(result, out, fps=10, size=(320, 240), max_frames=12)
    data = out.read_bytes()
    assert n >= 2 and magic in data[:16]
    assert not list(tmp_path.glob(".fcgrasp-*"))  # written whole, no leftovers
    with pytest.raises(ValueError, match="unsupported file type '.avi'"):
        save_animation(result, tmp_path / "x.avi")
