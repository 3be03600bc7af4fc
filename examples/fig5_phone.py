"""Reproduce the paper's Fig. 5: synthesis of a force-closure grasp on a phone outline.

    python3 examples/fig5_phone.py [OUT.png]

The paper's law (8) as written and the default damped Gauss-Newton law run from the same
non-force-closure start; both figures are written side by side in one PNG.
"""

import sys

from matplotlib.figure import Figure

import fcgrasp
from fcgrasp.plots import plot_synthesis, save_figure
from fcgrasp.shapes import phone_outline


def main(out="fig5_phone.png"):
    contour = fcgrasp.Contour.from_points(phone_outline(), harmonics=32)
    fig = Figure(figsize=(13, 8.8), layout="constrained")
    rows = fig.subfigures(2, 1)
    for row, law in zip(rows, ["gradient", "lm"]):
        g = fcgrasp.synthesize(contour, mu=0.364, start=(0.12, 0.55), law=law)
        plot_synthesis(g, figure=row)
        row.suptitle(f"law = {law}: {g.status}, m = {g.quality:.3f} after {g.iterations} "
                     "iterations")
        print(f"{law:9s} force closure: {g.force_closure}  m = {g.quality:.4f}  "
              f"iterations = {g.iterations}  theta = {g.theta.round(5)} rad")
    save_figure(fig, out)
    print(f"figure: {out}")


if __name__ == "__main__":
    main(*sys.argv[1:])
