"""Reproduce the paper's Fig. 6: a pen grasped with and without a maximal finger opening.

    python3 examples/fig6_pen.py [OUT.png]

From the same start near the two ends, the unconstrained law settles at the ends; with
d_max = 3 the constraint (eq. (10)-(14), law (18)-(21)) first brings the fingers together and the
grasp settles across the width.
"""

import sys

from matplotlib.figure import Figure

import fcgrasp
from fcgrasp.plots import plot_contacts, save_figure
from fcgrasp.shapes import pen


def main(out="fig6_pen.png"):
    contour = pen(10.0, 1.0)
    start = (0.02, 0.52)
    free = fcgrasp.synthesize(contour, mu=0.364, start=start)
    held = fcgrasp.synthesize(contour, mu=0.364, start=start, max_opening=3.0)
    fig = Figure(figsize=(9, 7.5), layout="constrained")
    axes = fig.subplots(3, 1)
    plot_contacts(free, ax=axes[0], initial=True)
    axes[0].set_title("(a) the pen and the initial contacts")
    plot_contacts(free, ax=axes[1])
    axes[1].set_title(f"(b) without the constraint: opening {free.opening:.2f}, "
                      f"m = {free.quality:.2f}")
    plot_contacts(held, ax=axes[2])
    axes[2].set_title(f"(c) with d_max = 3: opening {held.opening:.2f}, m = {held.quality:.2f}")
    for g, label in ((free, "unconstrained"), (held, "d_max = 3")):
        print(f"{label:14s} {g.status:10s} opening = {g.opening:.4f}  m = {g.quality:.4f}  "
              f"iterations = {g.iterations}  points = {g.points.round(3).tolist()}")
    save_figure(fig, out)
    print(f"figure: {out}")


if __name__ == "__main__":
    main(*sys.argv[1:])
