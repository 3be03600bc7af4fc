"""Figures: the three panels of Fig. 5 drawn from a result, without pyplot state."""

import math

import numpy as np
from matplotlib.figure import Figure

from fcgrasp import Contour, synthesize
from fcgrasp.plots import plot_contacts, plot_errors, plot_synthesis, save_figure
from fcgrasp.shapes import phone_outline


def _grasp():
    c = Contour.from_points(phone_outline(), harmonics=32)
    return synthesize(c, mu=0.364, start=(0.12, 0.55), law="gradient")


def test_fig5_panels_show_the_run(tmp_path):
    g = _grasp()
    fig = plot_synthesis(g)
    axes = fig.get_axes()
    assert len(axes) == 3
    # (a): the start contacts
    xa = np.concatenate([ln.get_xydata() for ln in axes[0].lines if ln.get_marker() == "o"])
    np.testing.assert_allclose(xa, g.contour.point(g.start), atol=1e-12)
    # (b): the final contacts, their trajectories and two friction cones
    final = [ln.get_xydata()[0] for ln in axes[1].lines if ln.get_marker() == "o"]
    np.testing.assert_allclose(final, g.points, atol=1e-12)
    assert len(axes[1].patches) == 2
    assert f"m = {g.quality:.2f}" in axes[1].get_title()
    # (c): theta1, theta2 in degrees over the iterations, and alpha
    th = [ln.get_ydata() for ln in axes[2].lines[:2]]
    np.testing.assert_allclose(np.column_stack(th), np.degrees(g.trajectory_theta))
    alpha_line = axes[2].lines[2].get_ydata()
    np.testing.assert_allclose(alpha_line, math.degrees(g.alpha))
    out = tmp_path / "fig.png"
    save_figure(fig, out)
    assert out.read_bytes()[:4] == b"\x89PNG"


def test_panels_draw_on_given_axes():
    g = _grasp()
    fig = Figure()
    ax1, ax2 = fig.subplots(1, 2)
    assert plot_contacts(g, ax=ax1, cones=False, trajectories=False) is ax1
    assert len(ax1.patches) == 0
    assert plot_errors(g, ax=ax2) is ax2
    assert ax2.get_xlabel() == "iteration"


def test_result_plot_delegates():
    fig = _grasp().plot()
    assert isinstance(fig, Figure) and len(fig.get_axes()) == 3


def test_overlay_draws_the_grasp_labels_and_rectangle_zoomed():
    from fcgrasp.evaluation.rectangles import grasp_rectangle
    from fcgrasp.plots import plot_overlay

    g = _grasp()
    lo = g.contour.sample(256).min(axis=0)
    image = np.zeros((int(lo[1] + 400), int(lo[0] + 400)))  # larger than the object
    rect = grasp_rectangle(g.points[0], g.points[1], 10.0)
    labels = np.stack([rect + 1.0, rect - 1.0])
    ax = plot_overlay(image, g, labels=labels, rectangle=rect, zoom=True)
    drawn = [ln.get_xydata() for ln in ax.lines]

    def is_drawn(ref):
        return any(d.shape == ref.shape and np.allclose(d, ref) for d in drawn)

    # each label's outline and its closing edge, and the grasp rectangle, closed
    assert is_drawn(np.vstack([labels[1], labels[1][:1]])) and is_drawn(labels[0][:2])
    assert is_drawn(np.vstack([rect, rect[:1]]))
    # zoomed: the view holds the object and the labels, and not the whole image
    (x0, x1), (y1, y0) = ax.get_xlim(), ax.get_ylim()
    seen = np.vstack([g.contour.sample(256), labels.reshape(-1, 2)])
    assert x0 <= seen[:, 0].min() and seen[:, 0].max() <= x1
    assert y0 <= seen[:, 1].min() and seen[:, 1].max() <= y1
    assert x1 - x0 < image.shape[1]
    full = plot_overlay(image, g)
    assert full.get_xlim() == (0.0, image.shape[1])
    far = rect + 150.0  # a rectangle away from the object stays in the zoomed view
    (x0, x1), (y1, y0) = plot_overlay(image, g, rectangle=far, zoom=True).get_xlim(), \
        plot_overlay(image, g, rectangle=far, zoom=True).get_ylim()
    assert x0 <= far[:, 0].min() and far[:, 0].max() <= x1
    assert y0 <= far[:, 1].min() and far[:, 1].max() <= y1
