"""Figures of a tracked grasp (Fig. 7): Figure objects, no pyplot state, drawn from frames."""

import pytest
from matplotlib.figure import Figure

from fcgrasp.plots import save_figure
from fcgrasp.plots.tracking import plot_track, plot_tracking, plot_tracking_quality
from fcgrasp.shapes import ellipse
from fcgrasp.tracking import Tracker, fig7_motion, track
from common import MU


@pytest.fixture(scope="module")
def frames():
    motion = fig7_motion(nodes=512)
    return track(motion, times=motion.times(40), mu=MU)


def test_plot_track_is_a_figure_with_two_panels(frames, tmp_path):
    import matplotlib.pyplot as plt

    before = plt.get_fignums()
    fig = plot_track(frames)
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    assert plt.get_fignums() == before  # no pyplot figure was opened
    assert "40 frames, force closure in 40" in fig.axes[0].get_title()
    assert "min m" in " ".join(t.get_text() for t in fig.axes[1].get_legend().get_texts())
    out = tmp_path / "fig7.png"
    save_figure(fig, out)
    assert out.read_bytes()[:4] == b"\x89PNG"


def test_plots_draw_on_given_axes(frames):
    fig = Figure()
    ax1, ax2 = fig.subplots(1, 2)
    assert plot_tracking(frames, ax=ax1, snapshots=0) is ax1
    assert plot_tracking_quality(frames, ax=ax2) is ax2
    assert len(ax1.lines) >= 4  # two contours, two traces


def test_recovered_frames_are_marked_and_tracker_plot():
    tracker = Tracker(ellipse(4.0, 1.0), mu=MU)
    tracker.update(ellipse(4.0, 1.0, center=(0.0, 6.0)))
    fig = tracker.plot()
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "re-synthesised" in labels
    with pytest.raises(ValueError, match="frames"):
        plot_tracking([])
