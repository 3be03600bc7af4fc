"""Inputs of the batch tests: a folder of contour files and silhouettes with bad ones."""

import numpy as np
from PIL import Image

from common import blob_points
from fcgrasp.shapes import ellipse

#: The bad inputs of :func:`make_folder`.
BAD = {"bad.csv", "broken.png", "empty.png"}


def _write_csv(path, points):
    path.write_text("x,y\n" + "\n".join(f"{x},{y}" for x, y in points) + "\n")


def silhouette(path, a, b, size=(120, 160)):
    """A white filled ellipse of half-axes ``a``, ``b`` pixels on black (a silhouette)."""
    rows, cols = np.mgrid[:size[0], :size[1]]
    inside = ((cols - size[1] / 2) / a) ** 2 + ((rows - size[0] / 2) / b) ** 2 <= 1
    Image.fromarray((inside * 255).astype(np.uint8)).save(path)


def make_folder(tmp_path):
    """Six good contour files, two silhouettes, and three bad inputs."""
    d = tmp_path / "set"
    d.mkdir()
    for k in range(6):
        _write_csv(d / f"e{k}.csv", ellipse(3.0 + 0.3 * k, 2.0).sample(160))
    _write_csv(d / "blob.csv", blob_points(200))
    silhouette(d / "s0.png", 50, 30)
    silhouette(d / "s1.png", 40, 35)
    (d / "bad.csv").write_text("x,y\n1,2\nfoo,bar\n")
    (d / "broken.png").write_bytes(b"not a png at all")
    Image.fromarray(np.zeros((60, 80), np.uint8)).save(d / "empty.png")  # no object
    return d
