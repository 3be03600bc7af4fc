"""Reproduce the paper's Fig. 7: a force-closure grasp tracked on a deforming, rotating curve.

    python3 examples/fig7_tracking.py [OUT.png]

A circle of radius 3 deforms into an ellipse with a: 3 -> 4 and b: 3 -> 0.5 while it turns
counter-clockwise from 0 to 45 degrees, over 200 frames. Each frame the contacts are carried to
the new curve by their place in the world and the control law runs one iteration (Section VI).
The figure shows the first circle, the last ellipse, the traces of both contacts and the quality
per frame; the script prints the minimum quality, over the run shown and over 36 start grasps
around the circle.
"""

import sys

import numpy as np

from fcgrasp.plots import save_figure
from fcgrasp.plots.tracking import plot_track
from fcgrasp.tracking import fig7_motion, track

MU = 0.364
FRAMES = 200


def main(out="fig7_tracking.png"):
    motion = fig7_motion()
    contours = list(motion.contours(FRAMES))
    frames = track(contours, mu=MU, start=(0.1, 0.6), iterations_per_frame=1)
    quality = np.array([f.quality for f in frames])
    fc = sum(f.force_closure for f in frames)
    control = np.median([f.elapsed_s for f in frames[1:]]) * 1e6
    print(f"Fig. 7: {FRAMES} frames, 1 iteration per frame, mu = {MU} (alpha = 20 deg)")
    print(f"  start (0.1, 0.6): force closure in {fc} of {FRAMES} frames, "
          f"min quality m = {quality.min():.4f} (frame {int(np.argmin(quality))}), "
          f"final m = {quality[-1]:.4f}")
    print(f"  control update: median {control:.1f} us per frame (carry + 1 iteration)")
    worst = []
    for k in range(36):  # antipodal grasps every 5 degrees around the circle
        run = track(contours, mu=MU, start=(k / 72, k / 72 + 0.5), iterations_per_frame=1)
        worst.append((min(f.quality for f in run), all(f.force_closure for f in run)))
    print(f"  36 start grasps: force closure in every frame for {sum(ok for _, ok in worst)}, "
          f"min quality m = {min(q for q, _ in worst):.4f}")
    fig = plot_track(frames)
    fig.axes[0].set_title("Fig. 7: circle r = 3 -> ellipse 4 x 0.5, rotating 0 -> 45 deg")
    save_figure(fig, out)
    print(f"figure: {out}")


if __name__ == "__main__":
    main(*sys.argv[1:])
